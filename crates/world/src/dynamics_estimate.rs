//! The grip wrench estimated from an arm's own dynamics over one step (Choi–Lee eq. 1 solved
//! for `F`): the second reading of every grasp, besides the grasp joint's impulse. One copy,
//! used by the world's sensing (each step, when [`crate::WorldSettings::arm_dynamics_estimate`]
//! is on) and by anyone holding a run's recorded states (after the run, off the hot path).
//!
//! `J ᵀ F = τ_applied − rnea(q⁻, q̇⁻, (q̇⁺ − q̇⁻)/dt)`, with `J` the grip frame's Jacobian at
//! `q⁻` (base axes, at the grip frame origin), solved in least squares as `(J Jᵀ) F = J b`
//! (redundant arms), then turned into world axes. `F` is the wrench the robot applies on the
//! object, at the grip point, world axes, `[f (N); m (N·m)]`.

use loadshare_dynamics::{
    Data, DimensionError, FrameId, Model, Placement, ReferenceFrame, frame_jacobian,
    least_squares_wrench, rnea,
};
use nalgebra::{DVector, Vector3, Vector6};

/// Reusable buffers of the estimate for one arm (no allocation per call).
#[derive(Clone, Debug)]
pub struct ArmDynamicsEstimator {
    data: Data,
    qdd: Vec<f64>,
    rhs: DVector<f64>,
}

/// One step of an arm's simulated motion, in model joint order (rad, rad/s, N·m).
#[derive(Clone, Copy, Debug)]
pub struct ArmStep<'a> {
    /// Joint positions at the start of the step.
    pub q_prev: &'a [f64],
    /// Joint velocities at the start of the step.
    pub qd_prev: &'a [f64],
    /// Joint velocities at the end of the step.
    pub qd: &'a [f64],
    /// The joint torques applied over the step (commanded plus servo).
    pub tau_applied: &'a [f64],
}

impl ArmDynamicsEstimator {
    /// Buffers for `model`.
    pub fn new(model: &Model) -> Self {
        let n = model.nv();
        Self {
            data: Data::new(model),
            qdd: vec![0.0; n],
            rhs: DVector::zeros(n),
        }
    }

    /// The grip wrench at `frame` of the arm `model` based at `world_from_base`, over one step
    /// of `dt` (s) under `gravity` (world, m/s²) (module docs). `None` where `J Jᵀ` is exactly
    /// singular (at a kinematic singularity the torques do not determine the wrench). Errors
    /// when a vector does not have the model's length.
    #[allow(clippy::too_many_arguments)]
    pub fn estimate(
        &mut self,
        model: &Model,
        frame: FrameId,
        world_from_base: &Placement,
        gravity: &Vector3<f64>,
        dt: f64,
        step: &ArmStep<'_>,
    ) -> Result<Option<Vector6<f64>>, DimensionError> {
        self.joint_residual(model, world_from_base, gravity, dt, step)?;
        let j = frame_jacobian(
            model,
            &mut self.data,
            step.q_prev,
            frame,
            None,
            ReferenceFrame::LocalWorldAligned,
        )?;
        let Some(f) = least_squares_wrench(j, self.rhs.as_slice()) else {
            return Ok(None);
        };
        let rb = world_from_base.rotation;
        let fl = rb * f.fixed_rows::<3>(0);
        let fm = rb * f.fixed_rows::<3>(3);
        Ok(Some(Vector6::new(fl.x, fl.y, fl.z, fm.x, fm.y, fm.z)))
    }

    /// `b = τ_applied − RNEA(q⁻, q̇⁻, (q̇ − q̇⁻)/dt)` over the step (module docs) into `rhs`:
    /// the joint torques the grip wrenches must account for, `Jᵀ F = b`. Errors when a vector
    /// does not have the model's length.
    fn joint_residual(
        &mut self,
        model: &Model,
        world_from_base: &Placement,
        gravity: &Vector3<f64>,
        dt: f64,
        step: &ArmStep<'_>,
    ) -> Result<(), DimensionError> {
        let n = model.nv();
        for (what, len) in [
            ("qd", step.qd.len()),
            ("qd_prev", step.qd_prev.len()),
            ("tau_applied", step.tau_applied.len()),
        ] {
            if len != n {
                return Err(DimensionError::Length {
                    argument: what,
                    expected: n,
                    got: len,
                    model: model.name.clone(),
                });
            }
        }
        let g_base = world_from_base.rotation.transpose() * gravity;
        for i in 0..n {
            self.qdd[i] = (step.qd[i] - step.qd_prev[i]) / dt;
        }
        let id = rnea(
            model,
            &mut self.data,
            step.q_prev,
            step.qd_prev,
            &self.qdd,
            &g_base,
            &[],
        )?;
        for i in 0..n {
            self.rhs[i] = step.tau_applied[i] - id[i];
        }
        Ok(())
    }

    /// The grip wrenches of several grips of one robot (a dual-arm robot in one URDF, whose
    /// torso joints every grip loads) over one step: the same equation with the grips' Jacobians
    /// stacked, `[J_1ᵀ … J_mᵀ] [F_1; …; F_m] = b`, solved as `(J Jᵀ) F = J b` (`J` the 6m × n
    /// stack), into `out` (one wrench per frame, world axes). `false` where `J Jᵀ` is singular
    /// (fewer joints than 6m, or a singular configuration: the torques do not determine the
    /// wrenches). One frame is [`ArmDynamicsEstimator::estimate`] itself. Allocates (off the
    /// control loop).
    #[allow(clippy::too_many_arguments)]
    pub fn estimate_grips(
        &mut self,
        model: &Model,
        frames: &[FrameId],
        world_from_base: &Placement,
        gravity: &Vector3<f64>,
        dt: f64,
        step: &ArmStep<'_>,
        out: &mut [Vector6<f64>],
    ) -> Result<bool, DimensionError> {
        if let ([frame], [one]) = (frames, &mut *out) {
            return Ok(
                match self.estimate(model, *frame, world_from_base, gravity, dt, step)? {
                    Some(w) => {
                        *one = w;
                        true
                    }
                    None => false,
                },
            );
        }
        if frames.is_empty() {
            return Ok(false);
        }
        self.joint_residual(model, world_from_base, gravity, dt, step)?;
        let (m, n) = (frames.len(), model.nv());
        let mut j = nalgebra::DMatrix::zeros(6 * m, n);
        for (k, &frame) in frames.iter().enumerate() {
            let jk = frame_jacobian(
                model,
                &mut self.data,
                step.q_prev,
                frame,
                None,
                ReferenceFrame::LocalWorldAligned,
            )?;
            j.view_mut((6 * k, 0), (6, n)).copy_from(jk);
        }
        let jjt = &j * j.transpose();
        let jb = &j * &self.rhs;
        let Some(f) = jjt.lu().solve(&jb) else {
            return Ok(false);
        };
        let rb = world_from_base.rotation;
        for (k, w) in out.iter_mut().enumerate().take(m) {
            let fl = rb * f.fixed_rows::<3>(6 * k);
            let fm = rb * f.fixed_rows::<3>(6 * k + 3);
            *w = Vector6::new(fl.x, fl.y, fl.z, fm.x, fm.y, fm.z);
        }
        Ok(f.iter().all(|x| x.is_finite()))
    }
}
