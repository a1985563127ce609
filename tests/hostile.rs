//! The reproducers of the hostile-input issue, each run through the binary: the documented exit
//! status, one `error:` line naming the element or limit at fault, and bounded CPU time and
//! memory (README, "Limits and hostile input").
//!
//! Inputs are the files in `tests/data/hostile/`, and for the ones too big to keep in the
//! repository (a 300,000-level nesting, chains of 8,000 and 30,000 links, files past the size
//! limits), files written by the generators below into `CARGO_TARGET_TMPDIR`.
//!
//! Budget per run: 2 CPU seconds (the issue's bound; CPU time, not wall-clock time, so that a
//! loaded CI machine does not fail it) and 512 MiB of address space (the binary starts in under
//! 32 MiB; the 30,000-level nesting used 1.9 GiB before the depth limit). A run past either is
//! ended by a signal, which [`contract::check`] reports.

#[path = "support/contract.rs"]
mod contract;

use std::path::{Path, PathBuf};
use std::time::Duration;

use contract::{Budget, Outcome};
use serde_json::Value;

const BUDGET: Budget = Budget {
    cpu_seconds: 2,
    memory_kib: 512 * 1024,
};

/// Wall-clock bound, far above the CPU bound: only a run that waits for something could reach it.
const WALL: Duration = Duration::from_secs(60);

fn hostile(name: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/hostile")
        .join(name)
        .to_string_lossy()
        .into_owned()
}

fn root_path(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(rel)
}

fn asset(name: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("assets/urdf")
        .join(name)
        .to_string_lossy()
        .into_owned()
}

/// Writes `text` to `name` in the test's scratch directory (once per test binary run).
fn generated(name: &str, text: impl FnOnce() -> String) -> String {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("hostile");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, text()).unwrap();
    path.to_string_lossy().into_owned()
}

/// `<robot>` with one link and `levels` nested `<a>` elements.
fn nested(levels: usize) -> String {
    format!(
        "<robot name=\"n\"><link name=\"base\"/>{}{}</robot>\n",
        "<a>".repeat(levels),
        "</a>".repeat(levels)
    )
}

/// A serial chain of `n` continuous joints, links `l0` … `ln` of 1 kg.
fn chain(n: usize) -> String {
    let mut s = String::from("<robot name=\"c\"><link name=\"l0\"/>\n");
    for i in 1..=n {
        s.push_str(&format!(
            "<link name=\"l{i}\"><inertial><mass value=\"1\"/><inertia ixx=\"1\" ixy=\"0\" \
             ixz=\"0\" iyy=\"1\" iyz=\"0\" izz=\"1\"/></inertial></link><joint name=\"j{i}\" \
             type=\"continuous\"><parent link=\"l{}\"/><child link=\"l{i}\"/><origin \
             xyz=\"0 0 0.1\"/><axis xyz=\"0 0 1\"/></joint>\n",
            i - 1
        ));
    }
    s.push_str("</robot>\n");
    s
}

/// Runs `args` under the budget and checks the contract, the exit status and that the `error:`
/// line (status 1 or 2) names every needle. Returns the outcome for further checks.
fn expect(case: &str, args: &[&str], status: i32, needles: &[&str]) -> Outcome {
    let out = contract::run_limited(args, BUDGET);
    let command = args[0];
    if let Err(why) = contract::check(command, &out) {
        panic!("{case}: {why}");
    }
    assert!(out.wall < WALL, "{case}: took {:?}", out.wall);
    assert_eq!(out.code, Some(status), "{case}: stderr {}", out.stderr);
    let first = out.stderr.lines().next().unwrap_or("");
    for n in needles {
        assert!(first.contains(n), "{case}: `{n}` not in {first:?}");
    }
    println!("{case}: exit {status} in {:?}: {first}", out.wall);
    out
}

fn doc(out: &Outcome) -> Value {
    serde_json::from_slice(&out.stdout).unwrap()
}

