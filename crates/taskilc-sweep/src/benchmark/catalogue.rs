//! The benchmark's catalogue, version 1: its tasks, its worlds and its laws, each by a fixed name,
//! and the rules that set a world's and a law's parameters for a task (see `docs/benchmark.md`).
//!
//! Every rule reads only the task as shipped: its robot, its gains, and for the saturating
//! world one calibration trial of the task in the ideal world with the D-type law. A cell's
//! overrides are therefore a function of its task, world and law alone, and so are its bytes.

use std::path::{Path, PathBuf};
use taskilc_experiment::{InputError, Override, Source};

/// The benchmark's version: the catalogue and the rules below. A change to either is a new
/// version.
pub const VERSION: &str = "v1";

/// The seed of every cell of a task and world: the same noise and reset errors for every law
/// (common random numbers), fixed per cell.
pub const SEED: u64 = 2026;

/// A task: an experiment by a fixed name.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Task {
    /// Its name in the leaderboard and on the command line.
    pub name: &'static str,
    /// The built-in experiment it runs, or `None` for the public arm found on this machine.
    pub preset: Option<&'static str>,
    /// One line on what it asks of a law.
    pub about: &'static str,
}

/// The tasks of version 1, in the leaderboard's order.
pub const TASKS: [Task; 7] = [
    Task {
        name: "lissajous",
        preset: Some("lissajous"),
        about: "the paper's Lissajous figure, planar 4-joint arm (eq. 19)",
    },
    Task {
        name: "triangle",
        preset: Some("triangle"),
        about: "the paper's triangle with corners, planar 4-joint arm",
    },
    Task {
        name: "pen-circle",
        preset: Some("handwriting-circle"),
        about: "the paper's circle written with the pen pressed on the paper, force learned (eqs. 24-29)",
    },
    Task {
        name: "pen-word",
        preset: Some("handwriting-word"),
        about: "a word written with pen lifts between its strokes",
    },
    Task {
        name: "write-ilc",
        preset: Some("write-ilc"),
        about: "the letters ILC written by the planar arm",
    },
    Task {
        name: "arm7-circle",
        preset: Some("arm7-circle"),
        about: "a circle in space by a seven-joint URDF arm under gravity",
    },
    Task {
        name: "panda-circle",
        preset: None,
        about: "a circle in space by Franka's Panda (example-robot-data's URDF, when installed)",
    },
];

/// The worlds of version 1, in the leaderboard's order, with one line each.
pub const WORLDS: [(&str, &str); 6] = [
    (
        "ideal",
        "the model is the robot; perfect sensors; a continuous controller",
    ),
    (
        "noise",
        "white sensor noise: 0.02 deg on the angles, 0.05 rad/s on the speeds",
    ),
    (
        "mismatch",
        "every mass and inertia 20 % heavier than the model; viscous friction b_i = 0.1 c_i and Coulomb friction F_c,i = c_i x 0.1 rad/s (smoothed over 0.1 rad/s), c_i the controller's joint damping",
    ),
    (
        "digital-250",
        "a 250 Hz digital controller (zero-order hold), the gains k, zeta_0 and zeta_1 halved together until its loop is stable",
    ),
    (
        "reset",
        "each trial starts 0.2 deg off q(0) per joint, drawn anew",
    ),
    (
        "saturation",
        "actuator i saturates at 0.2 G_i + 0.8 P_i (at least G_i): P_i its largest torque in the ideal world's first D-type trial, G_i its largest gravity torque along it",
    ),
];

/// The laws of version 1, in the leaderboard's order, with one line each on their parameters.
pub const LAWS: [(&str, &str); 7] = [
    (
        "D",
        "phi = half the tighter of 2 zeta_1 sqrt(k) and the sampled limit",
    ),
    ("PI", "phi as D, psi = phi / 2 (the paper's ratio)"),
    (
        "P",
        "phi_p = k / 2: the error at low frequency halves each trial",
    ),
    ("PD", "phi and phi_p at half of D's and P's"),
    ("norm-optimal", "the law's defaults: q = 1, r = 1e-6, s = 0"),
    (
        "gradient",
        "beta = auto: half the monotone limit 2 / ||Q^1/2 G||^2",
    ),
    (
        "inverse",
        "the law's defaults: beta = 1, alpha = 0, 20 LSQR iterations",
    ),
];

