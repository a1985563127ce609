//! loadshare-dynamics: rigid-body dynamics of fixed-base URDF robots.
//!
//! The terms of each arm's equation of motion `D(q) q̈ + H(q, q̇) + G(q) + Jᵀ F = τ`
//! (Choi–Lee eq. 1), computed Pinocchio-style: an immutable [`Model`] built once and a reusable
//! [`Data`] workspace that every algorithm writes into without allocating.

// Model and its construction.
pub mod error;
pub mod inertia;
pub mod joint;
pub mod model;
pub mod placement;
pub mod reduce;
pub mod urdf;

// Algorithms (one per module).
pub mod aba;
pub mod coriolis;
pub mod crba;
pub mod data;
pub mod diffkin;
pub mod drift;
pub mod ik;
pub mod jacobian;
pub mod kinematics;
pub mod rnea;
pub mod so3;
pub mod spatial;

pub use aba::*;
pub use coriolis::*;
pub use crba::*;
pub use data::*;
pub use diffkin::*;
pub use drift::*;
pub use error::*;
pub use ik::*;
pub use inertia::*;
pub use jacobian::*;
pub use joint::*;
pub use kinematics::*;
pub use model::*;
pub use placement::*;
pub use rnea::*;
pub use so3::*;
pub use spatial::*;
pub use urdf::*;
