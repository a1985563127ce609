//! Fixed-size spatial algebra (Featherstone, *Rigid Body Dynamics Algorithms*, 2008, ch. 2),
//! in Pinocchio's ordering: **linear part first, then angular**.
//!
//! - [`Motion`] `(v, ω)`: a spatial velocity/acceleration, `v` being the velocity of the point at
//!   the origin of the frame it is expressed in (m/s, rad/s; or m/s², rad/s²).
//! - [`Force`] `(f, n)`: a wrench, `n` the moment about the origin of the frame (N, N·m).
//! - [`Placement`] (in `placement.rs`) `x_parent = R x_child + p` acts on both
//!   ([`Placement::act_motion`], [`Placement::act_force`] and their inverses, Featherstone eq. 2.24).
//! - [`SpatialInertia`]: a rigid body inertia in the linear form `(m, h = m c, I_o)` with `I_o`
//!   the rotational inertia about the frame origin, so that sums of bodies are plain sums.
//! - [`ArticulatedInertia`]: a general symmetric 6×6 inertia in 3×3 blocks (for ABA).
//!
//! Everything here is `Copy`, allocation-free and inlined into the algorithms.

use crate::inertia::Inertia;
use crate::placement::Placement;
use crate::so3::skew;
use nalgebra::{Matrix3, Vector3, Vector6};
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
    /// The zero motion.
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

    /// From a 6-vector `[v; ω]`.
    #[inline]
    pub fn from_vector(x: &Vector6<f64>) -> Self {
        Self {
            linear: Vector3::new(x[0], x[1], x[2]),
            angular: Vector3::new(x[3], x[4], x[5]),
        }
    }

    /// As a 6-vector `[v; ω]`.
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

impl Force {
    /// The zero force.
    #[inline(always)]
    pub fn zero() -> Self {
        Self {
            linear: Vector3::zeros(),
            angular: Vector3::zeros(),
        }
    }

    /// From force and moment.
    #[inline(always)]
    pub fn new(linear: Vector3<f64>, angular: Vector3<f64>) -> Self {
        Self { linear, angular }
    }

    /// From a 6-vector `[f; n]`.
    #[inline]
    pub fn from_vector(x: &Vector6<f64>) -> Self {
        Self {
            linear: Vector3::new(x[0], x[1], x[2]),
            angular: Vector3::new(x[3], x[4], x[5]),
        }
    }

    /// As a 6-vector `[f; n]`.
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

/// Rigid-body spatial inertia about the origin of the frame it is expressed in, in the linear
/// ("standard parameter") form: mass `m`, first moment `h = m c` and rotational inertia `I_o`
/// about the frame origin, `I_o = I_c − m [c]²` (parallel-axis theorem). Its 6×6 matrix
/// (linear first) is `[[m 1, −[h]], [[h], I_o]]`; sums of bodies are sums of the parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SpatialInertia {
    /// Mass (kg).
    pub mass: f64,
    /// First moment of mass `m c` (kg·m).
    pub first_moment: Vector3<f64>,
    /// Rotational inertia about the frame origin (kg·m²).
    pub rotational: Matrix3<f64>,
}

impl SpatialInertia {
    /// The zero inertia.
    #[inline(always)]
    pub fn zero() -> Self {
        Self {
            mass: 0.0,
            first_moment: Vector3::zeros(),
            rotational: Matrix3::zeros(),
        }
    }

    /// From a body inertia (about its centre of mass, see [`Inertia`]), in the same frame.
    #[inline]
    pub fn from_inertia(b: &Inertia) -> Self {
        let h = b.com * b.mass;
        Self {
            mass: b.mass,
            first_moment: h,
            rotational: b.inertia + parallel_axis(b.mass, &b.com),
        }
    }

    /// The body inertia `b` (given in a child frame) expressed in the parent frame of the
    /// placement `x` (`c' = R c + p`, `I_c' = R I_c Rᵀ`, then the parallel-axis theorem).
    #[inline(always)]
    pub fn from_inertia_placed(b: &Inertia, x: &Placement) -> Self {
        let c = x.act_point(&b.com);
        let ic = x.rotation * b.inertia * x.rotation.transpose();
        Self {
            mass: b.mass,
            first_moment: c * b.mass,
            rotational: ic + parallel_axis(b.mass, &c),
        }
    }

    /// Momentum of the body moving with `m`: `f = m v − h × ω`, `n = I_o ω + h × v`.
    #[inline(always)]
    pub fn apply(&self, m: &Motion) -> Force {
        Force {
            linear: m.linear * self.mass - self.first_moment.cross(&m.angular),
            angular: self.rotational * m.angular + self.first_moment.cross(&m.linear),
        }
    }
}

