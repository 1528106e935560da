//! Multi-domain Hermite-Simpson collocation of a hybrid gait into one sparse NLP.
//!
//! [`Transcription::new`] lays out the variables ([`layout`]), sets their bounds, and places the
//! constraint blocks (one file per family: [`collocation`], [`dynamics`], [`contact`],
//! [`impact`], [`linking`], [`bezier`], [`objective`]) into the [`assembler`], which owns the
//! sparsity and the exact derivatives. It implements [`crate::ipopt::Nlp`]; it does not choose the
//! starting point (see `guess`) nor interpret the result (see `solution`).

pub mod assembler;
pub mod bezier;
pub mod collocation;
pub mod contact;
pub mod dynamics;
pub mod impact;
pub mod layout;
pub mod linking;
pub mod objective;

use std::sync::Arc;

use crate::coords::JointKind;
use crate::gait::{EventKind, Gait};
use crate::ipopt::{EvalError, Nlp, Scaling};
use crate::problem::{
    ContactFrame, CostIntegral, FrictionModel, ImpactConfiguration, LiftOffMap, ParameterCopies, ProblemFile,
    StanceRows, VariableScalingSpec, VirtualConstraintRows,
};
use crate::robot::Robot;

use assembler::{Assembler, AssemblerBuilder};
use bezier::{AccelerationDifference, OutputAtStart, OutputDynamics, PhaseAtEnd, COEFFICIENTS, ORDER};
use collocation::Collocation;
use contact::{
    AnchorOffset, BodyFrameFriction, ContactPosition, ContactVelocity, Friction, FrictionCone, FORWARD,
    FRICTION_CONE_ROWS, VERTICAL,
};
use dynamics::{AnchoredContactDynamics, ContactAcceleration, Dynamics, HeldJointTorque};
use impact::Impact;
use layout::{Layout, LayoutOptions};
use linking::{AverageSpeed, Difference};
use objective::{CostOfTransport, DomainEnergy, MechanicalPower};

/// The transcribed problem: layout, bounds, blocks, and the start the solver gets.
pub struct Transcription {
    /// The robot the blocks evaluate.
    pub robot: Arc<Robot>,
    /// The gait.
    pub gait: Gait,
    /// Where each variable lives.
    pub layout: Layout,
    /// The stacked constraints and objective.
    pub assembler: Assembler,
    /// Lower bounds of the variables.
    pub x_lower: Vec<f64>,
    /// Upper bounds of the variables.
    pub x_upper: Vec<f64>,
    /// For each domain, the joints (torque-variable indices) that follow a Bezier polynomial.
    pub bezier_joints: Vec<Vec<usize>>,
    /// The starting point.
    pub start: Vec<f64>,
    /// Starting multipliers `(z_lower, z_upper, lambda)` for a warm start, if any.
    pub start_multipliers: Option<(Vec<f64>, Vec<f64>, Vec<f64>)>,
    /// The problem's variable scale factors, if it sets them (then Ipopt gets a user scaling).
    pub variable_scaling: Option<VariableScalingSpec>,
    /// Per constraint row, the slack its equality gets (`equality_tolerance` for the rows of a
    /// relaxed family, 0 otherwise; inequality rows ignore it).
    pub equality_slack: Vec<f64>,
    /// How the cost integral sums each domain's points.
    pub cost_integral: CostIntegral,
}

/// The largest gradient entry a scaled constraint row keeps (Ipopt's own gradient-based row
/// scaling uses the same bound, `nlp_scaling_max_gradient`).
const MAX_ROW_GRADIENT: f64 = 100.0;

const INF: f64 = f64::INFINITY;

