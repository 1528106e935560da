//! Where every variable of the NLP lives in the variable vector.
//!
//! Each collocation point of each domain owns one contiguous run
//! `[r, rdot, rddot, tau, f_g for g in stance, p, n]`; each domain then owns its duration and its
//! energy sum (and, under FROST's rows, its Bezier coefficients and its stance feet's anchors,
//! and with per-point copies each point's deviations from them);
//! each touch-down owns the impulses of the groups in stance after it (and so does a lift-off
//! into stance under FROST's lift-off impact). By default the Bezier coefficients are not
//! variables (see [`super::bezier::AccelerationDifference`]).

use super::bezier::COEFFICIENTS;
use crate::gait::{EventKind, Gait};
use crate::problem::VariableScalingSpec;

/// Variable indices of one collocation point.
#[derive(Clone, Debug)]
pub struct PointVars {
    /// First index of the coordinates `r`.
    pub r: usize,
    /// First index of the velocities.
    pub rd: usize,
    /// First index of the accelerations.
    pub rdd: usize,
    /// First index of the torques.
    pub tau: usize,
    /// First index of each stance group's force, in the domain's stance order.
    pub forces: Vec<usize>,
    /// First index of the positive parts of the joint powers.
    pub power_pos: usize,
    /// First index of the negative parts of the joint powers.
    pub power_neg: usize,
}

/// Variable indices of one domain.
#[derive(Clone, Debug)]
pub struct DomainVars {
    /// The points, knots and midpoints alternating (2N + 1).
    pub points: Vec<PointVars>,
    /// The duration.
    pub duration: usize,
    /// The domain's energy sum `sum_k w_k sum_j motors_j (p_j + n_j)` (Simpson weights `w_k`);
    /// its mechanical work is `T / (6 N)` times it.
    pub energy: usize,
    /// With coefficient rows: the first index of the Bezier coefficients, joint after joint
    /// (`COEFFICIENTS` each, every joint of the problem).
    pub coefficients: Option<usize>,
    /// With coefficient rows: the polynomials' period (FROST's phase parameter).
    pub period: Option<usize>,
    /// With anchored stance rows: the first index of each stance group's anchor (its feet's
    /// position along the force axes at the first point), in the stance order.
    pub anchors: Vec<usize>,
    /// With per-point parameter copies: the copy of every point but the first (whose copy is
    /// the domain's coefficients, duration and period above), as its deviations from those;
    /// empty otherwise. See [`DomainVars::copy`].
    pub copies: Vec<ParameterCopy>,
}

impl DomainVars {
    /// Point `k`'s copy of the parameters, if it has its own (not at the first point).
    pub fn copy(&self, k: usize) -> Option<&ParameterCopy> {
        k.checked_sub(1).and_then(|i| self.copies.get(i))
    }
}

/// One point's copy of its domain's parameters (FROST's per-node copies), held as deviations
/// from the domain's, which exact bounds fix at 0.
#[derive(Clone, Copy, Debug)]
pub struct ParameterCopy {
    /// First index of the coefficients' deviations, laid out as [`DomainVars::coefficients`].
    pub coefficients: usize,
    /// The duration's deviation.
    pub duration: usize,
    /// The period's deviation.
    pub period: usize,
    /// The phase offset (FROST's start time minus its phase parameter's start).
    pub offset: usize,
}

impl ParameterCopy {
    /// The copy's indices: the coefficients, then the duration, the period and the offset.
    pub fn indices(&self, joints: usize) -> Vec<usize> {
        let mut all = Layout::run(self.coefficients, joints * COEFFICIENTS);
        all.extend([self.duration, self.period, self.offset]);
        all
    }
}

/// Which optional variables a layout has (FROST's row forms).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct LayoutOptions {
    /// Each domain's Bezier coefficients.
    pub coefficients: bool,
    /// Each stance domain's anchors.
    pub anchors: bool,
    /// Impulses at a lift-off into a domain with groups in stance.
    pub lift_off_impulses: bool,
    /// A copy of the coefficients, duration and period at every point (with coefficients).
    pub per_point_copies: bool,
}

