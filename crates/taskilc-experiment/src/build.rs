//! From the typed file to the core's [`Experiment`]: one builder per table. The builders turn
//! units and shapes (degrees to radians, inertia lists to tensors, the path tables to motions)
//! and name the file's fields in what the core refuses; every rule that needs no file is the
//! core's [`Experiment::validate`], run last.

use crate::Files;
use crate::error::InputError;
use crate::schema::*;
use nalgebra::{Matrix3, Rotation3, Unit, Vector3};
use std::sync::Arc;
use taskilc::JointLimits;
use taskilc::dynamics::constraint::{PointOnPlane, Stabilization};
use taskilc::error::list;
use taskilc::experiment::{CONSTRAINT_TOLERANCE, ContactSetup};
use taskilc::motion::strokes::{Strokes, TimedSpline};
use taskilc::sim::step_size::Integration;
use taskilc::sim::step_size::Substeps;
use taskilc::{
    Circle, DType, Damping, DesiredMotion, Experiment, Joint, JointVector, LearningLaw, Link,
    Lissajous, ModelError, PathError, PiType, Polyline, Robot, TaskGains, TimedPath, Timing,
};

/// Refuses the first non-finite entry of `values`, at `field[i]` (from 1).
fn finite(source: &str, field: &str, values: &[f64]) -> Result<(), InputError> {
    match values.iter().position(|x| !x.is_finite()) {
        Some(i) => Err(InputError::new(
            source,
            format!("{field}[{}]", i + 1),
            values[i],
            "must be finite",
        )),
        None => Ok(()),
    }
}

/// Why a value that must be positive was refused: not finite, or not positive.
fn positive_reason(value: f64) -> &'static str {
    if value.is_finite() {
        "must be positive"
    } else {
        "must be finite"
    }
}

/// `[plant]`, `[sensing]`, `control.rate_hz`, `[trials]` and `seed` as the core's imperfect
/// world, for `n` joints (lists keep their length for the core to check).
fn realities(spec: &ExperimentSpec, n: usize) -> taskilc::Realities {
    use taskilc::world::plant::{DEFAULT_SMOOTHING_SPEED, Disturbance, Friction, Mismatch};
    use taskilc::world::sensing::{Sensing, VelocityEstimate};
    let joints = |p: &Option<PerJoint>| {
        JointVector::from_slice(&p.as_ref().map_or(vec![0.0; n], |p| p.values(n)))
    };
    let plant = spec.plant.clone().unwrap_or_default();
    // any friction field given builds the friction, so that each is checked
    let friction = (plant.viscous_nms.is_some()
        || plant.coulomb_nm.is_some()
        || plant.stribeck_nm.is_some()
        || plant.stribeck_speed_radps.is_some()
        || plant.smoothing_speed_radps.is_some())
    .then(|| Friction {
        viscous: joints(&plant.viscous_nms),
        coulomb: joints(&plant.coulomb_nm),
        stribeck: joints(&plant.stribeck_nm),
        stribeck_speed: plant.stribeck_speed_radps.unwrap_or(DEFAULT_STRIBECK_SPEED),
        smoothing_speed: plant
            .smoothing_speed_radps
            .unwrap_or(DEFAULT_SMOOTHING_SPEED),
    });
    let trials = spec.trials.clone().unwrap_or_default();
    let disturbance = (trials.repeating_torque_nm.is_some()
        || trials.random_torque_nm.is_some()
        || trials.disturbance_bandwidth_hz.is_some())
    .then(|| Disturbance {
        repeating_nm: joints(&trials.repeating_torque_nm),
        random_nm: joints(&trials.random_torque_nm),
        bandwidth_hz: trials
            .disturbance_bandwidth_hz
            .unwrap_or(DEFAULT_DISTURBANCE_BANDWIDTH_HZ),
    });
    taskilc::Realities {
        mismatch: Mismatch {
            mass_scale: plant.mass_scale.unwrap_or(1.0),
            link_mass_scale: plant.link_mass_scale.clone().unwrap_or_default(),
            link_inertia_scale: plant.link_inertia_scale.clone().unwrap_or_default(),
            link_length_scale: plant.link_length_scale.clone().unwrap_or_default(),
            payload_kg: plant.payload_kg.unwrap_or(0.0),
        },
        friction,
        sensing: spec.sensing.as_ref().map(|s| Sensing {
            q_noise_rad: s.q_noise_deg.to_radians(),
            qdot_noise_radps: s.qdot_noise_radps,
            counts_per_rev: s.encoder_counts_per_rev,
            velocity: match s.velocity {
                VelocitySpec::Exact => VelocityEstimate::Exact,
                VelocitySpec::Difference => VelocityEstimate::Difference {
                    cutoff_hz: s.velocity_cutoff_hz,
                },
            },
            delay_samples: s.delay_samples,
        }),
        control_rate_hz: spec.control.rate_hz,
        reset_error_rad: trials.reset_error_deg.to_radians(),
        disturbance,
        torque_limit: plant
            .torque_limit_nm
            .as_ref()
            .map(|l| JointVector::from_slice(&l.values(n))),
        seed: spec.seed,
    }
}

