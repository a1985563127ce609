//! Tests of the `loadshare` binary (run as a subprocess): `inspect` and `dynamics` against the
//! Pinocchio goldens in `crates/dynamics/tests/data/*.json`, `bench`'s output shape, and `solve` on the
//! generated scenario files in `assets/scenarios/` (see `examples/make_problem.rs`), including
//! bad inputs (non-zero exit, the element at fault named on stderr, never a panic).
//!
//! Tolerance for golden comparisons: `|a − b| ≤ 1e-9 · max(1, ‖b‖_∞)` per quantity (relative to
//! the quantity's magnitude; an entry that Pinocchio computes as 2e-14 and we as 0 must not fail
//! a per-entry relative test).

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use serde_json::{Value, json};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn run(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_loadshare"))
        .args(args)
        .current_dir(root())
        .output()
        .expect("run loadshare")
}

fn stdout_json(out: &Output) -> Value {
    assert!(
        out.status.success(),
        "exit {:?}, stderr: {}",
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("stdout is one JSON document")
}

/// Non-zero exit, no panic, stderr mentions every needle.
fn assert_fails_naming(out: &Output, needles: &[&str]) {
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success(),
        "expected failure, got success; stdout: {}",
        String::from_utf8_lossy(&out.stdout)
    );
    assert!(!err.contains("panicked"), "panic: {err}");
    for n in needles {
        assert!(err.contains(n), "stderr does not name `{n}`: {err}");
    }
}

fn golden(name: &str) -> Value {
    // The dynamics crate's goldens (crates/dynamics/tests/data), read here to check the CLI.
    let text =
        std::fs::read_to_string(root().join("crates/dynamics/tests/data").join(name)).unwrap();
    serde_json::from_str(&text).unwrap()
}

fn temp_file(name: &str, contents: &str) -> PathBuf {
    let p = std::env::temp_dir().join(format!("loadshare-cli-{}-{name}", std::process::id()));
    std::fs::write(&p, contents).unwrap();
    p
}

fn flat(v: &Value) -> Vec<f64> {
    match v {
        Value::Number(n) => vec![n.as_f64().unwrap()],
        Value::Array(a) => a.iter().flat_map(flat).collect(),
        other => panic!("not numeric: {other}"),
    }
}

fn assert_close(what: &str, got: &Value, want: &Value, tol: f64) {
    let (g, w) = (flat(got), flat(want));
    assert_eq!(
        g.len(),
        w.len(),
        "{what}: {} entries vs {}",
        g.len(),
        w.len()
    );
    let scale = w.iter().fold(1.0_f64, |m, x| m.max(x.abs()));
    for (k, (a, b)) in g.iter().zip(&w).enumerate() {
        assert!(
            (a - b).abs() <= tol * scale,
            "{what}[{k}]: {a} vs golden {b}"
        );
    }
}

#[test]
fn no_arguments_runs_the_embedded_default_scenario() {
    // From a directory without the assets: the binary carries its scenario and URDFs.
    let out = Command::new(env!("CARGO_BIN_EXE_loadshare"))
        .current_dir(std::env::temp_dir())
        .output()
        .expect("run loadshare");
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{text}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        text.contains("two_ur5_lift_turn") && text.contains("completed"),
        "{text}"
    );
    assert!(
        text.contains("feedback share") && text.contains("real-time factor"),
        "{text}"
    );
}

