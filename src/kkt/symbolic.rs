//! The symbolic analysis of a sparse symmetric matrix given as triplets: duplicates summed into a
//! compressed lower triangle, a fill-reducing order (faer's AMD), the elimination tree and column
//! counts of the permuted matrix (faer's symbolic Cholesky), a postorder, and the supernodes of the
//! multifrontal factorisation with the row structure of each. It depends on the pattern only, so
//! one analysis serves every factorisation of a solve.

use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::sparse::linalg::amd;
use faer::sparse::linalg::cholesky::simplicial;
use faer::sparse::SymbolicSparseColMatRef;
use thiserror::Error;

/// Marks "no such node" (a root's parent).
pub(super) const NONE: usize = usize::MAX;

/// Which variables the ordering pairs (so that each can be a 2x2 pivot with its partner).
#[derive(Debug, Clone, Copy)]
pub enum Pairing<'a> {
    /// None: AMD on the pattern alone.
    None,
    /// Those whose diagonal, with these values (one per triplet) and after equilibration, is
    /// small against their row (the constraint rows of a KKT matrix, but at an iterate near the
    /// optimum also the variables without curvature). Values of the wrong length pair none.
    WeakDiagonal(&'a [f64]),
    /// The last `rows` variables: the constraint rows of a KKT matrix of Ipopt, whose augmented
    /// system orders the primal variables and slacks first and the multipliers last. Partners
    /// are chosen by these values (one per triplet; of the wrong length, no pairs).
    Constraints {
        /// The matrix whose entries choose the partners.
        values: &'a [f64],
        /// How many trailing rows are constraint rows (capped at the order).
        rows: usize,
    },
}

/// Why a pattern cannot be analysed.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
pub enum KktError {
    /// Row and column index arrays of different lengths.
    #[error("{rows} row indices but {cols} column indices")]
    LengthMismatch {
        /// Number of row indices.
        rows: usize,
        /// Number of column indices.
        cols: usize,
    },
    /// A triplet outside the matrix.
    #[error("entry {entry} at ({row}, {col}) lies outside a matrix of order {n}")]
    IndexOutOfRange {
        /// Position of the triplet.
        entry: usize,
        /// Its row (0-based).
        row: usize,
        /// Its column (0-based).
        col: usize,
        /// Order of the matrix.
        n: usize,
    },
    /// faer's ordering failed (it only fails on allocation).
    #[error("the fill-reducing ordering failed: {0}")]
    Ordering(String),
}

/// The pattern-only part of an LDL^T factorisation, computed once per pattern.
#[derive(Debug, Clone)]
pub struct SymbolicLdl {
    /// Order of the matrix.
    pub(super) n: usize,
    /// Number of triplets the analysis was made for.
    pub(super) nz: usize,
    /// Compressed lower triangle in the caller's order: column pointers ...
    pub(super) col_ptr: Vec<usize>,
    /// ... and row indices (row >= column), unsorted within a column.
    pub(super) row_idx: Vec<usize>,
    /// For each triplet, its slot in the compressed values.
    pub(super) slot: Vec<usize>,
    /// `perm[new] = old`: the elimination order.
    pub(super) perm: Vec<usize>,
    /// Entries of the permuted lower triangle by permuted column: pointers ...
    pub(super) pcol_ptr: Vec<usize>,
    /// ... permuted row (>= column) and compressed slot of each.
    pub(super) pentries: Vec<(usize, usize)>,
    /// First permuted column of each supernode, and `n` at the end.
    pub(super) sn_start: Vec<usize>,
    /// Parent supernode ([`NONE`] for a root); children come before parents.
    pub(super) sn_parent: Vec<usize>,
    /// Number of children of each supernode.
    pub(super) sn_child_count: Vec<usize>,
    /// Which subtrees two threads can factorise side by side.
    pub(super) schedule: Schedule,
    /// Row structure below each supernode's columns (permuted, ascending): pointers ...
    pub(super) sn_row_ptr: Vec<usize>,
    /// ... and rows.
    pub(super) sn_rows: Vec<usize>,
}

