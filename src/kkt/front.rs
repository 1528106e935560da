//! The dense kernel of the multifrontal factorisation: a partial LDL^T of one frontal matrix with
//! symmetric threshold pivoting among its fully summed variables (1x1 pivots, or 2x2 pivots by
//! the Duff-Reid test), delaying the variables no acceptable pivot can be found for. Only the
//! lower triangle of the front (column-major, square) is stored. The fully summed columns are
//! taken in panels: pivots are searched and applied within a panel, and the rest of the front
//! (later panels and the contribution block) is updated by one product by faer per panel.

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

/// What one partial factorisation works with: the pivoting rule, the front's variables (permuted
/// with its rows), the pivots found (appended), and reusable buffers.
pub(super) struct FrontJob<'a> {
    pub rule: PivotRule,
    pub order: &'a mut [usize],
    pub pivots: &'a mut Vec<Pivot>,
    pub scratch: &'a mut FrontScratch,
}

/// Fully summed columns per panel of the blocked factorisation.
const PANEL: usize = 32;

/// Buffers a front's factorisation reuses from one front to the next.
#[derive(Debug, Clone, Default)]
pub(super) struct FrontScratch {
    /// The new L column(s) of a pivot.
    l: Vec<f64>,
    /// Which 1x1 and 2x2 pivot tests have failed since the variable's column last changed.
    failed: Vec<(bool, bool)>,
    /// L21 D of the contribution-block update.
    w: Vec<f64>,
}

/// The largest |x| of a slice (0 for none), in independent lanes so that it vectorises.
#[inline(always)]
fn abs_max(xs: &[f64]) -> f64 {
    let mut lanes = [0.0f64; 8];
    let mut chunks = xs.chunks_exact(8);
    for chunk in &mut chunks {
        for (m, x) in lanes.iter_mut().zip(chunk) {
            let v = x.abs();
            *m = if v > *m { v } else { *m };
        }
    }
    let mut best = chunks.remainder().iter().fold(0.0f64, |m, x| m.max(x.abs()));
    for m in lanes {
        best = best.max(m);
    }
    best
}

enum Choice {
    One(usize),
    Two(usize, usize),
}

