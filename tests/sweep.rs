//! A speed sweep: each speed converges, a neighbouring speed warm-starts from the previous
//! solution in fewer iterations, and the table lists every row.

use std::path::Path;

use gaitopt::problem::Problem;
use gaitopt::solution::SolutionFile;
use gaitopt::sweep::{sweep, to_csv};

#[test]
fn a_pronking_sweep_warm_starts_its_neighbours() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("problems/pf_2ms.json");
    let problem = Problem::load(&path).unwrap();
    let dir = std::env::temp_dir().join(format!("gaitopt-sweep-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut seen = 0;
    let rows = sweep(&problem, &[2.0, 2.05], &dir, |_| seen += 1).unwrap();
    assert_eq!(seen, 2);
    assert!(rows.iter().all(|r| r.converged), "{rows:?}");
    assert!(!rows[0].warm_started && rows[1].warm_started, "{rows:?}");
    assert!(rows[1].iterations < rows[0].iterations, "{rows:?}");
    for r in &rows {
        let solution = SolutionFile::load(&r.solution).unwrap();
        assert_eq!(solution.speed, r.speed);
        assert!(solution.summary.max_violation < 1e-6);
    }
    let csv = to_csv(&rows);
    assert_eq!(csv.lines().count(), 3, "{csv}");
    assert!(csv.lines().nth(2).unwrap().starts_with("2.05,true,true,"), "{csv}");
    std::fs::remove_dir_all(&dir).ok();
}
