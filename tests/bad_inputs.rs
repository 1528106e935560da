//! The binary on bad inputs, as a user would meet them: problem files, URDFs, solution files and
//! command-line values that are wrong. Each run must exit with status 1 within seconds, name the
//! file (where there is one), the field and the reason, and never panic.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;
use std::time::{Duration, Instant};

use serde_json::{json, Value};

fn repo(path: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(path)
}

/// A folder for this test binary's files.
fn scratch() -> &'static Path {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        let dir = std::env::temp_dir().join(format!("gaitopt-bad-inputs-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        dir
    })
}

/// Called at the end of each test: the last of the four removes the folder.
fn done() {
    use std::sync::atomic::{AtomicUsize, Ordering};
    static FINISHED: AtomicUsize = AtomicUsize::new(0);
    if FINISHED.fetch_add(1, Ordering::SeqCst) + 1 == 4 {
        let _ = std::fs::remove_dir_all(scratch());
    }
}

/// Runs gaitopt; returns its exit code and stderr, checking that it took under 10 s and did not
/// panic.
fn gaitopt(args: &[&str]) -> (Option<i32>, String) {
    let started = Instant::now();
    let out = Command::new(env!("CARGO_BIN_EXE_gaitopt")).args(args).current_dir(scratch()).output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(started.elapsed() < Duration::from_secs(10), "{args:?} took {:?}", started.elapsed());
    assert!(!stderr.contains("panicked") && !stderr.contains("RUST_BACKTRACE"), "{args:?} panicked:\n{stderr}");
    (out.status.code(), stderr)
}

/// Runs gaitopt expecting bad input: exit 1 and an error line holding every one of `words`.
fn refused(args: &[&str], words: &[&str]) {
    let (code, stderr) = gaitopt(args);
    assert_eq!(code, Some(1), "{args:?} exited with {code:?}:\n{stderr}");
    assert!(stderr.contains("error"), "{args:?}: {stderr}");
    for word in words {
        assert!(stderr.contains(word), "{args:?}: the message does not name {word:?}:\n{stderr}");
    }
}

fn write(name: &str, text: &str) -> String {
    let path = scratch().join(name);
    std::fs::write(&path, text).unwrap();
    path.display().to_string()
}

/// The shipped BG problem with its model as an absolute path, edited.
fn problem_with(name: &str, edit: impl FnOnce(&mut Value)) -> String {
    let mut p: Value = serde_json::from_str(&std::fs::read_to_string(repo("problems/bg_2ms.json")).unwrap()).unwrap();
    p["model"] = json!(repo("models/a1.urdf"));
    edit(&mut p);
    write(name, &serde_json::to_string_pretty(&p).unwrap())
}

/// An edit of a problem file's JSON.
type Edit = Box<dyn FnOnce(&mut Value)>;