/// The Stribeck speed when `[plant]` gives a Stribeck torque without one (rad/s).
pub const DEFAULT_STRIBECK_SPEED: f64 = 0.1;
/// The disturbances' bandwidth when `[trials]` gives none (Hz).
pub const DEFAULT_DISTURBANCE_BANDWIDTH_HZ: f64 = 5.0;

/// The learning update's variants of `[learning]`.
fn learning_options(l: &LearningSpec) -> taskilc::learning::LearningOptions {
    use taskilc::learning::{LearnUntil, LearningOptions, QFilter};
    LearningOptions {
        q_filter: l.q_filter.map(|q| QFilter {
            order: q.order,
            cutoff_hz: q.cutoff_hz,
        }),
        forgetting: l.forgetting,
        learn_until: match l.learn_until {
            LearnUntilSpec::Motion => LearnUntil::Motion,
            LearnUntilSpec::End => LearnUntil::End,
        },
    }
}

/// Builds and validates the experiment of `spec`; `source` names the file in refusals. With
/// `known`, validated by [`Experiment::check_reusing`] with it ([`crate::Source::load_reusing`]).
pub fn experiment(
    spec: &ExperimentSpec,
    source: &str,
    files: &Files,
    known: Option<Integration>,
) -> Result<(Experiment, Integration), InputError> {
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
    let (robot, limits) = robot(&spec.robot, &spec.name, source, files)?;
    let robot = with_task(robot, spec, source)?;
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
        learning: learning(&spec.learning, source)?,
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
    Ok((experiment, integration))
}

/// `initial.solve` (or no `q0_deg`): the posture nearest the guess whose tool is on x_d(0), and
/// with contact whose pen is on the paper; refused with the residual if there is none near it.
fn solve_start(experiment: &mut Experiment, guess: &[f64], source: &str) -> Result<(), InputError> {
    if guess.iter().any(|q| !q.is_finite()) {
        return Ok(()); // refused by validate, with the joint
    }
    match experiment.start_on_path() {
        Ok(q) => {
            experiment.q0 = q;
            Ok(())
        }
        Err(residual) => {
            let (x, _) = experiment.motion.desired(0.0);
            Err(InputError::new(
                source,
                "initial.q0_deg",
                list(guess),
                format!(
                    "no posture near this guess puts the tool on x_d(0) = ({}) m{}: {residual:.3e} m left after 100 Newton steps; try another guess",
                    (0..experiment.robot.task().dim())
                        .map(|i| format!("{:.4}", x[i]))
                        .collect::<Vec<_>>()
                        .join(", "),
                    if experiment.contact.is_some() {
                        " with the pen on the paper"
                    } else {
                        ""
                    }
                ),
            ))
        }
    }
}

