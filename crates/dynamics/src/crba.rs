//! The joint-space mass matrix `D(q)` (Choi–Lee eq. 1) by the Composite Rigid Body Algorithm
//! (Featherstone, *Rigid Body Dynamics Algorithms*, Table 6.2), in world coordinates:
//!
//! with `S_i` joint `i`'s motion subspace and `I_i` body `i`'s inertia, both in world
//! coordinates at the world origin, and `I^c_i = Σ_{k ∈ subtree(i)} I_k` the composite inertia,
//! `D_ij = D_ji = S_jᵀ I^c_i S_i` for every ancestor `j ⪯ i`, and `0` when neither joint
//! supports the other.
//!
//! Unlike Pinocchio's `crba` (upper triangle only), the **full symmetric** matrix is filled.

use crate::data::{Data, DimensionError, check_dims};
use crate::joint::{joint_local_placement, joint_world_placement, world_subspace};
use crate::model::Model;
use crate::spatial::SpatialInertia;
use nalgebra::DMatrix;

/// Mass matrix `D(q)` (kg, kg·m, kg·m²; full symmetric, positive definite for a model whose
/// every joint moves some mass) into `data.mass_matrix`. Also fills `data.world_from_joint`.
/// The zero entries (joint pairs in different branches) come from `model.subtree_end`.
pub fn crba<'a>(
    model: &Model,
    data: &'a mut Data,
    q: &[f64],
) -> Result<&'a DMatrix<f64>, DimensionError> {
    check_dims(model, data, &[("q", q.len())])?;
    let n = model.joints.len();
    // Two passes: the placement recursion is a serial chain of 3×3 products; the inertias
    // and subspace columns are independent per joint, so they pipeline in their own loop.
    for (i, j) in model.joints.iter().enumerate() {
        data.world_from_joint[i] = match j.parent {
            Some(p) => joint_world_placement(j, &data.world_from_joint[p], q[i]),
            None => joint_local_placement(j, q[i]),
        };
    }
    for (i, j) in model.joints.iter().enumerate() {
        let x = &data.world_from_joint[i];
        data.subspace_in_world[i] = world_subspace(j, x);
        data.composite_in_world[i] = SpatialInertia::from_inertia_placed(&model.bodies[i], x);
    }
    let m = data.mass_matrix.as_mut_slice();
    for i in (0..n).rev() {
        // Joints after i's subtree (i..subtree_end[i] in depth-first order) neither support
        // nor are supported by i: those entries are zero (none in a serial chain). Every other
        // entry is written below.
        for jdx in model.subtree_end[i].clamp(i + 1, n)..n {
            m[i * n + jdx] = 0.0;
            m[jdx * n + i] = 0.0;
        }
        let yc = data.composite_in_world[i];
        let f = yc.apply(&data.subspace_in_world[i]);
        let mut k = Some(i);
        while let Some(jdx) = k {
            let d = data.subspace_in_world[jdx].dot(&f);
            m[i * n + jdx] = d;
            m[jdx * n + i] = d;
            k = model.joints[jdx].parent;
        }
        if let Some(p) = model.joints[i].parent {
            data.composite_in_world[p] += yc;
        }
    }
    Ok(&data.mass_matrix)
}
