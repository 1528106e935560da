//! The authors' FROST libraries imported: the layout against FROST's own parse, the coordinate
//! map against the model's kinematics, their cost against their CostValue, and the import's files.

use std::path::{Path, PathBuf};

use gaitopt::frost::library::{FrostLibrary, Stride};

fn data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/authors").join(name)
}

/// The largest difference between two strides, entry by entry (durations for the times).
fn largest_difference(a: &Stride, b: &Stride) -> f64 {
    let mut worst = 0.0f64;
    let mut diff = |x: &[f64], y: &[f64]| {
        assert_eq!(x.len(), y.len());
        for (u, v) in x.iter().zip(y) {
            worst = worst.max((u - v).abs());
        }
    };
    for (p, q) in a.phases.iter().zip(&b.phases) {
        diff(&[p.duration()], &[q.duration()]);
        for (rows_p, rows_q) in [(&p.x, &q.x), (&p.dx, &q.dx), (&p.ddx, &q.ddx), (&p.u, &q.u)] {
            assert_eq!(rows_p.len(), rows_q.len());
            for (u, v) in rows_p.iter().zip(rows_q) {
                diff(u, v);
            }
        }
        for (fp, fq) in p.forces.iter().zip(&q.forces) {
            diff(&fp.concat(), &fq.concat());
        }
        diff(&p.foot_positions.concat(), &q.foot_positions.concat());
        diff(&p.atime, &q.atime);
        diff(&p.ptime, &q.ptime);
    }
    for (j, k) in a.jumps.iter().zip(&b.jumps) {
        for (u, v) in [(&j.x, &k.x), (&j.dx, &k.dx), (&j.xn, &k.xn), (&j.dxn, &k.dxn)] {
            diff(u, v);
        }
        diff(&j.impulses.concat(), &k.impulses.concat());
    }
    worst
}

#[test]
fn unpacking_sol_reproduces_frosts_own_parse_on_the_nominal_libraries() {
    for (file, gait, speeds) in
        [("PF_GaitLibrary.mat", "PF", 47), ("BE_GaitLibrary.mat", "BE", 32), ("B0_GaitLibrary.mat", "B0", 15)]
    {
        let library = FrostLibrary::read(&data(file), gait).unwrap();
        assert_eq!(library.entries.len(), speeds, "{file}");
        for entry in &library.entries {
            let recorded = entry.recorded.as_ref().unwrap_or_else(|| panic!("{file} {}: no gait", entry.field));
            // `gait` is `sol` parsed by FROST: the same numbers (durations from `tspan` to rounding).
            let worst = largest_difference(&entry.stride, recorded);
            assert!(worst <= 1e-12, "{file} {}: differs by {worst:e}", entry.field);
        }
    }
}

use gaitopt::frost::import::{coordinate_order, cost_value_offset, full_coordinates, their_objective};
use gaitopt::frost::library::{FrostGait, FEET};
use gaitopt::model::{self, Model};
use gaitopt::problem::ParameterCopies;

const EXE: &str = env!("CARGO_BIN_EXE_gaitopt");

/// A fresh, empty folder for test `name`, removed when dropped.
fn fresh_dir(name: &str) -> tempfile::TempDir {
    tempfile::Builder::new().prefix(&format!("gaitopt-frost-{name}-")).tempdir().unwrap()
}

fn a1(urdf: &str) -> Model {
    let feet: Vec<String> = FEET.iter().map(|f| format!("{f}_foot")).collect();
    let feet: Vec<&str> = feet.iter().map(String::as_str).collect();
    Model::from_urdf_file(&data(urdf), &feet).unwrap()
}

