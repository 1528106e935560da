//! gaitopt's errors as Python exceptions: one class per kind of input or step, all subclasses of
//! `GaitoptError`, each carrying the message the command line prints (`error: <message>`).

use pyo3::create_exception;
use pyo3::exceptions::PyException;
use pyo3::prelude::*;

use gaitopt::library::LibraryError as RustLibraryError;
use gaitopt::problem::ProblemError as RustProblemError;
use gaitopt::solution::SolutionError as RustSolutionError;
use gaitopt::solve::SolveError as RustSolveError;
use gaitopt::study::StudyError as RustStudyError;

create_exception!(
    gaitopt,
    GaitoptError,
    PyException,
    "Any error of gaitopt; the message names the file, the field and the reason."
);
create_exception!(gaitopt, ProblemError, GaitoptError, "A problem file or dict that cannot be used (unreadable, malformed, a field out of range, a model that does not load).");
create_exception!(gaitopt, SolveError, GaitoptError, "A solve that could not run: an Ipopt option of the wrong type, an infeasible speed, Ipopt refusing the problem. A solve that ran but did not converge is not an error (see `Solution.converged`).");
create_exception!(
    gaitopt,
    SolutionError,
    GaitoptError,
    "A solution file that cannot be read, is inconsistent, or does not fit the problem it should warm-start."
);
create_exception!(gaitopt, VerifyError, GaitoptError, "A solution that cannot be verified (it does not fit its problem or model). A solution that fails its checks is not an error (see `VerifyReport.passed`).");
create_exception!(
    gaitopt,
    StudyError,
    GaitoptError,
    "A study file that cannot be used, or a study directory that cannot be read, written or resumed."
);
create_exception!(
    gaitopt,
    LibraryError,
    GaitoptError,
    "A gait library that cannot be read, or a reference it cannot give (unknown gait, a speed outside its feasible range)."
);

/// Adds the exception classes to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("GaitoptError", py.get_type::<GaitoptError>())?;
    m.add("ProblemError", py.get_type::<ProblemError>())?;
    m.add("SolveError", py.get_type::<SolveError>())?;
    m.add("SolutionError", py.get_type::<SolutionError>())?;
    m.add("VerifyError", py.get_type::<VerifyError>())?;
    m.add("StudyError", py.get_type::<StudyError>())?;
    m.add("LibraryError", py.get_type::<LibraryError>())?;
    Ok(())
}

/// A problem error.
pub fn problem(e: RustProblemError) -> PyErr {
    ProblemError::new_err(e.to_string())
}

/// A solution error.
pub fn solution(e: RustSolutionError) -> PyErr {
    SolutionError::new_err(e.to_string())
}

/// A solve error, as the exception of its cause: the problem's model is a problem error, an
/// unusable warm start a solution error, the rest solve errors.
pub fn solve(e: RustSolveError) -> PyErr {
    match e {
        RustSolveError::Problem(e) => problem(e),
        RustSolveError::WarmStart(e) => solution(e),
        other => SolveError::new_err(other.to_string()),
    }
}

/// A study error.
pub fn study(e: RustStudyError) -> PyErr {
    StudyError::new_err(e.to_string())
}

/// A library error.
pub fn library(e: RustLibraryError) -> PyErr {
    LibraryError::new_err(e.to_string())
}
