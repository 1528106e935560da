//! The paper's study: every gait of a study file over a grid of speeds, each speed's optimum
//! sought from several starts, in parallel child processes, resumable after any interruption.
//!
//! - [`spec`]: the study file and its speed grid;
//! - [`plan`]: which starts, from what, in which order (continuation outward from the seed speed
//!   and back, cold starts, shards);
//! - [`ledger`]: the study directory, what is finished, the tables and the library, atomic files;
//! - [`table`]: the row of `library.csv` (written here, read by the report) and a CSV reader;
//! - [`worker`]: the child processes, one per start.
//!
//! A start is one `solve::solve` and one `verify::verify_against`; the study never reaches into
//! the transcription. This module runs the schedule: it keeps up to `jobs` children busy with the
//! ready starts of highest priority, records each as it lands, and keeps the best start of each
//! speed.

pub mod ledger;
pub mod plan;
pub mod spec;
pub mod table;
pub mod worker;

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::time::Duration;

pub use ledger::{SolveTime, StartRecord};
pub use plan::{Shard, StartId, StartKind};
pub use spec::{speed_label, Study, StudyError, StudyFile};

use ledger::Names;
use plan::{Plan, Readiness};
use worker::{Job, Running};

/// How often the scheduler looks for finished workers: short next to a start (0.1-3 s), so that
/// a core seldom waits for the next one.
const POLL_INTERVAL: Duration = Duration::from_millis(5);

/// How to run a study.
#[derive(Clone, Debug)]
pub struct RunOptions {
    /// Child processes at a time.
    pub jobs: usize,
    /// The part of the study to run.
    pub shard: Shard,
    /// Discard a directory of another study (or shard) instead of refusing it.
    pub restart: bool,
    /// The `gaitopt` executable that runs the workers.
    pub exe: PathBuf,
}

/// Where a study stands, for progress displays.
#[derive(Clone, Debug, Default)]
pub struct Progress {
    /// Per gait of the study.
    pub gaits: Vec<GaitProgress>,
    /// Starts finished (including those of earlier runs).
    pub finished: usize,
    /// Starts that will run in all (skipped ones not counted).
    pub total: usize,
    /// Starts finished by earlier runs of this directory.
    pub resumed: usize,
    /// Children running.
    pub running: usize,
}

/// Where one gait (on one variant) stands.
#[derive(Clone, Debug, Default)]
pub struct GaitProgress {
    /// Its folder name: the gait's, `<gait>.<variant>` on a variant other than `nominal`.
    pub name: String,
    /// Speeds of this run.
    pub speeds: usize,
    /// Speeds whose starts are all finished or skipped.
    pub settled: usize,
    /// Lowest usable cost of transport so far, and its speed.
    pub best: Option<(f64, f64)>,
    /// Speed of the last finished start.
    pub last_speed: Option<f64>,
}

/// What a study run reports as it goes.
pub enum Event<'a> {
    /// The run starts; `progress.resumed` starts were finished before.
    Begin(&'a Progress),
    /// A start finished.
    Finished(&'a StartRecord, &'a Progress),
}

