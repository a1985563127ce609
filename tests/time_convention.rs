//! The files say their times (README, "Output files"): a user who recomputes Choi–Lee eq. 1
//! from one tick of `joints.csv` and `grips.csv` with the stated convention gets `τ_ff` back.
//!
//! The convention: a row at `t` holds the state at `t`; `tau_ff`, `alpha` and `plan_f*` were
//! computed at the step's midpoint `t − dt/2`, from the mean of the planned arm states at
//! `t − dt` and `t` (the previous row and this one). This test runs the binary with `--out`,
//! reads the files back, and recomputes eq. 1,
//! `τ = D(q̄) q̄̈ + H(q̄, q̄̇) + G(q̄) + Jᵀ(q̄) F`,
//! with loadshare-dynamics' RNEA and the planned grip wrench as the external wrench (a different
//! path from the run's, which adds `Jᵀ F` to RNEA's `u`), and the object's Newton balance
//! `Σ f_i = m (a − g)`.

use std::collections::HashMap;
use std::path::PathBuf;
use std::process::Command;

use loadshare::dynamics::{Data, ExternalWrench, rnea};
use nalgebra::{Vector3, Vector6};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// A CSV file as its header and rows of fields.
fn csv(path: &std::path::Path) -> (Vec<String>, Vec<Vec<String>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header = lines
        .next()
        .unwrap()
        .split(',')
        .map(str::to_string)
        .collect();
    let rows = lines
        .map(|l| l.split(',').map(str::to_string).collect())
        .collect();
    (header, rows)
}

fn col(header: &[String], name: &str) -> usize {
    header
        .iter()
        .position(|h| h == name)
        .unwrap_or_else(|| panic!("no column {name}"))
}

fn f(s: &str) -> f64 {
    s.parse().unwrap_or_else(|_| panic!("not a number: {s}"))
}

#[test]
fn eq1_and_the_objects_balance_hold_from_the_files_with_the_stated_time_convention() {
    // The Panda pair: 7-DoF arms (redundancy in the null space), locked fingers, rotated bases.
    let name = "two_panda_carry";
    let scenario = root().join(format!("assets/scenarios/{name}.toml"));
    let out = std::env::temp_dir().join(format!("loadshare-time-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let status = Command::new(env!("CARGO_BIN_EXE_loadshare"))
        .args(["run", scenario.to_str().unwrap(), "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(status.status.success(), "{status:?}");
    let spec = loadshare::scenario::load_file(&scenario).unwrap();
    let dt = spec.dt();

    // grips.csv: (tick, robot) → planned wrench [f; m], world axes at the grip point.
    let (gh, grows) = csv(&out.join("grips.csv"));
    let (gt, gr) = (col(&gh, "t"), col(&gh, "robot"));
    let plan_cols: Vec<usize> = ["fx", "fy", "fz", "mx", "my", "mz"]
        .iter()
        .map(|c| col(&gh, &format!("plan_{c}")))
        .collect();
    let mut planned: HashMap<(usize, String), Vector6<f64>> = HashMap::new();
    for r in &grows {
        let k = (f(&r[gt]) / dt).round() as usize - 1;
        let w = Vector6::from_iterator(plan_cols.iter().map(|&c| f(&r[c])));
        planned.insert((k, r[gr].clone()), w);
    }

    // joints.csv: (tick, robot) → q_plan, qd_plan, qdd_plan, tau_ff in model order.
    let (jh, jrows) = csv(&out.join("joints.csv"));
    let (jt, jr) = (col(&jh, "t"), col(&jh, "robot"));
    let cols = ["q_plan", "qd_plan", "qdd_plan", "tau_ff"].map(|c| col(&jh, c));
    let mut joints: HashMap<(usize, String), [Vec<f64>; 4]> = HashMap::new();
    for r in &jrows {
        let k = (f(&r[jt]) / dt).round() as usize - 1;
        let e = joints.entry((k, r[jr].clone())).or_default();
        for (v, &c) in e.iter_mut().zip(&cols) {
            v.push(f(&r[c]));
        }
    }
    let ticks = grows.len() / spec.arms().len();
    assert_eq!(ticks, spec.ticks());

    // Eq. 1 per robot and tick. Row 0's midpoint needs the plan at t = 0, which no row holds:
    // rows 1.. are checked.
    let g = *spec.gravity();
    let mut worst: f64 = 0.0;
    for arm in spec.arms() {
        let model = arm.model();
        let mut data = Data::new(model);
        let r = arm.base().rotation;
        let g_base = r.tr_mul(&g);
        let scale = (1..ticks)
            .flat_map(|k| joints[&(k, arm.name().to_string())][3].clone())
            .fold(0.0_f64, |a, x| a.max(x.abs()));
        for k in 1..ticks {
            let prev = &joints[&(k - 1, arm.name().to_string())];
            let this = &joints[&(k, arm.name().to_string())];
            let mean = |i: usize| -> Vec<f64> {
                prev[i]
                    .iter()
                    .zip(&this[i])
                    .map(|(a, b)| 0.5 * (a + b))
                    .collect()
            };
            let (q, qd, qdd) = (mean(0), mean(1), mean(2));
            let w = planned[&(k, arm.name().to_string())];
            let f_base = r.tr_mul(&w.fixed_rows::<3>(0).into_owned());
            let m_base = r.tr_mul(&w.fixed_rows::<3>(3).into_owned());
            let external = [ExternalWrench {
                frame: arm.grip_frame(),
                wrench: Vector6::new(f_base.x, f_base.y, f_base.z, m_base.x, m_base.y, m_base.z),
            }];
            let tau = rnea(model, &mut data, &q, &qd, &qdd, &g_base, &external).unwrap();
            for (j, (&got, &want)) in tau.iter().zip(&this[3]).enumerate() {
                let rel = (got - want).abs() / scale;
                worst = worst.max(rel);
                // 1e-9 of the largest feed-forward torque: the files hold every number to its
                // shortest round-trip representation, so what is left is the rounding of two
                // RNEA evaluations (about 1e-14); an off-by-half-a-step convention gives 1e-4.
                assert!(
                    rel <= 1e-9,
                    "{} joint {j} at row {k}: eq. 1 gives {got}, tau_ff is {want} ({rel:e} of {scale})",
                    arm.name()
                );
            }
        }
    }
    eprintln!("eq. 1 from the files: worst {worst:e} of the largest |tau_ff|");

    // The object's Newton balance at the midpoint: Σ f_i = m (a − g), with `a` the mean of the
    // planned accelerations of the two rows. The run samples the object exactly at t − dt/2;
    // the mean of the rows differs from it by O(dt² ä) (about 1e-7 of m|g| here), hence 1e-6.
    let (oh, orows) = csv(&out.join("object.csv"));
    let acc = ["plan_ax", "plan_ay", "plan_az"].map(|c| col(&oh, c));
    let a = |k: usize| Vector3::from_iterator(acc.iter().map(|&c| f(&orows[k][c])));
    let m = spec.object().mass();
    for k in 1..ticks {
        let sum: Vector3<f64> = spec
            .arms()
            .iter()
            .map(|arm| {
                planned[&(k, arm.name().to_string())]
                    .fixed_rows::<3>(0)
                    .into_owned()
            })
            .sum();
        let want = m * (0.5 * (a(k - 1) + a(k)) - g);
        let rel = (sum - want).norm() / (m * g.norm());
        assert!(rel <= 1e-6, "row {k}: Σ f_i off the balance by {rel:e}");
    }
    let _ = std::fs::remove_dir_all(&out);
}
