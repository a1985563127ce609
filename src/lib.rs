//! loadshare: optimal load distribution for cooperative multi-robot manipulation.
//!
//! Re-exports the dynamics (`loadshare-dynamics`) and solver (`loadshare-solver`) crates, and
//! provides [`cell`]: the bridge from several URDF arms placed in one world to the solver's
//! [`solver::LoadProblem`].
pub use loadshare_dynamics as dynamics;
pub use loadshare_solver as solver;

pub mod cell;

pub use cell::*;
pub mod scenario;
