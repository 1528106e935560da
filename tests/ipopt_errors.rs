//! The Ipopt wrapper's errors: every option, size, index and bound check before a solve, and
//! callbacks that fail, panic, stop the solve or try to nest one.

mod ipopt_problems;

use gaitopt::ipopt::{IpoptError, IterationInfo, Nlp, Solver, Status};
use ipopt_problems::{Altered, Callback, Fault, Hs071};

fn quiet() -> Solver<'static> {
    Solver::new().option_int("print_level", 0)
}

/// The `(name, reason)` of an [`IpoptError::InvalidOption`].
fn option_error(solver: Solver<'_>) -> (String, String) {
    match solver.check_options() {
        Err(IpoptError::InvalidOption { name, reason, .. }) => (name, reason),
        other => panic!("expected an invalid option, got {other:?}"),
    }
}

#[test]
fn unknown_option_is_an_error() {
    let (name, reason) = option_error(Solver::new().option_num("tolerance", 1e-8));
    assert_eq!(name, "tolerance");
    assert!(reason.contains("no option of that name"), "{reason}");
    // The solve itself refuses it too, before running.
    let err = Solver::new().option_num("tolerance", 1e-8).solve(&mut Hs071::default()).unwrap_err();
    assert!(matches!(err, IpoptError::InvalidOption { .. }), "{err}");
}

#[test]
fn string_option_with_a_value_outside_its_list_is_an_error() {
    let (name, reason) = option_error(Solver::new().option_str("mu_strategy", "fastest"));
    assert_eq!(name, "mu_strategy");
    assert!(reason.contains("monotone") && reason.contains("adaptive"), "{reason}");
}

#[test]
fn number_option_out_of_range_is_an_error() {
    let (name, reason) = option_error(Solver::new().option_num("tol", -1.0));
    assert_eq!(name, "tol");
    assert!(reason.contains("must be > 0"), "{reason}");
    let (_, reason) = option_error(Solver::new().option_num("tol", f64::NAN));
    assert!(reason.contains("NaN"), "{reason}");
}

#[test]
fn integer_option_out_of_range_or_not_integral_is_an_error() {
    let (_, reason) = option_error(Solver::new().option_int("max_iter", -3));
    assert!(reason.contains("must be >= 0"), "{reason}");
    let (_, reason) = option_error(Solver::new().option_int("max_iter", 1 << 40));
    assert!(reason.contains("32-bit"), "{reason}");
    let (_, reason) = option_error(Solver::new().option_num("max_iter", 2.5));
    assert!(reason.contains("takes an integer"), "{reason}");
    let (_, reason) = option_error(Solver::new().option_str("max_iter", "many"));
    assert!(reason.contains("takes an integer"), "{reason}");
}

#[test]
fn option_of_the_wrong_kind_is_an_error() {
    let (_, reason) = option_error(Solver::new().option_str("tol", "small"));
    assert!(reason.contains("takes a number"), "{reason}");
    let (_, reason) = option_error(Solver::new().option_num("mu_strategy", 1.0));
    assert!(reason.contains("takes one of") && reason.contains("monotone"), "{reason}");
    let (_, reason) = option_error(Solver::new().option_str("linear_solver\0", "mumps"));
    assert!(reason.contains("NUL"), "{reason}");
}

/// Exact conversions are accepted, and the options reach Ipopt: a limit of 2 iterations given
/// as a number stops HS071 (which needs more) after exactly 2.
#[test]
fn exact_conversions_are_accepted_and_applied() {
    let mut solver = quiet()
        .option_num("max_iter", 2.0)
        .option_str("tol", "1e-9")
        .option_int("acceptable_tol", 1)
        .option_str("mu_strategy", "Adaptive");
    solver.check_options().unwrap();
    let solution = solver.solve(&mut Hs071::default()).unwrap();
    assert_eq!(solution.status, Status::MaximumIterationsExceeded);
    assert_eq!(solution.iterations, 2);
}

/// `option_file_name` is honoured when the caller sets it (the default, "", reads none).
#[test]
fn an_options_file_named_by_the_caller_is_read() {
    let path =
        std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("ipopt_options_{}.opt", std::process::id()));
    std::fs::write(&path, "max_iter 1\n").unwrap();
    let solution = quiet().option_str("option_file_name", path.to_str().unwrap()).solve(&mut Hs071::default()).unwrap();
    std::fs::remove_file(&path).ok();
    assert_eq!(solution.status, Status::MaximumIterationsExceeded);
    assert_eq!(solution.iterations, 1);
}

fn solve_err<P: Nlp>(mut problem: P) -> IpoptError {
    quiet().solve(&mut problem).expect_err("the problem is invalid")
}

#[test]
fn a_problem_without_variables_is_an_error() {
    let mut problem = Altered::new(Hs071::default());
    problem.num_variables = Some(0);
    let err = solve_err(problem);
    assert!(matches!(err, IpoptError::InvalidSize { what: "number of variables", got: 0, .. }), "{err}");
}

