//! A warm-started sweep over speeds, in memory: each speed starts from the previous speed's
//! solution value (no file round trip), and the last speed is solved cold too, to show what the
//! warm start saves. Prints iterations and cost of transport per speed.
//!
//! `cargo run --release --example sweep_in_memory`

use std::error::Error;

use gaitopt::{solve, sweep, ModelSource, Problem, ProblemFile, SolveOptions};

/// The shipped pronking (PF) problem.
const TEMPLATE: &str = include_str!("../problems/pf_2ms.json");

/// The robot, given to the problem as URDF text.
const URDF: &str = include_str!("../models/a1.urdf");

/// The speeds of the sweep, m/s.
const SPEEDS: [f64; 4] = [2.0, 2.05, 2.1, 2.15];

fn main() -> Result<(), Box<dyn Error>> {
    let mut file = ProblemFile::from_json(TEMPLATE, "pf_2ms.json".as_ref())?;
    file.model = ModelSource::urdf(URDF);
    let problem = Problem::new(file, "pronking (in memory)")?;

    println!("{:>7} {:>6} {:>5} {:>8}", "speed", "iters", "warm", "COT");
    let rows = sweep(&problem, &SPEEDS, |row| {
        let warm = if row.warm_started { "yes" } else { "no" };
        println!("{:>7.2} {:>6} {:>5} {:>8.4}", row.speed, row.iterations, warm, row.cost_of_transport);
        true
    })?;

    let last = rows.last().ok_or("the sweep has no speed")?;
    let quiet = SolveOptions { ipopt_overrides: vec![("print_level".into(), 0.into())], ..SolveOptions::default() };
    let cold = solve(&problem.with_speed(last.speed)?, &quiet, |_| true)?;
    println!(
        "\n{:.2} m/s: {} iterations warm-started, {} cold (COT {:.4} and {:.4})",
        last.speed, last.iterations, cold.summary.iterations, last.cost_of_transport, cold.summary.cost_of_transport
    );
    if rows.iter().all(|r| r.converged) {
        Ok(())
    } else {
        Err("a speed did not converge".into())
    }
}
