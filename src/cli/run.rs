//! `loadshare run [SCENARIO] [--out DIR] [--json] [--method M] [--max-ticks N]`: simulate a scenario in the
//! Rapier world with the planned torques and print what an engineer needs to trust the plan.
//!
//! Exit status: 0 when the run completed and the plan validated, 1 when it stopped (infeasible
//! tick, diverged simulation, a friction pad that slipped) or completed only through ticks bridged by the pseudo-inverse (the
//! summary is printed and, with `--out`, everything recorded up to the stop is written), 2 for
//! bad input (scenario file, URDF, unreachable trajectory, an unusable `--out`; nothing is run
//! or written), 130 / 143 when SIGINT / SIGTERM stopped it (what was simulated is summarised
//! and written). `--out` is a [`loadshare::result_dir::ResultDir`]: checked before the first
//! tick, written whole.

use std::io::IsTerminal;
use std::path::Path;

use loadshare::output::CsvStream;
use loadshare::records::{HISTORY_TICKS, History, RecordSink, Records, RunOutput, RunStatus};
use loadshare::run::{Runner, TickOutcome};
use loadshare::scenario::CellSpec;
use loadshare::scenario::{load_default, load_file};
use loadshare::solver::LoadMethod;
use loadshare::summary::{self, Summary, SummaryAccumulator};
use loadshare_numfmt::si_prefixed;

use super::{CliError, emit};

/// Runs `scenario` (or the embedded default).
pub fn run(
    scenario: Option<&Path>,
    out: Option<&Path>,
    json: bool,
    method_override: Option<LoadMethod>,
    max_ticks: Option<usize>,
) -> Result<(), CliError> {
    let mut config: CellSpec = match scenario {
        Some(p) => load_file(p)?,
        None => load_default()?,
    };
    if let Some(m) = method_override {
        config = config.with_method(m);
    }
    if let Some(n) = max_ticks {
        if n == 0 {
            return Err(CliError::Input("--max-ticks must be at least 1".into()));
        }
        config = config.with_max_ticks(n);
    }
    // The destination is checked, and its staging directory made, before the first tick.
    let result_dir = out
        .map(loadshare::result_dir::ResultDir::prepare)
        .transpose()
        .map_err(CliError::OutDir)?;
    let bar = (!json && std::io::stderr().is_terminal()).then(|| {
        let b = indicatif::ProgressBar::new(1);
        b.set_style(
            indicatif::ProgressStyle::with_template(
                "{prefix} [{bar:40}] {pos}/{len} ticks ({elapsed})",
            )
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar())
            .progress_chars("=> "),
        );
        b.set_prefix(config.name().to_string());
        b
    });
    // SIGINT / SIGTERM stop the run at the tick: what was simulated is kept, summarised and
    // written (status `interrupted`, exit 128 + the signal). A second signal exits at once.
    // Installed before planning, so a signal during it stops the run at tick 0.
    let signals = Signals::install();
    // The records stream to the summary's accumulator and, with `--out`, to the CSV files in
    // the staging directory and a bounded history for the plots and the report: memory does
    // not grow with the run's length (issue #13).
    let mut sinks = RunSinks {
        summary: SummaryAccumulator::new(config.settle()),
        files: match &result_dir {
            Some(dir) => Some((
                CsvStream::create(dir.staging(), &config)
                    .map_err(|e| CliError::Output(dir.in_destination(e)))?,
                History::new(HISTORY_TICKS),
            )),
            None => None,
        },
    };
    let mut runner = Runner::streaming(&config, &mut sinks)?;
    if let Some(name) = signals.caught() {
        runner.interrupt(name);
    }
    let n = runner.ticks();
    while runner.tick()? == TickOutcome::Running {
        let k = runner.ticks_done();
        if let Some(b) = &bar
            && k % 50 == 0
        {
            b.set_length(n as u64);
            b.set_position(k as u64);
        }
        if let Some(name) = signals.caught() {
            runner.interrupt(name);
            break;
        }
    }
    let output = runner.finish();
    if let Some(b) = &bar {
        b.finish_and_clear();
    }
    let summary = sinks.summary.finish(&output.records, &output.status);
    // Written whole or not at all (`ResultDir`); the summary is printed either way.
    let written = result_dir.zip(sinks.files).map(|(dir, (csv, history))| {
        let history = RunOutput {
            status: output.status.clone(),
            records: history.into_records(&output.records),
        };
        csv.finish()
            .and_then(|()| {
                loadshare::output::write_streamed_outputs(
                    dir.staging(),
                    &config,
                    &history,
                    &summary,
                )
            })
            .map_err(|e| dir.in_destination(e))
            .and_then(|()| dir.commit())
    });
    let shown = match &written {
        Some(Ok(())) => out,
        _ => None,
    };
    if json {
        let v = loadshare::output::summary_json(config.name(), &summary)?;
        emit(&serde_json::to_string_pretty(&v).map_err(|e| CliError::Input(e.to_string()))?)?;
    } else {
        emit(&table(&config, &summary, shown))?;
    }
    if let Some(Err(e)) = written {
        return Err(CliError::Output(e));
    }
    match &output.status {
        RunStatus::Completed if summary.infeasible_ticks > 0 => Err(CliError::Stopped(format!(
            "{} of {} ticks were infeasible within the torque bounds and were bridged by the \
             clamped pseudo-inverse (on_infeasible = \"pseudo-inverse\"): the plan did not \
             validate",
            summary.infeasible_ticks, summary.ticks
        ))),
        RunStatus::Completed => Ok(()),
        RunStatus::Infeasible {
            tick,
            time,
            text: reason,
            ..
        } => Err(CliError::Stopped(format!(
            "infeasible at tick {tick} (t = {time:.3} s): {reason}"
        ))),
        RunStatus::Diverged { tick, time, reason } => Err(CliError::Stopped(format!(
            "the simulation diverged at tick {tick} (t = {time:.3} s): {reason}"
        ))),
        RunStatus::Slip { tick, time, reason } => Err(CliError::Stopped(format!(
            "a friction grasp slipped at tick {tick} (t = {time:.3} s): {reason}"
        ))),
        RunStatus::Interrupted { tick, time, reason } => Err(CliError::Interrupted {
            signal: signals.number().unwrap_or(signal_hook::consts::SIGINT),
            message: format!(
                "interrupted by {reason} before tick {tick} (t = {time:.3} s): the {tick} ticks \
                 simulated are summarised{}",
                if out.is_some() { " and written" } else { "" }
            ),
        }),
    }
}

