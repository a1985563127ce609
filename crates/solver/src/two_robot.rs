//! The two-robot closed form of the reduced QP (Choi–Lee section 5, eq. 19–23).
//!
//! With l = 2 and `α_2 = 1 − α_1`, eq. 18 becomes (eq. 19, with its second bound corrected):
//!
//! `min a_1 α_1² + a_2 α_2² + b_1 α_1 + b_2 α_2 + c_1 + c_2`
//! s.t. `α_1 + α_2 = 1`, `α_1,min ≤ α_1 ≤ α_1,max`, `α_2,min ≤ α_2 ≤ α_2,max`.
//!
//! (The paper's eq. 19 bounds α_2 by `α_1,max`; the bound of robot 2 is `α_2,max`.)
//! Substituting gives eq. 20, `Φ(α_1) = (a_1 + a_2) α_1² + (b_1 − 2a_2 − b_2) α_1 +
//! (a_2 + b_2 + c_1 + c_2)`. The missing eq. 21 is `α_2,min ≤ 1 − α_1 ≤ α_2,max`, i.e.
//! `1 − α_2,max ≤ α_1 ≤ 1 − α_2,min`, so (eq. 22)
//! `α̂_1,min = max{α_1,min, 1 − α_2,max}`, `α̂_1,max = min{α_1,max, 1 − α_2,min}`.
//! The unconstrained minimiser of eq. 20 is `ᾱ = −(b_1 − 2a_2 − b_2) / (2(a_1 + a_2))` and the
//! optimum is ᾱ clamped to `[α̂_1,min, α̂_1,max]` (eq. 23, cases i–iii of Fig. 2). The paper
//! assumes `a_1 + a_2 > 0`; if `a_1 = a_2 = 0` eq. 20 is linear with slope `b_1 − b_2` and the
//! minimiser is the left end (slope > 0), the right end (slope < 0), or, for a constant cost,
//! the midpoint of the range (case [`TwoRobotCase::Linear`]).

use crate::backend::{ReducedQpSolver, ReducedStatus};
use crate::error::SolverError;
use crate::reduction::{ReducedProblem, alpha_sum_tolerance};

/// Which case of eq. 23 / Fig. 2 the optimum is in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TwoRobotCase {
    /// (a) `α̂_1,min ≤ ᾱ ≤ α̂_1,max`: α_1* = ᾱ.
    Interior,
    /// (b) `ᾱ > α̂_1,max`: α_1* = α̂_1,max.
    Upper,
    /// (c) `ᾱ < α̂_1,min`: α_1* = α̂_1,min.
    Lower,
    /// `a_1 + a_2 = 0`: eq. 20 is linear (see module docs).
    Linear,
}

/// The closed-form optimum of eq. 19–23.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TwoRobotSolution {
    /// `[α_1*, α_2* = 1 − α_1*]`.
    pub alpha: [f64; 2],
    /// ᾱ, the unconstrained minimiser of eq. 20 (±∞ or NaN in the linear case).
    pub unconstrained: f64,
    /// `[α̂_1,min, α̂_1,max]` (eq. 22).
    pub range: [f64; 2],
    /// Which case of eq. 23.
    pub case: TwoRobotCase,
    /// A Lagrange multiplier λ of `α_1 + α_2 = 1` satisfying the KKT conditions of eq. 18.
    pub multiplier: f64,
}

/// Solve eq. 19–23 in closed form. `a`, `b`, `lo` = α_min, `hi` = α_max per robot (eq. 12, 17).
/// Returns `None` if infeasible: an empty interval for a robot, or `α̂_1,min > α̂_1,max` beyond
/// [`alpha_sum_tolerance`]`(2)` (the same test as `Σ α_min ≤ 1 ≤ Σ α_max` in the general solver).
pub fn two_robot_closed_form(
    a: [f64; 2],
    b: [f64; 2],
    lo: [f64; 2],
    hi: [f64; 2],
) -> Option<TwoRobotSolution> {
    if lo[0] > hi[0] || lo[1] > hi[1] || lo.iter().chain(&hi).any(|v| v.is_nan()) {
        return None;
    }
    // eq. 22
    let rmin = lo[0].max(1.0 - hi[1]);
    let rmax = hi[0].min(1.0 - lo[1]);
    if rmin > rmax + alpha_sum_tolerance(2) {
        return None;
    }
    let rmax = rmax.max(rmin);
    let quad = a[0] + a[1];
    let lin = b[0] - 2.0 * a[1] - b[1]; // eq. 20
    let (x, unconstrained, case) = if quad > 0.0 {
        let bar = -lin / (2.0 * quad); // eq. 23
        if bar > rmax {
            (rmax, bar, TwoRobotCase::Upper)
        } else if bar < rmin {
            (rmin, bar, TwoRobotCase::Lower)
        } else {
            (bar, bar, TwoRobotCase::Interior)
        }
    } else {
        let slope = b[0] - b[1];
        let bar = if slope > 0.0 {
            f64::NEG_INFINITY
        } else if slope < 0.0 {
            f64::INFINITY
        } else {
            f64::NAN
        };
        let x = if slope > 0.0 {
            rmin
        } else if slope < 0.0 {
            rmax
        } else {
            0.5 * (rmin + rmax)
        };
        (x, bar, TwoRobotCase::Linear)
    };
    // `1 − x` for x at `1 − α_2,max` can round one ulp past α_2's interval: clamped into it, as
    // the knapsack clamps every share (Σα stays 1 to an ulp).
    let alpha = [x, (1.0 - x).clamp(lo[1], hi[1])];
    // λ: the marginal cost of a robot not held at a bound (either works if both are free). The
    // robot farther inside its interval is the one: a share one rounding off its bound
    // (`1 − x` next to `α_2,max`) is held there, and its gradient is not λ.
    let slack = |i: usize| (alpha[i] - lo[i]).min(hi[i] - alpha[i]);
    let free2 = slack(1) > slack(0);
    let multiplier = if free2 {
        2.0 * a[1] * alpha[1] + b[1]
    } else {
        2.0 * a[0] * alpha[0] + b[0]
    };
    Some(TwoRobotSolution {
        alpha,
        unconstrained,
        range: [rmin, rmax],
        case,
        multiplier,
    })
}

/// [`two_robot_closed_form`] as a [`ReducedQpSolver`] back-end (l = 2 only).
#[derive(Debug, Clone, Copy, Default)]
pub struct TwoRobotClosedForm;

impl ReducedQpSolver for TwoRobotClosedForm {
    fn name(&self) -> &'static str {
        "two-robot-closed-form"
    }

    fn solve_reduced(
        &mut self,
        r: &ReducedProblem,
        alpha: &mut [f64],
    ) -> Result<ReducedStatus, SolverError> {
        if r.len() != 2 {
            return Err(SolverError::UnsupportedRobotCount {
                backend: self.name(),
                robots: r.len(),
            });
        }
        let s = two_robot_closed_form(
            [r.a[0], r.a[1]],
            [r.b[0], r.b[1]],
            [r.alpha_min[0], r.alpha_min[1]],
            [r.alpha_max[0], r.alpha_max[1]],
        );
        Ok(match s {
            Some(s) => {
                alpha.copy_from_slice(&s.alpha);
                ReducedStatus::Optimal {
                    multiplier: Some(s.multiplier),
                }
            }
            None => ReducedStatus::Infeasible,
        })
    }
}
