//! The Coriolis matrix `C(q, q̇)` with `C q̇ = H(q, q̇)` (Choi–Lee eq. 1's velocity term) and
//! `Ḋ − 2C` skew-symmetric, as Pinocchio's `computeCoriolisMatrix` (Echeandia & Wensing,
//! "Numerical methods to compute the Coriolis matrix and Christoffel symbols for rigid-body
//! systems", J. Comput. Nonlinear Dyn. 2021).
//!
//! In world coordinates at the world origin, with body `k`'s inertia `I_k`, spatial velocity
//! `v_k`, Jacobian `J_k` (columns `S_j` of its supporting joints) and `J̇_k` (columns
//! `Ṡ_j = v_j × S_j`):
//! `C = Σ_k J_kᵀ (I_k J̇_k + B_k J_k)`, `B_k = ½ (İ_k + X(I_k v_k))`, where
//! `İ_k = v_k ×* I_k − I_k v_k×` (symmetric) and `X(h)` is the skew matrix of `m ↦ m ×* h`.
//! Then `B_k v_k = v_k ×* I_k v_k` (so `C q̇` is RNEA's velocity term) and
//! `Ḋ − 2C = Σ_k (J̇_kᵀ I_k J_k − J_kᵀ I_k J̇_k) − J_kᵀ X(I_k v_k) J_k` is skew.
//! Grouping bodies into subtrees (composite `I^c_i`, `B^c_i`):
//! `C_ji = S_jᵀ (I^c_i Ṡ_i + B^c_i S_i)` and `C_ij = (I^c_i S_i)ᵀ Ṡ_j + (B^c_iᵀ S_i)ᵀ S_j` for
//! every ancestor `j ⪯ i` (`j ≺ i` for the second), zero when neither supports the other.

use crate::data::{Data, DimensionError, check_dims};
use crate::fused::{add_cross, cross, dispatch, mac, motion_cross};
use crate::joint::world_subspace;
use crate::kinematics::placements_body;
use crate::model::Model;
use crate::motion::{Force, Motion};
use crate::so3::skew;
use crate::spatial::{CompactCoriolisB, CompactInertia, SpatialInertia};
use nalgebra::{DMatrix, Matrix6, Vector3};

/// Coriolis matrix `C(q, q̇)` (N·m·s/rad, …) into `data.coriolis`, such that `C(q, q̇) q̇` is
/// `H(q, q̇)` of Choi–Lee eq. 1 and `Ḋ − 2C` is skew-symmetric. Fills `data.world_from_joint` and
/// `data.velocity_in_world`.
pub fn coriolis_matrix<'a>(
    model: &Model,
    data: &'a mut Data,
    q: &[f64],
    qd: &[f64],
) -> Result<&'a DMatrix<f64>, DimensionError> {
    check_dims(model, data, &[("q", q.len()), ("qd", qd.len())])?;
    coriolis_dispatched(model, data, q, qd);
    Ok(&data.coriolis)
}

dispatch! {
    /// The algorithm into `data.coriolis` (dimensions checked).
    fn coriolis_dispatched / coriolis_avx2_fma(
        model: &Model,
        data: &mut Data,
        q: &[f64],
        qd: &[f64],
    ) = coriolis_body
}

