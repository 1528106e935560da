//! Figs. 3, 4 and 5 of the paper, drawn with `plotters` as SVG and PNG.
//!
//! Text in the PNGs is rendered with the DejaVu Sans font committed in `assets/fonts/` (its
//! licence beside it), so no system font is needed; the SVGs carry their text as `<text>`
//! elements, which any browser renders.

use std::path::{Path, PathBuf};
use std::sync::Once;

use plotters::coord::Shift;
use plotters::prelude::*;

use super::library::{AuthorsLibrary, GAIT_ORDER, PAPER_GAITS};
use super::{ReportError, StudyResults};
use crate::gait::duty_factors;
use crate::solution::SolutionFile;
use crate::study::spec::NOMINAL;

/// What became of one figure: the files written, and what was missing from it.
#[derive(Clone, Debug, Default)]
pub struct FigureNote {
    /// File names (in the output folder) of the figure.
    pub files: Vec<String>,
    /// Series or panels left out for want of data, as sentences.
    pub missing: Vec<String>,
}

/// The notes of every figure of a report.
#[derive(Clone, Debug, Default)]
pub struct Figures {
    /// Fig. 2, key frames.
    pub fig2: FigureNote,
    /// Fig. 3, duty factor, stride time and COT against speed: one per design, nominal first.
    pub fig3: Vec<(String, FigureNote)>,
    /// Fig. 4, joint work.
    pub fig4: FigureNote,
    /// Fig. 5, angular momentum.
    pub fig5: FigureNote,
}

/// The colour of a gait in every figure (the paper's: PF purple, BE green, BG red, B2 blue; the
/// authors' B0 orange; the shipped 3-D gaits (`studies/gaits3d.json`) their own; any other grey).
pub fn gait_colour(gait: &str) -> RGBColor {
    match gait {
        "PF" => RGBColor(128, 40, 160),
        "BE" => RGBColor(20, 140, 40),
        "BG" => RGBColor(210, 30, 30),
        "B2" => RGBColor(30, 80, 210),
        "B0" => RGBColor(230, 130, 20),
        "TR" => RGBColor(0, 150, 150),
        "PA" => RGBColor(150, 110, 0),
        "TG" => RGBColor(200, 0, 130),
        "RG" => RGBColor(100, 60, 30),
        "HB" => RGBColor(90, 170, 0),
        "BG3" => RGBColor(250, 120, 120),
        "B23" => RGBColor(110, 160, 250),
        _ => RGBColor(90, 90, 90),
    }
}

/// The same colour as `#rrggbb`, for hand-written SVG.
pub fn gait_colour_hex(gait: &str) -> String {
    let RGBColor(r, g, b) = gait_colour(gait);
    format!("#{r:02x}{g:02x}{b:02x}")
}

const FONT: &str = "sans-serif";

fn register_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // The bytes are the committed DejaVu Sans; a parse failure would be a broken checkout.
        plotters::style::register_font(FONT, FontStyle::Normal, include_bytes!("../../assets/fonts/DejaVuSans.ttf"))
            .unwrap_or_else(|_| panic!("assets/fonts/DejaVuSans.ttf is not a font file"));
    });
}

/// A figure that can draw itself on any plotters backend.
trait Figure {
    /// Size in pixels.
    fn size(&self) -> (u32, u32);
    /// Draws the figure.
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String>;
}

fn text<E: std::fmt::Display>(e: E) -> String {
    e.to_string()
}

/// Draws `figure` as `<stem>.svg` and `<stem>.png` in `out`.
fn render<F: Figure>(
    figure: &F,
    out: &Path,
    stem: &str,
    written: &mut Vec<PathBuf>,
) -> Result<Vec<String>, ReportError> {
    register_font();
    let size = figure.size();
    let svg = out.join(format!("{stem}.svg"));
    let png = out.join(format!("{stem}.png"));
    let fail = |file: &Path, reason: String| ReportError::Output { file: file.to_path_buf(), reason };
    {
        let root = SVGBackend::new(&svg, size).into_drawing_area();
        figure.draw(&root).map_err(|r| fail(&svg, r))?;
        root.present().map_err(|e| fail(&svg, e.to_string()))?;
    }
    {
        let root = BitMapBackend::new(&png, size).into_drawing_area();
        figure.draw(&root).map_err(|r| fail(&png, r))?;
        root.present().map_err(|e| fail(&png, e.to_string()))?;
    }
    written.push(svg);
    written.push(png);
    Ok(vec![format!("{stem}.svg"), format!("{stem}.png")])
}

