//! Bad problem files give errors that name the file, the field and the reason; the shipped
//! problem files load.

use std::path::{Path, PathBuf};

use gaitopt::problem::{Problem, ProblemError};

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
    ];
    for (file, cycle) in expected {
        let problem = Problem::load(&problems_dir().join(file)).unwrap();
        assert_eq!(problem.gait.describe(), cycle, "{file}");
        assert!(problem.file.model.is_file(), "{file}: the model path resolves against the problem file");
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
    use gaitopt::problem::{CostIntegral, FrictionModel, StanceCalfRule};
    for (file, calf_rule) in [
        ("pf_2ms.json", StanceCalfRule::EveryStance),
        ("be_2ms.json", StanceCalfRule::SingleStance),
        ("bg_2ms.json", StanceCalfRule::SingleStance),
        ("b2_2ms.json", StanceCalfRule::SingleStance),
        ("b0_1ms.json", StanceCalfRule::SingleStance),
    ] {
        let problem = Problem::load(&problems_dir().join("authors_code").join(file)).unwrap();
        let f = &problem.file;
        assert_eq!(f.friction_model, FrictionModel::Pyramid, "{file}");
        assert!((f.friction_bound() - 0.6 / 2f64.sqrt()).abs() < 1e-15, "{file}");
        assert_eq!(f.cost_integral, CostIntegral::LeftRiemann, "{file}");
        assert_eq!(f.bounds.stance_calf_in, calf_rule, "{file}");
        assert_eq!(f.bounds.height[0], 0.2, "{file}");
        assert!(!f.impulse_bounds && !f.clearance_windows.is_empty() && f.stance_foot_boxes.len() == 2, "{file}");
        assert!(f.relaxes("collocation") && f.relaxes("virtual constraint"), "{file}");
        assert!(!f.relaxes("impact") && !f.relaxes("periodicity") && !f.relaxes("average speed"), "{file}");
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