#[test]
fn bad_problem_files_name_the_field_and_the_limit() {
    let cases: Vec<(&str, Edit, &[&str])> = vec![
        (
            "huge_intervals",
            Box::new(|p| p["gait"]["domains"][0]["intervals"] = json!(1_000_000_000)),
            &["gait.domains[0].intervals", "200"],
        ),
        (
            "negative_intervals",
            Box::new(|p| p["gait"]["domains"][1]["intervals"] = json!(-3)),
            &["gait.domains[1].intervals"],
        ),
        (
            "too_many_intervals",
            Box::new(|p| {
                for d in p["gait"]["domains"].as_array_mut().unwrap() {
                    d["intervals"] = json!(180);
                }
            }),
            &["gait.domains", "720 intervals", "600"],
        ),
        ("huge_speed", Box::new(|p| p["speed"] = json!(1e9)), &["speed", "cannot be reached", "m/s"]),
        ("fast_speed", Box::new(|p| p["speed"] = json!(60.0)), &["speed", "cannot be reached", "46.4 m/s"]),
        ("negative_speed", Box::new(|p| p["speed"] = json!(-2.0)), &["speed", "positive"]),
        ("string_speed", Box::new(|p| p["speed"] = json!("fast")), &["speed", "invalid type"]),
        ("null_speed", Box::new(|p| p["speed"] = Value::Null), &["speed"]),
        ("missing_speed", Box::new(|p| drop(p.as_object_mut().unwrap().remove("speed"))), &["speed", "missing"]),
        ("negative_friction", Box::new(|p| p["friction"] = json!(-0.6)), &["friction", "positive"]),
        ("unknown_field", Box::new(|p| p["sped"] = json!(2.0)), &["sped", "unknown field"]),
        ("negative_time_limit", Box::new(|p| p["time_limit"] = json!(-1.0)), &["time_limit", "seconds"]),
        ("huge_time_limit", Box::new(|p| p["time_limit"] = json!(1e300)), &["time_limit"]),
        (
            "inverted_durations",
            Box::new(|p| p["gait"]["domains"][2]["duration_bounds"] = json!([1.0, 0.5])),
            &["gait.domains[2].duration_bounds"],
        ),
        (
            "huge_duration",
            Box::new(|p| p["gait"]["domains"][2]["duration_bounds"] = json!([0.05, 1e300])),
            &["gait.domains[2].duration_bounds", "100"],
        ),
        (
            "huge_guess",
            Box::new(|p| p["gait"]["domains"][0]["duration_guess"] = json!(1e300)),
            &["gait.domains[0].duration_guess"],
        ),
        (
            "many_domains",
            Box::new(|p| {
                let d = p["gait"]["domains"][0].clone();
                p["gait"]["domains"] = Value::Array(vec![d; 40]);
            }),
            &["gait.domains", "32"],
        ),
        ("zero_scale", Box::new(|p| p["variable_scaling"]["force"] = json!(0.0)), &["variable_scaling.force"]),
        ("tiny_scale", Box::new(|p| p["variable_scaling"]["torque"] = json!(1e-300)), &["variable_scaling.torque"]),
        ("string_bound", Box::new(|p| p["bounds"]["height"] = json!(["low", 0.5])), &["bounds.height"]),
        ("short_bound", Box::new(|p| p["bounds"]["pitch_deg"] = json!([1.0])), &["bounds.pitch_deg"]),
        ("missing_model", Box::new(|p| p["model"] = json!("no/such.urdf")), &["model", "no such file"]),
        ("huge_max_iter", Box::new(|p| p["ipopt"]["max_iter"] = json!(1_000_000_000_000i64)), &["ipopt.max_iter"]),
        ("negative_tol", Box::new(|p| p["ipopt"]["tol"] = json!(-1.0)), &["tol"]),
        ("unknown_option", Box::new(|p| p["ipopt"]["no_such_option"] = json!(1)), &["no_such_option"]),
        (
            "unsupported_option",
            Box::new(|p| p["ipopt"]["warm_start_target_mu"] = json!(1e-4)),
            &["warm_start_target_mu", "unsupported"],
        ),
        (
            "bad_warm_start_option",
            Box::new(|p| p["warm_start_ipopt"]["warm_start_bound_push"] = json!(-1.0)),
            &["warm_start_ipopt", "warm_start_bound_push"],
        ),
        ("no_groups", Box::new(|p| p["contact_groups"] = json!([])), &["contact_groups"]),
        (
            "unknown_stance",
            Box::new(|p| p["gait"]["domains"][0]["stance"] = json!(["middle"])),
            &["gait.domains[0].stance", "middle"],
        ),
        ("negative_clearance", Box::new(|p| p["flight_clearance"] = json!(-0.1)), &["flight_clearance"]),
        (
            "upward_landing",
            Box::new(|p| p["touchdown_velocity"]["vertical"] = json!([0.1, 0.5])),
            &["touchdown_velocity.vertical"],
        ),
        (
            "unknown_friction_model",
            Box::new(|p| p["friction_model"] = json!("ellipse")),
            &["friction_model", "ellipse"],
        ),
        ("unknown_friction_frame", Box::new(|p| p["friction_frame"] = json!("foot")), &["friction_frame", "foot"]),
        ("unknown_lift_off_force", Box::new(|p| p["lift_off_force"] = json!("small")), &["lift_off_force", "small"]),
        (
            "unknown_touchdown_frame",
            Box::new(|p| p["touchdown_velocity"]["frame"] = json!("foot")),
            &["touchdown_velocity.frame", "foot"],
        ),
        (
            "negative_cost_constant",
            Box::new(|p| p["cost_constant_per_domain"] = json!(-1.0)),
            &["cost_constant_per_domain", "joules"],
        ),
        (
            "huge_cost_constant",
            Box::new(|p| p["cost_constant_per_domain"] = json!(1e9)),
            &["cost_constant_per_domain", "1000"],
        ),
        ("negative_joule_loss", Box::new(|p| p["joule_loss"] = json!(-0.01)), &["joule_loss", "W/(N m)^2"]),
        ("huge_joule_loss", Box::new(|p| p["joule_loss"] = json!(1e3)), &["joule_loss", "from 0 to 10"]),
        ("text_joule_loss", Box::new(|p| p["joule_loss"] = json!("high")), &["joule_loss"]),
        (
            "relaxed_without_tolerance",
            Box::new(|p| p["relaxed_families"] = json!(["collocation"])),
            &["relaxed_families", "equality_tolerance"],
        ),
        (
            "unknown_relaxed_family",
            Box::new(|p| {
                p["equality_tolerance"] = json!(1e-3);
                p["relaxed_families"] = json!(["collocation", "holonomic"]);
            }),
            &["relaxed_families[1]", "holonomic", "stance foot acceleration"],
        ),
        (
            "twice_relaxed_family",
            Box::new(|p| {
                p["equality_tolerance"] = json!(1e-3);
                p["relaxed_families"] = json!(["dynamics", "dynamics"]);
            }),
            &["relaxed_families[1]", "twice"],
        ),
        (
            "window_unknown_domain",
            Box::new(|p| p["clearance_windows"] = json!([{"domains": "Q", "height": 0.03, "points": [4, 14]}])),
            &["clearance_windows[0].domains", "`Q`", "single_stance"],
        ),
        (
            "window_beyond_points",
            Box::new(|p| {
                p["clearance_windows"] = json!([{"domains": "single_stance", "height": 0.03, "points": [4, 24]}])
            }),
            &["clearance_windows[0].points", "0 to 20"],
        ),
        (
            "window_inverted",
            Box::new(|p| p["clearance_windows"] = json!([{"domains": "flight", "height": 0.03, "points": [8, 2]}])),
            &["clearance_windows[0].points", "first <= last"],
        ),
        (
            "window_at_lift_off",
            Box::new(|p| p["clearance_windows"] = json!([{"domains": "T", "height": 0.04, "points": [0, 8]}])),
            &["clearance_windows[0].points", "lift off"],
        ),
        (
            "window_at_touch_down",
            Box::new(|p| p["clearance_windows"] = json!([{"domains": "R", "height": 0.03, "points": [4, 20]}])),
            &["clearance_windows[0].points", "touch down"],
        ),
        (
            "window_negative_height",
            Box::new(|p| p["clearance_windows"] = json!([{"domains": "flight", "height": -0.01, "points": [2, 8]}])),
            &["clearance_windows[0].height"],
        ),
        (
            "window_unknown_field",
            Box::new(|p| p["clearance_windows"] = json!([{"domains": "flight", "height": 0.04, "nodes": [2, 8]}])),
            &["clearance_windows[0]", "nodes"],
        ),
        (
            "box_unknown_group",
            Box::new(|p| p["stance_foot_boxes"] = json!([{"group": "middle", "x": [0.0, 0.5]}])),
            &["stance_foot_boxes[0].group", "middle"],
        ),
        (
            "box_inverted",
            Box::new(|p| p["stance_foot_boxes"] = json!([{"group": "front", "x": [0.5, 0.0]}])),
            &["stance_foot_boxes[0].x"],
        ),
        (
            "box_twice",
            Box::new(|p| {
                p["stance_foot_boxes"] =
                    json!([{"group": "rear", "x": [-0.5, 0.0]}, {"group": "rear", "x": [-0.4, 0.0]}]);
            }),
            &["stance_foot_boxes[1].group", "rear"],
        ),
        ("string_impulse_bounds", Box::new(|p| p["impulse_bounds"] = json!("no")), &["impulse_bounds", "invalid type"]),
        (
            "unknown_calf_rule",
            Box::new(|p| p["bounds"]["stance_calf_in"] = json!("double_stance")),
            &["bounds.stance_calf_in", "double_stance"],
        ),
        (
            "negative_mean_height",
            Box::new(|p| p["initial_guess"]["heuristic"]["mean_height"] = json!(-0.2)),
            &["initial_guess.heuristic.mean_height"],
        ),
    ];
    for (name, edit, words) in cases {
        let file = problem_with(&format!("{name}.json"), edit);
        let mut expected = vec![file.as_str()];
        expected.extend(words.iter().copied());
        refused(&["solve", &file, "-o", &format!("{name}.solution.json")], &expected);
    }
    let whole = std::fs::read_to_string(repo("problems/bg_2ms.json")).unwrap();
    let truncated = write("truncated.json", &whole[..whole.len() / 2]);
    refused(&["solve", &truncated], &[&truncated, "malformed JSON"]);
    let empty = write("empty.json", "");
    refused(&["solve", &empty], &[&empty]);
    refused(&["solve", "no_such_problem.json"], &["no_such_problem.json", "cannot read"]);
    done();
}

