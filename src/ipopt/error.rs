//! [`IpoptError`]: everything that stops a solve and is not Ipopt's verdict on the problem
//! (a bad option, a problem whose sizes, indices or bounds do not fit, a failed or panicking
//! callback). A solve that runs and does not converge is not an error: it returns a
//! [`Solution`](super::Solution) with its [`Status`](super::Status).

use thiserror::Error;

/// An error of the Ipopt wrapper; each message names what was wrong and where.
#[derive(Debug, Error)]
pub enum IpoptError {
    /// An option that Ipopt does not know, or a value it does not accept.
    #[error("invalid Ipopt option `{name}` = {value}: {reason}")]
    InvalidOption {
        /// The option's name.
        name: String,
        /// The value given, as written by the caller.
        value: String,
        /// Why it was rejected.
        reason: String,
    },

    /// A size that Ipopt cannot take: no variables, or a count beyond its 32-bit indices.
    #[error("invalid problem size: {what} is {got}, {reason}")]
    InvalidSize {
        /// Which size ("number of variables", "number of Jacobian non-zeros", ...).
        what: &'static str,
        /// The size given.
        got: usize,
        /// What it must be.
        reason: &'static str,
    },

    /// A constrained problem whose Jacobian structure is empty, or an unconstrained one whose
    /// structure is not (Ipopt's C interface rejects both).
    #[error("Jacobian structure has {got} entries for {constraints} constraints: {reason}")]
    JacobianStructureSize {
        /// Number of structure entries.
        got: usize,
        /// Number of constraints.
        constraints: usize,
        /// What it must be.
        reason: &'static str,
    },

    /// A structure entry whose row or column is outside the matrix.
    #[error("{matrix} structure entry {entry} is ({row}, {column}), outside the {rows} x {columns} matrix")]
    IndexOutOfRange {
        /// "Jacobian" or "Hessian".
        matrix: &'static str,
        /// Position of the entry in the structure.
        entry: usize,
        /// Its row.
        row: usize,
        /// Its column.
        column: usize,
        /// Number of rows of the matrix.
        rows: usize,
        /// Number of columns of the matrix.
        columns: usize,
    },

    /// A Hessian structure entry above the diagonal (only the lower triangle is given).
    #[error("Hessian structure entry {entry} is ({row}, {column}), above the diagonal: give the lower triangle (row >= column)")]
    HessianUpperTriangle {
        /// Position of the entry in the structure.
        entry: usize,
        /// Its row.
        row: usize,
        /// Its column.
        column: usize,
    },

    /// A lower bound above its upper bound.
    #[error("{what} {index} has lower bound {lower} above upper bound {upper}")]
    InvertedBounds {
        /// "variable" or "constraint".
        what: &'static str,
        /// Index of the variable or constraint.
        index: usize,
        /// Its lower bound.
        lower: f64,
        /// Its upper bound.
        upper: f64,
    },

    /// A NaN, or an infinity where a finite number is needed, in the problem's input data.
    #[error("{what} {index} is {value}, which is not allowed there")]
    NotFinite {
        /// Which data ("variable lower bound", "start point", "start multiplier lambda", ...).
        what: &'static str,
        /// Index into it.
        index: usize,
        /// The offending value.
        value: f64,
    },

    /// A user scaling with the wrong number of factors, or a factor that is not a positive
    /// finite number.
    #[error("user scaling: {reason}")]
    InvalidScaling {
        /// What is wrong, with the offending count or index.
        reason: String,
    },

    /// A callback returned an [`EvalError`](super::EvalError).
    #[error("{callback} callback failed: {message}")]
    Callback {
        /// Which callback ("objective", "constraints", "Jacobian values", ...).
        callback: &'static str,
        /// The evaluation error's message.
        message: String,
    },

    /// A callback panicked; the panic was caught before it reached Ipopt.
    #[error("{callback} callback panicked: {message}")]
    CallbackPanicked {
        /// Which callback.
        callback: &'static str,
        /// The panic's message.
        message: String,
    },

    /// `solve` or `check_options` was called from inside a callback of a solve on the same
    /// thread.
    #[error(
        "Solver::solve or Solver::check_options was called from inside an Ipopt callback; Ipopt solves cannot nest"
    )]
    NestedSolve,

    /// Ipopt's `CreateIpoptProblem` refused the problem.
    #[error("Ipopt could not create the problem ({reason})")]
    CreateFailed {
        /// What went wrong.
        reason: &'static str,
    },

    /// Ipopt returned a status code that 3.11 does not define.
    #[error("Ipopt returned the unknown status code {0}")]
    UnknownStatus(i32),
}
