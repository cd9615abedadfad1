//! The experiment file's schema: one type per TOML table, SI units, angles in degrees where a
//! person types them. [`ExperimentSpec`] is the typed content of a file, with the robot kind, the
//! path, the timing law and the learning law as enums; the file's own shape (a `kind` field, a
//! `[motion.<path>]` sub-table) is read into it by [`crate::parse`].

use serde::Deserialize;

/// The typed content of an experiment file.
#[derive(Clone, Debug, PartialEq)]
pub struct ExperimentSpec {
    /// Names the output folder: letters, digits, '-' and '_'.
    pub name: String,
    /// One line for reports.
    pub description: String,
    /// `[robot]`.
    pub robot: RobotSpec,
    /// `[initial]`.
    pub initial: InitialSpec,
    /// `[motion]` with its path table.
    pub motion: MotionSpec,
    /// `[control]`.
    pub control: ControlSpec,
    /// `[learning]`.
    pub learning: LearningSpec,
    /// `[simulation]`.
    pub simulation: SimulationSpec,
    /// `[contact]`: the pen held on the paper (Section IV).
    pub contact: Option<ContactSpec>,
    /// `[task]`: which world components of the tool point are the task coordinates.
    pub task: TaskSpec,
    /// `[provenance]`.
    pub provenance: ProvenanceSpec,
    /// `[plant]`: how the simulated robot differs from the model the controller uses.
    pub plant: Option<PlantSpec>,
    /// `[sensing]`: what the digital controller measures.
    pub sensing: Option<SensingSpec>,
    /// `[trials]`: what changes from trial to trial.
    pub trials: Option<TrialsSpec>,
    /// `seed`: of every random stream (noise, reset errors, disturbances).
    pub seed: u64,
}

/// A value per joint: one number for every joint, or a list with one entry per joint.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(untagged, expecting = "a number, or a list with one number per joint")]
pub enum PerJoint {
    /// The same value at every joint.
    All(f64),
    /// One value per joint.
    Each(Vec<f64>),
}

impl PerJoint {
    /// The values for `n` joints (a list is kept as it is, for the length check to name).
    pub fn values(&self, n: usize) -> Vec<f64> {
        match self {
            Self::All(v) => vec![*v; n],
            Self::Each(v) => v.clone(),
        }
    }
}

/// `[plant]`: the true robot (mismatch, payload), its friction and its torque saturation.
#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlantSpec {
    /// Every link's mass and inertia multiplied by this.
    pub mass_scale: Option<f64>,
    /// Per link, mass and inertia multiplied.
    pub link_mass_scale: Option<Vec<f64>>,
    /// Per link, the inertia about the centre of mass multiplied.
    pub link_inertia_scale: Option<Vec<f64>>,
    /// Per link, the geometry scaled (next joint, centre of mass; inertia by the square).
    pub link_length_scale: Option<Vec<f64>>,
    /// A point mass at the tool (kg).
    pub payload_kg: Option<f64>,
    /// Viscous friction b (N m s/rad).
    pub viscous_nms: Option<PerJoint>,
    /// Coulomb friction F_c (N m).
    pub coulomb_nm: Option<PerJoint>,
    /// Stribeck excess F_s at rest (N m).
    pub stribeck_nm: Option<PerJoint>,
    /// Stribeck speed v_s (rad/s).
    pub stribeck_speed_radps: Option<f64>,
    /// Regularising speed ε of the Coulomb friction's smooth sign (rad/s).
    pub smoothing_speed_radps: Option<f64>,
    /// Actuator saturation: |u_i| at most this (N m).
    pub torque_limit_nm: Option<PerJoint>,
}

/// `sensing.velocity`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum VelocitySpec {
    /// The true speed plus noise.
    #[default]
    Exact,
    /// Finite differences of the angle readings.
    Difference,
}

/// `[sensing]`.
#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SensingSpec {
    /// Angle noise, standard deviation (deg).
    #[serde(default)]
    pub q_noise_deg: f64,
    /// Speed noise, standard deviation (rad/s), for `velocity = "exact"`.
    #[serde(default)]
    pub qdot_noise_radps: f64,
    /// Encoder counts per revolution (quantisation).
    pub encoder_counts_per_rev: Option<u64>,
    /// `"exact"` or `"difference"`.
    #[serde(default)]
    pub velocity: VelocitySpec,
    /// First-order low-pass of the differenced velocity (Hz).
    pub velocity_cutoff_hz: Option<f64>,
    /// Controller samples between a reading and its use.
    #[serde(default)]
    pub delay_samples: usize,
}

