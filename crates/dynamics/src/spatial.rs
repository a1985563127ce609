//! Fixed-size spatial algebra (Featherstone, *Rigid Body Dynamics Algorithms*, 2008, ch. 2),
//! in Pinocchio's ordering: **linear part first, then angular**.
//!
//! - [`Motion`] and [`Force`] (in `motion.rs`): spatial velocities/accelerations and wrenches.
//! - [`Placement`] (in `placement.rs`) `x_parent = R x_child + p` acts on both
//!   ([`Placement::act_motion`], [`Placement::act_force`] and their inverses, Featherstone eq. 2.24).
//! - [`SpatialInertia`]: a rigid body inertia in the linear form `(m, h = m c, I_o)` with `I_o`
//!   the rotational inertia about the frame origin, so that sums of bodies are plain sums.
//! - [`ArticulatedInertia`]: a general symmetric 6×6 inertia in 3×3 blocks (for ABA).
//!
//! Everything here is `Copy`, allocation-free and inlined into the algorithms.

use crate::inertia::Inertia;
use crate::motion::{Force, Motion};
use crate::placement::Placement;
use crate::so3::skew;
use nalgebra::{Matrix3, Vector3};
use std::ops::AddAssign;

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

/// A rigid-body (or composite) inertia about the world origin (CRBA's form), world axes, in compact form:
/// mass (kg), first moment `h = m c` (kg·m) and the symmetric rotational inertia about the
/// origin `I_o = I_c − m [c]²` (kg·m²) as `[xx, yy, zz, xy, xz, yz]`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct CompactInertia {
    pub(crate) mass: f64,
    pub(crate) h: [f64; 3],
    pub(crate) i: [f64; 6],
}

impl CompactInertia {
    /// Body `b` (given in the frame of placement `x`, *world ← joint*) about the world origin:
    /// `c' = R c + p`, `I_o = R I_c Rᵀ + m (|c'|² 1 − c' c'ᵀ)` (parallel-axis theorem).
    /// `FMA`: fused multiply-adds ([`crate::so3::mac`]); otherwise the portable arithmetic.
    #[inline(always)]
    pub(crate) fn placed<const FMA: bool>(b: &Inertia, x: &Placement) -> Self {
        let ma = crate::so3::mac::<FMA>;
        let r = &x.rotation;
        let ic = &b.inertia;
        let c = if FMA {
            let (p, t) = (&b.com, &x.translation);
            let row = |k: usize| ma(r[(k, 2)], p.z, ma(r[(k, 1)], p.y, ma(r[(k, 0)], p.x, t[k])));
            Vector3::new(row(0), row(1), row(2))
        } else {
            x.act_point(&b.com)
        };
        // R I_c Rᵀ, upper triangle. A body inertia diagonal in its joint frame (principal
        // axes along the joint frame's, as most URDF links are written) is
        // `d₂ 1 + (d₀ − d₂) r₀ r₀ᵀ + (d₁ − d₂) r₁ r₁ᵀ` (Rᵀ R = 1; r_k the columns of R):
        // 18 products. Otherwise A = R I_c (27 products), then the upper triangle of A Rᵀ (18).
        let rot = if ic[(0, 1)] == 0.0 && ic[(0, 2)] == 0.0 && ic[(1, 2)] == 0.0 {
            let d2 = ic[(2, 2)];
            let (e0, e1) = (ic[(0, 0)] - d2, ic[(1, 1)] - d2);
            let (r0, r1) = (r.column(0), r.column(1));
            let w0 = [e0 * r0[0], e0 * r0[1], e0 * r0[2]];
            let w1 = [e1 * r1[0], e1 * r1[1], e1 * r1[2]];
            let rr = |k: usize, l: usize| ma(w1[k], r1[l], w0[k] * r0[l]);
            [
                rr(0, 0) + d2,
                rr(1, 1) + d2,
                rr(2, 2) + d2,
                rr(0, 1),
                rr(0, 2),
                rr(1, 2),
            ]
        } else {
            let a = if FMA {
                Matrix3::from_fn(|k, l| {
                    ma(
                        r[(k, 2)],
                        ic[(2, l)],
                        ma(r[(k, 1)], ic[(1, l)], r[(k, 0)] * ic[(0, l)]),
                    )
                })
            } else {
                r * ic
            };
            let rr = |k: usize, l: usize| {
                ma(
                    a[(k, 2)],
                    r[(l, 2)],
                    ma(a[(k, 1)], r[(l, 1)], a[(k, 0)] * r[(l, 0)]),
                )
            };
            [rr(0, 0), rr(1, 1), rr(2, 2), rr(0, 1), rr(0, 2), rr(1, 2)]
        };
        Self::about_world_origin::<FMA>(b.mass, [c.x, c.y, c.z], rot)
    }

    /// The parallel-axis step of [`CompactInertia::placed`] (and of CRBA's by-columns copy of
    /// its rotation): mass `m`, centre of mass `c'` (world, m) and `R I_c Rᵀ`'s upper triangle
    /// `rot` (`[xx, yy, zz, xy, xz, yz]`) give `h = m c'` and
    /// `I_o = R I_c Rᵀ + m (|c'|² 1 − c' c'ᵀ)`.
    #[inline(always)]
    pub(crate) fn about_world_origin<const FMA: bool>(m: f64, c: [f64; 3], rot: [f64; 6]) -> Self {
        let ma = crate::so3::mac::<FMA>;
        let [cx, cy, cz] = c;
        let mx = m * cx;
        let my = m * cy;
        let mz = m * cz;
        Self {
            mass: m,
            h: [mx, my, mz],
            i: [
                rot[0] + ma(mz, cz, my * cy),
                rot[1] + ma(mz, cz, mx * cx),
                rot[2] + ma(my, cy, mx * cx),
                ma(-mx, cy, rot[3]),
                ma(-mx, cz, rot[4]),
                ma(-my, cz, rot[5]),
            ],
        }
    }

    #[inline(always)]
    pub(crate) fn add(&mut self, o: &CompactInertia) {
        self.mass += o.mass;
        for k in 0..3 {
            self.h[k] += o.h[k];
        }
        for k in 0..6 {
            self.i[k] += o.i[k];
        }
    }
}

/// The Coriolis matrix's body term `B = ½ (İ + X(I v))` (`coriolis.rs`) in compact form, as
/// the AVX2/FMA build keeps it: `B = [[0, [d01]], [[d10], S + [w]]]` (linear first) with `S`
/// symmetric, `[xx, yy, zz, xy, xz, yz]`, and `[·]` the skew matrix. Sums of bodies are sums
/// of the parameters.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct CompactCoriolisB {
    pub(crate) d01: Vector3<f64>,
    pub(crate) d10: Vector3<f64>,
    pub(crate) s: [f64; 6],
    pub(crate) w: Vector3<f64>,
}

impl AddAssign for CompactCoriolisB {
    #[inline(always)]
    fn add_assign(&mut self, o: CompactCoriolisB) {
        self.d01 += o.d01;
        self.d10 += o.d10;
        for k in 0..6 {
            self.s[k] += o.s[k];
        }
        self.w += o.w;
    }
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
