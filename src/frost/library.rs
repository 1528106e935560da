//! The authors' gait libraries (FROST, MAT 5): per speed the cost FROST reported, the speed, the
//! NLP's whole variable vector `sol` and, in the nominal libraries, FROST's own parse of it
//! (`gait`); and FROST's variable layout, which unpacks `sol` into phases.
//!
//! The layout (FROST's `HybridTrajectoryOptimization` with its defaults, confirmed on the nominal
//! libraries, where `sol` and `gait` are both present): the phases follow each other, a
//! continuous phase and then the jump out of it. A continuous phase of `n` nodes (Hermite-Simpson,
//! `2 N + 1` for `N` intervals, knots and midpoints alternating) holds, node after node,
//! `[T (2: t0, tf), x (18), dx (18), ddx (18), u (12), f (3 per stance foot), p (3 per stance
//! foot), atime (72), ptime (2)]`: the time and the parameters are repeated at every node. A jump
//! holds `[x (18), dx (18), xn (18), dxn (18), impulse (3 per foot in stance after it)]`, at a
//! lift-off too. Feet are ordered FR, FL, RR, RL.
//!
//! FROST's coordinates are `[x, y, z, yaw (BaseRotZ), pitch (BaseRotY), roll (BaseRotX)]` (the
//! rotations chained z, then y, then x) and the 12 joints in the URDF's order FR, FL, RR, RL
//! (hip, thigh, calf); forces act on the robot in the world frame.

use std::path::{Path, PathBuf};

use super::mat5::{Mat5Error, MatFile, NumericArray, StructArray, Value};

/// FROST's coordinates per node.
pub const COORDINATES: usize = 18;
/// FROST's torques per node (one per motor).
pub const MOTORS: usize = 12;
/// Bezier coefficients per continuous phase (12 joints of degree 5).
const BEZIER_COEFFICIENTS: usize = 72;
/// The feet, in FROST's order.
pub const FEET: [&str; 4] = ["FR", "FL", "RR", "RL"];
/// The joints of FROST's coordinates 7 to 18, by URDF name.
pub const JOINTS: [&str; MOTORS] = [
    "FR_hip_joint",
    "FR_thigh_joint",
    "FR_calf_joint",
    "FL_hip_joint",
    "FL_thigh_joint",
    "FL_calf_joint",
    "RR_hip_joint",
    "RR_thigh_joint",
    "RR_calf_joint",
    "RL_hip_joint",
    "RL_thigh_joint",
    "RL_calf_joint",
];

/// A library that could not be used.
#[derive(Debug, thiserror::Error)]
pub enum LibraryError {
    /// The MAT file itself could not be read.
    #[error(transparent)]
    Mat5(#[from] Mat5Error),
    /// A field is missing or of the wrong kind or size.
    #[error("{file}: field `{field}`: {reason}")]
    Field {
        /// The file.
        file: PathBuf,
        /// Path of the field, e.g. `BE.V{3}.sol`.
        field: String,
        /// What is wrong.
        reason: String,
    },
    /// The gait name is not one of the authors' gaits.
    #[error("unknown gait `{0}`: the authors' gaits are PF, BE, BG, B2 and B0")]
    UnknownGait(String),
}

/// One continuous phase of a FROST gait.
#[derive(Clone, Debug)]
pub struct PhaseSpec {
    /// Our name of the domain, e.g. `F`.
    pub name: &'static str,
    /// The feet in stance (indices into [`FEET`]).
    pub stance: Vec<usize>,
    /// Collocation intervals.
    pub intervals: usize,
}

impl PhaseSpec {
    /// Nodes of the phase (`2 N + 1`).
    pub fn nodes(&self) -> usize {
        2 * self.intervals + 1
    }