impl SymbolicLdl {
    /// Analyses the pattern of a symmetric matrix of order `n` given by 0-based triplets; an entry
    /// and its mirror image are the same entry, and duplicates are summed. `pairing` says which
    /// variables need a partner (see [`Pairing`]); each is paired with a variable of one of its
    /// largest off-diagonal entries (after equilibration), a pair is ordered as one node and kept
    /// in one supernode, so that it can become a 2x2 pivot without delaying either.
    pub fn analyse(n: usize, rows: &[usize], cols: &[usize], pairing: Pairing<'_>) -> Result<Self, KktError> {
        if rows.len() != cols.len() {
            return Err(KktError::LengthMismatch { rows: rows.len(), cols: cols.len() });
        }
        for (entry, (&row, &col)) in rows.iter().zip(cols).enumerate() {
            if row >= n || col >= n {
                return Err(KktError::IndexOutOfRange { entry, row, col, n });
            }
        }
        let (col_ptr, row_idx, slot) = compress_lower(n, rows, cols);
        let (values, constraints) = match pairing {
            Pairing::None => (None, None),
            Pairing::WeakDiagonal(v) => (Some(v), None),
            Pairing::Constraints { values, rows } => (Some(values), Some(rows.min(n))),
        };
        let (partner, weak) = match values {
            Some(v) if v.len() == rows.len() => {
                let mut compressed = vec![0.0; row_idx.len()];
                for (&s, &x) in slot.iter().zip(v) {
                    compressed[s] += x;
                }
                equilibrate(n, &col_ptr, &row_idx, &mut compressed);
                let weak: Vec<bool> = match constraints {
                    Some(m) => (0..n).map(|i| i >= n - m).collect(),
                    None => weak_diagonals(n, &col_ptr, &row_idx, &compressed),
                };
                (weak_pairs(n, &col_ptr, &row_idx, &compressed, &weak), weak)
            }
            _ => (vec![NONE; n], vec![false; n]),
        };
        let perm = paired_amd(n, &col_ptr, &row_idx, &partner, &weak)?;
        let mut perm_inv = vec![0usize; n];
        for (new, &old) in perm.iter().enumerate() {
            perm_inv[old] = new;
        }

        // Elimination tree and column counts of the permuted matrix, then a postorder of the
        // tree composed into the permutation (the tree and counts relabelled alike). A pair's
        // first member has the second as parent, and the postorder keeps them adjacent.
        let (etree, counts) = etree_and_counts(n, &col_ptr, &row_idx, &perm_inv);
        let post = postorder(&etree);
        let perm: Vec<usize> = post.iter().map(|&p| perm[p]).collect();
        let mut post_inv = vec![0; n];
        for (new, &old) in post.iter().enumerate() {
            post_inv[old] = new;
        }
        let parent: Vec<usize> =
            post.iter().map(|&p| if etree[p] == NONE { NONE } else { post_inv[etree[p]] }).collect();
        let counts: Vec<usize> = post.iter().map(|&p| counts[p]).collect();
        for (new, &old) in perm.iter().enumerate() {
            perm_inv[old] = new;
        }

        // The permuted lower triangle by column, with each entry's compressed slot.
        let mut pcol_ptr = vec![0usize; n + 1];
        for c in 0..n {
            for &r in &row_idx[col_ptr[c]..col_ptr[c + 1]] {
                pcol_ptr[perm_inv[r].min(perm_inv[c]) + 1] += 1;
            }
        }
        for j in 0..n {
            pcol_ptr[j + 1] += pcol_ptr[j];
        }
        let mut next = pcol_ptr.clone();
        let mut pentries = vec![(0, 0); row_idx.len()];
        for c in 0..n {
            for s in col_ptr[c]..col_ptr[c + 1] {
                let (a, b) = (perm_inv[row_idx[s]], perm_inv[c]);
                let (i, j) = (a.max(b), a.min(b));
                pentries[next[j]] = (i, s);
                next[j] += 1;
            }
        }

        // Fundamental supernodes: column j joins j-1's when j is j-1's parent and j-1's structure
        // is j's plus j itself; a pair always joins (its first member's structure is then held
        // as explicit zeros).
        let mut sn_start = Vec::new();
        for j in 0..n {
            let paired = j > 0 && partner[perm[j]] == perm[j - 1];
            let joins = j > 0 && parent[j - 1] == j && (counts[j - 1] == counts[j] + 1 || paired);
            if !joins {
                sn_start.push(j);
            }
        }
        sn_start.push(n);
        let supernodes = Supernodes::fundamental(&sn_start, &parent, &pcol_ptr, &pentries).amalgamated();
        let schedule = Schedule::two_threads(&supernodes);

        Ok(SymbolicLdl {
            n,
            nz: rows.len(),
            col_ptr,
            row_idx,
            slot,
            perm,
            pcol_ptr,
            pentries,
            sn_start: supernodes.start,
            sn_parent: supernodes.parent,
            sn_child_count: supernodes.child_ptr.windows(2).map(|w| w[1] - w[0]).collect(),
            schedule,
            sn_row_ptr: supernodes.row_ptr,
            sn_rows: supernodes.rows,
        })
    }

