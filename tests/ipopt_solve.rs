//! Solves through the safe Ipopt wrapper: problems with known optima, Ipopt's derivative checker
//! and the wrapper's own `check_derivatives` on them, and warm starts.

mod ipopt_problems;

use gaitopt::ipopt::{check_derivatives, Derivative, DerivativeCheckOptions, Nlp, Scaling, Solver, Status};
use ipopt_problems::{stationarity_residual, Altered, DerivativeCheck, DerivativeTest, Hs071, Ring, HS071_F, HS071_X};

#[test]
fn hs071_reaches_its_published_optimum() {
    let mut problem = Hs071::default();
    let solution = Solver::new().option_int("print_level", 0).solve(&mut problem).unwrap();
    assert_eq!(solution.status, Status::SolveSucceeded);
    for (x, expected) in solution.x.iter().zip(HS071_X) {
        assert!((x - expected).abs() < 1e-6, "x = {:?}", solution.x);
    }
    assert!((solution.objective - HS071_F).abs() < 1e-6, "f = {}", solution.objective);
    // Constraint values are the product (active at 25) and the norm (equal to 40).
    assert!((solution.constraints[0] - 25.0).abs() < 1e-6);
    assert!((solution.constraints[1] - 40.0).abs() < 1e-6);
    // x1 sits on its lower bound with a positive multiplier; the KKT conditions hold with the
    // returned multipliers.
    assert!(solution.z_lower[0] > 0.5, "z_lower = {:?}", solution.z_lower);
    assert!(stationarity_residual(&mut problem, &solution) < 1e-6);
    assert!(solution.iterations > 0);
    assert!(solution.callback_seconds <= solution.total_seconds);
}

#[test]
fn ring_of_12000_variables_reaches_its_closed_form_optimum() {
    let mut ring = Ring::default();
    let solution = Solver::new().option_int("print_level", 0).solve(&mut ring).unwrap();
    // Printed for BENCHMARKS.md (run with --nocapture); not a test target.
    println!(
        "ring of {} variables: {} iterations, {:.3} s total, {:.3} s in Ipopt, {:.4} s in callbacks",
        solution.x.len(),
        solution.iterations,
        solution.total_seconds,
        solution.ipopt_seconds(),
        solution.callback_seconds
    );
    assert_eq!(solution.status, Status::SolveSucceeded);
    let optimum = ring.optimum();
    let error = solution.x.iter().zip(&optimum).fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
    assert!(error < 1e-6, "max |x - x*| = {error}");
    let f_star = ring.optimal_objective();
    assert!((solution.objective - f_star).abs() < 1e-8 * f_star, "f = {}, f* = {f_star}", solution.objective);
    let lambda_star = ring.optimal_multiplier();
    let lambda_error = solution.lambda.iter().fold(0.0f64, |m, l| m.max((l - lambda_star).abs()));
    assert!(lambda_error < 1e-6, "max |lambda - lambda*| = {lambda_error}");
    // The bounds +-1.5 are inactive: their multipliers vanish (to the barrier's mu).
    let z_max = solution.z_lower.iter().chain(&solution.z_upper).fold(0.0f64, |m, z| m.max(*z));
    assert!(z_max < 1e-6, "max z = {z_max}");
    assert!(stationarity_residual(&mut ring, &solution) < 1e-6);
}

#[test]
fn derivative_checker_finds_no_error_in_hs071() {
    let report = DerivativeCheck::full(DerivativeTest::SecondOrder).run(&mut Hs071::default(), "hs071");
    assert_eq!(report.errors, 0, "{:?}", report.flagged);
    assert!(report.flagged.is_empty());
}

