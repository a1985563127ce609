//! What every output artifact of a run (plots, report, files) shares: their error types, the
//! check that records are shaped as a run makes them, and the per-robot plot file names. The
//! lowest of the output modules: `artifact` ← `plots` ← `report` ← `output`; private, its
//! public items are re-exported by [`crate::output`].
//!
//! Errors follow one display rule: the cause goes either in the message (a `String` field) or
//! in `source()`, never both, so that a printer walking the `source()` chain says each thing
//! once.

use std::path::PathBuf;

use thiserror::Error;

use crate::records::Records;

/// A plot could not be drawn.
#[derive(Debug, Error)]
#[error("plot `{plot}`: {message}")]
pub struct PlotError {
    /// The plot's file name (`alpha.svg`, …).
    pub plot: String,
    /// What went wrong.
    pub message: String,
}

/// Why the outputs could not be written.
#[derive(Debug, Error)]
pub enum OutputError {
    /// A figure that must be a finite number is not (a bug upstream, not an input error).
    #[error("output field `{field}` is not finite ({value})")]
    NonFinite {
        /// Where in the output (`max_position_error_m`, `robots[left].kp[2]`, …).
        field: String,
        /// The value found.
        value: f64,
    },
    /// A file or the directory could not be written (the OS error is the `source()`).
    #[error("cannot write `{}`", path.display())]
    Io {
        /// The file or directory.
        path: PathBuf,
        /// The OS error.
        #[source]
        source: std::io::Error,
    },
    /// The `--out` destination cannot take a result (checked before the run).
    #[error("--out `{}`: {reason}", path.display())]
    Destination {
        /// The destination.
        path: PathBuf,
        /// Why not.
        reason: String,
    },
    /// The records are not what a run produces (series of different lengths, …).
    #[error("records: {0}")]
    Records(String),
    /// A robot of the scenario is unusable for the report (unknown grip frame, …).
    #[error("robot `{robot}`: {message}")]
    Robot {
        /// The robot's name.
        robot: String,
        /// What is wrong.
        message: String,
    },
    /// A plot could not be drawn.
    #[error(transparent)]
    Plot(#[from] PlotError),
}

/// Checks that `records` are shaped as a run makes them (so the writers can index without
/// panicking).
pub(crate) fn check_records(r: &Records) -> Result<(), OutputError> {
    let n = r.len();
    let l = r.robots.len();
    let grips = r.grips.len();
    let bad = |what: String| Err(OutputError::Records(what));
    if r.object.len() != n {
        return bad(format!("{} object rows for {n} ticks", r.object.len()));
    }
    if r.grasps.len() != n * grips {
        return bad(format!(
            "{} grasp rows for {n} ticks × {grips} grips",
            r.grasps.len()
        ));
    }
    if let Some(g) = r.grips.iter().find(|g| g.robot >= l) {
        return bad(format!("grip `{}` of robot #{} of {l}", g.name, g.robot));
    }
    if r.arms.len() != l || r.joint_names.len() != l || r.bounds.len() != l {
        return bad(format!(
            "{l} robots but {} arm series, {} joint-name lists, {} bound pairs",
            r.arms.len(),
            r.joint_names.len(),
            r.bounds.len()
        ));
    }
    for (i, a) in r.arms.iter().enumerate() {
        let robot = &r.robots[i];
        if r.joint_names[i].len() != a.n || r.bounds[i].0.len() != a.n || r.bounds[i].1.len() != a.n
        {
            return bad(format!(
                "robot `{robot}`: {} joints but {} names and {}/{} bounds",
                a.n,
                r.joint_names[i].len(),
                r.bounds[i].0.len(),
                r.bounds[i].1.len()
            ));
        }
        for (what, s) in [
            ("q", &a.q),
            ("qd", &a.qd),
            ("q_plan", &a.q_plan),
            ("qd_plan", &a.qd_plan),
            ("qdd_plan", &a.qdd_plan),
            ("tau_ff", &a.tau_ff),
            ("tau_fb", &a.tau_fb),
            ("tau", &a.tau),
        ] {
            if s.len() != n * a.n {
                return bad(format!(
                    "robot `{robot}`: `{what}` has {} entries for {n} ticks × {} joints",
                    s.len(),
                    a.n
                ));
            }
        }
    }
    Ok(())
}

/// File names of the torque plots, one per robot in robot order: `torques_<robot>.svg` with
/// every character outside `[A-Za-z0-9_-]` replaced by `_`, cut to 64 characters, and
/// `_<index>` appended when two
/// robots would share a name.
pub fn torque_plot_files(robots: &[String]) -> Vec<String> {
    let stems: Vec<String> = robots
        .iter()
        .map(|n| {
            // At most 64 characters: a file name stays far below the 255-byte limit.
            n.chars()
                .take(64)
                .map(|c| {
                    if c.is_ascii_alphanumeric() || c == '_' || c == '-' {
                        c
                    } else {
                        '_'
                    }
                })
                .collect()
        })
        .collect();
    stems
        .iter()
        .enumerate()
        .map(|(i, s)| {
            if stems.iter().filter(|t| *t == s).count() > 1 {
                format!("torques_{s}_{i}.svg")
            } else {
                format!("torques_{s}.svg")
            }
        })
        .collect()
}
