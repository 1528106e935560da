//! Independent re-check of a solved gait: the physics of a solution file, evaluated in the full
//! 18-coordinate model without the NLP's blocks, and a forward simulation of every domain.
//!
//! This module owns its own lift from the solution's named coordinates into the full model
//! ([`SagittalLift`]: `x, z, pitch` to the base, `<group>_<thigh|calf>` to every leg of the group,
//! y, yaw, roll and the remaining joints (the hips) held at 0), the reduced constrained dynamics
//! used to simulate ([`ReducedDynamics`]), and the report ([`VerifyReport`]). It reads the
//! problem file (for bounds, groups and the cycle) and the model; it must not call the
//! transcription, the coordinate map of `coords` or the robot of `robot`, so that a bug there
//! shows up here instead of being repeated.
//!
//! Every residual is the largest over the points of the solution, with where it occurs. A check
//! either has a tolerance ([`Tolerances`]) and can fail the report, or is report-only (the
//! reduction's lateral and hip needs, the recomputed impact map, the trapezoid cost, the forward
//! simulation's drift), shown so that a reader can judge it.

use std::collections::HashMap;
use std::fmt;
use std::path::PathBuf;

use nalgebra::{DMatrix, DVector};
use serde::Serialize;

use crate::gait::{ContactGroup, EventKind};
use crate::model::{self, Model, ModelError};
use crate::problem::{Problem, ProblemError};
use crate::solution::{DomainSolution, PointSolution, SolutionFile};

/// Names of the floating-base coordinates, in full-coordinate order.
const BASE_NAMES: [&str; 6] = ["x", "y", "z", "yaw", "pitch", "roll"];
/// Full-coordinate indices of the base's sagittal coordinates x, z and pitch.
const SAGITTAL_BASE: [usize; 3] = [0, 2, 4];
/// World axes of a sagittal contact force (x and z).
const FORCE_AXES: [usize; 2] = [0, 2];
/// RK4 steps between two consecutive collocation points of the forward simulation.
pub const STEPS_PER_POINT: usize = 10;

/// Why a solution could not be verified.
#[derive(Debug, thiserror::Error)]
pub enum VerifyError {
    /// The solution's problem file could not be loaded.
    #[error(transparent)]
    Problem(#[from] ProblemError),
    /// The problem's model could not be loaded.
    #[error(transparent)]
    Model(#[from] ModelError),
    /// The solution does not fit its problem or model.
    #[error("solution field `{field}`: {reason}")]
    Mismatch {
        /// The offending field of the solution file, e.g. `domains[1].points[3].r`.
        field: String,
        /// What does not fit.
        reason: String,
    },
    /// The constrained equations of motion could not be solved (dependent contact rows).
    #[error("{context}: the constrained equations of motion are singular")]
    Singular {
        /// Where it happened.
        context: String,
    },
}

fn mismatch(field: impl Into<String>, reason: impl Into<String>) -> VerifyError {
    VerifyError::Mismatch { field: field.into(), reason: reason.into() }
}

/// The tolerances a solution must meet to pass. Units are those of each check.
#[derive(Clone, Debug, Serialize)]
pub struct Tolerances {
    /// Residual of an equation the NLP imposes at a point or event (equations of motion in N or
    /// N m, impact in N s, foot acceleration in m/s^2, continuity and periodicity in m, rad,
    /// m/s, rad/s, the touch-down guard in m, the average speed in m/s). Default 1e-6.
    pub equation: f64,
    /// Violation of a bound or inequality the NLP imposes (friction, unilateral force, joint,
    /// pitch, height and duration bounds, swing height, flight clearance, touch-down velocity
    /// window). Default 1e-6.
    pub bound: f64,
    /// Height and slip of a stance foot away from where the NLP imposes them (they follow from
    /// the acceleration rows through the collocation, so they carry its discretization error;
    /// measured 3e-6 on PF at 2 m/s), m. Default 1e-4.
    pub stance_position: f64,
    /// Velocity of a stance foot away from the impact that sets it to zero (the same
    /// discretization error one derivative lower; measured 2e-4 on PF at 2 m/s), m/s.
    /// Default 1e-3.
    pub stance_velocity: f64,
    /// Relative difference between the cost of transport recomputed by Simpson's rule from the
    /// torques and joint speeds and the solution's summary. Default 1e-4.
    pub cost_of_transport: f64,
}

impl Default for Tolerances {
    fn default() -> Self {
        Tolerances { equation: 1e-6, bound: 1e-6, stance_position: 1e-4, stance_velocity: 1e-3, cost_of_transport: 1e-4 }
    }
}

/// Where a residual occurs.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Location {
    /// Index of the domain (for an event, the domain it ends).
    pub domain: usize,
    /// Name of the domain.
    pub domain_name: String,
    /// Index of the point in the domain (knots and midpoints alternating), if any.
    pub point: Option<usize>,
    /// The foot, joint, coordinate or event concerned, if any.
    pub item: Option<String>,
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.domain_name)?;
        if let Some(p) = self.point {
            write!(f, "[{p}]")?;
        }
        if let Some(item) = &self.item {
            write!(f, " {item}")?;
        }
        Ok(())
    }
}

/// The largest residual of one check over the solution.
#[derive(Clone, Debug, Serialize)]
pub struct Check {
    /// What is checked.
    pub name: String,
    /// Unit of the value.
    pub unit: String,
    /// The largest residual or violation (0 when it holds exactly).
    pub value: f64,
    /// The value it must not exceed; `None` for a report-only number.
    pub tolerance: Option<f64>,
    /// Where the largest value occurs.
    pub at: Option<Location>,
    /// Whether it is within its tolerance (always true for report-only numbers, false for NaN).
    pub passed: bool,
}

/// The torque a held joint (a hip) needs to stay at its fixed angle, against its motor's limit.
#[derive(Clone, Debug, Serialize)]
pub struct HeldJointTorque {
    /// The full model's joint.
    pub joint: String,
    /// Largest `|torque|` over the points, N m.
    pub max_abs: f64,
    /// Where it occurs.
    pub at: Option<Location>,
    /// The motor's effort limit from the URDF, N m.
    pub effort_limit: f64,
}

/// The cost of transport recomputed from the torques and joint speeds.
#[derive(Clone, Debug, Serialize)]
pub struct CostOfTransport {
    /// The solution summary's value (the NLP's objective).
    pub summary: f64,
    /// `sum |tau v| dt / (m g d)` over all motors, Simpson's rule on each interval.
    pub simpson: f64,
    /// The same by the trapezoid rule over all points.
    pub trapezoid: f64,
}

/// How far a forward simulation of a domain drifts from the solution.
#[derive(Clone, Debug, Serialize)]
pub struct DomainDrift {
    /// Name of the domain.
    pub domain: String,
    /// `max |r_sim - r_sol|` at the end of the domain (m or rad).
    pub end_position: f64,
    /// The coordinate where `end_position` occurs.
    pub end_position_coordinate: String,
    /// `max |rdot_sim - rdot_sol|` at the end of the domain (m/s or rad/s).
    pub end_velocity: f64,
    /// `max |r_sim - r_sol|` over all points of the domain.
    pub max_position: f64,
}

