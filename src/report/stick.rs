//! Stick figures of a solved motion, from its reduced coordinates through the model's forward
//! kinematics: the trunk, each leg pair's thigh and calf (the right legs; the left ones copy
//! them), the feet, marked when in stance. Fig. 2's key frames and the animation use them.

use std::path::{Path, PathBuf};

use super::figures::{gait_colour_hex, FigureNote};
use super::library::PAPER_GAITS;
use super::{ReportError, StudyResults};
use crate::model::frame_position;
use crate::robot::Robot;
use crate::solution::{PointSolution, SolutionFile};

/// Thickness of the drawn trunk, m (a drawing choice; the A1's trunk is about 0.11 m tall).
const TRUNK_THICKNESS: f64 = 0.1;
/// How far the drawn trunk reaches past the hips, m.
const TRUNK_OVERHANG: f64 = 0.05;

/// A point in the sagittal plane: (x forward, z up), m.
pub type Point2 = (f64, f64);

/// One leg of a stick figure.
#[derive(Clone, Debug, PartialEq)]
pub struct Leg {
    /// Its contact group, e.g. `front`.
    pub group: String,
    /// Thigh joint (hip of the sagittal model).
    pub hip: Point2,
    /// Knee.
    pub knee: Point2,
    /// Foot.
    pub foot: Point2,
    /// Whether the group is in stance.
    pub stance: bool,
}

/// The robot at one instant.
#[derive(Clone, Debug, PartialEq)]
pub struct Pose {
    /// Time since the first stride's start, s.
    pub t: f64,
    /// Name of the domain the instant is in.
    pub domain: String,
    /// The trunk's corners, counter-clockwise from rear bottom.
    pub trunk: [Point2; 4],
    /// The legs, one per contact group.
    pub legs: Vec<Leg>,
}

/// What it takes to draw a solution: the robot and the frames of each group's first leg.
pub struct StickModel {
    robot: Robot,
    /// Per group: name, then the frames of its first leg's hip, thigh, calf and foot.
    legs: Vec<(String, [usize; 4])>,
    /// Reduced coordinates x, z, pitch.
    base: [usize; 3],
}

impl StickModel {
    /// Builds the model of a solution's problem.
    pub fn of(solution_path: &Path, solution: &SolutionFile) -> Result<StickModel, ReportError> {
        let problem = super::problem_of(solution_path, solution)?;
        let file = problem.path().to_path_buf();
        let bad = |reason: String| ReportError::Input { file: file.clone(), reason };
        let robot = problem.robot().map_err(|e| bad(e.to_string()))?;
        let mut legs = Vec::new();
        for group in &problem.gait().groups {
            let leg = group.legs.first().ok_or_else(|| bad(format!("contact group `{}` has no leg", group.name)))?;
            let frame = |part: &str| {
                robot
                    .model
                    .frame_index(&format!("{leg}_{part}"))
                    .ok_or_else(|| bad(format!("the model has no link `{leg}_{part}`")))
            };
            let foot = robot
                .model
                .frame_index(&group.frames[0])
                .ok_or_else(|| bad(format!("the model has no frame `{}`", group.frames[0])))?;
            legs.push((group.name.clone(), [frame("hip")?, frame("thigh")?, frame("calf")?, foot]));
        }
        let coord = |name: &str| robot.map.index_of(name).ok_or_else(|| bad(format!("no coordinate `{name}`")));
        let base = [coord("x")?, coord("z")?, coord("pitch")?];
        if solution.coordinates != robot.map.names() {
            return Err(ReportError::Input {
                file: solution_path.to_path_buf(),
                reason: format!(
                    "its coordinates {:?} are not those of its problem {:?}",
                    solution.coordinates,
                    robot.map.names()
                ),
            });
        }
        Ok(StickModel { robot, legs, base })
    }