/// Where Franka's Panda URDF of example-robot-data is: `TASKILC_PANDA_URDF` if set, else the
/// pip package's place (`cmeel.prefix/share/example-robot-data`) in the site-packages of the
/// `python3` on `PATH`.
pub fn panda_urdf() -> Option<PathBuf> {
    if let Some(p) = std::env::var_os("TASKILC_PANDA_URDF") {
        return Some(PathBuf::from(p)).filter(|p| p.is_file());
    }
    let out = std::process::Command::new("python3")
        .args([
            "-c",
            "import sysconfig; print(sysconfig.get_paths()['purelib'])",
        ])
        .stderr(std::process::Stdio::null())
        .output()
        .ok()?;
    let site = String::from_utf8(out.stdout).ok()?;
    let f = Path::new(site.trim())
        .join("cmeel.prefix/share/example-robot-data/robots/panda_description/urdf/panda.urdf");
    f.is_file().then_some(f)
}

/// The Panda task's experiment: a circle in a horizontal plane in front of the robot, under
/// gravity with its compensation, at the seven-joint arm's gains.
const PANDA: &str = r#"name = "panda-circle"
description = "Franka's Panda (example-robot-data), horizontal circle in space, D-type learning"

[robot]
kind = "urdf"
file = "panda.urdf"
base_link = "panda_link0"
tip_link = "panda_link8"
tool_m = [0.0, 0.0, 0.10]
gravity_mps2 = [0.0, 0.0, -9.81]

[task]
coordinates = ["x", "y", "z"]

[initial]
q0_deg = [0.0, -30.0, 0.0, -120.0, 0.0, 90.0, 45.0]
solve = "nearest"

[motion]
duration_s = 2.0
hold_s = 1.0
timing = "cubic"

[motion.circle]
center_m = [0.45, 0.0, 0.40]
radius_m = 0.10

[control]
k_npm = 100.0
zeta0 = 0.5
zeta1 = 2.0
gravity_compensation = true

[learning]
law = "D"
phi = 30.0
trials = 10

[simulation]
dt_s = 0.001
max_joint_speed_radps = 1000.0
"#;

/// The task's experiment, or why it is skipped (the public arm's file not installed).
pub fn source(task: &Task) -> Result<Source, String> {
    match task.preset {
        Some(p) => Source::preset(p).map_err(|e| e.to_string()),
        None => {
            let urdf = panda_urdf().ok_or_else(|| {
                "skipped: Franka's Panda URDF is not installed (pip install example-robot-data, or set TASKILC_PANDA_URDF)".to_string()
            })?;
            let dir = urdf.parent().unwrap_or(Path::new(".")).to_path_buf();
            // the robot file's bytes in the text, so that the fingerprint of the task's cells
            // changes with them (shards run against another version do not merge)
            let bytes =
                std::fs::read(&urdf).map_err(|e| format!("skipped: {}: {e}", urdf.display()))?;
            let text = format!(
                "# robot file {} (FNV-1a {:016x})\n{}",
                urdf.display(),
                crate::spec::fnv1a(bytes.iter().copied()),
                PANDA.replace("panda.urdf", &urdf_name(&urdf))
            );
            Ok(Source {
                text,
                name: format!("<benchmark {}>", task.name),
                files: taskilc_experiment::Files::Dir(dir),
            })
        }
    }
}

fn urdf_name(p: &Path) -> String {
    p.file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "panda.urdf".into())
}

fn set(path: &str, value: impl std::fmt::Display) -> Override {
    Override::parse(&format!("{path}={value}")).expect("a rule's override")
}

fn list(values: &[f64]) -> String {
    let items: Vec<String> = values.iter().map(|v| format!("{v:e}")).collect();
    format!("[{}]", items.join(", "))
}

