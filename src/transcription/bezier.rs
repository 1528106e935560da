//! Bezier virtual constraints: each joint follows a 5th-order Bezier polynomial in the domain's
//! phase `s = (t - t0) / T`. The formulation imposes it at the acceleration level at every point
//! and at the position and velocity level at the first point; [`AccelerationDifference`] writes
//! the same set without the coefficients as variables; [`OutputAtStart`] and
//! [`OutputDynamics`] are FROST's rows, with them.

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

/// The least-squares coefficients `c` of `values ~ sum_r c_r b_r(phase)` for a basis of `C` functions,
/// and the largest deviation of the fit from the samples.
fn least_squares<const C: usize>(phases: &[f64], values: &[f64], basis: impl Fn(f64) -> [f64; C]) -> ([f64; C], f64) {
    let matrix = nalgebra::DMatrix::from_fn(phases.len(), C, |i, c| basis(phases[i])[c]);
    let rhs = nalgebra::DVector::from_column_slice(values);
    let solution = matrix.clone().svd(true, true).solve(&rhs, 1e-12).expect("SVD with both factors");
    let error = (&matrix * &solution - rhs).amax();
    let mut coefficients = [0.0; C];
    coefficients.copy_from_slice(solution.as_slice());
    (coefficients, error)
}

/// The least-squares Bezier coefficients of samples `values` at phases `phases`, and the largest
/// deviation of the fit from the samples.
pub fn fit(phases: &[f64], values: &[f64]) -> ([f64; COEFFICIENTS], f64) {
    least_squares(phases, values, basis)
}

/// The coefficients of the polynomial a joint follows when its virtual constraint holds: `B(0)` and
/// `B'(0)` from the first point's position `r0` and velocity `rdot0`, the rest from the
/// least-squares fit of `B''(s) = T^2 rddot` to the accelerations at `phases`. Exact when the rows
/// of [`AccelerationDifference`] hold; otherwise the fit's largest deviation (in `T^2 rddot`) says
/// by how much they fail.
pub fn coefficients(
    r0: f64,
    rdot0: f64,
    duration: f64,
    phases: &[f64],
    accelerations: &[f64],
) -> ([f64; COEFFICIENTS], f64) {
    let n = ORDER;
    let scale = (n * (n - 1)) as f64;
    let values: Vec<f64> = accelerations.iter().map(|a| a * duration * duration / scale).collect();
    let (second_differences, error) = least_squares::<{ ORDER - 1 }>(phases, &values, |s| {
        let b = bernstein(ORDER - 2, s);
        let mut row = [0.0; ORDER - 1];
        row.copy_from_slice(&b);
        row
    });
    let mut alpha = [0.0; COEFFICIENTS];
    alpha[0] = r0;
    alpha[1] = r0 + duration * rdot0 / n as f64;
    for r in 0..n - 1 {
        alpha[r + 2] = second_differences[r] + 2.0 * alpha[r + 1] - alpha[r];
    }
    (alpha, error * scale)
}

/// Weights of the `(ORDER - 1)`-th forward difference, `(-1)^(ORDER - 1 - i) C(ORDER - 1, i)`.
fn difference_weights() -> [f64; ORDER] {
    let mut w = [0.0; ORDER];
    for (i, wi) in w.iter_mut().enumerate() {
        let sign = if (ORDER - 1 - i) % 2 == 0 { 1.0 } else { -1.0 };
        *wi = sign * binomial(ORDER - 1, i);
    }
    w
}

/// The virtual constraint of one joint in one domain, without its coefficients: over every run of
/// `ORDER` consecutive points, `sum_i w_i rddot_(k+i) = 0` with the weights of the `(ORDER - 1)`-th
/// difference. Inputs: the joint's accelerations at those points.
///
/// The formulation imposes `y = r - B(s) = 0` and `dy/dt = 0` at the first point and
/// `d2y/dt2 = rddot - B''(s) / T^2 = 0` at every point, with the coefficients `alpha` as
/// variables. The points lie equally spaced in the phase, so the accelerations fit
/// `B''(s) / T^2`, a polynomial of degree `ORDER - 2` in `s`, exactly when all their
/// `(ORDER - 1)`-th differences vanish; the first point's position and velocity then fix `alpha_0`
/// and `alpha_1`, and the accelerations the rest ([`coefficients`]). So these rows allow the same
/// trajectories with neither `alpha` nor `T` among the variables: they are linear and local, and
/// Ipopt's factorisation no longer carries a dense block of coefficients through every point.
pub struct AccelerationDifference;

impl BlockFunction for AccelerationDifference {
    fn key(&self) -> String {
        format!("bezier_acceleration_difference(order={ORDER})")
    }
    fn num_inputs(&self) -> usize {
        ORDER
    }
    fn eval<T: Scalar>(&self, x: &[T], _p: &[T], out: &mut Vec<T>) {
        let mut sum = T::zero();
        for (&xi, w) in x.iter().zip(difference_weights()) {
            sum += xi * w;
        }
        out.push(sum);
    }
}

