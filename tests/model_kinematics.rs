//! Kinematics of the A1: foot positions against hand-computed geometry, contact Jacobians
//! against central finite differences of positions, `J v` against the Jacobian, and `J a + Jdot v`
//! against finite differences of `J(q + eps v) v`, and the calf-frame acceleration against finite
//! differences of the calf-frame velocity.

mod model_common;

use gaitopt::model;
use model_common::{a1, axpy, max_diff, random_q, random_vec, rng};

/// Row-major 3 x n times an n-vector.
fn mat_vec(jac: &[f64], x: &[f64]) -> Vec<f64> {
    jac.chunks(x.len()).map(|row| row.iter().zip(x).map(|(a, b)| a * b).sum()).collect()
}

#[test]
fn foot_positions_match_hand_computed_geometry() {
    let model = a1();
    let mut q = vec![0.0; model.nq()];
    // Front-right foot with all joints at zero: hip offset, thigh offset, two 0.2 m segments.
    let p = model::contact_position(&model, &q, 0);
    assert!(max_diff(&p, &[0.183, -0.047 - 0.08505, -0.4]) < 1e-12, "{p:?}");
    // Rotating the FR thigh (about y) by t swings the 0.4 m leg; then lift and yaw the base.
    let t = 0.7_f64;
    q[7] = t;
    let p = model::contact_position(&model, &q, 0);
    assert!(max_diff(&p, &[0.183 - 0.4 * t.sin(), -0.13205, -0.4 * t.cos()]) < 1e-12, "{p:?}");
    let yaw = std::f64::consts::FRAC_PI_2;
    q[2] = 0.5;
    q[3] = yaw;
    let p = model::contact_position(&model, &q, 0);
    // Yaw by 90 degrees maps (x, y) to (-y, x).
    assert!(max_diff(&p, &[0.13205, 0.183 - 0.4 * t.sin(), 0.5 - 0.4 * t.cos()]) < 1e-12, "{p:?}");
}

#[test]
fn contact_jacobians_match_central_differences() {
    let model = a1();
    let mut rng = rng(11);
    let eps = 1e-6;
    for _ in 0..5 {
        let q = random_q(&model, &mut rng);
        for c in 0..model.ncontacts() {
            let jac = model::contact_jacobian(&model, &q, c);
            for i in 0..model.nv() {
                let mut e = vec![0.0; model.nv()];
                e[i] = 1.0;
                let plus = model::contact_position(&model, &axpy(&q, eps, &e), c);
                let minus = model::contact_position(&model, &axpy(&q, -eps, &e), c);
                let fd: Vec<f64> = (0..3).map(|r| (plus[r] - minus[r]) / (2.0 * eps)).collect();
                let column: Vec<f64> = (0..3).map(|r| jac[r * model.nv() + i]).collect();
                assert!(max_diff(&fd, &column) < 1e-8, "contact {c} column {i}: {column:?} vs {fd:?}");
            }
        }
    }
}

#[test]
fn contact_velocity_is_jacobian_times_v() {
    let model = a1();
    let mut rng = rng(12);
    let q = random_q(&model, &mut rng);
    let v = random_vec(model.nv(), 3.0, &mut rng);
    for c in 0..model.ncontacts() {
        let jv = mat_vec(&model::contact_jacobian(&model, &q, c), &v);
        let vel = model::contact_velocity(&model, &q, &v, c);
        assert!(max_diff(&jv, &vel) < 1e-12, "{jv:?} vs {vel:?}");
    }
}

