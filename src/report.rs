//! `report.html`: one self-contained page per run, readable offline (no network, no external
//! script, style sheet or font: everything is inline).
//!
//! It holds
//! * the summary table, each figure with its meaning (see [`crate::summary`]);
//! * the scenario (robots, object, settings);
//! * the plots of [`crate::plots`], their SVG embedded;
//! * a 3D replay of the run drawn by the page's own small script on a 2D `<canvas>`
//!   (perspective projection, painter's ordering): every arm from its URDF collision boxes,
//!   cylinders and spheres (`Model::collisions`; meshes are not drawn), placed by forward
//!   kinematics of the recorded joint positions and the robot's base,
//!   `oM_shape = base · oM_joint(q) · Collision::placement`; the object's shape at its
//!   simulated pose; and an arrow per grip for the measured force the robot applies on the
//!   object (grasp joint reading). Play/pause, a time slider, drag to orbit, wheel to zoom,
//!   double-click to reset the view; the URL fragment may set the first view and time,
//!   `report.html#t=1.2&yaw=-1.57&pitch=0.3&zoom=1.5` (s, rad, rad, × the initial zoom).
//!
//! The replay keeps a frame every [`REPLAY_PERIOD`] s and writes its numbers with
//! [`REPLAY_DIGITS`] significant digits, which keeps the file small (a 10 s two-arm run is a
//! few hundred kB). When its script has drawn the first frame it sets
//! `document.body.dataset.replay = "drawn"` (and `data-replay-coloured` to the number of
//! coloured canvas pixels); on a script error `data-replay="error"` and
//! `data-replay-error` the message, so a headless browser's dumped DOM tells whether the
//! replay works.

use std::fmt::Write as _;

use loadshare_dynamics::{Data, Geometry, forward_kinematics};
use loadshare_world::{ObjectShape, World};
use nalgebra::Vector3;

use crate::artifact::{OutputError, check_records, sig};
use crate::plots::{Plot, robot_color};
use crate::run::{RunOutput, RunStatus};
use crate::scenario::RunConfig;
use crate::summary::Summary;

/// Time between two replay frames (s).
pub const REPLAY_PERIOD: f64 = 0.02;
/// Significant digits of the replay's numbers (10 µm on a metre-sized scene).
pub const REPLAY_DIGITS: usize = 5;

/// HTML-escapes `s` (text and attribute values).
fn esc(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            c => out.push(c),
        }
    }
    out
}

/// Appends `x` rounded to [`REPLAY_DIGITS`] significant digits as a JSON number (`0` below
/// 1e-9: nanometres and nanonewtons are invisible in the replay).
fn push_q(out: &mut String, x: f64) {
    if !x.is_finite() || x.abs() < 1e-9 {
        out.push('0');
        return;
    }
    let text = format!("{x:.prec$e}", prec = REPLAY_DIGITS - 1);
    let r: f64 = text.parse().unwrap_or(x);
    if (1e-4..1e9).contains(&r.abs()) {
        let _ = write!(out, "{r}");
    } else {
        let _ = write!(out, "{r:e}");
    }
}

fn push_array(out: &mut String, xs: &[f64]) {
    out.push('[');
    for (i, &x) in xs.iter().enumerate() {
        if i > 0 {
            out.push(',');
        }
        push_q(out, x);
    }
    out.push(']');
}

/// A JSON string literal.
fn push_str(out: &mut String, s: &str) {
    out.push_str(&serde_json::Value::from(s).to_string());
}

fn push_shape(out: &mut String, g: &Geometry) -> bool {
    match g {
        Geometry::Box { size } => {
            out.push_str("\"kind\":\"box\",\"size\":");
            push_array(out, size.as_slice());
        }
        Geometry::Cylinder { radius, length } => {
            out.push_str("\"kind\":\"cyl\",\"r\":");
            push_q(out, *radius);
            out.push_str(",\"l\":");
            push_q(out, *length);
        }
        Geometry::Sphere { radius } => {
            out.push_str("\"kind\":\"sph\",\"r\":");
            push_q(out, *radius);
        }
        Geometry::Mesh { .. } => return false,
    }
    true
}

/// What the replay data could not show.
#[derive(Default)]
struct ReplayNotes {
    meshes_skipped: usize,
    frames_skipped: usize,
    frames: usize,
    /// Force scale of the arrows (m per N) and the force drawn 10 cm long (N).
    force_per_10cm: f64,
}

