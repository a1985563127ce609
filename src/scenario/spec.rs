//! The validated description of a cell and its run: [`CellSpec`] (and one [`ArmSpec`] per
//! robot), built once by a [`CellBuilder`] (from code, or from a scenario file by
//! [`super::load_file`]) and borrowed by every later stage (plan, cell, world, output). None of
//! them re-checks what the spec guarantees:
//!
//! * every number is finite and inside the range documented on its key (module docs of
//!   [`crate::scenario`]); the ranges are written once, in [`Limit`]s;
//! * every per-joint vector (IK seed, weights, torque bounds, gains) has one entry per joint of
//!   the arm's model (locked joints removed), and the model has at least one joint;
//! * the base and grip placements are rigid transforms (to [`RIGID_TOLERANCE`]);
//! * every grip's frame exists in the model ([`GripSpec::frame`] is its resolved index); a
//!   robot has at least one grip, and its grips have distinct names and distinct frames;
//! * robot names are unique and not empty;
//! * the waypoints are strictly increasing in time, with rigid rotations;
//! * the run has between 1 and [`MAX_TICKS`] ticks.
//!
//! Errors are [`SpecError`]s naming the key at fault with the scenario file's dotted path
//! (`robot[1].weights`, `simulation.dt`), so a scenario file reports them at the key's line.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use loadshare_dynamics::{FrameId, Geometry, Model, Num, Placement, RIGID_TOLERANCE};
use loadshare_solver::LoadMethod;
use loadshare_world::{MeshCollision, Object, ObjectMass};
use nalgebra::{Matrix3, Vector3};
use thiserror::Error;

/// The most ticks a run takes (17 min at 1 kHz): the plan and the records take about 2 kB a
/// tick, so 2 GB at the limit.
pub const MAX_TICKS: usize = 1_000_000;

/// Most robots in a cell: every stage's set-up is near-linear in their number (500 UR5s set up
/// in about 0.6 s), and a thousand arms is beyond any cell.
pub const MAX_ROBOTS: usize = 1000;

/// Longest robot name (characters): it names files (`torques_<robot>.svg`), plots and rows.
pub const MAX_NAME_CHARS: usize = 64;
/// Largest |value| (rad) a continuous joint may be locked at (159 turns; beyond, the angle's
/// last digits are lost).
pub const MAX_CONTINUOUS_LOCK: f64 = 1e3;

/// Default servo stiffness (N·m/rad or N/m) of every joint: see [`ArmSpec::kp`].
pub const DEFAULT_KP: f64 = 200.0;
/// Default servo damping (N·m·s/rad or N·s/m) of every joint: see [`ArmSpec::kd`].
pub const DEFAULT_KD: f64 = 5.0;
/// Default [`CellSpec::torque_margin`]: 5 % of each bound.
pub const DEFAULT_TORQUE_MARGIN: f64 = 0.05;
/// Default control period = Rapier step (s).
pub const DEFAULT_DT: f64 = 1e-3;
/// Default [`CellSpec::settle`] (s): every figure covers the whole run (the pre-roll removes
/// the start transient).
pub const DEFAULT_SETTLE: f64 = 0.0;
/// Default [`CellSpec::pre_roll`] (s).
pub const DEFAULT_PRE_ROLL: f64 = 0.1;
/// Default [`CellSpec::slip_limit`] (m): half a millimetre, the bound on a pad carry.
pub const DEFAULT_SLIP_LIMIT: f64 = 5e-4;
/// A friction pad's slip limit (m): 1 µm to 10 cm.
pub const SLIP_LIMIT: Limit = Limit::new(1e-6, false, 0.1, false, "m");
/// Default [`CellSpec::pgs_iterations`].
pub const DEFAULT_PGS_ITERATIONS: i64 = loadshare_world::DEFAULT_PGS_ITERATIONS as i64;
/// Default [`CellSpec::stabilization_iterations`] of a cell of welds: no relax pass
/// (`loadshare_world::WorldSettings::stabilization_iterations`; README "Solver effort").
pub const DEFAULT_STABILIZATION_ITERATIONS: i64 =
    loadshare_world::DEFAULT_STABILIZATION_ITERATIONS as i64;
/// Default [`CellSpec::stabilization_iterations`] of a cell with friction pads: one relax
/// pass, so that Rapier solves friction without the position bias (its "no friction when
/// applying bias" rule). Without it the pads' statically indeterminate split of the load
/// drifts into a shear between them (`loadshare_world::ContactSettings::FRICTION_GRASP`).
pub const DEFAULT_PAD_STABILIZATION_ITERATIONS: i64 = 1;

/// A key that cannot be used, with the scenario-file path of the key (`robot[1].weights`).
#[derive(Debug, Error, Clone, PartialEq)]
#[error("`{key}`: {message}")]
pub struct SpecError {
    /// Dotted path of the key at fault, as in a scenario file.
    pub key: String,
    /// What is wrong.
    pub message: String,
}

fn err<T>(key: impl Into<String>, message: impl Into<String>) -> Result<T, SpecError> {
    Err(SpecError {
        key: key.into(),
        message: message.into(),
    })
}

/// The interval a number must lie in, with its unit, for one key: the one place each range is
/// written. Non-finite values never pass.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Limit {
    /// Lower end.
    pub min: f64,
    /// Whether `min` itself is excluded.
    pub min_open: bool,
    /// Upper end (`f64::INFINITY`: unbounded).
    pub max: f64,
    /// Whether `max` itself is excluded.
    pub max_open: bool,
    /// Unit printed after the value (`"s"`, `"kg"`; empty for none).
    pub unit: &'static str,
}

impl Limit {
    const fn new(min: f64, min_open: bool, max: f64, max_open: bool, unit: &'static str) -> Self {
        Self {
            min,
            min_open,
            max,
            max_open,
            unit,
        }
    }

    /// Whether `v` is finite and inside.
    pub fn contains(&self, v: f64) -> bool {
        v.is_finite()
            && if self.min_open {
                v > self.min
            } else {
                v >= self.min
            }
            && if self.max_open {
                v < self.max
            } else {
                v <= self.max
            }
    }

    /// `v`, or the message `"{v} {unit} must be in (min, max]"` (`"must be ≥ min"` when
    /// unbounded above), with `what` (e.g. `"weight "`) before the value.
    fn check(&self, what: &str, v: f64) -> Result<f64, String> {
        if self.contains(v) {
            return Ok(v);
        }
        let unit = if self.unit.is_empty() {
            String::new()
        } else {
            format!(" {}", self.unit)
        };
        let range = if self.max.is_infinite() {
            format!(
                "{} {}",
                if self.min_open { ">" } else { "≥" },
                Num(self.min)
            )
        } else {
            format!(
                "in {}{}, {}{}",
                if self.min_open { "(" } else { "[" },
                Num(self.min),
                Num(self.max),
                if self.max_open { ")" } else { "]" }
            )
        };
        Err(format!("{what}{}{unit} must be {range}", Num(v)))
    }
}