/// Issue item 1: a limit range that overflows (`upper − lower` = inf) is an "unlimited"
/// sentinel when sampling, not a panic.
#[test]
fn bench_limit_range_overflow() {
    let f = hostile("limit_range_overflow.urdf");
    let args = [
        "bench", "--urdf", &f, "--frame", "b", "--n", "1", "--reps", "1", "--json",
    ];
    let d = doc(&expect("limit_range_overflow", &args, 0, &[]));
    assert_eq!(d["dof"], 1);
}

/// Issue item 2: nesting is refused by a byte scan before any parser runs.
#[test]
fn deep_nesting_is_refused_before_parsing() {
    let f = hostile("nested_30k.urdf");
    let needles = [
        "nested_30k.urdf",
        "max_depth",
        "limit of 32 levels",
        "level 33",
    ];
    expect("nested_30k", &["inspect", "--urdf", &f], 2, &needles);
    let f = generated("nested_300k.urdf", || nested(300_000));
    let args = ["dynamics", "--urdf", &f, "--frame", "base", "--states", "-"];
    expect("nested_300k", &args, 2, &["max_depth"]);
}

/// Issue item 3: size limits, each naming the limit and the value found.
#[test]
fn size_limits_name_the_limit() {
    let zero = hostile("one_state_zero.json");
    let long = generated("chain_30000.urdf", || chain(30_000));
    let args = [
        "dynamics", "--urdf", &long, "--frame", "l1", "--states", &zero,
    ];
    let needles = ["30000 <joint> elements", "limit of 10000", "max_joints"];
    expect("chain_30000 dynamics", &args, 2, &needles);

    let f = generated("chain_8000.urdf", || chain(8_000));
    let needles = ["degrees of freedom: 8000", "limit of 1000", "--max-dof"];
    let args = [
        "bench", "--urdf", &f, "--frame", "l8000", "--n", "1", "--reps", "1",
    ];
    expect("chain_8000 bench", &args, 2, &needles);
    let args = ["dynamics", "--urdf", &f, "--frame", "l1", "--states", &zero];
    expect("chain_8000 dynamics", &args, 2, &needles);

    // Files past 16 MiB are refused before they are read.
    let big = generated("big.urdf", || {
        format!(
            "<robot name=\"b\"><link name=\"a\"/><!--{}--></robot>",
            " ".repeat(17 << 20)
        )
    });
    let needles = ["big.urdf", "more than the limit of 16777216 bytes"];
    expect(
        "urdf over 16 MiB",
        &["inspect", "--urdf", &big],
        2,
        &needles,
    );
    let big = generated("big.json", || {
        format!("{{\"states\":[]}}{}", " ".repeat(17 << 20))
    });
    let p3 = asset("planar_3r.urdf");
    let args = [
        "dynamics", "--urdf", &p3, "--frame", "tool", "--states", &big,
    ];
    let needles = ["big.json", "larger than the limit of 16777216 bytes"];
    expect("states over 16 MiB", &args, 2, &needles);

    // A scenario past 1 MiB is refused by the same reader, naming the file; an endless device
    // is refused before it is opened.
    let big = generated("big_scenario.toml", || {
        format!("#{}\n", " ".repeat(2 << 20))
    });
    let needles = [
        "big_scenario.toml",
        "larger than the limit of 1048576 bytes",
    ];
    expect("scenario over 1 MiB", &["run", &big], 2, &needles);
    #[cfg(target_os = "linux")]
    expect(
        "scenario from /dev/zero",
        &["run", "/dev/zero"],
        2,
        &["/dev/zero", "not a regular file (a character device)"],
    );

    // Robots: past the limit, refused at once; 500 on a ring set up within the CPU budget (it
    // took 30 s when the kernel of G was computed at set-up; the ring's geometry overlaps the
    // object, so the run stops at the t = 0 check, after every set-up stage).
    let ring = |n: usize| {
        let mut t = format!(
            "name = \"ring\"\n[simulation]\nduration = 0.01\n[object]\nshape = \"cylinder\"\n\
             size = [{r}, 0.05]\nmass = 100.0\n",
            r = 0.09 * n as f64
        );
        let urdf = asset("ur5.urdf");
        for i in 0..n {
            let a = std::f64::consts::TAU * i as f64 / n as f64;
            let r = 0.09 * n as f64 + 0.45;
            t += &format!(
                "[[robot]]\nname = \"r{i}\"\nurdf = \"{urdf}\"\n\
                 base = {{ xyz = [{x}, {y}, 0.0], rpy = [0.0, 0.0, {yaw}] }}\n\
                 grip_frame = \"tool0\"\ngrip = {{ xyz = [{gx}, {gy}, 0.0], rpy = [0.0, 1.5707963, {a}] }}\n",
                x = r * a.cos(),
                y = r * a.sin(),
                yaw = a + std::f64::consts::PI,
                gx = (r - 0.45) * a.cos(),
                gy = (r - 0.45) * a.sin(),
            );
        }
        t + "[[waypoint]]\nt = 0.0\nxyz = [0.0, 0.0, 0.4]\n"
    };
    let many = generated("ring_1001.toml", || ring(1001));
    expect(
        "1001 robots",
        &["run", &many],
        2,
        &["1001 robots: at most 1000 are accepted"],
    );
    let ring500 = generated("ring_500.toml", || ring(500));
    let out = contract::run_limited(&["run", &ring500, "--json"], BUDGET);
    assert!(
        matches!(out.code, Some(0..=2)),
        "ring of 500: {:?} {}",
        out.code,
        out.stderr
    );
    println!("ring of 500 robots: exit {:?} in {:?}", out.code, out.wall);

    // The longest accepted run (1,000,000 ticks: about 2 GB of plan and records) under this
    // test's 512 MiB address space says so before it starts, instead of aborting mid-run.
    let million = generated("million_ticks.toml", || {
        std::fs::read_to_string(root_path("assets/scenarios/two_ur5_lift_turn.toml"))
            .unwrap()
            .replace("../urdf/ur5.urdf", &asset("ur5.urdf"))
            .replacen("duration = 2.5 ", "duration = 1000.0 ", 1)
    });
    expect(
        "a million ticks in 512 MiB",
        &["run", &million, "--json"],
        2,
        &["1000001 ticks", "cannot get that much memory"],
    );

    // More numbers than `dynamics` prints in one document (3 DoF: 54 per state).
    let many = generated("many_states.json", || {
        let one = r#"{"q":[0,0,0],"qd":[0,0,0],"qdd":[0,0,0]}"#;
        format!("{{\"states\":[{}]}}", vec![one; 200_000].join(","))
    });
    let args = [
        "dynamics", "--urdf", &p3, "--frame", "tool", "--states", &many,
    ];
    let needles = ["200000 states", "10800000, more than the limit of 10000000"];
    expect("200,000 states", &args, 2, &needles);

    // More robots than `solve` accepts.
    let crowd = generated("crowd.json", || {
        let mut p: Value =
            serde_json::from_str(&std::fs::read_to_string(hostile("all_zero.json")).unwrap())
                .unwrap();
        let r = p["robots"][0].clone();
        p["robots"] = Value::Array(vec![r; 129]);
        p.to_string()
    });
    let needles = ["robots: 129", "limit of 128"];
    expect("129 robots", &["solve", &crowd], 2, &needles);
}