/// With contact, a start posture off the paper: moved onto it with `project_q0`, else refused
/// with the distance and the nearest posture on it.
fn start_on_paper(
    experiment: &mut Experiment,
    spec: &ExperimentSpec,
    source: &str,
) -> Result<(), InputError> {
    if experiment.q0.iter().any(|q| !q.is_finite()) {
        return Ok(()); // refused by validate, with the joint
    }
    let Some(phi) = experiment
        .start_constraint_value()
        .filter(|phi| phi.abs() > CONSTRAINT_TOLERANCE)
    else {
        return Ok(());
    };
    let projected = experiment.projected_start_posture();
    match (spec.initial.project_q0, projected) {
        (true, Some(q)) => {
            experiment.q0 = q;
            Ok(())
        }
        (_, projected) => {
            let offer = match projected {
                Some(q) => format!(
                    "; set initial.project_q0 = true to start from the nearest posture on it, q0_deg = {} (or initial.solve = \"nearest\" to put the pen on x_d(0) too)",
                    list(&q.iter().map(|x| x.to_degrees()).collect::<Vec<_>>())
                ),
                None => "; no posture on the paper was found near it".to_string(),
            };
            let mut e = taskilc::experiment::rules::off_the_paper(
                spec.initial.q0_deg.as_deref().unwrap_or_default(),
                phi,
            );
            e.reason.push_str(&offer);
            Err(InputError::from_core(source, e))
        }
    }
}

/// `[robot]`: a planar chain from link lists, a serial chain joint by joint, or a chain of a
/// URDF file (found in `files`), with the joint limits the file gives (as `robot.limits` asks).
pub fn robot(
    spec: &RobotSpec,
    name: &str,
    source: &str,
    files: &Files,
) -> Result<(Robot, Option<JointLimits>), InputError> {
    match spec {
        RobotSpec::Planar(p) => planar(p, name, source).map(|r| (r, None)),
        RobotSpec::Serial(s) => serial(s, name, source).map(|r| (r, None)),
        RobotSpec::Urdf(u) => urdf(u, source, files).map(|chain| {
            let given = chain
                .limits
                .iter()
                .any(|l| l.position.is_some() || l.effort.is_some());
            let limits = (u.limits != LimitsSpec::Ignore && given).then(|| JointLimits {
                position: chain.limits.iter().map(|l| l.position).collect(),
                effort: chain.limits.iter().map(|l| l.effort).collect(),
                enforce: u.limits == LimitsSpec::Enforce,
            });
            (chain.robot, limits)
        }),
    }
}

/// The chain of a URDF robot. A refusal about the file's content names the URDF file and the
/// element; one about `base_link` or `tip_link` names the experiment file and the field.
pub fn urdf(
    u: &UrdfRobotSpec,
    source: &str,
    files: &Files,
) -> Result<taskilc_urdf::UrdfChain, InputError> {
    finite(source, "robot.gravity_mps2", &u.gravity_mps2)?;
    finite(source, "robot.tool_m", &u.tool_m)?;
    let (text, shown) = files.read(&u.file).map_err(|why| {
        InputError::new(
            source,
            "robot.file",
            format!("{:?}", u.file),
            format!("cannot read the URDF file: {why}"),
        )
    })?;
    let spec = taskilc_urdf::ChainSpec {
        base_link: u.base_link.clone(),
        tip_link: u.tip_link.clone(),
        tool: u.tool_m.into(),
        gravity: u.gravity_mps2.into(),
    };
    taskilc_urdf::from_text(&text, &shown, &spec).map_err(|e| {
        if e.element.starts_with("robot.") {
            let mut err = InputError::new(source, e.element, format!("{:?}", e.value), e.reason);
            err.reason.push_str(&format!(" ({shown})"));
            err
        } else {
            InputError {
                file: e.file,
                path: e.element,
                value: e.value,
                reason: e.reason,
                line: None,
                set_by: None,
            }
        }
    })
}

