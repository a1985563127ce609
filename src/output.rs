//! The files of a run: what a person (or a script) reads after `loadshare run`.
//!
//! [`write_outputs`] writes into one directory from in-memory records; `loadshare run` writes the
//! CSV files as the run goes ([`CsvStream`], a [`RecordSink`] of a streaming run) and the rest at
//! the end ([`write_streamed_outputs`], the plots and the replay from a bounded
//! [`crate::records::History`]):
//!
//! | file | what |
//! |---|---|
//! | `summary.json` | [`summary_json`]: the figures of [`crate::summary`] (keys [`SUMMARY_KEYS`], plus `stop` when the run stopped and `pads` when it has friction pads) |
//! | `scenario.json` | [`scenario_json`]: the resolved scenario, every default filled in |
//! | `object.csv` | one row per tick, columns [`OBJECT_COLUMNS`] |
//! | `joints.csv` | one row per tick and joint (long format), columns [`JOINT_COLUMNS`] |
//! | `grips.csv` | one row per tick and grasp (long format), columns [`GRIP_COLUMNS`], then [`PAD_COLUMNS`] for a run with friction pads |
//! | `alpha.svg`, `torques_<robot>.svg`, `grip_wrenches.svg`, `internal.svg`, `tracking.svg` | the plots of `crate::plots` |
//! | `report.html` | `crate::report`: one self-contained page, summary, plots and a 3D replay |
//!
//! Frames and units (SI throughout, world frame unless said otherwise):
//! * `t` is the time of the recorded state, the end of the tick (s).
//! * Object: centre of mass, world axes; positions m, quaternions `w, x, y, z` (object →
//!   world), velocities m/s, angular velocities rad/s, accelerations m/s², angular
//!   accelerations rad/s²; `pos_err` = |p_sim − p_plan| (m), `ori_err` = angle of
//!   `R_planᵀ R_sim` (rad).
//! * Joints: model order; rad, rad/s, rad/s² (m, m/s, m/s² for a prismatic joint); torques
//!   N·m (N); `tau = tau_ff + tau_fb`, or the clamped value on a clamped joint (see
//!   [`crate::run`](mod@crate::run)); bounds `inf`/`-inf` where the URDF gives none.
//! * Grips: the wrench the robot applies **on** the object, world axes, at the grip point
//!   (Choi–Lee eq. 1–4): `plan_*` the solver's, `sim_*` the grasp joint's impulse reading,
//!   `dyn_*` the estimate from the arm's own dynamics; forces N, moments N·m; `alpha` the
//!   share α_i of Choi–Lee eq. 10 (NaN for friction pads: their wrenches include the
//!   squeeze, so they are no shares of F).
//! * Friction pads ([`PAD_COLUMNS`], `crate::records::PadTick`): the pad's normal force
//!   `n · f` (N), planned and measured; the friction margin `μ (n · f) − ‖f_t‖` of its
//!   resultant force with the true μ (N; below 0 the force left its cone), planned and
//!   measured; the plan's least margin over the pad's four corner forces (N); the squeeze,
//!   the pad's part of the Euclidean internal force along `n` (N), planned and measured; the
//!   centre of pressure in the pad frame (`*_cop_x`, `*_cop_y`, m), planned and measured;
//!   `squeeze_reachable` (1 or 0): the planned squeeze lies in the internal forces the arms'
//!   torques can produce (Mercorelli's Theorem 1, `loadshare_solver::SqueezeReachability`); the
//!   slip of the pad over the object (m) and its twist about `n` (rad) since t = 0. `n` is the
//!   pad's inward normal (grip frame z). The planned columns are the solve's, at the step's
//!   midpoint `t − dt/2` like `plan_*` ([`crate::run`](mod@crate::run)).
//!
//! Numbers in the CSV files are written with `{}` of `f64`: the shortest text that parses
//! back to the same number (full precision). Every number of `summary.json` is finite: a
//! non-finite figure is a bug, reported as [`OutputError::NonFinite`], never a JSON `null`.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use loadshare_dynamics::{Geometry, Placement};
use nalgebra::{Matrix3, Vector3};
use serde_json::{Map, Value, json};

use crate::artifact::check_records;
pub use crate::artifact::{OutputError, PlotError, torque_plot_files};
use crate::plots;
use crate::records::{InternalNorms, RecordSink, Records, RunOutput};
use crate::scenario::CellSpec;
use crate::summary::Summary;

