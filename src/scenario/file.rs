//! Scenario files (TOML) read into a [`CellSpec`]: parsing, the key ↔ line map, and the
//! URDF files a scenario names. Validation is the spec's ([`super::spec`]); this layer only
//! says where in the file a [`SpecError`] is.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use loadshare_dynamics::{
    Geometry, Model, PackagePaths, Placement, UrdfOptions, urdf_rpy_to_rotation,
};
use loadshare_solver::LoadMethod;
use loadshare_world::{MeshCollision, ObjectMass};
use nalgebra::Vector3;
use serde::Deserialize;
use thiserror::Error;
use toml::Spanned;

use super::spec::{
    ArmBuilder, CellBuilder, CellSpec, ContactStiffness, Gain, OnInfeasible, SpecError, Waypoint,
};

type Span = core::ops::Range<usize>;

/// The embedded default scenario (`cargo run --release` runs it).
pub const DEFAULT_SCENARIO: &str = include_str!("../../assets/scenarios/two_ur5_lift_turn.toml");

/// URDFs the binary carries, by file name: an embedded scenario's `urdf` keys resolve to these.
pub const EMBEDDED_URDFS: [(&str, &str); 3] = [
    ("ur5.urdf", include_str!("../../assets/urdf/ur5.urdf")),
    ("panda.urdf", include_str!("../../assets/urdf/panda.urdf")),
    (
        "planar_3r.urdf",
        include_str!("../../assets/urdf/planar_3r.urdf"),
    ),
];

/// The embedded URDF called `file_name` (`ur5.urdf`), if the binary carries it.
pub fn embedded_urdf(file_name: &str) -> Option<&'static str> {
    EMBEDDED_URDFS
        .iter()
        .find(|(n, _)| *n == file_name)
        .map(|(_, text)| *text)
}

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
    /// Directories `package://` meshes are looked for in, before the environment (relative
    /// to the scenario file).
    #[serde(default)]
    package_dirs: Option<Spanned<Vec<String>>>,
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
    pgs_iterations: Option<Spanned<i64>>,
    stabilization_iterations: Option<Spanned<i64>>,
    duration: Option<Spanned<f64>>,
    gravity: Option<Spanned<[f64; 3]>>,
    settle: Option<Spanned<f64>>,
    pre_roll: Option<Spanned<f64>>,
    slip_limit: Option<Spanned<f64>>,
    mesh_collision: Option<Spanned<String>>,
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
enum GainSection {
    Scalar(f64),
    PerJoint(Vec<f64>),
}