fn planar(p: &PlanarRobotSpec, name: &str, source: &str) -> Result<Robot, InputError> {
    let n = p.lengths_m.len();
    if n == 0 || n > taskilc::MAX_DOF {
        return Err(InputError::new(
            source,
            "robot.lengths_m",
            list(&p.lengths_m),
            format!("needs 1 to {} links", taskilc::MAX_DOF),
        ));
    }
    Robot::planar(name, &p.lengths_m, &p.com_m, &p.masses_kg, &p.inertias_kgm2).map_err(|e| {
        let field = |what: &str| match what {
            "lengths" => "robot.lengths_m",
            "inertias_z" => "robot.inertias_kgm2",
            "mass" | "masses" => "robot.masses_kg",
            "coms" => "robot.com_m",
            _ => "robot",
        };
        match e {
            ModelError::Length { what, got, .. } => {
                let values = match what {
                    "coms" => &p.com_m,
                    "masses" => &p.masses_kg,
                    _ => &p.inertias_kgm2,
                };
                InputError::new(
                    source,
                    field(what),
                    list(values),
                    format!("has {got} entries, robot.lengths_m has {n}"),
                )
            }
            ModelError::NotPositive { what, index, value } => InputError::new(
                source,
                format!("{}[{}]", field(what), index + 1),
                value,
                positive_reason(value),
            ),
            ModelError::BadLink { index, reason } => InputError::new(
                source,
                format!("robot.com_m[{}]", index + 1),
                p.com_m[index],
                reason,
            ),
            other => InputError::about(source, "robot", other.to_string()),
        }
    })
}

fn serial(s: &SerialRobotSpec, name: &str, source: &str) -> Result<Robot, InputError> {
    if s.joints.is_empty() || s.joints.len() > taskilc::MAX_DOF {
        return Err(InputError::new(
            source,
            "robot.joints",
            format!("{} joints", s.joints.len()),
            format!("needs 1 to {} joints", taskilc::MAX_DOF),
        ));
    }
    finite(source, "robot.gravity_mps2", &s.gravity_mps2)?;
    finite(source, "robot.tool_m", &s.tool_m)?;
    let mut joints = Vec::with_capacity(s.joints.len());
    let mut links = Vec::with_capacity(s.joints.len());
    for (i, j) in s.joints.iter().enumerate() {
        let at = |f: &str| format!("robot.joints[{}].{f}", i + 1);
        finite(source, &at("origin_m"), &j.origin_m)?;
        finite(source, &at("axis"), &j.axis)?;
        finite(source, &at("com_m"), &j.com_m)?;
        finite(source, &at("inertia_kgm2"), &j.inertia_kgm2)?;
        let rpy = j.rotation_rpy_deg.unwrap_or_default();
        finite(source, &at("rotation_rpy_deg"), &rpy)?;
        let axis = Vector3::from(j.axis);
        if axis.norm() < 1e-12 {
            return Err(InputError::new(
                source,
                at("axis"),
                list(&j.axis),
                "must not be zero",
            ));
        }
        let [ixx, iyy, izz, ixy, ixz, iyz] = j.inertia_kgm2;
        joints.push(Joint {
            origin: j.origin_m.into(),
            rotation: *Rotation3::from_euler_angles(
                rpy[0].to_radians(),
                rpy[1].to_radians(),
                rpy[2].to_radians(),
            )
            .matrix(),
            axis: Unit::new_normalize(axis),
        });
        links.push(Link {
            mass: j.mass_kg,
            com: j.com_m.into(),
            inertia: Matrix3::new(ixx, ixy, ixz, ixy, iyy, iyz, ixz, iyz, izz),
        });
    }
    Robot::new(name, joints, links, s.tool_m.into(), s.gravity_mps2.into()).map_err(|e| match e {
        ModelError::NotPositive { index, value, .. } => InputError::new(
            source,
            format!("robot.joints[{}].mass_kg", index + 1),
            value,
            positive_reason(value),
        ),
        ModelError::BadLink { index, reason } => InputError::new(
            source,
            format!("robot.joints[{}].inertia_kgm2", index + 1),
            list(&s.joints[index].inertia_kgm2),
            reason,
        ),
        other => InputError::about(source, "robot.joints", other.to_string()),
    })
}

