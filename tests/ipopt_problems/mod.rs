//! Test problems for the Ipopt wrapper with known optima, and checks shared by its test files:
//! Hock-Schittkowski 71, a 12,000-variable ring of points on the unit circle, the KKT residual of
//! a solution, and a reader for the derivative checker's report.

#![allow(dead_code)] // each test file uses part of this module

use gaitopt::ipopt::{EvalError, Nlp, Scaling, Solution, Solver};

/// Hock-Schittkowski problem 71:
/// `min x1 x4 (x1 + x2 + x3) + x3  s.t.  x1 x2 x3 x4 >= 25,  |x|^2 = 40,  1 <= x <= 5`.
#[derive(Debug, Clone)]
pub struct Hs071 {
    /// Start point (the standard one is (1, 5, 5, 1)).
    pub start: [f64; 4],
    /// Start multipliers (z_lower, z_upper, lambda) for a warm start.
    pub multipliers: Option<([f64; 4], [f64; 4], [f64; 2])>,
    /// A user scaling to hand to Ipopt.
    pub scaling: Option<Scaling>,
}

/// The published optimum of HS071.
pub const HS071_X: [f64; 4] = [1.0, 4.742_999_63, 3.821_149_98, 1.379_408_29];
/// The published optimal objective of HS071.
pub const HS071_F: f64 = 17.014_017_3;

impl Default for Hs071 {
    fn default() -> Self {
        Hs071 { start: [1.0, 5.0, 5.0, 1.0], multipliers: None, scaling: None }
    }
}

impl Hs071 {
    /// A warm start from a solution of HS071: its point and multipliers, with `scaling`.
    pub fn warm_from(solution: &Solution, scaling: Option<Scaling>) -> Self {
        Self::warm_from_vectors([&solution.x, &solution.z_lower, &solution.z_upper, &solution.lambda], scaling)
    }

    /// A warm start from a point `[x, z_lower, z_upper, lambda]`, with `scaling`.
    pub fn warm_from_vectors([x, z_lower, z_upper, lambda]: [&Vec<f64>; 4], scaling: Option<Scaling>) -> Self {
        let array = |v: &Vec<f64>| v.as_slice().try_into().unwrap();
        Hs071 {
            start: array(x),
            multipliers: Some((array(z_lower), array(z_upper), lambda.as_slice().try_into().unwrap())),
            scaling,
        }
    }
}

impl Nlp for Hs071 {
    fn scaling(&self) -> Option<Scaling> {
        self.scaling.clone()
    }
    fn num_variables(&self) -> usize {
        4
    }
    fn num_constraints(&self) -> usize {
        2
    }
    fn bounds(&self, x_lower: &mut [f64], x_upper: &mut [f64], g_lower: &mut [f64], g_upper: &mut [f64]) {
        x_lower.fill(1.0);
        x_upper.fill(5.0);
        g_lower.copy_from_slice(&[25.0, 40.0]);
        g_upper.copy_from_slice(&[f64::INFINITY, 40.0]);
    }
    fn initial_point(&self, x: &mut [f64]) {
        x.copy_from_slice(&self.start);
    }
    fn initial_multipliers(&self, z_lower: &mut [f64], z_upper: &mut [f64], lambda: &mut [f64]) -> bool {
        let Some((zl, zu, l)) = &self.multipliers else {
            return false;
        };
        z_lower.copy_from_slice(zl);
        z_upper.copy_from_slice(zu);
        lambda.copy_from_slice(l);
        true
    }
    fn objective(&mut self, x: &[f64]) -> Result<f64, EvalError> {
        Ok(x[0] * x[3] * (x[0] + x[1] + x[2]) + x[2])
    }
    fn objective_gradient(&mut self, x: &[f64], grad: &mut [f64]) -> Result<(), EvalError> {
        grad[0] = x[3] * (2.0 * x[0] + x[1] + x[2]);
        grad[1] = x[0] * x[3];
        grad[2] = x[0] * x[3] + 1.0;
        grad[3] = x[0] * (x[0] + x[1] + x[2]);
        Ok(())
    }
    fn constraints(&mut self, x: &[f64], g: &mut [f64]) -> Result<(), EvalError> {
        g[0] = x[0] * x[1] * x[2] * x[3];
        g[1] = x.iter().map(|v| v * v).sum();
        Ok(())
    }
    fn jacobian_structure(&self) -> Vec<(usize, usize)> {
        (0..2).flat_map(|row| (0..4).map(move |col| (row, col))).collect()
    }
    fn jacobian_values(&mut self, x: &[f64], values: &mut [f64]) -> Result<(), EvalError> {
        let product: [f64; 4] = std::array::from_fn(|i| (0..4).filter(|&j| j != i).map(|j| x[j]).product());
        values[..4].copy_from_slice(&product);
        for (v, xi) in values[4..].iter_mut().zip(x) {
            *v = 2.0 * xi;
        }
        Ok(())
    }
    fn hessian_structure(&self) -> Vec<(usize, usize)> {
        (0..4).flat_map(|row| (0..=row).map(move |col| (row, col))).collect()
    }
    fn hessian_values(&mut self, x: &[f64], sigma: f64, lambda: &[f64], values: &mut [f64]) -> Result<(), EvalError> {
        // Entries in the order (0,0) (1,0) (1,1) (2,0) (2,1) (2,2) (3,0) (3,1) (3,2) (3,3).
        let objective = [2.0 * x[3], x[3], 0.0, x[3], 0.0, 0.0, 2.0 * x[0] + x[1] + x[2], x[0], x[0], 0.0];
        let product =
            [0.0, x[2] * x[3], 0.0, x[1] * x[3], x[0] * x[3], 0.0, x[1] * x[2], x[0] * x[2], x[0] * x[1], 0.0];
        let norm = [2.0, 0.0, 2.0, 0.0, 0.0, 2.0, 0.0, 0.0, 0.0, 2.0];
        for k in 0..10 {
            values[k] = sigma * objective[k] + lambda[0] * product[k] + lambda[1] * norm[k];
        }
        Ok(())
    }
}

