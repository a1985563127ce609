//! The simulation settings and their validation.

use nalgebra::Vector3;

use crate::error::WorldError;

/// Simulation settings. All fields have documented defaults ([`WorldSettings::default`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WorldSettings {
    /// Control period = Rapier step (s). Default 1 ms.
    pub dt: f64,
    /// Rapier solver iterations (substeps) per step. Default 1.
    pub substeps: usize,
    /// Gravitational acceleration, world (m/s²). Default `(0, 0, −9.81)`.
    pub gravity: Vector3<f64>,
    /// Height of a ground plane `z = ground` (m), or none. Default `Some(0.0)`. Contacts with it
    /// are reported.
    pub ground: Option<f64>,
    /// A grasp whose position error (m) or angle error (rad) exceeds this is "opened": the step
    /// fails with [`WorldError::GraspOpened`]. Default 0.01 (1 cm, 10 mrad).
    pub grasp_tolerance: f64,
    /// A joint faster than this factor times its URDF velocity limit fails the step with
    /// [`WorldError::Overspeed`] (joints without a limit use 100 rad/s or m/s). Default 2.
    pub overspeed_factor: f64,
    /// Tolerance (m and rad) of the t = 0 grasp-closure check. Default 1e-6.
    pub closure_tolerance: f64,
}

impl Default for WorldSettings {
    fn default() -> Self {
        Self {
            dt: 1e-3,
            substeps: 1,
            gravity: Vector3::new(0.0, 0.0, -9.81),
            ground: Some(0.0),
            grasp_tolerance: 0.01,
            overspeed_factor: 2.0,
            closure_tolerance: 1e-6,
        }
    }
}

impl WorldSettings {
    /// `dt` finite and > 0, `substeps` in 1..=1000, gravity finite, the tolerances and the
    /// overspeed factor > 0, the ground height finite.
    pub(crate) fn validate(&self) -> Result<(), WorldError> {
        if !(self.dt.is_finite() && self.dt > 0.0) {
            return Err(WorldError::InvalidSettings(format!(
                "dt = {} s must be finite and > 0",
                self.dt
            )));
        }
        if self.substeps == 0 || self.substeps > 1000 {
            return Err(WorldError::InvalidSettings(format!(
                "substeps = {} must be in 1..=1000",
                self.substeps
            )));
        }
        if !self.gravity.iter().all(|g| g.is_finite()) {
            return Err(WorldError::InvalidSettings("gravity must be finite".into()));
        }
        for (what, v) in [
            ("grasp_tolerance", self.grasp_tolerance),
            ("overspeed_factor", self.overspeed_factor),
            ("closure_tolerance", self.closure_tolerance),
        ] {
            if v.is_nan() || v <= 0.0 {
                return Err(WorldError::InvalidSettings(format!(
                    "{what} = {v} must be > 0"
                )));
            }
        }
        if let Some(z) = self.ground
            && !z.is_finite()
        {
            return Err(WorldError::InvalidSettings(
                "ground height must be finite".into(),
            ));
        }
        Ok(())
    }
}