fn timing(t: TimingSpec) -> Timing {
    match t {
        TimingSpec::MinJerk => Timing::MinJerk,
        TimingSpec::Cubic => Timing::Cubic,
    }
}

/// `[task]`: the robot with its task coordinates; a planar chain's are x and y.
fn with_task(robot: Robot, spec: &ExperimentSpec, source: &str) -> Result<Robot, InputError> {
    let coords: Vec<usize> = (spec.task.coordinates.iter())
        .map(|c| match c {
            TaskCoordinate::X => 0,
            TaskCoordinate::Y => 1,
            TaskCoordinate::Z => 2,
        })
        .collect();
    let names: Vec<&str> = coords.iter().map(|&c| ["x", "y", "z"][c]).collect();
    let shown = format!("{names:?}");
    let Some(task) = taskilc::Task::new(&coords) else {
        return Err(InputError::new(
            source,
            "task.coordinates",
            shown,
            "must name 2 or 3 of \"x\", \"y\", \"z\", each once",
        ));
    };
    if task.dim() > robot.dof() {
        return Err(InputError::new(
            source,
            "task.coordinates",
            shown,
            format!(
                "has {} coordinates, more than the robot's {} joints",
                task.dim(),
                robot.dof()
            ),
        ));
    }
    Ok(robot.with_task(task))
}

/// A task point given with one entry per task coordinate (`m` of them), as a 3-vector.
fn task_point(field: &str, v: &[f64], m: usize, source: &str) -> Result<Vector3<f64>, InputError> {
    if v.len() != m {
        return Err(InputError::new(
            source,
            field,
            list(v),
            format!("has {} entries, the task has {m} coordinates", v.len()),
        ));
    }
    finite(source, field, v)?;
    Ok(Vector3::from_fn(|i, _| if i < m { v[i] } else { 0.0 }))
}

/// `[motion]` with its path table, for a task of `m` coordinates.
/// `quantum` is the simulation's dt: paths timed by a speed end on its grid.
pub fn motion(
    m: &MotionSpec,
    task: usize,
    source: &str,
    files: &Files,
    quantum: f64,
) -> Result<Arc<dyn DesiredMotion>, InputError> {
    let timing = timing(m.timing);
    let finite = |field: &str, v: &[f64]| finite(source, field, v);
    Ok(match &m.path {
        PathSpec::Lissajous { duration_s, figure } => {
            let center = task_point("motion.lissajous.center_m", &figure.center_m, task, source)?;
            finite("motion.lissajous.amplitude_m", &figure.amplitude_m)?;
            finite("motion.lissajous.harmonics", &figure.harmonics)?;
            Arc::new(TimedPath {
                path: Lissajous {
                    center,
                    amplitude: figure.amplitude_m.into(),
                    harmonics: figure.harmonics.into(),
                },
                timing,
                duration: *duration_s,
            })
        }
        PathSpec::Circle { duration_s, circle } => {
            let center = task_point("motion.circle.center_m", &circle.center_m, task, source)?;
            Arc::new(TimedPath {
                path: Circle {
                    center,
                    radius: circle.radius_m,
                },
                timing,
                duration: *duration_s,
            })
        }
        PathSpec::Waypoints(w) => waypoints(w, task, source, quantum)?,
        PathSpec::Csv(c) => csv_path(c, task, source, files)?,
        PathSpec::Text(t) => text_path(t, task, source, quantum)?,
        PathSpec::Svg(s) => svg_path(s, source, files, quantum)?,
        PathSpec::Polyline(p) => {
            let vertices = (p.vertices_m.iter().enumerate())
                .map(|(i, v)| {
                    let field = format!("motion.polyline.vertices_m[{}]", i + 1);
                    if v.len() != task {
                        return Err(InputError::new(
                            source,
                            field,
                            list(v),
                            format!("has {} entries, the task has {task} coordinates", v.len()),
                        ));
                    }
                    Ok(Vector3::from_fn(|j, _| if j < task { v[j] } else { 0.0 }))
                })
                .collect::<Result<Vec<_>, _>>()?;
            let polyline =
                Polyline::new(vertices, p.edge_time_s, p.dwell_s, timing).map_err(|e| match e {
                    PathError::TooFewVertices(_) => InputError::new(
                        source,
                        "motion.polyline.vertices_m",
                        format!("{:?}", p.vertices_m),
                        "needs at least two vertices",
                    ),
                    PathError::NonFinite(i) => {
                        let v = &p.vertices_m[i];
                        let j = v.iter().position(|x| !x.is_finite()).unwrap_or(0);
                        InputError::new(
                            source,
                            format!("motion.polyline.vertices_m[{}][{}]", i + 1, j + 1),
                            v[j],
                            "must be finite",
                        )
                    }
                    PathError::Time {
                        field,
                        value,
                        reason,
                    } => InputError::new(
                        source,
                        match field {
                            "edge_time" => "motion.polyline.edge_time_s",
                            _ => "motion.polyline.dwell_s",
                        },
                        value,
                        reason,
                    ),
                })?;
            Arc::new(polyline)
        }
    })
}

