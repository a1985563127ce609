//! The files of a run (`loadshare::output::write_outputs`): CSV columns and row counts,
//! summary keys without nulls, well-formed SVG, a self-contained `report.html` whose replay
//! script draws in a real (headless) browser.
//!
//! The browser test needs Chromium at `/usr/bin/chromium` (Debian: `apt-get install -y
//! chromium`; another binary with `LOADSHARE_CHROMIUM=path`). It fails when none is found,
//! unless `LOADSHARE_SKIP_BROWSER=1`. `LOADSHARE_KEEP_OUTPUT=1` keeps the written files (their
//! directory is printed).

use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use loadshare::output::torque_plot_files;
use loadshare::output::{
    GRIP_COLUMNS, JOINT_COLUMNS, OBJECT_COLUMNS, OUTPUT_FILES, OutputError, SUMMARY_KEYS,
    summary_json, write_outputs,
};
use loadshare::records::RunStatus;
use loadshare::run::run;
use loadshare::scenario::{CellBuilder, CellSpec, ContactStiffness};
use loadshare::summary::{Summary, summarize};
use serde_json::Value;

#[path = "support/two_ur5.rs"]
mod cell;

/// The shared two-UR5 cell (tests/support/two_ur5.rs) run for `duration` s, with the URDF path
/// recorded and a contact stiffness so that both internal-force definitions are reported.
fn two_ur5(duration: f64) -> CellSpec {
    two_ur5_with(duration, cell::left_arm()).build().unwrap()
}

/// [`two_ur5`] with `left` as the left arm (its URDF path recorded here), not yet built.
fn two_ur5_with(duration: f64, left: loadshare::scenario::ArmBuilder) -> CellBuilder {
    cell::lift_and_turn(cell::box_cell(duration, 3.0), [0.0; 3])
        .arm(left.urdf(cell::asset("ur5.urdf")))
        .arm(cell::right_arm())
        .contact_stiffness(ContactStiffness {
            force: 1e5,
            moment: 1e3,
        })
}

/// A fresh directory under the system temp dir, removed on drop (unless
/// `LOADSHARE_KEEP_OUTPUT=1`).
struct TempDir(PathBuf);

impl TempDir {
    fn new(tag: &str) -> Self {
        let nanos = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0, |d| d.as_nanos());
        let dir = std::env::temp_dir().join(format!(
            "loadshare-report-{tag}-{}-{nanos}",
            std::process::id()
        ));
        std::fs::create_dir_all(&dir).unwrap();
        Self(dir)
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        if std::env::var("LOADSHARE_KEEP_OUTPUT").as_deref() == Ok("1") {
            eprintln!("kept {}", self.0.display());
        } else {
            let _ = std::fs::remove_dir_all(&self.0);
        }
    }
}

const DURATION: f64 = 0.5;

/// Runs the scenario and writes its outputs into `<tmp>/out` (a directory `write_outputs`
/// must create itself).
fn written(tag: &str) -> (TempDir, PathBuf, CellSpec, Summary) {
    let config = two_ur5(DURATION);
    let out = run(&config, |_, _| {}).unwrap();
    assert_eq!(out.status, RunStatus::Completed);
    let summary = summarize(&out.records, &out.status, config.settle());
    let tmp = TempDir::new(tag);
    let dir = tmp.0.join("out");
    write_outputs(&dir, &config, &out, &summary).unwrap();
    (tmp, dir, config, summary)
}

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// Header and rows of a CSV file without quoted fields (the robot and joint names here have
/// no commas).
fn csv(path: &Path) -> (String, Vec<Vec<String>>) {
    let text = read(path);
    let mut lines = text.lines();
    let header = lines.next().unwrap_or_default().to_string();
    let rows = lines
        .map(|l| l.split(',').map(str::to_string).collect())
        .collect();
    (header, rows)
}

fn number(s: &str, what: &str) -> f64 {
    s.parse()
        .unwrap_or_else(|e| panic!("{what}: `{s}` is not a number ({e})"))
}

fn assert_no_null(v: &Value, path: &str) {
    match v {
        Value::Null => panic!("summary.json: `{path}` is null"),
        Value::Array(a) => a
            .iter()
            .enumerate()
            .for_each(|(i, x)| assert_no_null(x, &format!("{path}[{i}]"))),
        Value::Object(m) => m
            .iter()
            .for_each(|(k, x)| assert_no_null(x, &format!("{path}.{k}"))),
        _ => {}
    }
}