    /// Order of the matrix.
    pub fn order(&self) -> usize {
        self.n
    }

    /// Number of triplets the pattern was given as.
    pub fn triplets(&self) -> usize {
        self.nz
    }

    /// Number of distinct entries in the lower triangle.
    pub fn lower_entries(&self) -> usize {
        self.row_idx.len()
    }

    /// Number of supernodes.
    pub fn supernodes(&self) -> usize {
        self.sn_parent.len()
    }

    /// Number of subtrees of the supernodal tree the factorisation hands to two threads (0 for a
    /// factorisation on one thread: a small or thin tree).
    pub fn parallel_subtrees(&self) -> usize {
        self.schedule.root_of.len()
    }

    /// Entries of the factor L (diagonal included) if no pivot is delayed.
    pub fn predicted_factor_entries(&self) -> usize {
        (0..self.supernodes())
            .map(|s| {
                let w = self.sn_start[s + 1] - self.sn_start[s];
                let below = self.sn_row_ptr[s + 1] - self.sn_row_ptr[s];
                w * (w + 1) / 2 + w * below
            })
            .sum()
    }

    /// Floating-point operations of the factorisation if no pivot is delayed: per supernode of
    /// `w` pivot columns over `b` rows below, the dense partial LDL^T of its front
    /// (`w^3/3 + w^2 b + w b^2` multiply-adds, two operations each).
    pub fn predicted_flops(&self) -> f64 {
        (0..self.supernodes())
            .map(|s| {
                let w = (self.sn_start[s + 1] - self.sn_start[s]) as f64;
                let b = (self.sn_row_ptr[s + 1] - self.sn_row_ptr[s]) as f64;
                2.0 * (w * w * w / 3.0 + w * w * b + w * b * b)
            })
            .sum()
    }

    /// Sums triplet values into the compressed lower triangle (caller's order).
    pub(super) fn compress_values(&self, values: &[f64], out: &mut Vec<f64>) {
        out.clear();
        out.resize(self.row_idx.len(), 0.0);
        for (&s, &v) in self.slot.iter().zip(values) {
            out[s] += v;
        }
    }

    /// `y = A x` for the symmetric matrix whose compressed lower triangle holds `values`.
    pub(super) fn multiply(&self, values: &[f64], x: &[f64], y: &mut [f64]) {
        y.fill(0.0);
        for c in 0..self.n {
            let xc = x[c];
            let mut acc = 0.0;
            let range = self.col_ptr[c]..self.col_ptr[c + 1];
            for (&r, &v) in self.row_idx[range.clone()].iter().zip(&values[range]) {
                y[r] += v * xc;
                if r != c {
                    acc += v * x[r];
                }
            }
            y[c] += acc;
        }
    }
}

