//! Friction grasps (issue #16): a **pad** is a thin box collider on the link that carries a
//! robot's grip frame, pressed on a face of the object. Unlike a grasp ([`crate::grasp`]), no
//! joint holds the object: it stays up only through the contact forces, which the world reads
//! back from Rapier's contact manifolds after every step.
//!
//! Geometry: the pad's contact face is at the grip frame's origin, its inward normal (pad →
//! object) along the grip frame's **+z**, its half-sizes `a, b` along the grip frame's x and y,
//! its thickness behind the face (−z). So a pad at the same grip pose as a rigid grasp presses
//! the same face.
//!
//! Contacts: the pad touches only the object (its collision groups), and its friction
//! coefficient is the pair's (the combine rule `Max`, with the object's own coefficient 0 when
//! the world has pads). The link's other colliders stay out of contact with the object, as a
//! grasping link's do. Pad–object contacts are the grasp, not unplanned contacts: they are not
//! in [`crate::World::contacts`].
//!
//! The reading ([`PadMeasurement`]): each contact point's impulse over the step (normal
//! `impulse · n`, friction the solver's last tangent impulse in world axes, times the substeps:
//! exact with one substep, within 1 % otherwise (`friction_poc` in the shared tools)), divided
//! by `dt`: the force the pad applies **on** the object at that point, world axes. Their sum
//! and moment about the pad centre (the grip frame origin) are the pad wrench; the centre of
//! pressure is where the normal forces balance, in the pad frame.

use loadshare_dynamics::{FrameId, Placement};
use nalgebra::{Vector2, Vector3, Vector6};
use rapier3d_f64::prelude::{
    CoefficientCombineRule, ColliderBuilder, ColliderHandle, ColliderSet, NarrowPhase,
    RigidBodyHandle, RigidBodySet,
};

use crate::convert::{from_glam, pose_to_glam};
use crate::error::WorldError;
use crate::multibody::SimRobot;
use crate::spec::RobotHandle;

/// One pad to put in the world ([`crate::WorldBuilder::pad`]).
#[derive(Clone, Debug)]
pub struct PadSpec {
    /// The robot.
    pub robot: RobotHandle,
    /// The grip frame of the robot's model: the pad's contact face, inward normal along +z.
    pub frame: FrameId,
    /// Where the grip frame should touch the object (its pose in the object frame): the
    /// reference of the slip.
    pub grip_in_object: Placement,
    /// Half-sizes of the contact face along the grip frame's x and y (m).
    pub half_size: [f64; 2],
    /// Thickness behind the face (m).
    pub thickness: f64,
    /// Friction coefficient of the pad–object pair.
    pub friction: f64,
}

/// A pad of a world, returned by [`crate::WorldBuilder::pad`]; taken by [`crate::World::pad`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct PadHandle(pub(crate) usize);

/// What a pad did over the last step (module docs). World axes unless said otherwise.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PadMeasurement {
    /// The pad's wrench on the object at the pad centre, `[f (N); m (N·m)]`.
    pub wrench: Vector6<f64>,
    /// The normal force: the wrench's force along the pad's inward normal (N, ≥ 0 in contact).
    pub normal_force: f64,
    /// The tangential force's magnitude (N).
    pub tangential_force: f64,
    /// Centre of pressure in the pad frame (x, y; m); zero without contact.
    pub centre_of_pressure: Vector2<f64>,
    /// Contact points in the step's manifolds.
    pub points: usize,
    /// The first [`MAX_PAD_POINTS`] of them in the pad frame (x, y; m), in the manifolds'
    /// order; the entries past `points` are zero.
    pub contact_points: [Vector2<f64>; MAX_PAD_POINTS],
    /// The pad's slip over the object since the world was built or its clock restarted
    /// ([`crate::World::restart_clock`]): the drift of the grip frame's origin in the object
    /// frame, tangential to the pad (m).
    pub slip: f64,
    /// The pad's rotation about its normal relative to the object, since the same reference
    /// (rad).
    pub twist: f64,
}

/// Most contact points of a pad kept in [`PadMeasurement::contact_points`]: a flat face on a flat
/// face gives one manifold of up to 4 points; two manifolds at an edge, 8.
pub const MAX_PAD_POINTS: usize = 8;

impl PadMeasurement {
    pub(crate) fn zero() -> Self {
        Self {
            wrench: Vector6::zeros(),
            normal_force: 0.0,
            tangential_force: 0.0,
            centre_of_pressure: Vector2::zeros(),
            points: 0,
            contact_points: [Vector2::zeros(); MAX_PAD_POINTS],
            slip: 0.0,
            twist: 0.0,
        }
    }
}

/// A pad in the world.
#[derive(Clone, Debug)]
pub(crate) struct SimPad {
    pub(crate) collider: ColliderHandle,
    pub(crate) link_body: RigidBodyHandle,
    /// Grip frame in the link body frame.
    pub(crate) link_from_grip: Placement,
    /// The grip frame's pose in the object frame when the world was built.
    pub(crate) object_from_grip0: Placement,
    pub(crate) measurement: PadMeasurement,
}

