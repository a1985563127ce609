//! Loading the robot a command works on: a URDF file or the embedded default, with joints
//! optionally locked, and the frame it reports on.

use std::path::{Path, PathBuf};

use loadshare_dynamics::{Model, PackagePaths, UrdfOptions};

use super::CliError;

/// The embedded default robot: the project's UR5-class arm (`assets/urdf/ur5.urdf`), the copy
/// the binary carries for its embedded scenario (`loadshare::scenario::EMBEDDED_URDFS`).
pub fn default_urdf() -> &'static str {
    loadshare::scenario::embedded_urdf("ur5.urdf").expect("the binary embeds ur5.urdf")
}
/// The frame used with the embedded default robot when `--frame` is not given.
pub const DEFAULT_FRAME: &str = "tool0";

/// Loads `urdf` (or the embedded default), then locks `lock` at 0 clamped into each joint's
/// position limits (Pinocchio's `buildReducedModel` convention).
/// `package_dirs` are searched first for `package://` meshes (then the environment).
pub fn load(
    urdf: Option<&Path>,
    package_dirs: &[PathBuf],
    lock: &[String],
) -> Result<Model, CliError> {
    let options = UrdfOptions {
        packages: PackagePaths::from_env(package_dirs.to_vec()),
        ..UrdfOptions::default()
    };
    let model = match urdf {
        Some(path) => Model::from_urdf_file(path, &options)?,
        None => Model::from_urdf_str(default_urdf(), &options)?,
    };
    if lock.is_empty() {
        return Ok(model);
    }
    let names: Vec<&str> = lock.iter().map(String::as_str).collect();
    Ok(model.reduced_at_zero(&names)?)
}

/// The frame for `--frame` (required for a URDF file, `tool0` for the default robot).
pub fn frame(
    model: &Model,
    urdf: Option<&Path>,
    frame: Option<&str>,
) -> Result<loadshare_dynamics::FrameId, CliError> {
    match (frame, urdf) {
        (Some(name), _) => Ok(model.find_frame(name)?),
        (None, None) => Ok(model.find_frame(DEFAULT_FRAME)?),
        (None, Some(path)) => Err(CliError::Input(format!(
            "--frame is required with --urdf {} (frames: {})",
            path.display(),
            model
                .frames
                .iter()
                .map(|f| f.name.as_str())
                .collect::<Vec<_>>()
                .join(", ")
        ))),
    }
}
