//! The friction load distribution (issue #16) on Clarabel: Choi–Lee's least weighted torque
//! (eq. 8) with every pad's corner forces in their margined Coulomb cones (second-order cones),
//! the object's Newton–Euler equation (eq. 2–4, 6) and the torque bounds (eq. 7).
//!
//! # The SOCP (per tick)
//! Variables `x = [c_1; …; c_l]`, `c_i ∈ R¹²` the four corner forces of pad i in its pad frame
//! (`friction` module docs); with [`FrictionSettings::zero_internal_force`] also `y ∈ R⁶`.
//! With `W_i = blockdiag(R_i^pad, R_i^pad) W^pad` (6 × 12, [`crate::PadContact::world_wrench_map`]) the
//! pad wrench is `F_i = W_i c_i` and the torques are affine, `τ_i = u_i + M_i c_i`,
//! `M_i = J_iᵀ W_i` (eq. 1, 5). Minimise
//!
//! `Φ = Σ_i τ_iᵀ Q_i τ_i = Σ_i c_iᵀ (M_iᵀ Q_i M_i) c_i + 2 u_iᵀ Q_i M_i c_i + const`   (eq. 8)
//!
//! subject to, in Clarabel's row order:
//! 1. zero cone: `Σ_i R_i W_i c_i = F` (eq. 2–4, 6; `R_i` = [`crate::wrench_transfer`]);
//!    with `zero_internal_force`, also `W_i c_i − R_iᵀ y = 0` (every `F_i ∈ im Gᵀ`, i.e.
//!    `(I − G⁺G) F = 0`: the Euclidean internal part is forced to zero, `F = G⁺ F`);
//! 2. non-negative cone: `±M_i c_i ≤ ±(τ_bound − u_i)` for every finite bound (eq. 7), then
//!    `Σ_j c_ijz ≥ f_min,i` for every pad;
//! 3. second-order cones, one per corner: `(μ'_i c_ijz, c_ijx, c_ijy) ∈ SOC³`, i.e.
//!    `‖(c_ijx, c_ijy)‖ ≤ μ'_i c_ijz` with `μ'_i = μ_i / (1 + margin_i)` (which implies
//!    `c_ijz ≥ 0`).
//!
//! # Per tick
//! By default ([`FrictionSettings::dense_ipm`]) the tick is solved by the dense interior-point
//! method of `friction_dense` (same SOCP, same tolerance; no allocation after the first tick),
//! and by Clarabel when that fails (infeasible ticks: only Clarabel certifies), with
//! `zero_internal_force`, and in the minimum-μ search. On the Clarabel path the sparsity pattern
//! depends only on the robots' joint counts and which bounds are finite; while it is unchanged,
//! a tick overwrites Clarabel's data in place (`update_P/q/A/b`, presolve off, structural zeros
//! kept) instead of building a solver. The corner forces are not unique (6 of their 12 components per pad do not change the
//! pad wrench); the pad wrenches and the torques are, when every `M_iᵀ Q_i M_i` restricted to
//! the wrenches is definite (n_i ≥ 6 joints with a full-rank Jacobian).
//!
//! # Infeasibility and the minimum friction coefficient
//! When Clarabel certifies infeasibility, its certificate (a Farkas vector `z`, `Aᵀz = 0`,
//! `bᵀz < 0`, `z ∈ K*`) names what binds: the rows and cones with weight `z_r` (non-negative
//! rows) or `z_0` (cones), normalised to sum to 1 over all inequality rows, those of at least
//! [`CERTIFICATE_WEIGHT_TOL`] × the largest. Then the
//! smallest common scale `s` of every pad's μ that makes the problem feasible (bounds, margins
//! and minimum normal forces kept) is found by doubling `s` from 1 up to
//! [`FrictionSettings::min_mu_max_scale`] and bisecting (geometrically) until `s_hi / s_lo ≤ 1 +
//! min_mu_rel_accuracy`; the report gives `s_hi` (feasible) and `μ_i s_hi`. Feasibility is
//! monotone in `s` (the cones grow), so the true threshold lies in `(s_lo, s_hi]`; a solve that
//! stops without a certificate either way counts as infeasible (so the reported μ is never below
//! a certified-infeasible one). Each search solve builds its Clarabel solver afresh (its own
//! equilibration; this path allocates), and the next tick rebuilds.

use crate::clarabel::ClarabelSettings;
use crate::error::SolverError;
use crate::friction::FrictionProblem;
use crate::friction_dense::{DenseIpm, LinRow};
use crate::friction_reach::{SqueezeReachability, squeeze_reachability};
use crate::infeasibility::{Fixed, Indices, Names, TorqueBound, v4};
use crate::transfer::wrench_transfer;
use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSolver, IPSolver, SolverStatus, SupportedConeT};
use nalgebra::{DMatrix, DVector, Matrix6, SMatrix, Vector3, Vector6};
use std::fmt;

/// Certificate rows whose weight is below this fraction of the **largest** weight are not
/// reported as binding. An interior-point certificate is strictly inside the dual cone, so every
/// row carries some weight; a heuristic cut: on the bounded two-pad hold the binding torque rows
/// weigh 0.28 of the heaviest cone and the non-binding rows at most 0.025 of it.
pub const CERTIFICATE_WEIGHT_TOL: f64 = 0.1;

