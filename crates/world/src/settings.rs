//! The simulation settings and their validation.

use nalgebra::Vector3;

use crate::error::WorldError;

/// Simulation settings. All fields have documented defaults ([`WorldSettings::default`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WorldSettings {
    /// Control period = Rapier step (s). Default 1 ms.
    pub dt: f64,
    /// Rapier solver iterations (substeps) per step (`IntegrationParameters::
    /// num_solver_iterations`). Default 1.
    pub substeps: usize,
    /// Projected Gauss–Seidel iterations of the constraint solve in every substep (Rapier's
    /// `num_internal_pgs_iterations`). The grasp welds are generic multibody joint constraints,
    /// which Rapier does not warm-start: each step's solve starts from zero, so one iteration
    /// leaves the grip wrench under-converged (README, "Solver effort"). Default 4.
    pub pgs_iterations: usize,
    /// Iterations of Rapier's unbiased "relax" pass in every substep
    /// (`num_internal_stabilization_iterations`): after the positions are integrated, it solves
    /// the constraints again without their position-error bias, removing the velocity the bias
    /// added (with 0, that velocity stays, and friction is solved in the biased pass). The
    /// position drift itself is corrected by the biased solve either way. Default 0: on every
    /// shipped weld scenario the relax pass's impulses moved both grip-wrench readings away
    /// from the plan (the joint's and the arm-dynamics estimate) and made the servo work
    /// harder, at one more solve per step (README, "Solver effort").
    pub stabilization_iterations: usize,
    /// Rapier's prediction distance (m; `normalized_prediction_distance`, the length unit is 1 m):
    /// colliders closer than this get speculative contact constraints, which for a multibody
    /// link are generic constraints solved with the arm's mass matrix. It must cover the
    /// distance a body moves in one step; the default 2 mm covers 2 m/s at dt = 1 ms (Rapier's
    /// own default, 2 cm, is sized for games at 60 Hz and made every link within 2 cm of the
    /// object carry a speculative constraint: 12–20 % of the default tick). Default 0.002.
    pub prediction_distance: f64,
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
    /// Whether each step also estimates every grip wrench from its arm's dynamics
    /// ([`crate::GraspMeasurement::wrench_dynamics`]; about 1 µs per arm). A caller that keeps
    /// the joint states can compute it later with [`crate::ArmDynamicsEstimator`] instead, off
    /// the hot path (`loadshare run` does). Default true.
    pub arm_dynamics_estimate: bool,
    /// How mesh collision geometry becomes a shape. Default [`MeshCollision::ConvexHull`].
    pub mesh_collision: MeshCollision,
    /// Rapier's contact model. Default: Rapier's own (what rigid grasps need; friction grasps
    /// need [`ContactSettings::FRICTION_GRASP`]).
    pub contacts: ContactSettings,
}

/// Rapier's contact model (`IntegrationParameters`): what a friction grasp ([`crate::PadSpec`])
/// needs to hold honestly (the experiment of issue #16, `friction_poc` in the shared tools).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactSettings {
    /// Rapier's contact recycling (`contact_recycling`). On by default; a turning friction grasp
    /// slipped 1.9 mm with it (the recycled manifolds' points go stale and the normal force
    /// jumps when they refresh), 0.018 mm without.
    pub recycling: bool,
    /// Contact softness `(natural frequency (Hz), damping ratio)` of every contact
    /// (`contact_softness` and `static_contact_softness`), `None` for Rapier's (30 Hz, ζ = 5
    /// dynamic, which let pads sink 6–16 mm into the box).
    pub softness: Option<(f64, f64)>,
    /// Coulomb friction (per point, `tangent_impulse` filled) instead of Rapier's Simplified
    /// model (one friction constraint per manifold).
    pub coulomb: bool,
    /// Solve friction in both of Rapier's passes, the biased (position-correcting) one and the
    /// relax pass (`friction_in_bias_pass`), instead of the relax pass only (Rapier's default).
    /// With friction in the relax pass only, the biased pass's velocities, which move the
    /// bodies, carry no friction, so the contacts' position correction slides the pads over the
    /// object unopposed. On `two_arm_pad_carry` (issue #12's settings) the box tracks to 28 µm
    /// with it against 83 µm without, the pads twist 0.011 mrad over the box against 0.25, and
    /// a margined 1.8 g shake slips 0.09 mm against 0.2
    /// (`docs/measurements/issue-12/pads_stop24.md`).
    pub friction_in_bias_pass: bool,
}

