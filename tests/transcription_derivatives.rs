//! The assembled NLP's exact Jacobian and Hessian of the Lagrangian against central finite
//! differences of its own constraints and gradient, for every gait's problem file (with few
//! intervals, so that a dense check stays fast).

// Dense matrices are indexed by row and column on purpose: the checks read like the maths.
#![allow(clippy::needless_range_loop)]

use std::path::Path;

use gaitopt::ipopt::Nlp;
use gaitopt::problem::{CostIntegral, ParameterCopies, Problem};
use gaitopt::solve::{prepare, SolveOptions};
use gaitopt::transcription::bezier::COEFFICIENTS;
use gaitopt::transcription::layout::Layout;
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
    let holds = !t.robot.map.held_joints().is_empty();
    let held_rows = t.assembler.families().iter().any(|f| f == "held joint torque");
    assert_eq!(held_rows, holds, "{name}: the hips' rows are checked too where the coordinates hold them");
    let (n, m) = (t.num_variables(), t.num_constraints());
    let mut x = random_point(&t, 7);
    // Per-point copies' deviations (0 at a solution; FROST's differ by 1e-7) near 1e-3: at 5e-2
    // the period and the phase offset move the polynomials' phase by half a domain, where the
    // differences' truncation error reaches 3e-5 (measured: 6e-5 in the Hessian at h = 3e-4,
    // 3e-5 in the Jacobian at 1e-3, within 1e-6 and 1e-5 at 1e-4).
    for copy in t.layout.domains.iter().flat_map(|d| d.copies.clone()) {
        for i in copy.indices(t.robot.num_joints()) {
            x[i] *= 0.02;
        }
    }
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
fn trot_in_full_coordinates_derivatives_match_finite_differences() {
    check_gait("trot_2ms.json");
}

#[test]
fn mirrored_half_stride_derivatives_match_finite_differences() {
    check_gait("trot_half_2ms.json");
}

#[test]
fn bounding_in_full_coordinates_derivatives_match_finite_differences() {
    check_gait("bg_3d_2ms.json");
}

#[test]
fn two_all_leg_stances_derivatives_match_finite_differences() {
    check_gait("b0_1ms.json");
}

/// Resistive losses (`joule_loss`): the energy rows become quadratic in the torques, and their
/// derivatives stay exact; each domain's energy row then differs from the paper's by exactly
/// `k sum_points w_k sum_j motors_j tau_j^2`, recomputed here from the layout (sagittal BG, whose
/// torque variables drive two motors each, and the 3-D trot, one each).
#[test]
fn resistive_losses_derivatives_match_finite_differences() {
    let k = 0.05;
    for name in ["bg_2ms.json", "trot_2ms.json"] {
        let paper = small_problem(name, 2);
        let lossy = paper.edited(|f| f.joule_loss = k).unwrap();
        check_problem(&format!("{name} with joule_loss"), &lossy);

        let mut with = prepare(&lossy, &SolveOptions::default()).unwrap();
        let mut without = prepare(&paper, &SolveOptions::default()).unwrap();
        assert_eq!(with.num_constraints(), without.num_constraints());
        let x = random_point(&with, 3);
        let m = with.num_constraints();
        let (mut g_with, mut g_without) = (vec![0.0; m], vec![0.0; m]);
        with.constraints(&x, &mut g_with).unwrap();
        without.constraints(&x, &mut g_without).unwrap();
        let family = with.assembler.families().iter().position(|f| f == "domain energy").unwrap();
        let rows: Vec<usize> = (0..m).filter(|&r| with.assembler.row_family()[r] == family).collect();
        assert_eq!(rows.len(), with.layout.domains.len(), "{name}: one energy row per domain");
        let motors: Vec<f64> = with.robot.map.joints().iter().map(|j| j.motors.len() as f64).collect();
        for (d, &row) in rows.iter().enumerate() {
            let points = &with.layout.domains[d].points;
            let intervals = (points.len() - 1) / 2;
            let loss: f64 = points
                .iter()
                .enumerate()
                .map(|(i, p)| {
                    let w = cost_weight(CostIntegral::Simpson, i, intervals);
                    w * motors.iter().enumerate().map(|(j, n)| n * k * x[p.tau + j] * x[p.tau + j]).sum::<f64>()
                })
                .sum();
            assert!(loss > 0.0);
            let difference = g_without[row] - g_with[row];
            assert!(
                (difference - loss).abs() < 1e-9 * loss,
                "{name} domain {d}: energy rows differ by {difference}, losses {loss}"
            );
        }
        let others = (0..m).filter(|r| !rows.contains(r)).map(|r| (g_with[r] - g_without[r]).abs()).fold(0.0, f64::max);
        assert_eq!(others, 0.0, "{name}: only the energy rows change");
    }
}

