//! A small dense primal active-set QP solver for convex (positive **semi**definite) problems,
//! the exact back-end of the coupled load distribution ([`crate::CoupledSolver`]):
//!
//! `min ½ xᵀHx + cᵀx  s.t.  a_iᵀx = b_i (i ∈ E),  a_iᵀx ≤ b_i (i ∈ I)`.
//!
//! # Method (null-space primal active set, Nocedal–Wright §16.5, with semidefinite H)
//! From a feasible x and a working set W of linearly independent constraints tight at x:
//!
//! 1. Orthonormal bases by twice-iterated Gram–Schmidt: `A_Wᵀ = Y R` (Y: n × |W|, R upper
//!    triangular) and Z (n × (n − |W|)) spanning `null(A_W)`, completed from the unit vectors
//!    with the largest residual (pivoted). A working constraint dependent on the others (only
//!    possible for a warm-start guess) is dropped.
//! 2. Reduced Hessian `ZᵀHZ = V Λ Vᵀ` (cyclic Jacobi, exact to rounding for these sizes) and
//!    reduced gradient `w = Vᵀ Zᵀ g`, `g = Hx + c`. Eigenvalues `≤ 1e-12 ‖H‖_∞` count as zero.
//!    * If `w` has a component on the zero eigenvalues (beyond `1e-13 ‖g‖`), the cost is linear
//!      and decreasing along `p = −Z V₀ w₀`: step along it to the first blocking constraint
//!      (there is one: the caller's constraints bound the feasible set).
//!    * Otherwise the Newton step `p = −Z V Λ⁺ w` to the minimiser on the working face, shortened
//!      to the first blocking constraint.
//! 3. A blocking constraint joins W. At a face minimiser, the multipliers `R μ = −Yᵀ g` (so that
//!    `g + A_Wᵀ μ = 0`) decide: all inequality multipliers `≥ −1e-12 · scale` is optimal (KKT),
//!    else the most negative leaves W.
//!
//! The phase 1 (a feasible start) is the caller's: it solves the same kind of problem (an LP,
//! H = 0) with one extra variable relaxing the hard rows. Every buffer is a `Vec` that grows to the
//! largest size seen and is reused: no allocation after warm-up.

/// Problem data (dense): `h` n × n column-major, `a` m × n row-major, `equality[i]` marks the
/// equality rows. Rows should be scaled to unit norm (the tolerances are absolute in x units).
#[derive(Debug, Clone, Default)]
pub(crate) struct DenseQp {
    pub(crate) n: usize,
    pub(crate) h: Vec<f64>,
    pub(crate) c: Vec<f64>,
    pub(crate) a: Vec<f64>,
    pub(crate) b: Vec<f64>,
    pub(crate) equality: Vec<bool>,
}

impl DenseQp {
    /// Clear to n variables and no constraint, H = 0, c = 0 (keeps capacity).
    pub(crate) fn reset(&mut self, n: usize) {
        self.n = n;
        self.h.clear();
        self.h.resize(n * n, 0.0);
        self.c.clear();
        self.c.resize(n, 0.0);
        self.a.clear();
        self.b.clear();
        self.equality.clear();
    }

    /// Number of constraints m.
    pub(crate) fn rows(&self) -> usize {
        self.b.len()
    }

    /// Append a constraint row `coefficients · x (= or ≤) rhs`; returns its index.
    pub(crate) fn push_row(
        &mut self,
        coefficients: impl IntoIterator<Item = f64>,
        rhs: f64,
        equality: bool,
    ) -> usize {
        let start = self.a.len();
        self.a.extend(coefficients);
        debug_assert_eq!(self.a.len() - start, self.n);
        self.b.push(rhs);
        self.equality.push(equality);
        self.b.len() - 1
    }

    pub(crate) fn row(&self, i: usize) -> &[f64] {
        &self.a[i * self.n..(i + 1) * self.n]
    }

