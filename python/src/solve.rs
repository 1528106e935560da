//! Problems, solves, solutions and their verification.

use std::path::PathBuf;
use std::sync::{Arc, Mutex};

use numpy::ndarray::{Array2, Array3};
use numpy::{IntoPyArray, PyArray1, PyArray2, PyArray3};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyString};

use gaitopt::problem::Problem;
use gaitopt::solution::{DomainSolution, SolutionFile, Stop, WarmStartPoint};
use gaitopt::solve::{SolveOptions, WarmStart};
use gaitopt::verify::{Tolerances, VerifyReport};

use crate::{errors, to_python};

/// Ipopt is not thread-safe: one solve at a time in this process (Python threads may call
/// `solve` concurrently; they take turns). Studies run their solves in child processes.
static IPOPT: Mutex<()> = Mutex::new(());

/// A validated gait problem: the problem file's content with its paths resolved and its gait
/// built. Made by `Problem.load(path)` or `gaitopt.Problem.from_dict(data, base_dir)`.
#[pyclass(name = "Problem", module = "gaitopt", frozen)]
pub struct PyProblem {
    inner: Problem,
}

#[pymethods]
impl PyProblem {
    /// Reads and validates a problem file (JSON). Raises `ProblemError` naming the file, the
    /// field and the reason.
    #[staticmethod]
    fn load(path: PathBuf) -> PyResult<Self> {
        Problem::load(&path).map(|inner| PyProblem { inner }).map_err(errors::problem)
    }

    /// Parses and validates problem JSON text; `path` names it in messages and its folder
    /// anchors the relative paths (the model, a warm-start solution). `Problem.from_dict` is
    /// the friendlier entry.
    #[staticmethod]
    fn from_json(text: &str, path: PathBuf) -> PyResult<Self> {
        Problem::from_json(text, &path).map(|inner| PyProblem { inner }).map_err(errors::problem)
    }

    /// Validates a dict of the problem file's schema (what `json.load` gives of a problem
    /// file). Relative paths in it (the model, a warm-start solution) resolve against
    /// `base_dir`, default the current folder; messages name it `<base_dir>/<problem dict>`.
    /// Raises `ProblemError` naming the field and the reason.
    #[staticmethod]
    #[pyo3(signature = (data, base_dir = None))]
    fn from_dict(py: Python<'_>, data: &Bound<'_, PyAny>, base_dir: Option<PathBuf>) -> PyResult<Self> {
        let text: String = py.import("json")?.call_method1("dumps", (data,))?.extract()?;
        let base = match base_dir {
            Some(dir) => std::path::absolute(&dir),
            None => std::env::current_dir(),
        }
        .map_err(|e| errors::ProblemError::new_err(format!("cannot resolve the base folder of a problem dict: {e}")))?;
        Self::from_json(&text, base.join("<problem dict>"))
    }

    /// Where the problem was read from, or the name a dict was given (for messages).
    #[getter]
    fn path(&self) -> PathBuf {
        self.inner.path().to_path_buf()
    }

    /// The gait's name, e.g. `PF`.
    #[getter]
    fn gait(&self) -> String {
        self.inner.gait().name.clone()
    }

    /// Average speed, m/s.
    #[getter]
    fn speed(&self) -> f64 {
        self.inner.file().speed
    }

    /// The problem file's description.
    #[getter]
    fn description(&self) -> String {
        self.inner.file().description.clone()
    }

    /// The names of the gait's domains, in cycle order.
    #[getter]
    fn domains(&self) -> Vec<String> {
        self.inner.gait().domains.iter().map(|d| d.name.clone()).collect()
    }

    /// This problem at another average speed, m/s, validated again. Raises `ProblemError`.
    fn with_speed(&self, speed: f64) -> PyResult<Self> {
        self.inner.with_speed(speed).map(|inner| PyProblem { inner }).map_err(errors::problem)
    }

    /// This problem on a grid `factor` times finer (every domain's intervals multiplied),
    /// validated again. Raises `ProblemError` beyond the limits on intervals.
    fn refined(&self, factor: usize) -> PyResult<Self> {
        self.inner.refined(factor).map(|inner| PyProblem { inner }).map_err(errors::problem)
    }

    /// The problem as a dict of the problem file's schema (paths absolute).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_python(py, self.inner.file())
    }

    fn __repr__(&self) -> String {
        format!(
            "<gaitopt.Problem {} at {} m/s from {}>",
            self.inner.gait().name,
            self.inner.file().speed,
            self.inner.path().display()
        )
    }
}