/// Settings of [`FrictionSolver`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrictionSettings {
    /// Clarabel's tolerances and iteration limit; the tolerance is also the dense method's (its
    /// iteration limit is `DENSE_MAX_ITER`, 40).
    pub clarabel: ClarabelSettings,
    /// Force the Euclidean internal part of the pad wrenches to zero (`F = G⁺ F`, no squeeze):
    /// for analysis, it shows that a friction hold needs the squeeze. Default false.
    pub zero_internal_force: bool,
    /// On infeasibility, search the minimum friction coefficient (module docs). Default true.
    pub search_min_mu: bool,
    /// Relative accuracy of that search: `s_hi / s_lo ≤ 1 + this`. Default 1e-4.
    pub min_mu_rel_accuracy: f64,
    /// Largest scale of μ tried. Default 1e6.
    pub min_mu_max_scale: f64,
    /// Solve each tick with the dense interior-point method (`friction_dense`: Nesterov–Todd
    /// scaling, Mehrotra predictor–corrector, one 12 × 12 Cholesky per pad), to the same
    /// tolerance as Clarabel; Clarabel solves when it fails (infeasible ticks, the certificate,
    /// the minimum-μ search) and with `zero_internal_force`. Default true; false: Clarabel
    /// always (the reference).
    pub dense_ipm: bool,
}

impl Default for FrictionSettings {
    fn default() -> Self {
        Self {
            clarabel: ClarabelSettings::default(),
            zero_internal_force: false,
            search_min_mu: true,
            min_mu_rel_accuracy: 1e-4,
            min_mu_max_scale: 1e6,
            dense_ipm: true,
        }
    }
}

/// One pad of an optimal friction distribution.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PadReport {
    /// `F_i`: the pad's wrench on the object at the pad centre, world axes, force first.
    pub wrench: Vector6<f64>,
    /// The same wrench in the pad frame (z = inward normal).
    pub pad_frame_wrench: Vector6<f64>,
    /// Corner forces `c_j` in the pad frame (N), corners in [`crate::PadContact::corners`] order.
    pub corner_forces: [Vector3<f64>; 4],
    /// Normal force `Σ_j c_jz` (N), ≥ `min_normal_force`.
    pub normal_force: f64,
    /// Friction margin in the planned cone: `min_j (μ' c_jz − ‖(c_jx, c_jy)‖)` (N); ≥ 0 up to
    /// the solver tolerance.
    pub friction_margin: f64,
    /// The same with the true μ: `min_j (μ c_jz − ‖(c_jx, c_jy)‖)` (N).
    pub true_friction_margin: f64,
    /// Centre of pressure in the pad frame (m): `(−m_y / f_z, m_x / f_z)` of the pad-frame
    /// wrench; `[0, 0]` when the normal force is zero.
    pub centre_of_pressure: [f64; 2],
    /// The pad's part of the Euclidean internal component `(I − G⁺G) F` (world, pad centre).
    pub internal_wrench: Vector6<f64>,
    /// The squeeze: `n · f_int`, the internal part's force along the inward normal (N).
    pub internal_normal_force: f64,
}

/// An optimal friction distribution. Buffers are reused from tick to tick.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct FrictionDistribution {
    /// Per robot: `τ_i = u_i + J_iᵀ F_i` (eq. 1, 5).
    pub torques: Vec<DVector<f64>>,
    /// Per pad.
    pub pads: Vec<PadReport>,
    /// `Σ_i R_i F_i` (should equal F, eq. 6).
    pub resultant: Vector6<f64>,
    /// F (eq. 2).
    pub wrench: Vector6<f64>,
    /// Φ = Σ τ_iᵀ Q_i τ_i (eq. 8), from the torques.
    pub cost: f64,
    /// Euclidean norm of the stacked internal part (`InternalForceProjector::euclidean`).
    pub internal_norm: f64,
    /// Whether that internal part (the squeeze) lies in the reachable internal-force subspace
    /// of Mercorelli's Theorem 1 (K = I), with the projection's residual
    /// ([`crate::squeeze_reachability`]).
    pub squeeze_reachability: SqueezeReachability,
    /// Interior-point iterations (of the method in `backend`).
    pub iterations: u32,
    /// Which method solved this tick.
    pub backend: FrictionBackend,
}

/// The method that solved a friction tick ([`FrictionSettings::dense_ipm`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum FrictionBackend {
    /// The dense interior-point method (`friction_dense`).
    Dense,
    /// Clarabel (the reference; the fallback of the dense method).
    #[default]
    Clarabel,
}

/// A constraint of the friction problem, as named in an infeasibility certificate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum FrictionConstraint {
    /// The margined Coulomb cone of one corner of robot `robot`'s pad.
    Cone {
        /// Robot (its pad).
        robot: usize,
        /// Corner 0..4 ([`crate::PadContact::corners`] order).
        corner: usize,
        /// The planned coefficient μ' of the cone.
        planned_mu: f64,
    },
    /// The pad's minimum normal force.
    MinNormalForce {
        /// Robot (its pad).
        robot: usize,
        /// f_min (N).
        limit: f64,
    },
    /// A joint's torque bound (eq. 7).
    Torque {
        /// Robot.
        robot: usize,
        /// Joint.
        joint: usize,
        /// Which bound.
        bound: TorqueBound,
        /// The bound (N·m or N).
        limit: f64,
        /// The bias torque u_ij (N·m or N).
        bias: f64,
    },
}

