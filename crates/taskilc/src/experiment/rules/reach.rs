//! The geometry rules: the start posture on the paper and inside its joint limits, a task whose
//! coordinates the arm can move, and a desired path inside the arm's reach ([`Reach`]).

use crate::error::{ExperimentError, list};
use crate::experiment::{CONSTRAINT_TOLERANCE, Experiment};
use crate::kinematics::{self, RobotData};
use crate::model::Robot;
use nalgebra::Vector3;

/// Points of the desired path checked against the arm's reach.
pub(super) const REACH_SAMPLES: usize = 4000;

/// Largest angle noise and reset error accepted (deg): beyond, the posture is no longer the
/// experiment's.
pub const MAX_ANGLE_ERROR_DEG: f64 = 10.0;

/// The refusal of a start posture `q0_deg` (deg) that puts the pen `phi` (m) off the paper.
pub fn off_the_paper(q0_deg: &[f64], phi: f64) -> ExperimentError {
    ExperimentError::new(
        "initial.q0_deg",
        list(q0_deg),
        format!(
            "puts the pen {:.3e} m {} the paper (it must be within {CONSTRAINT_TOLERANCE:e} m)",
            phi.abs(),
            if phi > 0.0 { "above" } else { "below" }
        ),
    )
}

/// The task coordinate the arm cannot move at posture q (J of rank below m there), if any.
pub(super) fn immobile_coordinate(e: &Experiment, q: &[f64]) -> Option<&'static str> {
    let mut ws = RobotData::new(&e.robot);
    kinematics::forward_kinematics(&e.robot, &mut ws, q);
    let (m, n) = (ws.task_dim(), e.robot.dof());
    let j = nalgebra::DMatrix::from_fn(m, n, |r, c| ws.task_jacobian(r, c));
    let eig = nalgebra::SymmetricEigen::try_new(&j * j.transpose(), f64::EPSILON, 10_000)?;
    let (lo, hi) = (eig.eigenvalues.min(), eig.eigenvalues.max());
    if !(lo <= 1e-12 * hi || hi == 0.0) {
        return None;
    }
    // the direction it cannot move in: the weakest eigenvector's largest component
    let v = eig.eigenvectors.column(eig.eigenvalues.imin());
    Some(e.robot.task().names()[v.iamax()])
}

/// The task's coordinates must be ones the arm can move: a coordinate it cannot move at q(0)
/// nor at two postures turned 0.3 rad away (a planar chain's z, say) is refused; one it cannot
/// move at q(0) only is a singular start, warned about.
pub(super) fn task_reachable(e: &Experiment) -> Result<(), ExperimentError> {
    let Some(name) = immobile_coordinate(e, &e.q0) else {
        return Ok(());
    };
    let turned = |sign: f64| -> Vec<f64> {
        (e.q0.iter().enumerate())
            .map(|(i, q)| q + sign * if i % 2 == 0 { 0.3 } else { -0.3 })
            .collect()
    };
    if immobile_coordinate(e, &turned(1.0)).is_some()
        && immobile_coordinate(e, &turned(-1.0)).is_some()
    {
        return Err(ExperimentError::new(
            "task.coordinates",
            format!("{:?}", e.robot.task().names()),
            format!(
                "the arm cannot move its tool along {name:?} (the task Jacobian has rank below {} at q(0) and at postures around it): choose coordinates it can move in",
                e.robot.task().dim()
            ),
        ));
    }
    Ok(())
}

/// With enforced limits, q(0) must lie within every joint's range.
pub(super) fn start_in_limits(e: &Experiment) -> Result<(), ExperimentError> {
    let Some(l) = e.limits.as_ref().filter(|l| l.enforce) else {
        return Ok(());
    };
    if let Some((i, q, lo, hi)) = outside_range(e, l) {
        return Err(ExperimentError::new(
            format!("initial.q0_deg[{}]", i + 1),
            format!("{:.4}", q.to_degrees()),
            format!(
                "is outside the joint's range [{:.4}, {:.4}] deg, which robot.limits = \"enforce\" keeps",
                lo.to_degrees(),
                hi.to_degrees()
            ),
        ));
    }
    Ok(())
}

/// The first joint whose q(0) is outside its range: (index, q, lower, upper).
pub(super) fn outside_range(
    e: &Experiment,
    l: &crate::model::JointLimits,
) -> Option<(usize, f64, f64, f64)> {
    e.q0.iter()
        .zip(&l.position)
        .enumerate()
        .find_map(|(i, (&q, r))| match r {
            Some((lo, hi)) if q < *lo || q > *hi => Some((i, q, *lo, *hi)),
            _ => None,
        })
}

/// How far the task point p lies inside the reach the rules check paths against (m): positive
/// inside, negative outside (the same necessary condition as the refusal of an unreachable
/// path, a ball or annulus around the base or joint 2).
pub fn reach_margin(e: &Experiment, p: Vector3<f64>) -> f64 {
    let reach = Reach::of(&e.robot, e.contact.map(|c| c.constraint.offset));
    let d = reach.distance(p);
    (reach.r_out - d).min(d - reach.r_in)
}

/// A task point as a refusal shows it, e.g. `(0.1000, 0.4000) m`.
pub(super) fn point(robot: &Robot, p: &Vector3<f64>) -> String {
    let parts: Vec<String> = (0..robot.task().dim())
        .map(|i| format!("{:.4}", p[i]))
        .collect();
    format!("({}) m", parts.join(", "))
}

