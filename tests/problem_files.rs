//! Bad problem files give errors that name the file, the field and the reason; the shipped
//! problem files load.

use std::path::{Path, PathBuf};

use gaitopt::problem::{ModelSource, Problem, ProblemError};

fn problems_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("problems")
}

fn bg() -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(problems_dir().join("bg_2ms.json")).unwrap()).unwrap()
}

/// Loads `json` as if it were `problems/edited.json`, expecting an error; returns its message.
fn error_of(json: &str) -> String {
    let path = problems_dir().join("edited.json");
    match Problem::from_json(json, &path) {
        Ok(_) => panic!("the edited problem was accepted"),
        Err(e) => {
            let message = e.to_string();
            assert!(message.starts_with(&path.display().to_string()), "the message names the file: {message}");
            message
        }
    }
}

/// The error of shipped problem file `name` after `edit`.
fn file_edited(name: &str, edit: &dyn Fn(&mut serde_json::Value)) -> String {
    let mut json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(problems_dir().join(name)).unwrap()).unwrap();
    edit(&mut json);
    error_of(&json.to_string())
}

fn edited(edit: impl FnOnce(&mut serde_json::Value)) -> String {
    let mut json = bg();
    edit(&mut json);
    error_of(&json.to_string())
}

#[test]
fn every_shipped_problem_loads_and_describes_its_cycle() {
    let expected = [
        ("pf_2ms.json", "A -LO(front,rear)-> T -TD(front,rear)-> A"),
        ("be_2ms.json", "F -TD(rear)-> A -LO(front)-> R -LO(rear)-> T -TD(front)-> F"),
        ("bg_2ms.json", "F -LO(front)-> T -TD(rear)-> R -TD(front)-> A -LO(rear)-> F"),
        ("b2_2ms.json", "F -LO(front)-> T1 -TD(rear)-> R -LO(rear)-> T2 -TD(front)-> F"),
        ("b0_1ms.json", "F -TD(rear)-> A1 -LO(front)-> R -TD(front)-> A2 -LO(rear)-> F"),
        ("trot_2ms.json", "D1 -LO(FR,RL)-> T1 -TD(FL,RR)-> D2 -LO(FL,RR)-> T2 -TD(FR,RL)-> D1"),
        ("trot_half_2ms.json", "D1 -LO(FR,RL)-> T1 -TD(FL,RR)-> D1"),
        ("pace_2ms.json", "D1 -LO(FR,RR)-> T1 -TD(FL,RL)-> D2 -LO(FL,RL)-> T2 -TD(FR,RR)-> D1"),
        ("pace_half_2ms.json", "D1 -LO(FR,RR)-> T1 -TD(FL,RL)-> D1"),
        ("bg_3d_2ms.json", "F -LO(FR,FL)-> T -TD(RR,RL)-> R -TD(FR,FL)-> A -LO(RR,RL)-> F"),
        ("pf_3d_2ms.json", "A -LO(FR,FL,RR,RL)-> T -TD(FR,FL,RR,RL)-> A"),
        ("b2_3d_2ms.json", "F -LO(FR,FL)-> T1 -TD(RR,RL)-> R -LO(RR,RL)-> T2 -TD(FR,FL)-> F"),
        (
            "transverse_gallop_2ms.json",
            "RL -TD(RR)-> RL+RR -LO(RL)-> RR -TD(FL)-> RR+FL -LO(RR)-> FL -TD(FR)-> FL+FR -LO(FL)-> FR \
             -LO(FR)-> flight -TD(RL)-> RL",
        ),
        (
            "rotary_gallop_2ms.json",
            "RL -TD(RR)-> RL+RR -LO(RL)-> RR -TD(FR)-> RR+FR -LO(RR)-> FR -TD(FL)-> FR+FL -LO(FR)-> FL \
             -LO(FL)-> flight -TD(RL)-> RL",
        ),
        (
            "half_bound_2ms.json",
            "hind -LO(RR,RL)-> extended -TD(FL)-> FL -TD(FR)-> FL+FR -LO(FL)-> FR -LO(FR)-> gathered -TD(RR,RL)-> hind",
        ),
    ];
    for (file, cycle) in expected {
        let problem = Problem::load(&problems_dir().join(file)).unwrap();
        assert_eq!(problem.gait().describe(), cycle, "{file}");
        let ModelSource::File(model) = &problem.file().model else { panic!("{file}: the model is not a file") };
        assert!(model.is_file(), "{file}: the model path resolves against the problem file");
    }
}

