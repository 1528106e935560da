//! Loading URDFs: the A1 descriptions' totals, coordinates, limits and frames; fixed joints
//! merged exactly like a locked joint; and every kind of bad URDF giving its own clear error.

mod model_common;

use gaitopt::model::{self, Model, ModelError};
use model_common::{a1, max_diff, model_path, random_vec, rng, FEET};

#[test]
fn a1_descriptions_have_the_published_totals_and_layout() {
    let model = a1();
    assert!((model.total_mass() - 12.454).abs() < 1e-9, "{}", model.total_mass());
    let newer = Model::from_urdf_file(&model_path("a1_13kg.urdf"), &FEET).unwrap();
    assert!((newer.total_mass() - 13.741).abs() < 1e-9, "{}", newer.total_mass());
    assert_eq!(model.nq(), 18);
    let expected: Vec<String> = ["FR", "FL", "RR", "RL"]
        .iter()
        .flat_map(|leg| ["hip", "thigh", "calf"].map(|part| format!("{leg}_{part}_joint")))
        .collect();
    assert_eq!(model.actuated_joint_names(), expected.as_slice());
    assert_eq!(model.contact_names(), FEET.map(String::from).as_slice());
    let limits = model.joint_limits();
    assert_eq!(limits.len(), 12);
    assert!((limits[0].upper - 0.802851455917).abs() < 1e-12 && (limits[0].effort - 20.0).abs() < 1e-12);
    assert!((limits[2].lower + 2.69653369433).abs() < 1e-12 && (limits[2].velocity - 28.6).abs() < 1e-12);
    assert_eq!(model.body_names().len(), 13);
    assert_eq!(model.body_index("trunk"), Some(0));
    // Legs are about 62 % of the mass (4 x 1.935 kg of 12.454 kg), as the paper says.
    let masses = model.body_masses();
    assert!((masses[0] - 4.714).abs() < 1e-12, "trunk with the imu: {}", masses[0]);
    let legs: f64 = masses[1..].iter().sum();
    assert!((legs / model.total_mass() - 0.6215).abs() < 1e-3);
    assert_eq!(model.body_index("imu_link"), Some(0));
    assert_eq!(model.body_index("FR_thigh_shoulder"), model.body_index("FR_hip"));
    assert_eq!(model.body_index("FR_foot"), model.body_index("FR_calf"));
    assert_eq!(model.body_index("nothing"), None);
}

/// A base with an arm: `joint2` either `fixed` or `revolute` (locked at 0 in the comparison).
fn arm(joint2: &str) -> String {
    format!(
        r#"<robot name="arm">
  <link name="base"><inertial><mass value="3"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.2" iyz="0" izz="0.3"/></inertial></link>
  <joint name="joint1" type="revolute">
    <origin xyz="0.1 0.2 0" rpy="0.3 0 0"/><parent link="base"/><child link="upper"/><axis xyz="0 0.6 0.8"/>
    <limit lower="-2" upper="2" effort="5" velocity="5"/>
  </joint>
  <link name="upper">
    <inertial><origin xyz="0 0 -0.1" rpy="0.1 0.2 0.3"/><mass value="1"/>
      <inertia ixx="0.01" ixy="0.001" ixz="0" iyy="0.02" iyz="0.002" izz="0.015"/></inertial>
  </link>
  <joint name="joint2" type="{joint2}">
    <origin xyz="0 0.05 -0.3" rpy="0 0.5 -0.2"/><parent link="upper"/><child link="lower"/><axis xyz="1 0 0"/>
    <limit lower="-2" upper="2" effort="5" velocity="5"/>
  </joint>
  <link name="lower">
    <inertial><origin xyz="0.02 0 -0.15" rpy="0.4 0 0.1"/><mass value="0.7"/>
      <inertia ixx="0.005" ixy="0" ixz="0.0005" iyy="0.006" iyz="0" izz="0.002"/></inertial>
  </link>
  <joint name="tip_joint" type="fixed">
    <origin xyz="0 0 -0.3"/><parent link="lower"/><child link="tip"/>
  </joint>
  <link name="tip"/>
</robot>"#
    )
}

