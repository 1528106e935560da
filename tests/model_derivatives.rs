//! The A1 model's derivative tapes against exact oracles (num-dual on the same generic
//! functions), central finite differences, and the model's own closed forms: d(ID)/da is the
//! mass matrix from the composite-rigid-body algorithm, and the velocity and acceleration of a
//! contact are linear in v and a with the contact Jacobian as coefficient.

mod ad_support;
mod model_common;

use ad_support::{check_state, TestFn};
use gaitopt::ad::Scalar;
use gaitopt::model::derivatives::{DynamicsTapes, DynamicsWorkspace};
use gaitopt::model::{
    contact_acceleration, contact_jacobian, contact_position, contact_velocity, inverse_dynamics, mass_matrix, Model,
};
use model_common::{a1, random_q, random_vec, rng};

/// Inverse dynamics over the stacked (q, v, a).
struct InverseDynamics<'a>(&'a Model);

impl TestFn for InverseDynamics<'_> {
    fn call<T: Scalar>(&self, x: &[T], _p: &[T]) -> Vec<T> {
        let n = self.0.nq();
        let mut out = vec![T::zero(); n];
        inverse_dynamics(self.0, &x[..n], &x[n..2 * n], &x[2 * n..], &mut out);
        out
    }
}

/// Which contact function a [`Contact`] evaluates.
#[derive(Clone, Copy)]
enum ContactQuantity {
    Position,
    Velocity,
    Acceleration,
}

/// One contact's position (over q), velocity (over q, v) or acceleration (over q, v, a).
struct Contact<'a>(&'a Model, usize, ContactQuantity);

impl TestFn for Contact<'_> {
    fn call<T: Scalar>(&self, x: &[T], _p: &[T]) -> Vec<T> {
        let n = self.0.nq();
        let out = match self.2 {
            ContactQuantity::Position => contact_position(self.0, x, self.1),
            ContactQuantity::Velocity => contact_velocity(self.0, &x[..n], &x[n..], self.1),
            ContactQuantity::Acceleration => contact_acceleration(self.0, &x[..n], &x[n..2 * n], &x[2 * n..], self.1),
        };
        out.to_vec()
    }
}

/// A random state (q, v, a) stacked.
fn random_state(model: &Model, r: &mut rand::rngs::StdRng) -> Vec<f64> {
    let n = model.nq();
    [random_q(model, r), random_vec(n, 2.0, r), random_vec(n, 5.0, r)].concat()
}

#[test]
fn inverse_dynamics_tape_matches_oracles() {
    let model = a1();
    let tapes = DynamicsTapes::new(&model);
    let tape = tapes.inverse_dynamics();
    assert_eq!((tape.num_inputs(), tape.num_outputs()), (54, 18));
    let mut ws = DynamicsWorkspace::default();
    let mut r = rng(11);
    for _ in 0..3 {
        let x = random_state(&model, &mut r);
        let mu = random_vec(18, 1.0, &mut r);
        check_state(&InverseDynamics(&model), tape, ws.tape(), &x, &[], &mu);
    }
}

#[test]
fn contact_tapes_match_oracles() {
    let model = a1();
    let tapes = DynamicsTapes::new(&model);
    assert_eq!(tapes.num_contacts(), 4);
    let mut ws = DynamicsWorkspace::default();
    let mut r = rng(12);
    let n = model.nq();
    for c in 0..4 {
        let x = random_state(&model, &mut r);
        let mu = random_vec(3, 1.0, &mut r);
        let position = Contact(&model, c, ContactQuantity::Position);
        check_state(&position, tapes.contact_position(c), ws.tape(), &x[..n], &[], &mu);
        let velocity = Contact(&model, c, ContactQuantity::Velocity);
        check_state(&velocity, tapes.contact_velocity(c), ws.tape(), &x[..2 * n], &[], &mu);
        let acceleration = Contact(&model, c, ContactQuantity::Acceleration);
        check_state(&acceleration, tapes.contact_acceleration(c), ws.tape(), &x, &[], &mu);
    }
}

