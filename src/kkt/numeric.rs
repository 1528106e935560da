//! The numeric multifrontal LDL^T over a [`SymbolicLdl`]: supernodes in postorder, each front
//! assembled from the matrix and its children's contribution blocks (with the variables they
//! delayed), partially factorised by the pivoting kernel of [`super::front`]; what a front cannot
//! pivot on stably moves up to its parent, and a root front eliminates everything left (a zero
//! pivot there makes the matrix singular). The inertia is counted from the pivot blocks. Solves
//! use the stored factors, with iterative refinement against the original matrix.

use super::front::{Front, FrontJob, FrontScratch, FrontStats, Pivot, PivotRule};
use super::symbolic::{equilibrate, SymbolicLdl, NONE};

/// Options of one numeric factorisation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FactorOptions {
    /// Threshold u of the pivot test, in [0, 0.5]: a larger value pivots more for stability.
    pub pivot_threshold: f64,
    /// A pivot at most this counts as zero; the matrix is equilibrated first (every row's
    /// largest entry near 1), so this is relative to the entries' scale.
    pub zero_pivot: f64,
    /// Whether the independent subtrees are factorised on a second thread (the factors are the
    /// same either way; one thread suits a caller that keeps every core busy already).
    pub parallel: bool,
}

impl Default for FactorOptions {
    fn default() -> Self {
        FactorOptions { pivot_threshold: 1e-8, zero_pivot: 1e-13, parallel: true }
    }
}

/// Signs of the eigenvalues as the pivots count them (Sylvester's law of inertia).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Inertia {
    /// Positive eigenvalues.
    pub positive: usize,
    /// Negative eigenvalues.
    pub negative: usize,
    /// Zero eigenvalues (zero pivots).
    pub zero: usize,
}

/// The factors one thread produced, front after front: the fronts' variables (permuted
/// numbering, pivots first in pivot order), their L columns (column-major, as many rows as the
/// front has variables) and the inverted D blocks (one entry per pivot, a 2x2 block twice).
/// Kept from one factorisation to the next, so that a refactorisation allocates nothing.
#[derive(Debug, Clone, Default)]
struct FactorPart {
    vars: Vec<usize>,
    /// L columns; `l_used` entries are in use (the rest is space a front was assembled in).
    l: Vec<f64>,
    l_used: usize,
    pivots: Vec<Pivot>,
}

impl FactorPart {
    fn clear(&mut self) {
        self.vars.clear();
        self.l_used = 0;
        self.pivots.clear();
    }
}

/// Where one supernode's factors are in the parts.
#[derive(Debug, Clone, Copy, Default)]
struct NodeFactor {
    /// Which part holds them.
    part: usize,
    /// First of the front's variables in the part, and their number.
    vars: usize,
    m: usize,
    /// First L entry (the pivots' columns, `m` entries each).
    l: usize,
    /// First pivot, and the number of pivots.
    pivots: usize,
    eliminated: usize,
}

/// A numeric LDL^T factorisation with its inertia.
#[derive(Debug, Clone, Default)]
pub struct NumericLdl {
    /// The factors, by supernode.
    nodes: Vec<NodeFactor>,
    parts: Vec<FactorPart>,
    /// The working buffers of the threads that made them, for the next factorisation.
    buffers: Vec<WorkerBuffers>,
    /// The symmetric scaling S of the factorised matrix S A S (caller's order).
    scale: Vec<f64>,
    /// The compressed lower triangle of S A S that was factorised (for refinement).
    values: Vec<f64>,
    /// Largest |entry| (for the backward error).
    norm: f64,
    inertia: Inertia,
    delayed: usize,
    factor_entries: usize,
}

/// A contribution block waiting for its parent: where its variables (delayed ones first) start
/// in the stack of block variables, how many there are, and where its lower triangle (packed by
/// columns, [`packed_len`] entries) starts in the stack of block values.
#[derive(Debug, Clone, Copy)]
struct Contribution {
    vars: usize,
    len: usize,
    delayed: usize,
    offset: usize,
}

