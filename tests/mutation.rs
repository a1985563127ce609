//! Seeded mutation test of every input file kind through the binary: no panic, no exit 0 with
//! a non-finite number, exit statuses per the contract, bounded CPU time and memory
//! ([`contract::check`]; README, "Limits and hostile input").
//!
//! Each case takes a seed file of one [`KINDS`] entry, applies one to three mutations (bytes
//! flipped, spans deleted, duplicated or truncated, numbers replaced by extreme ones, hostile
//! tokens inserted, deep nesting, JSON arrays and objects reshaped) and runs one of the kind's
//! commands on the result. Case `k` is a function of (seed, k) only, so a failure reproduces with
//! the same seed; the failing input is kept in `target/tmp/mutation/`.
//!
//! `LOADSHARE_MUTATION_CASES` (default 5000, about 10 s on two cores) and
//! `LOADSHARE_MUTATION_SEED` (default 1) run it longer or differently:
//! `LOADSHARE_MUTATION_CASES=20000 LOADSHARE_MUTATION_SEED=7 cargo test --release --test mutation`.

#[path = "support/contract.rs"]
mod contract;

use std::path::{Path, PathBuf};

use contract::Budget;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use serde_json::Value;

/// CPU seconds and address space per run (see `tests/hostile.rs`; more CPU here because the
/// mutated inputs are solved or timed when they are still valid).
const BUDGET: Budget = Budget {
    cpu_seconds: 5,
    memory_kib: 1024 * 1024,
};

/// One kind of input file: its seeds (path under the repository root) and the commands that
/// read it (`{}` is the mutated file).
struct FileKind {
    name: &'static str,
    extension: &'static str,
    seeds: &'static [&'static str],
    commands: &'static [&'static [&'static str]],
}

/// Every input file kind. Scenario seeds `{scenario:NAME}` are `assets/scenarios/NAME.toml` with
/// their relative URDF paths made absolute (the mutated copy lives elsewhere); `run` is bounded
/// to 40 ticks per case by `--max-ticks`.
const KINDS: &[FileKind] = &[
    FileKind {
        name: "scenario",
        extension: "toml",
        seeds: &[
            "{scenario:two_ur5_lift_turn}",
            "{scenario:two_panda_carry}",
            "{scenario:three_arm_plate}",
            "{scenario:saturating_wrist}",
            "{scenario:too_heavy}",
            "{scenario:two_ur5_meshed}",
        ],
        commands: &[&["run", "{}", "--json", "--max-ticks", "40"]],
    },
    FileKind {
        name: "urdf",
        extension: "urdf",
        seeds: &[
            "assets/urdf/planar_3r.urdf",
            "assets/urdf/ur5.urdf",
            "assets/urdf/panda.urdf",
            "tests/data/hostile/limit_range_overflow.urdf",
        ],
        commands: &[
            &["inspect", "--urdf", "{}", "--json"],
            &[
                "dynamics", "--urdf", "{}", "--frame", "{frame}", "--states", "{states}",
            ],
            &[
                "bench", "--urdf", "{}", "--frame", "{frame}", "--n", "3", "--reps", "1", "--json",
            ],
        ],
    },
    // Meshes (issue #14): each read by `inspect` through a URDF naming the mutated file.
    FileKind {
        name: "mesh_stl",
        extension: "stl",
        seeds: &["assets/packages/loadshare_ur5_description/meshes/prism16.stl"],
        commands: &[&["inspect", "--urdf", "{mesh_urdf}", "--json"]],
    },
    FileKind {
        name: "mesh_dae",
        extension: "dae",
        seeds: &["assets/packages/loadshare_ur5_description/meshes/prism16.dae"],
        commands: &[&["inspect", "--urdf", "{mesh_urdf}", "--json"]],
    },
    FileKind {
        name: "mesh_obj",
        extension: "obj",
        seeds: &["assets/packages/loadshare_ur5_description/meshes/prism16.obj"],
        commands: &[&["inspect", "--urdf", "{mesh_urdf}", "--json"]],
    },
    FileKind {
        name: "states",
        extension: "json",
        seeds: &["tests/data/hostile/planar_3r_zero.json", "{states3}"],
        commands: &[&[
            "dynamics",
            "--urdf",
            "assets/urdf/planar_3r.urdf",
            "--frame",
            "tool",
            "--states",
            "{}",
        ]],
    },
    FileKind {
        name: "problem",
        extension: "json",
        seeds: &[
            "assets/scenarios/two_ur5_box.json",
            "assets/scenarios/two_ur5_box_heavy.json",
            "assets/scenarios/two_ur5_panda_box.json",
            "tests/data/hostile/all_zero.json",
        ],
        commands: &[
            &["solve", "{}", "--method", "exact"],
            &["solve", "{}", "--method", "clarabel-reduced"],
            &["solve", "{}", "--method", "clarabel-full"],
            &["solve", "{}", "--method", "pseudo-inverse"],
        ],
    },
];