/// Top-level keys of `summary.json` that are always present (`stop` is added when the run
/// stopped early).
pub const SUMMARY_KEYS: &[&str] = &[
    "scenario",
    "status",
    "ticks",
    "dt",
    "simulated_time_s",
    "max_position_error_m",
    "rms_position_error_m",
    "max_orientation_error_rad",
    "rms_orientation_error_rad",
    "max_grip_force_error_rel",
    "max_grip_moment_error_rel",
    "max_grip_wrench_error_rel",
    "max_grip_wrench_error_rel_dynamics",
    "first_tick_grip_wrench_error_rel",
    "grip_force_scale_n",
    "grip_moment_scale_nm",
    "max_internal_planned",
    "max_internal_measured",
    "feedback_share",
    "torque_bound_violations",
    "infeasible_ticks",
    "contacts",
    "contact_pairs",
    "max_closure_m",
    "max_closure_rad",
    "realtime_factor",
    "solver_ns_median",
    "plan_time_s",
    "wall_time_s",
];

/// Top-level keys of `summary.json` present only in some runs: `stop` when the run stopped
/// early, `pads` when it has friction pads.
pub const OPTIONAL_SUMMARY_KEYS: &[&str] = &["stop", "pads"];

/// Columns of `object.csv` (module docs for frames and units).
pub const OBJECT_COLUMNS: &[&str] = &[
    "t", "plan_px", "plan_py", "plan_pz", "plan_qw", "plan_qx", "plan_qy", "plan_qz", "plan_vx",
    "plan_vy", "plan_vz", "plan_wx", "plan_wy", "plan_wz", "sim_px", "sim_py", "sim_pz", "sim_qw",
    "sim_qx", "sim_qy", "sim_qz", "sim_vx", "sim_vy", "sim_vz", "sim_wx", "sim_wy", "sim_wz",
    "plan_ax", "plan_ay", "plan_az", "plan_wdx", "plan_wdy", "plan_wdz", "pos_err", "ori_err",
];

/// Columns of `joints.csv` (module docs for frames and units).
pub const JOINT_COLUMNS: &[&str] = &[
    "t", "robot", "joint", "q", "qd", "q_plan", "qd_plan", "qdd_plan", "tau_ff", "tau_fb", "tau",
    "tau_min", "tau_max",
];

/// Columns of `grips.csv` (module docs for frames and units).
pub const GRIP_COLUMNS: &[&str] = &[
    "t", "robot", "grip", "alpha", "plan_fx", "plan_fy", "plan_fz", "plan_mx", "plan_my",
    "plan_mz", "sim_fx", "sim_fy", "sim_fz", "sim_mx", "sim_my", "sim_mz", "dyn_fx", "dyn_fy",
    "dyn_fz", "dyn_mx", "dyn_my", "dyn_mz",
];

/// Columns `grips.csv` gains after [`GRIP_COLUMNS`] when the run has friction pads
/// (`crate::records::PadTick`; N, and the slip in m and twist in rad since t = 0).
pub const PAD_COLUMNS: &[&str] = &[
    "plan_normal_force",
    "sim_normal_force",
    "plan_friction_margin",
    "sim_friction_margin",
    "plan_corner_margin",
    "plan_squeeze",
    "sim_squeeze",
    "plan_cop_x",
    "plan_cop_y",
    "sim_cop_x",
    "sim_cop_y",
    "squeeze_reachable",
    "slip",
    "twist",
];

/// The files [`write_outputs`] always writes, besides one `torques_<robot>.svg` per robot
/// ([`crate::artifact::torque_plot_files`]).
pub const OUTPUT_FILES: &[&str] = &[
    "summary.json",
    "scenario.json",
    "object.csv",
    "joints.csv",
    "grips.csv",
    "alpha.svg",
    "grip_wrenches.svg",
    "internal.svg",
    "tracking.svg",
    "report.html",
];

/// A finite number as JSON, or [`OutputError::NonFinite`] naming `field`.
fn num(field: &str, x: f64) -> Result<Value, OutputError> {
    if x.is_finite() {
        Ok(json!(x))
    } else {
        Err(OutputError::NonFinite {
            field: field.to_string(),
            value: x,
        })
    }
}

/// A vector of finite numbers as a JSON array.
fn nums(field: &str, xs: &[f64]) -> Result<Value, OutputError> {
    xs.iter()
        .enumerate()
        .map(|(i, &x)| num(&format!("{field}[{i}]"), x))
        .collect::<Result<Vec<_>, _>>()
        .map(Value::Array)
}