/// Everything `verify` found.
#[derive(Clone, Debug, Serialize)]
pub struct VerifyReport {
    /// Gait name.
    pub gait: String,
    /// Target speed of the problem, m/s.
    pub speed: f64,
    /// Ipopt's status as recorded in the solution.
    pub solver_status: String,
    /// Whether every check with a tolerance passed.
    pub passed: bool,
    /// The tolerances used.
    pub tolerances: Tolerances,
    /// Every check, in the order first met.
    pub checks: Vec<Check>,
    /// Torques that hold each held joint at its angle.
    pub held_joint_torques: Vec<HeldJointTorque>,
    /// The recomputed cost of transport.
    pub cost_of_transport: CostOfTransport,
    /// Forward simulation of each domain from its first state with the solved torques.
    pub simulation: Vec<DomainDrift>,
}

impl VerifyReport {
    /// The checks that have a tolerance and exceed it.
    pub fn failures(&self) -> Vec<&Check> {
        self.checks.iter().filter(|c| !c.passed).collect()
    }

    /// The check with this name, if it was evaluated.
    pub fn check(&self, name: &str) -> Option<&Check> {
        self.checks.iter().find(|c| c.name == name)
    }
}

impl fmt::Display for VerifyReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(f, "verify: {} at {} m/s (solver: {})", self.gait, self.speed, self.solver_status)?;
        writeln!(f, "{:<46} {:>11} {:>9}  {:<8} {:<6} where", "check", "value", "tolerance", "unit", "")?;
        for c in &self.checks {
            let tol = c.tolerance.map_or_else(|| "report".to_string(), |t| format!("{t:.0e}"));
            let status = match (c.tolerance.is_some(), c.passed) {
                (false, _) => "",
                (true, true) => "ok",
                (true, false) => "FAIL",
            };
            let at = c.at.as_ref().map(|a| a.to_string()).unwrap_or_default();
            writeln!(f, "{:<46} {:>11.3e} {:>9}  {:<8} {:<6} {}", c.name, c.value, tol, c.unit, status, at)?;
        }
        writeln!(f, "held joints (torque to hold at 0, against the motor's effort limit):")?;
        for h in &self.held_joint_torques {
            let at = h.at.as_ref().map(|a| a.to_string()).unwrap_or_default();
            writeln!(f, "  {:<16} {:>8.3} N m  limit {:>6.2} N m  at {}", h.joint, h.max_abs, h.effort_limit, at)?;
        }
        let c = &self.cost_of_transport;
        writeln!(f, "cost of transport: summary {:.6}, Simpson {:.6}, trapezoid {:.6}", c.summary, c.simpson, c.trapezoid)?;
        writeln!(f, "forward simulation (RK4, {STEPS_PER_POINT} steps per point, torques quadratic per interval):")?;
        for d in &self.simulation {
            writeln!(
                f,
                "  {:<6} end |dr| {:.3e} ({}), end |drdot| {:.3e}, max |dr| over points {:.3e}",
                d.domain, d.end_position, d.end_position_coordinate, d.end_velocity, d.max_position
            )?;
        }
        write!(f, "{}", if self.passed { "PASSED" } else { "FAILED" })?;
        for c in self.failures() {
            write!(f, "\n  failed: {} = {:.3e} > {:.0e}", c.name, c.value, c.tolerance.unwrap_or(f64::NAN))?;
        }
        Ok(())
    }
}

/// The largest value of every check, collected while walking the solution.
#[derive(Default)]
struct Checks {
    list: Vec<Check>,
    index: HashMap<String, usize>,
}

impl Checks {
    /// Records one value of a check, keeping the largest (a NaN sticks: it never passes).
    fn record(&mut self, name: &str, unit: &str, tolerance: Option<f64>, value: f64, at: Option<Location>) {
        let i = *self.index.entry(name.to_string()).or_insert_with(|| {
            self.list.push(Check { name: name.into(), unit: unit.into(), value: f64::NEG_INFINITY, tolerance, at: None, passed: true });
            self.list.len() - 1
        });
        let c = &mut self.list[i];
        if c.value.is_nan() {
            return;
        }
        if value.is_nan() || value > c.value {
            c.value = value;
            c.at = at;
        }
    }

    fn finish(self) -> Vec<Check> {
        self.list
            .into_iter()
            .map(|mut c| {
                c.passed = match c.tolerance {
                    Some(t) => c.value <= t,
                    None => true,
                };
                c
            })
            .collect()
    }
}

/// The map from a solution's named coordinates into the full model: `q = G r` (the held
/// coordinates are 0), `v = G rdot`, `a = G rddot`, and the torque variables onto the motors.
#[derive(Clone, Debug)]
pub struct SagittalLift {
    /// Names of the reduced coordinates.
    names: Vec<String>,
    /// For each full coordinate, the reduced coordinate it copies, or `None` if held at 0.
    source: Vec<Option<usize>>,
    /// For each torque variable, its reduced coordinate.
    joint_coord: Vec<usize>,
    /// For each torque variable, the full coordinates of the motors it drives.
    motors: Vec<Vec<usize>>,
    /// For each reduced coordinate of a leg, its group index and joint kind (`thigh`, `calf`).
    leg: Vec<Option<(usize, String)>>,
}

impl SagittalLift {
    /// Builds the lift from the coordinate names (`x`, `z`, `pitch` and `<group>_<kind>` with
    /// the model joints `<leg>_<kind>_joint` of every leg of the group) and the torque names
    /// (each one of the coordinates).
    pub fn new(model: &Model, coordinates: &[String], joints: &[String], groups: &[ContactGroup]) -> Result<SagittalLift, VerifyError> {
        let nq = model.nq();
        let actuated = model.actuated_joint_names();
        let mut source = vec![None; nq];
        let mut leg = vec![None; coordinates.len()];
        for (c, name) in coordinates.iter().enumerate() {
            let field = format!("coordinates[{c}]");
            let mut full = Vec::new();
            if let Some(b) = BASE_NAMES.iter().position(|n| n == name) {
                full.push(b);
            } else {
                let (g, group) = groups
                    .iter()
                    .enumerate()
                    .find(|(_, g)| name.strip_prefix(g.name.as_str()).is_some_and(|rest| rest.starts_with('_')))
                    .ok_or_else(|| mismatch(&field, format!("`{name}` is neither a base coordinate nor `<contact group>_<joint kind>`")))?;
                let kind = &name[group.name.len() + 1..];
                for l in &group.legs {
                    let joint = format!("{l}_{kind}_joint");
                    let j = actuated
                        .iter()
                        .position(|n| *n == joint)
                        .ok_or_else(|| mismatch(&field, format!("`{name}` needs the model joint `{joint}`, which does not exist")))?;
                    full.push(model::BASE_DOF + j);
                }
                leg[c] = Some((g, kind.to_string()));
            }
            for i in full {
                if source[i].is_some() {
                    return Err(mismatch(&field, format!("`{name}` drives a full coordinate that another coordinate drives too")));
                }
                source[i] = Some(c);
            }
        }
        let mut joint_coord = Vec::new();
        let mut motors = Vec::new();
        for (j, name) in joints.iter().enumerate() {
            let c = coordinates
                .iter()
                .position(|n| n == name)
                .ok_or_else(|| mismatch(format!("joints[{j}]"), format!("`{name}` is not one of the coordinates")))?;
            let driven: Vec<usize> = (model::BASE_DOF..nq).filter(|&i| source[i] == Some(c)).collect();
            if driven.is_empty() {
                return Err(mismatch(format!("joints[{j}]"), format!("`{name}` drives no motor of the model")));
            }
            joint_coord.push(c);
            motors.push(driven);
        }
        Ok(SagittalLift { names: coordinates.to_vec(), source, joint_coord, motors, leg })
    }

