//! Which starts a study makes, what each one starts from, and in which order they are worth
//! running.
//!
//! A gait's speeds are split into segments (one per gait unless sharded), each with its own seed
//! speed: the one nearest the study's seed. The seed and every `n`-th speed from it (every speed
//! unless [`ColdStarts::every`] says otherwise) get `K` cold starts; a speed
//! away from the seed also gets a warm start from its neighbour towards the seed (the outward
//! pass, from the best of that neighbour's outward and cold starts), and a speed with a neighbour
//! farther out gets a warm start from it (the pass back, from the best of all that neighbour's
//! starts); the seed speed is tried from both neighbours. A warm start whose neighbour has no
//! usable start is skipped. What a start begins from is therefore a function of finished
//! starts only, never of timing: an interrupted and an uninterrupted study make the same starts.

use std::collections::HashMap;

use super::spec::Study;

/// A `--shard` that is not `K/N` with `1 <= K <= N`.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum ShardError {
    /// No `/`.
    #[error("--shard: expected K/N, got `{0}`")]
    NotAFraction(String),
    /// A side is not a whole number.
    #[error("--shard: `{0}` is not a whole number")]
    NotANumber(String),
    /// `K` is not from 1 to `N`.
    #[error("--shard: needs 1 <= K <= N, got `{0}`")]
    OutOfRange(String),
}

/// `K/N`: this process runs part `K` (1-based) of `N`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    /// Part, 1 to `count`.
    pub index: usize,
    /// Number of parts.
    pub count: usize,
}

impl Shard {
    /// The whole study.
    pub const WHOLE: Shard = Shard { index: 1, count: 1 };

    /// Parses `K/N`.
    pub fn parse(text: &str) -> Result<Shard, ShardError> {
        let (k, n) = text.split_once('/').ok_or_else(|| ShardError::NotAFraction(text.to_string()))?;
        let number = |s: &str| s.trim().parse::<usize>().map_err(|_| ShardError::NotANumber(s.to_string()));
        let (index, count) = (number(k)?, number(n)?);
        if count == 0 || index == 0 || index > count {
            return Err(ShardError::OutOfRange(text.to_string()));
        }
        Ok(Shard { index, count })
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

/// A contiguous run of one gait's speeds, continued from its own seed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Segment {
    /// Index of the gait in the study.
    pub gait: usize,
    /// First speed index.
    pub lo: usize,
    /// Last speed index (included).
    pub hi: usize,
    /// Seed speed index, `lo <= seed <= hi`.
    pub seed: usize,
}

/// What a start begins from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum StartKind {
    /// Cold start number `k`.
    Cold(usize),
    /// From the best solution at the next lower speed.
    FromBelow,
    /// From the best solution at the next higher speed.
    FromAbove,
}

impl StartKind {
    /// Its name in files: `cold0`, `from_below`, `from_above`.
    pub fn name(self) -> String {
        match self {
            StartKind::Cold(k) => format!("cold{k}"),
            StartKind::FromBelow => "from_below".into(),
            StartKind::FromAbove => "from_above".into(),
        }
    }
}

/// One start of the plan.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct StartId {
    /// Index of the gait in the study.
    pub gait: usize,
    /// Index of the speed in the grid.
    pub speed: usize,
    /// What it begins from.
    pub kind: StartKind,
}

/// The outcome of a finished start, as far as the plan cares.
#[derive(Clone, Debug)]
pub struct Outcome {
    /// Converged and passed verification.
    pub usable: bool,
    /// Cost of transport.
    pub cost_of_transport: f64,
    /// Its solution file, relative to the study directory.
    pub solution: String,
}

/// Where a start stands given the finished ones.
#[derive(Clone, Debug, PartialEq)]
pub enum Readiness {
    /// Finished.
    Done,
    /// Can run now, from this solution (relative to the directory) or cold.
    Ready(Option<String>),
    /// Waits for other starts.
    Blocked,
    /// Will not run: its neighbour has no usable start.
    Skipped,
}

/// Every start of a study (or of one shard of it), with its priority.
#[derive(Clone, Debug)]
pub struct Plan {
    /// The segments.
    pub segments: Vec<Segment>,
    /// The starts with their priorities (higher first): the length of the longest chain of
    /// starts that waits on them.
    pub starts: Vec<(StartId, usize)>,
    /// Which speeds get cold starts, and how many.
    pub cold_starts: ColdStarts,
    /// Speeds with cold starts in a row without a usable start (nor any speed between them)
    /// after which a direction gives up (0: never).
    pub give_up_after: usize,
    segment_of: HashMap<(usize, usize), usize>,
}