/// Control period (s): 10 µs (a 100 kHz loop) to 0.1 s. Below 10 µs the grasp constraint's
/// impulse / dt amplifies rounding into the measured wrenches (the default scenario's measured
/// internal force is 3 kN at dt = 1e-9 s) and nothing physical is gained.
pub const DT: Limit = Limit::new(1e-5, false, 0.1, false, "s");
/// Waypoint times (s).
pub const WAYPOINT_TIME: Limit = Limit::new(-1e6, false, 1e6, false, "s");
/// Waypoint coordinates (m): a kilometre from the origin is beyond any cell.
pub const WAYPOINT_POSITION: Limit = Limit::new(-1e3, false, 1e3, false, "m");
/// Simulated time (s).
pub const DURATION: Limit = Limit::new(0.0, true, 1e4, false, "s");
/// Seconds excluded from the grip-wrench figures.
pub const SETTLE: Limit = Limit::new(0.0, false, f64::INFINITY, false, "s");
/// Seconds of static hold simulated before the clock starts: 10 s is 100× the default and far
/// beyond any transient of the grasp constraints.
pub const PRE_ROLL: Limit = Limit::new(0.0, false, 10.0, false, "s");
/// Object dimensions (m): 1 mm to 100 m.
pub const SIZE: Limit = Limit::new(1e-3, false, 100.0, false, "m");
/// Object mass (kg), given or from the density: 1 g to 1e6 kg (a thousand tonnes). Below a gram
/// the object's inertia is so far below the arms' that the closed chain's constraint solve is
/// ill-conditioned (1e-320 kg diverged).
pub const MASS: Limit = Limit::new(1e-3, false, 1e6, false, "kg");
/// Object density (kg/m³): 1 (lighter than aerogel) to 1e5.
pub const DENSITY: Limit = Limit::new(1.0, false, 1e5, false, "kg/m³");
/// Weights of Q_i (Choi–Lee eq. 8).
pub const WEIGHT: Limit = Limit::new(0.0, true, 1e12, false, "");
/// Scale of the URDF effort limits.
pub const EFFORT_SCALE: Limit = Limit::new(0.0, true, 1e3, false, "");
/// Servo gains.
pub const GAIN: Limit = Limit::new(0.0, false, f64::INFINITY, false, "");
/// Fraction of each torque bound left to the feedback.
pub const TORQUE_MARGIN: Limit = Limit::new(0.0, false, 0.5, true, "");
/// A friction pad's side (m): 5 mm to 1 m.
pub const PAD_SIZE: Limit = Limit::new(5e-3, false, 1.0, false, "m");
/// A friction pad's thickness (m).
pub const PAD_THICKNESS: Limit = Limit::new(1e-3, false, 0.1, false, "m");
/// A friction coefficient: positive, at most 5 (rubber on rubber is about 1–2).
pub const FRICTION: Limit = Limit::new(0.0, true, 5.0, false, "");
/// A pad's safety margin on friction: the plan stays in the cone of μ / (1 + margin).
pub const FRICTION_MARGIN: Limit = Limit::new(0.0, false, 10.0, false, "");
/// A pad's centre-of-pressure margin: the fraction of each half-size the planned centre of
/// pressure keeps inside the pad's edges.
pub const COP_MARGIN: Limit = Limit::new(0.0, false, 1.0, true, "");
/// Default [`PadGrasp::cop_margin`]: a tenth of each half-size (issue #12's sweep,
/// `docs/measurements/issue-12/pads_stop24.md`).
pub const DEFAULT_COP_MARGIN: f64 = 0.1;
/// A pad's minimum normal force (N).
pub const MIN_NORMAL_FORCE: Limit = Limit::new(0.0, false, 1e4, false, "N");
/// Contact stiffness (N/m, N·m/rad).
pub const STIFFNESS: Limit = Limit::new(0.0, true, f64::INFINITY, false, "");
/// |g| (m/s²): ten Earth gravities; beyond it nothing here is physical.
pub const GRAVITY_NORM: f64 = 100.0;
/// Rapier substeps per tick.
pub const SUBSTEPS: std::ops::RangeInclusive<i64> = 1..=100;
/// PGS iterations per substep.
pub const PGS_ITERATIONS: std::ops::RangeInclusive<i64> = 1..=100;
/// Position-stabilisation iterations per substep (0: none).
pub const STABILIZATION_ITERATIONS: std::ops::RangeInclusive<i64> = 0..=100;

fn counted(
    key: &str,
    range: &std::ops::RangeInclusive<i64>,
    v: Option<i64>,
    default: i64,
) -> Result<usize, SpecError> {
    match v {
        Some(v) if range.contains(&v) => Ok(v as usize),
        Some(v) => err(
            key,
            format!("{v} must be in {}..={}", range.start(), range.end()),
        ),
        None => Ok(default as usize),
    }
}

fn limited(key: &str, limit: &Limit, what: &str, v: f64) -> Result<f64, SpecError> {
    limit.check(what, v).or_else(|m| err(key, m))
}

fn all_finite(key: &str, v: &[f64]) -> Result<(), SpecError> {
    match v.iter().enumerate().find(|(_, x)| !x.is_finite()) {
        Some((_, x)) if v.len() == 1 => err(key, format!("{} is not a finite number", Num(*x))),
        Some((i, x)) => err(
            key,
            format!("entry {i} ({}) is not a finite number", Num(*x)),
        ),
        None => Ok(()),
    }
}

fn rigid(key: &str, p: &Placement) -> Result<(), SpecError> {
    if let Some(x) = p
        .translation
        .iter()
        .chain(p.rotation.iter())
        .find(|x| !x.is_finite())
    {
        return err(key, format!("{} is not a finite number", Num(*x)));
    }
    let dev = p.rigid_deviation();
    if dev > RIGID_TOLERANCE {
        return err(
            key,
            format!(
                "rotation is not orthonormal with det +1 (deviation {dev:e} > {RIGID_TOLERANCE:e})"
            ),
        );
    }
    Ok(())
}

/// One waypoint of the object: at time `t` (s) its centre of mass is at `position` (world, m)
/// with orientation `rotation` (object → world, orthonormal, det +1).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Waypoint {
    /// Time (s).
    pub t: f64,
    /// Centre of mass (world, m).
    pub position: Vector3<f64>,
    /// Orientation, object → world.
    pub rotation: Matrix3<f64>,
    /// From the previous waypoint to this one, the object turns rigidly about the axis of its
    /// rotation through this point (world, m) instead of moving its centre on a straight line:
    /// the motion a robot's waist gives what it holds. `position` must then be where that turn
    /// takes the centre (checked to `PIVOT_TOLERANCE`).
    pub pivot: Option<Vector3<f64>>,
}

/// How far (m) a waypoint's position may be from where the turn about its pivot takes the
/// previous waypoint's centre (a position written to 6 decimals of a metre).
pub const PIVOT_TOLERANCE: f64 = 1e-6;

/// The object's waypoints, validated: at least one, finite, times strictly increasing,
/// rotations orthonormal with det +1 (to [`RIGID_TOLERANCE`]). Used as given (not
/// re-orthonormalised), so the trajectory reproduces each one exactly at its time.
#[derive(Clone, Debug, PartialEq)]
pub struct Waypoints(Vec<Waypoint>);

