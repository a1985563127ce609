//! The servo without its squeeze: [`crate::scenario::Feedback::External`] (issue #12).
//!
//! Every arm's servo pulls that arm towards its own planned joint state. If the arms, the grasps
//! or the object are off the plan in a way the arms cannot all undo at once (a friction pad that
//! slipped a few µm over the object, a weld's few µm of give), the servos pull against each other
//! through the object. The pull is an internal wrench: it does nothing to the object's motion,
//! and it is all of the difference between the measured and the planned grip wrenches.
//!
//! [`InternalCancel`] takes it out, one step behind: from the servo torques of the last step it
//! computes each grip's wrench, removes the Euclidean internal part of the stacked wrenches, and
//! gives the torque that cancels that part, which the run adds to the next command.
//!
//! # The equations (frames: grip wrench robot on object, world axes at the grip point)
//! * A servo torque `τ_i` is, through Choi–Lee eq. 5 (`τ_i = u_i + J_iᵀ F_i`), the grip wrench
//!   `F_i = (J_i J_iᵀ)⁻¹ J_i τ_i`: the least-squares solution of `J_iᵀ F_i = τ_i`, exact for a
//!   6-DoF arm; a redundant arm's rest `τ_i − J_iᵀ F_i` is self-motion (its null space), which
//!   the correction leaves alone.
//! * The internal part `P F` of the stacked `F = [F_1; …; F_l]`: Mercorelli's projection onto
//!   ker G, Euclidean (`loadshare_solver::InternalForceProjector::euclidean`), applied in object
//!   axes (the grasp matrix G is constant there).
//! * The correction `c_i = −J_iᵀ (P F)_i`. With it, `τ_i + c_i` maps to the wrenches
//!   `(I − P) F`: the same resultant on the object (`G P = 0`), no internal part.
//!
//! Allocation-free after [`InternalCancel::new`].

use loadshare_dynamics::least_squares_wrench;
use loadshare_solver::{GraspError, InternalForceProjector};
use nalgebra::{DMatrix, DVector, Matrix3, Vector3, Vector6};

/// The correction of [`crate::scenario::Feedback::External`] (module docs): per robot, the
/// torque that cancels the internal part of the last step's servo torques.
#[derive(Clone, Debug)]
pub struct InternalCancel {
    /// Per grip: the servo torque's grip wrench, object axes.
    wrenches: Vec<Vector6<f64>>,
    /// Per grip: its internal part, object axes.
    internal: Vec<Vector6<f64>>,
    /// Per robot: the correction `c_i` (N·m, N), added to the next command.
    torques: Vec<DVector<f64>>,
}

impl InternalCancel {
    /// A zero correction for robots of `dofs` joints each, one grip per robot.
    pub fn new(dofs: impl IntoIterator<Item = usize>) -> Self {
        let torques: Vec<DVector<f64>> = dofs.into_iter().map(DVector::zeros).collect();
        let l = torques.len();
        Self {
            wrenches: vec![Vector6::zeros(); l],
            internal: vec![Vector6::zeros(); l],
            torques,
        }
    }

    /// Recomputes the correction from each robot `i`'s grip Jacobian `jacobian(i)` (`J_i`,
    /// 6 × n_i, world-aligned at the grip point, linear rows first, Choi–Lee eq. 1) and last
    /// servo torque `servo(i)` (`τ_i`), for an object at rotation `r` (world ← object), with
    /// `projector` the Euclidean internal-force projector of the grasp in object axes. A robot
    /// whose `J_i J_iᵀ` is singular (`loadshare_dynamics::least_squares_wrench`) counts as
    /// applying no wrench.
    pub fn update<'a>(
        &mut self,
        jacobian: impl Fn(usize) -> &'a DMatrix<f64>,
        servo: impl Fn(usize) -> &'a [f64],
        r: &Matrix3<f64>,
        projector: &InternalForceProjector,
    ) -> Result<(), GraspError> {
        for (i, w) in self.wrenches.iter_mut().enumerate() {
            let world = least_squares_wrench(jacobian(i), servo(i)).unwrap_or_else(Vector6::zeros);
            *w = rotate(&r.transpose(), &world);
        }
        projector.project_grip_wrenches_into(&self.wrenches, &mut self.internal)?;
        for (i, (c, p)) in self.torques.iter_mut().zip(&self.internal).enumerate() {
            let p = rotate(r, p);
            c.gemv_tr(-1.0, jacobian(i), &p, 0.0);
        }
        Ok(())
    }

    /// Robot `i`'s correction `c_i` (N·m, N; zero until the first [`InternalCancel::update`]).
    pub fn torques(&self, i: usize) -> &[f64] {
        self.torques[i].as_slice()
    }
}

/// `[R f; R m]`.
fn rotate(r: &Matrix3<f64>, w: &Vector6<f64>) -> Vector6<f64> {
    let f: Vector3<f64> = r * w.fixed_rows::<3>(0);
    let m: Vector3<f64> = r * w.fixed_rows::<3>(3);
    Vector6::new(f.x, f.y, f.z, m.x, m.y, m.z)
}

#[cfg(test)]
mod tests {
    use super::*;
    use loadshare_solver::GraspMatrix;
    use proptest::prelude::*;

    /// `(J Jᵀ)⁻¹ J τ`: the grip wrench of a torque (module docs), world axes.
    fn wrench_of(j: &DMatrix<f64>, tau: &DVector<f64>) -> Vector6<f64> {
        let jjt = j * j.transpose();
        let w = jjt.lu().solve(&(j * tau)).unwrap();
        Vector6::from_column_slice(w.as_slice())
    }

