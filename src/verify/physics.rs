//! The physics `verify` evaluates: the lift of a solution's named coordinates into the full
//! model, the full equations of motion and impact residuals, the friction cone, and the reduced
//! constrained dynamics with its impact map and forward simulation.

use nalgebra::{DMatrix, DVector};

use super::{mismatch, VerifyError};
use crate::gait::ContactGroup;
use crate::model::{self, Model};

/// Names of the floating-base coordinates, in full-coordinate order.
pub const BASE_NAMES: [&str; 6] = ["x", "y", "z", "yaw", "pitch", "roll"];
/// World axes of a sagittal contact force (x and z).
pub const SAGITTAL_FORCE_AXES: [usize; 2] = [0, 2];
/// World axes of a 3-D contact force.
pub const SPATIAL_FORCE_AXES: [usize; 3] = [0, 1, 2];

/// The map from a solution's named coordinates into the full model: `q = G r` (the held
/// coordinates are 0), `v = G rdot`, `a = G rddot`, and the torque variables onto the motors.
/// Sagittal names (`<group>_<kind>`) drive every leg of their group; a model joint's own name
/// drives that joint (full coordinates).
#[derive(Clone, Debug)]
pub struct CoordinateLift {
    /// Names of the reduced coordinates.
    names: Vec<String>,
    /// For each full coordinate, the reduced coordinate it copies, or `None` if held at 0.
    source: Vec<Option<usize>>,
    /// For each torque variable, its reduced coordinate.
    joint_coord: Vec<usize>,
    /// For each torque variable, the full coordinates of the motors it drives.
    motors: Vec<Vec<usize>>,
    /// For each reduced coordinate of a leg, its group index and joint kind (`thigh`, `calf`).
    leg: Vec<Option<(usize, String)>>,
}

impl CoordinateLift {
    /// Builds the lift from the coordinate names (base names such as `x`, `z`, `pitch`; model
    /// joint names; or `<group>_<kind>` with the model joints `<leg>_<kind>_joint` of every leg
    /// of the group) and the torque names (each one of the coordinates).
    pub fn new(
        model: &Model,
        coordinates: &[String],
        joints: &[String],
        groups: &[ContactGroup],
    ) -> Result<CoordinateLift, VerifyError> {
        let nq = model.nq();
        let actuated = model.actuated_joint_names();
        let mut source = vec![None; nq];
        let mut leg = vec![None; coordinates.len()];
        for (c, name) in coordinates.iter().enumerate() {
            let field = format!("coordinates[{c}]");
            let mut full = Vec::new();
            if let Some(b) = BASE_NAMES.iter().position(|n| n == name) {
                full.push(b);
            } else if let Some(j) = actuated.iter().position(|n| n == name) {
                full.push(model::BASE_DOF + j);
                let group = groups.iter().position(|g| g.legs.iter().any(|l| name.starts_with(&format!("{l}_"))));
                let kind = crate::coords::JointKind::from_joint_name(name).name();
                leg[c] = group.map(|g| (g, kind.to_string()));
            } else {
                let (g, group) = groups
                    .iter()
                    .enumerate()
                    .find(|(_, g)| name.strip_prefix(g.name.as_str()).is_some_and(|rest| rest.starts_with('_')))
                    .ok_or_else(|| {
                        mismatch(
                            &field,
                            format!("`{name}` is neither a base coordinate nor `<contact group>_<joint kind>`"),
                        )
                    })?;
                let kind = &name[group.name.len() + 1..];
                for l in &group.legs {
                    let joint = format!("{l}_{kind}_joint");
                    let j = actuated.iter().position(|n| *n == joint).ok_or_else(|| {
                        mismatch(&field, format!("`{name}` needs the model joint `{joint}`, which does not exist"))
                    })?;
                    full.push(model::BASE_DOF + j);
                }
                leg[c] = Some((g, kind.to_string()));
            }
            for i in full {
                if source[i].is_some() {
                    return Err(mismatch(
                        &field,
                        format!("`{name}` drives a full coordinate that another coordinate drives too"),
                    ));
                }
                source[i] = Some(c);
            }
        }
        let mut joint_coord = Vec::new();
        let mut motors = Vec::new();
        for (j, name) in joints.iter().enumerate() {
            let c = coordinates
                .iter()
                .position(|n| n == name)
                .ok_or_else(|| mismatch(format!("joints[{j}]"), format!("`{name}` is not one of the coordinates")))?;
            let driven: Vec<usize> = (model::BASE_DOF..nq).filter(|&i| source[i] == Some(c)).collect();
            if driven.is_empty() {
                return Err(mismatch(format!("joints[{j}]"), format!("`{name}` drives no motor of the model")));
            }
            joint_coord.push(c);
            motors.push(driven);
        }
        Ok(CoordinateLift { names: coordinates.to_vec(), source, joint_coord, motors, leg })
    }

