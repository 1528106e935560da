//! Builds a problem in memory, solves it and prints its summary: no file is read at run time
//! (the shipped pronking problem and the A1's URDF are compiled in) and none is written.
//!
//! `cargo run --release --example solve_in_memory [SPEED]` (m/s, default 1.5).

use std::error::Error;

use gaitopt::{solve, verify_against, ModelSource, Problem, ProblemFile, SolveOptions, Tolerances};

/// The shipped pronking (PF) problem, the template of this one.
const TEMPLATE: &str = include_str!("../problems/pf_2ms.json");

/// The robot, given to the problem as URDF text.
const URDF: &str = include_str!("../models/a1.urdf");

fn main() -> Result<(), Box<dyn Error>> {
    let speed: f64 = match std::env::args().nth(1) {
        Some(text) => text.parse().map_err(|_| format!("SPEED: `{text}` is not a number of m/s"))?,
        None => 1.5,
    };
    // The problem's data as a value: the template's, edited field by field.
    let mut file = ProblemFile::from_json(TEMPLATE, "pf_2ms.json".as_ref())?;
    file.description = format!("Pronking at {speed} m/s, built in memory");
    file.model = ModelSource::urdf(URDF);
    file.speed = speed;
    file.friction = 0.8;
    for domain in &mut file.gait.domains {
        domain.intervals = 12;
    }
    file.ipopt.insert("print_level".into(), 0.into());
    // Validated here: a bad value is an error naming the field.
    let problem = Problem::new(file, "pronking (in memory)")?;
    println!("{}: {}", problem.path().display(), problem.gait().describe());

    let solution = solve(&problem, &SolveOptions::default(), |_| true)?;
    println!("\n{solution}");
    let report = verify_against(&solution, &problem, &Tolerances::default())?;
    println!("\nverification: {}", if report.passed { "passed" } else { "FAILED" });
    if solution.converged && report.passed {
        Ok(())
    } else {
        Err(format!("not a usable solution: {}", solution.status).into())
    }
}
