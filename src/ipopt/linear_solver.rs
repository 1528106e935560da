//! Which sparse solver factorises Ipopt's KKT systems: Ipopt's MUMPS, or gaitopt's own
//! ([`crate::kkt`], on faer), which the solve hands to Ipopt through its linear-solver loader
//! (`LSL_setMA27`) for exactly the time of the solve, and asks for with `linear_solver=ma27`.

use super::options::LockToken;
use super::sys;
use crate::kkt::{ma27, KktStatistics};

/// The solver of the KKT systems inside Ipopt.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum LinearSolver {
    /// Ipopt's MUMPS (Debian's build), Ipopt's default.
    #[default]
    Mumps,
    /// gaitopt's multifrontal LDL^T on faer ([`crate::kkt`]), through the MA27 interface.
    Faer,
}

impl LinearSolver {
    /// The value of Ipopt's `linear_solver` option that selects this solver.
    pub(super) fn ipopt_name(self) -> &'static str {
        match self {
            LinearSolver::Mumps => "mumps",
            LinearSolver::Faer => "ma27",
        }
    }
}

/// While alive, Ipopt's MA27 entry points are gaitopt's solver; dropping it unregisters them
/// (Ipopt falls back to loading libhsl) and frees the factors.
pub(super) struct Registration;

impl Registration {
    /// Registers the solver for an NLP with `constraints` constraints, factorising on one thread
    /// or two; the Ipopt lock must be held for the registration's lifetime.
    pub(super) fn new(_lock: &LockToken<'_>, constraints: usize, parallel: bool) -> Self {
        ma27::begin_sessions(constraints, parallel);
        // SAFETY: the four functions have MA27's signatures (checked by the compiler against
        // HSLLoader.h's types); the lock serialises every use of Ipopt.
        unsafe { sys::LSL_setMA27(Some(ma27::ma27ad), Some(ma27::ma27bd), Some(ma27::ma27cd), Some(ma27::ma27id)) };
        Registration
    }

    /// What the solver has done since the registration.
    pub(super) fn statistics(&self) -> KktStatistics {
        ma27::statistics()
    }
}

impl Drop for Registration {
    fn drop(&mut self) {
        // SAFETY: null pointers restore the loader's own lookup.
        unsafe { sys::LSL_setMA27(None, None, None, None) };
        ma27::end_sessions();
    }
}
