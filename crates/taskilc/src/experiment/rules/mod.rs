//! The one rule set an [`Experiment`] must satisfy before anything is allocated or simulated:
//! finiteness, signs, lengths that must match, a grid of whole steps, caps on trials and
//! samples, a start posture on the contact constraint, a desired path inside the arm's reach.
//!
//! Every refusal names the parameter by its path in the experiment file format
//! (`simulation.dt_s`, `initial.q0_deg`, `control.damping_nms[2]`; list positions count from 1,
//! as joints and links are numbered), so a program that builds an experiment in code and the
//! command-line tool reading a file get the same message.

use crate::control::Damping;
use crate::error::{ExperimentError, list};
use crate::experiment::{CONSTRAINT_TOLERANCE, ContactSetup, Experiment};
use crate::kinematics::{self, RobotData};
use crate::sim::step_size::Integration;

mod caps;
mod checks;
mod learning;
mod reach;
mod strokes;
mod warnings;
mod world;

pub(crate) use caps::recorded_bytes;
pub use caps::{MAX_RECORDED_BYTES, MAX_SAMPLES, MAX_TRIALS, grid_samples};
use checks::{degrees, finite, non_negative, positive};
pub use learning::MAX_Q_FILTER_SAMPLES;
pub use reach::{MAX_ANGLE_ERROR_DEG, off_the_paper, reach_margin};
pub use strokes::strokes_on_the_paper;

impl Experiment {
    /// Checks every rule the algorithms rely on, before anything is allocated: finiteness,
    /// signs, list lengths, a grid of whole steps, at most
    /// [`MAX_TRIALS`] trials and
    /// [`MAX_SAMPLES`] samples per trial, q(0) on the contact
    /// constraint, the desired path inside the arm's reach. The refusal names the parameter by
    /// its experiment-file path ([`crate::experiment::rules`]).
    pub fn validate(&self) -> Result<(), ExperimentError> {
        self.check().map(|_| ())
    }

    /// [`validate`](Self::validate), and how the valid experiment is integrated: the RK4
    /// substeps per sample and the closed loop's stable step along the path that chose them.
    /// The estimate costs some 65 eigenvalue problems; keep the result rather than ask again.
    pub fn check(&self) -> Result<Integration, ExperimentError> {
        crate::experiment::rules::validate(self, None)
    }

    /// [`check`](Self::check) for an experiment that differs from one already checked in its
    /// learning alone (the learning law and its gains, the learning options, the number of
    /// trials): every rule is checked but those the learning has no part in and that cost the
    /// time (the task's mobility, the reach along the path, the stable-step estimate), whose
    /// outcome is the other experiment's `integration`, returned. A sweep over learning gains
    /// checks each case so ([`Experiment::check`] is the same with the estimate made). The
    /// caller vouches for the likeness; nothing here can tell.
    pub fn check_reusing(&self, integration: Integration) -> Result<Integration, ExperimentError> {
        crate::experiment::rules::validate(self, Some(integration))
    }

    /// The rules of the start posture q(0) alone: with contact the arm above the paper but for
    /// the pen (the joints may not touch it), and inside the joint limits. What a search for a
    /// start posture tries its candidates by; [`check`](Self::check) checks them among the rest.
    pub fn check_start(&self) -> Result<(), ExperimentError> {
        if let Some(c) = &self.contact {
            arm_above_paper(self, c)?;
        }
        reach::start_in_limits(self)
    }

    /// Conditions that do not stop a run but a user should know of: Φ outside the sufficient
    /// convergence condition, a start posture whose endpoint is more than 1 mm off x_d(0).
    pub fn warnings(&self) -> Vec<String> {
        warnings::warnings(self, None)
    }

    /// [`warnings`](Self::warnings) from the [`Integration`] [`check`](Self::check) returned for
    /// this experiment, without estimating its limits again.
    pub fn warnings_with(&self, integration: &Integration) -> Vec<String> {
        warnings::warnings(self, Some(integration))
    }
}

