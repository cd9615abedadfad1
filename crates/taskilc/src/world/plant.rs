//! The simulated robot as it differs from the model the controller assumes: mismatched masses,
//! inertias and lengths, a payload at the tool, joint friction, and disturbance torques.
//!
//! The controller keeps the nominal [`Robot`]: the joint damping of eq. 21 comes from its
//! H(q(0)), the gravity compensation of eq. 26 from its g(q), the task position x and the
//! Jacobian J from its kinematics. The plant integrated by the simulator is the robot of
//! [`Mismatch::apply`], driven by the controller's torque plus [`Friction::torque`] plus the
//! disturbances of [`Disturbance`]:
//!
//! ```text
//! H'(q) q̈ + h'(q, q̇) = u + τ_f(q̇) + τ_d(t)          (eq. 1 of the true robot)
//! ```

use crate::math::random::{Rng, Stream};
use crate::model::JointVector;
use crate::model::{Link, ModelError, Robot};
use nalgebra::{Matrix3, Vector3};

/// Default regularising speed ε of the Coulomb friction's smooth sign (rad/s).
pub const DEFAULT_SMOOTHING_SPEED: f64 = 0.01;

/// Joint friction, the same law at every joint with its own coefficients:
///
/// ```text
/// τ_f,i = -b_i q̇_i - (F_c,i + F_s,i exp(-(q̇_i / v_s)²)) q̇_i / √(q̇_i² + ε²)
/// ```
///
/// viscous b (N m s/rad), Coulomb F_c (N m), Stribeck excess F_s (N m) decaying over the speed
/// v_s (rad/s), and in place of sign(q̇) the algebraic sigmoid of regularising speed ε (rad/s):
/// smooth (so that RK4 keeps its order), within 5.1 % of the full Coulomb torque above 3 ε and
/// 1 % above 7.1 ε, and a square root rather than a transcendental function (it is evaluated at
/// every joint in every RK4 stage). Its slope at rest, (F_c + F_s) / ε, is a damping the
/// step-size estimate includes. Every term opposes the motion: the friction power τ_f · q̇ is
/// never positive.
#[derive(Clone, Debug, PartialEq)]
pub struct Friction {
    /// Viscous coefficients b_i (N m s/rad).
    pub viscous: JointVector,
    /// Coulomb torques F_c,i (N m).
    pub coulomb: JointVector,
    /// Stribeck excess F_s,i at rest over the Coulomb level (N m); zeros for none.
    pub stribeck: JointVector,
    /// Stribeck speed v_s (rad/s).
    pub stribeck_speed: f64,
    /// Regularising speed ε of the smooth sign (rad/s).
    pub smoothing_speed: f64,
}

impl Friction {
    /// The friction torques at joint speeds `qdot` into `tau` (N m). Allocation-free.
    #[inline]
    pub fn torque(&self, qdot: &[f64], tau: &mut [f64]) {
        let (vs, eps2) = (
            self.stribeck_speed,
            self.smoothing_speed * self.smoothing_speed,
        );
        let n = qdot.len();
        let (b, fc) = (&self.viscous[..n], &self.coulomb[..n]);
        // the smooth sign of every joint first: a loop the compiler can vectorise
        for i in 0..n {
            let w = qdot[i];
            tau[i] = -b[i] * w - fc[i] * w / (w * w + eps2).sqrt();
        }
        if self.stribeck.iter().any(|&s| s != 0.0) {
            for i in 0..n {
                let w = qdot[i];
                let s = self.stribeck[i] * (-(w / vs) * (w / vs)).exp();
                tau[i] -= s * w / (w * w + eps2).sqrt();
            }
        }
    }

    /// The largest slope -∂τ_f,i/∂q̇_i of joint i, at rest: b_i + (F_c,i + F_s,i) / ε
    /// (N m s/rad), the damping the friction adds to the linearised loop.
    pub fn damping_at_rest(&self, i: usize) -> f64 {
        self.viscous[i] + (self.coulomb[i] + self.stribeck[i]) / self.smoothing_speed
    }
}

/// How the true robot differs from the nominal one. Factors multiply the nominal values; 1 and
/// 0 kg leave the robot as it is.
#[derive(Clone, Debug, PartialEq)]
pub struct Mismatch {
    /// Every link's mass and inertia tensor multiplied by this (a denser robot).
    pub mass_scale: f64,
    /// Per link: mass and inertia multiplied (empty: all 1).
    pub link_mass_scale: Vec<f64>,
    /// Per link: the inertia tensor about the centre of mass multiplied, the mass kept.
    pub link_inertia_scale: Vec<f64>,
    /// Per link: its geometry scaled about its joint at fixed mass: the next joint's origin (the
    /// tool, for the last link) and the centre of mass by the factor s, the inertia by s².
    pub link_length_scale: Vec<f64>,
    /// A point mass at the tool (kg).
    pub payload_kg: f64,
}

