//! loadshare-dynamics against Pinocchio 4.1.0, an independent implementation.
//!
//! The golden files `crates/dynamics/tests/data/*.json` (this crate's `tests/data/`) were written by `tools/pinocchio_reference.py` (see
//! `tools/README.md` for how to regenerate them and for the exact conventions). For each robot
//! this test loads the same URDF with loadshare-dynamics (locking the same joints), checks the
//! joint names and order, joint types, axes and limits (`null` = infinite), the masses and the
//! set of frame names, and then, for each of the 50 random states, every quantity:
//!
//! | golden key | loadshare |
//! |---|---|
//! | `tau` | `rnea(q, q̇, q̈)` |
//! | `mass_matrix` | `crba(q)` |
//! | `gravity`, `nonlinear` | `gravity(q)`, `nonlinear(q, q̇)` |
//! | `coriolis` | `coriolis_matrix(q, q̇)` |
//! | `frame_position`, `frame_rotation` | `forward_kinematics` + `frame_placement` |
//! | `jacobian`, `jacobian_local` | `frame_jacobian(.., LocalWorldAligned / Local)` |
//! | `jacobian_offset` | `frame_jacobian(.., Some(point_offset), LocalWorldAligned)` |
//! | `jdot_qd` | `frame_jdot_qd(q, q̇)` (world-aligned classical acceleration at q̈ = 0) |
//! | `aba_qdd` | `aba(q, q̇, aba_tau)` |
//! | `tau_ext` | `rnea(q, q̇, q̈)` with `ext_wrench` applied by the robot at the frame |
//! | `frames_world` (state 0) | world placement of every frame |
//!
//! Tolerance, per entry: `|a − b| ≤ 1e-9 · max(1, |b|)` (`a` loadshare, `b` Pinocchio). Every
//! quantity agrees to that tolerance: the largest relative deviations seen are ~1e-13 (printed
//! with `--nocapture`).

use loadshare_dynamics::{
    Data, ExternalWrench, JointType, Model, ReferenceFrame, aba, coriolis_matrix, crba,
    forward_kinematics, frame_jacobian, frame_jdot_qd, frame_placement, gravity, nonlinear, rnea,
};
use nalgebra::{DMatrix, Matrix3, Vector3, Vector6};
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::PathBuf;

/// Relative tolerance of every comparison (see the module docs).
const RTOL: f64 = 1e-9;

#[derive(Deserialize)]
struct Golden {
    robot: String,
    urdf: String,
    gravity: [f64; 3],
    nv: usize,
    joint_names: Vec<String>,
    joints: Vec<GoldenJoint>,
    locked_joints: Vec<LockedJoint>,
    total_mass: f64,
    moving_mass: f64,
    universe_mass: f64,
    frame: String,
    frame_names: Vec<String>,
    point_offset: [f64; 3],
    states: Vec<State>,
}

#[derive(Deserialize)]
struct GoldenJoint {
    name: String,
    #[serde(rename = "type")]
    kind: String,
    axis: [f64; 3],
    mimic_ignored: bool,
    lower: Option<f64>,
    upper: Option<f64>,
    velocity: Option<f64>,
    effort: Option<f64>,
}

#[derive(Deserialize)]
struct LockedJoint {
    name: String,
    value: f64,
}

#[derive(Deserialize)]
struct GoldenPlacement {
    translation: [f64; 3],
    rotation: [[f64; 3]; 3],
}

#[derive(Deserialize)]
struct State {
    q: Vec<f64>,
    qd: Vec<f64>,
    qdd: Vec<f64>,
    tau: Vec<f64>,
    mass_matrix: Vec<Vec<f64>>,
    gravity: Vec<f64>,
    nonlinear: Vec<f64>,
    coriolis: Vec<Vec<f64>>,
    frame_position: [f64; 3],
    frame_rotation: [[f64; 3]; 3],
    jacobian: Vec<Vec<f64>>,
    jacobian_local: Vec<Vec<f64>>,
    jacobian_offset: Vec<Vec<f64>>,
    jdot_qd: [f64; 6],
    aba_tau: Vec<f64>,
    aba_qdd: Vec<f64>,
    ext_wrench: [f64; 6],
    tau_ext: Vec<f64>,
    #[serde(default)]
    frames_world: Option<BTreeMap<String, GoldenPlacement>>,
}