    /// The stick figure at reduced coordinates `r`, with the groups in `stance` on the ground.
    pub fn pose(&self, t: f64, domain: &str, r: &[f64], stance: &[String]) -> Pose {
        let q = self.robot.map.position(r);
        let at = |frame: usize| {
            let p = frame_position(&self.robot.model, &q, frame);
            (p[0], p[2])
        };
        let legs: Vec<Leg> = self
            .legs
            .iter()
            .map(|(group, [_, thigh, calf, foot])| Leg {
                group: group.clone(),
                hip: at(*thigh),
                knee: at(*calf),
                foot: at(*foot),
                stance: stance.contains(group),
            })
            .collect();
        let (x, z, pitch) = (r[self.base[0]], r[self.base[1]], r[self.base[2]]);
        // Positive pitch turns the nose down: the body's x axis is (cos, -sin) in (x, z).
        let axis = (pitch.cos(), -pitch.sin());
        let normal = (pitch.sin(), pitch.cos());
        let along: Vec<f64> =
            self.legs.iter().map(|(_, f)| at(f[0])).map(|h| (h.0 - x) * axis.0 + (h.1 - z) * axis.1).collect();
        let front = along.iter().copied().fold(f64::NEG_INFINITY, f64::max) + TRUNK_OVERHANG;
        let rear = along.iter().copied().fold(f64::INFINITY, f64::min) - TRUNK_OVERHANG;
        let corner = |a: f64, n: f64| (x + a * axis.0 + n * normal.0, z + a * axis.1 + n * normal.1);
        let h = TRUNK_THICKNESS / 2.0;
        Pose {
            t,
            domain: domain.to_string(),
            trunk: [corner(rear, -h), corner(front, -h), corner(front, h), corner(rear, h)],
            legs,
        }
    }
}

/// Cubic Hermite interpolation of the coordinates between two points of a domain.
fn hermite(a: &PointSolution, b: &PointSolution, t: f64) -> Vec<f64> {
    let h = b.t - a.t;
    if h <= 0.0 {
        return a.r.clone();
    }
    let s = ((t - a.t) / h).clamp(0.0, 1.0);
    let (s2, s3) = (s * s, s * s * s);
    let (h00, h10, h01, h11) = (2.0 * s3 - 3.0 * s2 + 1.0, s3 - 2.0 * s2 + s, -2.0 * s3 + 3.0 * s2, s3 - s2);
    (0..a.r.len()).map(|i| h00 * a.r[i] + h10 * h * a.rd[i] + h01 * b.r[i] + h11 * h * b.rd[i]).collect()
}

/// The solution's coordinates, domain index and name at time `t` of its stride (0 to the stride
/// time), interpolated between its points.
pub fn coordinates_at(solution: &SolutionFile, t: f64) -> (Vec<f64>, usize) {
    let last = solution.domains.len() - 1;
    let d = solution
        .domains
        .iter()
        .position(|d| {
            let (t0, t1) = (d.points[0].t, d.points.last().expect("domains have points").t);
            t >= t0 && t < t1
        })
        .unwrap_or(if t <= 0.0 { 0 } else { last });
    let points = &solution.domains[d].points;
    let k = points.windows(2).position(|w| t <= w[1].t).unwrap_or(points.len() - 2);
    (hermite(&points[k], &points[k + 1], t), d)
}

/// Stride length of a solution: how far its trunk moves in one stride, m.
pub fn stride_length(solution: &SolutionFile, x: usize) -> f64 {
    let first = &solution.domains[0].points[0];
    let last = solution.domains.last().and_then(|d| d.points.last()).expect("domains have points");
    last.r[x] - first.r[x]
}

/// The robot at `times` (s since the first stride's start, any number of strides): each stride
/// repeats the solved one, moved forward by the stride length.
pub fn poses(model: &StickModel, solution: &SolutionFile, times: &[f64]) -> Vec<Pose> {
    let stride: f64 = solution.domains.iter().map(|d| d.duration).sum();
    let length = stride_length(solution, model.base[0]);
    times
        .iter()
        .map(|&t| {
            let n = (t / stride).floor();
            let (mut r, d) = coordinates_at(solution, t - n * stride);
            r[model.base[0]] += n * length;
            let domain = &solution.domains[d];
            model.pose(t, &domain.name, &r, &domain.stance)
        })
        .collect()
}

/// SVG of one stick figure, in a frame where the world point (x0, 0) maps to (ox, oy) and one
/// metre is `scale` pixels; `colour` is the legs' colour.
pub fn pose_svg(pose: &Pose, x0: f64, origin: (f64, f64), scale: f64, colour: &str) -> String {
    let map = |p: Point2| (origin.0 + (p.0 - x0) * scale, origin.1 - p.1 * scale);
    let mut out = String::new();
    let corners: Vec<String> = pose.trunk.iter().map(|&p| map(p)).map(|(x, y)| format!("{x:.1},{y:.1}")).collect();
    out.push_str(&format!(
        "<polygon class=\"trunk\" points=\"{}\" fill=\"#d9d9d9\" stroke=\"#333\" stroke-width=\"1.5\"/>\n",
        corners.join(" ")
    ));
    for leg in &pose.legs {
        let pts: Vec<String> =
            [leg.hip, leg.knee, leg.foot].iter().map(|&p| map(p)).map(|(x, y)| format!("{x:.1},{y:.1}")).collect();
        out.push_str(&format!(
            "<polyline class=\"leg {}\" points=\"{}\" fill=\"none\" stroke=\"{colour}\" stroke-width=\"3\" stroke-linejoin=\"round\"/>\n",
            leg.group,
            pts.join(" ")
        ));
        let (fx, fy) = map(leg.foot);
        let fill = if leg.stance { colour } else { "white" };
        let class = if leg.stance { "foot stance" } else { "foot swing" };
        out.push_str(&format!(
            "<circle class=\"{class}\" cx=\"{fx:.1}\" cy=\"{fy:.1}\" r=\"4\" fill=\"{fill}\" stroke=\"{colour}\" stroke-width=\"1.5\"/>\n"
        ));
    }
    out
}

