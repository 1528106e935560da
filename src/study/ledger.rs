//! The study directory: what is finished, and the tables and library made from it.
//!
//! Layout (`DIR`):
//! - `study.json`: the study file as run (verbatim); `run.json`: its fingerprint (hashes of the
//!   study and problem files, the shard), written last when a directory is started, so that a
//!   changed study is refused instead of mixed;
//! - `<gait>/model.urdf` and `<gait>/<speed>.problem.json`: a copy of the gait's model and the
//!   problem at each speed (the solutions' `problem`, carrying the variant's `model_changes`), so
//!   the directory can move; a gait on a design variant other than `nominal` has the folder
//!   `<gait>.<variant>` instead of `<gait>` (the same layout inside);
//! - `<gait>/<speed>.<start>.solution.json`: each start's solution, then
//!   `<gait>/<speed>.<start>.result.json`: its record, the ledger entry that marks it finished;
//! - `<gait>/<speed>.solution.json`: the kept (best) start's solution (a hard link);
//! - a copy of the study's `reference_library` (the authors' CSV), under its file name;
//! - `starts.csv`, `library.csv`, `library.json`: made from the records.
//!
//! Every file is written atomically (a temporary file in the same folder, flushed to disk, then
//! renamed over the target), so a file exists whole or not at all, whatever stops the study.

use std::collections::{BTreeMap, HashMap};
use std::io::Write;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::plan::{best, fnv1a, Outcome, Plan, Shard, StartId, StartKind};
use super::spec::{folder_name, speed_label, Study, StudyError, NOMINAL};
use super::table::LibraryRow;
use crate::kkt::KktStatistics;
use crate::library::{GaitEntry, GaitLibrary, Lifter};
use crate::problem::{InitialGuessSpec, ModelSource};
use crate::solution::{SolutionFile, Summary};

/// The copy of a gait's model in its folder.
const MODEL_FILE: &str = "model.urdf";

/// The record of one finished start (one row of `starts.csv`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StartRecord {
    /// Gait name (as the study names it).
    pub gait: String,
    /// The design variant it ran on (`nominal` in records of earlier versions).
    #[serde(default = "nominal")]
    pub variant: String,
    /// Speed, m/s.
    pub speed: f64,
    /// Start name: `cold<k>`, `from_below`, `from_above`.
    pub start: String,
    /// The option set it ran with.
    pub option_set: String,
    /// What it started from (a guess, or the neighbour's solution file).
    pub from: String,
    /// Ipopt's status, or why the start did not run to the end.
    pub status: String,
    /// Ipopt converged.
    pub converged: bool,
    /// The solution passed `verify`.
    pub verified: bool,
    /// Ipopt iterations.
    pub iterations: usize,
    /// Cost of transport (absent when no solution came out).
    pub cost_of_transport: Option<f64>,
    /// Stride time, s.
    pub stride_time: Option<f64>,
    /// Mean duty factor over the contact groups.
    pub duty_factor: Option<f64>,
    /// Wall time of the start, s.
    pub wall_s: f64,
    /// CPU time of its process (user and system), s: the machine's load does not inflate it.
    #[serde(default)]
    pub cpu_s: f64,
    /// Its solution file relative to the directory (empty when none was written).
    pub solution: String,
    /// Collocation intervals of each domain of that solution: the problem file's, or twice as
    /// many when the start was refined (empty when no solution was written).
    #[serde(default)]
    pub intervals: Vec<usize>,
    /// The wall-clock hang guard (`budget.hang_guard_seconds`) stopped it, not its iteration
    /// budget: the one outcome of a study that depends on the machine.
    #[serde(default)]
    pub hang_guard: bool,
    /// Where its solves' time went, summed over them (absent when none ran, and in records of
    /// earlier versions).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub time: Option<SolveTime>,
}

