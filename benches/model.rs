//! Per-call cost of the A1 model's dynamics on f64 and through its derivative tapes.
//! Run with `cargo bench --bench model`.

mod common;

use std::hint::black_box;
use std::path::Path;

use common::time_per_call;
use gaitopt::model::derivatives::{DynamicsTapes, DynamicsWorkspace};
use gaitopt::model::{contact_acceleration, inverse_dynamics, Model};

fn main() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("models/a1.urdf");
    let model =
        Model::from_urdf_file(&path, &["FR_foot", "FL_foot", "RR_foot", "RL_foot"]).expect("models/a1.urdf loads");
    let nq = model.nq();
    let state = |offset: f64| -> Vec<f64> { (0..nq).map(|i| offset + 0.3 * (1.7 * i as f64).cos()).collect() };
    let (q, v, a) = (state(0.1), state(-0.2), state(0.4));
    let mu: Vec<f64> = (0..nq).map(|i| 1.0 + 0.1 * i as f64).collect();

    let started = std::time::Instant::now();
    let tapes = DynamicsTapes::new(&model);
    println!("recording all tapes: {:.1} ms", started.elapsed().as_secs_f64() * 1e3);
    let mut ws = DynamicsWorkspace::default();

    let id = tapes.inverse_dynamics();
    println!(
        "inverse dynamics tape: {} operations, {} Jacobian and {} Hessian non-zeros, {} Hessian directions",
        id.num_operations(),
        id.jacobian_pattern().len(),
        id.hessian_pattern().len(),
        id.num_hessian_directions()
    );
    let mut out = vec![0.0; nq];
    let mut jac = vec![0.0; id.jacobian_pattern().len()];
    let mut hess = vec![0.0; id.hessian_pattern().len()];
    time_per_call("inverse dynamics, f64", || {
        inverse_dynamics(&model, black_box(&q), &v, &a, &mut out);
        out[0]
    });
    let x: Vec<f64> = [&q[..], &v, &a].concat();
    time_per_call("inverse dynamics, tape eval", || {
        id.eval(ws.tape(), black_box(&x), &[], &mut out);
        out[0]
    });
    time_per_call("inverse dynamics, tape Jacobian", || {
        tapes.inverse_dynamics_jacobian(&mut ws, black_box(&q), &v, &a, &mut out, &mut jac);
        jac[0]
    });
    time_per_call("inverse dynamics, Hessian of mu^T ID", || {
        tapes.inverse_dynamics_hessian(&mut ws, black_box(&q), &v, &a, &mu, &mut hess);
        hess[0]
    });

    let ca = tapes.contact_acceleration(0);
    println!(
        "contact acceleration tape (FR_foot): {} operations, {} Jacobian and {} Hessian non-zeros, {} Hessian directions",
        ca.num_operations(),
        ca.jacobian_pattern().len(),
        ca.hessian_pattern().len(),
        ca.num_hessian_directions()
    );
    let mut out3 = [0.0; 3];
    let mut cjac = vec![0.0; ca.jacobian_pattern().len()];
    let mut chess = vec![0.0; ca.hessian_pattern().len()];
    let mu3 = [0.7, -1.1, 1.3];
    time_per_call("contact acceleration, f64", || contact_acceleration(&model, black_box(&q), &v, &a, 0));
    time_per_call("contact acceleration, tape eval", || {
        ca.eval(ws.tape(), black_box(&x), &[], &mut out3);
        out3[0]
    });
    time_per_call("contact acceleration, tape Jacobian", || {
        tapes.contact_acceleration_jacobian(&mut ws, 0, black_box(&q), &v, &a, &mut out3, &mut cjac);
        cjac[0]
    });
    time_per_call("contact acceleration, Hessian of mu^T (J a + Jdot v)", || {
        tapes.contact_acceleration_hessian(&mut ws, 0, black_box(&q), &v, &a, &mu3, &mut chess);
        chess[0]
    });
}
