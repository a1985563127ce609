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
use crate::joint::{joint_local_placement, joint_world_placement, world_subspace};
use crate::model::Model;
use crate::motion::{Force, Motion};
use crate::so3::skew;
use crate::spatial::SpatialInertia;
use nalgebra::{DMatrix, Matrix6};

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
    let n = model.joints.len();
    // Placements (a serial chain of 3×3 products) first; the per-body work is independent
    // and pipelines in the following loops.
    for (i, j) in model.joints.iter().enumerate() {
        data.world_from_joint[i] = match j.parent {
            Some(p) => joint_world_placement(j, &data.world_from_joint[p], q[i]),
            None => joint_local_placement(j, q[i]),
        };
    }
    for (i, j) in model.joints.iter().enumerate() {
        let s = world_subspace(j, &data.world_from_joint[i]);
        let vp = match j.parent {
            Some(p) => data.velocity_in_world[p],
            None => Motion::zero(),
        };
        data.velocity_in_world[i] = vp + s * qd[i];
        data.subspace_in_world[i] = s;
    }
    for i in 0..n {
        let v = data.velocity_in_world[i];
        data.subspace_dot_in_world[i] = v.cross(&data.subspace_in_world[i]);
        let y = SpatialInertia::from_inertia_placed(&model.bodies[i], &data.world_from_joint[i]);
        data.coriolis_b_in_world[i] = body_b(&y, &v);
        data.composite_in_world[i] = y;
    }
    let c = data.coriolis.as_mut_slice();
    c.fill(0.0);
    for i in (0..n).rev() {
        let yc = data.composite_in_world[i];
        let bc = data.coriolis_b_in_world[i];
        let s = data.subspace_in_world[i];
        let sd = data.subspace_dot_in_world[i];
        let fi = yc.apply(&sd) + Force::from_vector(&(bc * s.to_vector()));
        let g1 = yc.apply(&s);
        let g2 = Force::from_vector(&(bc.tr_mul(&s.to_vector())));
        // Column i: C_ji for ancestors j ⪯ i.
        c[i * n + i] = s.dot(&fi);
        for jdx in model.joint_support(i).skip(1) {
            c[i * n + jdx] = data.subspace_in_world[jdx].dot(&fi);
            c[jdx * n + i] =
                data.subspace_dot_in_world[jdx].dot(&g1) + data.subspace_in_world[jdx].dot(&g2);
        }
        if let Some(p) = model.joints[i].parent {
            data.composite_in_world[p] += yc;
            data.coriolis_b_in_world[p] += bc;
        }
    }
    Ok(&data.coriolis)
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