/// How a legend entry's line is drawn.
#[derive(Clone, Copy)]
enum Stroke {
    Solid,
    Dashed(u32, u32),
    Box,
}

/// A row of legend entries drawn at `(x, y)` of `area`, `step` pixels apart.
fn legend_row<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    (x, y): (i32, i32),
    step: i32,
    entries: &[(&str, RGBColor, Stroke)],
) -> Result<(), String> {
    for (i, (label, colour, stroke)) in entries.iter().enumerate() {
        let x = x + step * i as i32;
        let line = vec![(x, y + 8), (x + 30, y + 8)];
        match stroke {
            Stroke::Solid => area.draw(&PathElement::new(line, colour.stroke_width(3))).map_err(text)?,
            Stroke::Dashed(size, gap) => area
                .draw(&plotters::element::DashedPathElement::new(line, *size, *gap, colour.stroke_width(3)))
                .map_err(text)?,
            Stroke::Box => area.draw(&Rectangle::new([(x + 6, y), (x + 24, y + 16)], colour.filled())).map_err(text)?,
        }
        area.draw_text(label, &(FONT, 15).into_text_style(area), (x + 36, y)).map_err(text)?;
    }
    Ok(())
}

/// Splits a series where a speed between two of its points was tried and failed, so that a
/// failed speed is not bridged.
fn runs(points: &[(f64, f64)], failed: &[f64]) -> Vec<Vec<(f64, f64)>> {
    let mut out: Vec<Vec<(f64, f64)>> = Vec::new();
    for &p in points {
        match out.last_mut() {
            Some(run) if !failed.iter().any(|&f| f > run.last().expect("runs are non-empty").0 && f < p.0) => {
                run.push(p)
            }
            _ => out.push(vec![p]),
        }
    }
    out
}

/// One gait's curve in Fig. 3.
#[derive(Clone, Debug, Default)]
pub struct SpeedSeries {
    /// Gait name.
    pub gait: String,
    /// (speed, duty factor).
    pub duty: Vec<(f64, f64)>,
    /// (speed, stride time).
    pub stride: Vec<(f64, f64)>,
    /// (speed, cost of transport).
    pub cot: Vec<(f64, f64)>,
    /// Speeds tried that did not converge.
    pub failed: Vec<f64>,
}

/// Which of a series' quantities a panel shows.
type Pick = fn(&SpeedSeries) -> &Vec<(f64, f64)>;

struct Fig3 {
    design: String,
    ours: Vec<SpeedSeries>,
    authors: Vec<SpeedSeries>,
}

/// The authors' curves of Fig. 3 on the study's design (`study.library.variant`) only; their
/// duty factors use the stance sets of our solution of the same gait (the domain order of the
/// paper's hybrid models).
pub fn authors_series(study: &StudyResults, authors: &AuthorsLibrary) -> Result<Vec<SpeedSeries>, ReportError> {
    let design = study.library.variant.as_str();
    let mut out = Vec::new();
    for gait in GAIT_ORDER {
        let mut series = SpeedSeries { gait: gait.to_string(), ..SpeedSeries::default() };
        let ours = match study.library.converged(gait).iter().find(|r| r.solution.is_some()) {
            Some(row) => study.solution(gait, row.speed)?,
            None => None,
        };
        for speed in authors.speeds(gait, design) {
            let Some(p) = authors.point(gait, design, speed) else { continue };
            series.cot.push((speed, p.cost_of_transport));
            if let Some(t) = p.stride_time {
                series.stride.push((speed, t));
            }
            if let Some(s) = ours.as_ref().filter(|s| s.domains.len() == p.durations.len()) {
                let stands = |d: usize, g: usize| s.domains[d].stance.contains(&s.groups[g]);
                series.duty.push((speed, duty_factors(&p.durations, s.groups.len(), stands).1));
            }
        }
        if !series.cot.is_empty() {
            out.push(series);
        }
    }
    Ok(out)
}

