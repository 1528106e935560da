//! The solver behind HSL MA27's calling convention (`ma27id`, `ma27ad`, `ma27bd`, `ma27cd`, as
//! Ipopt 3.11's MA27 interface calls them), so that the Ipopt wrapper can register it with
//! Ipopt's linear-solver loader and Ipopt factorises its KKT systems with it in-process.
//!
//! MA27 keeps its state in arrays its caller owns; so does this adapter, in a small way: `ma27ad`
//! stores the pattern in a session kept here and writes the session's key into the caller's
//! IKEEP, `ma27bd` copies the key into IW (which it receives next to IKEEP), analyses the pattern
//! at its first call (pairing the trailing constraint rows, whose number the wrapper gives before
//! the solve, with variables chosen by the values; again once when Ipopt raises the pivot
//! tolerance) and factorises, and `ma27cd` finds the factors by the key in IW. Each of Ipopt's linear solvers (the restoration
//! phase has its own) thus keeps its own session. The sessions live until [`end_sessions`],
//! which the wrapper calls after every solve; the wrapper's process-wide lock serialises all use.
//!
//! What the adapter reports: INFO(1) = IFLAG (0 success, 3 singular with INFO(2) the rank, -1 bad
//! order, -2 bad entry count, 1 an index out of range, -3 IW too short with INFO(2) the length
//! needed, -99 an internal failure), INFO(15) the number of negative eigenvalues; INFO(5)/INFO(6)
//! of `ma27ad` ask for the least storage (the factors live here, not in A and IW). The pivot
//! tolerance CNTL(1), which Ipopt raises when it asks for more accuracy (ma27_pivtol up to
//! ma27_pivtolmax), is the threshold of the pivot test; the solves refine only once it has been
//! raised (up to 6 steps; before, Ipopt's own refinement of the full system suffices). No panic
//! crosses into C: each entry point catches it and reports an error (a solve that cannot run
//! returns NaN, which Ipopt rejects).
//!
//! Statistics: every factorisation and solve is counted and timed ([`KktStatistics`], reset by
//! [`begin_sessions`]), and a factorisation whose inertia Ipopt cannot accept (singular, or not
//! as many negative eigenvalues as constraints) is counted as redone; the wrapper reads them
//! before it ends the sessions.
//!
//! Capture: with the environment variable `GAITOPT_KKT_CAPTURE` naming a directory, every
//! factorised matrix is also written there (`kkt_NNNN.txt`: "N NZ", then NZ lines of 1-based
//! "row col value"), for benchmarks.

use std::ffi::c_int;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Mutex, PoisonError};
use std::time::Instant;

use serde::{Deserialize, Serialize};

use super::{FactorOptions, NumericLdl, Pairing, SymbolicLdl};

/// Marks an IKEEP/IW that carries a session key.
const MAGIC: c_int = 0x6b6b_7427;
/// IFLAG for a failure inside the adapter.
const INTERNAL_ERROR: c_int = -99;
/// Backward error at which refinement stops.
const REFINE_TOLERANCE: f64 = 1e-12;
/// Refinement steps per solve at the initial pivot tolerance, and once it has been raised.
const REFINE_STEPS: [usize; 2] = [0, 6];

/// One linear solver's state: the pattern, its analysis (made at the first factorisation, when
/// values are known, and again when Ipopt raises the pivot tolerance) and the latest factors.
struct Session {
    n: usize,
    rows: Vec<usize>,
    cols: Vec<usize>,
    symbolic: Option<SymbolicLdl>,
    numeric: Option<NumericLdl>,
    first_pivtol: Option<f64>,
    refine_steps: usize,
}

/// What the solver did for Ipopt during one solve (all its sessions, the restoration phase's
/// included): how often it factorised, how many of those factors Ipopt could not use, and the
/// wall time of the factorisations and of the solves with them.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct KktStatistics {
    /// Factorisations (`ma27bd` calls that factorised).
    pub factorizations: usize,
    /// Those Ipopt had to reject and redo with a larger regularisation: singular, or with a
    /// number of negative eigenvalues other than the number of constraints.
    pub wrong_inertia: usize,
    /// Wall time of the factorisations (the analyses included), s.
    pub factor_seconds: f64,
    /// Solves with the factors (`ma27cd` calls).
    pub solves: usize,
    /// Wall time of the solves (their refinement included), s.
    pub solve_seconds: f64,
}

