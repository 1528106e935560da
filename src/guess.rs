//! The built-in initial guess of the formulation: the trunk at the target speed, stance feet
//! under the hips at mid-stance, swing feet on cosine arcs, joints by two-link inverse kinematics,
//! the joints with a virtual constraint on their least-squares Bezier polynomial, torques, forces
//! and impulses by least squares.
//!
//! It writes a start point for a [`Transcription`]; it places no constraint and knows nothing of
//! Ipopt.

use nalgebra::{DMatrix, DVector};

use crate::coords::JointKind;
use crate::gait::{EventKind, Gait};
use crate::problem::CostIntegral;
use crate::robot::Robot;
use crate::transcription::bezier;
use crate::transcription::layout::Layout;
use crate::transcription::objective::cost_weight;
use crate::transcription::Transcription;

/// Parameters of the heuristic guess.
#[derive(Clone, Copy, Debug)]
pub struct HeuristicGuess {
    /// Average forward speed, m/s.
    pub speed: f64,
    /// Mean trunk height, m.
    pub mean_height: f64,
    /// Apex of the swing feet's arcs, m.
    pub swing_height: f64,
    /// Friction coefficient, to clip the fitted forces into the cone.
    pub friction: f64,
}

/// Planar geometry of one leg pair, read off the model: hip position in the trunk frame (x, z) and
/// the two link lengths.
#[derive(Clone, Copy, Debug)]
struct LegGeometry {
    hip: [f64; 2],
    thigh: f64,
    calf: f64,
}

fn leg_geometry(robot: &Robot, group: usize) -> LegGeometry {
    let coord_of = |kind: JointKind| {
        robot
            .map
            .joints()
            .iter()
            .find(|j| j.group == group && j.kind == kind)
            .map(|j| j.coord)
            .expect("a leg has a thigh and a calf")
    };
    let (thigh, calf) = (coord_of(JointKind::Thigh), coord_of(JointKind::Calf));
    let foot = |a: f64, b: f64| {
        let mut r = vec![0.0; robot.dim()];
        r[thigh] = a;
        r[calf] = b;
        let p = robot.group_position(&r, group);
        [p[0], p[2]]
    };
    // Straight leg down, straight leg forward-up (thigh at 90 degrees), knee bent at 90 degrees.
    let down = foot(0.0, 0.0);
    let level = foot(std::f64::consts::FRAC_PI_2, 0.0);
    let bent = foot(0.0, -std::f64::consts::FRAC_PI_2);
    let hip = [down[0], level[1]];
    LegGeometry { hip, thigh: hip[1] - bent[1], calf: bent[0] - hip[0] }
}

/// Thigh and calf angles that put the foot at `(dx, dz)` from the hip, knee bent backwards.
fn two_link_ik(leg: &LegGeometry, dx: f64, dz: f64) -> (f64, f64) {
    let (l1, l2) = (leg.thigh, leg.calf);
    // max/min rather than clamp: a leg shorter than 2 mm gives an empty range, not a panic.
    let reach = (dx * dx + dz * dz).sqrt().max((l1 - l2).abs() + 1e-3).min(l1 + l2 - 1e-3);
    let cos_knee = ((reach * reach - l1 * l1 - l2 * l2) / (2.0 * l1 * l2)).clamp(-1.0, 1.0);
    let knee = -cos_knee.acos();
    // The leg vector in the thigh frame, then the thigh angle that turns it onto the target.
    let (ux, uz) = (-l2 * knee.sin(), -l1 - l2 * knee.cos());
    let thigh = uz.atan2(ux) - dz.atan2(dx);
    (thigh, knee)
}

