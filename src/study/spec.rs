//! The study file: which gaits (problem files), which speeds, how many starts of which kind, the
//! solver option sets and the budgets; its validation and the speed grid it describes.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::problem::Problem;

/// A study that could not be read, started, resumed or written.
#[derive(Debug, thiserror::Error)]
pub enum StudyError {
    /// The file could not be read.
    #[error("{file}: cannot read the study file: {reason}")]
    Read {
        /// The file.
        file: PathBuf,
        /// The cause.
        reason: String,
    },
    /// A field is missing, malformed or out of range.
    #[error("{file}: field `{field}`: {reason}")]
    Field {
        /// The file.
        file: PathBuf,
        /// Path of the offending field, e.g. `budget.warm.max_iterations`.
        field: String,
        /// What is wrong.
        reason: String,
    },
    /// A file of the study directory could not be read or written.
    #[error("{file}: {reason}")]
    Io {
        /// The file.
        file: PathBuf,
        /// What went wrong.
        reason: String,
    },
    /// The study directory holds something this run must not continue.
    #[error("{dir}: {reason}")]
    Refused {
        /// The study directory.
        dir: PathBuf,
        /// Why, and what to do.
        reason: String,
    },
}

/// The study file as written (paths relative to the study file).
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StudyFile {
    /// Free text.
    #[serde(default)]
    pub description: String,
    /// Gait name -> its problem file (the speed in the file is replaced by the grid's).
    pub gaits: BTreeMap<String, PathBuf>,
    /// The speed grid.
    pub speeds: SpeedGrid,
    /// The speed every gait's continuation starts from (a grid speed), m/s.
    pub seed_speed: f64,
    /// Cold starts per speed, `K`. Cold start `k` uses heuristic guess `k` and option set
    /// `cold_option_sets[k % S]` (`S` option sets); guess 0 is the problem file's own, the others
    /// vary its durations and heights with a deterministic seed.
    pub cold_starts: usize,
    /// After this many speeds in a row where no cold or outward start was usable, the speeds
    /// farther from the seed are not tried (they could not join the feasible range); 0 (the
    /// default) tries every speed.
    #[serde(default)]
    pub give_up_after: usize,
    /// Named sets of Ipopt options applied on top of the problem file's.
    pub option_sets: BTreeMap<String, BTreeMap<String, serde_json::Value>>,
    /// The option set of the warm starts (default: the first name in `cold_option_sets`).
    #[serde(default)]
    pub warm_option_set: Option<String>,
    /// The option sets cold starts cycle through (default: every set, by name).
    #[serde(default)]
    pub cold_option_sets: Vec<String>,
    /// Limits per start.
    pub budget: Budgets,
    /// Whether a start that converges but fails verification is solved once more on a grid
    /// twice as fine (default true; false keeps every start on its problem file's grid, as a
    /// study of given numerical settings needs).
    #[serde(default = "refine_by_default")]
    pub refine_unverified: bool,
    /// The authors' library for comparison (read by the report, not by the study).
    #[serde(default)]
    pub reference_library: Option<PathBuf>,
}

fn refine_by_default() -> bool {
    true
}

/// `from`, `to`, `step` in m/s.
#[derive(Clone, Copy, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SpeedGrid {
    /// First speed, m/s.
    pub from: f64,
    /// Last speed, m/s (included when on the grid).
    pub to: f64,
    /// Step, m/s (at least 0.01: speeds are named with two decimals).
    pub step: f64,
}

/// Limits of warm and cold starts.
#[derive(Clone, Copy, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Budgets {
    /// A start from a neighbouring speed's solution.
    pub warm: Budget,
    /// A start from a heuristic guess.
    pub cold: Budget,
}

/// Limits of one start.
#[derive(Clone, Copy, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Budget {
    /// Ipopt iterations.
    pub max_iterations: usize,
    /// Wall-clock seconds of the solve (`SolveOptions::time_limit`; the study also stops a
    /// worker that takes three times as long, plus a minute).
    pub max_seconds: f64,
}

/// A validated study: the file, its text, its problems loaded and its grid.
#[derive(Clone, Debug)]
pub struct Study {
    /// Where it was read from.
    pub path: PathBuf,
    /// The text as read (copied into the study directory).
    pub text: String,
    /// The file's content.
    pub file: StudyFile,
    /// Gaits in order, each with its problem (paths resolved) and the problem file's text.
    pub gaits: Vec<StudyGait>,
    /// The speed grid, m/s.
    pub speeds: Vec<f64>,
    /// Index of the seed speed in `speeds`.
    pub seed: usize,
    /// The option set of warm starts.
    pub warm_option_set: String,
    /// The option sets cold starts cycle through.
    pub cold_option_sets: Vec<String>,
}