/// Where the time of one or more solves went (their summaries' seconds and KKT statistics).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SolveTime {
    /// Solves counted.
    pub solves: usize,
    /// Building the problems and their start points, s.
    pub setup_s: f64,
    /// Inside Ipopt, s (the KKT solver's time included).
    pub ipopt_s: f64,
    /// Our evaluations of values and derivatives, s.
    pub evaluation_s: f64,
    /// gaitopt's KKT solver, for the solves that used it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub kkt: Option<KktStatistics>,
}

impl SolveTime {
    /// Adds one solve's summary.
    pub fn add_solve(&mut self, summary: &Summary) {
        self.add(&SolveTime {
            solves: 1,
            setup_s: summary.setup_seconds,
            ipopt_s: summary.ipopt_seconds,
            evaluation_s: summary.evaluation_seconds,
            kkt: summary.kkt,
        });
    }

    /// Adds another account to this one.
    pub fn add(&mut self, other: &SolveTime) {
        self.solves += other.solves;
        self.setup_s += other.setup_s;
        self.ipopt_s += other.ipopt_s;
        self.evaluation_s += other.evaluation_s;
        if let Some(kkt) = &other.kkt {
            self.kkt.get_or_insert_with(KktStatistics::default).add(kkt);
        }
    }
}

fn nominal() -> String {
    NOMINAL.to_string()
}

impl StartRecord {
    /// Converged and verified: a candidate for the library.
    pub fn usable(&self) -> bool {
        self.converged && self.verified && self.cost_of_transport.is_some()
    }

    /// What the plan needs of it.
    pub fn outcome(&self) -> Outcome {
        Outcome {
            usable: self.usable(),
            cost_of_transport: self.cost_of_transport.unwrap_or(f64::INFINITY),
            solution: self.solution.clone(),
        }
    }
}

/// Where the files of a start and a speed are, relative to the directory (`gait` is the gait's
/// folder, [`crate::study::spec::StudyGait::folder`]).
pub struct Names;

impl Names {
    /// `<gait>/<speed>.problem.json`.
    pub fn problem(gait: &str, speed: f64) -> String {
        format!("{gait}/{}.problem.json", speed_label(speed))
    }
    /// `<gait>/<speed>.solution.json`, the kept solution.
    pub fn kept(gait: &str, speed: f64) -> String {
        format!("{gait}/{}.solution.json", speed_label(speed))
    }
    /// `<gait>/<speed>.<start>.solution.json`.
    pub fn start_solution(gait: &str, speed: f64, kind: StartKind) -> String {
        format!("{gait}/{}.{}.solution.json", speed_label(speed), kind.name())
    }
    /// `<gait>/<speed>.<start>.refined.problem.json`: the problem on the finer grid of a start
    /// whose first solve converged but failed verification.
    pub fn refined_problem(gait: &str, speed: f64, kind: StartKind) -> String {
        format!("{gait}/{}.{}.refined.problem.json", speed_label(speed), kind.name())
    }
    /// `<gait>/<speed>.<start>.result.json`.
    pub fn record(gait: &str, speed: f64, kind: StartKind) -> String {
        format!("{gait}/{}.{}.result.json", speed_label(speed), kind.name())
    }
}

fn io_error(file: &Path, e: impl std::fmt::Display) -> StudyError {
    StudyError::Io { file: file.to_path_buf(), reason: e.to_string() }
}

/// [`crate::solution::write_atomically`] with the study's error, naming the file.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), StudyError> {
    crate::solution::write_atomically(path, bytes).map_err(|e| io_error(path, format!("cannot write: {e}")))
}

/// Points `link` at the same file as `target` atomically (a hard link renamed into place; a copy
/// where the file system has no hard links).
fn link_atomic(target: &Path, link: &Path) -> Result<(), StudyError> {
    let temp = link.with_extension(format!("{}.tmp", std::process::id()));
    std::fs::remove_file(&temp).ok();
    if std::fs::hard_link(target, &temp).is_err() {
        let bytes = std::fs::read(target).map_err(|e| io_error(target, format!("cannot read: {e}")))?;
        return write_atomic(link, &bytes);
    }
    let renamed = std::fs::rename(&temp, link).map_err(|e| io_error(link, format!("cannot write: {e}")));
    // Renaming a link onto another link of the same file does nothing: drop the temporary one.
    std::fs::remove_file(&temp).ok();
    renamed
}

