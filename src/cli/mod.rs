//! Argument parsing, dispatch and the CLI's error type.

mod bench;
mod dynamics;
mod guard;
mod inspect;
mod robot;
mod run;
mod solve;

use std::path::PathBuf;

use clap::builder::{PossibleValue, PossibleValuesParser, TypedValueParser};
use clap::{Parser, Subcommand};
use loadshare_solver::LoadMethod;

/// Optimal load distribution for cooperative multi-robot manipulation.
///
/// Without a subcommand, runs the embedded default scenario (two UR5-class arms lift and turn a
/// box in a Rapier simulation with the planned torques), as `loadshare run` does.
#[derive(Parser, Debug)]
#[command(name = "loadshare", version)]
pub struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Simulate a scenario with the planned torques and print the summary.
    #[command(after_help = RUN_AFTER_HELP, after_long_help = run_long_help())]
    Run {
        /// Scenario file (TOML; default: the embedded two_ur5_lift_turn).
        scenario: Option<PathBuf>,
        /// Write summary.json, scenario.json, CSV time series, SVG plots and report.html here.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Print the summary as one JSON object instead of the table.
        #[arg(long)]
        json: bool,
        /// Override the scenario's load-distribution method.
        #[arg(long, value_parser = method_parser())]
        method: Option<LoadMethod>,
        /// Stop after this many ticks (a quick look at a long scenario; the status is
        /// `completed` if nothing stopped it before).
        #[arg(long)]
        max_ticks: Option<usize>,
    },
    /// Joints (type, axis, limits), links (mass), total mass, frames, DoF of a robot file.
    #[command(after_help = "Example:\n  loadshare inspect --urdf assets/urdf/panda.urdf --json")]
    Inspect {
        /// URDF file (default: the embedded UR5-class arm).
        #[arg(long)]
        urdf: Option<PathBuf>,
        /// A directory `package://` mesh URIs are looked for in (repeatable; before
        /// ROS_PACKAGE_PATH, AMENT_PREFIX_PATH, CMAKE_PREFIX_PATH and the URDF's ancestors).
        #[arg(long = "package-dir")]
        package_dir: Vec<PathBuf>,
        /// Print JSON instead of text.
        #[arg(long)]
        json: bool,
    },
    /// τ, D, G, H+G, frame placement, frame Jacobian and J̇q̇ for a list of states (JSON).
    #[command(
        after_help = "Example:\n  echo '{\"states\":[{\"q\":[0,-1.2,1.5,-0.3,1.57,0],\"qd\":[0,0,0,0,0,0],\"qdd\":[0,0,0,0,0,0]}]}' \\\n    | loadshare dynamics --urdf assets/urdf/ur5.urdf --frame tool0 --states -"
    )]
    Dynamics {
        /// URDF file (default: the embedded UR5-class arm).
        #[arg(long)]
        urdf: Option<PathBuf>,
        /// A directory `package://` mesh URIs are looked for in (repeatable; before
        /// ROS_PACKAGE_PATH, AMENT_PREFIX_PATH, CMAKE_PREFIX_PATH and the URDF's ancestors).
        #[arg(long = "package-dir")]
        package_dir: Vec<PathBuf>,
        /// Frame whose placement, Jacobian and drift are reported (default `tool0` for the
        /// embedded arm).
        #[arg(long)]
        frame: Option<String>,
        /// JSON file `{"states":[{"q":[..],"qd":[..],"qdd":[..]}]}`, model joint order; `-` for stdin.
        #[arg(long)]
        states: PathBuf,
        /// Gravity vector in the world frame (m/s²).
        #[arg(long, default_value = "0,0,-9.81", allow_hyphen_values = true, value_parser = parse_vec3)]
        gravity: [f64; 3],
        /// Joints to freeze at 0 (clamped into their limits) before anything is computed.
        #[arg(long, value_delimiter = ',')]
        lock: Vec<String>,
        /// Most degrees of freedom accepted (the mass matrix printed has n² entries).
        #[arg(long, default_value_t = guard::DEFAULT_MAX_DOF)]
        max_dof: usize,
    },
    /// Median ns per call of fk, jacobian, rnea, crba, aba and coriolis over random states.
    #[command(
        after_help = "Example:\n  loadshare bench --urdf assets/urdf/ur5.urdf --frame tool0 --json"
    )]
    Bench {
        /// URDF file (default: the embedded UR5-class arm).
        #[arg(long)]
        urdf: Option<PathBuf>,
        /// A directory `package://` mesh URIs are looked for in (repeatable; before
        /// ROS_PACKAGE_PATH, AMENT_PREFIX_PATH, CMAKE_PREFIX_PATH and the URDF's ancestors).
        #[arg(long = "package-dir")]
        package_dir: Vec<PathBuf>,
        /// Frame for the Jacobian (default `tool0` for the embedded arm).
        #[arg(long)]
        frame: Option<String>,
        /// Number of random states per timed loop.
        #[arg(long, default_value_t = 1000)]
        n: usize,
        /// Timed repetitions (round-robin over the algorithms); the median is reported.
        #[arg(long, default_value_t = 51)]
        reps: usize,
        /// Seed of the random states.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Joints to freeze at 0 (clamped into their limits).
        #[arg(long, value_delimiter = ',')]
        lock: Vec<String>,
        /// Most degrees of freedom accepted.
        #[arg(long, default_value_t = guard::DEFAULT_MAX_DOF)]
        max_dof: usize,
        /// Print JSON instead of text.
        #[arg(long)]
        json: bool,
    },
    /// Solve a load-distribution problem (JSON file, `-` for stdin) and print the solution as JSON.
    #[command(
        after_help = "Example:\n  loadshare solve assets/scenarios/two_ur5_box.json --method clarabel-full\n\nExit status: 0 solved, 1 infeasible (the JSON is printed) or a back-end failure, 2 bad input."
    )]
    Solve {
        /// Problem file.
        file: PathBuf,
        /// Solver.
        #[arg(long, value_parser = method_parser(), default_value = LoadMethod::Exact.name())]
        method: LoadMethod,
    },
}