/// Entries of the packed lower triangle of a block of order `n`.
fn packed_len(n: usize) -> usize {
    n * (n + 1) / 2
}

/// A contribution block with its own variables and values, handed from one thread to another.
struct OwnedContribution {
    vars: Vec<usize>,
    delayed: usize,
    values: Vec<f64>,
}

/// What a thread works with while it factorises fronts, kept for the next factorisation.
#[derive(Debug, Clone, Default)]
struct WorkerBuffers {
    /// The contribution blocks waiting for their parents, as a stack: in postorder the
    /// children of a supernode are exactly the blocks on top when it is reached.
    stack: Vec<Contribution>,
    /// The stacked blocks' variables and values.
    stack_vars: Vec<usize>,
    stack_values: Vec<f64>,
    /// Position of each variable in the current front ([`NONE`] outside it).
    pos: Vec<usize>,
    /// A child block's positions in the current front.
    map: Vec<usize>,
    scratch: FrontScratch,
}

/// One thread's factorisation of fronts in postorder, and what it has found.
struct FrontWorker {
    /// Which part of the factorisation this thread fills.
    id: usize,
    part: FactorPart,
    buffers: WorkerBuffers,
    /// Where the factors of each supernode factorised here are.
    nodes: Vec<(usize, NodeFactor)>,
    inertia: Inertia,
    delayed: usize,
    entries: usize,
}

impl FrontWorker {
    /// A worker for part `id` of a matrix of order `n`, with the storage of an earlier one.
    fn new(id: usize, n: usize, mut part: FactorPart, mut buffers: WorkerBuffers) -> Self {
        part.clear();
        buffers.stack.clear();
        buffers.stack_vars.clear();
        buffers.stack_values.clear();
        if buffers.pos.len() != n {
            buffers.pos.clear();
            buffers.pos.resize(n, NONE);
        }
        FrontWorker { id, part, buffers, nodes: Vec::new(), inertia: Inertia::default(), delayed: 0, entries: 0 }
    }

