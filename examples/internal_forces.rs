//! Which internal forces can the arms of a grasp actually produce? Mercorelli's linearised
//! model and Theorem 1, on two URDF arms rigidly holding a box through compliant contacts.
//!
//! ```text
//! cargo run --release --example internal_forces
//! ```
//!
//! # The grasp
//! Two planar 3R arms (`assets/urdf/planar_3r.urdf`: 1 m links, 1 kg each, moving in the world
//! x-z plane) with bases at x = ∓2 m, the second rotated by π about z, hold a 2 kg box of
//! 0.5 × 0.2 × 0.2 m centred at (0, 0, 1) m with rigid grasps at its end faces, x = ∓0.25 m
//! (closed-form planar inverse kinematics, elbow up, tool pointing into the box). Each contact
//! is a visco-elastic 6-D spring, K_i = diag(1e5 N/m ×3, 1e3 N·m/rad ×3), damping B = βK with
//! β = 0.01 s. From the arms (through `loadshare::cell`): the grip Jacobians J_i (world axes,
//! at the grip points), the offsets r_i and the mass matrices M_h,i (CRBA); the box gives
//! M_o = diag(m I₃, I_o). These build `loadshare::solver::LinearisedModel` (Mercorelli
//! eq. 4–8): J = blockdiag(J_1, J_2) (12 × 6), G = [R_1 R_2] (6 × 12), x = [δq; δu; δq̇; δu̇].
//!
//! # What is printed
//! * Dimensions: nq joints, nc = 12 stacked contact-wrench components, rank G, and
//!   - ker G: **all** internal forces (stacked grip wrenches with zero resultant), 6(l − 1) = 6;
//!   - R_t,τ = C_t · min 𝓘(A, im B_τ), the contact forces the joint torques can reach (by
//!     definition, Krylov space of the 24-state model), and Proposition 2's closed form
//!     min 𝓘(K Gᵀ M_o⁻¹ G, im K J); they agree since B ∝ K;
//!   - R_ii = R_t,τ ∩ ker G (Definition 3) and Theorem 1's im((I − K Gᵀ(G K Gᵀ)⁻¹G) K J), the
//!     **reachable** internal forces; they agree (largest principal angle printed).
//! * Why 3 of 6: planar arms can only move their grips in the x-z plane, so only in-plane
//!   internal forces (f_x, f_z, m_y) are reachable. Checked: the reachable basis has no
//!   out-of-plane component, and the unreachable part of ker G has no in-plane component.
//! * A physical basis of the reachable internal forces, each scaled to 10 N or 10 N·m: the
//!   squeeze (f_x opposite), the bending pair (m_y opposite) and the shear (f_z opposite plus
//!   the moments that balance it), with their distance from Theorem 1's subspace and ‖G x‖
//!   (≈ 0: no net force or moment on the box), and the same for the first vector of the
//!   solver's own orthonormal basis.
//! * What one joint does: the columns of Q_k = (I − K Gᵀ(G K Gᵀ)⁻¹G) K J (eq. 16) are the
//!   static internal force when one joint is displaced by δq while the box finds its new
//!   equilibrium (G δt = 0 gives δu = (G K Gᵀ)⁻¹ G K J δq, so δt = Q_k δq); shown per mrad
//!   as amounts of squeeze, bending and shear (least-squares fit, whose error is ≈ 0).
//! * For contrast, two 6-joint UR5-class arms (`two_ur5_box` of the test fixtures,
//!   `tests/support/fixtures.rs`): there every internal force is reachable (Theorem 1's
//!   subspace is all of ker G).
//!
//! # Frames and units
//! World frame, z up, m. Contact forces t are the stacked grip wrenches exerted **on the box**
//! by the arms, each force first (N) then moment (N·m) about its grip point, world axes; G maps
//! them to the resultant at the box centre. The orthonormal bases mix N and N·m (Euclidean
//! metric on the stacked vector); dimensions and angles do not depend on that choice.

use std::path::PathBuf;
use std::sync::Arc;

#[path = "../tests/support/fixtures.rs"]
mod fixtures;

