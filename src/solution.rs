//! Solution files: every variable by domain and point, the Bezier matrices, the impulses, the
//! multipliers (for warm starts) and the summary; and how an earlier solution becomes the start of
//! a new problem, resampled where the node counts differ.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::gait::{EventKind, Gait};
use crate::ipopt::CentralIterate;
use crate::robot::Robot;
use crate::transcription::bezier;
use crate::transcription::layout::{Layout, PointVars};

/// A solution file.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SolutionFile {
    /// The problem file that was solved.
    pub problem: PathBuf,
    /// Gait name.
    pub gait: String,
    /// Average speed, m/s.
    pub speed: f64,
    /// Whether Ipopt reported an optimal (or acceptable) solution.
    pub converged: bool,
    /// Ipopt's status (with the time limit or interruption that stopped it, if one did).
    pub status: String,
    /// What stopped the solve before Ipopt finished, if anything.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stopped: Option<Stop>,
    /// Numbers a reader wants first.
    pub summary: Summary,
    /// Joint work, impact losses and angular momentum (absent in files of older versions), as
    /// [`crate::analysis::analyze`] finds them.
    #[serde(default)]
    pub analysis: Analysis,
    /// Names of the problem coordinates.
    pub coordinates: Vec<String>,
    /// Names of the torque variables (the reduced joints).
    pub joints: Vec<String>,
    /// Names of the contact groups.
    pub groups: Vec<String>,
    /// The domains of the cycle.
    pub domains: Vec<DomainSolution>,
    /// The events, `events[d]` ending domain `d`.
    pub events: Vec<EventSolution>,
    /// The raw variable vector and multipliers, for an exact warm start of the same problem.
    pub raw: RawSolution,
}

/// Why a solve was stopped before Ipopt finished (the solution is then not converged).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Stop {
    /// The wall-clock time limit was reached.
    TimeLimit,
    /// The caller's cancellation flag was set (Ctrl-C on the command line).
    Interrupted,
}

/// Headline numbers of a solve.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Summary {
    /// Cost of transport.
    pub cost_of_transport: f64,
    /// Stride time, s.
    pub stride_time: f64,
    /// Duration of each domain, s.
    pub domain_durations: Vec<f64>,
    /// Duty factor of each contact group (stance time over stride).
    pub duty_factor: Vec<f64>,
    /// Mean duty factor over the groups.
    pub mean_duty_factor: f64,
    /// Ipopt iterations.
    pub iterations: usize,
    /// Seconds spent building the problem and the start point.
    pub setup_seconds: f64,
    /// Seconds spent inside Ipopt (its own linear algebra and logic).
    pub ipopt_seconds: f64,
    /// Seconds spent in our evaluations of values and derivatives.
    pub evaluation_seconds: f64,
    /// What gaitopt's KKT solver did inside Ipopt (part of `ipopt_seconds`); absent with MUMPS
    /// and in files of earlier versions.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub kkt: Option<crate::kkt::KktStatistics>,
    /// Largest violation of any constraint or bound.
    pub max_violation: f64,
    /// Largest violation per constraint family.
    pub violations: Vec<(String, f64)>,
    /// For each domain and joint, the largest `|r_j - B_j(s)|` over its points, rad.
    pub bezier_tracking: Vec<Vec<f64>>,
    /// Variables and constraints of the NLP.
    pub size: (usize, usize),
}

/// One domain of a solution.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DomainSolution {
    /// Name.
    pub name: String,
    /// Groups in stance.
    pub stance: Vec<String>,
    /// Duration, s.
    pub duration: f64,
    /// Bezier coefficients, one row of 6 per joint.
    pub bezier: Vec<Vec<f64>>,
    /// Joints whose polynomial is imposed (the others' rows are fits).
    pub bezier_imposed: Vec<String>,
    /// The points, knots and midpoints alternating.
    pub points: Vec<PointSolution>,
}

/// One collocation point.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PointSolution {
    /// Time since the start of the stride, s.
    pub t: f64,
    /// Phase in the domain, 0 to 1.
    pub s: f64,
    /// Coordinates.
    pub r: Vec<f64>,
    /// Velocities.
    pub rd: Vec<f64>,
    /// Accelerations.
    pub rdd: Vec<f64>,
    /// Torques, one per joint (each drives every motor of its joint).
    pub tau: Vec<f64>,
    /// Force of each stance group (the domain's stance order), N.
    pub forces: Vec<Vec<f64>>,
}

