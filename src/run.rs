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
//!    each grasp's share `α_i` and planned grip wrench `F_i`. When every robot has one grip this
//!    is Choi–Lee's separable problem (the knapsack of eq. 18); when a robot has several grips
//!    sharing joints (a dual-arm robot in one URDF) it is the coupled one
//!    (`loadshare_solver::CoupledSolver`, `docs/coupled_distribution.md`), shares per grip and
//!    torques per robot;
//! 3. **feedback**: Rapier's implicit joint servo towards `q_plan(t_{k+1})`, `q̇_plan(t_{k+1})`
//!    with gains `k_p`, `k_d` (`loadshare_world::World::set_servo`): `τ_fb = k_p (q_plan − q⁺) +
//!    k_d (q̇_plan − q̇⁺)`; `τ = τ_ff + τ_fb` must stay within the torque bounds: when the
//!    predicted `τ_ff + k_p (q_plan − q − dt q̇) + k_d (q̇_plan − q̇)` leaves them, that joint's
//!    servo is switched off for the tick and the clamped prediction is applied as a plain
//!    torque (a real actuator saturates); each such joint-tick is a **clamp**;
//! 4. **world**: one Rapier step; then the measurements of `loadshare-world` are recorded
//!    ([`Records`]).
//!
//! **Records in memory or streamed**: [`run`] and [`Runner::new`] keep every record and return
//! them; [`Runner::streaming`] (what `loadshare run` uses) hands them to a
//! [`RecordSink`] every [`CHUNK_TICKS`] ticks and drops them, so that a run of any length holds
//! its plan and a bounded part of its records. Both record the same ticks bit for bit.
//!
//! **Before the clock starts**, the world is built at the planned t = 0 state and the static hold
//! is simulated for [`CellSpec::pre_roll`] s (default 0.1 s) and not recorded: the arms hold the
//! object at rest at the first waypoint with the static distribution and the servo on the
//! planned t = 0 joints. Rapier solves the grasp welds (multibody joint constraints) from zero
//! every step, with [`CellSpec::pgs_iterations`] Gauss–Seidel sweeps; from the exact planned
//! state the first ticks' grip wrenches are 10–30 % off the plan and settle over 50–100 ms
//! (README, "Solver effort"). After the pre-roll the first recorded tick is within 0.05 %.
//!
//! **Times in the records**: a tick `k` is recorded at `t = t_{k+1}` (the end of the step). The
//! state columns (`q`, `q̇`, the object's simulated and planned state, `q_plan`, `q̇_plan`,
//! `q̈_plan`) are at `t`; the columns of the solve (`τ_ff`, `α`, the planned grip wrench) are at
//! the step's midpoint `t − dt/2`, from the mean of the planned arm states at `t − dt` and `t`
//! (and the object sampled at `t − dt/2`); the measured grip wrenches and `τ_fb` are the
//! step's impulses divided by `dt` (the average over `[t − dt, t]`).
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

use std::sync::Arc;
use std::time::Instant;

use loadshare_solver::{
    CoupledInfeasibility, CoupledOutcome, CoupledProblem, CoupledSolver, FrictionOutcome,
    FrictionProblem, FrictionSettings, FrictionSolver, GraspError, GraspMatrix,
    InternalForceProjector, LoadMethod, LoadOutcome, LoadProblem, LoadSolver, MultiGripRobot,
    ObjectState, PadContact, RobotTerms, SolverError, SolverSettings,
};
use loadshare_world::{
    GraspHandle, GraspSpec, Object, RobotHandle, RobotSpec, World, WorldBuilder, WorldError,
    WorldSettings,
};
use nalgebra::{DMatrix, DVector, Matrix3, Quaternion, UnitQuaternion, Vector3, Vector6};
use thiserror::Error;

use crate::cell::{CellError, CooperativeCell, JointState};
use crate::feedback::InternalCancel;
use crate::plan::{ObjectSample, Plan, PlanError};
use crate::records::{
    ArmSeries, ContactEvent, GraspTick, GripName, InternalNorms, ObjectTick, PadTick, RecordSink,
    Records, RunOutput, RunStatus, TickInfo,
};
use crate::scenario::{CellSpec, Feedback, OnInfeasible};

/// Why a run could not start (bad input: exit status 2 in the CLI).
#[derive(Debug, Error)]
pub enum RunError {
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
    /// A combination the closed loop does not run yet (named in the message).
    #[error("not supported yet: {0}")]
    Unsupported(String),
    /// The internal-force projectors of the grasp could not be built or applied.
    #[error("internal-force projector")]
    Grasp(#[from] GraspError),
    /// The plan and what is held of the records (all of them in memory, a bounded part when
    /// streaming) do not fit in the memory this process can get (checked before planning, so a
    /// run that cannot fit says so before it starts).
    #[error(
        "the run needs about {} MB for its plan and records ({ticks} ticks × {bytes_per_tick} \
         bytes) and this process cannot get that much memory: shorten the run (duration, \
         --max-ticks) or give it more memory",
        bytes.div_ceil(1_000_000)
    )]
    TooLarge {
        /// Bytes needed.
        bytes: usize,
        /// Ticks of the run.
        ticks: usize,
        /// Bytes per tick (`bytes / ticks`).
        bytes_per_tick: usize,
    },
}

/// Bytes per tick of `spec`'s plan (what [`Plan`] holds) and of its records (what
/// [`Records`] holds).
fn bytes_per_tick(spec: &CellSpec) -> (usize, usize) {
    use std::mem::size_of;
    let dofs: usize = spec.arms().iter().map(|a| a.dof()).sum();
    let l: usize = spec.arms().iter().map(|a| a.grips().len()).sum();
    // Plan: q, q̇, q̈ and the object's sample; records: eight joint series, one grasp row per
    // grip, one pad row per friction pad, the object and the tick.
    let plan = size_of::<ObjectSample>() + 3 * dofs * size_of::<f64>();
    let pads: usize = spec
        .arms()
        .iter()
        .flat_map(|a| a.grips())
        .filter(|g| g.pad().is_some())
        .count();
    let records = size_of::<ObjectTick>()
        + size_of::<TickInfo>()
        + 8 * dofs * size_of::<f64>()
        + l * size_of::<GraspTick>()
        + pads * size_of::<PadTick>();
    (plan, records)
}

/// Ticks of records a streaming run holds at once: its chunk ([`CHUNK_TICKS`]) and a plot
/// [`History`](crate::records::History) of [`HISTORY_TICKS`](crate::records::HISTORY_TICKS)
/// and its last tick, each with its reserve.
const STREAMING_RECORD_TICKS: usize = 2 * (CHUNK_TICKS + crate::records::HISTORY_TICKS + 1);

/// Ticks a streaming run ([`Runner::streaming`]) hands to its sink at once. Small enough that
/// the chunk's buffers stay in a core's L2 cache between hand-overs (about 1.1 KB a tick for two
/// 6-DoF arms, 2 KB for three 7-DoF arms: 0.3–0.5 MB) and their pages are reused: with 4,096
/// ticks (4–8 MB) the recording took 1.5 % of the default tick by perf samples, with 256 ticks
/// 0.6 %, and a default run's page faults went from 1508 to 670 (issue #12,
/// `docs/measurements/issue-12/tick_share_stop23.md`).
pub const CHUNK_TICKS: usize = 256;