/// The joints of domain `d` that get virtual constraints: all of them, unless the stance closes
/// a loop through the ground; then some joints of the stance legs are left free.
///
/// The stance feet's rows that the trunk cannot meet (their number less the rank of their
/// dependence on the trunk's coordinates: two feet in 3-D leave the turn about the line through
/// them, so their distance is the joints' to keep) must be met by joints without a polynomial.
/// They are chosen at a crouched stance: candidates from the group that lifts off first to the
/// one that lifts last, calves, then thighs, then hips; a candidate is left free if it raises the
/// rank (a calf cannot spread two feet side by side, a hip can).
pub fn bezier_joints(robot: &Robot, gait: &Gait, d: usize) -> Vec<usize> {
    let domain = &gait.domains[d];
    let joints = robot.map.joints();
    let all: Vec<usize> = (0..joints.len()).collect();
    if domain.stance.is_empty() {
        return all;
    }
    let crouch = robot.crouch();
    let rows: Vec<Vec<f64>> = domain.stance.iter().flat_map(|&g| robot.group_jacobian(&crouch, g)).collect();
    let mut columns: Vec<usize> = (0..robot.dim()).filter(|&c| !joints.iter().any(|j| j.coord == c)).collect();
    let mut rank = column_rank(&rows, &columns);
    // Stance groups in the order they lift off, looking forward from domain `d`.
    let count = gait.domains.len();
    let mut lift_order: Vec<usize> = Vec::new();
    for k in 0..count {
        let event = &gait.events[(d + k) % count];
        if event.kind != EventKind::LiftOff {
            continue;
        }
        // Past a mirrored wrap the groups are named as in the mirror image.
        let beyond_mirror = gait.mirror.as_ref().filter(|_| d + k >= count);
        for g in event.groups.iter().map(|&g| beyond_mirror.map_or(g, |m| m[g])) {
            if domain.in_stance(g) && !lift_order.contains(&g) {
                lift_order.push(g);
            }
        }
    }
    let mut keep = vec![true; joints.len()];
    for &g in &lift_order {
        for kind in [JointKind::Calf, JointKind::Thigh, JointKind::Hip, JointKind::Other] {
            for (j, joint) in joints.iter().enumerate().filter(|(_, joint)| joint.group == g && joint.kind == kind) {
                if rank == rows.len() {
                    break;
                }
                columns.push(joint.coord);
                let raised = column_rank(&rows, &columns);
                if raised > rank {
                    rank = raised;
                    keep[j] = false;
                } else {
                    columns.pop();
                }
            }
        }
    }
    all.into_iter().filter(|&j| keep[j]).collect()
}

/// The rank of the columns `columns` of `rows` (each column scaled to unit length).
fn column_rank(rows: &[Vec<f64>], columns: &[usize]) -> usize {
    let matrix = nalgebra::DMatrix::from_fn(rows.len(), columns.len(), |i, k| rows[i][columns[k]]);
    let mut scaled = matrix.clone();
    for (k, mut column) in scaled.column_iter_mut().enumerate() {
        let size = matrix.column(k).norm();
        if size > 0.0 {
            column /= size;
        }
    }
    let singular = scaled.svd(false, false).singular_values;
    singular.iter().filter(|&&s| s > 1e-6).count()
}