/// One event of a solution.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EventSolution {
    /// `touch_down` or `lift_off`.
    pub kind: String,
    /// Groups that land or lift.
    pub groups: Vec<String>,
    /// Impulse of each post-impact stance group, N s (touch-downs, and lift-offs under FROST's lift-off impact).
    pub impulses: Vec<Vec<f64>>,
}

/// Which iterate of an earlier solve a warm start begins from, when its variable vector fits.
///
/// Measured on the shipped problems (BENCHMARKS.md): for one neighbouring speed the kept iterate
/// saves about a fifth of the iterations (16 neighbours of the four gaits at 2 m/s: 259 against
/// 321; BG 2.0 -> 2.05 m/s 12 against 19) at the same optima; along the paper's study, where each
/// speed starts from the last, it saved 4.5 % of the warm iterations, lost two of 258 warm starts
/// and ended at a higher cost of transport on 11 of 181 gait-speed pairs, so continuations start
/// from the optimum.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum WarmStartPoint {
    /// The iterate the solve kept before its end (barrier parameter 1e-3, strictly inside the
    /// bounds), or the optimum when it kept none. At the optimum the active variables sit on
    /// their bounds, and Ipopt's push off them breaks the equality constraints (BG 2.0 -> 2.05
    /// m/s: constraint violation 63 at the start against 0.016 from the kept iterate).
    #[default]
    KeptIterate,
    /// The solve's optimum, with its multipliers.
    Optimum,
}

/// The NLP's own vectors.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawSolution {
    /// Variables.
    pub x: Vec<f64>,
    /// Multipliers of the lower bounds.
    pub z_lower: Vec<f64>,
    /// Multipliers of the upper bounds.
    pub z_upper: Vec<f64>,
    /// Constraint multipliers.
    pub lambda: Vec<f64>,
    /// An iterate of the solve from before the end, strictly inside the bounds: the start
    /// of a warm start (absent in files of older versions, and when the solve ended first).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub central: Option<CentralIterate>,
}

/// A solution file that could not be used.
#[derive(Debug, thiserror::Error)]
pub enum SolutionError {
    /// Reading or parsing failed.
    #[error("{file}: {reason}")]
    Read {
        /// The file.
        file: PathBuf,
        /// What went wrong.
        reason: String,
    },
    /// A field of the file is inconsistent with the rest of it.
    #[error("{file}: field `{field}`: {reason}")]
    Invalid {
        /// The file.
        file: PathBuf,
        /// Path of the field, e.g. `domains[1].points[4].r`.
        field: String,
        /// What is wrong.
        reason: String,
    },
    /// The solution does not fit the problem.
    #[error("{file}: cannot warm-start from it: {reason}")]
    Mismatch {
        /// The file.
        file: PathBuf,
        /// What does not fit.
        reason: String,
    },
}

/// Checks that [`write_atomically`] can write `path`, before the work that makes its content
/// (a solve): `path` is not a folder, its folder exists and takes a new file.
pub fn check_writable(path: &Path) -> std::io::Result<()> {
    if path.is_dir() {
        return Err(std::io::Error::other("is a folder"));
    }
    let probe = temporary_beside(path);
    std::fs::File::create(&probe)?;
    std::fs::remove_file(&probe)
}

/// Writes `bytes` to a temporary file in the folder of `path`, flushes it to disk, renames it
/// over `path` and flushes the folder: a reader sees the old file or the new one, never a part
/// of one, and the rename survives a power cut. gaitopt's one way of writing a file.
pub fn write_atomically(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    use std::io::Write;
    let temporary = temporary_beside(path);
    let written = (|| {
        let mut file = std::fs::File::create(&temporary)?;
        file.write_all(bytes)?;
        file.sync_all()?;
        std::fs::rename(&temporary, path)
    })();
    if written.is_err() {
        let _ = std::fs::remove_file(&temporary);
    }
    written?;
    let folder = path.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."));
    std::fs::File::open(folder)?.sync_all()
}

