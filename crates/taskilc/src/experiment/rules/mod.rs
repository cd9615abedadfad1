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
use crate::experiment::{CONSTRAINT_TOLERANCE, Experiment};
use crate::kinematics::{self, Workspace};
use crate::model::Robot;
use crate::sim::step_size::Integration;
use nalgebra::Vector3;

impl Experiment {
    /// Checks every rule the algorithms rely on, before anything is allocated: finiteness,
    /// signs, list lengths, a grid of whole steps, at most
    /// [`MAX_TRIALS`](crate::experiment::rules::MAX_TRIALS) trials and
    /// [`MAX_SAMPLES`](crate::experiment::rules::MAX_SAMPLES) samples per trial, q(0) on the contact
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

    /// Conditions that do not stop a run but a user should know of: Φ outside the sufficient
    /// convergence condition, a start posture whose endpoint is more than 1 mm off x_d(0).
    pub fn warnings(&self) -> Vec<String> {
        crate::experiment::rules::warnings(self, None)
    }

    /// [`warnings`](Self::warnings) from the [`Integration`] [`check`](Self::check) returned for
    /// this experiment, without estimating its limits again.
    pub fn warnings_with(&self, integration: &Integration) -> Vec<String> {
        crate::experiment::rules::warnings(self, Some(integration))
    }
}

/// Most trials an experiment may ask for.
pub const MAX_TRIALS: usize = 1_000_000;
/// Most grid samples one trial may have (5000 s at dt = 1 ms): a trial's record is allocated
/// whole, so this bounds its memory (about 0.3 KB per sample for a four-joint arm).
pub const MAX_SAMPLES: usize = 5_000_000;
/// Points of the desired path checked against the arm's reach.
const REACH_SAMPLES: usize = 4000;

fn positive(path: &str, value: f64) -> Result<(), ExperimentError> {
    if value > 0.0 && value.is_finite() {
        Ok(())
    } else {
        Err(ExperimentError::new(path, value, "must be positive"))
    }
}

fn non_negative(path: &str, value: f64) -> Result<(), ExperimentError> {
    if value >= 0.0 && value.is_finite() {
        Ok(())
    } else {
        Err(ExperimentError::new(
            path,
            value,
            "must be zero or positive",
        ))
    }
}

fn finite(path: &str, value: f64) -> Result<(), ExperimentError> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(ExperimentError::new(path, value, "must be finite"))
    }
}

/// The number of grid samples `horizon / dt + 1` if `dt` divides `horizon` into whole steps (to
/// a relative 1e-6) and at most [`MAX_SAMPLES`] of them, else the refusal of `simulation.dt_s`.
/// Counts without allocating, so an absurd grid is refused before any memory is taken.
pub fn grid_samples(horizon: f64, dt: f64) -> Result<usize, ExperimentError> {
    positive("simulation.dt_s", dt)?;
    let steps = horizon / dt;
    if !steps.is_finite() || steps > (MAX_SAMPLES - 1) as f64 * (1.0 + 1e-6) {
        return Err(ExperimentError::new(
            "simulation.dt_s",
            dt,
            format!(
                "gives {steps:.3e} steps over the horizon of {horizon} s (the motion and motion.hold_s), more than the limit of {MAX_SAMPLES} samples per trial"
            ),
        ));
    }
    match crate::math::grid::whole_steps(horizon, dt) {
        Some(steps) => Ok(steps + 1),
        None => Err(ExperimentError::new(
            "simulation.dt_s",
            dt,
            format!(
                "does not divide the horizon of {horizon} s (the motion and motion.hold_s) into whole steps"
            ),
        )),
    }
}

/// Most bytes [`Experiment::run`] may hold for the records it returns (8 GiB); beyond, stream
/// the trials through [`Experiment::learner`] instead.
pub const MAX_RECORDED_BYTES: usize = 8 << 30;

