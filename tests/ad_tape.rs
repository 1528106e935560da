//! The tape against exact oracles (num-dual) and finite differences on functions written once
//! for every scalar type, plus its structural promises: folding, merging, dead-code elimination,
//! patterns, parameters, recovery after a panic, and refusal to mix recordings.

mod ad_support;

use ad_support::{check_function, dense_jacobian_tape, random_vector, rng, TestFn};
use gaitopt::ad::{AVar, Scalar, Tape, Workspace};

/// Elementary operations in many combinations, including repeated operands, a constant output,
/// a copied input and parameter-dependent terms.
struct Elementary;

impl TestFn for Elementary {
    fn call<T: Scalar>(&self, x: &[T], p: &[T]) -> Vec<T> {
        let (a, b, c, d) = (x[0], x[1], x[2], x[3]);
        let s = (a * a + b * b + 1.0).sqrt();
        vec![
            a * b * c + d / (c * c + 2.0),
            (a + b).sin() * (c - d).cos() / s,
            p[0] * a * a - p[1] / (b * b + 1.0) + s * s,
            x[2],
            T::constant(3.5),
            (a / b.cos()).sin() - (d * p[0]).cos() * p[1],
            a + a - b * 0.5 + T::one() * c,
            (c * c * c + d).sqrt() * p[1],
        ]
    }
}

/// The 3x3 product of rotations about z, y, x, z, ... by the inputs, entry by entry.
struct RotationChain;

fn matmul<T: Scalar>(a: &[T; 9], b: &[T; 9]) -> [T; 9] {
    let mut out = [T::zero(); 9];
    for i in 0..3 {
        for j in 0..3 {
            for k in 0..3 {
                out[3 * i + j] += a[3 * i + k] * b[3 * k + j];
            }
        }
    }
    out
}

fn axis_rotation<T: Scalar>(axis: usize, angle: T) -> [T; 9] {
    let (s, c) = angle.sin_cos();
    let (z, o) = (T::zero(), T::one());
    match axis {
        0 => [o, z, z, z, c, -s, z, s, c],
        1 => [c, z, s, z, o, z, -s, z, c],
        _ => [c, -s, z, s, c, z, z, z, o],
    }
}

impl TestFn for RotationChain {
    fn call<T: Scalar>(&self, x: &[T], _p: &[T]) -> Vec<T> {
        let mut r = axis_rotation(2, T::zero());
        for (k, &angle) in x.iter().enumerate() {
            r = matmul(&r, &axis_rotation((k + 2) % 3, angle));
        }
        r.to_vec()
    }
}

/// Inverse dynamics of a planar arm of point masses on massless links under gravity: inputs are
/// joint angles, rates and accelerations (3 n), parameters the masses then the link lengths.
struct PlanarArm {
    links: usize,
}

impl TestFn for PlanarArm {
    fn call<T: Scalar>(&self, x: &[T], p: &[T]) -> Vec<T> {
        let n = self.links;
        let (q, v, a) = (&x[..n], &x[n..2 * n], &x[2 * n..]);
        let (mass, length) = (&p[..n], &p[n..]);
        let (mut theta, mut omega, mut alpha) = (T::zero(), T::zero(), T::zero());
        let mut pos = vec![[T::zero(); 2]; n + 1];
        let mut acc = vec![[T::zero(); 2]; n + 1];
        for k in 0..n {
            theta += q[k];
            omega += v[k];
            alpha += a[k];
            let (s, c) = theta.sin_cos();
            let w2 = omega * omega;
            pos[k + 1] = [pos[k][0] + length[k] * c, pos[k][1] + length[k] * s];
            acc[k + 1] = [acc[k][0] - length[k] * (s * alpha + c * w2), acc[k][1] + length[k] * (c * alpha - s * w2)];
        }
        (0..n)
            .map(|j| {
                let mut tau = T::zero();
                for i in j + 1..=n {
                    let f = [mass[i - 1] * acc[i][0], mass[i - 1] * (acc[i][1] + 9.81)];
                    let r = [pos[i][0] - pos[j][0], pos[i][1] - pos[j][1]];
                    tau += r[0] * f[1] - r[1] * f[0];
                }
                tau
            })
            .collect()
    }
}

