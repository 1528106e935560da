//! The gait library: for each gait and speed, each domain's duration and the Bezier coefficients
//! of all actuated joints of the full robot (the paper's form, what a controller tracks), as
//! `library.json` of a study.
//!
//! A sagittal solution holds polynomials of its reduced joints (a thigh and a calf per leg pair);
//! the library lifts them onto every joint of the model (left legs copy right legs, the hips held
//! at 0 get zero rows), so each domain carries a `joints x (order + 1)` matrix, 12 x 6 for the A1.
//!
//! ```no_run
//! let library = gaitopt::library::GaitLibrary::load(std::path::Path::new("study/library.json")).unwrap();
//! let point = library.nearest("BG", 2.0).unwrap();
//! println!("{} m/s: stride {:.3} s, first domain {} for {:.3} s", point.speed, point.stride_time,
//!     point.domains[0].name, point.domains[0].duration);
//! ```

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::model::{Model, BASE_DOF};
use crate::problem::Problem;
use crate::solution::SolutionFile;
use crate::study::spec::NOMINAL;
use crate::verify::SagittalLift;

/// A gait library.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GaitLibrary {
    /// Free text (the study's description).
    pub description: String,
    /// One entry per gait.
    pub gaits: Vec<GaitEntry>,
}

/// The library of one gait on one design variant.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GaitEntry {
    /// Gait name, e.g. `BG`.
    pub gait: String,
    /// The study's design variant (`nominal` for the unchanged robot, and in files of earlier
    /// versions).
    #[serde(default = "nominal")]
    pub variant: String,
    /// The rows of every Bezier matrix: the model's actuated joints, in URDF order.
    pub joints: Vec<String>,
    /// The connected run of speeds around the study's seed where a solution was found, m/s.
    pub feasible_range: Option<[f64; 2]>,
    /// One point per speed with a solution, by speed.
    pub points: Vec<LibraryPoint>,
}

/// The gait at one speed.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LibraryPoint {
    /// Average speed, m/s.
    pub speed: f64,
    /// Cost of transport.
    pub cost_of_transport: f64,
    /// Stride time, s.
    pub stride_time: f64,
    /// The solution file it came from, relative to the library file.
    pub solution: String,
    /// The domains of the cycle, in order.
    pub domains: Vec<LibraryDomain>,
}

/// One domain of a library point.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LibraryDomain {
    /// Domain name.
    pub name: String,
    /// Contact groups in stance.
    pub stance: Vec<String>,
    /// Duration, s.
    pub duration: f64,
    /// `bezier[j][k]`: coefficient `k` of joint `joints[j]` over the domain's phase 0..1.
    pub bezier: Vec<Vec<f64>>,
}

/// Turns solutions of one problem into library points: the model and contact groups that lift
/// the reduced joints onto every joint.
pub struct Lifter {
    model: Model,
    groups: Vec<crate::gait::ContactGroup>,
}

impl GaitLibrary {
    /// Reads a library file.
    pub fn load(path: &Path) -> Result<GaitLibrary, String> {
        let text = std::fs::read_to_string(path).map_err(|e| format!("{}: cannot read: {e}", path.display()))?;
        let de = &mut serde_json::Deserializer::from_str(&text);
        serde_path_to_error::deserialize(de)
            .map_err(|e| format!("{}: field `{}`: {}", path.display(), e.path(), e.inner()))
    }

    /// Writes it as JSON.
    pub fn save(&self, path: &Path) -> std::io::Result<()> {
        std::fs::write(path, self.to_json())
    }

    /// The library as pretty JSON (the file's content).
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).expect("a library serializes")
    }

    /// The entry of a gait on the unchanged robot (variant `nominal`).
    pub fn gait(&self, name: &str) -> Option<&GaitEntry> {
        self.entry(name, NOMINAL)
    }

    /// The entry of a gait on a design variant of the study.
    pub fn entry(&self, gait: &str, variant: &str) -> Option<&GaitEntry> {
        self.gaits.iter().find(|g| g.gait == gait && g.variant == variant)
    }

    /// The point of a gait on the unchanged robot nearest a speed.
    pub fn nearest(&self, gait: &str, speed: f64) -> Option<&LibraryPoint> {
        self.gait(gait)?.points.iter().min_by(|a, b| (a.speed - speed).abs().total_cmp(&(b.speed - speed).abs()))
    }
}

fn nominal() -> String {
    NOMINAL.to_string()
}

impl Lifter {
    /// The lifter of `problem`'s solutions (loads its model).
    pub fn new(problem: &Problem) -> Result<Lifter, String> {
        let model = problem.contact_model().map_err(|e| e.to_string())?;
        Ok(Lifter { model, groups: problem.gait().groups.clone() })
    }

    /// The rows of the Bezier matrices: the model's actuated joints, in URDF order.
    pub fn joints(&self) -> &[String] {
        self.model.actuated_joint_names()
    }

    /// The library point of a solution (`name`: its file, relative to the library).
    pub fn point(&self, solution: &SolutionFile, name: &str) -> Result<LibraryPoint, String> {
        let lift = SagittalLift::new(&self.model, &solution.coordinates, &solution.joints, &self.groups)
            .map_err(|e| e.to_string())?;
        let coords: Vec<usize> = solution
            .joints
            .iter()
            .map(|j| solution.coordinates.iter().position(|c| c == j).ok_or(format!("joint `{j}` is no coordinate")))
            .collect::<Result<_, _>>()?;
        let joints = self.joints().len();
        let mut domains = Vec::new();
        for d in &solution.domains {
            let order = d.bezier.first().map_or(0, Vec::len);
            let mut bezier = vec![vec![0.0; order]; joints];
            for k in 0..order {
                let mut r = vec![0.0; solution.coordinates.len()];
                for (row, &c) in d.bezier.iter().zip(&coords) {
                    r[c] = row[k];
                }
                for (j, value) in lift.full(&r)[BASE_DOF..].iter().enumerate() {
                    bezier[j][k] = *value;
                }
            }
            domains.push(LibraryDomain {
                name: d.name.clone(),
                stance: d.stance.clone(),
                duration: d.duration,
                bezier,
            });
        }
        Ok(LibraryPoint {
            speed: solution.speed,
            cost_of_transport: solution.summary.cost_of_transport,
            stride_time: solution.summary.stride_time,
            solution: name.into(),
            domains,
        })
    }
}
