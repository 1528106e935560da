//! The controller's gait library (`library.json` of a study): for each gait, design variant and
//! speed, each domain's duration, the Bezier coefficients of all actuated joints of the full robot
//! (the paper's form, what a controller tracks), the feed-forward joint torques and the forces of
//! the stance groups; and [`Evaluator`], which turns it into references for a controller at any
//! (speed, time) of a gait's feasible range.
//!
//! A sagittal solution holds polynomials of its reduced joints (a thigh and a calf per leg pair);
//! the library lifts them onto every joint of the model (left legs copy right legs, the hips held
//! at 0 get zero rows), so each domain carries a `joints x (order + 1)` matrix, 12 x 6 for the A1.
//! Torques and forces are kept as the solution has them, at its collocation points (knots and
//! midpoints alternating), and read between them by the quadratic through knot, midpoint and knot
//! that Hermite-Simpson collocation implies for its controls: at the points the values are the
//! solution's own, and a Bezier fit would smooth away the jumps a torque may make at a knot.
//!
//! Between two library speeds `v0 < v < v1` the reference is the paper's B(v): Bezier
//! coefficients, domain durations, torques and forces linear in speed between the two points (the
//! torques and forces of each point evaluated at the phase first). Time is taken modulo the
//! interpolated stride; velocities and accelerations follow from the interpolated polynomial by the
//! chain rule with the interpolated domain duration. Limits, each an error rather than a guess:
//! only speeds inside the gait's feasible range (the connected run of study speeds around the seed
//! where every speed has a solution) are evaluated, so no interpolation spans a speed that failed;
//! every point of the range must have the same domains and stance sets; a library written by an
//! earlier version (without torques and forces) loads but gives no evaluator.
//!
//! ```no_run
//! use gaitopt::library::GaitLibrary;
//! let library = GaitLibrary::load(std::path::Path::new("study/library.json")).unwrap();
//! let bounding = library.evaluator("BG", "nominal").unwrap();
//! let mut reference = bounding.reference();
//! for tick in 0..1000 {
//!     bounding.evaluate(2.05, tick as f64 * 1e-3, &mut reference).unwrap();
//!     // track reference.positions, reference.velocities; feed reference.torques forward
//! }
//! println!("domain {} at phase {:.3}", bounding.domain_name(reference.domain), reference.phase);
//! ```

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::model::{Model, BASE_DOF};
use crate::problem::{Problem, ProblemError};
use crate::solution::SolutionFile;
use crate::study::spec::NOMINAL;
use crate::transcription::bezier::{COEFFICIENTS, ORDER};
use crate::verify::{mirror_of_coordinates, CoordinateLift, VerifyError};

/// Two library speeds closer than this are one speed, and a requested speed this far outside
/// the feasible range is taken as its end, m/s.
const SPEED_TOLERANCE: f64 = 1e-9;

/// How far the first and last collocation points of a domain may lie from phases 0 and 1.
const PHASE_TOLERANCE: f64 = 1e-9;
/// The numbers of components a library force may have: (x, z) sagittal, (x, y, z) in 3-D.
const FORCE_COMPONENTS: [usize; 2] = [2, 3];

/// A gait library.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GaitLibrary {
    /// Free text (the study's description).
    pub description: String,
    /// One entry per gait.
    pub gaits: Vec<GaitEntry>,
}

/// The library of one gait on one design variant.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GaitEntry {
    /// Gait name, e.g. `BG`.
    pub gait: String,
    /// The study's design variant (`nominal` for the unchanged robot, and in files of earlier
    /// versions).
    #[serde(default = "nominal")]
    pub variant: String,
    /// The rows of every Bezier matrix and the columns of the torques: the model's actuated
    /// joints, in URDF order.
    pub joints: Vec<String>,
    /// The gait's contact groups, e.g. `front`, `hind` (empty in files of earlier versions).
    #[serde(default)]
    pub groups: Vec<String>,
    /// The connected run of speeds around the study's seed where a solution was found, m/s.
    pub feasible_range: Option<[f64; 2]>,
    /// One point per speed with a solution, by speed.
    pub points: Vec<LibraryPoint>,
}

/// The gait at one speed.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LibraryPoint {
    /// Average speed, m/s.
    pub speed: f64,
    /// Cost of transport.
    pub cost_of_transport: f64,
    /// Stride time, s.
    pub stride_time: f64,
    /// The solution file it came from, relative to the library file.
    pub solution: String,
    /// The domains of the cycle, in order.
    pub domains: Vec<LibraryDomain>,
}

