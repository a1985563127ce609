//! Trajectory planning for a grasped object and the arms holding it: the object's motion from
//! waypoints, and each arm's joint trajectory `(q, q̇, q̈)` that keeps its grip frame on the
//! object.
//!
//! Data flows scenario → **plan** → cell → solver → world: this module uses the dynamics crate
//! and nalgebra only.
//!
//! # Frames and units
//! * **World frame**: the cell's frame (z up). An [`ObjectTrajectory`] and its
//!   [`ObjectSample`]s are in world axes, at the object's centre of mass: position (m),
//!   rotation object → world, velocity (m/s), acceleration (m/s²), angular velocity (rad/s) and
//!   angular acceleration (rad/s²). Time in s.
//! * **Object frame**: rigidly attached to the object, origin at its centre of mass. A grip
//!   frame's pose in it is the constant placement `G = (R_G, r)` (*object ← grip*).
//! * **Base frame of robot i**: the frame the dynamics crate calls "world" for that robot (its
//!   URDF root link); [`ArmPlanner::base`] is the placement *world ← base* (as
//!   `loadshare::cell::CellRobot::base`).
//! * Twists and accelerations are 6-vectors, linear first: `[v; ω]`, `[a; α]`, with `v`, `a`
//!   the velocity and classical acceleration of the grip frame's origin.
//!
//! # Object motion ([`ObjectTrajectory`])
//! Between waypoints `k` and `k+1`, with `τ = (t − t_k)/(t_{k+1} − t_k)` and the quintic time
//! scaling `s(τ) = 10τ³ − 15τ⁴ + 6τ⁵` (zero velocity and acceleration at both ends: the
//! fifth-order polynomial time scaling of Lynch & Park, *Modern Robotics*, 2017, §9.2.2.1):
//! * `p = p_k + s (p_{k+1} − p_k)`, `v = ṡ (p_{k+1} − p_k)`, `a = s̈ (p_{k+1} − p_k)`;
//! * `R = R_k exp(s [θ])` with `θ = log3(R_kᵀ R_{k+1})` (the rotation vector of the relative
//!   rotation in the object's axes at `t_k`: slerp, Shoemake 1985, under the scaling `s`). Then
//!   `Ṙ = R [ṡ θ]`, so the world angular velocity is `ω = R θ ṡ = R_k θ ṡ` (`exp(s[θ]) θ = θ`:
//!   the axis is fixed in the world as well as in the object) and `ω̇ = R_k θ s̈` exactly.
//!
//! A waypoint with a `pivot` `c` makes the segment before it a rigid turn about the rotation's
//! axis through `c` (the motion a waist gives what it holds): `ρ = R R_kᵀ (p_k − c)`,
//! `p = c + ρ`, `v = ω × ρ`, `a = ω̇ × ρ + ω × (ω × ρ)` with the same `R`, `ω`, `ω̇`.
//!
//! Before the first waypoint and after the last the object holds still (zero velocity and
//! acceleration). A single waypoint is a hold.
//!
//! # Grip motion ([`GripMotion`])
//! For a grip at `G = (R_G, r)` on the object at `(p, R, v, ω, a, ω̇)` (world), with `ρ = R r`:
//! `X_grip = (R R_G, p + ρ)`, `v_g = v + ω × ρ`, `ω_g = ω`,
//! `a_g = a + ω̇ × ρ + ω × (ω × ρ)`, `α_g = ω̇` (rigid-body kinematics). In the robot's base
//! frame (fixed in the world): `X_grip^base = X_base⁻¹ X_grip` and every vector rotated by
//! `R_baseᵀ`.
//!
//! # Joint motion ([`ArmPlanner`])
//! `q` by inverse kinematics of the grip frame onto `X_grip^base`; `q̇` and `q̈` from
//! differential kinematics with the grip frame's base-aligned Jacobian `J` (6 × n, at the frame
//! origin, see `loadshare_dynamics::frame_jacobian`): `J q̇ = [v_g; ω_g]` and
//! `J q̈ + J̇ q̇ = [a_g; α_g]` (`J̇ q̇` from `loadshare_dynamics::frame_jdot_qd`).
//! * 6 joints: `q̇ = J⁻¹ [v_g; ω_g]`, `q̈ = J⁻¹ ([a_g; α_g] − J̇ q̇)`, which is the time
//!   derivative of that `q̇`.
//! * Redundant arms (n > 6): the minimum-norm velocity `q̇ = Jᵀ y`, `y = (J Jᵀ)⁻¹ [v_g; ω_g]`
//!   (the weighted pseudo-inverse of `loadshare_dynamics::diffkin` with unit weights), and
//!   `q̈` its **exact time derivative** `q̈ = J̇ᵀ y + Jᵀ ẏ`,
//!   `ẏ = (J Jᵀ)⁻¹ ([a_g; α_g] − J̇ q̇ − J J̇ᵀ y)`. It meets `J q̈ + J̇ q̇ = [a_g; α_g]` like the
//!   minimum-norm acceleration, but stays the derivative of the planned `q̇` in the null space.
//!   Derivation, why not the minimum-norm acceleration, and the column-by-column `J̇`:
//!   `docs/plan.md`.
//!
//! `q` is solved by IK every tick, so it always satisfies the pose; its null-space part is the
//! second-order integral of `q̇` (`docs/plan.md`).
//!
//! [`ArmPlanner::start`] solves the full damped IK (`loadshare_dynamics::inverse_kinematics`)
//! from a seed that picks the solution branch (elbow up or down, …); [`ArmPlanner::step`]
//! predicts `q + q̇ dt + ½ q̈ dt²` from the previous tick and corrects it with undamped Newton
//! iterations `J Δq = e` (`e = [p* − p; log3(R* Rᵀ)]`, `loadshare_dynamics::pose_error`) into
//! preallocated buffers: at 1 kHz the prediction is within ~1e-9 of the solution and one
//! iteration reaches the 1e-10 tolerance. `step` allocates nothing unless the Newton
//! correction fails and it falls back to the damped IK.

use crate::scenario::{ArmSpec, CellSpec, Waypoint, Waypoints};
use loadshare_dynamics::{
    Data, DiffKinError, DimensionError, FrameId, IkError, IkSettings, JointType, Model, Placement,
    ReferenceFrame, clamp_to_limits, exp3, frame_jacobian, frame_jdot_qd, frame_placement,
    inverse_kinematics, jacobian_gram, log3, pose_error, smallest_singular_value,
};
use nalgebra::{DMatrix, DVector, Matrix3, Matrix6, Vector3, Vector6};
use thiserror::Error;