/// Stance periods of a group: `(start, end)` times within one stride, `end` may exceed the stride.
fn stance_periods(gait: &Gait, starts: &[f64], stride: f64, group: usize) -> Vec<(f64, f64)> {
    let n = gait.domains.len();
    let mut periods = Vec::new();
    for event in &gait.events {
        if event.kind == EventKind::TouchDown && event.groups.contains(&group) {
            let start = starts[event.to] + if event.to == 0 { stride } else { 0.0 };
            // Walk forward to the lift-off of this group.
            let mut d = event.to;
            let mut end = start;
            for _ in 0..n {
                end += gait.domains[d].duration_guess;
                let ev = &gait.events[d];
                if ev.kind == EventKind::LiftOff && ev.groups.contains(&group) {
                    break;
                }
                d = (d + 1) % n;
            }
            periods.push((start % stride, start % stride + (end - start)));
        }
    }
    periods
}

/// The trunk's height over the stride: falls at `-g` in flight, rises with one constant upward
/// acceleration in stance, periodic, with the given mean. Returns `z(t)` sampled by a closure.
fn trunk_height(gait: &Gait, starts: &[f64], stride: f64, mean: f64) -> impl Fn(f64) -> f64 {
    let g = crate::model::GRAVITY;
    let flight: f64 = gait.domains.iter().filter(|d| d.is_flight()).map(|d| d.duration_guess).sum();
    let stance = stride - flight;
    let lift = if stance > 0.0 { g * flight / stance } else { 0.0 };
    let pieces: Vec<(f64, f64, f64)> = gait
        .domains
        .iter()
        .zip(starts)
        .map(|(d, &t0)| (t0, t0 + d.duration_guess, if d.is_flight() { -g } else { lift }))
        .collect();
    // Integrate z with z(0) = 0, v(0) = 0 on a fine grid, then fix v(0) for periodicity and the mean.
    let steps = 2000;
    let dt = stride / steps as f64;
    let acc = |t: f64| pieces.iter().find(|p| t >= p.0 && t < p.1).map(|p| p.2).unwrap_or(pieces.last().unwrap().2);
    let mut z = vec![0.0; steps + 1];
    let mut v = 0.0;
    for i in 0..steps {
        let a = acc((i as f64 + 0.5) * dt);
        z[i + 1] = z[i] + v * dt + 0.5 * a * dt * dt;
        v += a * dt;
    }
    let v0 = -z[steps] / stride;
    let shifted: Vec<f64> = (0..=steps).map(|i| z[i] + v0 * i as f64 * dt).collect();
    let average = shifted[..steps].iter().sum::<f64>() / steps as f64;
    move |t: f64| {
        let u = (t.rem_euclid(stride) / dt).min(steps as f64);
        let i = (u.floor() as usize).min(steps - 1);
        let w = u - i as f64;
        shifted[i] * (1.0 - w) + shifted[i + 1] * w - average + mean
    }
}