impl Default for Mismatch {
    fn default() -> Self {
        Self {
            mass_scale: 1.0,
            link_mass_scale: Vec::new(),
            link_inertia_scale: Vec::new(),
            link_length_scale: Vec::new(),
            payload_kg: 0.0,
        }
    }
}

impl Mismatch {
    /// True when the true robot is the nominal one.
    pub fn is_none(&self) -> bool {
        let ones = |v: &[f64]| v.iter().all(|&s| s == 1.0);
        self.mass_scale == 1.0
            && ones(&self.link_mass_scale)
            && ones(&self.link_inertia_scale)
            && ones(&self.link_length_scale)
            && self.payload_kg == 0.0
    }

    /// The true robot: `robot` with the factors applied link by link and the payload merged
    /// into the last link (its mass added, the centre of mass moved to the composite one, the
    /// inertia about it by the parallel-axis theorem). The task and name are kept. A factor
    /// list of another length than the chain's, or a factor that is not positive and finite, is
    /// refused. The joints' armature and damping are kept.
    pub fn apply(&self, robot: &Robot) -> Result<Robot, ModelError> {
        let n = robot.dof();
        for (what, list) in [
            ("link_mass_scale", &self.link_mass_scale),
            ("link_inertia_scale", &self.link_inertia_scale),
            ("link_length_scale", &self.link_length_scale),
        ] {
            if !list.is_empty() && list.len() != n {
                return Err(ModelError::Length {
                    what,
                    got: list.len(),
                    expected: n,
                });
            }
            if let Some(i) = list.iter().position(|s| !(*s > 0.0 && s.is_finite())) {
                return Err(ModelError::NotPositive {
                    what,
                    index: i,
                    value: list[i],
                });
            }
        }
        if !(self.mass_scale > 0.0 && self.mass_scale.is_finite()) {
            return Err(ModelError::NotPositive {
                what: "mass_scale",
                index: 0,
                value: self.mass_scale,
            });
        }
        if !(self.payload_kg >= 0.0 && self.payload_kg.is_finite()) {
            return Err(ModelError::NotPositive {
                what: "payload_kg",
                index: n - 1,
                value: self.payload_kg,
            });
        }
        let factor = |list: &[f64], i: usize| list.get(i).copied().unwrap_or(1.0);
        let mut joints = robot.joints().to_vec();
        let mut links: Vec<Link> = robot.links().to_vec();
        let mut tool = *robot.tool();
        for i in 0..n {
            let m = self.mass_scale * factor(&self.link_mass_scale, i);
            let s = factor(&self.link_length_scale, i);
            let l = &mut links[i];
            l.mass *= m;
            l.com *= s;
            l.inertia *= m * factor(&self.link_inertia_scale, i) * s * s;
            if i + 1 < n {
                joints[i + 1].origin *= s;
            } else {
                tool *= s;
            }
        }
        if self.payload_kg > 0.0 {
            let last = &mut links[n - 1];
            *last = with_point_mass(last, self.payload_kg, tool);
        }
        // the drives' armature and damping are not the links': kept as they are
        let true_robot = Robot::new(robot.name.clone(), joints, links, tool, *robot.gravity())?
            .with_armature(robot.armature())?
            .with_joint_damping(robot.joint_damping())?;
        Ok(true_robot.with_task(robot.task()))
    }
}

/// `link` with a point mass `p` (kg) added at `at` (link frame): the composite mass, centre of
/// mass, and inertia about the composite centre (parallel-axis theorem).
fn with_point_mass(link: &Link, p: f64, at: Vector3<f64>) -> Link {
    let m = link.mass + p;
    let com = (link.com * link.mass + at * p) / m;
    let shift = |d: Vector3<f64>| Matrix3::identity() * d.norm_squared() - d * d.transpose();
    Link {
        mass: m,
        com,
        inertia: link.inertia + shift(link.com - com) * link.mass + shift(at - com) * p,
    }
}

/// Disturbance torques at the joints: band-limited Gaussian noise, one part drawn the same in
/// every trial (a repeating disturbance, which learning can cancel) and one drawn anew per
/// trial (which it cannot).
///
/// Each joint's part is a first-order autoregressive sequence on the grid,
/// `d_{k+1} = a d_k + √(1 - a²) s w_k` with `a = exp(-2π f_c dt)` and w_k standard normal,
/// started from its stationary law: mean 0, standard deviation s at every sample, correlation
/// `a^|j-k|` (white noise through a first-order low-pass of cutoff f_c). The torque is held over
/// each grid interval.
#[derive(Clone, Debug, PartialEq)]
pub struct Disturbance {
    /// Standard deviation of the repeating part per joint (N m).
    pub repeating_nm: JointVector,
    /// Standard deviation of the part new in each trial per joint (N m).
    pub random_nm: JointVector,
    /// Cutoff f_c of both (Hz).
    pub bandwidth_hz: f64,
}