/// The A1 URDF with one substitution (which must apply).
fn urdf_with(name: &str, from: &str, to: &str) -> String {
    let xml = std::fs::read_to_string(repo("models/a1.urdf")).unwrap();
    assert!(xml.contains(from), "{from}");
    write(name, &xml.replacen(from, to, 1))
}

#[test]
fn bad_urdfs_name_the_link_or_joint_and_the_field() {
    let trunk_mass = r#"<mass value="4.713"/>"#;
    let hip_axis = r#"<axis xyz="1 0 0"/>"#;
    let cases: &[(&str, &str, &str, &[&str])] = &[
        ("nan_mass", trunk_mass, r#"<mass value="nan"/>"#, &["link `trunk`", "inertial.mass.value", "finite"]),
        ("text_mass", trunk_mass, r#"<mass value="heavy"/>"#, &["link `trunk`", "not a number"]),
        ("no_mass", trunk_mass, r#"<mass/>"#, &["link `trunk`", "inertial.mass.value"]),
        ("negative_mass", trunk_mass, r#"<mass value="-4.7"/>"#, &["link `trunk`", "negative mass"]),
        ("huge_mass", trunk_mass, r#"<mass value="1e30"/>"#, &["link `trunk`", "1e30"]),
        ("not_definite", r#"ixx="0.01683993""#, r#"ixx="-0.01683993""#, &["link `trunk`", "negative"]),
        ("triangle", r#"ixx="0.01683993""#, r#"ixx="1.0""#, &["link `trunk`", "triangle inequality"]),
        ("zero_axis", hip_axis, r#"<axis xyz="0 0 0"/>"#, &["joint `FR_hip_joint`", "axis"]),
        ("short_axis", hip_axis, r#"<axis xyz="1 0"/>"#, &["joint `FR_hip_joint`", "axis.xyz", "3 numbers"]),
        (
            "nan_origin",
            r#"<origin xyz="0 -0.08505 0""#,
            r#"<origin xyz="nan -0.08505 0""#,
            &["joint `FR_thigh_joint`", "origin.xyz"],
        ),
        (
            "far_origin",
            r#"<origin xyz="0 -0.08505 0""#,
            r#"<origin xyz="1e9 -0.08505 0""#,
            &["joint `FR_thigh_joint`", "origin.xyz"],
        ),
        ("no_effort", r#" effort="20""#, "", &["joint `FR_hip_joint`", "effort"]),
        ("negative_velocity", r#"velocity="52.4""#, r#"velocity="-52.4""#, &["joint `FR_hip_joint`", "velocity"]),
        ("unnamed_link", r#"<link name="FR_hip">"#, "<link>", &["name"]),
        ("no_parent", r#"<parent link="FR_hip"/>"#, "", &["joint `FR_hip_fixed`", "parent"]),
        (
            "bad_type",
            r#"name="FR_hip_joint" type="revolute""#,
            r#"name="FR_hip_joint" type="planar""#,
            &["joint `FR_hip_joint`", "planar"],
        ),
    ];
    let state = write("state.json", &json!({"q": vec![0.0; 18], "v": vec![0.0; 18], "a": vec![0.0; 18]}).to_string());
    for (name, from, to, words) in cases {
        let urdf = urdf_with(&format!("{name}.urdf"), from, to);
        let mut expected = vec![urdf.as_str()];
        expected.extend(words.iter().copied());
        refused(&["model", &urdf, "--state", &state], &expected);
        // The same URDF behind a problem file: refused before any solve.
        let problem = problem_with(&format!("{name}_problem.json"), |p| p["model"] = json!(urdf));
        refused(&["solve", &problem, "-o", &format!("{name}.solution.json")], &expected);
    }
    let xml = std::fs::read_to_string(repo("models/a1.urdf")).unwrap();
    let truncated = write("truncated.urdf", &xml[..xml.len() / 2]);
    refused(&["model", &truncated, "--state", &state], &[&truncated, "truncated"]);
    done();
}

/// A real (unconverged, 3-iteration) PF solution file, written once.
fn pf_solution() -> Value {
    static SOLUTION: OnceLock<Value> = OnceLock::new();
    SOLUTION
        .get_or_init(|| {
            let out = scratch().join("pf_short.solution.json");
            let problem = repo("problems/pf_2ms.json");
            let args = ["solve", problem.to_str().unwrap(), "-o", out.to_str().unwrap(), "--ipopt", "max_iter=3"];
            let (code, stderr) = gaitopt(&[args[0], args[1], args[2], args[3], args[4], args[5], "--print-level", "0"]);
            assert_eq!(code, Some(2), "an unconverged solve exits 2: {stderr}");
            serde_json::from_str(&std::fs::read_to_string(out).unwrap()).unwrap()
        })
        .clone()
}

#[test]
fn bad_solution_files_are_refused_by_verify_and_warm_start() {
    let valid = pf_solution();
    let (code, stderr) = gaitopt(&["verify", scratch().join("pf_short.solution.json").to_str().unwrap()]);
    assert_eq!(code, Some(2), "an unconverged solution fails verification: {stderr}");
    let text = serde_json::to_string_pretty(&valid).unwrap();
    let bg = repo("problems/bg_2ms.json").display().to_string();
    let edited = |edit: &dyn Fn(&mut Value)| {
        let mut s = valid.clone();
        edit(&mut s);
        serde_json::to_string_pretty(&s).unwrap()
    };
    let cases: Vec<(&str, String, &[&str])> = vec![
        ("truncated", text[..text.len() / 3].to_string(), &["truncated"]),
        ("not_json", "solution".into(), &["malformed JSON"]),
        (
            "null_number",
            edited(&|s| s["domains"][0]["points"][1]["r"][2] = Value::Null),
            &["domains[0].points[1].r[2]", "null"],
        ),
        (
            "short_r",
            edited(&|s| drop(s["domains"][0]["points"][1]["r"].as_array_mut().unwrap().pop())),
            &["domains[0].points[1].r", "entries"],
        ),
        (
            "even_points",
            edited(&|s| drop(s["domains"][1]["points"].as_array_mut().unwrap().pop())),
            &["domains[1].points"],
        ),
        ("negative_duration", edited(&|s| s["domains"][0]["duration"] = json!(-0.1)), &["domains[0].duration"]),
        ("negative_speed", edited(&|s| s["speed"] = json!(-2.0)), &["speed"]),
        ("short_multipliers", edited(&|s| drop(s["raw"]["z_lower"].as_array_mut().unwrap().pop())), &["raw.z_lower"]),
        ("no_events", edited(&|s| s["events"] = json!([])), &["events"]),
        (
            "short_kept_multipliers",
            edited(&|s| {
                let raw = s["raw"].clone();
                let mut lambda = raw["lambda"].as_array().unwrap().clone();
                lambda.pop();
                s["raw"]["central"] = json!({"iteration": 1, "mu": 1e-3, "x": raw["x"], "z_lower": raw["z_lower"],
                                             "z_upper": raw["z_upper"], "lambda": lambda});
            }),
            &["raw.central.lambda", "entries"],
        ),
    ];
    let pf = repo("problems/pf_2ms.json").display().to_string();
    for (name, text, words) in cases {
        let file = write(&format!("{name}.solution.json"), &text);
        let mut expected = vec![file.as_str()];
        expected.extend(words.iter().copied());
        refused(&["verify", &file], &expected);
        refused(&["solve", &pf, "--warm-start", &file, "-o", "warm.solution.json"], &expected);
    }
    // Another gait's solution: verify checks it against the problem it names, a warm start
    // against the problem solved.
    let other_gait = write("other_gait.solution.json", &edited(&|s| s["problem"] = json!(bg)));
    refused(&["verify", &other_gait], &["domains", "the problem has 4"]);
    let pf_file = write("pf.solution.json", &text);
    refused(
        &["solve", &bg, "--warm-start", &pf_file, "-o", "warm.solution.json"],
        &[&pf_file, "gait `PF`", "gait `BG`"],
    );
    // Another node count is resampled, not refused; a broken one is.
    let fewer = write(
        "fewer_points.solution.json",
        &edited(&|s| {
            let points = s["domains"][1]["points"].as_array_mut().unwrap();
            points.truncate(points.len() - 2);
        }),
    );
    refused(&["verify", &fewer], &["domains[1].points"]);
    done();
}

#[test]
fn bad_command_line_values_are_refused_by_the_parser() {
    let pf = repo("problems/pf_2ms.json").display().to_string();
    for (args, words) in [
        (vec!["solve", &pf, "--time-limit", "nan"], &["--time-limit", "NaN"][..]),
        (vec!["solve", &pf, "--time-limit", "-1"], &["--time-limit", "-1"]),
        (vec!["solve", &pf, "--time-limit", "0"], &["--time-limit"]),
        (vec!["solve", &pf, "--time-limit", "1e12"], &["--time-limit"]),
        (vec!["solve", &pf, "--time-limit", "soon"], &["--time-limit", "soon"]),
        (vec!["solve", &pf, "--print-level", "99"], &["--print-level", "99"]),
        (vec!["solve", &pf, "--print-level", "-1"], &["--print-level"]),
        (vec!["solve", &pf, "--ipopt", "tol"], &["--ipopt", "NAME=VALUE"]),
        (vec!["solve", &pf, "--warm-start-from", "optimum"], &["--warm-start"]),
        (vec!["solve", &pf, "--warm-start", &pf, "--warm-start-from", "end"], &["--warm-start-from", "end"]),
        (vec!["solve", &pf, "--ipopt", "tol=-5"], &["tol"]),
        (vec!["solve", &pf, "-o", "/no/such/folder/x.json"], &["/no/such/folder/x.json", "cannot write"]),
        (vec!["solve", &pf, "-o", "/"], &["cannot write", "folder"]),
        (vec!["sweep", &pf, "--speeds", "0.5:5:1e-300"], &["--speeds", "limit"]),
        (vec!["sweep", &pf, "--speeds", "1,nan"], &["--speeds"]),
        (vec!["sweep", &pf, "--speeds", "-1,2"], &["--speeds", "positive"]),
        (vec!["sweep", &pf, "--speeds", "1:inf:1"], &["--speeds"]),
        (vec!["verify", "no_such.solution.json"], &["no_such.solution.json"]),
        (vec!["frobnicate"], &["frobnicate"]),
    ] {
        refused(&args, words);
    }
    let short =
        write("short_state.json", &json!({"q": vec![0.0; 3], "v": vec![0.0; 18], "a": vec![0.0; 18]}).to_string());
    refused(&["model", repo("models/a1.urdf").to_str().unwrap(), "--state", &short], &[&short, "`q`", "length"]);
    let (code, _) = gaitopt(&["--help"]);
    assert_eq!(code, Some(0));
    done();
}
