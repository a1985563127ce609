//! What a run records, tick by tick: the data model every output stage reads (summary,
//! plots, report, files). Below [`crate::run`](mod@crate::run), which fills it.
//!
//! Times: a tick `k` covers `[t_k, t_k + dt]`; [`TickInfo::t`] is its end, the time of the
//! recorded simulated state and of the planned state it is compared with. Frames: world,
//! SI units. Grip wrenches: robot on object, world axes, at the grip point (Choi–Lee eq. 1–4).

use loadshare_solver::CoupledInfeasibility;
use loadshare_world::Body;
use nalgebra::{Vector3, Vector6};

/// How a run ended.
#[derive(Clone, Debug, PartialEq)]
pub enum RunStatus {
    /// Every tick ran.
    Completed,
    /// The solver found no distribution within the bounds at tick `tick` (and
    /// [`crate::scenario::OnInfeasible::Stop`]).
    Infeasible {
        /// Tick index.
        tick: usize,
        /// Time at the start of the tick (s).
        time: f64,
        /// The solver's diagnostic (typed: which robot, joint and bound, with the numbers; for
        /// robots with one grip, [`CoupledInfeasibility::Separable`] holds Choi–Lee's reduction's
        /// reason).
        reason: CoupledInfeasibility,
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
    /// A friction pad slipped beyond the scenario's `slip_limit` or lost contact at tick `tick`
    /// (recorded): the friction grasp did not hold.
    Slip {
        /// Tick index.
        tick: usize,
        /// Time at the end of the tick (s).
        time: f64,
        /// Which grip, how far, the limit (or "lost contact").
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
    /// `completed`, `infeasible`, `diverged`, `slip` or `interrupted`.
    pub fn name(&self) -> &'static str {
        match self {
            RunStatus::Completed => "completed",
            RunStatus::Infeasible { .. } => "infeasible",
            RunStatus::Diverged { .. } => "diverged",
            RunStatus::Slip { .. } => "slip",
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
            | RunStatus::Slip { tick, time, reason }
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

/// A grip as the records name it: its robot (index into [`Records::robots`]) and its name.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct GripName {
    /// The robot holding it.
    pub robot: usize,
    /// The grip's name (the robot's for a robot's only grip).
    pub name: String,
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

/// A friction pad at one tick (issue #16): what the plan asked of its contact and what Rapier's
/// contact manifolds gave. Forces in N. The friction margins use the pad's true μ (not the
/// margined μ' the plan is held to), so a measured margin below 0 means that the contact force
/// left its friction cone; the planned one is at least `margin / (1 + margin)` of μ times the
/// normal force by construction.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PadTick {
    /// Planned normal force `n · f_plan` (the corners' `Σ c_jz`).
    pub plan_normal_force: f64,
    /// Measured normal force `n · f_sim` (the manifolds' impulses over the step, along the
    /// simulated pad's inward normal).
    pub sim_normal_force: f64,
    /// Planned friction margin of the pad's resultant force: `μ (n · f) − ‖f − n (n · f)‖`.
    pub plan_friction_margin: f64,
    /// Measured friction margin of the pad's resultant force, the same formula on the
    /// measured force. (How Rapier splits a flat contact over its manifold points is not
    /// unique, so the per-corner margin is only defined for the plan.)
    pub sim_friction_margin: f64,
    /// Planned per-corner friction margin: `min_j (μ c_jz − ‖(c_jx, c_jy)‖)` over the pad's four
    /// corner forces (`loadshare_solver::PadReport::true_friction_margin`), ≤ the resultant's.
    pub plan_corner_margin: f64,
    /// Planned squeeze: `n · f_int`, the pad's part of the Euclidean internal component
    /// `(I − G⁺G) F` of the planned grip wrenches, along the inward normal.
    pub plan_squeeze: f64,
    /// Measured squeeze: the same of the measured grip wrenches.
    pub sim_squeeze: f64,
    /// Planned centre of pressure in the pad frame (x, y; m).
    pub plan_centre_of_pressure: [f64; 2],
    /// Measured centre of pressure in the pad frame (x, y; m): the manifold points weighted by
    /// their normal force.
    pub sim_centre_of_pressure: [f64; 2],
    /// Measured contact points in the pad frame (x, y; m): the first `sim_points` of them
    /// (at most `loadshare_world::MAX_PAD_POINTS`) are the step's manifold points.
    pub sim_contact_points: [[f64; 2]; loadshare_world::MAX_PAD_POINTS],
    /// How many of `sim_contact_points` are set.
    pub sim_points: usize,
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
    /// For friction pads: the planned squeeze (the grasp set's internal part) lies in the
    /// internal forces the arms' torques can produce (Mercorelli's Theorem 1 with K = I,
    /// `loadshare_solver::SqueezeReachability`); `None` for welds.
    pub squeeze_reachable: Option<bool>,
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

    fn series_mut(&mut self) -> [&mut Vec<f64>; 8] {
        [
            &mut self.q,
            &mut self.qd,
            &mut self.q_plan,
            &mut self.qd_plan,
            &mut self.qdd_plan,
            &mut self.tau_ff,
            &mut self.tau_fb,
            &mut self.tau,
        ]
    }

    fn series(&self) -> [&Vec<f64>; 8] {
        [
            &self.q,
            &self.qd,
            &self.q_plan,
            &self.qd_plan,
            &self.qdd_plan,
            &self.tau_ff,
            &self.tau_fb,
            &self.tau,
        ]
    }

    fn clear(&mut self) {
        for s in self.series_mut() {
            s.clear();
        }
    }

    /// Appends row `k` of `from` (the same joints).
    fn push_row(&mut self, from: &ArmSeries, k: usize) {
        let n = self.n;
        for (dst, src) in self.series_mut().into_iter().zip(from.series()) {
            dst.extend_from_slice(&src[k * n..(k + 1) * n]);
        }
    }

    /// Keeps rows 0, 2, 4, …
    fn keep_even_rows(&mut self) {
        let n = self.n;
        for s in self.series_mut() {
            let rows = s.len() / n.max(1);
            let mut w = 0;
            for k in (0..rows).step_by(2) {
                s.copy_within(k * n..(k + 1) * n, w * n);
                w += 1;
            }
            s.truncate(w * n);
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

/// What a run recorded, tick by tick (state at the tick's end): the whole run
/// ([`crate::run::run`]), one chunk of consecutive ticks handed to a [`RecordSink`], or a
/// decimated [`History`] (every `stride`-th tick).
#[derive(Clone, Debug)]
pub struct Records {
    /// Control period (s).
    pub dt: f64,
    /// Ticks between two consecutive records: 1 for a run's records and its chunks, a power of
    /// two for a decimated [`History`].
    pub stride: usize,
    /// Robot names.
    pub robots: Vec<String>,
    /// The grips, robot by robot (a robot's only grip is named after it): the grasps of
    /// [`Records::grasps`], in this order.
    pub grips: Vec<GripName>,
    /// Joint names per robot, model order.
    pub joint_names: Vec<Vec<String>>,
    /// Torque bounds per robot (N·m): lower, upper.
    pub bounds: Vec<(Vec<f64>, Vec<f64>)>,
    /// Per record.
    pub ticks: Vec<TickInfo>,
    /// The object per tick.
    pub object: Vec<ObjectTick>,
    /// Per robot.
    pub arms: Vec<ArmSeries>,
    /// Per tick, per grip ([`Records::grips`] order): `grasps[tick][grip]` flattened as
    /// `tick * l + k`, `l` the number of grips.
    pub grasps: Vec<GraspTick>,
    /// The grips that are friction pads (indices into [`Records::grips`], ascending): the pads
    /// of [`Records::pads`], in this order.
    pub pad_grips: Vec<usize>,
    /// Per tick, per pad grip ([`Records::pad_grips`] order), flattened as `grasps`: each
    /// friction pad's forces, margins and squeeze (issue #16); empty in a run of welds. Read
    /// through [`Records::pad`].
    pub pads: Vec<PadTick>,
    /// Distinct contacts of the whole run so far (not only of these ticks).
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

    /// Number of grasps (grips of every robot: one per robot unless a robot has several).
    pub fn num_grasps(&self) -> usize {
        self.grips.len()
    }

    /// Grasp `k` (global grip index) at record `tick`.
    pub fn grasp(&self, tick: usize, k: usize) -> &GraspTick {
        &self.grasps[tick * self.grips.len() + k]
    }

    /// Grip `k`'s friction pad record at record `tick` (`None` for a weld; a pad grip has a
    /// record at every tick).
    pub fn pad(&self, tick: usize, k: usize) -> Option<&PadTick> {
        let j = self.pad_grips.iter().position(|&g| g == k)?;
        Some(&self.pads[tick * self.pad_grips.len() + j])
    }

    /// Grip `k`'s label in plots: its name, prefixed `robot/` when its robot has several grips
    /// (a robot's only grip is named after the robot).
    pub fn grip_label(&self, k: usize) -> String {
        let g = &self.grips[k];
        let robot = &self.robots[g.robot];
        if self.grips.iter().filter(|o| o.robot == g.robot).count() > 1 {
            format!("{robot}/{}", g.name)
        } else {
            g.name.clone()
        }
    }

    /// Time between two records (s): `dt × stride`.
    pub fn record_period(&self) -> f64 {
        self.dt * self.stride as f64
    }

    /// The same run's description (robots, joints, bounds, contacts, times, diagnostics) with
    /// no tick, room for `ticks` records.
    pub fn empty_like(&self, ticks: usize) -> Records {
        Records {
            dt: self.dt,
            stride: self.stride,
            robots: self.robots.clone(),
            grips: self.grips.clone(),
            joint_names: self.joint_names.clone(),
            bounds: self.bounds.clone(),
            ticks: Vec::with_capacity(ticks),
            object: Vec::with_capacity(ticks),
            arms: self
                .arms
                .iter()
                .map(|a| ArmSeries::with_capacity(a.n, ticks))
                .collect(),
            grasps: Vec::with_capacity(ticks * self.grips.len()),
            pad_grips: self.pad_grips.clone(),
            pads: Vec::with_capacity(ticks * self.pad_grips.len()),
            contacts: self.contacts.clone(),
            wall_time: self.wall_time,
            plan_time: self.plan_time,
            diagnostics: self.diagnostics.clone(),
        }
    }

    /// Drops every tick, keeping the run's description and the room.
    pub(crate) fn clear_ticks(&mut self) {
        self.ticks.clear();
        self.object.clear();
        self.grasps.clear();
        self.pads.clear();
        for a in &mut self.arms {
            a.clear();
        }
    }

    /// Appends record `k` of `from` (the same run's robots).
    pub fn push_record(&mut self, from: &Records, k: usize) {
        let l = self.grips.len();
        self.ticks.push(from.ticks[k]);
        self.object.push(from.object[k]);
        self.grasps
            .extend_from_slice(&from.grasps[k * l..(k + 1) * l]);
        let p = self.pad_grips.len();
        self.pads.extend_from_slice(&from.pads[k * p..(k + 1) * p]);
        for (a, b) in self.arms.iter_mut().zip(&from.arms) {
            a.push_row(b, k);
        }
    }

    /// Takes `from`'s description of the run so far: contacts, wall and planning times,
    /// diagnostics.
    pub fn take_description(&mut self, from: &Records) {
        self.contacts.clone_from(&from.contacts);
        self.wall_time = from.wall_time;
        self.plan_time = from.plan_time;
        self.diagnostics.clone_from(&from.diagnostics);
    }

    /// Keeps every second record (the first, the third, …): the stride doubles.
    fn halve(&mut self) {
        let l = self.grips.len();
        let n = self.len();
        let keep = |k: usize| k.is_multiple_of(2);
        let mut w = 0;
        for k in (0..n).filter(|&k| keep(k)) {
            self.ticks[w] = self.ticks[k];
            self.object[w] = self.object[k];
            self.grasps.copy_within(k * l..(k + 1) * l, w * l);
            let p = self.pad_grips.len();
            self.pads.copy_within(k * p..(k + 1) * p, w * p);
            w += 1;
        }
        self.ticks.truncate(w);
        self.object.truncate(w);
        self.grasps.truncate(w * l);
        self.pads.truncate(w * self.pad_grips.len());
        for a in &mut self.arms {
            a.keep_even_rows();
        }
        self.stride *= 2;
    }
}

/// Where a streaming run ([`crate::run::Runner::streaming`]) hands its records, one chunk of
/// consecutive ticks at a time, so that memory does not grow with the run's length: the
/// summary's accumulator, the CSV writers, the plots' [`History`].
pub trait RecordSink {
    /// The next chunk: ticks following the previous chunk's, arm-dynamics estimates filled in,
    /// the run's contacts so far. A sink that cannot use it (a full disk) keeps its error for
    /// its own end and lets the run go on.
    fn record(&mut self, chunk: &Records);
}

/// Records a [`History`] of `loadshare run --out` keeps for the plots and the report: every
/// tick of a run up to 16.4 s at 1 ms (each shipped scenario whole), a decimated history of a
/// longer one.
pub const HISTORY_TICKS: usize = 16_384;

/// A bounded history of a run for the plots and the report: every tick while at most
/// `capacity` fit, then every second, fourth, … tick (the stride doubles each time it fills:
/// [`Records::stride`]), and always the run's last tick. The summary's figures come from every
/// tick ([`crate::summary::SummaryAccumulator`]); only the plots and the replay are decimated.
#[derive(Debug)]
pub struct History {
    capacity: usize,
    kept: Option<Records>,
    /// The last tick seen (kept apart so the plots end where the run ended).
    last: Option<Records>,
    /// Ticks seen.
    seen: usize,
}

impl History {
    /// A history of at most `capacity` (≥ 2) records, plus the last tick.
    pub fn new(capacity: usize) -> Self {
        Self {
            capacity: capacity.max(2),
            kept: None,
            last: None,
            seen: 0,
        }
    }

    /// The kept records and the last tick, with the run's final description taken from
    /// `end` (the run's output records); `end` itself when no tick was seen.
    pub fn into_records(self, end: &Records) -> Records {
        let Some(mut kept) = self.kept else {
            return end.empty_like(0);
        };
        if let Some(last) = &self.last
            && !(self.seen - 1).is_multiple_of(kept.stride)
        {
            kept.push_record(last, 0);
        }
        kept.take_description(end);
        kept
    }
}

impl RecordSink for History {
    fn record(&mut self, chunk: &Records) {
        if chunk.is_empty() {
            return;
        }
        let kept = self
            .kept
            .get_or_insert_with(|| chunk.empty_like(self.capacity.min(1 << 16)));
        for k in 0..chunk.len() {
            if self.seen.is_multiple_of(kept.stride) {
                kept.push_record(chunk, k);
                if kept.len() == self.capacity {
                    kept.halve();
                }
            }
            self.seen += 1;
        }
        let last = self.last.get_or_insert_with(|| chunk.empty_like(1));
        last.clear_ticks();
        last.push_record(chunk, chunk.len() - 1);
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

#[cfg(test)]
mod tests {
    use super::*;

    /// Records of one 2-joint robot whose tick `k` carries `k` in every field the history
    /// moves (t, the object's error, q, the grasp's share).
    fn ticks(from: usize, n: usize) -> Records {
        let mut r = Records {
            dt: 1e-3,
            stride: 1,
            robots: vec!["a".into()],
            grips: vec![GripName {
                robot: 0,
                name: "a".into(),
            }],
            joint_names: vec![vec!["j0".into(), "j1".into()]],
            bounds: vec![(vec![-1.0; 2], vec![1.0; 2])],
            ticks: Vec::new(),
            object: Vec::new(),
            arms: vec![ArmSeries::with_capacity(2, n)],
            grasps: Vec::new(),
            pad_grips: Vec::new(),
            pads: Vec::new(),
            contacts: Vec::new(),
            wall_time: 0.0,
            plan_time: 0.0,
            diagnostics: Vec::new(),
        };
        for k in from..from + n {
            let x = k as f64;
            r.ticks.push(TickInfo {
                t: (x + 1.0) * 1e-3,
                solver_ns: 0,
                infeasible: false,
                clamps: 0,
                contacts: 0,
                internal_planned_euclidean: InternalNorms::default(),
                internal_measured_euclidean: InternalNorms::default(),
                internal_planned_stiffness: None,
                internal_measured_stiffness: None,
                squeeze_reachable: None,
            });
            let v = Vector3::new(x, 0.0, 0.0);
            r.object.push(ObjectTick {
                plan_position: v,
                plan_quaternion: [1.0, 0.0, 0.0, 0.0],
                plan_velocity: v,
                plan_angular_velocity: v,
                plan_acceleration: v,
                plan_angular_acceleration: v,
                sim_position: v,
                sim_quaternion: [1.0, 0.0, 0.0, 0.0],
                sim_velocity: v,
                sim_angular_velocity: v,
                position_error: x,
                orientation_error: x,
            });
            let a = &mut r.arms[0];
            for s in a.series_mut() {
                s.extend_from_slice(&[x, -x]);
            }
            r.grasps.push(GraspTick {
                alpha: x,
                planned: Vector6::repeat(x),
                measured: Vector6::repeat(x),
                measured_dynamics: Vector6::repeat(x),
                closure_distance: 0.0,
                closure_angle: 0.0,
            });
        }
        r
    }

    /// The history keeps the ticks at multiples of its stride, in order and whole (every series
    /// of a record is the same tick's), at most `capacity` of them, and the last tick.
    #[test]
    fn the_history_keeps_every_stride_th_tick_and_the_last() {
        for (capacity, total, chunk) in [(8, 5, 3), (8, 8, 8), (8, 100, 7), (10, 1001, 64)] {
            let mut h = History::new(capacity);
            let mut from = 0;
            while from < total {
                let n = chunk.min(total - from);
                h.record(&ticks(from, n));
                from += n;
            }
            let end = ticks(0, 0);
            let r = h.into_records(&end);
            let s = r.stride;
            assert!(s.is_power_of_two(), "stride {s}");
            assert!(r.len() <= capacity + 1, "{} records", r.len());
            // Fewer than half the capacity would mean it halved once too often.
            assert!(r.len() * 2 >= capacity.min(total), "{} records", r.len());
            let expected: Vec<usize> = (0..total)
                .filter(|k| k % s == 0 || *k == total - 1)
                .collect();
            let got: Vec<usize> = r.object.iter().map(|o| o.position_error as usize).collect();
            assert_eq!(got, expected, "capacity {capacity}, {total} ticks");
            for (i, &k) in expected.iter().enumerate() {
                let x = k as f64;
                assert_eq!(r.ticks[i].t, (x + 1.0) * 1e-3);
                assert_eq!(r.arms[0].row(&r.arms[0].tau, i), &[x, -x]);
                assert_eq!(r.grasp(i, 0).alpha, x);
            }
            assert_eq!(r.record_period(), 1e-3 * s as f64);
        }
        let empty = History::new(4).into_records(&ticks(0, 0));
        assert!(empty.is_empty());
    }

    /// A history with room for every tick keeps the whole, whatever the chunks.
    #[test]
    fn a_history_with_room_keeps_the_whole() {
        let mut h = History::new(usize::MAX);
        for (from, n) in [(0, 3), (3, 0), (3, 5)] {
            h.record(&ticks(from, n));
        }
        let all = h.into_records(&ticks(0, 0));
        let whole = ticks(0, 8);
        assert_eq!(all.stride, 1);
        assert_eq!(all.ticks, whole.ticks);
        assert_eq!(all.object, whole.object);
        assert_eq!(all.arms, whole.arms);
        assert_eq!(all.grasps, whole.grasps);
    }
}