/// A constraint of a certificate with its weight (fraction of the certificate, Σ = 1 over all
/// inequality rows).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BindingConstraint {
    /// The constraint.
    pub constraint: FrictionConstraint,
    /// Its weight.
    pub weight: f64,
}

/// The result of the minimum-friction search.
#[derive(Debug, Clone, PartialEq)]
pub enum MinFriction {
    /// Feasible when every pad's μ is scaled by `scale` (≥ 1): `mu[i] = μ_i · scale`.
    Found {
        /// s_hi: feasible; s_hi / (1 + rel_accuracy) or less is certified infeasible.
        scale: f64,
        /// Per pad, the minimum μ (the `mu` field, the margin kept).
        mu: Vec<f64>,
        /// Per pad, the corresponding planned μ' = μ / (1 + margin).
        planned_mu: Vec<f64>,
        /// The search's relative accuracy.
        rel_accuracy: f64,
        /// SOCP solves used.
        solves: usize,
    },
    /// Infeasible even with every μ scaled by `max_scale`: the bounds, the minimum normal
    /// forces (or the zero-internal-force constraint) bind by themselves.
    NotFound {
        /// The largest scale tried.
        max_scale: f64,
    },
    /// Not searched ([`FrictionSettings::search_min_mu`] off).
    NotSearched,
}

/// Why no distribution fits the cones and the bounds.
#[derive(Debug, Clone, PartialEq)]
pub struct FrictionInfeasibility {
    /// The constraints of Clarabel's certificate, heaviest first.
    pub binding: Vec<BindingConstraint>,
    /// The minimum friction coefficient that would make it feasible.
    pub min_friction: MinFriction,
    /// Whether the internal force was forced to zero ([`FrictionSettings::zero_internal_force`]).
    pub zero_internal_force: bool,
}

