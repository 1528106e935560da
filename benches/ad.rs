//! Throughput of the tape on a synthetic function: 24 axis rotations applied in turn to a point
//! (sines, cosines, products and sums, like a kinematic chain). Run with `cargo bench --bench ad`.

mod common;

use std::hint::black_box;

use common::{format_seconds, time_per_call};
use gaitopt::ad::{Scalar, Tape, Workspace};

const ANGLES: usize = 24;

/// The point (1, 0.5, 0.25) rotated by R(x_0), ..., R(x_23) about the axes z, y, x, z, ...;
/// the outputs sum the squared coordinates of every stage, per axis.
fn chain<T: Scalar>(x: &[T]) -> Vec<T> {
    let mut p = [T::constant(1.0), T::constant(0.5), T::constant(0.25)];
    let mut sum = [T::zero(); 3];
    for (k, &angle) in x.iter().enumerate() {
        let (s, c) = angle.sin_cos();
        let (i, j) = [(0, 1), (2, 0), (1, 2)][k % 3];
        let (pi, pj) = (p[i], p[j]);
        p[i] = c * pi - s * pj;
        p[j] = s * pi + c * pj;
        for (acc, &v) in sum.iter_mut().zip(&p) {
            *acc += v * v;
        }
    }
    sum.to_vec()
}

fn main() {
    let x: Vec<f64> = (0..ANGLES).map(|i| 0.1 * i as f64 - 1.0).collect();
    let tape = Tape::record(&x, &[], |x, _| chain(x));
    let ops = tape.num_operations();
    println!(
        "rotation chain: {ANGLES} inputs, {ops} operations, {} Jacobian and {} Hessian non-zeros, {} Hessian directions",
        tape.jacobian_pattern().len(),
        tape.hessian_pattern().len(),
        tape.num_hessian_directions()
    );
    let mut ws = Workspace::default();
    let mut y = vec![0.0; 3];
    let mut jac = vec![0.0; tape.jacobian_pattern().len()];
    let mut hess = vec![0.0; tape.hessian_pattern().len()];
    let w = [0.3, -0.7, 1.1];
    let per_op = |t: f64| format_seconds(t / ops as f64);
    let t = time_per_call("f64", || chain(black_box(&x)));
    println!("{:<48} {:>10} per operation", "", per_op(t));
    let t = time_per_call("tape eval", || tape.eval(&mut ws, black_box(&x), &[], &mut y));
    println!("{:<48} {:>10} per operation", "", per_op(t));
    let t = time_per_call("tape Jacobian", || tape.jacobian(&mut ws, black_box(&x), &[], &mut y, &mut jac));
    println!("{:<48} {:>10} per operation", "", per_op(t));
    let t = time_per_call("tape Hessian of w^T f", || tape.hessian(&mut ws, black_box(&x), &[], &w, &mut hess));
    println!("{:<48} {:>10} per operation", "", per_op(t));
}