/// The fingerprint of a study run, `DIR/run.json`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Fingerprint {
    /// The study file as given when the directory was started.
    pub study_file: PathBuf,
    /// FNV-1a hash of the study file's text.
    pub study_hash: String,
    /// FNV-1a hash of each gait's problem file text.
    pub problem_hashes: BTreeMap<String, String>,
    /// The shard (`K/N`), or `merged`.
    pub shard: String,
}

impl Fingerprint {
    /// The fingerprint of `study` run as `shard`.
    pub fn of(study: &Study, shard: &str) -> Fingerprint {
        let hash = |text: &str| format!("{:016x}", fnv1a(text.as_bytes()));
        Fingerprint {
            study_file: std::path::absolute(&study.path).unwrap_or_else(|_| study.path.clone()),
            study_hash: hash(&study.text),
            problem_hashes: study.gaits.iter().map(|g| (g.gait.clone(), hash(&g.text))).collect(),
            shard: shard.into(),
        }
    }

    /// Why a directory with fingerprint `self` cannot go on as `other`, if it cannot.
    fn conflict(&self, other: &Fingerprint) -> Option<String> {
        if self.study_hash != other.study_hash {
            return Some(format!(
                "was started with a different study file (study.json there differs from {})",
                other.study_file.display()
            ));
        }
        if let Some((gait, _)) = other.problem_hashes.iter().find(|(g, h)| self.problem_hashes.get(*g) != Some(h)) {
            return Some(format!("was started with a different problem file for gait {gait}"));
        }
        if self.shard != other.shard {
            return Some(format!("was started as shard {}, not {}", self.shard, other.shard));
        }
        None
    }
}

/// Opens (or starts) the study directory `dir` for `study` run as `shard`: refuses a directory of
/// another study, shard or version of a problem file unless `restart`, which removes the earlier
/// run's files first. Writes each planned speed's problem file where missing.
pub fn open(dir: &Path, study: &Study, shard: &str, plan: &Plan, restart: bool) -> Result<(), StudyError> {
    let refused = |reason: String| StudyError::Refused { dir: dir.to_path_buf(), reason };
    let run_file = dir.join("run.json");
    let mine = Fingerprint::of(study, shard);
    if run_file.exists() {
        let text = std::fs::read_to_string(&run_file).map_err(|e| io_error(&run_file, e))?;
        let theirs: Fingerprint =
            serde_json::from_str(&text).map_err(|e| io_error(&run_file, format!("not a study fingerprint: {e}")))?;
        match theirs.conflict(&mine) {
            Some(_) if restart => remove_run(dir, study)?,
            Some(reason) => {
                return Err(refused(format!(
                    "{reason}; use --restart to discard it and start over, or another -o directory"
                )))
            }
            None => {}
        }
    } else if dir.read_dir().is_ok_and(|mut entries| entries.any(|e| e.is_ok_and(|e| e.file_name() != "lock"))) {
        return Err(refused("is not empty and holds no study (no run.json): choose another -o directory".into()));
    }
    if !run_file.exists() {
        std::fs::create_dir_all(dir).map_err(|e| io_error(dir, format!("cannot create: {e}")))?;
        write_atomic(&dir.join("study.json"), study.text.as_bytes())?;
        let json = serde_json::to_string_pretty(&mine).expect("a fingerprint serializes");
        write_atomic(&run_file, json.as_bytes())?;
    }
    // Each gait folder holds a copy of its model, so that its problem files (and the solutions
    // that name them) stay usable wherever the directory is moved.
    for gait in &study.gaits {
        std::fs::create_dir_all(dir.join(&gait.folder)).map_err(|e| io_error(dir, e))?;
        let model = dir.join(&gait.folder).join(MODEL_FILE);
        if !model.exists() {
            let text = match &gait.problem.file().model {
                ModelSource::File(path) => std::fs::read_to_string(path).map_err(|e| io_error(path, e))?,
                ModelSource::Urdf { urdf } => urdf.clone(),
                ModelSource::Parsed(_) => {
                    return Err(io_error(gait.problem.path(), "a parsed model has no URDF to copy into a study"))
                }
            };
            write_atomic(&model, text.as_bytes())?;
        }
    }
    // The authors' library the study names goes along too, so a report finds it from anywhere.
    if let Some(reference) = &study.file.reference_library {
        let source = study.path.parent().unwrap_or(Path::new(".")).join(reference);
        let name = reference.file_name().unwrap_or(reference.as_os_str());
        let copy = dir.join(name);
        if !copy.exists() {
            let bytes = std::fs::read(&source).map_err(|e| {
                io_error(&study.path, format!("field `reference_library`: cannot read {}: {e}", source.display()))
            })?;
            write_atomic(&copy, &bytes)?;
        }
    }
    let speeds: std::collections::BTreeSet<(usize, usize)> =
        plan.starts.iter().map(|(id, _)| (id.gait, id.speed)).collect();
    for (g, i) in speeds {
        let gait = &study.gaits[g];
        let path = dir.join(Names::problem(&gait.folder, study.speeds[i]));
        if !path.exists() {
            let mut file = gait.problem.file().clone();
            file.speed = study.speeds[i];
            file.model = ModelSource::File(PathBuf::from(MODEL_FILE));
            if let InitialGuessSpec::WarmStart { solution } = &mut file.initial_guess {
                *solution = std::path::absolute(&*solution).unwrap_or(solution.clone());
            }
            let json = file.to_json(&path).map_err(|e| io_error(&path, e))?;
            write_atomic(&path, json.as_bytes())?;
        }
    }
    Ok(())
}