    /// Assembles and partially factorises the front of supernode `s`, whose children's blocks
    /// are on top of the stack, and leaves its own block there (unless it is a root). The front
    /// is assembled where its L columns are to stay, after the part's earlier factors.
    fn front(&mut self, symbolic: &SymbolicLdl, s: usize, compressed: &[f64], rule: impl Fn(bool) -> PivotRule) {
        let FrontWorker { part, buffers, .. } = self;
        let WorkerBuffers { stack, stack_vars, stack_values, pos, map, scratch } = buffers;
        let nchildren = symbolic.sn_child_count[s];
        let children = stack.len() - nchildren..stack.len();
        let own = symbolic.sn_start[s]..symbolic.sn_start[s + 1];
        let below = &symbolic.sn_rows[symbolic.sn_row_ptr[s]..symbolic.sn_row_ptr[s + 1]];
        let first_var = part.vars.len();
        for cb in &stack[children.clone()] {
            part.vars.extend_from_slice(&stack_vars[cb.vars..cb.vars + cb.delayed]);
        }
        let nfs = part.vars.len() - first_var + own.len();
        part.vars.extend(own.clone());
        part.vars.extend_from_slice(below);
        let vars = &mut part.vars[first_var..];
        let m = vars.len();
        for (p, &g) in vars.iter().enumerate() {
            pos[g] = p;
        }

        // Only the lower triangle is read: zero it alone. Front positions grow with the
        // permuted index within the own columns and the rows below, and a child's variables
        // (its delayed ones, then its rows) land in increasing positions, so every entry
        // assembled below has its row position at least its column position.
        let first_l = part.l_used;
        if part.l.len() < first_l + m * m {
            part.l.resize(first_l + m * m, 0.0);
        }
        let a = &mut part.l[first_l..first_l + m * m];
        for j in 0..m {
            a[j * m + j..(j + 1) * m].fill(0.0);
        }
        for j in own.clone() {
            let col = &mut a[pos[j] * m..(pos[j] + 1) * m];
            for &(i, slot) in &symbolic.pentries[symbolic.pcol_ptr[j]..symbolic.pcol_ptr[j + 1]] {
                col[pos[i]] += compressed[slot];
            }
        }
        let (children_vars, children_values) =
            stack.get(children.start).map_or((stack_vars.len(), stack_values.len()), |cb| (cb.vars, cb.offset));
        for cb in stack.drain(children) {
            let mc = cb.len;
            let block = &stack_values[cb.offset..cb.offset + packed_len(mc)];
            map.clear();
            map.extend(stack_vars[cb.vars..cb.vars + mc].iter().map(|&g| pos[g]));
            // Checked once per block, so that the scatter below needs no check per entry.
            assert!(map.iter().all(|&target| target < m), "a child's variable outside its parent's front");
            let mut column = block;
            for jb in 0..mc {
                let (this, rest) = column.split_at(mc - jb);
                column = rest;
                // SAFETY: every target is below m, the column's length (checked above).
                unsafe { scatter_add(&mut a[map[jb] * m..(map[jb] + 1) * m], &map[jb..], this) };
            }
        }
        stack_vars.truncate(children_vars);
        stack_values.truncate(children_values);

        let root = symbolic.sn_parent[s] == NONE;
        let first_pivot = part.pivots.len();
        let job = FrontJob { rule: rule(root), order: vars, pivots: &mut part.pivots, scratch };
        let stats: FrontStats = Front { m, nfs, a }.factor(job);
        let p = stats.eliminated;
        self.inertia.negative += stats.negative;
        self.inertia.zero += stats.zero;
        self.inertia.positive += p - stats.negative - stats.zero;
        self.delayed += nfs - p;
        self.entries += p * m - p * (p.saturating_sub(1)) / 2;

        let vars = &part.vars[first_var..];
        for &g in vars {
            pos[g] = NONE;
        }
        if !root {
            let mc = m - p;
            let a = &part.l[first_l..first_l + m * m];
            let offset = stack_values.len();
            stack_values.reserve(packed_len(mc));
            for j in 0..mc {
                stack_values.extend_from_slice(&a[(p + j) * m + p + j..(p + j + 1) * m]);
            }
            stack.push(Contribution { vars: stack_vars.len(), len: mc, delayed: nfs - p, offset });
            stack_vars.extend_from_slice(&vars[p..]);
        }
        part.l_used = first_l + p * m;
        let node = NodeFactor { part: self.id, vars: first_var, m, l: first_l, pivots: first_pivot, eliminated: p };
        self.nodes.push((s, node));
    }

    /// The block on top of the stack, taken off with its variables and values, if the supernode
    /// whose block it would be has a parent (`parent` not [`NONE`]).
    fn pop_owned(&mut self, parent: usize) -> Option<OwnedContribution> {
        if parent == NONE {
            return None;
        }
        let b = &mut self.buffers;
        let cb = b.stack.pop()?;
        let vars = b.stack_vars.split_off(cb.vars);
        let values = b.stack_values.split_off(cb.offset);
        Some(OwnedContribution { vars, delayed: cb.delayed, values })
    }

    /// Puts a block from another thread on top of the stack.
    fn push_owned(&mut self, block: OwnedContribution) {
        let b = &mut self.buffers;
        let (vars, offset) = (b.stack_vars.len(), b.stack_values.len());
        b.stack_vars.extend_from_slice(&block.vars);
        b.stack_values.extend_from_slice(&block.values);
        b.stack.push(Contribution { vars, len: block.vars.len(), delayed: block.delayed, offset });
    }

    /// Adds another worker's counts to this one's.
    fn add_counts(&mut self, other: &FrontWorker) {
        self.inertia.positive += other.inertia.positive;
        self.inertia.negative += other.inertia.negative;
        self.inertia.zero += other.inertia.zero;
        self.delayed += other.delayed;
        self.entries += other.entries;
    }
}