#[test]
fn malformed_json_names_the_position() {
    let message = error_of("{\"model\": ");
    assert!(message.contains("malformed JSON"), "{message}");
}

#[test]
fn unknown_fields_are_errors() {
    let message = edited(|j| j["speeed"] = 2.0.into());
    assert!(message.contains("unknown field `speeed`"), "{message}");
    let message = edited(|j| j["bounds"]["pitch"] = serde_json::json!([-5, 5]));
    assert!(message.contains("bounds") && message.contains("unknown field `pitch`"), "{message}");
}

#[test]
fn unknown_readings_and_impact_configurations_are_errors() {
    let message = edited(|j| j["urdf_reading"] = "matlab".into());
    assert!(message.contains("field `urdf_reading`") && message.contains("expected `exact` or `frost`"), "{message}");
    let message = edited(|j| j["impact_configuration"] = "after".into());
    assert!(message.contains("field `impact_configuration`") && message.contains("`post_impact`"), "{message}");
    // A URDF that FROST's rounding leaves without an inertia is an error of the model field that
    // says so: a link whose moments round to 0 but for one.
    let scratch = tempfile::Builder::new().prefix("gaitopt-rounded-").tempdir().unwrap();
    let dir = scratch.path();
    let urdf = std::fs::read_to_string(problems_dir().join("../models/a1.urdf")).unwrap().replacen(
        r#"ixx="0.01683993""#,
        r#"ixx="0.000001""#,
        1,
    );
    let model = dir.join("tiny_trunk.urdf");
    std::fs::write(&model, urdf).unwrap();
    let message = edited(|j| {
        j["model"] = model.to_str().unwrap().into();
        j["urdf_reading"] = "frost".into();
    });
    assert!(message.contains("field `model`") && message.contains("trunk") && message.contains("frost"), "{message}");
}

#[test]
fn window_groups_must_name_contact_groups_once() {
    for (edit, field, reason) in [
        (
            serde_json::json!({"touchdown_velocity": {"groups": ["middle"]}}),
            "touchdown_velocity.groups",
            "`middle` is not a contact group",
        ),
        (serde_json::json!({"touchdown_velocity": {"groups": []}}), "touchdown_velocity.groups", "at least one"),
        (
            serde_json::json!({"clearance_windows": {"groups": ["front", "front"]}}),
            "clearance_windows[0].groups",
            "`front` is named twice",
        ),
    ] {
        let message = edited(|j| {
            let (key, value) = edit.as_object().unwrap().iter().next().unwrap();
            if key == "clearance_windows" {
                j[key] = serde_json::json!([{"domains": "flight", "height": 0.03, "points": [1, 3], "groups": value["groups"]}]);
            } else {
                j[key]["groups"] = value["groups"].clone();
            }
        });
        assert!(message.contains(&format!("field `{field}`")) && message.contains(reason), "{message}");
    }
}

#[test]
fn missing_model_is_an_error() {
    let message = edited(|j| j["model"] = "../models/no_such_robot.urdf".into());
    assert!(message.contains("field `model`") && message.contains("no such file"), "{message}");
}

#[test]
fn negative_and_zero_speeds_are_errors() {
    for speed in [-1.0, 0.0] {
        let message = edited(|j| j["speed"] = speed.into());
        assert!(message.contains("field `speed`") && message.contains("positive"), "{message}");
    }
}

#[test]
fn zero_intervals_are_an_error() {
    let message = edited(|j| j["gait"]["domains"][2]["intervals"] = 0.into());
    assert!(message.contains("gait.domains[2].intervals") && message.contains("at least 1"), "{message}");
}

#[test]
fn an_unknown_contact_group_in_a_domain_is_an_error() {
    let message = edited(|j| j["gait"]["domains"][0]["stance"] = serde_json::json!(["middle"]));
    assert!(message.contains("gait.domains[0].stance") && message.contains("`middle`"), "{message}");
}