    /// `a_iᵀx − b_i` (≤ 0 when satisfied).
    pub(crate) fn residual(&self, i: usize, x: &[f64]) -> f64 {
        dot(self.row(i), x) - self.b[i]
    }
}

#[inline]
fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// Outcome of [`ActiveSet::solve`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum QpStop {
    /// KKT point reached; [`ActiveSet::x`], `working` and `multipliers` hold it.
    Optimal,
    /// Iteration limit (cycling) or an unbounded direction (a caller error).
    Stalled,
}

/// The solver state and reusable workspace (module docs).
#[derive(Debug, Clone, Default)]
pub(crate) struct ActiveSet {
    /// The iterate (n).
    pub(crate) x: Vec<f64>,
    /// The working set (constraint indices).
    pub(crate) working: Vec<usize>,
    /// Multipliers of the working set at the optimum, `g + Σ μ_w a_w = 0` (≥ 0 for inequalities).
    pub(crate) multipliers: Vec<f64>,
    /// Iterations of the last solve.
    pub(crate) iterations: usize,
    /// |W| after the factorisation of [`Self::try_face`].
    face_rank: usize,
    y: Vec<f64>,
    r: Vec<f64>,
    z: Vec<f64>,
    hz: Vec<f64>,
    zhz: Vec<f64>,
    evec: Vec<f64>,
    eval: Vec<f64>,
    g: Vec<f64>,
    p: Vec<f64>,
    w: Vec<f64>,
    in_working: Vec<bool>,
}

/// Relative tolerance on the independence of a working constraint (Gram–Schmidt residual).
const DEPENDENCE_TOL: f64 = 1e-10;
/// Eigenvalues of the reduced Hessian below this times ‖H‖_∞ are zero curvature.
const CURVATURE_TOL: f64 = 1e-12;
/// A reduced gradient component on zero curvature beyond this times ‖g‖ is a descent direction.
const NULL_GRADIENT_TOL: f64 = 1e-13;
/// Inequality multipliers down to −this × the gradient scale count as non-negative.
const MULTIPLIER_TOL: f64 = 1e-12;

impl ActiveSet {
    fn resize(&mut self, n: usize, m: usize) {
        for v in [
            &mut self.y,
            &mut self.r,
            &mut self.z,
            &mut self.hz,
            &mut self.zhz,
            &mut self.evec,
        ] {
            v.clear();
            v.resize(n * n, 0.0);
        }
        for v in [&mut self.eval, &mut self.g, &mut self.p, &mut self.w] {
            v.clear();
            v.resize(n, 0.0);
        }
        self.x.resize(n, 0.0);
        self.in_working.clear();
        self.in_working.resize(m, false);
    }

    /// Bases of the working set (module docs, step 1); returns |W| after dropping dependent rows.
    fn factor(&mut self, qp: &DenseQp) -> usize {
        let n = qp.n;
        let mut k = 0;
        let mut idx = 0;
        while idx < self.working.len() {
            let ci = self.working[idx];
            let row = qp.row(ci);
            let norm0 = row.iter().map(|v| v * v).sum::<f64>().sqrt();
            let (done, rest) = self.y.split_at_mut(k * n);
            let v = &mut rest[..n];
            v.copy_from_slice(row);
            for j in 0..k {
                self.r[j + k * n] = 0.0;
            }
            for _ in 0..2 {
                for j in 0..k {
                    let yj = &done[j * n..(j + 1) * n];
                    let t = dot(yj, v);
                    for (vi, &yi) in v.iter_mut().zip(yj) {
                        *vi -= t * yi;
                    }
                    self.r[j + k * n] += t;
                }
            }
            let norm = v.iter().map(|x| x * x).sum::<f64>().sqrt();
            if norm <= DEPENDENCE_TOL * norm0 || norm.is_nan() {
                self.working.remove(idx);
                continue;
            }
            v.iter_mut().for_each(|x| *x /= norm);
            self.r[k + k * n] = norm;
            k += 1;
            idx += 1;
        }
        // Z: complete [Y Z] to an orthonormal basis, pivoting on the unit vectors.
        let d = n - k;
        for col in 0..d {
            let (mut best, mut best_res) = (0, -1.0);
            for i in 0..n {
                let mut res = 1.0;
                for j in 0..k {
                    res -= self.y[i + j * n].powi(2);
                }
                for j in 0..col {
                    res -= self.z[i + j * n].powi(2);
                }
                if res > best_res {
                    (best, best_res) = (i, res);
                }
            }
            let (done, rest) = self.z.split_at_mut(col * n);
            let v = &mut rest[..n];
            v.iter_mut().for_each(|x| *x = 0.0);
            v[best] = 1.0;
            for _ in 0..2 {
                for j in 0..k {
                    let yj = &self.y[j * n..(j + 1) * n];
                    let t = dot(yj, v);
                    v.iter_mut().zip(yj).for_each(|(vi, &yi)| *vi -= t * yi);
                }
                for j in 0..col {
                    let zj = &done[j * n..(j + 1) * n];
                    let t = dot(zj, v);
                    v.iter_mut().zip(zj).for_each(|(vi, &zi)| *vi -= t * zi);
                }
            }
            let norm = v.iter().map(|x| x * x).sum::<f64>().sqrt();
            v.iter_mut().for_each(|x| *x /= norm);
        }
        k
    }

