//! One solve, end to end: problem -> robot -> transcription -> start point -> Ipopt -> solution
//! with its summary, all in memory (writing the solution is the caller's choice:
//! [`SolutionFile::save`]). This is the library's entry point for planners and scripts.

use std::cell::Cell;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Instant;

use crate::analysis;
use crate::gait::duty_factors;
use crate::guess::{self, HeuristicGuess};
use crate::ipopt::{IpoptError, IterationInfo, LinearSolver, Nlp, Solver};
use crate::problem::{self, InitialGuessSpec, LinearSolverSpec, Problem};
use crate::robot::Robot;
use crate::solution::{RawSolution, SolutionError, SolutionFile, Stop, Summary, WarmStartPoint};
use crate::transcription::bezier;
use crate::transcription::Transcription;

/// The barrier parameter and constraint violation at which a solve keeps its iterate for later
/// warm starts (Ipopt's scaled mu, which reaches about 1e-11 at the end of a solve). Chosen on
/// 16 neighbours (the four gaits at 2 m/s to 1.9, 1.95, 2.05, 2.1): 321 iterations from the
/// optima, 259 from iterates kept at 1e-3, 298 at 1e-6 (violation 1e-4); BG 2.0 -> 2.05 m/s 19 -> 12.
const WARM_START_ITERATE: (f64, f64) = (1e-3, 1e-2);