/// A solved (or stopped) gait: the summary, the trajectories as NumPy arrays per domain, and
/// what a later solve needs to warm-start from it. Returned by `solve`, read by
/// `Solution.load(path)`.
#[pyclass(name = "Solution", module = "gaitopt", frozen)]
pub struct PySolution {
    /// Shared with the solves it warm-starts.
    inner: Arc<SolutionFile>,
    /// The problem it solves, when it came from `solve` (verify uses it, not a file).
    problem: Option<Problem>,
    /// The file it was read from, when it came from `Solution.load`.
    source: Option<PathBuf>,
}

#[pymethods]
impl PySolution {
    /// Reads a solution file written by `gaitopt solve` or `Solution.save`, checking it as the
    /// command line does. Raises `SolutionError` naming the file and the field.
    #[staticmethod]
    fn load(path: PathBuf) -> PyResult<Self> {
        let inner = SolutionFile::load(&path).map_err(errors::solution)?;
        Ok(PySolution { inner: Arc::new(inner), problem: None, source: Some(path) })
    }

    /// Writes the solution file (JSON, atomically), readable by `gaitopt verify` and
    /// `--warm-start`. Raises `SolutionError` when it cannot be written.
    fn save(&self, path: PathBuf) -> PyResult<()> {
        self.inner.save(&path).map_err(|e| {
            errors::SolutionError::new_err(format!("cannot write the solution to {}: {e}", path.display()))
        })
    }

    /// The problem file it solves, as recorded.
    #[getter]
    fn problem_path(&self) -> PathBuf {
        self.inner.problem.clone()
    }

    /// Gait name.
    #[getter]
    fn gait(&self) -> String {
        self.inner.gait.clone()
    }

    /// Average speed, m/s.
    #[getter]
    fn speed(&self) -> f64 {
        self.inner.speed
    }

    /// Whether Ipopt reported an optimal (or acceptable) solution.
    #[getter]
    fn converged(&self) -> bool {
        self.inner.converged
    }

    /// Ipopt's status (with the time limit or interruption that stopped it, if one did).
    #[getter]
    fn status(&self) -> String {
        self.inner.status.clone()
    }

    /// What stopped the solve before Ipopt finished: `"time_limit"`, `"interrupted"` or None.
    #[getter]
    fn stopped(&self) -> Option<&'static str> {
        self.inner.stopped.map(|s| match s {
            Stop::TimeLimit => "time_limit",
            Stop::Interrupted => "interrupted",
        })
    }

    /// Ipopt iterations.
    #[getter]
    fn iterations(&self) -> usize {
        self.inner.summary.iterations
    }

    /// Cost of transport.
    #[getter]
    fn cost_of_transport(&self) -> f64 {
        self.inner.summary.cost_of_transport
    }

    /// Stride time, s.
    #[getter]
    fn stride_time(&self) -> f64 {
        self.inner.summary.stride_time
    }

    /// Duration of each domain, s.
    #[getter]
    fn domain_durations<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.inner.summary.domain_durations)
    }

    /// Duty factor of each contact group (stance time over stride), in `groups` order.
    #[getter]
    fn duty_factor<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.inner.summary.duty_factor)
    }

    /// Mean duty factor over the contact groups.
    #[getter]
    fn mean_duty_factor(&self) -> f64 {
        self.inner.summary.mean_duty_factor
    }

    /// Largest violation of any constraint or bound.
    #[getter]
    fn max_violation(&self) -> f64 {
        self.inner.summary.max_violation
    }

    /// Seconds of the solve: `{"setup": ..., "ipopt": ..., "evaluations": ...}`, and with
    /// gaitopt's KKT solver the parts of `ipopt` in its factorisations and solves
    /// (`"kkt_factorizations"`, `"kkt_solves"`).
    #[getter]
    fn seconds<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let s = &self.inner.summary;
        let dict = PyDict::new(py);
        dict.set_item("setup", s.setup_seconds)?;
        dict.set_item("ipopt", s.ipopt_seconds)?;
        dict.set_item("evaluations", s.evaluation_seconds)?;
        if let Some(kkt) = &s.kkt {
            dict.set_item("kkt_factorizations", kkt.factor_seconds)?;
            dict.set_item("kkt_solves", kkt.solve_seconds)?;
        }
        Ok(dict)
    }

    /// The whole summary block of the solution file, as a dict.
    #[getter]
    fn summary<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_python(py, &self.inner.summary)
    }

    /// Joint work, impact losses and angular momentum, as a dict (the file's `analysis`).
    #[getter]
    fn analysis<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_python(py, &self.inner.analysis)
    }

    /// Names of the problem coordinates: the columns of each domain's `q`, `v`, `a`.
    #[getter]
    fn coordinates(&self) -> Vec<String> {
        self.inner.coordinates.clone()
    }

    /// Names of the torque variables (the reduced joints): the columns of each domain's `tau`.
    #[getter]
    fn joints(&self) -> Vec<String> {
        self.inner.joints.clone()
    }

    /// Names of the contact groups.
    #[getter]
    fn groups(&self) -> Vec<String> {
        self.inner.groups.clone()
    }

    /// The domains of the cycle, in order, each with its trajectories.
    #[getter]
    fn domains(&self) -> Vec<PyDomain> {
        let force_dim = force_dimension(&self.inner);
        self.inner.domains.iter().map(|d| PyDomain { inner: d.clone(), force_dim }).collect()
    }

    /// The solution file's content as a dict.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_python(py, &*self.inner)
    }

    fn __repr__(&self) -> String {
        format!(
            "<gaitopt.Solution {} at {} m/s: {}, COT {:.4}, {} iterations>",
            self.inner.gait,
            self.inner.speed,
            self.inner.status,
            self.inner.summary.cost_of_transport,
            self.inner.summary.iterations
        )
    }
}

