//! The joint-space mass matrix `D(q)` (Choi–Lee eq. 1) by the Composite Rigid Body Algorithm
//! (Featherstone, *Rigid Body Dynamics Algorithms*, Table 6.2), in world coordinates:
//!
//! with `S_i` joint `i`'s motion subspace and `I_i` body `i`'s inertia, both in world
//! coordinates at the world origin, and `I^c_i = Σ_{k ∈ subtree(i)} I_k` the composite inertia,
//! `D_ij = D_ji = S_jᵀ I^c_i S_i` for every ancestor `j ⪯ i`, and `0` when neither joint
//! supports the other.
//!
//! In world coordinates the composite inertias add without any transform (Pinocchio's
//! `crba` with `Convention::WORLD`). Each inertia is kept in compact form — mass `m`, first
//! moment `h = m c` and the 6 entries of the symmetric rotational inertia `I_o` about the world
//! origin — so that the body's world inertia costs one symmetric `R I_c Rᵀ`, a composite sum 10
//! additions, and `F_i = I^c_i S_i` two cross products and a symmetric 3×3 product:
//! `f = m v − h × ω`, `n = I_o ω + h × v` for `S_i = (v, ω)`. The upper triangle is computed
//! (one column per joint: `D_ji` for `j ⪯ i`, contiguous in the column-major matrix), then
//! mirrored, so the **full symmetric** matrix is returned (Pinocchio's `crba` fills the upper
//! triangle only).

use crate::data::{Data, DimensionError, check_dims};
use crate::joint::{
    joint_local_placement_sc, joint_sin_cos, joint_world_placement_sc, world_subspace,
};
use crate::model::Model;
use crate::spatial::CompactInertia;
use nalgebra::DMatrix;

/// Mass matrix `D(q)` (kg, kg·m, kg·m²; full symmetric, positive definite for a model whose
/// every joint moves some mass) into `data.mass_matrix`. Also fills `data.world_from_joint`.
/// The zero entries are the joint pairs in different branches.
pub fn crba<'a>(
    model: &Model,
    data: &'a mut Data,
    q: &[f64],
) -> Result<&'a DMatrix<f64>, DimensionError> {
    check_dims(model, data, &[("q", q.len())])?;
    crba_body(model, data, q);
    Ok(&data.mass_matrix)
}

/// The algorithm (module docs), dimensions already checked.
#[inline(always)]
fn crba_body(model: &Model, data: &mut Data, q: &[f64]) {
    let n = model.joints.len();
    // Three passes: the placement recursion is a serial chain of 3×3 products; the inertias
    // and subspace columns are independent per joint, so they pipeline in their own loop; the
    // backward pass accumulates the composites.
    let sc = &mut data.sin_cos[..n];
    for (i, j) in model.joints.iter().enumerate() {
        sc[i] = joint_sin_cos(j, q[i]);
    }
    for (i, j) in model.joints.iter().enumerate() {
        let (s, c) = sc[i];
        data.world_from_joint[i] = match j.parent {
            Some(p) => joint_world_placement_sc(j, &data.world_from_joint[p], q[i], s, c),
            None => joint_local_placement_sc(j, q[i], s, c),
        };
    }
    let composite = &mut data.crba_composite_in_world[..n];
    let subspace = &mut data.subspace_in_world[..n];
    for (i, j) in model.joints.iter().enumerate() {
        let x = &data.world_from_joint[i];
        subspace[i] = world_subspace(j, x);
        composite[i] = CompactInertia::placed(&model.bodies[i], x);
    }
    let m = data.mass_matrix.as_mut_slice();
    for i in (0..n).rev() {
        let y = composite[i];
        let s = &subspace[i];
        let (v, w) = (&s.linear, &s.angular);
        let h = &y.h;
        let io = &y.i;
        // F = I^c S: f = m v − h × ω, n = I_o ω + h × v.
        let f = [
            y.mass * v.x - (h[1] * w.z - h[2] * w.y),
            y.mass * v.y - (h[2] * w.x - h[0] * w.z),
            y.mass * v.z - (h[0] * w.y - h[1] * w.x),
        ];
        let t = [
            io[0] * w.x + io[3] * w.y + io[4] * w.z + (h[1] * v.z - h[2] * v.y),
            io[3] * w.x + io[1] * w.y + io[5] * w.z + (h[2] * v.x - h[0] * v.z),
            io[4] * w.x + io[5] * w.y + io[2] * w.z + (h[0] * v.y - h[1] * v.x),
        ];
        // Column i (column-major: entries i·n + j), upper triangle: rows j ≤ i. Only the
        // joints supporting i (i and its ancestors, [`Model::joint_support`]) have a non-zero
        // entry; the others (other branches) are zeroed first — none in a serial chain. (Only
        // "parents before children" is assumed of the joint order.)
        let column = &mut m[i * n..i * n + i + 1];
        column[..i].fill(0.0);
        for jdx in model.joint_support(i) {
            let sj = &subspace[jdx];
            column[jdx] = sj.linear.x * f[0]
                + sj.linear.y * f[1]
                + sj.linear.z * f[2]
                + (sj.angular.x * t[0] + sj.angular.y * t[1] + sj.angular.z * t[2]);
        }
        if let Some(p) = model.joints[i].parent {
            composite[p].add(&y);
        }
    }
    // Lower triangle = upper triangle.
    for i in 0..n {
        for k in 0..i {
            m[k * n + i] = m[i * n + k];
        }
    }
}
