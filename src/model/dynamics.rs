//! Dynamics: inverse dynamics `M(q) a + h(q, v)` by the recursive Newton-Euler algorithm
//! (generic over [`Scalar`]), the mass matrix by the composite-rigid-body algorithm (`f64`), and
//! the mechanical energies used to check them.

use nalgebra::{DMatrix, Matrix3, Matrix6, Vector6};

use crate::ad::Scalar;

use super::kinematics::poses_and_velocities;
use super::momentum::center_of_mass;
use super::spatial::{add3, dot3, zero3, Spatial};
use super::{BodyInertia, Joint, JointKind, JointTransform, Model, BASE_TRANSLATIONS, GRAVITY};

/// Inverse dynamics with gravity [`GRAVITY`] along -z: writes `M(q) a + h(q, v)` to `out`
/// (all slices of length `nq`).
pub fn inverse_dynamics<T: Scalar>(model: &Model, q: &[T], v: &[T], a: &[T], out: &mut [T]) {
    inverse_dynamics_with_gravity(model, q, v, a, GRAVITY, out);
}

/// Inverse dynamics with gravity `gravity` (m/s^2, along -z; 0 allowed): writes
/// `M(q) a + h(q, v)` to `out`.
pub fn inverse_dynamics_with_gravity<T: Scalar>(model: &Model, q: &[T], v: &[T], a: &[T], gravity: f64, out: &mut [T]) {
    for (what, x) in [("q", q), ("v", v), ("a", a)] {
        model.check_len(what, x);
    }
    model.check_len("out", out);
    // The floating base's three translations keep the world's orientation: the frame they carry
    // sits at (x, y, z) with velocity (vx, vy, vz) and, gravity entering as an upward
    // acceleration of the world, acceleration (ax, ay, az + g). The pass starts there.
    let start_vel = Spatial { ang: zero3(), lin: [v[0], v[1], v[2]] };
    let start_acc = Spatial { ang: zero3(), lin: [a[0], a[1], a[2] + gravity] };
    let first = BASE_TRANSLATIONS;
    let mut bodies: Vec<PassState<T>> = Vec::with_capacity(model.nq() - first);
    for (j, joint) in model.joints.iter().enumerate().skip(first) {
        let tf = joint.transform(q[j]);
        let (parent_vel, parent_acc) = match joint.parent {
            Some(p) if p >= first => (bodies[p - first].vel, bodies[p - first].acc),
            _ => (start_vel, start_acc),
        };
        let vel = joint.velocity(&tf, &parent_vel, v[j]);
        let acc = joint.acceleration(&tf, &parent_acc, &vel, v[j], a[j]);
        let force = model.inertias[j].net_force(&vel, &acc);
        bodies.push(PassState { tf, vel, acc, force });
    }
    for (j, joint) in model.joints.iter().enumerate().skip(first).rev() {
        let body = &bodies[j - first];
        out[j] = joint.project(&body.force);
        let f = joint.force_to_parent(&body.tf, &body.force);
        match joint.parent {
            Some(p) if p >= first => {
                let parent = &mut bodies[p - first].force;
                parent.ang = add3(parent.ang, f.ang);
                parent.lin = add3(parent.lin, f.lin);
            }
            // The translations transmit the force unchanged; each takes its component.
            _ => out[..first].copy_from_slice(&f.lin),
        }
    }
}

/// What the Newton-Euler pass keeps per body.
struct PassState<T> {
    tf: JointTransform<T>,
    vel: Spatial<T>,
    acc: Spatial<T>,
    force: Spatial<T>,
}

/// The 6x6 motion transform (angular first) from a joint's parent frame to its child frame.
fn motion_transform(joint: &Joint, q: f64) -> Matrix6<f64> {
    let tf = joint.transform(q);
    let mut e = Matrix3::zeros();
    for k in 0..3 {
        let mut unit = [0.0; 3];
        unit[k] = 1.0;
        let column = joint.to_child(&tf, unit);
        for r in 0..3 {
            e[(r, k)] = column[r];
        }
    }
    let p = Matrix3::new(0.0, -tf.p[2], tf.p[1], tf.p[2], 0.0, -tf.p[0], -tf.p[1], tf.p[0], 0.0);
    let mut x = Matrix6::zeros();
    x.fixed_view_mut::<3, 3>(0, 0).copy_from(&e);
    x.fixed_view_mut::<3, 3>(3, 3).copy_from(&e);
    x.fixed_view_mut::<3, 3>(3, 0).copy_from(&(-e * p));
    x
}

