//! Centre of mass and momenta of the A1: the centre of mass moves with the linear momentum over
//! the mass, groups of bodies split the angular momentum exactly, bodies at rest carry none, and
//! the generic code runs on dual numbers (centre-of-mass derivative against finite differences).

mod model_common;

use gaitopt::model;
use model_common::{a1, axpy, max_diff, random_q, random_vec, rng};
use num_dual::Dual64;

#[test]
fn center_of_mass_velocity_is_linear_momentum_over_mass() {
    let model = a1();
    let mut rng = rng(41);
    let eps = 1e-6;
    for _ in 0..5 {
        let q = random_q(&model, &mut rng);
        let v = random_vec(model.nv(), 2.0, &mut rng);
        let plus = model::center_of_mass(&model, &axpy(&q, eps, &v));
        let minus = model::center_of_mass(&model, &axpy(&q, -eps, &v));
        let fd: Vec<f64> = (0..3).map(|k| (plus[k] - minus[k]) / (2.0 * eps)).collect();
        let p = model::linear_momentum(&model, &q, &v);
        let from_momentum: Vec<f64> = p.iter().map(|x| x / model.total_mass()).collect();
        assert!(max_diff(&fd, &from_momentum) < 1e-8, "{fd:?} vs {from_momentum:?}");
    }
}

/// Torso, front legs, rear legs, by body index.
fn torso_front_rear(model: &model::Model) -> Vec<Vec<usize>> {
    let legs = |prefixes: [&str; 2]| -> Vec<usize> {
        model
            .body_names()
            .iter()
            .enumerate()
            .filter(|(_, name)| prefixes.iter().any(|p| name.starts_with(p)))
            .map(|(b, _)| b)
            .collect()
    };
    vec![vec![model.body_index("trunk").unwrap()], legs(["FR_", "FL_"]), legs(["RR_", "RL_"])]
}

#[test]
fn groups_split_the_angular_momentum_about_the_com() {
    let model = a1();
    let groups = torso_front_rear(&model);
    assert_eq!(groups.iter().map(Vec::len).collect::<Vec<_>>(), [1, 6, 6]);
    let mut rng = rng(42);
    for _ in 0..5 {
        let q = random_q(&model, &mut rng);
        let v = random_vec(model.nv(), 2.0, &mut rng);
        let total = model::angular_momentum_about_com(&model, &q, &v);
        let parts = model::angular_momentum_by_group(&model, &q, &v, &groups);
        let sum: Vec<f64> = (0..3).map(|k| parts.iter().map(|p| p[k]).sum()).collect();
        assert!(max_diff(&sum, &total) < 1e-12, "{sum:?} vs {total:?}");
        assert!(parts.iter().all(|p| p.iter().any(|x| x.abs() > 1e-6)), "every group moves: {parts:?}");
    }
}

#[test]
fn bodies_at_rest_carry_no_angular_momentum() {
    let model = a1();
    let groups = torso_front_rear(&model);
    let mut rng = rng(43);
    let q = random_q(&model, &mut rng);
    // Only the front legs move (coordinates 6..12); torso and rear legs are at rest.
    let mut v = vec![0.0; model.nv()];
    for x in &mut v[6..12] {
        *x = 3.0;
    }
    let parts = model::angular_momentum_by_group(&model, &q, &v, &groups);
    assert!(parts[0].iter().chain(&parts[2]).all(|x| x.abs() < 1e-14), "{parts:?}");
    assert!(parts[1].iter().any(|x| x.abs() > 1e-3), "{parts:?}");
}

#[test]
fn center_of_mass_runs_on_dual_numbers() {
    let model = a1();
    let mut rng = rng(44);
    let q = random_q(&model, &mut rng);
    let dir = random_vec(model.nq(), 1.0, &mut rng);
    let dual_q: Vec<Dual64> = q.iter().zip(&dir).map(|(&x, &d)| Dual64::new(x, d)).collect();
    let com = model::center_of_mass(&model, &dual_q);
    let eps = 1e-6;
    let plus = model::center_of_mass(&model, &axpy(&q, eps, &dir));
    let minus = model::center_of_mass(&model, &axpy(&q, -eps, &dir));
    for k in 0..3 {
        assert!((com[k].eps - (plus[k] - minus[k]) / (2.0 * eps)).abs() < 1e-8);
        assert!((com[k].re - model::center_of_mass(&model, &q)[k]).abs() < 1e-15);
    }
}
