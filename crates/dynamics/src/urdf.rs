//! Loading a [`Model`] from a URDF file or string ([`Model::from_urdf_file`],
//! [`Model::from_urdf_str`]).
//!
//! The document is parsed once, with RustyXML: the tree is validated and trimmed (every number,
//! name and required element checked, urdfdom's defaults and first-element rules applied), and
//! the model is built from that tree. The result agrees with Pinocchio's URDF parser
//! (`pinocchio.buildModelFromUrdf`, fixed base, mimic tags ignored) on joint order, joint
//! placements, body inertias and frame placements; `tests/urdf_loading.rs` checks this against
//! Pinocchio 4.1 output to 1e-12.
//!
//! # Conventions
//! - **Fixed base.** The root link (the one link that is no joint's child) is welded to the
//!   world; the world frame is the root link's frame.
//! - **Joint order** is depth-first (pre-order) through the link tree from the root; the child
//!   joints of one link are visited in ascending order of joint name (byte-wise, urdfdom's
//!   `std::map` order, which is what Pinocchio does), *not* in file order. For a serial chain
//!   this is the chain order. A parent joint always has a smaller index than its children and
//!   the subtree of joint `i` is `i..subtree_end[i]`.
//! - **Joint frames.** Moving joint `i`'s frame is the URDF child link's frame at `q[i] = 0`:
//!   `joints[i].placement` is the URDF `<origin>` of the joint, composed with the origins of
//!   any fixed joints between it and its parent moving joint. The URDF `<axis>` is kept in that
//!   frame exactly (normalised; a negative axis is *not* flipped into the placement);
//!   ±x/y/z axes after normalisation are specialised to [`Axis::X`]/`Y`/`Z` only when exactly
//!   `+x`, `+y`, `+z`, anything else is [`Axis::Other`].
//! - **Joint motion.** Revolute/continuous: rotation by `q[i]` (rad) about the axis
//!   (right-hand rule); prismatic: translation by `q[i]` (m) along it.
//! - **URDF rotations.** `rpy = (r, p, y)` are fixed-axis X-Y-Z angles:
//!   `R = Rz(y) · Ry(p) · Rx(r)`. URDF ≥ 1.1 `quat_xyzw` is accepted (converted to rpy as urdfdom's `getRPY`; ignored
//!   before 1.1, as urdfdom).
//! - **Inertials.** A link's `<inertial><origin xyz rpy>` places the centre of mass at `xyz`
//!   and gives the axes in which `<inertia>` is written: the tensor about the centre of mass in
//!   link axes is `R I Rᵀ`. A link without `<inertial>` is massless. Negative mass, a tensor
//!   with a negative principal moment, or principal moments `a ≤ b ≤ c` with `a + b < c` are
//!   errors; both checks allow a relative tolerance of [`INERTIA_REL_TOL`] × trace (CAD
//!   exports print few digits; thin rods and flat plates sit exactly on the bound). Many
//!   published URDFs fail these checks (Pinocchio does not check): load them with
//!   [`UrdfOptions::strict_inertia`] off to get a diagnostic
//!   instead.
//! - **Fixed joints are merged.** The child link's inertia is added to the body of the nearest
//!   moving ancestor joint, or to [`Model::universe_inertia`] when the link is welded to the
//!   world. With each link `k` placed at `(R_k, t_k)` in that joint's frame: `m = Σ m_k`,
//!   `c = Σ m_k (R_k c_k + t_k) / m`, and about `c`
//!   `I = Σ [R_k I_k R_kᵀ + m_k (|d_k|² E − d_k d_kᵀ)]`, `d_k = R_k c_k + t_k − c`
//!   (parallel-axis theorem; computed pairwise as Pinocchio's `Inertia::operator+=`).
//! - **Frames.** Every link is a [`FrameKind::Link`] frame, every fixed joint a
//!   [`FrameKind::FixedJoint`] frame (placed like its child link), every moving joint a
//!   [`FrameKind::Joint`] frame (the joint frame itself, identity placement). Frames are
//!   listed in depth-first order, each joint's frame before its child link's.
//! - **Limits.** Position limits of revolute and prismatic joints come from `<limit lower
//!   upper>`; continuous joints have `(-inf, +inf)` whatever `<limit>` says. A bound the URDF
//!   does not give is infinite, never zero: a joint without `<limit>` has infinite velocity and
//!   effort bounds (like Pinocchio), and so do `<limit>` elements missing
//!   the `velocity` or `effort` attribute. Exception, as in urdfdom: in URDF < 1.2 a `<limit>`
//!   without `lower`/`upper` means 0 for the missing bound (a diagnostic says so); in URDF
//!   ≥ 1.2 it means unbounded. A revolute or prismatic joint without `<limit>` (urdfdom rejects
//!   it) loads with unbounded position and a diagnostic. `lower > upper` and negative
//!   velocity/effort bounds are errors.
//! - **Mimic joints** load as independent joints ([`Joint::mimic_of`] records the tag), with a
//!   diagnostic, as Pinocchio does by default (also when the mimicked joint does not exist).
//! - **Collisions** are kept in [`Model::collisions`] (links in traversal order, each link's
//!   shapes in file order) for physics engines; the dynamics do not use them. A shape is
//!   placed like a frame: in the frame of the moving joint carrying its link,
//!   `placement = (link frame in that joint frame) · <collision><origin>`. urdfdom's rules:
//!   the first `<origin>` and `<geometry>` are read, and the first element inside
//!   `<geometry>` is the shape. A `<collision>` without `<geometry>`, a shape, or one of the
//!   shape's attributes (`box size`, `cylinder radius length`, `sphere radius`,
//!   `mesh filename`) is a [`ModelError::Missing`]; a zero or negative dimension is a
//!   [`ModelError::NonPositiveDimension`]; a shape other than box, cylinder, sphere and mesh
//!   (e.g. `capsule`) is skipped with a [`Diagnostic`]. Mesh `scale` defaults to `1 1 1`.
//! - **Visuals** are not loaded.
//! - **Meshes.** Each mesh (visual or collision) that cannot be found on disk gets a
//!   [`Diagnostic`] (a collision mesh is still loaded, as a [`Geometry::Mesh`] with
//!   `resolved: None`): `package://` URIs are resolved through [`UrdfOptions::packages`]
//!   (explicit directories, `ROS_PACKAGE_PATH`, `AMENT_PREFIX_PATH` / `CMAKE_PREFIX_PATH`, the
//!   URDF's ancestors: [`PackagePaths`]), and the diagnostic of one not found names the
//!   package and the places searched; relative paths are resolved
//!   against the URDF file's directory ([`Model::from_urdf_file`]) or cannot be resolved at
//!   all ([`Model::from_urdf_str`]). Malformed numbers in any geometry, visuals included, are
//!   errors (every number must be finite).
//! - **Not supported:** `floating`, `planar` (and non-standard `spherical`) joints are a typed
//!   error naming the joint; use a fixed base.
//! - **Errors** ([`ModelError`]) name the link, joint or attribute at fault, and
//!   [`Model::from_urdf_file`] wraps them in [`ModelError::InFile`] naming the file.
//!
//! # Limits (bounded time and memory on any input)
//! Before any XML parser runs, one linear byte scan of the text checks the size limits of
//! [`UrdfLimits`] (defaults in brackets), each a typed error naming the limit and what was found:
//! the text is at most `max_bytes` long (16 MiB, [`ModelError::TooLarge`]; checked before a file
//! is read), elements nest at most `max_depth` levels (32, `<robot>` being level 1; a URDF needs
//! about 5; [`ModelError::TooDeep`]), the document has at most `max_nodes` elements, attributes,
//! comments, processing instructions and CDATA sections together (500,000;
//! [`ModelError::TooManyNodes`]), and `<robot>` has at most `max_joints` `<joint>` children
//! (10,000) and `max_joints + 1` `<link>` children ([`ModelError::TooMany`]).
//!
//! # Magnitude bounds
//! Every number must be finite; these must also be physically meaningful, or
//! [`ModelError::OutOfRange`] names the element and attribute: lengths (`<origin xyz>`,
//! `<box size>`, `<cylinder radius length>`, `<sphere radius>`, `<capsule radius length>`) and
//! `<mesh scale>` at most [`MAX_LENGTH`] (1e6 m) in magnitude, `<axis xyz>` components at most
//! 1e6, `<mass value>` at most [`MAX_MASS`] (1e9 kg), `<inertia>` entries at most
//! [`MAX_INERTIA`] (1e12 kg·m²), `<dynamics damping friction>` at most 1e12. With at most
//! `max_joints` joints these bounds keep every term of the equation of motion finite for
//! states within 1e6 (rad, m, per s, per s²). Joint `<limit>`s may be any finite number
//! (published URDFs write `lower="-1e16"` or `effort="1e30"` for "unlimited").
//!
//! # Example
//! ```
//! use loadshare_dynamics::{Axis, FrameKind, Model, UrdfOptions};
//!
//! let urdf = r#"<robot name="arm">
//!   <link name="base"/>
//!   <link name="upper"><inertial><origin xyz="0 0 0.2"/><mass value="2"/>
//!     <inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.004"/></inertial></link>
//!   <link name="tool"><inertial><mass value="0.5"/>
//!     <inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0" izz="1e-4"/></inertial></link>
//!   <joint name="shoulder" type="continuous"><parent link="base"/><child link="upper"/>
//!     <origin xyz="0 0 0.1"/><axis xyz="0 1 0"/></joint>
//!   <joint name="flange" type="fixed"><parent link="upper"/><child link="tool"/>
//!     <origin xyz="0 0 0.4"/></joint>
//! </robot>"#;
//! let model = Model::from_urdf_str(urdf, &UrdfOptions::default())?;
//! assert_eq!(model.nv(), 1); // the fixed joint is not a degree of freedom
//! assert_eq!(model.joints[0].axis, Axis::Y);
//! assert_eq!(model.joints[0].limits.effort, f64::INFINITY); // no <limit>: unbounded
//! // the tool is merged into the shoulder's body: 2.5 kg, centre of mass at z = 0.24 m
//! assert!((model.bodies[0].mass - 2.5).abs() < 1e-12);
//! assert!((model.bodies[0].com.z - 0.24).abs() < 1e-12);
//! // ... and stays available as a frame, 0.4 m above the shoulder joint
//! let tool = &model.frames[model.find_frame("tool")?];
//! assert_eq!((tool.kind, tool.parent_joint), (FrameKind::Link, Some(0)));
//! assert_eq!(tool.placement.translation.z, 0.4);
//! # Ok::<(), loadshare_dynamics::ModelError>(())
//! ```

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use nalgebra::{Matrix3, SymmetricEigen, Vector3};
use xml::{Element, Xml};

