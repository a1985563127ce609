//! Rapier colliders from shapes: the URDF collision geometry of every link and the object's
//! shape go through [`shape_collider`], the ground through [`ground_collider`].

use loadshare_dynamics::{Geometry, Placement};
use nalgebra::Vector3;
use parry3d_f64::shape::{Cylinder, SharedShape};
use rapier3d_f64::prelude::ColliderBuilder;

use crate::convert::{pose_to_glam, to_glam};
use crate::cylinder::LinkCylinder;
use crate::settings::MeshCollision;

/// The collider of `geometry` whose shape frame sits at `placement` in its body's frame, with
/// no mass of its own (the bodies carry the model's inertias), or why it cannot be built (a mesh
/// that is missing, unreadable, or has no convex hull: "mesh collision geometry `file` is skipped
/// (why)").
///
/// Box: full extents `size` → half extents; cylinder: URDF's runs along the shape frame's z,
/// parry's along y, so the shape is turned by +π/2 about x (which takes y onto z); sphere as is;
/// mesh (STL, COLLADA, OBJ: `crate::mesh`): the convex hull of its scaled vertices.
pub(crate) fn shape_collider(
    geometry: &Geometry,
    placement: &Placement,
    meshes: MeshCollision,
) -> Result<ColliderBuilder, String> {
    let (builder, cylinder) = match geometry {
        Geometry::Box { size } => (
            ColliderBuilder::cuboid(size.x / 2.0, size.y / 2.0, size.z / 2.0),
            false,
        ),
        // parry's cylinder with a closed-form world box (`crate::cylinder`).
        Geometry::Cylinder { radius, length } => (
            ColliderBuilder::new(SharedShape::new(LinkCylinder(Cylinder::new(
                length / 2.0,
                *radius,
            )))),
            true,
        ),
        Geometry::Sphere { radius } => (ColliderBuilder::ball(*radius), false),
        Geometry::Mesh {
            filename,
            scale,
            resolved,
        } => {
            let hull = match (resolved, meshes) {
                // The one hull of a mesh (`mesh::mesh_hull`, which the replay draws too).
                (Some(path), MeshCollision::ConvexHull) => crate::mesh::mesh_hull(path, scale)
                    .and_then(|h| {
                        ColliderBuilder::convex_mesh(
                            h.vertices.iter().map(to_glam).collect(),
                            &h.triangles,
                        )
                        .ok_or_else(|| "no convex hull (flat or degenerate)".to_string())
                    }),
                (Some(path), MeshCollision::ConvexDecomposition) => {
                    crate::mesh::read_mesh(path, scale).and_then(|m| {
                        let points: Vec<_> = m.vertices.iter().map(to_glam).collect();
                        // VHACD on a hostile mesh must not take the run down.
                        crate::mesh::quiet_catch_unwind(|| {
                            ColliderBuilder::convex_decomposition(&points, &m.triangles)
                        })
                        .map_err(|_| "the convex decomposition failed".to_string())
                    })
                }
                (None, _) => Err("not found on disk".into()),
            };
            let hull = hull.map_err(|why| {
                format!("mesh collision geometry `{filename}` is skipped ({why})")
            })?;
            (hull, false)
        }
    };
    let pose = if cylinder {
        let rx =
            nalgebra::Rotation3::from_axis_angle(&Vector3::x_axis(), std::f64::consts::FRAC_PI_2);
        Placement {
            rotation: placement.rotation * rx.into_inner(),
            translation: placement.translation,
        }
    } else {
        *placement
    };
    Ok(builder.position(pose_to_glam(&pose)).density(0.0))
}

/// Half the side of the ground slab (m): a 1 km square, far beyond any cell's reach.
pub const GROUND_HALF_SIZE: f64 = 500.0;

/// The ground plane's collider: a fixed, massless slab whose top face is the plane `z = 0` of
/// its body, [`GROUND_HALF_SIZE`] m to each side and 1 m thick. Bounded, so that the broad
/// phase pairs it only with what comes near the floor; the exact half-space (Rapier's
/// `halfspace`) has an unbounded box that the broad phase pairs with every moving link, and
/// each of those pairs went through the narrow phase every step (19 tracked pairs on the
/// default cell instead of 8).
pub(crate) fn ground_collider() -> ColliderBuilder {
    ColliderBuilder::cuboid(GROUND_HALF_SIZE, GROUND_HALF_SIZE, 0.5)
        .translation(to_glam(&Vector3::new(0.0, 0.0, -0.5)))
        .density(0.0)
}