/// The replay's data as a JSON text (see the page script for the layout).
fn replay_json(config: &RunConfig, out: &RunOutput) -> Result<(String, ReplayNotes), OutputError> {
    let r = &out.records;
    let n = r.len();
    let l = config.robots.len();
    if r.robots.len() != l {
        return Err(OutputError::Records(format!(
            "{} recorded robots for {l} configured",
            r.robots.len()
        )));
    }
    for (i, rc) in config.robots.iter().enumerate() {
        if r.arms[i].n != rc.model.nv() {
            return Err(OutputError::Robot {
                robot: rc.name.clone(),
                message: format!(
                    "{} recorded joints, the model has {}",
                    r.arms[i].n,
                    rc.model.nv()
                ),
            });
        }
    }
    let mut notes = ReplayNotes::default();
    let stride = ((REPLAY_PERIOD / r.dt).round() as usize).max(1);
    // The first record, then every `stride`-th tick's end (t = multiples of the period from
    // the start), then the last record.
    let mut ticks: Vec<usize> = (0..n)
        .filter(|&k| k == 0 || (k + 1) % stride == 0 || k + 1 == n)
        .collect();
    ticks.dedup();

    let mut js = String::new();
    js.push_str("{\"robots\":[");
    for (i, rc) in config.robots.iter().enumerate() {
        if i > 0 {
            js.push(',');
        }
        let (cr, cg, cb) = robot_color(i);
        js.push_str("{\"name\":");
        push_str(&mut js, &rc.name);
        let _ = write!(js, ",\"color\":[{cr},{cg},{cb}]}}");
    }
    js.push_str("],\"shapes\":[");
    // The drawable shapes, robot by robot: (robot, collision index).
    let mut shapes: Vec<(usize, usize)> = Vec::new();
    for (i, rc) in config.robots.iter().enumerate() {
        for (c, col) in rc.model.collisions.iter().enumerate() {
            let mut s = String::new();
            if push_shape(&mut s, &col.geometry) {
                if !shapes.is_empty() {
                    js.push(',');
                }
                let _ = write!(js, "{{\"robot\":{i},{s}}}");
                shapes.push((i, c));
            } else {
                notes.meshes_skipped += 1;
            }
        }
    }
    js.push_str("],\"object\":{");
    match *config.object.shape() {
        ObjectShape::Box { size } => {
            js.push_str("\"kind\":\"box\",\"size\":");
            push_array(&mut js, size.as_slice());
        }
        ObjectShape::Cylinder { radius, length } => {
            js.push_str("\"kind\":\"cyl\",\"r\":");
            push_q(&mut js, radius);
            js.push_str(",\"l\":");
            push_q(&mut js, length);
        }
        ObjectShape::Sphere { radius } => {
            js.push_str("\"kind\":\"sph\",\"r\":");
            push_q(&mut js, radius);
        }
    }
    js.push_str("},\"ground\":");
    match config.ground {
        Some(z) if z.is_finite() => push_q(&mut js, z),
        _ => js.push_str("null"),
    }

    // Frames: poses of every shape, of the object, grip points and forces.
    let mut data: Vec<Data> = config
        .robots
        .iter()
        .map(|rc| Data::new(&rc.model))
        .collect();
    let mut times = Vec::with_capacity(ticks.len());
    let mut poses = String::new();
    let mut object_poses = String::new();
    let mut grips = String::new();
    let mut frame = Vec::with_capacity(7 * shapes.len());
    let mut grip_frame = Vec::with_capacity(6 * l);
    let mut max_force: f64 = 0.0;
    for &k in &ticks {
        frame.clear();
        for (i, rc) in config.robots.iter().enumerate() {
            let a = &r.arms[i];
            forward_kinematics(&rc.model, &mut data[i], a.row(&a.q, k)).map_err(|e| {
                OutputError::Robot {
                    robot: rc.name.clone(),
                    message: format!("forward kinematics at tick {k}: {e}"),
                }
            })?;
        }
        for &(i, c) in &shapes {
            let rc = &config.robots[i];
            let col = &rc.model.collisions[c];
            let m = match col.parent_joint {
                Some(j) => rc
                    .base
                    .compose(&data[i].world_from_joint[j])
                    .compose(&col.placement),
                None => rc.base.compose(&col.placement),
            };
            frame.extend_from_slice(m.translation.as_slice());
            frame.extend_from_slice(&World::quaternion_of(&m.rotation));
        }
        let o = &r.object[k];
        let q = o.sim_quaternion;
        let rot = nalgebra::UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(
            q[0], q[1], q[2], q[3],
        ));
        grip_frame.clear();
        for (i, rc) in config.robots.iter().enumerate() {
            let p: Vector3<f64> = o.sim_position + rot * rc.grip_in_object.translation;
            let f = r.grasp(k, i).measured.fixed_rows::<3>(0).into_owned();
            grip_frame.extend_from_slice(p.as_slice());
            grip_frame.extend_from_slice(f.as_slice());
        }
        let finite = frame.iter().chain(&grip_frame).all(|x| x.is_finite())
            && o.sim_position.iter().all(|x| x.is_finite())
            && q.iter().all(|x| x.is_finite());
        if !finite {
            notes.frames_skipped += 1;
            continue;
        }
        for i in 0..l {
            let f = Vector3::new(
                grip_frame[6 * i + 3],
                grip_frame[6 * i + 4],
                grip_frame[6 * i + 5],
            );
            max_force = max_force.max(f.norm());
        }
        times.push(r.ticks[k].t);
        for (buf, xs) in [(&mut poses, &frame[..]), (&mut grips, &grip_frame[..])] {
            if !buf.is_empty() {
                buf.push(',');
            }
            push_array(buf, xs);
        }
        if !object_poses.is_empty() {
            object_poses.push(',');
        }
        let mut op = o.sim_position.as_slice().to_vec();
        op.extend_from_slice(&q);
        push_array(&mut object_poses, &op);
    }
    notes.frames = times.len();
    // Arrow scale: the largest measured force drawn 25 cm long.
    let force_scale = if max_force > 0.0 {
        0.25 / max_force
    } else {
        0.0
    };
    notes.force_per_10cm = if force_scale > 0.0 {
        0.1 / force_scale
    } else {
        0.0
    };
    js.push_str(",\"forceScale\":");
    push_q(&mut js, force_scale);
    js.push_str(",\"t\":");
    push_array(&mut js, &times);
    let _ = write!(
        js,
        ",\"poses\":[{poses}],\"objectPoses\":[{object_poses}],\"grips\":[{grips}]}}"
    );
    // Inside <script>: no `<` may appear (JSON has it only in strings, where \u003c is the
    // same character).
    Ok((js.replace('<', "\\u003c"), notes))
}

/// A row of the summary table.
fn row(html: &mut String, figure: &str, value: &str, meaning: &str) {
    let _ = writeln!(
        html,
        "<tr><th>{}<div class=\"m\">{}</div></th><td class=\"v\">{}</td></tr>",
        esc(figure),
        esc(meaning),
        value
    );
}

