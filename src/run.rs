//! The closed-loop run: the planned torques carry the object in a Rapier world.
//!
//! Per control tick `k` (period `dt`, times `t_k = k dt`):
//! 1. **plan** ([`crate::plan`]): the object's state and every arm's `q, q̇, q̈` at `t_{k+1}`
//!    (the whole trajectory is planned before the simulation starts: planning does not depend
//!    on it, and an unreachable pose is then an input error, not a half-run);
//! 2. **cell → solver** ([`crate::cell`], `loadshare-solver`): the Choi–Lee problem at the
//!    step's midpoint `t_k + dt/2` (Rapier's step is semi-implicit Euler: the torque acts over
//!    `[t_k, t_{k+1}]`; the arm states are the mean of the planned states at `t_k` and
//!    `t_{k+1}`, the object's state is sampled there exactly) → the feed-forward `τ_ff` and
//!    each grasp's share `α_i` and planned grip wrench `F_i`;
//! 3. **feedback**: Rapier's implicit joint servo towards `q_plan(t_{k+1})`, `q̇_plan(t_{k+1})`
//!    with gains `k_p`, `k_d` (`loadshare_world::World::set_servo`): `τ_fb = k_p (q_plan − q⁺) +
//!    k_d (q̇_plan − q̇⁺)`; `τ = τ_ff + τ_fb` must stay within the torque bounds: when the
//!    predicted `τ_ff + k_p (q_plan − q − dt q̇) + k_d (q̇_plan − q̇)` leaves them, that joint's
//!    servo is switched off for the tick and the clamped prediction is applied as a plain
//!    torque (a real actuator saturates); each such joint-tick is a **clamp**;
//! 4. **world**: one Rapier step; then the measurements of `loadshare-world` are recorded
//!    ([`Records`]).
//!
//! A tick the solver calls infeasible stops the run ([`OnInfeasible::Stop`], with the solver's
//! diagnostic naming robot and joint) or is bridged by the weighted pseudo-inverse distribution
//! clamped to the bounds ([`OnInfeasible::PseudoInverse`], counted). A diverging simulation
//! (non-finite state, an opened grasp, a joint beyond its speed limit) stops the run with the
//! tick named. Both are a [`RunStatus`], not an error: everything recorded up to the stop is
//! returned.
//!
//! Frames and units: world frame, SI. Grip wrenches: robot on object, world axes, at the grip
//! point (Choi–Lee eq. 1–4).

use std::time::Instant;

use loadshare_solver::{
    ClarabelSettings, GraspMatrix, InternalForceProjector, LoadMethod, LoadOutcome, LoadProblem,
    LoadSolver, ObjectState, SolverError, solve_with_method,
};
use loadshare_world::{
    Body, GraspMeasurement, GraspSpec, Object, RobotSpec, World, WorldBuilder, WorldError,
    WorldSettings,
};
use nalgebra::{DMatrix, DVector, Matrix3, Vector3, Vector6};
use thiserror::Error;

use crate::cell::{CellError, CellRobot, CooperativeCell, JointState};
use crate::plan::{ArmPlanner, ObjectTrajectory, PlanError};
use crate::scenario::{MAX_TICKS, OnInfeasible, RunConfig};