/// The number of components of a contact force (0 in a solution without stance).
fn force_dimension(solution: &SolutionFile) -> usize {
    let mut forces = solution.domains.iter().flat_map(|d| d.points.iter().flat_map(|p| p.forces.iter()));
    forces.next().map_or(0, Vec::len)
}

/// One domain of a solution: its collocation points (knots and midpoints alternating) as
/// NumPy arrays with one row per point.
#[pyclass(name = "Domain", module = "gaitopt", frozen)]
pub struct PyDomain {
    inner: DomainSolution,
    force_dim: usize,
}

impl PyDomain {
    /// Rows of `field` of every point, as an array `points x width`.
    fn rows<'py>(
        &self,
        py: Python<'py>,
        width: usize,
        field: impl Fn(&gaitopt::solution::PointSolution) -> &[f64],
    ) -> Bound<'py, PyArray2<f64>> {
        let points = &self.inner.points;
        let flat: Vec<f64> = points.iter().flat_map(|p| field(p).iter().copied()).collect();
        Array2::from_shape_vec((points.len(), width), flat).expect("the solution file was checked").into_pyarray(py)
    }

    fn width(&self, field: impl Fn(&gaitopt::solution::PointSolution) -> &[f64]) -> usize {
        self.inner.points.first().map_or(0, |p| field(p).len())
    }
}

#[pymethods]
impl PyDomain {
    /// Name.
    #[getter]
    fn name(&self) -> String {
        self.inner.name.clone()
    }

    /// Contact groups in stance.
    #[getter]
    fn stance(&self) -> Vec<String> {
        self.inner.stance.clone()
    }

    /// Duration, s.
    #[getter]
    fn duration(&self) -> f64 {
        self.inner.duration
    }

