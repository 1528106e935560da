//! The compiled tape: a flat list of scalar operations recorded once, then evaluated many times
//! with its exact sparse Jacobian and the exact Hessian of any weighted sum of its outputs.
//!
//! Compilation (in [`Tape::record`]) removes operations no output depends on, lays values out in
//! one array (inputs, parameters, constants, operation results), separates the operations that
//! depend on the inputs ("active") from those that only depend on parameters and constants, and
//! derives the sparsity patterns and the Hessian seed directions. The sweeps:
//! - [`Tape::eval`]: one forward pass over the values;
//! - [`Tape::jacobian`]: a forward pass that also stores each operation's local partials, then one
//!   reverse pass per output restricted to the operations that output depends on;
//! - [`Tape::hessian`]: forward-over-reverse, all seed directions at once (struct of arrays, one
//!   block of lanes per value).

use std::sync::Arc;

use super::record::{AVar, OpKind, Recording, RecordingGuard, CONST_BIT};
use super::sparsity::{hessian_seeds, ones, BitRows, UNSEEDED};

/// Marks "no active index" (a value that does not depend on the inputs).
const PASSIVE: u32 = u32::MAX;
/// Active index 0 is a sink: it stands for passive operands in derivative sweeps, its tangent is
/// always zero and whatever adjoint it collects is discarded.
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
    /// Value slot of the first operation result.
    first_op_slot: usize,
    kinds: Vec<OpKind>,
    lhs: Vec<u32>,
    rhs: Vec<u32>,
    /// Value slot of each output.
    outputs: Vec<u32>,
    /// The operations that depend on the inputs, in order.
    active: ActiveOps,
    /// Active index of each output, or [`PASSIVE`].
    output_active: Vec<u32>,
    jacobian_pattern: Vec<(usize, usize)>,
    /// Start of each output's row in `jacobian_pattern` (one extra entry at the end).
    jacobian_row_start: Vec<usize>,
    /// Active operations each output depends on, descending, output after output.
    cones: Vec<u32>,
    cone_start: Vec<usize>,
    hessian_pattern: Vec<(usize, usize)>,
    /// (input, direction) of every seeded input.
    seeds: Vec<(u32, u32)>,
    num_directions: usize,
    /// For each Hessian entry, its position in the second-order adjoints.
    hessian_read: Vec<u32>,
}

/// The active operations as flat arrays: result of operation `j` has active index
/// `1 + num_inputs + j`; `da`/`db` are active indices of the operands (or the sink).
struct ActiveOps {
    kinds: Vec<OpKind>,
    /// Value slots of the operands and the result.
    va: Vec<u32>,
    vb: Vec<u32>,
    vr: Vec<u32>,
    da: Vec<u32>,
    db: Vec<u32>,
}

/// Reusable buffers for the sweeps of any tape. They grow to the largest tape used and are not
/// reallocated afterwards. The adjoint buffers are kept zero between calls.
#[derive(Default)]
pub struct Workspace {
    values: Vec<f64>,
    pa: Vec<f64>,
    pb: Vec<f64>,
    adjoint: Vec<f64>,
    tangent: Vec<f64>,
    adjoint2: Vec<f64>,
    lanes: Vec<f64>,
}

