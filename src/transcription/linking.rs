//! Linear rows that tie the cycle together: continuity across events (and periodicity across the
//! cycle's last event) and the average speed.

use super::assembler::BlockFunction;
use crate::ad::Scalar;

/// `a - b = 0` for two equally long lists of variables. Inputs `[a, b]`.
pub struct Difference {
    /// Length of each list.
    pub len: usize,
}

impl BlockFunction for Difference {
    fn key(&self) -> String {
        format!("difference(len={})", self.len)
    }
    fn num_inputs(&self) -> usize {
        2 * self.len
    }
    fn eval<T: Scalar>(&self, x: &[T], _p: &[T], out: &mut Vec<T>) {
        out.extend((0..self.len).map(|i| x[i] - x[self.len + i]));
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