impl ContactSettings {
    /// Rapier's defaults.
    pub const RAPIER: Self = Self {
        recycling: true,
        softness: None,
        coulomb: false,
        friction_in_bias_pass: false,
    };
    /// What holds a friction grasp: recycling off, 300 Hz with ζ = 1, Coulomb friction solved
    /// in both of Rapier's passes. Issue #16 measured the first three (with friction in the relax
    /// pass only): slip ≤ 0.018 mm from 1.2× to 3× the minimum squeeze, penetration ≤ 0.15 mm,
    /// the friction ratio as theory to three digits. Issue #12 added friction in the biased pass
    /// ([`ContactSettings::friction_in_bias_pass`]). Use it with Rapier's relax pass
    /// ([`WorldSettings::stabilization_iterations`] ≥ 1). A held box then settles and stays
    /// put; how a rig that cannot choose the shear between its pads splits the weight is the
    /// solver's choice (`crates/world/tests/pad.rs`).
    pub const FRICTION_GRASP: Self = Self {
        recycling: false,
        softness: Some((300.0, 1.0)),
        coulomb: true,
        friction_in_bias_pass: true,
    };
}

impl Default for ContactSettings {
    fn default() -> Self {
        Self::RAPIER
    }
}

/// The speed (m/s) [`WorldSettings::prediction_distance`] is sized for: at the default 1 ms step,
/// 2 m/s gives the default 2 mm. A run at another `dt` uses `PREDICTION_SPEED · dt`.
pub const PREDICTION_SPEED: f64 = 2.0;

/// How a mesh becomes a collision shape ([`WorldSettings::mesh_collision`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum MeshCollision {
    /// The convex hull of its vertices (fast; fills every concavity).
    #[default]
    ConvexHull,
    /// parry's VHACD convex decomposition of its triangles: concavities stay open (a gripper's
    /// jaws, a bracket). Costs seconds at set-up for a mesh of tens of thousands of triangles,
    /// and more pairs per step.
    ConvexDecomposition,
}

impl MeshCollision {
    /// `convex_hull` or `convex_decomposition`, as the scenario key spells it.
    pub fn name(self) -> &'static str {
        match self {
            Self::ConvexHull => "convex_hull",
            Self::ConvexDecomposition => "convex_decomposition",
        }
    }
}

/// Default [`WorldSettings::pgs_iterations`] (the sweep in the README, "Solver effort").
pub const DEFAULT_PGS_ITERATIONS: usize = 4;

/// Default [`WorldSettings::stabilization_iterations`] (the sweep in the README, "Solver
/// effort").
pub const DEFAULT_STABILIZATION_ITERATIONS: usize = 0;

/// The accepted range of [`WorldSettings::substeps`], [`WorldSettings::pgs_iterations`] and
/// [`WorldSettings::stabilization_iterations`] (the latter may be 0: no relax pass).
pub const MAX_ITERATIONS: usize = 1000;

impl Default for WorldSettings {
    fn default() -> Self {
        Self {
            dt: 1e-3,
            substeps: 1,
            pgs_iterations: DEFAULT_PGS_ITERATIONS,
            stabilization_iterations: DEFAULT_STABILIZATION_ITERATIONS,
            prediction_distance: PREDICTION_SPEED * 1e-3,
            gravity: Vector3::new(0.0, 0.0, -9.81),
            ground: Some(0.0),
            grasp_tolerance: 0.01,
            overspeed_factor: 2.0,
            closure_tolerance: 1e-6,
            arm_dynamics_estimate: true,
            mesh_collision: MeshCollision::ConvexHull,
            contacts: ContactSettings::RAPIER,
        }
    }
}

impl WorldSettings {
    /// `dt` finite and > 0, `substeps` and `pgs_iterations` in 1..=1000,
    /// `stabilization_iterations` in 0..=1000, `prediction_distance` > 0, gravity finite, the tolerances and the
    /// overspeed factor > 0, the ground height finite.
    pub(crate) fn validate(&self) -> Result<(), WorldError> {
        if !(self.dt.is_finite() && self.dt > 0.0) {
            return Err(WorldError::InvalidSettings(format!(
                "dt = {} s must be finite and > 0",
                self.dt
            )));
        }
        for (what, v, min) in [
            ("substeps", self.substeps, 1),
            ("pgs_iterations", self.pgs_iterations, 1),
            ("stabilization_iterations", self.stabilization_iterations, 0),
        ] {
            if !(min..=MAX_ITERATIONS).contains(&v) {
                return Err(WorldError::InvalidSettings(format!(
                    "{what} = {v} must be in {min}..={MAX_ITERATIONS}"
                )));
            }
        }
        if !self.gravity.iter().all(|g| g.is_finite()) {
            return Err(WorldError::InvalidSettings("gravity must be finite".into()));
        }
        for (what, v) in [
            ("grasp_tolerance", self.grasp_tolerance),
            ("overspeed_factor", self.overspeed_factor),
            ("closure_tolerance", self.closure_tolerance),
            ("prediction_distance", self.prediction_distance),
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