/// What can go wrong while planning. Variants about an arm name the robot; those about a
/// configuration name the time (s) of the object sample.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum PlanError {
    /// A planner setting is unusable.
    #[error("robot `{robot}`: invalid setting: {reason}")]
    InvalidSettings {
        /// Robot name.
        robot: String,
        /// What is wrong.
        reason: &'static str,
    },
    /// The object sample holds a NaN or infinite value (or its time is not finite).
    #[error("robot `{robot}` at t = {t} s: the object sample is not finite")]
    NonFiniteSample {
        /// Robot name.
        robot: String,
        /// Sample time (s).
        t: f64,
    },
    /// The time step of [`ArmPlanner::step`] is not finite.
    #[error("robot `{robot}` at t = {t} s: time step {dt} s is not finite")]
    InvalidTimeStep {
        /// Robot name.
        robot: String,
        /// Sample time (s).
        t: f64,
        /// The time step given (s).
        dt: f64,
    },
    /// [`ArmPlanner::step`] was called before [`ArmPlanner::start`] succeeded.
    #[error("robot `{robot}` at t = {t} s: step before a successful start")]
    NotStarted {
        /// Robot name.
        robot: String,
        /// Sample time (s).
        t: f64,
    },
    /// No joint configuration within the limits puts the grip frame at the planned pose
    /// (inverse kinematics did not converge).
    #[error("robot `{robot}` at t = {t} s: grip pose unreachable")]
    Unreachable {
        /// Robot name.
        robot: String,
        /// Sample time (s).
        t: f64,
        /// The IK failure.
        #[source]
        source: IkError,
    },
    /// The grip frame's Jacobian is (nearly) singular at the solved configuration: the planned
    /// twist cannot be followed.
    #[error("robot `{robot}` at t = {t} s: singular configuration")]
    Singular {
        /// Robot name.
        robot: String,
        /// Sample time (s).
        t: f64,
        /// The differential-kinematics failure (`σ_min` and the threshold).
        #[source]
        source: DiffKinError,
    },
    /// The dynamics crate rejected an input (a `Data`/model mismatch: a bug, not user input).
    #[error("robot `{robot}`: dynamics")]
    Dimension {
        /// Robot name.
        robot: String,
        /// The underlying error.
        #[source]
        source: DimensionError,
    },
}

/// The quintic time scaling `s(τ) = 10τ³ − 15τ⁴ + 6τ⁵` and its derivatives with respect to `τ`:
/// `(s, ds/dτ, d²s/dτ²) = (10τ³ − 15τ⁴ + 6τ⁵, 30τ² − 60τ³ + 30τ⁴, 60τ − 180τ² + 120τ³)`
/// (Lynch & Park §9.2.2.1). `s(0) = 0`, `s(1) = 1`, both derivatives vanish at 0 and 1. Not
/// clamped: meant for `τ ∈ [0, 1]`.
pub fn quintic_scaling(tau: f64) -> (f64, f64, f64) {
    let t2 = tau * tau;
    let t3 = t2 * tau;
    (
        t3 * (10.0 + tau * (-15.0 + 6.0 * tau)),
        t2 * (30.0 + tau * (-60.0 + 30.0 * tau)),
        tau * (60.0 + tau * (-180.0 + 120.0 * tau)),
    )
}

/// The object's state at one time: centre of mass, world axes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ObjectSample {
    /// Time (s).
    pub t: f64,
    /// Centre-of-mass position (m).
    pub position: Vector3<f64>,
    /// Centre-of-mass velocity (m/s).
    pub velocity: Vector3<f64>,
    /// Centre-of-mass acceleration (m/s²).
    pub acceleration: Vector3<f64>,
    /// Orientation, object → world.
    pub rotation: Matrix3<f64>,
    /// Angular velocity (rad/s, world axes).
    pub angular_velocity: Vector3<f64>,
    /// Angular acceleration (rad/s², world axes).
    pub angular_acceleration: Vector3<f64>,
}

impl ObjectSample {
    /// The object at rest at `waypoint`'s pose, at time `t` (s).
    pub fn at_rest(t: f64, waypoint: &Waypoint) -> Self {
        Self {
            t,
            position: waypoint.position,
            velocity: Vector3::zeros(),
            acceleration: Vector3::zeros(),
            rotation: waypoint.rotation,
            angular_velocity: Vector3::zeros(),
            angular_acceleration: Vector3::zeros(),
        }
    }

    /// The object's pose as a placement *world ← object*.
    pub fn placement(&self) -> Placement {
        Placement {
            rotation: self.rotation,
            translation: self.position,
        }
    }

    /// Whether every entry (and the time) is finite.
    pub fn is_finite(&self) -> bool {
        self.t.is_finite()
            && self
                .position
                .iter()
                .chain(self.velocity.iter())
                .chain(self.acceleration.iter())
                .chain(self.rotation.iter())
                .chain(self.angular_velocity.iter())
                .chain(self.angular_acceleration.iter())
                .all(|v| v.is_finite())
    }
}

/// Precomputed constants of the segment from waypoint `k` to `k + 1`.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Segment {
    /// `t_{k+1} − t_k` (s, > 0).
    duration: f64,
    /// `p_{k+1} − p_k` (m, world).
    displacement: Vector3<f64>,
    /// `θ = log3(R_kᵀ R_{k+1})` (rad, object axes at `t_k`).
    theta: Vector3<f64>,
    /// `R_k θ` (rad, world axes): `ω = ṡ R_k θ`.
    theta_world: Vector3<f64>,
    /// A turn about a pivot (the later waypoint's): the pivot `c` and `p_k − c` (world, m).
    pivot: Option<(Vector3<f64>, Vector3<f64>)>,
}

/// The object's trajectory through waypoints: quintic time scaling between consecutive ones,
/// orientation by slerp under the same scaling, holds outside (module docs).
#[derive(Clone, Debug, PartialEq)]
pub struct ObjectTrajectory {
    waypoints: Vec<Waypoint>,
    segments: Vec<Segment>,
}

impl ObjectTrajectory {
    /// The trajectory through `waypoints` (validated by [`Waypoints::new`]). Consecutive
    /// orientations a rotation by π apart have two shortest slerps; `log3` picks one.
    pub fn new(waypoints: &Waypoints) -> Self {
        let waypoints = waypoints.as_slice().to_vec();
        let segments = waypoints
            .windows(2)
            .map(|w| {
                let theta = log3(&w[0].rotation.tr_mul(&w[1].rotation));
                Segment {
                    duration: w[1].t - w[0].t,
                    displacement: w[1].position - w[0].position,
                    theta,
                    theta_world: w[0].rotation * theta,
                    pivot: w[1].pivot.map(|c| (c, w[0].position - c)),
                }
            })
            .collect();
        Self {
            waypoints,
            segments,
        }
    }

    /// The waypoints.
    pub fn waypoints(&self) -> &[Waypoint] {
        &self.waypoints
    }

    /// Time of the first waypoint (s).
    pub fn start(&self) -> f64 {
        self.waypoints[0].t
    }

    /// Time of the last waypoint (s).
    pub fn end(&self) -> f64 {
        self.waypoints[self.waypoints.len() - 1].t
    }

    /// `end() − start()` (s; 0 for a single waypoint).
    pub fn duration(&self) -> f64 {
        self.end() - self.start()
    }

