//! The robot as a problem sees it: the full model, the coordinate map into it, and the contact
//! groups: leg pairs whose feet act as one point with one force (sagittal), or single feet
//! (full coordinates).
//!
//! Every quantity here is evaluated in the full model and expressed in the problem's reduced
//! coordinates; it is generic over the scalar type so that the transcription can record it.

use std::sync::Arc;

use crate::ad::Scalar;
use crate::coords::{CoordinateError, CoordinateMap, JointKind};
use crate::gait::ContactGroup;
use crate::model::{self, Model};

/// Why a model cannot be a problem's robot.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum RobotError {
    /// The model's contact frames are not those of the groups (see [`Model::with_contacts`]).
    #[error("the model's contacts are not the contact groups' frames, in group order")]
    ContactsOutOfOrder,
    /// A leg is not the mirror image of the leg its foot's mirror stands on.
    #[error("the legs of contact groups {0} and {1} (by index) are not mirror images of each other")]
    NotMirrorImages(usize, usize),
    /// A full robot's contact group is not one foot.
    #[error("contact group `{0}` must be one foot in full coordinates")]
    NotOneFoot(String),
    /// The model's joints do not fit the coordinates.
    #[error(transparent)]
    Coordinates(#[from] CoordinateError),
}

/// The model, its coordinate map and its contact groups.
#[derive(Clone, Debug)]
pub struct Robot {
    /// The full rigid-body model.
    pub model: Arc<Model>,
    /// Problem coordinates to full coordinates.
    pub map: CoordinateMap,
    /// For each contact group, the indices of its feet among the model's contacts.
    pub groups: Vec<Vec<usize>>,
    /// World axes along which a group's force acts (x and z for sagittal problems, x, y and z
    /// for full ones).
    pub force_axes: Vec<usize>,
    /// The mirror image of the problem coordinates, for a gait with mirror symmetry
    /// ([`Robot::with_mirror`]).
    pub mirror: Option<Mirror>,
}

/// A signed permutation of the problem coordinates, its own inverse: the mirror image of `r` is
/// `m[c] = sign[c] * r[source[c]]` (left and right legs swapped; y, yaw, roll and the joints
/// whose axis lies in the mirror plane, the hips, change sign).
#[derive(Clone, Debug, PartialEq)]
pub struct Mirror {
    /// The coordinate each mirrored coordinate copies.
    pub source: Vec<usize>,
    /// Its sign, +-1.
    pub sign: Vec<f64>,
}

impl Mirror {
    /// The mirror image of coordinates (or velocities) `r`.
    pub fn apply(&self, r: &[f64]) -> Vec<f64> {
        self.source.iter().zip(&self.sign).map(|(&c, &s)| s * r[c]).collect()
    }
}

/// Thigh angle of [`Robot::crouch`], rad.
pub const CROUCH_THIGH: f64 = 0.8;
/// Calf angle of [`Robot::crouch`], rad.
pub const CROUCH_CALF: f64 = -1.6;

/// Joint angle by which [`Robot::with_mirror`] moves one joint to read its mirror's sign, rad.
const MIRROR_PROBE: f64 = 0.3;
/// How closely a mirrored foot must meet the mirror image, m.
const MIRROR_TOLERANCE: f64 = 1e-6;

/// The model's contacts must be every group's frames, in group order.
fn check_contact_order(model: &Model, groups: &[ContactGroup]) -> Result<(), RobotError> {
    let frames = groups.iter().flat_map(|g| g.frames.iter());
    if frames.eq(model.contact_names().iter()) {
        Ok(())
    } else {
        Err(RobotError::ContactsOutOfOrder)
    }
}

impl Robot {
    /// Builds the sagittal robot of a model whose contacts are every group's frames, in group
    /// order (`Problem::contact_model`, or [`Model::with_contacts`] of any parsed model).
    pub fn sagittal(model: Model, groups: &[ContactGroup]) -> Result<Robot, RobotError> {
        check_contact_order(&model, groups)?;
        let pairs: Vec<(&str, &[String])> = groups.iter().map(|g| (g.name.as_str(), g.legs.as_slice())).collect();
        let map = CoordinateMap::sagittal(&model, &pairs)?;
        let mut next = 0;
        let groups = groups
            .iter()
            .map(|g| {
                let idx: Vec<usize> = (next..next + g.frames.len()).collect();
                next += g.frames.len();
                idx
            })
            .collect();
        Ok(Robot { model: Arc::new(model), map, groups, force_axes: vec![0, 2], mirror: None })
    }

