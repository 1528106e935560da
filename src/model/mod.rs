//! Rigid-body model of a floating-base robot loaded from URDF, and its kinematics and dynamics.
//!
//! A [`Model`] is constant data: the kinematic tree after merging fixed joints, per-body inertias,
//! named frames (one per URDF link), joint limits and the contact frames. The algorithms are free
//! functions over `(model, q, v, a)`, generic over [`Scalar`] and free of value-dependent
//! branches, so that they can be recorded once on a tape and replayed.
//!
//! Coordinates (see FORMULATION.md): `q = [x, y, z, yaw, pitch, roll, actuated joints...]`, the
//! base pose being the root link's frame with orientation `Rz(yaw) Ry(pitch) Rx(roll)`, and
//! `v = dq/dt` (Euler-angle rates). Internally the floating base is a chain of three prismatic
//! and three revolute massless joints, so a single recursive algorithm covers the whole robot.
//! As with any Euler angles, `M(q)` is singular at pitch = +-pi/2.
//! This module does not own derivatives (see `derivatives`) or anything about gaits.

pub mod changes;
pub mod derivatives;
mod dynamics;
mod kinematics;
mod momentum;
mod spatial;
mod urdf;

pub use changes::{Inertia, ModelChange, Payload};
pub use dynamics::{inverse_dynamics, inverse_dynamics_with_gravity, kinetic_energy, mass_matrix, potential_energy};
pub use kinematics::{
    contact_acceleration, contact_body_acceleration, contact_body_rotation, contact_body_velocity, contact_jacobian,
    contact_position, contact_velocity, frame_jacobian, frame_position,
};
pub use momentum::{angular_momentum_about_com, angular_momentum_by_group, center_of_mass, linear_momentum};
pub use urdf::{ModelError, UrdfReading};

use std::collections::HashMap;

use crate::ad::Scalar;
use spatial::{add_const3, const3, Axis, ConstRotation, Spatial, V3};

/// Gravitational acceleration (m/s^2), along -z.
pub const GRAVITY: f64 = 9.81;

/// Number of floating-base coordinates (x, y, z, yaw, pitch, roll).
pub const BASE_DOF: usize = 6;

/// The first joints of every model: prismatic along the world's x, y, z, at the origin, massless.
pub(crate) const BASE_TRANSLATIONS: usize = 3;

/// Limits of one actuated joint, as written in the URDF. A continuous joint has infinite
/// position limits; a missing velocity or effort limit (continuous joints only) is infinite.
#[derive(Clone, Debug, PartialEq)]
pub struct JointLimits {
    /// Lower position limit (rad or m).
    pub lower: f64,
    /// Upper position limit (rad or m).
    pub upper: f64,
    /// Velocity limit (rad/s or m/s).
    pub velocity: f64,
    /// Effort limit (N m or N).
    pub effort: f64,
}

/// How a joint moves its child relative to its parent.
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum JointKind {
    Revolute,
    Prismatic,
}

/// One degree of freedom of the tree: the joint and the body it carries (same index).
#[derive(Clone, Debug)]
pub(crate) struct Joint {
    /// Index of the parent joint (body), `None` for the first floating-base joint.
    pub parent: Option<usize>,
    pub kind: JointKind,
    /// Axis in the joint (and child body) frame.
    pub axis: Axis,
    /// Orientation of the joint frame in the parent body frame.
    pub origin_rot: ConstRotation,
    /// Position of the joint frame origin in the parent body frame.
    pub origin_pos: [f64; 3],
}

/// A joint's transform at one configuration: `cos` and `sin` of the angle (revolute) and the
/// child origin in parent coordinates.
#[derive(Clone, Copy, Debug)]
pub(crate) struct JointTransform<T> {
    c: T,
    s: T,
    pub p: V3<T>,
}

impl Joint {
    /// The transform at joint coordinate `q`.
    #[inline]
    pub fn transform<T: Scalar>(&self, q: T) -> JointTransform<T> {
        match self.kind {
            JointKind::Revolute => {
                let (s, c) = q.sin_cos();
                JointTransform { c, s, p: const3(&self.origin_pos) }
            }
            JointKind::Prismatic => JointTransform {
                c: T::one(),
                s: T::zero(),
                p: add_const3(self.origin_rot.apply(self.axis.scaled(q)), &self.origin_pos),
            },
        }
    }

    /// A child-frame vector in parent coordinates.
    #[inline]
    pub fn to_parent<T: Scalar>(&self, tf: &JointTransform<T>, v: V3<T>) -> V3<T> {
        let u = match self.kind {
            JointKind::Revolute => self.axis.rotate(tf.c, tf.s, v),
            JointKind::Prismatic => v,
        };
        self.origin_rot.apply(u)
    }