impl SimPad {
    /// Inserts pad `spec` of `robot` (handle `handle`): a cuboid collider on the link body that
    /// carries the grip frame. Errors as a grasp's: a frame not in the model or on the base.
    pub(crate) fn attach(
        colliders: &mut ColliderSet,
        bodies: &mut RigidBodySet,
        robot: &SimRobot,
        spec: &PadSpec,
    ) -> Result<SimPad, WorldError> {
        let (link_body, link_from_grip) = crate::grasp::grip_carrier(robot, spec.frame)?;
        let frame = &robot.model.frames[spec.frame.index()].name;
        let [a, b] = spec.half_size;
        let t = spec.thickness;
        if !([a, b, t, spec.friction]
            .iter()
            .all(|x| x.is_finite() && *x > 0.0))
        {
            return Err(WorldError::InvalidObject(format!(
                "pad on `{}` of robot `{}`: half-sizes, thickness and friction must be finite \
                 and > 0",
                frame, robot.name
            )));
        }
        // The box behind the face: centre at −t/2 along the grip frame's z.
        let centre = link_from_grip.compose(&Placement {
            rotation: nalgebra::Matrix3::identity(),
            translation: Vector3::new(0.0, 0.0, -0.5 * t),
        });
        let collider = ColliderBuilder::cuboid(a, b, 0.5 * t)
            .position(pose_to_glam(&centre))
            .density(0.0)
            .friction(spec.friction)
            .friction_combine_rule(CoefficientCombineRule::Max)
            .restitution(0.0)
            .build();
        let collider = colliders.insert_with_parent(collider, link_body, bodies);
        Ok(SimPad {
            collider,
            link_body,
            link_from_grip,
            object_from_grip0: spec.grip_in_object,
            measurement: PadMeasurement::zero(),
        })
    }

    /// Makes the pad's present pose on the object the reference of its slip (the clock's
    /// restart, after a pre-roll).
    pub(crate) fn restart_slip(&mut self, bodies: &RigidBodySet, object: RigidBodyHandle) {
        let link = crate::convert::pose_from_glam(bodies[self.link_body].position());
        let o = crate::convert::pose_from_glam(bodies[object].position());
        self.object_from_grip0 = o.inverse().compose(&link.compose(&self.link_from_grip));
        self.measurement.slip = 0.0;
        self.measurement.twist = 0.0;
    }

    /// Reads the pad's contact forces of the last step (module docs).
    pub(crate) fn sense(
        &mut self,
        narrow_phase: &NarrowPhase,
        bodies: &RigidBodySet,
        colliders: &ColliderSet,
        object: (RigidBodyHandle, ColliderHandle),
        dt: f64,
        substeps: usize,
    ) {
        let link = bodies[self.link_body].position();
        let grip = crate::convert::pose_from_glam(link).compose(&self.link_from_grip);
        let normal = grip.rotation.column(2).into_owned();
        let mut force = Vector3::zeros();
        let mut moment = Vector3::zeros();
        let mut weighted = Vector2::zeros();
        let mut points = 0;
        let mut contact_points = [Vector2::zeros(); MAX_PAD_POINTS];
        if let Some(pair) = narrow_phase.contact_pair(object.1, self.collider) {
            // Rapier's normal points from collider 1 to collider 2 and the normal impulse
            // pushes collider 2 along it; the tangent impulse (`warmstart_tangent_world`) is the
            // one on collider 1. The pad's force on the object is the impulse on the object.
            let sign = if pair.collider2 == object.1 {
                1.0
            } else {
                -1.0
            };
            let c1 = &colliders[pair.collider1];
            for m in pair.manifolds() {
                let n = from_glam(m.data.normal);
                for p in &m.points {
                    let fn_ = p.data.impulse / dt;
                    let ft = from_glam(p.data.warmstart_tangent_world) * (substeps as f64 / dt);
                    let f = sign * (n * fn_ - ft);
                    let at = from_glam(c1.position().transform_point(p.local_p1));
                    force += f;
                    let r = at - grip.translation;
                    moment += r.cross(&f);
                    let local = grip.rotation.tr_mul(&r);
                    let fn_along = f.dot(&normal);
                    weighted += Vector2::new(local.x, local.y) * fn_along;
                    if points < MAX_PAD_POINTS {
                        contact_points[points] = Vector2::new(local.x, local.y);
                    }
                    points += 1;
                }
            }
        }
        let normal_force = force.dot(&normal);
        let tangential = force - normal * normal_force;
        let o = bodies[object.0].position();
        let object_from_grip = crate::convert::pose_from_glam(o).inverse().compose(&grip);
        let d = object_from_grip.translation - self.object_from_grip0.translation;
        let n0 = self.object_from_grip0.rotation.column(2).into_owned();
        let slip = (d - n0 * d.dot(&n0)).norm();
        let rel = self.object_from_grip0.rotation.transpose() * object_from_grip.rotation;
        let twist = rel[(1, 0)].atan2(rel[(0, 0)]);
        self.measurement = PadMeasurement {
            wrench: Vector6::new(force.x, force.y, force.z, moment.x, moment.y, moment.z),
            normal_force,
            tangential_force: tangential.norm(),
            centre_of_pressure: if normal_force > 0.0 {
                weighted / normal_force
            } else {
                Vector2::zeros()
            },
            points,
            contact_points,
            slip,
            twist,
        };
    }
}