/// A closed ring of `points` points `p_i` in the plane, each held on the unit circle, each
/// pulled towards its anchor `c u_i` (u_i the unit vector at angle `2 pi i / points`) and
/// joined to its neighbours by springs of stiffness `mu`:
/// `min sum |p_i - c u_i|^2 + mu sum |p_{i+1} - p_i|^2  s.t. |p_i|^2 = 1,  -1.5 <= p_i <= 1.5`.
///
/// By symmetry `p_i = u_i` is stationary; the reduced Hessian in the angle perturbations
/// `e_i` is `2c e'e + 2 mu cos(d) sum (e_{i+1} - e_i)^2 > 0` (d = 2 pi / points), so it is a
/// strict local minimum, with objective `points ((c - 1)^2 + mu (2 - 2 cos d))` and multipliers
/// `lambda_i = (c - 1) - mu (2 - 2 cos d)`. The start point perturbs each point's angle and
/// radius.
#[derive(Debug, Clone)]
pub struct Ring {
    pub points: usize,
    pub anchor_radius: f64,
    pub stiffness: f64,
    /// The unit vectors u_i.
    directions: Vec<[f64; 2]>,
}

impl Default for Ring {
    /// 6,000 points (12,000 variables), anchors at radius 2, unit stiffness.
    fn default() -> Self {
        Ring::new(6000, 2.0, 1.0)
    }
}

impl Ring {
    pub fn new(points: usize, anchor_radius: f64, stiffness: f64) -> Self {
        let directions = (0..points)
            .map(|i| {
                let angle = std::f64::consts::TAU * i as f64 / points as f64;
                [angle.cos(), angle.sin()]
            })
            .collect();
        Ring { points, anchor_radius, stiffness, directions }
    }
    fn spacing_term(&self) -> f64 {
        2.0 - 2.0 * (std::f64::consts::TAU / self.points as f64).cos()
    }
    /// The optimum `u_i`, interleaved (x_0, y_0, x_1, y_1, ...).
    pub fn optimum(&self) -> Vec<f64> {
        self.directions.iter().flatten().copied().collect()
    }
    /// The optimal objective.
    pub fn optimal_objective(&self) -> f64 {
        self.points as f64 * ((self.anchor_radius - 1.0).powi(2) + self.stiffness * self.spacing_term())
    }
    /// The optimal constraint multiplier (the same for every point).
    pub fn optimal_multiplier(&self) -> f64 {
        (self.anchor_radius - 1.0) - self.stiffness * self.spacing_term()
    }
    fn next(&self, i: usize) -> usize {
        (i + 1) % self.points
    }
    fn anchor(&self, i: usize) -> [f64; 2] {
        self.directions[i].map(|u| self.anchor_radius * u)
    }
}

