//! `gaitopt report` and `gaitopt animate` on a small study made here: one solved B2 stride at
//! 2 m/s stands in for every gait's solution, the library rows are hand-made. Every figure is
//! written and holds the series it should; the key frames and the animation show the solved
//! positions (stance feet on the ground, the trunk where the solution has it).

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use gaitopt::problem::Problem;
use gaitopt::report::animate::{frames, svg, AnimationOptions};
use gaitopt::report::library::AuthorsLibrary;
use gaitopt::report::stick::{poses, StickModel};
use gaitopt::report::{write_report, ReportInput, StudyResults};
use gaitopt::solution::SolutionFile;
use gaitopt::solve::{solve, SolveOptions};

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// One B2 solve at 2 m/s for the whole test binary, saved in the test target's own temporary
/// folder (under `target/`, one file overwritten by each run).
fn solved() -> &'static (PathBuf, SolutionFile) {
    static SOLVED: OnceLock<(PathBuf, SolutionFile)> = OnceLock::new();
    SOLVED.get_or_init(|| {
        let problem = Problem::load(&root().join("problems/b2_2ms.json")).unwrap();
        let solution = solve(&problem, &SolveOptions::default(), |_| true).unwrap();
        assert!(solution.converged, "{}", solution.status);
        let file = Path::new(env!("CARGO_TARGET_TMPDIR")).join("report-figures-b2.solution.json");
        solution.save(&file).unwrap();
        (file, solution)
    })
}

/// Gaits and speeds of the hand-made library, and the COT of each (a bowl per gait).
const GAITS: [(&str, f64, f64); 4] = [("PF", 0.5, 4.0), ("BE", 0.5, 3.5), ("BG", 0.5, 3.5), ("B2", 0.5, 3.5)];

/// A study directory: library.csv with every gait from its first to its last speed in steps of
/// 0.5 (BG's 1.5 m/s failed), the solution kept at 0.5, 2.0, 3.0 and 3.5 m/s; removed when
/// dropped.
fn study_dir(name: &str) -> tempfile::TempDir {
    let (file, _) = solved();
    let scratch = tempfile::Builder::new().prefix(&format!("gaitopt-report-{name}-")).tempdir().unwrap();
    let dir = scratch.path();
    let mut csv = String::from(
        "gait,variant,speed,converged,cost_of_transport,stride_time,duty_factor,iterations,starts,best_start,wall_s,solution\n",
    );
    for (g, (gait, from, to)) in GAITS.iter().enumerate() {
        std::fs::create_dir_all(dir.join(gait)).unwrap();
        let mut v = *from;
        while v <= to + 1e-9 {
            let failed = *gait == "BG" && (v - 1.5).abs() < 1e-9;
            let kept = [0.5, 2.0, 3.0, 3.5].iter().any(|s| (s - v).abs() < 1e-9);
            let solution = if kept && !failed {
                let rel = format!("{gait}/{v:.2}.solution.json");
                std::fs::copy(file, dir.join(&rel)).unwrap();
                rel
            } else {
                String::new()
            };
            let cot = 0.3 + 0.05 * g as f64 + 0.04 * (v - 1.5) * (v - 1.5);
            csv.push_str(&format!(
                "{gait},nominal,{v:.2},{},{cot},{},{},50,3,0,1.0,{solution}\n",
                !failed,
                0.25 + 0.01 * v,
                0.5 - 0.02 * v
            ));
            v += 0.5;
        }
    }
    // BG on the f10 design (trunk centre of mass 100 mm forward) at 1.0 to 3.0 m/s.
    std::fs::create_dir_all(dir.join("BG.f10")).unwrap();
    for (k, v) in [1.0, 2.0, 3.0].iter().enumerate() {
        let rel = format!("BG.f10/{v:.2}.solution.json");
        std::fs::copy(file, dir.join(&rel)).unwrap();
        csv.push_str(&format!("BG,f10,{v:.2},true,{},0.3,0.45,50,3,0,1.0,{rel}\n", F10_COT[k]));
    }
    std::fs::write(dir.join("library.csv"), csv).unwrap();
    // The study file as a study writes it (the report reads only `reference_library`).
    let study = serde_json::json!({
        "gaits": { "BG": "bg_2ms.json" },
        "speeds": { "from": 1.0, "to": 3.0, "step": 0.5 },
        "seed_speed": 2.0,
        "cold_starts": 1,
        "option_sets": { "shipped": {} },
        "budget": { "warm": { "max_iterations": 100 }, "cold": { "max_iterations": 200 }, "hang_guard_seconds": 60 },
        "reference_library": "authors_gaitlib.csv"
    });
    std::fs::write(dir.join("study.json"), study.to_string()).unwrap();
    scratch
}