/// Where `run` streams its records: the summary always; with `--out`, the CSV files and the
/// plots' history.
struct RunSinks {
    summary: SummaryAccumulator,
    files: Option<(CsvStream, History)>,
}

impl RecordSink for RunSinks {
    fn record(&mut self, chunk: &Records) {
        self.summary.record(chunk);
        if let Some((csv, history)) = &mut self.files {
            csv.record(chunk);
            history.record(chunk);
        }
    }
}

/// The termination signals a run listens to (SIGINT, SIGTERM): the first stops the run at the
/// tick, a second (of either) exits at once with 128 + its number.
struct Signals {
    caught: std::sync::Arc<std::sync::atomic::AtomicUsize>,
}

impl Signals {
    fn install() -> Self {
        use signal_hook::consts::{SIGINT, SIGTERM};
        use std::sync::Arc;
        use std::sync::atomic::{AtomicBool, AtomicUsize};
        let caught = Arc::new(AtomicUsize::new(0));
        let armed = Arc::new(AtomicBool::new(false));
        for sig in [SIGINT, SIGTERM] {
            // The shutdown goes first: it fires only once `armed` is set by a first signal.
            // Registration fails only for forbidden signals, which these are not; a run without
            // handlers still runs (and dies on the signal, as before).
            let _ = signal_hook::flag::register_conditional_shutdown(
                sig,
                128 + sig,
                Arc::clone(&armed),
            );
            let _ = signal_hook::flag::register(sig, Arc::clone(&armed));
            let _ = signal_hook::flag::register_usize(sig, Arc::clone(&caught), sig as usize);
        }
        Self { caught }
    }

    /// The first signal's number, once one arrived.
    fn number(&self) -> Option<i32> {
        match self.caught.load(std::sync::atomic::Ordering::SeqCst) {
            0 => None,
            s => Some(s as i32),
        }
    }

    /// The first signal's name, once one arrived.
    fn caught(&self) -> Option<&'static str> {
        self.number().map(|s| match s {
            signal_hook::consts::SIGTERM => "SIGTERM",
            _ => "SIGINT",
        })
    }
}

/// The text summary ([`summary::FIGURES`] say what each figure is).
fn table(config: &CellSpec, s: &Summary, out: Option<&Path>) -> String {
    let mut rows: Vec<(String, String)> = vec![
        ("scenario".into(), config.name().to_string()),
        (
            summary::STATUS.name.into(),
            format!(
                "{} ({} ticks of {} ms)",
                s.status.name(),
                s.ticks,
                s.dt * 1e3
            ),
        ),
        (
            "robots".into(),
            config
                .arms()
                .iter()
                .map(|r| format!("{} ({} joints)", r.name(), r.dof()))
                .collect::<Vec<_>>()
                .join(", "),
        ),
        ("method".into(), config.method().name().into()),
    ];
    if s.ticks == 0 {
        // Stopped before the first tick: there are no figures, only the reason (on stderr).
        rows.push(("planning".into(), format!("{:.3} s", s.plan_time)));
    } else {
        rows.extend(figure_rows(config, s));
    }
    if let Some(dir) = out {
        rows.push(("written to".into(), dir.display().to_string()));
    }
    let w = rows
        .iter()
        .map(|(k, _)| k.chars().count())
        .max()
        .unwrap_or(0);
    rows.iter()
        .map(|(k, v)| format!("{k:<w$}  {v}"))
        .collect::<Vec<_>>()
        .join("\n")
}