#[test]
fn every_output_file_is_complete_and_well_formed() {
    let start = Instant::now();
    let (_tmp, dir, config, summary) = written("files");
    let ticks = summary.ticks;
    // 0.5 s at 1 ms.
    assert_eq!(ticks, 500);
    let names: Vec<String> = config.arms().iter().map(|r| r.name().to_string()).collect();
    let torque_files = torque_plot_files(&names);
    assert_eq!(torque_files, ["torques_left.svg", "torques_right.svg"]);
    for f in OUTPUT_FILES
        .iter()
        .map(|s| s.to_string())
        .chain(torque_files.iter().cloned())
    {
        let meta = std::fs::metadata(dir.join(&f)).unwrap_or_else(|e| panic!("{f}: {e}"));
        assert!(meta.len() > 0, "{f} is empty");
    }

    // object.csv: the documented columns, one row per tick, every field a finite number.
    let (header, rows) = csv(&dir.join("object.csv"));
    assert_eq!(header, OBJECT_COLUMNS.join(","));
    assert_eq!(rows.len(), ticks);
    for (k, r) in rows.iter().enumerate() {
        assert_eq!(r.len(), OBJECT_COLUMNS.len(), "object.csv row {k}");
        for (c, x) in r.iter().enumerate() {
            let v = number(x, &format!("object.csv row {k} `{}`", OBJECT_COLUMNS[c]));
            assert!(
                v.is_finite(),
                "object.csv row {k} `{}` = {v}",
                OBJECT_COLUMNS[c]
            );
        }
    }
    // t is the end of tick k: (k + 1) dt, written at full precision (exact to rounding).
    assert!((number(&rows[9][0], "t") - 0.010).abs() < 1e-12);
    // The object is carried: at the end it is near the plan (the closed-loop test bounds the
    // error at 1 mm), i.e. sim_pz ≈ plan_pz.
    let last = &rows[ticks - 1];
    let col = |name: &str| OBJECT_COLUMNS.iter().position(|c| *c == name).unwrap();
    assert!(
        (number(&last[col("sim_pz")], "sim_pz") - number(&last[col("plan_pz")], "plan_pz")).abs()
            < 1e-3
    );

    // joints.csv: long format, ticks × joints rows, names and bounds as configured.
    let (header, rows) = csv(&dir.join("joints.csv"));
    assert_eq!(header, JOINT_COLUMNS.join(","));
    let joints: usize = config.arms().iter().map(|r| r.dof()).sum();
    assert_eq!(rows.len(), ticks * joints);
    let first: Vec<(String, String)> = rows[..joints]
        .iter()
        .map(|r| (r[1].clone(), r[2].clone()))
        .collect();
    let expected: Vec<(String, String)> = config
        .arms()
        .iter()
        .flat_map(|r| {
            r.model()
                .joint_names()
                .map(|j| (r.name().to_string(), j.to_string()))
                .collect::<Vec<_>>()
        })
        .collect();
    assert_eq!(first, expected);
    for (k, r) in rows.iter().enumerate() {
        assert_eq!(r.len(), JOINT_COLUMNS.len(), "joints.csv row {k}");
        let robot = &config.arms()[(k % joints) / 6];
        let j = k % 6;
        assert_eq!(number(&r[11], "tau_min"), robot.tau_min()[j]);
        assert_eq!(number(&r[12], "tau_max"), robot.tau_max()[j]);
        let tau = number(&r[10], "tau");
        assert!(
            tau >= robot.tau_min()[j] && tau <= robot.tau_max()[j],
            "row {k}: τ {tau} outside its bounds"
        );
    }

    // grips.csv: ticks × grips rows (one grip per robot here, named after it).
    let (header, rows) = csv(&dir.join("grips.csv"));
    assert_eq!(header, GRIP_COLUMNS.join(","));
    assert_eq!(rows.len(), ticks * config.arms().len());
    for (k, r) in rows.iter().enumerate() {
        assert_eq!(r.len(), GRIP_COLUMNS.len(), "grips.csv row {k}");
        assert_eq!(r[1], config.arms()[k % 2].name());
        assert_eq!(r[2], config.arms()[k % 2].name(), "a robot's only grip");
    }
    // Two equal arms holding a box symmetrically share its weight: α ≈ 1/2 each (the turn
    // makes them differ by a few per cent at most).
    for r in &rows {
        let alpha = number(&r[3], "alpha");
        assert!((alpha - 0.5).abs() < 0.1, "α = {alpha}");
    }

    // summary.json: every documented key, no null anywhere, the stiffness definition present.
    let s: Value = serde_json::from_str(&read(&dir.join("summary.json"))).unwrap();
    for key in SUMMARY_KEYS {
        assert!(s.get(key).is_some(), "summary.json lacks `{key}`");
    }
    assert_no_null(&s, "summary");
    assert_eq!(s["status"], "completed");
    assert!(s.get("stop").is_none(), "a completed run has no `stop`");
    assert_eq!(s["ticks"], ticks);
    assert_eq!(s["scenario"], config.name());
    for side in ["max_internal_planned", "max_internal_measured"] {
        for def in ["euclidean", "stiffness_weighted"] {
            for part in ["force_n", "moment_nm"] {
                assert!(s[side][def][part].is_f64(), "{side}.{def}.{part}");
            }
        }
    }
    assert_eq!(
        s["max_position_error_m"].as_f64(),
        Some(summary.max_position_error)
    );

    // scenario.json: the resolved scenario.
    let sc: Value = serde_json::from_str(&read(&dir.join("scenario.json"))).unwrap();
    assert_eq!(sc["method"], "exact");
    assert_eq!(sc["on_infeasible"], "stop");
    assert_eq!(sc["feedback"], "joint");
    assert!(
        sc["robots"][0]["grips"][0]["pad"].is_null(),
        "a weld has no pad"
    );
    assert_eq!(sc["object"]["shape"], "box");
    assert_eq!(sc["object"]["inertia"].as_array().map(Vec::len), Some(3));
    assert_eq!(sc["robots"].as_array().map(Vec::len), Some(2));
    assert_eq!(
        sc["robots"][0]["joint_names"].as_array().map(Vec::len),
        Some(6)
    );
    assert!(
        sc["robots"][0]["urdf"]
            .as_str()
            .is_some_and(|p| Path::new(p).is_absolute())
    );
    assert!(sc["robots"][1]["urdf"].is_null());
    assert_eq!(sc["robots"][1]["base"]["translation"][0], 0.6);
    // UR5 efforts are finite: numbers, not null.
    assert_eq!(sc["robots"][0]["tau_max"][0], 150.0);
    assert_eq!(sc["waypoints"].as_array().map(Vec::len), Some(3));

    // Every SVG is well-formed XML with an <svg> root, lines and text.
    for f in OUTPUT_FILES
        .iter()
        .filter(|f| f.ends_with(".svg"))
        .map(|s| s.to_string())
        .chain(torque_files.iter().cloned())
    {
        let text = read(&dir.join(&f));
        let doc = roxmltree::Document::parse(&text).unwrap_or_else(|e| panic!("{f}: {e}"));
        assert_eq!(doc.root_element().tag_name().name(), "svg", "{f}");
        let count = |tag: &str| {
            doc.descendants()
                .filter(|n| n.tag_name().name() == tag)
                .count()
        };
        assert!(count("polyline") + count("path") > 0, "{f}: no line drawn");
        assert!(count("text") > 5, "{f}: no labels");
    }
    // One panel per joint: each torque plot has 6 titles naming the joints.
    let torques = read(&dir.join("torques_left.svg"));
    for j in config.arms()[0].model().joint_names() {
        assert!(torques.contains(j), "torques_left.svg does not name `{j}`");
    }

    // report.html: self-contained, every plot inline, the replay data complete.
    let html = read(&dir.join("report.html"));
    let lower = html.to_ascii_lowercase();
    for bad in [
        "src=\"http",
        "href=\"http",
        "src='http",
        "href='http",
        "<script src",
        "<link",
        "@import",
        "url(",
    ] {
        assert!(!lower.contains(bad), "report.html contains `{bad}`");
    }
    assert_eq!(lower.matches("<svg").count(), 4 + torque_files.len());
    let data_start = html
        .find("<script type=\"application/json\" id=\"replay-data\">")
        .expect("replay data");
    let data = &html[data_start..];
    let data = &data[data.find('>').unwrap() + 1..data.find("</script>").unwrap()];
    let d: Value = serde_json::from_str(data).unwrap();
    // The first record (t = 1 ms), then one every 20 ms: t = 20, 40, …, 500 ms.
    let frames = d["t"].as_array().unwrap().len();
    assert_eq!(frames, 26);
    assert_eq!(d["t"][0].as_f64(), Some(0.001));
    assert_eq!(d["t"][1].as_f64(), Some(0.02));
    let shapes = d["shapes"].as_array().unwrap().len();
    // UR5: 7 collision cylinders per arm.
    assert_eq!(shapes, 14);
    for key in ["poses", "objectPoses", "grips"] {
        assert_eq!(d[key].as_array().unwrap().len(), frames, "{key}");
    }
    assert_eq!(d["poses"][0].as_array().unwrap().len(), 7 * shapes);
    // The arms are placed where they hold the object: for each robot, some shape of its own
    // lies within 10 cm of its grip point on the object (wrist links are ~5–10 cm from
    // tool0; a missing base or joint placement puts them ≥ 0.3 m away).
    for f in [0, frames - 1] {
        for i in 0..2 {
            let grip: Vec<f64> = (0..3)
                .map(|c| d["grips"][f][6 * i + c].as_f64().unwrap())
                .collect();
            let nearest = (0..shapes)
                .filter(|&s| d["shapes"][s]["robot"] == i)
                .map(|s| {
                    (0..3)
                        .map(|c| d["poses"][f][7 * s + c].as_f64().unwrap() - grip[c])
                        .map(|x| x * x)
                        .sum::<f64>()
                        .sqrt()
                })
                .fold(f64::INFINITY, f64::min);
            assert!(
                nearest < 0.1,
                "frame {f}, robot {i}: nearest shape {nearest} m away"
            );
        }
    }
    eprintln!("files test: {:.2} s", start.elapsed().as_secs_f64());
}