/// Variable indices of one event.
#[derive(Clone, Debug)]
pub struct EventVars {
    /// For a touch-down (and a lift-off into stance with lift-off impulses), the first index of
    /// each post-impact stance group's impulse (in the stance order of the next domain); empty
    /// for other lift-offs.
    pub impulses: Vec<usize>,
}

/// The whole variable vector.
#[derive(Clone, Debug)]
pub struct Layout {
    /// Per domain.
    pub domains: Vec<DomainVars>,
    /// Per event (`events[d]` ends domain `d`).
    pub events: Vec<EventVars>,
    /// Total number of variables.
    pub len: usize,
    /// Problem coordinates per point.
    pub dim: usize,
    /// Torque variables per point.
    pub joints: usize,
    /// Force components per group.
    pub force_dim: usize,
}

impl Layout {
    /// Lays out the variables of a gait.
    pub fn new(gait: &Gait, dim: usize, joints: usize, force_dim: usize, options: LayoutOptions) -> Layout {
        let mut next = 0;
        let mut take = |n: usize| {
            let i = next;
            next += n;
            i
        };
        let mut domains = Vec::new();
        for d in &gait.domains {
            let points = (0..=2 * d.intervals)
                .map(|_| PointVars {
                    r: take(dim),
                    rd: take(dim),
                    rdd: take(dim),
                    tau: take(joints),
                    forces: d.stance.iter().map(|_| take(force_dim)).collect(),
                    power_pos: take(joints),
                    power_neg: take(joints),
                })
                .collect();
            let duration = take(1);
            let energy = take(1);
            let coefficients = options.coefficients.then(|| take(joints * COEFFICIENTS));
            let period = options.coefficients.then(|| take(1));
            let anchors = if options.anchors { d.stance.iter().map(|_| take(force_dim)).collect() } else { Vec::new() };
            let copies_per_point = options.per_point_copies && options.coefficients;
            let copies = (1..=2 * d.intervals)
                .filter(|_| copies_per_point)
                .map(|_| ParameterCopy {
                    coefficients: take(joints * COEFFICIENTS),
                    duration: take(1),
                    period: take(1),
                    offset: take(1),
                })
                .collect();
            domains.push(DomainVars { points, duration, energy, coefficients, period, anchors, copies });
        }
        let events = gait
            .events
            .iter()
            .map(|e| {
                let impacts = match e.kind {
                    EventKind::TouchDown => true,
                    EventKind::LiftOff => options.lift_off_impulses,
                };
                let stance = if impacts { gait.domains[e.to].stance.len() } else { 0 };
                EventVars { impulses: (0..stance).map(|_| take(force_dim)).collect() }
            })
            .collect();
        Layout { domains, events, len: next, dim, joints, force_dim }
    }

    /// Each variable's scale factor by its kind (coordinates stay at 1).
    pub fn variable_scales(&self, s: &VariableScalingSpec) -> Vec<f64> {
        let mut x = vec![1.0; self.len];
        let mut fill = |start: usize, n: usize, factor: f64| x[start..start + n].fill(factor);
        for d in &self.domains {
            for p in &d.points {
                fill(p.rd, self.dim, s.velocity);
                fill(p.rdd, self.dim, s.acceleration);
                fill(p.tau, self.joints, s.torque);
                for &f in &p.forces {
                    fill(f, self.force_dim, s.force);
                }
                fill(p.power_pos, self.joints, s.power);
                fill(p.power_neg, self.joints, s.power);
            }
            fill(d.duration, 1, s.duration);
            fill(d.energy, 1, s.energy);
            for copy in &d.copies {
                fill(copy.duration, 1, s.duration);
            }
        }
        for e in &self.events {
            for &i in &e.impulses {
                fill(i, self.force_dim, s.impulse);
            }
        }
        x
    }

    /// Indices `start..start + n` as a list.
    pub fn run(start: usize, n: usize) -> Vec<usize> {
        (start..start + n).collect()
    }

    /// The first point of domain `d`.
    pub fn first(&self, d: usize) -> &PointVars {
        &self.domains[d].points[0]
    }

    /// The last point of domain `d`.
    pub fn last(&self, d: usize) -> &PointVars {
        self.domains[d].points.last().expect("a domain has points")
    }
}
