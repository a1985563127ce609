//! `loadshare run` end to end, through the binary: every shipped scenario with its documented
//! exit status and JSON summary, the files of `--out`, and one bad scenario per kind of mistake
//! (error naming file, key and line; exit status 2; nothing written).

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use serde_json::Value;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn loadshare(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_loadshare"))
        .args(args)
        .current_dir(root())
        .output()
        .expect("run loadshare")
}

fn scenario(name: &str) -> String {
    root()
        .join("assets/scenarios")
        .join(format!("{name}.toml"))
        .display()
        .to_string()
}

fn temp_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("loadshare-run-cli-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

/// The keys `--json` documents (README "loadshare run").
const KEYS: &[&str] = &[
    "scenario",
    "ticks",
    "dt",
    "max_position_error_m",
    "max_orientation_error_rad",
    "max_grip_wrench_error_rel",
    "max_internal_planned",
    "max_internal_measured",
    "feedback_share",
    "torque_bound_violations",
    "infeasible_ticks",
    "contacts",
    "realtime_factor",
    "solver_ns_median",
    "status",
];

fn json(out: &Output) -> Value {
    serde_json::from_slice(&out.stdout).unwrap_or_else(|e| {
        panic!(
            "stdout is not one JSON document ({e}): {}\nstderr: {}",
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        )
    })
}

fn no_nulls(v: &Value, path: &str) {
    match v {
        Value::Null => panic!("null at {path}"),
        Value::Array(a) => a
            .iter()
            .enumerate()
            .for_each(|(i, x)| no_nulls(x, &format!("{path}[{i}]"))),
        Value::Object(m) => m
            .iter()
            .for_each(|(k, x)| no_nulls(x, &format!("{path}.{k}"))),
        _ => {}
    }
}

#[test]
fn every_shipped_scenario_runs_with_its_exit_status() {
    let shipped = [
        ("two_ur5_lift_turn", 0, "completed"),
        ("two_ur5_meshed", 0, "completed"),
        ("two_panda_carry", 0, "completed"),
        ("three_arm_plate", 0, "completed"),
        ("saturating_wrist", 0, "completed"),
        ("too_heavy", 1, "infeasible"),
        ("torso_two_arm_carry", 0, "completed"),
        ("two_arm_pad_carry", 0, "completed"),
        ("pads_too_slippery", 1, "infeasible"),
        ("pads_shaken_without_margin", 1, "slip"),
    ];
    // Every scenario file shipped is in the list.
    for e in std::fs::read_dir(root().join("assets/scenarios")).unwrap() {
        let p = e.unwrap().path();
        if p.extension().is_some_and(|x| x == "toml") {
            let stem = p.file_stem().unwrap().to_string_lossy().into_owned();
            assert!(
                shipped.iter().any(|(n, _, _)| *n == stem),
                "{stem}.toml is shipped but not tested"
            );
        }
    }
    for (name, code, status) in shipped {
        let out = loadshare(&["run", &scenario(name), "--json"]);
        assert_eq!(
            out.status.code(),
            Some(code),
            "{name}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let v = json(&out);
        for k in KEYS {
            assert!(v.get(*k).is_some(), "{name}: key `{k}` missing in {v}");
        }
        no_nulls(&v, name);
        assert_eq!(v["status"], status, "{name}");
        assert_eq!(v["scenario"], name);
        assert!(v["max_internal_planned"]["euclidean"]["force_n"].is_number());
        if code == 0 {
            let ticks = v["ticks"].as_u64().unwrap();
            assert!(ticks >= 2000, "{name}: {ticks} ticks");
            assert_eq!(v["torque_bound_violations"], 0, "{name}");
        }
    }
}

#[test]
fn the_infeasible_scenario_names_robot_joint_bound_and_time() {
    let out = loadshare(&["run", &scenario("too_heavy")]);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    let line = err
        .lines()
        .find(|l| l.starts_with("error:"))
        .expect("an error line");
    for needle in [
        "tick 0",
        "t = 0.000 s",
        "robot `left`",
        "wrist_1_joint",
        "tau_min",
    ] {
        assert!(line.contains(needle), "`{needle}` missing from: {line}");
    }
    // The summary table is still printed.
    assert!(String::from_utf8_lossy(&out.stdout).contains("infeasible"));
}

#[test]
fn out_writes_every_file_and_the_method_flag_applies() {
    let dir = temp_dir("out");
    let out = loadshare(&[
        "run",
        &scenario("two_ur5_lift_turn"),
        "--out",
        dir.to_str().unwrap(),
        "--method",
        "clarabel-reduced",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    for f in [
        "summary.json",
        "scenario.json",
        "object.csv",
        "joints.csv",
        "grips.csv",
        "alpha.svg",
        "torques_left.svg",
        "torques_right.svg",
        "grip_wrenches.svg",
        "internal.svg",
        "tracking.svg",
        "report.html",
    ] {
        assert!(dir.join(f).is_file(), "{f} not written");
    }
    let scen: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("scenario.json")).unwrap()).unwrap();
    assert_eq!(scen["method"], "clarabel-reduced");
    let urdf = scen["robots"][0]["urdf"].as_str().unwrap();
    assert!(
        Path::new(urdf).is_absolute() && urdf.ends_with("ur5.urdf"),
        "{urdf}"
    );
    let summary: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    let rows = std::fs::read_to_string(dir.join("object.csv"))
        .unwrap()
        .lines()
        .count()
        - 1;
    assert_eq!(rows as u64, summary["ticks"].as_u64().unwrap());
    let _ = std::fs::remove_dir_all(&dir);
}

/// The default scenario with one line replaced (`from` must occur in it).
fn broken(tag: &str, from: &str, to: &str) -> PathBuf {
    let text =
        std::fs::read_to_string(root().join("assets/scenarios/two_ur5_lift_turn.toml")).unwrap();
    assert!(text.contains(from), "{from}");
    let dir = temp_dir(&format!("bad-{tag}"));
    std::fs::create_dir_all(&dir).unwrap();
    // URDF paths are relative to the scenario file: point them at the assets.
    let urdf = root().join("assets/urdf/ur5.urdf").display().to_string();
    let text = text
        .replace("../urdf/ur5.urdf", &urdf)
        .replacen(from, to, 1);
    let path = dir.join("bad.toml");
    std::fs::write(&path, text).unwrap();
    path
}

/// The line (1-based) of the last line containing `needle`.
fn line_of(path: &Path, needle: &str) -> usize {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .collect::<Vec<_>>()
        .iter()
        .rposition(|l| l.contains(needle))
        .map(|i| i + 1)
        .unwrap_or_else(|| panic!("{needle} not in {}", path.display()))
}

#[test]
fn a_bad_scenario_names_file_key_and_line_and_writes_nothing() {
    let long_name = format!("name = \"{}\"", "a".repeat(248));
    let cases: [(&str, &str, &str, &str, &str); 15] = [
        // (tag, from, to, key expected in the message, text on the expected line)
        (
            "unknown_key",
            "substeps = 1 ",
            "substep = 1 ",
            "substep",
            "substep = 1",
        ),
        (
            "wrong_type",
            "mass = 3.0 ",
            "mass = \"heavy\" ",
            "mass",
            "mass = \"heavy\"",
        ),
        (
            "missing_urdf",
            "urdf = \"",
            "urdf = \"/nonexistent/",
            "robot[0].urdf",
            "/nonexistent/",
        ),
        (
            "unknown_frame",
            "grip_frame = \"tool0\"",
            "grip_frame = \"tool9\"",
            "robot[0].grip_frame",
            "tool9",
        ),
        (
            "two_objects",
            "[object]",
            "[object]\nshape = \"box\"\n[object]",
            "object",
            "[object]",
        ),
        (
            "time_order",
            "t = 1.5",
            "t = 3.0",
            "waypoint[2].t",
            "t = 2.5",
        ),
        (
            "mass",
            "mass = 3.0 ",
            "mass = -1.0 ",
            "object.mass",
            "mass = -1.0",
        ),
        // Found by the mutation test (it used to panic): not a single tick.
        (
            "no_tick",
            "duration = 2.5 ",
            "duration = 2e-18 ",
            "simulation.duration",
            "2e-18",
        ),
        // Issue #13: out-of-range values are the scenario's to refuse, named and placed, with
        // the same exit status whatever the value (they used to diverge, exit 1, or fail
        // deeper with no key).
        (
            "tiny_dt",
            "dt = 0.001 ",
            "dt = 1e-200 ",
            "simulation.dt",
            "dt = 1e-200",
        ),
        (
            "denormal_mass",
            "mass = 3.0 ",
            "mass = 1e-320 ",
            "object.mass",
            "mass = 1e-320",
        ),
        (
            "denormal_density",
            "mass = 3.0 ",
            "density = 1e-320 ",
            "object.density",
            "density = 1e-320",
        ),
        (
            "lock_out_of_range",
            "grip_frame = \"tool0\"",
            "grip_frame = \"tool0\"\nlock = { wrist_3_joint = 100.0 }",
            "robot[0].lock",
            "lock = { wrist_3_joint",
        ),
        (
            "long_robot_name",
            "name = \"left\"",
            &long_name,
            "robot[0].name",
            "aaaaaaaa",
        ),
        (
            "waypoints_closer_than_a_tick",
            "t = 1.5",
            "t = 1e-300",
            "waypoint[1].t",
            "t = 1e-300",
        ),
        (
            "waypoint_far_in_time",
            "t = 2.5",
            "t = 1e308",
            "waypoint[2].t",
            "t = 1e308",
        ),
    ];
    for (tag, from, to, key, on_line) in cases {
        let path = broken(tag, from, to);
        let out_dir = path.parent().unwrap().join("out");
        let out = loadshare(&[
            "run",
            path.to_str().unwrap(),
            "--out",
            out_dir.to_str().unwrap(),
        ]);
        assert_eq!(
            out.status.code(),
            Some(2),
            "{tag}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let err = String::from_utf8_lossy(&out.stderr);
        let first = err.lines().next().unwrap_or_default();
        let line = line_of(&path, on_line);
        assert!(first.starts_with("error: "), "{tag}: {first}");
        assert!(
            first.contains(&format!("{}:{line}:", path.display())),
            "{tag}: line {line} not in: {first}"
        );
        assert!(first.contains(key), "{tag}: key `{key}` not in: {first}");
        assert!(!out_dir.exists(), "{tag}: something was written");
        let _ = std::fs::remove_dir_all(path.parent().unwrap());
    }
}

/// The README's table of the summary figures, as [`loadshare::summary::FIGURES`] renders it.
fn figures_markdown() -> String {
    // A `|` inside a cell (even inside backticks) ends it unless escaped.
    let cell = |s: &str| s.replace('|', "\\|");
    let mut md = String::from("| figure | unit | `summary.json` | meaning |\n|---|---|---|---|\n");
    for f in loadshare::summary::FIGURES {
        let keys: Vec<String> = f.json.iter().map(|k| format!("`{k}`")).collect();
        md.push_str(&format!(
            "| {} | {} | {} | {} |\n",
            cell(f.name),
            if f.unit.is_empty() { "—" } else { f.unit },
            keys.join(", "),
            cell(f.meaning)
        ));
    }
    md
}

/// Each figure's meaning is written once (`summary::FIGURES`): the README's table must be what
/// it renders. `LOADSHARE_BLESS=1` rewrites the README's section instead of failing.
#[test]
fn the_readme_figure_table_is_generated_from_figures() {
    const START: &str = "<!-- summary figures: generated from loadshare::summary::FIGURES -->\n";
    const END: &str = "<!-- end of summary figures -->\n";
    let path = root().join("README.md");
    let readme = std::fs::read_to_string(&path).unwrap();
    let a = readme.find(START).expect("the README's start marker") + START.len();
    let b = a + readme[a..].find(END).expect("the README's end marker");
    let want = figures_markdown();
    if readme[a..b] == want {
        return;
    }
    if std::env::var("LOADSHARE_BLESS").as_deref() == Ok("1") {
        std::fs::write(&path, format!("{}{want}{}", &readme[..a], &readme[b..])).unwrap();
        return;
    }
    panic!(
        "README.md's table of the summary figures is stale (rewrite it with LOADSHARE_BLESS=1 \
         cargo test --release --test run_cli); it should read:\n{want}"
    );
}

/// Every summary.json key is a figure's (`scenario` names the run), no key is two figures', and
/// every figure's keys are summary.json's.
#[test]
fn every_summary_key_belongs_to_one_figure() {
    let keys: Vec<&str> = loadshare::summary::FIGURES
        .iter()
        .flat_map(|f| f.json.iter().copied())
        .collect();
    let top = |k: &str| k.split('.').next().unwrap_or(k).to_string();
    for (i, k) in keys.iter().enumerate() {
        assert!(!keys[..i].contains(k), "`{k}` is in two figures");
        assert!(
            loadshare::output::OPTIONAL_SUMMARY_KEYS.contains(&top(k).as_str())
                || loadshare::output::SUMMARY_KEYS.contains(&top(k).as_str()),
            "`{k}` is not a summary.json key"
        );
    }
    for k in loadshare::output::SUMMARY_KEYS {
        assert!(
            *k == "scenario" || keys.iter().any(|x| top(x) == *k),
            "summary.json key `{k}` is no figure's"
        );
    }
}

/// `loadshare run --help` says what every figure means; the text table uses their names.
#[test]
fn run_help_and_table_use_the_figures() {
    let out = loadshare(&["run", "--help"]);
    assert!(out.status.success());
    let help = String::from_utf8_lossy(&out.stdout)
        .split_whitespace()
        .collect::<Vec<_>>()
        .join(" ");
    for f in loadshare::summary::FIGURES {
        assert!(
            help.contains(f.meaning),
            "`{}` not in --help:\n{help}",
            f.meaning
        );
    }
    let out = loadshare(&["run", "--max-ticks", "100"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let table = String::from_utf8_lossy(&out.stdout);
    use loadshare::summary::*;
    for f in [
        STATUS,
        POSITION_ERROR,
        ORIENTATION_ERROR,
        GRIP_WRENCH_ERROR,
        INTERNAL_EUCLIDEAN,
        FEEDBACK_SHARE,
        TORQUE_CLAMPS,
        INFEASIBLE_TICKS,
        CONTACTS,
        REALTIME_FACTOR,
        SOLVER_TIME,
    ] {
        assert!(
            table
                .lines()
                .any(|l| l.starts_with(&format!("{}  ", f.name))),
            "no `{}` row in:\n{table}",
            f.name
        );
    }
}

/// Issue #13: `--out` is checked before the first tick (exit 2, nothing run, nothing written),
/// a result is written whole into a staging directory and moved into place, a previous result
/// is replaced whole (no stale plot), and a user's directory is never replaced.
#[test]
fn out_is_checked_before_the_run_and_replaced_whole() {
    let dir = temp_dir("outdir");
    std::fs::create_dir_all(&dir).unwrap();
    let default = scenario("two_ur5_lift_turn");
    let run_into = |out: &Path| {
        loadshare(&[
            "run",
            &default,
            "--json",
            "--max-ticks",
            "20",
            "--out",
            out.to_str().unwrap(),
        ])
    };
    // An existing file, /dev/full, and a parent where nothing can be created.
    let file = dir.join("a_file");
    std::fs::write(&file, "mine").unwrap();
    for (what, out, needle) in [
        ("a file", file.as_path(), "not a directory"),
        ("/dev/full", Path::new("/dev/full"), "not a directory"),
        (
            "under /proc",
            Path::new("/proc/loadshare-out"),
            "cannot write",
        ),
    ] {
        let o = run_into(out);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{what}: {err}");
        assert!(err.contains(needle), "{what}: {err}");
        assert!(o.stdout.is_empty(), "{what}: the run went ahead");
    }
    assert_eq!(std::fs::read_to_string(&file).unwrap(), "mine");
    // A previous result is replaced whole; a stale plot of it goes.
    let out = dir.join("result");
    assert_eq!(run_into(&out).status.code(), Some(0));
    std::fs::write(out.join("torques_gone.svg"), "<svg/>").unwrap();
    assert_eq!(run_into(&out).status.code(), Some(0));
    assert!(out.join("report.html").exists());
    assert!(
        !out.join("torques_gone.svg").exists(),
        "a stale plot survived"
    );
    // Nothing is left beside it (no staging directory).
    let names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(names.len(), 2, "{names:?}");
    // A directory holding a file a run does not write is refused, and left as it was.
    std::fs::write(out.join("notes.txt"), "mine").unwrap();
    let o = run_into(&out);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("notes.txt"));
    assert!(out.join("notes.txt").exists() && out.join("summary.json").exists());
    let _ = std::fs::remove_dir_all(&dir);
}

/// Issue #13: two runs writing into one `--out` at the same time leave one run's result,
/// whole: the summary, the resolved scenario and the CSVs all name the same scenario and robots.
#[test]
fn concurrent_runs_into_one_out_leave_one_whole_result() {
    let dir = temp_dir("concurrent");
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("shared");
    let bin = env!("CARGO_BIN_EXE_loadshare");
    for round in 0..3 {
        let spawn = |name: &str| {
            Command::new(bin)
                .args([
                    "run",
                    &scenario(name),
                    "--json",
                    "--max-ticks",
                    "150",
                    "--out",
                ])
                .arg(&out)
                .current_dir(root())
                .stdout(std::process::Stdio::null())
                .spawn()
                .unwrap()
        };
        let (mut a, mut b) = (spawn("two_ur5_lift_turn"), spawn("two_panda_carry"));
        let (sa, sb) = (a.wait().unwrap(), b.wait().unwrap());
        // Both may succeed (the later commit wins) or one may lose the race to commit (exit 1,
        // naming the destination); never a mixed directory.
        assert!(
            sa.success() || sb.success(),
            "round {round}: neither committed"
        );
        let summary: Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap())
                .unwrap();
        let resolved: Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("scenario.json")).unwrap())
                .unwrap();
        assert_eq!(summary["scenario"], resolved["name"], "round {round}");
        let robots: Vec<String> = resolved["robots"]
            .as_array()
            .unwrap()
            .iter()
            .map(|r| r["name"].as_str().unwrap().to_string())
            .collect();
        let grips = std::fs::read_to_string(out.join("grips.csv")).unwrap();
        let columns = grips.lines().next().unwrap().split(',').count();
        for line in grips.lines().skip(1) {
            let fields: Vec<&str> = line.split(',').collect();
            assert_eq!(fields.len(), columns, "round {round}: malformed row {line}");
            assert!(
                robots.iter().any(|r| r == fields[1]),
                "round {round}: {line}"
            );
        }
        let ticks = summary["ticks"].as_u64().unwrap() as usize;
        assert_eq!(
            grips.lines().count(),
            1 + ticks * robots.len(),
            "round {round}"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// Issue #13: a scenario that is not a regular file (a FIFO would block the reader forever, a
/// device is endless) is refused before it is opened.
#[test]
fn a_scenario_that_is_not_a_file_is_refused() {
    let dir = temp_dir("fifo");
    std::fs::create_dir_all(&dir).unwrap();
    let fifo = dir.join("scenario.toml");
    let made = Command::new("mkfifo").arg(&fifo).status().unwrap();
    assert!(made.success());
    for path in [fifo.to_str().unwrap(), "/dev/urandom", "/tmp"] {
        let o = loadshare(&["run", path]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{path}: {err}");
        assert!(err.contains("not a regular file"), "{path}: {err}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// Issue #13: SIGTERM (and SIGINT) stop a long run at the tick; what was simulated is
/// summarised and written (status `interrupted`), and the exit status is 128 + the signal.
#[test]
fn a_signal_stops_the_run_and_keeps_what_was_simulated() {
    let dir = temp_dir("signal");
    std::fs::create_dir_all(&dir).unwrap();
    // The default scenario held for 60 s: 60,000 ticks, several seconds of wall time.
    let text = std::fs::read_to_string(root().join("assets/scenarios/two_ur5_lift_turn.toml"))
        .unwrap()
        .replace(
            "../urdf/ur5.urdf",
            &root().join("assets/urdf/ur5.urdf").display().to_string(),
        );
    assert!(text.contains("duration = 2.5 "));
    let path = dir.join("long.toml");
    std::fs::write(
        &path,
        text.replacen("duration = 2.5 ", "duration = 60.0 ", 1),
    )
    .unwrap();
    let out = dir.join("out");
    for (signal, code) in [("TERM", 143), ("INT", 130)] {
        let child = Command::new(env!("CARGO_BIN_EXE_loadshare"))
            .args(["run", path.to_str().unwrap(), "--json", "--out"])
            .arg(&out)
            .stdout(std::process::Stdio::piped())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap();
        // Past planning (about 0.3 s here) even on a loaded machine.
        std::thread::sleep(std::time::Duration::from_millis(2500));
        let killed = Command::new("kill")
            .args([&format!("-{signal}"), &child.id().to_string()])
            .status()
            .unwrap();
        assert!(killed.success());
        let o = child.wait_with_output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(code), "SIG{signal}: {err}");
        assert!(
            err.contains(&format!("interrupted by SIG{signal}")),
            "{err}"
        );
        let printed: Value = serde_json::from_slice(&o.stdout).unwrap();
        assert_eq!(printed["status"], "interrupted");
        let ticks = printed["ticks"].as_u64().unwrap();
        assert!(ticks > 0 && ticks < 60_000, "{ticks} ticks");
        assert_eq!(printed["stop"]["tick"].as_u64(), Some(ticks));
        let written: Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap())
                .unwrap();
        assert_eq!(written, printed);
        assert!(out.join("report.html").exists());
    }
    let _ = std::fs::remove_dir_all(&dir);
}