fn repo_root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn read_golden(file: &str) -> Golden {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(file);
    let text = std::fs::read_to_string(&path)
        .unwrap_or_else(|e| panic!("cannot read golden {}: {e}", path.display()));
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("bad golden {}: {e}", path.display()))
}

/// `null` in the golden is an unbounded limit.
fn bound(x: Option<f64>, infinite: f64) -> f64 {
    x.unwrap_or(infinite)
}

/// Collects every comparison: the largest relative deviation per quantity, and the failures.
struct Checker {
    robot: String,
    worst: BTreeMap<&'static str, f64>,
    failures: Vec<String>,
}

impl Checker {
    fn new(robot: &str) -> Self {
        Self {
            robot: robot.to_string(),
            worst: BTreeMap::new(),
            failures: Vec::new(),
        }
    }

    /// Compare `got` (loadshare) with `want` (Pinocchio) entry by entry.
    fn close(&mut self, what: &'static str, state: usize, got: &[f64], want: &[f64]) {
        if got.len() != want.len() {
            self.failures.push(format!(
                "{} state {state} {what}: length {} vs Pinocchio {}",
                self.robot,
                got.len(),
                want.len()
            ));
            return;
        }
        let worst = self.worst.entry(what).or_insert(0.0);
        for (k, (a, b)) in got.iter().zip(want).enumerate() {
            let scale = b.abs().max(1.0);
            let rel = (a - b).abs() / scale;
            if rel.is_nan() || rel > RTOL {
                self.failures.push(format!(
                    "{} state {state} {what}[{k}]: loadshare {a:e}, Pinocchio {b:e} (|diff|/max(1,|b|) = {rel:.2e})",
                    self.robot
                ));
            }
            if rel.is_nan() {
                *worst = f64::NAN;
            } else if rel > *worst {
                *worst = rel;
            }
        }
    }

    fn close_matrix(
        &mut self,
        what: &'static str,
        state: usize,
        got: &DMatrix<f64>,
        want: &[Vec<f64>],
    ) {
        let rows = want.len();
        let cols = want.first().map_or(0, Vec::len);
        if got.nrows() != rows || got.ncols() != cols {
            self.failures.push(format!(
                "{} state {state} {what}: {}x{} vs Pinocchio {rows}x{cols}",
                self.robot,
                got.nrows(),
                got.ncols()
            ));
            return;
        }
        let got_rows: Vec<f64> = (0..rows)
            .flat_map(|r| (0..cols).map(move |c| (r, c)))
            .map(|(r, c)| got[(r, c)])
            .collect();
        let want_rows: Vec<f64> = want.iter().flatten().copied().collect();
        self.close(what, state, &got_rows, &want_rows);
    }

    fn close_rotation(
        &mut self,
        what: &'static str,
        state: usize,
        got: &Matrix3<f64>,
        want: &[[f64; 3]; 3],
    ) {
        let g: Vec<f64> = (0..3)
            .flat_map(|r| (0..3).map(move |c| got[(r, c)]))
            .collect();
        let w: Vec<f64> = want.iter().flatten().copied().collect();
        self.close(what, state, &g, &w);
    }

    fn fail(&mut self, msg: String) {
        self.failures.push(format!("{}: {msg}", self.robot));
    }

    fn finish(self) {
        println!(
            "{}: largest |a - b| / max(1, |b|) per quantity:",
            self.robot
        );
        for (what, w) in &self.worst {
            println!("  {what:16} {w:.2e}");
        }
        if !self.failures.is_empty() {
            let shown: Vec<&str> = self.failures.iter().take(40).map(String::as_str).collect();
            panic!(
                "{}: {} disagreement(s) with Pinocchio (tolerance {RTOL:e} relative), first ones:\n{}",
                self.robot,
                self.failures.len(),
                shown.join("\n")
            );
        }
    }
}

