//! Ipopt with gaitopt's own KKT solver (`LinearSolver::Faer`, through the MA27 interface)
//! against Ipopt with MUMPS: HS071, the ring and the four gaits reach the same optima, after a
//! solve with it Ipopt's MUMPS is still what a plain solve uses, and its account of the
//! factorisations it made agrees with the iterations Ipopt reports.

mod ipopt_problems;

use std::path::Path;

use gaitopt::ipopt::{EvalError, LinearSolver, Nlp, Solver, Status};
use gaitopt::kkt::KktStatistics;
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

/// Checks what the faer solver says it did against what Ipopt says: each iteration's step needs
/// a factorisation with the right inertia (and the start's multipliers one more), each of those
/// is solved with, and the time is part of the solve's.
fn check_statistics(what: &str, kkt: &KktStatistics, iterations: usize, solve_seconds: f64) {
    println!("{what}: {iterations} iterations, {kkt:?}");
    assert!(kkt.wrong_inertia <= kkt.factorizations, "{what}: {kkt:?}");
    let accepted = kkt.factorizations - kkt.wrong_inertia;
    assert!(accepted > iterations, "{what}: {accepted} accepted factorisations for {iterations} iterations");
    assert!(kkt.solves >= accepted, "{what}: {kkt:?}");
    assert!(kkt.factor_seconds > 0.0 && kkt.solve_seconds > 0.0, "{what}: {kkt:?}");
    assert!(kkt.factor_seconds + kkt.solve_seconds < solve_seconds, "{what}: {kkt:?} in a {solve_seconds} s solve");
}

/// The farthest point from the origin on the line `x0 + x1 = 1` inside the box `[-2, 2]^2`:
/// `min -(x0^2 + x1^2)`, from `(0.6, 0.4)` near the line's midpoint. The Lagrangian's Hessian is `-2 I`, so the
/// first KKT matrix has the wrong inertia (the reduced Hessian along `(1, -1)` is `-4` plus the
/// barrier's small terms) and must be factorised again with a regularisation; the optimum is
/// `(2, -1)` or `(-1, 2)`, objective -5.
struct FarthestOnLine;

impl Nlp for FarthestOnLine {
    fn num_variables(&self) -> usize {
        2
    }
    fn num_constraints(&self) -> usize {
        1
    }
    fn bounds(&self, x_lower: &mut [f64], x_upper: &mut [f64], g_lower: &mut [f64], g_upper: &mut [f64]) {
        x_lower.fill(-2.0);
        x_upper.fill(2.0);
        g_lower[0] = 1.0;
        g_upper[0] = 1.0;
    }
    fn initial_point(&self, x: &mut [f64]) {
        x.copy_from_slice(&[0.6, 0.4]);
    }
    fn objective(&mut self, x: &[f64]) -> Result<f64, EvalError> {
        Ok(-(x[0] * x[0] + x[1] * x[1]))
    }
    fn objective_gradient(&mut self, x: &[f64], grad: &mut [f64]) -> Result<(), EvalError> {
        grad[0] = -2.0 * x[0];
        grad[1] = -2.0 * x[1];
        Ok(())
    }
    fn constraints(&mut self, x: &[f64], g: &mut [f64]) -> Result<(), EvalError> {
        g[0] = x[0] + x[1];
        Ok(())
    }
    fn jacobian_structure(&self) -> Vec<(usize, usize)> {
        vec![(0, 0), (0, 1)]
    }
    fn jacobian_values(&mut self, _x: &[f64], values: &mut [f64]) -> Result<(), EvalError> {
        values.fill(1.0);
        Ok(())
    }
    fn hessian_structure(&self) -> Vec<(usize, usize)> {
        vec![(0, 0), (1, 1)]
    }
    fn hessian_values(&mut self, _x: &[f64], sigma: f64, _lambda: &[f64], values: &mut [f64]) -> Result<(), EvalError> {
        values.fill(-2.0 * sigma);
        Ok(())
    }
}

#[test]
fn the_faer_solver_accounts_for_its_factorisations_and_mumps_for_none() {
    let quiet = || Solver::new().option_int("print_level", 0);
    let mut regularised = 0;
    let faer = quiet()
        .linear_solver(LinearSolver::Faer)
        .on_iteration(|info| {
            regularised += usize::from(info.regularization > 0.0);
            true
        })
        .solve(&mut FarthestOnLine)
        .unwrap();
    assert_eq!(faer.status, Status::SolveSucceeded);
    assert!((faer.objective + 5.0).abs() < 1e-6, "f = {} at {:?}", faer.objective, faer.x);
    let kkt = faer.kkt.expect("the faer solver reports its statistics");
    check_statistics("farthest point on a line", &kkt, faer.iterations, faer.total_seconds);
    assert!(kkt.wrong_inertia > 0, "a concave Hessian with no factorisation redone: {kkt:?}");
    // Ipopt tries every iteration's matrix without a regularisation first: each iteration it
    // reports as regularised had one factorisation redone at least.
    assert!(regularised > 0 && regularised <= kkt.wrong_inertia, "{regularised} regularised iterations, {kkt:?}");
    // A convex-enough problem needs none redone at its standard start (HS071), and a second
    // solve counts afresh.
    for _ in 0..2 {
        let hs071 = quiet().linear_solver(LinearSolver::Faer).solve(&mut Hs071::default()).unwrap();
        let kkt = hs071.kkt.expect("the faer solver reports its statistics");
        check_statistics("HS071", &kkt, hs071.iterations, hs071.total_seconds);
        assert_eq!(kkt.wrong_inertia, 0, "{kkt:?}");
    }
    let mumps = quiet().solve(&mut FarthestOnLine).unwrap();
    assert_eq!(mumps.status, Status::SolveSucceeded);
    assert_eq!(mumps.kkt, None);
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
        let kkt = f.kkt.unwrap_or_else(|| panic!("{name}: no KKT statistics with faer"));
        check_statistics(name, &kkt, f.iterations, f.ipopt_seconds);
        assert!(m.kkt.is_none(), "{name}: KKT statistics with MUMPS");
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
