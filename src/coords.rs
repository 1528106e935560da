//! Coordinate maps: a problem's coordinates `r` enter the full model linearly, `q = G r + q0`,
//! `v = G rdot`, `a = G rddot`.
//!
//! This module owns the map and its actuation: which reduced coordinates carry a motor torque and
//! how many motors share it. It knows the model's coordinate names, nothing of gaits or the NLP.

use crate::ad::Scalar;
use crate::model::{Model, BASE_DOF};

/// Why a model's joints do not fit the coordinates asked of it.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum CoordinateError {
    /// A joint the coordinates need is not an actuated joint of the model.
    #[error("the model has no actuated joint named `{0}`")]
    NoSuchJoint(String),
    /// A leg is named by two contact groups.
    #[error("leg `{0}` appears in more than one contact group")]
    LegInTwoPairs(String),
}

/// A linear map from reduced coordinates into the full model's 18 (or `nq`) coordinates.
#[derive(Clone, Debug)]
pub struct CoordinateMap {
    /// Names of the reduced coordinates, for reports and solution files.
    names: Vec<String>,
    /// For each full coordinate, the reduced coordinate it copies (`G` has 0/1 entries with at
    /// most one 1 per row), or `None` where it is held at `q0`.
    source: Vec<Option<usize>>,
    /// The fixed offset `q0`.
    offset: Vec<f64>,
    /// The reduced coordinates that carry a torque, in the order of the torque variables.
    joints: Vec<ActuatedCoordinate>,
}

/// What a joint does in its leg, which decides the bounds that apply to it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum JointKind {
    /// Abduction/adduction joint at the trunk.
    Hip,
    /// Joint between hip and thigh.
    Thigh,
    /// Knee.
    Calf,
    /// Anything else.
    Other,
}

impl JointKind {
    /// The name used in joint names and problem files.
    pub fn name(self) -> &'static str {
        match self {
            JointKind::Hip => "hip",
            JointKind::Thigh => "thigh",
            JointKind::Calf => "calf",
            JointKind::Other => "other",
        }
    }

    /// Classifies a URDF joint name such as `FR_calf_joint`.
    pub fn from_joint_name(name: &str) -> Self {
        [JointKind::Hip, JointKind::Thigh, JointKind::Calf]
            .into_iter()
            .find(|k| name.contains(&format!("_{}", k.name())))
            .unwrap_or(JointKind::Other)
    }
}

/// A reduced coordinate that carries one torque variable.
#[derive(Clone, Debug)]
pub struct ActuatedCoordinate {
    /// Index of the reduced coordinate.
    pub coord: usize,
    /// Contact group (leg pair) the joint belongs to; `usize::MAX` when it belongs to none.
    pub group: usize,
    /// Its role in the leg.
    pub kind: JointKind,
    /// The full model's actuated joints (0-based among the joints) it drives; every motor
    /// receives the whole torque, so a motor's limits apply to the torque variable.
    pub motors: Vec<usize>,
}

impl CoordinateMap {
    /// The identity map: every full coordinate is a problem coordinate, each joint its own motor.
    pub fn identity(model: &Model) -> Self {
        let nq = model.nq();
        let mut names = vec!["x", "y", "z", "yaw", "pitch", "roll"].into_iter().map(String::from).collect::<Vec<_>>();
        names.extend(model.actuated_joint_names().iter().cloned());
        let joints = model
            .actuated_joint_names()
            .iter()
            .enumerate()
            .map(|(j, name)| ActuatedCoordinate {
                coord: BASE_DOF + j,
                group: usize::MAX,
                kind: JointKind::from_joint_name(name),
                motors: vec![j],
            })
            .collect();
        CoordinateMap { names, source: (0..nq).map(Some).collect(), offset: vec![0.0; nq], joints }
    }

    /// The full map of a model whose legs are the contact groups `groups[g]` (leg prefixes):
    /// the identity, every joint its own motor, each leg's joints assigned to its group.
    pub fn full(model: &Model, groups: &[&[String]]) -> Result<Self, CoordinateError> {
        let mut map = CoordinateMap::identity(model);
        for (g, legs) in groups.iter().enumerate() {
            for leg in legs.iter() {
                let prefix = format!("{leg}_");
                let mut found = false;
                for (joint, name) in map.joints.iter_mut().zip(model.actuated_joint_names()) {
                    if name.starts_with(&prefix) {
                        if joint.group != usize::MAX {
                            return Err(CoordinateError::LegInTwoPairs(leg.clone()));
                        }
                        joint.group = g;
                        found = true;
                    }
                }
                if !found {
                    return Err(CoordinateError::NoSuchJoint(format!("{leg}_hip_joint")));
                }
            }
        }
        Ok(map)
    }

