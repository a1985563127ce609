//! `loadshare inspect`: a quick sanity check of a robot file.

use std::path::{Path, PathBuf};

use loadshare_dynamics::{Axis, FrameKind, JointType, Model};
use serde_json::{Value, json};

use super::{CliError, emit, guard, robot};

/// Where the `--json` report has `null`: an infinite limit, the root joint's parent, a joint
/// that mimics none, a link welded to the world, a frame on the world, and for a collision
/// shape what does not apply (a primitive has no file; a mesh not found has no format or
/// triangles, and a mesh read has no reason; a visual without a material colour has no `rgba`).
const NULLABLE: [&str; 19] = [
    "collisions[].filename",
    "collisions[].resolved",
    "collisions[].format",
    "collisions[].triangles",
    "collisions[].not_read",
    "visuals[].filename",
    "visuals[].resolved",
    "visuals[].format",
    "visuals[].triangles",
    "visuals[].not_read",
    "visuals[].rgba",
    "joints[].parent",
    "joints[].lower",
    "joints[].upper",
    "joints[].velocity",
    "joints[].effort",
    "joints[].mimic_of",
    "links[].carried_by",
    "frames[].parent_joint",
];

fn finite_or_null(x: f64) -> Value {
    if x.is_finite() { json!(x) } else { Value::Null }
}

fn joint_type_name(t: JointType) -> &'static str {
    match t {
        JointType::Revolute => "revolute",
        JointType::Continuous => "continuous",
        JointType::Prismatic => "prismatic",
    }
}

fn frame_kind_name(k: FrameKind) -> &'static str {
    match k {
        FrameKind::Link => "link",
        FrameKind::FixedJoint => "fixed_joint",
        FrameKind::Joint => "joint",
    }
}

/// The `--json` document.
pub fn report(model: &Model) -> Value {
    let joints: Vec<Value> = model
        .joints
        .iter()
        .enumerate()
        .map(|(i, j)| {
            let a = j.axis.vector();
            json!({
                "index": i,
                "name": j.name,
                "type": joint_type_name(j.joint_type),
                "axis": [a.x, a.y, a.z],
                "parent": j.parent.map(|p| model.joints[p].name.clone()),
                "child_link": j.child_link,
                "lower": finite_or_null(j.limits.lower),
                "upper": finite_or_null(j.limits.upper),
                "velocity": finite_or_null(j.limits.velocity),
                "effort": finite_or_null(j.limits.effort),
                "mimic_of": j.mimic_of,
            })
        })
        .collect();
    let links: Vec<Value> = model
        .links
        .iter()
        .map(|l| {
            json!({
                "name": l.name,
                "mass": l.mass,
                "carried_by": model.frames[l.frame].parent_joint.map(|p| model.joints[p].name.clone()),
            })
        })
        .collect();
    let frames: Vec<Value> = model
        .frames
        .iter()
        .map(|f| {
            json!({
                "name": f.name,
                "kind": frame_kind_name(f.kind),
                "parent_joint": f.parent_joint.map(|p| model.joints[p].name.clone()),
            })
        })
        .collect();
    let diagnostics: Vec<Value> = model
        .diagnostics
        .iter()
        .map(|d| json!({"element": d.element, "message": d.message}))
        .collect();
    let collisions: Vec<Value> = model
        .collisions
        .iter()
        .map(|c| shape(&c.link, &c.geometry))
        .collect();
    let visuals: Vec<Value> = model
        .visuals
        .iter()
        .map(|v| {
            let mut doc = shape(&v.link, &v.geometry);
            doc["rgba"] = v.rgba.map_or(Value::Null, |c| json!(c));
            doc
        })
        .collect();
    json!({
        "robot": model.name,
        "root_link": model.root_link,
        "dof": model.nv(),
        "total_mass": model.total_mass(),
        "moving_mass": model.moving_mass(),
        "joints": joints,
        "links": links,
        "frames": frames,
        "collisions": collisions,
        "visuals": visuals,
        "diagnostics": diagnostics,
    })
}

/// One collision or visual shape of `link`: its kind, and for a mesh its file as written, where
/// it was found, its format and triangle count (read as the world and the replay read it), or
/// why it is not read.
fn shape(link: &str, geometry: &loadshare_dynamics::Geometry) -> Value {
    use loadshare_dynamics::Geometry;
    let shape = match geometry {
        Geometry::Box { .. } => "box",
        Geometry::Cylinder { .. } => "cylinder",
        Geometry::Sphere { .. } => "sphere",
        Geometry::Mesh { .. } => "mesh",
    };
    let (filename, resolved, format, triangles, not_read) = match geometry {
        Geometry::Mesh {
            filename,
            scale,
            resolved,
        } => match resolved {
            Some(path) => match loadshare_world::read_mesh(path, scale) {
                Ok(m) => (
                    json!(filename),
                    json!(path.display().to_string()),
                    json!(m.format.name()),
                    json!(m.triangles.len()),
                    Value::Null,
                ),
                Err(why) => (
                    json!(filename),
                    json!(path.display().to_string()),
                    Value::Null,
                    Value::Null,
                    json!(why),
                ),
            },
            None => (
                json!(filename),
                Value::Null,
                Value::Null,
                Value::Null,
                json!("not found (see the diagnostics)"),
            ),
        },
        _ => (
            Value::Null,
            Value::Null,
            Value::Null,
            Value::Null,
            Value::Null,
        ),
    };
    json!({
        "link": link,
        "shape": shape,
        "filename": filename,
        "resolved": resolved,
        "format": format,
        "triangles": triangles,
        "not_read": not_read,
    })
}

