//! What a run records, tick by tick: the data model every output stage reads (summary,
//! plots, report, files). Below [`crate::run`], which fills it.
//!
//! Times: a tick `k` covers `[t_k, t_k + dt]`; [`TickInfo::t`] is its end, the time of the
//! recorded simulated state and of the planned state it is compared with. Frames: world,
//! SI units. Grip wrenches: robot on object, world axes, at the grip point (Choi–Lee eq. 1–4).

use loadshare_solver::Infeasibility;
use loadshare_world::Body;
use nalgebra::{Vector3, Vector6};

/// How a run ended.
#[derive(Clone, Debug, PartialEq)]
pub enum RunStatus {
    /// Every tick ran.
    Completed,
    /// The solver found no distribution within the bounds at tick `tick` (and
    /// [`OnInfeasible::Stop`]).
    Infeasible {
        /// Tick index.
        tick: usize,
        /// Time at the start of the tick (s).
        time: f64,
        /// The solver's diagnostic (typed: which robot, joint and bound, with the numbers).
        reason: Infeasibility,
        /// `reason` in words, robots and joints named (`Infeasibility::describe` with the
        /// cell's names, rendered once when the run stopped), with the torque margin's note.
        text: String,
    },
    /// The simulation diverged at tick `tick`.
    Diverged {
        /// Tick index.
        tick: usize,
        /// Time at the end of the failing step (s), as the world reports it.
        time: f64,
        /// What the world reported.
        reason: String,
    },
    /// The run was stopped from outside (SIGINT, SIGTERM) before tick `tick`: every tick before
    /// it ran and is recorded.
    Interrupted {
        /// The first tick not run.
        tick: usize,
        /// Time at the start of that tick (s).
        time: f64,
        /// What stopped it (`SIGINT`, `SIGTERM`).
        reason: String,
    },
}

impl RunStatus {
    /// `completed`, `infeasible`, `diverged` or `interrupted`.
    pub fn name(&self) -> &'static str {
        match self {
            RunStatus::Completed => "completed",
            RunStatus::Infeasible { .. } => "infeasible",
            RunStatus::Diverged { .. } => "diverged",
            RunStatus::Interrupted { .. } => "interrupted",
        }
    }

    /// Where and why a run stopped, `(tick, time (s), reason in words)`; `None` when it
    /// completed.
    pub fn stop(&self) -> Option<(usize, f64, &str)> {
        match self {
            RunStatus::Completed => None,
            RunStatus::Infeasible {
                tick, time, text, ..
            } => Some((*tick, *time, text)),
            RunStatus::Diverged { tick, time, reason }
            | RunStatus::Interrupted { tick, time, reason } => Some((*tick, *time, reason)),
        }
    }
}

/// The internal component of a set of grip wrenches: norms of its stacked force and moment
/// parts, `√Σ|f_int,i|²` (N) and `√Σ|m_int,i|²` (N·m).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct InternalNorms {
    /// Force part (N).
    pub force: f64,
    /// Moment part (N·m).
    pub moment: f64,
}

/// The object's planned and simulated state at one tick (world, centre of mass).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ObjectTick {
    /// Planned position (m).
    pub plan_position: Vector3<f64>,
    /// Planned orientation `[w, x, y, z]`.
    pub plan_quaternion: [f64; 4],
    /// Planned velocity (m/s).
    pub plan_velocity: Vector3<f64>,
    /// Planned angular velocity (rad/s).
    pub plan_angular_velocity: Vector3<f64>,
    /// Planned acceleration (m/s²).
    pub plan_acceleration: Vector3<f64>,
    /// Planned angular acceleration (rad/s²).
    pub plan_angular_acceleration: Vector3<f64>,
    /// Simulated position (m).
    pub sim_position: Vector3<f64>,
    /// Simulated orientation `[w, x, y, z]`.
    pub sim_quaternion: [f64; 4],
    /// Simulated velocity (m/s).
    pub sim_velocity: Vector3<f64>,
    /// Simulated angular velocity (rad/s).
    pub sim_angular_velocity: Vector3<f64>,
    /// |p_sim − p_plan| (m).
    pub position_error: f64,
    /// Angle of R_planᵀ R_sim (rad).
    pub orientation_error: f64,
}

/// One grasp at one tick.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GraspTick {
    /// The share α_i (Choi–Lee eq. 10; for the pseudo-inverse, the share along F).
    pub alpha: f64,
    /// Planned grip wrench (robot on object, world, at the grip point; N, N·m).
    pub planned: Vector6<f64>,
    /// Measured from the grasp joint's impulse.
    pub measured: Vector6<f64>,
    /// Measured from the arm's dynamics.
    pub measured_dynamics: Vector6<f64>,
    /// Grasp closure: position error (m).
    pub closure_distance: f64,
    /// Grasp closure: angle (rad).
    pub closure_angle: f64,
}

