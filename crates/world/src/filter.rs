//! Which collider pairs may ever reach the narrow phase, decided once when the world is built.
//!
//! Rapier's broad phase tests the colliders' collision groups before it creates a pair
//! (`InteractionGroups::test_and`: each collider's memberships must meet the other's filter), so
//! a pair excluded here costs nothing per step. Two kinds of pair can never produce a reported
//! contact and are excluded:
//! * **links of one robot**: a multibody does not collide with itself (Rapier's self-contacts are
//!   off, and the contact report skips same-robot pairs anyway); Rapier would otherwise create and
//!   track every overlapping pair of them, adjacent links included, and drop it in the narrow phase
//!   on every step;
//! * **a grasping link and the object**: they are welded, and the grasp joint disables their
//!   contacts.
//!
//! Every other pair keeps its test: arm–arm (across robots), arm–object away from the grip, and
//! anything–ground (base links sit on fixed bodies, like the ground, and Rapier never pairs two
//! fixed bodies; the ground is a bounded slab, so the broad phase pairs it only with what comes near the floor). The groups: bit 0 the ground, bit 1 the object, bits 2–31 one per robot.
//! Robots past the 30th share the "unfiltered" treatment (their same-robot pairs go to the narrow
//! phase, as without groups): correct, only slower.

use std::collections::{HashMap, HashSet};

use rapier3d_f64::prelude::{
    ColliderHandle, ColliderSet, Group, InteractionGroups, InteractionTestMode, RigidBodyHandle,
};

use crate::measurement::Body;

const GROUND: u32 = 1 << 0;
const OBJECT: u32 = 1 << 1;
const FIRST_ROBOT_BIT: u32 = 2;
/// Friction pads: a membership no robot link filters in (the pads' filter is the object's
/// bit, so only pad–object pairs pass `test_and`).
const PAD: u32 = 1 << 31;

/// The groups of a link of the robot with index `robot` (order of insertion), `grasping` when it
/// is welded to the object.
fn link_groups(robot: usize, grasping: bool) -> InteractionGroups {
    let own =
        (FIRST_ROBOT_BIT as usize + robot < 32).then(|| 1u32 << (FIRST_ROBOT_BIT as usize + robot));
    let memberships = own.unwrap_or(!(GROUND | OBJECT));
    let mut filter = !own.unwrap_or(0);
    if grasping {
        filter &= !OBJECT;
    }
    InteractionGroups::new(
        Group::from_bits_retain(memberships),
        Group::from_bits_retain(filter),
        InteractionTestMode::And,
    )
}

/// Sets the collision groups of every collider the world inserted (`owners`): `robots` are the
/// robot names in insertion order, `grasping` the bodies welded to the object, `parent` each
/// collider's body.
pub(crate) fn assign_collision_groups(
    colliders: &mut ColliderSet,
    owners: &HashMap<ColliderHandle, Body>,
    robots: &[&str],
    grasping: &HashSet<RigidBodyHandle>,
) {
    for (&h, owner) in owners {
        let Some(c) = colliders.get_mut(h) else {
            continue;
        };
        let groups = match owner {
            Body::Ground => InteractionGroups::new(
                Group::from_bits_retain(GROUND),
                Group::ALL,
                InteractionTestMode::And,
            ),
            Body::Object => InteractionGroups::new(
                Group::from_bits_retain(OBJECT),
                Group::ALL,
                InteractionTestMode::And,
            ),
            Body::Link { robot, .. } => {
                let index = robots.iter().position(|r| r == robot).unwrap_or(usize::MAX);
                let welded = c.parent().is_some_and(|b| grasping.contains(&b));
                link_groups(index, welded)
            }
        };
        c.set_collision_groups(groups);
    }
}

/// A friction pad's collider ([`crate::pad`]) touches the object only: member of the object's
/// counterpart group, filtered to the object.
pub(crate) fn assign_pad_groups(colliders: &mut ColliderSet, pad: ColliderHandle) {
    if let Some(c) = colliders.get_mut(pad) {
        c.set_collision_groups(InteractionGroups::new(
            Group::from_bits_retain(PAD),
            Group::from_bits_retain(OBJECT),
            InteractionTestMode::And,
        ));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn g(bits: u32) -> InteractionGroups {
        InteractionGroups::new(
            Group::from_bits_retain(bits),
            Group::ALL,
            InteractionTestMode::And,
        )
    }

    #[test]
    fn the_group_rules() {
        let (a0, a1, a0_grip, b0) = (
            link_groups(0, false),
            link_groups(0, false),
            link_groups(0, true),
            link_groups(1, false),
        );
        let (ground, object) = (g(GROUND), g(OBJECT));
        assert!(!a0.test_and(a1), "links of one robot");
        assert!(!a0.test_and(a0_grip), "links of one robot");
        assert!(a0.test_and(b0) && a0_grip.test_and(b0), "across robots");
        assert!(!a0_grip.test_and(object), "grasping link and object");
        assert!(a0.test_and(object) && b0.test_and(object), "arm–object");
        assert!(
            a0.test_and(ground) && a0_grip.test_and(ground),
            "arm–ground"
        );
        assert!(object.test_and(ground));
        // Robots past the 30th: unfiltered among themselves, still filtered against the object
        // when grasping, and still colliding with the first robots.
        let (x, y) = (link_groups(40, false), link_groups(41, true));
        assert!(x.test_and(y) && x.test_and(a0) && y.test_and(b0));
        assert!(!y.test_and(object) && x.test_and(object) && x.test_and(ground));
    }
}
