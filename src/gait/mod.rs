//! Gaits as hybrid systems described by data: contact groups, a cycle of domains with their stance
//! sets, and the events between them (touch-down with a plastic impact, lift-off).
//!
//! PF, BE, BG and B2 are four descriptions of this one type, written in problem files; this module
//! validates a description and derives its events. It knows nothing of the model or the NLP.

use std::fmt;

/// A set of feet that touch down and lift off together (a leg pair in the paper's gaits).
#[derive(Clone, Debug, PartialEq)]
pub struct ContactGroup {
    /// Name used in problem and solution files, e.g. `front`.
    pub name: String,
    /// Leg prefixes of the model, e.g. `["FR", "FL"]`.
    pub legs: Vec<String>,
    /// Contact frames of the model (the feet), one per leg.
    pub frames: Vec<String>,
}

/// One phase of the cycle with a fixed set of feet on the ground.
#[derive(Clone, Debug, PartialEq)]
pub struct Domain {
    /// Name used in reports, e.g. `F` or `flight`.
    pub name: String,
    /// Indices of the contact groups in stance, ascending.
    pub stance: Vec<usize>,
    /// Number of collocation intervals.
    pub intervals: usize,
    /// Lower and upper bound of the duration, seconds.
    pub duration_bounds: (f64, f64),
    /// Duration of the initial guess, seconds.
    pub duration_guess: f64,
}

impl Domain {
    /// Whether the domain has no foot on the ground.
    pub fn is_flight(&self) -> bool {
        self.stance.is_empty()
    }

    /// Whether some but not all of the gait's `groups` contact groups are in stance (a single
    /// stance of a bounding gait: one group of two sagittal pairs, two feet of four).
    pub fn is_partial_stance(&self, groups: usize) -> bool {
        !self.stance.is_empty() && self.stance.len() < groups
    }

    /// Whether a contact group is in stance in this domain.
    pub fn in_stance(&self, group: usize) -> bool {
        self.stance.contains(&group)
    }
}

/// The duty factor of each of `groups` contact groups (its stance time over the stride) and
/// their mean over the groups, the authors' definition: `durations[d]` is domain `d`'s duration,
/// `in_stance(d, g)` whether group `g` stands in it. A group that never stands counts 0.
pub fn duty_factors(durations: &[f64], groups: usize, in_stance: impl Fn(usize, usize) -> bool) -> (Vec<f64>, f64) {
    let stride: f64 = durations.iter().sum();
    let each: Vec<f64> = (0..groups)
        .map(|g| (0..durations.len()).filter(|&d| in_stance(d, g)).map(|d| durations[d]).sum::<f64>() / stride)
        .collect();
    let mean = each.iter().sum::<f64>() / groups as f64;
    (each, mean)
}

/// What happens between two consecutive domains.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum EventKind {
    /// Groups land: `p_z = 0` before, a plastic impact into the next domain.
    TouchDown,
    /// Groups lift off: their force reaches zero; the state is continuous.
    LiftOff,
}

/// The transition at the end of domain `from` into domain `to = (from + 1) % n`.
#[derive(Clone, Debug, PartialEq)]
pub struct Event {
    /// Touch-down or lift-off.
    pub kind: EventKind,
    /// The groups that land or lift.
    pub groups: Vec<usize>,
    /// Domain that ends.
    pub from: usize,
    /// Domain that begins.
    pub to: usize,
}

/// A periodic gait: contact groups, the cycle of domains and the derived events.
#[derive(Clone, Debug)]
pub struct Gait {
    /// Name, e.g. `BG`.
    pub name: String,
    /// Contact groups referenced by the domains.
    pub groups: Vec<ContactGroup>,
    /// The cycle, in order; the last domain is followed by the first.
    pub domains: Vec<Domain>,
    /// `events[d]` ends domain `d`.
    pub events: Vec<Event>,
    /// With mirror symmetry, the contact group each group becomes in the mirror image
    /// (left and right swapped): the domains are half a stride, the other half is their mirror
    /// image, and the last domain (a flight) leads into the mirror image of the first.
    pub mirror: Option<Vec<usize>>,
}

/// Why a gait description cannot be used.
#[derive(Debug, Clone, PartialEq)]
pub struct GaitError(pub String);

impl fmt::Display for GaitError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for GaitError {}

impl Gait {
    /// Validates a description and derives the event at the end of each domain.
    pub fn new(name: &str, groups: Vec<ContactGroup>, domains: Vec<Domain>) -> Result<Self, GaitError> {
        Gait::build(name, groups, domains, None)
    }

