//! Load distribution under friction (issue #16): robots that hold the object by pressing flat
//! rectangular **pads** on it, so that the object stays up only through friction and the squeeze
//! (an internal force, in ker G) is what makes the grasp work.
//!
//! # Conventions (those of [`crate::LoadProblem`], plus the pad)
//! * World frame; wrenches force first `[f (N); m (N·m)]`.
//! * Robot i's [`RobotTerms`] are unchanged: its **grip point is the pad centre**, `offset` =
//!   pad centre − reference point (Choi–Lee eq. 3), `jacobian` the 6 × n_i Jacobian
//!   world-aligned at the pad centre (eq. 1), `bias` u_i (eq. 5), bounds (eq. 7), weights (eq. 8).
//! * The **pad wrench** `F_i` is the wrench the pad applies **on** the object at the pad centre,
//!   world axes (the grip wrench of Choi–Lee eq. 1, 5), so `τ_i = u_i + J_iᵀ F_i`.
//! * The **pad frame** ([`PadContact::rotation`], pad frame → world): origin at the pad centre,
//!   x and y along the rectangle's edges (half-sizes a, b), **z the inward normal**: it points
//!   from the pad INTO the object, so a pad pushing on the object has a positive normal force.
//!
//! # The exact contact model (four corners)
//! A rigid rectangular pad pressed on a flat face transmits exactly the wrenches of four point
//! contacts at its corners `p_j = (±a, ±b, 0)` (pad frame), each force `c_j` (pad frame) in its
//! Coulomb cone. The pad wrench about its centre is
//!
//! `F_i = [R_i^pad Σ_j c_j ; R_i^pad Σ_j p_j × c_j]`   (world axes, `R_i^pad` = `rotation`).
//!
//! # The margin rule
//! The planned corner forces stay in the cone of the **margined** coefficient
//! `μ' = μ / (1 + margin)`: `‖(c_jx, c_jy)‖ ≤ μ' c_jz` (so `c_jz ≥ 0`). A margin of 0.1 leaves
//! a 10 % reserve on the tangential-to-normal ratio at every corner: the plan survives a true μ
//! 1/(1.1) ≈ 9 % lower than the nominal one. And the pad's total normal force is at least
//! `min_normal_force`: `Σ_j c_jz ≥ f_min` (on the sum, not per corner: a pad may tilt its
//! pressure to one edge, which the centre of pressure reports).
//!
//! The solver is in `friction_solver` ([`crate::FrictionSolver`]); the derivation and the
//! choices are in `docs/friction_distribution.md`.

use crate::error::{PadField, SolverError};
use crate::problem::{LoadProblem, ObjectState, RobotTerms};
use nalgebra::{Matrix3, SMatrix, Vector3, Vector6};

/// One flat rectangular pad pressed on the object (module docs for the frame and the margin rule).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PadContact {
    /// Pad frame → world rotation. Column 0 and 1: the rectangle's edge directions (the
    /// half-sizes are along them); **column 2: the inward normal n** (from the pad into the
    /// object). Orthonormal with det +1 (within 1e-9).
    pub rotation: Matrix3<f64>,
    /// Half-sizes (a, b) of the rectangle along the pad's x and y axes (m), finite and ≥ 0
    /// (0 × 0 is a point contact).
    pub half_size: [f64; 2],
    /// Friction coefficient μ (Coulomb), finite and > 0.
    pub mu: f64,
    /// Safety margin ≥ 0: the planned forces stay in the cone of `μ' = μ / (1 + margin)`.
    pub margin: f64,
    /// Minimum total normal force of the pad, `Σ_j c_jz ≥ f_min` (N), finite and ≥ 0.
    pub min_normal_force: f64,
}

