//! The problem: its data ([`ProblemFile`], of which the JSON file is the serialisation), its
//! validation, and the validated [`Problem`] that solves, verification and studies take.
//!
//! A problem carries every number of the formulation explicitly (there are no hidden defaults):
//! the model, the contact groups, the gait's domains, the speed and the bounds, Ipopt's options
//! and the initial guess. Unknown fields are errors, and every error names the file (or the name
//! an in-memory problem was given), the field and the reason. In a file, relative paths resolve
//! against the file's folder.
//!
//! A problem is built from a file ([`Problem::load`]), from JSON text ([`Problem::from_json`]) or
//! from a value ([`Problem::new`]), and edited as a value ([`Problem::with_speed`],
//! [`Problem::refined`], [`Problem::edited`]): every edit is validated again, and the gait is
//! always the one built from the data.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use serde::{Deserialize, Serialize};

use crate::gait::{ContactGroup, Domain, EventKind, Gait};
use crate::model::{Model, ModelChange, ModelError, UrdfReading};
use crate::robot::{Robot, RobotError};

/// A problem file that could not be used.
#[derive(Debug, thiserror::Error)]
pub enum ProblemError {
    /// The file could not be read.
    #[error("{file}: cannot read the problem file: {source}")]
    Read {
        /// The file.
        file: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// The JSON is malformed or does not fit the schema.
    #[error("{file}: field `{field}`: {reason}")]
    Schema {
        /// The file.
        file: PathBuf,
        /// Path of the offending field, e.g. `gait.domains[2].intervals`.
        field: String,
        /// What is wrong.
        reason: String,
    },
}

/// The problem's data, as a problem file holds it (the file's JSON is its serialisation); a
/// [`Problem`] is these data validated.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ProblemFile {
    /// Free text shown in reports.
    #[serde(default)]
    pub description: String,
    /// The robot: in a file, a URDF path relative to the file (or `{"urdf": TEXT}`).
    pub model: ModelSource,
    /// Optional: changes of the model's inertials, applied in order to the URDF as read (the
    /// file is untouched), e.g. a shifted trunk centre of mass or a payload (default: none).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub model_changes: Vec<ModelChange>,
    /// Optional: how the URDF's numbers are read, `exact` (default) or `frost` (rounded as FROST
    /// reads a URDF: the authors' models; [`UrdfReading`]). The changes apply after the rounding.
    #[serde(default, skip_serializing_if = "is_default")]
    pub urdf_reading: UrdfReading,
    /// Coordinates of the problem: `sagittal` (7 reduced coordinates, the paper's gaits) or
    /// `full` (all 18, one contact group per foot, 3-D forces).
    pub coordinates: Coordinates,
    /// Groups of feet that land and lift together.
    pub contact_groups: Vec<ContactGroupSpec>,
    /// The hybrid cycle.
    pub gait: GaitSpec,
    /// Average forward speed, m/s.
    pub speed: f64,
    /// Friction coefficient of the ground.
    pub friction: f64,
    /// Optional: how the friction coefficient bounds a stance force (default the cone).
    #[serde(default)]
    pub friction_model: FrictionModel,
    /// Optional: the frame whose components the friction model and the unilateral bound
    /// constrain (default the world's; `calf`: the pair's force rotated into its calf's frame, as
    /// FROST's contact frames are fixed to the calves).
    #[serde(default, skip_serializing_if = "is_default")]
    pub friction_frame: ContactFrame,
    /// Optional: the force of a lifting group at its last stance point (default `zero`; `free`:
    /// bounded like any stance point, as the authors' published code leaves it).
    #[serde(default, skip_serializing_if = "is_default")]
    pub lift_off_force: LiftOffForce,
    /// Bounds on the motion.
    pub bounds: BoundsSpec,
    /// Minimum height of every swing foot at the middle point of a flight domain, m.
    pub flight_clearance: f64,
    /// Optional: minimum heights of the swing feet over ranges of points (the authors' windows).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub clearance_windows: Vec<ClearanceWindowSpec>,
    /// Optional: world-frame ranges of the stance feet's forward position, by contact group.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub stance_foot_boxes: Vec<StanceFootBoxSpec>,
    /// Optional: whether impact impulses push (normal component at least 0) inside the friction
    /// model (default true); false leaves them unbounded, as the authors' code does.
    #[serde(default = "default_true")]
    pub impulse_bounds: bool,
    /// Window for the landing foot's velocity just before touch-down, m/s.
    pub touchdown_velocity: TouchdownVelocitySpec,
    /// Ipopt options, by name: strings, numbers, or integers.
    pub ipopt: BTreeMap<String, serde_json::Value>,
    /// Ipopt options applied on top of `ipopt` when the solve starts from an earlier solution
    /// (a warm start needs a small barrier parameter and small bound pushes).
    pub warm_start_ipopt: BTreeMap<String, serde_json::Value>,
    /// Where the solver starts.
    pub initial_guess: InitialGuessSpec,
    /// Scale factors of the variables by kind; when present Ipopt works with the scaled
    /// variables (`nlp_scaling_method` `user-scaling`), otherwise with its own row scaling.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub variable_scaling: Option<VariableScalingSpec>,
    /// Optional: the rule that integrates `|tau v|` over each domain's points (default Simpson's).
    #[serde(default)]
    pub cost_integral: CostIntegral,
    /// Optional: work added to the cost's numerator per domain, J (default 0). The authors'
    /// published code adds 1 J per continuous phase (each phase's power vector starts as ones and
    /// its last entry is never overwritten); divided by the distance, it favours long strides.
    #[serde(default, skip_serializing_if = "is_default")]
    pub cost_constant_per_domain: f64,
    /// Optional: the motors' resistive (Joule) loss coefficient `k`, W/(N m)^2 (default 0: the
    /// paper's cost, `|tau v|` alone). With `k > 0` every motor a torque variable drives adds
    /// `k tau^2` to the integrand, the copper loss `R (tau / (K_t G))^2` of a motor of winding
    /// resistance `R`, torque constant `K_t` and gear ratio `G`: torque held without motion is
    /// then paid for. Joints the coordinates hold (the hips in sagittal coordinates) have no
    /// torque variable and are not charged.
    #[serde(default, skip_serializing_if = "is_default")]
    pub joule_loss: f64,
    /// Optional: how the virtual constraints are written (default `differences`; `coefficients`:
    /// FROST's rows on the Bezier coefficients as variables).
    #[serde(default, skip_serializing_if = "is_default")]
    pub virtual_constraint_rows: VirtualConstraintRows,
    /// Optional, with `coefficients` rows only: the gains `[k_p, k_d]` of the output dynamics
    /// `d2y/dt2 + k_d dy/dt + k_p y = 0` imposed at every point (default `[0, 0]`; the authors'
    /// FROST version `[100, 20]`, their `bounds.time.kp` and `kd`, measured on their libraries).
    #[serde(default, skip_serializing_if = "is_default")]
    pub virtual_constraint_gains: [f64; 2],
    /// Optional, with `coefficients` rows only: one copy of a domain's coefficients, duration and
    /// period for all its points (`per_domain`, the default) or one per point (`per_point`,
    /// FROST's `DistributeParameters` and `DistributeTimeVariable`), see [`ParameterCopies`].
    #[serde(default, skip_serializing_if = "is_default")]
    pub parameter_copies: ParameterCopies,
    /// Optional: how a stance foot is held on the ground (default `acceleration`; `anchored`:
    /// FROST's holonomic rows at a stance domain's first point).
    #[serde(default, skip_serializing_if = "is_default")]
    pub stance_rows: StanceRows,
    /// Optional, with `anchored` stance rows only: the gains `[k_p, k_d]` of the stance feet's
    /// rows `d/dt (R^T v) + k_d R^T v + k_p (x - p)` (default `[0, 0]`; the authors' FROST
    /// version `[1, 1]`, measured on their libraries: its `ddh + dh + h`).
    #[serde(default, skip_serializing_if = "is_default")]
    pub stance_row_gains: [f64; 2],
    /// Optional: the velocities across a lift-off (default `continuity`; `rigid_impact`: FROST's
    /// impact of the feet that stay down).
    #[serde(default, skip_serializing_if = "is_default")]
    pub lift_off_map: LiftOffMap,
    /// Optional: where an impact's mass matrix and contact Jacobians are evaluated (default
    /// `pre_impact`, the end of the domain before; `post_impact`: the start of the next, FROST's
    /// `dxMap`). The two differ only where continuity is relaxed.
    #[serde(default, skip_serializing_if = "is_default")]
    pub impact_configuration: ImpactConfiguration,
    /// Optional: equality rows (all, or those of `relaxed_families`) are met within +-this
    /// (default 0: exactly; the authors' code 1e-3).
    #[serde(default)]
    pub equality_tolerance: f64,
    /// Optional: the constraint families `equality_tolerance` relaxes (default: every equality).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub relaxed_families: Option<Vec<String>>,
    /// Solver of Ipopt's KKT systems (default `mumps`).
    #[serde(default)]
    pub linear_solver: LinearSolverSpec,
    /// Wall-clock limit of one solve, s (optional, [`DEFAULT_TIME_LIMIT`] by default); Ipopt
    /// stops at the first iteration past it and the iterate is written, marked not converged.
    #[serde(default = "default_time_limit")]
    pub time_limit: f64,
}

