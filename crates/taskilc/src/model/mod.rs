//! Robot model: the immutable parameters of a serial chain of revolute joints.
//!
//! # Conventions
//!
//! | quantity | convention |
//! |---|---|
//! | frames | world frame fixed at the base; link `i` frame moves with joint `i` |
//! | joint `i` | placed at `origin` (m) in the frame of link `i-1` (world for `i = 0`), fixed rotation `rotation`, then a rotation by `q_i` about the unit `axis` (in the joint frame) |
//! | angles | relative joint angles in radians (degrees only in experiment files) |
//! | links | mass (kg), centre of mass (m, link frame), inertia tensor about the centre of mass (kg m², link frame) |
//! | task | the tool point (m, last link frame); the task coordinates x are 2 or 3 of its world components ([`Task`], default x and y) |
//! | gravity | acceleration vector in the world frame (m/s²), e.g. `[0, 0, -9.81]` |
//! | ordering | joints from base to tip, `q = (q_1, ..., q_n)` |
//!
//! [`Robot`] is never modified by an algorithm: every result goes into a
//! [`RobotData`](crate::kinematics::RobotData) (the Model/Data split of Pinocchio).

pub mod jvec;
pub mod limits;
pub mod paper;
mod terms;

pub use jvec::{JointVector, MAX_DOF, State};
pub use limits::JointLimits;
pub use paper::{
    HANDWRITING4, HandwritingParams, PLANAR4_COMS, PLANAR4_INERTIAS, PLANAR4_LENGTHS,
    PLANAR4_MASSES,
};

use nalgebra::{Matrix3, Unit, Vector3};

/// One revolute joint and where it sits on its parent link.
#[derive(Clone, Debug, PartialEq)]
pub struct Joint {
    /// Position of the joint in the parent link frame (m).
    pub origin: Vector3<f64>,
    /// Fixed rotation from the parent link frame to the joint frame at q = 0.
    pub rotation: Matrix3<f64>,
    /// Rotation axis in the joint frame (unit vector).
    pub axis: Unit<Vector3<f64>>,
}

/// Inertial parameters of the link moved by a joint.
#[derive(Clone, Debug, PartialEq)]
pub struct Link {
    /// Mass (kg).
    pub mass: f64,
    /// Centre of mass in the link frame (m).
    pub com: Vector3<f64>,
    /// Inertia tensor about the centre of mass, link frame (kg m²).
    pub inertia: Matrix3<f64>,
}

/// Why a set of robot parameters was refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ModelError {
    /// No joints, or more than [`MAX_DOF`].
    #[error("a chain needs between 1 and {MAX_DOF} joints, got {0}")]
    JointCount(usize),
    /// Lists of different lengths.
    #[error("{what} has {got} entries, expected {expected}")]
    Length {
        /// Which list.
        what: &'static str,
        /// Its length.
        got: usize,
        /// The number of joints.
        expected: usize,
    },
    /// A mass, length or inertia that must be positive is not.
    #[error("{what} of link {} = {value} must be positive and finite", index + 1)]
    NotPositive {
        /// Which parameter.
        what: &'static str,
        /// Zero-based joint index.
        index: usize,
        /// The value given.
        value: f64,
    },
    /// A link or the joint that moves it is malformed: a non-finite centre of mass or inertia
    /// entry, an inertia tensor that is not symmetric positive semi-definite, a non-finite joint
    /// origin or fixed rotation, a fixed rotation that is not a proper rotation, a joint axis
    /// that is not a finite unit vector.
    #[error("link {}: {reason}", index + 1)]
    BadLink {
        /// Zero-based link index.
        index: usize,
        /// What is wrong.
        reason: String,
    },
    /// A joint's armature or damping is negative or not finite.
    #[error("{what} of joint {} = {value} must be finite and not negative", index + 1)]
    Negative {
        /// `"armature"` or `"damping"`.
        what: &'static str,
        /// Zero-based joint index.
        index: usize,
        /// The value given.
        value: f64,
    },
    /// The tool point or the gravity vector has a non-finite entry.
    #[error("{what} = [{}, {}, {}] must be finite", value[0], value[1], value[2])]
    NotFinite {
        /// `"tool"` or `"gravity"`.
        what: &'static str,
        /// The vector given.
        value: [f64; 3],
    },
}

