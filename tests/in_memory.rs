//! The in-memory API: problems built and edited as values (their robot from URDF text or a
//! parsed model), the file format a serialisation of the data, warm starts from a solution value.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use gaitopt::problem::MAX_INTERVALS_PER_DOMAIN;
use gaitopt::robot::RobotError;
use gaitopt::solve::prepare;
use gaitopt::{solve, Model, ModelSource, Problem, ProblemError, Robot, SolveOptions, WarmStart, WarmStartPoint};

fn repo(path: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(path)
}

fn shipped(name: &str) -> Problem {
    Problem::load(&repo("problems").join(name)).unwrap()
}

fn urdf() -> String {
    std::fs::read_to_string(repo("models/a1.urdf")).unwrap()
}

/// The field and reason of a schema error, panicking on any other.
fn field_of(error: ProblemError) -> (String, String) {
    match error {
        ProblemError::Schema { field, reason, .. } => (field, reason),
        other => panic!("not a schema error: {other}"),
    }
}

/// What a robot's dynamics look like from outside: its sizes, masses and contact names.
fn robot_facts(robot: &Robot) -> (usize, usize, Vec<f64>, Vec<String>) {
    (robot.dim(), robot.num_joints(), robot.model.body_masses(), robot.model.contact_names().to_vec())
}

#[test]
fn a_robot_from_urdf_text_or_a_parsed_model_is_the_robot_of_the_file() {
    let from_file = shipped("bg_2ms.json");
    let expected = robot_facts(&from_file.robot().unwrap());

    let mut file = from_file.file().clone();
    file.model = ModelSource::urdf(urdf());
    let from_text = Problem::new(file.clone(), "bg (text)").unwrap();
    assert_eq!(robot_facts(&from_text.robot().unwrap()), expected);

    // A parsed model's contacts are re-chosen from the contact groups.
    file.model = Model::from_urdf_str(&urdf(), "a1", &[]).unwrap().into();
    let from_model = Problem::new(file, "bg (model)").unwrap();
    assert_eq!(robot_facts(&from_model.robot().unwrap()), expected);
    assert_eq!(from_model.path(), Path::new("bg (model)"));
}

#[test]
fn a_parsed_model_takes_no_changes_nor_reading_and_has_no_file_form() {
    let mut file = shipped("pf_2ms.json").into_file();
    file.model = Model::from_urdf_str(&urdf(), "a1", &[]).unwrap().into();
    let problem = Problem::new(file.clone(), "pf").unwrap();
    let (field, reason) = field_of(problem.file().to_json(Path::new("pf")).unwrap_err());
    assert_eq!(field, "model");
    assert!(reason.contains("parsed model"), "{reason}");

    // Nor another reading of its URDF: it has been read already.
    let mut frost = file.clone();
    frost.urdf_reading = gaitopt::model::UrdfReading::Frost;
    let (field, reason) = field_of(Problem::new(frost, "pf").unwrap_err());
    assert_eq!(field, "urdf_reading");
    assert!(reason.contains("read already"), "{reason}");

    let changes = r#"[{"link": "trunk", "com_shift": [0.01, 0, 0]}]"#;
    file.model_changes = serde_json::from_str(changes).unwrap();
    let (field, reason) = field_of(Problem::new(file, "pf").unwrap_err());
    assert_eq!(field, "model_changes");
    assert!(reason.contains("URDF"), "{reason}");
}

#[test]
fn the_file_format_is_a_serialisation_of_the_data_even_with_the_urdf_inline() {
    let mut file = shipped("be_2ms.json").into_file();
    file.model = ModelSource::urdf(urdf());
    let problem = Problem::new(file, "be").unwrap();
    let text = problem.file().to_json(Path::new("be")).unwrap();
    assert!(text.contains("\"urdf\": \"<?xml") || text.contains("\"urdf\": \"<robot"), "the URDF is inline");
    // Loaded from anywhere: an inline model needs no file beside it.
    let again = Problem::from_json(&text, Path::new("/nowhere/be.json")).unwrap();
    assert_eq!(again.gait().describe(), problem.gait().describe());
    assert_eq!(robot_facts(&again.robot().unwrap()), robot_facts(&problem.robot().unwrap()));
    assert_eq!(again.file().to_json(Path::new("be")).unwrap(), text);

    let bad = text.replace("\"urdf\": \"", "\"urdf\": 3, \"x\": \"");
    let (field, reason) = field_of(Problem::from_json(&bad, Path::new("be.json")).unwrap_err());
    assert_eq!(field, "model");
    assert!(reason.contains("URDF file's path"), "{reason}");
}

