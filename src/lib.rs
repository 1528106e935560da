//! gaitopt: optimal gaits of legged robots by trajectory optimization of their full-body hybrid
//! dynamics.
//!
//! The modules mirror the pipeline:
//! URDF -> [`model`] -> [`coords`] -> [`gait`] -> [`transcription`] -> [`ipopt`] -> solution,
//! checked by `verify` and summarised by `analysis`.

pub mod ad;
pub mod ipopt;
pub mod model;