/// Whether what `spec`'s run holds can be had now: a probe allocation, released at once (under
/// an address-space limit or without the memory, the allocator refuses it instead of aborting
/// the run later). An in-memory run holds its plan and every record; a streaming run its plan
/// and [`STREAMING_RECORD_TICKS`] of records.
fn check_memory(spec: &CellSpec, streaming: bool) -> Result<(), RunError> {
    let ticks = spec.ticks() + 1;
    let (plan, records) = bytes_per_tick(spec);
    let bytes = if streaming {
        ticks
            .saturating_mul(plan)
            .saturating_add(STREAMING_RECORD_TICKS.saturating_mul(records))
    } else {
        // Twice the records: they are written out (CSV rows, plots) while they are held.
        ticks.saturating_mul(plan.saturating_add(2 * records))
    };
    let mut probe: Vec<u8> = Vec::new();
    probe
        .try_reserve_exact(bytes)
        .map_err(|_| RunError::TooLarge {
            bytes,
            ticks,
            bytes_per_tick: bytes / ticks,
        })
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
    /// The last [`InternalProjectors::norms`]' Euclidean internal part (object axes, stacked).
    euclidean_out: Vec<f64>,
    out: Vec<f64>,
}

impl InternalProjectors {
    fn new(spec: &CellSpec) -> Result<Self, GraspError> {
        let offsets: Vec<Vector3<f64>> = spec
            .arms()
            .iter()
            .flat_map(|a| a.grips().iter().map(|g| g.grip_in_object().translation))
            .collect();
        let grasp = GraspMatrix::rigid(&offsets)?;
        let euclidean = InternalForceProjector::euclidean(&grasp);
        let n = 6 * offsets.len();
        let stiffness = match spec.contact_stiffness() {
            Some(k) => {
                let kd = DMatrix::from_fn(n, n, |a, b| {
                    if a != b {
                        0.0
                    } else if a % 6 < 3 {
                        k.force
                    } else {
                        k.moment
                    }
                });
                Some(InternalForceProjector::stiffness_weighted(&grasp, &kd)?)
            }
            None => None,
        };
        Ok(Self {
            euclidean,
            stiffness,
            stacked: vec![0.0; n],
            euclidean_out: vec![0.0; n],
            out: vec![0.0; n],
        })
    }

    /// Each pad's squeeze from the last [`InternalProjectors::norms`]: pad `j` (of grip
    /// `i = pad_grips[j]`) gets grip `i`'s Euclidean internal force along its inward normal
    /// `normals[i]` (object frame, N), into the field `field` picks of `pads[j]`.
    fn fill_squeezes(
        &self,
        pads: &mut [PadTick],
        pad_grips: &[usize],
        normals: &[Vector3<f64>],
        field: impl Fn(&mut PadTick) -> &mut f64,
    ) {
        for (p, &i) in pads.iter_mut().zip(pad_grips) {
            let (f, n) = (&self.euclidean_out[6 * i..6 * i + 3], &normals[i]);
            *field(p) = n.x * f[0] + n.y * f[1] + n.z * f[2];
        }
    }

    /// Norms of the internal part of `wrenches` (world axes) for an object at rotation `r`.
    fn norms(
        &mut self,
        r: &Matrix3<f64>,
        wrenches: impl Iterator<Item = Vector6<f64>>,
    ) -> Result<(InternalNorms, Option<InternalNorms>), GraspError> {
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
        self.euclidean
            .project_into(&self.stacked, &mut self.euclidean_out)?;
        let e = norms(&self.euclidean_out);
        let s = match &self.stiffness {
            Some(p) => {
                p.project_into(&self.stacked, &mut self.out)?;
                Some(norms(&self.out))
            }
            None => None,
        };
        Ok((e, s))
    }
}

/// The distribution of one tick, whatever the method.
struct TickDistribution {
    /// Why the tick is infeasible, if it is.
    infeasible: Option<CoupledInfeasibility>,
    /// Per grip.
    alpha: Vec<f64>,
    /// Per robot.
    torques: Vec<DVector<f64>>,
    /// Per grip.
    grip: Vec<Vector6<f64>>,
    /// Per grip, for friction pads: the solver's report of the pad (normal force, corner
    /// margins); empty for a cell of welds.
    pads: Vec<loadshare_solver::PadReport>,
    /// For friction pads: the planned squeeze is reachable (Theorem 1).
    squeeze_reachable: bool,
}

impl TickDistribution {
    /// Copies an optimal distribution in (no allocation): `alpha` padded with NaN to `grips`
    /// entries (a method without shares gives none), the robots' torques, the grip wrenches.
    fn take(
        &mut self,
        alpha: &[f64],
        grips: usize,
        torques: &[DVector<f64>],
        grip_wrenches: &[Vector6<f64>],
    ) {
        self.alpha.clear();
        self.alpha.extend_from_slice(alpha);
        self.alpha.resize(grips, f64::NAN);
        for (dst, src) in self.torques.iter_mut().zip(torques) {
            dst.copy_from(src);
        }
        self.grip.clear();
        self.grip.extend_from_slice(grip_wrenches);
    }
}

/// The load-distribution problem and its solvers: Choi–Lee's separable problem when every robot
/// has one grip (the knapsack of eq. 18, allocation-free), the coupled one when a robot has
/// several grips sharing joints (issue #15, `loadshare_solver::CoupledSolver`).
// One per run, inside the `Runner`: the variants' sizes cost nothing, and boxing would add an
// indirection on the hot path.
#[allow(clippy::large_enum_variant)]
enum Engine {
    Separable {
        problem: LoadProblem,
        scratch: Vec<RobotTerms>,
        /// The scenario's method.
        solver: LoadSolver,
        /// The weighted pseudo-inverse that bridges infeasible ticks.
        bridge: LoadSolver,
    },
    Coupled {
        problem: CoupledProblem,
        scratch: Vec<MultiGripRobot>,
        solver: CoupledSolver,
        bridge: CoupledSolver,
    },
    /// Friction pads (issue #16): the distribution inside the pads' friction cones
    /// (`loadshare_solver::FrictionSolver`, Clarabel); no bridge (a pseudo-inverse ignores the
    /// cones). The last infeasibility is kept (the outcome borrows the solver), for its text.
    Friction {
        problem: FrictionProblem,
        scratch: Vec<RobotTerms>,
        solver: Box<FrictionSolver>,
        pads: Vec<PlannedPad>,
        why: Option<loadshare_solver::FrictionInfeasibility>,
    },
}

/// A pad as the friction problem needs it each tick: its grasp and its pose on the object.
#[derive(Clone, Debug)]
struct PlannedPad {
    grasp: crate::scenario::PadGrasp,
    /// The grip frame's rotation in the object frame (object ← pad).
    in_object: Matrix3<f64>,
}

/// The friction problem's pad `pad` for the object at rotation `r` (world ← object). Its
/// corners are the planned ones, inset by the pad's `cop_margin`
/// ([`crate::scenario::PadGrasp::planned_half_size`]); the world's pad keeps the whole face.
fn pad_contact(pad: &PlannedPad, r: &Matrix3<f64>) -> PadContact {
    let g = &pad.grasp;
    PadContact {
        rotation: r * pad.in_object,
        half_size: g.planned_half_size(),
        mu: g.mu,
        margin: g.margin,
        min_normal_force: g.min_normal_force,
    }
}

