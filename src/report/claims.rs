//! The claims of the paper's Results section, each evaluated from a study's own numbers.
//!
//! A claim is a list of checks, each a comparison of the study's numbers with the paper's
//! statement (with the numbers in its text). The verdict follows from the checks: it holds when
//! every check passes, does not hold when a core check fails (or every check fails), and holds
//! partly otherwise. "About" means within the tolerance a check names.

use super::figures::{fig4_work, LegJointWork, FIG4_GAITS};
use super::library::{same_speed, Row};
use super::{ReportError, StudyResults};
use crate::solution::SolutionFile;

/// The outcome of a claim.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Verdict {
    /// Every check passes.
    Holds,
    /// Some checks pass, no core check fails.
    Partly,
    /// A core check fails, or every check fails.
    DoesNotHold,
    /// The study has not the numbers a core check needs.
    NoData,
}

impl Verdict {
    /// The words of the report.
    pub fn words(self) -> &'static str {
        match self {
            Verdict::Holds => "holds",
            Verdict::Partly => "partly",
            Verdict::DoesNotHold => "does not hold",
            Verdict::NoData => "no data",
        }
    }
}

/// One comparison behind a claim.
#[derive(Clone, Debug, PartialEq)]
pub struct Check {
    /// What is compared, with the study's numbers.
    pub text: String,
    /// Whether it passes; `None` when the study lacks the numbers.
    pub pass: Option<bool>,
    /// Whether the claim stands or falls with it.
    pub core: bool,
}

/// The claims judged on the exact study and, when given, on the study of the authors' problem.
#[derive(Clone, Debug, PartialEq)]
pub struct Claims {
    /// On the exact problem's study.
    pub exact: Vec<Claim>,
    /// On the authors' problem's study.
    pub authors_problem: Option<Vec<Claim>>,
}

/// A claim of the paper and its evaluation.
#[derive(Clone, Debug, PartialEq)]
pub struct Claim {
    /// Its number in the list (1 to 12).
    pub number: usize,
    /// The paper's statement.
    pub statement: &'static str,
    /// The checks.
    pub checks: Vec<Check>,
    /// The verdict.
    pub verdict: Verdict,
}

/// The verdict of a list of checks (see the module's documentation).
pub fn verdict(checks: &[Check]) -> Verdict {
    if checks.iter().any(|c| c.core && c.pass.is_none()) || checks.iter().all(|c| c.pass.is_none()) {
        return Verdict::NoData;
    }
    if checks.iter().any(|c| c.core && c.pass == Some(false)) {
        return Verdict::DoesNotHold;
    }
    let passed = checks.iter().filter(|c| c.pass == Some(true)).count();
    if passed == checks.len() {
        Verdict::Holds
    } else if passed == 0 {
        Verdict::DoesNotHold
    } else {
        Verdict::Partly
    }
}

fn check(text: String, pass: Option<bool>, core: bool) -> Check {
    Check { text, pass, core }
}

/// Whether `value` is within `relative` of `target`.
fn about(value: f64, target: f64, relative: f64) -> bool {
    (value - target).abs() <= relative * target.abs()
}

/// A number or "none".
fn show(value: Option<f64>, digits: usize) -> String {
    value.map_or_else(|| "none".into(), |v| format!("{v:.digits$}"))
}

fn claim(number: usize, statement: &'static str, checks: Vec<Check>) -> Claim {
    Claim { number, statement, verdict: verdict(&checks), checks }
}

/// The converged rows of every gait at a speed.
fn converged_at(study: &StudyResults, speed: f64) -> Vec<&Row> {
    study.library.rows.iter().filter(|r| r.converged && same_speed(r.speed, speed)).collect()
}

/// Whether the study tried a speed at all (some gait has a row there).
fn tried(study: &StudyResults, speed: f64) -> bool {
    study.library.rows.iter().any(|r| same_speed(r.speed, speed))
}

fn most_and_least(rows: &[&Row]) -> Option<(String, String)> {
    let min = rows.iter().min_by(|a, b| a.cost_of_transport.total_cmp(&b.cost_of_transport))?;
    let max = rows.iter().max_by(|a, b| a.cost_of_transport.total_cmp(&b.cost_of_transport))?;
    Some((min.gait.clone(), max.gait.clone()))
}

