//! `gaitopt study` end to end on a small pronking problem (7 + 4 intervals) over three speeds:
//! a run killed with `kill -9` and resumed ends with the library of an uninterrupted run and
//! leaves finished files untouched; a changed study file is refused; two shards run as separate
//! processes merge into the whole grid; the library keeps the best start of each speed and loads
//! through `gaitopt::library`.

use std::collections::BTreeMap;
use std::os::unix::process::CommandExt;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::{Duration, Instant, SystemTime};

use gaitopt::library::GaitLibrary;
use gaitopt::solution::SolutionFile;
use gaitopt::study::table::split_line;
use gaitopt::transcription::bezier;

const EXE: &str = env!("CARGO_BIN_EXE_gaitopt");

/// A fresh, empty folder for test `name`.
fn fresh_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("gaitopt-study-{name}-{}", std::process::id()));
    std::fs::remove_dir_all(&dir).ok();
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The shipped PF problem, its model named by an absolute path (so that it can be written anywhere).
fn shipped_pf() -> serde_json::Value {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(root.join("problems/pf_2ms.json")).unwrap();
    let mut problem: serde_json::Value = serde_json::from_str(&text).unwrap();
    problem["model"] = root.join("models/a1.urdf").to_string_lossy().into_owned().into();
    problem
}

/// A fresh folder with a small PF problem and a study of it over 1.9-2.1 m/s.
fn setup(name: &str) -> PathBuf {
    let dir = fresh_dir(name);
    let mut problem = shipped_pf();
    problem["gait"]["domains"][0]["intervals"] = 7.into();
    problem["gait"]["domains"][1]["intervals"] = 4.into();
    std::fs::write(dir.join("pf_small.json"), serde_json::to_string_pretty(&problem).unwrap()).unwrap();
    write_study(&dir, "small study");
    dir
}

fn write_study(dir: &Path, description: &str) {
    let study = serde_json::json!({
        "description": description,
        "gaits": { "PF": "pf_small.json" },
        "speeds": { "from": 1.9, "to": 2.1, "step": 0.1 },
        "seed_speed": 2.0,
        "cold_starts": 2,
        "option_sets": { "shipped": {}, "tight": { "mu_oracle": "probing" } },
        "cold_option_sets": ["shipped", "tight"],
        "budget": { "warm": { "max_iterations": 150 }, "cold": { "max_iterations": 300 },
                    "hang_guard_seconds": 600 }
    });
    std::fs::write(dir.join("study.json"), serde_json::to_string_pretty(&study).unwrap()).unwrap();
}

fn study(dir: &Path, out: &str, extra: &[&str]) -> Output {
    Command::new(EXE)
        .arg("study")
        .arg(dir.join("study.json"))
        .arg("-o")
        .arg(dir.join(out))
        .args(["--jobs", "2"])
        .args(extra)
        .output()
        .unwrap()
}

fn check_ok(output: &Output) {
    assert!(
        output.status.success(),
        "status {:?}\nstdout:\n{}\nstderr:\n{}",
        output.status,
        String::from_utf8_lossy(&output.stdout),
        String::from_utf8_lossy(&output.stderr)
    );
}

/// `library.csv` without its wall-time column.
fn library_rows(dir: &Path) -> Vec<String> {
    rows_without(&dir.join("library.csv"), &["wall_s"]).iter().map(|fields| fields.join(",")).collect()
}

/// The lines of a CSV file of the study as fields, without the named columns.
fn rows_without(file: &Path, columns: &[&str]) -> Vec<Vec<String>> {
    let text = std::fs::read_to_string(file).unwrap();
    let header = split_line(text.lines().next().unwrap());
    let dropped: Vec<usize> = columns.iter().map(|c| header.iter().position(|h| h == c).unwrap()).collect();
    text.lines()
        .map(|l| split_line(l).into_iter().enumerate().filter(|(i, _)| !dropped.contains(i)).map(|(_, f)| f).collect())
        .collect()
}

fn records(dir: &Path) -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> =
        std::fs::read_dir(dir.join("PF")).map(|d| d.map(|e| e.unwrap().path()).collect()).unwrap_or_default();
    files.retain(|p| p.to_string_lossy().ends_with(".result.json"));
    files.sort();
    files
}

