//! `report.html`: one self-contained page per run, readable offline (no network, no external
//! script, style sheet or font: everything is inline).
//!
//! It holds
//! * the summary table, each figure with its meaning ([`crate::summary::FIGURES`]);
//! * the scenario (robots, object, settings);
//! * the plots of [`crate::plots`], their SVG embedded;
//! * a 3D replay of the run drawn by the page's own small script on a 2D `<canvas>`
//!   (perspective projection, painter's ordering): every arm from its URDF collision boxes,
//!   cylinders, spheres and meshes (`Model::collisions`; a mesh as the convex hull the world
//!   simulates, at most 2000 triangles a shape; visual meshes are not drawn), placed by forward
//!   kinematics of the recorded joint positions and the robot's base,
//!   `oM_shape = base · oM_joint(q) · Collision::placement`; the object's shape at its
//!   simulated pose; and an arrow per grip for the measured force the robot applies on the
//!   object (grasp joint reading). Play/pause, a time slider, drag to orbit, wheel to zoom,
//!   double-click to reset the view; the URL fragment may set the first view and time,
//!   `report.html#t=1.2&yaw=-1.57&pitch=0.3&zoom=1.5` (s, rad, rad, × the initial zoom).
//!
//! The replay keeps a frame every [`REPLAY_PERIOD`] s (at most [`MAX_REPLAY_FRAMES`]) and writes its numbers with
//! [`REPLAY_DIGITS`] significant digits, which keeps the file small (a 10 s two-arm run is a
//! few hundred kB). When its script has drawn the first frame it sets
//! `document.body.dataset.replay = "drawn"` (and `data-replay-coloured` to the number of
//! coloured canvas pixels); on a script error `data-replay="error"` and
//! `data-replay-error` the message, so a headless browser's dumped DOM tells whether the
//! replay works.

use std::fmt::Write as _;

use loadshare_dynamics::{Data, Geometry, forward_kinematics};
use loadshare_world::World;
use nalgebra::Vector3;

use loadshare_numfmt::significant;

use crate::artifact::{OutputError, check_records};
use crate::plots::{Plot, robot_color};
use crate::records::{InternalNorms, RunOutput, RunStatus};
use crate::scenario::CellSpec;
use crate::summary::{self, Figure, Summary};

/// Time between two replay frames (s), unless the run is longer than [`MAX_REPLAY_FRAMES`]
/// of them.
pub const REPLAY_PERIOD: f64 = 0.02;
/// Most frames a replay holds (100 s at [`REPLAY_PERIOD`]): a longer run's frames are further
/// apart, so the page stays a few MB whatever the run's length.
pub const MAX_REPLAY_FRAMES: usize = 5000;

/// Records between two replay frames of `r`: [`REPLAY_PERIOD`] over the record period, and at
/// most [`MAX_REPLAY_FRAMES`] frames.
fn replay_stride(r: &crate::records::Records) -> usize {
    let by_period = ((REPLAY_PERIOD / r.record_period()).round() as usize).max(1);
    by_period.max(r.len().div_ceil(MAX_REPLAY_FRAMES))
}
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

