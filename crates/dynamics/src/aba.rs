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
use crate::fused::{
    act_force, act_inv_motion, articulated_apply, articulated_sub_rank_one,
    articulated_transformed, cross_force, dispatch, inertia_apply,
};
use crate::joint::{
    add_joint_motion, articulated_times_subspace, cross_joint_motion, joint_local_placement_sc,
    joint_motion, joint_project,
};
use crate::model::Model;
use crate::motion::Motion;
use crate::so3::sin_cos_slice_f;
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
    aba_dispatched(model, data, q, qd, tau, gravity);
    Ok(&data.qdd)
}

dispatch! {
    /// The algorithm into `data.qdd` (dimensions checked).
    fn aba_dispatched / aba_avx2_fma(
        model: &Model,
        data: &mut Data,
        q: &[f64],
        qd: &[f64],
        tau: &[f64],
        gravity: &Vector3<f64>,
    ) = aba_body
}

/// The three passes (module docs); `F`: the AVX2/FMA build's arithmetic ([`crate::fused`]).
/// The sines and cosines of all joints come first, in one vectorisable pass off the
/// recursion; the parent's velocity (pass 1) and acceleration (pass 3) stay in registers when
/// the parent is the previous joint (a serial chain).
#[inline(always)]
fn aba_body<const F: bool>(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    qd: &[f64],
    tau: &[f64],
    gravity: &Vector3<f64>,
) {
    let n = model.joints.len();
    sin_cos_slice_f::<F>(&q[..n], &mut data.sin_cos[..n]);
    let mut prev = Motion::zero();
    for i in 0..n {
        let j = &model.joints[i];
        let (s, c) = data.sin_cos[i];
        let li = joint_local_placement_sc::<F>(j, q[i], s, c);
        let v = match j.parent {
            Some(p) => {
                let vp = if p + 1 == i {
                    prev
                } else {
                    data.velocity_in_joint[p]
                };
                add_joint_motion::<F>(&act_inv_motion::<F>(&li, &vp), j, qd[i])
            }
            None => joint_motion(j, qd[i]),
        };
        data.bias_acceleration_in_joint[i] = cross_joint_motion::<F>(&v, j, qd[i]);
        let body = &model.bodies[i];
        data.bias_force_in_joint[i] = cross_force::<F>(&v, &inertia_apply::<F>(body, &v));
        data.articulated_in_joint[i] = ArticulatedInertia::from_inertia(body);
        data.velocity_in_joint[i] = v;
        prev = v;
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
            articulated_sub_rank_one::<F>(&mut ia, &u, inv_d);
            let pa = data.bias_force_in_joint[i]
                + articulated_apply::<F>(&ia, &data.bias_acceleration_in_joint[i])
                + u * (ui * inv_d);
            let li = &data.parent_from_joint[i];
            let t = articulated_transformed::<F>(&ia, li);
            data.articulated_in_joint[p] += t;
            let fp = act_force::<F>(li, &pa);
            data.bias_force_in_joint[p] += fp;
        }
    }
    let a0 = Motion::new(-gravity, Vector3::zeros());
    let mut prev = Motion::zero();
    for i in 0..n {
        let j = &model.joints[i];
        let li = &data.parent_from_joint[i];
        let a = match j.parent {
            Some(p) => {
                let ap = if p + 1 == i {
                    prev
                } else {
                    data.acceleration_in_joint[p]
                };
                act_inv_motion::<F>(li, &ap)
            }
            None => act_inv_motion::<F>(li, &a0),
        } + data.bias_acceleration_in_joint[i];
        let qddi = (data.aba_tau[i] - a.dot(&data.aba_u_in_joint[i])) * data.aba_inv_d[i];
        data.qdd[i] = qddi;
        let a = add_joint_motion::<F>(&a, j, qddi);
        data.acceleration_in_joint[i] = a;
        prev = a;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fused::testing::{Build, builds_agree};

    /// The AVX2/FMA and portable builds agree (`builds_agree`) to 1e-11 of the largest
    /// acceleration: q̈ = D⁻¹ (τ − H − G) amplifies the rounding of the articulated
    /// inertias (~1e-16 relative, as RNEA's) by up to the condition number of the mass
    /// matrix (~1e3 for these arms at the sampled states; the worst seen is ~6e-13).
    #[test]
    fn simd_and_portable_builds_agree() {
        let g = Vector3::new(0.0, 0.0, -9.81);
        builds_agree("aba", 1e-11, |m, d, s, b| {
            // τ from the sampled q̈ (portable RNEA), so that q̈ comes back.
            let tau = crate::rnea(m, d, &s.q, &s.qd, &s.qdd, &g, &[])
                .unwrap()
                .as_slice()
                .to_vec();
            match b {
                Build::Portable => aba_body::<false>(m, d, &s.q, &s.qd, &tau, &g),
                // SAFETY: `builds_agree` runs the AVX2/FMA build only where the CPU has
                // AVX2 and FMA.
                #[cfg(target_arch = "x86_64")]
                Build::Fused => unsafe { aba_avx2_fma(m, d, &s.q, &s.qd, &tau, &g) },
                _ => {
                    aba(m, d, &s.q, &s.qd, &tau, &g).unwrap();
                }
            }
            d.qdd.as_slice().to_vec()
        });
    }
}