fn summary_table(html: &mut String, config: &RunConfig, s: &Summary) {
    let pct = |x: f64| format!("{} %", sig(100.0 * x, 3));
    html.push_str("<table class=\"summary\"><thead><tr><th>figure and meaning</th><th>value</th></tr></thead><tbody>\n");
    let status = match &s.status {
        RunStatus::Completed => "<span class=\"ok\">completed</span>".to_string(),
        RunStatus::Infeasible { tick, time, reason }
        | RunStatus::Diverged { tick, time, reason } => {
            format!(
                "<span class=\"bad\">{}</span> at tick {tick} (t = {} s): {}",
                s.status.name(),
                sig(*time, 4),
                esc(reason)
            )
        }
    };
    row(
        html,
        "status",
        &status,
        "How the run ended. A stop (infeasible tick, diverged simulation) keeps everything recorded up to it.",
    );
    row(
        html,
        "simulated",
        &format!(
            "{} ticks × {} ms = {} s",
            s.ticks,
            sig(1e3 * s.dt, 4),
            sig(s.simulated_time, 4)
        ),
        "Control ticks recorded; one Rapier step each.",
    );
    row(
        html,
        "position error (max / RMS)",
        &format!(
            "{} / {} mm",
            sig(1e3 * s.max_position_error, 3),
            sig(1e3 * s.rms_position_error, 3)
        ),
        "|p_sim − p_plan| of the object's centre of mass, over the ticks.",
    );
    row(
        html,
        "orientation error (max / RMS)",
        &format!(
            "{} / {} mrad",
            sig(1e3 * s.max_orientation_error, 3),
            sig(1e3 * s.rms_orientation_error, 3)
        ),
        "Angle of R_planᵀ R_sim of the object, over the ticks.",
    );
    row(
        html,
        "grip wrench error (grasp joints)",
        &format!(
            "{} (force {}, moment {})",
            pct(s.max_grip_wrench_error_rel),
            pct(s.max_grip_force_error_rel),
            pct(s.max_grip_moment_error_rel)
        ),
        &format!(
            "After the first {} s: |f_meas − f_plan| relative to the largest planned grip force ({} N), |m_meas − m_plan| relative to the largest planned grip moment ({} N·m); maxima over grasps and ticks; measured from the grasp joints' constraint impulses.",
            sig(config.settle, 3),
            sig(s.grip_force_scale, 4),
            sig(s.grip_moment_scale, 4)
        ),
    );
    row(
        html,
        "grip wrench error (arm dynamics)",
        &pct(s.max_grip_wrench_error_rel_dynamics),
        "The same, with the grip wrench estimated from each arm's own dynamics instead of the grasp joint.",
    );
    let internal =
        |n: &crate::run::InternalNorms| format!("{} N / {} N·m", sig(n.force, 3), sig(n.moment, 3));
    row(
        html,
        "internal wrench, Euclidean (planned / measured)",
        &format!(
            "{}<br>{}",
            internal(&s.max_internal_planned_euclidean),
            internal(&s.max_internal_measured_euclidean)
        ),
        "Largest norm over the ticks of the internal (squeezing) component of the stacked grip wrenches, force part and moment part, under the Euclidean projector.",
    );
    if let (Some(p), Some(m)) = (
        &s.max_internal_planned_stiffness,
        &s.max_internal_measured_stiffness,
    ) {
        row(
            html,
            "internal wrench, stiffness-weighted (planned / measured)",
            &format!("{}<br>{}", internal(p), internal(m)),
            "The same under the stiffness-weighted projector of the given contact stiffness.",
        );
    }
    row(
        html,
        "feedback share",
        &pct(s.feedback_share),
        "RMS τ_fb / RMS τ_ff over every joint and tick: how much of the work the servo did. Small means the planned torques carried the object.",
    );
    row(
        html,
        "torque-bound clamps",
        &s.torque_clamps.to_string(),
        "Joint-ticks whose commanded torque left its bound and was clamped to it (a saturated actuator).",
    );
    row(
        html,
        "infeasible ticks",
        &s.infeasible_ticks.to_string(),
        "Ticks the solver found infeasible and the pseudo-inverse bridged.",
    );
    let pairs = if s.contact_pairs.is_empty() {
        String::new()
    } else {
        format!(
            "<br><small>{}</small>",
            s.contact_pairs
                .iter()
                .map(|p| esc(p))
                .collect::<Vec<_>>()
                .join("<br>")
        )
    };
    row(
        html,
        "contacts",
        &format!("{} ticks{pairs}", s.contact_ticks),
        "Ticks with at least one contact outside the modelled chain (arm–arm, arm–object, ground), and the distinct pairs.",
    );
    row(
        html,
        "grasp closure (max)",
        &format!(
            "{} mm / {} mrad",
            sig(1e3 * s.max_closure.0, 3),
            sig(1e3 * s.max_closure.1, 3)
        ),
        "Largest opening of a grasp joint: distance and angle between the grip frame and its place on the object.",
    );
    row(
        html,
        "real-time factor",
        &format!("{}×", sig(s.realtime_factor, 3)),
        "Simulated time / wall time of the simulation loop (planning excluded).",
    );
    row(
        html,
        "solver time (median)",
        &format!("{} µs", sig(s.solver_ns_median as f64 / 1e3, 3)),
        "Median wall time of one tick's cell update and load-distribution solve.",
    );
    row(
        html,
        "planning / loop wall time",
        &format!("{} s / {} s", sig(s.plan_time, 3), sig(s.wall_time, 3)),
        "Planning the whole trajectory (IK, differential kinematics), then the simulation loop.",
    );
    html.push_str("</tbody></table>\n");
}