#[test]
fn a_fixed_joint_is_merged_exactly_like_a_locked_joint() {
    let merged = Model::from_urdf_str(&arm("fixed"), "merged", &["tip"]).unwrap();
    let jointed = Model::from_urdf_str(&arm("revolute"), "jointed", &["tip"]).unwrap();
    assert_eq!((merged.nq(), jointed.nq()), (7, 8));
    assert_eq!(merged.body_index("lower"), merged.body_index("upper"));
    assert_eq!(merged.body_index("tip"), merged.body_index("upper"));
    assert!((merged.total_mass() - 4.7).abs() < 1e-12);
    let mut rng = rng(31);
    for _ in 0..3 {
        let q = random_vec(7, 1.0, &mut rng);
        let v = random_vec(7, 1.0, &mut rng);
        let a = random_vec(7, 1.0, &mut rng);
        let lock = |x: &[f64]| [x, &[0.0]].concat();
        let (qj, vj, aj) = (lock(&q), lock(&v), lock(&a));
        let m = model::mass_matrix(&merged, &q);
        let mj = model::mass_matrix(&jointed, &qj);
        assert!((m - mj.view((0, 0), (7, 7))).abs().max() < 1e-12);
        let (mut tau, mut tau_j) = (vec![0.0; 7], vec![0.0; 8]);
        model::inverse_dynamics(&merged, &q, &v, &a, &mut tau);
        model::inverse_dynamics(&jointed, &qj, &vj, &aj, &mut tau_j);
        assert!(max_diff(&tau, &tau_j[..7]) < 1e-12);
        let tip = model::contact_position(&merged, &q, 0);
        assert!(max_diff(&tip, &model::contact_position(&jointed, &qj, 0)) < 1e-12);
        let lower = merged.frame_index("lower").unwrap();
        let lower_j = jointed.frame_index("lower").unwrap();
        assert!(
            max_diff(&model::frame_position(&merged, &q, lower), &model::frame_position(&jointed, &qj, lower_j))
                < 1e-12
        );
    }
}

#[test]
fn continuous_joints_need_no_limit_and_have_no_position_limit() {
    let xml = r#"<robot name="wheel">
  <link name="base"><inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
  <joint name="spin" type="continuous"><parent link="base"/><child link="wheel"/><axis xyz="0 0 1"/></joint>
  <link name="wheel"><inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
</robot>"#;
    let model = Model::from_urdf_str(xml, "wheel", &[]).unwrap();
    let limits = &model.joint_limits()[0];
    assert!(limits.lower == f64::NEG_INFINITY && limits.upper == f64::INFINITY && limits.effort == f64::INFINITY);
}

/// Loads `xml` as "bad.urdf" with the given contacts and returns the error and its message.
fn load_error(xml: &str, contacts: &[&str]) -> (ModelError, String) {
    let err = Model::from_urdf_str(xml, "bad.urdf", contacts).expect_err("the URDF is bad");
    let message = err.to_string();
    assert!(message.starts_with("bad.urdf: "), "{message}");
    (err, message)
}

const INERTIAL: &str =
    r#"<inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial>"#;
const LIMIT: &str = r#"<limit lower="-1" upper="1" effort="1" velocity="1"/>"#;

/// A robot with the given links (name, has inertial) and joints (name, type, parent, child, limit).
fn robot(links: &[(&str, bool)], joints: &[(&str, &str, &str, &str, &str)]) -> String {
    let mut xml = String::from("<robot name=\"r\">\n");
    for (name, inertial) in links {
        xml += &format!("<link name=\"{name}\">{}</link>\n", if *inertial { INERTIAL } else { "" });
    }
    for (name, kind, parent, child, limit) in joints {
        xml += &format!("<joint name=\"{name}\" type=\"{kind}\"><parent link=\"{parent}\"/><child link=\"{child}\"/>{limit}</joint>\n");
    }
    xml + "</robot>"
}

#[test]
fn a_missing_file_is_an_io_error_naming_it() {
    let path = model_path("no_such_robot.urdf");
    let err = Model::from_urdf_file(&path, &[]).unwrap_err();
    assert!(matches!(err, ModelError::Io { .. }));
    assert!(err.to_string().contains("no_such_robot.urdf"), "{err}");
}