    /// The sagittal map of the formulation for a quadruped whose legs each have a hip, a thigh and
    /// a calf joint: `r = [x, z, pitch, <pair 0> thigh, calf, <pair 1> thigh, calf, ...]`, with y,
    /// yaw, roll and the hips held at 0 and every leg of a pair copying the pair's joints.
    ///
    /// Each pair is `(name, leg prefixes)`, e.g. `("front", ["FR", "FL"])`; the joints are found
    /// as `<prefix>_hip_joint`, `<prefix>_thigh_joint`, `<prefix>_calf_joint`.
    pub fn sagittal(model: &Model, pairs: &[(&str, &[String])]) -> Result<Self, CoordinateError> {
        let joint_index = |name: String| -> Result<usize, CoordinateError> {
            model
                .actuated_joint_names()
                .iter()
                .position(|n| *n == name)
                .map(|j| j + BASE_DOF)
                .ok_or(CoordinateError::NoSuchJoint(name))
        };
        let nq = model.nq();
        let mut source = vec![None; nq];
        source[0] = Some(0);
        source[2] = Some(1);
        source[4] = Some(2);
        let mut names: Vec<String> = ["x", "z", "pitch"].iter().map(|s| s.to_string()).collect();
        let mut joints = Vec::new();
        for (pair_index, (pair, legs)) in pairs.iter().enumerate() {
            for (kind, offset) in [(JointKind::Thigh, 0), (JointKind::Calf, 1)] {
                let coord = 3 + 2 * pair_index + offset;
                names.push(format!("{pair}_{}", kind.name()));
                let mut motors = Vec::new();
                for leg in legs.iter() {
                    // The hip must exist; it is held at its offset 0.
                    joint_index(format!("{leg}_hip_joint"))?;
                    let full = joint_index(format!("{leg}_{}_joint", kind.name()))?;
                    if source[full].is_some() {
                        return Err(CoordinateError::LegInTwoPairs(leg.clone()));
                    }
                    source[full] = Some(coord);
                    motors.push(full - BASE_DOF);
                }
                joints.push(ActuatedCoordinate { coord, group: pair_index, kind, motors });
            }
        }
        Ok(CoordinateMap { names, source, offset: vec![0.0; nq], joints })
    }

    /// Number of reduced coordinates.
    pub fn dim(&self) -> usize {
        self.names.len()
    }

    /// Names of the reduced coordinates.
    pub fn names(&self) -> &[String] {
        &self.names
    }

    /// Index of the reduced coordinate with this name.
    pub fn index_of(&self, name: &str) -> Option<usize> {
        self.names.iter().position(|n| n == name)
    }

    /// The reduced coordinates that carry a torque, in torque-variable order.
    pub fn joints(&self) -> &[ActuatedCoordinate] {
        &self.joints
    }

    /// The full coordinates `q = G r + q0`.
    pub fn position<T: Scalar>(&self, r: &[T]) -> Vec<T> {
        self.source
            .iter()
            .zip(&self.offset)
            .map(|(s, &q0)| match s {
                Some(i) => r[*i] + q0,
                None => T::constant(q0),
            })
            .collect()
    }

    /// The full velocities (or accelerations) `G rdot`.
    pub fn velocity<T: Scalar>(&self, rdot: &[T]) -> Vec<T> {
        self.source
            .iter()
            .map(|s| match s {
                Some(i) => rdot[*i],
                None => T::zero(),
            })
            .collect()
    }

    /// Projects a full generalized force onto the reduced coordinates: `G^T w`.
    pub fn project<T: Scalar>(&self, w: &[T]) -> Vec<T> {
        let mut out = vec![T::zero(); self.dim()];
        for (row, s) in self.source.iter().enumerate() {
            if let Some(i) = s {
                out[*i] += w[row];
            }
        }
        out
    }

    /// The reduced generalized force of the torque variables, `G^T S tau_full`.
    pub fn actuation<T: Scalar>(&self, tau: &[T]) -> Vec<T> {
        let mut out = vec![T::zero(); self.dim()];
        for (joint, &t) in self.joints.iter().zip(tau) {
            out[joint.coord] += t * joint.motors.len() as f64;
        }
        out
    }

