//! The limits every command applies at its boundaries, and the output guard (README, "Limits
//! and hostile input").
//!
//! - **Inputs** are bounded in size ([`MAX_INPUT_BYTES`], the URDF loader's
//!   [`loadshare_dynamics::UrdfLimits`]), in the work they ask for (degrees of freedom, robots,
//!   printed numbers) and in magnitude ([`check_range`]): a finite number beyond a physically
//!   meaningful bound is refused where it enters, naming the field, rather than overflowing
//!   later.
//! - **Outputs** pass [`check_output`] before anything is printed: serde_json turns a NaN or ±∞
//!   into `null`, so a `null` anywhere but at the paths a command documents as nullable is a
//!   result that is not a finite number, and becomes a typed error naming its JSON path (exit
//!   status 2: the inputs are too large). Text reports print the numbers of the checked JSON
//!   document, so they are covered too.

use std::path::Path;

use serde_json::Value;

use super::CliError;
use loadshare_numfmt::Num;

/// Largest states or problem file (bytes), stdin included.
pub(crate) const MAX_INPUT_BYTES: u64 = 16 << 20;

/// Default of `--max-dof` (`dynamics`, `bench`): the most degrees of freedom accepted (the mass
/// matrix printed by `dynamics` has n² entries; one 1000-DoF state takes about 0.3 s).
pub(crate) const DEFAULT_MAX_DOF: usize = 1000;

/// Largest magnitude of a state component (q in rad or m, q̇ per s, q̈ per s²) and of a gravity
/// component (m/s²). With the URDF loader's magnitude bounds it keeps every term of the
/// equation of motion finite.
pub(crate) const MAX_STATE: f64 = 1e6;

/// Most numbers `dynamics` prints in one document: states × (n² + 9n + 18), about 200 MB of JSON.
pub(crate) const MAX_DYNAMICS_NUMBERS: usize = 10_000_000;

/// Most `--n` × DoF for `bench` (its random states are kept in memory: 32 bytes per entry).
pub(crate) const MAX_BENCH_ENTRIES: usize = 10_000_000;

/// Most `--reps` for `bench`.
pub(crate) const MAX_BENCH_REPS: usize = 100_000;

/// Most robots in a `solve` problem (the internal-force report is dense in 6 l × 6 l; 128
/// robots take about 0.5 s).
pub(crate) const MAX_ROBOTS: usize = 128;

/// Most joints of one robot in a `solve` problem.
pub(crate) const MAX_ROBOT_JOINTS: usize = 1000;

/// Reads a whole file, or stdin for `-`, of at most [`MAX_INPUT_BYTES`] (never reading more than
/// one byte past the limit), as UTF-8.
pub(crate) fn read_limited(path: &Path) -> Result<String, CliError> {
    use loadshare_dynamics::ReadLimitedError as E;
    let read = if path.as_os_str() == "-" {
        loadshare_dynamics::read_stream_limited(std::io::stdin().lock(), MAX_INPUT_BYTES)
    } else {
        loadshare_dynamics::read_limited(path, MAX_INPUT_BYTES)
    };
    read.map_err(|e| match e {
        E::Io(source) => CliError::Read {
            path: path.to_path_buf(),
            source,
        },
        E::TooLarge { found, limit } => CliError::InputTooLarge {
            path: path.to_path_buf(),
            found,
            limit,
        },
        e @ E::NotAFile { .. } => CliError::Read {
            path: path.to_path_buf(),
            source: std::io::Error::new(std::io::ErrorKind::InvalidInput, e.to_string()),
        },
        E::NotUtf8 { offset } => CliError::NotUtf8 {
            path: path.to_path_buf(),
            offset,
        },
    })
}

/// Refuses a finite `x` outside `[-max, max]`, or a non-zero `|x|` below `min` (`min = 0`: no
/// lower bound; 0 itself passes, for the caller's own checks), naming `what` and the accepted
/// range. `unit` has a leading space or is empty.
pub(crate) fn check_range(
    what: impl FnOnce() -> String,
    x: f64,
    min: f64,
    max: f64,
    unit: &str,
) -> Result<(), CliError> {
    let a = x.abs();
    if a <= max && (a >= min || x == 0.0) {
        return Ok(());
    }
    let range = if min > 0.0 {
        format!("{} <= |x| <= {}{unit}", Num(min), Num(max))
    } else {
        format!("|x| <= {}{unit}", Num(max))
    };
    Err(CliError::OutOfRange {
        what: what(),
        value: x,
        range,
    })
}