#[test]
fn a_non_finite_figure_is_an_error_and_nothing_is_written() {
    let config = two_ur5(0.05);
    let out = run(&config, |_, _| {}).unwrap();
    let mut summary = summarize(&out.records, &out.status, config.settle());
    summary.feedback_share = f64::INFINITY;
    match summary_json(config.name(), &summary) {
        Err(OutputError::NonFinite { field, .. }) => assert_eq!(field, "feedback_share"),
        other => panic!("expected NonFinite, got {other:?}"),
    }
    let tmp = TempDir::new("nonfinite");
    let dir = tmp.0.join("out");
    assert!(write_outputs(&dir, &config, &out, &summary).is_err());
    assert!(
        !dir.exists(),
        "nothing is written when the summary is unusable"
    );
}

#[test]
fn a_run_stopped_at_the_first_tick_still_writes_every_file() {
    // The left shoulder lift holds ~20 N·m of its own arm's weight: ±1 N·m cannot, whatever
    // the distribution, so the solver stops the run at tick 0.
    let ur5 =
        loadshare::dynamics::Model::from_urdf_file(cell::asset("ur5.urdf"), &Default::default())
            .unwrap();
    let mut tau_max: Vec<f64> = ur5.joints.iter().map(|j| j.limits.effort).collect();
    tau_max[1] = 1.0;
    let tau_min: Vec<f64> = tau_max.iter().map(|t| -t).collect();
    let config = two_ur5_with(0.05, cell::left_arm().torque_bounds(tau_min, tau_max))
        .build()
        .unwrap();
    let out = run(&config, |_, _| {}).unwrap();
    assert!(
        matches!(out.status, RunStatus::Infeasible { tick: 0, .. }),
        "{:?}",
        out.status
    );
    let summary = summarize(&out.records, &out.status, config.settle());
    let tmp = TempDir::new("stopped");
    let dir = tmp.0.join("out");
    write_outputs(&dir, &config, &out, &summary).unwrap();
    let s: Value = serde_json::from_str(&read(&dir.join("summary.json"))).unwrap();
    assert_no_null(&s, "summary");
    assert_eq!(s["status"], "infeasible");
    assert_eq!(s["ticks"], 0);
    assert_eq!(s["stop"]["tick"], 0);
    assert!(
        s["stop"]["reason"]
            .as_str()
            .is_some_and(|r| r.contains("left")),
        "the reason names the robot: {}",
        s["stop"]
    );
    for (file, columns) in [
        ("object.csv", OBJECT_COLUMNS),
        ("joints.csv", JOINT_COLUMNS),
        ("grips.csv", GRIP_COLUMNS),
    ] {
        let (header, rows) = csv(&dir.join(file));
        assert_eq!(header, columns.join(","), "{file}");
        assert!(rows.is_empty(), "{file}");
    }
    for f in ["alpha.svg", "tracking.svg", "torques_left.svg"] {
        let text = read(&dir.join(f));
        roxmltree::Document::parse(&text).unwrap_or_else(|e| panic!("{f}: {e}"));
    }
    // The bound shows in scenario.json as given.
    let sc: Value = serde_json::from_str(&read(&dir.join("scenario.json"))).unwrap();
    assert_eq!(sc["robots"][0]["tau_max"][1], 1.0);
    let html = read(&dir.join("report.html"));
    assert!(html.contains("infeasible"));
}