    /// Variables of one node.
    fn node_len(&self) -> usize {
        2 + 3 * COORDINATES + MOTORS + 6 * self.stance.len() + BEZIER_COEFFICIENTS + 2
    }
}

/// A FROST variable vector whose length does not fit its gait's grid.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("has {got} entries; gait {gait} ({phases}, with their jumps) has {expected}")]
pub struct SolLengthError {
    /// Entries of the vector.
    pub got: usize,
    /// The gait.
    pub gait: String,
    /// Its phases and their node counts.
    pub phases: String,
    /// Entries the gait's grid needs.
    pub expected: usize,
}

/// One of the authors' gaits as their set-up code poses it.
#[derive(Clone, Debug)]
pub struct FrostGait {
    /// Name: PF, BE, BG, B2 or B0.
    pub name: String,
    /// The continuous phases in FROST's order; each is followed by a jump into the next.
    pub phases: Vec<PhaseSpec>,
    /// The FROST phase that is our first domain (our cycles start with front stance).
    pub first: usize,
}

impl FrostGait {
    /// The gait called `name` (PF, BE, BG, B2, B0), with the authors' grid: 10 intervals per
    /// single stance and per PF stance, 5 per all-leg stance of a bounding gait and per flight.
    pub fn named(name: &str) -> Result<FrostGait, LibraryError> {
        let phase = |name: &'static str, stance: &[usize], intervals: usize| PhaseSpec {
            name,
            stance: stance.to_vec(),
            intervals,
        };
        let (front, rear, all, none) = (&[0, 1][..], &[2, 3][..], &[0, 1, 2, 3][..], &[][..]);
        let (phases, first) = match name {
            "PF" => (vec![phase("A", all, 10), phase("T", none, 5)], 0),
            "BE" => (vec![phase("F", front, 10), phase("A", all, 5), phase("R", rear, 10), phase("T", none, 5)], 0),
            // FROST starts BG with the rear stance: R, A, F, T; ours F, T, R, A.
            "BG" => (vec![phase("R", rear, 10), phase("A", all, 5), phase("F", front, 10), phase("T", none, 5)], 2),
            "B2" => (vec![phase("F", front, 10), phase("T1", none, 5), phase("R", rear, 10), phase("T2", none, 5)], 0),
            "B0" => (vec![phase("F", front, 10), phase("A1", all, 5), phase("R", rear, 10), phase("A2", all, 5)], 0),
            other => return Err(LibraryError::UnknownGait(other.to_string())),
        };
        Ok(FrostGait { name: name.to_string(), phases, first })
    }

    /// The phase a cycle of domains called `names` starts with: the `first` whose rotation of
    /// the phases has these names, in this order (`None` when none has).
    pub fn cycle_start(&self, names: &[&str]) -> Option<usize> {
        let n = self.phases.len();
        (names.len() == n).then_some(())?;
        (0..n).find(|&first| (0..n).all(|d| self.phases[(first + d) % n].name == names[d]))
    }

    /// The feet in stance after the jump that ends phase `i`.
    pub fn stance_after(&self, i: usize) -> &[usize] {
        &self.phases[(i + 1) % self.phases.len()].stance
    }

    /// Length of `sol` in this layout.
    pub fn sol_len(&self) -> usize {
        (0..self.phases.len())
            .map(|i| {
                self.phases[i].nodes() * self.phases[i].node_len() + 4 * COORDINATES + 3 * self.stance_after(i).len()
            })
            .sum()
    }

    /// Unpacks FROST's variable vector into phases and jumps; `Err` says why it does not fit.
    pub fn unpack(&self, sol: &[f64]) -> Result<Stride, SolLengthError> {
        if sol.len() != self.sol_len() {
            let sizes: Vec<String> = self.phases.iter().map(|p| format!("{} {} nodes", p.name, p.nodes())).collect();
            return Err(SolLengthError {
                got: sol.len(),
                gait: self.name.to_string(),
                phases: sizes.join(", "),
                expected: self.sol_len(),
            });
        }
        let mut next = 0;
        let mut take = |n: usize| {
            let run = sol[next..next + n].to_vec();
            next += n;
            run
        };
        let triple = |v: Vec<f64>| [v[0], v[1], v[2]];
        let mut phases = Vec::new();
        let mut jumps = Vec::new();
        for i in 0..self.phases.len() {
            let spec = &self.phases[i];
            let feet = spec.stance.len();
            let mut phase = ContinuousPhase {
                time: [0.0; 2],
                x: Vec::new(),
                dx: Vec::new(),
                ddx: Vec::new(),
                u: Vec::new(),
                forces: vec![Vec::new(); feet],
                foot_positions: Vec::new(),
                atime: Vec::new(),
                ptime: [0.0; 2],
                node_parameters: Vec::new(),
            };
            for node in 0..spec.nodes() {
                let time = take(2);
                phase.x.push(take(COORDINATES));
                phase.dx.push(take(COORDINATES));
                phase.ddx.push(take(COORDINATES));
                phase.u.push(take(MOTORS));
                for force in phase.forces.iter_mut() {
                    force.push(triple(take(3)));
                }
                let positions: Vec<[f64; 3]> = (0..feet).map(|_| triple(take(3))).collect();
                let atime = take(BEZIER_COEFFICIENTS);
                let ptime = take(2);
                // The parameters are repeated at every node; the first node's are the phase's.
                if node == 0 {
                    phase.time = [time[0], time[1]];
                    phase.foot_positions = positions;
                    phase.atime = atime.clone();
                    phase.ptime = [ptime[0], ptime[1]];
                }
                phase.node_parameters.push(NodeParameters {
                    time: [time[0], time[1]],
                    atime,
                    ptime: [ptime[0], ptime[1]],
                });
            }
            phases.push(phase);
            jumps.push(Jump {
                x: take(COORDINATES),
                dx: take(COORDINATES),
                xn: take(COORDINATES),
                dxn: take(COORDINATES),
                impulses: (0..self.stance_after(i).len()).map(|_| triple(take(3))).collect(),
            });
        }
        Ok(Stride { phases, jumps })
    }
}