impl Transcription {
    /// Transcribes a problem; the start point is zero until the caller sets it.
    pub fn new(file: &ProblemFile, gait: &Gait, robot: Arc<Robot>) -> Transcription {
        let n = robot.dim();
        let m = robot.num_joints();
        let fd = robot.force_dim();
        let coefficient_rows = file.virtual_constraint_rows == VirtualConstraintRows::Coefficients;
        let anchored = file.stance_rows == StanceRows::Anchored;
        // The axes of the anchored rows' foot velocities and accelerations: FROST's contact frame.
        let contact_frame = file.friction_frame;
        let bezier_joints: Vec<Vec<usize>> = (0..gait.domains.len())
            .map(|d| if coefficient_rows { (0..m).collect() } else { bezier_joints(&robot, gait, d) })
            .collect();
        let options = LayoutOptions {
            coefficients: coefficient_rows,
            anchors: anchored,
            lift_off_impulses: file.lift_off_map == LiftOffMap::RigidImpact,
            per_point_copies: file.parameter_copies == ParameterCopies::PerPoint,
        };
        let layout = Layout::new(gait, n, m, fd, options);
        let (x_lower, x_upper) = variable_bounds(file, gait, &robot, &layout);
        let mut b = AssemblerBuilder::new(layout.len);
        let run = Layout::run;
        let x_index = robot.map.index_of("x").expect("problem coordinates start with x");
        let power = MechanicalPower { joints: m };
        let joints = robot.map.joints().to_vec();
        let num_domains = gait.domains.len();
        let held_limits: Vec<f64> =
            robot.map.held_joints().iter().map(|&j| robot.model.joint_limits()[j].effort).collect();

        for (d, domain) in gait.domains.iter().enumerate() {
            let vars = &layout.domains[d];
            let last = vars.points.len() - 1;
            let event = &gait.events[d];
            let previous = &gait.events[(d + num_domains - 1) % num_domains];
            let dynamics = Dynamics { robot: robot.clone(), stance: domain.stance.clone() };
            let held = HeldJointTorque { robot: robot.clone(), stance: domain.stance.clone() };
            for (k, p) in vars.points.iter().enumerate() {
                b.equal("dynamics", &dynamics, run(p.r, 3 * n + m + fd * domain.stance.len()), vec![]);
                if file.bounds.held_joint_torque_limits && !held_limits.is_empty() {
                    let mut inputs = run(p.r, 3 * n);
                    for &f in &p.forces {
                        inputs.extend(run(f, fd));
                    }
                    let lower: Vec<f64> = held_limits.iter().map(|l| -l).collect();
                    b.constrain("held joint torque", &held, inputs, vec![], &lower, &held_limits);
                }
                for (i, &g) in domain.stance.iter().enumerate() {
                    match vars.anchors.get(i) {
                        None => {
                            let acc = ContactAcceleration { robot: robot.clone(), group: g };
                            b.equal("stance foot acceleration", &acc, run(p.r, 3 * n), vec![]);
                        }
                        Some(&anchor) => {
                            let gains = file.stance_row_gains;
                            let row =
                                AnchoredContactDynamics { robot: robot.clone(), group: g, frame: contact_frame, gains };
                            let mut inputs = run(p.r, 3 * n);
                            inputs.extend(run(anchor, fd));
                            b.equal("stance foot acceleration", &row, inputs, vec![]);
                        }
                    }
                    if !file.zero_force_at_lift_off(gait, d, k, g) {
                        constrain_friction(&mut b, file, &robot, g, "friction", p.r, p.forces[i]);
                    }
                }
                let mut inputs: Vec<usize> = joints.iter().map(|j| p.rd + j.coord).collect();
                inputs.extend(run(p.tau, m));
                inputs.extend(run(p.power_pos, 2 * m));
                b.equal("mechanical power", &power, inputs, vec![]);
                for &g in domain.stance.iter().filter(|_| !anchored) {
                    if let Some([lo, hi]) = file.stance_foot_box(gait, g) {
                        let forward = ContactPosition { robot: robot.clone(), group: g, axis: FORWARD };
                        b.constrain("stance foot box", &forward, run(p.r, n), vec![], &[lo], &[hi]);
                    }
                }
                let middle_of_flight = domain.is_flight() && k == domain.intervals;
                for g in (0..gait.groups.len()).filter(|g| !domain.in_stance(*g)) {
                    let window = file.window_clearance(gait, d, k, g);
                    let height = ContactPosition { robot: robot.clone(), group: g, axis: VERTICAL };
                    let just_lifted = k == 0 && previous.kind == EventKind::LiftOff && previous.groups.contains(&g);
                    let lands_here = k == last && event.kind == EventKind::TouchDown && event.groups.contains(&g);
                    if let Some(clearance) = window {
                        let least = if middle_of_flight { clearance.max(file.flight_clearance) } else { clearance };
                        b.constrain("clearance window", &height, run(p.r, n), vec![], &[least], &[INF]);
                    } else if middle_of_flight {
                        b.constrain("flight clearance", &height, run(p.r, n), vec![], &[file.flight_clearance], &[INF]);
                    } else if !just_lifted && !lands_here {
                        b.constrain("swing foot above ground", &height, run(p.r, n), vec![], &[0.0], &[INF]);
                    }
                }
            }
            match vars.coefficients {
                None => {
                    for &j in &bezier_joints[d] {
                        for window in vars.points.windows(ORDER) {
                            let inputs = window.iter().map(|p| p.rdd + joints[j].coord).collect();
                            b.equal("virtual constraint", &AccelerationDifference, inputs, vec![]);
                        }
                    }
                }
                Some(start) => {
                    let period = vars.period.expect("coefficients come with their period");
                    for &j in &bezier_joints[d] {
                        let (c, alpha) = (joints[j].coord, run(start + j * COEFFICIENTS, COEFFICIENTS));
                        let first = &vars.points[0];
                        let mut inputs = vec![first.r + c, first.rd + c];
                        inputs.extend(&alpha);
                        inputs.push(period);
                        b.equal("virtual constraint", &OutputAtStart, inputs, vec![]);
                        for (k, p) in vars.points.iter().enumerate() {
                            let mut inputs = vec![p.r + c, p.rd + c, p.rdd + c];
                            inputs.extend(&alpha);
                            inputs.extend([vars.duration, period]);
                            // With per-point copies, the point's own.
                            let copy = vars.copy(k);
                            if let Some(copy) = copy {
                                inputs.extend(run(copy.coefficients + j * COEFFICIENTS, COEFFICIENTS));
                                inputs.extend([copy.duration, copy.period, copy.offset]);
                            }
                            let gains = file.virtual_constraint_gains;
                            let phase = k as f64 / last as f64;
                            let output = OutputDynamics { phase, gains, copy: copy.is_some() };
                            b.equal("virtual constraint", &output, inputs, vec![]);
                        }
                    }
                    match vars.copies.last() {
                        // FROST's phase parameter: the period is the duration (within a tolerance).
                        None => {
                            b.equal("phase period", &Difference::plain(1), vec![vars.duration, period], vec![]);
                        }
                        Some(end) => {
                            let inputs = vec![vars.duration, period, end.duration, end.period, end.offset];
                            b.equal("phase period", &PhaseAtEnd, inputs, vec![]);
                        }
                    }
                }
            }
            // FROST's holonomic rows: each stance foot at its anchor, at rest, at the first point.
            let first = &vars.points[0];
            for (&g, &anchor) in domain.stance.iter().zip(&vars.anchors) {
                let mut inputs = run(first.r, n);
                inputs.extend(run(anchor, fd));
                b.equal("stance anchor", &AnchorOffset { robot: robot.clone(), group: g }, inputs, vec![]);
                let velocity = ContactVelocity { robot: robot.clone(), group: g, frame: contact_frame };
                b.equal("stance foot velocity", &velocity, run(first.r, 2 * n), vec![]);
            }
            let deviation = !vars.copies.is_empty();
            let collocation = Collocation { dim: n, intervals: domain.intervals, deviation };
            for i in 0..domain.intervals {
                let (a, mid, c) = (&vars.points[2 * i], &vars.points[2 * i + 1], &vars.points[2 * i + 2]);
                for level in [0, n] {
                    let mut inputs = Vec::with_capacity(6 * n + 1);
                    for p in [a, mid, c] {
                        inputs.extend(run(p.r + level, 2 * n));
                    }
                    inputs.push(vars.duration);
                    // With per-point copies, the midpoint's (FROST's).
                    inputs.extend(vars.copy(2 * i + 1).map(|c| c.duration));
                    b.equal("collocation", &collocation, inputs, vec![]);
                }
            }

            // The event at the end of the domain, into the next one; across a mirrored wrap the
            // next domain's state is the mirror image of this one's.
            let before = layout.last(d);
            let after = layout.first(event.to);
            let wraps = event.to == 0;
            let mirror = robot.mirror.as_ref().filter(|_| gait.crosses_mirror(d));
            let (source, sign): (Vec<usize>, Vec<f64>) = match mirror {
                Some(m) => (m.source.clone(), m.sign.clone()),
                None => ((0..n).collect(), vec![1.0; n]),
            };
            let coords: Vec<usize> = (0..n).filter(|&c| !(wraps && c == x_index)).collect();
            let mut inputs: Vec<usize> = coords.iter().map(|c| after.r + c).collect();
            inputs.extend(coords.iter().map(|&c| before.r + source[c]));
            let family = if wraps { "periodicity" } else { "continuity" };
            let signs = Difference { signs: coords.iter().map(|&c| sign[c]).collect() };
            b.equal(family, &signs, inputs, vec![]);
            let impulses = &layout.events[d].impulses;
            if event.kind == EventKind::LiftOff && impulses.is_empty() {
                let mut inputs = run(after.rd, n);
                inputs.extend((0..n).map(|c| before.rd + source[c]));
                b.equal(family, &Difference { signs: sign.clone() }, inputs, vec![]);
                continue;
            }
            if event.kind == EventKind::TouchDown {
                for &g in &event.groups {
                    let height = ContactPosition { robot: robot.clone(), group: g, axis: VERTICAL };
                    b.equal("touch-down guard", &height, run(before.r, n), vec![]);
                    if !file.touchdown_window_applies(gait, g) {
                        continue;
                    }
                    let tv = &file.touchdown_velocity;
                    let velocity = ContactVelocity { robot: robot.clone(), group: g, frame: tv.frame };
                    let window: Vec<[f64; 2]> = robot
                        .force_axes
                        .iter()
                        .map(|&a| if a == VERTICAL { tv.vertical } else { tv.horizontal })
                        .collect();
                    let lower: Vec<f64> = window.iter().map(|w| w[0]).collect();
                    let upper: Vec<f64> = window.iter().map(|w| w[1]).collect();
                    b.constrain("touch-down velocity", &velocity, run(before.r, 2 * n), vec![], &lower, &upper);
                }
            }
            // The impact into the next domain's stance (at a touch-down, or FROST's lift-off impact
            // of the feet that stay down). The post-impact velocity in this domain's frame: the
            // next domain's, through the mirror at a mirrored wrap (the mirror is its own inverse).
            let stance = gait.stance_after(d);
            let mut inputs = match file.impact_configuration {
                ImpactConfiguration::PreImpact => run(before.r, n),
                ImpactConfiguration::PostImpact => (0..n).map(|c| after.r + source[c]).collect(),
            };
            inputs.extend(run(before.rd, n));
            inputs.extend((0..n).map(|c| after.rd + source[c]));
            for &imp in impulses {
                inputs.extend(run(imp, fd));
            }
            let impact = Impact {
                robot: robot.clone(),
                stance: stance.clone(),
                after_signs: sign.clone(),
                position_after: file.impact_configuration == ImpactConfiguration::PostImpact,
                velocity_rows: !anchored,
            };
            b.equal("impact", &impact, inputs, vec![]);
            // A touch-down's impulses are bounded by the friction model; a lift-off's are free, as
            // FROST leaves them.
            let bounded = |g: usize| event.kind == EventKind::TouchDown && file.impulse_friction_applies(gait, d, g);
            for (&g, &imp) in stance.iter().zip(impulses).filter(|(&g, _)| bounded(g)) {
                constrain_friction(&mut b, file, &robot, g, "impulse friction", before.r, imp);
            }
        }

        let durations: Vec<usize> = layout.domains.iter().map(|d| d.duration).collect();
        let x_end = layout.last(num_domains - 1).r + x_index;
        let x_start = layout.first(0).r + x_index;
        let mut inputs = vec![x_end, x_start];
        inputs.extend(&durations);
        b.equal("average speed", &AverageSpeed { domains: num_domains }, inputs.clone(), vec![file.speed]);
        let motors: Vec<f64> = joints.iter().map(|j| j.motors.len() as f64).collect();
        for (domain, vars) in gait.domains.iter().zip(&layout.domains) {
            let mut energy_inputs = vec![vars.energy];
            for p in &vars.points {
                energy_inputs.extend(run(p.power_pos, 2 * m));
                if file.joule_loss > 0.0 {
                    energy_inputs.extend(run(p.tau, m));
                }
            }
            let energy = DomainEnergy {
                intervals: domain.intervals,
                motors: motors.clone(),
                rule: file.cost_integral,
                joule: file.joule_loss,
            };
            b.equal("domain energy", &energy, energy_inputs, vec![]);
            inputs.push(vars.energy);
        }
        let cot = CostOfTransport {
            intervals: gait.domains.iter().map(|d| d.intervals).collect(),
            weight: robot.model.total_mass() * crate::model::GRAVITY,
            constant_work: file.cost_constant_per_domain * num_domains as f64,
        };
        b.minimize(&cot, inputs, vec![]);
        let assembler = b.finish();
        let relaxed: Vec<bool> = assembler.families().iter().map(|f| file.relaxes(f)).collect();
        let equality_slack =
            assembler.row_family().iter().map(|&f| if relaxed[f] { file.equality_tolerance } else { 0.0 }).collect();
        let start = vec![0.0; layout.len];
        Transcription {
            robot,
            gait: gait.clone(),
            layout,
            assembler,
            x_lower,
            x_upper,
            bezier_joints,
            start,
            start_multipliers: None,
            variable_scaling: file.variable_scaling.clone(),
            equality_slack,
            cost_integral: file.cost_integral,
        }
    }

