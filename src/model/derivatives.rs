//! Exact first and second derivatives of the model's dynamics and contact kinematics.
//!
//! [`DynamicsTapes`] records, once per model, the generic functions of this module's siblings on
//! [`crate::ad::Tape`]s: inverse dynamics `M(q) a + h(q, v)` over the stacked state `(q, v, a)`,
//! and per contact its position (over `q`), velocity `J v` (over `(q, v)`) and acceleration
//! `J a + Jdot v` (over `(q, v, a)`). Every tape gives the function value, its sparse Jacobian and
//! the sparse Hessian of `mu^T f` for a multiplier `mu`, each with a pattern fixed at recording.
//! Inverse dynamics and the contact acceleration are linear in `a`; the tapes see this (no
//! `(a, a)` Hessian entries, and no Hessian seed direction for `a`), so it costs nothing.
//! This module owns no model data and no knowledge of gaits or transcription.

use crate::ad::{AVar, Tape, Workspace};

use super::{contact_acceleration, contact_position, contact_velocity, inverse_dynamics, Model};

/// The recorded derivative tapes of one model. Inputs are stacked in the order `q`, then `v`,
/// then `a` (each of length `nq`); patterns index that stacked vector.
#[derive(Clone)]
pub struct DynamicsTapes {
    nq: usize,
    inverse_dynamics: Tape,
    contacts: Vec<ContactTapes>,
}

/// The tapes of one contact point (all with 3 outputs, the world x, y, z components).
#[derive(Clone)]
struct ContactTapes {
    position: Tape,
    velocity: Tape,
    acceleration: Tape,
}

/// Buffers for [`DynamicsTapes`] calls: the tape workspace and the stacked state. One per thread.
#[derive(Default)]
pub struct DynamicsWorkspace {
    tape: Workspace,
    state: Vec<f64>,
}

impl DynamicsWorkspace {
    /// The tape workspace, for calling a tape of [`DynamicsTapes`] directly.
    pub fn tape(&mut self) -> &mut Workspace {
        &mut self.tape
    }

    /// Stacks the given blocks into the state buffer; returns it with the tape workspace.
    fn stack(&mut self, blocks: &[&[f64]]) -> (&mut Workspace, &[f64]) {
        self.state.clear();
        for block in blocks {
            self.state.extend_from_slice(block);
        }
        (&mut self.tape, &self.state)
    }
}

/// A recording point with no special values (the functions are branch-free, so any point would
/// do; this one just avoids exact zeros).
fn recording_point(n: usize, offset: f64) -> Vec<f64> {
    (0..n).map(|i| offset + 0.1 * (i as f64 + 1.0).sin()).collect()
}

impl DynamicsTapes {
    /// Records all tapes of `model`.
    pub fn new(model: &Model) -> DynamicsTapes {
        let nq = model.nq();
        let (q0, v0, a0) = (recording_point(nq, 0.2), recording_point(nq, -0.3), recording_point(nq, 0.5));
        let qva: Vec<f64> = [&q0[..], &v0, &a0].concat();
        let inverse_dynamics = Tape::record(&qva, &[], |x, _| {
            let mut out = vec![AVar::constant(0.0); nq];
            inverse_dynamics(model, &x[..nq], &x[nq..2 * nq], &x[2 * nq..], &mut out);
            out
        });
        let contacts = (0..model.ncontacts())
            .map(|c| ContactTapes {
                position: Tape::record(&q0, &[], |x, _| contact_position(model, x, c).to_vec()),
                velocity: Tape::record(&qva[..2 * nq], &[], |x, _| {
                    contact_velocity(model, &x[..nq], &x[nq..], c).to_vec()
                }),
                acceleration: Tape::record(&qva, &[], |x, _| {
                    contact_acceleration(model, &x[..nq], &x[nq..2 * nq], &x[2 * nq..], c).to_vec()
                }),
            })
            .collect();
        DynamicsTapes { nq, inverse_dynamics, contacts }
    }

    /// Number of generalised coordinates of the model.
    pub fn nq(&self) -> usize {
        self.nq
    }

    /// Number of contact points.
    pub fn num_contacts(&self) -> usize {
        self.contacts.len()
    }

    /// Inverse dynamics `M(q) a + h(q, v)`: inputs `(q, v, a)`, `nq` outputs.
    pub fn inverse_dynamics(&self) -> &Tape {
        &self.inverse_dynamics
    }

    /// World position of contact `c`: inputs `q`, 3 outputs.
    pub fn contact_position(&self, c: usize) -> &Tape {
        &self.contacts[c].position
    }

    /// World velocity `J v` of contact `c`: inputs `(q, v)`, 3 outputs.
    pub fn contact_velocity(&self, c: usize) -> &Tape {
        &self.contacts[c].velocity
    }

    /// World acceleration `J a + Jdot v` of contact `c`: inputs `(q, v, a)`, 3 outputs.
    pub fn contact_acceleration(&self, c: usize) -> &Tape {
        &self.contacts[c].acceleration
    }

    /// `M(q) a + h(q, v)` into `out` and its Jacobian over `(q, v, a)` into `jac`, in the order
    /// of `inverse_dynamics().jacobian_pattern()`.
    pub fn inverse_dynamics_jacobian(
        &self,
        ws: &mut DynamicsWorkspace,
        q: &[f64],
        v: &[f64],
        a: &[f64],
        out: &mut [f64],
        jac: &mut [f64],
    ) {
        let (tape_ws, x) = ws.stack(&[q, v, a]);
        self.inverse_dynamics.jacobian(tape_ws, x, &[], out, jac);
    }

    /// The Hessian over `(q, v, a)` of `mu^T (M(q) a + h(q, v))` into `hess`, in the order of
    /// `inverse_dynamics().hessian_pattern()`.
    pub fn inverse_dynamics_hessian(
        &self,
        ws: &mut DynamicsWorkspace,
        q: &[f64],
        v: &[f64],
        a: &[f64],
        mu: &[f64],
        hess: &mut [f64],
    ) {
        let (tape_ws, x) = ws.stack(&[q, v, a]);
        self.inverse_dynamics.hessian(tape_ws, x, &[], mu, hess);
    }

    /// `J a + Jdot v` of contact `c` into `out` and its Jacobian over `(q, v, a)` into `jac`, in
    /// the order of `contact_acceleration(c).jacobian_pattern()`.
    #[allow(clippy::too_many_arguments)]
    pub fn contact_acceleration_jacobian(
        &self,
        ws: &mut DynamicsWorkspace,
        c: usize,
        q: &[f64],
        v: &[f64],
        a: &[f64],
        out: &mut [f64; 3],
        jac: &mut [f64],
    ) {
        let (tape_ws, x) = ws.stack(&[q, v, a]);
        self.contacts[c].acceleration.jacobian(tape_ws, x, &[], out, jac);
    }

    /// The Hessian over `(q, v, a)` of `mu^T (J a + Jdot v)` of contact `c` into `hess`, in the
    /// order of `contact_acceleration(c).hessian_pattern()`.
    #[allow(clippy::too_many_arguments)]
    pub fn contact_acceleration_hessian(
        &self,
        ws: &mut DynamicsWorkspace,
        c: usize,
        q: &[f64],
        v: &[f64],
        a: &[f64],
        mu: &[f64; 3],
        hess: &mut [f64],
    ) {
        let (tape_ws, x) = ws.stack(&[q, v, a]);
        self.contacts[c].acceleration.hessian(tape_ws, x, &[], mu, hess);
    }
}