/// The lock of a study directory (`DIR/lock`, holding the process id): while it is held, a
/// second `gaitopt study` on the same directory is refused. A lock whose process is gone (killed)
/// is taken over. Dropping it removes the file.
pub struct Lock {
    path: PathBuf,
}

impl Lock {
    /// Takes the lock of `dir`.
    pub fn take(dir: &Path) -> Result<Lock, StudyError> {
        let path = dir.join("lock");
        let alive = |pid: &str| {
            std::fs::read(format!("/proc/{}/cmdline", pid.trim()))
                .is_ok_and(|cmd| String::from_utf8_lossy(&cmd).contains("gaitopt"))
        };
        for _ in 0..2 {
            match std::fs::OpenOptions::new().write(true).create_new(true).open(&path) {
                Ok(mut file) => {
                    write!(file, "{}", std::process::id()).map_err(|e| io_error(&path, e))?;
                    return Ok(Lock { path });
                }
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {
                    let pid = std::fs::read_to_string(&path).unwrap_or_default();
                    if alive(&pid) && pid.trim() != std::process::id().to_string() {
                        return Err(StudyError::Refused {
                            dir: dir.to_path_buf(),
                            reason: format!("another gaitopt study (process {}) is running in it", pid.trim()),
                        });
                    }
                    std::fs::remove_file(&path).map_err(|e| io_error(&path, e))?;
                }
                Err(e) => return Err(io_error(&path, e)),
            }
        }
        Err(io_error(&path, "cannot take the lock"))
    }
}

impl Drop for Lock {
    fn drop(&mut self) {
        std::fs::remove_file(&self.path).ok();
    }
}

/// Removes what a study run wrote into `dir` (its tables, fingerprint and gait folders).
fn remove_run(dir: &Path, study: &Study) -> Result<(), StudyError> {
    let mut gaits: Vec<String> = study.gaits.iter().map(|g| g.folder.clone()).collect();
    if let Ok(text) = std::fs::read_to_string(dir.join("study.json")) {
        // The earlier run's folders: of its runs, or (a study file this version refuses, e.g. one
        // of an earlier version without a hang guard) of its gaits on the nominal robot.
        if let Ok(old) = serde_json::from_str::<super::spec::StudyFile>(&text) {
            if let Ok(runs) = old.runs() {
                gaits.extend(runs.iter().map(|(g, v)| folder_name(g, v)));
            }
        } else if let Ok(serde_json::Value::Object(old)) = serde_json::from_str(&text) {
            if let Some(serde_json::Value::Object(names)) = old.get("gaits") {
                gaits.extend(names.keys().cloned());
            }
        }
    }
    for gait in gaits {
        let folder = dir.join(gait);
        if folder.is_dir() {
            std::fs::remove_dir_all(&folder).map_err(|e| io_error(&folder, format!("cannot remove: {e}")))?;
        }
    }
    for file in ["run.json", "study.json", "starts.csv", "library.csv", "library.json"] {
        std::fs::remove_file(dir.join(file)).ok();
    }
    Ok(())
}