/// A temporary name in the folder of `path`: `.<name>.<pid>.tmp`.
fn temporary_beside(path: &Path) -> PathBuf {
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_else(|| "solution".into());
    path.with_file_name(format!(".{name}.{}.tmp", std::process::id()))
}

fn slice(x: &[f64], start: usize, n: usize) -> Vec<f64> {
    x[start..start + n].to_vec()
}

/// The summary block `gaitopt solve` prints: status, size, iterations, times, cost of transport,
/// durations, duty factors, violation and the joints' work.
impl std::fmt::Display for SolutionFile {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let s = &self.summary;
        writeln!(f, "status              {}{}", self.status, if self.converged { "" } else { "  (NOT CONVERGED)" })?;
        writeln!(f, "gait                {} at {} m/s", self.gait, self.speed)?;
        writeln!(f, "NLP size            {} variables, {} constraints", s.size.0, s.size.1)?;
        writeln!(f, "iterations          {}", s.iterations)?;
        writeln!(
            f,
            "wall time           {:.3} s = set-up {:.3} s + Ipopt {:.3} s + evaluations {:.3} s",
            s.setup_seconds + s.ipopt_seconds + s.evaluation_seconds,
            s.setup_seconds,
            s.ipopt_seconds,
            s.evaluation_seconds
        )?;
        if let Some(kkt) = &s.kkt {
            writeln!(
                f,
                "KKT systems         {} factorisations ({} redone for their inertia) {:.3} s, {} solves {:.3} s",
                kkt.factorizations, kkt.wrong_inertia, kkt.factor_seconds, kkt.solves, kkt.solve_seconds
            )?;
        }
        writeln!(f, "cost of transport   {:.4}", s.cost_of_transport)?;
        writeln!(f, "stride time         {:.4} s", s.stride_time)?;
        let durations: Vec<String> = self.domains.iter().map(|d| format!("{} {:.4}", d.name, d.duration)).collect();
        writeln!(f, "domain durations    {}", durations.join(", "))?;
        let duty: Vec<String> = self.groups.iter().zip(&s.duty_factor).map(|(g, d)| format!("{g} {d:.3}")).collect();
        writeln!(f, "duty factor         {} (mean {:.3})", duty.join(", "), s.mean_duty_factor)?;
        writeln!(f, "max violation       {:.2e}", s.max_violation)?;
        let a = &self.analysis;
        writeln!(f, "joint work (J)      stance +/-        swing +/-")?;
        for w in &a.joint_work {
            writeln!(
                f,
                "  {:<16} {:>7.2} {:>7.2}   {:>7.2} {:>7.2}",
                w.joint, w.stance_positive, w.stance_negative, w.swing_positive, w.swing_negative
            )?;
        }
        let losses: f64 = a.impact_losses.iter().sum();
        write!(f, "net motor work      {:.3} J, kinetic energy lost in impacts {:.3} J", a.net_work, losses)
    }
}

impl SolutionFile {
    /// Where this solution's problem file is, the one rule every reader follows: its `problem`
    /// path as written (absolute, or relative to the working folder) if that is a file, else
    /// relative to the folder of the solution file (`solution_path`) or of one of its parents;
    /// `None` when none is a file.
    pub fn problem_file(&self, solution_path: &Path) -> Option<PathBuf> {
        let written = &self.problem;
        let mut candidates = vec![written.clone()];
        if written.is_relative() {
            candidates.extend(solution_path.ancestors().skip(1).map(|dir| dir.join(written)));
        }
        candidates.into_iter().find(|c| c.is_file())
    }

