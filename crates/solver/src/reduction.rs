//! The Choi–Lee reduction (section 3): from the full problem (eq. 9) to the l-dimensional QP
//! in the load shares α (eq. 18).
//!
//! With zero internal force every robot applies a share of the resultant at the reference point,
//! `h_i = α_i F` (eq. 10), so its torques are affine in one scalar:
//! `τ_i = α_i V_i F + u_i` with `V_i = J_iᵀ R_i⁻¹` (eq. 5), and the cost (eq. 8) becomes
//! `Φ = Σ a_i α_i² + b_i α_i + c_i` (eq. 12) with
//! `a_i = (V_iF)ᵀ Q_i (V_iF)`, `b_i = 2 u_iᵀ Q_i V_iF`, `c_i = u_iᵀ Q_i u_i`.
//! The torque bounds (eq. 7, 13) turn into an interval per joint (eq. 14), intersected per robot
//! (eq. 15) and with `0 ≤ α_i ≤ 1` (eq. 11) into `[α_i,min, α_i,max]` (eq. 17).
//!
//! Frames: `F`, `h_i` are world-frame wrenches at the reference point, force first; `F_i` are
//! world-frame wrenches at robot i's grip point (see the `problem` module for all conventions).
//!
//! # Typos and gaps in the paper, and what is implemented instead
//! * Eq. 3: `R_i = [I 0; S_i I]` with `S_i = [r_i]×` (the `transfer` module), so `m + r × f` is
//!   the moment about the reference point. Its inverse is closed form, `R_i⁻¹ = [I 0; −S_i I]`;
//!   it is never inverted numerically. `V_i F` is computed as `J_iᵀ (R_i⁻¹ F)` without forming
//!   `V_i`.
//! * Eq. 12: "a_i is strictly positive" is false when `V_i F = 0` (F = 0, or F in the kernel of
//!   `V_i`); then `a_i = b_i = 0` and robot i's cost does not depend on α_i. The exact solver
//!   (the `knapsack` module) handles `a_i = 0`.
//! * Eq. 14 is typeset garbled; the intended bounds are, for `w = (V_iF)_j`,
//!   `UB_j = ((τ_max)_j − u_j)/w, LB_j = ((τ_min)_j − u_j)/w` if `w > 0` and the two bounds swapped
//!   if `w < 0`.
//! * Eq. 16: `(V_iF)_j = 0` is decided with a tolerance: joint j of robot i is *degenerate* when
//!   `|(V_iF)_j| ≤ tol · Σ_k |(J_i)_{kj}| |(R_i⁻¹F)_k|` (default `tol` =
//!   [`ReductionOptions::DEFAULT_DEGENERACY_TOL`] = 1e-12): `(V_iF)_j` is then indistinguishable
//!   from rounding noise of a dot product whose terms cancel to 12 digits. A degenerate entry is set
//!   to exactly 0 in the stored `V_iF` (so a_i, b_i and τ_i use the same decision), and eq. 16,
//!   `(τ_min)_j ≤ u_j ≤ (τ_max)_j`, is checked exactly instead.
//! * After eq. 17 the paper says "if α_min ≥ α_max … no solution": equality is feasible (a single
//!   point); the infeasibility test is the strict `α_i,min > α_i,max`.
//! * Eq. 11 (`0 ≤ α_i ≤ 1`) is part of the zero-internal-force strategy, not of feasibility of
//!   eq. 9; the full formulation (the `full_qp` module) does not impose it.

use crate::error::SolverError;
use crate::infeasibility::{AlphaBoundSource, Infeasibility, ShareLimit, TorqueBound};
use crate::problem::LoadProblem;
use crate::transfer::reference_to_grip;
use nalgebra::{DVector, Vector6};

/// Tolerance on Σα (eq. 18) for l robots: `4 · l · ε`. Σα_min is declared above 1 (infeasible)
/// only beyond it, and likewise Σα_max below 1; within it the bound vector itself is the answer.
#[inline]
pub fn alpha_sum_tolerance(l: usize) -> f64 {
    4.0 * (l.max(1) as f64) * f64::EPSILON
}

/// Options of the reduction.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReductionOptions {
    /// Relative tolerance deciding `(V_iF)_j = 0` (eq. 16); see the module docs.
    pub degeneracy_tol: f64,
}

impl ReductionOptions {
    /// Default relative tolerance for eq. 16: 1e-12.
    pub const DEFAULT_DEGENERACY_TOL: f64 = 1e-12;
}