/// Our hand-made BG f10 costs at 1, 2 and 3 m/s.
const F10_COT: [f64; 3] = [0.35, 0.34, 0.42];

/// An import table of the authors' BG f10 library at 1, 2 and 3 m/s (the 3 m/s re-solve of
/// their problem did not converge).
fn import_dir(dir: &Path) -> PathBuf {
    let imports = dir.join("imports");
    std::fs::create_dir_all(imports.join("BG.f10")).unwrap();
    let header = "speed,cost_value,cost_their_objective,max_violation_their_problem,cost_exact,verify_exact,\
                  resolved_exact_cot,resolved_their_problem_cot,max_violation_their_problem_family,gait,variant,\
                  resolved_their_problem_status";
    let rows = [
        "1.00,0.50,0.50,8.0e-4,0.52,stance foot height 1.2e-2 m,0.36,0.30,collocation,BG,f10,optimal",
        "2.00,0.48,0.48,9.0e-4,0.50,passed,0.33,0.27,dynamics,BG,f10,optimal",
        "3.00,0.55,0.55,,0.57,passed,0.43,,,BG,f10,maximum iterations exceeded",
    ];
    std::fs::write(imports.join("BG.f10/import.csv"), format!("{header}\n{}\n", rows.join("\n"))).unwrap();
    // The B2 b10 library imported without re-solves: nothing to name.
    std::fs::create_dir_all(imports.join("B2.b10")).unwrap();
    let row = "2.00,0.40,0.40,9.0e-4,0.42,passed,,,dynamics,B2,b10,";
    std::fs::write(imports.join("B2.b10/import.csv"), format!("{header}\n{row}\n")).unwrap();
    imports
}

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// The solid (our) polylines of a colour: `(count, points of each)`.
fn solid_polylines(svg: &str, colour: &str) -> Vec<usize> {
    svg.lines()
        .filter(|l| l.starts_with("<polyline") && l.contains(&format!("stroke=\"{colour}\"")))
        .filter(|l| l.contains("opacity=\"1\"") && l.contains("stroke-width=\"2\""))
        .map(|l| l.split("points=\"").nth(1).unwrap().split_whitespace().filter(|p| p.contains(',')).count())
        .collect()
}

