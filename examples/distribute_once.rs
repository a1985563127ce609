//! One instant of cooperative carrying, end to end: two UR5-class arms (URDF
//! `assets/urdf/ur5.urdf`) hold a box that accelerates upward and turns; the Choi–Lee solver
//! shares the load, and the result is read back as shares, joint torques, grip wrenches and
//! internal forces, then compared with the distributions that allow internal forces.
//!
//! ```text
//! cargo run --release --example distribute_once
//! ```
//!
//! # The cell and the instant
//! The cell is `two_ur5_box` of the test fixtures (`tests/support/fixtures.rs`): bases at
//! x = ∓0.6 m (`ur5_b` rotated by π about z), a 4 kg solid box of 0.3 × 0.2 × 0.2 m between the
//! two `tool0` frames, centre at (0, 0, 0.45) m, so the grips are at x = ∓0.15 m. At the
//! instant shown the box centre has zero velocity and accelerates upward at
//! p̈ = (0, 0, 1) m/s², while the box turns about the vertical axis through its centre with
//! ω = (0, 0, 0.5) rad/s and ω̇ = (0, 0, 1) rad/s². Each arm's (q, q̇, q̈) is consistent with
//! the rigid grasp: the planner of `loadshare::plan` (`ArmPlanner::start`, from the arm's spec)
//! solves q by inverse kinematics of the grip pose, seeded with the fixture's grasp
//! configuration, and q̇ and q̈ by differential kinematics of the grip motion
//! `v_g = ω × ρ`, `a_g = p̈ + ω̇ × ρ + ω × (ω × ρ)` (ρ = grip − centre). The cell
//! (`CooperativeCell::problem`) turns this into the Choi–Lee problem (eq. 1–8), and
//! `LoadSolver` solves it exactly (reduction + quadratic knapsack, eq. 10–18).
//!
//! # What is printed
//! 1. The resultant wrench F = [m (p̈ − g); I ω̇ + ω × I ω] the arms must apply on the box
//!    (eq. 2), and each grip's position and offset r_i from the centre.
//! 2. The shares α_i (eq. 10: robot i applies h_i = α_i F at the centre), the cost
//!    Φ = Σ τ_iᵀ Q_i τ_i (eq. 8, unit weights, N²·m²) and which share bounds are active.
//! 3. Per robot and joint: the bias torque u = D q̈ + H + G (eq. 5, what the arm needs for its
//!    own motion), the joint torque τ = u + α_i J_iᵀ R_i⁻¹ F, its bound (±effort from the URDF)
//!    and τ as a percentage of the bound it points towards (100 % = saturated). A cross-check
//!    recomputes τ with the arm's own RNEA and the grip wrench as external wrench.
//! 4. Each grip wrench F_i = R_i⁻¹ α_i F: force (N) and moment (N·m) that robot i applies **on
//!    the box**, world axes, moment about the grip point.
//! 5. The internal part of the grip wrenches under each definition
//!    (`loadshare::solver::internal_force_report`): Euclidean (I − G⁺G)F, stiffness-weighted
//!    (I − K Gᵀ(G K Gᵀ)⁻¹G)F for a contact stiffness K_i = diag(1e5 N/m ×3, 1e3 N·m/rad ×3),
//!    the same for the stiffness K_i = α_i R_i⁻¹ R_i⁻ᵀ, and Choi–Lee's own residual.
//! 6. A table comparing the methods of `LoadSolver::with_method`: exact and Clarabel on the reduced
//!    problem (zero internal force), Clarabel on the full problem (eq. 9, internal forces
//!    allowed, bounds kept) and the weighted pseudo-inverse (eq. 9 without bounds): cost, shares
//!    (β_i = h_iᵀF/FᵀF for the full methods), peak torque ratio, the three internal-force
//!    measures, and whether the torque bounds hold. Then the full optimum's grip wrenches: it
//!    costs far less because it squeezes the box (≈ 20 N along x) and bends it (≈ 16 N·m about
//!    y): the arms lean on each other, which almost unloads the shoulders (−24.5 → 0.9 N·m) and
//!    lowers the elbows (−30.3 → −12.9 N·m) at the price of wrist 1 (−4.8 → 12.0 N·m, 43 % of
//!    its bound). That is precisely the internal force the zero-internal-force strategy
//!    excludes.
//!
//! # Why "zero internal force" has a non-zero internal moment
//! Choi–Lee call a distribution free of internal force when every robot's wrench **at the
//! reference point** is a non-negative share of the resultant, h_i = α_i F: nothing cancels
//! there. The grasp-matrix definitions measure the wrenches **at the grip points**: F_int is the
//! part of the stacked F_i in ker G (zero net force and moment on the box). Moving h_i = α_i F
//! from the centre to a grip at offset r_i adds a moment: F_i = [α_i f; α_i m − r_i × α_i f].
//! Here f is mostly vertical and r_i = ∓0.15 m along x, so each arm holds, on top of its share
//! of the weight, a moment ±0.15 m × (its vertical force) about y, as if it carried its share
//! alone. The two moments are equal and opposite (α_1 = α_2 = ½ by the cell's symmetry): they
//! bend the box between the two wrists and cancel, which is exactly an element of ker G. The
//! minimum-norm split G⁺F does not need them (two upward forces at ±r already balance), so the
//! Euclidean projection (I − G⁺G)F is essentially that moment pair, a few N·m. The same holds,
//! with other numbers, for the stiffness-weighted projector with a physical contact stiffness;
//! it vanishes only for the stiffness K_i = α_i R_i⁻¹ R_i⁻ᵀ that is tailored to the α split
//! (see the module docs of `loadshare_solver::internal`). Which definition is "right" depends
//! on what loads the grasp: a rigid box does not care, a compliant one or the grippers feel the
//! bending pair.
//!
//! # Frames and units
//! Everything printed is in the world frame (z up, m), SI units: N, N·m, rad, s; wrenches are
//! force first. Joint torques are in N·m, in each arm's model joint order. Note that the
//! Euclidean norms of stacked [N; N·m] vectors mix units (they change with the length unit);
//! the stiffness-weighted "energy norm" √(F_intᵀ K⁻¹ F_int) is in √J.

