//! `gaitopt report`: the paper's figures, tables and claims from one or more study directories,
//! and the animation of a solution.
//!
//! The report reads study directories (`library.csv`, `study.json`) and solution files; it never
//! solves. [`library`] reads the numbers, [`claims`] evaluates the paper's claims on them,
//! [`figures`] draws Figs. 3 to 5 (SVG and PNG), [`stick`] turns a solution into stick figures
//! for the key frames of Fig. 2 and the animation ([`animate`]), and [`markdown`] writes
//! `report.md`.

pub mod animate;
pub mod claims;
pub mod figures;
pub mod imports;
pub mod library;
pub mod markdown;
pub mod stick;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use crate::problem::Problem;
use crate::solution::SolutionFile;
use crate::study::spec::{StudyError, StudyFile, NOMINAL};
use crate::study::table::TableError;
use library::{AuthorsLibrary, LibraryTable};

/// A report that could not be made.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    /// An input file is missing or malformed.
    #[error("{file}: {reason}")]
    Input {
        /// The file.
        file: PathBuf,
        /// What is wrong.
        reason: String,
    },
    /// A study file could not be read.
    #[error(transparent)]
    StudyFile(#[from] StudyError),
    /// An output could not be written or drawn.
    #[error("{file}: cannot write: {reason}")]
    Output {
        /// The file.
        file: PathBuf,
        /// What went wrong.
        reason: String,
    },
}

/// The problem a solution was solved from, found by [`SolutionFile::problem_file`].
pub fn problem_of(solution_path: &Path, solution: &SolutionFile) -> Result<Problem, ReportError> {
    let written = &solution.problem;
    let Some(found) = solution.problem_file(solution_path) else {
        return Err(ReportError::Input {
            file: solution_path.to_path_buf(),
            reason: format!(
                "its problem file `{}` is neither found as written nor next to the solution or in its parent folders",
                written.display()
            ),
        });
    };
    Problem::load(&found).map_err(|e| ReportError::Input { file: found.clone(), reason: e.to_string() })
}

impl From<TableError> for ReportError {
    fn from(e: TableError) -> ReportError {
        ReportError::Input { file: e.file, reason: e.reason }
    }
}

/// The results of a study run as the report reads them (not [`crate::study::Study`], the study
/// file to run), one design at a time: its merged library and its kept solutions, loaded on
/// demand.
pub struct StudyResults {
    /// The study directories (shards) it was read from.
    pub dirs: Vec<PathBuf>,
    /// The merged library of this design (the nominal robot's unless [`StudyResults::design`] chose
    /// another).
    pub library: LibraryTable,
    /// The study file's `reference_library` as written, if any.
    pub reference_library: Option<PathBuf>,
    /// Every design's rows, as read.
    rows: Vec<library::Row>,
    solutions: std::cell::RefCell<BTreeMap<PathBuf, std::rc::Rc<SolutionFile>>>,
}

impl StudyResults {
    /// Reads the shards of one study: every `DIR/library.csv` (the nominal robot's rows make
    /// [`StudyResults::library`]), and the first `DIR/study.json` that names a reference library.
    pub fn load(dirs: &[PathBuf]) -> Result<StudyResults, ReportError> {
        let rows = LibraryTable::read_all(dirs)?;
        let library = LibraryTable::from_rows(rows.clone(), NOMINAL);
        let mut reference_library = None;
        for dir in dirs {
            let file = dir.join("study.json");
            if !file.exists() {
                continue;
            }
            if let Some(reference) = StudyFile::read(&file)?.reference_library {
                reference_library.get_or_insert(reference);
            }
        }
        Ok(StudyResults { dirs: dirs.to_vec(), library, reference_library, rows, solutions: Default::default() })
    }

    /// A study made of rows alone (no directory, no solutions), e.g. for tests of the claims.
    pub fn from_library(library: LibraryTable) -> StudyResults {
        let rows = library.rows.clone();
        StudyResults { dirs: Vec::new(), library, reference_library: None, rows, solutions: Default::default() }
    }