/// The algorithm (module docs). `F`: the AVX2/FMA build, with fused multiply-adds
/// ([`crate::fused`]) and the inertias and `B` terms in compact form (CRBA's
/// [`CompactInertia`], [`CompactCoriolisB`]: the zero and symmetric blocks are not computed,
/// stored nor multiplied); otherwise the portable arithmetic on full 6×6 matrices.
#[inline(always)]
fn coriolis_body<const F: bool>(model: &Model, data: &mut Data, q: &[f64], qd: &[f64]) {
    let n = model.joints.len();
    // Placements (a serial chain of 3×3 products) first; the per-body work is independent
    // and pipelines in the following loops.
    placements_body::<F>(model, data, q);
    let mut vp = Motion::zero();
    for (i, j) in model.joints.iter().enumerate() {
        let s = world_subspace(j, &data.world_from_joint[i]);
        if let Some(p) = j.parent {
            if p + 1 != i {
                vp = data.velocity_in_world[p];
            }
        } else {
            vp = Motion::zero();
        }
        let v = motion_mac::<F>(&vp, &s, qd[i]);
        data.velocity_in_world[i] = v;
        data.subspace_in_world[i] = s;
        vp = v;
    }
    for i in 0..n {
        let v = data.velocity_in_world[i];
        data.subspace_dot_in_world[i] = motion_cross::<F>(&v, &data.subspace_in_world[i]);
        let x = &data.world_from_joint[i];
        if F {
            let y = CompactInertia::placed::<F>(&model.bodies[i], x);
            data.coriolis_compact_b_in_world[i] = compact_body_b(&y, &v);
            data.crba_composite_in_world[i] = y;
        } else {
            let y = SpatialInertia::from_inertia_placed(&model.bodies[i], x);
            data.coriolis_b_in_world[i] = body_b(&y, &v);
            data.composite_in_world[i] = y;
        }
    }
    let c = data.coriolis.as_mut_slice();
    c.fill(0.0);
    for i in (0..n).rev() {
        let s = data.subspace_in_world[i];
        let sd = data.subspace_dot_in_world[i];
        // f_i = I^c Ṡ_i + B^c S_i, g1 = I^c S_i, g2 = B^cᵀ S_i.
        let (fi, g1, g2) = if F {
            let yc = data.crba_composite_in_world[i];
            let bc = data.coriolis_compact_b_in_world[i];
            let (bs, bts) = compact_b_apply(&bc, &s);
            (
                compact_apply(&yc, &sd, &bs),
                compact_apply(&yc, &s, &Force::zero()),
                bts,
            )
        } else {
            let yc = data.composite_in_world[i];
            let bc = data.coriolis_b_in_world[i];
            (
                yc.apply(&sd) + Force::from_vector(&(bc * s.to_vector())),
                yc.apply(&s),
                Force::from_vector(&(bc.tr_mul(&s.to_vector()))),
            )
        };
        // Column i: C_ji for ancestors j ⪯ i.
        c[i * n + i] = s.dot(&fi);
        for jdx in model.joint_support(i).skip(1) {
            c[i * n + jdx] = data.subspace_in_world[jdx].dot(&fi);
            c[jdx * n + i] =
                data.subspace_dot_in_world[jdx].dot(&g1) + data.subspace_in_world[jdx].dot(&g2);
        }
        if let Some(p) = model.joints[i].parent {
            if F {
                let (yc, bc) = (
                    data.crba_composite_in_world[i],
                    data.coriolis_compact_b_in_world[i],
                );
                data.crba_composite_in_world[p].add(&yc);
                data.coriolis_compact_b_in_world[p] += bc;
            } else {
                let (yc, bc) = (data.composite_in_world[i], data.coriolis_b_in_world[i]);
                data.composite_in_world[p] += yc;
                data.coriolis_b_in_world[p] += bc;
            }
        }
    }
}

/// `m + s x` per component (fused in the AVX2/FMA build, `F`).
#[inline(always)]
fn motion_mac<const F: bool>(m: &Motion, s: &Motion, x: f64) -> Motion {
    if !F {
        return *m + *s * x;
    }
    let v = |a: &Vector3<f64>, b: &Vector3<f64>| {
        Vector3::new(
            mac::<F>(b.x, x, a.x),
            mac::<F>(b.y, x, a.y),
            mac::<F>(b.z, x, a.z),
        )
    };
    Motion::new(v(&m.linear, &s.linear), v(&m.angular, &s.angular))
}

