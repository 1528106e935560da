//! The physics pieces of `verify`, each against an independent law or oracle: the reduced
//! constrained dynamics against the full model's equations and contact kinematics, the impact
//! map against momentum balance and energy loss, the forward simulation of a flight against
//! ballistic motion and conservation laws, and the small helpers against exact cases.

use std::path::PathBuf;

use gaitopt::gait::ContactGroup;
use gaitopt::model::{self, Model};
use gaitopt::verify::{
    equations_of_motion_residual, friction_violation, impact_residual, interpolate_quadratic, simulate,
    split_over_feet, CoordinateLift, ReducedDynamics, VerifyError, SAGITTAL_FORCE_AXES,
};

const FEET: [&str; 4] = ["FR_foot", "FL_foot", "RR_foot", "RL_foot"];

fn a1() -> Model {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("models/a1.urdf");
    Model::from_urdf_file(&path, &FEET).expect("models/a1.urdf loads")
}

fn groups() -> Vec<ContactGroup> {
    let group = |name: &str, legs: [&str; 2]| ContactGroup {
        name: name.into(),
        legs: legs.iter().map(|l| l.to_string()).collect(),
        frames: legs.iter().map(|l| format!("{l}_foot")).collect(),
    };
    vec![group("front", ["FR", "FL"]), group("rear", ["RR", "RL"])]
}

fn names(list: &[&str]) -> Vec<String> {
    list.iter().map(|s| s.to_string()).collect()
}

fn coordinates() -> Vec<String> {
    names(&["x", "z", "pitch", "front_thigh", "front_calf", "rear_thigh", "rear_calf"])
}

fn joints() -> Vec<String> {
    names(&["front_thigh", "front_calf", "rear_thigh", "rear_calf"])
}

fn lift(model: &Model) -> CoordinateLift {
    CoordinateLift::new(model, &coordinates(), &joints(), &groups()).expect("the sagittal names fit the A1")
}

/// The contact indices of the feet of group `g` (0 front, 1 rear) in the model loaded by `a1`.
fn feet(g: usize) -> Vec<usize> {
    vec![2 * g, 2 * g + 1]
}

/// A stance-like state: legs bent, trunk slightly pitched and moving.
fn state() -> (Vec<f64>, Vec<f64>) {
    let r = vec![0.1, 0.3, 0.04, 0.8, -1.5, 0.9, -1.6];
    let rd = vec![1.9, -0.3, 0.7, 4.0, -6.0, -3.0, 5.0];
    (r, rd)
}

fn max_abs(v: &[f64]) -> f64 {
    v.iter().map(|x| x.abs()).fold(0.0, f64::max)
}

/// The sagittal rows of a full residual (the coordinates the lift drives).
fn driven_rows(lift: &CoordinateLift, res: &[f64]) -> Vec<f64> {
    res.iter().enumerate().filter(|(i, _)| !lift.is_held(*i)).map(|(_, r)| *r).collect()
}

#[test]
fn constrained_accelerations_satisfy_the_full_equations_and_keep_the_stance_feet_still() {
    let model = a1();
    let lift = lift(&model);
    let (r, rd) = state();
    let tau = [3.0, -7.0, 12.0, 5.0];
    let dynamics = ReducedDynamics { model: &model, lift: &lift, stance: vec![feet(0), feet(1)] };
    let (rdd, forces) =
        dynamics.accelerations(&r, &rd, &tau).expect("two stance pairs on seven coordinates are independent");
    let (q, v, a) = (lift.full(&r), lift.full(&rd), lift.full(&rdd));
    let split: Vec<_> =
        forces.iter().enumerate().flat_map(|(g, f)| split_over_feet(&feet(g), &SAGITTAL_FORCE_AXES, f)).collect();
    let res = equations_of_motion_residual(&model, &q, &v, &a, &lift.full_torque(&tau), &split);
    let scale = max_abs(&rdd).max(1.0);
    assert!(max_abs(&driven_rows(&lift, &res)) < 1e-9 * scale, "driven rows {:?}", driven_rows(&lift, &res));
    // Every foot (the model's own contact acceleration, not the constraint rows) stays still
    // in x and z; in y it cannot move at all in the sagittal lift.
    for c in 0..4 {
        let acc = model::contact_acceleration(&model, &q, &v, &a, c);
        assert!(max_abs(&acc) < 1e-9 * scale, "foot {c} accelerates {acc:?}");
    }
    // A wrong torque shows in exactly its motors' rows, by its size.
    let mut wrong = tau;
    wrong[1] += 0.5;
    let res = equations_of_motion_residual(&model, &q, &v, &a, &lift.full_torque(&wrong), &split);
    let calf_rows: Vec<usize> = ["FR_calf_joint", "FL_calf_joint"]
        .iter()
        .map(|n| model::BASE_DOF + model.actuated_joint_names().iter().position(|j| j == n).unwrap())
        .collect();
    for (i, r) in res.iter().enumerate() {
        if calf_rows.contains(&i) {
            assert!((r + 0.5).abs() < 1e-9, "row {i}: {r}");
        } else if !lift.is_held(i) {
            assert!(r.abs() < 1e-9 * scale, "row {i}: {r}");
        }
    }
}

