//! Gait libraries (`library.json` of a study) and the references a controller tracks, from
//! gaitopt's evaluator (`gaitopt::library::Evaluator`): interpolated linearly in speed between the
//! library's points inside the feasible range, an error outside it.

use std::path::PathBuf;

use numpy::ndarray::{Array2, Array3};
use numpy::{IntoPyArray, PyArray1, PyArray2, PyArray3};
use pyo3::prelude::*;

use gaitopt::library::{Evaluator, GaitEntry, GaitLibrary, LibraryDomain, LibraryError, LibraryPoint, Reference};
use gaitopt::study::spec::NOMINAL;

use crate::errors;

/// A gait library: for each gait (on each design variant of its study) and speed, each
/// domain's duration, the Bezier coefficients of every actuated joint of the full robot, and
/// the feed-forward torques and stance forces.
#[pyclass(name = "GaitLibrary", module = "gaitopt", frozen)]
pub struct PyGaitLibrary {
    inner: GaitLibrary,
    path: PathBuf,
}

impl PyGaitLibrary {
    /// The entry of a gait on a variant, or the library's error listing what it holds.
    fn entry(&self, gait: &str, variant: &str) -> PyResult<&GaitEntry> {
        self.inner.require(gait, variant).map_err(|e| self.error(e))
    }

    /// A library error, prefixed with the file when gaitopt's message does not name it.
    fn error(&self, e: LibraryError) -> PyErr {
        match e {
            LibraryError::Read { .. } | LibraryError::Field { file: Some(_), .. } => errors::library(e),
            other => errors::LibraryError::new_err(format!("{}: {other}", self.path.display())),
        }
    }
}

#[pymethods]
impl PyGaitLibrary {
    /// Reads a library file (`library.json` of a study). Raises `LibraryError`.
    #[staticmethod]
    fn load(path: PathBuf) -> PyResult<Self> {
        let inner = GaitLibrary::load(&path).map_err(errors::library)?;
        Ok(PyGaitLibrary { inner, path })
    }

    /// The file it was read from.
    #[getter]
    fn path(&self) -> PathBuf {
        self.path.clone()
    }

    /// Free text (the study's description).
    #[getter]
    fn description(&self) -> String {
        self.inner.description.clone()
    }

    /// The `(gait, variant)` pairs it holds; `variant` is `"nominal"` for the unchanged robot.
    #[getter]
    fn gaits(&self) -> Vec<(String, String)> {
        self.inner.gaits.iter().map(|g| (g.gait.clone(), g.variant.clone())).collect()
    }

    /// The rows of every Bezier matrix of a gait: the model's actuated joints, in URDF order.
    #[pyo3(signature = (gait, variant = NOMINAL))]
    fn joints(&self, gait: &str, variant: &str) -> PyResult<Vec<String>> {
        Ok(self.entry(gait, variant)?.joints.clone())
    }

    /// The speeds of a gait's points, ascending, m/s.
    #[pyo3(signature = (gait, variant = NOMINAL))]
    fn speeds<'py>(&self, py: Python<'py>, gait: &str, variant: &str) -> PyResult<Bound<'py, PyArray1<f64>>> {
        Ok(PyArray1::from_vec(py, self.entry(gait, variant)?.points.iter().map(|p| p.speed).collect()))
    }

    /// The connected run of speeds around the study's seed where a solution was found,
    /// `(lowest, highest)` in m/s, or None.
    #[pyo3(signature = (gait, variant = NOMINAL))]
    fn feasible_range(&self, gait: &str, variant: &str) -> PyResult<Option<(f64, f64)>> {
        Ok(self.entry(gait, variant)?.feasible_range.map(|[lo, hi]| (lo, hi)))
    }

    /// The point of a gait nearest a speed.
    #[pyo3(signature = (gait, speed, variant = NOMINAL))]
    fn nearest(&self, gait: &str, speed: f64, variant: &str) -> PyResult<PyLibraryPoint> {
        let entry = self.entry(gait, variant)?;
        let point =
            entry.points.iter().min_by(|a, b| (a.speed - speed).abs().total_cmp(&(b.speed - speed).abs())).ok_or_else(
                || {
                    errors::LibraryError::new_err(format!(
                        "{}: gait `{gait}` ({variant}) has no points",
                        self.path.display()
                    ))
                },
            )?;
        Ok(PyLibraryPoint { inner: point.clone() })
    }

    /// The evaluator of a gait on a variant: references at any speed of its feasible range,
    /// converted once (use it in a control loop instead of `reference`). Raises `LibraryError`
    /// for a gait the library does not hold or whose points cannot give references.
    #[pyo3(signature = (gait, variant = NOMINAL))]
    fn evaluator(&self, gait: &str, variant: &str) -> PyResult<PyEvaluator> {
        let inner = self.inner.evaluator(gait, variant).map_err(|e| self.error(e))?;
        Ok(PyEvaluator { inner, path: self.path.clone() })
    }

    /// The reference of a gait at `speed` (m/s, inside its feasible range; interpolated
    /// linearly between the library's speeds) and `time` (s since the start of a stride; any
    /// time, the stride repeats): the domain, its phase, every actuated joint's position,
    /// velocity, acceleration and feed-forward torque, and each contact group's force. Raises
    /// `LibraryError` for a gait the library does not hold, a speed outside the feasible range
    /// or a time that is not finite.
    #[pyo3(signature = (gait, speed, time, variant = NOMINAL))]
    fn reference(&self, gait: &str, speed: f64, time: f64, variant: &str) -> PyResult<PyReference> {
        self.evaluator(gait, variant)?.reference(speed, time)
    }

    fn __repr__(&self) -> String {
        format!("<gaitopt.GaitLibrary {} ({} gaits)>", self.path.display(), self.inner.gaits.len())
    }
}