/// A 3 × 3 matrix as nested rows.
fn matrix3(field: &str, m: &Matrix3<f64>) -> Result<Value, OutputError> {
    (0..3)
        .map(|r| nums(&format!("{field}[{r}]"), &[m[(r, 0)], m[(r, 1)], m[(r, 2)]]))
        .collect::<Result<Vec<_>, _>>()
        .map(Value::Array)
}

fn vector3(field: &str, v: &Vector3<f64>) -> Result<Value, OutputError> {
    nums(field, v.as_slice())
}

/// `{"translation": [x, y, z], "rotation": [[row 0], [row 1], [row 2]]}` (m; columns of the
/// rotation are the child frame's axes in the parent frame).
fn placement(field: &str, p: &Placement) -> Result<Value, OutputError> {
    Ok(json!({
        "translation": vector3(&format!("{field}.translation"), &p.translation)?,
        "rotation": matrix3(&format!("{field}.rotation"), &p.rotation)?,
    }))
}

/// A torque bound: a finite number, or `null` for ±∞ (no bound). NaN is an error.
fn bound(field: &str, x: f64) -> Result<Value, OutputError> {
    if x.is_infinite() {
        Ok(Value::Null)
    } else {
        num(field, x)
    }
}

fn norms(field: &str, n: &InternalNorms) -> Result<Value, OutputError> {
    Ok(json!({
        "force_n": num(&format!("{field}.force_n"), n.force)?,
        "moment_nm": num(&format!("{field}.moment_nm"), n.moment)?,
    }))
}

fn internal(
    field: &str,
    euclidean: &InternalNorms,
    stiffness: Option<&InternalNorms>,
) -> Result<Value, OutputError> {
    let mut m = Map::new();
    m.insert(
        "euclidean".into(),
        norms(&format!("{field}.euclidean"), euclidean)?,
    );
    if let Some(s) = stiffness {
        m.insert(
            "stiffness_weighted".into(),
            norms(&format!("{field}.stiffness_weighted"), s)?,
        );
    }
    Ok(Value::Object(m))
}

