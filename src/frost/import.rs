//! One speed of an authors' library as our solution file, on their grid, with the problem file
//! it refers to; their objective recomputed from it; and the generic pieces the import's table
//! uses: the largest violation of any problem's constraints at a solution, and a re-solve of a
//! problem warm-started from a solution.
//!
//! Coordinates: FROST's base `[x, y, z, yaw, pitch, roll]` (rotations chained z, y, x) is ours
//! (intrinsic z-y-x Euler angles), sign for sign; its joints are matched to our model's by URDF
//! name (the same signs: both read the URDF's axes). The sagittal reduction takes `x` (shifted so
//! that our stride starts at 0), `z`, `pitch`, and for every leg pair the mean of its two legs'
//! thigh and calf angles; a pair's torque is the mean of its two motors (each drives both), its
//! force and impulse the sum over its two feet (x and z).

use std::path::{Path, PathBuf};
use std::sync::Arc;

use super::library::{FrostGait, LibraryEntry, Stride, FEET, JOINTS, MOTORS};
use crate::guess;
use crate::model::{Model, BASE_DOF, GRAVITY};
use crate::problem::{DomainSpec, ModelSource, Problem, ProblemError, ProblemFile};
use crate::robot::Robot;
use crate::solution::{RawSolution, SolutionError, SolutionFile, WarmStartPoint};
use crate::solve::{self, SolveError, SolveOptions, WarmStart};
use crate::transcription::bezier::COEFFICIENTS;
use crate::transcription::Transcription;

