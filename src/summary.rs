//! The figures a robotics engineer reads to trust a plan, computed from a run's [`Records`]
//! by [`summarize`].
//!
//! What each figure means is written once, in [`FIGURES`]: the text table of `loadshare run`,
//! the summary of `report.html`, `loadshare run --help` and the README's table ("The summary
//! figures", checked by `tests/run_cli.rs`) all render it.

use nalgebra::Vector6;

use crate::records::{InternalNorms, RecordSink, Records, RunStatus};

/// One figure of the summary: its name, unit and meaning, as every output shows them.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Figure {
    /// Its name in the text table, the report, `--help` and the README.
    pub name: &'static str,
    /// Unit of the value in `summary.json`: SI, `ratio` for a dimensionless ratio, the
    /// counted thing for a count, empty for none.
    pub unit: &'static str,
    /// The `summary.json` keys that hold it (`a.b` for a key inside an object).
    pub json: &'static [&'static str],
    /// What it is and how it is computed (one or two sentences; `code` between backticks).
    pub meaning: &'static str,
}

/// How the run ended.
pub const STATUS: Figure = Figure {
    name: "status",
    unit: "",
    json: &["status", "stop"],
    meaning: "How the run ended: `completed`, or `infeasible`, `diverged`, `slip` (a friction \
              pad slipped beyond `slip_limit` or lost contact) or `interrupted` (SIGINT, \
              SIGTERM) at the tick named (`stop`); a stopped run keeps everything recorded up to \
              the stop.",
};

/// Ticks and simulated time.
pub const SIMULATED: Figure = Figure {
    name: "simulated",
    unit: "s",
    json: &["ticks", "dt", "simulated_time_s"],
    meaning: "Control ticks recorded, one Rapier step each, `dt` apart, and the simulated time \
              they cover.",
};

/// Tracking: position.
pub const POSITION_ERROR: Figure = Figure {
    name: "object position error",
    unit: "m",
    json: &["max_position_error_m", "rms_position_error_m"],
    meaning: "|p_sim − p_plan| of the object's centre of mass, maximum and RMS over the ticks.",
};

/// Tracking: orientation.
pub const ORIENTATION_ERROR: Figure = Figure {
    name: "object orientation error",
    unit: "rad",
    json: &["max_orientation_error_rad", "rms_orientation_error_rad"],
    meaning: "Angle of R_planᵀ R_sim of the object, maximum and RMS over the ticks.",
};

/// Grip wrench error, measured at the grasp joints.
pub const GRIP_WRENCH_ERROR: Figure = Figure {
    name: "grip wrench error",
    unit: "ratio",
    json: &[
        "max_grip_wrench_error_rel",
        "max_grip_force_error_rel",
        "max_grip_moment_error_rel",
        "first_tick_grip_wrench_error_rel",
        "grip_force_scale_n",
        "grip_moment_scale_nm",
    ],
    meaning: "Per grasp and tick, |f_meas − f_plan| relative to the largest planned grip force \
              and |m_meas − m_plan| relative to the largest planned grip moment, maxima over \
              grasps and ticks (after the `settle` window, 0 s by default: the whole run); \
              `meas` is the grasp joint's constraint impulse, and the figure is the larger of \
              the force and moment parts. `first_tick_…` is the same on the first tick alone, \
              which shows that the run starts converged (the `pre_roll`).",
};

/// Grip wrench error, estimated from the arms' dynamics.
pub const GRIP_WRENCH_ERROR_DYNAMICS: Figure = Figure {
    name: "grip wrench error, arm-dynamics estimate",
    unit: "ratio",
    json: &["max_grip_wrench_error_rel_dynamics"],
    meaning: "The same, with each grip wrench estimated from its arm's own dynamics instead of \
              read from its grasp joint.",
};