#[test]
fn the_report_writes_every_figure_with_its_series_and_the_tables() {
    let scratch = study_dir("full");
    let dir = scratch.path().to_path_buf();
    let out = dir.join("report");
    let study = StudyResults::load(std::slice::from_ref(&dir)).unwrap();
    let authors_file = root().join("studies/authors_gaitlib.csv");
    let input = ReportInput {
        study,
        authors: Some(AuthorsLibrary::load(&authors_file).unwrap()),
        authors_file: Some(authors_file),
        authors_problem: Some(StudyResults::load(std::slice::from_ref(&dir)).unwrap()),
        imports: gaitopt::report::imports::ImportTable::read_all(&[import_dir(&dir)]).unwrap(),
    };
    let written = write_report(&input, &out).unwrap();
    for name in [
        "fig2_keyframes.svg",
        "fig3_speed.svg",
        "fig3_speed.png",
        "fig3_speed_f10.svg",
        "fig4_joint_work.svg",
        "fig4_joint_work.png",
        "fig5_angular_momentum.svg",
        "fig5_angular_momentum.png",
        "report.md",
    ] {
        let file = out.join(name);
        assert!(written.contains(&file), "{name} listed");
        assert!(std::fs::metadata(&file).unwrap().len() > 1000, "{name} is not empty");
    }
    for png in ["fig3_speed.png", "fig4_joint_work.png", "fig5_angular_momentum.png"] {
        assert_eq!(&std::fs::read(out.join(png)).unwrap()[..8], b"\x89PNG\r\n\x1a\n", "{png} is a PNG");
    }

    // Fig. 3: a legend entry per gait and the authors', axes labelled, and per gait one solid
    // line per panel through every converged speed (BG's failed 1.5 m/s splits its line).
    let fig3 = read(&out.join("fig3_speed.svg"));
    for label in [
        "PF",
        "BE",
        "BG",
        "B2",
        "library of the same design, dashed",
        "average speed (m/s)",
        "duty factor",
        "stride time (s)",
        "cost of transport",
    ] {
        assert!(fig3.contains(label), "fig3 has `{label}`");
    }
    assert_eq!(solid_polylines(&fig3, "#8028A0"), vec![8; 3], "PF: 0.5 to 4.0 m/s, 8 speeds, in 3 panels");
    assert_eq!(solid_polylines(&fig3, "#1E50D2"), vec![7; 3], "B2: 7 speeds");
    assert_eq!(solid_polylines(&fig3, "#D21E1E"), vec![2, 4, 2, 4, 2, 4], "BG: 0.5-1.0 and 2.0-3.5 m/s");
    // The authors' curves are dashed (many short segments at opacity 0.8), and only of the same
    // design: their nominal BG library was not published, so no red dashes on the nominal figure.
    assert!(fig3.matches("opacity=\"0.8\"").count() > 100);
    let dashes = |svg: &str, colour: &str| {
        svg.lines().filter(|l| l.contains(&format!("stroke=\"{colour}\"")) && l.contains("opacity=\"0.8\"")).count()
    };
    assert_eq!(dashes(&fig3, "#D21E1E"), 0, "no authors' BG on the nominal robot");
    assert!(dashes(&fig3, "#8028A0") > 10, "the authors' nominal PF");
    let fig3_f10 = read(&out.join("fig3_speed_f10.svg"));
    assert!(fig3_f10.contains("trunk centre of mass 100 mm forward (f10)"));
    assert_eq!(solid_polylines(&fig3_f10, "#D21E1E"), vec![3; 3], "our BG f10: 3 speeds in 3 panels");
    assert!(dashes(&fig3_f10, "#D21E1E") > 10, "the authors' BG f10");
    assert_eq!(dashes(&fig3_f10, "#8028A0"), 0, "no PF on f10");

    // Fig. 4: nine panels, each with its bars (four per joint: positive and negative, stance and swing).
    let fig4 = read(&out.join("fig4_joint_work.svg"));
    for gait in ["BE", "BG", "B2"] {
        for speed in ["0.5", "2.0", "3.5"] {
            assert!(fig4.contains(&format!("{gait} at {speed} m/s")), "fig4 panel {gait} {speed}");
        }
    }
    for colour in ["#EB7814", "#FAC38C", "#5F5F5F", "#B9B9B9"] {
        // 9 panels x 4 joints, and one box in the legend.
        let bars = fig4.lines().filter(|l| l.starts_with("<rect") && l.contains(&format!("fill=\"{colour}\""))).count();
        assert_eq!(bars, 9 * 4 + 1, "bars of {colour}");
    }

    // Fig. 5: three gaits, the four series each, domain boundaries named.
    let fig5 = read(&out.join("fig5_angular_momentum.svg"));
    for label in ["total", "torso", "front legs", "rear legs", "T1", "T2", "time in the stride (s)"] {
        assert!(fig5.contains(label), "fig5 has `{label}`");
    }
    // One total per gait through every point of the stride (the legend's sample is wider).
    let points: usize = solved().1.domains.iter().map(|d| d.points.len()).sum();
    assert_eq!(solid_polylines(&fig5, "#000000"), vec![points; 3]);

    // Fig. 2: four gaits, two frames per domain, a filled foot for every group in stance.
    let fig2 = read(&out.join("fig2_keyframes.svg"));
    assert_eq!(fig2.matches("<g class=\"gait\"").count(), 4);
    assert_eq!(fig2.matches("<g class=\"frame\"").count(), 4 * 8);
    let (_, solution) = solved();
    let stance_frames: usize = solution.domains.iter().map(|d| 2 * d.stance.len()).sum();
    assert_eq!(fig2.matches("class=\"foot stance\"").count(), 4 * stance_frames);

    // report.md: the figures, the tables, the comparison and the twelve claims.
    let md = read(&out.join("report.md"));
    for text in [
        "fig3_speed.png",
        "fig2_keyframes.svg",
        "| gait | feasible range",
        "| BG | 0.50-3.50 | 6 / 7 | 1.50 |",
        "## Against the authors' library, design by design",
        "### trunk centre of mass 100 mm forward (f10)",
        "## The authors' own solutions, imported, checked and re-solved",
        "### BG on trunk centre of mass 100 mm forward (f10)",
        "### The claims on the exact problem and on the authors' problem",
    ] {
        assert!(md.contains(text), "report.md has `{text}`:\n{md}");
    }
    assert!(!md.contains("mean of f10"), "no design stands in for another");
    for n in 1..=12 {
        assert!(md.contains(&format!("\n| {n} | ")), "claim {n} in the table");
    }
    // The gap at 2 m/s, ours 0.34 against their 0.48, splits into the measured parts:
    // 0.34 - 0.33 (basin) + 0.33 - 0.27 (problem) + 0.27 - 0.48 (their solve) = -0.14.
    let section = md.split("### BG on trunk centre of mass 100 mm forward (f10)").nth(1).unwrap();
    let row: Vec<&str> =
        section.lines().find(|l| l.starts_with("| 2.00 |")).unwrap().split('|').map(str::trim).collect();
    assert_eq!(&row[10..14], ["-0.140", "+0.010", "+0.060", "-0.210"], "{row:?}");
    // 3 m/s has no converged re-solve of their problem: named, and its gap not split.
    assert!(section.contains("not at or below their CostValue at 1: 3.00 (no converged re-solve)"), "{section}");
    let row_3: Vec<&str> =
        section.lines().find(|l| l.starts_with("| 3.00 |")).unwrap().split('|').map(str::trim).collect();
    assert_eq!(row_3[10], "-");
    // A library imported without re-solves is not said to have failed them.
    let b2 = md.split("### B2 on trunk centre of mass 100 mm back (b10)").nth(1).unwrap();
    let b2 = b2.split("\n### ").next().unwrap();
    assert!(b2.contains("was not re-solved") && !b2.contains("no converged re-solve"), "{b2}");
}

