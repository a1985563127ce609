//! A small dense primal–dual interior-point solver for the friction SOCP (issue #16), the hot
//! path of [`crate::FrictionSolver`]; Clarabel stays the reference and the fallback.
//!
//! # The problem (the SOCP of `friction_solver`, same data, same rows)
//! Per robot i the variables `x_i = c_i ∈ R¹²` (corner forces, pad frame). Minimise
//! `Σ_i ½ x_iᵀ P_i x_i + q_iᵀ x_i` (`P_i = 2 M_iᵀ Q_i M_i`, `q_i = 2 M_iᵀ Q_i u_i`, Choi–Lee
//! eq. 8) subject to `Σ_i A_i x_i = F` (`A_i = R_i W_i`, eq. 6) and `G x + s = h`, `s ∈ K`:
//! non-negative rows (torque bounds `±M_i[j,:] x_i ≤ ±(τ_bound − u_ij)`, eq. 7, and
//! `−Σ_j c_ijz ≤ −f_min,i`) and one 3-D second-order cone per corner,
//! `s = (μ'_i c_z, c_x, c_y) ∈ SOC³` (`G` rows `(−μ' e_z, −e_x, −e_y)`, `h = 0`).
//!
//! # The method
//! Vandenberghe's primal–dual path-following method for cone QPs (CVXOPT `coneqp`, "The
//! CVXOPT linear and quadratic cone program solvers", 2010, §§ 3–4): Nesterov–Todd scaling
//! (`W z = W⁻¹ s = λ`; non-negative rows `W = √(s/z)`; SOC, from the scaling point `w̄`
//! (`w̄ᵀ J w̄ = 1`) and `η = (det s / det z)^{1/4}`: `W = η (2 v vᵀ − J)`,
//! `W⁻¹ = η⁻¹ (2 J v vᵀ J − J)`, `v = (w̄ + e) / √(2 (w̄_0 + 1))`, `J = diag(1, −1, −1)`, so
//! that `W² z = s`; tested), Mehrotra predictor–corrector with `σ = (μ_aff / μ)³`, step `0.99 ×`
//! the largest feasible one, CVXOPT's initial point. Every block of `G` belongs to one robot and
//! `P` is block diagonal, so the Newton system `[P Aᵀ Gᵀ; A 0 0; G 0 −W²]`, solved in CVXOPT's
//! scaled form (`G̃ = W⁻¹ G`, `ũ_z = W u_z`), reduces to one 12 × 12 Cholesky per robot of
//! `H_i = P_i + G̃_iᵀ G̃_i` (positive definite: every variable is in a cone row) and one 6 × 6
//! Schur complement `Σ_i A_i H_i⁻¹ A_iᵀ`. Numerical safeguards, each needed on the random
//! comparison (`tests/friction_dense.rs`): `Δs = −r_z − G Δx` from the primal row; iterative
//! refinement on the scaled unreduced system; a symmetric diagonal equilibration of `H_i`; a
//! regularisation of the equilibrated matrix only when its factorisation fails (`factor`).
//! Fixed-size (stack) matrices; the buffers are resized when the shape changes and reused
//! after, so a tick allocates nothing.
//!
//! # Stopping and failure
//! Converged when (Clarabel's criteria, infinity norms, `ε` = the settings' tolerance) the
//! equality and cone residuals are `≤ ε · max(1, ‖data‖, ‖terms‖)`, the dual residual
//! likewise, and the gap `sᵀz ≤ ε · max(1, |objective|)`. On a stall (a failed factorisation,
//! a cone iterate on the boundary by rounding, a vanishing step) an iterate that met
//! [`DENSE_RELAXED_TOL`] is accepted. It cannot certify infeasibility: otherwise, and at the
//! iteration limit ([`DENSE_MAX_ITER`]), it reports failure and the caller solves with
//! Clarabel.

// The iterate, the scalings and the directions are index-parallel arrays (row r of `lin`,
// cone k = 4 i + j of robot i): indexed loops are the clear form here.
#![allow(clippy::needless_range_loop)]

use nalgebra::{Matrix3, Matrix6, SMatrix, SVector, Vector3, Vector6};

/// Iteration limit of the dense method (median 14, at most 24 on the 358 optimal random
/// instances of `tests/friction_dense.rs`); past it, Clarabel solves the tick.
pub const DENSE_MAX_ITER: u32 = 40;

/// Relaxed tolerance: when the method stalls (a factorisation fails in floating point, a cone
/// iterate reaches the boundary by rounding, or the step vanishes) after the residuals and the
/// gap met this relative tolerance, the iterate is accepted. Clarabel's own "almost solved"
/// (accepted as optimal by this crate's Clarabel path) uses 5e-5; 1e-8 is Clarabel's default
/// tolerance.
pub const DENSE_RELAXED_TOL: f64 = 1e-8;

type V12 = SVector<f64, 12>;
type M12 = SMatrix<f64, 12, 12>;

/// One non-negative row: `g · x_robot ≤ h`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct LinRow {
    pub(crate) robot: usize,
    pub(crate) g: V12,
    pub(crate) h: f64,
}