impl Front<'_> {
    #[inline(always)]
    fn at(&self, i: usize, j: usize) -> f64 {
        if i >= j {
            self.a[j * self.m + i]
        } else {
            self.a[i * self.m + j]
        }
    }

    /// Largest |a(i, c)| over live rows `i >= k`, skipping `c` and `skip`.
    #[inline(always)]
    fn col_max(&self, k: usize, c: usize, skip: usize) -> f64 {
        let mut best = 0.0f64;
        for i in k..c {
            if i != skip {
                best = best.max(self.a[i * self.m + c].abs());
            }
        }
        let below = &self.a[c * self.m + c + 1..(c + 1) * self.m];
        if skip > c && skip < self.m {
            let cut = skip - c - 1;
            best.max(abs_max(&below[..cut])).max(abs_max(&below[cut + 1..]))
        } else {
            best.max(abs_max(below))
        }
    }

    /// An acceptable pivot among the fully summed variables `k..end`: the first 1x1 pivot that
    /// passes the threshold test, else the first 2x2 pivot (a variable with its largest fully
    /// summed off-diagonal entry) that passes the Duff-Reid test. With `failed`, variables whose
    /// 1x1 (`failed[c].0`) or 2x2 (`.1`) test has failed are skipped and those that fail are
    /// marked (a test can only change once an elimination updates the variable's column; the
    /// caller clears the marks then). A (numerically) zero diagonal fails without a scan.
    #[inline(always)]
    fn choose(
        &self,
        k: usize,
        end: usize,
        u: f64,
        zero_tol: f64,
        mut failed: Option<&mut [(bool, bool)]>,
    ) -> Option<Choice> {
        for c in k..end {
            if let Some(failed) = failed.as_deref_mut() {
                if failed[c].0 {
                    continue;
                }
                // Marked now; an accepted pivot is moved to k and its mark no longer read.
                failed[c].0 = true;
            }
            let dcc = self.at(c, c).abs();
            if dcc > zero_tol && dcc >= u * self.col_max(k, c, usize::MAX) {
                return Some(Choice::One(c));
            }
        }
        for c in k..end {
            if let Some(failed) = failed.as_deref_mut() {
                if failed[c].1 {
                    continue;
                }
                failed[c].1 = true;
            }
            // The partner: the largest entry of column c among the panel's rows.
            let mut r = usize::MAX;
            let mut arc = 0.0f64;
            for i in k..end {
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
    #[inline(always)]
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

    /// Factorises as many fully summed variables as the rule allows, permuting the job's `order`
    /// (the front's variables) alike, and appends the pivots. On return columns `0..eliminated` hold
    /// L (unit diagonal implied, zero inside 2x2 blocks) and the trailing block holds the
    /// Schur complement, delayed variables first.
    pub fn factor(&mut self, job: FrontJob<'_>) -> FrontStats {
        #[cfg(target_arch = "x86_64")]
        if std::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU has just been found to support AVX2.
            return unsafe { self.factor_avx2(job) };
        }
        self.factor_any_cpu(job)
    }

    /// [`Self::factor`] compiled for AVX2 (its loops then run four lanes wide).
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn factor_avx2(&mut self, job: FrontJob<'_>) -> FrontStats {
        self.factor_any_cpu(job)
    }

    /// [`Self::factor`] for whatever CPU the caller is compiled for.
    #[inline(always)]
    fn factor_any_cpu(&mut self, job: FrontJob<'_>) -> FrontStats {
        let FrontJob { rule, order, pivots, scratch } = job;
        let m = self.m;
        let nfs = self.nfs;
        let mut stats = FrontStats::default();
        let FrontScratch { l, failed, w } = scratch;
        l.clear();
        l.resize(2 * m, 0.0);
        failed.clear();
        failed.resize(nfs, (false, false));
        // Panels of fully summed columns: pivots are sought and rank-1 (2) updates applied within
        // the panel only; the rest of the front is brought up to date once per panel by one
        // matrix product. A panel whose remaining columns all fail grows by the next ones.
        let mut k = 0;
        let mut start = 0;
        let mut end = nfs.min(PANEL);
        loop {
            while k < end {
                let mut choice = self.choose(k, end, rule.threshold, rule.zero_tol, Some(failed));
                if choice.is_none() && rule.root && end == nfs {
                    choice = self.choose(k, end, 0.0, rule.zero_tol, None);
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
                        for (j, stale) in failed.iter_mut().enumerate().take(end).skip(k + 1) {
                            let w = self.a[k * m + j];
                            if w != 0.0 {
                                *stale = (false, false);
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
                        for (j, stale) in failed.iter_mut().enumerate().take(end).skip(k + 2) {
                            let (w0, w1) = (self.a[k * m + j], self.a[(k + 1) * m + j]);
                            if w0 != 0.0 || w1 != 0.0 {
                                *stale = (false, false);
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
                    None => break,
                }
            }
            self.update_trailing(start, k, end, pivots, w);
            start = k;
            if end == nfs {
                break;
            }
            end = (end + PANEL).min(nfs);
        }
        if rule.root {
            // Nothing left but (numerically) zero pivots: the matrix is singular.
            while k < nfs {
                self.a[k * m + k + 1..(k + 1) * m].fill(0.0);
                pivots.push(Pivot::One(0.0));
                stats.zero += 1;
                k += 1;
            }
        }
        stats.eliminated = k;
        stats
    }

    /// The trailing block (variables `end..m`) -= L21 D L21^T over the pivots `start..k` (the
    /// last `k - start` of `pivots`).
    #[inline(always)]
    fn update_trailing(&mut self, start: usize, k: usize, end: usize, pivots: &[Pivot], w: &mut Vec<f64>) {
        let m = self.m;
        let p = k - start;
        let mc = m - end;
        if p == 0 || mc == 0 {
            return;
        }
        let first = pivots.len() - p;
        // W = L21 D, from L21 and the inverted pivots (D = inverse of the stored block).
        // Written column after column, so nothing is zeroed first.
        w.clear();
        w.reserve(mc * p);
        let mut t = 0;
        while t < p {
            let column = |j: usize| &self.a[(start + j) * m + end..(start + j + 1) * m];
            match pivots[first + t] {
                Pivot::One(inv) => {
                    let d = if inv == 0.0 { 0.0 } else { 1.0 / inv };
                    w.extend(column(t).iter().map(|x| x * d));
                    t += 1;
                }
                Pivot::Two { p: ip, q: iq, r: ir } => {
                    let det = ip * ir - iq * iq;
                    let (a, b, c) = (ir / det, -iq / det, ip / det);
                    let (first_column, second_column) = (column(t), column(t + 1));
                    w.extend(first_column.iter().zip(second_column).map(|(x, y)| x * a + y * b));
                    w.extend(first_column.iter().zip(second_column).map(|(x, y)| x * b + y * c));
                    t += 2;
                }
            }
        }
        let (left, right) = self.a.split_at_mut(end * m);
        let l21 = MatRef::from_column_major_slice_with_stride(&left[start * m + end..], mc, p, m);
        let w = MatRef::from_column_major_slice_with_stride(w, mc, p, mc);
        let cb = MatMut::from_column_major_slice_with_stride_mut(&mut right[end..], mc, mc, m);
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