/// The compressed lower triangle (column pointers, rows, and each triplet's slot).
fn compress_lower(n: usize, rows: &[usize], cols: &[usize]) -> (Vec<usize>, Vec<usize>, Vec<usize>) {
    let lower = |k: usize| (rows[k].max(cols[k]), rows[k].min(cols[k]));
    let mut count = vec![0usize; n + 1];
    for k in 0..rows.len() {
        count[lower(k).1 + 1] += 1;
    }
    for j in 0..n {
        count[j + 1] += count[j];
    }
    // Triplets bucketed by column, then deduplicated per column with a marker.
    let mut by_col = vec![0usize; rows.len()];
    let mut next = count.clone();
    for k in 0..rows.len() {
        let c = lower(k).1;
        by_col[next[c]] = k;
        next[c] += 1;
    }
    let mut col_ptr = vec![0usize; n + 1];
    let mut row_idx = Vec::with_capacity(rows.len());
    let mut slot = vec![0usize; rows.len()];
    let mut seen = vec![NONE; n];
    for c in 0..n {
        for &k in &by_col[count[c]..count[c + 1]] {
            let r = lower(k).0;
            if seen[r] == NONE || seen[r] < col_ptr[c] {
                seen[r] = row_idx.len();
                row_idx.push(r);
            }
            slot[k] = seen[r];
        }
        col_ptr[c + 1] = row_idx.len();
    }
    (col_ptr, row_idx, slot)
}

/// The strict upper triangle (column `max`, row `min`) of the compressed lower triangle, with
/// indices mapped through `map`.
fn transpose_strict(
    n: usize,
    col_ptr: &[usize],
    row_idx: &[usize],
    map: impl Fn(usize) -> usize,
) -> (Vec<usize>, Vec<usize>) {
    let mut ptr = vec![0usize; n + 1];
    for c in 0..n {
        for &r in &row_idx[col_ptr[c]..col_ptr[c + 1]] {
            if r != c {
                ptr[map(r).max(map(c)) + 1] += 1;
            }
        }
    }
    for j in 0..n {
        ptr[j + 1] += ptr[j];
    }
    let mut next = ptr.clone();
    let mut idx = vec![0usize; ptr[n]];
    for c in 0..n {
        for &r in &row_idx[col_ptr[c]..col_ptr[c + 1]] {
            if r != c {
                let (a, b) = (map(r), map(c));
                let col = a.max(b);
                idx[next[col]] = a.min(b);
                next[col] += 1;
            }
        }
    }
    (ptr, idx)
}

/// Elimination tree (parent or [`NONE`]) and column counts of L for the matrix permuted by
/// `perm_inv`, from faer's symbolic Cholesky.
fn etree_and_counts(n: usize, col_ptr: &[usize], row_idx: &[usize], perm_inv: &[usize]) -> (Vec<usize>, Vec<usize>) {
    if n == 0 {
        return (Vec::new(), Vec::new());
    }
    let (ptr, idx) = transpose_strict(n, col_ptr, row_idx, |i| perm_inv[i]);
    let upper = SymbolicSparseColMatRef::new_unsorted_checked(n, n, &ptr, None, &idx);
    let mut etree = vec![0isize; n];
    let mut counts = vec![0usize; n];
    let req = StackReq::any_of(&[simplicial::prefactorize_symbolic_cholesky_scratch::<usize>(n, idx.len())]);
    let mut buffer = MemBuffer::new(req);
    simplicial::prefactorize_symbolic_cholesky(&mut etree, &mut counts, upper, MemStack::new(&mut buffer));
    let parent = etree.iter().map(|&p| if p < 0 { NONE } else { p as usize }).collect();
    (parent, counts)
}

/// A postorder of a forest given by parents: `post[new] = old`, children before parents and
/// each subtree contiguous.
fn postorder(parent: &[usize]) -> Vec<usize> {
    let n = parent.len();
    let mut head = vec![NONE; n];
    let mut next = vec![NONE; n];
    // Children lists in descending order so the walk visits them ascending.
    for j in (0..n).rev() {
        if parent[j] != NONE {
            next[j] = head[parent[j]];
            head[parent[j]] = j;
        }
    }
    let mut post = Vec::with_capacity(n);
    let mut stack = Vec::new();
    for root in (0..n).filter(|&j| parent[j] == NONE) {
        stack.push(root);
        while let Some(&top) = stack.last() {
            let child = head[top];
            if child == NONE {
                stack.pop();
                post.push(top);
            } else {
                head[top] = next[child];
                stack.push(child);
            }
        }
    }
    post
}