/// Dense Jacobian of a tape call, from its pattern and values.
fn dense(pattern: &[(usize, usize)], values: &[f64], rows: usize, cols: usize) -> Vec<Vec<f64>> {
    let mut m = vec![vec![0.0; cols]; rows];
    for (&(i, j), &v) in pattern.iter().zip(values) {
        m[i][j] = v;
    }
    m
}

#[test]
fn acceleration_blocks_are_the_mass_matrix_and_contact_jacobian() {
    let model = a1();
    let n = model.nq();
    let tapes = DynamicsTapes::new(&model);
    let mut ws = DynamicsWorkspace::default();
    let mut r = rng(13);
    for _ in 0..3 {
        let x = random_state(&model, &mut r);
        let (q, v, a) = (&x[..n], &x[n..2 * n], &x[2 * n..]);
        let id = tapes.inverse_dynamics();
        let mut out = vec![0.0; n];
        let mut jac = vec![0.0; id.jacobian_pattern().len()];
        tapes.inverse_dynamics_jacobian(&mut ws, q, v, a, &mut out, &mut jac);
        let mut direct = vec![0.0; n];
        inverse_dynamics(&model, q, v, a, &mut direct);
        assert_eq!(out, direct);
        let jac = dense(id.jacobian_pattern(), &jac, n, 3 * n);
        let m = mass_matrix(&model, q);
        for i in 0..n {
            for j in 0..n {
                let e = (jac[i][2 * n + j] - m[(i, j)]).abs();
                assert!(
                    e < 1e-10 * (1.0 + m[(i, j)].abs()),
                    "dID/da ({i},{j}) = {} but M = {}",
                    jac[i][2 * n + j],
                    m[(i, j)]
                );
            }
        }
        for c in 0..4 {
            let jc = contact_jacobian(&model, q, c);
            let ca = tapes.contact_acceleration(c);
            let mut acc = [0.0; 3];
            let mut cjac = vec![0.0; ca.jacobian_pattern().len()];
            tapes.contact_acceleration_jacobian(&mut ws, c, q, v, a, &mut acc, &mut cjac);
            assert_eq!(acc, contact_acceleration(&model, q, v, a, c));
            let cjac = dense(ca.jacobian_pattern(), &cjac, 3, 3 * n);
            let cv = tapes.contact_velocity(c);
            let mut vel = [0.0; 3];
            let mut vjac = vec![0.0; cv.jacobian_pattern().len()];
            cv.jacobian(ws.tape(), &x[..2 * n], &[], &mut vel, &mut vjac);
            let vjac = dense(cv.jacobian_pattern(), &vjac, 3, 2 * n);
            let cp = tapes.contact_position(c);
            let mut pos = [0.0; 3];
            let mut pjac = vec![0.0; cp.jacobian_pattern().len()];
            cp.jacobian(ws.tape(), q, &[], &mut pos, &mut pjac);
            let pjac = dense(cp.jacobian_pattern(), &pjac, 3, n);
            for k in 0..3 {
                for j in 0..n {
                    let want = jc[k * n + j];
                    for (what, got) in
                        [("d(acc)/da", cjac[k][2 * n + j]), ("d(vel)/dv", vjac[k][n + j]), ("d(pos)/dq", pjac[k][j])]
                    {
                        assert!(
                            (got - want).abs() < 1e-10 * (1.0 + want.abs()),
                            "contact {c} {what} ({k},{j}) = {got}, J = {want}"
                        );
                    }
                }
            }
        }
    }
}

#[test]
fn hessians_see_linearity_in_the_accelerations() {
    let model = a1();
    let n = model.nq();
    let tapes = DynamicsTapes::new(&model);
    let a = 2 * n..3 * n;
    let is_aa = |&(i, j): &(usize, usize)| a.contains(&i) && a.contains(&j);
    assert!(!tapes.inverse_dynamics().hessian_pattern().iter().any(is_aa));
    assert!(tapes.inverse_dynamics().hessian_pattern().iter().any(|&(i, _)| a.contains(&i)));
    for c in 0..4 {
        assert!(!tapes.contact_acceleration(c).hessian_pattern().iter().any(is_aa));
    }
    // Translation invariance: the base position (q[0..3]) appears in no Hessian entry of ID.
    assert!(tapes.inverse_dynamics().hessian_pattern().iter().all(|&(i, j)| i >= 3 && j >= 3));
}
