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
}

fn main() {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Model(args) => cli::model::run(&args),
    };
    if let Err(err) = result {
        eprintln!("error: {err:#}");
        std::process::exit(1);
    }
}
