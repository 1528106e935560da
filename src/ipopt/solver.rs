//! The [`Solver`] builder and the solve itself: options are checked, the problem is gathered and
//! checked ([`ProblemData`]), then Ipopt runs with `extern "C"` trampolines that forward each
//! callback to the [`Nlp`]. A trampoline never lets a panic or an [`EvalError`] cross into C: it
//! records the failure, answers "evaluation failed" to Ipopt, refuses every later call and asks
//! Ipopt to stop at its next iteration callback; the solve then returns the failure.
//!
//! Ipopt with MUMPS is not safe for concurrent solves in one process, so every solve (and every
//! read of Ipopt's option registry) holds one process-wide lock.

use std::any::Any;
use std::cell::Cell;
use std::ffi::c_void;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::{Mutex, Once, PoisonError};
use std::time::{Duration, Instant};

use serde::{Deserialize, Serialize};

use super::linear_solver::Registration;
use super::options::{self, CheckedOption, CheckedValue, LockToken, OptionValue};
use super::sys::{self, Bool, Index, Number, UserDataPtr};
use super::validate::{ProblemData, Triplets};
use super::{EvalError, IpoptError, LinearSolver, Nlp, Scaling, Status};
use crate::kkt::KktStatistics;

/// Serialises all use of Ipopt within the process.
static IPOPT_LOCK: Mutex<()> = Mutex::new(());

thread_local! {
    /// Whether this thread is inside a solve (a callback calling `solve` or `check_options`
    /// would deadlock on the Ipopt lock).
    static IN_SOLVE: Cell<bool> = const { Cell::new(false) };
}

/// Options the solver sets before the caller's: no banner, and no `ipopt.opt` read from the
/// working directory.
const DEFAULT_OPTIONS: [(&str, &str); 2] = [("sb", "yes"), ("option_file_name", "")];

/// The threshold of the faer solver's pivot test unless the caller sets `ma27_pivtol` (which
/// Ipopt raises towards `ma27_pivtolmax` when it asks for more accuracy).
const FAER_PIVOT_THRESHOLD: f64 = 1e-6;

/// The iteration callback's type: progress in, "keep going" out.
type IterationCallback<'a> = dyn FnMut(&IterationInfo) -> bool + 'a;

/// Progress at one Ipopt iteration, handed to the [`Solver::on_iteration`] callback.
#[derive(Debug, Clone, PartialEq)]
pub struct IterationInfo {
    /// Iteration number (0 is the start point).
    pub iteration: usize,
    /// Whether Ipopt is in its restoration phase.
    pub restoration: bool,
    /// Objective value as Ipopt reports it (unscaled).
    pub objective: f64,
    /// Constraint violation (max-norm).
    pub primal_infeasibility: f64,
    /// Dual infeasibility (max-norm).
    pub dual_infeasibility: f64,
    /// Barrier parameter.
    pub mu: f64,
    /// Max-norm of the primal step.
    pub step_norm: f64,
    /// Hessian regularisation (0 for none).
    pub regularization: f64,
    /// Step size for the dual variables.
    pub alpha_dual: f64,
    /// Step size for the primal variables.
    pub alpha_primal: f64,
    /// Number of line-search trials.
    pub line_search_trials: usize,
    /// Wall time since the solve started, in seconds.
    pub elapsed_seconds: f64,
}

/// The outcome of a solve that ran: Ipopt's status and its final iterate.
///
/// When Ipopt stops before producing an iterate (e.g. [`Status::InvalidNumberDetected`] at the
/// start point) `x` is the start point and `objective` is NaN.
#[derive(Debug, Clone, PartialEq)]
pub struct Solution {
    /// How the solve ended.
    pub status: Status,
    /// Final variables.
    pub x: Vec<f64>,
    /// Objective at `x`.
    pub objective: f64,
    /// Constraint values at `x`.
    pub constraints: Vec<f64>,
    /// Multipliers of the variable lower bounds (>= 0).
    pub z_lower: Vec<f64>,
    /// Multipliers of the variable upper bounds (>= 0).
    pub z_upper: Vec<f64>,
    /// Constraint multipliers (Ipopt's sign: `grad f + J' lambda - z_lower + z_upper = 0`).
    pub lambda: Vec<f64>,
    /// Number of iterations.
    pub iterations: usize,
    /// Wall time of the solve, in seconds.
    pub total_seconds: f64,
    /// Part of `total_seconds` spent in the caller's callbacks (evaluations and the iteration
    /// callback).
    pub callback_seconds: f64,
    /// The iterate kept by [`Solver::keep_central_iterate`], if one was reached.
    pub central: Option<CentralIterate>,
    /// What gaitopt's KKT solver did ([`LinearSolver::Faer`] only; Ipopt's MUMPS reports nothing).
    pub kkt: Option<KktStatistics>,
}

