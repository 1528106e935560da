//! Solves pronking (PF) at 2 m/s from data compiled into the binary (the shipped problem's JSON
//! and the A1's URDF), and checks that it converged, that the solution meets its constraints and
//! its physics, and that nothing was written to the working folder. Exits non-zero otherwise.

use std::error::Error;

use gaitopt::{solve, verify_against, ModelSource, Problem, ProblemFile, SolveOptions, Tolerances};

/// The shipped PF problem.
const PROBLEM: &str = include_str!("../../../problems/pf_2ms.json");

/// The robot.
const URDF: &str = include_str!("../../../models/a1.urdf");

/// The largest constraint violation a converged solve may leave (Ipopt's `constr_viol_tol` in
/// the shipped file is 1e-7).
const MAX_VIOLATION: f64 = 1e-6;

fn main() -> Result<(), Box<dyn Error>> {
    // An empty working folder: the solve must leave it empty.
    let folder = std::env::temp_dir().join(format!("gaitopt-downstream-{}", std::process::id()));
    std::fs::create_dir_all(&folder)?;
    std::env::set_current_dir(&folder)?;

    let mut file = ProblemFile::from_json(PROBLEM, "pf_2ms.json".as_ref())?;
    file.model = ModelSource::urdf(URDF);
    file.ipopt.insert("print_level".into(), 0.into());
    let problem = Problem::new(file, "pf_2ms (in memory)")?;
    let solution = solve(&problem, &SolveOptions::default(), |_| true)?;
    println!("{solution}");

    let mut failures = Vec::new();
    if !solution.converged {
        failures.push(format!("the solve did not converge: {}", solution.status));
    }
    let violation = solution.summary.max_violation;
    if violation.is_nan() || violation > MAX_VIOLATION {
        failures.push(format!("constraint violation {violation:.2e} > {MAX_VIOLATION:.0e}"));
    }
    let report = verify_against(&solution, &problem, &Tolerances::default())?;
    if !report.passed {
        failures.push(format!("verification failed:\n{report}"));
    }
    let written: Vec<_> = std::fs::read_dir(&folder)?.map(|e| e.map(|e| e.file_name())).collect::<Result<_, _>>()?;
    if !written.is_empty() {
        failures.push(format!("files written to the working folder: {written:?}"));
    }
    std::env::set_current_dir(std::env::temp_dir())?;
    std::fs::remove_dir_all(&folder)?;
    if failures.is_empty() {
        println!("\ndownstream: PF solved in memory, converged, verified, nothing written");
        Ok(())
    } else {
        Err(failures.join("\n").into())
    }
}
