//! The immutable kinematic and inertial description of a fixed-base robot (the `Model`).
//!
//! A `Model` is built once (from a URDF, see `urdf.rs`, or reduced from another model, see
//! `reduce.rs`) and never changes; every algorithm takes `&Model` and writes into a `Data`.
//!
//! # Conventions
//! - **Joint order** is depth-first through the link tree from the root link; among the children
//!   of one link, joints are visited in ascending order of joint name (the order urdfdom, and so
//!   Pinocchio, uses). A parent joint therefore always has a smaller index than its children.
//!   For a serial chain this is the order of the chain.
//! - Only *moving* joints (revolute, continuous, prismatic) are joints of the model; each has one
//!   degree of freedom, so `nq == nv == joints.len()` and `q[i]` is joint `i`'s angle (rad) or
//!   displacement (m). A continuous joint is one angle (not Pinocchio's (cos, sin) pair).
//! - **Fixed joints** are merged: the child link's inertia is added to the body of the nearest
//!   moving ancestor joint (or to `universe_inertia` if welded to the world), and the child link
//!   stays available as a [`Frame`].
//! - Each moving joint `i` carries a *joint frame* that coincides with the URDF child link frame
//!   of that joint at `q[i] = 0`. Quantities "in joint frame i" are expressed in that frame.
//! - **Collision shapes** ([`Collision`]) are carried like frames: each is rigidly attached to
//!   the moving joint that carries its link (or to the world), placed in that joint's frame.
//! - Units: SI (m, kg, kg·m², rad, N, N·m).

use std::path::PathBuf;

use nalgebra::Vector3;

use crate::error::{ModelError, did_you_mean};
use crate::inertia::Inertia;
use crate::joint::Joint;
use crate::placement::Placement;

/// What a frame was in the URDF.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FrameKind {
    /// A link (every URDF link is a frame, moving or not).
    Link,
    /// A fixed joint (its child side).
    FixedJoint,
    /// A moving joint (the joint frame itself).
    Joint,
}

/// A named frame rigidly attached to a joint frame (or to the world).
#[derive(Clone, Debug, PartialEq)]
pub struct Frame {
    /// Link or joint name.
    pub name: String,
    /// What it was in the URDF.
    pub kind: FrameKind,
    /// The moving joint whose frame carries it, `None` for frames welded to the world.
    pub parent_joint: Option<usize>,
    /// Placement of the frame in the carrying joint's frame (or world frame).
    pub placement: Placement,
}

/// A URDF link as written (before merging): its own mass and its frame.
#[derive(Clone, Debug, PartialEq)]
pub struct Link {
    /// URDF link name.
    pub name: String,
    /// The link's own `<inertial><mass>` (kg), 0 without `<inertial>`.
    pub mass: f64,
    /// Index into [`Model::frames`] of the link's frame (whose `parent_joint` tells which
    /// moving joint carries the link, `None` when welded to the world).
    pub frame: usize,
}

/// A collision shape of the URDF (`<collision><geometry>`), in the shape's own frame (the
/// frame placed by [`Collision::placement`]). Dimensions in m.
#[derive(Clone, Debug, PartialEq)]
pub enum Geometry {
    /// A box centred on the shape frame's origin, edges along its axes.
    Box {
        /// Full extents along x, y, z (m), each > 0 (URDF `<box size>`).
        size: Vector3<f64>,
    },
    /// A cylinder centred on the shape frame's origin, its axis along the shape frame's z.
    Cylinder {
        /// Radius (m), > 0.
        radius: f64,
        /// Full length along z (m), > 0 (from `-length/2` to `+length/2`).
        length: f64,
    },
    /// A sphere centred on the shape frame's origin.
    Sphere {
        /// Radius (m), > 0.
        radius: f64,
    },
    /// A triangle mesh from a file, its vertices in the shape frame after scaling.
    Mesh {
        /// The URDF `filename` as written (`package://…`, `file://…`, absolute or relative).
        filename: String,
        /// Per-axis scale applied to the mesh's vertices (URDF `scale`, default `1 1 1`).
        scale: Vector3<f64>,
        /// The file on disk when it could be found (a relative `filename` joined to the URDF's
        /// directory); `None` otherwise, with a [`Diagnostic`] saying why.
        resolved: Option<PathBuf>,
    },
}