impl SymbolicLdl {
    /// Factorises the matrix whose triplet values are `values` (in the order of the triplets the
    /// pattern was analysed with; duplicates are summed).
    ///
    /// # Panics
    /// If `values` does not have one entry per triplet.
    pub fn factor(&self, values: &[f64], options: FactorOptions) -> NumericLdl {
        self.refactor(values, options, NumericLdl::default())
    }

    /// Like [`Self::factor`], in the storage of an earlier factorisation (of any matrix), which
    /// it consumes: once the storage has grown to the factors' size, factorising again
    /// allocates nothing.
    ///
    /// # Panics
    /// If `values` does not have one entry per triplet.
    pub fn refactor(&self, values: &[f64], options: FactorOptions, reuse: NumericLdl) -> NumericLdl {
        assert_eq!(values.len(), self.nz, "one value per triplet");
        let NumericLdl { mut nodes, parts, buffers, values: mut compressed, .. } = reuse;
        self.compress_values(values, &mut compressed);
        let scale = equilibrate(self.n, &self.col_ptr, &self.row_idx, &mut compressed);
        let norm = compressed.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let zero_tol = options.zero_pivot;
        let threshold = options.pivot_threshold.clamp(0.0, 0.5);

        let rule = |root| PivotRule { threshold, zero_tol, root };
        let schedule = &self.schedule;
        let (mut parts, mut buffers) = (parts.into_iter(), buffers.into_iter());
        let mut worker =
            |id| FrontWorker::new(id, self.n, parts.next().unwrap_or_default(), buffers.next().unwrap_or_default());
        let mut main = worker(0);
        let mut workers = Vec::with_capacity(2);
        // The independent subtrees of the schedule are factorised by two threads (or one after the
        // other, which computes the same), each subtree's contribution block kept for the rest of
        // the tree, which the first thread factorises after its subtrees and which meets each
        // block when it reaches the subtree's root (where the sequential order has it).
        let mut blocks: Vec<Option<OwnedContribution>> = (0..schedule.root_of.len()).map(|_| None).collect();
        if !schedule.root_of.is_empty() {
            let bin = |worker: &mut FrontWorker, b: usize| {
                let mut found = Vec::new();
                for &t in &schedule.bins[b] {
                    let root = schedule.root_of[t];
                    for s in schedule.first_of[t]..=root {
                        worker.front(self, s, &compressed, rule);
                    }
                    found.push((t, worker.pop_owned(self.sn_parent[root])));
                }
                found
            };
            let mut second = worker(1);
            // A thread of its own for the second bin (rayon's pool would keep spinning on the
            // other core while Ipopt carries on alone).
            let (first_found, second_found) = if options.parallel {
                std::thread::scope(|scope| {
                    let handle = scope.spawn(|| bin(&mut second, 1));
                    let first = bin(&mut main, 0);
                    (first, handle.join().unwrap_or_else(|panic| std::panic::resume_unwind(panic)))
                })
            } else {
                (bin(&mut main, 0), bin(&mut second, 1))
            };
            for (t, block) in first_found.into_iter().chain(second_found) {
                blocks[t] = block;
            }
            main.add_counts(&second);
            workers.push(second);
        }
        for s in 0..self.supernodes() {
            match schedule.subtree_of.get(s).copied().unwrap_or(NONE) {
                NONE => main.front(self, s, &compressed, rule),
                t if schedule.root_of[t] == s => {
                    if let Some(block) = blocks[t].take() {
                        main.push_owned(block);
                    }
                }
                _ => {}
            }
        }
        let (inertia, delayed, factor_entries) = (main.inertia, main.delayed, main.entries);
        workers.insert(0, main);
        nodes.clear();
        nodes.resize(self.supernodes(), NodeFactor::default());
        let (mut parts, mut buffers) = (Vec::with_capacity(2), Vec::with_capacity(2));
        for w in workers {
            for (s, node) in w.nodes {
                nodes[s] = node;
            }
            parts.push(w.part);
            buffers.push(w.buffers);
        }
        NumericLdl { nodes, parts, buffers, scale, values: compressed, norm, inertia, delayed, factor_entries }
    }
}

