//! Loading a URDF into a [`Model`]: parsing (urdf-rs, plus a scan of the raw XML for what
//! urdf-rs silently defaults), checking the tree, merging fixed joints and lumping their inertias,
//! and prepending the floating base. Owns [`ModelError`]; never touches mesh paths.

use std::collections::{HashMap, HashSet};
use std::path::Path;

use quick_xml::events::{BytesStart, Event};
use serde::{Deserialize, Serialize};

use super::changes::ModelChange;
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
    /// An attribute is missing, not a number, has the wrong count of numbers, is not finite or
    /// is out of any physical range.
    #[error("{file}: {element}, field `{field}`: {reason}")]
    BadAttribute {
        /// The file.
        file: String,
        /// The link or joint, e.g. "link `trunk`".
        element: String,
        /// The path of the attribute below it, e.g. `inertial.mass.value`.
        field: String,
        /// What is wrong.
        reason: String,
    },
    /// A change of the model ([`ModelChange`]) cannot be applied.
    #[error("{file}: model change {index}, field `{field}`: {reason}")]
    BadChange {
        /// The URDF.
        file: String,
        /// Index of the change in its list.
        index: usize,
        /// The field of the change, e.g. `link` or `payload.mass`.
        field: String,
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

/// The largest mass of one link, kg.
pub const MAX_MASS: f64 = 1e4;

/// The largest moment or product of inertia of one link, kg m^2.
pub const MAX_MOMENT: f64 = 1e4;

/// The largest offset of an `<origin>`, m.
pub const MAX_OFFSET: f64 = 100.0;

/// The joint types of the URDF format (the model supports a subset, checked later).
const JOINT_TYPES: [&str; 7] = ["revolute", "continuous", "prismatic", "fixed", "floating", "planar", "spherical"];

/// Whether an element has an attribute.
fn has_attribute(e: &BytesStart, name: &str) -> bool {
    e.attributes().flatten().any(|a| a.key.as_ref() == name.as_bytes())
}

/// Numeric attributes by element: (element, attribute, how many numbers, required).
const NUMERIC_ATTRIBUTES: &[(&str, &str, usize, bool)] = &[
    ("origin", "xyz", 3, false),
    ("origin", "rpy", 3, false),
    ("mass", "value", 1, true),
    ("inertia", "ixx", 1, true),
    ("inertia", "ixy", 1, true),
    ("inertia", "ixz", 1, true),
    ("inertia", "iyy", 1, true),
    ("inertia", "iyz", 1, true),
    ("inertia", "izz", 1, true),
    ("axis", "xyz", 3, true),
    ("limit", "lower", 1, false),
    ("limit", "upper", 1, false),
    ("limit", "effort", 1, false),
    ("limit", "velocity", 1, false),
    ("dynamics", "damping", 1, false),
    ("dynamics", "friction", 1, false),
    ("box", "size", 3, true),
    ("cylinder", "radius", 1, true),
    ("cylinder", "length", 1, true),
    ("sphere", "radius", 1, true),
    ("capsule", "radius", 1, true),
    ("capsule", "length", 1, true),
    ("mesh", "scale", 3, false),
    ("color", "rgba", 4, false),
    ("mimic", "multiplier", 1, false),
    ("mimic", "offset", 1, false),
    ("safety_controller", "soft_lower_limit", 1, false),
    ("safety_controller", "soft_upper_limit", 1, false),
    ("safety_controller", "k_position", 1, false),
    ("safety_controller", "k_velocity", 1, true),
    ("calibration", "rising", 1, false),
    ("calibration", "falling", 1, false),
];

/// Checks the numeric attributes of one element below a link or joint (`path` is the element's
/// path below it, e.g. `inertial.origin`): each present one holds the right count of finite
/// numbers, required ones are present, offsets are at most [`MAX_OFFSET`].
fn check_numbers(e: &BytesStart, tag: &str, path: &str) -> Result<(), (String, String)> {
    for &(element, attribute, count, required) in NUMERIC_ATTRIBUTES.iter().filter(|a| a.0 == tag) {
        let field = format!("{path}.{attribute}");
        let value = e.attributes().flatten().find(|a| a.key.as_ref() == attribute.as_bytes());
        let Some(value) = value else {
            if required {
                return Err((field, format!("<{element}> has no `{attribute}` attribute")));
            }
            continue;
        };
        let text = value.unescape_value().map(|v| v.into_owned()).unwrap_or_default();
        let numbers: Vec<Option<f64>> = text.split_whitespace().map(|t| t.parse::<f64>().ok()).collect();
        let expected = if count == 1 { "a number".to_string() } else { format!("{count} numbers") };
        if numbers.len() != count || numbers.iter().any(Option::is_none) {
            return Err((field, format!("`{text}` is not {expected}")));
        }
        let numbers: Vec<f64> = numbers.into_iter().flatten().collect();
        if numbers.iter().any(|v| !v.is_finite()) {
            return Err((field, format!("`{text}` is not finite")));
        }
        if tag == "origin" && attribute == "xyz" && numbers.iter().any(|v| v.abs() > MAX_OFFSET) {
            return Err((field, format!("`{text}`: an offset beyond {MAX_OFFSET} m is not a robot's")));
        }
    }
    Ok(())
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

/// Scans the `<link>` and `<joint>` children of `<robot>`: their names and types, every numeric
/// attribute below them ([`check_numbers`]), which links have an `<inertial>` and which
/// attributes each `<limit>` has.
fn scan_raw(xml: &str, file: &str) -> Result<RawFacts, ModelError> {
    let mut reader = quick_xml::Reader::from_str(xml);
    let mut facts = RawFacts { links_with_inertial: HashSet::new(), limit_attributes: HashMap::new() };
    // Tags of the open elements, from `<robot>` down.
    let mut open: Vec<String> = Vec::new();
    // The current depth-1 element: (kind, name, child tags seen directly below it).
    let mut current: Option<(String, String, HashSet<String>)> = None;
    let (mut links, mut joints) = (0usize, 0usize);
    loop {
        let event = reader.read_event().map_err(|e| ModelError::Parse {
            file: file.to_string(),
            message: format!("XML error at byte {}: {e}", reader.error_position()),
        })?;
        let (element, opens) = match &event {
            Event::Start(e) => (e, true),
            Event::Empty(e) => (e, false),
            Event::End(_) => {
                open.pop();
                if open.len() == 1 {
                    finish_element(current.take(), file)?;
                }
                continue;
            }
            Event::Eof => {
                if let Some(tag) = open.last() {
                    return Err(ModelError::Parse {
                        file: file.to_string(),
                        message: format!("the file ends inside <{tag}> (truncated?)"),
                    });
                }
                break;
            }
            _ => continue,
        };
        let tag = String::from_utf8_lossy(element.name().as_ref()).into_owned();
        let depth = open.len();
        if depth == 1 && (tag == "link" || tag == "joint") {
            let index = if tag == "link" { &mut links } else { &mut joints };
            *index += 1;
            let Some(name) = name_attribute(element) else {
                return Err(ModelError::Parse {
                    file: file.to_string(),
                    message: format!("<{tag}> number {index} has no `name` attribute"),
                });
            };
            if tag == "joint" {
                let kind = element.attributes().flatten().find(|a| a.key.as_ref() == b"type");
                let kind = kind.map(|a| String::from_utf8_lossy(&a.value).into_owned());
                if !kind.as_deref().is_some_and(|k| JOINT_TYPES.contains(&k)) {
                    return Err(ModelError::BadAttribute {
                        file: file.to_string(),
                        element: format!("joint `{name}`"),
                        field: "type".into(),
                        reason: match kind {
                            None => "missing".into(),
                            Some(k) => format!("`{k}` is not a URDF joint type ({})", JOINT_TYPES.join(", ")),
                        },
                    });
                }
            }
            current = Some((tag.clone(), name, HashSet::new()));
        } else if depth >= 2 {
            if let Some((kind, name, children)) = &mut current {
                if depth == 2 {
                    children.insert(tag.clone());
                    if kind == "joint" && (tag == "parent" || tag == "child") && !has_attribute(element, "link") {
                        return Err(ModelError::BadAttribute {
                            file: file.to_string(),
                            element: format!("joint `{name}`"),
                            field: format!("{tag}.link"),
                            reason: format!("<{tag}> has no `link` attribute"),
                        });
                    }
                }
                let path: Vec<&str> = open[2..].iter().map(String::as_str).chain([tag.as_str()]).collect();
                check_numbers(element, &tag, &path.join(".")).map_err(|(field, reason)| ModelError::BadAttribute {
                    file: file.to_string(),
                    element: format!("{kind} `{name}`"),
                    field,
                    reason,
                })?;
                if depth == 2 && kind == "link" && tag == "inertial" {
                    facts.links_with_inertial.insert(name.clone());
                } else if depth == 2 && kind == "joint" && tag == "limit" {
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
            open.push(tag);
        } else if depth == 1 {
            finish_element(current.take(), file)?;
        }
    }
    Ok(facts)
}

/// Checks what a finished `<link>` or `<joint>` must contain: a joint its parent and child.
fn finish_element(element: Option<(String, String, HashSet<String>)>, file: &str) -> Result<(), ModelError> {
    let Some((kind, name, children)) = element else { return Ok(()) };
    if kind == "joint" {
        if let Some(missing) = ["parent", "child"].into_iter().find(|c| !children.contains(*c)) {
            return Err(ModelError::Parse {
                file: file.to_string(),
                message: format!("joint `{name}` has no <{missing} link=\"...\"/>"),
            });
        }
    }
    Ok(())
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

/// Where each link ended up: its body (0 = root), its placement in the body frame, and where
/// its inertial is lumped (the placement, but under FROST's reading).
struct LinkSite {
    body: usize,
    placement: Placement,
    inertial_placement: Placement,
}

impl Model {
    /// Loads a URDF file; `contact_frames` name links whose origins are the contact points.
    pub fn from_urdf_file(path: &Path, contact_frames: &[&str]) -> Result<Model, ModelError> {
        Model::from_urdf_file_with_changes(path, contact_frames, &[], UrdfReading::Exact)
    }

    /// Loads a URDF file read as `reading` says, with `changes` applied, in order, to its
    /// inertials (the file itself is only read).
    pub fn from_urdf_file_with_changes(
        path: &Path,
        contact_frames: &[&str],
        changes: &[ModelChange],
        reading: UrdfReading,
    ) -> Result<Model, ModelError> {
        let file = path.display().to_string();
        let xml = std::fs::read_to_string(path).map_err(|source| ModelError::Io { file: file.clone(), source })?;
        Model::from_urdf_str_with_changes(&xml, &file, contact_frames, changes, reading)
    }

    /// Loads URDF text; `source_name` names it in errors.
    pub fn from_urdf_str(xml: &str, source_name: &str, contact_frames: &[&str]) -> Result<Model, ModelError> {
        Model::from_urdf_str_with_changes(xml, source_name, contact_frames, &[], UrdfReading::Exact)
    }

    /// Loads URDF text read as `reading` says, with `changes` applied, in order, to its
    /// inertials (after the reading's rounding, as FROST reads a variant's own file).
    pub fn from_urdf_str_with_changes(
        xml: &str,
        source_name: &str,
        contact_frames: &[&str],
        changes: &[ModelChange],
        reading: UrdfReading,
    ) -> Result<Model, ModelError> {
        let file = source_name.to_string();
        let facts = scan_raw(xml, &file)?;
        let mut robot = urdf_rs::read_from_string(xml)
            .map_err(|e| ModelError::Parse { file: file.clone(), message: e.to_string() })?;
        if reading == UrdfReading::Frost {
            round_as_frost_reads(&mut robot);
        }
        let payloads = apply_changes(&mut robot, &facts, changes, &file)?;
        build(&robot, &facts, &file, contact_frames, &payloads, reading)
    }
}

/// How a URDF's numbers become the model's.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "cli", derive(clap::ValueEnum))]
#[serde(rename_all = "snake_case")]
pub enum UrdfReading {
    /// Every number as the file writes it.
    #[default]
    Exact,
    /// As the authors' FROST reads a URDF (their models): `ros_load_urdf` rounds every link's
    /// mass, centre of mass and inertia entries and every joint's origin to 5 decimals (its
    /// default `N`); merging a fixed joint lumps the child's mass at the origin of the link it
    /// hangs from (the joint's offset is dropped: the A1's feet sit at their calf joints); each
    /// body's centre of mass and inertia about it are then rounded to 6 decimals. Measured:
    /// the mass matrix of the authors' A1 read so equals the one FROST generated for them
    /// (their repository's `Gaits/A1_Model/gen`) to 7e-15. Joint rotations stay exact (the
    /// A1's joints have none).
    Frost,
}

/// FROST's `ros_load_urdf` decimals.
const FROST_URDF_DECIMALS: i32 = 5;
/// The decimals of FROST's bodies after fixed joints are merged.
const FROST_LUMPED_DECIMALS: i32 = 6;

/// `x` rounded to `decimals` places, halves away from zero (MATLAB's `round(x, N)`).
fn round_to(x: f64, decimals: i32) -> f64 {
    let scale = 10f64.powi(decimals);
    (x * scale).round() / scale
}

/// Rounds what FROST's `ros_load_urdf` rounds: every inertial's numbers and every joint's origin.
fn round_as_frost_reads(robot: &mut urdf_rs::Robot) {
    let round = |x: &mut f64| *x = round_to(*x, FROST_URDF_DECIMALS);
    for link in &mut robot.links {
        let inertial = &mut link.inertial;
        round(&mut inertial.mass.value);
        inertial.origin.xyz.0.iter_mut().for_each(round);
        let i = &mut inertial.inertia;
        for entry in [&mut i.ixx, &mut i.ixy, &mut i.ixz, &mut i.iyy, &mut i.iyz, &mut i.izz] {
            round(entry);
        }
    }
    for joint in &mut robot.joints {
        joint.origin.xyz.0.iter_mut().for_each(round);
    }
}

/// A payload fixed to a link: the link's index and the payload in the link's frame.
struct LinkPayload {
    link: usize,
    part: LumpedInertia,
}

/// Applies `changes` in order to the links' inertials of `robot`; returns the payloads. Each
/// change's numbers are checked ([`ModelChange::check`]), its link must exist, and an edited
/// inertial must still be one ([`link_inertia`]'s checks).
fn apply_changes(
    robot: &mut urdf_rs::Robot,
    facts: &RawFacts,
    changes: &[ModelChange],
    file: &str,
) -> Result<Vec<LinkPayload>, ModelError> {
    let mut payloads = Vec::new();
    for (index, change) in changes.iter().enumerate() {
        let bad = |field: &str, reason: String| ModelError::BadChange {
            file: file.to_string(),
            index,
            field: field.to_string(),
            reason,
        };
        change.check().map_err(|(field, reason)| bad(&field, reason))?;
        let link = robot
            .links
            .iter()
            .position(|l| l.name == change.link)
            .ok_or_else(|| bad("link", format!("the model has no link `{}`", change.link)))?;
        if let Some(payload) = &change.payload {
            let inertia = payload.inertia.map(|i| i.matrix()).unwrap_or([[0.0; 3]; 3]);
            payloads
                .push(LinkPayload { link, part: LumpedInertia { mass: payload.mass, com: payload.position, inertia } });
            continue;
        }
        if !facts.links_with_inertial.contains(&change.link) {
            return Err(bad(
                "link",
                format!("link `{}` has no <inertial> to change (fix a payload to it instead)", change.link),
            ));
        }
        let inertial = &mut robot.links[link].inertial;
        if let Some(shift) = change.com_shift {
            for (x, d) in inertial.origin.xyz.0.iter_mut().zip(shift) {
                *x += d;
            }
        }
        if let Some(com) = change.com {
            inertial.origin.xyz.0 = com;
        }
        if let Some(mass) = change.mass {
            inertial.mass.value = mass;
        }
        if let Some(i) = change.inertia {
            inertial.inertia =
                urdf_rs::Inertia { ixx: i.ixx, ixy: i.ixy, ixz: i.ixz, iyy: i.iyy, iyz: i.iyz, izz: i.izz };
        }
        link_inertia(&robot.links[link], &Placement::IDENTITY, file).map_err(|e| match e {
            ModelError::BadInertia { reason, .. } => bad(change.inertial_field(), reason),
            other => other,
        })?;
    }
    Ok(payloads)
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
    if i.mass.value > MAX_MASS {
        return Err(bad(&format!("mass {:e} kg is beyond {MAX_MASS:e} kg, not a robot's link", i.mass.value)));
    }
    if m.ixx < 0.0 || m.iyy < 0.0 || m.izz < 0.0 {
        return Err(bad("negative principal moment"));
    }
    if values[1..].iter().any(|v| v.abs() > MAX_MOMENT) {
        return Err(bad(&format!("an inertia entry is beyond {MAX_MOMENT} kg m^2, not a robot's link")));
    }
    let tensor = [[m.ixx, m.ixy, m.ixz], [m.ixy, m.iyy, m.iyz], [m.ixz, m.iyz, m.izz]];
    check_inertia_tensor(&tensor, i.mass.value).map_err(|reason| bad(&reason))?;
    let local = Placement::from_pose(&i.origin);
    let placed = site.then(&local);
    let inertia = mat_mul(&mat_mul(&placed.rot, &tensor), &transpose(&placed.rot));
    Ok(LumpedInertia { mass: i.mass.value, com: placed.pos, inertia })
}

/// A link's rotational inertia about its centre of mass: all zero (a point mass, or a link with
/// no mass), or positive definite with principal moments that satisfy the triangle inequality
/// (`I_a + I_b >= I_c`, which every real mass distribution does); a massless link has none.
pub(super) fn check_inertia_tensor(tensor: &Mat3, mass: f64) -> Result<(), String> {
    if tensor.iter().flatten().all(|v| *v == 0.0) {
        return Ok(());
    }
    if mass == 0.0 {
        return Err("zero mass with a non-zero inertia tensor".into());
    }
    let matrix = nalgebra::Matrix3::from_fn(|r, c| tensor[r][c]);
    let mut moments: Vec<f64> = matrix.symmetric_eigenvalues().iter().copied().collect();
    moments.sort_by(f64::total_cmp);
    let trace = moments.iter().sum::<f64>();
    if moments[0] <= 0.0 {
        return Err(format!("inertia tensor is not positive definite (principal moments {moments:?})"));
    }
    if moments[0] + moments[1] < moments[2] - 1e-9 * trace {
        return Err(format!(
            "principal moments {moments:?} violate the triangle inequality ({} + {} < {})",
            moments[0], moments[1], moments[2]
        ));
    }
    Ok(())
}

/// Combines the inertias of the links of one body into one; FROST's reading then rounds the
/// centre of mass and the inertia about it (computed about the exact centre, as FROST does).
fn combine(parts: &[LumpedInertia], reading: UrdfReading) -> BodyInertia {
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
    if reading == UrdfReading::Frost {
        com = com.map(|c| round_to(c, FROST_LUMPED_DECIMALS));
        inertia = inertia.map(|row| row.map(|v| round_to(v, FROST_LUMPED_DECIMALS)));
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

fn build(
    robot: &urdf_rs::Robot,
    facts: &RawFacts,
    file: &str,
    contact_frames: &[&str],
    payloads: &[LinkPayload],
    reading: UrdfReading,
) -> Result<Model, ModelError> {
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
    sites[root] = Some(LinkSite { body: 0, placement: Placement::IDENTITY, inertial_placement: Placement::IDENTITY });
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
                let inertial_placement = match reading {
                    UrdfReading::Exact => at_joint.clone(),
                    // FROST's merge of a fixed child drops the joint's offset from the child's
                    // centre of mass: it is lumped at the origin of the link it hangs from.
                    UrdfReading::Frost => {
                        placement.then(&Placement { rot: rpy_matrix(joint.origin.rpy.0), pos: [0.0; 3] })
                    }
                };
                LinkSite { body, placement: at_joint, inertial_placement }
            } else {
                body_link.push(child);
                body_joint.push(Some((j, body, at_joint)));
                let identity = Placement::IDENTITY;
                LinkSite { body: body_link.len() - 1, placement: identity.clone(), inertial_placement: identity }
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
            parts[sites[l].body].push(link_inertia(link, &sites[l].inertial_placement, file)?);
        }
    }
    for payload in payloads {
        let site = &sites[payload.link];
        let p = &payload.part;
        let com = site.placement.then(&Placement { rot: IDENTITY, pos: p.com }).pos;
        let inertia = mat_mul(&mat_mul(&site.placement.rot, &p.inertia), &transpose(&site.placement.rot));
        parts[site.body].push(LumpedInertia { mass: p.mass, com, inertia });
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
    inertias.push(combine(&parts[0], reading));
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
        inertias.push(combine(&parts[b], reading));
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