/// Ipopt 3.11's checker is quadratic and worse in the problem size (see `DerivativeCheck`):
/// the full 12,000-variable ring gets the first-order check on its last 12 variables (their
/// rows and the wrap-around coupling to point 0), with a step of 1e-6 because the objective
/// (about 6,000) makes 1e-8 steps lose 1e-4 to rounding; a 24-point ring, the same code, gets
/// the full second-order check.
#[test]
fn derivative_checker_finds_no_error_in_the_ring() {
    let mut ring = Ring::default();
    let tail = DerivativeCheck {
        test: DerivativeTest::FirstOrder,
        first_index: Some(2 * ring.points - 12),
        perturbation: 1e-6,
    };
    let report = tail.run(&mut ring, "ring_tail");
    assert_eq!(report.errors, 0, "{:?}", report.flagged);
    assert!(report.flagged.is_empty());

    let mut small = Ring::new(24, 2.0, 1.0);
    let report = DerivativeCheck::full(DerivativeTest::SecondOrder).run(&mut small, "ring_small");
    assert_eq!(report.errors, 0, "{:?}", report.flagged);
    assert!(report.flagged.is_empty());
}

/// The negative control for the two tests above: the report is read, not assumed clean.
#[test]
fn derivative_checker_flags_a_wrong_gradient_and_a_wrong_hessian() {
    let mut wrong = Altered::new(Hs071::default());
    wrong.gradient_offset = Some((1, 0.1));
    wrong.hessian_offset = Some((3, 0.5)); // entry (2, 0)
    let report = DerivativeCheck::full(DerivativeTest::SecondOrder).run(&mut wrong, "hs071_wrong");
    assert!(report.errors >= 2, "{report:?}");
    assert_eq!(report.flagged.len(), report.errors, "{report:?}");
    assert!(report.flagged.iter().any(|l| l.contains("grad_f[") && l.contains(" 1]")), "{report:?}");
    assert!(
        report.flagged.iter().any(|l| l.contains("obj_hess[") && l.contains("2,") && l.contains(" 0]")),
        "{report:?}"
    );
}

#[test]
fn warm_start_from_the_optimum_takes_fewer_iterations_than_the_cold_start() {
    let mut cold_problem = Hs071::default();
    let cold = Solver::new().option_int("print_level", 0).solve(&mut cold_problem).unwrap();
    assert_eq!(cold.status, Status::SolveSucceeded);

    let mut warm_problem = Hs071::warm_from(&cold, None);
    let warm = Solver::new()
        .option_int("print_level", 0)
        .option_num("mu_init", 1e-9)
        .option_num("warm_start_bound_push", 1e-9)
        .option_num("warm_start_mult_bound_push", 1e-9)
        .solve(&mut warm_problem)
        .unwrap();
    println!("HS071: cold start {} iterations, warm start {}", cold.iterations, warm.iterations);
    assert_eq!(warm.status, Status::SolveSucceeded);
    assert!(warm.iterations < cold.iterations, "warm {} vs cold {}", warm.iterations, cold.iterations);
    for (w, c) in warm.x.iter().zip(&cold.x) {
        assert!((w - c).abs() < 1e-7);
    }
    for (w, c) in warm.lambda.iter().zip(&cold.lambda) {
        assert!((w - c).abs() < 1e-6);
    }
}

#[test]
fn a_scaled_warm_start_from_the_optimum_starts_dual_feasible() {
    // x1 sits on its lower bound with a multiplier near 1.09; with a variable scale of 10 Ipopt
    // 3.11 would start it 100 times too large unless the wrapper compensates.
    let scaling = Scaling { objective: 1.0, x: vec![10.0, 0.5, 2.0, 0.25], g: vec![1.0, 1.0] };
    let mut cold_problem = Hs071 { scaling: Some(scaling.clone()), ..Hs071::default() };
    let cold = Solver::new().option_int("print_level", 0).solve(&mut cold_problem).unwrap();
    assert_eq!(cold.status, Status::SolveSucceeded);
    let mut warm_problem = Hs071::warm_from(&cold, Some(scaling));
    let mut first_dual_infeasibility = f64::NAN;
    let warm = Solver::new()
        .option_int("print_level", 0)
        .option_num("warm_start_bound_push", 1e-9)
        .option_num("warm_start_mult_bound_push", 1e-9)
        .on_iteration(|info| {
            if info.iteration == 0 {
                first_dual_infeasibility = info.dual_infeasibility;
            }
            true
        })
        .solve(&mut warm_problem)
        .unwrap();
    assert_eq!(warm.status, Status::SolveSucceeded);
    assert!(first_dual_infeasibility < 1e-5, "dual infeasibility at the start {first_dual_infeasibility:e}");
}

