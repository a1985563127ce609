//! Scenario files (TOML): a cell, an object, a trajectory, the controller and the solver, read
//! into a [`RunConfig`] with every default resolved. The first stage of the data flow
//! (scenario → plan → cell → solver → world → measurements → report).
//!
//! # Schema
//! Every key below is optional unless marked *required*; unknown keys are errors. Angles in
//! radians, rpy as in URDF (fixed X-Y-Z: `R = Rz(y) Ry(p) Rx(r)`), SI units, world z up.
//! ```toml
//! name = "two_ur5_lift_turn"    # required
//! [simulation]
//! dt = 0.001                    # control period = Rapier step, s (default 0.001)
//! substeps = 1                  # Rapier substeps per tick (default 1)
//! duration = 2.0                # s (default: last waypoint time − first)
//! gravity = [0.0, 0.0, -9.81]   # m/s² (default)
//! settle = 0.05                 # s excluded from the grip-wrench error figures (default 0.05)
//! ground = true                 # a ground plane at z = 0 whose contacts are reported (default)
//! [object]                      # required
//! shape = "box"                 # required: box | cylinder | sphere
//! size = [0.3, 0.2, 0.2]        # required. box: full extents; cylinder: [radius, length] along z; sphere: [radius]
//! mass = 3.0                    # kg, or density = 700.0 (kg/m³): exactly one of the two
//! [[robot]]                     # required, one or more
//! name = "left"                 # required, unique
//! urdf = "../urdf/ur5.urdf"     # required, relative to this file
//! base = { xyz = [-0.6, 0.0, 0.0], rpy = [0.0, 0.0, 0.0] }   # world ← base (default identity)
//! grip_frame = "tool0"          # required: a frame (link or joint) of the URDF
//! grip = { xyz = [-0.15, 0.0, 0.0], rpy = [0.0, 1.5707963, 0.0] }  # required: grip frame pose in the object frame
//! q_seed = [0.0, -1.2, 1.5, -0.3, 1.57, 0.0]  # IK seed at t = 0 (picks the elbow branch; default: joint range midpoints)
//! lock = { panda_finger_joint1 = 0.0 }        # joints frozen at a value (default none)
//! weights = [1.0, 1.0, 1.0, 1.0, 1.0, 1.0]    # Q_i diagonal, Choi–Lee eq. 8 (default all 1)
//! effort_scale = 1.0                          # scales the URDF effort limits (default 1)
//! kp = 200.0                    # per-robot override of [controller] (scalar or one per joint)
//! kd = 5.0
//! [[waypoint]]                  # required, one or more, strictly increasing t
//! t = 0.0                       # s
//! xyz = [0.0, 0.0, 0.5]         # object centre of mass, world, m
//! rpy = [0.0, 0.0, 0.0]         # object orientation (default 0)
//! [controller]
//! kp = 200.0                    # N·m/rad, scalar or one per joint (default 200)
//! kd = 5.0                      # N·m·s/rad (default 5)
//! torque_margin = 0.05          # fraction of each torque bound the plan leaves to the feedback (default 0.05)
//! [solver]
//! method = "exact"              # exact | clarabel-reduced | clarabel-full | pseudo-inverse
//! on_infeasible = "stop"        # stop | pseudo-inverse
//! contact_stiffness = [1.0e5, 1.0e3]  # N/m, N·m/rad per grasp: adds the stiffness-weighted internal force
//! ```
//! Errors ([`ScenarioError`]) name the file, the key and its line.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use loadshare_dynamics::{Model, Num, Placement, urdf_rpy_to_rotation};
use loadshare_solver::LoadMethod;
use loadshare_world::{Object, ObjectMass, ObjectShape};
use nalgebra::{Matrix3, Vector3};
use serde::Deserialize;
use thiserror::Error;
use toml::Spanned;

// ------------------------------------------------------------------ the resolved scenario

/// The most ticks a run takes (17 min at 1 kHz): the plan and the records take about 2 kB a
/// tick, so 2 GB at the limit.
pub const MAX_TICKS: usize = 1_000_000;

/// One waypoint of the object: at time `t` (s) its centre of mass is at `position` (world, m)
/// with orientation `rotation` (object → world, orthonormal, det +1).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Waypoint {
    /// Time (s).
    pub t: f64,
    /// Centre of mass (world, m).
    pub position: Vector3<f64>,
    /// Orientation, object → world.
    pub rotation: Matrix3<f64>,
}