impl Solution {
    /// Wall time spent in Ipopt itself: `total_seconds - callback_seconds`.
    pub fn ipopt_seconds(&self) -> f64 {
        (self.total_seconds - self.callback_seconds).max(0.0)
    }
}

/// An iterate from the middle of a solve, on (near) the central path of barrier parameter `mu`:
/// strictly inside the bounds and nearly feasible, a better start for a neighbouring problem
/// than the optimum, whose active variables sit on their bounds (see
/// [`Solver::keep_central_iterate`]). Same units and signs as [`Solution`]'s vectors.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CentralIterate {
    /// Ipopt's iteration number.
    pub iteration: usize,
    /// The barrier parameter the iterate was computed for (of the scaled problem; Ipopt reports
    /// it at the iteration before, with the iterate the step started from).
    pub mu: f64,
    /// Variables.
    pub x: Vec<f64>,
    /// Lower-bound multipliers, those of the central path: `mu / (x - x_lower)` in the
    /// problem's units (0 without a bound).
    pub z_lower: Vec<f64>,
    /// Upper-bound multipliers, likewise `mu / (x_upper - x)`.
    pub z_upper: Vec<f64>,
    /// Constraint multipliers of the iterate.
    pub lambda: Vec<f64>,
}

/// The Hessian callback's latest point while a central iterate is sought: the iterate of the
/// iteration Ipopt reports next (it evaluates the Hessian at each new iterate first).
#[derive(Default)]
struct HessianPoint {
    x: Vec<f64>,
    /// The Hessian's constraint weights; divided by `objective_factor` they are the multipliers.
    weights: Vec<f64>,
    /// Ipopt's objective factor: its objective scaling outside the restoration phase.
    objective_factor: f64,
    /// Whether it was evaluated since the last iteration callback.
    fresh: bool,
}

impl HessianPoint {
    /// The central iterate of this point at barrier parameter `mu`, for bounds `lower`, `upper`.
    /// A gap below Ipopt's default bound relaxation (1e-8 relative) counts as that relaxation.
    fn central(&self, iteration: usize, mu: f64, lower: &[f64], upper: &[f64]) -> CentralIterate {
        let scaled_mu = mu / self.objective_factor;
        let multiplier = |bound: f64, gap: f64| {
            if bound.is_finite() {
                scaled_mu / gap.max(1e-8 * bound.abs().max(1.0))
            } else {
                0.0
            }
        };
        let z_lower = self.x.iter().zip(lower).map(|(&x, &l)| multiplier(l, x - l)).collect();
        let z_upper = self.x.iter().zip(upper).map(|(&x, &u)| multiplier(u, u - x)).collect();
        let lambda = self.weights.iter().map(|w| w / self.objective_factor).collect();
        CentralIterate { iteration, mu, x: self.x.clone(), z_lower, z_upper, lambda }
    }
}

/// A builder for an Ipopt solve: options, an optional iteration callback, then [`solve`].
///
/// Options are checked against Ipopt's registry when the solve starts (or by
/// [`check_options`](Solver::check_options)). Defaults: `sb=yes` (no banner) and
/// `option_file_name=""` (no `ipopt.opt`); the caller's options win. The print level is Ipopt's
/// (an iteration table on stdout) unless `print_level` is set.
///
/// [`solve`]: Solver::solve
#[derive(Default)]
pub struct Solver<'a> {
    options: Vec<(String, OptionValue)>,
    on_iteration: Option<Box<IterationCallback<'a>>>,
    linear_solver: LinearSolver,
    single_threaded_kkt: bool,
    central_target: Option<(f64, f64)>,
}