/// Result of [`FrictionSolver::solve`]; borrows the solver's buffers.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum FrictionOutcome<'a> {
    /// The optimal distribution.
    Optimal(&'a FrictionDistribution),
    /// No distribution, and why.
    Infeasible(&'a FrictionInfeasibility),
}

impl<'a> FrictionOutcome<'a> {
    /// The distribution, if optimal.
    pub fn optimal(self) -> Option<&'a FrictionDistribution> {
        match self {
            FrictionOutcome::Optimal(d) => Some(d),
            FrictionOutcome::Infeasible(_) => None,
        }
    }
    /// The reason, if infeasible.
    pub fn infeasibility(self) -> Option<&'a FrictionInfeasibility> {
        match self {
            FrictionOutcome::Optimal(_) => None,
            FrictionOutcome::Infeasible(r) => Some(r),
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct TorqueRow {
    robot: usize,
    joint: usize,
    upper: bool,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum RunStatus {
    Optimal,
    Infeasible,
    Failed,
}

/// The friction distribution solver (module docs). Keeps its Clarabel solver and buffers
/// between ticks.
pub struct FrictionSolver {
    settings: FrictionSettings,
    solver: Option<DefaultSolver<f64>>,
    // The pattern key: dofs, finite bounds, zero-internal flag.
    dofs: Vec<usize>,
    rows: Vec<TorqueRow>,
    rows_scratch: Vec<TorqueRow>,
    zero_internal: bool,
    // Per robot: W_i, R_i W_i, M_i = J_iᵀ W_i.
    w: Vec<SMatrix<f64, 6, 12>>,
    rw: Vec<SMatrix<f64, 6, 12>>,
    m: Vec<DMatrix<f64>>,
    // Clarabel data (CSC, patterns fixed per key).
    p_colptr: Vec<usize>,
    p_rowval: Vec<usize>,
    p_nzval: Vec<f64>,
    q: Vec<f64>,
    a_colptr: Vec<usize>,
    a_rowval: Vec<usize>,
    a_nzval: Vec<f64>,
    b: Vec<f64>,
    iterations: u32,
    // The Clarabel solver's pattern is stale (the key changed since it was built).
    pattern_dirty: bool,
    dense: DenseIpm,
    xbuf: Vec<f64>,
    distribution: FrictionDistribution,
    infeasibility: FrictionInfeasibility,
}

impl fmt::Debug for FrictionSolver {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("FrictionSolver")
            .field("settings", &self.settings)
            .field("iterations", &self.iterations)
            .finish_non_exhaustive()
    }
}

impl FrictionSolver {
    /// A solver with these settings.
    pub fn new(settings: FrictionSettings) -> Self {
        Self {
            settings,
            solver: None,
            dofs: Vec::new(),
            rows: Vec::new(),
            rows_scratch: Vec::new(),
            zero_internal: false,
            w: Vec::new(),
            rw: Vec::new(),
            m: Vec::new(),
            p_colptr: Vec::new(),
            p_rowval: Vec::new(),
            p_nzval: Vec::new(),
            q: Vec::new(),
            a_colptr: Vec::new(),
            a_rowval: Vec::new(),
            a_nzval: Vec::new(),
            b: Vec::new(),
            iterations: 0,
            pattern_dirty: true,
            dense: DenseIpm::default(),
            xbuf: Vec::new(),
            distribution: FrictionDistribution::default(),
            infeasibility: FrictionInfeasibility {
                binding: Vec::new(),
                min_friction: MinFriction::NotSearched,
                zero_internal_force: false,
            },
        }
    }

    /// The settings.
    pub fn settings(&self) -> &FrictionSettings {
        &self.settings
    }

    /// Change the settings (the next solve rebuilds Clarabel's solver).
    pub fn set_settings(&mut self, settings: FrictionSettings) {
        self.settings = settings;
        self.solver = None;
    }

    /// Interior-point iterations of the last SOCP solved (dense method or Clarabel).
    pub fn iterations(&self) -> u32 {
        self.iterations
    }

    /// Solve one tick: the optimal distribution, or why there is none (with the minimum
    /// friction coefficient when [`FrictionSettings::search_min_mu`]). Errors only when
    /// Clarabel fails (no solution and no certificate) on the problem as given.
    pub fn solve(&mut self, problem: &FrictionProblem) -> Result<FrictionOutcome<'_>, SolverError> {
        if self.settings.dense_ipm && !self.settings.zero_internal_force {
            self.prepare(problem);
            if self.solve_dense(problem) {
                self.recover(problem, FrictionBackend::Dense);
                return Ok(FrictionOutcome::Optimal(&self.distribution));
            }
        }
        match self.run(problem, 1.0)? {
            RunStatus::Optimal => {
                let x = &self.solver.as_ref().expect("solved").solution.x;
                self.xbuf.clear();
                self.xbuf.extend_from_slice(x);
                self.recover(problem, FrictionBackend::Clarabel);
                Ok(FrictionOutcome::Optimal(&self.distribution))
            }
            RunStatus::Infeasible => {
                self.certificate(problem);
                self.infeasibility.min_friction = if self.settings.search_min_mu {
                    self.search_min_mu(problem)?
                } else {
                    MinFriction::NotSearched
                };
                Ok(FrictionOutcome::Infeasible(&self.infeasibility))
            }
            RunStatus::Failed => {
                let sol = &self.solver.as_ref().expect("solver built by run").solution;
                Err(SolverError::ClarabelFailed {
                    problem: "friction",
                    status: sol.status.to_string(),
                    iterations: sol.iterations,
                })
            }
        }
    }

    fn n_eq(&self, l: usize) -> usize {
        if self.zero_internal { 6 + 6 * l } else { 6 }
    }

    /// The dense method on the tick's data (after [`Self::prepare`]); true when it converged
    /// (the corner forces are then in `xbuf`).
    fn solve_dense(&mut self, problem: &FrictionProblem) -> bool {
        let robots = problem.robots();
        let pads = problem.pads();
        let l = robots.len();
        let dn = &mut self.dense;
        dn.resize(l, self.rows.len() + l);
        for (i, (r, pad)) in robots.iter().zip(pads).enumerate() {
            let m = &self.m[i];
            for k in 0..12 {
                for c in 0..=k {
                    let mut s = 0.0;
                    for j in 0..r.dof() {
                        s += r.weights[j] * m[(j, c)] * m[(j, k)];
                    }
                    dn.p[i][(c, k)] = 2.0 * s;
                    dn.p[i][(k, c)] = 2.0 * s;
                }
                let mut g = 0.0;
                for j in 0..r.dof() {
                    g += r.weights[j] * m[(j, k)] * r.bias[j];
                }
                dn.q[i][k] = 2.0 * g;
            }
            dn.a[i] = self.rw[i];
            dn.mu[i] = pad.planned_mu();
        }
        dn.lin.clear();
        for tr in &self.rows {
            let r = &robots[tr.robot];
            let m = &self.m[tr.robot];
            let (sign, h) = if tr.upper {
                (1.0, r.tau_max[tr.joint] - r.bias[tr.joint])
            } else {
                (-1.0, r.bias[tr.joint] - r.tau_min[tr.joint])
            };
            let mut g = nalgebra::SVector::<f64, 12>::zeros();
            for k in 0..12 {
                g[k] = sign * m[(tr.joint, k)];
            }
            dn.lin.push(LinRow {
                robot: tr.robot,
                g,
                h,
            });
        }
        for (i, pad) in pads.iter().enumerate() {
            let mut g = nalgebra::SVector::<f64, 12>::zeros();
            for j in 0..4 {
                g[3 * j + 2] = -1.0;
            }
            dn.lin.push(LinRow {
                robot: i,
                g,
                h: -pad.min_normal_force,
            });
        }
        dn.b = *problem.wrench();
        match dn.solve(self.settings.clarabel.tolerance) {
            Some(iterations) => {
                self.iterations = iterations;
                self.xbuf.clear();
                for x in &dn.x {
                    self.xbuf.extend(x.iter());
                }
                true
            }
            None => false,
        }
    }

    /// The pattern key and the per-robot maps `W_i`, `R_i W_i`, `M_i` (marks Clarabel's
    /// pattern stale when the key changed).
    fn prepare(&mut self, problem: &FrictionProblem) {
        let robots = problem.robots();
        let pads = problem.pads();
        let l = robots.len();
        // The pattern key.
        self.rows_scratch.clear();
        for (i, r) in robots.iter().enumerate() {
            for j in 0..r.dof() {
                if r.tau_max[j].is_finite() {
                    self.rows_scratch.push(TorqueRow {
                        robot: i,
                        joint: j,
                        upper: true,
                    });
                }
                if r.tau_min[j].is_finite() {
                    self.rows_scratch.push(TorqueRow {
                        robot: i,
                        joint: j,
                        upper: false,
                    });
                }
            }
        }
        let same_key = self.rows == self.rows_scratch
            && self.zero_internal == self.settings.zero_internal_force
            && self.dofs.len() == l
            && self.dofs.iter().zip(robots).all(|(&d, r)| d == r.dof());
        if !same_key {
            self.pattern_dirty = true;
            std::mem::swap(&mut self.rows, &mut self.rows_scratch);
            self.zero_internal = self.settings.zero_internal_force;
            self.dofs.clear();
            self.dofs.extend(robots.iter().map(|r| r.dof()));
            self.w.resize(l, SMatrix::zeros());
            self.rw.resize(l, SMatrix::zeros());
            self.m.clear();
            self.m
                .extend(robots.iter().map(|r| DMatrix::zeros(r.dof(), 12)));
        }
        // Per-robot maps.
        for (i, (r, pad)) in robots.iter().zip(pads).enumerate() {
            self.w[i] = pad.world_wrench_map();
            self.rw[i] = wrench_transfer(&r.offset) * self.w[i];
            self.m[i].gemm_tr(1.0, &r.jacobian, &self.w[i], 0.0);
        }
    }

    /// Assemble the SOCP for cone scale `scale` (μ'_i · scale), update or build Clarabel, solve.
    fn run(&mut self, problem: &FrictionProblem, scale: f64) -> Result<RunStatus, SolverError> {
        self.prepare(problem);
        let same_key = self.solver.is_some() && !self.pattern_dirty;
        self.assemble(problem, scale);
        match self.solver.as_mut() {
            Some(solver) if same_key => {
                let upd = |e: clarabel::solver::DataUpdateError| SolverError::ClarabelSetup {
                    problem: "friction",
                    message: e.to_string(),
                };
                solver.update_P(&self.p_nzval).map_err(upd)?;
                solver.update_q(&self.q).map_err(upd)?;
                solver.update_A(&self.a_nzval).map_err(upd)?;
                solver.update_b(&self.b).map_err(upd)?;
            }
            _ => self.build()?,
        }
        let solver = self.solver.as_mut().expect("built");
        solver.solve();
        self.iterations = solver.solution.iterations;
        Ok(match solver.solution.status {
            SolverStatus::Solved | SolverStatus::AlmostSolved => RunStatus::Optimal,
            SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible => {
                RunStatus::Infeasible
            }
            _ => RunStatus::Failed,
        })
    }

    fn build(&mut self) -> Result<(), SolverError> {
        let l = self.dofs.len();
        let nx = 12 * l + if self.zero_internal { 6 } else { 0 };
        let n_eq = self.n_eq(l);
        let m_rows = self.b.len();
        let p = CscMatrix::new(
            nx,
            nx,
            self.p_colptr.clone(),
            self.p_rowval.clone(),
            self.p_nzval.clone(),
        );
        let a = CscMatrix::new(
            m_rows,
            nx,
            self.a_colptr.clone(),
            self.a_rowval.clone(),
            self.a_nzval.clone(),
        );
        let mut cones = vec![
            SupportedConeT::ZeroConeT(n_eq),
            SupportedConeT::NonnegativeConeT(self.rows.len() + l),
        ];
        cones.extend((0..4 * l).map(|_| SupportedConeT::SecondOrderConeT(3)));
        let solver = DefaultSolver::new(
            &p,
            &self.q,
            &a,
            &self.b,
            &cones,
            crate::clarabel::clarabel_settings(&self.settings.clarabel, false),
        )
        .map_err(|e| SolverError::ClarabelSetup {
            problem: "friction",
            message: e.to_string(),
        })?;
        self.solver = Some(solver);
        self.pattern_dirty = false;
        Ok(())
    }

    /// Fill the CSC patterns and values, q and b (module docs, row order). Reuses the buffers.
    fn assemble(&mut self, problem: &FrictionProblem, scale: f64) {
        let robots = problem.robots();
        let pads = problem.pads();
        let l = robots.len();
        let n_eq = self.n_eq(l);
        let n_t = self.rows.len();
        let soc0 = n_eq + n_t + l;
        let n_rows = soc0 + 12 * l;
        let zi = self.zero_internal;
        self.p_colptr.clear();
        self.p_rowval.clear();
        self.p_nzval.clear();
        self.a_colptr.clear();
        self.a_rowval.clear();
        self.a_nzval.clear();
        self.q.clear();
        self.b.clear();
        self.p_colptr.push(0);
        self.a_colptr.push(0);
        // The torque rows of robot i are contiguous (built robot by robot).
        let mut t_start = 0;
        for (i, (r, pad)) in robots.iter().zip(pads).enumerate() {
            let t_end = t_start
                + self.rows[t_start..]
                    .iter()
                    .take_while(|t| t.robot == i)
                    .count();
            let m = &self.m[i];
            let mu = pad.planned_mu() * scale;
            for k in 0..12 {
                // P (upper triangle of this pad's 12 × 12 block) and q.
                for c in 0..=k {
                    let mut s = 0.0;
                    for j in 0..r.dof() {
                        s += r.weights[j] * m[(j, c)] * m[(j, k)];
                    }
                    self.p_rowval.push(12 * i + c);
                    self.p_nzval.push(2.0 * s);
                }
                self.p_colptr.push(self.p_rowval.len());
                let mut g = 0.0;
                for j in 0..r.dof() {
                    g += r.weights[j] * m[(j, k)] * r.bias[j];
                }
                self.q.push(2.0 * g);
                // A column 12 i + k.
                for row in 0..6 {
                    self.a_rowval.push(row);
                    self.a_nzval.push(self.rw[i][(row, k)]);
                }
                if zi {
                    for row in 0..6 {
                        self.a_rowval.push(6 + 6 * i + row);
                        self.a_nzval.push(self.w[i][(row, k)]);
                    }
                }
                for (t, tr) in self.rows[t_start..t_end].iter().enumerate() {
                    let sign = if tr.upper { 1.0 } else { -1.0 };
                    self.a_rowval.push(n_eq + t_start + t);
                    self.a_nzval.push(sign * m[(tr.joint, k)]);
                }
                let (corner, axis) = (k / 3, k % 3);
                if axis == 2 {
                    self.a_rowval.push(n_eq + n_t + i);
                    self.a_nzval.push(-1.0);
                }
                let base = soc0 + 12 * i + 3 * corner;
                let (row, v) = match axis {
                    2 => (base, -mu),
                    0 => (base + 1, -1.0),
                    _ => (base + 2, -1.0),
                };
                self.a_rowval.push(row);
                self.a_nzval.push(v);
                self.a_colptr.push(self.a_rowval.len());
            }
            t_start = t_end;
        }
        if zi {
            for c in 0..6 {
                self.p_colptr.push(self.p_rowval.len());
                self.q.push(0.0);
                for (i, r) in robots.iter().enumerate() {
                    // −R_iᵀ column c (R_iᵀ = [I −S_i; 0 I], S_i = [r_i]×).
                    let rt = wrench_transfer(&r.offset).transpose();
                    for row in 0..6 {
                        self.a_rowval.push(6 + 6 * i + row);
                        self.a_nzval.push(-rt[(row, c)]);
                    }
                }
                self.a_colptr.push(self.a_rowval.len());
            }
        }
        // b.
        self.b.extend(problem.wrench().iter());
        if zi {
            self.b.extend(std::iter::repeat_n(0.0, 6 * l));
        }
        for tr in &self.rows {
            let r = &robots[tr.robot];
            let u = r.bias[tr.joint];
            self.b.push(if tr.upper {
                r.tau_max[tr.joint] - u
            } else {
                u - r.tau_min[tr.joint]
            });
        }
        for pad in pads {
            self.b.push(-pad.min_normal_force);
        }
        self.b.extend(std::iter::repeat_n(0.0, 12 * l));
        debug_assert_eq!(self.b.len(), n_rows);
    }

    /// The distribution from the corner forces in `xbuf` (after an optimal solve).
    fn recover(&mut self, problem: &FrictionProblem, backend: FrictionBackend) {
        let robots = problem.robots();
        let pads = problem.pads();
        let l = robots.len();
        let x = &self.xbuf;
        let d = &mut self.distribution;
        d.iterations = self.iterations;
        d.backend = backend;
        d.wrench = *problem.wrench();
        d.pads.resize(l, PadReport::default());
        if d.torques.len() != l
            || d.torques
                .iter()
                .zip(robots)
                .any(|(t, r)| t.len() != r.dof())
        {
            d.torques.clear();
            d.torques
                .extend(robots.iter().map(|r| DVector::zeros(r.dof())));
        }
        d.resultant = Vector6::zeros();
        d.cost = 0.0;
        let mut ggt = Matrix6::zeros();
        for (i, (r, pad)) in robots.iter().zip(pads).enumerate() {
            let c = SMatrix::<f64, 12, 1>::from_column_slice(&x[12 * i..12 * i + 12]);
            let wrench = self.w[i] * c;
            let rep = &mut d.pads[i];
            rep.wrench = wrench;
            rep.pad_frame_wrench = pad.to_pad_frame(&wrench);
            let (mu_p, mu) = (pad.planned_mu(), pad.mu);
            rep.friction_margin = f64::INFINITY;
            rep.true_friction_margin = f64::INFINITY;
            for j in 0..4 {
                let cj = Vector3::new(c[3 * j], c[3 * j + 1], c[3 * j + 2]);
                rep.corner_forces[j] = cj;
                let t = cj.x.hypot(cj.y);
                rep.friction_margin = rep.friction_margin.min(mu_p * cj.z - t);
                rep.true_friction_margin = rep.true_friction_margin.min(mu * cj.z - t);
            }
            let pw = rep.pad_frame_wrench;
            rep.normal_force = pw[2];
            rep.centre_of_pressure = if pw[2] > 0.0 {
                [-pw[4] / pw[2], pw[3] / pw[2]]
            } else {
                [0.0, 0.0]
            };
            // τ_i = u_i + M_i c_i.
            let tau = &mut d.torques[i];
            tau.copy_from(&r.bias);
            tau.gemv(1.0, &self.m[i], &c, 1.0);
            for j in 0..r.dof() {
                d.cost += r.weights[j] * tau[j] * tau[j];
            }
            let rt = wrench_transfer(&r.offset);
            d.resultant += rt * wrench;
            ggt += rt * rt.transpose();
        }
        // Euclidean internal part: F_int,i = F_i − R_iᵀ y, y = (G Gᵀ)⁻¹ G F (G has rank 6).
        let y = ggt
            .cholesky()
            .map(|ch| ch.solve(&d.resultant))
            .unwrap_or_else(Vector6::zeros);
        let mut norm2 = 0.0;
        for (r, (rep, pad)) in robots.iter().zip(d.pads.iter_mut().zip(pads)) {
            let rt = wrench_transfer(&r.offset);
            rep.internal_wrench = rep.wrench - rt.transpose() * y;
            rep.internal_normal_force = pad
                .normal()
                .dot(&rep.internal_wrench.fixed_rows::<3>(0).into_owned());
            norm2 += rep.internal_wrench.norm_squared();
        }
        d.internal_norm = norm2.sqrt();
        let mut internal = [Vector6::zeros(); 8];
        d.squeeze_reachability = if l <= internal.len() {
            for (dst, rep) in internal.iter_mut().zip(&d.pads) {
                *dst = rep.internal_wrench;
            }
            squeeze_reachability(problem, &internal[..l])
        } else {
            let internal: Vec<_> = d.pads.iter().map(|p| p.internal_wrench).collect();
            squeeze_reachability(problem, &internal)
        };
    }

    /// The binding constraints from Clarabel's certificate (after an infeasible run).
    fn certificate(&mut self, problem: &FrictionProblem) {
        let robots = problem.robots();
        let pads = problem.pads();
        let l = robots.len();
        let z = &self.solver.as_ref().expect("solved").solution.z;
        let n_eq = self.n_eq(l);
        let n_t = self.rows.len();
        let soc0 = n_eq + n_t + l;
        let inf = &mut self.infeasibility;
        inf.binding.clear();
        inf.zero_internal_force = self.zero_internal;
        let mut total = 0.0;
        for v in &z[n_eq..soc0] {
            total += v.max(0.0);
        }
        for k in 0..4 * l {
            total += z[soc0 + 3 * k].max(0.0);
        }
        if total.is_nan() || total <= 0.0 {
            return;
        }
        let mut largest = 0.0_f64;
        for v in &z[n_eq..soc0] {
            largest = largest.max(*v);
        }
        for k in 0..4 * l {
            largest = largest.max(z[soc0 + 3 * k]);
        }
        let mut push = |constraint, w: f64| {
            let weight = w.max(0.0) / total;
            if w >= CERTIFICATE_WEIGHT_TOL * largest {
                inf.binding.push(BindingConstraint { constraint, weight });
            }
        };
        for (t, tr) in self.rows.iter().enumerate() {
            let r = &robots[tr.robot];
            push(
                FrictionConstraint::Torque {
                    robot: tr.robot,
                    joint: tr.joint,
                    bound: if tr.upper {
                        TorqueBound::Max
                    } else {
                        TorqueBound::Min
                    },
                    limit: if tr.upper {
                        r.tau_max[tr.joint]
                    } else {
                        r.tau_min[tr.joint]
                    },
                    bias: r.bias[tr.joint],
                },
                z[n_eq + t],
            );
        }
        for (i, pad) in pads.iter().enumerate() {
            push(
                FrictionConstraint::MinNormalForce {
                    robot: i,
                    limit: pad.min_normal_force,
                },
                z[n_eq + n_t + i],
            );
        }
        for (i, pad) in pads.iter().enumerate() {
            for corner in 0..4 {
                push(
                    FrictionConstraint::Cone {
                        robot: i,
                        corner,
                        planned_mu: pad.planned_mu(),
                    },
                    z[soc0 + 12 * i + 3 * corner],
                );
            }
        }
        inf.binding.sort_by(|a, b| b.weight.total_cmp(&a.weight));
    }

    /// Doubling then geometric bisection on the common scale of μ (module docs).
    fn search_min_mu(&mut self, problem: &FrictionProblem) -> Result<MinFriction, SolverError> {
        // Settings sanitised (never loop on NaN or ∞): scale in [1, 1e12], accuracy ≥ 1e-12.
        let max_scale = match self.settings.min_mu_max_scale {
            s if s.is_finite() => s.clamp(1.0, 1e12),
            _ => 1e12,
        };
        let rel = match self.settings.min_mu_rel_accuracy {
            r if r.is_finite() => r.max(1e-12),
            _ => 1e-4,
        };
        let result = self.bracket_min_mu(problem, max_scale, rel);
        // The searched SOCPs were built for other cone scales (Clarabel's equilibration is
        // computed at build time): the next tick rebuilds.
        self.solver = None;
        result
    }

    fn bracket_min_mu(
        &mut self,
        problem: &FrictionProblem,
        max_scale: f64,
        rel: f64,
    ) -> Result<MinFriction, SolverError> {
        let mut solves = 0;
        let mut lo = 1.0;
        let mut hi = 2.0_f64.min(max_scale);
        loop {
            solves += 1;
            // Each search solve is built afresh (its own equilibration, robust at large scales).
            self.solver = None;
            if self.run(problem, hi)? == RunStatus::Optimal {
                break;
            }
            if hi >= max_scale {
                return Ok(MinFriction::NotFound { max_scale });
            }
            lo = hi;
            hi = (hi * 2.0).min(max_scale);
        }
        while hi / lo > 1.0 + rel {
            let mid = (lo * hi).sqrt();
            solves += 1;
            self.solver = None;
            if self.run(problem, mid)? == RunStatus::Optimal {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        let pads = problem.pads();
        Ok(MinFriction::Found {
            scale: hi,
            mu: pads.iter().map(|p| p.mu * hi).collect(),
            planned_mu: pads.iter().map(|p| p.planned_mu() * hi).collect(),
            rel_accuracy: rel,
            solves,
        })
    }
}

/// The text of a [`FrictionInfeasibility`] with robots and joints named.
pub struct FrictionDescribe<'a, N: ?Sized> {
    reason: &'a FrictionInfeasibility,
    names: &'a N,
}

impl FrictionInfeasibility {
    /// The one text rendering of this reason, robots and joints named by `names`, e.g.
    /// ``no distribution keeps every pad corner in its friction cone and every joint within its
    /// bounds; the certificate binds: robot `left`, pad corner 0 friction cone (mu' = 0.2727,
    /// weight 0.25); …; the smallest friction coefficient that works is mu = 0.6541 for robot
    /// `left`'s pad, … (x2.1804 of the given mu, to 1e-4 relative; margins kept)``.
    pub fn describe<'a, N: Names + ?Sized>(&'a self, names: &'a N) -> FrictionDescribe<'a, N> {
        FrictionDescribe {
            reason: self,
            names,
        }
    }
}

impl fmt::Display for FrictionInfeasibility {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        self.describe(&Indices).fmt(f)
    }
}

impl<N: Names + ?Sized> FrictionDescribe<'_, N> {
    fn robot(&self, f: &mut fmt::Formatter<'_>, r: usize) -> fmt::Result {
        match self.names.robot(r) {
            Some(name) => write!(f, "robot `{name}`"),
            None => write!(f, "robot `#{r}`"),
        }
    }
}