/// How the friction coefficient `mu` bounds the tangential components `f_t` of a stance force
/// (or impulse).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FrictionModel {
    /// The cone `|f_t| <= mu f_n`: exact, `f_x^2 + f_y^2 <= mu^2 f_z^2` in 3-D.
    #[default]
    Cone,
    /// The pyramid inscribed in the cone, `|f_t| <= (mu / sqrt 2) f_n` for each tangential
    /// component (FROST's, the authors').
    Pyramid,
}

/// The frame in which a contact's components are bounded: a stance force's by the friction model
/// and `f_n >= 0`, a landing foot's velocity by its window.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ContactFrame {
    /// The world's: normal along z.
    #[default]
    World,
    /// The calf's of the pair (FROST's contact frame: fixed to the calf, identity rotation):
    /// the world force `f` (or velocity `v`) enters as `R_calf^T f`, normal along the calf's z.
    Calf,
}

/// The force of a lifting group at its last stance point.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LiftOffForce {
    /// Zero: the foot leaves the ground unloaded.
    #[default]
    Zero,
    /// Bounded like any stance point's (friction and unilateral rows), as in the authors' code.
    Free,
}

/// How the Bezier virtual constraints enter the NLP.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum VirtualConstraintRows {
    /// Without the coefficients: the accelerations' 4th differences vanish over every run of five
    /// points (the same trajectories, see `transcription::bezier::AccelerationDifference`); in
    /// a stance that closes a loop through the ground some joints are left free.
    #[default]
    Differences,
    /// FROST's: each domain's Bezier coefficients of every joint are variables, and so is the
    /// polynomials' period `P` (FROST's phase parameter, the phase being `t / P`), with
    /// `y = q - B(0)` and `dy/dt = qdot - B'(0) / P` at the first point and the output dynamics
    /// `d2y/dt2 + k_d dy/dt + k_p y` (`virtual_constraint_gains`, with `d2y/dt2 = qddot -
    /// B''(t / P) / P^2`) at every point, in rad, rad/s and rad/s^2 (the units in which
    /// `equality_tolerance` relaxes them), and `T - P = 0` (family `phase period`, in s).
    Coefficients,
}

/// How many copies of a domain's Bezier coefficients, duration and period the NLP has (with
/// `virtual_constraint_rows: "coefficients"`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ParameterCopies {
    /// One per domain, which every row of the domain reads.
    #[default]
    PerDomain,
    /// FROST's (`DistributeParameters`, `DistributeTimeVariable`): one per point, held as its
    /// deviations from the domain's, with a phase offset `o = t0 - p1` (FROST's start time minus
    /// its phase parameter's start); exact bounds fix them all at 0, as FROST's exact rows link
    /// its copies and start the phase with the domain (`Tau0`). The output dynamics at a point
    /// read the domain's parameters plus the point's deviations, at phase `(o + s T) / P`; an
    /// interval's collocation reads its midpoint's duration; `phase period` is FROST's `TauF`
    /// with the last point's copy, `P - T - o = 0`. The same feasible set as `per_domain` and,
    /// Ipopt removing fixed variables, the same solve; the copies matter where a point is
    /// evaluated: an imported solution keeps each node's own (FROST's differ by up to 1e-7, and
    /// its virtual constraints hold only with them).
    PerPoint,
}

/// How the feet of a stance domain are held on the ground.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StanceRows {
    /// The feet do not accelerate at any point; they land at height 0 (the touch-down guard)
    /// with no velocity (the impact's rows), and `stance_foot_boxes` bound them at every point.
    #[default]
    Acceleration,
    /// FROST's holonomic constraints: at a stance domain's first point each stance foot is at its
    /// anchor (a variable of the domain, at height 0, forward within the group's
    /// `stance_foot_boxes`) and has no velocity (rows `stance anchor`, `stance foot velocity`);
    /// at every point its acceleration is zero, or with `stance_row_gains` the acceleration plus
    /// the gained velocity and offset from the anchor; velocity and acceleration in
    /// `friction_frame`'s axes; the impact's rows are the momentum balance alone.
    Anchored,
}

/// What a lift-off does to the velocities.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LiftOffMap {
    /// They are continuous: the lifting feet leave unloaded and nothing else changes.
    #[default]
    Continuity,
    /// FROST's: into a domain with feet on the ground, a rigid impact of those feet (the
    /// momentum balance of the impact map with their impulses as variables); into flight,
    /// continuity.
    RigidImpact,
}

/// The configuration an impact map is evaluated at.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ImpactConfiguration {
    /// The last point of the domain that ends.
    #[default]
    PreImpact,
    /// The first point of the domain that starts (in the ending domain's frame across a mirror).
    PostImpact,
}

fn is_default<T: Default + PartialEq>(value: &T) -> bool {
    *value == T::default()
}

/// A minimum height of the swing feet (the contact groups not in stance) over a range of a
/// domain's points.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ClearanceWindowSpec {
    /// The domains it applies to: `flight` (every domain without stance), `single_stance`
    /// (every domain with some but not all contact groups in stance: one sagittal pair, or two
    /// feet of four), or the name of one domain.
    pub domains: String,
    /// Minimum foot height, m.
    pub height: f64,
    /// `[first, last]` point indices, inclusive, counted from 0 (a domain of `N` intervals has
    /// points 0 to `2 N`: knots at even indices, midpoints at odd).
    pub points: [usize; 2],
    /// Optional: the contact groups whose swinging feet it holds up (default: every group).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub groups: Option<Vec<String>>,
}