impl PadContact {
    /// A pad whose inward normal is `normal` (world; normalised here), with the rectangle's
    /// first edge along the component of `edge` orthogonal to it. `None` if `normal` is zero or
    /// not finite, or `edge` is (nearly) parallel to it.
    pub fn from_normal(
        normal: Vector3<f64>,
        edge: Vector3<f64>,
        half_size: [f64; 2],
        mu: f64,
        margin: f64,
        min_normal_force: f64,
    ) -> Option<Self> {
        let n = normal.try_normalize(1e-12)?;
        let x = (edge - n * n.dot(&edge)).try_normalize(1e-9 * edge.norm().max(1e-300))?;
        let y = n.cross(&x);
        Some(Self {
            rotation: Matrix3::from_columns(&[x, y, n]),
            half_size,
            mu,
            margin,
            min_normal_force,
        })
    }

    /// The planned (margined) friction coefficient `μ' = μ / (1 + margin)`.
    pub fn planned_mu(&self) -> f64 {
        self.mu / (1.0 + self.margin)
    }

    /// The inward normal n (world), column 2 of the rotation.
    pub fn normal(&self) -> Vector3<f64> {
        self.rotation.column(2).into_owned()
    }

    /// The corners `p_j` in the pad frame (m), in the order `(a, b), (−a, b), (−a, −b), (a, −b)`.
    pub fn corners(&self) -> [Vector3<f64>; 4] {
        let [a, b] = self.half_size;
        [
            Vector3::new(a, b, 0.0),
            Vector3::new(-a, b, 0.0),
            Vector3::new(-a, -b, 0.0),
            Vector3::new(a, -b, 0.0),
        ]
    }

    /// The pad-frame wrench map `W^pad` (6 × 12): `[Σ c_j; Σ p_j × c_j] = W^pad c` for the
    /// stacked corner forces `c = [c_0; …; c_3]` (pad frame).
    pub fn corner_wrench_map(&self) -> SMatrix<f64, 6, 12> {
        let mut w = SMatrix::<f64, 6, 12>::zeros();
        for (j, p) in self.corners().iter().enumerate() {
            for axis in 0..3 {
                w[(axis, 3 * j + axis)] = 1.0;
            }
            // p × c with p = (x, y, 0): (y c_z, −x c_z, x c_y − y c_x).
            w[(5, 3 * j)] = -p.y;
            w[(5, 3 * j + 1)] = p.x;
            w[(3, 3 * j + 2)] = p.y;
            w[(4, 3 * j + 2)] = -p.x;
        }
        w
    }

    /// The world-frame wrench map `W_i = blockdiag(R, R) W^pad` (6 × 12): `F_i = W_i c`.
    pub fn world_wrench_map(&self) -> SMatrix<f64, 6, 12> {
        let wp = self.corner_wrench_map();
        let mut w = SMatrix::<f64, 6, 12>::zeros();
        w.fixed_view_mut::<3, 12>(0, 0)
            .copy_from(&(self.rotation * wp.fixed_view::<3, 12>(0, 0)));
        w.fixed_view_mut::<3, 12>(3, 0)
            .copy_from(&(self.rotation * wp.fixed_view::<3, 12>(3, 0)));
        w
    }

    /// A world wrench (force first) expressed in the pad frame: `[Rᵀ f; Rᵀ m]`.
    pub fn to_pad_frame(&self, world: &Vector6<f64>) -> Vector6<f64> {
        let rt = self.rotation.transpose();
        let f = rt * world.fixed_rows::<3>(0);
        let m = rt * world.fixed_rows::<3>(3);
        Vector6::new(f.x, f.y, f.z, m.x, m.y, m.z)
    }

    /// Validate this pad; `robot` names it in the error.
    pub fn validate(&self, robot: usize) -> Result<(), SolverError> {
        let invalid = |field, index, value, rule| SolverError::InvalidPad {
            robot,
            field,
            index,
            value,
            rule,
        };
        for (k, &v) in self.rotation.transpose().iter().enumerate() {
            if !v.is_finite() {
                return Err(invalid(PadField::Rotation, Some(k), v, "finite"));
            }
        }
        let err = (self.rotation.transpose() * self.rotation - Matrix3::identity()).amax();
        let det = self.rotation.determinant();
        if !(err <= 1e-9 && (det - 1.0).abs() <= 1e-9) {
            return Err(SolverError::PadRotationInvalid {
                robot,
                orthonormality_error: err,
                determinant: det,
            });
        }
        for (k, &v) in self.half_size.iter().enumerate() {
            if !(v.is_finite() && v >= 0.0) {
                return Err(invalid(
                    PadField::HalfSize,
                    Some(k),
                    v,
                    "finite and >= 0 (m)",
                ));
            }
        }
        if !(self.mu.is_finite() && self.mu > 0.0) {
            return Err(invalid(PadField::Mu, None, self.mu, "finite and > 0"));
        }
        if !(self.margin.is_finite() && self.margin >= 0.0) {
            return Err(invalid(
                PadField::Margin,
                None,
                self.margin,
                "finite and >= 0",
            ));
        }
        if !(self.min_normal_force.is_finite() && self.min_normal_force >= 0.0) {
            return Err(invalid(
                PadField::MinNormalForce,
                None,
                self.min_normal_force,
                "finite and >= 0 (N)",
            ));
        }
        Ok(())
    }
}

