//! The paper's claims evaluated on small hand-made libraries: a library that says what the paper
//! says gets "holds" everywhere, and changing its numbers changes the verdicts.

use std::path::{Path, PathBuf};

use gaitopt::report::claims::{evaluate, Claim, Verdict};
use gaitopt::report::library::{LibraryTable, Row};
use gaitopt::report::StudyResults;
use gaitopt::solution::{
    Analysis, DomainMomentum, DomainSolution, EventSolution, JointWork, PointSolution, RawSolution, SolutionFile,
    Summary,
};

fn speeds(from: f64, to: f64) -> Vec<f64> {
    let n = ((to - from) / 0.1).round() as usize;
    (0..=n).map(|i| ((from + 0.1 * i as f64) * 100.0).round() / 100.0).collect()
}

fn row(gait: &str, speed: f64, cot: f64, stride: f64, duty: f64) -> Row {
    Row {
        gait: gait.into(),
        variant: "nominal".into(),
        speed,
        converged: true,
        cost_of_transport: cot,
        stride_time: stride,
        duty_factor: duty,
        solution: None,
    }
}

fn pf(v: f64) -> f64 {
    0.33 + 0.08 * (v - 1.1) * (v - 1.1)
}
fn bg(v: f64) -> f64 {
    0.30 + 0.06 * (v - 1.0) * (v - 1.0)
}

/// A library that says what the paper's Results say: the ranges of claim 2, PF alone at 0.1 m/s,
/// BG cheapest and B2 1.5 times the others' mean at 0.4-0.6 m/s, B2 cheapest from 1.0 m/s on,
/// BE the costliest elsewhere, B2's duty factor and stride time constant.
fn paper_like() -> Vec<Row> {
    let mut rows = Vec::new();
    for v in speeds(0.1, 4.7) {
        rows.push(row("PF", v, pf(v), if v < 0.15 { 0.34 } else { 0.2 + 0.03 * v }, 0.82 - 0.1 * (v - 0.1)));
    }
    for v in speeds(0.4, 4.4) {
        rows.push(row("BG", v, bg(v), 0.3 + 0.02 * (v - 2.0).abs(), 0.4 - 0.03 * v));
    }
    for v in speeds(0.5, 3.6) {
        rows.push(row("BE", v, pf(v) + 0.1, 0.28 + 0.03 * (v - 2.0).abs(), 0.45 - 0.03 * v));
    }
    for v in speeds(0.3, 4.6) {
        let cot = if v < 0.95 {
            let others: Vec<f64> =
                rows.iter().filter(|r| (r.speed - v).abs() < 1e-9).map(|r| r.cost_of_transport).collect();
            1.5 * others.iter().sum::<f64>() / others.len() as f64
        } else {
            0.25 + 0.02 * (v - 2.5) * (v - 2.5)
        };
        rows.push(row("B2", v, cot, if v < 0.35 { 0.21 } else { 0.2 }, 0.5));
    }
    rows
}

fn verdicts(rows: Vec<Row>) -> Vec<Verdict> {
    let claims = evaluate(&StudyResults::from_library(LibraryTable::from_rows(rows, "nominal"))).unwrap();
    claims.iter().map(|c| c.verdict).collect()
}

fn edit(rows: &mut [Row], gait: &str, speed: f64, f: impl Fn(&mut Row)) {
    let r = rows.iter_mut().find(|r| r.gait == gait && (r.speed - speed).abs() < 1e-9).unwrap();
    f(r);
}

#[test]
fn a_library_that_says_what_the_paper_says_makes_claims_1_to_8_hold() {
    let v = verdicts(paper_like());
    assert_eq!(v[..8], [Verdict::Holds; 8], "{v:?}");
    // Without solutions, the claims on joint work and angular momentum have no data.
    assert_eq!(v[8..], [Verdict::NoData; 4], "{v:?}");
}

#[test]
fn a_study_without_one_of_the_papers_gaits_judges_no_comparison() {
    // A cut of the design study holding PF and BE only on this design: the comparisons have no
    // data (not "does not hold" for want of BG and B2); PF's own claim 5 still holds.
    let rows: Vec<Row> = paper_like().into_iter().filter(|r| r.gait == "PF" || r.gait == "BE").collect();
    let v = verdicts(rows);
    assert_eq!(v[4], Verdict::Holds, "{v:?}");
    assert!(v.iter().enumerate().all(|(i, &x)| i == 4 || x == Verdict::NoData), "{v:?}");
}

