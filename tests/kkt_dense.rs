//! The sparse LDL^T of `gaitopt::kkt` against a dense reference (nalgebra's symmetric
//! eigendecomposition for the inertia, the residual for the solution): random symmetric
//! indefinite matrices, KKT-structured ones with an empty or regularised (2,2) block, and singular
//! and nearly singular ones. Triplets come in either triangle, shuffled, with split duplicates.

use gaitopt::kkt::{FactorOptions, Inertia, KktError, Pairing, SymbolicLdl};
use nalgebra::{DMatrix, SymmetricEigen};
use rand::rngs::StdRng;
use rand::seq::SliceRandom;
use rand::{Rng, SeedableRng};

/// A symmetric matrix as shuffled triplets: each entry in a random triangle, some split into two
/// duplicates that sum to it.
struct Triplets {
    n: usize,
    rows: Vec<usize>,
    cols: Vec<usize>,
    values: Vec<f64>,
}

impl Triplets {
    fn from_dense(a: &DMatrix<f64>, keep_zero_diagonal: bool, rng: &mut StdRng) -> Self {
        let n = a.nrows();
        let mut entries = Vec::new();
        for j in 0..n {
            for i in j..n {
                let v = a[(i, j)];
                if v != 0.0 || (i == j && keep_zero_diagonal) {
                    let (r, c) = if rng.random_bool(0.5) { (i, j) } else { (j, i) };
                    if rng.random_bool(0.2) {
                        let part = rng.random_range(-1.0..1.0) * v;
                        entries.push((r, c, part));
                        entries.push((c, r, v - part));
                    } else {
                        entries.push((r, c, v));
                    }
                }
            }
        }
        entries.shuffle(rng);
        Triplets {
            n,
            rows: entries.iter().map(|e| e.0).collect(),
            cols: entries.iter().map(|e| e.1).collect(),
            values: entries.iter().map(|e| e.2).collect(),
        }
    }
}

/// The inertia of a dense symmetric matrix, eigenvalues below `tol * max |eigenvalue|` as zero.
fn dense_inertia(a: &DMatrix<f64>, tol: f64) -> Inertia {
    let eig = SymmetricEigen::new(a.clone()).eigenvalues;
    let scale = eig.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let mut inertia = Inertia::default();
    for &l in eig.iter() {
        if l.abs() <= tol * scale {
            inertia.zero += 1;
        } else if l > 0.0 {
            inertia.positive += 1;
        } else {
            inertia.negative += 1;
        }
    }
    inertia
}

/// Smallest |eigenvalue| over the largest.
fn reciprocal_condition(a: &DMatrix<f64>) -> f64 {
    let eig = SymmetricEigen::new(a.clone()).eigenvalues;
    let max = eig.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    eig.iter().fold(f64::INFINITY, |m, v| m.min(v.abs())) / max
}

/// A random sparse symmetric matrix with entries of both signs and magnitudes over `decades`.
fn random_symmetric(n: usize, density: f64, decades: f64, rng: &mut StdRng) -> DMatrix<f64> {
    let mut a = DMatrix::zeros(n, n);
    for j in 0..n {
        for i in j..n {
            if i == j || rng.random_bool(density) {
                let v = rng.random_range(-1.0..1.0) * 10f64.powf(rng.random_range(0.0..decades));
                a[(i, j)] = v;
                a[(j, i)] = v;
            }
        }
    }
    a
}

/// `[H J^T; J -delta I]` with H (n x n) symmetric and possibly indefinite, J (m x n) sparse with
/// one guaranteed entry per row.
fn random_kkt(n: usize, m: usize, delta: f64, rng: &mut StdRng) -> DMatrix<f64> {
    let mut k = DMatrix::zeros(n + m, n + m);
    let h = random_symmetric(n, 0.15, 2.0, rng);
    k.view_mut((0, 0), (n, n)).copy_from(&h);
    for c in 0..m {
        let mut put = |j: usize, v: f64| {
            k[(n + c, j)] = v;
            k[(j, n + c)] = v;
        };
        put(rng.random_range(0..n), rng.random_range(0.5..2.0));
        for j in 0..n {
            if rng.random_bool(0.1) {
                put(j, rng.random_range(-3.0..3.0));
            }
        }
        k[(n + c, n + c)] = -delta;
    }
    k
}

