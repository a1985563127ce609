//! Spatial motion and force vectors (Featherstone, *Rigid Body Dynamics Algorithms*, 2008,
//! ch. 2) in Pinocchio's ordering, **linear part first, then angular**:
//! [`Motion`] `(v, ω)`, `v` the velocity of the point at the origin of the frame it is
//! expressed in (m/s, rad/s; or m/s², rad/s²), and [`Force`] `(f, n)`, `n` the moment about
//! that origin (N, N·m). `Copy`, allocation-free, inlined into the algorithms.

use nalgebra::{Vector3, Vector6};
use std::ops::{Add, AddAssign, Mul, Neg, Sub, SubAssign};

/// A spatial motion vector `(v, ω)` (linear first), expressed in some frame at its origin.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Motion {
    /// Linear part: velocity (m/s) or acceleration (m/s²) of the point at the frame origin.
    pub linear: Vector3<f64>,
    /// Angular part (rad/s or rad/s²).
    pub angular: Vector3<f64>,
}

/// A spatial force vector (wrench) `(f, n)` (force first), moment `n` about the frame origin.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Force {
    /// Force (N).
    pub linear: Vector3<f64>,
    /// Moment about the frame origin (N·m).
    pub angular: Vector3<f64>,
}

impl Motion {
    /// Spatial cross product of motions `self × m = (ω × v' + v × ω', ω × ω')`
    /// (Featherstone eq. 2.31, reordered linear-first).
    #[inline(always)]
    pub fn cross(&self, m: &Motion) -> Motion {
        Motion {
            linear: self.angular.cross(&m.linear) + self.linear.cross(&m.angular),
            angular: self.angular.cross(&m.angular),
        }
    }

    /// Dual cross product `self ×* f = (ω × f, ω × n + v × f)` (Featherstone eq. 2.32).
    #[inline(always)]
    pub fn cross_force(&self, f: &Force) -> Force {
        Force {
            linear: self.angular.cross(&f.linear),
            angular: self.angular.cross(&f.angular) + self.linear.cross(&f.linear),
        }
    }

    /// Scalar product with a force (power, W): `v·f + ω·n`.
    #[inline(always)]
    pub fn dot(&self, f: &Force) -> f64 {
        self.linear.dot(&f.linear) + self.angular.dot(&f.angular)
    }
}

/// The constructors and 6-vector conversions shared by [`Motion`] and [`Force`] (both are a
/// linear and an angular 3-vector, stacked linear first).
macro_rules! stacked_pair {
    ($t:ident, $what:literal, $stack:literal) => {
        impl $t {
            #[doc = concat!("The zero ", $what, ".")]
            #[inline(always)]
            pub fn zero() -> Self {
                Self {
                    linear: Vector3::zeros(),
                    angular: Vector3::zeros(),
                }
            }

            /// From its linear and angular parts.
            #[inline(always)]
            pub fn new(linear: Vector3<f64>, angular: Vector3<f64>) -> Self {
                Self { linear, angular }
            }

            #[doc = concat!("From a 6-vector `", $stack, "`.")]
            #[inline]
            pub fn from_vector(x: &Vector6<f64>) -> Self {
                Self {
                    linear: Vector3::new(x[0], x[1], x[2]),
                    angular: Vector3::new(x[3], x[4], x[5]),
                }
            }

            #[doc = concat!("As a 6-vector `", $stack, "`.")]
            #[inline]
            pub fn to_vector(&self) -> Vector6<f64> {
                Vector6::new(
                    self.linear.x,
                    self.linear.y,
                    self.linear.z,
                    self.angular.x,
                    self.angular.y,
                    self.angular.z,
                )
            }
        }
    };
}

stacked_pair!(Motion, "motion", "[v; ω]");
stacked_pair!(Force, "force", "[f; n]");

macro_rules! impl_vector_ops {
    ($t:ty) => {
        impl Add for $t {
            type Output = $t;
            #[inline(always)]
            fn add(self, o: $t) -> $t {
                Self {
                    linear: self.linear + o.linear,
                    angular: self.angular + o.angular,
                }
            }
        }
        impl Sub for $t {
            type Output = $t;
            #[inline(always)]
            fn sub(self, o: $t) -> $t {
                Self {
                    linear: self.linear - o.linear,
                    angular: self.angular - o.angular,
                }
            }
        }
        impl Neg for $t {
            type Output = $t;
            #[inline(always)]
            fn neg(self) -> $t {
                Self {
                    linear: -self.linear,
                    angular: -self.angular,
                }
            }
        }
        impl Mul<f64> for $t {
            type Output = $t;
            #[inline(always)]
            fn mul(self, s: f64) -> $t {
                Self {
                    linear: self.linear * s,
                    angular: self.angular * s,
                }
            }
        }
        impl AddAssign for $t {
            #[inline(always)]
            fn add_assign(&mut self, o: $t) {
                self.linear += o.linear;
                self.angular += o.angular;
            }
        }
        impl SubAssign for $t {
            #[inline(always)]
            fn sub_assign(&mut self, o: $t) {
                self.linear -= o.linear;
                self.angular -= o.angular;
            }
        }
    };
}
impl_vector_ops!(Motion);
impl_vector_ops!(Force);