/// One domain of a library point.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LibraryDomain {
    /// Domain name.
    pub name: String,
    /// Contact groups in stance.
    pub stance: Vec<String>,
    /// Duration, s.
    pub duration: f64,
    /// `bezier[j][k]`: coefficient `k` of joint `joints[j]` over the domain's phase 0..1.
    pub bezier: Vec<Vec<f64>>,
    /// Phase of each collocation point of the solution, 0 to 1 (knots and midpoints
    /// alternating; empty in files of earlier versions).
    #[serde(default)]
    pub phases: Vec<f64>,
    /// `torques[k][j]`: torque of joint `joints[j]` at point `k`, N m (0 on the joints the
    /// sagittal model holds at 0, the hips).
    #[serde(default)]
    pub torques: Vec<Vec<f64>>,
    /// `forces[k][g]`: the world force on stance group `stance[g]` at point `k`, shared equally
    /// by its feet, N: forward x and vertical z for a sagittal gait, x, y and z for a 3-D one.
    #[serde(default)]
    pub forces: Vec<Vec<Vec<f64>>>,
}

/// Why a gait library could not be read, built or evaluated.
#[derive(Debug, thiserror::Error)]
pub enum LibraryError {
    /// The file could not be read.
    #[error("{file}: cannot read: {reason}")]
    Read {
        /// The file.
        file: PathBuf,
        /// The cause.
        reason: String,
    },
    /// A field of the library is malformed or inconsistent with the rest of it.
    #[error("{}field `{field}`: {reason}", file.as_ref().map(|f| format!("{}: ", f.display())).unwrap_or_default())]
    Field {
        /// The file, when the library was read from one.
        file: Option<PathBuf>,
        /// Path of the field, e.g. `gaits[0].points[3].domains[1].bezier[2]`.
        field: String,
        /// What is wrong.
        reason: String,
    },
    /// The library has no entry of this gait and variant.
    #[error("the library has no gait `{gait}` on variant `{variant}` (it has {available})")]
    UnknownGait {
        /// The gait asked for.
        gait: String,
        /// The variant asked for.
        variant: String,
        /// The gait/variant pairs it has.
        available: String,
    },
    /// The entry cannot give references at all.
    #[error("gait {gait} on variant {variant}: {reason}")]
    NoReferences {
        /// The gait.
        gait: String,
        /// The variant.
        variant: String,
        /// Why.
        reason: String,
    },
    /// A speed outside the gait's feasible range, or not a number.
    #[error("gait {gait} on variant {variant}: speed {speed} m/s is outside the feasible range {:.3} to {:.3} m/s", range[0], range[1])]
    SpeedOutOfRange {
        /// The gait.
        gait: String,
        /// The variant.
        variant: String,
        /// The speed asked for.
        speed: f64,
        /// The feasible range, m/s.
        range: [f64; 2],
    },
    /// A time that is not a finite number.
    #[error("time {time} s is not a finite number")]
    BadTime {
        /// The time asked for.
        time: f64,
    },
    /// The problem of the solutions could not be loaded (building a library).
    #[error(transparent)]
    Problem(#[from] ProblemError),
    /// A solution does not fit its problem's model (building a library).
    #[error(transparent)]
    Solution(#[from] VerifyError),
}

/// Turns solutions of one problem into library points: the model and contact groups that lift
/// the reduced joints onto every joint.
pub struct Lifter {
    model: Model,
    groups: Vec<crate::gait::ContactGroup>,
    /// For a mirrored half stride, the group each group becomes in the mirror image.
    mirror: Option<Vec<usize>>,
}

impl GaitLibrary {
    /// Reads a library file and checks its shapes (every error names the file and the field).
    pub fn load(path: &Path) -> Result<GaitLibrary, LibraryError> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| LibraryError::Read { file: path.to_path_buf(), reason: e.to_string() })?;
        let de = &mut serde_json::Deserializer::from_str(&text);
        let library: GaitLibrary = serde_path_to_error::deserialize(de).map_err(|e| LibraryError::Field {
            file: Some(path.to_path_buf()),
            field: e.path().to_string(),
            reason: e.inner().to_string(),
        })?;
        library.check().map_err(|e| match e {
            LibraryError::Field { field, reason, .. } => {
                LibraryError::Field { file: Some(path.to_path_buf()), field, reason }
            }
            other => other,
        })?;
        Ok(library)
    }