/// Our curves of Fig. 3, one per gait of the library.
pub fn our_series(study: &StudyResults) -> Vec<SpeedSeries> {
    study
        .library
        .gaits()
        .into_iter()
        .map(|gait| {
            let rows = study.library.converged(&gait);
            SpeedSeries {
                duty: rows.iter().map(|r| (r.speed, r.duty_factor)).collect(),
                stride: rows.iter().map(|r| (r.speed, r.stride_time)).collect(),
                cot: rows.iter().map(|r| (r.speed, r.cost_of_transport)).collect(),
                failed: study.library.rows.iter().filter(|r| r.gait == gait && !r.converged).map(|r| r.speed).collect(),
                gait,
            }
        })
        .filter(|s| !s.cot.is_empty())
        .collect()
}

fn upper(values: impl Iterator<Item = f64>, floor: f64) -> f64 {
    let max = values.filter(|v| v.is_finite()).fold(floor, f64::max);
    max * 1.08
}

impl Figure for Fig3 {
    fn size(&self) -> (u32, u32) {
        (900, 1200)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        root.fill(&WHITE).map_err(text)?;
        let (title, body) = root.split_vertically(70);
        title
            .draw_text(
                &format!(
                    "Duty factor, stride time and cost of transport against speed: {}",
                    design_words(&self.design)
                ),
                &(FONT, 20).into_text_style(&title),
                (20, 10),
            )
            .map_err(text)?;
        let mut gaits: Vec<&str> = Vec::new();
        for s in self.ours.iter().chain(&self.authors) {
            if !gaits.contains(&s.gait.as_str()) {
                gaits.push(&s.gait);
            }
        }
        // The paper's order first, then any other gait.
        gaits.sort_by_key(|g| GAIT_ORDER.iter().position(|p| p == g).unwrap_or(GAIT_ORDER.len()));
        let mut entries: Vec<(&str, RGBColor, Stroke)> =
            gaits.iter().map(|g| (*g, gait_colour(g), Stroke::Solid)).collect();
        if !self.authors.is_empty() {
            entries.push(("authors' library of the same design, dashed", RGBColor(60, 60, 60), Stroke::Dashed(8, 5)));
        }
        legend_row(&title, (20, 42), 110, &entries)?;
        let panels = body.split_evenly((3, 1));
        let all = |f: fn(&SpeedSeries) -> &Vec<(f64, f64)>| {
            self.ours.iter().chain(&self.authors).flat_map(move |s| f(s).iter().map(|p| p.1)).collect::<Vec<f64>>()
        };
        let x_max = self.ours.iter().chain(&self.authors).flat_map(|s| s.cot.iter().map(|p| p.0)).fold(5.0, f64::max);
        let quantities: [(&str, &str, Pick, f64); 3] = [
            ("(A) duty factor", "duty factor", |s| &s.duty, 1.0),
            ("(B) stride time", "stride time (s)", |s| &s.stride, upper(all(|s| &s.stride).into_iter(), 0.1)),
            ("(C) cost of transport", "cost of transport", |s| &s.cot, upper(all(|s| &s.cot).into_iter(), 0.1)),
        ];
        for (panel, (caption, axis, pick, y_max)) in panels.iter().zip(quantities) {
            let mut chart = ChartBuilder::on(panel)
                .caption(caption, (FONT, 18))
                .margin(12)
                .x_label_area_size(45)
                .y_label_area_size(70)
                .build_cartesian_2d(0.0..x_max, 0.0..y_max)
                .map_err(text)?;
            chart
                .configure_mesh()
                .x_desc("average speed (m/s)")
                .y_desc(axis)
                .label_style((FONT, 14))
                .axis_desc_style((FONT, 15))
                .light_line_style(RGBColor(242, 242, 242))
                .max_light_lines(1)
                .draw()
                .map_err(text)?;
            for s in &self.authors {
                let colour = gait_colour(&s.gait);
                for run in runs(pick(s), &[]) {
                    chart
                        .draw_series(DashedLineSeries::new(run, 8, 5, colour.mix(0.8).stroke_width(2)))
                        .map_err(text)?;
                }
            }
            for s in &self.ours {
                let colour = gait_colour(&s.gait);
                for run in runs(pick(s), &s.failed) {
                    chart.draw_series(LineSeries::new(run.clone(), colour.stroke_width(2))).map_err(text)?;
                    chart.draw_series(run.iter().map(|&p| Circle::new(p, 3, colour.filled()))).map_err(text)?;
                }
            }
        }
        Ok(())
    }
}

