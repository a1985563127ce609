//! `loadshare solve FILE`: a load-distribution problem in JSON, solved by the chosen method.
//!
//! Input schema (all vectors world frame, SI units; `null` for an infinite torque bound):
//! ```json
//! {"gravity":[0,0,-9.81],
//!  "object":{"mass":m,"inertia":[[3]x3],"acceleration":[3],"angular_velocity":[3],
//!            "angular_acceleration":[3]},
//!  "robots":[{"jacobian":[[n]x6],"offset":[3],"u":[n],"tau_min":[n],"tau_max":[n],
//!             "weights":[n]}],
//!  "contact_stiffness":[[6]..]}
//! ```
//! `jacobian` is robot i's grip Jacobian, 6 rows of n (world-aligned at the grip point, linear
//! rows first); `offset` is the grip point minus the object reference point (its centre of mass);
//! `u` = D q̈ + H + G (Choi–Lee eq. 5). `contact_stiffness` (optional) gives per robot the diagonal
//! of its grip stiffness K_i (N/m ×3, N·m/rad ×3), for the stiffness-weighted internal force.
//!
//! Output: `{"status":"optimal"|"infeasible","method":..,"alpha":[l],"tau":[[n]..],"cost":Φ,
//! "wrench":[6],"reference_wrenches":[[6]..],"grip_wrenches":[[6]..],"internal":{..},
//! "diagnostics":{..}}`. On an infeasible problem `alpha`, `tau`, `cost`, … are `null`,
//! `diagnostics.infeasibility` says which bound of which joint of which robot, and the exit
//! status is 1 (the document is still printed). `diagnostics.cost_ratio_zero_internal_over_full`
//! (`clarabel-full`) is 1 when both costs are 0 (the restriction costs nothing), `null` when a
//! cost is missing or only the full cost is 0.
//!
//! Limits (README, "Limits and hostile input"): at most [`guard::MAX_ROBOTS`] robots of at most
//! [`guard::MAX_ROBOT_JOINTS`] joints; the magnitude bounds of [`check_magnitudes`]; every
//! printed number is finite.

use std::path::Path;

use loadshare_solver::{
    ActiveBounds, AlphaBoundSource, Infeasibility, InternalComponent, LoadMethod, LoadOutcome,
    LoadProblem, LoadSolver, ObjectState, ReducedProblem, RobotTerms, ShareLimit, SolverSettings,
    internal_force_report, restriction_ratio,
};
use nalgebra::{DMatrix, DVector, Matrix3, Vector3, Vector6};
use serde::Deserialize;
use serde_json::{Map, Value, json};

use super::{CliError, emit, guard, read_input};