/// Reads the records of the planned starts that are finished.
pub fn read_records(dir: &Path, study: &Study, plan: &Plan) -> Result<HashMap<StartId, StartRecord>, StudyError> {
    let mut done = HashMap::new();
    for &(id, _) in &plan.starts {
        let path = dir.join(Names::record(&study.gaits[id.gait].folder, study.speeds[id.speed], id.kind));
        if let Some(record) = read_record(&path)? {
            done.insert(id, record);
        }
    }
    Ok(done)
}

/// One record, `None` when the start is not finished.
pub fn read_record(path: &Path) -> Result<Option<StartRecord>, StudyError> {
    match std::fs::read_to_string(path) {
        Ok(text) => {
            serde_json::from_str(&text).map(Some).map_err(|e| io_error(path, format!("not a start record: {e}")))
        }
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(None),
        Err(e) => Err(io_error(path, e)),
    }
}

/// Writes a record (the ledger entry that marks its start finished).
pub fn write_record(path: &Path, record: &StartRecord) -> Result<(), StudyError> {
    write_atomic(path, serde_json::to_string_pretty(record).expect("a record serializes").as_bytes())
}

/// One row of `library.csv`: the kept start of a gait at a speed.
#[derive(Clone, Debug)]
pub struct SpeedResult {
    /// Index of the gait.
    pub gait: usize,
    /// Index of the speed.
    pub speed: usize,
    /// The kept start's record, if any start was usable.
    pub best: Option<StartRecord>,
    /// Starts made.
    pub starts: usize,
    /// Their summed wall time, s.
    pub wall_s: f64,
}

/// The kept start of every gait and speed that has records, in study and grid order.
pub fn results(done: &HashMap<StartId, StartRecord>) -> Vec<SpeedResult> {
    let mut by_speed: BTreeMap<(usize, usize), Vec<(StartId, &StartRecord)>> = BTreeMap::new();
    for (id, r) in done {
        by_speed.entry((id.gait, id.speed)).or_default().push((*id, r));
    }
    by_speed
        .into_iter()
        .map(|((gait, speed), starts)| {
            let outcomes: Vec<(StartId, Outcome)> = starts.iter().map(|(id, r)| (*id, r.outcome())).collect();
            let kept = best(outcomes.iter().map(|(id, o)| (*id, o))).map(|(id, _)| id);
            SpeedResult {
                gait,
                speed,
                best: kept.and_then(|id| starts.iter().find(|(i, _)| *i == id)).map(|(_, r)| (*r).clone()),
                starts: starts.len(),
                wall_s: starts.iter().map(|(_, r)| r.wall_s).sum(),
            }
        })
        .collect()
}

/// The speeds (indices) of the run of usable speeds of `gait` that holds the seed (or, in a
/// shard without it, the speed of the results nearest the seed).
pub fn feasible_range(results: &[SpeedResult], gait: usize, seed: usize) -> Option<(usize, usize)> {
    let usable = |i: usize| results.iter().any(|r| r.gait == gait && r.speed == i && r.best.is_some());
    let seed = results.iter().filter(|r| r.gait == gait).map(|r| r.speed).min_by_key(|i| i.abs_diff(seed))?;
    if !usable(seed) {
        return None;
    }
    let (mut lo, mut hi) = (seed, seed);
    while lo > 0 && usable(lo - 1) {
        lo -= 1;
    }
    while usable(hi + 1) {
        hi += 1;
    }
    Some((lo, hi))
}