/// Scales a compressed lower triangle in place to S A S with every row's largest entry close to
/// 1 (a few sweeps of symmetric Ruiz equilibration) and returns S; an empty row keeps scale 1.
pub(super) fn equilibrate(n: usize, col_ptr: &[usize], row_idx: &[usize], values: &mut [f64]) -> Vec<f64> {
    const SWEEPS: usize = 4;
    let mut scale = vec![1.0; n];
    let mut factor = vec![0.0f64; n];
    let mut largest = vec![0.0f64; n];
    // Each pass applies the previous sweep's factors and finds the next sweep's maxima.
    let mut apply = false;
    for sweep in 0..=SWEEPS {
        largest.fill(0.0);
        for c in 0..n {
            let range = col_ptr[c]..col_ptr[c + 1];
            let entries = row_idx[range.clone()].iter().zip(&mut values[range]);
            // Rows are at least the column, so no later column reaches row c: its maximum can
            // be kept in a register and stored once.
            let mut column_max = 0.0f64;
            let mut visit = |r: usize, v: f64| {
                largest[r] = if v > largest[r] { v } else { largest[r] };
                column_max = if v > column_max { v } else { column_max };
            };
            if apply {
                let fc = factor[c];
                for (&r, value) in entries {
                    *value *= factor[r] * fc;
                    visit(r, value.abs());
                }
            } else {
                for (&r, value) in entries {
                    visit(r, value.abs());
                }
            }
            largest[c] = largest[c].max(column_max);
        }
        if sweep == SWEEPS {
            break;
        }
        for (f, &l) in factor.iter_mut().zip(&largest) {
            // Computed for every row and then selected, so that the loop vectorises.
            let inverse_root = 1.0 / l.sqrt();
            *f = if l > 0.0 && l.is_finite() { inverse_root } else { 1.0 };
        }
        for (s, f) in scale.iter_mut().zip(&factor) {
            *s *= f;
        }
        apply = true;
    }
    scale
}

/// Below this |diagonal| (of the equilibrated matrix, rows of size about 1) a variable is paired.
const WEAK_DIAGONAL: f64 = 1e-3;

/// The variables whose diagonal in an equilibrated matrix is below [`WEAK_DIAGONAL`].
fn weak_diagonals(n: usize, col_ptr: &[usize], row_idx: &[usize], values: &[f64]) -> Vec<bool> {
    let mut diag = vec![0.0f64; n];
    for c in 0..n {
        let range = col_ptr[c]..col_ptr[c + 1];
        for (&r, v) in row_idx[range.clone()].iter().zip(&values[range]) {
            if r == c {
                diag[c] += v.abs();
            }
        }
    }
    diag.iter().map(|&d| d < WEAK_DIAGONAL).collect()
}

/// Partners (or [`NONE`]) of the `weak` variables of an equilibrated matrix, each in turn taking
/// an unpaired variable of one of its largest off-diagonal entries.
fn weak_pairs(n: usize, col_ptr: &[usize], row_idx: &[usize], values: &[f64], weak: &[bool]) -> Vec<usize> {
    let mut degree = vec![0usize; n + 1];
    for c in 0..n {
        for &r in &row_idx[col_ptr[c]..col_ptr[c + 1]] {
            if r != c {
                degree[r + 1] += 1;
                degree[c + 1] += 1;
            }
        }
    }
    for i in 0..n {
        degree[i + 1] += degree[i];
    }
    let mut next = degree.clone();
    let mut adj = vec![(0usize, 0.0f64); degree[n]];
    for c in 0..n {
        for s in col_ptr[c]..col_ptr[c + 1] {
            let r = row_idx[s];
            if r != c {
                adj[next[r]] = (c, values[s].abs());
                next[r] += 1;
                adj[next[c]] = (r, values[s].abs());
                next[c] += 1;
            }
        }
    }
    let mut partner = vec![NONE; n];
    for i in 0..n {
        if partner[i] != NONE || !weak[i] {
            continue;
        }
        // Among the unpaired neighbours with an entry within a factor 10 of the largest, the one
        // of least degree (pairing with a dense column would make the pair dense).
        let neighbours = &adj[degree[i]..degree[i + 1]];
        let largest = neighbours.iter().filter(|(j, _)| partner[*j] == NONE).fold(0.0f64, |m, (_, v)| m.max(*v));
        let deg = |j: usize| degree[j + 1] - degree[j];
        let j = neighbours
            .iter()
            .filter(|(j, v)| partner[*j] == NONE && *v > 0.0 && *v >= 0.1 * largest)
            .min_by_key(|(j, _)| (weak[*j], deg(*j)))
            .map_or(NONE, |(j, _)| *j);
        if j != NONE {
            partner[i] = j;
            partner[j] = i;
        }
    }
    partner
}