    /// Row factors for the variable scales `x_scales`: each row whose largest gradient entry at
    /// the start point, in scaled variables, exceeds [`MAX_ROW_GRADIENT`] is scaled down to it.
    fn row_scales(&self, x_scales: &[f64]) -> Vec<f64> {
        let structure = self.assembler.jacobian_structure();
        let mut values = vec![0.0; structure.len()];
        self.assembler.jacobian_values(&self.start, &mut values);
        let mut largest = vec![0.0f64; self.assembler.num_constraints()];
        for (&(row, col), v) in structure.iter().zip(&values) {
            largest[row] = largest[row].max((v / x_scales[col]).abs());
        }
        // A row whose gradient is not finite at the start keeps 1: Ipopt then names the invalid number.
        largest
            .iter()
            .map(|&l| if l > MAX_ROW_GRADIENT && l.is_finite() { MAX_ROW_GRADIENT / l } else { 1.0 })
            .collect()
    }
}

/// The friction rows of group `g`'s force (or impulse) at variable offset `force`, in the problem's
/// frame: on the world components (the unilateral bound is then the variable's, see
/// [`variable_bounds`]; a 3-D force under the cone gets its one quadratic row), or on the
/// calf-frame ones with the unilateral row, at the configuration at offset `r`.
fn constrain_friction(
    b: &mut AssemblerBuilder,
    file: &ProblemFile,
    robot: &Arc<Robot>,
    g: usize,
    family: &str,
    r: usize,
    force: usize,
) {
    let (n, fd, mu) = (robot.dim(), robot.force_dim(), file.friction_bound());
    let rows = 2 * (fd - 1);
    match file.friction_frame {
        ContactFrame::World if fd == 3 && file.friction_model == FrictionModel::Cone => {
            let (lower, upper) = ([-INF; FRICTION_CONE_ROWS], [0.0; FRICTION_CONE_ROWS]);
            b.constrain(family, &FrictionCone { mu }, Layout::run(force, fd), vec![], &lower, &upper);
        }
        ContactFrame::World => {
            let friction = Friction { dim: fd, mu };
            b.constrain(family, &friction, Layout::run(force, fd), vec![], &vec![-INF; rows], &vec![0.0; rows]);
        }
        ContactFrame::Calf => {
            let friction = BodyFrameFriction { robot: robot.clone(), group: g, mu };
            let mut inputs = Layout::run(r, n);
            inputs.extend(Layout::run(force, fd));
            b.constrain(family, &friction, inputs, vec![], &vec![-INF; rows + 1], &vec![0.0; rows + 1]);
        }
    }
}