/// One URDF `<collision>` of a link, rigidly attached to the joint frame carrying the link.
///
/// World pose of the shape frame at configuration `q`:
/// `oM_shape = oM_{parent_joint}(q) · placement`, or `placement` itself when `parent_joint`
/// is `None` (exactly as for a [`Frame`]).
#[derive(Clone, Debug, PartialEq)]
pub struct Collision {
    /// The URDF link the shape belongs to.
    pub link: String,
    /// URDF `<collision name>`, if given.
    pub name: Option<String>,
    /// The moving joint whose frame carries the link, `None` when welded to the world.
    pub parent_joint: Option<usize>,
    /// Placement of the shape frame in the carrying joint's frame (or the world frame): the
    /// link frame's placement there composed with the `<collision><origin>`.
    pub placement: Placement,
    /// The shape.
    pub geometry: Geometry,
}

/// One URDF `<visual>` of a link: how it looks (the replay draws it; dynamics and collisions
/// do not use it). Placed exactly as a [`Collision`]: world pose of the shape frame at `q` is
/// `oM_{parent_joint}(q) · placement`.
#[derive(Clone, Debug, PartialEq)]
pub struct Visual {
    /// The URDF link the shape belongs to.
    pub link: String,
    /// URDF `<visual name>`, if given.
    pub name: Option<String>,
    /// The moving joint whose frame carries the link, `None` when welded to the world.
    pub parent_joint: Option<usize>,
    /// Placement of the shape frame in the carrying joint's frame (or the world frame).
    pub placement: Placement,
    /// The shape.
    pub geometry: Geometry,
    /// `<material>` colour, `[r, g, b, a]` in 0…1: given inline (`<color rgba>`) or by the
    /// name of a `<material>` of the `<robot>`; `None` when neither gives one.
    pub rgba: Option<[f64; 4]>,
}

/// Something noteworthy about a loaded model that is not an error (mimic joints loaded as
/// independent joints, meshes not found on disk, …).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Diagnostic {
    /// The URDF element (link or joint name) concerned.
    pub element: String,
    /// Human-readable message.
    pub message: String,
}

/// A fixed-base robot: the tree of moving joints with their bodies, and the named frames.
#[derive(Clone, Debug, PartialEq)]
pub struct Model {
    /// Robot name (URDF `<robot name>`).
    pub name: String,
    /// Name of the root link (welded to the world).
    pub root_link: String,
    /// Moving joints, depth-first order (see module docs).
    pub joints: Vec<Joint>,
    /// `bodies[i]` is the inertia carried by joint `i` (its child link plus every link welded
    /// to it through fixed joints), in joint frame `i`.
    pub bodies: Vec<Inertia>,
    /// Inertia welded to the world (root link and links fixed to it): it has no dynamic effect.
    pub universe_inertia: Inertia,
    /// `subtree_end[i]`: one past the last joint index in the subtree rooted at joint `i`
    /// (the subtree of `i` is `i..subtree_end[i]`).
    pub subtree_end: Vec<usize>,
    /// All named frames: every link, every fixed joint, every moving joint.
    pub frames: Vec<Frame>,
    /// Every URDF link with its own mass, in traversal order (for reports: the dynamics use
    /// the merged [`Model::bodies`]).
    pub links: Vec<Link>,
    /// Every URDF `<collision>`, links in traversal order (the order of [`Model::links`]),
    /// each link's shapes in file order.
    pub collisions: Vec<Collision>,
    /// Every supported URDF `<visual>` (box, cylinder, sphere, mesh), in the same order; one
    /// that cannot be read is skipped with a diagnostic (geometry is never needed for dynamics).
    pub visuals: Vec<Visual>,
    /// Load-time diagnostics.
    pub diagnostics: Vec<Diagnostic>,
}

impl Model {
    /// Number of degrees of freedom (`nq == nv`).
    pub fn nv(&self) -> usize {
        self.joints.len()
    }

    /// Index of the moving joint called `name`.
    pub fn joint_index(&self, name: &str) -> Option<usize> {
        self.joints.iter().position(|j| j.name == name)
    }

    /// The frame called `name` (a link or joint name). Link frames are found first if a link
    /// and a joint share a name.
    pub fn frame_id(&self, name: &str) -> Option<FrameId> {
        self.frames
            .iter()
            .position(|f| f.name == name && f.kind == FrameKind::Link)
            .or_else(|| self.frames.iter().position(|f| f.name == name))
            .map(FrameId)
    }

    /// The frame `id` names, `None` if `id` is not a frame of this model.
    pub fn frame(&self, id: FrameId) -> Option<&Frame> {
        self.frames.get(id.0)
    }

