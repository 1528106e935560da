//! `report.md`: the figures, a summary per gait, the comparison with the authors' library, the
//! claims table and, when given, the comparison of our settings with the paper's.

use std::fmt::Write;

use super::claims::{Claim, Verdict};
use super::figures::{FigureNote, Figures};
use super::library::{AuthorsLibrary, Library};
use super::{ReportError, ReportInput, Study};

/// The speeds of the summary table's COT columns, m/s.
pub const SUMMARY_SPEEDS: [f64; 5] = [0.5, 1.0, 2.0, 3.0, 4.0];

fn figure(out: &mut String, title: &str, note: &FigureNote) {
    let _ = writeln!(out, "### {title}\n");
    let png = note.files.iter().find(|f| f.ends_with(".png"));
    let svg = note.files.iter().find(|f| f.ends_with(".svg"));
    if let Some(img) = png.or(svg) {
        let _ = writeln!(out, "![{title}]({img})\n");
    }
    if let (Some(_), Some(svg)) = (png, svg) {
        let _ = writeln!(out, "Vector version: [{svg}]({svg}).\n");
    }
    for m in &note.missing {
        let _ = writeln!(out, "- missing: {m}");
    }
    if !note.missing.is_empty() {
        out.push('\n');
    }
}

fn cell(value: Option<f64>, digits: usize) -> String {
    value.map_or_else(|| "-".into(), |v| format!("{v:.digits$}"))
}

/// The summary table: per gait its feasible range, speeds that failed inside it, the least COT
/// and its speed, and the COT at [`SUMMARY_SPEEDS`].
pub fn summary_table(library: &Library) -> String {
    let mut out = String::from(
        "| gait | feasible range (m/s) | converged / tried | failed inside the range | min COT | at (m/s) |",
    );
    for s in SUMMARY_SPEEDS {
        let _ = write!(out, " COT {s:.1} |");
    }
    out.push_str("\n|---|---|---|---|---|---|");
    out.push_str(&"---|".repeat(SUMMARY_SPEEDS.len()));
    out.push('\n');
    for gait in library.gaits() {
        let rows: Vec<_> = library.rows.iter().filter(|r| r.gait == gait).collect();
        let range = library.feasible_range(&gait);
        let holes: Vec<String> = rows
            .iter()
            .filter(|r| !r.converged && range.is_some_and(|(a, b)| r.speed > a && r.speed < b))
            .map(|r| format!("{:.2}", r.speed))
            .collect();
        let min = library.min_cot(&gait);
        let _ = write!(
            out,
            "| {gait} | {} | {} / {} | {} | {} | {} |",
            range.map_or_else(|| "none".into(), |(a, b)| format!("{a:.2}-{b:.2}")),
            rows.iter().filter(|r| r.converged).count(),
            rows.len(),
            if holes.is_empty() { "none".into() } else { holes.join(", ") },
            cell(min.map(|r| r.cost_of_transport), 3),
            cell(min.map(|r| r.speed), 2),
        );
        for s in SUMMARY_SPEEDS {
            let _ = write!(out, " {} |", cell(library.at(&gait, s).map(|r| r.cost_of_transport), 3));
        }
        out.push('\n');
    }
    out
}

/// The comparison with the authors' library at every speed both have, one table per gait, and
/// a line per gait with the mean difference.
pub fn authors_comparison(library: &Library, authors: &AuthorsLibrary) -> String {
    let mut out = String::new();
    for gait in library.gaits() {
        let speeds: Vec<f64> = authors.speeds(&gait).into_iter().filter(|&s| library.at(&gait, s).is_some()).collect();
        if speeds.is_empty() {
            let _ = writeln!(out, "**{gait}**: no speed in both libraries.\n");
            continue;
        }
        let mut diffs = Vec::new();
        let mut table = String::from(
            "| speed (m/s) | COT ours | COT authors | difference | relative | stride ours (s) | stride authors (s) | authors' source |\n|---|---|---|---|---|---|---|---|\n",
        );
        for s in &speeds {
            let ours = library.at(&gait, *s).expect("filtered");
            let theirs = authors.point(&gait, *s).expect("listed");
            let d = ours.cost_of_transport - theirs.cost_of_transport;
            diffs.push(d / theirs.cost_of_transport);
            let source = match theirs.spread {
                Some((f, b)) => format!("{} ({f:.3}, {b:.3})", theirs.source),
                None => theirs.source.to_string(),
            };
            let _ = writeln!(
                table,
                "| {s:.2} | {:.3} | {:.3} | {d:+.3} | {:+.1} % | {:.3} | {} | {source} |",
                ours.cost_of_transport,
                theirs.cost_of_transport,
                100.0 * d / theirs.cost_of_transport,
                ours.stride_time,
                cell(theirs.stride_time, 3),
            );
        }
        let mean = diffs.iter().sum::<f64>() / diffs.len() as f64;
        let lower = diffs.iter().filter(|d| **d < 0.0).count();
        let _ = writeln!(
            out,
            "**{gait}**: {} speeds in both; ours is lower at {lower}; mean relative difference {:+.1} %.\n\n{table}",
            speeds.len(),
            100.0 * mean
        );
    }
    out
}

