//! Grasp matrix, kernel, predicates and the two internal-force projectors, checked against
//! independent oracles: the direct sum of forces and moments (r × f with nalgebra's cross
//! product), an analytic basis of ker G for rigid grasps, constrained least squares over
//! that basis, and hand-derived closed forms.
//!
//! Tolerances (reasons beside each): offsets up to 2√3 m and wrench entries up to 10 give G
//! entries ≤ 3.5 and O(10–100) products; G's bases come from a Jacobi SVD accurate to ~1e-15
//! relative, so the Euclidean identities hold to ~1e-13 and are checked to 1e-10; the
//! stiffness-weighted ones involve a Cholesky of G K Gᵀ (K up to 1e3 with blocks of condition up
//! to ~10), checked to 1e-9 of their scale; oracles that solve normal equations lose a further
//! ~cond digits, hence 1e-7 for the K⁻¹-weighted one.

use loadshare_solver::{
    GraspError, GraspMatrix, InternalForceProjector, InternalMetric, internal_force_report,
    wrench_transfer, wrench_transfer_inverse,
};
use nalgebra::{DMatrix, DVector, Vector3, Vector6};
use proptest::prelude::*;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

fn cfg() -> ProptestConfig {
    ProptestConfig::with_cases(256)
}

fn rand_vec3(rng: &mut StdRng, s: f64) -> Vector3<f64> {
    Vector3::new(
        rng.random_range(-s..s),
        rng.random_range(-s..s),
        rng.random_range(-s..s),
    )
}

fn rand_wrench(rng: &mut StdRng) -> Vector6<f64> {
    Vector6::from_fn(|_, _| rng.random_range(-10.0..10.0))
}

/// Random SPD matrix X Xᵀ + c I with block-diagonal structure of block size `blk`.
fn rand_block_spd(rng: &mut StdRng, n: usize, blk: usize) -> DMatrix<f64> {
    let mut k = DMatrix::zeros(n, n);
    for b in 0..n / blk {
        let x = DMatrix::from_fn(blk, blk, |_, _| rng.random_range(-1.0..1.0));
        let kb = &x * x.transpose() + DMatrix::identity(blk, blk) * rng.random_range(0.2..2.0);
        k.view_mut((b * blk, b * blk), (blk, blk)).copy_from(&kb);
    }
    k * rng.random_range(1.0..1000.0)
}

fn stack(ws: &[Vector6<f64>]) -> DVector<f64> {
    DVector::from_iterator(ws.len() * 6, ws.iter().flat_map(|w| w.iter().cloned()))
}

/// Analytic (non-orthonormal) basis of ker G for rigid grasps: for robot i ≥ 2 and unit
/// wrench e_k at the reference point, F_1 = R_1⁻¹ e_k, F_i = −R_i⁻¹ e_k (resultant e_k − e_k).
fn analytic_kernel(offsets: &[Vector3<f64>]) -> DMatrix<f64> {
    let l = offsets.len();
    let mut n = DMatrix::zeros(6 * l, 6 * (l - 1));
    let r1inv = wrench_transfer_inverse(&offsets[0]);
    for (i, ri) in offsets.iter().enumerate().skip(1) {
        let riinv = wrench_transfer_inverse(ri);
        for k in 0..6 {
            let col = 6 * (i - 1) + k;
            n.view_mut((0, col), (6, 1)).copy_from(&r1inv.column(k));
            n.view_mut((6 * i, col), (6, 1))
                .copy_from(&(-riinv.column(k)));
        }
    }
    n
}

/// argmin_{z ∈ im N} (x − z)ᵀ W (x − z) = N (Nᵀ W N)⁻¹ Nᵀ W x.
fn weighted_ls_projection(n: &DMatrix<f64>, w: &DMatrix<f64>, x: &DVector<f64>) -> DVector<f64> {
    let ntw = n.transpose() * w;
    let lhs = &ntw * n;
    let rhs = &ntw * x;
    n * lhs.cholesky().expect("N has full column rank").solve(&rhs)
}

fn rel_err(a: &DVector<f64>, b: &DVector<f64>) -> f64 {
    (a - b).norm() / (1.0 + b.norm())
}

