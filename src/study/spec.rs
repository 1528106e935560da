//! The study file: which gaits (problem files), which speeds, how many starts of which kind, the
//! solver option sets and the budgets; its validation and the speed grid it describes.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::plan::ColdStarts;
use crate::model::{ModelChange, ModelError};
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
    /// Design variants, by name: the model changes each applies after the problem file's own
    /// `model_changes` (default: one variant, `nominal`, without changes). A variant named
    /// `nominal` must change nothing.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub variants: Option<BTreeMap<String, Vec<ModelChange>>>,
    /// Gait name -> the variants it runs on (default: a gait not named here runs on every variant).
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub gait_variants: BTreeMap<String, Vec<String>>,
    /// Gait name -> variant name -> the problem file that gait runs on that variant instead of
    /// the one in `gaits` (default: none), for a design whose reference was solved with another
    /// version of a problem (the authors' shifted BE libraries).
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub variant_problems: BTreeMap<String, BTreeMap<String, PathBuf>>,
    /// The speed grid.
    pub speeds: SpeedGrid,
    /// The speed every gait's continuation starts from (a grid speed), m/s.
    pub seed_speed: f64,
    /// Gait name -> the speed its continuation starts from instead of `seed_speed` (a grid
    /// speed), for a gait whose range does not hold `seed_speed` (default: none).
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub seed_speeds: BTreeMap<String, f64>,
    /// Cold starts per speed, `K`. Cold start `k` uses heuristic guess `k` and option set
    /// `cold_option_sets[k % S]` (`S` option sets); guess 0 is the problem file's own, the others
    /// vary its durations and heights with a deterministic seed.
    pub cold_starts: usize,
    /// The seed speed and every `n`-th speed from it get the cold starts; the speeds between are
    /// reached by warm starts alone (default 1: every speed), for a study whose cold starts cost
    /// many times its warm ones (the 3-D gaits).
    #[serde(default = "every_speed")]
    pub cold_start_every: usize,
    /// After this many speeds in a row where no cold or outward start was usable, the speeds
    /// farther from the seed are not tried (they could not join the feasible range); with
    /// `cold_start_every` above 1 the count is of speeds with cold starts, every speed between
    /// them without a usable start too; 0 (the default) tries every speed.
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

fn every_speed() -> usize {
    1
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

/// Limits of warm and cold starts: Ipopt iterations, so that what a study finds does not depend
/// on the machine's speed; the wall clock only guards against a hung solve.
#[derive(Clone, Copy, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Budgets {
    /// A start from a neighbouring speed's solution.
    pub warm: Budget,
    /// A start from a heuristic guess.
    pub cold: Budget,
    /// Wall-clock seconds after which one solve of a start is stopped as hung: set it well above
    /// what the iteration budgets need (some ten times), so that it never decides an outcome.
    /// A start it stops is marked `hang_guard` in `starts.csv` and its status says so. The study
    /// also stops a worker that runs twice as long plus a minute (two solves: the first and the
    /// refined one).
    pub hang_guard_seconds: f64,
}

/// The limit of one start.
#[derive(Clone, Copy, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Budget {
    /// Ipopt iterations.
    pub max_iterations: usize,
    /// No longer read: written only by study files of earlier versions, refused with a message.
    #[serde(default, skip_serializing)]
    pub max_seconds: Option<serde::de::IgnoredAny>,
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
    /// Index of the study's seed speed (`seed_speed`) in `speeds`.
    pub seed: usize,
    /// The option set of warm starts.
    pub warm_option_set: String,
    /// The option sets cold starts cycle through.
    pub cold_option_sets: Vec<String>,
}

/// One gait of a study on one of its design variants.
#[derive(Clone, Debug)]
pub struct StudyGait {
    /// The folder of its files in the study directory, and its name in progress and summaries:
    /// the gait's name on the `nominal` variant, `<gait>.<variant>` on the others.
    pub folder: String,
    /// The gait's name in the study.
    pub gait: String,
    /// The variant's name (`nominal` when the study names none).
    pub variant: String,
    /// Index of its seed speed in the grid (`seed_speeds`, else `seed_speed`).
    pub seed: usize,
    /// Its problem, with the variant's changes appended to the problem file's `model_changes`.
    pub problem: Problem,
    /// The problem file's text (to detect a change).
    pub text: String,
}