/// The end of `loadshare run -h`.
const RUN_AFTER_HELP: &str = "Examples:\n  loadshare run                                    # the embedded default scenario\n  loadshare run assets/scenarios/two_panda_carry.toml --out out/ --json\n\nExit status: 0 completed, 1 stopped (infeasible tick, diverged) or completed only by bridging\ninfeasible ticks with the pseudo-inverse, 2 bad input (nothing run or written), 130 / 143\ninterrupted by SIGINT / SIGTERM (the ticks simulated are summarised and written).";

/// The end of `loadshare run --help`: the examples, then what each summary figure means.
fn run_long_help() -> String {
    format!("{RUN_AFTER_HELP}\n\n{}", run::figures_help())
}

/// `--method`: a [`LoadMethod`] by its [`LoadMethod::name`], with what each does in the help.
fn method_parser() -> impl TypedValueParser<Value = LoadMethod> {
    let values = LoadMethod::ALL.map(|m| PossibleValue::new(m.name()).help(method_help(m)));
    PossibleValuesParser::new(values)
        .try_map(|name| LoadMethod::from_name(&name).ok_or_else(|| format!("no method `{name}`")))
}

/// What `--method M` solves (the help of each value).
fn method_help(m: LoadMethod) -> &'static str {
    match m {
        LoadMethod::Exact => {
            "Choi–Lee reduced QP solved exactly (quadratic knapsack, zero internal force)"
        }
        LoadMethod::ClarabelReduced => "The same reduced QP solved by Clarabel",
        LoadMethod::ClarabelFull => {
            "The full formulation (Choi–Lee eq. 9, internal forces allowed) solved by Clarabel"
        }
        LoadMethod::PseudoInverse => {
            "Weighted pseudo-inverse distribution, torque bounds ignored (baseline)"
        }
    }
}

fn parse_vec3(s: &str) -> Result<[f64; 3], String> {
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
    if parts.len() != 3 {
        return Err(format!(
            "expected three comma-separated numbers x,y,z, got {s:?}"
        ));
    }
    let mut v = [0.0; 3];
    for (k, p) in parts.iter().enumerate() {
        v[k] = p
            .parse::<f64>()
            .map_err(|e| format!("component {k} ({p:?}) of {s:?}: {e}"))?;
        if !v[k].is_finite() {
            return Err(format!("component {k} of {s:?} is not finite"));
        }
        if v[k].abs() > guard::MAX_STATE {
            return Err(format!(
                "component {k} of {s:?} is outside the accepted range |x| <= {} m/s²",
                loadshare_numfmt::Num(guard::MAX_STATE)
            ));
        }
    }
    Ok(v)
}

