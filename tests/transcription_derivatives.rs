//! The assembled NLP's exact Jacobian and Hessian of the Lagrangian against central finite
//! differences of its own constraints and gradient, for every gait's problem file (with few
//! intervals, so that a dense check stays fast).

// Dense matrices are indexed by row and column on purpose: the checks read like the maths.
#![allow(clippy::needless_range_loop)]

use std::path::Path;

use gaitopt::ipopt::Nlp;
use gaitopt::problem::{CostIntegral, Problem};
use gaitopt::solve::{prepare, SolveOptions};
use gaitopt::transcription::objective::cost_weight;
use gaitopt::transcription::Transcription;

/// The problem file with every domain's intervals replaced by `intervals`, and every optional
/// constraint family switched on (the hips' holding torques).
fn small_problem(name: &str, intervals: usize) -> Problem {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("problems").join(name);
    let mut json: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    for d in json["gait"]["domains"].as_array_mut().unwrap() {
        d["intervals"] = intervals.into();
    }
    json["bounds"]["held_joint_torque_limits"] = true.into();
    Problem::from_json(&json.to_string(), &path).unwrap()
}

/// A deterministic pseudo-random sequence in [-1, 1].
fn noise(seed: u64) -> impl FnMut() -> f64 {
    let mut state = seed;
    move || {
        state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        ((state >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    }
}

/// The guess with noise, so that no term sits at a special value.
fn random_point(t: &Transcription, seed: u64) -> Vec<f64> {
    let mut r = noise(seed);
    t.start.iter().map(|&v| v + 0.05 * r() * (1.0 + v.abs())).collect()
}

fn dense_jacobian(t: &mut Transcription, x: &[f64]) -> Vec<Vec<f64>> {
    let structure = t.jacobian_structure();
    let mut values = vec![0.0; structure.len()];
    t.jacobian_values(x, &mut values).unwrap();
    let mut dense = vec![vec![0.0; t.num_variables()]; t.num_constraints()];
    for (&(r, c), v) in structure.iter().zip(&values) {
        dense[r][c] += v;
    }
    dense
}

fn lagrangian_gradient(t: &mut Transcription, x: &[f64], sigma: f64, lambda: &[f64]) -> Vec<f64> {
    let mut grad = vec![0.0; t.num_variables()];
    t.objective_gradient(x, &mut grad).unwrap();
    grad.iter_mut().for_each(|g| *g *= sigma);
    let structure = t.jacobian_structure();
    let mut values = vec![0.0; structure.len()];
    t.jacobian_values(x, &mut values).unwrap();
    for (&(r, c), v) in structure.iter().zip(&values) {
        grad[c] += lambda[r] * v;
    }
    grad
}

/// Richardson-extrapolated central difference of a vector function along coordinate `c`:
/// fourth-order accurate, so that a moderate step keeps both truncation and rounding small.
fn difference(x: &[f64], c: usize, h: f64, mut f: impl FnMut(&[f64]) -> Vec<f64>) -> Vec<f64> {
    let mut central = |h: f64| {
        let (mut xp, mut xm) = (x.to_vec(), x.to_vec());
        xp[c] += h;
        xm[c] -= h;
        let (fp, fm) = (f(&xp), f(&xm));
        fp.iter().zip(&fm).map(|(a, b)| (a - b) / (2.0 * h)).collect::<Vec<f64>>()
    };
    let (coarse, fine) = (central(h), central(h / 2.0));
    fine.iter().zip(&coarse).map(|(f, c)| (4.0 * f - c) / 3.0).collect()
}

fn check_gait(name: &str) {
    check_problem(name, &small_problem(name, 2));
}

fn check_problem(name: &str, problem: &Problem) {
    let mut t = prepare(problem, &SolveOptions::default()).unwrap();
    assert!(t.assembler.families().iter().any(|f| f == "held joint torque"), "{name}: the hips' rows are checked too");
    let (n, m) = (t.num_variables(), t.num_constraints());
    let x = random_point(&t, 7);
    let h = 3e-4;

    // Jacobian against differences of the constraints.
    let jac = dense_jacobian(&mut t, &x);
    let mut worst: f64 = 0.0;
    for c in 0..n {
        let fd = difference(&x, c, h, |x| {
            let mut g = vec![0.0; m];
            t.constraints(x, &mut g).unwrap();
            g
        });
        for r in 0..m {
            worst = worst.max((fd[r] - jac[r][c]).abs() / (1.0 + fd[r].abs()));
        }
    }
    assert!(worst < 1e-6, "{name}: Jacobian differs from finite differences by {worst:e} (relative)");

    // Objective gradient against differences of the objective.
    let mut grad = vec![0.0; n];
    t.objective_gradient(&x, &mut grad).unwrap();
    for c in 0..n {
        let fd = difference(&x, c, h, |x| vec![t.objective(x).unwrap()])[0];
        assert!((fd - grad[c]).abs() < 1e-6 * (1.0 + fd.abs()), "{name}: gradient {c}: {} vs {fd}", grad[c]);
    }

    // Hessian of the Lagrangian against differences of its exact gradient.
    let mut r = noise(11);
    let lambda: Vec<f64> = (0..m).map(|_| r()).collect();
    let sigma = 0.7;
    let structure = t.hessian_structure();
    assert!(structure.iter().all(|&(i, j)| i >= j), "{name}: the Hessian structure is the lower triangle");
    let mut values = vec![0.0; structure.len()];
    t.hessian_values(&x, sigma, &lambda, &mut values).unwrap();
    let mut hess = vec![vec![0.0; n]; n];
    for (&(i, j), v) in structure.iter().zip(&values) {
        hess[i][j] += v;
        if i != j {
            hess[j][i] += v;
        }
    }
    let mut worst: f64 = 0.0;
    for c in 0..n {
        let fd = difference(&x, c, h, |x| lagrangian_gradient(&mut t, x, sigma, &lambda));
        for i in 0..n {
            worst = worst.max((fd[i] - hess[i][c]).abs() / (1.0 + fd[i].abs()));
        }
    }
    // The differenced gradient carries rounding of about 1e-9 / h relative at this wild point
    // (measured: the disagreement scales with 1/h); a wrong entry would be off by order one.
    assert!(worst < 1e-5, "{name}: Hessian differs from finite differences by {worst:e} (relative)");
}

#[test]
fn pronking_derivatives_match_finite_differences() {
    check_gait("pf_2ms.json");
}

#[test]
fn bounding_extended_derivatives_match_finite_differences() {
    check_gait("be_2ms.json");
}

#[test]
fn bounding_gathered_derivatives_match_finite_differences() {
    check_gait("bg_2ms.json");
}

#[test]
fn bounding_two_flights_derivatives_match_finite_differences() {
    check_gait("b2_2ms.json");
}

#[test]
fn two_all_leg_stances_derivatives_match_finite_differences() {
    check_gait("b0_1ms.json");
}

/// The authors' problem (`problems/authors_code/b0_1ms.json`, with the authors' B0 on 2 intervals
/// per domain and its windows moved onto those points): the pyramid, the stance foot boxes, the
/// clearance windows and the left Riemann sum keep the derivatives exact; only the relaxed
/// families' equality rows widen; the impulses lose their friction rows.
#[test]
fn authors_problem_derivatives_match_finite_differences() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("problems/authors_code/b0_1ms.json");
    let mut json: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    for d in json["gait"]["domains"].as_array_mut().unwrap() {
        d["intervals"] = 2.into();
    }
    json["clearance_windows"] = serde_json::json!([{"domains": "single_stance", "height": 0.03, "points": [1, 3]}]);
    json["bounds"]["held_joint_torque_limits"] = true.into();
    let problem = Problem::from_json(&json.to_string(), &path).unwrap();
    check_problem("authors' B0", &problem);

    let mut t = prepare(&problem, &SolveOptions::default()).unwrap();
    let families = t.assembler.families().to_vec();
    for family in ["clearance window", "stance foot box", "friction"] {
        assert!(families.iter().any(|f| f == family), "{family} rows are there: {families:?}");
    }
    assert!(!families.iter().any(|f| f == "impulse friction"), "{families:?}");
    let (n, m) = (t.num_variables(), t.num_constraints());
    let (mut xl, mut xu, mut lower, mut upper) = (vec![0.0; n], vec![0.0; n], vec![0.0; m], vec![0.0; m]);
    t.bounds(&mut xl, &mut xu, &mut lower, &mut upper);
    let (exact_lower, exact_upper) = t.assembler.row_bounds();
    let relaxed = ["collocation", "dynamics", "stance foot acceleration", "virtual constraint"];
    for r in 0..m {
        let family = families[t.assembler.row_family()[r]].as_str();
        if exact_lower[r] == exact_upper[r] && relaxed.contains(&family) {
            assert_eq!((lower[r], upper[r]), (exact_lower[r] - 1e-3, exact_upper[r] + 1e-3), "row {r} ({family})");
        } else {
            assert_eq!((lower[r], upper[r]), (exact_lower[r], exact_upper[r]), "row {r} ({family})");
        }
    }
    // The pyramid: `±f_x - (0.6 / sqrt 2) f_z` at a force of (1, 2).
    let friction = families.iter().position(|f| f == "friction").unwrap();
    let row = t.assembler.row_family().iter().position(|&f| f == friction).unwrap();
    let force = t.assembler.jacobian_structure().iter().filter(|&&(r, _)| r == row).count();
    assert_eq!(force, 2, "a friction row reads the force's two components");
    let mut x = vec![0.0; n];
    let columns: Vec<usize> =
        t.assembler.jacobian_structure().iter().filter(|&&(r, _)| r == row).map(|&(_, c)| c).collect();
    x[columns[0].min(columns[1])] = 1.0;
    x[columns[0].max(columns[1])] = 2.0;
    let mut g = vec![0.0; m];
    t.constraints(&x, &mut g).unwrap();
    assert!((g[row] - (1.0 - 2.0 * 0.6 / 2f64.sqrt())).abs() < 1e-12, "{}", g[row]);
    // Simpson's rule and the left sum weigh the points differently; the rule enters only the
    // domain energy rows, so the derivatives above cover it.
    let simpson: f64 = (0..=4).map(|k| cost_weight(CostIntegral::Simpson, k, 2)).sum();
    let left: f64 = (0..=4).map(|k| cost_weight(CostIntegral::LeftRiemann, k, 2)).sum();
    assert_eq!((simpson, left), (12.0, 12.0), "both integrate a constant exactly (in sixths of an interval)");
    assert_eq!(cost_weight(CostIntegral::LeftRiemann, 4, 2), 0.0, "the left sum leaves out the last point");
}