/// AMD (faer's) on the graph with every pair contracted to one node, expanded so that a pair's
/// members are consecutive, the stronger diagonal first; `perm[new] = old`.
fn paired_amd(
    n: usize,
    col_ptr: &[usize],
    row_idx: &[usize],
    partner: &[usize],
    weak: &[bool],
) -> Result<Vec<usize>, KktError> {
    // Node of each variable: a pair is represented by its smaller index.
    let mut node_of = vec![NONE; n];
    let mut members: Vec<[usize; 2]> = Vec::new();
    for i in 0..n {
        if node_of[i] != NONE {
            continue;
        }
        let j = partner[i];
        node_of[i] = members.len();
        if j != NONE {
            node_of[j] = members.len();
        }
        members.push([i, j]);
    }
    let nn = members.len();
    // The contracted graph's strict upper triangle, deduplicated.
    let mut lists: Vec<Vec<usize>> = vec![Vec::new(); nn];
    for c in 0..n {
        for &r in &row_idx[col_ptr[c]..col_ptr[c + 1]] {
            let (a, b) = (node_of[r], node_of[c]);
            if a != b {
                lists[a.max(b)].push(a.min(b));
            }
        }
    }
    let mut ptr = vec![0usize];
    let mut idx = Vec::new();
    for list in &mut lists {
        list.sort_unstable();
        list.dedup();
        idx.extend_from_slice(list);
        ptr.push(idx.len());
    }
    let mut order = vec![0usize; nn];
    let mut order_inv = vec![0usize; nn];
    if nn > 0 {
        let pattern = SymbolicSparseColMatRef::new_checked(nn, nn, &ptr, None, &idx);
        let req = amd::order_scratch::<usize>(nn, idx.len());
        let mut buffer = MemBuffer::new(req);
        amd::order(&mut order, &mut order_inv, pattern, amd::Control::default(), MemStack::new(&mut buffer))
            .map_err(|e| KktError::Ordering(format!("{e:?}")))?;
    }
    let mut perm = Vec::with_capacity(n);
    for &node in &order {
        let [i, j] = members[node];
        if j == NONE {
            perm.push(i);
        } else if weak[i] && !weak[j] {
            perm.extend([j, i]);
        } else {
            perm.extend([i, j]);
        }
    }
    Ok(perm)
}

/// Supernodes being built: first columns, parents, children, row structures.
struct Supernodes {
    start: Vec<usize>,
    parent: Vec<usize>,
    child_ptr: Vec<usize>,
    children: Vec<usize>,
    row_ptr: Vec<usize>,
    rows: Vec<usize>,
}