    /// Number of reduced coordinates.
    pub fn dim(&self) -> usize {
        self.names.len()
    }

    /// The world axes of a contact force: x, y and z where the coordinates move the trunk
    /// sideways, x and z (sagittal) otherwise.
    pub fn force_axes(&self) -> &'static [usize] {
        if self.source[1].is_some() {
            &SPATIAL_FORCE_AXES
        } else {
            &SAGITTAL_FORCE_AXES
        }
    }

    /// Names of the reduced coordinates.
    pub fn names(&self) -> &[String] {
        &self.names
    }

    /// The full vector `G r` (coordinates, velocities or accelerations alike).
    pub fn full(&self, r: &[f64]) -> Vec<f64> {
        self.source.iter().map(|s| s.map_or(0.0, |i| r[i])).collect()
    }

    /// The reduced generalized force `G^T w` of a full one.
    pub fn project(&self, w: &[f64]) -> Vec<f64> {
        let mut out = vec![0.0; self.dim()];
        for (s, &wi) in self.source.iter().zip(w) {
            if let Some(i) = s {
                out[*i] += wi;
            }
        }
        out
    }

    /// `G^T A G` of a full square matrix.
    fn project_matrix(&self, a: &DMatrix<f64>) -> DMatrix<f64> {
        let n = self.dim();
        let mut out = DMatrix::zeros(n, n);
        for (i, si) in self.source.iter().enumerate() {
            for (j, sj) in self.source.iter().enumerate() {
                if let (Some(a_), Some(b_)) = (si, sj) {
                    out[(*a_, *b_)] += a[(i, j)];
                }
            }
        }
        out
    }

    /// The full joint torques `S tau` (length `nq`, zero on the base) of the torque variables.
    pub fn full_torque(&self, tau: &[f64]) -> Vec<f64> {
        let mut out = vec![0.0; self.source.len()];
        for (motors, &t) in self.motors.iter().zip(tau) {
            for &i in motors {
                out[i] = t;
            }
        }
        out
    }

    /// The contact group and joint kind (`thigh`, `calf`, ...) of reduced coordinate `c`, if it
    /// is a leg joint.
    pub fn leg(&self, c: usize) -> Option<(usize, &str)> {
        self.leg[c].as_ref().map(|(g, kind)| (*g, kind.as_str()))
    }

    /// The tightest of the URDF limits of the motors torque variable `j` drives.
    pub fn tightest_limits(&self, model: &Model, j: usize) -> model::JointLimits {
        let all = model.joint_limits();
        let each = self.motors[j].iter().map(|&i| &all[i - model::BASE_DOF]);
        each.fold(
            model::JointLimits {
                lower: f64::NEG_INFINITY,
                upper: f64::INFINITY,
                velocity: f64::INFINITY,
                effort: f64::INFINITY,
            },
            |acc, l| model::JointLimits {
                lower: acc.lower.max(l.lower),
                upper: acc.upper.min(l.upper),
                velocity: acc.velocity.min(l.velocity),
                effort: acc.effort.min(l.effort),
            },
        )
    }

    /// Whether full coordinate `i` is held at 0 (not driven by any reduced coordinate).
    pub fn is_held(&self, i: usize) -> bool {
        self.source[i].is_none()
    }

    /// The reduced coordinate of each torque variable.
    pub fn joint_coordinates(&self) -> &[usize] {
        &self.joint_coord
    }

    /// Number of motors each torque variable drives.
    pub fn motor_counts(&self) -> Vec<usize> {
        self.motors.iter().map(Vec::len).collect()
    }
}

/// `M(q) a + h(q, v) - tau - sum_c J_c(q)^T f_c`, the residual of the full equations of motion;
/// `tau` is the full generalized force of the motors (zero on the base), `foot_forces` pairs a
/// contact index with its world force.
pub fn equations_of_motion_residual(
    model: &Model,
    q: &[f64],
    v: &[f64],
    a: &[f64],
    tau: &[f64],
    foot_forces: &[(usize, [f64; 3])],
) -> Vec<f64> {
    let mut out = vec![0.0; model.nq()];
    model::inverse_dynamics(model, q, v, a, &mut out);
    for (o, t) in out.iter_mut().zip(tau) {
        *o -= t;
    }
    subtract_contact_terms(model, q, foot_forces, &mut out);
    out
}