    /// Reads a solution file and checks that its parts agree with each other (vector lengths,
    /// counts, durations); numbers that are not finite cannot be in JSON and fail to parse.
    pub fn load(path: &Path) -> Result<SolutionFile, SolutionError> {
        let read = |reason: String| SolutionError::Read { file: path.to_path_buf(), reason };
        let text = std::fs::read_to_string(path).map_err(|e| read(format!("cannot read: {e}")))?;
        let de = &mut serde_json::Deserializer::from_str(&text);
        let solution: SolutionFile = serde_path_to_error::deserialize(de).map_err(|e| {
            let inner = e.inner();
            let kind = if inner.is_eof() {
                "the file ends early (truncated?): "
            } else if inner.is_syntax() {
                "malformed JSON: "
            } else {
                ""
            };
            let reason = match inner.classify() {
                serde_json::error::Category::Data if inner.to_string().contains("null") => {
                    format!("{inner} (a number that was not finite, NaN or infinity, is written as null)")
                }
                _ => format!("{kind}{inner}"),
            };
            read(format!("field `{}`: {reason}", e.path()))
        })?;
        solution.check().map_err(|(field, reason)| SolutionError::Invalid {
            file: path.to_path_buf(),
            field,
            reason,
        })?;
        Ok(solution)
    }

    /// The file's own consistency: every point's vectors as long as the coordinate and joint
    /// lists, a force per stance group, impulses of the force's size, positive durations, the
    /// multipliers (and those of a kept iterate) as long as their vectors.
    fn check(&self) -> Result<(), (String, String)> {
        let err = |field: String, reason: String| Err((field, reason));
        if !(self.speed.is_finite() && self.speed > 0.0) {
            return err("speed".into(), format!("must be positive, got {}", self.speed));
        }
        if self.domains.len() < 2 || self.domains.len() > crate::problem::MAX_DOMAINS {
            let max = crate::problem::MAX_DOMAINS;
            return err("domains".into(), format!("has {} domains; a gait has 2 to {max}", self.domains.len()));
        }
        if self.events.len() != self.domains.len() {
            return err(
                "events".into(),
                format!("has {} events for {} domains (one ends each domain)", self.events.len(), self.domains.len()),
            );
        }
        let (n, m) = (self.coordinates.len(), self.joints.len());
        let max_points = 2 * crate::problem::MAX_INTERVALS_PER_DOMAIN + 1;
        let mut force_dim = None;
        let mut same_force_dim = |field: String, f: &[f64]| match force_dim {
            None => {
                force_dim = Some(f.len());
                Ok(())
            }
            Some(k) if k == f.len() => Ok(()),
            Some(k) => Err((field, format!("has {} components, other forces {k}", f.len()))),
        };
        for (d, domain) in self.domains.iter().enumerate() {
            let at = |f: &str| format!("domains[{d}].{f}");
            if !(domain.duration.is_finite() && domain.duration > 0.0) {
                return err(at("duration"), format!("must be positive, got {}", domain.duration));
            }
            if domain.points.len() < 3 || domain.points.len() % 2 == 0 || domain.points.len() > max_points {
                return err(
                    at("points"),
                    format!("has {} points; expected an odd number from 3 to {max_points}", domain.points.len()),
                );
            }
            if domain.bezier.len() != m || domain.bezier.iter().any(|row| row.len() != bezier::COEFFICIENTS) {
                return err(at("bezier"), format!("expected {m} rows (one per joint) of {}", bezier::COEFFICIENTS));
            }
            for (k, p) in domain.points.iter().enumerate() {
                let at = |f: &str| format!("domains[{d}].points[{k}].{f}");
                for (name, v, want, what) in [
                    ("r", &p.r, n, "coordinate"),
                    ("rd", &p.rd, n, "coordinate"),
                    ("rdd", &p.rdd, n, "coordinate"),
                    ("tau", &p.tau, m, "joint"),
                ] {
                    if v.len() != want {
                        return err(at(name), format!("has {} entries, expected {want} (one per {what})", v.len()));
                    }
                }
                if p.forces.len() != domain.stance.len() {
                    return err(
                        at("forces"),
                        format!("has {} forces for {} stance groups", p.forces.len(), domain.stance.len()),
                    );
                }
                for (i, f) in p.forces.iter().enumerate() {
                    same_force_dim(at(&format!("forces[{i}]")), f)?;
                }
            }
        }
        for (e, event) in self.events.iter().enumerate() {
            for (i, f) in event.impulses.iter().enumerate() {
                same_force_dim(format!("events[{e}].impulses[{i}]"), f)?;
            }
        }
        let raw = &self.raw;
        for (name, v) in [("raw.z_lower", &raw.z_lower), ("raw.z_upper", &raw.z_upper)] {
            if v.len() != raw.x.len() {
                return err(name.into(), format!("has {} entries, raw.x has {}", v.len(), raw.x.len()));
            }
        }
        if let Some(c) = &raw.central {
            for (name, v, like, len) in [
                ("raw.central.x", &c.x, "raw.x", raw.x.len()),
                ("raw.central.z_lower", &c.z_lower, "raw.x", raw.x.len()),
                ("raw.central.z_upper", &c.z_upper, "raw.x", raw.x.len()),
                ("raw.central.lambda", &c.lambda, "raw.lambda", raw.lambda.len()),
            ] {
                if v.len() != len {
                    return err(name.into(), format!("has {} entries, {like} has {len}", v.len()));
                }
            }
        }
        Ok(())
    }