impl Waypoints {
    /// Validates `waypoints`; errors name `waypoint[i].t` / `.xyz` / `.rpy`.
    pub fn new(waypoints: Vec<Waypoint>) -> Result<Self, SpecError> {
        if waypoints.is_empty() {
            return err("waypoint", "at least one [[waypoint]] is needed");
        }
        for (i, w) in waypoints.iter().enumerate() {
            if !w.t.is_finite() {
                return err(
                    format!("waypoint[{i}].t"),
                    format!("{} is not finite", Num(w.t)),
                );
            }
            limited(&format!("waypoint[{i}].t"), &WAYPOINT_TIME, "", w.t)?;
            if i > 0 && w.t <= waypoints[i - 1].t {
                return err(
                    format!("waypoint[{i}].t"),
                    format!(
                        "t = {} s is not after the previous waypoint's {} s",
                        Num(w.t),
                        Num(waypoints[i - 1].t)
                    ),
                );
            }
            all_finite(&format!("waypoint[{i}].xyz"), w.position.as_slice())?;
            for &x in w.position.iter() {
                limited(&format!("waypoint[{i}].xyz"), &WAYPOINT_POSITION, "", x)?;
            }
            rigid(
                &format!("waypoint[{i}].rpy"),
                &Placement {
                    rotation: w.rotation,
                    translation: Vector3::zeros(),
                },
            )?;
            if let Some(c) = w.pivot {
                let key = format!("waypoint[{i}].pivot");
                all_finite(&key, c.as_slice())?;
                let Some(prev) = i.checked_sub(1).map(|j| &waypoints[j]) else {
                    return err(
                        key,
                        "the first waypoint has no turn to make (no previous one)",
                    );
                };
                let expected = c + w.rotation * prev.rotation.transpose() * (prev.position - c);
                let off = (w.position - expected).norm();
                if off > PIVOT_TOLERANCE {
                    return err(
                        key,
                        format!(
                            "the turn about ({}, {}, {}) takes the centre to ({}, {}, {}), {} m \
                             from `xyz` (omit `xyz` to take it)",
                            Num(c.x),
                            Num(c.y),
                            Num(c.z),
                            Num(expected.x),
                            Num(expected.y),
                            Num(expected.z),
                            Num(off)
                        ),
                    );
                }
            }
        }
        Ok(Self(waypoints))
    }

    /// The waypoints, in time order.
    pub fn as_slice(&self) -> &[Waypoint] {
        &self.0
    }

    /// Time of the first waypoint (s).
    pub fn start(&self) -> f64 {
        self.0[0].t
    }

    /// `t_last − t_first` (s; 0 for a single waypoint).
    pub fn span(&self) -> f64 {
        self.0[self.0.len() - 1].t - self.0[0].t
    }
}

impl std::ops::Deref for Waypoints {
    type Target = [Waypoint];

    fn deref(&self) -> &[Waypoint] {
        &self.0
    }
}

/// What the servo's torque may do to the grasp ([`CellSpec::feedback`]).
///
/// The servo pulls each arm towards its own planned joint state. When the arms, the grasps or
/// the object are off the plan in a way the arms cannot all undo at once, as when a friction pad
/// has slipped a few µm, the arms' servos pull against each other through the object. That pull
/// is an internal wrench (in ker G, Choi–Lee eq. 4), and it makes the measured grip wrenches
/// differ from the planned ones while the object's motion does not need it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Feedback {
    /// The servo's whole torque (a joint PD on each arm).
    Joint,
    /// The servo's torque less the part that only squeezes the object: each tick, the grip
    /// wrenches of the last step's servo torques (`F_i = (J_i J_iᵀ)⁻¹ J_i τ_servo,i`) lose their
    /// Euclidean internal part (Mercorelli's projection onto ker G), and `−J_iᵀ` of that part is
    /// added to the next command. The feedback then corrects the object's motion and each arm's
    /// self-motion (a redundant arm's null space), but does not squeeze. Needs one grip per
    /// robot.
    External,
}

impl Feedback {
    /// `joint` or `external`, as the scenario key spells it.
    pub fn name(self) -> &'static str {
        match self {
            Feedback::Joint => "joint",
            Feedback::External => "external",
        }
    }

    /// The value named `name` (`joint`, `external`).
    pub fn from_name(name: &str) -> Option<Self> {
        match name {
            "joint" => Some(Feedback::Joint),
            "external" => Some(Feedback::External),
            _ => None,
        }
    }
}

/// What to do at a tick the solver calls infeasible.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum OnInfeasible {
    /// Stop the run there with the solver's diagnostic (default).
    Stop,
    /// Continue with the weighted pseudo-inverse distribution, clamped to the bounds.
    PseudoInverse,
}

impl OnInfeasible {
    /// `stop` or `pseudo-inverse`.
    pub fn name(self) -> &'static str {
        match self {
            OnInfeasible::Stop => "stop",
            OnInfeasible::PseudoInverse => "pseudo-inverse",
        }
    }

    /// The value named `name` (`stop`, `pseudo-inverse`).
    pub fn from_name(name: &str) -> Option<Self> {
        match name {
            "stop" => Some(OnInfeasible::Stop),
            "pseudo-inverse" => Some(OnInfeasible::PseudoInverse),
            _ => None,
        }
    }
}

/// Contact stiffness of every grasp (Mercorelli's K, block-diagonal and isotropic per grasp):
/// with it the stiffness-weighted internal-force definition is reported too.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactStiffness {
    /// Translational stiffness (N/m).
    pub force: f64,
    /// Rotational stiffness (N·m/rad).
    pub moment: f64,
}

/// A servo gain: one value for every joint, or one per joint (model joint order).
#[derive(Clone, Debug, PartialEq)]
pub enum Gain {
    /// The same gain on every joint.
    Scalar(f64),
    /// One gain per joint.
    PerJoint(Vec<f64>),
}

/// One grip of a robot on the object, validated: a frame of the robot's model held at a fixed
/// pose on the object (a rigid grasp). A robot with one grip is Choi–Lee's robot i; a dual-arm
/// robot described by one URDF has one grip per arm, sharing the torso joints (issue #15).
#[derive(Clone, Debug, PartialEq)]
pub struct GripSpec {
    name: String,
    frame: FrameId,
    frame_name: String,
    grip_in_object: Placement,
    pad: Option<PadGrasp>,
}

/// A friction grasp (issue #16): a rectangular pad pressed on the object's face instead of a
/// weld; the grip frame is the pad's contact face, its +z the inward normal (pad → object).
/// Validated ranges: `PAD_SIZE`, `PAD_THICKNESS`, `FRICTION`, `FRICTION_MARGIN`, `COP_MARGIN`,
/// `MIN_NORMAL_FORCE` (this module).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PadGrasp {
    /// Sides of the contact face along the grip frame's x and y (m).
    pub size: [f64; 2],
    /// Thickness behind the face (m).
    pub thickness: f64,
    /// Friction coefficient μ of the pad on the object.
    pub mu: f64,
    /// Safety margin: the planned contact forces stay in the cone of μ / (1 + margin).
    pub margin: f64,
    /// Least normal force the plan keeps on the pad (N).
    pub min_normal_force: f64,
    /// Centre-of-pressure margin m ∈ [0, 1): the plan puts the pad's corner forces at
    /// `(1 − m)(±a, ±b)` instead of the corners `(±a, ±b)` of the face (half-sizes a, b), so
    /// its centre of pressure stays `m a` and `m b` inside the edges. At m = 0 the plan may put
    /// all the pressure on one edge (a pad about to tip), and the pad then rocks on that edge
    /// unless the servo holds it.
    pub cop_margin: f64,
}

