//! An animation of a solution: its stride repeated, moving forward, as an SVG animated with
//! SMIL (or the same SVG inside an HTML page); any browser plays it with no other software.

use std::path::Path;

use super::figures::gait_colour_hex;
use super::stick::{poses, Point2, Pose, StickModel};
use super::ReportError;
use crate::solution::SolutionFile;

/// Choices of an animation.
#[derive(Clone, Copy, Debug)]
pub struct AnimationOptions {
    /// Strides shown before the animation starts over.
    pub strides: usize,
    /// Frames per stride.
    pub frames_per_stride: usize,
    /// How many times slower than real time it plays.
    pub slowdown: f64,
}

impl Default for AnimationOptions {
    fn default() -> Self {
        AnimationOptions { strides: 4, frames_per_stride: 60, slowdown: 5.0 }
    }
}

/// The frames of an animation: `strides x frames_per_stride` poses evenly spaced in time, and
/// the last one (the end of the last stride, equal to the first moved forward).
pub fn frames(model: &StickModel, solution: &SolutionFile, options: &AnimationOptions) -> Vec<Pose> {
    let stride: f64 = solution.domains.iter().map(|d| d.duration).sum();
    let n = options.strides.max(1) * options.frames_per_stride.max(2);
    let times: Vec<f64> = (0..=n).map(|k| stride * options.strides.max(1) as f64 * k as f64 / n as f64).collect();
    poses(model, solution, &times)
}

const SCALE: f64 = 300.0;

fn points(ps: &[Point2], map: &impl Fn(Point2) -> (f64, f64)) -> String {
    ps.iter().map(|&p| map(p)).map(|(x, y)| format!("{x:.1},{y:.1}")).collect::<Vec<_>>().join(" ")
}

/// The animated SVG of `frames` (as from [`frames`]) lasting `seconds`.
pub fn svg(solution: &SolutionFile, frames: &[Pose], seconds: f64) -> String {
    let x_min = frames
        .iter()
        .flat_map(|f| f.trunk.iter().map(|p| p.0).chain(f.legs.iter().map(|l| l.foot.0)))
        .fold(f64::INFINITY, f64::min)
        - 0.1;
    let x_max = frames
        .iter()
        .flat_map(|f| f.trunk.iter().map(|p| p.0).chain(f.legs.iter().map(|l| l.foot.0)))
        .fold(f64::NEG_INFINITY, f64::max)
        + 0.1;
    let z_max = frames.iter().flat_map(|f| f.trunk.iter().map(|p| p.1)).fold(0.3, f64::max) + 0.1;
    let (width, height) = ((x_max - x_min) * SCALE, (z_max + 0.1) * SCALE + 30.0);
    let ground = z_max * SCALE + 30.0;
    let map = |p: Point2| ((p.0 - x_min) * SCALE, ground - p.1 * SCALE);
    let colour = gait_colour_hex(&solution.gait);
    let dur = format!("{seconds:.3}s");
    let animate = |attribute: &str, values: Vec<String>| {
        format!("<animate attributeName=\"{attribute}\" dur=\"{dur}\" repeatCount=\"indefinite\" calcMode=\"discrete\" values=\"{}\"/>", values.join(";"))
    };
    let mut out = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{width:.0}\" height=\"{height:.0}\" viewBox=\"0 0 {width:.0} {height:.0}\" font-family=\"sans-serif\">\n\
         <rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n\
         <text x=\"10\" y=\"20\" font-size=\"15\">{} at {:.2} m/s: COT {:.3}, stride {:.3} s, shown {:.0}x slower (filled feet: stance)</text>\n\
         <line x1=\"0\" y1=\"{ground:.1}\" x2=\"{width:.1}\" y2=\"{ground:.1}\" stroke=\"#555\" stroke-width=\"1.5\"/>\n",
        solution.gait,
        solution.speed,
        solution.summary.cost_of_transport,
        solution.summary.stride_time,
        seconds / (frames.last().map_or(1.0, |f| f.t).max(1e-9)),
    );
    // Ground ticks every 0.1 m show the forward motion.
    let mut x = (x_min * 10.0).ceil() / 10.0;
    while x < x_max {
        let (px, py) = map((x, 0.0));
        out.push_str(&format!(
            "<line x1=\"{px:.1}\" y1=\"{py:.1}\" x2=\"{:.1}\" y2=\"{:.1}\" stroke=\"#999\"/>\n",
            px - 6.0,
            py + 8.0
        ));
        x += 0.1;
    }
    let first = &frames[0];
    out.push_str(&format!(
        "<polygon class=\"trunk\" points=\"{}\" fill=\"#d9d9d9\" stroke=\"#333\" stroke-width=\"1.5\">{}</polygon>\n",
        points(&first.trunk, &map),
        animate("points", frames.iter().map(|f| points(&f.trunk, &map)).collect())
    ));
    for (g, leg) in first.legs.iter().enumerate() {
        let chain = |f: &Pose| points(&[f.legs[g].hip, f.legs[g].knee, f.legs[g].foot], &map);
        out.push_str(&format!(
            "<polyline class=\"leg {}\" points=\"{}\" fill=\"none\" stroke=\"{colour}\" stroke-width=\"4\" stroke-linejoin=\"round\">{}</polyline>\n",
            leg.group,
            chain(first),
            animate("points", frames.iter().map(chain).collect())
        ));
        let (cx, cy) = map(leg.foot);
        let fill = |f: &Pose| if f.legs[g].stance { colour.clone() } else { "white".to_string() };
        out.push_str(&format!(
            "<circle class=\"foot {}\" cx=\"{cx:.1}\" cy=\"{cy:.1}\" r=\"5\" fill=\"{}\" stroke=\"{colour}\" stroke-width=\"2\">{}{}{}</circle>\n",
            leg.group,
            fill(first),
            animate("cx", frames.iter().map(|f| format!("{:.1}", map(f.legs[g].foot).0)).collect()),
            animate("cy", frames.iter().map(|f| format!("{:.1}", map(f.legs[g].foot).1)).collect()),
            animate("fill", frames.iter().map(fill).collect()),
        ));
    }
    out.push_str("</svg>\n");
    out
}

/// Writes the animation of a solution to `out`: `.svg` for the SVG, `.html` for a page holding it.
pub fn write(
    solution_path: &Path,
    solution: &SolutionFile,
    out: &Path,
    options: &AnimationOptions,
) -> Result<usize, ReportError> {
    let model = StickModel::of(solution_path, solution)?;
    let frames = frames(&model, solution, options);
    let stride: f64 = solution.domains.iter().map(|d| d.duration).sum();
    let seconds = stride * options.strides.max(1) as f64 * options.slowdown;
    let image = svg(solution, &frames, seconds);
    let text = match out.extension().and_then(|e| e.to_str()) {
        Some("svg") => image,
        Some("html") => format!(
            "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>{} at {:.2} m/s</title></head>\n<body style=\"margin:0;background:white\">\n{image}</body></html>\n",
            solution.gait, solution.speed
        ),
        _ => {
            return Err(ReportError::Output {
                file: out.to_path_buf(),
                reason: "the animation's file name must end in .svg or .html".into(),
            })
        }
    };
    std::fs::write(out, text).map_err(|e| ReportError::Output { file: out.to_path_buf(), reason: e.to_string() })?;
    Ok(frames.len())
}