/// The design (study variant) in words, for titles and tables.
pub fn design_words(variant: &str) -> String {
    match variant {
        "nominal" => "the A1 as built".into(),
        "f10" => "trunk centre of mass 100 mm forward (f10)".into(),
        "b10" => "trunk centre of mass 100 mm back (b10)".into(),
        "f20" => "trunk centre of mass 200 mm forward (f20)".into(),
        "b20" => "trunk centre of mass 200 mm back (b20)".into(),
        other => format!("design `{other}`"),
    }
}

/// Fig. 3 of one design: duty factor, stride time and cost of transport against speed, every
/// gait of the study on that design (`study.library.variant`), the authors' library of the same
/// design dashed. The nominal design's files are `fig3_speed.*`, another's
/// `fig3_speed_<variant>.*`.
pub fn fig3_speed(
    study: &StudyResults,
    authors: Option<&AuthorsLibrary>,
    out: &Path,
    written: &mut Vec<PathBuf>,
) -> Result<FigureNote, ReportError> {
    let design = study.library.variant.clone();
    let ours = our_series(study);
    let authors = match authors {
        Some(a) => authors_series(study, a)?,
        None => Vec::new(),
    };
    // The paper's gaits are expected of a nominal study of them (not of a study of other gaits).
    let of_the_paper = ours.iter().any(|s| PAPER_GAITS.contains(&s.gait.as_str()));
    let expected: &[&str] = if design == NOMINAL && of_the_paper { &PAPER_GAITS } else { &[] };
    let mut missing: Vec<String> = expected
        .iter()
        .filter(|g| !ours.iter().any(|s| s.gait == **g))
        .map(|g| format!("{g}: no converged speed in the study"))
        .collect();
    if authors.is_empty() {
        missing.push(format!("the authors' library of this design ({design}): not given or none published"));
    }
    let stem = if design == NOMINAL { "fig3_speed".to_string() } else { format!("fig3_speed_{design}") };
    let figure = Fig3 { design, ours, authors };
    Ok(FigureNote { files: render(&figure, out, &stem, written)?, missing })
}

/// The bounding gaits and speeds of Fig. 4.
pub const FIG4_GAITS: [&str; 3] = ["BE", "BG", "B2"];
/// The speeds of Fig. 4, m/s.
pub const FIG4_SPEEDS: [f64; 3] = [0.5, 2.0, 3.5];
/// The joints of Fig. 4 in the paper's order, as named in solution files.
pub const FIG4_JOINTS: [(&str, &str); 4] = [
    ("rear_thigh", "rear thigh"),
    ("front_thigh", "front thigh"),
    ("rear_calf", "rear calf"),
    ("front_calf", "front calf"),
];

/// Work of one joint of one leg (the pair's work over its legs), J.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LegJointWork {
    /// Positive work in stance.
    pub stance_positive: f64,
    /// Negative work in stance (a negative number).
    pub stance_negative: f64,
    /// Positive work in swing.
    pub swing_positive: f64,
    /// Negative work in swing (a negative number).
    pub swing_negative: f64,
}

/// The work of one leg's joint in a solution (the right leg's, as in the paper: the pair's
/// work divided by its number of legs, which move alike).
pub fn leg_joint_work(solution: &SolutionFile, joint: &str, legs_per_pair: usize) -> Option<LegJointWork> {
    let w = solution.analysis.joint_work.iter().find(|w| w.joint == joint)?;
    let n = legs_per_pair.max(1) as f64;
    Some(LegJointWork {
        stance_positive: w.stance_positive / n,
        stance_negative: w.stance_negative / n,
        swing_positive: w.swing_positive / n,
        swing_negative: w.swing_negative / n,
    })
}

/// Legs per contact group of a solution's problem: the sagittal map copies each pair's right leg
/// to its left, so every A1 pair has two.
pub fn legs_per_pair(solution_path: &Path, solution: &SolutionFile) -> Result<usize, ReportError> {
    let problem = super::problem_of(solution_path, solution)?;
    let legs: Vec<usize> = problem.file().contact_groups.iter().map(|g| g.legs.len()).collect();
    match legs.first() {
        Some(&n) if legs.iter().all(|&l| l == n) => Ok(n),
        _ => Err(ReportError::Input {
            file: problem.path().to_path_buf(),
            reason: "the report needs contact groups of equal size (legs per pair)".into(),
        }),
    }
}

