//! Joints: what a moving joint is ([`Joint`], [`JointType`], [`Axis`], [`JointLimits`]) and its
//! model, specialised by type and axis — the joint transform `J(q)` (Featherstone Table 4.1:
//! rotation `Rot(axis, q)` or translation `axis · q`), the motion subspace `S` (`(0, a)`
//! revolute, `(a, 0)` prismatic, linear first) and its uses in the algorithms.

use crate::fused::{compose, mac, mat_mul, rot_add};
use crate::motion::{Force, Motion};
use crate::placement::Placement;
use crate::so3::{axis_rotation, sin_cos};
use crate::spatial::ArticulatedInertia;
use nalgebra::{Matrix3, Vector3};

/// What the URDF said a moving joint is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum JointType {
    /// Revolute with position limits.
    Revolute,
    /// Revolute without position limits (one angle in `q`).
    Continuous,
    /// Translation along the axis.
    Prismatic,
}

/// The joint axis in the joint frame, specialised when it is a coordinate axis (most URDF
/// joints turn about ±x, ±y or ±z; the algorithms use this to skip work).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Axis {
    /// +x
    X,
    /// +y
    Y,
    /// +z
    Z,
    /// Any other unit vector (including -x, -y, -z), normalised.
    Other(Vector3<f64>),
}

impl Axis {
    /// The unit axis as a vector (joint frame).
    pub fn vector(&self) -> Vector3<f64> {
        match self {
            Axis::X => Vector3::x(),
            Axis::Y => Vector3::y(),
            Axis::Z => Vector3::z(),
            Axis::Other(v) => *v,
        }
    }
}

/// Position, velocity and effort limits of one joint. A bound that the URDF does not give is
/// infinite (`f64::INFINITY` / `f64::NEG_INFINITY`), never zero.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointLimits {
    /// Lower position bound (rad or m); `-inf` for continuous joints.
    pub lower: f64,
    /// Upper position bound (rad or m); `+inf` for continuous joints.
    pub upper: f64,
    /// Velocity bound (rad/s or m/s), `+inf` when absent.
    pub velocity: f64,
    /// Effort bound (N·m or N), `+inf` when absent.
    pub effort: f64,
}

/// One moving joint (one degree of freedom).
#[derive(Clone, Debug, PartialEq)]
pub struct Joint {
    /// URDF joint name.
    pub name: String,
    /// URDF type.
    pub joint_type: JointType,
    /// Index of the parent moving joint, `None` if the joint's parent link is welded to the world.
    pub parent: Option<usize>,
    /// Placement of this joint's frame (at `q = 0`) in the parent joint's frame (or in the world
    /// frame when `parent` is `None`). Fixed joints between the two are folded in.
    pub placement: Placement,
    /// Unit joint axis in the joint frame.
    pub axis: Axis,
    /// Limits (infinite where absent).
    pub limits: JointLimits,
    /// URDF `<dynamics damping>` (stored, not used by RNEA/CRBA/ABA, as in Pinocchio).
    pub damping: f64,
    /// URDF `<dynamics friction>` (stored, not used by RNEA/CRBA/ABA).
    pub friction: f64,
    /// Name of the URDF child link of this joint.
    pub child_link: String,
    /// If the URDF joint had a `<mimic>` tag: the joint it mimics. It is loaded as an independent
    /// joint regardless (Pinocchio's default).
    pub mimic_of: Option<String>,
}

/// Placement of joint `j`'s frame in its parent frame at position `q`:
/// `placement · J(q)` with `J(q)` the rotation `Rot(axis, q)` (revolute/continuous) or the
/// translation `axis · q` (prismatic). Coordinate axes take two-column shortcuts.
#[inline(always)]
pub(crate) fn joint_local_placement(j: &Joint, q: f64) -> Placement {
    let (s, c) = joint_sin_cos(j, q);
    joint_local_placement_sc::<false>(j, q, s, c)
}

/// `(sin q, cos q)` for a revolute or continuous joint, `(0, 1)` (unused) for a prismatic one.
#[inline(always)]
pub(crate) fn joint_sin_cos(j: &Joint, q: f64) -> (f64, f64) {
    match j.joint_type {
        JointType::Prismatic => (0.0, 1.0),
        JointType::Revolute | JointType::Continuous => sin_cos(q),
    }
}