    /// Number of reduced coordinates.
    pub fn dim(&self) -> usize {
        self.names.len()
    }

    /// Names of the reduced coordinates.
    pub fn names(&self) -> &[String] {
        &self.names
    }

    /// The full vector `G r` (coordinates, velocities or accelerations alike).
    pub fn full(&self, r: &[f64]) -> Vec<f64> {
        self.source.iter().map(|s| s.map_or(0.0, |i| r[i])).collect()
    }

    /// The reduced generalized force `G^T w` of a full one.
    pub fn project(&self, w: &[f64]) -> Vec<f64> {
        let mut out = vec![0.0; self.dim()];
        for (s, &wi) in self.source.iter().zip(w) {
            if let Some(i) = s {
                out[*i] += wi;
            }
        }
        out
    }

    /// `G^T A G` of a full square matrix.
    fn project_matrix(&self, a: &DMatrix<f64>) -> DMatrix<f64> {
        let n = self.dim();
        let mut out = DMatrix::zeros(n, n);
        for (i, si) in self.source.iter().enumerate() {
            for (j, sj) in self.source.iter().enumerate() {
                if let (Some(a_), Some(b_)) = (si, sj) {
                    out[(*a_, *b_)] += a[(i, j)];
                }
            }
        }
        out
    }

    /// The full joint torques `S tau` (length `nq`, zero on the base) of the torque variables.
    pub fn full_torque(&self, tau: &[f64]) -> Vec<f64> {
        let mut out = vec![0.0; self.source.len()];
        for (motors, &t) in self.motors.iter().zip(tau) {
            for &i in motors {
                out[i] = t;
            }
        }
        out
    }

    /// Whether full coordinate `i` is held at 0 (not driven by any reduced coordinate).
    pub fn is_held(&self, i: usize) -> bool {
        self.source[i].is_none()
    }

    /// The reduced coordinate of each torque variable.
    pub fn joint_coordinates(&self) -> &[usize] {
        &self.joint_coord
    }

    /// Number of motors each torque variable drives.
    pub fn motor_counts(&self) -> Vec<usize> {
        self.motors.iter().map(Vec::len).collect()
    }
}

/// `M(q) a + h(q, v) - tau - sum_c J_c(q)^T f_c`, the residual of the full equations of motion;
/// `tau` is the full generalized force of the motors (zero on the base), `foot_forces` pairs a
/// contact index with its world force.
pub fn equations_of_motion_residual(model: &Model, q: &[f64], v: &[f64], a: &[f64], tau: &[f64], foot_forces: &[(usize, [f64; 3])]) -> Vec<f64> {
    let mut out = vec![0.0; model.nq()];
    model::inverse_dynamics(model, q, v, a, &mut out);
    for (o, t) in out.iter_mut().zip(tau) {
        *o -= t;
    }
    subtract_contact_terms(model, q, foot_forces, &mut out);
    out
}

/// `M(q) (v+ - v-) - sum_c J_c(q)^T Lambda_c`, the residual of a plastic impact in the full model;
/// `jump` is `v+ - v-`, `foot_impulses` pairs a contact index with its world impulse.
pub fn impact_residual(model: &Model, q: &[f64], jump: &[f64], foot_impulses: &[(usize, [f64; 3])]) -> Vec<f64> {
    let mut out = (model::mass_matrix(model, q) * DVector::from_column_slice(jump)).as_slice().to_vec();
    subtract_contact_terms(model, q, foot_impulses, &mut out);
    out
}

fn subtract_contact_terms(model: &Model, q: &[f64], foot_forces: &[(usize, [f64; 3])], out: &mut [f64]) {
    let n = model.nq();
    for &(c, f) in foot_forces {
        let jac = model::contact_jacobian(model, q, c);
        for (i, o) in out.iter_mut().enumerate() {
            *o -= (0..3).map(|k| jac[k * n + i] * f[k]).sum::<f64>();
        }
    }
}

/// How far a force lies outside the friction cone `|f_t| <= mu f_n`, `f_n >= 0` (0 inside).
pub fn friction_violation(tangential: f64, normal: f64, mu: f64) -> f64 {
    (tangential.abs() - mu * normal).max(-normal).max(0.0)
}

/// A group force `(f_x, f_z)` shared equally by the group's feet, as world forces per foot
/// (lateral component 0).
pub fn split_over_feet(feet: &[usize], force: &[f64]) -> Vec<(usize, [f64; 3])> {
    let w = 1.0 / feet.len() as f64;
    feet.iter().map(|&c| (c, [force[0] * w, 0.0, force[1] * w])).collect()
}

/// The reduced constrained dynamics of one stance set: `G^T M G rddot - sum_g (J_g G)^T f_g =
/// G^T (S tau - h)` with `J_g G rddot + Jdot_g v = 0` for each stance group, `J_g` the mean of the
/// group's feet along x and z and `f_g` the group's force shared equally by its feet.
pub struct ReducedDynamics<'a> {
    /// The full model.
    pub model: &'a Model,
    /// The lift of the reduced coordinates.
    pub lift: &'a SagittalLift,
    /// Contact indices of the feet of each stance group.
    pub stance: Vec<Vec<usize>>,
}