/// FROST's virtual constraint of one joint at its domain's first point, with the coefficients as
/// variables: `q - B(0)` and `qdot - B'(0) / P`, where `P` is the polynomial's period (FROST's
/// phase parameter: the phase is `t / P`, and `P` is the domain's duration within a tolerance).
/// Inputs `[q, qdot, alpha (COEFFICIENTS), P]`.
pub struct OutputAtStart;

impl BlockFunction for OutputAtStart {
    fn key(&self) -> String {
        "bezier_output_at_start".into()
    }
    fn num_inputs(&self) -> usize {
        COEFFICIENTS + 3
    }
    fn eval<T: Scalar>(&self, x: &[T], _p: &[T], out: &mut Vec<T>) {
        let [value, first, _] = evaluate(&x[2..2 + COEFFICIENTS], T::zero());
        out.push(x[0] - value);
        out.push(x[1] - first / x[2 + COEFFICIENTS]);
    }
}

/// FROST's virtual constraint of one joint at one point, with the coefficients as variables: the
/// output dynamics `d2y/dt2 + k_d dy/dt + k_p y` at the point's phase `tau = (o + s T) / P` (`s`
/// its place in the domain, `T` the duration, `P` the period, see [`OutputAtStart`], `o` a
/// per-point copy's phase offset, else 0), with `y = q - B(tau)`, `dy/dt = qdot - B'(tau) / P`,
/// `d2y/dt2 = qddot - B''(tau) / P^2`. Inputs `[q, qdot, qddot, alpha (COEFFICIENTS), T, P]`;
/// with `copy`, the point's copy follows: `[d alpha (COEFFICIENTS), dT, dP, o]`, and the row
/// reads `alpha + d alpha`, `T + dT`, `P + dP`.
pub struct OutputDynamics {
    /// The point's place in its domain, from 0 to 1.
    pub phase: f64,
    /// The gains `[k_p, k_d]` (FROST's `ep`; 0 and 0 impose `d2y/dt2 = 0`).
    pub gains: [f64; 2],
    /// Whether the point's copy of the parameters is an input.
    pub copy: bool,
}

impl BlockFunction for OutputDynamics {
    fn key(&self) -> String {
        format!("bezier_output_dynamics(s={:e}, gains={:?}, copy={})", self.phase, self.gains, self.copy)
    }
    fn num_inputs(&self) -> usize {
        if self.copy {
            2 * COEFFICIENTS + 8
        } else {
            COEFFICIENTS + 5
        }
    }
    fn eval<T: Scalar>(&self, x: &[T], _p: &[T], out: &mut Vec<T>) {
        let mut alpha = [T::zero(); COEFFICIENTS];
        alpha.copy_from_slice(&x[3..3 + COEFFICIENTS]);
        let (mut duration, mut period) = (x[3 + COEFFICIENTS], x[4 + COEFFICIENTS]);
        let mut elapsed_offset = T::zero();
        if self.copy {
            let copy = &x[5 + COEFFICIENTS..];
            for (a, d) in alpha.iter_mut().zip(&copy[..COEFFICIENTS]) {
                *a += *d;
            }
            duration += copy[COEFFICIENTS];
            period += copy[COEFFICIENTS + 1];
            elapsed_offset = copy[COEFFICIENTS + 2];
        }
        let [value, first, second] = evaluate(&alpha, (elapsed_offset + duration * self.phase) / period);
        let y = x[0] - value;
        let dy = x[1] - first / period;
        let ddy = x[2] - second / (period * period);
        out.push(ddy + dy * self.gains[1] + y * self.gains[0]);
    }
}

/// FROST's `TauF` with per-point copies: the phase parameter ends when the domain does, written
/// as `phase period` is without copies, `(T + dT) + o - (P + dP) = 0` with the last point's copy.
/// Inputs `[T, P, dT, dP, o]`.
pub struct PhaseAtEnd;