/// A gait at one speed of a library.
#[pyclass(name = "LibraryPoint", module = "gaitopt", frozen)]
pub struct PyLibraryPoint {
    inner: LibraryPoint,
}

#[pymethods]
impl PyLibraryPoint {
    /// Average speed, m/s.
    #[getter]
    fn speed(&self) -> f64 {
        self.inner.speed
    }

    /// Cost of transport.
    #[getter]
    fn cost_of_transport(&self) -> f64 {
        self.inner.cost_of_transport
    }

    /// Stride time, s.
    #[getter]
    fn stride_time(&self) -> f64 {
        self.inner.stride_time
    }

    /// The solution file it came from, relative to the library file.
    #[getter]
    fn solution(&self) -> String {
        self.inner.solution.clone()
    }

    /// The domains of the cycle, in order.
    #[getter]
    fn domains(&self) -> Vec<PyLibraryDomain> {
        self.inner.domains.iter().map(|d| PyLibraryDomain { inner: d.clone() }).collect()
    }

    fn __repr__(&self) -> String {
        format!(
            "<gaitopt.LibraryPoint {} m/s, COT {:.4}, stride {:.4} s>",
            self.inner.speed, self.inner.cost_of_transport, self.inner.stride_time
        )
    }
}

/// One domain of a library point.
#[pyclass(name = "LibraryDomain", module = "gaitopt", frozen)]
pub struct PyLibraryDomain {
    inner: LibraryDomain,
}

#[pymethods]
impl PyLibraryDomain {
    /// Domain name.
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

    /// `bezier[j, k]`: coefficient `k` of joint `j` (the library's `joints`) over the domain's
    /// phase 0..1 (shape `(joints, 6)`).
    #[getter]
    fn bezier<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        crate::matrix(py, &self.inner.bezier).ok_or_else(|| {
            errors::LibraryError::new_err(format!("domain `{}`: its Bezier rows differ in length", self.inner.name))
        })
    }

    /// Phases of the samples of `torques` and `forces` in the domain, 0 to 1 (shape `(samples,)`).
    #[getter]
    fn phases<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.inner.phases)
    }

    /// `torques[k, j]`: the feed-forward torque of joint `j` (the library's `joints`) at sample
    /// `k`, N m (shape `(samples, joints)`).
    #[getter]
    fn torques<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        crate::matrix(py, &self.inner.torques).ok_or_else(|| {
            errors::LibraryError::new_err(format!("domain `{}`: its torque rows differ in length", self.inner.name))
        })
    }

    /// `forces[k, g]`: the world force on stance group `stance[g]` at sample `k`, N (shape
    /// `(samples, len(stance), c)`: `c` = 2, forward x and vertical z, for a sagittal gait; 3, x,
    /// y and z, for a 3-D one).
    #[getter]
    fn forces<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray3<f64>>> {
        let rows = &self.inner.forces;
        let flat: Vec<f64> = rows.iter().flatten().flatten().copied().collect();
        let components = rows.iter().flatten().map(Vec::len).next().unwrap_or(2);
        let shape = (rows.len(), self.inner.stance.len(), components);
        Array3::from_shape_vec(shape, flat).map(|a| a.into_pyarray(py)).map_err(|_| {
            errors::LibraryError::new_err(format!(
                "domain `{}`: a force sample has another number of groups than its stance",
                self.inner.name
            ))
        })
    }
}

/// The references of one gait and variant, for any speed of its feasible range and any time.
/// Made by `GaitLibrary.evaluator(gait, variant)`.
#[pyclass(name = "Evaluator", module = "gaitopt", frozen)]
pub struct PyEvaluator {
    inner: Evaluator,
    /// The library file, for messages.
    path: PathBuf,
}

