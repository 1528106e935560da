//! The child processes: one `gaitopt` process per start (Ipopt is not thread-safe, and a process
//! that dies takes only its start with it), with OpenBLAS on one thread.
//!
//! The parent describes a start as a [`Job`] (JSON on the child's command line); the child solves,
//! verifies, writes the solution and then the record, each atomically, and exits. A child whose
//! standard input closes (its parent died, even by `kill -9`) exits at once, so no orphan goes on
//! writing into a directory that a new run may be using.

use std::io::Read;
use std::os::unix::process::ExitStatusExt;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::Arc;
use std::time::Instant;

use serde::{Deserialize, Serialize};

use super::ledger::{write_atomic, write_record, SolveTime, StartRecord};
use super::plan::GuessVariation;
use super::spec::StudyError;
use crate::problem::{InitialGuessSpec, ModelSource, Problem, ProblemError};
use crate::solution::{SolutionFile, Stop, WarmStartPoint};
use crate::solve::{solve, SolveOptions, WarmStart};
use crate::verify::{judge_against, Tolerances};

/// The subcommand name of the worker (hidden from the help).
pub const WORKER_COMMAND: &str = "study-worker";

/// One start, as the parent hands it to a child.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Job {
    /// The problem at the start's speed.
    pub problem: PathBuf,
    /// A heuristic guess other than the problem file's (cold starts after the first).
    pub guess: Option<GuessVariation>,
    /// The neighbour's solution to start from (warm starts).
    pub warm_start: Option<PathBuf>,
    /// Ipopt options on top of the problem file's: the option set and the iteration budget.
    pub ipopt: Vec<(String, serde_json::Value)>,
    /// Wall-clock limit of each solve, s: the study's hang guard, never its budget.
    pub time_limit: f64,
    /// Where the solution goes.
    pub solution: PathBuf,
    /// Where the problem on a finer grid goes, if the first solve converges but fails
    /// verification (see [`REFINEMENT`]); `None`: no second solve.
    pub refined_problem: Option<PathBuf>,
    /// Where the record goes.
    pub record: PathBuf,
    /// One thread for the whole start (the workers running when it starts fill the cores).
    pub single_threaded: bool,
    /// The record's fields known before the start runs (the rest are filled in).
    pub template: StartRecord,
}

/// A problem with a guess variation applied: durations scaled (within their bounds), heights set.
fn with_guess(problem: &Problem, guess: &GuessVariation) -> Result<Problem, ProblemError> {
    problem.edited(|file| {
        for (domain, scale) in file.gait.domains.iter_mut().zip(&guess.duration_scale) {
            let [lo, hi] = domain.duration_bounds;
            domain.duration_guess = (domain.duration_guess * scale).clamp(lo, hi);
        }
        file.initial_guess =
            InitialGuessSpec::Heuristic { mean_height: guess.mean_height, swing_height: guess.swing_height };
    })
}

/// How many times finer the grid of a start's second solve is when its first solve converged
/// but failed verification. Such failures come from the grid: the stance feet are held at the
/// acceleration level at the points, and between an impact and the next point they drift (PF at
/// 0.1 m/s on 10 intervals per domain: foot velocity 1.6e-3 m/s against the tolerance 1e-3, slip
/// 1.4e-4 m against 1e-4; on 20 it passes).
pub const REFINEMENT: usize = 2;

/// One solve of a start and what `verify` said of it.
struct Attempt {
    solution: Arc<SolutionFile>,
    /// `Ok(None)` when it passed, `Ok(Some(failures))` when not, `Err` when it could not be checked.
    verdict: Result<Option<String>, String>,
}

/// The environment variable that slows a worker down: milliseconds it sleeps at each Ipopt
/// iteration. Only for testing that a study's outcome does not depend on the machine's speed.
pub const SLOW_ITERATIONS_VARIABLE: &str = "GAITOPT_STUDY_SLOW_ITERATIONS_MS";

/// The pause [`SLOW_ITERATIONS_VARIABLE`] asks for at each iteration, if any.
fn iteration_pause() -> Option<std::time::Duration> {
    let ms = std::env::var(SLOW_ITERATIONS_VARIABLE).ok()?.trim().parse::<u64>().ok()?;
    Some(std::time::Duration::from_millis(ms))
}

impl Attempt {
    fn run(problem: &Problem, options: &SolveOptions, problem_file: &Path) -> Result<Attempt, String> {
        let pause = iteration_pause();
        let mut solution = solve(problem, options, |_| {
            if let Some(pause) = pause {
                std::thread::sleep(pause);
            }
            true
        })
        .map_err(|e| e.to_string())?;
        // The problem file sits beside the solution: name it relative to the solution's folder.
        solution.problem = problem_file.file_name().map(PathBuf::from).unwrap_or_default();
        // The verdict alone: the forward simulation is report-only.
        let verdict = judge_against(&solution, problem, &Tolerances::default())
            .map(|report| {
                let failures: Vec<String> = report
                    .failures()
                    .iter()
                    .map(|c| format!("{} {:.3e} > {:.0e}", c.name, c.value, c.tolerance.unwrap_or(f64::NAN)))
                    .collect();
                (!report.passed).then(|| failures.join(", "))
            })
            .map_err(|e| e.to_string());
        Ok(Attempt { solution: Arc::new(solution), verdict })
    }