/// Default servo stiffness (N·m/rad or N/m) of every joint: see [`RobotConfig::kp`].
pub const DEFAULT_KP: f64 = 200.0;
/// Default servo damping (N·m·s/rad or N·s/m) of every joint: see [`RobotConfig::kd`].
pub const DEFAULT_KD: f64 = 5.0;

/// What to do at a tick the solver calls infeasible.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum OnInfeasible {
    /// Stop the run there with the solver's diagnostic (default).
    Stop,
    /// Continue with the weighted pseudo-inverse distribution, clamped to the bounds.
    PseudoInverse,
}

impl OnInfeasible {
    /// `stop` or `pseudo-inverse`.
    pub fn name(self) -> &'static str {
        match self {
            OnInfeasible::Stop => "stop",
            OnInfeasible::PseudoInverse => "pseudo-inverse",
        }
    }
}

/// Contact stiffness of every grasp (Mercorelli's K, block-diagonal and isotropic per grasp):
/// with it the stiffness-weighted internal-force definition is reported too.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactStiffness {
    /// Translational stiffness (N/m).
    pub force: f64,
    /// Rotational stiffness (N·m/rad).
    pub moment: f64,
}

/// One arm of a run.
#[derive(Clone, Debug)]
pub struct RobotConfig {
    /// Name used in every error and report.
    pub name: String,
    /// Its model (locked joints already removed).
    pub model: Model,
    /// The URDF file the model came from, if any (for reports).
    pub urdf: Option<std::path::PathBuf>,
    /// Joints locked out of the URDF model, with their values (rad, m), for reports.
    pub locked: Vec<(String, f64)>,
    /// World ← base placement.
    pub base: Placement,
    /// The gripping frame (a frame of `model`).
    pub grip_frame: String,
    /// The grip frame's pose in the object frame.
    pub grip_in_object: Placement,
    /// IK seed at t = 0 (picks the elbow branch); `None`: the joints' range midpoints.
    pub q_seed: Option<Vec<f64>>,
    /// Diagonal of Q_i (Choi–Lee eq. 8). Default: all ones.
    pub weights: Vec<f64>,
    /// Lower torque bounds (N·m, N). Default: −effort (−∞ without a URDF limit).
    pub tau_min: Vec<f64>,
    /// Upper torque bounds. Default: +effort.
    pub tau_max: Vec<f64>,
    /// Servo stiffness per joint (N·m/rad). Default [`DEFAULT_KP`]: stiff enough to hold the
    /// closed chain against the feed-forward's O(dt²) errors (feedback share ≈ 1 % on the
    /// default scenario), soft enough not to fight the grasp (measured; see the README).
    pub kp: Vec<f64>,
    /// Servo damping per joint (N·m·s/rad). Default [`DEFAULT_KD`].
    pub kd: Vec<f64>,
}

impl RobotConfig {
    /// An arm with every default (unit weights, ±effort bounds, default gains).
    pub fn new(
        name: impl Into<String>,
        model: Model,
        base: Placement,
        grip_frame: impl Into<String>,
        grip_in_object: Placement,
    ) -> Self {
        let n = model.nv();
        let effort: Vec<f64> = model.joints.iter().map(|j| j.limits.effort).collect();
        Self {
            name: name.into(),
            base,
            grip_frame: grip_frame.into(),
            grip_in_object,
            q_seed: None,
            urdf: None,
            locked: Vec::new(),
            weights: vec![1.0; n],
            tau_min: effort.iter().map(|e| -e).collect(),
            tau_max: effort,
            kp: vec![DEFAULT_KP; n],
            kd: vec![DEFAULT_KD; n],
            model,
        }
    }
}