/// `S x` for a symmetric `S = [xx, yy, zz, xy, xz, yz]`, fused (AVX2/FMA build).
#[inline(always)]
fn sym_apply(s: &[f64; 6], x: &Vector3<f64>) -> Vector3<f64> {
    let m = mac::<true>;
    Vector3::new(
        m(s[4], x.z, m(s[3], x.y, s[0] * x.x)),
        m(s[5], x.z, m(s[1], x.y, s[3] * x.x)),
        m(s[2], x.z, m(s[5], x.y, s[4] * x.x)),
    )
}

/// `I m + e` for a compact inertia (`f = m v − h × ω`, `n = I_o ω + h × v`), fused
/// (AVX2/FMA build).
#[inline(always)]
fn compact_apply(y: &CompactInertia, m: &Motion, e: &Force) -> Force {
    let h = Vector3::new(y.h[0], y.h[1], y.h[2]);
    let lin = add_cross::<true>(&e.linear, &m.angular, &h);
    let linear = Vector3::new(
        mac::<true>(y.mass, m.linear.x, lin.x),
        mac::<true>(y.mass, m.linear.y, lin.y),
        mac::<true>(y.mass, m.linear.z, lin.z),
    );
    let angular = add_cross::<true>(&(sym_apply(&y.i, &m.angular) + e.angular), &h, &m.linear);
    Force { linear, angular }
}

/// `(B s, Bᵀ s)` for `B = [[0, [d01]], [[d10], S + [w]]]` ([`CompactCoriolisB`]) and
/// `s = (v, ω)`: `B s = (d01 × ω, d10 × v + S ω + w × ω)`,
/// `Bᵀ s = (ω × d10, v × d01 + S ω + ω × w)`; fused (AVX2/FMA build).
#[inline(always)]
fn compact_b_apply(b: &CompactCoriolisB, s: &Motion) -> (Force, Force) {
    let (v, w) = (&s.linear, &s.angular);
    let sw = sym_apply(&b.s, w);
    let bs = Force {
        linear: cross::<true>(&b.d01, w),
        angular: add_cross::<true>(&add_cross::<true>(&sw, &b.d10, v), &b.w, w),
    };
    let bts = Force {
        linear: cross::<true>(w, &b.d10),
        angular: add_cross::<true>(&add_cross::<true>(&sw, v, &b.d01), w, &b.w),
    };
    (bs, bts)
}

/// [`body_b`] in compact form ([`CompactCoriolisB`]), fused (AVX2/FMA build): with
/// `(f, n) = I v`, `d01 = ½ (h × ω − m v_l − f)`, `d10 = ½ (m v_l − h × ω − f)`, `w = −½ n`
/// and `S = ½ ([ω] I_o − I_o [ω] − (h v_lᵀ + v_l hᵀ) + 2 (v_l·h) 1)`, whose entry `(k, l)`
/// is `½ ((ω × i_l)_k + (ω × i_k)_l − h_k v_l − v_k h_l + 2 δ_kl v_l·h)` (`i_l` column `l` of
/// the symmetric `I_o`).
#[inline(always)]
fn compact_body_b(y: &CompactInertia, v: &Motion) -> CompactCoriolisB {
    let m = mac::<true>;
    let h = Vector3::new(y.h[0], y.h[1], y.h[2]);
    let (vl, w) = (&v.linear, &v.angular);
    let f = compact_apply(y, v, &Force::zero());
    let hw = cross::<true>(&h, w);
    let d01 = Vector3::new(
        m(-y.mass, vl.x, hw.x - f.linear.x),
        m(-y.mass, vl.y, hw.y - f.linear.y),
        m(-y.mass, vl.z, hw.z - f.linear.z),
    ) * 0.5;
    let d10 = Vector3::new(
        m(y.mass, vl.x, -hw.x - f.linear.x),
        m(y.mass, vl.y, -hw.y - f.linear.y),
        m(y.mass, vl.z, -hw.z - f.linear.z),
    ) * 0.5;
    let io = &y.i;
    // Columns of the symmetric I_o.
    let col = [
        Vector3::new(io[0], io[3], io[4]),
        Vector3::new(io[3], io[1], io[5]),
        Vector3::new(io[4], io[5], io[2]),
    ];
    let wc = [
        cross::<true>(w, &col[0]),
        cross::<true>(w, &col[1]),
        cross::<true>(w, &col[2]),
    ];
    let vh = 2.0 * vl.dot(&h);
    let e = |k: usize, l: usize| {
        let x = wc[l][k] + wc[k][l];
        let x = m(-h[k], vl[l], m(-vl[k], h[l], x));
        0.5 * if k == l { x + vh } else { x }
    };
    CompactCoriolisB {
        d01,
        d10,
        s: [e(0, 0), e(1, 1), e(2, 2), e(0, 1), e(0, 2), e(1, 2)],
        w: f.angular * -0.5,
    }
}