    fn gradient(&mut self, qp: &DenseQp) {
        let n = qp.n;
        for i in 0..n {
            let mut s = qp.c[i];
            for j in 0..n {
                s += qp.h[i + j * n] * self.x[j];
            }
            self.g[i] = s;
        }
    }

    /// The step p (step 2 of the module docs) for |W| = k; returns true for a zero-curvature
    /// descent direction (unbounded step), false for the Newton step.
    fn step(&mut self, qp: &DenseQp, k: usize, h_norm: f64) -> bool {
        let n = qp.n;
        let d = n - k;
        self.p.iter_mut().for_each(|v| *v = 0.0);
        if d == 0 {
            return false;
        }
        // HZ, ZᵀHZ, Zᵀg.
        for c in 0..d {
            for i in 0..n {
                let mut s = 0.0;
                for j in 0..n {
                    s += qp.h[i + j * n] * self.z[j + c * n];
                }
                self.hz[i + c * n] = s;
            }
        }
        for c in 0..d {
            for r in 0..d {
                self.zhz[r + c * d] =
                    dot(&self.z[r * n..(r + 1) * n], &self.hz[c * n..(c + 1) * n]);
            }
            self.w[c] = dot(&self.z[c * n..(c + 1) * n], &self.g);
        }
        // Symmetrise (rounding) and diagonalise.
        for c in 0..d {
            for r in 0..c {
                let s = 0.5 * (self.zhz[r + c * d] + self.zhz[c + r * d]);
                self.zhz[r + c * d] = s;
                self.zhz[c + r * d] = s;
            }
        }
        jacobi(&mut self.zhz[..d * d], &mut self.evec[..d * d], d);
        for i in 0..d {
            self.eval[i] = self.zhz[i + i * d];
        }
        // w ← Vᵀ Zᵀ g (in the eigenbasis), kept in `r`'s spare tail? use hz column 0 as scratch.
        let curv_tol = CURVATURE_TOL * h_norm;
        let g_norm = self.g.iter().map(|v| v * v).sum::<f64>().sqrt();
        let mut null2 = 0.0;
        for i in 0..d {
            let wi = dot(&self.evec[i * d..(i + 1) * d], &self.w[..d]);
            self.hz[i] = wi;
            if self.eval[i] <= curv_tol {
                null2 += wi * wi;
            }
        }
        let descent = null2.sqrt() > NULL_GRADIENT_TOL * g_norm;
        // s = −Σ coef_i v_i in the reduced space, then p = Z s.
        for i in 0..d {
            let wi = self.hz[i];
            let coef = match (descent, self.eval[i] <= curv_tol) {
                (true, true) => wi,
                (true, false) | (false, true) => 0.0,
                (false, false) => wi / self.eval[i],
            };
            if coef == 0.0 {
                continue;
            }
            for c in 0..d {
                let sc = -coef * self.evec[c + i * d];
                for (pj, &zj) in self.p.iter_mut().zip(&self.z[c * n..(c + 1) * n]) {
                    *pj += sc * zj;
                }
            }
        }
        descent
    }

