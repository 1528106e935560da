//! A sparse symmetric indefinite solver for the KKT systems of an interior-point method, on faer.
//!
//! [`SymbolicLdl::analyse`] orders the pattern once (faer's AMD with the constraint rows paired
//! to variables, elimination tree and column counts, supernodes, and independent subtrees for a
//! second thread); [`SymbolicLdl::factor`] computes a multifrontal LDL^T with 1x1 and 2x2 pivots
//! chosen by a threshold test inside each front and delayed to the parent front when none is
//! stable enough, on two threads when the tree allows, and counts the exact inertia from the
//! pivot blocks ([`SymbolicLdl::refactor`] does the same in an earlier factorisation's storage
//! and then allocates nothing); [`NumericLdl::solve`] solves, with iterative refinement if asked.
//! `ma27` (crate-private) speaks HSL MA27's calling convention so that Ipopt can use the solver
//! in-process; the Ipopt wrapper registers it. This module knows nothing of Ipopt's options or
//! of the problem.

mod front;
pub(crate) mod ma27;
mod numeric;
mod symbolic;

pub use ma27::KktStatistics;
pub use numeric::{FactorOptions, Inertia, NumericLdl};
pub use symbolic::{KktError, Pairing, SymbolicLdl};
