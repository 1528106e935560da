//! Whole solves: Ipopt's own derivative checker on a small instance, and the pronking problem
//! from a cold start to an optimum that satisfies its own constraints, then warm starts from it.
//! The bounding gaits' solves are in `tests/solve_bounding.rs`.

use std::path::Path;

use gaitopt::problem::Problem;
use gaitopt::solution::WarmStartPoint;
use gaitopt::solve::{prepare, solve, SolveOptions, WarmStart};
use gaitopt::verify::{verify_against, Tolerances};

fn problem_with(name: &str, edit: impl FnOnce(&mut serde_json::Value)) -> Problem {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("problems").join(name);
    let mut json: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    edit(&mut json);
    Problem::from_json(&json.to_string(), &path).unwrap()
}

#[test]
fn ipopt_derivative_checker_finds_no_error_on_a_small_pronking_problem() {
    // Ipopt 3.11's checker searches the whole structure for every entry it compares, so it only
    // scales to a small instance; `tests/transcription_derivatives.rs` checks every gait.
    let problem = problem_with("pf_2ms.json", |j| {
        for d in j["gait"]["domains"].as_array_mut().unwrap() {
            d["intervals"] = 1.into();
        }
        j["bounds"]["held_joint_torque_limits"] = true.into();
    });
    let report = std::env::temp_dir().join(format!("gaitopt-derivative-check-{}.txt", std::process::id()));
    let options = SolveOptions {
        warm_start: None,
        ipopt_overrides: vec![
            ("derivative_test".into(), "second-order".into()),
            ("derivative_test_tol".into(), 1e-4.into()),
            ("max_iter".into(), 0.into()),
            ("print_level".into(), 0.into()),
            ("output_file".into(), report.display().to_string().into()),
            ("file_print_level".into(), 4.into()),
        ],
        ..SolveOptions::default()
    };
    let solution = solve(&problem, &options, |_| true).unwrap();
    assert!(!solution.converged, "zero iterations cannot converge");
    let text = std::fs::read_to_string(&report).unwrap();
    std::fs::remove_file(&report).ok();
    assert!(text.contains("Starting derivative checker"), "the checker ran");
    assert!(
        text.contains("No errors detected by derivative checker."),
        "Ipopt's derivative checker reported errors:\n{}",
        text.lines().filter(|l| l.contains('*')).take(20).collect::<Vec<_>>().join("\n")
    );
}