impl Engine {
    /// `rotation`: the object's (world ← object) at this instant, for the pads' frames.
    fn new(
        spec: &CellSpec,
        cell: &mut CooperativeCell,
        object: ObjectState,
        reference: &Vector3<f64>,
        rotation: &Matrix3<f64>,
        states: &[JointState<'_>],
    ) -> Result<Self, RunError> {
        let g = spec.gravity();
        let settings = SolverSettings::default();
        let pads = spec
            .arms()
            .iter()
            .flat_map(|a| a.grips())
            .filter(|g| g.pad().is_some())
            .count();
        if pads > 0 {
            if pads != spec.arms().len() {
                return Err(RunError::Unsupported(
                    "friction pads and welds in one cell, or pads on robots with several grips \
                     (every robot's only grip must be a pad, or none)"
                        .into(),
                ));
            }
            let pads: Vec<PlannedPad> = spec
                .arms()
                .iter()
                .map(|a| PlannedPad {
                    grasp: *a.grips()[0].pad().expect("counted above"),
                    in_object: a.grips()[0].grip_in_object().rotation,
                })
                .collect();
            let lp = cell.problem(object.clone(), reference, g, states)?;
            let contacts = pads.iter().map(|p| pad_contact(p, rotation)).collect();
            return Ok(Engine::Friction {
                problem: FrictionProblem::new(object, *g, lp.robots().to_vec(), contacts)?,
                scratch: Vec::new(),
                solver: Box::new(FrictionSolver::new(FrictionSettings::default())),
                pads,
                why: None,
            });
        }
        Ok(if spec.arms().iter().all(|a| a.grips().len() == 1) {
            Engine::Separable {
                problem: cell.problem(object, reference, g, states)?,
                scratch: Vec::new(),
                solver: LoadSolver::with_method(spec.method(), &settings),
                bridge: LoadSolver::with_method(LoadMethod::PseudoInverse, &settings),
            }
        } else {
            Engine::Coupled {
                problem: cell.coupled_problem(object, reference, g, states)?,
                scratch: Vec::new(),
                solver: CoupledSolver::with_method(spec.method(), &settings),
                bridge: CoupledSolver::with_method(LoadMethod::PseudoInverse, &settings),
            }
        })
    }

    /// Robot `i`'s grip Jacobian in the current problem (6 × n_i, world-aligned at the grip
    /// point: `RobotTerms::jacobian`); `None` for a robot of the coupled problem (several grips).
    fn grip_jacobian(&self, i: usize) -> Option<&DMatrix<f64>> {
        match self {
            Engine::Friction { problem, .. } => Some(&problem.robots()[i].jacobian),
            Engine::Separable { problem, .. } => Some(&problem.robots()[i].jacobian),
            Engine::Coupled { .. } => None,
        }
    }

    /// Refills the problem for a new instant (`rotation`: the object's, world ← object).
    fn update(
        &mut self,
        cell: &mut CooperativeCell,
        object: ObjectState,
        reference: &Vector3<f64>,
        rotation: &Matrix3<f64>,
        g: &Vector3<f64>,
        states: &[JointState<'_>],
    ) -> Result<(), RunError> {
        match self {
            Engine::Friction {
                problem,
                scratch,
                pads,
                ..
            } => {
                if scratch.len() != pads.len() {
                    scratch.clear();
                    scratch.extend(problem.robots().iter().cloned());
                }
                cell.swap_terms_into(scratch, reference, g, states, |i, fresh| {
                    problem.set_robot(i, fresh)
                })?;
                for (i, pad) in pads.iter().enumerate() {
                    problem.set_pad(i, pad_contact(pad, rotation))?;
                }
                problem.set_object(object, *g)?;
            }
            Engine::Separable {
                problem, scratch, ..
            } => cell.update_problem(problem, scratch, object, reference, g, states)?,
            Engine::Coupled {
                problem, scratch, ..
            } => cell.update_coupled_problem(problem, scratch, object, reference, g, states)?,
        }
        Ok(())
    }

    /// Solves with the scenario's method (`bridge = false`) or the pseudo-inverse into `out`. A
    /// method that gives no share (`clarabel-full`: internal forces allowed) leaves NaN shares,
    /// which the records keep as "no share".
    fn distribute(&mut self, bridge: bool, out: &mut TickDistribution) -> Result<(), SolverError> {
        out.infeasible = None;
        match self {
            Engine::Friction {
                problem,
                solver,
                why,
                ..
            } => match solver.solve(problem)? {
                FrictionOutcome::Optimal(d) => {
                    // No shares: the pads' wrenches include the squeeze (internal forces).
                    out.alpha.iter_mut().for_each(|a| *a = f64::NAN);
                    for (dst, src) in out.torques.iter_mut().zip(&d.torques) {
                        dst.copy_from(src);
                    }
                    for (dst, p) in out.grip.iter_mut().zip(&d.pads) {
                        *dst = p.wrench;
                    }
                    out.pads.clear();
                    out.pads.extend_from_slice(&d.pads);
                    out.squeeze_reachable =
                        d.squeeze_reachability.verdict == loadshare_solver::Reachability::Reachable;
                }
                FrictionOutcome::Infeasible(reason) => {
                    *why = Some(reason.clone());
                    out.infeasible = Some(CoupledInfeasibility::NoDistribution {
                        backend: "friction",
                    });
                }
            },
            Engine::Separable {
                problem,
                solver,
                bridge: b,
                ..
            } => {
                let solver = if bridge { b } else { solver };
                match solver.solve(problem)? {
                    LoadOutcome::Optimal(d) => {
                        out.take(&d.alpha, problem.num_robots(), &d.torques, &d.grip_wrenches)
                    }
                    LoadOutcome::Infeasible(reason) => {
                        out.infeasible = Some(CoupledInfeasibility::Separable(reason.clone()))
                    }
                }
            }
            Engine::Coupled {
                problem,
                solver,
                bridge: b,
                ..
            } => {
                let solver = if bridge { b } else { solver };
                match solver.solve(problem)? {
                    CoupledOutcome::Optimal(d) => {
                        out.take(&d.alpha, problem.num_grips(), &d.torques, &d.grip_wrenches)
                    }
                    CoupledOutcome::Infeasible(reason) => out.infeasible = Some(reason.clone()),
                }
            }
        }
        Ok(())
    }

    /// `reason` in words, robots, joints and grips named by `cell`.
    fn describe(&self, reason: &CoupledInfeasibility, cell: &CooperativeCell) -> String {
        match (self, reason) {
            (
                Engine::Friction {
                    why: Some(w),
                    problem,
                    ..
                },
                _,
            ) => {
                let mut text = w.describe(cell).to_string();
                if let Some(joints) = joints_at_bounds_at_min_mu(problem, w, cell) {
                    text.push_str(&joints);
                }
                text
            }
            (Engine::Friction { why: None, .. }, r) => r.describe(None, cell).to_string(),
            (_, CoupledInfeasibility::Separable(r)) => r.describe(cell).to_string(),
            (Engine::Coupled { problem, .. }, r) => r.describe(Some(problem), cell).to_string(),
            (Engine::Separable { .. }, r) => r.describe(None, cell).to_string(),
        }
    }
}

/// What binds besides the cones of an infeasible friction tick: the joints at their torque
/// bounds in the optimal distribution at the smallest friction coefficient that works (the
/// certificate's search, `MinFriction::Found`), as "; at that mu, at their torque bounds:
/// robot `left` joint `wrist_1_joint` at tau_max, …". `None` when no μ was found or nothing
/// is at a bound. A joint is at its bound within 1e-3 of the bound's magnitude (at least
/// 1e-3 N·m): the search brackets the smallest μ to 1e-4 relative, so the torques there sit
/// that close to what binds.
fn joints_at_bounds_at_min_mu(
    problem: &FrictionProblem,
    why: &loadshare_solver::FrictionInfeasibility,
    names: &CooperativeCell,
) -> Option<String> {
    use loadshare_solver::{MinFriction, Names};
    let MinFriction::Found { scale, .. } = &why.min_friction else {
        return None;
    };
    let mut at_min = problem.clone();
    for i in 0..at_min.pads().len() {
        let mut pad = at_min.pads()[i];
        pad.mu *= scale;
        at_min.set_pad(i, pad).ok()?;
    }
    let mut solver = FrictionSolver::new(FrictionSettings {
        search_min_mu: false,
        ..FrictionSettings::default()
    });
    let FrictionOutcome::Optimal(d) = solver.solve(&at_min).ok()? else {
        return None;
    };
    let mut found = Vec::new();
    for (r, (terms, tau)) in at_min.robots().iter().zip(&d.torques).enumerate() {
        for j in 0..tau.len() {
            for (bound, limit) in [("tau_min", terms.tau_min[j]), ("tau_max", terms.tau_max[j])] {
                if limit.is_finite() && (tau[j] - limit).abs() <= 1e-3 * limit.abs().max(1.0) {
                    found.push(format!(
                        "robot `{}` joint `{}` at {bound}",
                        names.robot(r).unwrap_or("?"),
                        names.joint(r, j).unwrap_or("?")
                    ));
                }
            }
        }
    }
    (!found.is_empty())
        .then(|| format!("; at that mu, at their torque bounds: {}", found.join(", ")))
}

/// The closed loop of one run, tick by tick (module docs): built by [`Runner::new`] (plans the
/// whole trajectory, builds the cell, the solver and the world at the planned t = 0 state),
/// advanced by [`Runner::tick`], ended by [`Runner::finish`]. [`run`] drives it to the end.
pub struct Runner<'c> {
    spec: &'c CellSpec,
    tick: usize,
    t0: f64,
    plan: Plan,
    cell: CooperativeCell,
    /// The problem and the solvers: the scenario's method, and the weighted pseudo-inverse
    /// that bridges infeasible ticks ([`OnInfeasible::PseudoInverse`]).
    engine: Engine,
    dist: TickDistribution,
    projectors: InternalProjectors,
    /// [`Feedback::External`]'s correction of the servo (`None` for [`Feedback::Joint`]).
    cancel: Option<InternalCancel>,
    /// Per grip: a friction pad's μ (0 for a weld) and its inward normal in the object frame
    /// (the grip frame's z), for the pad columns of the records.
    pad_mu: Vec<f64>,
    pad_normals: Vec<Vector3<f64>>,
    world: World,
    /// Arm `i`'s handle in the world.
    world_robots: Vec<RobotHandle>,
    /// Grip `k`'s grasp in the world (grips robot by robot, [`Records::grips`] order).
    world_grasps: Vec<WorldGrip>,
    /// The ticks not yet handed to `sink` (every tick of an in-memory run).
    records: Records,
    /// Where a streaming run hands its records, [`CHUNK_TICKS`] at a time.
    sink: Option<&'c mut dyn RecordSink>,
    status: Option<RunStatus>,
    // Per-tick buffers (no allocation in a tick).
    mid_q: Vec<Vec<f64>>,
    mid_qd: Vec<Vec<f64>>,
    mid_qdd: Vec<Vec<f64>>,
    tau_cmd: Vec<Vec<f64>>,
    kp: Vec<Vec<f64>>,
    kd: Vec<Vec<f64>>,
    loop_time: f64,
    /// Every arm's joint state before the first tick of `records`: when the clock started
    /// (after the pre-roll), then the last tick handed to the sink (the arm-dynamics estimate
    /// steps from it).
    prev_q: Vec<Vec<f64>>,
    prev_qd: Vec<Vec<f64>>,
}

/// A grip in the world: a weld, or a friction pad (issue #16).
#[derive(Clone, Copy, Debug)]
enum WorldGrip {
    Weld(GraspHandle),
    Pad(loadshare_world::PadHandle),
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
    /// Plans `spec`'s trajectory and builds the cell, the solver and the world (errors are
    /// bad input). The run keeps every record in memory ([`Runner::finish`] returns them).
    pub fn new(spec: &'c CellSpec) -> Result<Self, RunError> {
        Self::build(spec, None)
    }