#[test]
fn changing_the_numbers_changes_the_verdicts() {
    // PF fails at 0.1 m/s: the study tried it, but no gait is feasible there.
    let mut rows = paper_like();
    edit(&mut rows, "PF", 0.1, |r| r.converged = false);
    let v = verdicts(rows);
    assert_eq!(v[0], Verdict::DoesNotHold);
    // PF's range now starts at 0.2 m/s, within the tolerance of 0.2 m/s of the paper's 0.1.
    assert_eq!(v[1], Verdict::Holds, "{v:?}");

    // PF's duty factor at 0.1 m/s far from 0.82: claim 1 holds partly.
    let mut rows = paper_like();
    edit(&mut rows, "PF", 0.1, |r| r.duty_factor = 0.5);
    assert_eq!(verdicts(rows)[0], Verdict::Partly);

    // BE's range ends at 2.5 m/s instead of 3.6: claim 2 holds partly.
    let rows: Vec<Row> = paper_like().into_iter().filter(|r| !(r.gait == "BE" && r.speed > 2.55)).collect();
    assert_eq!(verdicts(rows)[1], Verdict::Partly);

    // BG cheaper than B2 at three speeds of 1.3-4.5 m/s: B2 is the most efficient at most, not all.
    let mut rows = paper_like();
    for s in [2.0, 2.1, 2.2] {
        edit(&mut rows, "BG", s, |r| r.cost_of_transport = 0.1);
    }
    let v = verdicts(rows);
    assert_eq!(v[5], Verdict::Partly, "{v:?}");
    // ... and B2 nowhere the cheapest: does not hold.
    let mut rows = paper_like();
    for r in rows.iter_mut().filter(|r| r.gait == "B2" && r.speed > 0.95) {
        r.cost_of_transport = 2.0;
    }
    let v = verdicts(rows);
    assert_eq!(v[5], Verdict::DoesNotHold, "{v:?}");
    assert_eq!(v[4], Verdict::Holds, "PF's minimum does not depend on B2");

    // PF's minimum moves to 2.5 m/s: claim 5 does not hold.
    let mut rows = paper_like();
    edit(&mut rows, "PF", 2.5, |r| r.cost_of_transport = 0.2);
    assert_eq!(verdicts(rows)[4], Verdict::DoesNotHold);

    // B2's stride time varies from 0.1 to 0.5 s: claim 8 is no longer whole.
    let mut rows = paper_like();
    for r in rows.iter_mut().filter(|r| r.gait == "B2") {
        r.stride_time = 0.1 + 0.1 * r.speed;
    }
    assert_eq!(verdicts(rows)[7], Verdict::Partly);
}

/// A hand-made solution of a four-domain bounding cycle F, T1, R, T2 whose analysis carries the
/// given work (per pair: the per-leg numbers times two) and angular momentum.
fn solution(gait: &str, speed: f64, work: [(f64, f64); 4], momentum: &[[Vec<f64>; 3]; 4]) -> SolutionFile {
    let problem = Path::new(env!("CARGO_MANIFEST_DIR")).join("problems/b2_2ms.json");
    let names = ["rear_thigh", "front_thigh", "rear_calf", "front_calf"];
    let joint_work = names
        .iter()
        .zip(work)
        .map(|(n, (stance, swing))| JointWork {
            joint: n.to_string(),
            stance_positive: 2.0 * stance,
            stance_negative: -0.2 * stance,
            swing_positive: 2.0 * swing,
            swing_negative: -0.2 * swing,
        })
        .collect();
    let cycle: [(&str, Vec<String>); 4] =
        [("F", vec!["front".into()]), ("T1", vec![]), ("R", vec!["rear".into()]), ("T2", vec![])];
    let mut t0 = 0.0;
    let mut domains = Vec::new();
    let mut angular_momentum = Vec::new();
    for ((name, stance), [total, front, rear]) in cycle.iter().zip(momentum) {
        let t: Vec<f64> = (0..total.len()).map(|k| t0 + 0.05 * k as f64 / (total.len() - 1) as f64).collect();
        angular_momentum.push(DomainMomentum {
            domain: name.to_string(),
            t: t.clone(),
            total: total.clone(),
            torso: vec![0.0; total.len()],
            groups: vec![front.clone(), rear.clone()],
        });
        // Points at rest: the claims read only the analysis; the file must still be well formed.
        let point = |t: f64| PointSolution {
            t,
            s: (t - t0) / 0.05,
            r: vec![0.0; 7],
            rd: vec![0.0; 7],
            rdd: vec![0.0; 7],
            tau: vec![0.0; 4],
            forces: vec![vec![0.0; 2]; stance.len()],
        };
        domains.push(DomainSolution {
            name: name.to_string(),
            stance: stance.clone(),
            duration: 0.05,
            bezier: vec![vec![0.0; 6]; 4],
            bezier_imposed: Vec::new(),
            points: t.iter().map(|&t| point(t)).collect(),
        });
        t0 += 0.05;
    }
    SolutionFile {
        problem,
        gait: gait.into(),
        speed,
        converged: true,
        status: "hand-made".into(),
        stopped: None,
        summary: Summary::default(),
        analysis: Analysis { joint_work, net_work: 0.0, impact_losses: Vec::new(), angular_momentum },
        coordinates: ["x", "z", "pitch", "front_thigh", "front_calf", "rear_thigh", "rear_calf"]
            .map(String::from)
            .to_vec(),
        joints: names.iter().map(|n| n.to_string()).collect(),
        groups: vec!["front".into(), "rear".into()],
        domains,
        events: cycle
            .iter()
            .map(|_| EventSolution { kind: "lift_off".into(), groups: Vec::new(), impulses: Vec::new() })
            .collect(),
        raw: RawSolution { x: Vec::new(), z_lower: Vec::new(), z_upper: Vec::new(), lambda: Vec::new(), central: None },
    }
}