/// Internal force under the Euclidean projector.
pub const INTERNAL_EUCLIDEAN: Figure = Figure {
    name: "internal force, Euclidean",
    unit: "N, N·m",
    json: &[
        "max_internal_planned.euclidean",
        "max_internal_measured.euclidean",
    ],
    meaning: "Largest norm over the ticks of the internal (object-squeezing) component \
              (I − G⁺G) F of the stacked grip wrenches, force part and moment part, planned and \
              measured.",
};

/// Internal force under the stiffness-weighted projector.
pub const INTERNAL_STIFFNESS: Figure = Figure {
    name: "internal force, stiffness-weighted",
    unit: "N, N·m",
    json: &[
        "max_internal_planned.stiffness_weighted",
        "max_internal_measured.stiffness_weighted",
    ],
    meaning: "The same with the stiffness-weighted projector I − K Gᵀ (G K Gᵀ)⁻¹ G of the \
              scenario's `contact_stiffness` (only when it is given).",
};

/// How much of the work the servo did.
pub const FEEDBACK_SHARE: Figure = Figure {
    name: "feedback share",
    unit: "ratio",
    json: &["feedback_share"],
    meaning: "RMS τ_fb / RMS τ_ff over every joint and tick: how much of the work the servo \
              did; small means the planned torques carried the object. 0 when τ_ff is zero \
              throughout (nothing planned to share, e.g. a hold without gravity).",
};

/// Saturated actuators.
pub const TORQUE_CLAMPS: Figure = Figure {
    name: "torque clamps",
    unit: "joint-ticks",
    json: &["torque_bound_violations"],
    meaning: "Joint-ticks whose predicted torque τ_ff + τ_fb left its bound and was clamped to \
              it (a saturated actuator).",
};

/// Ticks bridged by the pseudo-inverse.
pub const INFEASIBLE_TICKS: Figure = Figure {
    name: "infeasible ticks",
    unit: "ticks",
    json: &["infeasible_ticks"],
    meaning: "Ticks the solver found infeasible within the torque bounds and the clamped \
              pseudo-inverse bridged (`on_infeasible = \"pseudo-inverse\"`); any means the plan \
              did not validate.",
};

/// Unplanned contacts.
pub const CONTACTS: Figure = Figure {
    name: "contacts",
    unit: "ticks",
    json: &["contacts", "contact_pairs"],
    meaning: "Ticks with at least one contact outside the modelled chain (arm–arm, arm–object \
              away from the grip, anything–ground), and the distinct pairs: Rapier resolves \
              them, the run reports them.",
};

/// Opening of the grasp joints.
pub const GRASP_CLOSURE: Figure = Figure {
    name: "grasp closure",
    unit: "m, rad",
    json: &["max_closure_m", "max_closure_rad"],
    meaning: "Largest opening of a grasp joint over the run: distance and angle between the \
              grip frame and its place on the object; for a friction pad, its slip over the \
              object and its twist about the normal since t = 0.",
};

/// Friction pads.
pub const FRICTION_PADS: Figure = Figure {
    name: "friction pads",
    unit: "m, rad, N",
    json: &[
        "pads.max_slip_m",
        "pads.max_twist_rad",
        "pads.min_friction_margin_n",
        "pads.min_planned_friction_margin_n",
        "pads.max_squeeze_planned_n",
        "pads.max_squeeze_measured_n",
        "pads.max_normal_force_error_rel",
        "pads.squeeze_unreachable_ticks",
    ],
    meaning: "Only for a run with friction pads: the largest slip of a pad over the object and \
              twist about its normal since t = 0; the least friction margin μ f_n − ‖f_t‖ of a \
              pad's contact force (true μ; below 0 the force left its cone), measured and \
              planned; the largest squeeze n · f_int (the pad's part of the \
              Euclidean internal force along its normal), planned and measured; the largest \
              |f_n,meas − f_n,plan| over the largest planned normal force; the ticks whose \
              planned squeeze the arms' torques cannot produce (Mercorelli's Theorem 1; 0 means \
              every squeeze was reachable).",
};

