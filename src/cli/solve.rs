//! `gaitopt solve PROBLEM [-o OUT] [--warm-start SOLUTION]`: solve, print a summary, write the
//! solution file.

use std::path::PathBuf;

use anyhow::Context;
use clap::Args;

use gaitopt::problem::Problem;
use gaitopt::solution::SolutionFile;
use gaitopt::solve::{self, SolveOptions};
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
    /// Ipopt's print level (overrides the problem file's).
    #[arg(long)]
    pub print_level: Option<i64>,
    /// Any Ipopt option, as NAME=VALUE (repeatable; overrides the problem file's).
    #[arg(long = "ipopt", value_name = "NAME=VALUE")]
    pub ipopt: Vec<String>,
}

/// Runs the subcommand; returns whether the solve converged.
pub fn run(args: &SolveArgs) -> anyhow::Result<bool> {
    let problem = Problem::load(&args.problem)?;
    let mut options = SolveOptions { warm_start: args.warm_start.clone(), ..SolveOptions::default() };
    if let Some(level) = args.print_level {
        options.ipopt_overrides.push(("print_level".into(), level.into()));
    }
    for option in &args.ipopt {
        let (name, value) = option.split_once('=').with_context(|| format!("--ipopt {option}: expected NAME=VALUE"))?;
        // A value that reads as JSON (a number) is passed as such, anything else as a string.
        let value = serde_json::from_str::<serde_json::Value>(value)
            .ok()
            .filter(|v| v.is_number())
            .unwrap_or_else(|| serde_json::Value::String(value.to_string()));
        options.ipopt_overrides.push((name.to_string(), value));
    }
    eprintln!("gaitopt: solving {} ({})", args.problem.display(), problem.gait.describe());
    let solution = solve::solve(&problem, &options, |_| true)?;
    let output = args.output.clone().unwrap_or_else(|| solve::default_output(&args.problem));
    solution.save(&output).with_context(|| format!("cannot write the solution to {}", output.display()))?;
    print_summary(&solution);
    println!("solution written to {}", output.display());
    let report = verify::verify_against(&solution, &problem, &Tolerances::default())
        .with_context(|| format!("cannot verify the solution in {}", output.display()))?;
    println!("\n{report}");
    Ok(solution.converged && report.passed)
}

/// Prints the summary block of a solution.
pub fn print_summary(solution: &SolutionFile) {
    let s = &solution.summary;
    println!();
    println!("status              {}{}", solution.status, if solution.converged { "" } else { "  (NOT CONVERGED)" });
    println!("gait                {} at {} m/s", solution.gait, solution.speed);
    println!("NLP size            {} variables, {} constraints", s.size.0, s.size.1);
    println!("iterations          {}", s.iterations);
    println!(
        "wall time           {:.3} s = set-up {:.3} s + Ipopt {:.3} s + evaluations {:.3} s",
        s.setup_seconds + s.ipopt_seconds + s.evaluation_seconds,
        s.setup_seconds,
        s.ipopt_seconds,
        s.evaluation_seconds
    );
    println!("cost of transport   {:.4}", s.cost_of_transport);
    println!("stride time         {:.4} s", s.stride_time);
    let durations: Vec<String> = solution.domains.iter().map(|d| format!("{} {:.4}", d.name, d.duration)).collect();
    println!("domain durations    {}", durations.join(", "));
    let duty: Vec<String> = solution.groups.iter().zip(&s.duty_factor).map(|(g, d)| format!("{g} {d:.3}")).collect();
    println!("duty factor         {} (mean {:.3})", duty.join(", "), s.mean_duty_factor);
    println!("max violation       {:.2e}", s.max_violation);
    let a = &solution.analysis;
    println!("joint work (J)      stance +/-        swing +/-");
    for w in &a.joint_work {
        println!(
            "  {:<16} {:>7.2} {:>7.2}   {:>7.2} {:>7.2}",
            w.joint, w.stance_positive, w.stance_negative, w.swing_positive, w.swing_negative
        );
    }
    let losses: f64 = a.impact_losses.iter().sum();
    println!("net motor work      {:.3} J, kinetic energy lost in impacts {:.3} J", a.net_work, losses);
}
