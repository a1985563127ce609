//! loadshare: optimal load distribution for cooperative multi-robot manipulation.
pub use loadshare_dynamics as dynamics;
pub use loadshare_solver as solver;