use crate::error::ModelError;
use crate::inertia::Inertia;
use crate::joint::{Axis, Joint, JointLimits, JointType};
use crate::model::{
    Collision, Diagnostic, Frame, FrameKind, Geometry, Link, Model, Visual, compute_subtree_end,
};
use crate::package::PackagePaths;
use crate::placement::Placement;
use crate::read_limited::{ReadLimitedError, read_limited};

/// Largest length (m) the loader accepts in `<origin xyz>` and geometry dimensions.
pub const MAX_LENGTH: f64 = 1e6;
/// Largest link mass (kg) the loader accepts.
pub const MAX_MASS: f64 = 1e9;
/// Largest magnitude of an `<inertia>` entry (kg·m²) the loader accepts.
pub const MAX_INERTIA: f64 = 1e12;

/// Size limits of the loader, checked by a linear byte scan before any XML parser runs (see the
/// `urdf` module docs, "Limits"). `UrdfLimits::default()` is what every loader function
/// without options uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct UrdfLimits {
    /// Largest text accepted, in bytes (default 16 MiB).
    pub max_bytes: usize,
    /// Deepest element nesting accepted, `<robot>` being level 1 (default 32).
    pub max_depth: usize,
    /// Most elements, attributes, comments, processing instructions and CDATA sections
    /// together (default 500,000: about 300 MB and 0.5 s of parsing at most).
    pub max_nodes: usize,
    /// Most `<joint>` elements (fixed ones included; default 10,000); `<link>`s may be one more.
    pub max_joints: usize,
}

impl Default for UrdfLimits {
    fn default() -> Self {
        Self {
            max_bytes: 16 << 20,
            max_depth: 32,
            max_nodes: 500_000,
            max_joints: 10_000,
        }
    }
}

/// Relative tolerance of the inertia checks: a principal moment may be as low as
/// `-INERTIA_REL_TOL · trace`, and `a + b >= c - INERTIA_REL_TOL · trace`.
pub const INERTIA_REL_TOL: f64 = 1e-6;

/// Options of the URDF loader ([`Model::from_urdf_file`], [`Model::from_urdf_str`]);
/// `UrdfOptions::default()`: strict inertia checks, default limits, meshes resolved against
/// the file's directory (none for text).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct UrdfOptions {
    /// `true` (default): an inertia tensor with a negative principal moment or violating the
    /// triangle inequality is an error ([`ModelError::InertiaNotPositive`],
    /// [`ModelError::InertiaTriangle`]). `false`: it is loaded as written (as Pinocchio does)
    /// with a [`Diagnostic`] — many published URDFs have such tensors (example-robot-data's
    /// Allegro hand, ANYmal C, Unitree B1/Go1 bases, PR2, Romeo). Negative mass is always an
    /// error.
    pub strict_inertia: bool,
    /// Size limits (see [`UrdfLimits`]).
    pub limits: UrdfLimits,
    /// The directory relative mesh paths resolve against. `None` (default): the URDF file's
    /// directory for [`Model::from_urdf_file`]; for [`Model::from_urdf_str`], relative mesh
    /// paths are not resolved (a diagnostic says so). (`package://` directories will go here
    /// too.)
    pub mesh_dir: Option<PathBuf>,
    /// Where `package://` mesh URIs are looked for ([`PackagePaths`]: explicit directories,
    /// then `ROS_PACKAGE_PATH`, `AMENT_PREFIX_PATH`, `CMAKE_PREFIX_PATH`, then the URDF's
    /// ancestors). Default: no explicit directory, the process's environment.
    pub packages: PackagePaths,
}

impl Default for UrdfOptions {
    fn default() -> Self {
        Self {
            strict_inertia: true,
            limits: UrdfLimits::default(),
            mesh_dir: None,
            packages: PackagePaths::from_env(Vec::new()),
        }
    }
}

impl Model {
    /// Loads a fixed-base model from a URDF file (see the `urdf` module docs for the
    /// conventions). Relative mesh paths are resolved against `options.mesh_dir`, by default
    /// the file's directory.
    ///
    /// Errors name the file ([`ModelError::Io`] or [`ModelError::InFile`]; use
    /// [`ModelError::cause`] for the underlying error).
    pub fn from_urdf_file(
        path: impl AsRef<Path>,
        options: &UrdfOptions,
    ) -> Result<Model, ModelError> {
        let path = path.as_ref();
        let in_file = |e: ModelError| ModelError::InFile {
            path: path.to_path_buf(),
            error: Box::new(e),
        };
        let limit = options.limits.max_bytes;
        let text = read_limited(path, limit as u64).map_err(|e| match e {
            ReadLimitedError::Io(error) => ModelError::Io {
                path: path.to_path_buf(),
                error,
            },
            // A stream or a growing file: only "more than the limit" is known.
            ReadLimitedError::TooLarge { found, .. } => in_file(ModelError::TooLarge {
                limit,
                found: found.unwrap_or(limit as u64 + 1),
            }),
            e @ (ReadLimitedError::NotUtf8 { .. } | ReadLimitedError::NotAFile { .. }) => {
                ModelError::Io {
                    path: path.to_path_buf(),
                    error: std::io::Error::new(std::io::ErrorKind::InvalidData, e.to_string()),
                }
            }
        })?;
        let dir = match &options.mesh_dir {
            Some(d) => Some(d.as_path()),
            None => path.parent().map(|d| {
                if d.as_os_str().is_empty() {
                    Path::new(".")
                } else {
                    d
                }
            }),
        };
        load(&text, dir, options).map_err(in_file)
    }

    /// Loads a fixed-base model from URDF text (see the `urdf` module docs). Relative
    /// mesh paths are resolved against `options.mesh_dir` (by default not at all: a diagnostic
    /// says so).
    pub fn from_urdf_str(urdf: &str, options: &UrdfOptions) -> Result<Model, ModelError> {
        load(urdf, options.mesh_dir.as_deref(), options)
    }
}

/// Where a URDF's meshes are looked for: relative paths against `dir`, `package://` URIs
/// through `packages` (whose last fallback starts at `dir`).
#[derive(Clone, Copy)]
struct MeshPaths<'a> {
    dir: Option<&'a Path>,
    packages: &'a PackagePaths,
}

/// The loader: `base_dir` resolves relative mesh paths.
fn load(urdf: &str, base_dir: Option<&Path>, options: &UrdfOptions) -> Result<Model, ModelError> {
    scan(urdf, &options.limits)?;
    let mut root: Element = urdf
        .parse()
        .map_err(|e: xml::BuilderError| ModelError::Xml {
            message: e.to_string(),
        })?;
    if root.name != "robot" {
        return Err(ModelError::NotARobot {
            found: root.name.clone(),
        });
    }
    check_names(&root, "<robot>")?;
    if urdf_version(&root) >= (1, 1) {
        check_quat_rpy(&root, "<robot>")?;
    }
    let mut diagnostics = Vec::new();
    let raw = preprocess(
        &mut root,
        MeshPaths {
            dir: base_dir,
            packages: &options.packages,
        },
        &mut diagnostics,
    )?;
    let robot = read_robot(&root)?;
    build(&robot, &raw, diagnostics, options)
}

// ---------------------------------------------------------------------------------------------
// Limits: file size and a linear byte scan before any parser runs.
// ---------------------------------------------------------------------------------------------