/// Checks every rule of an experiment, in the order of the file's tables. With `known`, the
/// integration of an experiment that differs from this one in its learning alone (see
/// [`Experiment::check_reusing`]), the rules that depend on the robot, the path and the loop
/// but not on the learning (the task's mobility, the reach along the path, the stable step) are
/// not checked again and `known` is returned.
pub(crate) fn validate(
    e: &Experiment,
    known: Option<Integration>,
) -> Result<Integration, ExperimentError> {
    name(&e.name)?;
    let n = e.robot.dof();
    // [initial]
    if e.q0.len() != n {
        return Err(ExperimentError::new(
            "initial.q0_deg",
            list(&degrees(&e.q0)),
            format!("has {} entries, the robot has {n} joints", e.q0.len()),
        ));
    }
    for (i, &q) in e.q0.iter().enumerate() {
        finite(&format!("initial.q0_deg[{}]", i + 1), q.to_degrees())?;
    }
    // [motion]
    non_negative("motion.hold_s", e.hold)?;
    positive("motion.duration_s", e.motion.duration())?;
    if let Some((field, value, reason)) = e.motion.invalid() {
        return Err(ExperimentError::new(
            format!("motion.{}.{field}", e.motion.kind()),
            value,
            reason,
        ));
    }
    // [control]
    positive("control.k_npm", e.gains.k)?;
    positive("control.zeta0", e.gains.zeta0)?;
    positive("control.zeta1", e.gains.zeta1)?;
    if let Damping::Given(c) = &e.damping {
        if c.len() != n {
            return Err(ExperimentError::new(
                "control.damping_nms",
                list(c),
                format!("has {} entries, the robot has {n} joints", c.len()),
            ));
        }
        for (i, &c) in c.iter().enumerate() {
            non_negative(&format!("control.damping_nms[{}]", i + 1), c)?;
        }
    }
    // [learning]
    for (gain, value) in e.learning.gains() {
        finite(&format!("learning.{gain}"), value)?;
    }
    if let Some((field, value, why)) = e.learning.out_of_range() {
        return Err(ExperimentError::new(
            format!("learning.{field}"),
            value,
            why,
        ));
    }
    if e.learning.model_based().is_some() {
        let lifts = e.contact.is_some_and(|c| c.lift.is_some());
        crate::sim::linearizable(lifts, e.realities.sensing.as_ref()).map_err(|why| {
            ExperimentError::about(
                "learning.law",
                format!(
                    "\"{}\" learns on the trial's linear model, and {why}",
                    e.learning.name()
                ),
            )
        })?;
    }
    if e.trials == 0 {
        return Err(ExperimentError::new(
            "learning.trials",
            0,
            "must be at least 1",
        ));
    }
    if e.trials > MAX_TRIALS {
        return Err(ExperimentError::new(
            "learning.trials",
            e.trials,
            format!("more than the limit of {MAX_TRIALS} trials"),
        ));
    }
    // [simulation]
    positive("simulation.max_joint_speed_radps", e.max_joint_speed)?;
    grid_samples(e.horizon(), e.dt)?;
    // joint limits
    if let Some(l) = &e.limits {
        for (what, len) in [("position", l.position.len()), ("effort", l.effort.len())] {
            if len != n {
                return Err(ExperimentError::new(
                    format!("robot.limits ({what})"),
                    format!("{len} joints"),
                    format!("must give one entry per joint, the robot has {n}"),
                ));
            }
        }
        for (i, range) in l.position.iter().enumerate() {
            if let Some((lo, hi)) = range
                && !(lo.is_finite() && hi.is_finite() && lo < hi)
            {
                return Err(ExperimentError::new(
                    format!("robot.limits (position of joint {})", i + 1),
                    format!("[{lo}, {hi}] rad"),
                    "must be finite, the lower bound below the upper",
                ));
            }
        }
        for (i, effort) in l.effort.iter().enumerate() {
            if let Some(e) = effort {
                positive(&format!("robot.limits (effort of joint {})", i + 1), *e)?;
            }
        }
    }
    // [contact]
    if let Some(c) = &e.contact {
        let normal = c.constraint.normal;
        if !(normal.iter().all(|x| x.is_finite()) && (normal.norm() - 1.0).abs() < 1e-12) {
            return Err(ExperimentError::new(
                "contact (the plane's normal)",
                list(normal.as_slice()),
                "must be a unit vector",
            ));
        }
        finite("contact.plane_height_m", c.constraint.offset)?;
        let task = e.robot.task();
        // with a lifting pen the normal is a task coordinate: it commands the lift in flight
        // (on the paper x_d there is the paper and the error vanishes)
        if c.lift.is_none() && task.coords().iter().any(|&k| normal[k] != 0.0) {
            return Err(ExperimentError::new(
                "task.coordinates",
                format!("{:?}", task.names()),
                "include the direction the paper holds the pen in: with contact the task lies in the paper's plane (e.g. [\"x\", \"y\"])",
            ));
        }
        positive("contact.lambda_d_n", c.lambda_d)?;
        if let Some(lift) = c.lift {
            if !(lift > 0.0 && lift.is_finite()) {
                return Err(ExperimentError::new(
                    "contact.lift_m",
                    lift,
                    "must be positive: the pen's height over the paper on travel moves (m)",
                ));
            }
            if e.motion.lift() != Some(lift) {
                return Err(ExperimentError::new(
                    "contact.lift_m",
                    lift,
                    "needs the motion lifted by taskilc::motion::pen::PenLift with this height",
                ));
            }
            strokes_on_the_paper(e, &c.constraint)?;
            if !e.realities.is_ideal() || e.realities.torque_limit.is_some() {
                return Err(ExperimentError::new(
                    "contact.lift_m",
                    lift,
                    "cannot yet be combined with an imperfect world ([plant], [sensing], control.rate_hz, reset errors, disturbances, torque limits): a pen that lifts is simulated on the ideal plant only",
                ));
            }
        }
        non_negative("contact.force_gain", c.force_gain)?;
        non_negative("contact.stabilization_omega_radps", c.stabilization.omega)?;
        non_negative("contact.stabilization_zeta", c.stabilization.zeta)?;
        let phi = e.start_constraint_value().unwrap_or(0.0);
        if phi.is_nan() || phi.abs() > CONSTRAINT_TOLERANCE {
            return Err(off_the_paper(&degrees(&e.q0), phi));
        }
        arm_above_paper(e, c)?;
    }
    world::realities(e)?;
    learning::learning_options(e)?;
    if let Some(known) = known {
        reach::start_in_limits(e)?;
        return Ok(known);
    }
    reach::task_reachable(e)?;
    reach::reach(e)?;
    reach::start_in_limits(e)?;
    // [simulation] substeps: the step against the closed loop's stable step along the path
    e.integration()
}