#[test]
fn pronking_at_two_metres_per_second_converges_from_a_cold_start() {
    let problem = problem_with("pf_2ms.json", |j| j["ipopt"]["print_level"] = 0.into());
    let solution = solve(&problem, &SolveOptions::default(), |_| true).unwrap();
    let s = &solution.summary;
    assert!(solution.converged, "status: {}", solution.status);
    assert!(s.max_violation < 1e-6, "largest violation {:e}: {:?}", s.max_violation, s.violations);
    // A gait, not a degenerate jump: a stride of a few tenths of a second at a plausible cost.
    assert!((0.1..0.6).contains(&s.stride_time), "stride time {}", s.stride_time);
    assert!((0.2..0.8).contains(&s.cost_of_transport), "cost of transport {}", s.cost_of_transport);
    let speed = solution.domains.last().unwrap().points.last().unwrap().r[0] / s.stride_time;
    assert!((speed - 2.0).abs() < 1e-6, "average speed {speed}");
    // Every imposed virtual constraint is tracked (the rows hold at the acceleration level, the
    // polynomial and the collocated joint agree to the collocation's accuracy).
    for (d, tracking) in s.bezier_tracking.iter().enumerate() {
        for &j in &solution.domains[d]
            .bezier_imposed
            .iter()
            .map(|n| solution.joints.iter().position(|m| m == n).unwrap())
            .collect::<Vec<_>>()
        {
            assert!(tracking[j] < 1e-3, "domain {d} joint {j} tracks its polynomial to {}", tracking[j]);
        }
    }

    // Work and energy: over a periodic stride the motors' net work is what the impacts take
    // (stance feet do not slip, so the ground does no work); Simpson's rule on the collocated
    // points keeps the balance to a fraction of a percent.
    let a = &solution.analysis;
    let losses: f64 = a.impact_losses.iter().sum();
    assert!(losses > 0.0, "plastic impacts lose kinetic energy: {losses}");
    assert!((a.net_work - losses).abs() < 0.02 * losses, "net motor work {} J, impact losses {losses} J", a.net_work);
    // The angular momentum's parts add up to the whole at every point.
    for m in &a.angular_momentum {
        for k in 0..m.total.len() {
            let parts = m.torso[k] + m.groups.iter().map(|g| g[k]).sum::<f64>();
            assert!((parts - m.total[k]).abs() < 1e-9, "{}[{k}]: parts {parts}, whole {}", m.domain, m.total[k]);
        }
    }

    // Its solution, multipliers included, warm-starts a neighbouring speed in fewer iterations;
    // resampled to other node counts, it still leads to an optimum.
    let file = std::env::temp_dir().join(format!("gaitopt-pf-{}.solution.json", std::process::id()));
    solution.save(&file).unwrap();
    let options = SolveOptions { warm_start: Some(WarmStart::File(file.clone())), ..SolveOptions::default() };
    let faster = problem_with("pf_2ms.json", |j| {
        j["ipopt"]["print_level"] = 0.into();
        j["speed"] = 2.05.into();
    });
    // The start is the iterate the solve kept from before its end, strictly inside the bounds.
    let central = solution.raw.central.as_ref().expect("the solve keeps an iterate for warm starts");
    assert!(
        central.iteration < solution.summary.iterations && central.mu <= 1e-3,
        "{} {}",
        central.iteration,
        central.mu
    );
    let prepared = prepare(&faster, &options).unwrap();
    let largest_difference = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max);
    let lambda = &prepared.start_multipliers.as_ref().expect("the multipliers come along").2;
    // (to the last digits JSON keeps)
    assert!(largest_difference(&prepared.start, &central.x) < 1e-9);
    assert!(largest_difference(lambda, &central.lambda) < 1e-9);
    assert!(largest_difference(&prepared.start, &solution.raw.x) > 1e-6, "the start is the optimum itself");
    // Asked for the optimum (as studies and sweeps do), the start is the optimum.
    let from_optimum = SolveOptions { warm_start_point: WarmStartPoint::Optimum, ..options.clone() };
    let prepared = prepare(&faster, &from_optimum).unwrap();
    let lambda = &prepared.start_multipliers.as_ref().expect("the multipliers come along").2;
    assert!(largest_difference(&prepared.start, &solution.raw.x) < 1e-9);
    assert!(largest_difference(lambda, &solution.raw.lambda) < 1e-9);
    let warm = solve(&faster, &options, |_| true).unwrap();
    let cold = solve(&faster, &SolveOptions::default(), |_| true).unwrap();
    assert!(warm.converged && cold.converged, "warm start: {}, cold start: {}", warm.status, cold.status);
    assert!(warm.summary.max_violation < 1e-6, "warm start: largest violation {:e}", warm.summary.max_violation);
    assert!(
        warm.summary.iterations < cold.summary.iterations,
        "at 2.05 m/s the warm start took {} iterations, the cold start {}",
        warm.summary.iterations,
        cold.summary.iterations
    );
    let resampled = problem_with("pf_2ms.json", |j| {
        j["ipopt"]["print_level"] = 0.into();
        j["gait"]["domains"][0]["intervals"] = 8.into();
        j["gait"]["domains"][1]["intervals"] = 12.into();
    });
    let warm = solve(&resampled, &options, |_| true).unwrap();
    std::fs::remove_file(&file).ok();
    assert!(warm.converged, "resampled warm start: {}", warm.status);
    assert!(warm.summary.max_violation < 1e-6, "resampled: largest violation {:e}", warm.summary.max_violation);
    assert_eq!(warm.domains[1].points.len(), 25, "the resampled solution has the new node count");
}

#[test]
fn the_hips_holding_torque_stays_within_the_motor_limit_when_the_problem_bounds_it() {
    // Unbounded, pronking at 2 m/s holds its front hips with about 26 N m against the URDF's
    // 20 N m; with the bound the optimum keeps them at the limit, as verify recomputes it in the
    // full model.
    let problem = problem_with("pf_2ms.json", |j| {
        j["ipopt"]["print_level"] = 0.into();
        j["bounds"]["held_joint_torque_limits"] = true.into();
    });
    let solution = solve(&problem, &SolveOptions::default(), |_| true).unwrap();
    assert!(solution.converged, "status: {}", solution.status);
    let report = verify_against(&solution, &problem, &Tolerances::default()).unwrap();
    assert!(report.passed, "{report}");
    let front = report.held_joint_torques.iter().find(|h| h.joint == "FR_hip_joint").unwrap();
    assert!(front.max_abs <= front.effort_limit + 1e-6, "{front:?}");
    assert!(front.max_abs > front.effort_limit - 1e-3, "the bound is active: {front:?}");
}