/// A world-frame range of the forward position of a contact group's feet while they stand.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StanceFootBoxSpec {
    /// The contact group.
    pub group: String,
    /// `[lower, upper]` forward position x, m.
    pub x: [f64; 2],
}

/// Where `bounds.stance_calf_deg` applies.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StanceCalfRule {
    /// To the calves of every group in stance, in every domain.
    #[default]
    EveryStance,
    /// Only in single stances (domains with some but not all contact groups in stance), and
    /// there to the calves of the groups in stance.
    SingleStance,
}

/// How the cost integral is summed over a domain's collocation points.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CostIntegral {
    /// Simpson's rule on each interval (exact for the collocation's cubic pieces).
    #[default]
    Simpson,
    /// A left Riemann sum over every point but the last, knots and midpoints alike, each weighing
    /// half an interval (the authors' `CostValue`).
    LeftRiemann,
}

/// Which sparse solver factorises Ipopt's KKT systems.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum LinearSolverSpec {
    /// Ipopt's MUMPS.
    #[default]
    Mumps,
    /// gaitopt's own multifrontal LDL^T on faer (`crate::kkt`).
    Faer,
}

/// The time limit of a solve whose problem file gives none, s.
pub const DEFAULT_TIME_LIMIT: f64 = 120.0;

/// The largest time limit a problem file or the command line may ask for, s (a week).
pub const MAX_TIME_LIMIT: f64 = 604_800.0;

/// The most collocation intervals one domain may have (the shipped files use 10).
pub const MAX_INTERVALS_PER_DOMAIN: usize = 200;

/// The most collocation intervals of all domains together (at 600, about 42 000 variables,
/// Ipopt's first iteration alone takes some 3.5 s).
pub const MAX_INTERVALS: usize = 600;

/// The longest a domain may last, s (the paper's domains last tenths of a second).
pub const MAX_DURATION: f64 = 100.0;

/// The range of a domain's guessed duration, s (the start point differentiates over 0.1 ms).
pub const GUESS_DURATION_RANGE: [f64; 2] = [1e-3, MAX_DURATION];

/// The largest `cost_constant_per_domain`, J (the authors' code adds 1).
pub const MAX_COST_CONSTANT: f64 = 1e3;

/// The largest `joule_loss`, W/(N m)^2 (a motor holding 20 N m would lose 4 kW).
pub const MAX_JOULE_LOSS: f64 = 10.0;

/// The most domains a gait may have.
pub const MAX_DOMAINS: usize = 32;

/// The range of a variable scale factor: beyond it Ipopt's scaled problem loses all precision.
pub const SCALE_FACTOR_RANGE: [f64; 2] = [1e-8, 1e8];

fn default_time_limit() -> f64 {
    DEFAULT_TIME_LIMIT
}

fn default_true() -> bool {
    true
}

/// The clearance window selectors that name a kind of domain rather than one domain.
pub const CLEARANCE_DOMAIN_KINDS: [&str; 2] = ["flight", "single_stance"];

/// The families of equality rows the transcription emits (the names `relaxed_families` may use).
pub const EQUALITY_FAMILIES: [&str; 14] = [
    "dynamics",
    "stance foot acceleration",
    "stance anchor",
    "stance foot velocity",
    "mechanical power",
    "virtual constraint",
    "phase period",
    "collocation",
    "continuity",
    "periodicity",
    "touch-down guard",
    "impact",
    "average speed",
    "domain energy",
];

impl ProblemFile {
    /// The coefficient that bounds `|f_t| / f_n` under the problem's friction model.
    pub fn friction_bound(&self) -> f64 {
        match self.friction_model {
            FrictionModel::Cone => self.friction,
            FrictionModel::Pyramid => self.friction / std::f64::consts::SQRT_2,
        }
    }

    /// Whether the equality rows of `family` are met within +-`equality_tolerance` rather than exactly.
    pub fn relaxes(&self, family: &str) -> bool {
        self.equality_tolerance > 0.0
            && self.relaxed_families.as_ref().is_none_or(|families| families.iter().any(|f| f == family))
    }

    /// The smallest height the clearance windows ask of group `g`'s swinging feet at point `k`
    /// of domain `d` of `gait`, if any window covers it.
    pub fn window_clearance(&self, gait: &Gait, d: usize, k: usize, g: usize) -> Option<f64> {
        self.clearance_windows
            .iter()
            .filter(|w| window_applies(w, gait, d) && (w.points[0]..=w.points[1]).contains(&k))
            .filter(|w| names_group(&w.groups, gait, g))
            .map(|w| w.height)
            .reduce(f64::max)
    }

    /// Whether `touchdown_velocity` bounds the landing of group `g` of `gait`.
    pub fn touchdown_window_applies(&self, gait: &Gait, g: usize) -> bool {
        names_group(&self.touchdown_velocity.groups, gait, g)
    }

    /// Whether `bounds.stance_calf_deg` applies in domain `d` of `gait`.
    pub fn stance_calf_applies(&self, gait: &Gait, d: usize) -> bool {
        match self.bounds.stance_calf_in {
            StanceCalfRule::EveryStance => true,
            StanceCalfRule::SingleStance => gait.domains[d].is_partial_stance(gait.groups.len()),
        }
    }

    /// Whether group `g`'s force at point `k` of domain `d` must be zero: its last stance point
    /// before it lifts off, unless `lift_off_force` is `free`.
    pub fn zero_force_at_lift_off(&self, gait: &Gait, d: usize, k: usize, g: usize) -> bool {
        let (domain, event) = (&gait.domains[d], &gait.events[d]);
        self.lift_off_force == LiftOffForce::Zero
            && k == 2 * domain.intervals
            && event.kind == EventKind::LiftOff
            && event.groups.contains(&g)
    }

    /// Whether the friction model bounds group `g`'s impulse at touch-down event `e` of `gait`
    /// (`impulse_bounds` on): every post-impact stance group's in sagittal coordinates, the
    /// landing feet's in full ones. A foot already standing when others land keeps only its
    /// unilateral bound there: its impulse sits at the apex of its cone, where the friction rows
    /// degenerate (measured: the cold 3-D BG at 2 m/s stalls for 120 s with them, converges in
    /// 135 iterations without; its standing feet's impulses are below 0.006 N s).
    pub fn impulse_friction_applies(&self, gait: &Gait, e: usize, g: usize) -> bool {
        self.impulse_bounds && (self.coordinates == Coordinates::Sagittal || gait.events[e].groups.contains(&g))
    }

    /// The stance foot box of contact group `g` of `gait`, if the problem sets one.
    pub fn stance_foot_box(&self, gait: &Gait, g: usize) -> Option<[f64; 2]> {
        self.stance_foot_boxes.iter().find(|b| b.group == gait.groups[g].name).map(|b| b.x)
    }
}

/// Whether an optional list of contact groups (absent: all of them) holds group `g` of `gait`.
fn names_group(groups: &Option<Vec<String>>, gait: &Gait, g: usize) -> bool {
    groups.as_ref().is_none_or(|names| names.iter().any(|n| *n == gait.groups[g].name))
}