/// Everything a run needs, every default resolved.
#[derive(Clone, Debug)]
pub struct RunConfig {
    /// Scenario name.
    pub name: String,
    /// Control period = Rapier step (s).
    pub dt: f64,
    /// Rapier substeps (solver iterations) per tick.
    pub substeps: usize,
    /// Simulated time (s).
    pub duration: f64,
    /// Gravitational acceleration, world (m/s²).
    pub gravity: Vector3<f64>,
    /// Height of the ground plane (m), if any.
    pub ground: Option<f64>,
    /// Seconds at the start excluded from the grip-wrench error figures (the grasp joints and
    /// servos settle from the exact t = 0 state).
    pub settle: f64,
    /// The object (shape, mass, inertia).
    pub object: Object,
    /// The arms, in the solver's robot order.
    pub robots: Vec<RobotConfig>,
    /// The object's trajectory (object frame = centre of mass).
    pub waypoints: Vec<Waypoint>,
    /// Load-distribution method.
    pub method: LoadMethod,
    /// What to do at an infeasible tick.
    pub on_infeasible: OnInfeasible,
    /// Grasp stiffness for the stiffness-weighted internal-force definition, if given.
    pub contact_stiffness: Option<ContactStiffness>,
    /// Fraction of every torque bound the plan leaves to the feedback (the solver sees
    /// `(1 − margin)·[τ_min, τ_max]`, the actuators saturate at `[τ_min, τ_max]`), in [0, 0.5).
    /// Without it a plan on its bound saturates the actuator on every tick the servo pushes
    /// outwards. Default [`DEFAULT_TORQUE_MARGIN`].
    pub torque_margin: f64,
}

/// Default [`RunConfig::torque_margin`]: 5 % of each bound.
pub const DEFAULT_TORQUE_MARGIN: f64 = 0.05;

// ------------------------------------------------------------------ scenario files

/// The embedded default scenario (`cargo run --release` runs it).
pub const DEFAULT_SCENARIO: &str = include_str!("../assets/scenarios/two_ur5_lift_turn.toml");

/// URDFs the binary carries, by file name: an embedded scenario's `urdf` keys resolve to these.
pub const EMBEDDED_URDFS: [(&str, &str); 3] = [
    ("ur5.urdf", include_str!("../assets/urdf/ur5.urdf")),
    ("panda.urdf", include_str!("../assets/urdf/panda.urdf")),
    (
        "planar_3r.urdf",
        include_str!("../assets/urdf/planar_3r.urdf"),
    ),
];

