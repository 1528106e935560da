//! The `gaitopt` command line: parse, call the library, print.

mod cli;

use clap::{Parser, Subcommand};
use cli::Outcome;

/// Optimal gaits of legged robots by trajectory optimization.
#[derive(Parser)]
#[command(name = "gaitopt", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Evaluate a robot model at given states and print its dynamics terms as JSON.
    Model(cli::model::ModelArgs),
    /// Solve a gait problem file and write its solution.
    Solve(cli::solve::SolveArgs),
    /// Run a study file: every gait over a grid of speeds, multi-start, parallel, resumable.
    Study(cli::study::StudyArgs),
    /// One start of a study (run by `gaitopt study` in a child process).
    #[command(name = "study-worker", hide = true)]
    StudyWorker(cli::study::WorkerArgs),
    /// Solve a problem at many speeds, each warm-started from the previous one.
    Sweep(cli::sweep::SweepArgs),
    /// Re-check a solution's physics in the full model and simulate it; fails if it does not hold.
    Verify(cli::verify::VerifyArgs),
    /// Draw the paper's figures and evaluate its claims from study directories.
    #[cfg(feature = "report")]
    Report(cli::report::ReportArgs),
    /// Animate a solution (SVG or HTML, for any browser).
    #[cfg(feature = "report")]
    Animate(cli::animate::AnimateArgs),
    /// Import the authors' FROST gait library as solution files, with their costs and checks.
    #[command(name = "import-frost")]
    ImportFrost(cli::import_frost::ImportFrostArgs),
}

fn main() {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(err) => {
            // Bad command-line values are bad input (exit 1); --help and --version are not errors.
            let _ = err.print();
            std::process::exit(if err.use_stderr() { 1 } else { 0 });
        }
    };
    let result = match cli.command {
        Command::Model(args) => cli::model::run(&args).map(|()| Outcome::Reached),
        Command::Solve(args) => cli::solve::run(&args),
        Command::Study(args) => cli::study::run(&args).map(Outcome::from),
        Command::StudyWorker(args) => cli::study::run_worker(&args).map(Outcome::from),
        Command::Sweep(args) => cli::sweep::run(&args).map(Outcome::from),
        Command::Verify(args) => cli::verify::run(&args).map(Outcome::from),
        #[cfg(feature = "report")]
        Command::Report(args) => cli::report::run(&args).map(Outcome::from),
        #[cfg(feature = "report")]
        Command::Animate(args) => cli::animate::run(&args).map(Outcome::from),
        Command::ImportFrost(args) => cli::import_frost::run(&args).map(|()| Outcome::Reached),
    };
    match result {
        Ok(Outcome::Reached) => {}
        // The command ran but did not reach its goal (e.g. Ipopt did not converge); it said why.
        Ok(Outcome::NotReached) => std::process::exit(2),
        Ok(Outcome::Interrupted) => std::process::exit(130),
        Err(err) => {
            eprintln!("error: {}", message_of(&err));
            std::process::exit(1);
        }
    }
}

/// The error and its causes in one line, skipping a cause whose text the message already holds
/// (the library's errors quote their cause).
fn message_of(err: &anyhow::Error) -> String {
    let mut message = err.to_string();
    for cause in err.chain().skip(1) {
        let text = cause.to_string();
        if !message.contains(&text) {
            message.push_str(": ");
            message.push_str(&text);
        }
    }
    message
}
