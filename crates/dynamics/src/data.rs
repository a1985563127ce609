//! The reusable workspace of the algorithms ([`Data`]) and the typed error for bad inputs.
//!
//! [`Data::new`] allocates every buffer once for a given [`Model`]; forward kinematics, the
//! Jacobians, RNEA, CRBA, ABA and the Coriolis matrix then allocate nothing. Inputs are slices
//! (`&[f64]`, model joint order); every algorithm checks their lengths (and that the `Data` was
//! made for a model with as many joints) and returns a [`DimensionError`] rather than panicking —
//! a handful of integer comparisons, not measurable next to the algorithms.

use crate::model::{FrameId, Model};
use crate::motion::{Force, Motion};
use crate::placement::Placement;
use crate::spatial::{ArticulatedInertia, CompactCoriolisB, CompactInertia, SpatialInertia};
use nalgebra::{DMatrix, DVector, Matrix6};
use thiserror::Error;

/// A wrong-sized input, an index out of range, or a `Data` made for another model.
#[derive(Debug, Error, Clone, PartialEq, Eq)]
pub enum DimensionError {
    /// An input vector has the wrong length.
    #[error("argument `{argument}` has length {got}, expected {expected} (model `{model}`)")]
    Length {
        /// Argument name (`q`, `qd`, `qdd`, `tau`, …).
        argument: &'static str,
        /// Expected length (the model's number of degrees of freedom).
        expected: usize,
        /// Given length.
        got: usize,
        /// Model (robot) name.
        model: String,
    },
    /// A frame index out of range.
    #[error("frame index {index} out of range: model `{model}` has {count} frames")]
    Frame {
        /// Given index.
        index: usize,
        /// Number of frames of the model.
        count: usize,
        /// Model (robot) name.
        model: String,
    },
    /// `Data` was created for a model with a different number of joints.
    #[error("Data was made for {data} joints but model `{model}` has {expected}")]
    DataMismatch {
        /// Joints the `Data` was made for.
        data: usize,
        /// Joints of the model.
        expected: usize,
        /// Model (robot) name.
        model: String,
    },
}

/// Every buffer the algorithms use, sized once for one [`Model`] (Pinocchio's `Data`).
///
/// Per-joint quantities are indexed by joint (model order). Which algorithm fills which field is
/// stated on the field; results are also returned by reference from the algorithms.
#[derive(Clone, Debug)]
pub struct Data {
    pub(crate) nv: usize,
    /// World placement of every joint frame (`oMi`): filled by `forward_kinematics`, CRBA and
    /// the Coriolis matrix (all joints), by `frame_jacobian`/`frame_jdot_qd` (only the joints
    /// supporting the frame) and by RNEA only when external wrenches are given.
    pub world_from_joint: Vec<Placement>,
    /// Placement of each joint frame in its parent joint frame at the current `q` (`liMi`):
    /// filled by RNEA, ABA and `frame_jdot_qd` (supporting joints).
    pub parent_from_joint: Vec<Placement>,
    /// Spatial velocity of each joint frame, in that frame (Pinocchio's `v`): filled by RNEA,
    /// ABA and `frame_jdot_qd` (supporting joints).
    pub velocity_in_joint: Vec<Motion>,
    /// Spatial velocity of each joint frame in world coordinates at the world origin
    /// (Pinocchio's `ov`): filled by `coriolis_matrix`.
    pub velocity_in_world: Vec<Motion>,
    /// Spatial acceleration of each joint frame, in that frame (RNEA: including the fictitious
    /// gravity acceleration `−g` of the base; ABA idem; drift: without gravity).
    pub acceleration_in_joint: Vec<Motion>,
    /// RNEA: wrench transmitted through each joint from its parent, in the joint frame.
    pub force_in_joint: Vec<Force>,
    /// RNEA output τ (N·m or N).
    pub tau: DVector<f64>,
    /// `gravity` output G(q).
    pub gravity_torque: DVector<f64>,
    /// `nonlinear` output H(q, q̇) + G(q).
    pub nonlinear_effects: DVector<f64>,
    /// CRBA output D(q) (full symmetric matrix).
    pub mass_matrix: DMatrix<f64>,
    /// `coriolis_matrix` output C(q, q̇).
    pub coriolis: DMatrix<f64>,
    /// `frame_jacobian` output (6 × n).
    pub jacobian: DMatrix<f64>,
    /// ABA output q̈.
    pub qdd: DVector<f64>,
    // --- internal buffers (the frame in the name: world coordinates at the world origin, or
    // the joint's own frame) ---
    pub(crate) composite_in_world: Vec<SpatialInertia>,
    pub(crate) crba_composite_in_world: Vec<CompactInertia>,
    pub(crate) sin_cos: Vec<(f64, f64)>,
    pub(crate) subspace_in_world: Vec<Motion>,
    /// CRBA: the world subspace columns by component (`[c · n + j]`, c = v_x … ω_z).
    pub(crate) crba_subspace: Vec<f64>,
    /// CRBA: first joint of the parent-child run ending at each joint.
    pub(crate) crba_segment: Vec<usize>,
    /// CRBA: the world placements by columns (`R`'s three, then the translation), each
    /// padded to four lanes.
    pub(crate) crba_frames: Vec<[[f64; 4]; 4]>,
    pub(crate) subspace_dot_in_world: Vec<Motion>,
    pub(crate) articulated_in_joint: Vec<ArticulatedInertia>,
    pub(crate) bias_force_in_joint: Vec<Force>,
    pub(crate) bias_acceleration_in_joint: Vec<Motion>,
    pub(crate) aba_u_in_joint: Vec<Force>,
    pub(crate) aba_inv_d: Vec<f64>,
    pub(crate) aba_tau: Vec<f64>,
    pub(crate) coriolis_b_in_world: Vec<Matrix6<f64>>,
    /// `coriolis_matrix`'s AVX2/FMA build: the body terms `B` in compact form.
    pub(crate) coriolis_compact_b_in_world: Vec<CompactCoriolisB>,
    /// Joints supporting a frame, leaf first (capacity n, never reallocated).
    pub(crate) support: Vec<usize>,
}

