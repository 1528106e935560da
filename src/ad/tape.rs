//! The compiled tape: a flat list of scalar operations recorded once, then evaluated many times
//! with its exact sparse Jacobian and the exact Hessian of any weighted sum of its outputs.
//!
//! Compilation (in [`Tape::record`]) removes operations no output depends on, lays values out in
//! one array (inputs, parameters, constants, operation results), separates the operations that
//! depend on the inputs ("active") from those that only depend on parameters and constants,
//! classifies each active operation by how it depends on its active operands ([`Class`]), and
//! derives the sparsity patterns and the sweep schedules. The sweeps:
//! - [`Tape::eval`]: one forward pass over the values;
//! - [`Tape::jacobian`]: the local partials (constant ones stored at compilation, the rest from
//!   branch-free rule lists), then reverse passes for groups of [`LANES`] outputs at once, each
//!   restricted to the operations its outputs depend on (outputs grouped by shared dependencies);
//! - [`Tape::hessian`]: forward-over-reverse. A scalar reverse pass gives the first-order adjoints;
//!   then, for each block of [`HESSIAN_LANES`] seed directions, a forward tangent pass and a
//!   reverse second-order pass visit only the operations that can be non-zero in that block.
//!
//! The seed directions come from [`HessianSeeds`] (only a vertex cover of the Hessian graph is
//! seeded, so inputs the function is linear in cost nothing, and seeds share directions where
//! every entry stays recoverable). The vectorised passes run in code compiled for AVX2 and FMA when
//! the processor has them, with a portable fallback.

use std::sync::Arc;

use super::record::{AVar, OpKind, Recording, RecordingGuard, CONST_BIT};
use super::sparsity::{ones, BitRows, HessianSeeds, UNSEEDED};

/// Outputs per reverse Jacobian pass.
const LANES: usize = 4;
/// A block of lanes.
type Block = [f64; LANES];
const ZERO: Block = [0.0; LANES];
/// Directions per Hessian block: wide enough that the independent lanes of one operation hide
/// the latency of the chain of dependent operations.
const HESSIAN_LANES: usize = 12;
/// A block of Hessian directions.
type Directions = [f64; HESSIAN_LANES];
const NO_DIRECTIONS: Directions = [0.0; HESSIAN_LANES];

/// Marks "no active index" (a value that does not depend on the inputs) and unused lanes.
const PASSIVE: u32 = u32::MAX;
/// Active index 0 is a sink: it stands for passive operands in derivative sweeps, its tangent is
/// never read and whatever adjoint it collects is discarded.
const SINK: usize = 0;

/// A recorded function `y = f(x; p)` with exact first and second derivatives with respect to `x`.
/// Immutable once recorded and cheap to clone (shared).
#[derive(Clone)]
pub struct Tape {
    data: Arc<TapeData>,
}

struct TapeData {
    num_inputs: usize,
    num_params: usize,
    consts: Vec<f64>,
    /// Value slot of the first operation result; operation `k` writes slot `first_op_slot + k`.
    first_op_slot: usize,
    kinds: Vec<OpKind>,
    lhs: Vec<u32>,
    rhs: Vec<u32>,
    /// Value slot of each output.
    outputs: Vec<u32>,
    /// The operations that depend on the inputs, in order.
    active: ActiveOps,
    partial_rules: PartialRules,
    /// Active index of each output, or [`PASSIVE`].
    output_active: Vec<u32>,
    jacobian_pattern: Vec<(usize, usize)>,
    /// Start of each output's row in `jacobian_pattern` (one extra entry at the end).
    jacobian_row_start: Vec<usize>,
    /// Reverse Jacobian passes: up to [`LANES`] outputs each, with the steps they need.
    jacobian_groups: Vec<OutputGroup>,
    jacobian_steps: Vec<ReverseStep>,
    hessian_pattern: Vec<(usize, usize)>,
    /// (input, direction) of every seeded input.
    seeds: Vec<(u32, u32)>,
    /// The Hessian sweeps, one block of [`HESSIAN_LANES`] directions at a time.
    hessian_blocks: Vec<HessianBlock>,
    /// Operations of all blocks' forward and reverse passes, and Hessian entries read per block.
    hessian_forward: Vec<TangentStep>,
    hessian_reverse: Vec<SecondOrderStep>,
    hessian_reads: Vec<HessianRead>,
}

/// How an active operation depends on its active operands; decides the work of the sweeps.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Class {
    /// Linear in its one active operand (`x + c`, `c * x`, `-x`, `x / c`, `x + x`).
    Linear1,
    /// Linear in two distinct active operands (`x + y`, `x - y`).
    Linear2,
    /// Non-linear in its one active operand (`sin x`, `c / x`, `x * x`, ...).
    Nonlinear1,
    /// `x * y` of two distinct active operands.
    Product,
    /// `x / y` of two distinct active operands.
    Quotient,
}

impl Class {
    /// No second derivatives.
    fn is_linear(self) -> bool {
        matches!(self, Class::Linear1 | Class::Linear2)
    }

    /// One active operand (in `da`; `db` is the sink).
    fn has_one_operand(self) -> bool {
        matches!(self, Class::Linear1 | Class::Nonlinear1)
    }
}

/// Which operand(s) of the recorded operation the one active operand of a `Linear1` or
/// `Nonlinear1` operation is (for the others: `First`, unused).
#[derive(Clone, Copy, PartialEq, Eq)]
enum ActiveOperand {
    First,
    Second,
    Both,
}

/// The class of an operation `kind(a, b)` and, for the one-operand classes, which operand is
/// the active one; `same` says both operands are the same value.
fn classify(kind: OpKind, a_active: bool, b_active: bool, same: bool) -> (Class, ActiveOperand) {
    let one_operand = |operand| {
        let linear = kind.is_linear()
            || (kind == OpKind::Mul && operand != ActiveOperand::Both)
            || (kind == OpKind::Div && operand == ActiveOperand::First);
        (if linear { Class::Linear1 } else { Class::Nonlinear1 }, operand)
    };
    if kind.is_unary() || !b_active {
        one_operand(ActiveOperand::First)
    } else if !a_active {
        one_operand(ActiveOperand::Second)
    } else if same {
        one_operand(ActiveOperand::Both)
    } else {
        let class = match kind {
            OpKind::Add | OpKind::Sub => Class::Linear2,
            OpKind::Mul => Class::Product,
            _ => Class::Quotient,
        };
        (class, ActiveOperand::First)
    }
}

/// The active operations as flat arrays: the result of operation `j` has active index
/// `1 + num_inputs + j`; `da`/`db` are active indices of the operands (or the sink). For the
/// one-operand classes `da` is the active operand and `db` the sink.
struct ActiveOps {
    kinds: Vec<OpKind>,
    class: Vec<Class>,
    operand: Vec<ActiveOperand>,
    /// Value slots of the operands and the result.
    va: Vec<u32>,
    vb: Vec<u32>,
    vr: Vec<u32>,
    da: Vec<u32>,
    db: Vec<u32>,
}