impl Nlp for Ring {
    fn num_variables(&self) -> usize {
        2 * self.points
    }
    fn num_constraints(&self) -> usize {
        self.points
    }
    fn bounds(&self, x_lower: &mut [f64], x_upper: &mut [f64], g_lower: &mut [f64], g_upper: &mut [f64]) {
        x_lower.fill(-1.5);
        x_upper.fill(1.5);
        g_lower.fill(1.0);
        g_upper.fill(1.0);
    }
    fn initial_point(&self, x: &mut [f64]) {
        for i in 0..self.points {
            let angle = std::f64::consts::TAU * i as f64 / self.points as f64 + 0.05 * (7.3 * i as f64).sin();
            let radius = 1.0 + 0.2 * (3.1 * i as f64).cos();
            x[2 * i] = radius * angle.cos();
            x[2 * i + 1] = radius * angle.sin();
        }
    }
    fn objective(&mut self, x: &[f64]) -> Result<f64, EvalError> {
        let mut f = 0.0;
        for i in 0..self.points {
            let j = self.next(i);
            let [ax, ay] = self.anchor(i);
            f += (x[2 * i] - ax).powi(2) + (x[2 * i + 1] - ay).powi(2);
            f += self.stiffness * ((x[2 * j] - x[2 * i]).powi(2) + (x[2 * j + 1] - x[2 * i + 1]).powi(2));
        }
        Ok(f)
    }
    fn objective_gradient(&mut self, x: &[f64], grad: &mut [f64]) -> Result<(), EvalError> {
        for i in 0..self.points {
            let j = self.next(i);
            let prev = (i + self.points - 1) % self.points;
            let anchor = self.anchor(i);
            for d in 0..2 {
                grad[2 * i + d] = 2.0 * (x[2 * i + d] - anchor[d])
                    + 2.0 * self.stiffness * (2.0 * x[2 * i + d] - x[2 * prev + d] - x[2 * j + d]);
            }
        }
        Ok(())
    }
    fn constraints(&mut self, x: &[f64], g: &mut [f64]) -> Result<(), EvalError> {
        for (i, gi) in g.iter_mut().enumerate() {
            *gi = x[2 * i].powi(2) + x[2 * i + 1].powi(2);
        }
        Ok(())
    }
    fn jacobian_structure(&self) -> Vec<(usize, usize)> {
        (0..self.points).flat_map(|i| [(i, 2 * i), (i, 2 * i + 1)]).collect()
    }
    fn jacobian_values(&mut self, x: &[f64], values: &mut [f64]) -> Result<(), EvalError> {
        for (v, xi) in values.iter_mut().zip(x) {
            *v = 2.0 * xi;
        }
        Ok(())
    }
    /// Per point: its two diagonal entries, then the two couplings with the next point.
    fn hessian_structure(&self) -> Vec<(usize, usize)> {
        (0..self.points)
            .flat_map(|i| {
                let j = self.next(i);
                let (hi, lo) = (i.max(j), i.min(j));
                [(2 * i, 2 * i), (2 * i + 1, 2 * i + 1), (2 * hi, 2 * lo), (2 * hi + 1, 2 * lo + 1)]
            })
            .collect()
    }
    fn hessian_values(&mut self, _x: &[f64], sigma: f64, lambda: &[f64], values: &mut [f64]) -> Result<(), EvalError> {
        for (i, chunk) in values.chunks_exact_mut(4).enumerate() {
            let diagonal = sigma * (2.0 + 4.0 * self.stiffness) + 2.0 * lambda[i];
            let coupling = -2.0 * sigma * self.stiffness;
            chunk.copy_from_slice(&[diagonal, diagonal, coupling, coupling]);
        }
        Ok(())
    }
}

/// Max-norm of the stationarity residual `grad f + J' lambda - z_lower + z_upper` at a solution,
/// computed from the problem's own derivatives.
pub fn stationarity_residual<P: Nlp>(nlp: &mut P, solution: &Solution) -> f64 {
    let x = &solution.x;
    let mut residual = vec![0.0; nlp.num_variables()];
    nlp.objective_gradient(x, &mut residual).unwrap();
    let structure = nlp.jacobian_structure();
    let mut values = vec![0.0; structure.len()];
    nlp.jacobian_values(x, &mut values).unwrap();
    for (&(row, col), v) in structure.iter().zip(&values) {
        residual[col] += v * solution.lambda[row];
    }
    for (i, r) in residual.iter_mut().enumerate() {
        *r += solution.z_upper[i] - solution.z_lower[i];
    }
    residual.iter().fold(0.0, |m, r| m.max(r.abs()))
}

