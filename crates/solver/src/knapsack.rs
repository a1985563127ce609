//! The exact solver of the reduced QP (Choi–Lee eq. 18) for any number of robots l, the default
//! back-end of the pipeline [`crate::LoadSolver`].
//!
//! # The algorithm: a continuous quadratic knapsack problem
//! Eq. 18 is `min Σ a_i α_i² + b_i α_i  s.t.  Σ α_i = 1, α_i,min ≤ α_i ≤ α_i,max` with
//! separable convex cost (`a_i ≥ 0`). Its KKT conditions, with multiplier λ of `Σ α_i = 1`, say
//! each α_i minimises `a_i α_i² + (b_i − λ) α_i` on its interval:
//!
//! * `a_i > 0`: `α_i(λ) = clamp((λ − b_i) / (2 a_i), α_i,min, α_i,max)` — continuous,
//!   piecewise linear, with breakpoints `b_i + 2 a_i α_i,min` and `b_i + 2 a_i α_i,max`;
//! * `a_i = 0` (F = 0 or V_iF = 0, see the `reduction` module): the cost is linear, `α_i(λ)` is a
//!   step: `α_i,min` for `λ < b_i`, `α_i,max` for `λ > b_i`, and anything in between at `λ = b_i`
//!   (both breakpoints equal `b_i`).
//!
//! `s(λ) = Σ α_i(λ)` is nondecreasing, so the optimum is at λ* with `1 ∈ s(λ*)`. The 2l
//! breakpoints are sorted (O(l log l)) and λ* is bracketed by binary search over them (O(l log l)
//! evaluations of s); between two consecutive breakpoints the set of "free" robots is fixed and λ*
//! solves a linear equation: `λ* = (r + Σ_free b_i/(2a_i)) / Σ_free 1/(2a_i)`, r = 1 − Σ_fixed α_i.
//! If λ* falls on a breakpoint where step robots (`a_i = 0`, `b_i = λ*`) jump, they share the
//! remainder in proportion to their interval widths (every such split has the same cost). Ties
//! between breakpoints need no special care. A final O(l) pass puts the rounding residual of
//! `Σ α = 1` into a free robot. No iteration, no tolerance other than
//! [`crate::alpha_sum_tolerance`] on the feasibility of the sum.

use crate::backend::{ReducedQpSolver, ReducedStatus};
use crate::error::SolverError;
use crate::reduction::{ReducedProblem, alpha_sum_tolerance};

/// `x` clamped to `[lo, hi]` (`lo ≤ hi`, neither NaN, checked by the caller); never panics.
/// A NaN `x` gives `lo`, as `x.max(lo).min(hi)` would, and `x` equal to a bound is returned
/// as is (so the sign of a zero is kept, where `f64::max`/`min` leave it unspecified). Plain
/// comparisons compile to fewer instructions than `f64::max`/`min` with their NaN handling.
#[inline(always)]
fn clamp(x: f64, lo: f64, hi: f64) -> f64 {
    let y = if x >= lo { x } else { lo };
    if y <= hi { y } else { hi }
}

#[inline(always)]
fn share_at(inv: f64, b: f64, lo: f64, hi: f64, lambda: f64, right: bool) -> f64 {
    if inv > 0.0 {
        clamp((lambda - b) * inv, lo, hi)
    } else if lambda > b || (right && lambda == b) {
        hi
    } else {
        lo
    }
}

#[inline(always)]
fn share_sum(inv: &[f64], b: &[f64], lo: &[f64], hi: &[f64], lambda: f64, right: bool) -> f64 {
    let mut s = 0.0;
    for i in 0..inv.len() {
        s += share_at(inv[i], b[i], lo[i], hi[i], lambda, right);
    }
    s
}

/// Reusable scratch space of [`solve_quadratic_knapsack`]: the 2l breakpoints and the l
/// reciprocals `1/(2a_i)`. Grows on demand, never shrinks, so repeated solves do not allocate.
#[derive(Debug, Clone, Default)]
pub struct KnapsackWorkspace {
    breakpoints: Vec<f64>,
    inv: Vec<f64>,
}

