//! The simulated cell: fixed-base URDF arms as Rapier multibodies, one free object, and fixed
//! impulse joints for the grasps (Rapier refuses a multibody joint that closes a loop).
//!
//! # Frames and units
//! * **World frame**: z up, SI units (m, kg, s, rad, N, N·m). Every pose, twist and wrench this
//!   module returns is in world axes unless its doc says otherwise.
//! * **Robot base frame**: the URDF root link, placed in the world by the robot's `base`
//!   (`x_world = R_base x_base + t_base`). Rapier body `i` of a robot carries the frame of model
//!   joint `i` (the URDF child link frame at `q_i = 0`), so the model's inertias and collision
//!   placements are used as they are.
//! * **Joint coordinates**: model joint order; rad or m; the Rapier multibody joint of model
//!   joint `i` has its single free axis along the model's joint axis, so Rapier's coordinate is
//!   the model's `q_i` (same sign, same zero).
//! * **Grip wrench** `F_i = [f; m]`: what robot `i` applies **on the object**, world axes, moment
//!   about the grasp point (the solver's convention, Choi–Lee eq. 1–3). The grasp joint holds
//!   the link's grip frame and its grasp pose on the object together to a few µm
//!   ([`GraspMeasurement::closure_distance`]); Rapier's impulse moment is about the object-side
//!   frame, and that is the point used.
//!
//! # One tick ([`World::step`])
//! 1. the commanded joint torques become body torque pairs (`+τ a` on the child link, `−τ a` on
//!    the parent, `a` the joint axis in world axes; prismatic joints: a force pair at one point);
//! 2. the joint servo (if set) is Rapier's implicit joint spring and damper on each DoF,
//!    `τ_fb = k_p (q_ref − q⁺) + k_d (q̇_ref − q̇⁺)`, backward Euler, stable for any gain;
//! 3. Rapier steps (`dt`, `substeps` solver iterations);
//! 4. the measurements are read: joint state, object state, both estimates of every grip
//!    wrench, grasp closure errors, contacts, and the divergence checks.

use std::collections::HashMap;

use loadshare_dynamics::{
    Data, FrameId, Geometry, JointType, Model, Placement, RIGID_TOLERANCE, ReferenceFrame,
    forward_kinematics, frame_jacobian, frame_placement, log3, rnea,
};
use nalgebra::{DMatrix, DVector, Matrix3, Matrix6, Vector3, Vector6};
use rapier3d_f64::prelude::{
    BroadPhaseBvh, CCDSolver, ColliderBuilder, ColliderHandle, ColliderSet, FixedJointBuilder,
    GenericJointBuilder, ImpulseJointHandle, ImpulseJointSet, IntegrationParameters, IslandManager,
    JointAxesMask, MassProperties, MultibodyIndex, MultibodyJointSet, NarrowPhase, PhysicsPipeline,
    RigidBodyBuilder, RigidBodyHandle, RigidBodySet, SoftBodySet,
};

use crate::convert::{
    from_glam, matrix_to_glam, pose_from_glam, pose_to_glam, quaternion_from_glam,
    rotation_to_glam, to_glam,
};
use crate::error::WorldError;
use crate::object::{Object, ObjectShape};

/// Simulation settings. All fields have documented defaults ([`WorldSettings::default`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WorldSettings {
    /// Control period = Rapier step (s). Default 1 ms.
    pub dt: f64,
    /// Rapier solver iterations (substeps) per step. Default 1.
    pub substeps: usize,
    /// Gravitational acceleration, world (m/s²). Default `(0, 0, −9.81)`.
    pub gravity: Vector3<f64>,
    /// Height of a ground plane `z = ground` (m), or none. Default `Some(0.0)`. Contacts with it
    /// are reported.
    pub ground: Option<f64>,
    /// A grasp whose position error (m) or angle error (rad) exceeds this is "opened": the step
    /// fails with [`WorldError::GraspOpened`]. Default 0.01 (1 cm, 10 mrad).
    pub grasp_tolerance: f64,
    /// A joint faster than this factor times its URDF velocity limit fails the step with
    /// [`WorldError::Overspeed`] (joints without a limit use 100 rad/s or m/s). Default 2.
    pub overspeed_factor: f64,
    /// Tolerance (m and rad) of the t = 0 grasp-closure check. Default 1e-6.
    pub closure_tolerance: f64,
}

impl Default for WorldSettings {
    fn default() -> Self {
        Self {
            dt: 1e-3,
            substeps: 1,
            gravity: Vector3::new(0.0, 0.0, -9.81),
            ground: Some(0.0),
            grasp_tolerance: 0.01,
            overspeed_factor: 2.0,
            closure_tolerance: 1e-6,
        }
    }
}

/// Speed used for joints whose URDF gives no velocity limit (rad/s or m/s).
const DEFAULT_SPEED_LIMIT: f64 = 100.0;

/// What a collider belongs to, for contact reports.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub enum Body {
    /// A link of a robot (URDF link name).
    Link {
        /// Robot name.
        robot: String,
        /// URDF link name.
        link: String,
    },
    /// The carried object.
    Object,
    /// The ground plane.
    Ground,
}

impl std::fmt::Display for Body {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Body::Link { robot, link } => write!(f, "robot `{robot}` link `{link}`"),
            Body::Object => write!(f, "the object"),
            Body::Ground => write!(f, "the ground"),
        }
    }
}

/// A contact that is not part of the modelled closed chain (arm–arm, arm–object away from the
/// grip, anything–ground). Rapier resolves it physically; the world reports it.
#[derive(Clone, Debug, PartialEq)]
pub struct Contact {
    /// One body.
    pub a: Body,
    /// The other.
    pub b: Body,
    /// Penetration depth of the deepest point (m, ≥ 0: touching or overlapping).
    pub depth: f64,
}

/// One robot to put in the world.
#[derive(Clone, Debug)]
pub struct RobotSpec {
    /// Name used in every error and report.
    pub name: String,
    /// The model (locked joints already removed, see `Model::reduced`).
    pub model: Model,
    /// World ← base placement.
    pub base: Placement,
    /// Initial joint positions (model order, rad or m).
    pub q0: Vec<f64>,
}

/// One grasp: robot `robot`'s frame `frame` held at `grip_in_object` (the grip frame's pose in
/// the object frame) by a fixed joint.
#[derive(Clone, Debug)]
pub struct GraspSpec {
    /// Robot index (order of [`WorldBuilder::robot`]).
    pub robot: usize,
    /// Frame name of the robot's model.
    pub frame: String,
    /// Grip frame pose in the object frame.
    pub grip_in_object: Placement,
}

/// Collects the robots, the object and the grasps; [`WorldBuilder::build`] makes the
/// [`World`].
#[derive(Clone, Debug, Default)]
pub struct WorldBuilder {
    settings: WorldSettings,
    robots: Vec<RobotSpec>,
    object: Option<(Object, Placement)>,
    grasps: Vec<GraspSpec>,
}