/// Checks the [`UrdfLimits`] on the raw text in one pass over its bytes, before any parser
/// runs: size, nesting depth, node count, and the number of `<joint>` and `<link>` children of
/// the root. Exact for well-formed XML (comments, CDATA, processing instructions, the DOCTYPE
/// with its internal subset, and quoted attribute values are skipped); on malformed text it
/// stops at the end and leaves the diagnosis to the parser.
fn scan(text: &str, limits: &UrdfLimits) -> Result<(), ModelError> {
    if text.len() > limits.max_bytes {
        return Err(ModelError::TooLarge {
            limit: limits.max_bytes,
            found: text.len() as u64,
        });
    }
    let b = text.as_bytes();
    let line_at = |i: usize| 1 + b[..i.min(b.len())].iter().filter(|&&c| c == b'\n').count();
    let find = |from: usize, pat: &[u8]| {
        b.get(from..)
            .and_then(|rest| rest.windows(pat.len()).position(|w| w == pat))
            .map_or(b.len(), |k| from + k + pat.len())
    };
    let (mut depth, mut nodes, mut joints, mut links) = (0usize, 0usize, 0usize, 0usize);
    // Where the node limit was passed: the scan goes on to count joints and links, the more
    // telling limit when both are passed.
    let mut too_many_nodes_at = None;
    let mut i = 0;
    while let Some(k) = b[i..].iter().position(|&c| c == b'<') {
        let start = i + k;
        let rest = &b[start..];
        let mut count = |n: usize, at: usize| {
            nodes += n;
            if nodes > limits.max_nodes && too_many_nodes_at.is_none() {
                too_many_nodes_at = Some(at);
            }
        };
        if rest.starts_with(b"<!--") {
            count(1, start);
            i = find(start + 4, b"-->");
        } else if rest.starts_with(b"<![CDATA[") {
            count(1, start);
            i = find(start + 9, b"]]>");
        } else if rest.starts_with(b"<?") {
            count(1, start);
            i = find(start + 2, b"?>");
        } else if rest.starts_with(b"<!") {
            // A declaration (DOCTYPE): up to the `>` outside quotes and `[...]`.
            let (mut j, mut brackets, mut quote) = (start + 2, 0usize, None);
            while j < b.len() {
                match (quote, b[j]) {
                    (Some(q), c) if c == q => quote = None,
                    (Some(_), _) => {}
                    (None, c @ (b'"' | b'\'')) => quote = Some(c),
                    (None, b'[') => brackets += 1,
                    (None, b']') => brackets = brackets.saturating_sub(1),
                    (None, b'>') if brackets == 0 => break,
                    _ => {}
                }
                j += 1;
            }
            i = (j + 1).min(b.len());
        } else if rest.starts_with(b"</") {
            depth = depth.saturating_sub(1);
            i = find(start + 2, b">");
        } else {
            // A start tag: its name, attributes (one `=` each outside quotes), and whether it
            // closes itself.
            let name_end = rest[1..]
                .iter()
                .position(|c| c.is_ascii_whitespace() || matches!(c, b'/' | b'>'))
                .map_or(rest.len(), |e| e + 1);
            let name = &rest[1..name_end];
            let (mut j, mut quote, mut attributes) = (start + name_end, None, 0usize);
            while j < b.len() {
                match (quote, b[j]) {
                    (Some(q), c) if c == q => quote = None,
                    (Some(_), _) => {}
                    (None, c @ (b'"' | b'\'')) => quote = Some(c),
                    (None, b'=') => attributes += 1,
                    (None, b'>') => break,
                    _ => {}
                }
                j += 1;
            }
            count(1 + attributes, start);
            let self_closing = j > start && b.get(j - 1) == Some(&b'/');
            if depth == 1 {
                if name == b"joint" {
                    joints += 1;
                } else if name == b"link" {
                    links += 1;
                }
            }
            if !self_closing {
                depth += 1;
                if depth > limits.max_depth {
                    return Err(ModelError::TooDeep {
                        limit: limits.max_depth,
                        element: String::from_utf8_lossy(name).into_owned(),
                        line: line_at(start),
                    });
                }
            }
            i = (j + 1).min(b.len());
        }
        if i >= b.len() {
            break;
        }
    }
    if joints > limits.max_joints {
        return Err(ModelError::TooMany {
            what: "joint",
            limit: limits.max_joints,
            found: joints,
        });
    }
    let max_links = limits.max_joints.saturating_add(1);
    if links > max_links {
        return Err(ModelError::TooMany {
            what: "link",
            limit: max_links,
            found: links,
        });
    }
    match too_many_nodes_at {
        Some(at) => Err(ModelError::TooManyNodes {
            limit: limits.max_nodes,
            line: line_at(at),
        }),
        None => Ok(()),
    }
}

// ---------------------------------------------------------------------------------------------
// Raw XML pass: validation of every number, presence facts, urdfdom's defaults.
// ---------------------------------------------------------------------------------------------

/// Facts of the raw document the typed reading does not carry: `<limit>` presence and the
/// resolved mesh files.
#[derive(Debug)]
struct RawDoc {
    robot: String,
    links: Vec<RawLink>,
    joints: Vec<RawJoint>,
}

#[derive(Debug)]
struct RawLink {
    /// The `<collision>`s left in the tree for the typed reading, in file order.
    collisions: Vec<RawCollision>,
    /// The `<visual>`s that could be read, in file order (read here, leniently: a visual that
    /// cannot be read is a diagnostic, never an error).
    visuals: Vec<RawVisual>,
}

#[derive(Debug)]
struct RawVisual {
    name: Option<String>,
    origin: Pose,
    geometry: Geometry,
    rgba: Option<[f64; 4]>,
}

#[derive(Debug)]
struct RawCollision {
    /// The mesh file on disk, for a mesh that was found.
    resolved: Option<PathBuf>,
}

#[derive(Debug)]
struct RawJoint {
    /// `<limit>` present.
    has_limit: bool,
}

/// Number of numeric components of attribute `attr` of element `tag`, if it is numeric.
fn numeric_arity(tag: &str, attr: &str) -> Option<usize> {
    Some(match (tag, attr) {
        ("origin", "xyz" | "rpy") => 3,
        ("origin", "quat_xyzw") => 4,
        ("mass", "value") => 1,
        ("inertia", "ixx" | "ixy" | "ixz" | "iyy" | "iyz" | "izz") => 1,
        ("axis", "xyz") => 3,
        (
            "limit",
            "lower" | "upper" | "effort" | "velocity" | "acceleration" | "deceleration" | "jerk",
        ) => 1,
        ("dynamics", "damping" | "friction") => 1,
        ("mimic", "multiplier" | "offset") => 1,
        ("box", "size") => 3,
        ("cylinder" | "capsule", "radius" | "length") => 1,
        ("sphere", "radius") => 1,
        ("mesh", "scale") => 3,
        ("color", "rgba") => 4,
        (
            "safety_controller",
            "soft_lower_limit" | "soft_upper_limit" | "k_position" | "k_velocity",
        ) => 1,
        ("calibration", "rising" | "falling") => 1,
        _ => return None,
    })
}

/// An attribute value for an error message: cut after 80 characters (with `…`), since a
/// hostile one may be megabytes long.
fn shortened(value: &str) -> String {
    match value.char_indices().nth(80) {
        Some((at, _)) => format!("{}…", &value[..at]),
        None => value.to_string(),
    }
}

/// The largest magnitude accepted for numeric attribute `attr` of element `tag`, with its unit
/// (see the module docs, "Magnitude bounds"); `None`: any finite number.
fn magnitude_bound(tag: &str, attr: &str) -> Option<(f64, &'static str)> {
    Some(match (tag, attr) {
        ("origin", "xyz")
        | ("box", "size")
        | ("cylinder" | "capsule", "radius" | "length")
        | ("sphere", "radius") => (MAX_LENGTH, " m"),
        ("mesh", "scale") | ("axis", "xyz") => (1e6, ""),
        ("mass", "value") => (MAX_MASS, " kg"),
        ("inertia", _) => (MAX_INERTIA, " kg·m²"),
        ("dynamics", "damping" | "friction") => (1e12, ""),
        _ => return None,
    })
}

/// Checks every numeric attribute under `elem` (finite numbers, right count, within the
/// magnitude bounds).
fn check_numbers(elem: &Element, path: &str) -> Result<(), ModelError> {
    // By name, so that the error for an element with several bad attributes is deterministic
    // (RustyXML keeps them in a hash map).
    let mut attributes: Vec<(&String, &String)> = elem
        .attributes
        .iter()
        .map(|((attr, _), value)| (attr, value))
        .collect();
    attributes.sort_unstable();
    for (attr, value) in attributes {
        if let Some(n) = numeric_arity(&elem.name, attr) {
            let parsed: Vec<Option<f64>> = value
                .split_whitespace()
                .map(|s| s.parse::<f64>().ok().filter(|v| v.is_finite()))
                .collect();
            if parsed.len() != n || parsed.iter().any(Option::is_none) {
                return Err(ModelError::InvalidNumber {
                    element: path.to_string(),
                    attribute: attr.clone(),
                    value: shortened(value),
                    expected: if n == 1 {
                        "a finite number".to_string()
                    } else {
                        format!("{n} finite numbers")
                    },
                });
            }
            if let Some((limit, unit)) = magnitude_bound(&elem.name, attr)
                && parsed.iter().flatten().any(|v| v.abs() > limit)
            {
                return Err(ModelError::OutOfRange {
                    element: path.to_string(),
                    attribute: attr.clone(),
                    value: shortened(value),
                    limit,
                    unit,
                });
            }
        }
    }
    for child in child_elements(elem) {
        check_numbers(child, &format!("{path} <{}>", child.name))?;
    }
    Ok(())
}

/// Whether `name` is an XML name (`NameStartChar NameChar*`, with every non-ASCII character
/// accepted). RustyXML accepts some malformed names (`a="1"0b="2"` reads as attribute `0b`)
/// that a stricter parser would reject: they are errors here, naming the element.
fn is_xml_name(name: &str) -> bool {
    let mut chars = name.chars();
    let start = |c: char| c.is_ascii_alphabetic() || c == '_' || c == ':' || !c.is_ascii();
    chars.next().is_some_and(start)
        && chars.all(|c| start(c) || c.is_ascii_digit() || c == '-' || c == '.')
}

