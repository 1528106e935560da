//! Model changes (design variants as data): a trunk centre-of-mass shift on `models/a1.urdf` gives
//! the authors' shifted robots (their URDFs, copied into `tests/data/authors/`); a payload adds its
//! mass and moves the centre of mass as computed by hand; the mass matrix stays symmetric positive
//! definite under random changes; bad changes are refused naming the file, the field and the reason.

mod model_common;

use std::path::{Path, PathBuf};

use gaitopt::model::{self, Inertia, Model, ModelChange, ModelError, Payload, UrdfReading};
use gaitopt::problem::Problem;
use model_common::{a1, max_diff, model_path, random_q, random_vec, rng, FEET};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};

/// The mass of the trunk link of `models/a1.urdf` (its body also carries the IMU's 1 g), kg.
const TRUNK_MASS: f64 = 4.713;

/// A change of the trunk with only `edit` set.
fn trunk(edit: impl FnOnce(&mut ModelChange)) -> ModelChange {
    let mut change =
        ModelChange { link: "trunk".into(), com_shift: None, com: None, mass: None, inertia: None, payload: None };
    edit(&mut change);
    change
}

fn changed(changes: &[ModelChange]) -> Result<Model, ModelError> {
    Model::from_urdf_file_with_changes(&model_path("a1.urdf"), &FEET, changes, UrdfReading::Exact)
}

fn authors(name: &str) -> Model {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data/authors").join(name);
    Model::from_urdf_file(&path, &FEET).expect("tests/data/authors/ holds the authors' URDFs")
}

/// The largest difference of mass matrix, bias forces and contact Jacobians at random states.
fn largest_difference(a: &Model, b: &Model, seed: u64) -> f64 {
    let mut rng = rng(seed);
    let mut worst = 0.0f64;
    for _ in 0..5 {
        let q = random_q(a, &mut rng);
        let v = random_vec(a.nv(), 2.0, &mut rng);
        let (ma, mb) = (model::mass_matrix(a, &q), model::mass_matrix(b, &q));
        worst = worst.max((ma - mb).abs().max());
        let zero = vec![0.0; a.nv()];
        let (mut ha, mut hb) = (vec![0.0; a.nq()], vec![0.0; b.nq()]);
        model::inverse_dynamics(a, &q, &v, &zero, &mut ha);
        model::inverse_dynamics(b, &q, &v, &zero, &mut hb);
        worst = worst.max(max_diff(&ha, &hb));
        for c in 0..4 {
            worst = worst.max(max_diff(&model::contact_jacobian(a, &q, c), &model::contact_jacobian(b, &q, c)));
        }
    }
    worst
}

#[test]
fn trunk_com_shifts_give_the_authors_variant_models() {
    let nominal = a1();
    for (shift, file) in [(0.1f64, "a1f10.urdf"), (-0.2, "a1b20.urdf")] {
        let ours = changed(&[trunk(|c| c.com_shift = Some([shift, 0.0, 0.0]))]).unwrap();
        let theirs = authors(file);
        let difference = largest_difference(&ours, &theirs, 7);
        assert!(difference < 1e-12, "{file}: model terms differ by {difference:e}");
        // The change does change the model: the nominal one is far from it.
        assert!(largest_difference(&nominal, &theirs, 7) > 1e-3, "{file}");
        // The whole body's centre of mass moves by the trunk's share of the mass.
        let q = random_q(&nominal, &mut rng(3));
        let (c0, c1) = (model::center_of_mass(&nominal, &q), model::center_of_mass(&ours, &q));
        let moved = ((0..3).map(|k| (c1[k] - c0[k]).powi(2)).sum::<f64>()).sqrt();
        let by_hand = TRUNK_MASS * shift.abs() / nominal.total_mass();
        assert!((moved - by_hand).abs() < 1e-12, "{file}: {moved} vs {by_hand}");
        println!("{file}: trunk COM {:+.0} mm, whole-body COM {:+.1} mm", shift * 1e3, shift.signum() * moved * 1e3);
    }
}

#[test]
fn com_set_and_two_shifts_agree_with_one_shift() {
    let one = changed(&[trunk(|c| c.com_shift = Some([0.1, 0.0, 0.0]))]).unwrap();
    let two =
        changed(&[trunk(|c| c.com_shift = Some([0.04, 0.0, 0.0])), trunk(|c| c.com_shift = Some([0.06, 0.0, 0.0]))])
            .unwrap();
    let set = changed(&[trunk(|c| c.com = Some([0.112731, 0.002186, 0.000515]))]).unwrap();
    assert!(largest_difference(&one, &two, 9) < 1e-12);
    assert!(largest_difference(&one, &set, 9) < 1e-12);
}