/// `[trials]`.
#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrialsSpec {
    /// Standard deviation of each joint's start angle error at each reset (deg).
    #[serde(default)]
    pub reset_error_deg: f64,
    /// Disturbance torque repeated in every trial, standard deviation (N m).
    pub repeating_torque_nm: Option<PerJoint>,
    /// Disturbance torque new in every trial, standard deviation (N m).
    pub random_torque_nm: Option<PerJoint>,
    /// Bandwidth of both disturbances (Hz).
    pub disturbance_bandwidth_hz: Option<f64>,
}

/// `[learning.q_filter]`.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct QFilterSpec {
    /// Butterworth order of one pass.
    pub order: usize,
    /// -3 dB frequency of the zero-phase (forward-backward) filter (Hz).
    pub cutoff_hz: f64,
}

/// `learning.learn_until`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize)]
pub enum LearnUntilSpec {
    /// Up to the end of the motion T.
    #[serde(rename = "T", alias = "t")]
    Motion,
    /// The whole trial.
    #[default]
    #[serde(rename = "end")]
    End,
}

/// `[robot]`, by its `kind`.
#[derive(Clone, Debug, PartialEq)]
pub enum RobotSpec {
    /// `kind = "planar"`.
    Planar(PlanarRobotSpec),
    /// `kind = "serial"`.
    Serial(SerialRobotSpec),
    /// `kind = "urdf"`.
    Urdf(UrdfRobotSpec),
}

/// The values `robot.kind` may take.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum RobotKind {
    /// A planar chain in the horizontal plane, joints about the vertical.
    Planar,
    /// A serial chain of revolute joints, joint by joint.
    Serial,
    /// A chain of a URDF file.
    Urdf,
}

/// A chain of a URDF file, from `base_link` (whose frame is the world) to `tip_link`
/// (`taskilc_urdf` says how the file becomes a robot).
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct UrdfRobotSpec {
    /// `"urdf"`.
    pub kind: RobotKind,
    /// The URDF file, relative to the experiment file (absolute accepted).
    pub file: String,
    /// The chain's base link; default the file's root link.
    pub base_link: Option<String>,
    /// The chain's tip link; default the file's only leaf link.
    pub tip_link: Option<String>,
    /// The tool point in the tip link's frame (m); default its origin.
    #[serde(default)]
    pub tool_m: [f64; 3],
    /// Gravity in the base link's frame (m/s²); default [0, 0, -9.81].
    #[serde(default = "standard_gravity")]
    pub gravity_mps2: [f64; 3],
    /// What the file's joint limits do: `"report"` (default), `"enforce"`, `"ignore"`.
    #[serde(default)]
    pub limits: LimitsSpec,
}

/// `robot.limits`: what the joint limits of a URDF file do.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum LimitsSpec {
    /// Each trial is checked against the position and effort limits, and what it broke is
    /// reported (when, which joint, by how much); the simulation is not changed.
    #[default]
    Report,
    /// As `report`, and the actuators saturate: the applied torque is clamped at each joint's
    /// effort limit.
    Enforce,
    /// The limits are not read.
    Ignore,
}

fn standard_gravity() -> [f64; 3] {
    [0.0, 0.0, -9.81]
}

/// A planar chain in the x-y plane: joints about z, link i along its own x axis.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlanarRobotSpec {
    /// `"planar"`.
    pub kind: RobotKind,
    /// Link lengths l_i (m).
    pub lengths_m: Vec<f64>,
    /// Joint i to the centre of mass of link i, along the link (m).
    pub com_m: Vec<f64>,
    /// Link masses (kg).
    pub masses_kg: Vec<f64>,
    /// Moments of inertia about the centre of mass, axis normal to the plane (kg m²).
    pub inertias_kgm2: Vec<f64>,
}