/// `col[targets[i]] += values[i]` for each `i`: one column of a child's block added into its
/// parent's front, without a bounds check per entry (the caller checks a whole block's targets
/// once; the check per entry was 5 % of a factorisation's instructions).
///
/// # Safety
/// Every target must be below `col.len()`.
#[inline(always)]
unsafe fn scatter_add(col: &mut [f64], targets: &[usize], values: &[f64]) {
    for (&target, &v) in targets.iter().zip(values) {
        debug_assert!(target < col.len());
        // SAFETY: the caller guarantees that every target is below `col.len()`.
        unsafe { *col.get_unchecked_mut(target) += v };
    }
}

/// The dot product of two slices of one length, summed in independent lanes (so that it
/// vectorises).
#[inline(always)]
fn dot(a: &[f64], b: &[f64]) -> f64 {
    let mut lanes = [0.0f64; 8];
    let (ca, cb) = (a.chunks_exact(8), b.chunks_exact(8));
    let tail: f64 = ca.remainder().iter().zip(cb.remainder()).map(|(x, y)| x * y).sum();
    for (x, y) in ca.zip(cb) {
        for ((s, x), y) in lanes.iter_mut().zip(x).zip(y) {
            *s += x * y;
        }
    }
    lanes.iter().sum::<f64>() + tail
}

impl NumericLdl {
    /// The inertia of the factorised matrix.
    pub fn inertia(&self) -> Inertia {
        self.inertia
    }

    /// Whether a zero pivot was met (the matrix is singular to working precision).
    pub fn is_singular(&self) -> bool {
        self.inertia.zero > 0
    }

    /// Numerical rank: the number of non-zero pivots.
    pub fn rank(&self) -> usize {
        self.inertia.positive + self.inertia.negative
    }

    /// Variables whose elimination was delayed to a later front (summed over fronts).
    pub fn delayed_pivots(&self) -> usize {
        self.delayed
    }

    /// Entries of L actually stored (lower triangles of the pivot blocks included).
    pub fn factor_entries(&self) -> usize {
        self.factor_entries
    }