/// The 6x6 spatial inertia (angular first) of a body about its frame origin.
fn inertia_matrix(body: &BodyInertia) -> Matrix6<f64> {
    let [xx, yy, zz, xy, xz, yz] = body.inertia_com;
    let c = body.com;
    let cx = Matrix3::new(0.0, -c[2], c[1], c[2], 0.0, -c[0], -c[1], c[0], 0.0);
    let ic = Matrix3::new(xx, xy, xz, xy, yy, yz, xz, yz, zz);
    let mut i = Matrix6::zeros();
    i.fixed_view_mut::<3, 3>(0, 0).copy_from(&(ic + cx * cx.transpose() * body.mass));
    i.fixed_view_mut::<3, 3>(0, 3).copy_from(&(cx * body.mass));
    i.fixed_view_mut::<3, 3>(3, 0).copy_from(&(cx.transpose() * body.mass));
    i.fixed_view_mut::<3, 3>(3, 3).copy_from(&(Matrix3::identity() * body.mass));
    i
}

/// A joint's motion subspace `S` (6-vector, angular first).
fn subspace(joint: &Joint) -> Vector6<f64> {
    let a = joint.axis.vector();
    match joint.kind {
        JointKind::Revolute => Vector6::new(a[0], a[1], a[2], 0.0, 0.0, 0.0),
        JointKind::Prismatic => Vector6::new(0.0, 0.0, 0.0, a[0], a[1], a[2]),
    }
}

/// The joint-space mass matrix `M(q)` (nq x nq, symmetric positive definite), by the
/// composite-rigid-body algorithm.
pub fn mass_matrix(model: &Model, q: &[f64]) -> DMatrix<f64> {
    model.check_len("q", q);
    let n = model.nq();
    let transforms: Vec<Matrix6<f64>> = model.joints.iter().zip(q).map(|(j, &qj)| motion_transform(j, qj)).collect();
    let subspaces: Vec<Vector6<f64>> = model.joints.iter().map(subspace).collect();
    let mut composite: Vec<Matrix6<f64>> = model.inertias.iter().map(inertia_matrix).collect();
    for (j, joint) in model.joints.iter().enumerate().rev() {
        if let Some(p) = joint.parent {
            let moved = transforms[j].transpose() * composite[j] * transforms[j];
            composite[p] += moved;
        }
    }
    let mut m = DMatrix::zeros(n, n);
    for i in 0..n {
        let mut f = composite[i] * subspaces[i];
        m[(i, i)] = subspaces[i].dot(&f);
        let mut j = i;
        while let Some(p) = model.joints[j].parent {
            f = transforms[j].transpose() * f;
            j = p;
            let mij = subspaces[j].dot(&f);
            m[(i, j)] = mij;
            m[(j, i)] = mij;
        }
    }
    m
}

/// Kinetic energy `1/2 sum_i v_i . I_i v_i` over the bodies (J).
pub fn kinetic_energy(model: &Model, q: &[f64], v: &[f64]) -> f64 {
    model.check_len("q", q);
    model.check_len("v", v);
    let (_, vel) = poses_and_velocities(model, q, v);
    vel.iter()
        .zip(&model.inertias)
        .map(|(vj, inertia)| {
            let h = inertia.momentum(vj);
            0.5 * (dot3(vj.ang, h.ang) + dot3(vj.lin, h.lin))
        })
        .sum()
}

/// Gravitational potential energy `m g z_com` (J).
pub fn potential_energy(model: &Model, q: &[f64]) -> f64 {
    model.total_mass() * GRAVITY * center_of_mass(model, q)[2]
}