/// Content and modification time of each finished start's record and solution.
fn finished_files(dir: &Path) -> BTreeMap<PathBuf, (Vec<u8>, SystemTime)> {
    let mut files = BTreeMap::new();
    for record in records(dir) {
        let r: serde_json::Value = serde_json::from_slice(&std::fs::read(&record).unwrap()).unwrap();
        let mut paths = vec![record.clone()];
        if let Some(s) = r["solution"].as_str().filter(|s| !s.is_empty()) {
            paths.push(dir.join(s));
        }
        for p in paths {
            let meta = std::fs::metadata(&p).unwrap();
            files.insert(p.clone(), (std::fs::read(&p).unwrap(), meta.modified().unwrap()));
        }
    }
    files
}

#[test]
fn a_killed_study_resumes_to_the_same_library_without_touching_finished_files() {
    let dir = setup("resume");
    let whole = study(&dir, "whole", &[]);
    check_ok(&whole);
    let whole_rows = library_rows(&dir.join("whole"));
    assert_eq!(whole_rows.len(), 4, "{whole_rows:?}");

    // The same study, killed (the parent and its workers, kill -9) once a few starts are done.
    let out = dir.join("killed");
    let mut child = Command::new(EXE)
        .arg("study")
        .arg(dir.join("study.json"))
        .arg("-o")
        .arg(&out)
        .args(["--jobs", "2"])
        .stdout(std::process::Stdio::null())
        .process_group(0)
        .spawn()
        .unwrap();
    let clock = Instant::now();
    while records(&out).len() < 3 {
        assert!(clock.elapsed() < Duration::from_secs(300), "no progress");
        std::thread::sleep(Duration::from_millis(20));
    }
    // While it runs, a second study on the same directory is refused.
    let second = study(&dir, "killed", &[]);
    assert_eq!(second.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&second.stderr).contains("another gaitopt study"), "{second:?}");
    let killed = Command::new("kill").args(["-s", "KILL", "--", &format!("-{}", child.id())]).status().unwrap();
    assert!(killed.success());
    child.wait().unwrap();
    std::thread::sleep(Duration::from_millis(200));
    let before = finished_files(&out);
    let finished_before = records(&out).len();
    let total_starts = records(&dir.join("whole")).len();
    assert!(finished_before < total_starts, "killed too late to test anything");
    // Every file is whole: the JSON ones parse.
    for entry in std::fs::read_dir(out.join("PF")).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "json") {
            serde_json::from_slice::<serde_json::Value>(&std::fs::read(&path).unwrap())
                .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        }
    }

    let resumed = study(&dir, "killed", &[]);
    check_ok(&resumed);
    let stdout = String::from_utf8_lossy(&resumed.stdout);
    // (Of the starts that may still run: a pass-back start can turn out skipped.)
    assert!(stdout.starts_with(&format!("{finished_before} of ")), "{stdout}");
    for (path, (bytes, mtime)) in &before {
        let meta = std::fs::metadata(path).unwrap();
        assert_eq!(&std::fs::read(path).unwrap(), bytes, "{} changed", path.display());
        assert_eq!(meta.modified().unwrap(), *mtime, "{} was rewritten", path.display());
    }
    assert_eq!(library_rows(&out), whole_rows);
    let a = GaitLibrary::load(&dir.join("whole/library.json")).unwrap();
    let b = GaitLibrary::load(&out.join("library.json")).unwrap();
    assert_eq!(a, b);
    // A third run (its lock taken over from the killed one) has nothing left to do.
    let again = study(&dir, "killed", &[]);
    check_ok(&again);
    assert!(String::from_utf8_lossy(&again.stdout)
        .contains(&format!("{total_starts} of {total_starts} starts finished before")));

    // A changed study file is refused, naming the directory and the way out.
    write_study(&dir, "small study, changed");
    let refused = study(&dir, "whole", &[]);
    assert_eq!(refused.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&refused.stderr);
    assert!(
        stderr.contains("different study file") && stderr.contains("--restart") && stderr.contains("whole"),
        "{stderr}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn two_shards_merge_into_the_whole_grid_and_the_library_keeps_each_speeds_best_start() {
    let dir = setup("shards");
    let spawn = |k: &str| {
        Command::new(EXE)
            .arg("study")
            .arg(dir.join("study.json"))
            .arg("-o")
            .arg(dir.join(format!("shard{}", &k[..1])))
            .args(["--jobs", "1", "--shard", k])
            .stdout(std::process::Stdio::piped())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap()
    };
    let (a, b) = (spawn("1/2"), spawn("2/2"));
    check_ok(&a.wait_with_output().unwrap());
    check_ok(&b.wait_with_output().unwrap());
    // Shard 1 holds 1.9 m/s, shard 2 holds 2.0 and 2.1 m/s, each continued from its own seed.
    assert_eq!(library_rows(&dir.join("shard1")).len(), 2);
    assert_eq!(library_rows(&dir.join("shard2")).len(), 3);
    let wrong = study(&dir, "shard1", &["--shard", "2/2"]);
    assert_eq!(wrong.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&wrong.stderr).contains("shard 1/2"));

    let merged = dir.join("merged");
    let output = Command::new(EXE)
        .arg("study")
        .arg(dir.join("study.json"))
        .arg("-o")
        .arg(&merged)
        .arg("--merge")
        .arg(dir.join("shard1"))
        .arg(dir.join("shard2"))
        .output()
        .unwrap();
    check_ok(&output);
    let rows = library_rows(&merged);
    assert_eq!(rows.len(), 4, "{rows:?}");
    assert!(rows[1..].iter().all(|r| r.starts_with("PF,") && r.contains(",true,")), "{rows:?}");

    // Every usable start's COT from starts.csv; the kept one is the least of them.
    let starts = std::fs::read_to_string(merged.join("starts.csv")).unwrap();
    let mut best: BTreeMap<String, f64> = BTreeMap::new();
    let mut count: BTreeMap<String, usize> = BTreeMap::new();
    for line in starts.lines().skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        assert_eq!(f[1], "nominal", "{line}");
        *count.entry(f[2].to_string()).or_default() += 1;
        if f[6] == "true" && f[7] == "true" {
            let c: f64 = f[9].parse().unwrap();
            let e = best.entry(f[2].to_string()).or_insert(c);
            *e = e.min(c);
        }
    }
    // 1.9 m/s is a segment of its own (two cold starts); 2.0 and 2.1 also start from each other.
    assert_eq!(count["1.90"], 2, "{count:?}");
    assert!(count["2.00"] == 3 && count["2.10"] == 3, "{count:?}");
    let library = GaitLibrary::load(&merged.join("library.json")).unwrap();
    let pf = library.gait("PF").unwrap();
    assert_eq!(pf.points.len(), 3);
    assert_eq!(pf.feasible_range, Some([1.9, 2.1]));
    assert_eq!(pf.joints.len(), 12);
    for point in &pf.points {
        let kept = best[&format!("{:.2}", point.speed)];
        assert!((point.cost_of_transport - kept).abs() < 1e-6, "{} vs {kept}", point.cost_of_transport);
        // The kept solution verifies on its own, and the library's matrices are its polynomials.
        let path = merged.join(&point.solution);
        let verify = Command::new(EXE).arg("verify").arg(&path).output().unwrap();
        check_ok(&verify);
        let solution = SolutionFile::load(&path).unwrap();
        assert_eq!(solution.summary.cost_of_transport, point.cost_of_transport);
        let stride: f64 = point.domains.iter().map(|d| d.duration).sum();
        assert!((stride - point.stride_time).abs() < 1e-12);
        for (d, domain) in point.domains.iter().zip(&solution.domains) {
            assert_eq!(d.bezier.len(), 12);
            for (j, name) in pf.joints.iter().enumerate() {
                assert_eq!(d.bezier[j].len(), 6);
                if name.contains("hip") {
                    assert!(d.bezier[j].iter().all(|c| *c == 0.0), "{name} is held at 0");
                    continue;
                }
                // FR/FL thigh follow front_thigh, RR/RL calf rear_calf, ...
                let group = if name.starts_with('F') { "front" } else { "rear" };
                let kind = if name.contains("thigh") { "thigh" } else { "calf" };
                let coord = solution.coordinates.iter().position(|c| *c == format!("{group}_{kind}")).unwrap();
                for p in &domain.points {
                    let b = bezier::evaluate(&d.bezier[j], p.s)[0];
                    let r = p.r[coord];
                    assert!((b - r).abs() < 0.05, "{name} at s = {}: Bezier {b} vs solution {r}", p.s);
                }
            }
        }
    }
    // A controller evaluates the merged library between its speeds (tests/gait_library.rs checks
    // the references themselves).
    assert_eq!(pf.groups, ["front", "rear"]);
    let evaluator = library.evaluator("PF", "nominal").unwrap();
    let mut reference = evaluator.reference();
    evaluator.evaluate(2.04, 0.05, &mut reference).unwrap();
    assert!(reference.positions.iter().chain(&reference.torques).all(|v| v.is_finite()));
    assert!(evaluator.evaluate(2.2, 0.05, &mut reference).is_err());
    std::fs::remove_dir_all(&dir).ok();
}