/// Which world components of the tool point form the task coordinates x, in order: 2 or 3 of
/// x, y, z (m = 2 or 3 in eq. 2). Task vectors (x, x_d, v, ...) are 3-vectors whose first m
/// components are the task's and whose others are zero.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Task {
    coords: [usize; 3],
    dim: usize,
}

impl Task {
    /// The world x and y (the paper's task).
    pub const XY: Task = Task {
        coords: [0, 1, 2],
        dim: 2,
    };
    /// The world x, y and z.
    pub const XYZ: Task = Task {
        coords: [0, 1, 2],
        dim: 3,
    };

    /// A task of the world components `coords` (0 = x, 1 = y, 2 = z), 2 or 3 of them, each
    /// once; `None` otherwise.
    pub fn new(coords: &[usize]) -> Option<Task> {
        let ok = (2..=3).contains(&coords.len())
            && coords.iter().all(|&c| c < 3)
            && (0..coords.len()).all(|i| !coords[..i].contains(&coords[i]));
        ok.then(|| {
            let mut all = [0, 1, 2];
            all[..coords.len()].copy_from_slice(coords);
            if coords.len() == 2 {
                all[2] = 3 - coords[0] - coords[1];
            }
            Task {
                coords: all,
                dim: coords.len(),
            }
        })
    }

    /// m, the number of task coordinates.
    #[inline]
    pub fn dim(&self) -> usize {
        self.dim
    }

    /// The world components that form the task, in order.
    pub fn coords(&self) -> &[usize] {
        &self.coords[..self.dim]
    }

    /// Their names, e.g. `["x", "y"]`.
    pub fn names(&self) -> Vec<&'static str> {
        self.coords().iter().map(|&c| ["x", "y", "z"][c]).collect()
    }

    /// The task vector of a world vector w: component i is w's component `coords[i]` for i < m,
    /// zero beyond.
    #[inline]
    pub fn select(&self, w: &Vector3<f64>) -> Vector3<f64> {
        let mut t = Vector3::zeros();
        for i in 0..self.dim {
            t[i] = w[self.coords[i]];
        }
        t
    }

    /// The world vector whose task part is t (Sᵀ t for the selection S): what J_worldᵀ turns into
    /// Jᵀ t.
    #[inline]
    pub fn to_world(&self, t: &Vector3<f64>) -> Vector3<f64> {
        let mut w = Vector3::zeros();
        for i in 0..self.dim {
            w[self.coords[i]] = t[i];
        }
        w
    }
}

/// A serial chain of revolute joints: immutable parameters only.
#[derive(Clone, Debug, PartialEq)]
pub struct Robot {
    /// Short name (`planar4`, ...).
    pub name: String,
    joints: Vec<Joint>,
    links: Vec<Link>,
    tool: Vector3<f64>,
    gravity: Vector3<f64>,
    planar_z: bool,
    hints: Vec<JointHints>,
    turntable: bool,
    task: Task,
    armature: JointVector,
    damping: JointVector,
}

/// Structure of a joint that the kinematics exploits: which coordinate axis it turns about (if
/// any), whether its fixed rotation is the identity, whether its link's inertia is diagonal.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct JointHints {
    /// `Some((k, sign))` if the axis is `sign * e_k`.
    pub axis: Option<(usize, f64)>,
    /// The fixed rotation is exactly the identity.
    pub identity_rotation: bool,
    /// The link inertia tensor is diagonal in the link frame.
    pub diagonal_inertia: bool,
}

