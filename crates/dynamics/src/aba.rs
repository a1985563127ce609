//! Forward dynamics `q̈ = D(q)⁻¹ (τ − H(q, q̇) − G(q))` in O(n) by the Articulated-Body
//! Algorithm (Featherstone, *Rigid Body Dynamics Algorithms*, Table 7.1), in joint-local frames:
//!
//! 1. forward: `v_i = X_i⁻¹ v_λ + S_i q̇_i`, `c_i = v_i × S_i q̇_i`, `I^A_i = I_i`,
//!    `p^A_i = v_i ×* I_i v_i`;
//! 2. backward: `U_i = I^A_i S_i`, `d_i = S_iᵀ U_i`, `u_i = τ_i − S_iᵀ p^A_i`,
//!    `I^a = I^A_i − U_i U_iᵀ / d_i`, `p^a = p^A_i + I^a c_i + U_i u_i / d_i`,
//!    `I^A_λ += X_i* I^a X_i⁻¹`, `p^A_λ += X_i* p^a`;
//! 3. forward: `a' = X_i⁻¹ a_λ + c_i` (base `a = −g`), `q̈_i = (u_i − U_iᵀ a') / d_i`,
//!    `a_i = a' + S_i q̈_i`.

use crate::data::{Data, DimensionError, check_dims};
use crate::joint::{
    articulated_times_subspace, joint_local_placement, joint_motion, joint_project,
};
use crate::model::Model;
use crate::motion::Motion;
use crate::spatial::ArticulatedInertia;
use nalgebra::{DVector, Vector3};

/// Forward dynamics q̈ (rad/s², m/s²) into `data.qdd`, from `q`, `qd`, the joint torques `tau`
/// (N·m, N) and the world gravity vector (m/s²). No external wrenches (fold `Jᵀ F` into `tau`
/// by subtracting it). Requires every articulated inertia `d_i` to be positive (each joint moves
/// some mass); otherwise the result is not finite.
pub fn aba<'a>(
    model: &Model,
    data: &'a mut Data,
    q: &[f64],
    qd: &[f64],
    tau: &[f64],
    gravity: &Vector3<f64>,
) -> Result<&'a DVector<f64>, DimensionError> {
    check_dims(
        model,
        data,
        &[("q", q.len()), ("qd", qd.len()), ("tau", tau.len())],
    )?;
    let n = model.joints.len();
    for i in 0..n {
        let j = &model.joints[i];
        let li = joint_local_placement(j, q[i]);
        let vj = joint_motion(j, qd[i]);
        let v = match j.parent {
            Some(p) => li.act_inv_motion(&data.velocity_in_joint[p]) + vj,
            None => vj,
        };
        data.bias_acceleration_in_joint[i] = v.cross(&vj);
        let body = &model.bodies[i];
        data.bias_force_in_joint[i] = v.cross_force(&body.apply(&v));
        data.articulated_in_joint[i] = ArticulatedInertia::from_inertia(body);
        data.velocity_in_joint[i] = v;
        data.parent_from_joint[i] = li;
    }
    for i in (0..n).rev() {
        let j = &model.joints[i];
        let u = articulated_times_subspace(j, &data.articulated_in_joint[i]);
        let inv_d = 1.0 / joint_project(j, &u);
        let ui = tau[i] - joint_project(j, &data.bias_force_in_joint[i]);
        data.aba_u_in_joint[i] = u;
        data.aba_inv_d[i] = inv_d;
        data.aba_tau[i] = ui;
        if let Some(p) = j.parent {
            let mut ia = data.articulated_in_joint[i];
            ia.sub_rank_one(&u, inv_d);
            let pa = data.bias_force_in_joint[i]
                + ia.apply(&data.bias_acceleration_in_joint[i])
                + u * (ui * inv_d);
            let li = &data.parent_from_joint[i];
            let t = ia.transformed(li);
            data.articulated_in_joint[p] += t;
            let fp = li.act_force(&pa);
            data.bias_force_in_joint[p] += fp;
        }
    }
    let a0 = Motion::new(-gravity, Vector3::zeros());
    for i in 0..n {
        let j = &model.joints[i];
        let li = &data.parent_from_joint[i];
        let a = match j.parent {
            Some(p) => li.act_inv_motion(&data.acceleration_in_joint[p]),
            None => li.act_inv_motion(&a0),
        } + data.bias_acceleration_in_joint[i];
        let qddi = (data.aba_tau[i] - a.dot(&data.aba_u_in_joint[i])) * data.aba_inv_d[i];
        data.qdd[i] = qddi;
        data.acceleration_in_joint[i] = a + joint_motion(j, qddi);
    }
    Ok(&data.qdd)
}
