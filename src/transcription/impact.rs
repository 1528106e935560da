//! The plastic impact at a touch-down: `G^T M G (rdot+ - rdot-) = sum_g (J_g G)^T Lambda_g` and
//! `J_g G rdot+ = 0` for every group in stance after the impact (the second set left to the
//! next domain's rows under FROST's anchored stance rows).

use std::sync::Arc;

use super::assembler::BlockFunction;
use crate::ad::Scalar;
use crate::robot::Robot;

/// Inputs `[r, rdot-, rdot+, Lambda_g for g in post-impact stance]`; `rdot+` enters times
/// `after_signs` (all +1 but at a mirrored wrap, whose inputs are the next domain's velocities in
/// the mirror's order), and so does `r` when it is the post-impact configuration.
pub struct Impact {
    /// The robot.
    pub robot: Arc<Robot>,
    /// Contact groups in stance after the impact, ascending.
    pub stance: Vec<usize>,
    /// The sign of each post-impact velocity input.
    pub after_signs: Vec<f64>,
    /// Whether `r` is the next domain's first point (FROST's `dxMap`) rather than this one's last.
    pub position_after: bool,
    /// Whether the rows `J_g G rdot+ = 0` follow the momentum balance.
    pub velocity_rows: bool,
}

impl BlockFunction for Impact {
    fn key(&self) -> String {
        let signs: String = self.after_signs.iter().map(|&s| if s > 0.0 { '+' } else { '-' }).collect();
        format!(
            "impact(stance={:?}, after={signs}, position_after={}, velocity_rows={})",
            self.stance, self.position_after, self.velocity_rows
        )
    }
    fn num_inputs(&self) -> usize {
        3 * self.robot.dim() + self.stance.len() * self.robot.force_dim()
    }
    fn eval<T: Scalar>(&self, x: &[T], _p: &[T], out: &mut Vec<T>) {
        let robot = &self.robot;
        let n = robot.dim();
        let d = robot.force_dim();
        let signed = |v: &[T]| -> Vec<T> { v.iter().zip(&self.after_signs).map(|(&a, &s)| a * s).collect() };
        let r = if self.position_after { signed(&x[..n]) } else { x[..n].to_vec() };
        let before = &x[n..2 * n];
        let after = signed(&x[2 * n..3 * n]);
        let jump: Vec<T> = after.iter().zip(before).map(|(&a, &b)| a - b).collect();
        let q = robot.map.position(&r);
        let mut momentum = robot.mass_times(&q, &jump);
        for (k, &g) in self.stance.iter().enumerate() {
            let impulse = &x[3 * n + k * d..3 * n + (k + 1) * d];
            for (o, f) in momentum.iter_mut().zip(robot.group_generalized_force(&q, g, impulse)) {
                *o -= f;
            }
        }
        out.extend(momentum);
        for &g in self.stance.iter().filter(|_| self.velocity_rows) {
            let vel = robot.group_velocity(&r, &after, g);
            out.extend(robot.force_axes.iter().map(|&a| vel[a]));
        }
    }
}
