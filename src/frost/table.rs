//! A whole library imported: every speed's solution and problem files, verified against our exact
//! problem on their grid, measured against other problems and optionally re-solved, and the
//! table of it all (`import.csv`).

use std::path::{Path, PathBuf};

use super::import::{self, ImportError};
use super::library::{FrostLibrary, LibraryEntry, LibraryError};
use crate::problem::Problem;
use crate::verify::{self, Tolerances};

/// What to import and what to compare it with.
#[derive(Clone, Debug)]
pub struct ImportOptions {
    /// The library (MAT 5).
    pub library: PathBuf,
    /// Its gait: PF, BE, BG, B2 or B0.
    pub gait: String,
    /// The URDF the solutions are evaluated on (absolute, or relative to the current folder).
    pub model: PathBuf,
    /// Where the files go (created if missing).
    pub output: PathBuf,
    /// Our exact problem to re-solve from each speed (its speed and model replaced).
    pub exact_problem: Option<Problem>,
    /// The authors' problem to measure each speed against and re-solve (speed and model replaced).
    pub their_problem: Option<Problem>,
    /// Whether to re-solve `exact_problem`, where given.
    pub resolve_exact: bool,
    /// Whether to re-solve `their_problem`, where given.
    pub resolve_their: bool,
    /// Only these speeds of the library, m/s (all when `None`).
    pub speeds: Option<Vec<f64>>,
}

/// A re-solve's outcome.
#[derive(Clone, Debug)]
pub struct Resolved {
    /// Its cost of transport.
    pub cost_of_transport: f64,
    /// Whether Ipopt converged.
    pub converged: bool,
    /// Ipopt's status.
    pub status: String,
}

/// One row of the table: one speed of the library.
#[derive(Clone, Debug)]
pub struct ImportRow {
    /// Speed, m/s.
    pub speed: f64,
    /// Their `CostValue`.
    pub cost_value: f64,
    /// Their objective recomputed from the imported trajectory (with the authors' problem's
    /// `cost_constant_per_domain` per phase where one is given).
    pub cost_their_objective: f64,
    /// Their `CostValue` beyond their objective, as work, J.
    pub cost_value_offset: f64,
    /// Every family of the authors' problem at the imported point with its violation (see
    /// [`import::violations_by_family`]; empty without the authors' problem).
    pub their_problem_families: Vec<(String, f64)>,
    /// Our objective (Simpson's rule on their grid) at the imported point.
    pub cost_exact: f64,
    /// `passed`, or the worst failed check of `verify` against our exact problem on their grid.
    pub verify_exact: String,
    /// Our exact problem re-solved from it.
    pub resolved_exact: Option<Resolved>,
    /// The authors' problem re-solved from it.
    pub resolved_their_problem: Option<Resolved>,
    /// The largest left/right difference of a thigh or calf angle, rad.
    pub left_right_asymmetry: f64,
    /// The largest |y|, |yaw|, |roll| or hip angle, m or rad.
    pub lateral: f64,
    /// The solution file written.
    pub solution: PathBuf,
}