/// [`joint_local_placement`] with `(s, c) = joint_sin_cos(j, q)` given; `F`: the AVX2/FMA
/// build's arithmetic ([`crate::fused`]).
#[inline(always)]
pub(crate) fn joint_local_placement_sc<const F: bool>(
    j: &Joint,
    q: f64,
    s: f64,
    c: f64,
) -> Placement {
    let pl = &j.placement;
    match j.joint_type {
        JointType::Prismatic => Placement {
            rotation: pl.rotation,
            translation: rot_add::<F>(&pl.rotation, &(j.axis.vector() * q), &pl.translation),
        },
        JointType::Revolute | JointType::Continuous => Placement {
            rotation: rotate_about_axis::<F>(&pl.rotation, &j.axis, s, c),
            translation: pl.translation,
        },
    }
}

/// World placement of joint `j`'s frame, `parent · placement · J(q)`, computed as
/// `(R_parent R_placement) Rot(axis, q)` so that an identity placement rotation (most URDF
/// joints) skips a 3×3 product and the joint rotation touches two columns only; with
/// `(s, c) = joint_sin_cos(j, q)` given (so that the sines and cosines of all joints can be
/// computed in one independent pass, off the placement chain). `F`: the AVX2/FMA build's
/// arithmetic ([`crate::fused`]).
#[inline(always)]
pub(crate) fn joint_world_placement_sc<const F: bool>(
    j: &Joint,
    parent: &Placement,
    q: f64,
    s: f64,
    c: f64,
) -> Placement {
    let pl = &j.placement;
    let base = if pl.rotation == Matrix3::identity() {
        parent.rotation
    } else {
        mat_mul::<F>(&parent.rotation, &pl.rotation)
    };
    let translation = rot_add::<F>(&parent.rotation, &pl.translation, &parent.translation);
    match j.joint_type {
        JointType::Prismatic => Placement {
            translation: rot_add::<F>(&base, &(j.axis.vector() * q), &translation),
            rotation: base,
        },
        JointType::Revolute | JointType::Continuous => Placement {
            rotation: rotate_about_axis::<F>(&base, &j.axis, s, c),
            translation,
        },
    }
}

/// The world placement of joint `j` on a placement chain, `oMparent · placement · J(q)`
/// ([`joint_world_placement_sc`]); in the AVX2/FMA build (`F`) a joint placement with a
/// rotation is first turned by the joint, off the chain, then composed with the parent
/// (Pinocchio's `oMi = oMparent · liMi`: one 3×3 product on the chain instead of two).
#[inline(always)]
pub(crate) fn chain_placement<const F: bool>(
    j: &Joint,
    parent: &Placement,
    q: f64,
    s: f64,
    c: f64,
) -> Placement {
    if F && j.placement.rotation != Matrix3::identity() {
        compose::<F>(parent, &joint_local_placement_sc::<F>(j, q, s, c))
    } else {
        joint_world_placement_sc::<F>(j, parent, q, s, c)
    }
}

/// `r · Rot(axis, angle)` given `(sin, cos)` of the angle; coordinate axes mix two columns.
/// (The other column is copied and the two new ones written in place: `Matrix3::from_columns`
/// is an out-of-line call through an iterator here, on the placement chain of every
/// algorithm.)
#[inline(always)]
fn rotate_about_axis<const F: bool>(r: &Matrix3<f64>, axis: &Axis, s: f64, c: f64) -> Matrix3<f64> {
    let mut m = *r;
    // `x c + y s` and `y c − x s` per entry of the two columns mixed.
    let turn = |x: f64, y: f64| (mac::<F>(x, c, y * s), mac::<F>(y, c, -(x * s)));
    // Columns (a, b) become (a c + b s, b c − a s): (1, 2) about x, (2, 0) about y, (0, 1)
    // about z (each a constant pair, so the entries stay in registers). In the portable build
    // these are the plain `a c + b s` and `b c − a s`, and `mat_mul` is nalgebra's product.
    let mut mix = |ka: usize, kb: usize| {
        for k in 0..3 {
            let (na, nb) = turn(r[(k, ka)], r[(k, kb)]);
            m[(k, ka)] = na;
            m[(k, kb)] = nb;
        }
    };
    match axis {
        Axis::X => mix(1, 2),
        Axis::Y => mix(2, 0),
        Axis::Z => mix(0, 1),
        Axis::Other(a) => return mat_mul::<F>(r, &axis_rotation(a, s, c)),
    }
    m
}