/// The gait data name each domain, group, leg and foot once: a problem whose domains are all
/// named alike, a foot in two groups or a group listed twice in a stance is refused, naming the
/// field.
#[test]
fn names_given_twice_in_the_gait_data_are_errors() {
    let message = edited(|j| {
        for d in j["gait"]["domains"].as_array_mut().unwrap() {
            d["name"] = "X".into();
        }
    });
    assert!(message.contains("gait.domains[1].name") && message.contains("gait.domains[0]"), "{message}");
    let message = edited(|j| j["gait"]["domains"][2]["name"] = "".into());
    assert!(message.contains("gait.domains[2].name") && message.contains("empty"), "{message}");
    let message = edited(|j| j["gait"]["domains"][3]["stance"] = serde_json::json!(["front", "rear", "front"]));
    assert!(message.contains("gait.domains[3].stance") && message.contains("`front` twice"), "{message}");
    let message = edited(|j| j["contact_groups"][1]["name"] = "front".into());
    assert!(message.contains("contact_groups[1].name") && message.contains("contact_groups[0]"), "{message}");
    let message = edited(|j| j["contact_groups"][1]["frames"] = serde_json::json!(["FR_foot", "RL_foot"]));
    assert!(message.contains("contact_groups[1].frames") && message.contains("`FR_foot`"), "{message}");
    let message = edited(|j| j["contact_groups"][0]["legs"] = serde_json::json!(["FR", "FR"]));
    assert!(message.contains("contact_groups[0].legs") && message.contains("`FR` twice"), "{message}");
}

/// What full (3-D) coordinates ask of a problem: one foot per contact group, the pyramid in the
/// calf frame, FROST's row options well formed, and the hip, roll, yaw and lateral bounds only
/// where the coordinates have them.
#[test]
fn full_coordinates_need_one_foot_per_group_and_their_own_bounds() {
    let trot_edited = |edit: &dyn Fn(&mut serde_json::Value)| file_edited("trot_2ms.json", edit);
    let message = trot_edited(&|j| {
        j["contact_groups"][0]["legs"] = serde_json::json!(["FR", "FL"]);
        j["contact_groups"][0]["frames"] = serde_json::json!(["FR_foot", "FL_foot"]);
        j["contact_groups"].as_array_mut().unwrap().remove(1);
    });
    assert!(message.contains("contact_groups[0].legs") && message.contains("one leg per contact group"), "{message}");
    // The calf frame (FROST's) bounds its components by the pyramid only.
    let message = trot_edited(&|j| j["friction_frame"] = "calf".into());
    assert!(message.contains("field `friction_frame`") && message.contains("pyramid"), "{message}");
    let message = trot_edited(&|j| j["virtual_constraint_gains"] = serde_json::json!([100, 20]));
    assert!(message.contains("field `virtual_constraint_gains`") && message.contains("coefficients"), "{message}");
    let message = trot_edited(&|j| {
        j["virtual_constraint_rows"] = "coefficients".into();
        j["virtual_constraint_gains"] = serde_json::json!([100, -20]);
    });
    assert!(message.contains("field `virtual_constraint_gains`") && message.contains("non-negative"), "{message}");
    let message = trot_edited(&|j| j["parameter_copies"] = "per_point".into());
    assert!(message.contains("field `parameter_copies`") && message.contains("coefficients"), "{message}");
    let message = trot_edited(&|j| j["parameter_copies"] = "per_node".into());
    assert!(message.contains("parameter_copies") && message.contains("per_point"), "{message}");
    let message = trot_edited(&|j| j["stance_row_gains"] = serde_json::json!([1, 1]));
    assert!(message.contains("field `stance_row_gains`") && message.contains("anchored"), "{message}");
    let message = trot_edited(&|j| j["stance_rows"] = "holonomic".into());
    assert!(message.contains("stance_rows") && message.contains("anchored"), "{message}");
    let message = trot_edited(&|j| j["bounds"]["lateral"] = serde_json::json!([0.1, -0.1]));
    assert!(message.contains("bounds.lateral") && message.contains("lower <= upper"), "{message}");
    let message = trot_edited(&|j| j["bounds"]["roll_deg"] = serde_json::json!([5, -5]));
    assert!(message.contains("bounds.roll_deg") && message.contains("lower <= upper"), "{message}");
    let message = trot_edited(&|j| j["gait"]["domains"][0]["stance"] = serde_json::json!(["FR", "RL", "FR"]));
    assert!(message.contains("gait.domains[0].stance") && message.contains("`FR` twice"), "{message}");
    let message = trot_edited(&|j| j["gait"]["domains"][2]["stance"] = serde_json::json!(["FL", "XX"]));
    assert!(message.contains("gait.domains[2].stance") && message.contains("XX"), "{message}");
    let message = trot_edited(&|j| j["contact_groups"][1]["frames"] = serde_json::json!(["FR_foot"]));
    assert!(message.contains("contact_groups[1].frames") && message.contains("`FR_foot`"), "{message}");
    // A domain that keeps the previous stance lands and lifts nothing.
    let message = trot_edited(&|j| j["gait"]["domains"][1]["stance"] = serde_json::json!(["FR", "RL"]));
    assert!(message.contains("same stance set"), "{message}");
    // Mirror symmetry: full coordinates, every foot in one pair, the half stride ending in flight.
    let half_edited = |edit: &dyn Fn(&mut serde_json::Value)| file_edited("trot_half_2ms.json", edit);
    let message = half_edited(&|j| j["gait"]["symmetry"]["mirror"] = serde_json::json!([["FR", "FL"]]));
    assert!(message.contains("gait.symmetry.mirror") && message.contains("`RR` is in no pair"), "{message}");
    let message = half_edited(&|j| j["gait"]["symmetry"]["mirror"] = serde_json::json!([["FR", "FL"], ["FL", "RR"]]));
    assert!(message.contains("gait.symmetry.mirror[1]") && message.contains("more than one pair"), "{message}");
    let message = half_edited(&|j| j["gait"]["symmetry"]["mirror"][1] = serde_json::json!(["RR", "XX"]));
    assert!(message.contains("gait.symmetry.mirror[1]") && message.contains("`XX`"), "{message}");
    let message = half_edited(&|j| {
        let domains = j["gait"]["domains"].as_array_mut().unwrap();
        domains.swap(0, 1);
    });
    assert!(message.contains("field `gait`") && message.contains("end in a flight"), "{message}");
    let message = edited(|j| j["gait"]["symmetry"] = serde_json::json!({"mirror": [["front", "rear"]]}));
    assert!(message.contains("gait.symmetry") && message.contains("full coordinates"), "{message}");
    let message = edited(|j| j["bounds"]["hip_deg"] = serde_json::json!([-10, 10]));
    assert!(message.contains("bounds.hip_deg") && message.contains("full coordinates only"), "{message}");
    let message = edited(|j| j["bounds"]["lateral"] = serde_json::json!([0, 0]));
    assert!(message.contains("bounds.lateral") && message.contains("full coordinates only"), "{message}");
    let message = edited(|j| j["coordinates"] = "spatial".into());
    assert!(message.contains("field `coordinates`") && message.contains("full"), "{message}");
}