/// Issue item 4: finite inputs whose results would overflow are refused where they enter,
/// naming the element or field and the bound; nothing prints `null` for a number.
#[test]
fn overflowing_inputs_are_refused_at_the_boundary() {
    let zero = hostile("one_state_zero.json");
    let f = hostile("origin_1e200.urdf");
    let args = ["dynamics", "--urdf", &f, "--frame", "b", "--states", &zero];
    let needles = [
        "link \"b\" <inertial> <origin>",
        "xyz=\"1e200 0 0\"",
        "|x| <= 1e6 m",
    ];
    expect("origin 1e200", &args, 2, &needles);

    let p3 = asset("planar_3r.urdf");
    let qd = hostile("planar_3r_qd_1e155.json");
    let args = [
        "dynamics", "--urdf", &p3, "--frame", "tool", "--states", &qd,
    ];
    let needles = [
        "state 0",
        "`qd[0]` (joint \"joint1\") = 1e155",
        "|x| <= 1e6",
    ];
    expect("qd 1e155", &args, 2, &needles);

    let z3 = hostile("planar_3r_zero.json");
    let args = [
        "dynamics",
        "--urdf",
        &p3,
        "--frame",
        "tool",
        "--states",
        &z3,
        "--gravity",
        "0,0,-1e308",
    ];
    expect("gravity 1e308", &args, 2, &["--gravity", "|x| <= 1e6"]);

    let f = hostile("heavy_fixed_pair.urdf");
    let needles = ["link \"a\" <inertial> <mass>", "|x| <= 1e9 kg"];
    expect(
        "mass 1e308 --json",
        &["inspect", "--urdf", &f, "--json"],
        2,
        &needles,
    );
    expect("mass 1e308 text", &["inspect", "--urdf", &f], 2, &needles);

    let f = hostile("inertia_1e308.urdf");
    let args = ["dynamics", "--urdf", &f, "--frame", "b", "--states", &zero];
    let needles = [
        "link \"b\" <inertial> <inertia>",
        "iyy",
        "|x| <= 1e12 kg·m²",
    ];
    expect("inertia 1e308", &args, 2, &needles);

    let f = hostile("pinv_acceleration_1e154.json");
    let needles = ["`object.acceleration[0]` = 1e154", "|x| <= 1e6"];
    let args = ["solve", &f, "--method", "pseudo-inverse"];
    expect("acceleration 1e154", &args, 2, &needles);

    let f = hostile("object_mass_subnormal.json");
    let needles = ["`object.mass` = 1e-320", "1e-12 <= |x| <= 1e9 kg"];
    expect("mass 1e-320", &["solve", &f], 2, &needles);
    let f = hostile("object_inertia_1e-162.json");
    let needles = ["`object.inertia[0][0]` = 1e-162", "1e-18 <= |x|"];
    expect("inertia 1e-162", &["solve", &f], 2, &needles);
    let f = hostile("weights_1.7e308.json");
    let needles = ["`robots[0].weights[0]` = 1.7e308", "<= 1e12"];
    expect("weights 1.7e308", &["solve", &f], 2, &needles);
    // 1.8e308 is not a double: the JSON parser refuses it, located.
    let f = hostile("weights_1.8e308.json");
    let needles = ["weights_1.8e308.json: invalid JSON input"];
    let out = expect("weights 1.8e308", &["solve", &f], 2, &needles);
    assert!(
        out.stderr.contains("number out of range at line 1 column"),
        "{}",
        out.stderr
    );

    // 0/0 is defined: nothing to carry costs nothing either way, the ratio is 1.
    let f = hostile("all_zero.json");
    let args = ["solve", &f, "--method", "clarabel-full"];
    let d = doc(&expect("all zero", &args, 0, &[]));
    assert_eq!(d["diagnostics"]["cost_ratio_zero_internal_over_full"], 1.0);
}