/// `[learning]`: D-type (eq. 3) or PI-type (eq. 23).
pub fn learning(l: &LearningSpec, source: &str) -> Result<Arc<dyn LearningLaw>, InputError> {
    Ok(match l.law {
        LawSpec::D => {
            if let Some(psi) = l.psi.filter(|p| *p != 0.0) {
                return Err(InputError::new(
                    source,
                    "learning.psi",
                    psi,
                    "is only used by law = \"PI\" (eq. 23)",
                ));
            }
            Arc::new(DType { phi: l.phi })
        }
        LawSpec::Pi => {
            let Some(psi) = l.psi else {
                return Err(InputError::about(
                    source,
                    "learning",
                    "missing field `psi` (law = \"PI\", eq. 23)",
                ));
            };
            Arc::new(PiType { phi: l.phi, psi })
        }
    })
}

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

/// `[motion.waypoints]`: a clamped spline in time through the points (smooth, `times_s`), one
/// chord-length spline from rest to rest (smooth, `speed_mps`), or a stop at every point (not
/// smooth: each edge from rest to rest, in its time or at the speed).
fn waypoints(
    w: &WaypointsSpec,
    task: usize,
    source: &str,
    quantum: f64,
) -> Result<Arc<dyn DesiredMotion>, InputError> {
    let field = |f: &str| format!("motion.waypoints.{f}");
    let points = (w.points_m.iter().enumerate())
        .map(|(i, p)| {
            task_point(
                &format!("{}[{}]", field("points_m"), i + 1),
                p,
                task,
                source,
            )
        })
        .collect::<Result<Vec<_>, _>>()?;
    if points.len() < 2 {
        return Err(InputError::new(
            source,
            field("points_m"),
            format!("{} points", points.len()),
            "needs at least two points",
        ));
    }
    match (&w.times_s, w.speed_mps) {
        (Some(times), None) => {
            if times.len() != points.len() {
                return Err(InputError::new(
                    source,
                    field("times_s"),
                    list(times),
                    format!("has {} entries, points_m has {}", times.len(), points.len()),
                ));
            }
            finite(source, &field("times_s"), times)?;
            if times[0] != 0.0 {
                return Err(InputError::new(
                    source,
                    format!("{}[1]", field("times_s")),
                    times[0],
                    "must be 0: the path starts at t = 0",
                ));
            }
            if let Some(i) = (1..times.len()).find(|&i| times[i] <= times[i - 1]) {
                return Err(InputError::new(
                    source,
                    format!("{}[{}]", field("times_s"), i + 1),
                    times[i],
                    format!("must be after the time before it, {}", times[i - 1]),
                ));
            }
            if w.smooth {
                let spline = TimedSpline::new("waypoints", times.clone(), points)
                    .map_err(|e| InputError::new(source, field("points_m"), "", e.to_string()))?;
                Ok(Arc::new(spline))
            } else {
                let edges = (0..points.len() - 1)
                    .map(|i| {
                        (
                            vec![points[i], points[i + 1]],
                            times[i + 1] - times[i],
                            true,
                        )
                    })
                    .collect();
                let path = Strokes::from_pieces("waypoints", edges, false)
                    .map_err(|e| InputError::new(source, field("points_m"), "", e.to_string()))?;
                Ok(Arc::new(path))
            }
        }
        (None, Some(speed)) => {
            if !(speed > 0.0 && speed.is_finite()) {
                return Err(InputError::new(
                    source,
                    field("speed_mps"),
                    speed,
                    positive_reason(speed),
                ));
            }
            let corner = if w.smooth { 360.0 } else { 0.0 };
            let path = Strokes::with_corners("waypoints", &[points], speed, false, corner, quantum)
                .map_err(|e| InputError::new(source, field("points_m"), "", e.to_string()))?;
            Ok(Arc::new(path))
        }
        _ => Err(InputError::about(
            source,
            "motion.waypoints",
            "give either times_s (one per point) or speed_mps, not both",
        )),
    }
}