/// Whether clearance window `w` applies to domain `d` of `gait`.
fn window_applies(w: &ClearanceWindowSpec, gait: &Gait, d: usize) -> bool {
    let domain = &gait.domains[d];
    match w.domains.as_str() {
        "flight" => domain.is_flight(),
        "single_stance" => domain.is_partial_stance(gait.groups.len()),
        name => domain.name == name,
    }
}

/// Factors `s` by which Ipopt sees each kind of variable (`s * x`): a factor below 1 makes
/// Ipopt's steps in that variable larger. Every factor must be positive.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VariableScalingSpec {
    /// Stance forces, N.
    pub force: f64,
    /// Impact impulses, N s.
    pub impulse: f64,
    /// Joint torques, N m.
    pub torque: f64,
    /// Coordinate velocities, m/s or rad/s.
    pub velocity: f64,
    /// Coordinate accelerations, m/s^2 or rad/s^2.
    pub acceleration: f64,
    /// Power slacks, W.
    pub power: f64,
    /// Domain energy sums.
    pub energy: f64,
    /// Domain durations, s.
    pub duration: f64,
}

impl VariableScalingSpec {
    /// The factors with their field names.
    pub fn named(&self) -> [(&'static str, f64); 8] {
        [
            ("force", self.force),
            ("impulse", self.impulse),
            ("torque", self.torque),
            ("velocity", self.velocity),
            ("acceleration", self.acceleration),
            ("power", self.power),
            ("energy", self.energy),
            ("duration", self.duration),
        ]
    }
}

/// The coordinates a problem is solved in.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Coordinates {
    /// x, z, pitch and one thigh and calf per leg pair; left legs copy right legs.
    Sagittal,
    /// Every coordinate of the model (the floating base and all joints); each contact group is
    /// one foot with a 3-D force.
    Full,
}

/// A contact group as written.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ContactGroupSpec {
    /// Name used by the domains, e.g. `front`.
    pub name: String,
    /// Leg prefixes in the model, e.g. `["FR", "FL"]`.
    pub legs: Vec<String>,
    /// Contact frames (feet), one per leg, e.g. `["FR_foot", "FL_foot"]`.
    pub frames: Vec<String>,
}

/// The gait as written.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GaitSpec {
    /// Name, e.g. `BG`.
    pub name: String,
    /// The cycle of domains, in order (with `symmetry`, half a stride).
    pub domains: Vec<DomainSpec>,
    /// Optional: the stride's second half as the mirror image of the domains (left and right
    /// swapped), so that a symmetric gait (trot, pace) costs half a stride's variables.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub symmetry: Option<SymmetrySpec>,
}

/// A gait's symmetry.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SymmetrySpec {
    /// The pairs of contact groups the mirror swaps, e.g. `[["FR", "FL"], ["RR", "RL"]]`; every
    /// group is in one pair (full coordinates).
    pub mirror: Vec<[String; 2]>,
}

/// A domain as written.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DomainSpec {
    /// Name, e.g. `F`.
    pub name: String,
    /// Names of the contact groups in stance; empty for flight.
    pub stance: Vec<String>,
    /// Collocation intervals.
    pub intervals: usize,
    /// `[lower, upper]` duration, s.
    pub duration_bounds: [f64; 2],
    /// Duration of the initial guess, s.
    pub duration_guess: f64,
}

/// Bounds on the motion.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BoundsSpec {
    /// Trunk pitch, degrees.
    pub pitch_deg: [f64; 2],
    /// Trunk height, m.
    pub height: [f64; 2],
    /// Thigh joints, degrees.
    pub thigh_deg: [f64; 2],
    /// Calf joints, degrees.
    pub calf_deg: [f64; 2],
    /// Calf joints while their leg is in stance, degrees.
    pub stance_calf_deg: [f64; 2],
    /// Optional: the domains where `stance_calf_deg` applies (default every stance).
    #[serde(default)]
    pub stance_calf_in: StanceCalfRule,
    /// Bound every joint torque by its motor's effort limit from the URDF.
    pub model_torque_limits: bool,
    /// Bound every joint speed by its motor's velocity limit from the URDF.
    pub model_velocity_limits: bool,
    /// Bound the torque that holds each joint the coordinates fix (the hips of a sagittal
    /// problem) by its motor's effort limit from the URDF. Off in the paper.
    pub held_joint_torque_limits: bool,
    /// Optional, full coordinates only: hip (abduction) joints, degrees (default: the URDF's
    /// limits alone).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hip_deg: Option<[f64; 2]>,
    /// Optional, full coordinates only: trunk roll, degrees (default unbounded).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub roll_deg: Option<[f64; 2]>,
    /// Optional, full coordinates only: trunk yaw, degrees (default unbounded).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub yaw_deg: Option<[f64; 2]>,
    /// Optional, full coordinates only: the trunk's lateral position `y` at every point, m
    /// (default: 0 at the stride's start only; FROST's set-up holds it at 0 everywhere).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lateral: Option<[f64; 2]>,
}

/// The landing foot's velocity window.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TouchdownVelocitySpec {
    /// `[lower, upper]` forward velocity, m/s.
    pub horizontal: [f64; 2],
    /// `[lower, upper]` vertical velocity, m/s.
    pub vertical: [f64; 2],
    /// The frame of the two components (default `world`; FROST bounds the foot's body velocity,
    /// `calf`, with the same numbers).
    #[serde(default, skip_serializing_if = "is_world")]
    pub frame: ContactFrame,
    /// Optional: the contact groups whose landings it bounds (default: every group).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub groups: Option<Vec<String>>,
}

fn is_world(frame: &ContactFrame) -> bool {
    *frame == ContactFrame::World
}

/// Where the solver starts.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "snake_case")]
pub enum InitialGuessSpec {
    /// The built-in heuristic of the formulation.
    Heuristic {
        /// Mean trunk height, m.
        mean_height: f64,
        /// Apex height of the swing feet's arcs, m.
        swing_height: f64,
    },
    /// An earlier solution file, resampled to this problem's nodes where needed.
    WarmStart {
        /// The solution file, relative to the problem file.
        solution: PathBuf,
    },
}

/// Where a problem's robot comes from (the problem file's `model` field).
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(untagged, expecting = "a URDF file's path, or {\"urdf\": the URDF text}")]
pub enum ModelSource {
    /// A URDF file; in a problem file a string, relative to the file's folder.
    File(PathBuf),
    /// URDF text, e.g. `include_str!`'d; in a problem file `{"urdf": "<robot ...>"}`.
    Urdf {
        /// The URDF text.
        urdf: String,
    },
    /// A model already parsed, used with the contact groups' frames as its contacts. It takes no
    /// `model_changes` (apply them to its URDF) and has no file form: a problem holding one
    /// cannot be serialised.
    #[serde(skip)]
    Parsed(Arc<Model>),
}

impl ModelSource {
    /// URDF text as a source.
    pub fn urdf(text: impl Into<String>) -> ModelSource {
        ModelSource::Urdf { urdf: text.into() }
    }

    /// The model with `contact_frames` as its contacts, read as `reading` says, and `changes`
    /// applied to its inertials; `name` names URDF text in errors.
    pub fn build(
        &self,
        name: &str,
        contact_frames: &[&str],
        changes: &[ModelChange],
        reading: UrdfReading,
    ) -> Result<Model, ModelError> {
        match self {
            ModelSource::File(path) => Model::from_urdf_file_with_changes(path, contact_frames, changes, reading),
            ModelSource::Urdf { urdf } => {
                Model::from_urdf_str_with_changes(urdf, name, contact_frames, changes, reading)
            }
            ModelSource::Parsed(model) => model.with_contacts(contact_frames),
        }
    }

