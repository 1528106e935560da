//! A controller's loop over a gait library: references for a gait at a speed between the
//! library's own, streamed at 1 kHz for two strides, with the time each evaluation takes.
//!
//! ```sh
//! cargo run --release --example controller                        # examples/library.json, BG at 2.05 m/s
//! cargo run --release --example controller -- LIBRARY.json PF 1.95 # any library, gait and speed
//! ```
//!
//! `examples/library.json` is the `library.json` of `gaitopt study studies/controller_example.json`
//! (PF and BG over 1.9 to 2.1 m/s).

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::{Duration, Instant};

use gaitopt::library::GaitLibrary;

/// The controller's rate, Hz.
const RATE: f64 = 1000.0;

fn main() -> ExitCode {
    match run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(message) => {
            eprintln!("controller: {message}");
            ExitCode::FAILURE
        }
    }
}

fn run() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let file = args
        .next()
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("examples/library.json"));
    let gait = args.next().unwrap_or_else(|| "BG".into());
    let speed: f64 = match args.next() {
        Some(text) => text.parse().map_err(|_| format!("speed `{text}` is not a number (m/s)"))?,
        None => 2.05,
    };

    let library = GaitLibrary::load(&file)?;
    let evaluator = library.evaluator(&gait, "nominal")?;
    let [lo, hi] = evaluator.speed_range();
    println!(
        "{}: {gait} from {lo:.2} to {hi:.2} m/s, {} joints, groups {:?}",
        file.display(),
        evaluator.joints().len(),
        evaluator.groups()
    );

    let mut reference = evaluator.reference();
    evaluator.evaluate(speed, 0.0, &mut reference)?;
    let ticks = (2.0 * reference.stride_time * RATE).ceil() as usize;
    println!("{gait} at {speed} m/s: stride {:.4} s, {ticks} ticks at {RATE} Hz", reference.stride_time);
    let calf = evaluator.joints().iter().position(|j| j == "FR_calf_joint").unwrap_or(0);
    println!(
        "    t s  domain  phase   {}: q rad  qd rad/s  tau N m   forces N per group (x, z; 3-D: x, y, z)",
        evaluator.joints()[calf]
    );

    let mut slowest = Duration::ZERO;
    let mut total = Duration::ZERO;
    let mut last_domain = usize::MAX;
    for tick in 0..ticks {
        let time = tick as f64 / RATE;
        let started = Instant::now();
        evaluator.evaluate(speed, time, &mut reference)?;
        let took = started.elapsed();
        total += took;
        slowest = slowest.max(took);
        // A line where a domain begins and every 50 ms.
        if reference.domain != last_domain || tick % 50 == 0 {
            let forces: Vec<String> = reference
                .forces
                .iter()
                .zip(&reference.in_stance)
                .map(|(f, &stance)| {
                    let components: Vec<String> = f.iter().map(|v| format!("{v:.0}")).collect();
                    if stance {
                        format!("({})", components.join(", "))
                    } else {
                        "swing".into()
                    }
                })
                .collect();
            println!(
                "{time:7.3}  {:>6}  {:.3}  {:>14.4}  {:8.3}  {:8.2}   {}",
                evaluator.domain_name(reference.domain),
                reference.phase,
                reference.positions[calf],
                reference.velocities[calf],
                reference.torques[calf],
                forces.join(" ")
            );
            last_domain = reference.domain;
        }
    }
    println!(
        "evaluation: {:.2} us per call on average, {:.2} us the slowest, over {ticks} calls",
        total.as_secs_f64() * 1e6 / ticks as f64,
        slowest.as_secs_f64() * 1e6
    );
    Ok(())
}