/// `LOADSHARE_CHROMIUM`, else `/usr/bin/chromium`; `None` with the browser test skipped.
fn chromium() -> Option<PathBuf> {
    if std::env::var("LOADSHARE_SKIP_BROWSER").as_deref() == Ok("1") {
        eprintln!("LOADSHARE_SKIP_BROWSER=1: browser test skipped");
        return None;
    }
    let path = std::env::var_os("LOADSHARE_CHROMIUM")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from("/usr/bin/chromium"));
    assert!(
        path.is_file(),
        "Chromium not found at {}: the report's replay is checked in a headless browser. \
         Install it (Debian: `apt-get update && apt-get install -y chromium`), point \
         LOADSHARE_CHROMIUM at a Chromium binary, or set LOADSHARE_SKIP_BROWSER=1 to skip \
         this test.",
        path.display()
    );
    Some(path)
}

/// Runs headless Chromium on `url` with `extra` arguments, a fresh profile in `profile`, and
/// a time limit; returns its standard output.
fn headless(chromium: &Path, profile: &Path, extra: &[String], url: &str) -> String {
    let mut child = Command::new(chromium)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-quic",
            "--no-first-run",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--hide-scrollbars",
            "--virtual-time-budget=5000",
        ])
        .arg(format!("--user-data-dir={}", profile.display()))
        .args(extra)
        .arg(url)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap_or_else(|e| panic!("cannot start {}: {e}", chromium.display()));
    let mut stdout = child.stdout.take().unwrap();
    let mut stderr = child.stderr.take().unwrap();
    let out = std::thread::spawn(move || {
        let mut s = String::new();
        let _ = stdout.read_to_string(&mut s);
        s
    });
    let err = std::thread::spawn(move || {
        let mut s = String::new();
        let _ = stderr.read_to_string(&mut s);
        s
    });
    // Chromium starts in 1–3 s here; a minute means it hangs.
    let deadline = Instant::now() + Duration::from_secs(60);
    let status = loop {
        if let Some(status) = child.try_wait().unwrap() {
            break status;
        }
        if Instant::now() > deadline {
            let _ = child.kill();
            let _ = child.wait();
            panic!(
                "chromium did not finish within 60 s; stderr:\n{}",
                err.join().unwrap_or_default()
            );
        }
        std::thread::sleep(Duration::from_millis(50));
    };
    let stdout = out.join().unwrap_or_default();
    let stderr = err.join().unwrap_or_default();
    assert!(
        status.success(),
        "chromium failed ({status}); stderr:\n{stderr}"
    );
    stdout
}