/// Rejects malformed element and attribute names anywhere in the document, naming where.
fn check_names(elem: &Element, path: &str) -> Result<(), ModelError> {
    if !is_xml_name(&elem.name) {
        return Err(ModelError::Xml {
            message: format!("invalid element name <{}> in {path}", elem.name),
        });
    }
    for (name, _) in elem.attributes.keys() {
        if !is_xml_name(name) {
            return Err(ModelError::Xml {
                message: format!("invalid attribute name \"{name}\" in {path}"),
            });
        }
    }
    for c in child_elements(elem) {
        let p = child_path(c, path);
        check_names(c, &p)?;
    }
    Ok(())
}

/// URDF ≥ 1.1: an `<origin>` may give `rpy` or `quat_xyzw`, not both.
fn check_quat_rpy(elem: &Element, path: &str) -> Result<(), ModelError> {
    if elem.name == "origin"
        && let (Some(q), Some(_)) = (attr(elem, "quat_xyzw"), attr(elem, "rpy"))
    {
        return Err(ModelError::InvalidNumber {
            element: path.to_string(),
            attribute: "quat_xyzw".into(),
            value: q.to_string(),
            expected: "allowed together with rpy (give one orientation)".into(),
        });
    }
    for c in child_elements(elem) {
        let p = child_path(c, path);
        check_quat_rpy(c, &p)?;
    }
    Ok(())
}

/// How error messages name child element `c` of the element at `path`: a link or joint by its
/// name, anything else by its tag under the parent's path.
fn child_path(c: &Element, path: &str) -> String {
    match (c.name.as_str(), attr(c, "name")) {
        (tag @ ("link" | "joint"), Some(n)) => format!("{tag} \"{n}\""),
        (tag, _) => format!("{path} <{tag}>"),
    }
}

fn child_elements(elem: &Element) -> impl Iterator<Item = &Element> {
    elem.children.iter().filter_map(|c| match c {
        Xml::ElementNode(e) => Some(e),
        _ => None,
    })
}

fn child<'a>(elem: &'a Element, name: &str) -> Option<&'a Element> {
    child_elements(elem).find(|e| e.name == name)
}

fn child_mut<'a>(elem: &'a mut Element, name: &str) -> Option<&'a mut Element> {
    elem.children.iter_mut().find_map(|c| match c {
        Xml::ElementNode(e) if e.name == name => Some(e),
        _ => None,
    })
}

fn attr<'a>(elem: &'a Element, name: &str) -> Option<&'a str> {
    elem.get_attribute(name, None)
}

/// Parses a scalar attribute already validated by [`check_numbers`].
fn attr_f64(elem: &Element, name: &str) -> Option<f64> {
    attr(elem, name).and_then(|v| v.trim().parse().ok())
}

/// Keeps only the first child element called `name` (urdfdom reads the first one; a strict
/// reader would reject duplicates), with a diagnostic if any was dropped.
fn keep_first(elem: &mut Element, name: &str, owner: &str, diags: &mut Vec<Diagnostic>) {
    let mut seen = false;
    let mut dropped = 0;
    elem.children.retain(|c| match c {
        Xml::ElementNode(e) if e.name == name => {
            if seen {
                dropped += 1;
                false
            } else {
                seen = true;
                true
            }
        }
        _ => true,
    });
    if dropped > 0 {
        diags.push(Diagnostic {
            element: owner.to_string(),
            message: format!("{dropped} extra <{name}> element(s) ignored (the first one is used)"),
        });
    }
}

/// The URDF version `(major, minor)` of `<robot version>`; missing or malformed is 1.0
/// (as urdfdom).
fn urdf_version(root: &Element) -> (u32, u32) {
    attr(root, "version")
        .and_then(|v| {
            let (a, b) = v.trim().split_once('.')?;
            Some((a.parse().ok()?, b.parse().ok()?))
        })
        .unwrap_or((1, 0))
}

/// Validates the raw document, records presence facts, reports meshes, and rewrites the
/// tree into what the typed reading ([`read_robot`]) takes, with the intended meaning (geometry removed, absent
/// velocity/effort bounds written as `inf`, unused elements removed).
fn preprocess(
    root: &mut Element,
    meshes: MeshPaths<'_>,
    diags: &mut Vec<Diagnostic>,
) -> Result<RawDoc, ModelError> {
    let robot = attr(root, "name").unwrap_or("").to_string();
    let v11 = urdf_version(root) >= (1, 1);
    let v12 = urdf_version(root) >= (1, 2);
    // The robot's named materials, for the visuals that name one (the first of a name wins).
    let mut materials: Vec<(String, [f64; 4])> = Vec::new();
    for m in child_elements(root).filter(|e| e.name == "material") {
        if let (Some(name), Some(rgba)) = (attr(m, "name"), material_rgba(m))
            && !materials.iter().any(|(n, _)| n == name)
        {
            materials.push((name.to_string(), rgba));
        }
    }
    let looks = Looks {
        materials: &materials,
        v11,
    };
    let mut links = Vec::new();
    let mut joints = Vec::new();
    let mut n_links = 0usize;
    let mut n_joints = 0usize;
    // Only <link> and <joint> matter for dynamics.
    root.children.retain(|c| match c {
        Xml::ElementNode(e) => e.name == "link" || e.name == "joint",
        _ => false,
    });
    for c in root.children.iter_mut() {
        let Xml::ElementNode(e) = c else { continue };
        if e.name == "link" {
            n_links += 1;
            let name = attr(e, "name").ok_or_else(|| ModelError::Missing {
                element: format!("<link> #{n_links} (file order)"),
                what: "attribute name".to_string(),
            })?;
            let name = name.to_string();
            let (collisions, visuals) = preprocess_link(e, &name, meshes, &looks, diags)?;
            links.push(RawLink {
                collisions,
                visuals,
            });
        } else {
            n_joints += 1;
            let name = attr(e, "name").ok_or_else(|| ModelError::Missing {
                element: format!("<joint> #{n_joints} (file order)"),
                what: "attribute name".to_string(),
            })?;
            let name = name.to_string();
            joints.push(preprocess_joint(e, &name, v12, diags)?);
        }
    }
    Ok(RawDoc {
        robot,
        links,
        joints,
    })
}

/// What a `<visual>` needs from the rest of the document: the robot's named materials and the
/// URDF version (1.1 allows `quat_xyzw` origins).
struct Looks<'a> {
    materials: &'a [(String, [f64; 4])],
    v11: bool,
}

/// `<color rgba>` of a `<material>`, each entry clamped to 0…1; `None` without one (a texture
/// only) or with a malformed one.
fn material_rgba(material: &Element) -> Option<[f64; 4]> {
    let rgba: [f64; 4] = attr_numbers(child(material, "color")?, "rgba")?;
    Some(rgba.map(|c| {
        if c.is_finite() {
            c.clamp(0.0, 1.0)
        } else {
            1.0
        }
    }))
}

/// Reads one `<visual>` of link `link` leniently: what cannot be read (no geometry, an
/// unsupported or malformed shape) is a diagnostic and `None` (a visual is never needed for
/// dynamics, and urdfdom's strictness on it would refuse robots that load for everything
/// else). Numbers were checked by [`check_numbers`].
fn preprocess_visual(
    g: &Element,
    link: &str,
    meshes: MeshPaths<'_>,
    looks: &Looks<'_>,
    diags: &mut Vec<Diagnostic>,
) -> Option<RawVisual> {
    let mut skip = |why: String| {
        diags.push(Diagnostic {
            element: link.to_string(),
            message: format!("<visual> {why}: not drawn (the collision shapes stand in)"),
        });
        None
    };
    let Some(shape) = child(g, "geometry").and_then(|geo| child_elements(geo).next()) else {
        return skip("without a shape".into());
    };
    let positive = |a: &str| attr_f64(shape, a).filter(|v| *v > 0.0);
    let geometry = match &*shape.name {
        "box" => match attr_numbers::<3>(shape, "size") {
            Some(size) if size.iter().all(|v| *v > 0.0) => Geometry::Box {
                size: Vector3::from(size),
            },
            _ => return skip("<box> without a positive size".into()),
        },
        "cylinder" => match (positive("radius"), positive("length")) {
            (Some(radius), Some(length)) => Geometry::Cylinder { radius, length },
            _ => return skip("<cylinder> without a positive radius and length".into()),
        },
        "sphere" => match positive("radius") {
            Some(radius) => Geometry::Sphere { radius },
            None => return skip("<sphere> without a positive radius".into()),
        },
        "mesh" => match attr(shape, "filename") {
            None => return skip("mesh without filename".into()),
            Some(file) => Geometry::Mesh {
                filename: file.to_string(),
                scale: attr_numbers::<3>(shape, "scale")
                    .map_or_else(|| Vector3::repeat(1.0), Vector3::from),
                resolved: mesh_on_disk(file, "visual", link, meshes, diags),
            },
        },
        other => return skip(format!("shape <{other}> is not supported")),
    };
    let rgba = child(g, "material").and_then(|m| {
        material_rgba(m).or_else(|| {
            let name = attr(m, "name")?;
            looks
                .materials
                .iter()
                .find(|(n, _)| n == name)
                .map(|(_, c)| *c)
        })
    });
    Some(RawVisual {
        name: attr(g, "name").map(str::to_string),
        origin: read_origin(g, looks.v11),
        geometry,
        rgba,
    })
}