/// Problem data and workspace of the dense method (module docs).
#[derive(Debug, Default, Clone)]
pub(crate) struct DenseIpm {
    pub(crate) p: Vec<M12>,
    pub(crate) q: Vec<V12>,
    pub(crate) a: Vec<SMatrix<f64, 6, 12>>,
    pub(crate) mu: Vec<f64>,
    pub(crate) lin: Vec<LinRow>,
    pub(crate) b: Vector6<f64>,
    // Iterate.
    pub(crate) x: Vec<V12>,
    y: Vector6<f64>,
    s_l: Vec<f64>,
    z_l: Vec<f64>,
    s_c: Vec<Vector3<f64>>,
    z_c: Vec<Vector3<f64>>,
    // Scaling.
    w_l: Vec<f64>,
    lam_l: Vec<f64>,
    w_c: Vec<Matrix3<f64>>,
    wi_c: Vec<Matrix3<f64>>,
    gs_c: Vec<Matrix3<f64>>,
    lam_c: Vec<Vector3<f64>>,
    // Factorisations.
    chol: Vec<M12>,
    dsc: Vec<V12>,
    hinv_at: Vec<SMatrix<f64, 12, 6>>,
    schur: Matrix6<f64>,
    // Residuals, right-hand sides and directions.
    rx: Vec<V12>,
    rz_l: Vec<f64>,
    rz_c: Vec<Vector3<f64>>,
    bx: Vec<V12>,
    bz_l: Vec<f64>,
    bz_c: Vec<Vector3<f64>>,
    dx: Vec<V12>,
    dz_l: Vec<f64>,
    dz_c: Vec<Vector3<f64>>,
    ds_l: Vec<f64>,
    ds_c: Vec<Vector3<f64>>,
    // Affine direction's scaled parts (W⁻¹ Δs_a, W Δz_a).
    as_l: Vec<f64>,
    az_l: Vec<f64>,
    as_c: Vec<Vector3<f64>>,
    az_c: Vec<Vector3<f64>>,
    bzt_l: Vec<f64>,
    bzt_c: Vec<Vector3<f64>>,
    dzt_l: Vec<f64>,
    dzt_c: Vec<Vector3<f64>>,
    // Iterative refinement: the first solution and the original right-hand side.
    ux_s: Vec<V12>,
    uz_l_s: Vec<f64>,
    uz_c_s: Vec<Vector3<f64>>,
    bx_s: Vec<V12>,
    bz_l_s: Vec<f64>,
    bz_c_s: Vec<Vector3<f64>>,
}

/// The cone's rows of `G` for one corner act on (c_x, c_y, c_z) as `Ĝ c = −(μ c_z, c_x, c_y)`.
fn g_hat(mu: f64) -> Matrix3<f64> {
    Matrix3::new(0.0, 0.0, -mu, -1.0, 0.0, 0.0, 0.0, -1.0, 0.0)
}

const J3: [f64; 3] = [1.0, -1.0, -1.0];

/// The NT scaling of one cone from its scaling point `w̄` (`w̄ᵀ J w̄ = 1`) and `η`:
/// `W = η (2 v vᵀ − J)`, `W⁻¹ = η⁻¹ (2 J v vᵀ J − J)` with `v = (w̄ + e) / √(2 (w̄_0 + 1))`
/// (so that `W² = η² (2 w̄ w̄ᵀ − J)` and `W² z = s`).
fn nt_scaling(wb: &Vector3<f64>, eta: f64) -> (Matrix3<f64>, Matrix3<f64>) {
    let v = Vector3::new(wb[0] + 1.0, wb[1], wb[2]) / (2.0 * (wb[0] + 1.0)).sqrt();
    let jv = Vector3::new(v[0], -v[1], -v[2]);
    let jm = Matrix3::from_diagonal(&Vector3::from(J3));
    (
        (v * v.transpose() * 2.0 - jm) * eta,
        (jv * jv.transpose() * 2.0 - jm) / eta,
    )
}

/// `u_0² − ‖u_1‖²`, as `(u_0 − ‖u_1‖)(u_0 + ‖u_1‖)` (no cancellation near the boundary).
fn soc_det(u: &Vector3<f64>) -> f64 {
    let t = u[1].hypot(u[2]);
    (u[0] - t) * (u[0] + t)
}

/// Jordan product `u ∘ v = (uᵀv, u_0 v_1 + v_0 u_1)`.
fn jordan(u: &Vector3<f64>, v: &Vector3<f64>) -> Vector3<f64> {
    Vector3::new(
        u.dot(v),
        u[0] * v[1] + v[0] * u[1],
        u[0] * v[2] + v[0] * u[2],
    )
}

/// `λ ⋄ d`: the x with `λ ∘ x = d` (inverse arrow matrix).
fn jordan_div(l: &Vector3<f64>, d: &Vector3<f64>) -> Vector3<f64> {
    let a = l[0];
    let det = soc_det(l);
    let bd = l[1] * d[1] + l[2] * d[2];
    let x0 = (a * d[0] - bd) / det;
    Vector3::new(x0, (d[1] - l[1] * x0) / a, (d[2] - l[2] * x0) / a)
}