/// A start whose solve converges but fails verification is solved again on a finer grid: PF at
/// 0.1 m/s on the shipped 10 intervals per domain lets its stance feet drift past `verify`'s
/// tolerances after the impact (the worker's `REFINEMENT` says by how much); on twice as many
/// intervals it passes, and that solution, with its own problem file beside it, is the start's.
#[test]
fn a_converged_start_that_fails_verification_is_solved_again_on_a_finer_grid() {
    let dir = fresh_dir("refine");
    let problem = shipped_pf();
    std::fs::write(dir.join("pf.json"), serde_json::to_string_pretty(&problem).unwrap()).unwrap();
    let spec = serde_json::json!({
        "description": "PF at 0.1 m/s, one cold start",
        "gaits": { "PF": "pf.json" },
        "speeds": { "from": 0.1, "to": 0.1, "step": 0.1 },
        "seed_speed": 0.1,
        "cold_starts": 1,
        "option_sets": { "shipped": {} },
        "cold_option_sets": ["shipped"],
        "budget": { "warm": { "max_iterations": 150 }, "cold": { "max_iterations": 300 },
                    "hang_guard_seconds": 600 }
    });
    std::fs::write(dir.join("study.json"), serde_json::to_string_pretty(&spec).unwrap()).unwrap();
    let run = study(&dir, "out", &[]);
    check_ok(&run);
    let out = dir.join("out");
    let record: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("PF/0.10.cold0.result.json")).unwrap()).unwrap();
    let status = record["status"].as_str().unwrap();
    assert!(status.contains("verification failed (stance foot"), "{status}");
    assert!(status.ends_with("2x intervals: passed"), "{status}");
    assert_eq!(record["verified"], true);
    // The record accounts for both solves' time, and the KKT solver's work in it.
    let time = &record["time"];
    assert_eq!(time["solves"], 2, "{time}");
    let kkt = &time["kkt"];
    let accepted = kkt["factorizations"].as_u64().unwrap() - kkt["wrong_inertia"].as_u64().unwrap();
    assert!(accepted > record["iterations"].as_u64().unwrap(), "{record}");
    let in_kkt = kkt["factor_seconds"].as_f64().unwrap() + kkt["solve_seconds"].as_f64().unwrap();
    assert!(0.0 < in_kkt && in_kkt < time["ipopt_s"].as_f64().unwrap(), "{time}");
    let parts =
        time["setup_s"].as_f64().unwrap() + time["ipopt_s"].as_f64().unwrap() + time["evaluation_s"].as_f64().unwrap();
    assert!(parts < record["wall_s"].as_f64().unwrap(), "{record}");
    let printed = String::from_utf8_lossy(&run.stdout);
    assert!(printed.contains("their 2 solves:") && printed.contains("KKT factorisations"), "{printed}");
    let refined: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("PF/0.10.cold0.refined.problem.json")).unwrap())
            .unwrap();
    for (fine, coarse) in
        refined["gait"]["domains"].as_array().unwrap().iter().zip(problem["gait"]["domains"].as_array().unwrap())
    {
        assert_eq!(fine["intervals"].as_u64().unwrap(), 2 * coarse["intervals"].as_u64().unwrap());
    }
    let kept = out.join("PF/0.10.solution.json");
    let solution = SolutionFile::load(&kept).unwrap();
    assert_eq!(solution.problem, Path::new("0.10.cold0.refined.problem.json"));
    assert_eq!(solution.domains[0].points.len(), 2 * 20 + 1);
    let verify = Command::new(EXE).arg("verify").arg(&kept).output().unwrap();
    check_ok(&verify);
    let library = std::fs::read_to_string(out.join("library.csv")).unwrap();
    let row = library.lines().nth(1).unwrap();
    assert!(row.starts_with("PF,nominal,0.10,true,") && row.ends_with(",20/20"), "{library}");

    // With `refine_unverified` false the start stays on the problem's grid, unverified.
    let mut coarse_only = spec.clone();
    coarse_only["refine_unverified"] = false.into();
    std::fs::write(dir.join("study.json"), serde_json::to_string_pretty(&coarse_only).unwrap()).unwrap();
    // (no usable start at the seed speed: the study says so with exit status 2)
    assert_eq!(study(&dir, "coarse", &[]).status.code(), Some(2));
    let record: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("coarse/PF/0.10.cold0.result.json")).unwrap()).unwrap();
    assert_eq!(record["converged"], true);
    assert_eq!(record["verified"], false);
    assert_eq!(record["time"]["solves"], 1, "{record}");
    assert!(!record["status"].as_str().unwrap().contains("intervals"), "{}", record["status"]);
    assert!(!dir.join("coarse/PF/0.10.cold0.refined.problem.json").exists());
    std::fs::remove_dir_all(&dir).ok();
}