#[test]
fn a_payload_adds_its_mass_and_moves_the_centre_of_mass_as_by_hand() {
    let nominal = a1();
    let position = [0.05, -0.02, 0.08];
    let payload = Payload { mass: 1.5, position, inertia: None };
    let loaded = changed(&[ModelChange { payload: Some(payload), ..trunk(|_| {}) }]).unwrap();
    assert!((loaded.total_mass() - nominal.total_mass() - 1.5).abs() < 1e-12);
    // Base translated, not rotated: the trunk's frame is the world's shifted by the base position.
    let mut q = vec![0.0; nominal.nq()];
    q[..3].copy_from_slice(&[0.3, -0.1, 0.4]);
    q[6..].copy_from_slice(&random_q(&nominal, &mut rng(5))[6..]);
    let (m0, c0) = (nominal.total_mass(), model::center_of_mass(&nominal, &q));
    let c1 = model::center_of_mass(&loaded, &q);
    for k in 0..3 {
        let by_hand = (m0 * c0[k] + 1.5 * (q[k] + position[k])) / (m0 + 1.5);
        assert!((c1[k] - by_hand).abs() < 1e-12, "axis {k}: {} vs {by_hand}", c1[k]);
    }
    // A payload with an inertia adds exactly that inertia to the trunk's: the same as the trunk's
    // own inertia raised by it (the payload at the trunk's centre of mass, its mass added too).
    let extra = Inertia { ixx: 0.01, iyy: 0.02, izz: 0.015, ixy: 0.001, ixz: 0.0, iyz: -0.002 };
    let com = [0.012731, 0.002186, 0.000515];
    let with_inertia = changed(&[ModelChange {
        payload: Some(Payload { mass: 1.0, position: com, inertia: Some(extra) }),
        ..trunk(|_| {})
    }])
    .unwrap();
    let raised = changed(&[trunk(|c| {
        c.mass = Some(TRUNK_MASS + 1.0);
        c.inertia = Some(Inertia {
            ixx: 0.01683993 + 0.01,
            iyy: 0.056579028 + 0.02,
            izz: 0.064713601 + 0.015,
            ixy: 8.3902e-05 + 0.001,
            ixz: 0.000597679,
            iyz: 2.5134e-05 - 0.002,
        })
    })])
    .unwrap();
    assert!(largest_difference(&with_inertia, &raised, 11) < 1e-10);
}

#[test]
fn the_mass_matrix_stays_positive_definite_under_changes() {
    let config = Config { cases: 24, failure_persistence: None, ..Config::default() };
    let mut runner = TestRunner::new_with_rng(config, TestRng::from_seed(RngAlgorithm::ChaCha, &[7; 32]));
    let strategy = (
        prop::array::uniform3(-0.3..0.3f64),
        0.5..3.0f64,
        0.0..5.0f64,
        prop::array::uniform3(-0.2..0.2f64),
        prop::sample::select(vec!["trunk", "FR_thigh", "RL_calf"]),
    );
    runner
        .run(&strategy, |(shift, scale, payload_mass, position, link)| {
            let base = a1();
            let mass = base.body_masses()[base.body_index(link).unwrap()];
            let mut changes = vec![ModelChange {
                link: link.into(),
                com_shift: Some(shift),
                mass: Some(mass * scale),
                ..trunk(|_| {})
            }];
            if payload_mass > 0.0 {
                let payload = Payload { mass: payload_mass, position, inertia: None };
                changes.push(ModelChange { payload: Some(payload), ..trunk(|_| {}) });
            }
            let model = changed(&changes).unwrap();
            let q = random_q(&model, &mut rng(payload_mass.to_bits()));
            let m = model::mass_matrix(&model, &q);
            prop_assert!((m.clone() - m.transpose()).abs().max() < 1e-12);
            let smallest = m.symmetric_eigenvalues().min();
            prop_assert!(smallest > 0.0, "smallest eigenvalue {smallest:e}");
            Ok(())
        })
        .unwrap();
}

