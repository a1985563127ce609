//! A cylinder collider (a link's, or the object's) with a closed-form world AABB (issue #17).
//!
//! Rapier recomputes the world AABB of every moving collider every step, for its broad phase.
//! parry's `Cylinder::aabb` gets it from six support-map queries (`support_map_aabb`), which took
//! 12 % of a bare Rapier step of the default cell (perf, stop 23; the UR5-class links are
//! cylinders). [`LinkCylinder`] is parry's `Cylinder` in every query (contacts, rays, points,
//! mass), delegating to it, except for that box, which it computes in closed form:
//!
//! with `a` the world direction of the cylinder's axis (parry's local y), half-height h and
//! radius r, the half-extent along world axis `e_i` is `h |a_i| + r √(1 − a_i²)`: the axis
//! segment's extent plus the end disc's, whose extent along a unit vector `e` is `r |e × a|`.
//!
//! It is the same box as parry's up to rounding (`tests`), so the broad phase finds the same
//! pairs and every contact is the cylinder's own: the narrow phase reaches a cylinder through
//! its support map and polygonal feature map only, never its type, and those are the inner
//! cylinder's. The same formula would serve parry's `Cylinder::aabb` upstream
//! (`docs/measurements/issue-17/cylinder_aabb_stop24.md`).

use parry3d_f64::bounding_volume::{Aabb, BoundingSphere};
use parry3d_f64::mass_properties::MassProperties;
use parry3d_f64::math::{Pose, Real, Vector};
use parry3d_f64::query::{PointProjection, PointQuery, Ray, RayCast, RayIntersection};
use parry3d_f64::shape::{
    Cylinder, FeatureId, PolygonalFeatureMap, Shape, ShapeType, SupportMap, TypedShape,
};

/// parry's [`Cylinder`] (its axis along local y) with a closed-form world AABB (module docs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct LinkCylinder(pub(crate) Cylinder);

impl LinkCylinder {
    /// The world AABB of the cylinder at `pos` (module docs).
    pub(crate) fn world_aabb(&self, pos: &Pose) -> Aabb {
        let Cylinder {
            half_height,
            radius,
        } = self.0;
        let a = pos.rotation * Vector::Y;
        let disc = |c: Real| radius * (1.0 - c * c).max(0.0).sqrt();
        let half = Vector::new(
            half_height * a.x.abs() + disc(a.x),
            half_height * a.y.abs() + disc(a.y),
            half_height * a.z.abs() + disc(a.z),
        );
        Aabb::new(pos.translation - half, pos.translation + half)
    }
}

impl RayCast for LinkCylinder {
    fn cast_local_ray_and_get_normal(
        &self,
        ray: &Ray,
        max_time_of_impact: Real,
        solid: bool,
    ) -> Option<RayIntersection> {
        self.0
            .cast_local_ray_and_get_normal(ray, max_time_of_impact, solid)
    }
}

impl PointQuery for LinkCylinder {
    fn project_local_point(&self, pt: Vector, solid: bool) -> PointProjection {
        self.0.project_local_point(pt, solid)
    }

    fn project_local_point_and_get_feature(&self, pt: Vector) -> (PointProjection, FeatureId) {
        self.0.project_local_point_and_get_feature(pt)
    }
}

impl Shape for LinkCylinder {
    fn compute_local_aabb(&self) -> Aabb {
        self.0.compute_local_aabb()
    }

    fn compute_local_bounding_sphere(&self) -> BoundingSphere {
        self.0.compute_local_bounding_sphere()
    }

    fn compute_aabb(&self, position: &Pose) -> Aabb {
        self.world_aabb(position)
    }

    fn clone_dyn(&self) -> Box<dyn Shape> {
        Box::new(*self)
    }

    fn scale_dyn(&self, scale: Vector, num_subdivisions: u32) -> Option<Box<dyn Shape>> {
        self.0.scale_dyn(scale, num_subdivisions)
    }

    fn mass_properties(&self, density: Real) -> MassProperties {
        self.0.mass_properties(density)
    }

    fn is_convex(&self) -> bool {
        true
    }

    fn shape_type(&self) -> ShapeType {
        ShapeType::Custom
    }

    fn as_typed_shape(&self) -> TypedShape<'_> {
        TypedShape::Custom(self)
    }

    fn ccd_thickness(&self) -> Real {
        self.0.ccd_thickness()
    }

    fn ccd_angular_thickness(&self) -> Real {
        self.0.ccd_angular_thickness()
    }

    fn as_support_map(&self) -> Option<&dyn SupportMap> {
        Some(&self.0 as &dyn SupportMap)
    }

    fn as_polygonal_feature_map(&self) -> Option<(&dyn PolygonalFeatureMap, Real)> {
        Some((&self.0 as &dyn PolygonalFeatureMap, 0.0))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use parry3d_f64::math::Rotation;
    use proptest::prelude::*;

    proptest! {
        /// The closed-form box is parry's support-map box, to rounding, at any pose.
        #[test]
        fn the_closed_form_box_is_parrys(
            half_height in 0.01..1.0f64,
            radius in 0.01..0.5f64,
            axis in prop::array::uniform3(-1.0..1.0f64),
            angle in -4.0..4.0f64,
            t in prop::array::uniform3(-2.0..2.0f64),
        ) {
            let axis = Vector::new(axis[0], axis[1], axis[2]);
            prop_assume!(axis.length() > 1e-3);
            let pos = Pose {
                rotation: Rotation::from_axis_angle(axis.normalize(), angle),
                translation: Vector::new(t[0], t[1], t[2]),
            };
            let c = Cylinder::new(half_height, radius);
            let (ours, parrys) = (LinkCylinder(c).compute_aabb(&pos), c.compute_aabb(&pos));
            // 1e-12 m: a few roundings on coordinates of ~2 m.
            prop_assert!((ours.mins - parrys.mins).abs().max_element() < 1e-12, "{ours:?} {parrys:?}");
            prop_assert!((ours.maxs - parrys.maxs).abs().max_element() < 1e-12, "{ours:?} {parrys:?}");
        }
    }

    /// An upright cylinder's box: the radius across, the half-height along the axis.
    #[test]
    fn an_axis_aligned_cylinder_has_its_own_extents() {
        let c = LinkCylinder(Cylinder::new(0.3, 0.1));
        let b = c.compute_aabb(&Pose::IDENTITY);
        assert_eq!(b.maxs, Vector::new(0.1, 0.3, 0.1));
        assert_eq!(b.mins, Vector::new(-0.1, -0.3, -0.1));
    }
}