    fn usable(&self) -> bool {
        self.solution.converged && matches!(self.verdict, Ok(None))
    }

    /// Whether the hang guard (the solve's wall-clock limit) stopped it.
    fn hung(&self) -> bool {
        self.solution.stopped == Some(Stop::TimeLimit)
    }
}

/// The start of a status the hang guard set: what a reader of `starts.csv` must not miss.
pub const HANG_GUARD_STATUS: &str = "HANG GUARD (wall clock, not the iteration budget)";

/// `problem` on a grid [`REFINEMENT`] times finer, its file written to `to` (beside the original,
/// whose model, a sibling file, it names by file name as the original does).
fn refined_problem(problem: &Problem, to: &Path) -> Result<Problem, String> {
    let refined = problem.refined(REFINEMENT).map_err(|e| e.to_string())?;
    let mut file = refined.file().clone();
    if let ModelSource::File(model) = &mut file.model {
        // Absolute unless it sits beside `to`: a path relative to the working folder would not hold.
        let absolute = |path: &Path| std::path::absolute(path).unwrap_or_else(|_| path.to_path_buf());
        let sibling = absolute(model).parent() == absolute(to).parent();
        *model = match model.file_name() {
            Some(name) if sibling => PathBuf::from(name),
            _ => absolute(model),
        };
    }
    let text = file.to_json(to).map_err(|e| e.to_string())?;
    write_atomic(to, text.as_bytes()).map_err(|e| e.to_string())?;
    Problem::new(refined.into_file(), to).map_err(|e| e.to_string())
}

/// Runs a job in this process: solve and verify; when the solve converged but failed
/// verification, solve again on a grid [`REFINEMENT`] times finer, from the first solution
/// (resampled), and keep that one if it passes; write the solution and the record.
pub fn run_job(job: &Job) -> Result<StartRecord, StudyError> {
    let clock = Instant::now();
    let mut record = job.template.clone();
    let problem_error = |e: ProblemError| StudyError::Io { file: job.problem.clone(), reason: e.to_string() };
    let mut problem = Problem::load(&job.problem).map_err(problem_error)?;
    if let Some(guess) = &job.guess {
        problem = with_guess(&problem, guess).map_err(problem_error)?;
    }
    let options = SolveOptions {
        warm_start: job.warm_start.clone().map(WarmStart::File),
        warm_start_point: WarmStartPoint::Optimum,
        ipopt_overrides: job.ipopt.clone(),
        time_limit: Some(job.time_limit),
        single_threaded_kkt: job.single_threaded,
        ..SolveOptions::default()
    };
    let write = |attempt: &Attempt| {
        let json = serde_json::to_string(&*attempt.solution).expect("a solution serializes");
        write_atomic(&job.solution, json.as_bytes())
    };
    match Attempt::run(&problem, &options, &job.problem) {
        Err(e) => {
            record.status = format!("error: {e}");
            record.solution = String::new();
        }
        Ok(first) => {
            write(&first)?;
            record.time.get_or_insert_with(SolveTime::default).add_solve(&first.solution.summary);
            let first_hung = first.hung();
            let mut kept = first;
            let mut iterations = kept.solution.summary.iterations;
            let mut note = String::new();
            if let Some(refined_path) =
                job.refined_problem.as_ref().filter(|_| kept.solution.converged && !kept.usable())
            {
                let failed = match &kept.verdict {
                    Ok(failures) => failures.clone().unwrap_or_default(),
                    Err(e) => e.clone(),
                };
                let finer = SolveOptions {
                    warm_start: Some(WarmStart::Solution(Arc::clone(&kept.solution))),
                    ..options.clone()
                };
                let second = refined_problem(&problem, refined_path)
                    .and_then(|refined| Attempt::run(&refined, &finer, refined_path));
                note = match second {
                    Ok(second) => {
                        iterations += second.solution.summary.iterations;
                        record.time.get_or_insert_with(SolveTime::default).add_solve(&second.solution.summary);
                        record.hang_guard |= second.hung();
                        let outcome = if second.usable() {
                            kept = second;
                            write(&kept)?;
                            "passed".to_string()
                        } else {
                            format!("{}, kept the first", second.solution.status)
                        };
                        format!("; verification failed ({failed}), {REFINEMENT}x intervals: {outcome}")
                    }
                    Err(e) => format!("; verification failed ({failed}), {REFINEMENT}x intervals: error: {e}"),
                };
            }
            let s = &kept.solution.summary;
            record.hang_guard |= first_hung;
            record.status = kept.solution.status.clone();
            if record.hang_guard {
                record.status = format!("{HANG_GUARD_STATUS}: {}", record.status);
            }
            if let Err(e) = &kept.verdict {
                record.status.push_str(&format!("; verify failed: {e}"));
            }
            record.status.push_str(&note);
            record.converged = kept.solution.converged;
            record.verified = matches!(kept.verdict, Ok(None));
            record.iterations = iterations;
            record.cost_of_transport = Some(s.cost_of_transport).filter(|c| c.is_finite());
            record.stride_time = Some(s.stride_time).filter(|c| c.is_finite());
            record.duty_factor = Some(s.mean_duty_factor).filter(|c| c.is_finite());
            record.intervals = kept.solution.domains.iter().map(|d| d.points.len() / 2).collect();
        }
    }
    record.wall_s = clock.elapsed().as_secs_f64();
    record.cpu_s = cpu_seconds().unwrap_or(0.0);
    write_record(&job.record, &record)?;
    Ok(record)
}