/// Speed of the loop.
pub const REALTIME_FACTOR: Figure = Figure {
    name: "real-time factor",
    unit: "ratio",
    json: &["realtime_factor"],
    meaning: "Simulated time / wall time of the simulation loop (planning, the pre-roll and \
              the arm-dynamics grip-wrench estimate, computed after the loop from the recorded \
              states, excluded).",
};

/// Speed of the solver.
pub const SOLVER_TIME: Figure = Figure {
    name: "solver time",
    unit: "ns",
    json: &["solver_ns_median"],
    meaning: "Median wall time per tick of the cell update and the load-distribution solve.",
};

/// Wall times.
pub const WALL_TIME: Figure = Figure {
    name: "planning and loop wall time",
    unit: "s",
    json: &["plan_time_s", "wall_time_s"],
    meaning: "Wall time of planning the whole trajectory (IK, differential kinematics), then \
              of the simulation loop.",
};

/// Every figure, in the order the report lists them.
pub const FIGURES: &[Figure] = &[
    STATUS,
    SIMULATED,
    POSITION_ERROR,
    ORIENTATION_ERROR,
    GRIP_WRENCH_ERROR,
    GRIP_WRENCH_ERROR_DYNAMICS,
    INTERNAL_EUCLIDEAN,
    INTERNAL_STIFFNESS,
    FEEDBACK_SHARE,
    TORQUE_CLAMPS,
    INFEASIBLE_TICKS,
    CONTACTS,
    GRASP_CLOSURE,
    FRICTION_PADS,
    REALTIME_FACTOR,
    SOLVER_TIME,
    WALL_TIME,
];

/// The summary of a run: the values of [`FIGURES`].
#[derive(Clone, Debug, PartialEq)]
pub struct Summary {
    /// Ticks recorded.
    pub ticks: usize,
    /// Control period (s).
    pub dt: f64,
    /// Simulated time (s).
    pub simulated_time: f64,
    /// Maximum object position error (m).
    pub max_position_error: f64,
    /// RMS object position error (m).
    pub rms_position_error: f64,
    /// Maximum object orientation error (rad).
    pub max_orientation_error: f64,
    /// RMS object orientation error (rad).
    pub rms_orientation_error: f64,
    /// Maximum relative grip force error (joint reading), after settling.
    pub max_grip_force_error_rel: f64,
    /// Maximum relative grip moment error (joint reading), after settling.
    pub max_grip_moment_error_rel: f64,
    /// max of the two above.
    pub max_grip_wrench_error_rel: f64,
    /// The same from the arm-dynamics estimate.
    pub max_grip_wrench_error_rel_dynamics: f64,
    /// The grip wrench error (joint reading, larger of force and moment) of the first tick
    /// alone, whatever `settle` is (0 when nothing was recorded).
    pub first_tick_grip_wrench_error_rel: f64,
    /// Largest planned grip force magnitude after settling (N): the force scale.
    pub grip_force_scale: f64,
    /// Largest planned grip moment magnitude after settling (N·m): the moment scale.
    pub grip_moment_scale: f64,
    /// Largest internal component, planned, Euclidean.
    pub max_internal_planned_euclidean: InternalNorms,
    /// … measured.
    pub max_internal_measured_euclidean: InternalNorms,
    /// Stiffness-weighted, planned (when a contact stiffness was given).
    pub max_internal_planned_stiffness: Option<InternalNorms>,
    /// … measured.
    pub max_internal_measured_stiffness: Option<InternalNorms>,
    /// RMS τ_fb / RMS τ_ff.
    pub feedback_share: f64,
    /// Joint-ticks clamped to a torque bound.
    pub torque_clamps: usize,
    /// Ticks bridged by the pseudo-inverse.
    pub infeasible_ticks: usize,
    /// Ticks with at least one unplanned contact.
    pub contact_ticks: usize,
    /// Distinct contact pairs.
    pub contact_pairs: Vec<String>,
    /// Simulated time / loop wall time.
    pub realtime_factor: f64,
    /// Median solver time per tick (ns).
    pub solver_ns_median: u64,
    /// Wall time of the loop (s).
    pub wall_time: f64,
    /// Wall time of planning (s).
    pub plan_time: f64,
    /// Largest grasp closure error (m, rad).
    pub max_closure: (f64, f64),
    /// The friction pads' figures, for a run with pads.
    pub pads: Option<PadFigures>,
    /// How the run ended.
    pub status: RunStatus,
}