/// Largest α ≤ `cap` with `u + α d` in the SOC (u strictly inside).
fn soc_step(u: &Vector3<f64>, d: &Vector3<f64>, cap: f64) -> f64 {
    let a = soc_det(d);
    let b = u[0] * d[0] - u[1] * d[1] - u[2] * d[2];
    let c = soc_det(u).max(0.0);
    // det(u + α d) = a α² + 2 b α + c; the first positive root, if any.
    let mut alpha = cap;
    let disc = b * b - a * c;
    if a.abs() <= 1e-300 {
        if b < 0.0 {
            alpha = alpha.min(-c / (2.0 * b));
        }
    } else if disc >= 0.0 {
        let sq = disc.sqrt();
        for r in [(-b - sq) / a, (-b + sq) / a] {
            if r > 0.0 && r < alpha {
                alpha = r;
            }
        }
    }
    // The first component must stay ≥ 0 (the root may be on the negative cone's side).
    if d[0] < 0.0 {
        alpha = alpha.min(-u[0] / d[0]);
    }
    alpha
}

fn lin_step(u: &[f64], d: &[f64], mut alpha: f64) -> f64 {
    for (&ui, &di) in u.iter().zip(d) {
        if di < 0.0 {
            alpha = alpha.min(-ui / di);
        }
    }
    alpha
}

/// Cholesky L Lᵀ of a 12 × 12 positive definite matrix in place (lower triangle); false if a
/// pivot is not positive or not finite.
fn chol12(m: &mut M12) -> bool {
    let dmax = (0..12).fold(0.0_f64, |a, k| a.max(m[(k, k)]));
    if !(dmax > 0.0 && dmax.is_finite()) {
        return false;
    }
    for j in 0..12 {
        let mut d = m[(j, j)];
        for k in 0..j {
            d -= m[(j, k)] * m[(j, k)];
        }
        if !d.is_finite() {
            return false;
        }
        if d.is_nan() || d <= 0.0 {
            return false;
        }
        let d = d.sqrt();
        m[(j, j)] = d;
        for i in j + 1..12 {
            let mut s = m[(i, j)];
            for k in 0..j {
                s -= m[(i, k)] * m[(j, k)];
            }
            m[(i, j)] = s / d;
        }
    }
    true
}

fn chol12_solve(l: &M12, b: &mut V12) {
    // Column-major storage: column k of L is l[12 k .. 12 k + 12]; both sweeps run down
    // columns (contiguous), with no bounds checks in the inner loops.
    let l = l.as_slice();
    let x = b.as_mut_slice();
    for k in 0..12 {
        let col = &l[12 * k..12 * k + 12];
        let xk = x[k] / col[k];
        x[k] = xk;
        for (xi, &lik) in x[k + 1..].iter_mut().zip(&col[k + 1..]) {
            *xi -= lik * xk;
        }
    }
    for k in (0..12).rev() {
        let col = &l[12 * k..12 * k + 12];
        let mut s = x[k];
        for (&xi, &lik) in x[k + 1..].iter().zip(&col[k + 1..]) {
            s -= lik * xi;
        }
        x[k] = s / col[k];
    }
}

impl DenseIpm {
    /// Size the buffers for `l` robots and `n_lin` non-negative rows (no allocation when the
    /// shape is unchanged).
    pub(crate) fn resize(&mut self, l: usize, n_lin: usize) {
        let z12 = V12::zeros();
        let z3 = Vector3::zeros();
        for v in [
            &mut self.q,
            &mut self.x,
            &mut self.rx,
            &mut self.bx,
            &mut self.dx,
            &mut self.ux_s,
            &mut self.bx_s,
            &mut self.dsc,
        ] {
            v.resize(l, z12);
        }
        self.p.resize(l, M12::zeros());
        self.chol.resize(l, M12::zeros());
        self.a.resize(l, SMatrix::zeros());
        self.hinv_at.resize(l, SMatrix::zeros());
        self.mu.resize(l, 0.0);
        for v in [
            &mut self.s_l,
            &mut self.z_l,
            &mut self.w_l,
            &mut self.lam_l,
            &mut self.rz_l,
            &mut self.bz_l,
            &mut self.dz_l,
            &mut self.ds_l,
            &mut self.as_l,
            &mut self.az_l,
            &mut self.uz_l_s,
            &mut self.bz_l_s,
            &mut self.bzt_l,
            &mut self.dzt_l,
        ] {
            v.resize(n_lin, 0.0);
        }
        for v in [
            &mut self.s_c,
            &mut self.z_c,
            &mut self.lam_c,
            &mut self.rz_c,
            &mut self.bz_c,
            &mut self.dz_c,
            &mut self.ds_c,
            &mut self.as_c,
            &mut self.az_c,
            &mut self.uz_c_s,
            &mut self.bz_c_s,
            &mut self.bzt_c,
            &mut self.dzt_c,
        ] {
            v.resize(4 * l, z3);
        }
        for v in [&mut self.w_c, &mut self.wi_c, &mut self.gs_c] {
            v.resize(4 * l, Matrix3::identity());
        }
    }