/// A `data-NAME="VALUE"` attribute of the dumped DOM's `<body>`.
fn body_attribute<'a>(dom: &'a str, name: &str) -> Option<&'a str> {
    let body = &dom[dom.find("<body")?..];
    let body = &body[..body.find('>')?];
    let key = format!("{name}=\"");
    let at = body.find(&key)? + key.len();
    Some(&body[at..at + body[at..].find('"')?])
}

#[test]
fn report_replay_draws_in_a_headless_browser() {
    let Some(chromium) = chromium() else {
        return;
    };
    let start = Instant::now();
    let (tmp, dir, _config, _summary) = written("browser");
    let url = format!("file://{}", dir.join("report.html").display());

    let profile = tmp.0.join("profile-dom");
    let dom = headless(&chromium, &profile, &["--dump-dom".into()], &url);
    let state = body_attribute(&dom, "data-replay");
    assert_eq!(
        state,
        Some("drawn"),
        "the replay script did not draw (error: {:?})",
        body_attribute(&dom, "data-replay-error")
    );
    // Arms and object are on the canvas: at least 2 % of its pixels are coloured (they cover
    // ~10 % at the initial view; background, grid and text are grey).
    let coloured: f64 = number(
        body_attribute(&dom, "data-replay-coloured").unwrap(),
        "coloured",
    );
    let pixels: f64 = number(
        body_attribute(&dom, "data-replay-pixels").unwrap(),
        "pixels",
    );
    assert!(
        coloured > 0.02 * pixels,
        "only {coloured} of {pixels} canvas pixels are coloured"
    );

    let png = tmp.0.join("report.png");
    let profile = tmp.0.join("profile-shot");
    headless(
        &chromium,
        &profile,
        &[
            format!("--screenshot={}", png.display()),
            "--window-size=1280,900".into(),
        ],
        &url,
    );
    let decoder = png::Decoder::new(std::io::BufReader::new(
        std::fs::File::open(&png).unwrap_or_else(|e| panic!("{}: {e}", png.display())),
    ));
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert_eq!((info.width, info.height), (1280, 900));
    let channels = info.color_type.samples();
    assert!(channels >= 3, "{:?}", info.color_type);
    let mut colours = std::collections::HashSet::new();
    let mut coloured = 0usize;
    for px in buf[..info.buffer_size()].chunks(channels) {
        colours.insert((px[0], px[1], px[2]));
        let (mx, mn) = (px[0].max(px[1]).max(px[2]), px[0].min(px[1]).min(px[2]));
        if mx - mn > 40 {
            coloured += 1;
        }
    }
    // A blank or text-only page has a few dozen colours; shaded arms, anti-aliased lines and
    // the table give thousands.
    assert!(colours.len() > 500, "{} distinct colours", colours.len());
    // The replay is in the first screen: ≥ 1 % of the screenshot is coloured.
    let total = (info.width * info.height) as usize;
    assert!(
        coloured * 100 > total,
        "only {coloured} of {total} screenshot pixels are coloured"
    );
    eprintln!("browser test: {:.2} s", start.elapsed().as_secs_f64());
}

