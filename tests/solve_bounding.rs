//! The bounding gaits from a cold start (BE, BG, B2 at 2 m/s, B0 at 1 m/s): Ipopt's optimum, every constraint of the
//! NLP satisfied to 1e-6, a stride that looks like a gait, and the independent check in the full
//! model passing.

use std::path::Path;

use gaitopt::problem::Problem;
use gaitopt::solve::{solve, SolveOptions};
use gaitopt::verify::{verify_against, Tolerances};

fn solve_and_check(name: &str) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("problems").join(name);
    let problem = Problem::load(&path).unwrap();
    let options = SolveOptions { ipopt_overrides: vec![("print_level".into(), 0.into())], ..SolveOptions::default() };
    let solution = solve(&problem, &options, |_| true).unwrap();
    let s = &solution.summary;
    assert!(solution.converged, "{name}: {}", solution.status);
    assert!(s.max_violation < 1e-6, "{name}: largest violation {:e}: {:?}", s.max_violation, s.violations);
    assert!((0.1..0.6).contains(&s.stride_time), "{name}: stride time {}", s.stride_time);
    assert!((0.2..0.8).contains(&s.cost_of_transport), "{name}: cost of transport {}", s.cost_of_transport);
    // Every domain, flight included, lasts a plausible fraction of the stride.
    for (d, t) in solution.domains.iter().zip(&s.domain_durations) {
        assert!(*t >= 0.05 - 1e-6 && *t < 0.5, "{name}: domain {} lasts {t} s", d.name);
    }
    let report = verify_against(&solution, &problem, &Tolerances::default()).unwrap();
    assert!(report.passed, "{name}: verification failed:\n{report}");
}

#[test]
fn bounding_with_extended_suspension_converges_and_verifies() {
    solve_and_check("be_2ms.json");
}

#[test]
fn bounding_with_gathered_suspension_converges_and_verifies() {
    solve_and_check("bg_2ms.json");
}

#[test]
fn bounding_with_two_flight_phases_converges_and_verifies() {
    solve_and_check("b2_2ms.json");
}

#[test]
fn bounding_with_two_all_leg_stances_converges_and_verifies() {
    solve_and_check("b0_1ms.json");
}