/// The problem file `problems/pf_2ms.json` with `model_changes` set, loaded from `name`.json in
/// the folder `dir`.
fn problem_with(changes: serde_json::Value, dir: &Path, name: &str) -> (Result<Problem, String>, PathBuf) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut problem: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(root.join("problems/pf_2ms.json")).unwrap()).unwrap();
    problem["model"] = root.join("models/a1.urdf").to_string_lossy().into_owned().into();
    problem["model_changes"] = changes;
    let path = dir.join(format!("{name}.json"));
    std::fs::write(&path, serde_json::to_string(&problem).unwrap()).unwrap();
    (Problem::load(&path).map_err(|e| e.to_string()), path)
}

#[test]
fn bad_changes_are_refused_naming_the_file_the_field_and_the_reason() {
    let scratch = tempfile::Builder::new().prefix("gaitopt-model-changes-").tempdir().unwrap();
    let inertia = serde_json::json!({"ixx": 0.1, "iyy": 0.1, "izz": 0.1, "ixy": 0.0, "ixz": 0.0, "iyz": 0.0});
    let not_positive = serde_json::json!({"ixx": 0.1, "iyy": -0.1, "izz": 0.1, "ixy": 0.0, "ixz": 0.0, "iyz": 0.0});
    let cases = [
        (serde_json::json!([{"link": "trunc", "com_shift": [0.1, 0, 0]}]), "model_changes[0].link", "no link `trunc`"),
        (serde_json::json!([{"link": "trunk", "mass": -1.0}]), "model_changes[0].mass", "non-negative"),
        (
            serde_json::json!([{"link": "trunk", "mass": 1.0}, {"link": "trunk", "inertia": not_positive}]),
            "model_changes[1].inertia",
            "not positive definite",
        ),
        (
            serde_json::json!([{"link": "trunk", "payload": {"mass": 0.0, "position": [0, 0, 0]}}]),
            "model_changes[0].payload.mass",
            "positive",
        ),
        (
            serde_json::json!([{"link": "trunk", "mass": 2.0, "payload": {"mass": 1.0, "position": [0, 0, 0]}}]),
            "model_changes[0].payload",
            "a change of its own",
        ),
        (
            serde_json::json!([{"link": "trunk", "com": [0, 0, 0], "com_shift": [0.1, 0, 0]}]),
            "model_changes[0].com",
            "not both",
        ),
        (serde_json::json!([{"link": "trunk"}]), "model_changes[0].link", "changes nothing"),
        (serde_json::json!([{"link": "base", "com_shift": [0.1, 0, 0]}]), "model_changes[0].link", "no <inertial>"),
        (serde_json::json!([{"link": "trunk", "mass": 0.0}]), "model_changes[0].mass", "zero mass"),
        (serde_json::json!([{"link": "trunk", "com_shift": [1e3, 0, 0]}]), "model_changes[0].com_shift", "offset"),
        (serde_json::json!([{"link": "trunk", "mas": 1.0}]), "model_changes[0].mas", "unknown field `mas`"),
    ];
    for (i, (changes, field, reason)) in cases.into_iter().enumerate() {
        let (result, path) = problem_with(changes, scratch.path(), &format!("bad{i}"));
        let message = result.expect_err(field);
        assert!(message.contains(&path.display().to_string()), "{message}");
        assert!(message.contains(&format!("field `{field}`")), "case {i}: {message}");
        assert!(message.contains(reason), "case {i}: {message}");
    }
    // NaN cannot be written in JSON; through the library it is refused too.
    let err = changed(&[trunk(|c| c.com_shift = Some([f64::NAN, 0.0, 0.0]))]).unwrap_err();
    assert!(matches!(&err, ModelError::BadChange { field, .. } if field == "com_shift"), "{err}");
    assert!(err.to_string().contains("finite"), "{err}");
    // A good change loads, and the problem's model carries it.
    let (good, _) = problem_with(
        serde_json::json!([{"link": "trunk", "com_shift": [0.1, 0, 0]}, {"link": "trunk", "inertia": inertia}]),
        scratch.path(),
        "good",
    );
    let model = good.unwrap().contact_model().unwrap();
    let trunk_com = model::center_of_mass(&model, &vec![0.0; model.nq()]);
    let nominal = model::center_of_mass(&a1(), &vec![0.0; model.nq()]);
    assert!(trunk_com[0] > nominal[0] + 0.03, "{trunk_com:?} vs {nominal:?}");
}

