//! Linear rows that tie the cycle together: continuity across events (and periodicity across the
//! cycle's last event) and the average speed.

use super::assembler::BlockFunction;
use crate::ad::Scalar;

/// `a_i - s_i b_i = 0` for two equally long lists of variables and signs `s_i` of +-1 (all +1
/// but across a mirror, where some coordinates change sign). Inputs `[a, b]`.
pub struct Difference {
    /// The sign of each `b_i`.
    pub signs: Vec<f64>,
}

impl Difference {
    /// `a - b = 0` for lists of `len` variables.
    pub fn plain(len: usize) -> Difference {
        Difference { signs: vec![1.0; len] }
    }
}

impl BlockFunction for Difference {
    fn key(&self) -> String {
        let signs: String = self.signs.iter().map(|&s| if s > 0.0 { '+' } else { '-' }).collect();
        format!("difference({signs})")
    }
    fn num_inputs(&self) -> usize {
        2 * self.signs.len()
    }
    fn eval<T: Scalar>(&self, x: &[T], _p: &[T], out: &mut Vec<T>) {
        let len = self.signs.len();
        out.extend(self.signs.iter().enumerate().map(|(i, &s)| x[i] - x[len + i] * s));
    }
}

/// `x_end - x_start - v sum_d T_d = 0`. Inputs `[x_end, x_start, T_0, .., T_{D-1}]`, parameter `[v]`.
pub struct AverageSpeed {
    /// Number of domains.
    pub domains: usize,
}

impl BlockFunction for AverageSpeed {
    fn key(&self) -> String {
        format!("average_speed(domains={})", self.domains)
    }
    fn num_inputs(&self) -> usize {
        2 + self.domains
    }
    fn num_params(&self) -> usize {
        1
    }
    fn eval<T: Scalar>(&self, x: &[T], p: &[T], out: &mut Vec<T>) {
        let mut total = T::zero();
        for &t in &x[2..] {
            total += t;
        }
        out.push(x[0] - x[1] - p[0] * total);
    }
}
