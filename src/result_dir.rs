//! The `--out` directory of a run: checked before the first tick, written in a staging
//! directory beside it, and moved into place only when every file is written, so that a reader
//! never sees a half-written result or two runs' files mixed.
//!
//! * [`ResultDir::prepare`] (before the run): the destination must be a new path, an empty
//!   directory, or a previous result (a directory holding only files a run writes: a user's
//!   directory is never replaced). It creates the staging directory `.<name>.partial-<pid>-<n>`
//!   beside it, so a read-only or full parent, or a destination that is a file, fails before
//!   any simulation.
//! * the run writes into [`ResultDir::staging`];
//! * [`ResultDir::commit`]: the old result (if any) is renamed aside, the staging directory
//!   renamed to the destination, the old result removed. Two runs committing to one destination
//!   each move a whole directory: the destination ends as one run's result, whole.
//! * dropped without a commit (a write failed), the staging directory is removed.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

use crate::artifact::OutputError;

/// A run's result directory being written (module docs).
#[derive(Debug)]
pub struct ResultDir {
    destination: PathBuf,
    staging: PathBuf,
    committed: bool,
}

/// Distinguishes staging directories of one process.
static SEQUENCE: AtomicU64 = AtomicU64::new(0);

/// Whether `name` is a file a run writes (`summary.json`, `*.csv`, `*.svg`, `report.html`, …).
fn is_result_file(name: &str) -> bool {
    matches!(
        name,
        "summary.json"
            | "scenario.json"
            | "report.html"
            | "object.csv"
            | "joints.csv"
            | "grips.csv"
    ) || (name.ends_with(".svg") && !name.contains('/'))
}

fn destination_error(path: &Path, reason: impl Into<String>) -> OutputError {
    OutputError::Destination {
        path: path.to_path_buf(),
        reason: reason.into(),
    }
}

impl ResultDir {
    /// Checks `destination` and creates the staging directory beside it (module docs).
    pub fn prepare(destination: &Path) -> Result<Self, OutputError> {
        let name = destination
            .file_name()
            .and_then(|n| n.to_str())
            .filter(|n| !n.is_empty() && *n != "." && *n != "..")
            .ok_or_else(|| {
                destination_error(
                    destination,
                    "needs a final path component (a directory name)",
                )
            })?;
        match std::fs::symlink_metadata(destination) {
            Ok(meta) if meta.is_dir() => {
                let entries = std::fs::read_dir(destination).map_err(|source| OutputError::Io {
                    path: destination.to_path_buf(),
                    source,
                })?;
                for e in entries {
                    let e = e.map_err(|source| OutputError::Io {
                        path: destination.to_path_buf(),
                        source,
                    })?;
                    let file = e.file_name();
                    let file = file.to_string_lossy();
                    let is_file = e.file_type().is_ok_and(|t| t.is_file());
                    if !(is_file && is_result_file(&file)) {
                        return Err(destination_error(
                            destination,
                            format!(
                                "exists and holds `{file}`, which a run does not write: give a \
                                 new or empty directory, or a previous result to replace"
                            ),
                        ));
                    }
                }
            }
            Ok(_) => {
                return Err(destination_error(
                    destination,
                    "exists and is not a directory",
                ));
            }
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
            Err(source) => {
                return Err(OutputError::Io {
                    path: destination.to_path_buf(),
                    source,
                });
            }
        }
        let parent = match destination.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => PathBuf::from("."),
        };
        std::fs::create_dir_all(&parent).map_err(|source| OutputError::Io {
            path: parent.clone(),
            source,
        })?;
        let staging = parent.join(format!(
            ".{name}.partial-{}-{}",
            std::process::id(),
            SEQUENCE.fetch_add(1, Ordering::Relaxed)
        ));
        std::fs::create_dir(&staging).map_err(|source| OutputError::Io {
            path: staging.clone(),
            source,
        })?;
        // A full or read-only file system shows itself now, not after the run.
        let probe = staging.join(".probe");
        std::fs::write(&probe, b"loadshare")
            .and_then(|()| std::fs::remove_file(&probe))
            .map_err(|source| OutputError::Io {
                path: staging.clone(),
                source,
            })?;
        Ok(Self {
            destination: destination.to_path_buf(),
            staging,
            committed: false,
        })
    }

    /// Where the run writes its files.
    pub fn staging(&self) -> &Path {
        &self.staging
    }

    /// The destination.
    pub fn destination(&self) -> &Path {
        &self.destination
    }

    /// `error` with a path inside the staging directory named as it will be in the
    /// destination (`out/object.csv`, not `.out.partial-…/object.csv`): what the user knows.
    pub fn in_destination(&self, error: OutputError) -> OutputError {
        match error {
            OutputError::Io { path, source } => {
                let path = match path.strip_prefix(&self.staging) {
                    Ok(rel) => self.destination.join(rel),
                    Err(_) => path,
                };
                OutputError::Io { path, source }
            }
            other => other,
        }
    }

    /// Moves the written result into place (module docs).
    pub fn commit(mut self) -> Result<(), OutputError> {
        let mut aside = self.staging.clone().into_os_string();
        aside.push("-old");
        let aside = PathBuf::from(aside);
        // Another run may commit to the same destination at the same time: each attempt moves
        // whole directories only, and a few retries settle the race.
        let mut last = None;
        for _ in 0..8 {
            let _ = std::fs::remove_dir_all(&aside);
            let moved_old = match std::fs::rename(&self.destination, &aside) {
                Ok(()) => true,
                Err(e) if e.kind() == std::io::ErrorKind::NotFound => false,
                Err(source) => {
                    return Err(OutputError::Io {
                        path: self.destination.clone(),
                        source,
                    });
                }
            };
            match std::fs::rename(&self.staging, &self.destination) {
                Ok(()) => {
                    self.committed = true;
                    if moved_old {
                        let _ = std::fs::remove_dir_all(&aside);
                    }
                    return Ok(());
                }
                Err(e) => {
                    if moved_old {
                        // Put the old result back if nothing took its place.
                        let _ = std::fs::rename(&aside, &self.destination);
                    }
                    last = Some(e);
                }
            }
        }
        let _ = std::fs::remove_dir_all(&aside);
        Err(OutputError::Io {
            path: self.destination.clone(),
            source: last.unwrap_or_else(|| std::io::Error::other("rename failed")),
        })
    }
}

