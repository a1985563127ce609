//! The split of a distribution's reference-point wrenches along the resultant
//! ([`split_along_resultant`]): the shares along F and the internal remainder.
//!
//! # Internal wrench of a distribution (Choi–Lee eq. 10–11)
//! For reference-point wrenches `h_i` with `Σ h_i = F`, [`split_along_resultant`] writes
//! `β_i = h_iᵀF / FᵀF` (Euclidean projection on F in wrench coordinates, N and N·m mixed as-is),
//! so `Σ β_i = 1`, and the internal wrench `e_i = h_i − max(β_i, 0) F`: the part of `h_i` that is
//! not a non-negative multiple of F, i.e. its distance from the cone {βF : β ≥ 0}.
//!
//! Why the clamp: Choi–Lee define zero internal force as `h_i = α_i F` with `0 ≤ α_i ≤ 1`
//! (eq. 10–11), "needed to comply with the control strategy that the internal force be zero": a
//! robot with `β_i < 0` pushes against the load, and what it applies is cancelled by the others
//! (the internal force of their definition, after Kerr and Roth), so all of its `h_i` is
//! internal. (`α_i ≤ 1` then needs no clamp of its own: with `Σ β_i = 1` and every `β_i ≥ 0`, no
//! β exceeds 1.) The unclamped residual `h_i − β_i F` would call `h_1 = 2F, h_2 = −F` free of
//! internal force; this measure gives `‖e_2‖ = ‖F‖`. It is zero exactly for the α-splits of
//! eq. 10–11, so for every Choi–Lee solution; for the full optimum (eq. 9) it is the internal
//! wrench the zero-internal-force restriction forbids.
//!
//! For `F = 0` the shares along F are undefined: [`ResultantSplit::shares`] holds 0 (so
//! `e_i = h_i`, all of it internal) and [`crate::LoadDistribution::alpha`] of
//! `clarabel-full`/`pseudo-inverse` is left empty. (Other definitions — the Euclidean or
//! stiffness-weighted projectors onto ker G of the grasp matrix — are in the `internal` module; apply
//! them to the grip wrenches.)

use nalgebra::Vector6;

/// The shares along F and the internal wrenches of a distribution (module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct ResultantSplit {
    /// β_i = h_iᵀF / FᵀF. If F = 0 (every component exactly 0) the shares along F are
    /// undefined; they are then set to 0, so `Σ β_i = 0` (not 1) and `e_i = h_i`. Check F before
    /// reading them as a split of the load ([`crate::LoadDistribution::alpha`] is left empty in that
    /// case).
    pub shares: Vec<f64>,
    /// e_i = h_i − max(β_i, 0) F (world frame, at the reference point, force first).
    pub internal: Vec<Vector6<f64>>,
    /// `sqrt(Σ ‖e_i‖²)`.
    pub internal_norm: f64,
    /// `max_i ‖e_i‖`.
    pub largest_internal: f64,
}

/// Split reference-point wrenches `h_i` along the resultant F and take their internal wrenches
/// (Choi–Lee eq. 10–11, module docs). F is scaled by its largest component first, so a tiny but
/// nonzero F (whose FᵀF underflows) still splits.
pub fn split_along_resultant(h: &[Vector6<f64>], f: &Vector6<f64>) -> ResultantSplit {
    let scale = f.amax();
    let defined = scale > 0.0;
    let unit = if defined { f / scale } else { *f };
    let uu = unit.norm_squared();
    let shares: Vec<f64> = h
        .iter()
        .map(|hi| {
            if defined {
                hi.dot(&unit) / uu / scale
            } else {
                0.0
            }
        })
        .collect();
    // A negative share is no share of the load (eq. 11): all of that h_i is internal. (`>=`
    // keeps a share of −0.0 as it is.)
    let along = |s: f64| if s >= 0.0 { s } else { 0.0 };
    let internal: Vec<Vector6<f64>> = h
        .iter()
        .zip(&shares)
        .map(|(hi, &s)| hi - f * along(s))
        .collect();
    let internal_norm = internal
        .iter()
        .map(|e| e.norm_squared())
        .sum::<f64>()
        .sqrt();
    let largest_internal = internal.iter().map(|e| e.norm()).fold(0.0, f64::max);
    ResultantSplit {
        shares,
        internal,
        internal_norm,
        largest_internal,
    }
}
