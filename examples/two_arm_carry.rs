//! Two UR5-class arms carry a 4 kg box along a short lift, and the Choi–Lee solver shares the
//! load at every sample.
//!
//! ```text
//! cargo run --release --example two_arm_carry
//! ```
//!
//! The cell is `two_ur5_box` of the test fixtures (`tests/support/fixtures.rs`: bases at
//! x = ∓0.6 m, the second rotated by π about z; box 0.3 × 0.2 × 0.2 m between the tools, centre
//! starting 0.45 m up). In 1 s the box
//! centre moves by (0.08, 0, 0.15) m along a straight line with the quintic profile
//! `s(t) = 10 t³ − 15 t⁴ + 6 t⁵` (zero velocity and acceleration at both ends), without
//! rotating. Each arm's joint trajectory is **consistent with the rigid grasp**: at every sample
//! `q` is the inverse kinematics of its tool pose (seeded with the previous sample), `q̇` the
//! differential kinematics of the box velocity (`J q̇ = [ċ; 0]`) and `q̈` that of its acceleration
//! (`J q̈ = [c̈; 0] − J̇ q̇`). The x motion brings the box closer to arm B's base, so the shares
//! drift away from ½ (B ends up carrying most of the load; the row at t = 0.1 s shows the
//! acceleration phase favouring A instead).
//!
//! Prints one row per sample: time, box height, the shares α (Choi–Lee eq. 10), each arm's peak
//! torque ratio `max_j |τ_j| / τ_max,j`, the cost Φ (eq. 8), and the median wall time of the
//! exact solve (`LoadSolver::solve`, 201 repetitions; noisy on a shared machine, not a
//! benchmark).

use std::time::Instant;

#[path = "../tests/support/fixtures.rs"]
mod fixtures;

use fixtures::{cuboid_inertia, two_ur5_box};
use loadshare::cell::JointState;
use loadshare::dynamics::{
    Data, IkSettings, Placement, inverse_kinematics, joint_acceleration_from_frame_acceleration,
    joint_velocity_from_twist,
};
use loadshare::solver::{LoadOutcome, LoadSolver, ObjectState};
use nalgebra::{Vector3, Vector6};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let root = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let mut s = two_ur5_box(&root.join("assets/urdf/ur5.urdf"), 1.2, 0.3, 0.2, 0.45)?;
    let gravity = Vector3::new(0.0, 0.0, -9.81);
    let mass = 4.0;
    let inertia = cuboid_inertia(mass, &s.dims);
    let c0 = s.centre;
    let travel = Vector3::new(0.08, 0.0, 0.15);
    let duration = 1.0;
    // World grip placements at t = 0; they translate with the box.
    let mut grips0 = Vec::new();
    for (robot, q) in s.cell.robots().iter().zip(&s.q) {
        grips0.push(robot.clone().grip_placement(q.as_slice())?);
    }
    // Each arm's dynamics workspace for the kinematics below.
    let mut data: Vec<Data> = s.arms.iter().map(|a| Data::new(a.model())).collect();
    let mut q_prev: Vec<Vec<f64>> = s.q.iter().map(|q| q.as_slice().to_vec()).collect();
    let mut solver = LoadSolver::new();
    let mut problem = None;
    let mut scratch = Vec::new();
    println!(
        "{:>5} {:>7} {:>8} {:>8} {:>8} {:>8} {:>10} {:>9}",
        "t[s]", "z[m]", "alpha_A", "alpha_B", "peak_A", "peak_B", "cost", "solve[us]"
    );
    let samples = 11;
    for k in 0..samples {
        let t = duration * k as f64 / (samples - 1) as f64;
        let x = t / duration;
        let sp = 10.0 * x.powi(3) - 15.0 * x.powi(4) + 6.0 * x.powi(5);
        let sv = (30.0 * x.powi(2) - 60.0 * x.powi(3) + 30.0 * x.powi(4)) / duration;
        let sa = (60.0 * x - 180.0 * x.powi(2) + 120.0 * x.powi(3)) / (duration * duration);
        let centre = c0 + travel * sp;
        let vel = travel * sv;
        let acc = travel * sa;
        let mut qs = Vec::new();
        let mut qds = Vec::new();
        let mut qdds = Vec::new();
        for (i, (arm, data)) in s.arms.iter().zip(&mut data).enumerate() {
            let target_world = Placement {
                rotation: grips0[i].rotation,
                translation: grips0[i].translation + travel * sp,
            };
            let target = arm.base().inverse().compose(&target_world);
            let q = inverse_kinematics(
                arm.model(),
                data,
                arm.grip_frame(),
                &target,
                &q_prev[i],
                &IkSettings::default(),
            )?;
            let rt = arm.base().rotation.transpose();
            let vb = rt * vel;
            let ab = rt * acc;
            let qd = joint_velocity_from_twist(
                arm.model(),
                data,
                q.as_slice(),
                arm.grip_frame(),
                &Vector6::new(vb.x, vb.y, vb.z, 0.0, 0.0, 0.0),
                None,
                1e-6,
            )?;
            let qdd = joint_acceleration_from_frame_acceleration(
                arm.model(),
                data,
                q.as_slice(),
                qd.as_slice(),
                arm.grip_frame(),
                &Vector6::new(ab.x, ab.y, ab.z, 0.0, 0.0, 0.0),
                None,
                1e-6,
            )?;
            q_prev[i] = q.as_slice().to_vec();
            qs.push(q.as_slice().to_vec());
            qds.push(qd.as_slice().to_vec());
            qdds.push(qdd.as_slice().to_vec());
        }
        let states: Vec<JointState<'_>> = (0..2)
            .map(|i| JointState {
                q: &qs[i],
                qd: &qds[i],
                qdd: &qdds[i],
            })
            .collect();
        let mut object = ObjectState::at_rest(mass, inertia);
        object.acceleration = acc;
        let p = match problem.as_mut() {
            None => problem.insert(s.cell.problem(object, &centre, &gravity, &states)?),
            Some(p) => {
                s.cell
                    .update_problem(p, &mut scratch, object, &centre, &gravity, &states)?;
                p
            }
        };
        let mut times = Vec::with_capacity(201);
        for _ in 0..201 {
            let t0 = Instant::now();
            let _ = std::hint::black_box(solver.solve(p)?);
            times.push(t0.elapsed().as_secs_f64() * 1e6);
        }
        times.sort_by(f64::total_cmp);
        match solver.solve(p)? {
            LoadOutcome::Optimal(d) => {
                let peak = |i: usize| {
                    let r = &s.cell.robots()[i];
                    d.torques[i]
                        .iter()
                        .zip(r.tau_max().iter())
                        .map(|(t, m)| t.abs() / m)
                        .fold(0.0, f64::max)
                };
                println!(
                    "{t:5.2} {:7.4} {:8.5} {:8.5} {:8.4} {:8.4} {:10.3} {:9.2}",
                    centre.z,
                    d.alpha[0],
                    d.alpha[1],
                    peak(0),
                    peak(1),
                    d.cost,
                    times[100]
                );
            }
            LoadOutcome::Infeasible(reason) => {
                let reason = reason.clone();
                let text = reason.describe(&s.cell).to_string();
                println!("{t:5.2} {:7.4} infeasible: {text}", centre.z);
            }
        }
    }
    Ok(())
}
