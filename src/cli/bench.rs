//! `loadshare bench`: median ns per call of the dynamics algorithms, timed the way
//! Pinocchio's timing harness (`shared/tools/pinref/bench.cpp`) does, so the two can be compared
//! side by side on the same machine:
//!
//! `n` random states (q uniform in the position limits, [−π, π] where a joint has none or where
//! a bound is beyond ±1e6, an "unlimited" sentinel such as ±1e16; q̇, q̈ uniform in [−2, 2];
//! τ = RNEA(q, q̇, q̈) so that ABA returns q̈). One repetition of an algorithm
//! is one loop calling it once per state, timed as a whole and divided by `n`. Repetitions are
//! round-robin over the algorithms after one untimed warm-up round, and the median over `reps`
//! repetitions is reported (min and max too). Every result is read back (`black_box`), so no call
//! can be optimised away.
//!
//! `jacobian` is the named frame's world-aligned Jacobian from `q`, including the forward
//! kinematics of the joints supporting it (Pinocchio's `computeFrameJacobian`).
//!
//! Limits (README, "Limits and hostile input"): at most `--max-dof` degrees of freedom,
//! `--n` × DoF at most [`guard::MAX_BENCH_ENTRIES`], `--reps` at most [`guard::MAX_BENCH_REPS`].

use std::hint::black_box;
use std::path::{Path, PathBuf};
use std::time::Instant;

use loadshare_dynamics::{
    Data, FrameId, Model, ReferenceFrame, aba, coriolis_matrix, crba, forward_kinematics,
    frame_jacobian, rnea,
};
use nalgebra::Vector3;
use rand::{Rng, SeedableRng, rngs::StdRng};
use serde_json::{Map, Value, json};

use super::{CliError, emit, guard, robot};

/// Sampling and repetition settings.
pub struct BenchOptions {
    /// States per timed loop.
    pub n: usize,
    /// Timed repetitions.
    pub reps: usize,
    /// Seed of the states.
    pub seed: u64,
    /// Most degrees of freedom accepted.
    pub max_dof: usize,
}

/// Median, min and max ns per call.
#[derive(Clone, Copy, Debug)]
pub struct Stats {
    /// Median over the repetitions.
    pub median: f64,
    /// Fastest repetition.
    pub min: f64,
    /// Slowest repetition.
    pub max: f64,
}

fn stats(mut t: Vec<f64>) -> Stats {
    t.sort_by(f64::total_cmp);
    let k = t.len();
    let median = if k % 2 == 1 {
        t[k / 2]
    } else {
        0.5 * (t[k / 2 - 1] + t[k / 2])
    };
    Stats {
        median,
        min: t[0],
        max: t[k - 1],
    }
}

struct States {
    q: Vec<Vec<f64>>,
    qd: Vec<Vec<f64>>,
    qdd: Vec<Vec<f64>>,
    tau: Vec<Vec<f64>>,
}

/// Position bounds beyond this magnitude are treated as absent when sampling.
const SENTINEL: f64 = 1e6;

fn sample(model: &Model, n: usize, seed: u64, g: &Vector3<f64>) -> Result<States, CliError> {
    let mut rng = StdRng::seed_from_u64(seed);
    let nv = model.nv();
    let mut s = States {
        q: Vec::with_capacity(n),
        qd: Vec::with_capacity(n),
        qdd: Vec::with_capacity(n),
        tau: Vec::with_capacity(n),
    };
    let mut data = Data::new(model);
    for _ in 0..n {
        let q: Vec<f64> = model
            .joints
            .iter()
            .map(|j| {
                let (lo, hi) = (j.limits.lower, j.limits.upper);
                // Bounds beyond ±1e6 are "unlimited" sentinels (±1e16 in published URDFs);
                // sampling them would overflow the range (1e308 − (−1e308) = inf).
                let (lo, hi) = if lo.abs() <= SENTINEL && hi.abs() <= SENTINEL && lo < hi {
                    (lo, hi)
                } else {
                    (-std::f64::consts::PI, std::f64::consts::PI)
                };
                rng.random_range(lo..=hi)
            })
            .collect();
        let qd: Vec<f64> = (0..nv).map(|_| rng.random_range(-2.0..=2.0)).collect();
        let qdd: Vec<f64> = (0..nv).map(|_| rng.random_range(-2.0..=2.0)).collect();
        let tau = rnea(model, &mut data, &q, &qd, &qdd, g, &[])?
            .as_slice()
            .to_vec();
        s.q.push(q);
        s.qd.push(qd);
        s.qdd.push(qdd);
        s.tau.push(tau);
    }
    Ok(s)
}

/// The algorithms timed, in the order of the report.
pub const ALGORITHMS: [&str; 6] = ["fk", "jacobian", "rnea", "crba", "aba", "coriolis"];