#[test]
fn jacobian_entries_outside_the_matrix_are_errors() {
    let mut problem = Altered::new(Hs071::default());
    problem.jacobian_structure = Some(vec![(0, 0), (2, 1)]);
    let err = solve_err(problem.clone());
    assert!(
        matches!(
            err,
            IpoptError::IndexOutOfRange { matrix: "Jacobian", entry: 1, row: 2, column: 1, rows: 2, columns: 4 }
        ),
        "{err}"
    );
    problem.jacobian_structure = Some(vec![(1, 4)]);
    let err = solve_err(problem);
    assert!(matches!(err, IpoptError::IndexOutOfRange { matrix: "Jacobian", entry: 0, column: 4, .. }), "{err}");
}

#[test]
fn an_empty_jacobian_for_a_constrained_problem_is_an_error() {
    let mut problem = Altered::new(Hs071::default());
    problem.jacobian_structure = Some(vec![]);
    let err = solve_err(problem);
    assert!(matches!(err, IpoptError::JacobianStructureSize { got: 0, constraints: 2, .. }), "{err}");
}

#[test]
fn hessian_entries_above_the_diagonal_or_outside_are_errors() {
    let mut problem = Altered::new(Hs071::default());
    problem.hessian_structure = Some(vec![(0, 0), (1, 3)]);
    let err = solve_err(problem.clone());
    assert!(matches!(err, IpoptError::HessianUpperTriangle { entry: 1, row: 1, column: 3 }), "{err}");
    problem.hessian_structure = Some(vec![(4, 0)]);
    let err = solve_err(problem);
    assert!(matches!(err, IpoptError::IndexOutOfRange { matrix: "Hessian", row: 4, rows: 4, .. }), "{err}");
}

#[test]
fn inverted_bounds_are_errors() {
    let mut problem = Altered::new(Hs071::default());
    problem.edit_bounds = Some(|xl, xu, _, _| {
        xl[2] = 3.0;
        xu[2] = 2.0;
    });
    let err = solve_err(problem.clone());
    assert!(matches!(err, IpoptError::InvertedBounds { what: "variable", index: 2, .. }), "{err}");
    problem.edit_bounds = Some(|_, _, gl, gu| {
        gl[1] = 41.0;
        gu[1] = 40.0;
    });
    let err = solve_err(problem);
    assert!(matches!(err, IpoptError::InvertedBounds { what: "constraint", index: 1, .. }), "{err}");
}

#[test]
fn bounds_that_are_not_numbers_are_errors() {
    let mut problem = Altered::new(Hs071::default());
    problem.edit_bounds = Some(|_, xu, _, _| xu[1] = f64::NAN);
    let err = solve_err(problem.clone());
    assert!(matches!(err, IpoptError::NotFinite { what: "variable upper bound", index: 1, .. }), "{err}");
    problem.edit_bounds = Some(|_, _, gl, _| gl[0] = f64::INFINITY);
    let err = solve_err(problem);
    assert!(matches!(err, IpoptError::NotFinite { what: "constraint lower bound", index: 0, .. }), "{err}");
}

#[test]
fn a_start_point_or_start_multiplier_that_is_not_finite_is_an_error() {
    let mut problem = Altered::new(Hs071::default());
    problem.start = Some(vec![1.0, f64::NAN, 5.0, 1.0]);
    let err = solve_err(problem);
    assert!(matches!(err, IpoptError::NotFinite { what: "start point", index: 1, .. }), "{err}");
    let warm = Hs071 { multipliers: Some(([0.0; 4], [0.0; 4], [f64::INFINITY, 0.0])), ..Hs071::default() };
    let err = solve_err(warm);
    assert!(matches!(err, IpoptError::NotFinite { what: "start multiplier lambda", index: 0, .. }), "{err}");
}

#[test]
fn an_evaluation_error_stops_the_solve_and_is_returned() {
    let mut problem = Altered::new(Hs071::default());
    problem.fault = Some((Callback::Constraints, Fault::Error, 3));
    let err = quiet().solve(&mut problem).unwrap_err();
    match err {
        IpoptError::Callback { callback, message } => {
            assert_eq!(callback, "constraints");
            assert_eq!(message, "Constraints failed on call 4");
        }
        other => panic!("expected a callback error, got {other}"),
    }
    // No call after the failing one reached the problem.
    assert_eq!(problem.calls, 4);
}

#[test]
fn a_panicking_evaluation_stops_the_solve_and_is_returned() {
    let mut problem = Altered::new(Hs071::default());
    problem.fault = Some((Callback::Hessian, Fault::Panic, 2));
    let err = quiet().solve(&mut problem).unwrap_err();
    match err {
        IpoptError::CallbackPanicked { callback, message } => {
            assert_eq!(callback, "Hessian values");
            assert_eq!(message, "Hessian panicked on call 3");
        }
        other => panic!("expected a caught panic, got {other}"),
    }
    assert_eq!(problem.calls, 3);
    // The wrapper is left usable: the next solve succeeds.
    let solution = quiet().solve(&mut Hs071::default()).unwrap();
    assert_eq!(solution.status, Status::SolveSucceeded);
}