#[test]
fn elementary_operations_match_oracles() {
    let tape = check_function(&Elementary, &[0.3, -0.7, 1.1, 0.4], &[1.5, -0.8], 5, 1);
    assert_eq!(tape.num_outputs(), 8);
    // The constant output and the copied input have exactly the obvious rows.
    assert!(tape.jacobian_pattern().iter().all(|&(k, _)| k != 4));
    let row3: Vec<_> = tape.jacobian_pattern().iter().filter(|e| e.0 == 3).collect();
    assert_eq!(row3, [&(3, 2)]);
}

#[test]
fn rotation_chain_matches_oracles() {
    let mut r = rng(2);
    let x0 = random_vector(&mut r, 7, -2.0, 2.0);
    check_function(&RotationChain, &x0, &[], 4, 3);
}

#[test]
fn planar_arm_dynamics_match_oracles() {
    let links = 4;
    let mut r = rng(4);
    let x0 = random_vector(&mut r, 3 * links, -1.0, 1.0);
    let p0 = [1.0, 0.8, 0.6, 0.4, 0.5, 0.4, 0.3, 0.2];
    let tape = check_function(&PlanarArm { links }, &x0, &p0, 4, 5);
    // Inverse dynamics is linear in the accelerations: no (a, a) entry in the Hessian, and the
    // seed directions need not include the accelerations.
    let a = 2 * links..3 * links;
    assert!(tape.hessian_pattern().iter().all(|&(i, j)| !(a.contains(&i) && a.contains(&j))));
    assert!(tape.hessian_pattern().iter().any(|&(i, _)| a.contains(&i)));
    assert!(tape.num_hessian_directions() <= 2 * links);
}

#[test]
fn folding_keeps_structural_zeros_off_the_tape() {
    let tape = Tape::record(&[2.0, 3.0], &[], |x, _| {
        let zero = x[0] * 0.0;
        let copy = x[1] * 1.0 + 0.0 - AVar::constant(0.0);
        let neg = 0.0 - x[0];
        let folded = (AVar::constant(2.0) * 3.0).sin();
        assert!(zero.is_constant() && folded.is_constant() && !copy.is_constant());
        vec![zero, copy, neg, folded, x[0] / 1.0, zero * x[1] + x[0]]
    });
    assert_eq!(tape.num_operations(), 1, "only the negation should be recorded");
    assert_eq!(tape.jacobian_pattern(), &[(1, 1), (2, 0), (4, 0), (5, 0)]);
    assert!(tape.hessian_pattern().is_empty());
    let mut ws = Workspace::default();
    let mut y = [0.0; 6];
    let mut jac = [0.0; 4];
    tape.jacobian(&mut ws, &[5.0, 7.0], &[], &mut y, &mut jac);
    assert_eq!(y, [0.0, 7.0, -5.0, 6.0_f64.sin(), 5.0, 5.0]);
    assert_eq!(jac, [1.0, -1.0, 1.0, 1.0]);
}

#[test]
fn repeated_operations_are_merged_and_dead_ones_dropped() {
    let tape = Tape::record(&[0.5, 0.25], &[], |x, _| {
        let unused = (x[0] * x[1]).cos() + x[1].sqrt();
        let _ = unused;
        let s1 = x[0].sin();
        let s2 = x[0].sin();
        vec![s1 * x[1] + x[1] * s2]
    });
    // sin once, one product (commuted operands merge), one sum.
    assert_eq!(tape.num_operations(), 3);
}

#[test]
fn parameters_are_read_at_each_evaluation() {
    let tape = Tape::record(&[1.0], &[2.0, 3.0], |x, p| vec![p[0] * x[0] * x[0] + p[1], p[1] * p[0]]);
    assert_eq!(tape.num_params(), 2);
    assert_eq!(tape.jacobian_pattern(), &[(0, 0)]);
    let mut ws = Workspace::default();
    let mut y = [0.0; 2];
    let mut jac = [0.0; 1];
    tape.jacobian(&mut ws, &[4.0], &[-1.0, 10.0], &mut y, &mut jac);
    assert_eq!(y, [-16.0 + 10.0, -10.0]);
    assert_eq!(jac, [-8.0]);
    let mut h = [0.0; 1];
    tape.hessian(&mut ws, &[4.0], &[5.0, 10.0], &[2.0, 7.0], &mut h);
    assert_eq!(h, [20.0]);
}