    /// The full model's actuated joints (0-based among the joints) that no reduced coordinate
    /// drives: the map holds them at `q0`, so their motors must hold them there.
    pub fn held_joints(&self) -> Vec<usize> {
        (BASE_DOF..self.source.len()).filter(|&i| self.source[i].is_none()).map(|i| i - BASE_DOF).collect()
    }

    /// Reduced coordinates back from full ones (the inverse on the image of the map).
    pub fn reduce(&self, q: &[f64]) -> Vec<f64> {
        let mut r = vec![0.0; self.dim()];
        for (row, s) in self.source.iter().enumerate().rev() {
            if let Some(i) = s {
                r[*i] = q[row] - self.offset[row];
            }
        }
        r
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn a1() -> Model {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("models/a1.urdf");
        Model::from_urdf_file(&path, &[]).unwrap()
    }

    #[test]
    fn the_sagittal_map_copies_right_legs_to_left_and_holds_the_rest() {
        let model = a1();
        let (front, rear) = (vec!["FR".to_string(), "FL".to_string()], vec!["RR".to_string(), "RL".to_string()]);
        let map = CoordinateMap::sagittal(&model, &[("front", &front), ("rear", &rear)]).unwrap();
        assert_eq!(map.dim(), 7);
        let r = [0.3, 0.28, 0.05, 0.8, -1.6, 0.9, -1.5];
        let q = map.position(&r);
        let joint = |name: &str| BASE_DOF + model.actuated_joint_names().iter().position(|n| n == name).unwrap();
        assert_eq!([q[0], q[1], q[2], q[3], q[4], q[5]], [0.3, 0.0, 0.28, 0.0, 0.05, 0.0]);
        for leg in ["FR", "FL"] {
            assert_eq!(q[joint(&format!("{leg}_hip_joint"))], 0.0);
            assert_eq!(q[joint(&format!("{leg}_thigh_joint"))], 0.8);
            assert_eq!(q[joint(&format!("{leg}_calf_joint"))], -1.6);
        }
        assert_eq!(q[joint("RL_calf_joint")], -1.5);
        assert_eq!(map.reduce(&q), r.to_vec());
        // G^T G counts how many full coordinates each reduced one drives.
        let ones = vec![1.0; 7];
        assert_eq!(map.project(&map.velocity(&ones)), vec![1.0, 1.0, 1.0, 2.0, 2.0, 2.0, 2.0]);
        // Each torque drives both motors of its pair.
        assert_eq!(map.actuation(&[1.0, 2.0, 3.0, 4.0]), vec![0.0, 0.0, 0.0, 2.0, 4.0, 6.0, 8.0]);
        assert!(CoordinateMap::sagittal(&model, &[("front", &front), ("again", &front)]).is_err());
        let missing = vec!["XX".to_string()];
        assert!(CoordinateMap::sagittal(&model, &[("front", &missing)])
            .unwrap_err()
            .to_string()
            .contains("XX_hip_joint"));
    }

    #[test]
    fn the_full_map_assigns_each_legs_joints_to_its_group() {
        let model = a1();
        let legs: Vec<Vec<String>> = ["FR", "FL", "RR", "RL"].iter().map(|l| vec![l.to_string()]).collect();
        let groups: Vec<&[String]> = legs.iter().map(Vec::as_slice).collect();
        let map = CoordinateMap::full(&model, &groups).unwrap();
        assert_eq!(map.dim(), model.nq());
        assert!(map.held_joints().is_empty());
        for (joint, name) in map.joints().iter().zip(model.actuated_joint_names()) {
            assert_eq!(legs[joint.group][0], name[..2], "{name}");
            assert_eq!(joint.motors.len(), 1);
        }
        let twice: Vec<&[String]> = vec![&legs[0], &legs[0]];
        assert!(CoordinateMap::full(&model, &twice).is_err());
        let missing = vec!["XX".to_string()];
        assert!(CoordinateMap::full(&model, &[&missing]).unwrap_err().to_string().contains("XX_hip_joint"));
    }

    #[test]
    fn the_identity_map_is_the_full_model() {
        let model = a1();
        let map = CoordinateMap::identity(&model);
        assert_eq!(map.dim(), model.nq());
        let r: Vec<f64> = (0..model.nq()).map(|i| i as f64 * 0.1).collect();
        assert_eq!(map.position(&r), r);
        assert_eq!(map.project(&r), r);
        let tau = vec![1.0; map.joints().len()];
        let mut expected = vec![0.0; BASE_DOF];
        expected.extend(vec![1.0; model.nq() - BASE_DOF]);
        assert_eq!(map.actuation(&tau), expected);
        assert_eq!(map.joints()[2].kind, JointKind::Calf);
    }
}