fn claim1(study: &StudyResults) -> Claim {
    let speed = 0.1;
    let pf = study.library.at("PF", speed);
    let others: Vec<String> =
        converged_at(study, speed).iter().filter(|r| r.gait != "PF").map(|r| r.gait.clone()).collect();
    let data = tried(study, speed).then_some(());
    claim(
        1,
        "At 0.1 m/s PF is the only feasible gait (duty factor about 0.82, stride time about 0.34 s).",
        vec![
            check(format!("PF converged at 0.1 m/s: {}", pf.is_some()), data.map(|_| pf.is_some()), true),
            check(
                format!(
                    "other gaits converged at 0.1 m/s: {}",
                    if others.is_empty() { "none".into() } else { others.join(", ") }
                ),
                data.map(|_| others.is_empty()),
                false,
            ),
            check(
                format!("PF duty factor {} (0.82 +-10 %)", show(pf.map(|r| r.duty_factor), 3)),
                pf.map(|r| about(r.duty_factor, 0.82, 0.1)),
                false,
            ),
            check(
                format!("PF stride time {} s (0.34 +-20 %)", show(pf.map(|r| r.stride_time), 3)),
                pf.map(|r| about(r.stride_time, 0.34, 0.2)),
                false,
            ),
        ],
    )
}

/// The paper's feasible ranges, m/s.
pub const PAPER_RANGES: [(&str, f64, f64); 4] =
    [("PF", 0.1, 4.7), ("BG", 0.4, 4.4), ("BE", 0.5, 3.6), ("B2", 0.3, 4.6)];

fn claim2(study: &StudyResults) -> Claim {
    let checks = PAPER_RANGES
        .iter()
        .map(|&(gait, lo, hi)| {
            let range = study.library.feasible_range(gait);
            let has_rows = study.library.rows.iter().any(|r| r.gait == gait);
            let text = match range {
                Some((a, b)) => format!("{gait} {a:.1}-{b:.1} m/s (paper {lo:.1}-{hi:.1}, ends +-0.2)"),
                None => format!("{gait}: no converged speed (paper {lo:.1}-{hi:.1})"),
            };
            let pass = has_rows
                .then(|| range.is_some_and(|(a, b)| (a - lo).abs() <= 0.2 + 1e-9 && (b - hi).abs() <= 0.2 + 1e-9));
            check(text, pass, false)
        })
        .collect();
    claim(2, "Feasible ranges: PF 0.1-4.7, BG 0.4-4.4, BE 0.5-3.6, B2 0.3-4.6 m/s.", checks)
}

fn claim3(study: &StudyResults) -> Claim {
    let (b2, pf) = (study.library.at("B2", 0.3), study.library.at("PF", 0.3));
    let below = study.library.converged("B2").iter().any(|r| r.speed < 0.3 - 1e-6);
    let data = tried(study, 0.3).then_some(());
    claim(
        3,
        "B2 appears at 0.3 m/s with a duty factor about 0.5 and a stride time about 0.21 s, costlier than PF there.",
        vec![
            check(format!("B2 converged at 0.3 m/s: {}", b2.is_some()), data.map(|_| b2.is_some()), true),
            check(format!("B2 converged below 0.3 m/s: {below}"), data.map(|_| !below), false),
            check(
                format!("B2 duty factor {} (0.5 +-20 %)", show(b2.map(|r| r.duty_factor), 3)),
                b2.map(|r| about(r.duty_factor, 0.5, 0.2)),
                false,
            ),
            check(
                format!("B2 stride time {} s (0.21 +-20 %)", show(b2.map(|r| r.stride_time), 3)),
                b2.map(|r| about(r.stride_time, 0.21, 0.2)),
                false,
            ),
            check(
                format!(
                    "COT B2 {} > PF {}",
                    show(b2.map(|r| r.cost_of_transport), 3),
                    show(pf.map(|r| r.cost_of_transport), 3)
                ),
                b2.zip(pf).map(|(b, p)| b.cost_of_transport > p.cost_of_transport),
                false,
            ),
        ],
    )
}

