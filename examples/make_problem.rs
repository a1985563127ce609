//! Generates a `loadshare solve` problem file from a real cell: two UR5-class arms
//! (`assets/urdf/ur5.urdf`, grip frame `tool0`) facing each other across a 0.3 × 0.2 × 0.2 m box
//! (bases at x = ∓0.6 m, the second rotated by π about z; box centre 0.5 m up; joint
//! configuration from inverse kinematics, see the test fixtures `tests/support/fixtures.rs`),
//! optionally with a Panda (fingers locked) gripping the box's −y face. The box is lifted: its
//! centre accelerates upward at `--lift` m/s² from rest, and each arm's q̈ is the one that gives
//! its tool that acceleration (differential kinematics, `q̇ = 0`), so the instant is a
//! consistent rigid grasp.
//!
//! ```text
//! cargo run --release --example make_problem -- [--mass KG] [--lift M_S2] [--panda] [--out FILE]
//! ```
//! Defaults: `--mass 3 --lift 1 --out assets/scenarios/two_ur5_box.json`. The committed files
//! were made with
//! ```text
//! cargo run --release --example make_problem
//! cargo run --release --example make_problem -- --mass 60 --out assets/scenarios/two_ur5_box_heavy.json
//! cargo run --release --example make_problem -- --panda --out assets/scenarios/two_ur5_panda_box.json
//! ```
//! Each file also carries a `contact_stiffness` (2·10⁵ N/m, 5·10³ N·m/rad per grip, a typical
//! wrist force/torque sensor and flange) so that `solve` reports the stiffness-weighted internal
//! force beside the Euclidean one.
//! Prints the path written and the resultant wrench F (Choi–Lee eq. 2). The file follows the
//! schema of `loadshare solve` (world frame, SI units, `null` for an infinite torque bound).

use std::path::PathBuf;

#[path = "../tests/support/fixtures.rs"]
mod fixtures;

use fixtures::{cuboid_inertia, two_ur5_box, two_ur5_panda_box};
use loadshare::cell::JointState;
use loadshare::dynamics::{Data, joint_acceleration_from_frame_acceleration};
use loadshare::solver::{LoadProblem, ObjectState};
use nalgebra::{Vector3, Vector6};
use serde_json::{Value, json};

/// Translational grip stiffness written to the problem file (N/m).
const GRIP_K_T: f64 = 2.0e5;
/// Rotational grip stiffness written to the problem file (N·m/rad).
const GRIP_K_R: f64 = 5.0e3;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut mass = 3.0;
    let mut lift = 1.0;
    let mut panda = false;
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let mut out = root.join("assets/scenarios/two_ur5_box.json");
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--mass" => mass = args.next().ok_or("--mass needs a value")?.parse()?,
            "--lift" => lift = args.next().ok_or("--lift needs a value")?.parse()?,
            "--panda" => panda = true,
            "--out" => out = PathBuf::from(args.next().ok_or("--out needs a value")?),
            other => return Err(format!("unknown argument `{other}`").into()),
        }
    }
    let ur5 = root.join("assets/urdf/ur5.urdf");
    let mut s = if panda {
        two_ur5_panda_box(
            &ur5,
            &root.join("assets/urdf/panda.urdf"),
            1.2,
            0.3,
            0.2,
            0.5,
            0.5,
        )?
    } else {
        two_ur5_box(&ur5, 1.2, 0.3, 0.2, 0.5)?
    };
    let gravity = Vector3::new(0.0, 0.0, -9.81);
    let acc_world = Vector3::new(0.0, 0.0, lift);
    // q̈ per robot: tool acceleration = box acceleration (pure translation, from rest).
    let mut qs = Vec::new();
    let mut qdds = Vec::new();
    for (arm, q) in s.arms.iter().zip(&s.q) {
        let a = arm.base().rotation.transpose() * acc_world;
        let acc = Vector6::new(a.x, a.y, a.z, 0.0, 0.0, 0.0);
        let zeros = vec![0.0; arm.dof()];
        let qdd = joint_acceleration_from_frame_acceleration(
            arm.model(),
            &mut Data::new(arm.model()),
            q.as_slice(),
            &zeros,
            arm.grip_frame(),
            &acc,
            None,
            1e-6,
        )?;
        qs.push(q.as_slice().to_vec());
        qdds.push(qdd.as_slice().to_vec());
    }
    let zeros: Vec<Vec<f64>> = qs.iter().map(|q| vec![0.0; q.len()]).collect();
    let states: Vec<JointState<'_>> = (0..qs.len())
        .map(|i| JointState {
            q: &qs[i],
            qd: &zeros[i],
            qdd: &qdds[i],
        })
        .collect();
    let mut object = ObjectState::at_rest(mass, cuboid_inertia(mass, &s.dims));
    object.acceleration = acc_world;
    let problem: LoadProblem = s
        .cell
        .problem(object.clone(), &s.centre, &gravity, &states)?;
    let bound = |x: f64| if x.is_finite() { json!(x) } else { Value::Null };
    let robots: Vec<Value> = problem
        .robots()
        .iter()
        .map(|r| {
            json!({
                "jacobian": (0..6).map(|k| r.jacobian.row(k).iter().copied().collect::<Vec<_>>()).collect::<Vec<_>>(),
                "offset": [r.offset.x, r.offset.y, r.offset.z],
                "u": r.bias.as_slice(),
                "tau_min": r.tau_min.iter().map(|&x| bound(x)).collect::<Vec<_>>(),
                "tau_max": r.tau_max.iter().map(|&x| bound(x)).collect::<Vec<_>>(),
                "weights": r.weights.as_slice(),
            })
        })
        .collect();
    let i = &object.inertia;
    let doc = json!({
        "gravity": [gravity.x, gravity.y, gravity.z],
        "object": {
            "mass": mass,
            "inertia": (0..3).map(|r| [i[(r, 0)], i[(r, 1)], i[(r, 2)]]).collect::<Vec<_>>(),
            "acceleration": [acc_world.x, acc_world.y, acc_world.z],
            "angular_velocity": [0.0, 0.0, 0.0],
            "angular_acceleration": [0.0, 0.0, 0.0],
        },
        "robots": robots,
        // Grip stiffness K_i per robot (diagonal: 3 translational N/m, 3 rotational N·m/rad),
        // for the stiffness-weighted internal force (Mercorelli): a stiff wrist force/torque
        // sensor and flange, of the order of an industrial arm's at its tool.
        "contact_stiffness": vec![[GRIP_K_T, GRIP_K_T, GRIP_K_T, GRIP_K_R, GRIP_K_R, GRIP_K_R]; problem.num_robots()],
    });
    if let Some(dir) = out.parent() {
        std::fs::create_dir_all(dir)?;
    }
    std::fs::write(&out, serde_json::to_string_pretty(&doc)? + "\n")?;
    let w = problem.wrench();
    println!("wrote {}", out.display());
    println!(
        "F = [{:.4}, {:.4}, {:.4}, {:.4}, {:.4}, {:.4}] (N, N·m, world, at the box centre)",
        w[0], w[1], w[2], w[3], w[4], w[5]
    );
    Ok(())
}
