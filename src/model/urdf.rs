//! Loading a URDF into a [`Model`]: parsing (urdf-rs, plus a scan of the raw XML for what
//! urdf-rs silently defaults), checking the tree, merging fixed joints and lumping their inertias,
//! and prepending the floating base. Owns [`ModelError`]; never touches mesh paths.

use std::collections::{HashMap, HashSet};
use std::path::Path;

use quick_xml::events::{BytesStart, Event};

use super::spatial::{mat_mul, mat_vec, rpy_matrix, transpose, Axis, ConstRotation, Mat3, IDENTITY};
use super::{BodyInertia, Frame, Joint, JointKind, JointLimits, Model, BASE_DOF};

/// Why a URDF could not be turned into a model. Every message names the file.
#[derive(Debug, thiserror::Error)]
pub enum ModelError {
    /// The file could not be read.
    #[error("{file}: cannot read the URDF: {source}")]
    Io {
        /// The file.
        file: String,
        /// The cause.
        source: std::io::Error,
    },
    /// The text is not well-formed URDF.
    #[error("{file}: not a valid URDF: {message}")]
    Parse {
        /// The file.
        file: String,
        /// What the parser said.
        message: String,
    },
    /// Two links share a name.
    #[error("{file}: link `{link}` is defined more than once")]
    DuplicateLink {
        /// The file.
        file: String,
        /// The link.
        link: String,
    },
    /// Two joints share a name.
    #[error("{file}: joint `{joint}` is defined more than once")]
    DuplicateJoint {
        /// The file.
        file: String,
        /// The joint.
        joint: String,
    },
    /// A joint names a link that is not defined.
    #[error("{file}: joint `{joint}` refers to link `{link}`, which is not defined")]
    UndefinedLink {
        /// The file.
        file: String,
        /// The joint.
        joint: String,
        /// The missing link.
        link: String,
    },
    /// A link is the child of more than one joint.
    #[error("{file}: link `{link}` is the child of both joint `{first}` and joint `{second}`; a URDF must be a tree")]
    TwoParents {
        /// The file.
        file: String,
        /// The link.
        link: String,
        /// One parent joint.
        first: String,
        /// Another parent joint.
        second: String,
    },
    /// The joints form a closed loop.
    #[error("{file}: the joints form a cycle through link `{link}`; a URDF must be a tree")]
    Cycle {
        /// The file.
        file: String,
        /// A link on the cycle.
        link: String,
    },
    /// The tree is not connected.
    #[error("{file}: more than one root link (a link that is no joint's child): {roots}")]
    SeveralRoots {
        /// The file.
        file: String,
        /// The roots, comma-separated.
        roots: String,
    },
    /// A joint type the model does not handle.
    #[error("{file}: joint `{joint}` has type `{kind}`; supported are fixed, revolute, continuous and prismatic (without <mimic>)")]
    UnsupportedJoint {
        /// The file.
        file: String,
        /// The joint.
        joint: String,
        /// Its type.
        kind: String,
    },
    /// A joint's `<limit>` is missing or unusable.
    #[error("{file}: joint `{joint}`: {reason}")]
    BadLimit {
        /// The file.
        file: String,
        /// The joint.
        joint: String,
        /// What is wrong.
        reason: String,
    },
    /// A joint's axis has zero length or is not finite.
    #[error("{file}: joint `{joint}` has an unusable axis {axis:?}")]
    BadAxis {
        /// The file.
        file: String,
        /// The joint.
        joint: String,
        /// The axis as written.
        axis: [f64; 3],
    },
    /// A moving body has no `<inertial>` on any of its links.
    #[error("{file}: link `{link}` moves (it is carried by {carrier}) but neither it nor any link fixed to it has an <inertial>")]
    MissingInertia {
        /// The file.
        file: String,
        /// The body's link.
        link: String,
        /// The joint that moves it (or "the floating base").
        carrier: String,
    },
    /// An `<inertial>` with a negative or non-finite mass or inertia.
    #[error("{file}: link `{link}` has an unusable inertial: {reason}")]
    BadInertia {
        /// The file.
        file: String,
        /// The link.
        link: String,
        /// What is wrong.
        reason: String,
    },
    /// A requested contact frame is not a link of the model.
    #[error("{file}: contact frame `{frame}` is not a link of the model")]
    UnknownContactFrame {
        /// The file.
        file: String,
        /// The requested frame.
        frame: String,
    },
}