proptest! {
    #![proptest_config(cfg())]

    /// G F equals the directly summed resultant [Σ f_i; Σ (m_i + r_i × f_i)], and a rigid
    /// grasp has rank 6, ker G of dimension 6(l − 1) with an orthonormal basis annihilated by
    /// G, and is never indeterminate.
    #[test]
    fn rigid_grasp_matrix_and_kernel(seed in any::<u64>(), l in 1usize..6) {
        let mut rng = StdRng::seed_from_u64(seed);
        let offsets: Vec<_> = (0..l).map(|_| rand_vec3(&mut rng, 2.0)).collect();
        let ws: Vec<_> = (0..l).map(|_| rand_wrench(&mut rng)).collect();
        let g = GraspMatrix::rigid(&offsets).unwrap();
        let res = g.resultant(stack(&ws).as_slice()).unwrap();
        let mut f = Vector3::zeros();
        let mut m = Vector3::zeros();
        for (r, w) in offsets.iter().zip(&ws) {
            let fi = Vector3::new(w[0], w[1], w[2]);
            f += fi;
            m += Vector3::new(w[3], w[4], w[5]) + r.cross(&fi);
        }
        let direct = Vector6::new(f.x, f.y, f.z, m.x, m.y, m.z);
        // Two summations of the same ≤ 5 products r × f of O(10) numbers: a few ulps.
        prop_assert!((res - direct).norm() <= 1e-12 * (1.0 + direct.norm()));
        prop_assert_eq!(g.rank(), 6);
        prop_assert!(!g.indeterminate());
        prop_assert_eq!(g.graspable(), l >= 2);
        let nb = g.kernel_basis();
        prop_assert_eq!(nb.ncols(), 6 * (l - 1));
        if l >= 2 {
            let gram = nb.transpose() * nb;
            // Jacobi-SVD basis, orthonormal to ~1e-15; G annihilates it to ~1e-14 ‖G‖: 1e-10 is loose.
            prop_assert!((gram - DMatrix::identity(nb.ncols(), nb.ncols())).amax() < 1e-10);
            prop_assert!((g.matrix() * nb).amax() < 1e-10);
        }
        prop_assert_eq!(g.left_kernel_basis().ncols(), 0);
    }

    /// The Euclidean projector is symmetric, idempotent, kills im Gᵀ, has image ker G, and
    /// equals least squares over the analytic kernel basis; Pythagoras ‖x‖² = ‖Px‖² + ‖G⁺Gx‖².
    #[test]
    fn euclidean_projector_properties(seed in any::<u64>(), l in 2usize..5) {
        let mut rng = StdRng::seed_from_u64(seed);
        let offsets: Vec<_> = (0..l).map(|_| rand_vec3(&mut rng, 2.0)).collect();
        let g = GraspMatrix::rigid(&offsets).unwrap();
        let p = InternalForceProjector::euclidean(&g);
        prop_assert_eq!(p.metric(), InternalMetric::Euclidean);
        let pm = p.matrix();
        // I − G⁺G from the SVD: symmetric, idempotent and exact on im Gᵀ to ~1e-14 (module docs).
        prop_assert!((&pm - pm.transpose()).amax() < 1e-10);
        prop_assert!((&pm * &pm - &pm).amax() < 1e-10);
        prop_assert!((g.matrix() * &pm).amax() < 1e-10);
        prop_assert!((&pm * g.matrix().transpose()).amax() < 1e-10);
        let x = stack(&(0..l).map(|_| rand_wrench(&mut rng)).collect::<Vec<_>>());
        let px = p.project(x.as_slice()).unwrap();
        let oracle = weighted_ls_projection(&analytic_kernel(&offsets), &DMatrix::identity(6 * l, 6 * l), &x);
        // Oracle: normal equations over the analytic kernel basis (condition ≤ ~1e3 for these
        // offsets), ~1e-12 relative; 1e-9 leaves margin. Pythagoras: the same three projections.
        prop_assert!(rel_err(&px, &oracle) < 1e-9, "P x {} vs oracle {}", px, oracle);
        let ext = g.pseudo_inverse_matrix() * (g.matrix() * &x);
        prop_assert!((x.norm_squared() - px.norm_squared() - ext.norm_squared()).abs() < 1e-9 * x.norm_squared());
        // The Euclidean metric norm is ‖·‖ itself, computed the same way: a few ulps.
        prop_assert!((p.metric_norm(px.as_slice()).unwrap() - px.norm()).abs() < 1e-12 * (1.0 + px.norm()));
    }

    /// The stiffness-weighted projector is idempotent, kills im(K Gᵀ), maps into ker G, is
    /// self-adjoint in the K⁻¹ metric (K⁻¹P symmetric), and equals K⁻¹-weighted least squares
    /// over the analytic kernel basis. For K = c I it equals the Euclidean projector.
    #[test]
    fn stiffness_projector_properties(seed in any::<u64>(), l in 2usize..5) {
        let mut rng = StdRng::seed_from_u64(seed);
        let offsets: Vec<_> = (0..l).map(|_| rand_vec3(&mut rng, 2.0)).collect();
        let g = GraspMatrix::rigid(&offsets).unwrap();
        let n = 6 * l;
        let k = rand_block_spd(&mut rng, n, 6);
        let p = InternalForceProjector::stiffness_weighted(&g, &k).unwrap();
        prop_assert_eq!(p.metric(), InternalMetric::StiffnessWeighted);
        let pm = p.matrix();
        let scale = pm.amax().max(1.0);
        // Oblique P_K = I − K Gᵀ(G K Gᵀ)⁻¹G via Cholesky (cond(G K Gᵀ) ≤ ~1e4): ~1e-12 of its scale,
        // checked to 1e-9 (and relative to ‖K‖ where K multiplies in).
        prop_assert!((&pm * &pm - &pm).amax() < 1e-9 * scale);
        prop_assert!((g.matrix() * &pm).amax() < 1e-9 * scale);
        prop_assert!((&pm * &k * g.matrix().transpose()).amax() < 1e-9 * k.amax() * scale);
        let kinv = k.clone().cholesky().unwrap().inverse();
        let kp = &kinv * &pm;
        // K⁻¹ P_K symmetric: K⁻¹ from Cholesky, the same conditioning as above (the 1e-12 floor only
        // guards a zero matrix).
        prop_assert!((&kp - kp.transpose()).amax() < 1e-9 * kp.amax().max(1e-12));
        let x = stack(&(0..l).map(|_| rand_wrench(&mut rng)).collect::<Vec<_>>());
        let px = p.project(x.as_slice()).unwrap();
        let oracle = weighted_ls_projection(&analytic_kernel(&offsets), &kinv, &x);
        // K⁻¹-weighted normal equations over the kernel basis: cond(NᵀK⁻¹N) up to ~1e5 here, hence
        // 1e-7 relative.
        prop_assert!(rel_err(&px, &oracle) < 1e-7, "P_K x {} vs oracle {}", px, oracle);
        let energy = px.dot(&(&kinv * &px)).sqrt();
        // √(xᵀK⁻¹x) by the projector's Cholesky against the explicit K⁻¹: conditioning of K only.
        prop_assert!((p.metric_norm(px.as_slice()).unwrap() - energy).abs() < 1e-9 * (1.0 + energy));
        // K = c I: both definitions agree.
        let c = rng.random_range(0.1..100.0);
        let pc = InternalForceProjector::stiffness_weighted(&g, &(DMatrix::identity(n, n) * c)).unwrap();
        // K = c I: Cholesky route against the SVD route, entries ≤ 1: 1e-9 absolute.
        prop_assert!((pc.matrix() - InternalForceProjector::euclidean(&g).matrix()).amax() < 1e-9);
    }

    /// The allocation-free paths equal the explicit matrix.
    #[test]
    fn project_into_matches_matrix(seed in any::<u64>(), l in 1usize..5, weighted in any::<bool>()) {
        let mut rng = StdRng::seed_from_u64(seed);
        let offsets: Vec<_> = (0..l).map(|_| rand_vec3(&mut rng, 2.0)).collect();
        let g = GraspMatrix::rigid(&offsets).unwrap();
        let p = if weighted {
            InternalForceProjector::stiffness_weighted(&g, &rand_block_spd(&mut rng, 6 * l, 6)).unwrap()
        } else {
            InternalForceProjector::euclidean(&g)
        };
        let ws: Vec<_> = (0..l).map(|_| rand_wrench(&mut rng)).collect();
        let x = stack(&ws);
        let expect = p.matrix() * &x;
        let mut out = vec![0.0; 6 * l];
        p.project_into(x.as_slice(), &mut out).unwrap();
        // Allocation-free path vs explicit matrix: the same products summed in another order.
        prop_assert!(rel_err(&DVector::from_vec(out), &expect) < 1e-10);
        let mut outw = vec![Vector6::zeros(); l];
        p.project_grip_wrenches_into(&ws, &mut outw).unwrap();
        prop_assert!(rel_err(&stack(&outw), &expect) < 1e-10);
    }

    /// Choi–Lee split with all offsets zero: the Euclidean internal part is exactly
    /// ((α_i − 1/l) F)_i (hand derivation: G = [I … I], G⁺ = Gᵀ/l), so it vanishes only for the
    /// equal split; Choi–Lee's own residual is zero.
    #[test]
    fn choi_lee_split_zero_offsets(seed in any::<u64>(), l in 2usize..6) {
        let mut rng = StdRng::seed_from_u64(seed);
        let mut alpha: Vec<f64> = (0..l).map(|_| rng.random_range(0.01..1.0)).collect();
        let s: f64 = alpha.iter().sum();
        alpha.iter_mut().for_each(|a| *a /= s);
        let f = rand_wrench(&mut rng);
        let offsets = vec![Vector3::zeros(); l];
        let ws: Vec<_> = alpha.iter().map(|a| f * *a).collect();
        let rep = internal_force_report(&offsets, &ws, None).unwrap();
        let expect: Vec<_> = alpha.iter().map(|a| f * (a - 1.0 / l as f64)).collect();
        // Zero offsets, closed form ((α_i − 1/l) F)_i: SVD projector accurate to ~1e-14; the
        // residual and resultant are sums of l ≤ 5 exact α-splits.
        prop_assert!(rel_err(&stack(&rep.euclidean.per_contact), &stack(&expect)) < 1e-10);
        let expect_norm = f.norm() * alpha.iter().map(|a| (a - 1.0 / l as f64).powi(2)).sum::<f64>().sqrt();
        prop_assert!((rep.euclidean.norm - expect_norm).abs() < 1e-10 * (1.0 + expect_norm));
        prop_assert!(rep.choi_lee_residual < 1e-10 * (1.0 + f.norm()));
        prop_assert!((rep.resultant - f).norm() < 1e-10 * (1.0 + f.norm()));
    }

    /// Choi–Lee split with offsets, F_i = R_i⁻¹ α_i F: the stiffness-weighted internal part
    /// vanishes for the block stiffness K_i = α_i R_i⁻¹ R_i⁻ᵀ (then F = K Gᵀ F ∈ im K Gᵀ), while
    /// the Euclidean part matches the least-squares oracle (and is generally non-zero).
    #[test]
    fn choi_lee_split_with_offsets(seed in any::<u64>(), l in 2usize..5) {
        let mut rng = StdRng::seed_from_u64(seed);
        let offsets: Vec<_> = (0..l).map(|_| rand_vec3(&mut rng, 1.5)).collect();
        let mut alpha: Vec<f64> = (0..l).map(|_| rng.random_range(0.05..1.0)).collect();
        let s: f64 = alpha.iter().sum();
        alpha.iter_mut().for_each(|a| *a /= s);
        let f = rand_wrench(&mut rng);
        let ws: Vec<_> = offsets.iter().zip(&alpha).map(|(r, a)| wrench_transfer_inverse(r) * f * *a).collect();
        let mut k = DMatrix::zeros(6 * l, 6 * l);
        for (i, (r, a)) in offsets.iter().zip(&alpha).enumerate() {
            let ri = wrench_transfer_inverse(r);
            k.view_mut((6 * i, 6 * i), (6, 6)).copy_from(&(ri * ri.transpose() * *a));
        }
        let rep = internal_force_report(&offsets, &ws, Some(&k)).unwrap();
        let sw = rep.stiffness_weighted.as_ref().unwrap();
        // K_i = α_i R_i⁻¹R_i⁻ᵀ with α_i ≥ 0.05/l: Cholesky of G K Gᵀ with condition up to ~1e4, so
        // ~1e-12 relative; checked to 1e-9 of ‖F‖; the least-squares oracle as in the Euclidean test.
        prop_assert!(sw.norm < 1e-9 * (1.0 + f.norm()), "stiffness-weighted internal {}", sw.norm);
        prop_assert!(rep.choi_lee_residual < 1e-9 * (1.0 + f.norm()));
        let x = stack(&ws);
        let oracle = weighted_ls_projection(&analytic_kernel(&offsets), &DMatrix::identity(6 * l, 6 * l), &x);
        prop_assert!(rel_err(&stack(&rep.euclidean.per_contact), &oracle) < 1e-9);
    }

    /// Point contacts: three or more non-collinear contacts give rank 6 and ker G of dimension
    /// 3l − 6; collinear contacts give rank 5, ker Gᵀ = rotation about the line.
    #[test]
    fn point_contact_grasps(seed in any::<u64>(), extra in 0usize..3) {
        let mut rng = StdRng::seed_from_u64(seed);
        // A non-degenerate triangle (side vectors far from parallel) plus extra points.
        let a = rand_vec3(&mut rng, 1.0);
        let u = rand_vec3(&mut rng, 1.0);
        let v = rand_vec3(&mut rng, 1.0);
        prop_assume!(u.cross(&v).norm() > 0.2 * u.norm() * v.norm() && u.norm() > 0.2 && v.norm() > 0.2);
        let mut pts = vec![a, a + u, a + v];
        for _ in 0..extra { pts.push(rand_vec3(&mut rng, 1.0)); }
        let g = GraspMatrix::point_contacts(&pts).unwrap();
        prop_assert_eq!(g.matrix().shape(), (6, 3 * pts.len()));
        prop_assert_eq!(g.rank(), 6);
        prop_assert!(!g.indeterminate());
        prop_assert_eq!(g.kernel_basis().ncols(), 3 * pts.len() - 6);
        // Jacobi-SVD kernel basis (as for rigid grasps).
        prop_assert!((g.matrix() * g.kernel_basis()).amax() < 1e-10);
        // Collinear contacts a + t_i u.
        let line: Vec<_> = (0..3 + extra).map(|i| a + u * (i as f64 - 1.3)).collect();
        let gl = GraspMatrix::point_contacts(&line).unwrap();
        prop_assert_eq!(gl.rank(), 5);
        prop_assert!(gl.indeterminate());
        let lk = gl.left_kernel_basis();
        prop_assert_eq!(lk.ncols(), 1);
        // ker Gᵀ = [v; ω] with contact velocities v + ω × r_i = 0 → ω ∥ u, v = −ω × a.
        let w = Vector3::new(lk[(3, 0)], lk[(4, 0)], lk[(5, 0)]);
        let vl = Vector3::new(lk[(0, 0)], lk[(1, 0)], lk[(2, 0)]);
        // ker Gᵀ of a rank-5 G: a singular vector of a (near-)repeated zero singular value, accurate
        // to ~ε/gap with the gap to σ_5 ≳ 1e-4 for these lines: 1e-8.
        prop_assert!(w.cross(&u).norm() < 1e-8 * u.norm());
        prop_assert!((vl + w.cross(&a)).norm() < 1e-8);
        let refused = matches!(
            InternalForceProjector::stiffness_weighted(&gl, &DMatrix::identity(3 * line.len(), 3 * line.len())),
            Err(GraspError::IndeterminateGrasp { rank: 5, rows: 6 })
        );
        prop_assert!(refused);
    }
}