#[test]
fn plastic_impact_stops_the_landing_feet_balances_momentum_and_loses_energy() {
    let model = a1();
    let lift = lift(&model);
    let (r, mut rd) = state();
    rd[1] = -1.2;
    for stance in [vec![0], vec![1], vec![0, 1]] {
        let dynamics =
            ReducedDynamics { model: &model, lift: &lift, stance: stance.iter().map(|&g| feet(g)).collect() };
        let (rd_plus, impulses) = dynamics.impact(&r, &rd).expect("independent contact rows");
        let (q, v_minus, v_plus) = (lift.full(&r), lift.full(&rd), lift.full(&rd_plus));
        for &g in &stance {
            for c in feet(g) {
                let vel = model::contact_velocity(&model, &q, &v_plus, c);
                assert!(max_abs(&vel) < 1e-10, "stance {stance:?}: foot {c} still moves {vel:?}");
            }
        }
        let jump: Vec<f64> = v_plus.iter().zip(&v_minus).map(|(a, b)| a - b).collect();
        let split: Vec<_> = stance
            .iter()
            .zip(&impulses)
            .flat_map(|(&g, i)| split_over_feet(&feet(g), &SAGITTAL_FORCE_AXES, i))
            .collect();
        let res = impact_residual(&model, &q, &jump, &split);
        assert!(max_abs(&driven_rows(&lift, &res)) < 1e-10, "stance {stance:?}: {res:?}");
        let (before, after) = (model::kinetic_energy(&model, &q, &v_minus), model::kinetic_energy(&model, &q, &v_plus));
        assert!(after < before, "stance {stance:?}: kinetic energy {before} -> {after}");
        // The landing pair is pushed up, not pulled down.
        assert!(impulses.iter().all(|i| i[1] > 0.0), "stance {stance:?}: impulses {impulses:?}");
    }
}

#[test]
fn flight_with_zero_torque_is_ballistic_and_conserves_energy_and_pitch_momentum() {
    let model = a1();
    let lift = lift(&model);
    let (r0, rd0) = state();
    let dynamics = ReducedDynamics { model: &model, lift: &lift, stance: vec![] };
    let duration = 0.25;
    let states = simulate(&dynamics, &r0, &rd0, duration, 500, |_| vec![0.0; 4]).expect("flight has no contact rows");
    assert_eq!(states.len(), 501);
    let mass = model.total_mass();
    let (q0, v0) = (lift.full(&r0), lift.full(&rd0));
    let com0 = model::center_of_mass(&model, &q0);
    let momentum0 = model::linear_momentum(&model, &q0, &v0);
    let energy = |q: &[f64], v: &[f64]| model::kinetic_energy(&model, q, v) + model::potential_energy(&model, q);
    let e0 = energy(&q0, &v0);
    let pitch_momentum0 = model::angular_momentum_about_com(&model, &q0, &v0)[1];
    let mut joints_moved = 0.0_f64;
    for s in &states {
        let (q, v) = (lift.full(&s.r), lift.full(&s.rd));
        let com = model::center_of_mass(&model, &q);
        let t = s.t;
        let expected =
            [com0[0] + momentum0[0] / mass * t, com0[2] + momentum0[2] / mass * t - 0.5 * model::GRAVITY * t * t];
        assert!((com[0] - expected[0]).abs() < 1e-9, "t = {t}: com x {} vs {}", com[0], expected[0]);
        assert!((com[2] - expected[1]).abs() < 1e-9, "t = {t}: com z {} vs {}", com[2], expected[1]);
        assert!((energy(&q, &v) - e0).abs() < 1e-8 * e0.abs(), "t = {t}: energy {} vs {e0}", energy(&q, &v));
        let pitch_momentum = model::angular_momentum_about_com(&model, &q, &v)[1];
        assert!(
            (pitch_momentum - pitch_momentum0).abs() < 1e-9,
            "t = {t}: pitch momentum {pitch_momentum} vs {pitch_momentum0}"
        );
        joints_moved = joints_moved.max((s.r[4] - r0[4]).abs());
    }
    // The legs really swung (the test would be empty if nothing moved).
    assert!(joints_moved > 0.5, "front calf moved only {joints_moved} rad");
}

