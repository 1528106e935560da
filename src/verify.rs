//! Independent re-check of a solved gait: the physics of a solution file, evaluated in the full
//! 18-coordinate model without the NLP's blocks, and a forward simulation of every domain.
//!
//! This module owns its own lift from the solution's named coordinates into the full model
//! ([`CoordinateLift`]: base names to the base, model joint names to their joints,
//! `<group>_<thigh|calf>` to every leg of the group, the rest (a sagittal problem's y, yaw, roll
//! and hips) held at 0), the reduced constrained dynamics
//! used to simulate ([`ReducedDynamics`]), and the report ([`VerifyReport`]). It reads the
//! problem file (for bounds, groups and the cycle) and the model; it must not call the
//! transcription, the coordinate map of `coords` or the robot of `robot`, so that a bug there
//! shows up here instead of being repeated.
//!
//! Every residual is the largest over the points of the solution, with where it occurs. A check
//! either has a tolerance ([`Tolerances`]) and can fail the report, or is report-only (the
//! reduction's lateral and hip needs, the recomputed impact map, the trapezoid cost, the forward
//! simulation's drift), shown so that a reader can judge it.

mod physics;
mod report;

use rayon::prelude::*;
use serde::Serialize;

use crate::gait::EventKind;
use crate::model::{self, Model, ModelError};
use crate::problem::{
    ContactFrame, CostIntegral, FrictionModel, ImpactConfiguration, Problem, ProblemError, StanceRows,
};
use crate::solution::{DomainSolution, PointSolution, SolutionFile};

pub use physics::{
    equations_of_motion_residual, friction_violation, impact_residual, interpolate_quadratic, mirror_of_coordinates,
    simulate, split_over_feet, CoordinateLift, ReducedDynamics, SimulatedState, BASE_NAMES, SAGITTAL_FORCE_AXES,
    SPATIAL_FORCE_AXES,
};
use report::Checks;
pub use report::{Check, CostOfTransport, DomainDrift, HeldJointTorque, Location, VerifyReport};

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
        Tolerances {
            equation: 1e-6,
            bound: 1e-6,
            stance_position: 1e-4,
            stance_velocity: 1e-3,
            cost_of_transport: 1e-4,
        }
    }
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
    lift: CoordinateLift,
    /// Contact indices of each group's feet.
    feet: Vec<Vec<usize>>,
    /// For a mirrored half stride, the mirror image of the coordinates `(source, sign)`.
    mirror: Option<(Vec<usize>, Vec<f64>)>,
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
pub fn verify_against(
    solution: &SolutionFile,
    problem: &Problem,
    tolerances: &Tolerances,
) -> Result<VerifyReport, VerifyError> {
    verify_with(solution, problem, tolerances, Simulation::Run)
}

/// [`verify_against`] without the forward simulation: the same checks and verdict, an empty
/// [`VerifyReport::simulation`]. The simulation is report-only and most of verify's work (about
/// five sixths of its instructions on BG), so a caller that needs only the verdict, as a study's
/// workers do, saves it.
pub fn judge_against(
    solution: &SolutionFile,
    problem: &Problem,
    tolerances: &Tolerances,
) -> Result<VerifyReport, VerifyError> {
    verify_with(solution, problem, tolerances, Simulation::Skip)
}

/// Whether a verification simulates the domains forward.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Simulation {
    Run,
    Skip,
}