fn load_model(g: &Golden) -> Model {
    let path = repo_root().join(&g.urdf);
    let model = Model::from_urdf_file(&path, &Default::default())
        .unwrap_or_else(|e| panic!("{}: cannot load {}: {e}", g.robot, path.display()));
    if g.locked_joints.is_empty() {
        return model;
    }
    let locks: Vec<(&str, f64)> = g
        .locked_joints
        .iter()
        .map(|l| (l.name.as_str(), l.value))
        .collect();
    model
        .reduced(&locks)
        .unwrap_or_else(|e| panic!("{}: cannot lock {locks:?}: {e}", g.robot))
}

/// The model description: joints, limits, masses, frames.
fn check_model(g: &Golden, model: &Model, c: &mut Checker) {
    let names: Vec<&str> = model.joint_names().collect();
    assert_eq!(names, g.joint_names, "{}: joint names / order", g.robot);
    assert_eq!(model.nv(), g.nv, "{}: number of joints", g.robot);
    for (j, gj) in model.joints.iter().zip(&g.joints) {
        assert_eq!(j.name, gj.name);
        let kind = match j.joint_type {
            JointType::Revolute => "revolute",
            JointType::Continuous => "continuous",
            JointType::Prismatic => "prismatic",
        };
        assert_eq!(kind, gj.kind, "{}: type of joint {}", g.robot, j.name);
        assert_eq!(
            j.mimic_of.is_some(),
            gj.mimic_ignored,
            "{}: joint {} has a <mimic> tag (loaded as an independent joint)",
            g.robot,
            j.name
        );
        let axis = j.axis.vector();
        c.close("joint axis", 0, axis.as_slice(), &gj.axis);
        let lim = &j.limits;
        // Infinite bounds must be infinite, with the right sign; finite ones close.
        for (what, got, want) in [
            ("lower limit", lim.lower, bound(gj.lower, f64::NEG_INFINITY)),
            ("upper limit", lim.upper, bound(gj.upper, f64::INFINITY)),
            (
                "velocity limit",
                lim.velocity,
                bound(gj.velocity, f64::INFINITY),
            ),
            ("effort limit", lim.effort, bound(gj.effort, f64::INFINITY)),
        ] {
            if want.is_infinite() || got.is_infinite() {
                if got != want {
                    c.fail(format!(
                        "joint {} {what}: loadshare {got}, Pinocchio {want}",
                        j.name
                    ));
                }
            } else {
                c.close(what, 0, &[got], &[want]);
            }
        }
    }
    c.close("total mass", 0, &[model.total_mass()], &[g.total_mass]);
    c.close("moving mass", 0, &[model.moving_mass()], &[g.moving_mass]);
    c.close(
        "universe mass",
        0,
        &[model.universe_inertia.mass],
        &[g.universe_mass],
    );
    let mut ours: Vec<&str> = model.frames.iter().map(|f| f.name.as_str()).collect();
    let mut theirs: Vec<&str> = g.frame_names.iter().map(String::as_str).collect();
    ours.sort_unstable();
    theirs.sort_unstable();
    assert_eq!(
        ours, theirs,
        "{}: frame names (links, fixed joints, joints)",
        g.robot
    );
}