    /// Writes it as JSON (atomically, see [`crate::solution::write_atomically`]).
    pub fn save(&self, path: &Path) -> std::io::Result<()> {
        crate::solution::write_atomically(path, self.to_json().as_bytes())
    }

    /// The library as pretty JSON (the file's content).
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).expect("a library serializes")
    }

    /// Checks the shapes: matrices of `joints x 6` finite numbers, positive durations, and where
    /// present as many phases, torque rows and force rows as points, one torque per joint and one
    /// force per stance group.
    pub fn check(&self) -> Result<(), LibraryError> {
        (0..self.gaits.len()).try_for_each(|e| self.check_entry(e))
    }

    /// The entry of a gait on the unchanged robot (variant `nominal`).
    pub fn gait(&self, name: &str) -> Option<&GaitEntry> {
        self.entry(name, NOMINAL)
    }

    /// The entry of a gait on a design variant of the study.
    pub fn entry(&self, gait: &str, variant: &str) -> Option<&GaitEntry> {
        self.gaits.iter().find(|g| g.gait == gait && g.variant == variant)
    }

    /// The point of a gait on the unchanged robot nearest a speed.
    pub fn nearest(&self, gait: &str, speed: f64) -> Option<&LibraryPoint> {
        self.gait(gait)?.points.iter().min_by(|a, b| (a.speed - speed).abs().total_cmp(&(b.speed - speed).abs()))
    }

    /// The entry of a gait on a design variant, or [`LibraryError::UnknownGait`] listing the
    /// gait/variant pairs the library holds.
    pub fn require(&self, gait: &str, variant: &str) -> Result<&GaitEntry, LibraryError> {
        Ok(&self.gaits[self.index_of(gait, variant)?])
    }

    /// The evaluator of a gait on a design variant (`nominal`: the unchanged robot).
    pub fn evaluator(&self, gait: &str, variant: &str) -> Result<Evaluator, LibraryError> {
        let e = self.index_of(gait, variant)?;
        self.check_entry(e)?;
        Evaluator::new(&self.gaits[e])
    }

    fn index_of(&self, gait: &str, variant: &str) -> Result<usize, LibraryError> {
        self.gaits.iter().position(|g| g.gait == gait && g.variant == variant).ok_or_else(|| {
            LibraryError::UnknownGait {
                gait: gait.into(),
                variant: variant.into(),
                available: if self.gaits.is_empty() {
                    "none".into()
                } else {
                    self.gaits.iter().map(|g| format!("{}/{}", g.gait, g.variant)).collect::<Vec<_>>().join(", ")
                },
            }
        })
    }

    /// The shape checks of entry `e`, its fields named from the library's root.
    fn check_entry(&self, e: usize) -> Result<(), LibraryError> {
        self.gaits[e].check().map_err(|(field, reason)| LibraryError::Field {
            file: None,
            field: format!("gaits[{e}]{field}"),
            reason,
        })
    }
}

fn nominal() -> String {
    NOMINAL.to_string()
}

/// A field (relative path, e.g. `.points[2].speed`) and what is wrong with it.
type FieldError = (String, String);

fn all_finite(values: &[f64]) -> bool {
    values.iter().all(|v| v.is_finite())
}

impl GaitEntry {
    fn check(&self) -> Result<(), FieldError> {
        if let Some([lo, hi]) = self.feasible_range {
            if !(lo.is_finite() && hi.is_finite() && lo <= hi) {
                return Err((".feasible_range".into(), format!("[{lo}, {hi}] is no range of speeds")));
            }
        }
        for (p, point) in self.points.iter().enumerate() {
            let at = |field: &str| format!(".points[{p}]{field}");
            if !(point.speed.is_finite() && point.stride_time.is_finite() && point.stride_time > 0.0) {
                return Err((
                    at(""),
                    format!(
                        "speed {} and stride time {} must be finite, the stride positive",
                        point.speed, point.stride_time
                    ),
                ));
            }
            if point.domains.is_empty() {
                return Err((at(".domains"), "a point needs at least one domain".into()));
            }
            for (d, domain) in point.domains.iter().enumerate() {
                domain.check(self).map_err(|(field, reason)| (at(&format!(".domains[{d}]{field}")), reason))?;
            }
        }
        Ok(())
    }
}