/// One continuous phase of a solution, in FROST's coordinates.
#[derive(Clone, Debug, PartialEq)]
pub struct ContinuousPhase {
    /// FROST's time variable `[t0, tf]` (the phase lasts `tf - t0`).
    pub time: [f64; 2],
    /// Coordinates per node.
    pub x: Vec<Vec<f64>>,
    /// Velocities per node.
    pub dx: Vec<Vec<f64>>,
    /// Accelerations per node.
    pub ddx: Vec<Vec<f64>>,
    /// Motor torques per node.
    pub u: Vec<Vec<f64>>,
    /// `forces[i][node]`: force on stance foot `i` (the phase's stance order), N, world frame.
    pub forces: Vec<Vec<[f64; 3]>>,
    /// Where each stance foot is held, m.
    pub foot_positions: Vec<[f64; 3]>,
    /// Bezier coefficients of the virtual constraints (FROST's time-based outputs).
    pub atime: Vec<f64>,
    /// FROST's phase-variable parameters.
    pub ptime: [f64; 2],
    /// Every node's own copy of the time and the parameters (unpacked from `sol`; empty in
    /// FROST's own parse, which keeps the first).
    pub node_parameters: Vec<NodeParameters>,
}

/// One node's copy of a phase's time and parameters (FROST's `DistributeTimeVariable` and
/// `DistributeParameters`).
#[derive(Clone, Debug, PartialEq)]
pub struct NodeParameters {
    /// `[t0, tf]`.
    pub time: [f64; 2],
    /// Bezier coefficients.
    pub atime: Vec<f64>,
    /// Phase-variable parameters `[p0, p1]` (the phase is `(t - p1) / (p0 - p1)`).
    pub ptime: [f64; 2],
}

impl NodeParameters {
    /// The phase's duration by this copy, `tf - t0`, s.
    pub fn duration(&self) -> f64 {
        self.time[1] - self.time[0]
    }

    /// The polynomials' period by this copy, `p0 - p1`, s.
    pub fn period(&self) -> f64 {
        self.ptime[0] - self.ptime[1]
    }
}

impl ContinuousPhase {
    /// How long the phase lasts, s.
    pub fn duration(&self) -> f64 {
        self.time[1] - self.time[0]
    }
}

/// The jump (impact map) at the end of a continuous phase.
#[derive(Clone, Debug, PartialEq)]
pub struct Jump {
    /// Coordinates before.
    pub x: Vec<f64>,
    /// Velocities before.
    pub dx: Vec<f64>,
    /// Coordinates after.
    pub xn: Vec<f64>,
    /// Velocities after.
    pub dxn: Vec<f64>,
    /// Impulse on each foot in stance after the jump, N s.
    pub impulses: Vec<[f64; 3]>,
}

/// One solution: `jumps[i]` ends `phases[i]` (FROST's order).
#[derive(Clone, Debug, PartialEq)]
pub struct Stride {
    /// The continuous phases.
    pub phases: Vec<ContinuousPhase>,
    /// The jumps.
    pub jumps: Vec<Jump>,
}

