//! The cost of transport and the slack rows that make `|tau v|` exact:
//! `tau_k v_k = p_k - n_k` with `p, n >= 0`, integrand `p_k + n_k` (plus `k tau_k^2` per motor
//! when the problem charges the motors' resistive losses).

use super::assembler::BlockFunction;
use crate::ad::Scalar;
use crate::problem::CostIntegral;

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

/// Simpson's weight of point `k` of a domain of `intervals` intervals: 1 at its ends, 2 at
/// interior knots, 4 at midpoints.
pub fn simpson_weight(k: usize, intervals: usize) -> f64 {
    if k == 0 || k == 2 * intervals {
        1.0
    } else if k % 2 == 1 {
        4.0
    } else {
        2.0
    }
}

/// The weight of point `k` of a domain of `intervals` intervals in the cost integral, in units
/// of a sixth of the interval: Simpson's, or the left Riemann sum over the `2 N` half-intervals
/// (3 at every point but the last, 0 there).
pub fn cost_weight(rule: CostIntegral, k: usize, intervals: usize) -> f64 {
    match rule {
        CostIntegral::Simpson => simpson_weight(k, intervals),
        CostIntegral::LeftRiemann if k < 2 * intervals => 3.0,
        CostIntegral::LeftRiemann => 0.0,
    }
}

/// A domain's energy sum `E = sum_k w_k sum_j motors_j (p_j + n_j + joule tau_j^2)` as a row
/// `E - sum ... = 0` (linear unless `joule > 0`), so that the objective couples only `T`, `E` and
/// `x` (a dense coupling of every slack with `T` would fill Ipopt's factorization). Inputs
/// `[E, then for every point: p (m), n (m), and tau (m) if joule > 0]`.
pub struct DomainEnergy {
    /// Intervals of the domain.
    pub intervals: usize,
    /// Motors driven by each torque variable.
    pub motors: Vec<f64>,
    /// The integration rule.
    pub rule: CostIntegral,
    /// Resistive loss coefficient `k` of every motor, W/(N m)^2 (0: no torque inputs).
    pub joule: f64,
}

impl DomainEnergy {
    /// Inputs per point: the power parts, and the torques when losses are charged.
    fn per_point(&self) -> usize {
        self.motors.len() * if self.joule > 0.0 { 3 } else { 2 }
    }
}

impl BlockFunction for DomainEnergy {
    fn key(&self) -> String {
        format!(
            "domain_energy(N={}, motors={:?}, rule={:?}, joule={})",
            self.intervals, self.motors, self.rule, self.joule
        )
    }
    fn num_inputs(&self) -> usize {
        1 + (2 * self.intervals + 1) * self.per_point()
    }
    fn eval<T: Scalar>(&self, x: &[T], _p: &[T], out: &mut Vec<T>) {
        let m = self.motors.len();
        let mut sum = T::zero();
        for k in 0..=2 * self.intervals {
            let base = 1 + self.per_point() * k;
            for j in 0..m {
                let mut integrand = x[base + j] + x[base + m + j];
                if self.joule > 0.0 {
                    integrand += x[base + 2 * m + j] * x[base + 2 * m + j] * self.joule;
                }
                sum += integrand * (self.motors[j] * cost_weight(self.rule, k, self.intervals));
            }
        }
        out.push(x[0] - sum);
    }
}

/// `COT = (W_0 + sum_d T_d E_d / (6 N_d)) / (m g (x_end - x_start))`: a constant work `W_0`
/// (0 but in the authors' problem, see `cost_constant_per_domain`) and every motor's `|tau v|` integrated by
/// the problem's rule (the weights of [`cost_weight`], in sixths of an interval, summed into
/// `E_d` by [`DomainEnergy`]), over the weight times the distance.
/// Inputs `[x_end, x_start, T_0..T_{D-1}, E_0..E_{D-1}]`.
pub struct CostOfTransport {
    /// Intervals of each domain.
    pub intervals: Vec<usize>,
    /// Weight `m g` of the robot, N.
    pub weight: f64,
    /// Work added to the numerator, J (`cost_constant_per_domain` times the domains; 0 exact).
    pub constant_work: f64,
}

impl BlockFunction for CostOfTransport {
    fn key(&self) -> String {
        format!(
            "cost_of_transport(N={:?}, weight={}, constant_work={})",
            self.intervals, self.weight, self.constant_work
        )
    }
    fn num_inputs(&self) -> usize {
        2 + 2 * self.intervals.len()
    }
    fn eval<T: Scalar>(&self, x: &[T], _p: &[T], out: &mut Vec<T>) {
        let domains = self.intervals.len();
        let mut work = T::constant(self.constant_work);
        for (d, &n) in self.intervals.iter().enumerate() {
            work += x[2 + d] * x[2 + domains + d] * (1.0 / (6.0 * n as f64));
        }
        out.push(work / ((x[0] - x[1]) * self.weight));
    }
}