/// Where a solve document has `null` (documented above and in the README): no shares when
/// F = 0, no stiffness-weighted component without `contact_stiffness`, an active-bound side
/// that is not at a bound, a missing cost (and its ratio), an infinite torque bound in the
/// infeasibility detail, and no distribution on an infeasible problem.
const NULLABLE: [&str; 14] = [
    "alpha",
    "tau",
    "cost",
    "reference_wrenches",
    "grip_wrenches",
    "internal",
    "internal.stiffness_weighted",
    "diagnostics.active_bounds[].at_min",
    "diagnostics.active_bounds[].at_max",
    "diagnostics.zero_internal_cost",
    "diagnostics.full_cost",
    "diagnostics.cost_ratio_zero_internal_over_full",
    "diagnostics.infeasibility.detail.tau_min",
    "diagnostics.infeasibility.detail.tau_max",
];

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ProblemJson {
    gravity: [f64; 3],
    object: ObjectJson,
    robots: Vec<RobotJson>,
    #[serde(default)]
    contact_stiffness: Option<Vec<[f64; 6]>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ObjectJson {
    mass: f64,
    inertia: [[f64; 3]; 3],
    acceleration: [f64; 3],
    angular_velocity: [f64; 3],
    angular_acceleration: [f64; 3],
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RobotJson {
    jacobian: Vec<Vec<f64>>,
    offset: [f64; 3],
    u: Vec<f64>,
    tau_min: Vec<Option<f64>>,
    tau_max: Vec<Option<f64>>,
    weights: Vec<f64>,
}

/// Magnitude bounds of a problem file, each `(min, max, unit)` for [`guard::check_range`]:
/// lengths and accelerations within ±1e6 (m, m/s², rad/s, rad/s²); object mass 0 or within
/// [1e-12, 1e9] kg; inertia entries within ±1e12 kg·m², diagonal ones 0 or at least 1e-18 kg·m²
/// (a subnormal mass or a 1e-162 inertia is not an object); Jacobian entries within ±1e6; bias
/// torques and finite torque bounds within ±1e12 (N·m or N; `null` for no bound); weights and
/// contact stiffnesses within [1e-12, 1e12] (zero and negative ones are left to the solver's and
/// the stiffness check's messages). Within them the reduction's and Clarabel's arithmetic stays
/// far from overflow.
fn check_magnitudes(p: &ProblemJson, file: &Path) -> Result<(), CliError> {
    let f = file.display();
    let check = |what: &dyn Fn() -> String, x: f64, min: f64, max: f64, unit: &str| {
        guard::check_range(|| format!("{f}: `{}`", what()), x, min, max, unit)
    };
    for (k, &x) in p.gravity.iter().enumerate() {
        check(&|| format!("gravity[{k}]"), x, 0.0, 1e6, " m/s²")?;
    }
    let o = &p.object;
    check(&|| "object.mass".into(), o.mass, 1e-12, 1e9, " kg")?;
    for (r, row) in o.inertia.iter().enumerate() {
        for (c, &x) in row.iter().enumerate() {
            // Off-diagonal entries may be rounding noise; the diagonal sets the scale.
            let min = if r == c { 1e-18 } else { 0.0 };
            check(
                &|| format!("object.inertia[{r}][{c}]"),
                x,
                min,
                1e12,
                " kg·m²",
            )?;
        }
    }
    for (name, v) in [
        ("acceleration", &o.acceleration),
        ("angular_velocity", &o.angular_velocity),
        ("angular_acceleration", &o.angular_acceleration),
    ] {
        for (k, &x) in v.iter().enumerate() {
            check(&|| format!("object.{name}[{k}]"), x, 0.0, 1e6, "")?;
        }
    }
    for (i, r) in p.robots.iter().enumerate() {
        for (row, v) in r.jacobian.iter().enumerate() {
            for (j, &x) in v.iter().enumerate() {
                check(
                    &|| format!("robots[{i}].jacobian[{row}][{j}]"),
                    x,
                    0.0,
                    1e6,
                    "",
                )?;
            }
        }
        for (k, &x) in r.offset.iter().enumerate() {
            check(&|| format!("robots[{i}].offset[{k}]"), x, 0.0, 1e6, " m")?;
        }
        for (j, &x) in r.u.iter().enumerate() {
            check(&|| format!("robots[{i}].u[{j}]"), x, 0.0, 1e12, "")?;
        }
        for (name, v) in [("tau_min", &r.tau_min), ("tau_max", &r.tau_max)] {
            for (j, x) in v.iter().enumerate() {
                if let Some(x) = *x {
                    check(
                        &|| format!("robots[{i}].{name}[{j}]"),
                        x,
                        0.0,
                        1e12,
                        " (null for no bound)",
                    )?;
                }
            }
        }
        for (j, &x) in r.weights.iter().enumerate() {
            if x > 0.0 {
                check(&|| format!("robots[{i}].weights[{j}]"), x, 1e-12, 1e12, "")?;
            }
        }
    }
    for (i, k) in p.contact_stiffness.iter().flatten().enumerate() {
        for (c, &x) in k.iter().enumerate() {
            if x > 0.0 {
                check(
                    &|| format!("contact_stiffness[{i}][{c}]"),
                    x,
                    1e-12,
                    1e12,
                    "",
                )?;
            }
        }
    }
    Ok(())
}

fn robot_terms(i: usize, r: RobotJson) -> Result<RobotTerms, CliError> {
    if r.jacobian.len() != 6 {
        return Err(CliError::Input(format!(
            "robot {i}: `jacobian` has {} rows, expected 6 (linear rows first)",
            r.jacobian.len()
        )));
    }
    let n = r.jacobian[0].len();
    guard::check_limit(
        || format!("robot {i}: joints (`jacobian` columns)"),
        n,
        guard::MAX_ROBOT_JOINTS,
        "",
    )?;
    if let Some(k) = r.jacobian.iter().position(|row| row.len() != n) {
        return Err(CliError::Input(format!(
            "robot {i}: `jacobian` row {k} has {} entries, row 0 has {n}",
            r.jacobian[k].len()
        )));
    }
    let jac = DMatrix::from_fn(6, n, |row, col| r.jacobian[row][col]);
    // Length and value checks (NaN, weights, τ_min > τ_max) are the solver's: it names robot
    // and joint.
    let lo = DVector::from_iterator(
        r.tau_min.len(),
        r.tau_min.iter().map(|x| x.unwrap_or(f64::NEG_INFINITY)),
    );
    let hi = DVector::from_iterator(
        r.tau_max.len(),
        r.tau_max.iter().map(|x| x.unwrap_or(f64::INFINITY)),
    );
    Ok(RobotTerms {
        jacobian: jac,
        offset: Vector3::from(r.offset),
        bias: DVector::from_vec(r.u),
        tau_min: lo,
        tau_max: hi,
        weights: DVector::from_vec(r.weights),
    })
}

fn vec6(v: &Vector6<f64>) -> [f64; 6] {
    [v[0], v[1], v[2], v[3], v[4], v[5]]
}

fn source_json(s: &AlphaBoundSource) -> Value {
    match s {
        AlphaBoundSource::Share => json!({"kind": "share"}),
        AlphaBoundSource::Joint { joint, bound, .. } => {
            json!({"kind": "joint", "joint": joint, "bound": bound.to_string()})
        }
    }
}

fn active_json(a: &ActiveBounds) -> Value {
    json!({
        "at_min": a.at_min.as_ref().map(source_json),
        "at_max": a.at_max.as_ref().map(source_json),
    })
}

/// The `"infeasibility"` object: the reason in words ([`Infeasibility`]'s text, robots and
/// joints by index) and in numbers; for a capacity failure (Σ α_max < 1 or Σ α_min > 1) also
/// what limits each robot's share (`binding`): the bound of eq. 17 and the joint torque bound
/// (eq. 14) or share limit (eq. 11) behind it.
fn infeasibility_json(r: &Infeasibility) -> Value {
    let binding = |end: &str, limits: &[ShareLimit]| -> Value {
        let row = |(i, s): (usize, &ShareLimit)| json!({"robot": i, end: s.alpha, "source": source_json(&s.source)});
        limits.iter().enumerate().map(row).collect()
    };
    let (detail, binding) = match r {
        Infeasibility::BiasOutsideBounds {
            robot,
            joint,
            bias,
            tau_min,
            tau_max,
            violated,
        } => (
            json!({"kind": "bias_outside_bounds", "robot": robot, "joint": joint, "u": bias,
                   "tau_min": tau_min, "tau_max": tau_max, "violated": violated.to_string()}),
            None,
        ),
        Infeasibility::EmptyInterval {
            robot,
            alpha_min,
            alpha_max,
            margin,
            lower,
            upper,
        } => (
            json!({"kind": "empty_interval", "robot": robot, "alpha_min": alpha_min,
                   "alpha_max": alpha_max, "margin": margin,
                   "lower": source_json(lower), "upper": source_json(upper)}),
            None,
        ),
        Infeasibility::SumMaxBelowOne {
            sum,
            margin,
            limits,
        } => (
            json!({"kind": "sum_alpha_max_below_one", "sum": sum, "margin": margin}),
            Some(binding("alpha_max", limits)),
        ),
        Infeasibility::SumMinAboveOne {
            sum,
            margin,
            limits,
        } => (
            json!({"kind": "sum_alpha_min_above_one", "sum": sum, "margin": margin}),
            Some(binding("alpha_min", limits)),
        ),
        Infeasibility::NoDistribution { backend } => {
            (json!({"kind": "no_distribution", "backend": backend}), None)
        }
    };
    let mut why = json!({"reason": r.to_string(), "detail": detail});
    if let Some(binding) = binding {
        why["binding"] = binding;
    }
    why
}

fn component_json(c: &InternalComponent) -> Value {
    json!({
        "per_robot": c.per_contact.iter().map(vec6).collect::<Vec<_>>(),
        "norm": c.norm,
        "metric_norm": c.metric_norm,
    })
}

/// The `"internal"` object: the internal component of the grip wrenches under each definition.
fn internal_json(
    problem: &LoadProblem,
    grips: &[Vector6<f64>],
    stiffness: Option<&DMatrix<f64>>,
) -> Result<Value, CliError> {
    let offsets: Vec<Vector3<f64>> = problem.robots().iter().map(|r| r.offset).collect();
    let rep = internal_force_report(&offsets, grips, stiffness)?;
    Ok(json!({
        "resultant": vec6(&rep.resultant),
        "euclidean": component_json(&rep.euclidean),
        "stiffness_weighted": rep.stiffness_weighted.as_ref().map(component_json),
        "choi_lee_residual": rep.choi_lee_residual,
        "definitions": {
            "euclidean": "(I - G+ G) F_stacked: orthogonal projection of the stacked grip wrenches onto ker G",
            "stiffness_weighted": "(I - K G^T (G K G^T)^-1 G) F_stacked (Mercorelli); null without contact_stiffness",
            "choi_lee_residual": "distance of the reference-point wrenches h_i from non-negative multiples of F (zero for an alpha split)",
        },
    }))
}

fn stiffness_matrix(k: &[[f64; 6]], l: usize) -> Result<DMatrix<f64>, CliError> {
    if k.len() != l {
        return Err(CliError::Input(format!(
            "`contact_stiffness` has {} entries, expected one per robot ({l})",
            k.len()
        )));
    }
    let mut m = DMatrix::zeros(6 * l, 6 * l);
    for (i, d) in k.iter().enumerate() {
        for (c, &x) in d.iter().enumerate() {
            if !(x.is_finite() && x > 0.0) {
                return Err(CliError::Input(format!(
                    "robot {i}: contact_stiffness[{c}] = {x} must be finite and > 0"
                )));
            }
            m[(6 * i + c, 6 * i + c)] = x;
        }
    }
    Ok(m)
}

/// The reduced problem (Choi–Lee eq. 12–17) as JSON.
fn reduced_json(r: &ReducedProblem) -> Value {
    json!({
        "a": r.a, "b": r.b, "c": r.c,
        "alpha_min": r.alpha_min, "alpha_max": r.alpha_max,
        "alpha_min_source": r.lower_source.iter().map(source_json).collect::<Vec<_>>(),
        "alpha_max_source": r.upper_source.iter().map(source_json).collect::<Vec<_>>(),
        "degenerate_joints": r.degenerate,
    })
}

/// Builds the problem and runs the method (the document printed by `solve`).
pub fn solve_json(text: &str, file: &Path, method: LoadMethod) -> Result<Value, CliError> {
    let p: ProblemJson = serde_json::from_str(text).map_err(|source| CliError::Json {
        path: file.to_path_buf(),
        source,
    })?;
    guard::check_limit(
        || format!("{}: robots", file.display()),
        p.robots.len(),
        guard::MAX_ROBOTS,
        " (the internal-force report is dense in 6 l × 6 l)",
    )?;
    check_magnitudes(&p, file)?;
    let o = &p.object;
    let object = ObjectState {
        mass: o.mass,
        inertia: Matrix3::from_fn(|r, c| o.inertia[r][c]),
        acceleration: Vector3::from(o.acceleration),
        angular_velocity: Vector3::from(o.angular_velocity),
        angular_acceleration: Vector3::from(o.angular_acceleration),
    };
    let l = p.robots.len();
    let robots = p
        .robots
        .into_iter()
        .enumerate()
        .map(|(i, r)| robot_terms(i, r))
        .collect::<Result<Vec<_>, _>>()?;
    let problem = LoadProblem::new(object, Vector3::from(p.gravity), robots)?;
    let stiffness = p
        .contact_stiffness
        .as_deref()
        .map(|k| stiffness_matrix(k, l))
        .transpose()?;
    // One solve of the chosen method: its reduction (zero-internal-force methods) is the one the
    // diagnostics print, and an infeasibility carries everything its report needs.
    let mut solver = LoadSolver::with_method(method, &SolverSettings::default());
    let outcome = match solver.solve(&problem)? {
        LoadOutcome::Optimal(d) => Ok(d.clone()),
        LoadOutcome::Infeasible(reason) => Err(reason.clone()),
    };

    let mut diag = Map::new();
    // The reason: the outcome's, or, when Clarabel solved the reduced QP within its tolerance
    // although the exact reduction says infeasible (near the boundary), the reduction's.
    let reduction_reason = match method {
        LoadMethod::Exact | LoadMethod::ClarabelReduced => solver.reduced().infeasibility.as_ref(),
        LoadMethod::ClarabelFull | LoadMethod::PseudoInverse => None,
    };
    if let Some(reason) = outcome.as_ref().err().or(reduction_reason) {
        diag.insert("infeasibility".into(), infeasibility_json(reason));
    }
    if let Some(m) = outcome.as_ref().ok().and_then(|d| d.multiplier) {
        diag.insert("multiplier".into(), json!(m));
    }
    if let Ok(d) = &outcome
        && !d.active.is_empty()
    {
        diag.insert(
            "active_bounds".into(),
            d.active.iter().map(active_json).collect(),
        );
    }
    if let Some(it) = solver.iterations() {
        diag.insert("iterations".into(), json!(it));
    }
    match method {
        LoadMethod::Exact | LoadMethod::ClarabelReduced => {
            diag.insert("reduced".into(), reduced_json(solver.reduced()));
        }
        LoadMethod::ClarabelFull => {
            // What the zero-internal-force restriction costs: the exact optimum against this one.
            let zero_internal_cost = LoadSolver::new().solve(&problem)?.optimal().map(|d| d.cost);
            let full_cost = outcome.as_ref().ok().map(|d| d.cost);
            diag.insert("zero_internal_cost".into(), json!(zero_internal_cost));
            diag.insert("full_cost".into(), json!(full_cost));
            diag.insert(
                "cost_ratio_zero_internal_over_full".into(),
                json!(restriction_ratio(zero_internal_cost, full_cost)),
            );
        }
        LoadMethod::PseudoInverse => {
            let violations = outcome.as_ref().map_or(&[][..], |d| &d.violations);
            diag.insert("bounds_ignored".into(), json!(true));
            diag.insert(
                "bound_violations".into(),
                violations
                    .iter()
                    .map(|v| {
                        json!({"robot": v.robot, "joint": v.joint, "bound": v.bound.to_string(),
                               "tau": v.torque, "limit": v.limit, "excess": v.excess})
                    })
                    .collect(),
            );
        }
    }
    let wrench = vec6(problem.wrench());
    let d = match outcome {
        Ok(d) => d,
        Err(_) => {
            return Ok(json!({
                "status": "infeasible", "method": method.name(), "alpha": null, "tau": null,
                "cost": null, "wrench": wrench, "reference_wrenches": null,
                "grip_wrenches": null, "internal": null, "diagnostics": Value::Object(diag),
            }));
        }
    };
    if matches!(method, LoadMethod::ClarabelFull | LoadMethod::PseudoInverse) {
        diag.insert(
            "alpha_meaning".into(),
            json!(if d.alpha.is_empty() {
                "F = 0: there is no load to share, so shares along F are undefined (alpha is null)"
            } else {
                "shares of F along the resultant, alpha_i = h_i.F / F.F (they sum to 1); e_i = h_i - max(alpha_i, 0) F is the internal wrench (Choi-Lee eq. 10-11)"
            }),
        );
    }
    let alpha = if d.alpha.is_empty() {
        Value::Null
    } else {
        json!(d.alpha)
    };
    let split = d.resultant_split();
    diag.insert(
        "internal_wrench".into(),
        json!(split.internal.iter().map(vec6).collect::<Vec<_>>()),
    );
    diag.insert("internal_wrench_norm".into(), json!(split.internal_norm));
    let internal = internal_json(&problem, &d.grip_wrenches, stiffness.as_ref())?;
    let tau: Vec<&[f64]> = d.torques.iter().map(|t| t.as_slice()).collect();
    Ok(json!({
        "status": "optimal", "method": method.name(),
        "alpha": alpha, "tau": tau, "cost": d.cost,
        "wrench": wrench,
        "reference_wrenches": d.reference_wrenches.iter().map(vec6).collect::<Vec<_>>(),
        "grip_wrenches": d.grip_wrenches.iter().map(vec6).collect::<Vec<_>>(),
        "internal": internal,
        "diagnostics": Value::Object(diag),
    }))
}

/// Runs `solve`: prints the document; an infeasible problem is then an error (exit status 1).
pub fn run(file: &Path, method: LoadMethod) -> Result<(), CliError> {
    let text = read_input(file)?;
    let doc = solve_json(&text, file, method)?;
    guard::check_output(&doc, "", &NULLABLE)?;
    emit(&doc.to_string())?;
    if doc["status"] == "infeasible" {
        let reason = doc["diagnostics"]["infeasibility"]["reason"]
            .as_str()
            .unwrap_or("no distribution within the torque bounds");
        return Err(CliError::Infeasible(format!(
            "{}: infeasible ({}): {reason}",
            file.display(),
            doc["method"].as_str().unwrap_or("?")
        )));
    }
    Ok(())
}
