//! loadshare-world: a Rapier simulation of URDF arms rigidly grasping one object.
//!
//! It takes joint torques (and an optional implicit joint servo), steps Rapier, and measures what
//! really happens: joint states, the object's pose and twist, every grip wrench twice (from the
//! grasp joint's constraint impulse and from the arm's own dynamics), grasp closure errors and
//! unplanned contacts. It knows nothing of the load-distribution solver.
//!
//! * [`World`], built by a [`WorldBuilder`] from [`WorldSettings`], an [`Object`] (its shape a
//!   `loadshare_dynamics::Geometry`), [`RobotSpec`]s and [`GraspSpec`]s; the builder returns a
//!   [`RobotHandle`] per robot and a [`GraspHandle`] per grasp, which the world's accessors take.
//! * Each step returns nothing but errors ([`WorldError`]); what it measured is read from the
//!   world: joint states, [`ObjectMeasurement`], [`GraspMeasurement`]s and [`Contact`]s (between
//!   [`Body`]s).
//!
//! # Modules (one job each, private: the list below is the API)
//! `settings` ([`WorldSettings`]), `spec` (inputs and handles), `object` (the carried solid),
//! `builder` (build order and t = 0 checks), `multibody` (an arm as a Rapier multibody),
//! `rigid_body` and `collider` (Rapier bodies and colliders from inertias and shapes), `mesh`
//! (STL vertices), `grasp` (the fixed grasp joints), `filter` (the collider pairs that
//! may meet, as collision groups decided at build time), `world` (the [`World`] and its accessors),
//! `step` (actuation and the tick's stages), `sensing` (measurements), `dynamics_estimate` (the arm-dynamics grip-wrench estimate), `measurement` (what is
//! reported), `error`, and `convert`: the one place where glam meets nalgebra.

mod builder;
mod collider;
mod convert;
mod cylinder;
mod dynamics_estimate;
mod error;
mod filter;
mod grasp;
mod measurement;
mod mesh;
mod multibody;
mod object;
mod pad;
mod rigid_body;
mod sensing;
mod settings;
mod spec;
mod step;
mod world;

pub use builder::WorldBuilder;
pub use dynamics_estimate::{ArmDynamicsEstimator, ArmStep};
pub use error::WorldError;
pub use measurement::{Body, Contact, GraspMeasurement, ObjectMeasurement};
pub use mesh::{
    MAX_MESH_BYTES, MAX_MESH_TRIANGLES, MeshData, MeshFormat, mesh_hull, read_mesh, simplified,
};
pub use object::{Object, ObjectMass};
pub use pad::{MAX_PAD_POINTS, PadHandle, PadMeasurement, PadSpec};
pub use settings::{
    ContactSettings, DEFAULT_PGS_ITERATIONS, DEFAULT_STABILIZATION_ITERATIONS, MAX_ITERATIONS,
    MeshCollision, PREDICTION_SPEED, WorldSettings,
};
pub use spec::{GraspHandle, GraspSpec, RobotHandle, RobotSpec};
pub use world::World;
