//! `gaitopt sweep PROBLEM --speeds LIST -o DIR`: the problem at many speeds, a table and a CSV.

use std::path::{Path, PathBuf};

use anyhow::{bail, Context};
use clap::Args;

use gaitopt::problem::Problem;
use gaitopt::solution::SolutionFile;
use gaitopt::sweep::{self, SweepPoint};

/// Arguments of `gaitopt sweep`.
#[derive(Args)]
pub struct SweepArgs {
    /// The problem file (JSON); its speed is replaced by each of the sweep's.
    pub problem: PathBuf,
    /// Speeds in m/s: a comma-separated list (`1,1.5,2`) or `FROM:TO:STEP` (`0.5:5:0.25`), at
    /// most 1000.
    #[arg(long, allow_hyphen_values = true, value_parser = |s: &str| parse_speeds(s).map(Speeds).map_err(|e| e.to_string()))]
    pub speeds: Speeds,
    /// Folder for the solution files, the problem at each speed beside its solution, and
    /// `<stem>_sweep.csv` (created if missing).
    #[arg(short, long, default_value = "sweep")]
    pub output: PathBuf,
}

/// The most speeds one sweep may have.
const MAX_SPEEDS: usize = 1000;

/// The parsed `--speeds`.
#[derive(Clone, Debug)]
pub struct Speeds(Vec<f64>);

/// Parses `--speeds`.
fn parse_speeds(text: &str) -> anyhow::Result<Vec<f64>> {
    let number = |s: &str| s.trim().parse::<f64>().with_context(|| format!("--speeds: `{s}` is not a number"));
    let speeds: Vec<f64> = if text.contains(':') {
        let parts: Vec<&str> = text.split(':').collect();
        let [from, to, step] = parts[..] else { bail!("--speeds: expected FROM:TO:STEP, got `{text}`") };
        let (from, to, step) = (number(from)?, number(to)?, number(step)?);
        if !(step > 0.0 && from <= to) {
            bail!("--speeds: FROM:TO:STEP needs FROM <= TO and STEP > 0, got `{text}`");
        }
        let count = ((to - from) / step + 1e-9).floor() + 1.0;
        if count.is_nan() || count > MAX_SPEEDS as f64 {
            bail!("--speeds: `{text}` makes {count:.3e} speeds; the limit is {MAX_SPEEDS}");
        }
        let count = count as usize;
        (0..count).map(|i| from + step * i as f64).collect()
    } else {
        text.split(',').map(number).collect::<anyhow::Result<_>>()?
    };
    if speeds.len() > MAX_SPEEDS {
        bail!("--speeds: {} speeds; the limit is {MAX_SPEEDS}", speeds.len());
    }
    if let Some(bad) = speeds.iter().find(|v| !(v.is_finite() && **v > 0.0)) {
        bail!("--speeds: every speed must be positive (the cost of transport divides by the distance), got {bad}");
    }
    Ok(speeds)
}

/// Runs the subcommand; returns whether every speed converged.
pub fn run(args: &SweepArgs) -> anyhow::Result<bool> {
    let problem = Problem::load(&args.problem)?;
    let speeds = &args.speeds.0;
    std::fs::create_dir_all(&args.output).with_context(|| format!("cannot create {}", args.output.display()))?;
    println!("{:>7} {:>6} {:>5} {:>8} {:>8}  durations", "speed", "iters", "warm", "COT", "stride");
    let stem = args.problem.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "problem".into());
    let mut written = Ok(());
    let rows = sweep::sweep(&problem, speeds, |r| {
        written = write_point(&problem, r, &args.output, &stem);
        let durations: Vec<String> = r.domain_durations.iter().map(|d| format!("{d:.3}")).collect();
        println!(
            "{:>7.2} {:>6} {:>5} {:>8.4} {:>8.4}  {}{}",
            r.speed,
            r.iterations,
            if r.warm_started { "yes" } else { "no" },
            r.cost_of_transport,
            r.stride_time,
            durations.join(" "),
            if r.converged { String::new() } else { format!("  NOT CONVERGED: {}", r.status) }
        );
        written.is_ok()
    })?;
    written?;
    let csv = args.output.join(format!("{stem}_sweep.csv"));
    std::fs::write(&csv, sweep::to_csv(&rows)).with_context(|| format!("cannot write {}", csv.display()))?;
    println!("table written to {}", csv.display());
    Ok(rows.iter().all(|r| r.converged))
}

/// Writes a row's solution and, beside it, the problem at its speed that the solution names (so
/// that `gaitopt verify` checks it against the problem it solves).
fn write_point(problem: &Problem, row: &SweepPoint, folder: &Path, stem: &str) -> anyhow::Result<()> {
    let name = format!("{stem}_{:.2}ms", row.speed);
    let problem_name = PathBuf::from(format!("{name}.problem.json"));
    let problem_path = folder.join(&problem_name);
    // Its paths as resolved may be relative to the working folder: absolute, they hold anywhere.
    let mut file = problem.with_speed(row.speed)?.into_file();
    file.resolve_paths(&std::env::current_dir().context("cannot read the working folder")?);
    let text = file.to_json(&problem_path)?;
    gaitopt::solution::write_atomically(&problem_path, text.as_bytes())
        .with_context(|| format!("cannot write the problem to {}", problem_path.display()))?;
    let solution = SolutionFile { problem: problem_name, ..(*row.solution).clone() };
    let path = folder.join(format!("{name}.solution.json"));
    solution.save(&path).with_context(|| format!("cannot write the solution to {}", path.display()))
}

#[cfg(test)]
mod tests {
    use super::parse_speeds;

    #[test]
    fn speed_lists_and_ranges_parse_and_bad_ones_are_refused() {
        assert_eq!(parse_speeds("1,1.5, 2").unwrap(), vec![1.0, 1.5, 2.0]);
        assert_eq!(parse_speeds("0.5:1.5:0.5").unwrap(), vec![0.5, 1.0, 1.5]);
        assert!(parse_speeds("0:1:0.5").unwrap_err().to_string().contains("positive"));
        assert!(parse_speeds("1:2").unwrap_err().to_string().contains("FROM:TO:STEP"));
        assert!(parse_speeds("2:1:0.5").is_err());
        assert!(parse_speeds("fast").unwrap_err().to_string().contains("`fast`"));
        assert!(parse_speeds("0.5:5:1e-300").unwrap_err().to_string().contains("limit"));
        assert!(parse_speeds("1:2:nan").is_err() && parse_speeds("nan").is_err() && parse_speeds("inf").is_err());
    }
}