impl Supernodes {
    /// The supernodes with first columns `start` (and `n` at the end) of the elimination tree
    /// `parent` (postordered), with their row structures from the permuted lower triangle.
    fn fundamental(start: &[usize], parent: &[usize], pcol_ptr: &[usize], pentries: &[(usize, usize)]) -> Self {
        let n = parent.len();
        let nsn = start.len() - 1;
        let mut sn_of = vec![0usize; n];
        for s in 0..nsn {
            sn_of[start[s]..start[s + 1]].fill(s);
        }
        let sn_parent: Vec<usize> = (0..nsn)
            .map(|s| {
                let up = parent[start[s + 1] - 1];
                if up == NONE {
                    NONE
                } else {
                    sn_of[up]
                }
            })
            .collect();
        let (child_ptr, children) = children_lists(&sn_parent);
        let mut row_ptr = vec![0usize];
        let mut rows: Vec<usize> = Vec::new();
        let mut mark = vec![NONE; n];
        let mut rows_s = Vec::new();
        for s in 0..nsn {
            let last = start[s + 1] - 1;
            rows_s.clear();
            for j in start[s]..=last {
                for &(i, _) in &pentries[pcol_ptr[j]..pcol_ptr[j + 1]] {
                    if i > last && mark[i] != s {
                        mark[i] = s;
                        rows_s.push(i);
                    }
                }
            }
            for &c in &children[child_ptr[s]..child_ptr[s + 1]] {
                for &i in &rows[row_ptr[c]..row_ptr[c + 1]] {
                    if i > last && mark[i] != s {
                        mark[i] = s;
                        rows_s.push(i);
                    }
                }
            }
            rows_s.sort_unstable();
            rows.extend_from_slice(&rows_s);
            row_ptr.push(rows.len());
        }
        Supernodes { start: start.to_vec(), parent: sn_parent, child_ptr, children, row_ptr, rows }
    }

    /// Relaxed amalgamation: a supernode merges into its parent when its columns directly
    /// precede the parent's and the merged node is small or gains few explicit zeros (fewer,
    /// larger fronts: less overhead per front and more pivot candidates in each).
    fn amalgamated(self) -> Self {
        let nsn = self.parent.len();
        let mut start = self.start[..nsn].to_vec();
        let end: Vec<usize> = self.start[1..].to_vec();
        let width = |s: usize, start: &[usize]| end[s] - start[s];
        let below = |s: usize| self.row_ptr[s + 1] - self.row_ptr[s];
        let mut zeros = vec![0usize; nsn];
        let mut merged_into = vec![NONE; nsn];
        for s in 0..nsn {
            let p = self.parent[s];
            if p == NONE || end[s] != start[p] {
                continue;
            }
            let (ws, wp) = (width(s, &start), width(p, &start));
            let extra = ws * (wp + below(p)).saturating_sub(below(s));
            let total = ws + wp;
            let entries = total * (total + 1) / 2 + total * below(p);
            let fraction = (zeros[s] + zeros[p] + extra) as f64 / entries as f64;
            if total <= 4 || (total <= 16 && fraction < 0.5) || (total <= 48 && fraction < 0.1) {
                merged_into[s] = p;
                start[p] = start[s];
                zeros[p] += zeros[s] + extra;
            }
        }
        // Renumber the survivors (still children before parents).
        let mut new_id = vec![NONE; nsn];
        let mut kept = Vec::new();
        for s in 0..nsn {
            if merged_into[s] == NONE {
                new_id[s] = kept.len();
                kept.push(s);
            }
        }
        let survivor = |mut s: usize| {
            while merged_into[s] != NONE {
                s = merged_into[s];
            }
            s
        };
        let parent: Vec<usize> = kept
            .iter()
            .map(|&s| if self.parent[s] == NONE { NONE } else { new_id[survivor(self.parent[s])] })
            .collect();
        let mut new_start: Vec<usize> = kept.iter().map(|&s| start[s]).collect();
        new_start.push(*self.start.last().expect("n at the end"));
        let mut row_ptr = vec![0usize];
        let mut rows = Vec::new();
        for &s in &kept {
            rows.extend_from_slice(&self.rows[self.row_ptr[s]..self.row_ptr[s + 1]]);
            row_ptr.push(rows.len());
        }
        let (child_ptr, children) = children_lists(&parent);
        Supernodes { start: new_start, parent, child_ptr, children, row_ptr, rows }
    }
}

/// Below this much work (the sum over supernodes of width times front order squared) a
/// factorisation stays on one thread.
const PARALLEL_WORK: f64 = 5e5;