/// One speed of a library.
#[derive(Clone, Debug)]
pub struct LibraryEntry {
    /// Where it is, e.g. `BE.V{3}`.
    pub field: String,
    /// The average speed, m/s.
    pub velocity: f64,
    /// FROST's objective value.
    pub cost_value: f64,
    /// The unpacked solution.
    pub stride: Stride,
    /// FROST's own parse of `sol` (`gait`), in the nominal libraries.
    pub recorded: Option<Stride>,
}

/// One of the authors' gait libraries: a FROST (MATLAB) `.mat` file of one gait's solutions
/// over speed (not the controller's [`crate::library::GaitLibrary`]).
#[derive(Clone, Debug)]
pub struct FrostLibrary {
    /// The MAT file.
    pub file: PathBuf,
    /// The gait.
    pub gait: FrostGait,
    /// Every speed, in the file's order.
    pub entries: Vec<LibraryEntry>,
}

impl FrostLibrary {
    /// Reads a library of gait `gait` (PF, BE, BG, B2, B0): one variable holding a struct with a
    /// field `V`, a cell array of structs with `Velocity`, `CostValue`, `sol` and optionally `gait`.
    pub fn read(path: &Path, gait: &str) -> Result<FrostLibrary, LibraryError> {
        let gait = FrostGait::named(gait)?;
        Self::from_mat(&MatFile::read(path)?, gait)
    }

    /// The library of gait `gait` held by a MAT file already read (see [`FrostLibrary::read`]).
    pub fn from_mat(mat: &MatFile, gait: FrostGait) -> Result<FrostLibrary, LibraryError> {
        let path = mat.path.as_path();
        let field = |field: String, reason: String| LibraryError::Field { file: path.to_path_buf(), field, reason };
        let (name, top) = match &mat.variables[..] {
            [(name, value)] => (name.clone(), value),
            vars => {
                let names: Vec<&str> = vars.iter().map(|(n, _)| n.as_str()).collect();
                return Err(field("(top level)".into(), format!("expected one variable, found {names:?}")));
            }
        };
        let top = Fields::of(top, &name).map_err(|(f, r)| field(f, r))?;
        let v_path = format!("{name}.V");
        let cells: Vec<(String, &StructArray)> = match top.get("V").map_err(|(f, r)| field(f, r))? {
            Value::Cell { elements, .. } => elements
                .iter()
                .enumerate()
                .map(|(k, e)| {
                    let at = format!("{v_path}{{{}}}", k + 1);
                    match e {
                        Value::Struct(s) if s.elements.len() == 1 => Ok((at, s)),
                        other => Err(field(at, format!("is a {}, expected a 1x1 struct", other.kind()))),
                    }
                })
                .collect::<Result<_, _>>()?,
            other => {
                return Err(field(v_path, format!("is a {}, expected a cell array of structs", other.kind())));
            }
        };
        if cells.is_empty() {
            return Err(field(v_path, "holds no speeds".into()));
        }
        let mut entries = Vec::new();
        for (at, s) in cells {
            let entry = Fields { s, element: 0, path: at.clone() };
            let scalar = |name: &str| -> Result<f64, LibraryError> {
                let a = entry.numeric(name).map_err(|(f, r)| field(f, r))?;
                match a.data[..] {
                    [v] if v.is_finite() => Ok(v),
                    _ => Err(field(format!("{at}.{name}"), format!("expected one finite number, got {:?}", a.data))),
                }
            };
            let velocity = scalar("Velocity")?;
            let cost_value = scalar("CostValue")?;
            let sol = entry.numeric("sol").map_err(|(f, r)| field(f, r))?;
            if let Some(bad) = sol.data.iter().position(|v| !v.is_finite()) {
                return Err(field(format!("{at}.sol"), format!("entry {} is {}", bad + 1, sol.data[bad])));
            }
            let stride = gait.unpack(&sol.data).map_err(|r| field(format!("{at}.sol"), r.to_string()))?;
            let recorded = match entry.s.get(0, "gait") {
                Some(value) => {
                    Some(recorded_stride(&gait, value, &format!("{at}.gait")).map_err(|(f, r)| field(f, r))?)
                }
                None => None,
            };
            entries.push(LibraryEntry { field: at, velocity, cost_value, stride, recorded });
        }
        Ok(FrostLibrary { file: path.to_path_buf(), gait, entries })
    }
}