#[test]
fn their_objective_recomputed_from_the_trajectory_is_their_cost_value() {
    // The left Riemann sum of sum_k |u_k qdot_k| dt over m g times the distance, at every speed.
    let weight = a1("a1Default.urdf").total_mass() * model::GRAVITY;
    for (file, gait) in [("PF_GaitLibrary.mat", "PF"), ("BE_GaitLibrary.mat", "BE")] {
        let library = FrostLibrary::read(&data(file), gait).unwrap();
        for entry in &library.entries {
            let ratio = their_objective(&entry.stride, weight, 0.0) / entry.cost_value;
            assert!((ratio - 1.0).abs() < 5e-3, "{file} {} at {} m/s: ratio {ratio}", entry.field, entry.velocity);
        }
    }
    let pf = FrostLibrary::read(&data("PF_GaitLibrary.mat"), "PF").unwrap();
    let slow = pf.entries.iter().find(|e| (e.velocity - 0.5).abs() < 1e-9).unwrap();
    assert!((their_objective(&slow.stride, weight, 0.0) - 0.4617).abs() < 1e-4);
}

#[test]
fn the_other_libraries_cost_values_hold_four_joules_more() {
    // B0 (nominal) and the shifted libraries do not follow the rule: their CostValue is the same
    // sum plus 4 J over m g d (B0 at 0.5 m/s: 0.464 against 0.347), at every speed, to 1e-6 J.
    for (file, gait, urdf) in [
        ("B0_GaitLibrary.mat", "B0", "a1Default.urdf"),
        ("GaitLibrary_BG_f10.mat", "BG", "a1f10.urdf"),
        ("GaitLibrary_B2_b10.mat", "B2", "a1b10.urdf"),
    ] {
        let weight = a1(urdf).total_mass() * model::GRAVITY;
        let library = FrostLibrary::read(&data(file), gait).unwrap();
        for entry in &library.entries {
            let offset = cost_value_offset(&entry.stride, weight, entry.cost_value);
            assert!((offset - 4.0).abs() < 1e-5, "{file} {}: {offset} J", entry.field);
            assert!(their_objective(&entry.stride, weight, 0.0) < 0.99 * entry.cost_value);
        }
    }
}

#[test]
fn stance_feet_are_on_the_ground_in_our_models_kinematics() {
    // FROST holds a stance foot's position at the phase's first node and its acceleration at
    // every node, all within 1e-3: at touch-down the foot is on the ground to that slack; later
    // in the stance it drifts (measured up to 1.8 cm).
    let cases = [
        ("PF_GaitLibrary.mat", "PF", "a1Default.urdf"),
        ("BE_GaitLibrary.mat", "BE", "a1Default.urdf"),
        ("B0_GaitLibrary.mat", "B0", "a1Default.urdf"),
        ("GaitLibrary_BG_f10.mat", "BG", "a1f10.urdf"),
        ("GaitLibrary_B2_b10.mat", "B2", "a1b10.urdf"),
    ];
    for (file, gait, urdf) in cases {
        let model = a1(urdf);
        let order = coordinate_order(&model).unwrap();
        let frost = FrostGait::named(gait).unwrap();
        let library = FrostLibrary::read(&data(file), gait).unwrap();
        let (mut first, mut any) = (0.0f64, 0.0f64);
        for entry in &library.entries {
            for (spec, phase) in frost.phases.iter().zip(&entry.stride.phases) {
                for (i, &foot) in spec.stance.iter().enumerate() {
                    let c = model.contact_names().iter().position(|n| *n == format!("{}_foot", FEET[foot])).unwrap();
                    for (k, x) in phase.x.iter().enumerate() {
                        let p = model::contact_position(&model, &full_coordinates(&order, x), c);
                        any = any.max(p[2].abs());
                        if k == 0 {
                            first = first.max(p[2].abs());
                            // Where FROST holds the foot (its `p` parameter), in x too.
                            assert!((p[0] - phase.foot_positions[i][0]).abs() < 2e-3, "{file} {}", entry.field);
                            assert!(phase.foot_positions[i][2].abs() < 1e-9);
                        }
                    }
                }
            }
        }
        assert!(first < 1.5e-3, "{file}: a stance foot {first} m off the ground at its first node");
        assert!(any < 0.025, "{file}: a stance foot {any} m off the ground");
    }
}

