//! The equations of motion and the stance feet's acceleration constraint, at every point.

use std::sync::Arc;

use super::assembler::BlockFunction;
use crate::ad::Scalar;
use crate::problem::ContactFrame;
use crate::robot::Robot;

/// `G^T (M a + h) - G^T S tau - sum_g G^T J_g^T f_g = 0`.
/// Inputs `[r, rdot, rddot, tau, f_g for g in stance]`.
pub struct Dynamics {
    /// The robot.
    pub robot: Arc<Robot>,
    /// Contact groups in stance, ascending.
    pub stance: Vec<usize>,
}

impl BlockFunction for Dynamics {
    fn key(&self) -> String {
        format!("dynamics(stance={:?})", self.stance)
    }
    fn num_inputs(&self) -> usize {
        3 * self.robot.dim() + self.robot.num_joints() + self.stance.len() * self.robot.force_dim()
    }
    fn eval<T: Scalar>(&self, x: &[T], _p: &[T], out: &mut Vec<T>) {
        let n = self.robot.dim();
        let m = self.robot.num_joints();
        let (r, rd, rdd) = (&x[..n], &x[n..2 * n], &x[2 * n..3 * n]);
        let tau = &x[3 * n..3 * n + m];
        let forces = &x[3 * n + m..];
        out.extend(self.robot.dynamics_residual(r, rd, rdd, tau, &self.stance, forces));
    }
}

/// The torques that hold the joints the coordinate map fixes (the hips of a sagittal problem),
/// from their rows of the full equations of motion. Inputs `[r, rdot, rddot, f_g for g in
/// stance]`.
pub struct HeldJointTorque {
    /// The robot.
    pub robot: Arc<Robot>,
    /// Contact groups in stance, ascending.
    pub stance: Vec<usize>,
}

impl BlockFunction for HeldJointTorque {
    fn key(&self) -> String {
        format!("held_joint_torque(stance={:?})", self.stance)
    }
    fn num_inputs(&self) -> usize {
        3 * self.robot.dim() + self.stance.len() * self.robot.force_dim()
    }
    fn eval<T: Scalar>(&self, x: &[T], _p: &[T], out: &mut Vec<T>) {
        let n = self.robot.dim();
        let (r, rd, rdd) = (&x[..n], &x[n..2 * n], &x[2 * n..3 * n]);
        out.extend(self.robot.held_joint_torques(r, rd, rdd, &self.stance, &x[3 * n..]));
    }
}

/// A stance group's feet do not accelerate: `J a + Jdot v = 0` along the force axes.
/// Inputs `[r, rdot, rddot]`.
pub struct ContactAcceleration {
    /// The robot.
    pub robot: Arc<Robot>,
    /// The contact group.
    pub group: usize,
}

impl BlockFunction for ContactAcceleration {
    fn key(&self) -> String {
        format!("contact_acceleration(group={})", self.group)
    }
    fn num_inputs(&self) -> usize {
        3 * self.robot.dim()
    }
    fn eval<T: Scalar>(&self, x: &[T], _p: &[T], out: &mut Vec<T>) {
        let n = self.robot.dim();
        let acc = self.robot.group_acceleration(&x[..n], &x[n..2 * n], &x[2 * n..3 * n], self.group);
        out.extend(self.robot.force_axes.iter().map(|&a| acc[a]));
    }
}

/// FROST's holonomic row of an anchored stance group at one point, with its stabilising gains:
/// `d/dt (R^T v) + k_d R^T v + k_p (x - p)` along the force axes, the feet's velocity `v` in the
/// axes of `frame` (the calf's: FROST's body Jacobian), their position `x` and anchor `p` in the
/// world's. Inputs `[r, rdot, rddot, p]`.
pub struct AnchoredContactDynamics {
    /// The robot.
    pub robot: Arc<Robot>,
    /// The contact group.
    pub group: usize,
    /// The axes of the velocity and acceleration.
    pub frame: ContactFrame,
    /// The gains `[k_p, k_d]`.
    pub gains: [f64; 2],
}

impl BlockFunction for AnchoredContactDynamics {
    fn key(&self) -> String {
        format!("anchored_contact_dynamics(group={}, frame={:?}, gains={:?})", self.group, self.frame, self.gains)
    }
    fn num_inputs(&self) -> usize {
        3 * self.robot.dim() + self.robot.force_dim()
    }
    fn eval<T: Scalar>(&self, x: &[T], _p: &[T], out: &mut Vec<T>) {
        let robot = &self.robot;
        let n = robot.dim();
        let (r, rd, rdd, anchor) = (&x[..n], &x[n..2 * n], &x[2 * n..3 * n], &x[3 * n..]);
        let (vel, acc) = match self.frame {
            ContactFrame::World => {
                (robot.group_velocity(r, rd, self.group), robot.group_acceleration(r, rd, rdd, self.group))
            }
            ContactFrame::Calf => {
                (robot.group_body_velocity(r, rd, self.group), robot.group_body_acceleration(r, rd, rdd, self.group))
            }
        };
        let position = robot.group_position(r, self.group);
        for (k, &a) in robot.force_axes.iter().enumerate() {
            out.push(acc[a] + vel[a] * self.gains[1] + (position[a] - anchor[k]) * self.gains[0]);
        }
    }
}