/// Numbers a hostile user would try, as text.
const NUMBERS: &[&str] = &[
    "999999",
    "-1e6",
    "1e9",
    "-1e12",
    "1e-12",
    "2e-18",
    "1e-300",
    "1e308",
    "-1e308",
    "1.7976931348623157e308",
    "1.8e308",
    "1e400",
    "1e200",
    "1e155",
    "1e154",
    "1e16",
    "1e30",
    "1e12",
    "1000001",
    "1e6",
    "1e-162",
    "1e-320",
    "5e-324",
    "-5e-324",
    "0",
    "-0",
    "-0.0",
    "1",
    "-1",
    "3.3",
    "123456789012345678901234567890",
    "NaN",
    "inf",
    "-inf",
    "0x10",
    "1e",
    "",
];

/// Tokens a hostile user would insert anywhere.
const TOKENS: &[&str] = &[
    "<",
    ">",
    "\"",
    "'",
    "&amp;",
    "&#0;",
    "&#xD800;",
    "&lol;",
    "<!--",
    "-->",
    "<![CDATA[",
    "]]>",
    "<?xml version=\"1.0\"?>",
    "<!DOCTYPE r [<!ENTITY a \"aaaaaaaaaa\">]>",
    "\u{feff}",
    "\u{0}",
    "\n",
    "{",
    "}",
    "[",
    "]",
    ",",
    ":",
    "null",
    "true",
    "\"states\"",
    "<link name=\"x\"/>",
    "<joint name=\"x\" type=\"fixed\"><parent link=\"x\"/><child link=\"x\"/></joint>",
    "<joint name=\"y\" type=\"floating\"><parent link=\"base_link\"/><child link=\"y\"/></joint>",
    "<inertial><mass value=\"1e308\"/></inertial>",
    "<limit lower=\"-1e308\" upper=\"1e308\" effort=\"1e308\" velocity=\"1e308\"/>",
];

/// Byte offsets and lengths of the numbers in `text` (a digit run with an optional sign,
/// fraction and exponent).
fn numbers(text: &[u8]) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    let mut i = 0;
    while i < text.len() {
        let start = i;
        if text[i] == b'-' && text.get(i + 1).is_some_and(u8::is_ascii_digit) {
            i += 1;
        }
        if text[i].is_ascii_digit() {
            while i < text.len() && (text[i].is_ascii_alphanumeric() || b".+-".contains(&text[i])) {
                i += 1;
            }
            out.push((start, i - start));
        } else {
            i = start + 1;
        }
    }
    out
}

fn splice(text: &mut Vec<u8>, at: usize, len: usize, with: &[u8]) {
    text.splice(at..at + len, with.iter().copied());
}