impl BlockFunction for PhaseAtEnd {
    fn key(&self) -> String {
        "bezier_phase_at_end".into()
    }
    fn num_inputs(&self) -> usize {
        5
    }
    fn eval<T: Scalar>(&self, x: &[T], _p: &[T], out: &mut Vec<T>) {
        out.push(x[0] + x[2] + x[4] - x[1] - x[3]);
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

    #[test]
    fn frosts_rows_vanish_on_their_polynomial_and_measure_a_departure_from_it() {
        let alpha = [0.3, -0.2, 0.5, 1.1, 0.7, -0.4];
        // The period differs from the duration, as FROST's phase parameter may.
        let (duration, period, gains) = (0.17, 0.171, [100.0, 20.0]);
        let at = |s: f64| {
            let t = s * duration;
            let [b, db, ddb] = evaluate(&alpha, t / period);
            [b, db / period, ddb / (period * period)]
        };
        let rows = |block: &dyn Fn(&[f64], &mut Vec<f64>), x: &[f64]| {
            let mut out = Vec::new();
            block(x, &mut out);
            out
        };
        let start = |x: &[f64], out: &mut Vec<f64>| OutputAtStart.eval(x, &[], out);
        let [q, qd, _] = at(0.0);
        let x0: Vec<f64> = [q, qd].into_iter().chain(alpha).chain([period]).collect();
        assert!(rows(&start, &x0).iter().all(|r| r.abs() < 1e-12), "{:?}", rows(&start, &x0));
        for &s in &[0.0, 0.3, 0.75, 1.0] {
            let [q, qd, qdd] = at(s);
            let output = OutputDynamics { phase: s, gains, copy: false };
            let dynamics = |x: &[f64], out: &mut Vec<f64>| output.eval(x, &[], out);
            let x: Vec<f64> = [q, qd, qdd].into_iter().chain(alpha).chain([duration, period]).collect();
            assert!(rows(&dynamics, &x)[0].abs() < 1e-9, "s = {s}: {:?}", rows(&dynamics, &x));
            // Off the polynomial by dq, dqd, dqdd, the row is dqdd + k_d dqd + k_p dq.
            let moved: Vec<f64> =
                [q + 1e-3, qd - 2e-3, qdd + 0.5].into_iter().chain(alpha).chain([duration, period]).collect();
            let expected = 0.5 + 20.0 * -2e-3 + 100.0 * 1e-3;
            assert!((rows(&dynamics, &moved)[0] - expected).abs() < 1e-9);
        }
        // A per-point copy's deviations and phase offset move the polynomial and its phase: the
        // row vanishes on the polynomial of `alpha + d alpha` at `(o + s (T + dT)) / (P + dP)`.
        let (deviation, offset) = ([1e-3, -2e-3, 0.0, 5e-3, 0.0, 1e-3], 2e-3);
        let (dt, dp) = (1e-4, -2e-4);
        let moved_alpha: Vec<f64> = alpha.iter().zip(&deviation).map(|(a, d)| a + d).collect();
        for &s in &[0.0, 0.3, 1.0] {
            let p = period + dp;
            let [b, db, ddb] = evaluate(&moved_alpha, (offset + s * (duration + dt)) / p);
            let [q, qd, qdd] = [b, db / p, ddb / (p * p)];
            let output = OutputDynamics { phase: s, gains, copy: true };
            let dynamics = |x: &[f64], out: &mut Vec<f64>| output.eval(x, &[], out);
            let with = |copy: &[f64]| -> Vec<f64> {
                [q, qd, qdd].into_iter().chain(alpha).chain([duration, period]).chain(copy.iter().copied()).collect()
            };
            let copy: Vec<f64> = deviation.iter().copied().chain([dt, dp, offset]).collect();
            assert!(rows(&dynamics, &with(&copy))[0].abs() < 1e-9, "s = {s}: {:?}", rows(&dynamics, &with(&copy)));
            let none = vec![0.0; COEFFICIENTS + 3];
            assert!(rows(&dynamics, &with(&none))[0].abs() > 1e-3, "s = {s}: {:?}", rows(&dynamics, &with(&none)));
        }
    }

    #[test]
    fn differences_vanish_exactly_on_the_accelerations_of_a_polynomial() {
        let alpha = [0.3, -0.2, 0.5, 1.1, 0.7, -0.4];
        let duration = 0.17;
        let phases: Vec<f64> = (0..=20).map(|k| k as f64 / 20.0).collect();
        let acc: Vec<f64> = phases.iter().map(|&s| evaluate(&alpha, s)[2] / (duration * duration)).collect();
        let difference = |window: &[f64]| -> f64 {
            let mut out = Vec::new();
            AccelerationDifference.eval(window, &[], &mut out);
            out[0]
        };
        let largest = acc.windows(ORDER).map(|w| difference(w).abs()).fold(0.0, f64::max);
        assert!(largest < 1e-9 * acc.iter().fold(0.0f64, |a, b| a.max(b.abs())), "{largest}");
        // A polynomial of one degree more is caught.
        let quartic: Vec<f64> = phases.iter().map(|s| s.powi(ORDER as i32 - 1)).collect();
        assert!(quartic.windows(ORDER).all(|w| difference(w).abs() > 1e-6));
        // The coefficients come back from the first state and the accelerations.
        let [r0, db0, _] = evaluate(&alpha, 0.0);
        let (back, error) = coefficients(r0, db0 / duration, duration, &phases, &acc);
        assert!(error < 1e-9, "{error}");
        for (a, b) in alpha.iter().zip(&back) {
            assert!((a - b).abs() < 1e-12, "{alpha:?} vs {back:?}");
        }
    }
}
