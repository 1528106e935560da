//! gaitopt: optimal gaits of legged robots by trajectory optimization of their full-body hybrid
//! dynamics.
//!
//! The modules mirror the pipeline:
//! URDF -> [`model`] -> [`coords`] -> [`gait`] -> [`transcription`] -> [`ipopt`] -> solution,
//! checked by `verify` and summarised by `analysis`.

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
pub mod report;
pub mod robot;
pub mod solution;
pub mod solve;
pub mod study;
pub mod sweep;
pub mod transcription;
pub mod verify;
