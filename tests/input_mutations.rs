//! Mutation tests over the inputs (proptest, fixed seed): one field of the shipped BG problem or
//! one attribute of the A1 URDF is replaced by a value of the wrong type, NaN, a negative or huge
//! number, or removed. Loading and a short solve (at most 10 iterations and 5 s) must end in a
//! clean error that names the file, or a solve that ran; never a panic.

use std::path::{Path, PathBuf};

use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};
use serde_json::{json, Value};

use gaitopt::ipopt::IpoptError;
use gaitopt::model::Model;
use gaitopt::problem::Problem;
use gaitopt::solve::{self, SolveError, SolveOptions};

const FEET: [&str; 4] = ["FR_foot", "FL_foot", "RR_foot", "RL_foot"];

fn repo(path: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(path)
}

fn runner(cases: u32, seed: u8) -> TestRunner {
    let config = Config { cases, failure_persistence: None, ..Config::default() };
    TestRunner::new_with_rng(config, TestRng::from_seed(RngAlgorithm::ChaCha, &[seed; 32]))
}

/// The values a mutated field takes.
fn replacement(kind: usize) -> Option<Value> {
    [
        Some(Value::Null),
        Some(json!("text")),
        Some(json!(true)),
        Some(json!(-1)),
        Some(json!(0)),
        Some(json!(-0.5)),
        Some(json!(1e300)),
        Some(json!(-1e300)),
        Some(json!(1e-300)),
        Some(json!(u64::MAX)),
        Some(json!([])),
        Some(json!({})),
        None, // removed
    ][kind % 13]
        .clone()
}

/// Every path to a value in `v` (object keys and array indices), depth first.
fn paths(v: &Value, prefix: &mut Vec<Value>, out: &mut Vec<Vec<Value>>) {
    match v {
        Value::Object(map) => {
            for (k, child) in map {
                prefix.push(json!(k));
                out.push(prefix.clone());
                paths(child, prefix, out);
                prefix.pop();
            }
        }
        Value::Array(items) => {
            for (i, child) in items.iter().enumerate() {
                prefix.push(json!(i));
                out.push(prefix.clone());
                paths(child, prefix, out);
                prefix.pop();
            }
        }
        _ => {}
    }
}

/// Replaces (or removes) the value at `path`.
fn mutate(v: &mut Value, path: &[Value], with: Option<Value>) {
    let (last, parents) = path.split_last().unwrap();
    let mut node = v;
    for step in parents {
        node = match step {
            Value::String(k) => &mut node[k.as_str()],
            _ => &mut node[step.as_u64().unwrap() as usize],
        };
    }
    match (node, last, with) {
        (Value::Object(map), Value::String(k), None) => drop(map.remove(k)),
        (Value::Array(items), i, None) => drop(items.remove(i.as_u64().unwrap() as usize)),
        (node, Value::String(k), Some(x)) => node[k.as_str()] = x,
        (node, i, Some(x)) => node[i.as_u64().unwrap() as usize] = x,
        _ => unreachable!(),
    }
}

/// Loads `text` as a problem and, if it loads, solves it briefly. An error must name the file
/// and must not be a panic caught inside Ipopt.
fn load_and_solve(text: &str, path: &Path) -> Result<(), TestCaseError> {
    let name = path.file_name().unwrap().to_string_lossy().into_owned();
    let problem = match Problem::from_json(text, path) {
        Ok(p) => p,
        Err(e) => {
            prop_assert!(e.to_string().contains(&name), "the error does not name the file: {e}");
            return Ok(());
        }
    };
    let options = SolveOptions {
        ipopt_overrides: vec![("print_level".into(), 0.into()), ("max_iter".into(), 10.into())],
        time_limit: Some(5.0),
        ..SolveOptions::default()
    };
    match solve::solve(&problem, &options, |_| true) {
        Ok(solution) => prop_assert!(!solution.status.is_empty()),
        Err(SolveError::Ipopt { source: IpoptError::CallbackPanicked { callback, message }, .. }) => {
            prop_assert!(false, "the {callback} callback panicked: {message}");
        }
        Err(e) => {
            let message = e.to_string();
            prop_assert!(message.contains("mutated") || message.contains(&name), "unnamed file: {message}");
        }
    }
    Ok(())
}