/// Validates a `<link>` and leaves only what [`read_link`] reads: `<inertial>` and the
/// supported `<collision>`s. Returns what the loader learnt about each kept collision, in
/// order, and the link's readable `<visual>`s ([`preprocess_visual`]).
fn preprocess_link(
    e: &mut Element,
    name: &str,
    meshes: MeshPaths<'_>,
    looks: &Looks<'_>,
    diags: &mut Vec<Diagnostic>,
) -> Result<(Vec<RawCollision>, Vec<RawVisual>), ModelError> {
    let path = format!("link \"{name}\"");
    check_numbers(e, &path)?;
    let mut kept = Vec::with_capacity(e.children.len());
    let mut collisions = Vec::new();
    let mut visuals = Vec::new();
    for c in std::mem::take(&mut e.children) {
        let Xml::ElementNode(mut g) = c else { continue };
        match &*g.name {
            "inertial" => kept.push(Xml::ElementNode(g)),
            "collision" => {
                if let Some(raw) = preprocess_collision(&mut g, name, meshes, diags)? {
                    collisions.push(raw);
                    kept.push(Xml::ElementNode(g));
                }
            }
            "visual" => {
                if let Some(v) = preprocess_visual(&g, name, meshes, looks, diags) {
                    visuals.push(v);
                }
            }
            _ => {}
        }
    }
    e.children = kept;
    keep_first(e, "inertial", name, diags);
    if let Some(inertial) = child_mut(e, "inertial") {
        inertial.children.retain(|c| match c {
            Xml::ElementNode(g) => matches!(&*g.name, "origin" | "mass" | "inertia"),
            _ => false,
        });
        for tag in ["origin", "mass", "inertia"] {
            keep_first(inertial, tag, name, diags);
        }
        let mass_ok = child(inertial, "mass").is_some_and(|m| attr(m, "value").is_some());
        if !mass_ok {
            return Err(ModelError::Missing {
                element: format!("{path} <inertial>"),
                what: "<mass value=...>".to_string(),
            });
        }
        let inserted = child(inertial, "inertia").is_none();
        if inserted {
            diags.push(Diagnostic {
                element: name.to_string(),
                message: "<inertial> without <inertia>: loaded as a point mass (urdfdom rejects \
                          this)"
                    .to_string(),
            });
            inertial
                .children
                .push(Xml::ElementNode(Element::new("inertia".into(), None, [])));
        }
        let inertia = child_mut(inertial, "inertia").expect("inserted above");
        let mut missing = Vec::new();
        for k in ["ixx", "ixy", "ixz", "iyy", "iyz", "izz"] {
            if inertia.get_attribute(k, None).is_none() {
                inertia.set_attribute(k.into(), None, "0".into());
                missing.push(k);
            }
        }
        if !missing.is_empty() && !inserted {
            diags.push(Diagnostic {
                element: name.to_string(),
                message: format!(
                    "<inertia> without {}: taken as 0 (urdfdom rejects this)",
                    missing.join(", ")
                ),
            });
        }
    }
    Ok((collisions, visuals))
}

/// Validates one `<collision>` of link `link` (numbers already checked by [`check_numbers`])
/// and trims it to what [`read_link`] reads: the first `<origin>`, the first `<geometry>` and in it
/// the first element (the shape), as urdfdom does. `Ok(None)`: an unsupported shape, skipped
/// with a diagnostic (the caller drops the element).
fn preprocess_collision(
    g: &mut Element,
    link: &str,
    meshes: MeshPaths<'_>,
    diags: &mut Vec<Diagnostic>,
) -> Result<Option<RawCollision>, ModelError> {
    let path = format!("link \"{link}\" <collision>");
    g.children.retain(|c| match c {
        Xml::ElementNode(x) => x.name == "origin" || x.name == "geometry",
        _ => false,
    });
    keep_first(g, "origin", link, diags);
    keep_first(g, "geometry", link, diags);
    let Some(geometry) = child_mut(g, "geometry") else {
        return Err(ModelError::Missing {
            element: path,
            what: "<geometry>".to_string(),
        });
    };
    let mut shapes = 0usize;
    geometry.children.retain(|c| {
        let is_shape = matches!(c, Xml::ElementNode(_));
        shapes += usize::from(is_shape);
        is_shape && shapes == 1
    });
    if shapes > 1 {
        diags.push(Diagnostic {
            element: link.to_string(),
            message: format!(
                "<collision> <geometry> with {shapes} shapes: only the first is used (as urdfdom)"
            ),
        });
    }
    let Some(shape) = child_elements(geometry).next() else {
        return Err(ModelError::Missing {
            element: format!("{path} <geometry>"),
            what: "a shape (<box>, <cylinder>, <sphere> or <mesh>)".to_string(),
        });
    };
    let (tag, required): (&'static str, &[&'static str]) = match &*shape.name {
        "box" => ("box", &["size"]),
        "cylinder" => ("cylinder", &["radius", "length"]),
        "sphere" => ("sphere", &["radius"]),
        "mesh" => ("mesh", &["filename"]),
        other => {
            diags.push(Diagnostic {
                element: link.to_string(),
                message: format!(
                    "<collision> shape <{other}> is not supported (box, cylinder, sphere, \
                     mesh): skipped"
                ),
            });
            return Ok(None);
        }
    };
    for &a in required {
        let Some(value) = attr(shape, a) else {
            return Err(ModelError::Missing {
                element: format!("{path} <geometry> <{tag}>"),
                what: format!("attribute {a}"),
            });
        };
        // Finite numbers of the right count (checked by `check_numbers`); here: positive.
        if a != "filename"
            && value
                .split_whitespace()
                .any(|v| v.parse::<f64>().is_ok_and(|v| v <= 0.0))
        {
            return Err(ModelError::NonPositiveDimension {
                link: link.to_string(),
                shape: tag,
                attribute: a,
                value: value.to_string(),
            });
        }
    }
    let resolved = match attr(shape, "filename") {
        Some(file) if tag == "mesh" => mesh_on_disk(file, "collision", link, meshes, diags),
        _ => None,
    };
    Ok(Some(RawCollision { resolved }))
}

/// The mesh file `file` of a `<visual>` or `<collision>` (`element`) of link `link` on disk,
/// or `None` with a diagnostic saying why it cannot be found.
fn mesh_on_disk(
    file: &str,
    element: &str,
    link: &str,
    meshes: MeshPaths<'_>,
    diags: &mut Vec<Diagnostic>,
) -> Option<PathBuf> {
    match resolve_mesh(file, meshes) {
        Ok(path) => Some(path),
        Err(why) => {
            diags.push(Diagnostic {
                element: link.to_string(),
                message: format!(
                    "<{element}> mesh \"{file}\" not resolved: {why} (geometry is not needed \
                     for dynamics; inertials are used)"
                ),
            });
            None
        }
    }
}

/// Where mesh file name `file` is on disk (`file://` stripped, a relative path joined to
/// `base_dir`), or why it cannot be found.
fn resolve_mesh(file: &str, meshes: MeshPaths<'_>) -> Result<PathBuf, String> {
    let base_dir = meshes.dir;
    if file.starts_with("package://") {
        return meshes.packages.resolve(file, base_dir);
    }
    if file.starts_with("http://") || file.starts_with("https://") {
        return Err("remote meshes are not fetched".into());
    }
    let local: PathBuf = if let Some(p) = file.strip_prefix("file://") {
        PathBuf::from(p)
    } else {
        let p = PathBuf::from(file);
        if p.is_absolute() {
            p
        } else if let Some(dir) = base_dir {
            dir.join(p)
        } else {
            return Err(
                "relative path, and the URDF was loaded from a string without a base directory"
                    .into(),
            );
        }
    };
    if local.exists() {
        Ok(local)
    } else {
        Err(format!("{} does not exist", local.display()))
    }
}