impl LibraryDomain {
    fn check(&self, entry: &GaitEntry) -> Result<(), FieldError> {
        if !(self.duration.is_finite() && self.duration > 0.0) {
            return Err((".duration".into(), format!("{} is not a positive duration", self.duration)));
        }
        if self.bezier.len() != entry.joints.len() {
            return Err((".bezier".into(), format!("{} rows for {} joints", self.bezier.len(), entry.joints.len())));
        }
        for (j, row) in self.bezier.iter().enumerate() {
            if row.len() != COEFFICIENTS || !all_finite(row) {
                return Err((
                    format!(".bezier[{j}]"),
                    format!("needs {COEFFICIENTS} finite coefficients, has {row:?}"),
                ));
            }
        }
        let points = self.phases.len();
        if self.torques.len() != points || self.forces.len() != points {
            return Err((
                ".torques".into(),
                format!(
                    "{points} phases, {} torque rows and {} force rows: one of each per point",
                    self.torques.len(),
                    self.forces.len()
                ),
            ));
        }
        if points == 0 {
            return Ok(());
        }
        if points < 3 || points % 2 == 0 {
            return Err((
                ".phases".into(),
                format!("{points} points: knots and midpoints alternate, at least one interval"),
            ));
        }
        let ordered = self.phases.windows(2).all(|w| w[0] < w[1]);
        let ends = self.phases[0].abs() < PHASE_TOLERANCE && (self.phases[points - 1] - 1.0).abs() < PHASE_TOLERANCE;
        if !all_finite(&self.phases) || !ordered || !ends {
            return Err((".phases".into(), "must rise strictly from 0 to 1".into()));
        }
        for (k, row) in self.torques.iter().enumerate() {
            if row.len() != entry.joints.len() || !all_finite(row) {
                return Err((
                    format!(".torques[{k}]"),
                    format!("needs {} finite torques, one per joint", entry.joints.len()),
                ));
            }
        }
        let components = self.forces.iter().flatten().map(Vec::len).next().unwrap_or(2);
        for (k, row) in self.forces.iter().enumerate() {
            let sized = FORCE_COMPONENTS.contains(&components) && row.iter().all(|f| f.len() == components);
            if row.len() != self.stance.len() || !sized || !row.iter().all(|f| all_finite(f)) {
                return Err((
                    format!(".forces[{k}]"),
                    format!(
                        "needs {} finite forces, one per stance group, each of 2 (x, z) or 3 (x, y, z) components \
                         like every other",
                        self.stance.len()
                    ),
                ));
            }
        }
        for (g, name) in self.stance.iter().enumerate() {
            if !entry.groups.contains(name) {
                return Err((
                    format!(".stance[{g}]"),
                    format!("`{name}` is not one of the gait's groups {:?}", entry.groups),
                ));
            }
        }
        Ok(())
    }
}

impl Lifter {
    /// The lifter of `problem`'s solutions (loads its model).
    pub fn new(problem: &Problem) -> Result<Lifter, LibraryError> {
        let model = problem.contact_model()?;
        Ok(Lifter { model, groups: problem.gait().groups.clone(), mirror: problem.gait().mirror.clone() })
    }

    /// The rows of the Bezier matrices: the model's actuated joints, in URDF order.
    pub fn joints(&self) -> &[String] {
        self.model.actuated_joint_names()
    }

    /// The names of the problem's contact groups.
    pub fn groups(&self) -> Vec<String> {
        self.groups.iter().map(|g| g.name.clone()).collect()
    }

