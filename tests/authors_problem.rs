//! The authors' problem (`problems/authors_code/`): a solution meets its own settings, checked
//! from the solution's numbers (the friction pyramid on calf-frame forces, the left Riemann cost
//! with its constant work) and by `verify`'s
//! full-model kinematics (clearance windows, stance foot boxes); only the relaxed families use
//! their slack.

use std::path::Path;

use gaitopt::problem::{ContactFrame, CostIntegral, FrictionModel, LiftOffForce, Problem};
use gaitopt::solve::{solve, SolveOptions};
use gaitopt::transcription::objective::cost_weight;
use gaitopt::verify::{verify_against, Tolerances};

fn authors(name: &str) -> Problem {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("problems/authors_code").join(name);
    let problem = Problem::load(&path).unwrap();
    problem
        .edited(|file| {
            file.ipopt.insert("print_level".into(), 0.into());
        })
        .unwrap()
}

#[test]
fn an_authors_problem_solution_meets_its_pyramid_windows_boxes_and_left_sum() {
    let problem = authors("bg_2ms.json");
    let file = problem.file();
    assert_eq!(file.friction_model, FrictionModel::Pyramid);
    assert_eq!(file.cost_integral, CostIntegral::LeftRiemann);
    assert!(!file.impulse_bounds);
    for d in &file.gait.domains {
        assert_eq!(d.intervals, if d.stance.len() == 1 { 10 } else { 5 }, "{}", d.name);
    }
    let solution = solve(&problem, &SolveOptions::default(), |_| true).unwrap();
    assert!(solution.converged, "{}", solution.status);

    // The pyramid |b_x| <= 0.6 / sqrt 2 b_z, not the cone, on the force in the calf's frame
    // (`b = R_y(theta)^T f`, theta = pitch + thigh + calf of the pair), also at lift-off, where the
    // force is free (the published code's): somewhere a pair lifts off loaded.
    assert_eq!((file.friction_frame, file.lift_off_force), (ContactFrame::Calf, LiftOffForce::Free));
    let bound = 0.6 / 2f64.sqrt();
    let index = |name: &str| solution.coordinates.iter().position(|c| c == name).unwrap();
    let mut loaded_lift_off = 0.0f64;
    for d in &solution.domains {
        let spec = file.gait.domains.iter().find(|s| s.name == d.name).unwrap();
        for (k, p) in d.points.iter().enumerate() {
            for (group, f) in spec.stance.iter().zip(&p.forces) {
                let theta =
                    p.r[index("pitch")] + p.r[index(&format!("{group}_thigh"))] + p.r[index(&format!("{group}_calf"))];
                let (s, c) = theta.sin_cos();
                let (bx, bz) = (c * f[0] - s * f[1], s * f[0] + c * f[1]);
                assert!(bx.abs() <= bound * bz + 1e-6, "{}: calf-frame force ({bx}, {bz}) outside the pyramid", d.name);
                if k == d.points.len() - 1 {
                    loaded_lift_off = loaded_lift_off.max(f[1].abs());
                }
            }
        }
    }
    assert!(loaded_lift_off > 1.0, "a last stance point carries {loaded_lift_off} N");

    // The objective is the left Riemann sum over every point but the last of each domain, each
    // weighing h / 2, of every motor's |tau v|, over m g times the distance (12.454 kg: their
    // COT's hard-coded masses, the URDF's total).
    let mass = 12.454;
    let mut work = 0.0;
    for d in &solution.domains {
        let n = d.points.len() / 2;
        for (k, p) in d.points.iter().enumerate() {
            let power: f64 = p.tau.iter().enumerate().map(|(j, t)| 2.0 * (t * p.rd[3 + j]).abs()).sum();
            assert_eq!(cost_weight(CostIntegral::LeftRiemann, k, n) == 0.0, k == 2 * n);
            if k < 2 * n {
                work += power * d.duration / (2 * n) as f64;
            }
        }
    }
    let x = |p: &gaitopt::solution::PointSolution| p.r[0];
    let first = &solution.domains[0].points[0];
    let last = solution.domains.last().unwrap().points.last().unwrap();
    // Plus the published code's 1 J per domain (its work vectors start as ones).
    assert_eq!(file.cost_constant_per_domain, 1.0);
    let cot = (work + 4.0) / (mass * 9.81 * (x(last) - x(first)));
    let objective = solution.summary.cost_of_transport;
    assert!((cot - objective).abs() < 1e-6 * objective, "left sum {cot} vs objective {objective}");

    let report = verify_against(&solution, &problem, &Tolerances::default()).unwrap();
    assert!(report.passed, "{report}");
    for check in ["clearance windows", "stance foot boxes (x)", "friction (the problem's model) and unilateral force"] {
        let c = report.check(check).unwrap_or_else(|| panic!("`{check}` is checked:\n{report}"));
        assert!(c.tolerance.is_some() && c.passed, "{report}");
    }
    // The impulses are unbounded: reported, not judged.
    assert!(report.check("impulse friction (the problem's model)").unwrap().tolerance.is_none());
    // Only collocation, dynamics, stance-foot and virtual-constraint rows are relaxed: the
    // cycle's rows and the speed hold exactly, while the stance feet use the slack.
    for exact in ["periodicity of the coordinates", "average speed (x_end - x_start) / stride"] {
        let c = report.check(exact).unwrap();
        assert!(c.value < 1e-6, "{exact}: {:e}", c.value);
    }
    assert!(report.check("stance foot acceleration").unwrap().value > 1e-4, "{report}");
    // Without stance foot boxes the stride starts at x = 0; with them its start is free.
    assert!(x(first).abs() > 1e-6, "the boxes, not the bound, place the stride: x0 = {}", x(first));
}