/// Momentum of the cycle: in each flight the total is constant and the pairs exchange it; the
/// rear legs jump by `rear_jump` at their touch-down, the front legs by `front_jump`.
fn momentum(rear_jump: f64, front_jump: f64, drift: f64) -> [[Vec<f64>; 3]; 4] {
    [
        // F: front lands with a jump of front_jump from T2's end (0.3).
        [vec![0.5, 0.0, -0.5], vec![0.3 + front_jump, 0.0, -0.2], vec![0.1, 0.0, 0.0]],
        // T1: total constant, front +0.5, rear -0.5.
        [vec![-0.5, -0.5, -0.5 + drift], vec![-0.2, 0.05, 0.3], vec![0.0, -0.25, -0.5]],
        // R: rear lands with a jump of rear_jump from T1's end (-0.5).
        [vec![-0.5, 0.0, 0.5], vec![0.3, 0.3, 0.3], vec![-0.5 + rear_jump, 0.0, 0.2]],
        // T2: total constant, front up, rear down.
        [vec![0.5, 0.5, 0.5], vec![0.1, 0.2, 0.3], vec![0.2, 0.1, 0.0]],
    ]
}

fn study_with_solutions(
    dir: &Path,
    work2: [[(f64, f64); 4]; 3],
    work35: [[(f64, f64); 4]; 3],
    momenta: [[[Vec<f64>; 3]; 4]; 3],
) -> StudyResults {
    std::fs::create_dir_all(dir).unwrap();
    let mut rows = paper_like();
    for (i, gait) in ["BE", "BG", "B2"].iter().enumerate() {
        for (speed, work) in [(2.0, work2[i]), (3.5, work35[i])] {
            let file: PathBuf = dir.join(format!("{gait}_{speed:.2}.solution.json"));
            solution(gait, speed, work, &momenta[i]).save(&file).unwrap();
            edit(&mut rows, gait, speed, |r| r.solution = Some(file.clone()));
        }
    }
    StudyResults::from_library(LibraryTable::from_rows(rows, "nominal"))
}

fn claims_9_to_12(study: &StudyResults) -> Vec<Claim> {
    evaluate(study).unwrap().into_iter().skip(8).collect()
}

#[test]
fn claims_on_work_and_angular_momentum_follow_the_solutions() {
    let dir = std::env::temp_dir().join(format!("gaitopt-report-claims-{}", std::process::id()));
    // Per leg, stance and swing positive work of rear thigh, front thigh, rear calf, front calf.
    let at2 = |front_thigh: f64| [(0.5, 0.2), (front_thigh, 0.3), (0.6, 0.2), (1.0, 0.2)];
    let at35 = |front_calf: f64| [(1.0, 0.5), (2.0, 0.5), (1.0, 0.5), (front_calf, 0.0)];
    let paper_work2 = [at2(7.4), at2(4.7), at2(3.8)];
    let paper_work35 = [at35(9.0), at35(9.3), at35(3.0)];
    let good = || [momentum(0.5, 0.02, 0.0), momentum(0.6, 0.01, 0.0), momentum(0.4, 0.03, 0.0)];
    let study = study_with_solutions(&dir, paper_work2, paper_work35, good());
    let claims = claims_9_to_12(&study);
    let v: Vec<Verdict> = claims.iter().map(|c| c.verdict).collect();
    assert_eq!(v, [Verdict::Holds; 4], "{claims:#?}");
    assert!(claims[0].checks.iter().any(|c| c.text.contains("B2 3.80")), "{:#?}", claims[0]);

    // BE's front thigh works less than BG's: the order breaks and BE is off by more than 30 %.
    let mut work2 = paper_work2;
    work2[0] = at2(4.0);
    // B2's front calf works as much as BE's at 3.5 m/s.
    let mut work35 = paper_work35;
    work35[2] = at35(9.0);
    // The front legs jump as much as the rear ones at touch-down in BG; the total drifts in B2's flight.
    let mut momenta = good();
    momenta[1] = momentum(0.6, 0.5, 0.0);
    momenta[2] = momentum(0.4, 0.03, 0.2);
    let study = study_with_solutions(&dir, work2, work35, momenta);
    let v: Vec<Verdict> = claims_9_to_12(&study).iter().map(|c| c.verdict).collect();
    assert_eq!(v, [Verdict::Partly, Verdict::DoesNotHold, Verdict::Partly, Verdict::Partly], "{v:?}");
    std::fs::remove_dir_all(&dir).ok();
}
