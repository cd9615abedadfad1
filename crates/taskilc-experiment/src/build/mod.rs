//! From the typed file to the core's [`Experiment`]: one builder per table. The builders turn
//! units and shapes (degrees to radians, inertia lists to tensors, the path tables to motions)
//! and name the file's fields in what the core refuses; every rule that needs no file is the
//! core's [`Experiment::validate`], run last.

use crate::error::InputError;
use crate::files::Files;
use crate::schema::*;

mod checks;
mod motion;
mod robot;
mod start;
mod world;

pub use motion::motion;
pub use robot::{BuiltRobot, mjcf, robot, urdf, with_task};
use start::{solve_start, start_on_paper};
use std::sync::Arc;
use taskilc::dynamics::constraint::{PointOnPlane, Stabilization};
use taskilc::error::list;
use taskilc::experiment::ContactSetup;
use taskilc::learning::{PType, PdType};
use taskilc::sim::step_size::Integration;
use taskilc::sim::step_size::Substeps;
use taskilc::{DType, Damping, Experiment, JointVector, LearningLaw, PiType, TaskGains};
pub use world::{DEFAULT_DISTURBANCE_BANDWIDTH_HZ, DEFAULT_STRIBECK_SPEED};
use world::{learning_options, realities};

/// Builds and validates the experiment of `spec`, with what reading its files warns of and its
/// robot's joint names (see [`BuiltRobot`]); `source` names the file in refusals. With
/// `known`, validated by [`Experiment::check_reusing`] with it ([`crate::Source::load_reusing`]).
pub fn experiment(
    spec: &ExperimentSpec,
    source: &str,
    files: &Files,
    known: Option<Integration>,
) -> Result<(Experiment, Integration, Vec<String>, Vec<String>), InputError> {
    if let Some(s) = &spec.sensing
        && s.velocity == VelocitySpec::Exact
        && let Some(f) = s.velocity_cutoff_hz
    {
        return Err(InputError::new(
            source,
            "sensing.velocity_cutoff_hz",
            f,
            "applies to velocity = \"difference\" only: an exact velocity is not filtered",
        ));
    }
    let BuiltRobot {
        robot,
        limits,
        warnings: file_warnings,
        joint_names,
    } = robot(&spec.robot, &spec.name, source, files)?;
    let robot = with_task(robot, &spec.task.coordinates, source, "task.coordinates")?;
    let m = robot.task().dim();
    let n = robot.dof();
    let solve = spec.initial.solve.is_some() || spec.initial.q0_deg.is_none();
    let guess = spec
        .initial
        .q0_deg
        .clone()
        .unwrap_or_else(|| vec![DEFAULT_GUESS_DEG; n]);
    let q0 = &guess;
    if q0.len() != n {
        return Err(InputError::new(
            source,
            "initial.q0_deg",
            list(q0),
            format!("has {} entries, the robot has {n} joints", q0.len()),
        ));
    }
    let contact = spec.contact.as_ref().map(contact);
    if spec.initial.project_q0 && contact.is_none() {
        return Err(InputError::new(
            source,
            "initial.project_q0",
            true,
            "needs a [contact] table: there is no constraint to project onto",
        ));
    }
    let c = &spec.control;
    let damping = match &c.damping_nms {
        None => Damping::FromInertia,
        Some(d) => Damping::Given(d.clone()),
    };
    let mut experiment = Experiment {
        name: spec.name.clone(),
        robot,
        q0: JointVector::from_degrees(q0),
        motion: motion(
            &spec.motion,
            m,
            source,
            files,
            if spec.simulation.dt_s > 0.0 && spec.simulation.dt_s.is_finite() {
                spec.simulation.dt_s
            } else {
                0.0
            },
        )?,
        hold: spec.motion.hold_s,
        gains: TaskGains {
            k: c.k_npm,
            zeta0: c.zeta0,
            zeta1: c.zeta1,
        },
        damping,
        learning: learning(&spec.learning, m, source)?,
        trials: spec.learning.trials,
        dt: spec.simulation.dt_s,
        max_joint_speed: spec.simulation.max_joint_speed_radps,
        gravity_compensation: c.gravity_compensation,
        contact,
        limits,
        realities: realities(spec, n),
        learning_options: learning_options(&spec.learning),
        substeps: match spec.simulation.substeps {
            SubstepsSpec::Default | SubstepsSpec::Auto(_) => Substeps::Auto,
            SubstepsSpec::Count(m) => Substeps::Fixed(m),
        },
    };
    if let Some(lift) = experiment.contact.and_then(|c| c.lift) {
        lift_pen(&mut experiment, lift, source)?;
    }
    if solve {
        solve_start(&mut experiment, &guess, source)?;
    } else if spec.initial.project_q0 || experiment.contact.is_some() {
        start_on_paper(&mut experiment, spec, source)?;
    }
    let integration = match known {
        Some(known) => experiment.check_reusing(known),
        None => experiment.check(),
    }
    .map_err(|e| InputError::from_core(source, e))?;
    Ok((experiment, integration, file_warnings, joint_names))
}