/// What urdf-rs does not tell: which links have an `<inertial>` element, and which attributes
/// each joint's `<limit>` element has (absent: no `<limit>`).
struct RawFacts {
    links_with_inertial: HashSet<String>,
    limit_attributes: HashMap<String, HashSet<String>>,
}

/// The `name` attribute of an element, if any.
fn name_attribute(e: &BytesStart) -> Option<String> {
    e.attributes()
        .flatten()
        .find(|a| a.key.as_ref() == b"name")
        .and_then(|a| a.unescape_value().ok().map(|v| v.into_owned()))
}

/// Scans the direct `<link>` and `<joint>` children of `<robot>`.
fn scan_raw(xml: &str, file: &str) -> Result<RawFacts, ModelError> {
    let mut reader = quick_xml::Reader::from_str(xml);
    let mut facts = RawFacts { links_with_inertial: HashSet::new(), limit_attributes: HashMap::new() };
    let mut depth = 0usize;
    // (element name, its `name` attribute) of the current depth-1 element.
    let mut current: Option<(Vec<u8>, String)> = None;
    loop {
        let event = reader.read_event().map_err(|e| ModelError::Parse {
            file: file.to_string(),
            message: format!("XML error at byte {}: {e}", reader.error_position()),
        })?;
        let (element, opens) = match &event {
            Event::Start(e) => (e, true),
            Event::Empty(e) => (e, false),
            Event::End(_) => {
                depth = depth.saturating_sub(1);
                if depth == 1 {
                    current = None;
                }
                continue;
            }
            Event::Eof => break,
            _ => continue,
        };
        let tag = element.name().as_ref().to_vec();
        if depth == 1 && (tag == b"link" || tag == b"joint") {
            current = name_attribute(element).map(|n| (tag.clone(), n));
        } else if depth == 2 {
            if let Some((parent, name)) = &current {
                if parent == b"link" && tag == b"inertial" {
                    facts.links_with_inertial.insert(name.clone());
                } else if parent == b"joint" && tag == b"limit" {
                    let keys = element
                        .attributes()
                        .flatten()
                        .map(|a| String::from_utf8_lossy(a.key.as_ref()).into_owned())
                        .collect();
                    facts.limit_attributes.insert(name.clone(), keys);
                }
            }
        }
        if opens {
            depth += 1;
        } else if depth == 1 {
            current = None;
        }
    }
    Ok(facts)
}

/// A rigid transform with constant figures: `x_parent = rot x_child + pos`.
#[derive(Clone, Debug)]
struct Placement {
    rot: Mat3,
    pos: [f64; 3],
}

impl Placement {
    const IDENTITY: Placement = Placement { rot: IDENTITY, pos: [0.0; 3] };

    fn from_pose(pose: &urdf_rs::Pose) -> Placement {
        Placement { rot: rpy_matrix(pose.rpy.0), pos: pose.xyz.0 }
    }

    /// `self * other`.
    fn then(&self, other: &Placement) -> Placement {
        let moved = mat_vec(&self.rot, other.pos);
        Placement {
            rot: mat_mul(&self.rot, &other.rot),
            pos: [moved[0] + self.pos[0], moved[1] + self.pos[1], moved[2] + self.pos[2]],
        }
    }
}

/// Where each link ended up: its body (0 = root) and its placement in the body frame.
struct LinkSite {
    body: usize,
    placement: Placement,
}

impl Model {
    /// Loads a URDF file; `contact_frames` name links whose origins are the contact points.
    pub fn from_urdf_file(path: &Path, contact_frames: &[&str]) -> Result<Model, ModelError> {
        let file = path.display().to_string();
        let xml = std::fs::read_to_string(path).map_err(|source| ModelError::Io { file: file.clone(), source })?;
        Model::from_urdf_str(&xml, &file, contact_frames)
    }