    /// `b ← H_i⁻¹ b` with the equilibrated factor.
    fn h_solve(&self, i: usize, b: &mut V12) {
        b.component_div_assign(&self.dsc[i]);
        chol12_solve(&self.chol[i], b);
        b.component_div_assign(&self.dsc[i]);
    }

    fn corner(x: &V12, j: usize) -> Vector3<f64> {
        Vector3::new(x[3 * j], x[3 * j + 1], x[3 * j + 2])
    }

    /// Factor the reduced system for the current scaling, in the scaled form of CVXOPT's
    /// `kktsolver`: with `G̃ = W⁻¹ G` (per row `g / w`, per cone `W⁻¹ Ĝ`), `H_i = P_i + G̃_iᵀ G̃_i`
    /// (a sum of squares: positive semidefinite by construction), then the Schur complement.
    fn factor(&mut self) -> bool {
        let l = self.p.len();
        for i in 0..l {
            self.chol[i] = self.p[i];
        }
        for (r, row) in self.lin.iter().enumerate() {
            let d = 1.0 / (self.w_l[r] * self.w_l[r]);
            self.chol[row.robot].ger(d, &row.g, &row.g, 1.0);
        }
        for i in 0..l {
            let gh = g_hat(self.mu[i]);
            for j in 0..4 {
                let k = 4 * i + j;
                let gs = self.wi_c[k] * gh;
                self.gs_c[k] = gs;
                let blk = gs.transpose() * gs;
                let mut view = self.chol[i].fixed_view_mut::<3, 3>(3 * j, 3 * j);
                view += blk;
            }
        }
        let mut schur = Matrix6::zeros();
        for i in 0..l {
            let h = &mut self.chol[i];
            // Symmetric diagonal equilibration H = D Ĥ D, D = √diag H (the ill-conditioning of
            // H_i near the optimum is mostly that of its diagonal): Ĥ has a unit diagonal.
            let mut dsc = V12::zeros();
            for k in 0..12 {
                dsc[k] = h[(k, k)].sqrt();
            }
            if !dsc.iter().all(|v| v.is_finite() && *v > 0.0) {
                return false;
            }
            for c in 0..12 {
                for r in 0..12 {
                    h[(r, c)] /= dsc[r] * dsc[c];
                }
            }
            self.dsc[i] = dsc;
            // Dynamic regularisation, only when needed: when every corner of a pad slides,
            // W⁻² spans ~1/μ to ~μ and P_i (singular: 6 corner-force directions leave the
            // wrench unchanged) does not cover the small end, so the unit-diagonal Ĥ_i loses
            // positive definiteness in floating point near the optimum. Then δ I is added, δ
            // from 1e-14 up by 100× until the factorisation succeeds (at most 1e-6); the
            // iterative refinement on the unregularised system removes most of its effect and
            // the Newton direction is only perturbed in those degenerate directions.
            let hs = self.chol[i];
            let mut delta = 0.0;
            while !chol12(&mut self.chol[i]) {
                delta = if delta == 0.0 { 1e-14 } else { delta * 100.0 };
                if delta > 1e-6 {
                    return false;
                }
                self.chol[i] = hs;
                for k in 0..12 {
                    self.chol[i][(k, k)] += delta;
                }
            }
            let at = self.a[i].transpose();
            for c in 0..6 {
                let mut col: V12 = at.column(c).into_owned();
                self.h_solve(i, &mut col);
                self.hinv_at[i].set_column(c, &col);
            }
            schur += self.a[i] * self.hinv_at[i];
        }
        match schur.cholesky() {
            Some(ch) => {
                self.schur = ch.l();
                true
            }
            None => false,
        }
    }

    /// Solve the scaled system `[P Aᵀ G̃ᵀ; A 0 0; G̃ 0 −I] (u_x, u_y, ũ_z) = (bx, by, b̃z)`
    /// (`b̃z` in `bzt_*`): `u_x` into `dx`, `ũ_z` into `dzt_*`, returns `u_y`.
    fn solve_scaled(&mut self, by: &Vector6<f64>) -> Vector6<f64> {
        let l = self.p.len();
        // r1_i = bx_i + G̃_iᵀ b̃z.
        for i in 0..l {
            self.dx[i] = self.bx[i];
        }
        for (r, row) in self.lin.iter().enumerate() {
            let d = self.bzt_l[r] / self.w_l[r];
            self.dx[row.robot].axpy(d, &row.g, 1.0);
        }
        for i in 0..l {
            for j in 0..4 {
                let k = 4 * i + j;
                let add = self.gs_c[k].transpose() * self.bzt_c[k];
                for t in 0..3 {
                    self.dx[i][3 * j + t] += add[t];
                }
            }
        }
        // Schur: (Σ A_i H_i⁻¹ A_iᵀ) u_y = Σ A_i H_i⁻¹ r1_i − by.
        let mut rhs = -by;
        for i in 0..l {
            let mut v = self.dx[i];
            self.h_solve(i, &mut v);
            self.dx[i] = v;
            rhs += self.a[i] * self.dx[i];
        }
        let lt = self.schur;
        let mut uy = rhs;
        for r in 0..6 {
            let mut s = uy[r];
            for k in 0..r {
                s -= lt[(r, k)] * uy[k];
            }
            uy[r] = s / lt[(r, r)];
        }
        for r in (0..6).rev() {
            let mut s = uy[r];
            for k in r + 1..6 {
                s -= lt[(k, r)] * uy[k];
            }
            uy[r] = s / lt[(r, r)];
        }
        // u_x,i = H_i⁻¹ r1_i − H_i⁻¹ A_iᵀ u_y; ũ_z = G̃ u_x − b̃z.
        for i in 0..l {
            self.dx[i] -= self.hinv_at[i] * uy;
        }
        for (r, row) in self.lin.iter().enumerate() {
            self.dzt_l[r] = row.g.dot(&self.dx[row.robot]) / self.w_l[r] - self.bzt_l[r];
        }
        for i in 0..l {
            for j in 0..4 {
                let k = 4 * i + j;
                self.dzt_c[k] = self.gs_c[k] * Self::corner(&self.dx[i], j) - self.bzt_c[k];
            }
        }
        uy
    }

