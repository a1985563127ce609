//! Rapier rigid bodies from the model's inertias.

use loadshare_dynamics::Placement;
use nalgebra::{Matrix3, Vector3};
use rapier3d_f64::prelude::{MassProperties, RigidBodyBuilder, RigidBodyHandle, RigidBodySet};

use crate::convert::{matrix_to_glam, pose_to_glam, to_glam};

/// A dynamic body at `pose` with mass `mass` (kg), centre of mass `com` (m, body frame) and
/// rotational inertia `inertia` about it (kg·m², body axes); it never sleeps (a sleeping body
/// would stop reporting its state).
pub(crate) fn dynamic_body(
    bodies: &mut RigidBodySet,
    pose: &Placement,
    mass: f64,
    com: &Vector3<f64>,
    inertia: &Matrix3<f64>,
) -> RigidBodyHandle {
    let props = MassProperties::with_inertia_matrix(to_glam(com), mass, matrix_to_glam(inertia));
    bodies.insert(
        RigidBodyBuilder::dynamic()
            .pose(pose_to_glam(pose))
            .additional_mass_properties(props)
            .can_sleep(false)
            .build(),
    )
}

/// A fixed body at `pose` (a robot's base, the ground).
pub(crate) fn fixed_body(bodies: &mut RigidBodySet, pose: &Placement) -> RigidBodyHandle {
    bodies.insert(RigidBodyBuilder::fixed().pose(pose_to_glam(pose)).build())
}

/// The ground's fixed body, its origin at height `z` (m).
pub(crate) fn ground_body(bodies: &mut RigidBodySet, z: f64) -> RigidBodyHandle {
    bodies.insert(
        RigidBodyBuilder::fixed()
            .translation(to_glam(&Vector3::new(0.0, 0.0, z)))
            .build(),
    )
}
