//! `gaitopt solve PROBLEM [-o OUT] [--warm-start SOLUTION]`: solve, print a summary, write the
//! solution file. Ctrl-C stops Ipopt at its next iteration and writes the iterate marked
//! interrupted; a second Ctrl-C exits at once.

use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::sync::Arc;

use anyhow::Context;
use clap::Args;

use super::Outcome;
use gaitopt::problem::Problem;
use gaitopt::solution::{Stop, WarmStartPoint};
use gaitopt::solve::{self, SolveOptions, WarmStart};
use gaitopt::verify::{self, Tolerances};

/// Arguments of `gaitopt solve`.
#[derive(Args)]
pub struct SolveArgs {
    /// The problem file (JSON).
    pub problem: PathBuf,
    /// Where to write the solution (default: `<problem stem>.solution.json` here).
    #[arg(short, long)]
    pub output: Option<PathBuf>,
    /// Start from this earlier solution (also one of another speed or node count).
    #[arg(long)]
    pub warm_start: Option<PathBuf>,
    /// Which iterate of the earlier solution to start from: the one its solve kept before the
    /// end (`kept`, fewer iterations for one neighbouring problem) or its optimum (`optimum`,
    /// what studies and sweeps continue from).
    #[arg(long, value_enum, default_value_t = StartPoint::Kept, requires = "warm_start")]
    pub warm_start_from: StartPoint,
    /// Ipopt's print level, 0 to 12 (overrides the problem file's).
    #[arg(long, allow_hyphen_values = true, value_parser = clap::value_parser!(i64).range(0..=12))]
    pub print_level: Option<i64>,
    /// Wall-clock limit of the solve in seconds (overrides the problem file's `time_limit`).
    #[arg(long, value_name = "SECONDS", allow_hyphen_values = true, value_parser = super::parse_seconds)]
    pub time_limit: Option<f64>,
    /// Any Ipopt option, as NAME=VALUE (repeatable; overrides the problem file's).
    #[arg(long = "ipopt", value_name = "NAME=VALUE", value_parser = parse_ipopt_option)]
    pub ipopt: Vec<(String, serde_json::Value)>,
}

/// `--warm-start-from`: [`WarmStartPoint`] on the command line.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum StartPoint {
    /// The iterate the earlier solve kept before its end (its optimum if it kept none).
    Kept,
    /// The earlier solve's optimum.
    Optimum,
}

/// Parses `--ipopt NAME=VALUE`: a value that reads as a JSON number is passed as a number,
/// anything else as a string (Ipopt's registry checks both when the solve starts).
fn parse_ipopt_option(option: &str) -> Result<(String, serde_json::Value), String> {
    let (name, value) = option.split_once('=').ok_or_else(|| format!("`{option}`: expected NAME=VALUE"))?;
    if name.is_empty() || value.is_empty() {
        return Err(format!("`{option}`: expected NAME=VALUE with both parts"));
    }
    let value = serde_json::from_str::<serde_json::Value>(value)
        .ok()
        .filter(|v| v.is_number())
        .unwrap_or_else(|| serde_json::Value::String(value.to_string()));
    Ok((name.to_string(), value))
}

/// A flag set by the first Ctrl-C; the second one exits at once with status 130.
fn interrupt_flag() -> anyhow::Result<Arc<AtomicBool>> {
    use signal_hook::consts::SIGINT;
    let flag = Arc::new(AtomicBool::new(false));
    // Registered first, so that it sees the flag as the previous signal left it.
    signal_hook::flag::register_conditional_shutdown(SIGINT, 130, Arc::clone(&flag))
        .context("cannot install the Ctrl-C handler")?;
    signal_hook::flag::register(SIGINT, Arc::clone(&flag)).context("cannot install the Ctrl-C handler")?;
    Ok(flag)
}

/// Runs the subcommand.
pub fn run(args: &SolveArgs) -> anyhow::Result<Outcome> {
    let problem = Problem::load(&args.problem)?;
    let output = args.output.clone().unwrap_or_else(|| default_output(&args.problem));
    gaitopt::solution::check_writable(&output)
        .with_context(|| format!("{}: cannot write the solution there", output.display()))?;
    let cancel = interrupt_flag()?;
    let mut options = SolveOptions {
        warm_start: args.warm_start.clone().map(WarmStart::File),
        warm_start_point: match args.warm_start_from {
            StartPoint::Kept => WarmStartPoint::KeptIterate,
            StartPoint::Optimum => WarmStartPoint::Optimum,
        },
        time_limit: args.time_limit,
        cancel: Some(Arc::clone(&cancel)),
        ..SolveOptions::default()
    };
    if let Some(level) = args.print_level {
        options.ipopt_overrides.push(("print_level".into(), level.into()));
    }
    options.ipopt_overrides.extend(args.ipopt.iter().cloned());
    eprintln!("gaitopt: solving {} ({})", args.problem.display(), problem.gait().describe());
    let solution = solve::solve(&problem, &options, |_| true)?;
    solution.save(&output).with_context(|| format!("cannot write the solution to {}", output.display()))?;
    println!("\n{solution}");
    println!("solution written to {}", output.display());
    if solution.stopped == Some(Stop::Interrupted) {
        eprintln!("gaitopt: interrupted (Ctrl-C); the iterate is written, marked interrupted");
        return Ok(Outcome::Interrupted);
    }
    match verify::verify_against(&solution, &problem, &Tolerances::default()) {
        Ok(report) => {
            println!("\n{report}");
            Ok((solution.converged && report.passed).into())
        }
        // An iterate Ipopt gave up on may be beyond checking (NaN, a singular state): the solve's
        // failure is the news, reported with Ipopt's status above.
        Err(err) if !solution.converged => {
            eprintln!("gaitopt: the unconverged iterate in {} cannot be verified: {err}", output.display());
            Ok(Outcome::NotReached)
        }
        Err(err) => Err(err).with_context(|| format!("cannot verify the solution in {}", output.display())),
    }
}

/// Where `gaitopt solve` writes a problem's solution by default: `<stem>.solution.json` in the
/// current folder.
fn default_output(problem: &Path) -> PathBuf {
    let stem = problem.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "problem".into());
    PathBuf::from(format!("{stem}.solution.json"))
}
