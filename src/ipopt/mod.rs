//! Safe wrapper around Ipopt 3.11 (Debian's `coinor-libipopt-dev`).
//!
//! This module owns everything that touches Ipopt: the raw bindings (in the private `sys`), the
//! [`Nlp`] trait a problem implements, the checked [`Solver`] builder for Ipopt's options, the
//! [`Solution`] and its [`Status`], the [`IpoptError`] for everything that is our error
//! rather than Ipopt's verdict, and [`check_derivatives`], a finite-difference check of an
//! [`Nlp`] that, unlike Ipopt 3.11's `derivative_test`, scales to large problems. It must not
//! know what the problem means: transcription builds the NLP, this module only solves it.
//!
//! Guarantees: no misuse of this API is undefined behaviour. Sizes, indices and bounds are
//! checked before Ipopt sees them; options are checked against Ipopt's own registry; a panic or
//! an [`EvalError`] inside a callback stops the solve and comes back as an [`IpoptError`]; solves
//! are serialised by a process-wide lock because Ipopt with MUMPS is not safe for concurrent
//! solves in one process (parallel solves must use processes).

mod derivative_check;
mod error;
mod linear_solver;
mod nlp;
mod options;
mod solver;
mod status;
mod sys;
mod validate;

pub use derivative_check::{
    check_derivatives, Derivative, DerivativeCheckOptions, DerivativeMismatch, DerivativeReport,
};
pub use error::IpoptError;
pub use linear_solver::LinearSolver;
pub use nlp::{EvalError, Nlp, Scaling};
pub use solver::{CentralIterate, IterationInfo, Solution, Solver};
pub use status::Status;
