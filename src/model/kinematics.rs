//! Forward kinematics: world poses of bodies, positions, Jacobians, velocities and
//! accelerations of named frames and contact points. Generic over [`Scalar`]; each frame's
//! computation runs only along the joints from the root to its body.

use crate::ad::Scalar;

use super::spatial::{add3, const3, cross, dot3, sub3, Spatial, V3};
use super::{Joint, JointTransform, Model};

/// A body's pose in the world: the rows of the body-to-world rotation, and the origin.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Pose<T> {
    pub rows: [V3<T>; 3],
    pub pos: V3<T>,
}

impl<T: Scalar> Pose<T> {
    /// The world frame.
    pub fn world() -> Self {
        let (o, z) = (T::one(), T::zero());
        Pose { rows: [[o, z, z], [z, o, z], [z, z, o]], pos: [z, z, z] }
    }

    /// A body-frame vector in world coordinates.
    pub fn rotate(&self, v: V3<T>) -> V3<T> {
        [dot3(self.rows[0], v), dot3(self.rows[1], v), dot3(self.rows[2], v)]
    }

    /// A constant body-frame point in world coordinates.
    pub fn point(&self, p: &[f64; 3]) -> V3<T> {
        add3(self.pos, self.rotate(const3(p)))
    }

    /// The pose of a joint's child body, this being the parent's.
    pub fn child(&self, joint: &Joint, tf: &JointTransform<T>) -> Self {
        Pose { rows: self.rows.map(|r| joint.to_child(tf, r)), pos: add3(self.pos, self.rotate(tf.p)) }
    }
}

/// World poses of the bodies along `chain` (root first, each the parent of the next).
pub(crate) fn chain_poses<T: Scalar>(model: &Model, q: &[T], chain: &[usize]) -> Vec<Pose<T>> {
    let mut poses: Vec<Pose<T>> = Vec::with_capacity(chain.len());
    for &j in chain {
        let joint = &model.joints[j];
        let parent = poses.last().copied().unwrap_or_else(Pose::world);
        poses.push(parent.child(joint, &joint.transform(q[j])));
    }
    poses
}

/// World poses of all bodies, by joint index.
pub(crate) fn all_poses<T: Scalar>(model: &Model, q: &[T]) -> Vec<Pose<T>> {
    let mut poses: Vec<Pose<T>> = Vec::with_capacity(model.nq());
    for (j, joint) in model.joints.iter().enumerate() {
        let parent = joint.parent.map_or_else(Pose::world, |p| poses[p]);
        poses.push(parent.child(joint, &joint.transform(q[j])));
    }
    poses
}

/// World position of a named frame's origin (see [`Model::frame_index`]).
pub fn frame_position<T: Scalar>(model: &Model, q: &[T], frame: usize) -> [T; 3] {
    model.check_len("q", q);
    let f = &model.frames[frame];
    let poses = chain_poses(model, q, &f.chain);
    poses.last().expect("chains are non-empty").point(&f.pos)
}

/// Jacobian of a frame origin's world position with respect to `v`: 3 x nv, row-major.
pub fn frame_jacobian<T: Scalar>(model: &Model, q: &[T], frame: usize) -> Vec<T> {
    model.check_len("q", q);
    let n = model.nv();
    let f = &model.frames[frame];
    let poses = chain_poses(model, q, &f.chain);
    let point = poses.last().expect("chains are non-empty").point(&f.pos);
    let mut jac = vec![T::zero(); 3 * n];
    for (&j, pose) in f.chain.iter().zip(&poses) {
        let joint = &model.joints[j];
        let axis = pose.rotate(const3(&joint.axis.vector()));
        let column = match joint.kind {
            super::JointKind::Revolute => cross(axis, sub3(point, pose.pos)),
            super::JointKind::Prismatic => axis,
        };
        for r in 0..3 {
            jac[r * n + j] = column[r];
        }
    }
    jac
}

/// World position of contact point `contact` (index into [`Model::contact_names`]).
pub fn contact_position<T: Scalar>(model: &Model, q: &[T], contact: usize) -> [T; 3] {
    frame_position(model, q, model.contacts[contact])
}

/// The orientation of the body contact point `contact` is fixed to: the rows of its
/// body-to-world rotation (a body-frame vector `b` is `R b` in the world).
pub fn contact_body_rotation<T: Scalar>(model: &Model, q: &[T], contact: usize) -> [[T; 3]; 3] {
    model.check_len("q", q);
    let f = &model.frames[model.contacts[contact]];
    chain_poses(model, q, &f.chain).last().expect("chains are non-empty").rows
}