/// A KKT matrix shaped like a periodic collocation problem: `stages` stages of `vars`
/// variables, each with `cons` constraints on its own and the next stage's variables (the last
/// on the first's), H coupling neighbouring stages; variables first, constraints last.
fn chain_kkt(stages: usize, vars: usize, cons: usize, rng: &mut StdRng) -> DMatrix<f64> {
    let n = stages * vars;
    let m = stages * cons;
    let mut k = DMatrix::zeros(n + m, n + m);
    let var = |stage: usize, i: usize| (stage % stages) * vars + i;
    for s in 0..stages {
        for i in 0..vars {
            for j in 0..=i {
                if i == j || rng.random_bool(0.3) {
                    let v = rng.random_range(-1.0..1.0) * if i == j { 4.0 } else { 1.0 };
                    k[(var(s, i), var(s, j))] = v;
                    k[(var(s, j), var(s, i))] = v;
                }
            }
            let (a, b) = (var(s, i), var(s + 1, rng.random_range(0..vars)));
            let v = rng.random_range(-0.5..0.5);
            k[(a, b)] = v;
            k[(b, a)] = v;
        }
        for c in 0..cons {
            let row = n + s * cons + c;
            for j in 0..vars {
                for stage in [s, s + 1] {
                    if (stage == s && j == c) || rng.random_bool(0.25) {
                        let v = rng.random_range(-2.0..2.0);
                        k[(row, var(stage, j))] = v;
                        k[(var(stage, j), row)] = v;
                    }
                }
            }
        }
    }
    k
}

/// Every way of analysing a KKT matrix with `m` trailing constraint rows.
fn kkt_pairings(t: &Triplets, m: usize) -> [Pairing<'_>; 3] {
    [Pairing::None, Pairing::WeakDiagonal(&t.values), Pairing::Constraints { values: &t.values, rows: m }]
}

/// Asserts, for every way of analysing the KKT matrix `a` (as `t`, `m` constraint rows), the
/// dense reference's inertia and a backward error below 1e-14.
fn check_every_pairing(a: &DMatrix<f64>, t: &Triplets, m: usize, label: &str, rng: &mut StdRng) {
    let expected = dense_inertia(a, 1e-13);
    for pairing in kkt_pairings(t, m) {
        let (inertia, residual) = check_solution(a, t, pairing, rng);
        assert_eq!(inertia, expected, "{label}, {pairing:?}");
        assert!(residual < 1e-14, "{label}, {pairing:?}: backward error {residual:e}");
    }
}

/// The inertia, and the normwise backward error |A x - b| / (|A| |x| + |b|) (infinity norms) of
/// the solver's solution of a random right-hand side.
fn check_solution(a: &DMatrix<f64>, t: &Triplets, pairing: Pairing<'_>, rng: &mut StdRng) -> (Inertia, f64) {
    let symbolic = SymbolicLdl::analyse(t.n, &t.rows, &t.cols, pairing).unwrap();
    let numeric = symbolic.factor(&t.values, FactorOptions::default());
    let b: Vec<f64> = (0..t.n).map(|_| rng.random_range(-1.0..1.0)).collect();
    let mut x = b.clone();
    numeric.solve(&symbolic, &mut x, 5, 1e-15);
    let (x, b) = (nalgebra::DVector::from_column_slice(&x), nalgebra::DVector::from_column_slice(&b));
    let r = a * &x - &b;
    let norm_a = a.row_iter().map(|row| row.iter().map(|v| v.abs()).sum::<f64>()).fold(0.0, f64::max);
    (numeric.inertia(), r.amax() / (norm_a * x.amax() + b.amax()))
}

#[test]
fn inertia_and_solutions_of_random_symmetric_indefinite_matrices_match_the_dense_reference() {
    let mut rng = StdRng::seed_from_u64(9);
    let mut checked = 0;
    for case in 0..60 {
        let n = rng.random_range(1..50);
        let a = random_symmetric(n, rng.random_range(0.02..0.4), 3.0, &mut rng);
        if reciprocal_condition(&a) < 1e-9 {
            continue;
        }
        let t = Triplets::from_dense(&a, case % 2 == 0, &mut rng);
        let expected = dense_inertia(&a, 1e-12);
        for pairing in [Pairing::None, Pairing::WeakDiagonal(&t.values)] {
            let (inertia, residual) = check_solution(&a, &t, pairing, &mut rng);
            assert_eq!(inertia, expected, "case {case} (n = {n}, {pairing:?})");
            assert!(residual < 1e-14, "case {case}: backward error {residual:e}");
        }
        checked += 1;
    }
    assert!(checked > 40, "only {checked} well-conditioned cases");
}

#[test]
fn kkt_matrices_with_an_empty_or_regularised_constraint_block_have_the_reference_inertia_and_solution() {
    let mut rng = StdRng::seed_from_u64(27);
    for case in 0..50 {
        let n = rng.random_range(2..60);
        let m = rng.random_range(1..=n);
        let delta = if case % 2 == 0 { 0.0 } else { 1e-8 };
        let a = random_kkt(n, m, delta, &mut rng);
        if reciprocal_condition(&a) < 1e-10 {
            continue;
        }
        let t = Triplets::from_dense(&a, true, &mut rng);
        check_every_pairing(&a, &t, m, &format!("case {case} (n = {n}, m = {m}, delta {delta})"), &mut rng);
    }
}

