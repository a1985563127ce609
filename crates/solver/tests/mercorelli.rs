//! Mercorelli's linearised model: reachable contact / internal forces by definition
//! (Krylov + intersection) against the closed forms of Proposition 2 and Theorem 1, a hand-worked
//! example, what holds without K ∝ B, and typed errors.

use loadshare_solver::{GraspError, GraspMatrix, LinearisedModel, Subspace, subspace_thin_svd};
use nalgebra::{DMatrix, DVector, Vector3};
use proptest::prelude::*;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

// Subspace equality/inclusion: sin of the largest principal angle. The Krylov bases come
// from up to 2N = 30 orthogonalised powers of A (‖A‖ up to 1e12 before balancing), which loses
// ~cond digits; 1e-6 is the crate's default (SUBSPACE_ANGLE_TOLERANCE), far below the angle
// of any direction that does not belong (O(1) for generic systems).
const ANGLE_TOL: f64 = 1e-6;

fn cfg() -> ProptestConfig {
    ProptestConfig::with_cases(256)
}

fn rand_spd(rng: &mut StdRng, n: usize, scale: f64) -> DMatrix<f64> {
    let x = DMatrix::from_fn(n, n, |_, _| rng.random_range(-1.0..1.0));
    (&x * x.transpose() + DMatrix::identity(n, n) * rng.random_range(0.3..2.0)) * scale
}

fn rand_block_spd(rng: &mut StdRng, l: usize, scale: f64) -> DMatrix<f64> {
    let mut k = DMatrix::zeros(6 * l, 6 * l);
    for i in 0..l {
        let b = rand_spd(rng, 6, scale);
        k.view_mut((6 * i, 6 * i), (6, 6)).copy_from(&b);
    }
    k
}

struct System {
    grasp: GraspMatrix,
    j: DMatrix<f64>,
    k: DMatrix<f64>,
    m_h: DMatrix<f64>,
    m_o: DMatrix<f64>,
}

/// l rigid grasps (6 per contact), robot i with n_i joints and a random 6 × n_i grip Jacobian;
/// J = blockdiag(J_i) (nc = 6l rows). Few joints so that the reachable sets are proper.
fn random_system(rng: &mut StdRng, l: usize, max_joints: usize) -> System {
    let offsets: Vec<_> = (0..l)
        .map(|_| {
            Vector3::new(
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
            )
        })
        .collect();
    let ns: Vec<usize> = (0..l).map(|_| rng.random_range(1..=max_joints)).collect();
    let nq: usize = ns.iter().sum();
    let mut j = DMatrix::zeros(6 * l, nq);
    let mut c = 0;
    for (i, &n) in ns.iter().enumerate() {
        let ji = DMatrix::from_fn(6, n, |_, _| rng.random_range(-1.0..1.0));
        j.view_mut((6 * i, c), (6, n)).copy_from(&ji);
        c += n;
    }
    System {
        grasp: GraspMatrix::rigid(&offsets).unwrap(),
        j,
        k: rand_block_spd(rng, l, 1.0),
        m_h: rand_spd(rng, nq, 1.0),
        m_o: rand_spd(rng, 6, 1.0),
    }
}

/// A-invariance and im B ⊆ S of a computed min-invariant subspace.
fn assert_invariant(a: &DMatrix<f64>, b: &DMatrix<f64>, s: &Subspace) {
    let q = s.basis();
    let aq = a * q;
    let gap = (&aq - q * (q.transpose() * &aq)).norm() / a.norm();
    // ‖A Q − Q QᵀA Q‖/‖A‖: the Krylov deflation tolerance is 1e-9 relative to ‖A‖_F
    // (KRYLOV_RANK_TOLERANCE), so the residual of invariance is of that order: 1e-8.
    assert!(gap < 1e-8, "not A-invariant: {gap}");
    let gb = (b - q * (q.transpose() * b)).norm() / b.norm();
    // im B is the Krylov space's first block, orthonormalised directly: rounding only.
    assert!(gb < 1e-10, "im B not contained: {gb}");
}

