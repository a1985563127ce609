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
//! 2. the world placements `oMi = oMparent · placement · J(q)` (the serial chain, by columns,
//!    [`Lanes`]: the product by the placement rotation, then the joint's rotation mixing two
//!    columns; the parent's placement stays in registers when it is the previous joint);
//! 3. each joint's world subspace column `S_i` (stored by component), body inertia `I_i` and
//!    world placement (`data.world_from_joint`);
//! 4. backwards, `I^c_i` (the child `i + 1`'s composite carried in registers when `i` is its
//!    parent), `F_i`, and column `i` of the upper triangle: `D_ji = S_jᵀ F_i` for the
//!    ancestors `j` of `i`, which come in runs of consecutive joints (`j`, `j + 1`, … each the
//!    previous one's child): one contiguous multiply-add loop per run, zeros between runs.
//!
//! Each entry is written to both triangles as it is computed (`D_ij = D_ji`), so the **full
//! symmetric** matrix is returned (Pinocchio's `crba` fills the upper triangle only). Only
//! "parents before children" is assumed of the joint order.
//!
//! On x86-64 CPUs with AVX2 and FMA (checked at run time, `is_x86_feature_detected!`) the same
//! code runs compiled for those features, with the products-and-sums of passes 2 to 4 fused
//! (`a b + c` in one rounding, [`mac`]): a few ulps from the portable build's result (tested
//! to 1e-14 relative), which is what every other CPU runs.