    /// A parent-frame vector in child coordinates.
    #[inline]
    pub fn to_child<T: Scalar>(&self, tf: &JointTransform<T>, v: V3<T>) -> V3<T> {
        let u = self.origin_rot.apply_inv(v);
        match self.kind {
            JointKind::Revolute => self.axis.rotate_inv(tf.c, tf.s, u),
            JointKind::Prismatic => u,
        }
    }

    /// A parent-frame spatial motion expressed at the child frame.
    #[inline]
    pub fn motion_to_child<T: Scalar>(&self, tf: &JointTransform<T>, m: &Spatial<T>) -> Spatial<T> {
        let lin_at_child = spatial::add3(m.lin, spatial::cross(m.ang, tf.p));
        Spatial { ang: self.to_child(tf, m.ang), lin: self.to_child(tf, lin_at_child) }
    }

    /// A child-frame spatial force expressed at the parent frame.
    #[inline]
    pub fn force_to_parent<T: Scalar>(&self, tf: &JointTransform<T>, f: &Spatial<T>) -> Spatial<T> {
        let lin = self.to_parent(tf, f.lin);
        let ang = spatial::add3(self.to_parent(tf, f.ang), spatial::cross(tf.p, lin));
        Spatial { ang, lin }
    }

    /// Child velocity from the parent's (child coordinates): `X v_parent + S qd`.
    #[inline]
    pub fn velocity<T: Scalar>(&self, tf: &JointTransform<T>, parent: &Spatial<T>, qd: T) -> Spatial<T> {
        let mut m = self.motion_to_child(tf, parent);
        self.add_subspace(&mut m, qd);
        m
    }

    /// Child spatial acceleration: `X a_parent + S qdd + v x (S qd)`, `v` the child velocity.
    #[inline]
    pub fn acceleration<T: Scalar>(
        &self,
        tf: &JointTransform<T>,
        parent: &Spatial<T>,
        vel: &Spatial<T>,
        qd: T,
        qdd: T,
    ) -> Spatial<T> {
        let mut m = self.motion_to_child(tf, parent);
        self.add_subspace(&mut m, qdd);
        match self.kind {
            JointKind::Revolute => {
                m.ang = spatial::add3(m.ang, self.axis.cross_from_left(vel.ang, qd));
                m.lin = spatial::add3(m.lin, self.axis.cross_from_left(vel.lin, qd));
            }
            JointKind::Prismatic => {
                m.lin = spatial::add3(m.lin, self.axis.cross_from_left(vel.ang, qd));
            }
        }
        m
    }

    /// `m += S s`.
    #[inline]
    fn add_subspace<T: Scalar>(&self, m: &mut Spatial<T>, s: T) {
        match self.kind {
            JointKind::Revolute => m.ang = self.axis.add_scaled(m.ang, s),
            JointKind::Prismatic => m.lin = self.axis.add_scaled(m.lin, s),
        }
    }

    /// `S^T f`: the generalized force of a spatial force on the child.
    #[inline]
    pub fn project<T: Scalar>(&self, f: &Spatial<T>) -> T {
        match self.kind {
            JointKind::Revolute => self.axis.dot(f.ang),
            JointKind::Prismatic => self.axis.dot(f.lin),
        }
    }
}

/// Inertia of one body (all merged links), in the body frame.
#[derive(Clone, Debug)]
pub(crate) struct BodyInertia {
    pub mass: f64,
    /// Centre of mass.
    pub com: [f64; 3],
    /// `mass * com`.
    pub mass_com: [f64; 3],
    /// Rotational inertia about the centre of mass: `[xx, yy, zz, xy, xz, yz]`.
    pub inertia_com: [f64; 6],
    /// No mass and no rotational inertia (the floating-base chain's intermediate bodies).
    pub massless: bool,
}

impl BodyInertia {
    /// The inertia of a massless body.
    pub fn massless() -> Self {
        BodyInertia { mass: 0.0, com: [0.0; 3], mass_com: [0.0; 3], inertia_com: [0.0; 6], massless: true }
    }

    /// Spatial momentum `I v` (moment about the body origin, linear momentum).
    #[inline]
    pub fn momentum<T: Scalar>(&self, v: &Spatial<T>) -> Spatial<T> {
        let lin = spatial::add3(spatial::scale_const3(v.lin, self.mass), spatial::cross_const(v.ang, &self.mass_com));
        let [xx, yy, zz, xy, xz, yz] = self.inertia_com;
        let w = v.ang;
        let iw =
            [w[0] * xx + w[1] * xy + w[2] * xz, w[0] * xy + w[1] * yy + w[2] * yz, w[0] * xz + w[1] * yz + w[2] * zz];
        Spatial { ang: spatial::add3(iw, spatial::const_cross(&self.com, lin)), lin }
    }

