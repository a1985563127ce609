//! Reduced models: chosen joints locked (frozen) at given values, like Pinocchio's
//! `buildReducedModel` — the usual way to drop a gripper's fingers from an arm's dynamics.
//!
//! Locking joint `i` at `q_i` turns it into a fixed joint whose placement is the joint's
//! placement at `q_i`: `X_i = placement_i · motion_i(q_i)` (revolute/continuous: rotation by
//! `q_i` rad about the axis, prismatic: translation by `q_i` m along it). Then, exactly as the
//! URDF loader merges fixed joints:
//! - the locked joint's body is expressed in the frame of the nearest kept ancestor joint and
//!   added to that joint's body (combined mass, centre of mass, parallel-axis inertia), or to
//!   [`Model::universe_inertia`] if no ancestor is kept;
//! - the children of a locked joint hang from that kept ancestor, their placements composed
//!   with `X_i`;
//! - every frame carried by the locked joint is re-attached to the kept ancestor with its
//!   placement composed with `X_i`; the locked joint's own frame becomes a
//!   [`FrameKind::FixedJoint`] frame. No frame is lost.
//! - every collision shape carried by the locked joint is re-attached the same way (its
//!   [`Collision::placement`](crate::Collision::placement) composed with `X_i`), so its world
//!   pose is unchanged at any configuration that has the locked joints at their lock values.
//! - Kept joints keep their relative order and are renumbered `0..n'`; `subtree_end` is
//!   rebuilt. A [`Diagnostic`] records each locked joint and its value.

use crate::error::ModelError;
use crate::joint::{Joint, joint_local_placement};
use crate::model::{Collision, Diagnostic, Frame, FrameKind, Model, Visual, compute_subtree_end};
use crate::placement::Placement;

impl Model {
    /// A new model with the joints named in `locked` frozen at the given values (rad or m,
    /// one number per joint, also for continuous joints); see the `reduce` module docs.
    ///
    /// Errors: [`ModelError::UnknownJoint`] for a name that is not a moving joint,
    /// [`ModelError::DuplicateLock`] for a joint given twice, [`ModelError::NonFiniteLock`]
    /// for a NaN or infinite value. A value outside the joint's limits is accepted (as in
    /// Pinocchio) with a diagnostic.
    pub fn reduced(&self, locked: &[(&str, f64)]) -> Result<Model, ModelError> {
        let n = self.nv();
        let mut lock: Vec<Option<f64>> = vec![None; n];
        let mut diagnostics = self.diagnostics.clone();
        for &(name, value) in locked {
            let i = self.find_joint(name)?;
            if !value.is_finite() {
                return Err(ModelError::NonFiniteLock {
                    joint: name.to_string(),
                    value,
                });
            }
            if lock[i].is_some() {
                return Err(ModelError::DuplicateLock {
                    joint: name.to_string(),
                });
            }
            lock[i] = Some(value);
            let l = &self.joints[i].limits;
            let outside = if value < l.lower || value > l.upper {
                format!(" (outside its limits [{}, {}])", l.lower, l.upper)
            } else {
                String::new()
            };
            diagnostics.push(Diagnostic {
                element: name.to_string(),
                message: format!("joint locked at {value}{outside}: merged into its parent body"),
            });
        }

        let mut joints: Vec<Joint> = Vec::with_capacity(n);
        let mut bodies = Vec::with_capacity(n);
        let mut universe = self.universe_inertia;
        // For each old joint: the kept joint (new index) whose frame carries its (moved) frame,
        // and the placement of the old joint frame in that frame.
        let mut attach: Vec<(Option<usize>, Placement)> = Vec::with_capacity(n);
        for (i, j) in self.joints.iter().enumerate() {
            let (carrier, x_parent) = match j.parent {
                Some(p) => attach[p],
                None => (None, Placement::identity()),
            };
            match lock[i] {
                None => {
                    let k = joints.len();
                    let mut kept = j.clone();
                    kept.parent = carrier;
                    kept.placement = x_parent.compose(&j.placement);
                    joints.push(kept);
                    bodies.push(self.bodies[i]);
                    attach.push((Some(k), Placement::identity()));
                }
                Some(q) => {
                    // `placement · J(q)`, the joint frame at `q` in its old parent's frame.
                    let x = x_parent.compose(&joint_local_placement(j, q));
                    let body = self.bodies[i].transformed(&x);
                    match carrier {
                        Some(k) => bodies[k].merge(&body),
                        None => universe.merge(&body),
                    }
                    attach.push((carrier, x));
                }
            }
        }
        let frames = self
            .frames
            .iter()
            .map(|f| {
                let (parent_joint, placement) = rehome(&attach, f.parent_joint, &f.placement);
                let locked_joint_frame = f.parent_joint.is_some_and(|i| {
                    lock[i].is_some() && f.kind == FrameKind::Joint && f.name == self.joints[i].name
                });
                Frame {
                    parent_joint,
                    placement,
                    kind: if locked_joint_frame {
                        FrameKind::FixedJoint
                    } else {
                        f.kind
                    },
                    ..f.clone()
                }
            })
            .collect();
        let collisions = self
            .collisions
            .iter()
            .map(|c| {
                let (parent_joint, placement) = rehome(&attach, c.parent_joint, &c.placement);
                Collision {
                    parent_joint,
                    placement,
                    ..c.clone()
                }
            })
            .collect();
        let visuals = self
            .visuals
            .iter()
            .map(|v| {
                let (parent_joint, placement) = rehome(&attach, v.parent_joint, &v.placement);
                Visual {
                    parent_joint,
                    placement,
                    ..v.clone()
                }
            })
            .collect();
        let subtree_end = compute_subtree_end(&joints);
        Ok(Model {
            name: self.name.clone(),
            root_link: self.root_link.clone(),
            joints,
            bodies,
            universe_inertia: universe,
            subtree_end,
            frames,
            links: self.links.clone(),
            collisions,
            visuals,
            diagnostics,
        })
    }

    /// [`Model::reduced`] with each named joint locked at 0 clamped into its position limits
    /// (`0.0.clamp(lower, upper)`), e.g. a gripper's fingers closed (the CLI's `--lock`).
    pub fn reduced_at_zero(&self, names: &[&str]) -> Result<Model, ModelError> {
        let mut locked = Vec::with_capacity(names.len());
        for &name in names {
            let l = &self.joints[self.find_joint(name)?].limits;
            locked.push((name, 0.0f64.max(l.lower).min(l.upper)));
        }
        self.reduced(&locked)
    }
}

/// Where something attached to old joint `parent_joint` (`None`: the world) at `placement`
/// hangs in the reduced model: `attach[i] = (kept carrier, X)` places old joint frame `i` in
/// its kept carrier's frame, so the new placement is `X · placement`.
fn rehome(
    attach: &[(Option<usize>, Placement)],
    parent_joint: Option<usize>,
    placement: &Placement,
) -> (Option<usize>, Placement) {
    match parent_joint {
        Some(i) => {
            let (carrier, x) = attach[i];
            (carrier, x.compose(placement))
        }
        None => (None, *placement),
    }
}