#[test]
fn contact_acceleration_matches_differentiated_velocity() {
    let model = a1();
    let mut rng = rng(13);
    let eps = 1e-6;
    for _ in 0..5 {
        let q = random_q(&model, &mut rng);
        let v = random_vec(model.nv(), 3.0, &mut rng);
        let a = random_vec(model.nv(), 5.0, &mut rng);
        for c in 0..model.ncontacts() {
            // Jdot v = d/deps J(q + eps v) v.
            let plus = mat_vec(&model::contact_jacobian(&model, &axpy(&q, eps, &v), c), &v);
            let minus = mat_vec(&model::contact_jacobian(&model, &axpy(&q, -eps, &v), c), &v);
            let ja = mat_vec(&model::contact_jacobian(&model, &q, c), &a);
            let expected: Vec<f64> = (0..3).map(|r| ja[r] + (plus[r] - minus[r]) / (2.0 * eps)).collect();
            let acc = model::contact_acceleration(&model, &q, &v, &a, c);
            assert!(max_diff(&acc, &expected) < 1e-6, "contact {c}: {acc:?} vs {expected:?}");
        }
    }
}

#[test]
fn a_contact_bodys_rotation_is_the_chain_of_its_joints() {
    // FR foot (on the FR calf): yaw, then pitch, thigh and calf about y: R = Rz(yaw) Ry(pitch + thigh + calf).
    let model = a1();
    let mut q = vec![0.0; model.nq()];
    let (yaw, pitch, thigh, calf) = (0.4_f64, 0.1_f64, 0.8_f64, -1.5_f64);
    (q[3], q[4], q[7], q[8]) = (yaw, pitch, thigh, calf);
    let rows = model::contact_body_rotation(&model, &q, 0);
    let (cz, sz, a) = (yaw.cos(), yaw.sin(), pitch + thigh + calf);
    let (cy, sy) = (a.cos(), a.sin());
    let expected = [[cz * cy, -sz, cz * sy], [sz * cy, cz, sz * sy], [-sy, 0.0, cy]];
    for (row, want) in rows.iter().zip(&expected) {
        assert!(max_diff(row, want) < 1e-12, "{rows:?}");
    }
}

#[test]
fn body_frame_acceleration_is_the_derivative_of_the_body_frame_velocity() {
    // d/dt (R^T v) along q(t) = q + t v + t^2 a / 2 (so qdot = v + t a, qddot = a), by central
    // differences in t: FROST's contact rows use the calf's axes.
    let model = a1();
    let mut rng = rng(17);
    let eps = 1e-6;
    let body_velocity = |q: &[f64], v: &[f64], c: usize| -> [f64; 3] {
        let r = model::contact_body_rotation(&model, q, c);
        let w = model::contact_velocity(&model, q, v, c);
        std::array::from_fn(|i| (0..3).map(|k| r[k][i] * w[k]).sum())
    };
    for _ in 0..5 {
        let q = random_q(&model, &mut rng);
        let v = random_vec(model.nv(), 3.0, &mut rng);
        let a = random_vec(model.nv(), 5.0, &mut rng);
        let at = |t: f64| {
            let q_t: Vec<f64> = (0..q.len()).map(|i| q[i] + t * v[i] + 0.5 * t * t * a[i]).collect();
            let v_t: Vec<f64> = (0..v.len()).map(|i| v[i] + t * a[i]).collect();
            (q_t, v_t)
        };
        for c in 0..model.ncontacts() {
            let ((qp, vp), (qm, vm)) = (at(eps), at(-eps));
            let (plus, minus) = (body_velocity(&qp, &vp, c), body_velocity(&qm, &vm, c));
            let expected: Vec<f64> = (0..3).map(|i| (plus[i] - minus[i]) / (2.0 * eps)).collect();
            // The body velocity straight from the chain is the world one turned into the calf's axes.
            assert!(max_diff(&model::contact_body_velocity(&model, &q, &v, c), &body_velocity(&q, &v, c)) < 1e-12);
            let acc = model::contact_body_acceleration(&model, &q, &v, &a, c);
            assert!(max_diff(&acc, &expected) < 1e-6, "contact {c}: {acc:?} vs {expected:?}");
            // It is not the world acceleration in the calf's axes when the calf turns.
            let world = model::contact_acceleration(&model, &q, &v, &a, c);
            let r = model::contact_body_rotation(&model, &q, c);
            let rotated: Vec<f64> = (0..3).map(|i| (0..3).map(|k| r[k][i] * world[k]).sum()).collect();
            assert!(max_diff(&acc, &rotated) > 1e-3, "contact {c}");
        }
    }
}
