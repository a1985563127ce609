//! Errors of model construction: loading a URDF ([`crate::urdf`]), reducing a model
//! ([`crate::reduce`]) and looking up joints and frames by name.
//!
//! Every variant names the element at fault (link, joint, attribute, file); none of the
//! loader's code paths panic on bad input.

use std::path::PathBuf;

pub use loadshare_numfmt::{Num, Nums};

/// Why a [`crate::Model`] could not be built, or a name could not be found in it.
///
/// Display rule: every message is complete — it includes its cause (the I/O error, the error
/// inside the file) — so [`std::error::Error::source`] is `None` for every variant and a
/// caller prints the message alone. [`ModelError::cause`] gives the error inside a file.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ModelError {
    /// The URDF file could not be read.
    #[error("cannot read URDF file {}: {error}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The I/O error (in the message; not a `source()`).
        error: std::io::Error,
    },
    /// Any other error, found while loading this file (`error` says what and where).
    #[error("in URDF file {}: {error}", path.display())]
    InFile {
        /// The file.
        path: PathBuf,
        /// The error in the file's contents (in the message; not a `source()`).
        error: Box<ModelError>,
    },
    /// The URDF text is larger than [`crate::UrdfLimits::max_bytes`].
    #[error("URDF is {found} bytes, more than the limit of {limit} bytes (UrdfLimits::max_bytes)")]
    TooLarge {
        /// The limit (bytes).
        limit: usize,
        /// The size found (bytes).
        found: u64,
    },
    /// Elements nest deeper than [`crate::UrdfLimits::max_depth`] (`<robot>` is level 1; a URDF
    /// needs about 5 levels).
    #[error(
        "URDF nests elements deeper than the limit of {limit} levels (UrdfLimits::max_depth): <{element}> at line {line} is at level {}",
        limit + 1
    )]
    TooDeep {
        /// The limit (levels).
        limit: usize,
        /// The first element beyond the limit.
        element: String,
        /// Its line (1-based).
        line: usize,
    },
    /// More XML nodes (elements, attributes, comments, processing instructions, CDATA sections)
    /// than [`crate::UrdfLimits::max_nodes`].
    #[error(
        "URDF has more than {limit} XML nodes (elements, attributes, comments; UrdfLimits::max_nodes): the limit is passed at line {line}"
    )]
    TooManyNodes {
        /// The limit.
        limit: usize,
        /// Line (1-based) where the limit is passed.
        line: usize,
    },
    /// More `<joint>`s than [`crate::UrdfLimits::max_joints`] (or more `<link>`s than one more
    /// than that).
    #[error(
        "URDF has {found} <{what}> elements, more than the limit of {limit} (UrdfLimits::max_joints)"
    )]
    TooMany {
        /// `joint` or `link`.
        what: &'static str,
        /// The limit (for links: `max_joints + 1`).
        limit: usize,
        /// How many the document has.
        found: usize,
    },
    /// A finite number outside the physically meaningful range the loader accepts (see
    /// the `urdf` module docs, "Magnitude bounds").
    #[error(
        "URDF {element}: attribute {attribute}=\"{value}\" is outside the accepted range |x| <= {}{unit}",
        Num(*limit)
    )]
    OutOfRange {
        /// Where (e.g. `link "forearm" <inertial> <origin>`).
        element: String,
        /// The attribute name.
        attribute: String,
        /// The attribute text (its first 80 characters and `…` if longer).
        value: String,
        /// The largest magnitude accepted.
        limit: f64,
        /// Unit, with a leading space (e.g. `" m"`), or empty.
        unit: &'static str,
    },
    /// The text is not well-formed XML.
    #[error("URDF is not well-formed XML: {message}")]
    Xml {
        /// Parser message (with line and column).
        message: String,
    },
    /// The document element is not `<robot>`.
    #[error("URDF root element is <{found}>, expected <robot>")]
    NotARobot {
        /// The name of the root element found.
        found: String,
    },
    /// A required element or attribute is missing.
    #[error("URDF {element}: missing {what}")]
    Missing {
        /// Where (e.g. `joint "elbow"`).
        element: String,
        /// What is missing (e.g. `<parent link=...>`).
        what: String,
    },
    /// A number could not be parsed, has the wrong count of components, or is NaN/infinite.
    #[error("URDF {element}: attribute {attribute}=\"{value}\" is not {expected}")]
    InvalidNumber {
        /// Where (e.g. `link "forearm" <inertial><origin>`).
        element: String,
        /// The attribute name.
        attribute: String,
        /// The attribute text (its first 80 characters and `…` if longer).
        value: String,
        /// What was expected (e.g. `3 finite numbers`).
        expected: String,
    },
    /// The `<robot>` has no `<link>`.
    #[error("URDF robot \"{robot}\" has no <link>")]
    NoLinks {
        /// Robot name.
        robot: String,
    },
    /// Two links share a name.
    #[error("URDF: duplicate link name \"{name}\"")]
    DuplicateLink {
        /// The name.
        name: String,
    },
    /// Two joints share a name.
    #[error("URDF: duplicate joint name \"{name}\"")]
    DuplicateJoint {
        /// The name.
        name: String,
    },
    /// A joint refers to a link that does not exist.
    #[error("URDF joint \"{joint}\": {role} link \"{link}\" does not exist")]
    UnknownLink {
        /// The joint.
        joint: String,
        /// `parent` or `child`.
        role: &'static str,
        /// The missing link name.
        link: String,
    },
    /// A link is the child of two joints.
    #[error("URDF link \"{link}\" is the child of two joints, \"{first}\" and \"{second}\"")]
    MultipleParents {
        /// The link.
        link: String,
        /// First joint naming it as child.
        first: String,
        /// Second joint naming it as child.
        second: String,
    },
    /// More than one link has no parent joint.
    #[error(
        "URDF has {count} root links (links that are no joint's child), e.g. \"{first}\" and \"{second}\"; expected one"
    )]
    MultipleRoots {
        /// How many roots.
        count: usize,
        /// First root (in file order).
        first: String,
        /// Second root (in file order).
        second: String,
    },
    /// The joints form a cycle (detected at this joint).
    #[error("URDF joints form a cycle through joint \"{joint}\" (link \"{link}\")")]
    Cycle {
        /// A joint on the cycle.
        joint: String,
        /// Its child link.
        link: String,
    },
    /// A joint type this crate does not model.
    #[error(
        "URDF joint \"{joint}\" has type \"{joint_type}\", which is not supported (only revolute, continuous, prismatic and fixed; a floating base is not modelled)"
    )]
    UnsupportedJointType {
        /// The joint.
        joint: String,
        /// The URDF type string.
        joint_type: String,
    },
    /// A revolute/continuous/prismatic joint with a zero `<axis>`.
    #[error("URDF joint \"{joint}\": <axis xyz> is the zero vector")]
    ZeroAxis {
        /// The joint.
        joint: String,
    },
    /// Lower position limit above the upper one.
    #[error(
        "URDF joint \"{joint}\": lower limit {} > upper limit {}",
        Num(*lower),
        Num(*upper)
    )]
    InvalidLimits {
        /// The joint.
        joint: String,
        /// Lower bound.
        lower: f64,
        /// Upper bound.
        upper: f64,
    },
    /// A negative velocity or effort bound.
    #[error("URDF joint \"{joint}\": <limit {which}> is negative ({})", Num(*value))]
    NegativeLimit {
        /// The joint.
        joint: String,
        /// `velocity` or `effort`.
        which: &'static str,
        /// The value.
        value: f64,
    },
    /// A negative link mass.
    #[error("URDF link \"{link}\": negative mass {} kg", Num(*mass))]
    NegativeMass {
        /// The link.
        link: String,
        /// The mass.
        mass: f64,
    },
    /// The inertia tensor has a negative principal moment.
    #[error(
        "URDF link \"{link}\": inertia tensor is not positive semi-definite (principal moments {} kg·m²)",
        Nums(moments)
    )]
    InertiaNotPositive {
        /// The link.
        link: String,
        /// Principal moments (eigenvalues), ascending.
        moments: [f64; 3],
    },
    /// The principal moments violate the triangle inequality `a + b >= c`.
    #[error(
        "URDF link \"{link}\": principal moments {} kg·m² violate the triangle inequality a + b >= c (no rigid body has this inertia)",
        Nums(moments)
    )]
    InertiaTriangle {
        /// The link.
        link: String,
        /// Principal moments (eigenvalues), ascending.
        moments: [f64; 3],
    },
    /// A `<collision>` shape dimension (`<box size>`, `<cylinder radius/length>`,
    /// `<sphere radius>`) that is zero or negative (non-finite ones are
    /// [`ModelError::InvalidNumber`]).
    #[error(
        "URDF link \"{link}\": <collision> <{shape} {attribute}=\"{value}\"> is not positive (every dimension must be > 0 m)"
    )]
    NonPositiveDimension {
        /// The link.
        link: String,
        /// `box`, `cylinder` or `sphere`.
        shape: &'static str,
        /// `size`, `radius` or `length`.
        attribute: &'static str,
        /// The attribute text.
        value: String,
    },
    /// No moving joint of this name.
    #[error("robot \"{robot}\" has no moving joint \"{name}\"{hint}")]
    UnknownJoint {
        /// Robot name.
        robot: String,
        /// The name looked up.
        name: String,
        /// A "did you mean" hint, or empty.
        hint: String,
    },
    /// No frame of this name.
    #[error("robot \"{robot}\" has no frame \"{name}\"{hint}")]
    UnknownFrame {
        /// Robot name.
        robot: String,
        /// The name looked up.
        name: String,
        /// A "did you mean" hint, or empty.
        hint: String,
    },
    /// The same joint was given twice to [`crate::Model::reduced`].
    #[error("joint \"{joint}\" is locked twice")]
    DuplicateLock {
        /// The joint.
        joint: String,
    },
    /// A lock value that is NaN or infinite.
    #[error("joint \"{joint}\": lock value {} is not finite", Num(*value))]
    NonFiniteLock {
        /// The joint.
        joint: String,
        /// The value.
        value: f64,
    },
}