#[test]
fn edits_are_validated_again_and_keep_the_gait_in_step_with_the_data() {
    let problem = shipped("bg_2ms.json");
    let faster = problem.with_speed(2.5).unwrap();
    assert_eq!(faster.file().speed, 2.5);
    assert_eq!(problem.file().speed, 2.0, "the original is untouched");
    let (field, _) = field_of(problem.with_speed(-1.0).unwrap_err());
    assert_eq!(field, "speed");

    let finer = problem.refined(2).unwrap();
    for ((spec, domain), original) in
        finer.file().gait.domains.iter().zip(&finer.gait().domains).zip(&problem.gait().domains)
    {
        assert_eq!(spec.intervals, 2 * original.intervals);
        assert_eq!(domain.intervals, spec.intervals, "the gait follows the data");
    }
    let too_fine = problem.refined(MAX_INTERVALS_PER_DOMAIN).unwrap_err().to_string();
    assert!(too_fine.contains("gait.domains[0].intervals"), "{too_fine}");

    let renamed = problem.edited(|file| file.gait.domains[0].stance = vec!["middle".into()]).unwrap_err();
    let (field, reason) = field_of(renamed);
    assert_eq!(field, "gait.domains[0].stance");
    assert!(reason.contains("middle"), "{reason}");
}

#[test]
fn a_parsed_robot_with_its_contacts_out_of_order_is_refused() {
    let problem = shipped("pf_2ms.json");
    let mut frames: Vec<&str> =
        problem.gait().groups.iter().flat_map(|g| g.frames.iter().map(String::as_str)).collect();
    frames.reverse();
    let model = Model::from_urdf_str(&urdf(), "a1", &frames).unwrap();
    let error = Robot::sagittal(model.clone(), &problem.gait().groups).unwrap_err();
    assert_eq!(error, RobotError::ContactsOutOfOrder);
    frames.reverse();
    assert!(Robot::sagittal(model.with_contacts(&frames).unwrap(), &problem.gait().groups).is_ok());
    assert!(model.with_contacts(&["no_such_foot"]).unwrap_err().to_string().contains("no_such_foot"));
}

#[test]
fn a_warm_start_from_a_solution_value_is_the_warm_start_from_its_file() {
    let problem = shipped("pf_2ms.json");
    let quiet = SolveOptions { ipopt_overrides: vec![("print_level".into(), 0.into())], ..SolveOptions::default() };
    let solution = solve(&problem, &quiet, |_| true).unwrap();
    assert!(solution.converged, "{}", solution.status);
    let path = std::env::temp_dir().join(format!("gaitopt-in-memory-{}.solution.json", std::process::id()));
    solution.save(&path).unwrap();

    let neighbour = problem.with_speed(2.1).unwrap();
    let start = |warm: WarmStart| {
        let options =
            SolveOptions { warm_start: Some(warm), warm_start_point: WarmStartPoint::Optimum, ..quiet.clone() };
        let t = prepare(&neighbour, &options).unwrap();
        (t.start, t.start_multipliers)
    };
    let solution = Arc::new(solution);
    let from_value = start(WarmStart::Solution(Arc::clone(&solution)));
    let from_file = start(WarmStart::File(path.clone()));
    std::fs::remove_file(&path).ok();
    // The value is the optimum exactly; the file's JSON numbers read back to within a rounding
    // (serde_json's float parser is not exactly rounding).
    assert_eq!(from_value.0, solution.raw.x, "the start is the optimum");
    let close = |a: &[f64], b: &[f64]| {
        a.len() == b.len() && a.iter().zip(b).all(|(x, y)| (x - y).abs() <= 1e-14 * x.abs().max(y.abs()))
    };
    assert!(close(&from_value.0, &from_file.0));
    let (Some(value), Some(file)) = (&from_value.1, &from_file.1) else {
        panic!("the same grid: the multipliers come along")
    };
    assert!(close(&value.0, &file.0) && close(&value.1, &file.1) && close(&value.2, &file.2));
}