use fixtures::{cuboid_inertia, rot_z, two_ur5_box};
use loadshare::cell::{CellRobot, JointState};
use loadshare::dynamics::{Data, Model, Placement, crba};
use loadshare::scenario::{ArmBuilder, ArmSpec};
use loadshare::solver::{GraspMatrix, LinearisedModel, Subspace};
use nalgebra::{DMatrix, DVector, Matrix3, Vector3};

/// Contact stiffness (N/m, N·m/rad) and damping ratio β (s), B = βK.
const STIFFNESS: (f64, f64) = (1.0e5, 1.0e3);
const BETA: f64 = 0.01;
/// In-plane (x-z plane) components of a contact wrench: f_x, f_z, m_y.
const IN_PLANE: [usize; 3] = [0, 2, 4];
/// Out-of-plane components: f_y, m_x, m_z.
const OUT_OF_PLANE: [usize; 3] = [1, 3, 5];

/// `x` with `prec` decimals in `width` characters, without a "-0.000".
fn num(x: f64, width: usize, prec: usize) -> String {
    let x = if x.abs() < 0.5 * 10f64.powi(-(prec as i32)) {
        0.0
    } else {
        x
    };
    format!("{x:>width$.prec$}")
}

fn vec3(x: f64, y: f64, z: f64, prec: usize) -> String {
    let w = prec + 5;
    format!(
        "({}, {}, {})",
        num(x, w, prec),
        num(y, w, prec),
        num(z, w, prec)
    )
}

/// Contact `i` of a stacked vector as `f = (…) N  m = (…) N·m`.
fn contact(x: &DVector<f64>, i: usize, prec: usize) -> String {
    let c = |k: usize| x[6 * i + k];
    format!(
        "f = {} N  m = {} N·m",
        vec3(c(0), c(1), c(2), prec),
        vec3(c(3), c(4), c(5), prec)
    )
}

/// Largest |x_k| over the given per-contact components of every column of `m`.
fn max_component(m: &DMatrix<f64>, components: &[usize]) -> f64 {
    let mut worst: f64 = 0.0;
    for col in m.column_iter() {
        for i in 0..col.len() / 6 {
            for &k in components {
                worst = worst.max(col[6 * i + k].abs());
            }
        }
    }
    worst
}

/// Block-diagonal matrix of the given blocks.
fn block_diagonal(blocks: &[DMatrix<f64>]) -> DMatrix<f64> {
    let rows: usize = blocks.iter().map(|b| b.nrows()).sum();
    let cols: usize = blocks.iter().map(|b| b.ncols()).sum();
    let mut m = DMatrix::zeros(rows, cols);
    let (mut r, mut c) = (0, 0);
    for b in blocks {
        m.view_mut((r, c), b.shape()).copy_from(b);
        r += b.nrows();
        c += b.ncols();
    }
    m
}

/// Contact stiffness K (6l × 6l) and the box's M_o.
fn contact_stiffness(l: usize) -> DMatrix<f64> {
    let (kf, km) = STIFFNESS;
    let block = DMatrix::from_diagonal(&DVector::from_vec(vec![kf, kf, kf, km, km, km]));
    block_diagonal(&vec![block; l])
}

fn object_inertia(mass: f64, dims: &Vector3<f64>) -> DMatrix<f64> {
    let i = cuboid_inertia(mass, dims);
    let mut m = DMatrix::zeros(6, 6);
    m.view_mut((0, 0), (3, 3))
        .copy_from(&(Matrix3::identity() * mass));
    m.view_mut((3, 3), (3, 3)).copy_from(&i);
    m
}