/// A study's design variants: the small PF at 2 m/s on the nominal robot and on one whose trunk
/// centre of mass sits 100 mm forward. Each variant has its own folder and rows; the variant's
/// problem files carry its model change, so its solutions verify against the changed model (and
/// not against the nominal one); the report's reader keeps the nominal rows only.
#[test]
fn a_study_runs_every_gait_on_its_variants_in_folders_and_rows_of_their_own() {
    let dir = setup("variants");
    let spec = serde_json::json!({
        "description": "small PF on two variants",
        "gaits": { "PF": "pf_small.json" },
        "variants": { "nominal": [], "f10": [{ "link": "trunk", "com_shift": [0.1, 0.0, 0.0] }] },
        "speeds": { "from": 2.0, "to": 2.0, "step": 0.1 },
        "seed_speed": 2.0,
        "cold_starts": 1,
        "option_sets": { "shipped": {} },
        "budget": { "warm": { "max_iterations": 150 }, "cold": { "max_iterations": 300 },
                    "hang_guard_seconds": 600 }
    });
    std::fs::write(dir.join("study.json"), serde_json::to_string_pretty(&spec).unwrap()).unwrap();
    check_ok(&study(&dir, "out", &[]));
    let out = dir.join("out");
    let problem: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("PF.f10/2.00.problem.json")).unwrap()).unwrap();
    assert_eq!(problem["model_changes"], spec["variants"]["f10"]);
    let nominal_problem = std::fs::read_to_string(out.join("PF/2.00.problem.json")).unwrap();
    assert!(!nominal_problem.contains("model_changes"));

    let rows = library_rows(&out);
    assert_eq!(rows[0].split(',').take(3).collect::<Vec<_>>(), ["gait", "variant", "speed"]);
    assert!(rows[1].starts_with("PF,nominal,2.00,true,") && rows[2].starts_with("PF,f10,2.00,true,"), "{rows:?}");
    let starts = std::fs::read_to_string(out.join("starts.csv")).unwrap();
    assert!(starts.contains("\nPF,nominal,2.00,cold0,") && starts.contains("\nPF,f10,2.00,cold0,"), "{starts}");

    let library = GaitLibrary::load(&out.join("library.json")).unwrap();
    let (nominal, f10) = (library.gait("PF").unwrap(), library.entry("PF", "f10").unwrap());
    assert_eq!((nominal.variant.as_str(), f10.variant.as_str()), ("nominal", "f10"));
    let (c0, c1) = (nominal.points[0].cost_of_transport, f10.points[0].cost_of_transport);
    assert!((c0 - c1).abs() > 1e-4, "the shifted trunk changes the optimum: {c0} vs {c1}");

    // The variant's solution passes `verify` (its problem carries the change) ...
    let kept = out.join("PF.f10/2.00.solution.json");
    check_ok(&Command::new(EXE).arg("verify").arg(&kept).output().unwrap());
    // ... and fails against the nominal robot's problem: its dynamics are not the nominal ones.
    let solution = SolutionFile::load(&kept).unwrap();
    let nominal_problem = gaitopt::problem::Problem::load(&out.join("PF/2.00.problem.json")).unwrap();
    let report =
        gaitopt::verify::verify_against(&solution, &nominal_problem, &gaitopt::verify::Tolerances::default()).unwrap();
    assert!(!report.passed, "{report}");

    // The report reads one design at a time and counts the others.
    let dirs = std::slice::from_ref(&out);
    let table = gaitopt::report::library::LibraryTable::load(dirs, "nominal").unwrap();
    assert_eq!(table.rows.len(), 1);
    assert_eq!(table.rows[0].variant, "nominal");
    assert!((table.rows[0].cost_of_transport - c0).abs() < 1e-6);
    assert_eq!(table.other_variants.get("f10"), Some(&1));
    let study = gaitopt::report::StudyResults::load(dirs).unwrap();
    assert_eq!(study.designs(), ["nominal", "f10"]);
    let f10 = study.design("f10");
    assert_eq!((f10.library.rows.len(), f10.library.rows[0].variant.as_str()), (1, "f10"));
    assert!((f10.library.rows[0].cost_of_transport - c0).abs() > 1e-6, "the f10 robot's own optimum");
    std::fs::remove_dir_all(&dir).ok();
}

