//! The numbers a report reads: the study's table of results (`DIR/library.csv`, one or several
//! shards, read as [`LibraryRow`]s) and the authors' published library (their CSV, kept in
//! `studies/`).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use super::ReportError;
use crate::study::table::{LibraryRow, Table, TableError};

/// The paper's gaits in the order its figures and tables use.
pub const PAPER_GAITS: [&str; 4] = ["PF", "BE", "BG", "B2"];

/// Every gait the report orders by name: the paper's, then the authors' B0.
pub const GAIT_ORDER: [&str; 5] = ["PF", "BE", "BG", "B2", "B0"];

/// Speeds are written with two decimals; two speeds closer than this are the same speed.
const SPEED_TOLERANCE: f64 = 1e-6;

/// Whether two speeds are the same study speed.
pub fn same_speed(a: f64, b: f64) -> bool {
    (a - b).abs() < SPEED_TOLERANCE
}

/// One gait at one speed of a study, as the report uses it (a [`LibraryRow`] with its numbers
/// NaN when empty and its solution resolved against the study directory).
#[derive(Clone, Debug, PartialEq)]
pub struct Row {
    /// Gait name, e.g. `BG`.
    pub gait: String,
    /// The study's design variant (`nominal` when the file has no `variant` column).
    pub variant: String,
    /// Average speed, m/s.
    pub speed: f64,
    /// Whether a start converged (and its solution was kept).
    pub converged: bool,
    /// Cost of transport of the best converged start.
    pub cost_of_transport: f64,
    /// Stride time, s.
    pub stride_time: f64,
    /// Mean duty factor of the contact groups.
    pub duty_factor: f64,
    /// The kept solution file (resolved against the study directory), if any.
    pub solution: Option<PathBuf>,
}

/// The study's `library.csv` as a report reads it: one design's rows (variant `nominal`, the
/// unchanged robot, or another), merged over its shards: per gait and speed, the converged row of lowest cost. Rows of the other
/// designs are only counted: a library never mixes designs.
#[derive(Clone, Debug, Default)]
pub struct LibraryTable {
    /// The design (study variant) the rows are of, e.g. `nominal` or `f10`.
    pub variant: String,
    /// Every row of the design, sorted by gait then speed; a gait and speed appear once.
    pub rows: Vec<Row>,
    /// The rows of every other design the files hold, counted per design.
    pub other_variants: BTreeMap<String, usize>,
}

impl LibraryTable {
    /// Reads `library.csv` of each study directory and merges the rows of design `variant`.
    pub fn load(dirs: &[PathBuf], variant: &str) -> Result<LibraryTable, ReportError> {
        Ok(Self::from_rows(Self::read_all(dirs)?, variant))
    }

    /// Every row (all designs) of each study directory's `library.csv`.
    pub fn read_all(dirs: &[PathBuf]) -> Result<Vec<Row>, ReportError> {
        let mut rows = Vec::new();
        for dir in dirs {
            rows.extend(Self::read_csv(&dir.join("library.csv"), dir)?);
        }
        Ok(rows)
    }

    /// Reads one `library.csv` (every variant's rows); solution paths resolve against `dir`.
    pub fn read_csv(file: &Path, dir: &Path) -> Result<Vec<Row>, ReportError> {
        let rows = LibraryRow::read_csv(file)?;
        Ok(rows
            .into_iter()
            .map(|row| Row {
                cost_of_transport: row.cost_of_transport.unwrap_or(f64::NAN),
                stride_time: row.stride_time.unwrap_or(f64::NAN),
                duty_factor: row.duty_factor.unwrap_or(f64::NAN),
                solution: row.solution.map(|s| dir.join(s)),
                gait: row.gait,
                variant: row.variant,
                speed: row.speed,
                converged: row.converged,
            })
            .collect())
    }