/// `M(q) (v+ - v-) - sum_c J_c(q)^T Lambda_c`, the residual of a plastic impact in the full model;
/// `jump` is `v+ - v-`, `foot_impulses` pairs a contact index with its world impulse.
pub fn impact_residual(model: &Model, q: &[f64], jump: &[f64], foot_impulses: &[(usize, [f64; 3])]) -> Vec<f64> {
    let mut out = (model::mass_matrix(model, q) * DVector::from_column_slice(jump)).as_slice().to_vec();
    subtract_contact_terms(model, q, foot_impulses, &mut out);
    out
}

fn subtract_contact_terms(model: &Model, q: &[f64], foot_forces: &[(usize, [f64; 3])], out: &mut [f64]) {
    let n = model.nq();
    for &(c, f) in foot_forces {
        let jac = model::contact_jacobian(model, q, c);
        for (i, o) in out.iter_mut().enumerate() {
            *o -= (0..3).map(|k| jac[k * n + i] * f[k]).sum::<f64>();
        }
    }
}

/// How far a force lies outside the friction cone `|f_t| <= mu f_n`, `f_n >= 0` (0 inside);
/// `tangential` is the size of the tangential part (its norm for the cone, its largest
/// component for the pyramid).
pub fn friction_violation(tangential: f64, normal: f64, mu: f64) -> f64 {
    (tangential.abs() - mu * normal).max(-normal).max(0.0)
}

/// A group force along the world axes `axes` (`(f_x, f_z)` or `(f_x, f_y, f_z)`) shared equally
/// by the group's feet, as world forces per foot (the components off `axes` 0).
pub fn split_over_feet(feet: &[usize], axes: &[usize], force: &[f64]) -> Vec<(usize, [f64; 3])> {
    let w = 1.0 / feet.len() as f64;
    let mut world = [0.0; 3];
    for (&axis, f) in axes.iter().zip(force) {
        world[axis] = f * w;
    }
    feet.iter().map(|&c| (c, world)).collect()
}

/// The reduced constrained dynamics of one stance set: `G^T M G rddot - sum_g (J_g G)^T f_g =
/// G^T (S tau - h)` with `J_g G rddot + Jdot_g v = 0` for each stance group, `J_g` the mean of the
/// group's feet along the lift's force axes and `f_g` the group's force shared equally by its
/// feet.
pub struct ReducedDynamics<'a> {
    /// The full model.
    pub model: &'a Model,
    /// The lift of the reduced coordinates.
    pub lift: &'a CoordinateLift,
    /// Contact indices of the feet of each stance group.
    pub stance: Vec<Vec<usize>>,
}

