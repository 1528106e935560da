//! `gaitopt model`: its JSON agrees with the library for a list of states and for a single
//! state, honours `--contacts`, and bad state files give errors naming file, state and field.

mod model_common;

use std::path::PathBuf;
use std::process::Command;

use gaitopt::model;
use model_common::{a1, max_diff, model_path, random_q, random_vec, rng};
use serde_json::{json, Value};

/// Writes `contents` to the file `name` in a fresh temporary folder, removed when the folder
/// (the first value) is dropped.
fn temp_file(name: &str, contents: &str) -> (tempfile::TempDir, PathBuf) {
    let dir = tempfile::Builder::new().prefix("gaitopt-model-cli-").tempdir().unwrap();
    let path = dir.path().join(name);
    std::fs::write(&path, contents).unwrap();
    (dir, path)
}

/// Runs `gaitopt model models/a1.urdf --state STATE EXTRA...`: (success, stdout, stderr).
fn run(state: &PathBuf, extra: &[&str]) -> (bool, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_gaitopt"))
        .arg("model")
        .arg(model_path("a1.urdf"))
        .arg("--state")
        .arg(state)
        .args(extra)
        .output()
        .unwrap();
    (out.status.success(), String::from_utf8(out.stdout).unwrap(), String::from_utf8(out.stderr).unwrap())
}

fn numbers(v: &Value) -> Vec<f64> {
    v.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect()
}

#[test]
fn prints_the_dynamics_terms_of_each_state() {
    let model = a1();
    let mut rng = rng(51);
    let states: Vec<(Vec<f64>, Vec<f64>, Vec<f64>)> = (0..2)
        .map(|_| (random_q(&model, &mut rng), random_vec(18, 1.0, &mut rng), random_vec(18, 1.0, &mut rng)))
        .collect();
    let file = json!(states.iter().map(|(q, v, a)| json!({"q": q, "v": v, "a": a})).collect::<Vec<_>>());
    let (_dir, path) = temp_file("states.json", &file.to_string());
    let (ok, stdout, stderr) = run(&path, &[]);
    assert!(ok, "{stderr}");
    let out: Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(out["nq"], 18);
    let printed = out["states"].as_array().unwrap();
    assert_eq!(printed.len(), 2);
    for ((q, v, a), s) in states.iter().zip(printed) {
        let mut id = vec![0.0; 18];
        model::inverse_dynamics(&model, q, v, a, &mut id);
        assert!(max_diff(&numbers(&s["inverse_dynamics"]), &id) < 1e-12);
        let mut h = vec![0.0; 18];
        model::inverse_dynamics(&model, q, v, &[0.0; 18], &mut h);
        assert!(max_diff(&numbers(&s["h"]), &h) < 1e-12);
        let m = model::mass_matrix(&model, q);
        for r in 0..18 {
            let row: Vec<f64> = m.row(r).iter().copied().collect();
            assert!(max_diff(&numbers(&s["M"][r]), &row) < 1e-12);
        }
        let contacts = s["contacts"].as_array().unwrap();
        assert_eq!(contacts.len(), 4);
        assert_eq!(contacts[2]["name"], "RR_foot");
        assert!(max_diff(&numbers(&contacts[2]["position"]), &model::contact_position(&model, q, 2)) < 1e-12);
        let jac = model::contact_jacobian(&model, q, 2);
        assert!(max_diff(&numbers(&contacts[2]["jacobian"][1]), &jac[18..36]) < 1e-12);
        assert!(max_diff(&numbers(&s["center_of_mass"]), &model::center_of_mass(&model, q)) < 1e-12);
        let l = model::angular_momentum_about_com(&model, q, v);
        assert!(max_diff(&numbers(&s["angular_momentum"]), &l) < 1e-12);
    }
}

#[test]
fn accepts_a_single_state_and_a_contact_list() {
    let zero = vec![0.0; 18];
    let (_dir, path) = temp_file("single.json", &json!({"q": zero, "v": zero, "a": zero}).to_string());
    let (ok, stdout, stderr) = run(&path, &["--contacts", "FL_foot,trunk"]);
    assert!(ok, "{stderr}");
    let out: Value = serde_json::from_str(&stdout).unwrap();
    let contacts = out["states"][0]["contacts"].as_array().unwrap();
    let names: Vec<&str> = contacts.iter().map(|c| c["name"].as_str().unwrap()).collect();
    assert_eq!(names, ["FL_foot", "trunk"]);
    assert!(max_diff(&numbers(&contacts[0]["position"]), &[0.183, 0.13205, -0.4]) < 1e-12);
}

#[test]
fn bad_state_files_name_the_file_the_state_and_the_field() {
    let good = json!({"q": vec![0.0; 18], "v": vec![0.0; 18], "a": vec![0.0; 18]});
    let cases = [
        (
            "short.json",
            json!([good, {"q": vec![0.0; 18], "v": vec![0.0; 17], "a": vec![0.0; 18]}]).to_string(),
            "state 1, field `v`: has length 17, expected 18",
        ),
        ("missing.json", json!({"q": vec![0.0; 18], "v": vec![0.0; 18]}).to_string(), "state 0, field `a`: missing"),
        (
            "text.json",
            json!([{"q": vec![0.0; 18], "v": vec![0.0; 18], "a": vec!["x"; 18]}]).to_string(),
            "state 0, field `a`: entry 0 is \"x\", not a number",
        ),
        (
            "typo.json",
            json!({"q": vec![0.0; 18], "v": vec![0.0; 18], "a": vec![0.0; 18], "qd": []}).to_string(),
            "unknown field `qd`",
        ),
        ("broken.json", "[{\"q\": [".to_string(), "not valid JSON"),
        ("number.json", "3".to_string(), "expected a state object or a list"),
    ];
    for (name, contents, expected) in cases {
        let (_dir, path) = temp_file(name, &contents);
        let (ok, _, stderr) = run(&path, &[]);
        assert!(!ok, "{name} should fail");
        assert!(stderr.contains(name) && stderr.contains(expected), "{name}: {stderr}");
    }
    let (ok, _, stderr) = run(&PathBuf::from("/nonexistent/state.json"), &[]);
    assert!(!ok && stderr.contains("/nonexistent/state.json"), "{stderr}");
}