/// The figure rows of the table (a run that recorded at least one tick).
fn figure_rows(config: &CellSpec, s: &Summary) -> Vec<(String, String)> {
    let mut rows: Vec<(String, String)> = vec![
        (
            summary::POSITION_ERROR.name.into(),
            format!(
                "max {}, rms {}",
                si_prefixed(s.max_position_error, "m"),
                si_prefixed(s.rms_position_error, "m")
            ),
        ),
        (
            summary::ORIENTATION_ERROR.name.into(),
            format!(
                "max {}, rms {}",
                si_prefixed(s.max_orientation_error, "rad"),
                si_prefixed(s.rms_orientation_error, "rad")
            ),
        ),
        (
            summary::GRIP_WRENCH_ERROR.name.into(),
            format!(
                "force {:.2} %, moment {:.2} % of the largest planned ({}); first tick {:.2} %; arm-dynamics estimate {:.2} %",
                100.0 * s.max_grip_force_error_rel,
                100.0 * s.max_grip_moment_error_rel,
                if config.settle() > 0.0 {
                    format!("after {} s", config.settle())
                } else {
                    "whole run".to_string()
                },
                100.0 * s.first_tick_grip_wrench_error_rel,
                100.0 * s.max_grip_wrench_error_rel_dynamics
            ),
        ),
        (
            summary::INTERNAL_EUCLIDEAN.name.into(),
            format!(
                "planned {:.3} N / {:.3} N·m, measured {:.3} N / {:.3} N·m",
                s.max_internal_planned_euclidean.force,
                s.max_internal_planned_euclidean.moment,
                s.max_internal_measured_euclidean.force,
                s.max_internal_measured_euclidean.moment
            ),
        ),
    ];
    if let (Some(p), Some(m)) = (
        s.max_internal_planned_stiffness,
        s.max_internal_measured_stiffness,
    ) {
        rows.push((
            summary::INTERNAL_STIFFNESS.name.into(),
            format!(
                "planned {:.3} N / {:.3} N·m, measured {:.3} N / {:.3} N·m",
                p.force, p.moment, m.force, m.moment
            ),
        ));
    }
    rows.extend([
        (
            summary::FEEDBACK_SHARE.name.into(),
            format!("{:.4} (RMS τ_fb / RMS τ_ff)", s.feedback_share),
        ),
        (
            summary::TORQUE_CLAMPS.name.into(),
            format!("{} joint-ticks", s.torque_clamps),
        ),
        (
            summary::INFEASIBLE_TICKS.name.into(),
            s.infeasible_ticks.to_string(),
        ),
        (
            summary::CONTACTS.name.into(),
            if s.contact_pairs.is_empty() {
                "none".into()
            } else {
                format!("{} ticks: {}", s.contact_ticks, s.contact_pairs.join("; "))
            },
        ),
    ]);
    if let Some(p) = &s.pads {
        rows.push((summary::FRICTION_PADS.name.into(), p.to_string()));
    }
    rows.extend([
        (
            summary::REALTIME_FACTOR.name.into(),
            format!(
                "{:.1}× ({:.3} s simulated in {:.3} s; planning {:.3} s)",
                s.realtime_factor, s.simulated_time, s.wall_time, s.plan_time
            ),
        ),
        (
            summary::SOLVER_TIME.name.into(),
            format!("{} ns median per tick", s.solver_ns_median),
        ),
    ]);
    rows
}

/// The long help's list of the summary figures ([`summary::FIGURES`]): each figure's name and
/// unit, then its meaning wrapped at 100 columns.
pub(crate) fn figures_help() -> String {
    let mut out = String::from(
        "Summary figures (the table, summary.json and report.html; units of summary.json):",
    );
    for f in summary::FIGURES {
        out.push_str(&format!("\n  {}", heading(f)));
        for line in wrapped(f.meaning, 100 - 6) {
            out.push_str("\n      ");
            out.push_str(&line);
        }
    }
    out
}

/// A figure's name, and its unit in parentheses when it has one.
fn heading(f: &summary::Figure) -> String {
    if f.unit.is_empty() {
        f.name.to_string()
    } else {
        format!("{} ({})", f.name, f.unit)
    }
}

/// `text` broken at spaces into lines of at most `width` characters (a longer word stands
/// alone).
fn wrapped(text: &str, width: usize) -> Vec<String> {
    let mut lines: Vec<String> = Vec::new();
    let mut line = String::new();
    for word in text.split(' ') {
        if !line.is_empty() && line.chars().count() + 1 + word.chars().count() > width {
            lines.push(std::mem::take(&mut line));
        }
        if !line.is_empty() {
            line.push(' ');
        }
        line.push_str(word);
    }
    if !line.is_empty() {
        lines.push(line);
    }
    lines
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn help_lists_every_figure_within_100_columns() {
        let help = figures_help();
        for f in summary::FIGURES {
            assert!(
                help.contains(&format!("\n  {}\n", heading(f))),
                "{}",
                f.name
            );
        }
        assert!(help.lines().all(|l| l.chars().count() <= 100), "{help}");
        assert_eq!(wrapped("a bb ccc", 4), ["a bb", "ccc"]);
        assert_eq!(wrapped("abcdef g", 4), ["abcdef", "g"]);
    }
}