/// The summary's figures of a run with friction pads ([`FRICTION_PADS`]); per pad and tick,
/// the extreme over the run (`crate::records::PadTick` for each quantity).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PadFigures {
    /// Largest slip over the object (m).
    pub max_slip: f64,
    /// Largest twist about the normal (rad).
    pub max_twist: f64,
    /// Least friction margin of a measured pad force, true μ (N).
    pub min_friction_margin: f64,
    /// Least friction margin of a planned pad force, true μ (N).
    pub min_planned_friction_margin: f64,
    /// Largest planned squeeze (N).
    pub max_squeeze_planned: f64,
    /// Largest measured squeeze (N).
    pub max_squeeze_measured: f64,
    /// Largest |measured − planned| normal force over the largest planned normal force.
    pub max_normal_force_error_rel: f64,
    /// Ticks whose planned squeeze is not reachable (Theorem 1).
    pub squeeze_unreachable_ticks: usize,
}

/// One line, as the text table and the report show the figures.
impl std::fmt::Display for PadFigures {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        use loadshare_numfmt::si_prefixed;
        write!(
            f,
            "slip {}, twist {}; least friction margin measured {:.2} N, planned {:.2} N; \
             squeeze planned {:.2} N, measured {:.2} N; normal force error {:.2} %; \
             unreachable squeeze on {} ticks",
            si_prefixed(self.max_slip, "m"),
            si_prefixed(self.max_twist, "rad"),
            self.min_friction_margin,
            self.min_planned_friction_margin,
            self.max_squeeze_planned,
            self.max_squeeze_measured,
            100.0 * self.max_normal_force_error_rel,
            self.squeeze_unreachable_ticks
        )
    }
}

/// The running extremes behind [`PadFigures`].
#[derive(Clone, Copy, Debug, PartialEq)]
struct PadExtremes {
    max_slip: f64,
    max_twist: f64,
    min_margin: f64,
    min_planned: f64,
    max_squeeze_planned: f64,
    max_squeeze_measured: f64,
    max_normal_error: f64,
    max_normal_planned: f64,
    unreachable_ticks: usize,
}

impl PadExtremes {
    const EMPTY: Self = Self {
        max_slip: 0.0,
        max_twist: 0.0,
        min_margin: f64::INFINITY,
        min_planned: f64::INFINITY,
        max_squeeze_planned: f64::NEG_INFINITY,
        max_squeeze_measured: f64::NEG_INFINITY,
        max_normal_error: 0.0,
        max_normal_planned: 0.0,
        unreachable_ticks: 0,
    };

    fn figures(&self) -> PadFigures {
        PadFigures {
            max_slip: self.max_slip,
            max_twist: self.max_twist,
            min_friction_margin: self.min_margin,
            min_planned_friction_margin: self.min_planned,
            max_squeeze_planned: self.max_squeeze_planned,
            max_squeeze_measured: self.max_squeeze_measured,
            max_normal_force_error_rel: if self.max_normal_planned > 0.0 {
                self.max_normal_error / self.max_normal_planned
            } else {
                self.max_normal_error
            },
            squeeze_unreachable_ticks: self.unreachable_ticks,
        }
    }
}

fn max_norms(a: InternalNorms, b: InternalNorms) -> InternalNorms {
    InternalNorms {
        force: a.force.max(b.force),
        moment: a.moment.max(b.moment),
    }
}