/// With contact, only the pen touches the paper at q(0): every joint but the first (which
/// stands on it) above it.
fn arm_above_paper(e: &Experiment, c: &ContactSetup) -> Result<(), ExperimentError> {
    let mut ws = RobotData::new(&e.robot);
    kinematics::forward_kinematics(&e.robot, &mut ws, &e.q0);
    let below = ws.p.iter().enumerate().skip(1).find_map(|(i, p)| {
        let height = c.constraint.normal.dot(p) - c.constraint.offset;
        (height < 0.0).then_some((i + 1, height))
    });
    match below {
        Some((joint, height)) => Err(ExperimentError::new(
            "initial.q0_deg",
            list(&degrees(&e.q0)),
            format!(
                "puts joint {joint} {:.4} m below the paper: only the pen may touch it (give initial.q0_deg as a guess with the arm above the paper, e.g. elbow up)",
                -height
            ),
        )),
        None => Ok(()),
    }
}

/// The experiment's name names its output folder: letters, digits, '-' and '_'.
fn name(name: &str) -> Result<(), ExperimentError> {
    let ok = !name.trim().is_empty()
        && name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_');
    if ok {
        Ok(())
    } else {
        Err(ExperimentError::new(
            "name",
            format!("{name:?}"),
            "must be a non-empty name of letters, digits, '-' and '_' (it names the output folder)",
        ))
    }
}