/// Points `<gait>/<speed>.solution.json` at the kept start's solution of `result`.
pub fn keep(dir: &Path, study: &Study, result: &SpeedResult) -> Result<(), StudyError> {
    let Some(best) = &result.best else { return Ok(()) };
    let kept = dir.join(Names::kept(&study.gaits[result.gait].folder, study.speeds[result.speed]));
    link_atomic(&dir.join(&best.solution), &kept)
}

fn csv_number(v: Option<f64>) -> String {
    v.map(|x| format!("{x:.6}")).unwrap_or_default()
}

/// Intervals per domain as `10/10/10/10`.
fn intervals_label(intervals: &[usize]) -> String {
    intervals.iter().map(|n| n.to_string()).collect::<Vec<_>>().join("/")
}

/// Writes `starts.csv` and `library.csv`.
pub fn write_tables(dir: &Path, study: &Study, done: &HashMap<StartId, StartRecord>) -> Result<(), StudyError> {
    let mut ids: Vec<&StartId> = done.keys().collect();
    ids.sort();
    let mut starts = String::from(
        "gait,variant,speed,start,option_set,status,converged,verified,iterations,cost_of_transport,wall_s,from,cpu_s,intervals,hang_guard\n",
    );
    for id in ids {
        let r = &done[id];
        starts.push_str(&format!(
            "{},{},{:.2},{},{},\"{}\",{},{},{},{},{:.3},\"{}\",{:.3},{},{}\n",
            r.gait,
            r.variant,
            r.speed,
            r.start,
            r.option_set,
            r.status.replace('"', "'"),
            r.converged,
            r.verified,
            r.iterations,
            csv_number(r.cost_of_transport),
            r.wall_s,
            r.from.replace('"', "'"),
            r.cpu_s,
            intervals_label(&r.intervals),
            r.hang_guard,
        ));
    }
    write_atomic(&dir.join("starts.csv"), starts.as_bytes())?;
    let results = results(done);
    let mut library = LibraryRow::header();
    for r in &results {
        let range = feasible_range(&results, r.gait, study.gaits[r.gait].seed);
        let gait = &study.gaits[r.gait];
        let speed = study.speeds[r.speed];
        let b = r.best.as_ref();
        let row = LibraryRow {
            gait: gait.gait.clone(),
            variant: gait.variant.clone(),
            speed,
            converged: b.is_some(),
            cost_of_transport: b.and_then(|b| b.cost_of_transport),
            stride_time: b.and_then(|b| b.stride_time),
            duty_factor: b.and_then(|b| b.duty_factor),
            iterations: b.map(|b| b.iterations),
            starts: Some(r.starts),
            best_start: b.map(|b| b.start.clone()),
            wall_s: Some(r.wall_s),
            solution: b.map(|_| Names::kept(&gait.folder, speed)),
            in_feasible_range: Some(range.is_some_and(|(lo, hi)| (lo..=hi).contains(&r.speed))),
            intervals: b.map(|b| b.intervals.clone()).unwrap_or_default(),
        };
        library.push_str(&row.to_line());
    }
    write_atomic(&dir.join("library.csv"), library.as_bytes())
}

/// Writes `library.json` from the kept solutions.
pub fn write_library(dir: &Path, study: &Study, done: &HashMap<StartId, StartRecord>) -> Result<(), StudyError> {
    let results = results(done);
    let mut library = GaitLibrary { description: study.file.description.clone(), gaits: Vec::new() };
    for (g, gait) in study.gaits.iter().enumerate() {
        let lifter = Lifter::new(&gait.problem)
            .map_err(|reason| io_error(gait.problem.path(), format!("cannot build the library: {reason}")))?;
        let mut entry = GaitEntry {
            gait: gait.gait.clone(),
            variant: gait.variant.clone(),
            joints: lifter.joints().to_vec(),
            groups: lifter.groups(),
            feasible_range: feasible_range(&results, g, gait.seed).map(|(lo, hi)| [study.speeds[lo], study.speeds[hi]]),
            points: Vec::new(),
        };
        for r in results.iter().filter(|r| r.gait == g && r.best.is_some()) {
            let name = Names::kept(&gait.folder, study.speeds[r.speed]);
            let path = dir.join(&name);
            let solution = SolutionFile::load(&path).map_err(|e| io_error(&path, e))?;
            entry.points.push(lifter.point(&solution, &name).map_err(|reason| io_error(&path, reason))?);
        }
        if !entry.points.is_empty() {
            library.gaits.push(entry);
        }
    }
    write_atomic(&dir.join("library.json"), library.to_json().as_bytes())
}