#[test]
fn one_workspace_serves_tapes_of_different_sizes() {
    let mut r = rng(6);
    let big_x = random_vector(&mut r, 12, -1.0, 1.0);
    let p = [1.0, 0.8, 0.6, 0.4, 0.5, 0.4, 0.3, 0.2];
    let arm = PlanarArm { links: 4 };
    let big = Tape::record(&big_x, &p, |x, p| arm.call(x, p));
    let small = Tape::record(&[0.1, 0.2, 0.3], &[], |x, p| RotationChain.call(x, p));
    let (mut shared, mut fresh) = (Workspace::default(), Workspace::default());
    for round in 0..3 {
        let xs = random_vector(&mut r, 3, -1.0, 1.0);
        let xb = random_vector(&mut r, 12, -1.0, 1.0);
        let w = random_vector(&mut r, 9, -1.0, 1.0);
        let mut h_shared = vec![0.0; small.hessian_pattern().len()];
        let mut h_fresh = h_shared.clone();
        if round > 0 {
            let wb = random_vector(&mut r, 4, -1.0, 1.0);
            let mut hb = vec![0.0; big.hessian_pattern().len()];
            big.hessian(&mut shared, &xb, &p, &wb, &mut hb);
        }
        small.hessian(&mut shared, &xs, &[], &w, &mut h_shared);
        small.hessian(&mut fresh, &xs, &[], &w, &mut h_fresh);
        assert_eq!(h_shared, h_fresh);
        assert_eq!(
            dense_jacobian_tape(&small, &mut shared, &xs, &[]),
            dense_jacobian_tape(&small, &mut fresh, &xs, &[])
        );
    }
}

#[test]
fn a_panic_while_recording_leaves_no_trace() {
    let result = std::panic::catch_unwind(|| {
        Tape::record(&[1.0, 2.0], &[], |x, _| {
            let _partial = x[0] * x[1];
            panic!("model failed");
        })
    });
    assert!(result.is_err());
    let tape = Tape::record(&[3.0], &[], |x, _| vec![x[0] * x[0]]);
    assert_eq!(tape.num_inputs(), 1);
    assert_eq!(tape.num_operations(), 1);
    let mut y = [0.0];
    tape.eval(&mut Workspace::default(), &[3.0], &[], &mut y);
    assert_eq!(y, [9.0]);
}

#[test]
fn variables_of_another_recording_are_refused() {
    let mut leaked = None;
    Tape::record(&[1.0], &[], |x, _| {
        leaked = Some(x[0]);
        vec![x[0]]
    });
    let stale = leaked.unwrap();
    let result = std::panic::catch_unwind(move || Tape::record(&[2.0], &[], |x, _| vec![x[0] + stale]));
    assert!(result.is_err(), "mixing recordings must fail loudly");
    let outside = std::panic::catch_unwind(move || stale * stale);
    assert!(outside.is_err(), "recorded arithmetic outside a recording must fail loudly");
    // A nested recording is independent of the outer one.
    let tape = Tape::record(&[2.0], &[], |x, _| {
        let inner = Tape::record(&[5.0], &[], |y, _| vec![y[0] * y[0]]);
        assert_eq!(inner.num_operations(), 1);
        vec![x[0] * 3.0]
    });
    assert_eq!(tape.num_operations(), 1);
}

#[test]
fn tapes_are_shareable_between_threads() {
    fn assert_send_sync<T: Send + Sync + Clone>() {}
    assert_send_sync::<Tape>();
    let tape = Tape::record(&[0.3, 0.4], &[], |x, p| RotationChain.call(x, p));
    let reference = dense_jacobian_tape(&tape, &mut Workspace::default(), &[0.1, 0.9], &[]);
    std::thread::scope(|s| {
        for _ in 0..2 {
            let t = tape.clone();
            let want = reference.clone();
            s.spawn(move || assert_eq!(dense_jacobian_tape(&t, &mut Workspace::default(), &[0.1, 0.9], &[]), want));
        }
    });
}