    /// Builds the full (3-D) robot: every coordinate of the model, one foot per contact group
    /// with a world force along x, y and z, the model's contacts every group's frame in order.
    pub fn full(model: Model, groups: &[ContactGroup]) -> Result<Robot, RobotError> {
        check_contact_order(&model, groups)?;
        if let Some(g) = groups.iter().find(|g| g.frames.len() != 1) {
            return Err(RobotError::NotOneFoot(g.name.clone()));
        }
        let legs: Vec<&[String]> = groups.iter().map(|g| g.legs.as_slice()).collect();
        let map = CoordinateMap::full(&model, &legs)?;
        let groups = (0..groups.len()).map(|g| vec![g]).collect();
        Ok(Robot { model: Arc::new(model), map, groups, force_axes: vec![0, 1, 2], mirror: None })
    }

    /// The robot with the mirror image of a full robot's coordinates whose contact groups swap
    /// as `groups[g]`: base x, z and pitch kept, y, yaw and roll negated; each joint becomes the
    /// joint of its kind in the mirrored foot's leg, with the sign under which the mirrored foot
    /// moves as the mirror image of the foot (read off the model at a crouched stance, so the
    /// joint axes' conventions of the URDF do not matter).
    pub fn with_mirror(mut self, groups: &[usize]) -> Result<Robot, RobotError> {
        let n = self.dim();
        let joints = self.map.joints().to_vec();
        let mut source: Vec<usize> = (0..n).collect();
        let mut sign = vec![1.0; n];
        for name in ["y", "yaw", "roll"] {
            if let Some(c) = self.map.index_of(name) {
                sign[c] = -1.0;
            }
        }
        let crouch = self.crouch();
        let reflect = |p: [f64; 3]| [p[0], -p[1], p[2]];
        let gap = |a: [f64; 3], b: [f64; 3]| (0..3).map(|k| (a[k] - b[k]).abs()).fold(0.0, f64::max);
        for joint in &joints {
            let (g, h) = (joint.group, groups[joint.group]);
            let partner = joints
                .iter()
                .find(|k| k.group == h && k.kind == joint.kind)
                .ok_or(RobotError::NotMirrorImages(g, h))?;
            let foot = |r: &[f64], group: usize| self.group_position(r, group);
            if gap(reflect(foot(&crouch, g)), foot(&crouch, h)) > MIRROR_TOLERANCE {
                return Err(RobotError::NotMirrorImages(g, h));
            }
            let mut moved = crouch.clone();
            moved[joint.coord] += MIRROR_PROBE;
            let target = reflect(foot(&moved, g));
            let mut best = (f64::INFINITY, 1.0);
            for s in [1.0, -1.0] {
                let mut mirrored = crouch.clone();
                mirrored[partner.coord] += s * MIRROR_PROBE;
                let miss = gap(target, foot(&mirrored, h));
                if miss < best.0 {
                    best = (miss, s);
                }
            }
            if best.0 > MIRROR_TOLERANCE {
                return Err(RobotError::NotMirrorImages(g, h));
            }
            source[joint.coord] = partner.coord;
            sign[joint.coord] = best.1;
        }
        self.mirror = Some(Mirror { source, sign });
        Ok(self)
    }

    /// A crouched stance in problem coordinates, the trunk at the origin: thighs at
    /// [`CROUCH_THIGH`], calves at [`CROUCH_CALF`], every other coordinate 0. Where the geometry
    /// is read (which joints close a loop, a leg's mirror signs), away from the straight leg's
    /// singularity.
    pub fn crouch(&self) -> Vec<f64> {
        let mut r = vec![0.0; self.dim()];
        for j in self.map.joints() {
            r[j.coord] = match j.kind {
                JointKind::Thigh => CROUCH_THIGH,
                JointKind::Calf => CROUCH_CALF,
                JointKind::Hip | JointKind::Other => 0.0,
            };
        }
        r
    }