/// One reverse Jacobian pass: output `outputs[l]` (or [`PASSIVE`]) in lane `l`; its steps end at
/// `steps_end` in `jacobian_steps` (and start where the previous group's end).
struct OutputGroup {
    outputs: [u32; LANES],
    steps_end: usize,
}

/// The schedule of one block of directions: its passes end at these positions of
/// `hessian_forward`, `hessian_reverse` and `hessian_reads` (and start where the previous end).
struct HessianBlock {
    forward_end: usize,
    reverse_end: usize,
    reads_end: usize,
}

/// One operation of a block's forward tangent pass: the active indices its operands' tangents
/// are read from (the sink when an operand's tangent is zero in the block).
#[derive(Clone, Copy)]
struct TangentStep {
    op: u32,
    ta: u32,
    tb: u32,
}

/// One operation of a block's reverse pass: the active indices of its operands (where the
/// second-order adjoint goes) and those its operands' tangents are read from (as above).
#[derive(Clone, Copy)]
struct SecondOrderStep {
    op: u32,
    a: u32,
    b: u32,
    ta: u32,
    tb: u32,
    class: Class,
}

/// A Hessian entry read after a block's sweep: `entry` of the pattern is lane `lane` of the
/// second-order adjoint of active index `row`.
#[derive(Clone, Copy)]
struct HessianRead {
    entry: u32,
    row: u32,
    lane: u32,
}

/// One operation of a reverse pass: its index and the active indices of its operands.
#[derive(Clone, Copy)]
struct ReverseStep {
    op: u32,
    a: u32,
    b: u32,
}

/// The values of one tape at one point (x, p) and, once a derivative needed them, the local
/// partials of its active operations: what a Jacobian and a Hessian at the same point share.
/// Set with [`Tape::set_point`]; a caller that keeps one per use of a tape evaluates values,
/// Jacobian and Hessian at a point with one forward pass.
#[derive(Clone, Default)]
pub struct TapePoint {
    /// The tape whose values these are (its data's address), 0 before the first `set_point`.
    owner: usize,
    values: Vec<f64>,
    pa: Vec<f64>,
    pb: Vec<f64>,
    has_partials: bool,
}

/// Reusable buffers for the sweeps of any tape (one per thread). They grow to the largest tape
/// used and are not reallocated afterwards. The adjoint buffers are all zero between calls
/// (every sweep restores what it touched); tangents are only read where the same block wrote
/// them, so whatever they hold between calls is never seen.
#[derive(Default)]
pub struct Workspace {
    /// The point of the last [`Tape::eval`], [`Tape::jacobian`] or [`Tape::hessian`].
    point: TapePoint,
    adjoint: Vec<f64>,
    adjoint_lanes: Vec<Block>,
    /// Second partials of the active operations, scaled by their adjoints (only those the class of
    /// each operation uses are written: `haa` for one operand, `hab` for a product, all three for
    /// a quotient).
    haa: Vec<f64>,
    hab: Vec<f64>,
    hbb: Vec<f64>,
    tangent: Vec<Directions>,
    adjoint2: Vec<Directions>,
}

fn grow<T: Clone + Default>(v: &mut Vec<T>, n: usize) {
    if v.len() < n {
        v.resize(n, T::default());
    }
}

/// Local partial derivatives `(d r/d a, d r/d b)` of `r = kind(a, b)`.
#[inline(always)]
fn partials(kind: OpKind, a: f64, b: f64, r: f64) -> (f64, f64) {
    match kind {
        OpKind::Add => (1.0, 1.0),
        OpKind::Sub => (1.0, -1.0),
        OpKind::Mul => (b, a),
        OpKind::Div => (1.0 / b, -r / b),
        OpKind::Neg => (-1.0, 0.0),
        OpKind::Sin => (a.cos(), 0.0),
        OpKind::Cos => (-a.sin(), 0.0),
        OpKind::Sqrt => (0.5 / r, 0.0),
    }
}

/// Local second derivatives `(d2r/da2, d2r/da db, d2r/db2)`; `pa` is `d r/d a`.
#[inline(always)]
fn second_partials(kind: OpKind, a: f64, b: f64, r: f64, pa: f64) -> (f64, f64, f64) {
    match kind {
        OpKind::Add | OpKind::Sub | OpKind::Neg => (0.0, 0.0, 0.0),
        OpKind::Mul => (0.0, 1.0, 0.0),
        OpKind::Div => (0.0, -1.0 / (b * b), 2.0 * r / (b * b)),
        OpKind::Sin | OpKind::Cos => (-r, 0.0, 0.0),
        OpKind::Sqrt => (-0.5 * pa / a, 0.0, 0.0),
    }
}

#[inline(always)]
fn apply(kind: OpKind, a: f64, b: f64) -> f64 {
    match kind {
        OpKind::Add => a + b,
        OpKind::Sub => a - b,
        OpKind::Mul => a * b,
        OpKind::Div => a / b,
        OpKind::Neg => -a,
        OpKind::Sin => a.sin(),
        OpKind::Cos => a.cos(),
        OpKind::Sqrt => a.sqrt(),
    }
}

/// The first, second or combined value, as `operand` says.
#[inline(always)]
fn pick(operand: ActiveOperand, first: f64, second: f64, both: f64) -> f64 {
    match operand {
        ActiveOperand::First => first,
        ActiveOperand::Second => second,
        ActiveOperand::Both => both,
    }
}

/// `acc += s * x`, lane by lane, fused when `FMA` (only inside code compiled with FMA).
#[inline(always)]
fn add_scaled<const FMA: bool>(acc: &mut Block, s: f64, x: &Block) {
    for (a, &x) in acc.iter_mut().zip(x) {
        *a = if FMA { s.mul_add(x, *a) } else { *a + s * x };
    }
}

/// `v[i]` without a bounds check, for the sweeps' inner loops.
///
/// # Safety
/// `i < v.len()`. The sweeps only pass indices of their tape's schedules, which
/// [`TapeData::check_indices`] bounds by the tape's sizes once at compilation, into buffers they
/// have just grown to (at least) those sizes.
#[inline(always)]
unsafe fn at<T>(v: &[T], i: usize) -> &T {
    debug_assert!(i < v.len());
    unsafe { v.get_unchecked(i) }
}

/// `&mut v[i]` without a bounds check.
///
/// # Safety
/// As for [`at`].
#[inline(always)]
unsafe fn at_mut<T>(v: &mut [T], i: usize) -> &mut T {
    debug_assert!(i < v.len());
    unsafe { v.get_unchecked_mut(i) }
}