impl Robot {
    /// Builds a chain and checks it. Refuses, with the [`ModelError`] named:
    ///
    /// - no joints or more than [`MAX_DOF`] ([`JointCount`](ModelError::JointCount));
    /// - a number of links different from the number of joints ([`Length`](ModelError::Length));
    /// - a mass that is not positive and finite ([`NotPositive`](ModelError::NotPositive));
    /// - a non-finite centre of mass or inertia entry, an inertia tensor that is not symmetric
    ///   (to 1e-12 relative) or has a negative eigenvalue (below -1e-9 relative) or principal
    ///   moments that break the triangle inequality I_a + I_b >= I_c (to 1e-9), a non-finite
    ///   joint origin or fixed rotation, a fixed rotation that is not a proper rotation (R^T R = I
    ///   and det R = 1, to 1e-9), a joint axis that is not a finite unit vector (to 1e-9)
    ///   ([`BadLink`](ModelError::BadLink), with the joint's index);
    /// - a non-finite tool point or gravity vector ([`NotFinite`](ModelError::NotFinite)).
    pub fn new(
        name: impl Into<String>,
        joints: Vec<Joint>,
        links: Vec<Link>,
        tool: Vector3<f64>,
        gravity: Vector3<f64>,
    ) -> Result<Self, ModelError> {
        let n = joints.len();
        if n == 0 || n > MAX_DOF {
            return Err(ModelError::JointCount(n));
        }
        if links.len() != n {
            return Err(ModelError::Length {
                what: "links",
                got: links.len(),
                expected: n,
            });
        }
        for (i, l) in links.iter().enumerate() {
            if !(l.mass > 0.0 && l.mass.is_finite()) {
                return Err(ModelError::NotPositive {
                    what: "mass",
                    index: i,
                    value: l.mass,
                });
            }
            if !l.com.iter().chain(l.inertia.iter()).all(|x| x.is_finite()) {
                return Err(ModelError::BadLink {
                    index: i,
                    reason: "non-finite centre of mass or inertia".into(),
                });
            }
            let asym = (l.inertia - l.inertia.transpose()).amax();
            if asym > 1e-12 * l.inertia.amax().max(1e-300) {
                return Err(ModelError::BadLink {
                    index: i,
                    reason: "inertia tensor is not symmetric".into(),
                });
            }
            // a bounded iteration: absurd (finite) entries must be refused, not hang
            let Some(eig) = nalgebra::SymmetricEigen::try_new(l.inertia, f64::EPSILON, 10_000)
                .map(|e| e.eigenvalues)
                .filter(|e| e.iter().all(|x| x.is_finite()))
            else {
                return Err(ModelError::BadLink {
                    index: i,
                    reason: "inertia tensor too large to examine".into(),
                });
            };
            if eig.min() < -1e-9 * l.inertia.amax() {
                return Err(ModelError::BadLink {
                    index: i,
                    reason: format!("inertia tensor has a negative eigenvalue {:e}", eig.min()),
                });
            }
            // a real body's principal moments satisfy I_a + I_b >= I_c for every ordering
            let (a, b, c) = (eig[0], eig[1], eig[2]);
            let scale = 1e-9 * l.inertia.amax();
            if a + b < c - scale || b + c < a - scale || a + c < b - scale {
                return Err(ModelError::BadLink {
                    index: i,
                    reason: format!(
                        "inertia tensor breaks the triangle inequality: principal moments {a:e}, {b:e}, {c:e} (no rigid body has one exceeding the sum of the other two)"
                    ),
                });
            }
        }
        for (i, j) in joints.iter().enumerate() {
            let bad = |reason: &str| {
                Err(ModelError::BadLink {
                    index: i,
                    reason: reason.into(),
                })
            };
            if !j
                .origin
                .iter()
                .chain(j.rotation.iter())
                .all(|x| x.is_finite())
            {
                return bad("non-finite joint placement");
            }
            let r = &j.rotation;
            if (r.transpose() * r - Matrix3::identity()).amax() > 1e-9
                || (r.determinant() - 1.0).abs() > 1e-9
            {
                return bad("the fixed rotation is not a proper rotation matrix");
            }
            let axis = j.axis.as_ref();
            if !(axis.iter().all(|x| x.is_finite()) && (axis.norm() - 1.0).abs() <= 1e-9) {
                return bad("the joint axis is not a finite unit vector");
            }
        }
        for (what, v) in [("tool", &tool), ("gravity", &gravity)] {
            if !v.iter().all(|x| x.is_finite()) {
                return Err(ModelError::NotFinite {
                    what,
                    value: [v.x, v.y, v.z],
                });
            }
        }
        let z = Vector3::z();
        let planar_z = joints.iter().all(|j| {
            (j.rotation - Matrix3::identity()).amax() == 0.0
                && (j.axis.into_inner() - z).amax() == 0.0
                && j.origin.z == 0.0
        }) && gravity.x == 0.0
            && gravity.y == 0.0;
        let hints: Vec<JointHints> = joints
            .iter()
            .zip(&links)
            .map(|(j, l)| {
                let a = j.axis.into_inner();
                let axis = (0..3).find_map(|k| {
                    let others_zero = (0..3).all(|m| m == k || a[m] == 0.0);
                    (others_zero && a[k].abs() == 1.0).then_some((k, a[k]))
                });
                let i = &l.inertia;
                JointHints {
                    axis,
                    identity_rotation: j.rotation == Matrix3::identity(),
                    diagonal_inertia: i[(0, 1)] == 0.0
                        && i[(0, 2)] == 0.0
                        && i[(1, 2)] == 0.0
                        && i[(1, 0)] == 0.0
                        && i[(2, 0)] == 0.0
                        && i[(2, 1)] == 0.0,
                }
            })
            .collect();
        let turntable = Self::detect_turntable(&joints, &links, &hints, &tool, &gravity);
        Ok(Self {
            name: name.into(),
            joints,
            links,
            tool,
            gravity,
            planar_z,
            hints,
            turntable,
            task: Task::XY,
            armature: JointVector::zeros(n),
            damping: JointVector::zeros(n),
        })
    }