/// The heuristic start point of a transcription.
pub fn heuristic(transcription: &Transcription, params: &HeuristicGuess) -> Vec<f64> {
    let (robot, gait, layout) = (&*transcription.robot, &transcription.gait, &transcription.layout);
    let n = robot.dim();
    let mut x = vec![0.0; layout.len];
    // The whole stride (a mirrored half stride and its mirror image) sets the feet's periods.
    let whole = gait.unfolded();
    let mut starts = Vec::new();
    let mut t = 0.0;
    for d in &whole.domains {
        starts.push(t);
        t += d.duration_guess;
    }
    let stride = t;
    let z_of = trunk_height(&whole, &starts, stride, params.mean_height);
    let legs: Vec<LegGeometry> = (0..gait.groups.len()).map(|g| leg_geometry(robot, g)).collect();
    let periods: Vec<Vec<(f64, f64)>> =
        (0..gait.groups.len()).map(|g| stance_periods(&whole, &starts, stride, g)).collect();
    let index = |name: &str| robot.map.index_of(name).expect("sagittal coordinates");
    let (ix, iz) = (index("x"), index("z"));
    let v = params.speed;

    // Where the foot of a group is at time t (world x, z).
    let foot = |g: usize, t: f64| -> [f64; 2] {
        let hip_x = |t: f64| v * t + legs[g].hip[0];
        let spots: Vec<(f64, f64, f64)> = periods[g].iter().map(|&(a, b)| (a, b, hip_x(0.5 * (a + b)))).collect();
        let tt = t.rem_euclid(stride);
        let shift = t - tt;
        for &(a, b, spot) in &spots {
            for lap in [-1.0, 0.0] {
                let (a, b) = (a + lap * stride, b + lap * stride);
                if tt >= a && tt <= b {
                    return [spot + (lap * stride + shift) * v, 0.0];
                }
            }
        }
        // Swing: from the last lift-off to the next touch-down.
        let (lo_t, lo_x) = spots
            .iter()
            .flat_map(|&(_, b, s)| [(b - stride, s - stride * v), (b, s)])
            .filter(|&(b, _)| b <= tt)
            .fold((f64::NEG_INFINITY, 0.0), |acc, c| if c.0 > acc.0 { c } else { acc });
        let (td_t, td_x) = spots
            .iter()
            .flat_map(|&(a, _, s)| [(a, s), (a + stride, s + stride * v)])
            .filter(|&(a, _)| a >= tt)
            .fold((f64::INFINITY, 0.0), |acc, c| if c.0 < acc.0 { c } else { acc });
        let phase = ((tt - lo_t) / (td_t - lo_t)).clamp(0.0, 1.0);
        let blend = 0.5 * (1.0 - (std::f64::consts::PI * phase).cos());
        let arc = 0.5 * (1.0 - (2.0 * std::f64::consts::PI * phase).cos());
        [lo_x + (td_x - lo_x) * blend + shift * v, params.swing_height * arc]
    };

    // Coordinates at a time.
    let coords = |t: f64| -> Vec<f64> {
        let mut r = vec![0.0; n];
        r[ix] = v * t;
        r[iz] = z_of(t);
        for (g, leg) in legs.iter().enumerate() {
            let p = foot(g, t);
            let (thigh, calf) = two_link_ik(leg, p[0] - (r[ix] + leg.hip[0]), p[1] - (r[iz] + leg.hip[1]));
            for j in robot.map.joints().iter().filter(|j| j.group == g) {
                r[j.coord] = match j.kind {
                    JointKind::Thigh => thigh,
                    JointKind::Calf => calf,
                    // Hips (full coordinates) straight: the feet under the hips, as in the sagittal plane.
                    JointKind::Hip | JointKind::Other => 0.0,
                };
            }
        }
        r
    };
    let eps = 1e-4;
    for (d, domain) in gait.domains.iter().enumerate() {
        let vars = &layout.domains[d];
        let last = vars.points.len() - 1;
        x[vars.duration] = domain.duration_guess;
        let mut phases = Vec::new();
        for (k, p) in vars.points.iter().enumerate() {
            let s = k as f64 / last as f64;
            let t = starts[d] + s * domain.duration_guess;
            // Differences stay inside the domain so that events do not blur them.
            let tc = t.clamp(starts[d] + 2.0 * eps, starts[d] + domain.duration_guess - 2.0 * eps);
            let (r0, rc, rp, rm) = (coords(t), coords(tc), coords(tc + eps), coords(tc - eps));
            for c in 0..n {
                x[p.r + c] = r0[c];
                x[p.rd + c] = (rp[c] - rm[c]) / (2.0 * eps);
                x[p.rdd + c] = (rp[c] - 2.0 * rc[c] + rm[c]) / (eps * eps);
            }
            phases.push(s);
        }
        // Joints with a virtual constraint follow their fitted polynomial exactly.
        let duration = domain.duration_guess;
        for &j in &transcription.bezier_joints[d] {
            let coord = robot.map.joints()[j].coord;
            let values: Vec<f64> = vars.points.iter().map(|p| x[p.r + coord]).collect();
            let (alpha, _) = bezier::fit(&phases, &values);
            for (p, &s) in vars.points.iter().zip(&phases) {
                let [b, db, ddb] = bezier::evaluate(&alpha, s);
                x[p.r + coord] = b;
                x[p.rd + coord] = db / duration;
                x[p.rdd + coord] = ddb / (duration * duration);
            }
        }
        let event = &gait.events[d];
        let no_lift: &[usize] = &[];
        for (k, p) in vars.points.iter().enumerate() {
            let lifting = if k == last && event.kind == EventKind::LiftOff { &event.groups[..] } else { no_lift };
            fit_torques_and_forces(robot, domain, p, &mut x, params.friction, lifting);
        }
    }
    for (e, event) in gait.events.iter().enumerate() {
        if event.kind == EventKind::TouchDown {
            fit_impulses(robot, gait, layout, e, &mut x, params.friction);
        }
    }
    fill_power_slacks(robot, layout, transcription.cost_integral, &mut x);
    fill_frost_variables(transcription, &mut x, params.friction);
    x
}

