//! The controller's gait library on real solves: the shipped pronking problem solved at 1.9, 2.0
//! and 2.1 m/s, lifted into a library, written and read back, and evaluated. At the library's own
//! speeds the references reproduce the solutions (joint positions within 1e-9 of their Bezier
//! polynomials, torques and forces at the collocation points); between them they are continuous
//! in speed; velocities and accelerations are the time derivatives of the positions; bad input is
//! refused with a message that names it.

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use gaitopt::library::{Evaluator, GaitEntry, GaitLibrary, LibraryError, Lifter, Reference};
use gaitopt::problem::Problem;
use gaitopt::solution::SolutionFile;
use gaitopt::solve::{solve, SolveOptions};
use gaitopt::transcription::bezier;

const SPEEDS: [f64; 3] = [1.9, 2.0, 2.1];

struct Solved {
    problem: Problem,
    solutions: Vec<SolutionFile>,
    library: GaitLibrary,
}

/// The three solves and their library, made once for all tests of this file.
fn solved() -> &'static Solved {
    static SOLVED: OnceLock<Solved> = OnceLock::new();
    SOLVED.get_or_init(|| {
        let problem = Problem::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("problems/pf_2ms.json")).unwrap();
        let quiet = SolveOptions { ipopt_overrides: vec![("print_level".into(), 0.into())], ..SolveOptions::default() };
        let solutions: Vec<SolutionFile> = SPEEDS
            .iter()
            .map(|&speed| {
                let at_speed = problem.with_speed(speed).unwrap();
                let solution = solve(&at_speed, &quiet, |_| true).unwrap();
                assert!(solution.converged, "PF at {speed} m/s: {}", solution.status);
                solution
            })
            .collect();
        let lifter = Lifter::new(&problem).unwrap();
        let points =
            solutions.iter().map(|s| lifter.point(s, &format!("PF/{:.2}.solution.json", s.speed)).unwrap()).collect();
        let entry = GaitEntry {
            gait: "PF".into(),
            variant: "nominal".into(),
            joints: lifter.joints().to_vec(),
            groups: lifter.groups(),
            feasible_range: Some([SPEEDS[0], SPEEDS[2]]),
            points,
        };
        let library = GaitLibrary { description: "three pronking speeds".into(), gaits: vec![entry] };
        Solved { problem, solutions, library }
    })
}

fn pronking() -> Evaluator {
    solved().library.evaluator("PF", "nominal").unwrap()
}

fn at(evaluator: &Evaluator, speed: f64, time: f64) -> Reference {
    let mut reference = evaluator.reference();
    evaluator.evaluate(speed, time, &mut reference).unwrap();
    reference
}

fn largest_difference(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max)
}