#[test]
fn inspect_json_agrees_with_the_goldens() {
    for (asset, gold) in [
        ("ur5.urdf", "ur5.json"),
        ("panda.urdf", "panda.json"),
        ("planar_3r.urdf", "planar_3r.json"),
        ("dual_arm_torso.urdf", "dual_arm_torso.json"),
    ] {
        let path = root().join("assets/urdf").join(asset);
        let doc = stdout_json(&run(&[
            "inspect",
            "--json",
            "--urdf",
            path.to_str().unwrap(),
        ]));
        let g = golden(gold);
        assert_eq!(doc["dof"], g["nv"], "{asset}");
        let names: Vec<&Value> = doc["joints"]
            .as_array()
            .unwrap()
            .iter()
            .map(|j| &j["name"])
            .collect();
        let gnames: Vec<&Value> = g["joint_names"].as_array().unwrap().iter().collect();
        assert_eq!(names, gnames, "{asset}");
        assert_close(
            &format!("{asset} total_mass"),
            &doc["total_mass"],
            &g["total_mass"],
            1e-12,
        );
        assert_close(
            &format!("{asset} moving_mass"),
            &doc["moving_mass"],
            &g["moving_mass"],
            1e-12,
        );
        for (j, gj) in doc["joints"]
            .as_array()
            .unwrap()
            .iter()
            .zip(g["joints"].as_array().unwrap())
        {
            for key in ["effort", "velocity", "lower", "upper"] {
                // Both write an absent limit as null.
                match (j[key].as_f64(), gj[key].as_f64()) {
                    (Some(a), Some(b)) => assert!(
                        (a - b).abs() <= 1e-12 * (1.0 + b.abs()),
                        "{asset} {key}: {a} vs {b}"
                    ),
                    (a, b) => assert!(
                        a.is_none() && b.is_none() && j[key].is_null() && gj[key].is_null(),
                        "{asset} {} {key}: {} vs golden {}",
                        gj["name"],
                        j[key],
                        gj[key]
                    ),
                }
            }
        }
    }
}

/// `dynamics` on the goldens' states: every reported quantity agrees with Pinocchio.
fn dynamics_against(gold: &str, asset: &str, lock: Option<&str>) {
    let g = golden(gold);
    let states: Vec<Value> = g["states"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| json!({"q": s["q"], "qd": s["qd"], "qdd": s["qdd"]}))
        .collect();
    let file = temp_file(
        &format!("{gold}-states.json"),
        &json!({ "states": states }).to_string(),
    );
    let urdf = root().join("assets/urdf").join(asset);
    let frame = g["frame"].as_str().unwrap();
    let mut args = vec![
        "dynamics",
        "--urdf",
        urdf.to_str().unwrap(),
        "--frame",
        frame,
        "--states",
        file.to_str().unwrap(),
    ];
    if let Some(l) = lock {
        args.extend(["--lock", l]);
    }
    let doc = stdout_json(&run(&args));
    assert_eq!(doc["joint_names"], g["joint_names"], "{gold}");
    let results = doc["results"].as_array().unwrap();
    assert_eq!(results.len(), states.len());
    for (k, (r, s)) in results
        .iter()
        .zip(g["states"].as_array().unwrap())
        .enumerate()
    {
        for key in [
            "tau",
            "mass_matrix",
            "gravity",
            "nonlinear",
            "frame_position",
            "frame_rotation",
            "jacobian",
            "jdot_qd",
        ] {
            assert_close(&format!("{gold} state {k} {key}"), &r[key], &s[key], 1e-9);
        }
    }
    let _ = std::fs::remove_file(file);
}

#[test]
fn dynamics_ur5_agrees_with_pinocchio() {
    dynamics_against("ur5.json", "ur5.urdf", None);
}

#[test]
fn dynamics_panda_locked_agrees_with_pinocchio() {
    dynamics_against(
        "panda_arm7.json",
        "panda.urdf",
        Some("panda_finger_joint1,panda_finger_joint2"),
    );
}

