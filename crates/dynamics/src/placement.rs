//! Rigid transforms ([`Placement`], Pinocchio's `SE3`) and how they act on points, spatial
//! motions and spatial forces (Featherstone, *Rigid Body Dynamics Algorithms*, 2008, eq. 2.24,
//! linear part first as in Pinocchio).
//!
//! A placement `x_parent = R x_child + p` is named after the two frames it relates, parent
//! first: `world_from_joint` is `oMi`, `parent_from_joint` is `liMi`.

use crate::motion::{Force, Motion};
use crate::so3::rotation_deviation;
use nalgebra::{Matrix3, Vector3};

/// A rigid transform `x_parent = rotation * x_child + translation`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Placement {
    /// Rotation of the child frame's axes in the parent frame (columns = child axes).
    pub rotation: Matrix3<f64>,
    /// Origin of the child frame in the parent frame (m).
    pub translation: Vector3<f64>,
}

impl Placement {
    /// The identity placement.
    pub fn identity() -> Self {
        Self {
            rotation: Matrix3::identity(),
            translation: Vector3::zeros(),
        }
    }

    /// Composition `self * other` (apply `other` first, then `self`).
    pub fn compose(&self, other: &Placement) -> Placement {
        Placement {
            rotation: self.rotation * other.rotation,
            translation: self.rotation * other.translation + self.translation,
        }
    }

    /// How far this is from a rigid transform: `max(‖RᵀR − 1‖_max, |det R − 1|)`, `+∞` when
    /// an entry of the rotation or the translation is not finite. Compare with
    /// [`RIGID_TOLERANCE`].
    pub fn rigid_deviation(&self) -> f64 {
        let r = &self.rotation;
        if !r
            .iter()
            .chain(self.translation.iter())
            .all(|x| x.is_finite())
        {
            return f64::INFINITY;
        }
        rotation_deviation(r)
    }

    /// The inverse transform.
    pub fn inverse(&self) -> Placement {
        let rt = self.rotation.transpose();
        Placement {
            rotation: rt,
            translation: -(rt * self.translation),
        }
    }

    /// Transform a point from the child frame to the parent frame: `R x + p`.
    #[inline(always)]
    pub fn act_point(&self, x: &Vector3<f64>) -> Vector3<f64> {
        self.rotation * x + self.translation
    }

    /// Motion from child to parent coordinates: `ω' = R ω`, `v' = R v + p × ω'`
    /// (Featherstone eq. 2.24 in Pinocchio's `SE3::act`).
    #[inline(always)]
    pub fn act_motion(&self, m: &Motion) -> Motion {
        let angular = self.rotation * m.angular;
        Motion {
            linear: self.rotation * m.linear + self.translation.cross(&angular),
            angular,
        }
    }

    /// Motion from parent to child coordinates: `ω = Rᵀ ω'`, `v = Rᵀ (v' − p × ω')`.
    #[inline(always)]
    pub fn act_inv_motion(&self, m: &Motion) -> Motion {
        Motion {
            linear: self
                .rotation
                .tr_mul(&(m.linear - self.translation.cross(&m.angular))),
            angular: self.rotation.tr_mul(&m.angular),
        }
    }

    /// Force from child to parent coordinates: `f' = R f`, `n' = R n + p × f'`.
    #[inline(always)]
    pub fn act_force(&self, f: &Force) -> Force {
        let linear = self.rotation * f.linear;
        Force {
            angular: self.rotation * f.angular + self.translation.cross(&linear),
            linear,
        }
    }

    /// Force from parent to child coordinates: `f = Rᵀ f'`, `n = Rᵀ (n' − p × f')`.
    #[inline(always)]
    pub fn act_inv_force(&self, f: &Force) -> Force {
        Force {
            linear: self.rotation.tr_mul(&f.linear),
            angular: self
                .rotation
                .tr_mul(&(f.angular - self.translation.cross(&f.linear))),
        }
    }
}

/// Accepted [`Placement::rigid_deviation`] of a placement given by a user (a base, a grip, a
/// waypoint). A matrix computed in floating point (products of rotations, a parsed file) is off
/// by a few 1e-16; one written with few digits (0.7071 for √½) by ~1e-5 and would make a
/// grasped object non-rigid. 1e-9 accepts the first and rejects the second.
pub const RIGID_TOLERANCE: f64 = 1e-9;