/// Why a library could not be imported.
#[derive(Debug, thiserror::Error)]
pub enum TableError {
    /// The library could not be read.
    #[error(transparent)]
    Library(#[from] LibraryError),
    /// A speed could not be imported, measured or re-solved.
    #[error(transparent)]
    Import(#[from] ImportError),
    /// A file or folder could not be written, or the model is missing.
    #[error("{file}: {reason}")]
    File {
        /// The path.
        file: PathBuf,
        /// Why.
        reason: String,
    },
    /// A solution could not be verified.
    #[error("{file}: cannot verify: {source}")]
    Verify {
        /// The solution file.
        file: PathBuf,
        /// Why.
        source: Box<verify::VerifyError>,
    },
}

/// Imports every speed of the library; `progress` sees each row when it is done.
pub fn import_library(
    options: &ImportOptions,
    mut progress: impl FnMut(&ImportRow),
) -> Result<Vec<ImportRow>, TableError> {
    let library = FrostLibrary::read(&options.library, &options.gait)?;
    let file_error = |file: &Path, reason: String| TableError::File { file: file.to_path_buf(), reason };
    let model = std::fs::canonicalize(&options.model)
        .map_err(|e| file_error(&options.model, format!("the model cannot be found: {e}")))?;
    std::fs::create_dir_all(&options.output)
        .map_err(|e| file_error(&options.output, format!("cannot create the folder: {e}")))?;
    let entries: Vec<&LibraryEntry> = match &options.speeds {
        None => library.entries.iter().collect(),
        Some(speeds) => speeds
            .iter()
            .map(|&v| {
                library.entries.iter().find(|e| (e.velocity - v).abs() < 5e-3).ok_or_else(|| {
                    let held: Vec<String> = library.entries.iter().map(|e| format!("{:.2}", e.velocity)).collect();
                    file_error(&options.library, format!("has no speed {v} m/s (it holds {})", held.join(", ")))
                })
            })
            .collect::<Result<_, _>>()?,
    };
    // With the authors' problem, the stride starts where its cycle does and their objective
    // counts its constant work.
    let mut gait = library.gait.clone();
    let mut joules_per_phase = 0.0;
    let mut world_x = false;
    if let Some(problem) = &options.their_problem {
        let names: Vec<&str> = problem.file().gait.domains.iter().map(|d| d.name.as_str()).collect();
        gait.first = gait.cycle_start(&names).ok_or_else(|| {
            let theirs: Vec<&str> = gait.phases.iter().map(|p| p.name).collect();
            file_error(
                problem.path(),
                format!("its domains {names:?} are not a rotation of the authors' phases {theirs:?}"),
            )
        })?;
        joules_per_phase = problem.file().cost_constant_per_domain;
        world_x = !problem.file().stance_foot_boxes.is_empty();
    }
    let mut rows = Vec::new();
    for entry in entries {
        let speed = import::entry_speed(entry);
        let label = import::speed_label(speed);
        let on_their_grid = import::problem_on_their_grid(&gait, speed, &model);
        let problem_name = PathBuf::from(format!("{label}.problem.json"));
        let import_into = |file: &crate::problem::ProblemFile, name: &Path| {
            let dir = &options.output;
            import::import_entry(&gait, entry, &library.file, file, name, dir, joules_per_phase, world_x)
        };
        let imported = import_into(&on_their_grid, &problem_name)?;
        let path = options.output.join(format!("{label}.solution.json"));
        imported.solution.save(&path).map_err(|e| file_error(&path, format!("cannot write: {e}")))?;
        let report = verify::verify_against(&imported.solution, &imported.problem, &Tolerances::default())
            .map_err(|source| TableError::Verify { file: path.clone(), source: Box::new(source) })?;
        let verify_exact = if report.passed {
            "passed".to_string()
        } else {
            let ratio = |c: &verify::Check| c.value / c.tolerance.unwrap_or(f64::INFINITY);
            let worst = report.failures().into_iter().max_by(|a, b| ratio(a).total_cmp(&ratio(b)));
            worst.map_or("failed".into(), |c| format!("{} {:.3e} {}", c.name, c.value, c.unit))
        };
        let retarget = |template: &Problem, kind: &str| {
            import::retarget(template, speed, &model, &options.output.join(format!("{label}.{kind}.problem.json")))
        };
        let resolve_from = |problem: &Problem, kind: &str, start: &Path| -> Result<Resolved, TableError> {
            let solved = import::resolve(problem, start)?;
            let out = options.output.join(format!("{label}.{kind}.solution.json"));
            solved.save(&out).map_err(|e| file_error(&out, format!("cannot write: {e}")))?;
            Ok(Resolved {
                cost_of_transport: solved.summary.cost_of_transport,
                converged: solved.converged,
                status: solved.status,
            })
        };
        let mut row = ImportRow {
            speed,
            cost_value: entry.cost_value,
            cost_their_objective: imported.cost_their_objective,
            cost_value_offset: imported.cost_value_offset,
            their_problem_families: Vec::new(),
            cost_exact: imported.solution.summary.cost_of_transport,
            verify_exact,
            resolved_exact: None,
            resolved_their_problem: None,
            left_right_asymmetry: imported.left_right_asymmetry,
            lateral: imported.lateral,
            solution: path.clone(),
        };
        if let Some(template) = &options.their_problem {
            let problem = retarget(template, "their")?;
            // In other coordinates than our exact problem's (FROST's 18), their solution is
            // imported once more, into their problem, and measured and re-solved from there.
            let (start, start_path) = if problem.file().coordinates == on_their_grid.coordinates {
                (imported.solution.clone(), path.clone())
            } else {
                let name = PathBuf::from(format!("{label}.their.problem.json"));
                let theirs = import_into(problem.file(), &name)?.solution;
                let start_path = options.output.join(format!("{label}.their_start.solution.json"));
                theirs.save(&start_path).map_err(|e| file_error(&start_path, format!("cannot write: {e}")))?;
                (theirs, start_path)
            };
            row.their_problem_families = import::violations_by_family(&problem, &start, &start_path)?;
            if options.resolve_their {
                row.resolved_their_problem = Some(resolve_from(&problem, "their", &start_path)?);
            }
        }
        if let (Some(template), true) = (&options.exact_problem, options.resolve_exact) {
            row.resolved_exact = Some(resolve_from(&retarget(template, "exact")?, "exact", &path)?);
        }
        progress(&row);
        rows.push(row);
    }
    Ok(rows)
}

impl ImportRow {
    /// The worst family of the authors' problem at the imported point and its violation.
    pub fn worst_family_their_problem(&self) -> Option<(&str, f64)> {
        let worst = self.their_problem_families.iter().max_by(|a, b| a.1.total_cmp(&b.1))?;
        Some((worst.0.as_str(), worst.1))
    }
}

/// The violation of every family of the authors' problem, one row per speed and one column per
/// family (the families of the first row, in its order), as CSV; empty without the authors'
/// problem.
pub fn families_to_csv(rows: &[ImportRow]) -> String {
    let Some(first) = rows.iter().find(|r| !r.their_problem_families.is_empty()) else {
        return String::new();
    };
    let names: Vec<&str> = first.their_problem_families.iter().map(|(f, _)| f.as_str()).collect();
    let mut out = format!("speed,{}\n", names.join(","));
    for r in rows {
        out.push_str(&format!("{:.2}", r.speed));
        for name in &names {
            match r.their_problem_families.iter().find(|(f, _)| f == name) {
                Some((_, value)) => out.push_str(&format!(",{value:.3e}")),
                None => out.push(','),
            }
        }
        out.push('\n');
    }
    out
}

/// The table as CSV: the columns of the import, the details behind them, then the gait and the
/// design (`variant`: `nominal`, `f10`, ... as a study names it) on every row, so that a report
/// can tell tables apart.
pub fn to_csv(rows: &[ImportRow], gait: &str, variant: &str) -> String {
    let mut out = String::from(
        "speed,cost_value,cost_their_objective,max_violation_their_problem,cost_exact,verify_exact,\
         resolved_exact_cot,resolved_their_problem_cot,max_violation_their_problem_family,resolved_exact_status,\
         resolved_their_problem_status,cost_value_offset_joule,left_right_asymmetry_rad,lateral_max,gait,variant\n",
    );
    let quote = |s: &str| {
        if s.contains(',') || s.contains('"') {
            format!("\"{}\"", s.replace('"', "\"\""))
        } else {
            s.to_string()
        }
    };
    let cot = |r: &Option<Resolved>| match r {
        Some(r) if r.converged => format!("{:.6}", r.cost_of_transport),
        _ => String::new(),
    };
    let status = |r: &Option<Resolved>| r.as_ref().map_or(String::new(), |r| quote(&r.status));
    for r in rows {
        let (family, violation) = match r.worst_family_their_problem() {
            Some((family, value)) => (quote(family), format!("{value:.3e}")),
            None => (String::new(), String::new()),
        };
        out.push_str(&format!(
            "{:.2},{:.6},{:.6},{violation},{:.6},{},{},{},{family},{},{},{:.6},{:.3e},{:.3e},{},{}\n",
            r.speed,
            r.cost_value,
            r.cost_their_objective,
            r.cost_exact,
            quote(&r.verify_exact),
            cot(&r.resolved_exact),
            cot(&r.resolved_their_problem),
            status(&r.resolved_exact),
            status(&r.resolved_their_problem),
            r.cost_value_offset,
            r.left_right_asymmetry,
            r.lateral,
            quote(gait),
            quote(variant),
        ));
    }
    out
}