/// Appends `x` rounded to [`REPLAY_DIGITS`] significant digits as a compact JSON number: the
/// shortest text of the rounded value, plain from 1e-4 up to 1e9 in magnitude, `1.2346e-5`
/// outside, and `0` below 1e-9 or when not finite (nanometres and nanonewtons are invisible in
/// the replay). This is data for the page's script, not text for people: it must parse as JSON
/// and be short, so it is not [`significant`] (which pads scientific notation to its digits and
/// writes `inf`).
fn push_rounded_json(out: &mut String, x: f64) {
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

/// Appends `item` to a comma-separated list being built in `out`.
fn push_listed(out: &mut String, item: &str) {
    if !out.is_empty() {
        out.push(',');
    }
    out.push_str(item);
}

fn push_array(out: &mut String, xs: &[f64]) {
    out.push('[');
    for (i, &x) in xs.iter().enumerate() {
        if i > 0 {
            out.push(',');
        }
        push_rounded_json(out, x);
    }
    out.push(']');
}

/// A JSON string literal.
fn push_str(out: &mut String, s: &str) {
    out.push_str(&serde_json::Value::from(s).to_string());
}

fn push_shape(out: &mut String, g: &Geometry, look: Look) -> bool {
    match g {
        Geometry::Box { size } => {
            out.push_str("\"kind\":\"box\",\"size\":");
            push_array(out, size.as_slice());
        }
        Geometry::Cylinder { radius, length } => {
            out.push_str("\"kind\":\"cyl\",\"r\":");
            push_rounded_json(out, *radius);
            out.push_str(",\"l\":");
            push_rounded_json(out, *length);
        }
        Geometry::Sphere { radius } => {
            out.push_str("\"kind\":\"sph\",\"r\":");
            push_rounded_json(out, *radius);
        }
        Geometry::Mesh {
            scale,
            resolved: Some(path),
            ..
        } => {
            let mesh = match look {
                // The convex hull the world simulates (by default).
                Look::Collision => loadshare_world::mesh_hull(path, scale),
                // The mesh itself, simplified to the budget.
                Look::Visual => loadshare_world::read_mesh(path, scale)
                    .and_then(|m| loadshare_world::simplified(&m, REPLAY_MESH_TRIANGLES)),
            };
            let Ok(mesh) = mesh else {
                return false;
            };
            if mesh.triangles.len() > REPLAY_MESH_TRIANGLES {
                return false;
            }
            // A mirroring scale turns the file's outward winding inward: turn it back.
            let mirrored = scale.x * scale.y * scale.z < 0.0;
            out.push_str("\"kind\":\"tri\",\"v\":");
            let flat: Vec<f64> = mesh.vertices.iter().flat_map(|v| [v.x, v.y, v.z]).collect();
            push_array(out, &flat);
            out.push_str(",\"f\":[");
            for (k, t) in mesh.triangles.iter().enumerate() {
                if k > 0 {
                    out.push(',');
                }
                if mirrored {
                    let _ = write!(out, "{},{},{}", t[0], t[2], t[1]);
                } else {
                    let _ = write!(out, "{},{},{}", t[0], t[1], t[2]);
                }
            }
            out.push(']');
        }
        Geometry::Mesh { resolved: None, .. } => return false,
    }
    true
}

/// Which geometry of a link a replay shape is: a `<visual>` (drawn as the file has it,
/// simplified) or a `<collision>` (as the world simulates it: a mesh's convex hull).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Look {
    Visual,
    Collision,
}

/// Most triangles of one mesh shape drawn by the replay: a visual mesh past it is simplified
/// to it (`loadshare_world::simplified`), a collision mesh is drawn as its convex hull (a
/// hull of a published arm's link has a few hundred). A shape that cannot be brought within
/// it is not drawn (and counted).
const REPLAY_MESH_TRIANGLES: usize = 2000;

/// What the replay data could not show.
#[derive(Default)]
struct ReplayNotes {
    meshes_skipped: usize,
    frames_skipped: usize,
    frames: usize,
    /// Force scale of the arrows (m per N) and the force drawn 10 cm long (N).
    force_per_10cm: f64,
    /// Shapes drawn in their URDF material's colour.
    urdf_coloured: usize,
}