/// The bounds are what keeps results finite: a 1000-joint chain (the `--max-dof` default) with
/// every length, mass and inertia at its bound, states and gravity at theirs, prints only finite
/// numbers (the contract check), well below overflow.
#[test]
fn inputs_at_the_bounds_stay_finite() {
    let n = 1000;
    let urdf = generated("at_the_bounds.urdf", || {
        let mut s = String::from("<robot name=\"b\"><link name=\"l0\"/>");
        for i in 1..=n {
            let (kind, limit, axis) = if i % 3 == 0 {
                let limit = r#"<limit lower="-1e6" upper="1e6" effort="1e30" velocity="1e30"/>"#;
                ("prismatic", limit, "1 1 0")
            } else {
                ("continuous", "", "0 0.3 1")
            };
            s.push_str(&format!(
                "<link name=\"l{i}\"><inertial><origin xyz=\"1e6 -1e6 1e6\"/><mass \
                 value=\"1e9\"/><inertia ixx=\"1e12\" ixy=\"0\" ixz=\"0\" iyy=\"1e12\" \
                 iyz=\"0\" izz=\"1e12\"/></inertial></link><joint name=\"j{i}\" \
                 type=\"{kind}\">{limit}<parent link=\"l{}\"/><child link=\"l{i}\"/><origin \
                 xyz=\"1e6 1e6 -1e6\" rpy=\"0.3 0.2 0.1\"/><axis xyz=\"{axis}\"/></joint>",
                i - 1
            ));
        }
        s.push_str("</robot>");
        s
    });
    let states = generated("at_the_bounds.json", || {
        let q: Vec<f64> = (0..n)
            .map(|i| if i % 2 == 0 { 1e6 } else { -1e6 })
            .collect();
        serde_json::json!({"states": [{"q": q, "qd": vec![1e6; n], "qdd": vec![-1e6; n]}]})
            .to_string()
    });
    let frame = format!("l{n}");
    let args = [
        "dynamics",
        "--urdf",
        &urdf,
        "--frame",
        &frame,
        "--states",
        &states,
        "--gravity",
        "1e6,-1e6,1e6",
    ];
    let d = doc(&expect("at the bounds", &args, 0, &[]));
    fn largest(v: &Value) -> f64 {
        match v {
            Value::Number(x) => x.as_f64().unwrap().abs(),
            Value::Array(a) => a.iter().map(largest).fold(0.0, f64::max),
            Value::Object(m) => m.values().map(largest).fold(0.0, f64::max),
            _ => 0.0,
        }
    }
    // 2.4e42 when written; 1e100 leaves room for a different summation order, and is still
    // far from 1.8e308.
    let big = largest(&d["results"]);
    assert!(big > 1e30 && big < 1e100, "{big:e}");
}