#[test]
fn malformed_xml_is_a_parse_error() {
    let (err, _) = load_error("<robot name=\"r\"><link name=\"a\">", &[]);
    assert!(matches!(err, ModelError::Parse { .. }), "{err:?}");
    let (err, _) = load_error("<robot name=\"r\"><joint name=\"j\" type=\"revolute\"/></robot>", &[]);
    assert!(matches!(err, ModelError::Parse { .. }), "{err:?}");
}

#[test]
fn cycles_are_errors() {
    // No root at all.
    let xml =
        robot(&[("a", true), ("b", true)], &[("ab", "revolute", "a", "b", LIMIT), ("ba", "revolute", "b", "a", LIMIT)]);
    let (err, message) = load_error(&xml, &[]);
    assert!(matches!(err, ModelError::Cycle { .. }), "{err:?}");
    assert!(message.contains("cycle"), "{message}");
    // A root, and a loop hanging off nothing.
    let xml = robot(
        &[("root", true), ("a", true), ("b", true)],
        &[("ab", "revolute", "a", "b", LIMIT), ("ba", "fixed", "b", "a", "")],
    );
    let (err, message) = load_error(&xml, &[]);
    assert!(matches!(err, ModelError::Cycle { .. }), "{err:?}");
    assert!(message.contains("`a`") || message.contains("`b`"), "{message}");
}

#[test]
fn a_link_with_two_parents_is_an_error() {
    let xml = robot(
        &[("a", true), ("b", true), ("c", true)],
        &[("ab", "fixed", "a", "b", ""), ("ac", "fixed", "a", "c", ""), ("bc", "revolute", "b", "c", LIMIT)],
    );
    let (err, message) = load_error(&xml, &[]);
    assert!(matches!(err, ModelError::TwoParents { .. }), "{err:?}");
    assert!(message.contains("`c`") && message.contains("`ac`") && message.contains("`bc`"), "{message}");
}

#[test]
fn several_roots_and_undefined_links_are_errors() {
    let (err, message) = load_error(&robot(&[("a", true), ("b", true)], &[]), &[]);
    assert!(matches!(err, ModelError::SeveralRoots { .. }), "{err:?}");
    assert!(message.contains("a, b"), "{message}");
    let (err, message) = load_error(&robot(&[("a", true)], &[("j", "fixed", "a", "ghost", "")]), &[]);
    assert!(matches!(err, ModelError::UndefinedLink { .. }), "{err:?}");
    assert!(message.contains("`j`") && message.contains("`ghost`"), "{message}");
}

#[test]
fn unsupported_joint_types_are_errors() {
    for kind in ["floating", "planar"] {
        let xml = robot(&[("a", true), ("b", true)], &[("j", kind, "a", "b", "")]);
        let (err, message) = load_error(&xml, &[]);
        assert!(matches!(err, ModelError::UnsupportedJoint { .. }), "{err:?}");
        assert!(message.contains("`j`") && message.contains(kind), "{message}");
    }
    let xml = robot(
        &[("a", true), ("b", true), ("c", true)],
        &[("j", "revolute", "a", "b", LIMIT), ("k", "revolute", "b", "c", LIMIT)],
    )
    .replace("<child link=\"c\"/>", "<child link=\"c\"/><mimic joint=\"j\"/>");
    let (err, message) = load_error(&xml, &[]);
    assert!(matches!(err, ModelError::UnsupportedJoint { .. }), "{err:?}");
    assert!(message.contains("`k`") && message.contains("mimic"), "{message}");
}

#[test]
fn a_moving_link_without_inertial_is_an_error() {
    let xml = robot(&[("a", true), ("b", false)], &[("j", "revolute", "a", "b", LIMIT)]);
    let (err, message) = load_error(&xml, &[]);
    assert!(matches!(err, ModelError::MissingInertia { .. }), "{err:?}");
    assert!(message.contains("`b`") && message.contains("`j`"), "{message}");
    // The root moves too (floating base).
    let (err, _) = load_error(&robot(&[("a", false)], &[]), &[]);
    assert!(matches!(err, ModelError::MissingInertia { .. }), "{err:?}");
    // An inertial on a link fixed to it is enough.
    let xml = robot(
        &[("a", true), ("b", false), ("c", true)],
        &[("j", "revolute", "a", "b", LIMIT), ("f", "fixed", "b", "c", "")],
    );
    assert!(Model::from_urdf_str(&xml, "ok.urdf", &[]).is_ok());
}