    /// The object's state at time `t` (s): module docs. At a waypoint's time exactly, its
    /// position and rotation are returned bit for bit. Before the first waypoint, and for a
    /// NaN `t`, the object rests at the first; after the last, at the last (`t` is copied into
    /// the sample as given). Allocates nothing.
    pub fn sample(&self, t: f64) -> ObjectSample {
        // Number of waypoints at or before t (0 for NaN: every comparison is false).
        let k = self.waypoints.partition_point(|w| w.t <= t);
        if k == 0 {
            return ObjectSample::at_rest(t, &self.waypoints[0]);
        }
        let Some(seg) = self.segments.get(k - 1) else {
            return ObjectSample::at_rest(t, &self.waypoints[k - 1]);
        };
        let w = &self.waypoints[k - 1];
        let tau = (t - w.t) / seg.duration;
        let (s, ds, dds) = quintic_scaling(tau);
        let sd = ds / seg.duration;
        let sdd = dds / (seg.duration * seg.duration);
        let rotation = w.rotation * exp3(&(seg.theta * s));
        let (omega, omega_dot) = (seg.theta_world * sd, seg.theta_world * sdd);
        let (position, velocity, acceleration) = match seg.pivot {
            None => (
                w.position + seg.displacement * s,
                seg.displacement * sd,
                seg.displacement * sdd,
            ),
            // A rigid turn about the pivot c: ρ = R R_kᵀ (p_k − c), p = c + ρ,
            // v = ω × ρ, a = ω̇ × ρ + ω × (ω × ρ) (module docs).
            Some((c, d)) => {
                let rho = rotation * w.rotation.tr_mul(&d);
                let v = omega.cross(&rho);
                (c + rho, v, omega_dot.cross(&rho) + omega.cross(&v))
            }
        };
        ObjectSample {
            t,
            position,
            velocity,
            acceleration,
            rotation,
            angular_velocity: omega,
            angular_acceleration: omega_dot,
        }
    }
}

/// A frame's planned motion: pose, twist `[v; ω]` and classical acceleration `[a; α]` of its
/// origin (linear first; m, rad, s). The axes are those of the frame the pose is given in
/// (world for [`GripMotion::of_object`], the robot's base after [`GripMotion::in_base`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GripMotion {
    /// Placement of the frame (*reference ← frame*).
    pub pose: Placement,
    /// `[v; ω]` (m/s, rad/s).
    pub twist: Vector6<f64>,
    /// `[a; α]` (m/s², rad/s²).
    pub acceleration: Vector6<f64>,
}

impl GripMotion {
    /// The world motion of a frame at `grip_in_object` (*object ← grip*) on the object in
    /// state `sample`: `X = X_object G`, `v_g = v + ω × ρ`, `a_g = a + ω̇ × ρ + ω × (ω × ρ)`,
    /// `ω_g = ω`, `α_g = ω̇`, with `ρ = R r` (module docs).
    pub fn of_object(sample: &ObjectSample, grip_in_object: &Placement) -> Self {
        let rho = sample.rotation * grip_in_object.translation;
        let w = sample.angular_velocity;
        let wd = sample.angular_acceleration;
        let v = sample.velocity + w.cross(&rho);
        let a = sample.acceleration + wd.cross(&rho) + w.cross(&w.cross(&rho));
        Self {
            pose: sample.placement().compose(grip_in_object),
            twist: stack(&v, &w),
            acceleration: stack(&a, &wd),
        }
    }

    /// The same motion seen from a frame `base` fixed in the world (*world ← base*):
    /// `X_base⁻¹ X`, and both halves of the twist and acceleration rotated by `R_baseᵀ` (the
    /// base does not move, so only the axes change).
    pub fn in_base(&self, base: &Placement) -> Self {
        let rt = |x: &Vector6<f64>| {
            let l = base.rotation.tr_mul(&x.fixed_rows::<3>(0).into_owned());
            let a = base.rotation.tr_mul(&x.fixed_rows::<3>(3).into_owned());
            stack(&l, &a)
        };
        Self {
            pose: base.inverse().compose(&self.pose),
            twist: rt(&self.twist),
            acceleration: rt(&self.acceleration),
        }
    }
}

/// `[a; b]`.
fn stack(a: &Vector3<f64>, b: &Vector3<f64>) -> Vector6<f64> {
    Vector6::new(a.x, a.y, a.z, b.x, b.y, b.z)
}

/// One arm's joint state, model joint order: positions (rad, m), velocities (rad/s, m/s),
/// accelerations (rad/s², m/s²).
#[derive(Clone, Debug, PartialEq)]
pub struct ArmState {
    /// Positions.
    pub q: DVector<f64>,
    /// Velocities.
    pub qd: DVector<f64>,
    /// Accelerations.
    pub qdd: DVector<f64>,
}

impl ArmState {
    fn zeros(n: usize) -> Self {
        Self {
            q: DVector::zeros(n),
            qd: DVector::zeros(n),
            qdd: DVector::zeros(n),
        }
    }
}

/// Settings of an [`ArmPlanner`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ArmSettings {
    /// The damped IK of [`ArmPlanner::start`] (and of the fallback of [`ArmPlanner::step`]).
    /// Default: 2000 iterations, tolerance 1e-10, the dynamics crate's damping and step cap.
    pub ik: IkSettings,
    /// Cap on the Newton iterations of [`ArmPlanner::step`] before it falls back to the damped
    /// IK. Default 8 (one is needed at 1 kHz along smooth trajectories).
    pub step_iterations: usize,
    /// Convergence threshold of the Newton correction on `|[Δp (m); Δθ (rad)]|`. Default 1e-10.
    pub step_tolerance: f64,
    /// `σ_min(J)` below which a configuration is [`PlanError::Singular`]. Joint rates reach
    /// `|twist| / σ_min`, so the default 1e-3 (m or rad per rad) allows ~1000× the grip's
    /// speed before refusing.
    pub singular_threshold: f64,
}

impl Default for ArmSettings {
    fn default() -> Self {
        Self {
            ik: IkSettings {
                max_iterations: 2000,
                tolerance: 1e-10,
                ..IkSettings::default()
            },
            step_iterations: 8,
            step_tolerance: 1e-10,
            singular_threshold: 1e-3,
        }
    }
}

/// Plans one arm's joint trajectory from the object's (module docs). Shares the robot's model
/// with the spec and owns its dynamics workspace; every buffer of [`ArmPlanner::step`] is allocated at construction.
#[derive(Clone, Debug)]
pub struct ArmPlanner {
    /// The arm planned for (name, model, base, grip frame and pose, IK seed).
    arm: ArmSpec,
    data: Data,
    settings: ArmSettings,
    /// The last successful state.
    state: ArmState,
    /// The state being computed (swapped into `state` on success).
    work: ArmState,
    /// Newton step buffer.
    delta: DVector<f64>,
    /// Joints supporting the grip frame, root first.
    chain: Vec<usize>,
    /// `J̇` of the grip frame (6 × n, redundant arms only).
    jdot: DMatrix<f64>,
    started: bool,
    last_iterations: usize,
    fallbacks: usize,
}

