//! The paper-settings problems: they load, converge, and pass `verify` against their own
//! relaxation, whose cost check uses the left Riemann sum; the same trajectory costed by
//! Simpson's rule differs from that objective.

use std::path::Path;

use gaitopt::problem::{CostIntegral, Problem};
use gaitopt::solve::{solve, SolveOptions};
use gaitopt::verify::{verify_against, Tolerances};

#[test]
fn a_paper_settings_problem_solves_and_verifies_against_its_own_tolerance() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("problems/paper_settings/b2_2ms.json");
    let problem = Problem::load(&path).unwrap();
    assert_eq!(problem.file.cost_integral, CostIntegral::LeftRiemann);
    assert_eq!(problem.file.equality_tolerance, 1e-3);
    assert_eq!(problem.file.flight_clearance, 0.0);
    for d in &problem.file.gait.domains {
        assert_eq!(d.intervals, if d.stance.is_empty() { 5 } else { 10 }, "{}", d.name);
    }
    let solution = solve(&problem, &SolveOptions::default(), |_| true).unwrap();
    assert!(solution.converged, "{}", solution.status);
    let report = verify_against(&solution, &problem, &Tolerances::default()).unwrap();
    assert!(report.passed, "{report}");
    assert!(report.check("cost of transport: left Riemann sum vs summary (relative)").unwrap().passed);
    assert!(report.check("cost of transport: Simpson vs summary (relative)").is_none());
    // The relaxation is used: some equation is off by more than the exact problems allow.
    assert!(report.checks.iter().any(|c| c.value > 1e-6 && c.name.contains("continuity")), "{report}");
    let relative = (report.cost_of_transport.simpson - solution.summary.cost_of_transport).abs()
        / solution.summary.cost_of_transport;
    assert!(relative > 1e-3, "the left sum and Simpson's rule differ on the solved trajectory: {relative}");
}