/// Per-tick data that is not per robot.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TickInfo {
    /// Time at the end of the tick (s): the time of the recorded state.
    pub t: f64,
    /// Wall time of the load-distribution solve (ns).
    pub solver_ns: u64,
    /// The solver found the tick infeasible (and the pseudo-inverse bridged it).
    pub infeasible: bool,
    /// Joints clamped this tick.
    pub clamps: u32,
    /// Contacts reported this tick.
    pub contacts: u32,
    /// Internal component of the planned grip wrenches, Euclidean definition.
    pub internal_planned_euclidean: InternalNorms,
    /// … of the measured grip wrenches.
    pub internal_measured_euclidean: InternalNorms,
    /// Stiffness-weighted definition (when a contact stiffness is given), planned.
    pub internal_planned_stiffness: Option<InternalNorms>,
    /// … measured.
    pub internal_measured_stiffness: Option<InternalNorms>,
}

/// One robot's joint series, each flattened tick-major (`ticks × n`).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ArmSeries {
    /// Joints.
    pub n: usize,
    /// Simulated q (rad).
    pub q: Vec<f64>,
    /// Simulated q̇ (rad/s).
    pub qd: Vec<f64>,
    /// Planned q at the tick's end.
    pub q_plan: Vec<f64>,
    /// Planned q̇.
    pub qd_plan: Vec<f64>,
    /// Planned q̈.
    pub qdd_plan: Vec<f64>,
    /// Feed-forward torque (N·m).
    pub tau_ff: Vec<f64>,
    /// Feedback torque actually applied (servo; zero on a clamped joint).
    pub tau_fb: Vec<f64>,
    /// Applied torque τ = τ_ff + τ_fb (or the clamped value).
    pub tau: Vec<f64>,
}

impl ArmSeries {
    pub(crate) fn with_capacity(n: usize, ticks: usize) -> Self {
        let v = || Vec::with_capacity(n * ticks);
        Self {
            n,
            q: v(),
            qd: v(),
            q_plan: v(),
            qd_plan: v(),
            qdd_plan: v(),
            tau_ff: v(),
            tau_fb: v(),
            tau: v(),
        }
    }

    /// Row `tick` of a flattened series.
    pub fn row<'a>(&self, series: &'a [f64], tick: usize) -> &'a [f64] {
        &series[tick * self.n..(tick + 1) * self.n]
    }
}

/// A contact seen during the run (first tick it was seen, and how many ticks).
#[derive(Clone, Debug, PartialEq)]
pub struct ContactEvent {
    /// One body.
    pub a: Body,
    /// The other.
    pub b: Body,
    /// `a – b` as the world names them.
    pub pair: String,
    /// First tick.
    pub first_tick: usize,
    /// Ticks with this contact.
    pub ticks: usize,
    /// Deepest penetration seen (m).
    pub max_depth: f64,
}

/// Everything recorded, tick by tick (index = tick; state at the tick's end).
#[derive(Clone, Debug)]
pub struct Records {
    /// Control period (s).
    pub dt: f64,
    /// Robot names.
    pub robots: Vec<String>,
    /// Joint names per robot, model order.
    pub joint_names: Vec<Vec<String>>,
    /// Torque bounds per robot (N·m): lower, upper.
    pub bounds: Vec<(Vec<f64>, Vec<f64>)>,
    /// Per tick.
    pub ticks: Vec<TickInfo>,
    /// The object per tick.
    pub object: Vec<ObjectTick>,
    /// Per robot.
    pub arms: Vec<ArmSeries>,
    /// Per tick, per grasp (robot order): `grasps[tick][robot]` flattened as `tick * l + i`.
    pub grasps: Vec<GraspTick>,
    /// Distinct contacts.
    pub contacts: Vec<ContactEvent>,
    /// Wall time of the simulation loop (s), planning excluded.
    pub wall_time: f64,
    /// Wall time of planning the whole trajectory (s).
    pub plan_time: f64,
    /// World build diagnostics (mesh geometry skipped, …).
    pub diagnostics: Vec<String>,
}

impl Records {
    /// Number of recorded ticks.
    pub fn len(&self) -> usize {
        self.ticks.len()
    }

    /// True when no tick was recorded.
    pub fn is_empty(&self) -> bool {
        self.ticks.is_empty()
    }

    /// Number of grasps (= robots).
    pub fn num_grasps(&self) -> usize {
        self.robots.len()
    }

    /// Grasp `i` at tick `tick`.
    pub fn grasp(&self, tick: usize, i: usize) -> &GraspTick {
        &self.grasps[tick * self.robots.len() + i]
    }
}

/// The result of a run: how it ended and what was recorded.
#[derive(Clone, Debug)]
pub struct RunOutput {
    /// How it ended.
    pub status: RunStatus,
    /// The records up to the end (or the stop).
    pub records: Records,
}