/// Issue item 5: one exit-status contract for every command and method.
#[test]
fn exit_statuses_agree() {
    let p3 = asset("planar_3r.urdf");
    let f = hostile("states_not_utf8.json");
    let args = ["dynamics", "--urdf", &p3, "--frame", "tool", "--states", &f];
    let needles = [
        "states_not_utf8.json",
        "not UTF-8 (invalid byte at offset 42)",
    ];
    expect("states not UTF-8", &args, 2, &needles);
    let f = hostile("problem_not_utf8.json");
    expect("problem not UTF-8", &["solve", &f], 2, &["not UTF-8"]);
    // A missing input file is input that cannot be used, like a missing URDF.
    expect(
        "missing problem",
        &["solve", "/nonexistent.json"],
        2,
        &["/nonexistent.json"],
    );
    let f = hostile("jacobian_1e308.json");
    for method in [
        "exact",
        "clarabel-reduced",
        "clarabel-full",
        "pseudo-inverse",
    ] {
        let args = ["solve", &f, "--method", method];
        let needles = ["`robots[0].jacobian[0][0]` = 1e308"];
        expect(&format!("jacobian 1e308 {method}"), &args, 2, &needles);
    }
}

/// Issue item 6: numbers in messages are written for people.
#[test]
fn messages_format_numbers_for_people() {
    let f = hostile("inertia_triangle.urdf");
    let needles = [
        "principal moments 0, 0, 0.004095 kg·m²",
        "triangle inequality",
    ];
    let out = expect("triangle", &["inspect", "--urdf", &f], 2, &needles);
    assert!(!out.stderr.contains("[0.0"), "{}", out.stderr);
}

