//! The one-sided Jacobi SVD behind every subspace operation, on random tall and wide matrices
//! of known rank (products of random factors), against identities that need no reference
//! decomposition: reconstruction, orthonormal factors, Σσ² = ‖M‖_F², sorted σ, and the
//! numerical rank equal to the constructed rank.

use loadshare_solver::{Subspace, subspace_numerical_rank, subspace_thin_svd};
use nalgebra::{DMatrix, DVector};
use proptest::prelude::*;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn jacobi_svd_identities(seed in any::<u64>(), rows in 1usize..14, cols in 1usize..14, rank_cut in 0usize..14) {
        let mut rng = StdRng::seed_from_u64(seed);
        let rank = rank_cut.min(rows).min(cols);
        let a = DMatrix::from_fn(rows, rank, |_, _| rng.random_range(-1.0..1.0));
        let b = DMatrix::from_fn(rank, cols, |_, _| rng.random_range(-1.0..1.0));
        let m = &a * &b * rng.random_range(1e-3..1e3);
        let (l, sigma, r) = subspace_thin_svd(&m);
        let k = rows.min(cols);
        prop_assert_eq!(sigma.len(), k);
        prop_assert_eq!(l.shape(), (rows, k));
        prop_assert_eq!(r.shape(), (cols, k));
        prop_assert!(sigma.windows(2).all(|w| w[0] >= w[1]));
        // (A zero matrix has norm 0: keep the relative bounds below meaningful.)
        let scale = m.norm().max(1e-300);
        let recon = &l * DMatrix::from_diagonal(&DVector::from_vec(sigma.clone())) * r.transpose();
        // One-sided Jacobi is backward stable to ~c·n·ε‖M‖ (Demmel–Veselić) with n ≤ 13:
        // 1e-13 ≈ 450 ε.
        prop_assert!((recon - &m).norm() <= 1e-13 * scale);
        let s2: f64 = sigma.iter().map(|s| s * s).sum();
        // Σσ² = ‖M‖_F² (orthogonal invariance), with the same backward error entering squared.
        prop_assert!((s2 - m.norm_squared()).abs() <= 1e-12 * scale * scale);
        // Rank cut 1e-9: products of random O(1) factors of size ≤ 13 have σ_min/σ_max ≫ 1e-9,
        // and their zero singular values come out ~1e-15 relative.
        let rk = subspace_numerical_rank(&m, 1e-9);
        prop_assert_eq!(rk, rank);
        let lr = l.columns(0, rk);
        // Orthonormal to rounding: each column normalised after the sweeps converge, ‖QᵀQ − I‖ ~
        // n ε ≈ 3e-15; 1e-12 leaves margin.
        prop_assert!((lr.transpose() * lr - DMatrix::identity(rk, rk)).amax() < 1e-12);
        // For a tall matrix R is a full orthogonal matrix; for a wide one L is.
        if rows >= cols {
            prop_assert!((r.transpose() * &r - DMatrix::identity(k, k)).amax() < 1e-12);
        } else {
            prop_assert!((l.transpose() * &l - DMatrix::identity(k, k)).amax() < 1e-12);
        }
        // Kernel of m: dimension cols − rank, annihilated by m.
        // Same rank cut as above.
        let ker = Subspace::kernel(&m, 1e-9);
        prop_assert_eq!(ker.dim(), cols - rank);
        // M annihilates its kernel up to the backward error (1e-13‖M‖, above) times ‖basis‖_F =
        // √dim ≤ √13.
        prop_assert!((&m * ker.basis()).norm() <= 1e-12 * scale);
    }
}