impl Tape {
    /// Records `f` at the point (x0, p0): `x` are the differentiable inputs, `p` parameters
    /// (values given at each evaluation, no derivatives). Panics inside `f` propagate and leave
    /// no recording behind.
    pub fn record<F: FnOnce(&[AVar], &[AVar]) -> Vec<AVar>>(x0: &[f64], p0: &[f64], f: F) -> Tape {
        let guard = RecordingGuard::begin(x0.len(), p0.len());
        let x: Vec<AVar> = x0.iter().enumerate().map(|(i, &v)| guard.input(i, v)).collect();
        let p: Vec<AVar> = p0.iter().enumerate().map(|(j, &v)| guard.param(x0.len(), j, v)).collect();
        let outputs = f(&x, &p);
        let (recording, codes) = guard.finish(&outputs);
        Tape { data: Arc::new(TapeData::compile(recording, &codes)) }
    }

    /// Number of differentiable inputs.
    pub fn num_inputs(&self) -> usize {
        self.data.num_inputs
    }

    /// Number of parameters.
    pub fn num_params(&self) -> usize {
        self.data.num_params
    }

    /// Number of outputs.
    pub fn num_outputs(&self) -> usize {
        self.data.outputs.len()
    }

    /// Number of recorded operations (after folding, merging and dead-code elimination).
    pub fn num_operations(&self) -> usize {
        self.data.kinds.len()
    }

    /// (output, input) pairs that can be non-zero, each once, sorted by (output, input).
    pub fn jacobian_pattern(&self) -> &[(usize, usize)] {
        &self.data.jacobian_pattern
    }

    /// (i, j) with i >= j: entries of the Hessian (w.r.t. x) of w^T f that can be non-zero for
    /// some w, sorted.
    pub fn hessian_pattern(&self) -> &[(usize, usize)] {
        &self.data.hessian_pattern
    }

    /// Number of tangent directions a Hessian sweep carries (after seed compression).
    pub fn num_hessian_directions(&self) -> usize {
        self.data.seeds.iter().map(|&(_, d)| d as usize + 1).max().unwrap_or(0)
    }

    /// Evaluates the outputs at (x, p) into `y`.
    pub fn eval(&self, ws: &mut Workspace, x: &[f64], p: &[f64], y: &mut [f64]) {
        self.set_point(&mut ws.point, x, p);
        self.point_outputs(&ws.point, y);
    }

    /// Outputs into `y` and Jacobian values in `jacobian_pattern` order into `jac`.
    pub fn jacobian(&self, ws: &mut Workspace, x: &[f64], p: &[f64], y: &mut [f64], jac: &mut [f64]) {
        let mut point = std::mem::take(&mut ws.point);
        self.set_point(&mut point, x, p);
        self.point_outputs(&point, y);
        self.point_jacobian(ws, &mut point, jac);
        ws.point = point;
    }

    /// sum_k w_k d^2 f_k / dx dx at (x, p), values in `hessian_pattern` order into `hess`.
    pub fn hessian(&self, ws: &mut Workspace, x: &[f64], p: &[f64], w: &[f64], hess: &mut [f64]) {
        let mut point = std::mem::take(&mut ws.point);
        // A tape without second derivatives needs no values (point_hessian only checks sizes).
        if !self.data.hessian_blocks.is_empty() {
            self.set_point(&mut point, x, p);
        }
        self.point_hessian(ws, &mut point, w, hess);
        ws.point = point;
    }

    /// Moves `point` to (x, p) of this tape: one forward pass over the values.
    pub fn set_point(&self, point: &mut TapePoint, x: &[f64], p: &[f64]) {
        self.data.forward_values(&mut point.values, x, p);
        point.owner = self.owner();
        point.has_partials = false;
    }

    /// The outputs at `point` (set by [`Tape::set_point`] of this tape) into `y`.
    pub fn point_outputs(&self, point: &TapePoint, y: &mut [f64]) {
        self.check_point(point);
        self.data.copy_outputs(&point.values, y);
    }

    /// Jacobian values at `point` in `jacobian_pattern` order into `jac`.
    pub fn point_jacobian(&self, ws: &mut Workspace, point: &mut TapePoint, jac: &mut [f64]) {
        let d = &*self.data;
        assert_eq!(jac.len(), d.jacobian_pattern.len(), "gaitopt::ad: jacobian buffer length");
        self.check_point(point);
        d.ensure_partials(point);
        jacobian_dispatch(d, ws, point, jac);
    }

    /// sum_k w_k d^2 f_k / dx dx at `point`, values in `hessian_pattern` order into `hess`.
    pub fn point_hessian(&self, ws: &mut Workspace, point: &mut TapePoint, w: &[f64], hess: &mut [f64]) {
        let d = &*self.data;
        assert_eq!(w.len(), d.outputs.len(), "gaitopt::ad: one weight per output");
        assert_eq!(hess.len(), d.hessian_pattern.len(), "gaitopt::ad: hessian buffer length");
        if d.hessian_blocks.is_empty() {
            return;
        }
        self.check_point(point);
        d.ensure_partials(point);
        second_order_dispatch(d, ws, point, w, hess);
    }

    /// The identity a [`TapePoint`] of this tape carries.
    fn owner(&self) -> usize {
        Arc::as_ptr(&self.data) as usize
    }

    /// Panics unless `point` was set by this tape (the sweeps rely on its buffer sizes).
    fn check_point(&self, point: &TapePoint) {
        assert!(point.owner == self.owner(), "gaitopt::ad: a tape point used with another tape or before set_point");
        assert!(point.values.len() >= self.data.first_op_slot + self.data.kinds.len());
    }
}