fn claim4(study: &StudyResults) -> Claim {
    let mut checks = Vec::new();
    for speed in [0.4, 0.5, 0.6] {
        let rows = converged_at(study, speed);
        let ranking = (rows.len() >= 2).then(|| most_and_least(&rows)).flatten();
        let costs: Vec<String> = rows.iter().map(|r| format!("{} {:.3}", r.gait, r.cost_of_transport)).collect();
        let pass = ranking.as_ref().map(|(min, _)| min == "BG");
        let text = match &ranking {
            Some((min, _)) => format!("{speed:.1} m/s: most efficient {min} (COT {})", costs.join(", ")),
            None => format!("{speed:.1} m/s: fewer than two gaits converged"),
        };
        checks.push(check(text, pass, false));
        let b2 = study.library.at("B2", speed);
        let others: Vec<f64> = rows.iter().filter(|r| r.gait != "B2").map(|r| r.cost_of_transport).collect();
        let ratio = b2
            .filter(|_| !others.is_empty())
            .map(|b| b.cost_of_transport / (others.iter().sum::<f64>() / others.len() as f64));
        checks.push(check(
            format!(
                "{speed:.1} m/s: least efficient {}, B2 over the others' mean {} (1.5 +-0.2)",
                ranking.as_ref().map_or("-", |r| &r.1),
                show(ratio, 2)
            ),
            ranking.as_ref().map(|(_, max)| max == "B2" && ratio.is_some_and(|q| (q - 1.5).abs() <= 0.2)),
            false,
        ));
    }
    claim(
        4,
        "Between 0.4 and 0.6 m/s BG is the most efficient gait and B2 the least (about 50 % above the others).",
        checks,
    )
}

fn claim5(study: &StudyResults) -> Claim {
    let min = study.library.min_cot("PF");
    claim(
        5,
        "PF reaches its lowest COT, about 0.33, at 1.1 m/s.",
        vec![
            check(
                format!("PF's lowest COT at {} m/s (1.1 +-0.2)", show(min.map(|r| r.speed), 1)),
                min.map(|r| (r.speed - 1.1).abs() <= 0.2 + 1e-9),
                true,
            ),
            check(
                format!("PF's lowest COT {} (0.33 +-10 %)", show(min.map(|r| r.cost_of_transport), 3)),
                min.map(|r| about(r.cost_of_transport, 0.33, 0.1)),
                false,
            ),
        ],
    )
}

/// Share of `speeds` at which `gait` is the most (or least) efficient converged gait, with the
/// speeds where it is not, among speeds where at least two gaits converged.
fn share(study: &StudyResults, gait: &str, speeds: &[f64], least: bool) -> (usize, usize, Vec<String>) {
    let (mut yes, mut total, mut not) = (0, 0, Vec::new());
    for &speed in speeds {
        let rows = converged_at(study, speed);
        if rows.len() < 2 {
            continue;
        }
        total += 1;
        let (min, max) = most_and_least(&rows).expect("two rows");
        let who = if least { max } else { min };
        if who == gait {
            yes += 1;
        } else {
            not.push(format!("{speed:.1} ({who})"));
        }
    }
    (yes, total, not)
}

fn list(items: &[String]) -> String {
    match items.len() {
        0 => "none".into(),
        n if n <= 12 => items.join(", "),
        n => format!("{}, ... ({n} in all)", items[..12].join(", ")),
    }
}

fn claim6(study: &StudyResults) -> Claim {
    let speeds: Vec<f64> =
        study.library.speeds().into_iter().filter(|s| (1.3 - 1e-6..=4.5 + 1e-6).contains(s)).collect();
    let (yes, total, not) = share(study, "B2", &speeds, false);
    share_claim(
        6,
        "From 1.3 to 4.5 m/s B2 is the most efficient gait.",
        format!("B2 the most efficient at {yes} of {total} speeds in 1.3-4.5 m/s (all)"),
        (yes, total, &not),
        1.0,
    )
}

fn claim7(study: &StudyResults) -> Claim {
    // Where BE exists: outside its range it cannot be the costliest.
    let speeds: Vec<f64> = study.library.converged("BE").iter().map(|r| r.speed).collect();
    let (yes, total, not) = share(study, "BE", &speeds, true);
    share_claim(
        7,
        "BE is almost always the most energy-intensive gait.",
        format!("BE the least efficient at {yes} of the {total} speeds of its range where another gait converged (at least 80 %)"),
        (yes, total, &not),
        0.8,
    )
}