impl Drop for ResultDir {
    fn drop(&mut self) {
        if !self.committed {
            let _ = std::fs::remove_dir_all(&self.staging);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn temp(tag: &str) -> PathBuf {
        let d =
            std::env::temp_dir().join(format!("loadshare-resultdir-{tag}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn a_result_replaces_a_previous_one_whole_and_a_user_directory_is_refused() {
        let root = temp("replace");
        let dest = root.join("out");
        // First run: a new directory.
        let r = ResultDir::prepare(&dest).unwrap();
        std::fs::write(r.staging().join("summary.json"), "1").unwrap();
        std::fs::write(r.staging().join("torques_old.svg"), "x").unwrap();
        r.commit().unwrap();
        // Second run: replaces the first whole (no stale torque plot).
        let r = ResultDir::prepare(&dest).unwrap();
        std::fs::write(r.staging().join("summary.json"), "2").unwrap();
        r.commit().unwrap();
        assert_eq!(
            std::fs::read_to_string(dest.join("summary.json")).unwrap(),
            "2"
        );
        assert!(!dest.join("torques_old.svg").exists());
        // Nothing is left beside it.
        let left: Vec<_> = std::fs::read_dir(&root).unwrap().collect();
        assert_eq!(left.len(), 1, "{left:?}");
        // A directory with a file a run does not write is refused before the run.
        std::fs::write(dest.join("notes.txt"), "mine").unwrap();
        match ResultDir::prepare(&dest) {
            Err(OutputError::Destination { reason, .. }) => assert!(reason.contains("notes.txt")),
            other => panic!("{other:?}"),
        }
        // So is a file.
        match ResultDir::prepare(&dest.join("notes.txt")) {
            Err(OutputError::Destination { reason, .. }) => {
                assert!(reason.contains("not a directory"))
            }
            other => panic!("{other:?}"),
        }
        std::fs::remove_dir_all(&root).unwrap();
    }

    #[test]
    fn a_failed_write_is_named_in_the_destination() {
        let root = temp("names");
        let dest = root.join("out");
        let r = ResultDir::prepare(&dest).unwrap();
        let e = OutputError::Io {
            path: r.staging().join("object.csv"),
            source: std::io::Error::other("disk full"),
        };
        match r.in_destination(e) {
            OutputError::Io { path, .. } => assert_eq!(path, dest.join("object.csv")),
            other => panic!("{other:?}"),
        }
        drop(r);
        std::fs::remove_dir_all(&root).unwrap();
    }

    #[test]
    fn an_abandoned_result_leaves_nothing() {
        let root = temp("abandon");
        let dest = root.join("out");
        let r = ResultDir::prepare(&dest).unwrap();
        std::fs::write(r.staging().join("summary.json"), "1").unwrap();
        drop(r);
        assert_eq!(std::fs::read_dir(&root).unwrap().count(), 0);
        std::fs::remove_dir_all(&root).unwrap();
    }
}