/// Hand example: a bar of weight w held rigidly at r_1 = (−a, 0, 0) and r_2 = (a, 0, 0), object
/// resultant F = [0, 0, w, 0, 0, 0] (robots hold it up), Choi–Lee equal split α = (½, ½).
///
/// F_i = R_i⁻¹ F/2 = [f/2; −r_i × f/2] with r_1 × f = (0, a w, 0): F_1 = [0,0,w/2, 0,−aw/2,0],
/// F_2 = [0,0,w/2, 0,aw/2,0]. The minimum-norm split G⁺F: with f_1 = f/2 + δ, f_2 = f/2 − δ the
/// moment balance is m_1 + m_2 = 2a e_x × δ and the cost ½|f|² + 2|δ|² + |m_1|² + |m_2|² is
/// minimal at δ = 0, m_i = 0, i.e. G⁺F = [f/2, 0; f/2, 0]. Hence the Euclidean internal part of
/// the Choi–Lee split is the pair of opposite grip moments ∓(0, a w/2, 0) (they bend the bar),
/// of norm a w / √2, although Choi–Lee call the split internal-force free (h_i ∥ F).
#[test]
fn hand_example_bar_equal_split() {
    let (a, w) = (0.4, 30.0);
    let offsets = [Vector3::new(-a, 0.0, 0.0), Vector3::new(a, 0.0, 0.0)];
    let f = Vector6::new(0.0, 0.0, w, 0.0, 0.0, 0.0);
    let ws: Vec<_> = offsets
        .iter()
        .map(|r| wrench_transfer_inverse(r) * f * 0.5)
        .collect();
    // Hand example (a = 0.4, w = 30): closed-form transfers, a few roundings of O(10) numbers;
    // the projector's outputs to the SVD accuracy (1e-10 absolute for entries ≤ 15).
    assert!((ws[0] - Vector6::new(0.0, 0.0, 15.0, 0.0, -6.0, 0.0)).norm() < 1e-12);
    let rep = internal_force_report(&offsets, &ws, None).unwrap();
    assert!((rep.resultant - f).norm() < 1e-12);
    let e = &rep.euclidean.per_contact;
    assert!((e[0] - Vector6::new(0.0, 0.0, 0.0, 0.0, -6.0, 0.0)).norm() < 1e-10);
    assert!((e[1] - Vector6::new(0.0, 0.0, 0.0, 0.0, 6.0, 0.0)).norm() < 1e-10);
    assert!((rep.euclidean.norm - a * w / 2f64.sqrt()).abs() < 1e-10);
    assert!(rep.choi_lee_residual < 1e-12);
    // The minimum-norm split itself is not parallel: h_1 = R_1 [f/2; 0] has moment r_1 × f/2.
    let g = GraspMatrix::rigid(&offsets).unwrap();
    let min_norm = g.pseudo_inverse_matrix() * DVector::from_column_slice(f.as_slice());
    let mn: Vec<_> = (0..2)
        .map(|i| Vector6::from_iterator(min_norm.rows(6 * i, 6).iter().cloned()))
        .collect();
    assert!((mn[0] - Vector6::new(0.0, 0.0, 15.0, 0.0, 0.0, 0.0)).norm() < 1e-10);
    let rep2 = internal_force_report(&offsets, &mn, None).unwrap();
    assert!(rep2.euclidean.norm < 1e-10);
    // h_1 = (0,0,15, 0,−a·15... ) : r_1 × (0,0,15) = (0, 15a, 0); its part ⊥ F has norm 15a.
    assert!((rep2.choi_lee_residual - 15.0 * a).abs() < 1e-10);
    // With wrench_transfer: h_i = R_i F_i sums to F.
    let h: Vector6<f64> = offsets
        .iter()
        .zip(&mn)
        .map(|(r, x)| wrench_transfer(r) * x)
        .sum();
    assert!((h - f).norm() < 1e-10);
}

