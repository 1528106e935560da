//! Derivative machinery: the [`Scalar`] trait that every model and constraint function is generic
//! over, and a recorded [`Tape`] of scalar operations that gives exact sparse Jacobians and
//! Hessians of any function written against it.
//!
//! A function is recorded once with [`Tape::record`] (running it on [`AVar`]s) and then evaluated
//! many times with [`Tape::eval`], [`Tape::jacobian`] and [`Tape::hessian`], each call reusing a
//! per-thread [`Workspace`]; a caller that wants the values, the Jacobian and the Hessian at one
//! point from one forward pass keeps a [`TapePoint`] ([`Tape::set_point`]). This module owns no
//! model or problem knowledge.

mod record;
pub mod scalar;
mod sparsity;
mod tape;

pub use record::AVar;
pub use scalar::Scalar;
pub use tape::{Tape, TapePoint, Workspace};