/// A claim that one gait is the extreme at (nearly) every speed: its core check needs the share
/// `required`, the list of exceptions 80 %; it is `partly` when the gait is the extreme at half of them.
fn share_claim(
    id: usize,
    text: &'static str,
    core: String,
    (yes, total, not): (usize, usize, &[String]),
    required: f64,
) -> Claim {
    let fraction = (total > 0).then(|| yes as f64 / total as f64);
    claim(
        id,
        text,
        vec![
            check(core, fraction.map(|f| f >= required), true),
            check(format!("speeds where another gait is (gait): {}", list(not)), fraction.map(|f| f >= 0.8), false),
        ],
    )
    .with_partial_core(fraction.is_some_and(|f| f >= 0.5))
}

impl Claim {
    /// A claim whose core check failed but which holds at most speeds is `partly`.
    fn with_partial_core(mut self, mostly: bool) -> Claim {
        if self.verdict == Verdict::DoesNotHold && mostly {
            self.verdict = Verdict::Partly;
        }
        self
    }
}

/// (min, max, mean) of values.
fn spread(values: &[f64]) -> Option<(f64, f64, f64)> {
    if values.is_empty() {
        return None;
    }
    let min = values.iter().copied().fold(f64::INFINITY, f64::min);
    let max = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    Some((min, max, values.iter().sum::<f64>() / values.len() as f64))
}

fn claim8(study: &StudyResults) -> Claim {
    let rows = study.library.converged("B2");
    let duty = spread(&rows.iter().map(|r| r.duty_factor).collect::<Vec<_>>());
    let stride = spread(&rows.iter().map(|r| r.stride_time).collect::<Vec<_>>());
    let relative = |s: Option<(f64, f64, f64)>| s.map(|(a, b, m)| (b - a) / m);
    let others: Vec<(String, f64)> = ["PF", "BE", "BG"]
        .iter()
        .filter_map(|g| {
            let r = study.library.converged(g);
            relative(spread(&r.iter().map(|r| r.stride_time).collect::<Vec<_>>())).map(|v| (g.to_string(), v))
        })
        .collect();
    let b2_relative = relative(stride);
    let smallest = b2_relative.map(|b| others.iter().all(|(_, o)| b <= *o));
    let show_spread = |s: Option<(f64, f64, f64)>, unit: &str| {
        s.map_or_else(|| "none".into(), |(a, b, m)| format!("{a:.3}-{b:.3}{unit} (mean {m:.3})"))
    };
    claim(
        8,
        "B2's duty factor (about 0.5) and stride time (about 0.2 s) stay nearly constant over speed, unlike the other gaits'.",
        vec![
            check(
                format!("B2 duty factor {} (mean 0.5 +-20 %, range under 0.15)", show_spread(duty, "")),
                duty.map(|(a, b, m)| about(m, 0.5, 0.2) && b - a < 0.15),
                false,
            ),
            check(
                format!("B2 stride time {} (mean 0.2 +-25 %, range under 30 % of the mean)", show_spread(stride, " s")),
                stride.map(|(a, b, m)| about(m, 0.2, 0.25) && (b - a) / m < 0.3),
                false,
            ),
            check(
                format!(
                    "relative range of stride time: B2 {}, {}",
                    show(b2_relative, 2),
                    others.iter().map(|(g, v)| format!("{g} {v:.2}")).collect::<Vec<_>>().join(", ")
                ),
                smallest,
                false,
            ),
        ],
    )
}

/// The paper's positive stance work of one front thigh at 2 m/s, J.
pub const PAPER_FRONT_THIGH_2MS: [(&str, f64); 3] = [("B2", 3.8), ("BG", 4.7), ("BE", 7.4)];

fn total_work(w: &LegJointWork) -> f64 {
    w.stance_positive - w.stance_negative + w.swing_positive - w.swing_negative
}

