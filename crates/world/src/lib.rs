//! loadshare-world: a Rapier simulation of URDF arms rigidly grasping one object.
//!
//! It takes joint torques (and an optional implicit joint servo), steps Rapier, and measures what
//! really happens: joint states, the object's pose and twist, every grip wrench twice (from the
//! grasp joint's constraint impulse and from the arm's own dynamics), grasp closure errors and
//! unplanned contacts. It knows nothing of the load-distribution solver.
//!
//! * [`World`], built by a [`WorldBuilder`] from [`RobotSpec`]s, an [`Object`] and
//!   [`GraspSpec`]s, with [`WorldSettings`]; errors are [`WorldError`].
//! * glam ↔ nalgebra conversions live in one module, [`convert`].

mod builder;
mod collider;
pub mod convert;
pub mod error;
mod grasp;
mod measurement;
pub mod mesh;
mod multibody;
pub mod object;
mod rigid_body;
mod sensing;
mod settings;
mod spec;
mod step;
mod world;

pub use builder::WorldBuilder;
pub use error::WorldError;
pub use measurement::{Body, Contact, GraspMeasurement, ObjectMeasurement};
pub use object::{Object, ObjectMass};
pub use settings::WorldSettings;
pub use spec::{GraspHandle, GraspSpec, RobotHandle, RobotSpec};
pub use world::World;
