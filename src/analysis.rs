//! What a solved gait means physically: each joint's positive and negative work, split into its
//! leg's stance and swing; the whole body's angular momentum about its centre of mass on the
//! pitch axis, split into the torso and each leg pair; and the kinetic energy the impacts take.
//!
//! It reads a solution and the robot; it changes neither. The numbers' types ([`Analysis`]) are
//! part of the solution file, in [`crate::solution`].

use crate::gait::{EventKind, Gait};
use crate::model;
use crate::robot::Robot;
use crate::solution::{Analysis, DomainMomentum, JointWork, SolutionFile};
use crate::transcription::objective::simpson_weight;

/// Analyses a solution of `gait` on `robot`.
pub fn analyze(robot: &Robot, gait: &Gait, solution: &SolutionFile) -> Analysis {
    let joints = robot.map.joints();
    let mut work: Vec<JointWork> = joints
        .iter()
        .map(|j| JointWork { joint: robot.map.names()[j.coord].clone(), ..JointWork::default() })
        .collect();
    for (d, domain) in solution.domains.iter().enumerate() {
        let intervals = (domain.points.len() - 1) / 2;
        let h = domain.duration / intervals as f64;
        for (k, p) in domain.points.iter().enumerate() {
            let weight = simpson_weight(k, intervals) * h / 6.0;
            for (j, joint) in joints.iter().enumerate() {
                let power = p.tau[j] * p.rd[joint.coord] * joint.motors.len() as f64 * weight;
                let w = &mut work[j];
                let (positive, negative) = if gait.domains[d].in_stance(joint.group) {
                    (&mut w.stance_positive, &mut w.stance_negative)
                } else {
                    (&mut w.swing_positive, &mut w.swing_negative)
                };
                if power > 0.0 {
                    *positive += power;
                } else {
                    *negative += power;
                }
            }
        }
    }
    let net_work =
        work.iter().map(|w| w.stance_positive + w.stance_negative + w.swing_positive + w.swing_negative).sum();

    let impact_losses = gait
        .events
        .iter()
        .filter(|e| e.kind == EventKind::TouchDown)
        .map(|e| {
            let before = solution.domains[e.from].points.last().expect("a domain has points");
            let after = &solution.domains[e.to].points[0];
            let q = robot.map.position(&before.r);
            let energy = |rd: &[f64]| model::kinetic_energy(&robot.model, &q, &robot.map.velocity(rd));
            energy(&before.rd) - energy(&after.rd)
        })
        .collect();

    let groups = body_groups(robot, gait);
    let angular_momentum = solution
        .domains
        .iter()
        .map(|domain| {
            let mut m = DomainMomentum {
                domain: domain.name.clone(),
                groups: vec![Vec::new(); gait.groups.len()],
                ..DomainMomentum::default()
            };
            for p in &domain.points {
                let (q, v) = (robot.map.position(&p.r), robot.map.velocity(&p.rd));
                let parts = model::angular_momentum_by_group(&robot.model, &q, &v, &groups);
                m.t.push(p.t);
                m.total.push(model::angular_momentum_about_com(&robot.model, &q, &v)[1]);
                m.torso.push(parts[0][1]);
                for (g, part) in parts[1..].iter().enumerate() {
                    m.groups[g].push(part[1]);
                }
            }
            m
        })
        .collect();
    Analysis { joint_work: work, net_work, impact_losses, angular_momentum }
}

/// The model's bodies by part: the root body (torso), then each contact group's leg bodies
/// (`<leg>_hip`, `<leg>_thigh`, `<leg>_calf` and whatever is merged into them).
fn body_groups(robot: &Robot, gait: &Gait) -> Vec<Vec<usize>> {
    let names = robot.model.body_names();
    let mut groups = vec![vec![0]];
    for group in &gait.groups {
        let bodies = (1..names.len())
            .filter(|&b| group.legs.iter().any(|leg| names[b].starts_with(&format!("{leg}_"))))
            .collect();
        groups.push(bodies);
    }
    groups
}