/// The same rule holds for a gait built in memory.
#[test]
fn gaits_built_in_memory_refuse_names_given_twice() {
    use gaitopt::gait::{ContactGroup, Domain, Gait};
    let group =
        |name: &str| ContactGroup { name: name.into(), legs: vec!["FR".into()], frames: vec!["FR_foot".into()] };
    let domain = |name: &str, stance: Vec<usize>| Domain {
        name: name.into(),
        stance,
        intervals: 5,
        duration_bounds: (0.05, 0.5),
        duration_guess: 0.1,
    };
    let twice = Gait::new("PF", vec![group("all")], vec![domain("X", vec![0]), domain("X", vec![])]).unwrap_err();
    assert!(twice.to_string().contains("`X` is named twice"), "{twice}");
    let stance = Gait::new("PF", vec![group("all")], vec![domain("A", vec![0, 0]), domain("T", vec![])]).unwrap_err();
    assert!(stance.to_string().contains("twice in its stance"), "{stance}");
    assert!(Gait::new("PF", vec![group("all")], vec![domain("A", vec![0]), domain("T", vec![])]).is_ok());
}

#[test]
fn an_impossible_cycle_is_an_error() {
    // F directly followed by R: the front lifts while the rear lands.
    let message = edited(|j| {
        let domains = j["gait"]["domains"].as_array_mut().unwrap();
        domains.remove(1);
    });
    assert!(message.contains("field `gait`") && message.contains("land while others lift"), "{message}");
}

#[test]
fn a_duration_guess_outside_its_bounds_is_an_error() {
    let message = edited(|j| j["gait"]["domains"][1]["duration_guess"] = 2.0.into());
    assert!(message.contains("outside its bounds"), "{message}");
}

