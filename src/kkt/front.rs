//! The dense kernel of the multifrontal factorisation: a partial LDL^T of one frontal matrix with
//! symmetric threshold pivoting among its fully summed variables (1x1 pivots, or 2x2 pivots by
//! the Duff-Reid test), delaying the variables no acceptable pivot can be found for. Only the
//! lower triangle of the front (column-major, square) is stored and kept up to date; the update
//! of the contribution block is one rank-`p` product by faer at the end.

use faer::linalg::matmul::triangular::{matmul, BlockStructure};
use faer::{Accum, MatMut, MatRef, Par};

/// One pivot block of D, stored inverted.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum Pivot {
    /// A 1x1 pivot: `1/d` (0 for a zero pivot of a singular matrix).
    One(f64),
    /// A 2x2 pivot `[a b; b c]`, stored as its inverse `[p q; q r]`.
    Two { p: f64, q: f64, r: f64 },
}

/// What a partial factorisation did.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub(super) struct FrontStats {
    /// Pivots eliminated (a 2x2 block counts 2).
    pub eliminated: usize,
    /// Negative eigenvalues of the eliminated D blocks.
    pub negative: usize,
    /// Zero pivots (only in a root front, for a singular matrix).
    pub zero: usize,
}

/// A frontal matrix: order `m`, the first `nfs` variables fully summed; lower triangle
/// column-major with leading dimension `m`.
pub(super) struct Front<'a> {
    pub m: usize,
    pub nfs: usize,
    pub a: &'a mut [f64],
}

/// The pivoting rule for one front.
#[derive(Debug, Clone, Copy)]
pub(super) struct PivotRule {
    /// Threshold u of the stability test (0 accepts any non-zero pivot).
    pub threshold: f64,
    /// A pivot (or 2x2 determinant relative to its largest entry) at most this is zero.
    pub zero_tol: f64,
    /// Whether every fully summed variable must be eliminated here (a root front).
    pub root: bool,
}

enum Choice {
    One(usize),
    Two(usize, usize),
}