impl Default for ReductionOptions {
    fn default() -> Self {
        Self {
            degeneracy_tol: Self::DEFAULT_DEGENERACY_TOL,
        }
    }
}

/// The reduced problem (Choi–Lee eq. 12–18) for one instant, with the per-robot data needed to
/// recover torques and wrenches. Structure of arrays, indexed by robot; reused across solves
/// (buffers are reallocated only when the number of robots or joints changes).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ReducedProblem {
    /// F (eq. 2), world frame at the reference point.
    pub wrench: Vector6<f64>,
    /// a_i (eq. 12), ≥ 0.
    pub a: Vec<f64>,
    /// b_i (eq. 12).
    pub b: Vec<f64>,
    /// c_i (eq. 12), ≥ 0.
    pub c: Vec<f64>,
    /// α_i,min (eq. 17).
    pub alpha_min: Vec<f64>,
    /// α_i,max (eq. 17).
    pub alpha_max: Vec<f64>,
    /// What defines α_i,min.
    pub lower_source: Vec<AlphaBoundSource>,
    /// What defines α_i,max.
    pub upper_source: Vec<AlphaBoundSource>,
    /// `V_i F` (eq. 5, 13), n_i entries, degenerate entries set to exactly 0 (eq. 16).
    pub vf: Vec<DVector<f64>>,
    /// `R_i⁻¹ F` (eq. 4): the grip wrench of robot i per unit share, `F_i = α_i R_i⁻¹ F`.
    pub grip_unit: Vec<Vector6<f64>>,
    /// Number of degenerate joints (eq. 16) per robot.
    pub degenerate: Vec<usize>,
    /// The first reason found that eq. 18 is infeasible, if any.
    pub infeasibility: Option<Infeasibility>,
}

impl ReducedProblem {
    /// Reduce `problem` (allocating a new buffer set).
    pub fn new(problem: &LoadProblem, options: &ReductionOptions) -> Result<Self, SolverError> {
        let mut r = Self::default();
        r.reduce(problem, options)?;
        Ok(r)
    }

    /// Number of robots l.
    pub fn len(&self) -> usize {
        self.a.len()
    }

    /// True if there is no robot (never, for a reduced [`LoadProblem`]).
    pub fn is_empty(&self) -> bool {
        self.a.is_empty()
    }

    /// The reduced cost `Φ(α) = Σ a_i α_i² + b_i α_i + c_i` (eq. 12).
    pub fn cost(&self, alpha: &[f64]) -> f64 {
        alpha
            .iter()
            .zip(self.a.iter().zip(self.b.iter().zip(&self.c)))
            .map(|(&x, (&a, (&b, &c)))| (a * x + b) * x + c)
            .sum()
    }

    fn resize_for(&mut self, problem: &LoadProblem) {
        let l = problem.num_robots();
        // (The fields are public, so every length is checked, not just one.)
        let same_shape = [
            self.a.len(),
            self.b.len(),
            self.c.len(),
            self.alpha_min.len(),
            self.alpha_max.len(),
            self.lower_source.len(),
            self.upper_source.len(),
            self.grip_unit.len(),
            self.degenerate.len(),
            self.vf.len(),
        ]
        .iter()
        .all(|&n| n == l)
            && self
                .vf
                .iter()
                .zip(problem.robots())
                .all(|(v, r)| v.len() == r.dof());
        if same_shape {
            return;
        }
        self.a.resize(l, 0.0);
        self.b.resize(l, 0.0);
        self.c.resize(l, 0.0);
        self.alpha_min.resize(l, 0.0);
        self.alpha_max.resize(l, 1.0);
        self.lower_source.resize(l, AlphaBoundSource::Share);
        self.upper_source.resize(l, AlphaBoundSource::Share);
        self.grip_unit.resize(l, Vector6::zeros());
        self.degenerate.resize(l, 0);
        self.vf.truncate(l);
        for (i, robot) in problem.robots().iter().enumerate() {
            let n = robot.dof();
            if i < self.vf.len() {
                if self.vf[i].len() != n {
                    self.vf[i] = DVector::zeros(n);
                }
            } else {
                self.vf.push(DVector::zeros(n));
            }
        }
    }

    /// Compute the reduced problem of `problem` in place (Choi–Lee eq. 3–17). Allocates only if
    /// the number of robots or of their joints changed since the last call. Infeasibility is
    /// stored in [`Self::infeasibility`]; the bounds are still filled in (a robot violating
    /// eq. 16 gets the empty interval `[1, 0]`, with both ends attributed to the violating joint),
    /// so other back-ends can be run on the same data.
    pub fn reduce(
        &mut self,
        problem: &LoadProblem,
        options: &ReductionOptions,
    ) -> Result<(), SolverError> {
        self.reduce_reusing(problem, options, &mut Vec::new())
    }