    /// The library point of a solution (`name`: its file, relative to the library).
    pub fn point(&self, solution: &SolutionFile, name: &str) -> Result<LibraryPoint, LibraryError> {
        let lift = CoordinateLift::new(&self.model, &solution.coordinates, &solution.joints, &self.groups)?;
        let bezier_coords = lift.joint_coordinates();
        let mismatch = |field: String, reason: String| LibraryError::Solution(VerifyError::Mismatch { field, reason });
        let mut domains = Vec::new();
        for (d, domain) in solution.domains.iter().enumerate() {
            if domain.bezier.len() != bezier_coords.len() {
                let reason = format!("{} rows for {} joints", domain.bezier.len(), bezier_coords.len());
                return Err(mismatch(format!("domains[{d}].bezier"), reason));
            }
            let order = domain.bezier.first().map_or(0, Vec::len);
            let mut bezier = vec![vec![0.0; order]; self.joints().len()];
            for k in 0..order {
                let mut r = vec![0.0; lift.dim()];
                for (row, &c) in domain.bezier.iter().zip(bezier_coords) {
                    r[c] = row[k];
                }
                for (j, value) in lift.full(&r)[BASE_DOF..].iter().enumerate() {
                    bezier[j][k] = *value;
                }
            }
            let mut forces = Vec::new();
            for (k, point) in domain.points.iter().enumerate() {
                if point.forces.iter().any(|f| !FORCE_COMPONENTS.contains(&f.len())) {
                    let reason = "needs (x, z) or (x, y, z) per group".to_string();
                    return Err(mismatch(format!("domains[{d}].points[{k}].forces"), reason));
                }
                forces.push(point.forces.clone());
            }
            domains.push(LibraryDomain {
                name: domain.name.clone(),
                stance: domain.stance.clone(),
                duration: domain.duration,
                bezier,
                phases: domain.points.iter().map(|p| p.s).collect(),
                torques: domain.points.iter().map(|p| lift.full_torque(&p.tau)[BASE_DOF..].to_vec()).collect(),
                forces,
            });
        }
        if let Some(mirror) = &self.mirror {
            let unfolded = self.mirror_images(&lift, &domains, mirror)?;
            domains.extend(unfolded);
        }
        Ok(LibraryPoint {
            speed: solution.speed,
            cost_of_transport: solution.summary.cost_of_transport,
            stride_time: solution.summary.stride_time,
            solution: name.into(),
            domains,
        })
    }
}

impl Lifter {
    /// The mirror images of a mirrored half stride's library domains (the stride's second half):
    /// each joint's polynomial and torque those of its mirror joint with the mirror's sign, the
    /// stance on the mirrored groups, their forces reflected (y negated).
    fn mirror_images(
        &self,
        lift: &CoordinateLift,
        half: &[LibraryDomain],
        mirror: &[usize],
    ) -> Result<Vec<LibraryDomain>, LibraryError> {
        let legs: Vec<(String, String)> = (0..self.groups.len())
            .map(|g| (self.groups[g].legs[0].clone(), self.groups[mirror[g]].legs[0].clone()))
            .collect();
        let feet: Vec<(String, usize)> =
            self.groups.iter().enumerate().map(|(g, group)| (group.legs[0].clone(), g)).collect();
        let (source, sign) = mirror_of_coordinates(&self.model, lift, &feet, &legs)?;
        // Joint rows are the model's joints, which full coordinates hold after the base.
        let joint = |j: usize| (source[BASE_DOF + j] - BASE_DOF, sign[BASE_DOF + j]);
        let names: Vec<&String> = self.groups.iter().map(|g| &g.name).collect();
        let index = |name: &String| names.iter().position(|n| *n == name).expect("a group of the gait");
        Ok(half
            .iter()
            .map(|d| {
                let mut stance: Vec<usize> = d.stance.iter().map(|g| mirror[index(g)]).collect();
                stance.sort_unstable();
                let rows = |rows: &[Vec<f64>]| -> Vec<Vec<f64>> {
                    (0..rows.len())
                        .map(|j| {
                            let (from, s) = joint(j);
                            rows[from].iter().map(|v| s * v).collect()
                        })
                        .collect()
                };
                let forces = d
                    .forces
                    .iter()
                    .map(|row| {
                        stance
                            .iter()
                            .map(|&h| {
                                let k = d.stance.iter().position(|g| index(g) == mirror[h]).expect("mirrored stance");
                                let mut f = row[k].clone();
                                if f.len() == 3 {
                                    f[1] = -f[1];
                                }
                                f
                            })
                            .collect()
                    })
                    .collect();
                LibraryDomain {
                    name: format!("{}'", d.name),
                    stance: stance.iter().map(|&g| names[g].clone()).collect(),
                    duration: d.duration,
                    bezier: rows(&d.bezier),
                    phases: d.phases.clone(),
                    torques: d
                        .torques
                        .iter()
                        .map(|t| {
                            (0..t.len())
                                .map(|j| {
                                    let (from, s) = joint(j);
                                    s * t[from]
                                })
                                .collect()
                        })
                        .collect(),
                    forces,
                }
            })
            .collect())
    }
}