/// Issue #14: a meshed robot (`two_ur5_meshed`: collision meshes in STL, COLLADA and OBJ
/// through `package://`; `<visual>` meshes on the upper arm (COLLADA) and forearm (OBJ), visual
/// cylinders elsewhere) is drawn as it looks: each link from its visuals, in their URDF
/// colours, and the browser draws faces of both arms.
#[test]
fn a_meshed_robot_is_drawn_in_the_replay() {
    let path =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("assets/scenarios/two_ur5_meshed.toml");
    let config = loadshare::scenario::load_file(&path)
        .unwrap()
        .with_max_ticks(100);
    let out = run(&config, |_, _| {}).unwrap();
    let summary = summarize(&out.records, &out.status, config.settle());
    let tmp = TempDir::new("meshed");
    let dir = tmp.0.join("out");
    write_outputs(&dir, &config, &out, &summary).unwrap();
    let html = read(&dir.join("report.html"));
    // 7 links per arm, each drawn from its one visual: 2 meshes ("tri") and 5 cylinders, none
    // skipped (the collision meshes are what the world simulates, not what is drawn).
    assert_eq!(html.matches("\"kind\":\"tri\"").count(), 4);
    assert_eq!(html.matches("\"kind\":\"cyl\"").count(), 10);
    assert!(!html.contains("not drawn"), "a mesh was skipped");
    // URDF colours: the named `ur_grey` (0.7) on 4 links an arm, the named `ur_blue` (0.2 0.4
    // 0.8) on 2, the forearm's inline colour (0.15 0.35 0.75) on 1.
    assert_eq!(html.matches("\"color\":[179,179,179]").count(), 8);
    assert_eq!(html.matches("\"color\":[51,102,204]").count(), 4);
    assert_eq!(html.matches("\"color\":[38,89,191]").count(), 2);
    assert!(html.contains("links in their URDF colours where given"));
    let Some(chromium) = chromium() else {
        return;
    };
    let url = format!("file://{}", dir.join("report.html").display());
    let dom = headless(
        &chromium,
        &tmp.0.join("profile-mesh"),
        &["--dump-dom".into()],
        &url,
    );
    assert_eq!(body_attribute(&dom, "data-replay"), Some("drawn"));
    let coloured = number(
        body_attribute(&dom, "data-replay-coloured").unwrap(),
        "coloured",
    );
    let pixels = number(
        body_attribute(&dom, "data-replay-pixels").unwrap(),
        "pixels",
    );
    // As for the primitive arms (they cover ~10 % of the canvas): at least 2 %.
    assert!(
        coloured > 0.02 * pixels,
        "only {coloured} of {pixels} canvas pixels are coloured"
    );
    // Both arms are on screen: faces drawn (facing the camera) per robot. Measured 109 and
    // 113 at the initial view; one 18-sided cylinder shows about 10.
    let faces: Vec<f64> = body_attribute(&dom, "data-replay-robot-faces")
        .unwrap()
        .split(',')
        .map(|x| number(x, "faces"))
        .collect();
    assert_eq!(faces.len(), 2);
    assert!(
        faces.iter().all(|&f| f >= 50.0),
        "faces drawn per robot: {faces:?}"
    );
}