/// The summary of `records` ([`FIGURES`] say what each figure is); the first `settle` s are
/// excluded from the grip-wrench error figures. The same as a [`SummaryAccumulator`] fed
/// `records` in one chunk.
pub fn summarize(records: &Records, status: &RunStatus, settle: f64) -> Summary {
    let mut acc = SummaryAccumulator::new(settle);
    acc.record(records);
    acc.finish(records, status)
}

/// The summary's figures accumulated chunk by chunk ([`RecordSink`]): memory bounded whatever
/// the run's length. Each figure is a maximum, a sum or a count over the ticks, so the
/// accumulator gives the figures [`summarize`] gives on the whole records, bit for bit, except
/// the median solver time, which is read from a histogram of 0.2 % resolution
/// ([`NsHistogram`]).
#[derive(Clone, Debug)]
pub struct SummaryAccumulator {
    settle: f64,
    dt: f64,
    ticks: usize,
    /// The run's start: the first tick's `t − dt`.
    t0: Option<f64>,
    sum_position2: f64,
    sum_orientation2: f64,
    max_position: f64,
    max_orientation: f64,
    /// Largest planned grip force and moment magnitudes after settling (the scales).
    force_scale: f64,
    moment_scale: f64,
    /// Largest absolute grip force and moment errors after settling, joint reading and
    /// arm-dynamics estimate (made relative by the scales at the end: the maximum of
    /// `|Δf| / scale` is the maximum of `|Δf|` over the scale).
    max_df: f64,
    max_dm: f64,
    max_df_dynamics: f64,
    max_dm_dynamics: f64,
    /// The first tick's errors (absolute).
    first_df: f64,
    first_dm: f64,
    internal_planned: InternalNorms,
    internal_measured: InternalNorms,
    internal_planned_stiffness: Option<InternalNorms>,
    internal_measured_stiffness: Option<InternalNorms>,
    ff2: f64,
    fb2: f64,
    clamps: usize,
    infeasible: usize,
    contact_ticks: usize,
    max_closure: (f64, f64),
    pads: Option<PadExtremes>,
    solver_ns: NsHistogram,
}

impl SummaryAccumulator {
    /// An accumulator that leaves the first `settle` s out of the grip-wrench error figures.
    pub fn new(settle: f64) -> Self {
        Self {
            settle,
            dt: 0.0,
            ticks: 0,
            t0: None,
            sum_position2: 0.0,
            sum_orientation2: 0.0,
            max_position: 0.0,
            max_orientation: 0.0,
            force_scale: 0.0,
            moment_scale: 0.0,
            max_df: 0.0,
            max_dm: 0.0,
            max_df_dynamics: 0.0,
            max_dm_dynamics: 0.0,
            first_df: 0.0,
            first_dm: 0.0,
            internal_planned: InternalNorms::default(),
            internal_measured: InternalNorms::default(),
            internal_planned_stiffness: None,
            internal_measured_stiffness: None,
            ff2: 0.0,
            fb2: 0.0,
            clamps: 0,
            infeasible: 0,
            contact_ticks: 0,
            max_closure: (0.0, 0.0),
            pads: None,
            solver_ns: NsHistogram::default(),
        }
    }

