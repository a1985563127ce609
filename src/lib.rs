//! loadshare: optimal load distribution for cooperative multi-robot manipulation.
//!
//! Re-exports the dynamics (`loadshare-dynamics`), solver (`loadshare-solver`) and world
//! (`loadshare-world`) crates, and holds the stages that join them, in the order the data flows:
//! [`scenario`] (a scenario file or builder → one validated `CellSpec`) → [`plan`] (object trajectory
//! → each arm's q, q̇, q̈) → [`cell`] (arms in one world → the solver's
//! [`solver::LoadProblem`]) → [`run`](mod@run) (the closed loop in the Rapier world, recorded) →
//! [`summary`] (the figures a person reads, and what each means: [`summary::FIGURES`]) →
//! [`output`] (the files of `--out`: CSV, JSON, SVG plots and one self-contained HTML report
//! with a 3D replay).
//!
//! Every stage reads the [`records`] of the run. The modules listed are the API; the root
//! re-exports the names a caller of the whole pipeline needs. The plots and the report are
//! internals of [`output`].
pub use loadshare_dynamics as dynamics;
pub use loadshare_solver as solver;
pub use loadshare_world as world;

// The stages, in the order the data flows.
pub mod cell;
pub mod output;
pub mod plan;
pub mod records;
pub mod result_dir;
pub mod run;
pub mod scenario;
pub mod summary;

// What `output` writes with.
mod artifact;
mod feedback;
mod plots;
mod report;

pub use cell::{CellError, CellRobot, CooperativeCell, JointState};
pub use output::{OutputError, write_outputs};
pub use records::{Records, RunOutput, RunStatus};
pub use run::{RunError, run};
pub use scenario::{CellBuilder, CellSpec, ScenarioError, load_default, load_file};
pub use summary::{FIGURES, Figure, Summary, summarize};