    /// The same run streaming its records: every [`CHUNK_TICKS`] ticks, and at the end, the
    /// ticks recorded are handed to `sink` and dropped, so that memory does not grow with the
    /// run's length (the plan is still held whole: it is made before the first tick). Its
    /// [`Runner::finish`] returns the run's description with no tick.
    pub fn streaming(spec: &'c CellSpec, sink: &'c mut dyn RecordSink) -> Result<Self, RunError> {
        Self::build(spec, Some(sink))
    }

    fn build(spec: &'c CellSpec, sink: Option<&'c mut dyn RecordSink>) -> Result<Self, RunError> {
        let ticks = spec.ticks();
        let (dt, g, l) = (spec.dt(), *spec.gravity(), spec.arms().len());
        check_memory(spec, sink.is_some())?;
        let plan_start = Instant::now();
        let plan = Plan::new(spec)?;
        let plan_time = plan_start.elapsed().as_secs_f64();

        let mut cell = CooperativeCell::new(spec);
        let zeros = || {
            spec.arms()
                .iter()
                .map(|a| vec![0.0; a.dof()])
                .collect::<Vec<_>>()
        };
        let (mut mid_q, mut mid_qd, mut mid_qdd) = (zeros(), zeros(), zeros());
        fill_mid(&plan, 0, &mut mid_q, &mut mid_qd, &mut mid_qdd);
        let t0 = plan.sample(0).t;
        let s_mid = plan.trajectory().sample(t0 + 0.5 * dt);
        let states: Vec<JointState<'_>> = (0..l)
            .map(|i| JointState {
                q: &mid_q[i],
                qd: &mid_qd[i],
                qdd: &mid_qdd[i],
            })
            .collect();
        let engine = Engine::new(
            spec,
            &mut cell,
            object_state(spec.object(), &s_mid),
            &s_mid.position,
            &s_mid.rotation,
            &states,
        )?;
        drop(states);
        // `CellSpec` lets `External` through only with one grip per robot, which is never
        // the coupled problem: the correction reads each robot's one grip Jacobian.
        if spec.feedback() == Feedback::External && engine.grip_jacobian(0).is_none() {
            return Err(RunError::Unsupported(
                "feedback = \"external\" with a robot of several grips".into(),
            ));
        }
        // Grips, robot by robot: the solver's, the world's and the records' order.
        let grips: Vec<GripName> = spec
            .arms()
            .iter()
            .enumerate()
            .flat_map(|(i, a)| {
                a.grips().iter().map(move |g| GripName {
                    robot: i,
                    name: g.name().to_string(),
                })
            })
            .collect();
        let n_grips = grips.len();
        let pad_grips: Vec<usize> = spec
            .arms()
            .iter()
            .flat_map(|a| a.grips())
            .enumerate()
            .filter(|(_, g)| g.pad().is_some())
            .map(|(i, _)| i)
            .collect();
        let dist = TickDistribution {
            infeasible: None,
            alpha: vec![0.0; n_grips],
            torques: spec
                .arms()
                .iter()
                .map(|a| DVector::zeros(a.dof()))
                .collect(),
            grip: vec![Vector6::zeros(); n_grips],
            pads: Vec::with_capacity(n_grips),
            squeeze_reachable: true,
        };
        let projectors = InternalProjectors::new(spec)?;

        let mut builder = WorldBuilder::new(
            WorldSettings {
                dt,
                substeps: spec.substeps(),
                pgs_iterations: spec.pgs_iterations(),
                stabilization_iterations: spec.stabilization_iterations(),
                // Speculative contacts for what can close the gap within one step at 2 m/s.
                prediction_distance: loadshare_world::PREDICTION_SPEED * dt,
                // Estimated after the run from the recorded states (`finish`), off the tick.
                arm_dynamics_estimate: false,
                mesh_collision: spec.mesh_collision(),
                // Pads need the contact model that holds a friction grasp (`loadshare_world::pad`).
                contacts: if spec.has_pads() {
                    loadshare_world::ContactSettings::FRICTION_GRASP
                } else {
                    loadshare_world::ContactSettings::RAPIER
                },
                gravity: g,
                ground: spec.ground(),
                ..WorldSettings::default()
            },
            spec.object().clone(),
            plan.sample(0).placement(),
        );
        let world_robots: Vec<RobotHandle> = spec
            .arms()
            .iter()
            .enumerate()
            .map(|(i, a)| {
                builder.robot(RobotSpec {
                    name: a.name().to_string(),
                    model: Arc::clone(a.model()),
                    base: *a.base(),
                    q0: plan.arm(i).q(0).to_vec(),
                })
            })
            .collect();
        let mut world_grasps: Vec<WorldGrip> = Vec::with_capacity(n_grips);
        for (a, &robot) in spec.arms().iter().zip(&world_robots) {
            for g in a.grips() {
                world_grasps.push(match g.pad() {
                    None => WorldGrip::Weld(builder.grasp(GraspSpec {
                        robot,
                        frame: g.frame(),
                        grip_in_object: *g.grip_in_object(),
                    })),
                    Some(p) => WorldGrip::Pad(builder.pad(loadshare_world::PadSpec {
                        robot,
                        frame: g.frame(),
                        grip_in_object: *g.grip_in_object(),
                        half_size: [0.5 * p.size[0], 0.5 * p.size[1]],
                        thickness: p.thickness,
                        friction: p.mu,
                    })),
                });
            }
        }
        let mut world = builder.build()?;
        for (arm, &h) in plan.arms().iter().zip(&world_robots) {
            world.set_joint_state(h, arm.q(0), arm.qd(0))?;
        }
        let s0 = plan.sample(0);
        world.set_object_velocity(&s0.velocity, &s0.angular_velocity);

        // Every tick's room up front (checked by `check_memory`): no reallocation, whose peak
        // would be twice a series, in the middle of a run.
        let reserved = if sink.is_some() {
            CHUNK_TICKS.min(ticks)
        } else {
            ticks
        };
        let records = Records {
            dt,
            stride: 1,
            robots: spec.arms().iter().map(|a| a.name().to_string()).collect(),
            grips,
            joint_names: spec
                .arms()
                .iter()
                .map(|a| a.model().joint_names().map(str::to_string).collect())
                .collect(),
            bounds: spec
                .arms()
                .iter()
                .map(|a| (a.tau_min().to_vec(), a.tau_max().to_vec()))
                .collect(),
            ticks: Vec::with_capacity(reserved),
            object: Vec::with_capacity(reserved),
            arms: spec
                .arms()
                .iter()
                .map(|a| ArmSeries::with_capacity(a.dof(), reserved))
                .collect(),
            grasps: Vec::with_capacity(reserved * n_grips),
            pad_grips: pad_grips.clone(),
            pads: Vec::with_capacity(reserved * pad_grips.len()),
            contacts: Vec::new(),
            wall_time: 0.0,
            plan_time,
            diagnostics: world.diagnostics().to_vec(),
        };
        let mut runner = Self {
            spec,
            tick: 0,
            t0,
            plan,
            cell,
            engine,
            dist,
            projectors,
            cancel: (spec.feedback() == Feedback::External)
                .then(|| InternalCancel::new(spec.arms().iter().map(|a| a.dof()))),
            pad_mu: spec
                .arms()
                .iter()
                .flat_map(|a| a.grips().iter().map(|g| g.pad().map_or(0.0, |p| p.mu)))
                .collect(),
            pad_normals: spec
                .arms()
                .iter()
                .flat_map(|a| {
                    a.grips()
                        .iter()
                        .map(|g| g.grip_in_object().rotation.column(2).into_owned())
                })
                .collect(),
            world,
            world_robots,
            world_grasps,
            records,
            sink,
            status: None,
            mid_q,
            mid_qd,
            mid_qdd,
            tau_cmd: zeros(),
            kp: zeros(),
            kd: zeros(),
            loop_time: 0.0,
            prev_q: zeros(),
            prev_qd: zeros(),
        };
        runner.pre_roll()?;
        for (i, &h) in runner.world_robots.iter().enumerate() {
            runner.prev_q[i].copy_from_slice(runner.world.joint_positions(h));
            runner.prev_qd[i].copy_from_slice(runner.world.joint_velocities(h));
        }
        Ok(runner)
    }