/// `summary.json` of scenario `scenario`: every figure of [`Summary`] (see
/// [`crate::summary`] for how each is computed), units in the key names (`_m`, `_rad`, `_s`,
/// `_n`, `_nm`; `_rel` is relative to the run's largest planned grip force or moment), `dt`
/// in s. Keys: [`SUMMARY_KEYS`] in that order, `pads` (the [`crate::summary::PadFigures`],
/// keys in [`crate::summary::FRICTION_PADS`]) after `max_closure_rad` for a run with friction
/// pads, `stop` = `{tick, time_s, reason}` after
/// `status` when the run stopped; `max_internal_*` are objects keyed by definition
/// (`euclidean`, and `stiffness_weighted` when a contact stiffness was given), each
/// `{force_n, moment_nm}`; `torque_bound_violations` counts the clamped joint-ticks;
/// `contacts` the ticks with an unplanned contact, `contact_pairs` their distinct pairs.
///
/// Errors with [`OutputError::NonFinite`] naming the field when a figure is NaN or infinite.
pub fn summary_json(scenario: &str, s: &Summary) -> Result<Value, OutputError> {
    let mut m = Map::new();
    m.insert("scenario".into(), json!(scenario));
    m.insert("status".into(), json!(s.status.name()));
    if let Some((tick, time, reason)) = s.status.stop() {
        m.insert(
            "stop".into(),
            json!({"tick": tick, "time_s": num("stop.time_s", time)?, "reason": reason}),
        );
    }
    m.insert("ticks".into(), json!(s.ticks));
    let figures: [(&str, f64); 14] = [
        ("dt", s.dt),
        ("simulated_time_s", s.simulated_time),
        ("max_position_error_m", s.max_position_error),
        ("rms_position_error_m", s.rms_position_error),
        ("max_orientation_error_rad", s.max_orientation_error),
        ("rms_orientation_error_rad", s.rms_orientation_error),
        ("max_grip_force_error_rel", s.max_grip_force_error_rel),
        ("max_grip_moment_error_rel", s.max_grip_moment_error_rel),
        ("max_grip_wrench_error_rel", s.max_grip_wrench_error_rel),
        (
            "max_grip_wrench_error_rel_dynamics",
            s.max_grip_wrench_error_rel_dynamics,
        ),
        (
            "first_tick_grip_wrench_error_rel",
            s.first_tick_grip_wrench_error_rel,
        ),
        ("grip_force_scale_n", s.grip_force_scale),
        ("grip_moment_scale_nm", s.grip_moment_scale),
        ("feedback_share", s.feedback_share),
    ];
    for (key, x) in &figures[..13] {
        m.insert((*key).into(), num(key, *x)?);
    }
    m.insert(
        "max_internal_planned".into(),
        internal(
            "max_internal_planned",
            &s.max_internal_planned_euclidean,
            s.max_internal_planned_stiffness.as_ref(),
        )?,
    );
    m.insert(
        "max_internal_measured".into(),
        internal(
            "max_internal_measured",
            &s.max_internal_measured_euclidean,
            s.max_internal_measured_stiffness.as_ref(),
        )?,
    );
    let (key, x) = figures[13];
    m.insert(key.into(), num(key, x)?);
    m.insert("torque_bound_violations".into(), json!(s.torque_clamps));
    m.insert("infeasible_ticks".into(), json!(s.infeasible_ticks));
    m.insert("contacts".into(), json!(s.contact_ticks));
    m.insert("contact_pairs".into(), json!(s.contact_pairs));
    m.insert(
        "max_closure_m".into(),
        num("max_closure_m", s.max_closure.0)?,
    );
    m.insert(
        "max_closure_rad".into(),
        num("max_closure_rad", s.max_closure.1)?,
    );
    if let Some(p) = &s.pads {
        let mut pads = Map::new();
        for (key, x) in [
            ("max_slip_m", p.max_slip),
            ("max_twist_rad", p.max_twist),
            ("min_friction_margin_n", p.min_friction_margin),
            (
                "min_planned_friction_margin_n",
                p.min_planned_friction_margin,
            ),
            ("max_squeeze_planned_n", p.max_squeeze_planned),
            ("max_squeeze_measured_n", p.max_squeeze_measured),
            ("max_normal_force_error_rel", p.max_normal_force_error_rel),
        ] {
            pads.insert(key.into(), num(&format!("pads.{key}"), x)?);
        }
        pads.insert(
            "squeeze_unreachable_ticks".into(),
            json!(p.squeeze_unreachable_ticks),
        );
        m.insert("pads".into(), Value::Object(pads));
    }
    m.insert(
        "realtime_factor".into(),
        num("realtime_factor", s.realtime_factor)?,
    );
    m.insert("solver_ns_median".into(), json!(s.solver_ns_median));
    m.insert("plan_time_s".into(), num("plan_time_s", s.plan_time)?);
    m.insert("wall_time_s".into(), num("wall_time_s", s.wall_time)?);
    Ok(Value::Object(m))
}