    /// Multipliers `R μ = −Yᵀ g` of the working set (k rows).
    fn multipliers(&mut self, n: usize, k: usize) {
        self.multipliers.clear();
        self.multipliers.resize(k, 0.0);
        for i in (0..k).rev() {
            let mut s = -dot(&self.y[i * n..(i + 1) * n], &self.g);
            for j in (i + 1)..k {
                s -= self.r[i + j * n] * self.multipliers[j];
            }
            self.multipliers[i] = s / self.r[i + i * n];
        }
    }

    /// Minimise from `self.x` (feasible) and `self.working` (tight at x), at most `max_iter`
    /// iterations.
    pub(crate) fn solve(&mut self, qp: &DenseQp, max_iter: usize) -> QpStop {
        let (n, m) = (qp.n, qp.rows());
        self.resize(n, m);
        let h_norm = (0..n)
            .map(|i| (0..n).map(|j| qp.h[i + j * n].abs()).sum::<f64>())
            .fold(0.0, f64::max);
        let c_norm = qp.c.iter().fold(0.0_f64, |a, v| a.max(v.abs()));
        self.iterations = 0;
        while self.iterations < max_iter {
            self.iterations += 1;
            let k = self.factor(qp);
            self.in_working.iter_mut().for_each(|v| *v = false);
            for &w in &self.working {
                self.in_working[w] = true;
            }
            self.gradient(qp);
            let descent = self.step(qp, k, h_norm);
            // Ratio test.
            let p_norm = self.p.iter().map(|v| v * v).sum::<f64>().sqrt();
            let mut t = if descent { f64::INFINITY } else { 1.0 };
            let mut blocking = None;
            if p_norm > 0.0 {
                for i in 0..m {
                    if qp.equality[i] || self.in_working[i] {
                        continue;
                    }
                    let row = qp.row(i);
                    let ap = dot(row, &self.p);
                    if ap > 1e-14 * p_norm {
                        let slack = (qp.b[i] - dot(row, &self.x)).max(0.0);
                        let ti = slack / ap;
                        if ti < t {
                            t = ti;
                            blocking = Some(i);
                        }
                    }
                }
            }
            if !t.is_finite() {
                return QpStop::Stalled;
            }
            if t > 0.0 {
                for (xi, &pi) in self.x.iter_mut().zip(&self.p) {
                    *xi += t * pi;
                }
            }
            if let Some(i) = blocking {
                self.working.push(i);
                continue;
            }
            // At the minimiser of the working face: check the multipliers.
            self.gradient(qp);
            self.multipliers(n, k);
            let x_norm = self.x.iter().fold(0.0_f64, |a, v| a.max(v.abs()));
            let g_inf = self.g.iter().fold(0.0_f64, |a, v| a.max(v.abs()));
            let scale = g_inf
                .max(c_norm)
                .max(h_norm * x_norm)
                .max(f64::MIN_POSITIVE);
            let mut worst = None;
            let mut worst_mu = -MULTIPLIER_TOL * scale;
            for (idx, (&ci, &mu)) in self.working.iter().zip(&self.multipliers).enumerate() {
                if !qp.equality[ci] && mu < worst_mu {
                    worst_mu = mu;
                    worst = Some(idx);
                }
            }
            match worst {
                None => return QpStop::Optimal,
                Some(idx) => {
                    self.working.remove(idx);
                }
            }
        }
        QpStop::Stalled
    }