/// One gait of a study.
#[derive(Clone, Debug)]
pub struct StudyGait {
    /// The name the study gives it (folder name in the output).
    pub name: String,
    /// Its problem.
    pub problem: Problem,
    /// The problem file's text (to detect a change).
    pub text: String,
}

/// The speed's name in file names: two decimals, e.g. `2.00`.
pub fn speed_label(speed: f64) -> String {
    format!("{speed:.2}")
}

impl Study {
    /// Reads and validates a study file and the problem files it names.
    pub fn load(path: &Path) -> Result<Study, StudyError> {
        let read = |reason: String| StudyError::Read { file: path.to_path_buf(), reason };
        let text = std::fs::read_to_string(path).map_err(|e| read(e.to_string()))?;
        let field =
            |field: &str, reason: String| StudyError::Field { file: path.to_path_buf(), field: field.into(), reason };
        let de = &mut serde_json::Deserializer::from_str(&text);
        let file: StudyFile =
            serde_path_to_error::deserialize(de).map_err(|e| field(&e.path().to_string(), e.inner().to_string()))?;
        if file.gaits.is_empty() {
            return Err(field("gaits", "names no gait".into()));
        }
        let base = path.parent().unwrap_or(Path::new(""));
        let mut gaits = Vec::new();
        for (name, problem) in &file.gaits {
            if name.is_empty() || !name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-') {
                return Err(field("gaits", format!("`{name}` is not a usable folder name (letters, digits, _ and -)")));
            }
            let problem_path = base.join(problem);
            let text = std::fs::read_to_string(&problem_path)
                .map_err(|e| field(&format!("gaits.{name}"), format!("cannot read {}: {e}", problem_path.display())))?;
            let problem =
                Problem::from_json(&text, &problem_path).map_err(|e| field(&format!("gaits.{name}"), e.to_string()))?;
            gaits.push(StudyGait { name: name.clone(), problem, text });
        }
        let g = file.speeds;
        if !(g.from.is_finite() && g.to.is_finite() && g.from > 0.0 && g.to >= g.from) {
            return Err(field("speeds", format!("needs 0 < from <= to, got from {} to {}", g.from, g.to)));
        }
        if !(g.step.is_finite() && g.step >= 0.01 - 1e-12) {
            return Err(field("speeds.step", format!("must be at least 0.01 m/s, got {}", g.step)));
        }
        let count = ((g.to - g.from) / g.step + 1e-9).floor() as usize + 1;
        let speeds: Vec<f64> = (0..count).map(|i| ((g.from + g.step * i as f64) * 1e9).round() / 1e9).collect();
        let seed = speeds
            .iter()
            .position(|v| (v - file.seed_speed).abs() < 0.25 * g.step)
            .ok_or_else(|| field("seed_speed", format!("{} m/s is not a speed of the grid", file.seed_speed)))?;
        if file.option_sets.is_empty() {
            return Err(field("option_sets", "needs at least one set (`{}` is the problem files' own options)".into()));
        }
        for (set, options) in &file.option_sets {
            for (name, value) in options {
                if !(value.is_string() || value.is_number()) {
                    return Err(field(
                        &format!("option_sets.{set}.{name}"),
                        format!("must be a string or a number, got {value}"),
                    ));
                }
            }
        }
        let known = |name: &String, at: &str| {
            if file.option_sets.contains_key(name) {
                Ok(())
            } else {
                Err(field(at, format!("names the option set `{name}`, which `option_sets` lacks")))
            }
        };
        let cold_option_sets = if file.cold_option_sets.is_empty() {
            file.option_sets.keys().cloned().collect()
        } else {
            file.cold_option_sets.clone()
        };
        for name in &cold_option_sets {
            known(name, "cold_option_sets")?;
        }
        let warm_option_set = file.warm_option_set.clone().unwrap_or_else(|| cold_option_sets[0].clone());
        known(&warm_option_set, "warm_option_set")?;
        for (name, b) in [("warm", file.budget.warm), ("cold", file.budget.cold)] {
            if b.max_iterations == 0 {
                return Err(field(&format!("budget.{name}.max_iterations"), "must be at least 1".into()));
            }
            if !(b.max_seconds.is_finite() && b.max_seconds > 0.0) {
                return Err(field(
                    &format!("budget.{name}.max_seconds"),
                    format!("must be positive, got {}", b.max_seconds),
                ));
            }
        }
        Ok(Study { path: path.to_path_buf(), text, file, gaits, speeds, seed, warm_option_set, cold_option_sets })
    }
}
