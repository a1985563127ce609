//! The bridge's hot path allocates nothing: after a first call has sized every buffer,
//! `CooperativeCell::terms_into` and `CooperativeCell::update_problem` (and the exact solver on
//! the refilled problem) make no heap allocation. Counted with a global allocator; this file
//! holds a single test so no other test thread allocates concurrently.

use std::path::PathBuf;

#[path = "support/fixtures.rs"]
mod fixtures;

use fixtures::{cuboid_inertia, two_ur5_panda_box};
use loadshare::cell::JointState;
use loadshare::solver::{LoadSolver, ObjectState};
use nalgebra::Vector3;

#[test]
fn refilling_terms_and_problem_allocates_nothing() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let mut s = two_ur5_panda_box(
        &root.join("assets/urdf/ur5.urdf"),
        &root.join("assets/urdf/panda.urdf"),
        1.2,
        0.3,
        0.2,
        0.5,
        0.5,
    )
    .unwrap();
    let g = Vector3::new(0.0, 0.0, -9.81);
    let qs: Vec<Vec<f64>> = s.q.iter().map(|q| q.as_slice().to_vec()).collect();
    let qds: Vec<Vec<f64>> = qs
        .iter()
        .map(|q| q.iter().map(|x| 0.1 * x).collect())
        .collect();
    let qdds: Vec<Vec<f64>> = qs
        .iter()
        .map(|q| q.iter().map(|x| -0.2 * x).collect())
        .collect();
    let states: Vec<JointState<'_>> = (0..3)
        .map(|i| JointState {
            q: &qs[i],
            qd: &qds[i],
            qdd: &qdds[i],
        })
        .collect();
    let object = ObjectState::at_rest(2.0, cuboid_inertia(2.0, &s.dims));
    let mut terms = Vec::new();
    s.cell
        .terms_into(&states, &s.centre, &g, &mut terms)
        .unwrap();
    let mut problem = s
        .cell
        .problem(object.clone(), &s.centre, &g, &states)
        .unwrap();
    let mut scratch = Vec::new();
    let mut solver = LoadSolver::new();
    // Warm-up: sizes scratch and the solver's workspace.
    s.cell
        .update_problem(
            &mut problem,
            &mut scratch,
            object.clone(),
            &s.centre,
            &g,
            &states,
        )
        .unwrap();
    solver.solve(&problem).unwrap();
    let before = alloc_counter::allocations();
    for _ in 0..10 {
        s.cell
            .terms_into(&states, &s.centre, &g, &mut terms)
            .unwrap();
        s.cell
            .update_problem(
                &mut problem,
                &mut scratch,
                object.clone(),
                &s.centre,
                &g,
                &states,
            )
            .unwrap();
        let out = solver.solve(&problem).unwrap();
        assert!(out.optimal().is_some());
    }
    let after = alloc_counter::allocations();
    assert_eq!(
        after - before,
        0,
        "{} allocations in 10 refills",
        after - before
    );
}
