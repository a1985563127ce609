//! loadshare-solver: the Choi–Lee optimal load distribution for several robots rigidly grasping
//! one object, reference solvers on Clarabel, and the grasp's internal-force subspaces
//! (Mercorelli). It takes matrices, not URDFs: it does not depend on loadshare-dynamics.

// Load distribution (Choi–Lee).
pub mod backend;
pub mod clarabel;
pub mod clarabel_reduced;
pub mod error;
pub mod full_qp;
pub mod infeasibility;
pub mod knapsack;
pub mod method;
pub mod pipeline;
pub mod problem;
pub mod pseudo_inverse;
pub mod reduction;
pub mod report;
pub mod restriction;
pub mod resultant_split;
pub mod share_qp;
pub mod transfer;
pub mod two_robot;

// Grasp and internal forces (Mercorelli).
pub mod grasp;
pub mod internal;
pub mod linearised;
pub mod subspace;

pub use backend::*;
pub use clarabel::*;
pub use clarabel_reduced::*;
pub use error::*;
pub use full_qp::*;
pub use grasp::*;
pub use infeasibility::*;
pub use internal::*;
pub use knapsack::*;
pub use linearised::*;
pub use method::*;
pub use pipeline::*;
pub use problem::*;
pub use pseudo_inverse::*;
pub use reduction::*;
pub use report::*;
pub use restriction::*;
pub use resultant_split::*;
pub use share_qp::*;
pub use subspace::*;
pub use transfer::*;
pub use two_robot::*;
