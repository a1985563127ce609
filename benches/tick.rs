//! Where a control tick's time goes, on the embedded default scenario (two UR5-class arms):
//! the world step of the two-arm cell alone (constant torques; actuation, Rapier, sensing), the
//! bare Rapier step of the same world, one planning step of both arms, one cell update + exact
//! solve, the closed-loop tick (default solver effort and one PGS iteration), the runner's own
//! world stepped bare and whole (`runner_rapier_step_two_ur5`, `runner_world_step_two_ur5`:
//! the tick's overhead split into the world's stages and ours), and a whole run (its
//! real-time factor is printed).
//!
//! `cargo bench --bench tick`

use criterion::{Criterion, criterion_group, criterion_main};
use loadshare::cell::{CellRobot, CooperativeCell, JointState};
use loadshare::plan::{ArmPlanner, ObjectTrajectory};
use loadshare::run::{Runner, run};
use loadshare::scenario::{CellSpec, DEFAULT_SCENARIO, UrdfSource, load_default, load_str};
use loadshare::solver::{LoadSolver, ObjectState};
use loadshare::summary::SummaryAccumulator;
use loadshare::world::{GraspSpec, RobotSpec, WorldBuilder, WorldSettings};
use std::hint::black_box;

/// Benches `step` on the runner of `config` (streaming, as `run` does) after 100 of its ticks:
/// the run's own world and settings, in the state the tick leaves them.
fn bench_warm_runner(
    c: &mut Criterion,
    name: &str,
    config: &CellSpec,
    mut step: impl FnMut(&mut Runner<'_>),
) {
    c.bench_function(name, |bch| {
        let cfg = config.clone().with_ticks(200).unwrap();
        let mut sink = SummaryAccumulator::new(0.0);
        let mut runner = Runner::streaming(&cfg, &mut sink).unwrap();
        for _ in 0..100 {
            runner.tick().unwrap();
        }
        bch.iter(|| step(&mut runner))
    });
}

fn bench(c: &mut Criterion) {
    let config = load_default().expect("embedded scenario");
    let trajectory = ObjectTrajectory::new(config.waypoints());
    let mut arms: Vec<ArmPlanner> = config.arms().iter().map(ArmPlanner::new).collect();
    let s0 = trajectory.sample(0.0);
    let q0: Vec<Vec<f64>> = arms
        .iter_mut()
        .map(|a| a.start(&s0).unwrap().q.as_slice().to_vec())
        .collect();

    // Cell update + exact solve.
    // The actuators' full bounds (no margin left to the feedback): the bare solve.
    let mut cell = CooperativeCell::from_robots(
        config
            .arms()
            .iter()
            .map(|a| CellRobot::new(a, 0.0))
            .collect(),
    );
    let zero = vec![0.0; 6];
    let states: Vec<JointState<'_>> = q0
        .iter()
        .map(|q| JointState {
            q,
            qd: &zero,
            qdd: &zero,
        })
        .collect();
    let g = *config.gravity();
    let object = ObjectState::at_rest(config.object().mass(), *config.object().inertia());
    let mut problem = cell
        .problem(object.clone(), &s0.position, &g, &states)
        .unwrap();
    let mut scratch = Vec::new();
    let mut solver = LoadSolver::new();
    // The Rapier step of the cell alone.
    let mut b = WorldBuilder::new(
        WorldSettings::default(),
        config.object().clone(),
        s0.placement(),
    );
    let world_arms: Vec<_> = config
        .arms()
        .iter()
        .zip(&q0)
        .map(|(r, q)| {
            b.robot(RobotSpec {
                name: r.name().to_string(),
                model: std::sync::Arc::clone(r.model()),
                base: *r.base(),
                q0: q.clone(),
            })
        })
        .collect();
    for (r, &robot) in config.arms().iter().zip(&world_arms) {
        b.grasp(GraspSpec {
            robot,
            frame: r.grip_frame(),
            grip_in_object: *r.grip_in_object(),
        });
    }
    let mut world = b.build().unwrap();
    // Held at rest by the static distribution (and the default servo on q0).
    let hold = solver
        .solve(&problem)
        .unwrap()
        .optimal()
        .unwrap()
        .torques
        .clone();
    for (i, (tau, &arm)) in hold.iter().zip(&world_arms).enumerate() {
        world.set_torques(arm, tau.as_slice()).unwrap();
        world
            .set_servo(arm, &q0[i], &zero, &[200.0; 6], &[5.0; 6])
            .unwrap();
    }
    world.step().unwrap();
    println!(
        "world_step_two_ur5: {} collider pairs tracked by the narrow phase",
        world.tracked_pairs()
    );
    c.bench_function("world_step_two_ur5", |bch| {
        bch.iter(|| {
            world.step().unwrap();
        })
    });
    // The bare Rapier step of the same world (PhysicsPipeline::step alone: no actuation, no
    // sensing): the denominator of the tick's overhead ratio.
    c.bench_function("rapier_step_two_ur5", |bch| {
        bch.iter(|| {
            world.step_rapier_only();
        })
    });

    // Planning: both arms, one tick (a slow lift so that 1e5 iterations stay in reach).
    let mut t = 0.0;
    c.bench_function("plan_step_two_ur5", |bch| {
        bch.iter(|| {
            t = (t + 1e-3) % 1.4;
            let s = trajectory.sample(t);
            for a in arms.iter_mut() {
                black_box(a.step(&s, 1e-3).unwrap());
            }
        })
    });

    c.bench_function("cell_update_and_solve_two_ur5", |bch| {
        bch.iter(|| {
            cell.update_problem(
                &mut problem,
                &mut scratch,
                object.clone(),
                &s0.position,
                &g,
                &states,
            )
            .unwrap();
            black_box(solver.solve(&problem).unwrap().optimal().is_some());
        })
    });

    // One closed-loop tick (cell + solve + feedback + Rapier step + sensing + recording; the plan
    // and the pre-roll are done by Runner::new and not timed), with the default solver effort
    // (4 PGS iterations) and with Rapier's default of one: the cost of converged grasps.
    let one_pgs = load_str(
        &DEFAULT_SCENARIO.replacen("pgs_iterations = 4", "pgs_iterations = 1", 1),
        "two_ur5_lift_turn, 1 PGS iteration",
        &UrdfSource::Embedded,
    )
    .expect("embedded scenario");
    assert_eq!(one_pgs.pgs_iterations(), 1);
    // And with one iteration of Rapier's relax pass (its own default; ours is 0).
    let relaxed = load_str(
        &DEFAULT_SCENARIO.replacen(
            "pgs_iterations = 4",
            "pgs_iterations = 4\nstabilization_iterations = 1",
            1,
        ),
        "two_ur5_lift_turn, 1 stabilisation iteration",
        &UrdfSource::Embedded,
    )
    .expect("embedded scenario");
    assert_eq!(relaxed.stabilization_iterations(), 1);
    for (name, cfg) in [
        ("runner_tick_two_ur5", &config),
        ("runner_tick_two_ur5_pgs1", &one_pgs),
        ("runner_tick_two_ur5_stab1", &relaxed),
    ] {
        c.bench_function(name, |bch| {
            bch.iter_custom(|iters| {
                let cfg = cfg.clone().with_ticks(iters.max(1) as usize).unwrap();
                // Streaming to the summary, as `loadshare run` does: the records' buffers are
                // reused chunk after chunk (an in-memory run's growing records would add the
                // kernel's first-touch page faults to every tick).
                let mut sink = SummaryAccumulator::new(0.0);
                let mut runner = Runner::streaming(&cfg, &mut sink).unwrap();
                for _ in 0..iters {
                    black_box(runner.tick().unwrap());
                }
                // The loop's own time, as the real-time factor counts it: without the
                // hand-overs (each chunk's arm-dynamics estimate, done off the tick).
                std::time::Duration::from_secs_f64(runner.loop_time())
            })
        });
    }

    // The bare Rapier step of the runner's own world (its settings, after some ticks of the
    // run): tick / this is the tick's overhead ratio (issue #17 asks ≤ 1.15).
    bench_warm_runner(c, "runner_rapier_step_two_ur5", &config, |r| {
        r.step_rapier_only()
    });
    // The whole world step of the same world (actuation, Rapier, sensing) with the last
    // tick's commands: between the bare step and the tick, the world's own share of the
    // tick's overhead.
    bench_warm_runner(c, "runner_world_step_two_ur5", &config, |r| {
        r.step_world_only().unwrap()
    });

    // A whole run (2.5 s simulated): the real-time factor.
    let mut group = c.benchmark_group("whole_run");
    group.sample_size(10);
    group.bench_function("two_ur5_lift_turn", |bch| {
        bch.iter(|| {
            let out = run(&config, |_, _| {}).unwrap();
            black_box(out.records.len())
        })
    });
    group.finish();
    let out = run(&config, |_, _| {}).unwrap();
    let sim = out.records.len() as f64 * config.dt();
    println!(
        "two_ur5_lift_turn: {:.2} s simulated, loop {:.3} s (real-time factor {:.1}x), planning {:.3} s",
        sim,
        out.records.wall_time,
        sim / out.records.wall_time,
        out.records.plan_time
    );
}

criterion_group!(benches, bench);
criterion_main!(benches);