impl ArmPlanner {
    /// A planner for `arm` (its model, base, grip frame and pose, IK seed: validated by the
    /// spec), with default [`ArmSettings`].
    pub fn new(arm: &ArmSpec) -> Self {
        let n = arm.model().nv();
        let mut chain: Vec<usize> = arm.model().support(arm.grip_frame()).collect();
        chain.reverse(); // root first
        Self {
            arm: arm.clone(),
            data: Data::new(arm.model()),
            settings: ArmSettings::default(),
            state: ArmState::zeros(n),
            work: ArmState::zeros(n),
            delta: DVector::zeros(n),
            chain,
            jdot: DMatrix::zeros(6, n),
            started: false,
            last_iterations: 0,
            fallbacks: 0,
        }
    }

    /// Replace the settings (validated: finite non-negative tolerances and damping, positive
    /// IK step cap, finite non-negative singularity threshold).
    pub fn with_settings(mut self, settings: ArmSettings) -> Result<Self, PlanError> {
        let bad = |reason| PlanError::InvalidSettings {
            robot: self.arm.name().to_string(),
            reason,
        };
        let ik = &settings.ik;
        if !(ik.damping.is_finite() && ik.damping >= 0.0) {
            return Err(bad("ik.damping must be finite and ≥ 0"));
        }
        if ik.max_step.is_nan() || ik.max_step <= 0.0 {
            return Err(bad("ik.max_step must be > 0"));
        }
        if ik.tolerance.is_nan() || ik.tolerance < 0.0 {
            return Err(bad("ik.tolerance must be ≥ 0"));
        }
        if settings.step_tolerance.is_nan() || settings.step_tolerance < 0.0 {
            return Err(bad("step_tolerance must be ≥ 0"));
        }
        if !(settings.singular_threshold.is_finite() && settings.singular_threshold >= 0.0) {
            return Err(bad("singular_threshold must be finite and ≥ 0"));
        }
        self.settings = settings;
        Ok(self)
    }

    /// Robot name.
    pub fn name(&self) -> &str {
        self.arm.name()
    }

    /// The robot's model.
    pub fn model(&self) -> &Model {
        self.arm.model()
    }

    /// *World ← base* placement.
    pub fn base(&self) -> &Placement {
        self.arm.base()
    }

    /// Index of the grip frame in `model().frames`.
    pub fn grip_frame(&self) -> FrameId {
        self.arm.grip_frame()
    }

    /// *Object ← grip* placement.
    pub fn grip_in_object(&self) -> &Placement {
        self.arm.grip_in_object()
    }

    /// The IK seed of [`ArmPlanner::start`] (model joint order).
    pub fn seed(&self) -> &[f64] {
        self.arm.seed()
    }

    /// The settings.
    pub fn settings(&self) -> &ArmSettings {
        &self.settings
    }

    /// The last planned state, `None` before a successful [`ArmPlanner::start`].
    pub fn state(&self) -> Option<&ArmState> {
        self.started.then_some(&self.state)
    }

    /// Newton iterations the last successful [`ArmPlanner::step`] needed (0 when the
    /// prediction was already within tolerance; the damped IK's iterations are not counted
    /// when it fell back).
    pub fn last_iterations(&self) -> usize {
        self.last_iterations
    }

    /// How many steps so far fell back from the Newton correction to the damped IK.
    pub fn fallbacks(&self) -> usize {
        self.fallbacks
    }

    /// The grip frame's planned motion in this robot's base frame for the object in state
    /// `sample` ([`GripMotion::of_object`] then [`GripMotion::in_base`]).
    pub fn grip_motion(&self, sample: &ObjectSample) -> GripMotion {
        GripMotion::of_object(sample, self.arm.grip_in_object()).in_base(self.arm.base())
    }

    /// The state at the trajectory's first sample: damped IK from the seed, then `q̇`, `q̈`
    /// (module docs). May be called again to restart.
    pub fn start(&mut self, sample: &ObjectSample) -> Result<ArmState, PlanError> {
        self.check_sample(sample)?;
        let motion = self.grip_motion(sample);
        let q = inverse_kinematics(
            self.arm.model(),
            &mut self.data,
            self.arm.grip_frame(),
            &motion.pose,
            self.arm.seed(),
            &self.settings.ik,
        )
        .map_err(|source| self.unreachable(sample.t, source))?;
        self.work.q.copy_from(&q);
        self.jacobian_at_work_q()?;
        self.differential(&motion, sample.t)?;
        std::mem::swap(&mut self.state, &mut self.work);
        self.started = true;
        self.last_iterations = 0;
        Ok(self.state.clone())
    }

    /// The state at the next sample, `dt` (s) after the previous one (used only to predict
    /// the IK start `q + q̇ dt + ½ q̈ dt²`; the result is the IK solution whatever `dt`).
    /// Newton corrections `J Δq = e` (minimum-norm for redundant arms, clamped into the joint
    /// limits) until `|e| ≤ step_tolerance`; if `step_iterations` do not suffice, the damped IK
    /// from the prediction. Then `q̇`, `q̈`. Allocates nothing unless it falls back. On error
    /// the previous state is kept.
    pub fn step(&mut self, sample: &ObjectSample, dt: f64) -> Result<&ArmState, PlanError> {
        if !self.started {
            return Err(PlanError::NotStarted {
                robot: self.arm.name().to_string(),
                t: sample.t,
            });
        }
        self.check_sample(sample)?;
        if !dt.is_finite() {
            return Err(PlanError::InvalidTimeStep {
                robot: self.arm.name().to_string(),
                t: sample.t,
                dt,
            });
        }
        let motion = self.grip_motion(sample);
        let h = 0.5 * dt * dt;
        for k in 0..self.arm.model().nv() {
            self.work.q[k] = self.state.q[k] + dt * self.state.qd[k] + h * self.state.qdd[k];
        }
        clamp_to_limits(self.arm.model(), self.work.q.as_mut_slice());
        match self.newton(&motion.pose)? {
            Some(iterations) => self.last_iterations = iterations,
            None => {
                let q = inverse_kinematics(
                    self.arm.model(),
                    &mut self.data,
                    self.arm.grip_frame(),
                    &motion.pose,
                    self.work.q.as_slice(),
                    &self.settings.ik,
                )
                .map_err(|source| self.unreachable(sample.t, source))?;
                self.work.q.copy_from(&q);
                self.jacobian_at_work_q()?;
                self.fallbacks += 1;
                self.last_iterations = self.settings.step_iterations;
            }
        }
        self.differential(&motion, sample.t)?;
        std::mem::swap(&mut self.state, &mut self.work);
        Ok(&self.state)
    }

    fn check_sample(&self, sample: &ObjectSample) -> Result<(), PlanError> {
        check_sample(self.arm.name(), sample)
    }

