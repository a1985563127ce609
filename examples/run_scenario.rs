//! Load a scenario file from code, run it in the Rapier world, and read the summary and the time
//! series.
//!
//! ```sh
//! cargo run --release --example run_scenario                     # the embedded default
//! cargo run --release --example run_scenario -- assets/scenarios/saturating_wrist.toml
//! ```
//! Prints the summary figures, each robot's share α_i over the run (min, max, and when it moved
//! off its starting value), and the largest feed-forward torque of each joint against its bound.

use std::path::PathBuf;

use loadshare::records::RunStatus;
use loadshare::run::run;
use loadshare::scenario::{load_default, load_file};
use loadshare::summary::summarize;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let config = match std::env::args().nth(1) {
        Some(p) => load_file(&PathBuf::from(p))?,
        None => load_default()?,
    };
    let out = run(&config, |_, _| {})?;
    let s = summarize(&out.records, &out.status, config.settle());
    println!(
        "{}: {} after {} ticks",
        config.name(),
        s.status.name(),
        s.ticks
    );
    if let RunStatus::Infeasible { text: reason, .. } | RunStatus::Diverged { reason, .. } =
        &out.status
    {
        println!("  stop: {reason}");
    }
    println!(
        "  tracking: {:.2e} m, {:.2e} rad; grip wrench error {:.2} %; feedback share {:.4}; \
         clamps {}; real-time factor {:.1}",
        s.max_position_error,
        s.max_orientation_error,
        100.0 * s.max_grip_wrench_error_rel,
        s.feedback_share,
        s.torque_clamps,
        s.realtime_factor
    );
    let r = &out.records;
    for (i, name) in r.robots.iter().enumerate() {
        let alpha: Vec<f64> = (0..r.len()).map(|k| r.grasp(k, i).alpha).collect();
        let (lo, hi) = alpha
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
                (a.min(x), b.max(x))
            });
        let first_move = alpha
            .iter()
            .position(|a| (a - alpha[0]).abs() > 1e-3)
            .map_or("never".to_string(), |k| {
                format!("t = {:.3} s", r.ticks[k].t)
            });
        println!("  α[{name}] in [{lo:.4}, {hi:.4}], first off its start value: {first_move}");
        let arm = &r.arms[i];
        for (j, joint) in r.joint_names[i].iter().enumerate() {
            let peak = (0..r.len())
                .map(|k| arm.row(&arm.tau_ff, k)[j].abs())
                .fold(0.0, f64::max);
            let bound = r.bounds[i].1[j];
            println!("    {joint:<22} |τ_ff| ≤ {peak:8.3} of {bound:8.3} N·m");
        }
    }
    Ok(())
}