impl<'a> Solver<'a> {
    /// A solver with the defaults above.
    pub fn new() -> Self {
        Self::default()
    }

    /// Sets a string option (a string that parses as a number also sets a numeric option).
    pub fn option_str(mut self, name: &str, value: &str) -> Self {
        self.options.push((name.to_owned(), OptionValue::Str(value.to_owned())));
        self
    }

    /// Sets a numeric option (an integral value also sets an integer option).
    pub fn option_num(mut self, name: &str, value: f64) -> Self {
        self.options.push((name.to_owned(), OptionValue::Num(value)));
        self
    }

    /// Sets an integer option (also sets a numeric option).
    pub fn option_int(mut self, name: &str, value: i64) -> Self {
        self.options.push((name.to_owned(), OptionValue::Int(value)));
        self
    }

    /// Chooses the solver of the KKT systems (default MUMPS); an explicit `linear_solver` option
    /// wins over it.
    pub fn linear_solver(mut self, solver: LinearSolver) -> Self {
        self.linear_solver = solver;
        self
    }

    /// Whether gaitopt's KKT solver factorises on the solving thread alone instead of two
    /// (default: two). The factors are the same; one thread suits a caller that keeps every core
    /// busy with solves of its own. MUMPS ignores it.
    pub fn single_threaded_kkt(mut self, single: bool) -> Self {
        self.single_threaded_kkt = single;
        self
    }

    /// Keeps the first iterate (outside the restoration phase) computed for a barrier parameter
    /// of at most `mu` and whose constraint violation (as the iteration callback reports it) is at
    /// most `infeasibility`, as [`Solution::central`]: its variables and constraint
    /// multipliers, with the bound multipliers of the central path (Ipopt's C interface does not
    /// hand over its own during a solve). The adaptive barrier strategy may lower mu early, far
    /// from feasibility, hence the second test. It costs a copy of the variables and
    /// multipliers per iteration until then.
    pub fn keep_central_iterate(mut self, mu: f64, infeasibility: f64) -> Self {
        self.central_target = Some((mu, infeasibility));
        self
    }

    /// Calls `callback` at every iteration; returning false stops the solve with
    /// [`Status::UserRequestedStop`].
    pub fn on_iteration(mut self, callback: impl FnMut(&IterationInfo) -> bool + 'a) -> Self {
        self.on_iteration = Some(Box::new(callback));
        self
    }

    /// Checks every option against Ipopt's registry without solving.
    pub fn check_options(&self) -> Result<(), IpoptError> {
        let _nesting = NestingGuard::enter()?;
        let lock = lock_ipopt();
        self.checked_options(false, false, &lock).map(|_| ())
    }