#[test]
fn check_derivatives_finds_hs071_and_the_full_ring_clean() {
    let options = DerivativeCheckOptions::default();
    let report = check_derivatives(&mut Hs071::default(), &options).unwrap();
    assert!(report.is_clean(), "{report:?}");
    // Gradient (4), dense Jacobian (2 x 4) and Hessian lower triangle (10).
    assert_eq!(report.entries_checked, 4 + 8 + 10);

    let mut ring = Ring::default();
    let started = std::time::Instant::now();
    let report = check_derivatives(&mut ring, &options).unwrap();
    // Printed for BENCHMARKS.md (run with --nocapture); not a test target.
    println!(
        "check_derivatives on the {}-variable ring: {:.2} s, {} entries",
        2 * ring.points,
        started.elapsed().as_secs_f64(),
        report.entries_checked
    );
    assert!(report.is_clean(), "{report:?}");
    let n = 2 * ring.points;
    assert_eq!(report.entries_checked, n + ring.points * n + n * (n + 1) / 2);
}

/// The negative control: each kind of derivative error is found where it is.
#[test]
fn check_derivatives_finds_a_wrong_gradient_a_wrong_hessian_and_a_missing_jacobian_entry() {
    let mut wrong = Altered::new(Hs071::default());
    wrong.gradient_offset = Some((1, 0.1));
    wrong.hessian_offset = Some((3, 0.5)); // entry (2, 0)
                                           // Drop the last Jacobian entry, (1, 3): its value 2 x_4 is then outside the structure.
    wrong.jacobian_structure = Some(Hs071::default().jacobian_structure()[..7].to_vec());
    let report = check_derivatives(&mut wrong, &DerivativeCheckOptions::default()).unwrap();
    let found: Vec<(Derivative, usize, usize, bool)> =
        report.mismatches.iter().map(|e| (e.derivative, e.row, e.column, e.in_structure)).collect();
    // The last mismatch follows from the missing Jacobian entry: the differenced Lagrangian
    // gradient lacks lambda_2 * 2 x_4, so the Hessian entry (3, 3) looks wrong too.
    assert_eq!(
        found,
        [
            (Derivative::Gradient, 0, 1, true),
            (Derivative::Jacobian, 1, 3, false),
            (Derivative::Hessian, 2, 0, true),
            (Derivative::Hessian, 3, 3, true),
        ],
        "{report:?}"
    );
    assert_eq!(report.mismatch_count, 4);
    let missing = &report.mismatches[1];
    assert_eq!(missing.exact, 0.0);
    assert!((missing.finite_difference - 2.0 * Hs071::default().start[3]).abs() < 1e-6);
}

#[test]
fn a_user_scaling_reaches_hs071s_optimum_and_ipopt_applies_it() {
    let scaling = Scaling { objective: 2.0, x: vec![10.0, 0.5, 1.0, 3.0], g: vec![0.01, 0.25] };
    let mut problem = Hs071 { scaling: Some(scaling), ..Hs071::default() };
    let log = std::env::temp_dir().join(format!("gaitopt-user-scaling-{}.txt", std::process::id()));
    let solution = Solver::new()
        .option_int("print_level", 0)
        .option_str("output_file", log.to_str().unwrap())
        .option_int("file_print_level", 12)
        .solve(&mut problem)
        .unwrap();
    let printed = std::fs::read_to_string(&log).unwrap();
    std::fs::remove_file(&log).ok();
    assert_eq!(solution.status, Status::SolveSucceeded);
    for (x, expected) in solution.x.iter().zip(HS071_X) {
        assert!((x - expected).abs() < 1e-6, "x = {:?}", solution.x);
    }
    // The wrapper switched Ipopt to the user scaling by itself, and Ipopt prints the scaling
    // vectors it uses: ours.
    let line = |name: &str, i: usize| {
        printed.lines().find(|l| l.contains(name) && l.contains(&format!("[{i:>5}]"))).map(str::to_owned)
    };
    let x1 = line("x scaling vector", 1).expect("Ipopt printed the x scaling");
    assert!(x1.contains("1.0000000000000000e+01"), "{x1}");
}