/// A serial chain of revolute joints in space.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SerialRobotSpec {
    /// `"serial"`.
    pub kind: RobotKind,
    /// Gravity in the world frame (m/s²).
    pub gravity_mps2: [f64; 3],
    /// Tool point in the last link's frame (m).
    pub tool_m: [f64; 3],
    /// `[[robot.joints]]`, base to tip.
    pub joints: Vec<JointSpec>,
}

/// One `[[robot.joints]]` entry: the joint and the link it moves.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JointSpec {
    /// Joint position in the parent link's frame (m).
    pub origin_m: [f64; 3],
    /// Fixed rotation from the parent frame to the joint frame at q = 0, roll-pitch-yaw (deg).
    pub rotation_rpy_deg: Option<[f64; 3]>,
    /// Rotation axis in the joint frame (any length but zero).
    pub axis: [f64; 3],
    /// Link mass (kg).
    pub mass_kg: f64,
    /// Centre of mass in the link frame (m).
    pub com_m: [f64; 3],
    /// Inertia about the centre of mass, link frame: [Ixx, Iyy, Izz, Ixy, Ixz, Iyz] (kg m²).
    pub inertia_kgm2: [f64; 6],
}

/// `[task]`: the task coordinates, world components of the tool point in `base`'s frame.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TaskSpec {
    /// 2 or 3 of "x", "y", "z", in the order of the task vector; default ["x", "y"].
    #[serde(default = "default_coordinates")]
    pub coordinates: Vec<TaskCoordinate>,
}

impl Default for TaskSpec {
    fn default() -> Self {
        TaskSpec {
            coordinates: default_coordinates(),
        }
    }
}

fn default_coordinates() -> Vec<TaskCoordinate> {
    vec![TaskCoordinate::X, TaskCoordinate::Y]
}

/// One task coordinate: a world component of the tool point.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum TaskCoordinate {
    /// World x.
    X,
    /// World y.
    Y,
    /// World z.
    Z,
}

/// `[initial]`: the start posture of every trial, at rest.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InitialSpec {
    /// Relative joint angles (deg); with `solve`, the guess. Omitted: solved from
    /// [`DEFAULT_GUESS_DEG`] at every joint.
    pub q0_deg: Option<Vec<f64>>,
    /// With contact: move q(0) onto the constraint first.
    #[serde(default)]
    pub project_q0: bool,
    /// `"nearest"`: start from the posture nearest `q0_deg` that puts the tool on x_d(0) (and
    /// the pen on the paper).
    pub solve: Option<SolveSpec>,
}

/// The guess at every joint when `initial.q0_deg` is omitted (deg): a bent arm, away from the
/// stretched singular posture.
pub const DEFAULT_GUESS_DEG: f64 = 30.0;

/// `initial.solve`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SolveSpec {
    /// The posture nearest the guess on the path's start.
    Nearest,
}

/// `[motion]`: the path, its timing and the hold after it.
#[derive(Clone, Debug, PartialEq)]
pub struct MotionSpec {
    /// Hold of the end point after the motion (s).
    pub hold_s: f64,
    /// Timing law of the path parameter.
    pub timing: TimingSpec,
    /// The path, by its table.
    pub path: PathSpec,
}

/// `motion.timing`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum TimingSpec {
    /// Minimum jerk (eq. 20).
    MinJerk,
    /// Cubic (eq. 29).
    Cubic,
}

/// The path table under `[motion]`.
#[derive(Clone, Debug, PartialEq)]
pub enum PathSpec {
    /// `[motion.lissajous]` (eq. 19) traversed in `duration_s`.
    Lissajous {
        /// `motion.duration_s`: the time T of the figure (s).
        duration_s: f64,
        /// The figure.
        figure: LissajousSpec,
    },
    /// `[motion.polyline]` (eq. 22), whose duration follows from its edges.
    Polyline(PolylineSpec),
    /// `[motion.circle]` (eq. 28) traversed in `duration_s`.
    Circle {
        /// `motion.duration_s`: the time T of the circle (s).
        duration_s: f64,
        /// The circle.
        circle: CircleSpec,
    },
    /// `[motion.waypoints]`: through points, smoothly or stopping at each.
    Waypoints(WaypointsSpec),
    /// `[motion.csv]`: a sampled path from a file.
    Csv(CsvPathSpec),
    /// `[motion.text]`: written text.
    Text(TextSpec),
    /// `[motion.svg]`: a drawing.
    Svg(SvgSpec),
}