use std::path::PathBuf;

#[path = "../tests/support/fixtures.rs"]
mod fixtures;

use fixtures::{cuboid_inertia, two_ur5_box};
use loadshare::cell::JointState;
use loadshare::plan::{ArmPlanner, ObjectSample};
use loadshare::solver::{
    AlphaBoundSource, InternalComponent, LoadMethod, LoadOutcome, LoadSolver, ObjectState,
    SolverSettings, internal_force_report, wrench_transfer_inverse,
};
use nalgebra::{DMatrix, DVector, Matrix3, Vector3, Vector6};

/// Contact stiffness used for the stiffness-weighted internal force: N/m and N·m/rad.
const CONTACT_STIFFNESS: (f64, f64) = (1.0e5, 1.0e3);

/// `x` with `prec` decimals in `width` characters, without a "-0.000".
fn num(x: f64, width: usize, prec: usize) -> String {
    let half_ulp = 0.5 * 10f64.powi(-(prec as i32));
    let x = if x.abs() < half_ulp { 0.0 } else { x };
    format!("{x:>width$.prec$}")
}

/// `(x, y, z)` with `prec` decimals.
fn vec3(v: &Vector3<f64>, prec: usize) -> String {
    let w = prec + 5;
    format!(
        "({}, {}, {})",
        num(v.x, w, prec),
        num(v.y, w, prec),
        num(v.z, w, prec)
    )
}

/// A wrench `[f; m]` as `f = (…) N, m = (…) N·m`.
fn wrench(w: &Vector6<f64>, prec: usize) -> String {
    format!(
        "f = {} N   m = {} N·m",
        vec3(&w.fixed_rows::<3>(0).into_owned(), prec),
        vec3(&w.fixed_rows::<3>(3).into_owned(), prec)
    )
}

/// A small residual in scientific notation, anything else with 3 decimals.
fn short(x: f64) -> String {
    if x.abs() < 1e-3 {
        format!("{x:.1e}")
    } else {
        format!("{x:.3}")
    }
}

/// |τ| as a fraction of the bound it points towards (τ_max if τ ≥ 0, τ_min if τ < 0).
fn bound_ratio(tau: f64, tau_min: f64, tau_max: f64) -> f64 {
    if tau >= 0.0 {
        tau / tau_max
    } else {
        tau / tau_min
    }
}