/// Refuses a [`Experiment::run`] whose records would not fit [`MAX_RECORDED_BYTES`].
pub(crate) fn recorded_bytes(e: &Experiment) -> Result<usize, ExperimentError> {
    let bytes =
        crate::record::TrialRecord::bytes(e.samples(), e.robot.dof()).saturating_mul(e.trials);
    if bytes > MAX_RECORDED_BYTES {
        return Err(ExperimentError::new(
            "learning.trials",
            e.trials,
            format!(
                "would keep {:.1} GB of trial records (at most {} GB): run fewer trials, or step them with Experiment::learner and keep what you need",
                bytes as f64 / 1e9,
                MAX_RECORDED_BYTES >> 30
            ),
        ));
    }
    Ok(bytes)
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
        // only the pen touches the paper: every joint but the first (which stands on it) above
        let mut ws = Workspace::new(&e.robot);
        kinematics::forward_kinematics(&e.robot, &mut ws, &e.q0);
        let below = ws.p.iter().enumerate().skip(1).find_map(|(i, p)| {
            let h = c.constraint.normal.dot(p) - c.constraint.offset;
            (h < 0.0).then_some((i + 1, h))
        });
        if let Some((joint, h)) = below {
            return Err(ExperimentError::new(
                "initial.q0_deg",
                list(&degrees(&e.q0)),
                format!(
                    "puts joint {joint} {:.4} m below the paper: only the pen may touch it (give initial.q0_deg as a guess with the arm above the paper, e.g. elbow up)",
                    -h
                ),
            ));
        }
    }
    realities(e)?;
    learning_options(e)?;
    if let Some(known) = known {
        start_in_limits(e)?;
        return Ok(known);
    }
    task_reachable(e)?;
    reach(e)?;
    start_in_limits(e)?;
    // [simulation] substeps: the step against the closed loop's stable step along the path
    e.integration()
}

/// One entry per joint of `path`, each non-negative and finite.
fn per_joint(
    path: &str,
    values: &[f64],
    n: usize,
    rule: fn(&str, f64) -> Result<(), ExperimentError>,
) -> Result<(), ExperimentError> {
    if values.len() != n {
        return Err(ExperimentError::new(
            path,
            list(values),
            format!("has {} entries, the robot has {n} joints", values.len()),
        ));
    }
    for (i, &v) in values.iter().enumerate() {
        rule(&format!("{path}[{}]", i + 1), v)?;
    }
    Ok(())
}