#[test]
fn revolute_and_prismatic_joints_need_real_limits() {
    for kind in ["revolute", "prismatic"] {
        let xml = robot(&[("a", true), ("b", true)], &[("j", kind, "a", "b", "")]);
        let (err, message) = load_error(&xml, &[]);
        assert!(matches!(err, ModelError::BadLimit { .. }), "{err:?}");
        assert!(message.contains("`j`") && message.contains("<limit>"), "{message}");
    }
    let partial = r#"<limit upper="1" effort="1" velocity="1"/>"#;
    let (err, message) = load_error(&robot(&[("a", true), ("b", true)], &[("j", "revolute", "a", "b", partial)]), &[]);
    assert!(matches!(err, ModelError::BadLimit { .. }) && message.contains("`lower`"), "{message}");
    let reversed = r#"<limit lower="1" upper="-1" effort="1" velocity="1"/>"#;
    let (err, _) = load_error(&robot(&[("a", true), ("b", true)], &[("j", "revolute", "a", "b", reversed)]), &[]);
    assert!(matches!(err, ModelError::BadLimit { .. }), "{err:?}");
}

#[test]
fn an_unknown_contact_frame_is_an_error() {
    let xml = std::fs::read_to_string(model_path("a1.urdf")).unwrap();
    let (err, message) = load_error(&xml, &["FR_foot", "FX_foot"]);
    assert!(matches!(err, ModelError::UnknownContactFrame { .. }), "{err:?}");
    assert!(message.contains("`FX_foot`"), "{message}");
}

#[test]
fn duplicate_names_zero_axes_and_negative_masses_are_errors() {
    let (err, _) = load_error(&robot(&[("a", true), ("a", true)], &[]), &[]);
    assert!(matches!(err, ModelError::DuplicateLink { .. }), "{err:?}");
    let xml = robot(&[("a", true), ("b", true)], &[("j", "revolute", "a", "b", LIMIT)])
        .replace("<parent link=\"a\"/>", "<parent link=\"a\"/><axis xyz=\"0 0 0\"/>");
    let (err, _) = load_error(&xml, &[]);
    assert!(matches!(err, ModelError::BadAxis { .. }), "{err:?}");
    let xml = robot(&[("a", true)], &[]).replace("value=\"1\"", "value=\"-1\"");
    let (err, message) = load_error(&xml, &[]);
    assert!(matches!(err, ModelError::BadInertia { .. }) && message.contains("`a`"), "{message}");
}

/// The reference descriptions (Unitree's, copied into `tests/data/reference/`, sources in its README).
fn reference_path(name: &str) -> std::path::PathBuf {
    std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data/reference").join(name)
}

#[test]
fn our_a1_files_carry_the_reference_figures() {
    for (ours, reference) in [("a1.urdf", "a1_unitree_12kg.urdf"), ("a1_13kg.urdf", "a1_unitree_13kg.urdf")] {
        let ours = Model::from_urdf_file(&model_path(ours), &FEET).unwrap();
        let reference = Model::from_urdf_file(&reference_path(reference), &FEET)
            .expect("tests/data/reference/ holds the reference URDFs");
        assert_eq!(ours.joint_limits(), reference.joint_limits());
        let mut rng = rng(32);
        let q = model_common::random_q(&ours, &mut rng);
        let v = random_vec(18, 2.0, &mut rng);
        let a = random_vec(18, 2.0, &mut rng);
        let (mut tau, mut tau_ref) = (vec![0.0; 18], vec![0.0; 18]);
        model::inverse_dynamics(&ours, &q, &v, &a, &mut tau);
        model::inverse_dynamics(&reference, &q, &v, &a, &mut tau_ref);
        assert_eq!(tau, tau_ref);
        for c in 0..4 {
            assert_eq!(model::contact_position(&ours, &q, c), model::contact_position(&reference, &q, c));
        }
    }
}
