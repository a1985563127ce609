//! `loadshare dynamics`: the terms of the equation of motion for a list of states.
//!
//! Input `{"states":[{"q":[..],"qd":[..],"qdd":[..]}]}` in model joint order (see `inspect`).
//! Output, one JSON document:
//! `{"robot":..,"frame":..,"gravity":[3],"joint_names":[..],"results":[{"tau","mass_matrix",
//! "gravity","nonlinear","frame_position","frame_rotation","jacobian","jdot_qd"}]}` with matrices
//! as nested rows; the Jacobian is 6 × n, world-aligned at the frame origin, linear rows first;
//! `jdot_qd` is the frame origin's classical acceleration at q̈ = 0, world-aligned, linear first.
//!
//! Limits (README, "Limits and hostile input"): at most `--max-dof` degrees of freedom, state
//! and gravity components within ±[`guard::MAX_STATE`], and at most
//! [`guard::MAX_DYNAMICS_NUMBERS`] printed numbers; every printed number is finite (the
//! document is built one state at a time, each result checked before it is appended).

use std::path::{Path, PathBuf};

use loadshare_dynamics::{
    Data, FrameId, Model, ReferenceFrame, crba, frame_jacobian, frame_jdot_qd, frame_placement,
    gravity, nonlinear, rnea,
};
use nalgebra::{DMatrix, Vector3};
use serde::Deserialize;
use serde_json::{Value, json};

use super::{CliError, emit, guard, read_input, robot};

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct StatesJson {
    states: Vec<StateJson>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct StateJson {
    q: Vec<f64>,
    qd: Vec<f64>,
    qdd: Vec<f64>,
}

fn rows(m: &DMatrix<f64>) -> Vec<Vec<f64>> {
    (0..m.nrows())
        .map(|r| (0..m.ncols()).map(|c| m[(r, c)]).collect())
        .collect()
}

fn check_state(model: &Model, k: usize, s: &StateJson) -> Result<(), CliError> {
    let n = model.nv();
    for (name, v) in [("q", &s.q), ("qd", &s.qd), ("qdd", &s.qdd)] {
        if v.len() != n {
            return Err(CliError::Input(format!(
                "state {k}: `{name}` has {} entries, robot {:?} has {n} joints ({})",
                v.len(),
                model.name,
                model.joint_names().collect::<Vec<_>>().join(", ")
            )));
        }
        if let Some(j) = v.iter().position(|x| !x.is_finite()) {
            return Err(CliError::Input(format!(
                "state {k}: `{name}[{j}]` (joint {:?}) is not a finite number",
                model.joints[j].name
            )));
        }
        for (j, &x) in v.iter().enumerate() {
            guard::check_range(
                || {
                    format!(
                        "state {k}: `{name}[{j}]` (joint {:?})",
                        model.joints[j].name
                    )
                },
                x,
                0.0,
                guard::MAX_STATE,
                "",
            )?;
        }
    }
    Ok(())
}

/// Numbers printed per state for `n` degrees of freedom: τ, G, H + G (n each), D (n²),
/// position (3), rotation (9), Jacobian (6n), J̇q̇ (6).
fn numbers_per_state(n: usize) -> usize {
    n.saturating_mul(n).saturating_add(9 * n + 18)
}

/// The results for one state (`results[k]` of the document).
fn state_json(
    model: &Model,
    data: &mut Data,
    frame: FrameId,
    g: &Vector3<f64>,
    (q, qd, qdd): (&[f64], &[f64], &[f64]),
) -> Result<Value, CliError> {
    let tau = rnea(model, data, q, qd, qdd, g, &[])?.as_slice().to_vec();
    let mass = rows(crba(model, data, q)?);
    let grav = gravity(model, data, q, g)?.as_slice().to_vec();
    let nle = nonlinear(model, data, q, qd, g)?.as_slice().to_vec();
    let jac = rows(frame_jacobian(
        model,
        data,
        q,
        frame,
        None,
        ReferenceFrame::LocalWorldAligned,
    )?);
    let placement = frame_placement(model, data, frame)?;
    let drift = frame_jdot_qd(model, data, q, qd, frame)?;
    let r = placement.rotation;
    let p = placement.translation;
    Ok(json!({
        "tau": tau,
        "mass_matrix": mass,
        "gravity": grav,
        "nonlinear": nle,
        "frame_position": [p.x, p.y, p.z],
        "frame_rotation": (0..3).map(|i| [r[(i, 0)], r[(i, 1)], r[(i, 2)]]).collect::<Vec<_>>(),
        "jacobian": jac,
        "jdot_qd": drift.as_slice(),
    }))
}

/// Runs `dynamics`.
pub fn run(
    urdf: Option<&Path>,
    package_dirs: &[PathBuf],
    frame: Option<&str>,
    states: &Path,
    g: [f64; 3],
    lock: &[String],
    max_dof: usize,
) -> Result<(), CliError> {
    let model = robot::load(urdf, package_dirs, lock)?;
    guard::check_limit(
        || format!("robot {:?}: degrees of freedom", model.name),
        model.nv(),
        max_dof,
        " (--max-dof)",
    )?;
    let frame_id = robot::frame(&model, urdf, frame)?;
    let text = read_input(states)?;
    let input: StatesJson = serde_json::from_str(&text).map_err(|source| CliError::Json {
        path: states.to_path_buf(),
        source,
    })?;
    for (k, s) in input.states.iter().enumerate() {
        check_state(&model, k, s)?;
    }
    guard::check_limit(
        || {
            format!(
                "{}: numbers to print ({} states × (n² + 9n + 18), n = {})",
                states.display(),
                input.states.len(),
                model.nv()
            )
        },
        input
            .states
            .len()
            .saturating_mul(numbers_per_state(model.nv())),
        guard::MAX_DYNAMICS_NUMBERS,
        " (split the states file)",
    )?;
    let g = Vector3::from(g);
    // The document, `{"robot","frame","gravity","joint_names","results"}`, is written one
    // state at a time so that only its text is held in memory.
    let header = [
        ("robot", json!(model.name)),
        ("frame", json!(model.frames[frame_id].name)),
        ("gravity", json!([g.x, g.y, g.z])),
        (
            "joint_names",
            json!(model.joint_names().collect::<Vec<_>>()),
        ),
    ];
    let mut doc = String::from("{");
    for (key, value) in &header {
        guard::check_output(value, key, &[])?;
        doc.push_str(&format!("{}:{value},", Value::from(*key)));
    }
    doc.push_str("\"results\":[");
    let mut data = Data::new(&model);
    for (k, s) in input.states.iter().enumerate() {
        let r = state_json(&model, &mut data, frame_id, &g, (&s.q, &s.qd, &s.qdd))?;
        guard::check_output(&r, &format!("results[{k}]"), &[])?;
        if k > 0 {
            doc.push(',');
        }
        doc.push_str(&r.to_string());
    }
    doc.push_str("]}");
    emit(&doc)
}