/// The linearised model of a cell at rest at joint positions `qs`, holding a box centred at
/// `centre`: J, G, M_h from the arms; K, B = βK; M_o. Returns the grasp too.
fn linearised(
    robots: &mut [CellRobot],
    qs: &[Vec<f64>],
    centre: &Vector3<f64>,
    m_o: &DMatrix<f64>,
) -> Result<(LinearisedModel, GraspMatrix), Box<dyn std::error::Error>> {
    let gravity = Vector3::new(0.0, 0.0, -9.81);
    let mut jacobians = Vec::new();
    let mut inertias = Vec::new();
    let mut offsets = Vec::new();
    for (robot, q) in robots.iter_mut().zip(qs) {
        let zero = vec![0.0; q.len()];
        let state = JointState {
            q,
            qd: &zero,
            qdd: &zero,
        };
        let terms = robot.terms(&state, centre, &gravity)?;
        jacobians.push(terms.jacobian);
        offsets.push(terms.offset);
        inertias.push(crba(robot.model(), &mut Data::new(robot.model()), q)?.clone());
    }
    let grasp = GraspMatrix::rigid(&offsets)?;
    let k = contact_stiffness(robots.len());
    let b = &k * BETA;
    let model = LinearisedModel::from_grasp(
        &grasp,
        &block_diagonal(&jacobians),
        &k,
        &b,
        &block_diagonal(&inertias),
        m_o,
    )?;
    Ok((model, grasp))
}

/// Arm `name` (`model`, base `base`) holding the box, whose frame is world-aligned at `centre`,
/// with its `tool` frame where joint positions `q` put it (that pose in the box frame is the
/// arm's grip; `q` its IK seed).
fn planar_arm(
    name: &str,
    model: &Arc<Model>,
    base: Placement,
    q: &[f64],
    centre: &Vector3<f64>,
) -> Result<ArmSpec, Box<dyn std::error::Error>> {
    let arm = |grip| ArmBuilder::new(name, Arc::clone(model), "tool", grip).base(base);
    let tool = CellRobot::new(&arm(Placement::identity()).build()?, 0.0).grip_placement(q)?;
    let grip = Placement {
        rotation: tool.rotation,
        translation: tool.translation - centre,
    };
    Ok(arm(grip).seed(q.to_vec()).build()?)
}

/// Planar 3R inverse kinematics (unit links, elbow up): joint angles that put the tool at
/// `(x, y)` in the arm's plane with the last link at angle `phi`.
fn planar_ik(x: f64, y: f64, phi: f64) -> Vec<f64> {
    let (wx, wy) = (x - phi.cos(), y - phi.sin()); // wrist = tool − last link
    let c2 = (wx * wx + wy * wy - 2.0) / 2.0;
    let q2 = -c2.clamp(-1.0, 1.0).acos();
    let q1 = wy.atan2(wx) - q2.sin().atan2(1.0 + q2.cos());
    vec![q1, q2, phi - q1 - q2]
}

