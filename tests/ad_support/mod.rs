//! Shared derivative checks for the tape tests: a tape recorded from a generic function is compared
//! with the same function on f64 (values), on num-dual's `Dual64` / `HyperDual64` (exact first and
//! second derivatives) and with central finite differences.

#![allow(dead_code)]

use gaitopt::ad::{Scalar, Tape, Workspace};
use num_dual::{Dual64, HyperDual64};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

/// A vector function written once for every scalar type.
pub trait TestFn {
    /// y = f(x; p).
    fn call<T: Scalar>(&self, x: &[T], p: &[T]) -> Vec<T>;
}

/// f on plain f64.
pub fn eval_f64(f: &impl TestFn, x: &[f64], p: &[f64]) -> Vec<f64> {
    f.call(x, p)
}

/// Dense Jacobian (row-major, outputs x inputs) from forward-mode duals, one column per pass.
pub fn dense_jacobian_dual(f: &impl TestFn, x: &[f64], p: &[f64]) -> Vec<Vec<f64>> {
    let pd: Vec<Dual64> = p.iter().map(|&v| Dual64::from(v)).collect();
    let mut columns = Vec::new();
    for j in 0..x.len() {
        let xd: Vec<Dual64> =
            x.iter().enumerate().map(|(i, &v)| Dual64::new(v, if i == j { 1.0 } else { 0.0 })).collect();
        columns.push(f.call(&xd, &pd).iter().map(|y| y.eps).collect::<Vec<_>>());
    }
    let m = columns.first().map_or(0, |c| c.len());
    (0..m).map(|k| columns.iter().map(|c| c[k]).collect()).collect()
}

/// Dense Hessian of w^T f from hyper-dual numbers, one entry per pass.
pub fn dense_hessian_hyperdual(f: &impl TestFn, x: &[f64], p: &[f64], w: &[f64]) -> Vec<Vec<f64>> {
    let n = x.len();
    let ph: Vec<HyperDual64> = p.iter().map(|&v| HyperDual64::from(v)).collect();
    let entry = |i: usize, j: usize| -> f64 {
        let xh: Vec<HyperDual64> = x
            .iter()
            .enumerate()
            .map(|(k, &v)| HyperDual64::new(v, if k == i { 1.0 } else { 0.0 }, if k == j { 1.0 } else { 0.0 }, 0.0))
            .collect();
        f.call(&xh, &ph).iter().zip(w).map(|(y, wk)| y.eps1eps2 * wk).sum()
    };
    let lower: Vec<Vec<f64>> = (0..n).map(|i| (0..=i).map(|j| entry(i, j)).collect()).collect();
    (0..n).map(|i| (0..n).map(|j| if j <= i { lower[i][j] } else { lower[j][i] }).collect()).collect()
}

/// Dense Jacobian by central differences of the f64 function.
pub fn dense_jacobian_fd(f: &impl TestFn, x: &[f64], p: &[f64]) -> Vec<Vec<f64>> {
    let m = eval_f64(f, x, p).len();
    let mut jac = vec![vec![0.0; x.len()]; m];
    for j in 0..x.len() {
        let h = 1e-6 * x[j].abs().max(1.0);
        let (mut xp, mut xm) = (x.to_vec(), x.to_vec());
        xp[j] += h;
        xm[j] -= h;
        let (yp, ym) = (eval_f64(f, &xp, p), eval_f64(f, &xm, p));
        for k in 0..m {
            jac[k][j] = (yp[k] - ym[k]) / (2.0 * h);
        }
    }
    jac
}

/// The tape's Jacobian scattered into a dense matrix.
pub fn dense_jacobian_tape(tape: &Tape, ws: &mut Workspace, x: &[f64], p: &[f64]) -> Vec<Vec<f64>> {
    let mut y = vec![0.0; tape.num_outputs()];
    let mut values = vec![0.0; tape.jacobian_pattern().len()];
    tape.jacobian(ws, x, p, &mut y, &mut values);
    let mut jac = vec![vec![0.0; tape.num_inputs()]; tape.num_outputs()];
    for (&(k, i), &v) in tape.jacobian_pattern().iter().zip(&values) {
        jac[k][i] = v;
    }
    jac
}

/// The tape's Hessian of w^T f scattered into a dense symmetric matrix.
pub fn dense_hessian_tape(tape: &Tape, ws: &mut Workspace, x: &[f64], p: &[f64], w: &[f64]) -> Vec<Vec<f64>> {
    let n = tape.num_inputs();
    let mut values = vec![f64::NAN; tape.hessian_pattern().len()];
    tape.hessian(ws, x, p, w, &mut values);
    let mut h = vec![vec![0.0; n]; n];
    for (&(i, j), &v) in tape.hessian_pattern().iter().zip(&values) {
        h[i][j] = v;
        h[j][i] = v;
    }
    h
}

