//! The per-step path of the internal-force projectors allocates nothing: a counting global
//! allocator observes zero allocations during `project_into` / `project_grip_wrenches_into`
//! (this binary has a single test, so no other thread allocates meanwhile).

use loadshare_solver::{GraspMatrix, InternalForceProjector};
use nalgebra::{DMatrix, Vector3, Vector6};

#[test]
fn projection_does_not_allocate() {
    let offsets = [
        Vector3::new(-0.5, 0.1, 0.0),
        Vector3::new(0.5, -0.2, 0.1),
        Vector3::new(0.0, 0.4, -0.3),
    ];
    let grasp = GraspMatrix::rigid(&offsets).unwrap();
    let mut k = DMatrix::identity(18, 18) * 1000.0;
    k[(7, 7)] = 3000.0;
    let projectors = [
        InternalForceProjector::euclidean(&grasp),
        InternalForceProjector::stiffness_weighted(&grasp, &k).unwrap(),
    ];
    let wrenches: Vec<Vector6<f64>> = (0..3)
        .map(|i| Vector6::from_fn(|r, _| (r as f64 + 1.0) * (i as f64 - 0.7)))
        .collect();
    let stacked: Vec<f64> = wrenches.iter().flat_map(|w| w.iter().cloned()).collect();
    let mut out = vec![0.0; 18];
    let mut outw = vec![Vector6::zeros(); 3];
    for p in &projectors {
        let before = alloc_counter::allocations();
        for _ in 0..100 {
            p.project_into(&stacked, &mut out).unwrap();
            p.project_grip_wrenches_into(&wrenches, &mut outw).unwrap();
        }
        let after = alloc_counter::allocations();
        assert_eq!(after - before, 0, "{:?} projector allocated", p.metric());
        // And the result is the projection (not a no-op): G·(P F) = 0, P F ≠ F here.
        let res = grasp.resultant(&out).unwrap();
        // G (P F) = 0 up to rounding: O(10) wrenches through an 18-column projector whose
        // Z = G⁺ / K Gᵀ(G K Gᵀ)⁻¹ is accurate to ~1e-15 relative; 1e-9 leaves ample margin.
        assert!(res.norm() < 1e-9);
        let moved: f64 = out.iter().zip(&stacked).map(|(a, b)| (a - b).abs()).sum();
        // Not a no-op: P moves these O(1) wrenches by O(1); 1e-3 only rules out the identity.
        assert!(moved > 1e-3);
        let same: f64 = outw
            .iter()
            .flat_map(|w| w.iter().cloned())
            .zip(&out)
            .map(|(a, b)| (a - b).abs())
            .sum();
        // Both entry points run the same arithmetic in the same order (equal in practice); 1e-12
        // only allows for a reordered sum over O(10) values.
        assert!(same < 1e-12);
    }
}