/// Which speeds of a segment get cold starts, and how many each.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ColdStarts {
    /// Cold starts at a speed that gets them, `K`.
    pub per_speed: usize,
    /// The segment's seed and every `every`-th speed from it get them (1: every speed); the speeds
    /// between are reached by warm starts alone.
    pub every: usize,
}

impl ColdStarts {
    /// `per_speed` cold starts at every speed.
    pub fn at_every_speed(per_speed: usize) -> ColdStarts {
        ColdStarts { per_speed, every: 1 }
    }

    /// The spacing of the speeds with cold starts (an `every` of 0 counts as 1).
    fn spacing(&self) -> usize {
        self.every.max(1)
    }

    /// How many cold starts speed `speed` of a segment seeded at `seed` gets.
    fn at(&self, speed: usize, seed: usize) -> usize {
        if speed.abs_diff(seed) % self.spacing() == 0 {
            self.per_speed
        } else {
            0
        }
    }
}

/// The segments of a study: each gait's grid cut into `ceil(N / gaits)` runs, dealt to the
/// shards in turn; a segment's seed is its speed nearest the gait's seed.
pub fn segments(study: &Study, shard: Shard) -> Vec<Segment> {
    let seeds: Vec<usize> = study.gaits.iter().map(|g| g.seed).collect();
    segments_of(&seeds, study.speeds.len(), shard)
}

/// [`segments`] of gaits seeded at the indices `seeds` over `n` speeds.
fn segments_of(seeds: &[usize], n: usize, shard: Shard) -> Vec<Segment> {
    let per_gait = shard.count.div_ceil(seeds.len()).min(n);
    let mut all = Vec::new();
    for (gait, &seed) in seeds.iter().enumerate() {
        for part in 0..per_gait {
            let (lo, hi) = (part * n / per_gait, (part + 1) * n / per_gait - 1);
            all.push(Segment { gait, lo, hi, seed: seed.clamp(lo, hi) });
        }
    }
    all.into_iter().enumerate().filter(|(u, _)| u % shard.count == shard.index - 1).map(|(_, s)| s).collect()
}

impl Plan {
    /// The plan of the given segments with the cold starts `cold_starts` says, giving up a
    /// direction after `give_up_after` speeds with cold starts in a row without a usable start
    /// (0: never).
    pub fn new(segments: Vec<Segment>, cold_starts: ColdStarts, give_up_after: usize) -> Plan {
        let mut starts = Vec::new();
        let mut segment_of = HashMap::new();
        for (u, seg) in segments.iter().enumerate() {
            let (lo, hi, s) = (seg.lo, seg.hi, seg.seed);
            let reach_up = 2 * (hi - s) + 1;
            let reach_down = 2 * (s - lo) + 1;
            for i in lo..=hi {
                segment_of.insert((seg.gait, i), u);
                let id = |kind| StartId { gait: seg.gait, speed: i, kind };
                let outward_level = match i.cmp(&s) {
                    std::cmp::Ordering::Greater => reach_up - (i - s),
                    std::cmp::Ordering::Less => reach_down - (s - i),
                    std::cmp::Ordering::Equal => reach_up.max(reach_down),
                };
                for k in 0..cold_starts.at(i, s) {
                    starts.push((id(StartKind::Cold(k)), outward_level));
                }
                if i > lo {
                    starts.push((id(StartKind::FromBelow), if i > s { outward_level } else { s - i }));
                }
                if i < hi {
                    starts.push((id(StartKind::FromAbove), if i < s { outward_level } else { i - s }));
                }
            }
        }
        Plan { segments, starts, cold_starts, give_up_after, segment_of }
    }

    /// The starts whose best a warm start from speed `from` towards `to` begins from: on the
    /// outward pass (`to` farther from the seed) `from`'s cold and outward starts, on the pass back
    /// all of them.
    fn source_set(&self, gait: usize, from: usize, to: usize) -> Vec<StartId> {
        let seg = &self.segments[self.segment_of[&(gait, from)]];
        let outward = to.abs_diff(seg.seed) > from.abs_diff(seg.seed);
        let id = |kind| StartId { gait, speed: from, kind };
        let mut set: Vec<StartId> = (0..self.cold_starts.at(from, seg.seed)).map(|k| id(StartKind::Cold(k))).collect();
        if from > seg.lo && (from > seg.seed || !outward) {
            set.push(id(StartKind::FromBelow));
        }
        if from < seg.hi && (from < seg.seed || !outward) {
            set.push(id(StartKind::FromAbove));
        }
        set
    }