/// The references of one gait and variant at any speed of its feasible range and any time:
/// the library's points converted once (Bezier coefficients to the power basis, samples checked),
/// so that [`Evaluator::evaluate`] allocates nothing.
#[derive(Clone, Debug)]
pub struct Evaluator {
    gait: String,
    variant: String,
    joints: Vec<String>,
    groups: Vec<String>,
    domain_names: Vec<String>,
    /// Per domain, the group index of each of its stance groups.
    stance: Vec<Vec<usize>>,
    range: [f64; 2],
    /// Components of each force (2 for a sagittal gait, 3 for a 3-D one).
    force_components: usize,
    /// The library's points inside the feasible range, by ascending speed.
    points: Vec<EvaluatorPoint>,
}

/// One library point as the evaluator reads it.
#[derive(Clone, Debug)]
struct EvaluatorPoint {
    speed: f64,
    durations: Vec<f64>,
    /// `power[d][j][k]`: coefficient of `s^k` of joint `j`'s polynomial in domain `d`.
    power: Vec<Vec<[f64; COEFFICIENTS]>>,
    phases: Vec<Vec<f64>>,
    torques: Vec<Vec<Vec<f64>>>,
    forces: Vec<Vec<Vec<Vec<f64>>>>,
}

/// A reference of a gait at one speed and time: where in the cycle, the joints' positions,
/// velocities and accelerations, the feed-forward torques and the contact forces. Made by
/// [`Evaluator::reference`] with its sizes, filled by [`Evaluator::evaluate`].
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Reference {
    /// The speed, m/s.
    pub speed: f64,
    /// The interpolated stride time, s.
    pub stride_time: f64,
    /// The time modulo the stride, s.
    pub time_in_stride: f64,
    /// Index of the domain (see [`Evaluator::domain_name`]).
    pub domain: usize,
    /// The domain's phase, in [0, 1).
    pub phase: f64,
    /// Time since the domain began, s.
    pub time_in_domain: f64,
    /// The domain's interpolated duration, s.
    pub domain_duration: f64,
    /// Joint positions ([`Evaluator::joints`] order), rad.
    pub positions: Vec<f64>,
    /// Joint velocities, rad/s.
    pub velocities: Vec<f64>,
    /// Joint accelerations, rad/s^2.
    pub accelerations: Vec<f64>,
    /// Feed-forward joint torques, N m.
    pub torques: Vec<f64>,
    /// Per contact group ([`Evaluator::groups`] order), the world force on the group, N (forward
    /// x and vertical z for a sagittal gait, x, y and z for a 3-D one); zero in swing.
    pub forces: Vec<Vec<f64>>,
    /// Per contact group, whether it is in stance.
    pub in_stance: Vec<bool>,
}

/// The power-basis coefficients of a Bezier polynomial of order [`ORDER`]:
/// `sum_r a_r C(n, r) s^r (1 - s)^(n - r) = sum_k p_k s^k` with
/// `p_k = C(n, k) sum_{r <= k} (-1)^(k - r) C(k, r) a_r`.
fn power_basis(bezier: &[f64]) -> [f64; COEFFICIENTS] {
    let binomial = |n: usize, r: usize| (0..r).fold(1.0, |acc, i| acc * (n - i) as f64 / (i + 1) as f64);
    let mut power = [0.0; COEFFICIENTS];
    for (k, p) in power.iter_mut().enumerate() {
        let sum: f64 = (0..=k).map(|r| if (k - r) % 2 == 0 { 1.0 } else { -1.0 } * binomial(k, r) * bezier[r]).sum();
        *p = binomial(ORDER, k) * sum;
    }
    power
}

/// The first index and the weights of the quadratic through the three points (knot, midpoint,
/// knot) of the interval of `phases` that holds `s`.
fn quadratic_weights(phases: &[f64], s: f64) -> (usize, [f64; 3]) {
    let above = phases.partition_point(|&p| p <= s);
    let first = (above.saturating_sub(1) / 2 * 2).min(phases.len() - 3);
    let [x0, x1, x2] = [phases[first], phases[first + 1], phases[first + 2]];
    let weights = [
        (s - x1) * (s - x2) / ((x0 - x1) * (x0 - x2)),
        (s - x0) * (s - x2) / ((x1 - x0) * (x1 - x2)),
        (s - x0) * (s - x1) / ((x2 - x0) * (x2 - x1)),
    ];
    (first, weights)
}