#[test]
fn reversed_ranges_and_wrong_types_are_errors() {
    let message = edited(|j| j["bounds"]["pitch_deg"] = serde_json::json!([5, -5]));
    assert!(message.contains("bounds.pitch_deg") && message.contains("lower <= upper"), "{message}");
    let message = edited(|j| j["friction"] = "high".into());
    assert!(message.contains("field `friction`") && message.contains("invalid type"), "{message}");
    let message = edited(|j| j["ipopt"]["tol"] = serde_json::json!([1e-6]));
    assert!(message.contains("ipopt.tol"), "{message}");
}

#[test]
fn an_unreadable_file_is_an_error() {
    let path = problems_dir().join("no_such_problem.json");
    let err = Problem::load(&path).unwrap_err();
    assert!(matches!(err, ProblemError::Read { .. }));
    assert!(err.to_string().contains("no_such_problem.json"), "{err}");
}

#[test]
fn variable_scaling_needs_positive_factors_and_user_scaling() {
    let message = edited(|j| j["variable_scaling"]["force"] = (-1e-4).into());
    assert!(message.contains("variable_scaling.force") && message.contains("positive"), "{message}");
    let message = edited(|j| j["variable_scaling"]["torque"] = 0.0.into());
    assert!(message.contains("variable_scaling.torque"), "{message}");
    let message = edited(|j| j["ipopt"]["nlp_scaling_method"] = "gradient-based".into());
    assert!(message.contains("ipopt.nlp_scaling_method") && message.contains("user-scaling"), "{message}");
    let message = edited(|j| j["variable_scaling"]["mass"] = 1.0.into());
    assert!(message.contains("unknown field `mass`"), "{message}");
}

#[test]
fn the_authors_problem_files_load_with_their_settings() {
    use gaitopt::model::UrdfReading;
    use gaitopt::problem::{
        ContactFrame, CostIntegral, FrictionModel, ImpactConfiguration, LiftOffForce, ParameterCopies, StanceCalfRule,
        VirtualConstraintRows,
    };
    // The nominal PF and BE libraries' code version (zero force at lift-off, no constant work);
    // the published code (BG, B2, B0, the shifted BE libraries: free, 1 J per domain).
    for (file, calf_rule, published) in [
        ("pf_2ms.json", StanceCalfRule::EveryStance, false),
        ("be_2ms.json", StanceCalfRule::SingleStance, false),
        ("be_shifted_2ms.json", StanceCalfRule::SingleStance, true),
        ("bg_2ms.json", StanceCalfRule::SingleStance, true),
        ("b2_2ms.json", StanceCalfRule::SingleStance, true),
        ("b0_1ms.json", StanceCalfRule::SingleStance, true),
    ] {
        let problem = Problem::load(&problems_dir().join("authors_code").join(file)).unwrap();
        let f = problem.file();
        assert_eq!(f.friction_frame, ContactFrame::Calf, "{file}");
        let lift_off = if published { LiftOffForce::Free } else { LiftOffForce::Zero };
        assert_eq!(f.lift_off_force, lift_off, "{file}");
        assert_eq!(f.cost_constant_per_domain, if published { 1.0 } else { 0.0 }, "{file}");
        // FROST's model: the URDF read as their FROST reads it (rounded, each foot's mass at its
        // calf joint), not changed.
        assert_eq!(f.urdf_reading, UrdfReading::Frost, "{file}");
        assert!(f.model_changes.is_empty(), "{file}");
        assert_eq!(f.friction_model, FrictionModel::Pyramid, "{file}");
        assert!((f.friction_bound() - 0.6 / 2f64.sqrt()).abs() < 1e-15, "{file}");
        assert_eq!(f.cost_integral, CostIntegral::LeftRiemann, "{file}");
        assert_eq!(f.bounds.stance_calf_in, calf_rule, "{file}");
        assert_eq!(f.bounds.height[0], 0.2, "{file}");
        assert!(!f.impulse_bounds && !f.clearance_windows.is_empty() && f.stance_foot_boxes.len() == 2, "{file}");
        assert!(f.relaxes("collocation") && f.relaxes("virtual constraint"), "{file}");
        // Their impact map is relaxed too (their libraries meet it within 1e-3 at the post-impact
        // configuration, and only there); continuity stays exact in these sagittal forms.
        assert!(f.relaxes("impact") && !f.relaxes("periodicity") && !f.relaxes("average speed"), "{file}");
    }
    // The full forms add FROST's row forms, its impact configuration and its per-node copies.
    for file in ["pf_2ms.json", "be_2ms.json", "be_shifted_2ms.json", "bg_2ms.json", "b2_2ms.json", "b0_1ms.json"] {
        let problem = Problem::load(&problems_dir().join("authors_code/full").join(file)).unwrap();
        let f = problem.file();
        assert_eq!(f.virtual_constraint_rows, VirtualConstraintRows::Coefficients, "{file}");
        assert_eq!(f.parameter_copies, ParameterCopies::PerPoint, "{file}");
        assert_eq!(f.impact_configuration, ImpactConfiguration::PostImpact, "{file}");
        assert_eq!(f.urdf_reading, UrdfReading::Frost, "{file}");
    }
}

