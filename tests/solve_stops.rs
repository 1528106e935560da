//! Solves that stop before Ipopt finishes: the cancellation flag (what Ctrl-C sets), the time
//! limit, and a start point whose values overflow. Each returns the iterate, marked not
//! converged with its reason, and a saved file keeps the mark. The binary's Ctrl-C is checked on
//! a real process: the iterate is written marked interrupted, exit status 130.

use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

use gaitopt::problem::Problem;
use gaitopt::solution::{SolutionFile, Stop};
use gaitopt::solve::{self, SolveOptions};

fn problem(name: &str) -> Problem {
    Problem::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("problems").join(name)).unwrap()
}

fn quiet() -> SolveOptions {
    SolveOptions { ipopt_overrides: vec![("print_level".into(), 0.into())], ..SolveOptions::default() }
}

/// A fresh folder under the system's temporary folder.
fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("gaitopt-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn the_cancellation_flag_stops_the_solve_at_the_next_iteration_and_marks_it_interrupted() {
    let problem = problem("pf_2ms.json");
    let cancel = Arc::new(AtomicBool::new(false));
    let options = SolveOptions { cancel: Some(Arc::clone(&cancel)), ..quiet() };
    let mut seen = Vec::new();
    let solution = solve::solve(&problem, &options, |info| {
        seen.push(info.iteration);
        if info.iteration == 3 {
            cancel.store(true, Ordering::SeqCst);
        }
        true
    })
    .unwrap();
    assert_eq!(solution.stopped, Some(Stop::Interrupted));
    assert!(!solution.converged);
    assert!(solution.status.starts_with("interrupted at iteration 4"), "{}", solution.status);
    assert_eq!(seen, vec![0, 1, 2, 3], "the callback saw no iteration after the flag");
    assert_eq!(solution.summary.iterations, 4);
    // The iterate is the one Ipopt stopped at, not the start point.
    let start = solve::prepare(&problem, &quiet()).unwrap().start;
    assert_eq!(solution.raw.x.len(), start.len());
    assert!(solution.raw.x.iter().zip(&start).any(|(a, b)| a != b));
    let dir = scratch("interrupted");
    let path = dir.join("pf.solution.json");
    solution.save(&path).unwrap();
    let back = SolutionFile::load(&path).unwrap();
    assert_eq!(back.stopped, Some(Stop::Interrupted));
    assert!(!back.converged);
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn the_time_limit_stops_the_solve_and_marks_it() {
    let problem = problem("pf_2ms.json");
    let started = Instant::now();
    let options = SolveOptions { time_limit: Some(1e-3), ..quiet() };
    let solution = solve::solve(&problem, &options, |_| true).unwrap();
    assert!(started.elapsed() < Duration::from_secs(5));
    assert_eq!(solution.stopped, Some(Stop::TimeLimit));
    assert!(!solution.converged);
    assert!(solution.status.starts_with("time limit of 0.001 s reached"), "{}", solution.status);
    assert!(solution.summary.iterations <= 2, "{} iterations", solution.summary.iterations);
    // An unconverged solve without a stop is not marked.
    let capped = SolveOptions {
        ipopt_overrides: vec![("print_level".into(), 0.into()), ("max_iter".into(), 2.into())],
        ..quiet()
    };
    let solution = solve::solve(&problem, &capped, |_| true).unwrap();
    assert_eq!(solution.stopped, None);
    assert!(!solution.converged && solution.status.contains("maximum number of iterations"), "{}", solution.status);
}

#[test]
fn bad_time_limits_are_refused() {
    let problem = problem("pf_2ms.json");
    for bad in [0.0, -1.0, f64::NAN, f64::INFINITY, 1e9] {
        let options = SolveOptions { time_limit: Some(bad), ..quiet() };
        let err = solve::solve(&problem, &options, |_| true).unwrap_err().to_string();
        assert!(err.contains("time limit"), "{bad}: {err}");
    }
}

#[test]
fn a_start_point_that_overflows_stops_with_ipopts_status_and_returns_the_iterate() {
    let problem = problem("pf_2ms.json");
    let setup = Instant::now();
    let mut transcription = solve::prepare(&problem, &quiet()).unwrap();
    for (i, x) in transcription.start.iter_mut().enumerate() {
        if i % 7 == 3 {
            *x *= 1e200;
        }
    }
    let n = transcription.start.len();
    let solution = solve::solve_prepared(&problem, &quiet(), transcription, setup, |_| true).unwrap();
    assert!(!solution.converged);
    assert!(solution.status.contains("invalid number"), "{}", solution.status);
    assert_eq!(solution.stopped, None);
    // The iterate Ipopt stopped at (its start, moved into the bounds) comes back whole.
    assert_eq!(solution.raw.x.len(), n);
    assert!(solution.raw.x.iter().any(|v| v.abs() > 1e190));
}

/// The binary under Ctrl-C: a solve that cannot converge (tol 1e-30) gets SIGINT once Ipopt's
/// table shows iterations; it writes the iterate marked interrupted and exits with 130.
#[test]
fn ctrl_c_writes_the_iterate_marked_interrupted_and_exits_130() {
    let dir = scratch("ctrl-c");
    let output = dir.join("bg.solution.json");
    let problem = Path::new(env!("CARGO_MANIFEST_DIR")).join("problems/bg_2ms.json");
    let mut child = Command::new(env!("CARGO_BIN_EXE_gaitopt"))
        .arg("solve")
        .arg(&problem)
        .arg("-o")
        .arg(&output)
        .args(["--ipopt", "tol=1e-30", "--ipopt", "print_level=5", "--time-limit", "60"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let started = Instant::now();
    let stdout = child.stdout.take().unwrap();
    let mut lines = BufReader::new(stdout).lines();
    // Ipopt's iteration table: rows start with the iteration number.
    let iterating = lines.by_ref().map_while(Result::ok).any(|line| line.trim_start().starts_with("3 "));
    assert!(iterating, "Ipopt printed no iteration 3");
    let status = Command::new("kill").args(["-INT", &child.id().to_string()]).status().unwrap();
    assert!(status.success());
    for _ in lines.by_ref() {}
    let exit = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&exit.stderr);
    assert_eq!(exit.status.code(), Some(130), "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert!(started.elapsed() < Duration::from_secs(30));
    let solution = SolutionFile::load(&output).unwrap();
    assert_eq!(solution.stopped, Some(Stop::Interrupted));
    assert!(!solution.converged && solution.status.starts_with("interrupted"), "{}", solution.status);
    std::fs::remove_dir_all(dir).unwrap();
}