/// `[learning]`: the law and its own parameters (another law's, given too, are not used).
pub fn learning(
    l: &LearningSpec,
    dim: usize,
    source: &str,
) -> Result<Arc<dyn LearningLaw>, InputError> {
    use taskilc::learning::model_based::{Gradient, Inverse, NormOptimal};
    let name = match l.law {
        LawSpec::D => "D",
        LawSpec::Pi => "PI",
        LawSpec::P => "P",
        LawSpec::Pd => "PD",
        LawSpec::NormOptimal => "norm-optimal",
        LawSpec::Gradient => "gradient",
        LawSpec::Inverse => "inverse",
    };
    // another law's parameters are left unused: a file's phi does not stop a sweep over laws
    let need = |x: Option<f64>, field: &str| {
        x.ok_or_else(|| {
            InputError::about(
                source,
                "learning",
                format!("missing field `{field}` (law = \"{name}\")"),
            )
        })
    };
    let weights = |w: &Option<WeightsSpec>, field: &str, default: f64| {
        let mut out = [0.0; 3];
        match w {
            None => out[..dim].fill(default),
            Some(WeightsSpec::One(x)) => out[..dim].fill(*x),
            Some(WeightsSpec::Each(v)) if v.len() == dim => out[..dim].copy_from_slice(v),
            Some(WeightsSpec::Each(v)) => {
                return Err(InputError::about(
                    source,
                    format!("learning.{field}"),
                    format!(
                        "has {} entries, the task has {dim} coordinates (or give one number for all)",
                        v.len()
                    ),
                ));
            }
        }
        Ok(out)
    };
    let beta = |default: Option<f64>| -> Result<Option<f64>, InputError> {
        match &l.beta {
            None => Ok(default),
            Some(StepSpec::Value(b)) => Ok(Some(*b)),
            Some(StepSpec::Word(w)) if w == "auto" && l.law == LawSpec::Gradient => Ok(None),
            Some(StepSpec::Word(w)) => Err(InputError::new(
                source,
                "learning.beta",
                w.as_str(),
                if l.law == LawSpec::Gradient {
                    "must be a number or \"auto\""
                } else {
                    "must be a number in (0, 1]"
                },
            )),
        }
    };
    Ok(match l.law {
        LawSpec::D => Arc::new(DType {
            phi: need(l.phi, "phi")?,
        }),
        LawSpec::Pi => Arc::new(PiType {
            phi: need(l.phi, "phi")?,
            psi: need(l.psi, "psi")?,
        }),
        LawSpec::P => Arc::new(PType {
            phi_p: need(l.phi_p, "phi_p")?,
        }),
        LawSpec::Pd => Arc::new(PdType {
            phi_p: need(l.phi_p, "phi_p")?,
            phi: need(l.phi, "phi")?,
        }),
        LawSpec::NormOptimal => Arc::new(NormOptimal {
            q: weights(&l.q, "q", DEFAULT_Q)?,
            r: weights(&l.r, "r", DEFAULT_R)?,
            s: weights(&l.s, "s", 0.0)?,
        }),
        LawSpec::Gradient => Arc::new(Gradient {
            beta: beta(None)?,
            q: weights(&l.q, "q", DEFAULT_Q)?,
        }),
        LawSpec::Inverse => Arc::new(Inverse {
            beta: beta(Some(1.0))?.unwrap_or(1.0),
            regularization: l.regularization.unwrap_or(0.0),
            iterations: l.iterations.unwrap_or(DEFAULT_LSQR_ITERATIONS),
        }),
    })
}

/// The default weight of the position error of the norm-optimal and gradient laws (1/m²).
pub const DEFAULT_Q: f64 = 1.0;
/// The default weight of the change of v of the norm-optimal law (1/N²): with Q = 1, an error of
/// 1 mm costs as much as a change of 1 N. On the paper's Lissajous run it reaches the D-type
/// law's 10-trial error in 3 trials.
pub const DEFAULT_R: f64 = 1e-6;
/// The default iterations of the inverse law's LSQR.
pub const DEFAULT_LSQR_ITERATIONS: usize = 20;

/// `[contact]`: the pen on the plane z = height, Baumgarte-stabilised, pressing with λ_d.
pub fn contact(c: &ContactSpec) -> ContactSetup {
    ContactSetup {
        constraint: PointOnPlane::horizontal(c.plane_height_m),
        stabilization: Stabilization {
            omega: c.stabilization_omega_radps,
            zeta: c.stabilization_zeta,
        },
        lambda_d: c.lambda_d_n,
        force_gain: c.force_gain,
        project: c.project,
        lift: c.lift_m,
    }
}

/// `contact.lift_m`: the motion lifted by the height on its travel moves, along the task's z.
fn lift_pen(experiment: &mut Experiment, lift: f64, source: &str) -> Result<(), InputError> {
    let refuse = |why: String| InputError::new(source, "contact.lift_m", lift, why);
    let Some(axis) = experiment
        .robot
        .task()
        .coords()
        .iter()
        .position(|&c| c == 2)
    else {
        return Err(refuse(
            "needs z among the task's coordinates to lift the pen ([task] coordinates = [\"x\", \"y\", \"z\"])".into(),
        ));
    };
    let lifted = taskilc::motion::pen::PenLift::new(experiment.motion.clone(), axis, lift)
        .map_err(|e| refuse(e.to_string()))?;
    experiment.motion = Arc::new(lifted);
    // before the start posture is solved on the first stroke: the strokes are on the paper
    if let Some(c) = experiment.contact {
        taskilc::experiment::rules::strokes_on_the_paper(experiment, &c.constraint)
            .map_err(|e| InputError::from_core(source, e))?;
    }
    Ok(())
}
