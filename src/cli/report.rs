//! `gaitopt report DIR... [-o OUT] [--paper-settings DIR]...`: the paper's figures, tables and
//! claims from study directories (`--paper-settings`: the same study on the authors' problem).

use std::path::PathBuf;

use anyhow::Context;
use clap::Args;

use gaitopt::report::library::AuthorsLibrary;
use gaitopt::report::{write_report, ReportInput, Study};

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
    #[arg(long = "paper-settings")]
    pub paper_settings: Vec<PathBuf>,
    /// The authors' library (CSV); default: the study file's `reference_library`.
    #[arg(long)]
    pub authors: Option<PathBuf>,
}

/// Runs the subcommand.
pub fn run(args: &ReportArgs) -> anyhow::Result<bool> {
    let study = Study::load(&args.dirs)?;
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
    let paper_settings = if args.paper_settings.is_empty() { None } else { Some(Study::load(&args.paper_settings)?) };
    let input = ReportInput { study, authors, authors_file, paper_settings };
    let written = write_report(&input, &args.output).context("the report")?;
    for file in &written {
        println!("wrote {}", file.display());
    }
    Ok(true)
}