impl WorldBuilder {
    /// A builder with these settings.
    pub fn new(settings: WorldSettings) -> Self {
        Self {
            settings,
            ..Self::default()
        }
    }

    /// Adds a robot; returns its index.
    pub fn robot(&mut self, spec: RobotSpec) -> usize {
        self.robots.push(spec);
        self.robots.len() - 1
    }

    /// Sets the object and its initial pose (object frame = centre of mass, in the world).
    pub fn object(&mut self, object: Object, pose: Placement) -> &mut Self {
        self.object = Some((object, pose));
        self
    }

    /// Adds a grasp; returns its index.
    pub fn grasp(&mut self, spec: GraspSpec) -> usize {
        self.grasps.push(spec);
        self.grasps.len() - 1
    }

    /// Builds the Rapier world: bodies, multibodies, colliders, grasp joints; runs a zero-length
    /// step (Rapier fixes the multibody roots and merges mass properties then); zeroes Rapier's
    /// default joint damping; checks that every grasp is closed and that nothing overlaps.
    pub fn build(self) -> Result<World, WorldError> {
        World::build(self)
    }
}

/// A robot in the world.
#[derive(Clone, Debug)]
struct SimRobot {
    name: String,
    model: Model,
    data: Data,
    base: Placement,
    /// Rapier body of each model joint (joint frame = body frame).
    bodies: Vec<RigidBodyHandle>,
    base_body: RigidBodyHandle,
    multibody: MultibodyIndex,
    /// Multibody link id of each joint.
    links: Vec<usize>,
    /// Generalised-coordinate index of each joint in the multibody.
    dofs: Vec<usize>,
    /// Rapier spatial axis of each joint's free DoF (0 = linear x, 3 = angular x).
    axes: Vec<usize>,
    /// Speed limit used by the overspeed check (rad/s or m/s).
    speed_limit: Vec<f64>,
    // Commands.
    tau_cmd: Vec<f64>,
    kp: Vec<f64>,
    kd: Vec<f64>,
    q_ref: Vec<f64>,
    qd_ref: Vec<f64>,
    // State (after the last step) and the state before it.
    q: Vec<f64>,
    qd: Vec<f64>,
    q_prev: Vec<f64>,
    qd_prev: Vec<f64>,
    // What was applied over the last step.
    tau_servo: Vec<f64>,
    tau_applied: Vec<f64>,
    // Buffers of the arm-dynamics wrench estimate.
    qdd_buf: Vec<f64>,
    rhs_buf: DVector<f64>,
}

/// A grasp in the world.
#[derive(Clone, Debug)]
struct SimGrasp {
    robot: usize,
    frame: FrameId,
    joint: ImpulseJointHandle,
    /// Grip frame in the carrying joint frame (= link body frame).
    frame_in_body: Placement,
    grip_in_object: Placement,
    measurement: GraspMeasurement,
}

/// What the world measures at one grasp after a step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GraspMeasurement {
    /// The grip wrench from the grasp joint's constraint impulse: robot on object, world axes,
    /// moment about the grasp point on the object, `[f (N); m (N·m)]`.
    pub wrench_joint: Vector6<f64>,
    /// The same wrench from the arm's own dynamics: `J_iᵀ F_i = τ_applied − (D q̈ + H + G)`
    /// with `q̈ = (q̇⁺ − q̇⁻)/dt` from the simulated velocities, solved in least squares
    /// (`F = (J Jᵀ)⁻¹ J b`) for redundant arms.
    pub wrench_dynamics: Vector6<f64>,
    /// Distance between the grip frame origin on the link and its grasp point on the object (m).
    pub closure_distance: f64,
    /// Angle between the two frames (rad).
    pub closure_angle: f64,
}

impl GraspMeasurement {
    fn zero() -> Self {
        Self {
            wrench_joint: Vector6::zeros(),
            wrench_dynamics: Vector6::zeros(),
            closure_distance: 0.0,
            closure_angle: 0.0,
        }
    }
}

/// The object's state: pose of the object frame (centre of mass), world; velocities of the
/// centre of mass, world axes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ObjectMeasurement {
    /// Position of the centre of mass (m).
    pub position: Vector3<f64>,
    /// Orientation object → world.
    pub rotation: Matrix3<f64>,
    /// Orientation as a unit quaternion `[w, x, y, z]`.
    pub quaternion: [f64; 4],
    /// Linear velocity of the centre of mass (m/s).
    pub velocity: Vector3<f64>,
    /// Angular velocity (rad/s).
    pub angular_velocity: Vector3<f64>,
}

/// The simulated cell (module docs). Explicit Rapier sets and one pipeline, no global state.
pub struct World {
    settings: WorldSettings,
    params: IntegrationParameters,
    pipeline: PhysicsPipeline,
    islands: IslandManager,
    broad_phase: BroadPhaseBvh,
    narrow_phase: NarrowPhase,
    bodies: RigidBodySet,
    colliders: ColliderSet,
    impulse_joints: ImpulseJointSet,
    multibody_joints: MultibodyJointSet,
    soft_bodies: SoftBodySet,
    ccd: CCDSolver,
    robots: Vec<SimRobot>,
    object: Option<(Object, RigidBodyHandle)>,
    grasps: Vec<SimGrasp>,
    owners: HashMap<ColliderHandle, Body>,
    contacts: Vec<Contact>,
    diagnostics: Vec<String>,
    tick: u64,
    time: f64,
}

impl std::fmt::Debug for World {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("World")
            .field("settings", &self.settings)
            .field("robots", &self.robots.len())
            .field("grasps", &self.grasps.len())
            .field("tick", &self.tick)
            .finish_non_exhaustive()
    }
}

fn check_settings(s: &WorldSettings) -> Result<(), WorldError> {
    if !(s.dt.is_finite() && s.dt > 0.0) {
        return Err(WorldError::InvalidSettings(format!(
            "dt = {} s must be finite and > 0",
            s.dt
        )));
    }
    if s.substeps == 0 || s.substeps > 1000 {
        return Err(WorldError::InvalidSettings(format!(
            "substeps = {} must be in 1..=1000",
            s.substeps
        )));
    }
    if !s.gravity.iter().all(|g| g.is_finite()) {
        return Err(WorldError::InvalidSettings("gravity must be finite".into()));
    }
    for (what, v) in [
        ("grasp_tolerance", s.grasp_tolerance),
        ("overspeed_factor", s.overspeed_factor),
        ("closure_tolerance", s.closure_tolerance),
    ] {
        if v.is_nan() || v <= 0.0 {
            return Err(WorldError::InvalidSettings(format!(
                "{what} = {v} must be > 0"
            )));
        }
    }
    if let Some(z) = s.ground
        && !z.is_finite()
    {
        return Err(WorldError::InvalidSettings(
            "ground height must be finite".into(),
        ));
    }
    Ok(())
}