    /// Solve `[P Aᵀ Gᵀ; A 0 0; G 0 −W²] (u_x, u_y, u_z) = (bx, by, bz)` (`bx`, `bz_*` set):
    /// `u_x` into `dx`, `u_z` into `dz_*` and `W u_z` into `dzt_*`, returns `u_y`. Through the
    /// scaled system (`ũ_z = W u_z`, `b̃z = W⁻¹ bz`) with `REFINE` steps of iterative
    /// refinement on it (its z block is −I: well conditioned however active the cones are).
    /// `max(head, ‖bx‖∞, ‖b̃z_l‖∞, ‖b̃z_c‖∞)`: the right-hand side's (or, after it is
    /// replaced by the residual, the residual's) largest entry.
    fn rhs_amax(&self, head: f64) -> f64 {
        let mut m = head;
        for v in &self.bx {
            m = m.max(v.amax());
        }
        for v in &self.bzt_l {
            m = m.max(v.abs());
        }
        for v in &self.bzt_c {
            m = m.max(v.amax());
        }
        m
    }

    fn solve_refined(&mut self, by: &Vector6<f64>) -> Vector6<f64> {
        const REFINE: usize = 5;
        let l = self.p.len();
        for r in 0..self.lin.len() {
            self.bzt_l[r] = self.bz_l[r] / self.w_l[r];
        }
        for k in 0..4 * l {
            self.bzt_c[k] = self.wi_c[k] * self.bz_c[k];
        }
        // Clarabel's refinement stopping rule: stop when ‖e‖∞ ≤ 1e-12 + 1e-13 ‖b‖∞, or when a
        // step improves ‖e‖∞ by less than 5×.
        let target = 1e-12 + 1e-13 * self.rhs_amax(by.amax());
        let mut uy = self.solve_scaled(by);
        let mut last = f64::INFINITY;
        for _ in 0..REFINE {
            self.ux_s.copy_from_slice(&self.dx);
            self.uz_l_s.copy_from_slice(&self.dzt_l);
            self.uz_c_s.copy_from_slice(&self.dzt_c);
            self.bx_s.copy_from_slice(&self.bx);
            self.bz_l_s.copy_from_slice(&self.bzt_l);
            self.bz_c_s.copy_from_slice(&self.bzt_c);
            // e = b − K̃ u.
            let mut ey = *by;
            for i in 0..l {
                let ux = &self.ux_s[i];
                self.bx[i] -= self.p[i] * ux + self.a[i].transpose() * uy;
                ey -= self.a[i] * ux;
            }
            for (r, row) in self.lin.iter().enumerate() {
                let uz = self.uz_l_s[r];
                let w = self.w_l[r];
                self.bx[row.robot].axpy(-uz / w, &row.g, 1.0);
                self.bzt_l[r] -= row.g.dot(&self.ux_s[row.robot]) / w - uz;
            }
            for i in 0..l {
                for j in 0..4 {
                    let k = 4 * i + j;
                    let uz = self.uz_c_s[k];
                    let add = self.gs_c[k].transpose() * uz;
                    for t in 0..3 {
                        self.bx[i][3 * j + t] -= add[t];
                    }
                    self.bzt_c[k] -= self.gs_c[k] * Self::corner(&self.ux_s[i], j) - uz;
                }
            }
            let e = self.rhs_amax(ey.amax());
            if e.is_nan() || e >= 0.5 * last || e <= target {
                // Converged (or stagnating): keep the current solution.
                self.dx.copy_from_slice(&self.ux_s);
                self.dzt_l.copy_from_slice(&self.uz_l_s);
                self.dzt_c.copy_from_slice(&self.uz_c_s);
                self.bx.copy_from_slice(&self.bx_s);
                self.bzt_l.copy_from_slice(&self.bz_l_s);
                self.bzt_c.copy_from_slice(&self.bz_c_s);
                break;
            }
            last = e;
            let dy = self.solve_scaled(&ey);
            uy += dy;
            for i in 0..l {
                self.dx[i] += self.ux_s[i];
            }
            for r in 0..self.lin.len() {
                self.dzt_l[r] += self.uz_l_s[r];
            }
            for k in 0..4 * l {
                self.dzt_c[k] += self.uz_c_s[k];
            }
            self.bx.copy_from_slice(&self.bx_s);
            self.bzt_l.copy_from_slice(&self.bz_l_s);
            self.bzt_c.copy_from_slice(&self.bz_c_s);
        }
        for r in 0..self.lin.len() {
            self.dz_l[r] = self.dzt_l[r] / self.w_l[r];
        }
        for k in 0..4 * l {
            self.dz_c[k] = self.wi_c[k] * self.dzt_c[k];
        }
        uy
    }

