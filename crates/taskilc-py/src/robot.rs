//! `taskilc.Robot`: the experiment's robot model, its kinematics and dynamics at a state given
//! as numpy arrays (radians), computed by the same code the simulator runs and `taskilc
//! inspect` prints.

use crate::errors;
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use std::sync::Arc;
use taskilc::experiment::StateReport;
use taskilc_experiment::schema::{
    FromFile, InertiaSpec, LimitsSpec, MjcfRobotSpec, RobotKind, RobotSpec, TaskCoordinate,
    UrdfRobotSpec,
};
use taskilc_experiment::{Files, Loaded};

/// The robot of an experiment, or of a robot file ([`Robot::from_mjcf`], [`Robot::from_urdf`]):
/// n joints, a task of m coordinates. Angles in radians, SI units; q and qdot are arrays (or
/// sequences) of n numbers.
#[pyclass(module = "taskilc", frozen)]
pub struct Robot {
    robot: taskilc::Robot,
    /// The experiment it belongs to (its q(0) and contact), if any.
    loaded: Option<Arc<Loaded>>,
    /// Where it came from, for messages: the experiment's source or the robot file.
    source: String,
    /// The joints' names in the file, base to tip; `q1`... for a robot given joint by joint.
    joint_names: Vec<String>,
    warnings: Vec<String>,
}

impl Robot {
    pub(crate) fn new(loaded: Arc<Loaded>) -> Self {
        Self {
            robot: loaded.experiment.robot.clone(),
            source: loaded.source.clone(),
            joint_names: loaded.joint_names.clone(),
            loaded: Some(loaded),
            warnings: Vec::new(),
        }
    }

    fn report(
        &self,
        py: Python<'_>,
        q: &Bound<'_, PyAny>,
        qdot: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<StateReport> {
        let (source, n) = (&self.source, self.robot.dof());
        let q = crate::arrays::vector(py, source, "q", q, n)?;
        let qdot = match qdot {
            Some(v) => crate::arrays::vector(py, source, "qdot", v, n)?,
            None => vec![0.0; q.len()],
        };
        let report = match &self.loaded {
            Some(l) => l.experiment.state_report(&q, &qdot),
            None => StateReport::of_robot(&self.robot, &q, &qdot),
        };
        report.map_err(|e| errors::argument(py, source, e))
    }

    /// A robot file's chain with the task `task` ("xy", "xyz", ...): what `[robot]` and `[task]`
    /// of an experiment file would make of it, refused as the command line refuses them.
    fn from_file(
        py: Python<'_>,
        path: &std::path::Path,
        spec: RobotSpec,
        task: &str,
        shown: &str,
    ) -> PyResult<Self> {
        let source = path.display().to_string();
        let dir = path
            .parent()
            .map_or_else(|| ".".into(), |p| p.to_path_buf());
        let files = Files::Dir(if dir.as_os_str().is_empty() {
            ".".into()
        } else {
            dir
        });
        let input = |e: taskilc_experiment::InputError| errors::input(py, &e);
        // the task as [task] coordinates, refused as the file's are
        let coordinates: Vec<TaskCoordinate> = task
            .chars()
            .map(|c| match c {
                'x' => Some(TaskCoordinate::X),
                'y' => Some(TaskCoordinate::Y),
                'z' => Some(TaskCoordinate::Z),
                _ => None,
            })
            .collect::<Option<_>>()
            .unwrap_or_default();
        let built =
            taskilc_experiment::build::robot(&spec, "robot", shown, &files).map_err(input)?;
        let robot = built.robot;
        let robot = taskilc_experiment::build::with_task(robot, &coordinates, shown, "task")
            .map_err(|mut e| {
                e.value = format!("{task:?}");
                input(e)
            })?;
        Ok(Self {
            robot,
            loaded: None,
            source,
            joint_names: built.joint_names,
            warnings: built.warnings,
        })
    }
}

/// The name of a file for `[robot] file`: the file's own name, found in its folder.
fn file_name(path: &std::path::Path) -> String {
    path.file_name().map_or_else(
        || path.display().to_string(),
        |n| n.to_string_lossy().into_owned(),
    )
}

/// A vector of three numbers (`tool_m`, `gravity_mps2`), refused as an experiment's field of
/// another length is.
fn vec3(
    py: Python<'_>,
    shown: &str,
    field: &str,
    v: Option<Vec<f64>>,
) -> PyResult<Option<[f64; 3]>> {
    match v {
        None => Ok(None),
        Some(v) => <[f64; 3]>::try_from(v.as_slice()).map(Some).map_err(|_| {
            errors::input(
                py,
                &taskilc_experiment::InputError::new(
                    shown,
                    field,
                    taskilc::error::list(&v),
                    format!("must have 3 entries, not {}", v.len()),
                ),
            )
        }),
    }
}

/// `"file"` or `"ignore"`, as `robot.armature` and `robot.damping` take them.
fn from_file_word(py: Python<'_>, shown: &str, field: &str, word: &str) -> PyResult<FromFile> {
    match word {
        "file" => Ok(FromFile::File),
        "ignore" => Ok(FromFile::Ignore),
        other => Err(errors::input(
            py,
            &taskilc_experiment::InputError::new(
                shown,
                field,
                format!("{other:?}"),
                "must be \"file\" or \"ignore\"",
            ),
        )),
    }
}

/// `"warn"` or `"strict"`, as `robot.inertia` takes them.
fn inertia_word(py: Python<'_>, shown: &str, word: &str) -> PyResult<InertiaSpec> {
    match word {
        "warn" => Ok(InertiaSpec::Warn),
        "strict" => Ok(InertiaSpec::Strict),
        other => Err(errors::input(
            py,
            &taskilc_experiment::InputError::new(
                shown,
                "inertia",
                format!("{other:?}"),
                "must be \"warn\" or \"strict\"",
            ),
        )),
    }
}

fn rows<'py>(py: Python<'py>, rows: &[Vec<f64>]) -> PyResult<Bound<'py, PyArray2<f64>>> {
    Ok(PyArray2::from_vec2(py, rows)?)
}