/// What a task's rules read of it, once.
#[derive(Clone, Debug)]
pub struct Calibration {
    /// The controller's joint damping c_i (N m s).
    pub damping: Vec<f64>,
    /// Each actuator's limit in the saturating world (N m): 0.2 G_i + 0.8 P_i, at least G_i,
    /// with P_i the largest |u_i| of the ideal world's first trial with the D-type law and G_i
    /// the largest gravity torque |g_i(q)| along it.
    pub saturation_nm: Vec<f64>,
    /// The digital world's gains: the halvings of k, ζ_0 and ζ_1 that make the 250 Hz
    /// controller's loop stable (its sampled loop at rest, then two D-type trials that run
    /// through); `None` when no halving does (the world does not apply to the task).
    pub digital: Option<DigitalGains>,
    /// A cell's relative cost: controller samples × joints, to order the tasks by.
    pub work: f64,
}

/// The speed over which the mismatched world's Coulomb friction turns from -F_c to F_c
/// (rad/s): its slope F_c / 0.1 is then the controller's own joint damping, not ten times it,
/// which would only make the world stiff to integrate.
pub const SMOOTHING_RADPS: f64 = 0.1;

/// The digital world's gains for a task.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DigitalGains {
    /// Halvings of the task's gains.
    pub halvings: u32,
    /// k (N/m).
    pub k_npm: f64,
    /// ζ_0.
    pub zeta0: f64,
    /// ζ_1.
    pub zeta1: f64,
}

/// The rate of the digital world (Hz).
pub const DIGITAL_RATE_HZ: f64 = 250.0;

/// Most halvings of the damping the digital world tries.
const MAX_HALVINGS: u32 = 8;

/// The calibration of `source`'s task (see [`Calibration`]).
pub fn calibrate(source: &Source) -> Result<Calibration, InputError> {
    let loaded = source.load(&[])?;
    let exp = &loaded.experiment;
    let damping: Vec<f64> = exp.damping_values().to_vec();
    let d_law = law_overrides("D", exp)?;
    let ideal = source.load(&with_trials(&d_law, 1))?;
    let mut learner = ideal
        .experiment
        .learner_with(ideal.integration)
        .map_err(|e| InputError::about(&source.name, "", e.to_string()))?;
    let mut rec = learner.new_record();
    learner
        .run_trial(&mut rec)
        .map_err(|e| InputError::about(&source.name, "", e.to_string()))?;
    let saturation = saturation_limits(&ideal.experiment.robot, &rec);
    let (k, z0, z1) = (exp.gains.k, exp.gains.zeta0, exp.gains.zeta1);
    let mut digital = None;
    for h in 0..=MAX_HALVINGS {
        let scale = 0.5_f64.powi(h as i32);
        let gains = (k * scale, z0 * scale, z1 * scale);
        let mut o = digital_overrides(gains);
        let Ok(l) = source.load(&o) else { continue };
        // the sampled loop at rest where its estimate is finite, then two D-type trials that
        // run through
        if l.experiment
            .digital_loop()
            .is_some_and(|d| d.spectral_radius.is_finite() && d.spectral_radius >= 1.0)
        {
            continue;
        }
        o.extend(law_overrides("D", &l.experiment)?);
        o.push(Override::trials(2));
        let Ok(l) = source.load(&o) else { continue };
        let runs = l
            .experiment
            .learner_with(l.integration)
            .is_ok_and(|mut learner| {
                let mut rec = learner.new_record();
                (0..2).all(|_| learner.run_trial(&mut rec).is_ok())
            });
        if runs {
            digital = Some(DigitalGains {
                halvings: h,
                k_npm: gains.0,
                zeta0: gains.1,
                zeta1: gains.2,
            });
            break;
        }
    }
    Ok(Calibration {
        work: (exp.samples() * exp.robot.dof()) as f64,
        damping,
        saturation_nm: saturation,
        digital,
    })
}

/// The digital world's overrides with the gains `(k, ζ_0, ζ_1)`.
fn digital_overrides((k, z0, z1): (f64, f64, f64)) -> Vec<Override> {
    vec![
        set("control.rate_hz", DIGITAL_RATE_HZ),
        set("control.k_npm", k),
        set("control.zeta0", z0),
        set("control.zeta1", z1),
    ]
}