/// Reshapes the JSON value `v` at one random place: an array shortened, cleared, padded with
/// copies or nested; an object key removed or added; a number replaced by an extreme one.
fn reshape(v: &mut Value, rng: &mut StdRng) {
    let mut node = v;
    // Walk down a random path, stopping at random.
    for _ in 0..8 {
        let len = match &*node {
            Value::Array(a) => a.len(),
            Value::Object(m) => m.len(),
            _ => 0,
        };
        if len == 0 || !rng.random_bool(0.7) {
            break;
        }
        let k = rng.random_range(0..len);
        node = match node {
            Value::Array(a) => &mut a[k],
            Value::Object(m) => m.values_mut().nth(k).expect("k < len"),
            _ => unreachable!("len > 0 only for arrays and objects"),
        };
    }
    let action = rng.random_range(0..5);
    let replacement = match (&mut *node, action) {
        (Value::Array(a), 0) => {
            a.pop();
            None
        }
        (Value::Array(a), 1) if !a.is_empty() => {
            let x = a[rng.random_range(0..a.len())].clone();
            let n = rng.random_range(1..50);
            a.extend(std::iter::repeat_n(x, n));
            None
        }
        (Value::Array(a), 2) => {
            a.clear();
            None
        }
        (Value::Array(_), 3) => Some(Value::Array(vec![node.clone(), node.clone()])),
        (Value::Array(a), _) => {
            a.push(Value::Null);
            None
        }
        (Value::Object(m), 0 | 1) if !m.is_empty() => {
            let key = m.keys().nth(rng.random_range(0..m.len())).cloned();
            if let Some(key) = key {
                m.remove(&key);
            }
            None
        }
        (Value::Object(m), 2) => {
            m.insert("unknown".into(), Value::from(1));
            None
        }
        (Value::Object(_), _) => Some(Value::Null),
        (Value::Number(_), _) => {
            let extreme = [0.0, -0.0, 1e308, -1e308, 1e-320, 1e154, 1e6, 1e12, 1e-18];
            Some(Value::from(extreme[rng.random_range(0..extreme.len())]))
        }
        _ => Some(Value::from("x")),
    };
    if let Some(r) = replacement {
        *node = r;
    }
}

/// Applies one or two random mutations to `text`. Most keep the syntax (a number replaced, a
/// JSON value reshaped, an XML element repeated), so that the input reaches the computations;
/// the rest break it (bytes, tokens, spans, truncation, nesting).
fn mutate(text: &[u8], json: bool, rng: &mut StdRng) -> Vec<u8> {
    let mut t = text.to_vec();
    for _ in 0..rng.random_range(1..=2) {
        if t.is_empty() {
            t.push(b'<');
        }
        let at = rng.random_range(0..t.len());
        match rng.random_range(0..14) {
            0..=4 => {
                let nums = numbers(&t);
                if !nums.is_empty() {
                    let (at, len) = nums[rng.random_range(0..nums.len())];
                    let with = NUMBERS[rng.random_range(0..NUMBERS.len())];
                    splice(&mut t, at, len, with.as_bytes());
                }
            }
            5 => {
                let with = TOKENS[rng.random_range(0..TOKENS.len())];
                splice(&mut t, at, 0, with.as_bytes());
            }
            6 => t[at] = rng.random(),
            7 => {
                let len = rng.random_range(0..=(t.len() - at).min(200));
                splice(&mut t, at, len, b"");
            }
            8 => {
                let len = rng.random_range(0..=(t.len() - at).min(400));
                let span = t[at..at + len].to_vec();
                let to = rng.random_range(0..=t.len());
                splice(&mut t, to, 0, &span);
            }
            9 => t.truncate(at),
            10 => {
                // Deep nesting, around the depth limit or far past it.
                let levels = [3, 31, 32, 33, 1000, 20_000][rng.random_range(0..6)];
                let (open, close) = if json { ("[", "]") } else { ("<a>", "</a>") };
                let inner = format!("{}{}", open.repeat(levels), close.repeat(levels));
                splice(&mut t, at, 0, inner.as_bytes());
            }
            _ if json => {
                if let Ok(mut v) = serde_json::from_slice::<Value>(&t) {
                    reshape(&mut v, rng);
                    t = v.to_string().into_bytes();
                }
            }
            _ => {
                // An element repeated: a run of copies of the text around `at`.
                let from = t[..at].iter().rposition(|&c| c == b'<').unwrap_or(0);
                let to = t[at..]
                    .iter()
                    .position(|&c| c == b'>')
                    .map_or(t.len(), |k| at + k + 1);
                let span = t[from..to].to_vec();
                let n = rng.random_range(1..100);
                splice(&mut t, to, 0, &span.repeat(n));
            }
        }
    }
    t
}

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// The 3-DoF states seed: a few states away from zero.
fn states3() -> String {
    r#"{"states":[{"q":[0.1,-0.2,0.3],"qd":[1,2,-3],"qdd":[-0.5,0.25,4]},
       {"q":[3,1e-3,-2],"qd":[0,0,1e3],"qdd":[10,-10,0]}]}"#
        .to_string()
}