/// Why an import could not be made.
#[derive(Debug, thiserror::Error)]
pub enum ImportError {
    /// The model or its coordinates do not fit.
    #[error("{file}: {reason}")]
    Model {
        /// The URDF.
        file: PathBuf,
        /// What is wrong.
        reason: String,
    },
    /// A problem file could not be written, read or used.
    #[error("{file}: {reason}")]
    Problem {
        /// The problem file.
        file: PathBuf,
        /// What is wrong.
        reason: String,
    },
    /// A problem file written here could not be loaded back.
    #[error(transparent)]
    Load(#[from] ProblemError),
    /// A solution file could not be used.
    #[error(transparent)]
    Solution(#[from] SolutionError),
    /// A re-solve could not run.
    #[error(transparent)]
    Solve(#[from] SolveError),
}

/// The shipped problem each gait's imported problem starts from (B0, which we do not ship, takes
/// BE's settings): bounds, friction, solver options as in our study; the gait and grid are theirs.
fn template(gait: &str) -> &'static str {
    match gait {
        "PF" => include_str!("../../problems/pf_2ms.json"),
        "BG" => include_str!("../../problems/bg_2ms.json"),
        "B2" => include_str!("../../problems/b2_2ms.json"),
        _ => include_str!("../../problems/be_2ms.json"),
    }
}

/// A speed as the file names use it: two decimals.
pub fn speed_label(speed: f64) -> String {
    format!("{speed:.2}")
}

/// The import's problem: our exact problem of the gait (the shipped settings, its heuristic
/// initial guess) on the authors' domains and grid, at `speed`, on `model`; every domain's
/// duration within their bounds, 0.05 to 1 s (their `getBounds`), guessed at 0.1 s (a start from
/// the imported solution ignores it). The templates' groups are `front` (FR, FL) and `rear`.
pub fn problem_on_their_grid(gait: &FrostGait, speed: f64, model: &Path) -> ProblemFile {
    let mut file: ProblemFile = serde_json::from_str(template(&gait.name)).expect("the shipped problems parse");
    let group = |stance: &[usize]| -> Vec<String> {
        let mut names = Vec::new();
        if stance.iter().any(|&f| f < 2) {
            names.push("front".to_string());
        }
        if stance.iter().any(|&f| f >= 2) {
            names.push("rear".to_string());
        }
        names
    };
    let n = gait.phases.len();
    let domains: Vec<DomainSpec> = (0..n)
        .map(|d| {
            let phase = &gait.phases[(gait.first + d) % n];
            DomainSpec {
                name: phase.name.to_string(),
                stance: group(&phase.stance),
                intervals: phase.intervals,
                duration_bounds: [0.05, 1.0],
                duration_guess: 0.1,
            }
        })
        .collect();
    file.description = format!("The authors' {} at {speed:.2} m/s on their grid (imported from FROST)", gait.name);
    file.gait.name = gait.name.clone();
    file.gait.domains = domains;
    file.speed = speed;
    file.model = ModelSource::File(model.to_path_buf());
    file
}

/// Writes a problem file as pretty JSON (atomically) and loads it back, validated.
pub fn write_problem(file: &ProblemFile, path: &Path) -> Result<Problem, ImportError> {
    let error = |reason: String| ImportError::Problem { file: path.to_path_buf(), reason };
    let text = file.to_json(path)?;
    crate::solution::write_atomically(path, text.as_bytes()).map_err(|e| error(format!("cannot write: {e}")))?;
    Ok(Problem::load(path)?)
}

/// Where FROST's coordinates go in a model's: `order[i]` is the model coordinate of FROST's `i`.
pub fn coordinate_order(model: &Model) -> Result<Vec<usize>, String> {
    let mut order: Vec<usize> = (0..BASE_DOF).collect();
    for name in JOINTS {
        let j = model
            .actuated_joint_names()
            .iter()
            .position(|n| n == name)
            .ok_or_else(|| format!("the model has no joint `{name}` (FROST's coordinates name the A1's joints)"))?;
        order.push(BASE_DOF + j);
    }
    Ok(order)
}

/// A FROST coordinate (or velocity) vector in the model's order.
pub fn full_coordinates(order: &[usize], frost: &[f64]) -> Vec<f64> {
    let mut q = vec![0.0; order.len()];
    for (i, &o) in order.iter().enumerate() {
        q[o] = frost[i];
    }
    q
}

/// The work of their objective over a stride, J: a left Riemann sum over every node but the
/// last of each phase of `sum_k |u_k qdot_k| dt` over the 12 motors.
pub fn their_work(stride: &Stride) -> f64 {
    let mut work = 0.0;
    for phase in &stride.phases {
        let nodes = phase.x.len();
        let dt = phase.duration() / (nodes - 1) as f64;
        for k in 0..nodes - 1 {
            let power: f64 = (0..MOTORS).map(|j| (phase.u[k][j] * phase.dx[k][BASE_DOF + j]).abs()).sum();
            work += power * dt;
        }
    }
    work
}

/// How far the stride travels, m: from the first node of FROST's first phase to the last of its last.
pub fn distance(stride: &Stride) -> f64 {
    let (first, last) = (&stride.phases[0], stride.phases.last().expect("a stride has phases"));
    last.x.last().expect("a phase has nodes")[0] - first.x[0][0]
}

/// Their objective at a stride: [`their_work`], plus `joules_per_phase` for each continuous
/// phase (their published code's 1 J, see `cost_constant_per_domain`; 0 for the nominal PF and
/// BE libraries' version), over `weight` times the [`distance`].
pub fn their_objective(stride: &Stride, weight: f64, joules_per_phase: f64) -> f64 {
    (their_work(stride) + joules_per_phase * stride.phases.len() as f64) / (weight * distance(stride))
}

/// What `cost_value` holds beyond their objective, as work: `cost_value * weight * distance`
/// minus [`their_work`], J (0 in the nominal PF and BE libraries; 4.000 J in the nominal B0 and
/// every shifted library, measured).
pub fn cost_value_offset(stride: &Stride, weight: f64, cost_value: f64) -> f64 {
    cost_value * weight * distance(stride) - their_work(stride)
}

/// An imported speed.
#[derive(Clone, Debug)]
pub struct Imported {
    /// The solution file's content (its `problem` is the problem file's name, beside it).
    pub solution: SolutionFile,
    /// The problem on their grid.
    pub problem: Problem,
    /// Their objective recomputed from the imported trajectory (12 motors, our model's weight,
    /// the constant per phase the import was given).
    pub cost_their_objective: f64,
    /// Their `CostValue` beyond it, as work (see [`cost_value_offset`]), J.
    pub cost_value_offset: f64,
    /// The largest difference between a left and a right leg's thigh or calf angle, rad.
    pub left_right_asymmetry: f64,
    /// The largest |y|, |yaw|, |roll| or hip angle (what the sagittal reduction drops; m or rad).
    pub lateral: f64,
}

/// The speed of a library entry as its files name it: two decimals.
pub fn entry_speed(entry: &LibraryEntry) -> f64 {
    (entry.velocity * 100.0).round() / 100.0
}

/// Imports one speed of a library into the problem `file` (on their grid and domains, at the
/// entry's speed, on `model_path`; sagittal or full coordinates): writes it as
/// `<dir>/<problem_name>` and returns the solution, which the caller saves; their objective
/// counts `joules_per_phase` per phase (see [`their_objective`]). With `world_x` the stride stays
/// where FROST put it in the world (where their stance-foot boxes hold it), else it starts at 0.
/// Where the problem has FROST's row forms, their own Bezier coefficients, stance anchors and
/// lift-off impulses are imported too (FROST's coefficients `atime` of joint `i` and order `c`
/// at `i + 12 c`, their column-major `12 x 6` matrix).
#[allow(clippy::too_many_arguments)]
pub fn import_entry(
    gait: &FrostGait,
    entry: &LibraryEntry,
    library_file: &Path,
    file: &ProblemFile,
    problem_name: &Path,
    dir: &Path,
    joules_per_phase: f64,
    world_x: bool,
) -> Result<Imported, ImportError> {
    let speed = entry_speed(entry);
    let problem = write_problem(file, &dir.join(problem_name))?;
    let model_path = &file.model.describe();
    let model_path = Path::new(model_path);
    let model_error = |reason: String| ImportError::Model { file: model_path.to_path_buf(), reason };
    let robot = problem.robot().map_err(|e| model_error(e.to_string()))?;
    let order = coordinate_order(&robot.model).map_err(model_error)?;
    let transcription = Transcription::new(problem.file(), problem.gait(), Arc::new(robot));
    let robot = &transcription.robot;
    let layout = &transcription.layout;
    let stride = &entry.stride;
    let n = gait.phases.len();
    let phase_of = |d: usize| (gait.first + d) % n;
    // Our stride starts at FROST's phase `first`: the phases before it come a stride later.
    let x0 = if world_x { 0.0 } else { stride.phases[phase_of(0)].x[0][0] };
    let shift = |fp: usize| if fp < gait.first { distance(stride) - x0 } else { -x0 };
    let mut x = vec![0.0; layout.len];
    let (mut asymmetry, mut lateral) = (0.0f64, 0.0f64);
    // FROST's joint index of each of our joints' first motor.
    let frost_joint: Vec<usize> = robot
        .map
        .joints()
        .iter()
        .map(|j| order[BASE_DOF..].iter().position(|&o| o == BASE_DOF + j.motors[0]).expect("every motor is FROST's"))
        .collect();
    let forward = robot.force_axes.iter().position(|&a| a == 0);
    for (d, vars) in layout.domains.iter().enumerate() {
        let (spec, phase) = (&gait.phases[phase_of(d)], &stride.phases[phase_of(d)]);
        x[vars.duration] = phase.duration();
        if let Some(period) = vars.period {
            x[period] = phase.ptime[0] - phase.ptime[1];
        }
        if let Some(start) = vars.coefficients {
            for (j, &i) in frost_joint.iter().enumerate() {
                for c in 0..COEFFICIENTS {
                    x[start + j * COEFFICIENTS + c] = phase.atime[i + MOTORS * c];
                }
            }
        }
        // Per-point copies: each node's own, as its deviation from the first node's.
        if let Some((first, nodes)) = phase.node_parameters.split_first() {
            for (copy, node) in vars.copies.iter().zip(nodes) {
                x[copy.duration] = node.duration() - first.duration();
                x[copy.period] = node.period() - first.period();
                x[copy.offset] = node.time[0] - node.ptime[1];
                for (j, &i) in frost_joint.iter().enumerate() {
                    for c in 0..COEFFICIENTS {
                        let at = i + MOTORS * c;
                        x[copy.coefficients + j * COEFFICIENTS + c] = node.atime[at] - first.atime[at];
                    }
                }
            }
        }
        for (&g, &anchor) in problem.gait().domains[d].stance.iter().zip(&vars.anchors) {
            let held = group_sum(robot, &problem, g, &spec.stance, |f| {
                spec.stance.iter().position(|&s| s == f).map(|i| phase.foot_positions[i])
            })
            .map_err(|reason| ImportError::Problem { file: problem.path().to_path_buf(), reason })?;
            let legs = problem.gait().groups[g].legs.len() as f64;
            for (k, value) in held.iter().enumerate() {
                let shifted = if Some(k) == forward { value / legs + shift(phase_of(d)) } else { value / legs };
                x[anchor + k] = shifted;
            }
        }
        for (k, p) in vars.points.iter().enumerate() {
            let q = full_coordinates(&order, &phase.x[k]);
            for (start, values) in [(p.r, &phase.x[k]), (p.rd, &phase.dx[k]), (p.rdd, &phase.ddx[k])] {
                let mut r = reduce(robot, &full_coordinates(&order, values));
                if let (true, Some(c)) = (start == p.r, robot.map.index_of("x")) {
                    r[c] += shift(phase_of(d));
                }
                x[start..start + r.len()].copy_from_slice(&r);
            }
            let u = full_coordinates(&order, &[vec![0.0; BASE_DOF], phase.u[k].clone()].concat());
            for (j, joint) in robot.map.joints().iter().enumerate() {
                x[p.tau + j] = mean(joint.motors.iter().map(|&m| u[BASE_DOF + m]));
                let angles = joint.motors.iter().map(|&m| q[BASE_DOF + m]);
                let (low, high) = angles.fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), a| (l.min(a), h.max(a)));
                asymmetry = asymmetry.max(high - low);
            }
            let held = robot.map.held_joints().into_iter().map(|j| q[BASE_DOF + j].abs());
            lateral = [q[1].abs(), q[3].abs(), q[5].abs()].into_iter().chain(held).fold(lateral, f64::max);
            let domain = &problem.gait().domains[d];
            for (i, &g) in domain.stance.iter().enumerate() {
                let force_of = |f: usize| {
                    let i = spec.stance.iter().position(|&s| s == f)?;
                    world_force(&robot.model, &q, f, phase.forces[i][k])
                };
                let force = group_sum(robot, &problem, g, &spec.stance, force_of)
                    .map_err(|reason| ImportError::Problem { file: problem.path().to_path_buf(), reason })?;
                x[p.forces[i]..p.forces[i] + force.len()].copy_from_slice(&force);
            }
        }
    }
    for (e, event) in problem.gait().events.iter().enumerate() {
        if layout.events[e].impulses.is_empty() {
            continue;
        }
        let jump = &stride.jumps[phase_of(e)];
        // FROST's impulses are in the calf frames after the jump: its impact map (`dxMap`) takes
        // the edge's post-impact coordinates `xn` as its configuration.
        let q = full_coordinates(&order, &jump.xn);
        let after = gait.stance_after(phase_of(e));
        for (i, &g) in problem.gait().domains[event.to].stance.iter().enumerate() {
            let impulse = group_sum(robot, &problem, g, after, |f| {
                let i = after.iter().position(|&a| a == f)?;
                world_force(&robot.model, &q, f, jump.impulses[i])
            })
            .map_err(|reason| ImportError::Problem { file: problem.path().to_path_buf(), reason })?;
            let start = layout.events[e].impulses[i];
            x[start..start + impulse.len()].copy_from_slice(&impulse);
        }
    }
    guess::fill_power_slacks(robot, layout, problem.file().cost_integral, &mut x);
    let len = layout.len;
    let raw = RawSolution { x, z_lower: vec![0.0; len], z_upper: vec![0.0; len], lambda: Vec::new(), central: None };
    let status =
        format!("imported from {} {} (FROST CostValue {})", library_file.display(), entry.field, entry.cost_value);
    let mut solution = SolutionFile::from_vectors(
        problem_name,
        speed,
        robot,
        problem.gait(),
        layout,
        &transcription.bezier_joints,
        raw,
        status,
        true,
    );
    let objective = transcription.assembler.objective(&solution.raw.x);
    solution.summary = solve::summarize(&transcription, &solution, objective);
    solution.analysis = crate::analysis::analyze(robot, problem.gait(), &solution);
    let weight = robot.model.total_mass() * GRAVITY;
    Ok(Imported {
        solution,
        problem,
        cost_their_objective: their_objective(stride, weight, joules_per_phase),
        cost_value_offset: cost_value_offset(stride, weight, entry.cost_value),
        left_right_asymmetry: asymmetry,
        lateral,
    })
}