/// The variant of a study that names none, and the name of the unchanged robot.
pub const NOMINAL: &str = "nominal";

/// The folder of a gait on a variant: [`StudyGait::folder`].
pub fn folder_name(gait: &str, variant: &str) -> String {
    if variant == NOMINAL {
        gait.to_string()
    } else {
        format!("{gait}.{variant}")
    }
}

/// Whether a name of the study file can name a folder (letters, digits, `_` and `-`).
fn usable_name(name: &str) -> bool {
    !name.is_empty() && name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
}

fn read_text(path: &Path) -> Result<String, StudyError> {
    std::fs::read_to_string(path).map_err(|e| StudyError::Read { file: path.to_path_buf(), reason: e.to_string() })
}

impl StudyFile {
    /// Reads a study file as written (its fields typed, nothing it names loaded or checked).
    pub fn read(path: &Path) -> Result<StudyFile, StudyError> {
        Self::parse(&read_text(path)?, path)
    }

    /// Parses the text of a study file (`path` names it in errors).
    pub fn parse(text: &str, path: &Path) -> Result<StudyFile, StudyError> {
        let de = &mut serde_json::Deserializer::from_str(text);
        serde_path_to_error::deserialize(de).map_err(|e| StudyError::Field {
            file: path.to_path_buf(),
            field: e.path().to_string(),
            reason: e.inner().to_string(),
        })
    }

    /// Every (gait, variant) the study runs, gaits by name, each one's `nominal` variant first
    /// and then the others by name; `Err((field, reason))` for a variant or gait that is not there.
    pub fn runs(&self) -> Result<Vec<(String, String)>, (String, String)> {
        let variants: Vec<String> = match &self.variants {
            None => vec![NOMINAL.to_string()],
            Some(v) => {
                let mut names: Vec<String> = v.keys().cloned().collect();
                names.sort_by_key(|n| n != NOMINAL);
                names
            }
        };
        for (gait, chosen) in &self.gait_variants {
            if !self.gaits.contains_key(gait) {
                return Err((format!("gait_variants.{gait}"), format!("`gaits` has no gait `{gait}`")));
            }
            if chosen.is_empty() {
                return Err((format!("gait_variants.{gait}"), "names no variant".into()));
            }
            if let Some(v) = chosen.iter().find(|v| !variants.contains(v)) {
                return Err((format!("gait_variants.{gait}"), format!("`variants` has no variant `{v}`")));
            }
        }
        let mut runs = Vec::new();
        for gait in self.gaits.keys() {
            for variant in &variants {
                if self.gait_variants.get(gait).is_none_or(|chosen| chosen.contains(variant)) {
                    runs.push((gait.clone(), variant.clone()));
                }
            }
        }
        Ok(runs)
    }
}

/// The speed's name in file names: two decimals, e.g. `2.00`.
pub fn speed_label(speed: f64) -> String {
    format!("{speed:.2}")
}

impl Study {
    /// Which speeds get cold starts, and how many (`cold_starts`, `cold_start_every`).
    pub fn cold_starts(&self) -> ColdStarts {
        ColdStarts { per_speed: self.file.cold_starts, every: self.file.cold_start_every }
    }