/// `[motion.csv]`: the file's columns of time and task coordinates, a clamped spline through
/// them. Refused: a missing column, a value that is not a number, a first time other than 0,
/// times that do not increase, fewer than two rows.
fn csv_path(
    c: &CsvPathSpec,
    task: usize,
    source: &str,
    files: &Files,
) -> Result<Arc<dyn DesiredMotion>, InputError> {
    let (text, shown) = files.read(&c.file).map_err(|why| {
        InputError::new(
            source,
            "motion.csv.file",
            format!("{:?}", c.file),
            format!("cannot read the path: {why}"),
        )
    })?;
    let names = ["x", "y", "z"];
    let default: Vec<String> = std::iter::once("t".to_string())
        .chain(names[..task].iter().map(|s| s.to_string()))
        .collect();
    let columns = c.columns.clone().unwrap_or(default);
    if columns.len() != task + 1 {
        return Err(InputError::new(
            source,
            "motion.csv.columns",
            format!("{columns:?}"),
            format!("must name the time and the task's {task} coordinates"),
        ));
    }
    let bad = |row: usize, what: String| InputError::new(&shown, format!("row {row}"), "", what);
    let mut reader = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .from_reader(text.as_bytes());
    let header: Vec<String> = (reader.headers())
        .map_err(|e| bad(1, format!("not a CSV header: {e}")))?
        .iter()
        .map(str::to_string)
        .collect();
    let index = (columns.iter())
        .map(|name| {
            header.iter().position(|h| h == name).ok_or_else(|| {
                InputError::new(
                    &shown,
                    "header",
                    header.join(","),
                    format!("has no column {name:?} (motion.csv.columns asks for {columns:?})"),
                )
            })
        })
        .collect::<Result<Vec<_>, _>>()?;
    let (mut times, mut points) = (Vec::new(), Vec::new());
    for (r, record) in reader.records().enumerate() {
        let row = r + 2; // the header is row 1
        let record = record.map_err(|e| bad(row, format!("unreadable: {e}")))?;
        let mut values = [0.0; 4];
        for (k, &i) in index.iter().enumerate() {
            let cell = record.get(i).unwrap_or("");
            let v: f64 = cell
                .parse()
                .map_err(|_| bad(row, format!("{} = {cell:?} is not a number", columns[k])))?;
            if !v.is_finite() {
                return Err(bad(row, format!("{} = {cell} is not finite", columns[k])));
            }
            values[k] = v;
        }
        if times.is_empty() && values[0] != 0.0 {
            return Err(bad(
                row,
                format!("t = {} must be 0: the path starts at t = 0", values[0]),
            ));
        }
        if let Some(&last) = times.last()
            && values[0] <= last
        {
            return Err(bad(
                row,
                format!("t = {} is not after the row before it ({last})", values[0]),
            ));
        }
        times.push(values[0]);
        points.push(Vector3::from_fn(
            |i, _| if i < task { values[i + 1] } else { 0.0 },
        ));
    }
    if times.len() < 2 {
        return Err(InputError::new(
            &shown,
            "rows",
            times.len(),
            "a path needs at least two rows after the header",
        ));
    }
    let spline = TimedSpline::new("csv", times, points)
        .map_err(|e| InputError::new(&shown, "rows", "", e.to_string()))?;
    Ok(Arc::new(spline))
}