impl AddAssign for SpatialInertia {
    #[inline(always)]
    fn add_assign(&mut self, o: SpatialInertia) {
        self.mass += o.mass;
        self.first_moment += o.first_moment;
        self.rotational += o.rotational;
    }
}

/// `−m [c]² = m (|c|² 1 − c cᵀ)` (parallel-axis term).
#[inline(always)]
fn parallel_axis(m: f64, c: &Vector3<f64>) -> Matrix3<f64> {
    let mut r = (c * c.transpose()) * (-m);
    let d = m * c.dot(c);
    r[(0, 0)] += d;
    r[(1, 1)] += d;
    r[(2, 2)] += d;
    r
}

/// A general symmetric spatial inertia (articulated-body inertia, Featherstone §7.2) in 3×3
/// blocks, linear first: `f = A v + B ω`, `n = Bᵀ v + C ω`, with `A`, `C` symmetric.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ArticulatedInertia {
    /// Linear–linear block (kg).
    pub a: Matrix3<f64>,
    /// Linear–angular block (kg·m).
    pub b: Matrix3<f64>,
    /// Angular–angular block (kg·m²).
    pub c: Matrix3<f64>,
}

impl ArticulatedInertia {
    /// From a rigid body inertia `(m, c, I_c)` in the same frame: `A = m 1`, `B = −m [c]`,
    /// `C = I_c − m [c]²`.
    #[inline]
    pub fn from_inertia(b: &Inertia) -> Self {
        let s = SpatialInertia::from_inertia(b);
        Self {
            a: Matrix3::identity() * s.mass,
            b: -skew(&s.first_moment),
            c: s.rotational,
        }
    }

    /// Apply to a motion.
    #[inline(always)]
    pub fn apply(&self, m: &Motion) -> Force {
        Force {
            linear: self.a * m.linear + self.b * m.angular,
            angular: self.b.tr_mul(&m.linear) + self.c * m.angular,
        }
    }

    /// Subtract the rank-one term `u uᵀ / d` (`u` a force-like column `I S`).
    #[inline(always)]
    pub fn sub_rank_one(&mut self, u: &Force, inv_d: f64) {
        let ul = u.linear * inv_d;
        let ua = u.angular * inv_d;
        self.a -= ul * u.linear.transpose();
        self.b -= ul * u.angular.transpose();
        self.c -= ua * u.angular.transpose();
    }

    /// This inertia (in the child frame of `x`) expressed in the parent frame:
    /// `I_p = X*·I·X⁻¹` with rotated blocks `A', B', C'` and `P = [p]`:
    /// `A_p = A'`, `B_p = B' − A' P`, `C_p = C' − B'ᵀ P + P B' − P A' P`.
    #[inline]
    pub fn transformed(&self, x: &Placement) -> Self {
        let r = &x.rotation;
        let rt = r.transpose();
        let a = r * self.a * rt;
        let b = r * self.b * rt;
        let c = r * self.c * rt;
        let p = skew(&x.translation);
        let bp = b - a * p;
        // C_p = C' − B'ᵀ P + P B' − P A' P = C' + P (B' − A' P) − B'ᵀ P
        let cp = c + p * bp - b.tr_mul(&p);
        Self { a, b: bp, c: cp }
    }
}