/// `[plant]`, `[sensing]`, `control.rate_hz`, `[trials]` and `seed`: the imperfect world.
fn realities(e: &Experiment) -> Result<(), ExperimentError> {
    let r = &e.realities;
    let n = e.robot.dof();
    let m = &r.mismatch;
    positive("plant.mass_scale", m.mass_scale)?;
    for (path, list) in [
        ("plant.link_mass_scale", &m.link_mass_scale),
        ("plant.link_inertia_scale", &m.link_inertia_scale),
        ("plant.link_length_scale", &m.link_length_scale),
    ] {
        if !list.is_empty() {
            per_joint(path, list, n, positive)?;
        }
    }
    non_negative("plant.payload_kg", m.payload_kg)?;
    if let Err(err) = m.apply(&e.robot) {
        return Err(ExperimentError::about(
            "plant",
            format!("the true robot is not a valid robot: {err}"),
        ));
    }
    if let Some(f) = &r.friction {
        per_joint("plant.viscous_nms", &f.viscous, n, non_negative)?;
        per_joint("plant.coulomb_nm", &f.coulomb, n, non_negative)?;
        per_joint("plant.stribeck_nm", &f.stribeck, n, non_negative)?;
        positive("plant.stribeck_speed_radps", f.stribeck_speed)?;
        positive("plant.smoothing_speed_radps", f.smoothing_speed)?;
    }
    if let Some(l) = &r.torque_limit {
        // infinity: that joint does not saturate
        per_joint("plant.torque_limit_nm", l, n, |path, v| {
            if v > 0.0 {
                Ok(())
            } else {
                Err(ExperimentError::new(
                    path,
                    v,
                    "must be positive (inf for no limit)",
                ))
            }
        })?;
    }
    let dt = e.dt;
    let rate = match r.control_rate_hz {
        Some(rate) => {
            positive("control.rate_hz", rate)?;
            if rate > (1.0 + 1e-9) / dt {
                return Err(ExperimentError::new(
                    "control.rate_hz",
                    rate,
                    format!(
                        "is faster than the simulation grid's {:.6} Hz (simulation.dt_s = {dt}): lower simulation.dt_s",
                        1.0 / dt
                    ),
                ));
            }
            if 1.0 / rate > e.horizon() {
                return Err(ExperimentError::new(
                    "control.rate_hz",
                    rate,
                    format!(
                        "gives a period of {:.6} s, longer than the trial's {} s: the controller would act once",
                        1.0 / rate,
                        e.horizon()
                    ),
                ));
            }
            if crate::math::grid::whole_steps(1.0 / rate, dt).is_none() {
                return Err(ExperimentError::new(
                    "control.rate_hz",
                    rate,
                    format!(
                        "gives a period of {:.6} ms, not a whole number of simulation.dt_s = {} ms steps: the controller's samples must fall on the grid",
                        1e3 / rate,
                        dt * 1e3
                    ),
                ));
            }
            rate
        }
        None => 1.0 / dt,
    };
    let nyquist = 0.5 * rate;
    if let Some(s) = &r.sensing {
        non_negative("sensing.q_noise_deg", s.q_noise_rad.to_degrees())?;
        at_most(
            "sensing.q_noise_deg",
            s.q_noise_rad.to_degrees(),
            MAX_ANGLE_ERROR_DEG,
        )?;
        non_negative("sensing.qdot_noise_radps", s.qdot_noise_radps)?;
        if let Some(c) = s.counts_per_rev
            && c < 2
        {
            return Err(ExperimentError::new(
                "sensing.encoder_counts_per_rev",
                c,
                "must be at least 2",
            ));
        }
        if let crate::world::sensing::VelocityEstimate::Difference { cutoff_hz } = s.velocity {
            if s.qdot_noise_radps > 0.0 {
                return Err(ExperimentError::new(
                    "sensing.qdot_noise_radps",
                    s.qdot_noise_radps,
                    "applies to velocity = \"exact\" only: a differenced velocity inherits the angle's noise (sensing.q_noise_deg)",
                ));
            }
            if let Some(f) = cutoff_hz {
                positive("sensing.velocity_cutoff_hz", f)?;
                below_nyquist("sensing.velocity_cutoff_hz", f, nyquist)?;
            }
        }
        if s.delay_samples > crate::world::sensing::MAX_DELAY {
            return Err(ExperimentError::new(
                "sensing.delay_samples",
                s.delay_samples,
                format!(
                    "more than the limit of {} samples",
                    crate::world::sensing::MAX_DELAY
                ),
            ));
        }
    }
    non_negative("trials.reset_error_deg", r.reset_error_rad.to_degrees())?;
    at_most(
        "trials.reset_error_deg",
        r.reset_error_rad.to_degrees(),
        MAX_ANGLE_ERROR_DEG,
    )?;
    if let Some(d) = &r.disturbance {
        per_joint(
            "trials.repeating_torque_nm",
            &d.repeating_nm,
            n,
            non_negative,
        )?;
        per_joint("trials.random_torque_nm", &d.random_nm, n, non_negative)?;
        positive("trials.disturbance_bandwidth_hz", d.bandwidth_hz)?;
        below_nyquist("trials.disturbance_bandwidth_hz", d.bandwidth_hz, 0.5 / dt)?;
    }
    Ok(())
}

/// Most samples of padded signal the Q-filter may need (32 MB of scratch).
pub const MAX_Q_FILTER_SAMPLES: usize = 4_000_000;

/// Largest angle noise and reset error accepted (deg): beyond, the posture is no longer the
/// experiment's.
pub const MAX_ANGLE_ERROR_DEG: f64 = 10.0;

fn at_most(path: &str, value: f64, limit: f64) -> Result<(), ExperimentError> {
    if value > limit {
        return Err(ExperimentError::new(
            path,
            value,
            format!("must be at most {limit}: beyond, the posture is no longer the experiment's"),
        ));
    }
    Ok(())
}

/// A frequency of a signal sampled at `2 nyquist` Hz must be below `nyquist`.
fn below_nyquist(path: &str, f: f64, nyquist: f64) -> Result<(), ExperimentError> {
    if f >= nyquist {
        return Err(ExperimentError::new(
            path,
            f,
            format!(
                "must be below the Nyquist frequency {nyquist} Hz of the {} Hz samples it filters",
                2.0 * nyquist
            ),
        ));
    }
    Ok(())
}