fn grow(v: &mut Vec<f64>, n: usize) {
    if v.len() < n {
        v.resize(n, 0.0);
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

/// Two distinct blocks of `len` values, starting at `a * len` and `b * len`.
fn two_blocks(buf: &mut [f64], a: usize, b: usize, len: usize) -> (&mut [f64], &mut [f64]) {
    if a < b {
        let (lo, hi) = buf.split_at_mut(b * len);
        (&mut lo[a * len..(a + 1) * len], &mut hi[..len])
    } else {
        let (lo, hi) = buf.split_at_mut(a * len);
        (&mut hi[..len], &mut lo[b * len..(b + 1) * len])
    }
}

impl Tape {
    /// Records `f` at the point (x0, p0): `x` are the differentiable inputs, `p` parameters
    /// (values given at each evaluation, no derivatives). Panics inside `f` propagate and leave
    /// no recording behind.
    pub fn record<F: FnOnce(&[AVar], &[AVar]) -> Vec<AVar>>(x0: &[f64], p0: &[f64], f: F) -> Tape {
        let guard = RecordingGuard::begin(x0.len(), p0.len());
        let x: Vec<AVar> = x0.iter().enumerate().map(|(i, &v)| guard.input(i, v)).collect();
        let p: Vec<AVar> =
            p0.iter().enumerate().map(|(j, &v)| guard.param(x0.len(), j, v)).collect();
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
        self.data.num_directions
    }

    /// Evaluates the outputs at (x, p) into `y`.
    pub fn eval(&self, ws: &mut Workspace, x: &[f64], p: &[f64], y: &mut [f64]) {
        let d = &*self.data;
        d.forward_values(&mut ws.values, x, p);
        d.copy_outputs(&ws.values, y);
    }

    /// Outputs into `y` and Jacobian values in `jacobian_pattern` order into `jac`.
    pub fn jacobian(&self, ws: &mut Workspace, x: &[f64], p: &[f64], y: &mut [f64], jac: &mut [f64]) {
        let d = &*self.data;
        assert_eq!(jac.len(), d.jacobian_pattern.len(), "gaitopt::ad: jacobian buffer length");
        d.forward_values(&mut ws.values, x, p);
        d.copy_outputs(&ws.values, y);
        d.store_partials(ws);
        let n_active = 1 + d.num_inputs + d.active.kinds.len();
        grow(&mut ws.adjoint, n_active);
        let (pa, pb, adj) = (&ws.pa, &ws.pb, &mut ws.adjoint);
        let base = 1 + d.num_inputs;
        for (k, &out) in d.output_active.iter().enumerate() {
            if out == PASSIVE {
                continue;
            }
            adj[out as usize] = 1.0;
            for &j in &d.cones[d.cone_start[k]..d.cone_start[k + 1]] {
                let j = j as usize;
                let r = base + j;
                let g = adj[r];
                adj[r] = 0.0;
                adj[d.active.da[j] as usize] += pa[j] * g;
                adj[d.active.db[j] as usize] += pb[j] * g;
            }
            let row = d.jacobian_row_start[k]..d.jacobian_row_start[k + 1];
            for (entry, &(_, input)) in jac[row.clone()].iter_mut().zip(&d.jacobian_pattern[row]) {
                *entry = adj[1 + input];
                adj[1 + input] = 0.0;
            }
            adj[SINK] = 0.0;
        }
    }

    /// sum_k w_k d^2 f_k / dx dx at (x, p), values in `hessian_pattern` order into `hess`.
    pub fn hessian(&self, ws: &mut Workspace, x: &[f64], p: &[f64], w: &[f64], hess: &mut [f64]) {
        let d = &*self.data;
        assert_eq!(w.len(), d.outputs.len(), "gaitopt::ad: one weight per output");
        assert_eq!(hess.len(), d.hessian_pattern.len(), "gaitopt::ad: hessian buffer length");
        let lanes = d.num_directions;
        if lanes == 0 {
            return;
        }
        d.forward_values(&mut ws.values, x, p);
        d.store_partials(ws);
        let n_active = 1 + d.num_inputs + d.active.kinds.len();
        grow(&mut ws.adjoint, n_active);
        grow(&mut ws.tangent, n_active * lanes);
        grow(&mut ws.adjoint2, n_active * lanes);
        grow(&mut ws.lanes, lanes);
        let base = 1 + d.num_inputs;
        let act = &d.active;

        // Forward tangents, all directions at once.
        let tan = &mut ws.tangent;
        tan[..base * lanes].fill(0.0);
        for &(input, dir) in &d.seeds {
            tan[(1 + input as usize) * lanes + dir as usize] = 1.0;
        }
        for j in 0..act.kinds.len() {
            let r = base + j;
            let (lo, hi) = tan.split_at_mut(r * lanes);
            let tr = &mut hi[..lanes];
            let (a, b) = (act.da[j] as usize, act.db[j] as usize);
            let (pa, pb) = (ws.pa[j], ws.pb[j]);
            let ta = &lo[a * lanes..(a + 1) * lanes];
            if act.kinds[j].is_unary() {
                for (t, &x) in tr.iter_mut().zip(ta) {
                    *t = pa * x;
                }
            } else {
                let tb = &lo[b * lanes..(b + 1) * lanes];
                for ((t, &x), &y) in tr.iter_mut().zip(ta).zip(tb) {
                    *t = pa * x + pb * y;
                }
            }
        }

        // Reverse: first-order adjoints (scalar) and second-order adjoints (per direction).
        let (u, w2, wr) = (&mut ws.adjoint, &mut ws.adjoint2, &mut ws.lanes[..lanes]);
        for (&out, &weight) in d.output_active.iter().zip(w) {
            if out != PASSIVE {
                u[out as usize] += weight;
            }
        }
        let vals = &ws.values;
        for j in (0..act.kinds.len()).rev() {
            let r = base + j;
            let ur = u[r];
            u[r] = 0.0;
            let (lo, hi) = w2.split_at_mut(r * lanes);
            wr.copy_from_slice(&hi[..lanes]);
            hi[..lanes].fill(0.0);
            let kind = act.kinds[j];
            let (a, b) = (act.da[j] as usize, act.db[j] as usize);
            let (pa, pb) = (ws.pa[j], ws.pb[j]);
            u[a] += pa * ur;
            u[b] += pb * ur;
            let (va, vb, vr) =
                (vals[act.va[j] as usize], vals[act.vb[j] as usize], vals[act.vr[j] as usize]);
            let (haa, hab, hbb) = second_partials(kind, va, vb, vr, pa);
            let (haa, hab, hbb) = (ur * haa, ur * hab, ur * hbb);
            let ta = &tan[a * lanes..(a + 1) * lanes];
            let tb = &tan[b * lanes..(b + 1) * lanes];
            if kind.is_unary() {
                let wa = &mut lo[a * lanes..(a + 1) * lanes];
                for ((w, &s), &t) in wa.iter_mut().zip(wr.iter()).zip(ta) {
                    *w += pa * s + haa * t;
                }
            } else if a == b {
                let wa = &mut lo[a * lanes..(a + 1) * lanes];
                let (p, h) = (pa + pb, haa + 2.0 * hab + hbb);
                for ((w, &s), &t) in wa.iter_mut().zip(wr.iter()).zip(ta) {
                    *w += p * s + h * t;
                }
            } else {
                let (wa, wb) = two_blocks(lo, a, b, lanes);
                for ((((x, y), &s), &t), &q) in
                    wa.iter_mut().zip(wb.iter_mut()).zip(wr.iter()).zip(ta).zip(tb)
                {
                    *x += pa * s + haa * t + hab * q;
                    *y += pb * s + hab * t + hbb * q;
                }
            }
        }
        for (h, &at) in hess.iter_mut().zip(&d.hessian_read) {
            *h = w2[at as usize];
        }
        u[..base].fill(0.0);
        w2[..base * lanes].fill(0.0);
    }
}

impl TapeData {
    fn compile(rec: Recording, output_codes: &[u32]) -> TapeData {
        let (nx, np) = (rec.num_inputs, rec.num_params);
        let n_nodes = nx + np;
        // Dead-code elimination.
        let mut needed = vec![false; rec.ops.len()];
        let mark = |code: u32, needed: &mut [bool]| {
            if code & CONST_BIT == 0 && code as usize >= n_nodes {
                needed[code as usize - n_nodes] = true;
            }
        };
        for &code in output_codes {
            mark(code, &mut needed);
        }
        for k in (0..rec.ops.len()).rev() {
            if needed[k] {
                mark(rec.ops[k].a, &mut needed);
                mark(rec.ops[k].b, &mut needed);
            }
        }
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
        for (k, op) in rec.ops.iter().enumerate() {
            if needed[k] {
                use_const(op.a);
                use_const(op.b);
            }
        }
        output_codes.iter().for_each(|&c| use_const(c));
        let first_op_slot = n_nodes + consts.len();
        let mut op_slot = vec![u32::MAX; rec.ops.len()];
        let mut next = first_op_slot as u32;
        for (k, slot) in op_slot.iter_mut().enumerate() {
            if needed[k] {
                *slot = next;
                next += 1;
            }
        }
        let slot_of = |code: u32| -> u32 {
            if code & CONST_BIT != 0 {
                (n_nodes as u32) + const_slot[(code & !CONST_BIT) as usize]
            } else if (code as usize) < n_nodes {
                code
            } else {
                op_slot[code as usize - n_nodes]
            }
        };
        let (mut kinds, mut lhs, mut rhs) = (Vec::new(), Vec::new(), Vec::new());
        for (k, op) in rec.ops.iter().enumerate() {
            if needed[k] {
                kinds.push(op.kind);
                lhs.push(slot_of(op.a));
                rhs.push(slot_of(op.b));
            }
        }
        let outputs: Vec<u32> = output_codes.iter().map(|&c| slot_of(c)).collect();

        // Activity: active index of every value slot.
        let n_slots = first_op_slot + kinds.len();
        let mut active_index = vec![PASSIVE; n_slots];
        for (i, a) in active_index.iter_mut().enumerate().take(nx) {
            *a = 1 + i as u32;
        }
        let mut active = ActiveOps {
            kinds: Vec::new(),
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
            let to_sink = |i: u32| if i == PASSIVE { SINK as u32 } else { i };
            let unary = kinds[k].is_unary();
            active.kinds.push(kinds[k]);
            active.va.push(lhs[k]);
            active.vb.push(rhs[k]);
            active.vr.push((first_op_slot + k) as u32);
            active.da.push(to_sink(a));
            active.db.push(if unary { SINK as u32 } else { to_sink(b) });
            active_index[first_op_slot + k] = (nx + active.kinds.len()) as u32;
        }
        let output_active: Vec<u32> = outputs.iter().map(|&s| active_index[s as usize]).collect();
        let n_active = 1 + nx + active.kinds.len();

        // Input dependencies of every active value, and the Hessian interaction pattern.
        let mut deps = BitRows::new(n_active, nx);
        let mut interact = BitRows::new(nx, nx);
        for i in 0..nx {
            deps.set(1 + i, i);
        }
        for j in 0..active.kinds.len() {
            let r = 1 + nx + j;
            let (a, b) = (active.da[j] as usize, active.db[j] as usize);
            deps.or_own_row(r, a);
            deps.or_own_row(r, b);
            let pairs: &[(usize, usize)] = match active.kinds[j] {
                OpKind::Add | OpKind::Sub | OpKind::Neg => &[],
                OpKind::Mul => &[(a, b)],
                OpKind::Div => &[(a, b), (b, b)],
                OpKind::Sin | OpKind::Cos | OpKind::Sqrt => &[(a, a)],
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

        // Operations each output depends on.
        let mut cones = Vec::new();
        let mut cone_start = vec![0];
        let mut in_cone = vec![false; n_active];
        for &out in &output_active {
            if out != PASSIVE {
                in_cone[out as usize] = true;
                for j in (0..active.kinds.len()).rev() {
                    if in_cone[1 + nx + j] {
                        in_cone[1 + nx + j] = false;
                        cones.push(j as u32);
                        in_cone[active.da[j] as usize] = true;
                        in_cone[active.db[j] as usize] = true;
                    }
                }
                in_cone.fill(false);
            }
            cone_start.push(cones.len());
        }

        // Hessian pattern (lower triangle), seeds and where each entry is read from.
        let hessian_pattern: Vec<(usize, usize)> = (0..nx)
            .flat_map(|i| ones(interact.row(i)).take_while(move |&j| j <= i).map(move |j| (i, j)))
            .collect();
        let (direction, num_directions) = hessian_seeds(&interact, nx);
        let seeds = (0..nx)
            .filter(|&i| direction[i] != UNSEEDED)
            .map(|i| (i as u32, direction[i]))
            .collect();
        let hessian_read = hessian_pattern
            .iter()
            .map(|&(i, j)| {
                let (row, column) = if direction[j] != UNSEEDED { (i, j) } else { (j, i) };
                ((1 + row) * num_directions + direction[column] as usize) as u32
            })
            .collect();

        TapeData {
            num_inputs: nx,
            num_params: np,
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
            cones,
            cone_start,
            hessian_pattern,
            seeds,
            num_directions,
            hessian_read,
        }
    }

    fn forward_values(&self, values: &mut Vec<f64>, x: &[f64], p: &[f64]) {
        assert_eq!(x.len(), self.num_inputs, "gaitopt::ad: number of inputs");
        assert_eq!(p.len(), self.num_params, "gaitopt::ad: number of parameters");
        let n = self.first_op_slot + self.kinds.len();
        grow(values, n);
        let (nx, np) = (self.num_inputs, self.num_params);
        values[..nx].copy_from_slice(x);
        values[nx..nx + np].copy_from_slice(p);
        values[nx + np..self.first_op_slot].copy_from_slice(&self.consts);
        let (known, results) = values.split_at_mut(self.first_op_slot);
        for k in 0..self.kinds.len() {
            let (a, b) = (self.lhs[k] as usize, self.rhs[k] as usize);
            let va = if a < self.first_op_slot { known[a] } else { results[a - self.first_op_slot] };
            let vb = if b < self.first_op_slot { known[b] } else { results[b - self.first_op_slot] };
            results[k] = apply(self.kinds[k], va, vb);
        }
    }

    fn copy_outputs(&self, values: &[f64], y: &mut [f64]) {
        assert_eq!(y.len(), self.outputs.len(), "gaitopt::ad: number of outputs");
        for (y, &s) in y.iter_mut().zip(&self.outputs) {
            *y = values[s as usize];
        }
    }

    /// Local partials of every active operation into `ws.pa`, `ws.pb` (values must be current).
    fn store_partials(&self, ws: &mut Workspace) {
        let n = self.active.kinds.len();
        grow(&mut ws.pa, n);
        grow(&mut ws.pb, n);
        let act = &self.active;
        for j in 0..n {
            let (a, b, r) = (
                ws.values[act.va[j] as usize],
                ws.values[act.vb[j] as usize],
                ws.values[act.vr[j] as usize],
            );
            let (pa, pb) = partials(act.kinds[j], a, b, r);
            ws.pa[j] = pa;
            ws.pb[j] = pb;
        }
    }
}