/// The job of a ready start, on one thread or on as many as a solve uses.
fn job(study: &Study, dir: &Path, id: StartId, source: Option<&str>, single_threaded: bool) -> (Job, f64) {
    let gait = &study.gaits[id.gait];
    let speed = study.speeds[id.speed];
    let (option_set, budget, guess, from) = match id.kind {
        StartKind::Cold(k) => {
            let sets = &study.cold_option_sets;
            let g = k;
            // The gait's name, not the variant's: every variant starts from the same guesses.
            let guess = plan::varied_guess(&gait.gait, &speed_label(speed), g, gait.problem.gait().domains.len());
            let from = match &guess {
                None => "guess 0 (the problem file's)".to_string(),
                Some(v) => format!(
                    "guess {g}: durations x{:?}, mean height {:.3} m, swing {:.3} m",
                    v.duration_scale.iter().map(|s| (s * 100.0).round() / 100.0).collect::<Vec<_>>(),
                    v.mean_height,
                    v.swing_height
                ),
            };
            (sets[k % sets.len()].clone(), study.file.budget.cold, guess, from)
        }
        StartKind::FromBelow | StartKind::FromAbove => {
            (study.warm_option_set.clone(), study.file.budget.warm, None, source.unwrap_or_default().to_string())
        }
    };
    let mut ipopt: Vec<(String, serde_json::Value)> =
        study.file.option_sets[&option_set].iter().map(|(k, v)| (k.clone(), v.clone())).collect();
    ipopt.push(("print_level".into(), 0.into()));
    ipopt.push(("max_iter".into(), budget.max_iterations.into()));
    let template = StartRecord {
        gait: gait.gait.clone(),
        variant: gait.variant.clone(),
        speed,
        start: id.kind.name(),
        option_set,
        from,
        status: String::new(),
        converged: false,
        verified: false,
        iterations: 0,
        cost_of_transport: None,
        stride_time: None,
        duty_factor: None,
        wall_s: 0.0,
        cpu_s: 0.0,
        solution: Names::start_solution(&gait.folder, speed, id.kind),
        intervals: Vec::new(),
        hang_guard: false,
        time: None,
    };
    let job = Job {
        problem: dir.join(Names::problem(&gait.folder, speed)),
        guess,
        warm_start: source.map(|s| dir.join(s)),
        ipopt,
        time_limit: study.file.budget.hang_guard_seconds,
        solution: dir.join(&template.solution),
        refined_problem: study
            .file
            .refine_unverified
            .then(|| dir.join(Names::refined_problem(&gait.folder, speed, id.kind))),
        record: dir.join(Names::record(&gait.folder, speed, id.kind)),
        single_threaded,
        template,
    };
    (job, 2.0 * study.file.budget.hang_guard_seconds + 60.0)
}

/// The progress numbers of a plan given the finished starts.
fn progress(
    study: &Study,
    plan: &Plan,
    done: &HashMap<StartId, StartRecord>,
    readiness: &HashMap<StartId, Readiness>,
) -> Progress {
    let mut gaits: Vec<GaitProgress> =
        study.gaits.iter().map(|g| GaitProgress { name: g.folder.clone(), ..GaitProgress::default() }).collect();
    let mut open_speeds = std::collections::HashSet::new();
    let mut speeds = std::collections::HashSet::new();
    for (id, _) in &plan.starts {
        speeds.insert((id.gait, id.speed));
        if !matches!(readiness[id], Readiness::Done | Readiness::Skipped) {
            open_speeds.insert((id.gait, id.speed));
        }
    }
    for &(g, i) in &speeds {
        gaits[g].speeds += 1;
        if !open_speeds.contains(&(g, i)) {
            gaits[g].settled += 1;
        }
    }
    for (id, r) in done {
        if let (true, Some(c)) = (r.usable(), r.cost_of_transport) {
            let best = &mut gaits[id.gait].best;
            if best.is_none_or(|(b, _)| c < b) {
                *best = Some((c, r.speed));
            }
        }
    }
    Progress {
        gaits,
        finished: done.len(),
        total: plan.starts.iter().filter(|(id, _)| readiness[id] != Readiness::Skipped).count(),
        resumed: 0,
        running: 0,
    }
}