#[test]
fn a_user_scaling_of_the_wrong_size_or_sign_is_an_error() {
    for (x, g) in
        [(vec![1.0; 3], vec![1.0; 2]), (vec![1.0, -1.0, 1.0, 1.0], vec![1.0; 2]), (vec![1.0; 4], vec![0.0, 1.0])]
    {
        let mut problem = Hs071 { scaling: Some(Scaling { objective: 1.0, x, g }), ..Hs071::default() };
        let err = Solver::new().option_int("print_level", 0).solve(&mut problem).unwrap_err();
        assert!(matches!(err, gaitopt::ipopt::IpoptError::InvalidScaling { .. }), "{err}");
    }
}

#[test]
fn a_kept_central_iterate_has_the_solution_units_and_the_central_path_multipliers() {
    // A scaled problem (objective 3, variables 10, 0.5, 2, 0.25): the iterate's multipliers
    // must be in the units of the final ones. x1 sits on its lower bound (multiplier about
    // 1.09), so near the end its central-path multiplier approaches the final one.
    let scaling = Scaling { objective: 3.0, x: vec![10.0, 0.5, 2.0, 0.25], g: vec![1.0, 1.0] };
    let mut problem = Hs071 { scaling: Some(scaling.clone()), ..Hs071::default() };
    let mut path = Vec::new();
    let solution = Solver::new()
        .option_int("print_level", 0)
        .keep_central_iterate(1e-3, 1e-6)
        .on_iteration(|info| {
            path.push((info.iteration, info.mu, info.primal_infeasibility));
            true
        })
        .solve(&mut problem)
        .unwrap();
    assert_eq!(solution.status, Status::SolveSucceeded);
    let central = solution.central.as_ref().expect("the solve passes mu 1e-3");
    // Ipopt reports at each iteration the barrier parameter of the step it is about to take.
    let first = path.windows(2).find(|w| w[0].1 <= 1e-3 && w[1].2 <= 1e-6).unwrap();
    assert_eq!(central.iteration, first[1].0, "{path:?}");
    assert_eq!(central.mu, first[0].1);
    assert!(central.iteration < solution.iterations);
    let close = |a: f64, b: f64, tol: f64| (a - b).abs() <= tol * b.abs().max(1.0);
    for (c, x) in central.x.iter().zip(&solution.x) {
        assert!(close(*c, *x, 1e-3), "x {c} vs {x}");
    }
    for (c, l) in central.lambda.iter().zip(&solution.lambda) {
        assert!(close(*c, *l, 1e-2), "lambda {c} vs {l}");
    }
    let (z, z_final) = (central.z_lower[0], solution.z_lower[0]);
    assert!(close(z, z_final, 0.2), "z {z} vs {z_final}");
    // Every bounded variable has the complementarity mu / (objective scaling) with its bound.
    for (x, z) in central.x.iter().zip(&central.z_lower) {
        assert!(close((x - 1.0) * z * scaling.objective, central.mu, 1e-9), "(x - 1) z = {}", (x - 1.0) * z);
    }

    // As a warm start it converges to the same optimum in fewer iterations than the cold start.
    let mut cold_problem = Hs071 { scaling: Some(scaling.clone()), ..Hs071::default() };
    let cold = Solver::new().option_int("print_level", 0).solve(&mut cold_problem).unwrap();
    let vectors = [&central.x, &central.z_lower, &central.z_upper, &central.lambda];
    let mut warm_problem = Hs071::warm_from_vectors(vectors, Some(scaling));
    let warm = Solver::new().option_int("print_level", 0).solve(&mut warm_problem).unwrap();
    assert_eq!(warm.status, Status::SolveSucceeded);
    assert!(warm.iterations < cold.iterations, "warm {} vs cold {}", warm.iterations, cold.iterations);
    assert!(close(warm.objective, cold.objective, 1e-8));
}
