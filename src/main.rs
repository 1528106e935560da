//! The `gaitopt` command line: parse, call the library, print.

mod cli;

use clap::{Parser, Subcommand};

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
    /// Re-check a solution's physics in the full model and simulate it; fails if it does not hold.
    Verify(cli::verify::VerifyArgs),
}

fn main() {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Model(args) => cli::model::run(&args).map(|()| true),
        Command::Solve(args) => cli::solve::run(&args),
        Command::Verify(args) => cli::verify::run(&args),
    };
    match result {
        Ok(true) => {}
        // The command ran but did not reach its goal (e.g. Ipopt did not converge); it said why.
        Ok(false) => std::process::exit(2),
        Err(err) => {
            eprintln!("error: {err:#}");
            std::process::exit(1);
        }
    }
}