    /// A planar chain in the horizontal x-y plane: every joint about world z, link `i` along its
    /// own x axis with length `lengths[i]`, centre of mass at `coms[i]` on that axis, moment of
    /// inertia `inertias_z[i]` about the vertical through the centre of mass; no gravity in the
    /// plane. The tool point is the tip of the last link.
    ///
    /// Refuses, with the [`ModelError`] named: no lengths or more than [`MAX_DOF`]
    /// ([`JointCount`](ModelError::JointCount)); `coms`, `masses` or `inertias_z` of another
    /// length than `lengths` ([`Length`](ModelError::Length), naming the list); a length, mass or
    /// moment of inertia that is not positive and finite ([`NotPositive`](ModelError::NotPositive),
    /// naming the list); a non-finite centre of mass ([`BadLink`](ModelError::BadLink)).
    pub fn planar(
        name: impl Into<String>,
        lengths: &[f64],
        coms: &[f64],
        masses: &[f64],
        inertias_z: &[f64],
    ) -> Result<Self, ModelError> {
        let n = lengths.len();
        if n == 0 || n > MAX_DOF {
            return Err(ModelError::JointCount(n));
        }
        for (what, v) in [
            ("coms", coms),
            ("masses", masses),
            ("inertias_z", inertias_z),
        ] {
            if v.len() != n {
                return Err(ModelError::Length {
                    what,
                    got: v.len(),
                    expected: n,
                });
            }
        }
        for (what, v) in [
            ("lengths", lengths),
            ("masses", masses),
            ("inertias_z", inertias_z),
        ] {
            if let Some((index, &value)) = v
                .iter()
                .enumerate()
                .find(|(_, x)| !(**x > 0.0 && x.is_finite()))
            {
                return Err(ModelError::NotPositive { what, index, value });
            }
        }
        let mut joints = Vec::with_capacity(n);
        let mut links = Vec::with_capacity(n);
        for i in 0..n {
            let origin = if i == 0 {
                Vector3::zeros()
            } else {
                Vector3::new(lengths[i - 1], 0.0, 0.0)
            };
            joints.push(Joint {
                origin,
                rotation: Matrix3::identity(),
                axis: Vector3::z_axis(),
            });
            // a thin bar along x: no inertia about its own axis, Iz about the other two
            links.push(Link {
                mass: masses[i],
                com: Vector3::new(coms[i], 0.0, 0.0),
                inertia: Matrix3::from_diagonal(&Vector3::new(0.0, inertias_z[i], inertias_z[i])),
            });
        }
        Self::new(
            name,
            joints,
            links,
            Vector3::new(lengths[n - 1], 0.0, 0.0),
            Vector3::zeros(),
        )
    }

