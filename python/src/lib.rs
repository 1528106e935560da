//! The Python binding of gaitopt: a thin layer of conversions between gaitopt's Rust API and
//! Python objects (NumPy arrays for trajectories), compiled into the extension module
//! `gaitopt._native`. The package `gaitopt` (python/gaitopt/) re-exports it and adds what is
//! plain Python (problems from dicts, the study's worker launcher).
//!
//! Every gaitopt error becomes one of the exceptions below, subclasses of `GaitoptError`,
//! carrying the message the command line prints for it.

mod errors;
mod library;
mod solve;
mod study;

use pyo3::prelude::*;
use serde::Serialize;

/// A Rust value that serializes, as the Python value of its JSON (dicts, lists, numbers, None).
fn to_python<'py>(py: Python<'py>, value: &impl Serialize) -> PyResult<Bound<'py, PyAny>> {
    let text = serde_json::to_string(value)
        .map_err(|e| pyo3::exceptions::PyValueError::new_err(format!("cannot convert to Python: {e}")))?;
    py.import("json")?.call_method1("loads", (text,))
}

/// Rows of equal length as a NumPy matrix `(rows, width)`; `None` when their lengths differ.
fn matrix<'py>(py: Python<'py>, rows: &[Vec<f64>]) -> Option<Bound<'py, numpy::PyArray2<f64>>> {
    use numpy::IntoPyArray;
    let width = rows.first().map_or(0, Vec::len);
    numpy::ndarray::Array2::from_shape_vec((rows.len(), width), rows.concat()).ok().map(|a| a.into_pyarray(py))
}

/// The extension module.
#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    errors::register(m)?;
    solve::register(m)?;
    library::register(m)?;
    study::register(m)?;
    Ok(())
}
