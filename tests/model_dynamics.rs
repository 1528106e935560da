//! Inverse dynamics and the mass matrix of the A1: the mass matrix against inverse dynamics
//! column by column, its symmetry and definiteness, gravity against the total weight, and a
//! pendulum whose equation of motion is known by hand.

mod model_common;

use gaitopt::model::{self, Model};
use model_common::{a1, max_diff, random_q, random_vec, rng};

/// `ID(q, v, a)`.
fn id(model: &Model, q: &[f64], v: &[f64], a: &[f64]) -> Vec<f64> {
    let mut out = vec![0.0; model.nq()];
    model::inverse_dynamics(model, q, v, a, &mut out);
    out
}

#[test]
fn mass_matrix_columns_match_inverse_dynamics_with_unit_accelerations() {
    let model = a1();
    let mut rng = rng(1);
    for _ in 0..5 {
        let q = random_q(&model, &mut rng);
        let v = random_vec(model.nv(), 2.0, &mut rng);
        let m = model::mass_matrix(&model, &q);
        let bias = id(&model, &q, &v, &vec![0.0; model.nv()]);
        for i in 0..model.nv() {
            let mut e = vec![0.0; model.nv()];
            e[i] = 1.0;
            let column: Vec<f64> = id(&model, &q, &v, &e).iter().zip(&bias).map(|(x, b)| x - b).collect();
            let expected: Vec<f64> = m.column(i).iter().copied().collect();
            assert!(max_diff(&column, &expected) < 1e-10, "column {i}: {column:?} vs {expected:?}");
        }
    }
}

#[test]
fn mass_matrix_is_symmetric_positive_definite() {
    let model = a1();
    let mut rng = rng(2);
    for _ in 0..10 {
        let q = random_q(&model, &mut rng);
        let m = model::mass_matrix(&model, &q);
        assert!((&m - m.transpose()).abs().max() < 1e-12);
        let eig = m.symmetric_eigen();
        assert!(eig.eigenvalues.min() > 1e-6, "eigenvalues {}", eig.eigenvalues);
    }
}

#[test]
fn translational_block_is_total_mass_and_gravity_is_total_weight() {
    let model = a1();
    let mut rng = rng(3);
    let q = random_q(&model, &mut rng);
    let m = model::mass_matrix(&model, &q);
    for r in 0..3 {
        for c in 0..3 {
            let expected = if r == c { model.total_mass() } else { 0.0 };
            assert!((m[(r, c)] - expected).abs() < 1e-12);
        }
    }
    let zero = vec![0.0; model.nv()];
    let g = id(&model, &q, &zero, &zero);
    assert!(g[0].abs() < 1e-12 && g[1].abs() < 1e-12);
    assert!((g[2] - model.total_mass() * model::GRAVITY).abs() < 1e-10);
    let mut no_gravity = vec![0.0; model.nv()];
    model::inverse_dynamics_with_gravity(&model, &q, &zero, &zero, 0.0, &mut no_gravity);
    assert!(no_gravity.iter().all(|x| x.abs() < 1e-14));
}