    /// Time of each point since the start of the stride, s (shape `(points,)`).
    #[getter]
    fn time<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_vec(py, self.inner.points.iter().map(|p| p.t).collect())
    }

    /// Phase of each point in the domain, 0 to 1 (shape `(points,)`).
    #[getter]
    fn phase<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_vec(py, self.inner.points.iter().map(|p| p.s).collect())
    }

    /// Coordinates at each point (shape `(points, len(Solution.coordinates))`; m and rad).
    #[getter]
    fn q<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        self.rows(py, self.width(|p| &p.r), |p| &p.r)
    }

    /// Velocities at each point (shape `(points, len(Solution.coordinates))`).
    #[getter]
    fn v<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        self.rows(py, self.width(|p| &p.rd), |p| &p.rd)
    }

    /// Accelerations at each point (shape `(points, len(Solution.coordinates))`).
    #[getter]
    fn a<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        self.rows(py, self.width(|p| &p.rdd), |p| &p.rdd)
    }

    /// Torques at each point, one per joint (shape `(points, len(Solution.joints))`; N m).
    #[getter]
    fn tau<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        self.rows(py, self.width(|p| &p.tau), |p| &p.tau)
    }

    /// Force of each stance group at each point, world frame (shape
    /// `(points, len(stance), components)`; N).
    #[getter]
    fn forces<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray3<f64>> {
        let points = &self.inner.points;
        let flat: Vec<f64> = points.iter().flat_map(|p| p.forces.iter().flatten().copied()).collect();
        Array3::from_shape_vec((points.len(), self.inner.stance.len(), self.force_dim), flat)
            .expect("the solution file was checked")
            .into_pyarray(py)
    }

    /// Bezier coefficients, one row of 6 per joint (shape `(joints, 6)`), over the phase 0..1.
    #[getter]
    fn bezier<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        crate::matrix(py, &self.inner.bezier).expect("the solution file was checked")
    }

    fn __repr__(&self) -> String {
        format!(
            "<gaitopt.Domain {} ({} points, {:.4} s)>",
            self.inner.name,
            self.inner.points.len(),
            self.inner.duration
        )
    }
}

/// A Python value of an Ipopt option as gaitopt's JSON value (gaitopt checks its type).
fn option_value(name: &str, value: &Bound<'_, PyAny>) -> PyResult<serde_json::Value> {
    if value.is_instance_of::<PyBool>() {
        return Ok(serde_json::Value::Bool(value.extract()?));
    }
    if value.is_instance_of::<PyInt>() {
        return Ok(value.extract::<i64>()?.into());
    }
    if value.is_instance_of::<PyFloat>() {
        let x: f64 = value.extract()?;
        return serde_json::Number::from_f64(x).map(serde_json::Value::Number).ok_or_else(|| {
            errors::SolveError::new_err(format!("Ipopt option `{name}`: {x} is not a representable number"))
        });
    }
    if value.is_instance_of::<PyString>() {
        return Ok(serde_json::Value::String(value.extract()?));
    }
    Err(PyTypeError::new_err(format!(
        "Ipopt option `{name}` must be a str, int or float, got {}",
        value.get_type().name()?
    )))
}

/// Solves a problem and returns its solution (also when Ipopt did not converge: see
/// `Solution.converged` and `Solution.status`).
///
/// - `ipopt`: Ipopt options applied after the problem's own, e.g. `{"print_level": 0}`.
/// - `time_limit`: wall-clock seconds instead of the problem's `time_limit`; the solve then
///   stops and returns its iterate, `stopped == "time_limit"`.
/// - `warm_start`: an earlier `Solution` or the path of a solution file (also of another speed
///   or node count) to start from; `warm_start_from`: `"kept"` (the iterate that solve kept
///   before its end, fewer iterations for one neighbouring problem) or `"optimum"` (what sweeps
///   and studies continue from).
///
/// Ctrl-C stops the solve at Ipopt's next iteration and raises `KeyboardInterrupt`.
/// Raises `ProblemError`, `SolveError` or `SolutionError` (a warm start that does not fit).
#[pyfunction]
#[pyo3(signature = (problem, *, ipopt = None, time_limit = None, warm_start = None, warm_start_from = "kept"))]
fn solve(
    py: Python<'_>,
    problem: &PyProblem,
    ipopt: Option<&Bound<'_, PyDict>>,
    time_limit: Option<f64>,
    warm_start: Option<&Bound<'_, PyAny>>,
    warm_start_from: &str,
) -> PyResult<PySolution> {
    let warm_start_point = match warm_start_from {
        "kept" => WarmStartPoint::KeptIterate,
        "optimum" => WarmStartPoint::Optimum,
        other => {
            return Err(PyValueError::new_err(format!(
                "warm_start_from must be \"kept\" or \"optimum\", got {other:?}"
            )))
        }
    };
    let mut options = SolveOptions { warm_start_point, time_limit, ..SolveOptions::default() };
    for (name, value) in ipopt.into_iter().flat_map(|d| d.iter()) {
        let name: String = name.extract().map_err(|_| PyTypeError::new_err("Ipopt option names must be str"))?;
        let value = option_value(&name, &value)?;
        options.ipopt_overrides.push((name, value));
    }
    if let Some(start) = warm_start {
        options.warm_start = Some(if let Ok(solution) = start.extract::<PyRef<PySolution>>() {
            WarmStart::Solution(Arc::clone(&solution.inner))
        } else {
            WarmStart::File(start.extract::<PathBuf>().map_err(|_| {
                PyTypeError::new_err("warm_start must be a gaitopt.Solution or the path of a solution file")
            })?)
        });
    }
    let problem = &problem.inner;
    let (result, interrupt) = py.detach(|| {
        let _ipopt = IPOPT.lock().unwrap_or_else(|poisoned| poisoned.into_inner());
        let mut interrupt = None;
        let result = gaitopt::solve::solve(problem, &options, |_| {
            // Python's signal handlers run here: Ctrl-C becomes a KeyboardInterrupt that stops Ipopt.
            Python::attach(|py| py.check_signals()).map_err(|e| interrupt = Some(e)).is_ok()
        });
        (result, interrupt)
    });
    if let Some(e) = interrupt {
        return Err(e);
    }
    let inner = result.map_err(errors::solve)?;
    Ok(PySolution { inner: Arc::new(inner), problem: Some(problem.clone()), source: None })
}