impl ReducedDynamics<'_> {
    /// Rows `J_g G` (x and z per group) and the bias `Jdot_g v` of the stance groups.
    fn constraint_rows(&self, q: &[f64], v: &[f64]) -> (DMatrix<f64>, Vec<f64>) {
        let n = self.lift.dim();
        let nq = self.model.nq();
        let zero = vec![0.0; nq];
        let mut jac = DMatrix::zeros(FORCE_AXES.len() * self.stance.len(), n);
        let mut bias = vec![0.0; jac.nrows()];
        for (g, feet) in self.stance.iter().enumerate() {
            let w = 1.0 / feet.len() as f64;
            for &c in feet {
                let full = model::contact_jacobian(self.model, q, c);
                let acc = model::contact_acceleration(self.model, q, v, &zero, c);
                for (k, &axis) in FORCE_AXES.iter().enumerate() {
                    let row = FORCE_AXES.len() * g + k;
                    let projected = self.lift.project(&full[axis * nq..(axis + 1) * nq]);
                    for (i, p) in projected.iter().enumerate() {
                        jac[(row, i)] += w * p;
                    }
                    bias[row] += w * acc[axis];
                }
            }
        }
        (jac, bias)
    }

    /// Solves `[A, -J^T; J, 0] [x; f] = [b; c]` and splits the result.
    fn solve_kkt(&self, a: DMatrix<f64>, jac: &DMatrix<f64>, b: Vec<f64>, c: Vec<f64>) -> Option<(Vec<f64>, Vec<[f64; 2]>)> {
        let n = a.nrows();
        let m = jac.nrows();
        let mut k = DMatrix::zeros(n + m, n + m);
        k.view_mut((0, 0), (n, n)).copy_from(&a);
        k.view_mut((0, n), (n, m)).copy_from(&(-jac.transpose()));
        k.view_mut((n, 0), (m, n)).copy_from(jac);
        let rhs = DVector::from_iterator(n + m, b.into_iter().chain(c));
        let sol = k.lu().solve(&rhs)?;
        if !sol.iter().all(|x| x.is_finite()) {
            return None;
        }
        let forces = (0..self.stance.len()).map(|g| [sol[n + 2 * g], sol[n + 2 * g + 1]]).collect();
        Some((sol.as_slice()[..n].to_vec(), forces))
    }

    /// Accelerations `rddot` and group forces of the constrained dynamics at `(r, rdot)` under
    /// the torque variables `tau`; `None` if the system is singular.
    pub fn accelerations(&self, r: &[f64], rd: &[f64], tau: &[f64]) -> Option<(Vec<f64>, Vec<[f64; 2]>)> {
        let (q, v) = (self.lift.full(r), self.lift.full(rd));
        let zero = vec![0.0; self.model.nq()];
        let mut h = vec![0.0; self.model.nq()];
        model::inverse_dynamics(self.model, &q, &v, &zero, &mut h);
        let s_tau = self.lift.full_torque(tau);
        let generalized: Vec<f64> = s_tau.iter().zip(&h).map(|(t, h)| t - h).collect();
        let mass = self.lift.project_matrix(&model::mass_matrix(self.model, &q));
        let (jac, bias) = self.constraint_rows(&q, &v);
        self.solve_kkt(mass, &jac, self.lift.project(&generalized), bias.iter().map(|b| -b).collect())
    }

    /// The plastic impact of the stance groups at `(r, rdot-)`: `rdot+` with `J_g G rdot+ = 0`
    /// and the group impulses; `None` if the system is singular.
    pub fn impact(&self, r: &[f64], rd_minus: &[f64]) -> Option<(Vec<f64>, Vec<[f64; 2]>)> {
        let q = self.lift.full(r);
        let mass = self.lift.project_matrix(&model::mass_matrix(self.model, &q));
        let momentum = (&mass * DVector::from_column_slice(rd_minus)).as_slice().to_vec();
        let (jac, _) = self.constraint_rows(&q, &vec![0.0; self.model.nq()]);
        let zeros = vec![0.0; jac.nrows()];
        self.solve_kkt(mass, &jac, momentum, zeros)
    }
}

/// One state of a forward simulation.
#[derive(Clone, Debug)]
pub struct SimulatedState {
    /// Time since the start of the simulation, s.
    pub t: f64,
    /// Coordinates.
    pub r: Vec<f64>,
    /// Velocities.
    pub rd: Vec<f64>,
}

/// Integrates the constrained dynamics from `(r0, rd0)` over `duration` with `steps` classical
/// Runge-Kutta steps under the torques `torque(t)`; returns the `steps + 1` states.
pub fn simulate(
    dynamics: &ReducedDynamics<'_>,
    r0: &[f64],
    rd0: &[f64],
    duration: f64,
    steps: usize,
    torque: impl Fn(f64) -> Vec<f64>,
) -> Result<Vec<SimulatedState>, VerifyError> {
    let n = r0.len();
    let dt = duration / steps as f64;
    let derivative = |t: f64, r: &[f64], rd: &[f64]| -> Result<Vec<f64>, VerifyError> {
        dynamics
            .accelerations(r, rd, &torque(t))
            .map(|(rdd, _)| rdd)
            .ok_or_else(|| VerifyError::Singular { context: format!("forward simulation at t = {t:.4} s") })
    };
    let shifted = |x: &[f64], dx: &[f64], s: f64| -> Vec<f64> { x.iter().zip(dx).map(|(a, b)| a + s * b).collect() };
    let mut states = vec![SimulatedState { t: 0.0, r: r0.to_vec(), rd: rd0.to_vec() }];
    for step in 0..steps {
        let t = step as f64 * dt;
        let SimulatedState { r, rd, .. } = states.last().expect("starts with the initial state");
        let (k1r, k1v) = (rd.clone(), derivative(t, r, rd)?);
        let (r2, v2) = (shifted(r, &k1r, dt / 2.0), shifted(rd, &k1v, dt / 2.0));
        let k2v = derivative(t + dt / 2.0, &r2, &v2)?;
        let (r3, v3) = (shifted(r, &v2, dt / 2.0), shifted(rd, &k2v, dt / 2.0));
        let k3v = derivative(t + dt / 2.0, &r3, &v3)?;
        let (r4, v4) = (shifted(r, &v3, dt), shifted(rd, &k3v, dt));
        let k4v = derivative(t + dt, &r4, &v4)?;
        let combine = |x: &[f64], a: &[f64], b: &[f64], c: &[f64], d: &[f64]| -> Vec<f64> {
            (0..n).map(|i| x[i] + dt / 6.0 * (a[i] + 2.0 * b[i] + 2.0 * c[i] + d[i])).collect()
        };
        let next_r = combine(r, &k1r, &v2, &v3, &v4);
        let next_rd = combine(rd, &k1v, &k2v, &k3v, &k4v);
        states.push(SimulatedState { t: t + dt, r: next_r, rd: next_rd });
    }
    Ok(states)
}

/// The quadratic interpolant through the points of a domain (knot, midpoint, knot on each
/// interval, as Hermite-Simpson collocation implies for its controls) at phase `s` in [0, 1].
pub fn interpolate_quadratic(points: &[Vec<f64>], s: f64) -> Vec<f64> {
    let intervals = (points.len() - 1) / 2;
    let u = s.clamp(0.0, 1.0) * intervals as f64;
    let i = (u.floor() as usize).min(intervals - 1);
    let w = u - i as f64;
    let weights = [2.0 * (w - 0.5) * (w - 1.0), -4.0 * w * (w - 1.0), 2.0 * w * (w - 0.5)];
    let (a, b, c) = (&points[2 * i], &points[2 * i + 1], &points[2 * i + 2]);
    (0..a.len()).map(|k| weights[0] * a[k] + weights[1] * b[k] + weights[2] * c[k]).collect()
}

