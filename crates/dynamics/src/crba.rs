//! The joint-space mass matrix `D(q)` (Choi–Lee eq. 1) by the Composite Rigid Body Algorithm
//! (Featherstone, *Rigid Body Dynamics Algorithms*, Table 6.2), in world coordinates:
//!
//! with `S_i` joint `i`'s motion subspace and `I_i` body `i`'s inertia, both in world
//! coordinates at the world origin, and `I^c_i = Σ_{k ∈ subtree(i)} I_k` the composite inertia,
//! `D_ij = D_ji = S_jᵀ I^c_i S_i` for every ancestor `j ⪯ i`, and `0` when neither joint
//! supports the other.
//!
//! In world coordinates the composite inertias add without any transform (Pinocchio's
//! `crba` with `Convention::WORLD`; `bench_native` times Pinocchio's `Convention::LOCAL`
//! `crba`, which like this one starts from `q`: both include the placement recursion). Each
//! inertia is kept in compact form — mass `m`, first moment `h = m c` and the 6 entries of the
//! symmetric rotational inertia `I_o` about the world origin — so that the body's world inertia
//! costs one symmetric `R I_c Rᵀ` (18 products instead of 45 when `I_c` is diagonal in the
//! joint frame), a composite sum 10 additions, and `F_i = I^c_i S_i` two cross products and a
//! symmetric 3×3 product: `f = m v − h × ω`, `n = I_o ω + h × v` for `S_i = (v, ω)`.
//!
//! Passes, each a loop over the joints:
//! 1. `(sin q_i, cos q_i)` of every joint, one branch-free (vectorisable) loop
//!    ([`crate::so3`]'s `sin_cos_slice_f`: in the portable build bit-identical to the scalar
//!    `sin_cos`, in the AVX2/FMA build with fused Horner steps, within 2 ulps of `f64::sin_cos`);
//! 2. the world placements `oMi = oMparent · liMi` (the serial chain; the parent's placement
//!    stays in registers when it is the previous joint; a joint placement with a rotation is
//!    first turned by the joint, off the chain, then composed, as Pinocchio's
//!    `oMi = oMparent · liMi`), then each joint's world subspace column `S_i` (stored by
//!    component) and body inertia `I_i`;
//! 3. backwards, `I^c_i` (the child `i + 1`'s composite carried in registers when `i` is its
//!    parent), `F_i`, and column `i` of the upper triangle: `D_ji = S_jᵀ F_i` for the
//!    ancestors `j` of `i`, which come in runs of consecutive joints (`j`, `j + 1`, … each the
//!    previous one's child): one contiguous multiply-add loop per run, zeros between runs.
//!
//! Each entry is written to both triangles as it is computed (`D_ij = D_ji`), so the **full
//! symmetric** matrix is returned (Pinocchio's `crba` fills the upper triangle only). Only "parents before children" is
//! assumed of the joint order.
//!
//! On x86-64 CPUs with AVX2 and FMA (checked at run time, `is_x86_feature_detected!`) the same
//! code runs compiled for those features, with the products-and-sums of passes 2 and 3 fused
//! (`a b + c` in one rounding, [`mac`]): a few ulps from the portable build's result (tested
//! to 1e-14 relative), which is what every other CPU runs, bit for bit the arithmetic of the
//! code before the AVX2/FMA build existed.

use crate::data::{Data, DimensionError, check_dims};
use crate::fused::{compose, mac};
use crate::joint::{joint_local_placement_sc, joint_world_placement_sc, world_subspace};
use crate::model::Model;
use crate::placement::Placement;
use crate::so3::sin_cos_slice_f;
use crate::spatial::CompactInertia;
use nalgebra::{DMatrix, Matrix3};

/// Mass matrix `D(q)` (kg, kg·m, kg·m²; full symmetric, positive definite for a model whose
/// every joint moves some mass) into `data.mass_matrix`. Also fills `data.world_from_joint`.
/// The zero entries are the joint pairs in different branches.
pub fn crba<'a>(
    model: &Model,
    data: &'a mut Data,
    q: &[f64],
) -> Result<&'a DMatrix<f64>, DimensionError> {
    check_dims(model, data, &[("q", q.len())])?;
    #[cfg(target_arch = "x86_64")]
    if std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma") {
        // SAFETY: `crba_avx2_fma` only requires the CPU to support AVX2 and FMA, checked
        // just above.
        unsafe { crba_avx2_fma(model, data, q) };
        return Ok(&data.mass_matrix);
    }
    crba_body::<false>(model, data, q);
    Ok(&data.mass_matrix)
}

/// [`crba_body`] compiled for AVX2 and FMA (runtime dispatch in [`crba`]).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn crba_avx2_fma(model: &Model, data: &mut Data, q: &[f64]) {
    crba_body::<true>(model, data, q);
}

