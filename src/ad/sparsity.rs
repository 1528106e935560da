//! Sparsity bookkeeping for tapes: rows of bits (which inputs a value depends on, which inputs
//! interact in the Hessian) and the choice of Hessian seed directions.
//!
//! The seed choice uses two facts. First, the Hessian is symmetric, so an entry `(i, j)` is known
//! once column `i` or column `j` has been computed: only a vertex cover of the pattern's graph
//! needs seeding (every input with a structural diagonal, plus one end of each remaining edge),
//! which drops inputs the function is linear in. Second, several seeded columns can be summed
//! into one direction as long as every entry can still be read alone somewhere: in the row of
//! one of its two columns' directions where no other member of that direction is non-zero
//! (a greedy, symmetric variant of star coloring; e.g. the legs of a quadruped, which do not
//! interact, share directions).

/// A dense matrix of bits, one row per item, `words` 64-bit words per row.
#[derive(Clone, Debug)]
pub(crate) struct BitRows {
    words: usize,
    bits: Vec<u64>,
}

impl BitRows {
    /// `rows` empty rows able to hold `width` bits each.
    pub(crate) fn new(rows: usize, width: usize) -> BitRows {
        let words = width.div_ceil(64).max(1);
        BitRows { words, bits: vec![0; rows * words] }
    }

    /// Row `i` as words.
    pub(crate) fn row(&self, i: usize) -> &[u64] {
        &self.bits[i * self.words..(i + 1) * self.words]
    }

    /// Sets bit `j` of row `i`.
    pub(crate) fn set(&mut self, i: usize, j: usize) {
        self.bits[i * self.words + j / 64] |= 1 << (j % 64);
    }

    /// Clears bit `j` of row `i`.
    pub(crate) fn clear(&mut self, i: usize, j: usize) {
        self.bits[i * self.words + j / 64] &= !(1 << (j % 64));
    }

    /// Whether bit `j` of row `i` is set.
    pub(crate) fn get(&self, i: usize, j: usize) -> bool {
        self.bits[i * self.words + j / 64] & (1 << (j % 64)) != 0
    }

    /// Row `dst` |= `src` (given as words).
    pub(crate) fn or_row(&mut self, dst: usize, src: &[u64]) {
        for (d, s) in self.bits[dst * self.words..(dst + 1) * self.words].iter_mut().zip(src) {
            *d |= s;
        }
    }

    /// Row `dst` |= row `src` of the same matrix.
    pub(crate) fn or_own_row(&mut self, dst: usize, src: usize) {
        if dst != src {
            let (w, bits) = (self.words, &mut self.bits);
            for k in 0..w {
                bits[dst * w + k] |= bits[src * w + k];
            }
        }
    }
}

/// The set bits of a row, ascending.
pub(crate) fn ones(row: &[u64]) -> impl Iterator<Item = usize> + '_ {
    row.iter().enumerate().flat_map(|(k, &word)| {
        let mut w = word;
        std::iter::from_fn(move || {
            (w != 0).then(|| {
                let bit = w.trailing_zeros() as usize;
                w &= w - 1;
                k * 64 + bit
            })
        })
    })
}

/// Marks an input that gets no seed direction.
pub(crate) const UNSEEDED: u32 = u32::MAX;

/// Seed directions for a Hessian and where each of its entries is read.
pub(crate) struct HessianSeeds {
    /// Direction of each input, or [`UNSEEDED`].
    pub direction: Vec<u32>,
    /// Number of directions.
    pub num_directions: usize,
    /// Per direction, the inputs seeded in it.
    members: BitRows,
}

impl HessianSeeds {
    /// Seeds for the Hessian whose symmetric pattern (diagonal included) is `pattern`, one row
    /// per input (`n` inputs).
    pub(crate) fn new(pattern: &BitRows, n: usize) -> HessianSeeds {
        let degree: Vec<usize> = (0..n).map(|i| pattern.row(i).iter().map(|w| w.count_ones() as usize).sum()).collect();
        let mut seeded: Vec<bool> = (0..n).map(|i| pattern.get(i, i)).collect();
        for i in 0..n {
            for j in ones(pattern.row(i)).take_while(|&j| j < i) {
                if !seeded[i] && !seeded[j] {
                    let pick = if degree[j] > degree[i] { j } else { i };
                    seeded[pick] = true;
                }
            }
        }
        let mut order: Vec<usize> = (0..n).filter(|&i| seeded[i]).collect();
        order.sort_by_key(|&i| std::cmp::Reverse(degree[i]));
        let mut seeds = HessianSeeds { direction: vec![UNSEEDED; n], num_directions: 0, members: BitRows::new(n, n) };
        for &c in &order {
            let fits = |seeds: &mut HessianSeeds, k: usize| -> bool {
                seeds.direction[c] = k as u32;
                seeds.members.set(k, c);
                // Entries whose recovery can change: those of c, and those of the direction's
                // other members in rows c also touches.
                let mut ok = ones(pattern.row(c)).all(|r| seeds.readable_or_pending(pattern, &seeded, r, c));
                for m in ones(seeds.members.row(k)).filter(|&m| m != c).collect::<Vec<_>>() {
                    for r in ones(pattern.row(c)).filter(|&r| pattern.get(r, m)) {
                        ok = ok && seeds.readable_or_pending(pattern, &seeded, r, m);
                    }
                }
                if !ok {
                    seeds.direction[c] = UNSEEDED;
                    seeds.members.clear(k, c);
                }
                ok
            };
            let k = (0..seeds.num_directions).find(|&k| fits(&mut seeds, k));
            if k.is_none() {
                let k = seeds.num_directions;
                seeds.num_directions += 1;
                seeds.direction[c] = k as u32;
                seeds.members.set(k, c);
            }
        }
        seeds
    }

    /// Whether row `row` of the direction of seeded input `column` holds `H[row, column]` alone.
    fn clean(&self, pattern: &BitRows, row: usize, column: usize) -> bool {
        let k = self.direction[column] as usize;
        self.members.row(k).iter().zip(pattern.row(row)).enumerate().all(|(w, (m, p))| {
            let own = if column / 64 == w { 1u64 << (column % 64) } else { 0 };
            m & p & !own == 0
        })
    }

    /// Where entry `(i, j)` of the Hessian is read: `(row, column)` with `column` seeded and the
    /// entry alone in that row of its direction; `None` if not (yet) recoverable.
    pub(crate) fn source(&self, pattern: &BitRows, i: usize, j: usize) -> Option<(usize, usize)> {
        [(i, j), (j, i)]
            .into_iter()
            .find(|&(row, column)| self.direction[column] != UNSEEDED && self.clean(pattern, row, column))
    }

    fn readable_or_pending(&self, pattern: &BitRows, seeded: &[bool], i: usize, j: usize) -> bool {
        let pending = |x: usize| seeded[x] && self.direction[x] == UNSEEDED;
        pending(i) || pending(j) || self.source(pattern, i, j).is_some()
    }
}
