//! gaitopt: optimal gaits of legged robots by trajectory optimization of their full-body hybrid
//! dynamics (multi-domain direct collocation, solved with Ipopt).
//!
//! # The pipeline
//!
//! URDF -> [`model`] (rigid-body model) -> [`robot`] (the model in the problem's reduced
//! [`coords`], its contact groups) -> [`problem`] (the problem data and the [`gait`] built from
//! them) -> [`transcription`] (the NLP) -> [`solve`](mod@solve) (start point, [`ipopt`] with the
//! [`kkt`] solver) -> [`solution`] (the solution value, its summary and [`analysis`]) ->
//! [`verify`] (its physics re-checked in the full model). Around it: [`sweep`](mod@sweep) (one
//! problem over many speeds, warm-started), [`study`] (a resumable grid of starts on disk),
//! [`library`] (a gait library from a study) and, with the `report` feature, `report` (the
//! paper's figures and claims).
//!
//! # Entry points
//!
//! - [`Problem`]: [`Problem::load`] a JSON file, or [`Problem::new`] from a [`ProblemFile`]
//!   value (the file's data), its robot from a [`ModelSource`] (a URDF path, URDF text or a
//!   parsed [`Model`]); edit with [`Problem::with_speed`], [`Problem::refined`],
//!   [`Problem::edited`].
//! - [`solve()`] with [`SolveOptions`] (a [`WarmStart`] from a file or a solution value) returns
//!   a [`SolutionFile`] with its [`Summary`]; nothing is written unless you
//!   [`SolutionFile::save`] it.
//! - [`verify_against`] re-checks a solution's physics against its problem.
//! - [`sweep()`] solves a problem over speeds, each warm-started from the previous solution.
//! - [`GaitLibrary`] is the library a study produces, for controllers:
//!   [`GaitLibrary::evaluator`] gives an [`Evaluator`] whose [`Evaluator::evaluate`] fills a
//!   [`Reference`] (domain, phase, joint positions, velocities, accelerations, feed-forward
//!   torques, stance forces) at any speed of the feasible range and any time of the stride.
//!
//! `examples/` runs them (`cargo run --release --example NAME`): `solve_in_memory` builds a
//! problem in memory, solves it and prints its summary; `sweep_in_memory` sweeps speeds with warm
//! starts from solution values; `controller` streams references from a gait library at 1 kHz.
//!
//! # Example: solve pronking in memory
//!
//! ```
//! use gaitopt::{solve, verify_against, ModelSource, Problem, ProblemFile, SolveOptions, Tolerances};
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! let json = include_str!(concat!(env!("CARGO_MANIFEST_DIR"), "/problems/pf_2ms.json"));
//! let mut file = ProblemFile::from_json(json, "pf_2ms.json".as_ref())?;
//! file.model = ModelSource::urdf(include_str!(concat!(env!("CARGO_MANIFEST_DIR"), "/models/a1.urdf")));
//! file.ipopt.insert("print_level".into(), 0.into());
//! let problem = Problem::new(file, "pf_2ms (in memory)")?;
//!
//! let solution = solve(&problem, &SolveOptions::default(), |_| true)?;
//! assert!(solution.converged);
//! println!("{solution}");
//! let report = verify_against(&solution, &problem, &Tolerances::default())?;
//! assert!(report.passed, "{report}");
//! # Ok(())
//! # }
//! ```
//!
//! # Features
//!
//! `cli` (the `gaitopt` binary: clap, anyhow, indicatif, signal-hook) and `report` (the `report`
//! module and command, with plotters) are on by default; a crate that links gaitopt as a library
//! leaves both out with `default-features = false`. `mumps-bench` builds the MUMPS bindings of
//! `benches/kkt.rs` only.

pub mod ad;
pub mod analysis;
pub mod coords;
pub mod frost;
pub mod gait;
pub mod guess;
pub mod ipopt;
pub mod kkt;
pub mod library;
pub mod model;
pub mod problem;
#[cfg(feature = "report")]
pub mod report;
pub mod robot;
pub mod solution;
pub mod solve;
pub mod study;
pub mod sweep;
pub mod transcription;
pub mod verify;

pub use library::{Evaluator, GaitLibrary, LibraryError, Reference};
pub use model::{Model, ModelError};
pub use problem::{ModelSource, Problem, ProblemError, ProblemFile};
pub use robot::Robot;
pub use solution::{SolutionError, SolutionFile, Summary, WarmStartPoint};
pub use solve::{solve, SolveError, SolveOptions, WarmStart};
pub use sweep::{sweep, SweepPoint};
pub use verify::{judge_against, verify_against, Tolerances, VerifyError, VerifyReport};