/// The full state of one point.
struct FullState {
    q: Vec<f64>,
    v: Vec<f64>,
    a: Vec<f64>,
}

/// Everything `verify` needs about a solution and its problem.
struct Verifier<'a> {
    solution: &'a SolutionFile,
    problem: &'a Problem,
    model: Model,
    lift: SagittalLift,
    /// Contact indices of each group's feet.
    feet: Vec<Vec<usize>>,
    tol: Tolerances,
    checks: Checks,
}

/// Verifies a solution against the problem file it names (`solution.problem`) with the default
/// tolerances.
pub fn verify(solution: &SolutionFile) -> Result<VerifyReport, VerifyError> {
    let problem = Problem::load(&solution.problem)?;
    verify_against(solution, &problem, &Tolerances::default())
}

/// Verifies a solution against an already loaded problem with the given tolerances.
pub fn verify_against(solution: &SolutionFile, problem: &Problem, tolerances: &Tolerances) -> Result<VerifyReport, VerifyError> {
    let mut v = Verifier::new(solution, problem, tolerances.clone())?;
    v.check_points();
    v.check_stance_feet();
    v.check_events()?;
    v.check_cycle();
    let (held_joint_torques, cost_of_transport) = (v.held_joint_torques(), v.cost_of_transport());
    let simulation = v.simulate_domains()?;
    let checks = v.checks.finish();
    Ok(VerifyReport {
        gait: solution.gait.clone(),
        speed: problem.file.speed,
        solver_status: solution.status.clone(),
        passed: checks.iter().all(|c| c.passed),
        tolerances: tolerances.clone(),
        checks,
        held_joint_torques,
        cost_of_transport,
        simulation,
    })
}

impl<'a> Verifier<'a> {
    fn new(solution: &'a SolutionFile, problem: &'a Problem, tol: Tolerances) -> Result<Self, VerifyError> {
        let groups = &problem.gait.groups;
        let frames: Vec<&str> = groups.iter().flat_map(|g| g.frames.iter().map(String::as_str)).collect();
        let model = Model::from_urdf_file(&problem.file.model, &frames)?;
        let lift = SagittalLift::new(&model, &solution.coordinates, &solution.joints, groups)?;
        let feet = groups
            .iter()
            .map(|g| g.frames.iter().map(|f| model.contact_names().iter().position(|c| c == f).expect("loaded as a contact")).collect())
            .collect();
        let v = Verifier { solution, problem, model, lift, feet, tol, checks: Checks::default() };
        v.check_shape()?;
        Ok(v)
    }

    /// The solution has the problem's cycle and every vector its length.
    fn check_shape(&self) -> Result<(), VerifyError> {
        let (sol, gait) = (self.solution, &self.problem.gait);
        let names: Vec<&str> = gait.groups.iter().map(|g| g.name.as_str()).collect();
        if sol.groups != names {
            return Err(mismatch("groups", format!("{:?}, but the problem's contact groups are {names:?}", sol.groups)));
        }
        if sol.domains.len() != gait.domains.len() || sol.events.len() != gait.events.len() {
            return Err(mismatch(
                "domains",
                format!("{} domains and {} events, the problem has {} of each", sol.domains.len(), sol.events.len(), gait.domains.len()),
            ));
        }
        let (n, m) = (self.lift.dim(), sol.joints.len());
        for (d, (ds, dp)) in sol.domains.iter().zip(&gait.domains).enumerate() {
            let stance: Vec<&str> = dp.stance.iter().map(|&g| names[g]).collect();
            if ds.stance != stance {
                return Err(mismatch(format!("domains[{d}].stance"), format!("{:?}, the problem has {stance:?}", ds.stance)));
            }
            if ds.points.len() != 2 * dp.intervals + 1 {
                return Err(mismatch(
                    format!("domains[{d}].points"),
                    format!("{} points, the problem's {} intervals need {}", ds.points.len(), dp.intervals, 2 * dp.intervals + 1),
                ));
            }
            if !(ds.duration.is_finite() && ds.duration > 0.0) {
                return Err(mismatch(format!("domains[{d}].duration"), format!("must be positive, got {}", ds.duration)));
            }
            for (k, p) in ds.points.iter().enumerate() {
                let field = |f: &str| format!("domains[{d}].points[{k}].{f}");
                for (what, len, want) in [("r", p.r.len(), n), ("rd", p.rd.len(), n), ("rdd", p.rdd.len(), n), ("tau", p.tau.len(), m)] {
                    if len != want {
                        return Err(mismatch(field(what), format!("has {len} entries, expected {want}")));
                    }
                }
                if p.forces.len() != stance.len() || p.forces.iter().any(|f| f.len() != FORCE_AXES.len()) {
                    return Err(mismatch(field("forces"), format!("expected {} forces of 2 components", stance.len())));
                }
            }
        }
        for (e, (es, ep)) in sol.events.iter().zip(&gait.events).enumerate() {
            let want = if ep.kind == EventKind::TouchDown { gait.domains[ep.to].stance.len() } else { 0 };
            if es.impulses.len() != want || es.impulses.iter().any(|i| i.len() != FORCE_AXES.len()) {
                return Err(mismatch(format!("events[{e}].impulses"), format!("expected {want} impulses of 2 components")));
            }
        }
        if !sol.coordinates.iter().any(|c| c == "x") {
            return Err(mismatch("coordinates", "has no `x`: the average speed and cost of transport need it"));
        }
        Ok(())
    }