/// The authors' problem (`problems/authors_code/b0_1ms.json`, with the authors' B0 on 2 intervals
/// per domain and its windows moved onto those points): the pyramid on calf-frame forces, the
/// free lift-off forces, the constant work per domain, FROST's model, the stance foot boxes, the
/// clearance windows and the left Riemann sum keep the derivatives exact; only the relaxed
/// families' equality rows widen; the impulses lose their friction rows.
/// The authors' problem file `name` (under `problems/`) on two intervals per domain, its
/// clearance window moved onto points they have, with `edit` applied.
fn authors_problem_on_two_intervals(name: &str, edit: impl FnOnce(&mut serde_json::Value)) -> Problem {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("problems").join(name);
    let mut json: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    for d in json["gait"]["domains"].as_array_mut().unwrap() {
        d["intervals"] = 2.into();
    }
    json["clearance_windows"] = serde_json::json!([{"domains": "single_stance", "height": 0.03, "points": [1, 3]}]);
    edit(&mut json);
    Problem::from_json(&json.to_string(), &path).unwrap()
}

#[test]
fn authors_problem_derivatives_match_finite_differences() {
    let problem = authors_problem_on_two_intervals("authors_code/b0_1ms.json", |json| {
        json["bounds"]["held_joint_torque_limits"] = true.into();
    });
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
    let relaxed = ["collocation", "dynamics", "stance foot acceleration", "virtual constraint", "impact"];
    for r in 0..m {
        let family = families[t.assembler.row_family()[r]].as_str();
        if exact_lower[r] == exact_upper[r] && relaxed.contains(&family) {
            assert_eq!((lower[r], upper[r]), (exact_lower[r] - 1e-3, exact_upper[r] + 1e-3), "row {r} ({family})");
        } else {
            assert_eq!((lower[r], upper[r]), (exact_lower[r], exact_upper[r]), "row {r} ({family})");
        }
    }
    // The pyramid on the calf-frame force: at pitch 0.1, thigh 0.8, calf -1.5 (the calf's pitch
    // theta = -0.6 about y) a world force (1, 2) of the front pair is `b = R_y(theta)^T f` in the
    // calf's frame, and its rows are `±b_x - (0.6 / sqrt 2) b_z` and `-b_z`.
    let friction = families.iter().position(|f| f == "friction").unwrap();
    let row = t.assembler.row_family().iter().position(|&f| f == friction).unwrap();
    let point = t.layout.domains[0].points[0].clone();
    let robot = t.robot.clone();
    let map = &robot.map;
    let at = |name: &str| point.r + map.index_of(name).unwrap();
    let mut x = vec![0.0; n];
    let stance = &problem.gait().groups[problem.gait().domains[0].stance[0]].name;
    for (name, value) in
        [("pitch".to_string(), 0.1), (format!("{stance}_thigh"), 0.8), (format!("{stance}_calf"), -1.5)]
    {
        x[at(&name)] = value;
    }
    x[point.forces[0]] = 1.0;
    x[point.forces[0] + 1] = 2.0;
    let mut g = vec![0.0; m];
    t.constraints(&x, &mut g).unwrap();
    let (s, c) = (-0.6f64).sin_cos();
    let (bx, bz) = (c * 1.0 - s * 2.0, s * 1.0 + c * 2.0);
    let mu = 0.6 / 2f64.sqrt();
    for (i, expected) in [bx - mu * bz, -bx - mu * bz, -bz].into_iter().enumerate() {
        assert_eq!(t.assembler.row_family()[row + i], friction);
        assert!((g[row + i] - expected).abs() < 1e-12, "row {i}: {} vs {expected}", g[row + i]);
    }
    // The world normal component is free (the calf-frame row bounds it), also at lift-off, where
    // the published code leaves the force free.
    let forces: Vec<usize> =
        t.layout.domains.iter().flat_map(|d| d.points.iter().flat_map(|p| p.forces.clone())).collect();
    assert!(forces.iter().all(|&f| xl[f + 1] == f64::NEG_INFINITY && xu[f + 1] == f64::INFINITY));
    let friction_rows = t.assembler.row_family().iter().filter(|&&f| f == friction).count();
    let stance_points: usize = problem.gait().domains.iter().map(|d| (2 * d.intervals + 1) * d.stance.len()).sum();
    assert_eq!(friction_rows, 3 * stance_points, "three rows at every stance point, lift-off included");
    // The constant work: 1 J per domain over m g d.
    let start = t.start.clone();
    let objective_with = t.objective(&start).unwrap();
    let zero = problem.edited(|f| f.cost_constant_per_domain = 0.0).unwrap();
    let mut t0 = prepare(&zero, &SolveOptions::default()).unwrap();
    let objective_without = t0.objective(&start).unwrap();
    let x_of = |p: &gaitopt::transcription::layout::PointVars| start[p.r + map.index_of("x").unwrap()];
    let last = t.layout.domains.last().unwrap().points.last().unwrap().clone();
    let distance = x_of(&last) - x_of(&t.layout.domains[0].points[0]);
    let weight = robot.model.total_mass() * gaitopt::model::GRAVITY;
    let expected = 4.0 / (weight * distance);
    assert!(
        (objective_with - objective_without - expected).abs() < 1e-9 * expected.abs(),
        "{objective_with} {objective_without} {expected}"
    );
    // Simpson's rule and the left sum weigh the points differently; the rule enters only the
    // domain energy rows, so the derivatives above cover it.
    let simpson: f64 = (0..=4).map(|k| cost_weight(CostIntegral::Simpson, k, 2)).sum();
    let left: f64 = (0..=4).map(|k| cost_weight(CostIntegral::LeftRiemann, k, 2)).sum();
    assert_eq!((simpson, left), (12.0, 12.0), "both integrate a constant exactly (in sixths of an interval)");
    assert_eq!(cost_weight(CostIntegral::LeftRiemann, 4, 2), 0.0, "the left sum leaves out the last point");
}