    /// Writes it as pretty JSON, atomically (see [`write_atomically`]).
    pub fn save(&self, path: &Path) -> std::io::Result<()> {
        let text = serde_json::to_string_pretty(self).map_err(std::io::Error::other)?;
        write_atomically(path, text.as_bytes())
    }

    /// Builds the structured solution from the NLP's vectors; `summary` is filled by the caller.
    #[allow(clippy::too_many_arguments)]
    pub fn from_vectors(
        problem: &Path,
        speed: f64,
        robot: &Robot,
        gait: &Gait,
        layout: &Layout,
        bezier_joints: &[Vec<usize>],
        raw: RawSolution,
        status: String,
        converged: bool,
    ) -> SolutionFile {
        let x = &raw.x;
        let (n, m, fd) = (layout.dim, layout.joints, layout.force_dim);
        let joint_names: Vec<String> = robot.map.joints().iter().map(|j| robot.map.names()[j.coord].clone()).collect();
        let group_names: Vec<String> = gait.groups.iter().map(|g| g.name.clone()).collect();
        let mut t0 = 0.0;
        let mut domains = Vec::new();
        for (d, domain) in gait.domains.iter().enumerate() {
            let vars = &layout.domains[d];
            let duration = x[vars.duration];
            let last = vars.points.len() - 1;
            let points = vars
                .points
                .iter()
                .enumerate()
                .map(|(k, p)| {
                    let s = k as f64 / last as f64;
                    PointSolution {
                        t: t0 + s * duration,
                        s,
                        r: slice(x, p.r, n),
                        rd: slice(x, p.rd, n),
                        rdd: slice(x, p.rdd, n),
                        tau: slice(x, p.tau, m),
                        forces: p.forces.iter().map(|&f| slice(x, f, fd)).collect(),
                    }
                })
                .collect();
            domains.push(DomainSolution {
                name: domain.name.clone(),
                stance: domain.stance.iter().map(|&g| group_names[g].clone()).collect(),
                duration,
                bezier: (0..m)
                    .map(|j| {
                        let coord = robot.map.joints()[j].coord;
                        let phases: Vec<f64> = (0..=last).map(|k| k as f64 / last as f64).collect();
                        let series = |start: fn(&PointVars) -> usize| -> Vec<f64> {
                            vars.points.iter().map(|p| x[start(p) + coord]).collect()
                        };
                        if bezier_joints[d].contains(&j) {
                            let first = &vars.points[0];
                            bezier::coefficients(
                                x[first.r + coord],
                                x[first.rd + coord],
                                duration,
                                &phases,
                                &series(|p| p.rdd),
                            )
                            .0
                            .to_vec()
                        } else {
                            bezier::fit(&phases, &series(|p| p.r)).0.to_vec()
                        }
                    })
                    .collect(),
                bezier_imposed: bezier_joints[d].iter().map(|&j| joint_names[j].clone()).collect(),
                points,
            });
            t0 += duration;
        }
        let events = gait
            .events
            .iter()
            .zip(&layout.events)
            .map(|(e, vars)| EventSolution {
                kind: match e.kind {
                    EventKind::TouchDown => "touch_down".into(),
                    EventKind::LiftOff => "lift_off".into(),
                },
                groups: e.groups.iter().map(|&g| group_names[g].clone()).collect(),
                impulses: vars.impulses.iter().map(|&i| slice(x, i, fd)).collect(),
            })
            .collect();
        SolutionFile {
            problem: problem.to_path_buf(),
            gait: gait.name.clone(),
            speed,
            converged,
            status,
            stopped: None,
            summary: Summary::default(),
            analysis: Analysis::default(),
            coordinates: robot.map.names().to_vec(),
            joints: joint_names,
            groups: group_names,
            domains,
            events,
            raw,
        }
    }