#[test]
fn a_collocation_shaped_kkt_matrix_on_two_threads_or_one_has_the_reference_inertia_and_solution() {
    let mut rng = StdRng::seed_from_u64(41);
    for case in 0..2 {
        let (stages, vars, cons) = (48, 12, 8);
        let a = chain_kkt(stages, vars, cons, &mut rng);
        let t = Triplets::from_dense(&a, true, &mut rng);
        let expected = dense_inertia(&a, 1e-13);
        let pairing = Pairing::Constraints { values: &t.values, rows: stages * cons };
        let symbolic = SymbolicLdl::analyse(t.n, &t.rows, &t.cols, pairing).unwrap();
        assert!(symbolic.parallel_subtrees() >= 2, "case {case}: {} subtrees", symbolic.parallel_subtrees());
        let (inertia, residual) = check_solution(&a, &t, pairing, &mut rng);
        assert_eq!(inertia, expected, "case {case}");
        assert!(residual < 1e-14, "case {case}: backward error {residual:e}");
        // One thread runs the two threads' subtrees one after the other: the same factors.
        let b: Vec<f64> = (0..t.n).map(|_| rng.random_range(-1.0..1.0)).collect();
        let factor_and_solve = |parallel| {
            let numeric = symbolic.factor(&t.values, FactorOptions { parallel, ..Default::default() });
            let mut x = b.clone();
            numeric.solve_once(&symbolic, &mut x);
            (numeric.inertia(), numeric.factor_entries(), numeric.delayed_pivots(), x)
        };
        assert_eq!(factor_and_solve(false), factor_and_solve(true), "case {case}");
    }
}

#[test]
fn kkt_matrices_with_fronts_of_several_panels_have_the_reference_inertia_and_solution() {
    // Dense enough that the last fronts hold about 100 fully summed variables (panels of 32),
    // with zero-diagonal constraint rows that fail in one panel and pivot in a later one.
    let mut rng = StdRng::seed_from_u64(53);
    for case in 0..6 {
        let n = rng.random_range(60..90);
        let m = rng.random_range(30..=50);
        let a = random_kkt(n, m, 0.0, &mut rng);
        if reciprocal_condition(&a) < 1e-10 {
            continue;
        }
        let t = Triplets::from_dense(&a, true, &mut rng);
        check_every_pairing(&a, &t, m, &format!("case {case} (n = {n}, m = {m})"), &mut rng);
    }
}

#[test]
fn a_kkt_matrix_with_dependent_constraints_is_reported_singular_with_its_rank() {
    let mut rng = StdRng::seed_from_u64(3);
    let mut checked = 0;
    for case in 0..30 {
        let n = rng.random_range(3..40);
        let m = rng.random_range(2..=n);
        let mut a = random_kkt(n, m, 0.0, &mut rng);
        // H positive definite, so that only the constraints can make K singular.
        for i in 0..n {
            a[(i, i)] = (0..n).map(|j| a[(i, j)].abs()).sum::<f64>() + 1.0;
        }
        // The last constraint row repeats the first, scaled: K loses exactly one rank.
        for j in 0..n {
            let v = 2.0 * a[(n, j)];
            a[(n + m - 1, j)] = v;
            a[(j, n + m - 1)] = v;
        }
        let expected = dense_inertia(&a, 1e-12);
        if expected.zero != 1 {
            // The random J was rank deficient already.
            continue;
        }
        checked += 1;
        let t = Triplets::from_dense(&a, true, &mut rng);
        for pairing in kkt_pairings(&t, m) {
            let symbolic = SymbolicLdl::analyse(t.n, &t.rows, &t.cols, pairing).unwrap();
            let numeric = symbolic.factor(&t.values, FactorOptions::default());
            assert!(numeric.is_singular(), "case {case}: inertia {:?}", numeric.inertia());
            assert_eq!(numeric.rank(), n + m - 1, "case {case}: inertia {:?}", numeric.inertia());
        }
    }
    assert!(checked >= 15, "only {checked} cases of rank deficiency one");
}

