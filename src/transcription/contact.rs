//! Where the feet are and how they may push: heights (touch-down guard, ground, clearance) and
//! forward positions (stance foot boxes), anchors, the landing velocity window, and friction.

use std::sync::Arc;

use super::assembler::BlockFunction;
use crate::ad::Scalar;
use crate::problem::ContactFrame;
use crate::robot::Robot;

/// The world axis of a foot height.
pub const VERTICAL: usize = 2;

/// The world axis of a foot's forward position.
pub const FORWARD: usize = 0;

/// One world coordinate of a group's feet: the height above the ground ([`VERTICAL`]) or the
/// forward position ([`FORWARD`]). Inputs `[r]`.
pub struct ContactPosition {
    /// The robot.
    pub robot: Arc<Robot>,
    /// The contact group.
    pub group: usize,
    /// The world axis (0 forward, 1 lateral, 2 up).
    pub axis: usize,
}

impl BlockFunction for ContactPosition {
    fn key(&self) -> String {
        format!("contact_position(group={}, axis={})", self.group, self.axis)
    }
    fn num_inputs(&self) -> usize {
        self.robot.dim()
    }
    fn eval<T: Scalar>(&self, x: &[T], _p: &[T], out: &mut Vec<T>) {
        out.push(self.robot.group_position(x, self.group)[self.axis]);
    }
}

/// How far a group's feet are from their anchor along the force axes (FROST's holonomic
/// constraint at a stance domain's first point, `h(q) - p`). Inputs `[r, p]`.
pub struct AnchorOffset {
    /// The robot.
    pub robot: Arc<Robot>,
    /// The contact group.
    pub group: usize,
}

impl BlockFunction for AnchorOffset {
    fn key(&self) -> String {
        format!("anchor_offset(group={})", self.group)
    }
    fn num_inputs(&self) -> usize {
        self.robot.dim() + self.robot.force_dim()
    }
    fn eval<T: Scalar>(&self, x: &[T], _p: &[T], out: &mut Vec<T>) {
        let n = self.robot.dim();
        let position = self.robot.group_position(&x[..n], self.group);
        out.extend(self.robot.force_axes.iter().enumerate().map(|(k, &a)| position[a] - x[n + k]));
    }
}

/// Velocity of a group's feet along the force axes. Inputs `[r, rdot]`.
pub struct ContactVelocity {
    /// The robot.
    pub robot: Arc<Robot>,
    /// The contact group.
    pub group: usize,
    /// The frame of the components: the world's, or the calf's (`R_calf^T v`).
    pub frame: ContactFrame,
}

impl BlockFunction for ContactVelocity {
    fn key(&self) -> String {
        format!("contact_velocity(group={}, frame={:?})", self.group, self.frame)
    }
    fn num_inputs(&self) -> usize {
        2 * self.robot.dim()
    }
    fn eval<T: Scalar>(&self, x: &[T], _p: &[T], out: &mut Vec<T>) {
        let n = self.robot.dim();
        let vel = match self.frame {
            ContactFrame::World => self.robot.group_velocity(&x[..n], &x[n..], self.group),
            ContactFrame::Calf => self.robot.group_body_velocity(&x[..n], &x[n..], self.group),
        };
        out.extend(self.robot.force_axes.iter().map(|&a| vel[a]));
    }
}

/// The friction rows and the unilateral bound on a group's world force rotated into the frame of
/// its calf (FROST's contact frame): with `b = R_calf^T f` along the force axes, `±b_t - mu b_n
/// <= 0` and `-b_n <= 0`. Inputs `[r, f]` (the configuration, then the force or impulse).
pub struct BodyFrameFriction {
    /// The robot.
    pub robot: Arc<Robot>,
    /// The contact group.
    pub group: usize,
    /// The bound on `|b_t| / b_n` (as in [`Friction`]).
    pub mu: f64,
}

impl BlockFunction for BodyFrameFriction {
    fn key(&self) -> String {
        format!("body_frame_friction(group={}, mu={})", self.group, self.mu)
    }
    fn num_inputs(&self) -> usize {
        self.robot.dim() + self.robot.force_dim()
    }
    fn eval<T: Scalar>(&self, x: &[T], _p: &[T], out: &mut Vec<T>) {
        let n = self.robot.dim();
        let rotation = self.robot.group_body_rotation(&x[..n], self.group);
        let axes = &self.robot.force_axes;
        let body: Vec<T> = axes
            .iter()
            .map(|&a| axes.iter().enumerate().fold(T::zero(), |sum, (k, &b)| sum + rotation[b][a] * x[n + k]))
            .collect();
        let normal = body[body.len() - 1];
        for &t in &body[..body.len() - 1] {
            out.push(t - normal * self.mu);
            out.push(-t - normal * self.mu);
        }
        out.push(-normal);
    }
}

/// The linearised friction cone `±f_t - mu f_n <= 0` for each tangential component; the normal
/// component is the last. Inputs `[f]` (a force or an impulse).
pub struct Friction {
    /// Number of force components.
    pub dim: usize,
    /// The bound on `|f_t| / f_n`: the friction coefficient for the cone, divided by `sqrt 2`
    /// for the pyramid (`ProblemFile::friction_bound`).
    pub mu: f64,
}

impl BlockFunction for Friction {
    fn key(&self) -> String {
        format!("friction(dim={}, mu={})", self.dim, self.mu)
    }
    fn num_inputs(&self) -> usize {
        self.dim
    }
    fn eval<T: Scalar>(&self, x: &[T], _p: &[T], out: &mut Vec<T>) {
        let normal = x[self.dim - 1] * self.mu;
        for &t in &x[..self.dim - 1] {
            out.push(t - normal);
            out.push(-t - normal);
        }
    }
}

/// The exact friction cone of a 3-D world force (or impulse) `[f_x, f_y, f_z]`:
/// `f_x^2 + f_y^2 - mu^2 f_z^2 <= 0`, with the four rows of the pyramid that circumscribes it,
/// `+-f_x - mu f_z <= 0` and `+-f_y - mu f_z <= 0` (`f_z >= 0` is the variable's bound). The
/// pyramid's rows are implied by the cone, so the set is the cone's; they keep a regular gradient
/// near the apex, where the quadratic's vanishes (measured: a cold 3-D trot at 2 m/s converges in
/// 101 iterations with them, 185 without). Inputs `[f]`.
pub struct FrictionCone {
    /// The friction coefficient.
    pub mu: f64,
}

/// Rows of [`FrictionCone`]: the cone and the circumscribed pyramid's four.
pub const FRICTION_CONE_ROWS: usize = 5;

impl BlockFunction for FrictionCone {
    fn key(&self) -> String {
        format!("friction_cone(mu={})", self.mu)
    }
    fn num_inputs(&self) -> usize {
        3
    }
    fn eval<T: Scalar>(&self, x: &[T], _p: &[T], out: &mut Vec<T>) {
        let normal = x[2] * self.mu;
        out.push(x[0] * x[0] + x[1] * x[1] - normal * normal);
        for &t in &x[..2] {
            out.push(t - normal);
            out.push(-t - normal);
        }
    }
}