    /// Ticks the run will take if nothing stops it.
    pub fn ticks(&self) -> usize {
        self.spec.ticks()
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

    /// Wall time of the simulation loop so far (s): every [`Runner::tick`]'s own work, without
    /// the hand-overs to the sink (the arm-dynamics estimate of each chunk and the sink's own
    /// work), which is what the real-time factor divides by.
    pub fn loop_time(&self) -> f64 {
        self.loop_time
    }

    /// One bare Rapier step of this run's world with the last tick's commands
    /// ([`World::step_rapier_only`]): no plan, solve, actuation, sensing or recording, and no
    /// tick counted. For benchmarks only (`cargo bench --bench tick`,
    /// `runner_rapier_step_two_ur5`): the denominator of the tick's overhead ratio, on the
    /// same world and settings as the tick.
    pub fn step_rapier_only(&mut self) {
        self.world.step_rapier_only();
    }

    /// One whole world step with the last tick's commands ([`World::step`]: actuation, the
    /// Rapier step, sensing), without the plan, the solve, the servo command or the recording.
    /// The world counts the step; the runner does not, so the run must not go on after it.
    /// For benchmarks only (`cargo bench --bench tick`, `runner_world_step_two_ur5`): between
    /// the bare step and the tick, it splits the tick's overhead into the world's own stages
    /// and ours. Errors as [`World::step`] does.
    pub fn step_world_only(&mut self) -> Result<(), WorldError> {
        self.world.step()
    }

    /// The records not yet handed to the sink: every tick so far of an in-memory run. Between
    /// ticks they hold what each tick computed and measured; the planned states, the tracking
    /// errors, the internal-force norms, the pads' squeezes and the arm-dynamics estimates are
    /// filled at the hand-over and by [`Runner::finish`] (off the tick).
    pub fn records(&self) -> &Records {
        &self.records
    }

    /// Stops the run before its next tick from outside (a signal, a user's stop): the status
    /// becomes [`RunStatus::Interrupted`] with `reason`, and everything recorded so far is kept.
    /// No effect on a run that has already ended.
    pub fn interrupt(&mut self, reason: impl Into<String>) {
        if self.status.is_none() {
            self.status = Some(RunStatus::Interrupted {
                tick: self.tick,
                time: self.t0 + self.tick as f64 * self.spec.dt(),
                reason: reason.into(),
            });
        }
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
        if self.status.is_none() && self.tick == self.spec.ticks() {
            self.status = Some(RunStatus::Completed);
        }
        if self.records.len() == CHUNK_TICKS && self.sink.is_some() {
            self.hand_over();
        }
        Ok(if self.status.is_some() {
            TickOutcome::Done
        } else {
            TickOutcome::Running
        })
    }

    fn tick_inner(&mut self) -> Result<(), RunError> {
        let spec = self.spec;
        let (dt, g, l, k) = (spec.dt(), *spec.gravity(), spec.arms().len(), self.tick);
        let t = self.t0 + k as f64 * dt;
        // 2. The problem at the step's midpoint.
        fill_mid(
            &self.plan,
            k,
            &mut self.mid_q,
            &mut self.mid_qd,
            &mut self.mid_qdd,
        );
        let s_mid = self.plan.trajectory().sample(t + 0.5 * dt);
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
            self.engine.update(
                &mut self.cell,
                object_state(spec.object(), &s_mid),
                &s_mid.position,
                &s_mid.rotation,
                &g,
                slice,
            )?;
        }
        self.engine.distribute(false, &mut self.dist)?;
        let mut infeasible = false;
        if let Some(reason) = self.dist.infeasible.take() {
            let stop = |reason: CoupledInfeasibility, engine: &Engine| {
                let mut text = engine.describe(&reason, &self.cell);
                if spec.torque_margin() > 0.0 {
                    text.push_str(&format!(
                        " [the plan's bounds are {:.0} % of each actuator limit: the rest is left \
                         to the feedback]",
                        100.0 * (1.0 - spec.torque_margin())
                    ));
                }
                RunStatus::Infeasible {
                    tick: k,
                    time: t,
                    reason,
                    text,
                }
            };
            match spec.on_infeasible() {
                OnInfeasible::Stop => {
                    self.status = Some(stop(reason, &self.engine));
                    return Ok(());
                }
                OnInfeasible::PseudoInverse => {
                    infeasible = true;
                    self.engine.distribute(true, &mut self.dist)?;
                    if let Some(reason) = self.dist.infeasible.take() {
                        self.status = Some(stop(reason, &self.engine));
                        return Ok(());
                    }
                }
            }
        }
        let solver_ns = solve_start.elapsed().as_nanos() as u64;

        // 3. Feedback towards the plan at t_{k+1}, clamped.
        self.cancel_internal_feedback(&s_mid.rotation)?;
        let clamps = self.command(k + 1)?;

        // 4. The world.
        if let Err(e) = self.world.step() {
            self.status = Some(RunStatus::Diverged {
                tick: k,
                time: t + dt,
                reason: e.to_string(),
            });
            return Ok(());
        }
        self.record(k, t, solver_ns, infeasible, clamps);
        self.tick += 1;
        self.check_pads(k, t + dt);
        Ok(())
    }