impl ModelError {
    /// The error without its file wrapper ([`ModelError::InFile`]): what went wrong.
    pub fn cause(&self) -> &ModelError {
        match self {
            ModelError::InFile { error, .. } => error.cause(),
            other => other,
        }
    }
}

/// A "did you mean" hint for a name not found among `candidates` (empty if nothing is close).
pub(crate) fn did_you_mean<'a>(name: &str, candidates: impl Iterator<Item = &'a str>) -> String {
    let mut best: Option<(usize, &str)> = None;
    for c in candidates {
        let d = edit_distance(name, c);
        if best.is_none_or(|(bd, _)| d < bd) {
            best = Some((d, c));
        }
    }
    match best {
        Some((d, c)) if d <= (name.chars().count() / 3).max(2) => {
            format!(" (did you mean \"{c}\"?)")
        }
        _ => String::new(),
    }
}

/// Levenshtein distance (characters).
fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut prev: Vec<usize> = (0..=b.len()).collect();
    let mut cur = vec![0; b.len() + 1];
    for (i, ca) in a.chars().enumerate() {
        cur[0] = i + 1;
        for (j, cb) in b.iter().enumerate() {
            let sub = prev[j] + usize::from(ca != *cb);
            cur[j + 1] = sub.min(prev[j + 1] + 1).min(cur[j] + 1);
        }
        std::mem::swap(&mut prev, &mut cur);
    }
    prev[b.len()]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_for_people() {
        let cases = [
            (0.0, "0"),
            (150.0, "150"),
            (-0.004095, "-0.004095"),
            (1e308, "1e308"),
            (-2.5e-7, "-2.5e-7"),
            (1e6, "1e6"),
            (123456.0, "123456"),
            (f64::INFINITY, "inf"),
        ];
        for (x, want) in cases {
            assert_eq!(Num(x).to_string(), want);
        }
        assert_eq!(Nums(&[0.0, 0.0, 0.004095]).to_string(), "0, 0, 0.004095");
    }

    #[test]
    fn edit_distance_basics() {
        assert_eq!(edit_distance("tool0", "tool0"), 0);
        assert_eq!(edit_distance("tool", "tool0"), 1);
        assert_eq!(edit_distance("kitten", "sitting"), 3);
        assert_eq!(
            did_you_mean("tol0", ["base", "tool0"].into_iter()),
            " (did you mean \"tool0\"?)"
        );
        assert_eq!(did_you_mean("zzzzzzzz", ["base", "tool0"].into_iter()), "");
    }
}
