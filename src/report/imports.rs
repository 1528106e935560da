//! The authors' own solutions as the report sees them: the `import.csv` tables that
//! `gaitopt import-frost` writes, one per gait and design, and the split of each gap between our
//! study and the authors' library into parts that each come from a run.

use std::path::{Path, PathBuf};

use super::library::{same_speed, GAIT_ORDER};
use super::ReportError;
use crate::study::spec::NOMINAL;
use crate::study::table::Table;

/// One speed of an imported authors' library.
#[derive(Clone, Debug, PartialEq)]
pub struct ImportedSpeed {
    /// Speed, m/s.
    pub speed: f64,
    /// Their `CostValue`.
    pub cost_value: f64,
    /// Our implementation of their objective at their solution.
    pub cost_their_objective: f64,
    /// Our exact objective (Simpson's rule) at their solution.
    pub cost_exact: f64,
    /// `passed`, or the worst failed check of `verify` in our exact model.
    pub verify_exact: String,
    /// The largest violation of our implementation of their problem at their solution, if
    /// measured, with its family.
    pub violation_their_problem: Option<(String, f64)>,
    /// Our exact problem re-solved from their solution (when it converged).
    pub resolved_exact: Option<f64>,
    /// Our implementation of their problem re-solved from their solution (when it converged).
    pub resolved_their_problem: Option<f64>,
    /// Whether that re-solve was run (its status is in the table; `--no-resolve` runs none).
    pub their_problem_resolve_run: bool,
}

/// One imported library: a gait on a design.
#[derive(Clone, Debug, PartialEq)]
pub struct ImportTable {
    /// The table it was read from.
    pub file: PathBuf,
    /// Gait, e.g. `BG`.
    pub gait: String,
    /// Design, e.g. `f10`.
    pub variant: String,
    /// Its speeds, ascending.
    pub speeds: Vec<ImportedSpeed>,
    /// From `their_problem_families.csv` beside the table (empty without it): each family of our
    /// implementation of their problem, its largest violation at their solutions and at how
    /// many speeds it exceeds [`FAMILY_TOLERANCE`].
    pub families: Vec<FamilyViolation>,
}

/// Their relaxation (1e-3) and what their Ipopt leaves (up to 1.3e-3 measured): a family beyond
/// this at their solution is one our implementation of their problem does not hold.
pub const FAMILY_TOLERANCE: f64 = 2e-3;

/// One family of the authors' problem over an imported library.
#[derive(Clone, Debug, PartialEq)]
pub struct FamilyViolation {
    /// Family name, e.g. `dynamics`.
    pub family: String,
    /// Its largest violation over the speeds, in the rows' units.
    pub largest: f64,
    /// The speed of the largest, m/s.
    pub at_speed: f64,
    /// Speeds where it exceeds [`FAMILY_TOLERANCE`].
    pub speeds_beyond: usize,
}

/// Reads `their_problem_families.csv` (speed, then one column per family).
fn read_families(file: &Path) -> Result<Vec<FamilyViolation>, ReportError> {
    let table = Table::read(file, &["speed"])?;
    let names: Vec<String> = table.columns().iter().filter(|c| *c != "speed").cloned().collect();
    let mut families: Vec<FamilyViolation> = names
        .iter()
        .map(|f| FamilyViolation { family: f.clone(), largest: 0.0, at_speed: f64::NAN, speeds_beyond: 0 })
        .collect();
    for (n, fields) in &table.lines {
        let speed = table.number(*n, fields, "speed")?;
        for family in &mut families {
            if table.field(*n, fields, &family.family)?.is_empty() {
                continue;
            }
            let value = table.number(*n, fields, &family.family)?;
            if value > FAMILY_TOLERANCE {
                family.speeds_beyond += 1;
            }
            if value > family.largest || family.at_speed.is_nan() {
                (family.largest, family.at_speed) = (value, speed);
            }
        }
    }
    Ok(families)
}

/// The columns of `import.csv` the report reads.
const IMPORT_COLUMNS: [&str; 11] = [
    "speed",
    "cost_value",
    "cost_their_objective",
    "cost_exact",
    "verify_exact",
    "max_violation_their_problem",
    "max_violation_their_problem_family",
    "resolved_exact_cot",
    "resolved_their_problem_cot",
    "gait",
    "variant",
];