    fn domain(&self, d: usize) -> &'a DomainSolution {
        &self.solution.domains[d]
    }

    fn at(&self, d: usize, point: Option<usize>, item: Option<&str>) -> Option<Location> {
        Some(Location {
            domain: d,
            domain_name: self.domain(d).name.clone(),
            point,
            item: item.map(str::to_string),
        })
    }

    fn state(&self, p: &PointSolution) -> FullState {
        FullState { q: self.lift.full(&p.r), v: self.lift.full(&p.rd), a: self.lift.full(&p.rdd) }
    }

    fn foot_name(&self, c: usize) -> &str {
        &self.model.contact_names()[c]
    }

    fn x_index(&self) -> usize {
        self.solution.coordinates.iter().position(|c| c == "x").expect("checked in check_shape")
    }

    /// The full-model residual at a point, its forces shared over the stance feet.
    fn point_residual(&self, d: usize, p: &PointSolution, s: &FullState) -> Vec<f64> {
        let stance = &self.problem.gait.domains[d].stance;
        let forces: Vec<(usize, [f64; 3])> =
            stance.iter().zip(&p.forces).flat_map(|(&g, f)| split_over_feet(&self.feet[g], f)).collect();
        equations_of_motion_residual(&self.model, &s.q, &s.v, &s.a, &self.lift.full_torque(&p.tau), &forces)
    }

    /// Checks at every point: equations of motion, feet, forces and bounds.
    fn check_points(&mut self) {
        let gait = &self.problem.gait;
        let file = &self.problem.file;
        let b = &file.bounds;
        let deg = |v: [f64; 2]| [v[0].to_radians(), v[1].to_radians()];
        let names = self.solution.coordinates.clone();
        let limits = self.model.joint_limits().to_vec();
        let (tol_eq, tol_b) = (Some(self.tol.equation), Some(self.tol.bound));
        let interval = |v: f64, [lo, hi]: [f64; 2]| (lo - v).max(v - hi).max(0.0);
        for d in 0..gait.domains.len() {
            let domain = &gait.domains[d];
            let ds = self.domain(d);
            let last = ds.points.len() - 1;
            let event = &gait.events[d];
            let previous = &gait.events[(d + gait.domains.len() - 1) % gait.domains.len()];
            for (k, p) in ds.points.iter().enumerate() {
                let s = self.state(p);
                let res = self.point_residual(d, p, &s);
                for (i, &r) in res.iter().enumerate() {
                    let coord = if i < model::BASE_DOF { BASE_NAMES[i].to_string() } else { self.model.actuated_joint_names()[i - model::BASE_DOF].clone() };
                    let at = self.at(d, Some(k), Some(&coord));
                    if SAGITTAL_BASE.contains(&i) {
                        self.checks.record("equations of motion: x, z, pitch rows", "N, N m", tol_eq, r.abs(), at);
                    } else if i < model::BASE_DOF {
                        self.checks.record(&format!("unbalanced {} (reduction's lateral need)", lateral_name(i)), "N or N m", None, r.abs(), at);
                    } else if !self.lift.is_held(i) {
                        self.checks.record("equations of motion: leg joint rows", "N m", tol_eq, r.abs(), at);
                    }
                }
                // Feet.
                for (g, feet) in self.feet.iter().enumerate() {
                    for &c in feet {
                        let foot = self.foot_name(c).to_string();
                        let at = self.at(d, Some(k), Some(&foot));
                        if domain.in_stance(g) {
                            let acc = model::contact_acceleration(&self.model, &s.q, &s.v, &s.a, c);
                            self.checks.record("stance foot acceleration", "m/s^2", tol_eq, inf_norm(&acc), at);
                        } else {
                            let z = model::contact_position(&self.model, &s.q, c)[2];
                            // Where the foot has just lifted (still a stance foot's height) or
                            // lands (the touch-down guard) the stance and event checks apply.
                            let just_lifted = k == 0 && previous.kind == EventKind::LiftOff && previous.groups.contains(&g);
                            let lands = k == last && event.kind == EventKind::TouchDown && event.groups.contains(&g);
                            if !just_lifted && !lands {
                                self.checks.record("swing foot below ground", "m", tol_b, (-z).max(0.0), at.clone());
                            }
                            if domain.is_flight() && k == domain.intervals {
                                self.checks.record("flight clearance at mid-flight", "m", tol_b, (file.flight_clearance - z).max(0.0), at);
                            }
                        }
                    }
                }
                // Forces.
                for (i, &g) in domain.stance.iter().enumerate() {
                    let f = &p.forces[i];
                    let at = self.at(d, Some(k), Some(&gait.groups[g].name));
                    self.checks.record("friction cone and unilateral force", "N", tol_b, friction_violation(f[0], f[1], file.friction), at.clone());
                    if k == last && event.kind == EventKind::LiftOff && event.groups.contains(&g) {
                        self.checks.record("force of a lifting group at lift-off", "N", tol_b, inf_norm(f), at);
                    }
                }
                // Bounds on the base.
                let by_name = |n: &str| names.iter().position(|c| c == n);
                if let Some(i) = by_name("pitch") {
                    self.checks.record("pitch bounds", "rad", tol_b, interval(p.r[i], deg(b.pitch_deg)), self.at(d, Some(k), None));
                }
                if let Some(i) = by_name("z") {
                    self.checks.record("height bounds", "m", tol_b, interval(p.r[i], b.height), self.at(d, Some(k), None));
                }
                // Bounds on the joints: the motors' URDF limits and the problem's ranges.
                for (j, &c) in self.lift.joint_coordinates().to_vec().iter().enumerate() {
                    let at = self.at(d, Some(k), Some(&names[c]));
                    let motors = self.lift.motors[j].clone();
                    let lim = |f: fn(&model::JointLimits) -> f64| motors.iter().map(|&i| f(&limits[i - model::BASE_DOF])).collect::<Vec<_>>();
                    let urdf = [lim(|l| l.lower).into_iter().fold(f64::NEG_INFINITY, f64::max), lim(|l| l.upper).into_iter().fold(f64::INFINITY, f64::min)];
                    self.checks.record("joint position limits (URDF)", "rad", tol_b, interval(p.r[c], urdf), at.clone());
                    if let Some((g, kind)) = &self.lift.leg[c] {
                        let range = match kind.as_str() {
                            "thigh" => Some(deg(b.thigh_deg)),
                            "calf" if domain.in_stance(*g) => Some(deg(b.stance_calf_deg)),
                            "calf" => Some(deg(b.calf_deg)),
                            _ => None,
                        };
                        if let Some(range) = range {
                            self.checks.record("joint ranges of the problem", "rad", tol_b, interval(p.r[c], range), at.clone());
                        }
                    }
                    let speed = lim(|l| l.velocity).into_iter().fold(f64::INFINITY, f64::min);
                    let effort = lim(|l| l.effort).into_iter().fold(f64::INFINITY, f64::min);
                    let (speed_tol, effort_tol) = (b.model_velocity_limits.then_some(self.tol.bound), b.model_torque_limits.then_some(self.tol.bound));
                    self.checks.record("joint speed limits (URDF)", "rad/s", speed_tol, (p.rd[c].abs() - speed).max(0.0), at.clone());
                    self.checks.record("joint torque limits (URDF)", "N m", effort_tol, (p.tau[j].abs() - effort).max(0.0), at);
                }
            }
            self.check_virtual_constraints(d);
            let bounds = domain.duration_bounds;
            self.checks.record("duration bounds", "s", tol_b, interval(ds.duration, [bounds.0, bounds.1]), self.at(d, None, None));
        }
    }

    /// How closely the joints whose polynomial is imposed follow it (report-only: the NLP imposes
    /// position and velocity at the first point and the acceleration at every point).
    fn check_virtual_constraints(&mut self, d: usize) {
        let ds = self.domain(d);
        for name in &ds.bezier_imposed {
            let (Some(j), Some(c)) = (self.solution.joints.iter().position(|n| n == name), self.solution.coordinates.iter().position(|n| n == name)) else {
                continue;
            };
            let Some(alpha) = ds.bezier.get(j) else { continue };
            for (k, p) in ds.points.iter().enumerate() {
                let (value, second) = bezier(alpha, p.s);
                let at = self.at(d, Some(k), Some(name));
                self.checks.record("virtual constraint: |r - B(s)|", "rad", None, (p.r[c] - value).abs(), at.clone());
                let residual = (p.rdd[c] - second / (ds.duration * ds.duration)).abs();
                self.checks.record("virtual constraint: |rddot - B''(s)/T^2|", "rad/s^2", None, residual, at);
            }
        }
    }

    /// Where the stance of group `g` that is under way in domain `d` began: the first point of
    /// that domain, and whether it lies in the previous stride (its x then is one stride back).
    fn stance_start(&self, d: usize, g: usize) -> (usize, bool) {
        let domains = &self.problem.gait.domains;
        let count = domains.len();
        let (mut start, mut previous_stride) = (d, false);
        for _ in 1..count {
            let before = (start + count - 1) % count;
            if !domains[before].in_stance(g) {
                break;
            }
            previous_stride |= start == 0;
            start = before;
        }
        (start, previous_stride)
    }

    /// Every stance foot stays where it touched down, on the ground, at rest.
    fn check_stance_feet(&mut self) {
        let gait = &self.problem.gait;
        let x = self.x_index();
        let stride_distance = self.x_end() - self.domain(0).points[0].r[x];
        let (tol_p, tol_v) = (Some(self.tol.stance_position), Some(self.tol.stance_velocity));
        for d in 0..gait.domains.len() {
            for &g in &gait.domains[d].stance {
                let (start, previous_stride) = self.stance_start(d, g);
                let anchor = self.state(&self.domain(start).points[0]);
                for &c in &self.feet[g].clone() {
                    let mut reference = model::contact_position(&self.model, &anchor.q, c);
                    if previous_stride {
                        reference[0] -= stride_distance;
                    }
                    let foot = self.foot_name(c).to_string();
                    for (k, p) in self.domain(d).points.iter().enumerate() {
                        let s = self.state(p);
                        let pos = model::contact_position(&self.model, &s.q, c);
                        let vel = model::contact_velocity(&self.model, &s.q, &s.v, c);
                        let at = self.at(d, Some(k), Some(&foot));
                        self.checks.record("stance foot height", "m", tol_p, pos[2].abs(), at.clone());
                        let slip = (pos[0] - reference[0]).abs().max((pos[1] - reference[1]).abs());
                        self.checks.record("stance foot slip since touch-down (x, y)", "m", tol_p, slip, at.clone());
                        self.checks.record("stance foot velocity", "m/s", tol_v, inf_norm(&vel), at);
                    }
                }
            }
        }
    }

    fn x_end(&self) -> f64 {
        let last = self.solution.domains.last().expect("a gait has domains");
        last.points.last().expect("a domain has points").r[self.x_index()]
    }

    /// Continuity, periodicity, touch-down guards and velocity windows, and impacts.
    fn check_events(&mut self) -> Result<(), VerifyError> {
        let gait = &self.problem.gait;
        let file = &self.problem.file;
        let x = self.x_index();
        let names = self.solution.coordinates.clone();
        let (tol_eq, tol_b) = (Some(self.tol.equation), Some(self.tol.bound));
        for (e, event) in gait.events.iter().enumerate() {
            let (d, to) = (event.from, event.to);
            let before = self.domain(d).points.last().expect("a domain has points");
            let after = &self.domain(to).points[0];
            let last = self.domain(d).points.len() - 1;
            let family = if to == 0 { "periodicity" } else { "continuity" };
            let label = format!("{} -> {}", self.domain(d).name, self.domain(to).name);
            for c in (0..names.len()).filter(|&c| !(to == 0 && c == x)) {
                let item = format!("{label} {}", names[c]);
                self.checks.record(&format!("{family} of the coordinates"), "m or rad", tol_eq, (after.r[c] - before.r[c]).abs(), self.at(d, Some(last), Some(&item)));
                if event.kind == EventKind::LiftOff {
                    let jump = (after.rd[c] - before.rd[c]).abs();
                    self.checks.record(&format!("{family} of the velocities at lift-off"), "m/s or rad/s", tol_eq, jump, self.at(d, Some(last), Some(&item)));
                }
            }
            if event.kind == EventKind::LiftOff {
                continue;
            }
            let s = self.state(before);
            for &g in &event.groups {
                for &c in &self.feet[g].clone() {
                    let foot = self.foot_name(c).to_string();
                    let at = self.at(d, Some(last), Some(&foot));
                    let z = model::contact_position(&self.model, &s.q, c)[2];
                    self.checks.record("touch-down guard (landing foot height)", "m", tol_eq, z.abs(), at.clone());
                    let vel = model::contact_velocity(&self.model, &s.q, &s.v, c);
                    let w = &file.touchdown_velocity;
                    let outside = |v: f64, [lo, hi]: [f64; 2]| (lo - v).max(v - hi).max(0.0);
                    let violation = outside(vel[0], w.horizontal).max(outside(vel[2], w.vertical));
                    self.checks.record("touch-down velocity window", "m/s", tol_b, violation, at);
                }
            }
            // The impact into the next domain's stance set.
            let stance = &gait.domains[to].stance;
            let impulses = &self.solution.events[e].impulses;
            let split: Vec<(usize, [f64; 3])> = stance.iter().zip(impulses).flat_map(|(&g, i)| split_over_feet(&self.feet[g], i)).collect();
            let v_plus = self.lift.full(&after.rd);
            let jump: Vec<f64> = v_plus.iter().zip(&s.v).map(|(a, b)| a - b).collect();
            let res = impact_residual(&self.model, &s.q, &jump, &split);
            for (i, &r) in res.iter().enumerate() {
                let at = self.at(d, Some(last), Some(&label));
                if !self.lift.is_held(i) {
                    self.checks.record("impact: momentum balance, driven rows", "N s or N m s", tol_eq, r.abs(), at);
                } else if i < model::BASE_DOF {
                    self.checks.record("impact: lateral impulse the reduction lacks", "N s or N m s", None, r.abs(), at);
                } else {
                    self.checks.record("impact: held-joint impulse", "N m s", None, r.abs(), at);
                }
            }
            for &g in stance {
                for &c in &self.feet[g].clone() {
                    let vel = model::contact_velocity(&self.model, &s.q, &v_plus, c);
                    let foot = self.foot_name(c).to_string();
                    self.checks.record("post-impact stance foot velocity", "m/s", tol_eq, inf_norm(&vel), self.at(d, Some(last), Some(&foot)));
                }
            }
            for (&g, imp) in stance.iter().zip(impulses) {
                let at = self.at(d, Some(last), Some(&gait.groups[g].name));
                self.checks.record("impulse friction cone", "N s", tol_b, friction_violation(imp[0], imp[1], file.friction), at);
            }
            let dynamics = ReducedDynamics { model: &self.model, lift: &self.lift, stance: stance.iter().map(|&g| self.feet[g].clone()).collect() };
            let (rd_plus, _) = dynamics
                .impact(&before.r, &before.rd)
                .ok_or_else(|| VerifyError::Singular { context: format!("impact {label}") })?;
            let diff = rd_plus.iter().zip(&after.rd).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
            self.checks.record("impact map: recomputed rdot+ vs solution", "m/s or rad/s", None, diff, self.at(d, Some(last), Some(&label)));
        }
        Ok(())
    }

    /// The average speed over the cycle.
    fn check_cycle(&mut self) {
        let stride: f64 = self.solution.domains.iter().map(|d| d.duration).sum();
        let distance = self.x_end() - self.domain(0).points[0].r[self.x_index()];
        let error = (distance / stride - self.problem.file.speed).abs();
        self.checks.record("average speed (x_end - x_start) / stride", "m/s", Some(self.tol.equation), error, None);
    }

    /// The torque each held joint needs, from its row of the full equations of motion.
    fn held_joint_torques(&self) -> Vec<HeldJointTorque> {
        let held: Vec<usize> = (model::BASE_DOF..self.model.nq()).filter(|&i| self.lift.is_held(i)).collect();
        let mut out: Vec<HeldJointTorque> = held
            .iter()
            .map(|&i| HeldJointTorque {
                joint: self.model.actuated_joint_names()[i - model::BASE_DOF].clone(),
                max_abs: 0.0,
                at: None,
                effort_limit: self.model.joint_limits()[i - model::BASE_DOF].effort,
            })
            .collect();
        for (d, ds) in self.solution.domains.iter().enumerate() {
            for (k, p) in ds.points.iter().enumerate() {
                let res = self.point_residual(d, p, &self.state(p));
                for (h, &i) in out.iter_mut().zip(&held) {
                    if res[i].abs() > h.max_abs {
                        h.max_abs = res[i].abs();
                        h.at = self.at(d, Some(k), None);
                    }
                }
            }
        }
        out
    }

    /// The cost of transport from the torques and joint speeds, every motor counted.
    fn cost_of_transport(&mut self) -> CostOfTransport {
        let coords = self.lift.joint_coordinates().to_vec();
        let motors = self.lift.motor_counts();
        let power = |p: &PointSolution| -> f64 { coords.iter().zip(&motors).enumerate().map(|(j, (&c, &n))| n as f64 * (p.tau[j] * p.rd[c]).abs()).sum() };
        let (mut simpson, mut trapezoid) = (0.0, 0.0);
        for ds in &self.solution.domains {
            let e: Vec<f64> = ds.points.iter().map(power).collect();
            let intervals = (e.len() - 1) / 2;
            let h = ds.duration / intervals as f64;
            for i in 0..intervals {
                simpson += h / 6.0 * (e[2 * i] + 4.0 * e[2 * i + 1] + e[2 * i + 2]);
            }
            trapezoid += e.windows(2).map(|w| h / 4.0 * (w[0] + w[1])).sum::<f64>();
        }
        let distance = self.x_end() - self.domain(0).points[0].r[self.x_index()];
        let weight = self.model.total_mass() * model::GRAVITY * distance;
        let cot = CostOfTransport { summary: self.solution.summary.cost_of_transport, simpson: simpson / weight, trapezoid: trapezoid / weight };
        let relative = (cot.simpson - cot.summary).abs() / cot.summary.abs().max(f64::MIN_POSITIVE);
        self.checks.record("cost of transport: Simpson vs summary (relative)", "1", Some(self.tol.cost_of_transport), relative, None);
        cot
    }

    /// Simulates every domain from its first state under its solved torques.
    fn simulate_domains(&self) -> Result<Vec<DomainDrift>, VerifyError> {
        let gait = &self.problem.gait;
        let mut out = Vec::new();
        for (d, ds) in self.solution.domains.iter().enumerate() {
            let dynamics = ReducedDynamics {
                model: &self.model,
                lift: &self.lift,
                stance: gait.domains[d].stance.iter().map(|&g| self.feet[g].clone()).collect(),
            };
            let torques: Vec<Vec<f64>> = ds.points.iter().map(|p| p.tau.clone()).collect();
            let last = ds.points.len() - 1;
            let first = &ds.points[0];
            let states = simulate(&dynamics, &first.r, &first.rd, ds.duration, last * STEPS_PER_POINT, |t| {
                interpolate_quadratic(&torques, t / ds.duration)
            })
            .map_err(|e| match e {
                VerifyError::Singular { context } => VerifyError::Singular { context: format!("domain {}: {context}", ds.name) },
                other => other,
            })?;
            let gap = |a: &[f64], b: &[f64]| -> (f64, usize) {
                a.iter().zip(b).map(|(x, y)| (x - y).abs()).enumerate().fold((0.0, 0), |best, (i, v)| if v > best.0 { (v, i) } else { best })
            };
            let max_position = ds.points.iter().enumerate().map(|(k, p)| gap(&states[k * STEPS_PER_POINT].r, &p.r).0).fold(0.0, f64::max);
            let end = states.last().expect("the simulation has states");
            let (end_position, worst) = gap(&end.r, &ds.points[last].r);
            out.push(DomainDrift {
                domain: ds.name.clone(),
                end_position,
                end_position_coordinate: self.lift.names()[worst].clone(),
                end_velocity: gap(&end.rd, &ds.points[last].rd).0,
                max_position,
            });
        }
        Ok(out)
    }
}