fn verify_with(
    solution: &SolutionFile,
    problem: &Problem,
    tolerances: &Tolerances,
    simulation: Simulation,
) -> Result<VerifyReport, VerifyError> {
    // A problem that relaxes equalities by `equality_tolerance` (the authors' problem) is
    // held to it: an equation to ten times it (a check combines rows: the average speed divides
    // the relaxed distance by the stride), the cost of transport (its slack rows relaxed too) to
    // ten times it. Where the stance feet are follows from relaxed collocation rows integrated
    // over the stance (measured: 1 to 4 cm and 6 cm/s of drift at 1e-3), so it is not judged.
    let relax = problem.file().equality_tolerance;
    let tolerances = &if relax > 0.0 {
        Tolerances {
            equation: tolerances.equation.max(10.0 * relax),
            stance_position: f64::INFINITY,
            stance_velocity: f64::INFINITY,
            cost_of_transport: tolerances.cost_of_transport.max(10.0 * relax),
            ..tolerances.clone()
        }
    } else {
        tolerances.clone()
    };
    let mut v = Verifier::new(solution, problem, tolerances.clone())?;
    v.check_points();
    v.check_stance_feet();
    v.check_events()?;
    v.check_cycle();
    let (held_joint_torques, cost_of_transport) = (v.held_joint_torques(), v.cost_of_transport());
    // Judged against the motor's limit only where the problem bounds it (report-only otherwise).
    let held_tol = problem.file().bounds.held_joint_torque_limits.then_some(tolerances.bound);
    for h in &held_joint_torques {
        let excess = (h.max_abs - h.effort_limit).max(0.0);
        v.checks.record("held joint torque limits (URDF)", "N m", held_tol, excess, h.at.clone());
    }
    let simulation = match simulation {
        Simulation::Run => v.simulate_domains()?,
        Simulation::Skip => Vec::new(),
    };
    let checks = v.checks.finish();
    Ok(VerifyReport {
        gait: solution.gait.clone(),
        speed: problem.file().speed,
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
        let groups = &problem.gait().groups;
        let model = problem.contact_model()?;
        let lift = CoordinateLift::new(&model, &solution.coordinates, &solution.joints, groups)?;
        let feet = groups
            .iter()
            .map(|g| {
                g.frames
                    .iter()
                    .map(|f| model.contact_names().iter().position(|c| c == f).expect("loaded as a contact"))
                    .collect()
            })
            .collect();
        let mirror = match &problem.gait().mirror {
            Some(m) => {
                let legs: Vec<(String, String)> =
                    (0..groups.len()).map(|g| (groups[g].legs[0].clone(), groups[m[g]].legs[0].clone())).collect();
                let leg_feet: Vec<(String, usize)> = groups
                    .iter()
                    .zip(&feet)
                    .flat_map(|(g, f): (&crate::gait::ContactGroup, &Vec<usize>)| {
                        g.legs.iter().cloned().zip(f.iter().copied()).collect::<Vec<_>>()
                    })
                    .collect();
                Some(mirror_of_coordinates(&model, &lift, &leg_feet, &legs)?)
            }
            None => None,
        };
        let v = Verifier { solution, problem, model, lift, feet, mirror, tol, checks: Checks::default() };
        v.check_shape()?;
        Ok(v)
    }

    /// The solution has the problem's cycle and every vector its length.
    fn check_shape(&self) -> Result<(), VerifyError> {
        let (sol, gait) = (self.solution, self.problem.gait());
        let names: Vec<&str> = gait.groups.iter().map(|g| g.name.as_str()).collect();
        if sol.groups != names {
            return Err(mismatch(
                "groups",
                format!("{:?}, but the problem's contact groups are {names:?}", sol.groups),
            ));
        }
        if sol.domains.len() != gait.domains.len() || sol.events.len() != gait.events.len() {
            return Err(mismatch(
                "domains",
                format!(
                    "{} domains and {} events, the problem has {} of each",
                    sol.domains.len(),
                    sol.events.len(),
                    gait.domains.len()
                ),
            ));
        }
        let (n, m, axes) = (self.lift.dim(), sol.joints.len(), self.lift.force_axes().len());
        for (d, (ds, dp)) in sol.domains.iter().zip(&gait.domains).enumerate() {
            let stance: Vec<&str> = dp.stance.iter().map(|&g| names[g]).collect();
            if ds.stance != stance {
                return Err(mismatch(
                    format!("domains[{d}].stance"),
                    format!("{:?}, the problem has {stance:?}", ds.stance),
                ));
            }
            if ds.points.len() != 2 * dp.intervals + 1 {
                return Err(mismatch(
                    format!("domains[{d}].points"),
                    format!(
                        "{} points, the problem's {} intervals need {}",
                        ds.points.len(),
                        dp.intervals,
                        2 * dp.intervals + 1
                    ),
                ));
            }
            if !(ds.duration.is_finite() && ds.duration > 0.0) {
                return Err(mismatch(
                    format!("domains[{d}].duration"),
                    format!("must be positive, got {}", ds.duration),
                ));
            }
            for (k, p) in ds.points.iter().enumerate() {
                let field = |f: &str| format!("domains[{d}].points[{k}].{f}");
                for (what, len, want) in
                    [("r", p.r.len(), n), ("rd", p.rd.len(), n), ("rdd", p.rdd.len(), n), ("tau", p.tau.len(), m)]
                {
                    if len != want {
                        return Err(mismatch(field(what), format!("has {len} entries, expected {want}")));
                    }
                }
                if p.forces.len() != stance.len() || p.forces.iter().any(|f| f.len() != axes) {
                    return Err(mismatch(
                        field("forces"),
                        format!("expected {} forces of {axes} components", stance.len()),
                    ));
                }
            }
        }
        for (e, (es, ep)) in sol.events.iter().zip(&gait.events).enumerate() {
            // A lift-off carries impulses only under FROST's lift-off impact (then the velocity
            // jump it makes is checked as an impact).
            let stance = gait.domains[ep.to].stance.len();
            let want = if ep.kind == EventKind::TouchDown { stance } else { es.impulses.len().min(stance) };
            if es.impulses.len() != want || es.impulses.iter().any(|i| i.len() != axes) {
                return Err(mismatch(
                    format!("events[{e}].impulses"),
                    format!("expected {want} impulses of {axes} components"),
                ));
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
        Some(Location { domain: d, domain_name: self.domain(d).name.clone(), point, item: item.map(str::to_string) })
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
        let stance = &self.problem.gait().domains[d].stance;
        let forces: Vec<(usize, [f64; 3])> = stance
            .iter()
            .zip(&p.forces)
            .flat_map(|(&g, f)| split_over_feet(&self.feet[g], self.lift.force_axes(), f))
            .collect();
        equations_of_motion_residual(&self.model, &s.q, &s.v, &s.a, &self.lift.full_torque(&p.tau), &forces)
    }

    /// Checks at every point: equations of motion, feet, forces and bounds; and each domain's
    /// duration and virtual constraints.
    fn check_points(&mut self) {
        let joint_limits: Vec<model::JointLimits> =
            (0..self.solution.joints.len()).map(|j| self.lift.tightest_limits(&self.model, j)).collect();
        for d in 0..self.problem.gait().domains.len() {
            let ds = self.domain(d);
            for (k, p) in ds.points.iter().enumerate() {
                let s = self.state(p);
                self.check_equations_of_motion(d, k, p, &s);
                self.check_feet(d, k, &s);
                self.check_forces(d, k, p);
                self.check_bounds(d, k, p, &joint_limits);
            }
            self.check_virtual_constraints(d);
            let (lo, hi) = self.problem.gait().domains[d].duration_bounds;
            self.checks.record(
                "duration bounds",
                "s",
                Some(self.tol.bound),
                outside(ds.duration, [lo, hi]),
                self.at(d, None, None),
            );
        }
    }

    /// The full equations of motion: the driven rows must hold (x, z and pitch of a sagittal
    /// problem's base, all six of a full one's); the lateral rows a sagittal reduction leaves
    /// unbalanced are report-only; the held rows are the hips' torques (see
    /// `held_joint_torques`).
    fn check_equations_of_motion(&mut self, d: usize, k: usize, p: &PointSolution, s: &FullState) {
        let tol = Some(self.tol.equation);
        let base_rows = if self.lift.force_axes().len() == SPATIAL_FORCE_AXES.len() {
            "equations of motion: base rows (x, y, z, yaw, pitch, roll)"
        } else {
            "equations of motion: x, z, pitch rows"
        };
        for (i, r) in self.point_residual(d, p, s).into_iter().enumerate() {
            let coord = if i < model::BASE_DOF {
                BASE_NAMES[i].to_string()
            } else {
                self.model.actuated_joint_names()[i - model::BASE_DOF].clone()
            };
            let at = self.at(d, Some(k), Some(&coord));
            if i < model::BASE_DOF && !self.lift.is_held(i) {
                self.checks.record(base_rows, "N, N m", tol, r.abs(), at);
            } else if i < model::BASE_DOF {
                self.checks.record(
                    &format!("unbalanced {} (reduction's lateral need)", lateral_name(i)),
                    "N or N m",
                    None,
                    r.abs(),
                    at,
                );
            } else if !self.lift.is_held(i) {
                self.checks.record("equations of motion: leg joint rows", "N m", tol, r.abs(), at);
            }
        }
    }

    /// Stance feet do not accelerate; swing feet stay above the ground and clear it at the
    /// middle of a flight.
    fn check_feet(&mut self, d: usize, k: usize, s: &FullState) {
        let gait = self.problem.gait();
        let domain = &gait.domains[d];
        let last = 2 * domain.intervals;
        let (event, previous) = (&gait.events[d], &gait.events[(d + gait.domains.len() - 1) % gait.domains.len()]);
        for (g, feet) in self.feet.clone().iter().enumerate() {
            for &c in feet {
                let at = self.at(d, Some(k), Some(self.foot_name(c)));
                if domain.in_stance(g) {
                    let acc = self.stance_row(d, s, c);
                    self.checks.record(
                        "stance foot acceleration",
                        "m/s^2",
                        Some(self.tol.equation),
                        inf_norm(&acc),
                        at,
                    );
                    continue;
                }
                let z = model::contact_position(&self.model, &s.q, c)[2];
                // Where the foot has just lifted (still a stance foot's height) or lands (the
                // touch-down guard) the stance and event checks apply instead.
                let just_lifted = k == 0 && previous.kind == EventKind::LiftOff && previous.groups.contains(&g);
                let lands = k == last && event.kind == EventKind::TouchDown && event.groups.contains(&g);
                if !just_lifted && !lands {
                    self.checks.record("swing foot below ground", "m", Some(self.tol.bound), (-z).max(0.0), at.clone());
                }
                if domain.is_flight() && k == domain.intervals {
                    let short = (self.problem.file().flight_clearance - z).max(0.0);
                    self.checks.record("flight clearance at mid-flight", "m", Some(self.tol.bound), short, at.clone());
                }
                if let Some(height) = self.problem.file().window_clearance(gait, d, k, g) {
                    let short = (height - z).max(0.0);
                    self.checks.record("clearance windows", "m", Some(self.tol.bound), short, at);
                }
            }
        }
    }

    /// Friction cone and unilateral stance forces (in the problem's friction frame); zero force of
    /// a group as it lifts off where the problem asks for it.
    fn check_forces(&mut self, d: usize, k: usize, p: &PointSolution) {
        let gait = self.problem.gait();
        let domain = &gait.domains[d];
        let tol = Some(self.tol.bound);
        let q = self.lift.full(&p.r);
        for (&g, f) in domain.stance.iter().zip(&p.forces) {
            let at = self.at(d, Some(k), Some(&gait.groups[g].name));
            let violation = self.friction_violation(&q, g, f);
            self.checks.record("friction (the problem's model) and unilateral force", "N", tol, violation, at.clone());
            if self.problem.file().zero_force_at_lift_off(gait, d, k, g) {
                self.checks.record("force of a lifting group at lift-off", "N", tol, inf_norm(f), at);
            }
        }
    }

    /// How far group `g`'s force (or impulse) `f` lies outside the problem's friction model, at
    /// full configuration `q`, N (N s). The 3-D cone is imposed as the quadratic
    /// `|f_t|^2 - mu^2 f_n^2 <= 0`, which bounds `|f_t| - mu f_n` only in proportion to the
    /// force's size; its violation is that quadratic divided by `|f|` (at least 1 N or N s), the
    /// distance outside the cone for any force of 1 N or more.
    fn friction_violation(&self, q: &[f64], g: usize, f: &[f64]) -> f64 {
        let file = self.problem.file();
        let [t, n] = self.friction_components(q, g, f);
        let unilateral = (-n).max(0.0);
        if f.len() == SPATIAL_FORCE_AXES.len() && file.friction_model == FrictionModel::Cone {
            let mu = file.friction_bound();
            let size = inf_norm(f).max(1.0);
            unilateral.max((t * t - mu * mu * n * n).max(0.0) / size)
        } else {
            friction_violation(t, n, file.friction_bound())
        }
    }

    /// The size of the tangential part and the normal component of group `g`'s world force (or
    /// impulse) `f` (x, z, or x, y, z) that the friction model bounds: the world's, or with
    /// `friction_frame: calf` those in the frame of the group's calf at full configuration `q`.
    /// A 3-D force's tangential size is its norm under the cone, its largest component under the
    /// pyramid.
    fn friction_components(&self, q: &[f64], g: usize, f: &[f64]) -> [f64; 2] {
        match self.problem.file().friction_frame {
            ContactFrame::World if f.len() == SPATIAL_FORCE_AXES.len() => {
                let tangential = match self.problem.file().friction_model {
                    FrictionModel::Cone => f[0].hypot(f[1]),
                    FrictionModel::Pyramid => f[0].abs().max(f[1].abs()),
                };
                [tangential, f[2]]
            }
            ContactFrame::World => [f[0], f[1]],
            ContactFrame::Calf => {
                let r = model::contact_body_rotation(&self.model, q, self.feet[g][0]);
                // The world force in full axes (a sagittal one has no y), then in the calf's.
                let world = if f.len() == SPATIAL_FORCE_AXES.len() { [f[0], f[1], f[2]] } else { [f[0], 0.0, f[1]] };
                let body: [f64; 3] = std::array::from_fn(|a| (0..3).map(|b| r[b][a] * world[b]).sum());
                // Under the pyramid (the only model the calf frame takes in 3-D) the largest component.
                [body[0].abs().max(body[1].abs()), body[2]]
            }
        }
    }

    /// Pitch and height bounds; joint positions against the motors' URDF limits and the
    /// problem's ranges; joint speeds and torques against the URDF (checked where the problem
    /// imposes them, reported otherwise).
    fn check_bounds(&mut self, d: usize, k: usize, p: &PointSolution, joint_limits: &[model::JointLimits]) {
        let b = &self.problem.file().bounds;
        let gait = self.problem.gait();
        let domain = &gait.domains[d];
        let tol = Some(self.tol.bound);
        let deg = |v: [f64; 2]| [v[0].to_radians(), v[1].to_radians()];
        let names = &self.solution.coordinates;
        let by_name = |n: &str| names.iter().position(|c| c == n);
        for (name, range) in [("pitch", Some(b.pitch_deg)), ("roll", b.roll_deg), ("yaw", b.yaw_deg)] {
            if let (Some(i), Some(range)) = (by_name(name), range) {
                let check = format!("{name} bounds");
                self.checks.record(&check, "rad", tol, outside(p.r[i], deg(range)), self.at(d, Some(k), None));
            }
        }
        if let Some(i) = by_name("z") {
            self.checks.record("height bounds", "m", tol, outside(p.r[i], b.height), self.at(d, Some(k), None));
        }
        let speed_tol = b.model_velocity_limits.then_some(self.tol.bound);
        let effort_tol = b.model_torque_limits.then_some(self.tol.bound);
        for (j, lim) in joint_limits.iter().enumerate() {
            let c = self.lift.joint_coordinates()[j];
            let at = self.at(d, Some(k), Some(&names[c]));
            self.checks.record(
                "joint position limits (URDF)",
                "rad",
                tol,
                outside(p.r[c], [lim.lower, lim.upper]),
                at.clone(),
            );
            let range = match self.lift.leg(c) {
                Some((_, "thigh")) => Some(deg(b.thigh_deg)),
                Some((g, "calf")) if domain.in_stance(g) && self.problem.file().stance_calf_applies(gait, d) => {
                    Some(deg(b.stance_calf_deg))
                }
                Some((_, "calf")) => Some(deg(b.calf_deg)),
                Some((_, "hip")) => b.hip_deg.map(deg),
                _ => None,
            };
            if let Some(range) = range {
                self.checks.record("joint ranges of the problem", "rad", tol, outside(p.r[c], range), at.clone());
            }
            self.checks.record(
                "joint speed limits (URDF)",
                "rad/s",
                speed_tol,
                (p.rd[c].abs() - lim.velocity).max(0.0),
                at.clone(),
            );
            self.checks.record(
                "joint torque limits (URDF)",
                "N m",
                effort_tol,
                (p.tau[j].abs() - lim.effort).max(0.0),
                at,
            );
        }
    }

    /// How closely the joints whose polynomial is imposed follow it (report-only: the NLP imposes
    /// position and velocity at the first point and the acceleration at every point).
    fn check_virtual_constraints(&mut self, d: usize) {
        let ds = self.domain(d);
        for name in &ds.bezier_imposed {
            let (Some(j), Some(c)) = (
                self.solution.joints.iter().position(|n| n == name),
                self.solution.coordinates.iter().position(|n| n == name),
            ) else {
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
        let domains = &self.problem.gait().domains;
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

    /// The problem's stance-foot row at state `s` of domain `d` for contact `c`: the foot's
    /// acceleration, or under FROST's anchored rows `d/dt (R^T v) + k_d R^T v + k_p (x - p)` in
    /// the contact frame's axes, its anchor `p` taken where the foot is at the domain's first
    /// point, on the ground.
    fn stance_row(&self, d: usize, s: &FullState, c: usize) -> [f64; 3] {
        let file = self.problem.file();
        if file.stance_rows != StanceRows::Anchored {
            return model::contact_acceleration(&self.model, &s.q, &s.v, &s.a, c);
        }
        let (acc, vel) = match file.friction_frame {
            ContactFrame::World => (
                model::contact_acceleration(&self.model, &s.q, &s.v, &s.a, c),
                model::contact_velocity(&self.model, &s.q, &s.v, c),
            ),
            ContactFrame::Calf => (
                model::contact_body_acceleration(&self.model, &s.q, &s.v, &s.a, c),
                model::contact_body_velocity(&self.model, &s.q, &s.v, c),
            ),
        };
        let first = self.state(&self.domain(d).points[0]);
        let mut anchor = model::contact_position(&self.model, &first.q, c);
        anchor[2] = 0.0;
        let position = model::contact_position(&self.model, &s.q, c);
        let [kp, kd] = file.stance_row_gains;
        std::array::from_fn(|a| acc[a] + kd * vel[a] + kp * (position[a] - anchor[a]))
    }

    /// Every stance foot stays where it touched down, on the ground, at rest.
    fn check_stance_feet(&mut self) {
        let gait = self.problem.gait();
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
                        if let Some(range) = self.problem.file().stance_foot_box(gait, g) {
                            // Under FROST's anchored rows the box holds the anchor, the foot at
                            // the first point; at the others the foot's distance from it is
                            // reported apart (a check takes the tolerance of its first record).
                            let anchored = self.problem.file().stance_rows == StanceRows::Anchored;
                            let (name, tol) = if anchored && k > 0 {
                                ("stance foot boxes (x) after the first point, reported", None)
                            } else {
                                ("stance foot boxes (x)", Some(self.tol.bound))
                            };
                            self.checks.record(name, "m", tol, outside(pos[0], range), at.clone());
                        }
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
        let gait = self.problem.gait();
        let file = self.problem.file();
        let x = self.x_index();
        let names = self.solution.coordinates.clone();
        let (tol_eq, tol_b) = (Some(self.tol.equation), Some(self.tol.bound));
        for (e, event) in gait.events.iter().enumerate() {
            let (d, to) = (event.from, event.to);
            let before = self.domain(d).points.last().expect("a domain has points");
            let after = &self.domain(to).points[0];
            // Across a mirrored wrap the next domain starts from the mirror image of this end.
            let mirror = self.mirror.as_ref().filter(|_| gait.crosses_mirror(e));
            let mirrored = |r: &[f64]| match mirror {
                Some((source, sign)) => source.iter().zip(sign).map(|(&c, &s)| s * r[c]).collect::<Vec<f64>>(),
                None => r.to_vec(),
            };
            let (before_r, after_rd) = (mirrored(&before.r), mirrored(&after.rd));
            let last = self.domain(d).points.len() - 1;
            let family = if to == 0 { "periodicity" } else { "continuity" };
            let label = format!("{} -> {}", self.domain(d).name, self.domain(to).name);
            // Under FROST's lift-off impact (impulses at a lift-off) the velocities jump by an
            // impact of the feet that stay down, checked below like a touch-down's.
            let lift_off_impact = event.kind == EventKind::LiftOff && !self.solution.events[e].impulses.is_empty();
            for c in (0..names.len()).filter(|&c| !(to == 0 && c == x)) {
                let item = format!("{label} {}", names[c]);
                self.checks.record(
                    &format!("{family} of the coordinates"),
                    "m or rad",
                    tol_eq,
                    (after.r[c] - before_r[c]).abs(),
                    self.at(d, Some(last), Some(&item)),
                );
                if event.kind == EventKind::LiftOff && !lift_off_impact {
                    let jump = (after.rd[c] - mirrored(&before.rd)[c]).abs();
                    self.checks.record(
                        &format!("{family} of the velocities at lift-off"),
                        "m/s or rad/s",
                        tol_eq,
                        jump,
                        self.at(d, Some(last), Some(&item)),
                    );
                }
            }
            if event.kind == EventKind::LiftOff && !lift_off_impact {
                continue;
            }
            let s = self.state(before);
            for &g in event.groups.iter().filter(|_| event.kind == EventKind::TouchDown) {
                for &c in &self.feet[g].clone() {
                    let foot = self.foot_name(c).to_string();
                    let at = self.at(d, Some(last), Some(&foot));
                    let z = model::contact_position(&self.model, &s.q, c)[2];
                    self.checks.record("touch-down guard (landing foot height)", "m", tol_eq, z.abs(), at.clone());
                    if !file.touchdown_window_applies(gait, g) {
                        continue;
                    }
                    let w = &file.touchdown_velocity;
                    let vel = match w.frame {
                        ContactFrame::World => model::contact_velocity(&self.model, &s.q, &s.v, c),
                        ContactFrame::Calf => model::contact_body_velocity(&self.model, &s.q, &s.v, c),
                    };
                    let sideways = if self.lift.force_axes().len() == SPATIAL_FORCE_AXES.len() {
                        outside(vel[1], w.horizontal)
                    } else {
                        0.0
                    };
                    let violation = outside(vel[0], w.horizontal).max(outside(vel[2], w.vertical)).max(sideways);
                    self.checks.record("touch-down velocity window", "m/s", tol_b, violation, at);
                }
            }
            // The impact into the next domain's stance set (in this domain's groups).
            let stance = &gait.stance_after(e);
            let impulses = &self.solution.events[e].impulses;
            let split: Vec<(usize, [f64; 3])> = stance
                .iter()
                .zip(impulses)
                .flat_map(|(&g, i)| split_over_feet(&self.feet[g], self.lift.force_axes(), i))
                .collect();
            let v_plus = self.lift.full(&after_rd);
            let jump: Vec<f64> = v_plus.iter().zip(&s.v).map(|(a, b)| a - b).collect();
            let q_impact = match file.impact_configuration {
                ImpactConfiguration::PreImpact => s.q.clone(),
                ImpactConfiguration::PostImpact => self.lift.full(&mirrored(&after.r)),
            };
            let res = impact_residual(&self.model, &q_impact, &jump, &split);
            for (i, &r) in res.iter().enumerate() {
                let at = self.at(d, Some(last), Some(&label));
                if !self.lift.is_held(i) {
                    self.checks.record("impact: momentum balance, driven rows", "N s or N m s", tol_eq, r.abs(), at);
                } else if i < model::BASE_DOF {
                    self.checks.record(
                        "impact: lateral impulse the reduction lacks",
                        "N s or N m s",
                        None,
                        r.abs(),
                        at,
                    );
                } else {
                    self.checks.record("impact: held-joint impulse", "N m s", None, r.abs(), at);
                }
            }
            for &g in stance {
                for &c in &self.feet[g].clone() {
                    let vel = model::contact_velocity(&self.model, &q_impact, &v_plus, c);
                    let foot = self.foot_name(c).to_string();
                    self.checks.record(
                        "post-impact stance foot velocity",
                        "m/s",
                        tol_eq,
                        inf_norm(&vel),
                        self.at(d, Some(last), Some(&foot)),
                    );
                }
            }
            for (&g, imp) in stance.iter().zip(impulses) {
                let at = self.at(d, Some(last), Some(&gait.groups[g].name));
                let n = self.friction_components(&s.q, g, imp)[1];
                let violation = self.friction_violation(&s.q, g, imp);
                // Judged where the problem bounds the impulse with its friction model; the
                // standing feet of a full problem keep only the unilateral bound.
                if file.impulse_friction_applies(gait, e, g) || !file.impulse_bounds {
                    let tol = tol_b.filter(|_| file.impulse_bounds);
                    self.checks.record("impulse friction (the problem's model)", "N s", tol, violation, at);
                } else {
                    let name = "impulse friction of feet already standing (not imposed)";
                    self.checks.record(name, "N s", None, violation, at.clone());
                    self.checks.record("unilateral impulse of feet already standing", "N s", tol_b, (-n).max(0.0), at);
                }
            }
            let dynamics = ReducedDynamics {
                model: &self.model,
                lift: &self.lift,
                stance: stance.iter().map(|&g| self.feet[g].clone()).collect(),
            };
            let (rd_plus, _) = dynamics
                .impact(&before.r, &before.rd)
                .ok_or_else(|| VerifyError::Singular { context: format!("impact {label}") })?;
            let diff = rd_plus.iter().zip(&after_rd).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
            self.checks.record(
                "impact map: recomputed rdot+ vs solution",
                "m/s or rad/s",
                None,
                diff,
                self.at(d, Some(last), Some(&label)),
            );
        }
        Ok(())
    }

    /// The average speed over the cycle.
    fn check_cycle(&mut self) {
        let stride: f64 = self.solution.domains.iter().map(|d| d.duration).sum();
        let distance = self.x_end() - self.domain(0).points[0].r[self.x_index()];
        let error = (distance / stride - self.problem.file().speed).abs();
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
        let joule = self.problem.file().joule_loss;
        let loss = |p: &PointSolution| -> f64 {
            motors.iter().enumerate().map(|(j, &n)| n as f64 * joule * p.tau[j] * p.tau[j]).sum()
        };
        let mechanical = |p: &PointSolution| -> f64 {
            coords.iter().zip(&motors).enumerate().map(|(j, (&c, &n))| n as f64 * (p.tau[j] * p.rd[c]).abs()).sum()
        };
        // Simpson's rule over the intervals of one domain's points (knot, midpoint, knot, ...).
        let simpson_of = |v: &[f64], h: f64| -> f64 {
            v.windows(3).step_by(2).map(|w| h / 6.0 * (w[0] + 4.0 * w[1] + w[2])).sum::<f64>()
        };
        let (mut simpson, mut trapezoid, mut left, mut resistive) = (0.0, 0.0, 0.0, 0.0);
        for ds in &self.solution.domains {
            let l: Vec<f64> = ds.points.iter().map(loss).collect();
            let e: Vec<f64> = ds.points.iter().zip(&l).map(|(p, l)| mechanical(p) + l).collect();
            let h = ds.duration / ((e.len() - 1) / 2) as f64;
            simpson += simpson_of(&e, h);
            resistive += simpson_of(&l, h);
            trapezoid += e.windows(2).map(|w| h / 4.0 * (w[0] + w[1])).sum::<f64>();
            left += h / 2.0 * e[..e.len() - 1].iter().sum::<f64>();
        }
        let distance = self.x_end() - self.domain(0).points[0].r[self.x_index()];
        let weight = self.model.total_mass() * model::GRAVITY * distance;
        let constant = self.problem.file().cost_constant_per_domain * self.solution.domains.len() as f64;
        let (simpson, trapezoid, left) = (simpson + constant, trapezoid + constant, left + constant);
        let cot = CostOfTransport {
            summary: self.solution.summary.cost_of_transport,
            simpson: simpson / weight,
            trapezoid: trapezoid / weight,
            resistive: resistive / weight,
        };
        // Against the rule the problem integrates with.
        let (name, by_rule) = match self.problem.file().cost_integral {
            CostIntegral::Simpson => ("cost of transport: Simpson vs summary (relative)", cot.simpson),
            CostIntegral::LeftRiemann => ("cost of transport: left Riemann sum vs summary (relative)", left / weight),
        };
        let relative = (by_rule - cot.summary).abs() / cot.summary.abs().max(f64::MIN_POSITIVE);
        self.checks.record(name, "1", Some(self.tol.cost_of_transport), relative, None);
        cot
    }

    /// Simulates every domain from its first state under its solved torques (the domains in
    /// parallel: each starts from its own solved state); the first domain that fails, in order,
    /// is the error.
    fn simulate_domains(&self) -> Result<Vec<DomainDrift>, VerifyError> {
        let drifts: Vec<_> =
            self.solution.domains.par_iter().enumerate().map(|(d, ds)| self.simulate_domain(d, ds)).collect();
        drifts.into_iter().collect()
    }

    /// Simulates domain `d` and measures its drift from the solution.
    fn simulate_domain(&self, d: usize, ds: &DomainSolution) -> Result<DomainDrift, VerifyError> {
        let gait = self.problem.gait();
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
            VerifyError::Singular { context } => {
                VerifyError::Singular { context: format!("domain {}: {context}", ds.name) }
            }
            other => other,
        })?;
        let gap = |a: &[f64], b: &[f64]| -> (f64, usize) {
            a.iter().zip(b).map(|(x, y)| (x - y).abs()).enumerate().fold((0.0, 0), |best, (i, v)| {
                if v > best.0 {
                    (v, i)
                } else {
                    best
                }
            })
        };
        let max_position =
            ds.points.iter().enumerate().map(|(k, p)| gap(&states[k * STEPS_PER_POINT].r, &p.r).0).fold(0.0, f64::max);
        let end = states.last().expect("the simulation has states");
        let (end_position, worst) = gap(&end.r, &ds.points[last].r);
        Ok(DomainDrift {
            domain: ds.name.clone(),
            end_position,
            end_position_coordinate: self.lift.names()[worst].clone(),
            end_velocity: gap(&end.rd, &ds.points[last].rd).0,
            max_position,
        })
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

/// How far `v` lies outside `[lo, hi]` (0 inside).
fn outside(v: f64, [lo, hi]: [f64; 2]) -> f64 {
    (lo - v).max(v - hi).max(0.0)
}

fn inf_norm(v: &[f64]) -> f64 {
    v.iter().map(|x| x.abs()).fold(0.0, f64::max)
}