    /// Net spatial force `I a + v x* (I v)` that gives the body acceleration `a` at velocity `v`.
    #[inline]
    pub fn net_force<T: Scalar>(&self, v: &Spatial<T>, a: &Spatial<T>) -> Spatial<T> {
        if self.massless {
            return Spatial::zero();
        }
        let ia = self.momentum(a);
        let iv = self.momentum(v);
        let ang = spatial::add3(ia.ang, spatial::add3(spatial::cross(v.ang, iv.ang), spatial::cross(v.lin, iv.lin)));
        let lin = spatial::add3(ia.lin, spatial::cross(v.ang, iv.lin));
        Spatial { ang, lin }
    }
}

/// A named frame rigidly attached to a body (one per URDF link).
#[derive(Clone, Debug)]
pub(crate) struct Frame {
    pub name: String,
    /// Internal body (joint) index.
    pub body: usize,
    /// Origin in the body frame.
    pub pos: [f64; 3],
    /// Joints from the first floating-base joint to `body`, root first.
    pub chain: Vec<usize>,
}

/// A floating-base rigid-body model (constant data; algorithms are the functions of this module).
#[derive(Clone, Debug)]
pub struct Model {
    /// One per coordinate, in coordinate order (parents before children).
    pub(crate) joints: Vec<Joint>,
    /// Inertia of the body carried by each joint.
    pub(crate) inertias: Vec<BodyInertia>,
    /// One per URDF link.
    pub(crate) frames: Vec<Frame>,
    frame_by_name: HashMap<String, usize>,
    /// Frame indices of the contact points.
    pub(crate) contacts: Vec<usize>,
    contact_names: Vec<String>,
    /// Link that names each physical body (root first, then one per actuated joint).
    body_names: Vec<String>,
    actuated_joint_names: Vec<String>,
    limits: Vec<JointLimits>,
    total_mass: f64,
}

impl Model {
    /// Number of coordinates `nq` (= `nv` = 6 + number of actuated joints).
    pub fn nq(&self) -> usize {
        self.joints.len()
    }

    /// Number of velocity coordinates (equal to [`Model::nq`]).
    pub fn nv(&self) -> usize {
        self.joints.len()
    }

    /// Names of the actuated (non-fixed) joints, in coordinate order (URDF order).
    pub fn actuated_joint_names(&self) -> &[String] {
        &self.actuated_joint_names
    }

    /// Limits of each actuated joint, in coordinate order.
    pub fn joint_limits(&self) -> &[JointLimits] {
        &self.limits
    }

    /// Total mass (kg).
    pub fn total_mass(&self) -> f64 {
        self.total_mass
    }

    /// Gravitational acceleration (m/s^2) used by [`inverse_dynamics`].
    pub fn gravity(&self) -> f64 {
        GRAVITY
    }

    /// Names of the contact frames, in the order given to the constructor.
    pub fn contact_names(&self) -> &[String] {
        &self.contact_names
    }

    /// Number of contact frames.
    pub fn ncontacts(&self) -> usize {
        self.contacts.len()
    }

    /// The moving bodies, each named by its URDF link: the root (floating base) first, then the
    /// child of each actuated joint in coordinate order.
    pub fn body_names(&self) -> &[String] {
        &self.body_names
    }

    /// Mass of each body of [`Model::body_names`] (its merged links together), kg.
    pub fn body_masses(&self) -> Vec<f64> {
        self.inertias[BASE_DOF - 1..].iter().map(|i| i.mass).collect()
    }

    /// The body that carries a link (also a link merged into a body by a fixed joint).
    pub fn body_index(&self, link_name: &str) -> Option<usize> {
        self.frame_index(link_name).map(|f| self.frames[f].body + 1 - BASE_DOF)
    }

    /// Index of a named frame (every URDF link is a frame), for [`frame_position`].
    pub fn frame_index(&self, name: &str) -> Option<usize> {
        self.frame_by_name.get(name).copied()
    }

    /// Names of all frames, by frame index.
    pub fn frame_names(&self) -> Vec<&str> {
        self.frames.iter().map(|f| f.name.as_str()).collect()
    }

    /// This model with `frames` (names of URDF links) as its contact points, in that order.
    pub fn with_contacts(&self, frames: &[&str]) -> Result<Model, ModelError> {
        let contacts = frames
            .iter()
            .map(|&name| {
                self.frame_index(name).ok_or_else(|| ModelError::UnknownContactFrame {
                    file: "(parsed model)".into(),
                    frame: name.to_string(),
                })
            })
            .collect::<Result<Vec<_>, _>>()?;
        let contact_names = frames.iter().map(|s| s.to_string()).collect();
        Ok(Model { contacts, contact_names, ..self.clone() })
    }

    /// Internal joint index of a physical body.
    pub(crate) fn joint_of_body(body: usize) -> usize {
        body + BASE_DOF - 1
    }

    /// Checks the lengths of coordinate slices (a programming error, not bad input).
    pub(crate) fn check_len<T>(&self, what: &str, x: &[T]) {
        assert_eq!(x.len(), self.nq(), "{what} has length {}, the model has {} coordinates", x.len(), self.nq());
    }
}