/// The desired path against the arm's reach: a polyline's vertices one by one, then the path
/// sampled at [`REACH_SAMPLES`] points of [0, T], each finite and inside [`Reach`].
pub(super) fn reach(e: &Experiment) -> Result<(), ExperimentError> {
    let reach = Reach::of(&e.robot, e.contact.map(|c| c.constraint.offset));
    let kind = e.motion.kind();
    let outside = |p: Vector3<f64>| {
        format!(
            "is {:.4} m from {}, outside the arm's reach of {:.4} to {:.4} m",
            reach.distance(p),
            reach.from,
            reach.r_in,
            reach.r_out
        )
    };
    for (i, &v) in e.motion.vertices().iter().enumerate() {
        if !reach.contains(v) {
            return Err(ExperimentError::new(
                format!("motion.{kind}.vertices_m[{}]", i + 1),
                point(&e.robot, &v),
                outside(v),
            ));
        }
    }
    let duration = e.motion.duration();
    for i in 0..=REACH_SAMPLES {
        let t = duration * i as f64 / REACH_SAMPLES as f64;
        let (x_d, xdot_d) = e.motion.desired(t);
        if !(x_d.iter().chain(xdot_d.iter()).all(|x| x.is_finite())) {
            return Err(ExperimentError::about(
                format!("motion.{kind}"),
                format!("the desired motion at t = {t:.3} s is not finite"),
            ));
        }
        let m = e.robot.task().dim();
        if x_d
            .iter()
            .skip(m)
            .chain(xdot_d.iter().skip(m))
            .any(|c| *c != 0.0)
        {
            return Err(ExperimentError::about(
                format!("motion.{kind}"),
                format!(
                    "the desired point at t = {t:.3} s has a component beyond the task's {m} coordinates ({:?}): it must be zero",
                    x_d.as_slice()
                ),
            ));
        }
        if !reach.contains(x_d) {
            return Err(ExperimentError::about(
                format!("motion.{kind}"),
                format!(
                    "the desired point at t = {t:.3} s, {}, {}",
                    point(&e.robot, &x_d),
                    outside(x_d)
                ),
            ));
        }
    }
    Ok(())
}

/// A region the tool can reach: for a chain moving in the x-y plane the annulus
/// `r_in <= |x - p_1| <= r_out` around joint 1, with the distances l_i between consecutive joint
/// axes (and to the tool), `r_out = Σ l_i`, `r_in = max(0, 2 max l_i - Σ l_i)`; for a spatial
/// chain a ball around the first joint the others turn about (joint 2, when it sits on joint 1's
/// axis) or around the base, cut by the contact plane if there is one. Necessary, not sufficient.
pub(super) struct Reach {
    task: crate::model::Task,
    center: Vector3<f64>,
    height: Option<f64>,
    r_in: f64,
    r_out: f64,
    from: &'static str,
}

impl Reach {
    fn of(robot: &Robot, plane_height: Option<f64>) -> Self {
        let joints = robot.joints();
        if robot.is_planar_z() {
            let xy = |v: &Vector3<f64>| v.xy().norm();
            let lengths: Vec<f64> = joints
                .iter()
                .skip(1)
                .map(|j| xy(&j.origin))
                .chain([xy(robot.tool())])
                .collect();
            let r_out: f64 = lengths.iter().sum();
            let longest = lengths.iter().fold(0.0_f64, |a, &b| a.max(b));
            return Self {
                task: robot.task(),
                center: joints[0].origin,
                height: None,
                r_in: (2.0 * longest - r_out).max(0.0),
                r_out,
                from: "the base",
            };
        }
        // joint 2 at q = 0, if it sits on joint 1's axis
        let axis = joints[0].rotation * joints[0].axis.into_inner();
        let j2 = joints
            .get(1)
            .map(|j| joints[0].origin + joints[0].rotation * j.origin);
        let on_axis = j2.filter(|p| (p - joints[0].origin).cross(&axis).norm() < 1e-12);
        let (center, r_out, from) = match on_axis {
            Some(c) => (
                c,
                joints.iter().skip(2).map(|j| j.origin.norm()).sum::<f64>() + robot.tool().norm(),
                "joint 2",
            ),
            None => (
                joints[0].origin,
                robot.reach() + joints[0].origin.norm(),
                "the base",
            ),
        };
        Self {
            task: robot.task(),
            center,
            height: plane_height,
            r_in: 0.0,
            r_out,
            from,
        }
    }

    /// Distance of the task point p from the centre, the world components the task leaves
    /// free taken where they are nearest (z at the paper's height with contact).
    fn distance(&self, p: Vector3<f64>) -> f64 {
        let w = self.task.to_world(&p);
        let mut d2 = 0.0;
        for c in 0..3 {
            let d = if self.task.coords().contains(&c) {
                w[c] - self.center[c]
            } else if c == 2 {
                self.height.map_or(0.0, |h| h - self.center.z)
            } else {
                0.0
            };
            d2 += d * d;
        }
        d2.sqrt()
    }

    fn contains(&self, p: Vector3<f64>) -> bool {
        let d = self.distance(p);
        d <= self.r_out && d >= self.r_in
    }
}