#[test]
fn the_command_line_writes_the_report_and_refuses_a_bad_library() {
    let scratch = study_dir("cli");
    let dir = scratch.path();
    let exe = env!("CARGO_BIN_EXE_gaitopt");
    let out = dir.join("out");
    let status = std::process::Command::new(exe)
        .args(["report", dir.to_str().unwrap(), "-o", out.to_str().unwrap(), "--authors"])
        .arg(root().join("studies/authors_gaitlib.csv"))
        .output()
        .unwrap();
    assert!(status.status.success(), "{}", String::from_utf8_lossy(&status.stderr));
    assert!(out.join("report.md").is_file());

    // A library row with a speed that is not a number: exit 1, the file, line and column named.
    let csv = read(&dir.join("library.csv")).replacen("PF,nominal,0.50,", "PF,nominal,fast,", 1);
    std::fs::write(dir.join("library.csv"), csv).unwrap();
    let bad = std::process::Command::new(exe)
        .args(["report", dir.to_str().unwrap(), "-o", out.to_str().unwrap()])
        .output()
        .unwrap();
    assert_eq!(bad.status.code(), Some(1));
    let err = String::from_utf8_lossy(&bad.stderr);
    assert!(
        err.contains("library.csv") && err.contains("line 2") && err.contains("`speed`") && err.contains("`fast`"),
        "{err}"
    );
}