fn scenario_section(html: &mut String, config: &RunConfig) {
    let c = config;
    let v3 = |v: &Vector3<f64>| format!("({}, {}, {})", sig(v.x, 4), sig(v.y, 4), sig(v.z, 4));
    let shape = match *c.object.shape() {
        ObjectShape::Box { size } => format!("box {} m", v3(&size)),
        ObjectShape::Cylinder { radius, length } => {
            format!(
                "cylinder r = {} m, length {} m",
                sig(radius, 4),
                sig(length, 4)
            )
        }
        ObjectShape::Sphere { radius } => format!("sphere r = {} m", sig(radius, 4)),
    };
    html.push_str("<section id=\"scenario\"><h2>Scenario</h2><table class=\"scenario\"><tbody>\n");
    let kv = |html: &mut String, k: &str, v: String| {
        let _ = writeln!(html, "<tr><th>{}</th><td>{}</td></tr>", esc(k), esc(&v));
    };
    kv(
        html,
        "object",
        format!("{shape}, {} kg", sig(c.object.mass(), 4)),
    );
    kv(
        html,
        "time",
        format!(
            "dt {} ms, {} substep(s), duration {} s, settle {} s",
            sig(1e3 * c.dt, 4),
            c.substeps,
            sig(c.duration, 4),
            sig(c.settle, 3)
        ),
    );
    kv(
        html,
        "world",
        format!(
            "gravity {} m/s², ground {}",
            v3(&c.gravity),
            c.ground
                .map_or("none".to_string(), |z| format!("at z = {} m", sig(z, 4)))
        ),
    );
    kv(
        html,
        "distribution",
        format!(
            "method {}, on infeasible: {}, torque margin {} %{}",
            c.method.name(),
            c.on_infeasible.name(),
            sig(100.0 * c.torque_margin, 3),
            c.contact_stiffness.map_or(String::new(), |k| format!(
                ", contact stiffness {} N/m, {} N·m/rad",
                sig(k.force, 3),
                sig(k.moment, 3)
            ))
        ),
    );
    kv(
        html,
        "waypoints",
        c.waypoints
            .iter()
            .map(|w| format!("t = {} s at {}", sig(w.t, 4), v3(&w.position)))
            .collect::<Vec<_>>()
            .join("; "),
    );
    html.push_str("</tbody></table>\n<table class=\"robots\"><thead><tr><th>robot</th><th>model</th><th>joints</th><th>grip frame</th><th>base (m)</th><th>grip on object (m)</th></tr></thead><tbody>\n");
    for (i, r) in c.robots.iter().enumerate() {
        let (cr, cg, cb) = robot_color(i);
        let urdf = r
            .urdf
            .as_ref()
            .map_or(String::new(), |p| format!(" ({})", p.display()));
        let _ = writeln!(
            html,
            "<tr><th><span class=\"swatch\" style=\"background:rgb({cr},{cg},{cb})\"></span>{}</th><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
            esc(&r.name),
            esc(&format!("{}{urdf}", r.model.name)),
            r.model.nv(),
            esc(&r.grip_frame),
            esc(&v3(&r.base.translation)),
            esc(&v3(&r.grip_in_object.translation))
        );
    }
    html.push_str("</tbody></table></section>\n");
}

/// Strips an XML prolog so the SVG can sit inline in HTML.
fn inline_svg(svg: &str) -> &str {
    let s = svg.trim_start();
    if s.starts_with("<?xml")
        && let Some(end) = s.find("?>")
    {
        return s[end + 2..].trim_start();
    }
    s
}