    /// Reads and validates a study file and the problem files it names.
    pub fn load(path: &Path) -> Result<Study, StudyError> {
        let text = read_text(path)?;
        let file = StudyFile::parse(&text, path)?;
        let field =
            |field: &str, reason: String| StudyError::Field { file: path.to_path_buf(), field: field.into(), reason };
        if file.gaits.is_empty() {
            return Err(field("gaits", "names no gait".into()));
        }
        if file.cold_starts == 0 {
            return Err(field("cold_starts", "must be at least 1 (the seed speed starts cold)".into()));
        }
        if file.cold_start_every == 0 {
            return Err(field("cold_start_every", "must be at least 1 (1: cold starts at every speed)".into()));
        }
        if let Some(name) = file.gaits.keys().find(|n| !usable_name(n)) {
            return Err(field("gaits", format!("`{name}` is not a usable folder name (letters, digits, _ and -)")));
        }
        let variants = file.variants.clone().unwrap_or_else(|| BTreeMap::from([(NOMINAL.to_string(), Vec::new())]));
        if variants.is_empty() {
            return Err(field("variants", "names no variant (leave the field out for the nominal robot only)".into()));
        }
        if let Some(name) = variants.keys().find(|n| !usable_name(n)) {
            return Err(field("variants", format!("`{name}` is not a usable name (letters, digits, _ and -)")));
        }
        if variants.get(NOMINAL).is_some_and(|changes| !changes.is_empty()) {
            return Err(field(
                "variants.nominal",
                "`nominal` names the unchanged robot: give the changed one another name".into(),
            ));
        }
        let runs = file.runs().map_err(|(at, reason)| field(&at, reason))?;
        let g = file.speeds;
        if !(g.from.is_finite() && g.to.is_finite() && g.from > 0.0 && g.to >= g.from) {
            return Err(field("speeds", format!("needs 0 < from <= to, got from {} to {}", g.from, g.to)));
        }
        if !(g.step.is_finite() && g.step >= 0.01 - 1e-12) {
            return Err(field("speeds.step", format!("must be at least 0.01 m/s, got {}", g.step)));
        }
        let count = ((g.to - g.from) / g.step + 1e-9).floor() as usize + 1;
        let speeds: Vec<f64> = (0..count).map(|i| ((g.from + g.step * i as f64) * 1e9).round() / 1e9).collect();
        let grid_index = |speed: f64, at: &str| {
            speeds
                .iter()
                .position(|v| (v - speed).abs() < 0.25 * g.step)
                .ok_or_else(|| field(at, format!("{speed} m/s is not a speed of the grid")))
        };
        let seed = grid_index(file.seed_speed, "seed_speed")?;
        let mut seeds = BTreeMap::new();
        for (gait, &speed) in &file.seed_speeds {
            if !file.gaits.contains_key(gait) {
                return Err(field(&format!("seed_speeds.{gait}"), format!("`gaits` has no gait `{gait}`")));
            }
            seeds.insert(gait.clone(), grid_index(speed, &format!("seed_speeds.{gait}"))?);
        }
        let base = path.parent().unwrap_or(Path::new(""));
        let read_problem = |at: &str, problem: &Path| {
            let problem_path = base.join(problem);
            let text = std::fs::read_to_string(&problem_path)
                .map_err(|e| field(at, format!("cannot read {}: {e}", problem_path.display())))?;
            let problem = Problem::from_json(&text, &problem_path).map_err(|e| field(at, e.to_string()))?;
            Ok::<_, StudyError>((problem, text))
        };
        // (gait, variant) -> its problem; variant "" is the gait's problem in `gaits`.
        let mut problems = BTreeMap::new();
        for (name, problem) in &file.gaits {
            problems.insert((name.clone(), String::new()), read_problem(&format!("gaits.{name}"), problem)?);
        }
        let all_variants: Vec<String> = variants.keys().cloned().collect();
        for (gait, by_variant) in &file.variant_problems {
            let at = format!("variant_problems.{gait}");
            if !file.gaits.contains_key(gait) {
                return Err(field(&at, format!("`gaits` has no gait `{gait}`")));
            }
            for (variant, problem) in by_variant {
                if !all_variants.contains(variant) {
                    return Err(field(&format!("{at}.{variant}"), format!("`variants` has no variant `{variant}`")));
                }
                let loaded = read_problem(&format!("{at}.{variant}"), problem)?;
                if loaded.0.gait().name != problems[&(gait.clone(), String::new())].0.gait().name {
                    return Err(field(
                        &format!("{at}.{variant}"),
                        format!("its gait `{}` is not the gait of `gaits.{gait}`", loaded.0.gait().name),
                    ));
                }
                problems.insert((gait.clone(), variant.clone()), loaded);
            }
        }
        let mut gaits = Vec::new();
        for (gait, variant) in runs {
            let (problem, text) = problems
                .get(&(gait.clone(), variant.clone()))
                .unwrap_or_else(|| &problems[&(gait.clone(), String::new())]);
            let own = problem.file().model_changes.len();
            let mut file = problem.file().clone();
            file.model_changes.extend(variants[&variant].iter().cloned());
            // The variant's changes must apply to this gait's model.
            if own < file.model_changes.len() {
                file.model
                    .build(&problem.path().display().to_string(), &[], &file.model_changes, file.urdf_reading)
                    .map_err(|e| match e {
                        ModelError::BadChange { index, field: f, reason, .. } if index >= own => field(
                            &format!("variants.{variant}[{}].{f}", index - own),
                            format!("{reason} (model {} of gait {gait})", file.model.describe()),
                        ),
                        other => field(&format!("gaits.{gait}"), other.to_string()),
                    })?;
            }
            let problem =
                Problem::new(file, problem.path()).map_err(|e| field(&format!("gaits.{gait}"), e.to_string()))?;
            let folder = folder_name(&gait, &variant);
            let seed = seeds.get(&gait).copied().unwrap_or(seed);
            gaits.push(StudyGait { folder, gait, variant, seed, problem, text: text.clone() });
        }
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
            if b.max_seconds.is_some() {
                return Err(field(
                    &format!("budget.{name}.max_seconds"),
                    "budgets are Ipopt iterations only, so that the outcome does not depend on the machine's \
                     speed: remove it, and give `budget.hang_guard_seconds` (a wall-clock guard against a hung \
                     solve, some ten times what the iterations need)"
                        .into(),
                ));
            }
        }
        crate::problem::check_time_limit(file.budget.hang_guard_seconds)
            .map_err(|e| field("budget.hang_guard_seconds", e.to_string()))?;
        Ok(Study { path: path.to_path_buf(), text, file, gaits, speeds, seed, warm_option_set, cold_option_sets })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A study file of the given `gaits`, `variants` and `gait_variants` (the rest irrelevant here).
    fn study_file(extra: serde_json::Value) -> StudyFile {
        let mut json = serde_json::json!({
            "gaits": { "PF": "pf.json", "BG": "bg.json" },
            "speeds": { "from": 1.0, "to": 2.0, "step": 0.1 },
            "seed_speed": 2.0,
            "cold_starts": 1,
            "option_sets": { "shipped": {} },
            "budget": { "warm": { "max_iterations": 10 }, "cold": { "max_iterations": 10 },
                        "hang_guard_seconds": 60 }
        });
        for (k, v) in extra.as_object().unwrap() {
            json[k] = v.clone();
        }
        serde_json::from_value(json).unwrap()
    }