/// `[motion.svg]`: the paths of an SVG file, scaled into a box of the task plane.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SvgSpec {
    /// The file, relative to the experiment file.
    pub file: String,
    /// Draw only this element (and what it holds); default the whole drawing.
    pub element_id: Option<String>,
    /// The box `[x0, y0, x1, y1]` in the first two task coordinates (m); the drawing keeps its
    /// aspect ratio, centred.
    pub box_m: [f64; 4],
    /// With a third task coordinate, where the drawing lies along it (m).
    #[serde(default)]
    pub third_m: f64,
    /// The average speed along each piece (m/s).
    pub speed_mps: f64,
}

/// `[motion.text]`: text written in a single-stroke Hershey font, strokes joined by travel moves.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TextSpec {
    /// What to write (printable ASCII and spaces).
    pub text: String,
    /// The height of a capital letter (m).
    pub height_m: f64,
    /// Where the first letter's baseline starts, one entry per task coordinate (m).
    pub origin_m: Vec<f64>,
    /// The average speed along each stroke and travel move (m/s).
    pub speed_mps: f64,
    /// Slant to the right (deg), default 0.
    #[serde(default)]
    pub slant_deg: f64,
    /// `"sans"` (default) or `"script"`.
    #[serde(default = "sans")]
    pub font: crate::text::Font,
}

fn sans() -> crate::text::Font {
    crate::text::Font::Sans
}

/// `[motion.waypoints]`: points passed smoothly (a C² path, at rest only at both ends) or
/// stopped at one by one (eq. 22), at given times or at a speed.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WaypointsSpec {
    /// The points, one entry per task coordinate each (m).
    pub points_m: Vec<Vec<f64>>,
    /// When each point is reached (s), from 0; or give `speed_mps`.
    pub times_s: Option<Vec<f64>>,
    /// The average speed along the path (m/s); or give `times_s`.
    pub speed_mps: Option<f64>,
    /// Pass through the points without stopping (default), or stop at each.
    #[serde(default = "yes")]
    pub smooth: bool,
}

fn yes() -> bool {
    true
}

/// `[motion.csv]`: a path sampled in time, read from a CSV file with a header, resampled by a C²
/// spline (zero velocity at both ends).
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CsvPathSpec {
    /// The file, relative to the experiment file.
    pub file: String,
    /// The columns of time and of each task coordinate; default `t` and the coordinates' names
    /// (`["t", "x", "y"]`). A run's own CSV read back: `["t", "x_d", "y_d"]`.
    pub columns: Option<Vec<String>>,
}

impl PathSpec {
    /// The table's name under `[motion]`: `lissajous`, `polyline` or `circle`.
    pub fn table(&self) -> &'static str {
        match self {
            Self::Lissajous { .. } => "lissajous",
            Self::Polyline(_) => "polyline",
            Self::Circle { .. } => "circle",
            Self::Waypoints(_) => "waypoints",
            Self::Csv(_) => "csv",
            Self::Text(_) => "text",
            Self::Svg(_) => "svg",
        }
    }
}

/// `[motion.lissajous]`: x = c_x + a_x cos(n_x w), y = c_y + a_y sin(n_y w).
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LissajousSpec {
    /// Centre (m): one entry per task coordinate; the figure lies in the plane of the first
    /// two.
    pub center_m: Vec<f64>,
    /// Amplitudes (m).
    pub amplitude_m: [f64; 2],
    /// Harmonic numbers n_x, n_y.
    pub harmonics: [f64; 2],
}

/// `[motion.polyline]`: straight edges with the timing law, a dwell at each vertex reached.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PolylineSpec {
    /// Vertices, in order (m), one entry per task coordinate each.
    pub vertices_m: Vec<Vec<f64>>,
    /// Time per edge T (s).
    pub edge_time_s: f64,
    /// Rest at each vertex reached (s).
    pub dwell_s: f64,
}

/// `[motion.circle]`: x = c_x + r sin w, y = c_y - r cos w.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CircleSpec {
    /// Centre (m): one entry per task coordinate; the circle lies in the plane of the first two.
    pub center_m: Vec<f64>,
    /// Radius (m).
    pub radius_m: f64,
}