type Located<T> = Result<T, (String, String)>;

/// Named access to one element of a struct array, with its path for messages.
struct Fields<'a> {
    s: &'a StructArray,
    element: usize,
    path: String,
}

impl<'a> Fields<'a> {
    /// A 1x1 struct.
    fn of(value: &'a Value, path: &str) -> Located<Fields<'a>> {
        match value {
            Value::Struct(s) if s.elements.len() == 1 => Ok(Fields { s, element: 0, path: path.to_string() }),
            other => Err((path.to_string(), format!("is a {}, expected a 1x1 struct", other.kind()))),
        }
    }

    fn at(&self, name: &str) -> String {
        format!("{}.{name}", self.path)
    }

    fn get(&self, name: &str) -> Located<&'a Value> {
        self.s
            .get(self.element, name)
            .ok_or_else(|| (self.at(name), format!("missing (the struct has fields {:?})", self.s.fields)))
    }

    fn numeric(&self, name: &str) -> Located<&'a NumericArray> {
        match self.get(name)? {
            Value::Numeric(a) => Ok(a),
            other => Err((self.at(name), format!("is a {}, expected a numeric array", other.kind()))),
        }
    }

    fn sub(&self, name: &str) -> Located<Fields<'a>> {
        Fields::of(self.get(name)?, &self.at(name))
    }

    /// A `rows x cols` matrix as its columns.
    fn columns(&self, name: &str, rows: usize, cols: usize) -> Located<Vec<Vec<f64>>> {
        let a = self.numeric(name)?;
        if a.data.len() != rows * cols || a.dims.first() != Some(&rows) {
            return Err((self.at(name), format!("is {:?}, expected {rows}x{cols}", a.dims)));
        }
        Ok(a.data.chunks(rows).map(|c| c.to_vec()).collect())
    }

    fn vector(&self, name: &str, len: usize) -> Located<Vec<f64>> {
        let a = self.numeric(name)?;
        if a.data.len() != len {
            return Err((self.at(name), format!("has {} entries, expected {len}", a.data.len())));
        }
        Ok(a.data.clone())
    }
}

fn triple(v: &[f64]) -> [f64; 3] {
    [v[0], v[1], v[2]]
}

