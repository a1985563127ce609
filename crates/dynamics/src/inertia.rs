//! Rigid-body inertia of one body in the compact form Pinocchio's `Inertia` uses: mass,
//! centre of mass and rotational inertia about the centre of mass (kg, m, kg·m²), with how it
//! moves between frames and how two bodies merge (the URDF loader's fixed joints and the
//! reduced models' locked joints both merge bodies this way).

use crate::motion::{Force, Motion};
use crate::placement::Placement;
use nalgebra::{Matrix3, Vector3};

/// Rigid-body inertia: mass, centre of mass and rotational inertia about the centre of mass,
/// all expressed in the frame of the joint that carries the body.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Inertia {
    /// Mass (kg), ≥ 0.
    pub mass: f64,
    /// Centre of mass (m), in the carrying joint's frame.
    pub com: Vector3<f64>,
    /// Rotational inertia about the centre of mass (kg·m²), axes of the carrying joint's frame.
    pub inertia: Matrix3<f64>,
}

impl Inertia {
    /// A massless body.
    pub fn zero() -> Self {
        Self {
            mass: 0.0,
            com: Vector3::zeros(),
            inertia: Matrix3::zeros(),
        }
    }

    /// This inertia (expressed in frame B) expressed in frame A, where
    /// `x_a = placement · x_b`: `c' = R c + p`, `I' = R I Rᵀ`.
    pub fn transformed(&self, placement: &Placement) -> Inertia {
        let r = &placement.rotation;
        Inertia {
            mass: self.mass,
            com: r * self.com + placement.translation,
            inertia: r * self.inertia * r.transpose(),
        }
    }

    /// Adds `b` (in the same frame): combined mass, centre of mass, and rotational inertia
    /// about the combined centre of mass (parallel-axis theorem), written as Pinocchio's
    /// `Inertia::operator+=`: `I = Ia + Ib + (ma mb / m) (|d|² E − d dᵀ)`, `d = ca − cb`.
    pub fn add(&mut self, b: &Inertia) {
        let m = self.mass + b.mass;
        let m_inv = 1.0 / m.max(f64::EPSILON);
        let d = self.com - b.com;
        self.com = self.com * (self.mass * m_inv) + b.com * (b.mass * m_inv);
        let k = self.mass * b.mass * m_inv;
        self.inertia +=
            b.inertia + (Matrix3::identity() * d.norm_squared() - d * d.transpose()) * k;
        self.mass = m;
    }

    /// Merges body `b` into this one ([`Inertia::add`]) unless `b` is exactly massless and
    /// inertialess (which would only add rounding): how a fixed or locked joint's child body
    /// joins its carrier.
    pub fn merge(&mut self, b: &Inertia) {
        if b.mass != 0.0 || b.inertia != Matrix3::zeros() {
            self.add(b);
        }
    }

    /// Momentum of the body moving with `m`, from `(m, c, I_c)` directly (no conversion):
    /// `f = m (v − c × ω)`, `n = I_c ω + c × f` (Pinocchio's `Inertia * Motion`).
    #[inline(always)]
    pub fn apply(&self, m: &Motion) -> Force {
        let linear = (m.linear - self.com.cross(&m.angular)) * self.mass;
        Force {
            angular: self.inertia * m.angular + self.com.cross(&linear),
            linear,
        }
    }
}