fn variable_bounds(file: &ProblemFile, gait: &Gait, robot: &Robot, layout: &Layout) -> (Vec<f64>, Vec<f64>) {
    let mut lo = vec![-INF; layout.len];
    let mut hi = vec![INF; layout.len];
    let mut set = |i: usize, l: f64, h: f64| {
        lo[i] = l;
        hi[i] = h;
    };
    let deg = |v: [f64; 2]| [v[0].to_radians(), v[1].to_radians()];
    let b = &file.bounds;
    let map = &robot.map;
    let limits = robot.model.joint_limits();
    let fd = layout.force_dim;
    let angles = [("pitch", Some(b.pitch_deg)), ("roll", b.roll_deg), ("yaw", b.yaw_deg)];
    // The world normal component is bounded here; a calf-frame one by its friction row.
    let world_normal = file.friction_frame == ContactFrame::World;
    for (d, domain) in gait.domains.iter().enumerate() {
        let vars = &layout.domains[d];
        for (k, p) in vars.points.iter().enumerate() {
            if let Some(z) = map.index_of("z") {
                set(p.r + z, b.height[0], b.height[1]);
            }
            if let (Some(y), Some([l, h])) = (map.index_of("y"), b.lateral) {
                set(p.r + y, l, h);
            }
            for (name, range) in angles {
                if let (Some(c), Some(range)) = (map.index_of(name), range) {
                    let [l, h] = deg(range);
                    set(p.r + c, l, h);
                }
            }
            for (j, joint) in map.joints().iter().enumerate() {
                // The tightest of the motors' own limits and the problem's range for the joint kind.
                let mut range = joint
                    .motors
                    .iter()
                    .fold([-INF, INF], |acc, &mo| [acc[0].max(limits[mo].lower), acc[1].min(limits[mo].upper)]);
                let stance_calf = domain.in_stance(joint.group) && file.stance_calf_applies(gait, d);
                let kind_range = match joint.kind {
                    JointKind::Thigh => Some(deg(b.thigh_deg)),
                    JointKind::Calf if stance_calf => Some(deg(b.stance_calf_deg)),
                    JointKind::Calf => Some(deg(b.calf_deg)),
                    JointKind::Hip => b.hip_deg.map(deg),
                    JointKind::Other => None,
                };
                if let Some([l, h]) = kind_range {
                    range = [range[0].max(l), range[1].min(h)];
                }
                set(p.r + joint.coord, range[0], range[1]);
                if b.model_velocity_limits {
                    let v = joint.motors.iter().map(|&mo| limits[mo].velocity).fold(INF, f64::min);
                    set(p.rd + joint.coord, -v, v);
                }
                if b.model_torque_limits {
                    let t = joint.motors.iter().map(|&mo| limits[mo].effort).fold(INF, f64::min);
                    set(p.tau + j, -t, t);
                }
                set(p.power_pos + j, 0.0, INF);
                set(p.power_neg + j, 0.0, INF);
            }
            for (i, &g) in domain.stance.iter().enumerate() {
                for c in 0..fd {
                    if file.zero_force_at_lift_off(gait, d, k, g) {
                        set(p.forces[i] + c, 0.0, 0.0);
                    } else if c == fd - 1 && world_normal {
                        set(p.forces[i] + c, 0.0, INF);
                    }
                }
            }
        }
        set(vars.duration, domain.duration_bounds.0, domain.duration_bounds.1);
        if let Some(period) = vars.period {
            set(period, domain.duration_bounds.0, domain.duration_bounds.1);
        }
        // FROST links its per-node copies by exact rows, and starts the phase with the domain
        // (`Tau0`): every copy equals the domain's, each deviation and phase offset is 0.
        for copy in &vars.copies {
            for i in copy.indices(layout.joints) {
                set(i, 0.0, 0.0);
            }
        }
        // An anchor is on the ground, forward within its group's box.
        for (&g, &anchor) in domain.stance.iter().zip(&vars.anchors) {
            for (k, &axis) in robot.force_axes.iter().enumerate() {
                match axis {
                    VERTICAL => set(anchor + k, 0.0, 0.0),
                    FORWARD => {
                        if let Some([l, h]) = file.stance_foot_box(gait, g) {
                            set(anchor + k, l, h);
                        }
                    }
                    _ => {}
                }
            }
        }
    }
    for ev in layout.events.iter().filter(|_| file.impulse_bounds && world_normal) {
        for &imp in &ev.impulses {
            set(imp + fd - 1, 0.0, INF);
        }
    }
    // The stride starts at x = 0, unless stance foot boxes place it in the world; and at y = 0
    // (the problem is the same at every lateral offset).
    if let (Some(x), true) = (map.index_of("x"), file.stance_foot_boxes.is_empty()) {
        set(layout.first(0).r + x, 0.0, 0.0);
    }
    if let Some(y) = map.index_of("y") {
        set(layout.first(0).r + y, 0.0, 0.0);
    }
    (lo, hi)
}