#[test]
fn frost_reading_gives_the_mass_matrix_frost_generated_for_the_authors() {
    // FROST reads the URDF rounded (5 decimals), lumps each foot's 0.06 kg at its calf joint and
    // rounds the lumped calf (6 decimals): 0.226 kg at (0.00473, 0, -0.078879) m with I_yy
    // 0.00353 kg m^2, so that the calf's own entry of the mass matrix at q = 0 is the constant
    // 0.004941204916266 of the mass matrix FROST generated for the authors (their repository's
    // Gaits/A1_Model/gen/dyn, De_a1). Read exactly, the foot 0.2 m below the joint adds
    // about 0.06 * 0.2^2 to it.
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data/authors/a1Default.urdf");
    let frost = Model::from_urdf_file_with_changes(&path, &FEET, &[], UrdfReading::Frost).unwrap();
    let exact = Model::from_urdf_file_with_changes(&path, &FEET, &[], UrdfReading::Exact).unwrap();
    let calf = frost.actuated_joint_names().iter().position(|n| n == "FR_calf_joint").unwrap() + model::BASE_DOF;
    let zero = vec![0.0; frost.nq()];
    let (m_frost, m_exact) = (model::mass_matrix(&frost, &zero), model::mass_matrix(&exact, &zero));
    assert!((m_frost[(calf, calf)] - 0.004941204916266).abs() < 1e-15, "{}", m_frost[(calf, calf)]);
    let foot_below = m_exact[(calf, calf)] - m_frost[(calf, calf)];
    assert!((foot_below - 0.06 * 0.2 * 0.2).abs() < 2e-4, "{foot_below}");
    assert_eq!(frost.total_mass(), exact.total_mass());
    // The reading changes inertials only: the feet, their Jacobians and every joint are where the
    // file puts them; the mass matrix stays symmetric positive definite.
    let mut rng = rng(41);
    for _ in 0..5 {
        let q = random_q(&frost, &mut rng);
        for c in 0..FEET.len() {
            let (a, b) = (model::contact_position(&frost, &q, c), model::contact_position(&exact, &q, c));
            assert!(max_diff(&a, &b) < 1e-15);
            assert!(max_diff(&model::contact_jacobian(&frost, &q, c), &model::contact_jacobian(&exact, &q, c)) < 1e-15);
        }
        let m = model::mass_matrix(&frost, &q);
        assert!((&m - m.transpose()).abs().max() < 1e-13);
        assert!(m.clone().cholesky().is_some());
    }
}

#[test]
fn frost_reading_rounds_a_link_as_frost_reads_it() {
    // One link on a slider along x and a pendulum joint about y: the slider's entry is the mass,
    // the pendulum's `I_yy + m (c_x^2 + c_z^2)`, each with FROST's rounding of the numbers.
    let urdf = |mass: &str, com: &str, iyy: &str| {
        format!(
            r#"<robot name="r">
  <link name="base"><inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
  <joint name="swing" type="revolute"><origin xyz="0.1234567 0 0"/><parent link="base"/><child link="bob"/>
    <axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <link name="bob"><inertial><origin xyz="{com}"/><mass value="{mass}"/>
    <inertia ixx="{iyy}" ixy="0" ixz="0" iyy="{iyy}" iyz="0" izz="{iyy}"/></inertial></link>
</robot>"#
        )
    };
    let read = |text: &str, reading| Model::from_urdf_str_with_changes(text, "r.urdf", &[], &[], reading).unwrap();
    let swing_entry = |model: &Model| {
        let q = vec![0.0; model.nq()];
        model::mass_matrix(model, &q)[(model::BASE_DOF, model::BASE_DOF)]
    };
    let text = urdf("0.7654321", "0.0123456 0 -0.2345678", "0.0012345678");
    let rounded = urdf("0.76543", "0.01235 0 -0.23457", "0.00123");
    let (frost, by_hand) = (read(&text, UrdfReading::Frost), read(&rounded, UrdfReading::Exact));
    assert!((frost.total_mass() - 1.76543).abs() < 1e-15, "{}", frost.total_mass());
    let expected = 0.00123 + 0.76543 * (0.01235f64.powi(2) + 0.23457f64.powi(2));
    assert!((swing_entry(&frost) - expected).abs() < 1e-15);
    assert!((swing_entry(&by_hand) - expected).abs() < 1e-15);
    assert!((swing_entry(&read(&text, UrdfReading::Exact)) - expected).abs() > 1e-6);
}