    /// After a successful [`Self::try_face`]: true if its face minimiser is already optimal (all
    /// inequality multipliers non-negative, as in [`Self::solve`]), with the multipliers set, so
    /// that the common per-tick case (same active set as the previous tick) needs one
    /// factorisation.
    pub(crate) fn face_is_optimal(&mut self, qp: &DenseQp) -> bool {
        let n = qp.n;
        let k = self.face_rank;
        if k != self.working.len() {
            return false;
        }
        self.gradient(qp);
        self.multipliers(n, k);
        let h_norm = (0..n)
            .map(|i| (0..n).map(|j| qp.h[i + j * n].abs()).sum::<f64>())
            .fold(0.0, f64::max);
        let c_norm = qp.c.iter().fold(0.0_f64, |a, v| a.max(v.abs()));
        let x_norm = self.x.iter().fold(0.0_f64, |a, v| a.max(v.abs()));
        let g_inf = self.g.iter().fold(0.0_f64, |a, v| a.max(v.abs()));
        let scale = g_inf
            .max(c_norm)
            .max(h_norm * x_norm)
            .max(f64::MIN_POSITIVE);
        self.iterations = 1;
        self.working
            .iter()
            .zip(&self.multipliers)
            .all(|(&ci, &mu)| qp.equality[ci] || mu >= -MULTIPLIER_TOL * scale)
    }

    /// Warm start: the minimiser on the face of `self.working` (the previous optimum's working
    /// set), if it is a strict face minimiser (no zero-curvature descent) and feasible within
    /// `feas_tol`; on success `self.x` and `self.working` are set for [`Self::solve`].
    pub(crate) fn try_face(&mut self, qp: &DenseQp, feas_tol: f64) -> bool {
        let (n, m) = (qp.n, qp.rows());
        self.resize(n, m);
        let k = self.factor(qp);
        // Minimum-norm point of the face: x = Y R⁻ᵀ b_W (forward substitution Rᵀ s = b_W).
        let mut s_buf = std::mem::take(&mut self.w);
        for i in 0..k {
            let mut s = qp.b[self.working[i]];
            for (j, &sj) in s_buf.iter().enumerate().take(i) {
                s -= self.r[j + i * n] * sj;
            }
            s_buf[i] = s / self.r[i + i * n];
        }
        self.x.iter_mut().for_each(|v| *v = 0.0);
        for (i, &si) in s_buf.iter().enumerate().take(k) {
            for (xj, &yj) in self.x.iter_mut().zip(&self.y[i * n..(i + 1) * n]) {
                *xj += si * yj;
            }
        }
        self.w = s_buf;
        let h_norm = (0..n)
            .map(|i| (0..n).map(|j| qp.h[i + j * n].abs()).sum::<f64>())
            .fold(0.0, f64::max);
        self.gradient(qp);
        if self.step(qp, k, h_norm) {
            return false;
        }
        for (xi, &pi) in self.x.iter_mut().zip(&self.p) {
            *xi += pi;
        }
        self.face_rank = k;
        (0..m).all(|i| {
            let r = qp.residual(i, &self.x);
            if qp.equality[i] {
                r.abs() <= feas_tol
            } else {
                r <= feas_tol
            }
        })
    }
}