fn mean(values: impl Iterator<Item = f64>) -> f64 {
    let (sum, count) = values.fold((0.0, 0usize), |(s, c), v| (s + v, c + 1));
    sum / count as f64
}

/// The problem coordinates of a full vector: the trunk's that the problem has as they are (x, z,
/// pitch in sagittal coordinates, all six in full ones), each joint the mean of its motors' (a
/// sagittal pair's two legs, or the one motor).
fn reduce(robot: &Robot, full: &[f64]) -> Vec<f64> {
    let map = &robot.map;
    let mut r = vec![0.0; map.dim()];
    for (name, i) in [("x", 0), ("y", 1), ("z", 2), ("yaw", 3), ("pitch", 4), ("roll", 5)] {
        if let Some(c) = map.index_of(name) {
            r[c] = full[i];
        }
    }
    for joint in map.joints() {
        r[joint.coord] = mean(joint.motors.iter().map(|&m| full[BASE_DOF + m]));
    }
    r
}

/// FROST's force (or impulse) `f` on foot `foot` (an index into [`FEET`]) in world axes: FROST
/// takes it in the foot's contact frame, which is fixed to the calf (its `R` is the identity
/// there), so the world force is the calf's rotation times it. `None` when the model has no
/// contact `<foot>_foot`.
fn world_force(model: &Model, q: &[f64], foot: usize, f: [f64; 3]) -> Option<[f64; 3]> {
    let name = format!("{}_foot", FEET[foot]);
    let c = model.contact_names().iter().position(|n| *n == name)?;
    let rows = crate::model::contact_body_rotation(model, q, c);
    Some(rows.map(|row| row[0] * f[0] + row[1] * f[1] + row[2] * f[2]))
}