/// Prints one stacked internal-force vector per contact, with ‖G x‖ and its distance from
/// Theorem 1's subspace.
fn show(
    label: &str,
    names: &[&str],
    x: &DVector<f64>,
    grasp: &GraspMatrix,
    theorem1: &Subspace,
) -> Result<(), Box<dyn std::error::Error>> {
    let gx = grasp.resultant(x.as_slice())?;
    println!("  {label}");
    for (i, name) in names.iter().enumerate() {
        println!("    {name:<7} {}", contact(x, i, 3));
    }
    println!(
        "    G·x = {} N, {} N·m  (‖G·x‖ = {:.1e}, ‖x‖ = {:.2})\n    \
         distance from Theorem 1's subspace {:.1e}",
        vec3(gx[0], gx[1], gx[2], 3),
        vec3(gx[3], gx[4], gx[5], 3),
        gx.norm(),
        x.norm(),
        theorem1.distance(x)?
    );
    Ok(())
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let arm = Arc::new(Model::from_urdf_file(
        root.join("assets/urdf/planar_3r.urdf"),
        &Default::default(),
    )?);
    let (base_x, half_gap, height) = (2.0, 0.25, 1.0);
    let dims = Vector3::new(2.0 * half_gap, 0.2, 0.2);
    let mass = 2.0;
    let centre = Vector3::new(0.0, 0.0, height);
    let base_a = Placement {
        rotation: Matrix3::identity(),
        translation: Vector3::new(-base_x, 0.0, 0.0),
    };
    let base_b = Placement {
        rotation: rot_z(std::f64::consts::PI),
        translation: Vector3::new(base_x, 0.0, 0.0),
    };
    // The mount turns the arm's x-y plane into the world x-z plane; by the Rz(π) symmetry the
    // same q puts arm_b's tool at the mirror grip.
    let q = planar_ik(base_x - half_gap, height, 0.0);
    let qs = vec![q.clone(), q];
    let names = ["arm_a", "arm_b"];
    let arms = [
        planar_arm(names[0], &arm, base_a, &qs[0], &centre)?,
        planar_arm(names[1], &arm, base_b, &qs[1], &centre)?,
    ];
    // Bounds play no part here (torque margin 0).
    let mut robots: Vec<CellRobot> = arms.iter().map(|a| CellRobot::new(a, 0.0)).collect();
    println!(
        "Two planar 3R arms (x-z plane) hold a {mass:.1} kg box ({:.2} × {:.2} × {:.2} m) centred at {} m.",
        dims.x,
        dims.y,
        dims.z,
        vec3(centre.x, centre.y, centre.z, 3)
    );
    for (i, robot) in robots.iter_mut().enumerate() {
        let p = robot.grip_placement(&qs[i])?;
        let t = p.translation;
        println!(
            "  {:<7} q = ({:.4}, {:.4}, {:.4}) rad, grip at {} m, tool axis x → {}",
            names[i],
            qs[i][0],
            qs[i][1],
            qs[i][2],
            vec3(t.x, t.y, t.z, 4),
            vec3(
                p.rotation[(0, 0)],
                p.rotation[(1, 0)],
                p.rotation[(2, 0)],
                2
            ),
        );
    }
    let (kf, km) = STIFFNESS;
    println!(
        "  contacts: K_i = diag({kf:.0e} N/m ×3, {km:.0e} N·m/rad ×3), B = {BETA} s · K; \
         M_h = CRBA of each arm, M_o = diag(m I₃, I_box)"
    );

    let m_o = object_inertia(mass, &dims);
    let (model, grasp) = linearised(&mut robots, &qs, &centre, &m_o)?;
    let kernel = model.grasp_kernel();
    let reach_def = model.reachable_contact_forces()?;
    let prop2 = model.proposition2_contact_forces()?;
    let rii = model.reachable_internal_forces()?;
    let theorem1 = model.theorem1_internal_forces()?;
    println!(
        "\nDimensions (nq = {} joints, nc = {} contact-wrench components, 2N = {} states, rank G = {}):",
        model.num_joints(),
        model.num_contact_forces(),
        model.a().nrows(),
        grasp.rank()
    );
    println!(
        "  ker G, all internal forces                           {:>2}   (= 6(l − 1))",
        kernel.dim()
    );
    println!(
        "  reachable contact forces, C_t·min𝓘(A, im B_τ)         {:>2}",
        reach_def.dim()
    );
    println!(
        "  Proposition 2, min𝓘(K Gᵀ M_o⁻¹ G, im K J)             {:>2}   (largest principal angle to the above {:.1e} rad)",
        prop2.dim(),
        reach_def.largest_principal_angle(&prop2)?
    );
    println!(
        "  reachable internal forces, Definition 3 (R_t,τ ∩ ker G) {:>2}",
        rii.dim()
    );
    println!(
        "  reachable internal forces, Theorem 1                  {:>2}   (largest principal angle to Definition 3 {:.1e} rad)",
        theorem1.dim(),
        rii.largest_principal_angle(&theorem1)?
    );
    let unreachable = kernel.intersection(&theorem1.orthogonal_complement(), 1e-6)?;
    println!(
        "\nWhy {} of {}: the arms move their grips only in the x-z plane.",
        theorem1.dim(),
        kernel.dim()
    );
    println!(
        "  reachable basis ({} vectors): largest out-of-plane component (f_y, m_x, m_z) {:.1e}",
        theorem1.dim(),
        max_component(theorem1.basis(), &OUT_OF_PLANE)
    );
    println!(
        "  unreachable internal forces ({} vectors): largest in-plane component (f_x, f_z, m_y) {:.1e}",
        unreachable.dim(),
        max_component(unreachable.basis(), &IN_PLANE)
    );

    // A physical basis of the reachable internal forces (contact 1 at −a, contact 2 at +a on x).
    println!("\nA physical basis of the reachable internal forces (world axes, on the box):");
    let a = half_gap;
    let mut squeeze = DVector::zeros(12);
    squeeze[0] = 10.0; // arm_a pushes +x, arm_b pushes −x: the box is squeezed.
    squeeze[6] = -10.0;
    let mut bend = DVector::zeros(12);
    bend[4] = 10.0; // opposite moments about y: the box is bent.
    bend[10] = -10.0;
    let mut shear = DVector::zeros(12);
    shear[2] = 10.0; // arm_a lifts, arm_b pushes down; their couple 2a·10 N·m about +y …
    shear[8] = -10.0;
    shear[4] = -10.0 * a; // … is balanced by a moment −a·10 N·m at each grip.
    shear[10] = -10.0 * a;
    show("squeeze (10 N):", &names, &squeeze, &grasp, &theorem1)?;
    show("bending pair (10 N·m):", &names, &bend, &grasp, &theorem1)?;
    show("shear (10 N):", &names, &shear, &grasp, &theorem1)?;
    let b0: DVector<f64> = theorem1.basis().column(0) * 10.0;
    show(
        "10 × the first vector of the solver's orthonormal basis of Theorem 1's subspace:",
        &names,
        &b0,
        &grasp,
        &theorem1,
    )?;

    println!(
        "\nWhat one joint does: δt = Q_k δq (eq. 16), the static internal force for δq = 1 mrad \
         once the box has settled,\nwritten as squeeze + bending + shear (the basis above per \
         N, N·m, N):"
    );
    let pattern = DMatrix::from_columns(&[&squeeze / 10.0, &bend / 10.0, &shear / 10.0]);
    let fit = (pattern.transpose() * &pattern)
        .cholesky()
        .ok_or("the physical basis is not independent")?;
    println!(
        "  {:<7} {:<7} {:>12} {:>14} {:>12} {:>10} {:>10}",
        "arm", "joint", "squeeze [N]", "bending [N·m]", "shear [N]", "‖G·δt‖", "fit error"
    );
    let qk = model.q_k()?;
    for (i, robot) in robots.iter().enumerate() {
        for (j, joint) in robot.model().joints.iter().enumerate() {
            let col: DVector<f64> = qk.column(3 * i + j) * 1e-3;
            let gx = grasp.resultant(col.as_slice())?;
            let c = fit.solve(&(pattern.transpose() * &col));
            let error = (&pattern * &c - &col).norm();
            println!(
                "  {:<7} {:<7} {} {} {} {:>10.0e} {:>10.0e}",
                names[i],
                joint.name,
                num(c[0], 12, 3),
                num(c[1], 14, 3),
                num(c[2], 12, 3),
                gx.norm(),
                error
            );
        }
    }
    println!(
        "  (squeeze > 0 pushes the grips together; the fit error is the part of δt outside the\n  \
         three patterns, zero since they span the reachable internal forces)"
    );

    // Contrast: two 6-joint arms.
    let s = two_ur5_box(&root.join("assets/urdf/ur5.urdf"), 1.2, 0.3, 0.2, 0.45)?;
    let mut ur5_robots = s.cell.robots().to_vec();
    let qs: Vec<Vec<f64>> = s.q.iter().map(|q| q.as_slice().to_vec()).collect();
    let m_o = object_inertia(4.0, &s.dims);
    let (ur5, _) = linearised(&mut ur5_robots, &qs, &s.centre, &m_o)?;
    let t1 = ur5.theorem1_internal_forces()?;
    let rii = ur5.reachable_internal_forces()?;
    println!(
        "\nFor contrast, two UR5-class arms (6 joints each) on a 4 kg box: ker G {}, Theorem 1 {}, \
         Definition 3 {}:\n  every internal force is reachable (each arm can move its grip in all 6 directions).",
        ur5.grasp_kernel().dim(),
        t1.dim(),
        rii.dim()
    );
    Ok(())
}