/// Reads the finished records of every study directory in `dirs` (each a shard or a whole run
/// of `study`) and writes their union into `out` as one study directory: the files are linked
/// (or copied), the tables and the library made anew.
pub fn merge(study: &Study, dirs: &[PathBuf], out: &Path) -> Result<HashMap<StartId, StartRecord>, StudyError> {
    let whole = Plan::new(super::plan::segments(study, Shard::WHOLE), study.cold_starts(), study.file.give_up_after);
    let all_kinds: Vec<StartKind> =
        (0..study.file.cold_starts).map(StartKind::Cold).chain([StartKind::FromBelow, StartKind::FromAbove]).collect();
    let mine = Fingerprint::of(study, "merged");
    let mut done = HashMap::new();
    for dir in dirs {
        let run_file = dir.join("run.json");
        let text = std::fs::read_to_string(&run_file)
            .map_err(|e| io_error(&run_file, format!("not a study directory: {e}")))?;
        let theirs: Fingerprint =
            serde_json::from_str(&text).map_err(|e| io_error(&run_file, format!("not a study fingerprint: {e}")))?;
        let theirs_as_merge = Fingerprint { shard: "merged".into(), ..theirs };
        if let Some(reason) = theirs_as_merge.conflict(&mine) {
            return Err(StudyError::Refused { dir: dir.clone(), reason: format!("{reason}: cannot merge it") });
        }
        for (g, gait) in study.gaits.iter().enumerate() {
            for (i, &speed) in study.speeds.iter().enumerate() {
                for &kind in &all_kinds {
                    if let Some(record) = read_record(&dir.join(Names::record(&gait.folder, speed, kind)))? {
                        done.insert((StartId { gait: g, speed: i, kind }, dir.clone()), record);
                    }
                }
            }
        }
    }
    open(out, study, "merged", &whole, false)?;
    let mut merged = HashMap::new();
    for ((id, dir), record) in done {
        let (gait, speed) = (&study.gaits[id.gait].folder, study.speeds[id.speed]);
        if !record.solution.is_empty() {
            let target = out.join(&record.solution);
            if std::fs::canonicalize(dir.join(&record.solution)).ok() != std::fs::canonicalize(&target).ok() {
                link_atomic(&dir.join(&record.solution), &target)?;
            }
        }
        write_record(&out.join(Names::record(gait, speed, id.kind)), &record)?;
        merged.insert(id, record);
    }
    for r in results(&merged) {
        keep(out, study, &r)?;
    }
    write_tables(out, study, &merged)?;
    write_library(out, study, &merged)?;
    Ok(merged)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn records_of_earlier_versions_read_as_the_nominal_robot_without_the_hang_guard() {
        // A record as gaitopt wrote it before design variants and the hang guard.
        let old = r#"{"gait": "PF", "speed": 2.0, "start": "cold0", "option_set": "shipped",
            "from": "guess 0", "status": "optimal solution found (Ipopt status 0)", "converged": true,
            "verified": true, "iterations": 41, "cost_of_transport": 0.34, "stride_time": 0.3,
            "duty_factor": 0.4, "wall_s": 1.0, "cpu_s": 0.9, "solution": "PF/2.00.cold0.solution.json",
            "intervals": [10, 10]}"#;
        let record: StartRecord = serde_json::from_str(old).unwrap();
        assert_eq!(record.variant, NOMINAL);
        assert!(!record.hang_guard && record.usable());
    }
}