/// The authors' URDF as FROST models it: FROST merges each foot link (0.06 kg) into its calf at
/// the calf joint, not at the foot (measured: with this model the flight phases' equations of
/// motion hold to 1e-2, with the URDF's they miss by up to 40 N). The model changes are those of
/// the authors' problem files (`problems/authors_code`), so that the two agree.
fn frost_like_model() -> Model {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("problems/authors_code/pf_2ms.json");
    let problem = gaitopt::problem::Problem::load(&path).unwrap();
    let feet: Vec<String> = FEET.iter().map(|f| format!("{f}_foot")).collect();
    let feet: Vec<&str> = feet.iter().map(String::as_str).collect();
    Model::from_urdf_file_with_changes(
        &data("a1Default.urdf"),
        &feet,
        &problem.file().model_changes,
        problem.file().urdf_reading,
    )
    .unwrap()
}

#[test]
fn forces_taken_from_the_calf_frames_balance_the_equations_of_motion() {
    // In the full 18-coordinate model, node by node: M a + h = B u + sum_feet J^T R_calf f.
    let model = frost_like_model();
    let order = coordinate_order(&model).unwrap();
    for (file, gait, speed) in [("PF_GaitLibrary.mat", "PF", 0.5), ("BE_GaitLibrary.mat", "BE", 2.0)] {
        let frost = FrostGait::named(gait).unwrap();
        let library = FrostLibrary::read(&data(file), gait).unwrap();
        let entry = library.entries.iter().find(|e| (e.velocity - speed).abs() < 1e-6).unwrap();
        let (mut with_rotation, mut world) = (0.0f64, 0.0f64);
        for (spec, phase) in frost.phases.iter().zip(&entry.stride.phases) {
            for k in 0..phase.x.len() {
                let q = full_coordinates(&order, &phase.x[k]);
                let v = full_coordinates(&order, &phase.dx[k]);
                let a = full_coordinates(&order, &phase.ddx[k]);
                let mut residual = vec![0.0; q.len()];
                model::inverse_dynamics(&model, &q, &v, &a, &mut residual);
                let u = full_coordinates(&order, &[vec![0.0; 6], phase.u[k].clone()].concat());
                let mut rotated = residual.iter().zip(&u).map(|(r, u)| r - u).collect::<Vec<_>>();
                let mut unrotated = rotated.clone();
                for (i, &foot) in spec.stance.iter().enumerate() {
                    let c = model.contact_names().iter().position(|n| *n == format!("{}_foot", FEET[foot])).unwrap();
                    let jac = model::contact_jacobian(&model, &q, c);
                    let rows = model::contact_body_rotation(&model, &q, c);
                    let f = phase.forces[i][k];
                    let f_world = rows.map(|r| r[0] * f[0] + r[1] * f[1] + r[2] * f[2]);
                    for (j, (ro, un)) in rotated.iter_mut().zip(unrotated.iter_mut()).enumerate() {
                        for axis in 0..3 {
                            *ro -= jac[axis * q.len() + j] * f_world[axis];
                            *un -= jac[axis * q.len() + j] * f[axis];
                        }
                    }
                }
                with_rotation = rotated.iter().fold(with_rotation, |m, r| m.max(r.abs()));
                world = unrotated.iter().fold(world, |m, r| m.max(r.abs()));
            }
        }
        assert!(with_rotation < 0.05, "{file} at {speed} m/s: residual {with_rotation} N or N m");
        assert!(world > 10.0, "{file}: taken as world forces they would balance too ({world})");
    }
}

fn import(args: &[&str]) -> std::process::Output {
    let out = std::process::Command::new(EXE).arg("import-frost").args(args).output().unwrap();
    assert!(out.status.code().is_some(), "killed");
    out
}