/// A validated friction problem: the object's wrench F (Choi–Lee eq. 2), l ≥ 1 robots
/// ([`RobotTerms`], grip point = pad centre) and one [`PadContact`] per robot.
#[derive(Debug, Clone, PartialEq)]
pub struct FrictionProblem {
    load: LoadProblem,
    pads: Vec<PadContact>,
}

impl FrictionProblem {
    /// From the object's state and the gravity vector (F by eq. 2), the robots and their pads.
    pub fn new(
        object: ObjectState,
        gravity: Vector3<f64>,
        robots: Vec<RobotTerms>,
        pads: Vec<PadContact>,
    ) -> Result<Self, SolverError> {
        Self::checked(LoadProblem::new(object, gravity, robots)?, pads)
    }

    /// From a directly given resultant wrench F (world, at the reference point, force first).
    pub fn from_wrench(
        wrench: Vector6<f64>,
        robots: Vec<RobotTerms>,
        pads: Vec<PadContact>,
    ) -> Result<Self, SolverError> {
        Self::checked(LoadProblem::from_wrench(wrench, robots)?, pads)
    }

    fn checked(load: LoadProblem, pads: Vec<PadContact>) -> Result<Self, SolverError> {
        if pads.len() != load.num_robots() {
            return Err(SolverError::PadCount {
                robots: load.num_robots(),
                pads: pads.len(),
            });
        }
        for (i, p) in pads.iter().enumerate() {
            p.validate(i)?;
        }
        Ok(Self { load, pads })
    }

    /// The robots and F as a [`LoadProblem`] (the same validated data).
    pub fn load_problem(&self) -> &LoadProblem {
        &self.load
    }

    /// The resultant wrench F (eq. 2).
    pub fn wrench(&self) -> &Vector6<f64> {
        self.load.wrench()
    }

    /// The robots.
    pub fn robots(&self) -> &[RobotTerms] {
        self.load.robots()
    }

    /// The pads, one per robot.
    pub fn pads(&self) -> &[PadContact] {
        &self.pads
    }

    /// Number of robots (= pads).
    pub fn num_robots(&self) -> usize {
        self.pads.len()
    }

    /// Replace robot `i` (validated); returns the previous terms (swap back to reuse buffers).
    pub fn set_robot(&mut self, i: usize, robot: RobotTerms) -> Result<RobotTerms, SolverError> {
        self.load.set_robot(i, robot)
    }

    /// Replace robot `i`'s pad (validated); returns the previous one.
    pub fn set_pad(&mut self, i: usize, pad: PadContact) -> Result<PadContact, SolverError> {
        let count = self.pads.len();
        let slot = self
            .pads
            .get_mut(i)
            .ok_or(SolverError::RobotIndex { robot: i, count })?;
        pad.validate(i)?;
        Ok(std::mem::replace(slot, pad))
    }

    /// Replace the object state and gravity (F by eq. 2).
    pub fn set_object(
        &mut self,
        object: ObjectState,
        gravity: Vector3<f64>,
    ) -> Result<(), SolverError> {
        self.load.set_object(object, gravity)
    }

    /// Replace F directly.
    pub fn set_wrench(&mut self, wrench: Vector6<f64>) -> Result<(), SolverError> {
        self.load.set_wrench(wrench)
    }
}