#[test]
fn the_shipped_study_files_load_with_their_problems() {
    let studies = Path::new(env!("CARGO_MANIFEST_DIR")).join("studies");
    // The design studies run BE, BG, B2 and B0 on five designs and PF on the nominal one.
    for (file, gaits) in [("paper.json", 4), ("authors_code.json", 21), ("authors_designs.json", 21)] {
        let study = gaitopt::study::Study::load(&studies.join(file)).unwrap();
        assert_eq!(study.gaits.len(), gaits, "{file}");
    }
}

#[test]
fn bad_study_files_name_the_field_and_the_reason() {
    let problems = problems_dir();
    let scratch = tempfile::Builder::new().prefix("gaitopt-bad-studies-").tempdir().unwrap();
    let dir = scratch.path();
    let base = serde_json::json!({
        "gaits": { "BE": problems.join("be_2ms.json") },
        "variants": { "nominal": [], "f10": [{ "link": "trunk", "com_shift": [0.1, 0.0, 0.0] }] },
        "speeds": { "from": 1.0, "to": 2.0, "step": 0.5 },
        "seed_speed": 2.0,
        "cold_starts": 1,
        "option_sets": { "shipped": {} },
        "budget": { "warm": { "max_iterations": 10 }, "cold": { "max_iterations": 10 }, "hang_guard_seconds": 60 }
    });
    let shifted = problems.join("authors_code/be_shifted_2ms.json");
    let cases: [(&str, serde_json::Value, &[&str]); 6] = [
        (
            "variant_problems_unknown_gait",
            serde_json::json!({ "variant_problems": { "BG": { "f10": shifted } } }),
            &["variant_problems.BG", "no gait `BG`"],
        ),
        (
            "variant_problems_unknown_variant",
            serde_json::json!({ "variant_problems": { "BE": { "f20": shifted } } }),
            &["variant_problems.BE.f20", "no variant `f20`"],
        ),
        (
            "variant_problems_other_gait",
            serde_json::json!({ "variant_problems": { "BE": { "f10": problems.join("bg_2ms.json") } } }),
            &["variant_problems.BE.f10", "gait `BG`"],
        ),
        (
            "variant_problems_missing_file",
            serde_json::json!({ "variant_problems": { "BE": { "f10": dir.join("nowhere.json") } } }),
            &["variant_problems.BE.f10", "cannot read"],
        ),
        (
            "gait_variants_unknown_variant",
            serde_json::json!({ "gait_variants": { "BE": ["b10"] } }),
            &["gait_variants.BE", "no variant `b10`"],
        ),
        ("seed_off_grid", serde_json::json!({ "seed_speed": 1.7 }), &["seed_speed", "not a speed of the grid"]),
    ];
    for (name, change, expected) in cases {
        let mut study = base.clone();
        for (key, value) in change.as_object().unwrap() {
            study[key] = value.clone();
        }
        let path = dir.join(format!("{name}.json"));
        std::fs::write(&path, study.to_string()).unwrap();
        let message = gaitopt::study::Study::load(&path).err().unwrap_or_else(|| panic!("{name} loads")).to_string();
        assert!(message.contains(&format!("{name}.json")), "{name}: {message}");
        for part in expected {
            assert!(message.contains(part), "{name}: `{message}` lacks `{part}`");
        }
    }
    // The base itself loads, with the override in place where asked.
    let mut study = base.clone();
    study["variant_problems"] = serde_json::json!({ "BE": { "f10": shifted } });
    let path = dir.join("good.json");
    std::fs::write(&path, study.to_string()).unwrap();
    let loaded = gaitopt::study::Study::load(&path).unwrap();
    let sources: Vec<bool> = loaded.gaits.iter().map(|g| g.problem.path().ends_with("be_shifted_2ms.json")).collect();
    assert_eq!(sources, [false, true]);
}