/// User and system CPU time of this process so far, s (Linux: `/proc/self/stat`, at the
/// kernel's 100 ticks per second).
fn cpu_seconds() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    // The fields after the command name (which may hold spaces) in parentheses; utime and stime
    // are fields 14 and 15 of the line, 12 and 13 after the name.
    let fields: Vec<&str> = stat.rsplit_once(')')?.1.split_whitespace().collect();
    let ticks = fields.get(11)?.parse::<f64>().ok()? + fields.get(12)?.parse::<f64>().ok()?;
    Some(ticks / 100.0)
}

/// The child side: parse the job, exit when the parent goes away, run it.
pub fn worker_main(job_json: &str) -> Result<StartRecord, StudyError> {
    let job: Job = serde_json::from_str(job_json)
        .map_err(|e| StudyError::Io { file: PathBuf::from("(job)"), reason: format!("not a study job: {e}") })?;
    std::thread::spawn(|| {
        let mut sink = Vec::new();
        let _ = std::io::stdin().read_to_end(&mut sink);
        std::process::exit(3);
    });
    run_job(&job)
}

/// A running child.
pub struct Running {
    /// The process.
    pub child: Child,
    /// The job it runs.
    pub job: Job,
    /// When it started.
    pub started: Instant,
    /// Wall-clock seconds after which the parent stops it.
    pub deadline: f64,
}

/// Starts `exe study-worker JOB` with OpenBLAS on one thread (and rayon too, for a single-threaded
/// job); its standard error goes to `log`.
pub fn spawn(exe: &std::path::Path, job: Job, deadline: f64, log: &std::path::Path) -> Result<Running, StudyError> {
    let io =
        |e: std::io::Error| StudyError::Io { file: exe.to_path_buf(), reason: format!("cannot start a worker: {e}") };
    let log_file = std::fs::OpenOptions::new().create(true).append(true).open(log).map_err(io)?;
    let mut command = Command::new(exe);
    command
        .arg(WORKER_COMMAND)
        .arg(serde_json::to_string(&job).expect("a job serializes"))
        .env("OPENBLAS_NUM_THREADS", "1");
    if job.single_threaded {
        command.env("RAYON_NUM_THREADS", "1");
    }
    let child =
        command.stdin(Stdio::piped()).stdout(Stdio::null()).stderr(Stdio::from(log_file)).spawn().map_err(io)?;
    Ok(Running { child, job, started: Instant::now(), deadline })
}

impl Running {
    /// The record when the child has ended (its own, or one the parent writes when the child
    /// died without one or overran its deadline and was stopped); `None` while it runs.
    pub fn poll(&mut self) -> Result<Option<StartRecord>, StudyError> {
        let wall = self.started.elapsed().as_secs_f64();
        let mut hung = false;
        let status = match self.child.try_wait() {
            Ok(Some(status)) if status.signal().is_some() && !self.job.record.exists() => {
                // Killed from outside (Ctrl-C, kill): not a result of the start; a re-run redoes it.
                return Err(StudyError::Io {
                    file: self.job.record.clone(),
                    reason: format!("the worker was stopped ({status}); run the study again to continue"),
                });
            }
            Ok(Some(status)) => format!("the worker ended without a record ({status})"),
            Ok(None) if wall > self.deadline => {
                self.child.kill().ok();
                self.child.wait().ok();
                hung = true;
                format!("{HANG_GUARD_STATUS}: the worker was stopped after {wall:.0} s (limit {:.0} s)", self.deadline)
            }
            Ok(None) => return Ok(None),
            Err(e) => format!("the worker could not be waited for: {e}"),
        };
        if let Some(record) = super::ledger::read_record(&self.job.record)? {
            return Ok(Some(record));
        }
        let record = StartRecord {
            status,
            wall_s: wall,
            solution: String::new(),
            hang_guard: hung,
            ..self.job.template.clone()
        };
        write_record(&self.job.record, &record)?;
        Ok(Some(record))
    }
}
