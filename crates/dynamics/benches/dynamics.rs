//! criterion benchmarks `<robot>/<algorithm>` of the dynamics algorithms, set up like
//! Pinocchio's timing harness (`shared/tools/pinref/bench.cpp`) so the medians compare:
//! 1000 random states (q uniform within the joint limits, [−π, π] where unbounded;
//! q̇, q̈ uniform in [−2, 2]; τ = RNEA(q, q̇, q̈) so that ABA's problem is well posed); one
//! criterion iteration is a pass over all states, the reported time is per call (the median
//! pass of each sample, see `bench_robot`).
//!
//! Robots: `ur5` = `assets/urdf/ur5.urdf` (frame `tool0`), `panda` = `assets/urdf/panda.urdf`
//! (frame `panda_hand`, 9 DoF with the two finger joints) and `panda7` (the same with the
//! finger joints locked at 0: the 7-DoF arm). Override the files with `LOADSHARE_BENCH_UR5` /
//! `LOADSHARE_BENCH_PANDA` and the frames with `LOADSHARE_BENCH_UR5_FRAME` /
//! `LOADSHARE_BENCH_PANDA_FRAME`.
//!
//! ```sh
//! cargo bench -p loadshare-dynamics --bench dynamics -- --warm-up-time 1 --measurement-time 3
//! ```

use criterion::{Criterion, criterion_group, criterion_main};
use loadshare_dynamics::*;
use nalgebra::Vector3;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use std::f64::consts::PI;
use std::hint::black_box;
use std::time::Instant;

const N_STATES: usize = 1000;

struct States {
    q: Vec<Vec<f64>>,
    qd: Vec<Vec<f64>>,
    qdd: Vec<Vec<f64>>,
    tau: Vec<Vec<f64>>,
}

fn states(model: &Model, data: &mut Data, g: &Vector3<f64>) -> States {
    let mut rng = StdRng::seed_from_u64(1);
    let n = model.nv();
    let mut s = States {
        q: vec![],
        qd: vec![],
        qdd: vec![],
        tau: vec![],
    };
    for _ in 0..N_STATES {
        let q: Vec<f64> = model
            .joints
            .iter()
            .map(|j| {
                let (lo, hi) = if j.limits.lower.is_finite() && j.limits.upper.is_finite() {
                    (j.limits.lower, j.limits.upper)
                } else {
                    (-PI, PI)
                };
                lo + (hi - lo) * rng.random::<f64>()
            })
            .collect();
        let qd: Vec<f64> = (0..n).map(|_| rng.random_range(-2.0..2.0)).collect();
        let qdd: Vec<f64> = (0..n).map(|_| rng.random_range(-2.0..2.0)).collect();
        let tau = rnea(model, data, &q, &qd, &qdd, g, &[])
            .expect("state dimensions")
            .as_slice()
            .to_vec();
        s.q.push(q);
        s.qd.push(qd);
        s.qdd.push(qdd);
        s.tau.push(tau);
    }
    s
}

fn asset(env: &str, default: &str) -> String {
    std::env::var(env)
        .unwrap_or_else(|_| format!("{}/../../assets/urdf/{default}", env!("CARGO_MANIFEST_DIR")))
}

fn bench_robot(c: &mut Criterion, robot: &str, path: &str, frame_name: &str, lock: &[&str]) {
    let model = match Model::from_urdf_file(path, &Default::default()).and_then(|m| {
        if lock.is_empty() {
            Ok(m)
        } else {
            m.reduced_at_zero(lock)
        }
    }) {
        Ok(m) => m,
        // A bench that silently loses its robot would hide a regression: fail loudly.
        Err(e) => panic!("bench {robot}: cannot load the model: {e}"),
    };
    let Some(frame) = model.frame_id(frame_name) else {
        panic!("bench {robot}: no frame {frame_name}");
    };
    let g = Vector3::new(0.0, 0.0, -9.81);
    let mut data = Data::new(&model);
    let s = states(&model, &mut data, &g);
    let mut time =
        |c: &mut Criterion, algorithm: &str, f: &mut dyn FnMut(&mut Data, usize) -> bool| {
            c.bench_function(&format!("{robot}/{algorithm}"), |b| {
                // One criterion iteration = one pass over the N_STATES states, as in
                // Pinocchio's harness. The sample's duration is `iters` × the MEDIAN pass, so
                // that passes during which the (shared, busy) machine preempted us do not
                // count: the robust statistic bench_native reports. Reported time is per call.
                b.iter_custom(|iters| {
                    let mut passes = Vec::with_capacity(iters as usize);
                    for _ in 0..iters {
                        let t0 = Instant::now();
                        for i in 0..N_STATES {
                            black_box(f(&mut data, i));
                        }
                        passes.push(t0.elapsed());
                    }
                    passes.sort();
                    passes[passes.len() / 2] * iters as u32 / N_STATES as u32
                })
            });
        };
    time(c, "rnea", &mut |d, i| {
        rnea(&model, d, &s.q[i], &s.qd[i], &s.qdd[i], &g, &[]).is_ok()
    });
    time(c, "crba", &mut |d, i| crba(&model, d, &s.q[i]).is_ok());
    time(c, "jacobian", &mut |d, i| {
        frame_jacobian(
            &model,
            d,
            &s.q[i],
            frame,
            None,
            ReferenceFrame::LocalWorldAligned,
        )
        .is_ok()
    });
    time(c, "fk", &mut |d, i| {
        forward_kinematics(&model, d, &s.q[i]).is_ok()
    });
    time(c, "aba", &mut |d, i| {
        aba(&model, d, &s.q[i], &s.qd[i], &s.tau[i], &g).is_ok()
    });
    time(c, "nle", &mut |d, i| {
        nonlinear(&model, d, &s.q[i], &s.qd[i], &g).is_ok()
    });
    time(c, "coriolis", &mut |d, i| {
        coriolis_matrix(&model, d, &s.q[i], &s.qd[i]).is_ok()
    });
    time(c, "jdot_qd", &mut |d, i| {
        frame_jdot_qd(&model, d, &s.q[i], &s.qd[i], frame).is_ok()
    });
}

fn benches(c: &mut Criterion) {
    let ur5 = asset("LOADSHARE_BENCH_UR5", "ur5.urdf");
    let ur5_frame = std::env::var("LOADSHARE_BENCH_UR5_FRAME").unwrap_or_else(|_| "tool0".into());
    bench_robot(c, "ur5", &ur5, &ur5_frame, &[]);
    let panda = asset("LOADSHARE_BENCH_PANDA", "panda.urdf");
    let panda_frame =
        std::env::var("LOADSHARE_BENCH_PANDA_FRAME").unwrap_or_else(|_| "panda_hand".into());
    bench_robot(c, "panda", &panda, &panda_frame, &[]);
    // The 7-DoF arm: fingers locked at 0 (bench_native ... --lock panda_finger_joint1,...).
    bench_robot(
        c,
        "panda7",
        &panda,
        &panda_frame,
        &["panda_finger_joint1", "panda_finger_joint2"],
    );
}

criterion_group!(dynamics, benches);
criterion_main!(dynamics);