fn check_base(name: &str, base: &Placement) -> Result<(), WorldError> {
    if base.rigid_deviation() <= RIGID_TOLERANCE {
        Ok(())
    } else {
        Err(WorldError::InvalidBase {
            robot: name.to_string(),
        })
    }
}

/// The pose of a collider (shape frame) relative to its body: URDF cylinders run along z,
/// parry's along y, so they are turned by +π/2 about x (which takes y onto z).
fn shape_pose(placement: &Placement, geometry_is_cylinder: bool) -> Placement {
    if geometry_is_cylinder {
        let rx =
            nalgebra::Rotation3::from_axis_angle(&Vector3::x_axis(), std::f64::consts::FRAC_PI_2);
        Placement {
            rotation: placement.rotation * rx.into_inner(),
            translation: placement.translation,
        }
    } else {
        *placement
    }
}

/// A dynamic body at `pose` with mass `mass` (kg), centre of mass `com` (m, body frame) and
/// rotational inertia `inertia` about it (kg·m², body axes); it never sleeps (a sleeping body
/// would stop reporting its state).
fn dynamic_body(
    bodies: &mut RigidBodySet,
    pose: &Placement,
    mass: f64,
    com: &Vector3<f64>,
    inertia: &Matrix3<f64>,
) -> RigidBodyHandle {
    let props = MassProperties::with_inertia_matrix(to_glam(com), mass, matrix_to_glam(inertia));
    bodies.insert(
        RigidBodyBuilder::dynamic()
            .pose(pose_to_glam(pose))
            .additional_mass_properties(props)
            .can_sleep(false)
            .build(),
    )
}

/// Position and angle between two world placements (m, rad).
fn closure_error(a: &Placement, b: &Placement) -> (f64, f64) {
    let d = (a.translation - b.translation).norm();
    let angle = log3(&(a.rotation.transpose() * b.rotation)).norm();
    (d, angle)
}

impl World {
    fn build(b: WorldBuilder) -> Result<World, WorldError> {
        let WorldBuilder {
            settings,
            robots: specs,
            object,
            grasps: grasp_specs,
        } = b;
        check_settings(&settings)?;
        let mut bodies = RigidBodySet::new();
        let mut colliders = ColliderSet::new();
        let mut impulse_joints = ImpulseJointSet::new();
        let mut multibody_joints = MultibodyJointSet::new();
        let mut owners = HashMap::new();
        let mut diagnostics = Vec::new();

        if let Some(z) = settings.ground {
            let ground = bodies.insert(
                RigidBodyBuilder::fixed()
                    .translation(to_glam(&Vector3::new(0.0, 0.0, z)))
                    .build(),
            );
            let c = colliders.insert_with_parent(
                ColliderBuilder::halfspace(rapier3d_f64::na::Unit::new_unchecked(to_glam(
                    &Vector3::z(),
                )))
                .density(0.0),
                ground,
                &mut bodies,
            );
            owners.insert(c, Body::Ground);
        }

        let mut robots = Vec::with_capacity(specs.len());
        for spec in specs {
            if robots.iter().any(|r: &SimRobot| r.name == spec.name) {
                return Err(WorldError::DuplicateRobot { robot: spec.name });
            }
            robots.push(Self::add_robot(
                spec,
                &mut bodies,
                &mut colliders,
                &mut multibody_joints,
                &mut owners,
                &mut diagnostics,
            )?);
        }

        let object = match object {
            Some((object, pose)) => {
                if !pose
                    .translation
                    .iter()
                    .chain(pose.rotation.iter())
                    .all(|x| x.is_finite())
                {
                    return Err(WorldError::InvalidObject("pose is not finite".into()));
                }
                let h = dynamic_body(
                    &mut bodies,
                    &pose,
                    object.mass(),
                    &Vector3::zeros(),
                    object.inertia(),
                );
                let builder = match *object.shape() {
                    ObjectShape::Box { size } => {
                        ColliderBuilder::cuboid(size.x / 2.0, size.y / 2.0, size.z / 2.0)
                    }
                    ObjectShape::Cylinder { radius, length } => {
                        ColliderBuilder::cylinder(length / 2.0, radius)
                            .position(pose_to_glam(&shape_pose(&Placement::identity(), true)))
                    }
                    ObjectShape::Sphere { radius } => ColliderBuilder::ball(radius),
                };
                let c = colliders.insert_with_parent(builder.density(0.0), h, &mut bodies);
                owners.insert(c, Body::Object);
                Some((object, h))
            }
            None => None,
        };

        let mut grasps = Vec::with_capacity(grasp_specs.len());
        for g in grasp_specs {
            let Some((_, object_body)) = object else {
                return Err(WorldError::NoObject);
            };
            let count = robots.len();
            let robot = robots.get(g.robot).ok_or(WorldError::RobotIndex {
                index: g.robot,
                count,
            })?;
            let frame = robot
                .model
                .frame_id(&g.frame)
                .ok_or_else(|| WorldError::UnknownFrame {
                    robot: robot.name.clone(),
                    frame: g.frame.clone(),
                    model: robot.model.name.clone(),
                })?;
            let f = &robot.model.frames[frame];
            // A grip frame welded to the fixed base would make a fixed–fixed joint, whose
            // impulses are not the wrench's components (and which cannot move the object).
            let Some(carrier) = f.parent_joint else {
                return Err(WorldError::GripOnBase {
                    robot: robot.name.clone(),
                    frame: g.frame.clone(),
                });
            };
            let body1 = robot.bodies[carrier];
            let frame_in_body = f.placement;
            // Body 1 = the arm's link, body 2 = the object: with a multibody link on one side
            // the impulses are the wrench components (module docs of `GraspMeasurement`).
            let joint = FixedJointBuilder::new()
                .local_frame1(pose_to_glam(&frame_in_body))
                .local_frame2(pose_to_glam(&g.grip_in_object))
                .contacts_enabled(false);
            let handle = impulse_joints.insert(body1, object_body, joint, true);
            grasps.push(SimGrasp {
                robot: g.robot,
                frame,
                joint: handle,
                frame_in_body,
                grip_in_object: g.grip_in_object,
                measurement: GraspMeasurement::zero(),
            });
        }

        let mut params = IntegrationParameters {
            dt: settings.dt,
            num_solver_iterations: settings.substeps,
            ..IntegrationParameters::default()
        };
        let mut world = World {
            settings,
            params,
            pipeline: PhysicsPipeline::new(),
            islands: IslandManager::new(),
            broad_phase: BroadPhaseBvh::new(),
            narrow_phase: NarrowPhase::new(),
            bodies,
            colliders,
            impulse_joints,
            multibody_joints,
            soft_bodies: SoftBodySet::new(),
            ccd: CCDSolver::new(),
            robots,
            object,
            grasps,
            owners,
            contacts: Vec::new(),
            diagnostics,
            tick: 0,
            time: 0.0,
        };

        // The zero-length step: Rapier sees the fixed bases (the multibody roots count as free
        // joints until then) and merges the mass properties.
        params.dt = 0.0;
        world.params = params;
        world.raw_step();
        world.params.dt = settings.dt;
        for r in 0..world.robots.len() {
            world.finish_robot(r)?;
        }
        world.update_contacts();
        if let Some(c) = world.contacts.first() {
            return Err(WorldError::InitialOverlap {
                a: c.a.to_string(),
                b: c.b.to_string(),
                depth: c.depth,
            });
        }
        for g in 0..world.grasps.len() {
            let (d, a) = world.grasp_closure(g);
            let tol = world.settings.closure_tolerance;
            if !(d <= tol && a <= tol) {
                let gr = &world.grasps[g];
                let robot = &world.robots[gr.robot];
                return Err(WorldError::GraspNotClosed {
                    robot: robot.name.clone(),
                    frame: robot.model.frames[gr.frame].name.clone(),
                    distance: d,
                    angle: a,
                    tolerance: tol,
                });
            }
            world.grasps[g].measurement.closure_distance = d;
            world.grasps[g].measurement.closure_angle = a;
        }
        Ok(world)
    }