/// An explicit oblique example: two rigid grasps at ±(1, 0, 0) with K = diag(I₆, 10 I₆). Then
/// P_K is not symmetric (it is not the Euclidean projector), yet it is idempotent.
#[test]
fn stiffness_projector_is_oblique() {
    let offsets = [Vector3::new(-1.0, 0.0, 0.0), Vector3::new(1.0, 0.0, 0.0)];
    let g = GraspMatrix::rigid(&offsets).unwrap();
    let mut k = DMatrix::identity(12, 12);
    for i in 6..12 {
        k[(i, i)] = 10.0;
    }
    let p = InternalForceProjector::stiffness_weighted(&g, &k)
        .unwrap()
        .matrix();
    // Entries are ratios of small integers (1, 10, 11): a few roundings each.
    assert!((&p * &p - &p).amax() < 1e-12);
    assert!((&p - p.transpose()).amax() > 0.1);
    // Pure squeeze along the bar (in ker G) is left unchanged by both projectors.
    let s = DVector::from_vec(vec![
        1.0, 0.0, 0.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, 0.0, 0.0,
    ]);
    assert!((&p * &s - &s).norm() < 1e-12);
    let pe = InternalForceProjector::euclidean(&g).matrix();
    assert!((&pe * &s - &s).norm() < 1e-12);
    // A force pushed on one side only: x = (e_x, 0). Hand derivation with K_i = k_i I:
    // P_K x = k_2/(k_1 + k_2)·(e_x, −e_x) = (10/11)(e_x, −e_x), Euclidean gives ½(e_x, −e_x).
    let mut x = DVector::zeros(12);
    x[0] = 1.0;
    assert!((&p * &x - &s * (10.0 / 11.0)).norm() < 1e-12);
    assert!((&pe * &x - &s * 0.5).norm() < 1e-12);
}

