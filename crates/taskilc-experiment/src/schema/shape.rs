//! The file's own shape (a `kind` field, a `[motion.<path>]` sub-table), read by serde and
//! turned into an [`ExperimentSpec`](crate::schema::ExperimentSpec).

use crate::schema::*;
use serde::Deserialize;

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

impl From<MjcfRobotSpec> for RobotSpec {
    fn from(r: MjcfRobotSpec) -> Self {
        Self::Mjcf(r)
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