    /// Loads URDF text; `source_name` names it in errors.
    pub fn from_urdf_str(xml: &str, source_name: &str, contact_frames: &[&str]) -> Result<Model, ModelError> {
        let file = source_name.to_string();
        let facts = scan_raw(xml, &file)?;
        let robot = urdf_rs::read_from_string(xml)
            .map_err(|e| ModelError::Parse { file: file.clone(), message: e.to_string() })?;
        build(&robot, &facts, &file, contact_frames)
    }
}

/// The type of a joint as URDF spells it.
fn type_name(kind: &urdf_rs::JointType) -> &'static str {
    match kind {
        urdf_rs::JointType::Revolute => "revolute",
        urdf_rs::JointType::Continuous => "continuous",
        urdf_rs::JointType::Prismatic => "prismatic",
        urdf_rs::JointType::Fixed => "fixed",
        urdf_rs::JointType::Floating => "floating",
        urdf_rs::JointType::Planar => "planar",
        urdf_rs::JointType::Spherical => "spherical",
    }
}

/// The limits of a moving joint, checked against what the raw XML actually contains.
fn joint_limits(joint: &urdf_rs::Joint, facts: &RawFacts, file: &str) -> Result<JointLimits, ModelError> {
    let bad = |reason: String| ModelError::BadLimit { file: file.to_string(), joint: joint.name.clone(), reason };
    let attributes = facts.limit_attributes.get(&joint.name);
    let continuous = joint.joint_type == urdf_rs::JointType::Continuous;
    let required: &[&str] = if continuous { &[] } else { &["lower", "upper", "effort", "velocity"] };
    let Some(attributes) = attributes else {
        if continuous {
            return Ok(JointLimits {
                lower: f64::NEG_INFINITY,
                upper: f64::INFINITY,
                velocity: f64::INFINITY,
                effort: f64::INFINITY,
            });
        }
        return Err(bad(format!(
            "a {} joint needs a <limit> element (lower, upper, effort, velocity)",
            type_name(&joint.joint_type)
        )));
    };
    if let Some(missing) = required.iter().find(|a| !attributes.contains(**a)) {
        return Err(bad(format!("<limit> has no `{missing}` attribute")));
    }
    let l = &joint.limit;
    let or_infinite = |name: &str, value: f64| {
        if attributes.contains(name) {
            value
        } else {
            f64::INFINITY
        }
    };
    let limits = if continuous {
        JointLimits {
            lower: f64::NEG_INFINITY,
            upper: f64::INFINITY,
            velocity: or_infinite("velocity", l.velocity),
            effort: or_infinite("effort", l.effort),
        }
    } else {
        JointLimits { lower: l.lower, upper: l.upper, velocity: l.velocity, effort: l.effort }
    };
    let interval = limits.lower.is_finite() && limits.upper.is_finite() && limits.lower <= limits.upper;
    if !continuous && !interval {
        return Err(bad(format!("position limits [{}, {}] are not an interval", limits.lower, limits.upper)));
    }
    if limits.velocity.is_nan() || limits.velocity < 0.0 || limits.effort.is_nan() || limits.effort < 0.0 {
        return Err(bad(format!(
            "velocity {} and effort {} limits must be non-negative",
            limits.velocity, limits.effort
        )));
    }
    Ok(limits)
}