/// `learning.q_filter`, `learning.forgetting`, and the same for the force learning.
fn learning_options(e: &Experiment) -> Result<(), ExperimentError> {
    let o = &e.learning_options;
    let f = o.forgetting;
    if !(0.0..1.0).contains(&f) {
        return Err(ExperimentError::new(
            "learning.forgetting",
            f,
            "must be at least 0 and below 1",
        ));
    }
    if let Some(q) = &o.q_filter {
        if !(1..=crate::learning::filter::MAX_ORDER).contains(&q.order) {
            return Err(ExperimentError::new(
                "learning.q_filter.order",
                q.order,
                format!("must be 1 to {}", crate::learning::filter::MAX_ORDER),
            ));
        }
        positive("learning.q_filter.cutoff_hz", q.cutoff_hz)?;
        let period = e.realities.controller_period(e.dt).unwrap_or(1);
        below_nyquist(
            "learning.q_filter.cutoff_hz",
            q.cutoff_hz,
            0.5 / (period as f64 * e.dt),
        )?;
        // the mirrored padding must let the slowest pole settle: bounded memory
        let rate = 1.0 / (period as f64 * e.dt);
        if let Ok(f) = crate::learning::filter::ZeroPhase::butterworth(q.order, q.cutoff_hz, rate) {
            let points = (e.samples().max(1) - 1) / period + 1;
            let need = f.scratch_len(points);
            if need > MAX_Q_FILTER_SAMPLES {
                return Err(ExperimentError::new(
                    "learning.q_filter.cutoff_hz",
                    q.cutoff_hz,
                    format!(
                        "makes the order-{} filter settle so slowly that it needs {need} samples of padded signal (at most {MAX_Q_FILTER_SAMPLES}): choose a cutoff farther from 0 Hz and from Nyquist, or a lower order",
                        q.order
                    ),
                ));
            }
        }
    }
    Ok(())
}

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