struct Fig4 {
    /// (gait, speed, the four joints' work) for every panel that has a solution.
    panels: Vec<(String, f64, Option<[LegJointWork; 4]>)>,
}

const POSITIVE_STANCE: RGBColor = RGBColor(235, 120, 20);
const POSITIVE_SWING: RGBColor = RGBColor(250, 195, 140);
const NEGATIVE_STANCE: RGBColor = RGBColor(95, 95, 95);
const NEGATIVE_SWING: RGBColor = RGBColor(185, 185, 185);

impl Figure for Fig4 {
    fn size(&self) -> (u32, u32) {
        (1200, 900)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        root.fill(&WHITE).map_err(text)?;
        let (title, body) = root.split_vertically(60);
        let style = (FONT, 18).into_text_style(&title);
        title.draw_text("Work of one leg's joints over a stride (J)", &style, (20, 8)).map_err(text)?;
        let legend = [
            ("positive, stance (left bar)", POSITIVE_STANCE, Stroke::Box),
            ("positive, swing (right bar)", POSITIVE_SWING, Stroke::Box),
            ("negative, stance", NEGATIVE_STANCE, Stroke::Box),
            ("negative, swing", NEGATIVE_SWING, Stroke::Box),
        ];
        legend_row(&title, (20, 36), 270, &legend)?;
        // One scale per speed (column), shared by the gaits.
        let column_max = |speed: f64| {
            self.panels
                .iter()
                .filter(|p| p.1 == speed)
                .filter_map(|p| p.2)
                .flatten()
                .flat_map(|w| [w.stance_positive, -w.stance_negative, w.swing_positive, -w.swing_negative])
                .fold(0.5, f64::max)
                * 1.15
        };
        let cells = body.split_evenly((FIG4_GAITS.len(), FIG4_SPEEDS.len()));
        for (cell, (gait, speed, work)) in cells.iter().zip(&self.panels) {
            let y_max = column_max(*speed);
            let caption = format!("{gait} at {speed:.1} m/s");
            let mut chart = ChartBuilder::on(cell)
                .caption(&caption, (FONT, 16))
                .margin(8)
                .x_label_area_size(10)
                .y_label_area_size(50)
                .build_cartesian_2d(-0.5..3.5, -1.15 * y_max..y_max)
                .map_err(text)?;
            chart
                .configure_mesh()
                .disable_x_mesh()
                .x_labels(0)
                .y_label_formatter(&|v| format!("{:.1}", if v.abs() < 1e-9 { 0.0 } else { *v }))
                .y_desc("work (J)")
                .label_style((FONT, 12))
                .axis_desc_style((FONT, 13))
                .light_line_style(RGBColor(242, 242, 242))
                .max_light_lines(1)
                .draw()
                .map_err(text)?;
            chart.draw_series(LineSeries::new([(-0.5, 0.0), (3.5, 0.0)], BLACK)).map_err(text)?;
            for (j, (_, name)) in FIG4_JOINTS.iter().enumerate() {
                let x = j as f64;
                chart
                    .draw_series(std::iter::once(Text::new(
                        name.to_string(),
                        (x - 0.35, -y_max * 1.04),
                        (FONT, 12).into_font(),
                    )))
                    .map_err(text)?;
            }
            let Some(work) = work else {
                chart
                    .draw_series(std::iter::once(Text::new("no solution", (1.0, y_max * 0.5), (FONT, 16).into_font())))
                    .map_err(text)?;
                continue;
            };
            for (j, w) in work.iter().enumerate() {
                let x = j as f64;
                let bars = [
                    (x - 0.38, x - 0.02, w.stance_positive, POSITIVE_STANCE),
                    (x - 0.38, x - 0.02, w.stance_negative, NEGATIVE_STANCE),
                    (x + 0.02, x + 0.38, w.swing_positive, POSITIVE_SWING),
                    (x + 0.02, x + 0.38, w.swing_negative, NEGATIVE_SWING),
                ];
                chart
                    .draw_series(bars.iter().map(|&(a, b, v, c)| Rectangle::new([(a, 0.0), (b, v)], c.filled())))
                    .map_err(text)?;
            }
        }
        Ok(())
    }
}