    #[test]
    fn the_shipped_studies_load() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR"));
        let study = Study::load(&root.join("studies/paper.json")).unwrap();
        assert_eq!(study.gaits.len(), 4);
        for name in ["authors_designs.json", "authors_code.json"] {
            let study = Study::load(&root.join("studies").join(name)).unwrap();
            check_design_study(&study, name);
        }
        // The authors' shifted BE libraries came from the published code, the nominal one not.
        let study = Study::load(&root.join("studies/authors_code.json")).unwrap();
        let lift_off =
            |folder: &str| study.gaits.iter().find(|g| g.folder == folder).unwrap().problem.file().lift_off_force;
        assert_eq!(lift_off("BE"), crate::problem::LiftOffForce::Zero);
        assert_eq!(lift_off("BE.f10"), crate::problem::LiftOffForce::Free);
    }

    /// The authors' design studies: five designs of BE, BG, B2 and B0, PF on the nominal robot.
    fn check_design_study(study: &Study, name: &str) {
        let folders: Vec<&str> = study.gaits.iter().map(|g| g.folder.as_str()).collect();
        assert_eq!(folders.len(), 4 * 5 + 1, "{folders:?}");
        assert!(folders.contains(&"PF") && !folders.contains(&"PF.f10") && folders.contains(&"B0.b20"), "{folders:?}");
        let b20 = study.gaits.iter().find(|g| g.folder == "BG.b20").unwrap();
        let variant_change = b20.problem.file().model_changes.last().unwrap();
        assert_eq!((variant_change.link.as_str(), variant_change.com_shift), ("trunk", Some([-0.2, 0.0, 0.0])));
        let seeds: Vec<(&str, f64)> = study.gaits.iter().map(|g| (g.gait.as_str(), study.speeds[g.seed])).collect();
        assert!(seeds.iter().all(|&(g, v)| v == if g == "B0" { 1.0 } else { 2.0 }), "{seeds:?}");
        assert_eq!((study.speeds.len(), study.speeds[0], study.speeds[49]), (50, 0.1, 5.0), "{name}");
    }

    #[test]
    fn runs_pair_each_gait_with_its_variants_nominal_first() {
        assert_eq!(
            study_file(serde_json::json!({})).runs().unwrap(),
            [("BG".to_string(), "nominal".to_string()), ("PF".to_string(), "nominal".to_string())]
        );
        let shift = serde_json::json!([{ "link": "trunk", "com_shift": [0.1, 0, 0] }]);
        let file = study_file(serde_json::json!({
            "variants": { "f10": shift, "b10": shift, "nominal": [] },
            "gait_variants": { "PF": ["nominal"] }
        }));
        let runs: Vec<String> = file.runs().unwrap().iter().map(|(g, v)| folder_name(g, v)).collect();
        assert_eq!(runs, ["BG", "BG.b10", "BG.f10", "PF"]);
        let unknown = study_file(serde_json::json!({ "gait_variants": { "PF": ["f10"] } })).runs().unwrap_err();
        assert_eq!(unknown.0, "gait_variants.PF");
        assert!(unknown.1.contains("no variant `f10`"), "{unknown:?}");
        let no_gait = study_file(serde_json::json!({ "gait_variants": { "B0": ["nominal"] } })).runs().unwrap_err();
        assert!(no_gait.1.contains("no gait `B0`"), "{no_gait:?}");
    }

    #[test]
    fn bad_budgets_variants_and_seeds_are_refused_naming_the_field() {
        let dir = std::env::temp_dir().join(format!("gaitopt-spec-budget-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let root = Path::new(env!("CARGO_MANIFEST_DIR"));
        let mut json = serde_json::json!({
            "gaits": { "PF": root.join("problems/pf_2ms.json") },
            "speeds": { "from": 1.0, "to": 2.0, "step": 0.1 },
            "seed_speed": 2.0,
            "cold_starts": 1,
            "option_sets": { "shipped": {} },
            "budget": { "warm": { "max_iterations": 10, "max_seconds": 6 }, "cold": { "max_iterations": 10 },
                        "hang_guard_seconds": 60 }
        });
        let path = dir.join("study.json");
        std::fs::write(&path, json.to_string()).unwrap();
        let err = Study::load(&path).unwrap_err().to_string();
        assert!(err.contains("field `budget.warm.max_seconds`") && err.contains("hang_guard_seconds"), "{err}");
        json["budget"]["warm"] = serde_json::json!({ "max_iterations": 10 });
        json["variants"] = serde_json::json!({ "nominal": [{ "link": "trunk", "mass": 5.0 }] });
        std::fs::write(&path, json.to_string()).unwrap();
        let err = Study::load(&path).unwrap_err().to_string();
        assert!(err.contains("field `variants.nominal`"), "{err}");
        json["variants"] =
            serde_json::json!({ "heavy": [{ "link": "trunk", "mass": 5.0 }, { "link": "torso", "mass": 1.0 }] });
        std::fs::write(&path, json.to_string()).unwrap();
        let err = Study::load(&path).unwrap_err().to_string();
        assert!(err.contains("field `variants.heavy[1].link`") && err.contains("no link `torso`"), "{err}");
        json["seed_speeds"] = serde_json::json!({ "PF": 1.05 });
        json["variants"] = serde_json::json!({ "heavy": [{ "link": "trunk", "mass": 5.0 }] });
        std::fs::write(&path, json.to_string()).unwrap();
        let err = Study::load(&path).unwrap_err().to_string();
        assert!(err.contains("field `seed_speeds.PF`"), "{err}");
        json["seed_speeds"] = serde_json::json!({ "PF": 1.5 });
        std::fs::write(&path, json.to_string()).unwrap();
        let study = Study::load(&path).unwrap();
        assert_eq!((study.gaits[0].folder.as_str(), study.gaits[0].seed, study.seed), ("PF.heavy", 5, 10));
        assert_eq!(study.gaits[0].problem.file().model_changes.len(), 1);
        assert_eq!(study.cold_starts(), ColdStarts { per_speed: 1, every: 1 });
        for (name, value) in [("cold_starts", 0), ("cold_start_every", 0)] {
            let mut bad = json.clone();
            bad[name] = value.into();
            std::fs::write(&path, bad.to_string()).unwrap();
            let err = Study::load(&path).unwrap_err().to_string();
            assert!(err.contains(&format!("field `{name}`")) && err.contains("at least 1"), "{err}");
        }
        json["cold_start_every"] = 5.into();
        std::fs::write(&path, json.to_string()).unwrap();
        assert_eq!(Study::load(&path).unwrap().cold_starts(), ColdStarts { per_speed: 1, every: 5 });
        std::fs::remove_dir_all(&dir).ok();
    }
}