impl ImportTable {
    /// Reads one `import.csv`.
    pub fn read(file: &Path) -> Result<ImportTable, ReportError> {
        let table = Table::read(file, &IMPORT_COLUMNS)?;
        let mut speeds = Vec::new();
        let mut names: Option<(String, String)> = None;
        for (n, fields) in &table.lines {
            let optional = |column: &str| -> Result<Option<f64>, ReportError> {
                match table.field(*n, fields, column)? {
                    "" => Ok(None),
                    _ => Ok(Some(table.number(*n, fields, column)?)),
                }
            };
            let gait = table.field(*n, fields, "gait")?.to_string();
            let variant = table.field(*n, fields, "variant")?.to_string();
            match &names {
                None => names = Some((gait, variant)),
                Some(first) if *first == (gait.clone(), variant.clone()) => {}
                Some((g, v)) => {
                    return Err(table
                        .error(
                            *n,
                            "gait",
                            format!(
                            "`{gait}` on `{variant}`: the table began with `{g}` on `{v}`; one table holds one library"
                        ),
                        )
                        .into())
                }
            }
            let violation = optional("max_violation_their_problem")?
                .map(|v| -> Result<(String, f64), ReportError> {
                    Ok((table.field(*n, fields, "max_violation_their_problem_family")?.to_string(), v))
                })
                .transpose()?;
            speeds.push(ImportedSpeed {
                speed: table.number(*n, fields, "speed")?,
                cost_value: table.number(*n, fields, "cost_value")?,
                cost_their_objective: table.number(*n, fields, "cost_their_objective")?,
                cost_exact: table.number(*n, fields, "cost_exact")?,
                verify_exact: table.field(*n, fields, "verify_exact")?.to_string(),
                violation_their_problem: violation,
                resolved_exact: optional("resolved_exact_cot")?,
                resolved_their_problem: optional("resolved_their_problem_cot")?,
                their_problem_resolve_run: table
                    .optional_field(*n, fields, "resolved_their_problem_status")?
                    .is_some_and(|status| !status.is_empty()),
            });
        }
        let Some((gait, variant)) = names else {
            return Err(ReportError::Input { file: file.to_path_buf(), reason: "the table has no rows".into() });
        };
        speeds.sort_by(|a, b| a.speed.total_cmp(&b.speed));
        let families_file = file.with_file_name("their_problem_families.csv");
        let families = if families_file.is_file() { read_families(&families_file)? } else { Vec::new() };
        Ok(ImportTable { file: file.to_path_buf(), gait, variant, speeds, families })
    }

    /// The tables under each directory: `DIR/import.csv`, or else every `DIR/*/import.csv`;
    /// sorted by gait (the paper's order, then B0) and design (nominal first).
    pub fn read_all(dirs: &[PathBuf]) -> Result<Vec<ImportTable>, ReportError> {
        let mut files = Vec::new();
        for dir in dirs {
            let direct = dir.join("import.csv");
            if direct.is_file() {
                files.push(direct);
                continue;
            }
            let entries = std::fs::read_dir(dir).map_err(|e| ReportError::Input {
                file: dir.clone(),
                reason: format!("holds no import.csv and cannot be listed: {e}"),
            })?;
            let mut found: Vec<PathBuf> =
                entries.filter_map(|e| e.ok().map(|e| e.path().join("import.csv"))).filter(|f| f.is_file()).collect();
            if found.is_empty() {
                return Err(ReportError::Input {
                    file: dir.clone(),
                    reason: "holds no import.csv, nor do its folders (write them with `gaitopt import-frost`)".into(),
                });
            }
            found.sort();
            files.extend(found);
        }
        let mut tables = files.iter().map(|f| ImportTable::read(f)).collect::<Result<Vec<_>, _>>()?;
        let rank = |t: &ImportTable| {
            let gait = GAIT_ORDER.iter().position(|g| *g == t.gait).unwrap_or(GAIT_ORDER.len());
            (gait, t.gait.clone(), t.variant != NOMINAL, t.variant.clone())
        };
        tables.sort_by_key(rank);
        for pair in tables.windows(2) {
            if pair[0].gait == pair[1].gait && pair[0].variant == pair[1].variant {
                return Err(ReportError::Input {
                    file: pair[1].file.clone(),
                    reason: format!(
                        "{} on {} is also imported in {}: give each library once",
                        pair[1].gait,
                        pair[1].variant,
                        pair[0].file.display()
                    ),
                });
            }
        }
        Ok(tables)
    }

    /// The imported speed nearest to `speed` if it is the same study speed.
    pub fn at(&self, speed: f64) -> Option<&ImportedSpeed> {
        self.speeds.iter().find(|s| same_speed(s.speed, speed))
    }
}

/// The gap between our study's exact optimum and the authors' `CostValue` at one speed, as the
/// sum of three parts, each the difference of two runs:
/// `study - CostValue = (study - exact from their start) + (exact from their start - their
/// problem from their start) + (their problem from their start - CostValue)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GapSplit {
    /// Our study's exact optimum minus their `CostValue`.
    pub gap: f64,
    /// Our study's exact optimum minus the exact problem re-solved from their solution: what
    /// the start (the basin) changes on the same problem.
    pub basin: f64,
    /// The exact problem against their problem, both re-solved from their solution: what their
    /// problem allows beyond the exact one.
    pub problem: f64,
    /// Our optimum of their problem from their solution minus their `CostValue`: how far their
    /// solve ended from an optimum of their own problem (negative: we found a lower one).
    pub their_solve: f64,
}

