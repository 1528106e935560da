//! The study's CSV tables: [`LibraryRow`], one row of `library.csv` (written by the study, read
//! by the report, one implementation of each direction), and [`Table`], the small CSV reader the
//! report's other inputs share (the authors' library, the import tables).

use std::path::{Path, PathBuf};

use super::spec::NOMINAL;

/// A CSV file that could not be read, or a field of it that is malformed.
#[derive(Debug, thiserror::Error)]
#[error("{file}: {reason}")]
pub struct TableError {
    /// The file.
    pub file: PathBuf,
    /// What is wrong (with the line and column where one is).
    pub reason: String,
}

/// Splits one CSV line into fields (double quotes group a field and `""` is a quote).
pub fn split_line(line: &str) -> Vec<String> {
    let mut fields = vec![String::new()];
    let mut quoted = false;
    let mut chars = line.chars().peekable();
    while let Some(c) = chars.next() {
        match c {
            '"' if quoted && chars.peek() == Some(&'"') => {
                chars.next();
                fields.last_mut().expect("fields start non-empty").push('"');
            }
            '"' => quoted = !quoted,
            ',' if !quoted => fields.push(String::new()),
            _ => fields.last_mut().expect("fields start non-empty").push(c),
        }
    }
    fields
}

/// A field as CSV: quoted (quotes doubled) when it holds a comma or a quote.
fn quote(field: &str) -> String {
    if field.contains([',', '"']) {
        format!("\"{}\"", field.replace('"', "\"\""))
    } else {
        field.to_string()
    }
}

/// An optional value as a field (empty when absent).
fn shown<T: std::fmt::Display>(value: &Option<T>) -> String {
    value.as_ref().map(T::to_string).unwrap_or_default()
}

/// A CSV file's rows, read by the names of its header.
pub struct Table {
    file: PathBuf,
    header: Vec<String>,
    /// Line number (from 1) and fields of each row.
    pub lines: Vec<(usize, Vec<String>)>,
}

impl Table {
    /// Reads `file`; its header must name every column of `required`.
    pub fn read(file: &Path, required: &[&str]) -> Result<Table, TableError> {
        let text = std::fs::read_to_string(file)
            .map_err(|e| TableError { file: file.to_path_buf(), reason: format!("cannot read: {e}") })?;
        let mut lines = text.lines().enumerate().filter(|(_, l)| !l.trim().is_empty());
        let header: Vec<String> = match lines.next() {
            Some((_, h)) => split_line(h).into_iter().map(|s| s.trim().to_string()).collect(),
            None => return Err(TableError { file: file.to_path_buf(), reason: "the file is empty".into() }),
        };
        for name in required {
            if !header.iter().any(|h| h == name) {
                return Err(TableError {
                    file: file.to_path_buf(),
                    reason: format!("the header has no column `{name}` (it needs {})", required.join(",")),
                });
            }
        }
        let lines = lines.map(|(n, l)| (n + 1, split_line(l))).collect();
        Ok(Table { file: file.to_path_buf(), header, lines })
    }

    /// The header's column names, in order.
    pub fn columns(&self) -> &[String] {
        &self.header
    }

    /// The error of a field: the file, the line and the column.
    pub fn error(&self, line: usize, column: &str, reason: String) -> TableError {
        TableError { file: self.file.clone(), reason: format!("line {line}, column `{column}`: {reason}") }
    }

    /// A field of a column the header must have (checked by [`Table::read`]).
    pub fn field<'a>(&self, line: usize, fields: &'a [String], column: &str) -> Result<&'a str, TableError> {
        self.optional_field(line, fields, column)?
            .ok_or_else(|| self.error(line, column, "the header has no such column".into()))
    }

    /// A column the file may lack (`None` then).
    pub fn optional_field<'a>(
        &self,
        line: usize,
        fields: &'a [String],
        column: &str,
    ) -> Result<Option<&'a str>, TableError> {
        let Some(i) = self.header.iter().position(|h| h == column) else { return Ok(None) };
        let field = fields.get(i).map(|s| s.trim());
        field.map(Some).ok_or_else(|| self.error(line, column, "the line is too short".into()))
    }

    /// A number.
    pub fn number(&self, line: usize, fields: &[String], column: &str) -> Result<f64, TableError> {
        let text = self.field(line, fields, column)?;
        self.parse(line, column, text)
    }

    /// `true` or `false`.
    pub fn boolean(&self, line: usize, fields: &[String], column: &str) -> Result<bool, TableError> {
        let text = self.field(line, fields, column)?;
        self.parse(line, column, text)
    }

    /// A field of a column the file may lack, empty or absent as `None`, else parsed.
    fn optional<T: std::str::FromStr>(
        &self,
        line: usize,
        fields: &[String],
        column: &str,
    ) -> Result<Option<T>, TableError> {
        match self.optional_field(line, fields, column)? {
            None | Some("") => Ok(None),
            Some(text) => self.parse(line, column, text).map(Some),
        }
    }

    fn parse<T: std::str::FromStr>(&self, line: usize, column: &str, text: &str) -> Result<T, TableError> {
        text.parse().map_err(|_| {
            let what = std::any::type_name::<T>().rsplit("::").next().unwrap_or("value");
            self.error(line, column, format!("`{text}` is not a {what}"))
        })
    }
}