/// Solve the continuous quadratic knapsack problem (Choi–Lee eq. 18)
/// `min Σ a_i α_i² + b_i α_i  s.t.  Σ α_i = 1, lo_i ≤ α_i ≤ hi_i` exactly (module docs).
///
/// Requires `a_i ≥ 0` and finite bounds (the reduction gives `[0, 1]`-clipped bounds, eq. 17).
/// Writes the minimiser into `alpha` and returns the multiplier λ of `Σ α = 1` (KKT:
/// `2 a_i α_i + b_i − λ` is 0 if `lo_i < α_i < hi_i`, ≥ 0 at `lo_i`, ≤ 0 at `hi_i`), or `None` if
/// the problem is infeasible (`lo_i > hi_i`, `Σ lo > 1 + tol` or `Σ hi < 1 − tol`,
/// tol = [`alpha_sum_tolerance`]).
///
/// Also returns `None`, leaving `alpha` untouched, if the slices do not all have the same length
/// l (`a`, `b`, `lo`, `hi`, `alpha`) or l = 0: there is no well-posed problem to solve, and this
/// low-level entry point does not panic on it. Callers that must tell that apart from
/// infeasibility check the lengths themselves ([`crate::LoadSolver`] always passes matching lengths).
pub fn solve_quadratic_knapsack(
    a: &[f64],
    b: &[f64],
    lo: &[f64],
    hi: &[f64],
    workspace: &mut KnapsackWorkspace,
    alpha: &mut [f64],
) -> Option<f64> {
    let l = a.len();
    if b.len() != l || lo.len() != l || hi.len() != l || alpha.len() != l {
        return None;
    }
    let (mut slo, mut shi) = (0.0, 0.0);
    for i in 0..l {
        if lo[i] > hi[i] || lo[i].is_nan() || hi[i].is_nan() {
            return None;
        }
        slo += lo[i];
        shi += hi[i];
    }
    let tol = alpha_sum_tolerance(l);
    if l == 0 || slo > 1.0 + tol || shi < 1.0 - tol {
        return None;
    }
    if slo >= 1.0 {
        // Every robot at its lower bound; λ at or below every lower breakpoint.
        alpha.copy_from_slice(lo);
        let lambda = (0..l)
            .map(|i| b[i] + 2.0 * a[i] * lo[i])
            .fold(f64::INFINITY, f64::min);
        return Some(lambda);
    }
    if shi <= 1.0 {
        alpha.copy_from_slice(hi);
        let lambda = (0..l)
            .map(|i| b[i] + 2.0 * a[i] * hi[i])
            .fold(f64::NEG_INFINITY, f64::max);
        return Some(lambda);
    }
    if l == 2 {
        // Two robots (the common case): the same algorithm on stack arrays, inlined with l = 2
        // known at compile time (loops unrolled, no workspace, a 4-element sorting network).
        let (mut breakpoints, mut inv) = ([0.0; 4], [0.0; 2]);
        return Some(solve_on_breakpoints(
            &a[..2],
            &b[..2],
            &lo[..2],
            &hi[..2],
            &mut inv,
            &mut breakpoints,
            &mut alpha[..2],
        ));
    }
    let KnapsackWorkspace { breakpoints, inv } = workspace;
    breakpoints.resize(2 * l, 0.0);
    inv.resize(l, 0.0);
    Some(solve_on_breakpoints(
        a,
        b,
        lo,
        hi,
        &mut inv[..l],
        &mut breakpoints[..2 * l],
        alpha,
    ))
}

/// Sort 4 numbers by [`f64::total_cmp`] with a 5-comparator network (the sorted sequence under a
/// total order is unique, so this equals `sort_unstable_by(f64::total_cmp)`).
#[inline(always)]
fn sort4(v: &mut [f64; 4]) {
    for (i, j) in [(0, 1), (2, 3), (0, 2), (1, 3), (1, 2)] {
        if v[j].total_cmp(&v[i]).is_lt() {
            v.swap(i, j);
        }
    }
}