    /// The designs (study variants) the study has rows of: `nominal` first, then the others by
    /// name.
    pub fn designs(&self) -> Vec<String> {
        let mut names: Vec<String> = self.rows.iter().map(|r| r.variant.clone()).collect();
        names.sort_by_key(|n| (n != NOMINAL, n.clone()));
        names.dedup();
        names
    }

    /// The same study seen through another of its designs (`nominal`, `f10`, ...).
    pub fn design(&self, variant: &str) -> StudyResults {
        StudyResults {
            dirs: self.dirs.clone(),
            library: LibraryTable::from_rows(self.rows.clone(), variant),
            reference_library: self.reference_library.clone(),
            rows: self.rows.clone(),
            solutions: Default::default(),
        }
    }

    /// The kept solution of a gait at a speed, if the study has one.
    pub fn solution(&self, gait: &str, speed: f64) -> Result<Option<std::rc::Rc<SolutionFile>>, ReportError> {
        let Some(path) = self.library.at(gait, speed).and_then(|r| r.solution.clone()) else { return Ok(None) };
        if let Some(s) = self.solutions.borrow().get(&path) {
            return Ok(Some(s.clone()));
        }
        let solution = SolutionFile::load(&path)
            .map_err(|e| ReportError::Input { file: path.clone(), reason: format!("solution file: {e}") })?;
        let solution = std::rc::Rc::new(solution);
        self.solutions.borrow_mut().insert(path, solution.clone());
        Ok(Some(solution))
    }

    /// Finds the authors' library the study names: as written if absolute, else next to a study
    /// directory, its parent, or in `studies/` of the working directory (where the study files
    /// live in the repository).
    pub fn find_reference_library(&self) -> Option<PathBuf> {
        let name = self.reference_library.as_ref()?;
        if name.is_absolute() {
            return Some(name.clone());
        }
        let mut candidates: Vec<PathBuf> = Vec::new();
        for dir in &self.dirs {
            candidates.push(dir.join(name));
            if let Some(file_name) = name.file_name() {
                candidates.push(dir.join(file_name));
            }
            if let Some(parent) = dir.parent() {
                candidates.push(parent.join(name));
            }
        }
        candidates.push(Path::new("studies").join(name));
        candidates.into_iter().find(|c| c.is_file())
    }
}

/// What to put in a report.
pub struct ReportInput {
    /// The study (our exact problem; every design it holds).
    pub study: StudyResults,
    /// The authors' library, if found.
    pub authors: Option<AuthorsLibrary>,
    /// Where it came from (for the report's text).
    pub authors_file: Option<PathBuf>,
    /// The same study on the authors' problem (`studies/authors_code.json`), if given.
    pub authors_problem: Option<StudyResults>,
    /// The authors' own solutions imported by `gaitopt import-frost`, one table per gait and design.
    pub imports: Vec<imports::ImportTable>,
}

/// Writes every figure and `report.md` into `out`; returns the files written.
pub fn write_report(input: &ReportInput, out: &Path) -> Result<Vec<PathBuf>, ReportError> {
    std::fs::create_dir_all(out).map_err(|e| ReportError::Output { file: out.to_path_buf(), reason: e.to_string() })?;
    let mut written = Vec::new();
    let mut figures = figures::Figures::default();
    for design in input.study.designs() {
        let study = input.study.design(&design);
        let note = figures::fig3_speed(&study, input.authors.as_ref(), out, &mut written)?;
        figures.fig3.push((design, note));
    }
    figures.fig4 = figures::fig4_joint_work(&input.study, out, &mut written)?;
    figures.fig5 = figures::fig5_angular_momentum(&input.study, out, &mut written)?;
    figures.fig2 = stick::fig2_keyframes(&input.study, out, &mut written)?;
    let claims = claims::Claims {
        exact: claims::evaluate(&input.study)?,
        authors_problem: input.authors_problem.as_ref().map(claims::evaluate).transpose()?,
    };
    let text = markdown::report(input, &figures, &claims)?;
    let file = out.join("report.md");
    std::fs::write(&file, text).map_err(|e| ReportError::Output { file: file.clone(), reason: e.to_string() })?;
    written.push(file);
    Ok(written)
}