fn preprocess_joint(
    e: &mut Element,
    name: &str,
    v12: bool,
    diags: &mut Vec<Diagnostic>,
) -> Result<RawJoint, ModelError> {
    let path = format!("joint \"{name}\"");
    check_numbers(e, &path)?;
    let jtype = attr(e, "type")
        .ok_or_else(|| ModelError::Missing {
            element: path.clone(),
            what: "attribute type".to_string(),
        })?
        .to_string();
    if !matches!(&*jtype, "revolute" | "continuous" | "prismatic" | "fixed") {
        return Err(ModelError::UnsupportedJointType {
            joint: name.to_string(),
            joint_type: jtype,
        });
    }
    // Only what the dynamics uses.
    e.children.retain(|c| match c {
        Xml::ElementNode(g) => matches!(
            &*g.name,
            "origin" | "parent" | "child" | "axis" | "limit" | "dynamics" | "mimic"
        ),
        _ => false,
    });
    for tag in [
        "origin", "parent", "child", "axis", "limit", "dynamics", "mimic",
    ] {
        keep_first(e, tag, name, diags);
    }
    for role in ["parent", "child"] {
        if child(e, role).is_none_or(|p| attr(p, "link").is_none()) {
            return Err(ModelError::Missing {
                element: path.clone(),
                what: format!("<{role} link=...>"),
            });
        }
    }
    if child(e, "axis").is_some_and(|a| attr(a, "xyz").is_none()) {
        return Err(ModelError::Missing {
            element: format!("{path} <axis>"),
            what: "attribute xyz".to_string(),
        });
    }
    if child(e, "mimic").is_some_and(|m| attr(m, "joint").is_none()) {
        return Err(ModelError::Missing {
            element: format!("{path} <mimic>"),
            what: "attribute joint".to_string(),
        });
    }
    let fixed = jtype == "fixed";
    if fixed {
        // Limits, axis and dynamics of a fixed joint mean nothing (and must not fail).
        e.children.retain(|c| match c {
            Xml::ElementNode(g) => matches!(&*g.name, "origin" | "parent" | "child"),
            _ => false,
        });
    }
    let has_limit = child(e, "limit").is_some();
    if let Some(limit) = child_mut(e, "limit") {
        // URDF 1.2 acceleration/deceleration/jerk bounds are not used.
        for unused in ["acceleration", "deceleration", "jerk"] {
            limit.remove_attribute(unused, None);
        }
        if jtype == "continuous" {
            limit.remove_attribute("lower", None);
            limit.remove_attribute("upper", None);
        } else {
            let lower = attr_f64(limit, "lower");
            let upper = attr_f64(limit, "upper");
            if let (Some(lower), Some(upper)) = (lower, upper)
                && lower > upper
            {
                return Err(ModelError::InvalidLimits {
                    joint: name.to_string(),
                    lower,
                    upper,
                });
            }
            if !v12 && (lower.is_none() || upper.is_none()) {
                diags.push(Diagnostic {
                    element: name.to_string(),
                    message: format!(
                        "<limit> without {}: taken as 0 (URDF < 1.2 semantics, as urdfdom)",
                        match (lower, upper) {
                            (None, None) => "lower and upper",
                            (None, _) => "lower",
                            _ => "upper",
                        }
                    ),
                });
            }
        }
        for which in ["velocity", "effort"] {
            match attr_f64(limit, which) {
                Some(value) if value < 0.0 => {
                    return Err(ModelError::NegativeLimit {
                        joint: name.to_string(),
                        which,
                        value,
                    });
                }
                Some(_) => {}
                None => {
                    limit.set_attribute(which.into(), None, "inf".into());
                }
            }
        }
    } else if matches!(&*jtype, "revolute" | "prismatic") {
        diags.push(Diagnostic {
            element: name.to_string(),
            message: format!(
                "{jtype} joint without <limit> (urdfdom rejects this): loaded with unbounded \
                 position, velocity and effort"
            ),
        });
    }
    Ok(RawJoint { has_limit })
}

// ---------------------------------------------------------------------------------------------
// Typed reading of the validated tree (the one parse: no second XML parser).
// ---------------------------------------------------------------------------------------------

/// An `<origin>`: `xyz` (m) and `rpy` (rad), zero when absent.
#[derive(Clone, Copy, Debug, Default)]
struct Pose {
    xyz: [f64; 3],
    rpy: [f64; 3],
}

/// A `<link>` as the loader uses it: `<inertial>` (massless when absent) and the supported
/// `<collision>`s left by [`preprocess_link`], in file order.
#[derive(Debug)]
struct UrdfLink {
    name: String,
    inertial: UrdfInertial,
    collision: Vec<UrdfCollision>,
}

/// `<inertial>`: origin, `<mass value>` (kg), `<inertia>` `[ixx, ixy, ixz, iyy, iyz, izz]`.
#[derive(Debug, Default)]
struct UrdfInertial {
    origin: Pose,
    mass: f64,
    inertia: [f64; 6],
}

#[derive(Debug)]
struct UrdfCollision {
    name: Option<String>,
    origin: Pose,
    geometry: UrdfGeometry,
}