impl PadGrasp {
    /// Half-sizes (m) of the rectangle the plan's corner forces act at: the face's, times
    /// `1 − cop_margin`.
    pub fn planned_half_size(&self) -> [f64; 2] {
        let keep = 0.5 * (1.0 - self.cop_margin);
        [keep * self.size[0], keep * self.size[1]]
    }
}

impl GripSpec {
    /// The grip's name: the robot's for a robot's only grip (`grip_frame` / `grip` keys), the
    /// `name` of its `[[robot.grip]]` table otherwise. Names every error, row and plot.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The grip frame (resolved in the robot's model).
    pub fn frame(&self) -> FrameId {
        self.frame
    }

    /// Name of the grip frame.
    pub fn frame_name(&self) -> &str {
        &self.frame_name
    }

    /// The grip frame's pose in the object frame (*object ← grip*).
    pub fn grip_in_object(&self) -> &Placement {
        &self.grip_in_object
    }

    /// The friction pad, when this grip is one (else a rigid weld).
    pub fn pad(&self) -> Option<&PadGrasp> {
        self.pad.as_ref()
    }
}

/// One arm, validated ([`ArmBuilder::build`] through [`CellBuilder::build`]): every field
/// sized to the model and in range (module docs).
#[derive(Clone, Debug)]
pub struct ArmSpec {
    name: String,
    model: Arc<Model>,
    urdf: Option<PathBuf>,
    locked: Vec<(String, f64)>,
    base: Placement,
    grips: Vec<GripSpec>,
    seed: Vec<f64>,
    weights: Vec<f64>,
    tau_min: Vec<f64>,
    tau_max: Vec<f64>,
    kp: Vec<f64>,
    kd: Vec<f64>,
}

impl ArmSpec {
    /// Name used in every error and report.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The robot's model (locked joints removed), shared by every stage.
    pub fn model(&self) -> &Arc<Model> {
        &self.model
    }

    /// Number of joints n_i.
    pub fn dof(&self) -> usize {
        self.model.nv()
    }

    /// The URDF file the model came from, if any (for reports).
    pub fn urdf(&self) -> Option<&Path> {
        self.urdf.as_deref()
    }

    /// Joints locked out of the URDF model, with their values (rad, m), for reports.
    pub fn locked(&self) -> &[(String, f64)] {
        &self.locked
    }

    /// *World ← base* placement (`x_world = R_base x_base + t_base`, m).
    pub fn base(&self) -> &Placement {
        &self.base
    }

    /// The robot's grips, at least one, in the order given.
    pub fn grips(&self) -> &[GripSpec] {
        &self.grips
    }

    /// The grip frame of the robot's first grip (resolved in `model()`): the grip of a robot
    /// with one grip, what the one-grip paths read (Choi–Lee's separable problem, the
    /// allocation-free [`crate::plan::ArmPlanner`]); a robot with several is read through
    /// [`ArmSpec::grips`] ([`crate::plan::MultiGripPlanner`], the coupled distribution).
    pub fn grip_frame(&self) -> FrameId {
        self.grips[0].frame
    }

    /// Name of the first grip's frame.
    pub fn grip_frame_name(&self) -> &str {
        &self.grips[0].frame_name
    }

    /// The first grip frame's pose in the object frame (*object ← grip*).
    pub fn grip_in_object(&self) -> &Placement {
        &self.grips[0].grip_in_object
    }

    /// The IK seed at t = 0 (picks the elbow branch): given, or each joint's range midpoint
    /// (0 clamped into the range where a bound is infinite).
    pub fn seed(&self) -> &[f64] {
        &self.seed
    }

    /// Diagonal of Q_i (Choi–Lee eq. 8). Default all ones.
    pub fn weights(&self) -> &[f64] {
        &self.weights
    }

    /// Lower torque bounds of the actuators (N·m, N), Choi–Lee eq. 7. Default −effort × scale
    /// (−∞ without a URDF limit).
    pub fn tau_min(&self) -> &[f64] {
        &self.tau_min
    }

    /// Upper torque bounds (N·m, N). Default +effort × scale.
    pub fn tau_max(&self) -> &[f64] {
        &self.tau_max
    }

    /// Servo stiffness per joint (N·m/rad). Default [`DEFAULT_KP`]: stiff enough to hold the
    /// closed chain against the feed-forward's O(dt²) errors, soft enough not to fight the
    /// grasp (measured; see the README's gains sweep).
    pub fn kp(&self) -> &[f64] {
        &self.kp
    }

    /// Servo damping per joint (N·m·s/rad). Default [`DEFAULT_KD`].
    pub fn kd(&self) -> &[f64] {
        &self.kd
    }
}

/// Describes one arm for a [`CellBuilder`]; validated by [`CellBuilder::build`].
#[derive(Clone, Debug)]
pub struct ArmBuilder {
    name: String,
    model: Arc<Model>,
    urdf: Option<PathBuf>,
    lock: Vec<(String, f64)>,
    base: Placement,
    /// `(name, frame, object ← grip)`; the first is named after the robot unless given.
    grips: Vec<(Option<String>, String, Placement)>,
    /// The friction pad of the robot's only grip, if it is one.
    pad: Option<PadGrasp>,
    seed: Option<Vec<f64>>,
    weights: Option<Vec<f64>>,
    effort_scale: Option<f64>,
    bounds: Option<(Vec<f64>, Vec<f64>)>,
    kp: Option<Gain>,
    kd: Option<Gain>,
}

impl ArmBuilder {
    /// Robot `name` with model `model` (the whole URDF; see [`ArmBuilder::lock`]) gripping at
    /// frame `grip_frame`, which is held at `grip_in_object` (*object ← grip*). Base at the
    /// world origin, every other setting at its default.
    pub fn new(
        name: impl Into<String>,
        model: impl Into<Arc<Model>>,
        grip_frame: impl Into<String>,
        grip_in_object: Placement,
    ) -> Self {
        Self {
            name: name.into(),
            model: model.into(),
            urdf: None,
            lock: Vec::new(),
            base: Placement::identity(),
            grips: vec![(None, grip_frame.into(), grip_in_object)],
            pad: None,
            seed: None,
            weights: None,
            effort_scale: None,
            bounds: None,
            kp: None,
            kd: None,
        }
    }

    /// The URDF file the model came from (for reports).
    pub fn urdf(mut self, path: impl Into<PathBuf>) -> Self {
        self.urdf = Some(path.into());
        self
    }

    /// Robot `name` with several grips, each `(grip name, frame, object ← grip)`: one URDF
    /// carrying several arms (a dual-arm robot whose torso joints both arms load). At least
    /// one grip ([`ArmBuilder::build`] says so otherwise).
    pub fn with_grips(
        name: impl Into<String>,
        model: impl Into<Arc<Model>>,
        grips: Vec<(String, String, Placement)>,
    ) -> Self {
        let mut b = Self::new(name, model, String::new(), Placement::identity());
        b.grips = grips.into_iter().map(|(n, f, p)| (Some(n), f, p)).collect();
        b
    }

    /// Makes the robot's only grip a friction pad (issue #16) instead of a weld.
    pub fn pad(mut self, pad: PadGrasp) -> Self {
        self.pad = Some(pad);
        self
    }