#[pymethods]
impl PyEvaluator {
    /// The reference at `speed` (m/s, inside `speed_range`) and `time` (s since a stride began,
    /// taken modulo the stride). Raises `LibraryError` outside the feasible range or for a time
    /// that is not finite.
    fn reference(&self, speed: f64, time: f64) -> PyResult<PyReference> {
        let mut inner = self.inner.reference();
        self.inner
            .evaluate(speed, time, &mut inner)
            .map_err(|e| errors::LibraryError::new_err(format!("{}: {e}", self.path.display())))?;
        Ok(PyReference { domain: self.inner.domain_name(inner.domain).to_string(), inner })
    }

    /// The joints of the references' `q`, `qd`, `qdd` and `tau`: the model's actuated joints,
    /// in URDF order.
    #[getter]
    fn joints(&self) -> Vec<String> {
        self.inner.joints().to_vec()
    }

    /// The contact groups of the references' `forces` and `in_stance`.
    #[getter]
    fn groups(&self) -> Vec<String> {
        self.inner.groups().to_vec()
    }

    /// The feasible range, `(lowest, highest)` in m/s: the speeds it gives references at.
    #[getter]
    fn speed_range(&self) -> (f64, f64) {
        let [lo, hi] = self.inner.speed_range();
        (lo, hi)
    }

    /// The library's speeds inside the range, ascending, m/s.
    #[getter]
    fn speeds<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_vec(py, self.inner.speeds().collect())
    }

    fn __repr__(&self) -> String {
        let [lo, hi] = self.inner.speed_range();
        format!("<gaitopt.Evaluator {lo} to {hi} m/s from {}>", self.path.display())
    }
}

/// What a controller tracks at one instant: where in the cycle, the joints' references, the
/// feed-forward torques and the contact forces.
#[pyclass(name = "Reference", module = "gaitopt", frozen)]
pub struct PyReference {
    inner: Reference,
    domain: String,
}

#[pymethods]
impl PyReference {
    /// The speed, m/s.
    #[getter]
    fn speed(&self) -> f64 {
        self.inner.speed
    }

    /// The stride time at this speed (interpolated), s.
    #[getter]
    fn stride_time(&self) -> f64 {
        self.inner.stride_time
    }

    /// The time modulo the stride, s.
    #[getter]
    fn time_in_stride(&self) -> f64 {
        self.inner.time_in_stride
    }

    /// Name of the domain the instant falls in.
    #[getter]
    fn domain(&self) -> String {
        self.domain.clone()
    }

    /// Index of that domain in the cycle.
    #[getter]
    fn domain_index(&self) -> usize {
        self.inner.domain
    }

    /// Phase in the domain, in [0, 1).
    #[getter]
    fn phase(&self) -> f64 {
        self.inner.phase
    }

    /// Time since the domain began, s.
    #[getter]
    fn time_in_domain(&self) -> f64 {
        self.inner.time_in_domain
    }

    /// The domain's duration at this speed (interpolated), s.
    #[getter]
    fn domain_duration(&self) -> f64 {
        self.inner.domain_duration
    }

    /// Joint positions, rad, in the evaluator's `joints` order (shape `(joints,)`).
    #[getter]
    fn q<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.inner.positions)
    }

    /// Joint velocities, rad/s (shape `(joints,)`).
    #[getter]
    fn qd<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.inner.velocities)
    }

    /// Joint accelerations, rad/s^2 (shape `(joints,)`).
    #[getter]
    fn qdd<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.inner.accelerations)
    }

    /// Feed-forward joint torques, N m (shape `(joints,)`).
    #[getter]
    fn tau<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.inner.torques)
    }

    /// Per contact group (the evaluator's `groups`), the world force on it, N: forward x and
    /// vertical z for a sagittal gait (shape `(groups, 2)`), x, y and z for a 3-D one
    /// (`(groups, 3)`); zero in swing.
    #[getter]
    fn forces<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let flat: Vec<f64> = self.inner.forces.iter().flatten().copied().collect();
        let components = self.inner.forces.first().map_or(0, Vec::len);
        Array2::from_shape_vec((self.inner.forces.len(), components), flat)
            .expect("every group's force has the evaluator's components")
            .into_pyarray(py)
    }

    /// Per contact group, whether it is in stance.
    #[getter]
    fn in_stance(&self) -> Vec<bool> {
        self.inner.in_stance.clone()
    }

    fn __repr__(&self) -> String {
        format!("<gaitopt.Reference {} m/s, domain {} phase {:.4}>", self.inner.speed, self.domain, self.inner.phase)
    }
}

/// Adds the classes to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyGaitLibrary>()?;
    m.add_class::<PyLibraryPoint>()?;
    m.add_class::<PyLibraryDomain>()?;
    m.add_class::<PyEvaluator>()?;
    m.add_class::<PyReference>()?;
    Ok(())
}
