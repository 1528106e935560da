//! Gait libraries (`library.json` of a study) and the references a controller tracks.
//!
//! Seam: the references come from [`evaluate_point`], which evaluates a library point's Bezier
//! polynomials at its own speeds. When gaitopt's library gains its evaluator (interpolation
//! across speeds, torques and stance forces), `evaluate_point` calls it instead and `Reference`
//! gains those fields; the Python API stays.

use std::path::PathBuf;

use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArray2};
use pyo3::prelude::*;

use gaitopt::library::{GaitEntry, GaitLibrary, LibraryDomain, LibraryPoint};
use gaitopt::study::spec::NOMINAL;
use gaitopt::transcription::bezier;

use crate::errors;

/// How far a requested speed may be from a library speed and still be that speed, m/s.
const SPEED_MATCH: f64 = 1e-9;

/// A gait library: for each gait (on each design variant of its study) and speed, each
/// domain's duration and the Bezier coefficients of every actuated joint of the full robot.
#[pyclass(name = "GaitLibrary", module = "gaitopt", frozen)]
pub struct PyGaitLibrary {
    inner: GaitLibrary,
    path: PathBuf,
}

impl PyGaitLibrary {
    /// The entry of a gait on a variant, or an error listing what the library holds.
    fn entry(&self, gait: &str, variant: &str) -> PyResult<&GaitEntry> {
        self.inner.entry(gait, variant).ok_or_else(|| {
            let held: Vec<String> = self.inner.gaits.iter().map(|g| format!("{}/{}", g.gait, g.variant)).collect();
            errors::library(format!(
                "{}: no gait `{gait}` on variant `{variant}` (it holds {})",
                self.path.display(),
                if held.is_empty() { "none".to_string() } else { held.join(", ") }
            ))
        })
    }

    /// The point of a gait at exactly `speed`, or an error naming the speeds it holds.
    fn point_at(&self, gait: &str, speed: f64, variant: &str) -> PyResult<(usize, &LibraryPoint)> {
        let entry = self.entry(gait, variant)?;
        entry.points.iter().enumerate().find(|(_, p)| (p.speed - speed).abs() <= SPEED_MATCH).ok_or_else(|| {
            let speeds: Vec<String> = entry.points.iter().map(|p| format!("{}", p.speed)).collect();
            errors::library(format!(
                "{}: gait `{gait}` ({variant}) has no point at {speed} m/s; references are given at the \
                 library's speeds ({}) until interpolation across speeds is available",
                self.path.display(),
                speeds.join(", ")
            ))
        })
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
                || errors::library(format!("{}: gait `{gait}` ({variant}) has no points", self.path.display())),
            )?;
        Ok(PyLibraryPoint { inner: point.clone() })
    }

    /// The reference of a gait at `speed` (one of the library's speeds) and `time` (s since
    /// the start of a stride; any time, the stride repeats): the domain, its phase, and every
    /// actuated joint's position, velocity and acceleration from the domain's Bezier
    /// polynomials. Raises `LibraryError` for a gait or speed the library does not hold.
    #[pyo3(signature = (gait, speed, time, variant = NOMINAL))]
    fn reference(&self, gait: &str, speed: f64, time: f64, variant: &str) -> PyResult<PyReference> {
        let (index, point) = self.point_at(gait, speed, variant)?;
        let g = self.inner.gaits.iter().position(|e| e.gait == gait && e.variant == variant).expect("found above");
        if !time.is_finite() {
            return Err(errors::library(format!("reference time must be a finite number of seconds, got {time}")));
        }
        evaluate_point(point, time).map_err(|(field, reason)| {
            errors::library(format!("{}: field `gaits[{g}].points[{index}].{field}`: {reason}", self.path.display()))
        })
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
        let rows = &self.inner.bezier;
        let width = rows.first().map_or(0, Vec::len);
        Array2::from_shape_vec((rows.len(), width), rows.concat())
            .map(|a| a.into_pyarray(py))
            .map_err(|_| errors::library(format!("domain `{}`: its Bezier rows differ in length", self.inner.name)))
    }
}

/// What a controller tracks at one instant: the domain, its phase and the joints' references.
#[pyclass(name = "Reference", module = "gaitopt", frozen)]
pub struct PyReference {
    domain: String,
    domain_index: usize,
    phase: f64,
    q: Vec<f64>,
    qd: Vec<f64>,
    qdd: Vec<f64>,
}

#[pymethods]
impl PyReference {
    /// Name of the domain the instant falls in.
    #[getter]
    fn domain(&self) -> String {
        self.domain.clone()
    }

    /// Index of that domain in the cycle.
    #[getter]
    fn domain_index(&self) -> usize {
        self.domain_index
    }

    /// Phase in the domain, 0 to 1.
    #[getter]
    fn phase(&self) -> f64 {
        self.phase
    }

    /// Joint positions, rad, in the library's `joints` order.
    #[getter]
    fn q<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.q)
    }

    /// Joint velocities, rad/s.
    #[getter]
    fn qd<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.qd)
    }

    /// Joint accelerations, rad/s^2.
    #[getter]
    fn qdd<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.qdd)
    }

    fn __repr__(&self) -> String {
        format!("<gaitopt.Reference domain {} phase {:.4}>", self.domain, self.phase)
    }
}

/// The reference of a library point at `time` (wrapped into the stride): the domain holding it
/// (an instant on a boundary belongs to the domain it starts), `s = (t - t0) / T`, and
/// `B(s)`, `B'(s) / T`, `B''(s) / T^2` of every joint. `Err((field, reason))` (the field of the
/// point) for a point without domains, a duration that is not positive or a Bezier row of the
/// wrong length.
fn evaluate_point(point: &LibraryPoint, time: f64) -> Result<PyReference, (String, String)> {
    if point.domains.is_empty() {
        return Err(("domains".into(), "is empty".into()));
    }
    if let Some((d, domain)) =
        point.domains.iter().enumerate().find(|(_, d)| !(d.duration.is_finite() && d.duration > 0.0))
    {
        return Err((format!("domains[{d}].duration"), format!("must be positive, got {}", domain.duration)));
    }
    let stride: f64 = point.domains.iter().map(|d| d.duration).sum();
    let mut t = time.rem_euclid(stride);
    let last = point.domains.len() - 1;
    let mut d = 0;
    while d < last && t >= point.domains[d].duration {
        t -= point.domains[d].duration;
        d += 1;
    }
    let domain = &point.domains[d];
    let phase = (t / domain.duration).clamp(0.0, 1.0);
    let (mut q, mut qd, mut qdd) = (Vec::new(), Vec::new(), Vec::new());
    for (j, row) in domain.bezier.iter().enumerate() {
        if row.len() != bezier::COEFFICIENTS {
            let reason = format!("has {} coefficients, expected {}", row.len(), bezier::COEFFICIENTS);
            return Err((format!("domains[{d}].bezier[{j}]"), reason));
        }
        let [value, first, second] = bezier::evaluate(row, phase);
        q.push(value);
        qd.push(first / domain.duration);
        qdd.push(second / (domain.duration * domain.duration));
    }
    Ok(PyReference { domain: domain.name.clone(), domain_index: d, phase, q, qd, qdd })
}

/// Adds the classes to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyGaitLibrary>()?;
    m.add_class::<PyLibraryPoint>()?;
    m.add_class::<PyLibraryDomain>()?;
    m.add_class::<PyReference>()?;
    Ok(())
}