impl<N: Names + ?Sized> fmt::Display for FrictionDescribe<'_, N> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let r = self.reason;
        f.write_str(
            "no distribution keeps every pad corner in its friction cone and every joint within \
             its torque bounds (eq. 7)",
        )?;
        if r.zero_internal_force {
            f.write_str(" with the internal force forced to zero (no squeeze)")?;
        }
        if !r.binding.is_empty() {
            f.write_str("; the certificate binds: ")?;
        }
        for (n, b) in r.binding.iter().enumerate() {
            if n > 0 {
                f.write_str("; ")?;
            }
            match b.constraint {
                FrictionConstraint::Cone {
                    robot,
                    corner,
                    planned_mu,
                } => {
                    self.robot(f, robot)?;
                    write!(
                        f,
                        ", pad corner {corner} friction cone (mu' = {}",
                        v4(planned_mu)
                    )?;
                }
                FrictionConstraint::MinNormalForce { robot, limit } => {
                    self.robot(f, robot)?;
                    write!(f, ", pad minimum normal force {} N (", v4(limit))?;
                }
                FrictionConstraint::Torque {
                    robot,
                    joint,
                    bound,
                    limit,
                    bias,
                } => {
                    self.robot(f, robot)?;
                    match self.names.joint(robot, joint) {
                        Some(name) => write!(f, ", joint `{name}`")?,
                        None => write!(f, ", joint `#{joint}`")?,
                    }
                    write!(
                        f,
                        " at {bound} = {} N·m (bias {} N·m",
                        Fixed(limit, 2),
                        v4(bias)
                    )?;
                }
            }
            if matches!(b.constraint, FrictionConstraint::MinNormalForce { .. }) {
                write!(f, "weight {})", v4(b.weight))?;
            } else {
                write!(f, ", weight {})", v4(b.weight))?;
            }
        }
        match &r.min_friction {
            MinFriction::Found {
                scale,
                mu,
                rel_accuracy,
                ..
            } => {
                f.write_str("; the smallest friction coefficient that works is ")?;
                for (i, m) in mu.iter().enumerate() {
                    if i > 0 {
                        f.write_str(", ")?;
                    }
                    write!(f, "mu = {} for ", v4(*m))?;
                    self.robot(f, i)?;
                    f.write_str("'s pad")?;
                }
                write!(
                    f,
                    " (x{} of the given mu, to {:.0e} relative; margins kept)",
                    v4(*scale),
                    rel_accuracy
                )
            }
            MinFriction::NotFound { max_scale } => write!(
                f,
                "; no friction coefficient up to {} times the given one makes it feasible: the \
                 torque bounds and minimum normal forces bind by themselves",
                Fixed(*max_scale, 0)
            ),
            MinFriction::NotSearched => Ok(()),
        }
    }
}