impl GapSplit {
    /// The split at one speed, when all three runs are there.
    pub fn new(study: f64, imported: &ImportedSpeed) -> Option<GapSplit> {
        let exact = imported.resolved_exact?;
        let theirs = imported.resolved_their_problem?;
        Some(GapSplit {
            gap: study - imported.cost_value,
            basin: study - exact,
            problem: exact - theirs,
            their_solve: theirs - imported.cost_value,
        })
    }

    /// The three parts' sum (equal to [`GapSplit::gap`] up to rounding).
    pub fn sum(&self) -> f64 {
        self.basin + self.problem + self.their_solve
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn speed(cost_value: f64, exact: Option<f64>, theirs: Option<f64>) -> ImportedSpeed {
        ImportedSpeed {
            speed: 2.0,
            cost_value,
            cost_their_objective: cost_value,
            cost_exact: 0.4,
            verify_exact: "passed".into(),
            violation_their_problem: None,
            resolved_exact: exact,
            resolved_their_problem: theirs,
            their_problem_resolve_run: true,
        }
    }

    #[test]
    fn the_gap_splits_into_parts_that_add_up() {
        let split = GapSplit::new(0.30, &speed(0.45, Some(0.33), Some(0.28))).unwrap();
        assert!((split.basin - -0.03).abs() < 1e-15);
        assert!((split.problem - 0.05).abs() < 1e-15);
        assert!((split.their_solve - -0.17).abs() < 1e-15);
        assert!((split.sum() - split.gap).abs() < 1e-15 && (split.gap - -0.15).abs() < 1e-15);
        assert_eq!(GapSplit::new(0.30, &speed(0.45, None, Some(0.28))), None);
    }

    #[test]
    fn tables_name_one_library_and_are_found_in_folders() {
        let dir = std::env::temp_dir().join(format!("gaitopt-imports-{}", std::process::id()));
        let header = IMPORT_COLUMNS.join(",");
        let write = |sub: &str, rows: &[&str]| {
            std::fs::create_dir_all(dir.join(sub)).unwrap();
            std::fs::write(dir.join(sub).join("import.csv"), format!("{header}\n{}\n", rows.join("\n"))).unwrap();
        };
        write("BG.f10", &["2.00,0.48,0.48,0.50,passed,1.0e-4,collocation,0.35,0.29,BG,f10"]);
        write("PF", &["0.50,0.46,0.46,0.47,passed,,,0.53,,PF,nominal", "0.40,0.5,0.5,0.5,passed,,,,,PF,nominal"]);
        let tables = ImportTable::read_all(std::slice::from_ref(&dir)).unwrap();
        let names: Vec<(&str, &str)> = tables.iter().map(|t| (t.gait.as_str(), t.variant.as_str())).collect();
        assert_eq!(names, [("PF", "nominal"), ("BG", "f10")]);
        assert_eq!(tables[0].speeds[0].speed, 0.4);
        assert_eq!(tables[0].at(0.5).unwrap().resolved_exact, Some(0.53));
        assert_eq!(tables[1].speeds[0].violation_their_problem, Some(("collocation".into(), 1e-4)));
        assert!(tables[0].families.is_empty());
        // The families beside a table: the largest, where, and how many speeds beyond tolerance.
        let families = "speed,dynamics,friction\n0.40,3.0e0,0.0e0\n0.50,9.0e0,\n0.60,1.0e-3,1.5e-3\n";
        std::fs::write(dir.join("PF/their_problem_families.csv"), families).unwrap();
        let pf = ImportTable::read(&dir.join("PF/import.csv")).unwrap();
        let summary: Vec<(&str, f64, f64, usize)> =
            pf.families.iter().map(|f| (f.family.as_str(), f.largest, f.at_speed, f.speeds_beyond)).collect();
        assert_eq!(summary, [("dynamics", 9.0, 0.5, 2), ("friction", 1.5e-3, 0.6, 0)]);
        std::fs::write(dir.join("PF/their_problem_families.csv"), "speed,dynamics\n0.40,lots\n").unwrap();
        let e = ImportTable::read(&dir.join("PF/import.csv")).unwrap_err().to_string();
        assert!(e.contains("their_problem_families.csv") && e.contains("dynamics"), "{e}");
        std::fs::remove_file(dir.join("PF/their_problem_families.csv")).unwrap();
        write("mixed", &["2.00,0.48,0.48,0.50,passed,,,,,BG,f10", "2.10,0.48,0.48,0.50,passed,,,,,BG,b10"]);
        let e = ImportTable::read(&dir.join("mixed/import.csv")).unwrap_err().to_string();
        assert!(e.contains("line 3") && e.contains("one table holds one library"), "{e}");
        let e = ImportTable::read_all(std::slice::from_ref(&dir.join("none"))).unwrap_err().to_string();
        assert!(e.contains("holds no import.csv"), "{e}");
        std::fs::remove_dir_all(&dir).ok();
    }
}