#[derive(Debug)]
enum UrdfGeometry {
    Box {
        size: [f64; 3],
    },
    Cylinder {
        radius: f64,
        length: f64,
    },
    Sphere {
        radius: f64,
    },
    Mesh {
        filename: String,
        scale: Option<[f64; 3]>,
    },
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum UrdfJointType {
    Fixed,
    Revolute,
    Continuous,
    Prismatic,
}

/// `<limit>` as written, urdfdom's defaults for what is absent (see [`read_joint`]).
#[derive(Clone, Copy, Debug, Default)]
struct UrdfLimit {
    lower: f64,
    upper: f64,
    velocity: f64,
    effort: f64,
}

#[derive(Debug)]
struct UrdfJoint {
    name: String,
    joint_type: UrdfJointType,
    origin: Pose,
    parent: String,
    child: String,
    axis: [f64; 3],
    limit: UrdfLimit,
    /// `<dynamics>` `(damping, friction)`, 0 for an absent attribute.
    dynamics: Option<(f64, f64)>,
    /// `<mimic joint>`.
    mimic: Option<String>,
}

#[derive(Debug)]
struct UrdfRobot {
    name: String,
    links: Vec<UrdfLink>,
    joints: Vec<UrdfJoint>,
}

/// `n` numbers of an attribute already validated by [`check_numbers`] (`None` when absent).
fn attr_numbers<const N: usize>(elem: &Element, name: &str) -> Option<[f64; N]> {
    let mut out = [0.0; N];
    let mut k = 0;
    for v in attr(elem, name)?
        .split_whitespace()
        .filter_map(|s| s.parse::<f64>().ok())
    {
        *out.get_mut(k)? = v;
        k += 1;
    }
    (k == N).then_some(out)
}

/// Roll, pitch, yaw of a quaternion `(x, y, z, w)` (normalised first; zero is the identity),
/// urdfdom_headers' `Rotation::getRPY`, with its ±0.99999 pitch cut-off.
fn quaternion_to_rpy([x, y, z, w]: [f64; 4]) -> [f64; 3] {
    let norm = (x * x + y * y + z * z + w * w).sqrt();
    let [x, y, z, w] = if norm > 0.0 {
        [x / norm, y / norm, z / norm, w / norm]
    } else {
        [0.0, 0.0, 0.0, 1.0]
    };
    let sin_pitch = -2.0 * (x * z - w * y);
    if sin_pitch <= -0.99999 {
        [0.0, -std::f64::consts::FRAC_PI_2, 2.0 * x.atan2(-y)]
    } else if sin_pitch >= 0.99999 {
        [0.0, std::f64::consts::FRAC_PI_2, 2.0 * (-x).atan2(y)]
    } else {
        let (sqx, sqy, sqz, sqw) = (x * x, y * y, z * z, w * w);
        [
            (2.0 * (y * z + w * x)).atan2(sqw - sqx - sqy + sqz),
            sin_pitch.asin(),
            (2.0 * (x * y + w * z)).atan2(sqw + sqx - sqy - sqz),
        ]
    }
}

/// The `<origin>` child of `elem` (the first, kept by [`preprocess`]); URDF ≥ 1.1
/// `quat_xyzw` gives the rpy (both together were refused by [`check_quat_rpy`]); before 1.1
/// it is ignored, as urdfdom does.
fn read_origin(elem: &Element, v11: bool) -> Pose {
    let Some(o) = child(elem, "origin") else {
        return Pose::default();
    };
    let rpy = match attr_numbers::<4>(o, "quat_xyzw") {
        Some(quat) if v11 => quaternion_to_rpy(quat),
        _ => attr_numbers(o, "rpy").unwrap_or_default(),
    };
    Pose {
        xyz: attr_numbers(o, "xyz").unwrap_or_default(),
        rpy,
    }
}

/// A required attribute (its presence checked by [`preprocess`]).
fn required(elem: &Element, name: &str, path: &str) -> Result<String, ModelError> {
    attr(elem, name)
        .map(str::to_string)
        .ok_or_else(|| ModelError::Missing {
            element: path.to_string(),
            what: format!("attribute {name}"),
        })
}

fn read_link(e: &Element, v11: bool) -> Result<UrdfLink, ModelError> {
    let name = required(e, "name", "<link>")?;
    let path = format!("link \"{name}\"");
    let inertial = match child(e, "inertial") {
        None => UrdfInertial::default(),
        Some(i) => {
            let mass = child(i, "mass")
                .and_then(|m| attr_f64(m, "value"))
                .ok_or_else(|| ModelError::Missing {
                    element: format!("{path} <inertial>"),
                    what: "<mass value=...>".to_string(),
                })?;
            let mut inertia = [0.0; 6];
            if let Some(t) = child(i, "inertia") {
                for (k, a) in ["ixx", "ixy", "ixz", "iyy", "iyz", "izz"]
                    .iter()
                    .enumerate()
                {
                    inertia[k] = attr_f64(t, a).unwrap_or(0.0);
                }
            }
            UrdfInertial {
                origin: read_origin(i, v11),
                mass,
                inertia,
            }
        }
    };
    let mut collision = Vec::new();
    for c in child_elements(e).filter(|c| c.name == "collision") {
        let missing = |what: &str| ModelError::Missing {
            element: format!("{path} <collision> <geometry>"),
            what: what.to_string(),
        };
        let shape = child(c, "geometry")
            .and_then(|g| child_elements(g).next())
            .ok_or_else(|| missing("a shape (<box>, <cylinder>, <sphere> or <mesh>)"))?;
        let number = |a: &str| attr_f64(shape, a).ok_or_else(|| missing(a));
        let geometry = match &*shape.name {
            "box" => UrdfGeometry::Box {
                size: attr_numbers(shape, "size").ok_or_else(|| missing("size"))?,
            },
            "cylinder" => UrdfGeometry::Cylinder {
                radius: number("radius")?,
                length: number("length")?,
            },
            "sphere" => UrdfGeometry::Sphere {
                radius: number("radius")?,
            },
            "mesh" => UrdfGeometry::Mesh {
                filename: required(shape, "filename", &format!("{path} <collision> <mesh>"))?,
                scale: attr_numbers(shape, "scale"),
            },
            // `preprocess_collision` keeps only the four shapes above.
            _ => return Err(missing("a shape (<box>, <cylinder>, <sphere> or <mesh>)")),
        };
        collision.push(UrdfCollision {
            name: attr(c, "name").map(str::to_string),
            origin: read_origin(c, v11),
            geometry,
        });
    }
    Ok(UrdfLink {
        name,
        inertial,
        collision,
    })
}

/// A `<joint>` after [`preprocess_joint`]. `<limit>` bounds that are absent: `lower`/`upper`
/// 0 before URDF 1.2 and ∓∞ from 1.2 (urdfdom); `velocity`/`effort` ∞ (written by
/// `preprocess_joint`). `<axis>` defaults to `1 0 0`.
fn read_joint(e: &Element, v11: bool, v12: bool) -> Result<UrdfJoint, ModelError> {
    let name = required(e, "name", "<joint>")?;
    let path = format!("joint \"{name}\"");
    let joint_type = match attr(e, "type") {
        Some("fixed") => UrdfJointType::Fixed,
        Some("revolute") => UrdfJointType::Revolute,
        Some("continuous") => UrdfJointType::Continuous,
        Some("prismatic") => UrdfJointType::Prismatic,
        other => {
            return Err(ModelError::UnsupportedJointType {
                joint: name,
                joint_type: other.unwrap_or("").to_string(),
            });
        }
    };
    let link = |role: &str| {
        child(e, role)
            .and_then(|l| attr(l, "link"))
            .map(str::to_string)
            .ok_or_else(|| ModelError::Missing {
                element: path.clone(),
                what: format!("<{role} link=...>"),
            })
    };
    let limit = child(e, "limit").map_or_else(UrdfLimit::default, |l| {
        let (lo, hi) = if v12 {
            (f64::NEG_INFINITY, f64::INFINITY)
        } else {
            (0.0, 0.0)
        };
        UrdfLimit {
            lower: attr_f64(l, "lower").unwrap_or(lo),
            upper: attr_f64(l, "upper").unwrap_or(hi),
            velocity: attr_f64(l, "velocity").unwrap_or(f64::INFINITY),
            effort: attr_f64(l, "effort").unwrap_or(f64::INFINITY),
        }
    });
    Ok(UrdfJoint {
        joint_type,
        origin: read_origin(e, v11),
        parent: link("parent")?,
        child: link("child")?,
        axis: child(e, "axis")
            .and_then(|a| attr_numbers(a, "xyz"))
            .unwrap_or([1.0, 0.0, 0.0]),
        limit,
        dynamics: child(e, "dynamics").map(|d| {
            (
                attr_f64(d, "damping").unwrap_or(0.0),
                attr_f64(d, "friction").unwrap_or(0.0),
            )
        }),
        mimic: child(e, "mimic")
            .and_then(|m| attr(m, "joint"))
            .map(str::to_string),
        name,
    })
}

/// The typed robot from the tree [`preprocess`] validated and trimmed.
fn read_robot(root: &Element) -> Result<UrdfRobot, ModelError> {
    let version = urdf_version(root);
    let (v11, v12) = (version >= (1, 1), version >= (1, 2));
    let mut links = Vec::new();
    let mut joints = Vec::new();
    for e in child_elements(root) {
        match &*e.name {
            "link" => links.push(read_link(e, v11)?),
            "joint" => joints.push(read_joint(e, v11, v12)?),
            _ => {}
        }
    }
    Ok(UrdfRobot {
        name: attr(root, "name").unwrap_or("").to_string(),
        links,
        joints,
    })
}

// ---------------------------------------------------------------------------------------------
// Model construction from the typed robot.
// ---------------------------------------------------------------------------------------------

/// `R = Rz(y) Ry(p) Rx(r)` (URDF fixed-axis roll-pitch-yaw).
pub fn urdf_rpy_to_rotation(rpy: [f64; 3]) -> Matrix3<f64> {
    let (sr, cr) = rpy[0].sin_cos();
    let (sp, cp) = rpy[1].sin_cos();
    let (sy, cy) = rpy[2].sin_cos();
    Matrix3::new(
        cy * cp,
        cy * sp * sr - sy * cr,
        cy * sp * cr + sy * sr,
        sy * cp,
        sy * sp * sr + cy * cr,
        sy * sp * cr - cy * sr,
        -sp,
        cp * sr,
        cp * cr,
    )
}

fn pose_to_placement(pose: &Pose) -> Placement {
    Placement {
        rotation: urdf_rpy_to_rotation(pose.rpy),
        translation: Vector3::from(pose.xyz),
    }
}

/// Validates and converts a link's `<inertial>` into its inertia in link frame.
fn link_inertia(
    link: &UrdfLink,
    options: &UrdfOptions,
    diagnostics: &mut Vec<Diagnostic>,
) -> Result<Inertia, ModelError> {
    let i = &link.inertial;
    let mass = i.mass;
    if mass < 0.0 {
        return Err(ModelError::NegativeMass {
            link: link.name.clone(),
            mass,
        });
    }
    let [ixx, ixy, ixz, iyy, iyz, izz] = i.inertia;
    let tensor = Matrix3::new(ixx, ixy, ixz, ixy, iyy, iyz, ixz, iyz, izz);
    let mut moments = SymmetricEigen::new(tensor).eigenvalues;
    moments
        .as_mut_slice()
        .sort_by(|a, b| a.partial_cmp(b).unwrap_or(std::cmp::Ordering::Equal));
    let moments = [moments[0], moments[1], moments[2]];
    let tol = INERTIA_REL_TOL * (ixx.abs() + iyy.abs() + izz.abs());
    let invalid = if moments[0] < -tol {
        Some(ModelError::InertiaNotPositive {
            link: link.name.clone(),
            moments,
        })
    } else if moments[0] + moments[1] < moments[2] - tol {
        Some(ModelError::InertiaTriangle {
            link: link.name.clone(),
            moments,
        })
    } else {
        None
    };
    if let Some(e) = invalid {
        if options.strict_inertia {
            return Err(e);
        }
        diagnostics.push(Diagnostic {
            element: link.name.clone(),
            message: format!("{e}; loaded as written (UrdfOptions::strict_inertia is off)"),
        });
    }
    let origin = pose_to_placement(&i.origin);
    Ok(Inertia {
        mass,
        com: Vector3::zeros(),
        inertia: tensor,
    }
    .transformed(&origin))
}

fn joint_axis(joint: &UrdfJoint) -> Result<Axis, ModelError> {
    let v = Vector3::from(joint.axis);
    let n = v.norm();
    if n == 0.0 || !n.is_finite() {
        return Err(ModelError::ZeroAxis {
            joint: joint.name.clone(),
        });
    }
    let u = v / n;
    Ok(if u == Vector3::x() {
        Axis::X
    } else if u == Vector3::y() {
        Axis::Y
    } else if u == Vector3::z() {
        Axis::Z
    } else {
        Axis::Other(u)
    })
}

fn joint_limits(joint: &UrdfJoint, jt: JointType, has_limit: bool) -> JointLimits {
    let l = &joint.limit;
    let (mut lower, mut upper, velocity, effort) = if has_limit {
        (l.lower, l.upper, l.velocity, l.effort)
    } else {
        (
            f64::NEG_INFINITY,
            f64::INFINITY,
            f64::INFINITY,
            f64::INFINITY,
        )
    };
    if jt == JointType::Continuous {
        lower = f64::NEG_INFINITY;
        upper = f64::INFINITY;
    }
    JointLimits {
        lower,
        upper,
        velocity,
        effort,
    }
}

/// Builds the model from the typed robot and the raw facts.
fn build(
    robot: &UrdfRobot,
    raw: &RawDoc,
    mut diagnostics: Vec<Diagnostic>,
    options: &UrdfOptions,
) -> Result<Model, ModelError> {
    let robot_name = if robot.name.is_empty() {
        raw.robot.clone()
    } else {
        robot.name.clone()
    };
    if robot.links.is_empty() {
        return Err(ModelError::NoLinks { robot: robot_name });
    }

    // Names.
    let mut link_ix: HashMap<&str, usize> = HashMap::with_capacity(robot.links.len());
    for (i, l) in robot.links.iter().enumerate() {
        if link_ix.insert(l.name.as_str(), i).is_some() {
            return Err(ModelError::DuplicateLink {
                name: l.name.clone(),
            });
        }
    }
    let mut joint_names: HashMap<&str, usize> = HashMap::with_capacity(robot.joints.len());
    for (i, j) in robot.joints.iter().enumerate() {
        if joint_names.insert(j.name.as_str(), i).is_some() {
            return Err(ModelError::DuplicateJoint {
                name: j.name.clone(),
            });
        }
    }

    // Tree structure: parent joint of each link, child joints of each link.
    let mut parent_joint: Vec<Option<usize>> = vec![None; robot.links.len()];
    let mut children: Vec<Vec<usize>> = vec![Vec::new(); robot.links.len()];
    let mut joint_links = Vec::with_capacity(robot.joints.len());
    for (ji, j) in robot.joints.iter().enumerate() {
        let p = *link_ix
            .get(j.parent.as_str())
            .ok_or_else(|| ModelError::UnknownLink {
                joint: j.name.clone(),
                role: "parent",
                link: j.parent.clone(),
            })?;
        let c = *link_ix
            .get(j.child.as_str())
            .ok_or_else(|| ModelError::UnknownLink {
                joint: j.name.clone(),
                role: "child",
                link: j.child.clone(),
            })?;
        if let Some(first) = parent_joint[c] {
            return Err(ModelError::MultipleParents {
                link: j.child.clone(),
                first: robot.joints[first].name.clone(),
                second: j.name.clone(),
            });
        }
        parent_joint[c] = Some(ji);
        children[p].push(ji);
        joint_links.push((p, c));
        if let Some(m) = &j.mimic
            && !joint_names.contains_key(m.as_str())
        {
            // Real files have these (example-robot-data's alex_psyonic_hands); the tag is
            // ignored anyway, so this is not an error.
            diagnostics.push(Diagnostic {
                element: j.name.clone(),
                message: format!("<mimic joint=\"{m}\"> names no joint of this URDF"),
            });
        }
    }
    for ch in &mut children {
        ch.sort_by(|&a, &b| {
            robot.joints[a]
                .name
                .as_bytes()
                .cmp(robot.joints[b].name.as_bytes())
        });
    }
    let roots: Vec<usize> = (0..robot.links.len())
        .filter(|&l| parent_joint[l].is_none())
        .collect();
    if roots.len() > 1 {
        return Err(ModelError::MultipleRoots {
            count: roots.len(),
            first: robot.links[roots[0]].name.clone(),
            second: robot.links[roots[1]].name.clone(),
        });
    }
    let Some(&root) = roots.first() else {
        return Err(find_cycle(robot, &parent_joint, &joint_links, 0));
    };

    // Depth-first traversal (pre-order, children by ascending joint name), iterative.
    let mut joints: Vec<Joint> = Vec::new();
    let mut bodies: Vec<Inertia> = Vec::new();
    let mut universe = Inertia::zero();
    let mut frames: Vec<Frame> = Vec::new();
    let mut collisions: Vec<Collision> = Vec::new();
    let mut visuals: Vec<Visual> = Vec::new();
    // Per link: carrying moving joint and placement of the link frame in its frame.
    let mut carrier: Vec<Option<(Option<usize>, Placement)>> = vec![None; robot.links.len()];
    carrier[root] = Some((None, Placement::identity()));
    let root_inertia = link_inertia(&robot.links[root], options, &mut diagnostics)?;
    universe.merge(&root_inertia);
    let mut links: Vec<Link> = Vec::with_capacity(robot.links.len());
    links.push(Link {
        name: robot.links[root].name.clone(),
        mass: root_inertia.mass,
        frame: frames.len(),
    });
    frames.push(Frame {
        name: robot.links[root].name.clone(),
        kind: FrameKind::Link,
        parent_joint: None,
        placement: Placement::identity(),
    });
    push_collisions(
        (&mut collisions, &mut visuals),
        &robot.links[root],
        &raw.links[root],
        None,
        &Placement::identity(),
    )?;
    let mut stack: Vec<usize> = children[root].iter().rev().copied().collect();
    let mut visited = 1usize;
    while let Some(ji) = stack.pop() {
        let j = &robot.joints[ji];
        let (p, c) = joint_links[ji];
        let (parent_carrier, parent_placement) =
            carrier[p].expect("a joint is pushed only after its parent link is placed");
        let origin = parent_placement.compose(&pose_to_placement(&j.origin));
        let inertia = link_inertia(&robot.links[c], options, &mut diagnostics)?;
        let child_name = robot.links[c].name.clone();
        if j.joint_type == UrdfJointType::Fixed {
            carrier[c] = Some((parent_carrier, origin));
            let body = inertia.transformed(&origin);
            match parent_carrier {
                Some(k) => bodies[k].merge(&body),
                None => universe.merge(&body),
            }
            frames.push(Frame {
                name: j.name.clone(),
                kind: FrameKind::FixedJoint,
                parent_joint: parent_carrier,
                placement: origin,
            });
            links.push(Link {
                name: child_name.clone(),
                mass: inertia.mass,
                frame: frames.len(),
            });
            frames.push(Frame {
                name: child_name,
                kind: FrameKind::Link,
                parent_joint: parent_carrier,
                placement: origin,
            });
            push_collisions(
                (&mut collisions, &mut visuals),
                &robot.links[c],
                &raw.links[c],
                parent_carrier,
                &origin,
            )?;
        } else {
            let jt = match j.joint_type {
                UrdfJointType::Revolute => JointType::Revolute,
                UrdfJointType::Continuous => JointType::Continuous,
                UrdfJointType::Prismatic | UrdfJointType::Fixed => JointType::Prismatic,
            };
            let axis = joint_axis(j)?;
            let limits = joint_limits(j, jt, raw.joints[ji].has_limit);
            let index = joints.len();
            let (damping, friction) = j.dynamics.unwrap_or((0.0, 0.0));
            let mimic_of = j.mimic.clone();
            if let Some(m) = &mimic_of {
                diagnostics.push(Diagnostic {
                    element: j.name.clone(),
                    message: format!(
                        "<mimic joint=\"{m}\"> ignored: loaded as an independent joint \
                         (Pinocchio's default)"
                    ),
                });
            }
            joints.push(Joint {
                name: j.name.clone(),
                joint_type: jt,
                parent: parent_carrier,
                placement: origin,
                axis,
                limits,
                damping,
                friction,
                child_link: child_name.clone(),
                mimic_of,
            });
            bodies.push(inertia);
            carrier[c] = Some((Some(index), Placement::identity()));
            frames.push(Frame {
                name: j.name.clone(),
                kind: FrameKind::Joint,
                parent_joint: Some(index),
                placement: Placement::identity(),
            });
            links.push(Link {
                name: child_name.clone(),
                mass: inertia.mass,
                frame: frames.len(),
            });
            frames.push(Frame {
                name: child_name,
                kind: FrameKind::Link,
                parent_joint: Some(index),
                placement: Placement::identity(),
            });
            push_collisions(
                (&mut collisions, &mut visuals),
                &robot.links[c],
                &raw.links[c],
                Some(index),
                &Placement::identity(),
            )?;
        }
        visited += 1;
        stack.extend(children[c].iter().rev().copied());
    }
    if visited != robot.links.len() {
        let start = carrier.iter().position(Option::is_none).unwrap_or(0);
        return Err(find_cycle(robot, &parent_joint, &joint_links, start));
    }
    let subtree_end = compute_subtree_end(&joints);
    Ok(Model {
        name: robot_name,
        root_link: robot.links[root].name.clone(),
        joints,
        bodies,
        universe_inertia: universe,
        subtree_end,
        frames,
        links,
        collisions,
        visuals,
        diagnostics,
    })
}

/// Appends the `<collision>`s and the `<visual>`s of `link`, whose frame is at
/// `link_placement` in the frame of moving joint `parent_joint` (the world frame when `None`),
/// exactly as the link's [`Frame`]: each shape at `link_placement · origin`.
fn push_collisions(
    (out, visuals): (&mut Vec<Collision>, &mut Vec<Visual>),
    link: &UrdfLink,
    raw: &RawLink,
    parent_joint: Option<usize>,
    link_placement: &Placement,
) -> Result<(), ModelError> {
    for v in &raw.visuals {
        visuals.push(Visual {
            link: link.name.clone(),
            name: v.name.clone(),
            parent_joint,
            placement: link_placement.compose(&pose_to_placement(&v.origin)),
            geometry: v.geometry.clone(),
            rgba: v.rgba,
        });
    }
    for (c, r) in link.collision.iter().zip(&raw.collisions) {
        let geometry = match &c.geometry {
            UrdfGeometry::Box { size } => Geometry::Box {
                size: Vector3::from(*size),
            },
            &UrdfGeometry::Cylinder { radius, length } => Geometry::Cylinder { radius, length },
            &UrdfGeometry::Sphere { radius } => Geometry::Sphere { radius },
            UrdfGeometry::Mesh { filename, scale } => Geometry::Mesh {
                filename: filename.clone(),
                scale: scale.map_or_else(|| Vector3::repeat(1.0), Vector3::from),
                resolved: r.resolved.clone(),
            },
        };
        out.push(Collision {
            link: link.name.clone(),
            name: c.name.clone(),
            parent_joint,
            placement: link_placement.compose(&pose_to_placement(&c.origin)),
            geometry,
        });
    }
    Ok(())
}

/// Follows parent joints from link `start` (which is not connected to the root) until a link
/// repeats: that joint is on a cycle.
fn find_cycle(
    robot: &UrdfRobot,
    parent_joint: &[Option<usize>],
    joint_links: &[(usize, usize)],
    start: usize,
) -> ModelError {
    let mut seen = vec![false; parent_joint.len()];
    let mut link = start;
    loop {
        let Some(j) = parent_joint[link] else {
            // Cannot happen for a link unreachable from the unique root; report generically.
            return ModelError::Cycle {
                joint: String::new(),
                link: robot.links[link].name.clone(),
            };
        };
        if seen[link] {
            return ModelError::Cycle {
                joint: robot.joints[j].name.clone(),
                link: robot.links[link].name.clone(),
            };
        }
        seen[link] = true;
        link = joint_links[j].0;
    }
}