/// The replay's data as a JSON text, read by the page script (`assets/report/report.js`):
/// `robots` `[{name, color: [r, g, b]}]`; `shapes` `[{robot, kind, …, color?}]` (each link's
/// `<visual>`s, or its `<collision>`s when no visual can be drawn; `color` the URDF material's,
/// else the robot's; `box` with `size`,
/// `cyl` with `r` and `l`, `sph` with `r`; m, in the shape frame); `object` (one shape);
/// `ground` (z, m, or `null`); `gripRobots` (the robot of each grip); `forceScale` (m per N of
/// the arrows); `t` (s, one per frame);
/// per frame `poses` (7 numbers per shape: world position, then quaternion `w, x, y, z`),
/// `objectPoses` (the same for the object), `grips` (6 per grip: grip point, then the
/// measured force on the object, N), world axes, and `pads` (4 per friction pad: its measured
/// centre of pressure, world, then its friction margin's share of μ f_n, 0 at the cone's edge,
/// −1 without contact; empty without pads) and `padPoints` (4 per measured contact point of
/// any pad: its position, world, then its pad's share). A pad's shape has `pad`, its index
/// there.
fn replay_json(config: &CellSpec, out: &RunOutput) -> Result<(String, ReplayNotes), OutputError> {
    let r = &out.records;
    let n = r.len();
    let l = config.arms().len();
    if r.robots.len() != l {
        return Err(OutputError::Records(format!(
            "{} recorded robots for {l} configured",
            r.robots.len()
        )));
    }
    for (i, rc) in config.arms().iter().enumerate() {
        if r.arms[i].n != rc.model().nv() {
            return Err(OutputError::Robot {
                robot: rc.name().to_string(),
                message: format!(
                    "{} recorded joints, the model has {}",
                    r.arms[i].n,
                    rc.model().nv()
                ),
            });
        }
    }
    let mut notes = ReplayNotes::default();
    let mut js_shapes = String::new();
    // Records are `record_period` apart (`dt`, or `dt × stride` for a long run's decimated
    // history).
    let stride = replay_stride(r);
    // The first record, then every `stride`-th record's end (t = multiples of the period from
    // the start), then the last record.
    let mut ticks: Vec<usize> = (0..n)
        .filter(|&k| k == 0 || (k + 1) % stride == 0 || k + 1 == n)
        .collect();
    ticks.dedup();

    let mut js = String::new();
    js.push_str("{\"robots\":[");
    for (i, rc) in config.arms().iter().enumerate() {
        if i > 0 {
            js.push(',');
        }
        let (cr, cg, cb) = robot_color(i);
        js.push_str("{\"name\":");
        push_str(&mut js, rc.name());
        let _ = write!(js, ",\"color\":[{cr},{cg},{cb}]}}");
    }
    // The robot of each grip (grips robot by robot, as `grips` below).
    js.push_str("],\"gripRobots\":[");
    let grip_robots: Vec<String> = config
        .arms()
        .iter()
        .enumerate()
        .flat_map(|(i, rc)| rc.grips().iter().map(move |_| i.to_string()))
        .collect();
    js.push_str(&grip_robots.join(","));
    js.push_str("],\"shapes\":[");
    // The drawable shapes, robot by robot, link by link: the link's `<visual>`s when one of
    // them can be drawn, else its `<collision>`s; each with the joint carrying it and its
    // placement there.
    let mut shapes: Vec<(usize, Option<usize>, loadshare_dynamics::Placement)> = Vec::new();
    for (i, rc) in config.arms().iter().enumerate() {
        let model = rc.model();
        for link in &model.links {
            let mut drawn = String::new();
            let mut placed = Vec::new();
            for v in model.visuals.iter().filter(|v| v.link == link.name) {
                let mut s = String::new();
                if push_shape(&mut s, &v.geometry, Look::Visual) {
                    if let Some([r, g, b, _]) = v.rgba {
                        notes.urdf_coloured += 1;
                        let c = |x: f64| (255.0 * x).round() as u8;
                        let _ = write!(s, ",\"color\":[{},{},{}]", c(r), c(g), c(b));
                    }
                    push_listed(&mut drawn, &format!("{{\"robot\":{i},{s}}}"));
                    placed.push((i, v.parent_joint, v.placement));
                } else {
                    notes.meshes_skipped += 1;
                }
            }
            if placed.is_empty() {
                for c in model.collisions.iter().filter(|c| c.link == link.name) {
                    let mut s = String::new();
                    if push_shape(&mut s, &c.geometry, Look::Collision) {
                        push_listed(&mut drawn, &format!("{{\"robot\":{i},{s}}}"));
                        placed.push((i, c.parent_joint, c.placement));
                    } else {
                        notes.meshes_skipped += 1;
                    }
                }
            }
            if !drawn.is_empty() {
                push_listed(&mut js_shapes, &drawn);
                shapes.extend(placed);
            }
        }
    }
    // Friction pads (issue #16): the world's thin box behind each pad's face (the grip frame,
    // z into the object), coloured by the page per frame from its friction margin.
    let mut pads: Vec<(usize, Option<usize>, loadshare_dynamics::Placement, f64)> = Vec::new();
    for (i, rc) in config.arms().iter().enumerate() {
        for g in rc.grips() {
            let (Some(pad), Some(frame)) = (g.pad(), rc.model().frame(g.frame())) else {
                continue;
            };
            let behind = loadshare_dynamics::Placement {
                rotation: nalgebra::Matrix3::identity(),
                translation: Vector3::new(0.0, 0.0, -0.5 * pad.thickness),
            };
            let mut s = format!("{{\"robot\":{i},\"pad\":{},", pads.len());
            let _ = push_shape(
                &mut s,
                &Geometry::Box {
                    size: Vector3::new(pad.size[0], pad.size[1], pad.thickness),
                },
                Look::Collision,
            );
            s.push('}');
            push_listed(&mut js_shapes, &s);
            shapes.push((i, frame.parent_joint, frame.placement.compose(&behind)));
            pads.push((i, frame.parent_joint, frame.placement, pad.mu));
        }
    }
    js.push_str(&js_shapes);
    js.push_str("],\"object\":{");
    // The object is never a mesh (`Object::new` refuses one).
    let _ = push_shape(&mut js, config.object().shape(), Look::Collision);
    js.push_str("},\"ground\":");
    match config.ground() {
        Some(z) if z.is_finite() => push_rounded_json(&mut js, z),
        _ => js.push_str("null"),
    }

    // Frames: poses of every shape, of the object, grip points and forces.
    let mut data: Vec<Data> = config
        .arms()
        .iter()
        .map(|rc| Data::new(rc.model()))
        .collect();
    let mut times = Vec::with_capacity(ticks.len());
    let mut poses = String::new();
    let mut object_poses = String::new();
    let mut grips = String::new();
    let mut frame = Vec::with_capacity(7 * shapes.len());
    let mut grip_frame = Vec::with_capacity(6 * l);
    let mut pad_frame = Vec::with_capacity(4 * pads.len());
    let mut pad_states = String::new();
    let mut point_frame = Vec::new();
    let mut pad_points = String::new();
    let mut max_force: f64 = 0.0;
    let mut scene_radius: f64 = 0.2;
    for &k in &ticks {
        frame.clear();
        for (i, rc) in config.arms().iter().enumerate() {
            let a = &r.arms[i];
            forward_kinematics(rc.model(), &mut data[i], a.row(&a.q, k)).map_err(|e| {
                OutputError::Robot {
                    robot: rc.name().to_string(),
                    message: format!("forward kinematics at tick {k}: {e}"),
                }
            })?;
        }
        for (i, parent_joint, placement) in &shapes {
            let rc = &config.arms()[*i];
            let m = match parent_joint {
                Some(j) => rc
                    .base()
                    .compose(&data[*i].world_from_joint[*j])
                    .compose(placement),
                None => rc.base().compose(placement),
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
        for (i, g) in config.arms().iter().flat_map(|rc| rc.grips()).enumerate() {
            let p: Vector3<f64> = o.sim_position + rot * g.grip_in_object().translation;
            let f = r.grasp(k, i).measured.fixed_rows::<3>(0).into_owned();
            grip_frame.extend_from_slice(p.as_slice());
            grip_frame.extend_from_slice(f.as_slice());
        }
        // Per pad: the measured centre of pressure (world) and the friction margin's share of
        // μ f_n, `1 − ‖f_t‖ / (μ f_n)` (0 at the cone's edge; −1 without pressure).
        pad_frame.clear();
        point_frame.clear();
        let pad_grips = (0..r.num_grasps()).filter(|&g| r.pad(k, g).is_some());
        for (&(i, joint, placement, mu), g) in pads.iter().zip(pad_grips) {
            let Some(p) = r.pad(k, g) else {
                continue;
            };
            let rc = &config.arms()[i];
            let at = match joint {
                Some(j) => rc.base().compose(&data[i].world_from_joint[j]),
                None => *rc.base(),
            }
            .compose(&placement);
            let [x, y] = p.sim_centre_of_pressure;
            let c = at.act_point(&Vector3::new(x, y, 0.0));
            let share = if p.sim_normal_force > 0.0 {
                (p.sim_friction_margin / (mu * p.sim_normal_force)).clamp(-1.0, 1.0)
            } else {
                -1.0
            };
            pad_frame.extend_from_slice(&[c.x, c.y, c.z, share]);
            for [x, y] in &p.sim_contact_points[..p.sim_points] {
                let c = at.act_point(&Vector3::new(*x, *y, 0.0));
                point_frame.extend_from_slice(&[c.x, c.y, c.z, share]);
            }
        }
        let finite = frame
            .iter()
            .chain(&grip_frame)
            .chain(&pad_frame)
            .all(|x| x.is_finite())
            && o.sim_position.iter().all(|x| x.is_finite())
            && q.iter().all(|x| x.is_finite());
        if !finite {
            notes.frames_skipped += 1;
            continue;
        }
        for i in 0..grip_frame.len() / 6 {
            let f = Vector3::new(
                grip_frame[6 * i + 3],
                grip_frame[6 * i + 4],
                grip_frame[6 * i + 5],
            );
            max_force = max_force.max(f.norm());
        }
        if times.is_empty() {
            // The scene's extent at the first frame: shape origins, the object, the grips.
            let points = frame
                .chunks(7)
                .map(|p| Vector3::new(p[0], p[1], p[2]))
                .chain(grip_frame.chunks(6).map(|p| Vector3::new(p[0], p[1], p[2])))
                .chain(std::iter::once(o.sim_position));
            let (mut lo, mut hi) = (
                Vector3::repeat(f64::INFINITY),
                -Vector3::repeat(f64::INFINITY),
            );
            for p in points {
                lo = lo.inf(&p);
                hi = hi.sup(&p);
            }
            scene_radius = (0.5 * (hi - lo).norm()).max(0.2);
        }
        times.push(r.ticks[k].t);
        let with_pads = if pads.is_empty() { 2 } else { 4 };
        for (buf, xs) in [
            (&mut poses, &frame[..]),
            (&mut grips, &grip_frame[..]),
            (&mut pad_states, &pad_frame[..]),
            (&mut pad_points, &point_frame[..]),
        ]
        .into_iter()
        .take(with_pads)
        {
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
    // Arrow scale: the largest measured force drawn 30 % of the scene's radius long (at least
    // 6 cm: the radius is at least 0.2 m), so that arrows stay in the frame whatever the
    // scene's size.
    let force_scale = if max_force > 0.0 {
        0.3 * scene_radius / max_force
    } else {
        0.0
    };
    notes.force_per_10cm = if force_scale > 0.0 {
        0.1 / force_scale
    } else {
        0.0
    };
    js.push_str(",\"forceScale\":");
    push_rounded_json(&mut js, force_scale);
    js.push_str(",\"t\":");
    push_array(&mut js, &times);
    let _ = write!(
        js,
        ",\"poses\":[{poses}],\"objectPoses\":[{object_poses}],\"grips\":[{grips}],\"pads\":[{pad_states}],\"padPoints\":[{pad_points}]}}"
    );
    // Inside <script>: no `<` may appear (JSON has it only in strings, where \u003c is the
    // same character).
    Ok((js.replace('<', "\\u003c"), notes))
}

/// `text` HTML-escaped, with `code` between backticks set as `<code>`.
fn esc_code(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for (i, part) in text.split('`').enumerate() {
        if i % 2 == 1 {
            let _ = write!(out, "<code>{}</code>", esc(part));
        } else {
            out.push_str(&esc(part));
        }
    }
    out
}

/// A row of the summary table: the figure's name (and `layout`, how the value cell reads, e.g.
/// ` (max / RMS)`), its meaning and `note` (what is particular to this run, or empty), then
/// `value` (HTML).
fn row(html: &mut String, figure: &Figure, layout: &str, value: &str, note: &str) {
    let _ = writeln!(
        html,
        "<tr><th>{}{}<div class=\"m\">{}{}</div></th><td class=\"v\">{}</td></tr>",
        esc(figure.name),
        esc(layout),
        esc_code(figure.meaning),
        esc(note),
        value
    );
}

fn summary_table(html: &mut String, config: &CellSpec, s: &Summary) {
    let pct = |x: f64| format!("{} %", significant(100.0 * x, 3));
    html.push_str("<table class=\"summary\"><thead><tr><th>figure and meaning</th><th>value</th></tr></thead><tbody>\n");
    let status = match s.status.stop() {
        None => "<span class=\"ok\">completed</span>".to_string(),
        Some((tick, time, reason)) => format!(
            "<span class=\"bad\">{}</span> at tick {tick} (t = {} s): {}",
            s.status.name(),
            significant(time, 4),
            esc(reason)
        ),
    };
    row(html, &summary::STATUS, "", &status, "");
    let simulated = format!(
        "{} ticks × {} ms = {} s",
        s.ticks,
        significant(1e3 * s.dt, 4),
        significant(s.simulated_time, 4)
    );
    row(html, &summary::SIMULATED, "", &simulated, "");
    let position = format!(
        "{} / {} mm",
        significant(1e3 * s.max_position_error, 3),
        significant(1e3 * s.rms_position_error, 3)
    );
    row(
        html,
        &summary::POSITION_ERROR,
        " (max / RMS)",
        &position,
        "",
    );
    let orientation = format!(
        "{} / {} mrad",
        significant(1e3 * s.max_orientation_error, 3),
        significant(1e3 * s.rms_orientation_error, 3)
    );
    row(
        html,
        &summary::ORIENTATION_ERROR,
        " (max / RMS)",
        &orientation,
        "",
    );
    let grip = format!(
        "{} (force {}, moment {}; first tick {})",
        pct(s.max_grip_wrench_error_rel),
        pct(s.max_grip_force_error_rel),
        pct(s.max_grip_moment_error_rel),
        pct(s.first_tick_grip_wrench_error_rel)
    );
    let window = if config.settle() > 0.0 {
        format!("after the first {} s", significant(config.settle(), 3))
    } else {
        "the whole run".to_string()
    };
    let scales = format!(
        " Here: {window}; largest planned grip force {} N, moment {} N·m.",
        significant(s.grip_force_scale, 4),
        significant(s.grip_moment_scale, 4)
    );
    row(html, &summary::GRIP_WRENCH_ERROR, "", &grip, &scales);
    let dynamics = pct(s.max_grip_wrench_error_rel_dynamics);
    row(
        html,
        &summary::GRIP_WRENCH_ERROR_DYNAMICS,
        "",
        &dynamics,
        "",
    );
    let internal = |n: &InternalNorms| {
        format!(
            "{} N / {} N·m",
            significant(n.force, 3),
            significant(n.moment, 3)
        )
    };
    let euclidean = format!(
        "{}<br>{}",
        internal(&s.max_internal_planned_euclidean),
        internal(&s.max_internal_measured_euclidean)
    );
    let layout = " (planned / measured)";
    row(html, &summary::INTERNAL_EUCLIDEAN, layout, &euclidean, "");
    if let (Some(p), Some(m)) = (
        &s.max_internal_planned_stiffness,
        &s.max_internal_measured_stiffness,
    ) {
        let stiffness = format!("{}<br>{}", internal(p), internal(m));
        row(html, &summary::INTERNAL_STIFFNESS, layout, &stiffness, "");
    }
    row(
        html,
        &summary::FEEDBACK_SHARE,
        "",
        &pct(s.feedback_share),
        "",
    );
    let clamps = s.torque_clamps.to_string();
    row(html, &summary::TORQUE_CLAMPS, "", &clamps, "");
    let infeasible = s.infeasible_ticks.to_string();
    row(html, &summary::INFEASIBLE_TICKS, "", &infeasible, "");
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
    let contacts = format!("{} ticks{pairs}", s.contact_ticks);
    row(html, &summary::CONTACTS, "", &contacts, "");
    let closure = format!(
        "{} mm / {} mrad",
        significant(1e3 * s.max_closure.0, 3),
        significant(1e3 * s.max_closure.1, 3)
    );
    row(html, &summary::GRASP_CLOSURE, "", &closure, "");
    if let Some(p) = &s.pads {
        row(html, &summary::FRICTION_PADS, "", &esc(&p.to_string()), "");
    }
    let rtf = format!("{}×", significant(s.realtime_factor, 3));
    row(html, &summary::REALTIME_FACTOR, "", &rtf, "");
    let solver = format!("{} µs", significant(s.solver_ns_median as f64 / 1e3, 3));
    row(html, &summary::SOLVER_TIME, " (median)", &solver, "");
    let wall = format!(
        "{} s / {} s",
        significant(s.plan_time, 3),
        significant(s.wall_time, 3)
    );
    row(html, &summary::WALL_TIME, "", &wall, "");
    html.push_str("</tbody></table>\n");
}

fn scenario_section(html: &mut String, config: &CellSpec) {
    let c = config;
    let v3 = |v: &Vector3<f64>| {
        format!(
            "({}, {}, {})",
            significant(v.x, 4),
            significant(v.y, 4),
            significant(v.z, 4)
        )
    };
    let shape = match *c.object().shape() {
        Geometry::Box { size } => format!("box {} m", v3(&size)),
        Geometry::Cylinder { radius, length } => {
            format!(
                "cylinder r = {} m, length {} m",
                significant(radius, 4),
                significant(length, 4)
            )
        }
        Geometry::Sphere { radius } => format!("sphere r = {} m", significant(radius, 4)),
        Geometry::Mesh { ref filename, .. } => format!("mesh {filename}"),
    };
    html.push_str("<section id=\"scenario\"><h2>Scenario</h2><table class=\"scenario\"><tbody>\n");
    let kv = |html: &mut String, k: &str, v: String| {
        let _ = writeln!(html, "<tr><th>{}</th><td>{}</td></tr>", esc(k), esc(&v));
    };
    kv(
        html,
        "object",
        format!("{shape}, {} kg", significant(c.object().mass(), 4)),
    );
    kv(
        html,
        "time",
        format!(
            "dt {} ms, {} substep(s) × {} PGS + {} stabilisation iteration(s), duration {} s, \
             pre-roll {} s, settle {} s",
            significant(1e3 * c.dt(), 4),
            c.substeps(),
            c.pgs_iterations(),
            c.stabilization_iterations(),
            significant(c.duration(), 4),
            significant(c.pre_roll(), 3),
            significant(c.settle(), 3)
        ),
    );
    kv(
        html,
        "world",
        format!(
            "gravity {} m/s², ground {}",
            v3(c.gravity()),
            c.ground().map_or("none".to_string(), |z| format!(
                "at z = {} m",
                significant(z, 4)
            ))
        ),
    );
    kv(
        html,
        "distribution",
        format!(
            "method {}, on infeasible: {}, torque margin {} %, feedback: {}{}",
            c.method().name(),
            c.on_infeasible().name(),
            significant(100.0 * c.torque_margin(), 3),
            match c.feedback() {
                crate::scenario::Feedback::Joint => "joint (the whole servo)",
                crate::scenario::Feedback::External => "external (the servo less its squeeze)",
            },
            c.contact_stiffness().map_or(String::new(), |k| format!(
                ", contact stiffness {} N/m, {} N·m/rad",
                significant(k.force, 3),
                significant(k.moment, 3)
            ))
        ),
    );
    kv(
        html,
        "waypoints",
        c.waypoints()
            .iter()
            .map(|w| format!("t = {} s at {}", significant(w.t, 4), v3(&w.position)))
            .collect::<Vec<_>>()
            .join("; "),
    );
    html.push_str("</tbody></table>\n<table class=\"robots\"><thead><tr><th>robot</th><th>model</th><th>joints</th><th>grip frame</th><th>base (m)</th><th>grip on object (m)</th></tr></thead><tbody>\n");
    for (i, r) in c.arms().iter().enumerate() {
        let (cr, cg, cb) = robot_color(i);
        let urdf = r
            .urdf()
            .map_or(String::new(), |p| format!(" ({})", p.display()));
        let _ = writeln!(
            html,
            "<tr><th><span class=\"swatch\" style=\"background:rgb({cr},{cg},{cb})\"></span>{}</th><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
            esc(r.name()),
            esc(&format!("{}{urdf}", r.model().name)),
            r.model().nv(),
            esc(&r
                .grips()
                .iter()
                .map(|g| g.frame_name())
                .collect::<Vec<_>>()
                .join(", ")),
            esc(&v3(&r.base().translation)),
            esc(&r
                .grips()
                .iter()
                .map(|g| v3(&g.grip_in_object().translation))
                .collect::<Vec<_>>()
                .join(", "))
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

/// The page's style sheet (`assets/report/report.css`), inlined in `<style>`.
const STYLE: &str = include_str!("../assets/report/report.css");

/// The replay's script (`assets/report/report.js`), inlined in the last `<script>`: reads
/// `#replay-data` ([`replay_json`]), draws on `#replay` (module docs).
const SCRIPT: &str = include_str!("../assets/report/report.js");

/// The whole page for the run `out` of `config` with its summary and plots (module docs).
///
/// Errors: [`OutputError::Records`] / [`OutputError::Robot`] when the records do not match
/// the configuration (joint counts, robots).
pub fn report_html(
    config: &CellSpec,
    out: &RunOutput,
    summary: &Summary,
    plots: &[Plot],
) -> Result<String, OutputError> {
    check_records(&out.records)?;
    let (data, notes) = replay_json(config, out)?;
    let mut html = String::with_capacity(64 * 1024 + data.len());
    let title = format!("loadshare: {}", config.name());
    let _ = write!(
        html,
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n<title>{}</title>\n<style>\n{STYLE}</style>\n</head>\n<body data-replay=\"pending\">\n",
        esc(&title)
    );
    let robots = config
        .arms()
        .iter()
        .map(|r| r.name())
        .collect::<Vec<_>>()
        .join(", ");
    let _ = write!(
        html,
        "<header><h1>{}</h1><p>{} · {} robot{} ({}) · method {} · {} s simulated in {} s</p></header>\n<main>\n",
        esc(&title),
        match &out.status {
            RunStatus::Completed => "<span class=\"ok\">completed</span>".to_string(),
            s => format!("<span class=\"bad\">{}</span>", s.name()),
        },
        config.arms().len(),
        if config.arms().len() == 1 { "" } else { "s" },
        esc(&robots),
        esc(config.method().name()),
        significant(summary.simulated_time, 4),
        significant(summary.wall_time, 3)
    );
    // Replay and summary side by side.
    html.push_str("<div class=\"top\">\n<section><h2>Replay</h2>\n<canvas id=\"replay\" width=\"780\" height=\"540\"></canvas>\n");
    html.push_str("<div class=\"controls\"><button id=\"replay-play\" type=\"button\">&#9654; Play</button><input id=\"replay-slider\" type=\"range\" min=\"0\" max=\"0\" value=\"0\" step=\"1\"><span id=\"replay-time\"></span><label>speed <select id=\"replay-speed\"><option value=\"0.1\">0.1×</option><option value=\"0.25\">0.25×</option><option value=\"0.5\">0.5×</option><option value=\"1\" selected>1×</option><option value=\"2\">2×</option></select></label></div>\n");
    let legend: Vec<String> = config
        .arms()
        .iter()
        .enumerate()
        .map(|(i, r)| {
            let (cr, cg, cb) = robot_color(i);
            format!(
                "<span class=\"swatch\" style=\"background:rgb({cr},{cg},{cb})\"></span>{}",
                esc(r.name())
            )
        })
        .collect();
    let _ = writeln!(
        html,
        "<p class=\"hint\">{}{} · <span class=\"swatch\" style=\"background:rgb(222,170,60)\"></span>object · arrows: measured force of each robot on the object at its grip, 10 cm = {} N{} · drag: orbit, wheel: zoom, double-click: reset view · {} frames every {} ms</p>",
        legend.join(" "),
        if notes.urdf_coloured > 0 {
            " (arrows; links in their URDF colours where given)"
        } else {
            ""
        },
        significant(notes.force_per_10cm, 3),
        if config.has_pads() {
            " · friction pads coloured by their measured friction margin (green: half of μ f_n \
             or more to spare, yellow: a quarter, red: at the cone's edge), with their measured \
             contact points (small dots) and centres of pressure (ringed)"
        } else {
            ""
        },
        notes.frames,
        significant(
            1e3 * replay_stride(&out.records) as f64 * out.records.record_period(),
            3
        )
    );
    html.push_str("<p id=\"replay-error\"></p>\n</section>\n<section><h2>Summary</h2>\n");
    summary_table(&mut html, config, summary);
    html.push_str("</section>\n</div>\n");
    // Plots.
    html.push_str("<section id=\"plots\"><h2>Plots</h2>\n");
    if out.records.stride > 1 {
        let _ = writeln!(
            html,
            "<p class=\"hint\" id=\"decimated\">The plots and the replay show every {}th of the \
             run's {} ticks, and its last (a long run's history is bounded); the summary and the \
             CSV files hold every tick.</p>",
            out.records.stride, summary.ticks
        );
    }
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
    for rc in config.arms() {
        for d in &rc.model().diagnostics {
            diagnostics.push(format!(
                "robot `{}`, `{}`: {}",
                rc.name(),
                d.element,
                d.message
            ));
        }
    }
    if notes.meshes_skipped > 0 {
        diagnostics.push(format!(
            "replay: {} mesh collision shape(s) not drawn (not found, unreadable, or a hull past {REPLAY_MESH_TRIANGLES} triangles)",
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
    html.push_str("</script>\n<script>\n");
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
            push_rounded_json(&mut s, x);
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

    /// The assets sit inline in `<style>` and `<script>`: a closing tag inside would end them.
    #[test]
    fn assets_can_be_inlined() {
        assert!(!STYLE.to_ascii_lowercase().contains("</style"));
        assert!(!SCRIPT.to_ascii_lowercase().contains("</script"));
        assert!(STYLE.ends_with('\n') && SCRIPT.ends_with('\n'));
    }

    #[test]
    fn escaping_and_inline_svg() {
        assert_eq!(
            esc("<a href=\"x\">&'"),
            "&lt;a href=&quot;x&quot;&gt;&amp;&#39;"
        );
        assert_eq!(
            esc_code("`a<b` or `c`"),
            "<code>a&lt;b</code> or <code>c</code>"
        );
        assert_eq!(inline_svg("<?xml version=\"1.0\"?>\n<svg/>"), "<svg/>");
    }
}