    /// How messages name it: the path, or what kind of value it is.
    pub fn describe(&self) -> String {
        match self {
            ModelSource::File(path) => path.display().to_string(),
            ModelSource::Urdf { .. } => "(URDF text)".into(),
            ModelSource::Parsed(_) => "(parsed model)".into(),
        }
    }
}

impl From<Model> for ModelSource {
    fn from(model: Model) -> Self {
        ModelSource::Parsed(Arc::new(model))
    }
}

impl From<PathBuf> for ModelSource {
    fn from(path: PathBuf) -> Self {
        ModelSource::File(path)
    }
}

impl ProblemFile {
    /// Parses problem JSON into its data, checking only the schema (see [`Problem::new`] for
    /// the rest); `name` names it in messages. Paths stay as written.
    pub fn from_json(text: &str, name: &Path) -> Result<ProblemFile, ProblemError> {
        let de = &mut serde_json::Deserializer::from_str(text);
        serde_path_to_error::deserialize(de).map_err(|e| {
            let field = e.path().to_string();
            let inner = e.into_inner();
            let reason = if inner.is_syntax() || inner.is_eof() {
                format!("malformed JSON: {inner}")
            } else {
                inner.to_string()
            };
            let field = if field == "." { "(top level)".into() } else { field };
            ProblemError::Schema { file: name.to_path_buf(), field, reason }
        })
    }

    /// The data as pretty JSON, the problem file's format; `name` names it in the error of a
    /// problem whose model is a [`ModelSource::Parsed`] value (which has no file form).
    pub fn to_json(&self, name: &Path) -> Result<String, ProblemError> {
        serde_json::to_string_pretty(self).map_err(|e| ProblemError::Schema {
            file: name.to_path_buf(),
            field: "model".into(),
            reason: format!("cannot be written as JSON ({e}): a parsed model has no file form, give its URDF"),
        })
    }

    /// Joins the relative paths (the model's, a warm start's solution) to `base`, as a problem
    /// file's are to its folder ([`Problem::from_json`] does it).
    pub fn resolve_paths(&mut self, base: &Path) {
        if let ModelSource::File(path) = &mut self.model {
            *path = base.join(&*path);
        }
        if let InitialGuessSpec::WarmStart { solution } = &mut self.initial_guess {
            *solution = base.join(&*solution);
        }
    }
}

/// A validated problem: its data and the gait built from them. Its fields are read through
/// accessors and changed only through edits that validate again, so the gait always matches.
#[derive(Clone, Debug)]
pub struct Problem {
    path: PathBuf,
    file: ProblemFile,
    gait: Gait,
}

impl Problem {
    /// Reads and validates a problem file.
    pub fn load(path: &Path) -> Result<Problem, ProblemError> {
        let text =
            std::fs::read_to_string(path).map_err(|source| ProblemError::Read { file: path.to_path_buf(), source })?;
        Self::from_json(&text, path)
    }

    /// Parses and validates problem JSON; `path` names it in messages and anchors relative paths.
    pub fn from_json(text: &str, path: &Path) -> Result<Problem, ProblemError> {
        let mut file = ProblemFile::from_json(text, path)?;
        file.resolve_paths(path.parent().unwrap_or(Path::new("")));
        Problem::new(file, path)
    }

    /// Validates problem data built in memory; `name` names the problem in messages and in its
    /// solutions (e.g. `pf_2ms.json`: it need not be a file). Relative paths in `file` are taken
    /// as they are, against the working folder ([`ProblemFile::resolve_paths`] anchors them).
    pub fn new(file: ProblemFile, name: impl Into<PathBuf>) -> Result<Problem, ProblemError> {
        let path = name.into();
        let schema = |field: String, reason: String| ProblemError::Schema { file: path.clone(), field, reason };
        validate(&file).map_err(|(field, reason)| schema(field, reason))?;
        match &file.model {
            ModelSource::File(model) if !model.is_file() => {
                let what = if model.is_dir() { "a folder, not a file" } else { "no such file" };
                return Err(schema("model".into(), format!("{what}: {}", model.display())));
            }
            ModelSource::Parsed(_) if !file.model_changes.is_empty() => {
                let reason = "a parsed model takes no changes: apply them to its URDF".to_string();
                return Err(schema("model_changes".into(), reason));
            }
            ModelSource::Parsed(_) if file.urdf_reading != UrdfReading::Exact => {
                let reason = "a parsed model has been read already: read its URDF this way instead".to_string();
                return Err(schema("urdf_reading".into(), reason));
            }
            _ => {}
        }
        let gait = build_gait(&file).map_err(|(field, reason)| schema(field, reason))?;
        check_clearance_windows(&file, &gait).map_err(|(field, reason)| schema(field, reason))?;
        let problem = Problem { path, file, gait };
        if !problem.file.model_changes.is_empty() || problem.file.urdf_reading != UrdfReading::Exact {
            // The changes' links exist and their results (and the rounded inertials) are
            // inertials: checked once, here.
            problem.model(&[])?;
        }
        Ok(problem)
    }

    /// Where it was read from, or the name it was given (for messages and its solutions).
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Its data, paths resolved.
    pub fn file(&self) -> &ProblemFile {
        &self.file
    }

    /// The gait built from its data.
    pub fn gait(&self) -> &Gait {
        &self.gait
    }

    /// Its data, for editing into another problem ([`Problem::new`]).
    pub fn into_file(self) -> ProblemFile {
        self.file
    }

    /// This problem with its data changed by `edit`, validated again under the same name.
    pub fn edited(&self, edit: impl FnOnce(&mut ProblemFile)) -> Result<Problem, ProblemError> {
        let mut file = self.file.clone();
        edit(&mut file);
        Problem::new(file, self.path.clone())
    }

    /// This problem at another average speed, m/s.
    pub fn with_speed(&self, speed: f64) -> Result<Problem, ProblemError> {
        self.edited(|file| file.speed = speed)
    }

    /// This problem on a grid `factor` times finer: every domain's intervals multiplied (within
    /// [`MAX_INTERVALS_PER_DOMAIN`] and [`MAX_INTERVALS`], else an error).
    pub fn refined(&self, factor: usize) -> Result<Problem, ProblemError> {
        self.edited(|file| {
            for domain in &mut file.gait.domains {
                domain.intervals = domain.intervals.saturating_mul(factor);
            }
        })
    }

    /// The problem's model: its URDF with its `model_changes` applied, `contact_frames` as its
    /// contacts. Every consumer of a problem's model (solve, verify, the guess, reports, the
    /// library) builds it here. A change that cannot be applied is an error of this problem,
    /// field `model_changes[i]....`.
    pub fn model(&self, contact_frames: &[&str]) -> Result<Model, ProblemError> {
        let name = self.path.display().to_string();
        let source = &self.file.model;
        source.build(&name, contact_frames, &self.file.model_changes, self.file.urdf_reading).map_err(|e| match e {
            ModelError::BadChange { index, field, reason, .. } => ProblemError::Schema {
                file: self.path.clone(),
                field: format!("model_changes[{index}].{field}"),
                reason: format!("{reason} (model {})", source.describe()),
            },
            other => {
                let reading = match self.file.urdf_reading {
                    UrdfReading::Exact => "",
                    UrdfReading::Frost => " (read as `urdf_reading: \"frost\"` reads it, rounded to FROST's decimals)",
                };
                ProblemError::Schema {
                    file: self.path.clone(),
                    field: "model".into(),
                    reason: format!("{other}{reading}"),
                }
            }
        })
    }

