//! The figures a robotics engineer reads to trust a plan, computed from a run's [`Records`].
//!
//! Every figure and how it is computed:
//! * **Tracking**: `position_error` = |p_sim − p_plan| of the object's centre of mass (m),
//!   `orientation_error` = angle of `R_planᵀ R_sim` (rad); maximum and RMS over the ticks.
//! * **Grip wrench error** (after the settling window `settle`): per grasp and tick, the force
//!   error |f_meas − f_plan| relative to the largest planned grip force of the run (over every
//!   grasp and tick after settling), the moment error |m_meas − m_plan| relative to the largest
//!   planned grip moment; maxima over grasps and ticks. `meas` is the grasp joint's impulse
//!   reading; the same figure for the arm-dynamics estimate is given apart.
//! * **Internal force**: per definition (Euclidean; stiffness-weighted when a contact stiffness
//!   is given), the largest norm over the ticks of the internal component's stacked force part
//!   (N) and moment part (N·m), planned and measured. (Choi–Lee's plan has none in its own
//!   sense — every h_i is a multiple of F — but in general some under both projectors: see
//!   `loadshare_solver::internal`.)
//! * **Feedback share** = RMS τ_fb / RMS τ_ff over every joint and tick: how much of the work
//!   the servo did. Small means the planned torques carried the object.
//! * **Clamps**: joint-ticks whose torque was clamped to its bound. **Infeasible ticks**: ticks
//!   the solver found infeasible and the pseudo-inverse bridged. **Contacts**: ticks with at
//!   least one contact outside the modelled chain, and the distinct pairs.
//! * **Real-time factor** = simulated time / wall time of the loop (planning excluded, given
//!   apart). **Solver time**: median wall time of a tick's cell update + solve (ns).

use crate::records::{InternalNorms, Records, RunStatus};

/// The summary of a run (module docs).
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

/// The summary of `records` (module docs); `settle` (s) is excluded from the grip-wrench
/// error figures.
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
    for k in (0..n).filter(|&k| settled(k)) {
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
    let feedback_share = if ff2 > 0.0 {
        (fb2 / ff2).sqrt()
    } else if fb2 > 0.0 {
        f64::INFINITY
    } else {
        0.0
    };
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