    /// Stops the run with [`RunStatus::Slip`] when a friction pad slipped beyond the scenario's
    /// `slip_limit` over the object, or lost contact, in the tick just recorded.
    fn check_pads(&mut self, k: usize, time: f64) {
        let limit = self.spec.slip_limit();
        for (i, grip) in self.world_grasps.iter().enumerate() {
            let WorldGrip::Pad(h) = *grip else { continue };
            let m = self.world.pad(h);
            let name = &self.records.grips[i].name;
            let why = if m.points == 0 || m.normal_force <= 0.0 {
                format!("pad `{name}` lost contact with the object")
            } else if m.slip > limit {
                format!(
                    "pad `{name}` slipped {} mm over the object, beyond the slip_limit of {} mm",
                    loadshare_numfmt::significant(1e3 * m.slip, 3),
                    loadshare_numfmt::significant(1e3 * limit, 3)
                )
            } else {
                continue;
            };
            self.status = Some(RunStatus::Slip {
                tick: k,
                time,
                reason: why,
            });
            return;
        }
    }

    /// [`Feedback::External`]: the correction that cancels the internal part of the last
    /// step's servo torques (`crate::feedback`), from this tick's grip Jacobians and the
    /// object's planned rotation `r` (world ← object). Nothing for [`Feedback::Joint`].
    fn cancel_internal_feedback(&mut self, r: &Matrix3<f64>) -> Result<(), RunError> {
        let Some(cancel) = &mut self.cancel else {
            return Ok(());
        };
        let (engine, world, robots) = (&self.engine, &self.world, &self.world_robots);
        cancel.update(
            |i| {
                engine
                    .grip_jacobian(i)
                    .expect("checked when the runner was built: not the coupled problem")
            },
            |i| world.servo_torques(robots[i]),
            r,
            &self.projectors.euclidean,
        )?;
        Ok(())
    }

    /// Stage 3: the commands of every arm for the next step: the feed-forward torques of
    /// `self.dist` and the servo towards the plan at tick `reference`, clamped to the bounds
    /// (module docs). Returns the clamped joint count.
    fn command(&mut self, reference: usize) -> Result<u32, RunError> {
        let dt = self.spec.dt();
        let mut clamps = 0u32;
        for (i, arm) in self.spec.arms().iter().enumerate() {
            let h = self.world_robots[i];
            let q = self.world.joint_positions(h);
            let qd = self.world.joint_velocities(h);
            let q_ref = self.plan.arm(i).q(reference);
            let qd_ref = self.plan.arm(i).qd(reference);
            let (kp, kd) = (arm.kp(), arm.kd());
            let (tau_min, tau_max) = (arm.tau_min(), arm.tau_max());
            let cancel = self.cancel.as_ref().map(|c| c.torques(i));
            for j in 0..arm.dof() {
                let ff = self.dist.torques[i][j] + cancel.map_or(0.0, |c| c[j]);
                let predicted =
                    ff + kp[j] * (q_ref[j] - q[j] - dt * qd[j]) + kd[j] * (qd_ref[j] - qd[j]);
                let (lo, hi) = (tau_min[j], tau_max[j]);
                if predicted < lo || predicted > hi {
                    clamps += 1;
                    self.tau_cmd[i][j] = predicted.clamp(lo, hi);
                    self.kp[i][j] = 0.0;
                    self.kd[i][j] = 0.0;
                } else {
                    self.tau_cmd[i][j] = ff;
                    self.kp[i][j] = kp[j];
                    self.kd[i][j] = kd[j];
                }
            }
            self.world.set_torques(h, &self.tau_cmd[i])?;
            self.world
                .set_servo(h, q_ref, qd_ref, &self.kp[i], &self.kd[i])?;
        }
        Ok(clamps)
    }