    /// Where every start stands, given the finished starts' outcomes.
    pub fn readiness(&self, done: &HashMap<StartId, Outcome>) -> HashMap<StartId, Readiness> {
        let mut memo = HashMap::new();
        for &(id, _) in &self.starts {
            self.resolve(id, done, &mut memo);
        }
        memo
    }

    fn resolve(
        &self,
        id: StartId,
        done: &HashMap<StartId, Outcome>,
        memo: &mut HashMap<StartId, Readiness>,
    ) -> Readiness {
        if let Some(r) = memo.get(&id) {
            return r.clone();
        }
        let r = if done.contains_key(&id) {
            Readiness::Done
        } else {
            match id.kind {
                _ if self.give_up_after > 0 => match self.given_up(id, done, memo) {
                    Some(true) => Readiness::Skipped,
                    Some(false) => self.source(id, done, memo),
                    None => Readiness::Blocked,
                },
                _ => self.source(id, done, memo),
            }
        };
        memo.insert(id, r.clone());
        r
    }
}

impl Plan {
    /// The best usable outcome of a settled set of starts (`Some(None)` when none is usable),
    /// `None` while one of them may still run.
    fn settled_best(
        &self,
        set: &[StartId],
        done: &HashMap<StartId, Outcome>,
        memo: &mut HashMap<StartId, Readiness>,
    ) -> Option<Option<StartId>> {
        let settled = set.iter().all(|&d| matches!(self.resolve(d, done, memo), Readiness::Done | Readiness::Skipped));
        settled.then(|| best(set.iter().filter_map(|d| done.get(d).map(|o| (*d, o)))).map(|(id, _)| id))
    }

    /// Whether a start is beyond `give_up_after` speeds with cold starts in a row (towards the
    /// seed; every speed has them unless [`ColdStarts::every`] spaces them) where, as at every
    /// speed between them, no outward or cold start was usable; `None` while that is open. A
    /// speed without cold starts whose chain broke does not count: the next speed with cold
    /// starts begins anew.
    fn given_up(
        &self,
        id: StartId,
        done: &HashMap<StartId, Outcome>,
        memo: &mut HashMap<StartId, Readiness>,
    ) -> Option<bool> {
        let seed = self.segments[self.segment_of[&(id.gait, id.speed)]].seed;
        let distance = id.speed.abs_diff(seed);
        // Speeds with cold starts strictly between this one and the seed.
        if distance == 0 || (distance - 1) / self.cold_starts.spacing() < self.give_up_after {
            return Some(false);
        }
        let mut failed_cold_speeds = 0;
        for n in 1..distance {
            let (from, to) =
                if id.speed > seed { (id.speed - n, id.speed - n + 1) } else { (id.speed + n, id.speed + n - 1) };
            if self.settled_best(&self.source_set(id.gait, from, to), done, memo)?.is_some() {
                return Some(false);
            }
            if self.cold_starts.at(from, seed) > 0 {
                failed_cold_speeds += 1;
                if failed_cold_speeds == self.give_up_after {
                    return Some(true);
                }
            }
        }
        Some(false)
    }

    /// A warm start's readiness from its neighbour's settled starts: skipped when none is usable,
    /// or, on the pass back, when the neighbour's best is its outward start from this very speed
    /// (it would start from where this speed's own outward best already led).
    fn source(
        &self,
        id: StartId,
        done: &HashMap<StartId, Outcome>,
        memo: &mut HashMap<StartId, Readiness>,
    ) -> Readiness {
        let (from, echo) = match id.kind {
            StartKind::Cold(_) => return Readiness::Ready(None),
            StartKind::FromBelow => (id.speed - 1, StartKind::FromAbove),
            StartKind::FromAbove => (id.speed + 1, StartKind::FromBelow),
        };
        match self.settled_best(&self.source_set(id.gait, from, id.speed), done, memo) {
            None => Readiness::Blocked,
            Some(None) => Readiness::Skipped,
            Some(Some(b)) if b.kind == echo => Readiness::Skipped,
            Some(Some(b)) => Readiness::Ready(Some(done[&b].solution.clone())),
        }
    }
}

/// The usable outcome of least cost of transport (ties: the first start in plan order).
pub fn best<'a>(outcomes: impl Iterator<Item = (StartId, &'a Outcome)>) -> Option<(StartId, &'a Outcome)> {
    outcomes
        .filter(|(_, o)| o.usable)
        .min_by(|a, b| a.1.cost_of_transport.total_cmp(&b.1.cost_of_transport).then_with(|| a.0.cmp(&b.0)))
}