#[pymethods]
impl Robot {
    /// The robot's name.
    #[getter]
    fn name(&self) -> String {
        self.robot.name.clone()
    }

    /// The number of joints n.
    #[getter]
    fn dof(&self) -> usize {
        self.robot.dof()
    }

    /// The task's coordinate names (m of them), e.g. ["x", "y"].
    #[getter]
    fn task(&self) -> Vec<&'static str> {
        self.robot.task().names()
    }

    /// The total mass (kg).
    #[getter]
    fn total_mass(&self) -> f64 {
        self.robot.total_mass()
    }

    /// The experiment's initial posture q0 (rad), shape (n,); for a robot read from a file,
    /// zeros (the file's reference posture).
    #[getter]
    fn q0<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let q0 = match &self.loaded {
            Some(l) => l.experiment.q0.to_vec(),
            None => vec![0.0; self.robot.dof()],
        };
        PyArray1::from_vec(py, q0)
    }

    /// The joints' names, base to tip: its URDF or MJCF file's (an experiment's robot from a
    /// file, or `from_urdf` / `from_mjcf`); `q1`, `q2`, ... for a chain an experiment file
    /// gives joint by joint, as the trial CSVs name its columns.
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.joint_names.clone()
    }

    /// Each joint's armature (kg m², on the diagonal of H), shape (n,): zeros unless the robot
    /// file gives it.
    #[getter]
    fn armature<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.robot.armature())
    }

    /// Each joint's own viscous damping (N m s/rad; the plant's torque -d q-dot, besides the
    /// controller's C of eq. 21), shape (n,): zeros unless the robot file gives it.
    #[getter]
    fn joint_damping<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.robot.joint_damping())
    }

    /// What reading the robot file warned of (an inertia mended, a value ignored), one line
    /// each, for `from_urdf` / `from_mjcf`; an experiment's are among `Experiment.warnings`.
    #[getter]
    fn warnings(&self) -> Vec<String> {
        self.warnings.clone()
    }

    /// The chain of an MJCF (MuJoCo XML) file, as an experiment's `[robot] kind = "mjcf"`
    /// reads it: from `base_body` (default the world body) to `tip_body` or `tip_site`
    /// (default the only leaf body), the tool point `tool_m` in the tip's frame, gravity from
    /// the file unless given, the joints' armature and damping `"file"` or `"ignore"`; `task`
    /// names the task coordinates ("xyz" default). Refused as the command line refuses the
    /// same `[robot]` table (ExperimentError).
    #[staticmethod]
    #[pyo3(signature = (path, *, base_body = None, tip_body = None, tip_site = None, tool_m = None, gravity_mps2 = None, armature = "file", damping = "file", inertia = "warn", task = "xyz"))]
    #[allow(clippy::too_many_arguments)]
    fn from_mjcf(
        py: Python<'_>,
        path: std::path::PathBuf,
        base_body: Option<String>,
        tip_body: Option<String>,
        tip_site: Option<String>,
        tool_m: Option<Vec<f64>>,
        gravity_mps2: Option<Vec<f64>>,
        armature: &str,
        damping: &str,
        inertia: &str,
        task: &str,
    ) -> PyResult<Self> {
        let spec = MjcfRobotSpec {
            kind: RobotKind::Mjcf,
            file: file_name(&path),
            base_body,
            tip_body,
            tip_site,
            tool_m: vec3(py, "Robot.from_mjcf", "tool_m", tool_m)?.unwrap_or_default(),
            gravity_mps2: vec3(py, "Robot.from_mjcf", "gravity_mps2", gravity_mps2)?,
            limits: LimitsSpec::Report,
            inertia: inertia_word(py, "Robot.from_mjcf", inertia)?,
            armature: from_file_word(py, "Robot.from_mjcf", "armature", armature)?,
            damping: from_file_word(py, "Robot.from_mjcf", "damping", damping)?,
        };
        Self::from_file(py, &path, RobotSpec::Mjcf(spec), task, "Robot.from_mjcf")
    }

    /// The chain of a URDF file, as an experiment's `[robot] kind = "urdf"` reads it: from
    /// `base_link` (default the root link) to `tip_link` (default the only leaf link), the
    /// tool point `tool_m` in the tip link's frame, gravity in the base frame (default
    /// [0, 0, -9.81]), the joints' `<dynamics damping>` applied with `damping="file"`;
    /// `task` names the task coordinates ("xyz" default).
    #[staticmethod]
    #[pyo3(signature = (path, *, base_link = None, tip_link = None, tool_m = None, gravity_mps2 = None, damping = None, inertia = "warn", task = "xyz"))]
    #[allow(clippy::too_many_arguments)]
    fn from_urdf(
        py: Python<'_>,
        path: std::path::PathBuf,
        base_link: Option<String>,
        tip_link: Option<String>,
        tool_m: Option<Vec<f64>>,
        gravity_mps2: Option<Vec<f64>>,
        damping: Option<&str>,
        inertia: &str,
        task: &str,
    ) -> PyResult<Self> {
        let damping = match damping {
            Some(word) => Some(from_file_word(py, "Robot.from_urdf", "damping", word)?),
            None => None,
        };
        let spec = UrdfRobotSpec {
            kind: RobotKind::Urdf,
            file: file_name(&path),
            base_link,
            tip_link,
            tool_m: vec3(py, "Robot.from_urdf", "tool_m", tool_m)?.unwrap_or_default(),
            gravity_mps2: vec3(py, "Robot.from_urdf", "gravity_mps2", gravity_mps2)?
                .unwrap_or([0.0, 0.0, -9.81]),
            limits: LimitsSpec::Report,
            inertia: inertia_word(py, "Robot.from_urdf", inertia)?,
            damping,
        };
        Self::from_file(py, &path, RobotSpec::Urdf(spec), task, "Robot.from_urdf")
    }

    /// The inertia matrix H(q) (kg m²), shape (n, n).
    fn mass_matrix<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        rows(py, &self.report(py, q, None)?.mass_matrix)
    }

    /// The bias torques h(q, q-dot) of H q-ddot + h = u - D q-dot: Coriolis, centrifugal and
    /// gravity (N m), shape (n,); the robot's own joint damping D q-dot is not included (as
    /// MuJoCo's qfrc_bias leaves out its passive forces).
    fn bias_torque<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qdot: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        Ok(PyArray1::from_vec(
            py,
            self.report(py, q, Some(qdot))?.bias_torque,
        ))
    }

    /// The gravity torques g(q) = h(q, 0) (N m), shape (n,).
    fn gravity_torque<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        Ok(PyArray1::from_vec(
            py,
            self.report(py, q, None)?.bias_torque,
        ))
    }

    /// The task Jacobian J(q) = ∂x/∂q (m/rad), shape (m, n).
    fn jacobian<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        rows(py, &self.report(py, q, None)?.jacobian)
    }

    /// The tool's task coordinates x(q) (m), shape (m,).
    fn tool_position<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let m = self.robot.task().dim();
        let x = self.report(py, q, None)?.x;
        Ok(PyArray1::from_slice(py, &x.as_slice()[..m]))
    }

    /// The tool's task velocity J(q) q-dot (m/s), shape (m,).
    fn tool_velocity<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qdot: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let m = self.robot.task().dim();
        let v = self.report(py, q, Some(qdot))?.xdot;
        Ok(PyArray1::from_slice(py, &v.as_slice()[..m]))
    }

    /// With contact: the constraint φ(q), the pen's height above the paper (m), and its
    /// gradient ∂φ/∂q (m/rad, shape (n,)); None without contact.
    fn constraint<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Option<(f64, Bound<'py, PyArray1<f64>>)>> {
        let report = self.report(py, q, None)?;
        Ok(report
            .contact
            .map(|(phi, grad)| (phi, PyArray1::from_vec(py, grad))))
    }

    /// The chain, base to tip, as a dict: per joint its name, origin in the parent's frame
    /// (m), axis, link mass (kg), centre of mass (m) and inertia tensor about it (kg m², rows), all in the link's frame,
    /// armature and damping; the tool point (m) and gravity (m/s²). What the notebook display
    /// tabulates.
    fn chain<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let r = &self.robot;
        let v3 = |v: &nalgebra::Vector3<f64>| vec![v.x, v.y, v.z];
        let joints = PyList::empty(py);
        for (i, (j, l)) in r.joints().iter().zip(r.links()).enumerate() {
            let d = PyDict::new(py);
            let name = (self.joint_names.get(i).cloned()).unwrap_or_else(|| format!("q{}", i + 1));
            d.set_item("name", name)?;
            d.set_item("origin_m", v3(&j.origin))?;
            d.set_item("axis", v3(&j.axis))?;
            d.set_item("mass_kg", l.mass)?;
            d.set_item("com_m", v3(&l.com))?;
            let rows: Vec<Vec<f64>> = (0..3)
                .map(|a| (0..3).map(|b| l.inertia[(a, b)]).collect())
                .collect();
            d.set_item("inertia_kgm2", rows)?;
            d.set_item("armature_kgm2", r.armature()[i])?;
            d.set_item("damping_nms", r.joint_damping()[i])?;
            joints.append(d)?;
        }
        let out = PyDict::new(py);
        out.set_item("joints", joints)?;
        out.set_item("tool_m", v3(r.tool()))?;
        out.set_item("gravity_mps2", v3(r.gravity()))?;
        Ok(out)
    }

    /// The notebook's display: the chain and its dynamics at q(0).
    fn _repr_html_(slf: &Bound<'_, Self>) -> PyResult<String> {
        crate::display::html(slf.py(), "robot_html", slf.as_any())
    }

    fn __repr__(&self) -> String {
        let r = &self.robot;
        format!(
            "<taskilc.Robot {:?}: {} joints, task {}>",
            r.name,
            r.dof(),
            r.task().names().join(", ")
        )
    }
}