fn with_trials(o: &[Override], n: usize) -> Vec<Override> {
    let mut o = o.to_vec();
    o.push(Override::trials(n));
    o
}

/// A world's overrides for a task with `calibration`: `Err` with the reason where the world
/// does not apply to the task; `None` for an unknown world.
pub fn world_overrides(world: &str, c: &Calibration) -> Option<Result<Vec<Override>, String>> {
    let seed = set("seed", SEED);
    Some(Ok(match world {
        "ideal" => Vec::new(),
        "noise" => vec![
            seed,
            set("sensing.q_noise_deg", 0.02),
            set("sensing.qdot_noise_radps", 0.05),
        ],
        "mismatch" => {
            let friction: Vec<f64> = c.damping.iter().map(|x| 0.1 * x).collect();
            vec![
                set("plant.mass_scale", 1.2),
                set("plant.viscous_nms", list(&friction)),
                set("plant.coulomb_nm", list(&friction)),
                set("plant.smoothing_speed_radps", SMOOTHING_RADPS),
            ]
        }
        "digital-250" => match c.digital {
            Some(g) => digital_overrides((g.k_npm, g.zeta0, g.zeta1)),
            None => {
                return Some(Err(format!(
                    "no halving of the gains k, zeta_0 and zeta_1 (up to {MAX_HALVINGS}) makes the {DIGITAL_RATE_HZ} Hz controller's loop stable"
                )));
            }
        },
        "reset" => vec![seed, set("trials.reset_error_deg", 0.2)],
        "saturation" => vec![set("plant.torque_limit_nm", list(&c.saturation_nm))],
        _ => return None,
    }))
}

/// Each joint's limit in the saturating world from the ideal first trial `rec` of `robot`: see
/// [`Calibration::saturation_nm`].
fn saturation_limits(robot: &taskilc::Robot, rec: &taskilc::TrialRecord) -> Vec<f64> {
    let n = robot.dof();
    let (mut peak, mut gravity) = (vec![0.0_f64; n], vec![0.0_f64; n]);
    let mut ws = taskilc::RobotData::new(robot);
    for (u, q) in rec.u.chunks_exact(n).zip(rec.q.chunks_exact(n)) {
        taskilc::kinematics::forward_kinematics(robot, &mut ws, q);
        let g = taskilc::dynamics::gravity_torques(robot, &mut ws);
        for i in 0..n {
            peak[i] = peak[i].max(u[i].abs());
            gravity[i] = gravity[i].max(g[i].abs());
        }
    }
    peak.iter()
        .zip(&gravity)
        .map(|(&p, &g)| (0.2 * g + 0.8 * p).max(g))
        .collect()
}

/// A law's overrides for the task of `exp` (the task with the world's controller, its
/// `control.*` overrides, applied: the digital world's gains and sampled limit set Φ; never
/// the true plant, which the law does not know).
pub fn law_overrides(law: &str, exp: &taskilc::Experiment) -> Result<Vec<Override>, InputError> {
    let k = exp.gains.k;
    let limit = exp.learning_limit().phi_max;
    let phi = 0.5 * exp.phi_bound().min(limit);
    let phi_p = 0.5 * k;
    let law_is = set("learning.law", format!("{law:?}"));
    Ok(match law {
        "D" => vec![law_is, set("learning.phi", phi)],
        "PI" => vec![
            law_is,
            set("learning.phi", phi),
            set("learning.psi", 0.5 * phi),
        ],
        "P" => vec![law_is, set("learning.phi_p", phi_p)],
        "PD" => vec![
            law_is,
            set("learning.phi", 0.5 * phi),
            set("learning.phi_p", 0.5 * phi_p),
        ],
        "norm-optimal" | "inverse" => vec![law_is],
        "gradient" => vec![law_is, set("learning.beta", "\"auto\"")],
        other => {
            return Err(InputError::new(
                "benchmark",
                "laws",
                other,
                format!(
                    "no such law (there are {})",
                    LAWS.map(|(n, _)| n).join(", ")
                ),
            ));
        }
    })
}