/// Cyclic Jacobi eigenvalue iteration on the symmetric d × d column-major `a` (overwritten: its
/// diagonal ends as the eigenvalues), accumulating the eigenvectors as the columns of `v`.
fn jacobi(a: &mut [f64], v: &mut [f64], d: usize) {
    v.iter_mut().for_each(|x| *x = 0.0);
    for i in 0..d {
        v[i + i * d] = 1.0;
    }
    for _sweep in 0..64 {
        let mut off = 0.0;
        let mut diag = 0.0;
        for c in 0..d {
            for r in 0..d {
                if r == c {
                    diag += a[r + c * d] * a[r + c * d];
                } else {
                    off += a[r + c * d] * a[r + c * d];
                }
            }
        }
        if off == 0.0 || off <= 1e-32 * diag {
            break;
        }
        for p in 0..d {
            for q in (p + 1)..d {
                let apq = a[p + q * d];
                if apq == 0.0 {
                    continue;
                }
                let theta = (a[q + q * d] - a[p + p * d]) / (2.0 * apq);
                let t = if theta.abs() > 1e150 {
                    0.5 / theta
                } else {
                    theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt())
                };
                let c = 1.0 / (t * t + 1.0).sqrt();
                let s = t * c;
                // A ← Jᵀ A J with J the rotation in the (p, q) plane.
                for k in 0..d {
                    let akp = a[k + p * d];
                    let akq = a[k + q * d];
                    a[k + p * d] = c * akp - s * akq;
                    a[k + q * d] = s * akp + c * akq;
                }
                for k in 0..d {
                    let apk = a[p + k * d];
                    let aqk = a[q + k * d];
                    a[p + k * d] = c * apk - s * aqk;
                    a[q + k * d] = s * apk + c * aqk;
                }
                for k in 0..d {
                    let vkp = v[k + p * d];
                    let vkq = v[k + q * d];
                    v[k + p * d] = c * vkp - s * vkq;
                    v[k + q * d] = s * vkp + c * vkq;
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Box-constrained 2-D QP with a known optimum: min (x−2)² + (y−0.5)² on [0,1]², x + y free.
    #[test]
    fn box_qp_reaches_the_clamped_minimiser() {
        let mut qp = DenseQp::default();
        qp.reset(2);
        qp.h.copy_from_slice(&[2.0, 0.0, 0.0, 2.0]);
        qp.c.copy_from_slice(&[-4.0, -1.0]);
        for i in 0..2 {
            let mut e = [0.0; 2];
            e[i] = 1.0;
            qp.push_row(e, 1.0, false);
            e[i] = -1.0;
            qp.push_row(e, 0.0, false);
        }
        let mut s = ActiveSet {
            x: vec![0.0, 0.0],
            working: vec![1, 3],
            ..Default::default()
        };
        assert_eq!(s.solve(&qp, 50), QpStop::Optimal);
        // Exact to rounding: the optimum (1, 0.5) is reached by one Newton step on a face.
        assert!(
            (s.x[0] - 1.0).abs() < 1e-15 && (s.x[1] - 0.5).abs() < 1e-15,
            "{:?}",
            s.x
        );
    }

    /// An LP (H = 0) on the simplex: min x₀ − x₁ s.t. x₀ + x₁ = 1, x ≥ 0 → (0, 1).
    #[test]
    fn lp_on_the_simplex_goes_to_a_vertex() {
        let mut qp = DenseQp::default();
        qp.reset(2);
        qp.c.copy_from_slice(&[1.0, -1.0]);
        qp.push_row([1.0, 1.0], 1.0, true);
        qp.push_row([-1.0, 0.0], 0.0, false);
        qp.push_row([0.0, -1.0], 0.0, false);
        let mut s = ActiveSet {
            x: vec![0.5, 0.5],
            working: vec![0],
            ..Default::default()
        };
        assert_eq!(s.solve(&qp, 50), QpStop::Optimal);
        // One step along the unit direction (−1, 1)/√2: x exact to an ulp or two.
        assert!(
            s.x[0].abs() < 1e-15 && (s.x[1] - 1.0).abs() < 1e-15,
            "{:?}",
            s.x
        );
    }

    /// Jacobi diagonalises a symmetric 3 × 3 matrix: A V = V Λ to 1e-14 (entries O(1), the
    /// iteration stops at off-diagonal mass 1e-32 relative).
    #[test]
    fn jacobi_diagonalises() {
        let m = [4.0, 1.0, -2.0, 1.0, 3.0, 0.5, -2.0, 0.5, 1.0];
        let mut a = m;
        let mut v = [0.0; 9];
        jacobi(&mut a, &mut v, 3);
        for i in 0..3 {
            for r in 0..3 {
                let av: f64 = (0..3).map(|k| m[r + k * 3] * v[k + i * 3]).sum();
                assert!((av - a[i + i * 3] * v[r + i * 3]).abs() < 1e-14);
            }
        }
    }
}
