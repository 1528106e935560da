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
fn judging_without_the_simulation_gives_the_same_checks_and_verdict() {
    use gaitopt::verify::{judge_against, verify_against, Tolerances};
    let problem = Problem::load(&solved_pronk().problem).unwrap();
    let mut broken = solved_pronk().clone();
    broken.domains[0].points[3].tau[0] += 2.0;
    for solution in [solved_pronk(), &broken] {
        let full = verify_against(solution, &problem, &Tolerances::default()).unwrap();
        let judged = judge_against(solution, &problem, &Tolerances::default()).unwrap();
        assert!(!full.simulation.is_empty() && judged.simulation.is_empty());
        assert_eq!(judged.passed, full.passed);
        let rows = |r: &VerifyReport| r.checks.iter().map(|c| format!("{c:?}")).collect::<Vec<_>>();
        assert_eq!(rows(&judged), rows(&full));
        assert!(judged.to_string().contains("forward simulation: not run"));
    }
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

/// The PF problem with an edit of its JSON (for judging the same solution by other settings).
fn pronk_problem_with(edit: impl FnOnce(&mut serde_json::Value)) -> Problem {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("problems/pf_2ms.json");
    let mut json: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    edit(&mut json);
    Problem::from_json(&json.to_string(), &path).unwrap()
}

#[test]
fn verify_judges_friction_windows_boxes_and_the_calf_rule_by_the_problems_own_settings() {
    use gaitopt::verify::{verify_against, Tolerances};
    let friction = "friction (the problem's model) and unilateral force";
    // Inside the cone (0.6), outside the pyramid (0.6 / sqrt 2).
    let mut solution = solved_pronk().clone();
    let normal = solution.domains[0].points[5].forces[0][1];
    solution.domains[0].points[5].forces[0][0] = 0.5 * normal;
    let cone = verify_against(&solution, &pronk_problem_with(|_| {}), &Tolerances::default()).unwrap();
    assert!(cone.check(friction).unwrap().passed, "{cone}");
    let pyramid = pronk_problem_with(|j| j["friction_model"] = "pyramid".into());
    let report = verify_against(&solution, &pyramid, &Tolerances::default()).unwrap();
    assert_fails_at(&report, friction, 0, Some(5), (0.5 - 0.6 / 2f64.sqrt()) * normal);

    // A window the flight does not clear, and a box the stance feet are not in.
    let strict = pronk_problem_with(|j| {
        j["clearance_windows"] = serde_json::json!([{"domains": "flight", "height": 0.5, "points": [4, 6]}]);
        j["stance_foot_boxes"] = serde_json::json!([{"group": "front", "x": [1.0, 2.0]}]);
    });
    let report = verify_against(solved_pronk(), &strict, &Tolerances::default()).unwrap();
    let window = report.check("clearance windows").unwrap();
    let at = window.at.as_ref().unwrap();
    assert!(!window.passed && at.domain == 1 && (4..=6).contains(&at.point.unwrap()), "{report}");
    let boxes = report.check("stance foot boxes (x)").unwrap();
    assert!(!boxes.passed && boxes.at.as_ref().unwrap().domain == 0, "{report}");
    // Under FROST's anchored rows the box holds the anchor: the feet at a stance's first point
    // are judged, at the others reported apart.
    let anchored = pronk_problem_with(|j| {
        j["stance_foot_boxes"] = serde_json::json!([{"group": "front", "x": [1.0, 2.0]}]);
        j["stance_rows"] = "anchored".into();
    });
    let report = verify_against(solved_pronk(), &anchored, &Tolerances::default()).unwrap();
    let boxes = report.check("stance foot boxes (x)").unwrap();
    assert!(!boxes.passed && boxes.at.as_ref().unwrap().point == Some(0), "{report}");
    let reported = report.check("stance foot boxes (x) after the first point, reported").unwrap();
    assert!(reported.passed && reported.tolerance.is_none() && reported.value > 0.5, "{report}");
    let inside = pronk_problem_with(|j| {
        let x0 = solved_pronk().domains[0].points[0].r[0];
        j["stance_foot_boxes"] = serde_json::json!([{"group": "front", "x": [x0 - 1.0, x0 + 0.25]}]);
        j["stance_rows"] = "anchored".into();
    });
    let report = verify_against(solved_pronk(), &inside, &Tolerances::default()).unwrap();
    assert!(report.check("stance foot boxes (x)").unwrap().passed, "{report}");
    // A stance calf at -60 deg: outside the stance range in every stance (the default), inside
    // the calf range where the range applies only in single stance (PF has none).
    let mut solution = solved_pronk().clone();
    let calf = solution.coordinates.iter().position(|c| c == "front_calf").unwrap();
    solution.domains[0].points[3].r[calf] = (-60f64).to_radians();
    let ranges = "joint ranges of the problem";
    let every = verify_against(&solution, &pronk_problem_with(|_| {}), &Tolerances::default()).unwrap();
    assert_fails_at(&every, ranges, 0, Some(3), (70f64 - 60.0).to_radians());
    let single = pronk_problem_with(|j| j["bounds"]["stance_calf_in"] = "single_stance".into());
    let report = verify_against(&solution, &single, &Tolerances::default()).unwrap();
    assert!(report.check(ranges).unwrap().passed, "{report}");
    // The exact problem has neither check.
    let exact = verified(solved_pronk());
    assert!(exact.check("clearance windows").is_none() && exact.check("stance foot boxes (x)").is_none());
}
