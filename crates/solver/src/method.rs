//! The load-distribution methods, by name.

/// The load-distribution methods, by the names the CLI uses (`--method`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LoadMethod {
    /// Exact zero-internal-force solver (reduction eq. 3–17 + knapsack eq. 18).
    Exact,
    /// Clarabel on the reduced QP (eq. 18).
    ClarabelReduced,
    /// Clarabel on the full formulation (eq. 9), internal forces allowed.
    ClarabelFull,
    /// Weighted pseudo-inverse (eq. 9 without torque bounds).
    PseudoInverse,
}

impl LoadMethod {
    /// All methods.
    pub const ALL: [LoadMethod; 4] = [
        LoadMethod::Exact,
        LoadMethod::ClarabelReduced,
        LoadMethod::ClarabelFull,
        LoadMethod::PseudoInverse,
    ];

    /// `exact`, `clarabel-reduced`, `clarabel-full` or `pseudo-inverse`.
    pub fn name(self) -> &'static str {
        match self {
            LoadMethod::Exact => "exact",
            LoadMethod::ClarabelReduced => "clarabel-reduced",
            LoadMethod::ClarabelFull => "clarabel-full",
            LoadMethod::PseudoInverse => "pseudo-inverse",
        }
    }

    /// Inverse of [`Self::name`].
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|m| m.name() == name)
    }
}