    fn unreachable(&self, t: f64, source: IkError) -> PlanError {
        PlanError::Unreachable {
            robot: self.arm.name().to_string(),
            t,
            source,
        }
    }

    fn dimension(&self, source: DimensionError) -> PlanError {
        PlanError::Dimension {
            robot: self.arm.name().to_string(),
            source,
        }
    }

    /// The grip Jacobian at `work.q` into `data.jacobian`.
    fn jacobian_at_work_q(&mut self) -> Result<(), PlanError> {
        frame_jacobian(
            self.arm.model(),
            &mut self.data,
            self.work.q.as_slice(),
            self.arm.grip_frame(),
            None,
            ReferenceFrame::LocalWorldAligned,
        )
        .map(|_| ())
        .map_err(|e| self.dimension(e))
    }

    /// Newton iterations on `work.q` towards `target` (base frame). `Some(iterations)` on
    /// convergence, with the Jacobian at the final `work.q` left in `data.jacobian`; `None`
    /// when `step_iterations` did not suffice (or a step could not be solved).
    ///
    /// The rotational rows use `J_ω` rather than the IK's `J_r⁻¹(e_R) J_ω`: the two differ by
    /// `O(|e_R|)`, which only adds an `O(|e|²)` term to the step, so the iteration stays
    /// quadratically convergent from a prediction ~1e-9 away.
    fn newton(&mut self, target: &Placement) -> Result<Option<usize>, PlanError> {
        let mut iterations = 0;
        loop {
            self.jacobian_at_work_q()?;
            let x = frame_placement(self.arm.model(), &self.data, self.arm.grip_frame())
                .map_err(|e| self.dimension(e))?;
            let e = pose_error(target, &x);
            let residual = e.norm();
            if residual <= self.settings.step_tolerance {
                return Ok(Some(iterations));
            }
            if iterations == self.settings.step_iterations
                || !residual.is_finite()
                || !min_norm_solve(&self.data.jacobian, &e, &mut self.delta)
            {
                return Ok(None);
            }
            self.work.q += &self.delta;
            clamp_to_limits(self.arm.model(), self.work.q.as_mut_slice());
            iterations += 1;
        }
    }

    /// `q̇` and `q̈` at `work.q` for `motion` (base frame), with the grip Jacobian at `work.q`
    /// already in `data.jacobian`: the singularity check, then module docs (6 joints by LU,
    /// redundant arms by the Gram matrix `J Jᵀ` and the exact derivative of `q̇ = Jᵀ y`).
    fn differential(&mut self, motion: &GripMotion, t: f64) -> Result<(), PlanError> {
        let n = self.arm.model().nv();
        let j = &self.data.jacobian;
        let gram = jacobian_gram(j, None);
        // σ_min(J) ≥ threshold ⇔ J Jᵀ − threshold² 1 is positive semi-definite: one 6 × 6
        // Cholesky (~0.1 µs) instead of the eigen-decomposition of `smallest_singular_value`
        // (~1.5 µs), which is run only when the factorisation fails, to decide the borderline
        // (the two agree up to rounding, ε‖J‖² ≪ threshold²) and to report σ_min. A NaN entry
        // is refused as well (never expected: the inputs are checked finite).
        let threshold = self.settings.singular_threshold;
        let regular = gram.iter().all(|v| v.is_finite())
            && (gram - Matrix6::identity() * (threshold * threshold))
                .cholesky()
                .is_some();
        if !regular {
            let sigma_min = smallest_singular_value(j);
            if sigma_min.is_nan() || sigma_min < threshold {
                return Err(self.singular(t, sigma_min));
            }
        }
        if n == 6 {
            if !min_norm_solve(&self.data.jacobian, &motion.twist, &mut self.work.qd) {
                return Err(self.singular_now(t));
            }
            let rhs = motion.acceleration - self.drift()?;
            if !min_norm_solve(&self.data.jacobian, &rhs, &mut self.work.qdd) {
                return Err(self.singular_now(t));
            }
            return Ok(());
        }
        // n > 6 (n < 6 has σ_min = 0 and was refused above unless the threshold is 0).
        let Some(chol) = gram.cholesky().filter(|_| n > 6) else {
            return Err(self.singular_now(t));
        };
        let y = chol.solve(&motion.twist);
        for c in 0..n {
            self.work.qd[c] = j.fixed_view::<6, 1>(0, c).dot(&y);
        }
        let drift = self.drift()?;
        jacobian_derivative(
            self.arm.model(),
            &self.data,
            self.arm.grip_frame(),
            &self.chain,
            self.work.qd.as_slice(),
            &mut self.jdot,
        )
        .map_err(|e| self.dimension(e))?;
        // q̈ ← J̇ᵀ y first, then J (J̇ᵀ y) for ẏ's right-hand side.
        let j = &self.data.jacobian;
        let mut j_jdt_y = Vector6::zeros();
        for c in 0..n {
            let v = self.jdot.fixed_view::<6, 1>(0, c).dot(&y);
            self.work.qdd[c] = v;
            j_jdt_y += j.fixed_view::<6, 1>(0, c) * v;
        }
        let y_dot = chol.solve(&(motion.acceleration - drift - j_jdt_y));
        for c in 0..n {
            self.work.qdd[c] += j.fixed_view::<6, 1>(0, c).dot(&y_dot);
        }
        Ok(())
    }

    /// `J̇ q̇` of the grip frame at `(work.q, work.qd)` (base axes). `frame_jdot_qd` rewrites
    /// the supporting joints' placements (same `q`, same values) and velocities, not
    /// `data.jacobian`.
    fn drift(&mut self) -> Result<Vector6<f64>, PlanError> {
        frame_jdot_qd(
            self.arm.model(),
            &mut self.data,
            self.work.q.as_slice(),
            self.work.qd.as_slice(),
            self.arm.grip_frame(),
        )
        .map_err(|e| self.dimension(e))
    }

    /// [`PlanError::Singular`] with `σ_min` of the Jacobian in `data.jacobian`.
    fn singular_now(&self, t: f64) -> PlanError {
        self.singular(t, smallest_singular_value(&self.data.jacobian))
    }

    fn singular(&self, t: f64, sigma_min: f64) -> PlanError {
        PlanError::Singular {
            robot: self.arm.name().to_string(),
            t,
            source: DiffKinError::Singular {
                frame: self.arm.model().frames[self.arm.grip_frame().index()]
                    .name
                    .clone(),
                sigma_min,
                threshold: self.settings.singular_threshold,
            },
        }
    }
}

/// [`PlanError::NonFiniteSample`] for robot `robot` unless every number of `sample` is finite.
fn check_sample(robot: &str, sample: &ObjectSample) -> Result<(), PlanError> {
    if sample.is_finite() {
        Ok(())
    } else {
        Err(PlanError::NonFiniteSample {
            robot: robot.to_string(),
            t: sample.t,
        })
    }
}

