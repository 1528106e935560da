//! [`check_derivatives`]: a finite-difference check of an [`Nlp`]'s gradient, Jacobian and
//! Hessian that scales to large sparse problems.
//!
//! Ipopt 3.11's own `derivative_test` searches the whole sparsity structure for every entry it
//! compares, O(n m nnz(J)) for first order and O(m n^2 nnz(H)) for second order, which is hours
//! for a problem of a few thousand variables and constraints. This check indexes the structures
//! by column once, and differentiates the Lagrangian with one fixed, irregular set of multipliers
//! instead of each constraint separately, so it costs `4n` evaluations (first order) plus `4n`
//! (second order) and O(n (m + n)) comparisons. Every entry of the dense Jacobian and of the
//! lower triangle of the Hessian is compared, so a non-zero missing from a structure is caught.

use super::validate::{ProblemData, Triplets};
use super::{EvalError, IpoptError, Nlp};

/// Which derivative a [`DerivativeMismatch`] is in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Derivative {
    /// The objective gradient (row 0).
    Gradient,
    /// The constraint Jacobian.
    Jacobian,
    /// The Hessian of the Lagrangian (lower triangle, row >= column).
    Hessian,
}

/// Settings of [`check_derivatives`].
#[derive(Debug, Clone, PartialEq)]
pub struct DerivativeCheckOptions {
    /// Central-difference step, relative to `max(1, |x_j|)`.
    pub step: f64,
    /// An entry mismatches when `|exact - fd| > tolerance * max(1, |fd|)`.
    pub tolerance: f64,
    /// Whether to check the Hessian too.
    pub second_order: bool,
    /// How many mismatches to keep in the report (all are counted).
    pub max_reported: usize,
}

impl Default for DerivativeCheckOptions {
    fn default() -> Self {
        DerivativeCheckOptions { step: 1e-6, tolerance: 1e-5, second_order: true, max_reported: 20 }
    }
}

/// One derivative entry whose exact and finite-difference values disagree.
#[derive(Debug, Clone, PartialEq)]
pub struct DerivativeMismatch {
    /// Which derivative.
    pub derivative: Derivative,
    /// Row (constraint for the Jacobian, variable for the Hessian, 0 for the gradient).
    pub row: usize,
    /// Column (variable).
    pub column: usize,
    /// The value the problem computed (0 where its structure has no entry).
    pub exact: f64,
    /// The central-difference estimate.
    pub finite_difference: f64,
    /// Whether the structure has an entry at (row, column).
    pub in_structure: bool,
}

/// The outcome of [`check_derivatives`].
#[derive(Debug, Clone, PartialEq)]
pub struct DerivativeReport {
    /// The first mismatches found (at most `max_reported`), in checking order.
    pub mismatches: Vec<DerivativeMismatch>,
    /// Number of mismatching entries.
    pub mismatch_count: usize,
    /// Number of entries compared.
    pub entries_checked: usize,
    /// Largest `|exact - fd| / max(1, |fd|)` over all entries.
    pub max_relative_error: f64,
}

impl DerivativeReport {
    /// Whether every entry matched.
    pub fn is_clean(&self) -> bool {
        self.mismatch_count == 0
    }

    /// Counts one compared entry; true if it mismatches (a NaN on either side does).
    fn mismatches(&mut self, options: &DerivativeCheckOptions, exact: f64, finite_difference: f64) -> bool {
        let error = (exact - finite_difference).abs() / finite_difference.abs().max(1.0);
        self.entries_checked += 1;
        self.max_relative_error = self.max_relative_error.max(error);
        let mismatch = error.is_nan() || error > options.tolerance;
        if mismatch {
            self.mismatch_count += 1;
        }
        mismatch
    }

