//! `gaitopt study STUDY [-o DIR] [--jobs N] [--shard K/N] [--restart] [--merge DIR...]`: the
//! whole study with progress bars (plain lines when stdout is no terminal), then each gait's
//! feasible range and lowest cost of transport.

use std::collections::HashMap;
use std::io::IsTerminal;
use std::path::PathBuf;
use std::time::Instant;

use anyhow::Context;
use clap::Args;
use indicatif::{MultiProgress, ProgressBar, ProgressStyle};

use gaitopt::study::{self, ledger, worker, Event, Progress, RunOptions, Shard, StartId, StartRecord, Study};

/// Arguments of `gaitopt study`.
#[derive(Args)]
pub struct StudyArgs {
    /// The study file (JSON), e.g. `studies/paper.json`.
    pub study: PathBuf,
    /// The study directory (created, or resumed when it holds an unfinished run of this study).
    #[arg(short, long)]
    pub output: Option<PathBuf>,
    /// Child processes at a time (default: the number of cores).
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Run only part K of N (by gait and speed segment), e.g. `--shard 2/4`.
    #[arg(long, value_name = "K/N")]
    pub shard: Option<String>,
    /// Discard a directory that holds a run of another study, shard or problem file.
    #[arg(long)]
    pub restart: bool,
    /// Merge these study directories (shards of this study) into `-o DIR` instead of solving.
    #[arg(long, value_name = "DIR", num_args = 1..)]
    pub merge: Vec<PathBuf>,
}

/// Arguments of the hidden worker: one start described as JSON.
#[derive(Args)]
pub struct WorkerArgs {
    /// The job.
    pub job: String,
}

/// Runs one start in this process (a child of `gaitopt study`).
pub fn run_worker(args: &WorkerArgs) -> anyhow::Result<bool> {
    let record = worker::worker_main(&args.job)?;
    Ok(record.usable())
}

/// Runs the subcommand; returns whether every gait has a solution at its seed speed.
pub fn run(args: &StudyArgs) -> anyhow::Result<bool> {
    let clock = Instant::now();
    let study = Study::load(&args.study)?;
    let stem = args.study.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "study".into());
    let dir = args.output.clone().unwrap_or_else(|| PathBuf::from(format!("study-{stem}")));
    if !args.merge.is_empty() {
        let done = ledger::merge(&study, &args.merge, &dir)?;
        println!("merged {} starts from {} directories into {}", done.len(), args.merge.len(), dir.display());
        return Ok(print_summary(&study, &done));
    }
    let shard = args.shard.as_deref().map(Shard::parse).transpose()?.unwrap_or(Shard::WHOLE);
    let jobs = args.jobs.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    if jobs == 0 {
        anyhow::bail!("--jobs: needs at least 1");
    }
    let exe = std::env::current_exe().context("cannot find the gaitopt executable for the workers")?;
    let options = RunOptions { jobs, shard, restart: args.restart, exe };
    let mut display = Display::new(std::io::stdout().is_terminal());
    let done = study::run(&study, &dir, &options, &mut |event| display.show(&event))?;
    display.finish();
    println!(
        "study {} finished in {:.1} s ({} starts, {} workers); results in {}",
        args.study.display(),
        clock.elapsed().as_secs_f64(),
        done.len(),
        jobs,
        dir.display()
    );
    Ok(print_summary(&study, &done))
}

/// Prints each gait's feasible range and lowest cost of transport; whether every gait has one.
fn print_summary(study: &Study, done: &HashMap<StartId, StartRecord>) -> bool {
    let mut all = true;
    for study::GaitSummary { gait, feasible_range, min_cost_of_transport } in study::summary(study, done) {
        let range = match feasible_range {
            Some([lo, hi]) => format!("{lo:.2}-{hi:.2} m/s"),
            None => {
                all = false;
                "none (no start converged at the seed speed)".into()
            }
        };
        let best = min_cost_of_transport.map(|(c, v)| format!("min COT {c:.4} at {v:.2} m/s")).unwrap_or_default();
        println!("{gait:<4} feasible {range}  {best}");
    }
    print_time(done);
    all
}

