//! Ipopt with gaitopt's own KKT solver (`LinearSolver::Faer`, through the MA27 interface)
//! against Ipopt with MUMPS: HS071, the ring and the four gaits reach the same optima, and after
//! a solve with it Ipopt's MUMPS is still what a plain solve uses.

mod ipopt_problems;

use std::path::Path;

use gaitopt::ipopt::{LinearSolver, Solver, Status};
use gaitopt::problem::Problem;
use gaitopt::solve::{solve, SolveOptions};
use ipopt_problems::{stationarity_residual, Hs071, Ring, HS071_F, HS071_X};

#[test]
fn hs071_with_the_faer_solver_reaches_its_published_optimum() {
    let mut problem = Hs071::default();
    let solution =
        Solver::new().option_int("print_level", 0).linear_solver(LinearSolver::Faer).solve(&mut problem).unwrap();
    assert_eq!(solution.status, Status::SolveSucceeded);
    for (x, expected) in solution.x.iter().zip(HS071_X) {
        assert!((x - expected).abs() < 1e-6, "x = {:?}", solution.x);
    }
    assert!((solution.objective - HS071_F).abs() < 1e-6, "f = {}", solution.objective);
    assert!(stationarity_residual(&mut problem, &solution) < 1e-6);
    // The same solve with MUMPS afterwards: the registration ended with the solve.
    let mumps = Solver::new().option_int("print_level", 0).solve(&mut Hs071::default()).unwrap();
    assert_eq!(mumps.status, Status::SolveSucceeded);
    assert!((mumps.objective - solution.objective).abs() < 1e-8);
}

#[test]
fn the_ring_with_the_faer_solver_reaches_its_closed_form_optimum() {
    let mut ring = Ring::default();
    let solution =
        Solver::new().option_int("print_level", 0).linear_solver(LinearSolver::Faer).solve(&mut ring).unwrap();
    assert_eq!(solution.status, Status::SolveSucceeded);
    let optimum = ring.optimum();
    let error = solution.x.iter().zip(&optimum).fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
    assert!(error < 1e-6, "max |x - x*| = {error}");
    let lambda_star = ring.optimal_multiplier();
    let lambda_error = solution.lambda.iter().fold(0.0f64, |m, l| m.max((l - lambda_star).abs()));
    assert!(lambda_error < 1e-6, "max |lambda - lambda*| = {lambda_error}");
    assert!(stationarity_residual(&mut ring, &solution) < 1e-6);
}

/// Solves a shipped problem with the given solver of the KKT systems.
fn solve_gait(name: &str, solver: &str) -> gaitopt::solution::SolutionFile {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("problems").join(name);
    let mut json: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    json["linear_solver"] = solver.into();
    json["ipopt"]["print_level"] = 0.into();
    let problem = Problem::from_json(&json.to_string(), &path).unwrap();
    solve(&problem, &SolveOptions::default(), |_| true).unwrap()
}

#[test]
fn the_four_gaits_reach_the_same_optima_with_faer_as_with_mumps() {
    for name in ["pf_2ms.json", "be_2ms.json", "bg_2ms.json", "b2_2ms.json"] {
        let faer = solve_gait(name, "faer");
        let mumps = solve_gait(name, "mumps");
        let (f, m) = (&faer.summary, &mumps.summary);
        println!(
            "{name}: faer {} iterations, COT {:.6}, Ipopt {:.2} s; MUMPS {} iterations, COT {:.6}, Ipopt {:.2} s",
            f.iterations, f.cost_of_transport, f.ipopt_seconds, m.iterations, m.cost_of_transport, m.ipopt_seconds
        );
        assert!(faer.converged && mumps.converged, "{name}: faer {}, MUMPS {}", faer.status, mumps.status);
        assert!(f.max_violation < 1e-6, "{name}: largest violation {:e} with faer", f.max_violation);
        let relative = (f.cost_of_transport - m.cost_of_transport).abs() / m.cost_of_transport;
        assert!(relative < 2e-3, "{name}: COT {} with faer, {} with MUMPS", f.cost_of_transport, m.cost_of_transport);
    }
}

#[test]
fn the_problem_file_names_the_solver_and_rejects_a_conflicting_or_unknown_one() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("problems").join("bg_2ms.json");
    let json: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    let load = |edit: &dyn Fn(&mut serde_json::Value)| {
        let mut j = json.clone();
        edit(&mut j);
        Problem::from_json(&j.to_string(), &path)
    };
    use gaitopt::problem::LinearSolverSpec;
    assert_eq!(load(&|j| j["linear_solver"] = "mumps".into()).unwrap().file().linear_solver, LinearSolverSpec::Mumps);
    assert_eq!(load(&|j| j["linear_solver"] = "faer".into()).unwrap().file().linear_solver, LinearSolverSpec::Faer);
    let without = load(&|j| {
        j.as_object_mut().unwrap().remove("linear_solver");
    });
    assert_eq!(without.unwrap().file().linear_solver, LinearSolverSpec::Mumps, "the default is MUMPS");
    let unknown = load(&|j| j["linear_solver"] = "ma57".into()).unwrap_err().to_string();
    assert!(unknown.contains("linear_solver") && unknown.contains("ma57"), "{unknown}");
    let conflict = load(&|j| j["ipopt"]["linear_solver"] = "mumps".into()).unwrap_err().to_string();
    assert!(conflict.contains("ipopt.linear_solver"), "{conflict}");
}
