//! One solve, end to end: problem file -> robot -> transcription -> start point -> Ipopt ->
//! solution file with its summary. This is the library's entry point for planners and scripts.

use std::cell::Cell;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Instant;

use crate::analysis;
use crate::guess::{self, HeuristicGuess};
use crate::ipopt::{IpoptError, IterationInfo, Nlp, Solver};
use crate::problem::{self, InitialGuessSpec, Problem};
use crate::robot::Robot;
use crate::solution::{RawSolution, SolutionError, SolutionFile, Stop, Summary};
use crate::transcription::bezier;
use crate::transcription::Transcription;

/// Why a solve could not run (a solve that ran but did not converge is not an error).
#[derive(Debug, thiserror::Error)]
pub enum SolveError {
    /// The robot could not be built from the problem's model.
    #[error("{file}: field `model`: {reason}")]
    Robot {
        /// The problem file.
        file: PathBuf,
        /// What went wrong.
        reason: String,
    },
    /// An Ipopt option has a value of the wrong type.
    #[error("{file}: {reason}")]
    Option {
        /// The problem file.
        file: PathBuf,
        /// What is wrong.
        reason: String,
    },
    /// A result file could not be written.
    #[error("{file}: cannot write: {reason}")]
    Output {
        /// The file.
        file: PathBuf,
        /// Why.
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

/// Choices of one solve beyond the problem file.
#[derive(Clone, Debug, Default)]
pub struct SolveOptions {
    /// Start from this solution file instead of the problem's initial guess.
    pub warm_start: Option<PathBuf>,
    /// Extra Ipopt options, applied after the problem file's.
    pub ipopt_overrides: Vec<(String, serde_json::Value)>,
    /// Wall-clock limit in seconds, instead of the problem file's `time_limit`.
    pub time_limit: Option<f64>,
    /// Set (from any thread, e.g. a signal handler) to stop the solve at Ipopt's next iteration;
    /// the iterate is returned marked [`Stop::Interrupted`]. Nothing is installed globally: the
    /// caller decides what sets it.
    pub cancel: Option<Arc<AtomicBool>>,
}

/// The transcription and start point of a problem, ready for Ipopt.
pub fn prepare(problem: &Problem, options: &SolveOptions) -> Result<Transcription, SolveError> {
    let file = &problem.file;
    let robot = Robot::sagittal(&file.model, &problem.gait.groups)
        .map_err(|reason| SolveError::Robot { file: problem.path.clone(), reason })?;
    if let Some(bound) = speed_bound(&robot, problem) {
        if file.speed > bound {
            return Err(SolveError::Infeasible {
                file: problem.path.clone(),
                field: "speed".into(),
                reason: format!(
                    "{} m/s cannot be reached: the model's joint speed limits, its dimensions, the pitch range, \
                     the touch-down velocity window and the domains' shortest durations allow at most {bound:.4e} m/s \
                     (a loose necessary bound, see the README)",
                    file.speed
                ),
            });
        }
    }
    let mut transcription = Transcription::new(file, &problem.gait, Arc::new(robot));
    let warm = options.warm_start.clone().or(match &file.initial_guess {
        InitialGuessSpec::WarmStart { solution } => Some(solution.clone()),
        InitialGuessSpec::Heuristic { .. } => None,
    });
    match (warm, &file.initial_guess) {
        (Some(path), _) => {
            let old = SolutionFile::load(&path)?;
            let (mut x, raw) = old.warm_start(&path, &problem.gait, &transcription.layout)?;
            if raw.is_none() {
                guess::fill_power_slacks(&transcription.robot, &transcription.layout, &mut x);
            }
            transcription.start = x;
            transcription.start_multipliers = raw
                .filter(|r| r.lambda.len() == transcription.num_constraints())
                .map(|r| (r.z_lower, r.z_upper, r.lambda));
        }
        (None, InitialGuessSpec::Heuristic { mean_height, swing_height }) => {
            let params = HeuristicGuess {
                speed: file.speed,
                mean_height: *mean_height,
                swing_height: *swing_height,
                friction: file.friction,
            };
            transcription.start = guess::heuristic(&transcription, &params);
        }
        (None, InitialGuessSpec::WarmStart { .. }) => unreachable!("a warm-start guess always names a solution"),
    }
    Ok(transcription)
}

/// An upper bound on the average speed any motion of the problem can have, or `None` where the
/// problem leaves it unbounded (joint speeds not limited by the model). Loose but safe; every step
/// only overestimates:
///
/// - `R`: the farthest any body's centre of mass, joint or foot frame can be from the trunk
///   frame's origin (the sum of the joint offsets along its chain plus its own offset).
/// - In a stance domain the centre of mass stays within `2R` of the fixed stance foot, so it moves
///   at most `4R`.
/// - In flight the horizontal velocity of the centre of mass is constant, and at touch-down the
///   landing foot's horizontal speed is at most `h` (the touch-down window). The foot's velocity
///   relative to the centre of mass is at most `2R w + 4 n q R` (pitch rate `w`, at most `n` joints
///   in a chain, joint speeds at most `q`).
/// - The pitch rate in flight: the angular momentum `L = I w + c` about the centre of mass is
///   constant, the joints' part `|c| <= C = sum_b (tr I_b + m_b (2R)^2) n_b q` (body `b` turning
///   at most `n_b q` relative to the trunk, its centre of mass within `2R` of the system's and
///   moving at most `n_b q 2R` relative to the trunk; the system's own relative velocity drops out
///   of a moment about the centre of mass), and the composite inertia `I_min <= I <= I_max` (the
///   trunk's own pitch inertia; the sum of every body's trace plus `m_b (2R)^2`). The pitch stays within its range `P` over a flight of at least
///   `t_min` seconds, so `|L| <= I_max (P / t_min + C / I_min)` and `|w| <= (|L| + C) / I_min`.
///
/// The speed over a stride is then at most `v_flight + 4 R n_stance / T_min`, with `T_min` the
/// sum of the domains' shortest durations.
pub fn speed_bound(robot: &Robot, problem: &Problem) -> Option<f64> {
    use crate::model::BASE_DOF;
    let file = &problem.file;
    let model = &robot.model;
    if !file.bounds.model_velocity_limits {
        return None;
    }
    let q = model.joint_limits().iter().map(|l| l.velocity).fold(0.0, f64::max);
    let trunk = BASE_DOF - 1;
    let i_min = model.inertias.get(trunk)?.inertia_com[1];
    if !(q.is_finite() && i_min > 0.0) {
        return None;
    }
    let norm = |v: &[f64; 3]| (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    // Distance bound from the trunk origin and number of moving joints (the held ones stay at 0)
    // of each joint's chain.
    let held = robot.map.held_joints();
    let mut reach = vec![0.0; model.joints.len()];
    let mut depth = vec![0usize; model.joints.len()];
    for (j, joint) in model.joints.iter().enumerate().skip(BASE_DOF) {
        let parent = joint.parent.unwrap_or(trunk);
        reach[j] = reach.get(parent).copied().unwrap_or(0.0) + norm(&joint.origin_pos);
        let moves = !held.contains(&(j - BASE_DOF));
        depth[j] = depth.get(parent).copied().unwrap_or(0) + moves as usize;
    }
    let bodies = (trunk..model.joints.len()).map(|b| (b, &model.inertias[b]));
    let mut r = 0.0f64;
    for (b, inertia) in bodies.clone() {
        r = r.max(reach[b] + norm(&inertia.com));
    }
    for frame in &model.frames {
        r = r.max(reach.get(frame.body).copied().unwrap_or(0.0) + norm(&frame.pos));
    }
    let n = depth.iter().copied().max().unwrap_or(0) as f64;
    let trace = |i: &crate::model::BodyInertia| i.inertia_com[0] + i.inertia_com[1] + i.inertia_com[2];
    let i_max: f64 = bodies.clone().map(|(_, i)| trace(i) + i.mass * 4.0 * r * r).sum();
    let coupling: f64 = bodies.map(|(b, i)| (trace(i) + i.mass * 4.0 * r * r) * depth[b] as f64 * q).sum();
    let pitch = (file.bounds.pitch_deg[1] - file.bounds.pitch_deg[0]).to_radians();
    let h = file.touchdown_velocity.horizontal.iter().map(|v| v.abs()).fold(0.0, f64::max);
    let domains = &problem.gait.domains;
    let shortest: f64 = domains.iter().map(|d| d.duration_bounds.0).sum();
    let stance_domains = domains.iter().filter(|d| !d.is_flight()).count() as f64;
    let flight = domains.iter().filter(|d| d.is_flight()).map(|d| d.duration_bounds.0).reduce(f64::min);
    let v_flight = match flight {
        None => 0.0,
        Some(t_min) => {
            let momentum = i_max * (pitch / t_min + coupling / i_min);
            let pitch_rate = (momentum + coupling) / i_min;
            h + 2.0 * r * pitch_rate + 4.0 * n * q * r
        }
    };
    let bound = v_flight + 4.0 * r * stance_domains / shortest;
    bound.is_finite().then_some(bound)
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
            file: problem.path.clone(),
            reason: format!("time limit {reason}"),
        })?,
        None => problem.file.time_limit,
    };
    // The small barrier of a warm start only suits a start with multipliers (the same nodes);
    // a resampled start has none and begins like a cold one, from a better point.
    let warm = transcription.start_multipliers.is_some();
    let mut solver = Solver::new();
    let warm_options = if warm { problem.file.warm_start_ipopt.iter().collect() } else { Vec::new() };
    let overrides = options.ipopt_overrides.iter().map(|(n, v)| (n, v));
    for (name, value) in problem.file.ipopt.iter().chain(warm_options).chain(overrides) {
        solver = apply_option(solver, name, value)
            .map_err(|reason| SolveError::Option { file: problem.path.clone(), reason })?;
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
        .on_iteration(watch)
        .solve(&mut transcription)
        .map_err(|source| SolveError::Ipopt { file: problem.path.clone(), source })?;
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
    let raw = RawSolution { x: result.x, z_lower: result.z_lower, z_upper: result.z_upper, lambda: result.lambda };
    let mut solution = SolutionFile::from_vectors(
        &problem.path,
        problem.file.speed,
        &transcription.robot,
        &problem.gait,
        &transcription.layout,
        &transcription.bezier_joints,
        raw,
        status,
        result.status.is_success(),
    );
    solution.stopped = stop;
    solution.summary = summarize(&transcription, &solution, result.objective);
    solution.analysis = analysis::analyze(&transcription.robot, &problem.gait, &solution);
    solution.summary.iterations = result.iterations;
    solution.summary.setup_seconds = setup_seconds;
    solution.summary.evaluation_seconds = result.callback_seconds;
    solution.summary.ipopt_seconds = result.total_seconds - result.callback_seconds;
    Ok(solution)
}

/// The summary numbers of a solution of this transcription.
pub fn summarize(transcription: &Transcription, solution: &SolutionFile, objective: f64) -> Summary {
    let x = &solution.raw.x;
    let gait = &transcription.gait;
    let durations: Vec<f64> = solution.domains.iter().map(|d| d.duration).collect();
    let stride: f64 = durations.iter().sum();
    let duty: Vec<f64> = (0..gait.groups.len())
        .map(|g| {
            gait.domains.iter().zip(&durations).filter(|(d, _)| d.in_stance(g)).map(|(_, t)| t).sum::<f64>() / stride
        })
        .collect();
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
        mean_duty_factor: duty.iter().sum::<f64>() / duty.len() as f64,
        duty_factor: duty,
        max_violation,
        violations,
        bezier_tracking,
        size: (transcription.num_variables(), transcription.num_constraints()),
        ..Summary::default()
    }
}

/// Where `gaitopt solve` writes a problem's solution by default: `<stem>.solution.json` in the
/// current folder.
pub fn default_output(problem: &Path) -> PathBuf {
    let stem = problem.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "problem".into());
    PathBuf::from(format!("{stem}.solution.json"))
}