    /// The summary of every tick recorded, with the run's description (contacts, times) from
    /// `end` (the run's output records) and how it ended.
    pub fn finish(&self, end: &Records, status: &RunStatus) -> Summary {
        let rel = |d: f64, scale: f64| if scale > 0.0 { d / scale } else { d };
        let (fs, ms) = (self.force_scale, self.moment_scale);
        let ef = rel(self.max_df, fs);
        let em = rel(self.max_dm, ms);
        let rms = |s: f64| {
            if self.ticks == 0 {
                0.0
            } else {
                (s / self.ticks as f64).sqrt()
            }
        };
        // Without feed-forward torque (a hold in zero gravity) there is nothing to share: 0,
        // and the servo's torques are in the plots (a share must never be infinite or NaN: it
        // would leave the run's answer unprinted).
        let feedback_share = if self.ff2 > 0.0 {
            (self.fb2 / self.ff2).sqrt()
        } else {
            0.0
        };
        let dt = if self.ticks > 0 { self.dt } else { end.dt };
        let simulated_time = self.ticks as f64 * dt;
        Summary {
            ticks: self.ticks,
            dt,
            simulated_time,
            max_position_error: self.max_position,
            rms_position_error: rms(self.sum_position2),
            max_orientation_error: self.max_orientation,
            rms_orientation_error: rms(self.sum_orientation2),
            max_grip_force_error_rel: ef,
            max_grip_moment_error_rel: em,
            max_grip_wrench_error_rel: ef.max(em),
            max_grip_wrench_error_rel_dynamics: rel(self.max_df_dynamics, fs)
                .max(rel(self.max_dm_dynamics, ms)),
            first_tick_grip_wrench_error_rel: rel(self.first_df, fs).max(rel(self.first_dm, ms)),
            grip_force_scale: fs,
            grip_moment_scale: ms,
            max_internal_planned_euclidean: self.internal_planned,
            max_internal_measured_euclidean: self.internal_measured,
            max_internal_planned_stiffness: self.internal_planned_stiffness,
            max_internal_measured_stiffness: self.internal_measured_stiffness,
            feedback_share,
            torque_clamps: self.clamps,
            infeasible_ticks: self.infeasible,
            contact_ticks: self.contact_ticks,
            contact_pairs: end.contacts.iter().map(|c| c.pair.clone()).collect(),
            realtime_factor: if end.wall_time > 0.0 {
                simulated_time / end.wall_time
            } else {
                0.0
            },
            solver_ns_median: self.solver_ns.median(),
            wall_time: end.wall_time,
            plan_time: end.plan_time,
            max_closure: self.max_closure,
            pads: self.pads.map(|p| p.figures()),
            status: status.clone(),
        }
    }
}

impl RecordSink for SummaryAccumulator {
    fn record(&mut self, chunk: &Records) {
        let l = chunk.num_grasps();
        self.dt = chunk.dt;
        for k in 0..chunk.len() {
            let tick = &chunk.ticks[k];
            let first = self.ticks == 0;
            let t0 = *self.t0.get_or_insert(tick.t - chunk.dt);
            let settled = tick.t - t0 > self.settle;
            let o = &chunk.object[k];
            self.sum_position2 += o.position_error * o.position_error;
            self.sum_orientation2 += o.orientation_error * o.orientation_error;
            self.max_position = self.max_position.max(o.position_error);
            self.max_orientation = self.max_orientation.max(o.orientation_error);
            for i in 0..l {
                let g = chunk.grasp(k, i);
                let (pf, pm) = (g.planned.fixed_rows::<3>(0), g.planned.fixed_rows::<3>(3));
                let err = |w: &Vector6<f64>| {
                    (
                        (w.fixed_rows::<3>(0) - pf).norm(),
                        (w.fixed_rows::<3>(3) - pm).norm(),
                    )
                };
                let (df, dm) = err(&g.measured);
                if first {
                    self.first_df = self.first_df.max(df);
                    self.first_dm = self.first_dm.max(dm);
                }
                if settled {
                    self.force_scale = self.force_scale.max(pf.norm());
                    self.moment_scale = self.moment_scale.max(pm.norm());
                    self.max_df = self.max_df.max(df);
                    self.max_dm = self.max_dm.max(dm);
                    let (df, dm) = err(&g.measured_dynamics);
                    self.max_df_dynamics = self.max_df_dynamics.max(df);
                    self.max_dm_dynamics = self.max_dm_dynamics.max(dm);
                }
                self.max_closure = (
                    self.max_closure.0.max(g.closure_distance),
                    self.max_closure.1.max(g.closure_angle),
                );
                if let Some(p) = chunk.pad(k, i) {
                    let e = self.pads.get_or_insert(PadExtremes::EMPTY);
                    e.max_slip = e.max_slip.max(g.closure_distance);
                    e.max_twist = e.max_twist.max(g.closure_angle);
                    e.min_margin = e.min_margin.min(p.sim_friction_margin);
                    e.min_planned = e.min_planned.min(p.plan_friction_margin);
                    e.max_squeeze_planned = e.max_squeeze_planned.max(p.plan_squeeze);
                    e.max_squeeze_measured = e.max_squeeze_measured.max(p.sim_squeeze);
                    e.max_normal_planned = e.max_normal_planned.max(p.plan_normal_force);
                    e.max_normal_error = e
                        .max_normal_error
                        .max((p.sim_normal_force - p.plan_normal_force).abs());
                }
            }
            self.internal_planned =
                max_norms(self.internal_planned, tick.internal_planned_euclidean);
            self.internal_measured =
                max_norms(self.internal_measured, tick.internal_measured_euclidean);
            if let Some(p) = tick.internal_planned_stiffness {
                self.internal_planned_stiffness = Some(max_norms(
                    self.internal_planned_stiffness.unwrap_or_default(),
                    p,
                ));
            }
            if let Some(m) = tick.internal_measured_stiffness {
                self.internal_measured_stiffness = Some(max_norms(
                    self.internal_measured_stiffness.unwrap_or_default(),
                    m,
                ));
            }
            if tick.squeeze_reachable == Some(false)
                && let Some(e) = &mut self.pads
            {
                e.unreachable_ticks += 1;
            }
            self.clamps += tick.clamps as usize;
            self.infeasible += usize::from(tick.infeasible);
            self.contact_ticks += usize::from(tick.contacts > 0);
            self.solver_ns.add(tick.solver_ns);
            self.ticks += 1;
            // Tick by tick (each arm's joints in turn), so that the sums do not depend on
            // where a streaming run's chunks end.
            for a in &chunk.arms {
                let joints = k * a.n..(k + 1) * a.n;
                for (ff, fb) in a.tau_ff[joints.clone()].iter().zip(&a.tau_fb[joints]) {
                    self.ff2 += ff * ff;
                    self.fb2 += fb * fb;
                }
            }
        }
    }
}