    /// Freezes joint `joint` at `value` (rad, m): it leaves the model.
    pub fn lock(mut self, joint: impl Into<String>, value: f64) -> Self {
        self.lock.push((joint.into(), value));
        self
    }

    /// *World ← base* placement.
    pub fn base(mut self, base: Placement) -> Self {
        self.base = base;
        self
    }

    /// IK seed at t = 0 (model joint order, after locking).
    pub fn seed(mut self, q: Vec<f64>) -> Self {
        self.seed = Some(q);
        self
    }

    /// Diagonal of Q_i (Choi–Lee eq. 8).
    pub fn weights(mut self, w: Vec<f64>) -> Self {
        self.weights = Some(w);
        self
    }

    /// Scales the URDF effort limits.
    pub fn effort_scale(mut self, s: f64) -> Self {
        self.effort_scale = Some(s);
        self
    }

    /// Torque bounds (N·m, N) instead of the URDF's ±effort; `tau_min ≤ tau_max` per joint,
    /// infinite ends allowed.
    pub fn torque_bounds(mut self, tau_min: Vec<f64>, tau_max: Vec<f64>) -> Self {
        self.bounds = Some((tau_min, tau_max));
        self
    }

    /// Servo stiffness (overrides the cell's).
    pub fn kp(mut self, g: Gain) -> Self {
        self.kp = Some(g);
        self
    }

    /// Servo damping (overrides the cell's).
    pub fn kd(mut self, g: Gain) -> Self {
        self.kd = Some(g);
        self
    }

    /// The validated arm on its own (module docs), errors naming keys `robot.{key}`. In a
    /// cell, [`CellBuilder::build`] validates it with the cell's default gains.
    pub fn build(self) -> Result<ArmSpec, SpecError> {
        self.build_in("robot", None, None)
    }

    /// The validated arm; keys are named `{prefix}.{key}` (`robot[0].weights`); `kp`, `kd`:
    /// the cell's gains, used where the arm sets none.
    fn build_in(
        self,
        prefix: &str,
        kp: Option<&Gain>,
        kd: Option<&Gain>,
    ) -> Result<ArmSpec, SpecError> {
        let key = |k: &str| format!("{prefix}.{k}");
        let name = self.name.trim().to_string();
        if name.is_empty() {
            return err(key("name"), "must not be empty");
        }
        if name.chars().count() > MAX_NAME_CHARS || name.chars().any(char::is_control) {
            return err(
                key("name"),
                format!(
                    "must be at most {MAX_NAME_CHARS} characters and hold no control character \
                     (it names files, plots and table rows)"
                ),
            );
        }
        let mut locked = Vec::new();
        let model = if self.lock.is_empty() {
            self.model
        } else {
            for (j, v) in &self.lock {
                let Some(index) = self.model.joint_index(j) else {
                    return err(
                        key("lock"),
                        format!("no moving joint `{j}` in `{}`", self.model.name),
                    );
                };
                if !v.is_finite() {
                    return err(key("lock"), format!("`{j}` = {} is not finite", Num(*v)));
                }
                let joint = &self.model.joints[index];
                let (lo, hi) = (joint.limits.lower, joint.limits.upper);
                let inside = if lo.is_finite() && hi.is_finite() {
                    // URDF limits are written to a few digits: 1e-9 of slack at the ends.
                    *v >= lo - 1e-9 && *v <= hi + 1e-9
                } else {
                    v.abs() <= MAX_CONTINUOUS_LOCK
                };
                if !inside {
                    return err(
                        key("lock"),
                        if lo.is_finite() && hi.is_finite() {
                            format!(
                                "`{j}` = {} is outside the joint's range [{}, {}]",
                                Num(*v),
                                Num(lo),
                                Num(hi)
                            )
                        } else {
                            format!(
                                "`{j}` = {} rad: a continuous joint is locked within \
                                 ±{MAX_CONTINUOUS_LOCK} rad",
                                Num(*v)
                            )
                        },
                    );
                }
                locked.push((j.clone(), *v));
            }
            let pairs: Vec<(&str, f64)> = locked.iter().map(|(j, v)| (j.as_str(), *v)).collect();
            Arc::new(
                self.model
                    .reduced(&pairs)
                    .or_else(|e| err(key("lock"), e.to_string()))?,
            )
        };
        let n = model.nv();
        if n == 0 {
            return err(key("urdf"), format!("`{}` has no moving joint", model.name));
        }
        rigid(&key("base"), &self.base)?;
        // A robot's only grip is its `grip_frame` / `grip` keys; several are `grip[k]` tables.
        let single = self.grips.len() == 1 && self.grips[0].0.is_none();
        if self.grips.is_empty() {
            return err(key("grip"), "a robot needs at least one grip");
        }
        let mut grips: Vec<GripSpec> = Vec::with_capacity(self.grips.len());
        for (k, (grip_name, frame, pose)) in self.grips.iter().enumerate() {
            let (frame_key, pose_key) = if single {
                (key("grip_frame"), key("grip"))
            } else {
                (
                    key(&format!("grip[{k}].frame")),
                    key(&format!("grip[{k}].pose")),
                )
            };
            let grip_name = match grip_name {
                None => name.clone(),
                Some(n) => {
                    let n = n.trim().to_string();
                    let name_key = key(&format!("grip[{k}].name"));
                    if n.is_empty()
                        || n.chars().count() > MAX_NAME_CHARS
                        || n.chars().any(char::is_control)
                    {
                        return err(
                            name_key,
                            format!(
                                "a grip name must be 1 to {MAX_NAME_CHARS} characters with no \
                                 control character (it names rows and plots)"
                            ),
                        );
                    }
                    if grips.iter().any(|g| g.name == n) {
                        return err(name_key, format!("grip `{n}` is named twice"));
                    }
                    n
                }
            };
            let Some(id) = model.frame_id(frame) else {
                return err(
                    frame_key,
                    format!("grip `{grip_name}`: no frame `{frame}` in `{}`", model.name),
                );
            };
            if let Some(other) = grips.iter().find(|g| g.frame == id) {
                return err(
                    frame_key,
                    format!(
                        "grip `{grip_name}`: frame `{frame}` is already grip `{}`'s",
                        other.name
                    ),
                );
            }
            rigid(&pose_key, pose)?;
            grips.push(GripSpec {
                name: grip_name,
                frame: id,
                frame_name: frame.clone(),
                grip_in_object: *pose,
                pad: None,
            });
        }
        if let Some(p) = self.pad {
            if grips.len() != 1 {
                return err(
                    key("pad"),
                    "a friction pad is a robot's only grip (pads on robots with several grips \
                     are not supported yet)",
                );
            }
            for &x in &p.size {
                limited(&key("pad.size"), &PAD_SIZE, "", x)?;
            }
            limited(&key("pad.thickness"), &PAD_THICKNESS, "", p.thickness)?;
            limited(&key("pad.mu"), &FRICTION, "", p.mu)?;
            limited(&key("pad.margin"), &FRICTION_MARGIN, "", p.margin)?;
            limited(&key("pad.cop_margin"), &COP_MARGIN, "", p.cop_margin)?;
            limited(
                &key("pad.min_normal_force"),
                &MIN_NORMAL_FORCE,
                "",
                p.min_normal_force,
            )?;
            grips[0].pad = Some(p);
        }
        let sized = |k: &str, v: &[f64]| {
            if v.len() == n {
                Ok(())
            } else {
                err(
                    key(k),
                    format!("{} entries, the model has {n} joints", v.len()),
                )
            }
        };
        let seed = match self.seed {
            Some(q) => {
                sized("q_seed", &q)?;
                all_finite(&key("q_seed"), &q)?;
                q
            }
            None => model
                .joints
                .iter()
                .map(|j| {
                    let (lo, hi) = (j.limits.lower, j.limits.upper);
                    if lo.is_finite() && hi.is_finite() {
                        0.5 * (lo + hi)
                    } else {
                        0.0f64.max(lo).min(hi)
                    }
                })
                .collect(),
        };
        let weights = match self.weights {
            Some(w) => {
                sized("weights", &w)?;
                for &x in &w {
                    limited(&key("weights"), &WEIGHT, "weight ", x)?;
                }
                w
            }
            None => vec![1.0; n],
        };
        let (mut tau_min, mut tau_max) = match self.bounds {
            Some((lo, hi)) => {
                sized("torque_bounds", &lo)?;
                sized("torque_bounds", &hi)?;
                if let Some(j) = (0..n).find(|&j| lo[j].is_nan() || hi[j].is_nan() || lo[j] > hi[j])
                {
                    return err(
                        key("torque_bounds"),
                        format!(
                            "joint `{}`: [{}, {}] is not an interval",
                            model.joints[j].name,
                            Num(lo[j]),
                            Num(hi[j])
                        ),
                    );
                }
                (lo, hi)
            }
            None => {
                let effort: Vec<f64> = model.joints.iter().map(|j| j.limits.effort).collect();
                (effort.iter().map(|e| -e).collect(), effort)
            }
        };
        if let Some(s) = self.effort_scale {
            let s = limited(&key("effort_scale"), &EFFORT_SCALE, "", s)?;
            for t in tau_min.iter_mut().chain(tau_max.iter_mut()) {
                *t *= s;
            }
        }
        let gain = |k: &str, g: Option<&Gain>, default: f64| -> Result<Vec<f64>, SpecError> {
            let v = match g {
                None => vec![default; n],
                Some(Gain::Scalar(x)) => vec![*x; n],
                Some(Gain::PerJoint(v)) => {
                    if v.len() != n {
                        return err(
                            key(k),
                            format!(
                                "{} entries, the model `{}` has {n} joints",
                                v.len(),
                                model.name
                            ),
                        );
                    }
                    v.clone()
                }
            };
            for &x in &v {
                limited(&key(k), &GAIN, "gain ", x)?;
            }
            Ok(v)
        };
        let kp = gain("kp", self.kp.as_ref().or(kp), DEFAULT_KP)?;
        let kd = gain("kd", self.kd.as_ref().or(kd), DEFAULT_KD)?;
        Ok(ArmSpec {
            name,
            urdf: self.urdf,
            locked,
            base: self.base,
            grips,
            seed,
            weights,
            tau_min,
            tau_max,
            kp,
            kd,
            model,
        })
    }
}