/// Times every algorithm; returns `(name, stats)` in [`ALGORITHMS`] order.
pub fn measure(
    model: &Model,
    frame: FrameId,
    opts: &BenchOptions,
) -> Result<Vec<(&'static str, Stats)>, CliError> {
    if opts.n == 0 || opts.reps == 0 {
        return Err(CliError::Input("--n and --reps must be at least 1".into()));
    }
    if model.nv() == 0 {
        return Err(CliError::Input(format!(
            "robot {:?} has no moving joint: nothing to time",
            model.name
        )));
    }
    guard::check_limit(
        || format!("robot {:?}: degrees of freedom", model.name),
        model.nv(),
        opts.max_dof,
        " (--max-dof)",
    )?;
    guard::check_limit(
        || format!("--n × degrees of freedom ({} × {})", opts.n, model.nv()),
        opts.n.saturating_mul(model.nv()),
        guard::MAX_BENCH_ENTRIES,
        " (the random states are kept in memory)",
    )?;
    guard::check_limit(|| "--reps".into(), opts.reps, guard::MAX_BENCH_REPS, "")?;
    let g = Vector3::new(0.0, 0.0, -9.81);
    let s = sample(model, opts.n, opts.seed, &g)?;
    let mut data = Data::new(model);
    // Validate every call once (typed errors), so the timed loops can unwrap nothing.
    forward_kinematics(model, &mut data, &s.q[0])?;
    frame_jacobian(
        model,
        &mut data,
        &s.q[0],
        frame,
        None,
        ReferenceFrame::LocalWorldAligned,
    )?;
    aba(model, &mut data, &s.q[0], &s.qd[0], &s.tau[0], &g)?;
    crba(model, &mut data, &s.q[0])?;
    coriolis_matrix(model, &mut data, &s.q[0], &s.qd[0])?;

    let n = opts.n;
    let mut sink = 0.0;
    let mut time = |f: &mut dyn FnMut(usize, &mut Data) -> f64, data: &mut Data| {
        let t0 = Instant::now();
        for i in 0..n {
            sink += f(i, black_box(&mut *data));
        }
        t0.elapsed().as_nanos() as f64 / n as f64
    };
    let mut fk = |i: usize, d: &mut Data| {
        let _ = forward_kinematics(model, d, black_box(&s.q[i]));
        d.world_from_joint[0].translation.x
    };
    let mut jac = |i: usize, d: &mut Data| {
        frame_jacobian(
            model,
            d,
            black_box(&s.q[i]),
            frame,
            None,
            ReferenceFrame::LocalWorldAligned,
        )
        .map(|j| j[(0, 0)])
        .unwrap_or(0.0)
    };
    let mut rn = |i: usize, d: &mut Data| {
        rnea(model, d, black_box(&s.q[i]), &s.qd[i], &s.qdd[i], &g, &[])
            .map(|t| t[0])
            .unwrap_or(0.0)
    };
    let mut cr = |i: usize, d: &mut Data| {
        crba(model, d, black_box(&s.q[i]))
            .map(|m| m[(0, 0)])
            .unwrap_or(0.0)
    };
    let mut ab = |i: usize, d: &mut Data| {
        aba(model, d, black_box(&s.q[i]), &s.qd[i], &s.tau[i], &g)
            .map(|a| a[0])
            .unwrap_or(0.0)
    };
    let mut co = |i: usize, d: &mut Data| {
        coriolis_matrix(model, d, black_box(&s.q[i]), &s.qd[i])
            .map(|c| c[(0, 0)])
            .unwrap_or(0.0)
    };
    let mut t: Vec<Vec<f64>> = vec![Vec::with_capacity(opts.reps); ALGORITHMS.len()];
    for r in 0..=opts.reps {
        let x = [
            time(&mut fk, &mut data),
            time(&mut jac, &mut data),
            time(&mut rn, &mut data),
            time(&mut cr, &mut data),
            time(&mut ab, &mut data),
            time(&mut co, &mut data),
        ];
        if r == 0 {
            continue; // warm-up round
        }
        for (k, v) in x.into_iter().enumerate() {
            t[k].push(v);
        }
    }
    black_box(sink);
    Ok(ALGORITHMS
        .iter()
        .copied()
        .zip(t.into_iter().map(stats))
        .collect())
}

/// Runs `bench`.
pub fn run(
    urdf: Option<&Path>,
    package_dirs: &[PathBuf],
    frame: Option<&str>,
    opts: &BenchOptions,
    lock: &[String],
    json: bool,
) -> Result<(), CliError> {
    let model = robot::load(urdf, package_dirs, lock)?;
    let frame_id = robot::frame(&model, urdf, frame)?;
    let res = measure(&model, frame_id, opts)?;
    let mut med = Map::new();
    let mut all = Map::new();
    for (name, s) in &res {
        med.insert((*name).into(), json!((s.median * 10.0).round() / 10.0));
        all.insert(
            (*name).into(),
            json!({"median": s.median, "min": s.min, "max": s.max}),
        );
    }
    let doc = json!({
        "robot": model.name,
        "dof": model.nv(),
        "frame": model.frames[frame_id].name,
        "median_ns": Value::Object(med),
        "stats": Value::Object(all),
        "n_states": opts.n,
        "reps": opts.reps,
        "seed": opts.seed,
    });
    // The text report prints the same numbers.
    guard::check_output(&doc, "", &[])?;
    if json {
        emit(&doc.to_string())?;
    } else {
        use std::fmt::Write;
        let mut s = String::new();
        let _ = writeln!(
            s,
            "{} ({} DoF), frame {}: median ns per call over {} states, {} repetitions",
            model.name,
            model.nv(),
            model.frames[frame_id].name,
            opts.n,
            opts.reps
        );
        for (name, st) in &res {
            let _ = writeln!(
                s,
                "  {:<9} {:>10.1} ns   (min {:.1}, max {:.1})",
                name, st.median, st.min, st.max
            );
        }
        emit(s.trim_end())?;
    }
    Ok(())
}
