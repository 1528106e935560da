//! A gait in full (3-D) coordinates from a cold start: the trot at 2 m/s converges, meets every
//! constraint of the NLP, and passes the independent check in the full model with all 18 rows of
//! the equations of motion judged, per-foot forces inside their cones, the hips moving.

use std::path::Path;

use gaitopt::problem::Problem;
use gaitopt::solve::{solve, SolveOptions};
use gaitopt::verify::{verify_against, Tolerances};

#[test]
fn a_cold_trot_in_full_coordinates_converges_and_verifies_with_every_row() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("problems/trot_2ms.json");
    let problem = Problem::load(&path).unwrap();
    let options = SolveOptions { ipopt_overrides: vec![("print_level".into(), 0.into())], ..SolveOptions::default() };
    let solution = solve(&problem, &options, |_| true).unwrap();
    let s = &solution.summary;
    assert!(solution.converged, "{}", solution.status);
    assert!(s.max_violation < 1e-6, "largest violation {:e}: {:?}", s.max_violation, s.violations);
    assert_eq!(solution.coordinates.len(), 18, "{:?}", solution.coordinates);
    assert_eq!(solution.joints.len(), 12, "{:?}", solution.joints);
    assert!((0.1..0.6).contains(&s.stride_time), "stride time {}", s.stride_time);
    assert!((0.1..0.8).contains(&s.cost_of_transport), "cost of transport {}", s.cost_of_transport);

    // Every foot carries its own 3-D force inside the exact cone, and the hips are free.
    let mu = problem.file().friction;
    let mut hip_travel: f64 = 0.0;
    for d in &solution.domains {
        for p in &d.points {
            for f in &p.forces {
                assert_eq!(f.len(), 3);
                assert!(
                    f[0].hypot(f[1]) <= mu * f[2] + 1e-6 * (1.0 + f[2]),
                    "{}: force {f:?} outside the cone",
                    d.name
                );
            }
        }
        let hip = solution.coordinates.iter().position(|c| c == "FR_hip_joint").unwrap();
        let (lo, hi) =
            d.points.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), p| (l.min(p.r[hip]), h.max(p.r[hip])));
        hip_travel = hip_travel.max(hi - lo);
    }
    assert!(hip_travel > 1e-3, "the FR hip moves (travel {hip_travel} rad)");

    let report = verify_against(&solution, &problem, &Tolerances::default()).unwrap();
    assert!(report.passed, "verification failed:\n{report}");
    for name in ["equations of motion: base rows (x, y, z, yaw, pitch, roll)", "equations of motion: leg joint rows"] {
        let check = report.check(name).unwrap_or_else(|| panic!("`{name}` is checked"));
        assert!(check.tolerance.is_some() && check.passed, "{name}: {check:?}");
    }
    assert!(report.held_joint_torques.is_empty(), "nothing is held in full coordinates");
}

/// The same trot on half a stride with the mirror symmetry: half the variables, a stride twice
/// the half's domains, every foot's duty factor alike, and the mirrored wrap verified by
/// `verify`'s own mirror of the coordinates.
#[test]
fn a_mirrored_half_stride_trot_converges_and_verifies() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("problems");
    let half = Problem::load(&dir.join("trot_half_2ms.json")).unwrap();
    let whole = Problem::load(&dir.join("trot_2ms.json")).unwrap();
    assert_eq!(half.gait().describe(), "D1 -LO(FR,RL)-> T1 -TD(FL,RR)-> D1");
    let options = SolveOptions { ipopt_overrides: vec![("print_level".into(), 0.into())], ..SolveOptions::default() };
    let size = |p: &Problem| gaitopt::solve::prepare(p, &options).unwrap().layout.len;
    assert!(2 * size(&half) <= size(&whole) + 16, "half {} against whole {}", size(&half), size(&whole));
    let solution = solve(&half, &options, |_| true).unwrap();
    assert!(solution.converged, "{}", solution.status);
    let s = &solution.summary;
    let half_time: f64 = solution.domains.iter().map(|d| d.duration).sum();
    assert!((s.stride_time - 2.0 * half_time).abs() < 1e-12, "stride {} of half {half_time}", s.stride_time);
    assert!(s.duty_factor.iter().all(|&d| (d - s.duty_factor[0]).abs() < 1e-9 && d > 0.0), "{:?}", s.duty_factor);
    let report = verify_against(&solution, &half, &Tolerances::default()).unwrap();
    assert!(report.passed, "verification failed:\n{report}");
    assert!(report.check("impact: momentum balance, driven rows").is_some_and(|c| c.passed));

    // The library holds the whole stride: the half and its mirror image, which begins where the
    // half ends (each joint's polynomial at the end of T1 is the mirror image's at the start of
    // D1'), the hips with their sign changed.
    let point = gaitopt::library::Lifter::new(&half).unwrap().point(&solution, "trot.solution.json").unwrap();
    let names: Vec<&str> = point.domains.iter().map(|d| d.name.as_str()).collect();
    assert_eq!(names, ["D1", "T1", "D1'", "T1'"]);
    assert_eq!(point.domains[2].stance, ["FL", "RR"]);
    let joints = gaitopt::library::Lifter::new(&half).unwrap().joints().to_vec();
    let (end, start) = (&point.domains[1], &point.domains[2]);
    for (j, name) in joints.iter().enumerate() {
        let gap = (end.bezier[j].last().unwrap() - start.bezier[j][0]).abs();
        assert!(
            gap < 1e-3,
            "{name}: the half ends at {} and its mirror image starts at {}",
            end.bezier[j].last().unwrap(),
            start.bezier[j][0]
        );
    }
    let hip = |d: &gaitopt::library::LibraryDomain, leg: &str| {
        d.bezier[joints.iter().position(|n| *n == format!("{leg}_hip_joint")).unwrap()][2]
    };
    assert!((hip(&point.domains[2], "FL") + hip(&point.domains[0], "FR")).abs() < 1e-12);
}
