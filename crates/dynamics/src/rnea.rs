//! Inverse dynamics by the Recursive Newton–Euler Algorithm (Featherstone, *Rigid Body Dynamics
//! Algorithms*, Table 5.1), in joint-local frames as Pinocchio's `rnea`:
//!
//! forward, for each joint `i` with parent `λ(i)` and `X_i = ^λ(i)X_i(q_i)`:
//! `v_i = X_i⁻¹ v_λ + S_i q̇_i`, `a_i = X_i⁻¹ a_λ + S_i q̈_i + v_i × S_i q̇_i`
//! (base: `v = 0`, `a = −g`, the fictitious upward acceleration that accounts for gravity),
//! `f_i = I_i a_i + v_i ×* I_i v_i + F_i` (`F_i`: wrenches the body exerts on the environment);
//! backward: `τ_i = S_iᵀ f_i`, `f_λ += X_i* f_i`.
//!
//! The result is the joint torque of Choi–Lee eq. 1, `τ = D(q) q̈ + H(q, q̇) + G(q) + Jᵀ F`
//! (N·m for revolute, N for prismatic joints).

use crate::data::{Data, DimensionError, check_dims, check_frame};
use crate::fused::{act_force, act_inv_motion, cross_force, dispatch, inertia_apply};
use crate::joint::{add_joint_motion, cross_joint_motion, joint_local_placement_sc, joint_project};
use crate::model::{FrameId, Model};
use crate::motion::{Force, Motion};
use crate::so3::sin_cos_slice_f;
use nalgebra::{DVector, Vector3, Vector6};

/// A wrench that **the robot applies to its environment** (e.g. to the grasped object) at a
/// frame: `wrench = [f; n]` (N, N·m), world-aligned axes, moment about the frame origin.
///
/// It enters the joint torques as `+Jᵀ F` (Choi–Lee eq. 1, `F` exerted by the arm on the object),
/// `J` the frame's `LocalWorldAligned` Jacobian: to push on the object with `F` the motors must
/// supply `Jᵀ F` on top of the free-motion torques. (The environment applies `−F` to the robot.)
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ExternalWrench {
    /// The frame (see [`Model::frame_id`](crate::Model::frame_id)). A frame welded to the
    /// world has no effect.
    pub frame: FrameId,
    /// `[force; moment]` in world axes at the frame origin (N, N·m).
    pub wrench: Vector6<f64>,
}

/// Inverse dynamics `τ = D(q) q̈ + H(q, q̇) + G(q) + Jᵀ F` (Choi–Lee eq. 1) into `data.tau`.
///
/// `q` (rad, m), `qd` (rad/s, m/s), `qdd` (rad/s², m/s²) in model joint order; `gravity` the
/// gravitational acceleration in the world frame (m/s², e.g. `(0, 0, −9.81)`); `external` the
/// wrenches the robot applies to the environment (see [`ExternalWrench`]).
/// `data.world_from_joint` is updated only when `external` is not empty.
pub fn rnea<'a>(
    model: &Model,
    data: &'a mut Data,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
    gravity: &Vector3<f64>,
    external: &[ExternalWrench],
) -> Result<&'a DVector<f64>, DimensionError> {
    check_dims(
        model,
        data,
        &[("q", q.len()), ("qd", qd.len()), ("qdd", qdd.len())],
    )?;
    for w in external {
        check_frame(model, w.frame)?;
    }
    rnea_core(model, data, q, Some(qd), Some(qdd), gravity, external);
    Ok(&data.tau)
}

/// Generalised gravity `G(q)` (RNEA with `q̇ = q̈ = 0`) into `data.gravity_torque`.
pub fn gravity<'a>(
    model: &Model,
    data: &'a mut Data,
    q: &[f64],
    gravity: &Vector3<f64>,
) -> Result<&'a DVector<f64>, DimensionError> {
    check_dims(model, data, &[("q", q.len())])?;
    rnea_core(model, data, q, None, None, gravity, &[]);
    data.gravity_torque.copy_from(&data.tau);
    Ok(&data.gravity_torque)
}

/// Nonlinear effects `H(q, q̇) + G(q)` (RNEA with `q̈ = 0`) into `data.nonlinear_effects`.
pub fn nonlinear<'a>(
    model: &Model,
    data: &'a mut Data,
    q: &[f64],
    qd: &[f64],
    gravity: &Vector3<f64>,
) -> Result<&'a DVector<f64>, DimensionError> {
    check_dims(model, data, &[("q", q.len()), ("qd", qd.len())])?;
    rnea_core(model, data, q, Some(qd), None, gravity, &[]);
    data.nonlinear_effects.copy_from(&data.tau);
    Ok(&data.nonlinear_effects)
}

dispatch! {
    /// RNEA with optional velocity/acceleration (None = zero). Dimensions already checked.
    fn rnea_core / rnea_avx2_fma(
        model: &Model,
        data: &mut Data,
        q: &[f64],
        qd: Option<&[f64]>,
        qdd: Option<&[f64]>,
        gravity: &Vector3<f64>,
        external: &[ExternalWrench],
    ) = rnea_body
}