    /// The moving joints supporting frame `frame` (the joints whose motion moves it), leaf
    /// first: the joint carrying the frame, its parent, …, up to a joint hanging from the world
    /// (Pinocchio's `supports`). Empty for a frame welded to the world. Panics if `frame` is
    /// not a frame index of this model.
    pub fn support(&self, frame: FrameId) -> Support<'_> {
        Support {
            joints: &self.joints,
            next: self.frames[frame.0].parent_joint,
        }
    }

    /// Joint `joint` and its ancestors, leaf first (the joints supporting joint `joint`'s
    /// frame). Panics if `joint >= self.nv()`.
    pub fn joint_support(&self, joint: usize) -> Support<'_> {
        assert!(joint < self.joints.len(), "joint index out of range");
        Support {
            joints: &self.joints,
            next: Some(joint),
        }
    }

    /// Joint names in model order.
    pub fn joint_names(&self) -> impl Iterator<Item = &str> {
        self.joints.iter().map(|j| j.name.as_str())
    }

    /// Total mass of the moving bodies (kg), excluding what is welded to the world.
    pub fn moving_mass(&self) -> f64 {
        // fold from +0.0: `Sum` of an empty f64 iterator is −0.0.
        self.bodies.iter().fold(0.0, |m, b| m + b.mass)
    }

    /// Total mass of every link (kg), including what is welded to the world.
    pub fn total_mass(&self) -> f64 {
        self.moving_mass() + self.universe_inertia.mass
    }

    /// The frame called `name` (see [`Model::frame_id`] for the link-first rule), or
    /// [`ModelError::UnknownFrame`].
    pub fn find_frame(&self, name: &str) -> Result<FrameId, ModelError> {
        self.frame_id(name).ok_or_else(|| ModelError::UnknownFrame {
            robot: self.name.clone(),
            name: name.to_string(),
            hint: did_you_mean(name, self.frames.iter().map(|f| f.name.as_str())),
        })
    }

    /// Index of the moving joint called `name`, or [`ModelError::UnknownJoint`] (a fixed
    /// joint is not a joint of the model: it is a frame).
    pub fn find_joint(&self, name: &str) -> Result<usize, ModelError> {
        self.joint_index(name)
            .ok_or_else(|| ModelError::UnknownJoint {
                robot: self.name.clone(),
                name: name.to_string(),
                hint: did_you_mean(name, self.joints.iter().map(|j| j.name.as_str())),
            })
    }
}

/// A frame of a [`Model`] (Pinocchio's `FrameIndex`, like Rapier's handles): from
/// [`Model::frame_id`] or [`Model::find_frame`], taken by the frame algorithms
/// (`frame_placement`, `frame_jacobian`, `frame_jdot_qd`, `inverse_kinematics`, …). It is an
/// index into [`Model::frames`] (`model.frames[id]` works); an id from another model is
/// refused by the algorithms with a `DimensionError::Frame` when out of range.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct FrameId(pub(crate) usize);

impl FrameId {
    /// The id of `model.frames[index]` (unchecked: the algorithms refuse an index out of range
    /// with `DimensionError::Frame`). Prefer [`Model::frame_id`].
    pub fn new(index: usize) -> Self {
        Self(index)
    }

    /// The index into [`Model::frames`].
    pub fn index(self) -> usize {
        self.0
    }
}

impl std::fmt::Display for FrameId {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "frame #{}", self.0)
    }
}

impl std::ops::Index<FrameId> for Vec<Frame> {
    type Output = Frame;

    fn index(&self, id: FrameId) -> &Frame {
        &self[id.0]
    }
}

/// The joints supporting a frame or a joint, leaf first ([`Model::support`],
/// [`Model::joint_support`]): the one walk up the tree through [`Joint::parent`].
#[derive(Clone, Debug)]
pub struct Support<'a> {
    joints: &'a [Joint],
    next: Option<usize>,
}

impl Iterator for Support<'_> {
    type Item = usize;

    #[inline]
    fn next(&mut self) -> Option<usize> {
        let i = self.next?;
        self.next = self.joints[i].parent;
        Some(i)
    }
}

/// `subtree_end[i]` for joints in depth-first order with `parent[i] < i`.
pub(crate) fn compute_subtree_end(joints: &[Joint]) -> Vec<usize> {
    let n = joints.len();
    let mut end: Vec<usize> = (1..=n).collect();
    for i in (0..n).rev() {
        if let Some(p) = joints[i].parent {
            end[p] = end[p].max(end[i]);
        }
    }
    end
}