    /// The problem's model with every contact group's frames as its contacts, in group order.
    pub fn contact_model(&self) -> Result<Model, ProblemError> {
        let frames: Vec<&str> = self.gait.groups.iter().flat_map(|g| g.frames.iter().map(String::as_str)).collect();
        self.model(&frames)
    }

    /// The problem's robot ([`Robot::sagittal`] or [`Robot::full`] of its
    /// [`Problem::contact_model`]).
    pub fn robot(&self) -> Result<Robot, ProblemError> {
        let model = self.contact_model()?;
        let robot = match self.file.coordinates {
            Coordinates::Sagittal => Robot::sagittal(model, &self.gait.groups),
            Coordinates::Full => Robot::full(model, &self.gait.groups),
        };
        let robot = match (robot, &self.gait.mirror) {
            (Ok(robot), Some(mirror)) => robot.with_mirror(mirror).map_err(|e| match e {
                RobotError::NotMirrorImages(g, h) => ProblemError::Schema {
                    file: self.path.clone(),
                    field: "gait.symmetry.mirror".into(),
                    reason: format!(
                        "the legs of `{}` and `{}` are not mirror images of each other in the model",
                        self.gait.groups[g].name, self.gait.groups[h].name
                    ),
                },
                other => ProblemError::Schema {
                    file: self.path.clone(),
                    field: "gait.symmetry.mirror".into(),
                    reason: other.to_string(),
                },
            })?,
            (robot, _) => robot.map_err(|e| ProblemError::Schema {
                file: self.path.clone(),
                field: "contact_groups".into(),
                reason: e.to_string(),
            })?,
        };
        Ok(robot)
    }
}

type FieldError = (String, String);

fn check_range(field: &str, v: [f64; 2]) -> Result<(), FieldError> {
    if v.iter().all(|x| x.is_finite()) && v[0] <= v[1] {
        Ok(())
    } else {
        Err((field.into(), format!("must be [lower, upper] with finite lower <= upper, got {v:?}")))
    }
}

fn check_positive(field: &str, v: f64) -> Result<(), FieldError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err((field.into(), format!("must be a positive number, got {v}")))
    }
}

/// A time limit that is not a positive, finite number of seconds up to [`MAX_TIME_LIMIT`].
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
#[error("must be a number of seconds in (0, {MAX_TIME_LIMIT}] (a week), got {0}")]
pub struct TimeLimitError(pub f64);

/// A time limit in seconds: positive, finite and at most [`MAX_TIME_LIMIT`].
pub fn check_time_limit(seconds: f64) -> Result<f64, TimeLimitError> {
    if seconds.is_finite() && seconds > 0.0 && seconds <= MAX_TIME_LIMIT {
        Ok(seconds)
    } else {
        Err(TimeLimitError(seconds))
    }
}

/// The sizes that set the NLP's buffers, checked before anything is built from them.
fn check_sizes(file: &ProblemFile) -> Result<(), FieldError> {
    let domains = &file.gait.domains;
    if domains.len() > MAX_DOMAINS {
        return Err(("gait.domains".into(), format!("has {} domains; the limit is {MAX_DOMAINS}", domains.len())));
    }
    let mut total = 0usize;
    for (i, d) in domains.iter().enumerate() {
        if d.intervals == 0 || d.intervals > MAX_INTERVALS_PER_DOMAIN {
            return Err((
                format!("gait.domains[{i}].intervals"),
                format!(
                    "must be at least 1 and at most {MAX_INTERVALS_PER_DOMAIN} (the limit per domain), got {}",
                    d.intervals
                ),
            ));
        }
        total += d.intervals;
    }
    if total > MAX_INTERVALS {
        return Err((
            "gait.domains".into(),
            format!("{total} intervals in all; the limit for all domains together is {MAX_INTERVALS}"),
        ));
    }
    for (table, options) in [("ipopt", &file.ipopt), ("warm_start_ipopt", &file.warm_start_ipopt)] {
        if let Some(n) = options.get("max_iter").and_then(|v| v.as_i64()) {
            if n > 1_000_000 {
                return Err((format!("{table}.max_iter"), format!("{n} iterations; the limit is 1000000")));
            }
        }
    }
    Ok(())
}