    /// The pre-roll ([`CellSpec::pre_roll`]): `pre_roll_ticks` steps of the static hold at the
    /// first waypoint, before the clock starts and unrecorded. The distribution is the one of
    /// the object at rest there (the plan's state at t = 0, where the quintic time scaling has
    /// zero velocity and acceleration), the servo holds the planned t = 0 joint state. A hold
    /// the solver calls infeasible is bridged as the scenario says, or skipped (the first tick
    /// then reports it); a hold that diverges stops the run at tick 0 with the reason.
    fn pre_roll(&mut self) -> Result<(), RunError> {
        let n = self.spec.pre_roll_ticks();
        if n == 0 {
            return Ok(());
        }
        let spec = self.spec;
        let g = *spec.gravity();
        let s0 = *self.plan.sample(0);
        // The hold: the t = 0 state itself (not the midpoint of the first step).
        for (i, arm) in self.plan.arms().iter().enumerate() {
            self.mid_q[i].copy_from_slice(arm.q(0));
            self.mid_qd[i].copy_from_slice(arm.qd(0));
            self.mid_qdd[i].copy_from_slice(arm.qdd(0));
        }
        let states: Vec<JointState<'_>> = (0..spec.arms().len())
            .map(|i| JointState {
                q: &self.mid_q[i],
                qd: &self.mid_qd[i],
                qdd: &self.mid_qdd[i],
            })
            .collect();
        self.engine.update(
            &mut self.cell,
            object_state(spec.object(), &s0),
            &s0.position,
            &s0.rotation,
            &g,
            &states,
        )?;
        drop(states);
        self.engine.distribute(false, &mut self.dist)?;
        if self.dist.infeasible.take().is_some() {
            if spec.on_infeasible() == OnInfeasible::Stop {
                return Ok(());
            }
            self.engine.distribute(true, &mut self.dist)?;
            if self.dist.infeasible.take().is_some() {
                return Ok(());
            }
        }
        for _ in 0..n {
            self.cancel_internal_feedback(&s0.rotation)?;
            self.command(0)?;
            if let Err(e) = self.world.step() {
                self.status = Some(RunStatus::Diverged {
                    tick: 0,
                    time: self.t0,
                    reason: format!(
                        "in the pre-roll (the {} s static hold before t = 0): {e}",
                        loadshare_numfmt::significant(spec.pre_roll(), 3)
                    ),
                });
                return Ok(());
            }
        }
        self.world.restart_clock();
        Ok(())
    }

    /// [`Runner::complete_records`]; its only failure, a recorded grip wrench that is not finite
    /// (which the world's and the solver's own checks stop first), ends the run as diverged.
    fn complete_or_diverge(&mut self) {
        if let Err(e) = self.complete_records()
            && !matches!(self.status, Some(RunStatus::Diverged { .. }))
        {
            self.status = Some(RunStatus::Diverged {
                tick: self.tick,
                time: self.t0 + self.tick as f64 * self.spec.dt(),
                reason: format!("a recorded grip wrench: {e}"),
            });
        }
    }

    /// Fills, off the tick (at each hand-over and in [`Runner::finish`]), what [`Runner::record`]
    /// leaves to it for the ticks not yet handed over (the last `records.len()` ticks, tick `k`
    /// ending at plan sample `k + 1`): the planned object state and the object's tracking errors,
    /// the planned joint states, and the norms of the internal parts of the planned and the
    /// measured grip wrenches (with each pad's squeeze). A controller's loop logs what it
    /// computed and measured; what the plan already holds, and what follows from the log, is
    /// batch work.
    fn complete_records(&mut self) -> Result<(), GraspError> {
        let records = &mut self.records;
        let len = records.ticks.len();
        let first = self.tick - len;
        let l = self.world_grasps.len();
        for j in 0..len {
            let k = first + j;
            let s1 = self.plan.sample(k + 1);
            let o = &mut records.object[j];
            let [w, x, y, z] = o.sim_quaternion;
            // The same unit quaternion the world measured, so the same rotation matrix.
            let sim_rotation = UnitQuaternion::new_unchecked(Quaternion::new(w, x, y, z))
                .to_rotation_matrix()
                .into_inner();
            o.plan_position = s1.position;
            o.plan_quaternion = World::quaternion_of(&s1.rotation);
            o.plan_velocity = s1.velocity;
            o.plan_angular_velocity = s1.angular_velocity;
            o.plan_acceleration = s1.acceleration;
            o.plan_angular_acceleration = s1.angular_acceleration;
            o.position_error = (o.sim_position - s1.position).norm();
            o.orientation_error = rotation_angle(&s1.rotation, &sim_rotation);
            let grasps = &records.grasps[j * l..(j + 1) * l];
            let (pe, ps) = self
                .projectors
                .norms(&s1.rotation, grasps.iter().map(|g| g.planned))?;
            let pad_grips = &records.pad_grips;
            let p = pad_grips.len();
            let pads = &mut records.pads[j * p..(j + 1) * p];
            self.projectors
                .fill_squeezes(pads, pad_grips, &self.pad_normals, |p| &mut p.plan_squeeze);
            let (me, ms) = self
                .projectors
                .norms(&sim_rotation, grasps.iter().map(|g| g.measured))?;
            self.projectors
                .fill_squeezes(pads, pad_grips, &self.pad_normals, |p| &mut p.sim_squeeze);
            let info = &mut records.ticks[j];
            info.internal_planned_euclidean = pe;
            info.internal_planned_stiffness = ps;
            info.internal_measured_euclidean = me;
            info.internal_measured_stiffness = ms;
        }
        for (a, arm) in records.arms.iter_mut().zip(self.plan.arms()) {
            for k in first..first + len {
                a.q_plan.extend_from_slice(arm.q(k + 1));
                a.qd_plan.extend_from_slice(arm.qd(k + 1));
                a.qdd_plan.extend_from_slice(arm.qdd(k + 1));
            }
        }
        Ok(())
    }

    /// The arm-dynamics estimate of the ticks in `records` (off the tick: at each hand-over
    /// and in [`Runner::finish`]): tick `k` of arm `i` steps from the state recorded at tick
    /// `k − 1` (before the first, `prev_q`, `prev_qd`: the state the clock started from or the
    /// last tick handed over) with the torques recorded at tick `k`; then `prev_q`, `prev_qd`
    /// become the last tick's.
    fn estimate_grip_wrenches_from_dynamics(&mut self) {
        let (dt, g) = (self.spec.dt(), *self.spec.gravity());
        let records = &mut self.records;
        let l = records.num_grasps();
        let mut first_grip = 0;
        for (i, arm) in self.spec.arms().iter().enumerate() {
            let n = arm.dof();
            let mut estimator = loadshare_world::ArmDynamicsEstimator::new(arm.model());
            let series = &records.arms[i];
            let frames: Vec<_> = arm.grips().iter().map(|g| g.frame()).collect();
            let m = frames.len();
            let mut wrenches = vec![Vector6::zeros(); m];
            for k in 0..records.ticks.len() {
                let (q_prev, qd_prev) = if k == 0 {
                    (&self.prev_q[i][..], &self.prev_qd[i][..])
                } else {
                    (
                        &series.q[(k - 1) * n..k * n],
                        &series.qd[(k - 1) * n..k * n],
                    )
                };
                let step = loadshare_world::ArmStep {
                    q_prev,
                    qd_prev,
                    qd: &series.qd[k * n..(k + 1) * n],
                    tau_applied: &series.tau[k * n..(k + 1) * n],
                };
                let solved = if m == 1 {
                    match estimator.estimate(arm.model(), frames[0], arm.base(), &g, dt, &step) {
                        Ok(Some(w)) => {
                            wrenches[0] = w;
                            true
                        }
                        _ => false,
                    }
                } else {
                    estimator
                        .estimate_grips(
                            arm.model(),
                            &frames,
                            arm.base(),
                            &g,
                            dt,
                            &step,
                            &mut wrenches,
                        )
                        .unwrap_or(false)
                };
                for (c, w) in wrenches.iter().enumerate() {
                    records.grasps[k * l + first_grip + c].measured_dynamics = if solved {
                        *w
                    } else {
                        Vector6::from_element(f64::NAN)
                    };
                }
            }
            first_grip += m;
            if let Some(k) = records.len().checked_sub(1) {
                self.prev_q[i].copy_from_slice(series.row(&series.q, k));
                self.prev_qd[i].copy_from_slice(series.row(&series.qd, k));
            }
        }
    }