/// The frame and a zero-states file for a URDF seed (its last link; one state of its DoF).
fn urdf_context(seed: &str, dir: &Path) -> (String, String) {
    let model =
        loadshare::dynamics::Model::from_urdf_file(root().join(seed), &Default::default()).unwrap();
    let frame = model.links.last().unwrap().name.clone();
    let z = vec![0.0; model.nv()];
    let states = serde_json::json!({"states": [{"q": z, "qd": z, "qdd": z}]});
    let path = dir.join(format!("zero-{}.json", seed.replace('/', "_")));
    std::fs::write(&path, states.to_string()).unwrap();
    (frame, path.to_string_lossy().into_owned())
}

fn env_or(name: &str, default: u64) -> u64 {
    std::env::var(name)
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

#[test]
fn mutated_inputs_keep_the_contract() {
    let cases = env_or("LOADSHARE_MUTATION_CASES", 5000);
    let seed = env_or("LOADSHARE_MUTATION_SEED", 1);
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("mutation");
    std::fs::create_dir_all(&dir).unwrap();
    // The frame and a zero-states file of each URDF seed.
    let contexts: Vec<(&str, (String, String))> = KINDS
        .iter()
        .filter(|k| k.name == "urdf")
        .flat_map(|k| k.seeds.iter())
        .map(|&seed| (seed, urdf_context(seed, &dir)))
        .collect();
    let workers = std::thread::available_parallelism().map_or(2, |n| n.get().min(4)) as u64;
    let t0 = std::time::Instant::now();
    let results: Vec<(usize, Result<i32, String>)> = std::thread::scope(|s| {
        let handles: Vec<_> = (0..workers)
            .map(|w| {
                let (dir, contexts) = (&dir, &contexts);
                s.spawn(move || {
                    (w..cases)
                        .step_by(workers as usize)
                        .map(|k| one_case(seed, k, dir, contexts))
                        .collect::<Vec<_>>()
                })
            })
            .collect();
        handles
            .into_iter()
            .flat_map(|h| h.join().expect("a worker panicked"))
            .collect()
    });
    // Exit statuses per kind: the mutations must leave enough inputs valid to reach the
    // computations (status 0 and 1), not only the parsers.
    let mut table = vec![[0usize; 3]; KINDS.len()];
    let mut failures = Vec::new();
    for (kind, r) in results {
        match r {
            Ok(code) => table[kind][code as usize] += 1,
            Err(why) => failures.push(why),
        }
    }
    println!(
        "{cases} cases (seed {seed}, {workers} workers) in {:?}",
        t0.elapsed()
    );
    for (kind, counts) in KINDS.iter().zip(&table) {
        println!(
            "  {:<8} exit 0: {:>5}   exit 1: {:>5}   exit 2: {:>5}",
            kind.name, counts[0], counts[1], counts[2]
        );
    }
    assert!(
        failures.is_empty(),
        "{} of {cases} cases broke the contract (seed {seed}):\n{}",
        failures.len(),
        failures
            .iter()
            .take(10)
            .cloned()
            .collect::<Vec<_>>()
            .join("\n")
    );
}

/// Case `k` of seed `seed`: one mutated file through one command. Returns the index of the
/// file kind, and the exit status or why the contract was broken.
fn one_case(
    seed: u64,
    k: u64,
    dir: &Path,
    contexts: &[(&str, (String, String))],
) -> (usize, Result<i32, String>) {
    let mut rng = StdRng::seed_from_u64(seed.wrapping_mul(0x9e37_79b9_7f4a_7c15) ^ k);
    let kind_index = rng.random_range(0..KINDS.len());
    let kind = &KINDS[kind_index];
    let seed_path = kind.seeds[rng.random_range(0..kind.seeds.len())];
    let original = if seed_path == "{states3}" {
        states3().into_bytes()
    } else if let Some(name) = seed_path
        .strip_prefix("{scenario:")
        .and_then(|s| s.strip_suffix('}'))
    {
        let text =
            std::fs::read_to_string(root().join(format!("assets/scenarios/{name}.toml"))).unwrap();
        let urdf = root().join("assets/urdf").display().to_string();
        text.replace("\"../urdf/", &format!("\"{urdf}/"))
            .into_bytes()
    } else {
        std::fs::read(root().join(seed_path)).unwrap()
    };
    let mutated = mutate(&original, kind.extension == "json", &mut rng);
    let file = dir.join(format!("case-{seed}-{k}.{}", kind.extension));
    std::fs::write(&file, &mutated).unwrap();
    let file_s = file.to_string_lossy().into_owned();
    let command = kind.commands[rng.random_range(0..kind.commands.len())];
    let context = contexts
        .iter()
        .find(|(s, _)| *s == seed_path)
        .map(|(_, c)| c);
    let args: Vec<String> = command
        .iter()
        .map(|a| match (*a, &context) {
            ("{}", _) => file_s.clone(),
            ("{mesh_urdf}", _) => {
                let urdf = dir.join(format!("case-{seed}-{k}.mesh.urdf"));
                let text = format!(
                    "<robot name=\"m\"><link name=\"base\"/><link name=\"b\"><inertial>\
                     <mass value=\"1\"/><inertia ixx=\"0.01\" ixy=\"0\" ixz=\"0\" \
                     iyy=\"0.01\" iyz=\"0\" izz=\"0.01\"/></inertial><collision><geometry>\
                     <mesh filename=\"{file_s}\" scale=\"0.1 0.1 0.2\"/></geometry></collision>\
                     </link><joint name=\"j\" type=\"revolute\"><parent link=\"base\"/>\
                     <child link=\"b\"/><axis xyz=\"0 0 1\"/><limit lower=\"-1\" upper=\"1\" \
                     effort=\"1\" velocity=\"1\"/></joint></robot>"
                );
                std::fs::write(&urdf, text).unwrap();
                urdf.to_string_lossy().into_owned()
            }
            ("{frame}", Some((frame, _))) => frame.clone(),
            ("{states}", Some((_, states))) => states.clone(),
            (a, _) => a.to_string(),
        })
        .collect();
    let out = contract::run_limited(&args, BUDGET);
    let r = match contract::check(command[0], &out) {
        Ok(()) => {
            std::fs::remove_file(&file).unwrap();
            Ok(out.code.expect("checked: the process exited"))
        }
        Err(why) => Err(format!(
            "case {k} ({} from {seed_path}, kept as {file_s}): `loadshare {}`: {why}",
            kind.name,
            args.join(" ")
        )),
    };
    (kind_index, r)
}

/// The scenario a case of [`places_robot_counts_and_destinations_keep_the_contract`] runs.
fn place_scenario(k: u64, rng: &mut StdRng, dir: &Path) -> String {
    let default = std::fs::read_to_string(root().join("assets/scenarios/two_ur5_lift_turn.toml"))
        .unwrap()
        .replace(
            "../urdf/ur5.urdf",
            &root().join("assets/urdf/ur5.urdf").display().to_string(),
        );
    match rng.random_range(0..6) {
        // Special files in the scenario's place.
        0 => ["/dev/zero", "/dev/urandom", "/dev/null", "/tmp"][rng.random_range(0..4)].into(),
        1 => {
            let fifo = dir.join(format!("fifo-{k}.toml"));
            let _ = std::fs::remove_file(&fifo);
            let made = std::process::Command::new("mkfifo").arg(&fifo).status();
            assert!(made.is_ok_and(|s| s.success()));
            fifo.to_string_lossy().into_owned()
        }
        // Robot counts: the default's first robot repeated, renamed, 0 to 1001 times.
        2 | 3 => {
            let start = default.find("[[robot]]").unwrap();
            let end = default[start + 9..].find("[[robot]]").unwrap() + start + 9;
            let block = &default[start..end];
            let n = [0usize, 1, 3, 12, 1001][rng.random_range(0..5)];
            let copies: String = (0..n)
                .map(|i| block.replacen("name = \"left\"", &format!("name = \"extra{i}\""), 1))
                .collect();
            let text = format!("{}{copies}{}", &default[..start], &default[start..]);
            let path = dir.join(format!("robots-{k}.toml"));
            std::fs::write(&path, text).unwrap();
            path.to_string_lossy().into_owned()
        }
        // A shipped scenario, mutated.
        _ => {
            let text = mutate(default.as_bytes(), false, rng);
            let path = dir.join(format!("mutated-{k}.toml"));
            std::fs::write(&path, text).unwrap();
            path.to_string_lossy().into_owned()
        }
    }
}

/// `--out` destinations a hostile or careless user gives, and what each must look like after
/// the run: (the path, whether a result may be there afterwards).
fn place_destination(k: u64, rng: &mut StdRng, dir: &Path) -> Option<PathBuf> {
    let d = dir.join(format!("out-{k}"));
    let _ = std::fs::remove_dir_all(&d);
    let _ = std::fs::remove_file(&d);
    match rng.random_range(0..7) {
        0 => None,
        1 => Some(d),
        2 => {
            std::fs::write(&d, "a file").unwrap();
            Some(d)
        }
        3 => Some(["/dev/full", "/proc/loadshare-out", "/dev/null"][rng.random_range(0..3)].into()),
        4 => {
            std::fs::create_dir_all(&d).unwrap();
            std::fs::write(d.join("notes.txt"), "mine").unwrap();
            Some(d)
        }
        _ => {
            // A previous result, with a stale plot.
            std::fs::create_dir_all(&d).unwrap();
            std::fs::write(d.join("summary.json"), "{}").unwrap();
            std::fs::write(d.join("torques_stale.svg"), "<svg/>").unwrap();
            Some(d)
        }
    }
}

/// Issue #13's classes: scenario paths that are special files, robot counts up to past the
/// limit, and `--out` faults. Every case keeps the contract; a user's file is never touched;
/// no staging directory is left behind; a destination holds either one whole result or what it
/// held before.
#[test]
fn places_robot_counts_and_destinations_keep_the_contract() {
    let cases = env_or("LOADSHARE_MUTATION_CASES", 5000) / 25;
    let seed = env_or("LOADSHARE_MUTATION_SEED", 1);
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("mutation-places");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let t0 = std::time::Instant::now();
    let mut counts = [0usize; 3];
    for k in 0..cases {
        let mut rng = StdRng::seed_from_u64(seed.wrapping_mul(0x9E37_79B9) ^ (k + 1_000_000));
        let scenario = place_scenario(k, &mut rng, &dir);
        let out = place_destination(k, &mut rng, &dir);
        let mut args = vec![
            "run".to_string(),
            scenario.clone(),
            "--json".into(),
            "--max-ticks".into(),
            "40".into(),
        ];
        if let Some(o) = &out {
            args.push("--out".into());
            args.push(o.to_string_lossy().into_owned());
        }
        let before = out
            .as_ref()
            .map(|o| std::fs::read_dir(o).map(|r| r.count()).ok());
        let o = contract::run_limited(&args, BUDGET);
        if let Err(why) = contract::check("run", &o) {
            panic!("case {k} ({args:?}): {why}");
        }
        let code = o.code.unwrap_or(2) as usize;
        counts[code.min(2)] += 1;
        if let Some(o_path) = &out
            && o_path.starts_with(&dir)
        {
            let user_file = o_path.join("notes.txt");
            if let Some(Some(n)) = before
                && user_file.exists()
            {
                assert_eq!(
                    std::fs::read_dir(o_path).unwrap().count(),
                    n,
                    "case {k}: a user's directory changed"
                );
            }
            if o_path.is_dir() && o_path.join("report.html").exists() {
                assert!(
                    !o_path.join("torques_stale.svg").exists(),
                    "case {k}: a stale plot survived a new result"
                );
            }
            if o_path.is_file() {
                assert_eq!(std::fs::read_to_string(o_path).unwrap(), "a file");
            }
        }
        let staging: Vec<_> = std::fs::read_dir(&dir)
            .unwrap()
            .filter_map(|e| e.ok())
            .filter(|e| e.file_name().to_string_lossy().contains(".partial-"))
            .collect();
        assert!(
            staging.is_empty(),
            "case {k}: staging left behind: {staging:?}"
        );
    }
    println!(
        "{cases} place cases in {:?}: exit 0: {}, exit 1: {}, exit 2: {}",
        t0.elapsed(),
        counts[0],
        counts[1],
        counts[2]
    );
    let _ = std::fs::remove_dir_all(&dir);
}
