//! Gathers a problem's sizes, bounds, start point and sparsity structures from an [`Nlp`] and
//! checks them before Ipopt sees them: each size fits Ipopt's 32-bit indices, each structure
//! entry lies inside its matrix (and the Hessian's in the lower triangle), each bound is a number
//! with lower <= upper, and the start point is finite. The result is in the form Ipopt's C
//! interface takes, built once per solve.

use super::solver::catch_panic as guarded;
use super::{IpoptError, Nlp};

/// A checked problem, ready for `CreateIpoptProblem` and `IpoptSolve`.
pub(super) struct ProblemData {
    pub(super) n: usize,
    pub(super) m: usize,
    pub(super) x_lower: Vec<f64>,
    pub(super) x_upper: Vec<f64>,
    pub(super) g_lower: Vec<f64>,
    pub(super) g_upper: Vec<f64>,
    /// Start point; Ipopt overwrites it with the solution.
    pub(super) x: Vec<f64>,
    /// Start multipliers (zero unless `warm_start`); Ipopt overwrites them with the solution's.
    pub(super) z_lower: Vec<f64>,
    pub(super) z_upper: Vec<f64>,
    pub(super) lambda: Vec<f64>,
    /// Whether the problem supplied start multipliers.
    pub(super) warm_start: bool,
    pub(super) jacobian: Triplets,
    pub(super) hessian: Triplets,
}

/// A sparsity structure as Ipopt takes it: 0-based rows and columns.
pub(super) struct Triplets {
    pub(super) rows: Vec<i32>,
    pub(super) columns: Vec<i32>,
}

impl Triplets {
    /// Number of entries.
    pub(super) fn len(&self) -> usize {
        self.rows.len()
    }
}

impl ProblemData {
    /// Asks `nlp` for everything but function values, and checks it.
    pub(super) fn gather<P: Nlp + ?Sized>(nlp: &P) -> Result<ProblemData, IpoptError> {
        let n = guarded("num_variables", || nlp.num_variables())?;
        let m = guarded("num_constraints", || nlp.num_constraints())?;
        if n == 0 {
            return Err(IpoptError::InvalidSize {
                what: "number of variables",
                got: 0,
                reason: "Ipopt needs at least one variable",
            });
        }
        check_index_range("number of variables", n)?;
        check_index_range("number of constraints", m)?;

        let mut x_lower = vec![f64::NEG_INFINITY; n];
        let mut x_upper = vec![f64::INFINITY; n];
        let mut g_lower = vec![f64::NEG_INFINITY; m];
        let mut g_upper = vec![f64::INFINITY; m];
        guarded("bounds", || nlp.bounds(&mut x_lower, &mut x_upper, &mut g_lower, &mut g_upper))?;
        check_bounds(&VARIABLE_BOUNDS, &x_lower, &x_upper)?;
        check_bounds(&CONSTRAINT_BOUNDS, &g_lower, &g_upper)?;

        let mut x = vec![0.0; n];
        guarded("initial_point", || nlp.initial_point(&mut x))?;
        check_finite("start point", &x)?;

        let mut z_lower = vec![0.0; n];
        let mut z_upper = vec![0.0; n];
        let mut lambda = vec![0.0; m];
        let warm_start =
            guarded("initial_multipliers", || nlp.initial_multipliers(&mut z_lower, &mut z_upper, &mut lambda))?;
        if warm_start {
            check_finite("start multiplier z_lower", &z_lower)?;
            check_finite("start multiplier z_upper", &z_upper)?;
            check_finite("start multiplier lambda", &lambda)?;
        } else {
            // The problem may have written into the slices before saying "none".
            z_lower.fill(0.0);
            z_upper.fill(0.0);
            lambda.fill(0.0);
        }

        let jacobian = guarded("jacobian_structure", || nlp.jacobian_structure())?;
        if m > 0 && jacobian.is_empty() {
            return Err(IpoptError::JacobianStructureSize {
                got: 0,
                constraints: m,
                reason: "a constrained problem needs at least one Jacobian entry",
            });
        }
        let jacobian = Triplets::checked(&JACOBIAN, &jacobian, m, n)?;
        let hessian = guarded("hessian_structure", || nlp.hessian_structure())?;
        if let Some((entry, &(row, column))) = hessian.iter().enumerate().find(|(_, (r, c))| r < c) {
            return Err(IpoptError::HessianUpperTriangle { entry, row, column });
        }
        let hessian = Triplets::checked(&HESSIAN, &hessian, n, n)?;

        Ok(ProblemData {
            n,
            m,
            x_lower,
            x_upper,
            g_lower,
            g_upper,
            x,
            z_lower,
            z_upper,
            lambda,
            warm_start,
            jacobian,
            hessian,
        })
    }
}