/// Counts of nanosecond durations at 0.2 % resolution (values below 1024 exact, larger ones
/// rounded down to their 10 leading bits): the median of any number of ticks in bounded memory.
#[derive(Clone, Debug, Default)]
pub struct NsHistogram {
    counts: std::collections::BTreeMap<u64, u64>,
    n: u64,
}

impl NsHistogram {
    fn bucket(ns: u64) -> u64 {
        let bits = 64 - ns.leading_zeros();
        if bits <= 10 {
            ns
        } else {
            let shift = bits - 10;
            (ns >> shift) << shift
        }
    }

    /// Counts `ns`.
    pub fn add(&mut self, ns: u64) {
        *self.counts.entry(Self::bucket(ns)).or_insert(0) += 1;
        self.n += 1;
    }

    /// The `⌊n/2⌋`-th smallest value (0-based), rounded down to its bucket; 0 when empty.
    pub fn median(&self) -> u64 {
        let target = self.n / 2;
        let mut seen = 0;
        for (&v, &c) in &self.counts {
            seen += c;
            if seen > target {
                return v;
            }
        }
        0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_histogram_median_is_within_its_resolution() {
        let mut h = NsHistogram::default();
        assert_eq!(h.median(), 0);
        let values: Vec<u64> = (0..1001).map(|k| 1_000 + 97 * k).collect();
        for &v in values.iter().rev() {
            h.add(v);
        }
        let exact = values[values.len() / 2];
        let m = h.median();
        // The bucket keeps 10 leading bits: at most 2⁻⁹ ≈ 0.2 % below the value.
        assert!(
            m <= exact && (exact - m) as f64 <= exact as f64 / 512.0,
            "{m} vs {exact}"
        );
        let mut small = NsHistogram::default();
        for v in [5, 3, 900] {
            small.add(v);
        }
        assert_eq!(small.median(), 5, "values below 1024 are exact");
    }
}