/// `J̇` (6 × n, world-aligned at the frame origin, linear rows first) of frame `frame` at
/// velocity `qd`, from the supporting joints' placements of the last `frame_jacobian` (or
/// `frame_jdot_qd`) at the same `q`; `chain` lists those joints root first. Columns of joints
/// not supporting the frame are zero. Formula in the module docs.
fn jacobian_derivative(
    model: &Model,
    data: &Data,
    frame: FrameId,
    chain: &[usize],
    qd: &[f64],
    out: &mut DMatrix<f64>,
) -> Result<(), DimensionError> {
    let p = frame_placement(model, data, frame)?.translation;
    // ṗ = Σ over the chain of the linear Jacobian columns times q̇.
    let mut p_dot = Vector3::zeros();
    for &k in chain {
        let x = &data.world_from_joint[k];
        let a = x.rotation * model.joints[k].axis.vector();
        p_dot += match model.joints[k].joint_type {
            JointType::Prismatic => a * qd[k],
            _ => a.cross(&(p - x.translation)) * qd[k],
        };
    }
    out.fill(0.0);
    // Angular velocity of the body carrying the current axis, and the velocity of the
    // previous joint origin (as a point of that body).
    let mut w = Vector3::zeros();
    let mut previous: Option<(Vector3<f64>, Vector3<f64>)> = None;
    for &k in chain {
        let x = &data.world_from_joint[k];
        let joint = &model.joints[k];
        let a = x.rotation * joint.axis.vector();
        let o = x.translation;
        let mut o_dot = match previous {
            Some((o_prev, v_prev)) => v_prev + w.cross(&(o - o_prev)),
            None => Vector3::zeros(),
        };
        let a_dot = w.cross(&a);
        let (lin, ang) = match joint.joint_type {
            JointType::Prismatic => {
                o_dot += a * qd[k];
                (a_dot, Vector3::zeros())
            }
            _ => {
                let lin = a_dot.cross(&(p - o)) + a.cross(&(p_dot - o_dot));
                w += a * qd[k];
                (lin, a_dot)
            }
        };
        let mut col = out.column_mut(k);
        col[0] = lin.x;
        col[1] = lin.y;
        col[2] = lin.z;
        col[3] = ang.x;
        col[4] = ang.y;
        col[5] = ang.z;
        previous = Some((o, o_dot));
    }
    Ok(())
}

/// `x = J⁻¹ b` for a 6 × 6 `J` (LU with partial pivoting), `x = Jᵀ (J Jᵀ)⁻¹ b` for n > 6
/// (Cholesky of the 6 × 6 Gram matrix): the minimum-norm solution of `J x = b`, the unit-weight
/// case of `loadshare_dynamics::diffkin`'s weighted pseudo-inverse, without its allocations.
/// Writes `out` (length n); `false` when the system cannot be solved (n < 6, or singular).
fn min_norm_solve(j: &DMatrix<f64>, b: &Vector6<f64>, out: &mut DVector<f64>) -> bool {
    let n = j.ncols();
    if j.nrows() != 6 || n < 6 || out.len() != n {
        return false;
    }
    if n == 6 {
        let m = Matrix6::from_iterator(j.iter().copied());
        return match m.lu().solve(b) {
            Some(x) => {
                out.as_mut_slice().copy_from_slice(x.as_slice());
                x.iter().all(|v| v.is_finite())
            }
            None => false,
        };
    }
    let Some(ch) = jacobian_gram(j, None).cholesky() else {
        return false;
    };
    let y = ch.solve(b);
    for c in 0..n {
        out[c] = j.fixed_view::<6, 1>(0, c).dot(&y);
    }
    true
}

/// Plans the joint trajectory of a robot with several grips (a dual-arm robot in one URDF:
/// the torso joints move every grip) so that **all** its grips stay on the object: the grips'
/// equations stacked into one system (issue #15). With `m` grips, `J` is the `6m × n`
/// stack of the grips' base-aligned Jacobians (linear rows first per grip), `V`, `A` the
/// stacked grip twists and accelerations, `J̇ q̇` the stacked drifts:
/// * `q`: Levenberg–Marquardt on the stacked pose errors `e = [e_1; …; e_m]` at
///   [`MultiGripPlanner::start`] (damping adapted so that each accepted step lowers `|e|`), then
///   undamped Gauss–Newton corrections from the prediction `q + q̇ dt + ½ q̈ dt²` at each
///   [`MultiGripPlanner::step`];
/// * `q̇ = J⁺ V`, `q̈` the exact time derivative of `q̇ = Jᵀ y`, `y = (J Jᵀ)⁻¹ V` when
///   `n ≥ 6m` (redundancy resolved at minimum norm, as for the 7-DoF arms: module docs), or
///   `q̈ = J⁺ (A − J̇ q̇)` when `n < 6m` (an over-constrained robot: the object's path must then
///   be one its grips can follow together, which the residual checks).
///
/// A configuration with `σ_min(J) < singular_threshold` (the smallest of the `min(6m, n)`
/// singular values) is [`PlanError::Singular`], naming the robot and its first grip frame.
/// Unlike [`ArmPlanner::step`], a step allocates (the stacked system is sized at run time):
/// the plan is made before the run, off the control loop.
#[derive(Clone, Debug)]
pub struct MultiGripPlanner {
    arm: ArmSpec,
    data: Data,
    settings: ArmSettings,
    state: ArmState,
    started: bool,
    /// Joints supporting each grip frame, root first.
    chains: Vec<Vec<usize>>,
}

impl MultiGripPlanner {
    /// A planner for `arm` (any number of grips, at least one), default [`ArmSettings`].
    pub fn new(arm: &ArmSpec) -> Self {
        let chains = arm
            .grips()
            .iter()
            .map(|g| {
                let mut c: Vec<usize> = arm.model().support(g.frame()).collect();
                c.reverse();
                c
            })
            .collect();
        Self {
            arm: arm.clone(),
            data: Data::new(arm.model()),
            settings: ArmSettings::default(),
            state: ArmState::zeros(arm.dof()),
            started: false,
            chains,
        }
    }

    /// The stacked grip motions (base frame) for the object in state `sample`.
    fn motions(&self, sample: &ObjectSample) -> Vec<GripMotion> {
        self.arm
            .grips()
            .iter()
            .map(|g| GripMotion::of_object(sample, g.grip_in_object()).in_base(self.arm.base()))
            .collect()
    }