proptest! {
    #![proptest_config(cfg())]

    /// Theorem 1 with B = βK: R_t,τ ∩ ker G (Definition 3, from the Krylov space of the full
    /// 2N-state model) equals im((I − KGᵀ(GKGᵀ)⁻¹G)KJ): same dimension, largest principal
    /// angle ≤ 1e-6. Also Proposition 2 (C_t·min𝓘(A, B_τ) = min𝓘(KGᵀM_o⁻¹G, KJ)) and
    /// eq. 15–17 (E_ii = [Q_k 0 Q_β 0], Q_β = βQ_k).
    #[test]
    fn theorem1_matches_definition_when_k_proportional_to_b(
        seed in any::<u64>(), l in 2usize..4, max_joints in 1usize..4
    ) {
        let mut rng = StdRng::seed_from_u64(seed);
        let s = random_system(&mut rng, l, max_joints);
        let beta = rng.random_range(0.01..2.0);
        let b = &s.k * beta;
        let m = LinearisedModel::from_grasp(&s.grasp, &s.j, &s.k, &b, &s.m_h, &s.m_o).unwrap();
        let got_beta = m.damping_ratio().unwrap();
        // β by least squares from B = βK exactly (one product per entry): a few ulps; 1e-9 is loose.
        prop_assert!((got_beta - beta).abs() < 1e-9 * beta);
        let mi = m.min_invariant_subspace().unwrap();
        assert_invariant(m.a(), m.b_tau(), &mi);
        let rii = m.reachable_internal_forces().unwrap();
        let t1 = m.theorem1_internal_forces().unwrap();
        let ker = m.grasp_kernel();
        prop_assert_eq!(ker.dim(), 6 * (l - 1));
        prop_assert!(ker.contains(&rii, ANGLE_TOL).unwrap());
        prop_assert_eq!(rii.dim(), t1.dim(), "dim R_ii {} vs Theorem 1 {}", rii.dim(), t1.dim());
        let angle = rii.largest_principal_angle(&t1).unwrap();
        prop_assert!(angle < ANGLE_TOL, "largest principal angle {}", angle);
        // Exact dimension: Q_k x = 0 iff K J x ∈ im K Gᵀ iff J x ∈ im Gᵀ, so (J has full
        // column rank) dim im Q_k = nq − dim{y : R_iᵀ y ∈ im J_i ∀i}; for random J_i that
        // intersection of subspaces of dimension n_i in ℝ⁶ is generically
        // max(0, 6 − Σ(6 − n_i)) = 0 here (n_i ≤ 3, l ≥ 2). So dim R_ii = nq ≤ 6(l − 1): a
        // proper part of ker G whenever nq < 6(l − 1).
        prop_assert_eq!(t1.dim(), s.j.ncols());
        let rt = m.reachable_contact_forces().unwrap();
        let p2 = m.proposition2_contact_forces().unwrap();
        prop_assert!(rt.approx_eq(&p2, ANGLE_TOL).unwrap(), "Prop. 2: dims {} {}, angle {}",
            rt.dim(), p2.dim(), rt.largest_principal_angle(&p2).unwrap_or(f64::NAN));
        let qk = m.q_k().unwrap();
        let qb = m.q_beta().unwrap();
        // Q_β = β Q_k and E_ii's blocks: the same projector products with K scaled by β, each via
        // a Cholesky of G K Gᵀ (condition ≤ ~1e4): ~1e-12 relative, checked to 1e-9.
        prop_assert!((&qb - &qk * beta).amax() < 1e-9 * (1.0 + qk.amax()));
        let e = m.e_ii().unwrap();
        let (nq, d) = (m.num_joints(), m.object_dim());
        let scale = 1.0 + e.amax();
        prop_assert!((e.columns(0, nq) - &qk).amax() < 1e-9 * scale);
        prop_assert!(e.columns(nq, d).amax() < 1e-9 * scale);
        prop_assert!((e.columns(nq + d, nq) - &qb).amax() < 1e-9 * scale);
        prop_assert!(e.columns(2 * nq + d, d).amax() < 1e-9 * scale);
    }

    /// Theorem 1 and Proposition 2 with stiff, lightly damped contacts on a light object
    /// (K up to 1e10 N/m, β down to 1e-7 s, M_o scaled by 0.01): ‖L_k‖ reaches 1e12, which
    /// the balancing in `min_invariant_subspace` must handle.
    #[test]
    fn theorem1_with_stiff_contacts(
        seed in any::<u64>(), l in 2usize..4, log_k in 0.0f64..10.0, log_beta in -7.0f64..-2.0
    ) {
        let mut rng = StdRng::seed_from_u64(seed);
        let s = random_system(&mut rng, l, 3);
        let k = &s.k * 10f64.powf(log_k);
        let b = &k * 10f64.powf(log_beta);
        let m_o = &s.m_o * 0.01;
        let m = LinearisedModel::from_grasp(&s.grasp, &s.j, &k, &b, &s.m_h, &m_o).unwrap();
        let rii = m.reachable_internal_forces().unwrap();
        let t1 = m.theorem1_internal_forces().unwrap();
        prop_assert!(rii.approx_eq(&t1, ANGLE_TOL).unwrap(), "dims {} {}", rii.dim(), t1.dim());
        let rt = m.reachable_contact_forces().unwrap();
        let p2 = m.proposition2_contact_forces().unwrap();
        prop_assert!(rt.approx_eq(&p2, ANGLE_TOL).unwrap(), "dims {} {}", rt.dim(), p2.dim());
    }

    /// Without K ∝ B (independent random SPD K and B): the inclusion (9),
    /// im((I − KGᵀ(GKGᵀ)⁻¹G)KJ) ⊆ R_t,τ ∩ ker G, still holds on every random system, and
    /// Proposition 2's closed form stays inside the reachable set by definition. (Equality is
    /// false in general; see `theorem1_equality_fails_without_proportional_damping`.)
    #[test]
    fn inclusion_9_holds_without_proportional_damping(
        seed in any::<u64>(), l in 2usize..4, max_joints in 1usize..4
    ) {
        let mut rng = StdRng::seed_from_u64(seed);
        let s = random_system(&mut rng, l, max_joints);
        let b = rand_block_spd(&mut rng, l, 0.5);
        let m = LinearisedModel::from_grasp(&s.grasp, &s.j, &s.k, &b, &s.m_h, &s.m_o).unwrap();
        prop_assert!(m.damping_ratio().is_none());
        let rii = m.reachable_internal_forces().unwrap();
        let t1 = m.theorem1_internal_forces().unwrap();
        let gap = rii.containment_gap(&t1).unwrap();
        prop_assert!(gap < ANGLE_TOL, "Theorem-1 subspace not inside R_ii: gap {}", gap);
        prop_assert!(rii.dim() >= t1.dim());
        let rt = m.reachable_contact_forces().unwrap();
        let p2 = m.proposition2_contact_forces().unwrap();
        prop_assert!(rt.contains(&p2, ANGLE_TOL).unwrap());
    }

    /// Subspace helpers against direct constructions: the intersection of im[X Y] and
    /// im[X Z] for random X, Y, Z (generic) is im X; the sum is im[X Y Z]; principal angles
    /// between a subspace and itself are 0, with its complement π/2.
    #[test]
    fn subspace_helpers(seed in any::<u64>(), n in 6usize..12) {
        let mut rng = StdRng::seed_from_u64(seed);
        let kx = rng.random_range(1..3);
        let ky = rng.random_range(1..3);
        let kz = rng.random_range(1..3);
        prop_assume!(kx + ky + kz <= n);
        let mut rm = |c: usize| DMatrix::from_fn(n, c, |_, _| rng.random_range(-1.0..1.0));
        let (x, y, z) = (rm(kx), rm(ky), rm(kz));
        let cat = |a: &DMatrix<f64>, b: &DMatrix<f64>| {
            let mut m = DMatrix::zeros(n, a.ncols() + b.ncols());
            m.columns_mut(0, a.ncols()).copy_from(a);
            m.columns_mut(a.ncols(), b.ncols()).copy_from(b);
            m
        };
        // Spans of random O(1) columns (generic, well conditioned): rank cut 1e-9 as the crate's
        // default; intersections and equalities to 1e-7 in sin θ (principal angles of random
        // subspaces in ℝ^{≤11} are computed to ~1e-14; 1e-7 only separates "equal" from "not").
        let sxy = Subspace::span(&cat(&x, &y), 1e-9);
        let sxz = Subspace::span(&cat(&x, &z), 1e-9);
        let sx = Subspace::span(&x, 1e-9);
        let inter = sxy.intersection(&sxz, 1e-7).unwrap();
        prop_assert!(inter.approx_eq(&sx, 1e-7).unwrap(), "dims {} {}", inter.dim(), sx.dim());
        // The thin SVD reconstructs [U_xy U_xz] (rank kx+ky+kz, repeated σ = √2) exactly;
        // nalgebra 0.35's own SVD misses this by up to 1e-4 (see crate::subspace docs).
        let both = cat(sxy.basis(), sxz.basis());
        let (l, sig, r) = subspace_thin_svd(&both);
        let recon = &l * DMatrix::from_diagonal(&DVector::from_vec(sig)) * r.transpose();
        // Jacobi SVD backward error ~c·n·ε with n ≤ 8 columns of unit norm.
        prop_assert!((recon - &both).amax() < 1e-13);
        prop_assert!((r.transpose() * &r - DMatrix::identity(r.ncols(), r.ncols())).amax() < 1e-13);
        let sum = sxy.sum(&sxz, 1e-9).unwrap();
        prop_assert_eq!(sum.dim(), kx + ky + kz);
        let all = Subspace::span(&cat(&cat(&x, &y), &z), 1e-9);
        prop_assert!(sum.approx_eq(&all, 1e-7).unwrap());
        prop_assert!(sxy.largest_principal_angle(&sxy).unwrap() < 1e-7);
        let comp = sxy.orthogonal_complement();
        prop_assert_eq!(comp.dim(), n - kx - ky);
        for t in comp.principal_angles(&sxy).unwrap() {
            prop_assert!((t - std::f64::consts::FRAC_PI_2).abs() < 1e-7);
        }
        // A rotation by θ of one direction inside a plane: principal angle θ (small θ too).
        let theta: f64 = rng.random_range(1e-5..1.5);
        let e1 = DVector::from_fn(n, |i, _| if i == 0 { 1.0 } else { 0.0 });
        let e2 = DVector::from_fn(n, |i, _| if i == 1 { 1.0 } else { 0.0 });
        let r = &e1 * theta.cos() + &e2 * theta.sin();
        let a1 = Subspace::span(&DMatrix::from_columns(&[e1]), 1e-9);
        let a2 = Subspace::span(&DMatrix::from_columns(&[r]), 1e-9);
        let ang = a1.principal_angles(&a2).unwrap();
        // Small angles from sines, large from cosines (Knyazev–Argentati): ~1e-16 absolute plus
        // a relative error of a few ulps of θ; 1e-12 + 1e-10 θ leaves margin down to θ = 1e-5.
        prop_assert!((ang[0] - theta).abs() < 1e-12 + 1e-10 * theta);
    }
}

