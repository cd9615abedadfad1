//! Experiment files: TOML in SI units (angles in degrees where a person types them), parsed
//! strictly and checked field by field, so that every mistake gets one line naming the file,
//! the field and the value.

use nalgebra::Vector2;
use serde::Deserialize;
use std::path::Path;
use std::sync::Arc;
use taskilc::constraint::{PointOnPlane, Stabilization};
use taskilc::experiment::{CONSTRAINT_TOLERANCE, ContactSetup};
use taskilc::{
    Circle, DType, Damping, DesiredMotion, Experiment, JointVector, Lissajous, PiType, Polyline,
    Robot, TaskGains, TimedPath, Timing, kinematics,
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
    contact: Option<ContactSpec>,
    #[serde(default)]
    provenance: ProvenanceSpec,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RobotSpec {
    kind: String,
    // kind = "planar"
    lengths_m: Option<Vec<f64>>,
    com_m: Option<Vec<f64>>,
    masses_kg: Option<Vec<f64>>,
    inertias_kgm2: Option<Vec<f64>>,
    // kind = "serial"
    gravity_mps2: Option<[f64; 3]>,
    tool_m: Option<[f64; 3]>,
    joints: Option<Vec<JointSpec>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct JointSpec {
    origin_m: [f64; 3],
    rotation_rpy_deg: Option<[f64; 3]>,
    axis: [f64; 3],
    mass_kg: f64,
    com_m: [f64; 3],
    inertia_kgm2: [f64; 6],
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ContactSpec {
    plane_height_m: f64,
    lambda_d_n: f64,
    force_gain: f64,
    stabilization_omega_radps: f64,
    stabilization_zeta: f64,
    #[serde(default)]
    project: bool,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct CircleSpec {
    center_m: [f64; 2],
    radius_m: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct InitialSpec {
    q0_deg: Vec<f64>,
    #[serde(default)]
    project_q0: bool,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct MotionSpec {
    duration_s: Option<f64>,
    hold_s: f64,
    timing: String,
    lissajous: Option<LissajousSpec>,
    polyline: Option<PolylineSpec>,
    circle: Option<CircleSpec>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct PolylineSpec {
    vertices_m: Vec<[f64; 2]>,
    edge_time_s: f64,
    dwell_s: f64,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct ProvenanceSpec {
    #[serde(default)]
    derived: Vec<String>,
    #[serde(default)]
    reconstructed: Vec<String>,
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
    #[serde(default)]
    gravity_compensation: bool,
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
    /// Every parameter of the file, flattened, with where its value comes from.
    pub parameters: Vec<Parameter>,
}

/// One parameter of an experiment file, for reports.
#[derive(Debug, Clone, PartialEq)]
pub struct Parameter {
    /// Dotted path, e.g. `control.zeta1`.
    pub path: String,
    /// The value as written (TOML syntax).
    pub value: String,
    /// `"derived"`, `"reconstructed"`, or `""` (as given).
    pub origin: &'static str,
}

/// Flattens a TOML table into dotted paths and values, skipping metadata tables.
fn flatten(prefix: &str, table: &toml::Table, out: &mut Vec<(String, String)>) {
    for (key, value) in table {
        let path = if prefix.is_empty() {
            key.clone()
        } else {
            format!("{prefix}.{key}")
        };
        match value {
            toml::Value::Table(t) => flatten(&path, t, out),
            v => out.push((path, v.to_string())),
        }
    }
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
    // the same text as a plain table, for the parameter list and the provenance check
    let table: toml::Table = toml::from_str(text)
        .map_err(|e| InputError(format!("{source}: {}", describe_toml(&e, text, None))))?;
    let mut flat = Vec::new();
    flatten("", &table, &mut flat);
    flat.retain(|(p, _)| !p.starts_with("provenance.") && p != "name" && p != "description");
    let prov = &file.provenance;
    for (list, field) in [
        (&prov.derived, "provenance.derived"),
        (&prov.reconstructed, "provenance.reconstructed"),
    ] {
        for (i, p) in list.iter().enumerate() {
            if !flat.iter().any(|(q, _)| q == p) {
                return Err(bad(
                    source,
                    &format!("{field}[{i}]"),
                    format!("{p:?}"),
                    "names no parameter of this file",
                ));
            }
        }
    }
    let parameters = flat
        .into_iter()
        .map(|(path, value)| {
            let origin = if prov.reconstructed.contains(&path) {
                "reconstructed"
            } else if prov.derived.contains(&path) {
                "derived"
            } else {
                ""
            };
            Parameter {
                path,
                value,
                origin,
            }
        })
        .collect();
    let mut loaded = build(file, source)?;
    loaded.parameters = parameters;
    Ok(loaded)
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
    let robot = build_robot(&f.robot, &f.name, source)?;
    let n = robot.dof();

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
    let given = [
        m.lissajous.is_some(),
        m.polyline.is_some(),
        m.circle.is_some(),
    ];
    if given.iter().filter(|g| **g).count() > 1 {
        return Err(InputError(format!(
            "{source}: motion: more than one path table ([motion.lissajous], [motion.polyline], [motion.circle]); keep one"
        )));
    }
    let duration_of = |what: &str| -> Result<f64, InputError> {
        let Some(duration) = m.duration_s else {
            return Err(InputError(format!(
                "{source}: motion: missing field `duration_s` (the time T of the {what})"
            )));
        };
        positive(source, "motion.duration_s", duration)
    };
    let (motion, path_field): (Arc<dyn DesiredMotion>, &str) = match (&m.lissajous, &m.polyline) {
        (None, None) if m.circle.is_some() => {
            let c = m.circle.as_ref().expect("checked");
            let duration = duration_of("circle")?;
            if let Some(x) = c.center_m.iter().find(|x| !x.is_finite()) {
                return Err(bad(source, "motion.circle.center_m", x, "must be finite"));
            }
            positive(source, "motion.circle.radius_m", c.radius_m)?;
            let motion = TimedPath {
                path: Circle {
                    center: c.center_m.into(),
                    radius: c.radius_m,
                },
                timing,
                duration,
            };
            (Arc::new(motion), "motion.circle")
        }
        (Some(l), None) => {
            let duration = duration_of("Lissajous figure")?;
            for (field, v) in [
                ("motion.lissajous.center_m", &l.center_m),
                ("motion.lissajous.amplitude_m", &l.amplitude_m),
                ("motion.lissajous.harmonics", &l.harmonics),
            ] {
                if let Some(x) = v.iter().find(|x| !x.is_finite()) {
                    return Err(bad(source, field, x, "must be finite"));
                }
            }
            let motion = TimedPath {
                path: Lissajous {
                    center: l.center_m.into(),
                    amplitude: l.amplitude_m.into(),
                    harmonics: l.harmonics.into(),
                },
                timing,
                duration,
            };
            (Arc::new(motion), "motion.lissajous")
        }
        (None, Some(p)) => {
            if let Some(d) = m.duration_s {
                return Err(bad(
                    source,
                    "motion.duration_s",
                    d,
                    "is not used by a polyline, whose duration is edges x (edge_time_s + dwell_s); remove it",
                ));
            }
            if p.vertices_m.len() < 2 {
                return Err(bad(
                    source,
                    "motion.polyline.vertices_m",
                    format!("{:?}", p.vertices_m),
                    "needs at least two vertices",
                ));
            }
            for (i, v) in p.vertices_m.iter().enumerate() {
                if !(v[0].is_finite() && v[1].is_finite()) {
                    return Err(bad(
                        source,
                        &format!("motion.polyline.vertices_m[{i}]"),
                        format!("{v:?}"),
                        "must be finite",
                    ));
                }
            }
            positive(source, "motion.polyline.edge_time_s", p.edge_time_s)?;
            if !(p.dwell_s >= 0.0 && p.dwell_s.is_finite()) {
                return Err(bad(
                    source,
                    "motion.polyline.dwell_s",
                    p.dwell_s,
                    "must be zero or positive",
                ));
            }
            let vertices = p
                .vertices_m
                .iter()
                .map(|v| Vector2::new(v[0], v[1]))
                .collect();
            let motion = Polyline::new(vertices, p.edge_time_s, p.dwell_s, timing)
                .map_err(|e| InputError(format!("{source}: motion.polyline: {e}")))?;
            (Arc::new(motion), "motion.polyline")
        }
        (None, None) => {
            return Err(InputError(format!(
                "{source}: motion: missing the path, a [motion.lissajous], [motion.polyline] or [motion.circle] table"
            )));
        }
        (Some(_), Some(_)) => unreachable!("checked above"),
    };
    let duration = motion.duration();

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
    let Some(steps) = taskilc::experiment::whole_steps(horizon, dt) else {
        return Err(bad(
            source,
            "simulation.dt_s",
            dt,
            &format!(
                "does not divide the horizon duration_s + hold_s = {horizon} s into whole steps"
            ),
        ));
    };
    if steps > 50_000_000 {
        return Err(bad(
            source,
            "simulation.dt_s",
            dt,
            &format!("gives {steps} steps per trial; choose at most 5e7"),
        ));
    }

    // the pen on the paper (Section IV)
    let contact = match &f.contact {
        None => None,
        Some(c) => {
            if !c.plane_height_m.is_finite() {
                return Err(bad(
                    source,
                    "contact.plane_height_m",
                    c.plane_height_m,
                    "must be finite",
                ));
            }
            positive(source, "contact.lambda_d_n", c.lambda_d_n)?;
            for (field, v) in [
                ("contact.force_gain", c.force_gain),
                (
                    "contact.stabilization_omega_radps",
                    c.stabilization_omega_radps,
                ),
                ("contact.stabilization_zeta", c.stabilization_zeta),
            ] {
                if !(v >= 0.0 && v.is_finite()) {
                    return Err(bad(source, field, v, "must be zero or positive"));
                }
            }
            Some(ContactSetup {
                constraint: PointOnPlane::horizontal(c.plane_height_m),
                stabilization: Stabilization {
                    omega: c.stabilization_omega_radps,
                    zeta: c.stabilization_zeta,
                },
                lambda_d: c.lambda_d_n,
                force_gain: c.force_gain,
                project: c.project,
            })
        }
    };
    if f.initial.project_q0 && contact.is_none() {
        return Err(bad(
            source,
            "initial.project_q0",
            true,
            "needs a [contact] table: there is no constraint to project onto",
        ));
    }

    let mut experiment = Experiment {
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
        gravity_compensation: c.gravity_compensation,
        contact,
    };
    // a start posture off the paper: say by how much, offer the nearest posture on it
    if let Some(phi) = experiment
        .start_constraint_value()
        .filter(|phi| phi.abs() > CONSTRAINT_TOLERANCE)
    {
        let projected = experiment.projected_start_posture();
        match (f.initial.project_q0, projected) {
            (true, Some(q)) => experiment.q0 = q,
            (_, projected) => {
                let offer = match projected {
                    Some(q) => format!(
                        "; set initial.project_q0 = true to start from the nearest posture on it, q0_deg = {}",
                        fmt_list(&q.iter().map(|x| x.to_degrees()).collect::<Vec<_>>())
                    ),
                    None => "; no posture on the paper was found near it".to_string(),
                };
                return Err(bad(
                    source,
                    "initial.q0_deg",
                    fmt_list(q0),
                    &format!(
                        "puts the pen {:.3e} m {} the paper (it must be within {CONSTRAINT_TOLERANCE:e} m){offer}",
                        phi.abs(),
                        if phi > 0.0 { "above" } else { "below" }
                    ),
                ));
            }
        }
    }
    experiment
        .validate()
        .map_err(|e| InputError(format!("{source}: {e}")))?;

    // reachability, before anything is simulated
    let reach = Reach::of(&f.robot, &experiment);
    let why = |p: Vector2<f64>| {
        format!(
            "({:.4}, {:.4}) m is {:.4} m from {}, outside the arm's reach of {:.4} to {:.4} m",
            p.x,
            p.y,
            reach.distance(p),
            reach.from,
            reach.r_in,
            reach.r_out
        )
    };
    if let Some(p) = &f.motion.polyline {
        for (i, v) in p.vertices_m.iter().enumerate() {
            let v = Vector2::new(v[0], v[1]);
            if !reach.contains(v) {
                return Err(InputError(format!(
                    "{source}: motion.polyline.vertices_m[{i}] = {}",
                    why(v)
                )));
            }
        }
    }
    let samples = 4000;
    for i in 0..=samples {
        let t = duration * i as f64 / samples as f64;
        let (xd, _) = experiment.motion.desired(t);
        if !reach.contains(xd) {
            return Err(InputError(format!(
                "{source}: {path_field}: the desired point at t = {t:.3} s, {}",
                why(xd)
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
        parameters: Vec::new(),
    })
}

/// A region the tool can reach: for a planar chain the annulus `r_in <= |x| <= r_out` around its
/// base; for a serial chain a ball around the first joint that the others turn about (or the
/// base), cut by the contact plane if there is one (an upper bound: necessary, not sufficient).
struct Reach {
    center: nalgebra::Vector3<f64>,
    height: Option<f64>,
    r_in: f64,
    r_out: f64,
    from: &'static str,
}

impl Reach {
    fn of(spec: &RobotSpec, exp: &Experiment) -> Self {
        if let Some(l) = spec.lengths_m.as_ref().filter(|_| spec.kind == "planar") {
            let r_out: f64 = l.iter().sum();
            let longest = l.iter().fold(0.0_f64, |a, &b| a.max(b));
            return Self {
                center: nalgebra::Vector3::zeros(),
                height: None,
                r_in: (2.0 * longest - r_out).max(0.0),
                r_out,
                from: "the base",
            };
        }
        let robot = &exp.robot;
        let joints = robot.joints();
        // joint 2 at q = 0, if it sits on joint 1's axis (through the base origin)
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
            center,
            height: exp.contact.map(|c| c.constraint.offset),
            r_in: 0.0,
            r_out,
            from,
        }
    }

    fn distance(&self, p: Vector2<f64>) -> f64 {
        let dz = self.height.map_or(0.0, |h| h - self.center.z);
        ((p.x - self.center.x).powi(2) + (p.y - self.center.y).powi(2) + dz * dz).sqrt()
    }

    fn contains(&self, p: Vector2<f64>) -> bool {
        let d = self.distance(p);
        d <= self.r_out && d >= self.r_in
    }
}

/// Builds the robot of `[robot]`: a planar chain from link lists, or a serial chain joint by joint.
fn build_robot(r: &RobotSpec, name: &str, source: &str) -> Result<Robot, InputError> {
    let planar_fields = [
        ("lengths_m", r.lengths_m.is_some()),
        ("com_m", r.com_m.is_some()),
        ("masses_kg", r.masses_kg.is_some()),
        ("inertias_kgm2", r.inertias_kgm2.is_some()),
    ];
    let serial_fields = [
        ("gravity_mps2", r.gravity_mps2.is_some()),
        ("tool_m", r.tool_m.is_some()),
        ("joints", r.joints.is_some()),
    ];
    let (needed, unused) = match r.kind.as_str() {
        "planar" => (planar_fields, &serial_fields[..]),
        "serial" => {
            for (field, given) in serial_fields {
                if !given {
                    return Err(InputError(format!(
                        "{source}: robot: missing field `{field}` (kind = \"serial\")"
                    )));
                }
            }
            (planar_fields, &[][..])
        }
        other => {
            return Err(bad(
                source,
                "robot.kind",
                format!("{other:?}"),
                "unknown robot kind (expected \"planar\" or \"serial\")",
            ));
        }
    };
    let planar = r.kind == "planar";
    let unused: Vec<&str> = if planar {
        unused.iter().filter(|(_, g)| *g).map(|(f, _)| *f).collect()
    } else {
        needed.iter().filter(|(_, g)| *g).map(|(f, _)| *f).collect()
    };
    if let Some(field) = unused.first() {
        return Err(InputError(format!(
            "{source}: robot.{field}: not used by kind = {:?}; remove it",
            r.kind
        )));
    }
    if planar {
        for (field, given) in needed {
            if !given {
                return Err(InputError(format!(
                    "{source}: robot: missing field `{field}` (kind = \"planar\")"
                )));
            }
        }
        let (lengths, coms, masses, inertias) = (
            r.lengths_m.as_deref().unwrap_or_default(),
            r.com_m.as_deref().unwrap_or_default(),
            r.masses_kg.as_deref().unwrap_or_default(),
            r.inertias_kgm2.as_deref().unwrap_or_default(),
        );
        let n = lengths.len();
        if n == 0 || n > taskilc::MAX_DOF {
            return Err(bad(
                source,
                "robot.lengths_m",
                fmt_list(lengths),
                &format!("needs 1 to {} links", taskilc::MAX_DOF),
            ));
        }
        for (field, v) in [
            ("robot.com_m", coms),
            ("robot.masses_kg", masses),
            ("robot.inertias_kgm2", inertias),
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
        all_positive(source, "robot.lengths_m", lengths)?;
        all_positive(source, "robot.masses_kg", masses)?;
        all_positive(source, "robot.inertias_kgm2", inertias)?;
        for (i, &c) in coms.iter().enumerate() {
            if !c.is_finite() {
                return Err(bad(
                    source,
                    &format!("robot.com_m[{i}]"),
                    c,
                    "must be finite",
                ));
            }
        }
        return Robot::planar(name, lengths, coms, masses, inertias)
            .map_err(|e| InputError(format!("{source}: robot: {e}")));
    }
    // serial chain
    let specs = r.joints.as_deref().unwrap_or_default();
    if specs.is_empty() || specs.len() > taskilc::MAX_DOF {
        return Err(InputError(format!(
            "{source}: robot.joints: needs 1 to {} joints, got {}",
            taskilc::MAX_DOF,
            specs.len()
        )));
    }
    let finite3 = |field: String, v: &[f64]| -> Result<(), InputError> {
        match v.iter().find(|x| !x.is_finite()) {
            Some(x) => Err(bad(source, &field, x, "must be finite")),
            None => Ok(()),
        }
    };
    finite3(
        "robot.gravity_mps2".into(),
        &r.gravity_mps2.unwrap_or_default(),
    )?;
    finite3("robot.tool_m".into(), &r.tool_m.unwrap_or_default())?;
    let mut joints = Vec::new();
    let mut links = Vec::new();
    for (i, j) in specs.iter().enumerate() {
        let at = |f: &str| format!("robot.joints[{i}].{f}");
        finite3(at("origin_m"), &j.origin_m)?;
        finite3(at("axis"), &j.axis)?;
        finite3(at("com_m"), &j.com_m)?;
        finite3(at("inertia_kgm2"), &j.inertia_kgm2)?;
        let axis = nalgebra::Vector3::from(j.axis);
        if axis.norm() < 1e-12 {
            return Err(bad(
                source,
                &at("axis"),
                fmt_list(&j.axis),
                "must not be zero",
            ));
        }
        positive(source, &at("mass_kg"), j.mass_kg)?;
        let rpy = j.rotation_rpy_deg.unwrap_or_default();
        finite3(at("rotation_rpy_deg"), &rpy)?;
        let [ixx, iyy, izz, ixy, ixz, iyz] = j.inertia_kgm2;
        joints.push(taskilc::Joint {
            origin: j.origin_m.into(),
            rotation: *nalgebra::Rotation3::from_euler_angles(
                rpy[0].to_radians(),
                rpy[1].to_radians(),
                rpy[2].to_radians(),
            )
            .matrix(),
            axis: nalgebra::Unit::new_normalize(axis),
        });
        links.push(taskilc::Link {
            mass: j.mass_kg,
            com: j.com_m.into(),
            inertia: nalgebra::Matrix3::new(ixx, ixy, ixz, ixy, iyy, iyz, ixz, iyz, izz),
        });
    }
    Robot::new(
        name,
        joints,
        links,
        r.tool_m.unwrap_or_default().into(),
        r.gravity_mps2.unwrap_or_default().into(),
    )
    .map_err(|e| InputError(format!("{source}: robot: {e}")))
}