/// `[motion.text]`: the text's strokes in its font, joined by travel moves, at the speed.
fn text_path(
    t: &TextSpec,
    task: usize,
    source: &str,
    quantum: f64,
) -> Result<Arc<dyn DesiredMotion>, InputError> {
    let field = |f: &str| format!("motion.text.{f}");
    let origin = task_point(&field("origin_m"), &t.origin_m, task, source)?;
    for (f, v) in [("height_m", t.height_m), ("speed_mps", t.speed_mps)] {
        if !(v > 0.0 && v.is_finite()) {
            return Err(InputError::new(source, field(f), v, positive_reason(v)));
        }
    }
    if !(t.slant_deg.is_finite() && t.slant_deg.abs() < 60.0) {
        return Err(InputError::new(
            source,
            field("slant_deg"),
            t.slant_deg,
            "must be between -60 and 60 deg",
        ));
    }
    let refuse = |why: String| InputError::new(source, field("text"), format!("{:?}", t.text), why);
    let strokes = crate::text::strokes(t.font, &t.text, t.height_m, origin, t.slant_deg)
        .map_err(|e| refuse(e.to_string()))?;
    let (corner, pen) = (Strokes::CORNER_DEG, true);
    let path = Strokes::with_corners("text", &strokes, t.speed_mps, pen, corner, quantum)
        .map_err(|e| refuse(e.to_string()))?;
    Ok(Arc::new(path))
}

/// `[motion.svg]`: the drawing's subpaths as strokes in the box, joined by travel moves.
fn svg_path(
    s: &SvgSpec,
    source: &str,
    files: &Files,
    quantum: f64,
) -> Result<Arc<dyn DesiredMotion>, InputError> {
    let field = |f: &str| format!("motion.svg.{f}");
    finite(source, &field("box_m"), &s.box_m)?;
    let [x0, y0, x1, y1] = s.box_m;
    if !(x1 > x0 && y1 > y0) {
        return Err(InputError::new(
            source,
            field("box_m"),
            list(&s.box_m),
            "must be [x0, y0, x1, y1] with x1 > x0 and y1 > y0",
        ));
    }
    finite(source, &field("third_m"), &[s.third_m])?;
    if !(s.speed_mps > 0.0 && s.speed_mps.is_finite()) {
        return Err(InputError::new(
            source,
            field("speed_mps"),
            s.speed_mps,
            positive_reason(s.speed_mps),
        ));
    }
    let (text, shown) = files.read(&s.file).map_err(|why| {
        InputError::new(
            source,
            field("file"),
            format!("{:?}", s.file),
            format!("cannot read the drawing: {why}"),
        )
    })?;
    let sub = crate::svg::subpaths(&text, s.element_id.as_deref())
        .map_err(|why| InputError::about(&shown, "", why))?;
    let strokes = crate::svg::into_box(&sub, s.box_m, s.third_m);
    let path = Strokes::with_corners(
        "svg",
        &strokes,
        s.speed_mps,
        true,
        Strokes::CORNER_DEG,
        quantum,
    )
    .map_err(|e| InputError::about(&shown, "", e.to_string()))?;
    Ok(Arc::new(path))
}