impl AddAssign for ArticulatedInertia {
    #[inline(always)]
    fn add_assign(&mut self, o: ArticulatedInertia) {
        self.a += o.a;
        self.b += o.b;
        self.c += o.c;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Matrix6;

    fn placement(rpy: (f64, f64, f64), p: Vector3<f64>) -> Placement {
        Placement {
            rotation: *nalgebra::Rotation3::from_euler_angles(rpy.0, rpy.1, rpy.2).matrix(),
            translation: p,
        }
    }

    /// The 6×6 motion transform `[[R, p̂R], [0, R]]` (linear first) of `Placement::act_motion`.
    fn motion_matrix(x: &Placement) -> Matrix6<f64> {
        let mut m = Matrix6::zeros();
        m.fixed_view_mut::<3, 3>(0, 0).copy_from(&x.rotation);
        m.fixed_view_mut::<3, 3>(0, 3)
            .copy_from(&(skew(&x.translation) * x.rotation));
        m.fixed_view_mut::<3, 3>(3, 3).copy_from(&x.rotation);
        m
    }

    /// `[[m 1, −[h]], [[h], I_o]]` (linear first).
    fn spatial_matrix(s: &SpatialInertia) -> Matrix6<f64> {
        let mut x = Matrix6::zeros();
        let h = skew(&s.first_moment);
        x.fixed_view_mut::<3, 3>(0, 0)
            .copy_from(&(Matrix3::identity() * s.mass));
        x.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-h));
        x.fixed_view_mut::<3, 3>(3, 0).copy_from(&h);
        x.fixed_view_mut::<3, 3>(3, 3).copy_from(&s.rotational);
        x
    }

    /// `[[A, B], [Bᵀ, C]]`.
    fn articulated_matrix(a: &ArticulatedInertia) -> Matrix6<f64> {
        let mut x = Matrix6::zeros();
        x.fixed_view_mut::<3, 3>(0, 0).copy_from(&a.a);
        x.fixed_view_mut::<3, 3>(0, 3).copy_from(&a.b);
        x.fixed_view_mut::<3, 3>(3, 0).copy_from(&a.b.transpose());
        x.fixed_view_mut::<3, 3>(3, 3).copy_from(&a.c);
        x
    }

    /// `m ↦ v × m` (linear first): `[[ω̂, v̂], [0, ω̂]]`.
    fn cross_matrix(v: &Motion) -> Matrix6<f64> {
        let mut x = Matrix6::zeros();
        let w = skew(&v.angular);
        x.fixed_view_mut::<3, 3>(0, 0).copy_from(&w);
        x.fixed_view_mut::<3, 3>(0, 3).copy_from(&skew(&v.linear));
        x.fixed_view_mut::<3, 3>(3, 3).copy_from(&w);
        x
    }

    #[test]
    fn inertia_transform_matches_matrix_form() {
        let b = Inertia {
            mass: 2.5,
            com: Vector3::new(0.1, -0.2, 0.3),
            inertia: Matrix3::new(0.3, 0.01, 0.02, 0.01, 0.4, -0.03, 0.02, -0.03, 0.5),
        };
        let x = placement((0.3, -0.7, 1.1), Vector3::new(0.5, -0.4, 0.9));
        let xm = motion_matrix(&x);
        let xinv = motion_matrix(&x.inverse());
        // I_parent = X⁻ᵀ I X⁻¹ with X the motion transform. Tolerance 1e-12: entries are O(1),
        // a few dozen rounding errors of 1e-16 each.
        let expected = xinv.transpose() * spatial_matrix(&SpatialInertia::from_inertia(&b)) * xinv;
        let placed = spatial_matrix(&SpatialInertia::from_inertia_placed(&b, &x));
        let art = articulated_matrix(&ArticulatedInertia::from_inertia(&b).transformed(&x));
        assert!((expected - placed).norm() < 1e-12, "{expected} {placed}");
        assert!((expected - art).norm() < 1e-12);
        // The body form (m, c, I_c) applies like the matrix.
        let m = Motion::new(Vector3::new(1.0, 2.0, -3.0), Vector3::new(-0.5, 0.7, 0.2));
        let direct = b.transformed(&x).apply(&m).to_vector();
        assert!((expected * m.to_vector() - direct).norm() < 1e-12);
        assert!((xm * m.to_vector() - x.act_motion(&m).to_vector()).norm() < 1e-12);
        assert!((x.act_inv_motion(&x.act_motion(&m)).to_vector() - m.to_vector()).norm() < 1e-12);
        let f = Force::new(m.angular, m.linear);
        assert!((xinv.transpose() * f.to_vector() - x.act_force(&f).to_vector()).norm() < 1e-12);
        assert!((x.act_inv_force(&x.act_force(&f)).to_vector() - f.to_vector()).norm() < 1e-12);
        // Power is frame-invariant.
        assert!((m.dot(&f) - x.act_motion(&m).dot(&x.act_force(&f))).abs() < 1e-12);
    }

    #[test]
    fn cross_products_match_matrix_form() {
        let v = Motion::new(Vector3::new(0.3, -1.0, 2.0), Vector3::new(1.5, 0.2, -0.4));
        let m = Motion::new(Vector3::new(-0.1, 0.6, 0.9), Vector3::new(0.8, -0.3, 0.5));
        let f = Force::new(m.linear, m.angular);
        let x = cross_matrix(&v);
        // 1e-14: O(1) entries, a handful of products each.
        assert!((x * m.to_vector() - v.cross(&m).to_vector()).norm() < 1e-14);
        assert!((-x.transpose() * f.to_vector() - v.cross_force(&f).to_vector()).norm() < 1e-14);
    }
}
