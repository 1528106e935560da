//! `gaitopt report DIR... [-o OUT] [--authors-problem DIR]... [--imports DIR]...`: the paper's
//! figures, tables and claims from study directories (`--authors-problem`: the same study on the
//! authors' problem; `--imports`: the authors' own solutions imported by `gaitopt import-frost`).

use std::path::PathBuf;

use anyhow::Context;
use clap::Args;

use gaitopt::report::imports::ImportTable;
use gaitopt::report::library::AuthorsLibrary;
use gaitopt::report::{write_report, ReportInput, StudyResults};

/// Arguments of `gaitopt report`.
#[derive(Args)]
pub struct ReportArgs {
    /// Study directories (one study, or several shards of it), each with `library.csv`.
    #[arg(required = true)]
    pub dirs: Vec<PathBuf>,
    /// Folder for the figures and `report.md` (created if missing).
    #[arg(short, long, default_value = "report")]
    pub output: PathBuf,
    /// Directories of the same study run on the authors' problem (`studies/authors_code.json`).
    #[arg(long)]
    pub authors_problem: Vec<PathBuf>,
    /// Folders of `gaitopt import-frost` (each holding `import.csv`, or subfolders that do).
    #[arg(long)]
    pub imports: Vec<PathBuf>,
    /// The authors' library (CSV); default: the study file's `reference_library`.
    #[arg(long)]
    pub authors: Option<PathBuf>,
}

/// Runs the subcommand.
pub fn run(args: &ReportArgs) -> anyhow::Result<bool> {
    let study = StudyResults::load(&args.dirs)?;
    let authors_file = match &args.authors {
        Some(f) => Some(f.clone()),
        None => match (&study.reference_library, study.find_reference_library()) {
            (_, Some(found)) => Some(found),
            (Some(name), None) => anyhow::bail!(
                "the study names the authors' library `{}`, found neither next to the study directories nor in studies/; \
                 pass it with --authors FILE",
                name.display()
            ),
            (None, None) => None,
        },
    };
    let authors = authors_file.as_deref().map(AuthorsLibrary::load).transpose()?;
    let authors_problem =
        if args.authors_problem.is_empty() { None } else { Some(StudyResults::load(&args.authors_problem)?) };
    let imports = ImportTable::read_all(&args.imports)?;
    let input = ReportInput { study, authors, authors_file, authors_problem, imports };
    let written = write_report(&input, &args.output).context("the report")?;
    for file in &written {
        println!("wrote {}", file.display());
    }
    Ok(true)
}