fn claim9(work: &GaitWork) -> Claim {
    let get = |g: &str| work.iter().find(|(n, _)| n == g).and_then(|(_, w)| *w);
    let mut checks = Vec::new();
    for gait in FIG4_GAITS {
        let w = get(gait);
        let totals = w.map(|w| w.map(|j| total_work(&j)));
        // Fig. 4's order: rear thigh, front thigh, rear calf, front calf.
        let text = totals.map_or_else(
            || format!("{gait}: no solution at 2 m/s"),
            |t| {
                format!(
                    "{gait} work, positive plus negative: rear thigh {:.2}, front thigh {:.2}, rear calf {:.2}, front calf {:.2} J",
                    t[0], t[1], t[2], t[3]
                )
            },
        );
        checks.push(check(text, totals.map(|t| t[1] >= t[0] && t[1] >= t[2] && t[1] >= t[3]), false));
    }
    let ours: Vec<(&str, f64, Option<f64>)> =
        PAPER_FRONT_THIGH_2MS.iter().map(|&(g, paper)| (g, paper, get(g).map(|w| w[1].stance_positive))).collect();
    let ordered = ours.iter().map(|o| o.2).collect::<Option<Vec<f64>>>().map(|v| v[0] < v[1] && v[1] < v[2]);
    checks.push(check(
        format!(
            "stance positive work of a front thigh: {} (paper B2 3.8 < BG 4.7 < BE 7.4 J), ordered alike",
            ours.iter().map(|(g, _, v)| format!("{g} {}", show(*v, 2))).collect::<Vec<_>>().join(", ")
        ),
        ordered,
        false,
    ));
    for (gait, paper, value) in ours {
        checks.push(check(
            format!("{gait} stance positive front-thigh work {} J ({paper} +-30 %)", show(value, 2)),
            value.map(|v| about(v, paper, 0.3)),
            false,
        ));
    }
    claim(
        9,
        "At 2 m/s the front thighs do most of the work; stance front-thigh work B2 3.8 J, BG 4.7 J, BE 7.4 J (per leg).",
        checks,
    )
}

fn claim10(work: &GaitWork) -> Claim {
    let positive = |g: &str| {
        work.iter().find(|(n, _)| n == g).and_then(|(_, w)| *w).map(|w| w[3].stance_positive + w[3].swing_positive)
    };
    let b2 = positive("B2");
    let mut checks = Vec::new();
    for other in ["BE", "BG"] {
        let ratio = b2.zip(positive(other)).map(|(b, o)| b / o);
        checks.push(check(
            format!(
                "front-calf positive work B2 {} J, {other} {} J: ratio {} (1/3: 0.2-0.5)",
                show(b2, 2),
                show(positive(other), 2),
                show(ratio, 2)
            ),
            ratio.map(|r| (0.2..=0.5).contains(&r)),
            false,
        ));
    }
    claim(10, "At 3.5 m/s B2's front-calf positive work is about a third of BE's and BG's.", checks)
}

/// Each bounding gait's joint work at one speed (none where the study has no solution).
type GaitWork = Vec<(String, Option<[LegJointWork; 4]>)>;

/// One domain's angular momentum as the claims read it.
struct DomainMomentum<'a> {
    stance: &'a [String],
    total: &'a [f64],
    front: &'a [f64],
    rear: &'a [f64],
}

fn domains<'a>(solution: &'a SolutionFile) -> Option<Vec<DomainMomentum<'a>>> {
    let front = solution.groups.iter().position(|g| g == "front")?;
    let rear = solution.groups.iter().position(|g| g == "rear")?;
    if solution.analysis.angular_momentum.len() != solution.domains.len() {
        return None;
    }
    Some(
        solution
            .domains
            .iter()
            .zip(&solution.analysis.angular_momentum)
            .map(|(d, m)| DomainMomentum {
                stance: &d.stance,
                total: &m.total,
                front: &m.groups[front],
                rear: &m.groups[rear],
            })
            .collect(),
    )
}

fn range_of(v: &[f64]) -> f64 {
    v.iter().copied().fold(f64::NEG_INFINITY, f64::max) - v.iter().copied().fold(f64::INFINITY, f64::min)
}