    /// Hands the ticks recorded to the sink (their arm-dynamics estimate first) and drops them.
    fn hand_over(&mut self) {
        self.complete_or_diverge();
        self.estimate_grip_wrenches_from_dynamics();
        self.records.wall_time = self.loop_time;
        if let Some(sink) = self.sink.as_deref_mut() {
            sink.record(&self.records);
            self.records.clear_ticks();
        }
    }

    /// Records tick `k` (ending at `t + dt`): what the tick computed or measured. What the
    /// plan already holds (the planned object and joint states at the tick's end) and what is
    /// derived from the recorded values (the object's tracking errors, the internal-force
    /// norms, each pad's squeeze) are filled off the tick, by [`Runner::complete_records`].
    fn record(&mut self, k: usize, t: f64, solver_ns: u64, infeasible: bool, clamps: u32) {
        let dt = self.spec.dt();
        let world = &self.world;
        let records = &mut self.records;
        let o = world.object_state();
        records.object.push(ObjectTick {
            // Filled in by `complete_records`, from the plan.
            plan_position: Vector3::zeros(),
            plan_quaternion: [1.0, 0.0, 0.0, 0.0],
            plan_velocity: Vector3::zeros(),
            plan_angular_velocity: Vector3::zeros(),
            plan_acceleration: Vector3::zeros(),
            plan_angular_acceleration: Vector3::zeros(),
            sim_position: o.position,
            sim_quaternion: o.quaternion,
            sim_velocity: o.velocity,
            sim_angular_velocity: o.angular_velocity,
            position_error: 0.0,
            orientation_error: 0.0,
        });
        for (i, a) in records.arms.iter_mut().enumerate() {
            let h = self.world_robots[i];
            a.q.extend_from_slice(world.joint_positions(h));
            a.qd.extend_from_slice(world.joint_velocities(h));
            a.tau_ff.extend_from_slice(self.dist.torques[i].as_slice());
            match &self.cancel {
                None => a.tau_fb.extend_from_slice(world.servo_torques(h)),
                // What the servo applied, and the correction that cancels its internal part.
                Some(c) => a.tau_fb.extend(
                    world
                        .servo_torques(h)
                        .iter()
                        .zip(c.torques(i))
                        .map(|(s, c)| s + c),
                ),
            }
            a.tau.extend_from_slice(world.applied_torques(h));
        }
        for (i, &h) in self.world_grasps.iter().enumerate() {
            // A pad's "closure" is its slip over the object and its twist about the normal.
            let (wrench, distance, angle) = match h {
                WorldGrip::Weld(h) => {
                    let gm = world.grasp(h);
                    (gm.wrench_joint, gm.closure_distance, gm.closure_angle)
                }
                WorldGrip::Pad(h) => {
                    let pm = world.pad(h);
                    (pm.wrench, pm.slip, pm.twist.abs())
                }
            };
            if let WorldGrip::Pad(h) = h {
                // A cell of pads plans every grip as a pad (`Engine::new`), every tick.
                let (plan, pm, mu) = (&self.dist.pads[i], world.pad(h), self.pad_mu[i]);
                let f = &plan.pad_frame_wrench;
                records.pads.push(PadTick {
                    plan_normal_force: plan.normal_force,
                    sim_normal_force: pm.normal_force,
                    plan_friction_margin: mu * f[2] - f[0].hypot(f[1]),
                    sim_friction_margin: mu * pm.normal_force - pm.tangential_force,
                    plan_corner_margin: plan.true_friction_margin,
                    // Filled in by `complete_records`, from the internal parts.
                    plan_squeeze: 0.0,
                    sim_squeeze: 0.0,
                    plan_centre_of_pressure: plan.centre_of_pressure,
                    sim_centre_of_pressure: [pm.centre_of_pressure.x, pm.centre_of_pressure.y],
                    sim_contact_points: pm.contact_points.map(|p| [p.x, p.y]),
                    sim_points: pm.points.min(loadshare_world::MAX_PAD_POINTS),
                });
            }
            records.grasps.push(GraspTick {
                alpha: self.dist.alpha[i],
                planned: self.dist.grip[i],
                measured: wrench,
                // Filled in by `finish` from the recorded states.
                measured_dynamics: Vector6::zeros(),
                closure_distance: distance,
                closure_angle: angle,
            });
        }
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
            // Filled in by `complete_records`.
            internal_planned_euclidean: InternalNorms::default(),
            internal_measured_euclidean: InternalNorms::default(),
            internal_planned_stiffness: None,
            internal_measured_stiffness: None,
            squeeze_reachable: (!self.dist.pads.is_empty()).then_some(self.dist.squeeze_reachable),
        });
    }

    /// Ends the run: how it ended and everything recorded (a streaming run hands its last
    /// ticks to its sink and returns the run's description with no tick). The arm-dynamics
    /// estimate of every grip wrench is computed off the tick, from the recorded joint states
    /// and torques (the same computation as the world's per-step estimate,
    /// `loadshare_world::ArmDynamicsEstimator`); NaN where `J Jᵀ` is singular.
    pub fn finish(mut self) -> RunOutput {
        if self.sink.is_some() {
            self.hand_over();
        } else {
            self.complete_or_diverge();
            self.estimate_grip_wrenches_from_dynamics();
        }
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
fn object_state(object: &Object, s: &ObjectSample) -> ObjectState {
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
    plan: &Plan,
    k: usize,
    mq: &mut [Vec<f64>],
    mqd: &mut [Vec<f64>],
    mqdd: &mut [Vec<f64>],
) {
    for (i, arm) in plan.arms().iter().enumerate() {
        let (q0, q1) = (arm.q(k), arm.q(k + 1));
        let (qd0, qd1) = (arm.qd(k), arm.qd(k + 1));
        let (qdd0, qdd1) = (arm.qdd(k), arm.qdd(k + 1));
        for j in 0..arm.dof() {
            mq[i][j] = 0.5 * (q0[j] + q1[j]);
            mqd[i][j] = 0.5 * (qd0[j] + qd1[j]);
            mqdd[i][j] = 0.5 * (qdd0[j] + qdd1[j]);
        }
    }
}

/// Runs `spec` to the end or to a stop; `progress` is called after every tick with
/// `(tick, ticks)`.
pub fn run(spec: &CellSpec, mut progress: impl FnMut(usize, usize)) -> Result<RunOutput, RunError> {
    let mut runner = Runner::new(spec)?;
    let ticks = runner.ticks();
    while runner.tick()? == TickOutcome::Running {
        progress(runner.ticks_done(), ticks);
    }
    progress(runner.ticks_done(), ticks);
    Ok(runner.finish())
}
