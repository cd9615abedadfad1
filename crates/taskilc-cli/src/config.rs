//! Experiment files: TOML in SI units (angles in degrees where a person types them), parsed
//! strictly and checked field by field, so that every mistake gets one line naming the file,
//! the field and the value.

use serde::Deserialize;
use std::path::Path;
use std::sync::Arc;
use taskilc::{
    DType, Damping, Experiment, JointVector, Lissajous, PiType, Robot, TaskGains, TimedPath,
    Timing, kinematics,
};

/// The built-in default experiment: exactly `experiments/lissajous.toml`.
pub const DEFAULT_EXPERIMENT: &str = include_str!("../../../experiments/lissajous.toml");
/// The name shown for the built-in default in messages.
pub const DEFAULT_SOURCE: &str = "<built-in lissajous>";

/// A refused experiment file, already formatted as one line.
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct InputError(pub String);

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ExperimentFile {
    name: String,
    #[serde(default)]
    description: String,
    robot: RobotSpec,
    initial: InitialSpec,
    motion: MotionSpec,
    control: ControlSpec,
    learning: LearningSpec,
    simulation: SimulationSpec,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RobotSpec {
    kind: String,
    lengths_m: Vec<f64>,
    com_m: Vec<f64>,
    masses_kg: Vec<f64>,
    inertias_kgm2: Vec<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct InitialSpec {
    q0_deg: Vec<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct MotionSpec {
    duration_s: f64,
    hold_s: f64,
    timing: String,
    lissajous: Option<LissajousSpec>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct LissajousSpec {
    center_m: [f64; 2],
    amplitude_m: [f64; 2],
    harmonics: [f64; 2],
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ControlSpec {
    k_npm: f64,
    zeta0: f64,
    zeta1: f64,
    damping_nms: Option<Vec<f64>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct LearningSpec {
    law: String,
    phi: f64,
    #[serde(default)]
    psi: Option<f64>,
    trials: usize,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct SimulationSpec {
    dt_s: f64,
    max_joint_speed_radps: f64,
}

/// A parsed, checked experiment with what the checks noticed but allowed.
#[derive(Debug)]
pub struct Loaded {
    /// The experiment, ready to run.
    pub experiment: Experiment,
    /// Where it came from (a path or [`DEFAULT_SOURCE`]).
    pub source: String,
    /// One-line description from the file.
    pub description: String,
    /// Conditions that do not stop a run but a user should know of.
    pub warnings: Vec<String>,
}

/// Reads and checks an experiment file, or the built-in default when `path` is `None`.
pub fn load(path: Option<&Path>) -> Result<Loaded, InputError> {
    match path {
        None => parse(DEFAULT_EXPERIMENT, DEFAULT_SOURCE),
        Some(p) => {
            let shown = p.display().to_string();
            let text = std::fs::read_to_string(p).map_err(|e| {
                let why = match e.kind() {
                    std::io::ErrorKind::NotFound => "no such file".to_string(),
                    _ => e.to_string(),
                };
                InputError(format!("{shown}: cannot read the experiment file: {why}"))
            })?;
            parse(&text, &shown)
        }
    }
}

/// Parses and checks experiment text; `source` names it in messages.
pub fn parse(text: &str, source: &str) -> Result<Loaded, InputError> {
    let file: ExperimentFile = deserialize(text, source)?;
    build(file, source)
}

fn deserialize(text: &str, source: &str) -> Result<ExperimentFile, InputError> {
    let de = toml::Deserializer::parse(text)
        .map_err(|e| InputError(format!("{source}: {}", describe_toml(&e, text, None))))?;
    serde_path_to_error::deserialize(de).map_err(|e| {
        let path = e.path().to_string();
        let path = (path != ".").then_some(path);
        InputError(format!(
            "{source}: {}",
            describe_toml(e.inner(), text, path.as_deref())
        ))
    })
}

/// One line from a toml error: field path, the offending text, the message, the line.
fn describe_toml(e: &toml::de::Error, text: &str, path: Option<&str>) -> String {
    let msg = e.message().trim().replace('\n', " ");
    let (value, line) = match e.span() {
        Some(span) if span.start < text.len() => {
            let line = text[..span.start].matches('\n').count() + 1;
            let snippet: String = text[span.clone()].trim().chars().take(40).collect();
            (Some(snippet), Some(line))
        }
        _ => (None, None),
    };
    let mut out = String::new();
    if let Some(p) = path {
        out.push_str(p);
        let is_value_error = !msg.starts_with("missing field") && !msg.starts_with("unknown field");
        match &value {
            Some(v) if is_value_error && !v.is_empty() && !v.contains('\n') => {
                out.push_str(&format!(" = {v}"));
            }
            _ => {}
        }
        out.push_str(": ");
    }
    out.push_str(&msg);
    if let Some(l) = line {
        out.push_str(&format!(" (line {l})"));
    }
    out
}

fn bad(source: &str, field: &str, value: impl std::fmt::Display, why: &str) -> InputError {
    InputError(format!("{source}: {field} = {value}: {why}"))
}

fn positive(source: &str, field: &str, value: f64) -> Result<f64, InputError> {
    if value > 0.0 && value.is_finite() {
        Ok(value)
    } else {
        Err(bad(source, field, value, "must be positive"))
    }
}

fn all_positive(source: &str, field: &str, values: &[f64]) -> Result<(), InputError> {
    for (i, &v) in values.iter().enumerate() {
        positive(source, &format!("{field}[{i}]"), v)?;
    }
    Ok(())
}

fn fmt_list(v: &[f64]) -> String {
    let items: Vec<String> = v.iter().map(|x| format!("{x}")).collect();
    format!("[{}]", items.join(", "))
}

fn build(f: ExperimentFile, source: &str) -> Result<Loaded, InputError> {
    let mut warnings = Vec::new();
    if f.name.trim().is_empty()
        || !f
            .name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_')
    {
        return Err(bad(
            source,
            "name",
            format!("{:?}", f.name),
            "must be a non-empty name of letters, digits, '-' and '_' (it names the output folder)",
        ));
    }

    // robot
    let r = &f.robot;
    if r.kind != "planar" {
        return Err(bad(
            source,
            "robot.kind",
            format!("{:?}", r.kind),
            "unknown robot kind (expected \"planar\")",
        ));
    }
    let n = r.lengths_m.len();
    if n == 0 || n > taskilc::MAX_DOF {
        return Err(bad(
            source,
            "robot.lengths_m",
            fmt_list(&r.lengths_m),
            &format!("needs 1 to {} links", taskilc::MAX_DOF),
        ));
    }
    for (field, v) in [
        ("robot.com_m", &r.com_m),
        ("robot.masses_kg", &r.masses_kg),
        ("robot.inertias_kgm2", &r.inertias_kgm2),
    ] {
        if v.len() != n {
            return Err(bad(
                source,
                field,
                fmt_list(v),
                &format!("has {} entries, robot.lengths_m has {n}", v.len()),
            ));
        }
    }
    all_positive(source, "robot.lengths_m", &r.lengths_m)?;
    all_positive(source, "robot.masses_kg", &r.masses_kg)?;
    all_positive(source, "robot.inertias_kgm2", &r.inertias_kgm2)?;
    for (i, &c) in r.com_m.iter().enumerate() {
        if !c.is_finite() {
            return Err(bad(
                source,
                &format!("robot.com_m[{i}]"),
                c,
                "must be finite",
            ));
        }
    }
    let robot = Robot::planar(
        f.name.clone(),
        &r.lengths_m,
        &r.com_m,
        &r.masses_kg,
        &r.inertias_kgm2,
    )
    .map_err(|e| InputError(format!("{source}: robot: {e}")))?;

    // start posture
    let q0 = &f.initial.q0_deg;
    if q0.len() != n {
        return Err(bad(
            source,
            "initial.q0_deg",
            fmt_list(q0),
            &format!("has {} entries, the robot has {n} joints", q0.len()),
        ));
    }
    if let Some(bad_q) = q0.iter().find(|q| !q.is_finite()) {
        return Err(bad(source, "initial.q0_deg", bad_q, "must be finite"));
    }

    // motion
    let m = &f.motion;
    let duration = positive(source, "motion.duration_s", m.duration_s)?;
    if !(m.hold_s >= 0.0 && m.hold_s.is_finite()) {
        return Err(bad(
            source,
            "motion.hold_s",
            m.hold_s,
            "must be zero or positive",
        ));
    }
    let timing = match m.timing.as_str() {
        "min-jerk" => Timing::MinJerk,
        "cubic" => Timing::Cubic,
        other => {
            return Err(bad(
                source,
                "motion.timing",
                format!("{other:?}"),
                "unknown timing (expected \"min-jerk\" or \"cubic\")",
            ));
        }
    };
    let Some(l) = &m.lissajous else {
        return Err(InputError(format!(
            "{source}: motion: missing the path table [motion.lissajous]"
        )));
    };
    for (field, v) in [
        ("motion.lissajous.center_m", &l.center_m),
        ("motion.lissajous.amplitude_m", &l.amplitude_m),
        ("motion.lissajous.harmonics", &l.harmonics),
    ] {
        if let Some(x) = v.iter().find(|x| !x.is_finite()) {
            return Err(bad(source, field, x, "must be finite"));
        }
    }
    let motion = Arc::new(TimedPath {
        path: Lissajous {
            center: l.center_m.into(),
            amplitude: l.amplitude_m.into(),
            harmonics: l.harmonics.into(),
        },
        timing,
        duration,
    });

    // feedback gains
    let c = &f.control;
    let k = positive(source, "control.k_npm", c.k_npm)?;
    let zeta1 = positive(source, "control.zeta1", c.zeta1)?;
    let zeta0 = positive(source, "control.zeta0", c.zeta0)?;
    let damping = match &c.damping_nms {
        None => Damping::FromInertia,
        Some(d) => {
            if d.len() != n {
                return Err(bad(
                    source,
                    "control.damping_nms",
                    fmt_list(d),
                    &format!("has {} entries, the robot has {n} joints", d.len()),
                ));
            }
            for (i, &x) in d.iter().enumerate() {
                if !(x >= 0.0 && x.is_finite()) {
                    return Err(bad(
                        source,
                        &format!("control.damping_nms[{i}]"),
                        x,
                        "must be zero or positive",
                    ));
                }
            }
            Damping::Given(d.clone())
        }
    };

    // learning
    let lr = &f.learning;
    if !lr.phi.is_finite() {
        return Err(bad(source, "learning.phi", lr.phi, "must be finite"));
    }
    if lr.trials == 0 {
        return Err(bad(source, "learning.trials", 0, "must be at least 1"));
    }
    let learning: Arc<dyn taskilc::LearningLaw> = match lr.law.as_str() {
        "D" | "d" => {
            if lr.psi.is_some_and(|p| p != 0.0) {
                return Err(bad(
                    source,
                    "learning.psi",
                    lr.psi.unwrap_or_default(),
                    "is only used by law = \"PI\" (eq. 23)",
                ));
            }
            Arc::new(DType { phi: lr.phi })
        }
        "PI" | "pi" | "PD" | "pd" => {
            let Some(psi) = lr.psi else {
                return Err(InputError(format!(
                    "{source}: learning: missing field `psi` (law = \"PI\", eq. 23)"
                )));
            };
            if !psi.is_finite() {
                return Err(bad(source, "learning.psi", psi, "must be finite"));
            }
            Arc::new(PiType { phi: lr.phi, psi })
        }
        other => {
            return Err(bad(
                source,
                "learning.law",
                format!("{other:?}"),
                "unknown learning law (expected \"D\" for eq. 3 or \"PI\" for eq. 23)",
            ));
        }
    };

    // simulation grid
    let s = &f.simulation;
    let dt = positive(source, "simulation.dt_s", s.dt_s)?;
    let max_speed = positive(
        source,
        "simulation.max_joint_speed_radps",
        s.max_joint_speed_radps,
    )?;
    let horizon = duration + m.hold_s;
    let steps = horizon / dt;
    if (steps - steps.round()).abs() > 1e-6 * steps.max(1.0) || steps.round() < 1.0 {
        return Err(bad(
            source,
            "simulation.dt_s",
            dt,
            &format!(
                "does not divide the horizon duration_s + hold_s = {horizon} s into whole steps"
            ),
        ));
    }
    if steps > 5e7 {
        return Err(bad(
            source,
            "simulation.dt_s",
            dt,
            &format!("gives {steps:.0} steps per trial; choose at most 5e7"),
        ));
    }

    let experiment = Experiment {
        name: f.name.clone(),
        robot,
        q0: JointVector::from_degrees(q0),
        motion,
        hold: m.hold_s,
        gains: TaskGains { k, zeta0, zeta1 },
        damping,
        learning,
        trials: lr.trials,
        dt,
        max_joint_speed: max_speed,
    };
    experiment
        .validate()
        .map_err(|e| InputError(format!("{source}: {e}")))?;

    // reachability: every desired point within the arm's reach from the base
    let reach = experiment.robot.reach();
    let samples = 2000;
    for i in 0..=samples {
        let t = duration * i as f64 / samples as f64;
        let (xd, _) = experiment.motion.desired(t);
        if xd.norm() > reach {
            return Err(InputError(format!(
                "{source}: motion.lissajous: the desired point ({:.4}, {:.4}) m at t = {t:.3} s is {:.4} m from the base, beyond the arm's reach of {reach:.4} m",
                xd.x,
                xd.y,
                xd.norm()
            )));
        }
    }

    // allowed but noteworthy
    let bound = experiment.gains.phi_bound();
    if !experiment.condition_holds() {
        warnings.push(format!(
            "learning.phi = {} is outside the sufficient convergence condition 0 < Phi < 2 zeta1 sqrt(k) = {bound:.4}; learning may still converge, or may not",
            lr.phi
        ));
    }
    let mut ws = taskilc::Workspace::new(&experiment.robot);
    kinematics::forward_kinematics(&experiment.robot, &mut ws, &experiment.q0);
    let (xd0, _) = experiment.motion.desired(0.0);
    let gap = (ws.task_position() - xd0).norm();
    if gap > 1e-3 {
        warnings.push(format!(
            "initial.q0_deg puts the endpoint {:.1} mm from the path's start x_d(0); the first trial begins with that error",
            gap * 1e3
        ));
    }

    Ok(Loaded {
        experiment,
        source: source.to_string(),
        description: f.description,
        warnings,
    })
}