    /// Solves `nlp`. `Ok` for every solve that ran, converged or not (see
    /// [`Solution::status`]); `Err` for an invalid option or problem, or a callback that failed
    /// or panicked.
    pub fn solve<P: Nlp + ?Sized>(&mut self, nlp: &mut P) -> Result<Solution, IpoptError> {
        let _nesting = NestingGuard::enter()?;
        let ProblemData {
            n,
            m,
            x_lower,
            x_upper,
            g_lower,
            g_upper,
            mut x,
            mut z_lower,
            mut z_upper,
            mut lambda,
            warm_start,
            jacobian,
            hessian,
        } = ProblemData::gather(nlp)?;

        let scaling = nlp.scaling();
        if let Some(s) = &scaling {
            check_scaling(s, n, m)?;
        }
        let lock = lock_ipopt();
        let options = self.checked_options(warm_start, scaling.is_some(), &lock)?;
        if let Some(s) = scaling.as_ref().filter(|_| warm_start && user_scaling_in_effect(&options)) {
            // Ipopt 3.11 scales the bound multipliers of a start by the variable scaling instead
            // of its inverse (OrigIpoptNLP::GetStartingPoint; the multipliers it returns are
            // right): dividing by the factor squared first makes its product the intended one.
            for ((zl, zu), d) in z_lower.iter_mut().zip(z_upper.iter_mut()).zip(&s.x) {
                *zl /= d * d;
                *zu /= d * d;
            }
        }
        let problem = Problem::create::<P>(n, m, &x_lower, &x_upper, &g_lower, &g_upper, &jacobian, &hessian)?;
        for option in &options {
            problem.set(option)?;
        }
        if let Some(mut scaling) = scaling {
            // SAFETY: the problem is live; the arrays have n and m entries and Ipopt copies them.
            unsafe {
                sys::SetIpoptProblemScaling(
                    problem.0,
                    scaling.objective,
                    scaling.x.as_mut_ptr(),
                    if m == 0 { std::ptr::null_mut() } else { scaling.g.as_mut_ptr() },
                );
            }
        }

        let registration =
            (self.linear_solver == LinearSolver::Faer).then(|| Registration::new(&lock, m, !self.single_threaded_kkt));
        let start = Instant::now();
        let mut state = CallbackState {
            nlp,
            n,
            m,
            jacobian: &jacobian,
            hessian: &hessian,
            on_iteration: match &mut self.on_iteration {
                Some(callback) => Some(&mut **callback),
                None => None,
            },
            failure: None,
            callback_time: Duration::ZERO,
            iterations: 0,
            start,
            central_target: self.central_target,
            x_lower: &x_lower,
            x_upper: &x_upper,
            hessian_point: HessianPoint::default(),
            previous_mu: None,
            central: None,
        };
        let mut constraints = vec![0.0; m];
        let mut objective = f64::NAN;
        // For m == 0 Ipopt takes null constraint arrays.
        let or_null = |v: &mut Vec<f64>| {
            if v.is_empty() {
                std::ptr::null_mut()
            } else {
                v.as_mut_ptr()
            }
        };
        // SAFETY: the problem is live; x, z_lower, z_upper have n entries and constraints,
        // lambda m (or are null for m == 0), as the problem was created with; `state` outlives
        // the call and is only touched by the trampolines of type P while Ipopt runs; the lock
        // is held.
        let code = unsafe {
            sys::SetIntermediateCallback(problem.0, Some(intermediate::<P>));
            sys::IpoptSolve(
                problem.0,
                x.as_mut_ptr(),
                or_null(&mut constraints),
                &mut objective,
                or_null(&mut lambda),
                z_lower.as_mut_ptr(),
                z_upper.as_mut_ptr(),
                &mut state as *mut CallbackState<'_, P> as *mut c_void,
            )
        };
        let total = start.elapsed();
        let kkt = registration.as_ref().map(Registration::statistics);
        // Freeing the problem closes Ipopt's output file before the caller reads it.
        drop(problem);
        drop(registration);
        drop(lock);

        if let Some(failure) = state.failure {
            return Err(failure);
        }
        Ok(Solution {
            status: Status::from_code(code).ok_or(IpoptError::UnknownStatus(code))?,
            x,
            objective,
            constraints,
            z_lower,
            z_upper,
            lambda,
            iterations: state.iterations,
            total_seconds: total.as_secs_f64(),
            callback_seconds: state.callback_time.as_secs_f64(),
            central: state.central,
            kkt,
        })
    }

    /// The wrapper's defaults (a warm start's initial point, a user scaling if the problem has
    /// one), then the caller's options, all checked.
    fn checked_options(
        &self,
        warm_start: bool,
        user_scaling: bool,
        lock: &LockToken<'_>,
    ) -> Result<Vec<CheckedOption>, IpoptError> {
        let warm = warm_start.then_some(("warm_start_init_point", "yes"));
        let scaling = user_scaling.then_some(("nlp_scaling_method", "user-scaling"));
        let linear_solver = ("linear_solver", self.linear_solver.ipopt_name());
        let defaults = DEFAULT_OPTIONS
            .into_iter()
            .chain([linear_solver])
            .chain(warm)
            .chain(scaling)
            .map(|(name, value)| (name.to_owned(), OptionValue::Str(value.to_owned())));
        // gaitopt's solver reads its pivot threshold from ma27_pivtol; Ipopt's default for MA27
        // (1e-8) lets its solves lose up to 1e-8 of backward error, 1e-6 keeps them near 1e-11.
        let pivot_threshold = (self.linear_solver == LinearSolver::Faer)
            .then(|| ("ma27_pivtol".to_owned(), OptionValue::Num(FAER_PIVOT_THRESHOLD)));
        defaults
            .chain(pivot_threshold)
            .collect::<Vec<_>>()
            .iter()
            .chain(&self.options)
            .map(|(name, value)| options::check(name, value, lock))
            .collect()
    }
}

