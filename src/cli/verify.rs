//! `gaitopt verify SOLUTION [--json OUT]`: re-check a solution's physics independently of the
//! NLP, print the table, optionally write the report as JSON; exits non-zero if it fails.

use std::io::Write;
use std::path::PathBuf;

use anyhow::Context;
use clap::Args;

use gaitopt::problem::Problem;
use gaitopt::solution::SolutionFile;
use gaitopt::verify::{self, Tolerances};

/// Arguments of `gaitopt verify`.
#[derive(Args)]
pub struct VerifyArgs {
    /// The solution file (JSON) written by `gaitopt solve`.
    pub solution: PathBuf,
    /// Also write the full report here as JSON.
    #[arg(long)]
    pub json: Option<PathBuf>,
}

/// Runs the subcommand; returns whether the solution passed.
pub fn run(args: &VerifyArgs) -> anyhow::Result<bool> {
    if let Some(out) = &args.json {
        gaitopt::solution::check_writable(out)
            .with_context(|| format!("{}: cannot write the report there", out.display()))?;
    }
    let solution = SolutionFile::load(&args.solution)?;
    let problem_file = solution.problem_file(&args.solution).unwrap_or_else(|| solution.problem.clone());
    let problem = Problem::load(&problem_file)?;
    let report = verify::verify_against(&solution, &problem, &Tolerances::default())
        .with_context(|| format!("cannot verify {}", args.solution.display()))?;
    let mut stdout = std::io::stdout().lock();
    writeln!(stdout, "{report}")?;
    if let Some(out) = &args.json {
        let text = serde_json::to_string_pretty(&report)?;
        gaitopt::solution::write_atomically(out, text.as_bytes())
            .with_context(|| format!("cannot write the report to {}", out.display()))?;
        writeln!(stdout, "report written to {}", out.display())?;
    }
    Ok(report.passed)
}