/// Budgets are iterations, so a slow machine finds what a fast one does: the same small study,
/// once with every worker sleeping 10 ms at each Ipopt iteration, gives the same tables apart
/// from their timing columns.
#[test]
fn a_slowed_down_study_gives_the_same_library() {
    let dir = setup("slowed");
    check_ok(&study(&dir, "fast", &[]));
    let slow = Command::new(EXE)
        .arg("study")
        .arg(dir.join("study.json"))
        .arg("-o")
        .arg(dir.join("slow"))
        .args(["--jobs", "2"])
        .env(gaitopt::study::worker::SLOW_ITERATIONS_VARIABLE, "10")
        .output()
        .unwrap();
    check_ok(&slow);
    let (fast, slow) = (dir.join("fast"), dir.join("slow"));
    assert_eq!(library_rows(&slow), library_rows(&fast));
    let timing = ["wall_s", "cpu_s"];
    assert_eq!(rows_without(&slow.join("starts.csv"), &timing), rows_without(&fast.join("starts.csv"), &timing));
    // It was slowed: every start of the slow run took at least 10 ms per iteration (nine tenths
    // of it, for the clock's grain). A lower bound that load on the machine cannot break, whereas
    // the fast run, on a quiet machine, takes a few ms per iteration.
    let column = |file: &Path, name: &str| -> Vec<f64> {
        let text = std::fs::read_to_string(file).unwrap();
        let i = split_line(text.lines().next().unwrap()).iter().position(|h| h == name).unwrap();
        text.lines().skip(1).map(|l| split_line(l)[i].parse().unwrap()).collect()
    };
    let iterations = column(&slow.join("starts.csv"), "iterations");
    let walls = column(&slow.join("starts.csv"), "wall_s");
    for (it, wall) in iterations.iter().zip(&walls) {
        assert!(*wall >= 0.009 * it, "a slowed start took {wall} s over {it} iterations");
    }
    // And no start met the hang guard.
    let starts = std::fs::read_to_string(slow.join("starts.csv")).unwrap();
    assert!(starts.lines().skip(1).all(|l| l.ends_with(",false")), "{starts}");
    std::fs::remove_dir_all(&dir).ok();
}

