//! Cold-start solves of the shipped 2 m/s problems: iterations, wall time and its split into
//! set-up, Ipopt's own work (mostly its linear algebra) and our evaluations.
//!
//! `cargo bench --bench solve [-- NAME...]` (names like `pf_2ms`; default: all four).

use std::path::Path;
use std::time::Instant;

use gaitopt::problem::Problem;
use gaitopt::solve::{solve, SolveOptions};

fn main() {
    let names: Vec<String> = std::env::args().skip(1).filter(|a| !a.starts_with('-')).collect();
    let names = if names.is_empty() {
        ["pf_2ms", "be_2ms", "bg_2ms", "b2_2ms"].iter().map(|s| s.to_string()).collect()
    } else {
        names
    };
    println!(
        "{:<8} {:>6} {:>9} {:>8} {:>8} {:>8} {:>8}  status",
        "problem", "iters", "wall s", "setup s", "ipopt s", "eval s", "COT"
    );
    for name in names {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("problems").join(format!("{name}.json"));
        let problem = Problem::load(&path).unwrap_or_else(|e| panic!("{e}"));
        let options =
            SolveOptions { ipopt_overrides: vec![("print_level".into(), 0.into())], ..SolveOptions::default() };
        let start = Instant::now();
        let solution = solve(&problem, &options, |_| true).unwrap_or_else(|e| panic!("{e}"));
        let wall = start.elapsed().as_secs_f64();
        let s = &solution.summary;
        println!(
            "{:<8} {:>6} {:>9.3} {:>8.3} {:>8.3} {:>8.3} {:>8.4}  {}",
            name,
            s.iterations,
            wall,
            s.setup_seconds,
            s.ipopt_seconds,
            s.evaluation_seconds,
            s.cost_of_transport,
            solution.status
        );
    }
}