/// `scenario.json`: the resolved scenario, every default filled in. SI units, world frame:
/// `dt`, `duration`, `settle`, `pre_roll` (s), `substeps`, `pgs_iterations`,
/// `stabilization_iterations` (Rapier's solver effort per tick), `gravity` (m/s²), `ground` (height, m; `null`: no ground),
/// `contact_stiffness` (`{force_n_per_m, moment_nm_per_rad}` or `null`), `torque_margin`
/// (fraction of each bound the plan leaves to the feedback), `feedback` (`joint` | `external`:
/// `CellSpec::feedback`); `object` =
/// `{shape, size | radius [+ length], mass (kg), inertia}` with the inertia about the centre
/// of mass in object axes (kg·m², 3 × 3 rows); per robot `base` (*world ← base*) and `grip`
/// (*object ← grip frame*) as `{translation, rotation}` (rotation rows), `urdf` (absolute path
/// or `null`), `q_seed` (the IK seed actually used: the joints' range midpoints when none was
/// given), `weights`, `tau_min`/`tau_max` (`null` for ±∞), `kp`, `kd`, `locked`
/// (joint → value), `joint_names` (model order), `grips` = `[{name, frame, pose, pad}]` with
/// `pad` = `{size, thickness, mu, margin, cop_margin, min_normal_force}` or `null` for a weld;
/// `waypoints` = `[{t, xyz, rotation}]`
/// (object centre of mass, world).
///
/// Errors with [`OutputError::NonFinite`] for a NaN or infinite setting (an infinite torque
/// bound is `null`, not an error).
pub fn scenario_json(config: &CellSpec) -> Result<Value, OutputError> {
    let c = config;
    let object = {
        let o = c.object();
        let mut m = Map::new();
        match o.shape() {
            Geometry::Box { size } => {
                m.insert("shape".into(), json!("box"));
                m.insert("size".into(), vector3("object.size", size)?);
            }
            Geometry::Cylinder { radius, length } => {
                m.insert("shape".into(), json!("cylinder"));
                m.insert("radius".into(), num("object.radius", *radius)?);
                m.insert("length".into(), num("object.length", *length)?);
            }
            Geometry::Sphere { radius } => {
                m.insert("shape".into(), json!("sphere"));
                m.insert("radius".into(), num("object.radius", *radius)?);
            }
            Geometry::Mesh { filename, .. } => {
                m.insert("shape".into(), json!("mesh"));
                m.insert("filename".into(), json!(filename));
            }
        }
        m.insert("mass".into(), num("object.mass", o.mass())?);
        m.insert("inertia".into(), matrix3("object.inertia", o.inertia())?);
        Value::Object(m)
    };
    let mut robots = Vec::with_capacity(c.arms().len());
    for r in c.arms() {
        let f = |what: &str| format!("robots[{}].{what}", r.name());
        let seed = r.seed();
        let bounds = |what: &str, v: &[f64]| -> Result<Value, OutputError> {
            v.iter()
                .enumerate()
                .map(|(i, &x)| bound(&format!("{}[{i}]", f(what)), x))
                .collect::<Result<Vec<_>, _>>()
                .map(Value::Array)
        };
        let mut locked = Map::new();
        for (name, value) in r.locked() {
            locked.insert(name.clone(), num(&f(&format!("locked.{name}")), *value)?);
        }
        let urdf = match r.urdf() {
            Some(p) => {
                let abs = std::path::absolute(p).unwrap_or_else(|_| p.to_path_buf());
                json!(abs.to_string_lossy())
            }
            None => Value::Null,
        };
        robots.push(json!({
            "name": r.name(),
            "urdf": urdf,
            "model": r.model().name,
            "base": placement(&f("base"), r.base())?,
            "grip_frame": r.grip_frame_name(),
            "grip": placement(&f("grip"), r.grip_in_object())?,
            "grips": r
                .grips()
                .iter()
                .enumerate()
                .map(|(k, g)| {
                    let pad = match g.pad() {
                        Some(p) => {
                            let key = |what: &str| f(&format!("grips[{k}].pad.{what}"));
                            json!({
                                "size": nums(&key("size"), &p.size)?,
                                "thickness": num(&key("thickness"), p.thickness)?,
                                "mu": num(&key("mu"), p.mu)?,
                                "margin": num(&key("margin"), p.margin)?,
                                "cop_margin": num(&key("cop_margin"), p.cop_margin)?,
                                "min_normal_force": num(&key("min_normal_force"), p.min_normal_force)?,
                            })
                        }
                        None => Value::Null,
                    };
                    Ok(json!({
                        "name": g.name(),
                        "frame": g.frame_name(),
                        "pose": placement(&f(&format!("grips[{k}].pose")), g.grip_in_object())?,
                        "pad": pad,
                    }))
                })
                .collect::<Result<Vec<_>, OutputError>>()?,
            "q_seed": nums(&f("q_seed"), seed)?,
            "weights": nums(&f("weights"), r.weights())?,
            "tau_min": bounds("tau_min", r.tau_min())?,
            "tau_max": bounds("tau_max", r.tau_max())?,
            "kp": nums(&f("kp"), r.kp())?,
            "kd": nums(&f("kd"), r.kd())?,
            "locked": Value::Object(locked),
            "joint_names": r.model().joint_names().collect::<Vec<_>>(),
        }));
    }
    let waypoints = c
        .waypoints()
        .iter()
        .enumerate()
        .map(|(i, w)| {
            Ok(json!({
                "t": num(&format!("waypoints[{i}].t"), w.t)?,
                "xyz": vector3(&format!("waypoints[{i}].xyz"), &w.position)?,
                "rotation": matrix3(&format!("waypoints[{i}].rotation"), &w.rotation)?,
            }))
        })
        .collect::<Result<Vec<_>, OutputError>>()?;
    let ground = match c.ground() {
        Some(z) => num("ground", z)?,
        None => Value::Null,
    };
    let stiffness = match c.contact_stiffness() {
        Some(k) => json!({
            "force_n_per_m": num("contact_stiffness.force", k.force)?,
            "moment_nm_per_rad": num("contact_stiffness.moment", k.moment)?,
        }),
        None => Value::Null,
    };
    Ok(json!({
        "name": c.name(),
        "dt": num("dt", c.dt())?,
        "substeps": c.substeps(),
        "pgs_iterations": c.pgs_iterations(),
        "stabilization_iterations": c.stabilization_iterations(),
        "pre_roll": num("pre_roll", c.pre_roll())?,
        "mesh_collision": c.mesh_collision().name(),
        "duration": num("duration", c.duration())?,
        "gravity": vector3("gravity", c.gravity())?,
        "ground": ground,
        "settle": num("settle", c.settle())?,
        "method": c.method().name(),
        "on_infeasible": c.on_infeasible().name(),
        "contact_stiffness": stiffness,
        "torque_margin": num("torque_margin", c.torque_margin())?,
        "feedback": c.feedback().name(),
        "object": object,
        "robots": robots,
        "waypoints": waypoints,
    }))
}