fn mark(pass: Option<bool>) -> &'static str {
    match pass {
        Some(true) => "yes",
        Some(false) => "NO",
        None => "n/a",
    }
}

/// The claims table: each claim, its checks with the numbers, and the verdict.
pub fn claims_table(claims: &[Claim]) -> String {
    let mut out =
        String::from("| # | the paper says | the study's numbers (check passes?) | verdict |\n|---|---|---|---|\n");
    for c in claims {
        // A `|` inside a cell would end it.
        let checks: Vec<String> =
            c.checks.iter().map(|k| format!("{} ({})", k.text.replace('|', "\\|"), mark(k.pass))).collect();
        let verdict = match c.verdict {
            Verdict::Holds => "**holds**",
            Verdict::Partly => "**partly**",
            Verdict::DoesNotHold => "**does not hold**",
            Verdict::NoData => "no data",
        };
        let _ = writeln!(out, "| {} | {} | {} | {verdict} |", c.number, c.statement, checks.join("<br>"));
    }
    let count = |v: Verdict| claims.iter().filter(|c| c.verdict == v).count();
    let _ = writeln!(
        out,
        "\n{} hold, {} partly, {} do not hold, {} without data.",
        count(Verdict::Holds),
        count(Verdict::Partly),
        count(Verdict::DoesNotHold),
        count(Verdict::NoData)
    );
    out
}

/// Our problem against the authors' problem (the second study) and the authors' library: per
/// gait and speed where both studies have a solution, and per gait the mean of each part of the
/// difference with the authors,
/// `ours - authors = (ours - theirs by Simpson) + (theirs by Simpson - their objective) + (their objective - authors)`:
/// what the authors' problem changes (first part, in true cost), what the left Riemann sum
/// understates (second), and what remains (other local minima, the solver).
pub fn paper_settings_comparison(
    ours: &Study,
    paper: &Study,
    authors: Option<&AuthorsLibrary>,
) -> Result<String, ReportError> {
    let mut out = String::new();
    for gait in ours.library.gaits() {
        let speeds: Vec<f64> = ours
            .library
            .converged(&gait)
            .iter()
            .map(|r| r.speed)
            .filter(|&s| paper.library.at(&gait, s).is_some())
            .collect();
        if speeds.is_empty() {
            let _ = writeln!(out, "**{gait}**: no speed converged in both settings.\n");
            continue;
        }
        let mut table = String::from(
            "| speed (m/s) | COT ours | paper settings: objective | by Simpson | authors | ours - paper (Simpson) | rule: Simpson - objective | paper objective - authors |\n|---|---|---|---|---|---|---|---|\n",
        );
        let mut parts = [0.0; 3];
        let mut counted = 0usize;
        for s in &speeds {
            let a = ours.library.at(&gait, *s).expect("filtered").cost_of_transport;
            let p = paper.library.at(&gait, *s).expect("filtered").cost_of_transport;
            let simpson = paper.simpson_cost_of_transport(&gait, *s)?;
            let theirs = authors.and_then(|l| l.point(&gait, *s)).map(|t| t.cost_of_transport);
            if let (Some(ps), Some(t)) = (simpson, theirs) {
                parts[0] += a - ps;
                parts[1] += ps - p;
                parts[2] += p - t;
                counted += 1;
            }
            let signed = |v: Option<f64>| v.map_or_else(|| "-".into(), |v| format!("{v:+.3}"));
            let _ = writeln!(
                table,
                "| {s:.2} | {a:.3} | {p:.3} | {} | {} | {} | {} | {} |",
                cell(simpson, 3),
                cell(theirs, 3),
                signed(simpson.map(|ps| a - ps)),
                signed(simpson.map(|ps| ps - p)),
                signed(theirs.map(|t| p - t)),
            );
        }
        let _ = write!(out, "**{gait}**: {} speeds in both settings.", speeds.len());
        if counted > 0 {
            let [settings, rule, rest] = parts.map(|v| v / counted as f64);
            let total = settings + rule + rest;
            let _ = write!(
                out,
                " At the {counted} speeds the authors also have, the mean of ours - authors, {total:+.3}, is \
                 {settings:+.3} from the authors' problem (in true cost), \
                 {rule:+.3} from the left Riemann sum and {rest:+.3} that remains (other optima, their solver)."
            );
        }
        let _ = writeln!(out, "\n\n{table}");
    }
    Ok(out)
}