fn fmt_limit(x: f64) -> String {
    if x.is_finite() {
        format!("{x:.4}")
    } else if x > 0.0 {
        "inf".to_string()
    } else {
        "-inf".to_string()
    }
}

fn axis_name(a: &Axis) -> String {
    match a {
        Axis::X => "+x".into(),
        Axis::Y => "+y".into(),
        Axis::Z => "+z".into(),
        Axis::Other(v) => format!("({:.4}, {:.4}, {:.4})", v.x, v.y, v.z),
    }
}

/// The human-readable report.
/// `doc` is [`report`]`(model)`: its `collisions` (each mesh read once) are printed.
pub fn text(model: &Model, doc: &Value) -> String {
    use std::fmt::Write;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "robot {:?}: {} DoF, root link {:?}, total mass {:.4} kg ({:.4} kg moving)",
        model.name,
        model.nv(),
        model.root_link,
        model.total_mass(),
        model.moving_mass()
    );
    let _ = writeln!(s, "\njoints (model order, depth-first):");
    let _ = writeln!(
        s,
        "  {:>2}  {:<24} {:<10} {:<12} {:>10} {:>10} {:>10} {:>10}",
        "#", "name", "type", "axis", "lower", "upper", "velocity", "effort"
    );
    for (i, j) in model.joints.iter().enumerate() {
        let _ = writeln!(
            s,
            "  {:>2}  {:<24} {:<10} {:<12} {:>10} {:>10} {:>10} {:>10}{}",
            i,
            j.name,
            joint_type_name(j.joint_type),
            axis_name(&j.axis),
            fmt_limit(j.limits.lower),
            fmt_limit(j.limits.upper),
            fmt_limit(j.limits.velocity),
            fmt_limit(j.limits.effort),
            j.mimic_of
                .as_ref()
                .map(|m| format!("  (mimics {m}; loaded as independent)"))
                .unwrap_or_default()
        );
    }
    let _ = writeln!(s, "\nlinks:");
    for l in &model.links {
        let carrier = model.frames[l.frame]
            .parent_joint
            .map(|p| model.joints[p].name.as_str())
            .unwrap_or("world");
        let _ = writeln!(s, "  {:<28} {:>10.4} kg  on {}", l.name, l.mass, carrier);
    }
    let _ = writeln!(s, "\nframes:");
    for f in &model.frames {
        let _ = writeln!(s, "  {:<28} {}", f.name, frame_kind_name(f.kind));
    }
    for (title, key, links) in [
        (
            "collision geometry",
            "collisions",
            model.collisions.iter().map(|c| &c.link).collect::<Vec<_>>(),
        ),
        (
            "visual geometry",
            "visuals",
            model.visuals.iter().map(|v| &v.link).collect(),
        ),
    ] {
        if links.is_empty() {
            continue;
        }
        let _ = writeln!(s, "\n{title}:");
        for (link, v) in links
            .into_iter()
            .zip(doc[key].as_array().into_iter().flatten())
        {
            let detail = match (v["resolved"].as_str(), v["triangles"].as_u64()) {
                (Some(path), Some(t)) => {
                    format!(
                        "{} ({}, {t} triangles)",
                        path,
                        v["format"].as_str().unwrap_or("")
                    )
                }
                (Some(path), None) => {
                    format!("{path}: {}", v["not_read"].as_str().unwrap_or(""))
                }
                (None, _) if v["shape"] == "mesh" => format!(
                    "{}: {}",
                    v["filename"].as_str().unwrap_or(""),
                    v["not_read"].as_str().unwrap_or("")
                ),
                _ => String::new(),
            };
            let line = format!(
                "  {:<28} {:<9} {detail}",
                link,
                v["shape"].as_str().unwrap_or("")
            );
            let _ = writeln!(s, "{}", line.trim_end());
        }
    }
    if !model.diagnostics.is_empty() {
        let _ = writeln!(s, "\ndiagnostics:");
        for d in &model.diagnostics {
            let _ = writeln!(s, "  {}: {}", d.element, d.message);
        }
    }
    s
}

/// Runs `inspect`.
pub fn run(urdf: Option<&Path>, package_dirs: &[PathBuf], json: bool) -> Result<(), CliError> {
    let model = robot::load(urdf, package_dirs, &[])?;
    let doc = report(&model);
    // The text report prints the same numbers (an infinite limit as `inf`).
    guard::check_output(&doc, "", &NULLABLE)?;
    if json {
        emit(&doc.to_string())
    } else {
        let header = if urdf.is_none() {
            "(embedded default robot; pass --urdf PATH for another)\n\n"
        } else {
            ""
        };
        emit(&format!("{header}{}", text(&model, &doc).trim_end()))
    }
}