#[test]
fn a_nearly_singular_kkt_matrix_keeps_its_inertia_and_a_small_backward_error() {
    let mut rng = StdRng::seed_from_u64(5);
    for case in 0..20 {
        let n = rng.random_range(3..40);
        let m = rng.random_range(2..=n);
        let mut a = random_kkt(n, m, 1e-8, &mut rng);
        for i in 0..n {
            a[(i, i)] = (0..n).map(|j| a[(i, j)].abs()).sum::<f64>() + 1.0;
        }
        // The last constraint row is the first plus a perturbation of 1e-7: nearly dependent.
        for j in 0..n {
            let v = a[(n, j)] + if a[(n, j)] != 0.0 { 1e-7 } else { 0.0 };
            a[(n + m - 1, j)] = v;
            a[(j, n + m - 1)] = v;
        }
        if reciprocal_condition(&a) < 1e-15 {
            continue;
        }
        let expected = dense_inertia(&a, 1e-15);
        let t = Triplets::from_dense(&a, true, &mut rng);
        for pairing in kkt_pairings(&t, m) {
            let symbolic = SymbolicLdl::analyse(t.n, &t.rows, &t.cols, pairing).unwrap();
            let numeric = symbolic.factor(&t.values, FactorOptions::default());
            assert_eq!(numeric.inertia(), expected, "case {case}, {pairing:?}");
            let b: Vec<f64> = (0..t.n).map(|_| rng.random_range(-1.0..1.0)).collect();
            let mut x = b.clone();
            let (backward_error, _) = numeric.solve(&symbolic, &mut x, 10, 1e-16);
            assert!(backward_error < 1e-14, "case {case}, {pairing:?}: backward error {backward_error:e}");
        }
    }
}

#[test]
fn a_raised_pivot_threshold_keeps_inertia_and_accuracy() {
    let mut rng = StdRng::seed_from_u64(11);
    let a = random_kkt(40, 25, 0.0, &mut rng);
    let t = Triplets::from_dense(&a, true, &mut rng);
    let expected = dense_inertia(&a, 1e-13);
    let symbolic =
        SymbolicLdl::analyse(t.n, &t.rows, &t.cols, Pairing::Constraints { values: &t.values, rows: 25 }).unwrap();
    for threshold in [1e-8, 1e-4, 0.01, 0.1, 0.5] {
        let numeric = symbolic.factor(&t.values, FactorOptions { pivot_threshold: threshold, ..Default::default() });
        assert_eq!(numeric.inertia(), expected, "threshold {threshold}");
        let mut x = vec![1.0; t.n];
        let (error, _) = numeric.solve(&symbolic, &mut x, 5, 1e-15);
        assert!(error < 1e-14, "threshold {threshold}: backward error {error:e}");
    }
}

#[test]
fn a_pattern_with_an_index_outside_the_matrix_is_an_error() {
    let err = SymbolicLdl::analyse(3, &[0, 1, 3], &[0, 1, 2], Pairing::None).unwrap_err();
    assert_eq!(err, KktError::IndexOutOfRange { entry: 2, row: 3, col: 2, n: 3 });
    let err = SymbolicLdl::analyse(3, &[0, 1], &[0], Pairing::None).unwrap_err();
    assert_eq!(err, KktError::LengthMismatch { rows: 2, cols: 1 });
}

#[test]
fn a_refactorisation_in_reused_storage_equals_a_fresh_factorisation() {
    // Storage left by a larger matrix of another pattern (fronts, stacks and positions of other
    // sizes), then by the same pattern with other values: neither may leak into the factors.
    let mut rng = StdRng::seed_from_u64(67);
    let big = random_kkt(85, 45, 0.0, &mut rng);
    let big = Triplets::from_dense(&big, true, &mut rng);
    let (stages, vars, cons) = (48, 12, 8);
    let a = chain_kkt(stages, vars, cons, &mut rng);
    let t = Triplets::from_dense(&a, true, &mut rng);
    let other: Vec<f64> = t.values.iter().map(|v| v * rng.random_range(0.5..2.0)).collect();
    let symbolic_big = SymbolicLdl::analyse(big.n, &big.rows, &big.cols, Pairing::None).unwrap();
    let pairing = Pairing::Constraints { values: &t.values, rows: stages * cons };
    let symbolic = SymbolicLdl::analyse(t.n, &t.rows, &t.cols, pairing).unwrap();
    assert!(symbolic.parallel_subtrees() >= 2, "{} subtrees", symbolic.parallel_subtrees());

    let b: Vec<f64> = (0..t.n).map(|_| rng.random_range(-1.0..1.0)).collect();
    let solve = |numeric: &gaitopt::kkt::NumericLdl| {
        let mut x = b.clone();
        numeric.solve_once(&symbolic, &mut x);
        x
    };
    let options = FactorOptions::default();
    let fresh = symbolic.factor(&t.values, options);
    let after_big = symbolic.refactor(&t.values, options, symbolic_big.factor(&big.values, options));
    let after_other = symbolic.refactor(&t.values, options, symbolic.factor(&other, options));
    for (label, numeric) in [("after another pattern", &after_big), ("after other values", &after_other)] {
        assert_eq!(numeric.inertia(), fresh.inertia(), "{label}");
        assert_eq!(numeric.factor_entries(), fresh.factor_entries(), "{label}");
        assert_eq!(solve(numeric), solve(&fresh), "{label}");
    }
    assert_eq!(fresh.inertia(), dense_inertia(&a, 1e-13));
}