/// A Bezier polynomial of any order in the Bernstein basis at `s`: its value and its second
/// derivative in `s`.
fn bezier(alpha: &[f64], s: f64) -> (f64, f64) {
    fn basis(coefficients: &[f64], s: f64) -> f64 {
        let n = coefficients.len() - 1;
        let mut binomial = 1.0;
        let mut sum = 0.0;
        for (r, a) in coefficients.iter().enumerate() {
            sum += a * binomial * s.powi(r as i32) * (1.0 - s).powi((n - r) as i32);
            binomial = binomial * (n - r) as f64 / (r + 1) as f64;
        }
        sum
    }
    let n = alpha.len() - 1;
    let differences: Vec<f64> = alpha.windows(3).map(|w| w[2] - 2.0 * w[1] + w[0]).collect();
    let second = if n >= 2 { (n * (n - 1)) as f64 * basis(&differences, s) } else { 0.0 };
    (basis(alpha, s), second)
}

fn lateral_name(i: usize) -> &'static str {
    match i {
        1 => "y force",
        3 => "yaw moment",
        _ => "roll moment",
    }
}

fn inf_norm(v: &[f64]) -> f64 {
    v.iter().map(|x| x.abs()).fold(0.0, f64::max)
}

/// Where a solution's problem file is: as written if it exists (relative to the current
/// folder), else relative to the solution file's folder.
pub fn problem_path(solution: &SolutionFile, solution_path: &std::path::Path) -> PathBuf {
    if solution.problem.is_absolute() || solution.problem.exists() {
        return solution.problem.clone();
    }
    solution_path.parent().map(|dir| dir.join(&solution.problem)).filter(|p| p.exists()).unwrap_or_else(|| solution.problem.clone())
}
