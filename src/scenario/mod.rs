//! Scenario files (TOML): a cell, an object, a trajectory, the controller and the solver, read
//! into one validated [`CellSpec`] with every default resolved. The first stage of the data flow
//! (scenario → plan → cell → solver → world → measurements → report).
//!
//! # Schema
//! Every key below is optional unless marked *required*; unknown keys are errors. Angles in
//! radians, rpy as in URDF (fixed X-Y-Z: `R = Rz(y) Ry(p) Rx(r)`), SI units, world z up.
//! ```toml
//! name = "two_ur5_lift_turn"    # required
//! package_dirs = ["../packages"] # directories package:// meshes are looked for in, relative to this file (default none; then ROS_PACKAGE_PATH, AMENT_PREFIX_PATH, CMAKE_PREFIX_PATH, the URDF's ancestors)
//! [simulation]
//! dt = 0.001                    # control period = Rapier step, s (default 0.001)
//! substeps = 1                  # Rapier substeps per tick (default 1)
//! pgs_iterations = 4            # Rapier PGS iterations per substep: converges the grasp welds (default 4)
//! stabilization_iterations = 0  # iterations of Rapier's unbiased relax pass per substep (default 0, 1 with friction pads; README "Solver effort")
//! pre_roll = 0.1                # s of static hold simulated, not recorded, before t = 0 (default 0.1)
//! mesh_collision = "convex_hull" # or "convex_decomposition": how collision meshes become shapes (default convex_hull)
//! duration = 2.0                # s (default: last waypoint time − first)
//! gravity = [0.0, 0.0, -9.81]   # m/s² (default)
//! settle = 0.0                  # s excluded from the grip-wrench error figures (default 0)
//! ground = true                 # a ground plane at z = 0 whose contacts are reported (default)
//! [object]                      # required
//! shape = "box"                 # required: box | cylinder | sphere
//! size = [0.3, 0.2, 0.2]        # required. box: full extents; cylinder: [radius, length] along z; sphere: [radius]
//! mass = 3.0                    # kg, or density = 700.0 (kg/m³): exactly one of the two
//! [[robot]]                     # required, one or more
//! name = "left"                 # required, unique
//! urdf = "../urdf/ur5.urdf"     # required, relative to this file
//! base = { xyz = [-0.6, 0.0, 0.0], rpy = [0.0, 0.0, 0.0] }   # world ← base (default identity)
//! grip_frame = "tool0"          # required: a frame (link or joint) of the URDF
//! grip = { xyz = [-0.15, 0.0, 0.0], rpy = [0.0, 1.5707963, 0.0] }  # required: grip frame pose in the object frame
//! q_seed = [0.0, -1.2, 1.5, -0.3, 1.57, 0.0]  # IK seed at t = 0 (picks the elbow branch; default: joint range midpoints)
//! lock = { panda_finger_joint1 = 0.0 }        # joints frozen at a value (default none)
//! weights = [1.0, 1.0, 1.0, 1.0, 1.0, 1.0]    # Q_i diagonal, Choi–Lee eq. 8 (default all 1)
//! effort_scale = 1.0                          # scales the URDF effort limits (default 1)
//! kp = 200.0                    # per-robot override of [controller] (scalar or one per joint)
//! kd = 5.0
//! package_dirs = ["../my_robot"] # this robot's package directories, searched before the top-level ones
//! pad = { size = [0.08, 0.08], mu = 0.8, margin = 0.25, cop_margin = 0.1, min_normal_force = 5.0 }  # a friction pad instead of a weld (README "Scenario files")
//! [[waypoint]]                  # required, one or more, strictly increasing t
//! t = 0.0                       # s
//! xyz = [0.0, 0.0, 0.5]         # object centre of mass, world, m
//! rpy = [0.0, 0.0, 0.0]         # object orientation (default 0)
//! [controller]
//! kp = 200.0                    # N·m/rad, scalar or one per joint (default 200)
//! kd = 5.0                      # N·m·s/rad (default 5)
//! torque_margin = 0.05          # fraction of each torque bound the plan leaves to the feedback (default 0.05)
//! feedback = "joint"            # joint (the whole servo, default) | external (the servo less its internal part, `Feedback`)
//! [solver]
//! method = "exact"              # exact | clarabel-reduced | clarabel-full | pseudo-inverse
//! on_infeasible = "stop"        # stop | pseudo-inverse
//! contact_stiffness = [1.0e5, 1.0e3]  # N/m, N·m/rad per grasp: adds the stiffness-weighted internal force
//! ```
//! Errors ([`ScenarioError`]) name the file, the key and its line.
//!
//! The same cell can be described in code with a [`CellBuilder`] and [`ArmBuilder`]s: both
//! front-ends end in [`CellBuilder::build`], which validates once (what it guarantees is listed on [`CellSpec`]); a
//! [`SpecError`] names the key as the file would.

mod file;
mod spec;

pub use file::{
    DEFAULT_SCENARIO, EMBEDDED_URDFS, ScenarioError, UrdfSource, embedded_urdf, load_default,
    load_file, load_str,
};
pub use spec::{
    ArmBuilder, ArmSpec, CellBuilder, CellSpec, ContactStiffness, DEFAULT_DT, DEFAULT_KD,
    DEFAULT_KP, DEFAULT_PGS_ITERATIONS, DEFAULT_PRE_ROLL, DEFAULT_SETTLE, DEFAULT_TORQUE_MARGIN,
    Feedback, Gain, GripSpec, Limit, MAX_TICKS, OnInfeasible, PadGrasp, SpecError, Waypoint,
    Waypoints,
};
