//! `report.md`: the figures, a summary per gait and design, the comparison with the authors'
//! library of the same design, the authors' own solutions imported with the split of each gap
//! into measured parts, and the claims (on the exact problem and, when given, on the authors').

use std::fmt::Write;

use super::claims::{Claim, Claims, Verdict};
use super::figures::{design_words, FigureNote, Figures};
use super::imports::{GapSplit, ImportTable};
use super::library::{AuthorsLibrary, LibraryTable};
use super::{ReportError, ReportInput, StudyResults};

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
pub fn summary_table(library: &LibraryTable) -> String {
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

/// The comparison with the authors' library of the same design (`library.variant`) at every
/// speed both have, one table per gait, and a line per gait with the mean difference.
pub fn authors_comparison(library: &LibraryTable, authors: &AuthorsLibrary) -> String {
    let mut out = String::new();
    let design = library.variant.as_str();
    for gait in library.gaits() {
        let published = authors.speeds(&gait, design);
        if published.is_empty() {
            let _ = writeln!(out, "**{gait}**: the authors published no library of it on this design.\n");
            continue;
        }
        let speeds: Vec<f64> = published.into_iter().filter(|&s| library.at(&gait, s).is_some()).collect();
        if speeds.is_empty() {
            let _ = writeln!(out, "**{gait}**: no speed in both libraries.\n");
            continue;
        }
        let mut diffs = Vec::new();
        let mut table = String::from(
            "| speed (m/s) | COT ours | COT authors | difference | relative | stride ours (s) | stride authors (s) |\n|---|---|---|---|---|---|---|\n",
        );
        for s in &speeds {
            let ours = library.at(&gait, *s).expect("filtered");
            let theirs = authors.point(&gait, design, *s).expect("listed");
            let d = ours.cost_of_transport - theirs.cost_of_transport;
            diffs.push(d / theirs.cost_of_transport);
            let _ = writeln!(
                table,
                "| {s:.2} | {:.3} | {:.3} | {d:+.3} | {:+.1} % | {:.3} | {} |",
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
        let verdict = verdict_words(c.verdict);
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

/// The authors' own solutions, gait by gait and design by design (each an `import.csv`): their
/// `CostValue`, their solution costed by our implementation of their objective and exactly, its
/// worst violation in our exact model and of our implementation of their problem, our optimum of
/// their problem and of the exact problem each re-solved from their solution, our study's exact
/// optimum on the same design, and the gap between the last and `CostValue` split into three
/// measured parts ([`GapSplit`]).
pub fn like_with_like(tables: &[ImportTable], study: &StudyResults) -> String {
    let mut out = String::new();
    for t in tables {
        let library = study.design(&t.variant).library;
        let _ = writeln!(out, "### {} on {}\n", t.gait, design_words(&t.variant));
        let mut table = String::from(
            "| speed (m/s) | their CostValue | their objective, ours | exact cost of their solution | its worst violation, exact model | its violation of their problem (ours) | our optimum of their problem, from their start | exact optimum from their start | our study's exact optimum | gap | = basin | + problem | + their solve |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|\n",
        );
        let mut splits: Vec<GapSplit> = Vec::new();
        let mut objective_match = 0.0_f64;
        let mut above: Vec<String> = Vec::new();
        for s in &t.speeds {
            let ours = library.at(&t.gait, s.speed).map(|r| r.cost_of_transport);
            let split = ours.and_then(|o| GapSplit::new(o, s));
            splits.extend(split);
            objective_match = objective_match.max((s.cost_their_objective / s.cost_value - 1.0).abs());
            match s.resolved_their_problem {
                Some(r) if r > s.cost_value => above.push(format!("{:.2} ({r:.4} > {:.4})", s.speed, s.cost_value)),
                None if s.their_problem_resolve_run => above.push(format!("{:.2} (no converged re-solve)", s.speed)),
                _ => {}
            }
            let violation = s
                .violation_their_problem
                .as_ref()
                .map_or_else(|| "-".into(), |(family, v)| format!("{v:.2e} ({family})"));
            let signed = |v: Option<f64>| v.map_or_else(|| "-".into(), |v| format!("{v:+.3}"));
            let _ = writeln!(
                table,
                "| {:.2} | {:.4} | {:.4} | {:.4} | {} | {violation} | {} | {} | {} | {} | {} | {} | {} |",
                s.speed,
                s.cost_value,
                s.cost_their_objective,
                s.cost_exact,
                s.verify_exact.replace('|', "\\|"),
                cell(s.resolved_their_problem, 4),
                cell(s.resolved_exact, 4),
                cell(ours, 4),
                signed(split.map(|p| p.gap)),
                signed(split.map(|p| p.basin)),
                signed(split.map(|p| p.problem)),
                signed(split.map(|p| p.their_solve)),
            );
        }
        let _ = write!(
            out,
            "{} speeds of their library; our implementation of their objective matches their CostValue within \
             {:.2} % at every one.",
            t.speeds.len(),
            100.0 * objective_match
        );
        if splits.is_empty() {
            out.push_str(" No speed has all three runs (the study, both re-solves), so the gap is not split here.");
        } else {
            let n = splits.len() as f64;
            let mean = |f: fn(&GapSplit) -> f64| splits.iter().map(f).sum::<f64>() / n;
            let _ = write!(
                out,
                " At the {} speeds with all three runs, our study's exact optimum minus their CostValue is on \
                 average {:+.4} = {:+.4} (the study's start against theirs, same exact problem) {:+.4} (the exact \
                 problem against theirs, both from their start) {:+.4} (our optimum of their problem from their \
                 start against their CostValue).",
                splits.len(),
                mean(|p| p.gap),
                mean(|p| p.basin),
                mean(|p| p.problem),
                mean(|p| p.their_solve),
            );
        }
        let departures: Vec<String> = t
            .families
            .iter()
            .filter(|f| f.speeds_beyond > 0)
            .map(|f| {
                format!(
                    "{} (at {} speeds, at most {:.2e}, at {:.2} m/s)",
                    f.family, f.speeds_beyond, f.largest, f.at_speed
                )
            })
            .collect();
        let resolved = t.speeds.iter().filter(|s| s.their_problem_resolve_run).count();
        if resolved == 0 {
            out.push_str(" Their problem was not re-solved from these solutions (imported with `--no-resolve` or `--no-resolve-their`).");
        } else if above.is_empty() {
            let _ = write!(
                out,
                " Under their problem our optimum is at or below their CostValue at every speed re-solved ({resolved})."
            );
        } else {
            let _ = write!(
                out,
                " Under their problem our optimum is not at or below their CostValue at {}: {}.",
                above.len(),
                above.join(", ")
            );
            if !departures.is_empty() {
                out.push_str(
                    " There their solution is not quite a point of our implementation of their problem (below), so \
                     our re-solve starts from a point it must first make feasible, and may end above their cost.",
                );
            }
        }
        if !departures.is_empty() {
            let _ = write!(
                out,
                " Families of our implementation of their problem (FROST's 18 coordinates and row forms, \
                 `problems/authors_code/full`) that their solutions break by more than {:.0e} (their relaxation and \
                 what their Ipopt leaves): {}; every other family holds at every speed (BENCHMARKS.md, \
                 \"Like with like in FROST's coordinates\").",
                super::imports::FAMILY_TOLERANCE,
                departures.join("; ")
            );
        }
        let _ = writeln!(out, "\n\n{table}");
    }
    out
}

/// The claims judged on two studies side by side: the exact problem's and the authors'.
pub fn claims_side_by_side(exact: &[Claim], authors_problem: &[Claim]) -> String {
    let mut out = String::from("| # | the paper says | exact problem | the authors' problem |\n|---|---|---|---|\n");
    for c in exact {
        let theirs =
            authors_problem.iter().find(|o| o.number == c.number).map_or("no data", |o| verdict_words(o.verdict));
        let _ = writeln!(out, "| {} | {} | {} | {theirs} |", c.number, c.statement, verdict_words(c.verdict));
    }
    out
}

fn verdict_words(v: Verdict) -> &'static str {
    match v {
        Verdict::Holds => "**holds**",
        Verdict::Partly => "**partly**",
        Verdict::DoesNotHold => "**does not hold**",
        Verdict::NoData => "no data",
    }
}

fn sources(out: &mut String, title: &str, study: &StudyResults) {
    let dirs: Vec<String> = study.dirs.iter().map(|d| format!("`{}`", d.display())).collect();
    let designs: Vec<String> = study
        .designs()
        .iter()
        .map(|d| {
            let library = study.design(d).library;
            let converged = library.rows.iter().filter(|r| r.converged).count();
            format!("{d}: {converged} of {} gait-speed pairs converged", library.rows.len())
        })
        .collect();
    let _ = writeln!(out, "- {title}: {} ({})", dirs.join(", "), designs.join("; "));
}

/// The whole `report.md`.
pub fn report(input: &ReportInput, figures: &Figures, claims: &Claims) -> Result<String, ReportError> {
    let mut out = String::from("# Optimal gaits of the A1: the paper's figures and claims from our study\n\n");
    out.push_str("Made by `gaitopt report` from the study's own numbers; nothing here is typed in by hand.\n\n");
    sources(&mut out, "study (exact problem)", &input.study);
    if let Some(p) = &input.authors_problem {
        sources(&mut out, "study of the authors' problem", p);
    }
    for t in &input.imports {
        let _ = writeln!(out, "- the authors' {} library on {}: `{}`", t.gait, t.variant, t.file.display());
    }
    match &input.authors_file {
        Some(f) => {
            let _ = writeln!(
                out,
                "- the authors' published costs: `{}` (per gait and design; the nominal BG and B2 libraries \
                 were not published, so those two are compared on the shifted designs only, never across designs)",
                f.display()
            );
        }
        None => out.push_str("- the authors' library: not given (the study names none, or it was not found)\n"),
    }
    out.push_str(
        "\nDesigns: `nominal` is the A1 as built (`models/a1.urdf`); `f10`, `b10`, `f20`, `b20` move the \
         trunk's centre of mass 100 or 200 mm forward or back (the authors' `a1f10` ... URDFs; the whole \
         body's centre of mass moves 37.8 or 75.7 mm). Every comparison below is within one design.\n",
    );
    out.push_str("\n## Figures\n\n");
    figure(&mut out, "Fig. 2: key frames at 3 m/s", &figures.fig2);
    for (design, note) in &figures.fig3 {
        let title =
            format!("Fig. 3: duty factor, stride time and cost of transport against speed, {}", design_words(design));
        figure(&mut out, &title, note);
    }
    figure(&mut out, "Fig. 4: joint work at 0.5, 2.0 and 3.5 m/s", &figures.fig4);
    figure(&mut out, "Fig. 5: angular momentum at 2 m/s", &figures.fig5);
    out.push_str("## The gaits\n\n");
    for design in input.study.designs() {
        let _ = writeln!(out, "**{}**\n", design_words(&design));
        out.push_str(&summary_table(&input.study.design(&design).library));
        out.push('\n');
    }
    out.push_str("## Against the authors' library, design by design\n\n");
    match &input.authors {
        Some(a) => {
            for design in input.study.designs() {
                let _ = writeln!(out, "### {}\n", design_words(&design));
                out.push_str(&authors_comparison(&input.study.design(&design).library, a));
            }
        }
        None => out.push_str("No authors' library was given.\n"),
    }
    if !input.imports.is_empty() {
        out.push_str("\n## The authors' own solutions, imported, checked and re-solved\n\n");
        out.push_str(
            "Each of the authors' solutions is imported (`gaitopt import-frost`) and costed by our \
             implementation of their objective (which must give their CostValue) and by our exact objective \
             (Simpson's rule); `verify` judges it in our exact model, and its largest violation of our \
             implementation of their problem (in FROST's 18 coordinates and row forms, \
             `problems/authors_code/full`; it is imported a second time into it) is measured. From it, our \
             implementation of their problem and our \
             exact problem are each re-solved. The gap between our study's exact optimum and their CostValue \
             then splits into three parts, each the difference of two runs: the start (our study's starts \
             against theirs, on the exact problem), the problem (the exact problem against theirs, both from \
             their start), and their solve (our optimum of their problem from their start against their \
             CostValue). The parts add up to the gap at every speed.\n\n",
        );
        out.push_str(&like_with_like(&input.imports, &input.study));
    }
    out.push_str("\n## The paper's claims\n\n");
    out.push_str(&claims_table(&claims.exact));
    if let Some(theirs) = &claims.authors_problem {
        out.push_str("\n### The claims on the exact problem and on the authors' problem\n\n");
        out.push_str(
            "The same checks on the study of the authors' problem (`studies/authors_code.json`, nominal design: \
             their grid, friction pyramid, clearance windows, stance-calf rule, stance foot boxes, unbounded \
             impulses, relaxed collocation, dynamics, stance-foot and virtual-constraint rows, their objective; \
             in our sagittal coordinates and row forms, `problems/authors_code`, not FROST's, \
             `problems/authors_code/full`, which the imports measure and re-solve).\n\n",
        );
        out.push_str(&claims_side_by_side(&claims.exact, theirs));
    }
    Ok(out)
}