/// The algorithm (module docs), dimensions already checked; `F`: the AVX2/FMA build's
/// arithmetic ([`crate::fused`]). The sines and cosines of all joints come first, in one
/// vectorisable pass off the recursion; the parent's velocity and acceleration (forward) and
/// the child's force (backward) stay in registers when the parent is the previous joint (a
/// serial chain), instead of a store and a reload on the recursion's critical path.
#[inline(always)]
fn rnea_body<const F: bool>(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    qd: Option<&[f64]>,
    qdd: Option<&[f64]>,
    gravity: &Vector3<f64>,
    external: &[ExternalWrench],
) {
    let n = model.joints.len();
    let sc = &mut data.sin_cos[..n];
    sin_cos_slice_f::<F>(&q[..n], sc);
    let a0 = Motion::new(-gravity, Vector3::zeros());
    let world = !external.is_empty();
    let (mut prev_v, mut prev_a) = (Motion::zero(), Motion::zero());
    for i in 0..n {
        let j = &model.joints[i];
        let (s, c) = data.sin_cos[i];
        let li = joint_local_placement_sc::<F>(j, q[i], s, c);
        let (v_parent, a_parent) = match j.parent {
            Some(p) => {
                let (vp, ap) = if p + 1 == i {
                    (prev_v, prev_a)
                } else {
                    (data.velocity_in_joint[p], data.acceleration_in_joint[p])
                };
                (act_inv_motion::<F>(&li, &vp), act_inv_motion::<F>(&li, &ap))
            }
            None => (Motion::zero(), act_inv_motion::<F>(&li, &a0)),
        };
        let (v, mut a) = match qd {
            Some(qd) => {
                let v = add_joint_motion::<F>(&v_parent, j, qd[i]);
                (v, a_parent + cross_joint_motion::<F>(&v, j, qd[i]))
            }
            None => (Motion::zero(), a_parent),
        };
        if let Some(qdd) = qdd {
            a = add_joint_motion::<F>(&a, j, qdd[i]);
        }
        let body = &model.bodies[i];
        let mut f = inertia_apply::<F>(body, &a);
        if qd.is_some() {
            f += cross_force::<F>(&v, &inertia_apply::<F>(body, &v));
        }
        data.force_in_joint[i] = f;
        data.velocity_in_joint[i] = v;
        data.acceleration_in_joint[i] = a;
        (prev_v, prev_a) = (v, a);
        if world {
            data.world_from_joint[i] = match j.parent {
                Some(p) => data.world_from_joint[p].compose(&li),
                None => li,
            };
        }
        data.parent_from_joint[i] = li;
    }
    for w in external {
        let fr = &model.frames[w.frame];
        let Some(i) = fr.parent_joint else { continue };
        let x = &data.world_from_joint[i];
        let pf = x.act_point(&fr.placement.translation);
        let force = Vector3::new(w.wrench[0], w.wrench[1], w.wrench[2]);
        let moment = Vector3::new(w.wrench[3], w.wrench[4], w.wrench[5]);
        // World-aligned at p_f → joint frame i at its origin o_i: n_o = n + (p_f − o_i) × f.
        let local = Force::new(
            x.rotation.tr_mul(&force),
            x.rotation
                .tr_mul(&(moment + (pf - x.translation).cross(&force))),
        );
        data.force_in_joint[i] += local;
    }
    // The force of child i + 1 (when i is its parent) is added last, as the others were
    // added to `force_in_joint[i]` before it (children come after their parent): the same
    // sum in the same order.
    let mut carry = Force::zero();
    let mut carry_to = usize::MAX;
    for i in (0..n).rev() {
        let j = &model.joints[i];
        let mut f = data.force_in_joint[i];
        if carry_to == i {
            f += carry;
            data.force_in_joint[i] = f;
        }
        data.tau[i] = joint_project(j, &f);
        if let Some(p) = j.parent {
            let fp = act_force::<F>(&data.parent_from_joint[i], &f);
            if p + 1 == i {
                carry = fp;
                carry_to = p;
            } else {
                data.force_in_joint[p] += fp;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fused::testing::{Build, builds_agree};

    /// The AVX2/FMA and portable builds agree (`builds_agree`) to 1e-14 of the largest
    /// torque: each torque is a sum over the bodies down the chain of products of O(1)
    /// placements, inertias and motions, a few hundred roundings of ~1e-16 each, fused or
    /// not (the worst seen is ~2e-15).
    #[test]
    fn simd_and_portable_builds_agree() {
        let g = Vector3::new(0.0, 0.0, -9.81);
        for (what, vel, acc) in [
            ("rnea", true, true),
            ("nonlinear", true, false),
            ("gravity", false, false),
        ] {
            builds_agree(what, 1e-14, |m, d, s, b| {
                let qd = vel.then_some(&s.qd[..]);
                let qdd = acc.then_some(&s.qdd[..]);
                match b {
                    Build::Portable => rnea_body::<false>(m, d, &s.q, qd, qdd, &g, &[]),
                    // SAFETY: `builds_agree` runs the AVX2/FMA build only where the CPU has
                    // AVX2 and FMA.
                    #[cfg(target_arch = "x86_64")]
                    Build::Fused => unsafe { rnea_avx2_fma(m, d, &s.q, qd, qdd, &g, &[]) },
                    _ => rnea_core(m, d, &s.q, qd, qdd, &g, &[]),
                }
                d.tau.as_slice().to_vec()
            });
        }
    }
}
