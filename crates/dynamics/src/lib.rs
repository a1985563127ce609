//! loadshare-dynamics: rigid-body dynamics of fixed-base URDF robots.
//!
//! The terms of each arm's equation of motion `D(q) q̈ + H(q, q̇) + G(q) + Jᵀ F = τ`
//! (Choi–Lee eq. 1), computed Pinocchio-style: an immutable [`Model`] built once and a reusable
//! [`Data`] workspace that every algorithm writes into without allocating.
//!
//! The modules are private: this list is the API. Layers, lowest first (a module imports only
//! from the layers below it):
//! 1. `so3` (scalar and SO(3) helpers), `motion` (spatial motions and forces), `placement`
//!    (rigid transforms), `inertia` (body inertias), `spatial` (spatial and articulated
//!    inertias), `fused` (their operations for the portable and the AVX2/FMA builds), `joint`
//!    (joint models) — in that order;
//! 2. `error`, `read_limited` (the one size-limited input reader), `model` (the immutable robot),
//!    `urdf` (loading it), `reduce` (locking joints);
//! 3. `data` (the workspace), then one algorithm per module: `kinematics`, `jacobian`, `drift`,
//!    `rnea`, `crba`, `aba`, `coriolis`, `ik`, `diffkin`.

// Model and its construction.
mod error;
mod fused;
mod inertia;
mod joint;
mod model;
mod motion;
mod package;
mod placement;
mod read_limited;
mod reduce;
mod so3;
mod spatial;
mod urdf;

// Algorithms (one per module).
mod aba;
mod coriolis;
mod crba;
mod data;
mod diffkin;
mod drift;
mod ik;
mod jacobian;
mod kinematics;
mod rnea;

pub use aba::aba;
pub use coriolis::coriolis_matrix;
pub use crba::crba;
pub use data::{Data, DimensionError};
pub use diffkin::{
    DiffKinError, joint_acceleration_from_frame_acceleration, joint_velocity_from_twist,
    smallest_singular_value,
};
pub use drift::frame_jdot_qd;
pub use error::{ModelError, Num, Nums};
pub use ik::{IkError, IkSettings, clamp_to_limits, inverse_kinematics, pose_error};
pub use inertia::Inertia;
pub use jacobian::{
    ReferenceFrame, frame_jacobian, frame_jacobian_from_fk, jacobian_gram, least_squares_wrench,
};
pub use joint::{Axis, Joint, JointLimits, JointType};
pub use kinematics::{forward_kinematics, frame_placement};
pub use model::{
    Collision, Diagnostic, Frame, FrameId, FrameKind, Geometry, Link, Model, Support, Visual,
};
pub use motion::{Force, Motion};
pub use package::{MAX_SEARCH_DEPTH, PackagePaths};
pub use placement::{Placement, RIGID_TOLERANCE};
pub use read_limited::{ReadLimitedError, read_limited, read_limited_bytes, read_stream_limited};
pub use rnea::{ExternalWrench, gravity, nonlinear, rnea};
pub use so3::{exp3, log3, rotation_deviation, skew};
pub use urdf::{
    INERTIA_REL_TOL, MAX_INERTIA, MAX_LENGTH, MAX_MASS, UrdfLimits, UrdfOptions,
    urdf_rpy_to_rotation,
};
