//! Solves through the safe Ipopt wrapper: problems with known optima, Ipopt's derivative checker
//! on them, and warm starts.

mod ipopt_problems;

use gaitopt::ipopt::{Solver, Status};
use ipopt_problems::{stationarity_residual, Hs071, HS071_F, HS071_X};

#[test]
fn hs071_reaches_its_published_optimum() {
    let mut problem = Hs071::default();
    let solution = Solver::new()
        .option_int("print_level", 0)
        .solve(&mut problem)
        .unwrap();
    assert_eq!(solution.status, Status::SolveSucceeded);
    for (x, expected) in solution.x.iter().zip(HS071_X) {
        assert!((x - expected).abs() < 1e-6, "x = {:?}", solution.x);
    }
    assert!(
        (solution.objective - HS071_F).abs() < 1e-6,
        "f = {}",
        solution.objective
    );
    // Constraint values are the product (active at 25) and the norm (equal to 40).
    assert!((solution.constraints[0] - 25.0).abs() < 1e-6);
    assert!((solution.constraints[1] - 40.0).abs() < 1e-6);
    // x1 sits on its lower bound with a positive multiplier; the KKT conditions hold with the
    // returned multipliers.
    assert!(
        solution.z_lower[0] > 0.5,
        "z_lower = {:?}",
        solution.z_lower
    );
    assert!(stationarity_residual(&mut problem, &solution) < 1e-6);
    assert!(solution.iterations > 0);
    assert!(solution.callback_seconds <= solution.total_seconds);
}