fn check_states(g: &Golden, model: &Model, c: &mut Checker) {
    let mut data = Data::new(model);
    let grav = Vector3::from(g.gravity);
    let offset = Vector3::from(g.point_offset);
    let frame = model
        .frame_id(&g.frame)
        .unwrap_or_else(|| panic!("{}: no frame {}", g.robot, g.frame));
    assert!(!g.states.is_empty());
    for (s, st) in g.states.iter().enumerate() {
        let (q, qd, qdd) = (&st.q[..], &st.qd[..], &st.qdd[..]);

        let tau = rnea(model, &mut data, q, qd, qdd, &grav, &[]).unwrap();
        c.close("tau (rnea)", s, tau.as_slice(), &st.tau);

        let m = crba(model, &mut data, q).unwrap().clone();
        c.close_matrix("mass_matrix", s, &m, &st.mass_matrix);

        let gq = gravity(model, &mut data, q, &grav).unwrap();
        c.close("gravity", s, gq.as_slice(), &st.gravity);

        let h = nonlinear(model, &mut data, q, qd, &grav).unwrap();
        c.close("nonlinear", s, h.as_slice(), &st.nonlinear);

        let cm = coriolis_matrix(model, &mut data, q, qd).unwrap().clone();
        c.close_matrix("coriolis", s, &cm, &st.coriolis);

        forward_kinematics(model, &mut data, q).unwrap();
        let p = frame_placement(model, &data, frame).unwrap();
        c.close(
            "frame_position",
            s,
            p.translation.as_slice(),
            &st.frame_position,
        );
        c.close_rotation("frame_rotation", s, &p.rotation, &st.frame_rotation);
        if let Some(all) = &st.frames_world {
            for (name, want) in all {
                let Some(f) = model.frame_id(name) else {
                    c.fail(format!("no frame {name}"));
                    continue;
                };
                let p = frame_placement(model, &data, f).unwrap();
                c.close(
                    "frames_world.translation",
                    s,
                    p.translation.as_slice(),
                    &want.translation,
                );
                c.close_rotation("frames_world.rotation", s, &p.rotation, &want.rotation);
            }
        }

        let j = frame_jacobian(
            model,
            &mut data,
            q,
            frame,
            None,
            ReferenceFrame::LocalWorldAligned,
        )
        .unwrap()
        .clone();
        c.close_matrix("jacobian", s, &j, &st.jacobian);
        let jl = frame_jacobian(model, &mut data, q, frame, None, ReferenceFrame::Local)
            .unwrap()
            .clone();
        c.close_matrix("jacobian_local", s, &jl, &st.jacobian_local);
        let jo = frame_jacobian(
            model,
            &mut data,
            q,
            frame,
            Some(offset),
            ReferenceFrame::LocalWorldAligned,
        )
        .unwrap()
        .clone();
        c.close_matrix("jacobian_offset", s, &jo, &st.jacobian_offset);

        let dd = frame_jdot_qd(model, &mut data, q, qd, frame).unwrap();
        c.close("jdot_qd", s, dd.as_slice(), &st.jdot_qd);

        let a = aba(model, &mut data, q, qd, &st.aba_tau, &grav).unwrap();
        c.close("aba_qdd", s, a.as_slice(), &st.aba_qdd);

        let ext = [ExternalWrench {
            frame,
            wrench: Vector6::from_column_slice(&st.ext_wrench),
        }];
        let te = rnea(model, &mut data, q, qd, qdd, &grav, &ext).unwrap();
        c.close("tau_ext", s, te.as_slice(), &st.tau_ext);
    }
}

fn check_golden(file: &str) {
    let g = read_golden(file);
    let model = load_model(&g);
    let mut c = Checker::new(&g.robot);
    check_model(&g, &model, &mut c);
    check_states(&g, &model, &mut c);
    c.finish();
}

#[test]
fn ur5_matches_pinocchio() {
    check_golden("ur5.json");
}

#[test]
fn panda_arm7_fingers_locked_matches_pinocchio() {
    check_golden("panda_arm7.json");
}

#[test]
fn panda_9dof_mimic_ignored_matches_pinocchio() {
    check_golden("panda.json");
}

#[test]
fn planar_3r_matches_pinocchio() {
    check_golden("planar_3r.json");
}

#[test]
fn dual_arm_torso_left_tool_matches_pinocchio() {
    check_golden("dual_arm_torso.json");
}

#[test]
fn dual_arm_torso_right_tool_matches_pinocchio() {
    check_golden("dual_arm_torso_right.json");
}