/// A fresh folder for test `name`.
fn fresh_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("gaitopt-gait-library-{name}-{}", std::process::id()));
    std::fs::remove_dir_all(&dir).ok();
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn at_the_library_speeds_the_references_are_the_solutions() {
    let Solved { problem, solutions, library } = solved();
    // Through the file, as a controller reads it.
    let dir = fresh_dir("round-trip");
    library.save(&dir.join("library.json")).unwrap();
    let read = GaitLibrary::load(&dir.join("library.json")).unwrap();
    assert_eq!(read.gaits[0].points.len(), library.gaits[0].points.len());
    let evaluator = read.evaluator("PF", "nominal").unwrap();
    assert_eq!(evaluator.speeds().collect::<Vec<_>>(), SPEEDS);
    let joints = evaluator.joints();
    let groups = evaluator.groups();
    for solution in solutions {
        // The full joints each reduced joint drives, found by name: `<group>_<kind>` drives
        // `<leg>_<kind>_joint` of every leg of the group.
        let rows: Vec<Vec<usize>> = solution
            .joints
            .iter()
            .map(|name| {
                let group = problem.gait().groups.iter().find(|g| name.starts_with(&format!("{}_", g.name))).unwrap();
                let kind = &name[group.name.len() + 1..];
                group
                    .legs
                    .iter()
                    .map(|leg| joints.iter().position(|j| *j == format!("{leg}_{kind}_joint")).unwrap())
                    .collect()
            })
            .collect();
        let mut start = 0.0;
        let (mut worst_position, mut worst_velocity, mut worst_torque, mut worst_force) =
            (0.0f64, 0.0f64, 0.0f64, 0.0f64);
        for (d, domain) in solution.domains.iter().enumerate() {
            for point in domain.points.iter().filter(|p| p.s < 1.0) {
                let reference = at(&evaluator, solution.speed, start + point.s * domain.duration);
                assert_eq!(reference.domain, d);
                assert!((reference.phase - point.s).abs() < 1e-9, "{} vs {}", reference.phase, point.s);
                assert!((reference.stride_time - solution.summary.stride_time).abs() < 1e-12);
                for (j, full) in rows.iter().enumerate() {
                    let [value, slope, _] = bezier::evaluate(&domain.bezier[j], reference.phase);
                    for &f in full {
                        worst_position = worst_position.max((reference.positions[f] - value).abs());
                        worst_velocity = worst_velocity.max((reference.velocities[f] - slope / domain.duration).abs());
                        worst_torque = worst_torque.max((reference.torques[f] - point.tau[j]).abs());
                    }
                }
                for (g, name) in groups.iter().enumerate() {
                    let stance = domain.stance.iter().position(|s| s == name);
                    assert_eq!(reference.in_stance[g], stance.is_some());
                    let expected = stance.map_or([0.0, 0.0], |k| [point.forces[k][0], point.forces[k][1]]);
                    worst_force = worst_force.max(largest_difference(&reference.forces[g], &expected));
                }
            }
            start += domain.duration;
        }
        assert!(worst_position < 1e-9, "{} m/s: positions off by {worst_position:e} rad", solution.speed);
        assert!(worst_velocity < 1e-7, "{} m/s: velocities off by {worst_velocity:e} rad/s", solution.speed);
        // At a collocation point the quadratic passes through the solution's value (the phase
        // found from the time differs from the point's by rounding only).
        assert!(worst_torque < 1e-6, "{} m/s: torques off by {worst_torque:e} N m", solution.speed);
        assert!(worst_force < 1e-6, "{} m/s: forces off by {worst_force:e} N", solution.speed);
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn between_the_library_speeds_the_references_are_continuous_in_speed() {
    let evaluator = pronking();
    // A time inside the first domain at every speed, so that the domain does not change.
    let solutions = &solved().solutions;
    let time = 0.5 * solutions.iter().map(|s| s.domains[0].duration).fold(f64::INFINITY, f64::min);
    let step = 1e-5;
    let steps = ((SPEEDS[2] - SPEEDS[0]) / step).round() as usize;
    let mut previous = at(&evaluator, SPEEDS[0], time);
    let (mut largest_step, mut largest_torque_step) = (0.0f64, 0.0f64);
    for i in 1..=steps {
        let speed = (SPEEDS[0] + i as f64 * step).min(SPEEDS[2]);
        let reference = at(&evaluator, speed, time);
        largest_step = largest_step.max(largest_difference(&reference.positions, &previous.positions));
        largest_torque_step = largest_torque_step.max(largest_difference(&reference.torques, &previous.torques));
        assert!((reference.stride_time - previous.stride_time).abs() < 1e-3 * step.sqrt());
        previous = reference;
    }
    // The whole range changes the references far more than any small step does.
    let (slow, fast) = (at(&evaluator, SPEEDS[0], time), at(&evaluator, SPEEDS[2], time));
    let spread = largest_difference(&slow.positions, &fast.positions);
    let torque_spread = largest_difference(&slow.torques, &fast.torques);
    assert!(spread > 1e-3, "the speeds differ too little to test: {spread}");
    assert!(largest_step < spread * 100.0 * step / (SPEEDS[2] - SPEEDS[0]), "{largest_step} of {spread}");
    assert!(largest_torque_step < torque_spread * 100.0 * step / (SPEEDS[2] - SPEEDS[0]), "{largest_torque_step}");
    // Across the middle library speed the two segments meet.
    let (below, above) = (at(&evaluator, SPEEDS[1] - 1e-9, time), at(&evaluator, SPEEDS[1] + 1e-9, time));
    assert!(largest_difference(&below.positions, &above.positions) < 1e-7);
    assert!(largest_difference(&below.torques, &above.torques) < 1e-5);
    // Halfway between two speeds the durations are halfway between theirs.
    let middle = at(&evaluator, 0.5 * (SPEEDS[0] + SPEEDS[1]), time);
    let halfway = 0.5 * (solutions[0].summary.stride_time + solutions[1].summary.stride_time);
    assert!((middle.stride_time - halfway).abs() < 1e-12);
}

#[test]
fn velocities_and_accelerations_are_the_time_derivatives_of_the_positions() {
    let evaluator = pronking();
    let h = 1e-6;
    for speed in [SPEEDS[0], 1.9537, SPEEDS[1], 2.071] {
        let stride = at(&evaluator, speed, 0.0).stride_time;
        let mut checked = 0;
        for i in 1..40 {
            let time = stride * i as f64 / 40.0;
            let (before, here, after) =
                (at(&evaluator, speed, time - h), at(&evaluator, speed, time), at(&evaluator, speed, time + h));
            if before.domain != here.domain || after.domain != here.domain {
                continue;
            }
            checked += 1;
            for j in 0..here.positions.len() {
                let velocity = (after.positions[j] - before.positions[j]) / (2.0 * h);
                let acceleration = (after.velocities[j] - before.velocities[j]) / (2.0 * h);
                let scale = 1.0 + here.velocities[j].abs();
                assert!((velocity - here.velocities[j]).abs() < 1e-5 * scale, "{speed} m/s, t {time}: joint {j}");
                let scale = 1.0 + here.accelerations[j].abs();
                assert!(
                    (acceleration - here.accelerations[j]).abs() < 1e-4 * scale,
                    "{speed} m/s, t {time}: joint {j}"
                );
            }
        }
        assert!(checked > 30, "{checked}");
    }
}

#[test]
fn time_is_taken_modulo_the_stride() {
    let evaluator = pronking();
    let speed = 2.03;
    let here = at(&evaluator, speed, 0.123);
    for shift in [-2.0, 1.0, 7.0] {
        let other = at(&evaluator, speed, 0.123 + shift * here.stride_time);
        assert_eq!(other.domain, here.domain);
        assert!(largest_difference(&other.positions, &here.positions) < 1e-9);
        assert!((other.time_in_stride - here.time_in_stride).abs() < 1e-9);
    }
}

#[test]
fn bad_speeds_times_and_gaits_are_refused_with_what_is_wrong() {
    let evaluator = pronking();
    let mut reference = evaluator.reference();
    for speed in [1.8, 2.2, f64::NAN] {
        let error = evaluator.evaluate(speed, 0.0, &mut reference).unwrap_err();
        assert!(matches!(error, LibraryError::SpeedOutOfRange { .. }), "{error}");
        assert!(error.to_string().contains("outside the feasible range 1.900 to 2.100 m/s"), "{error}");
    }
    let error = evaluator.evaluate(2.0, f64::INFINITY, &mut reference).unwrap_err();
    assert!(matches!(error, LibraryError::BadTime { .. }), "{error}");
    let error = solved().library.evaluator("BG", "nominal").unwrap_err();
    assert!(error.to_string().contains("no gait `BG` on variant `nominal` (it has PF/nominal)"), "{error}");
    let error = solved().library.evaluator("PF", "f10").unwrap_err();
    assert!(matches!(error, LibraryError::UnknownGait { .. }), "{error}");

    // A range that runs past the points: a speed that failed would be bridged.
    let mut library = solved().library.clone();
    library.gaits[0].feasible_range = Some([1.9, 2.2]);
    let error = library.evaluator("PF", "nominal").unwrap_err();
    assert!(error.to_string().contains("not the feasible range"), "{error}");
    // Points outside the range are not used: only 2.0 to 2.1 is evaluated.
    library.gaits[0].feasible_range = Some([2.0, 2.1]);
    let narrow = library.evaluator("PF", "nominal").unwrap();
    assert_eq!(narrow.speeds().collect::<Vec<_>>(), [2.0, 2.1]);
    assert!(narrow.evaluate(1.95, 0.0, &mut reference).is_err());
    library.gaits[0].feasible_range = None;
    let error = library.evaluator("PF", "nominal").unwrap_err();
    assert!(error.to_string().contains("no feasible range"), "{error}");
}

/// A 3-D gait's library carries (x, y, z) forces: the references give three components, and at
/// the library's own samples they are the library's. Made from the pronking library with a
/// lateral component added to every force.
#[test]
fn three_component_forces_come_back_in_the_references() {
    let mut json: serde_json::Value = serde_json::from_str(&solved().library.to_json()).unwrap();
    for point in json["gaits"][0]["points"].as_array_mut().unwrap() {
        for domain in point["domains"].as_array_mut().unwrap() {
            for row in domain["forces"].as_array_mut().unwrap() {
                for force in row.as_array_mut().unwrap() {
                    let f = force.as_array().unwrap().clone();
                    let lateral = 0.1 * f[0].as_f64().unwrap();
                    *force = serde_json::json!([f[0], lateral, f[1]]);
                }
            }
        }
    }
    let dir = fresh_dir("spatial");
    let file = dir.join("library.json");
    std::fs::write(&file, json.to_string()).unwrap();
    let spatial = GaitLibrary::load(&file).unwrap().evaluator("PF", "nominal").unwrap();
    let planar = pronking();
    for time in [0.0, 0.013, 0.05, 0.11] {
        let (a, b) = (at(&spatial, 2.03, time), at(&planar, 2.03, time));
        assert!(largest_difference(&a.positions, &b.positions) < 1e-9);
        for (f3, f2) in a.forces.iter().zip(&b.forces) {
            assert_eq!(f3.len(), 3);
            let expected = [f2[0], 0.1 * f2[0], f2[1]];
            assert!(largest_difference(f3, &expected) < 1e-9, "{f3:?} against {expected:?}");
        }
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn malformed_and_old_library_files_are_named_with_their_field() {
    let dir = fresh_dir("malformed");
    let file = dir.join("library.json");
    let mut json: serde_json::Value = serde_json::from_str(&solved().library.to_json()).unwrap();

    std::fs::write(&file, "{ \"description\": \"cut\", \"gaits\": [").unwrap();
    let error = GaitLibrary::load(&file).unwrap_err().to_string();
    assert!(error.starts_with(&file.display().to_string()), "{error}");

    let mut short = json.clone();
    short["gaits"][0]["points"][1]["domains"][0]["bezier"][3].as_array_mut().unwrap().pop();
    std::fs::write(&file, short.to_string()).unwrap();
    let error = GaitLibrary::load(&file).unwrap_err().to_string();
    assert!(error.contains("field `gaits[0].points[1].domains[0].bezier[3]`: needs 6 finite coefficients"), "{error}");
    assert!(error.starts_with(&file.display().to_string()), "{error}");

    let mut wrong_type = json.clone();
    wrong_type["gaits"][0]["points"][0]["speed"] = "fast".into();
    std::fs::write(&file, wrong_type.to_string()).unwrap();
    let error = GaitLibrary::load(&file).unwrap_err().to_string();
    assert!(error.contains("field `gaits[0].points[0].speed`"), "{error}");

    let mut unknown_group = json.clone();
    unknown_group["gaits"][0]["points"][2]["domains"][0]["stance"][1] = "middle".into();
    std::fs::write(&file, unknown_group.to_string()).unwrap();
    let error = GaitLibrary::load(&file).unwrap_err().to_string();
    assert!(error.contains("field `gaits[0].points[2].domains[0].stance[1]`: `middle` is not one of"), "{error}");

    // Forces of another size than (x, z) or (x, y, z), or of mixed sizes, are refused.
    let mut four = json.clone();
    four["gaits"][0]["points"][0]["domains"][0]["forces"][0][0].as_array_mut().unwrap().push(0.0.into());
    std::fs::write(&file, four.to_string()).unwrap();
    let error = GaitLibrary::load(&file).unwrap_err().to_string();
    assert!(error.contains("field `gaits[0].points[0].domains[0].forces[0]`"), "{error}");
    assert!(error.contains("2 (x, z) or 3 (x, y, z) components"), "{error}");

    // A library of an earlier version (no groups, phases, torques or forces) still loads, and
    // its evaluator says what is missing.
    let entry = &mut json["gaits"][0];
    entry.as_object_mut().unwrap().remove("groups");
    for point in entry["points"].as_array_mut().unwrap() {
        for domain in point["domains"].as_array_mut().unwrap() {
            for field in ["phases", "torques", "forces"] {
                domain.as_object_mut().unwrap().remove(field);
            }
        }
    }
    std::fs::write(&file, json.to_string()).unwrap();
    let old = GaitLibrary::load(&file).unwrap();
    assert_eq!(old.nearest("PF", 2.04).unwrap().speed, 2.0);
    let error = old.evaluator("PF", "nominal").unwrap_err().to_string();
    assert!(error.contains("has no torques and forces"), "{error}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_library_read_back_holds_every_value_written() {
    // Every float of the file parses to the value that was written (not one ulp off: a domain
    // duration one ulp longer moves a domain boundary past a time that lies on it).
    let library = &solved().library;
    let dir = fresh_dir("exact-round-trip");
    library.save(&dir.join("library.json")).unwrap();
    let read = GaitLibrary::load(&dir.join("library.json")).unwrap();
    assert!(read == *library, "the library read back differs from the one written");
    std::fs::remove_dir_all(&dir).ok();
}
