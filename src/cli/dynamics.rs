//! `loadshare dynamics`: the terms of the equation of motion for a list of states.
//!
//! Input `{"states":[{"q":[..],"qd":[..],"qdd":[..]}]}` in model joint order (see `inspect`).
//! Output, one JSON document:
//! `{"robot":..,"frame":..,"gravity":[3],"joint_names":[..],"results":[{"tau","mass_matrix",
//! "gravity","nonlinear","frame_position","frame_rotation","jacobian","jdot_qd"}]}` with matrices
//! as nested rows; the Jacobian is 6 × n, world-aligned at the frame origin, linear rows first;
//! `jdot_qd` is the frame origin's classical acceleration at q̈ = 0, world-aligned, linear first.

use std::path::Path;

use loadshare_dynamics::{
    Data, Model, ReferenceFrame, crba, frame_jacobian, frame_jdot_qd, frame_placement, gravity,
    nonlinear, rnea,
};
use nalgebra::{DMatrix, Vector3};
use serde::Deserialize;
use serde_json::{Value, json};

use super::{CliError, emit, read_input, robot};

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
    }
    Ok(())
}

/// Computes the results for every state.
pub fn compute(
    model: &Model,
    frame: usize,
    g: &Vector3<f64>,
    states: &[(Vec<f64>, Vec<f64>, Vec<f64>)],
) -> Result<Vec<Value>, CliError> {
    let mut data = Data::new(model);
    let mut out = Vec::with_capacity(states.len());
    for (q, qd, qdd) in states {
        let tau = rnea(model, &mut data, q, qd, qdd, g, &[])?
            .as_slice()
            .to_vec();
        let mass = rows(crba(model, &mut data, q)?);
        let grav = gravity(model, &mut data, q, g)?.as_slice().to_vec();
        let nle = nonlinear(model, &mut data, q, qd, g)?.as_slice().to_vec();
        let jac = rows(frame_jacobian(
            model,
            &mut data,
            q,
            frame,
            None,
            ReferenceFrame::LocalWorldAligned,
        )?);
        let placement = frame_placement(model, &data, frame)?;
        let drift = frame_jdot_qd(model, &mut data, q, qd, frame)?;
        let r = placement.rotation;
        let p = placement.translation;
        out.push(json!({
            "tau": tau,
            "mass_matrix": mass,
            "gravity": grav,
            "nonlinear": nle,
            "frame_position": [p.x, p.y, p.z],
            "frame_rotation": (0..3).map(|i| [r[(i, 0)], r[(i, 1)], r[(i, 2)]]).collect::<Vec<_>>(),
            "jacobian": jac,
            "jdot_qd": drift.as_slice(),
        }));
    }
    Ok(out)
}

/// Runs `dynamics`.
pub fn run(
    urdf: Option<&Path>,
    frame: Option<&str>,
    states: &Path,
    g: [f64; 3],
    lock: &[String],
) -> Result<(), CliError> {
    let model = robot::load(urdf, lock)?;
    let frame_id = robot::frame(&model, urdf, frame)?;
    let text = read_input(states)?;
    let input: StatesJson = serde_json::from_str(&text).map_err(|source| CliError::Json {
        path: states.to_path_buf(),
        source,
    })?;
    let mut list = Vec::with_capacity(input.states.len());
    for (k, s) in input.states.into_iter().enumerate() {
        check_state(&model, k, &s)?;
        list.push((s.q, s.qd, s.qdd));
    }
    let g = Vector3::from(g);
    let results = compute(&model, frame_id, &g, &list)?;
    let doc = json!({
        "robot": model.name,
        "frame": model.frames[frame_id].name,
        "gravity": [g.x, g.y, g.z],
        "joint_names": model.joint_names().collect::<Vec<_>>(),
        "results": results,
    });
    emit(&doc.to_string())
}