#[test]
fn key_frames_and_animation_show_the_solved_positions() {
    let (file, solution) = solved();
    let model = StickModel::of(file, solution).unwrap();
    let problem = Problem::load(&solution.problem).unwrap();
    let robot = problem.robot().unwrap();
    let x = robot.map.index_of("x").unwrap();
    let stride: f64 = solution.domains.iter().map(|d| d.duration).sum();
    let length = solution.domains.last().unwrap().points.last().unwrap().r[x] - solution.domains[0].points[0].r[x];

    // At every solution point (in this stride and, moved by a stride length, in the next) the
    // figure's feet are the model's feet, on the ground when their group is in stance.
    for (d, domain) in solution.domains.iter().enumerate() {
        for p in &domain.points[..domain.points.len() - 1] {
            let pose = &poses(&model, solution, &[p.t, p.t + stride])[..];
            assert_eq!(pose[0].domain, domain.name, "t = {}", p.t);
            for (g, leg) in pose[0].legs.iter().enumerate() {
                let foot = robot.group_position(&p.r, g);
                for (k, at) in pose.iter().enumerate() {
                    let shift = k as f64 * length;
                    let l = &at.legs[g];
                    assert!(
                        (l.foot.0 - foot[0] - shift).abs() < 1e-6 && (l.foot.1 - foot[2]).abs() < 1e-6,
                        "{}: {l:?} vs {foot:?}",
                        domain.name
                    );
                }
                let on_ground = problem.gait().domains[d].in_stance(g);
                assert_eq!(leg.stance, on_ground);
                if on_ground {
                    assert!(leg.foot.1.abs() < 1e-3, "{} foot of {} at height {}", leg.group, domain.name, leg.foot.1);
                }
                // Thigh and calf keep their lengths.
                let len = |a: (f64, f64), b: (f64, f64)| ((a.0 - b.0).powi(2) + (a.1 - b.1).powi(2)).sqrt();
                assert!((len(leg.hip, leg.knee) - 0.2).abs() < 1e-3 && (len(leg.knee, leg.foot) - 0.2).abs() < 1e-3);
            }
            // The trunk is centred on the solved x and z and pitched as solved.
            let trunk = &pose[0].trunk;
            let centre = ((trunk[0].0 + trunk[2].0) / 2.0, (trunk[0].1 + trunk[2].1) / 2.0);
            let along = (trunk[1].0 - trunk[0].0, trunk[1].1 - trunk[0].1);
            let pitch = -along.1.atan2(along.0);
            assert!((pitch - p.r[2]).abs() < 1e-9, "pitch {pitch} vs {}", p.r[2]);
            let middle_of_hips = (p.r[0], p.r[1]);
            assert!((centre.0 - middle_of_hips.0).abs() < 0.05 && (centre.1 - middle_of_hips.1).abs() < 0.05);
        }
    }

    // The animation: the requested strides' frames, evenly spaced, the last one the first moved
    // forward by the strides' length; the SVG animates every frame.
    let options = AnimationOptions { strides: 3, frames_per_stride: 40, slowdown: 5.0 };
    let fs = frames(&model, solution, &options);
    assert_eq!(fs.len(), 3 * 40 + 1);
    assert!((fs.last().unwrap().t - 3.0 * stride).abs() < 1e-12);
    let (first, last) = (&fs[0], fs.last().unwrap());
    for (a, b) in first.legs.iter().zip(&last.legs) {
        assert!((b.foot.0 - a.foot.0 - 3.0 * length).abs() < 1e-6 && (b.foot.1 - a.foot.1).abs() < 1e-6);
    }
    let image = svg(solution, &fs, 3.0 * stride * 5.0);
    let values = image
        .split("<polygon class=\"trunk\"")
        .nth(1)
        .unwrap()
        .split("values=\"")
        .nth(1)
        .unwrap()
        .split('"')
        .next()
        .unwrap();
    assert_eq!(values.split(';').count(), fs.len());
    assert_eq!(
        image.matches("<animate ").count(),
        1 + 4 * first.legs.len(),
        "trunk, and per leg its chain, foot x, y and fill"
    );

    // The command writes an HTML page holding it, and refuses another extension.
    let exe = env!("CARGO_BIN_EXE_gaitopt");
    let html = file.with_extension("html");
    let out = std::process::Command::new(exe).arg("animate").arg(file).arg("-o").arg(&html).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let page = read(&html);
    assert!(
        page.starts_with("<!DOCTYPE html>") && page.contains("<svg") && page.contains("repeatCount=\"indefinite\"")
    );
    let gif = std::process::Command::new(exe)
        .arg("animate")
        .arg(file)
        .arg("-o")
        .arg(file.with_extension("gif"))
        .output()
        .unwrap();
    assert_eq!(gif.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&gif.stderr).contains(".svg or .html"));
}