/// Which callback of an [`Altered`] problem misbehaves.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Callback {
    Bounds,
    Objective,
    Constraints,
    Hessian,
}

/// How it misbehaves.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Fault {
    /// Returns an [`EvalError`].
    Error,
    /// Panics.
    Panic,
}

/// An edit of a problem's bounds: (x_lower, x_upper, g_lower, g_upper).
pub type BoundsEdit = fn(&mut [f64], &mut [f64], &mut [f64], &mut [f64]);

/// A problem with some of its answers replaced, to provoke the wrapper's checks: every field
/// left `None` passes the inner problem's answer through.
#[derive(Debug, Clone, Default)]
pub struct Altered<P> {
    pub inner: P,
    pub num_variables: Option<usize>,
    pub jacobian_structure: Option<Vec<(usize, usize)>>,
    pub hessian_structure: Option<Vec<(usize, usize)>>,
    /// Applied to the bounds after the inner problem filled them.
    pub edit_bounds: Option<BoundsEdit>,
    pub start: Option<Vec<f64>>,
    /// Added to one gradient entry: (index, offset).
    pub gradient_offset: Option<(usize, f64)>,
    /// Added to one Hessian value: (entry, offset).
    pub hessian_offset: Option<(usize, f64)>,
    /// A callback that fails from its `after`-th call on (0: the first call).
    pub fault: Option<(Callback, Fault, usize)>,
    /// Calls so far of the faulty callback.
    pub calls: usize,
}

impl<P> Altered<P> {
    pub fn new(inner: P) -> Self {
        Altered {
            inner,
            num_variables: None,
            jacobian_structure: None,
            hessian_structure: None,
            edit_bounds: None,
            start: None,
            gradient_offset: None,
            hessian_offset: None,
            fault: None,
            calls: 0,
        }
    }

    /// Fails if `callback` is the faulty one and its time has come.
    fn maybe_fail(&mut self, callback: Callback) -> Result<(), EvalError> {
        let Some((faulty, fault, after)) = self.fault else {
            return Ok(());
        };
        if faulty != callback {
            return Ok(());
        }
        self.calls += 1;
        if self.calls <= after {
            return Ok(());
        }
        match fault {
            Fault::Error => Err(EvalError::from(format!("{callback:?} failed on call {}", self.calls))),
            Fault::Panic => panic!("{callback:?} panicked on call {}", self.calls),
        }
    }
}

impl<P: Nlp> Nlp for Altered<P> {
    fn num_variables(&self) -> usize {
        self.num_variables.unwrap_or_else(|| self.inner.num_variables())
    }
    fn num_constraints(&self) -> usize {
        self.inner.num_constraints()
    }
    fn bounds(&self, x_lower: &mut [f64], x_upper: &mut [f64], g_lower: &mut [f64], g_upper: &mut [f64]) {
        if matches!(self.fault, Some((Callback::Bounds, Fault::Panic, _))) {
            panic!("bounds panicked");
        }
        self.inner.bounds(x_lower, x_upper, g_lower, g_upper);
        if let Some(edit) = self.edit_bounds {
            edit(x_lower, x_upper, g_lower, g_upper);
        }
    }
    fn initial_point(&self, x: &mut [f64]) {
        match &self.start {
            Some(start) => x.copy_from_slice(start),
            None => self.inner.initial_point(x),
        }
    }
    fn initial_multipliers(&self, z_lower: &mut [f64], z_upper: &mut [f64], lambda: &mut [f64]) -> bool {
        self.inner.initial_multipliers(z_lower, z_upper, lambda)
    }
    fn objective(&mut self, x: &[f64]) -> Result<f64, EvalError> {
        self.maybe_fail(Callback::Objective)?;
        self.inner.objective(x)
    }
    fn objective_gradient(&mut self, x: &[f64], grad: &mut [f64]) -> Result<(), EvalError> {
        self.inner.objective_gradient(x, grad)?;
        if let Some((index, offset)) = self.gradient_offset {
            grad[index] += offset;
        }
        Ok(())
    }
    fn constraints(&mut self, x: &[f64], g: &mut [f64]) -> Result<(), EvalError> {
        self.maybe_fail(Callback::Constraints)?;
        self.inner.constraints(x, g)
    }
    fn jacobian_structure(&self) -> Vec<(usize, usize)> {
        self.jacobian_structure.clone().unwrap_or_else(|| self.inner.jacobian_structure())
    }
    fn jacobian_values(&mut self, x: &[f64], values: &mut [f64]) -> Result<(), EvalError> {
        self.inner.jacobian_values(x, values)
    }
    fn hessian_structure(&self) -> Vec<(usize, usize)> {
        self.hessian_structure.clone().unwrap_or_else(|| self.inner.hessian_structure())
    }
    fn hessian_values(&mut self, x: &[f64], sigma: f64, lambda: &[f64], values: &mut [f64]) -> Result<(), EvalError> {
        self.maybe_fail(Callback::Hessian)?;
        self.inner.hessian_values(x, sigma, lambda, values)?;
        if let Some((entry, offset)) = self.hessian_offset {
            values[entry] += offset;
        }
        Ok(())
    }
}