/// Issue #14: hostile mesh files (a COLLADA face index past the vertices, which panicked inside
/// the parser; nesting 20,000 deep, which overflowed its stack; an STL header promising 1e9
/// triangles; a file past 64 MiB) are each a `not_read` reason in `inspect`, never a crash.
#[test]
fn hostile_meshes_are_reasons_not_crashes() {
    let nested = generated("mesh_nested.dae", || {
        format!("{}{}", "<a>".repeat(20_000), "</a>".repeat(20_000))
    });
    let big = generated("mesh_big.stl", String::new);
    std::fs::OpenOptions::new()
        .write(true)
        .open(&big)
        .unwrap()
        .set_len((64 << 20) + 1)
        .unwrap();
    for (mesh, reason) in [
        (hostile("mesh_bad_index.dae"), "malformed dae"),
        (nested, "nest deeper than 256 levels"),
        (hostile("mesh_lying_count.stl"), ""),
        (big, "larger than the limit"),
    ] {
        let urdf = generated("mesh_holder.urdf", || {
            format!(
                "<robot name=\"m\"><link name=\"base\"/><link name=\"b\"><inertial><mass value=\"1\"/>\
                 <inertia ixx=\"0.01\" ixy=\"0\" ixz=\"0\" iyy=\"0.01\" iyz=\"0\" izz=\"0.01\"/>\
                 </inertial><collision><geometry><mesh filename=\"{mesh}\"/></geometry></collision>\
                 </link><joint name=\"j\" type=\"revolute\"><parent link=\"base\"/><child link=\"b\"/>\
                 <axis xyz=\"0 0 1\"/><limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/>\
                 </joint></robot>"
            )
        });
        let out = expect(
            &format!("mesh {mesh}"),
            &["inspect", "--urdf", &urdf, "--json"],
            0,
            &[],
        );
        let d = doc(&out);
        let why = d["collisions"][0]["not_read"]
            .as_str()
            .unwrap_or_default()
            .to_string();
        assert!(!why.is_empty() && why.contains(reason), "{mesh}: {why}");
    }
}

/// Issue #13 item 8: a long run streams its records to disk as it goes, so its memory does not
/// grow with its length. 100,000 ticks with `--out` under 256 MiB of address space: held in
/// memory, its plan and records need about 200 MB twice over (the run was refused before it
/// started, and a million ticks aborted mid-run); streamed, the process peaks near 90 MB (the
/// plan, 490 bytes a tick, one chunk and the plots' bounded history). Every tick is in the CSV
/// files and the summary; the plots and the replay are a decimated history, and say so.
#[test]
fn a_long_run_streams_its_records_within_a_memory_limit() {
    let long = generated("long_100k.toml", || {
        std::fs::read_to_string(root_path("assets/scenarios/two_ur5_lift_turn.toml"))
            .unwrap()
            .replace("../urdf/ur5.urdf", &asset("ur5.urdf"))
            .replacen("duration = 2.5 ", "duration = 100.0 ", 1)
    });
    let out_dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("hostile/long_100k_out");
    let _ = std::fs::remove_dir_all(&out_dir);
    let budget = Budget {
        // About 12 s here; the CPU bound only catches a runaway.
        cpu_seconds: 120,
        memory_kib: 256 * 1024,
    };
    let out = contract::run_limited(
        &["run", &long, "--json", "--out", out_dir.to_str().unwrap()],
        budget,
    );
    assert_eq!(out.code, Some(0), "{}", out.stderr);
    let summary: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(summary["ticks"], 100_000);
    assert_eq!(summary["status"], "completed");
    let written: Value =
        serde_json::from_str(&std::fs::read_to_string(out_dir.join("summary.json")).unwrap())
            .unwrap();
    assert_eq!(written["ticks"], 100_000);
    let lines = |f: &str| {
        use std::io::BufRead;
        std::io::BufReader::new(std::fs::File::open(out_dir.join(f)).unwrap())
            .lines()
            .count()
    };
    // A header, then one row per tick (per joint, per grasp).
    assert_eq!(lines("object.csv"), 1 + 100_000);
    assert_eq!(lines("grips.csv"), 1 + 2 * 100_000);
    assert_eq!(lines("joints.csv"), 1 + 12 * 100_000);
    let report = std::fs::read_to_string(out_dir.join("report.html")).unwrap();
    // 100,000 ticks in a history of at most 16,384 records: every 8th.
    assert!(
        report.contains("show every 8th of the run's 100000 ticks"),
        "the report does not say its plots are decimated"
    );
    // The replay is bounded too: 100 s at 20 ms is its 5,000-frame cap.
    assert!(report.len() < 8_000_000, "report of {} bytes", report.len());
    println!("100,000 ticks streamed in {:?}", out.wall);
    std::fs::remove_dir_all(&out_dir).unwrap();
}
