//! Why the zero-internal-force load distribution has no solution ([`Infeasibility`]), carrying
//! every number a report needs, and its one text rendering, [`Infeasibility::describe`], which
//! names robots and joints through [`Names`] (the `Display` of an [`Infeasibility`] is the same
//! text with robots and joints named by index, [`Indices`]).
//!
//! Wording (values with 4 decimals, torque bounds with 2; a magnitude outside [1e-4, 1e6) is
//! written in scientific notation instead, never as 300 digits):
//!
//! * [`Infeasibility::BiasOutsideBounds`] (eq. 16): ``robot `left`, joint `wrist_1_joint`: torque
//!   3.1000 N·m is outside [-2.0000, 2.0000] whatever its share (tau_max violated, eq. 16)``;
//! * [`Infeasibility::EmptyInterval`] (eq. 17): ``robot `left`: alpha_min = 0.7000 (joint
//!   `shoulder_lift_joint` at tau_min = -150.00 N·m) > alpha_max = 0.4000 (the share limit
//!   (eq. 11)) (eq. 17)``;
//! * [`Infeasibility::SumMaxBelowOne`] (eq. 18): ``the robots can carry at most 0.4074 of the
//!   load (sum of alpha_max < 1, short by 0.5926): robot `left` alpha_max = 0.2037 (joint
//!   `wrist_1_joint` at tau_min = -26.60 N·m); robot `right` alpha_max = …``;
//! * [`Infeasibility::SumMinAboveOne`] (eq. 18): ``the robots' smallest shares add up to 1.2000
//!   > 1 (over by 0.2000): robot `left` alpha_min = 0.6000 (…); …``;
//! * [`Infeasibility::NoDistribution`] (eq. 9): ``method `clarabel-full` found no distribution
//!   within the torque bounds``.

use std::fmt;

/// Which torque bound of a joint (eq. 7).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TorqueBound {
    /// τ_min.
    Min,
    /// τ_max.
    Max,
}

impl fmt::Display for TorqueBound {
    /// `tau_min` or `tau_max`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            TorqueBound::Min => "tau_min",
            TorqueBound::Max => "tau_max",
        })
    }
}

/// What defines one end of the interval `[α_i,min, α_i,max]` (eq. 17).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum AlphaBoundSource {
    /// The share limit of eq. 11 (0 for α_min, 1 for α_max).
    Share,
    /// A joint's torque bound through eq. 14–15: at this end, `τ_ij` equals the named bound.
    Joint {
        /// Joint index j.
        joint: usize,
        /// Which torque bound of joint j.
        bound: TorqueBound,
        /// The bound's value, `(τ_min)_j` or `(τ_max)_j` (N·m or N).
        limit: f64,
    },
}

/// One robot's end of its share interval in a sum infeasibility (eq. 17–18): `α_i,max` for
/// [`Infeasibility::SumMaxBelowOne`], `α_i,min` for [`Infeasibility::SumMinAboveOne`], and
/// what sets it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ShareLimit {
    /// `α_i,max` or `α_i,min`.
    pub alpha: f64,
    /// What sets it.
    pub source: AlphaBoundSource,
}

/// Why the zero-internal-force load distribution (eq. 18) has no solution, or a
/// full-formulation back-end found none (eq. 9). An answer, not an error: the trajectory must be
/// replanned. Robots and joints are indices (0-based) into the problem.
#[derive(Debug, Clone, PartialEq)]
pub enum Infeasibility {
    /// Eq. 16 is violated: `(V_iF)_j = 0` (within the degeneracy tolerance), so τ_ij = u_ij for
    /// every α_i, and `u_ij` lies outside `[τ_min, τ_max]`.
    BiasOutsideBounds {
        /// Robot i.
        robot: usize,
        /// Joint j.
        joint: usize,
        /// `u_ij`.
        bias: f64,
        /// `(τ_min)_j`.
        tau_min: f64,
        /// `(τ_max)_j`.
        tau_max: f64,
        /// Which bound is violated.
        violated: TorqueBound,
    },
    /// `α_i,min > α_i,max` (eq. 17): no share of F is admissible for robot i.
    EmptyInterval {
        /// Robot i.
        robot: usize,
        /// α_i,min.
        alpha_min: f64,
        /// α_i,max.
        alpha_max: f64,
        /// `α_i,min − α_i,max` (> 0).
        margin: f64,
        /// What defines α_i,min.
        lower: AlphaBoundSource,
        /// What defines α_i,max.
        upper: AlphaBoundSource,
    },
    /// `Σ α_i,max < 1`: even at their largest shares the robots cannot carry F.
    SumMaxBelowOne {
        /// Σ α_i,max.
        sum: f64,
        /// `1 − Σ α_i,max` (> 0).
        margin: f64,
        /// Every robot's `α_i,max` and what sets it, indexed by robot.
        limits: Vec<ShareLimit>,
    },
    /// `Σ α_i,min > 1`: the robots' smallest shares already exceed F.
    SumMinAboveOne {
        /// Σ α_i,min.
        sum: f64,
        /// `Σ α_i,min − 1` (> 0).
        margin: f64,
        /// Every robot's `α_i,min` and what sets it, indexed by robot.
        limits: Vec<ShareLimit>,
    },
    /// A back-end found no distribution and the reduction names no cause: a full-formulation
    /// back-end certifies that eq. 9 has no solution (no wrenches `h_i` with `Σ h_i = F` keep
    /// every joint within its torque bounds, even with internal forces; it does not reduce), or an
    /// oracle of the reduced QP found none although the reduction is feasible (within the
    /// oracle's tolerance of the boundary).
    NoDistribution {
        /// The back-end (e.g. `clarabel-full`).
        backend: &'static str,
    },
}