/// A scenario that cannot be used: the file, the key (dotted path, `robot[1].urdf`) and the
/// line (1-based; 0 when the file as a whole is at fault).
#[derive(Debug, Error, Clone, PartialEq)]
#[error("{file}:{line}: `{key}`: {message}")]
pub struct ScenarioError {
    /// The scenario file (or `<embedded>`).
    pub file: String,
    /// Line of the key (1-based), 0 for the whole file.
    pub line: usize,
    /// The key at fault.
    pub key: String,
    /// What is wrong.
    pub message: String,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct FileScenario {
    name: Spanned<String>,
    #[serde(default)]
    simulation: Option<Spanned<SimulationSection>>,
    object: Spanned<ObjectSection>,
    #[serde(rename = "robot")]
    robots: Spanned<Vec<Spanned<RobotSection>>>,
    #[serde(rename = "waypoint")]
    waypoints: Spanned<Vec<Spanned<WaypointSection>>>,
    #[serde(default)]
    controller: Option<Spanned<ControllerSection>>,
    #[serde(default)]
    solver: Option<Spanned<SolverSection>>,
}

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct SimulationSection {
    dt: Option<Spanned<f64>>,
    substeps: Option<Spanned<i64>>,
    duration: Option<Spanned<f64>>,
    gravity: Option<Spanned<[f64; 3]>>,
    settle: Option<Spanned<f64>>,
    ground: Option<bool>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ObjectSection {
    shape: Spanned<String>,
    size: Spanned<Vec<f64>>,
    mass: Option<Spanned<f64>>,
    density: Option<Spanned<f64>>,
}

#[derive(Deserialize, Default, Clone, Copy)]
#[serde(deny_unknown_fields)]
struct PoseSection {
    #[serde(default)]
    xyz: [f64; 3],
    #[serde(default)]
    rpy: [f64; 3],
}

#[derive(Deserialize, Clone)]
#[serde(untagged)]
enum Gain {
    Scalar(f64),
    PerJoint(Vec<f64>),
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RobotSection {
    name: Spanned<String>,
    urdf: Spanned<String>,
    #[serde(default)]
    base: Option<Spanned<PoseSection>>,
    grip_frame: Spanned<String>,
    grip: Spanned<PoseSection>,
    q_seed: Option<Spanned<Vec<f64>>>,
    lock: Option<Spanned<BTreeMap<String, f64>>>,
    weights: Option<Spanned<Vec<f64>>>,
    effort_scale: Option<Spanned<f64>>,
    kp: Option<Spanned<Gain>>,
    kd: Option<Spanned<Gain>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct WaypointSection {
    t: Spanned<f64>,
    xyz: Spanned<[f64; 3]>,
    #[serde(default)]
    rpy: Option<Spanned<[f64; 3]>>,
}

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct ControllerSection {
    kp: Option<Spanned<Gain>>,
    kd: Option<Spanned<Gain>>,
    torque_margin: Option<Spanned<f64>>,
}

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct SolverSection {
    method: Option<Spanned<String>>,
    on_infeasible: Option<Spanned<String>>,
    contact_stiffness: Option<Spanned<[f64; 2]>>,
}

/// Where a scenario's relative `urdf` paths resolve.
#[derive(Clone, Debug)]
pub enum UrdfSource {
    /// Relative to this directory (the scenario file's).
    Directory(PathBuf),
    /// From [`EMBEDDED_URDFS`], by file name (the embedded scenario).
    Embedded,
}

struct Ctx<'a> {
    file: &'a str,
    text: &'a str,
}

impl Ctx<'_> {
    fn line(&self, offset: usize) -> usize {
        let end = offset.min(self.text.len());
        self.text.as_bytes()[..end]
            .iter()
            .filter(|&&b| b == b'\n')
            .count()
            + 1
    }

    fn err<T>(
        &self,
        key: impl Into<String>,
        span: core::ops::Range<usize>,
        message: impl Into<String>,
    ) -> Result<T, ScenarioError> {
        Err(ScenarioError {
            file: self.file.to_string(),
            line: self.line(span.start),
            key: key.into(),
            message: message.into(),
        })
    }
}

fn pose(p: &PoseSection) -> Placement {
    Placement {
        rotation: urdf_rpy_to_rotation(p.rpy),
        translation: Vector3::from(p.xyz),
    }
}

fn finite(
    ctx: &Ctx<'_>,
    key: &str,
    span: core::ops::Range<usize>,
    v: &[f64],
) -> Result<(), ScenarioError> {
    if let Some(x) = v.iter().find(|x| !x.is_finite()) {
        return ctx.err(key, span, format!("{} is not a finite number", Num(*x)));
    }
    Ok(())
}

/// Reads a scenario file into a [`RunConfig`] (module docs).
pub fn load_file(path: &Path) -> Result<RunConfig, ScenarioError> {
    let file = path.display().to_string();
    let whole = |message: String| ScenarioError {
        file: file.clone(),
        line: 0,
        key: "(file)".into(),
        message,
    };
    let meta = std::fs::metadata(path).map_err(|e| whole(format!("cannot read: {e}")))?;
    // A scenario is a few kB; 1 MiB is far beyond any hand-written one.
    if meta.len() > 1 << 20 {
        return Err(whole(format!(
            "{} bytes is larger than the 1 MiB limit for a scenario file",
            meta.len()
        )));
    }
    let bytes = std::fs::read(path).map_err(|e| whole(format!("cannot read: {e}")))?;
    let text = String::from_utf8(bytes).map_err(|e| whole(format!("not UTF-8: {e}")))?;
    let dir = path
        .parent()
        .map(Path::to_path_buf)
        .unwrap_or_else(|| PathBuf::from("."));
    let dir = std::fs::canonicalize(&dir).unwrap_or(dir);
    load_str(&text, &file, &UrdfSource::Directory(dir))
}

/// The embedded default scenario as a [`RunConfig`].
pub fn load_default() -> Result<RunConfig, ScenarioError> {
    load_str(
        DEFAULT_SCENARIO,
        "<embedded two_ur5_lift_turn.toml>",
        &UrdfSource::Embedded,
    )
}

/// Reads scenario text (`file` names it in errors) into a [`RunConfig`].
pub fn load_str(text: &str, file: &str, urdfs: &UrdfSource) -> Result<RunConfig, ScenarioError> {
    let ctx = Ctx { file, text };
    let s: FileScenario = toml::from_str(text).map_err(|e| {
        let span = e.span().unwrap_or(0..0);
        let message = e.message().trim().to_string();
        let located = !(span.is_empty() && span.start == 0);
        ScenarioError {
            file: file.to_string(),
            line: if located { ctx.line(span.start) } else { 0 },
            key: key_from_message(&message)
                .or_else(|| located.then(|| key_at(text, span.start)).flatten())
                .unwrap_or_else(|| "(syntax)".into()),
            message,
        }
    })?;
    build(&ctx, s, urdfs)
}

/// The key toml names in its message ("unknown field `foo`", "missing field `bar`", …).
fn key_from_message(message: &str) -> Option<String> {
    message
        .split('`')
        .nth(1)
        .filter(|k| !k.is_empty() && message.contains("field"))
        .map(str::to_string)
}

/// The key written on the line containing byte `offset`: `name = …` gives `name`, a table
/// header `[name]` / `[[name]]` gives `name`.
fn key_at(text: &str, offset: usize) -> Option<String> {
    let start = text[..offset.min(text.len())]
        .rfind('\n')
        .map_or(0, |i| i + 1);
    let line = text[start..].lines().next()?.trim();
    if let Some(h) = line.strip_prefix('[') {
        return Some(h.trim_matches(|c| c == '[' || c == ']').trim().to_string());
    }
    let (key, _) = line.split_once('=')?;
    Some(key.trim().to_string())
}

fn gain(
    ctx: &Ctx<'_>,
    key: &str,
    g: Option<&Spanned<Gain>>,
    default: f64,
    model: &Model,
) -> Result<Vec<f64>, ScenarioError> {
    let n = model.nv();
    let v = match g {
        None => vec![default; n],
        Some(s) => match s.get_ref() {
            Gain::Scalar(x) => vec![*x; n],
            Gain::PerJoint(v) => {
                if v.len() != n {
                    return ctx.err(
                        key,
                        s.span(),
                        format!(
                            "{} entries, the model `{}` has {n} joints",
                            v.len(),
                            model.name
                        ),
                    );
                }
                v.clone()
            }
        },
    };
    if let Some(x) = v.iter().find(|x| !(x.is_finite() && **x >= 0.0)) {
        let span = g.map_or(0..0, Spanned::span);
        return ctx.err(
            key,
            span,
            format!("gain {} must be finite and ≥ 0", Num(*x)),
        );
    }
    Ok(v)
}

fn load_model(
    ctx: &Ctx<'_>,
    key: &str,
    urdf: &Spanned<String>,
    urdfs: &UrdfSource,
) -> Result<(Model, Option<PathBuf>), ScenarioError> {
    let name = urdf.get_ref();
    match urdfs {
        UrdfSource::Directory(dir) => {
            let path = dir.join(name);
            if !path.is_file() {
                return ctx.err(
                    key,
                    urdf.span(),
                    format!("no such URDF file `{}`", path.display()),
                );
            }
            let path = std::fs::canonicalize(&path).unwrap_or(path);
            let model = Model::from_urdf_file(&path, &Default::default())
                .or_else(|e| ctx.err(key, urdf.span(), format!("{}: {e}", path.display())))?;
            Ok((model, Some(path)))
        }
        UrdfSource::Embedded => {
            let base = Path::new(name)
                .file_name()
                .and_then(|f| f.to_str())
                .unwrap_or_default();
            let Some((_, text)) = EMBEDDED_URDFS.iter().find(|(n, _)| *n == base) else {
                return ctx.err(
                    key,
                    urdf.span(),
                    format!("`{name}` is not an embedded URDF"),
                );
            };
            let model = Model::from_urdf_str(text, &Default::default())
                .or_else(|e| ctx.err(key, urdf.span(), e.to_string()))?;
            Ok((model, None))
        }
    }
}

fn build(ctx: &Ctx<'_>, s: FileScenario, urdfs: &UrdfSource) -> Result<RunConfig, ScenarioError> {
    let name = s.name.get_ref().trim().to_string();
    if name.is_empty() {
        return ctx.err("name", s.name.span(), "must not be empty");
    }
    // Simulation.
    let sim_default = Spanned::new(0..0, SimulationSection::default());
    let sim = s.simulation.as_ref().unwrap_or(&sim_default).get_ref();
    let dt = match &sim.dt {
        Some(d) => {
            let v = *d.get_ref();
            if !(v.is_finite() && v > 0.0 && v <= 0.1) {
                return ctx.err(
                    "simulation.dt",
                    d.span(),
                    format!("{} s must be in (0, 0.1]", Num(v)),
                );
            }
            v
        }
        None => 1e-3,
    };
    let substeps = match &sim.substeps {
        Some(n) => {
            let v = *n.get_ref();
            if !(1..=100).contains(&v) {
                return ctx.err(
                    "simulation.substeps",
                    n.span(),
                    format!("{v} must be in 1..=100"),
                );
            }
            v as usize
        }
        None => 1,
    };
    let gravity = match &sim.gravity {
        Some(g) => {
            finite(ctx, "simulation.gravity", g.span(), g.get_ref())?;
            let v = Vector3::from(*g.get_ref());
            // 100 m/s² is ten Earth gravities: beyond it nothing here is physical.
            if v.norm() > 100.0 {
                return ctx.err(
                    "simulation.gravity",
                    g.span(),
                    format!("|g| = {} m/s² exceeds 100", v.norm()),
                );
            }
            v
        }
        None => Vector3::new(0.0, 0.0, -9.81),
    };
    let settle = match &sim.settle {
        Some(x) => {
            let v = *x.get_ref();
            if !(v.is_finite() && v >= 0.0) {
                return ctx.err(
                    "simulation.settle",
                    x.span(),
                    format!("{} s must be ≥ 0", Num(v)),
                );
            }
            v
        }
        None => 0.05,
    };
    let ground = sim.ground.unwrap_or(true).then_some(0.0);

    // Object.
    let o = s.object.get_ref();
    let size = o.size.get_ref();
    finite(ctx, "object.size", o.size.span(), size)?;
    let shape = match (o.shape.get_ref().as_str(), size.len()) {
        ("box", 3) => ObjectShape::Box {
            size: Vector3::new(size[0], size[1], size[2]),
        },
        ("cylinder", 2) => ObjectShape::Cylinder {
            radius: size[0],
            length: size[1],
        },
        ("sphere", 1) => ObjectShape::Sphere { radius: size[0] },
        ("box" | "cylinder" | "sphere", k) => {
            let want = match o.shape.get_ref().as_str() {
                "box" => "3 (full extents)",
                "cylinder" => "2 ([radius, length])",
                _ => "1 ([radius])",
            };
            return ctx.err(
                "object.size",
                o.size.span(),
                format!("{k} entries for a {}, expected {want}", o.shape.get_ref()),
            );
        }
        (other, _) => {
            return ctx.err(
                "object.shape",
                o.shape.span(),
                format!("unknown shape `{other}` (box, cylinder, sphere)"),
            );
        }
    };
    if let Some(x) = size.iter().find(|x| !(**x > 0.0 && **x <= 100.0)) {
        return ctx.err(
            "object.size",
            o.size.span(),
            format!("{} m must be in (0, 100]", Num(*x)),
        );
    }
    let mass = match (&o.mass, &o.density) {
        (Some(m), None) => {
            let v = *m.get_ref();
            // 1e6 kg (a thousand tonnes) bounds any payload of arms.
            if !(v.is_finite() && v > 0.0 && v <= 1e6) {
                return ctx.err(
                    "object.mass",
                    m.span(),
                    format!("{} kg must be in (0, 1e6]", Num(v)),
                );
            }
            ObjectMass::Mass(v)
        }
        (None, Some(d)) => {
            let v = *d.get_ref();
            if !(v.is_finite() && v > 0.0 && v <= 1e5) {
                return ctx.err(
                    "object.density",
                    d.span(),
                    format!("{} kg/m³ must be in (0, 1e5]", Num(v)),
                );
            }
            ObjectMass::Density(v)
        }
        (Some(m), Some(_)) => {
            return ctx.err(
                "object.mass",
                m.span(),
                "give `mass` or `density`, not both",
            );
        }
        (None, None) => return ctx.err("object", s.object.span(), "needs `mass` or `density`"),
    };
    let object =
        Object::new(shape, mass).or_else(|e| ctx.err("object", s.object.span(), e.to_string()))?;

    // Controller defaults.
    let ctrl_default = Spanned::new(0..0, ControllerSection::default());
    let ctrl = s.controller.as_ref().unwrap_or(&ctrl_default).get_ref();

    // Robots.
    if s.robots.get_ref().is_empty() {
        return ctx.err("robot", s.robots.span(), "at least one [[robot]] is needed");
    }
    let mut robots = Vec::new();
    for (i, r) in s.robots.get_ref().iter().enumerate() {
        let key = |k: &str| format!("robot[{i}].{k}");
        let r = r.get_ref();
        let rname = r.name.get_ref().trim().to_string();
        if rname.is_empty() {
            return ctx.err(key("name"), r.name.span(), "must not be empty");
        }
        if robots.iter().any(|x: &RobotConfig| x.name == rname) {
            return ctx.err(
                key("name"),
                r.name.span(),
                format!("two robots are called `{rname}`"),
            );
        }
        let (model, path) = load_model(ctx, &key("urdf"), &r.urdf, urdfs)?;
        let mut locked = Vec::new();
        let model = match &r.lock {
            Some(l) if !l.get_ref().is_empty() => {
                for (j, v) in l.get_ref() {
                    if model.joint_index(j).is_none() {
                        return ctx.err(
                            key("lock"),
                            l.span(),
                            format!("no moving joint `{j}` in `{}`", model.name),
                        );
                    }
                    if !v.is_finite() {
                        return ctx.err(
                            key("lock"),
                            l.span(),
                            format!("`{j}` = {} is not finite", Num(*v)),
                        );
                    }
                    locked.push((j.clone(), *v));
                }
                let pairs: Vec<(&str, f64)> =
                    locked.iter().map(|(j, v)| (j.as_str(), *v)).collect();
                model
                    .reduced(&pairs)
                    .or_else(|e| ctx.err(key("lock"), l.span(), e.to_string()))?
            }
            _ => model,
        };
        let n = model.nv();
        if n == 0 {
            return ctx.err(
                key("urdf"),
                r.urdf.span(),
                format!("`{}` has no moving joint", model.name),
            );
        }
        let frame = r.grip_frame.get_ref();
        if model.frame_id(frame).is_none() {
            return ctx.err(
                key("grip_frame"),
                r.grip_frame.span(),
                format!("no frame `{frame}` in `{}`", model.name),
            );
        }
        let base = r
            .base
            .as_ref()
            .map_or(PoseSection::default(), |b| *b.get_ref());
        if let Some(b) = &r.base {
            finite(ctx, &key("base"), b.span(), &[base.xyz, base.rpy].concat())?;
        }
        let grip = *r.grip.get_ref();
        finite(
            ctx,
            &key("grip"),
            r.grip.span(),
            &[grip.xyz, grip.rpy].concat(),
        )?;
        let mut rc = RobotConfig::new(
            rname,
            model.clone(),
            pose(&base),
            frame.clone(),
            pose(&grip),
        );
        rc.urdf = path;
        rc.locked = locked;
        if let Some(q) = &r.q_seed {
            if q.get_ref().len() != n {
                return ctx.err(
                    key("q_seed"),
                    q.span(),
                    format!("{} entries, the model has {n} joints", q.get_ref().len()),
                );
            }
            finite(ctx, &key("q_seed"), q.span(), q.get_ref())?;
            rc.q_seed = Some(q.get_ref().clone());
        }
        if let Some(w) = &r.weights {
            if w.get_ref().len() != n {
                return ctx.err(
                    key("weights"),
                    w.span(),
                    format!("{} entries, the model has {n} joints", w.get_ref().len()),
                );
            }
            if let Some(x) = w
                .get_ref()
                .iter()
                .find(|x| !(x.is_finite() && **x > 0.0 && **x <= 1e12))
            {
                return ctx.err(
                    key("weights"),
                    w.span(),
                    format!("weight {} must be in (0, 1e12]", Num(*x)),
                );
            }
            rc.weights = w.get_ref().clone();
        }
        if let Some(e) = &r.effort_scale {
            let v = *e.get_ref();
            if !(v.is_finite() && v > 0.0 && v <= 1e3) {
                return ctx.err(
                    key("effort_scale"),
                    e.span(),
                    format!("{} must be in (0, 1000]", Num(v)),
                );
            }
            for t in rc.tau_min.iter_mut().chain(rc.tau_max.iter_mut()) {
                *t *= v;
            }
        }
        rc.kp = gain(
            ctx,
            &key("kp"),
            r.kp.as_ref().or(ctrl.kp.as_ref()),
            DEFAULT_KP,
            &model,
        )?;
        rc.kd = gain(
            ctx,
            &key("kd"),
            r.kd.as_ref().or(ctrl.kd.as_ref()),
            DEFAULT_KD,
            &model,
        )?;
        robots.push(rc);
    }

    // Waypoints.
    if s.waypoints.get_ref().is_empty() {
        return ctx.err(
            "waypoint",
            s.waypoints.span(),
            "at least one [[waypoint]] is needed",
        );
    }
    let mut waypoints: Vec<Waypoint> = Vec::new();
    for (i, w) in s.waypoints.get_ref().iter().enumerate() {
        let w = w.get_ref();
        let t = *w.t.get_ref();
        if !t.is_finite() {
            return ctx.err(
                format!("waypoint[{i}].t"),
                w.t.span(),
                format!("{} is not finite", Num(t)),
            );
        }
        if let Some(prev) = waypoints.last()
            && t <= prev.t
        {
            return ctx.err(
                format!("waypoint[{i}].t"),
                w.t.span(),
                format!(
                    "t = {t} s is not after the previous waypoint's {} s",
                    prev.t
                ),
            );
        }
        finite(
            ctx,
            &format!("waypoint[{i}].xyz"),
            w.xyz.span(),
            w.xyz.get_ref(),
        )?;
        let rpy = w.rpy.as_ref().map_or([0.0; 3], |r| *r.get_ref());
        if let Some(r) = &w.rpy {
            finite(ctx, &format!("waypoint[{i}].rpy"), r.span(), r.get_ref())?;
        }
        waypoints.push(Waypoint {
            t,
            position: Vector3::from(*w.xyz.get_ref()),
            rotation: urdf_rpy_to_rotation(rpy),
        });
    }
    let span_t = waypoints.last().map_or(0.0, |w| w.t) - waypoints[0].t;
    let duration = match &sim.duration {
        Some(d) => {
            let v = *d.get_ref();
            if !(v.is_finite() && v > 0.0 && v <= 1e4) {
                return ctx.err(
                    "simulation.duration",
                    d.span(),
                    format!("{} s must be in (0, 1e4]", Num(v)),
                );
            }
            v
        }
        None if span_t > 0.0 => span_t,
        None => {
            return ctx.err(
                "simulation.duration",
                s.waypoints.span(),
                "a single waypoint has no duration: give simulation.duration",
            );
        }
    };
    if (duration / dt).round() < 1.0 {
        let span = sim.duration.as_ref().map_or(0..0, Spanned::span);
        return ctx.err(
            "simulation.duration",
            span,
            format!(
                "{} s is shorter than one tick (dt = {} s)",
                Num(duration),
                Num(dt)
            ),
        );
    }
    if duration / dt > MAX_TICKS as f64 {
        return ctx.err(
            "simulation.duration",
            0..0,
            format!(
                "{} ticks exceed the 10,000,000 limit",
                (duration / dt).round()
            ),
        );
    }

    // Solver.
    let solver_default = Spanned::new(0..0, SolverSection::default());
    let sol = s.solver.as_ref().unwrap_or(&solver_default).get_ref();
    let method = match &sol.method {
        Some(m) => LoadMethod::from_name(m.get_ref()).map_or_else(
            || {
                ctx.err(
                    "solver.method",
                    m.span(),
                    format!("unknown method `{}` (exact, clarabel-reduced, clarabel-full, pseudo-inverse)", m.get_ref()),
                )
            },
            Ok,
        )?,
        None => LoadMethod::Exact,
    };
    let on_infeasible = match sol
        .on_infeasible
        .as_ref()
        .map(|m| (m.get_ref().as_str(), m.span()))
    {
        None | Some(("stop", _)) => OnInfeasible::Stop,
        Some(("pseudo-inverse", _)) => OnInfeasible::PseudoInverse,
        Some((other, span)) => {
            return ctx.err(
                "solver.on_infeasible",
                span,
                format!("unknown `{other}` (stop, pseudo-inverse)"),
            );
        }
    };
    let contact_stiffness = match &sol.contact_stiffness {
        Some(k) => {
            let [f, m] = *k.get_ref();
            if !(f.is_finite() && f > 0.0 && m.is_finite() && m > 0.0) {
                return ctx.err(
                    "solver.contact_stiffness",
                    k.span(),
                    "both stiffnesses must be finite and > 0",
                );
            }
            Some(ContactStiffness {
                force: f,
                moment: m,
            })
        }
        None => None,
    };
    let torque_margin = match &ctrl.torque_margin {
        Some(m) => {
            let v = *m.get_ref();
            if !(0.0..0.5).contains(&v) {
                return ctx.err(
                    "controller.torque_margin",
                    m.span(),
                    format!("{} must be in [0, 0.5)", Num(v)),
                );
            }
            v
        }
        None => DEFAULT_TORQUE_MARGIN,
    };
    Ok(RunConfig {
        name,
        torque_margin,
        dt,
        substeps,
        duration,
        gravity,
        ground,
        settle,
        object,
        robots,
        waypoints,
        method,
        on_infeasible,
        contact_stiffness,
    })
}