impl Nlp for Transcription {
    fn num_variables(&self) -> usize {
        self.layout.len
    }
    fn num_constraints(&self) -> usize {
        self.assembler.num_constraints()
    }
    fn bounds(&self, x_lower: &mut [f64], x_upper: &mut [f64], g_lower: &mut [f64], g_upper: &mut [f64]) {
        x_lower.copy_from_slice(&self.x_lower);
        x_upper.copy_from_slice(&self.x_upper);
        let (lo, hi) = self.assembler.row_bounds();
        g_lower.copy_from_slice(lo);
        g_upper.copy_from_slice(hi);
        for ((l, u), &slack) in g_lower.iter_mut().zip(g_upper.iter_mut()).zip(&self.equality_slack) {
            if l == u && slack > 0.0 {
                *l -= slack;
                *u += slack;
            }
        }
    }
    fn initial_point(&self, x: &mut [f64]) {
        x.copy_from_slice(&self.start);
    }
    fn initial_multipliers(&self, z_lower: &mut [f64], z_upper: &mut [f64], lambda: &mut [f64]) -> bool {
        match &self.start_multipliers {
            Some((zl, zu, l)) => {
                z_lower.copy_from_slice(zl);
                z_upper.copy_from_slice(zu);
                lambda.copy_from_slice(l);
                true
            }
            None => false,
        }
    }
    fn objective(&mut self, x: &[f64]) -> Result<f64, EvalError> {
        Ok(self.assembler.objective(x))
    }
    fn objective_gradient(&mut self, x: &[f64], grad: &mut [f64]) -> Result<(), EvalError> {
        self.assembler.objective_gradient(x, grad);
        Ok(())
    }
    fn constraints(&mut self, x: &[f64], g: &mut [f64]) -> Result<(), EvalError> {
        self.assembler.constraints(x, g);
        Ok(())
    }
    fn jacobian_structure(&self) -> Vec<(usize, usize)> {
        self.assembler.jacobian_structure().to_vec()
    }
    fn jacobian_values(&mut self, x: &[f64], values: &mut [f64]) -> Result<(), EvalError> {
        self.assembler.jacobian_values(x, values);
        Ok(())
    }
    fn hessian_structure(&self) -> Vec<(usize, usize)> {
        self.assembler.hessian_structure().to_vec()
    }
    fn hessian_values(
        &mut self,
        x: &[f64],
        objective_factor: f64,
        lambda: &[f64],
        values: &mut [f64],
    ) -> Result<(), EvalError> {
        self.assembler.hessian_values(x, objective_factor, lambda, values);
        Ok(())
    }
    fn scaling(&self) -> Option<Scaling> {
        let factors = self.variable_scaling.as_ref()?;
        let x = self.layout.variable_scales(factors);
        let g = self.row_scales(&x);
        Some(Scaling { objective: 1.0, x, g })
    }
}