    /// Number of problem coordinates.
    pub fn dim(&self) -> usize {
        self.map.dim()
    }

    /// Number of torque variables.
    pub fn num_joints(&self) -> usize {
        self.map.joints().len()
    }

    /// Number of force components of one group.
    pub fn force_dim(&self) -> usize {
        self.force_axes.len()
    }

    fn mean<T: Scalar>(&self, group: usize, each: impl Fn(usize) -> [T; 3]) -> [T; 3] {
        let feet = &self.groups[group];
        let mut sum = [T::zero(); 3];
        for &c in feet {
            let p = each(c);
            for k in 0..3 {
                sum[k] += p[k];
            }
        }
        let w = 1.0 / feet.len() as f64;
        [sum[0] * w, sum[1] * w, sum[2] * w]
    }

    /// Mean position of the group's feet.
    pub fn group_position<T: Scalar>(&self, r: &[T], group: usize) -> [T; 3] {
        let q = self.map.position(r);
        self.mean(group, |c| model::contact_position(&self.model, &q, c))
    }

    /// The world rotation of the body that carries the group's first foot (the calf: the feet
    /// are fixed to it), rows `R[i][j]` with `world = R body`. A sagittal pair's feet share it.
    pub fn group_body_rotation<T: Scalar>(&self, r: &[T], group: usize) -> [[T; 3]; 3] {
        let q = self.map.position(r);
        model::contact_body_rotation(&self.model, &q, self.groups[group][0])
    }

    /// The Jacobian of the mean position of the group's feet along the force axes with respect
    /// to the problem coordinates at `r`, one row per axis.
    pub fn group_jacobian(&self, r: &[f64], group: usize) -> Vec<Vec<f64>> {
        let q = self.map.position(r);
        let nq = self.model.nq();
        let w = 1.0 / self.groups[group].len() as f64;
        let mut rows = vec![vec![0.0; nq]; self.force_axes.len()];
        for &c in &self.groups[group] {
            let jac = model::contact_jacobian(&self.model, &q, c);
            for (row, &axis) in rows.iter_mut().zip(&self.force_axes) {
                for (i, entry) in row.iter_mut().enumerate() {
                    *entry += w * jac[axis * nq + i];
                }
            }
        }
        rows.iter().map(|row| self.map.project(row)).collect()
    }

    /// Mean velocity of the group's feet.
    pub fn group_velocity<T: Scalar>(&self, r: &[T], rd: &[T], group: usize) -> [T; 3] {
        let (q, v) = (self.map.position(r), self.map.velocity(rd));
        self.mean(group, |c| model::contact_velocity(&self.model, &q, &v, c))
    }

    /// Mean acceleration of the group's feet, `J a + Jdot v`.
    pub fn group_acceleration<T: Scalar>(&self, r: &[T], rd: &[T], rdd: &[T], group: usize) -> [T; 3] {
        let (q, v, a) = (self.map.position(r), self.map.velocity(rd), self.map.velocity(rdd));
        self.mean(group, |c| model::contact_acceleration(&self.model, &q, &v, &a, c))
    }

    /// Mean velocity of the group's feet in the axes of the calf of its first foot, `R_calf^T v`
    /// (a sagittal pair's calves share their rotation).
    pub fn group_body_velocity<T: Scalar>(&self, r: &[T], rd: &[T], group: usize) -> [T; 3] {
        let world = self.group_velocity(r, rd, group);
        let rotation = self.group_body_rotation(r, group);
        std::array::from_fn(|a| (0..3).fold(T::zero(), |sum, b| sum + rotation[b][a] * world[b]))
    }

    /// Mean over the group's feet of `d/dt (R_calf^T v)`, each foot's velocity in its calf's axes
    /// differentiated in them ([`model::contact_body_acceleration`]).
    pub fn group_body_acceleration<T: Scalar>(&self, r: &[T], rd: &[T], rdd: &[T], group: usize) -> [T; 3] {
        let (q, v, a) = (self.map.position(r), self.map.velocity(rd), self.map.velocity(rdd));
        self.mean(group, |c| model::contact_body_acceleration(&self.model, &q, &v, &a, c))
    }

