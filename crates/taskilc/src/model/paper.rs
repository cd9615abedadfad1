//! The paper's robots: the planar four-joint arm of Table I and the reconstructed hand-writing
//! robot of Section IV (Fig. 2).

use crate::model::{Joint, Link, ModelError, Robot};
use nalgebra::{Matrix3, Unit, Vector3};

/// Parameters of the reconstructed hand-writing robot `handwriting4` (Section IV, Fig. 2).
///
/// Table VI survived only in fragments (lengths of about 0.1 m, a mass of 0.102 kg), so the robot
/// is *reconstructed* in that spirit: links of about 0.1 m and 0.1 kg, with the whole circle of
/// eq. 28 reachable with margin and no joint but the pen tip near the paper.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HandwritingParams {
    /// l_1: height of joint 2 above the paper, the column's length (m).
    pub column_height: f64,
    /// Column mass (kg) and radius (m): a solid cylinder about the vertical.
    pub column_mass: f64,
    /// Column radius (m).
    pub column_radius: f64,
    /// l_2, l_3, l_4: lengths of the upper arm, forearm and pen (m).
    pub lengths: [f64; 3],
    /// Masses of links 2-4, uniform slender rods (kg).
    pub masses: [f64; 3],
    /// Gravity (m/s²), acting along -z.
    pub gravity: f64,
}

/// The default reconstruction: l_1 = 0.10 m; l_2, l_3, l_4 = 0.16, 0.14, 0.05 m; a 0.20 kg column
/// of radius 0.01 m; rods of 0.15, 0.12, 0.05 kg; g = 9.81 m/s².
pub const HANDWRITING4: HandwritingParams = HandwritingParams {
    column_height: 0.10,
    column_mass: 0.20,
    column_radius: 0.01,
    lengths: [0.16, 0.14, 0.05],
    masses: [0.15, 0.12, 0.05],
    gravity: 9.81,
};

impl Robot {
    /// The paper's planar four-joint arm with the parameters of Table I.
    ///
    /// | link | l (m) | l_c (m) | m (kg) | I_z (kg m²) |
    /// |---|---|---|---|---|
    /// | 1 | 0.28 | 0.14 | 1.407 | 9.758e-3 |
    /// | 2 | 0.28 | 0.14 | 1.078 | 7.370e-3 |
    /// | 3 | 0.095 | 0.0475 | 0.2423 | 2.004e-4 |
    /// | 4 | 0.09 | 0.045 | 0.02552 | 1.780e-5 |
    pub fn planar4() -> Self {
        Self::planar(
            "planar4",
            &PLANAR4_LENGTHS,
            &PLANAR4_COMS,
            &PLANAR4_MASSES,
            &PLANAR4_INERTIAS,
        )
        .expect("Table I parameters are valid")
    }

    /// The hand-writing robot of Section IV (Fig. 2) with the given parameters.
    ///
    /// Joint 1 turns the column about the vertical z axis through the base, which stands on the
    /// paper (z = 0). Joints 2-4 turn about horizontal axes (-y of the column frame, so that a
    /// positive angle raises the link), at the top of the column and at the ends of links 2 and
    /// 3; links 2-4 lie along their frames' x axes, so the arm moves in the vertical plane turned
    /// by q_1. The pen tip is at the end of link 4. Its height above the paper is eq. 25,
    /// `l_1 + l_2 sin q_2 + l_3 sin(q_2 + q_3) + l_4 sin(q_2 + q_3 + q_4)`, and its position on
    /// the paper `r (cos q_1, sin q_1)` with `r = l_2 cos q_2 + l_3 cos(q_2 + q_3) + l_4 cos(...)`.
    pub fn handwriting(p: &HandwritingParams) -> Result<Self, ModelError> {
        let horizontal = Unit::new_normalize(Vector3::new(0.0, -1.0, 0.0));
        let (height, m, r) = (p.column_height, p.column_mass, p.column_radius);
        let mut joints = vec![Joint {
            origin: Vector3::zeros(),
            rotation: Matrix3::identity(),
            axis: Vector3::z_axis(),
        }];
        // solid cylinder about its centre: I_zz = m r²/2, I_xx = I_yy = m (3 r² + height²)/12
        let across = m * (3.0 * r * r + height * height) / 12.0;
        let mut links = vec![Link {
            mass: m,
            com: Vector3::new(0.0, 0.0, height / 2.0),
            inertia: Matrix3::from_diagonal(&Vector3::new(across, across, m * r * r / 2.0)),
        }];
        let mut origin = Vector3::new(0.0, 0.0, height);
        for i in 0..3 {
            let (l, m) = (p.lengths[i], p.masses[i]);
            joints.push(Joint {
                origin,
                rotation: Matrix3::identity(),
                axis: horizontal,
            });
            // uniform slender rod along x: m l²/12 about the two axes across it
            links.push(Link {
                mass: m,
                com: Vector3::new(l / 2.0, 0.0, 0.0),
                inertia: Matrix3::from_diagonal(&Vector3::new(
                    0.0,
                    m * l * l / 12.0,
                    m * l * l / 12.0,
                )),
            });
            origin = Vector3::new(l, 0.0, 0.0);
        }
        Self::new(
            "handwriting4",
            joints,
            links,
            origin,
            Vector3::new(0.0, 0.0, -p.gravity),
        )
    }

    /// [`Robot::handwriting`] with the default reconstruction [`HANDWRITING4`].
    pub fn handwriting4() -> Self {
        Self::handwriting(&HANDWRITING4).expect("default parameters are valid")
    }
}

/// Table I: link lengths l_i (m).
pub const PLANAR4_LENGTHS: [f64; 4] = [0.28, 0.28, 0.095, 0.09];
/// Table I: distances l_ci from joint i to the centre of mass of link i (m).
pub const PLANAR4_COMS: [f64; 4] = [0.14, 0.14, 0.0475, 0.045];
/// Table I: link masses m_i (kg).
pub const PLANAR4_MASSES: [f64; 4] = [1.407, 1.078, 0.2423, 0.02552];
/// Table I: moments of inertia I_i about the centre of mass, axis normal to the plane (kg m²).
pub const PLANAR4_INERTIAS: [f64; 4] = [9.758e-3, 7.370e-3, 2.004e-4, 1.780e-5];