    #[allow(clippy::too_many_arguments)]
    fn add_robot(
        spec: RobotSpec,
        bodies: &mut RigidBodySet,
        colliders: &mut ColliderSet,
        multibody_joints: &mut MultibodyJointSet,
        owners: &mut HashMap<ColliderHandle, Body>,
        diagnostics: &mut Vec<String>,
    ) -> Result<SimRobot, WorldError> {
        let RobotSpec {
            name,
            model,
            base,
            q0,
        } = spec;
        check_base(&name, &base)?;
        let n = model.nv();
        if n == 0 {
            return Err(WorldError::NoJoints { robot: name });
        }
        if q0.len() != n {
            return Err(WorldError::Length {
                robot: name,
                argument: "q0",
                expected: n,
                got: q0.len(),
            });
        }
        for (k, &v) in q0.iter().enumerate() {
            if !v.is_finite() {
                return Err(WorldError::BadValue {
                    robot: name.clone(),
                    joint: model.joints[k].name.clone(),
                    argument: "q0",
                    value: v,
                });
            }
        }
        // A joint whose whole subtree has no mass makes Rapier's mass matrix singular.
        for (i, j) in model.joints.iter().enumerate() {
            let subtree_mass: f64 = (i..model.subtree_end[i])
                .map(|k| model.bodies[k].mass)
                .sum();
            let subtree_inertia: f64 = (i..model.subtree_end[i])
                .map(|k| model.bodies[k].inertia.trace())
                .sum();
            // NaN masses are rejected by the loader; `<= 0` is "no mass".
            let massless = match j.joint_type {
                JointType::Prismatic => subtree_mass <= 0.0,
                _ => subtree_mass <= 0.0 && subtree_inertia <= 0.0,
            };
            if massless {
                return Err(WorldError::Massless {
                    robot: name,
                    joint: j.name.clone(),
                });
            }
        }
        let base_body = bodies.insert(RigidBodyBuilder::fixed().pose(pose_to_glam(&base)).build());
        let mut data = Data::new(&model);
        // Initial body poses from our own forward kinematics (Rapier's multibody FK replaces
        // them at the first step; these only keep the broad phase sensible).
        forward_kinematics(&model, &mut data, &q0).map_err(|_| WorldError::Length {
            robot: name.clone(),
            argument: "q0",
            expected: n,
            got: q0.len(),
        })?;
        let mut handles = Vec::with_capacity(n);
        for (i, joint) in model.joints.iter().enumerate() {
            let b = &model.bodies[i];
            let pose = base.compose(&data.world_from_joint[i]);
            let h = dynamic_body(bodies, &pose, b.mass, &b.com, &b.inertia);
            handles.push(h);
            let parent = match joint.parent {
                Some(p) => handles[p],
                None => base_body,
            };
            // Rapier's free axis is the joint frames' x axis: turn x onto the model axis on
            // both sides, so body_to_parent = P · R_a · Rot_x(q) · R_aᵀ = P · Rot(axis, q).
            let axis = joint.axis.vector();
            let align = nalgebra::Rotation3::rotation_between(&Vector3::x(), &axis)
                .unwrap_or_else(|| {
                    // axis = −x: any half turn about an axis orthogonal to x.
                    nalgebra::Rotation3::from_axis_angle(&Vector3::z_axis(), std::f64::consts::PI)
                })
                .into_inner();
            let frame1 = Placement {
                rotation: joint.placement.rotation * align,
                translation: joint.placement.translation,
            };
            let frame2 = Placement {
                rotation: align,
                translation: Vector3::zeros(),
            };
            let locked = match joint.joint_type {
                JointType::Prismatic => JointAxesMask::LOCKED_PRISMATIC_AXES,
                JointType::Revolute | JointType::Continuous => JointAxesMask::LOCKED_REVOLUTE_AXES,
            };
            let generic = GenericJointBuilder::new(locked)
                .local_frame1(pose_to_glam(&frame1))
                .local_frame2(pose_to_glam(&frame2))
                .contacts_enabled(false)
                .build();
            multibody_joints
                .insert(parent, h, generic, true)
                .ok_or_else(|| WorldError::Multibody {
                    robot: name.clone(),
                    what: "Rapier did not keep the arm as one multibody",
                })?;
        }
        // Colliders from the URDF collision geometry, in the carrying joint's frame.
        for c in &model.collisions {
            let parent = match c.parent_joint {
                Some(i) => handles[i],
                None => base_body,
            };
            let (builder, cylinder) = match &c.geometry {
                Geometry::Box { size } => (
                    ColliderBuilder::cuboid(size.x / 2.0, size.y / 2.0, size.z / 2.0),
                    false,
                ),
                Geometry::Cylinder { radius, length } => {
                    (ColliderBuilder::cylinder(length / 2.0, *radius), true)
                }
                Geometry::Sphere { radius } => (ColliderBuilder::ball(*radius), false),
                Geometry::Mesh {
                    filename,
                    scale,
                    resolved,
                } => {
                    let is_stl = resolved.as_ref().is_some_and(|p| {
                        p.extension()
                            .and_then(|e| e.to_str())
                            .is_some_and(|e| e.eq_ignore_ascii_case("stl"))
                    });
                    let hull = match resolved {
                        Some(path) if is_stl => {
                            crate::mesh::stl_vertices(path, scale).and_then(|v| {
                                let points: Vec<_> = v.iter().map(to_glam).collect();
                                ColliderBuilder::convex_hull(&points)
                                    .ok_or_else(|| "no convex hull (flat or degenerate)".into())
                            })
                        }
                        Some(_) => Err("only STL meshes are read (box, cylinder, sphere and STL \
                             are simulated)"
                            .into()),
                        None => Err("not found on disk".into()),
                    };
                    match hull {
                        Ok(b) => (b, false),
                        Err(why) => {
                            diagnostics.push(format!(
                                "robot `{name}`, link `{}`: mesh collision geometry `{filename}` \
                                 is skipped ({why}); its contacts are not reported",
                                c.link
                            ));
                            continue;
                        }
                    }
                }
            };
            let pose = shape_pose(&c.placement, cylinder);
            let h = colliders.insert_with_parent(
                builder.position(pose_to_glam(&pose)).density(0.0),
                parent,
                bodies,
            );
            owners.insert(
                h,
                Body::Link {
                    robot: name.clone(),
                    link: c.link.clone(),
                },
            );
        }
        let link = multibody_joints
            .rigid_body_link(base_body)
            .copied()
            .ok_or_else(|| WorldError::Multibody {
                robot: name.clone(),
                what: "Rapier did not keep the arm as one multibody",
            });
        let multibody = link?.multibody;
        // No contacts between links of one arm (base included), from the very first step:
        // a pair the narrow phase has already seen is not re-filtered.
        if let Some(mb) = multibody_joints.get_multibody_mut(multibody) {
            mb.set_self_contacts_enabled(false);
        }
        let speed_limit = model
            .joints
            .iter()
            .map(|j| {
                if j.limits.velocity.is_finite() {
                    j.limits.velocity
                } else {
                    DEFAULT_SPEED_LIMIT
                }
            })
            .collect();
        let axes = model
            .joints
            .iter()
            .map(|j| match j.joint_type {
                JointType::Prismatic => 0,
                _ => 3,
            })
            .collect();
        Ok(SimRobot {
            name,
            data,
            base,
            bodies: handles,
            base_body,
            multibody,
            links: vec![0; n],
            dofs: vec![0; n],
            axes,
            speed_limit,
            tau_cmd: vec![0.0; n],
            kp: vec![0.0; n],
            kd: vec![0.0; n],
            q_ref: q0.clone(),
            qd_ref: vec![0.0; n],
            q: q0.clone(),
            qd: vec![0.0; n],
            q_prev: q0.clone(),
            qd_prev: vec![0.0; n],
            tau_servo: vec![0.0; n],
            tau_applied: vec![0.0; n],
            qdd_buf: vec![0.0; n],
            rhs_buf: DVector::zeros(n),
            model,
        })
    }