    /// Compares the `rows` of the exact column `j` (scattered into `column`, its structure
    /// marked in `present`) with their finite differences `fd(row)`, keeping the mismatches.
    #[allow(clippy::too_many_arguments)]
    fn compare_column(
        &mut self,
        options: &DerivativeCheckOptions,
        derivative: Derivative,
        j: usize,
        rows: std::ops::Range<usize>,
        column: &[f64],
        present: &[bool],
        fd: impl Fn(usize) -> f64,
    ) {
        for i in rows {
            let finite_difference = fd(i);
            if self.mismatches(options, column[i], finite_difference) {
                self.keep(
                    options,
                    DerivativeMismatch {
                        derivative,
                        row: i,
                        column: j,
                        exact: column[i],
                        finite_difference,
                        in_structure: present[i],
                    },
                );
            }
        }
    }

    /// Keeps a mismatch if there is room in the report.
    fn keep(&mut self, options: &DerivativeCheckOptions, entry: DerivativeMismatch) {
        if self.mismatches.len() < options.max_reported {
            self.mismatches.push(entry);
        }
    }
}

/// For each column, the (row, value index) of its structure entries.
struct ColumnIndex {
    starts: Vec<usize>,
    entries: Vec<(usize, usize)>,
}

impl ColumnIndex {
    /// Indexes `triplets` by column; with `symmetric`, an off-diagonal (r, c) is also listed as
    /// (c, r).
    fn new(triplets: &Triplets, columns: usize, symmetric: bool) -> ColumnIndex {
        let mut by_column: Vec<Vec<(usize, usize)>> = vec![Vec::new(); columns];
        for (k, (&r, &c)) in triplets.rows.iter().zip(&triplets.columns).enumerate() {
            let (r, c) = (r as usize, c as usize);
            by_column[c].push((r, k));
            if symmetric && r != c {
                by_column[r].push((c, k));
            }
        }
        let mut starts = Vec::with_capacity(columns + 1);
        let mut entries = Vec::new();
        for column in by_column {
            starts.push(entries.len());
            entries.extend(column);
        }
        starts.push(entries.len());
        ColumnIndex { starts, entries }
    }

    /// Zeroes the rows a [`ColumnIndex::scatter`] touched.
    fn clear(touched: &[(usize, usize)], dense: &mut [f64], present: &mut [bool]) {
        for &(row, _) in touched {
            dense[row] = 0.0;
            present[row] = false;
        }
    }

    /// Scatters column `j` of the matrix with `values` into `dense` (summing duplicates) and
    /// marks its rows in `present`; returns the rows touched, to clear afterwards.
    fn scatter<'s>(
        &'s self,
        j: usize,
        values: &[f64],
        dense: &mut [f64],
        present: &mut [bool],
    ) -> &'s [(usize, usize)] {
        let column = &self.entries[self.starts[j]..self.starts[j + 1]];
        for &(row, k) in column {
            dense[row] += values[k];
            present[row] = true;
        }
        column
    }
}

/// Turns an evaluation error into the wrapper's error.
fn evaluated<T>(callback: &'static str, result: Result<T, EvalError>) -> Result<T, IpoptError> {
    result.map_err(|EvalError(message)| IpoptError::Callback { callback, message })
}