impl ReducedDynamics<'_> {
    /// Rows `J_g G` (along the force axes, per group) and the bias `Jdot_g v` of the stance
    /// groups.
    fn constraint_rows(&self, q: &[f64], v: &[f64]) -> (DMatrix<f64>, Vec<f64>) {
        let n = self.lift.dim();
        let nq = self.model.nq();
        let zero = vec![0.0; nq];
        let axes = self.lift.force_axes();
        let mut jac = DMatrix::zeros(axes.len() * self.stance.len(), n);
        let mut bias = vec![0.0; jac.nrows()];
        for (g, feet) in self.stance.iter().enumerate() {
            let w = 1.0 / feet.len() as f64;
            for &c in feet {
                let full = model::contact_jacobian(self.model, q, c);
                let acc = model::contact_acceleration(self.model, q, v, &zero, c);
                for (k, &axis) in axes.iter().enumerate() {
                    let row = axes.len() * g + k;
                    let projected = self.lift.project(&full[axis * nq..(axis + 1) * nq]);
                    for (i, p) in projected.iter().enumerate() {
                        jac[(row, i)] += w * p;
                    }
                    bias[row] += w * acc[axis];
                }
            }
        }
        (jac, bias)
    }

    /// Solves `[A, -J^T; J, 0] [x; f] = [b; c]` and splits the result.
    fn solve_kkt(
        &self,
        a: DMatrix<f64>,
        jac: &DMatrix<f64>,
        b: Vec<f64>,
        c: Vec<f64>,
    ) -> Option<(Vec<f64>, Vec<Vec<f64>>)> {
        let n = a.nrows();
        let m = jac.nrows();
        let mut k = DMatrix::zeros(n + m, n + m);
        k.view_mut((0, 0), (n, n)).copy_from(&a);
        k.view_mut((0, n), (n, m)).copy_from(&(-jac.transpose()));
        k.view_mut((n, 0), (m, n)).copy_from(jac);
        let rhs = DVector::from_iterator(n + m, b.into_iter().chain(c));
        let sol = k.lu().solve(&rhs)?;
        if !sol.iter().all(|x| x.is_finite()) {
            return None;
        }
        let d = self.lift.force_axes().len();
        let forces = (0..self.stance.len()).map(|g| sol.as_slice()[n + d * g..n + d * (g + 1)].to_vec()).collect();
        Some((sol.as_slice()[..n].to_vec(), forces))
    }

    /// Accelerations `rddot` and group forces of the constrained dynamics at `(r, rdot)` under
    /// the torque variables `tau`; `None` if the system is singular.
    pub fn accelerations(&self, r: &[f64], rd: &[f64], tau: &[f64]) -> Option<(Vec<f64>, Vec<Vec<f64>>)> {
        let (q, v) = (self.lift.full(r), self.lift.full(rd));
        let zero = vec![0.0; self.model.nq()];
        let mut h = vec![0.0; self.model.nq()];
        model::inverse_dynamics(self.model, &q, &v, &zero, &mut h);
        let s_tau = self.lift.full_torque(tau);
        let generalized: Vec<f64> = s_tau.iter().zip(&h).map(|(t, h)| t - h).collect();
        let mass = self.lift.project_matrix(&model::mass_matrix(self.model, &q));
        let (jac, bias) = self.constraint_rows(&q, &v);
        self.solve_kkt(mass, &jac, self.lift.project(&generalized), bias.iter().map(|b| -b).collect())
    }

    /// The plastic impact of the stance groups at `(r, rdot-)`: `rdot+` with `J_g G rdot+ = 0`
    /// and the group impulses; `None` if the system is singular.
    pub fn impact(&self, r: &[f64], rd_minus: &[f64]) -> Option<(Vec<f64>, Vec<Vec<f64>>)> {
        let q = self.lift.full(r);
        let mass = self.lift.project_matrix(&model::mass_matrix(self.model, &q));
        let momentum = (&mass * DVector::from_column_slice(rd_minus)).as_slice().to_vec();
        let (jac, _) = self.constraint_rows(&q, &vec![0.0; self.model.nq()]);
        let zeros = vec![0.0; jac.nrows()];
        self.solve_kkt(mass, &jac, momentum, zeros)
    }
}

/// One state of a forward simulation.
#[derive(Clone, Debug)]
pub struct SimulatedState {
    /// Time since the start of the simulation, s.
    pub t: f64,
    /// Coordinates.
    pub r: Vec<f64>,
    /// Velocities.
    pub rd: Vec<f64>,
}

/// Integrates the constrained dynamics from `(r0, rd0)` over `duration` with `steps` classical
/// Runge-Kutta steps under the torques `torque(t)`; returns the `steps + 1` states.
pub fn simulate(
    dynamics: &ReducedDynamics<'_>,
    r0: &[f64],
    rd0: &[f64],
    duration: f64,
    steps: usize,
    torque: impl Fn(f64) -> Vec<f64>,
) -> Result<Vec<SimulatedState>, VerifyError> {
    let n = r0.len();
    let dt = duration / steps as f64;
    let derivative = |t: f64, r: &[f64], rd: &[f64]| -> Result<Vec<f64>, VerifyError> {
        dynamics
            .accelerations(r, rd, &torque(t))
            .map(|(rdd, _)| rdd)
            .ok_or_else(|| VerifyError::Singular { context: format!("forward simulation at t = {t:.4} s") })
    };
    let shifted = |x: &[f64], dx: &[f64], s: f64| -> Vec<f64> { x.iter().zip(dx).map(|(a, b)| a + s * b).collect() };
    let mut states = vec![SimulatedState { t: 0.0, r: r0.to_vec(), rd: rd0.to_vec() }];
    for step in 0..steps {
        let t = step as f64 * dt;
        let SimulatedState { r, rd, .. } = states.last().expect("starts with the initial state");
        let (k1r, k1v) = (rd.clone(), derivative(t, r, rd)?);
        let (r2, v2) = (shifted(r, &k1r, dt / 2.0), shifted(rd, &k1v, dt / 2.0));
        let k2v = derivative(t + dt / 2.0, &r2, &v2)?;
        let (r3, v3) = (shifted(r, &v2, dt / 2.0), shifted(rd, &k2v, dt / 2.0));
        let k3v = derivative(t + dt / 2.0, &r3, &v3)?;
        let (r4, v4) = (shifted(r, &v3, dt), shifted(rd, &k3v, dt));
        let k4v = derivative(t + dt, &r4, &v4)?;
        let combine = |x: &[f64], a: &[f64], b: &[f64], c: &[f64], d: &[f64]| -> Vec<f64> {
            (0..n).map(|i| x[i] + dt / 6.0 * (a[i] + 2.0 * b[i] + 2.0 * c[i] + d[i])).collect()
        };
        let next_r = combine(r, &k1r, &v2, &v3, &v4);
        let next_rd = combine(rd, &k1v, &k2v, &k3v, &k4v);
        states.push(SimulatedState { t: t + dt, r: next_r, rd: next_rd });
    }
    Ok(states)
}