/// `B = ½ (v×* I − I v× + X(I v))` (linear-first 6×6; see module docs).
fn body_b(y: &SpatialInertia, v: &Motion) -> Matrix6<f64> {
    // Blocks of İ = v×* I − I v× with I = [[m 1, −[h]], [[h], I_o]], v = (v_l, ω), using
    // [a][b] − [b][a] = [a × b] and [a][b] + [b][a] = b aᵀ + a bᵀ − 2 (a·b) 1:
    //   İ_00 = 0,  İ_01 = [h × ω − m v_l],  İ_10 = [m v_l − h × ω],
    //   İ_11 = [ω] I_o − I_o [ω] − (h v_lᵀ + v_l hᵀ − 2 (v_l·h) 1);
    // and X(f, n) = [[0, −[f]], [−[f], −[n]]] for (f, n) = I v.
    let h = &y.first_moment;
    let vl = &v.linear;
    let w = &v.angular;
    let f = y.apply(v);
    let hw = h.cross(w);
    let mv = vl * y.mass;
    let b01 = skew(&(hw - mv - f.linear));
    let b10 = skew(&(mv - hw - f.linear));
    let sw = skew(w);
    let mut b11 = sw * y.rotational
        - y.rotational * sw
        - (h * vl.transpose() + vl * h.transpose())
        - skew(&f.angular);
    let d = 2.0 * vl.dot(h);
    b11[(0, 0)] += d;
    b11[(1, 1)] += d;
    b11[(2, 2)] += d;
    let mut b = Matrix6::zeros();
    b.fixed_view_mut::<3, 3>(0, 3).copy_from(&(b01 * 0.5));
    b.fixed_view_mut::<3, 3>(3, 0).copy_from(&(b10 * 0.5));
    b.fixed_view_mut::<3, 3>(3, 3).copy_from(&(b11 * 0.5));
    b
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fused::testing::{Build, builds_agree};

    /// The AVX2/FMA build (compact inertias and `B` terms, fused multiply-adds) and the
    /// portable one (full 6×6 matrices) agree (`builds_agree`) to 5e-14 of the largest entry
    /// of `C`: each entry is a sum over a subtree of products of O(1) placements, inertias
    /// and velocities, a few hundred roundings of ~1e-16 each (the worst seen is ~6e-15).
    #[test]
    fn simd_and_portable_builds_agree() {
        builds_agree("coriolis", 5e-14, |m, d, s, b| {
            match b {
                Build::Portable => coriolis_body::<false>(m, d, &s.q, &s.qd),
                // SAFETY: `builds_agree` runs the AVX2/FMA build only where the CPU has
                // AVX2 and FMA.
                #[cfg(target_arch = "x86_64")]
                Build::Fused => unsafe { coriolis_avx2_fma(m, d, &s.q, &s.qd) },
                _ => {
                    coriolis_matrix(m, d, &s.q, &s.qd).unwrap();
                }
            }
            d.coriolis.as_slice().to_vec()
        });
    }
}