/// The unit axis of a moving joint.
fn joint_axis(joint: &urdf_rs::Joint, file: &str) -> Result<[f64; 3], ModelError> {
    let a = joint.axis.xyz.0;
    let norm = (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
    if !norm.is_finite() || norm < 1e-9 {
        return Err(ModelError::BadAxis { file: file.to_string(), joint: joint.name.clone(), axis: a });
    }
    Ok([a[0] / norm, a[1] / norm, a[2] / norm])
}

/// Mass, centre of mass and inertia about it of one link's `<inertial>`, in its body's frame.
struct LumpedInertia {
    mass: f64,
    com: [f64; 3],
    /// Full 3x3 inertia about `com`.
    inertia: Mat3,
}

fn link_inertia(link: &urdf_rs::Link, site: &Placement, file: &str) -> Result<LumpedInertia, ModelError> {
    let i = &link.inertial;
    let bad = |reason: &str| ModelError::BadInertia {
        file: file.to_string(),
        link: link.name.clone(),
        reason: reason.to_string(),
    };
    let m = &i.inertia;
    let values = [i.mass.value, m.ixx, m.iyy, m.izz, m.ixy, m.ixz, m.iyz];
    if values.iter().any(|v| !v.is_finite()) {
        return Err(bad("a value is not finite"));
    }
    if i.mass.value < 0.0 {
        return Err(bad("negative mass"));
    }
    if m.ixx < 0.0 || m.iyy < 0.0 || m.izz < 0.0 {
        return Err(bad("negative principal moment"));
    }
    let local = Placement::from_pose(&i.origin);
    let placed = site.then(&local);
    let tensor = [[m.ixx, m.ixy, m.ixz], [m.ixy, m.iyy, m.iyz], [m.ixz, m.iyz, m.izz]];
    let inertia = mat_mul(&mat_mul(&placed.rot, &tensor), &transpose(&placed.rot));
    Ok(LumpedInertia { mass: i.mass.value, com: placed.pos, inertia })
}

/// Combines the inertias of the links of one body into one.
fn combine(parts: &[LumpedInertia]) -> BodyInertia {
    let mass: f64 = parts.iter().map(|p| p.mass).sum();
    let mut com = [0.0; 3];
    if mass > 0.0 {
        for p in parts {
            for (c, pc) in com.iter_mut().zip(p.com) {
                *c += p.mass * pc / mass;
            }
        }
    }
    let mut inertia = [[0.0; 3]; 3];
    for p in parts {
        let d = [p.com[0] - com[0], p.com[1] - com[1], p.com[2] - com[2]];
        let d2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
        for r in 0..3 {
            for c in 0..3 {
                let parallel_axis = if r == c { d2 } else { 0.0 } - d[r] * d[c];
                inertia[r][c] += p.inertia[r][c] + p.mass * parallel_axis;
            }
        }
    }
    BodyInertia {
        mass,
        com,
        mass_com: [mass * com[0], mass * com[1], mass * com[2]],
        inertia_com: [inertia[0][0], inertia[1][1], inertia[2][2], inertia[0][1], inertia[0][2], inertia[1][2]],
        massless: false,
    }
}

/// The six massless joints of the floating base: translations along x, y, z, then rotations
/// about z (yaw), y (pitch), x (roll), each about the previous one's frame.
fn floating_base_joints() -> Vec<Joint> {
    let axes = [Axis::X, Axis::Y, Axis::Z, Axis::Z, Axis::Y, Axis::X];
    axes.into_iter()
        .enumerate()
        .map(|(i, axis)| Joint {
            parent: i.checked_sub(1),
            kind: if i < 3 { JointKind::Prismatic } else { JointKind::Revolute },
            axis,
            origin_rot: ConstRotation::Identity,
            origin_pos: [0.0; 3],
        })
        .collect()
}

fn build(robot: &urdf_rs::Robot, facts: &RawFacts, file: &str, contact_frames: &[&str]) -> Result<Model, ModelError> {
    let err_file = || file.to_string();
    if robot.links.is_empty() {
        return Err(ModelError::Parse { file: err_file(), message: "the robot has no links".into() });
    }
    let mut link_index = HashMap::new();
    for (i, link) in robot.links.iter().enumerate() {
        if link_index.insert(link.name.as_str(), i).is_some() {
            return Err(ModelError::DuplicateLink { file: err_file(), link: link.name.clone() });
        }
    }
    let mut joint_names = HashSet::new();
    let mut parent_joint: Vec<Option<usize>> = vec![None; robot.links.len()];
    let mut child_joints: Vec<Vec<usize>> = vec![Vec::new(); robot.links.len()];
    let mut joint_links = Vec::with_capacity(robot.joints.len());
    for (j, joint) in robot.joints.iter().enumerate() {
        if !joint_names.insert(joint.name.as_str()) {
            return Err(ModelError::DuplicateJoint { file: err_file(), joint: joint.name.clone() });
        }
        let lookup = |name: &str| {
            link_index.get(name).copied().ok_or_else(|| ModelError::UndefinedLink {
                file: err_file(),
                joint: joint.name.clone(),
                link: name.to_string(),
            })
        };
        let (parent, child) = (lookup(&joint.parent.link)?, lookup(&joint.child.link)?);
        if let Some(first) = parent_joint[child] {
            return Err(ModelError::TwoParents {
                file: err_file(),
                link: joint.child.link.clone(),
                first: robot.joints[first].name.clone(),
                second: joint.name.clone(),
            });
        }
        if !matches!(
            joint.joint_type,
            urdf_rs::JointType::Fixed
                | urdf_rs::JointType::Revolute
                | urdf_rs::JointType::Continuous
                | urdf_rs::JointType::Prismatic
        ) {
            return Err(ModelError::UnsupportedJoint {
                file: err_file(),
                joint: joint.name.clone(),
                kind: type_name(&joint.joint_type).to_string(),
            });
        }
        if joint.mimic.is_some() {
            return Err(ModelError::UnsupportedJoint {
                file: err_file(),
                joint: joint.name.clone(),
                kind: format!("{} with <mimic>", type_name(&joint.joint_type)),
            });
        }
        parent_joint[child] = Some(j);
        child_joints[parent].push(j);
        joint_links.push((parent, child));
    }
    let roots: Vec<usize> = (0..robot.links.len()).filter(|&l| parent_joint[l].is_none()).collect();
    let root = match roots.as_slice() {
        [] => return Err(ModelError::Cycle { file: err_file(), link: robot.links[0].name.clone() }),
        [root] => *root,
        _ => {
            let names: Vec<&str> = roots.iter().map(|&l| robot.links[l].name.as_str()).collect();
            return Err(ModelError::SeveralRoots { file: err_file(), roots: names.join(", ") });
        }
    };

    // Walk the tree from the root: merge fixed joints, open a body at each moving joint.
    let mut sites: Vec<Option<LinkSite>> = (0..robot.links.len()).map(|_| None).collect();
    sites[root] = Some(LinkSite { body: 0, placement: Placement::IDENTITY });
    // Per body: its link and (for all but the root) its URDF joint and the joint's placement in
    // the parent body frame.
    let mut body_link = vec![root];
    let mut body_joint: Vec<Option<(usize, usize, Placement)>> = vec![None];
    let mut stack = vec![root];
    while let Some(link) = stack.pop() {
        let (body, placement) = {
            let site = sites[link].as_ref().expect("visited links have a site");
            (site.body, site.placement.clone())
        };
        for &j in child_joints[link].iter().rev() {
            let joint = &robot.joints[j];
            let child = joint_links[j].1;
            let at_joint = placement.then(&Placement::from_pose(&joint.origin));
            let site = if joint.joint_type == urdf_rs::JointType::Fixed {
                LinkSite { body, placement: at_joint }
            } else {
                body_link.push(child);
                body_joint.push(Some((j, body, at_joint)));
                LinkSite { body: body_link.len() - 1, placement: Placement::IDENTITY }
            };
            sites[child] = Some(site);
            stack.push(child);
        }
    }
    if let Some(unreached) = sites.iter().position(Option::is_none) {
        return Err(ModelError::Cycle { file: err_file(), link: robot.links[unreached].name.clone() });
    }
    let sites: Vec<LinkSite> = sites.into_iter().map(|s| s.expect("all links reached")).collect();

    // Coordinate order: the moving joints in document order, made topological where a child's
    // joint is listed before its parent's (a stable topological sort).
    let nbodies = body_link.len();
    let mut order = vec![0usize]; // bodies, root first
    let mut placed = vec![false; nbodies];
    placed[0] = true;
    let mut by_document: Vec<usize> = (1..nbodies).collect();
    by_document.sort_by_key(|&b| body_joint[b].as_ref().map(|(j, _, _)| *j));
    while order.len() < nbodies {
        for &b in &by_document {
            let parent_body = body_joint[b].as_ref().map(|(_, p, _)| *p).expect("non-root bodies have a joint");
            if !placed[b] && placed[parent_body] {
                placed[b] = true;
                order.push(b);
            }
        }
    }
    let mut rank = vec![0usize; nbodies];
    for (r, &b) in order.iter().enumerate() {
        rank[b] = r;
    }

    // Inertias, lumped per body.
    let mut parts: Vec<Vec<LumpedInertia>> = (0..nbodies).map(|_| Vec::new()).collect();
    for (l, link) in robot.links.iter().enumerate() {
        if facts.links_with_inertial.contains(&link.name) {
            parts[sites[l].body].push(link_inertia(link, &sites[l].placement, file)?);
        }
    }
    for (b, p) in parts.iter().enumerate() {
        if p.is_empty() {
            let carrier = match &body_joint[b] {
                Some((j, _, _)) => format!("joint `{}`", robot.joints[*j].name),
                None => "the floating base".to_string(),
            };
            return Err(ModelError::MissingInertia {
                file: err_file(),
                link: robot.links[body_link[b]].name.clone(),
                carrier,
            });
        }
    }

    let mut joints = floating_base_joints();
    let mut inertias: Vec<BodyInertia> = (0..BASE_DOF - 1).map(|_| BodyInertia::massless()).collect();
    inertias.push(combine(&parts[0]));
    let mut actuated_joint_names = Vec::new();
    let mut limits = Vec::new();
    let joint_of = |b: usize| rank[b] + BASE_DOF - 1;
    for &b in &order[1..] {
        let (j, parent_body, at_joint) = body_joint[b].as_ref().expect("non-root bodies have a joint");
        let urdf_joint = &robot.joints[*j];
        limits.push(joint_limits(urdf_joint, facts, file)?);
        joints.push(Joint {
            parent: Some(joint_of(*parent_body)),
            kind: if urdf_joint.joint_type == urdf_rs::JointType::Prismatic {
                JointKind::Prismatic
            } else {
                JointKind::Revolute
            },
            axis: Axis::new(joint_axis(urdf_joint, file)?),
            origin_rot: ConstRotation::new(at_joint.rot),
            origin_pos: at_joint.pos,
        });
        inertias.push(combine(&parts[b]));
        actuated_joint_names.push(urdf_joint.name.clone());
    }

    let chain_to = |joint: usize| {
        let mut chain = vec![joint];
        while let Some(p) = joints[*chain.last().expect("non-empty")].parent {
            chain.push(p);
        }
        chain.reverse();
        chain
    };
    let frames: Vec<Frame> = robot
        .links
        .iter()
        .zip(&sites)
        .map(|(link, site)| {
            let body = joint_of(site.body);
            Frame { name: link.name.clone(), body, pos: site.placement.pos, chain: chain_to(body) }
        })
        .collect();
    let frame_by_name: HashMap<String, usize> = frames.iter().enumerate().map(|(i, f)| (f.name.clone(), i)).collect();
    let contacts = contact_frames
        .iter()
        .map(|name| {
            frame_by_name
                .get(*name)
                .copied()
                .ok_or_else(|| ModelError::UnknownContactFrame { file: err_file(), frame: name.to_string() })
        })
        .collect::<Result<Vec<_>, _>>()?;
    let total_mass = inertias.iter().map(|i| i.mass).sum();
    Ok(Model {
        body_names: order.iter().map(|&b| robot.links[body_link[b]].name.clone()).collect(),
        joints,
        inertias,
        frames,
        frame_by_name,
        contacts,
        contact_names: contact_frames.iter().map(|s| s.to_string()).collect(),
        actuated_joint_names,
        limits,
        total_mass,
    })
}