/// Issue #16: a run with friction pads writes the pads' columns in `grips.csv`, their figures
/// in `summary.json` (the extremes of those columns, bit for bit), `pads.svg`, and a replay
/// that draws each pad's centre of pressure in its margin colour in a real browser.
#[test]
fn a_pad_run_writes_its_pad_columns_figures_plot_and_replay() {
    use loadshare::output::PAD_COLUMNS;
    let path =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("assets/scenarios/two_arm_pad_carry.toml");
    // 0.4 s: into the lift's acceleration, where the squeeze and the margins change.
    let config = loadshare::scenario::load_file(&path)
        .unwrap()
        .with_max_ticks(400);
    let out = run(&config, |_, _| {}).unwrap();
    assert_eq!(out.status, RunStatus::Completed);
    let summary = summarize(&out.records, &out.status, config.settle());
    let tmp = TempDir::new("pads");
    let dir = tmp.0.join("out");
    write_outputs(&dir, &config, &out, &summary).unwrap();

    let (header, rows) = csv(&dir.join("grips.csv"));
    let want: Vec<&str> = GRIP_COLUMNS.iter().chain(PAD_COLUMNS).copied().collect();
    assert_eq!(header, want.join(","));
    assert_eq!(rows.len(), 2 * 400);
    let col = |name: &str| want.iter().position(|c| *c == name).unwrap();
    let value = |row: &[String], name: &str| number(&row[col(name)], name);
    let (mut max_slip, mut min_margin, mut min_planned) = (0.0f64, f64::INFINITY, f64::INFINITY);
    let (mut squeeze_planned, mut squeeze_measured) = (f64::NEG_INFINITY, f64::NEG_INFINITY);
    for row in &rows {
        let (np, nm) = (
            value(row, "plan_normal_force"),
            value(row, "sim_normal_force"),
        );
        // The plan's least normal force is 5 N; the shipped carry measures 0.043 % off the plan
        // over the whole run (`two_arms_carry_the_box_between_pads_by_friction`).
        assert!(np >= 5.0 && (nm - np).abs() <= 0.05 * np, "{row:?}");
        // The plan keeps each corner in the cone of μ/(1 + margin): with the true μ, a margin
        // of at least (μ − μ') Σ c_z = 0.2 μ f_n over the resultant.
        let mu = 0.8;
        assert!(value(row, "plan_friction_margin") >= 0.2 * mu * np * (1.0 - 1e-9));
        assert!(value(row, "plan_corner_margin") >= -1e-6, "{row:?}");
        // The centre of pressure inside the 8 × 8 cm pad: the plan's within its `cop_margin`
        // of 0.1 (0.036 m; it sits on that inset edge here) to rounding, the measured one
        // within the face to 0.1 mm (its points are on the object's face, up to the contact's
        // 0.15 mm penetration off the pad's plane).
        for (c, half, tol) in [
            ("plan_cop_x", 0.036, 1e-9),
            ("plan_cop_y", 0.036, 1e-9),
            ("sim_cop_x", 0.04, 1e-4),
            ("sim_cop_y", 0.04, 1e-4),
        ] {
            assert!(value(row, c).abs() <= half + tol, "{c}: {row:?}");
        }
        max_slip = max_slip.max(value(row, "slip"));
        min_margin = min_margin.min(value(row, "sim_friction_margin"));
        min_planned = min_planned.min(value(row, "plan_friction_margin"));
        squeeze_planned = squeeze_planned.max(value(row, "plan_squeeze"));
        squeeze_measured = squeeze_measured.max(value(row, "sim_squeeze"));
    }
    assert!(min_margin > 0.0, "a measured force left its cone");
    let s = summary_json(config.name(), &summary).unwrap();
    let pads = &s["pads"];
    for (key, x) in [
        ("max_slip_m", max_slip),
        ("min_friction_margin_n", min_margin),
        ("min_planned_friction_margin_n", min_planned),
        ("max_squeeze_planned_n", squeeze_planned),
        ("max_squeeze_measured_n", squeeze_measured),
    ] {
        assert_eq!(pads[key].as_f64(), Some(x), "summary.json pads.{key}");
    }
    assert_eq!(s["max_closure_m"].as_f64(), Some(max_slip));
    // Two opposite pads squeeze along the line between them, which the arms can push along
    // (Theorem 1): every tick's squeeze is reachable, in the file and in the summary.
    assert!(rows.iter().all(|r| value(r, "squeeze_reachable") == 1.0));
    assert_eq!(pads["squeeze_unreachable_ticks"], 0);
    // Two opposite pads carry the box's weight by friction: the squeeze is their normal force.
    assert!(squeeze_planned > 40.0 && (squeeze_measured - squeeze_planned).abs() < 1.0);
    let written: Value = serde_json::from_str(&read(&dir.join("summary.json"))).unwrap();
    assert_eq!(written["pads"], *pads);
    // scenario.json names the feedback mode and each pad, its defaults filled in.
    let sc: Value = serde_json::from_str(&read(&dir.join("scenario.json"))).unwrap();
    assert_eq!(sc["feedback"], "external");
    let pad = &sc["robots"][0]["grips"][0]["pad"];
    assert_eq!(pad["cop_margin"], 0.1);
    assert_eq!(pad["mu"], 0.8);
    assert_eq!(pad["size"][0], 0.08);

    let svg = read(&dir.join("pads.svg"));
    assert!(svg.starts_with("<svg") || svg.starts_with("<?xml"));
    assert!(svg.contains("friction margin") && svg.contains("slip"));
    let html = read(&dir.join("report.html"));
    assert!(html.contains("pads.svg") || html.contains("Friction pads"));
    assert_eq!(html.matches("\"pad\":").count(), 2, "two pad shapes");

    let Some(chromium) = chromium() else {
        return;
    };
    let url = format!("file://{}", dir.join("report.html").display());
    let dom = headless(
        &chromium,
        &tmp.0.join("profile-pads"),
        &["--dump-dom".into()],
        &url,
    );
    assert_eq!(body_attribute(&dom, "data-replay"), Some("drawn"));
    assert_eq!(body_attribute(&dom, "data-replay-pad-dots"), Some("2"));
    // And each pad's contact points: a flat face on a flat face, 4 manifold points a pad.
    assert_eq!(body_attribute(&dom, "data-replay-contact-dots"), Some("8"));
    // The first frame's margin shares, 1 − ‖f_t‖ / (μ f_n): about 0.58 at t = 0.001 s (20.9 N
    // of μ f_n = 35.7 N), well inside the planned floor of margin / (1 + margin) = 0.2.
    let shares: Vec<f64> = body_attribute(&dom, "data-replay-pad-shares")
        .unwrap()
        .split(',')
        .map(|x| number(x, "share"))
        .collect();
    assert_eq!(shares.len(), 2);
    assert!(
        shares.iter().all(|&x| (0.2..1.0).contains(&x)),
        "{shares:?}"
    );
}
