//! Parameter studies over the average speed: one problem solved at many speeds, each solve
//! warm-started from the nearest converged neighbour and retried cold when that fails.
//!
//! A warm start pays for small steps in speed (BG 2.0 -> 2.05 m/s: 19 iterations against 46
//! cold) but not always for large ones (BG from 2.0 m/s: to 2.5 46 against 103 cold, to 1.5 73
//! against 54), so it gets [`WARM_ITERATION_LIMIT`] iterations before the cold retry. It starts
//! from the previous speed's optimum ([`WarmStartPoint::Optimum`]), as studies do.
//!
//! It owns the order of the solves and the table of results; each solve is `solve::solve`, warm
//! started from the previous solution's value. Nothing is written: the rows carry the solutions.

use std::sync::Arc;

use crate::problem::Problem;
use crate::solution::{SolutionFile, WarmStartPoint};
use crate::solve::{solve, SolveError, SolveOptions, WarmStart};

/// Iterations a warm start may take before the sweep retries the speed from a cold start.
pub const WARM_ITERATION_LIMIT: i64 = 100;

/// One row of a sweep.
#[derive(Clone, Debug)]
pub struct SweepPoint {
    /// Average speed, m/s.
    pub speed: f64,
    /// Ipopt's status of the solve kept.
    pub status: String,
    /// Whether it converged.
    pub converged: bool,
    /// Whether it started from the previous speed's solution.
    pub warm_started: bool,
    /// Ipopt iterations of the solve kept (both tries counted when the cold retry ran).
    pub iterations: usize,
    /// Cost of transport.
    pub cost_of_transport: f64,
    /// Stride time, s.
    pub stride_time: f64,
    /// Domain durations, s.
    pub domain_durations: Vec<f64>,
    /// The solution kept (of the problem at this speed).
    pub solution: Arc<SolutionFile>,
}

/// Solves `problem` at each of `speeds` in order; `report` sees every finished row (e.g. to
/// write its solution as it comes), and returning false stops the sweep after that row.
pub fn sweep(
    problem: &Problem,
    speeds: &[f64],
    mut report: impl FnMut(&SweepPoint) -> bool,
) -> Result<Vec<SweepPoint>, SolveError> {
    let quiet = SolveOptions { ipopt_overrides: vec![("print_level".into(), 0.into())], ..SolveOptions::default() };
    let mut previous: Option<Arc<SolutionFile>> = None;
    let mut rows = Vec::new();
    for &speed in speeds {
        let at_speed = problem.with_speed(speed)?;
        let warm = previous.as_ref().map(|p| {
            let mut options = SolveOptions {
                warm_start: Some(WarmStart::Solution(Arc::clone(p))),
                warm_start_point: WarmStartPoint::Optimum,
                ..quiet.clone()
            };
            options.ipopt_overrides.push(("max_iter".into(), WARM_ITERATION_LIMIT.into()));
            options
        });
        let mut iterations = 0;
        let mut solution: Option<SolutionFile> = None;
        if let Some(options) = &warm {
            let s = solve(&at_speed, options, |_| true)?;
            iterations += s.summary.iterations;
            solution = Some(s);
        }
        let warm_started = solution.as_ref().is_some_and(|s| s.converged);
        if !warm_started {
            let s = solve(&at_speed, &quiet, |_| true)?;
            iterations += s.summary.iterations;
            solution = Some(s);
        }
        let solution = Arc::new(solution.expect("one of the two solves ran"));
        if solution.converged {
            previous = Some(Arc::clone(&solution));
        }
        let row = SweepPoint {
            speed,
            status: solution.status.clone(),
            converged: solution.converged,
            warm_started,
            iterations,
            cost_of_transport: solution.summary.cost_of_transport,
            stride_time: solution.summary.stride_time,
            domain_durations: solution.summary.domain_durations.clone(),
            solution,
        };
        let go_on = report(&row);
        rows.push(row);
        if !go_on {
            break;
        }
    }
    Ok(rows)
}

/// The rows as CSV: `speed,converged,warm_started,iterations,cot,stride_time,durations,status`.
pub fn to_csv(rows: &[SweepPoint]) -> String {
    let mut out = String::from("speed,converged,warm_started,iterations,cot,stride_time,domain_durations,status\n");
    for r in rows {
        let durations: Vec<String> = r.domain_durations.iter().map(|d| format!("{d:.4}")).collect();
        out.push_str(&format!(
            "{},{},{},{},{:.6},{:.6},{},\"{}\"\n",
            r.speed,
            r.converged,
            r.warm_started,
            r.iterations,
            r.cost_of_transport,
            r.stride_time,
            durations.join(" "),
            r.status
        ));
    }
    out
}
