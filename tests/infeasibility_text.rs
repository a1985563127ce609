//! The solver's one text rendering of an infeasibility, `Infeasibility::describe`, given the
//! cell's robot and joint names, is exactly the text `CooperativeCell::explain` writes, for
//! every kind of reason, without the reduced problem (the reason carries its numbers).
//! Transitional: once `explain` is replaced by `describe` (with `Names` implemented by the cell),
//! this file goes with it.

use std::path::PathBuf;

use loadshare::cell::{CooperativeCell, JointState};
use loadshare::fixtures::{cuboid_inertia, two_ur5_box};
use loadshare::solver::{
    AlphaBoundSource, Infeasibility, LoadOutcome, LoadSolver, Names, ObjectState, ReducedProblem,
    ShareLimit, TorqueBound,
};
use nalgebra::Vector3;

/// The cell's robot names and its models' joint names.
struct CellNames<'a>(&'a CooperativeCell);

impl Names for CellNames<'_> {
    fn robot(&self, robot: usize) -> Option<&str> {
        self.0.robots.get(robot).map(|r| r.name.as_str())
    }
    fn joint(&self, robot: usize, joint: usize) -> Option<&str> {
        let model = &self.0.robots.get(robot)?.model;
        model.joints.get(joint).map(|j| j.name.as_str())
    }
}

#[test]
fn describe_with_the_cells_names_is_explain() {
    let urdf = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("assets/urdf/ur5.urdf");
    let s = two_ur5_box(&urdf, 1.2, 0.3, 0.2, 0.5).expect("two-UR5 scenario");
    let mut cell = s.cell;
    let q: Vec<Vec<f64>> = s.q.iter().map(|v| v.as_slice().to_vec()).collect();
    let zero: Vec<Vec<f64>> = q.iter().map(|v| vec![0.0; v.len()]).collect();
    let states: Vec<JointState<'_>> = (0..2)
        .map(|i| JointState {
            q: &q[i],
            qd: &zero[i],
            qdd: &zero[i],
        })
        .collect();
    let mut solver = LoadSolver::new();
    let mut infeasible = 0;
    // Real instants: boxes from 1 to 100 kg (the heavy ones exceed the wrists' bounds).
    for mass in (1..=100).map(f64::from) {
        let object = ObjectState::at_rest(mass, cuboid_inertia(mass, &s.dims));
        let problem = cell.problem(object, &s.centre, &Vector3::new(0.0, 0.0, -9.81), &states);
        let problem = problem.unwrap();
        let reason = match solver.solve(&problem).unwrap() {
            LoadOutcome::Optimal(_) => continue,
            LoadOutcome::Infeasible(r) => r.clone(),
        };
        infeasible += 1;
        let text = reason.describe(&CellNames(&cell)).to_string();
        assert_eq!(text, cell.explain(&reason, solver.reduced()), "{mass} kg");
        assert!(text.contains("robot `"), "{text}");
    }
    assert!(infeasible > 10, "only {infeasible} infeasible boxes");

    // Every other kind, built from the cell's own bounds (`explain` reads them from the cell, the
    // reduced problem's ends for the sums).
    let bound = |i: usize, j: usize, b: TorqueBound| AlphaBoundSource::Joint {
        joint: j,
        bound: b,
        limit: match b {
            TorqueBound::Min => cell.robots[i].tau_min[j],
            TorqueBound::Max => cell.robots[i].tau_max[j],
        },
    };
    let lower = [bound(0, 1, TorqueBound::Max), AlphaBoundSource::Share];
    let reduced = ReducedProblem {
        alpha_min: vec![0.61, 0.6],
        lower_source: lower.to_vec(),
        ..ReducedProblem::default()
    };
    let reasons = [
        Infeasibility::BiasOutsideBounds {
            robot: 1,
            joint: 4,
            bias: 30.25,
            tau_min: cell.robots[1].tau_min[4],
            tau_max: cell.robots[1].tau_max[4],
            violated: TorqueBound::Max,
        },
        Infeasibility::EmptyInterval {
            robot: 0,
            alpha_min: 0.7,
            alpha_max: 0.4,
            margin: 0.7 - 0.4,
            lower: bound(0, 2, TorqueBound::Min),
            upper: AlphaBoundSource::Share,
        },
        Infeasibility::EmptyInterval {
            robot: 1,
            alpha_min: 0.3,
            alpha_max: 0.2,
            margin: 0.3 - 0.2,
            lower: AlphaBoundSource::Share,
            upper: bound(1, 5, TorqueBound::Max),
        },
        Infeasibility::SumMinAboveOne {
            sum: 1.21,
            margin: 1.21 - 1.0,
            limits: vec![
                ShareLimit {
                    alpha: 0.61,
                    source: lower[0],
                },
                ShareLimit {
                    alpha: 0.6,
                    source: lower[1],
                },
            ],
        },
        Infeasibility::NoDistribution {
            backend: "clarabel-full",
        },
    ];
    for reason in &reasons {
        let text = reason.describe(&CellNames(&cell)).to_string();
        assert_eq!(text, cell.explain(reason, &reduced), "{reason:?}");
    }
}
