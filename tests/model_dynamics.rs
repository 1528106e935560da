//! Inverse dynamics and the mass matrix of the A1: the mass matrix against inverse dynamics
//! column by column, its symmetry and definiteness, gravity against the total weight, and a
//! pendulum whose equation of motion is known by hand.

mod model_common;

use gaitopt::model::{self, Model};
use model_common::{a1, max_diff, random_q, random_vec, rng};

/// `ID(q, v, a)`.
fn id(model: &Model, q: &[f64], v: &[f64], a: &[f64]) -> Vec<f64> {
    let mut out = vec![0.0; model.nq()];
    model::inverse_dynamics(model, q, v, a, &mut out);
    out
}

#[test]
fn mass_matrix_columns_match_inverse_dynamics_with_unit_accelerations() {
    let model = a1();
    let mut rng = rng(1);
    for _ in 0..5 {
        let q = random_q(&model, &mut rng);
        let v = random_vec(model.nv(), 2.0, &mut rng);
        let m = model::mass_matrix(&model, &q);
        let bias = id(&model, &q, &v, &vec![0.0; model.nv()]);
        for i in 0..model.nv() {
            let mut e = vec![0.0; model.nv()];
            e[i] = 1.0;
            let column: Vec<f64> = id(&model, &q, &v, &e).iter().zip(&bias).map(|(x, b)| x - b).collect();
            let expected: Vec<f64> = m.column(i).iter().copied().collect();
            assert!(max_diff(&column, &expected) < 1e-10, "column {i}: {column:?} vs {expected:?}");
        }
    }
}

#[test]
fn mass_matrix_is_symmetric_positive_definite() {
    let model = a1();
    let mut rng = rng(2);
    for _ in 0..10 {
        let q = random_q(&model, &mut rng);
        let m = model::mass_matrix(&model, &q);
        assert!((&m - m.transpose()).abs().max() < 1e-12);
        let eig = m.symmetric_eigen();
        assert!(eig.eigenvalues.min() > 1e-6, "eigenvalues {}", eig.eigenvalues);
    }
}

#[test]
fn translational_block_is_total_mass_and_gravity_is_total_weight() {
    let model = a1();
    let mut rng = rng(3);
    let q = random_q(&model, &mut rng);
    let m = model::mass_matrix(&model, &q);
    for r in 0..3 {
        for c in 0..3 {
            let expected = if r == c { model.total_mass() } else { 0.0 };
            assert!((m[(r, c)] - expected).abs() < 1e-12);
        }
    }
    let zero = vec![0.0; model.nv()];
    let g = id(&model, &q, &zero, &zero);
    assert!(g[0].abs() < 1e-12 && g[1].abs() < 1e-12);
    assert!((g[2] - model.total_mass() * model::GRAVITY).abs() < 1e-10);
    let mut no_gravity = vec![0.0; model.nv()];
    model::inverse_dynamics_with_gravity(&model, &q, &zero, &zero, 0.0, &mut no_gravity);
    assert!(no_gravity.iter().all(|x| x.abs() < 1e-14));
}

/// A pendulum on a floating base: a 2 kg base, a revolute joint about y at the base origin, and
/// a bob of mass `M_BOB` at `(0, 0, -L)` with inertia `I_BOB` about y through its centre.
const PENDULUM: &str = r#"<robot name="pendulum">
  <link name="base">
    <inertial><mass value="2"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial>
  </link>
  <joint name="swing" type="revolute">
    <parent link="base"/><child link="bob"/><axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" effort="10" velocity="10"/>
  </joint>
  <link name="bob">
    <inertial>
      <origin xyz="0 0 -0.5"/><mass value="1.5"/>
      <inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.01"/>
    </inertial>
  </link>
</robot>"#;
const M_BASE: f64 = 2.0;
const M_BOB: f64 = 1.5;
const L: f64 = 0.5;
const I_BOB: f64 = 0.02;

#[test]
fn pendulum_inverse_dynamics_matches_the_hand_derived_equations() {
    let model = Model::from_urdf_str(PENDULUM, "pendulum", &[]).unwrap();
    assert_eq!(model.nq(), 7);
    let g = model::GRAVITY;
    for (theta, dtheta, ddtheta) in [(0.3, 0.0, 0.0), (-1.1, 2.0, 0.5), (2.0, -3.0, -4.0)] {
        let (s, c) = f64::sin_cos(theta);
        let mut q = vec![0.0; 7];
        let mut v = vec![0.0; 7];
        let mut a = vec![0.0; 7];
        (q[6], v[6], a[6]) = (theta, dtheta, ddtheta);
        let tau = id(&model, &q, &v, &a);
        // Bob at (-L sin, 0, -L cos): its acceleration, and the forces that hold the base still.
        let bob_acc_x = -L * (c * ddtheta - s * dtheta * dtheta);
        let bob_acc_z = L * (s * ddtheta + c * dtheta * dtheta);
        let expected_joint = (M_BOB * L * L + I_BOB) * ddtheta + M_BOB * g * L * s;
        assert!((tau[6] - expected_joint).abs() < 1e-12, "{} vs {expected_joint}", tau[6]);
        assert!((tau[0] - M_BOB * bob_acc_x).abs() < 1e-12);
        assert!(tau[1].abs() < 1e-12);
        assert!((tau[2] - (M_BASE * g + M_BOB * (g + bob_acc_z))).abs() < 1e-12);
        // The pitch row is the moment about y at the base origin, which the joint transmits.
        assert!((tau[4] - tau[6]).abs() < 1e-12);
    }
}