#[test]
fn the_simulation_converges_at_fourth_order() {
    let model = a1();
    let lift = lift(&model);
    let (r0, rd0) = state();
    let torque = |t: f64| vec![0.5 * t, -1.0, 2.0 - 4.0 * t, 0.8];
    for stance in [vec![], vec![feet(1)]] {
        let dynamics = ReducedDynamics { model: &model, lift: &lift, stance };
        let end = |steps: usize| simulate(&dynamics, &r0, &rd0, 0.1, steps, torque).unwrap().pop().unwrap().r;
        let (coarse, fine, finer) = (end(20), end(40), end(80));
        let diff = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max);
        // Richardson: successive differences shrink by 2^4 when the step halves.
        let ratio = diff(&coarse, &fine) / diff(&fine, &finer);
        assert!(
            ratio > 14.0 && ratio < 18.0,
            "stance {:?}: halving the step divides the change by {ratio}, RK4 gives 16",
            dynamics.stance
        );
    }
}

#[test]
fn the_lift_maps_names_to_the_full_model_and_its_projection_is_the_transpose() {
    let model = a1();
    let lift = lift(&model);
    let r = [0.3, 0.28, -0.05, 0.7, -1.4, 0.8, -1.3];
    let q = lift.full(&r);
    let index = |n: &str| model::BASE_DOF + model.actuated_joint_names().iter().position(|j| j == n).unwrap();
    assert_eq!((q[0], q[1], q[2], q[3], q[4], q[5]), (0.3, 0.0, 0.28, 0.0, -0.05, 0.0));
    for (leg, thigh, calf) in [("FR", 0.7, -1.4), ("FL", 0.7, -1.4), ("RR", 0.8, -1.3), ("RL", 0.8, -1.3)] {
        assert_eq!(q[index(&format!("{leg}_hip_joint"))], 0.0);
        assert_eq!(q[index(&format!("{leg}_thigh_joint"))], thigh);
        assert_eq!(q[index(&format!("{leg}_calf_joint"))], calf);
    }
    let w: Vec<f64> = (0..model.nq()).map(|i| (i as f64 * 0.37).sin()).collect();
    let lhs: f64 = q.iter().zip(&w).map(|(a, b)| a * b).sum();
    let rhs: f64 = r.iter().zip(lift.project(&w)).map(|(a, b)| a * b).sum();
    assert!((lhs - rhs).abs() < 1e-14, "<G r, w> = {lhs}, <r, G^T w> = {rhs}");
    assert_eq!(lift.motor_counts(), vec![2, 2, 2, 2]);
}

#[test]
fn names_that_do_not_fit_the_model_are_rejected_with_the_field() {
    let model = a1();
    let mut bad = coordinates();
    bad[3] = "middle_thigh".into();
    match CoordinateLift::new(&model, &bad, &joints(), &groups()) {
        Err(VerifyError::Mismatch { field, reason }) => {
            assert_eq!(field, "coordinates[3]");
            assert!(reason.contains("middle_thigh"), "{reason}");
        }
        other => panic!("expected a mismatch, got {other:?}"),
    }
    let mut bad = coordinates();
    bad[4] = "front_knee".into();
    let err = CoordinateLift::new(&model, &bad, &joints(), &groups()).unwrap_err().to_string();
    assert!(err.contains("FR_knee_joint"), "{err}");
    let err = CoordinateLift::new(&model, &coordinates(), &names(&["front_thigh", "tail"]), &groups())
        .unwrap_err()
        .to_string();
    assert!(err.contains("joints[1]") && err.contains("tail"), "{err}");
}

#[test]
fn friction_violation_is_the_distance_outside_the_cone() {
    assert_eq!(friction_violation(3.0, 10.0, 0.6), 0.0);
    assert_eq!(friction_violation(-6.0, 10.0, 0.6), 0.0);
    assert!((friction_violation(-7.0, 10.0, 0.6) - 1.0).abs() < 1e-12);
    assert!((friction_violation(0.0, -2.0, 0.6) - 2.0).abs() < 1e-12);
    assert!((friction_violation(1.0, -2.0, 0.6) - 2.2).abs() < 1e-12);
}

#[test]
fn quadratic_interpolation_reproduces_piecewise_quadratics() {
    // Two intervals, each its own quadratic in the phase, continuous at the knot.
    let f =
        |s: f64| if s <= 0.5 { 1.0 + 2.0 * s - 3.0 * s * s } else { 1.25 + 4.0 * (s - 0.5) * (s - 0.5) - (s - 0.5) };
    let points: Vec<Vec<f64>> = (0..5).map(|k| vec![f(k as f64 / 4.0), -f(k as f64 / 4.0)]).collect();
    for i in 0..=40 {
        let s = i as f64 / 40.0;
        let v = interpolate_quadratic(&points, s);
        assert!((v[0] - f(s)).abs() < 1e-12 && (v[1] + f(s)).abs() < 1e-12, "s = {s}: {v:?} vs {}", f(s));
    }
}