#[test]
fn dynamics_empty_states_and_zero_gravity() {
    let empty = temp_file("empty.json", r#"{"states":[]}"#);
    let urdf = root().join("assets/urdf/ur5.urdf");
    let doc = stdout_json(&run(&[
        "dynamics",
        "--urdf",
        urdf.to_str().unwrap(),
        "--frame",
        "tool0",
        "--states",
        empty.to_str().unwrap(),
    ]));
    assert_eq!(doc["joint_names"], golden("ur5.json")["joint_names"]);
    assert_eq!(doc["results"], json!([]));
    let g = golden("ur5.json");
    let s = &g["states"][0];
    let one = temp_file(
        "one.json",
        &json!({"states": [{"q": s["q"], "qd": s["qd"], "qdd": s["qdd"]}]}).to_string(),
    );
    let doc = stdout_json(&run(&[
        "dynamics",
        "--urdf",
        urdf.to_str().unwrap(),
        "--frame",
        "tool0",
        "--states",
        one.to_str().unwrap(),
        "--gravity",
        "0,0,0",
    ]));
    let r = &doc["results"][0];
    assert!(
        flat(&r["gravity"]).iter().all(|&x| x == 0.0),
        "{}",
        r["gravity"]
    );
    // τ without gravity = τ_golden − G_golden.
    let want: Vec<f64> = flat(&s["tau"])
        .iter()
        .zip(flat(&s["gravity"]))
        .map(|(t, gv)| t - gv)
        .collect();
    assert_close("tau at zero gravity", &r["tau"], &json!(want), 1e-9);
    let _ = std::fs::remove_file(empty);
    let _ = std::fs::remove_file(one);
}

#[test]
fn bench_json_has_every_algorithm() {
    // Not a speed claim: only that every algorithm was timed (median ns per call, and the
    // per-algorithm statistics are ordered min ≤ median ≤ max).
    let doc = stdout_json(&run(&["bench", "--json", "--n", "50", "--reps", "3"]));
    for key in ["fk", "jacobian", "rnea", "crba", "aba", "coriolis"] {
        let v = doc["median_ns"][key]
            .as_f64()
            .unwrap_or_else(|| panic!("no median_ns.{key} in {doc}"));
        assert!(v > 0.0 && v.is_finite(), "{key} = {v}");
        let st = &doc["stats"][key];
        let (lo, med, hi) = (
            st["min"].as_f64().unwrap(),
            st["median"].as_f64().unwrap(),
            st["max"].as_f64().unwrap(),
        );
        assert!(lo > 0.0 && lo <= med && med <= hi, "{key}: {st}");
    }
    assert_eq!(doc["n_states"], 50);
    assert_eq!(doc["reps"], 3);
}

fn scenario(name: &str) -> PathBuf {
    root().join("assets/scenarios").join(name)
}

fn solve(path: &Path, method: &str) -> Value {
    stdout_json(&run(&["solve", path.to_str().unwrap(), "--method", method]))
}

#[test]
fn solve_scenarios_with_every_method() {
    for file in ["two_ur5_box.json", "two_ur5_panda_box.json"] {
        let p = scenario(file);
        let mut cost = std::collections::HashMap::new();
        for method in [
            "exact",
            "clarabel-reduced",
            "clarabel-full",
            "pseudo-inverse",
        ] {
            let d = solve(&p, method);
            assert_eq!(d["status"], "optimal", "{file} {method}: {d}");
            let alpha = flat(&d["alpha"]);
            let sum: f64 = alpha.iter().sum();
            assert!((sum - 1.0).abs() < 1e-6, "{file} {method}: sum alpha {sum}");
            cost.insert(method, d["cost"].as_f64().unwrap());
        }
        let (e, r, f) = (
            cost["exact"],
            cost["clarabel-reduced"],
            cost["clarabel-full"],
        );
        assert!(
            (e - r).abs() <= 1e-6 * e.abs(),
            "{file}: exact {e} vs clarabel-reduced {r}"
        );
        assert!(
            f <= e * (1.0 + 1e-6),
            "{file}: clarabel-full {f} > exact {e}"
        );
    }
    // The symmetric two-UR5 instant: equal shares.
    let d = solve(&scenario("two_ur5_box.json"), "exact");
    let a = flat(&d["alpha"]);
    assert!(
        (a[0] - 0.5).abs() < 1e-9 && (a[1] - 0.5).abs() < 1e-9,
        "{a:?}"
    );
}

/// An infeasible problem is a valid input without an answer: exit status 1, the document (with
/// the reason) on stdout, one `error:` line on stderr.
#[test]
fn solve_heavy_box_is_infeasible_with_reason() {
    let path = scenario("two_ur5_box_heavy.json");
    let out = run(&["solve", path.to_str().unwrap(), "--method", "exact"]);
    assert_eq!(out.status.code(), Some(1), "{out:?}");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.starts_with("error: ") && err.contains("infeasible (exact)"),
        "{err}"
    );
    let d: Value = serde_json::from_slice(&out.stdout).expect("stdout is one JSON document");
    assert_eq!(d["status"], "infeasible");
    assert_eq!(d["alpha"], Value::Null);
    let inf = &d["diagnostics"]["infeasibility"];
    assert!(
        inf["reason"].as_str().unwrap().contains("alpha_max"),
        "{inf}"
    );
    assert_eq!(inf["detail"]["kind"], "sum_alpha_max_below_one");
    // Each robot's largest share is set by a joint's bound.
    for s in d["diagnostics"]["reduced"]["alpha_max_source"]
        .as_array()
        .unwrap()
    {
        assert_eq!(s["kind"], "joint", "{s}");
    }
}

