//! Rigid-body model (filled in by the model work).