/// Everything a run needs, validated and with every default resolved (module docs).
#[derive(Clone, Debug)]
pub struct CellSpec {
    name: String,
    dt: f64,
    substeps: usize,
    pgs_iterations: usize,
    stabilization_iterations: usize,
    duration: f64,
    ticks: usize,
    gravity: Vector3<f64>,
    ground: Option<f64>,
    settle: f64,
    pre_roll: f64,
    slip_limit: f64,
    mesh_collision: MeshCollision,
    object: Object,
    arms: Vec<ArmSpec>,
    waypoints: Waypoints,
    method: LoadMethod,
    on_infeasible: OnInfeasible,
    contact_stiffness: Option<ContactStiffness>,
    torque_margin: f64,
    feedback: Feedback,
}

impl CellSpec {
    /// Scenario name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Control period = Rapier step (s).
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// Rapier substeps (solver iterations) per tick.
    pub fn substeps(&self) -> usize {
        self.substeps
    }

    /// Rapier's projected Gauss–Seidel iterations per substep (`num_internal_pgs_iterations`):
    /// the solver effort that converges the grasp constraints (README, "Solver effort").
    pub fn pgs_iterations(&self) -> usize {
        self.pgs_iterations
    }

    /// Iterations of Rapier's unbiased relax pass per substep
    /// (`num_internal_stabilization_iterations`): `DEFAULT_STABILIZATION_ITERATIONS` for
    /// welds, `DEFAULT_PAD_STABILIZATION_ITERATIONS` with friction pads, unless the scenario
    /// says.
    pub fn stabilization_iterations(&self) -> usize {
        self.stabilization_iterations
    }

    /// Seconds of static hold simulated before the clock starts, and not recorded: the arms
    /// hold the object at rest at the first waypoint with the planned static torques and the
    /// servo, so that at t = 0 the grasp constraints are already converged (the plan assumes an
    /// object held at rest). 0 starts from the exact planned state instead.
    pub fn pre_roll(&self) -> f64 {
        self.pre_roll
    }

    /// How mesh collision geometry becomes a shape in the world (convex hull by default).
    pub fn mesh_collision(&self) -> MeshCollision {
        self.mesh_collision
    }

    /// How far (m) a friction pad may slip over the object before the run stops with
    /// [`crate::records::RunStatus::Slip`] (default `DEFAULT_SLIP_LIMIT`, 0.5 mm; no effect without
    /// pads).
    pub fn slip_limit(&self) -> f64 {
        self.slip_limit
    }

    /// Pre-roll ticks: `round(pre_roll / dt)`.
    pub fn pre_roll_ticks(&self) -> usize {
        (self.pre_roll / self.dt).round() as usize
    }

    /// Simulated time (s).
    pub fn duration(&self) -> f64 {
        self.duration
    }

    /// Ticks of the run, `round(duration / dt)`, in `1..=MAX_TICKS`.
    pub fn ticks(&self) -> usize {
        self.ticks
    }

    /// Gravitational acceleration, world (m/s²).
    pub fn gravity(&self) -> &Vector3<f64> {
        &self.gravity
    }

    /// Height of the ground plane (m), if any.
    pub fn ground(&self) -> Option<f64> {
        self.ground
    }

    /// Seconds at the start excluded from the grip-wrench error figures (default 0: they cover
    /// the whole run).
    pub fn settle(&self) -> f64 {
        self.settle
    }

    /// The object (shape, mass, inertia).
    pub fn object(&self) -> &Object {
        &self.object
    }

    /// The arms, in the solver's robot order.
    pub fn arms(&self) -> &[ArmSpec] {
        &self.arms
    }

    /// Whether a grip is a friction pad (issue #16; then every grip is, see `run`).
    pub fn has_pads(&self) -> bool {
        self.arms
            .iter()
            .any(|a| a.grips().iter().any(|g| g.pad().is_some()))
    }

    /// The object's waypoints (object frame = centre of mass).
    pub fn waypoints(&self) -> &Waypoints {
        &self.waypoints
    }

    /// Load-distribution method.
    pub fn method(&self) -> LoadMethod {
        self.method
    }

    /// What to do at an infeasible tick.
    pub fn on_infeasible(&self) -> OnInfeasible {
        self.on_infeasible
    }

