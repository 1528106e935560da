//! `verify` on a real solution (one solve of PF at 2 m/s, shared by the tests): the solution
//! passes, and each perturbation of it fails the check it breaks, at the point where it breaks.

use std::path::PathBuf;
use std::sync::OnceLock;

use gaitopt::problem::Problem;
use gaitopt::solution::SolutionFile;
use gaitopt::solve::{self, SolveOptions};
use gaitopt::verify::{verify, VerifyError, VerifyReport};

fn solved_pronk() -> &'static SolutionFile {
    static SOLUTION: OnceLock<SolutionFile> = OnceLock::new();
    SOLUTION.get_or_init(|| {
        let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("problems/pf_2ms.json");
        let problem = Problem::load(&path).expect("the PF problem loads");
        let options =
            SolveOptions { ipopt_overrides: vec![("print_level".into(), 0.into())], ..SolveOptions::default() };
        let solution = solve::solve(&problem, &options, |_| true).expect("the solve runs");
        assert!(solution.converged, "PF at 2 m/s converges: {}", solution.status);
        solution
    })
}

fn verified(solution: &SolutionFile) -> VerifyReport {
    verify(solution).expect("the solution fits its problem")
}

#[test]
fn a_solved_pronk_passes_and_its_recomputed_numbers_agree_with_the_solver() {
    let report = verified(solved_pronk());
    assert!(report.passed, "{report}");
    let cot = &report.cost_of_transport;
    assert!((cot.simpson - cot.summary).abs() < 1e-4 * cot.summary, "{cot:?}");
    // The checks the formulation asks for are all there.
    for name in [
        "equations of motion: x, z, pitch rows",
        "equations of motion: leg joint rows",
        "stance foot height",
        "stance foot velocity",
        "swing foot below ground",
        "flight clearance at mid-flight",
        "friction (the problem's model) and unilateral force",
        "impact: momentum balance, driven rows",
        "post-impact stance foot velocity",
        "impulse friction (the problem's model)",
        "periodicity of the coordinates",
        "touch-down velocity window",
        "average speed (x_end - x_start) / stride",
        "joint torque limits (URDF)",
        "pitch bounds",
    ] {
        assert!(report.check(name).is_some_and(|c| c.tolerance.is_some()), "missing check `{name}`");
    }
    // Holding the hips takes torque (the sagittal reduction hides it), and four hips are named.
    assert_eq!(report.held_joint_torques.len(), 4);
    assert!(report.held_joint_torques.iter().all(|h| h.max_abs > 1.0 && h.max_abs.is_finite()));
    // The stance simulation follows the solution closely (its drift is the collocation's error).
    assert_eq!(report.simulation.len(), 2);
    assert!(report.simulation[0].end_position < 1e-3, "{:?}", report.simulation[0]);
}

/// Verifies a perturbed copy and returns the failed checks' names with their locations.
fn failures_after(perturb: impl FnOnce(&mut SolutionFile)) -> VerifyReport {
    let mut solution = solved_pronk().clone();
    perturb(&mut solution);
    let report = verified(&solution);
    assert!(!report.passed, "the perturbation went unnoticed:\n{report}");
    report
}

fn assert_fails_at(report: &VerifyReport, name: &str, domain: usize, point: Option<usize>, value: f64) {
    let check = report.check(name).unwrap_or_else(|| panic!("no check `{name}`"));
    assert!(!check.passed, "`{name}` passed:\n{report}");
    let at = check.at.as_ref().expect("a failed check says where");
    assert_eq!((at.domain, at.point), (domain, point), "`{name}` at {at}");
    assert!((check.value - value).abs() < 1e-6 * value.max(1.0), "`{name}` = {}, expected {value}", check.value);
}

#[test]
fn a_wrong_torque_breaks_the_equations_of_motion_where_it_is() {
    let report = failures_after(|s| s.domains[0].points[3].tau[1] += 1.0);
    assert_fails_at(&report, "equations of motion: leg joint rows", 0, Some(3), 1.0);
    // Only what depends on that torque fails: its motors' rows and the work it does.
    for c in report.failures() {
        assert!(
            ["equations of motion: leg joint rows", "cost of transport: Simpson vs summary (relative)"]
                .contains(&c.name.as_str()),
            "{report}"
        );
    }
}

#[test]
fn a_force_outside_the_cone_breaks_friction_and_the_equations_of_motion() {
    let mut excess = 0.0;
    let report = failures_after(|s| {
        let f = &mut s.domains[0].points[5].forces[0];
        f[0] = f[1];
        excess = 0.4 * f[1];
    });
    assert_fails_at(&report, "friction (the problem's model) and unilateral force", 0, Some(5), excess);
    assert!(!report.check("equations of motion: x, z, pitch rows").unwrap().passed);
}

#[test]
fn a_broken_cycle_breaks_periodicity_and_the_average_speed() {
    let report = failures_after(|s| s.domains[1].points.last_mut().unwrap().r[1] += 1e-3);
    let check = report.check("periodicity of the coordinates").unwrap();
    assert!(!check.passed && (check.value - 1e-3).abs() < 1e-9, "{check:?}");
    let report = failures_after(|s| s.domains[1].duration *= 1.01);
    assert!(!report.check("average speed (x_end - x_start) / stride").unwrap().passed, "{report}");
}

#[test]
fn a_wrong_impulse_or_summary_or_limit_is_caught() {
    let report = failures_after(|s| s.events[1].impulses[0][1] *= 1.1);
    assert!(!report.check("impact: momentum balance, driven rows").unwrap().passed, "{report}");
    let report = failures_after(|s| s.summary.cost_of_transport *= 1.01);
    assert!(!report.check("cost of transport: Simpson vs summary (relative)").unwrap().passed, "{report}");
    let report = failures_after(|s| s.domains[1].points[4].tau[2] = 60.0);
    assert_fails_at(&report, "joint torque limits (URDF)", 1, Some(4), 5.0);
}

#[test]
fn a_solution_that_does_not_fit_its_problem_is_an_error_naming_the_field() {
    let mut solution = solved_pronk().clone();
    solution.domains[0].points.pop();
    match verify(&solution) {
        Err(VerifyError::Mismatch { field, reason }) => {
            assert_eq!(field, "domains[0].points");
            assert!(reason.contains("20 points"), "{reason}");
        }
        other => panic!("expected a mismatch, got {other:?}"),
    }
}
