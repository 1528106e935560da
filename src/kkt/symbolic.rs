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
    /// `perm_inv[old] = new`.
    pub(super) perm_inv: Vec<usize>,
    /// Entries of the permuted lower triangle by permuted column: pointers ...
    pub(super) pcol_ptr: Vec<usize>,
    /// ... permuted row (>= column) and compressed slot of each.
    pub(super) pentries: Vec<(usize, usize)>,
    /// First permuted column of each supernode, and `n` at the end.
    pub(super) sn_start: Vec<usize>,
    /// Parent supernode ([`NONE`] for a root); children come before parents.
    pub(super) sn_parent: Vec<usize>,
    /// Children of each supernode: pointers ...
    pub(super) sn_child_ptr: Vec<usize>,
    /// ... and indices.
    pub(super) sn_children: Vec<usize>,
    /// Row structure below each supernode's columns (permuted, ascending): pointers ...
    pub(super) sn_row_ptr: Vec<usize>,
    /// ... and rows.
    pub(super) sn_rows: Vec<usize>,
}

impl SymbolicLdl {
    /// Analyses the pattern of a symmetric matrix of order `n` given by 0-based triplets; an entry
    /// and its mirror image are the same entry, and duplicates are summed.
    pub fn analyse(n: usize, rows: &[usize], cols: &[usize]) -> Result<Self, KktError> {
        if rows.len() != cols.len() {
            return Err(KktError::LengthMismatch { rows: rows.len(), cols: cols.len() });
        }
        for (entry, (&row, &col)) in rows.iter().zip(cols).enumerate() {
            if row >= n || col >= n {
                return Err(KktError::IndexOutOfRange { entry, row, col, n });
            }
        }
        let (col_ptr, row_idx, slot) = compress_lower(n, rows, cols);

        // AMD on the pattern of A + A^T, given as the strict upper triangle.
        let (up_ptr, up_idx) = transpose_strict(n, &col_ptr, &row_idx, |i| i);
        let mut perm = vec![0usize; n];
        let mut perm_inv = vec![0usize; n];
        if n > 0 {
            let pattern = SymbolicSparseColMatRef::new_unsorted_checked(n, n, &up_ptr, None, &up_idx);
            let req = amd::order_maybe_unsorted_scratch::<usize>(n, up_idx.len());
            let mut buffer = MemBuffer::new(req);
            amd::order_maybe_unsorted(
                &mut perm,
                &mut perm_inv,
                pattern,
                amd::Control::default(),
                MemStack::new(&mut buffer),
            )
            .map_err(|e| KktError::Ordering(format!("{e:?}")))?;
        }

        // Elimination tree and column counts of the permuted matrix, then a postorder of the
        // tree composed into the permutation (the tree and counts relabelled alike).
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

        // Supernodes: column j joins j-1's when j-1's only path up is j and its structure is j's
        // plus j itself.
        let mut sn_start = Vec::new();
        let mut sn_of = vec![0usize; n];
        for j in 0..n {
            let joins = j > 0 && parent[j - 1] == j && counts[j - 1] == counts[j] + 1;
            if !joins {
                sn_start.push(j);
            }
            sn_of[j] = sn_start.len() - 1;
        }
        let nsn = sn_start.len();
        sn_start.push(n);
        let sn_parent: Vec<usize> = (0..nsn)
            .map(|s| {
                let last = sn_start[s + 1] - 1;
                if parent[last] == NONE {
                    NONE
                } else {
                    sn_of[parent[last]]
                }
            })
            .collect();
        let mut sn_child_ptr = vec![0usize; nsn + 1];
        for &p in &sn_parent {
            if p != NONE {
                sn_child_ptr[p + 1] += 1;
            }
        }
        for s in 0..nsn {
            sn_child_ptr[s + 1] += sn_child_ptr[s];
        }
        let mut fill = sn_child_ptr.clone();
        let mut sn_children = vec![0usize; sn_child_ptr[nsn]];
        for (s, &p) in sn_parent.iter().enumerate() {
            if p != NONE {
                sn_children[fill[p]] = s;
                fill[p] += 1;
            }
        }

        // Row structures, children before parents.
        let mut sn_row_ptr = vec![0usize];
        let mut sn_rows: Vec<usize> = Vec::new();
        let mut mark = vec![NONE; n];
        let mut rows_s = Vec::new();
        for s in 0..nsn {
            let last = sn_start[s + 1] - 1;
            rows_s.clear();
            for j in sn_start[s]..=last {
                for &(i, _) in &pentries[pcol_ptr[j]..pcol_ptr[j + 1]] {
                    if i > last && mark[i] != s {
                        mark[i] = s;
                        rows_s.push(i);
                    }
                }
            }
            for &c in &sn_children[sn_child_ptr[s]..sn_child_ptr[s + 1]] {
                for &i in &sn_rows[sn_row_ptr[c]..sn_row_ptr[c + 1]] {
                    if i > last && mark[i] != s {
                        mark[i] = s;
                        rows_s.push(i);
                    }
                }
            }
            rows_s.sort_unstable();
            sn_rows.extend_from_slice(&rows_s);
            sn_row_ptr.push(sn_rows.len());
        }

        Ok(SymbolicLdl {
            n,
            nz: rows.len(),
            col_ptr,
            row_idx,
            slot,
            perm,
            perm_inv,
            pcol_ptr,
            pentries,
            sn_start,
            sn_parent,
            sn_child_ptr,
            sn_children,
            sn_row_ptr,
            sn_rows,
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
            for s in self.col_ptr[c]..self.col_ptr[c + 1] {
                let r = self.row_idx[s];
                let v = values[s];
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