/// Why a solve could not run (a solve that ran but did not converge is not an error).
#[derive(Debug, thiserror::Error)]
pub enum SolveError {
    /// The problem is not valid, e.g. its robot cannot be built from its model (and changes).
    #[error(transparent)]
    Problem(#[from] crate::problem::ProblemError),
    /// An Ipopt option has a value of the wrong type.
    #[error("{file}: {reason}")]
    Option {
        /// The problem file.
        file: PathBuf,
        /// What is wrong.
        reason: String,
    },
    /// A problem that no motion of its model can satisfy (known before solving).
    #[error("{file}: field `{field}`: {reason}")]
    Infeasible {
        /// The problem file.
        file: PathBuf,
        /// The field that makes it impossible.
        field: String,
        /// Which bound makes it impossible.
        reason: String,
    },
    /// The warm-start solution could not be used.
    #[error(transparent)]
    WarmStart(#[from] SolutionError),
    /// Ipopt refused the problem or an option, or a callback failed.
    #[error("{file}: {source}")]
    Ipopt {
        /// The problem file.
        file: PathBuf,
        /// Ipopt's complaint.
        source: IpoptError,
    },
}

/// An earlier solution to start a solve from (of the same gait; resampled where the grids
/// differ, see [`SolutionFile::warm_start`]).
#[derive(Clone, Debug)]
pub enum WarmStart {
    /// A solution file, read when the solve starts.
    File(PathBuf),
    /// A solution value, e.g. the previous solve's (shared, not copied).
    Solution(Arc<SolutionFile>),
}

impl WarmStart {
    /// The solution and how messages name it (the file, or the problem it solved).
    fn load(&self) -> Result<(Arc<SolutionFile>, PathBuf), SolutionError> {
        match self {
            WarmStart::File(path) => Ok((Arc::new(SolutionFile::load(path)?), path.clone())),
            WarmStart::Solution(solution) => {
                let name = format!("(warm-start solution of {})", solution.problem.display());
                Ok((Arc::clone(solution), PathBuf::from(name)))
            }
        }
    }
}

impl From<SolutionFile> for WarmStart {
    fn from(solution: SolutionFile) -> Self {
        WarmStart::Solution(Arc::new(solution))
    }
}

impl From<Arc<SolutionFile>> for WarmStart {
    fn from(solution: Arc<SolutionFile>) -> Self {
        WarmStart::Solution(solution)
    }
}

/// Choices of one solve beyond the problem.
#[derive(Clone, Debug, Default)]
pub struct SolveOptions {
    /// Start from this solution instead of the problem's initial guess.
    pub warm_start: Option<WarmStart>,
    /// Which of its iterates a warm start begins from.
    pub warm_start_point: WarmStartPoint,
    /// Extra Ipopt options, applied after the problem file's.
    pub ipopt_overrides: Vec<(String, serde_json::Value)>,
    /// Wall-clock limit in seconds, instead of the problem file's `time_limit`.
    pub time_limit: Option<f64>,
    /// Set (from any thread, e.g. a signal handler) to stop the solve at Ipopt's next iteration;
    /// the iterate is returned marked [`Stop::Interrupted`]. Nothing is installed globally: the
    /// caller decides what sets it.
    pub cancel: Option<Arc<AtomicBool>>,
    /// Factorise the KKT systems on the solving thread alone instead of two (gaitopt's solver;
    /// the same factors): for callers that keep every core busy with solves of their own, like
    /// a study's workers. The evaluations use rayon's pool (`RAYON_NUM_THREADS`).
    pub single_threaded_kkt: bool,
}

/// The transcription and start point of a problem, ready for Ipopt.
pub fn prepare(problem: &Problem, options: &SolveOptions) -> Result<Transcription, SolveError> {
    let file = problem.file();
    let robot = problem.robot()?;
    if let Some(bound) = speed_bound(&robot, problem) {
        if file.speed > bound {
            return Err(SolveError::Infeasible {
                file: problem.path().to_path_buf(),
                field: "speed".into(),
                reason: format!(
                    "{} m/s cannot be reached: with the stance foot fixed the model's legs and the domains' \
                     shortest stance duration, and with the friction coefficient the longest stride, allow at \
                     most {bound:.1} m/s (a loose necessary bound, see the README)",
                    file.speed
                ),
            });
        }
    }
    let mut transcription = Transcription::new(file, problem.gait(), Arc::new(robot));
    let warm = options.warm_start.clone().or(match &file.initial_guess {
        InitialGuessSpec::WarmStart { solution } => Some(WarmStart::File(solution.clone())),
        InitialGuessSpec::Heuristic { .. } => None,
    });
    match (warm, &file.initial_guess) {
        (Some(start), _) => {
            let (old, name) = start.load()?;
            let (mut x, raw) =
                old.warm_start(&name, problem.gait(), &transcription.layout, options.warm_start_point)?;
            let same_layout = raw.is_some();
            transcription.start_multipliers = raw
                .filter(|r| r.lambda.len() == transcription.num_constraints())
                .map(|r| (r.z_lower, r.z_upper, r.lambda));
            // Without the earlier solve's multipliers the start need not be its exact iterate:
            // the slacks are rebuilt under this problem's integration rule (which may differ).
            if transcription.start_multipliers.is_none() {
                guess::fill_power_slacks(&transcription.robot, &transcription.layout, file.cost_integral, &mut x);
                translate_to_pinned_start(&transcription, &mut x);
            }
            // A start resampled from another layout has none of FROST's variables yet.
            if !same_layout {
                guess::fill_frost_variables(&transcription, &mut x, file.friction_bound());
            }
            transcription.start = x;
        }
        (None, InitialGuessSpec::Heuristic { mean_height, swing_height }) => {
            let params = HeuristicGuess {
                speed: file.speed,
                mean_height: *mean_height,
                swing_height: *swing_height,
                friction: file.friction_bound(),
            };
            transcription.start = guess::heuristic(&transcription, &params);
        }
        (None, InitialGuessSpec::WarmStart { .. }) => unreachable!("a warm-start guess always names a solution"),
    }
    Ok(transcription)
}

/// Moves a start along x, every point alike, to where the problem pins the stride's first point
/// (0 without stance-foot boxes), so that a solution placed elsewhere in the world (the authors'
/// have their stride where their boxes put it) starts from the same motion, not from a jump.
fn translate_to_pinned_start(transcription: &Transcription, x: &mut [f64]) {
    let Some(c) = transcription.robot.map.index_of("x") else { return };
    let first = transcription.layout.first(0).r + c;
    let (lower, upper) = (transcription.x_lower[first], transcription.x_upper[first]);
    if lower != upper || x[first] == lower {
        return;
    }
    let shift = lower - x[first];
    let forward = transcription.robot.force_axes.iter().position(|&a| a == crate::transcription::contact::FORWARD);
    for domain in &transcription.layout.domains {
        for p in &domain.points {
            x[p.r + c] += shift;
        }
        if let Some(k) = forward {
            for &anchor in &domain.anchors {
                x[anchor + k] += shift;
            }
        }
    }
}

/// An upper bound on the average speed any motion of the problem can have (`None` for a gait
/// without stance, or with impulses left unbounded by `impulse_bounds: false`). Loose but safe;
/// every step only overestimates:
///
/// - A stance foot is fixed, the trunk frame's origin stays within `R_f` of it (the joint offsets
///   along the foot's chain) and the centre of mass within `R_c` of the origin (the mass-weighted
///   mean of the bodies' chain lengths), so in a stance domain of `t_d` seconds the centre of mass
///   moves at most `2 (R_f + R_c)` forward: at some instant its forward velocity is at most
///   `2 (R_f + R_c) / t_d`.
/// - Only the ground pushes forward, inside the friction model (forces and impulses alike), and
///   over a stride of `T` seconds its vertical impulse is exactly `M g T` (the vertical velocity
///   is periodic), so the forward velocity, periodic too, varies by at most `mu g T / 2`.
///
/// The average speed is at most the largest forward velocity:
/// `2 (R_f + R_c) / t_d + mu g T / 2`, with the longest shortest stance duration for `t_d` and
/// the sum of the domains' longest durations for `T`.
pub fn speed_bound(robot: &Robot, problem: &Problem) -> Option<f64> {
    use crate::model::BASE_DOF;
    let model = &robot.model;
    let norm = |v: &[f64; 3]| (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    // The sum of the joint offsets from the trunk frame to each joint.
    let mut chain = vec![0.0; model.joints.len()];
    for (j, joint) in model.joints.iter().enumerate().skip(BASE_DOF) {
        chain[j] = joint.parent.and_then(|p| chain.get(p).copied()).unwrap_or(0.0) + norm(&joint.origin_pos);
    }
    let foot_reach = model
        .contacts
        .iter()
        .filter_map(|&c| model.frames.get(c))
        .map(|f| chain.get(f.body).copied().unwrap_or(0.0) + norm(&f.pos))
        .fold(0.0, f64::max);
    let mass = model.total_mass();
    let com_reach = model.inertias.iter().zip(&chain).map(|(i, r)| i.mass * (r + norm(&i.com))).sum::<f64>() / mass;
    if !problem.file().impulse_bounds {
        return None;
    }
    let domains = &problem.gait().domains;
    let stance = domains.iter().filter(|d| !d.is_flight()).map(|d| d.duration_bounds.0).reduce(f64::max)?;
    let stride: f64 = domains.iter().map(|d| d.duration_bounds.1).sum();
    let push = problem.file().friction_bound() * crate::model::GRAVITY * stride / 2.0;
    let bound = 2.0 * (foot_reach + com_reach) / stance + push;
    (bound.is_finite() && mass > 0.0).then_some(bound)
}

/// Applies one option from JSON: strings as string options, integers as integer options (the
/// wrapper converts them where Ipopt wants a number), other numbers as number options.
fn apply_option<'a>(solver: Solver<'a>, name: &str, value: &serde_json::Value) -> Result<Solver<'a>, String> {
    match value {
        serde_json::Value::String(s) => Ok(solver.option_str(name, s)),
        serde_json::Value::Number(n) => match (n.as_i64(), n.as_f64()) {
            (Some(i), _) => Ok(solver.option_int(name, i)),
            (None, Some(x)) => Ok(solver.option_num(name, x)),
            (None, None) => Err(format!("Ipopt option `{name}`: {n} is not a representable number")),
        },
        other => Err(format!("Ipopt option `{name}` must be a string or a number, got {other}")),
    }
}

/// Solves a problem; `progress` sees every Ipopt iteration (returning false stops the solve).
/// The solve also stops at the first iteration past the time limit or after `options.cancel` is
/// set; the solution then carries the iterate, `converged: false` and the [`Stop`] reason.
pub fn solve(
    problem: &Problem,
    options: &SolveOptions,
    progress: impl FnMut(&IterationInfo) -> bool,
) -> Result<SolutionFile, SolveError> {
    let setup_start = Instant::now();
    let transcription = prepare(problem, options)?;
    solve_prepared(problem, options, transcription, setup_start, progress)
}

/// Solves a prepared transcription of `problem` (its start point as the caller left it); the
/// set-up time counts from `setup_start`. See [`solve`].
pub fn solve_prepared(
    problem: &Problem,
    options: &SolveOptions,
    mut transcription: Transcription,
    setup_start: Instant,
    mut progress: impl FnMut(&IterationInfo) -> bool,
) -> Result<SolutionFile, SolveError> {
    let time_limit = match options.time_limit {
        Some(t) => problem::check_time_limit(t).map_err(|reason| SolveError::Option {
            file: problem.path().to_path_buf(),
            reason: format!("time limit {reason}"),
        })?,
        None => problem.file().time_limit,
    };
    // The small barrier of a warm start only suits a start with multipliers (the same nodes);
    // a resampled start has none and begins like a cold one, from a better point.
    let warm = transcription.start_multipliers.is_some();
    let mut solver = Solver::new()
        .linear_solver(match problem.file().linear_solver {
            LinearSolverSpec::Mumps => LinearSolver::Mumps,
            LinearSolverSpec::Faer => LinearSolver::Faer,
        })
        .single_threaded_kkt(options.single_threaded_kkt);
    if !warm {
        // The warm-start block is checked even by a start that does not use it, so that a bad
        // entry is reported by the file's first solve rather than by a later warm start.
        let invalid = |reason: String| SolveError::Option {
            file: problem.path().to_path_buf(),
            reason: format!("field warm_start_ipopt: {reason}"),
        };
        let mut check = Solver::new();
        for (name, value) in &problem.file().warm_start_ipopt {
            check = apply_option(check, name, value).map_err(invalid)?;
        }
        check.check_options().map_err(|e| invalid(e.to_string()))?;
    }
    let warm_options = if warm { problem.file().warm_start_ipopt.iter().collect() } else { Vec::new() };
    let overrides = options.ipopt_overrides.iter().map(|(n, v)| (n, v));
    for (name, value) in problem.file().ipopt.iter().chain(warm_options).chain(overrides) {
        solver = apply_option(solver, name, value)
            .map_err(|reason| SolveError::Option { file: problem.path().to_path_buf(), reason })?;
    }
    let setup_seconds = setup_start.elapsed().as_secs_f64();
    let stop = Cell::new(None);
    let watch = |info: &IterationInfo| {
        if options.cancel.as_ref().is_some_and(|c| c.load(Ordering::SeqCst)) {
            stop.set(Some(Stop::Interrupted));
        } else if info.elapsed_seconds > time_limit {
            stop.set(Some(Stop::TimeLimit));
        }
        stop.get().is_none() && progress(info)
    };
    let result = solver
        .keep_central_iterate(WARM_START_ITERATE.0, WARM_START_ITERATE.1)
        .on_iteration(watch)
        .solve(&mut transcription)
        .map_err(|source| SolveError::Ipopt { file: problem.path().to_path_buf(), source })?;
    let stop = stop.get().filter(|_| result.status == crate::ipopt::Status::UserRequestedStop);
    let stopped_at = |what: String| {
        format!("{what} at iteration {} (Ipopt stopped by the iteration callback, status {})", result.iterations, {
            result.status.code()
        })
    };
    let status = match stop {
        Some(Stop::TimeLimit) => stopped_at(format!("time limit of {time_limit} s reached")),
        Some(Stop::Interrupted) => stopped_at("interrupted".into()),
        None => result.status.to_string(),
    };
    let raw = RawSolution {
        x: result.x,
        z_lower: result.z_lower,
        z_upper: result.z_upper,
        lambda: result.lambda,
        central: result.central,
    };
    let mut solution = SolutionFile::from_vectors(
        problem.path(),
        problem.file().speed,
        &transcription.robot,
        problem.gait(),
        &transcription.layout,
        &transcription.bezier_joints,
        raw,
        status,
        result.status.is_success(),
    );
    solution.stopped = stop;
    solution.summary = summarize(&transcription, &solution, result.objective);
    solution.analysis = analysis::analyze(&transcription.robot, problem.gait(), &solution);
    solution.summary.iterations = result.iterations;
    solution.summary.setup_seconds = setup_seconds;
    solution.summary.evaluation_seconds = result.callback_seconds;
    solution.summary.ipopt_seconds = result.total_seconds - result.callback_seconds;
    solution.summary.kkt = result.kkt;
    Ok(solution)
}

/// The summary numbers of a solution of this transcription.
pub fn summarize(transcription: &Transcription, solution: &SolutionFile, objective: f64) -> Summary {
    let x = &solution.raw.x;
    let gait = &transcription.gait;
    let durations: Vec<f64> = solution.domains.iter().map(|d| d.duration).collect();
    // Over the whole stride: a mirrored half stride's second half stands on the mirrored groups.
    let whole = gait.unfolded();
    let whole_durations: Vec<f64> = durations.iter().cycle().take(whole.domains.len()).copied().collect();
    let stride: f64 = whole_durations.iter().sum();
    let (duty, mean_duty) = duty_factors(&whole_durations, gait.groups.len(), |d, g| whole.domains[d].in_stance(g));
    let mut g = vec![0.0; transcription.assembler.num_constraints()];
    transcription.assembler.constraints(x, &mut g);
    let mut violations = transcription.assembler.violations(&g);
    let bound_violation = x
        .iter()
        .zip(transcription.x_lower.iter().zip(&transcription.x_upper))
        .map(|(v, (l, u))| (l - v).max(v - u).max(0.0))
        .fold(0.0, f64::max);
    violations.push(("variable bounds".into(), bound_violation));
    let max_violation = violations.iter().map(|v| v.1).fold(0.0, f64::max);
    let bezier_tracking = solution
        .domains
        .iter()
        .map(|d| {
            (0..transcription.layout.joints)
                .map(|j| {
                    let coord = transcription.robot.map.joints()[j].coord;
                    d.points
                        .iter()
                        .map(|p| (p.r[coord] - bezier::evaluate(&d.bezier[j], p.s)[0]).abs())
                        .fold(0.0, f64::max)
                })
                .collect()
        })
        .collect();
    Summary {
        cost_of_transport: objective,
        stride_time: stride,
        domain_durations: durations,
        mean_duty_factor: mean_duty,
        duty_factor: duty,
        max_violation,
        violations,
        bezier_tracking,
        size: (transcription.num_variables(), transcription.num_constraints()),
        ..Summary::default()
    }
}