    /// Grasp stiffness for the stiffness-weighted internal-force definition, if given.
    pub fn contact_stiffness(&self) -> Option<ContactStiffness> {
        self.contact_stiffness
    }

    /// Fraction of every torque bound the plan leaves to the feedback (the solver sees
    /// `(1 − margin)·[τ_min, τ_max]`, the actuators saturate at `[τ_min, τ_max]`), in [0, 0.5).
    /// Without it a plan on its bound saturates the actuator on every tick the servo pushes
    /// outwards. Default [`DEFAULT_TORQUE_MARGIN`].
    pub fn torque_margin(&self) -> f64 {
        self.torque_margin
    }

    /// What the servo's torque may do to the grasp (default [`Feedback::Joint`], the whole
    /// servo). [`Feedback::External`] makes a friction carry's grip wrenches follow the plan
    /// (`two_arm_pad_carry`: 2.4 % → 0.25 %), but leaves the pads only friction against slip: a
    /// 1.8 g shake that the whole servo holds (slip 0.09 mm) slips past 0.5 mm without it
    /// (`docs/measurements/issue-12/pads_stop24.md`). So the default is the servo that holds.
    pub fn feedback(&self) -> Feedback {
        self.feedback
    }

    /// The same cell solved with `method`.
    pub fn with_method(mut self, method: LoadMethod) -> Self {
        self.method = method;
        self
    }

    /// The same cell run for exactly `ticks` ticks (`1..=MAX_TICKS`): the duration becomes
    /// `ticks · dt` (after the last waypoint the object holds still).
    pub fn with_ticks(mut self, ticks: usize) -> Result<Self, SpecError> {
        if !(1..=MAX_TICKS).contains(&ticks) {
            return err(
                "simulation.duration",
                format!("{ticks} ticks is outside 1..={MAX_TICKS}"),
            );
        }
        self.ticks = ticks;
        self.duration = ticks as f64 * self.dt;
        Ok(self)
    }

    /// The same cell cut to at most `ticks` ticks (≥ 1): the duration becomes
    /// `min(duration, ticks · dt)`.
    pub fn with_max_ticks(mut self, ticks: usize) -> Self {
        let ticks = ticks.max(1);
        if ticks < self.ticks {
            self.ticks = ticks;
            self.duration = self.duration.min(ticks as f64 * self.dt);
        }
        self
    }
}

/// Collects a cell; [`CellBuilder::build`] validates it into a [`CellSpec`]. Every setting not
/// given takes the default documented in [`crate::scenario`].
#[derive(Clone, Debug)]
pub struct CellBuilder {
    name: String,
    dt: Option<f64>,
    substeps: Option<i64>,
    pgs_iterations: Option<i64>,
    stabilization_iterations: Option<i64>,
    duration: Option<f64>,
    gravity: Option<Vector3<f64>>,
    ground: Option<f64>,
    settle: Option<f64>,
    pre_roll: Option<f64>,
    slip_limit: Option<f64>,
    mesh_collision: MeshCollision,
    shape: Geometry,
    mass: ObjectMass,
    arms: Vec<ArmBuilder>,
    waypoints: Vec<Waypoint>,
    method: LoadMethod,
    on_infeasible: OnInfeasible,
    contact_stiffness: Option<ContactStiffness>,
    torque_margin: Option<f64>,
    feedback: Option<Feedback>,
    kp: Option<Gain>,
    kd: Option<Gain>,
}

impl CellBuilder {
    /// A cell called `name` carrying a homogeneous object of `shape` and `mass`, with the
    /// ground plane at z = 0 and every other setting at its default.
    pub fn new(name: impl Into<String>, shape: Geometry, mass: ObjectMass) -> Self {
        Self {
            name: name.into(),
            dt: None,
            substeps: None,
            pgs_iterations: None,
            stabilization_iterations: None,
            duration: None,
            gravity: None,
            ground: Some(0.0),
            settle: None,
            pre_roll: None,
            slip_limit: None,
            mesh_collision: MeshCollision::ConvexHull,
            shape,
            mass,
            arms: Vec::new(),
            waypoints: Vec::new(),
            method: LoadMethod::Exact,
            on_infeasible: OnInfeasible::Stop,
            contact_stiffness: None,
            torque_margin: None,
            feedback: None,
            kp: None,
            kd: None,
        }
    }

    /// Control period = Rapier step (s).
    pub fn dt(mut self, dt: f64) -> Self {
        self.dt = Some(dt);
        self
    }

    /// Rapier substeps per tick.
    pub fn substeps(mut self, n: i64) -> Self {
        self.substeps = Some(n);
        self
    }

    /// Rapier PGS iterations per substep.
    pub fn pgs_iterations(mut self, n: i64) -> Self {
        self.pgs_iterations = Some(n);
        self
    }

    /// Rapier position-stabilisation iterations per substep.
    pub fn stabilization_iterations(mut self, n: i64) -> Self {
        self.stabilization_iterations = Some(n);
        self
    }

    /// How mesh collision geometry becomes a shape.
    pub fn mesh_collision(mut self, m: MeshCollision) -> Self {
        self.mesh_collision = m;
        self
    }

    /// Seconds of static hold before the clock starts.
    pub fn pre_roll(mut self, s: f64) -> Self {
        self.pre_roll = Some(s);
        self
    }

    /// A friction pad's slip limit (m).
    pub fn slip_limit(mut self, m: f64) -> Self {
        self.slip_limit = Some(m);
        self
    }

    /// Simulated time (s; default: the waypoints' span).
    pub fn duration(mut self, d: f64) -> Self {
        self.duration = Some(d);
        self
    }

    /// Gravitational acceleration, world (m/s²).
    pub fn gravity(mut self, g: Vector3<f64>) -> Self {
        self.gravity = Some(g);
        self
    }

    /// The ground plane's height (m), or none.
    pub fn ground(mut self, z: Option<f64>) -> Self {
        self.ground = z;
        self
    }

    /// Seconds excluded from the grip-wrench error figures.
    pub fn settle(mut self, s: f64) -> Self {
        self.settle = Some(s);
        self
    }

    /// Adds an arm (the solver's robot order is the order of the calls).
    pub fn arm(mut self, arm: ArmBuilder) -> Self {
        self.arms.push(arm);
        self
    }

    /// Adds a waypoint of the object.
    pub fn waypoint(mut self, w: Waypoint) -> Self {
        self.waypoints.push(w);
        self
    }

    /// Load-distribution method.
    pub fn method(mut self, m: LoadMethod) -> Self {
        self.method = m;
        self
    }

    /// What to do at an infeasible tick.
    pub fn on_infeasible(mut self, o: OnInfeasible) -> Self {
        self.on_infeasible = o;
        self
    }

    /// Grasp stiffness for the stiffness-weighted internal force.
    pub fn contact_stiffness(mut self, k: ContactStiffness) -> Self {
        self.contact_stiffness = Some(k);
        self
    }

    /// Fraction of each torque bound left to the feedback.
    pub fn torque_margin(mut self, m: f64) -> Self {
        self.torque_margin = Some(m);
        self
    }

    /// What the servo's torque may do to the grasp (default: see [`CellSpec::feedback`]).
    pub fn feedback(mut self, f: Feedback) -> Self {
        self.feedback = Some(f);
        self
    }