impl Data {
    /// Allocate every buffer for `model`.
    pub fn new(model: &Model) -> Self {
        let n = model.nv();
        Self {
            nv: n,
            world_from_joint: vec![Placement::identity(); n],
            parent_from_joint: vec![Placement::identity(); n],
            velocity_in_joint: vec![Motion::zero(); n],
            velocity_in_world: vec![Motion::zero(); n],
            acceleration_in_joint: vec![Motion::zero(); n],
            force_in_joint: vec![Force::zero(); n],
            tau: DVector::zeros(n),
            gravity_torque: DVector::zeros(n),
            nonlinear_effects: DVector::zeros(n),
            mass_matrix: DMatrix::zeros(n, n),
            coriolis: DMatrix::zeros(n, n),
            jacobian: DMatrix::zeros(6, n),
            qdd: DVector::zeros(n),
            composite_in_world: vec![SpatialInertia::zero(); n],
            crba_composite_in_world: vec![CompactInertia::default(); n],
            sin_cos: vec![(0.0, 1.0); n],
            subspace_in_world: vec![Motion::zero(); n],
            crba_subspace: vec![0.0; 6 * n],
            crba_segment: vec![0; n],
            crba_frames: vec![[[0.0; 4]; 4]; n],
            subspace_dot_in_world: vec![Motion::zero(); n],
            articulated_in_joint: vec![
                ArticulatedInertia {
                    a: Default::default(),
                    b: Default::default(),
                    c: Default::default(),
                };
                n
            ],
            bias_force_in_joint: vec![Force::zero(); n],
            bias_acceleration_in_joint: vec![Motion::zero(); n],
            aba_u_in_joint: vec![Force::zero(); n],
            aba_inv_d: vec![0.0; n],
            aba_tau: vec![0.0; n],
            coriolis_b_in_world: vec![Matrix6::zeros(); n],
            coriolis_compact_b_in_world: vec![CompactCoriolisB::default(); n],
            support: Vec::with_capacity(n),
        }
    }

    /// Number of degrees of freedom this `Data` was made for.
    pub fn nv(&self) -> usize {
        self.nv
    }
}

/// Check that `data` fits `model` and every named vector has `model.nv()` entries.
#[inline]
pub(crate) fn check_dims(
    model: &Model,
    data: &Data,
    args: &[(&'static str, usize)],
) -> Result<(), DimensionError> {
    let n = model.joints.len();
    if data.nv != n || model.bodies.len() != n {
        return Err(DimensionError::DataMismatch {
            data: data.nv,
            expected: n,
            model: model.name.clone(),
        });
    }
    for &(argument, got) in args {
        if got != n {
            return Err(DimensionError::Length {
                argument,
                expected: n,
                got,
                model: model.name.clone(),
            });
        }
    }
    Ok(())
}

/// Check a frame index.
#[inline]
pub(crate) fn check_frame(model: &Model, frame: FrameId) -> Result<(), DimensionError> {
    if frame.index() >= model.frames.len() {
        return Err(DimensionError::Frame {
            index: frame.index(),
            count: model.frames.len(),
            model: model.name.clone(),
        });
    }
    Ok(())
}
