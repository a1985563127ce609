//! [`WorldBuilder`]: takes the object, collects the robots and the grasps, and builds the
//! [`World`] in a fixed order (ground, robots, object, grasps), then runs Rapier's zero-length
//! set-up step and the t = 0 checks.

use std::collections::HashMap;

use loadshare_dynamics::Placement;
use nalgebra::Vector3;
use rapier3d_f64::prelude::{
    BroadPhaseBvh, CCDSolver, ColliderSet, FrictionModel, ImpulseJointSet, IntegrationParameters,
    IslandManager, MultibodyJointSet, NarrowPhase, PhysicsPipeline, RigidBodySet, SoftBodySet,
    SpringCoefficients,
};

use crate::collider::{ground_collider, shape_collider};
use crate::error::WorldError;
use crate::grasp::SimGrasp;
use crate::measurement::Body;
use crate::multibody::SimRobot;
use crate::object::Object;
use crate::pad::{PadHandle, PadSpec, SimPad};
use crate::rigid_body::{dynamic_body, ground_body};
use crate::settings::WorldSettings;
use crate::spec::{GraspHandle, GraspSpec, RobotHandle, RobotSpec};
use crate::world::World;

/// Takes the object, collects the robots and the grasps; [`WorldBuilder::build`] makes the
/// [`World`].
#[derive(Clone, Debug)]
pub struct WorldBuilder {
    settings: WorldSettings,
    object: Object,
    object_pose: Placement,
    robots: Vec<RobotSpec>,
    grasps: Vec<GraspSpec>,
    pads: Vec<PadSpec>,
}

impl WorldBuilder {
    /// A world with these settings around `object` at `object_pose` (object frame = centre of
    /// mass, in the world), no robot yet.
    pub fn new(settings: WorldSettings, object: Object, object_pose: Placement) -> Self {
        Self {
            settings,
            object,
            object_pose,
            robots: Vec::new(),
            grasps: Vec::new(),
            pads: Vec::new(),
        }
    }

    /// Adds a robot; its handle addresses it in the grasps and in the built [`World`].
    pub fn robot(&mut self, spec: RobotSpec) -> RobotHandle {
        self.robots.push(spec);
        RobotHandle(self.robots.len() - 1)
    }

    /// Adds a grasp; its handle addresses its measurement in the built [`World`].
    pub fn grasp(&mut self, spec: GraspSpec) -> GraspHandle {
        self.grasps.push(spec);
        GraspHandle(self.grasps.len() - 1)
    }

    /// Adds a friction pad (the `pad` module): no joint, the object held by its contacts.
    pub fn pad(&mut self, spec: PadSpec) -> PadHandle {
        self.pads.push(spec);
        PadHandle(self.pads.len() - 1)
    }