/// What Ipopt's derivative checker reported.
#[derive(Debug)]
pub struct DerivativeReport {
    /// The error count of its summary line (0 for "No errors detected").
    pub errors: usize,
    /// The lines that flag an entry (they start with `*`).
    pub flagged: Vec<String>,
}

/// Which derivatives Ipopt's checker compares with finite differences.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DerivativeTest {
    /// Gradient and Jacobian.
    FirstOrder,
    /// Gradient, Jacobian and Hessian.
    SecondOrder,
}

/// A run of Ipopt's derivative checker.
///
/// Ipopt 3.11's checker costs O(n m nnz(J)) for first order and O(m n^2 nnz(H)) for second
/// order (it searches the whole structure for every entry), so a large problem is checked from
/// a late `first_index` or at a smaller size.
#[derive(Debug, Clone, Copy)]
pub struct DerivativeCheck {
    pub test: DerivativeTest,
    /// First variable (first order) or constraint (second order) checked; `None` for all,
    /// objective included.
    pub first_index: Option<usize>,
    /// Finite-difference step relative to max(1, |x_i|) (Ipopt's default is 1e-8).
    pub perturbation: f64,
}

impl DerivativeCheck {
    /// Every derivative, Ipopt's default step.
    pub fn full(test: DerivativeTest) -> Self {
        DerivativeCheck { test, first_index: None, perturbation: 1e-8 }
    }

    /// Runs the checker on `nlp` at its start point (no iterations), with its output captured
    /// through the `output_file` option, and reads the report. Panics if the report lacks the
    /// checker's start lines or its summary.
    pub fn run<P: Nlp>(&self, nlp: &mut P, name: &str) -> DerivativeReport {
        let path = std::path::Path::new(env!("CARGO_TARGET_TMPDIR"))
            .join(format!("ipopt_derivative_test_{name}_{}.txt", std::process::id()));
        let path_text = path.to_str().expect("the target directory path is UTF-8");
        let (option, phases): (&str, &[&str]) = match self.test {
            DerivativeTest::FirstOrder => ("first-order", &["first"]),
            DerivativeTest::SecondOrder => ("second-order", &["first", "second"]),
        };
        let mut solver = Solver::new()
            .option_str("derivative_test", option)
            .option_num("derivative_test_perturbation", self.perturbation)
            .option_int("max_iter", 0)
            .option_int("print_level", 0)
            .option_str("output_file", path_text)
            .option_int("file_print_level", 5);
        if let Some(first) = self.first_index {
            solver = solver.option_int("derivative_test_first_index", first as i64);
        }
        solver.solve(nlp).expect("the derivative test runs");
        let report = std::fs::read_to_string(&path).expect("Ipopt wrote the output file");
        std::fs::remove_file(&path).ok();
        DerivativeReport::parse(&report, phases)
    }
}

impl DerivativeReport {
    /// Reads a report that must contain the start line of each of `phases`.
    fn parse(report: &str, phases: &[&str]) -> DerivativeReport {
        for phase in phases {
            let start = format!("Starting derivative checker for {phase} derivatives.");
            assert!(report.contains(&start), "no {phase}-order check in the report:\n{report}");
        }
        let errors = if report.contains("No errors detected by derivative checker.") {
            0
        } else {
            let summary = report
                .lines()
                .find_map(|line| line.trim().strip_prefix("Derivative checker detected "))
                .unwrap_or_else(|| panic!("no summary line in the report:\n{report}"));
            summary.split_whitespace().next().and_then(|n| n.parse().ok()).expect("an error count")
        };
        let flagged = report.lines().filter(|l| l.starts_with('*')).map(str::to_owned).collect();
        DerivativeReport { errors, flagged }
    }
}