const STYLE: &str = r#"
:root { color-scheme: light; }
body { font-family: system-ui, -apple-system, "Segoe UI", Roboto, sans-serif; margin: 0; color: #222; background: #fafafa; }
header { padding: 10px 20px 4px; border-bottom: 1px solid #ddd; background: #fff; }
header h1 { font-size: 20px; margin: 0 0 4px; }
header p { margin: 0 0 6px; font-size: 13px; color: #555; }
main { padding: 10px 20px 30px; }
.top { display: grid; grid-template-columns: 782px minmax(360px, 1fr); gap: 18px; align-items: start; }
h2 { font-size: 17px; margin: 10px 0 8px; }
#replay { border: 1px solid #ccc; background: #f4f6f8; cursor: grab; touch-action: none; display: block; }
.controls { display: flex; gap: 10px; align-items: center; margin: 6px 0; font-size: 13px; }
.controls input[type=range] { flex: 1; }
.controls button { min-width: 84px; }
.hint { font-size: 12px; color: #666; margin: 2px 0; }
#replay-error { color: #b00; font-weight: bold; }
table { border-collapse: collapse; font-size: 12.5px; background: #fff; }
th, td { border: 1px solid #ddd; padding: 3px 6px; text-align: left; vertical-align: top; }
table.summary { width: 100%; }
table.summary th .m { font-weight: normal; color: #666; font-size: 11.5px; margin-top: 1px; }
table.summary td.v { min-width: 150px; font-variant-numeric: tabular-nums; }
.ok { color: #070; font-weight: bold; }
.bad { color: #b00; font-weight: bold; }
.swatch { display: inline-block; width: 10px; height: 10px; margin-right: 5px; border-radius: 2px; }
figure { margin: 14px 0; background: #fff; border: 1px solid #ddd; padding: 8px; }
figure h3 { font-size: 15px; margin: 0 0 4px; }
figure svg { max-width: 100%; height: auto; display: block; }
figcaption { font-size: 12.5px; color: #555; margin-top: 4px; }
ul.diag { font-size: 12.5px; color: #555; }
"#;

/// The replay's script: reads `#replay-data`, draws on `#replay` (module docs).
const SCRIPT: &str = r#"
(function () {
  'use strict';
  var body = document.body;
  function fail(e) {
    var msg = (e && e.message) ? e.message : String(e);
    body.dataset.replay = 'error';
    body.dataset.replayError = msg;
    var p = document.getElementById('replay-error');
    if (p) { p.textContent = 'Replay error: ' + msg; }
  }
  window.addEventListener('error', function (ev) { fail(ev.error || ev.message); });

  function sub(a, b) { return [a[0] - b[0], a[1] - b[1], a[2] - b[2]]; }
  function add(a, b) { return [a[0] + b[0], a[1] + b[1], a[2] + b[2]]; }
  function mul(a, s) { return [a[0] * s, a[1] * s, a[2] * s]; }
  function dot(a, b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
  function cross(a, b) { return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]; }
  function norm(a) { var n = Math.sqrt(dot(a, a)) || 1; return [a[0] / n, a[1] / n, a[2] / n]; }
  // Rotation matrix (rows) of the unit quaternion w, x, y, z.
  function quatMat(w, x, y, z) {
    return [
      [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
      [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
      [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]
    ];
  }
  function rot(R, v) { return [dot(R[0], v), dot(R[1], v), dot(R[2], v)]; }

  // Meshes in the shape frame: vertices, and faces (vertex indices, outward normal, edged).
  function boxMesh(s) {
    var hx = s[0] / 2, hy = s[1] / 2, hz = s[2] / 2, v = [];
    for (var i = 0; i < 8; i++) { v.push([(i & 1) ? hx : -hx, (i & 2) ? hy : -hy, (i & 4) ? hz : -hz]); }
    var f = [
      { i: [0, 2, 6, 4], n: [-1, 0, 0] }, { i: [1, 5, 7, 3], n: [1, 0, 0] },
      { i: [0, 4, 5, 1], n: [0, -1, 0] }, { i: [2, 3, 7, 6], n: [0, 1, 0] },
      { i: [0, 1, 3, 2], n: [0, 0, -1] }, { i: [4, 6, 7, 5], n: [0, 0, 1] }
    ];
    f.forEach(function (x) { x.edge = true; });
    return { v: v, f: f };
  }
  function cylMesh(r, l, seg) {
    var v = [], f = [], top = [], bot = [];
    for (var k = 0; k < seg; k++) {
      var a = 2 * Math.PI * k / seg;
      v.push([r * Math.cos(a), r * Math.sin(a), -l / 2]);
      v.push([r * Math.cos(a), r * Math.sin(a), l / 2]);
    }
    for (k = 0; k < seg; k++) {
      var k2 = (k + 1) % seg, am = 2 * Math.PI * (k + 0.5) / seg;
      f.push({ i: [2 * k, 2 * k2, 2 * k2 + 1, 2 * k + 1], n: [Math.cos(am), Math.sin(am), 0], edge: false });
      bot.push(2 * (seg - 1 - k));
      top.push(2 * k + 1);
    }
    f.push({ i: top, n: [0, 0, 1], edge: true });
    f.push({ i: bot, n: [0, 0, -1], edge: true });
    return { v: v, f: f };
  }
  function sphMesh(r, nlat, nlon) {
    var v = [], f = [];
    for (var i = 0; i <= nlat; i++) {
      var th = Math.PI * i / nlat;
      for (var j = 0; j < nlon; j++) {
        var ph = 2 * Math.PI * j / nlon;
        v.push([r * Math.sin(th) * Math.cos(ph), r * Math.sin(th) * Math.sin(ph), r * Math.cos(th)]);
      }
    }
    for (i = 0; i < nlat; i++) {
      for (j = 0; j < nlon; j++) {
        var j2 = (j + 1) % nlon, thm = Math.PI * (i + 0.5) / nlat, phm = 2 * Math.PI * (j + 0.5) / nlon;
        f.push({
          i: [i * nlon + j, (i + 1) * nlon + j, (i + 1) * nlon + j2, i * nlon + j2],
          n: [Math.sin(thm) * Math.cos(phm), Math.sin(thm) * Math.sin(phm), Math.cos(thm)], edge: false
        });
      }
    }
    return { v: v, f: f };
  }
  function meshOf(s) {
    if (s.kind === 'box') { return boxMesh(s.size); }
    if (s.kind === 'cyl') { return cylMesh(s.r, s.l, 18); }
    if (s.kind === 'sph') { return sphMesh(s.r, 8, 14); }
    throw new Error('unknown shape kind ' + s.kind);
  }

  function main() {
    var D = JSON.parse(document.getElementById('replay-data').textContent);
    var canvas = document.getElementById('replay');
    var ctx = canvas.getContext('2d');
    if (!ctx) { throw new Error('no 2D canvas context'); }
    var slider = document.getElementById('replay-slider');
    var playBtn = document.getElementById('replay-play');
    var timeLabel = document.getElementById('replay-time');
    var speedSel = document.getElementById('replay-speed');
    var dpr = window.devicePixelRatio || 1;
    var W = canvas.width, H = canvas.height;
    canvas.style.width = W + 'px';
    canvas.style.height = H + 'px';
    canvas.width = Math.round(W * dpr);
    canvas.height = Math.round(H * dpr);
    var nFrames = D.t.length;
    var shapes = D.shapes.map(function (s) { return { mesh: meshOf(s), color: D.robots[s.robot].color }; });
    var objMesh = meshOf(D.object), objColor = [222, 170, 60];

    function placed(mesh, pose) {
      var R = quatMat(pose[3], pose[4], pose[5], pose[6]), p = [pose[0], pose[1], pose[2]];
      return { R: R, v: mesh.v.map(function (x) { return add(rot(R, x), p); }) };
    }
    function eachShape(k, fn) {
      var P = D.poses[k];
      shapes.forEach(function (s, j) { fn(s.mesh, P.slice(7 * j, 7 * j + 7), s.color); });
      fn(objMesh, D.objectPoses[k], objColor);
    }

    // The initial view: the scene's bounding sphere at frame 0, seen from the front right.
    var lo = [Infinity, Infinity, Infinity], hi = [-Infinity, -Infinity, -Infinity];
    if (nFrames > 0) {
      eachShape(0, function (mesh, pose) {
        placed(mesh, pose).v.forEach(function (x) {
          for (var c = 0; c < 3; c++) { lo[c] = Math.min(lo[c], x[c]); hi[c] = Math.max(hi[c], x[c]); }
        });
      });
    }
    if (!(lo[0] <= hi[0])) { lo = [-1, -1, 0]; hi = [1, 1, 1]; }
    var centre = mul(add(lo, hi), 0.5), radius = Math.max(0.2, 0.5 * Math.sqrt(dot(sub(hi, lo), sub(hi, lo))));
    var fov = 40 * Math.PI / 180;
    var home = { target: centre, yaw: -1.15, pitch: 0.42, dist: 0.8 * radius / Math.sin(fov / 2) };
    var view = { target: home.target, yaw: home.yaw, pitch: home.pitch, dist: home.dist };

    function camera() {
      var cp = Math.cos(view.pitch), sp = Math.sin(view.pitch);
      var eye = add(view.target, [view.dist * cp * Math.cos(view.yaw), view.dist * cp * Math.sin(view.yaw), view.dist * sp]);
      var f = norm(sub(view.target, eye)), r = norm(cross(f, [0, 0, 1])), u = cross(r, f);
      return { eye: eye, f: f, r: r, u: u, focal: 0.5 * H / Math.tan(fov / 2), light: norm(add(add(mul(f, -1), mul(u, 0.8)), mul(r, -0.5))) };
    }
    function project(cam, x) {
      var d = sub(x, cam.eye), z = dot(d, cam.f);
      if (z < 0.02) { return null; }
      return [W / 2 + cam.focal * dot(d, cam.r) / z, H / 2 - cam.focal * dot(d, cam.u) / z, z];
    }
    function rgb(c, s) {
      return 'rgb(' + Math.round(Math.min(255, c[0] * s)) + ',' + Math.round(Math.min(255, c[1] * s)) + ',' + Math.round(Math.min(255, c[2] * s)) + ')';
    }
    function segment(cam, a, b, style, width) {
      var pa = project(cam, a), pb = project(cam, b);
      if (!pa || !pb) { return; }
      ctx.strokeStyle = style; ctx.lineWidth = width;
      ctx.beginPath(); ctx.moveTo(pa[0], pa[1]); ctx.lineTo(pb[0], pb[1]); ctx.stroke();
    }
    function arrow(cam, a, b, style) {
      var pa = project(cam, a), pb = project(cam, b);
      if (!pa || !pb) { return; }
      var dx = pb[0] - pa[0], dy = pb[1] - pa[1], len = Math.sqrt(dx * dx + dy * dy);
      ctx.strokeStyle = style; ctx.fillStyle = style; ctx.lineWidth = 3;
      ctx.beginPath(); ctx.moveTo(pa[0], pa[1]); ctx.lineTo(pb[0], pb[1]); ctx.stroke();
      ctx.beginPath(); ctx.arc(pa[0], pa[1], 3.5, 0, 2 * Math.PI); ctx.fill();
      if (len > 4) {
        var ux = dx / len, uy = dy / len, h = Math.min(12, 0.5 * len);
        ctx.beginPath(); ctx.moveTo(pb[0], pb[1]);
        ctx.lineTo(pb[0] - h * ux + 0.5 * h * uy, pb[1] - h * uy - 0.5 * h * ux);
        ctx.lineTo(pb[0] - h * ux - 0.5 * h * uy, pb[1] - h * uy + 0.5 * h * ux);
        ctx.closePath(); ctx.fill();
      }
    }

    function draw(k) {
      ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
      ctx.fillStyle = '#f4f6f8';
      ctx.fillRect(0, 0, W, H);
      var cam = camera();
      if (D.ground !== null) {
        var g = D.ground, step = 0.1, n = Math.ceil((radius + 0.5) / step);
        for (var i = -n; i <= n; i++) {
          for (var j = -n; j < n; j++) {
            var x = centre[0] + i * step, y0 = centre[1] + j * step, y = centre[1] + i * step, x0 = centre[0] + j * step;
            var style = (i === 0) ? 'rgba(110,110,110,0.55)' : 'rgba(150,150,150,0.35)';
            segment(cam, [x, y0, g], [x, y0 + step, g], style, 1);
            segment(cam, [x0, y, g], [x0 + step, y, g], style, 1);
          }
        }
      }
      var origin = [0, 0, D.ground !== null ? D.ground : 0];
      segment(cam, origin, add(origin, [0.15, 0, 0]), 'rgb(220,40,40)', 2);
      segment(cam, origin, add(origin, [0, 0.15, 0]), 'rgb(40,170,40)', 2);
      segment(cam, origin, add(origin, [0, 0, 0.15]), 'rgb(40,80,220)', 2);
      var polys = [];
      if (nFrames > 0) {
        eachShape(k, function (mesh, pose, color) {
          var m = placed(mesh, pose);
          mesh.f.forEach(function (face) {
            var n = rot(m.R, face.n), c = [0, 0, 0];
            face.i.forEach(function (vi) { c = add(c, m.v[vi]); });
            c = mul(c, 1 / face.i.length);
            if (dot(n, sub(cam.eye, c)) <= 0) { return; }
            var pts = [];
            for (var q = 0; q < face.i.length; q++) {
              var p = project(cam, m.v[face.i[q]]);
              if (!p) { return; }
              pts.push(p);
            }
            var shade = 0.45 + 0.6 * Math.max(0, dot(n, cam.light));
            polys.push({ pts: pts, depth: dot(sub(c, cam.eye), cam.f), fill: rgb(color, shade), edge: face.edge });
          });
        });
      }
      polys.sort(function (a, b) { return b.depth - a.depth; });
      polys.forEach(function (p) {
        ctx.beginPath();
        ctx.moveTo(p.pts[0][0], p.pts[0][1]);
        for (var q = 1; q < p.pts.length; q++) { ctx.lineTo(p.pts[q][0], p.pts[q][1]); }
        ctx.closePath();
        ctx.fillStyle = p.fill;
        ctx.fill();
        ctx.strokeStyle = p.edge ? 'rgba(0,0,0,0.35)' : p.fill;
        ctx.lineWidth = p.edge ? 0.8 : 0.6;
        ctx.stroke();
      });
      if (nFrames > 0) {
        var G = D.grips[k];
        D.robots.forEach(function (r, i) {
          var p = [G[6 * i], G[6 * i + 1], G[6 * i + 2]], f = [G[6 * i + 3], G[6 * i + 4], G[6 * i + 5]];
          arrow(cam, p, add(p, mul(f, D.forceScale)), rgb(r.color, 0.6));
        });
      }
      ctx.fillStyle = '#222';
      ctx.font = '13px sans-serif';
      ctx.fillText(nFrames > 0 ? ('t = ' + D.t[k].toFixed(3) + ' s') : 'no frame recorded', 10, 20);
    }

    var frame = 0, playing = false, simT = 0, lastWall = null;
    function setFrame(k) {
      frame = Math.max(0, Math.min(nFrames - 1, k));
      slider.value = String(frame);
      timeLabel.textContent = nFrames > 0 ? ('t = ' + D.t[frame].toFixed(3) + ' s') : '';
      draw(frame);
    }
    function pause() { playing = false; playBtn.textContent = '\u25B6 Play'; }
    function tick(now) {
      if (!playing) { return; }
      if (lastWall !== null) { simT += (now - lastWall) / 1000 * Number(speedSel.value); }
      lastWall = now;
      var k = frame;
      while (k + 1 < nFrames && D.t[k + 1] <= simT) { k++; }
      if (k !== frame) { setFrame(k); }
      if (k >= nFrames - 1) { pause(); return; }
      requestAnimationFrame(tick);
    }
    playBtn.addEventListener('click', function () {
      if (playing) { pause(); return; }
      if (nFrames < 2) { return; }
      if (frame >= nFrames - 1) { setFrame(0); }
      simT = D.t[frame]; lastWall = null; playing = true;
      playBtn.textContent = '\u275A\u275A Pause';
      requestAnimationFrame(tick);
    });
    slider.max = String(Math.max(0, nFrames - 1));
    slider.addEventListener('input', function () { pause(); setFrame(Number(slider.value)); });

    var drag = null;
    canvas.addEventListener('pointerdown', function (e) {
      drag = { x: e.clientX, y: e.clientY };
      canvas.setPointerCapture(e.pointerId);
      canvas.style.cursor = 'grabbing';
    });
    canvas.addEventListener('pointermove', function (e) {
      if (!drag) { return; }
      view.yaw -= 0.008 * (e.clientX - drag.x);
      view.pitch = Math.max(-1.45, Math.min(1.45, view.pitch + 0.008 * (e.clientY - drag.y)));
      drag = { x: e.clientX, y: e.clientY };
      draw(frame);
    });
    function endDrag() { drag = null; canvas.style.cursor = 'grab'; }
    canvas.addEventListener('pointerup', endDrag);
    canvas.addEventListener('pointercancel', endDrag);
    canvas.addEventListener('wheel', function (e) {
      e.preventDefault();
      view.dist = Math.max(0.05 * home.dist, Math.min(20 * home.dist, view.dist * Math.exp(0.0015 * e.deltaY)));
      draw(frame);
    }, { passive: false });
    canvas.addEventListener('dblclick', function () {
      view = { target: home.target, yaw: home.yaw, pitch: home.pitch, dist: home.dist };
      draw(frame);
    });

    // A view and time from the URL's fragment, e.g. `#t=1.2&yaw=-1.57&pitch=0.3&zoom=1.5`.
    var start = 0;
    (window.location.hash || '').replace(/^#/, '').split('&').forEach(function (kv) {
      var p = kv.split('='), x = Number(p[1]);
      if (p.length !== 2 || !isFinite(x)) { return; }
      if (p[0] === 'yaw') { view.yaw = x; }
      if (p[0] === 'pitch') { view.pitch = Math.max(-1.45, Math.min(1.45, x)); }
      if (p[0] === 'zoom' && x > 0) { view.dist = home.dist / x; }
      if (p[0] === 't') { while (start + 1 < nFrames && D.t[start + 1] <= x) { start++; } }
    });
    setFrame(start);
    // For headless checks: how many canvas pixels are coloured (arms, object, arrows).
    try {
      var img = ctx.getImageData(0, 0, canvas.width, canvas.height).data, coloured = 0;
      for (var i = 0; i < img.length; i += 4) {
        var mx = Math.max(img[i], img[i + 1], img[i + 2]), mn = Math.min(img[i], img[i + 1], img[i + 2]);
        if (mx - mn > 40) { coloured++; }
      }
      body.dataset.replayColoured = String(coloured);
      body.dataset.replayPixels = String(canvas.width * canvas.height);
    } catch (e) { /* a tainted canvas cannot be read: the drawing still stands */ }
    body.dataset.replay = 'drawn';
  }

  try { main(); } catch (e) { fail(e); }
})();
"#;

/// The whole page for the run `out` of `config` with its summary and plots (module docs).
///
/// Errors: [`OutputError::Records`] / [`OutputError::Robot`] when the records do not match
/// the configuration (joint counts, robots).
pub fn report_html(
    config: &RunConfig,
    out: &RunOutput,
    summary: &Summary,
    plots: &[Plot],
) -> Result<String, OutputError> {
    check_records(&out.records)?;
    let (data, notes) = replay_json(config, out)?;
    let mut html = String::with_capacity(64 * 1024 + data.len());
    let title = format!("loadshare: {}", config.name);
    let _ = write!(
        html,
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n<title>{}</title>\n<style>{STYLE}</style>\n</head>\n<body data-replay=\"pending\">\n",
        esc(&title)
    );
    let robots = config
        .robots
        .iter()
        .map(|r| r.name.as_str())
        .collect::<Vec<_>>()
        .join(", ");
    let _ = write!(
        html,
        "<header><h1>{}</h1><p>{} · {} robots ({}) · method {} · {} s simulated in {} s</p></header>\n<main>\n",
        esc(&title),
        match &out.status {
            RunStatus::Completed => "<span class=\"ok\">completed</span>".to_string(),
            s => format!("<span class=\"bad\">{}</span>", s.name()),
        },
        config.robots.len(),
        esc(&robots),
        esc(config.method.name()),
        sig(summary.simulated_time, 4),
        sig(summary.wall_time, 3)
    );
    // Replay and summary side by side.
    html.push_str("<div class=\"top\">\n<section><h2>Replay</h2>\n<canvas id=\"replay\" width=\"780\" height=\"540\"></canvas>\n");
    html.push_str("<div class=\"controls\"><button id=\"replay-play\" type=\"button\">&#9654; Play</button><input id=\"replay-slider\" type=\"range\" min=\"0\" max=\"0\" value=\"0\" step=\"1\"><span id=\"replay-time\"></span><label>speed <select id=\"replay-speed\"><option value=\"0.1\">0.1×</option><option value=\"0.25\">0.25×</option><option value=\"0.5\">0.5×</option><option value=\"1\" selected>1×</option><option value=\"2\">2×</option></select></label></div>\n");
    let legend: Vec<String> = config
        .robots
        .iter()
        .enumerate()
        .map(|(i, r)| {
            let (cr, cg, cb) = robot_color(i);
            format!(
                "<span class=\"swatch\" style=\"background:rgb({cr},{cg},{cb})\"></span>{}",
                esc(&r.name)
            )
        })
        .collect();
    let _ = writeln!(
        html,
        "<p class=\"hint\">{} · <span class=\"swatch\" style=\"background:rgb(222,170,60)\"></span>object · arrows: measured force of each robot on the object at its grip, 10 cm = {} N · drag: orbit, wheel: zoom, double-click: reset view · {} frames every {} ms</p>",
        legend.join(" "),
        sig(notes.force_per_10cm, 3),
        notes.frames,
        sig(1e3 * REPLAY_PERIOD.max(out.records.dt), 3)
    );
    html.push_str("<p id=\"replay-error\"></p>\n</section>\n<section><h2>Summary</h2>\n");
    summary_table(&mut html, config, summary);
    html.push_str("</section>\n</div>\n");
    // Plots.
    html.push_str("<section id=\"plots\"><h2>Plots</h2>\n");
    for p in plots {
        let _ = writeln!(
            html,
            "<figure id=\"{}\"><h3>{}</h3>\n{}\n<figcaption>{} (<code>{}</code>)</figcaption></figure>",
            esc(&p.file),
            esc(&p.title),
            inline_svg(&p.svg),
            esc(&p.caption),
            esc(&p.file)
        );
    }
    html.push_str("</section>\n");
    scenario_section(&mut html, config);
    let mut diagnostics: Vec<String> = out.records.diagnostics.clone();
    for rc in &config.robots {
        for d in &rc.model.diagnostics {
            diagnostics.push(format!(
                "robot `{}`, `{}`: {}",
                rc.name, d.element, d.message
            ));
        }
    }
    if notes.meshes_skipped > 0 {
        diagnostics.push(format!(
            "replay: {} mesh collision shape(s) not drawn (only boxes, cylinders and spheres are)",
            notes.meshes_skipped
        ));
    }
    if notes.frames_skipped > 0 {
        diagnostics.push(format!(
            "replay: {} frame(s) with non-finite values left out",
            notes.frames_skipped
        ));
    }
    if !diagnostics.is_empty() {
        html.push_str("<section id=\"diagnostics\"><h2>Diagnostics</h2><ul class=\"diag\">\n");
        for d in &diagnostics {
            let _ = writeln!(html, "<li>{}</li>", esc(d));
        }
        html.push_str("</ul></section>\n");
    }
    html.push_str("</main>\n<script type=\"application/json\" id=\"replay-data\">");
    html.push_str(&data);
    html.push_str("</script>\n<script>");
    html.push_str(SCRIPT);
    html.push_str("</script>\n</body>\n</html>\n");
    Ok(html)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantised_numbers() {
        let q = |x: f64| {
            let mut s = String::new();
            push_q(&mut s, x);
            s
        };
        assert_eq!(q(0.123456789), "0.12346");
        assert_eq!(q(-1.0), "-1");
        assert_eq!(q(1e-12), "0");
        assert_eq!(q(f64::NAN), "0");
        assert_eq!(q(1.23456e-5), "1.2346e-5");
        // Every form is a JSON number.
        for x in [0.123456789, 1.23456e-5, 98765.4321, -3.5e10] {
            let s = q(x);
            let v: f64 = serde_json::from_str(&s).unwrap();
            // 5 significant digits: relative rounding error ≤ 5e-5.
            assert!((v - x).abs() <= 5e-5 * x.abs(), "{x} → {s}");
        }
    }

    #[test]
    fn escaping_and_sig() {
        assert_eq!(
            esc("<a href=\"x\">&'"),
            "&lt;a href=&quot;x&quot;&gt;&amp;&#39;"
        );
        assert_eq!(sig(0.0123456, 3), "0.0123");
        assert_eq!(sig(0.3, 4), "0.3");
        assert_eq!(sig(2000.0, 4), "2000");
        assert_eq!(sig(1234.4, 3), "1234");
        assert_eq!(sig(1.5e-7, 2), "1.5e-7");
        assert_eq!(inline_svg("<?xml version=\"1.0\"?>\n<svg/>"), "<svg/>");
    }
}