/// Mutates one field of the problem file `file` (relative to the repository) at a time, 40 times.
fn mutate_problem_file(file: &str, seed: u8) {
    let mut base: Value = serde_json::from_str(&std::fs::read_to_string(repo(file)).unwrap()).unwrap();
    base["model"] = json!(repo("models/a1.urdf"));
    let mut all = Vec::new();
    paths(&base, &mut Vec::new(), &mut all);
    let path = repo("problems/mutated.json");
    runner(40, seed)
        .run(&(0..all.len(), 0..13usize), |(field, kind)| {
            let mut problem = base.clone();
            mutate(&mut problem, &all[field], replacement(kind));
            load_and_solve(&problem.to_string(), &path)
        })
        .unwrap();
}

#[test]
fn mutated_problem_files_give_a_clean_error_or_a_clean_solve() {
    mutate_problem_file("problems/bg_2ms.json", 8);
}

/// The authors' problem has the optional fields (windows, boxes, relaxed families) the exact one lacks.
#[test]
fn mutated_authors_problem_files_give_a_clean_error_or_a_clean_solve() {
    mutate_problem_file("problems/authors_code/bg_2ms.json", 9);
}

/// The value spans `(start, end)` of every attribute of the URDF text, and the spans of its
/// attributes as a whole (` name="value"`).
fn attribute_spans(xml: &str) -> Vec<((usize, usize), (usize, usize))> {
    let mut spans = Vec::new();
    let bytes = xml.as_bytes();
    let mut i = 0;
    while let Some(offset) = xml[i..].find("=\"") {
        let eq = i + offset;
        let mut start = eq;
        while start > 0 && (bytes[start - 1].is_ascii_alphanumeric() || bytes[start - 1] == b'_') {
            start -= 1;
        }
        let value_start = eq + 2;
        let Some(len) = xml[value_start..].find('"') else { break };
        let value_end = value_start + len;
        spans.push(((value_start, value_end), (start.saturating_sub(1), value_end + 1)));
        i = value_end + 1;
    }
    spans
}

#[test]
fn mutated_urdfs_give_a_clean_error_or_a_clean_solve() {
    let xml = std::fs::read_to_string(repo("models/a1.urdf")).unwrap();
    let spans = attribute_spans(&xml);
    assert!(spans.len() > 100, "{} attributes", spans.len());
    let values = ["nan", "inf", "-1", "0", "1e300", "-1e300", "1e-300", "abc", "", "1 2", "0 0 0", "-0.2 7 1e5"];
    let dir = std::env::temp_dir().join(format!("gaitopt-mutations-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let urdf = dir.join("mutated.urdf");
    let mut problem: Value =
        serde_json::from_str(&std::fs::read_to_string(repo("problems/pf_2ms.json")).unwrap()).unwrap();
    problem["model"] = json!(urdf);
    let problem_text = problem.to_string();
    let problem_path = dir.join("problem.json");
    runner(40, 9)
        .run(&(0..spans.len(), 0..values.len() + 1), |(attribute, kind)| {
            let ((vs, ve), (as_, ae)) = spans[attribute];
            let text = match values.get(kind) {
                Some(v) => format!("{}{v}{}", &xml[..vs], &xml[ve..]),
                None => format!("{}{}", &xml[..as_], &xml[ae..]), // the attribute removed
            };
            match Model::from_urdf_str(&text, "mutated.urdf", &FEET) {
                Err(e) => prop_assert!(e.to_string().starts_with("mutated.urdf: "), "{e}"),
                Ok(model) => prop_assert!(model.total_mass().is_finite()),
            }
            std::fs::write(&urdf, &text).unwrap();
            load_and_solve(&problem_text, &problem_path)
        })
        .unwrap();
    std::fs::remove_dir_all(dir).unwrap();
}