    /// Solves `(S A S) y = c` in place with the factors alone.
    fn solve_scaled(&self, symbolic: &SymbolicLdl, rhs: &mut [f64]) {
        #[cfg(target_arch = "x86_64")]
        if std::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU has just been found to support AVX2.
            return unsafe { self.solve_scaled_avx2(symbolic, rhs) };
        }
        self.solve_scaled_any_cpu(symbolic, rhs)
    }

    /// [`Self::solve_scaled`] compiled for AVX2.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn solve_scaled_avx2(&self, symbolic: &SymbolicLdl, rhs: &mut [f64]) {
        self.solve_scaled_any_cpu(symbolic, rhs)
    }

    /// [`Self::solve_scaled`] for whatever CPU the caller is compiled for.
    #[inline(always)]
    fn solve_scaled_any_cpu(&self, symbolic: &SymbolicLdl, rhs: &mut [f64]) {
        let n = symbolic.n;
        let mut y: Vec<f64> = (0..n).map(|i| rhs[symbolic.perm[i]]).collect();
        let mut local = Vec::new();
        for node in &self.nodes {
            let (vars, l, pivots) = self.factors(node);
            let m = node.m;
            local.clear();
            local.extend(vars.iter().map(|&g| y[g]));
            for t in 0..pivots.len() {
                let v = local[t];
                if v != 0.0 {
                    let col = &l[t * m..(t + 1) * m];
                    for (x, l) in local[t + 1..].iter_mut().zip(&col[t + 1..]) {
                        *x -= l * v;
                    }
                }
            }
            let mut t = 0;
            while t < pivots.len() {
                match pivots[t] {
                    Pivot::One(inv) => {
                        local[t] *= inv;
                        t += 1;
                    }
                    Pivot::Two { p, q, r } => {
                        let (x0, x1) = (local[t], local[t + 1]);
                        local[t] = p * x0 + q * x1;
                        local[t + 1] = q * x0 + r * x1;
                        t += 2;
                    }
                }
            }
            for (&g, &v) in vars.iter().zip(&local) {
                y[g] = v;
            }
        }
        for node in self.nodes.iter().rev() {
            let (vars, l, pivots) = self.factors(node);
            let m = node.m;
            local.clear();
            local.extend(vars.iter().map(|&g| y[g]));
            for t in (0..pivots.len()).rev() {
                let col = &l[t * m..(t + 1) * m];
                local[t] -= dot(&col[t + 1..m], &local[t + 1..m]);
            }
            for (&g, &v) in vars.iter().zip(&local).take(pivots.len()) {
                y[g] = v;
            }
        }
        for (i, &v) in y.iter().enumerate() {
            rhs[symbolic.perm[i]] = v;
        }
    }

    /// A node's variables, L columns and pivots.
    #[inline(always)]
    fn factors(&self, node: &NodeFactor) -> (&[usize], &[f64], &[Pivot]) {
        let part = &self.parts[node.part];
        (
            &part.vars[node.vars..node.vars + node.m],
            &part.l[node.l..node.l + node.eliminated * node.m],
            &part.pivots[node.pivots..node.pivots + node.eliminated],
        )
    }

    /// Backward error `|c - (S A S) y|_inf / (|S A S|_max |y|_1 + |c|_inf)` of a solution of the
    /// scaled system, with the residual left in `residual`.
    fn backward_error(&self, symbolic: &SymbolicLdl, b: &[f64], x: &[f64], residual: &mut [f64]) -> f64 {
        symbolic.multiply(&self.values, x, residual);
        let mut rmax = 0.0f64;
        for (r, &bi) in residual.iter_mut().zip(b) {
            *r = bi - *r;
            rmax = rmax.max(r.abs());
        }
        let xsum: f64 = x.iter().map(|v| v.abs()).sum();
        let bmax = b.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let denom = self.norm * xsum + bmax;
        if denom == 0.0 {
            0.0
        } else {
            rmax / denom
        }
    }

    /// Solves `A x = b` in place (`rhs` holds b on entry, x on return) with the factors alone.
    pub fn solve_once(&self, symbolic: &SymbolicLdl, rhs: &mut [f64]) {
        for (x, s) in rhs.iter_mut().zip(&self.scale) {
            *x *= s;
        }
        self.solve_scaled(symbolic, rhs);
        for (x, s) in rhs.iter_mut().zip(&self.scale) {
            *x *= s;
        }
    }

    /// Solves `A x = b` in place with up to `max_refinement` steps of iterative refinement (on
    /// the equilibrated system), stopping once the backward error is at most `tolerance` or
    /// stops falling; returns the final backward error (of the equilibrated system; NaN when
    /// `max_refinement` is 0, which computes no residual) and the steps taken.
    pub fn solve(
        &self,
        symbolic: &SymbolicLdl,
        rhs: &mut [f64],
        max_refinement: usize,
        tolerance: f64,
    ) -> (f64, usize) {
        if max_refinement == 0 {
            self.solve_once(symbolic, rhs);
            return (f64::NAN, 0);
        }
        for (x, s) in rhs.iter_mut().zip(&self.scale) {
            *x *= s;
        }
        let b = rhs.to_vec();
        self.solve_scaled(symbolic, rhs);
        let mut residual = vec![0.0; b.len()];
        let mut error = self.backward_error(symbolic, &b, rhs, &mut residual);
        let mut steps = 0;
        let mut trial = vec![0.0; b.len()];
        while steps < max_refinement && error > tolerance {
            self.solve_scaled(symbolic, &mut residual);
            for ((t, x), d) in trial.iter_mut().zip(rhs.iter()).zip(&residual) {
                *t = x + d;
            }
            let new_error = self.backward_error(symbolic, &b, &trial, &mut residual);
            steps += 1;
            if new_error >= error || new_error.is_nan() {
                break;
            }
            rhs.copy_from_slice(&trial);
            error = new_error;
        }
        for (x, s) in rhs.iter_mut().zip(&self.scale) {
            *x *= s;
        }
        (error, steps)
    }
}