fn sources(out: &mut String, title: &str, study: &Study) {
    let dirs: Vec<String> = study.dirs.iter().map(|d| format!("`{}`", d.display())).collect();
    let tried = study.library.rows.len();
    let converged = study.library.rows.iter().filter(|r| r.converged).count();
    let _ = write!(out, "- {title}: {} ({converged} of {tried} gait-speed pairs converged)", dirs.join(", "));
    let others = &study.library.other_variants;
    if others.is_empty() {
        out.push('\n');
    } else {
        let named: Vec<String> = others.iter().map(|(v, n)| format!("{v} ({n} rows)")).collect();
        let _ = writeln!(
            out,
            "; the nominal robot's rows only: the design variants {} are not drawn here",
            named.join(", ")
        );
    }
}

/// The whole `report.md`.
pub fn report(input: &ReportInput, figures: &Figures, claims: &[Claim]) -> Result<String, ReportError> {
    let mut out = String::from("# Optimal gaits of the A1: the paper's figures and claims from our study\n\n");
    out.push_str("Made by `gaitopt report` from the study's own numbers; nothing here is typed in by hand.\n\n");
    sources(&mut out, "study", &input.study);
    if let Some(p) = &input.paper_settings {
        sources(&mut out, "paper settings", p);
    }
    match &input.authors_file {
        Some(f) => {
            let _ = writeln!(
                out,
                "- the authors' library: `{}` (published with the paper's code; nominal PF and BE libraries, \
                 BG and B2 only with the trunk's centre of mass shifted, so their numbers here are the mean of \
                 the 100 mm forward and 100 mm back libraries)",
                f.display()
            );
        }
        None => out.push_str("- the authors' library: not given (the study names none, or it was not found)\n"),
    }
    out.push_str("\n## Figures\n\n");
    figure(&mut out, "Fig. 2: key frames at 3 m/s", &figures.fig2);
    figure(&mut out, "Fig. 3: duty factor, stride time and cost of transport against speed", &figures.fig3);
    figure(&mut out, "Fig. 4: joint work at 0.5, 2.0 and 3.5 m/s", &figures.fig4);
    figure(&mut out, "Fig. 5: angular momentum at 2 m/s", &figures.fig5);
    out.push_str("## The gaits\n\n");
    out.push_str(&summary_table(&input.study.library));
    out.push_str("\n## Against the authors' library\n\n");
    match &input.authors {
        Some(a) => out.push_str(&authors_comparison(&input.study.library, a)),
        None => out.push_str("No authors' library was given.\n"),
    }
    out.push_str("\n## The paper's claims\n\n");
    out.push_str(&claims_table(claims));
    if let Some(p) = &input.paper_settings {
        out.push_str("\n## Our settings against the paper's\n\n");
        out.push_str(
            "The second study poses the authors' problem (`studies/authors_code.json`: their grid, friction \
             pyramid, clearance windows, stance-calf rule, stance foot boxes, unbounded impulses, collocation, \
             dynamics, stance-foot and virtual-constraint rows relaxed to 1e-3, a left Riemann sum for the \
             cost integral). Its optima are costed twice: by its own objective and by Simpson's rule on the \
             same trajectory. Each difference from the authors splits into what their problem changes, what \
             the left sum understates, and the rest (other local minima, the solver).\n\n",
        );
        out.push_str(&paper_settings_comparison(&input.study, p, input.authors.as_ref())?);
    }
    Ok(out)
}
