//! Studies: `gaitopt.run_study` and the worker its child processes run.
//!
//! A study runs each start in a child process (`<worker> study-worker JOB`). The command line's
//! worker is the `gaitopt` executable itself; here it is a launcher the Python package writes,
//! which runs [`study_worker`] in a fresh Python interpreter.

use std::path::PathBuf;

use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use gaitopt::study::{self, worker, Event, RunOptions, Shard, Study};

use crate::{errors, to_python};

/// Runs (or resumes) a study file into `out_dir` with `jobs` child processes at a time, each
/// started as `worker study-worker JOB`; see `gaitopt.run_study`, which supplies the worker.
#[pyfunction]
#[pyo3(signature = (study_file, out_dir, worker, jobs = None, restart = false, progress = None))]
fn run_study<'py>(
    py: Python<'py>,
    study_file: PathBuf,
    out_dir: Option<PathBuf>,
    worker: PathBuf,
    jobs: Option<usize>,
    restart: bool,
    progress: Option<Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let study = Study::load(&study_file).map_err(errors::study)?;
    let stem = study_file.file_stem().map_or_else(|| "study".into(), |s| s.to_string_lossy().into_owned());
    let dir = out_dir.unwrap_or_else(|| PathBuf::from(format!("study-{stem}")));
    let jobs = jobs.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    if jobs == 0 {
        return Err(PyValueError::new_err("jobs: needs at least 1"));
    }
    let options = RunOptions { jobs, shard: Shard::WHOLE, restart, exe: worker };
    let progress = progress.map(Bound::unbind);
    let mut failure: Option<PyErr> = None;
    let done = py.detach(|| {
        study::run(&study, &dir, &options, &mut |event| {
            let Event::Finished(record, state) = event else { return };
            Python::attach(|py| {
                let called = match (&progress, &failure) {
                    (Some(callback), None) => to_python(py, record)
                        .and_then(|r| callback.bind(py).call1((r, state.finished, state.total)))
                        .map(drop),
                    _ => Ok(()),
                };
                if let Err(e) = called {
                    failure.get_or_insert(e);
                }
            });
        })
    });
    if let Some(e) = failure {
        return Err(e);
    }
    let done = done.map_err(errors::study)?;
    let gaits = PyList::empty(py);
    for summary in study::summary(&study, &done) {
        let gait = PyDict::new(py);
        gait.set_item("gait", summary.gait)?;
        gait.set_item("feasible_range", summary.feasible_range.map(|[lo, hi]| (lo, hi)))?;
        gait.set_item("min_cost_of_transport", summary.min_cost_of_transport.map(|(c, _)| c))?;
        gait.set_item("speed_of_min", summary.min_cost_of_transport.map(|(_, v)| v))?;
        gaits.append(gait)?;
    }
    let result = PyDict::new(py);
    result.set_item("dir", dir)?;
    result.set_item("starts", done.len())?;
    result.set_item("gaits", gaits)?;
    Ok(result)
}

/// Runs one start of a study in this process (the child side of `run_study`) and returns the
/// exit status of `gaitopt study-worker`: 0 usable (converged and verified), 2 not, 1 error
/// (its message on standard error, as the command line prints it).
#[pyfunction]
fn study_worker(job: &str) -> i32 {
    match worker::worker_main(job) {
        Ok(record) if record.usable() => 0,
        Ok(_) => 2,
        Err(e) => {
            eprintln!("error: {e}");
            1
        }
    }
}

/// Adds the functions to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(run_study, m)?)?;
    m.add_function(wrap_pyfunction!(study_worker, m)?)?;
    // The first argument a worker is started with.
    m.add("WORKER_COMMAND", worker::WORKER_COMMAND)?;
    Ok(())
}
