//! The carried object: a homogeneous solid whose frame is at its centre of mass with the
//! shape's symmetry axes. Its shape is the dynamics crate's [`Geometry`] (the type of the URDF
//! collision shapes): a box (full extents), a cylinder (radius, length along z) or a sphere
//! (radius), centred on the object frame's origin; a mesh is refused (its mass properties are
//! not computed here). Its mass and inertia tensor are computed here once, and the same numbers
//! go to Rapier and to the load-distribution solver.

use loadshare_dynamics::Geometry;
use nalgebra::{Matrix3, Vector3};

use crate::error::WorldError;

/// The object is a mesh `filename`: its volume and inertia are not computed here.
fn mesh_refused(filename: &str) -> WorldError {
    WorldError::InvalidObject(format!(
        "a mesh (`{filename}`) cannot be the object: box, cylinder or sphere"
    ))
}

/// Every dimension of `shape` finite and > 0, and `shape` a solid (not a mesh).
fn check_shape(shape: &Geometry) -> Result<(), WorldError> {
    let dims: &[(&'static str, f64)] = match shape {
        Geometry::Box { size } => &[("size x", size.x), ("size y", size.y), ("size z", size.z)],
        Geometry::Cylinder { radius, length } => &[("radius", *radius), ("length", *length)],
        Geometry::Sphere { radius } => &[("radius", *radius)],
        Geometry::Mesh { filename, .. } => return Err(mesh_refused(filename)),
    };
    for &(what, value) in dims {
        if !(value.is_finite() && value > 0.0) {
            return Err(WorldError::InvalidObject(format!(
                "{what} = {value} m must be finite and > 0"
            )));
        }
    }
    Ok(())
}

/// Volume of a checked solid (m³): box `a b c`, cylinder `π r² L`, sphere `4/3 π r³`.
fn volume(shape: &Geometry) -> Result<f64, WorldError> {
    Ok(match shape {
        Geometry::Box { size } => size.x * size.y * size.z,
        Geometry::Cylinder { radius, length } => std::f64::consts::PI * radius * radius * length,
        Geometry::Sphere { radius } => 4.0 / 3.0 * std::f64::consts::PI * radius.powi(3),
        Geometry::Mesh { filename, .. } => return Err(mesh_refused(filename)),
    })
}

/// Rotational inertia of the homogeneous checked solid of mass `mass` (kg) about its centre, in
/// the object axes (kg·m²): box `m/12 · diag(b² + c², a² + c², a² + b²)`; cylinder
/// `diag(m(3r² + L²)/12, same, m r²/2)`; sphere `2/5 m r² · 1`.
fn inertia(shape: &Geometry, mass: f64) -> Result<Matrix3<f64>, WorldError> {
    Ok(match *shape {
        Geometry::Box { size } => {
            let (a, b, c) = (size.x * size.x, size.y * size.y, size.z * size.z);
            Matrix3::from_diagonal(&Vector3::new(b + c, a + c, a + b)) * (mass / 12.0)
        }
        Geometry::Cylinder { radius, length } => {
            let side = mass * (3.0 * radius * radius + length * length) / 12.0;
            Matrix3::from_diagonal(&Vector3::new(side, side, 0.5 * mass * radius * radius))
        }
        Geometry::Sphere { radius } => Matrix3::identity() * (0.4 * mass * radius * radius),
        Geometry::Mesh { ref filename, .. } => return Err(mesh_refused(filename)),
    })
}

/// How the object's mass is given.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ObjectMass {
    /// Total mass (kg).
    Mass(f64),
    /// Density (kg/m³): the mass is density × volume.
    Density(f64),
}

/// A validated object: shape, mass (kg) and inertia about the centre (kg·m², object axes).
#[derive(Clone, Debug, PartialEq)]
pub struct Object {
    shape: Geometry,
    mass: f64,
    inertia: Matrix3<f64>,
}

impl Object {
    /// An object of `shape` with mass given by `mass`. Errors when the shape is a mesh, or when
    /// a dimension or the mass is not finite and positive.
    pub fn new(shape: Geometry, mass: ObjectMass) -> Result<Self, WorldError> {
        check_shape(&shape)?;
        let m = match mass {
            ObjectMass::Mass(m) => m,
            ObjectMass::Density(rho) => {
                if !(rho.is_finite() && rho > 0.0) {
                    return Err(WorldError::InvalidObject(format!(
                        "density = {rho} kg/m³ must be finite and > 0"
                    )));
                }
                rho * volume(&shape)?
            }
        };
        if !(m.is_finite() && m > 0.0) {
            return Err(WorldError::InvalidObject(format!(
                "mass = {m} kg must be finite and > 0"
            )));
        }
        let inertia = inertia(&shape, m)?;
        Ok(Self {
            shape,
            mass: m,
            inertia,
        })
    }

    /// The shape (box, cylinder or sphere; never a mesh).
    pub fn shape(&self) -> &Geometry {
        &self.shape
    }

    /// Mass (kg).
    pub fn mass(&self) -> f64 {
        self.mass
    }

    /// Rotational inertia about the centre of mass, object axes (kg·m²).
    pub fn inertia(&self) -> &Matrix3<f64> {
        &self.inertia
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn density_and_inertia() {
        let o = Object::new(
            Geometry::Box {
                size: Vector3::new(0.3, 0.2, 0.1),
            },
            ObjectMass::Density(1000.0),
        )
        .unwrap();
        // 0.3·0.2·0.1 m³ of water: 6 kg (rounding of the product only).
        assert!((o.mass() - 6.0).abs() < 1e-12);
        // The box formula, rounding only.
        assert!((o.inertia()[(2, 2)] - 6.0 / 12.0 * (0.09 + 0.04)).abs() < 1e-15);
        let c = Geometry::Cylinder {
            radius: 0.1,
            length: 0.4,
        };
        // m r² / 2 = 2 · 0.01 / 2, rounding only.
        let cylinder = Object::new(c.clone(), ObjectMass::Mass(2.0)).unwrap();
        assert!((cylinder.inertia()[(2, 2)] - 0.01).abs() < 1e-15);
        assert!(Object::new(c, ObjectMass::Mass(-1.0)).is_err());
        assert!(Object::new(Geometry::Sphere { radius: f64::NAN }, ObjectMass::Mass(1.0)).is_err());
        let mesh = Geometry::Mesh {
            filename: "part.stl".into(),
            scale: Vector3::new(1.0, 1.0, 1.0),
            resolved: None,
        };
        assert!(matches!(
            Object::new(mesh, ObjectMass::Mass(1.0)),
            Err(WorldError::InvalidObject(m)) if m.contains("part.stl")
        ));
    }
}
