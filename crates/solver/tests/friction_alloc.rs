//! The friction tick's allocations, counted (this binary holds a single test, so
//! `alloc_counter::allocations` sees only it). After a warm-up, a tick with changing data of the
//! same shape is solved by the dense interior-point method (`FrictionBackend::Dense`) in buffers
//! sized at the first tick: no allocation at all (asserted; it was 1 per tick inside Clarabel's
//! `solve` on the Clarabel update path), against ~60 for a fresh solver.

use loadshare_solver::*;
use nalgebra::{DMatrix, DVector, Matrix3, Vector3};

fn problem(mass: f64, ay: f64) -> FrictionProblem {
    let robot = |side: f64| {
        let mut r = RobotTerms::unbounded(
            DMatrix::identity(6, 6) * 2.0,
            Vector3::new(side * 0.15, 0.0, 0.0),
            DVector::zeros(6),
        );
        r.tau_min = DVector::from_element(6, -500.0);
        r.tau_max = DVector::from_element(6, 500.0);
        r
    };
    let pad = |side: f64| {
        PadContact::from_normal(
            Vector3::new(-side, 0.0, 0.0),
            Vector3::z(),
            [0.04, 0.03],
            0.6,
            0.1,
            2.0,
        )
        .unwrap()
    };
    let mut object = ObjectState::at_rest(mass, Matrix3::from_diagonal_element(0.02));
    object.acceleration = Vector3::new(0.0, ay, 0.0);
    FrictionProblem::new(
        object,
        Vector3::new(0.0, 0.0, -9.81),
        vec![robot(1.0), robot(-1.0)],
        vec![pad(1.0), pad(-1.0)],
    )
    .unwrap()
}

#[test]
fn friction_tick_allocations() {
    let ticks: Vec<FrictionProblem> = (0..20)
        .map(|k| problem(1.0 + 0.1 * k as f64, 0.05 * k as f64))
        .collect();
    let mut solver = FrictionSolver::new(FrictionSettings::default());
    for p in &ticks {
        assert!(solver.solve(p).unwrap().optimal().is_some());
    }
    let before = alloc_counter::thread_allocations();
    for p in &ticks {
        let d = solver.solve(p).unwrap().optimal().unwrap();
        assert_eq!(
            d.backend,
            FrictionBackend::Dense,
            "the dense method solves the ticks"
        );
    }
    let per_tick = (alloc_counter::thread_allocations() - before) as f64 / ticks.len() as f64;
    println!("allocations per tick (update path): {per_tick}");
    let mut fresh_count = 0;
    let before = alloc_counter::thread_allocations();
    for p in &ticks[..5] {
        let mut s = FrictionSolver::new(FrictionSettings::default());
        assert!(s.solve(p).unwrap().optimal().is_some());
        fresh_count += 1;
    }
    let rebuild = (alloc_counter::thread_allocations() - before) as f64 / fresh_count as f64;
    println!("allocations per tick (fresh solver): {rebuild}");
    assert_eq!(per_tick, 0.0, "the dense tick allocates nothing");
    assert!(
        per_tick < rebuild / 10.0,
        "update path {per_tick} vs rebuild {rebuild}"
    );
}