/// The heuristic guess of cold start guess number `g` at a speed: guess 0 is the problem file's
/// own; the others scale each domain's duration by a factor in [0.6, 1.8] and draw the mean and
/// swing heights from [0.22, 0.32] m and [0.04, 0.12] m, from a seed of gait, speed and number.
pub fn varied_guess(gait: &str, speed_label: &str, g: usize, domains: usize) -> Option<GuessVariation> {
    if g == 0 {
        return None;
    }
    let mut state = fnv1a(format!("{gait}/{speed_label}/{g}").as_bytes());
    let mut uniform = || {
        state = splitmix64(state);
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    let duration_scale = (0..domains).map(|_| 0.6 * 3f64.powf(uniform())).collect();
    let mean_height = 0.22 + 0.10 * uniform();
    let swing_height = 0.04 + 0.08 * uniform();
    Some(GuessVariation { duration_scale, mean_height, swing_height })
}

/// A heuristic guess other than the problem file's.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct GuessVariation {
    /// Factor on each domain's guessed duration (clamped into its bounds).
    pub duration_scale: Vec<f64>,
    /// Mean trunk height, m.
    pub mean_height: f64,
    /// Apex height of the swing feet's arcs, m.
    pub swing_height: f64,
}

/// FNV-1a, 64 bits: a stable hash of bytes (for seeds and fingerprints).
pub fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| (h ^ b as u64).wrapping_mul(0x0100_0000_01b3))
}