    /// Servo stiffness of every arm that does not set its own.
    pub fn kp(mut self, g: Gain) -> Self {
        self.kp = Some(g);
        self
    }

    /// Servo damping of every arm that does not set its own.
    pub fn kd(mut self, g: Gain) -> Self {
        self.kd = Some(g);
        self
    }

    /// Validates everything (module docs); the first error found, in the order of the
    /// scenario schema.
    pub fn build(self) -> Result<CellSpec, SpecError> {
        let name = self.name.trim().to_string();
        if name.is_empty() {
            return err("name", "must not be empty");
        }
        let dt = match self.dt {
            Some(v) => limited("simulation.dt", &DT, "", v)?,
            None => DEFAULT_DT,
        };
        let substeps = counted("simulation.substeps", &SUBSTEPS, self.substeps, 1)?;
        let pgs_iterations = counted(
            "simulation.pgs_iterations",
            &PGS_ITERATIONS,
            self.pgs_iterations,
            DEFAULT_PGS_ITERATIONS,
        )?;
        let gravity = match self.gravity {
            Some(g) => {
                all_finite("simulation.gravity", g.as_slice())?;
                if g.norm() > GRAVITY_NORM {
                    return err(
                        "simulation.gravity",
                        format!("|g| = {} m/s² exceeds {GRAVITY_NORM}", g.norm()),
                    );
                }
                g
            }
            None => Vector3::new(0.0, 0.0, -9.81),
        };
        let settle = match self.settle {
            Some(v) => limited("simulation.settle", &SETTLE, "", v)?,
            None => DEFAULT_SETTLE,
        };
        let pre_roll = match self.pre_roll {
            Some(v) => limited("simulation.pre_roll", &PRE_ROLL, "", v)?,
            None => DEFAULT_PRE_ROLL,
        };
        let slip_limit = match self.slip_limit {
            Some(v) => limited("simulation.slip_limit", &SLIP_LIMIT, "", v)?,
            None => DEFAULT_SLIP_LIMIT,
        };
        if let Some(z) = self.ground {
            all_finite("simulation.ground", &[z])?;
        }
        let object = self.object()?;

        if self.arms.is_empty() {
            return err("robot", "at least one [[robot]] is needed");
        }
        if self.arms.len() > MAX_ROBOTS {
            return err(
                "robot",
                format!(
                    "{} robots: at most {MAX_ROBOTS} are accepted",
                    self.arms.len()
                ),
            );
        }
        let mut arms: Vec<ArmSpec> = Vec::with_capacity(self.arms.len());
        for (i, a) in self.arms.into_iter().enumerate() {
            let prefix = format!("robot[{i}]");
            let arm = a.build_in(&prefix, self.kp.as_ref(), self.kd.as_ref())?;
            if arms.iter().any(|x| x.name == arm.name) {
                return err(
                    format!("{prefix}.name"),
                    format!("two robots are called `{}`", arm.name),
                );
            }
            arms.push(arm);
        }
        // Friction pads keep Rapier's relax pass (friction solved without the bias).
        let pads = arms
            .iter()
            .any(|a| a.grips().iter().any(|g| g.pad().is_some()));
        let stabilization_iterations = counted(
            "simulation.stabilization_iterations",
            &STABILIZATION_ITERATIONS,
            self.stabilization_iterations,
            if pads {
                DEFAULT_PAD_STABILIZATION_ITERATIONS
            } else {
                DEFAULT_STABILIZATION_ITERATIONS
            },
        )?;

        let waypoints = Waypoints::new(self.waypoints)?;
        // Two waypoints less than a tick apart cannot be told apart by the run.
        for (i, pair) in waypoints.windows(2).enumerate() {
            if pair[1].t - pair[0].t < dt {
                return err(
                    format!("waypoint[{}].t", i + 1),
                    format!(
                        "{} s after the previous waypoint, less than one tick (dt = {} s)",
                        Num(pair[1].t - pair[0].t),
                        Num(dt)
                    ),
                );
            }
        }
        let span_t = waypoints.span();
        let duration = match self.duration {
            Some(v) => limited("simulation.duration", &DURATION, "", v)?,
            None if span_t > 0.0 => span_t,
            None => {
                return err(
                    "simulation.duration",
                    "a single waypoint has no duration: give simulation.duration",
                );
            }
        };
        let ticks = (duration / dt).round();
        if ticks < 1.0 {
            return err(
                "simulation.duration",
                format!(
                    "{} s is shorter than one tick (dt = {} s)",
                    Num(duration),
                    Num(dt)
                ),
            );
        }
        if ticks > MAX_TICKS as f64 {
            return err(
                "simulation.duration",
                format!(
                    "{} ticks exceed the limit of {MAX_TICKS} (the plan and the records take \
                     about 2 kB a tick)",
                    Num(ticks)
                ),
            );
        }
        let contact_stiffness = match self.contact_stiffness {
            Some(k) if STIFFNESS.contains(k.force) && STIFFNESS.contains(k.moment) => Some(k),
            Some(_) => {
                return err(
                    "solver.contact_stiffness",
                    "both stiffnesses must be finite and > 0",
                );
            }
            None => None,
        };
        let torque_margin = match self.torque_margin {
            Some(v) => limited("controller.torque_margin", &TORQUE_MARGIN, "", v)?,
            None => DEFAULT_TORQUE_MARGIN,
        };
        let feedback = match self.feedback {
            Some(Feedback::External) => {
                if let Some(a) = arms.iter().find(|a| a.grips().len() > 1) {
                    return err(
                        "controller.feedback",
                        format!(
                            "`external` needs one grip per robot; robot `{}` has {}",
                            a.name(),
                            a.grips().len()
                        ),
                    );
                }
                Feedback::External
            }
            Some(f) => f,
            None => Feedback::Joint,
        };
        Ok(CellSpec {
            name,
            dt,
            substeps,
            pgs_iterations,
            stabilization_iterations,
            duration,
            ticks: ticks as usize,
            gravity,
            ground: self.ground,
            settle,
            pre_roll,
            slip_limit,
            mesh_collision: self.mesh_collision,
            object,
            arms,
            waypoints,
            method: self.method,
            on_infeasible: self.on_infeasible,
            contact_stiffness,
            torque_margin,
            feedback,
        })
    }

    fn object(&self) -> Result<Object, SpecError> {
        let sizes: &[f64] = match &self.shape {
            Geometry::Box { size } => size.as_slice(),
            Geometry::Cylinder { radius, length } => &[*radius, *length],
            Geometry::Sphere { radius } => &[*radius],
            Geometry::Mesh { .. } => {
                return err(
                    "object.shape",
                    "a mesh object is not supported (box, cylinder, sphere)",
                );
            }
        };
        all_finite("object.size", sizes)?;
        for &x in sizes {
            limited("object.size", &SIZE, "", x)?;
        }
        match self.mass {
            ObjectMass::Mass(m) => limited("object.mass", &MASS, "", m)?,
            ObjectMass::Density(d) => limited("object.density", &DENSITY, "", d)?,
        };
        let object =
            Object::new(self.shape.clone(), self.mass).or_else(|e| err("object", e.to_string()))?;
        if let ObjectMass::Density(_) = self.mass {
            limited(
                "object.density",
                &MASS,
                "the resulting mass ",
                object.mass(),
            )?;
        }
        Ok(object)
    }
}