impl KktStatistics {
    /// Adds another solve's statistics to these.
    pub fn add(&mut self, other: &KktStatistics) {
        self.factorizations += other.factorizations;
        self.wrong_inertia += other.wrong_inertia;
        self.factor_seconds += other.factor_seconds;
        self.solves += other.solves;
        self.solve_seconds += other.solve_seconds;
    }
}

static SESSIONS: Mutex<Vec<Session>> = Mutex::new(Vec::new());
/// The statistics of the current solve, reset by [`begin_sessions`].
static STATISTICS: Mutex<KktStatistics> = Mutex::new(KktStatistics {
    factorizations: 0,
    wrong_inertia: 0,
    factor_seconds: 0.0,
    solves: 0,
    solve_seconds: 0.0,
});
static CAPTURED: AtomicUsize = AtomicUsize::new(0);
/// The NLP's number of constraints during a solve: the trailing rows of every KKT matrix Ipopt
/// hands over, the ones the ordering pairs (the adapter is registered only by a solve, which
/// sets it first).
static CONSTRAINT_ROWS: AtomicUsize = AtomicUsize::new(0);
/// Whether the solve's factorisations use a second thread ([`FactorOptions::parallel`]).
static PARALLEL: AtomicBool = AtomicBool::new(true);

/// Tells the coming sessions how many constraints the NLP has and whether they may factorise on
/// a second thread (the wrapper, before a solve).
pub(crate) fn begin_sessions(constraints: usize, parallel: bool) {
    CONSTRAINT_ROWS.store(constraints, Ordering::SeqCst);
    PARALLEL.store(parallel, Ordering::SeqCst);
    *statistics_mut() = KktStatistics::default();
}

/// The statistics of the sessions since [`begin_sessions`] (the wrapper, before it ends them).
pub(crate) fn statistics() -> KktStatistics {
    *statistics_mut()
}

fn statistics_mut() -> std::sync::MutexGuard<'static, KktStatistics> {
    STATISTICS.lock().unwrap_or_else(PoisonError::into_inner)
}

/// Drops every session (their factors); called by the wrapper after each solve.
pub(crate) fn end_sessions() {
    SESSIONS.lock().unwrap_or_else(PoisonError::into_inner).clear();
    CONSTRAINT_ROWS.store(0, Ordering::SeqCst);
    PARALLEL.store(true, Ordering::SeqCst);
}

fn sessions() -> std::sync::MutexGuard<'static, Vec<Session>> {
    SESSIONS.lock().unwrap_or_else(PoisonError::into_inner)
}

/// MA27ID: default controls (CNTL(1) = 0.1 as in MA27; Ipopt overwrites it).
///
/// # Safety
/// `icntl` must point to 30 and `cntl` to 5 writable values.
pub(crate) unsafe extern "C" fn ma27id(icntl: *mut c_int, cntl: *mut f64) {
    // SAFETY: the caller's arrays have these lengths (MA27's specification).
    unsafe {
        std::slice::from_raw_parts_mut(icntl, 30).fill(0);
        let cntl = std::slice::from_raw_parts_mut(cntl, 5);
        cntl.fill(0.0);
        cntl[0] = 0.1;
    }
}

/// MA27AD: analyses the pattern and leaves the session key in IKEEP.
///
/// # Safety
/// The pointers must be those of MA27's specification: `irn`, `icn` with `*nz` entries, `ikeep`
/// with `3 * *n`, `info` with 20.
#[allow(clippy::too_many_arguments)]
pub(crate) unsafe extern "C" fn ma27ad(
    n: *mut c_int,
    nz: *mut c_int,
    irn: *const c_int,
    icn: *const c_int,
    _iw: *mut c_int,
    _liw: *mut c_int,
    ikeep: *mut c_int,
    _iw1: *mut c_int,
    nsteps: *mut c_int,
    _iflag: *mut c_int,
    _icntl: *mut c_int,
    _cntl: *mut f64,
    info: *mut c_int,
    ops: *mut f64,
) {
    // SAFETY: as documented, the caller passes MA27's arrays.
    let info = unsafe { std::slice::from_raw_parts_mut(info, 20) };
    info.fill(0);
    let result = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: as documented.
        let (n, nz) = unsafe { (*n, *nz) };
        if n < 1 {
            return Err((-1, n));
        }
        if nz < 0 {
            return Err((-2, nz));
        }
        let (n, nz) = (n as usize, nz as usize);
        // SAFETY: irn and icn hold nz entries.
        let (irn, icn) = unsafe { (triplets(irn, nz), triplets(icn, nz)) };
        let (rows, cols) = one_based(n, irn, icn).ok_or((1, 0))?;
        let mut sessions = sessions();
        sessions.push(Session {
            n,
            rows,
            cols,
            symbolic: None,
            numeric: None,
            first_pivtol: None,
            refine_steps: REFINE_STEPS[0],
        });
        Ok(sessions.len() - 1)
    }));
    if let Some(key) = reported(info, result) {
        // SAFETY: IKEEP has 3n >= 3 entries; nsteps and ops are single values.
        unsafe {
            *ikeep = MAGIC;
            *ikeep.add(1) = key as c_int;
            *nsteps = 1;
            *ops = 0.0;
        }
        info[4] = 1; // storage for A beyond the entries: none
        info[5] = 2; // IW: the two words of the key
    }
}