/// `[control]`: the gains of eq. 2.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControlSpec {
    /// Task stiffness k (N/m).
    pub k_npm: f64,
    /// ζ_0 of eq. 21.
    pub zeta0: f64,
    /// ζ_1 of eq. 2.
    pub zeta1: f64,
    /// Joint damping c_i given instead of eq. 21 (N m s).
    pub damping_nms: Option<Vec<f64>>,
    /// Add g(q) to the torques (eq. 26).
    #[serde(default)]
    pub gravity_compensation: bool,
    /// A digital controller's rate (Hz).
    pub rate_hz: Option<f64>,
}

/// `learning.law`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
pub enum LawSpec {
    /// D-type, eq. 3.
    #[serde(rename = "D", alias = "d")]
    D,
    /// PI-type, eq. 23.
    #[serde(rename = "PI", alias = "pi")]
    Pi,
}

/// `[learning]`.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LearningSpec {
    /// The learning law.
    pub law: LawSpec,
    /// Φ (N s/m).
    pub phi: f64,
    /// Ψ (N/m), PI-type only.
    pub psi: Option<f64>,
    /// Number of trials.
    pub trials: usize,
    /// The zero-phase Q-filter applied to the learned signals.
    pub q_filter: Option<QFilterSpec>,
    /// Forgetting factor γ: v_n = (1 - γ) v_{n-1} - Φ Δẋ_{n-1}.
    #[serde(default)]
    pub forgetting: f64,
    /// `"T"` or `"end"` (the default).
    #[serde(default)]
    pub learn_until: LearnUntilSpec,
}

/// `[simulation]`.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SimulationSpec {
    /// RK4 step (s); must divide the horizon into whole steps.
    pub dt_s: f64,
    /// Runaway limit on any joint speed (rad/s).
    pub max_joint_speed_radps: f64,
    /// RK4 steps per sample: `"auto"` (the default) or a count.
    #[serde(default)]
    pub substeps: SubstepsSpec,
}

/// `simulation.substeps`: `"auto"` or a number.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize)]
#[serde(untagged, expecting = "\"auto\" or a whole number of substeps")]
pub enum SubstepsSpec {
    /// `"auto"`.
    #[default]
    #[serde(skip_deserializing)]
    Default,
    /// `"auto"`, written.
    Auto(AutoWord),
    /// A count.
    Count(usize),
}

/// The word `"auto"`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum AutoWord {
    /// `"auto"`.
    Auto,
}

/// `[contact]`: the pen held on the plane z = `plane_height_m` (eq. 25).
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ContactSpec {
    /// Height of the paper (m).
    pub plane_height_m: f64,
    /// Desired pressing force λ_d (N).
    pub lambda_d_n: f64,
    /// Λ of eq. 27.
    pub force_gain: f64,
    /// Baumgarte natural frequency (rad/s).
    pub stabilization_omega_radps: f64,
    /// Baumgarte damping ratio.
    pub stabilization_zeta: f64,
    /// Project q, q-dot onto the constraint after every step.
    #[serde(default)]
    pub project: bool,
    /// The pen's lift between strokes (m): the contact becomes unilateral, the pen flies on
    /// travel moves; absent: the pen stays on the paper.
    #[serde(default)]
    pub lift_m: Option<f64>,
}

/// `[provenance]`: parameter paths whose values were derived or reconstructed.
#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ProvenanceSpec {
    /// Values that follow from the paper's own numbers.
    #[serde(default)]
    pub derived: Vec<String>,
    /// Values lost from the paper and recovered.
    #[serde(default)]
    pub reconstructed: Vec<String>,
}

/// The file's shape, generic in the robot and motion tables so that serde itself refuses a
/// field the chosen kind does not use, with its line.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct FileShape<R, M> {
    pub name: String,
    #[serde(default)]
    pub description: String,
    pub robot: R,
    pub initial: InitialSpec,
    pub motion: M,
    pub control: ControlSpec,
    pub learning: LearningSpec,
    pub simulation: SimulationSpec,
    pub contact: Option<ContactSpec>,
    #[serde(default)]
    pub task: TaskSpec,
    #[serde(default)]
    pub provenance: ProvenanceSpec,
    pub plant: Option<PlantSpec>,
    pub sensing: Option<SensingSpec>,
    pub trials: Option<TrialsSpec>,
    #[serde(default)]
    pub seed: u64,
}