fn splitmix64(x: u64) -> u64 {
    let mut z = x.wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn outcome(usable: bool, cot: f64, name: &str) -> Outcome {
        Outcome { usable, cost_of_transport: cot, solution: name.into() }
    }

    #[test]
    fn warm_starts_wait_for_their_neighbours_and_skip_when_none_is_usable() {
        // One gait, speeds 0..=3, seed 1, one cold start each.
        let plan = Plan::new(vec![Segment { gait: 0, lo: 0, hi: 3, seed: 1 }], ColdStarts::at_every_speed(1), 0);
        let id = |speed, kind| StartId { gait: 0, speed, kind };
        let mut done = HashMap::new();
        let r = plan.readiness(&done);
        assert_eq!(r[&id(2, StartKind::FromBelow)], Readiness::Blocked);
        assert_eq!(r[&id(3, StartKind::Cold(0))], Readiness::Ready(None));
        assert!(!r.contains_key(&id(3, StartKind::FromAbove)) && !r.contains_key(&id(0, StartKind::FromBelow)));
        done.insert(id(1, StartKind::Cold(0)), outcome(true, 0.4, "s1"));
        let r = plan.readiness(&done);
        assert_eq!(r[&id(2, StartKind::FromBelow)], Readiness::Ready(Some("s1".into())));
        assert_eq!(r[&id(0, StartKind::FromAbove)], Readiness::Ready(Some("s1".into())));
        // The seed's pass back waits for all of speed 2's starts, including its own pass back.
        assert_eq!(r[&id(1, StartKind::FromAbove)], Readiness::Blocked);
        done.insert(id(2, StartKind::Cold(0)), outcome(false, 0.1, "c2"));
        done.insert(id(2, StartKind::FromBelow), outcome(true, 0.35, "w2"));
        let r = plan.readiness(&done);
        assert_eq!(r[&id(3, StartKind::FromBelow)], Readiness::Ready(Some("w2".into())));
        assert_eq!(r[&id(2, StartKind::FromAbove)], Readiness::Blocked);
        done.insert(id(3, StartKind::Cold(0)), outcome(false, 0.3, "c3"));
        done.insert(id(3, StartKind::FromBelow), outcome(false, 0.3, "w3"));
        let r = plan.readiness(&done);
        assert_eq!(r[&id(2, StartKind::FromAbove)], Readiness::Skipped);
        // Speed 2 is settled (its pass back skipped), but its best came from the seed itself.
        assert_eq!(r[&id(1, StartKind::FromAbove)], Readiness::Skipped);
        // Below the seed: speed 0's best is its cold start, so the seed is tried from it.
        done.insert(id(0, StartKind::Cold(0)), outcome(true, 0.3, "c0"));
        done.insert(id(0, StartKind::FromAbove), outcome(true, 0.32, "w0"));
        let r = plan.readiness(&done);
        assert_eq!(r[&id(1, StartKind::FromBelow)], Readiness::Ready(Some("c0".into())));
    }

    #[test]
    fn a_direction_gives_up_after_speeds_in_a_row_without_a_usable_start() {
        // Speeds 0..=5, seed 0, give up after two failed speeds.
        let plan = Plan::new(vec![Segment { gait: 0, lo: 0, hi: 5, seed: 0 }], ColdStarts::at_every_speed(1), 2);
        let id = |speed, kind| StartId { gait: 0, speed, kind };
        let mut done = HashMap::new();
        let r = plan.readiness(&done);
        assert_eq!(r[&id(2, StartKind::Cold(0))], Readiness::Ready(None));
        assert_eq!(r[&id(3, StartKind::Cold(0))], Readiness::Blocked);
        done.insert(id(0, StartKind::Cold(0)), outcome(true, 0.4, "c0"));
        done.insert(id(1, StartKind::Cold(0)), outcome(false, 0.4, "c1"));
        done.insert(id(1, StartKind::FromBelow), outcome(false, 0.4, "w1"));
        assert_eq!(plan.readiness(&done)[&id(3, StartKind::Cold(0))], Readiness::Blocked);
        done.insert(id(2, StartKind::Cold(0)), outcome(false, 0.4, "c2"));
        let r = plan.readiness(&done);
        // Speed 2 has no outward start (1 failed), so 1 and 2 failed in a row: 3 and beyond give up.
        assert_eq!(r[&id(2, StartKind::FromBelow)], Readiness::Skipped);
        assert!((3..=5).all(|i| r[&id(i, StartKind::Cold(0))] == Readiness::Skipped));
        assert_eq!(r[&id(4, StartKind::FromBelow)], Readiness::Skipped);
    }

    #[test]
    fn sparse_cold_starts_leave_the_speeds_between_to_warm_starts() {
        // Speeds 0..=6, seed 2, two cold starts at the seed and every third speed from it, give up
        // after two failed speeds.
        let cold = ColdStarts { per_speed: 2, every: 3 };
        let plan = Plan::new(vec![Segment { gait: 0, lo: 0, hi: 6, seed: 2 }], cold, 2);
        let id = |speed, kind| StartId { gait: 0, speed, kind };
        let cold_speeds: Vec<usize> =
            plan.starts.iter().filter(|(s, _)| s.kind == StartKind::Cold(1)).map(|(s, _)| s.speed).collect();
        assert_eq!(cold_speeds, vec![2, 5]);
        assert!(plan.starts.iter().all(|(s, _)| !matches!(s.kind, StartKind::Cold(k) if k > 1)));
        let mut done = HashMap::new();
        let r = plan.readiness(&done);
        assert_eq!(r[&id(2, StartKind::Cold(0))], Readiness::Ready(None));
        assert_eq!(r[&id(3, StartKind::FromBelow)], Readiness::Blocked);
        assert!(!r.contains_key(&id(3, StartKind::Cold(0))) && !r.contains_key(&id(4, StartKind::Cold(0))));
        // No speed with cold starts lies between speed 5 and the seed: its cold starts need not wait.
        assert_eq!(r[&id(5, StartKind::Cold(0))], Readiness::Ready(None));
        done.insert(id(2, StartKind::Cold(0)), outcome(true, 0.4, "c2"));
        done.insert(id(2, StartKind::Cold(1)), outcome(true, 0.5, "c2b"));
        assert_eq!(plan.readiness(&done)[&id(3, StartKind::FromBelow)], Readiness::Ready(Some("c2".into())));
        // Speed 3 has no cold start: its warm start alone settles what speed 4 starts from.
        done.insert(id(3, StartKind::FromBelow), outcome(true, 0.38, "w3"));
        let r = plan.readiness(&done);
        assert_eq!(r[&id(4, StartKind::FromBelow)], Readiness::Ready(Some("w3".into())));
        done.insert(id(4, StartKind::FromBelow), outcome(false, 0.3, "w4"));
        let r = plan.readiness(&done);
        assert_eq!(r[&id(5, StartKind::FromBelow)], Readiness::Skipped);
        assert_eq!(r[&id(5, StartKind::Cold(0))], Readiness::Ready(None));
        // Speeds 4 and 5 failed, but 4 has no cold starts: one speed with cold starts failed, so
        // speed 6 is still tried (its warm start has nothing to start from).
        done.insert(id(5, StartKind::Cold(0)), outcome(false, 0.3, "c5"));
        done.insert(id(5, StartKind::Cold(1)), outcome(false, 0.3, "c5b"));
        let r = plan.readiness(&done);
        assert_eq!(r[&id(6, StartKind::FromBelow)], Readiness::Skipped);
        assert_eq!(r[&id(4, StartKind::FromAbove)], Readiness::Skipped);
        // The seed's pass back would start from speed 3's best, which came from the seed itself.
        assert_eq!(r[&id(2, StartKind::FromAbove)], Readiness::Skipped);
    }

    #[test]
    fn with_sparse_cold_starts_a_direction_gives_up_after_speeds_with_cold_starts_in_a_row() {
        // Speeds 0..=12, seed 0, cold starts at 0, 3, 6, 9, 12, give up after two.
        let plan =
            Plan::new(vec![Segment { gait: 0, lo: 0, hi: 12, seed: 0 }], ColdStarts { per_speed: 1, every: 3 }, 2);
        let id = |speed, kind| StartId { gait: 0, speed, kind };
        let mut done = HashMap::new();
        done.insert(id(0, StartKind::Cold(0)), outcome(true, 0.4, "c0"));
        done.insert(id(1, StartKind::FromBelow), outcome(false, 0.4, "w1"));
        let r = plan.readiness(&done);
        // Speeds 1 and 2 have nothing usable, but neither has cold starts: speed 3 starts anew.
        assert_eq!(r[&id(2, StartKind::FromBelow)], Readiness::Skipped);
        assert_eq!(r[&id(3, StartKind::Cold(0))], Readiness::Ready(None));
        // One speed with cold starts (3) lies between 6 and the seed: 6 never gives up.
        assert_eq!(r[&id(6, StartKind::Cold(0))], Readiness::Ready(None));
        assert_eq!(r[&id(9, StartKind::Cold(0))], Readiness::Blocked);
        done.insert(id(3, StartKind::Cold(0)), outcome(false, 0.4, "c3"));
        assert_eq!(plan.readiness(&done)[&id(9, StartKind::Cold(0))], Readiness::Blocked);
        // Speeds 3 and 6 failed, and everything between: 9 and beyond give up.
        done.insert(id(6, StartKind::Cold(0)), outcome(false, 0.4, "c6"));
        let r = plan.readiness(&done);
        assert!([9, 12].iter().all(|&i| r[&id(i, StartKind::Cold(0))] == Readiness::Skipped));
        // Had speed 6 converged, 9 would be tried.
        done.insert(id(6, StartKind::Cold(0)), outcome(true, 0.4, "c6"));
        assert_eq!(plan.readiness(&done)[&id(9, StartKind::Cold(0))], Readiness::Blocked);
    }

    #[test]
    fn shards_cover_every_speed_once_and_seed_each_segment_nearest_the_seed() {
        let half = |k| segments_of(&[3], 5, Shard { index: k, count: 2 });
        assert_eq!(half(1), vec![Segment { gait: 0, lo: 0, hi: 1, seed: 1 }]);
        assert_eq!(half(2), vec![Segment { gait: 0, lo: 2, hi: 4, seed: 3 }]);
        // Two gaits, two shards: one whole gait each.
        assert_eq!(
            segments_of(&[3, 3], 5, Shard { index: 2, count: 2 }),
            vec![Segment { gait: 1, lo: 0, hi: 4, seed: 3 }]
        );
        assert_eq!(segments_of(&[3, 3], 5, Shard::WHOLE).len(), 2);
        // Each gait continues from its own seed.
        let own = segments_of(&[3, 1], 5, Shard::WHOLE);
        assert_eq!((own[0].seed, own[1].seed), (3, 1));
        assert!(Shard::parse("2/3").is_ok() && Shard::parse("0/2").is_err() && Shard::parse("3/2").is_err());
        assert!(Shard::parse("x").unwrap_err().to_string().contains("K/N"));
    }

    #[test]
    fn varied_guesses_are_deterministic_and_in_range() {
        assert_eq!(varied_guess("PF", "2.00", 0, 2), None);
        let a = varied_guess("PF", "2.00", 1, 2).unwrap();
        assert_eq!(Some(a.clone()), varied_guess("PF", "2.00", 1, 2));
        assert_ne!(Some(a.clone()), varied_guess("PF", "2.10", 1, 2));
        assert!(a.duration_scale.iter().all(|s| (0.6..=1.8).contains(s)));
        assert!((0.22..=0.32).contains(&a.mean_height) && (0.04..=0.12).contains(&a.swing_height));
    }
}