impl Disturbance {
    /// Writes trial `trial`'s disturbance into `table` (sample-major, `table[k * n + i]`, N m)
    /// for the grid step `dt`, from the experiment seed `seed`. Allocation-free.
    pub fn fill(&self, seed: u64, trial: usize, dt: f64, table: &mut [f64]) {
        let n = self.repeating_nm.len();
        table.fill(0.0);
        let a = (-std::f64::consts::TAU * self.bandwidth_hz * dt).exp();
        let b = (1.0 - a * a).sqrt();
        for (stream, index, scale) in [
            (Stream::RepeatingTorque, 0, &self.repeating_nm),
            (Stream::RandomTorque, trial as u64, &self.random_nm),
        ] {
            if scale.iter().all(|&s| s == 0.0) {
                continue;
            }
            let mut rng = Rng::new(seed, stream, index);
            for i in 0..n {
                let s = scale[i];
                let mut d = s * rng.normal();
                for k in 0..table.len() / n {
                    table[k * n + i] += d;
                    d = a * d + b * s * rng.normal();
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dynamics;
    use crate::kinematics::{self, RobotData};

    fn friction() -> Friction {
        Friction {
            viscous: JointVector::from_slice(&[0.1, 0.2]),
            coulomb: JointVector::from_slice(&[0.05, 0.0]),
            stribeck: JointVector::from_slice(&[0.02, 0.0]),
            stribeck_speed: 0.1,
            smoothing_speed: DEFAULT_SMOOTHING_SPEED,
        }
    }

    #[test]
    fn friction_opposes_motion_and_tends_to_the_coulomb_law() {
        let f = friction();
        let mut tau = [0.0; 2];
        for w in [-3.0, -0.2, -1e-4, 0.0, 1e-4, 0.05, 2.0] {
            f.torque(&[w, w], &mut tau);
            assert!(
                tau[0] * w <= 0.0 && tau[1] * w <= 0.0,
                "power at {w}: {tau:?}"
            );
        }
        // far above ε and v_s: viscous plus Coulomb, sign(q̇) up to 200/√(200² + 1)
        f.torque(&[2.0, 2.0], &mut tau);
        assert!((tau[0] - (-0.1 * 2.0 - 0.05)).abs() < 1e-6);
        assert!((tau[1] + 0.4).abs() < 1e-15);
        // at 3 ε the smooth sign is 3/√10 = 0.949 of the Coulomb level
        f.torque(&[0.03, 0.0], &mut tau);
        let stribeck = 0.02 * (-(0.03_f64 / 0.1).powi(2)).exp();
        let expected = -0.1 * 0.03 - (0.05 + stribeck) * 3.0 / 10f64.sqrt();
        assert!((tau[0] - expected).abs() < 1e-15, "{} {expected}", tau[0]);
        // at rest it is zero, and its slope there is the one the step estimate uses
        let h = 1e-7;
        f.torque(&[h, h], &mut tau);
        assert!((-tau[0] / h - f.damping_at_rest(0)).abs() < 1e-6 * f.damping_at_rest(0));
    }

    #[test]
    fn mass_scale_scales_the_inertia_matrix_and_gravity() {
        // H and g are linear in the masses and inertias: scaling all by 1.2 scales them by 1.2
        let robot = Robot::handwriting4();
        let heavy = Mismatch {
            mass_scale: 1.2,
            ..Default::default()
        }
        .apply(&robot)
        .unwrap();
        let q = [0.3, -0.4, 1.1, 0.7];
        let (mut w0, mut w1) = (RobotData::new(&robot), RobotData::new(&heavy));
        kinematics::forward_kinematics(&robot, &mut w0, &q);
        kinematics::forward_kinematics(&heavy, &mut w1, &q);
        dynamics::mass_matrix(&robot, &mut w0);
        dynamics::mass_matrix(&heavy, &mut w1);
        for i in 0..4 {
            for j in 0..4 {
                let (a, b) = (w0.mass_matrix(i, j), w1.mass_matrix(i, j));
                assert!((b - 1.2 * a).abs() < 1e-14 * a.abs().max(1e-3), "H[{i}{j}]");
            }
        }
        let (g0, g1) = (
            dynamics::gravity_torques(&robot, &mut w0),
            dynamics::gravity_torques(&heavy, &mut w1),
        );
        for i in 0..4 {
            assert!((g1[i] - 1.2 * g0[i]).abs() < 1e-13 * g0[i].abs().max(1.0));
        }
        assert!(Mismatch::default().is_none());
    }

    #[test]
    fn a_payload_adds_its_weight_at_the_tool() {
        // the gravity torque of joint i grows by p g × the horizontal lever from the joint axis
        // to the tool: g'(q) - g(q) = -J_tool^T (p g_vec)
        let robot = Robot::handwriting4();
        let p = 0.25;
        let loaded = Mismatch {
            payload_kg: p,
            ..Default::default()
        }
        .apply(&robot)
        .unwrap();
        assert!((loaded.total_mass() - robot.total_mass() - p).abs() < 1e-14);
        let q = [0.2, 0.9, -0.6, 0.4];
        let (mut w0, mut w1) = (RobotData::new(&robot), RobotData::new(&loaded));
        kinematics::forward_kinematics(&robot, &mut w0, &q);
        kinematics::forward_kinematics(&loaded, &mut w1, &q);
        let (g0, g1) = (
            dynamics::gravity_torques(&robot, &mut w0),
            dynamics::gravity_torques(&loaded, &mut w1),
        );
        let weight = robot.gravity() * p;
        for i in 0..4 {
            let expected = -w0.jac[i].dot(&weight);
            assert!((g1[i] - g0[i] - expected).abs() < 1e-12, "joint {i}");
        }
    }

    #[test]
    fn length_scale_moves_the_next_joint_and_the_tool() {
        // a planar arm with its second link 10 % longer: the tool at q = 0 moves out by 10 % of
        // that link's length
        let robot = Robot::planar4();
        let longer = Mismatch {
            link_length_scale: vec![1.0, 1.1, 1.0, 1.0],
            ..Default::default()
        }
        .apply(&robot)
        .unwrap();
        let q = [0.0; 4];
        let (mut w0, mut w1) = (RobotData::new(&robot), RobotData::new(&longer));
        kinematics::forward_kinematics(&robot, &mut w0, &q);
        kinematics::forward_kinematics(&longer, &mut w1, &q);
        let l2 = robot.joints()[2].origin.norm();
        assert!((w1.tool.x - w0.tool.x - 0.1 * l2).abs() < 1e-15);
        let bad = Mismatch {
            link_length_scale: vec![1.0, 0.0, 1.0, 1.0],
            ..Default::default()
        };
        assert!(matches!(
            bad.apply(&robot),
            Err(ModelError::NotPositive { index: 1, .. })
        ));
    }

    #[test]
    fn disturbances_have_their_variance_and_repeat_as_asked() {
        let d = Disturbance {
            repeating_nm: JointVector::from_slice(&[0.3, 0.0]),
            random_nm: JointVector::from_slice(&[0.0, 0.1]),
            bandwidth_hz: 5.0,
        };
        let (n, samples, dt) = (2, 200_000, 1e-3);
        let mut a = vec![0.0; n * samples];
        let mut b = vec![0.0; n * samples];
        d.fill(9, 1, dt, &mut a);
        d.fill(9, 2, dt, &mut b);
        // the repeating part is the same in trials 1 and 2, the random part is not
        assert!((0..samples).all(|k| a[k * n] == b[k * n]));
        assert!((0..samples).any(|k| a[k * n + 1] != b[k * n + 1]));
        // variance: an AR(1) with a = exp(-2π 5 Hz 1 ms) = 0.969 has about
        // N (1 - a) / (1 + a) = 3 200 independent samples in 200 s: the sample variance has a
        // relative standard error sqrt(2 / 3200) = 2.5 %; allow five of them
        for (i, s) in [(0, 0.3), (1, 0.1)] {
            let x: Vec<f64> = (0..samples).map(|k| a[k * n + i]).collect();
            let mean = x.iter().sum::<f64>() / samples as f64;
            let var = x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / samples as f64;
            assert!((var / (s * s) - 1.0).abs() < 0.125, "joint {i}: {var}");
            assert!(
                mean.abs() < 5.0 * s * (1.0 / 3200.0_f64).sqrt(),
                "joint {i}: {mean}"
            );
            // lag-one correlation a
            let c1 = (0..samples - 1)
                .map(|k| (x[k] - mean) * (x[k + 1] - mean))
                .sum::<f64>()
                / (samples - 1) as f64
                / var;
            let a = (-std::f64::consts::TAU * 5.0 * dt).exp();
            assert!((c1 - a).abs() < 0.01, "joint {i}: {c1} against {a}");
        }
    }
}