/// Hand-worked example. Two rigid grasps on a bar along x at r_1 = (−a, 0, 0), r_2 = (a, 0, 0);
/// each robot is a single prismatic "pusher" acting along x at its grip: J_1 = J_2 = e_x
/// (6 × 1), J = blockdiag(J_1, J_2) (12 × 2). Contact stiffness K_i = k_i I₆ with k_1 = 2000,
/// k_2 = 3000, damping B = βK, M_h = diag(2, 5), M_o = diag(m I₃, I_o) diagonal.
///
/// Derivation: forces along x at points on the x axis produce no moment, so only δq_1, δq_2,
/// δu_x and their rates move: dim min𝓘(A, B_τ) = 6. The contact forces are
/// t_i = k_i(δq_i − δu_x)[e_x; 0] (+ damping), so R_t,τ = span{(e_x, 0), (0, e_x)} (dim 2).
/// ker G has dimension 6; R_t,τ ∩ ker G = span{s}, s = (e_x, −e_x)/√2, the squeeze along the bar.
/// Theorem 1: G(k_1 e_x, 0) = k_1 [e_x; 0], G K Gᵀ [e_x; 0] = (k_1 + k_2)[e_x; 0], so
/// P_K (k_1 e_x, 0) = k_1 k_2/(k_1 + k_2) · (e_x, −e_x) and likewise for the second column with
/// the opposite sign: Q_k = k_s [ (e_x, −e_x), −(e_x, −e_x) ], k_s = k_1 k_2/(k_1 + k_2) = 1200 N/m
/// (the two contact springs in series).
#[test]
fn hand_example_two_pushers_on_a_bar() {
    let (a, k1, k2, beta) = (0.5, 2000.0, 3000.0, 0.02);
    let grasp =
        GraspMatrix::rigid(&[Vector3::new(-a, 0.0, 0.0), Vector3::new(a, 0.0, 0.0)]).unwrap();
    let mut j = DMatrix::zeros(12, 2);
    j[(0, 0)] = 1.0;
    j[(6, 1)] = 1.0;
    let mut k = DMatrix::identity(12, 12) * k1;
    for i in 6..12 {
        k[(i, i)] = k2;
    }
    let b = &k * beta;
    let m_h = DMatrix::from_diagonal(&DVector::from_vec(vec![2.0, 5.0]));
    let m_o = DMatrix::from_diagonal(&DVector::from_vec(vec![3.0, 3.0, 3.0, 0.1, 0.2, 0.3]));
    let m = LinearisedModel::from_grasp(&grasp, &j, &k, &b, &m_h, &m_o).unwrap();
    assert_eq!(m.a().shape(), (16, 16));
    assert_eq!(m.b_tau().shape(), (16, 2));
    assert_eq!(m.b_w().shape(), (16, 6));
    assert_eq!(m.c_t().shape(), (12, 16));
    // B_τ's lower block is M_h⁻¹ in the δq̇ rows (rows 8..10).
    // Hand example: M_h⁻¹, M_o⁻¹ of diagonal matrices by Cholesky, one rounding each (1/0.3 ≈ 3.3,
    // hence 1e-12 there; a 1-ulp error of 1/3 is ~6e-17).
    assert!((m.b_tau()[(8, 0)] - 0.5).abs() < 1e-15 && (m.b_tau()[(9, 1)] - 0.2).abs() < 1e-15);
    // B_w: M_o⁻¹ in the δu̇ rows (rows 10..16).
    assert!(
        (m.b_w()[(10, 0)] - 1.0 / 3.0).abs() < 1e-15
            && (m.b_w()[(15, 5)] - 1.0 / 0.3).abs() < 1e-12
    );
    // Entries of A and C_t derived by hand from eq. 6–8. State x = [q1, q2, u (6), q̇1, q̇2,
    // u̇ (6)]; row 8 is q̈1 = (−k1 (q1 − u_x) − βk1 (q̇1 − u̇_x) + τ1)/m1 with m1 = 2, and row 10
    // is ü_x = (k1 (q1 − u_x) + k2 (q2 − u_x) + damping)/m, m = 3.
    let am = m.a();
    // A's entries: k/m with k up to 3000 and m = 2, 3, through a Cholesky solve: a few ulps of
    // 1e3 (1e-9 absolute is loose); exact zeros stay zeros up to 1e-12 (rounded products with 0).
    assert!((am[(0, 8)] - 1.0).abs() < 1e-15 && am[(0, 0)].abs() < 1e-15);
    assert!((am[(8, 0)] + k1 / 2.0).abs() < 1e-9);
    assert!((am[(8, 2)] - k1 / 2.0).abs() < 1e-9);
    assert!((am[(8, 8)] + beta * k1 / 2.0).abs() < 1e-9);
    assert!((am[(8, 10)] - beta * k1 / 2.0).abs() < 1e-9);
    assert!((am[(10, 2)] + (k1 + k2) / 3.0).abs() < 1e-9);
    assert!((am[(10, 1)] - k2 / 3.0).abs() < 1e-9);
    assert!(am[(8, 1)].abs() < 1e-12 && am[(11, 2)].abs() < 1e-12);
    let ct = m.c_t();
    // C_t = [K J, −K Gᵀ, B J, −B Gᵀ]: products of k ~ 1e3 with entries 0, ±1, ±a: exact or 1 ulp.
    assert!((ct[(0, 0)] - k1).abs() < 1e-12 && (ct[(0, 2)] + k1).abs() < 1e-12);
    assert!((ct[(0, 8)] - beta * k1).abs() < 1e-12 && (ct[(0, 10)] + beta * k1).abs() < 1e-12);
    assert!((ct[(6, 1)] - k2).abs() < 1e-12 && (ct[(6, 2)] + k2).abs() < 1e-12);
    // Contact 1's moment rows see the object rotation: −K Gᵀ has −k1 in (3, 5) (ω_x row 3 of
    // R_1ᵀ = [I −S(r_1); 0 I] is e_{ω_x}); and its force rows see ω through −S(r_1).
    assert!((ct[(3, 5)] + k1).abs() < 1e-12);
    // −K·(−S(r_1)) in rows 0..3, columns ω (5..8): −S(r_1)[1][2] = −(−r_x) = −a → entry k1·a.
    assert!((ct[(1, 7)] - k1 * a).abs() < 1e-12);
    let mi = m.min_invariant_subspace().unwrap();
    assert_eq!(mi.dim(), 6);
    assert_invariant(m.a(), m.b_tau(), &mi);
    let rt = m.reachable_contact_forces().unwrap();
    let mut expect_rt = DMatrix::zeros(12, 2);
    expect_rt[(0, 0)] = 1.0;
    expect_rt[(6, 1)] = 1.0;
    assert!(
        // Hand example subspaces: spans of exact 0/±1 vectors against Krylov/intersection results of
        // a 16-state system with well-separated modes: 1e-9 in sin θ.
        rt.approx_eq(&Subspace::span(&expect_rt, 1e-9), 1e-9)
            .unwrap()
    );
    assert_eq!(m.grasp_kernel().dim(), 6);
    let mut s = DMatrix::zeros(12, 1);
    s[(0, 0)] = 1.0;
    s[(6, 0)] = -1.0;
    let squeeze = Subspace::span(&s, 1e-9);
    let rii = m.reachable_internal_forces().unwrap();
    assert!(
        rii.approx_eq(&squeeze, 1e-9).unwrap(),
        "R_ii dim {}",
        rii.dim()
    );
    let t1 = m.theorem1_internal_forces().unwrap();
    assert!(t1.approx_eq(&squeeze, 1e-9).unwrap());
    let qk = m.q_k().unwrap();
    let ks = k1 * k2 / (k1 + k2);
    // k_1 k_2 / (k_1 + k_2) = 1200: exact up to one rounding.
    assert!((ks - 1200.0).abs() < 1e-12);
    let mut expect_qk = DMatrix::zeros(12, 2);
    expect_qk[(0, 0)] = ks;
    expect_qk[(6, 0)] = -ks;
    expect_qk[(0, 1)] = -ks;
    expect_qk[(6, 1)] = ks;
    // Q_k entries ±1200 through a Cholesky of G K Gᵀ (condition ~10): ~1e-13 absolute; 1e-9.
    assert!((&qk - &expect_qk).amax() < 1e-9, "Q_k = {qk}");
    assert!((m.q_beta().unwrap() - &expect_qk * beta).amax() < 1e-9);
}