    /// Merges the rows of one design (`variant`): per gait and speed a converged row beats a
    /// failed one, a lower cost a higher; the other designs' rows are counted.
    pub fn from_rows(rows: Vec<Row>, variant: &str) -> LibraryTable {
        let mut best: BTreeMap<(String, i64), Row> = BTreeMap::new();
        let mut other_variants = BTreeMap::new();
        for row in rows {
            if row.variant != variant {
                *other_variants.entry(row.variant).or_insert(0) += 1;
                continue;
            }
            let key = (row.gait.clone(), (row.speed * 1000.0).round() as i64);
            let better = match best.get(&key) {
                None => true,
                Some(old) => {
                    (row.converged && !old.converged)
                        || (row.converged == old.converged && row.cost_of_transport < old.cost_of_transport)
                }
            };
            if better {
                best.insert(key, row);
            }
        }
        LibraryTable { variant: variant.to_string(), rows: best.into_values().collect(), other_variants }
    }

    /// The gaits of the library: the paper's first, in its order, then B0, then any other.
    pub fn gaits(&self) -> Vec<String> {
        let mut gaits: Vec<String> =
            GAIT_ORDER.iter().filter(|g| self.rows.iter().any(|r| r.gait == **g)).map(|g| g.to_string()).collect();
        for r in &self.rows {
            if !gaits.contains(&r.gait) {
                gaits.push(r.gait.clone());
            }
        }
        gaits
    }

    /// Every speed the study tried, ascending.
    pub fn speeds(&self) -> Vec<f64> {
        let mut speeds: Vec<f64> = Vec::new();
        for r in &self.rows {
            if !speeds.iter().any(|&s| same_speed(s, r.speed)) {
                speeds.push(r.speed);
            }
        }
        speeds.sort_by(f64::total_cmp);
        speeds
    }

    /// A gait's converged rows, by ascending speed.
    pub fn converged(&self, gait: &str) -> Vec<&Row> {
        self.rows.iter().filter(|r| r.gait == gait && r.converged).collect()
    }

    /// The converged row of a gait at a speed.
    pub fn at(&self, gait: &str, speed: f64) -> Option<&Row> {
        self.rows.iter().find(|r| r.gait == gait && r.converged && same_speed(r.speed, speed))
    }

    /// Lowest and highest speed at which a gait converged.
    pub fn feasible_range(&self, gait: &str) -> Option<(f64, f64)> {
        let rows = self.converged(gait);
        Some((rows.first()?.speed, rows.last()?.speed))
    }

    /// The converged row of least cost of transport of a gait.
    pub fn min_cot(&self, gait: &str) -> Option<&Row> {
        self.converged(gait).into_iter().min_by(|a, b| a.cost_of_transport.total_cmp(&b.cost_of_transport))
    }
}

/// One row of the authors' published library.
#[derive(Clone, Debug, PartialEq)]
pub struct AuthorsRow {
    /// Gait name.
    pub gait: String,
    /// `nominal`, or a shift of the trunk's centre of mass (`f10`: 100 mm forward, `b10` 100 mm
    /// back, `f20` and `b20` 200 mm).
    pub variant: String,
    /// Average speed, m/s.
    pub speed: f64,
    /// Cost of transport.
    pub cost_of_transport: f64,
    /// Stride time, s (absent in the shifted variants).
    pub stride_time: Option<f64>,
    /// Domain durations in the order of the paper's hybrid model (nominal libraries only), s.
    pub durations: Vec<f64>,
}

/// The authors' library.
#[derive(Clone, Debug, Default)]
pub struct AuthorsLibrary {
    /// Every row as published.
    pub rows: Vec<AuthorsRow>,
}