/// Names of robots and joints for [`Infeasibility::describe`]; `None` writes the index
/// (`#1`).
pub trait Names {
    /// Name of robot `robot`.
    fn robot(&self, robot: usize) -> Option<&str>;
    /// Name of joint `joint` of robot `robot`.
    fn joint(&self, robot: usize, joint: usize) -> Option<&str>;
}

/// [`Names`] that name nothing: robots and joints are written as their indices (`#0`).
#[derive(Debug, Clone, Copy, Default)]
pub struct Indices;

impl Names for Indices {
    fn robot(&self, _robot: usize) -> Option<&str> {
        None
    }
    fn joint(&self, _robot: usize, _joint: usize) -> Option<&str> {
        None
    }
}

/// The text of an [`Infeasibility`] with robots and joints named (see
/// [`Infeasibility::describe`]).
pub struct Describe<'a, N: ?Sized> {
    reason: &'a Infeasibility,
    names: &'a N,
}

impl Infeasibility {
    /// The one text rendering of this reason (module docs), robots and joints named by `names`.
    pub fn describe<'a, N: Names + ?Sized>(&'a self, names: &'a N) -> Describe<'a, N> {
        Describe {
            reason: self,
            names,
        }
    }
}

impl fmt::Display for Infeasibility {
    /// [`Self::describe`] with robots and joints named by index ([`Indices`]).
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        self.describe(&Indices).fmt(f)
    }
}

/// `x` with `decimals` decimals, in scientific notation when `|x|` is outside [1e-4, 1e6) (and
/// not 0 or infinite), so that an extreme value never prints hundreds of digits.
pub(crate) struct Fixed(pub(crate) f64, pub(crate) usize);

impl fmt::Display for Fixed {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let Fixed(x, decimals) = *self;
        if x == 0.0 || !x.is_finite() || (1e-4..1e6).contains(&x.abs()) {
            write!(f, "{x:.decimals$}")
        } else {
            write!(f, "{x:.decimals$e}")
        }
    }
}

/// A value of a share or a torque (4 decimals).
pub(crate) fn v4(x: f64) -> Fixed {
    Fixed(x, 4)
}

impl<N: Names + ?Sized> Describe<'_, N> {
    fn robot(&self, f: &mut fmt::Formatter<'_>, i: usize) -> fmt::Result {
        match self.names.robot(i) {
            Some(name) => write!(f, "robot `{name}`"),
            None => write!(f, "robot `#{i}`"),
        }
    }

    fn joint(&self, f: &mut fmt::Formatter<'_>, i: usize, j: usize) -> fmt::Result {
        match self.names.joint(i, j) {
            Some(name) => write!(f, "joint `{name}`"),
            None => write!(f, "joint `#{j}`"),
        }
    }

    /// `the share limit (eq. 11)` or ``joint `elbow` at tau_max = 150.00 N·m``.
    fn source(&self, f: &mut fmt::Formatter<'_>, i: usize, s: &AlphaBoundSource) -> fmt::Result {
        match *s {
            AlphaBoundSource::Share => f.write_str("the share limit (eq. 11)"),
            AlphaBoundSource::Joint {
                joint,
                bound,
                limit,
            } => {
                self.joint(f, i, joint)?;
                write!(f, " at {bound} = {} N·m", Fixed(limit, 2))
            }
        }
    }

    /// `robot `left` alpha_max = 0.2037 (…); robot `right` …`.
    fn limits(&self, f: &mut fmt::Formatter<'_>, end: &str, limits: &[ShareLimit]) -> fmt::Result {
        for (i, limit) in limits.iter().enumerate() {
            if i > 0 {
                f.write_str("; ")?;
            }
            self.robot(f, i)?;
            write!(f, " {end} = {} (", v4(limit.alpha))?;
            self.source(f, i, &limit.source)?;
            f.write_str(")")?;
        }
        Ok(())
    }
}

impl<N: Names + ?Sized> fmt::Display for Describe<'_, N> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self.reason {
            Infeasibility::BiasOutsideBounds {
                robot,
                joint,
                bias,
                tau_min,
                tau_max,
                violated,
            } => {
                self.robot(f, robot)?;
                f.write_str(", ")?;
                self.joint(f, robot, joint)?;
                write!(
                    f,
                    ": torque {} N·m is outside [{}, {}] whatever its share ({violated} violated, \
                     eq. 16)",
                    v4(bias),
                    v4(tau_min),
                    v4(tau_max)
                )
            }
            Infeasibility::EmptyInterval {
                robot,
                alpha_min,
                alpha_max,
                ref lower,
                ref upper,
                ..
            } => {
                self.robot(f, robot)?;
                write!(f, ": alpha_min = {} (", v4(alpha_min))?;
                self.source(f, robot, lower)?;
                write!(f, ") > alpha_max = {} (", v4(alpha_max))?;
                self.source(f, robot, upper)?;
                f.write_str(") (eq. 17)")
            }
            Infeasibility::SumMaxBelowOne {
                sum,
                margin,
                ref limits,
            } => {
                write!(
                    f,
                    "the robots can carry at most {} of the load (sum of alpha_max < 1, short by \
                     {}): ",
                    v4(sum),
                    v4(margin)
                )?;
                self.limits(f, "alpha_max", limits)
            }
            Infeasibility::SumMinAboveOne {
                sum,
                margin,
                ref limits,
            } => {
                write!(
                    f,
                    "the robots' smallest shares add up to {} > 1 (over by {}): ",
                    v4(sum),
                    v4(margin)
                )?;
                self.limits(f, "alpha_min", limits)
            }
            Infeasibility::NoDistribution { backend } => {
                write!(
                    f,
                    "method `{backend}` found no distribution within the torque bounds"
                )
            }
        }
    }
}