/// Whether the options, the last setting winning, leave Ipopt on the user's scaling.
fn user_scaling_in_effect(options: &[CheckedOption]) -> bool {
    options
        .iter()
        .rev()
        .find(|o| o.name.as_bytes() == b"nlp_scaling_method")
        .is_some_and(|o| matches!(&o.value, CheckedValue::Str(v) if v.as_bytes() == b"user-scaling"))
}

/// A user scaling has one positive finite factor per variable and per constraint.
fn check_scaling(s: &Scaling, n: usize, m: usize) -> Result<(), IpoptError> {
    let reason = |reason: String| Err(IpoptError::InvalidScaling { reason });
    if s.x.len() != n || s.g.len() != m {
        return reason(format!(
            "{} variable and {} constraint factors for {n} variables and {m} constraints",
            s.x.len(),
            s.g.len()
        ));
    }
    let bad = |v: &f64| !(v.is_finite() && *v > 0.0);
    if bad(&s.objective) {
        return reason(format!("the objective factor is {}", s.objective));
    }
    for (what, factors) in [("variable", &s.x), ("constraint", &s.g)] {
        if let Some(i) = factors.iter().position(bad) {
            return reason(format!("{what} factor {i} is {}; factors must be positive", factors[i]));
        }
    }
    Ok(())
}

fn lock_ipopt() -> LockToken<'static> {
    // A panic never happens while the lock is held (callbacks catch theirs), but if one did,
    // the guarded data is `()` and nothing is left inconsistent.
    let lock = IPOPT_LOCK.lock().unwrap_or_else(PoisonError::into_inner);
    static BLAS_THREADS: Once = Once::new();
    // SAFETY: the shim only reads the environment and calls OpenBLAS's own setter; under the
    // lock no solve, hence no BLAS call of Ipopt's, is under way.
    BLAS_THREADS.call_once(|| unsafe {
        sys::gaitopt_single_threaded_blas();
    });
    lock
}

/// Marks this thread as using Ipopt for as long as it lives.
struct NestingGuard;

impl NestingGuard {
    fn enter() -> Result<NestingGuard, IpoptError> {
        if IN_SOLVE.with(|flag| flag.replace(true)) {
            return Err(IpoptError::NestedSolve);
        }
        Ok(NestingGuard)
    }
}

impl Drop for NestingGuard {
    fn drop(&mut self) {
        IN_SOLVE.with(|flag| flag.set(false));
    }
}

/// An `IpoptProblem` handle, freed on drop.
struct Problem(sys::IpoptProblem);

impl Problem {
    #[allow(clippy::too_many_arguments)]
    fn create<P: Nlp + ?Sized>(
        n: usize,
        m: usize,
        x_lower: &[f64],
        x_upper: &[f64],
        g_lower: &[f64],
        g_upper: &[f64],
        jacobian: &Triplets,
        hessian: &Triplets,
    ) -> Result<Problem, IpoptError> {
        // SAFETY: the bound arrays have n and m entries (Ipopt copies them and never writes);
        // sizes fit i32 (checked in ProblemData::gather); the callbacks match Ipopt's types.
        let handle = unsafe {
            sys::CreateIpoptProblem(
                n as Index,
                x_lower.as_ptr() as *mut Number,
                x_upper.as_ptr() as *mut Number,
                m as Index,
                g_lower.as_ptr() as *mut Number,
                g_upper.as_ptr() as *mut Number,
                jacobian.len() as Index,
                hessian.len() as Index,
                0, // C-style (0-based) indices
                Some(eval_f::<P>),
                Some(eval_g::<P>),
                Some(eval_grad_f::<P>),
                Some(eval_jac_g::<P>),
                Some(eval_h::<P>),
            )
        };
        if handle.is_null() {
            return Err(IpoptError::CreateFailed { reason: "CreateIpoptProblem returned null" });
        }
        Ok(Problem(handle))
    }