/// MA27BD: factorises the values in `a` (the first NZ entries) for the session in IKEEP.
///
/// # Safety
/// The pointers must be those of MA27's specification, after a successful [`ma27ad`] with the
/// same IKEEP: `a` with `*nz` values, `iw` with `*liw`, `info` with 20.
#[allow(clippy::too_many_arguments)]
pub(crate) unsafe extern "C" fn ma27bd(
    n: *mut c_int,
    nz: *mut c_int,
    irn: *const c_int,
    icn: *const c_int,
    a: *mut f64,
    _la: *mut c_int,
    iw: *mut c_int,
    liw: *mut c_int,
    ikeep: *mut c_int,
    _nsteps: *mut c_int,
    maxfrt: *mut c_int,
    _iw1: *mut c_int,
    _icntl: *mut c_int,
    cntl: *mut f64,
    info: *mut c_int,
) {
    // SAFETY: as documented.
    let info = unsafe { std::slice::from_raw_parts_mut(info, 20) };
    info.fill(0);
    let started = Instant::now();
    let result = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: as documented.
        let (n, nz, liw, pivtol) = unsafe { (*n, *nz, *liw, *cntl) };
        if liw < 2 {
            return Err((-3, 2));
        }
        // SAFETY: IKEEP was written by ma27ad.
        let key = unsafe { session_key(ikeep) }.ok_or((INTERNAL_ERROR, 0))?;
        let mut sessions = sessions();
        let session = sessions.get_mut(key).ok_or((INTERNAL_ERROR, 0))?;
        if n as usize != session.n || nz as usize != session.rows.len() {
            return Err((INTERNAL_ERROR, 0));
        }
        // SAFETY: a holds nz values.
        let values = unsafe { triplets(a, nz as usize) };
        if let Ok(dir) = std::env::var("GAITOPT_KKT_CAPTURE") {
            // SAFETY: irn and icn hold nz entries.
            let (irn, icn) = unsafe { (triplets(irn, nz as usize), triplets(icn, nz as usize)) };
            capture(&dir, n, irn, icn, values);
        }
        let first = *session.first_pivtol.get_or_insert(pivtol);
        let raised = pivtol > first;
        if session.symbolic.is_none() || (raised && session.refine_steps != REFINE_STEPS[1]) {
            let pairing = Pairing::Constraints { values, rows: CONSTRAINT_ROWS.load(Ordering::SeqCst) };
            let symbolic = SymbolicLdl::analyse(session.n, &session.rows, &session.cols, pairing)
                .map_err(|_| (INTERNAL_ERROR, 0))?;
            session.symbolic = Some(symbolic);
        }
        session.refine_steps = REFINE_STEPS[usize::from(raised)];
        let symbolic = session.symbolic.as_ref().ok_or((INTERNAL_ERROR, 0))?;
        let parallel = PARALLEL.load(Ordering::SeqCst);
        let options = FactorOptions { pivot_threshold: pivtol, parallel, ..Default::default() };
        // The previous factors' storage is reused (their values are no longer needed).
        let numeric = symbolic.refactor(values, options, session.numeric.take().unwrap_or_default());
        let outcome = (numeric.is_singular(), numeric.rank(), numeric.inertia().negative);
        session.numeric = Some(numeric);
        // SAFETY: IW has liw >= 2 entries.
        unsafe {
            *iw = MAGIC;
            *iw.add(1) = key as c_int;
            *maxfrt = 1;
        }
        Ok(outcome)
    }));
    if let Some((singular, rank, negative)) = reported(info, result) {
        if singular {
            info[0] = 3;
            info[1] = rank as c_int;
        }
        info[14] = negative as c_int;
        let mut statistics = statistics_mut();
        statistics.factorizations += 1;
        statistics.wrong_inertia += usize::from(singular || negative != CONSTRAINT_ROWS.load(Ordering::SeqCst));
        statistics.factor_seconds += started.elapsed().as_secs_f64();
    }
}