/// A CSV field: quoted (RFC 4180) when it holds a comma, a quote or a line break.
fn csv_text(s: &str) -> std::borrow::Cow<'_, str> {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\"")).into()
    } else {
        s.into()
    }
}

/// A buffered CSV file that names itself in its errors.
struct CsvFile {
    path: PathBuf,
    w: BufWriter<File>,
}

impl CsvFile {
    fn create(path: PathBuf, columns: &[&str]) -> Result<Self, OutputError> {
        let file = File::create(&path).map_err(|source| OutputError::Io {
            path: path.clone(),
            source,
        })?;
        let mut f = Self {
            path,
            w: BufWriter::new(file),
        };
        let header = columns.join(",");
        f.io(|w| writeln!(w, "{header}"))?;
        Ok(f)
    }

    fn io(
        &mut self,
        op: impl FnOnce(&mut BufWriter<File>) -> std::io::Result<()>,
    ) -> Result<(), OutputError> {
        op(&mut self.w).map_err(|source| OutputError::Io {
            path: self.path.clone(),
            source,
        })
    }

    /// Writes `text` fields then `numbers`, comma-separated, as one row.
    fn row(&mut self, text: &[&str], numbers: &[f64]) -> Result<(), OutputError> {
        self.io(|w| {
            let mut first = true;
            for t in text {
                if !first {
                    w.write_all(b",")?;
                }
                first = false;
                w.write_all(csv_text(t).as_bytes())?;
            }
            for x in numbers {
                if !first {
                    w.write_all(b",")?;
                }
                first = false;
                // `{}` of f64: shortest round-trip text; `inf`, `-inf`, `NaN` for the rest.
                write!(w, "{x}")?;
            }
            w.write_all(b"\n")
        })
    }

    fn finish(mut self) -> Result<(), OutputError> {
        self.io(|w| w.flush())
    }
}

/// `object.csv`, `joints.csv` and `grips.csv` of one run, written as the run goes: a
/// [`RecordSink`] of a streaming run ([`crate::run::Runner::streaming`]) appends each chunk's
/// rows, so that what is on disk is every tick handed over, whatever the run's length. The
/// first write error is kept (and what follows is not written) until [`CsvStream::finish`]
/// reports it: the run goes on and its summary is still printed.
pub struct CsvStream {
    object: CsvFile,
    joints: CsvFile,
    grips: CsvFile,
    /// `grips.csv` has the [`PAD_COLUMNS`].
    pads: bool,
    error: Option<OutputError>,
}

impl CsvStream {
    /// Creates the three files of `config`'s run in `dir` (which exists), headers written
    /// (`grips.csv` with [`PAD_COLUMNS`] when the cell has friction pads).
    pub fn create(dir: &Path, config: &CellSpec) -> Result<Self, OutputError> {
        let pads = config.has_pads();
        let grip_columns: Vec<&str> = GRIP_COLUMNS
            .iter()
            .chain(if pads { PAD_COLUMNS } else { &[] })
            .copied()
            .collect();
        Ok(Self {
            object: CsvFile::create(dir.join("object.csv"), OBJECT_COLUMNS)?,
            joints: CsvFile::create(dir.join("joints.csv"), JOINT_COLUMNS)?,
            grips: CsvFile::create(dir.join("grips.csv"), &grip_columns)?,
            pads,
            error: None,
        })
    }

