//! Centre of mass and momenta: the whole-body centre of mass, linear momentum, angular momentum
//! about the centre of mass (world frame), and its split over groups of bodies.

use crate::ad::Scalar;

use super::kinematics::{all_poses, poses_and_velocities, Pose};
use super::spatial::{add3, const3, cross, scale_const3, sub3, zero3, Spatial, V3};
use super::Model;

/// World position of the whole-body centre of mass.
pub fn center_of_mass<T: Scalar>(model: &Model, q: &[T]) -> [T; 3] {
    model.check_len("q", q);
    com_of_poses(model, &all_poses(model, q))
}

/// Each body's momentum in world coordinates: (angular momentum about the world origin,
/// linear momentum), by joint index; massless bodies give zeros.
fn body_momenta<T: Scalar>(model: &Model, poses: &[Pose<T>], vel: &[Spatial<T>]) -> Vec<(V3<T>, V3<T>)> {
    poses
        .iter()
        .zip(vel)
        .zip(&model.inertias)
        .map(|((pose, v), inertia)| {
            if inertia.massless {
                return (zero3(), zero3());
            }
            let h = inertia.momentum(v);
            let lin = pose.rotate(h.lin);
            (add3(pose.rotate(h.ang), cross(pose.pos, lin)), lin)
        })
        .collect()
}

/// The centre of mass of the poses' configuration.
fn com_of_poses<T: Scalar>(model: &Model, poses: &[Pose<T>]) -> V3<T> {
    let mut weighted = zero3();
    for (pose, inertia) in poses.iter().zip(&model.inertias) {
        if !inertia.massless {
            weighted =
                add3(weighted, add3(pose.rotate(const3(&inertia.mass_com)), scale_const3(pose.pos, inertia.mass)));
        }
    }
    scale_const3(weighted, 1.0 / model.total_mass())
}

/// Whole-body linear momentum in the world frame (kg m/s).
pub fn linear_momentum<T: Scalar>(model: &Model, q: &[T], v: &[T]) -> [T; 3] {
    model.check_len("q", q);
    model.check_len("v", v);
    let (poses, vel) = poses_and_velocities(model, q, v);
    body_momenta(model, &poses, &vel).into_iter().fold(zero3(), |acc, (_, lin)| add3(acc, lin))
}

/// Whole-body angular momentum about the centre of mass, world frame (kg m^2/s).
pub fn angular_momentum_about_com<T: Scalar>(model: &Model, q: &[T], v: &[T]) -> [T; 3] {
    model.check_len("q", q);
    model.check_len("v", v);
    let (poses, vel) = poses_and_velocities(model, q, v);
    let com = com_of_poses(model, &poses);
    let (ang, lin) = body_momenta(model, &poses, &vel)
        .into_iter()
        .fold((zero3(), zero3()), |(a, l), (ai, li)| (add3(a, ai), add3(l, li)));
    sub3(ang, cross(com, lin))
}

/// Angular momentum of each group of bodies (indices as in [`Model::body_names`]) about the
/// whole-body centre of mass, world frame. Groups that partition the bodies sum to
/// [`angular_momentum_about_com`]. Panics on a body index out of range.
pub fn angular_momentum_by_group(model: &Model, q: &[f64], v: &[f64], groups: &[Vec<usize>]) -> Vec<[f64; 3]> {
    model.check_len("q", q);
    model.check_len("v", v);
    let (poses, vel) = poses_and_velocities(model, q, v);
    let com = com_of_poses(model, &poses);
    let momenta = body_momenta(model, &poses, &vel);
    let nbodies = model.body_names().len();
    groups
        .iter()
        .map(|group| {
            group.iter().fold([0.0; 3], |acc, &b| {
                assert!(b < nbodies, "body index {b} out of range: the model has {nbodies} bodies");
                let (ang, lin) = momenta[Model::joint_of_body(b)];
                add3(acc, sub3(ang, cross(com, lin)))
            })
        })
        .collect()
}