#[test]
fn typed_errors() {
    assert_eq!(GraspMatrix::rigid(&[]).unwrap_err(), GraspError::NoContacts);
    let e = GraspMatrix::rigid(&[Vector3::zeros(), Vector3::new(0.0, f64::NAN, 0.0)]).unwrap_err();
    assert!(matches!(
        e,
        GraspError::NonFiniteOffset {
            contact: 1,
            axis: "y",
            ..
        }
    ));
    let offsets = [Vector3::new(-1.0, 0.0, 0.0), Vector3::new(1.0, 0.0, 0.0)];
    let g = GraspMatrix::rigid(&offsets).unwrap();
    // K of the wrong size.
    let e = InternalForceProjector::stiffness_weighted(&g, &DMatrix::identity(6, 6)).unwrap_err();
    assert!(matches!(
        e,
        GraspError::Dimension {
            input: "stiffness K",
            expected_rows: 12,
            rows: 6,
            ..
        }
    ));
    // Not positive definite in contact 1's block.
    let mut k = DMatrix::identity(12, 12);
    k[(8, 8)] = -1.0;
    let e = InternalForceProjector::stiffness_weighted(&g, &k).unwrap_err();
    assert_eq!(
        e,
        GraspError::NotPositiveDefinite {
            input: "stiffness K",
            contact: Some(1)
        }
    );
    assert!(e.to_string().contains("contact 1"));
    // Blocks fine but the whole matrix indefinite (large coupling).
    let mut k = DMatrix::identity(12, 12);
    k[(0, 6)] = 2.0;
    k[(6, 0)] = 2.0;
    assert_eq!(
        InternalForceProjector::stiffness_weighted(&g, &k).unwrap_err(),
        GraspError::NotPositiveDefinite {
            input: "stiffness K",
            contact: None
        }
    );
    // Asymmetric.
    let mut k = DMatrix::identity(12, 12);
    k[(0, 3)] = 0.5;
    assert!(matches!(
        InternalForceProjector::stiffness_weighted(&g, &k).unwrap_err(),
        GraspError::NotSymmetric {
            input: "stiffness K",
            row: 0,
            col: 3,
            ..
        }
    ));
    // Wrong lengths, NaN entries, wrong buffers.
    let p = InternalForceProjector::euclidean(&g);
    let mut out = vec![0.0; 12];
    assert!(matches!(
        p.project_into(&[0.0; 11], &mut out),
        Err(GraspError::Dimension { rows: 11, .. })
    ));
    let mut x = [0.0; 12];
    x[7] = f64::INFINITY;
    assert!(matches!(
        p.project_into(&x, &mut out),
        Err(GraspError::NonFinite { row: 7, .. })
    ));
    let mut short = vec![0.0; 3];
    assert!(matches!(
        p.project_into(&[0.0; 12], &mut short),
        Err(GraspError::Dimension {
            input: "output buffer",
            ..
        })
    ));
    let mut outw = vec![Vector6::zeros(); 2];
    assert!(matches!(
        p.project_grip_wrenches_into(&[Vector6::zeros()], &mut outw),
        Err(GraspError::ContactCount {
            expected: 2,
            found: 1,
            ..
        })
    ));
    assert!(matches!(
        internal_force_report(&offsets, &[Vector6::zeros()], None),
        Err(GraspError::ContactCount { .. })
    ));
    // Point-contact projector refuses 6-vector wrenches.
    let gp = GraspMatrix::point_contacts(&[Vector3::zeros(), Vector3::x(), Vector3::y()]).unwrap();
    let pp = InternalForceProjector::euclidean(&gp);
    let mut outp = vec![Vector6::zeros(); 3];
    assert!(matches!(
        pp.project_grip_wrenches_into(&[Vector6::zeros(); 3], &mut outp),
        Err(GraspError::Dimension { .. })
    ));
}
