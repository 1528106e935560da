//! The authors' problem (`problems/authors_code/`): a solution meets its own settings, checked
//! from the solution's numbers (the friction pyramid, the left Riemann cost) and by `verify`'s
//! full-model kinematics (clearance windows, stance foot boxes); only the relaxed families use
//! their slack.

use std::path::Path;

use gaitopt::problem::{CostIntegral, FrictionModel, Problem};
use gaitopt::solve::{solve, SolveOptions};
use gaitopt::transcription::objective::cost_weight;
use gaitopt::verify::{verify_against, Tolerances};

fn authors(name: &str) -> Problem {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("problems/authors_code").join(name);
    let mut problem = Problem::load(&path).unwrap();
    problem.file.ipopt.insert("print_level".into(), 0.into());
    problem
}

#[test]
fn an_authors_problem_solution_meets_its_pyramid_windows_boxes_and_left_sum() {
    let problem = authors("bg_2ms.json");
    let file = &problem.file;
    assert_eq!(file.friction_model, FrictionModel::Pyramid);
    assert_eq!(file.cost_integral, CostIntegral::LeftRiemann);
    assert!(!file.impulse_bounds);
    for d in &file.gait.domains {
        assert_eq!(d.intervals, if d.stance.len() == 1 { 10 } else { 5 }, "{}", d.name);
    }
    let solution = solve(&problem, &SolveOptions::default(), |_| true).unwrap();
    assert!(solution.converged, "{}", solution.status);

    // The pyramid |f_x| <= 0.6 / sqrt 2 f_z, not the cone.
    let bound = 0.6 / 2f64.sqrt();
    for d in &solution.domains {
        for p in &d.points {
            for f in &p.forces {
                assert!(f[0].abs() <= bound * f[1] + 1e-6, "{}: force {f:?} outside the pyramid", d.name);
            }
        }
    }

    // The objective is the left Riemann sum over every point but the last of each domain, each
    // weighing h / 2, of every motor's |tau v|, over m g times the distance.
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
    let cot = work / (mass * 9.81 * (x(last) - x(first)));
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