impl From<&GainSection> for Gain {
    fn from(g: &GainSection) -> Self {
        match g {
            GainSection::Scalar(x) => Gain::Scalar(*x),
            GainSection::PerJoint(v) => Gain::PerJoint(v.clone()),
        }
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RobotSection {
    name: Spanned<String>,
    urdf: Spanned<String>,
    #[serde(default)]
    base: Option<Spanned<PoseSection>>,
    /// The robot's only grip: its frame and pose (or `[[robot.grip]]` tables, not both).
    grip_frame: Option<Spanned<String>>,
    /// A robot with one grip: its pose (an inline table); with several, `[[robot.grip]]`
    /// tables ([`GripSection`]).
    grip: Option<Spanned<GripKeys>>,
    q_seed: Option<Spanned<Vec<f64>>>,
    lock: Option<Spanned<BTreeMap<String, f64>>>,
    weights: Option<Spanned<Vec<f64>>>,
    effort_scale: Option<Spanned<f64>>,
    kp: Option<Spanned<GainSection>>,
    kd: Option<Spanned<GainSection>>,
    /// This robot's package directories, searched before the scenario's.
    #[serde(default)]
    package_dirs: Option<Spanned<Vec<String>>>,
    /// The robot's only grip is a friction pad (issue #16).
    #[serde(default)]
    pad: Option<Spanned<PadSection>>,
}

/// `pad = { size = [a, b], thickness = t, mu = μ, margin = m, cop_margin = c,
/// min_normal_force = f }`.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct PadSection {
    size: [f64; 2],
    #[serde(default = "default_pad_thickness")]
    thickness: f64,
    mu: f64,
    #[serde(default)]
    margin: f64,
    #[serde(default = "default_cop_margin")]
    cop_margin: f64,
    #[serde(default)]
    min_normal_force: f64,
}

fn default_cop_margin() -> f64 {
    crate::scenario::spec::DEFAULT_COP_MARGIN
}

/// Default pad thickness (m): a 1 cm plate.
fn default_pad_thickness() -> f64 {
    0.01
}

/// `grip`: the pose of a robot's only grip, or the array of its grips.
#[derive(Deserialize)]
#[serde(untagged)]
enum GripKeys {
    One(PoseSection),
    Several(Vec<GripSection>),
}

/// One `[[robot.grip]]` table: a named grip frame and its pose on the object. (Inside the
/// untagged `grip`, toml cannot keep spans: an error in a grip table is placed at the
/// robot's first `grip` line and names the grip.)
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct GripSection {
    name: String,
    frame: String,
    pose: PoseSection,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct WaypointSection {
    t: Spanned<f64>,
    /// Required, except after a turn about a `pivot` (then taken from the turn).
    #[serde(default)]
    xyz: Option<Spanned<[f64; 3]>>,
    #[serde(default)]
    rpy: Option<Spanned<[f64; 3]>>,
    #[serde(default)]
    pivot: Option<Spanned<[f64; 3]>>,
}

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct ControllerSection {
    kp: Option<Spanned<GainSection>>,
    kd: Option<Spanned<GainSection>>,
    torque_margin: Option<Spanned<f64>>,
    feedback: Option<Spanned<String>>,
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

/// Reads a scenario file into a [`CellSpec`] (module docs).
pub fn load_file(path: &Path) -> Result<CellSpec, ScenarioError> {
    let file = path.display().to_string();
    let whole = |message: String| ScenarioError {
        file: file.clone(),
        line: 0,
        key: "(file)".into(),
        message,
    };
    // A scenario is a few kB; 1 MiB is far beyond any hand-written one.
    let text = loadshare_dynamics::read_limited(path, 1 << 20).map_err(|e| whole(e.to_string()))?;
    let dir = path
        .parent()
        .map(Path::to_path_buf)
        .unwrap_or_else(|| PathBuf::from("."));
    let dir = std::fs::canonicalize(&dir).unwrap_or(dir);
    load_str(&text, &file, &UrdfSource::Directory(dir))
}

/// The embedded default scenario as a [`CellSpec`].
pub fn load_default() -> Result<CellSpec, ScenarioError> {
    load_str(
        DEFAULT_SCENARIO,
        "<embedded two_ur5_lift_turn.toml>",
        &UrdfSource::Embedded,
    )
}

/// Reads scenario text (`file` names it in errors) into a [`CellSpec`].
pub fn load_str(text: &str, file: &str, urdfs: &UrdfSource) -> Result<CellSpec, ScenarioError> {
    let ctx = Ctx { file, text };
    let s: FileScenario = toml::from_str(text).map_err(|e| {
        let span = e.span().unwrap_or(0..0);
        let message = plain_message(e.message().trim());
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

/// toml's message with the parser's Rust type names replaced by what a user writes: a
/// `struct FooSection` is "a table", `untagged enum GainSection` "a number or an array of
/// numbers (one per joint)".
fn plain_message(message: &str) -> String {
    if message.contains("untagged enum GainSection") {
        return "expected a number or an array of numbers (one per joint)".into();
    }
    if message.contains("untagged enum GripKeys") {
        return "expected the grip's pose, a table like { xyz = [x, y, z], rpy = [r, p, y] }, \
                or [[robot.grip]] tables, each with `name`, `frame` and `pose`"
            .into();
    }
    let mut out = message.to_string();
    while let Some(i) = out.find("struct ") {
        let rest = &out[i + "struct ".len()..];
        let end = rest
            .find(|c: char| !(c.is_alphanumeric() || c == '_'))
            .unwrap_or(rest.len());
        let what = if rest[..end] == *"PoseSection" {
            "a table like { xyz = [x, y, z], rpy = [r, p, y] }"
        } else {
            "a table"
        };
        out = format!("{}{}{}", &out[..i], what, &rest[end..]);
    }
    out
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

fn load_model(
    ctx: &Ctx<'_>,
    key: &str,
    urdf: &Spanned<String>,
    urdfs: &UrdfSource,
    package_dirs: Vec<PathBuf>,
) -> Result<(Model, Option<PathBuf>), ScenarioError> {
    let name = urdf.get_ref();
    let options = UrdfOptions {
        packages: PackagePaths::from_env(package_dirs),
        ..UrdfOptions::default()
    };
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
            // The loader's errors name the file themselves.
            let model = Model::from_urdf_file(&path, &options)
                .or_else(|e| ctx.err(key, urdf.span(), e.to_string()))?;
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
            let model = Model::from_urdf_str(text, &options)
                .or_else(|e| ctx.err(key, urdf.span(), e.to_string()))?;
            Ok((model, None))
        }
    }
}

/// Where each key of the file is (dotted path → span), for the spec's errors.
#[derive(Default)]
struct Spans(BTreeMap<String, Span>);

impl Spans {
    fn put(&mut self, key: impl Into<String>, span: Span) {
        self.0.insert(key.into(), span);
    }

    /// The span of `key`, else of its closest enclosing key that has one (`robot[1].lock` →
    /// `robot[1]`), else the start of the file.
    fn of(&self, key: &str) -> Span {
        let mut k = key;
        loop {
            if let Some(s) = self.0.get(k) {
                return s.clone();
            }
            match k.rfind(['.', '[']) {
                Some(i) => k = &k[..i],
                None => return 0..0,
            }
        }
    }
}

fn build(ctx: &Ctx<'_>, s: FileScenario, urdfs: &UrdfSource) -> Result<CellSpec, ScenarioError> {
    let mut spans = Spans::default();
    spans.put("name", s.name.span());
    let o = s.object.get_ref();
    spans.put("object", s.object.span());
    spans.put("object.size", o.size.span());
    spans.put("object.shape", o.shape.span());
    let size = o.size.get_ref();
    let shape = match (o.shape.get_ref().as_str(), size.len()) {
        ("box", 3) => Geometry::Box {
            size: Vector3::new(size[0], size[1], size[2]),
        },
        ("cylinder", 2) => Geometry::Cylinder {
            radius: size[0],
            length: size[1],
        },
        ("sphere", 1) => Geometry::Sphere { radius: size[0] },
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
    let mass = match (&o.mass, &o.density) {
        (Some(m), None) => {
            spans.put("object.mass", m.span());
            ObjectMass::Mass(*m.get_ref())
        }
        (None, Some(d)) => {
            spans.put("object.density", d.span());
            ObjectMass::Density(*d.get_ref())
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
    let mut b = CellBuilder::new(s.name.get_ref().clone(), shape, mass);

    if let Some(sim) = &s.simulation {
        spans.put("simulation", sim.span());
        let sim = sim.get_ref();
        if let Some(d) = &sim.dt {
            spans.put("simulation.dt", d.span());
            b = b.dt(*d.get_ref());
        }
        if let Some(n) = &sim.substeps {
            spans.put("simulation.substeps", n.span());
            b = b.substeps(*n.get_ref());
        }
        if let Some(n) = &sim.pgs_iterations {
            spans.put("simulation.pgs_iterations", n.span());
            b = b.pgs_iterations(*n.get_ref());
        }
        if let Some(n) = &sim.stabilization_iterations {
            spans.put("simulation.stabilization_iterations", n.span());
            b = b.stabilization_iterations(*n.get_ref());
        }
        if let Some(x) = &sim.pre_roll {
            spans.put("simulation.pre_roll", x.span());
            b = b.pre_roll(*x.get_ref());
        }
        if let Some(x) = &sim.slip_limit {
            spans.put("simulation.slip_limit", x.span());
            b = b.slip_limit(*x.get_ref());
        }
        if let Some(m) = &sim.mesh_collision {
            let kind = match m.get_ref().as_str() {
                "convex_hull" => MeshCollision::ConvexHull,
                "convex_decomposition" => MeshCollision::ConvexDecomposition,
                other => {
                    return ctx.err(
                        "simulation.mesh_collision",
                        m.span(),
                        format!("`{other}`: expected convex_hull or convex_decomposition"),
                    );
                }
            };
            b = b.mesh_collision(kind);
        }
        if let Some(d) = &sim.duration {
            spans.put("simulation.duration", d.span());
            b = b.duration(*d.get_ref());
        }
        if let Some(g) = &sim.gravity {
            spans.put("simulation.gravity", g.span());
            b = b.gravity(Vector3::from(*g.get_ref()));
        }
        if let Some(x) = &sim.settle {
            spans.put("simulation.settle", x.span());
            b = b.settle(*x.get_ref());
        }
        b = b.ground(sim.ground.unwrap_or(true).then_some(0.0));
    }
    // A missing duration is reported at the start of the file (no key to point at).
    if s.simulation
        .as_ref()
        .is_none_or(|x| x.get_ref().duration.is_none())
    {
        spans.put("simulation.duration", 0..0);
    }

    if let Some(c) = &s.controller {
        let c = c.get_ref();
        if let Some(g) = &c.kp {
            b = b.kp(g.get_ref().into());
        }
        if let Some(g) = &c.kd {
            b = b.kd(g.get_ref().into());
        }
        if let Some(m) = &c.torque_margin {
            spans.put("controller.torque_margin", m.span());
            b = b.torque_margin(*m.get_ref());
        }
        if let Some(f) = &c.feedback {
            let Some(mode) = crate::scenario::Feedback::from_name(f.get_ref()) else {
                return ctx.err(
                    "controller.feedback",
                    f.span(),
                    format!("unknown `{}` (joint, external)", f.get_ref()),
                );
            };
            spans.put("controller.feedback", f.span());
            b = b.feedback(mode);
        }
    }
    let ctrl_kp = s.controller.as_ref().and_then(|c| c.get_ref().kp.as_ref());
    let ctrl_kd = s.controller.as_ref().and_then(|c| c.get_ref().kd.as_ref());

    spans.put("robot", s.robots.span());
    for (i, r) in s.robots.get_ref().iter().enumerate() {
        let key = |k: &str| format!("robot[{i}].{k}");
        spans.put(format!("robot[{i}]"), r.span());
        let r = r.get_ref();
        spans.put(key("name"), r.name.span());
        spans.put(key("urdf"), r.urdf.span());
        if let Some(f) = &r.grip_frame {
            spans.put(key("grip_frame"), f.span());
        }
        if let Some(g) = &r.grip {
            spans.put(key("grip"), g.span());
        }
        let name = r.name.get_ref().trim();
        if name.is_empty() {
            return ctx.err(key("name"), r.name.span(), "must not be empty");
        }
        // This robot's package directories, then the scenario's, relative to the file.
        let dirs_of = |d: &Option<Spanned<Vec<String>>>| -> Vec<PathBuf> {
            let base = match urdfs {
                UrdfSource::Directory(dir) => dir.clone(),
                UrdfSource::Embedded => PathBuf::from("."),
            };
            d.as_ref()
                .map(|v| v.get_ref().iter().map(|p| base.join(p)).collect())
                .unwrap_or_default()
        };
        let mut package_dirs = dirs_of(&r.package_dirs);
        package_dirs.extend(dirs_of(&s.package_dirs));
        let (model, path) = load_model(ctx, &key("urdf"), &r.urdf, urdfs, package_dirs)?;
        let robot_span = s.robots.get_ref()[i].span();
        let mut a = match (&r.grip_frame, &r.grip) {
            (Some(frame), Some(g)) => match g.get_ref() {
                GripKeys::One(p) => ArmBuilder::new(name, model, frame.get_ref().clone(), pose(p)),
                GripKeys::Several(_) => {
                    return ctx.err(
                        key("grip_frame"),
                        frame.span(),
                        "a robot with [[robot.grip]] tables names each grip's frame in its \
                         table, not in `grip_frame`",
                    );
                }
            },
            (None, Some(g)) => match g.get_ref() {
                GripKeys::Several(grips) => ArmBuilder::with_grips(
                    name,
                    model,
                    grips
                        .iter()
                        .map(|gs| (gs.name.clone(), gs.frame.clone(), pose(&gs.pose)))
                        .collect(),
                ),
                GripKeys::One(_) => {
                    return ctx.err(
                        key("grip_frame"),
                        g.span(),
                        "missing: the frame that `grip` places (or [[robot.grip]] tables)",
                    );
                }
            },
            (Some(frame), None) => {
                return ctx.err(
                    key("grip"),
                    frame.span(),
                    "missing: the grip frame's pose on the object, a table like \
                     { xyz = [x, y, z], rpy = [r, p, y] }",
                );
            }
            (None, None) => {
                return ctx.err(
                    key("grip"),
                    robot_span,
                    "missing: `grip_frame` and `grip` (the grip frame and its pose on the \
                     object), or [[robot.grip]] tables for a robot with several grips",
                );
            }
        };
        if let Some(p) = path {
            a = a.urdf(p);
        }
        if let Some(p) = &r.pad {
            spans.put(key("pad"), p.span());
            let p = p.get_ref();
            a = a.pad(crate::scenario::PadGrasp {
                size: p.size,
                thickness: p.thickness,
                mu: p.mu,
                margin: p.margin,
                cop_margin: p.cop_margin,
                min_normal_force: p.min_normal_force,
            });
        }
        if let Some(l) = &r.lock {
            spans.put(key("lock"), l.span());
            for (j, v) in l.get_ref() {
                a = a.lock(j.clone(), *v);
            }
        }
        if let Some(base) = &r.base {
            spans.put(key("base"), base.span());
            a = a.base(pose(base.get_ref()));
        }
        if let Some(q) = &r.q_seed {
            spans.put(key("q_seed"), q.span());
            a = a.seed(q.get_ref().clone());
        }
        if let Some(w) = &r.weights {
            spans.put(key("weights"), w.span());
            a = a.weights(w.get_ref().clone());
        }
        if let Some(e) = &r.effort_scale {
            spans.put(key("effort_scale"), e.span());
            a = a.effort_scale(*e.get_ref());
        }
        // A gain error points at the robot's key, or at [controller]'s when inherited.
        for (k, own, inherited) in [("kp", &r.kp, ctrl_kp), ("kd", &r.kd, ctrl_kd)] {
            if let Some(g) = own.as_ref().or(inherited) {
                spans.put(key(k), g.span());
            }
        }
        if let Some(g) = &r.kp {
            a = a.kp(g.get_ref().into());
        }
        if let Some(g) = &r.kd {
            a = a.kd(g.get_ref().into());
        }
        b = b.arm(a);
    }

    spans.put("waypoint", s.waypoints.span());
    let mut previous: Option<(Vector3<f64>, nalgebra::Matrix3<f64>)> = None;
    for (i, ws) in s.waypoints.get_ref().iter().enumerate() {
        let span = ws.span();
        let w = ws.get_ref();
        spans.put(format!("waypoint[{i}]"), span.clone());
        spans.put(format!("waypoint[{i}].t"), w.t.span());
        if let Some(x) = &w.xyz {
            spans.put(format!("waypoint[{i}].xyz"), x.span());
        }
        if let Some(r) = &w.rpy {
            spans.put(format!("waypoint[{i}].rpy"), r.span());
        }
        if let Some(c) = &w.pivot {
            spans.put(format!("waypoint[{i}].pivot"), c.span());
        }
        let rotation = urdf_rpy_to_rotation(w.rpy.as_ref().map_or([0.0; 3], |r| *r.get_ref()));
        let pivot = w.pivot.as_ref().map(|c| Vector3::from(*c.get_ref()));
        let position = match (&w.xyz, pivot, previous) {
            (Some(x), _, _) => Vector3::from(*x.get_ref()),
            // Where the turn about the pivot takes the previous centre.
            (None, Some(c), Some((p0, r0))) => c + rotation * r0.transpose() * (p0 - c),
            _ => {
                return ctx.err(
                    format!("waypoint[{i}].xyz"),
                    span,
                    "missing (it may be left out only after a turn about a `pivot`)",
                );
            }
        };
        previous = Some((position, rotation));
        b = b.waypoint(Waypoint {
            t: *w.t.get_ref(),
            position,
            rotation,
            pivot,
        });
    }

    if let Some(sol) = &s.solver {
        let sol = sol.get_ref();
        if let Some(m) = &sol.method {
            let Some(method) = LoadMethod::from_name(m.get_ref()) else {
                return ctx.err(
                    "solver.method",
                    m.span(),
                    format!(
                        "unknown method `{}` (exact, clarabel-reduced, clarabel-full, pseudo-inverse)",
                        m.get_ref()
                    ),
                );
            };
            b = b.method(method);
        }
        if let Some(m) = &sol.on_infeasible {
            let Some(o) = OnInfeasible::from_name(m.get_ref()) else {
                return ctx.err(
                    "solver.on_infeasible",
                    m.span(),
                    format!("unknown `{}` (stop, pseudo-inverse)", m.get_ref()),
                );
            };
            b = b.on_infeasible(o);
        }
        if let Some(k) = &sol.contact_stiffness {
            spans.put("solver.contact_stiffness", k.span());
            let [force, moment] = *k.get_ref();
            b = b.contact_stiffness(ContactStiffness { force, moment });
        }
    }
    b.build().or_else(|e: SpecError| {
        let span = spans.of(&e.key);
        ctx.err(e.key, span, e.message)
    })
}