/// One row of `library.csv`: a gait on a design variant at one speed of the study, and its kept
/// start. Fields the study always writes are optional here because files of earlier versions
/// lack their columns; the numbers of a speed without a solution are empty.
#[derive(Clone, Debug, PartialEq)]
pub struct LibraryRow {
    /// Gait name, e.g. `BG`.
    pub gait: String,
    /// The design variant (`nominal` in files without the column).
    pub variant: String,
    /// Average speed, m/s (written with two decimals).
    pub speed: f64,
    /// Whether a start converged and passed `verify` (and its solution was kept).
    pub converged: bool,
    /// Cost of transport of the kept start.
    pub cost_of_transport: Option<f64>,
    /// Its stride time, s.
    pub stride_time: Option<f64>,
    /// Its mean duty factor.
    pub duty_factor: Option<f64>,
    /// Its Ipopt iterations.
    pub iterations: Option<usize>,
    /// Starts made at this speed.
    pub starts: Option<usize>,
    /// The kept start's name, e.g. `cold1`, `from_below`.
    pub best_start: Option<String>,
    /// The starts' summed wall time, s.
    pub wall_s: Option<f64>,
    /// The kept solution file, relative to the study directory.
    pub solution: Option<String>,
    /// Whether the speed lies in the gait's feasible range.
    pub in_feasible_range: Option<bool>,
    /// Intervals per domain of the kept start's problem.
    pub intervals: Vec<usize>,
}

