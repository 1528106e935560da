//! Hermite-Simpson collocation in separated form, for one interval of one domain.

use super::assembler::BlockFunction;
use crate::ad::Scalar;

/// Defects of one interval for a state `x` with derivative `xd` (used twice per interval: for
/// `x = r, xd = rdot` and for `x = rdot, xd = rddot`).
///
/// Inputs `[x_k, xd_k, x_m, xd_m, x_k1, xd_k1, T]` (each of length `dim`), and with `deviation`
/// the duration's deviation `dT` last, with `h = (T + dT) / intervals`:
/// - midpoint: `x_m - (x_k + x_k1)/2 - h/8 (xd_k - xd_k1)`,
/// - Simpson: `x_k1 - x_k - h/6 (xd_k + 4 xd_m + xd_k1)`.
pub struct Collocation {
    /// Length of the state.
    pub dim: usize,
    /// Intervals of the domain (`h = T / intervals`).
    pub intervals: usize,
    /// Whether a deviation of the duration (a per-point copy's) follows `T` as an input.
    pub deviation: bool,
}

impl BlockFunction for Collocation {
    fn key(&self) -> String {
        format!("collocation(dim={}, N={}, deviation={})", self.dim, self.intervals, self.deviation)
    }
    fn num_inputs(&self) -> usize {
        6 * self.dim + 1 + usize::from(self.deviation)
    }
    fn eval<T: Scalar>(&self, x: &[T], _p: &[T], out: &mut Vec<T>) {
        let n = self.dim;
        let part = |k: usize| &x[k * n..(k + 1) * n];
        let (xk, xdk, xm, xdm, xk1, xdk1) = (part(0), part(1), part(2), part(3), part(4), part(5));
        let duration = if self.deviation { x[6 * n] + x[6 * n + 1] } else { x[6 * n] };
        let h = duration * (1.0 / self.intervals as f64);
        for i in 0..n {
            out.push(xm[i] - (xk[i] + xk1[i]) * 0.5 - h * (xdk[i] - xdk1[i]) * 0.125);
        }
        for i in 0..n {
            out.push(xk1[i] - xk[i] - h * (xdk[i] + xdm[i] * 4.0 + xdk1[i]) * (1.0 / 6.0));
        }
    }
}