/// The algorithm (module docs), dimensions already checked. `FMA`: fused multiply-adds
/// ([`mac`]) in the placements, inertias, `F_i` and the columns (only in the AVX2/FMA build,
/// where they are single instructions); otherwise the portable arithmetic.
#[inline(always)]
fn crba_body<const FMA: bool>(model: &Model, data: &mut Data, q: &[f64]) {
    let n = model.joints.len();
    // Separate passes (module docs): the placement recursion is a serial chain of 3×3
    // products; the sines and cosines, the inertias and subspace columns are independent per
    // joint, so they pipeline in their own loops; the backward pass accumulates the composites.
    let sc = &mut data.sin_cos[..n];
    // Every joint's (sin q, cos q) (unused for prismatic joints), off the placement chain.
    sin_cos_slice_f::<FMA>(&q[..n], sc);
    // `segment[i]`: the first joint k of the run k, k+1, …, i in which each joint is the
    // previous one's child (the whole prefix 0..=i in a serial chain).
    let segment = &mut data.crba_segment[..n];
    // The parent's placement is the previous joint's in a chain: kept in registers (`prev`),
    // not reloaded from the just-written `world_from_joint` (a store-to-load round trip on
    // the serial chain).
    let world = &mut data.world_from_joint[..n];
    let mut prev = Placement::identity();
    for (i, j) in model.joints.iter().enumerate() {
        let (s, c) = sc[i];
        let x = match j.parent {
            Some(p) => {
                // By value: a reference to `prev` would keep it in memory (a store and a reload
                // on the chain).
                let parent = &if p + 1 == i { prev } else { world[p] };
                if j.placement.rotation != Matrix3::identity() {
                    // A rotated joint placement: the local placement (off the chain), then
                    // one 3×3 product on the chain (Pinocchio's oMi = oMparent · liMi).
                    compose::<FMA>(parent, &joint_local_placement_sc::<FMA>(j, q[i], s, c))
                } else {
                    joint_world_placement_sc::<FMA>(j, parent, q[i], s, c)
                }
            }
            None => joint_local_placement_sc::<FMA>(j, q[i], s, c),
        };
        world[i] = x;
        prev = x;
        segment[i] = match j.parent {
            Some(p) if p + 1 == i => segment[p],
            _ => i,
        };
    }
    let composite = &mut data.crba_composite_in_world[..n];
    // The subspace columns S_j (world), one slice per component (v_x, v_y, v_z, ω_x, ω_y,
    // ω_z), so that a column of D is a contiguous multiply-add over joints.
    let (s0, rest) = data.crba_subspace[..6 * n].split_at_mut(n);
    let (s1, rest) = rest.split_at_mut(n);
    let (s2, rest) = rest.split_at_mut(n);
    let (s3, rest) = rest.split_at_mut(n);
    let (s4, s5) = rest.split_at_mut(n);
    for (i, j) in model.joints.iter().enumerate() {
        let x = &data.world_from_joint[i];
        let sub = world_subspace(j, x);
        s0[i] = sub.linear.x;
        s1[i] = sub.linear.y;
        s2[i] = sub.linear.z;
        s3[i] = sub.angular.x;
        s4[i] = sub.angular.y;
        s5[i] = sub.angular.z;
        composite[i] = CompactInertia::placed::<FMA>(&model.bodies[i], x);
    }
    let (s0, s1, s2, s3, s4, s5) = (&*s0, &*s1, &*s2, &*s3, &*s4, &*s5);
    let m = data.mass_matrix.as_mut_slice();
    let mut carry = CompactInertia::default();
    let mut carry_to = usize::MAX;
    for i in (0..n).rev() {
        // The composite: the body plus the children's composites, the child i + 1's (if i is
        // its parent) carried in registers (`carry`), the others added in memory.
        let mut y = composite[i];
        if carry_to == i {
            y.add(&carry);
        }
        let (v, w) = ([s0[i], s1[i], s2[i]], [s3[i], s4[i], s5[i]]);
        let h = &y.h;
        let io = &y.i;
        // F = I^c S: f = m v − h × ω, n = I_o ω + h × v.
        // (Written with `mac`, in the portable build the same operations in the same order as
        // `m v₀ − (h₁ ω₂ − h₂ ω₁)`, `I₀₀ ω₀ + I₀₁ ω₁ + I₀₂ ω₂ + (h₁ v₂ − h₂ v₁)`, ….)
        let ma = mac::<FMA>;
        // a b − c d
        let cross = |a: f64, b: f64, c: f64, d: f64| ma(a, b, -(c * d));
        let f0 = ma(y.mass, v[0], -cross(h[1], w[2], h[2], w[1]));
        let f1 = ma(y.mass, v[1], -cross(h[2], w[0], h[0], w[2]));
        let f2 = ma(y.mass, v[2], -cross(h[0], w[1], h[1], w[0]));
        let sym = |a: f64, b: f64, c: f64| ma(c, w[2], ma(b, w[1], a * w[0]));
        let t0 = sym(io[0], io[3], io[4]) + cross(h[1], v[2], h[2], v[1]);
        let t1 = sym(io[3], io[1], io[5]) + cross(h[2], v[0], h[0], v[2]);
        let t2 = sym(io[4], io[5], io[2]) + cross(h[0], v[1], h[1], v[0]);
        // Column i (column-major: entries i·n + j), rows j ≤ i. Only the joints supporting i
        // (i and its ancestors) have a non-zero entry: walked up run by run (`segment`), each
        // run a contiguous block of rows; the rows between two runs (other branches) are
        // zeroed — none in a serial chain. (Only "parents before children" is assumed of the
        // joint order.)
        // Each entry is also written to its mirror D_ij (row i, column j: m[j·n + i]).
        let col0 = i * n;
        let mut top = i;
        loop {
            let k = segment[top];
            let len = top + 1 - k;
            let (a0, a1, a2) = (&s0[k..=top], &s1[k..=top], &s2[k..=top]);
            let (a3, a4, a5) = (&s3[k..=top], &s4[k..=top], &s5[k..=top]);
            let (a0, a1, a2) = (&a0[..len], &a1[..len], &a2[..len]);
            let (a3, a4, a5) = (&a3[..len], &a4[..len], &a5[..len]);
            // D_ji = S_jᵀ F_i = (v_j · f) + (ω_j · n).
            let entry = |r: usize| {
                ma(a2[r], f2, ma(a1[r], f1, a0[r] * f0)) + ma(a5[r], t2, ma(a4[r], t1, a3[r] * t0))
            };
            if len >= 4 {
                // Blocks of 4 rows (one vector each with AVX2), the last block ending at the
                // run's end (overlapping the previous one: rows computed twice, same value).
                let mut r = 0;
                loop {
                    let r0 = r.min(len - 4);
                    let block: [f64; 4] = std::array::from_fn(|l| entry(r0 + l));
                    m[col0 + k + r0..col0 + k + r0 + 4].copy_from_slice(&block);
                    for (l, &x) in block.iter().enumerate() {
                        m[(k + r0 + l) * n + i] = x;
                    }
                    if r0 == len - 4 {
                        break;
                    }
                    r += 4;
                }
            } else {
                for r in 0..len {
                    let x = entry(r);
                    m[col0 + k + r] = x;
                    m[(k + r) * n + i] = x;
                }
            }
            match model.joints[k].parent {
                Some(p) => {
                    for r in p + 1..k {
                        m[col0 + r] = 0.0;
                        m[r * n + i] = 0.0;
                    }
                    top = p;
                }
                None => {
                    for r in 0..k {
                        m[col0 + r] = 0.0;
                        m[r * n + i] = 0.0;
                    }
                    break;
                }
            }
        }
        match model.joints[i].parent {
            Some(p) if p + 1 == i => {
                carry = y;
                carry_to = p;
            }
            Some(p) => composite[p].add(&y),
            None => {}
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The result does not depend on what `data.mass_matrix` held: every entry is written,
    /// the zeros between branches (the Panda's two fingers) included.
    #[test]
    fn every_entry_is_written() {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/urdf/panda.urdf");
        let m = Model::from_urdf_file(path, &Default::default()).expect("panda");
        let q: Vec<f64> = (0..m.nv()).map(|i| 0.3 * i as f64 - 1.1).collect();
        let fresh = crba(&m, &mut Data::new(&m), &q).unwrap().clone();
        let mut d = Data::new(&m);
        d.mass_matrix.fill(f64::NAN);
        let reused = crba(&m, &mut d, &q).unwrap();
        assert_eq!(&fresh, reused);
        // The fingers (joints 7 and 8) are in different branches.
        assert_eq!(fresh[(7, 8)], 0.0);
        assert_eq!(fresh[(8, 7)], 0.0);
        assert!(fresh[(6, 8)] != 0.0);
    }

    /// The AVX2/FMA build (fused multiply-adds, so not the same bits) and the portable one
    /// agree to 1e-14 relative (entry-wise, against the largest entry of `D`: a sum of O(n²)
    /// products of O(1) terms, each rounded once either way), on the UR5 and the Panda (9 DoF
    /// and with the fingers locked); `crba` dispatches to the AVX2/FMA build where the CPU has
    /// both features, to the portable one elsewhere.
    #[test]
    fn simd_and_portable_builds_agree() {
        use crate::fused::testing::{Build, builds_agree};
        builds_agree("crba", 1e-14, |m, d, s, b| {
            match b {
                Build::Portable => crba_body::<false>(m, d, &s.q),
                // SAFETY: `builds_agree` runs the AVX2/FMA build only where the CPU has
                // AVX2 and FMA.
                #[cfg(target_arch = "x86_64")]
                Build::Fused => unsafe { crba_avx2_fma(m, d, &s.q) },
                _ => {
                    crba(m, d, &s.q).unwrap();
                }
            }
            d.mass_matrix.as_slice().to_vec()
        });
    }
}
