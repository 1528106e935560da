//! `gaitopt model URDF --state state.json`: loads a model, evaluates its dynamics terms at each
//! state of a JSON file and prints them as JSON. Owns the state-file format; the numbers come
//! from [`gaitopt::model`].

use std::path::{Path, PathBuf};

use anyhow::{bail, Context};
use clap::Args;
use gaitopt::model::{self, Model, UrdfReading};
use serde_json::{json, Value};

/// Arguments of `gaitopt model`.
#[derive(Args)]
pub struct ModelArgs {
    /// The URDF file.
    pub urdf: PathBuf,
    /// JSON file with one state `{"q": [...], "v": [...], "a": [...]}` or a list of them
    /// (each vector of length nq = 6 + number of actuated joints).
    #[arg(long)]
    pub state: PathBuf,
    /// Contact frames (URDF link names), comma-separated.
    #[arg(long, value_delimiter = ',', default_value = "FR_foot,FL_foot,RR_foot,RL_foot")]
    pub contacts: Vec<String>,
    /// How the URDF's numbers are read: `exact`, or `frost` (as the authors' FROST reads it,
    /// as a problem file's `urdf_reading`).
    #[arg(long, value_enum, default_value = "exact")]
    pub urdf_reading: UrdfReading,
}

/// One state of the state file.
struct State {
    q: Vec<f64>,
    v: Vec<f64>,
    a: Vec<f64>,
}

/// Reads field `field` of state `index` as a vector of length `n`.
fn read_vector(
    object: &serde_json::Map<String, Value>,
    field: &str,
    n: usize,
    file: &Path,
    index: usize,
) -> anyhow::Result<Vec<f64>> {
    let at = || format!("{}: state {index}, field `{field}`", file.display());
    let Some(value) = object.get(field) else {
        bail!("{}: missing (expected a list of {n} numbers)", at());
    };
    let Some(list) = value.as_array() else {
        bail!("{}: expected a list of {n} numbers, found {value}", at());
    };
    if list.len() != n {
        bail!(
            "{}: has length {}, expected {n} (6 base coordinates + {} joints)",
            at(),
            list.len(),
            n - model::BASE_DOF
        );
    }
    list.iter()
        .enumerate()
        .map(|(k, x)| x.as_f64().with_context(|| format!("{}: entry {k} is {x}, not a number", at())))
        .collect()
}

/// Reads the state file: one state object or a list of them.
fn read_states(file: &Path, n: usize) -> anyhow::Result<Vec<State>> {
    let text =
        std::fs::read_to_string(file).with_context(|| format!("{}: cannot read the state file", file.display()))?;
    let value: Value = serde_json::from_str(&text).with_context(|| format!("{}: not valid JSON", file.display()))?;
    let items = match value {
        Value::Array(items) => items,
        single @ Value::Object(_) => vec![single],
        other => bail!("{}: expected a state object or a list of them, found {other}", file.display()),
    };
    items
        .iter()
        .enumerate()
        .map(|(index, item)| {
            let Some(object) = item.as_object() else {
                bail!("{}: state {index} is not an object with fields q, v, a", file.display());
            };
            if let Some(unknown) = object.keys().find(|k| !["q", "v", "a"].contains(&k.as_str())) {
                bail!("{}: state {index} has an unknown field `{unknown}` (expected q, v, a)", file.display());
            }
            Ok(State {
                q: read_vector(object, "q", n, file, index)?,
                v: read_vector(object, "v", n, file, index)?,
                a: read_vector(object, "a", n, file, index)?,
            })
        })
        .collect()
}

/// The dynamics terms of one state, as JSON.
fn evaluate(model: &Model, state: &State) -> Value {
    let n = model.nq();
    let zero = vec![0.0; n];
    let mut bias = vec![0.0; n];
    model::inverse_dynamics(model, &state.q, &state.v, &zero, &mut bias);
    let mut id = vec![0.0; n];
    model::inverse_dynamics(model, &state.q, &state.v, &state.a, &mut id);
    let m = model::mass_matrix(model, &state.q);
    let rows: Vec<Vec<f64>> = m.row_iter().map(|r| r.iter().copied().collect()).collect();
    let contacts: Vec<Value> = model
        .contact_names()
        .iter()
        .enumerate()
        .map(|(c, name)| {
            let jac = model::contact_jacobian(model, &state.q, c);
            let jac_rows: Vec<&[f64]> = jac.chunks(n).collect();
            json!({
                "name": name,
                "position": model::contact_position(model, &state.q, c),
                "jacobian": jac_rows,
            })
        })
        .collect();
    json!({
        "q": state.q,
        "v": state.v,
        "a": state.a,
        "M": rows,
        "h": bias,
        "inverse_dynamics": id,
        "contacts": contacts,
        "center_of_mass": model::center_of_mass(model, &state.q),
        "angular_momentum": model::angular_momentum_about_com(model, &state.q, &state.v),
    })
}

/// Runs the subcommand.
pub fn run(args: &ModelArgs) -> anyhow::Result<()> {
    let contacts: Vec<&str> = args.contacts.iter().map(String::as_str).collect();
    let model = Model::from_urdf_file_with_changes(&args.urdf, &contacts, &[], args.urdf_reading)?;
    let states = read_states(&args.state, model.nq())?;
    let mut coordinates: Vec<String> = ["x", "y", "z", "yaw", "pitch", "roll"].iter().map(|s| s.to_string()).collect();
    coordinates.extend(model.actuated_joint_names().iter().cloned());
    let output = json!({
        "urdf": args.urdf.display().to_string(),
        "nq": model.nq(),
        "total_mass": model.total_mass(),
        "gravity": model.gravity(),
        "coordinates": coordinates,
        "states": states.iter().map(|s| evaluate(&model, s)).collect::<Vec<_>>(),
    });
    println!("{}", serde_json::to_string_pretty(&output)?);
    Ok(())
}