    /// After the zero-length step: read link and DoF indices, set q0, zero the default damping.
    fn finish_robot(&mut self, r: usize) -> Result<(), WorldError> {
        let robot = &mut self.robots[r];
        if robot.model.nv() == 0 {
            return Ok(());
        }
        for i in 0..robot.model.nv() {
            let link = self
                .multibody_joints
                .rigid_body_link(robot.bodies[i])
                .copied()
                .ok_or_else(|| WorldError::Multibody {
                    robot: robot.name.clone(),
                    what: "Rapier did not keep the arm as one multibody",
                })?;
            robot.links[i] = link.id;
        }
        let mb = self
            .multibody_joints
            .get_multibody_mut(robot.multibody)
            .ok_or_else(|| WorldError::Multibody {
                robot: robot.name.clone(),
                what: "Rapier did not keep the arm as one multibody",
            })?;
        for i in 0..robot.model.nv() {
            robot.dofs[i] = mb.link(robot.links[i]).map_or(0, |l| l.assembly_id());
        }
        // Rapier gives every angular DoF a damping of 0.1 by default: the model has none.
        mb.damping_mut().fill(0.0);
        let ndofs = mb.ndofs();
        if ndofs != robot.model.nv() {
            return Err(WorldError::Multibody {
                robot: robot.name.clone(),
                what: "Rapier did not keep the arm as one multibody",
            });
        }
        let q0 = robot.q.clone();
        self.set_joint_state(r, &q0, &vec![0.0; q0.len()])
    }

    /// Teleports robot `robot` to joint positions `q` and velocities `qd` (model order), runs
    /// Rapier's forward kinematics and moves its bodies. The grasps are not re-closed: use it to
    /// set up a state, not during a closed-chain run.
    pub fn set_joint_state(
        &mut self,
        robot: usize,
        q: &[f64],
        qd: &[f64],
    ) -> Result<(), WorldError> {
        self.check_robot(robot)?;
        self.check_vector(robot, "q", q)?;
        self.check_vector(robot, "qd", qd)?;
        let rb = &mut self.robots[robot];
        let n = rb.model.nv();
        if n == 0 {
            return Ok(());
        }
        let mb = self
            .multibody_joints
            .get_multibody_mut(rb.multibody)
            .ok_or_else(|| WorldError::Multibody {
                robot: rb.name.clone(),
                what: "Rapier did not keep the arm as one multibody",
            })?;
        let mut disp = vec![0.0; mb.ndofs()];
        for i in 0..n {
            let link = mb.link(rb.links[i]).map(|l| l.joint.coords()[rb.axes[i]]);
            let current = link.unwrap_or(0.0);
            disp[rb.dofs[i]] = q[i] - current;
        }
        mb.apply_displacements(&disp);
        {
            let mut v = mb.generalized_velocity_mut();
            for i in 0..n {
                v[rb.dofs[i]] = qd[i];
            }
        }
        mb.forward_kinematics(&self.bodies, false);
        mb.update_rigid_bodies(&mut self.bodies, true);
        rb.q.copy_from_slice(q);
        rb.qd.copy_from_slice(qd);
        rb.q_prev.copy_from_slice(q);
        rb.qd_prev.copy_from_slice(qd);
        Ok(())
    }

    /// Sets the object's velocity: `velocity` of the centre of mass (m/s) and
    /// `angular_velocity` (rad/s), world axes (for a run that starts in motion).
    pub fn set_object_velocity(
        &mut self,
        velocity: &Vector3<f64>,
        angular_velocity: &Vector3<f64>,
    ) {
        if let Some((_, h)) = self.object
            && let Some(b) = self.bodies.get_mut(h)
        {
            b.set_linvel(to_glam(velocity), true);
            b.set_angvel(to_glam(angular_velocity), true);
        }
    }

    fn check_robot(&self, robot: usize) -> Result<(), WorldError> {
        if robot < self.robots.len() {
            Ok(())
        } else {
            Err(WorldError::RobotIndex {
                index: robot,
                count: self.robots.len(),
            })
        }
    }

    fn check_vector(
        &self,
        robot: usize,
        argument: &'static str,
        v: &[f64],
    ) -> Result<(), WorldError> {
        let r = &self.robots[robot];
        if v.len() != r.model.nv() {
            return Err(WorldError::Length {
                robot: r.name.clone(),
                argument,
                expected: r.model.nv(),
                got: v.len(),
            });
        }
        if let Some((k, &value)) = v.iter().enumerate().find(|(_, x)| !x.is_finite()) {
            return Err(WorldError::BadValue {
                robot: r.name.clone(),
                joint: r.model.joints[k].name.clone(),
                argument,
                value,
            });
        }
        Ok(())
    }