#[test]
fn a_panic_at_the_first_evaluation_is_returned() {
    let mut problem = Altered::new(Hs071::default());
    problem.fault = Some((Callback::Objective, Fault::Panic, 0));
    let err = quiet().solve(&mut problem).unwrap_err();
    assert!(matches!(err, IpoptError::CallbackPanicked { callback: "objective", .. }), "{err}");
}

#[test]
fn a_panic_while_gathering_the_problem_is_returned() {
    let mut problem = Altered::new(Hs071::default());
    problem.fault = Some((Callback::Bounds, Fault::Panic, 0));
    let err = quiet().solve(&mut problem).unwrap_err();
    assert!(matches!(err, IpoptError::CallbackPanicked { callback: "bounds", .. }), "{err}");
}

#[test]
fn a_panicking_iteration_callback_is_returned() {
    let err = quiet()
        .on_iteration(|info| {
            assert!(info.iteration < 2, "iteration {} reached", info.iteration);
            true
        })
        .solve(&mut Hs071::default())
        .unwrap_err();
    match err {
        IpoptError::CallbackPanicked { callback, message } => {
            assert_eq!(callback, "iteration");
            assert!(message.contains("iteration 2 reached"), "{message}");
        }
        other => panic!("expected a caught panic, got {other}"),
    }
}

/// The iteration callback sees every iteration in order, with Ipopt's progress measures, and
/// stopping it is a normal outcome with its own status.
#[test]
fn the_iteration_callback_reports_progress_and_can_stop_the_solve() {
    let mut seen: Vec<IterationInfo> = Vec::new();
    let solution = quiet()
        .option_num("bound_push", 1e-12) // start (almost) exactly at the given point
        .on_iteration(|info| {
            seen.push(info.clone());
            info.iteration < 3
        })
        .solve(&mut Hs071::default())
        .unwrap();
    assert_eq!(solution.status, Status::UserRequestedStop);
    assert_eq!(solution.iterations, 3);
    let iterations: Vec<usize> = seen.iter().map(|i| i.iteration).collect();
    assert_eq!(iterations, [0, 1, 2, 3]);
    // Iteration 0 is the standard start point: f(1, 5, 5, 1) = 16, |x|^2 = 52 violates 40 by 12.
    assert!((seen[0].objective - 16.0).abs() < 1e-9, "{:?}", seen[0]);
    assert!((seen[0].primal_infeasibility - 12.0).abs() < 1e-9, "{:?}", seen[0]);
    assert!(seen.iter().all(|i| i.mu > 0.0 && i.elapsed_seconds >= 0.0));
    assert!(seen.windows(2).all(|w| w[1].elapsed_seconds >= w[0].elapsed_seconds));
}

#[test]
fn using_ipopt_inside_a_callback_is_refused() {
    let mut inner_solve: Option<IpoptError> = None;
    let mut inner_check: Option<IpoptError> = None;
    let solution = quiet()
        .on_iteration(|_| {
            if inner_solve.is_none() {
                inner_solve = quiet().solve(&mut Hs071::default()).err();
                inner_check = quiet().check_options().err();
            }
            true
        })
        .solve(&mut Hs071::default())
        .unwrap();
    assert_eq!(solution.status, Status::SolveSucceeded);
    assert!(matches!(inner_solve, Some(IpoptError::NestedSolve)), "{inner_solve:?}");
    assert!(matches!(inner_check, Some(IpoptError::NestedSolve)), "{inner_check:?}");
}

/// Solves from several threads at once are serialised by the wrapper (Ipopt with MUMPS crashes
/// otherwise) and all reach the optimum.
#[test]
fn solves_from_several_threads_are_serialised() {
    let objectives: Vec<f64> = std::thread::scope(|scope| {
        let handles: Vec<_> = (0..4)
            .map(|_| {
                scope.spawn(|| (0..3).map(|_| quiet().solve(&mut Hs071::default()).unwrap().objective).sum::<f64>())
            })
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    for total in objectives {
        assert!((total / 3.0 - ipopt_problems::HS071_F).abs() < 1e-6);
    }
}

#[test]
fn status_codes_round_trip_and_only_success_counts_as_success() {
    for status in Status::ALL {
        assert_eq!(Status::from_code(status.code()), Some(status));
        assert!(status.to_string().contains(&format!("Ipopt status {}", status.code())));
    }
    assert_eq!(Status::from_code(7), None);
    let successes: Vec<Status> = Status::ALL.into_iter().filter(Status::is_success).collect();
    assert_eq!(successes, [Status::SolveSucceeded, Status::SolvedToAcceptableLevel]);
    assert_eq!(Status::InternalError.code(), -199);
}
