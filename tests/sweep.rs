//! A speed sweep: each speed converges, a neighbouring speed warm-starts from the previous
//! solution (a value, nothing written) in fewer iterations, and the table lists every row.

use std::path::Path;

use gaitopt::problem::Problem;
use gaitopt::sweep::{sweep, to_csv};

#[test]
fn a_pronking_sweep_warm_starts_its_neighbours() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("problems/pf_2ms.json");
    let problem = Problem::load(&path).unwrap();
    let mut seen = 0;
    let rows = sweep(&problem, &[2.0, 2.05], |_| {
        seen += 1;
        true
    })
    .unwrap();
    assert_eq!(seen, 2);
    assert!(rows.iter().all(|r| r.converged), "{rows:?}");
    assert!(!rows[0].warm_started && rows[1].warm_started, "{rows:?}");
    assert!(rows[1].iterations < rows[0].iterations, "{rows:?}");
    for r in &rows {
        assert_eq!(r.solution.speed, r.speed);
        assert!(r.solution.summary.max_violation < 1e-6);
    }
    let csv = to_csv(&rows);
    assert_eq!(csv.lines().count(), 3, "{csv}");
    assert!(csv.lines().nth(2).unwrap().starts_with("2.05,true,true,"), "{csv}");
}

#[test]
fn a_sweep_stops_when_its_report_says_so() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("problems/pf_2ms.json");
    let problem = Problem::load(&path).unwrap();
    let rows = sweep(&problem, &[2.0, 2.05], |_| false).unwrap();
    assert_eq!(rows.len(), 1, "{rows:?}");
    assert_eq!(rows[0].speed, 2.0);
}

/// `gaitopt sweep` writes beside each solution the problem at its speed, which the solution
/// names: `gaitopt verify` checks it against the problem it solves (not the file's 2 m/s).
#[cfg(feature = "cli")]
#[test]
fn the_command_writes_each_speeds_problem_for_verify() {
    use std::process::Command;
    let exe = env!("CARGO_BIN_EXE_gaitopt");
    let dir = std::env::temp_dir().join(format!("gaitopt-sweep-cli-{}", std::process::id()));
    let problem = Path::new(env!("CARGO_MANIFEST_DIR")).join("problems/pf_2ms.json");
    let sweep =
        Command::new(exe).arg("sweep").arg(&problem).args(["--speeds", "2.05", "-o"]).arg(&dir).output().unwrap();
    assert!(sweep.status.success(), "{}", String::from_utf8_lossy(&sweep.stderr));
    let written = Problem::load(&dir.join("pf_2ms_2.05ms.problem.json")).unwrap();
    assert_eq!(written.file().speed, 2.05);
    let solution = dir.join("pf_2ms_2.05ms.solution.json");
    let verify = Command::new(exe).arg("verify").arg(&solution).output().unwrap();
    assert!(verify.status.success(), "{}", String::from_utf8_lossy(&verify.stdout));
    std::fs::remove_dir_all(&dir).ok();
}