/// The breakpoint search of [`solve_quadratic_knapsack`] (module docs) once the trivial cases
/// are out: requires equal lengths l ≥ 1 (`inv`: l, `breakpoints`: 2l scratch), `lo ≤ hi`,
/// `Σ lo < 1 < Σ hi`. Writes α and returns λ.
#[inline(always)]
fn solve_on_breakpoints(
    a: &[f64],
    b: &[f64],
    lo: &[f64],
    hi: &[f64],
    inv: &mut [f64],
    breakpoints: &mut [f64],
    alpha: &mut [f64],
) -> f64 {
    let l = a.len();
    for i in 0..l {
        // 1/(2a_i), or 0 marking a linear robot (a_i = 0, or so small that 1/(2a_i) overflows),
        // whose two breakpoints are exactly b_i.
        let w = 0.5 / a[i];
        if a[i] > 0.0 && w.is_finite() {
            inv[i] = w;
            breakpoints[2 * i] = b[i] + 2.0 * a[i] * lo[i];
            breakpoints[2 * i + 1] = b[i] + 2.0 * a[i] * hi[i];
        } else {
            inv[i] = 0.0;
            breakpoints[2 * i] = b[i];
            breakpoints[2 * i + 1] = b[i];
        }
    }
    let inv = &inv[..];
    match <&mut [f64; 4]>::try_from(&mut *breakpoints) {
        Ok(four) => sort4(four),
        Err(_) => breakpoints.sort_unstable_by(f64::total_cmp),
    }
    let breakpoints = &breakpoints[..];
    let m = breakpoints.len();
    // Smallest k with s⁺(λ_k) ≥ 1.
    // (Hand-written binary search, so that `share_sum` inlines.)
    let (mut k, mut end) = (0, m);
    while k < end {
        let mid = k + (end - k) / 2;
        if share_sum(inv, b, lo, hi, breakpoints[mid], true) < 1.0 {
            k = mid + 1;
        } else {
            end = mid;
        }
    }
    let lambda;
    if k == m {
        // Only reachable through rounding (s⁺(max breakpoint) = Σ hi > 1 in exact arithmetic).
        lambda = breakpoints[m - 1];
        for i in 0..l {
            alpha[i] = share_at(inv[i], b[i], lo[i], hi[i], lambda, true);
        }
    } else {
        let lk = breakpoints[k];
        let left = share_sum(inv, b, lo, hi, lk, false);
        if left <= 1.0 || k == 0 {
            // λ* = λ_k; step robots at λ_k share the remainder.
            lambda = lk;
            let (mut rest, mut step_lo, mut step_width) = (1.0, 0.0, 0.0);
            for i in 0..l {
                if inv[i] > 0.0 || b[i] != lk {
                    alpha[i] = share_at(inv[i], b[i], lo[i], hi[i], lk, false);
                    rest -= alpha[i];
                } else {
                    step_lo += lo[i];
                    step_width += hi[i] - lo[i];
                }
            }
            let t = if step_width > 0.0 {
                clamp((rest - step_lo) / step_width, 0.0, 1.0)
            } else {
                0.0
            };
            for i in 0..l {
                if inv[i] == 0.0 && b[i] == lk {
                    alpha[i] = lo[i] + (hi[i] - lo[i]) * t;
                }
            }
        } else {
            // λ* strictly inside (λ_{k−1}, λ_k): fixed free set.
            let (l0, l1) = (breakpoints[k - 1], lk);
            let mid = 0.5 * (l0 + l1);
            let (mut rest, mut wsum, mut wb) = (1.0, 0.0, 0.0);
            for i in 0..l {
                let free = inv[i] > 0.0 && {
                    let x = (mid - b[i]) * inv[i];
                    lo[i] < x && x < hi[i]
                };
                if free {
                    wsum += inv[i];
                    wb += inv[i] * b[i];
                    alpha[i] = f64::NAN; // marker, set below
                } else {
                    alpha[i] = share_at(inv[i], b[i], lo[i], hi[i], mid, false);
                    rest -= alpha[i];
                }
            }
            if wsum > 0.0 {
                lambda = clamp((rest + wb) / wsum, l0, l1);
                for i in 0..l {
                    if alpha[i].is_nan() {
                        alpha[i] = clamp((lambda - b[i]) * inv[i], lo[i], hi[i]);
                    }
                }
            } else {
                // Rounding only: no free robot although s crosses 1 inside the interval.
                lambda = lk;
                for i in 0..l {
                    alpha[i] = share_at(inv[i], b[i], lo[i], hi[i], lk, false);
                }
            }
        }
    }
    // Put the rounding residual of Σα = 1 into robots with room, free robots first.
    let mut resid = 1.0 - alpha.iter().sum::<f64>();
    for pass in 0..2 {
        for i in 0..l {
            if resid == 0.0 {
                break;
            }
            let free = alpha[i] > lo[i] && alpha[i] < hi[i];
            if pass == 1 || free {
                let new = clamp(alpha[i] + resid, lo[i], hi[i]);
                resid -= new - alpha[i];
                alpha[i] = new;
            }
        }
    }
    lambda
}

/// The exact back-end (module docs): implements [`ReducedQpSolver`] with a reusable breakpoint
/// buffer, so repeated solves do not allocate.
#[derive(Debug, Clone, Default)]
pub struct KnapsackSolver {
    workspace: KnapsackWorkspace,
}

impl KnapsackSolver {
    /// A solver with an empty (growable) workspace.
    pub fn new() -> Self {
        Self::default()
    }
}

impl ReducedQpSolver for KnapsackSolver {
    fn name(&self) -> &'static str {
        "exact"
    }

    fn solve_reduced(
        &mut self,
        r: &ReducedProblem,
        alpha: &mut [f64],
    ) -> Result<ReducedStatus, SolverError> {
        // Two robots: Choi–Lee's closed form (eq. 19–23), the same optimum without the
        // breakpoint search (the tests hold the two to each other on random instances).
        if let ([a0, a1], [b0, b1], [l0, l1], [h0, h1]) = (
            r.a.as_slice(),
            r.b.as_slice(),
            r.alpha_min.as_slice(),
            r.alpha_max.as_slice(),
        ) && alpha.len() == 2
        {
            return Ok(
                match crate::two_robot::two_robot_closed_form(
                    [*a0, *a1],
                    [*b0, *b1],
                    [*l0, *l1],
                    [*h0, *h1],
                ) {
                    Some(s) => {
                        alpha.copy_from_slice(&s.alpha);
                        ReducedStatus::Optimal {
                            multiplier: Some(s.multiplier),
                        }
                    }
                    None => ReducedStatus::Infeasible,
                },
            );
        }
        Ok(
            match solve_quadratic_knapsack(
                &r.a,
                &r.b,
                &r.alpha_min,
                &r.alpha_max,
                &mut self.workspace,
                alpha,
            ) {
                Some(lambda) => ReducedStatus::Optimal {
                    multiplier: Some(lambda),
                },
                None => ReducedStatus::Infeasible,
            },
        )
    }
}