/// The speed of Fig. 2, m/s.
pub const FIG2_SPEED: f64 = 3.0;

/// Key frames of a solution: the start and the middle of every domain.
pub fn key_frames(model: &StickModel, solution: &SolutionFile) -> Vec<Pose> {
    let times: Vec<f64> =
        solution.domains.iter().flat_map(|d| [d.points[0].t, d.points[0].t + 0.5 * d.duration]).collect();
    poses(model, solution, &times)
}

/// Fig. 2: key frames of one stride at 3 m/s of every gait as stick figures, one row per gait.
pub fn fig2_keyframes(study: &StudyResults, out: &Path, written: &mut Vec<PathBuf>) -> Result<FigureNote, ReportError> {
    let (cell_w, cell_h, scale) = (260.0, 230.0, 400.0);
    let mut rows = Vec::new();
    let mut missing = Vec::new();
    for gait in PAPER_GAITS {
        let Some(solution) = study.solution(gait, FIG2_SPEED)? else {
            missing.push(format!("{gait} at {FIG2_SPEED:.1} m/s: no converged solution"));
            continue;
        };
        let path = study.library.at(gait, FIG2_SPEED).and_then(|r| r.solution.clone()).expect("loaded from a path");
        let model = StickModel::of(&path, &solution)?;
        rows.push((gait, key_frames(&model, &solution), model.base[0]));
    }
    let columns = rows.iter().map(|r| r.1.len()).max().unwrap_or(1);
    let (width, height) = (40.0 + cell_w * columns as f64, 50.0 + cell_h * rows.len().max(1) as f64);
    let mut svg = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{width:.0}\" height=\"{height:.0}\" viewBox=\"0 0 {width:.0} {height:.0}\" font-family=\"sans-serif\">\n\
         <rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n\
         <text x=\"20\" y=\"28\" font-size=\"18\">Key frames of one stride at {FIG2_SPEED:.1} m/s: the start and middle of each domain (filled feet: stance)</text>\n"
    );
    if rows.is_empty() {
        svg.push_str("<text x=\"20\" y=\"70\" font-size=\"16\">no solution at this speed in the study</text>\n");
    }
    for (i, (gait, frames, _)) in rows.iter().enumerate() {
        let top = 50.0 + cell_h * i as f64;
        let ground = top + cell_h - 40.0;
        let colour = gait_colour_hex(gait);
        svg.push_str(&format!("<g class=\"gait\" id=\"{gait}\">\n"));
        svg.push_str(&format!(
            "<text x=\"8\" y=\"{:.1}\" font-size=\"18\" font-weight=\"bold\" fill=\"{colour}\">{gait}</text>\n",
            top + 24.0
        ));
        svg.push_str(&format!(
            "<line x1=\"30\" y1=\"{ground:.1}\" x2=\"{:.1}\" y2=\"{ground:.1}\" stroke=\"#555\" stroke-width=\"1\"/>\n",
            width - 10.0
        ));
        for (k, pose) in frames.iter().enumerate() {
            let centre = 40.0 + cell_w * (k as f64 + 0.5);
            let x0 = 0.5 * (pose.trunk[0].0 + pose.trunk[1].0);
            svg.push_str(&format!("<g class=\"frame\" data-t=\"{:.4}\">\n", pose.t));
            svg.push_str(&pose_svg(pose, x0, (centre, ground), scale, &colour));
            svg.push_str(&format!(
                "<text x=\"{centre:.1}\" y=\"{:.1}\" font-size=\"13\" text-anchor=\"middle\">{} t = {:.3} s</text>\n</g>\n",
                ground + 22.0,
                pose.domain,
                pose.t
            ));
        }
        svg.push_str("</g>\n");
    }
    svg.push_str("</svg>\n");
    let file = out.join("fig2_keyframes.svg");
    std::fs::write(&file, svg).map_err(|e| ReportError::Output { file: file.clone(), reason: e.to_string() })?;
    written.push(file);
    Ok(FigureNote { files: vec!["fig2_keyframes.svg".into()], missing })
}