    /// A start point for a problem of the same gait, resampled by phase where the node counts
    /// differ, and rotated when the problem's cycle starts at another of its domains (forward
    /// positions then shifted so that the start is at the new first point); multipliers come
    /// along only when the variable vectors line up exactly, and then `point` says which iterate
    /// of the earlier solve is the start.
    pub fn warm_start(
        &self,
        file: &Path,
        gait: &Gait,
        layout: &Layout,
        point: WarmStartPoint,
    ) -> Result<(Vec<f64>, Option<RawSolution>), SolutionError> {
        let mismatch = |reason: String| SolutionError::Mismatch { file: file.to_path_buf(), reason };
        if self.domains.len() != gait.domains.len() {
            return Err(mismatch(format!(
                "it is a solution of gait `{}` with {} domains, the problem's gait `{}` has {}",
                self.gait,
                self.domains.len(),
                gait.name,
                gait.domains.len()
            )));
        }
        let stance_of =
            |d: usize| -> Vec<String> { gait.domains[d].stance.iter().map(|&g| gait.groups[g].name.clone()).collect() };
        let n = gait.domains.len();
        // The problem's cycle may start at another domain of the same cycle (the authors' BG
        // starts at R): old domain `(d + rotation) % n` is the problem's domain `d`.
        let rotation = (0..n).find(|&k| (0..n).all(|d| self.domains[(d + k) % n].stance == stance_of(d)));
        let Some(rotation) = rotation else {
            let d = (0..n).find(|&d| self.domains[d].stance != stance_of(d)).unwrap_or(0);
            return Err(mismatch(format!(
                "domain {d} of gait `{}` has stance {:?}, the problem's gait `{}` {:?} (nor does any rotation of \
                 its cycle match)",
                self.gait,
                self.domains[d].stance,
                gait.name,
                stance_of(d)
            )));
        };
        for (d, old) in self.domains.iter().enumerate() {
            let ok = old.points.iter().all(|p| {
                p.r.len() == layout.dim
                    && p.rd.len() == layout.dim
                    && p.rdd.len() == layout.dim
                    && p.tau.len() == layout.joints
                    && p.forces.iter().all(|f| f.len() == layout.force_dim)
            });
            if !ok || old.points.len() < 2 || old.bezier.len() != layout.joints {
                return Err(mismatch(format!(
                    "domain {d} has points or coefficients of the wrong size (the problem has {} coordinates, \
                     {} joints, forces of {})",
                    layout.dim, layout.joints, layout.force_dim
                )));
            }
        }
        for (e, new) in layout.events.iter().enumerate() {
            let old = &self.events[(e + rotation) % n];
            // A lift-off's impulses (FROST's lift-off impact) may be on one side only: they are
            // dropped, or fitted by the caller.
            let lift_off = self.events[(e + rotation) % n].kind == "lift_off";
            let counts_differ = old.impulses.len() != new.impulses.len();
            let one_side_only = lift_off && (old.impulses.is_empty() || new.impulses.is_empty());
            if (counts_differ && !one_side_only) || old.impulses.iter().any(|i| i.len() != layout.force_dim) {
                return Err(mismatch(format!(
                    "event {e} has {} impulses, the problem {} of {} components",
                    old.impulses.len(),
                    new.impulses.len(),
                    layout.force_dim
                )));
            }
        }
        let raw_fits = self.raw.x.len() == layout.len
            && self.raw.z_lower.len() == layout.len
            && self.raw.z_upper.len() == layout.len;
        if raw_fits && rotation == 0 && self.same_nodes(gait) {
            let raw = &self.raw;
            // (a kept iterate has the optimum's lengths: `load` checks them)
            let start = match raw.central.as_ref().filter(|_| point == WarmStartPoint::KeptIterate) {
                Some(c) => RawSolution {
                    x: c.x.clone(),
                    z_lower: c.z_lower.clone(),
                    z_upper: c.z_upper.clone(),
                    lambda: c.lambda.clone(),
                    central: None,
                },
                None => RawSolution { central: None, ..raw.clone() },
            };
            return Ok((start.x.clone(), Some(start)));
        }
        // Forward positions move with the rotation: the problem's stride starts where old domain
        // `rotation` starts, and the old domains before it come one stride later.
        let x_coord = self.coordinates.iter().position(|c| c == "x");
        let x_at = |d: usize, k: usize| x_coord.map_or(0.0, |c| self.domains[d].points[k].r[c]);
        let last_domain = &self.domains[n - 1];
        let stride = x_at(n - 1, last_domain.points.len() - 1) - x_at(0, 0);
        let x0 = x_at(rotation, 0);
        let mut x = vec![0.0; layout.len];
        for (d, vars) in layout.domains.iter().enumerate() {
            let od = (d + rotation) % n;
            let old = &self.domains[od];
            x[vars.duration] = old.duration;
            let last = vars.points.len() - 1;
            let shift = if od < rotation { stride - x0 } else { -x0 };
            for (k, p) in vars.points.iter().enumerate() {
                resample_point(old, k as f64 / last as f64, p, &mut x);
                if let Some(c) = x_coord.filter(|_| rotation > 0) {
                    x[p.r + c] += shift;
                }
            }
        }
        for (e, new) in layout.events.iter().enumerate() {
            let old = &self.events[(e + rotation) % n];
            for (imp, value) in new.impulses.iter().zip(&old.impulses) {
                x[*imp..*imp + value.len()].copy_from_slice(value);
            }
        }
        Ok((x, None))
    }