/// The work of the four joints of Fig. 4 in a gait's solution at a speed, if the study has it.
pub fn fig4_work(study: &StudyResults, gait: &str, speed: f64) -> Result<Option<[LegJointWork; 4]>, ReportError> {
    let Some(solution) = study.solution(gait, speed)? else { return Ok(None) };
    let path = study.library.at(gait, speed).and_then(|r| r.solution.clone()).expect("a loaded solution has a path");
    let legs = legs_per_pair(&path, &solution)?;
    let mut out = [LegJointWork::default(); 4];
    for (slot, (joint, _)) in out.iter_mut().zip(FIG4_JOINTS) {
        match leg_joint_work(&solution, joint, legs) {
            Some(w) => *slot = w,
            None => {
                return Err(ReportError::Input {
                    file: path,
                    reason: format!("the analysis has no joint `{joint}` (is it a file of an older version?)"),
                })
            }
        }
    }
    Ok(Some(out))
}

/// Fig. 4: positive and negative work of the front and rear thigh and calf in stance and swing,
/// BE, BG and B2 at 0.5, 2.0 and 3.5 m/s.
pub fn fig4_joint_work(
    study: &StudyResults,
    out: &Path,
    written: &mut Vec<PathBuf>,
) -> Result<FigureNote, ReportError> {
    let mut panels = Vec::new();
    let mut missing = Vec::new();
    for gait in FIG4_GAITS {
        for speed in FIG4_SPEEDS {
            let work = fig4_work(study, gait, speed)?;
            if work.is_none() {
                missing.push(format!("{gait} at {speed:.1} m/s: no converged solution"));
            }
            panels.push((gait.to_string(), speed, work));
        }
    }
    let figure = Fig4 { panels };
    Ok(FigureNote { files: render(&figure, out, "fig4_joint_work", written)?, missing })
}

/// Angular momentum series of one solution for Fig. 5.
#[derive(Clone, Debug, Default)]
pub struct MomentumSeries {
    /// Gait name.
    pub gait: String,
    /// Time since the stride's start, s, at every point (a domain's last point and the next
    /// one's first share their time: the impact's jump shows as a vertical step).
    pub t: Vec<f64>,
    /// Whole body, kg m^2/s.
    pub total: Vec<f64>,
    /// Torso.
    pub torso: Vec<f64>,
    /// Front legs.
    pub front: Vec<f64>,
    /// Rear legs.
    pub rear: Vec<f64>,
    /// (start time, name) of every domain.
    pub domains: Vec<(f64, String)>,
    /// Stride time, s.
    pub stride: f64,
}

/// The pitch angular momentum series of a solution, its groups named `front` and `rear`.
pub fn momentum_series(solution: &SolutionFile, file: &Path) -> Result<MomentumSeries, ReportError> {
    let group = |name: &str| {
        solution.groups.iter().position(|g| g == name).ok_or_else(|| ReportError::Input {
            file: file.to_path_buf(),
            reason: format!("the solution has no contact group `{name}` (groups: {:?})", solution.groups),
        })
    };
    let (front, rear) = (group("front")?, group("rear")?);
    if solution.analysis.angular_momentum.len() != solution.domains.len() {
        return Err(ReportError::Input {
            file: file.to_path_buf(),
            reason: "the analysis has no angular momentum per domain (is it a file of an older version?)".into(),
        });
    }
    let mut s = MomentumSeries { gait: solution.gait.clone(), ..MomentumSeries::default() };
    for (domain, m) in solution.domains.iter().zip(&solution.analysis.angular_momentum) {
        s.domains.push((m.t.first().copied().unwrap_or(s.stride), domain.name.clone()));
        s.t.extend(&m.t);
        s.total.extend(&m.total);
        s.torso.extend(&m.torso);
        s.front.extend(&m.groups[front]);
        s.rear.extend(&m.groups[rear]);
        s.stride += domain.duration;
    }
    Ok(s)
}

struct Fig5 {
    series: Vec<MomentumSeries>,
    speed: f64,
}

const TORSO: RGBColor = RGBColor(240, 130, 20);
const FRONT: RGBColor = RGBColor(30, 90, 220);
const REAR: RGBColor = RGBColor(20, 150, 60);
const BOUNDARY: RGBColor = RGBColor(90, 90, 90);

