//! loadshare: optimal load distribution for cooperative multi-robot manipulation.
//!
//! Re-exports the dynamics (`loadshare-dynamics`), solver (`loadshare-solver`) and world
//! (`loadshare-world`) crates, and holds the stages that join them, in the order the data flows:
//! [`plan`] (object trajectory → each arm's q, q̇, q̈) → [`cell`] (arms in one world → the
//! solver's [`solver::LoadProblem`]) → [`run`] (the closed loop in the Rapier world, recorded)
//! → [`summary`] (the figures a person reads).
//!
//! After the run, the artifacts: [`plots`] (SVG), [`report`] (one self-contained HTML page with a
//! 3D replay) and [`output`] (the files of `--out`), sharing [`artifact`]; all of them read the
//! [`records`] of the run.
pub use loadshare_dynamics as dynamics;
pub use loadshare_solver as solver;
pub use loadshare_world as world;

// The stages, in the order the data flows.
pub mod artifact;
pub mod cell;
pub mod output;
pub mod plan;
pub mod plots;
pub mod records;
pub mod report;
pub mod run;
pub mod scenario;
pub mod summary;

pub use cell::{CellError, CellRobot, CooperativeCell, JointState};