/// A size limit: `found` must not exceed `limit`; `what` says what was counted and `hint` how to
/// change it (or why it exists).
pub(crate) fn check_limit(
    what: impl FnOnce() -> String,
    found: usize,
    limit: usize,
    hint: &'static str,
) -> Result<(), CliError> {
    if found <= limit {
        Ok(())
    } else {
        Err(CliError::Limit {
            what: what(),
            found,
            limit,
            hint,
        })
    }
}

/// One step of a JSON path.
#[derive(Clone, Copy)]
enum Step<'a> {
    Key(&'a str),
    Index(usize),
}

fn path_string(steps: &[Step<'_>], generic: bool) -> String {
    let mut s = String::new();
    for step in steps {
        match step {
            Step::Key(k) => {
                if !s.is_empty() {
                    s.push('.');
                }
                s.push_str(k);
            }
            Step::Index(_) if generic => s.push_str("[]"),
            Step::Index(i) => s.push_str(&format!("[{i}]")),
        }
    }
    s
}

/// Fails on the first `null` in `doc` whose path is not one of `nullable`: such a null is a
/// number that was NaN or ±∞ when the document was built. Paths are written
/// `results[].mass_matrix[][]` (`[]` matches any index); the error names the concrete one,
/// after `prefix` (the path of `doc` in the printed document, or empty).
pub(crate) fn check_output(doc: &Value, prefix: &str, nullable: &[&str]) -> Result<(), CliError> {
    fn walk<'a>(
        v: &'a Value,
        steps: &mut Vec<Step<'a>>,
        prefix: &str,
        nullable: &[&str],
    ) -> Result<(), CliError> {
        match v {
            Value::Null => {
                let generic = path_string(steps, true);
                if nullable.contains(&generic.as_str()) {
                    return Ok(());
                }
                let here = path_string(steps, false);
                let path = match (prefix.is_empty(), here.is_empty()) {
                    (true, _) => here,
                    (false, true) => prefix.to_string(),
                    (false, false) if here.starts_with('[') => format!("{prefix}{here}"),
                    (false, false) => format!("{prefix}.{here}"),
                };
                Err(CliError::NonFiniteOutput { path })
            }
            Value::Array(a) => {
                for (i, x) in a.iter().enumerate() {
                    steps.push(Step::Index(i));
                    walk(x, steps, prefix, nullable)?;
                    steps.pop();
                }
                Ok(())
            }
            Value::Object(m) => {
                for (k, x) in m {
                    steps.push(Step::Key(k));
                    walk(x, steps, prefix, nullable)?;
                    steps.pop();
                }
                Ok(())
            }
            Value::Bool(_) | Value::Number(_) | Value::String(_) => Ok(()),
        }
    }
    walk(doc, &mut Vec::new(), prefix, nullable)
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn non_finite_numbers_are_named_by_path() {
        let doc = json!({"results": [{"tau": [1.0, f64::NAN]}], "alpha": null});
        match check_output(&doc, "", &["alpha"]) {
            Err(CliError::NonFiniteOutput { path }) => assert_eq!(path, "results[0].tau[1]"),
            r => panic!("{r:?}"),
        }
        let r = json!({"mass_matrix": [[1.0, f64::INFINITY]]});
        match check_output(&r, "results[3]", &[]) {
            Err(e @ CliError::NonFiniteOutput { .. }) => {
                assert!(
                    e.to_string().contains("results[3].mass_matrix[0][1]"),
                    "{e}"
                );
            }
            r => panic!("{r:?}"),
        }
        // Documented nulls pass, at any index.
        let ok = json!({"joints": [{"lower": null}, {"lower": 1.0}], "tau": [0.5]});
        check_output(&ok, "", &["joints[].lower"]).unwrap();
        // ... but only at their path.
        let bad = json!({"joints": [{"upper": null}]});
        assert!(check_output(&bad, "", &["joints[].lower"]).is_err());
    }

    #[test]
    fn ranges_name_the_field_and_the_bound() {
        check_range(String::new, 1e6, 0.0, 1e6, " m").unwrap();
        check_range(String::new, 0.0, 1e-12, 1e12, "").unwrap();
        let e = check_range(|| "state 0: qd[0]".into(), -1e155, 0.0, 1e6, "").unwrap_err();
        assert_eq!(
            e.to_string(),
            "state 0: qd[0] = -1e155 is outside the accepted range |x| <= 1e6"
        );
        let e = check_range(|| "w".into(), 1e-320, 1e-12, 1e12, "").unwrap_err();
        assert!(e.to_string().ends_with("range 1e-12 <= |x| <= 1e12"), "{e}");
    }
}
