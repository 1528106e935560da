//! A small timing harness shared by the benchmarks: repeats a closure until enough time has
//! passed and reports the median per-call time of several batches.

use std::hint::black_box;
use std::time::{Duration, Instant};

/// Times `f` and prints `name: <median> per call (<calls> calls)`; returns the median in seconds.
pub fn time_per_call<R>(name: &str, mut f: impl FnMut() -> R) -> f64 {
    // Calibrate a batch to take about 20 ms.
    let mut batch = 1usize;
    loop {
        let start = Instant::now();
        for _ in 0..batch {
            black_box(f());
        }
        if start.elapsed() > Duration::from_millis(20) || batch > 1 << 30 {
            break;
        }
        batch *= 2;
    }
    let mut samples: Vec<f64> = (0..11)
        .map(|_| {
            let start = Instant::now();
            for _ in 0..batch {
                black_box(f());
            }
            start.elapsed().as_secs_f64() / batch as f64
        })
        .collect();
    samples.sort_by(|a, b| a.total_cmp(b));
    let median = samples[samples.len() / 2];
    println!("{name:<48} {:>10}   ({} calls per batch)", format_seconds(median), batch);
    median
}

/// Formats a duration in seconds with a unit that keeps three significant digits.
pub fn format_seconds(s: f64) -> String {
    if s < 1e-6 {
        format!("{:.1} ns", s * 1e9)
    } else if s < 1e-3 {
        format!("{:.2} us", s * 1e6)
    } else if s < 1.0 {
        format!("{:.2} ms", s * 1e3)
    } else {
        format!("{:.3} s", s)
    }
}