fn claim11(solutions: &[(String, Option<std::rc::Rc<SolutionFile>>)]) -> Claim {
    let mut checks = Vec::new();
    for (gait, solution) in solutions {
        let doms = solution.as_deref().and_then(domains);
        let Some(doms) = doms else {
            checks.push(check(format!("{gait}: no solution at 2 m/s"), None, false));
            continue;
        };
        let scale = doms.iter().flat_map(|d| d.total.iter()).fold(0.0_f64, |m, v| m.max(v.abs())).max(1e-9);
        let flights: Vec<&DomainMomentum> = doms.iter().filter(|d| d.stance.is_empty()).collect();
        let drift = flights.iter().map(|d| range_of(d.total)).fold(0.0, f64::max);
        checks.push(check(
            format!(
                "{gait}: total varies in flight by {:.4} kg m^2/s, {:.1} % of its largest value (under 2 %)",
                drift,
                100.0 * drift / scale
            ),
            (!flights.is_empty()).then_some(drift <= 0.02 * scale),
            false,
        ));
        let exchange: Vec<(f64, f64)> = flights
            .iter()
            .map(|d| (d.front.last().unwrap() - d.front[0], d.rear.last().unwrap() - d.rear[0]))
            .collect();
        let text = exchange.iter().map(|(f, r)| format!("front {f:+.3}, rear {r:+.3}")).collect::<Vec<_>>().join("; ");
        checks.push(check(
            format!("{gait}: change over each flight {text} (opposite signs)"),
            (!exchange.is_empty()).then(|| exchange.iter().all(|(f, r)| f * r < 0.0)),
            false,
        ));
    }
    claim(
        11,
        "In flight the total angular momentum is constant while the leg pairs exchange it (2 m/s, BE, BG, B2).",
        checks,
    )
}

fn claim12(solutions: &[(String, Option<std::rc::Rc<SolutionFile>>)]) -> Claim {
    let mut checks = Vec::new();
    for (gait, solution) in solutions {
        let Some(doms) = solution.as_deref().and_then(domains) else {
            checks.push(check(format!("{gait}: no solution at 2 m/s"), None, false));
            continue;
        };
        // Touch-downs: domain d -> d + 1 (cyclically) where a group enters stance.
        let (mut rear_jump, mut front_jump) = (0.0_f64, 0.0_f64);
        for (d, before) in doms.iter().enumerate() {
            let after = &doms[(d + 1) % doms.len()];
            let lands = |g: &str| !before.stance.iter().any(|s| s == g) && after.stance.iter().any(|s| s == g);
            if lands("rear") {
                rear_jump = rear_jump.max((after.rear[0] - before.rear.last().unwrap()).abs());
            }
            if lands("front") {
                front_jump = front_jump.max((after.front[0] - before.front.last().unwrap()).abs());
            }
        }
        checks.push(check(
            format!(
                "{gait}: rear legs' jump at rear touch-down {rear_jump:.3}, front legs' at front touch-down {front_jump:.3} kg m^2/s (rear over 3 x front)"
            ),
            Some(rear_jump > 3.0 * front_jump),
            false,
        ));
    }
    claim(12, "The rear legs' angular momentum jumps at touch-down; the front legs' barely changes (2 m/s).", checks)
}

/// Evaluates the twelve claims on a study.
pub fn evaluate(study: &StudyResults) -> Result<Vec<Claim>, ReportError> {
    let work = |speed: f64| -> Result<GaitWork, ReportError> {
        FIG4_GAITS.iter().map(|g| Ok((g.to_string(), fig4_work(study, g, speed)?))).collect()
    };
    let (work2, work35) = (work(2.0)?, work(3.5)?);
    let solutions: Vec<(String, Option<std::rc::Rc<SolutionFile>>)> =
        FIG4_GAITS.iter().map(|g| Ok((g.to_string(), study.solution(g, 2.0)?))).collect::<Result<_, ReportError>>()?;
    let claims = vec![
        claim1(study),
        claim2(study),
        claim3(study),
        claim4(study),
        claim5(study),
        claim6(study),
        claim7(study),
        claim8(study),
        claim9(&work2),
        claim10(&work35),
        claim11(&solutions),
        claim12(&solutions),
    ];
    // The paper compares its four gaits: a study without one of them (a cut of the design study
    // on other designs) cannot judge a comparison, only PF's own claim 5.
    let missing: Vec<&str> = FIG4_GAITS
        .iter()
        .chain(["PF"].iter())
        .copied()
        .filter(|g| !study.library.rows.iter().any(|r| r.gait == *g))
        .collect();
    if missing.is_empty() {
        return Ok(claims);
    }
    Ok(claims
        .into_iter()
        .map(|c| {
            if c.number == 5 {
                return c;
            }
            let mut checks = vec![check(format!("the study has no {} on this design", missing.join(", ")), None, true)];
            checks.extend(c.checks);
            claim(c.number, c.statement, checks)
        })
        .collect())
}