impl Figure for Fig5 {
    fn size(&self) -> (u32, u32) {
        (900, 300 * self.series.len().max(1) as u32 + 70)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        root.fill(&WHITE).map_err(text)?;
        let (title, body) = root.split_vertically(70);
        let caption = format!(
            "Pitch angular momentum about the centre of mass over one stride at {:.1} m/s (positive: clockwise, x to the right)",
            self.speed
        );
        title.draw_text(&caption, &(FONT, 16).into_text_style(&title), (20, 10)).map_err(text)?;
        let legend = [
            ("total", BLACK, Stroke::Solid),
            ("torso", TORSO, Stroke::Solid),
            ("front legs", FRONT, Stroke::Dashed(2, 4)),
            ("rear legs", REAR, Stroke::Dashed(8, 5)),
            ("domain boundary", BOUNDARY, Stroke::Dashed(6, 4)),
        ];
        legend_row(&title, (20, 40), 150, &legend)?;
        let y_max = self
            .series
            .iter()
            .flat_map(|s| s.total.iter().chain(&s.torso).chain(&s.front).chain(&s.rear))
            .fold(0.05_f64, |m, v| m.max(v.abs()))
            * 1.1;
        let panels = body.split_evenly((self.series.len().max(1), 1));
        for (panel, s) in panels.iter().zip(&self.series) {
            let mut chart = ChartBuilder::on(panel)
                .caption(&s.gait, (FONT, 17))
                .margin(10)
                .x_label_area_size(40)
                .y_label_area_size(70)
                .build_cartesian_2d(0.0..s.stride, -y_max..y_max)
                .map_err(text)?;
            chart
                .configure_mesh()
                .x_desc("time in the stride (s)")
                .y_desc("L_y (kg m^2/s)")
                .label_style((FONT, 13))
                .axis_desc_style((FONT, 14))
                .light_line_style(RGBColor(242, 242, 242))
                .max_light_lines(1)
                .draw()
                .map_err(text)?;
            for (t0, name) in &s.domains {
                if *t0 > 0.0 {
                    chart
                        .draw_series(DashedLineSeries::new(
                            [(*t0, -y_max), (*t0, y_max)],
                            6,
                            4,
                            BOUNDARY.stroke_width(1),
                        ))
                        .map_err(text)?;
                }
                let label = Text::new(name.clone(), (*t0 + 0.003, y_max * 0.92), (FONT, 13).into_font());
                chart.draw_series(std::iter::once(label)).map_err(text)?;
            }
            let points = |v: &[f64]| s.t.iter().copied().zip(v.iter().copied()).collect::<Vec<_>>();
            chart.draw_series(LineSeries::new(points(&s.total), BLACK.stroke_width(2))).map_err(text)?;
            chart.draw_series(LineSeries::new(points(&s.torso), TORSO.stroke_width(2))).map_err(text)?;
            chart.draw_series(DashedLineSeries::new(points(&s.front), 2, 4, FRONT.stroke_width(2))).map_err(text)?;
            chart.draw_series(DashedLineSeries::new(points(&s.rear), 8, 5, REAR.stroke_width(2))).map_err(text)?;
        }
        Ok(())
    }
}

/// The speed of Fig. 5, m/s.
pub const FIG5_SPEED: f64 = 2.0;

/// A gait's angular momentum series at a speed, if the study has its solution.
pub fn fig5_series(study: &StudyResults, gait: &str, speed: f64) -> Result<Option<MomentumSeries>, ReportError> {
    let Some(solution) = study.solution(gait, speed)? else { return Ok(None) };
    let path = study.library.at(gait, speed).and_then(|r| r.solution.clone()).expect("a loaded solution has a path");
    momentum_series(&solution, &path).map(Some)
}

/// Fig. 5: pitch angular momentum about the COM over one stride at 2 m/s, total, torso, front
/// and rear legs, for BE, BG and B2, domain boundaries marked.
pub fn fig5_angular_momentum(
    study: &StudyResults,
    out: &Path,
    written: &mut Vec<PathBuf>,
) -> Result<FigureNote, ReportError> {
    let mut series = Vec::new();
    let mut missing = Vec::new();
    for gait in FIG4_GAITS {
        match fig5_series(study, gait, FIG5_SPEED)? {
            Some(s) => series.push(s),
            None => missing.push(format!("{gait} at {FIG5_SPEED:.1} m/s: no converged solution")),
        }
    }
    let figure = Fig5 { series, speed: FIG5_SPEED };
    Ok(FigureNote { files: render(&figure, out, "fig5_angular_momentum", written)?, missing })
}