    fn same_nodes(&self, gait: &Gait) -> bool {
        self.domains.iter().zip(&gait.domains).all(|(o, n)| o.points.len() == 2 * n.intervals + 1)
    }
}

/// Linear interpolation of an old domain's points at phase `s` into the new point's variables
/// (the power slacks are left for the caller to rebuild).
fn resample_point(old: &DomainSolution, s: f64, p: &PointVars, x: &mut [f64]) {
    let last = old.points.len() - 1;
    let u = s * last as f64;
    let i = (u.floor() as usize).min(last - 1);
    let w = u - i as f64;
    let (a, b) = (&old.points[i], &old.points[i + 1]);
    let mix = |va: &[f64], vb: &[f64], start: usize, x: &mut [f64]| {
        for (c, (ya, yb)) in va.iter().zip(vb).enumerate() {
            x[start + c] = ya * (1.0 - w) + yb * w;
        }
    };
    mix(&a.r, &b.r, p.r, x);
    mix(&a.rd, &b.rd, p.rd, x);
    mix(&a.rdd, &b.rdd, p.rdd, x);
    mix(&a.tau, &b.tau, p.tau, x);
    for (k, &f) in p.forces.iter().enumerate() {
        mix(&a.forces[k], &b.forces[k], f, x);
    }
}

/// Work of one joint over the stride, summed over the motors it drives, J.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JointWork {
    /// The joint (reduced coordinate) name.
    pub joint: String,
    /// Positive work while its leg is on the ground.
    pub stance_positive: f64,
    /// Negative work while its leg is on the ground (a negative number).
    pub stance_negative: f64,
    /// Positive work while its leg swings.
    pub swing_positive: f64,
    /// Negative work while its leg swings (a negative number).
    pub swing_negative: f64,
}

/// Angular momentum about the centre of mass, pitch (y) axis, N m s, at every point of a domain.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DomainMomentum {
    /// Domain name.
    pub domain: String,
    /// Time of each point, s.
    pub t: Vec<f64>,
    /// The whole body.
    pub total: Vec<f64>,
    /// The torso (the root body).
    pub torso: Vec<f64>,
    /// Each contact group's legs, in group order.
    pub groups: Vec<Vec<f64>>,
}

/// The analysis of a solution.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Analysis {
    /// Per joint.
    pub joint_work: Vec<JointWork>,
    /// Net work of all motors over the stride, J.
    pub net_work: f64,
    /// Kinetic energy lost in each touch-down's impact, J (positive when lost).
    pub impact_losses: Vec<f64>,
    /// Per domain.
    pub angular_momentum: Vec<DomainMomentum>,
}