/// The value of an entry point's work, or None with its failure written to INFO(1), INFO(2) (a
/// panic as [`INTERNAL_ERROR`]).
fn reported<T>(info: &mut [c_int], result: std::thread::Result<Result<T, (c_int, c_int)>>) -> Option<T> {
    match result {
        Ok(Ok(value)) => Some(value),
        Ok(Err((flag, detail))) => {
            info[0] = flag;
            info[1] = detail;
            None
        }
        Err(_) => {
            info[0] = INTERNAL_ERROR;
            None
        }
    }
}

/// MA27CD: solves with the factors of the session in IW, overwriting `rhs` with the solution.
///
/// # Safety
/// The pointers must be those of MA27's specification, after a successful [`ma27bd`] with the
/// same IW: `rhs` with `*n` values.
#[allow(clippy::too_many_arguments)]
pub(crate) unsafe extern "C" fn ma27cd(
    n: *mut c_int,
    _a: *mut f64,
    _la: *mut c_int,
    iw: *mut c_int,
    _liw: *mut c_int,
    _w: *mut f64,
    _maxfrt: *mut c_int,
    rhs: *mut f64,
    _iw1: *mut c_int,
    _nsteps: *mut c_int,
    _icntl: *mut c_int,
    _cntl: *mut f64,
) {
    // SAFETY: as documented.
    let n = unsafe { *n }.max(0) as usize;
    // SAFETY: rhs holds n values.
    let rhs = unsafe { std::slice::from_raw_parts_mut(rhs, n) };
    let started = Instant::now();
    let solved = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: IW was written by ma27bd.
        let key = unsafe { session_key(iw) }?;
        let sessions = sessions();
        let session = sessions.get(key)?;
        let numeric = session.numeric.as_ref()?;
        let symbolic = session.symbolic.as_ref()?;
        if symbolic.order() != n {
            return None;
        }
        numeric.solve(symbolic, rhs, session.refine_steps, REFINE_TOLERANCE);
        Some(())
    }));
    if matches!(solved, Ok(Some(()))) {
        let mut statistics = statistics_mut();
        statistics.solves += 1;
        statistics.solve_seconds += started.elapsed().as_secs_f64();
    } else {
        rhs.fill(f64::NAN);
    }
}

/// The session key in a key-carrying array, if it carries one.
///
/// # Safety
/// `array` must point to at least two readable values.
unsafe fn session_key(array: *const c_int) -> Option<usize> {
    // SAFETY: as documented.
    let (magic, key) = unsafe { (*array, *array.add(1)) };
    (magic == MAGIC && key >= 0).then_some(key as usize)
}

/// A caller's array of `len` values as a slice (empty for a null pointer or zero length).
///
/// # Safety
/// A non-null `ptr` must point to `len` readable values.
unsafe fn triplets<'a, T>(ptr: *const T, len: usize) -> &'a [T] {
    if ptr.is_null() || len == 0 {
        &[]
    } else {
        // SAFETY: as documented.
        unsafe { std::slice::from_raw_parts(ptr, len) }
    }
}

/// 0-based indices from MA27's 1-based ones, or None if one lies outside 1..=n.
fn one_based(n: usize, irn: &[c_int], icn: &[c_int]) -> Option<(Vec<usize>, Vec<usize>)> {
    let convert = |v: &[c_int]| {
        v.iter()
            .map(|&i| if i >= 1 && i as usize <= n { Some(i as usize - 1) } else { None })
            .collect::<Option<Vec<_>>>()
    };
    Some((convert(irn)?, convert(icn)?))
}

/// Writes one matrix of the capture (best effort: a benchmark aid, never a failure of the solve).
fn capture(dir: &str, n: c_int, irn: &[c_int], icn: &[c_int], values: &[f64]) {
    use std::fmt::Write as _;
    let index = CAPTURED.fetch_add(1, Ordering::Relaxed);
    let mut text = format!("{n} {}\n", values.len());
    for ((r, c), v) in irn.iter().zip(icn).zip(values) {
        let _ = writeln!(text, "{r} {c} {v:e}");
    }
    let path = PathBuf::from(dir).join(format!("kkt_{index:04}.txt"));
    if let Err(e) = std::fs::write(&path, text) {
        eprintln!("GAITOPT_KKT_CAPTURE: cannot write {}: {e}", path.display());
    }
}