    /// Flushes the files; the first error of the run if there was one.
    pub fn finish(self) -> Result<(), OutputError> {
        if let Some(e) = self.error {
            return Err(e);
        }
        self.object.finish()?;
        self.joints.finish()?;
        self.grips.finish()
    }

    fn write(&mut self, r: &Records) -> Result<(), OutputError> {
        check_records(r)?;
        write_object_rows(&mut self.object, r)?;
        write_joint_rows(&mut self.joints, r)?;
        write_grip_rows(&mut self.grips, r, self.pads)
    }
}

impl RecordSink for CsvStream {
    fn record(&mut self, chunk: &Records) {
        if self.error.is_none()
            && let Err(e) = self.write(chunk)
        {
            self.error = Some(e);
        }
    }
}

/// `object.csv`'s rows (columns [`OBJECT_COLUMNS`]).
fn write_object_rows(f: &mut CsvFile, r: &Records) -> Result<(), OutputError> {
    let mut row = Vec::with_capacity(OBJECT_COLUMNS.len());
    for (tick, o) in r.ticks.iter().zip(&r.object) {
        row.clear();
        row.push(tick.t);
        for (p, q, v, w) in [
            (
                &o.plan_position,
                &o.plan_quaternion,
                &o.plan_velocity,
                &o.plan_angular_velocity,
            ),
            (
                &o.sim_position,
                &o.sim_quaternion,
                &o.sim_velocity,
                &o.sim_angular_velocity,
            ),
        ] {
            row.extend_from_slice(p.as_slice());
            row.extend_from_slice(q);
            row.extend_from_slice(v.as_slice());
            row.extend_from_slice(w.as_slice());
        }
        row.extend_from_slice(o.plan_acceleration.as_slice());
        row.extend_from_slice(o.plan_angular_acceleration.as_slice());
        row.push(o.position_error);
        row.push(o.orientation_error);
        f.row(&[], &row)?;
    }
    Ok(())
}

/// `joints.csv`'s rows (columns [`JOINT_COLUMNS`]): tick-major, then robot, then joint.
fn write_joint_rows(f: &mut CsvFile, r: &Records) -> Result<(), OutputError> {
    for (k, tick) in r.ticks.iter().enumerate() {
        let t = tick.t.to_string();
        for (i, a) in r.arms.iter().enumerate() {
            let (lo, hi) = &r.bounds[i];
            for j in 0..a.n {
                let at = k * a.n + j;
                f.row(
                    &[&t, &r.robots[i], &r.joint_names[i][j]],
                    &[
                        a.q[at],
                        a.qd[at],
                        a.q_plan[at],
                        a.qd_plan[at],
                        a.qdd_plan[at],
                        a.tau_ff[at],
                        a.tau_fb[at],
                        a.tau[at],
                        lo[j],
                        hi[j],
                    ],
                )?;
            }
        }
    }
    Ok(())
}

/// `grips.csv`'s rows (columns [`GRIP_COLUMNS`], then [`PAD_COLUMNS`] if `pads`; NaN there for
/// a weld): tick-major, then grip (robot by robot; a robot's only grip is named after the
/// robot).
fn write_grip_rows(f: &mut CsvFile, r: &Records, pads: bool) -> Result<(), OutputError> {
    let l = r.num_grasps();
    let mut row = Vec::with_capacity(GRIP_COLUMNS.len() + PAD_COLUMNS.len());
    for (k, tick) in r.ticks.iter().enumerate() {
        let t = tick.t.to_string();
        for i in 0..l {
            let g = &r.grasps[k * l + i];
            row.clear();
            row.push(g.alpha);
            row.extend_from_slice(g.planned.as_slice());
            row.extend_from_slice(g.measured.as_slice());
            row.extend_from_slice(g.measured_dynamics.as_slice());
            if pads {
                match r.pad(k, i) {
                    Some(p) => row.extend_from_slice(&[
                        p.plan_normal_force,
                        p.sim_normal_force,
                        p.plan_friction_margin,
                        p.sim_friction_margin,
                        p.plan_corner_margin,
                        p.plan_squeeze,
                        p.sim_squeeze,
                        p.plan_centre_of_pressure[0],
                        p.plan_centre_of_pressure[1],
                        p.sim_centre_of_pressure[0],
                        p.sim_centre_of_pressure[1],
                        f64::from(u8::from(tick.squeeze_reachable == Some(true))),
                        g.closure_distance,
                        g.closure_angle,
                    ]),
                    None => row.extend(PAD_COLUMNS.iter().map(|_| f64::NAN)),
                }
            }
            let g = &r.grips[i];
            f.row(&[&t, &r.robots[g.robot], &g.name], &row)?;
        }
    }
    Ok(())
}