    /// `G x` row by row into (gl, gc).
    fn g_times(&self, x: &[V12], gl: &mut [f64], gc: &mut [Vector3<f64>]) {
        for (r, row) in self.lin.iter().enumerate() {
            gl[r] = row.g.dot(&x[row.robot]);
        }
        for (i, xi) in x.iter().enumerate() {
            let gh = g_hat(self.mu[i]);
            for j in 0..4 {
                gc[4 * i + j] = gh * Self::corner(xi, j);
            }
        }
    }

    /// `Δs = −r_z − G Δx` into `ds_*` (`r_z` given, `Δx` in `dx`).
    fn delta_s(&mut self, rz_l: &[f64], rz_c: &[Vector3<f64>]) {
        for (r, row) in self.lin.iter().enumerate() {
            self.ds_l[r] = -rz_l[r] - row.g.dot(&self.dx[row.robot]);
        }
        for i in 0..self.p.len() {
            let gh = g_hat(self.mu[i]);
            for j in 0..4 {
                let k = 4 * i + j;
                self.ds_c[k] = -rz_c[k] - gh * Self::corner(&self.dx[i], j);
            }
        }
    }

    fn objective(&self) -> f64 {
        let mut f = 0.0;
        for i in 0..self.p.len() {
            let x = &self.x[i];
            f += 0.5 * x.dot(&(self.p[i] * x)) + self.q[i].dot(x);
        }
        f
    }