/// A fixed counterexample to Theorem 1 without K ∝ B: R_ii is strictly larger than the
/// Theorem-1 subspace, and im Q_k ≠ im Q_β although im K = im B = ℝ^{nc} (K, B SPD).
#[test]
fn theorem1_equality_fails_without_proportional_damping() {
    let mut found = false;
    for seed in 0..20u64 {
        let mut rng = StdRng::seed_from_u64(seed);
        let s = random_system(&mut rng, 3, 2);
        let b = rand_block_spd(&mut rng, 3, 0.5);
        let m = LinearisedModel::from_grasp(&s.grasp, &s.j, &s.k, &b, &s.m_h, &s.m_o).unwrap();
        let rii = m.reachable_internal_forces().unwrap();
        let t1 = m.theorem1_internal_forces().unwrap();
        let qb = Subspace::span(&m.q_beta().unwrap(), 1e-9);
        // A counterexample must be clear, not a rounding effect: im Q_k and im Q_β differ by more
        // than 1e-3 in sin θ.
        if rii.dim() > t1.dim() && !t1.approx_eq(&qb, 1e-3).unwrap() {
            found = true;
            break;
        }
    }
    assert!(
        found,
        "expected a system where Theorem 1's equality and im Q_k = im Q_β fail"
    );
}