/// Jacobian of a contact point's world position: 3 x nv, row-major.
pub fn contact_jacobian<T: Scalar>(model: &Model, q: &[T], contact: usize) -> Vec<T> {
    frame_jacobian(model, q, model.contacts[contact])
}

/// Spatial velocity (and, with `a`, acceleration at zero gravity) of the bodies along a chain,
/// in body coordinates, together with the last body's world pose.
fn chain_motion<T: Scalar>(
    model: &Model,
    q: &[T],
    v: &[T],
    a: Option<&[T]>,
    chain: &[usize],
) -> (Pose<T>, Spatial<T>, Spatial<T>) {
    let mut pose = Pose::world();
    let mut vel = Spatial::zero();
    let mut acc = Spatial::zero();
    for &j in chain {
        let joint = &model.joints[j];
        let tf = joint.transform(q[j]);
        pose = pose.child(joint, &tf);
        let child_vel = joint.velocity(&tf, &vel, v[j]);
        if let Some(a) = a {
            acc = joint.acceleration(&tf, &acc, &child_vel, v[j], a[j]);
        }
        vel = child_vel;
    }
    (pose, vel, acc)
}

/// World velocity `J v` of contact point `contact`.
pub fn contact_velocity<T: Scalar>(model: &Model, q: &[T], v: &[T], contact: usize) -> [T; 3] {
    model.check_len("q", q);
    model.check_len("v", v);
    let f = &model.frames[model.contacts[contact]];
    let (pose, vel, _) = chain_motion(model, q, v, None, &f.chain);
    let r = const3(&f.pos);
    pose.rotate(add3(vel.lin, cross(vel.ang, r)))
}

/// Velocity of contact point `contact` in the axes of its body, `R^T v` (the body Jacobian's
/// rows, FROST's contact frame).
pub fn contact_body_velocity<T: Scalar>(model: &Model, q: &[T], v: &[T], contact: usize) -> [T; 3] {
    model.check_len("q", q);
    model.check_len("v", v);
    let f = &model.frames[model.contacts[contact]];
    let (_, vel, _) = chain_motion(model, q, v, None, &f.chain);
    add3(vel.lin, cross(vel.ang, const3(&f.pos)))
}

/// World acceleration `J a + Jdot v` of contact point `contact` (with `a = 0`: `Jdot v`).
pub fn contact_acceleration<T: Scalar>(model: &Model, q: &[T], v: &[T], a: &[T], contact: usize) -> [T; 3] {
    model.check_len("q", q);
    model.check_len("v", v);
    model.check_len("a", a);
    let f = &model.frames[model.contacts[contact]];
    let (pose, vel, acc) = chain_motion(model, q, v, Some(a), &f.chain);
    let r = const3(&f.pos);
    let point_vel = add3(vel.lin, cross(vel.ang, r));
    // Classical acceleration of the point: spatial acceleration at it plus w x (its velocity).
    let spatial_at_point = add3(acc.lin, cross(acc.ang, r));
    pose.rotate(add3(spatial_at_point, cross(vel.ang, point_vel)))
}

/// The time derivative of a contact point's velocity in the axes of its body (`d/dt (R^T v)`,
/// the rows of the body Jacobian FROST's contact constraints use): the body-frame spatial
/// acceleration at the point, `J_b a + Jdot_b v`.
pub fn contact_body_acceleration<T: Scalar>(model: &Model, q: &[T], v: &[T], a: &[T], contact: usize) -> [T; 3] {
    model.check_len("q", q);
    model.check_len("v", v);
    model.check_len("a", a);
    let f = &model.frames[model.contacts[contact]];
    let (_, _, acc) = chain_motion(model, q, v, Some(a), &f.chain);
    add3(acc.lin, cross(acc.ang, const3(&f.pos)))
}

/// World poses and body-frame spatial velocities of all bodies, by joint index.
pub(crate) fn poses_and_velocities<T: Scalar>(model: &Model, q: &[T], v: &[T]) -> (Vec<Pose<T>>, Vec<Spatial<T>>) {
    let mut poses: Vec<Pose<T>> = Vec::with_capacity(model.nq());
    let mut vel: Vec<Spatial<T>> = Vec::with_capacity(model.nq());
    for (j, joint) in model.joints.iter().enumerate() {
        let tf = joint.transform(q[j]);
        let (parent_pose, parent_vel) =
            joint.parent.map_or_else(|| (Pose::world(), Spatial::zero()), |p| (poses[p], vel[p]));
        poses.push(parent_pose.child(joint, &tf));
        vel.push(joint.velocity(&tf, &parent_vel, v[j]));
    }
    (poses, vel)
}
