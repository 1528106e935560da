//! Bezier virtual constraints: each joint follows a 5th-order Bezier polynomial in the domain's
//! phase `s = (t - t0) / T`, imposed at the acceleration level at every point and at the position
//! and velocity level at the first point (see the formulation for why).

use super::assembler::BlockFunction;
use crate::ad::Scalar;

/// Order of the polynomials.
pub const ORDER: usize = 5;
/// Coefficients per joint.
pub const COEFFICIENTS: usize = ORDER + 1;

/// The Bernstein basis of order `n` at `s`: `C(n, r) s^r (1 - s)^(n - r)`, `r = 0..=n`.
fn bernstein<T: Scalar>(n: usize, s: T) -> Vec<T> {
    let one_minus = T::one() - s;
    (0..=n)
        .map(|r| {
            let mut term = T::constant(binomial(n, r));
            for _ in 0..r {
                term *= s;
            }
            for _ in r..n {
                term *= one_minus;
            }
            term
        })
        .collect()
}

fn binomial(n: usize, r: usize) -> f64 {
    (0..r).fold(1.0, |acc, i| acc * (n - i) as f64 / (i + 1) as f64)
}

/// `B(s)`, `dB/ds`, `d2B/ds2` of the coefficients `alpha`.
pub fn evaluate<T: Scalar>(alpha: &[T], s: T) -> [T; 3] {
    let n = ORDER;
    let b = bernstein(n, s);
    let b1 = bernstein(n - 1, s);
    let b2 = bernstein(n - 2, s);
    let mut value = T::zero();
    for r in 0..=n {
        value += alpha[r] * b[r];
    }
    let mut first = T::zero();
    for r in 0..n {
        first += (alpha[r + 1] - alpha[r]) * b1[r] * n as f64;
    }
    let mut second = T::zero();
    for r in 0..n - 1 {
        second += (alpha[r + 2] - alpha[r + 1] * 2.0 + alpha[r]) * b2[r] * (n * (n - 1)) as f64;
    }
    [value, first, second]
}

/// The basis row of `B(s)` for least-squares fits: `B(s) = basis(s) . alpha`.
pub fn basis(s: f64) -> [f64; COEFFICIENTS] {
    let b = bernstein(ORDER, s);
    let mut out = [0.0; COEFFICIENTS];
    out.copy_from_slice(&b);
    out
}

/// The least-squares Bezier coefficients of samples `values` at phases `phases`, and the largest
/// deviation of the fit from the samples.
pub fn fit(phases: &[f64], values: &[f64]) -> ([f64; COEFFICIENTS], f64) {
    let basis = nalgebra::DMatrix::from_fn(phases.len(), COEFFICIENTS, |i, c| self::basis(phases[i])[c]);
    let rhs = nalgebra::DVector::from_column_slice(values);
    let solution = basis.clone().svd(true, true).solve(&rhs, 1e-12).expect("SVD with both factors");
    let error = (&basis * &solution - rhs).amax();
    let mut alpha = [0.0; COEFFICIENTS];
    alpha.copy_from_slice(solution.as_slice());
    (alpha, error)
}

/// At the first point of a domain: `y = r_j - B(0) = 0` and `T dy/dt = T rdot_j - B'(0) = 0`.
/// Inputs `[r_j, rdot_j, T, alpha (6)]`.
///
/// The velocity row is multiplied by `T` (and the acceleration rows of [`BezierAcceleration`]
/// by `T^2`): the same constraints for `T > 0`, but polynomial, so their gradients do not grow
/// like `1/T^3` and Ipopt's row scaling does not drown their other entries.
pub struct BezierStart;

impl BlockFunction for BezierStart {
    fn key(&self) -> String {
        "bezier_start".into()
    }
    fn num_inputs(&self) -> usize {
        3 + COEFFICIENTS
    }
    fn eval<T: Scalar>(&self, x: &[T], _p: &[T], out: &mut Vec<T>) {
        let [b, db, _] = evaluate(&x[3..], T::zero());
        out.push(x[0] - b);
        out.push(x[1] * x[2] - db);
    }
}

/// At every point: `T^2 d2y/dt2 = T^2 rddot_j - B''(s) = 0`. Inputs `[rddot_j, T, alpha (6)]`,
/// parameter `[s]`.
pub struct BezierAcceleration;

impl BlockFunction for BezierAcceleration {
    fn key(&self) -> String {
        "bezier_acceleration".into()
    }
    fn num_inputs(&self) -> usize {
        2 + COEFFICIENTS
    }
    fn num_params(&self) -> usize {
        1
    }
    fn eval<T: Scalar>(&self, x: &[T], p: &[T], out: &mut Vec<T>) {
        let [_, _, ddb] = evaluate(&x[2..], p[0]);
        out.push(x[0] * x[1] * x[1] - ddb);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn derivatives_of_the_polynomial_match_finite_differences() {
        let alpha = [0.3, -0.2, 0.5, 1.1, 0.7, -0.4];
        for &s in &[0.0, 0.13, 0.5, 0.91, 1.0] {
            let [_, d1, d2] = evaluate(&alpha, s);
            let e = 1e-5;
            let f = |s: f64| evaluate(&alpha, s)[0];
            let g = |s: f64| evaluate(&alpha, s)[1];
            assert!((d1 - (f(s + e) - f(s - e)) / (2.0 * e)).abs() < 1e-8);
            assert!((d2 - (g(s + e) - g(s - e)) / (2.0 * e)).abs() < 1e-7);
        }
        // End points interpolate the first and last coefficients.
        assert!((evaluate(&alpha, 0.0)[0] - alpha[0]).abs() < 1e-15);
        assert!((evaluate(&alpha, 1.0)[0] - alpha[5]).abs() < 1e-15);
        let row = basis(0.37);
        let dot: f64 = row.iter().zip(&alpha).map(|(a, b)| a * b).sum();
        assert!((dot - evaluate(&alpha, 0.37)[0]).abs() < 1e-14);
    }
}
