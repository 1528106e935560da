//! Where a gait solve spends its time outside Ipopt: setting up the transcription (robot, tapes,
//! guess), one call of each evaluation Ipopt makes per iteration, and the work after the solve
//! (summary, analysis, solution file, verify).
//!
//! `cargo bench --bench evaluation [-- NAME] [--at-start]` (a shipped problem like `bg_2ms`, the
//! default). `--at-start` skips the solve and evaluates near the heuristic start, 20 rounds of
//! the calls of an iteration, without timing (a fixed workload to count instructions with
//! `valgrind --tool=callgrind`); with `--time` as well, it then times those calls.

mod common;

use std::hash::Hasher;
use std::hint::black_box;
use std::path::Path;
use std::time::Instant;

use common::{format_seconds, time_per_call};
use gaitopt::analysis;
use gaitopt::ipopt::Nlp;
use gaitopt::problem::Problem;
use gaitopt::solve::{self, prepare, solve, SolveOptions};
use gaitopt::verify::{verify_against, Tolerances};

/// Wall time of one call of `f`, printed.
fn once<R>(name: &str, f: impl FnOnce() -> R) -> R {
    let start = Instant::now();
    let r = f();
    println!("{name:<48} {:>10}   (once)", format_seconds(start.elapsed().as_secs_f64()));
    r
}

fn main() {
    let name = std::env::args().skip(1).find(|a| !a.starts_with('-')).unwrap_or_else(|| "bg_2ms".into());
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("problems").join(format!("{name}.json"));
    let problem = Problem::load(&path).unwrap_or_else(|e| panic!("{e}"));
    let options = SolveOptions { ipopt_overrides: vec![("print_level".into(), 0.into())], ..SolveOptions::default() };

    if std::env::args().any(|a| a == "--at-start") {
        return at_start(&problem, &options);
    }
    time_per_call("set-up: robot, tapes, transcription, guess", || prepare(&problem, &options).map(|t| t.start.len()));
    let solution = once("solve (whole, for the points below)", || solve(&problem, &options, |_| true))
        .unwrap_or_else(|e| panic!("{e}"));
    println!("{} iterations, COT {:.4}", solution.summary.iterations, solution.summary.cost_of_transport);

    // The evaluations at the solution with its multipliers, as Ipopt makes them near the end.
    let mut t = prepare(&problem, &options).unwrap_or_else(|e| panic!("{e}"));
    let x = solution.raw.x.clone();
    let lambda = solution.raw.lambda.clone();
    let (n, m) = (t.num_variables(), t.num_constraints());
    let (nj, nh) = (t.jacobian_structure().len(), t.hessian_structure().len());
    println!("{n} variables, {m} constraints, {nj} Jacobian and {nh} Hessian non-zeros");
    let (mut g, mut grad, mut jac, mut hess) = (vec![0.0; m], vec![0.0; n], vec![0.0; nj], vec![0.0; nh]);
    // A second point, so that calls alternate between two points as Ipopt's do across iterations.
    let y: Vec<f64> = x.iter().enumerate().map(|(i, v)| v * (1.0 + 1e-6 * (i % 7) as f64)).collect();
    let mut flip = false;
    let mut point = || {
        flip = !flip;
        if flip {
            x.as_slice()
        } else {
            y.as_slice()
        }
    };
    time_per_call("objective", || t.objective(black_box(point())).map(|f| f.to_bits()).unwrap_or(0));
    time_per_call("objective gradient", || t.objective_gradient(black_box(point()), &mut grad).is_ok());
    time_per_call("constraints", || t.constraints(black_box(point()), &mut g).is_ok());
    time_per_call("constraint Jacobian", || t.jacobian_values(black_box(point()), &mut jac).is_ok());
    time_per_call("Lagrangian Hessian", || t.hessian_values(black_box(point()), 1.0, &lambda, &mut hess).is_ok());
    time_per_call("iteration: g, f, grad f, Jacobian, Hessian at one x", || {
        let x = black_box(point());
        let ok =
            t.constraints(x, &mut g).is_ok() && t.objective(x).is_ok() && t.objective_gradient(x, &mut grad).is_ok();
        ok && t.jacobian_values(x, &mut jac).is_ok() && t.hessian_values(x, 1.0, &lambda, &mut hess).is_ok()
    });

    time_per_call("summary (constraints, violations)", || solve::summarize(&t, &solution, 0.0).max_violation);
    time_per_call("analysis (work, momentum, impacts)", || {
        analysis::analyze(&t.robot, problem.gait(), &solution).net_work
    });
    let out = std::env::temp_dir().join(format!("gaitopt-bench-{name}-{}.json", std::process::id()));
    time_per_call("solution file: write", || solution.save(&out).is_ok());
    std::fs::remove_file(&out).ok();
    time_per_call("verify (with forward simulation)", || {
        verify_against(&solution, &problem, &Tolerances::default()).map(|r| r.passed).unwrap_or(false)
    });
}

/// 20 rounds of the evaluations of one iteration near the heuristic start (multipliers near 1,
/// a slightly different point each round), and
/// a checksum of the bits of every value (equal checksums: identical results).
fn at_start(problem: &Problem, options: &SolveOptions) {
    let mut t = prepare(problem, options).unwrap_or_else(|e| panic!("{e}"));
    let x = t.start.clone();
    let (n, m) = (t.num_variables(), t.num_constraints());
    let lambda: Vec<f64> = (0..m).map(|i| 1.0 + 0.01 * (i % 13) as f64).collect();
    let (nj, nh) = (t.jacobian_structure().len(), t.hessian_structure().len());
    let (mut g, mut grad, mut jac, mut hess) = (vec![0.0; m], vec![0.0; n], vec![0.0; nj], vec![0.0; nh]);
    let mut checksum = std::hash::DefaultHasher::new();
    for round in 0..20 {
        // A new point every round, as every Ipopt iteration brings one.
        let x: Vec<f64> = x.iter().map(|v| v * (1.0 + 1e-9 * round as f64)).collect();
        t.constraints(&x, &mut g).expect("constraints");
        let f = t.objective(&x).expect("objective");
        t.objective_gradient(&x, &mut grad).expect("gradient");
        t.jacobian_values(&x, &mut jac).expect("Jacobian");
        t.hessian_values(&x, 1.0, &lambda, &mut hess).expect("Hessian");
        for values in [&g[..], &[f], &grad, &jac, &hess] {
            values.iter().for_each(|v| checksum.write_u64(v.to_bits()));
        }
    }
    println!("20 rounds at the start: checksum {:016x}", checksum.finish());
    if std::env::args().any(|a| a == "--time") {
        let y: Vec<f64> = x.iter().map(|v| v * (1.0 + 1e-9)).collect();
        let mut flip = false;
        time_per_call("round at a new x: g, f, grad f, Jacobian, Hessian", || {
            flip = !flip;
            let x = if flip { &x } else { &y };
            let ok = t.constraints(x, &mut g).is_ok()
                && t.objective(x).is_ok()
                && t.objective_gradient(x, &mut grad).is_ok();
            ok && t.jacobian_values(x, &mut jac).is_ok() && t.hessian_values(x, 1.0, &lambda, &mut hess).is_ok()
        });
    }
}