    /// Passes one checked option to Ipopt.
    fn set(&self, option: &CheckedOption) -> Result<(), IpoptError> {
        let name = option.name.as_ptr() as *mut _;
        // SAFETY: the problem is live; name and string values are NUL-terminated and only read.
        let accepted = unsafe {
            match &option.value {
                CheckedValue::Str(s) => sys::AddIpoptStrOption(self.0, name, s.as_ptr() as *mut _),
                CheckedValue::Num(x) => sys::AddIpoptNumOption(self.0, name, *x),
                CheckedValue::Int(i) => sys::AddIpoptIntOption(self.0, name, *i),
            }
        };
        if accepted == 0 {
            return Err(IpoptError::InvalidOption {
                name: option.name.to_string_lossy().into_owned(),
                value: format!("{:?}", option.value),
                reason: "Ipopt refused it".into(),
            });
        }
        Ok(())
    }
}

impl Drop for Problem {
    fn drop(&mut self) {
        // SAFETY: the handle came from CreateIpoptProblem and is freed once.
        unsafe { sys::FreeIpoptProblem(self.0) }
    }
}

/// What the trampolines need during one solve; Ipopt hands it back as `user_data`.
struct CallbackState<'s, P: ?Sized> {
    nlp: &'s mut P,
    n: usize,
    m: usize,
    jacobian: &'s Triplets,
    hessian: &'s Triplets,
    on_iteration: Option<&'s mut IterationCallback<'s>>,
    /// The first callback failure; once set, no user code runs again in this solve.
    failure: Option<IpoptError>,
    callback_time: Duration,
    iterations: usize,
    start: Instant,
    /// The barrier parameter and violation at which to keep a central iterate, the bounds it
    /// needs, the latest Hessian point and the iterate once kept.
    central_target: Option<(f64, f64)>,
    x_lower: &'s [f64],
    x_upper: &'s [f64],
    hessian_point: HessianPoint,
    /// The barrier parameter reported at the previous iteration (none after a restoration one).
    previous_mu: Option<f64>,
    central: Option<CentralIterate>,
}

/// Runs `f`, turning a panic into [`IpoptError::CallbackPanicked`].
pub(super) fn catch_panic<T>(callback: &'static str, f: impl FnOnce() -> T) -> Result<T, IpoptError> {
    catch_unwind(AssertUnwindSafe(f))
        .map_err(|payload| IpoptError::CallbackPanicked { callback, message: panic_message(payload.as_ref()) })
}

/// The message of a panic payload (`panic!` with a literal or a format string).
fn panic_message(payload: &(dyn Any + Send)) -> String {
    if let Some(s) = payload.downcast_ref::<&str>() {
        (*s).to_owned()
    } else if let Some(s) = payload.downcast_ref::<String>() {
        s.clone()
    } else {
        "(a panic without a message)".to_owned()
    }
}

/// Runs one piece of user code for Ipopt: `None` (and the failure recorded) if it failed or
/// panicked, or if an earlier one did.
fn run_user<T>(
    failure: &mut Option<IpoptError>,
    clock: &mut Duration,
    callback: &'static str,
    f: impl FnOnce() -> Result<T, EvalError>,
) -> Option<T> {
    if failure.is_some() {
        return None;
    }
    let started = Instant::now();
    let outcome = catch_panic(callback, f);
    *clock += started.elapsed();
    match outcome {
        Ok(Ok(value)) => Some(value),
        Ok(Err(EvalError(message))) => {
            *failure = Some(IpoptError::Callback { callback, message });
            None
        }
        Err(panicked) => {
            *failure = Some(panicked);
            None
        }
    }
}