    /// Number of joints.
    pub fn dof(&self) -> usize {
        self.joints.len()
    }
    pub(crate) fn hints(&self) -> &[JointHints] {
        &self.hints
    }

    /// A turntable carrying a planar chain (the hand-writing robot's shape): joint 1 about world
    /// +z through the base, joints 2..n about parallel horizontal axes (±y of their frames, no
    /// fixed rotations), joint 2 on the vertical axis, every origin, centre of mass and the
    /// tool in the links' x-z planes, diagonal inertias, gravity along z.
    fn detect_turntable(
        joints: &[Joint],
        links: &[Link],
        hints: &[JointHints],
        tool: &Vector3<f64>,
        gravity: &Vector3<f64>,
    ) -> bool {
        let n = joints.len();
        n >= 2
            && hints[0].identity_rotation
            && hints[0].axis == Some((2, 1.0))
            && joints[0].origin.x == 0.0
            && joints[0].origin.y == 0.0
            && joints[1].origin.x == 0.0
            && joints[1].origin.y == 0.0
            && (1..n).all(|i| {
                hints[i].identity_rotation
                    && matches!(hints[i].axis, Some((1, _)))
                    && hints[i].diagonal_inertia
                    && joints[i].origin.y == 0.0
                    && links[i].com.y == 0.0
            })
            && tool.y == 0.0
            && gravity.x == 0.0
            && gravity.y == 0.0
    }

    /// The task: which world components of the tool point are the task coordinates.
    pub fn task(&self) -> Task {
        self.task
    }
    /// The same robot with another task.
    pub fn with_task(mut self, task: Task) -> Self {
        self.task = task;
        self
    }

    /// True for a turntable carrying a planar chain (see the hand-writing robot).
    pub fn is_turntable(&self) -> bool {
        self.turntable
    }
    /// The joints, base to tip.
    pub fn joints(&self) -> &[Joint] {
        &self.joints
    }
    /// The links, base to tip.
    pub fn links(&self) -> &[Link] {
        &self.links
    }
    /// Tool point in the last link frame (m).
    pub fn tool(&self) -> &Vector3<f64> {
        &self.tool
    }
    /// Gravity acceleration in the world frame (m/s²).
    pub fn gravity(&self) -> &Vector3<f64> {
        &self.gravity
    }
    /// True when every joint turns about world z with no fixed rotation and no offset along z and
    /// gravity has no in-plane part: the chain moves in the x-y plane.
    pub fn is_planar_z(&self) -> bool {
        self.planar_z
    }
    /// The same robot with the planar specialisation switched off, so that the general spatial
    /// algorithms run (for checking one against the other).
    pub fn without_planar_specialisation(mut self) -> Self {
        self.planar_z = false;
        self
    }
    /// Sum of the distances between consecutive joints and to the tool: an upper bound on reach
    /// (m).
    pub fn reach(&self) -> f64 {
        self.joints
            .iter()
            .skip(1)
            .map(|j| j.origin.norm())
            .sum::<f64>()
            + self.tool.norm()
    }
    /// Total mass (kg).
    pub fn total_mass(&self) -> f64 {
        self.links.iter().map(|l| l.mass).sum()
    }
}
