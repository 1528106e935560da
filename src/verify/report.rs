//! The report of `verify`: every check's largest residual with where it occurs, the held joints'
//! torques, the recomputed cost of transport and the simulation's drift; its readable table; and
//! the collector that keeps the largest value of each check while the solution is walked.

use std::collections::HashMap;
use std::fmt;

use serde::Serialize;

use super::{Tolerances, STEPS_PER_POINT};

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
    /// `(W_0 + sum (|tau v| + k tau^2) dt) / (m g d)` over all motors (`W_0` the problem's
    /// `cost_constant_per_domain` times the domains, `k` its `joule_loss`), Simpson's rule on
    /// each interval.
    pub simpson: f64,
    /// The same by the trapezoid rule over all points.
    pub trapezoid: f64,
    /// The part of `simpson` that is resistive loss, `sum k tau^2 dt / (m g d)` (0 unless the
    /// problem charges it); `simpson - resistive` is the rest (`|tau v|` and `W_0`).
    pub resistive: f64,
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
    /// Forward simulation of each domain from its first state with the solved torques (empty
    /// from [`super::judge_against`], which does not run it).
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
        writeln!(f, "{:<50} {:>10} {:>9}  {:<14} {:<6} where", "check", "value", "tolerance", "unit", "")?;
        for c in &self.checks {
            let tol = c.tolerance.map_or_else(|| "report".to_string(), |t| format!("{t:.0e}"));
            let status = match (c.tolerance.is_some(), c.passed) {
                (false, _) => "",
                (true, true) => "ok",
                (true, false) => "FAIL",
            };
            let at = c.at.as_ref().map(|a| a.to_string()).unwrap_or_default();
            writeln!(f, "{:<50} {:>10.3e} {:>9}  {:<14} {:<6} {}", c.name, c.value, tol, c.unit, status, at)?;
        }
        writeln!(f, "held joints (torque to hold at 0, against the motor's effort limit):")?;
        for h in &self.held_joint_torques {
            let at = h.at.as_ref().map(|a| a.to_string()).unwrap_or_default();
            writeln!(f, "  {:<16} {:>8.3} N m  limit {:>6.2} N m  at {}", h.joint, h.max_abs, h.effort_limit, at)?;
        }
        let c = &self.cost_of_transport;
        writeln!(
            f,
            "cost of transport: summary {:.6}, Simpson {:.6}, trapezoid {:.6}",
            c.summary, c.simpson, c.trapezoid
        )?;
        if c.resistive > 0.0 {
            writeln!(
                f,
                "  of which resistive losses {:.6} (joule_loss), the rest (|tau v| and constant work) {:.6}",
                c.resistive,
                c.simpson - c.resistive
            )?;
        }
        if self.simulation.is_empty() {
            writeln!(f, "forward simulation: not run")?;
        } else {
            writeln!(
                f,
                "forward simulation (RK4, {STEPS_PER_POINT} steps per point, torques quadratic per interval):"
            )?;
        }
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
pub(super) struct Checks {
    list: Vec<Check>,
    index: HashMap<String, usize>,
}

impl Checks {
    /// Records one value of a check, keeping the largest (a NaN sticks: it never passes).
    pub(super) fn record(&mut self, name: &str, unit: &str, tolerance: Option<f64>, value: f64, at: Option<Location>) {
        let i = *self.index.entry(name.to_string()).or_insert_with(|| {
            self.list.push(Check {
                name: name.into(),
                unit: unit.into(),
                value: f64::NEG_INFINITY,
                tolerance,
                at: None,
                passed: true,
            });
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

    pub(super) fn finish(self) -> Vec<Check> {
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