/// Disjoint subtrees of the supernodal tree (each contiguous in postorder) for two threads, the
/// rest of the tree left to the caller. Empty when the tree is too small or too thin to gain.
#[derive(Debug, Clone, Default)]
pub(super) struct Schedule {
    /// For each supernode, the subtree holding it ([`NONE`] above them all); empty if none.
    pub(super) subtree_of: Vec<usize>,
    /// Each subtree's root ...
    pub(super) root_of: Vec<usize>,
    /// ... and first supernode.
    pub(super) first_of: Vec<usize>,
    /// The subtrees each thread factorises.
    pub(super) bins: [Vec<usize>; 2],
}

impl Schedule {
    /// Splits the largest subtree into its children's, root by root, keeping the split whose
    /// estimated time (the work above the subtrees plus the larger of two bins filled largest
    /// first) is least; worthwhile only if that saves a fifth of the work.
    fn two_threads(sn: &Supernodes) -> Self {
        let nsn = sn.parent.len();
        let work: Vec<f64> = (0..nsn)
            .map(|s| {
                let w = (sn.start[s + 1] - sn.start[s]) as f64;
                let m = w + (sn.row_ptr[s + 1] - sn.row_ptr[s]) as f64;
                w * m * m
            })
            .collect();
        let mut subtree = work.clone();
        let mut first: Vec<usize> = (0..nsn).collect();
        for s in 0..nsn {
            let p = sn.parent[s];
            if p != NONE {
                subtree[p] += subtree[s];
                first[p] = first[p].min(first[s]);
            }
        }
        let total: f64 = work.iter().sum();
        if total < PARALLEL_WORK {
            return Schedule::default();
        }
        let bins_of = |roots: &mut Vec<usize>| {
            roots.sort_unstable_by(|a, b| subtree[*b].total_cmp(&subtree[*a]).then(a.cmp(b)));
            let mut bins: [Vec<usize>; 2] = [Vec::new(), Vec::new()];
            let mut load = [0.0f64; 2];
            for &r in roots.iter() {
                let b = usize::from(load[1] < load[0]);
                bins[b].push(r);
                load[b] += subtree[r];
            }
            let above = total - load[0] - load[1];
            (above + load[0].max(load[1]), bins)
        };
        let mut roots: Vec<usize> = (0..nsn).filter(|&s| sn.parent[s] == NONE).collect();
        let (mut best, mut best_bins) = bins_of(&mut roots);
        for _ in 0..64 {
            let Some(i) = roots.iter().position(|&r| sn.child_ptr[r + 1] > sn.child_ptr[r]) else {
                break;
            };
            let r = roots.remove(i);
            roots.extend_from_slice(&sn.children[sn.child_ptr[r]..sn.child_ptr[r + 1]]);
            let (estimate, bins) = bins_of(&mut roots);
            if estimate < best {
                (best, best_bins) = (estimate, bins);
            }
        }
        if best > 0.8 * total {
            return Schedule::default();
        }
        let mut schedule = Schedule { subtree_of: vec![NONE; nsn], ..Schedule::default() };
        for (b, bin) in best_bins.iter().enumerate() {
            for &r in bin {
                let t = schedule.root_of.len();
                schedule.subtree_of[first[r]..=r].fill(t);
                schedule.root_of.push(r);
                schedule.first_of.push(first[r]);
                schedule.bins[b].push(t);
            }
        }
        schedule
    }
}

/// Children lists (pointers, indices) of a forest given by parents.
fn children_lists(parent: &[usize]) -> (Vec<usize>, Vec<usize>) {
    let n = parent.len();
    let mut ptr = vec![0usize; n + 1];
    for &p in parent {
        if p != NONE {
            ptr[p + 1] += 1;
        }
    }
    for s in 0..n {
        ptr[s + 1] += ptr[s];
    }
    let mut fill = ptr.clone();
    let mut children = vec![0usize; ptr[n]];
    for (s, &p) in parent.iter().enumerate() {
        if p != NONE {
            children[fill[p]] = s;
            fill[p] += 1;
        }
    }
    (ptr, children)
}