/// The components along the robot's force axes (x and z) of the sum over group `g`'s feet of
/// `of(foot)`; an error when a foot of the group is not among FROST's `stance` feet.
fn group_sum(
    robot: &Robot,
    problem: &Problem,
    g: usize,
    stance: &[usize],
    of: impl Fn(usize) -> Option<[f64; 3]>,
) -> Result<Vec<f64>, String> {
    let group = &problem.gait().groups[g];
    let mut sum = vec![0.0; robot.force_axes.len()];
    for leg in &group.legs {
        let foot = FEET.iter().position(|f| f == leg).filter(|f| stance.contains(f));
        let value = foot.and_then(&of).ok_or_else(|| {
            format!(
                "group `{}`: leg `{leg}` is not a stance foot of the authors' phase ({stance:?}) or the model has no \
                 contact `{leg}_foot`",
                group.name
            )
        })?;
        for (total, &axis) in sum.iter_mut().zip(&robot.force_axes) {
            *total += value[axis];
        }
    }
    Ok(sum)
}

/// The violation, in the rows' own units, of each family of `problem`'s constraints, and of its
/// variable bounds (last, `variable bounds`), at the point of `solution` (read from
/// `solution_path`): its variables placed as a warm start places them (resampled by phase where
/// the grids differ), the power slacks rebuilt from its torques and speeds under the problem's
/// rule. A relaxed family's rows count only beyond their slack.
pub fn violations_by_family(
    problem: &Problem,
    solution: &SolutionFile,
    solution_path: &Path,
) -> Result<Vec<(String, f64)>, ImportError> {
    let robot = problem
        .robot()
        .map_err(|e| ImportError::Model { file: problem.file().model.describe().into(), reason: e.to_string() })?;
    let transcription = Transcription::new(problem.file(), problem.gait(), Arc::new(robot));
    let layout = &transcription.layout;
    let (mut x, _) = solution.warm_start(solution_path, problem.gait(), layout, WarmStartPoint::Optimum)?;
    guess::fill_power_slacks(&transcription.robot, layout, problem.file().cost_integral, &mut x);
    let mut g = vec![0.0; transcription.assembler.num_constraints()];
    transcription.assembler.constraints(&x, &mut g);
    let mut families = transcription.assembler.violations_relaxed(&g, &transcription.equality_slack);
    let bounds = x
        .iter()
        .zip(transcription.x_lower.iter().zip(&transcription.x_upper))
        .map(|(v, (l, u))| (l - v).max(v - u).max(0.0))
        .fold(0.0, f64::max);
    families.push(("variable bounds".into(), bounds));
    Ok(families)
}