/// FROST's `gait` (a struct array, one element per phase and jump) as a [`Stride`].
fn recorded_stride(gait: &FrostGait, value: &Value, path: &str) -> Located<Stride> {
    let s = match value {
        Value::Struct(s) if s.elements.len() == 2 * gait.phases.len() => s,
        other => {
            let want = 2 * gait.phases.len();
            return Err((path.to_string(), format!("is a {}, expected a struct array of {want} phases", other.kind())));
        }
    };
    let element = |e: usize| Fields { s, element: e, path: format!("{path}({})", e + 1) };
    let mut phases = Vec::new();
    let mut jumps = Vec::new();
    for (i, spec) in gait.phases.iter().enumerate() {
        let phase = element(2 * i);
        let n = spec.nodes();
        let tspan = phase.vector("tspan", n)?;
        let (states, inputs, params) = (phase.sub("states")?, phase.sub("inputs")?, phase.sub("params")?);
        let foot = |prefix: &str, f: usize| format!("{prefix}{}foot", FEET[f]);
        let forces = spec
            .stance
            .iter()
            .map(|&f| Ok(inputs.columns(&foot("f", f), 3, n)?.iter().map(|c| triple(c)).collect()))
            .collect::<Located<_>>()?;
        let foot_positions =
            spec.stance.iter().map(|&f| Ok(triple(&params.vector(&foot("p", f), 3)?))).collect::<Located<_>>()?;
        let ptime = params.vector("ptime", 2)?;
        phases.push(ContinuousPhase {
            time: [0.0, tspan[n - 1] - tspan[0]],
            x: states.columns("x", COORDINATES, n)?,
            dx: states.columns("dx", COORDINATES, n)?,
            ddx: states.columns("ddx", COORDINATES, n)?,
            u: inputs.columns("u", MOTORS, n)?,
            forces,
            foot_positions,
            atime: params.vector("atime", BEZIER_COEFFICIENTS)?,
            ptime: [ptime[0], ptime[1]],
            node_parameters: Vec::new(),
        });
        let jump = element(2 * i + 1);
        let states = jump.sub("states")?;
        let after = gait.stance_after(i);
        let impulses = if after.is_empty() {
            Vec::new()
        } else {
            let inputs = jump.sub("inputs")?;
            after.iter().map(|&f| Ok(triple(&inputs.vector(&foot("f", f), 3)?))).collect::<Located<_>>()?
        };
        jumps.push(Jump {
            x: states.vector("x", COORDINATES)?,
            dx: states.vector("dx", COORDINATES)?,
            xn: states.vector("xn", COORDINATES)?,
            dxn: states.vector("dxn", COORDINATES)?,
            impulses,
        });
    }
    Ok(Stride { phases, jumps })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_layouts_have_the_lengths_of_the_authors_libraries() {
        // Lengths of `sol` in every library of the authors' data.
        for (gait, len) in [("PF", 5204), ("BE", 10168), ("BG", 10168), ("B2", 9892), ("B0", 10444)] {
            assert_eq!(FrostGait::named(gait).unwrap().sol_len(), len, "{gait}");
        }
        assert!(matches!(FrostGait::named("BX"), Err(LibraryError::UnknownGait(_))));
    }

    fn number(v: f64) -> Value {
        Value::Numeric(NumericArray { dims: vec![1, 1], data: vec![v], logical: false })
    }

    fn one_speed(fields: Vec<(&str, Value)>) -> MatFile {
        let entry = StructArray {
            dims: vec![1, 1],
            fields: fields.iter().map(|(n, _)| n.to_string()).collect(),
            elements: vec![fields.into_iter().map(|(_, v)| v).collect()],
        };
        let v = Value::Cell { dims: vec![1, 1], elements: vec![Value::Struct(entry)] };
        let top = StructArray { dims: vec![1, 1], fields: vec!["V".into()], elements: vec![vec![v]] };
        MatFile { path: "lib.mat".into(), variables: vec![("PF".into(), Value::Struct(top))] }
    }

    #[test]
    fn a_speed_without_its_fields_or_with_a_short_sol_is_named() {
        let pf = || FrostGait::named("PF").unwrap();
        let mat = one_speed(vec![("Velocity", number(0.5)), ("sol", number(1.0))]);
        let err = FrostLibrary::from_mat(&mat, pf()).unwrap_err().to_string();
        assert!(err.starts_with("lib.mat: field `PF.V{1}.CostValue`: missing"), "{err}");
        let mat = one_speed(vec![("Velocity", number(0.5)), ("CostValue", number(0.4)), ("sol", number(1.0))]);
        let err = FrostLibrary::from_mat(&mat, pf()).unwrap_err().to_string();
        assert!(err.starts_with("lib.mat: field `PF.V{1}.sol`: has 1 entries; gait PF"), "{err}");
        let text = Value::Char { dims: vec![1, 2], text: "hi".into() };
        let mat = one_speed(vec![("Velocity", text), ("CostValue", number(0.4)), ("sol", number(1.0))]);
        let err = FrostLibrary::from_mat(&mat, pf()).unwrap_err().to_string();
        assert!(err.contains("`PF.V{1}.Velocity`: is a 1x2 char array, expected a numeric array"), "{err}");
    }

    #[test]
    fn unpacking_places_every_variable_where_the_layout_says() {
        let gait = FrostGait::named("PF").unwrap();
        let sol: Vec<f64> = (0..gait.sol_len()).map(|i| i as f64).collect();
        let stride = gait.unpack(&sol).unwrap();
        // Stance node: T 2, x, dx, ddx 54, u 12, f 12, p 12, atime 72, ptime 2 = 166.
        assert_eq!(stride.phases[0].time, [0.0, 1.0]);
        assert_eq!(stride.phases[0].x[1][0], 168.0);
        assert_eq!(stride.phases[0].forces[1][0], [71.0, 72.0, 73.0]);
        assert_eq!(stride.phases[0].foot_positions[3], [89.0, 90.0, 91.0]);
        assert_eq!(stride.jumps[0].x[0], 21.0 * 166.0);
        assert_eq!(stride.jumps[1].impulses[3], [5201.0, 5202.0, 5203.0]);
        assert!(gait.unpack(&sol[1..]).unwrap_err().to_string().contains("has 5203 entries; gait PF"));
    }
}
