//! loadshare-dynamics: rigid-body dynamics of fixed-base URDF robots.
//!
//! The terms of each arm's equation of motion `D(q) q̈ + H(q, q̇) + G(q) + Jᵀ F = τ`
//! (Choi–Lee eq. 1), computed Pinocchio-style: an immutable [`Model`] built once and a reusable
//! `Data` workspace that every algorithm writes into without allocating.

pub mod model;

pub use model::*;