/// A problem file with another speed and model, written to `path` and loaded.
pub fn retarget(template: &Problem, speed: f64, model: &Path, path: &Path) -> Result<Problem, ImportError> {
    let mut file = template.file().clone();
    file.speed = speed;
    file.model = ModelSource::File(model.to_path_buf());
    write_problem(&file, path)
}

/// Solves `problem` warm-started from the solution at `start` (its optimum; resampled where the
/// grids differ), quietly.
pub fn resolve(problem: &Problem, start: &Path) -> Result<SolutionFile, ImportError> {
    let options = SolveOptions {
        warm_start: Some(WarmStart::File(start.to_path_buf())),
        warm_start_point: WarmStartPoint::Optimum,
        ipopt_overrides: vec![("print_level".into(), serde_json::json!(0))],
        ..SolveOptions::default()
    };
    Ok(solve::solve(problem, &options, |_| true)?)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gait::EventKind;

    #[test]
    fn every_gaits_problem_on_their_grid_loads_with_their_domains() {
        let dir = std::env::temp_dir().join(format!("gaitopt-frost-grid-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let model = Path::new(env!("CARGO_MANIFEST_DIR")).join("models/a1.urdf");
        for (name, domains) in [
            ("PF", vec![("A", 10), ("T", 5)]),
            ("BE", vec![("F", 10), ("A", 5), ("R", 10), ("T", 5)]),
            ("BG", vec![("F", 10), ("T", 5), ("R", 10), ("A", 5)]),
            ("B2", vec![("F", 10), ("T1", 5), ("R", 10), ("T2", 5)]),
            ("B0", vec![("F", 10), ("A1", 5), ("R", 10), ("A2", 5)]),
        ] {
            let gait = FrostGait::named(name).unwrap();
            let problem = write_problem(&problem_on_their_grid(&gait, 1.5, &model), &dir.join(format!("{name}.json")))
                .unwrap_or_else(|e| panic!("{name}: {e}"));
            let got: Vec<(&str, usize)> =
                problem.gait().domains.iter().map(|d| (d.name.as_str(), d.intervals)).collect();
            assert_eq!(got, domains, "{name}");
            assert_eq!(problem.file().speed, 1.5);
        }
        // B0: front stance, rear lands, front lifts, rear stance, front lands, rear lifts.
        let b0 = Problem::load(&dir.join("B0.json")).unwrap();
        let kinds: Vec<EventKind> = b0.gait().events.iter().map(|e| e.kind).collect();
        use EventKind::{LiftOff, TouchDown};
        assert_eq!(kinds, [TouchDown, LiftOff, TouchDown, LiftOff]);
        std::fs::remove_dir_all(&dir).ok();
    }
}