#[test]
fn frosts_row_forms_derivatives_match_finite_differences() {
    // The authors' B0 in FROST's 18 coordinates: Bezier coefficients, their period and the stance
    // anchors as variables, output dynamics with gains, calf-frame foot rows, and a rigid impact
    // at each lift-off into stance.
    let problem = authors_problem_on_two_intervals("authors_code/full/b0_1ms.json", |_| {});
    check_problem("authors' B0 in FROST's row forms", &problem);

    let t = prepare(&problem, &SolveOptions::default()).unwrap();
    let families = t.assembler.families().to_vec();
    for family in ["stance anchor", "stance foot velocity", "phase period", "virtual constraint", "impact"] {
        assert!(families.iter().any(|f| f == family), "{family} rows are there: {families:?}");
    }
    // B0 lifts off twice into stance: both lift-offs carry impulses, as its touch-downs do.
    let gait = problem.gait();
    for (e, event) in gait.events.iter().enumerate() {
        let impulses = t.layout.events[e].impulses.len();
        assert_eq!(impulses, gait.domains[event.to].stance.len(), "event {e} ({:?})", event.kind);
    }
    // Every joint has its coefficients and every stance foot its anchor, in every domain; every
    // point but the first its copy of the parameters, fixed at the domain's (FROST's per-node
    // copies, `parameter_copies: "per_point"` in the file).
    let (n, m) = (t.num_variables(), t.num_constraints());
    let (mut xl, mut xu, mut lower, mut upper) = (vec![0.0; n], vec![0.0; n], vec![0.0; m], vec![0.0; m]);
    t.bounds(&mut xl, &mut xu, &mut lower, &mut upper);
    for (d, vars) in t.layout.domains.iter().enumerate() {
        assert!(vars.coefficients.is_some() && vars.period.is_some(), "domain {d}");
        assert_eq!(vars.anchors.len(), gait.domains[d].stance.len(), "domain {d}");
        assert_eq!(t.bezier_joints[d].len(), t.robot.num_joints(), "domain {d}");
        assert_eq!(vars.copies.len(), vars.points.len() - 1, "domain {d}");
        for copy in &vars.copies {
            assert!(copy.indices(t.robot.num_joints()).iter().all(|&i| xl[i] == 0.0 && xu[i] == 0.0), "domain {d}");
        }
    }
}

/// `x` of layout `from` in layout `to` (the same gait and coordinates): every variable both have,
/// the rest 0.
fn relayout(from: &Layout, x: &[f64], to: &Layout) -> Vec<f64> {
    let mut y = vec![0.0; to.len];
    let mut copy = |a: usize, b: usize, len: usize| y[b..b + len].copy_from_slice(&x[a..a + len]);
    let (dim, joints, fd) = (from.dim, from.joints, from.force_dim);
    for (a, b) in from.domains.iter().zip(&to.domains) {
        for (p, q) in a.points.iter().zip(&b.points) {
            for (i, j, len) in [(p.r, q.r, 3 * dim), (p.tau, q.tau, joints), (p.power_pos, q.power_pos, 2 * joints)] {
                copy(i, j, len);
            }
            for (&f, &g) in p.forces.iter().zip(&q.forces) {
                copy(f, g, fd);
            }
        }
        copy(a.duration, b.duration, 1);
        copy(a.energy, b.energy, 1);
        copy(a.coefficients.unwrap(), b.coefficients.unwrap(), joints * COEFFICIENTS);
        copy(a.period.unwrap(), b.period.unwrap(), 1);
        for (&f, &g) in a.anchors.iter().zip(&b.anchors) {
            copy(f, g, fd);
        }
    }
    for (a, b) in from.events.iter().zip(&to.events) {
        for (&f, &g) in a.impulses.iter().zip(&b.impulses) {
            copy(f, g, fd);
        }
    }
    y
}

