//! Free flight of the A1 with zero torque, `a = M^-1 (-h)` integrated by RK4: the mechanical
//! energy, the horizontal linear momentum and the angular momentum about the centre of mass are
//! conserved, and the centre of mass falls with acceleration -g. This checks inverse dynamics,
//! the mass matrix, the energies and the momenta against each other and against physics.

mod model_common;

use gaitopt::model::{self, Model};
use model_common::{a1, axpy, random_q, random_vec, rng};

/// Forward dynamics with zero joint torque and no contact.
fn acceleration(model: &Model, q: &[f64], v: &[f64]) -> Vec<f64> {
    let mut h = vec![0.0; model.nv()];
    model::inverse_dynamics(model, q, v, &vec![0.0; model.nv()], &mut h);
    let m = model::mass_matrix(model, q);
    let rhs = nalgebra::DVector::from_iterator(h.len(), h.iter().map(|x| -x));
    m.cholesky().expect("M is positive definite").solve(&rhs).iter().copied().collect()
}

/// One RK4 step of `(q, v)' = (v, a(q, v))`.
fn rk4_step(model: &Model, q: &[f64], v: &[f64], dt: f64) -> (Vec<f64>, Vec<f64>) {
    let k1q = v.to_vec();
    let k1v = acceleration(model, q, v);
    let (q2, v2) = (axpy(q, dt / 2.0, &k1q), axpy(v, dt / 2.0, &k1v));
    let k2v = acceleration(model, &q2, &v2);
    let (q3, v3) = (axpy(q, dt / 2.0, &v2), axpy(v, dt / 2.0, &k2v));
    let k3v = acceleration(model, &q3, &v3);
    let (q4, v4) = (axpy(q, dt, &v3), axpy(v, dt, &k3v));
    let k4v = acceleration(model, &q4, &v4);
    let combine = |x: &[f64], k1: &[f64], k2: &[f64], k3: &[f64], k4: &[f64]| -> Vec<f64> {
        (0..x.len()).map(|i| x[i] + dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])).collect()
    };
    (combine(q, &k1q, &v2, &v3, &v4), combine(v, &k1v, &k2v, &k3v, &k4v))
}

fn energy(model: &Model, q: &[f64], v: &[f64]) -> f64 {
    model::kinetic_energy(model, q, v) + model::potential_energy(model, q)
}

#[test]
fn zero_torque_flight_conserves_energy_and_momenta() {
    let model = a1();
    let mut rng = rng(21);
    let mut q = random_q(&model, &mut rng);
    q[4] = 0.2; // pitch well away from the Euler singularity
    let mut v = random_vec(model.nv(), 1.5, &mut rng);
    let (dt, steps) = (1e-4, 3000);
    let mass = model.total_mass();
    let g = model::GRAVITY;
    let e0 = energy(&model, &q, &v);
    let p0 = model::linear_momentum(&model, &q, &v);
    let l0 = model::angular_momentum_about_com(&model, &q, &v);
    let c0 = model::center_of_mass(&model, &q);
    let kinetic0 = model::kinetic_energy(&model, &q, &v);
    assert!(kinetic0 > 1.0, "the test should move: kinetic energy {kinetic0}");
    let l_scale = l0.iter().map(|x| x.abs()).fold(0.0, f64::max);
    assert!(l_scale > 0.05, "the test should spin: {l0:?}");
    for step in 1..=steps {
        (q, v) = rk4_step(&model, &q, &v, dt);
        if step % 300 != 0 {
            continue;
        }
        let t = step as f64 * dt;
        let e = energy(&model, &q, &v);
        assert!((e - e0).abs() < 1e-7 * e0.abs().max(kinetic0), "t = {t}: energy {e} vs {e0}");
        let p = model::linear_momentum(&model, &q, &v);
        assert!((p[0] - p0[0]).abs() < 1e-8 && (p[1] - p0[1]).abs() < 1e-8, "t = {t}: {p:?} vs {p0:?}");
        assert!((p[2] - (p0[2] - mass * g * t)).abs() < 1e-8, "t = {t}: vertical momentum {}", p[2]);
        let l = model::angular_momentum_about_com(&model, &q, &v);
        for k in 0..3 {
            assert!((l[k] - l0[k]).abs() < 1e-7 * l_scale.max(1.0), "t = {t}: {l:?} vs {l0:?}");
        }
        // The centre of mass follows the ballistic parabola.
        let c = model::center_of_mass(&model, &q);
        for k in 0..3 {
            let fall = if k == 2 { -0.5 * g * t * t } else { 0.0 };
            let expected = c0[k] + p0[k] / mass * t + fall;
            assert!((c[k] - expected).abs() < 1e-8, "t = {t}: com {c:?}");
        }
    }
}
