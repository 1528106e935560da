//! `gaitopt import-frost LIBRARY.mat --gait GAIT [--model URDF] -o DIR`: the authors' FROST
//! solutions as our solution files, with a table of their costs and checks.

use std::path::PathBuf;

use anyhow::Context;
use clap::Args;

use gaitopt::frost::table::{self, ImportOptions, ImportRow};
use gaitopt::problem::Problem;

/// Arguments of `gaitopt import-frost`.
#[derive(Args)]
pub struct ImportFrostArgs {
    /// The authors' gait library (MAT 5), e.g. `PF_GaitLibrary.mat`.
    pub library: PathBuf,
    /// Its gait: PF, BE, BG, B2 or B0.
    #[arg(long)]
    pub gait: String,
    /// The URDF to evaluate the solutions on (their design's: a1Default, or a1f10 ... for the
    /// shifted libraries).
    #[arg(long, default_value = "models/a1.urdf")]
    pub model: PathBuf,
    /// Folder for `<speed>.solution.json`, `<speed>.problem.json`, `import.csv` and (with `--their-problem`) `their_problem_families.csv`, the violation of each family of their problem per speed.
    #[arg(short, long)]
    pub output: PathBuf,
    /// Our exact problem, re-solved from each speed (its speed and model replaced by the row's).
    #[arg(long)]
    pub exact_problem: Option<PathBuf>,
    /// The authors' problem: each speed's largest violation of it, and a re-solve of it.
    #[arg(long)]
    pub their_problem: Option<PathBuf>,
    /// Skip the re-solves.
    #[arg(long)]
    pub no_resolve: bool,
    /// Skip the re-solve of the authors' problem only (measure their solutions against it, and
    /// re-solve the exact problem).
    #[arg(long, conflicts_with = "no_resolve")]
    pub no_resolve_their: bool,
    /// The design's name in the table (`nominal`, or the study variant its model matches, e.g.
    /// `f10`), written on every row of `import.csv` for the report.
    #[arg(long, default_value = "nominal")]
    pub variant: String,
    /// Only these speeds of the library (comma-separated, m/s); all by default.
    #[arg(long, value_delimiter = ',')]
    pub speeds: Option<Vec<f64>>,
}

/// Runs the subcommand.
pub fn run(args: &ImportFrostArgs) -> anyhow::Result<()> {
    let load = |path: &Option<PathBuf>| path.as_deref().map(Problem::load).transpose();
    let options = ImportOptions {
        library: args.library.clone(),
        gait: args.gait.clone(),
        model: args.model.clone(),
        output: args.output.clone(),
        exact_problem: load(&args.exact_problem)?,
        their_problem: load(&args.their_problem)?,
        resolve_exact: !args.no_resolve,
        resolve_their: !args.no_resolve && !args.no_resolve_their,
        speeds: args.speeds.clone(),
    };
    println!(
        "{:>6} {:>10} {:>10} {:>8} {:>10}  verify (our exact problem on their grid)",
        "speed", "CostValue", "their obj", "ratio", "exact"
    );
    let rows = table::import_library(&options, |row: &ImportRow| {
        println!(
            "{:>6.2} {:>10.4} {:>10.4} {:>8.4} {:>10.4}  {}",
            row.speed,
            row.cost_value,
            row.cost_their_objective,
            row.cost_their_objective / row.cost_value,
            row.cost_exact,
            row.verify_exact
        );
    })?;
    let csv = args.output.join("import.csv");
    gaitopt::solution::write_atomically(&csv, table::to_csv(&rows, &args.gait, &args.variant).as_bytes())
        .with_context(|| format!("cannot write {}", csv.display()))?;
    let families = table::families_to_csv(&rows);
    if !families.is_empty() {
        let path = args.output.join("their_problem_families.csv");
        gaitopt::solution::write_atomically(&path, families.as_bytes())
            .with_context(|| format!("cannot write {}", path.display()))?;
    }
    println!("{} speeds imported; table written to {}", rows.len(), csv.display());
    Ok(())
}