#[test]
fn per_point_copies_at_the_domains_values_are_the_per_domain_problem() {
    // The same rows, row for row, with every copy at the domain's parameters; a point's own copy
    // moves its own output-dynamics row (and, at a midpoint, its interval's collocation) only.
    let per_point = authors_problem_on_two_intervals("authors_code/full/b0_1ms.json", |_| {});
    let per_domain = per_point.edited(|f| f.parameter_copies = ParameterCopies::PerDomain).unwrap();
    let mut tp = prepare(&per_point, &SolveOptions::default()).unwrap();
    let mut td = prepare(&per_domain, &SolveOptions::default()).unwrap();
    assert!(td.layout.domains.iter().all(|d| d.copies.is_empty()));
    assert_eq!(tp.num_constraints(), td.num_constraints());
    assert_eq!(tp.assembler.row_family(), td.assembler.row_family());
    let xd = random_point(&td, 5);
    let xp = relayout(&td.layout, &xd, &tp.layout);
    let evaluate = |t: &mut Transcription, x: &[f64]| {
        let mut g = vec![0.0; t.num_constraints()];
        t.constraints(x, &mut g).unwrap();
        g
    };
    let (gd, gp) = (evaluate(&mut td, &xd), evaluate(&mut tp, &xp));
    for (r, (a, b)) in gd.iter().zip(&gp).enumerate() {
        assert!((a - b).abs() <= 1e-12 * (1.0 + a.abs()), "row {r}: {a} vs {b}");
    }
    assert_eq!(td.objective(&xd).unwrap(), tp.objective(&xp).unwrap());
    // Point 3 of domain 1 (a midpoint) gets its own period, then its own duration, 1e-3 longer:
    // the families of the rows that move.
    let families = tp.assembler.families().to_vec();
    let copy = *tp.layout.domains[1].copy(3).unwrap();
    let (joints, dim) = (tp.robot.num_joints(), tp.robot.dim());
    let mut changed_by = |variable: usize| -> Vec<String> {
        let mut x = xp.clone();
        x[variable] = 1e-3;
        let moved = evaluate(&mut tp, &x);
        (0..moved.len())
            .filter(|&r| moved[r] != gp[r])
            .map(|r| families[tp.assembler.row_family()[r]].clone())
            .collect()
    };
    let changed = changed_by(copy.period);
    assert_eq!(changed.len(), joints, "{changed:?}");
    assert!(changed.iter().all(|f| f == "virtual constraint"), "{changed:?}");
    let changed = changed_by(copy.duration);
    let collocation = changed.iter().filter(|f| *f == "collocation").count();
    assert_eq!(collocation, 4 * dim, "the interval's defects, of r and of rdot: {changed:?}");
    assert_eq!(changed.len() - collocation, joints, "{changed:?}");
}

#[test]
fn landing_windows_and_clearances_bound_only_the_groups_they_name() {
    // The nominal PF library's code bounded the right feet only (FR and RR of four groups).
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("problems/authors_code/full/pf_2ms.json");
    let named = Problem::load(&path).unwrap();
    assert_eq!(named.file().touchdown_velocity.groups, Some(vec!["FR".to_string(), "RR".to_string()]));
    let all = named
        .edited(|file| {
            file.touchdown_velocity.groups = None;
            for window in &mut file.clearance_windows {
                window.groups = None;
            }
        })
        .unwrap();
    let rows = |problem: &Problem, family: &str| {
        let t = prepare(problem, &SolveOptions::default()).unwrap();
        let index = t.assembler.families().iter().position(|f| f == family).unwrap();
        t.assembler.row_family().iter().filter(|&&f| f == index).count()
    };
    for family in ["touch-down velocity", "clearance window"] {
        let (right, every) = (rows(&named, family), rows(&all, family));
        assert!(right > 0 && 2 * right == every, "{family}: {right} rows for FR and RR, {every} for all four");
    }
}