/// Block-diagonal 6l × 6l stiffness from per-contact 6 × 6 blocks.
fn block_diagonal(blocks: &[DMatrix<f64>]) -> DMatrix<f64> {
    let n = 6 * blocks.len();
    let mut k = DMatrix::zeros(n, n);
    for (i, b) in blocks.iter().enumerate() {
        k.view_mut((6 * i, 6 * i), (6, 6)).copy_from(b);
    }
    k
}

fn print_component(label: &str, names: &[String], c: &InternalComponent, energy: bool) {
    println!("  {label}");
    for (name, w) in names.iter().zip(&c.per_contact) {
        println!("    {name:<6} {}", wrench(w, 3));
    }
    if energy {
        println!(
            "    norm {:.3} (stacked [N; N·m]), energy norm √(F_intᵀK⁻¹F_int) = {:.3e} √J",
            c.norm, c.metric_norm
        );
    } else {
        println!("    norm {:.3} (stacked [N; N·m])", c.norm);
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let mut s = two_ur5_box(&root.join("assets/urdf/ur5.urdf"), 1.2, 0.3, 0.2, 0.45)?;
    let gravity = Vector3::new(0.0, 0.0, -9.81);
    let mass = 4.0;
    let mut object = ObjectState::at_rest(mass, cuboid_inertia(mass, &s.dims));
    object.acceleration = Vector3::new(0.0, 0.0, 1.0);
    object.angular_velocity = Vector3::new(0.0, 0.0, 0.5);
    object.angular_acceleration = Vector3::new(0.0, 0.0, 1.0);
    let centre = s.centre;

    // Joint states consistent with the rigid grasp (module docs): the planner of
    // `loadshare::plan` turns the object's motion into each arm's q, q̇, q̈ (IK seeded with the
    // fixture's q, then differential kinematics). Each arm's spec holds its grip pose in the box
    // frame, which is world-aligned at the centre at this instant.
    let sample = ObjectSample {
        t: 0.0,
        position: centre,
        velocity: Vector3::zeros(),
        acceleration: object.acceleration,
        rotation: Matrix3::identity(),
        angular_velocity: object.angular_velocity,
        angular_acceleration: object.angular_acceleration,
    };
    let mut qs = Vec::new();
    let mut qds = Vec::new();
    let mut qdds = Vec::new();
    for arm in &s.arms {
        let state = ArmPlanner::new(arm).start(&sample)?;
        qs.push(state.q.as_slice().to_vec());
        qds.push(state.qd.as_slice().to_vec());
        qdds.push(state.qdd.as_slice().to_vec());
    }
    let states: Vec<JointState<'_>> = (0..qs.len())
        .map(|i| JointState {
            q: &qs[i],
            qd: &qds[i],
            qdd: &qdds[i],
        })
        .collect();
    let problem = s.cell.problem(object.clone(), &centre, &gravity, &states)?;
    let names: Vec<String> = s
        .cell
        .robots()
        .iter()
        .map(|r| r.name().to_string())
        .collect();
    let offsets: Vec<Vector3<f64>> = problem.robots().iter().map(|r| r.offset).collect();

    println!(
        "Two UR5-class arms hold a {mass:.1} kg box ({:.2} × {:.2} × {:.2} m) centred at {} m.",
        s.dims.x,
        s.dims.y,
        s.dims.z,
        vec3(&centre, 3)
    );
    println!(
        "Instant: p̈ = {} m/s², ω = {} rad/s, ω̇ = {} rad/s², g = {} m/s²",
        vec3(&object.acceleration, 2),
        vec3(&object.angular_velocity, 2),
        vec3(&object.angular_acceleration, 2),
        vec3(&gravity, 2)
    );
    println!(
        "Resultant on the box at its centre (eq. 2):  {}",
        wrench(problem.wrench(), 3)
    );
    for (i, name) in names.iter().enumerate() {
        println!(
            "  {name:<6} grip at {} m, offset r = {} m",
            vec3(&(centre + offsets[i]), 3),
            vec3(&offsets[i], 3)
        );
    }

    // The exact Choi–Lee solution.
    let mut solver = LoadSolver::new();
    let d = match solver.solve(&problem)? {
        LoadOutcome::Optimal(d) => d.clone(),
        LoadOutcome::Infeasible(reason) => {
            let reason = reason.clone();
            println!(
                "\nNo zero-internal-force distribution: {}",
                reason.describe(&s.cell)
            );
            return Ok(());
        }
    };
    println!(
        "\nExact solution (LoadSolver, backend `{}`): cost Φ = Σ τᵀQτ = {:.3} N²·m²",
        d.backend, d.cost
    );
    let joint_name = |i: usize, j: usize| s.cell.robots()[i].model().joints[j].name.clone();
    for (i, name) in names.iter().enumerate() {
        let a = &d.active[i];
        let describe = |src: &AlphaBoundSource| match src {
            AlphaBoundSource::Share => "the share limit".to_string(),
            AlphaBoundSource::Joint { joint, bound, .. } => {
                format!("{} at {bound}", joint_name(i, *joint))
            }
        };
        let active = match (&a.at_min, &a.at_max) {
            (None, None) => "none".to_string(),
            (Some(lo), None) => format!("lower end, set by {}", describe(lo)),
            (None, Some(hi)) => format!("upper end, set by {}", describe(hi)),
            (Some(lo), Some(hi)) => format!("both ({}; {})", describe(lo), describe(hi)),
        };
        println!(
            "  {name:<6} share α = {:.5}  (h = α F at the centre)   active share bound: {active}",
            d.alpha[i]
        );
    }

    println!("\nJoint torques (N·m): u = D q̈ + H + G (eq. 5), τ = u + α Jᵀ R⁻¹ F (eq. 1, 10)");
    for (i, name) in names.iter().enumerate() {
        let robot = &problem.robots()[i];
        println!(
            "  {name}\n    {:<22} {:>9} {:>9} {:>17} {:>8}",
            "joint", "u", "τ", "bounds", "τ/bound"
        );
        for j in 0..robot.dof() {
            let tau = d.torques[i][j];
            println!(
                "    {:<22} {} {} [{}, {}] {:>7.1} %",
                joint_name(i, j),
                num(robot.bias[j], 9, 3),
                num(tau, 9, 3),
                num(robot.tau_min[j], 7, 1),
                num(robot.tau_max[j], 7, 1),
                100.0 * bound_ratio(tau, robot.tau_min[j], robot.tau_max[j])
            );
        }
    }
    let mut worst: f64 = 0.0;
    for (i, robot) in s.cell.robots().iter().enumerate() {
        let mut robot = robot.clone();
        let tau = robot.torques_with_grip_wrench(&states[i], &gravity, &d.grip_wrenches[i])?;
        worst = worst.max((tau - &d.torques[i]).amax());
    }
    println!(
        "  check: each arm's RNEA with F_i as external wrench gives the same τ to {worst:.1e} N·m"
    );

    println!("\nGrip wrenches F_i = R_i⁻¹ α_i F (robot on box, world axes, about the grip point):");
    for (name, w) in names.iter().zip(&d.grip_wrenches) {
        println!("  {name:<6} {}", wrench(w, 3));
    }

    // Internal components under each definition.
    let (kf, km) = CONTACT_STIFFNESS;
    let contact_block = DMatrix::from_diagonal(&DVector::from_vec(vec![kf, kf, kf, km, km, km]));
    let k_contact = block_diagonal(&vec![contact_block; names.len()]);
    let tailored: Vec<DMatrix<f64>> = offsets
        .iter()
        .zip(&d.alpha)
        .map(|(r, &a)| {
            let ri = wrench_transfer_inverse(r);
            let k = ri * ri.transpose() * a;
            DMatrix::from_fn(6, 6, |p, q| k[(p, q)])
        })
        .collect();
    let k_tailored = block_diagonal(&tailored);
    let rep = internal_force_report(&offsets, &d.grip_wrenches, Some(&k_contact))?;
    println!("\nInternal part of the grip wrenches (world axes, at the grips):");
    print_component("Euclidean, (I − G⁺G) F:", &names, &rep.euclidean, false);
    let sum_m: Vector3<f64> = rep
        .euclidean
        .per_contact
        .iter()
        .zip(&offsets)
        .map(|(w, r)| w.fixed_rows::<3>(3) + r.cross(&w.fixed_rows::<3>(0)))
        .sum();
    println!(
        "    (a pair of opposite moments: net moment about the centre {} N·m)",
        vec3(&sum_m, 3)
    );
    if let Some(c) = &rep.stiffness_weighted {
        print_component(
            &format!("Stiffness-weighted, K_i = diag({kf:.0e} N/m ×3, {km:.0e} N·m/rad ×3):"),
            &names,
            c,
            true,
        );
    }
    // K_i = α_i R_i⁻¹ R_i⁻ᵀ is positive definite only when every share is positive.
    if d.alpha.iter().all(|&a| a > 0.0) {
        let rep_t = internal_force_report(&offsets, &d.grip_wrenches, Some(&k_tailored))?;
        if let Some(c) = &rep_t.stiffness_weighted {
            println!(
                "  Stiffness-weighted, tailored K_i = α_i R_i⁻¹ R_i⁻ᵀ: norm {:.1e} (zero up to rounding)",
                c.norm
            );
        }
    }
    println!(
        "  Choi–Lee residual max_i ‖h_i − (h_i·F̂) F̂‖ (eq. 10): {:.1e} (zero: nothing cancels at the centre)",
        rep.choi_lee_residual
    );

    // The other methods.
    println!("\nMethods compared (internal norms of the stacked grip wrenches, [N; N·m]):");
    println!(
        "  {:<17} {:>10} {:>17} {:>11} {:>10} {:>10} {:>10} {:>8}",
        "method",
        "cost Φ",
        "shares α / β",
        "peak τ/bnd",
        "‖e‖ C–L",
        "Euclid.",
        "K-weight.",
        "bounds"
    );
    let mut full = None;
    for method in LoadMethod::ALL {
        let mut solver = LoadSolver::with_method(method, &SolverSettings::default());
        let report = match solver.solve(&problem)? {
            LoadOutcome::Optimal(d) => d.clone(),
            LoadOutcome::Infeasible(_) => {
                println!("  {:<17} infeasible", method.name());
                continue;
            }
        };
        let grips: Vec<Vector6<f64>> = report.grip_wrenches.clone();
        let internal = internal_force_report(&offsets, &grips, Some(&k_contact))?;
        let k_norm = internal
            .stiffness_weighted
            .as_ref()
            .map_or(f64::NAN, |c| c.norm);
        let mut peak: f64 = 0.0;
        for (tau, robot) in report.torques.iter().zip(problem.robots()) {
            for (j, &t) in tau.iter().enumerate() {
                peak = peak.max(bound_ratio(t, robot.tau_min[j], robot.tau_max[j]));
            }
        }
        let shares: Vec<String> = report.alpha.iter().map(|a| format!("{a:.4}")).collect();
        let cost = report.cost;
        if method == LoadMethod::ClarabelFull {
            full = Some((cost, grips.clone(), internal.euclidean.clone()));
        }
        let bounds = if report.violations.is_empty() {
            "kept".to_string()
        } else {
            format!("{} broken", report.violations.len())
        };
        println!(
            "  {:<17} {:>10.3} {:>17} {:>10.1}% {:>10} {:>10.3} {:>10.3} {:>8}",
            method.name(),
            cost,
            shares.join(" / "),
            100.0 * peak,
            short(report.resultant_split().internal_norm),
            internal.euclidean.norm,
            k_norm,
            bounds
        );
    }
    println!(
        "  α: Choi–Lee shares; β = h_iᵀF/FᵀF for the full methods. ‖e‖ C–L: √Σ‖h_i − β_i F‖²,\n  \
         the internal force Choi–Lee forbid. peak τ/bnd: largest |τ| over all joints as a\n  \
         percentage of its bound. With no bound active the full optimum is the pseudo-inverse."
    );
    if let Some((cost, grips, euclidean)) = full {
        println!(
            "\nZero internal force costs {:.1} % more than the full optimum ({:.3} vs {:.3} N²·m²).",
            100.0 * (d.cost / cost - 1.0),
            d.cost,
            cost
        );
        println!("The full optimum (clarabel-full) grip wrenches, internal forces allowed:");
        for (name, w) in names.iter().zip(&grips) {
            println!("  {name:<6} {}", wrench(w, 3));
        }
        println!("  and their Euclidean internal part:");
        for (name, w) in names.iter().zip(&euclidean.per_contact) {
            println!("  {name:<6} {}", wrench(w, 3));
        }
        println!(
            "  (a squeeze along x and a bending pair about y: the arms lean on each other, which\n  \
             lowers shoulder and elbow torques and raises wrist 1's; zero internal force forbids it)"
        );
    }
    Ok(())
}