/// The rows of `import.csv` as maps from column to value (no field of these rows holds a comma
/// inside quotes except `verify_exact`, which is read by position before it).
fn csv_rows(path: &Path) -> Vec<std::collections::HashMap<String, String>> {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header: Vec<String> = lines.next().unwrap().split(',').map(String::from).collect();
    lines
        .map(|line| {
            // Split on commas outside quotes.
            let (mut fields, mut field, mut quoted) = (Vec::new(), String::new(), false);
            for ch in line.chars() {
                match ch {
                    '"' => quoted = !quoted,
                    ',' if !quoted => fields.push(std::mem::take(&mut field)),
                    c => field.push(c),
                }
            }
            fields.push(field);
            assert_eq!(fields.len(), header.len(), "{line}");
            header.iter().cloned().zip(fields).collect()
        })
        .collect()
}

#[test]
fn the_command_writes_solutions_that_verify_reads_and_warm_starts_accept() {
    let scratch = fresh_dir("cli");
    let dir = scratch.path();
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let (library, urdf) = (data("PF_GaitLibrary.mat"), data("a1Default.urdf"));
    let first = dir.join("first");
    let (library, urdf, first_s) = (library.to_str().unwrap(), urdf.to_str().unwrap(), first.to_str().unwrap());
    let out = import(&[library, "--gait", "PF", "--model", urdf, "-o", first_s, "--speeds", "0.5,2", "--no-resolve"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let rows = csv_rows(&first.join("import.csv"));
    assert_eq!(rows.len(), 2);
    assert_eq!(rows[0]["speed"], "0.50");
    assert!((rows[0]["cost_their_objective"].parse::<f64>().unwrap() - 0.461651).abs() < 1e-6);
    // Their solutions miss our model's equations of motion (FROST's model puts the foot masses at
    // the knees), so `verify` fails them and says where; it finds the problem beside the file.
    assert!(rows[0]["verify_exact"].starts_with("equations of motion"), "{:?}", rows[0]);
    let verify = std::process::Command::new(EXE).arg("verify").arg(first.join("0.50.solution.json")).output().unwrap();
    assert_eq!(verify.status.code(), Some(2), "{}", String::from_utf8_lossy(&verify.stderr));
    // The solution's summary holds our cost from its slacks (Simpson's rule on their grid).
    let solution = gaitopt::solution::SolutionFile::load(&first.join("0.50.solution.json")).unwrap();
    let cost_exact: f64 = rows[0]["cost_exact"].parse().unwrap();
    assert!((solution.summary.cost_of_transport - cost_exact).abs() < 1e-6);
    assert_eq!(solution.domains.iter().map(|d| d.points.len()).collect::<Vec<_>>(), [21, 11]);

    // Measured against its own problem, the generic violation is the summary's, and the exact
    // problem on 10 intervals per domain re-solves from it (resampled) to an optimum that verifies.
    let second = dir.join("second");
    let their = first.join("0.50.problem.json");
    let exact = root.join("problems/pf_2ms.json");
    let args = [
        library,
        "--gait",
        "PF",
        "--model",
        urdf,
        "-o",
        second.to_str().unwrap(),
        "--speeds",
        "0.5",
        "--their-problem",
        their.to_str().unwrap(),
        "--exact-problem",
        exact.to_str().unwrap(),
    ];
    let out = import(&args);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let row = &csv_rows(&second.join("import.csv"))[0];
    let violation: f64 = row["max_violation_their_problem"].parse().unwrap();
    assert!((violation / solution.summary.max_violation - 1.0).abs() < 1e-3, "{row:?}");
    assert_eq!(row["max_violation_their_problem_family"], "dynamics");
    let resolved: f64 = row["resolved_exact_cot"].parse().expect("the exact re-solve converged");
    assert!((0.3..0.8).contains(&resolved), "{row:?}");
    let verify =
        std::process::Command::new(EXE).arg("verify").arg(second.join("0.50.exact.solution.json")).output().unwrap();
    assert!(verify.status.success(), "{}", String::from_utf8_lossy(&verify.stdout));
}

#[test]
fn bad_libraries_and_gaits_are_refused_with_the_file_and_field() {
    let scratch = fresh_dir("bad");
    let dir = scratch.path();
    let out_dir = dir.join("out");
    let out_dir = out_dir.to_str().unwrap();
    let library = data("PF_GaitLibrary.mat");
    let expect = |args: &[&str], needle: &str| {
        let out = import(args);
        let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
        assert_eq!(out.status.code(), Some(1), "{stderr}");
        assert!(stderr.contains(needle), "expected `{needle}` in: {stderr}");
    };
    let library_s = library.to_str().unwrap();
    expect(&[library_s, "--gait", "BX", "-o", out_dir], "unknown gait `BX`");
    expect(&[library_s, "--gait", "BE", "-o", out_dir], "field `PronkingPF.V{1}.sol`: has 5204 entries; gait BE");
    let text = dir.join("not.mat");
    std::fs::write(&text, "x".repeat(300)).unwrap();
    expect(&[text.to_str().unwrap(), "--gait", "PF", "-o", out_dir], "not.mat: not a MAT 5 file");
    let bytes = std::fs::read(&library).unwrap();
    let cut = dir.join("cut.mat");
    std::fs::write(&cut, &bytes[..bytes.len() / 2]).unwrap();
    expect(
        &[cut.to_str().unwrap(), "--gait", "PF", "-o", out_dir],
        "cut.mat: variable `(element 0 at byte 128)`: truncated",
    );
    let urdf = data("a1Default.urdf");
    let args = [library_s, "--gait", "PF", "--model", urdf.to_str().unwrap(), "-o", out_dir, "--speeds", "9.9"];
    expect(&args, "has no speed 9.9 m/s");
}

/// The largest violation per constraint family.
type Families = Vec<(String, f64)>;

/// The per-family violations of the authors' problem file `problem` (retargeted by the import) at
/// the imported speeds of `library`, and the same with one copy of the parameters per domain.
fn their_problem_violations(
    name: &str,
    library: &str,
    gait: &str,
    urdf: &str,
    problem: &str,
    speeds: &str,
) -> Vec<(String, Families, Families)> {
    let scratch = fresh_dir(name);
    let dir = scratch.path();
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let (library, urdf) = (data(library), data(urdf));
    let their = root.join("problems/authors_code/full").join(problem);
    let args = [
        library.to_str().unwrap(),
        "--gait",
        gait,
        "--model",
        urdf.to_str().unwrap(),
        "-o",
        dir.to_str().unwrap(),
        "--speeds",
        speeds,
        "--their-problem",
        their.to_str().unwrap(),
        "--no-resolve",
    ];
    let out = import(&args);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let rows = csv_rows(&dir.join("import.csv"));
    rows.iter()
        .map(|row| {
            let label = &row["speed"];
            // Their solution in their problem's coordinates (FROST's 18), as the import measured it.
            let solution_path = dir.join(format!("{label}.their_start.solution.json"));
            let solution = gaitopt::solution::SolutionFile::load(&solution_path).unwrap();
            let problem = gaitopt::problem::Problem::load(&dir.join(format!("{label}.their.problem.json"))).unwrap();
            let families = gaitopt::frost::import::violations_by_family(&problem, &solution, &solution_path).unwrap();
            let one_copy = problem.edited(|f| f.parameter_copies = ParameterCopies::PerDomain).unwrap();
            let per_domain =
                gaitopt::frost::import::violations_by_family(&one_copy, &solution, &solution_path).unwrap();
            // Their objective with the problem's constant per phase is their CostValue.
            let ratio = row["cost_their_objective"].parse::<f64>().unwrap() / row["cost_value"].parse::<f64>().unwrap();
            assert!((ratio - 1.0).abs() < 5e-3, "{name} {label}: ratio {ratio}");
            (label.clone(), families, per_domain)
        })
        .collect()
}

#[test]
fn imported_authors_solutions_meet_our_implementation_of_the_authors_problem() {
    // `problems/authors_code/full`: FROST's 18 coordinates, row forms and per-node copies of the
    // parameters, the URDF read as their FROST reads it, the impact at its post-impact
    // configuration, the PF and BE windows on the right feet. Every family holds within their
    // Ipopt's 1e-5 beyond the relaxation (measured on all 19 libraries at every speed: 1.0e-7).
    for (name, library, gait, urdf, problem, speeds) in [
        ("pf-their", "PF_GaitLibrary.mat", "PF", "a1Default.urdf", "pf_2ms.json", "0.5,2"),
        ("be-their", "BE_GaitLibrary.mat", "BE", "a1Default.urdf", "be_2ms.json", "1,3,3.3"),
        ("bg-their", "GaitLibrary_BG_f10.mat", "BG", "a1f10.urdf", "bg_2ms.json", "1,2"),
        ("b2-their", "GaitLibrary_B2_b10.mat", "B2", "a1b10.urdf", "b2_2ms.json", "2,3"),
    ] {
        for (speed, families, per_domain) in their_problem_violations(name, library, gait, urdf, problem, speeds) {
            let families_expected = [
                "friction",
                "stance anchor",
                "stance foot velocity",
                "stance foot acceleration",
                "phase period",
                "collocation",
            ];
            for family in families_expected {
                assert!(families.iter().any(|(f, _)| f == family), "{family} in {families:?}");
            }
            for (family, value) in &families {
                assert!(*value <= 1e-5, "{gait} {speed} m/s: {family} {value:.3e} beyond 1e-5");
            }
            // With one copy per domain (the first node's) their virtual constraints break the
            // relaxation where the rows are most sensitive to the period: BE at 3.3 m/s by 1e-3.
            let virtual_constraint = per_domain.iter().find(|(f, _)| f == "virtual constraint").unwrap().1;
            if gait == "BE" && speed == "3.30" {
                assert!(virtual_constraint > 1e-4, "{virtual_constraint:e}");
            }
        }
    }
}

#[test]
fn a_solution_whose_cycle_starts_elsewhere_warm_starts_the_rotated_cycle() {
    // The authors' BG starts at the rear stance (R, A, F, T); our exact BG at the front stance
    // (F, T, R, A). Their solution, imported in their order, starts our problem rotated: each of
    // our domains gets theirs of the same stance, the stride starts at 0 and ends one stride on.
    let scratch = fresh_dir("rotated");
    let dir = scratch.path();
    let (library, urdf) = (data("GaitLibrary_BG_f10.mat"), data("a1f10.urdf"));
    let their = Path::new(env!("CARGO_MANIFEST_DIR")).join("problems/authors_code/bg_2ms.json");
    let args = [
        library.to_str().unwrap(),
        "--gait",
        "BG",
        "--model",
        urdf.to_str().unwrap(),
        "-o",
        dir.to_str().unwrap(),
        "--speeds",
        "2",
        "--their-problem",
        their.to_str().unwrap(),
        "--no-resolve",
    ];
    let out = import(&args);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let path = dir.join("2.00.solution.json");
    let solution = gaitopt::solution::SolutionFile::load(&path).unwrap();
    let names: Vec<&str> = solution.domains.iter().map(|d| d.name.as_str()).collect();
    assert_eq!(names, ["R", "A", "F", "T"]);
    // Its problem, named relative to its folder, is found from there and from a folder below
    // (the one rule of every reader), and not when it is gone.
    assert_eq!(solution.problem, Path::new("2.00.problem.json"));
    assert_eq!(solution.problem_file(&path), Some(dir.join("2.00.problem.json")));
    assert_eq!(solution.problem_file(&dir.join("deeper/copy.solution.json")), Some(dir.join("2.00.problem.json")));
    let mut elsewhere = solution.clone();
    elsewhere.problem = "nowhere.problem.json".into();
    assert_eq!(elsewhere.problem_file(&path), None);

    let ours =
        gaitopt::problem::Problem::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("problems/bg_2ms.json")).unwrap();
    let ours_names: Vec<&str> = ours.gait().domains.iter().map(|d| d.name.as_str()).collect();
    assert_eq!(ours_names, ["F", "T", "R", "A"]);
    let robot = std::sync::Arc::new(ours.robot().unwrap());
    let transcription = gaitopt::transcription::Transcription::new(ours.file(), ours.gait(), robot);
    let layout = &transcription.layout;
    let (x, multipliers) =
        solution.warm_start(&path, ours.gait(), layout, gaitopt::solution::WarmStartPoint::Optimum).unwrap();
    assert!(multipliers.is_none(), "a rotated start has no multipliers");
    let forward = |p: &gaitopt::solution::PointSolution| p.r[0];
    let first_x = forward(&solution.domains[2].points[0]);
    let stride = forward(solution.domains[3].points.last().unwrap()) - forward(&solution.domains[0].points[0]);
    for (d, vars) in layout.domains.iter().enumerate() {
        let old = &solution.domains[(d + 2) % 4];
        assert_eq!(x[vars.duration], old.duration, "domain {d}");
        // Endpoints carry over exactly (resampling by phase keeps them), x shifted.
        let shift = if d < 2 { -first_x } else { stride - first_x };
        let (start, end) = (&vars.points[0], vars.points.last().unwrap());
        assert!((x[start.r] - (forward(&old.points[0]) + shift)).abs() < 1e-12, "domain {d}");
        assert!((x[end.r] - (forward(old.points.last().unwrap()) + shift)).abs() < 1e-12, "domain {d}");
        for c in 1..layout.dim {
            assert!((x[start.r + c] - old.points[0].r[c]).abs() < 1e-12, "domain {d} coordinate {c}");
        }
    }
    assert!(x[layout.first(0).r].abs() < 1e-12);
    // (their A ends within their 1e-3 continuity slack of where their F starts)
    assert!((x[layout.last(3).r] - stride).abs() < 2e-3);
    // Impulses follow their events: ours after T lands the rear (their event after T, index 3).
    assert_eq!(x[layout.events[1].impulses[0]..][..2], solution.events[3].impulses[0][..]);
}

#[test]
fn lift_offs_into_stance_are_verified_as_frosts_impacts() {
    // B0 lifts off twice, each time into a stance: FROST's lift-off is an impact of the feet that
    // stay down, and their library's impulses balance its velocity jumps.
    let scratch = fresh_dir("b0-lift-off");
    let dir = scratch.path();
    let (library, urdf) = (data("B0_GaitLibrary.mat"), data("a1Default.urdf"));
    let their = Path::new(env!("CARGO_MANIFEST_DIR")).join("problems/authors_code/full/b0_1ms.json");
    let args = [library.to_str().unwrap(), "--gait", "B0", "--model", urdf.to_str().unwrap()];
    let rest =
        ["-o", dir.to_str().unwrap(), "--speeds", "1", "--their-problem", their.to_str().unwrap(), "--no-resolve"];
    let out = import(&[&args[..], &rest[..]].concat());
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let solution = gaitopt::solution::SolutionFile::load(&dir.join("1.00.their_start.solution.json")).unwrap();
    let problem = gaitopt::problem::Problem::load(&dir.join("1.00.their.problem.json")).unwrap();
    let lift_offs =
        problem.gait().events.iter().enumerate().filter(|(_, e)| e.kind == gaitopt::gait::EventKind::LiftOff);
    for (e, event) in lift_offs {
        let stance = problem.gait().domains[event.to].stance.len();
        assert_eq!(solution.events[e].impulses.len(), stance, "event {e}: an impulse per foot that stays");
    }
    let report = gaitopt::verify_against(&solution, &problem, &gaitopt::Tolerances::default()).unwrap();
    let check = |name: &str| report.checks.iter().find(|c| c.name == name);
    assert!(check("continuity of the velocities at lift-off").is_none(), "no lift-off is judged as continuous");
    let momentum = check("impact: momentum balance, driven rows").expect("the impacts are checked");
    assert!(momentum.value < 5e-3, "{momentum:?}");
}