impl AuthorsLibrary {
    /// Reads the authors' CSV (`gait,variant,speed,cot,stride_time,domain_durations`).
    pub fn load(file: &Path) -> Result<AuthorsLibrary, ReportError> {
        let table = Table::read(file, &["gait", "variant", "speed", "cot", "stride_time", "domain_durations"])?;
        let mut rows = Vec::new();
        for (n, fields) in &table.lines {
            let stride = table.number(*n, fields, "stride_time")?;
            let durations = table.field(*n, fields, "domain_durations")?;
            let durations = durations
                .split_whitespace()
                .map(|d| {
                    d.parse::<f64>().map_err(|_| table.error(*n, "domain_durations", format!("`{d}` is not a number")))
                })
                .collect::<Result<Vec<f64>, TableError>>()?;
            rows.push(AuthorsRow {
                gait: table.field(*n, fields, "gait")?.to_string(),
                variant: table.field(*n, fields, "variant")?.to_string(),
                speed: table.number(*n, fields, "speed")?,
                cost_of_transport: table.number(*n, fields, "cot")?,
                // The shifted libraries publish no stride time and write 0.
                stride_time: (stride > 0.0).then_some(stride),
                durations,
            });
        }
        Ok(AuthorsLibrary { rows })
    }

    fn find(&self, gait: &str, variant: &str, speed: f64) -> Option<&AuthorsRow> {
        self.rows.iter().find(|r| r.gait == gait && r.variant == variant && same_speed(r.speed, speed))
    }

    /// The authors' numbers for a gait on one design (`variant`: `nominal`, `f10`, ...) at a
    /// speed: their library of that design only (the nominal BG and B2 libraries were not
    /// published, so those have none on the nominal robot).
    pub fn point(&self, gait: &str, variant: &str, speed: f64) -> Option<&AuthorsRow> {
        self.find(gait, variant, speed)
    }

    /// The speeds of the authors' library of a gait on one design, ascending.
    pub fn speeds(&self, gait: &str, variant: &str) -> Vec<f64> {
        let mut speeds: Vec<f64> =
            self.rows.iter().filter(|r| r.gait == gait && r.variant == variant).map(|r| r.speed).collect();
        speeds.sort_by(f64::total_cmp);
        speeds.dedup_by(|a, b| same_speed(*a, *b));
        speeds
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::study::spec::NOMINAL;

    #[test]
    fn a_library_keeps_one_designs_rows_and_counts_the_others() {
        let dir = std::env::temp_dir().join(format!("gaitopt-report-variants-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let columns = "speed,converged,cost_of_transport,stride_time,duty_factor,solution";
        // A table of an earlier version: no variant column, every row the nominal robot's.
        std::fs::write(
            dir.join("old.csv"),
            format!("gait,{columns}\nPF,2.00,true,0.3,0.3,0.4,PF/2.00.solution.json\n"),
        )
        .unwrap();
        let old = LibraryTable::from_rows(LibraryTable::read_csv(&dir.join("old.csv"), &dir).unwrap(), NOMINAL);
        assert_eq!((old.rows.len(), old.rows[0].variant.as_str()), (1, NOMINAL));
        assert!(old.other_variants.is_empty());
        // A table with variants: the f10 row, cheaper, must not stand in for the nominal one.
        std::fs::write(
            dir.join("new.csv"),
            format!(
                "gait,variant,{columns}\nPF,nominal,2.00,true,0.3,0.3,0.4,PF/2.00.solution.json\n\
                 PF,f10,2.00,true,0.2,0.3,0.4,PF.f10/2.00.solution.json\n"
            ),
        )
        .unwrap();
        let rows = LibraryTable::read_csv(&dir.join("new.csv"), &dir).unwrap();
        let new = LibraryTable::from_rows(rows.clone(), NOMINAL);
        assert_eq!(new.rows.len(), 1);
        assert_eq!(new.at("PF", 2.0).unwrap().cost_of_transport, 0.3);
        assert_eq!(new.other_variants.get("f10"), Some(&1));
        // The f10 design's library holds its own row only.
        let f10 = LibraryTable::from_rows(rows, "f10");
        assert_eq!((f10.variant.as_str(), f10.rows.len()), ("f10", 1));
        assert_eq!(f10.at("PF", 2.0).unwrap().cost_of_transport, 0.2);
        assert_eq!(f10.other_variants.get(NOMINAL), Some(&1));
        std::fs::remove_dir_all(&dir).ok();
    }
}
