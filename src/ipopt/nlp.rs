//! The [`Nlp`] trait: a sparse nonlinear program as Ipopt sees it, and [`EvalError`], the error an
//! evaluation may return.
//!
//! The problem is
//! `min f(x)  s.t.  g_lower <= g(x) <= g_upper,  x_lower <= x <= x_upper`,
//! with the Jacobian of `g` and the lower triangle of the Hessian of the Lagrangian
//! `objective_factor * f(x) + lambda' g(x)` given as triplets (COO): a structure of
//! `(row, column)` pairs, asked once, and value arrays in the same order, asked at every
//! iterate. Indices are 0-based. Entries that repeat a `(row, column)` pair are summed.

use std::fmt;

/// An evaluation that failed; stops the solve, which then returns
/// [`IpoptError::Callback`](super::IpoptError::Callback) with this message.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct EvalError(pub String);

impl fmt::Display for EvalError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for EvalError {}

impl From<String> for EvalError {
    fn from(message: String) -> Self {
        EvalError(message)
    }
}

impl From<&str> for EvalError {
    fn from(message: &str) -> Self {
        EvalError(message.to_owned())
    }
}

/// A sparse nonlinear program for [`Solver::solve`](super::Solver::solve).
///
/// Every slice handed to a method has the length its name implies: `num_variables()` for `x`,
/// variable bounds, gradients and bound multipliers; `num_constraints()` for `g`, constraint
/// bounds and `lambda`; the structure's length for Jacobian and Hessian values.
pub trait Nlp {
    /// Number of variables `n` (at least 1).
    fn num_variables(&self) -> usize;

    /// Number of constraints `m` (0 for a problem with bounds only).
    fn num_constraints(&self) -> usize;

    /// Fills variable bounds and constraint bounds (use `f64::INFINITY` / `f64::NEG_INFINITY`
    /// for none; an equality has equal lower and upper bounds).
    fn bounds(&self, x_lower: &mut [f64], x_upper: &mut [f64], g_lower: &mut [f64], g_upper: &mut [f64]);

    /// Fills the start point.
    fn initial_point(&self, x: &mut [f64]);

    /// Optional warm-start multipliers (bound multipliers `z_lower`, `z_upper` >= 0, constraint
    /// multipliers `lambda` with Ipopt's sign: the Lagrangian is `f + lambda' g - z_lower' x +
    /// z_upper' x`); return false (the default) for none. When it returns true the solver sets
    /// `warm_start_init_point=yes` unless the caller set that option.
    fn initial_multipliers(&self, z_lower: &mut [f64], z_upper: &mut [f64], lambda: &mut [f64]) -> bool {
        let _ = (z_lower, z_upper, lambda);
        false
    }

    /// The objective `f(x)`.
    fn objective(&mut self, x: &[f64]) -> Result<f64, EvalError>;

    /// The gradient of the objective, dense.
    fn objective_gradient(&mut self, x: &[f64], grad: &mut [f64]) -> Result<(), EvalError>;

    /// The constraint values `g(x)`.
    fn constraints(&mut self, x: &[f64], g: &mut [f64]) -> Result<(), EvalError>;

    /// (row, column) of each Jacobian non-zero, row < m and column < n; called once per solve.
    fn jacobian_structure(&self) -> Vec<(usize, usize)>;

    /// The Jacobian values, in the order of [`jacobian_structure`](Nlp::jacobian_structure).
    fn jacobian_values(&mut self, x: &[f64], values: &mut [f64]) -> Result<(), EvalError>;

    /// (row, column) with n > row >= column of each lower-triangle Hessian non-zero; called once
    /// per solve.
    fn hessian_structure(&self) -> Vec<(usize, usize)>;

    /// Values of the Hessian of `objective_factor * f(x) + lambda' g(x)`, in the order of
    /// [`hessian_structure`](Nlp::hessian_structure).
    fn hessian_values(
        &mut self,
        x: &[f64],
        objective_factor: f64,
        lambda: &[f64],
        values: &mut [f64],
    ) -> Result<(), EvalError>;

    /// Scaling factors for Ipopt, which then works with `x[i] * x_scaling[i]`,
    /// `g[j] * g_scaling[j]` and `objective * f`: the solver sets `nlp_scaling_method` to
    /// `user-scaling` unless the caller's options choose another method. `None` (the default)
    /// leaves scaling to Ipopt's own methods.
    fn scaling(&self) -> Option<Scaling> {
        None
    }
}

/// The user scaling of an [`Nlp`]: positive factors for the objective, each variable and each
/// constraint.
#[derive(Clone, Debug, PartialEq)]
pub struct Scaling {
    /// Factor of the objective.
    pub objective: f64,
    /// Factor of each variable (`num_variables()` entries).
    pub x: Vec<f64>,
    /// Factor of each constraint (`num_constraints()` entries).
    pub g: Vec<f64>,
}
