//! Shared helpers of the `model_*` integration tests: the A1 models and random states.

#![allow(dead_code)] // each test file uses its own subset

use std::path::PathBuf;

use gaitopt::model::Model;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

/// The four A1 feet, the default contact frames.
pub const FEET: [&str; 4] = ["FR_foot", "FL_foot", "RR_foot", "RL_foot"];

/// Path of a file under `models/`.
pub fn model_path(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("models").join(name)
}

/// `models/a1.urdf` with the four feet as contacts.
pub fn a1() -> Model {
    Model::from_urdf_file(&model_path("a1.urdf"), &FEET).expect("models/a1.urdf loads")
}

/// A seeded generator.
pub fn rng(seed: u64) -> StdRng {
    StdRng::seed_from_u64(seed)
}

/// A random configuration: base anywhere near the origin with |pitch| < 1 (away from the Euler
/// singularity), actuated joints inside their limits.
pub fn random_q(model: &Model, rng: &mut StdRng) -> Vec<f64> {
    let mut q = vec![
        rng.random_range(-1.0..1.0),
        rng.random_range(-1.0..1.0),
        rng.random_range(0.2..1.0),
        rng.random_range(-3.0..3.0),
        rng.random_range(-1.0..1.0),
        rng.random_range(-3.0..3.0),
    ];
    for l in model.joint_limits() {
        let (lo, hi) = (l.lower.max(-3.0), l.upper.min(3.0));
        q.push(rng.random_range(lo..hi));
    }
    q
}

/// A random vector with entries in [-scale, scale].
pub fn random_vec(n: usize, scale: f64, rng: &mut StdRng) -> Vec<f64> {
    (0..n).map(|_| rng.random_range(-scale..scale)).collect()
}

/// `a + s b`.
pub fn axpy(a: &[f64], s: f64, b: &[f64]) -> Vec<f64> {
    a.iter().zip(b).map(|(x, y)| x + s * y).collect()
}

/// Largest absolute difference.
pub fn max_diff(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max)
}