#[test]
fn bad_inputs_fail_cleanly() {
    let base: Value =
        serde_json::from_str(&std::fs::read_to_string(scenario("two_ur5_box.json")).unwrap())
            .unwrap();
    // Missing file.
    assert_fails_naming(
        &run(&["solve", "/nonexistent/problem.json"]),
        &["/nonexistent/problem.json"],
    );
    // Malformed JSON (truncated).
    let p = temp_file("trunc.json", r#"{"gravity":[0,0,"#);
    assert_fails_naming(
        &run(&["solve", p.to_str().unwrap()]),
        &[p.to_str().unwrap(), "line 1"],
    );
    // NaN is not JSON: rejected by the parser, located.
    let text = base.to_string().replacen("\"mass\":3.0", "\"mass\":NaN", 1);
    assert!(text.contains("NaN"));
    let p = temp_file("nan.json", &text);
    assert_fails_naming(
        &run(&["solve", p.to_str().unwrap()]),
        &[p.to_str().unwrap(), "column"],
    );
    // Wrong Jacobian shape.
    let mut bad = base.clone();
    bad["robots"][0]["jacobian"].as_array_mut().unwrap().pop();
    let p = temp_file("jac.json", &bad.to_string());
    assert_fails_naming(
        &run(&["solve", p.to_str().unwrap()]),
        &["robot 0", "jacobian", "5 rows"],
    );
    let mut bad = base.clone();
    bad["robots"][1]["jacobian"][2]
        .as_array_mut()
        .unwrap()
        .pop();
    let p = temp_file("jacrow.json", &bad.to_string());
    assert_fails_naming(
        &run(&["solve", p.to_str().unwrap()]),
        &["robot 1", "jacobian", "row 2"],
    );
    // tau_min > tau_max.
    let mut bad = base.clone();
    bad["robots"][1]["tau_min"][3] = json!(50.0);
    let p = temp_file("rev.json", &bad.to_string());
    assert_fails_naming(
        &run(&["solve", p.to_str().unwrap()]),
        &["robot 1", "joint 3", "tau_min"],
    );
    // Wrong vector length.
    let mut bad = base.clone();
    bad["robots"][0]["u"].as_array_mut().unwrap().pop();
    let p = temp_file("ulen.json", &bad.to_string());
    assert_fails_naming(&run(&["solve", p.to_str().unwrap()]), &["robot 0"]);
    // Unknown frame, unknown lock joint.
    let empty = temp_file("empty2.json", r#"{"states":[]}"#);
    let ur5 = root().join("assets/urdf/ur5.urdf");
    assert_fails_naming(
        &run(&[
            "dynamics",
            "--urdf",
            ur5.to_str().unwrap(),
            "--frame",
            "no_such_frame",
            "--states",
            empty.to_str().unwrap(),
        ]),
        &["no_such_frame"],
    );
    let panda = root().join("assets/urdf/panda.urdf");
    assert_fails_naming(
        &run(&[
            "dynamics",
            "--urdf",
            panda.to_str().unwrap(),
            "--frame",
            "panda_hand_tcp",
            "--lock",
            "no_such_joint",
            "--states",
            empty.to_str().unwrap(),
        ]),
        &["no_such_joint"],
    );
    // A URDF whose joint names a parent link that does not exist.
    let urdf = std::fs::read_to_string(&ur5).unwrap();
    let ghost = urdf.replacen(
        "<parent link=\"shoulder_link\"/>",
        "<parent link=\"ghost_link\"/>",
        1,
    );
    assert_ne!(
        ghost, urdf,
        "the UR5 asset changed: update the substitution"
    );
    let p = temp_file("ghost.urdf", &ghost);
    assert_fails_naming(
        &run(&["inspect", "--urdf", p.to_str().unwrap()]),
        &["ghost_link", "shoulder_lift_joint"],
    );
    // Wrong state length for dynamics.
    let short = temp_file(
        "short.json",
        r#"{"states":[{"q":[0,0,0],"qd":[0,0,0,0,0,0],"qdd":[0,0,0,0,0,0]}]}"#,
    );
    assert_fails_naming(
        &run(&[
            "dynamics",
            "--urdf",
            ur5.to_str().unwrap(),
            "--frame",
            "tool0",
            "--states",
            short.to_str().unwrap(),
        ]),
        &["state 0", "q"],
    );
    // A non-finite gravity component is rejected by argument parsing.
    assert_fails_naming(
        &run(&[
            "dynamics",
            "--states",
            short.to_str().unwrap(),
            "--gravity",
            "0,0,nan",
        ]),
        &["--gravity", "not finite"],
    );
}

fn rel_close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * a.abs().max(b.abs()).max(1.0)
}

/// Every method's output carries the documented keys with the right shapes, the internal force
/// under both definitions (the scenario files carry `contact_stiffness`), and `clarabel-full`
/// reports both optima with their ratio.
#[test]
fn solve_output_schema_for_every_method() {
    let path = scenario("two_ur5_panda_box.json");
    let input: Value = serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    let dofs: Vec<usize> = input["robots"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r["u"].as_array().unwrap().len())
        .collect();
    assert_eq!(dofs, vec![6, 6, 7]);
    let exact = solve(&path, "exact");
    for method in [
        "exact",
        "clarabel-reduced",
        "clarabel-full",
        "pseudo-inverse",
    ] {
        let d = solve(&path, method);
        assert_eq!(d["status"], "optimal", "{method}");
        assert_eq!(d["method"], method);
        let tau = d["tau"].as_array().unwrap();
        assert_eq!(
            tau.iter()
                .map(|t| t.as_array().unwrap().len())
                .collect::<Vec<_>>(),
            dofs,
            "{method}: one torque per joint per robot"
        );
        assert_eq!(d["wrench"].as_array().unwrap().len(), 6);
        for key in ["grip_wrenches", "reference_wrenches"] {
            let w = d[key].as_array().unwrap();
            assert_eq!(w.len(), 3, "{method} {key}");
            assert!(w.iter().all(|x| x.as_array().unwrap().len() == 6));
        }
        // Σ h_i = F whatever the method (force balance, Choi–Lee eq. 6).
        for k in 0..6 {
            let sum: f64 = d["reference_wrenches"]
                .as_array()
                .unwrap()
                .iter()
                .map(|h| h[k].as_f64().unwrap())
                .sum();
            let f = d["wrench"][k].as_f64().unwrap();
            assert!(
                rel_close(sum, f, 1e-6),
                "{method}: Σh[{k}] = {sum} ≠ F = {f}"
            );
        }
        let internal = &d["internal"];
        for def in ["euclidean", "stiffness_weighted"] {
            let c = &internal[def];
            assert!(c["norm"].as_f64().unwrap() >= 0.0, "{method} {def}");
            assert_eq!(c["per_robot"].as_array().unwrap().len(), 3);
        }
        assert!(internal["choi_lee_residual"].as_f64().unwrap() >= 0.0);
        assert!(d["diagnostics"].is_object());
    }
    // Zero-internal-force solutions are α-splits: Choi–Lee's residual vanishes.
    assert!(exact["internal"]["choi_lee_residual"].as_f64().unwrap() < 1e-9);
    let full = solve(&path, "clarabel-full");
    let diag = &full["diagnostics"];
    let z = diag["zero_internal_cost"].as_f64().unwrap();
    let f = diag["full_cost"].as_f64().unwrap();
    let ratio = diag["cost_ratio_zero_internal_over_full"].as_f64().unwrap();
    assert!(rel_close(z, exact["cost"].as_f64().unwrap(), 1e-9));
    assert!(rel_close(f, full["cost"].as_f64().unwrap(), 1e-9));
    assert!(rel_close(ratio, z / f, 1e-12));
    assert!(
        ratio >= 1.0 - 1e-6,
        "internal forces can only lower the optimum"
    );
    assert_eq!(diag["internal_wrench"].as_array().unwrap().len(), 3);
}

/// `null` torque bounds mean ±∞: with every bound null, the full formulation is the unbounded
/// weighted pseudo-inverse (same optimum), and the exact zero-internal-force split is optimal.
#[test]
fn solve_null_bounds_are_infinite() {
    let mut input: Value =
        serde_json::from_str(&std::fs::read_to_string(scenario("two_ur5_box.json")).unwrap())
            .unwrap();
    for r in input["robots"].as_array_mut().unwrap() {
        let n = r["u"].as_array().unwrap().len();
        r["tau_min"] = json!(vec![Value::Null; n]);
        r["tau_max"] = json!(vec![Value::Null; n]);
    }
    let path = temp_file("null-bounds.json", &input.to_string());
    let exact = solve(&path, "exact");
    assert_eq!(exact["status"], "optimal");
    let full = solve(&path, "clarabel-full");
    let pinv = solve(&path, "pseudo-inverse");
    assert!(rel_close(
        full["cost"].as_f64().unwrap(),
        pinv["cost"].as_f64().unwrap(),
        1e-6
    ));
    assert!(
        pinv["diagnostics"]["bound_violations"]
            .as_array()
            .unwrap()
            .is_empty()
    );
    // No bound can be active.
    for a in exact["diagnostics"]["active_bounds"].as_array().unwrap() {
        for end in ["at_min", "at_max"] {
            assert!(a[end].is_null() || a[end]["kind"] == "share", "{a}");
        }
    }
}

/// `--lock` clamps 0 into the joint's limits (panda_joint4 ∈ [−3.0718, −0.0698]) and the locked
/// model's torques equal the full model's at the locked value with zero joint rate: an
/// independent path through the unlocked model.
#[test]
fn dynamics_lock_clamps_into_limits() {
    let urdf = "assets/urdf/panda.urdf";
    let fingers = "panda_finger_joint1,panda_finger_joint2";
    let full_inspect = stdout_json(&run(&["inspect", "--urdf", urdf, "--json"]));
    let j4 = full_inspect["joints"]
        .as_array()
        .unwrap()
        .iter()
        .find(|j| j["name"] == "panda_joint4")
        .unwrap()
        .clone();
    let upper = j4["upper"].as_f64().unwrap();
    assert!(upper < 0.0, "panda_joint4 excludes 0: the lock must clamp");
    let q6 = [0.1, -0.4, 0.2, 0.3, 1.2, -0.5];
    let qd6 = [0.3, -0.2, 0.1, 0.4, -0.3, 0.2];
    let qdd6 = [0.5, 0.1, -0.3, 0.2, 0.4, -0.1];
    let states = json!({"states": [{"q": q6, "qd": qd6, "qdd": qdd6}]});
    let sp = temp_file("lock6.json", &states.to_string());
    let locked = stdout_json(&run(&[
        "dynamics",
        "--urdf",
        urdf,
        "--frame",
        "panda_hand_tcp",
        "--states",
        sp.to_str().unwrap(),
        "--lock",
        &format!("{fingers},panda_joint4"),
    ]));
    let names: Vec<&str> = locked["joint_names"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_str().unwrap())
        .collect();
    assert_eq!(names.len(), 6);
    assert!(!names.contains(&"panda_joint4"));
    // The same instant on the 7-joint model, joint 4 held at its upper limit.
    let ins = |v: &[f64; 6], x: f64| {
        let mut w = v.to_vec();
        w.insert(3, x);
        w
    };
    let states7 =
        json!({"states": [{"q": ins(&q6, upper), "qd": ins(&qd6, 0.0), "qdd": ins(&qdd6, 0.0)}]});
    let sp7 = temp_file("lock7.json", &states7.to_string());
    let full = stdout_json(&run(&[
        "dynamics",
        "--urdf",
        urdf,
        "--frame",
        "panda_hand_tcp",
        "--states",
        sp7.to_str().unwrap(),
        "--lock",
        fingers,
    ]));
    let (a, b) = (&locked["results"][0], &full["results"][0]);
    let mut tau7 = flat(&b["tau"]);
    tau7.remove(3);
    let tau6 = flat(&a["tau"]);
    for (x, y) in tau6.iter().zip(&tau7) {
        assert!(
            rel_close(*x, *y, 1e-9),
            "locked τ {tau6:?} vs full τ {tau7:?}"
        );
    }
    assert_close(
        "frame_position",
        &a["frame_position"],
        &b["frame_position"],
        1e-12,
    );
}

/// A model with no moving joint left has nothing to time: a clear error, not a panic.
#[test]
fn bench_without_moving_joints_fails_cleanly() {
    let out = run(&[
        "bench",
        "--lock",
        "shoulder_pan_joint,shoulder_lift_joint,elbow_joint,wrist_1_joint,wrist_2_joint,wrist_3_joint",
        "--n",
        "5",
        "--reps",
        "1",
    ]);
    assert_fails_naming(&out, &["no moving joint"]);
}

/// A massless object at rest needs F = 0: the zero-internal-force methods still answer (any
/// split carries nothing; τ_i = u_i), the internal-force methods report no shares (`null`, since
/// shares along F = 0 are undefined) and may still beat it by pushing the arms against each
/// other.
#[test]
fn solve_zero_wrench() {
    let mut input: Value =
        serde_json::from_str(&std::fs::read_to_string(scenario("two_ur5_box.json")).unwrap())
            .unwrap();
    input["object"]["mass"] = json!(0.0);
    input["object"]["acceleration"] = json!([0.0, 0.0, 0.0]);
    let path = temp_file("zero-wrench.json", &input.to_string());
    let exact = solve(&path, "exact");
    assert_eq!(exact["status"], "optimal");
    assert!(flat(&exact["wrench"]).iter().all(|&x| x == 0.0));
    // τ_i = u_i exactly.
    for (t, r) in exact["tau"]
        .as_array()
        .unwrap()
        .iter()
        .zip(input["robots"].as_array().unwrap())
    {
        assert_eq!(flat(t), flat(&r["u"]));
    }
    for method in ["clarabel-full", "pseudo-inverse"] {
        let d = solve(&path, method);
        assert_eq!(d["status"], "optimal", "{method}");
        assert!(d["alpha"].is_null(), "{method}: {}", d["alpha"]);
        assert!(d["cost"].as_f64().unwrap() <= exact["cost"].as_f64().unwrap() * (1.0 + 1e-9));
    }
}