/// Prints where the starts' time went (the parts the starts' records account for).
fn print_time(done: &HashMap<StartId, StartRecord>) {
    let spent = study::time_spent(done);
    if spent.accounted == 0 {
        return;
    }
    let of = if spent.accounted < done.len() {
        format!(" ({} of {} starts accounted)", spent.accounted, done.len())
    } else {
        String::new()
    };
    let time = &spent.solves;
    println!(
        "time of the starts: {:.1} s of wall{of}; their {} solves: set-up {:.1} s, Ipopt {:.1} s, evaluations {:.1} s",
        spent.wall_s, time.solves, time.setup_s, time.ipopt_s, time.evaluation_s
    );
    if let Some(kkt) = &time.kkt {
        println!(
            "  in Ipopt: KKT factorisations {:.1} s ({}, of them {} redone for their inertia), KKT solves {:.1} s",
            kkt.factor_seconds, kkt.factorizations, kkt.wrong_inertia, kkt.solve_seconds
        );
    }
}

/// Progress bars on a terminal, one line per finished start otherwise.
struct Display {
    bars: Option<(MultiProgress, ProgressBar, Vec<ProgressBar>)>,
}

impl Display {
    fn new(terminal: bool) -> Display {
        Display { bars: terminal.then(|| (MultiProgress::new(), ProgressBar::hidden(), Vec::new())) }
    }

    fn show(&mut self, event: &Event) {
        let progress = match event {
            Event::Begin(p) | Event::Finished(_, p) => *p,
        };
        match (&mut self.bars, event) {
            (None, Event::Begin(p)) => {
                println!("{} of {} starts finished before; {} to run", p.resumed, p.total, p.total - p.resumed)
            }
            (None, Event::Finished(r, p)) => println!(
                "[{}/{}] {} {:.2} m/s {:<10} {:<18} {:>4} it {:>7} {:>6.1} s  {}",
                p.finished,
                p.total,
                r.gait,
                r.speed,
                r.start,
                r.option_set,
                r.iterations,
                r.cost_of_transport.map(|c| format!("{c:.4}")).unwrap_or_else(|| "-".into()),
                r.wall_s,
                if r.usable() { "ok".to_string() } else { format!("FAILED: {}", r.status) }
            ),
            (Some((multi, overall, gaits)), _) => {
                if gaits.is_empty() {
                    let style = ProgressStyle::with_template("{prefix:>5} [{bar:30}] {pos}/{len} speeds  {msg}")
                        .expect("a valid template")
                        .progress_chars("=> ");
                    for g in &progress.gaits {
                        let bar = multi.add(ProgressBar::new(g.speeds as u64).with_style(style.clone()));
                        bar.set_prefix(g.name.clone());
                        gaits.push(bar);
                    }
                    let style = ProgressStyle::with_template(
                        "  all [{bar:30}] {pos}/{len} starts  {elapsed_precise}, ETA {eta}",
                    )
                    .expect("a valid template")
                    .progress_chars("=> ");
                    *overall = multi.add(ProgressBar::new(progress.total as u64).with_style(style));
                    overall.set_position(progress.resumed as u64);
                    overall.enable_steady_tick(std::time::Duration::from_secs(1));
                    overall.reset_eta();
                }
                update(overall, gaits, progress);
            }
        }
    }

    fn finish(&mut self) {
        if let Some((_, overall, gaits)) = &self.bars {
            gaits.iter().for_each(ProgressBar::finish);
            overall.finish();
        }
    }
}

fn update(overall: &ProgressBar, gaits: &[ProgressBar], p: &Progress) {
    overall.set_length(p.total as u64);
    overall.set_position(p.finished as u64);
    for (bar, g) in gaits.iter().zip(&p.gaits) {
        bar.set_position(g.settled as u64);
        let last = g.last_speed.map(|v| format!("at {v:.2} m/s")).unwrap_or_default();
        let best = g.best.map(|(c, v)| format!(", best COT {c:.4} at {v:.2} m/s")).unwrap_or_default();
        bar.set_message(format!("{last}{best}"));
    }
}