    /// Adds to `full` the full generalized force of a group force `f` (components along
    /// `force_axes`) shared equally by the group's feet, times `sign`: `sign J_mean^T f`.
    fn add_group_force<T: Scalar>(&self, q: &[T], group: usize, f: &[T], sign: f64, full: &mut [T]) {
        let nq = self.model.nq();
        let w = sign / self.groups[group].len() as f64;
        for &c in &self.groups[group] {
            let jac = model::contact_jacobian(&self.model, q, c);
            for (k, &axis) in self.force_axes.iter().enumerate() {
                let fk = f[k] * w;
                for i in 0..nq {
                    full[i] += jac[axis * nq + i] * fk;
                }
            }
        }
    }

    /// The reduced generalized force of a group force `f` (components along `force_axes`)
    /// shared equally by the group's feet: `G^T J_mean^T f`.
    pub fn group_generalized_force<T: Scalar>(&self, q: &[T], group: usize, f: &[T]) -> Vec<T> {
        let mut full = vec![T::zero(); self.model.nq()];
        self.add_group_force(q, group, f, 1.0, &mut full);
        self.map.project(&full)
    }

    /// The reduced mass matrix times `w`: `G^T M(q) G w`.
    pub fn mass_times<T: Scalar>(&self, q: &[T], w: &[T]) -> Vec<T> {
        let nq = self.model.nq();
        let zero = vec![T::zero(); nq];
        let mut full = vec![T::zero(); nq];
        model::inverse_dynamics_with_gravity(&self.model, q, &zero, &self.map.velocity(w), 0.0, &mut full);
        self.map.project(&full)
    }

    /// The full coordinates and `M(q) a + h(q, v)` in all of them.
    fn full_inverse_dynamics<T: Scalar>(&self, r: &[T], rd: &[T], rdd: &[T]) -> (Vec<T>, Vec<T>) {
        let q = self.map.position(r);
        let (v, a) = (self.map.velocity(rd), self.map.velocity(rdd));
        let mut full = vec![T::zero(); self.model.nq()];
        model::inverse_dynamics(&self.model, &q, &v, &a, &mut full);
        (q, full)
    }

    /// The reduced equations of motion's residual:
    /// `G^T (M a + h) - G^T S tau - sum_g G^T J_g^T f_g` for the stance groups `stance`.
    pub fn dynamics_residual<T: Scalar>(
        &self,
        r: &[T],
        rd: &[T],
        rdd: &[T],
        tau: &[T],
        stance: &[usize],
        forces: &[T],
    ) -> Vec<T> {
        let (q, full) = self.full_inverse_dynamics(r, rd, rdd);
        let mut out = self.map.project(&full);
        for (o, t) in out.iter_mut().zip(self.map.actuation(tau)) {
            *o -= t;
        }
        let d = self.force_dim();
        for (k, &g) in stance.iter().enumerate() {
            for (o, f) in out.iter_mut().zip(self.group_generalized_force(&q, g, &forces[k * d..(k + 1) * d])) {
                *o -= f;
            }
        }
        out
    }

    /// The torque each held joint's motor exerts to keep it at its fixed value (the joint's row
    /// of the full equations of motion, `M a + h - sum_g J_g^T f_g`), in the order of
    /// [`CoordinateMap::held_joints`]. The group's force is shared equally by its feet, as
    /// everywhere in the reduction.
    pub fn held_joint_torques<T: Scalar>(
        &self,
        r: &[T],
        rd: &[T],
        rdd: &[T],
        stance: &[usize],
        forces: &[T],
    ) -> Vec<T> {
        let (q, mut full) = self.full_inverse_dynamics(r, rd, rdd);
        let d = self.force_dim();
        for (k, &g) in stance.iter().enumerate() {
            self.add_group_force(&q, g, &forces[k * d..(k + 1) * d], -1.0, &mut full);
        }
        self.map.held_joints().iter().map(|&j| full[model::BASE_DOF + j]).collect()
    }
}