    /// Solve the loaded problem (`p`, `q`, `a`, `mu`, `lin`, `b` set, [`Self::resize`] called).
    /// `Some(iterations)` when converged to `tol`; the solution is in `x`.
    pub(crate) fn solve(&mut self, tol: f64) -> Option<u32> {
        let l = self.p.len();
        let n_lin = self.lin.len();
        let degree = (n_lin + 4 * l) as f64;
        // Start (CVXOPT): [P Aᵀ Gᵀ; A 0 0; G 0 −I] (x, y, z) = (−q, b, h), s = −z, then both
        // shifted into the cones' interiors.
        for w in self.w_l.iter_mut() {
            *w = 1.0;
        }
        for w in self.wi_c.iter_mut() {
            *w = Matrix3::identity();
        }
        if !self.factor() {
            return None;
        }
        for i in 0..l {
            self.bx[i] = -self.q[i];
        }
        for r in 0..n_lin {
            self.bz_l[r] = self.lin[r].h;
        }
        for v in self.bz_c.iter_mut() {
            *v = Vector3::zeros();
        }
        let b = self.b;
        self.y = self.solve_refined(&b);
        self.x.copy_from_slice(&self.dx);
        // u_z = G x − h: s = −u_z, z = u_z, each shifted by (1 − its smallest eigenvalue) e
        // when not strictly inside (eigenvalues: the entry, or u_0 ± ‖u_1‖ for a cone).
        let (mut s_min, mut z_min) = (f64::INFINITY, f64::INFINITY);
        for &v in &self.dz_l {
            s_min = s_min.min(-v);
            z_min = z_min.min(v);
        }
        for v in &self.dz_c {
            let t = v.fixed_rows::<2>(1).norm();
            s_min = s_min.min(-v[0] - t);
            z_min = z_min.min(v[0] - t);
        }
        let s_shift = if s_min <= 0.0 { 1.0 - s_min } else { 0.0 };
        let z_shift = if z_min <= 0.0 { 1.0 - z_min } else { 0.0 };
        for r in 0..n_lin {
            self.s_l[r] = -self.dz_l[r] + s_shift;
            self.z_l[r] = self.dz_l[r] + z_shift;
        }
        for k in 0..4 * l {
            let e = Vector3::x();
            self.s_c[k] = -self.dz_c[k] + e * s_shift;
            self.z_c[k] = self.dz_c[k] + e * z_shift;
        }
        // Norms for the stopping criteria.
        let b_norm = self.b.amax();
        let h_norm = self.lin.iter().fold(0.0_f64, |m, r| m.max(r.h.abs()));
        let q_norm = self.q.iter().fold(0.0_f64, |m, q| m.max(q.amax()));
        let mut gl = std::mem::take(&mut self.rz_l);
        let mut gc = std::mem::take(&mut self.rz_c);
        let mut result = None;
        // The last iteration whose iterate met the relaxed tolerance (the iterate is not moved
        // after a failure, so it is the one returned).
        let mut relaxed = None;
        for iter in 0..DENSE_MAX_ITER {
            // Residuals: rx = P x + q + Aᵀ y + Gᵀ z, ry = A x − b, rz = G x + s − h.
            let mut ry = -self.b;
            let mut ax_norm = 0.0_f64;
            let mut px_norm = 0.0_f64;
            let mut aty_norm = 0.0_f64;
            for i in 0..l {
                let ax = self.a[i] * self.x[i];
                ax_norm = ax_norm.max(ax.amax());
                ry += ax;
                let px = self.p[i] * self.x[i];
                px_norm = px_norm.max(px.amax());
                let aty = self.a[i].transpose() * self.y;
                aty_norm = aty_norm.max(aty.amax());
                self.rx[i] = px + self.q[i] + aty;
            }
            let mut gtz = std::mem::take(&mut self.bx);
            for v in gtz.iter_mut() {
                *v = V12::zeros();
            }
            for (r, row) in self.lin.iter().enumerate() {
                gtz[row.robot].axpy(self.z_l[r], &row.g, 1.0);
            }
            for i in 0..l {
                let gh = g_hat(self.mu[i]);
                for j in 0..4 {
                    let add = gh.transpose() * self.z_c[4 * i + j];
                    for t in 0..3 {
                        gtz[i][3 * j + t] += add[t];
                    }
                }
            }
            let mut gtz_norm = 0.0_f64;
            for i in 0..l {
                gtz_norm = gtz_norm.max(gtz[i].amax());
                self.rx[i] += gtz[i];
            }
            self.bx = gtz;
            self.g_times(&self.x, &mut gl, &mut gc);
            let mut gx_norm = 0.0_f64;
            let mut s_norm = 0.0_f64;
            let mut rz_norm = 0.0_f64;
            for r in 0..n_lin {
                gx_norm = gx_norm.max(gl[r].abs());
                s_norm = s_norm.max(self.s_l[r].abs());
                gl[r] += self.s_l[r] - self.lin[r].h;
                rz_norm = rz_norm.max(gl[r].abs());
            }
            for k in 0..4 * l {
                gx_norm = gx_norm.max(gc[k].amax());
                s_norm = s_norm.max(self.s_c[k].amax());
                gc[k] += self.s_c[k];
                rz_norm = rz_norm.max(gc[k].amax());
            }
            let rx_norm = self.rx.iter().fold(0.0_f64, |m, v| m.max(v.amax()));
            let mut gap = 0.0;
            for r in 0..n_lin {
                gap += self.s_l[r] * self.z_l[r];
            }
            for k in 0..4 * l {
                gap += self.s_c[k].dot(&self.z_c[k]);
            }
            let obj = self.objective();
            if !(gap.is_finite() && rx_norm.is_finite() && rz_norm.is_finite() && obj.is_finite()) {
                break;
            }
            let pres_ok = ry.amax() <= tol * b_norm.max(ax_norm).max(1.0)
                && rz_norm <= tol * h_norm.max(gx_norm).max(s_norm).max(1.0);
            let dres_ok = rx_norm <= tol * q_norm.max(px_norm).max(aty_norm).max(gtz_norm).max(1.0);
            if pres_ok && dres_ok && gap <= tol * obj.abs().max(1.0) {
                result = Some(iter);
                break;
            }
            let rt = DENSE_RELAXED_TOL.max(tol);
            relaxed = (ry.amax() <= rt * b_norm.max(ax_norm).max(1.0)
                && rz_norm <= rt * h_norm.max(gx_norm).max(s_norm).max(1.0)
                && rx_norm <= rt * q_norm.max(px_norm).max(aty_norm).max(gtz_norm).max(1.0)
                && gap <= rt * obj.abs().max(1.0))
            .then_some(iter);
            let mu = gap / degree;
            // Nesterov–Todd scaling.
            for r in 0..n_lin {
                let (s, z) = (self.s_l[r], self.z_l[r]);
                self.w_l[r] = (s / z).sqrt();
                self.lam_l[r] = (s * z).sqrt();
            }
            let mut failed = false;
            for k in 0..4 * l {
                let (s, z) = (self.s_c[k], self.z_c[k]);
                let (sd, zd) = (soc_det(&s), soc_det(&z));
                if !(sd > 0.0 && zd > 0.0) {
                    failed = true;
                    break;
                }
                let sb = s / sd.sqrt();
                let zb = z / zd.sqrt();
                let gamma = ((1.0 + sb.dot(&zb)) / 2.0).sqrt();
                let wb = Vector3::new(sb[0] + zb[0], sb[1] - zb[1], sb[2] - zb[2]) / (2.0 * gamma);
                let (w, wi) = nt_scaling(&wb, (sd / zd).sqrt().sqrt());
                self.w_c[k] = w;
                self.wi_c[k] = wi;
                self.lam_c[k] = w * z;
            }
            if failed {
                break;
            }
            if !self.factor() {
                break;
            }
            // Affine (predictor): d_s = −λ∘λ, so λ ⋄ d_s = −λ and bz = −rz + s.
            for i in 0..l {
                self.bx[i] = -self.rx[i];
            }
            for r in 0..n_lin {
                self.bz_l[r] = -gl[r] + self.s_l[r];
            }
            for k in 0..4 * l {
                self.bz_c[k] = -gc[k] + self.s_c[k];
            }
            let _ = self.solve_refined(&-ry);
            // Δs = −r_z − G Δx (the primal row exactly; equal to W(λ⋄d_s − W Δz) in exact
            // arithmetic, without the cancellation of W² Δz for inactive rows); the scaled
            // parts W⁻¹Δs and WΔz feed the corrector.
            self.delta_s(&gl, &gc);
            for r in 0..n_lin {
                self.az_l[r] = self.dzt_l[r];
                self.as_l[r] = self.ds_l[r] / self.w_l[r];
            }
            for k in 0..4 * l {
                self.az_c[k] = self.dzt_c[k];
                self.as_c[k] = self.wi_c[k] * self.ds_c[k];
            }
            let mut alpha = lin_step(&self.s_l, &self.ds_l, 1.0);
            alpha = lin_step(&self.z_l, &self.dz_l, alpha);
            for k in 0..4 * l {
                alpha = soc_step(&self.s_c[k], &self.ds_c[k], alpha);
                alpha = soc_step(&self.z_c[k], &self.dz_c[k], alpha);
            }
            let mut gap_aff = 0.0;
            for r in 0..n_lin {
                gap_aff +=
                    (self.s_l[r] + alpha * self.ds_l[r]) * (self.z_l[r] + alpha * self.dz_l[r]);
            }
            for k in 0..4 * l {
                gap_aff +=
                    (self.s_c[k] + self.ds_c[k] * alpha).dot(&(self.z_c[k] + self.dz_c[k] * alpha));
            }
            let sigma = (gap_aff.max(0.0) / gap).powi(3).min(1.0);
            // Combined: d_s = −λ∘λ + σμe − (W⁻¹Δs_a)∘(WΔz_a); v = λ ⋄ d_s; bz = −rz − W v.
            for r in 0..n_lin {
                let lam = self.lam_l[r];
                let ds = -lam * lam + sigma * mu - self.as_l[r] * self.az_l[r];
                let v = ds / lam;
                self.as_l[r] = v; // keep v for Δs
                self.bz_l[r] = -gl[r] - self.w_l[r] * v;
            }
            for k in 0..4 * l {
                let lam = self.lam_c[k];
                let mut ds = -jordan(&lam, &lam) - jordan(&self.as_c[k], &self.az_c[k]);
                ds[0] += sigma * mu;
                let v = jordan_div(&lam, &ds);
                self.as_c[k] = v;
                self.bz_c[k] = -gc[k] - self.w_c[k] * v;
            }
            for i in 0..l {
                self.bx[i] = -self.rx[i];
            }
            let dy = self.solve_refined(&-ry);
            self.delta_s(&gl, &gc);
            let mut amax = lin_step(&self.s_l, &self.ds_l, f64::INFINITY);
            amax = lin_step(&self.z_l, &self.dz_l, amax);
            for k in 0..4 * l {
                amax = soc_step(&self.s_c[k], &self.ds_c[k], amax);
                amax = soc_step(&self.z_c[k], &self.dz_c[k], amax);
            }
            let step = (0.99 * amax).min(1.0);
            if step.is_nan() || step <= 1e-10 {
                break;
            }
            for i in 0..l {
                self.x[i].axpy(step, &self.dx[i], 1.0);
            }
            self.y += dy * step;
            for r in 0..n_lin {
                self.s_l[r] += step * self.ds_l[r];
                self.z_l[r] += step * self.dz_l[r];
            }
            for k in 0..4 * l {
                self.s_c[k] += self.ds_c[k] * step;
                self.z_c[k] += self.dz_c[k] * step;
            }
        }
        self.rz_l = gl;
        self.rz_c = gc;
        result.or(relaxed)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nt_scaling_and_jordan_algebra() {
        let s = Vector3::new(2.0, 0.5, -0.3);
        let z = Vector3::new(1.5, -0.2, 0.9);
        let (sd, zd) = (soc_det(&s), soc_det(&z));
        let sb = s / sd.sqrt();
        let zb = z / zd.sqrt();
        let gamma = ((1.0 + sb.dot(&zb)) / 2.0).sqrt();
        let wb = Vector3::new(sb[0] + zb[0], sb[1] - zb[1], sb[2] - zb[2]) / (2.0 * gamma);
        let (w, wi) = nt_scaling(&wb, (sd / zd).sqrt().sqrt());
        assert!((w * wi - Matrix3::identity()).amax() < 1e-12);
        assert!((w * z - wi * s).amax() < 1e-12);
        let d = Vector3::new(0.3, 1.0, -2.0);
        let x = jordan_div(&s, &d);
        assert!((jordan(&s, &x) - d).amax() < 1e-12);
        let a = soc_step(&s, &d, 10.0);
        let e = s + d * a;
        assert!(soc_det(&e).abs() < 1e-9 && e[0] > 0.0, "{a} {e}");
    }
}