/// The quadratic interpolant through the points of a domain (knot, midpoint, knot on each
/// interval, as Hermite-Simpson collocation implies for its controls) at phase `s` in [0, 1].
pub fn interpolate_quadratic(points: &[Vec<f64>], s: f64) -> Vec<f64> {
    let intervals = (points.len() - 1) / 2;
    let u = s.clamp(0.0, 1.0) * intervals as f64;
    let i = (u.floor() as usize).min(intervals - 1);
    let w = u - i as f64;
    let weights = [2.0 * (w - 0.5) * (w - 1.0), -4.0 * w * (w - 1.0), 2.0 * w * (w - 0.5)];
    let (a, b, c) = (&points[2 * i], &points[2 * i + 1], &points[2 * i + 2]);
    (0..a.len()).map(|k| weights[0] * a[k] + weights[1] * b[k] + weights[2] * c[k]).collect()
}

/// The mirror image of a solution's coordinates across the sagittal plane, found by `verify`
/// itself: `m[c] = sign[c] * r[source[c]]`. Base `y`, `yaw` and `roll` change sign; a joint becomes
/// the joint of the mirrored leg (`mirror_legs` pairs leg prefixes) with the name's prefix
/// swapped, with the sign under which that leg's foot moves as the mirror image of the first's
/// (probed from the zero configuration in the full model).
pub fn mirror_of_coordinates(
    model: &Model,
    lift: &CoordinateLift,
    feet: &[(String, usize)],
    mirror_legs: &[(String, String)],
) -> Result<(Vec<usize>, Vec<f64>), VerifyError> {
    let names = lift.names();
    let n = names.len();
    let (mut source, mut sign): (Vec<usize>, Vec<f64>) = ((0..n).collect(), vec![1.0; n]);
    let foot_of = |leg: &str| feet.iter().find(|(l, _)| l == leg).map(|&(_, c)| c);
    for (c, name) in names.iter().enumerate() {
        if ["y", "yaw", "roll"].contains(&name.as_str()) {
            sign[c] = -1.0;
            continue;
        }
        let Some((leg, other)) = mirror_legs.iter().find_map(|(a, b)| {
            let prefixed = |l: &String| name.strip_prefix(l.as_str()).is_some_and(|rest| rest.starts_with('_'));
            if prefixed(a) {
                Some((a, b))
            } else if prefixed(b) {
                Some((b, a))
            } else {
                None
            }
        }) else {
            continue;
        };
        let partner_name = format!("{other}{}", &name[leg.len()..]);
        let partner = names
            .iter()
            .position(|m| *m == partner_name)
            .ok_or_else(|| mismatch(format!("coordinates[{c}]"), format!("`{name}` has no mirror `{partner_name}`")))?;
        let (Some(foot), Some(mirrored_foot)) = (foot_of(leg), foot_of(other)) else {
            return Err(mismatch(format!("coordinates[{c}]"), format!("no foot of leg `{leg}` or `{other}`")));
        };
        let probe = |coordinate: usize, angle: f64, contact: usize| {
            let mut r = vec![0.0; n];
            r[coordinate] = angle;
            model::contact_position(model, &lift.full(&r), contact)
        };
        let moved = probe(c, 0.3, foot);
        let reflected = [moved[0], -moved[1], moved[2]];
        let miss = |s: f64| {
            let p = probe(partner, 0.3 * s, mirrored_foot);
            (0..3).map(|k| (p[k] - reflected[k]).abs()).fold(0.0, f64::max)
        };
        source[c] = partner;
        sign[c] = if miss(1.0) <= miss(-1.0) { 1.0 } else { -1.0 };
        if miss(sign[c]) > 1e-6 {
            return Err(mismatch(
                format!("coordinates[{c}]"),
                format!("the legs `{leg}` and `{other}` of the model are not mirror images"),
            ));
        }
    }
    Ok((source, sign))
}