    /// Sets robot `robot`'s explicit joint torques (N·m; N for prismatic joints), model order,
    /// for the next step and every step after until changed.
    pub fn set_torques(&mut self, robot: usize, tau: &[f64]) -> Result<(), WorldError> {
        self.check_robot(robot)?;
        self.check_vector(robot, "tau", tau)?;
        self.robots[robot].tau_cmd.copy_from_slice(tau);
        Ok(())
    }

    /// Sets robot `robot`'s joint servo: Rapier's implicit spring (stiffness `kp`, N·m/rad, rest
    /// `q_ref`) and damper (`kd`, N·m·s/rad) on each DoF, plus the explicit `kd · q̇_ref`, so the
    /// servo torque is `k_p (q_ref − q⁺) + k_d (q̇_ref − q̇⁺)` evaluated implicitly (module docs).
    /// A zero gain disables that part on that joint. Gains must be finite and ≥ 0.
    pub fn set_servo(
        &mut self,
        robot: usize,
        q_ref: &[f64],
        qd_ref: &[f64],
        kp: &[f64],
        kd: &[f64],
    ) -> Result<(), WorldError> {
        self.check_robot(robot)?;
        self.check_vector(robot, "q_ref", q_ref)?;
        self.check_vector(robot, "qd_ref", qd_ref)?;
        self.check_vector(robot, "kp", kp)?;
        self.check_vector(robot, "kd", kd)?;
        let r = &mut self.robots[robot];
        for (k, (&p, &d)) in kp.iter().zip(kd).enumerate() {
            if p < 0.0 || d < 0.0 {
                return Err(WorldError::BadValue {
                    robot: r.name.clone(),
                    joint: r.model.joints[k].name.clone(),
                    argument: if p < 0.0 { "kp" } else { "kd" },
                    value: p.min(d),
                });
            }
        }
        r.q_ref.copy_from_slice(q_ref);
        r.qd_ref.copy_from_slice(qd_ref);
        r.kp.copy_from_slice(kp);
        r.kd.copy_from_slice(kd);
        Ok(())
    }

    fn raw_step(&mut self) {
        let gravity = to_glam(&self.settings.gravity);
        self.pipeline.step(
            gravity,
            &self.params,
            &mut self.islands,
            &mut self.broad_phase,
            &mut self.narrow_phase,
            &mut self.bodies,
            &mut self.colliders,
            &mut self.impulse_joints,
            &mut self.multibody_joints,
            &mut self.soft_bodies,
            &mut self.ccd,
            &(),
            &(),
        );
    }

    /// Applies the commands, steps Rapier by `dt`, and measures (module docs). Errors when the
    /// simulation diverges: a non-finite state, a grasp opened beyond the tolerance, or a joint
    /// beyond its speed limit; the error names the tick.
    pub fn step(&mut self) -> Result<(), WorldError> {
        let dt = self.settings.dt;
        // 1–2. Commands → body torque pairs and implicit servo springs.
        for robot in &mut self.robots {
            let n = robot.model.nv();
            if n == 0 {
                continue;
            }
            robot.q_prev.copy_from_slice(&robot.q);
            robot.qd_prev.copy_from_slice(&robot.qd);
            for &h in robot.bodies.iter().chain(std::iter::once(&robot.base_body)) {
                if let Some(b) = self.bodies.get_mut(h) {
                    b.reset_forces(false);
                    b.reset_torques(false);
                }
            }
            for i in 0..n {
                let joint = &robot.model.joints[i];
                let tau = robot.tau_cmd[i] + robot.kd[i] * robot.qd_ref[i];
                let child = robot.bodies[i];
                let parent = joint.parent.map_or(robot.base_body, |p| robot.bodies[p]);
                let Some(cb) = self.bodies.get(child) else {
                    continue;
                };
                let pose = *cb.position();
                let axis_world = pose.rotation * to_glam(&joint.axis.vector());
                match joint.joint_type {
                    JointType::Prismatic => {
                        // A force pair at one point (the joint origin): no couple on the
                        // ancestors' DoFs.
                        let point = pose.translation;
                        if let Some(b) = self.bodies.get_mut(child) {
                            b.add_force_at_point(axis_world * tau, point, false);
                        }
                        if let Some(b) = self.bodies.get_mut(parent) {
                            b.add_force_at_point(-(axis_world * tau), point, false);
                        }
                    }
                    _ => {
                        if let Some(b) = self.bodies.get_mut(child) {
                            b.add_torque(axis_world * tau, true);
                        }
                        if let Some(b) = self.bodies.get_mut(parent) {
                            b.add_torque(-(axis_world * tau), true);
                        }
                    }
                }
            }
            if let Some(mb) = self.multibody_joints.get_multibody_mut(robot.multibody) {
                for i in 0..n {
                    let dof = robot.dofs[i];
                    mb.damping_mut()[dof] = robot.kd[i];
                    if let Some(link) = mb.link_mut(robot.links[i]) {
                        link.joint
                            .set_spring(robot.axes[i], robot.kp[i], robot.q_ref[i]);
                    }
                }
            }
        }
        // 3. Rapier.
        self.raw_step();
        self.tick += 1;
        self.time += dt;
        // 4. Measurements.
        for r in 0..self.robots.len() {
            self.read_robot(r)?;
        }
        for g in 0..self.grasps.len() {
            self.measure_grasp(g)?;
        }
        self.check_object()?;
        self.update_contacts();
        Ok(())
    }

    fn read_robot(&mut self, r: usize) -> Result<(), WorldError> {
        // The step that just ran, counted from 0 (`self.tick` already counts it).
        let (tick, time) = (self.tick - 1, self.time);
        let dt = self.settings.dt;
        let factor = self.settings.overspeed_factor;
        let robot = &mut self.robots[r];
        let n = robot.model.nv();
        if n == 0 {
            return Ok(());
        }
        let Some(mb) = self.multibody_joints.get_multibody(robot.multibody) else {
            return Ok(());
        };
        let v = mb.generalized_velocity();
        for i in 0..n {
            let q = mb
                .link(robot.links[i])
                .map_or(f64::NAN, |l| l.joint.coords()[robot.axes[i]]);
            let dof = robot.dofs[i];
            let qd = v[dof];
            // The servo's generalised force over the step: Rapier's implicit spring and damper
            // sit in the augmented mass matrix that both the free motion and the constraint
            // impulses go through, so they act on the final velocity q̇⁺:
            // k_p (q_ref − q⁻) − (k_p dt + k_d) q̇⁺ + k_d q̇_ref = k_p (q_ref − q⁺) + k_d (q̇_ref − q̇⁺).
            let (kp, kd) = (robot.kp[i], robot.kd[i]);
            robot.tau_servo[i] = kp * (robot.q_ref[i] - robot.q_prev[i]) - (kp * dt + kd) * qd
                + kd * robot.qd_ref[i];
            robot.tau_applied[i] = robot.tau_cmd[i] + robot.tau_servo[i];
            robot.q[i] = q;
            robot.qd[i] = qd;
            let joint = &robot.model.joints[i];
            if !(q.is_finite() && qd.is_finite()) {
                return Err(WorldError::NonFinite {
                    tick,
                    time,
                    what: format!("robot `{}` joint `{}` state", robot.name, joint.name),
                });
            }
            let limit = robot.speed_limit[i] * factor;
            if qd.abs() > limit {
                return Err(WorldError::Overspeed {
                    tick,
                    time,
                    robot: robot.name.clone(),
                    joint: joint.name.clone(),
                    speed: qd.abs(),
                    limit,
                });
            }
        }
        Ok(())
    }