/// Hessian of w^T f by central differences of the gradient J^T w (J from the tape).
pub fn dense_hessian_fd(tape: &Tape, ws: &mut Workspace, x: &[f64], p: &[f64], w: &[f64]) -> Vec<Vec<f64>> {
    let n = x.len();
    let gradient = |ws: &mut Workspace, x: &[f64]| -> Vec<f64> {
        let jac = dense_jacobian_tape(tape, ws, x, p);
        (0..n).map(|i| jac.iter().zip(w).map(|(row, wk)| row[i] * wk).sum()).collect()
    };
    let mut h = vec![vec![0.0; n]; n];
    for j in 0..n {
        let step = 1e-5 * x[j].abs().max(1.0);
        let (mut xp, mut xm) = (x.to_vec(), x.to_vec());
        xp[j] += step;
        xm[j] -= step;
        let (gp, gm) = (gradient(ws, &xp), gradient(ws, &xm));
        for i in 0..n {
            h[i][j] = (gp[i] - gm[i]) / (2.0 * step);
        }
    }
    h
}

/// Largest |a - b| over the largest |b| (at least `floor`): a matrix-relative error.
pub fn relative_error(a: &[Vec<f64>], b: &[Vec<f64>], floor: f64) -> f64 {
    let mut diff: f64 = 0.0;
    let mut scale: f64 = floor;
    for (ra, rb) in a.iter().zip(b) {
        assert_eq!(ra.len(), rb.len());
        for (&u, &v) in ra.iter().zip(rb) {
            diff = diff.max((u - v).abs());
            scale = scale.max(v.abs());
        }
    }
    diff / scale
}

/// Asserts that every entry where `dense` is non-zero is in the pattern.
pub fn assert_pattern_covers(what: &str, pattern: &[(usize, usize)], dense: &[Vec<f64>], lower_only: bool) {
    for (i, row) in dense.iter().enumerate() {
        for (j, &v) in row.iter().enumerate() {
            if v != 0.0 && (!lower_only || i >= j) {
                assert!(
                    pattern.binary_search(&(i, j)).is_ok(),
                    "{what}: non-zero ({i}, {j}) = {v} missing from the pattern"
                );
            }
        }
    }
}

/// Seeded random numbers in [lo, hi).
pub fn random_vector(rng: &mut StdRng, n: usize, lo: f64, hi: f64) -> Vec<f64> {
    (0..n).map(|_| rng.random_range(lo..hi)).collect()
}

/// A deterministic generator for a test.
pub fn rng(seed: u64) -> StdRng {
    StdRng::seed_from_u64(seed)
}

/// At the point (x, p): the tape's values equal the f64 function exactly; its Jacobian and the
/// Hessian of w^T f match num-dual (matrix-relative error under 1e-12) and central differences
/// (under 1e-6); the patterns contain every non-zero of the num-dual results.
pub fn check_state(f: &impl TestFn, tape: &Tape, ws: &mut Workspace, x: &[f64], p: &[f64], w: &[f64]) {
    let mut y = vec![0.0; tape.num_outputs()];
    tape.eval(ws, x, p, &mut y);
    assert_eq!(y, eval_f64(f, x, p), "tape eval differs from the f64 function");

    let jac = dense_jacobian_tape(tape, ws, x, p);
    let jac_dual = dense_jacobian_dual(f, x, p);
    assert_pattern_covers("jacobian", tape.jacobian_pattern(), &jac_dual, false);
    let e = relative_error(&jac, &jac_dual, 1e-12);
    assert!(e < 1e-12, "jacobian vs Dual64: relative error {e:e}");
    let e = relative_error(&jac, &dense_jacobian_fd(f, x, p), 1e-12);
    assert!(e < 1e-6, "jacobian vs central differences: relative error {e:e}");

    let hess = dense_hessian_tape(tape, ws, x, p, w);
    let hess_dual = dense_hessian_hyperdual(f, x, p, w);
    assert_pattern_covers("hessian", tape.hessian_pattern(), &hess_dual, true);
    let e = relative_error(&hess, &hess_dual, 1e-12);
    assert!(e < 1e-12, "hessian vs HyperDual64: relative error {e:e}");
    let e = relative_error(&hess, &dense_hessian_fd(tape, ws, x, p, w), 1e-12);
    assert!(e < 1e-6, "hessian vs central differences: relative error {e:e}");
}

/// Records `f` at (x0, p0) and runs [`check_state`] at `states` random points drawn around the
/// recording point, with random weights.
pub fn check_function(f: &impl TestFn, x0: &[f64], p0: &[f64], states: usize, seed: u64) -> Tape {
    let tape = Tape::record(x0, p0, |x, p| f.call(x, p));
    let mut ws = Workspace::default();
    let mut rng = rng(seed);
    for _ in 0..states {
        let x: Vec<f64> = x0.iter().map(|&v| v + rng.random_range(-0.5..0.5)).collect();
        let p: Vec<f64> = p0.iter().map(|&v| v * rng.random_range(0.5..1.5)).collect();
        let w = random_vector(&mut rng, tape.num_outputs(), -1.0, 1.0);
        check_state(f, &tape, &mut ws, &x, &p, &w);
    }
    tape
}