    /// Stacked Jacobian (6m × n) and stacked pose errors at `q` for `motions`.
    fn jacobian_and_error(
        &mut self,
        q: &DVector<f64>,
        motions: &[GripMotion],
    ) -> Result<(DMatrix<f64>, DVector<f64>), PlanError> {
        let (m, n) = (motions.len(), self.arm.dof());
        let mut j = DMatrix::zeros(6 * m, n);
        let mut e = DVector::zeros(6 * m);
        let robot = self.arm.name();
        let dim = |source| PlanError::Dimension {
            robot: robot.to_string(),
            source,
        };
        for (k, (g, motion)) in self.arm.grips().iter().zip(motions).enumerate() {
            frame_jacobian(
                self.arm.model(),
                &mut self.data,
                q.as_slice(),
                g.frame(),
                None,
                ReferenceFrame::LocalWorldAligned,
            )
            .map_err(dim)?;
            j.view_mut((6 * k, 0), (6, n))
                .copy_from(&self.data.jacobian);
            let x = frame_placement(self.arm.model(), &self.data, g.frame()).map_err(dim)?;
            e.rows_mut(6 * k, 6)
                .copy_from(&pose_error(&motion.pose, &x));
        }
        Ok((j, e))
    }

    /// The minimum-norm (n ≥ rows) or least-squares (n < rows) solution of `J x = b`.
    fn solve(j: &DMatrix<f64>, b: &DVector<f64>) -> Option<DVector<f64>> {
        let svd = j.clone().svd(true, true);
        let x = svd.solve(b, 1e-12 * svd.singular_values.max()).ok()?;
        x.iter().all(|v| v.is_finite()).then_some(x)
    }

    /// Levenberg–Marquardt (`start`) or Gauss–Newton (`step`, `damped = false`) on the stacked
    /// pose errors from `q`, clamped into the joint limits: the converged `q` and the
    /// iterations, or the residual `|e|` where it stopped.
    fn converge(
        &mut self,
        mut q: DVector<f64>,
        motions: &[GripMotion],
        damped: bool,
    ) -> Result<Result<(DVector<f64>, usize), f64>, PlanError> {
        let max = if damped {
            self.settings.ik.max_iterations
        } else {
            self.settings.step_iterations
        };
        let tol = self.settings.step_tolerance.max(self.settings.ik.tolerance);
        let (mut j, mut e) = self.jacobian_and_error(&q, motions)?;
        let mut lambda: f64 = 1e-2;
        for it in 0..=max {
            let r = e.norm();
            if r <= tol {
                return Ok(Ok((q, it)));
            }
            if it == max || !r.is_finite() {
                break;
            }
            let step = if damped {
                // (Jᵀ J + λ² 1) Δq = Jᵀ e.
                let mut a = j.transpose() * &j;
                for d in 0..a.nrows() {
                    a[(d, d)] += lambda * lambda;
                }
                match a.cholesky() {
                    Some(ch) => ch.solve(&(j.transpose() * &e)),
                    None => break,
                }
            } else {
                match Self::solve(&j, &e) {
                    Some(x) => x,
                    None => break,
                }
            };
            let mut trial = &q + &step;
            // A step of at most `max_step` (∞-norm).
            let big = step.amax();
            if damped && big > self.settings.ik.max_step {
                trial = &q + step * (self.settings.ik.max_step / big);
            }
            clamp_to_limits(self.arm.model(), trial.as_mut_slice());
            let (jt, et) = self.jacobian_and_error(&trial, motions)?;
            if !damped || et.norm() < r {
                q = trial;
                j = jt;
                e = et;
                lambda = (lambda * 0.5).max(1e-9);
            } else {
                lambda = (lambda * 4.0).min(1e6);
            }
        }
        Ok(Err(e.norm()))
    }

    /// `q̇`, `q̈` at `q` (the class docs), checking the singularity threshold.
    fn differential(
        &mut self,
        q: &DVector<f64>,
        motions: &[GripMotion],
        t: f64,
    ) -> Result<ArmState, PlanError> {
        let (m, n) = (motions.len(), self.arm.dof());
        let (j, _) = self.jacobian_and_error(q, motions)?;
        let sv = j.clone().svd(false, false).singular_values;
        let sigma_min = sv.iter().copied().fold(f64::INFINITY, f64::min);
        if sigma_min.is_nan() || sigma_min < self.settings.singular_threshold {
            return Err(self.singular(t, sigma_min));
        }
        let mut twist = DVector::zeros(6 * m);
        let mut accel = DVector::zeros(6 * m);
        for (k, motion) in motions.iter().enumerate() {
            twist.rows_mut(6 * k, 6).copy_from(&motion.twist);
            accel.rows_mut(6 * k, 6).copy_from(&motion.acceleration);
        }
        let qd = Self::solve(&j, &twist).ok_or_else(|| self.singular(t, sigma_min))?;
        let mut drift = DVector::zeros(6 * m);
        let mut jdot = DMatrix::zeros(6 * m, n);
        let mut one = DMatrix::zeros(6, n);
        let robot = self.arm.name();
        let dim = |source| PlanError::Dimension {
            robot: robot.to_string(),
            source,
        };
        for (k, g) in self.arm.grips().iter().enumerate() {
            let d = frame_jdot_qd(
                self.arm.model(),
                &mut self.data,
                q.as_slice(),
                qd.as_slice(),
                g.frame(),
            )
            .map_err(dim)?;
            drift.rows_mut(6 * k, 6).copy_from(&d);
            jacobian_derivative(
                self.arm.model(),
                &self.data,
                g.frame(),
                &self.chains[k],
                qd.as_slice(),
                &mut one,
            )
            .map_err(dim)?;
            jdot.view_mut((6 * k, 0), (6, n)).copy_from(&one);
        }
        let qdd = if n > 6 * m {
            // q̇ = Jᵀ y ⇒ q̈ = J̇ᵀ y + Jᵀ ẏ, (J Jᵀ) ẏ = A − J̇ q̇ − J J̇ᵀ y.
            let gram = &j * j.transpose();
            let ch = gram.cholesky().ok_or_else(|| self.singular(t, sigma_min))?;
            let y = ch.solve(&twist);
            let jdt_y = jdot.transpose() * &y;
            let y_dot = ch.solve(&(&accel - &drift - &j * &jdt_y));
            jdt_y + j.transpose() * y_dot
        } else {
            Self::solve(&j, &(&accel - &drift)).ok_or_else(|| self.singular(t, sigma_min))?
        };
        Ok(ArmState {
            q: q.clone(),
            qd,
            qdd,
        })
    }

    /// The state at the trajectory's first sample (damped stacked IK from the seed).
    pub fn start(&mut self, sample: &ObjectSample) -> Result<ArmState, PlanError> {
        self.check_sample(sample)?;
        let motions = self.motions(sample);
        let mut q0 = DVector::from_column_slice(self.arm.seed());
        clamp_to_limits(self.arm.model(), q0.as_mut_slice());
        let q = match self.converge(q0, &motions, true)? {
            Ok((q, _)) => q,
            Err(residual) => return Err(self.unreachable(sample, residual)),
        };
        self.state = self.differential(&q, &motions, sample.t)?;
        self.started = true;
        Ok(self.state.clone())
    }