    /// A gait of half a stride whose other half is its mirror image: `mirror[g]` is the group
    /// that group `g` becomes (an involution); the last domain must be a flight, which leads
    /// into the mirror image of the first domain.
    pub fn mirrored(
        name: &str,
        groups: Vec<ContactGroup>,
        domains: Vec<Domain>,
        mirror: Vec<usize>,
    ) -> Result<Self, GaitError> {
        let n = groups.len();
        if mirror.len() != n || (0..n).any(|g| mirror[g] >= n || mirror[mirror[g]] != g) {
            return Err(GaitError(format!("the mirror must swap contact groups in pairs, got {mirror:?}")));
        }
        if domains.last().is_some_and(|d| !d.is_flight()) {
            return Err(GaitError(
                "with mirror symmetry the half stride must end in a flight (it leads into the mirror image of the \
                 first domain)"
                    .into(),
            ));
        }
        Gait::build(name, groups, domains, Some(mirror))
    }

    fn build(
        name: &str,
        groups: Vec<ContactGroup>,
        mut domains: Vec<Domain>,
        mirror: Option<Vec<usize>>,
    ) -> Result<Self, GaitError> {
        let err = |m: String| Err(GaitError(m));
        if groups.is_empty() {
            return err("a gait needs at least one contact group".into());
        }
        if domains.len() < 2 {
            return err(format!("a gait needs at least two domains, got {}", domains.len()));
        }
        for (i, g) in groups.iter().enumerate() {
            if g.legs.is_empty() || g.legs.len() != g.frames.len() {
                return err(format!(
                    "contact group `{}` needs as many frames as legs (at least one), got {} legs and {} frames",
                    g.name,
                    g.legs.len(),
                    g.frames.len()
                ));
            }
            if groups[..i].iter().any(|h| h.name == g.name) {
                return err(format!("contact group `{}` is defined twice", g.name));
            }
        }
        for (i, d) in domains.iter().enumerate() {
            if domains[..i].iter().any(|e| e.name == d.name) {
                return err(format!("domain `{}` is named twice", d.name));
            }
        }
        for d in domains.iter_mut() {
            let listed = d.stance.len();
            d.stance.sort_unstable();
            d.stance.dedup();
            if d.stance.len() != listed {
                return err(format!("domain `{}` lists a contact group twice in its stance", d.name));
            }
            if d.intervals == 0 {
                return err(format!("domain `{}` needs at least one interval", d.name));
            }
            let (lo, hi) = d.duration_bounds;
            if !(lo > 0.0 && lo <= hi && hi.is_finite()) {
                return err(format!(
                    "domain `{}` has duration bounds [{lo}, {hi}]; they must satisfy 0 < lower <= upper < inf",
                    d.name
                ));
            }
            if !(lo..=hi).contains(&d.duration_guess) {
                return err(format!(
                    "domain `{}` has a duration guess {} outside its bounds [{lo}, {hi}]",
                    d.name, d.duration_guess
                ));
            }
            if let Some(&g) = d.stance.iter().find(|&&g| g >= groups.len()) {
                return err(format!("domain `{}` names contact group {g}, which does not exist", d.name));
            }
        }
        let n = domains.len();
        let mut events = Vec::with_capacity(n);
        for from in 0..n {
            let to = (from + 1) % n;
            let a = &domains[from].stance;
            // The stance after the event, in the groups of the domain that ends.
            let b: Vec<usize> = match &mirror {
                Some(m) if to == 0 => domains[0].stance.iter().map(|&g| m[g]).collect(),
                _ => domains[to].stance.clone(),
            };
            let landing: Vec<usize> = b.iter().copied().filter(|g| !a.contains(g)).collect();
            let b = &b;
            let lifting: Vec<usize> = a.iter().copied().filter(|g| !b.contains(g)).collect();
            let (kind, groups_changed) = match (landing.is_empty(), lifting.is_empty()) {
                (false, true) => (EventKind::TouchDown, landing),
                (true, false) => (EventKind::LiftOff, lifting),
                (true, true) => {
                    return err(format!(
                        "domains `{}` and `{}` follow each other with the same stance set",
                        domains[from].name, domains[to].name
                    ))
                }
                (false, false) => {
                    return err(format!(
                        "between domains `{}` and `{}` some groups land while others lift; split it into two events",
                        domains[from].name, domains[to].name
                    ))
                }
            };
            events.push(Event { kind, groups: groups_changed, from, to });
        }
        if !events.iter().any(|e| e.kind == EventKind::TouchDown) {
            return err("a gait needs at least one touch-down".into());
        }
        Ok(Gait { name: name.to_string(), groups, domains, events, mirror })
    }