/// The joint motion `S q̇` in the joint frame (`S = (0, a)` revolute, `(a, 0)` prismatic).
#[inline(always)]
pub(crate) fn joint_motion(j: &Joint, qd: f64) -> Motion {
    let a = j.axis.vector() * qd;
    match j.joint_type {
        JointType::Prismatic => Motion::new(a, Vector3::zeros()),
        _ => Motion::new(Vector3::zeros(), a),
    }
}

/// `m + S x` (`x` a joint velocity or acceleration, [`joint_motion`]); in the AVX2/FMA build
/// (`F`) only the components the subspace moves are added (the other sums add zeros: the
/// same values, up to the sign of a zero).
#[inline(always)]
pub(crate) fn add_joint_motion<const F: bool>(m: &Motion, j: &Joint, x: f64) -> Motion {
    if !F {
        return *m + joint_motion(j, x);
    }
    let mut r = *m;
    let v = match j.joint_type {
        JointType::Prismatic => &mut r.linear,
        _ => &mut r.angular,
    };
    match j.axis {
        Axis::X => v.x += x,
        Axis::Y => v.y += x,
        Axis::Z => v.z += x,
        Axis::Other(a) => *v += a * x,
    }
    r
}

/// `v × S x` ([`Motion::cross`] with the joint motion `S x`); in the AVX2/FMA build (`F`)
/// without the products by the subspace's zero components (the same values, up to the sign
/// of a zero): for a revolute joint about `e_k`, `(v_l × e_k x, ω × e_k x)`; prismatic,
/// `(ω × e_k x, 0)`.
#[inline(always)]
pub(crate) fn cross_joint_motion<const F: bool>(v: &Motion, j: &Joint, x: f64) -> Motion {
    if !F {
        return v.cross(&joint_motion(j, x));
    }
    // a × (e_k x) for the coordinate axis k.
    let cross_axis = |a: &Vector3<f64>| match j.axis {
        Axis::X => Vector3::new(0.0, a.z * x, -(a.y * x)),
        Axis::Y => Vector3::new(-(a.z * x), 0.0, a.x * x),
        Axis::Z => Vector3::new(a.y * x, -(a.x * x), 0.0),
        Axis::Other(e) => crate::fused::cross::<F>(a, &(e * x)),
    };
    match j.joint_type {
        JointType::Prismatic => Motion::new(cross_axis(&v.angular), Vector3::zeros()),
        _ => Motion::new(cross_axis(&v.linear), cross_axis(&v.angular)),
    }
}

/// `Sᵀ f` for the joint's motion subspace in the joint frame (one component for x/y/z axes).
#[inline(always)]
pub(crate) fn joint_project(j: &Joint, f: &Force) -> f64 {
    let v = match j.joint_type {
        JointType::Prismatic => &f.linear,
        _ => &f.angular,
    };
    match j.axis {
        Axis::X => v.x,
        Axis::Y => v.y,
        Axis::Z => v.z,
        Axis::Other(a) => a.dot(v),
    }
}

/// `I S` (a force-like 6-vector) for an articulated inertia `I` and the joint's subspace `S`.
#[inline(always)]
pub(crate) fn articulated_times_subspace(j: &Joint, ia: &ArticulatedInertia) -> Force {
    match j.joint_type {
        JointType::Prismatic => {
            let a = j.axis.vector();
            Force::new(ia.a * a, ia.b.tr_mul(&a))
        }
        _ => match j.axis {
            Axis::X => Force::new(ia.b.column(0).into_owned(), ia.c.column(0).into_owned()),
            Axis::Y => Force::new(ia.b.column(1).into_owned(), ia.c.column(1).into_owned()),
            Axis::Z => Force::new(ia.b.column(2).into_owned(), ia.c.column(2).into_owned()),
            Axis::Other(a) => Force::new(ia.b * a, ia.c * a),
        },
    }
}

/// The joint's motion subspace column `S` expressed in world coordinates (at the world origin)
/// given the joint's world placement `x`: revolute `(p × R a, R a)`, prismatic `(R a, 0)`.
#[inline(always)]
pub(crate) fn world_subspace(j: &Joint, x: &Placement) -> Motion {
    let ra = match j.axis {
        Axis::X => x.rotation.column(0).into_owned(),
        Axis::Y => x.rotation.column(1).into_owned(),
        Axis::Z => x.rotation.column(2).into_owned(),
        Axis::Other(a) => x.rotation * a,
    };
    match j.joint_type {
        JointType::Prismatic => Motion::new(ra, Vector3::zeros()),
        _ => Motion::new(x.translation.cross(&ra), ra),
    }
}
