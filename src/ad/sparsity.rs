//! Sparsity bookkeeping for tapes: rows of bits (which inputs a value depends on, which inputs
//! interact in the Hessian) and the choice of Hessian seed directions.
//!
//! The seed choice uses two facts. First, the Hessian is symmetric, so an entry `(i, j)` is known
//! once column `i` or column `j` has been computed: only a vertex cover of the pattern's graph
//! needs seeding (every input with a structural diagonal, plus one end of each remaining edge),
//! which drops inputs the function is linear in. Second, seeded columns that share no row can be
//! summed into one direction and still be read back exactly (distance-2 coloring).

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

fn intersects(a: &[u64], b: &[u64]) -> bool {
    a.iter().zip(b).any(|(x, y)| x & y != 0)
}

/// Marks an input that gets no seed direction.
pub(crate) const UNSEEDED: u32 = u32::MAX;

/// Seed directions for the Hessian whose symmetric pattern (diagonal included) is `pattern`
/// (one row per input): the direction of each input (or [`UNSEEDED`]) and the number of
/// directions.
pub(crate) fn hessian_seeds(pattern: &BitRows, n: usize) -> (Vec<u32>, usize) {
    let degree: Vec<usize> =
        (0..n).map(|i| pattern.row(i).iter().map(|w| w.count_ones() as usize).sum()).collect();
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
    let mut color = vec![UNSEEDED; n];
    let mut members: Vec<Vec<usize>> = Vec::new();
    for &c in &order {
        let free = members
            .iter()
            .position(|group| group.iter().all(|&d| !intersects(pattern.row(c), pattern.row(d))));
        let k = free.unwrap_or_else(|| {
            members.push(Vec::new());
            members.len() - 1
        });
        members[k].push(c);
        color[c] = k as u32;
    }
    (color, members.len())
}