/// Sets the variables of FROST's row forms from the motion in `x`, where the problem has them:
/// each domain's Bezier coefficients (from its first point's position and velocity and the
/// least-squares fit of its accelerations, [`bezier::coefficients`]) and their period (the
/// duration), its stance feet's anchors (where they are at its first point, on the ground), and
/// the impulses of a lift-off impact (the least-squares momentum balance, clipped into the
/// friction cone of `mu`).
pub fn fill_frost_variables(transcription: &Transcription, x: &mut [f64], mu: f64) {
    let (robot, gait, layout) = (&transcription.robot, &transcription.gait, &transcription.layout);
    for (d, vars) in layout.domains.iter().enumerate() {
        let last = vars.points.len() - 1;
        let phases: Vec<f64> = (0..=last).map(|k| k as f64 / last as f64).collect();
        if let Some(start) = vars.coefficients {
            for (j, joint) in robot.map.joints().iter().enumerate() {
                let c = joint.coord;
                let first = &vars.points[0];
                let accelerations: Vec<f64> = vars.points.iter().map(|p| x[p.rdd + c]).collect();
                let duration = x[vars.duration];
                let (alpha, _) =
                    bezier::coefficients(x[first.r + c], x[first.rd + c], duration, &phases, &accelerations);
                let at = start + j * bezier::COEFFICIENTS;
                x[at..at + bezier::COEFFICIENTS].copy_from_slice(&alpha);
            }
        }
        if let Some(period) = vars.period {
            x[period] = x[vars.duration];
        }
        let r = x[vars.points[0].r..vars.points[0].r + robot.dim()].to_vec();
        for (&g, &anchor) in gait.domains[d].stance.iter().zip(&vars.anchors) {
            let position = robot.group_position(&r, g);
            for (k, &axis) in robot.force_axes.iter().enumerate() {
                x[anchor + k] = if axis == crate::transcription::contact::VERTICAL { 0.0 } else { position[axis] };
            }
        }
    }
    for (e, event) in gait.events.iter().enumerate() {
        if event.kind == EventKind::LiftOff && !layout.events[e].impulses.is_empty() {
            fit_impulses(robot, gait, layout, e, x, mu);
        }
    }
}

/// Sets the power slacks of every point to the positive and negative parts of `tau rdot`, and
/// each domain's energy sum to match them under the problem's integration rule.
pub fn fill_power_slacks(robot: &Robot, layout: &Layout, rule: CostIntegral, x: &mut [f64]) {
    for vars in &layout.domains {
        let intervals = (vars.points.len() - 1) / 2;
        let mut energy = 0.0;
        for (k, p) in vars.points.iter().enumerate() {
            for (j, joint) in robot.map.joints().iter().enumerate() {
                let power = x[p.tau + j] * x[p.rd + joint.coord];
                x[p.power_pos + j] = power.max(0.0);
                x[p.power_neg + j] = (-power).max(0.0);
                energy += power.abs() * joint.motors.len() as f64 * cost_weight(rule, k, intervals);
            }
        }
        x[vars.energy] = energy;
    }
}

