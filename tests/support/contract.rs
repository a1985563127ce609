//! The command-line contract on any input (README, "Limits and hostile input"), as one oracle
//! shared by `tests/hostile.rs` (the reproducers of the hostile-input issue) and
//! `tests/mutation.rs` (seeded mutations of every input file kind):
//!
//! - the process ends by itself with status 0, 1 or 2 (no panic, which is 101; no signal, which
//!   is what the CPU-time and address-space limits of [`run_limited`] turn a runaway into);
//! - status 2 (input that cannot be used) and 1 (a valid input without an answer, only `solve`:
//!   infeasible, or a back-end's numerical failure) print one line starting `error: ` first on
//!   stderr, then only `  caused by: ` lines (or clap's usage hints);
//! - status 0 and an infeasible `solve` print exactly one JSON document whose every `null` is at
//!   a key the command documents as nullable: serde_json prints NaN and ±∞ as `null`, so any
//!   other `null` is a number that was not finite.

use std::ffi::OsStr;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use serde_json::Value;

/// CPU time and address space a run may use.
#[derive(Clone, Copy, Debug)]
pub struct Budget {
    /// CPU seconds (`ulimit -t`; the kernel stops the process with SIGXCPU past it).
    pub cpu_seconds: u32,
    /// Address space in KiB (`ulimit -v`; an allocation beyond it fails and Rust aborts).
    pub memory_kib: u64,
}

/// What one run did.
#[derive(Debug)]
pub struct Outcome {
    /// Exit status, `None` when a signal ended the process.
    pub code: Option<i32>,
    /// The signal, if one ended the process.
    pub signal: Option<i32>,
    /// Standard output.
    pub stdout: Vec<u8>,
    /// Standard error, lossily decoded.
    pub stderr: String,
    /// Wall-clock time.
    pub wall: Duration,
}