fn validate(file: &ProblemFile) -> Result<(), FieldError> {
    check_sizes(file)?;
    check_time_limit(file.time_limit).map_err(|e| ("time_limit".to_string(), e.to_string()))?;
    if !(file.speed.is_finite() && file.speed > 0.0) {
        return Err((
            "speed".into(),
            format!(
                "must be a positive number of m/s (the cost of transport divides by the distance travelled), got {}",
                file.speed
            ),
        ));
    }
    check_positive("friction", file.friction)?;
    if !(file.flight_clearance.is_finite() && file.flight_clearance >= 0.0) {
        return Err((
            "flight_clearance".into(),
            format!("must be a non-negative height, got {}", file.flight_clearance),
        ));
    }
    if !(file.cost_constant_per_domain.is_finite()
        && (0.0..=MAX_COST_CONSTANT).contains(&file.cost_constant_per_domain))
    {
        return Err((
            "cost_constant_per_domain".into(),
            format!("must be a number of joules from 0 to {MAX_COST_CONSTANT}, got {}", file.cost_constant_per_domain),
        ));
    }
    if !(file.joule_loss.is_finite() && (0.0..=MAX_JOULE_LOSS).contains(&file.joule_loss)) {
        return Err((
            "joule_loss".into(),
            format!("must be a loss coefficient from 0 to {MAX_JOULE_LOSS} W/(N m)^2, got {}", file.joule_loss),
        ));
    }
    if !(file.equality_tolerance.is_finite() && file.equality_tolerance >= 0.0) {
        return Err((
            "equality_tolerance".into(),
            format!("must be a non-negative number, got {}", file.equality_tolerance),
        ));
    }
    if let Some(families) = &file.relaxed_families {
        if file.equality_tolerance == 0.0 {
            return Err((
                "relaxed_families".into(),
                "relaxes nothing: `equality_tolerance` is 0 (set it, or leave `relaxed_families` out)".into(),
            ));
        }
        for (i, family) in families.iter().enumerate() {
            if !EQUALITY_FAMILIES.contains(&family.as_str()) {
                return Err((
                    format!("relaxed_families[{i}]"),
                    format!("`{family}` is not a family of equality rows; they are: {}", EQUALITY_FAMILIES.join(", ")),
                ));
            }
            if families[..i].contains(family) {
                return Err((format!("relaxed_families[{i}]"), format!("`{family}` is listed twice")));
            }
        }
    }
    if file.virtual_constraint_gains != [0.0, 0.0] {
        if file.virtual_constraint_rows != VirtualConstraintRows::Coefficients {
            return Err((
                "virtual_constraint_gains".into(),
                "apply to `virtual_constraint_rows: \"coefficients\"` only (the differences have no output to feed back)"
                    .into(),
            ));
        }
        if !file.virtual_constraint_gains.iter().all(|g| g.is_finite() && *g >= 0.0) {
            return Err((
                "virtual_constraint_gains".into(),
                format!("must be two non-negative gains [k_p, k_d], got {:?}", file.virtual_constraint_gains),
            ));
        }
    }
    if file.parameter_copies != ParameterCopies::PerDomain
        && file.virtual_constraint_rows != VirtualConstraintRows::Coefficients
    {
        return Err((
            "parameter_copies".into(),
            "applies to `virtual_constraint_rows: \"coefficients\"` only (without them the domain's duration is its \
             only parameter)"
                .into(),
        ));
    }
    if file.stance_row_gains != [0.0, 0.0] {
        if file.stance_rows != StanceRows::Anchored {
            return Err((
                "stance_row_gains".into(),
                "apply to `stance_rows: \"anchored\"` only (the gains feed back the offset from the anchor)".into(),
            ));
        }
        if !file.stance_row_gains.iter().all(|g| g.is_finite() && *g >= 0.0) {
            return Err((
                "stance_row_gains".into(),
                format!("must be two non-negative gains [k_p, k_d], got {:?}", file.stance_row_gains),
            ));
        }
    }
    for (i, b) in file.stance_foot_boxes.iter().enumerate() {
        check_range(&format!("stance_foot_boxes[{i}].x"), b.x)?;
        if !file.contact_groups.iter().any(|g| g.name == b.group) {
            return Err((format!("stance_foot_boxes[{i}].group"), format!("no contact group is named `{}`", b.group)));
        }
        if file.stance_foot_boxes[..i].iter().any(|o| o.group == b.group) {
            return Err((format!("stance_foot_boxes[{i}].group"), format!("group `{}` has a box already", b.group)));
        }
    }
    let b = &file.bounds;
    check_range("bounds.pitch_deg", b.pitch_deg)?;
    check_range("bounds.height", b.height)?;
    check_range("bounds.thigh_deg", b.thigh_deg)?;
    check_range("bounds.calf_deg", b.calf_deg)?;
    check_range("bounds.stance_calf_deg", b.stance_calf_deg)?;
    check_range("touchdown_velocity.horizontal", file.touchdown_velocity.horizontal)?;
    check_range("touchdown_velocity.vertical", file.touchdown_velocity.vertical)?;
    if file.touchdown_velocity.vertical[0] >= 0.0 || file.touchdown_velocity.vertical[1] >= 0.0 {
        return Err((
            "touchdown_velocity.vertical".into(),
            "a landing foot moves down: both bounds must be negative".into(),
        ));
    }
    for (table, options) in [("ipopt", &file.ipopt), ("warm_start_ipopt", &file.warm_start_ipopt)] {
        for (name, value) in options {
            if !(value.is_string() || value.is_number()) {
                return Err((format!("{table}.{name}"), format!("must be a string or a number, got {value}")));
            }
            if name == "linear_solver" {
                let reason = "choose the solver with the top-level `linear_solver` (\"mumps\" or \"faer\")";
                return Err((format!("{table}.{name}"), reason.into()));
            }
        }
    }
    match &file.initial_guess {
        InitialGuessSpec::Heuristic { mean_height, swing_height } => {
            check_positive("initial_guess.heuristic.mean_height", *mean_height)?;
            check_positive("initial_guess.heuristic.swing_height", *swing_height)?;
        }
        InitialGuessSpec::WarmStart { solution } => {
            if !solution.is_file() {
                return Err((
                    "initial_guess.warm_start.solution".into(),
                    format!(
                        "{}: {}",
                        if solution.is_dir() { "a folder, not a file" } else { "no such file" },
                        solution.display()
                    ),
                ));
            }
        }
    }
    if let Some(scaling) = &file.variable_scaling {
        for (name, factor) in scaling.named() {
            let [lo, hi] = SCALE_FACTOR_RANGE;
            if !(factor >= lo && factor <= hi) {
                return Err((
                    format!("variable_scaling.{name}"),
                    format!("must be a positive factor from {lo:e} to {hi:e}, got {factor}"),
                ));
            }
        }
        match file.ipopt.get("nlp_scaling_method") {
            None => {}
            Some(v) if v.as_str() == Some("user-scaling") => {}
            Some(v) => {
                return Err((
                    "ipopt.nlp_scaling_method".into(),
                    format!("is {v}, but `variable_scaling` needs \"user-scaling\" (or leave it out)"),
                ))
            }
        }
    }
    check_coordinates(file)
}

/// What each kind of coordinates asks of the contact groups, the frames and the bounds.
fn check_coordinates(file: &ProblemFile) -> Result<(), FieldError> {
    let b = &file.bounds;
    let full_only = [
        ("bounds.hip_deg", b.hip_deg),
        ("bounds.roll_deg", b.roll_deg),
        ("bounds.yaw_deg", b.yaw_deg),
        ("bounds.lateral", b.lateral),
    ];
    match file.coordinates {
        Coordinates::Sagittal => {
            if file.contact_groups.len() != 2 {
                return Err((
                    "contact_groups".into(),
                    format!(
                        "sagittal coordinates need exactly two groups (front, rear), got {}",
                        file.contact_groups.len()
                    ),
                ));
            }
            if let Some((field, _)) = full_only.iter().find(|(_, v)| v.is_some()) {
                return Err((
                    field.to_string(),
                    "applies to full coordinates only: sagittal ones hold the hips, the lateral position, roll and yaw at 0".into(),
                ));
            }
        }
        Coordinates::Full => {
            for (i, g) in file.contact_groups.iter().enumerate() {
                if g.legs.len() != 1 {
                    return Err((
                        format!("contact_groups[{i}].legs"),
                        format!(
                            "full coordinates need one leg per contact group (each foot has its own 3-D force), \
                             group `{}` has {}",
                            g.name,
                            g.legs.len()
                        ),
                    ));
                }
            }
            for (field, range) in full_only {
                if let Some(range) = range {
                    check_range(field, range)?;
                }
            }
            if file.friction_frame == ContactFrame::Calf && file.friction_model == FrictionModel::Cone {
                return Err((
                    "friction_frame".into(),
                    "the calf frame takes the pyramid (FROST's): set `friction_model` to \"pyramid\"".into(),
                ));
            }
        }
    }
    Ok(())
}

/// An optional list of contact groups names groups of the gait, each once, at least one.
fn check_group_list(field: &str, groups: &Option<Vec<String>>, gait: &Gait) -> Result<(), FieldError> {
    let Some(names) = groups else { return Ok(()) };
    let known: Vec<&str> = gait.groups.iter().map(|g| g.name.as_str()).collect();
    if names.is_empty() {
        return Err((field.into(), "must name at least one contact group (leave it out for all)".into()));
    }
    for (i, name) in names.iter().enumerate() {
        if !known.contains(&name.as_str()) {
            return Err((field.into(), format!("`{name}` is not a contact group (the groups: {})", known.join(", "))));
        }
        if names[..i].contains(name) {
            return Err((field.into(), format!("`{name}` is named twice")));
        }
    }
    Ok(())
}