    fn check_object(&self) -> Result<(), WorldError> {
        if let Some(o) = self.object_state()
            && !(o
                .position
                .iter()
                .chain(o.velocity.iter())
                .chain(o.angular_velocity.iter()))
            .all(|x| x.is_finite())
        {
            return Err(WorldError::NonFinite {
                tick: self.tick - 1,
                time: self.time,
                what: "the object's state".into(),
            });
        }
        Ok(())
    }

    /// World placements of grasp `g`'s two frames: on the link and on the object.
    fn grasp_frames(&self, g: usize) -> (Placement, Placement) {
        let gr = &self.grasps[g];
        let joint = &self.impulse_joints.get(gr.joint);
        let pose = |h: Option<RigidBodyHandle>| {
            h.and_then(|h| self.bodies.get(h))
                .map_or_else(Placement::identity, |b| pose_from_glam(b.position()))
        };
        let b1 = pose(joint.map(|j| j.body1()));
        let b2 = pose(joint.map(|j| j.body2()));
        (
            b1.compose(&gr.frame_in_body),
            b2.compose(&gr.grip_in_object),
        )
    }

    fn grasp_closure(&self, g: usize) -> (f64, f64) {
        let (a, b) = self.grasp_frames(g);
        closure_error(&a, &b)
    }

    fn measure_grasp(&mut self, g: usize) -> Result<(), WorldError> {
        let (link_frame, object_frame) = self.grasp_frames(g);
        let (distance, angle) = closure_error(&link_frame, &object_frame);
        let h = self.params.dt / self.params.num_solver_iterations as f64;
        let gr = &self.grasps[g];
        let imp = self
            .impulse_joints
            .get(gr.joint)
            .map_or([0.0; 6], |j| j.impulses);
        // `impulses`: the last substep's impulse on body 1 (the link) in the constraint's own
        // coordinates: the linear rows along frame 1's axes, about frame 1's origin; the
        // robot pushes the object with the opposite, f = −R₁ λ_lin / h. The angular rows
        // constrain the vector part of q₁⁻¹ q₂: their Jacobian is Rapier's
        // `diff_conj1_2_tr(q₁, q₂)` (≈ ½ R₁ when the grasp is closed, hence "twice the
        // moment"), so m = −B λ_ang / h with that exact B (signed like q₁·q₂).
        let r1 = link_frame.rotation;
        let f = r1 * Vector3::new(-imp[0], -imp[1], -imp[2]) / h;
        let m =
            crate::convert::angular_constraint_basis(&link_frame.rotation, &object_frame.rotation)
                * Vector3::new(-imp[3], -imp[4], -imp[5])
                / h;
        let wrench_joint = Vector6::new(f.x, f.y, f.z, m.x, m.y, m.z);
        let wrench_dynamics = self.dynamics_wrench(g);
        // The step that just ran, counted from 0 (`self.tick` already counts it).
        let (tick, time) = (self.tick - 1, self.time);
        let tol = self.settings.grasp_tolerance;
        let gr = &mut self.grasps[g];
        gr.measurement = GraspMeasurement {
            wrench_joint,
            wrench_dynamics,
            closure_distance: distance,
            closure_angle: angle,
        };
        let robot = &self.robots[gr.robot];
        if !(wrench_joint.iter().all(|x| x.is_finite())
            && distance.is_finite()
            && angle.is_finite())
        {
            return Err(WorldError::NonFinite {
                tick,
                time,
                what: format!("robot `{}`'s grasp", robot.name),
            });
        }
        if distance > tol || angle > tol {
            return Err(WorldError::GraspOpened {
                tick,
                time,
                robot: robot.name.clone(),
                distance,
                angle,
                tolerance: tol,
            });
        }
        Ok(())
    }

    /// `F` from `J ᵀ F = τ_applied − rnea(q⁻, q̇⁻, (q̇⁺ − q̇⁻)/dt)`, world axes (module docs).
    fn dynamics_wrench(&mut self, g: usize) -> Vector6<f64> {
        let dt = self.settings.dt;
        let gravity = self.settings.gravity;
        let (ri, frame) = (self.grasps[g].robot, self.grasps[g].frame);
        let robot = &mut self.robots[ri];
        let n = robot.model.nv();
        let g_base = robot.base.rotation.transpose() * gravity;
        for i in 0..n {
            robot.qdd_buf[i] = (robot.qd[i] - robot.qd_prev[i]) / dt;
        }
        let Ok(id) = rnea(
            &robot.model,
            &mut robot.data,
            &robot.q_prev,
            &robot.qd_prev,
            &robot.qdd_buf,
            &g_base,
            &[],
        ) else {
            return Vector6::from_element(f64::NAN);
        };
        for i in 0..n {
            robot.rhs_buf[i] = robot.tau_applied[i] - id[i];
        }
        let b = &robot.rhs_buf;
        let Ok(j) = frame_jacobian(
            &robot.model,
            &mut robot.data,
            &robot.q_prev,
            frame,
            None,
            ReferenceFrame::LocalWorldAligned,
        ) else {
            return Vector6::from_element(f64::NAN);
        };
        // Jᵀ F = b in least squares: (J Jᵀ) F = J b (J is 6 × n, full row rank away from
        // singularities).
        let jjt = Matrix6::from_fn(|r, c| j.row(r).dot(&j.row(c)));
        let jb = Vector6::from_fn(|r, _| j.row(r).dot(&b.transpose()));
        let f = jjt
            .lu()
            .solve(&jb)
            .unwrap_or_else(|| Vector6::from_element(f64::NAN));
        let rb = robot.base.rotation;
        let fl = rb * f.fixed_rows::<3>(0);
        let fm = rb * f.fixed_rows::<3>(3);
        Vector6::new(fl.x, fl.y, fl.z, fm.x, fm.y, fm.z)
    }

    fn update_contacts(&mut self) {
        self.contacts.clear();
        for pair in self.narrow_phase.contact_graph().interactions() {
            let Some((_, contact)) = pair.find_deepest_contact() else {
                continue;
            };
            if contact.dist > 0.0 {
                continue;
            }
            let (Some(a), Some(b)) = (
                self.owners.get(&pair.collider1),
                self.owners.get(&pair.collider2),
            ) else {
                continue;
            };
            // Same-arm pairs are filtered by Rapier (multibody self-contacts off); pairs of one
            // robot's links can still come through the fixed base: skip them.
            if let (Body::Link { robot: ra, .. }, Body::Link { robot: rb, .. }) = (a, b)
                && ra == rb
            {
                continue;
            }
            self.contacts.push(Contact {
                a: a.clone(),
                b: b.clone(),
                depth: -contact.dist,
            });
        }
    }