/// Runs (or resumes) `study` into `dir`; returns every finished start's record.
pub fn run(
    study: &Study,
    dir: &Path,
    options: &RunOptions,
    observe: &mut dyn FnMut(Event),
) -> Result<HashMap<StartId, StartRecord>, StudyError> {
    let plan = Plan::new(plan::segments(study, options.shard), study.cold_starts(), study.file.give_up_after);
    std::fs::create_dir_all(dir)
        .map_err(|e| StudyError::Io { file: dir.to_path_buf(), reason: format!("cannot create: {e}") })?;
    let _lock = ledger::Lock::take(dir)?;
    ledger::open(dir, study, &options.shard.to_string(), &plan, options.restart)?;
    let mut done = ledger::read_records(dir, study, &plan)?;
    let log = dir.join("workers.log");
    let order: HashMap<StartId, (usize, usize)> =
        plan.starts.iter().enumerate().map(|(n, (id, level))| (*id, (*level, n))).collect();
    let mut running: Vec<(StartId, Running)> = Vec::new();
    let mut readiness = plan.readiness(&outcomes(&done));
    let mut state = progress(study, &plan, &done, &readiness);
    state.resumed = done.len();
    let resumed = state.resumed;
    observe(Event::Begin(&state));
    let mut gaits_last: Vec<Option<f64>> = vec![None; study.gaits.len()];
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    loop {
        let mut ready: Vec<(StartId, Option<String>)> = readiness
            .iter()
            .filter(|(id, _)| !running.iter().any(|(r, _)| r == *id))
            .filter_map(|(id, r)| match r {
                Readiness::Ready(source) => Some((*id, source.clone())),
                _ => None,
            })
            .collect();
        // Highest priority first; ties in plan order.
        ready.sort_by_key(|(id, _)| (std::cmp::Reverse(order[id].0), order[id].1));
        let starting: Vec<_> = ready.into_iter().take(options.jobs.saturating_sub(running.len())).collect();
        // Workers that fill the cores between them run on one thread each (the second thread of a
        // factorisation would only take a core from another worker); one alone uses two.
        let single_threaded = running.len() + starting.len() >= cores;
        for (id, source) in starting {
            let (job, deadline) = job(study, dir, id, source.as_deref(), single_threaded);
            running.push((id, worker::spawn(&options.exe, job, deadline, &log)?));
        }
        if running.is_empty() {
            break;
        }
        std::thread::sleep(POLL_INTERVAL);
        let mut k = 0;
        while k < running.len() {
            match running[k].1.poll()? {
                None => k += 1,
                Some(record) => {
                    let (id, _) = running.swap_remove(k);
                    gaits_last[id.gait] = Some(record.speed);
                    done.insert(id, record);
                    if let Some(result) =
                        ledger::results(&done).into_iter().find(|r| r.gait == id.gait && r.speed == id.speed)
                    {
                        ledger::keep(dir, study, &result)?;
                    }
                    ledger::write_tables(dir, study, &done)?;
                    readiness = plan.readiness(&outcomes(&done));
                    state = progress(study, &plan, &done, &readiness);
                    state.resumed = resumed;
                    state.running = running.len();
                    for (g, last) in gaits_last.iter().enumerate() {
                        state.gaits[g].last_speed = *last;
                    }
                    observe(Event::Finished(&done[&id], &state));
                }
            }
        }
    }
    for result in ledger::results(&done) {
        ledger::keep(dir, study, &result)?;
    }
    ledger::write_tables(dir, study, &done)?;
    ledger::write_library(dir, study, &done)?;
    Ok(done)
}

fn outcomes(done: &HashMap<StartId, StartRecord>) -> HashMap<StartId, plan::Outcome> {
    done.iter().map(|(id, r)| (*id, r.outcome())).collect()
}

/// The headline numbers of one gait (on one variant) of a study.
#[derive(Clone, Debug, PartialEq)]
pub struct GaitSummary {
    /// Its folder name: the gait's, `<gait>.<variant>` on a variant other than `nominal`.
    pub gait: String,
    /// The connected run of speeds with a usable start around the seed, m/s.
    pub feasible_range: Option<[f64; 2]>,
    /// The lowest cost of transport and its speed (m/s).
    pub min_cost_of_transport: Option<(f64, f64)>,
}

/// Where the finished starts' time went.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TimeSpent {
    /// The starts' summed wall time, s.
    pub wall_s: f64,
    /// How many of the starts carry an account of their solves (records of earlier versions do not).
    pub accounted: usize,
    /// Those accounts, summed.
    pub solves: SolveTime,
}

/// Sums the finished starts' wall time and the accounts of their solves.
pub fn time_spent(done: &HashMap<StartId, StartRecord>) -> TimeSpent {
    let mut spent = TimeSpent { wall_s: done.values().map(|r| r.wall_s).sum(), ..TimeSpent::default() };
    for time in done.values().filter_map(|r| r.time.as_ref()) {
        spent.solves.add(time);
        spent.accounted += 1;
    }
    spent
}

/// Per gait: the feasible range around the seed and the lowest cost of transport, from finished
/// records.
pub fn summary(study: &Study, done: &HashMap<StartId, StartRecord>) -> Vec<GaitSummary> {
    let results = ledger::results(done);
    study
        .gaits
        .iter()
        .enumerate()
        .map(|(g, gait)| GaitSummary {
            gait: gait.folder.clone(),
            feasible_range: ledger::feasible_range(&results, g, gait.seed)
                .map(|(lo, hi)| [study.speeds[lo], study.speeds[hi]]),
            min_cost_of_transport: results
                .iter()
                .filter(|r| r.gait == g)
                .filter_map(|r| r.best.as_ref().and_then(|b| b.cost_of_transport.map(|c| (c, b.speed))))
                .min_by(|a, b| a.0.total_cmp(&b.0)),
        })
        .collect()
}