/// Each clearance window names domains of the gait and points they have, and leaves out the
/// points where a swing foot is on the ground by definition (just lifted off, or touching down).
fn check_clearance_windows(file: &ProblemFile, gait: &Gait) -> Result<(), FieldError> {
    let count = gait.domains.len();
    check_group_list("touchdown_velocity.groups", &file.touchdown_velocity.groups, gait)?;
    for (i, w) in file.clearance_windows.iter().enumerate() {
        let field = |f: &str| format!("clearance_windows[{i}].{f}");
        check_group_list(&field("groups"), &w.groups, gait)?;
        if !(w.height.is_finite() && (0.0..=1.0).contains(&w.height)) {
            return Err((field("height"), format!("must be a height from 0 to 1 m, got {}", w.height)));
        }
        if w.points[0] > w.points[1] {
            return Err((field("points"), format!("must be [first, last] with first <= last, got {:?}", w.points)));
        }
        let applies: Vec<usize> = (0..count).filter(|&d| window_applies(w, gait, d)).collect();
        if applies.is_empty() {
            let reason = if CLEARANCE_DOMAIN_KINDS.contains(&w.domains.as_str()) {
                format!("the gait has no `{}` domain", w.domains)
            } else {
                format!(
                    "`{}` is neither a kind ({}) nor a domain of the gait",
                    w.domains,
                    CLEARANCE_DOMAIN_KINDS.join(", ")
                )
            };
            return Err((field("domains"), reason));
        }
        if CLEARANCE_DOMAIN_KINDS.contains(&w.domains.as_str()) && gait.domains.iter().any(|d| d.name == w.domains) {
            return Err((field("domains"), format!("`{}` is both a kind and a domain's name", w.domains)));
        }
        for d in applies {
            let domain = &gait.domains[d];
            let last = 2 * domain.intervals;
            if w.points[1] > last {
                return Err((
                    field("points"),
                    format!(
                        "domain `{}` has points 0 to {last} ({} intervals), got {:?}",
                        domain.name, domain.intervals, w.points
                    ),
                ));
            }
            let (event, previous) = (&gait.events[d], &gait.events[(d + count - 1) % count]);
            if w.points[0] == 0 && previous.kind == EventKind::LiftOff {
                return Err((
                    field("points"),
                    format!("point 0 of domain `{}` is where feet lift off the ground", domain.name),
                ));
            }
            if w.points[1] == last && event.kind == EventKind::TouchDown {
                return Err((
                    field("points"),
                    format!("point {last} of domain `{}` is where feet touch down", domain.name),
                ));
            }
        }
    }
    Ok(())
}

/// Every contact group has a name of its own, and each leg and each foot frame belongs to one
/// group only (once).
/// One of a contact group's name lists (its legs or its frames).
type GroupList = fn(&ContactGroupSpec) -> &Vec<String>;

fn check_contact_groups(groups: &[ContactGroupSpec]) -> Result<(), FieldError> {
    for (i, g) in groups.iter().enumerate() {
        let field = |f: &str| format!("contact_groups[{i}].{f}");
        if g.name.trim().is_empty() {
            return Err((field("name"), "must not be empty".into()));
        }
        if let Some(j) = groups[..i].iter().position(|h| h.name == g.name) {
            return Err((field("name"), format!("`{}` is already the name of contact_groups[{j}]", g.name)));
        }
        let lists: [(&str, GroupList); 2] = [("legs", |h| &h.legs), ("frames", |h| &h.frames)];
        for (what, list_of) in lists {
            let list = list_of(g);
            for (k, item) in list.iter().enumerate() {
                if list[..k].contains(item) {
                    return Err((field(what), format!("names `{item}` twice")));
                }
                if let Some(h) = groups[..i].iter().find(|h| list_of(h).contains(item)) {
                    return Err((
                        field(what),
                        format!("`{item}` is already in contact group `{}` (a foot stands in one group only)", h.name),
                    ));
                }
            }
        }
    }
    Ok(())
}

fn build_gait(file: &ProblemFile) -> Result<Gait, FieldError> {
    check_contact_groups(&file.contact_groups)?;
    let groups: Vec<ContactGroup> = file
        .contact_groups
        .iter()
        .map(|g| ContactGroup { name: g.name.clone(), legs: g.legs.clone(), frames: g.frames.clone() })
        .collect();
    let mut domains = Vec::new();
    for (i, d) in file.gait.domains.iter().enumerate() {
        let field = |f: &str| format!("gait.domains[{i}].{f}");
        if d.name.trim().is_empty() {
            return Err((field("name"), "must not be empty".into()));
        }
        if let Some(j) = file.gait.domains[..i].iter().position(|e| e.name == d.name) {
            return Err((field("name"), format!("`{}` is already the name of gait.domains[{j}]", d.name)));
        }
        let mut stance = Vec::new();
        for name in &d.stance {
            let g = groups
                .iter()
                .position(|g| &g.name == name)
                .ok_or_else(|| (field("stance"), format!("no contact group is named `{name}`")))?;
            if stance.contains(&g) {
                return Err((field("stance"), format!("names `{name}` twice")));
            }
            stance.push(g);
        }
        check_range(&field("duration_bounds"), d.duration_bounds)?;
        check_positive(&field("duration_bounds"), d.duration_bounds[0])?;
        if d.duration_bounds[1] > MAX_DURATION {
            return Err((
                field("duration_bounds"),
                format!("upper bound {} s exceeds the limit of {MAX_DURATION} s per domain", d.duration_bounds[1]),
            ));
        }
        let [lo, hi] = GUESS_DURATION_RANGE;
        if !(d.duration_guess >= lo && d.duration_guess <= hi) {
            return Err((field("duration_guess"), format!("must be from {lo} to {hi} s, got {}", d.duration_guess)));
        }
        domains.push(Domain {
            name: d.name.clone(),
            stance,
            intervals: d.intervals,
            duration_bounds: (d.duration_bounds[0], d.duration_bounds[1]),
            duration_guess: d.duration_guess,
        });
    }
    let Some(symmetry) = &file.gait.symmetry else {
        return Gait::new(&file.gait.name, groups, domains).map_err(|e| ("gait".into(), e.0));
    };
    if file.coordinates != Coordinates::Full {
        return Err(("gait.symmetry".into(), "mirror symmetry needs full coordinates".into()));
    }
    let mut mirror: Vec<Option<usize>> = vec![None; groups.len()];
    for (i, pair) in symmetry.mirror.iter().enumerate() {
        let field = format!("gait.symmetry.mirror[{i}]");
        let mut index = [0; 2];
        for (k, name) in pair.iter().enumerate() {
            index[k] = groups
                .iter()
                .position(|g| &g.name == name)
                .ok_or_else(|| (field.clone(), format!("no contact group is named `{name}`")))?;
            if mirror[index[k]].is_some() || (k == 1 && index[1] == index[0]) {
                return Err((field.clone(), format!("`{name}` is in more than one pair")));
            }
        }
        mirror[index[0]] = Some(index[1]);
        mirror[index[1]] = Some(index[0]);
    }
    let mirror = match mirror.iter().position(Option::is_none) {
        Some(g) => {
            let reason = format!("contact group `{}` is in no pair (each foot has a mirror image)", groups[g].name);
            return Err(("gait.symmetry.mirror".into(), reason));
        }
        None => mirror.into_iter().flatten().collect(),
    };
    Gait::mirrored(&file.gait.name, groups, domains, mirror).map_err(|e| ("gait".into(), e.0))
}