use crate::data::{Data, DimensionError, check_dims};
use crate::fused::mac;
use crate::inertia::Inertia;
use crate::joint::{Axis, Joint, JointType, joint_local_placement_sc};
use crate::model::Model;
use crate::placement::Placement;
use crate::so3::sin_cos_slice_f;
use crate::spatial::CompactInertia;
use nalgebra::{DMatrix, Matrix3, Vector3};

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
    // Every joint's (sin q, cos q) (unused for prismatic joints), off the placement chain. In
    // the AVX2/FMA build the loop runs four joints per instruction and the remainder one at a
    // time: a remainder of 3 is one more block of four instead (zero-padded, the same bits).
    let whole = if FMA && n % 4 == 3 { n - 3 } else { n };
    sin_cos_slice_f::<FMA>(&q[..whole], &mut sc[..whole]);
    if whole < n {
        let x = [q[whole], q[whole + 1], q[whole + 2], 0.0];
        let mut y = [(0.0, 1.0); 4];
        sin_cos_slice_f::<FMA>(&x, &mut y);
        sc[whole..whole + 3].copy_from_slice(&y[..3]);
    }
    // `segment[i]`: the first joint k of the run k, k+1, …, i in which each joint is the
    // previous one's child (the whole prefix 0..=i in a serial chain).
    let segment = &mut data.crba_segment[..n];
    // The parent's placement is the previous joint's in a chain: kept in registers (`prev`),
    // not reloaded from the just-written `frames` (a store-to-load round trip on the serial
    // chain). The placements by columns (`frames`, [`Frame4`]) are stored whole, four lanes
    // each, which is what makes the AVX2/FMA build compute them a column per instruction.
    let frames = &mut data.crba_frames[..n];
    let mut prev = Frame4::IDENTITY;
    for (i, j) in model.joints.iter().enumerate() {
        let (s, c) = sc[i];
        // By value: a reference to `prev` would keep it in memory (a store and a reload on
        // the chain).
        let parent = match j.parent {
            Some(p) if p + 1 == i => prev,
            Some(p) => Frame4::load(&frames[p]),
            None => Frame4::IDENTITY,
        };
        let x = chain_step::<FMA>(j, &parent, q[i], s, c);
        frames[i] = x.store();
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
    let world = &mut data.world_from_joint[..n];
    for (i, j) in model.joints.iter().enumerate() {
        let x = Frame4::load(&frames[i]);
        world[i] = x.to_placement();
        let (v, w) = subspace_in_world::<FMA>(j, &x);
        s0[i] = v[0];
        s1[i] = v[1];
        s2[i] = v[2];
        s3[i] = w[0];
        s4[i] = w[1];
        s5[i] = w[2];
        composite[i] = body_in_world::<FMA>(&model.bodies[i], &x);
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

/// A 3-vector in the first three of four lanes (the fourth `0`): one 256-bit register in the
/// AVX2/FMA build, so that a column operation `a x + b` is one instruction.
type Lanes = [f64; 4];

/// `a x + b`, lane by lane (fused in the AVX2/FMA build, [`mac`]).
#[inline(always)]
fn lanes_mac<const F: bool>(a: &Lanes, x: f64, b: &Lanes) -> Lanes {
    std::array::from_fn(|k| mac::<F>(a[k], x, b[k]))
}

/// `a x`, lane by lane.
#[inline(always)]
fn lanes_mul(a: &Lanes, x: f64) -> Lanes {
    std::array::from_fn(|k| a[k] * x)
}

/// `M x = m₀ x₀ + m₁ x₁ + m₂ x₂` for a 3×3 matrix given by its columns `m`.
#[inline(always)]
fn columns_times<const F: bool>(m: &[Lanes; 3], x: [f64; 3]) -> Lanes {
    lanes_mac::<F>(
        &m[2],
        x[2],
        &lanes_mac::<F>(&m[1], x[1], &lanes_mul(&m[0], x[0])),
    )
}

/// `M x + b`.
#[inline(always)]
fn columns_times_add<const F: bool>(m: &[Lanes; 3], x: [f64; 3], b: &Lanes) -> Lanes {
    lanes_mac::<F>(
        &m[2],
        x[2],
        &lanes_mac::<F>(&m[1], x[1], &lanes_mac::<F>(&m[0], x[0], b)),
    )
}

/// A placement *world ← joint* by columns: the three columns of `R` and the translation `p`,
/// each in [`Lanes`] (the placement chain's working form).
#[derive(Clone, Copy)]
struct Frame4 {
    r: [Lanes; 3],
    p: Lanes,
}

impl Frame4 {
    const IDENTITY: Frame4 = Frame4 {
        r: [
            [1.0, 0.0, 0.0, 0.0],
            [0.0, 1.0, 0.0, 0.0],
            [0.0, 0.0, 1.0, 0.0],
        ],
        p: [0.0; 4],
    };

    #[inline(always)]
    fn load(x: &[Lanes; 4]) -> Self {
        Frame4 {
            r: [x[0], x[1], x[2]],
            p: x[3],
        }
    }

    #[inline(always)]
    fn store(self) -> [Lanes; 4] {
        [self.r[0], self.r[1], self.r[2], self.p]
    }

    #[inline(always)]
    fn to_placement(self) -> Placement {
        let [a, b, c] = self.r;
        Placement {
            rotation: Matrix3::new(a[0], b[0], c[0], a[1], b[1], c[1], a[2], b[2], c[2]),
            translation: Vector3::new(self.p[0], self.p[1], self.p[2]),
        }
    }
}

/// One step of the placement chain, `oMi = oMparent · placement · J(q)` (`(s, c)` the
/// joint's sine and cosine), by columns ([`Lanes`]: in the AVX2/FMA build one instruction per
/// column multiply-add). The product by the constant placement rotation comes first, its
/// entries read from the model (no work to prepare them), then the joint's rotation about a
/// coordinate axis mixes two columns; for a prismatic joint or another axis, the local
/// placement `liMi = placement · J(q)` first, then `R_i = R_parent R_l` (column `l` is
/// `Σ_m (R_parent)_m (R_l)_{ml}`) and `p_i = R_parent p_l + p_parent`.
#[inline(always)]
fn chain_step<const F: bool>(j: &Joint, parent: &Frame4, q: f64, s: f64, c: f64) -> Frame4 {
    if !matches!(j.joint_type, JointType::Prismatic) && !matches!(j.axis, Axis::Other(_)) {
        // A revolute joint about a coordinate axis: `B = R_parent R_placement` (column `l` is
        // `Σ_m (R_parent)_m (R_placement)_{ml}`, the placement's entries read from the model),
        // then `R_i = B Rot(e_k, q)` mixes two columns of `B`, `(a, b) ↦ (a c + b s, b c − a s)`
        // (about x columns 1 and 2, about y 2 and 0, about z 0 and 1); `p_i = R_parent p + p_parent`.
        let (pr, t) = (&j.placement.rotation, &j.placement.translation);
        let col = |l: usize| columns_times::<F>(&parent.r, [pr[(0, l)], pr[(1, l)], pr[(2, l)]]);
        let b = [col(0), col(1), col(2)];
        let p = columns_times_add::<F>(&parent.r, [t.x, t.y, t.z], &parent.p);
        let turn = |x: &Lanes, y: &Lanes| {
            (
                lanes_mac::<F>(x, c, &lanes_mul(y, s)),
                lanes_mac::<F>(y, c, &lanes_mul(x, -s)),
            )
        };
        let r = match j.axis {
            Axis::X => {
                let (n1, n2) = turn(&b[1], &b[2]);
                [b[0], n1, n2]
            }
            Axis::Y => {
                let (n2, n0) = turn(&b[2], &b[0]);
                [n0, b[1], n2]
            }
            _ => {
                let (n0, n1) = turn(&b[0], &b[1]);
                [n0, n1, b[2]]
            }
        };
        return Frame4 { r, p };
    }
    // Otherwise (prismatic, or another axis) the local placement first, then the product.
    let local = joint_local_placement_sc::<F>(j, q, s, c);
    let (rl, t) = (&local.rotation, &local.translation);
    let col = |l: usize| columns_times::<F>(&parent.r, [rl[(0, l)], rl[(1, l)], rl[(2, l)]]);
    Frame4 {
        r: [col(0), col(1), col(2)],
        p: columns_times_add::<F>(&parent.r, [t.x, t.y, t.z], &parent.p),
    }
}

/// Joint `j`'s motion subspace column `S = (v, ω)` in world coordinates at the world origin,
/// from its world placement `x = (R, p)`: revolute `(p × R a, R a)`, prismatic `(R a, 0)`
/// ([`crate::joint::world_subspace`]; `R a` a column of `R` for a coordinate axis).
#[inline(always)]
fn subspace_in_world<const F: bool>(j: &Joint, x: &Frame4) -> ([f64; 3], [f64; 3]) {
    let ra = match j.axis {
        Axis::X => x.r[0],
        Axis::Y => x.r[1],
        Axis::Z => x.r[2],
        Axis::Other(a) => columns_times::<F>(&x.r, [a.x, a.y, a.z]),
    };
    let ra = [ra[0], ra[1], ra[2]];
    match j.joint_type {
        JointType::Prismatic => (ra, [0.0; 3]),
        _ => {
            let p = &x.p;
            let v = [
                p[1] * ra[2] - p[2] * ra[1],
                p[2] * ra[0] - p[0] * ra[2],
                p[0] * ra[1] - p[1] * ra[0],
            ];
            (v, ra)
        }
    }
}

/// Body `b` (given in the frame of placement `x`, *world ← joint*) about the world origin, in
/// compact form: `c' = R c + p`, `I_o = R I_c Rᵀ + m (|c'|² 1 − c' c'ᵀ)` (parallel-axis
/// theorem), `h = m c'`. `R I_c Rᵀ` by columns: a body inertia diagonal in its joint frame
/// (principal axes along the joint frame's, as most URDF links are written) is
/// `d₂ 1 + (d₀ − d₂) r₀ r₀ᵀ + (d₁ − d₂) r₁ r₁ᵀ` (`Rᵀ R = 1`; `r_k` the columns of `R`):
/// column `l` is `d₂ e_l + w₀ r₀ₗ + w₁ r₁ₗ` with `w_k = (d_k − d₂) r_k`; otherwise
/// `A = R I_c` (column `l` is `Σ_m r_m (I_c)_{ml}`), then column `l` of `A Rᵀ` is
/// `Σ_m a_m R_{lm}`. Only the upper triangle is kept.
#[inline(always)]
fn body_in_world<const F: bool>(b: &Inertia, f: &Frame4) -> CompactInertia {
    let r = &f.r;
    let ic = &b.inertia;
    let com = [b.com.x, b.com.y, b.com.z];
    let c = columns_times_add::<F>(r, com, &f.p);
    let rot = if ic[(0, 1)] == 0.0 && ic[(0, 2)] == 0.0 && ic[(1, 2)] == 0.0 {
        let d2 = ic[(2, 2)];
        let w0 = lanes_mul(&r[0], ic[(0, 0)] - d2);
        let w1 = lanes_mul(&r[1], ic[(1, 1)] - d2);
        let col = |l: usize| lanes_mac::<F>(&w1, r[1][l], &lanes_mul(&w0, r[0][l]));
        let (m0, m1, m2) = (col(0), col(1), col(2));
        [m0[0] + d2, m1[1] + d2, m2[2] + d2, m1[0], m2[0], m2[1]]
    } else {
        let a = |l: usize| columns_times::<F>(r, [ic[(0, l)], ic[(1, l)], ic[(2, l)]]);
        let a = [a(0), a(1), a(2)];
        let col = |l: usize| columns_times::<F>(&a, [r[0][l], r[1][l], r[2][l]]);
        let (m0, m1, m2) = (col(0), col(1), col(2));
        [m0[0], m1[1], m2[2], m1[0], m2[0], m2[1]]
    };
    CompactInertia::about_world_origin::<F>(b.mass, [c[0], c[1], c[2]], rot)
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