impl LibraryRow {
    /// The columns, in the order written.
    pub const COLUMNS: [&'static str; 14] = [
        "gait",
        "variant",
        "speed",
        "converged",
        "cost_of_transport",
        "stride_time",
        "duty_factor",
        "iterations",
        "starts",
        "best_start",
        "wall_s",
        "solution",
        "in_feasible_range",
        "intervals",
    ];
    /// The columns every file (of any version) has.
    pub const REQUIRED: [&'static str; 7] =
        ["gait", "speed", "converged", "cost_of_transport", "stride_time", "duty_factor", "solution"];

    /// The header line (with its newline).
    pub fn header() -> String {
        Self::COLUMNS.join(",") + "\n"
    }

    /// The row as a CSV line (with its newline), in [`LibraryRow::COLUMNS`] order.
    pub fn to_line(&self) -> String {
        let number = |v: Option<f64>, decimals: usize| v.map(|x| format!("{x:.decimals$}")).unwrap_or_default();
        let text = |v: &Option<String>| v.as_deref().map(quote).unwrap_or_default();
        let intervals: Vec<String> = self.intervals.iter().map(usize::to_string).collect();
        let fields = [
            quote(&self.gait),
            quote(&self.variant),
            format!("{:.2}", self.speed),
            self.converged.to_string(),
            number(self.cost_of_transport, 6),
            number(self.stride_time, 6),
            number(self.duty_factor, 6),
            shown(&self.iterations),
            shown(&self.starts),
            text(&self.best_start),
            number(self.wall_s, 3),
            text(&self.solution),
            shown(&self.in_feasible_range),
            intervals.join("/"),
        ];
        fields.join(",") + "\n"
    }

    /// Reads every row of a `library.csv` (any version: the columns after
    /// [`LibraryRow::REQUIRED`] may be absent).
    pub fn read_csv(file: &Path) -> Result<Vec<LibraryRow>, TableError> {
        let table = Table::read(file, &Self::REQUIRED)?;
        table.lines.iter().map(|(n, fields)| Self::from_fields(&table, *n, fields)).collect()
    }

    fn from_fields(table: &Table, n: usize, fields: &[String]) -> Result<LibraryRow, TableError> {
        let converged = table.boolean(n, fields, "converged")?;
        // A speed with a solution has its numbers; one without may leave them empty.
        let result = |column: &str| -> Result<Option<f64>, TableError> {
            if converged {
                table.number(n, fields, column).map(Some)
            } else {
                table.optional(n, fields, column)
            }
        };
        let text = |column: &str| -> Result<Option<String>, TableError> {
            Ok(table.optional_field(n, fields, column)?.filter(|s| !s.is_empty()).map(str::to_string))
        };
        let intervals = match table.optional_field(n, fields, "intervals")? {
            None | Some("") => Vec::new(),
            Some(list) => list
                .split('/')
                .map(|i| {
                    i.parse().map_err(|_| table.error(n, "intervals", format!("`{list}` is not a list like 10/10")))
                })
                .collect::<Result<_, _>>()?,
        };
        Ok(LibraryRow {
            gait: table.field(n, fields, "gait")?.to_string(),
            variant: text("variant")?.unwrap_or_else(|| NOMINAL.to_string()),
            speed: table.number(n, fields, "speed")?,
            converged,
            cost_of_transport: result("cost_of_transport")?,
            stride_time: result("stride_time")?,
            duty_factor: result("duty_factor")?,
            iterations: table.optional(n, fields, "iterations")?,
            starts: table.optional(n, fields, "starts")?,
            best_start: text("best_start")?,
            wall_s: table.optional(n, fields, "wall_s")?,
            solution: text("solution")?,
            in_feasible_range: table.optional(n, fields, "in_feasible_range")?,
            intervals,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_written_row_reads_back_as_itself() {
        let dir = std::env::temp_dir().join(format!("gaitopt-library-row-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let kept = LibraryRow {
            gait: "BG".into(),
            variant: "f10".into(),
            speed: 2.1,
            converged: true,
            cost_of_transport: Some(0.412345),
            stride_time: Some(0.25),
            duty_factor: Some(0.375),
            iterations: Some(31),
            starts: Some(4),
            best_start: Some("from_below".into()),
            wall_s: Some(10.5),
            solution: Some("BG.f10/2.10.solution.json".into()),
            in_feasible_range: Some(true),
            intervals: vec![10, 5, 10, 5],
        };
        let failed = LibraryRow {
            gait: "odd, \"quoted\" gait".into(),
            converged: false,
            cost_of_transport: None,
            stride_time: None,
            duty_factor: None,
            iterations: None,
            best_start: None,
            solution: None,
            in_feasible_range: Some(false),
            intervals: Vec::new(),
            ..kept.clone()
        };
        let text = LibraryRow::header() + &kept.to_line() + &failed.to_line();
        assert!(text.contains("\nBG,f10,2.10,true,0.412345,0.250000,0.375000,31,4,from_below,10.500,"), "{text}");
        std::fs::write(dir.join("library.csv"), &text).unwrap();
        assert_eq!(LibraryRow::read_csv(&dir.join("library.csv")).unwrap(), [kept, failed]);
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn the_shipped_tables_read_and_write_back_byte_for_byte() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR"));
        for table in [
            "results/paper",
            "results/authors/like_code",
            "results/authors/like_exact",
            "results/bounds3d",
            "results/gaits3d_coarse",
        ] {
            let file = root.join(table).join("library.csv");
            let rows = LibraryRow::read_csv(&file).unwrap();
            assert!(rows.len() > 10, "{table}: {} rows", rows.len());
            let written: String = LibraryRow::header() + &rows.iter().map(LibraryRow::to_line).collect::<String>();
            assert_eq!(written, std::fs::read_to_string(&file).unwrap(), "{table}");
        }
    }

    #[test]
    fn a_malformed_field_is_named_by_line_and_column() {
        let dir = std::env::temp_dir().join(format!("gaitopt-library-row-bad-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let file = dir.join("library.csv");
        let header = "gait,speed,converged,cost_of_transport,stride_time,duty_factor,solution";
        std::fs::write(&file, format!("{header}\nPF,2.00,true,,0.3,0.4,PF/2.00.solution.json\n")).unwrap();
        let error = LibraryRow::read_csv(&file).unwrap_err().to_string();
        assert!(error.ends_with("line 2, column `cost_of_transport`: `` is not a f64"), "{error}");
        std::fs::write(&file, format!("{header},intervals\nPF,2.00,false,,,,,10/x\n")).unwrap();
        let error = LibraryRow::read_csv(&file).unwrap_err().to_string();
        assert!(error.contains("column `intervals`: `10/x` is not a list"), "{error}");
        std::fs::remove_dir_all(&dir).ok();
    }
}