/// A start that the hang guard stops (every iteration slowed by 50 ms against a guard of 0.5 s)
/// is reported as such: `hang_guard` in `starts.csv`, a status that begins with `HANG GUARD`.
#[test]
fn a_start_the_hang_guard_stops_is_marked_so() {
    let dir = setup("hang");
    let spec = serde_json::json!({
        "description": "one start against a short hang guard",
        "gaits": { "PF": "pf_small.json" },
        "speeds": { "from": 2.0, "to": 2.0, "step": 0.1 },
        "seed_speed": 2.0,
        "cold_starts": 1,
        "option_sets": { "shipped": {} },
        "budget": { "warm": { "max_iterations": 150 }, "cold": { "max_iterations": 300 },
                    "hang_guard_seconds": 0.5 }
    });
    std::fs::write(dir.join("study.json"), serde_json::to_string_pretty(&spec).unwrap()).unwrap();
    let output = Command::new(EXE)
        .arg("study")
        .arg(dir.join("study.json"))
        .arg("-o")
        .arg(dir.join("out"))
        .env(gaitopt::study::worker::SLOW_ITERATIONS_VARIABLE, "50")
        .output()
        .unwrap();
    // No usable start at the seed speed: exit status 2.
    assert_eq!(output.status.code(), Some(2), "{output:?}");
    let starts = rows_without(&dir.join("out/starts.csv"), &[]);
    let column = |name: &str| starts[0].iter().position(|h| h == name).unwrap();
    let start = &starts[1];
    assert_eq!(start[column("hang_guard")], "true", "{start:?}");
    assert_eq!(start[column("converged")], "false", "{start:?}");
    let status = &start[column("status")];
    assert!(status.starts_with("HANG GUARD") && status.contains("time limit of 0.5 s"), "{status}");
    std::fs::remove_dir_all(&dir).ok();
}