    /// The state at the next sample, `dt` (s) after the previous one: Gauss–Newton from the
    /// prediction, the damped IK if it does not converge, then `q̇`, `q̈`.
    pub fn step(&mut self, sample: &ObjectSample, dt: f64) -> Result<&ArmState, PlanError> {
        if !self.started {
            return Err(PlanError::NotStarted {
                robot: self.arm.name().to_string(),
                t: sample.t,
            });
        }
        self.check_sample(sample)?;
        let motions = self.motions(sample);
        let h = 0.5 * dt * dt;
        let mut q = &self.state.q + &self.state.qd * dt + &self.state.qdd * h;
        clamp_to_limits(self.arm.model(), q.as_mut_slice());
        let q = match self.converge(q.clone(), &motions, false)? {
            Ok((q, _)) => q,
            Err(_) => match self.converge(q, &motions, true)? {
                Ok((q, _)) => q,
                Err(residual) => return Err(self.unreachable(sample, residual)),
            },
        };
        self.state = self.differential(&q, &motions, sample.t)?;
        Ok(&self.state)
    }

    fn check_sample(&self, sample: &ObjectSample) -> Result<(), PlanError> {
        check_sample(self.arm.name(), sample)
    }

    /// The stacked IK did not reach the grips' poses: `residual` is `|e|` of the stacked
    /// pose errors where it stopped; the frame named is every grip frame, `a + b`.
    fn unreachable(&self, sample: &ObjectSample, residual: f64) -> PlanError {
        let frames: Vec<&str> = self.arm.grips().iter().map(|g| g.frame_name()).collect();
        PlanError::Unreachable {
            robot: self.arm.name().to_string(),
            t: sample.t,
            source: IkError::NotConverged {
                frame: frames.join(" + "),
                iterations: self.settings.ik.max_iterations,
                residual,
            },
        }
    }

    fn singular(&self, t: f64, sigma_min: f64) -> PlanError {
        PlanError::Singular {
            robot: self.arm.name().to_string(),
            t,
            source: DiffKinError::Singular {
                frame: self
                    .arm
                    .grips()
                    .iter()
                    .map(|g| g.frame_name())
                    .collect::<Vec<_>>()
                    .join(" + "),
                sigma_min,
                threshold: self.settings.singular_threshold,
            },
        }
    }
}

/// The planner of one robot: one grip ([`ArmPlanner`], allocation-free steps) or several
/// ([`MultiGripPlanner`]).
#[derive(Clone, Debug)]
enum RobotPlanner {
    One(ArmPlanner),
    Several(MultiGripPlanner),
}

impl RobotPlanner {
    fn new(arm: &ArmSpec) -> Self {
        if arm.grips().len() == 1 {
            RobotPlanner::One(ArmPlanner::new(arm))
        } else {
            RobotPlanner::Several(MultiGripPlanner::new(arm))
        }
    }

    fn start(&mut self, s: &ObjectSample) -> Result<ArmState, PlanError> {
        match self {
            RobotPlanner::One(p) => p.start(s),
            RobotPlanner::Several(p) => p.start(s),
        }
    }

    fn step(&mut self, s: &ObjectSample, dt: f64) -> Result<&ArmState, PlanError> {
        match self {
            RobotPlanner::One(p) => p.step(s, dt),
            RobotPlanner::Several(p) => p.step(s, dt),
        }
    }
}

/// One arm's planned joint trajectory at every tick `k = 0..=ticks`: `q`, `q̇`, `q̈` (model
/// joint order; rad, m, s) flattened tick-major.
#[derive(Clone, Debug, PartialEq)]
pub struct ArmPlan {
    n: usize,
    q: Vec<f64>,
    qd: Vec<f64>,
    qdd: Vec<f64>,
}

impl ArmPlan {
    /// Joints.
    pub fn dof(&self) -> usize {
        self.n
    }

    /// Planned `q` at tick `k` (time `t_0 + k dt`).
    pub fn q(&self, k: usize) -> &[f64] {
        &self.q[k * self.n..(k + 1) * self.n]
    }

    /// Planned `q̇` at tick `k`.
    pub fn qd(&self, k: usize) -> &[f64] {
        &self.qd[k * self.n..(k + 1) * self.n]
    }

    /// Planned `q̈` at tick `k`.
    pub fn qdd(&self, k: usize) -> &[f64] {
        &self.qdd[k * self.n..(k + 1) * self.n]
    }
}

/// The whole run planned before it starts (planning does not depend on the simulation, and an
/// unreachable pose is then an input error, not a half-run): the object's trajectory sampled
/// at every tick `t_k = t_0 + k dt`, `k = 0..=ticks`, and every arm's joint trajectory there
/// ([`ArmPlanner::start`] at `t_0`, then [`ArmPlanner::step`]).
#[derive(Clone, Debug)]
pub struct Plan {
    trajectory: ObjectTrajectory,
    dt: f64,
    samples: Vec<ObjectSample>,
    arms: Vec<ArmPlan>,
}

impl Plan {
    /// Plans `spec`'s trajectory for its [`CellSpec::ticks`] ticks.
    pub fn new(spec: &CellSpec) -> Result<Self, PlanError> {
        let trajectory = ObjectTrajectory::new(spec.waypoints());
        let (ticks, dt, t0) = (spec.ticks(), spec.dt(), trajectory.start());
        let mut planners: Vec<RobotPlanner> = spec.arms().iter().map(RobotPlanner::new).collect();
        let mut arms: Vec<ArmPlan> = spec
            .arms()
            .iter()
            .map(|a| {
                let v = || Vec::with_capacity((ticks + 1) * a.dof());
                ArmPlan {
                    n: a.dof(),
                    q: v(),
                    qd: v(),
                    qdd: v(),
                }
            })
            .collect();
        let mut samples = Vec::with_capacity(ticks + 1);
        for k in 0..=ticks {
            let s = trajectory.sample(t0 + k as f64 * dt);
            for (planner, arm) in planners.iter_mut().zip(&mut arms) {
                let first;
                let st = if k == 0 {
                    first = planner.start(&s)?;
                    &first
                } else {
                    planner.step(&s, dt)?
                };
                arm.q.extend_from_slice(st.q.as_slice());
                arm.qd.extend_from_slice(st.qd.as_slice());
                arm.qdd.extend_from_slice(st.qdd.as_slice());
            }
            samples.push(s);
        }
        Ok(Self {
            trajectory,
            dt,
            samples,
            arms,
        })
    }

    /// The object's trajectory.
    pub fn trajectory(&self) -> &ObjectTrajectory {
        &self.trajectory
    }

    /// Ticks planned (samples − 1).
    pub fn ticks(&self) -> usize {
        self.samples.len() - 1
    }

    /// Control period (s).
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// The object at tick `k` (time `t_0 + k dt`).
    pub fn sample(&self, k: usize) -> &ObjectSample {
        &self.samples[k]
    }

    /// Arm `i`'s joint trajectory (spec order).
    pub fn arm(&self, i: usize) -> &ArmPlan {
        &self.arms[i]
    }

    /// Every arm's joint trajectory (spec order).
    pub fn arms(&self) -> &[ArmPlan] {
        &self.arms
    }
}
