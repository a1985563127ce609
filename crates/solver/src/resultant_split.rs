//! The split of a distribution's reference-point wrenches along the resultant
//! ([`split_along_resultant`]): the shares along F and the internal remainder.
//!
//! # Internal wrench of a distribution
//! For reference-point wrenches `h_i` with `Σ h_i = F`, [`split_along_resultant`] writes
//! `h_i = β_i F + e_i` with `β_i = h_iᵀF / FᵀF` (Euclidean projection on F in wrench coordinates,
//! N and N·m mixed as-is), so `Σ β_i = 1` and `Σ e_i = 0`. For `F = 0` the shares along F are
//! undefined: [`ResultantSplit::shares`] holds 0 (so `e_i = h_i`, all of it internal) and
//! [`crate::LoadDistribution::alpha`] of `clarabel-full`/`pseudo-inverse` is left empty. `e_i` is the
//! part of the distribution that is not an α-split (Choi–Lee eq. 10, their definition of zero
//! internal force: every `h_i` parallel to F). It is zero for every Choi–Lee solution; for the
//! full optimum it is the internal wrench the zero-internal-force restriction forbids. (Other definitions — the Euclidean or
//! stiffness-weighted projectors onto ker G of the grasp matrix — are in the grasp modules; apply
//! them to the `grip_wrenches` given here.)

use nalgebra::Vector6;

/// `h_i = β_i F + e_i` (module docs): the shares along F and the non-α-split remainder.
#[derive(Debug, Clone, PartialEq)]
pub struct ResultantSplit {
    /// β_i = h_iᵀF / FᵀF. If F = 0 (every component exactly 0) the shares along F are
    /// undefined; they are then set to 0, so `Σ β_i = 0` (not 1) and `e_i = h_i`. Check F before
    /// reading them as a split of the load ([`crate::LoadDistribution::alpha`] is left empty in that
    /// case).
    pub shares: Vec<f64>,
    /// e_i = h_i − β_i F (world frame, at the reference point, force first).
    pub internal: Vec<Vector6<f64>>,
    /// `sqrt(Σ ‖e_i‖²)`.
    pub internal_norm: f64,
}

/// Split reference-point wrenches `h_i` along the resultant F (module docs). F is scaled by its
/// largest component first, so a tiny but nonzero F (whose FᵀF underflows) still splits.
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
    let internal: Vec<Vector6<f64>> = h.iter().zip(&shares).map(|(hi, &s)| hi - f * s).collect();
    let internal_norm = internal
        .iter()
        .map(|e| e.norm_squared())
        .sum::<f64>()
        .sqrt();
    ResultantSplit {
        shares,
        internal,
        internal_norm,
    }
}