fn write_file(path: PathBuf, contents: &[u8]) -> Result<(), OutputError> {
    std::fs::write(&path, contents).map_err(|source| OutputError::Io { path, source })
}

fn write_json(path: PathBuf, v: &Value) -> Result<(), OutputError> {
    let mut text = serde_json::to_string_pretty(v).expect("a JSON value always serialises");
    text.push('\n');
    write_file(path, text.as_bytes())
}

/// Writes every output file of the run `out` of `config` (module docs) into `dir`, creating
/// it, from records that hold every tick (an in-memory run). `summary` is
/// `summarize(&out.records, &out.status, config.settle())`.
///
/// Errors: [`OutputError::NonFinite`] for a non-finite summary figure or setting (checked
/// before any file is written), [`OutputError::Records`] for records not shaped as a run makes
/// them, [`OutputError::Io`] naming the file that could not be written, [`OutputError::Plot`].
pub fn write_outputs(
    dir: &Path,
    config: &CellSpec,
    out: &RunOutput,
    summary: &Summary,
) -> Result<(), OutputError> {
    check_records(&out.records)?;
    let (summary_value, scenario_value) = (
        summary_json(config.name(), summary)?,
        scenario_json(config)?,
    );
    std::fs::create_dir_all(dir).map_err(|source| OutputError::Io {
        path: dir.to_path_buf(),
        source,
    })?;
    let mut csv = CsvStream::create(dir, config)?;
    csv.write(&out.records)?;
    csv.finish()?;
    write_summaries(dir, &summary_value, &scenario_value)?;
    write_plots_and_report(dir, config, out, summary)
}

/// The files of a streamed run that are not its CSV files ([`CsvStream`] wrote those as it
/// went): `summary.json`, `scenario.json`, the plots and `report.html` into `dir` (which
/// exists), the plots and the replay from `history` (a [`crate::records::History`]: every
/// tick, or every `stride`-th of a long run) and the figures from `summary` (every tick).
/// Errors as [`write_outputs`]'s.
pub fn write_streamed_outputs(
    dir: &Path,
    config: &CellSpec,
    history: &RunOutput,
    summary: &Summary,
) -> Result<(), OutputError> {
    check_records(&history.records)?;
    let (summary_value, scenario_value) = (
        summary_json(config.name(), summary)?,
        scenario_json(config)?,
    );
    write_summaries(dir, &summary_value, &scenario_value)?;
    write_plots_and_report(dir, config, history, summary)
}

fn write_summaries(dir: &Path, summary: &Value, scenario: &Value) -> Result<(), OutputError> {
    write_json(dir.join("summary.json"), summary)?;
    write_json(dir.join("scenario.json"), scenario)
}

fn write_plots_and_report(
    dir: &Path,
    config: &CellSpec,
    out: &RunOutput,
    summary: &Summary,
) -> Result<(), OutputError> {
    let plots = plots::all_plots(config, &out.records)?;
    let html = crate::report::report_html(config, out, summary, &plots)?;
    for p in &plots {
        write_file(dir.join(&p.file), p.svg.as_bytes())?;
    }
    write_file(dir.join("report.html"), html.as_bytes())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::artifact::torque_plot_files;

    #[test]
    fn csv_quoting() {
        assert_eq!(csv_text("left"), "left");
        assert_eq!(csv_text("a,b"), "\"a,b\"");
        assert_eq!(csv_text("say \"hi\""), "\"say \"\"hi\"\"\"");
    }

    #[test]
    fn torque_file_names_are_safe_and_unique() {
        let names = ["left arm".to_string(), "left/arm".into(), "right".into()];
        assert_eq!(
            torque_plot_files(&names),
            [
                "torques_left_arm_0.svg",
                "torques_left_arm_1.svg",
                "torques_right.svg"
            ]
        );
    }

    #[test]
    fn non_finite_is_an_error_not_null() {
        match num("feedback_share", f64::INFINITY) {
            Err(OutputError::NonFinite { field, .. }) => assert_eq!(field, "feedback_share"),
            other => panic!("expected NonFinite, got {other:?}"),
        }
        assert_eq!(bound("tau_max[0]", f64::INFINITY).unwrap(), Value::Null);
        assert!(bound("tau_max[0]", f64::NAN).is_err());
    }
}