    // ---------------------------------------------------------------- measurements

    /// Settings in force.
    pub fn settings(&self) -> &WorldSettings {
        &self.settings
    }

    /// Steps taken (the zero-length set-up step is not counted).
    pub fn tick(&self) -> u64 {
        self.tick
    }

    /// Simulated time (s).
    pub fn time(&self) -> f64 {
        self.time
    }

    /// Number of robots.
    pub fn num_robots(&self) -> usize {
        self.robots.len()
    }

    /// Robot `robot`'s name.
    pub fn robot_name(&self, robot: usize) -> Option<&str> {
        self.robots.get(robot).map(|r| r.name.as_str())
    }

    /// Robot `robot`'s model.
    pub fn robot_model(&self, robot: usize) -> Option<&Model> {
        self.robots.get(robot).map(|r| &r.model)
    }

    /// Joint positions after the last step (rad, m; model order).
    pub fn joint_positions(&self, robot: usize) -> Option<&[f64]> {
        self.robots.get(robot).map(|r| r.q.as_slice())
    }

    /// Joint velocities after the last step (rad/s, m/s).
    pub fn joint_velocities(&self, robot: usize) -> Option<&[f64]> {
        self.robots.get(robot).map(|r| r.qd.as_slice())
    }

    /// The servo's generalised force over the last step (N·m, N; module docs).
    pub fn servo_torques(&self, robot: usize) -> Option<&[f64]> {
        self.robots.get(robot).map(|r| r.tau_servo.as_slice())
    }

    /// Everything applied at the joints over the last step: explicit torques plus servo.
    pub fn applied_torques(&self, robot: usize) -> Option<&[f64]> {
        self.robots.get(robot).map(|r| r.tau_applied.as_slice())
    }

    /// The object's mass properties.
    pub fn object(&self) -> Option<&Object> {
        self.object.as_ref().map(|(o, _)| o)
    }

    /// The object's state (module docs), if there is an object.
    pub fn object_state(&self) -> Option<ObjectMeasurement> {
        let (_, h) = self.object.as_ref()?;
        let b = self.bodies.get(*h)?;
        let pose = b.position();
        let q = quaternion_from_glam(pose.rotation);
        Some(ObjectMeasurement {
            position: from_glam(pose.translation),
            rotation: q.to_rotation_matrix().into_inner(),
            quaternion: [q.w, q.i, q.j, q.k],
            velocity: from_glam(b.linvel()),
            angular_velocity: from_glam(b.angvel()),
        })
    }

    /// Number of grasps.
    pub fn num_grasps(&self) -> usize {
        self.grasps.len()
    }

    /// Grasp `g`'s robot index.
    pub fn grasp_robot(&self, g: usize) -> Option<usize> {
        self.grasps.get(g).map(|x| x.robot)
    }

    /// Grasp `g`'s measurement after the last step.
    pub fn grasp(&self, g: usize) -> Option<&GraspMeasurement> {
        self.grasps.get(g).map(|x| &x.measurement)
    }

    /// Contacts after the last step (see [`Contact`]).
    pub fn contacts(&self) -> &[Contact] {
        &self.contacts
    }

    /// Collider pairs the narrow phase tracks (near each other per the broad phase), and how
    /// many of them touch: a diagnostic of the collision-detection cost.
    pub fn contact_pair_counts(&self) -> (usize, usize) {
        let mut tracked = 0;
        let mut touching = 0;
        for pair in self.narrow_phase.contact_graph().interactions() {
            tracked += 1;
            if pair
                .find_deepest_contact()
                .is_some_and(|(_, c)| c.dist <= 0.0)
            {
                touching += 1;
            }
        }
        (tracked, touching)
    }

    /// Things noticed while building (mesh geometry not simulated, …).
    pub fn diagnostics(&self) -> &[String] {
        &self.diagnostics
    }

    /// World placement of robot `robot`'s frame `frame` (index into its model's frames) from
    /// Rapier's bodies (not from the dynamics crate).
    pub fn frame_pose(&self, robot: usize, frame: FrameId) -> Option<Placement> {
        let r = self.robots.get(robot)?;
        let f = r.model.frame(frame)?;
        let body = match f.parent_joint {
            Some(i) => r.bodies[i],
            None => r.base_body,
        };
        let p = pose_from_glam(self.bodies.get(body)?.position());
        Some(p.compose(&f.placement))
    }

    /// Rapier's joint-space mass matrix of robot `robot` at its current configuration,
    /// rebuilt from the multibody's augmented mass (`M + dt·damping + dt²·k + armature` with
    /// `dt = 0` and no armature: exactly `M`), model joint order (kg·m², …).
    pub fn rapier_mass_matrix(&mut self, robot: usize) -> Result<DMatrix<f64>, WorldError> {
        self.check_robot(robot)?;
        let r = &self.robots[robot];
        let n = r.model.nv();
        let mb = self
            .multibody_joints
            .get_multibody_mut(r.multibody)
            .ok_or_else(|| WorldError::Multibody {
                robot: r.name.clone(),
                what: "Rapier did not keep the arm as one multibody",
            })?;
        // Re-runs FK and assembles the mass matrix with dt = 0 (no kinematic DoF here, so the
        // factorisation is in natural order).
        let _ = mb.dof_inverse_inertia(&self.bodies);
        let lu = mb.inv_augmented_mass();
        let mut m = lu.l() * lu.u();
        lu.p().inv_permute_rows(&mut m);
        Ok(DMatrix::from_fn(n, n, |a, b| m[(r.dofs[a], r.dofs[b])]))
    }

    /// Robot `robot`'s frame `frame` grip pose from the dynamics crate's forward kinematics at
    /// the current joint positions, world (used to cross-check Rapier's kinematics).
    pub fn model_frame_pose(
        &mut self,
        robot: usize,
        frame: FrameId,
    ) -> Result<Placement, WorldError> {
        self.check_robot(robot)?;
        let r = &mut self.robots[robot];
        let n = r.model.nv();
        let err = |name: &str| WorldError::Length {
            robot: name.to_string(),
            argument: "q",
            expected: n,
            got: n,
        };
        forward_kinematics(&r.model, &mut r.data, &r.q).map_err(|_| err(&r.name))?;
        let x = frame_placement(&r.model, &r.data, frame).map_err(|_| err(&r.name))?;
        Ok(r.base.compose(&x))
    }

    /// Rotation helper for tests and callers that hold a glam-free API: the object's
    /// orientation as a quaternion `[w, x, y, z]` from a rotation matrix.
    pub fn quaternion_of(rotation: &Matrix3<f64>) -> [f64; 4] {
        let q = quaternion_from_glam(rotation_to_glam(rotation));
        [q.w, q.i, q.j, q.k]
    }
}