/// Why a run could not start (bad input: exit status 2 in the CLI).
#[derive(Debug, Error)]
pub enum RunError {
    /// A setting is unusable.
    #[error("run settings: {0}")]
    Config(String),
    /// The trajectory cannot be planned (unreachable pose, singularity: robot and time named).
    #[error(transparent)]
    Plan(#[from] PlanError),
    /// The cell bridge rejected a robot.
    #[error(transparent)]
    Cell(#[from] CellError),
    /// The world could not be built (grasp not closed, overlap at t = 0, …).
    #[error(transparent)]
    World(#[from] WorldError),
    /// The solver rejected the problem at t = 0 (not an infeasibility: an invalid input).
    #[error(transparent)]
    Solver(#[from] SolverError),
}

/// Ticks whose records are reserved up front (longer runs grow them as they go).
const RESERVED_TICKS: usize = 100_000;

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
        /// The solver's diagnostic, robots and joints named.
        reason: String,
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
}

impl RunStatus {
    /// `completed`, `infeasible` or `diverged`.
    pub fn name(&self) -> &'static str {
        match self {
            RunStatus::Completed => "completed",
            RunStatus::Infeasible { .. } => "infeasible",
            RunStatus::Diverged { .. } => "diverged",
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
    fn with_capacity(n: usize, ticks: usize) -> Self {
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

/// The planned trajectory, every tick: object samples and arm states at `t_k`, `k = 0..=ticks`.
struct Planned {
    samples: Vec<crate::plan::ObjectSample>,
    /// Per robot: flattened `(ticks + 1) × n` for q, q̇, q̈.
    q: Vec<Vec<f64>>,
    qd: Vec<Vec<f64>>,
    qdd: Vec<Vec<f64>>,
}

fn check_config(c: &RunConfig) -> Result<usize, RunError> {
    if !(c.dt.is_finite() && c.dt > 0.0 && c.dt <= 0.1) {
        return Err(RunError::Config(format!(
            "dt = {} s must be in (0, 0.1]",
            c.dt
        )));
    }
    if !(c.duration.is_finite() && c.duration > 0.0) {
        return Err(RunError::Config(format!(
            "duration = {} s must be finite and > 0",
            c.duration
        )));
    }
    let ticks = (c.duration / c.dt).round();
    if ticks < 1.0 {
        return Err(RunError::Config(format!(
            "duration = {} s is shorter than one tick (dt = {} s)",
            c.duration, c.dt
        )));
    }
    if ticks > MAX_TICKS as f64 {
        return Err(RunError::Config(format!(
            "duration / dt = {ticks} ticks exceeds the limit of {MAX_TICKS} (the plan and the \
             records take about 2 kB a tick)"
        )));
    }
    if !(c.settle.is_finite() && c.settle >= 0.0) {
        return Err(RunError::Config(format!(
            "settle = {} s must be ≥ 0",
            c.settle
        )));
    }
    if c.robots.is_empty() {
        return Err(RunError::Config("a run needs at least one robot".into()));
    }
    for r in &c.robots {
        let n = r.model.nv();
        for (what, v) in [
            ("weights", &r.weights),
            ("tau_min", &r.tau_min),
            ("tau_max", &r.tau_max),
            ("kp", &r.kp),
            ("kd", &r.kd),
        ] {
            if v.len() != n {
                return Err(RunError::Config(format!(
                    "robot `{}`: `{what}` has {} entries, the model has {n} joints",
                    r.name,
                    v.len()
                )));
            }
        }
        for (k, (&p, &d)) in r.kp.iter().zip(&r.kd).enumerate() {
            if !(p.is_finite() && p >= 0.0 && d.is_finite() && d >= 0.0) {
                return Err(RunError::Config(format!(
                    "robot `{}`, joint `{}`: gains kp = {p}, kd = {d} must be finite and ≥ 0",
                    r.name, r.model.joints[k].name
                )));
            }
        }
    }
    if !(c.torque_margin >= 0.0 && c.torque_margin < 0.5) {
        return Err(RunError::Config(format!(
            "torque_margin = {} must be in [0, 0.5)",
            c.torque_margin
        )));
    }
    if let Some(k) = c.contact_stiffness
        && !(k.force.is_finite() && k.force > 0.0 && k.moment.is_finite() && k.moment > 0.0)
    {
        return Err(RunError::Config(
            "contact stiffness must be finite and > 0".into(),
        ));
    }
    Ok(ticks as usize)
}

fn plan_all(c: &RunConfig, ticks: usize) -> Result<(Planned, ObjectTrajectory), RunError> {
    let trajectory = ObjectTrajectory::new(c.waypoints.clone())?;
    let t0 = trajectory.start();
    let mut arms = Vec::with_capacity(c.robots.len());
    for r in &c.robots {
        arms.push(ArmPlanner::new(
            r.name.clone(),
            r.model.clone(),
            r.base,
            &r.grip_frame,
            r.grip_in_object,
            r.q_seed.clone(),
        )?);
    }
    let mut samples = Vec::with_capacity(ticks + 1);
    let mut q: Vec<Vec<f64>> = c
        .robots
        .iter()
        .map(|r| Vec::with_capacity((ticks + 1) * r.model.nv()))
        .collect();
    let mut qd = q.clone();
    let mut qdd = q.clone();
    for k in 0..=ticks {
        let t = t0 + k as f64 * c.dt;
        let s = trajectory.sample(t);
        for (i, arm) in arms.iter_mut().enumerate() {
            let st = if k == 0 {
                arm.start(&s)?
            } else {
                arm.step(&s, c.dt)?.clone()
            };
            q[i].extend_from_slice(st.q.as_slice());
            qd[i].extend_from_slice(st.qd.as_slice());
            qdd[i].extend_from_slice(st.qdd.as_slice());
        }
        samples.push(s);
    }
    Ok((
        Planned {
            samples,
            q,
            qd,
            qdd,
        },
        trajectory,
    ))
}

/// Angle (rad) of `a`ᵀ `b`.
fn rotation_angle(a: &Matrix3<f64>, b: &Matrix3<f64>) -> f64 {
    loadshare_dynamics::log3(&(a.transpose() * b)).norm()
}

/// Internal-force projectors in the object frame: the grip offsets are fixed there, so G is
/// constant; both definitions are rotation-equivariant (isotropic K), so projecting the grip
/// wrenches rotated into object axes gives the same norms as projecting in world axes.
struct InternalProjectors {
    euclidean: InternalForceProjector,
    stiffness: Option<InternalForceProjector>,
    stacked: Vec<f64>,
    out: Vec<f64>,
}

impl InternalProjectors {
    fn new(c: &RunConfig) -> Result<Self, RunError> {
        let offsets: Vec<Vector3<f64>> = c
            .robots
            .iter()
            .map(|r| r.grip_in_object.translation)
            .collect();
        let grasp = GraspMatrix::rigid(&offsets)
            .map_err(|e| RunError::Config(format!("grasp matrix: {e}")))?;
        let euclidean = InternalForceProjector::euclidean(&grasp);
        let stiffness = match c.contact_stiffness {
            Some(k) => {
                let n = 6 * offsets.len();
                let kd = DMatrix::from_fn(n, n, |a, b| {
                    if a != b {
                        0.0
                    } else if a % 6 < 3 {
                        k.force
                    } else {
                        k.moment
                    }
                });
                Some(
                    InternalForceProjector::stiffness_weighted(&grasp, &kd)
                        .map_err(|e| RunError::Config(format!("stiffness projector: {e}")))?,
                )
            }
            None => None,
        };
        let n = 6 * offsets.len();
        Ok(Self {
            euclidean,
            stiffness,
            stacked: vec![0.0; n],
            out: vec![0.0; n],
        })
    }

    /// Norms of the internal part of `wrenches` (world axes) for an object at rotation `r`.
    fn norms(
        &mut self,
        r: &Matrix3<f64>,
        wrenches: impl Iterator<Item = Vector6<f64>>,
    ) -> (InternalNorms, Option<InternalNorms>) {
        for (i, w) in wrenches.enumerate() {
            let f = r.tr_mul(&w.fixed_rows::<3>(0).into_owned());
            let m = r.tr_mul(&w.fixed_rows::<3>(3).into_owned());
            self.stacked[6 * i..6 * i + 3].copy_from_slice(f.as_slice());
            self.stacked[6 * i + 3..6 * i + 6].copy_from_slice(m.as_slice());
        }
        let norms = |out: &[f64]| {
            let mut n = InternalNorms::default();
            for chunk in out.chunks(6) {
                n.force += chunk[0] * chunk[0] + chunk[1] * chunk[1] + chunk[2] * chunk[2];
                n.moment += chunk[3] * chunk[3] + chunk[4] * chunk[4] + chunk[5] * chunk[5];
            }
            InternalNorms {
                force: n.force.sqrt(),
                moment: n.moment.sqrt(),
            }
        };
        let e = match self.euclidean.project_into(&self.stacked, &mut self.out) {
            Ok(()) => norms(&self.out),
            Err(_) => InternalNorms {
                force: f64::NAN,
                moment: f64::NAN,
            },
        };
        let s =
            self.stiffness
                .as_ref()
                .map(|p| match p.project_into(&self.stacked, &mut self.out) {
                    Ok(()) => norms(&self.out),
                    Err(_) => InternalNorms {
                        force: f64::NAN,
                        moment: f64::NAN,
                    },
                });
        (e, s)
    }
}

/// The distribution of one tick, whatever the method.
struct TickDistribution {
    infeasible_reason: Option<String>,
    alpha: Vec<f64>,
    torques: Vec<DVector<f64>>,
    grip: Vec<Vector6<f64>>,
}

fn distribute(
    method: LoadMethod,
    solver: &mut LoadSolver,
    cell: &CooperativeCell,
    problem: &LoadProblem,
    out: &mut TickDistribution,
) -> Result<(), SolverError> {
    out.infeasible_reason = None;
    if method == LoadMethod::Exact {
        match solver.solve(problem)? {
            LoadOutcome::Optimal(d) => {
                out.alpha.clear();
                out.alpha.extend_from_slice(&d.alpha);
                for (dst, src) in out.torques.iter_mut().zip(&d.torques) {
                    dst.copy_from(src);
                }
                out.grip.clear();
                out.grip.extend_from_slice(&d.grip_wrenches);
            }
            LoadOutcome::Infeasible(reason) => {
                let reason = reason.clone();
                out.infeasible_reason = Some(cell.explain(&reason, solver.reduced()));
            }
        }
        return Ok(());
    }
    let report = solve_with_method(problem, method, &ClarabelSettings::default())?;
    fill_from_report(&report, cell, solver, problem, out)
}

fn fill_from_report(
    report: &loadshare_solver::LoadReport,
    cell: &CooperativeCell,
    solver: &mut LoadSolver,
    problem: &LoadProblem,
    out: &mut TickDistribution,
) -> Result<(), SolverError> {
    if !report.optimal {
        out.infeasible_reason = Some(match &report.infeasibility {
            Some(reason) => {
                // The exact reduction names the binding bounds.
                let _ = solver.solve(problem)?;
                cell.explain(reason, solver.reduced())
            }
            None => format!("method `{}` found no distribution", report.method.name()),
        });
        return Ok(());
    }
    out.alpha.clear();
    out.alpha.extend_from_slice(&report.alpha);
    out.alpha.resize(problem.num_robots(), f64::NAN);
    for (dst, src) in out.torques.iter_mut().zip(&report.torques) {
        dst.copy_from_slice(src);
    }
    out.grip.clear();
    out.grip.extend(
        report
            .grip_wrenches
            .iter()
            .map(|w| Vector6::from_row_slice(w)),
    );
    Ok(())
}

/// The closed loop of one run, tick by tick (module docs): built by [`Runner::new`] (plans the
/// whole trajectory, builds the cell, the solver and the world at the planned t = 0 state),
/// advanced by [`Runner::tick`], ended by [`Runner::finish`]. [`run`] drives it to the end.
pub struct Runner<'c> {
    config: &'c RunConfig,
    ticks: usize,
    tick: usize,
    t0: f64,
    n: Vec<usize>,
    planned: Planned,
    trajectory: ObjectTrajectory,
    cell: CooperativeCell,
    problem: LoadProblem,
    scratch: Vec<loadshare_solver::RobotTerms>,
    solver: LoadSolver,
    dist: TickDistribution,
    projectors: InternalProjectors,
    world: World,
    records: Records,
    status: Option<RunStatus>,
    // Per-tick buffers (no allocation in a tick).
    mid_q: Vec<Vec<f64>>,
    mid_qd: Vec<Vec<f64>>,
    mid_qdd: Vec<Vec<f64>>,
    tau_cmd: Vec<Vec<f64>>,
    kp: Vec<Vec<f64>>,
    kd: Vec<Vec<f64>>,
    measured: Vec<Vector6<f64>>,
    loop_time: f64,
}

/// Whether a run goes on after a tick.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TickOutcome {
    /// The tick ran; more remain.
    Running,
    /// The tick ran and it was the last, or the run stopped ([`Runner::status`] says which).
    Done,
}

impl<'c> Runner<'c> {
    /// Plans `config`'s trajectory and builds the cell, the solver and the world (errors are
    /// bad input).
    pub fn new(config: &'c RunConfig) -> Result<Self, RunError> {
        let ticks = check_config(config)?;
        let dt = config.dt;
        let g = config.gravity;
        let l = config.robots.len();
        let plan_start = Instant::now();
        let (planned, trajectory) = plan_all(config, ticks)?;
        let plan_time = plan_start.elapsed().as_secs_f64();
        let n: Vec<usize> = config.robots.iter().map(|r| r.model.nv()).collect();

        let mut robots = Vec::with_capacity(l);
        for r in &config.robots {
            let mut cr = CellRobot::new(r.name.clone(), r.model.clone(), r.base, &r.grip_frame)?;
            // The plan keeps `torque_margin` of each bound for the feedback.
            let keep = 1.0 - config.torque_margin;
            cr.tau_min =
                DVector::from_iterator(r.tau_min.len(), r.tau_min.iter().map(|t| t * keep));
            cr.tau_max =
                DVector::from_iterator(r.tau_max.len(), r.tau_max.iter().map(|t| t * keep));
            cr.weights = DVector::from_column_slice(&r.weights);
            robots.push(cr);
        }
        let mut cell = CooperativeCell::new(robots);
        let zeros = || n.iter().map(|&m| vec![0.0; m]).collect::<Vec<_>>();
        let (mut mid_q, mut mid_qd, mut mid_qdd) = (zeros(), zeros(), zeros());
        fill_mid(&planned, &n, 0, &mut mid_q, &mut mid_qd, &mut mid_qdd);
        let t0 = planned.samples[0].t;
        let s_mid = trajectory.sample(t0 + 0.5 * dt);
        let states: Vec<JointState<'_>> = (0..l)
            .map(|i| JointState {
                q: &mid_q[i],
                qd: &mid_qd[i],
                qdd: &mid_qdd[i],
            })
            .collect();
        let problem = cell.problem(
            object_state(&config.object, &s_mid),
            &s_mid.position,
            &g,
            &states,
        )?;
        drop(states);
        let dist = TickDistribution {
            infeasible_reason: None,
            alpha: vec![0.0; l],
            torques: n.iter().map(|&m| DVector::zeros(m)).collect(),
            grip: vec![Vector6::zeros(); l],
        };
        let projectors = InternalProjectors::new(config)?;

        let mut builder = WorldBuilder::new(WorldSettings {
            dt,
            substeps: config.substeps,
            gravity: g,
            ground: config.ground,
            ..WorldSettings::default()
        });
        for (i, r) in config.robots.iter().enumerate() {
            builder.robot(RobotSpec {
                name: r.name.clone(),
                model: r.model.clone(),
                base: r.base,
                q0: planned.q[i][..n[i]].to_vec(),
            });
        }
        builder.object(config.object, planned.samples[0].placement());
        for (i, r) in config.robots.iter().enumerate() {
            builder.grasp(GraspSpec {
                robot: i,
                frame: r.grip_frame.clone(),
                grip_in_object: r.grip_in_object,
            });
        }
        let mut world = builder.build()?;
        for (i, &m) in n.iter().enumerate() {
            world.set_joint_state(i, &planned.q[i][..m], &planned.qd[i][..m])?;
        }
        let s0 = &planned.samples[0];
        world.set_object_velocity(&s0.velocity, &s0.angular_velocity);

        let reserved = ticks.min(RESERVED_TICKS);
        let records = Records {
            dt,
            robots: config.robots.iter().map(|r| r.name.clone()).collect(),
            joint_names: config
                .robots
                .iter()
                .map(|r| r.model.joint_names().map(str::to_string).collect())
                .collect(),
            bounds: config
                .robots
                .iter()
                .map(|r| (r.tau_min.clone(), r.tau_max.clone()))
                .collect(),
            ticks: Vec::with_capacity(reserved),
            object: Vec::with_capacity(reserved),
            arms: n
                .iter()
                .map(|&m| ArmSeries::with_capacity(m, reserved))
                .collect(),
            grasps: Vec::with_capacity(reserved * l),
            contacts: Vec::new(),
            wall_time: 0.0,
            plan_time,
            diagnostics: world.diagnostics().to_vec(),
        };
        Ok(Self {
            config,
            ticks,
            tick: 0,
            t0,
            planned,
            trajectory,
            cell,
            problem,
            scratch: Vec::new(),
            solver: LoadSolver::new(),
            dist,
            projectors,
            world,
            records,
            status: None,
            mid_q,
            mid_qd,
            mid_qdd,
            tau_cmd: zeros(),
            kp: zeros(),
            kd: zeros(),
            measured: vec![Vector6::zeros(); l],
            loop_time: 0.0,
            n,
        })
    }

    /// Ticks the run will take if nothing stops it.
    pub fn ticks(&self) -> usize {
        self.ticks
    }

    /// Ticks done.
    pub fn ticks_done(&self) -> usize {
        self.tick
    }

    /// How the run ended (`None` while it goes on).
    pub fn status(&self) -> Option<&RunStatus> {
        self.status.as_ref()
    }

    /// The world (for inspection between ticks).
    pub fn world(&self) -> &World {
        &self.world
    }

    /// The records so far.
    pub fn records(&self) -> &Records {
        &self.records
    }

    /// One control tick (module docs). Errors only when the solver rejects a problem as
    /// invalid; an infeasible tick or a diverged step ends the run with its [`RunStatus`].
    pub fn tick(&mut self) -> Result<TickOutcome, RunError> {
        if self.status.is_some() {
            return Ok(TickOutcome::Done);
        }
        let start = Instant::now();
        let r = self.tick_inner();
        self.loop_time += start.elapsed().as_secs_f64();
        r?;
        if self.status.is_none() && self.tick == self.ticks {
            self.status = Some(RunStatus::Completed);
        }
        Ok(if self.status.is_some() {
            TickOutcome::Done
        } else {
            TickOutcome::Running
        })
    }

    fn tick_inner(&mut self) -> Result<(), RunError> {
        let config = self.config;
        let (dt, g, l, k) = (config.dt, config.gravity, config.robots.len(), self.tick);
        let t = self.t0 + k as f64 * dt;
        // 2. The problem at the step's midpoint.
        fill_mid(
            &self.planned,
            &self.n,
            k,
            &mut self.mid_q,
            &mut self.mid_qd,
            &mut self.mid_qdd,
        );
        let s_mid = self.trajectory.sample(t + 0.5 * dt);
        let solve_start = Instant::now();
        {
            // At most a handful of robots: the states live on the stack.
            let mut on_stack = [JointState {
                q: &[],
                qd: &[],
                qdd: &[],
            }; MAX_STACK_ROBOTS];
            let on_heap: Vec<JointState<'_>>;
            let slice: &[JointState<'_>] = if l <= MAX_STACK_ROBOTS {
                for (i, st) in on_stack.iter_mut().enumerate().take(l) {
                    *st = JointState {
                        q: &self.mid_q[i],
                        qd: &self.mid_qd[i],
                        qdd: &self.mid_qdd[i],
                    };
                }
                &on_stack[..l]
            } else {
                on_heap = (0..l)
                    .map(|i| JointState {
                        q: &self.mid_q[i],
                        qd: &self.mid_qd[i],
                        qdd: &self.mid_qdd[i],
                    })
                    .collect();
                &on_heap
            };
            self.cell.update_problem(
                &mut self.problem,
                &mut self.scratch,
                object_state(&config.object, &s_mid),
                &s_mid.position,
                &g,
                slice,
            )?;
        }
        distribute(
            config.method,
            &mut self.solver,
            &self.cell,
            &self.problem,
            &mut self.dist,
        )?;
        let mut infeasible = false;
        if let Some(mut reason) = self.dist.infeasible_reason.take() {
            if config.torque_margin > 0.0 {
                reason.push_str(&format!(
                    " [the plan's bounds are {:.0} % of each actuator limit: the rest is left \
                     to the feedback]",
                    100.0 * (1.0 - config.torque_margin)
                ));
            }
            match config.on_infeasible {
                OnInfeasible::Stop => {
                    self.status = Some(RunStatus::Infeasible {
                        tick: k,
                        time: t,
                        reason,
                    });
                    return Ok(());
                }
                OnInfeasible::PseudoInverse => {
                    infeasible = true;
                    let report = solve_with_method(
                        &self.problem,
                        LoadMethod::PseudoInverse,
                        &ClarabelSettings::default(),
                    )?;
                    fill_from_report(
                        &report,
                        &self.cell,
                        &mut self.solver,
                        &self.problem,
                        &mut self.dist,
                    )?;
                    if let Some(reason) = self.dist.infeasible_reason.take() {
                        self.status = Some(RunStatus::Infeasible {
                            tick: k,
                            time: t,
                            reason,
                        });
                        return Ok(());
                    }
                }
            }
        }
        let solver_ns = solve_start.elapsed().as_nanos() as u64;

        // 3. Feedback towards the plan at t_{k+1}, clamped.
        let mut clamps = 0u32;
        for i in 0..l {
            let m = self.n[i];
            let q = self.world.joint_positions(i).unwrap_or(&[]);
            let qd = self.world.joint_velocities(i).unwrap_or(&[]);
            let r = &config.robots[i];
            let q_ref = &self.planned.q[i][(k + 1) * m..(k + 2) * m];
            let qd_ref = &self.planned.qd[i][(k + 1) * m..(k + 2) * m];
            for j in 0..m {
                let ff = self.dist.torques[i][j];
                let predicted =
                    ff + r.kp[j] * (q_ref[j] - q[j] - dt * qd[j]) + r.kd[j] * (qd_ref[j] - qd[j]);
                let (lo, hi) = (r.tau_min[j], r.tau_max[j]);
                if predicted < lo || predicted > hi {
                    clamps += 1;
                    self.tau_cmd[i][j] = predicted.clamp(lo, hi);
                    self.kp[i][j] = 0.0;
                    self.kd[i][j] = 0.0;
                } else {
                    self.tau_cmd[i][j] = ff;
                    self.kp[i][j] = r.kp[j];
                    self.kd[i][j] = r.kd[j];
                }
            }
            self.world.set_torques(i, &self.tau_cmd[i])?;
            self.world
                .set_servo(i, q_ref, qd_ref, &self.kp[i], &self.kd[i])?;
        }

        // 4. The world.
        if let Err(e) = self.world.step() {
            self.status = Some(RunStatus::Diverged {
                tick: k,
                time: t + dt,
                reason: e.to_string(),
            });
            return Ok(());
        }
        self.record(k, t, solver_ns, infeasible, clamps)?;
        self.tick += 1;
        Ok(())
    }

    fn record(
        &mut self,
        k: usize,
        t: f64,
        solver_ns: u64,
        infeasible: bool,
        clamps: u32,
    ) -> Result<(), RunError> {
        let (dt, l) = (self.config.dt, self.config.robots.len());
        let world = &self.world;
        let records = &mut self.records;
        let planned = &self.planned;
        let s1 = &planned.samples[k + 1];
        let o = world
            .object_state()
            .ok_or_else(|| RunError::Config("the world has no object".into()))?;
        records.object.push(ObjectTick {
            plan_position: s1.position,
            plan_quaternion: World::quaternion_of(&s1.rotation),
            plan_velocity: s1.velocity,
            plan_angular_velocity: s1.angular_velocity,
            plan_acceleration: s1.acceleration,
            plan_angular_acceleration: s1.angular_acceleration,
            sim_position: o.position,
            sim_quaternion: o.quaternion,
            sim_velocity: o.velocity,
            sim_angular_velocity: o.angular_velocity,
            position_error: (o.position - s1.position).norm(),
            orientation_error: rotation_angle(&s1.rotation, &o.rotation),
        });
        for (i, &m) in self.n.iter().enumerate() {
            let a = &mut records.arms[i];
            let span = (k + 1) * m..(k + 2) * m;
            a.q.extend_from_slice(world.joint_positions(i).unwrap_or(&[]));
            a.qd.extend_from_slice(world.joint_velocities(i).unwrap_or(&[]));
            a.q_plan.extend_from_slice(&planned.q[i][span.clone()]);
            a.qd_plan.extend_from_slice(&planned.qd[i][span.clone()]);
            a.qdd_plan.extend_from_slice(&planned.qdd[i][span]);
            a.tau_ff.extend_from_slice(self.dist.torques[i].as_slice());
            a.tau_fb
                .extend_from_slice(world.servo_torques(i).unwrap_or(&[]));
            a.tau
                .extend_from_slice(world.applied_torques(i).unwrap_or(&[]));
        }
        for i in 0..l {
            let gm = world.grasp(i).copied().unwrap_or(GraspMeasurement {
                wrench_joint: Vector6::from_element(f64::NAN),
                wrench_dynamics: Vector6::from_element(f64::NAN),
                closure_distance: f64::NAN,
                closure_angle: f64::NAN,
            });
            self.measured[i] = gm.wrench_joint;
            records.grasps.push(GraspTick {
                alpha: self.dist.alpha.get(i).copied().unwrap_or(f64::NAN),
                planned: self.dist.grip[i],
                measured: gm.wrench_joint,
                measured_dynamics: gm.wrench_dynamics,
                closure_distance: gm.closure_distance,
                closure_angle: gm.closure_angle,
            });
        }
        let (pe, ps) = self
            .projectors
            .norms(&s1.rotation, self.dist.grip.iter().copied());
        let (me, ms) = self
            .projectors
            .norms(&o.rotation, self.measured.iter().copied());
        let contacts = world.contacts();
        for c in contacts {
            match records
                .contacts
                .iter_mut()
                .find(|e| e.a == c.a && e.b == c.b)
            {
                Some(e) => {
                    e.ticks += 1;
                    e.max_depth = e.max_depth.max(c.depth);
                }
                None => records.contacts.push(ContactEvent {
                    a: c.a.clone(),
                    b: c.b.clone(),
                    pair: format!("{} – {}", c.a, c.b),
                    first_tick: k,
                    ticks: 1,
                    max_depth: c.depth,
                }),
            }
        }
        records.ticks.push(TickInfo {
            t: t + dt,
            solver_ns,
            infeasible,
            clamps,
            contacts: contacts.len() as u32,
            internal_planned_euclidean: pe,
            internal_measured_euclidean: me,
            internal_planned_stiffness: ps,
            internal_measured_stiffness: ms,
        });
        Ok(())
    }

    /// Ends the run: how it ended and everything recorded.
    pub fn finish(mut self) -> RunOutput {
        self.records.wall_time = self.loop_time;
        RunOutput {
            status: self.status.unwrap_or(RunStatus::Completed),
            records: self.records,
        }
    }
}

/// Robots whose per-tick joint states are kept on the stack.
const MAX_STACK_ROBOTS: usize = 8;

/// The solver's object state from a trajectory sample: inertia rotated into world axes.
fn object_state(object: &Object, s: &crate::plan::ObjectSample) -> ObjectState {
    ObjectState {
        mass: object.mass(),
        inertia: s.rotation * object.inertia() * s.rotation.transpose(),
        acceleration: s.acceleration,
        angular_velocity: s.angular_velocity,
        angular_acceleration: s.angular_acceleration,
    }
}

/// Mean of the planned arm states at ticks `k` and `k + 1` (the step's midpoint).
fn fill_mid(
    planned: &Planned,
    n: &[usize],
    k: usize,
    mq: &mut [Vec<f64>],
    mqd: &mut [Vec<f64>],
    mqdd: &mut [Vec<f64>],
) {
    for (i, &m) in n.iter().enumerate() {
        for j in 0..m {
            let (a, b) = (k * m + j, (k + 1) * m + j);
            mq[i][j] = 0.5 * (planned.q[i][a] + planned.q[i][b]);
            mqd[i][j] = 0.5 * (planned.qd[i][a] + planned.qd[i][b]);
            mqdd[i][j] = 0.5 * (planned.qdd[i][a] + planned.qdd[i][b]);
        }
    }
}

/// Runs `config` to the end or to a stop; `progress` is called after every tick with
/// `(tick, ticks)`.
pub fn run(
    config: &RunConfig,
    mut progress: impl FnMut(usize, usize),
) -> Result<RunOutput, RunError> {
    let mut runner = Runner::new(config)?;
    let ticks = runner.ticks();
    while runner.tick()? == TickOutcome::Running {
        progress(runner.ticks_done(), ticks);
    }
    progress(runner.ticks_done(), ticks);
    Ok(runner.finish())
}
