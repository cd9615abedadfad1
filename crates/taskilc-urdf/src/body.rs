//! A rigid body's mass properties in a frame, merged about their combined centre of mass.

use nalgebra::{Matrix3, Rotation3, Vector3};

/// A rigid body's mass (kg), centre of mass (m) and inertia about it (kg m²), in one frame.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Body {
    pub(crate) mass: f64,
    pub(crate) com: Vector3<f64>,
    pub(crate) inertia: Matrix3<f64>,
}

impl Body {
    pub(crate) const EMPTY: Body = Body {
        mass: 0.0,
        com: Vector3::new(0.0, 0.0, 0.0),
        inertia: Matrix3::new(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
    };

    /// This body seen from a frame in which its own frame sits at `origin`, turned by `rotation`.
    pub(crate) fn moved(&self, rotation: &Matrix3<f64>, origin: &Vector3<f64>) -> Body {
        Body {
            mass: self.mass,
            com: rotation * self.com + origin,
            inertia: rotation * self.inertia * rotation.transpose(),
        }
    }

    /// The robot's link of this body: its inertia made symmetric (to round-off after the
    /// rotations that carried it into the link frame).
    pub(crate) fn link(&self) -> taskilc::Link {
        taskilc::Link {
            mass: self.mass,
            com: self.com,
            inertia: (self.inertia + self.inertia.transpose()) * 0.5,
        }
    }

    /// The two bodies as one rigid body: masses added, inertias carried to the combined centre
    /// of mass by the parallel-axis theorem.
    pub(crate) fn merged(&self, other: &Body) -> Body {
        // a massless, inertia-free part changes nothing (and leaves the numbers exact)
        let empty = |b: &Body| b.mass == 0.0 && b.inertia == Matrix3::zeros();
        if empty(other) {
            return *self;
        }
        if empty(self) {
            return *other;
        }
        let mass = self.mass + other.mass;
        if mass <= 0.0 {
            return Body {
                mass,
                com: Vector3::zeros(),
                inertia: self.inertia + other.inertia,
            };
        }
        let com = (self.com * self.mass + other.com * other.mass) / mass;
        let shift = |b: &Body| {
            let d = b.com - com;
            b.inertia + (Matrix3::identity() * d.norm_squared() - d * d.transpose()) * b.mass
        };
        Body {
            mass,
            com,
            inertia: shift(self) + shift(other),
        }
    }
}

/// A pose's translation and rotation (URDF `<origin xyz rpy>`).
pub(crate) fn pose(p: &urdf_rs::Pose) -> (Vector3<f64>, Matrix3<f64>) {
    (
        Vector3::from(p.xyz.0),
        *Rotation3::from_euler_angles(p.rpy[0], p.rpy[1], p.rpy[2]).matrix(),
    )
}

/// A link's own inertial parameters in its frame.
pub(crate) fn link_body(link: &urdf_rs::Link) -> Body {
    let i = &link.inertial;
    let (origin, rotation) = pose(&i.origin);
    let t = &i.inertia;
    let tensor = Matrix3::new(
        t.ixx, t.ixy, t.ixz, //
        t.ixy, t.iyy, t.iyz, //
        t.ixz, t.iyz, t.izz,
    );
    Body {
        mass: i.mass.value,
        com: origin,
        inertia: rotation * tensor * rotation.transpose(),
    }
}