impl Evaluator {
    fn new(entry: &GaitEntry) -> Result<Evaluator, LibraryError> {
        let refuse = |reason: String| LibraryError::NoReferences {
            gait: entry.gait.clone(),
            variant: entry.variant.clone(),
            reason,
        };
        let range = entry.feasible_range.ok_or_else(|| refuse("the library has no feasible range".into()))?;
        let mut inside: Vec<&LibraryPoint> = entry
            .points
            .iter()
            .filter(|p| p.speed >= range[0] - SPEED_TOLERANCE && p.speed <= range[1] + SPEED_TOLERANCE)
            .collect();
        inside.sort_by(|a, b| a.speed.total_cmp(&b.speed));
        let (Some(first), Some(last)) = (inside.first(), inside.last()) else {
            return Err(refuse(format!("no point lies in the feasible range {range:?} m/s")));
        };
        if (first.speed - range[0]).abs() > SPEED_TOLERANCE || (last.speed - range[1]).abs() > SPEED_TOLERANCE {
            return Err(refuse(format!(
                "the points span {} to {} m/s, not the feasible range {range:?} m/s",
                first.speed, last.speed
            )));
        }
        if let Some(w) = inside.windows(2).find(|w| w[1].speed - w[0].speed < SPEED_TOLERANCE) {
            return Err(refuse(format!("two points at {} m/s", w[0].speed)));
        }
        if entry.groups.is_empty() || first.domains.iter().any(|d| d.phases.is_empty()) {
            return Err(refuse(
                "the library has no torques and forces (written by an earlier gaitopt): make it anew from its study \
                 directory (`gaitopt study --merge`)"
                    .into(),
            ));
        }
        let domain_names: Vec<String> = first.domains.iter().map(|d| d.name.clone()).collect();
        let stance_names: Vec<&Vec<String>> = first.domains.iter().map(|d| &d.stance).collect();
        for point in &inside {
            let stance: Vec<&Vec<String>> = point.domains.iter().map(|d| &d.stance).collect();
            if point.domains.iter().map(|d| &d.name).ne(domain_names.iter()) || stance != stance_names {
                return Err(refuse(format!(
                    "the point at {} m/s has other domains or stance sets than the one at {} m/s",
                    point.speed, first.speed
                )));
            }
            if point.domains.iter().any(|d| d.phases.is_empty()) {
                return Err(refuse(format!("the point at {} m/s has no torques and forces", point.speed)));
            }
        }
        let stance = stance_names
            .iter()
            .map(|s| s.iter().map(|g| entry.groups.iter().position(|n| n == g).expect("checked")).collect())
            .collect();
        let components: Vec<usize> =
            inside.iter().flat_map(|p| &p.domains).flat_map(|d| d.forces.iter().flatten()).map(Vec::len).collect();
        let force_components = components.first().copied().unwrap_or(2);
        if components.iter().any(|&c| c != force_components) {
            return Err(refuse("its points' forces have different numbers of components".into()));
        }
        let points = inside
            .iter()
            .map(|p| EvaluatorPoint {
                speed: p.speed,
                durations: p.domains.iter().map(|d| d.duration).collect(),
                power: p.domains.iter().map(|d| d.bezier.iter().map(|row| power_basis(row)).collect()).collect(),
                phases: p.domains.iter().map(|d| d.phases.clone()).collect(),
                torques: p.domains.iter().map(|d| d.torques.clone()).collect(),
                forces: p.domains.iter().map(|d| d.forces.clone()).collect(),
            })
            .collect();
        Ok(Evaluator {
            gait: entry.gait.clone(),
            variant: entry.variant.clone(),
            joints: entry.joints.clone(),
            groups: entry.groups.clone(),
            domain_names,
            stance,
            range,
            force_components,
            points,
        })
    }

    /// The joints of [`Reference::positions`], velocities, accelerations and torques.
    pub fn joints(&self) -> &[String] {
        &self.joints
    }

    /// The contact groups of [`Reference::forces`] and [`Reference::in_stance`].
    pub fn groups(&self) -> &[String] {
        &self.groups
    }

    /// The name of domain `d` (of [`Reference::domain`]).
    pub fn domain_name(&self, d: usize) -> &str {
        &self.domain_names[d]
    }

    /// The speeds it evaluates, m/s (the gait's feasible range).
    pub fn speed_range(&self) -> [f64; 2] {
        self.range
    }

