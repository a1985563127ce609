//! The figures a robotics engineer reads to trust a plan, computed from a run's [`Records`]
//! by [`summarize`].
//!
//! What each figure means is written once, in [`FIGURES`]: the text table of `loadshare run`,
//! the summary of `report.html`, `loadshare run --help` and the README's table ("The summary
//! figures", checked by `tests/run_cli.rs`) all render it.

use crate::records::{InternalNorms, Records, RunStatus};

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
    meaning: "How the run ended: `completed`, or `infeasible`, `diverged` or `interrupted` \
              (SIGINT, SIGTERM) at the tick named (`stop`); a stopped run keeps everything \
              recorded up to the stop.",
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
              grip frame and its place on the object.",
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
    /// How the run ended.
    pub status: RunStatus,
}

fn max_norms(it: impl Iterator<Item = InternalNorms>) -> InternalNorms {
    it.fold(InternalNorms::default(), |a, b| InternalNorms {
        force: a.force.max(b.force),
        moment: a.moment.max(b.moment),
    })
}

/// The summary of `records` ([`FIGURES`] say what each figure is); the first `settle` s are
/// excluded from the grip-wrench error figures.
pub fn summarize(records: &Records, status: &RunStatus, settle: f64) -> Summary {
    let n = records.len();
    let l = records.num_grasps();
    let rms = |it: &mut dyn Iterator<Item = f64>| {
        let (s, c) = it.fold((0.0, 0usize), |(s, c), x| (s + x * x, c + 1));
        if c == 0 { 0.0 } else { (s / c as f64).sqrt() }
    };
    let max = |it: &mut dyn Iterator<Item = f64>| it.fold(0.0_f64, f64::max);
    let t0 = records.ticks.first().map_or(0.0, |t| t.t - records.dt);
    let settled = |k: usize| records.ticks[k].t - t0 > settle;
    let mut force_scale: f64 = 0.0;
    let mut moment_scale: f64 = 0.0;
    for k in (0..n).filter(|&k| settled(k)) {
        for i in 0..l {
            let g = records.grasp(k, i);
            force_scale = force_scale.max(g.planned.fixed_rows::<3>(0).norm());
            moment_scale = moment_scale.max(g.planned.fixed_rows::<3>(3).norm());
        }
    }
    let mut ef: f64 = 0.0;
    let mut em: f64 = 0.0;
    let mut ed: f64 = 0.0;
    let mut first: f64 = 0.0;
    for k in (0..n).filter(|&k| settled(k) || k == 0) {
        for i in 0..l {
            let g = records.grasp(k, i);
            let rel = |w: &nalgebra::Vector6<f64>| {
                let df = (w.fixed_rows::<3>(0) - g.planned.fixed_rows::<3>(0)).norm();
                let dm = (w.fixed_rows::<3>(3) - g.planned.fixed_rows::<3>(3)).norm();
                (
                    if force_scale > 0.0 {
                        df / force_scale
                    } else {
                        df
                    },
                    if moment_scale > 0.0 {
                        dm / moment_scale
                    } else {
                        dm
                    },
                )
            };
            let (f, m) = rel(&g.measured);
            if k == 0 {
                first = first.max(f.max(m));
            }
            if !settled(k) {
                continue;
            }
            ef = ef.max(f);
            em = em.max(m);
            let (f, m) = rel(&g.measured_dynamics);
            ed = ed.max(f.max(m));
        }
    }
    let (mut ff2, mut fb2) = (0.0, 0.0);
    for a in &records.arms {
        for (ff, fb) in a.tau_ff.iter().zip(&a.tau_fb) {
            ff2 += ff * ff;
            fb2 += fb * fb;
        }
    }
    // Without feed-forward torque (a hold in zero gravity) there is nothing to share: 0, and the
    // servo's torques are in the plots (a share must never be infinite or NaN: it would leave
    // the run's answer unprinted).
    let feedback_share = if ff2 > 0.0 { (fb2 / ff2).sqrt() } else { 0.0 };
    let mut solver_ns: Vec<u64> = records.ticks.iter().map(|t| t.solver_ns).collect();
    solver_ns.sort_unstable();
    let simulated_time = n as f64 * records.dt;
    Summary {
        ticks: n,
        dt: records.dt,
        simulated_time,
        max_position_error: max(&mut records.object.iter().map(|o| o.position_error)),
        rms_position_error: rms(&mut records.object.iter().map(|o| o.position_error)),
        max_orientation_error: max(&mut records.object.iter().map(|o| o.orientation_error)),
        rms_orientation_error: rms(&mut records.object.iter().map(|o| o.orientation_error)),
        max_grip_force_error_rel: ef,
        max_grip_moment_error_rel: em,
        max_grip_wrench_error_rel: ef.max(em),
        max_grip_wrench_error_rel_dynamics: ed,
        first_tick_grip_wrench_error_rel: first,
        grip_force_scale: force_scale,
        grip_moment_scale: moment_scale,
        max_internal_planned_euclidean: max_norms(
            records.ticks.iter().map(|t| t.internal_planned_euclidean),
        ),
        max_internal_measured_euclidean: max_norms(
            records.ticks.iter().map(|t| t.internal_measured_euclidean),
        ),
        max_internal_planned_stiffness: records
            .ticks
            .first()
            .and_then(|t| t.internal_planned_stiffness)
            .map(|_| {
                max_norms(
                    records
                        .ticks
                        .iter()
                        .filter_map(|t| t.internal_planned_stiffness),
                )
            }),
        max_internal_measured_stiffness: records
            .ticks
            .first()
            .and_then(|t| t.internal_measured_stiffness)
            .map(|_| {
                max_norms(
                    records
                        .ticks
                        .iter()
                        .filter_map(|t| t.internal_measured_stiffness),
                )
            }),
        feedback_share,
        torque_clamps: records.ticks.iter().map(|t| t.clamps as usize).sum(),
        infeasible_ticks: records.ticks.iter().filter(|t| t.infeasible).count(),
        contact_ticks: records.ticks.iter().filter(|t| t.contacts > 0).count(),
        contact_pairs: records.contacts.iter().map(|c| c.pair.clone()).collect(),
        realtime_factor: if records.wall_time > 0.0 {
            simulated_time / records.wall_time
        } else {
            0.0
        },
        solver_ns_median: solver_ns.get(solver_ns.len() / 2).copied().unwrap_or(0),
        wall_time: records.wall_time,
        plan_time: records.plan_time,
        max_closure: records.grasps.iter().fold((0.0_f64, 0.0_f64), |(d, a), g| {
            (d.max(g.closure_distance), a.max(g.closure_angle))
        }),
        status: status.clone(),
    }
}