impl<P: Nlp + ?Sized> CallbackState<'_, P> {
    /// Runs an evaluation of the problem; Ipopt's TRUE on success.
    fn evaluate(&mut self, callback: &'static str, f: impl FnOnce(&mut P) -> Result<(), EvalError>) -> Bool {
        let nlp = &mut *self.nlp;
        run_user(&mut self.failure, &mut self.callback_time, callback, || f(nlp)).is_some() as Bool
    }
}

/// The state behind Ipopt's `user_data`.
///
/// # Safety
/// `user_data` must be the `CallbackState<P>` that `Solver::solve` passed to `IpoptSolve`,
/// during that call.
unsafe fn state<'u, P: ?Sized>(user_data: UserDataPtr) -> &'u mut CallbackState<'u, P> {
    unsafe { &mut *(user_data as *mut CallbackState<'u, P>) }
}

/// A slice over an Ipopt array of `len` entries (empty when `len` is 0, where Ipopt may pass
/// null).
///
/// # Safety
/// For `len > 0`, `ptr` must point to `len` initialised numbers valid for `'u`.
unsafe fn numbers<'u>(ptr: *const Number, len: usize) -> &'u [f64] {
    if len == 0 || ptr.is_null() {
        &[]
    } else {
        unsafe { std::slice::from_raw_parts(ptr, len) }
    }
}

/// Like [`numbers`], writable.
///
/// # Safety
/// For `len > 0`, `ptr` must point to `len` writable numbers, not aliased, valid for `'u`.
unsafe fn numbers_mut<'u>(ptr: *mut Number, len: usize) -> &'u mut [f64] {
    if len == 0 || ptr.is_null() {
        &mut []
    } else {
        unsafe { std::slice::from_raw_parts_mut(ptr, len) }
    }
}

/// Copies a sparsity structure into Ipopt's index arrays; FALSE if the sizes disagree.
///
/// # Safety
/// `rows` and `columns` must point to `len` writable indices.
unsafe fn write_structure(triplets: &Triplets, len: Index, rows: *mut Index, columns: *mut Index) -> Bool {
    if len as usize != triplets.len() || rows.is_null() || columns.is_null() {
        return 0;
    }
    unsafe {
        std::slice::from_raw_parts_mut(rows, triplets.len()).copy_from_slice(&triplets.rows);
        std::slice::from_raw_parts_mut(columns, triplets.len()).copy_from_slice(&triplets.columns);
    }
    1
}

// The trampolines below are called by Ipopt only, during `IpoptSolve`, with the `user_data`
// given there and arrays of the sizes the problem was created with.

unsafe extern "C" fn eval_f<P: Nlp + ?Sized>(
    _n: Index,
    x: *mut Number,
    _new_x: Bool,
    obj_value: *mut Number,
    user_data: UserDataPtr,
) -> Bool {
    let state = unsafe { state::<P>(user_data) };
    let x = unsafe { numbers(x, state.n) };
    state.evaluate("objective", |nlp| {
        let value = nlp.objective(x)?;
        unsafe { *obj_value = value };
        Ok(())
    })
}

unsafe extern "C" fn eval_grad_f<P: Nlp + ?Sized>(
    _n: Index,
    x: *mut Number,
    _new_x: Bool,
    grad_f: *mut Number,
    user_data: UserDataPtr,
) -> Bool {
    let state = unsafe { state::<P>(user_data) };
    let (x, grad) = unsafe { (numbers(x, state.n), numbers_mut(grad_f, state.n)) };
    state.evaluate("objective gradient", |nlp| nlp.objective_gradient(x, grad))
}

unsafe extern "C" fn eval_g<P: Nlp + ?Sized>(
    _n: Index,
    x: *mut Number,
    _new_x: Bool,
    _m: Index,
    g: *mut Number,
    user_data: UserDataPtr,
) -> Bool {
    let state = unsafe { state::<P>(user_data) };
    let (x, g) = unsafe { (numbers(x, state.n), numbers_mut(g, state.m)) };
    state.evaluate("constraints", |nlp| nlp.constraints(x, g))
}

#[allow(clippy::too_many_arguments)]
unsafe extern "C" fn eval_jac_g<P: Nlp + ?Sized>(
    _n: Index,
    x: *mut Number,
    _new_x: Bool,
    _m: Index,
    nele_jac: Index,
    i_row: *mut Index,
    j_col: *mut Index,
    values: *mut Number,
    user_data: UserDataPtr,
) -> Bool {
    let state = unsafe { state::<P>(user_data) };
    if values.is_null() {
        return unsafe { write_structure(state.jacobian, nele_jac, i_row, j_col) };
    }
    let (x, values) = unsafe { (numbers(x, state.n), numbers_mut(values, state.jacobian.len())) };
    state.evaluate("Jacobian values", |nlp| nlp.jacobian_values(x, values))
}

#[allow(clippy::too_many_arguments)]
unsafe extern "C" fn eval_h<P: Nlp + ?Sized>(
    _n: Index,
    x: *mut Number,
    _new_x: Bool,
    obj_factor: Number,
    _m: Index,
    lambda: *mut Number,
    _new_lambda: Bool,
    nele_hess: Index,
    i_row: *mut Index,
    j_col: *mut Index,
    values: *mut Number,
    user_data: UserDataPtr,
) -> Bool {
    let state = unsafe { state::<P>(user_data) };
    if values.is_null() {
        return unsafe { write_structure(state.hessian, nele_hess, i_row, j_col) };
    }
    let (x, lambda, values) =
        unsafe { (numbers(x, state.n), numbers(lambda, state.m), numbers_mut(values, state.hessian.len())) };
    if state.central_target.is_some() && state.central.is_none() && obj_factor > 0.0 {
        let point = &mut state.hessian_point;
        point.x.clear();
        point.x.extend_from_slice(x);
        point.weights.clear();
        point.weights.extend_from_slice(lambda);
        point.objective_factor = obj_factor;
        point.fresh = true;
    }
    state.evaluate("Hessian values", |nlp| nlp.hessian_values(x, obj_factor, lambda, values))
}

#[allow(clippy::too_many_arguments)]
unsafe extern "C" fn intermediate<P: Nlp + ?Sized>(
    alg_mod: Index,
    iter_count: Index,
    obj_value: Number,
    inf_pr: Number,
    inf_du: Number,
    mu: Number,
    d_norm: Number,
    regularization_size: Number,
    alpha_du: Number,
    alpha_pr: Number,
    ls_trials: Index,
    user_data: UserDataPtr,
) -> Bool {
    let state = unsafe { state::<P>(user_data) };
    if state.failure.is_some() {
        return 0; // stop: a callback failed since the last iteration
    }
    state.iterations = iter_count.max(0) as usize;
    if let Some((target, infeasibility)) = state.central_target.filter(|_| state.central.is_none()) {
        // Ipopt reports the barrier parameter of the coming step: this iterate was computed for
        // the one reported at the iteration before.
        let computed_for = state.previous_mu.filter(|_| alg_mod == 0);
        if let Some(step_mu) = computed_for.filter(|&m| m <= target && inf_pr <= infeasibility) {
            if state.hessian_point.fresh {
                let central = state.hessian_point.central(state.iterations, step_mu, state.x_lower, state.x_upper);
                state.central = Some(central);
            }
        }
        state.hessian_point.fresh = false;
        state.previous_mu = (alg_mod == 0).then_some(mu);
    }
    let Some(callback) = state.on_iteration.as_deref_mut() else {
        return 1;
    };
    let info = IterationInfo {
        iteration: state.iterations,
        restoration: alg_mod == 1,
        objective: obj_value,
        primal_infeasibility: inf_pr,
        dual_infeasibility: inf_du,
        mu,
        step_norm: d_norm,
        regularization: regularization_size,
        alpha_dual: alpha_du,
        alpha_primal: alpha_pr,
        line_search_trials: ls_trials.max(0) as usize,
        elapsed_seconds: state.start.elapsed().as_secs_f64(),
    };
    let keep_going = run_user(&mut state.failure, &mut state.callback_time, "iteration", || Ok(callback(&info)));
    keep_going.unwrap_or(false) as Bool
}