/// Everything the CLI can fail with.
#[derive(Debug, thiserror::Error)]
pub enum CliError {
    /// A file could not be read.
    #[error("cannot read {path}")]
    Read {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// Standard output could not be written.
    #[error("cannot write to standard output")]
    Write {
        #[source]
        source: std::io::Error,
    },
    /// A JSON input did not parse or did not match the schema.
    #[error("{path}: invalid JSON input")]
    Json {
        path: PathBuf,
        #[source]
        source: serde_json::Error,
    },
    /// The robot model could not be loaded or reduced.
    #[error(transparent)]
    Model(#[from] loadshare_dynamics::ModelError),
    /// An input does not fit the model (wrong length, frame index out of range).
    #[error(transparent)]
    Dimension(#[from] loadshare_dynamics::DimensionError),
    /// An input is inconsistent (wrong length, unknown frame, …).
    #[error("{0}")]
    Input(String),
    /// The solver rejected the problem.
    #[error(transparent)]
    Solver(#[from] loadshare_solver::SolverError),
    /// The grasp (internal-force report) rejected its input.
    #[error(transparent)]
    Grasp(#[from] loadshare_solver::GraspError),
    /// An input file is larger than [`guard::MAX_INPUT_BYTES`].
    #[error("{path}: larger than the limit of {limit} bytes{}", found.map(|n| format!(" ({n} bytes)")).unwrap_or_default())]
    InputTooLarge {
        path: PathBuf,
        limit: u64,
        found: Option<u64>,
    },
    /// An input file is not UTF-8.
    #[error("{path}: not UTF-8 (invalid byte at offset {offset})")]
    NotUtf8 { path: PathBuf, offset: usize },
    /// A finite input number outside the physically meaningful range (`range`, e.g. `|x| <= 1e6`).
    #[error("{what} = {} is outside the accepted range {range}", loadshare_numfmt::Num(*value))]
    OutOfRange {
        what: String,
        value: f64,
        range: String,
    },
    /// A size limit (`hint`: how to change it, or why it exists).
    #[error("{what}: {found}, more than the limit of {limit}{hint}")]
    Limit {
        what: String,
        found: usize,
        limit: usize,
        hint: &'static str,
    },
    /// A result overflowed to NaN or ±∞ (never printed: every printed number is finite).
    #[error("result `{path}` is not a finite number: the inputs are too large")]
    NonFiniteOutput { path: String },
    /// A valid problem without a solution (the document printed says why).
    #[error("{0}")]
    Infeasible(String),
    /// A scenario file cannot be used.
    #[error(transparent)]
    Scenario(#[from] loadshare::scenario::ScenarioError),
    /// A run could not start (plan, cell or world rejected the scenario).
    #[error(transparent)]
    Run(#[from] loadshare::run::RunError),
    /// The outputs of a run could not be written.
    #[error(transparent)]
    Output(#[from] loadshare::output::OutputError),
    /// `--out` cannot take a result (checked before the first tick: bad input, nothing run).
    #[error(transparent)]
    OutDir(loadshare::output::OutputError),
    /// A valid run stopped without an answer (infeasible tick, diverged simulation).
    #[error("{0}")]
    Stopped(String),
    /// A run stopped by a signal (exit status 128 + `signal`: 130 for SIGINT, 143 for SIGTERM).
    #[error("{message}")]
    Interrupted {
        /// The signal's number.
        signal: i32,
        /// What was kept.
        message: String,
    },
}

impl CliError {
    /// The exit status: 2 for input that cannot be used (unreadable, malformed, out of range,
    /// too large, or whose results overflow), 1 for a valid input without an answer (infeasible,
    /// a back-end's numerical failure) or an unwritable stdout.
    pub fn exit_code(&self) -> u8 {
        use loadshare_solver::SolverError;
        match self {
            CliError::Write { .. } | CliError::Infeasible(_) => 1,
            CliError::Stopped(_) | CliError::Output(_) => 1,
            CliError::Interrupted { signal, .. } => u8::try_from(128 + *signal).unwrap_or(130),
            // A back-end failing on a valid problem is not the user's input at fault.
            CliError::Solver(SolverError::ClarabelFailed { .. })
            | CliError::Solver(SolverError::BackendDisagrees { .. }) => 1,
            _ => 2,
        }
    }
}

/// Writes `text` and a newline to stdout. A closed pipe (`loadshare … | head`) is not an error.
pub(crate) fn emit(text: &str) -> Result<(), CliError> {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    let r = out
        .write_all(text.as_bytes())
        .and_then(|()| out.write_all(b"\n"))
        .and_then(|()| out.flush());
    match r {
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        r => r.map_err(|source| CliError::Write { source }),
    }
}

/// Reads a whole file, or stdin for `-`: UTF-8, at most [`guard::MAX_INPUT_BYTES`].
pub(crate) fn read_input(path: &std::path::Path) -> Result<String, CliError> {
    guard::read_limited(path)
}

/// Runs one command.
pub fn run(cli: Cli) -> Result<(), CliError> {
    match cli.command {
        None => run::run(None, None, false, None, None),
        Some(Command::Run {
            scenario,
            out,
            json,
            method,
            max_ticks,
        }) => run::run(scenario.as_deref(), out.as_deref(), json, method, max_ticks),
        Some(Command::Inspect {
            urdf,
            package_dir,
            json,
        }) => inspect::run(urdf.as_deref(), &package_dir, json),
        Some(Command::Dynamics {
            urdf,
            package_dir,
            frame,
            states,
            gravity,
            lock,
            max_dof,
        }) => dynamics::run(
            urdf.as_deref(),
            &package_dir,
            frame.as_deref(),
            &states,
            gravity,
            &lock,
            max_dof,
        ),
        Some(Command::Bench {
            urdf,
            package_dir,
            frame,
            n,
            reps,
            seed,
            lock,
            max_dof,
            json,
        }) => bench::run(
            urdf.as_deref(),
            &package_dir,
            frame.as_deref(),
            &bench::BenchOptions {
                n,
                reps,
                seed,
                max_dof,
            },
            &lock,
            json,
        ),
        Some(Command::Solve { file, method }) => solve::run(&file, method),
    }
}