    /// Two or three robots of 6 or 7 joints, random Jacobians (well conditioned: identity-like
    /// plus noise), random servo torques, a random object rotation.
    fn case() -> impl Strategy<Value = (Vec<DMatrix<f64>>, Vec<DVector<f64>>, Matrix3<f64>)> {
        (2usize..=3, prop::collection::vec(0usize..=1, 3))
            .prop_flat_map(|(l, extra)| {
                let dofs: Vec<usize> = (0..l).map(|i| 6 + extra[i]).collect();
                let jac = dofs
                    .iter()
                    .map(|&n| prop::collection::vec(-0.3..0.3f64, 6 * n))
                    .collect::<Vec<_>>();
                let tau = dofs
                    .iter()
                    .map(|&n| prop::collection::vec(-5.0..5.0f64, n))
                    .collect::<Vec<_>>();
                (Just(dofs), jac, tau, prop::array::uniform3(-3.0..3.0f64))
            })
            .prop_map(|(dofs, jac, tau, rpy)| {
                let js = dofs
                    .iter()
                    .zip(&jac)
                    .map(|(&n, v)| DMatrix::from_fn(6, n, |r, c| v[r * n + c] + f64::from(r == c)))
                    .collect();
                let ts = tau.into_iter().map(DVector::from_vec).collect();
                let r = *nalgebra::Rotation3::from_euler_angles(rpy[0], rpy[1], rpy[2]).matrix();
                (js, ts, r)
            })
    }

    /// Grip offsets (object frame) of `l` grips around the object.
    fn offsets(l: usize) -> Vec<Vector3<f64>> {
        (0..l)
            .map(|i| {
                let a = 2.0 * std::f64::consts::PI * i as f64 / l as f64;
                Vector3::new(0.2 * a.cos(), 0.15 * a.sin(), 0.05 * i as f64)
            })
            .collect()
    }

    proptest! {
        /// With the correction, the servo's grip wrenches have no internal part, the same
        /// resultant on the object, and a redundant arm's self-motion torque is untouched.
        #[test]
        fn the_corrected_servo_does_not_squeeze((js, ts, r) in case()) {
            let l = js.len();
            let g = GraspMatrix::rigid(&offsets(l)).unwrap();
            let p = InternalForceProjector::euclidean(&g);
            let mut cancel = InternalCancel::new(js.iter().map(|j| j.ncols()));
            cancel.update(|i| &js[i], |i| ts[i].as_slice(), &r, &p).unwrap();
            let (mut before, mut after) = (Vec::new(), Vec::new());
            for i in 0..l {
                let c = DVector::from_column_slice(cancel.torques(i));
                let corrected = &ts[i] + &c;
                // Object axes, where G is built.
                before.push(rotate(&r.transpose(), &wrench_of(&js[i], &ts[i])));
                after.push(rotate(&r.transpose(), &wrench_of(&js[i], &corrected)));
                // The correction is in the span of J_iᵀ: the null-space part of τ_i stays.
                let null = |t: &DVector<f64>| t - js[i].transpose() * DVector::from_column_slice(
                    wrench_of(&js[i], t).as_slice());
                prop_assert!((null(&corrected) - null(&ts[i])).norm() < 1e-9 * (1.0 + ts[i].norm()));
            }
            let mut internal = vec![Vector6::zeros(); l];
            p.project_grip_wrenches_into(&after, &mut internal).unwrap();
            let scale = 1.0 + before.iter().map(|w| w.norm()).sum::<f64>();
            // 1e-9 relative: a few 6 × 6 solves and projections in f64 (conditioning ≤ ~10).
            for w in &internal {
                prop_assert!(w.norm() < 1e-9 * scale, "internal part left: {}", w.norm());
            }
            let resultant = |ws: &[Vector6<f64>]| {
                let mut x = Vec::new();
                for w in ws { x.extend_from_slice(w.as_slice()); }
                g.matrix() * DVector::from_vec(x)
            };
            prop_assert!((resultant(&after) - resultant(&before)).norm() < 1e-9 * scale);
        }
    }

    /// Servo torques that only squeeze (a pure internal wrench) are cancelled whole.
    #[test]
    fn a_pure_squeeze_is_cancelled_whole() {
        let offs = [Vector3::new(-0.15, 0.0, 0.0), Vector3::new(0.15, 0.0, 0.0)];
        let g = GraspMatrix::rigid(&offs).unwrap();
        let p = InternalForceProjector::euclidean(&g);
        let js: Vec<DMatrix<f64>> = (0..2)
            .map(|k| DMatrix::from_fn(6, 6, |r, c| f64::from(r == c) + 0.1 * (r + c + k) as f64))
            .collect();
        // Equal and opposite forces along x at the two grips: a squeeze of 10 N.
        let squeeze = [
            Vector6::new(10.0, 0.0, 0.0, 0.0, 0.0, 0.0),
            Vector6::new(-10.0, 0.0, 0.0, 0.0, 0.0, 0.0),
        ];
        let ts: Vec<DVector<f64>> = (0..2)
            .map(|i| js[i].transpose() * DVector::from_column_slice(squeeze[i].as_slice()))
            .collect();
        let mut cancel = InternalCancel::new([6, 6]);
        cancel
            .update(|i| &js[i], |i| ts[i].as_slice(), &Matrix3::identity(), &p)
            .unwrap();
        for (i, t) in ts.iter().enumerate() {
            let left = t + DVector::from_column_slice(cancel.torques(i));
            // 1e-12 relative to the 10 N squeeze's torques (one 6 × 6 solve).
            assert!(left.norm() < 1e-12 * 10.0 * 10.0, "robot {i}: {left}");
        }
    }
}