/// Compares `nlp`'s derivatives at its start point with central differences of its functions
/// (first order) and of the gradient of its Lagrangian (second order). The structures and start
/// point are checked as for a solve. Ipopt is not involved, and a panic in the problem's code
/// propagates as usual.
pub fn check_derivatives<P: Nlp + ?Sized>(
    nlp: &mut P,
    options: &DerivativeCheckOptions,
) -> Result<DerivativeReport, IpoptError> {
    let data = ProblemData::gather(nlp)?;
    let (n, m) = (data.n, data.m);
    let x0 = data.x;
    let mut report =
        DerivativeReport { mismatches: Vec::new(), mismatch_count: 0, entries_checked: 0, max_relative_error: 0.0 };
    let step = |j: usize| options.step * x0[j].abs().max(1.0);
    let mut x = x0.clone();

    // First order: the gradient entry and the dense Jacobian column of each variable.
    let mut gradient = vec![0.0; n];
    evaluated("objective gradient", nlp.objective_gradient(&x0, &mut gradient))?;
    let mut jacobian = vec![0.0; data.jacobian.len()];
    evaluated("Jacobian values", nlp.jacobian_values(&x0, &mut jacobian))?;
    let jacobian_columns = ColumnIndex::new(&data.jacobian, n, false);
    let (mut g_plus, mut g_minus) = (vec![0.0; m], vec![0.0; m]);
    let mut column = vec![0.0; m];
    let mut present = vec![false; m];
    for j in 0..n {
        let h = step(j);
        x[j] = x0[j] + h;
        let f_plus = evaluated("objective", nlp.objective(&x))?;
        evaluated("constraints", nlp.constraints(&x, &mut g_plus))?;
        x[j] = x0[j] - h;
        let f_minus = evaluated("objective", nlp.objective(&x))?;
        evaluated("constraints", nlp.constraints(&x, &mut g_minus))?;
        x[j] = x0[j];
        let fd = (f_plus - f_minus) / (2.0 * h);
        if report.mismatches(options, gradient[j], fd) {
            report.keep(
                options,
                DerivativeMismatch {
                    derivative: Derivative::Gradient,
                    row: 0,
                    column: j,
                    exact: gradient[j],
                    finite_difference: fd,
                    in_structure: true,
                },
            );
        }
        let touched = jacobian_columns.scatter(j, &jacobian, &mut column, &mut present);
        let fd = |i: usize| (g_plus[i] - g_minus[i]) / (2.0 * h);
        report.compare_column(options, Derivative::Jacobian, j, 0..m, &column, &present, fd);
        ColumnIndex::clear(touched, &mut column, &mut present);
    }
    if !options.second_order {
        return Ok(report);
    }

    // Second order: columns of the Hessian of sigma f + lambda' g, lambda irregular so that no
    // constraint's error is cancelled by another's.
    let sigma = 0.75;
    let lambda: Vec<f64> = (0..m).map(|i| ((i as f64 + 1.0) * 0.618_033_988_75).fract() * 2.0 - 1.0).collect();
    let mut hessian = vec![0.0; data.hessian.len()];
    evaluated("Hessian values", nlp.hessian_values(&x0, sigma, &lambda, &mut hessian))?;
    let hessian_columns = ColumnIndex::new(&data.hessian, n, true);
    let mut lagrangian_gradient = |nlp: &mut P, x: &[f64], out: &mut [f64]| -> Result<(), IpoptError> {
        evaluated("objective gradient", nlp.objective_gradient(x, out))?;
        out.iter_mut().for_each(|v| *v *= sigma);
        evaluated("Jacobian values", nlp.jacobian_values(x, &mut jacobian))?;
        for (k, (&r, &c)) in data.jacobian.rows.iter().zip(&data.jacobian.columns).enumerate() {
            out[c as usize] += lambda[r as usize] * jacobian[k];
        }
        Ok(())
    };
    let (mut l_plus, mut l_minus) = (vec![0.0; n], vec![0.0; n]);
    let mut column = vec![0.0; n];
    let mut present = vec![false; n];
    for j in 0..n {
        let h = step(j);
        x[j] = x0[j] + h;
        lagrangian_gradient(nlp, &x, &mut l_plus)?;
        x[j] = x0[j] - h;
        lagrangian_gradient(nlp, &x, &mut l_minus)?;
        x[j] = x0[j];
        let touched = hessian_columns.scatter(j, &hessian, &mut column, &mut present);
        let fd = |i: usize| (l_plus[i] - l_minus[i]) / (2.0 * h);
        report.compare_column(options, Derivative::Hessian, j, j..n, &column, &present, fd);
        ColumnIndex::clear(touched, &mut column, &mut present);
    }
    Ok(report)
}