    /// [`Self::reduce`], taking the per-robot list of a sum reason
    /// ([`Infeasibility::SumMaxBelowOne`], `SumMinAboveOne`) from `spare` and giving the previous
    /// reason's list back to it, so that repeated reductions do not allocate.
    pub(crate) fn reduce_reusing(
        &mut self,
        problem: &LoadProblem,
        options: &ReductionOptions,
        spare: &mut Vec<ShareLimit>,
    ) -> Result<(), SolverError> {
        self.resize_for(problem);
        let f = *problem.wrench();
        self.wrench = f;
        // (Checked first: taking a `None` out would still run the drop glue of the old value.)
        if self.infeasibility.is_some()
            && let Some(
                Infeasibility::SumMaxBelowOne { mut limits, .. }
                | Infeasibility::SumMinAboveOne { mut limits, .. },
            ) = self.infeasibility.take()
        {
            limits.clear();
            *spare = limits;
        }
        let tol = options.degeneracy_tol;
        for (i, robot) in problem.robots().iter().enumerate() {
            // g = R_i⁻¹ F (eq. 4), closed form.
            let g = reference_to_grip(&robot.offset, &f);
            self.grip_unit[i] = g;
            let g6: [f64; 6] = g.into();
            let jmax_g1 = problem.jacobian_max(i) * g6.iter().map(|v| v.abs()).sum::<f64>();
            let (jac, bias) = (robot.jacobian.as_slice(), robot.bias.as_slice());
            let (tau_min, tau_max) = (robot.tau_min.as_slice(), robot.tau_max.as_slice());
            let weights = robot.weights.as_slice();
            let vf = self.vf[i].as_mut_slice();
            let (mut a, mut b, mut c) = (0.0, 0.0, 0.0);
            let (mut lo, mut hi) = (0.0_f64, 1.0_f64);
            // What sets each end, as (joint, bound) or `None` for the share limit; the bound's
            // value is looked up once after the loop (fewer live registers in it).
            let (mut lo_src, mut hi_src): (Option<(usize, TorqueBound)>, _) = (None, None);
            let mut degenerate = 0;
            let mut bias_violation = None;
            // J_i is column-major 6 × n_i: column j is jac[6j..6j+6]. (Zipped, so the per-joint
            // data are read without bounds checks; all have length n_i by validation.)
            let joints = jac
                .chunks_exact(6)
                .zip(vf.iter_mut())
                .zip(bias.iter().zip(weights))
                .zip(tau_min.iter().zip(tau_max))
                .enumerate();
            for (j, (((col, vf_j), (&u, &q)), (&tmin, &tmax))) in joints {
                let col: &[f64; 6] = col.try_into().expect("chunks of 6");
                // (V_i F)_j = (J_iᵀ R_i⁻¹ F)_j (eq. 5), and the magnitude of its terms.
                let mut w = 0.0;
                for k in 0..6 {
                    w += col[k] * g6[k];
                }
                // The exact scale Σ_k |J_kj| |g_k| is needed only if |w| is below tol times its
                // upper bound max|J_i| · ‖g‖₁ (same decision, fewer operations).
                let degenerate_joint = w.abs() <= tol * jmax_g1 && {
                    let mut scale = 0.0;
                    for k in 0..6 {
                        scale += (col[k] * g6[k]).abs();
                    }
                    w.abs() <= tol * scale
                };
                if degenerate_joint {
                    // eq. 16
                    w = 0.0;
                    degenerate += 1;
                    if bias_violation.is_none() {
                        if u < tmin {
                            bias_violation = Some((j, TorqueBound::Min));
                        } else if u > tmax {
                            bias_violation = Some((j, TorqueBound::Max));
                        }
                    }
                } else {
                    // eq. 14: α·w ≤ τ_max − u and α·w ≥ τ_min − u, i.e. for w > 0
                    // α ≤ (τ_max − u)/w and α ≥ (τ_min − u)/w, the roles swapped for w < 0.
                    // eq. 15 and 17: a quotient is formed only if the product test says it
                    // tightens the current interval (infinite or slack bounds cost no division).
                    let (up, down) = (tmax - u, tmin - u);
                    if w > 0.0 {
                        // α ≤ up/w and α ≥ down/w; up/w < hi ⇔ up < hi·w, down/w > lo ⇔ down > lo·w.
                        if up < hi * w {
                            let ub = up / w;
                            if ub < hi {
                                hi = ub;
                                hi_src = Some((j, TorqueBound::Max));
                            }
                        }
                        if down > lo * w {
                            let lb = down / w;
                            if lb > lo {
                                lo = lb;
                                lo_src = Some((j, TorqueBound::Min));
                            }
                        }
                    } else if w < 0.0 {
                        // Dividing by w < 0 swaps the roles: α ≤ down/w and α ≥ up/w;
                        // down/w < hi ⇔ down > hi·w, up/w > lo ⇔ up < lo·w.
                        if down > hi * w {
                            let ub = down / w;
                            if ub < hi {
                                hi = ub;
                                hi_src = Some((j, TorqueBound::Min));
                            }
                        }
                        if up < lo * w {
                            let lb = up / w;
                            if lb > lo {
                                lo = lb;
                                lo_src = Some((j, TorqueBound::Max));
                            }
                        }
                    }
                }
                *vf_j = w;
                // eq. 12
                let qw = q * w;
                a += qw * w;
                b += qw * u; // doubled below
                c += q * u * u;
            }
            b *= 2.0;
            let total = a + b + c;
            if !total.is_finite() {
                // Cold path: name the first non-finite quantity (or their overflowing sum).
                let (quantity, value) = if !a.is_finite() {
                    ("a_i (eq. 12)", a)
                } else if !b.is_finite() {
                    ("b_i (eq. 12)", b)
                } else if !c.is_finite() {
                    ("c_i (eq. 12)", c)
                } else {
                    ("a_i + b_i + c_i (eq. 12)", total)
                };
                return Err(SolverError::NonFiniteResult {
                    robot: Some(i),
                    quantity,
                    value,
                });
            }
            if let Some((joint, violated)) = bias_violation {
                let src = Some((joint, violated));
                (lo, hi, lo_src, hi_src) = (1.0, 0.0, src, src);
                if self.infeasibility.is_none() {
                    self.infeasibility = Some(Infeasibility::BiasOutsideBounds {
                        robot: i,
                        joint,
                        bias: robot.bias[joint],
                        tau_min: robot.tau_min[joint],
                        tau_max: robot.tau_max[joint],
                        violated,
                    });
                }
            }
            let source = |s: Option<(usize, TorqueBound)>| match s {
                None => AlphaBoundSource::Share,
                Some((joint, bound)) => AlphaBoundSource::Joint {
                    joint,
                    bound,
                    limit: match bound {
                        TorqueBound::Min => tau_min[joint],
                        TorqueBound::Max => tau_max[joint],
                    },
                },
            };
            let (lo_src, hi_src) = (source(lo_src), source(hi_src));
            if bias_violation.is_none() && lo > hi && self.infeasibility.is_none() {
                self.infeasibility = Some(Infeasibility::EmptyInterval {
                    robot: i,
                    alpha_min: lo,
                    alpha_max: hi,
                    margin: lo - hi,
                    lower: lo_src,
                    upper: hi_src,
                });
            }
            self.a[i] = a;
            self.b[i] = b;
            self.c[i] = c;
            self.alpha_min[i] = lo;
            self.alpha_max[i] = hi;
            self.lower_source[i] = lo_src;
            self.upper_source[i] = hi_src;
            self.degenerate[i] = degenerate;
        }
        if self.infeasibility.is_none() {
            let tol = alpha_sum_tolerance(self.len());
            let smax: f64 = self.alpha_max.iter().sum();
            let smin: f64 = self.alpha_min.iter().sum();
            // The per-robot ends go into the reused buffer (no allocation once it has grown).
            let ends = |alpha: &[f64], source: &[AlphaBoundSource], mut limits: Vec<ShareLimit>| {
                let each = alpha.iter().zip(source);
                limits.extend(each.map(|(&alpha, &source)| ShareLimit { alpha, source }));
                limits
            };
            if smax < 1.0 - tol {
                let limits = std::mem::take(spare);
                self.infeasibility = Some(Infeasibility::SumMaxBelowOne {
                    sum: smax,
                    margin: 1.0 - smax,
                    limits: ends(&self.alpha_max, &self.upper_source, limits),
                });
            } else if smin > 1.0 + tol {
                let limits = std::mem::take(spare);
                self.infeasibility = Some(Infeasibility::SumMinAboveOne {
                    sum: smin,
                    margin: smin - 1.0,
                    limits: ends(&self.alpha_min, &self.lower_source, limits),
                });
            }
        }
        Ok(())
    }
}