    /// The library's speeds inside the range, ascending, m/s.
    pub fn speeds(&self) -> impl Iterator<Item = f64> + '_ {
        self.points.iter().map(|p| p.speed)
    }

    /// A reference with this gait's sizes, to be filled by [`Evaluator::evaluate`].
    pub fn reference(&self) -> Reference {
        Reference {
            positions: vec![0.0; self.joints.len()],
            velocities: vec![0.0; self.joints.len()],
            accelerations: vec![0.0; self.joints.len()],
            torques: vec![0.0; self.joints.len()],
            forces: vec![vec![0.0; self.force_components]; self.groups.len()],
            in_stance: vec![false; self.groups.len()],
            ..Reference::default()
        }
    }

    /// The two points around `speed` and the weight of the upper one.
    fn bracket(&self, speed: f64) -> Result<(&EvaluatorPoint, &EvaluatorPoint, f64), LibraryError> {
        let [lo, hi] = self.range;
        if !(speed >= lo - SPEED_TOLERANCE && speed <= hi + SPEED_TOLERANCE) {
            return Err(LibraryError::SpeedOutOfRange {
                gait: self.gait.clone(),
                variant: self.variant.clone(),
                speed,
                range: self.range,
            });
        }
        if self.points.len() == 1 {
            return Ok((&self.points[0], &self.points[0], 0.0));
        }
        let speed = speed.clamp(lo, hi);
        let upper = self.points.partition_point(|p| p.speed < speed).clamp(1, self.points.len() - 1);
        let (a, b) = (&self.points[upper - 1], &self.points[upper]);
        Ok((a, b, ((speed - a.speed) / (b.speed - a.speed)).clamp(0.0, 1.0)))
    }

    /// Fills `out` (made by [`Evaluator::reference`]) with the reference at `speed` (m/s, inside
    /// [`Evaluator::speed_range`]) and `time` (s since a stride began, any real number: taken
    /// modulo the stride). Allocates nothing.
    pub fn evaluate(&self, speed: f64, time: f64, out: &mut Reference) -> Result<(), LibraryError> {
        if !time.is_finite() {
            return Err(LibraryError::BadTime { time });
        }
        let (a, b, w) = self.bracket(speed)?;
        let blend = |x: f64, y: f64| (1.0 - w) * x + w * y;
        let stride: f64 = a.durations.iter().zip(&b.durations).map(|(&x, &y)| blend(x, y)).sum();
        let in_stride = time.rem_euclid(stride);
        let domains = self.domain_names.len();
        let (mut domain, mut start) = (0, 0.0);
        let mut duration = blend(a.durations[0], b.durations[0]);
        while domain + 1 < domains && in_stride >= start + duration {
            start += duration;
            domain += 1;
            duration = blend(a.durations[domain], b.durations[domain]);
        }
        let phase = ((in_stride - start) / duration).clamp(0.0, 1.0 - f64::EPSILON);
        out.speed = speed;
        out.stride_time = stride;
        out.time_in_stride = in_stride;
        out.domain = domain;
        out.phase = phase;
        out.time_in_domain = phase * duration;
        out.domain_duration = duration;
        for j in 0..self.joints.len() {
            let (pa, pb) = (&a.power[domain][j], &b.power[domain][j]);
            let (mut value, mut first, mut second) = (0.0, 0.0, 0.0);
            for k in (0..COEFFICIENTS).rev() {
                let p = blend(pa[k], pb[k]);
                second = second * phase + first * 2.0;
                first = first * phase + value;
                value = value * phase + p;
            }
            out.positions[j] = value;
            out.velocities[j] = first / duration;
            out.accelerations[j] = second / (duration * duration);
        }
        let (ia, wa) = quadratic_weights(&a.phases[domain], phase);
        let (ib, wb) = quadratic_weights(&b.phases[domain], phase);
        let sample = |rows: &[Vec<f64>], first: usize, weights: &[f64; 3], j: usize| {
            (0..3).map(|i| weights[i] * rows[first + i][j]).sum::<f64>()
        };
        for j in 0..self.joints.len() {
            out.torques[j] = blend(sample(&a.torques[domain], ia, &wa, j), sample(&b.torques[domain], ib, &wb, j));
        }
        out.forces.iter_mut().for_each(|f| f.fill(0.0));
        out.in_stance.fill(false);
        for (g, &group) in self.stance[domain].iter().enumerate() {
            out.in_stance[group] = true;
            for axis in 0..self.force_components {
                let at = |p: &EvaluatorPoint, first: usize, weights: &[f64; 3]| {
                    (0..3).map(|i| weights[i] * p.forces[domain][first + i][g][axis]).sum::<f64>()
                };
                out.forces[group][axis] = blend(at(a, ia, &wa), at(b, ib, &wb));
            }
        }
        Ok(())
    }
}