impl Front<'_> {
    #[inline]
    fn at(&self, i: usize, j: usize) -> f64 {
        if i >= j {
            self.a[j * self.m + i]
        } else {
            self.a[i * self.m + j]
        }
    }

    /// Largest |a(i, c)| over live rows `i >= k`, skipping `c` and `skip`.
    fn col_max(&self, k: usize, c: usize, skip: usize) -> f64 {
        let mut best = 0.0f64;
        for i in k..c {
            if i != skip {
                best = best.max(self.a[i * self.m + c].abs());
            }
        }
        for i in c + 1..self.m {
            if i != skip {
                best = best.max(self.a[c * self.m + i].abs());
            }
        }
        best
    }

    /// The first acceptable pivot among the fully summed variables `k..nfs`. With `failed`,
    /// variables marked there are skipped and those that fail are marked (a variable's tests can
    /// only change once an elimination updates its column; the caller clears its mark then).
    fn choose(&self, k: usize, u: f64, zero_tol: f64, mut failed: Option<&mut [bool]>) -> Option<Choice> {
        for c in k..self.nfs {
            if let Some(failed) = failed.as_deref_mut() {
                if failed[c] {
                    continue;
                }
                // Marked now; an accepted pivot is moved to k and its mark no longer read.
                failed[c] = true;
            }
            let dcc = self.at(c, c).abs();
            let gamma = self.col_max(k, c, usize::MAX);
            if dcc > zero_tol && dcc >= u * gamma {
                return Some(Choice::One(c));
            }
            // The partner: the largest entry of column c among the fully summed rows.
            let mut r = usize::MAX;
            let mut arc = 0.0f64;
            for i in k..self.nfs {
                if i != c && self.at(i, c).abs() > arc {
                    arc = self.at(i, c).abs();
                    r = i;
                }
            }
            if r == usize::MAX {
                continue;
            }
            let (acc, arr, brc) = (self.at(c, c), self.at(r, r), self.at(r, c));
            let det = acc * arr - brc * brc;
            let scale = acc.abs().max(arr.abs()).max(brc.abs());
            if det.abs() <= zero_tol * scale {
                continue;
            }
            let gc = self.col_max(k, c, r);
            let gr = self.col_max(k, r, c);
            // Duff-Reid: |D^{-1}| [gc; gr] <= [1/u; 1/u].
            if u * (arr.abs() * gc + brc.abs() * gr) <= det.abs() && u * (brc.abs() * gc + acc.abs() * gr) <= det.abs()
            {
                return Some(Choice::Two(c, r));
            }
        }
        None
    }

    /// Symmetric exchange of variables p and q in the lower triangle (also the rows of the
    /// columns already eliminated).
    fn swap(&mut self, p: usize, q: usize, order: &mut [usize]) {
        if p == q {
            return;
        }
        let (p, q) = (p.min(q), p.max(q));
        let m = self.m;
        order.swap(p, q);
        self.a.swap(p * m + p, q * m + q);
        for j in 0..p {
            self.a.swap(j * m + p, j * m + q);
        }
        for i in p + 1..q {
            self.a.swap(p * m + i, i * m + q);
        }
        for i in q + 1..m {
            self.a.swap(p * m + i, q * m + i);
        }
    }

    /// Factorises as many fully summed variables as the rule allows, permuting `order` (the
    /// front's variables) alike, and appends the pivots. On return columns `0..eliminated` hold
    /// L (unit diagonal implied, zero inside 2x2 blocks) and the trailing block holds the
    /// Schur complement, delayed variables first.
    pub fn factor(&mut self, rule: PivotRule, order: &mut [usize], pivots: &mut Vec<Pivot>) -> FrontStats {
        let m = self.m;
        let nfs = self.nfs;
        let mut stats = FrontStats::default();
        let mut k = 0;
        let mut l = vec![0.0; 2 * m];
        let mut failed = vec![false; nfs];
        while k < nfs {
            let mut choice = self.choose(k, rule.threshold, rule.zero_tol, Some(&mut failed));
            if choice.is_none() && rule.root {
                choice = self.choose(k, 0.0, rule.zero_tol, None);
            }
            match choice {
                Some(Choice::One(c)) => {
                    self.swap(k, c, order);
                    failed.swap(k, c);
                    let d = self.a[k * m + k];
                    let inv = 1.0 / d;
                    for (li, ai) in l[k + 1..m].iter_mut().zip(&self.a[k * m + k + 1..(k + 1) * m]) {
                        *li = ai * inv;
                    }
                    for (j, stale) in failed.iter_mut().enumerate().skip(k + 1) {
                        let w = self.a[k * m + j];
                        if w != 0.0 {
                            *stale = false;
                            let col = &mut self.a[j * m..(j + 1) * m];
                            for (x, li) in col[j..].iter_mut().zip(&l[j..m]) {
                                *x -= li * w;
                            }
                        }
                    }
                    self.a[k * m + k + 1..(k + 1) * m].copy_from_slice(&l[k + 1..m]);
                    pivots.push(Pivot::One(inv));
                    stats.negative += usize::from(d < 0.0);
                    k += 1;
                }
                Some(Choice::Two(c, r)) => {
                    self.swap(k, c, order);
                    failed.swap(k, c);
                    // r moved to c if it was at k.
                    let r = if r == k { c } else { r };
                    self.swap(k + 1, r, order);
                    failed.swap(k + 1, r);
                    let (a, b, cc) = (self.a[k * m + k], self.a[k * m + k + 1], self.a[(k + 1) * m + k + 1]);
                    let det = a * cc - b * b;
                    let (p, q, rr) = (cc / det, -b / det, a / det);
                    for i in k + 2..m {
                        let (x, y) = (self.a[k * m + i], self.a[(k + 1) * m + i]);
                        l[i] = x * p + y * q;
                        l[m + i] = x * q + y * rr;
                    }
                    for (j, stale) in failed.iter_mut().enumerate().skip(k + 2) {
                        let (w0, w1) = (self.a[k * m + j], self.a[(k + 1) * m + j]);
                        if w0 != 0.0 || w1 != 0.0 {
                            *stale = false;
                        }
                        let col = &mut self.a[j * m..(j + 1) * m];
                        for i in j..m {
                            col[i] -= l[i] * w0 + l[m + i] * w1;
                        }
                    }
                    self.a[k * m + k + 1] = 0.0;
                    self.a[k * m + k + 2..(k + 1) * m].copy_from_slice(&l[k + 2..m]);
                    self.a[(k + 1) * m + k + 2..(k + 2) * m].copy_from_slice(&l[m + k + 2..2 * m]);
                    pivots.push(Pivot::Two { p, q, r: rr });
                    pivots.push(Pivot::Two { p, q, r: rr });
                    // Eigenvalue signs of [a b; b c]: det < 0 one of each; else both the trace's.
                    stats.negative += if det < 0.0 {
                        1
                    } else if a + cc < 0.0 {
                        2
                    } else {
                        0
                    };
                    k += 2;
                }
                None if rule.root => {
                    // Nothing left but (numerically) zero pivots: the matrix is singular.
                    while k < nfs {
                        self.a[k * m + k + 1..(k + 1) * m].fill(0.0);
                        pivots.push(Pivot::One(0.0));
                        stats.zero += 1;
                        k += 1;
                    }
                }
                None => break,
            }
        }
        stats.eliminated = k;
        self.update_contribution(k, pivots);
        stats
    }

    /// Contribution block (variables `nfs..m`) -= L21 D L21^T over the `p` eliminated pivots.
    fn update_contribution(&mut self, p: usize, pivots: &[Pivot]) {
        let m = self.m;
        let nfs = self.nfs;
        let mc = m - nfs;
        if p == 0 || mc == 0 {
            return;
        }
        let first = pivots.len() - p;
        // W = L21 D, from L21 and the inverted pivots (D = inverse of the stored block).
        let mut w = vec![0.0; mc * p];
        let mut t = 0;
        while t < p {
            match pivots[first + t] {
                Pivot::One(inv) => {
                    let d = if inv == 0.0 { 0.0 } else { 1.0 / inv };
                    for i in 0..mc {
                        w[t * mc + i] = self.a[t * m + nfs + i] * d;
                    }
                    t += 1;
                }
                Pivot::Two { p: ip, q: iq, r: ir } => {
                    let det = ip * ir - iq * iq;
                    let (a, b, c) = (ir / det, -iq / det, ip / det);
                    for i in 0..mc {
                        let (x, y) = (self.a[t * m + nfs + i], self.a[(t + 1) * m + nfs + i]);
                        w[t * mc + i] = x * a + y * b;
                        w[(t + 1) * mc + i] = x * b + y * c;
                    }
                    t += 2;
                }
            }
        }
        let (left, right) = self.a.split_at_mut(nfs * m);
        let l21 = MatRef::from_column_major_slice_with_stride(&left[nfs..], mc, p, m);
        let w = MatRef::from_column_major_slice_with_stride(&w, mc, p, mc);
        let cb = MatMut::from_column_major_slice_with_stride_mut(&mut right[nfs..], mc, mc, m);
        matmul(
            cb,
            BlockStructure::TriangularLower,
            Accum::Add,
            l21,
            BlockStructure::Rectangular,
            w.transpose(),
            BlockStructure::Rectangular,
            -1.0,
            Par::Seq,
        );
    }
}