/// Whether the processor has AVX2 and FMA (then the sweeps run in code compiled for them).
fn has_avx2_fma() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// Runs [`jacobian_sweeps`], in AVX2 and FMA code when the processor has them.
fn jacobian_dispatch(d: &TapeData, ws: &mut Workspace, point: &TapePoint, jac: &mut [f64]) {
    #[cfg(target_arch = "x86_64")]
    if has_avx2_fma() {
        // SAFETY: the processor supports AVX2 and FMA (checked just above).
        return unsafe { jacobian_sweeps_avx2(d, ws, point, jac) };
    }
    jacobian_sweeps::<false>(d, ws, point, jac);
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn jacobian_sweeps_avx2(d: &TapeData, ws: &mut Workspace, point: &TapePoint, jac: &mut [f64]) {
    jacobian_sweeps::<true>(d, ws, point, jac);
}

/// The reverse passes of a Jacobian call (values and partials must be current).
#[inline(always)]
fn jacobian_sweeps<const FMA: bool>(d: &TapeData, ws: &mut Workspace, point: &TapePoint, jac: &mut [f64]) {
    let (n_active, n_ops) = (d.num_active(), d.active.kinds.len());
    grow(&mut ws.adjoint_lanes, n_active);
    let (pa, pb, adj) = (&point.pa[..n_ops], &point.pb[..n_ops], &mut ws.adjoint_lanes[..n_active]);
    let base = 1 + d.num_inputs;
    let mut start = 0;
    for group in &d.jacobian_groups {
        for (lane, &k) in group.outputs.iter().enumerate() {
            if k != PASSIVE {
                adj[d.output_active[k as usize] as usize][lane] += 1.0;
            }
        }
        for step in &d.jacobian_steps[start..group.steps_end] {
            let j = step.op as usize;
            // SAFETY: steps name operations below `n_ops` and active indices below `n_active`
            // (check_indices), the lengths of `pa`, `pb` and `adj`.
            unsafe {
                let g = std::mem::replace(at_mut(adj, base + j), ZERO);
                add_scaled::<FMA>(at_mut(adj, step.a as usize), *at(pa, j), &g);
                add_scaled::<FMA>(at_mut(adj, step.b as usize), *at(pb, j), &g);
            }
        }
        start = group.steps_end;
        for (lane, &k) in group.outputs.iter().enumerate() {
            if k != PASSIVE {
                let row = d.jacobian_row_start[k as usize]..d.jacobian_row_start[k as usize + 1];
                for (entry, &(_, input)) in jac[row.clone()].iter_mut().zip(&d.jacobian_pattern[row]) {
                    *entry = adj[1 + input][lane];
                }
            }
        }
        adj[..base].fill(ZERO);
    }
}

/// Runs [`second_order_sweeps`], in AVX2 and FMA code when the processor has them.
fn second_order_dispatch(d: &TapeData, ws: &mut Workspace, point: &TapePoint, w: &[f64], hess: &mut [f64]) {
    #[cfg(target_arch = "x86_64")]
    if has_avx2_fma() {
        // SAFETY: the processor supports AVX2 and FMA (checked just above).
        return unsafe { second_order_sweeps_avx2(d, ws, point, w, hess) };
    }
    second_order_sweeps::<false>(d, ws, point, w, hess);
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn second_order_sweeps_avx2(d: &TapeData, ws: &mut Workspace, point: &TapePoint, w: &[f64], hess: &mut [f64]) {
    second_order_sweeps::<true>(d, ws, point, w, hess);
}

/// `c * x`, lane by lane.
#[inline(always)]
fn scaled(c: f64, x: &Directions) -> Directions {
    std::array::from_fn(|l| c * x[l])
}

/// `acc += c * x`, lane by lane, fused when `FMA` (only inside code compiled with FMA).
#[inline(always)]
fn add_scaled_to<const FMA: bool>(acc: &mut Directions, c: f64, x: &Directions) {
    for (a, &x) in acc.iter_mut().zip(x) {
        *a = if FMA { c.mul_add(x, *a) } else { *a + c * x };
    }
}

/// `acc += x`, lane by lane.
#[inline(always)]
fn add_to(acc: &mut Directions, x: &Directions) {
    for (a, &x) in acc.iter_mut().zip(x) {
        *a += x;
    }
}

/// The sweeps of a Hessian call after values and partials: a scalar reverse pass for the
/// first-order adjoints (and the scaled second partials), then, block by block, forward tangents
/// and reverse second-order adjoints over the operations that block needs. Every operation is
/// handled by the same branch-free formula (unused coefficients are zero, an unused operand is
/// the sink), which keeps the inner loops free of unpredictable branches.
#[inline(always)]
fn second_order_sweeps<const FMA: bool>(
    d: &TapeData,
    ws: &mut Workspace,
    point: &TapePoint,
    w: &[f64],
    hess: &mut [f64],
) {
    let n_active = d.num_active();
    let n_ops = d.active.kinds.len();
    let base = 1 + d.num_inputs;
    let act = &d.active;
    grow(&mut ws.adjoint, n_active);
    grow(&mut ws.tangent, n_active);
    grow(&mut ws.adjoint2, n_active);
    for h in [&mut ws.haa, &mut ws.hab, &mut ws.hbb] {
        grow(h, n_ops);
    }
    let (pa, pb) = (&point.pa[..n_ops], &point.pb[..n_ops]);
    let vals = &point.values[..d.first_op_slot + d.kinds.len()];
    let (haa, hab, hbb) = (&mut ws.haa[..n_ops], &mut ws.hab[..n_ops], &mut ws.hbb[..n_ops]);

    let u = &mut ws.adjoint[..n_active];
    for (&out, &weight) in d.output_active.iter().zip(w) {
        if out != PASSIVE {
            u[out as usize] += weight;
        }
    }
    for j in (0..n_ops).rev() {
        // SAFETY: `j < n_ops`, the length of the per-operation arrays; operands are active
        // indices below `n_active` and value slots below the number of slots (check_indices),
        // the lengths of `u` and `vals`.
        unsafe {
            let ur = std::mem::replace(at_mut(u, base + j), 0.0);
            *at_mut(u, *at(&act.da, j) as usize) += *at(pa, j) * ur;
            *at_mut(u, *at(&act.db, j) as usize) += *at(pb, j) * ur;
            // The scaled second partials, only those the second-order pass reads for the class.
            let second = || {
                let (va, vb, vr) = (
                    *at(vals, *at(&act.va, j) as usize),
                    *at(vals, *at(&act.vb, j) as usize),
                    *at(vals, *at(&act.vr, j) as usize),
                );
                second_partials(*at(&act.kinds, j), va, vb, vr, *at(pa, j))
            };
            match *at(&act.class, j) {
                Class::Linear1 | Class::Linear2 => {}
                Class::Nonlinear1 => {
                    let (a2, ab, b2) = second();
                    *at_mut(haa, j) = ur * pick(*at(&act.operand, j), a2, b2, a2 + 2.0 * ab + b2);
                }
                // d2(a b)/da db = 1.
                Class::Product => *at_mut(hab, j) = ur,
                Class::Quotient => {
                    let (a2, ab, b2) = second();
                    (*at_mut(haa, j), *at_mut(hab, j), *at_mut(hbb, j)) = (ur * a2, ur * ab, ur * b2);
                }
            }
        }
    }
    u[..base].fill(0.0);

    let (tan, w2) = (&mut ws.tangent[..n_active], &mut ws.adjoint2[..n_active]);
    let (haa, hab, hbb) = (&*haa, &*hab, &*hbb);
    let (mut forward_start, mut reverse_start, mut reads_start) = (0, 0, 0);
    tan[SINK] = NO_DIRECTIONS;
    let mut seeds = d.seeds.iter().peekable();
    for (block, schedule) in d.hessian_blocks.iter().enumerate() {
        while let Some(&&(input, dir)) = seeds.peek() {
            if dir as usize / HESSIAN_LANES != block {
                break;
            }
            let row = &mut tan[1 + input as usize];
            *row = NO_DIRECTIONS;
            row[dir as usize % HESSIAN_LANES] = 1.0;
            seeds.next();
        }
        // SAFETY (both passes): steps name operations below `n_ops` and active indices below
        // `n_active` (check_indices), the lengths of the per-operation arrays, `tan` and `w2`.
        for step in &d.hessian_forward[forward_start..schedule.forward_end] {
            let j = step.op as usize;
            unsafe {
                let (ta, tb) = (at(tan, step.ta as usize), at(tan, step.tb as usize));
                let mut t = scaled(*at(pa, j), ta);
                add_scaled_to::<FMA>(&mut t, *at(pb, j), tb);
                *at_mut(tan, base + j) = t;
            }
        }
        for step in &d.hessian_reverse[reverse_start..schedule.reverse_end] {
            let j = step.op as usize;
            let (a, b) = (step.a as usize, step.b as usize);
            unsafe {
                let (p, q) = (*at(pa, j), *at(pb, j));
                let s = std::mem::replace(at_mut(w2, base + j), NO_DIRECTIONS);
                match step.class {
                    Class::Linear1 => add_scaled_to::<FMA>(at_mut(w2, a), p, &s),
                    Class::Linear2 => {
                        add_scaled_to::<FMA>(at_mut(w2, a), p, &s);
                        add_scaled_to::<FMA>(at_mut(w2, b), q, &s);
                    }
                    Class::Nonlinear1 => {
                        let mut da = scaled(p, &s);
                        add_scaled_to::<FMA>(&mut da, *at(haa, j), at(tan, step.ta as usize));
                        add_to(at_mut(w2, a), &da);
                    }
                    Class::Product => {
                        let (mut da, mut db) = (scaled(p, &s), scaled(q, &s));
                        add_scaled_to::<FMA>(&mut da, *at(hab, j), at(tan, step.tb as usize));
                        add_scaled_to::<FMA>(&mut db, *at(hab, j), at(tan, step.ta as usize));
                        add_to(at_mut(w2, a), &da);
                        add_to(at_mut(w2, b), &db);
                    }
                    Class::Quotient => {
                        let (ta, tb) = (at(tan, step.ta as usize), at(tan, step.tb as usize));
                        let (mut da, mut db) = (scaled(p, &s), scaled(q, &s));
                        add_scaled_to::<FMA>(&mut da, *at(haa, j), ta);
                        add_scaled_to::<FMA>(&mut da, *at(hab, j), tb);
                        add_scaled_to::<FMA>(&mut db, *at(hab, j), ta);
                        add_scaled_to::<FMA>(&mut db, *at(hbb, j), tb);
                        add_to(at_mut(w2, a), &da);
                        add_to(at_mut(w2, b), &db);
                    }
                }
            }
        }
        for read in &d.hessian_reads[reads_start..schedule.reads_end] {
            hess[read.entry as usize] = w2[read.row as usize][read.lane as usize];
        }
        // Restore the all-zero second-order adjoints for the next block.
        w2[..base].fill(NO_DIRECTIONS);
        (forward_start, reverse_start, reads_start) = (schedule.forward_end, schedule.reverse_end, schedule.reads_end);
    }
}

impl TapeData {
    fn num_active(&self) -> usize {
        1 + self.num_inputs + self.active.kinds.len()
    }

    fn compile(rec: Recording, output_codes: &[u32]) -> TapeData {
        let (nx, np) = (rec.num_inputs, rec.num_params);
        let n_nodes = nx + np;
        let op_of = |code: u32| -> Option<usize> {
            (code & CONST_BIT == 0 && code as usize >= n_nodes).then(|| code as usize - n_nodes)
        };
        // Dead-code elimination.
        let mut needed = vec![false; rec.ops.len()];
        for &code in output_codes {
            if let Some(k) = op_of(code) {
                needed[k] = true;
            }
        }
        for k in (0..rec.ops.len()).rev() {
            if needed[k] {
                for code in [rec.ops[k].a, rec.ops[k].b] {
                    if let Some(o) = op_of(code) {
                        needed[o] = true;
                    }
                }
            }
        }
        let order: Vec<usize> = (0..rec.ops.len()).filter(|&k| needed[k]).collect();
        // Constants that are still used, compacted.
        let mut const_slot = vec![u32::MAX; rec.consts.len()];
        let mut consts = Vec::new();
        let mut use_const = |code: u32| {
            if code & CONST_BIT != 0 {
                let c = (code & !CONST_BIT) as usize;
                if const_slot[c] == u32::MAX {
                    const_slot[c] = consts.len() as u32;
                    consts.push(rec.consts[c]);
                }
            }
        };
        for &k in &order {
            use_const(rec.ops[k].a);
            use_const(rec.ops[k].b);
        }
        output_codes.iter().for_each(|&c| use_const(c));
        let first_op_slot = n_nodes + consts.len();
        let mut op_slot = vec![u32::MAX; rec.ops.len()];
        for (position, &k) in order.iter().enumerate() {
            op_slot[k] = (first_op_slot + position) as u32;
        }
        let slot_of = |code: u32| -> u32 {
            if code & CONST_BIT != 0 {
                (n_nodes as u32) + const_slot[(code & !CONST_BIT) as usize]
            } else {
                op_of(code).map_or(code, |k| op_slot[k])
            }
        };
        let kinds: Vec<OpKind> = order.iter().map(|&k| rec.ops[k].kind).collect();
        let lhs: Vec<u32> = order.iter().map(|&k| slot_of(rec.ops[k].a)).collect();
        let rhs: Vec<u32> = order.iter().map(|&k| slot_of(rec.ops[k].b)).collect();
        let outputs: Vec<u32> = output_codes.iter().map(|&c| slot_of(c)).collect();

        // Activity: active index of every value slot.
        let n_slots = first_op_slot + kinds.len();
        let mut active_index = vec![PASSIVE; n_slots];
        for (i, a) in active_index.iter_mut().enumerate().take(nx) {
            *a = 1 + i as u32;
        }
        let mut active = ActiveOps {
            kinds: Vec::new(),
            class: Vec::new(),
            operand: Vec::new(),
            va: Vec::new(),
            vb: Vec::new(),
            vr: Vec::new(),
            da: Vec::new(),
            db: Vec::new(),
        };
        for k in 0..kinds.len() {
            let (a, b) = (active_index[lhs[k] as usize], active_index[rhs[k] as usize]);
            if a == PASSIVE && b == PASSIVE {
                continue;
            }
            let (class, operand) = classify(kinds[k], a != PASSIVE, b != PASSIVE, a == b);
            let (da, db) = match (class.has_one_operand(), operand) {
                (true, ActiveOperand::Second) => (b, SINK as u32),
                (true, _) => (a, SINK as u32),
                (false, _) => (a, b),
            };
            active.kinds.push(kinds[k]);
            active.class.push(class);
            active.operand.push(operand);
            active.va.push(lhs[k]);
            active.vb.push(rhs[k]);
            active.vr.push((first_op_slot + k) as u32);
            active.da.push(da);
            active.db.push(db);
            active_index[first_op_slot + k] = (nx + active.kinds.len()) as u32;
        }
        let output_active: Vec<u32> = outputs.iter().map(|&s| active_index[s as usize]).collect();
        let n_ops = active.kinds.len();
        let n_active = 1 + nx + n_ops;

        // Input dependencies of every active value, and the Hessian interaction pattern.
        let mut deps = BitRows::new(n_active, nx);
        let mut interact = BitRows::new(nx, nx);
        for i in 0..nx {
            deps.set(1 + i, i);
        }
        for j in 0..n_ops {
            let r = 1 + nx + j;
            let (a, b) = (active.da[j] as usize, active.db[j] as usize);
            deps.or_own_row(r, a);
            deps.or_own_row(r, b);
            let pairs: &[(usize, usize)] = match active.class[j] {
                Class::Linear1 | Class::Linear2 => &[],
                Class::Nonlinear1 => &[(a, a)],
                Class::Product => &[(a, b)],
                Class::Quotient => &[(a, b), (b, b)],
            };
            for &(s, t) in pairs {
                for i in ones(deps.row(s)).collect::<Vec<_>>() {
                    interact.or_row(i, deps.row(t));
                }
                for i in ones(deps.row(t)).collect::<Vec<_>>() {
                    interact.or_row(i, deps.row(s));
                }
            }
        }
        let mut jacobian_pattern = Vec::new();
        let mut jacobian_row_start = vec![0];
        for (k, &out) in output_active.iter().enumerate() {
            if out != PASSIVE {
                jacobian_pattern.extend(ones(deps.row(out as usize)).map(|i| (k, i)));
            }
            jacobian_row_start.push(jacobian_pattern.len());
        }
        let (jacobian_groups, jacobian_steps) = jacobian_schedule(&active, &output_active, nx);

        // Hessian pattern (lower triangle), seeds and where each entry is read from.
        let hessian_pattern: Vec<(usize, usize)> =
            (0..nx).flat_map(|i| ones(interact.row(i)).take_while(move |&j| j <= i).map(move |j| (i, j))).collect();
        let hessian_seeds = HessianSeeds::new(&interact, nx);
        let (direction, num_directions) = (&hessian_seeds.direction, hessian_seeds.num_directions);
        let mut seeds: Vec<(u32, u32)> =
            (0..nx).filter(|&i| direction[i] != UNSEEDED).map(|i| (i as u32, direction[i])).collect();
        seeds.sort_by_key(|&(_, dir)| dir);
        let mut hessian_reads: Vec<HessianRead> = hessian_pattern
            .iter()
            .enumerate()
            .map(|(entry, &(i, j))| {
                let (row, column) =
                    hessian_seeds.source(&interact, i, j).expect("every Hessian entry has a seeded column");
                HessianRead { entry: entry as u32, row: 1 + row as u32, lane: direction[column] }
            })
            .collect();
        hessian_reads.sort_by_key(|r| r.lane);
        let (hessian_blocks, hessian_forward, hessian_reverse) =
            hessian_schedule(&active, &seeds, nx, num_directions.div_ceil(HESSIAN_LANES));
        let mut reads_end = 0;
        let hessian_blocks: Vec<HessianBlock> = hessian_blocks
            .into_iter()
            .enumerate()
            .map(|(block, (forward_end, reverse_end))| {
                while reads_end < hessian_reads.len() && hessian_reads[reads_end].lane as usize / HESSIAN_LANES == block
                {
                    hessian_reads[reads_end].lane %= HESSIAN_LANES as u32;
                    reads_end += 1;
                }
                HessianBlock { forward_end, reverse_end, reads_end }
            })
            .collect();

        let data = TapeData {
            num_inputs: nx,
            num_params: np,
            partial_rules: PartialRules::new(&active),
            consts,
            first_op_slot,
            kinds,
            lhs,
            rhs,
            outputs,
            active,
            output_active,
            jacobian_pattern,
            jacobian_row_start,
            jacobian_groups,
            jacobian_steps,
            hessian_pattern,
            seeds,
            hessian_blocks,
            hessian_forward,
            hessian_reverse,
            hessian_reads,
        };
        data.check_indices();
        data
    }

    /// Asserts the bounds the sweeps' unchecked accesses rely on: every operation index is
    /// below the number of active operations, every active index below the number of active
    /// values, every value slot below the number of slots (and an operation's operands below
    /// its own slot).
    fn check_indices(&self) {
        let (n_ops, n_active) = (self.active.kinds.len(), self.num_active());
        let n_slots = self.first_op_slot + self.kinds.len();
        let op = |j: u32| assert!((j as usize) < n_ops, "gaitopt::ad: operation index out of range");
        let active = |i: u32| assert!((i as usize) < n_active, "gaitopt::ad: active index out of range");
        let slot = |i: u32| assert!((i as usize) < n_slots, "gaitopt::ad: value slot out of range");
        assert!(self.kinds.len() == self.lhs.len() && self.lhs.len() == self.rhs.len());
        for (k, (&a, &b)) in self.lhs.iter().zip(&self.rhs).enumerate() {
            assert!(((a.max(b)) as usize) < self.first_op_slot + k, "gaitopt::ad: operand after its operation");
        }
        let act = &self.active;
        for len in [act.class.len(), act.operand.len(), act.va.len(), act.vb.len(), act.vr.len(), act.da.len()] {
            assert_eq!(len, n_ops);
        }
        assert_eq!(act.db.len(), n_ops);
        act.va.iter().chain(&act.vb).chain(&act.vr).for_each(|&i| slot(i));
        act.da.iter().chain(&act.db).for_each(|&i| active(i));
        let rules = &self.partial_rules;
        assert!(rules.constant_pa.len() == n_ops && rules.constant_pb.len() == n_ops);
        for &(j, v) in &rules.by_value {
            op(j);
            slot(v);
        }
        for &(j, a, b) in &rules.products {
            op(j);
            slot(a);
            slot(b);
        }
        rules.general.iter().for_each(|&j| op(j));
        for s in &self.jacobian_steps {
            op(s.op);
            [s.a, s.b].into_iter().for_each(active);
        }
        for s in &self.hessian_forward {
            op(s.op);
            [s.ta, s.tb].into_iter().for_each(active);
        }
        for s in &self.hessian_reverse {
            op(s.op);
            [s.a, s.b, s.ta, s.tb].into_iter().for_each(active);
        }
    }

    fn forward_values(&self, values: &mut Vec<f64>, x: &[f64], p: &[f64]) {
        assert_eq!(x.len(), self.num_inputs, "gaitopt::ad: number of inputs");
        assert_eq!(p.len(), self.num_params, "gaitopt::ad: number of parameters");
        let first = self.first_op_slot;
        grow(values, first + self.kinds.len());
        let (nx, np) = (self.num_inputs, self.num_params);
        values[..nx].copy_from_slice(x);
        values[nx..nx + np].copy_from_slice(p);
        values[nx + np..first].copy_from_slice(&self.consts);
        let values = &mut values[..first + self.kinds.len()];
        for (k, ((&kind, &a), &b)) in self.kinds.iter().zip(&self.lhs).zip(&self.rhs).enumerate() {
            // SAFETY: operands are value slots below the operation's own, `first + k`, which is
            // in bounds (check_indices).
            unsafe { *at_mut(values, first + k) = apply(kind, *at(values, a as usize), *at(values, b as usize)) };
        }
    }

    fn copy_outputs(&self, values: &[f64], y: &mut [f64]) {
        assert_eq!(y.len(), self.outputs.len(), "gaitopt::ad: number of outputs");
        for (y, &s) in y.iter_mut().zip(&self.outputs) {
            *y = values[s as usize];
        }
    }

    /// Local partials of every active operation at `point` (set by this tape) into its `pa`,
    /// `pb`, unless they are there already.
    fn ensure_partials(&self, point: &mut TapePoint) {
        if point.has_partials {
            return;
        }
        point.has_partials = true;
        let n = self.active.kinds.len();
        grow(&mut point.pa, n);
        grow(&mut point.pb, n);
        let rules = &self.partial_rules;
        let (pa, pb) = (&mut point.pa[..n], &mut point.pb[..n]);
        let v = &point.values[..self.first_op_slot + self.kinds.len()];
        pa.copy_from_slice(&rules.constant_pa);
        pb.copy_from_slice(&rules.constant_pb);
        // SAFETY (all three loops): operations are below `n` and value slots below the
        // number of slots, the lengths of `pa`, `pb` and `v` (check_indices).
        for &(j, slot) in &rules.by_value {
            unsafe { *at_mut(pa, j as usize) = *at(v, slot as usize) };
        }
        for &(j, sa, sb) in &rules.products {
            unsafe {
                *at_mut(pa, j as usize) = *at(v, sb as usize);
                *at_mut(pb, j as usize) = *at(v, sa as usize);
            }
        }
        let act = &self.active;
        for &j in &rules.general {
            let j = j as usize;
            unsafe {
                let (a, b, r) = (
                    *at(v, *at(&act.va, j) as usize),
                    *at(v, *at(&act.vb, j) as usize),
                    *at(v, *at(&act.vr, j) as usize),
                );
                let (p, q) = partials(*at(&act.kinds, j), a, b, r);
                (*at_mut(pa, j), *at_mut(pb, j)) = if at(&act.class, j).has_one_operand() {
                    (pick(*at(&act.operand, j), p, q, p + q), 0.0)
                } else {
                    (p, q)
                };
            }
        }
    }
}

/// How the local partials of the active operations are found at each call, sorted by the kind
/// of work (so each loop is branch-free).
struct PartialRules {
    /// Partials of the operations linear with constant coefficients (zero for the others).
    constant_pa: Vec<f64>,
    constant_pb: Vec<f64>,
    /// `(j, slot)`: `pa[j]` is the value in `slot` (a product with one passive factor).
    by_value: Vec<(u32, u32)>,
    /// `(j, slot a, slot b)`: `pa[j]` is the value of b, `pb[j]` that of a (a product).
    products: Vec<(u32, u32, u32)>,
    /// Operations that need the general formula.
    general: Vec<u32>,
}

impl PartialRules {
    fn new(active: &ActiveOps) -> PartialRules {
        let n = active.kinds.len();
        let mut rules = PartialRules {
            constant_pa: vec![0.0; n],
            constant_pb: vec![0.0; n],
            by_value: Vec::new(),
            products: Vec::new(),
            general: Vec::new(),
        };
        for j in 0..n {
            let (kind, class, operand) = (active.kinds[j], active.class[j], active.operand[j]);
            let ju = j as u32;
            match (kind, class, operand) {
                (OpKind::Add | OpKind::Sub | OpKind::Neg, _, _) => {
                    let (p, q) = partials(kind, 0.0, 0.0, 0.0);
                    (rules.constant_pa[j], rules.constant_pb[j]) =
                        if class.has_one_operand() { (pick(operand, p, q, p + q), 0.0) } else { (p, q) };
                }
                (OpKind::Mul, Class::Linear1, ActiveOperand::First) => rules.by_value.push((ju, active.vb[j])),
                (OpKind::Mul, Class::Linear1, _) => rules.by_value.push((ju, active.va[j])),
                (OpKind::Mul, Class::Product, _) => rules.products.push((ju, active.va[j], active.vb[j])),
                _ => rules.general.push(ju),
            }
        }
        rules
    }
}

/// Groups the outputs into reverse passes of up to [`LANES`] outputs that share most of their
/// operations, and lists each pass's operations (the union of its outputs' dependencies, in
/// reverse order).
fn jacobian_schedule(active: &ActiveOps, output_active: &[u32], nx: usize) -> (Vec<OutputGroup>, Vec<ReverseStep>) {
    let n_ops = active.kinds.len();
    let base = 1 + nx;
    // The operations each output depends on.
    let mut cones = BitRows::new(output_active.len(), n_ops);
    let mut reached = vec![false; base + n_ops];
    for (k, &out) in output_active.iter().enumerate() {
        if out == PASSIVE {
            continue;
        }
        reached[out as usize] = true;
        for j in (0..n_ops).rev() {
            if reached[base + j] {
                cones.set(k, j);
                reached[active.da[j] as usize] = true;
                reached[active.db[j] as usize] = true;
            }
        }
        reached.fill(false);
    }
    let size = |row: &[u64]| row.iter().map(|w| w.count_ones()).sum::<u32>();
    let mut remaining: Vec<usize> = (0..output_active.len()).filter(|&k| output_active[k] != PASSIVE).collect();
    remaining.sort_by_key(|&k| std::cmp::Reverse(size(cones.row(k))));
    let (mut groups, mut steps) = (Vec::new(), Vec::new());
    while !remaining.is_empty() {
        let first = remaining.remove(0);
        let mut union = cones.row(first).to_vec();
        let mut outputs = [PASSIVE; LANES];
        outputs[0] = first as u32;
        for lane in outputs.iter_mut().skip(1) {
            let added = |k: usize| -> u32 { cones.row(k).iter().zip(&union).map(|(c, u)| (c & !u).count_ones()).sum() };
            let Some(pos) = (0..remaining.len()).min_by_key(|&p| added(remaining[p])) else { break };
            let k = remaining.remove(pos);
            for (u, c) in union.iter_mut().zip(cones.row(k)) {
                *u |= c;
            }
            *lane = k as u32;
        }
        let ops: Vec<usize> = ones(&union).collect();
        steps.extend(ops.iter().rev().map(|&j| ReverseStep { op: j as u32, a: active.da[j], b: active.db[j] }));
        groups.push(OutputGroup { outputs, steps_end: steps.len() });
    }
    (groups, steps)
}

/// Which operations each block of directions needs: forward, those whose tangent can be
/// non-zero in the block; reverse, those whose step can write a non-zero there (the blocks of
/// its result's second-order adjoint, plus, for a non-linear operation, those of its operands'
/// tangents). Returns the end of each block's lists, and the lists (reverse ones descending).
fn hessian_schedule(
    active: &ActiveOps,
    seeds: &[(u32, u32)],
    nx: usize,
    num_blocks: usize,
) -> (Vec<(usize, usize)>, Vec<TangentStep>, Vec<SecondOrderStep>) {
    let n_ops = active.kinds.len();
    let base = 1 + nx;
    let mut tangent = BitRows::new(base + n_ops, num_blocks);
    for &(input, dir) in seeds {
        tangent.set(1 + input as usize, dir as usize / HESSIAN_LANES);
    }
    for j in 0..n_ops {
        tangent.or_own_row(base + j, active.da[j] as usize);
        tangent.or_own_row(base + j, active.db[j] as usize);
    }
    let mut adjoint = BitRows::new(base + n_ops, num_blocks);
    let mut touched = BitRows::new(n_ops, num_blocks);
    for j in (0..n_ops).rev() {
        let (a, b) = (active.da[j] as usize, active.db[j] as usize);
        let mut row = adjoint.row(base + j).to_vec();
        if !active.class[j].is_linear() {
            for (t, (x, y)) in row.iter_mut().zip(tangent.row(a).iter().zip(tangent.row(b))) {
                *t |= x | y;
            }
        }
        touched.or_row(j, &row);
        adjoint.or_row(a, &row);
        adjoint.or_row(b, &row);
    }
    let (mut ends, mut forward, mut reverse) = (Vec::new(), Vec::new(), Vec::new());
    for block in 0..num_blocks {
        let source = |i: u32| if tangent.get(i as usize, block) { i } else { SINK as u32 };
        forward.extend((0..n_ops).filter(|&j| tangent.get(base + j, block)).map(|j| TangentStep {
            op: j as u32,
            ta: source(active.da[j]),
            tb: source(active.db[j]),
        }));
        reverse.extend((0..n_ops).rev().filter(|&j| touched.get(j, block)).map(|j| SecondOrderStep {
            op: j as u32,
            a: active.da[j],
            b: active.db[j],
            ta: source(active.da[j]),
            tb: source(active.db[j]),
            class: active.class[j],
        }));
        ends.push((forward.len(), reverse.len()));
    }
    (ends, forward, reverse)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ad::Scalar;

    /// A function with every class of operation.
    fn mixed<T: Scalar>(x: &[T]) -> Vec<T> {
        let (a, b, c) = (x[0], x[1], x[2]);
        vec![
            a * b + (c * c).sin() - a / (b * b + 2.0),
            (a * 3.0 + b).cos() * c.sqrt() + T::constant(2.0) / c,
            a * b * c,
        ]
    }

    #[test]
    fn portable_and_simd_hessian_sweeps_agree() {
        let tape = Tape::record(&[0.3, -0.4, 1.2], &[], |x, _| mixed(x));
        let (x, w) = ([0.7, 0.2, 1.9], [0.5, -1.5, 2.0]);
        let mut ws = Workspace::default();
        let n = tape.hessian_pattern().len();
        let (mut dispatched, mut portable) = (vec![0.0; n], vec![0.0; n]);
        tape.hessian(&mut ws, &x, &[], &w, &mut dispatched);
        let mut point = TapePoint::default();
        tape.set_point(&mut point, &x, &[]);
        tape.data.ensure_partials(&mut point);
        second_order_sweeps::<false>(&tape.data, &mut ws, &point, &w, &mut portable);
        for (a, b) in dispatched.iter().zip(&portable) {
            assert!((a - b).abs() <= 1e-14 * (1.0 + b.abs()), "{a} vs {b}");
        }
        let m = tape.jacobian_pattern().len();
        let (mut jd, mut jp) = (vec![0.0; m], vec![0.0; m]);
        let mut y = [0.0; 3];
        tape.jacobian(&mut ws, &x, &[], &mut y, &mut jd);
        let point = std::mem::take(&mut ws.point);
        jacobian_sweeps::<false>(&tape.data, &mut ws, &point, &mut jp);
        for (a, b) in jd.iter().zip(&jp) {
            assert!((a - b).abs() <= 1e-14 * (1.0 + b.abs()), "{a} vs {b}");
        }
        assert!(n > 0 && dispatched.iter().any(|&v| v != 0.0), "the comparison must not be vacuous");
    }

    #[test]
    fn a_kept_point_gives_what_the_one_shot_calls_give() {
        let tape = Tape::record(&[0.3, -0.4, 1.2], &[], |x, _| mixed(x));
        let (x1, x2, w) = ([0.7, 0.2, 1.9], [0.1, -0.6, 0.8], [0.5, -1.5, 2.0]);
        let (n, m) = (tape.hessian_pattern().len(), tape.jacobian_pattern().len());
        let mut ws = Workspace::default();
        let one_shot = |ws: &mut Workspace, x: &[f64]| {
            let (mut y, mut jac, mut hess) = ([0.0; 3], vec![0.0; m], vec![0.0; n]);
            tape.jacobian(ws, x, &[], &mut y, &mut jac);
            tape.hessian(ws, x, &[], &w, &mut hess);
            (y, jac, hess)
        };
        let (expected1, expected2) = (one_shot(&mut ws, &x1), one_shot(&mut ws, &x2));
        assert_ne!(expected1, expected2);
        let mut point = TapePoint::default();
        for (x, expected) in [(&x1, &expected1), (&x2, &expected2), (&x1, &expected1)] {
            tape.set_point(&mut point, x, &[]);
            // The workspace's own point is elsewhere; the kept one must not depend on it.
            one_shot(&mut ws, &x2);
            let (mut y, mut jac, mut hess) = ([0.0; 3], vec![0.0; m], vec![0.0; n]);
            tape.point_hessian(&mut ws, &mut point, &w, &mut hess);
            tape.point_jacobian(&mut ws, &mut point, &mut jac);
            tape.point_outputs(&point, &mut y);
            assert_eq!(&(y, jac, hess), expected);
        }
    }

    #[test]
    #[should_panic(expected = "another tape")]
    fn a_point_of_another_tape_is_refused() {
        let tape = Tape::record(&[0.3, -0.4, 1.2], &[], |x, _| mixed(x));
        let other = Tape::record(&[0.3, -0.4, 1.2], &[], |x, _| mixed(x));
        let mut point = TapePoint::default();
        other.set_point(&mut point, &[0.7, 0.2, 1.9], &[]);
        tape.point_outputs(&point, &mut [0.0; 3]);
    }
}