    /// Builds the Rapier world: bodies, multibodies, colliders, grasp joints; runs a zero-length
    /// step (Rapier fixes the multibody roots and merges mass properties then); zeroes Rapier's
    /// default joint damping; checks that every grasp is closed and that nothing overlaps.
    pub fn build(self) -> Result<World, WorldError> {
        let WorldBuilder {
            settings,
            object,
            object_pose: pose,
            robots: specs,
            grasps: grasp_specs,
            pads: pad_specs,
        } = self;
        settings.validate()?;
        let mut bodies = RigidBodySet::new();
        let mut colliders = ColliderSet::new();
        let mut impulse_joints = ImpulseJointSet::new();
        let mut multibody_joints = MultibodyJointSet::new();
        let mut owners = HashMap::new();
        let mut diagnostics = Vec::new();

        if let Some(z) = settings.ground {
            let ground = ground_body(&mut bodies, z);
            let c = colliders.insert_with_parent(ground_collider(), ground, &mut bodies);
            owners.insert(c, Body::Ground);
        }

        let mut robots = Vec::with_capacity(specs.len());
        for spec in specs {
            if robots.iter().any(|r: &SimRobot| r.name == spec.name) {
                return Err(WorldError::DuplicateRobot { robot: spec.name });
            }
            robots.push(SimRobot::build(
                spec,
                settings.mesh_collision,
                &mut bodies,
                &mut colliders,
                &mut multibody_joints,
                &mut owners,
                &mut diagnostics,
            )?);
        }

        if !pose
            .translation
            .iter()
            .chain(pose.rotation.iter())
            .all(|x| x.is_finite())
        {
            return Err(WorldError::InvalidObject("pose is not finite".into()));
        }
        let object_body = dynamic_body(
            &mut bodies,
            &pose,
            object.mass(),
            &Vector3::zeros(),
            object.inertia(),
        );
        let collider = shape_collider(
            object.shape(),
            &Placement::identity(),
            settings.mesh_collision,
        )
        .map_err(WorldError::InvalidObject)?;
        // With pads, the pad's coefficient is the pair's: the object's own is 0 under the
        // pads' `Max` rule (module docs of `pad`).
        let collider = if pad_specs.is_empty() {
            collider
        } else {
            collider.friction(0.0)
        };
        let c = colliders.insert_with_parent(collider, object_body, &mut bodies);
        owners.insert(c, Body::Object);
        let object_collider = c;

        let mut grasps = Vec::with_capacity(grasp_specs.len());
        for g in grasp_specs {
            let robot = robots.get(g.robot.0).ok_or(WorldError::RobotIndex {
                index: g.robot.0,
                count: robots.len(),
            })?;
            grasps.push(SimGrasp::attach(
                &mut impulse_joints,
                g.robot,
                robot,
                g.frame,
                object_body,
                g.grip_in_object,
            )?);
        }

        let mut pads = Vec::with_capacity(pad_specs.len());
        for p in &pad_specs {
            let robot = robots.get(p.robot.0).ok_or(WorldError::RobotIndex {
                index: p.robot.0,
                count: robots.len(),
            })?;
            pads.push(SimPad::attach(&mut colliders, &mut bodies, robot, p)?);
        }

        let names: Vec<&str> = robots.iter().map(|r| r.name.as_str()).collect();
        // A pad's link keeps its other colliders off the object, as a grasping link does.
        let grasping: std::collections::HashSet<_> = grasps
            .iter()
            .map(|g| g.link_body)
            .chain(pads.iter().map(|p| p.link_body))
            .collect();
        crate::filter::assign_collision_groups(&mut colliders, &owners, &names, &grasping);
        for p in &pads {
            crate::filter::assign_pad_groups(&mut colliders, p.collider);
        }

        let mut params = IntegrationParameters {
            dt: settings.dt,
            num_solver_iterations: settings.substeps,
            num_internal_pgs_iterations: settings.pgs_iterations,
            num_internal_stabilization_iterations: settings.stabilization_iterations,
            normalized_prediction_distance: settings.prediction_distance,
            // No CCD: the prediction distance already covers what a body can travel in a step
            // at the speeds the overspeed check allows (`WorldSettings::prediction_distance`),
            // and Rapier's CCD tested every moving body for fast motion on every step.
            max_ccd_substeps: 0,
            contact_recycling: settings.contacts.recycling,
            friction_model: if settings.contacts.coulomb {
                FrictionModel::Coulomb
            } else {
                FrictionModel::Simplified
            },
            friction_in_bias_pass: settings.contacts.friction_in_bias_pass,
            ..IntegrationParameters::default()
        };
        if let Some((hz, zeta)) = settings.contacts.softness {
            let soft = SpringCoefficients::new(hz, zeta);
            params.contact_softness = soft;
            params.static_contact_softness = soft;
        }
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
            object_body,
            grasps,
            pads,
            object_collider,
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
        world.integrate();
        world.params.dt = settings.dt;
        for r in 0..world.robots.len() {
            world.robots[r].finish(&mut world.multibody_joints)?;
            let q0 = world.robots[r].q.clone();
            world.set_joint_state(RobotHandle(r), &q0, &vec![0.0; q0.len()])?;
        }
        world.update_contacts();
        if let Some(c) = world.contacts.first() {
            return Err(WorldError::InitialOverlap {
                a: c.a.to_string(),
                b: c.b.to_string(),
                depth: c.depth,
            });
        }
        let tol = world.settings.closure_tolerance;
        for g in 0..world.grasps.len() {
            let (d, a) = world.grasp_closure(g);
            if !(d <= tol && a <= tol) {
                let gr = &world.grasps[g];
                let robot = &world.robots[gr.robot.0];
                return Err(WorldError::GraspNotClosed {
                    robot: robot.name.clone(),
                    frame: robot.model.frames[gr.frame.index()].name.clone(),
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
}