/// How error messages name a sparse matrix and its size.
struct MatrixNames {
    matrix: &'static str,
    count: &'static str,
}

const JACOBIAN: MatrixNames = MatrixNames { matrix: "Jacobian", count: "number of Jacobian non-zeros" };
const HESSIAN: MatrixNames = MatrixNames { matrix: "Hessian", count: "number of Hessian non-zeros" };

impl Triplets {
    /// Checks that every entry lies in a `rows` x `columns` matrix and converts to Ipopt's ints.
    fn checked(
        names: &MatrixNames,
        entries: &[(usize, usize)],
        rows: usize,
        columns: usize,
    ) -> Result<Triplets, IpoptError> {
        check_index_range(names.count, entries.len())?;
        let mut triplets =
            Triplets { rows: Vec::with_capacity(entries.len()), columns: Vec::with_capacity(entries.len()) };
        for (entry, &(row, column)) in entries.iter().enumerate() {
            if row >= rows || column >= columns {
                return Err(IpoptError::IndexOutOfRange { matrix: names.matrix, entry, row, column, rows, columns });
            }
            // Both fit: rows and columns were checked against i32::MAX.
            triplets.rows.push(row as i32);
            triplets.columns.push(column as i32);
        }
        Ok(triplets)
    }
}

/// Ipopt indexes with C `int`.
fn check_index_range(what: &'static str, got: usize) -> Result<(), IpoptError> {
    if got > i32::MAX as usize {
        return Err(IpoptError::InvalidSize { what, got, reason: "beyond Ipopt's 32-bit indices" });
    }
    Ok(())
}

fn check_finite(what: &'static str, values: &[f64]) -> Result<(), IpoptError> {
    match values.iter().position(|v| !v.is_finite()) {
        Some(index) => Err(IpoptError::NotFinite { what, index, value: values[index] }),
        None => Ok(()),
    }
}

/// How error messages name a family of bounds.
struct BoundNames {
    what: &'static str,
    lower: &'static str,
    upper: &'static str,
}

const VARIABLE_BOUNDS: BoundNames =
    BoundNames { what: "variable", lower: "variable lower bound", upper: "variable upper bound" };
const CONSTRAINT_BOUNDS: BoundNames =
    BoundNames { what: "constraint", lower: "constraint lower bound", upper: "constraint upper bound" };

/// Bounds are numbers (infinite where absent), no lower bound is +inf, no upper bound -inf, and
/// lower <= upper.
fn check_bounds(names: &BoundNames, lower: &[f64], upper: &[f64]) -> Result<(), IpoptError> {
    for (index, (&l, &u)) in lower.iter().zip(upper).enumerate() {
        if l.is_nan() || l == f64::INFINITY {
            return Err(IpoptError::NotFinite { what: names.lower, index, value: l });
        }
        if u.is_nan() || u == f64::NEG_INFINITY {
            return Err(IpoptError::NotFinite { what: names.upper, index, value: u });
        }
        if l > u {
            return Err(IpoptError::InvertedBounds { what: names.what, index, lower: l, upper: u });
        }
    }
    Ok(())
}
