//! The cost of transport and the slack rows that make `|tau v|` exact:
//! `tau_k v_k = p_k - n_k` with `p, n >= 0`, integrand `p_k + n_k`.

use super::assembler::BlockFunction;
use crate::ad::Scalar;

/// `tau_j rdot_j - p_j + n_j = 0` for every torque variable. Inputs `[rdot_j (m), tau (m), p (m), n (m)]`.
pub struct MechanicalPower {
    /// Number of torque variables.
    pub joints: usize,
}

impl BlockFunction for MechanicalPower {
    fn key(&self) -> String {
        format!("mechanical_power(joints={})", self.joints)
    }
    fn num_inputs(&self) -> usize {
        4 * self.joints
    }
    fn eval<T: Scalar>(&self, x: &[T], _p: &[T], out: &mut Vec<T>) {
        let m = self.joints;
        out.extend((0..m).map(|j| x[m + j] * x[j] - x[2 * m + j] + x[3 * m + j]));
    }
}

/// `COT = sum_d h_d/6 sum_intervals (e_k + 4 e_mid + e_k1) / (m g (x_end - x_start))`, with
/// `e = sum_j motors_j (p_j + n_j)` and `h_d = T_d / N_d`.
/// Inputs `[x_end, x_start, T_0..T_{D-1}, then for every domain and point: p (m), n (m)]`.
pub struct CostOfTransport {
    /// Intervals of each domain.
    pub intervals: Vec<usize>,
    /// Motors driven by each torque variable (each counts once per motor).
    pub motors: Vec<f64>,
    /// Weight `m g` of the robot, N.
    pub weight: f64,
}

impl BlockFunction for CostOfTransport {
    fn key(&self) -> String {
        format!("cost_of_transport(N={:?}, motors={:?}, weight={})", self.intervals, self.motors, self.weight)
    }
    fn num_inputs(&self) -> usize {
        let points: usize = self.intervals.iter().map(|n| 2 * n + 1).sum();
        2 + self.intervals.len() + points * 2 * self.motors.len()
    }
    fn eval<T: Scalar>(&self, x: &[T], _p: &[T], out: &mut Vec<T>) {
        let m = self.motors.len();
        let domains = self.intervals.len();
        let mut cursor = 2 + domains;
        let mut work = T::zero();
        for (d, &n) in self.intervals.iter().enumerate() {
            let mut sum = T::zero();
            for k in 0..=2 * n {
                // Simpson's weights over the points of the domain: 1 at its ends, 2 at interior
                // knots, 4 at midpoints.
                let w = if k == 0 || k == 2 * n { 1.0 } else if k % 2 == 1 { 4.0 } else { 2.0 };
                let mut e = T::zero();
                for j in 0..m {
                    e += (x[cursor + j] + x[cursor + m + j]) * self.motors[j];
                }
                sum += e * w;
                cursor += 2 * m;
            }
            work += sum * x[2 + d] * (1.0 / (6.0 * n as f64));
        }
        out.push(work / ((x[0] - x[1]) * self.weight));
    }
}