/// Least-squares torques and stance forces on the equations of motion at one point, forces
/// clipped into the friction cone. The groups in `lifting` lift off at this point: their forces
/// are zero (as their bounds fix them) and are no unknowns of the fit.
fn fit_torques_and_forces(
    robot: &Robot,
    domain: &crate::gait::Domain,
    p: &crate::transcription::layout::PointVars,
    x: &mut [f64],
    mu: f64,
    lifting: &[usize],
) {
    let n = robot.dim();
    let m = robot.num_joints();
    let fd = robot.force_dim();
    let unknowns = m + fd * domain.stance.len();
    let pushing: Vec<bool> = domain.stance.iter().map(|g| !lifting.contains(g)).collect();
    let columns: Vec<usize> = (0..unknowns).filter(|&i| i < m || pushing[(i - m) / fd]).collect();
    let (r, rd, rdd) = (x[p.r..p.r + n].to_vec(), x[p.rd..p.rd + n].to_vec(), x[p.rdd..p.rdd + n].to_vec());
    let residual = |u: &[f64]| robot.dynamics_residual(&r, &rd, &rdd, &u[..m], &domain.stance, &u[m..]);
    let zero = vec![0.0; unknowns];
    let b = residual(&zero);
    let mut a = DMatrix::zeros(n, columns.len());
    for (col, &i) in columns.iter().enumerate() {
        let mut e = zero.clone();
        e[i] = 1.0;
        let ri = residual(&e);
        for row in 0..n {
            a[(row, col)] = b[row] - ri[row];
        }
    }
    let reduced = a.svd(true, true).solve(&DVector::from_vec(b), 1e-9).expect("SVD solve");
    let mut solution = vec![0.0; unknowns];
    for (col, &i) in columns.iter().enumerate() {
        solution[i] = reduced[col];
    }
    x[p.tau..p.tau + m].copy_from_slice(&solution[..m]);
    for (k, &start) in p.forces.iter().enumerate() {
        clip_into_cone(&solution[m + k * fd..m + (k + 1) * fd], mu, &mut x[start..start + fd]);
    }
}

/// Least-squares impulses of a touch-down, clipped into the friction cone.
fn fit_impulses(robot: &Robot, gait: &Gait, layout: &Layout, e: usize, x: &mut [f64], mu: f64) {
    let n = robot.dim();
    let fd = robot.force_dim();
    let event = &gait.events[e];
    let (before, after) = (layout.last(event.from), layout.first(event.to));
    let stance = &gait.stance_after(e);
    let r = x[before.r..before.r + n].to_vec();
    // The post-impact velocity in the landing domain's frame (through the mirror at its wrap).
    let next: Vec<f64> = x[after.rd..after.rd + n].to_vec();
    let next = match robot.mirror.as_ref().filter(|_| gait.crosses_mirror(e)) {
        Some(mirror) => mirror.apply(&next),
        None => next,
    };
    let jump: Vec<f64> = (0..n).map(|c| next[c] - x[before.rd + c]).collect();
    let q = robot.map.position(&r);
    let b = robot.mass_times(&q, &jump);
    let unknowns = fd * stance.len();
    let mut a = DMatrix::zeros(n, unknowns);
    for (k, &g) in stance.iter().enumerate() {
        for c in 0..fd {
            let mut f = vec![0.0; fd];
            f[c] = 1.0;
            let col = robot.group_generalized_force(&q, g, &f);
            for row in 0..n {
                a[(row, k * fd + c)] = col[row];
            }
        }
    }
    let solution = a.svd(true, true).solve(&DVector::from_vec(b), 1e-9).expect("SVD solve");
    for (k, &start) in layout.events[e].impulses.iter().enumerate() {
        clip_into_cone(&solution.as_slice()[k * fd..(k + 1) * fd], mu, &mut x[start..start + fd]);
    }
}

/// Writes `f` (tangential components, then the normal one) into `out` with the normal component
/// made non-negative and the tangential part scaled into the cone `|f_t| <= mu f_n`.
fn clip_into_cone(f: &[f64], mu: f64, out: &mut [f64]) {
    let (tangential, normal) = (&f[..f.len() - 1], f[f.len() - 1].max(0.0));
    let size = tangential.iter().map(|t| t * t).sum::<f64>().sqrt();
    let scale = if size > mu * normal { mu * normal / size } else { 1.0 };
    for (o, t) in out.iter_mut().zip(tangential) {
        *o = t * scale;
    }
    out[f.len() - 1] = normal;
}