/// `[motion]` with `[motion.lissajous]`.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct LissajousMotion {
    duration_s: f64,
    hold_s: f64,
    timing: TimingSpec,
    lissajous: LissajousSpec,
}

/// `[motion]` with `[motion.polyline]` (no `duration_s`: it follows from the edges).
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct PolylineMotion {
    hold_s: f64,
    timing: TimingSpec,
    polyline: PolylineSpec,
}

/// `[motion]` with `[motion.waypoints]` (its own timing: no `duration_s`, no `timing`).
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct WaypointsMotion {
    hold_s: f64,
    waypoints: WaypointsSpec,
}

/// `[motion]` with `[motion.csv]` (the file's times: no `duration_s`, no `timing`).
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct CsvMotion {
    hold_s: f64,
    csv: CsvPathSpec,
}

/// `[motion]` with `[motion.text]`.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct TextMotion {
    hold_s: f64,
    text: TextSpec,
}

/// `[motion]` with `[motion.svg]`.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct SvgMotion {
    hold_s: f64,
    svg: SvgSpec,
}

impl From<SvgMotion> for MotionSpec {
    fn from(m: SvgMotion) -> Self {
        Self {
            hold_s: m.hold_s,
            timing: TimingSpec::MinJerk,
            path: PathSpec::Svg(m.svg),
        }
    }
}

impl From<TextMotion> for MotionSpec {
    fn from(m: TextMotion) -> Self {
        Self {
            hold_s: m.hold_s,
            timing: TimingSpec::MinJerk,
            path: PathSpec::Text(m.text),
        }
    }
}

impl From<WaypointsMotion> for MotionSpec {
    fn from(m: WaypointsMotion) -> Self {
        Self {
            hold_s: m.hold_s,
            timing: TimingSpec::MinJerk,
            path: PathSpec::Waypoints(m.waypoints),
        }
    }
}

impl From<CsvMotion> for MotionSpec {
    fn from(m: CsvMotion) -> Self {
        Self {
            hold_s: m.hold_s,
            timing: TimingSpec::MinJerk,
            path: PathSpec::Csv(m.csv),
        }
    }
}

/// `[motion]` with `[motion.circle]`.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct CircleMotion {
    duration_s: f64,
    hold_s: f64,
    timing: TimingSpec,
    circle: CircleSpec,
}

impl From<LissajousMotion> for MotionSpec {
    fn from(m: LissajousMotion) -> Self {
        Self {
            hold_s: m.hold_s,
            timing: m.timing,
            path: PathSpec::Lissajous {
                duration_s: m.duration_s,
                figure: m.lissajous,
            },
        }
    }
}

impl From<PolylineMotion> for MotionSpec {
    fn from(m: PolylineMotion) -> Self {
        Self {
            hold_s: m.hold_s,
            timing: m.timing,
            path: PathSpec::Polyline(m.polyline),
        }
    }
}

impl From<CircleMotion> for MotionSpec {
    fn from(m: CircleMotion) -> Self {
        Self {
            hold_s: m.hold_s,
            timing: m.timing,
            path: PathSpec::Circle {
                duration_s: m.duration_s,
                circle: m.circle,
            },
        }
    }
}

impl From<PlanarRobotSpec> for RobotSpec {
    fn from(r: PlanarRobotSpec) -> Self {
        Self::Planar(r)
    }
}

impl From<SerialRobotSpec> for RobotSpec {
    fn from(r: SerialRobotSpec) -> Self {
        Self::Serial(r)
    }
}

impl From<UrdfRobotSpec> for RobotSpec {
    fn from(r: UrdfRobotSpec) -> Self {
        Self::Urdf(r)
    }
}

impl<R: Into<RobotSpec>, M: Into<MotionSpec>> From<FileShape<R, M>> for ExperimentSpec {
    fn from(f: FileShape<R, M>) -> Self {
        Self {
            name: f.name,
            description: f.description,
            robot: f.robot.into(),
            initial: f.initial,
            motion: f.motion.into(),
            control: f.control,
            learning: f.learning,
            simulation: f.simulation,
            contact: f.contact,
            task: f.task,
            provenance: f.provenance,
            plant: f.plant,
            sensing: f.sensing,
            trials: f.trials,
            seed: f.seed,
        }
    }
}