/// Runs the binary with `args` under `budget` (through `/bin/sh`'s `ulimit`, which every Linux
/// and macOS CI machine has), stdin closed.
pub fn run_limited<S: AsRef<OsStr>>(args: &[S], budget: Budget) -> Outcome {
    use std::os::unix::process::ExitStatusExt;
    let script = format!(
        "ulimit -t {} && ulimit -v {} && exec \"$0\" \"$@\"",
        budget.cpu_seconds, budget.memory_kib
    );
    let t0 = Instant::now();
    let out = Command::new("/bin/sh")
        .arg("-c")
        .arg(script)
        .arg(env!("CARGO_BIN_EXE_loadshare"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .stdin(Stdio::null())
        .output()
        .expect("run loadshare through /bin/sh");
    Outcome {
        code: out.status.code(),
        signal: out.status.signal(),
        stdout: out.stdout,
        stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
        wall: t0.elapsed(),
    }
}

/// The keys whose value a command may print as `null` (documented in its module and the
/// README): an infinite URDF limit, absent names and what does not apply to a collision or visual shape
/// (`inspect`); no shares for F = 0, no
/// distribution when infeasible, absent optional parts and costs, an infinite torque bound in
/// the infeasibility detail (`solve`). `dynamics` and `bench` print no `null`.
pub fn nullable_keys(command: &str) -> &'static [&'static str] {
    match command {
        "inspect" => &[
            "parent",
            "lower",
            "upper",
            "velocity",
            "effort",
            "mimic_of",
            "carried_by",
            "parent_joint",
            "filename",
            "resolved",
            "format",
            "triangles",
            "not_read",
            "rgba",
        ],
        "solve" => &[
            "alpha",
            "tau",
            "cost",
            "reference_wrenches",
            "grip_wrenches",
            "internal",
            "stiffness_weighted",
            "at_min",
            "at_max",
            "zero_internal_cost",
            "full_cost",
            "cost_ratio_zero_internal_over_full",
            "tau_min",
            "tau_max",
        ],
        _ => &[],
    }
}

/// The first `null` in `v` at a key not in `allowed`, as a path.
pub fn stray_null(v: &Value, allowed: &[&str]) -> Option<String> {
    fn walk(v: &Value, path: &mut String, key: Option<&str>, allowed: &[&str]) -> Option<String> {
        match v {
            Value::Null if key.is_some_and(|k| allowed.contains(&k)) => None,
            Value::Null => Some(path.clone()),
            Value::Array(a) => a.iter().enumerate().find_map(|(i, x)| {
                let len = path.len();
                path.push_str(&format!("[{i}]"));
                // An array element is not at a key: `"tau": [null]` is a stray null.
                let r = walk(x, path, None, allowed);
                path.truncate(len);
                r
            }),
            Value::Object(m) => m.iter().find_map(|(k, x)| {
                let len = path.len();
                path.push('.');
                path.push_str(k);
                let r = walk(x, path, Some(k), allowed);
                path.truncate(len);
                r
            }),
            _ => None,
        }
    }
    walk(v, &mut String::new(), None, allowed)
}

/// Checks the contract for a run of subcommand `command` (`inspect --json`, `dynamics`,
/// `bench --json` or `solve`); `Err` says what was broken.
pub fn check(command: &str, out: &Outcome) -> Result<(), String> {
    let Some(code) = out.code else {
        return Err(format!(
            "ended by signal {:?} (24 = CPU time limit; 6 or 11 = abort or crash, e.g. out of \
             address space) after {:?}; stderr: {}",
            out.signal,
            out.wall,
            tail(&out.stderr)
        ));
    };
    if out.stderr.contains("panicked") {
        return Err(format!("panic: {}", tail(&out.stderr)));
    }
    let json = || -> Result<Value, String> {
        serde_json::from_slice(&out.stdout).map_err(|e| {
            format!(
                "exit {code}: stdout is not one JSON document ({e}): {}",
                tail(&String::from_utf8_lossy(&out.stdout))
            )
        })
    };
    let no_stray_null = |doc: &Value| match stray_null(doc, nullable_keys(command)) {
        Some(path) => Err(format!(
            "exit {code}: `{path}` is null (a number that was not finite)"
        )),
        None => Ok(()),
    };
    match code {
        0 => {
            let doc = json()?;
            no_stray_null(&doc)?;
            if command == "solve" && doc["status"] != "optimal" {
                return Err(format!("exit 0 with status {}", doc["status"]));
            }
            if command == "run" && doc["status"] != "completed" {
                return Err(format!("exit 0 with status {}", doc["status"]));
            }
            Ok(())
        }
        1 | 2 => {
            let mut lines = out.stderr.lines();
            let first = lines.next().unwrap_or("");
            if !first.starts_with("error: ") {
                return Err(format!(
                    "exit {code}: stderr does not start with `error: `: {}",
                    tail(&out.stderr)
                ));
            }
            if let Some(bad) = lines.find(|l| {
                !(l.starts_with("  caused by: ")
                    || l.is_empty()
                    || l.starts_with("For more information")
                    || l.starts_with("Usage:")
                    || l.starts_with("  tip:"))
            }) {
                return Err(format!("exit {code}: unexpected stderr line {bad:?}"));
            }
            if code == 2 {
                if !out.stdout.is_empty() {
                    return Err("exit 2 with output on stdout".into());
                }
                return Ok(());
            }
            if command == "run" {
                // A valid run that stopped: its summary is printed and the reason is named.
                let doc = json()?;
                no_stray_null(&doc)?;
                let stopped = (doc["status"] == "infeasible" && first.contains("infeasible"))
                    || (doc["status"] == "diverged" && first.contains("diverged"))
                    || (doc["status"] == "completed" && first.contains("bridged"));
                return if stopped {
                    Ok(())
                } else {
                    Err(format!(
                        "exit 1 with status {} and message {first:?}",
                        doc["status"]
                    ))
                };
            }
            if command != "solve" {
                return Err(format!("exit 1 from `{command}`: {first}"));
            }
            if out.stdout.is_empty() {
                // A back-end's numerical failure names the back-end and its status.
                return if first.contains("clarabel") && first.contains("status") {
                    Ok(())
                } else {
                    Err(format!("exit 1 without a document: {first}"))
                };
            }
            let doc = json()?;
            no_stray_null(&doc)?;
            if doc["status"] != "infeasible" || !first.contains("infeasible") {
                return Err(format!(
                    "exit 1 with status {} and message {first:?}",
                    doc["status"]
                ));
            }
            Ok(())
        }
        other => Err(format!("exit status {other}: {}", tail(&out.stderr))),
    }
}

/// The last 600 characters of `s` (the useful end of a backtrace or a long document).
fn tail(s: &str) -> String {
    let n = s.chars().count();
    s.chars().skip(n.saturating_sub(600)).collect()
}
