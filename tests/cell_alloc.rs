//! The bridge's hot path allocates nothing: after a first call has sized every buffer,
//! `CooperativeCell::terms_into` and `CooperativeCell::update_problem` (and the exact solver on
//! the refilled problem) make no heap allocation. Counted with a global allocator; this file
//! holds a single test so no other test thread allocates concurrently.

use std::alloc::{GlobalAlloc, Layout, System};
use std::path::PathBuf;
use std::sync::atomic::{AtomicUsize, Ordering};

#[path = "support/fixtures.rs"]
mod fixtures;

use fixtures::{cuboid_inertia, two_ur5_panda_box};
use loadshare::cell::JointState;
use loadshare::solver::{LoadSolver, ObjectState};
use nalgebra::Vector3;

struct Counting;
static ALLOCS: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCS.fetch_add(1, Ordering::SeqCst);
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCS.fetch_add(1, Ordering::SeqCst);
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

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
    let before = ALLOCS.load(Ordering::SeqCst);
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
    let after = ALLOCS.load(Ordering::SeqCst);
    assert_eq!(
        after - before,
        0,
        "{} allocations in 10 refills",
        after - before
    );
}
