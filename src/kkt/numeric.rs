//! The numeric multifrontal LDL^T over a [`SymbolicLdl`]: supernodes in postorder, each front
//! assembled from the matrix and its children's contribution blocks (with the variables they
//! delayed), partially factorised by the pivoting kernel of [`super::front`]; what a front cannot
//! pivot on stably moves up to its parent, and a root front eliminates everything left (a zero
//! pivot there makes the matrix singular). The inertia is counted from the pivot blocks. Solves
//! use the stored factors, with iterative refinement against the original matrix.

use super::front::{Front, FrontStats, Pivot, PivotRule};
use super::symbolic::{equilibrate, SymbolicLdl, NONE};

/// Options of one numeric factorisation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FactorOptions {
    /// Threshold u of the pivot test, in [0, 0.5]: a larger value pivots more for stability.
    pub pivot_threshold: f64,
    /// A pivot at most this counts as zero; the matrix is equilibrated first (every row's
    /// largest entry near 1), so this is relative to the entries' scale.
    pub zero_pivot: f64,
}

impl Default for FactorOptions {
    fn default() -> Self {
        FactorOptions { pivot_threshold: 1e-8, zero_pivot: 1e-13 }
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

/// The factors of one supernode's front.
#[derive(Debug, Clone)]
struct NodeFactor {
    /// The front's variables (permuted numbering), pivots first in pivot order.
    vars: Vec<usize>,
    /// L columns of the pivots, `vars.len()` rows each, column-major.
    l: Vec<f64>,
    /// The inverted D blocks, one entry per pivot (a 2x2 block twice).
    pivots: Vec<Pivot>,
}

/// A numeric LDL^T factorisation with its inertia.
#[derive(Debug, Clone)]
pub struct NumericLdl {
    nodes: Vec<NodeFactor>,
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

/// A contribution block waiting for its parent: variables (delayed ones first) and the lower
/// triangle, column-major.
struct Contribution {
    vars: Vec<usize>,
    delayed: usize,
    a: Vec<f64>,
}

impl SymbolicLdl {
    /// Factorises the matrix whose triplet values are `values` (in the order of the triplets the
    /// pattern was analysed with; duplicates are summed).
    ///
    /// # Panics
    /// If `values` does not have one entry per triplet.
    pub fn factor(&self, values: &[f64], options: FactorOptions) -> NumericLdl {
        assert_eq!(values.len(), self.nz, "one value per triplet");
        let mut compressed = Vec::new();
        self.compress_values(values, &mut compressed);
        let scale = equilibrate(self.n, &self.col_ptr, &self.row_idx, &mut compressed);
        let norm = compressed.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let zero_tol = options.zero_pivot;
        let threshold = options.pivot_threshold.clamp(0.0, 0.5);

        let nsn = self.supernodes();
        let mut pending: Vec<Option<Contribution>> = (0..nsn).map(|_| None).collect();
        let mut pos = vec![NONE; self.n];
        let mut nodes = Vec::with_capacity(nsn);
        let mut inertia = Inertia::default();
        let mut delayed_total = 0;
        let mut factor_entries = 0;
        // One front buffer for all fronts (large fresh allocations would be mapped and faulted in
        // anew for every front).
        let mut a: Vec<f64> = Vec::new();
        for s in 0..nsn {
            let children = &self.sn_children[self.sn_child_ptr[s]..self.sn_child_ptr[s + 1]];
            let own = self.sn_start[s]..self.sn_start[s + 1];
            let below = &self.sn_rows[self.sn_row_ptr[s]..self.sn_row_ptr[s + 1]];
            let mut vars = Vec::new();
            for &c in children {
                let cb = pending[c].as_ref().expect("children come first");
                vars.extend_from_slice(&cb.vars[..cb.delayed]);
            }
            let nfs = vars.len() + own.len();
            vars.extend(own.clone());
            vars.extend_from_slice(below);
            let m = vars.len();
            for (p, &g) in vars.iter().enumerate() {
                pos[g] = p;
            }

            a.clear();
            a.resize(m * m, 0.0);
            let add = |a: &mut [f64], i: usize, j: usize, v: f64| {
                let (i, j) = (i.max(j), i.min(j));
                a[j * m + i] += v;
            };
            for j in own.clone() {
                for &(i, slot) in &self.pentries[self.pcol_ptr[j]..self.pcol_ptr[j + 1]] {
                    add(&mut a, pos[i], pos[j], compressed[slot]);
                }
            }
            for &c in children {
                let cb = pending[c].take().expect("children come first");
                let mc = cb.vars.len();
                let map: Vec<usize> = cb.vars.iter().map(|&g| pos[g]).collect();
                for jb in 0..mc {
                    let col = &cb.a[jb * mc..(jb + 1) * mc];
                    for ib in jb..mc {
                        add(&mut a, map[ib], map[jb], col[ib]);
                    }
                }
            }

            let root = self.sn_parent[s] == NONE;
            let mut pivots = Vec::new();
            let stats: FrontStats =
                Front { m, nfs, a: &mut a }.factor(PivotRule { threshold, zero_tol, root }, &mut vars, &mut pivots);
            let p = stats.eliminated;
            inertia.negative += stats.negative;
            inertia.zero += stats.zero;
            inertia.positive += p - stats.negative - stats.zero;
            delayed_total += nfs - p;
            factor_entries += p * m - p * (p.saturating_sub(1)) / 2;

            for &g in &vars {
                pos[g] = NONE;
            }
            if !root {
                let mc = m - p;
                let mut cb = vec![0.0; mc * mc];
                for j in 0..mc {
                    cb[j * mc + j..(j + 1) * mc].copy_from_slice(&a[(p + j) * m + p + j..(p + j + 1) * m]);
                }
                pending[s] = Some(Contribution { vars: vars[p..].to_vec(), delayed: nfs - p, a: cb });
            }
            nodes.push(NodeFactor { vars, l: a[..p * m].to_vec(), pivots });
        }
        NumericLdl { nodes, scale, values: compressed, norm, inertia, delayed: delayed_total, factor_entries }
    }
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
        let n = symbolic.n;
        let mut y: Vec<f64> = (0..n).map(|i| rhs[symbolic.perm[i]]).collect();
        let mut local = Vec::new();
        for node in &self.nodes {
            let m = node.vars.len();
            local.clear();
            local.extend(node.vars.iter().map(|&g| y[g]));
            for t in 0..node.pivots.len() {
                let v = local[t];
                if v != 0.0 {
                    let col = &node.l[t * m..(t + 1) * m];
                    for i in t + 1..m {
                        local[i] -= col[i] * v;
                    }
                }
            }
            let mut t = 0;
            while t < node.pivots.len() {
                match node.pivots[t] {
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
            for (&g, &v) in node.vars.iter().zip(&local) {
                y[g] = v;
            }
        }
        for node in self.nodes.iter().rev() {
            let m = node.vars.len();
            local.clear();
            local.extend(node.vars.iter().map(|&g| y[g]));
            for t in (0..node.pivots.len()).rev() {
                let col = &node.l[t * m..(t + 1) * m];
                let s: f64 = col[t + 1..m].iter().zip(&local[t + 1..m]).map(|(l, x)| l * x).sum();
                local[t] -= s;
            }
            for (&g, &v) in node.vars.iter().zip(&local).take(node.pivots.len()) {
                y[g] = v;
            }
        }
        for (i, &v) in y.iter().enumerate() {
            rhs[symbolic.perm[i]] = v;
        }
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
    /// stops falling; returns the final backward error (of the equilibrated system) and the
    /// steps taken.
    pub fn solve(
        &self,
        symbolic: &SymbolicLdl,
        rhs: &mut [f64],
        max_refinement: usize,
        tolerance: f64,
    ) -> (f64, usize) {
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