/// What `verify` found: whether every check passed, each check's largest residual and where,
/// the recomputed cost of transport and the forward simulation's drift. `str(report)` is the
/// table `gaitopt verify` prints.
#[pyclass(name = "VerifyReport", module = "gaitopt", frozen)]
pub struct PyVerifyReport {
    inner: VerifyReport,
}

#[pymethods]
impl PyVerifyReport {
    /// Whether every check with a tolerance passed.
    #[getter]
    fn passed(&self) -> bool {
        self.inner.passed
    }

    /// Every check as a dict: `name`, `unit`, `value`, `tolerance` (None: report-only), `at`
    /// (where the largest value occurs) and `passed`.
    #[getter]
    fn checks<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_python(py, &self.inner.checks)
    }

    /// The checks that have a tolerance and exceed it, as `checks` gives them.
    #[getter]
    fn failures<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_python(py, &self.inner.failures())
    }

    /// The whole report as a dict (what `gaitopt verify --json` writes).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_python(py, &self.inner)
    }

    fn __str__(&self) -> String {
        self.inner.to_string()
    }

    fn __repr__(&self) -> String {
        let failed = self.inner.failures().len();
        format!(
            "<gaitopt.VerifyReport {} at {} m/s: {}>",
            self.inner.gait,
            self.inner.speed,
            if failed == 0 { "passed".to_string() } else { format!("{failed} checks failed") }
        )
    }
}

/// The problem a solution is verified against: the given one, else the one it was solved
/// from, else its problem file (found as `gaitopt verify` finds it).
fn problem_of(solution: &PySolution, problem: Option<&PyProblem>) -> PyResult<Problem> {
    if let Some(p) = problem.map(|p| &p.inner).or(solution.problem.as_ref()) {
        return Ok(p.clone());
    }
    let recorded = solution.inner.problem.clone();
    let file = solution.source.as_deref().and_then(|s| solution.inner.problem_file(s)).unwrap_or(recorded);
    Problem::load(&file).map_err(errors::problem)
}

/// Re-checks a solution's physics in the full model, independently of the NLP (as
/// `gaitopt verify` does), against `problem` or else the problem it was solved from or names.
/// A solution that fails checks is no error: see `VerifyReport.passed`. Raises `ProblemError`
/// when its problem cannot be loaded, `VerifyError` when the solution does not fit it.
#[pyfunction]
#[pyo3(signature = (solution, problem = None))]
fn verify(py: Python<'_>, solution: &PySolution, problem: Option<&PyProblem>) -> PyResult<PyVerifyReport> {
    let problem = problem_of(solution, problem)?;
    let inner = py
        .detach(|| gaitopt::verify::verify_against(&solution.inner, &problem, &Tolerances::default()))
        .map_err(|e| {
            let what = solution
                .source
                .as_deref()
                .map_or_else(|| format!("the solution of {}", problem.path().display()), |p| p.display().to_string());
            errors::VerifyError::new_err(format!("cannot verify {what}: {e}"))
        })?;
    Ok(PyVerifyReport { inner })
}

/// Adds the classes and functions to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyProblem>()?;
    m.add_class::<PySolution>()?;
    m.add_class::<PyDomain>()?;
    m.add_class::<PyVerifyReport>()?;
    m.add_function(wrap_pyfunction!(solve, m)?)?;
    m.add_function(wrap_pyfunction!(verify, m)?)?;
    Ok(())
}