#[test]
fn typed_errors() {
    let grasp =
        GraspMatrix::rigid(&[Vector3::new(-0.5, 0.0, 0.0), Vector3::new(0.5, 0.0, 0.0)]).unwrap();
    let j = DMatrix::from_element(12, 2, 0.1);
    let k = DMatrix::identity(12, 12);
    let m_h = DMatrix::identity(2, 2);
    let m_o = DMatrix::identity(6, 6);
    let e = LinearisedModel::from_grasp(&grasp, &j, &DMatrix::identity(11, 11), &k, &m_h, &m_o)
        .unwrap_err();
    assert!(matches!(
        e,
        GraspError::Dimension {
            input: "stiffness K",
            expected_rows: 12,
            rows: 11,
            ..
        }
    ));
    let e = LinearisedModel::from_grasp(&grasp, &j, &k, &k, &DMatrix::identity(3, 3), &m_o)
        .unwrap_err();
    assert!(matches!(
        e,
        GraspError::Dimension {
            input: "hand inertia M_h",
            ..
        }
    ));
    let mut bad = k.clone();
    bad[(4, 4)] = 0.0;
    let e = LinearisedModel::from_grasp(&grasp, &j, &bad, &k, &m_h, &m_o).unwrap_err();
    assert_eq!(
        e,
        GraspError::NotPositiveDefinite {
            input: "stiffness K",
            contact: None
        }
    );
    let mut asym = k.clone();
    asym[(2, 5)] = 0.3;
    let e = LinearisedModel::from_grasp(&grasp, &j, &k, &asym, &m_h, &m_o).unwrap_err();
    assert!(matches!(
        e,
        GraspError::NotSymmetric {
            input: "damping B",
            row: 2,
            col: 5,
            ..
        }
    ));
    let mut nan = m_o.clone();
    nan[(1, 1)] = f64::NAN;
    let e = LinearisedModel::from_grasp(&grasp, &j, &k, &k, &m_h, &nan).unwrap_err();
    assert!(matches!(
        e,
        GraspError::NonFinite {
            input: "object inertia M_o",
            row: 1,
            col: 1,
            ..
        }
    ));
    let e = LinearisedModel::new(&j, &DMatrix::zeros(6, 10), &k, &k, &m_h, &m_o).unwrap_err();
    assert!(matches!(
        e,
        GraspError::Dimension {
            input: "grasp matrix G",
            ..
        }
    ));
    // Indeterminate grasp: two point contacts on a line (G is 6 × 6 of rank 5): the model
    // exists, but G K Gᵀ is singular so Theorem 1 / Q_k / E_ii are refused.
    let gp =
        GraspMatrix::point_contacts(&[Vector3::new(-0.5, 0.0, 0.0), Vector3::new(0.5, 0.0, 0.0)])
            .unwrap();
    assert!(gp.indeterminate() && gp.graspable());
    let jp = DMatrix::from_element(6, 2, 0.3);
    let kp = DMatrix::identity(6, 6);
    let m = LinearisedModel::from_grasp(&gp, &jp, &kp, &kp, &m_h, &m_o).unwrap();
    assert_eq!(
        m.theorem1_internal_forces().unwrap_err(),
        GraspError::IndeterminateGrasp { rank: 5, rows: 6 }
    );
    assert!(matches!(
        m.e_ii(),
        Err(GraspError::IndeterminateGrasp { .. })
    ));
    // Definition 3 is still computable: ker G is the squeeze along the bar.
    assert_eq!(m.grasp_kernel().dim(), 1);
    // Empty inputs.
    let e = LinearisedModel::new(
        &DMatrix::zeros(12, 0),
        grasp.matrix(),
        &k,
        &k,
        &DMatrix::zeros(0, 0),
        &m_o,
    )
    .unwrap_err();
    assert_eq!(
        e,
        GraspError::Empty {
            input: "Jacobian J"
        }
    );
    let e = grasp.with_tolerance(f64::NAN).unwrap_err();
    assert!(matches!(e, GraspError::InvalidTolerance { .. }));
    // Subspace ambient mismatch is an error, not a panic.
    assert!(matches!(
        // (Any tolerance: the ambient dimensions differ.)
        Subspace::full(3).intersection(&Subspace::full(4), 1e-9),
        Err(GraspError::AmbientMismatch { left: 3, right: 4 })
    ));
}