fn degrees(q: &[f64]) -> Vec<f64> {
    q.iter().map(|q| q.to_degrees()).collect()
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

/// The task coordinate the arm cannot move at posture q (J of rank below m there), if any.
fn immobile_coordinate(e: &Experiment, q: &[f64]) -> Option<&'static str> {
    let mut ws = Workspace::new(&e.robot);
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
fn task_reachable(e: &Experiment) -> Result<(), ExperimentError> {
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
fn start_in_limits(e: &Experiment) -> Result<(), ExperimentError> {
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
fn outside_range(e: &Experiment, l: &crate::model::JointLimits) -> Option<(usize, f64, f64, f64)> {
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
fn point(robot: &Robot, p: &Vector3<f64>) -> String {
    let parts: Vec<String> = (0..robot.task().dim())
        .map(|i| format!("{:.4}", p[i]))
        .collect();
    format!("({}) m", parts.join(", "))
}

/// The desired path against the arm's reach: a polyline's vertices one by one, then the path
/// sampled at [`REACH_SAMPLES`] points of [0, T], each finite and inside [`Reach`].
fn reach(e: &Experiment) -> Result<(), ExperimentError> {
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
struct Reach {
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

/// Conditions that do not stop a run but a user should know of: a learning gain outside the
/// sufficient convergence condition, a start posture whose endpoint is off x_d(0).
pub(crate) fn warnings(e: &Experiment, integration: Option<&Integration>) -> Vec<String> {
    let computed;
    let (limit, digital) = match integration {
        Some(i) => (&i.learning, i.digital),
        None => {
            computed = e.learning_limit();
            (&computed, e.digital_loop())
        }
    };
    let mut out = Vec::new();
    if let Some(name) = immobile_coordinate(e, &e.q0) {
        out.push(format!(
            "q(0) is a singular posture: the tool cannot move along {name:?} there (the task Jacobian loses rank), so the first samples cannot track that coordinate"
        ));
    }
    if let Some(l) = &e.limits
        && let Some((i, q, lo, hi)) = outside_range(e, l)
    {
        out.push(format!(
            "initial.q0_deg[{}] = {:.4} is outside joint {}'s range [{:.4}, {:.4}] deg: every trial starts beyond a limit",
            i + 1,
            q.to_degrees(),
            i + 1,
            lo.to_degrees(),
            hi.to_degrees()
        ));
    }
    let phi = e.learning.phi();
    if phi == 0.0 {
        out.push(
            "learning.phi = 0: no learning; v_n stays zero and every trial repeats the first"
                .to_string(),
        );
    } else if phi < 0.0 {
        out.push(format!(
            "learning.phi = {phi} is negative: anti-learning, eq. 3 pushes v_n away from the desired motion; expect the error to grow from trial to trial"
        ));
    } else if !e.condition_holds() {
        out.push(format!(
            "learning.phi = {} is outside the sufficient convergence condition 0 < Phi < 2 zeta1 sqrt(k) = {:.4}; learning may still converge, or may not",
            e.learning.phi(),
            e.phi_bound()
        ));
    }
    let stable = match integration {
        Some(i) => Some(i.stable),
        None => e.integration().ok().map(|i| i.stable),
    };
    if let (crate::sim::step_size::Substeps::Fixed(m), Some(stable)) = (e.substeps, stable) {
        let h = e.dt / m as f64;
        if h > crate::sim::step_size::AUTO_MARGIN * stable.limit_s {
            out.push(format!(
                "simulation.substeps = {m}: the RK4 step {:.4} ms is within {:.0} % of the closed loop's stable step {:.4} ms along the path; the trial's postures may be stiffer (\"auto\" keeps {:.0} % of it)",
                h * 1e3,
                100.0 * (1.0 - h / stable.limit_s),
                stable.limit_s * 1e3,
                100.0 * crate::sim::step_size::AUTO_MARGIN
            ));
        }
    }
    if let Some(d) = digital
        && d.spectral_radius >= 1.0
    {
        let needed = if d.stable_period_s > 0.0 {
            format!(
                "with these gains and sensors the period must be below {:.4} ms at q(0) (a rate above {:.1} Hz)",
                d.stable_period_s * 1e3,
                1.0 / d.stable_period_s
            )
        } else {
            "no period keeps it stable with these gains and sensors".to_string()
        };
        out.push(format!(
            "the digital controller at {:.6} Hz: its feedback loop is unstable (spectral radius {:.3} of the sampled loop at rest on the path): {needed}, or lower control.zeta0 and control.k_npm; expect the first trial to run away",
            1.0 / d.period_s,
            d.spectral_radius,
        ));
    }
    if phi > 0.0 && phi >= limit.phi_max {
        out.push(format!(
            "learning.phi = {phi} is beyond the sampled update's limit 2 / (h lambda_max(J H^-1 J^T)) = {:.4} (h = {:.4} ms, {}; lambda_max = {:.4} 1/kg along the path): expect the error to grow trial after trial at the sample rate",
            limit.phi_max,
            limit.step_s * 1e3,
            if limit.digital { "the controller period" } else { "half the grid step" },
            limit.mobility_per_kg
        ));
    }
    let mut ws = Workspace::new(&e.robot);
    kinematics::forward_kinematics(&e.robot, &mut ws, &e.q0);
    let (xd0, _) = e.motion.desired(0.0);
    let gap = (ws.task_position() - xd0).norm();
    if gap > 1e-3 {
        out.push(format!(
            "initial.q0_deg puts the endpoint {:.1} mm from the path's start x_d(0); the first trial begins with that error",
            gap * 1e3
        ));
    }
    out
}

/// With a pen that lifts, every scheduled stroke lies on the paper: x_d's height above it is
/// zero wherever the schedule has the pen down (to 1e-9 m), so that the pen can write there.
pub fn strokes_on_the_paper(
    e: &Experiment,
    paper: &crate::dynamics::constraint::PointOnPlane,
) -> Result<(), ExperimentError> {
    let task = e.robot.task();
    for k in 0..e.samples() {
        let t = k as f64 * e.dt;
        if e.motion.pen_down(t) != Some(true) {
            continue;
        }
        let world = task.to_world(&e.motion.desired(t).0);
        let height = paper.normal.dot(&world) - paper.offset;
        if height.abs() > 1e-9 {
            return Err(ExperimentError::new(
                "motion",
                format!("a stroke at t = {t} s"),
                format!(
                    "lies {:.3e} m {} the paper (its plane n . p = {} m): with contact.lift_m every stroke must be on the paper",
                    height.abs(),
                    if height > 0.0 { "above" } else { "below" },
                    paper.offset
                ),
            ));
        }
    }
    Ok(())
}