    /// The stance set that follows event `e`, in the groups of the domain it ends (the mirror
    /// image of the first domain's at a mirrored wrap), ascending.
    pub fn stance_after(&self, e: usize) -> Vec<usize> {
        let to = self.events[e].to;
        let mut stance = match &self.mirror {
            Some(m) if to == 0 => self.domains[0].stance.iter().map(|&g| m[g]).collect(),
            _ => self.domains[to].stance.clone(),
        };
        stance.sort_unstable();
        stance
    }

    /// Whether event `e` leads through the mirror (the wrap of a mirrored half stride).
    pub fn crosses_mirror(&self, e: usize) -> bool {
        self.mirror.is_some() && self.events[e].to == 0
    }

    /// The whole stride as a cycle of its own: the domains, and for a mirrored gait their mirror
    /// images after them (named with a `'` and standing on the mirrored groups).
    pub fn unfolded(&self) -> Gait {
        let Some(m) = &self.mirror else { return self.clone() };
        let mut domains = self.domains.clone();
        for d in &self.domains {
            let mut stance: Vec<usize> = d.stance.iter().map(|&g| m[g]).collect();
            stance.sort_unstable();
            domains.push(Domain { name: format!("{}'", d.name), stance, ..d.clone() });
        }
        Gait::build(&self.name, self.groups.clone(), domains, None).expect("the mirror image of a valid half stride")
    }

    /// The event that next lifts a group off, looking forward from the end of domain `d`.
    pub fn next_lift_off(&self, d: usize) -> &Event {
        (0..self.domains.len())
            .map(|k| &self.events[(d + k) % self.domains.len()])
            .find(|e| e.kind == EventKind::LiftOff)
            .unwrap_or(&self.events[d])
    }

    /// A one-line description such as `F -LO(front)-> T -TD(rear)-> ...`.
    pub fn describe(&self) -> String {
        let mut s = String::new();
        for (d, e) in self.domains.iter().zip(&self.events) {
            let names: Vec<&str> = e.groups.iter().map(|&g| self.groups[g].name.as_str()).collect();
            let tag = match e.kind {
                EventKind::TouchDown => "TD",
                EventKind::LiftOff => "LO",
            };
            s.push_str(&format!("{} -{}({})-> ", d.name, tag, names.join(",")));
        }
        s.push_str(&self.domains[0].name);
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn groups() -> Vec<ContactGroup> {
        let g = |n: &str, a: &str, b: &str| ContactGroup {
            name: n.into(),
            legs: vec![a.into(), b.into()],
            frames: vec![format!("{a}_foot"), format!("{b}_foot")],
        };
        vec![g("front", "FR", "FL"), g("rear", "RR", "RL")]
    }

    fn domain(name: &str, stance: &[usize]) -> Domain {
        Domain {
            name: name.into(),
            stance: stance.to_vec(),
            intervals: 5,
            duration_bounds: (0.05, 1.0),
            duration_guess: 0.1,
        }
    }

    #[test]
    fn bounding_with_gathered_suspension_has_the_papers_events() {
        let gait = Gait::new(
            "BG",
            groups(),
            vec![domain("F", &[0]), domain("T", &[]), domain("R", &[1]), domain("A", &[0, 1])],
        )
        .unwrap();
        assert_eq!(gait.describe(), "F -LO(front)-> T -TD(rear)-> R -TD(front)-> A -LO(rear)-> F");
        assert_eq!(gait.next_lift_off(3).groups, vec![1]);
    }

    #[test]
    fn pronking_lifts_and_lands_both_pairs_at_once() {
        let gait = Gait::new("PF", groups(), vec![domain("A", &[0, 1]), domain("T", &[])]).unwrap();
        assert_eq!(gait.events[0].kind, EventKind::LiftOff);
        assert_eq!(gait.events[0].groups, vec![0, 1]);
        assert_eq!(gait.events[1].kind, EventKind::TouchDown);
    }

    #[test]
    fn malformed_cycles_are_rejected_with_reasons() {
        let e = Gait::new("X", groups(), vec![domain("F", &[0]), domain("R", &[1])]).unwrap_err();
        assert!(e.0.contains("land while others lift"), "{e}");
        let e = Gait::new("X", groups(), vec![domain("F", &[0]), domain("G", &[0])]).unwrap_err();
        assert!(e.0.contains("same stance set"), "{e}");
        let e = Gait::new("X", groups(), vec![domain("F", &[0])]).unwrap_err();
        assert!(e.0.contains("at least two domains"), "{e}");
        let mut d = domain("F", &[0]);
        d.intervals = 0;
        let e = Gait::new("X", groups(), vec![d, domain("T", &[])]).unwrap_err();
        assert!(e.0.contains("at least one interval"), "{e}");
        let e = Gait::new("X", groups(), vec![domain("F", &[0]), domain("T", &[7])]).unwrap_err();
        assert!(e.0.contains("does not exist"), "{e}");
    }
}
