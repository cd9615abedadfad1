//! The kernel tests' cases: random robots of every shape and size, their contact, a simulator
//! on a kernel, whole trials, and the agreement of a kernel with the modular path.

use nalgebra::{Matrix3, Rotation3, Unit, Vector3};
use std::sync::Arc;
use taskilc::dynamics::constraint::{PointOnPlane, Stabilization};
use taskilc::learning::ForceLearning;
use taskilc::sim::Contact;
use taskilc::{
    Circle, DType, FeedbackLaw, Joint, JointVector, Kernel, KernelChoice, KernelError, LearningLaw,
    Link, Robot, RobotData, Simulator, SimulatorSetup, TaskGains, TimedPath, Timing, TrialRecord,
    kinematics,
};

/// A tiny deterministic generator (xorshift) so that the random robots are reproducible.
pub struct Rng(pub u64);
impl Rng {
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        lo + (hi - lo) * ((self.0 >> 11) as f64 / (1u64 << 53) as f64)
    }
    pub fn vector(&mut self, lo: f64, hi: f64) -> Vector3<f64> {
        Vector3::new(
            self.uniform(lo, hi),
            self.uniform(lo, hi),
            self.uniform(lo, hi),
        )
    }
    pub fn sign(&mut self) -> f64 {
        if self.uniform(0.0, 1.0) < 0.5 {
            -1.0
        } else {
            1.0
        }
    }
    pub fn unit(&mut self) -> Unit<Vector3<f64>> {
        Unit::new_normalize(self.vector(-1.0, 1.0) + Vector3::new(1e-3, 0.0, 0.0))
    }
    pub fn rotation(&mut self) -> Matrix3<f64> {
        Rotation3::from_scaled_axis(self.vector(-2.0, 2.0)).into_inner()
    }
    /// A full inertia tensor of a body of mass m and size ~ l: a box of random sides, turned.
    pub fn inertia(&mut self, m: f64, l: f64) -> Matrix3<f64> {
        let r = self.rotation();
        let d = self.diagonal_inertia(m, l);
        let i = r * d * r.transpose();
        (i + i.transpose()) * 0.5
    }
    /// A diagonal inertia tensor with distinct positive moments: a solid box of random half
    /// sides (a, b, c) ~ l / 2, I = m/3 (b² + c², a² + c², a² + b²), so a real body's.
    pub fn diagonal_inertia(&mut self, m: f64, l: f64) -> Matrix3<f64> {
        let h = self.vector(0.15, 0.55) * l;
        let (a, b, c) = (h.x * h.x, h.y * h.y, h.z * h.z);
        Matrix3::from_diagonal(&(Vector3::new(b + c, a + c, a + b) * (m / 3.0)))
    }
}

/// One simulated experiment: the robot, where it starts, the pen on a plane or not.
pub struct Case {
    pub name: String,
    pub robot: Robot,
    pub q0: JointVector,
    pub contact: Option<Contact>,
    pub gravity_compensation: bool,
}

pub const DT: f64 = 1e-3;
/// 0.3 s: 300 RK4 steps per trial.
pub const SAMPLES: usize = 301;
pub const TRIALS: usize = 2;
pub const LAMBDA_D: f64 = 0.5;

pub fn tool_at(robot: &Robot, q: &[f64]) -> Vector3<f64> {
    let mut ws = RobotData::new(robot);
    kinematics::forward_kinematics(robot, &mut ws, q);
    ws.tool
}

/// The pen held on the plane of normal `normal` through the tool at q0 (so q0 is on it).
pub fn contact_through_tool(robot: &Robot, q0: &[f64], normal: Vector3<f64>) -> Contact {
    let normal = normal.normalize();
    let constraint = if normal == Vector3::z() {
        PointOnPlane::horizontal(tool_at(robot, q0).z)
    } else {
        PointOnPlane {
            normal,
            offset: normal.dot(&tool_at(robot, q0)),
        }
    };
    Contact {
        constraint,
        stabilization: Stabilization::default(),
        lambda_d: LAMBDA_D,
        project: false,
    }
}

/// The simulator of a case with the kernel `choice`: a small circle from the tool's start point,
/// minimum-jerk in 0.3 s, the task PD of eq. 2.
pub fn simulator(case: &Case, choice: KernelChoice) -> Result<Simulator, KernelError> {
    let robot = &case.robot;
    let x0 = robot.task().select(&tool_at(robot, &case.q0));
    let radius = 0.02 * robot.reach().min(1.0);
    let motion = Arc::new(TimedPath {
        path: Circle {
            center: x0 + Vector3::new(0.0, radius, 0.0),
            radius,
        },
        timing: Timing::MinJerk,
        duration: (SAMPLES - 1) as f64 * DT,
    });
    let law = FeedbackLaw {
        gains: TaskGains {
            k: 20.0,
            zeta0: 0.0,
            zeta1: 1.0,
        },
        // light uniform damping: eq. 21 makes the light distal joints of long random chains
        // too stiff for a 1 ms RK4 step
        damping: JointVector::from_slice(&vec![0.01; robot.dof()]),
        gravity_compensation: case.gravity_compensation,
    };
    Simulator::new(SimulatorSetup {
        contact: case.contact,
        max_joint_speed: 1e3,
        ..SimulatorSetup::new(robot.clone(), law, motion, case.q0, (DT, SAMPLES))
    })
    .unwrap()
    .with_kernel(choice)
}

/// Runs `TRIALS` trials with D-type learning (eq. 3) and, with contact, force learning (eq. 27).
pub fn trials(sim: &mut Simulator) -> Vec<TrialRecord> {
    let learning = DType { phi: 2.0 };
    let force = ForceLearning {
        lambda_d: LAMBDA_D,
        gain: 0.5,
    };
    let mut v = vec![Vector3::zeros(); SAMPLES];
    let mut sigma = vec![0.0; SAMPLES];
    (1..=TRIALS)
        .map(|trial| {
            let mut rec = TrialRecord::new(SAMPLES, sim.robot().dof());
            sim.run_trial(trial, &v, &sigma, &mut rec)
                .unwrap_or_else(|e| panic!("{}: {e}", sim.kernel()));
            learning.update(&mut v, &rec.dx, &rec.dx_dot);
            if sim.contact().is_some() {
                force.update(&mut sigma, &rec.lambda);
            }
            rec
        })
        .collect()
}

/// Largest difference between two signals relative to the larger one's largest magnitude.
pub fn relative(a: impl IntoIterator<Item = f64>, b: impl IntoIterator<Item = f64>) -> f64 {
    let (mut diff, mut scale) = (0.0_f64, 1e-300_f64);
    for (x, y) in a.into_iter().zip(b) {
        assert!(x.is_finite() && y.is_finite());
        diff = diff.max((x - y).abs());
        scale = scale.max(x.abs()).max(y.abs());
    }
    diff / scale
}

/// Runs `case` with the kernel `choice`, which must resolve to `expect`, and with the modular
/// kernel, and checks that the trials agree: q, q-dot, u, x, and with contact λ and φ.
pub fn agrees_with_modular(case: &Case, choice: KernelChoice, expect: Kernel) -> f64 {
    let mut fused = simulator(case, choice).unwrap();
    assert_eq!(fused.kernel(), expect, "{}: {choice:?}", case.name);
    let mut modular = simulator(case, KernelChoice::Modular).unwrap();
    let n = case.robot.dof();
    assert_eq!(modular.kernel(), Kernel::Modular { joints: n });
    let (a, b) = (trials(&mut fused), trials(&mut modular));
    let mut worst = 0.0_f64;
    for (ra, rb) in a.iter().zip(&b) {
        let xs = |r: &TrialRecord| r.x.iter().flat_map(|x| [x.x, x.y, x.z]).collect::<Vec<_>>();
        let mut diffs = vec![
            ("q", relative(ra.q.clone(), rb.q.clone())),
            ("q-dot", relative(ra.qdot.clone(), rb.qdot.clone())),
            ("u", relative(ra.u.clone(), rb.u.clone())),
            ("x", relative(xs(ra), xs(rb))),
        ];
        if case.contact.is_some() {
            diffs.push(("lambda", relative(ra.lambda.clone(), rb.lambda.clone())));
            let heights = |r: &TrialRecord| r.min_joint_height.clone();
            if n > 1 {
                diffs.push(("joint height", relative(heights(ra), heights(rb))));
            }
            // φ is held at round-off level by the stabilisation: compare it absolutely
            let dphi = ra
                .phi
                .iter()
                .zip(&rb.phi)
                .map(|(p, q)| (p - q).abs())
                .fold(0.0, f64::max);
            assert!(dphi < 1e-12, "{}: phi differs by {dphi:e} m", case.name);
        }
        for (what, d) in diffs {
            assert!(
                d < 1e-9,
                "{} ({expect}) vs modular, trial {}: {what} differs by {d:e} relative",
                case.name,
                ra.trial
            );
            worst = worst.max(d);
        }
    }
    // and the arm did move: the comparison is not between two resting arms (but a single
    // joint held on a plane cannot move)
    let moved = (0..n)
        .map(|i| (a[1].q[(SAMPLES - 1) * n + i] - a[1].q[i]).abs())
        .fold(0.0, f64::max);
    if n > 1 || case.contact.is_none() {
        assert!(
            moved > 1e-4,
            "{}: the arm hardly moved ({moved:e} rad)",
            case.name
        );
    }
    worst
}

/// A random planar chain through [`Robot::planar`]: lengths, centres of mass, masses and
/// inertias drawn independently.
pub fn random_planar(rng: &mut Rng, n: usize) -> Robot {
    let lengths: Vec<f64> = (0..n).map(|_| rng.uniform(0.08, 0.3)).collect();
    let coms: Vec<f64> = lengths.iter().map(|l| l * rng.uniform(0.2, 0.8)).collect();
    let masses: Vec<f64> = (0..n).map(|_| rng.uniform(0.2, 1.5)).collect();
    let inertias: Vec<f64> = masses
        .iter()
        .zip(&lengths)
        .map(|(m, l)| m * l * l * rng.uniform(0.03, 0.12))
        .collect();
    Robot::planar(format!("planar{n}"), &lengths, &coms, &masses, &inertias).unwrap()
}

/// A random chain in the x-y plane built by hand: joints offset sideways, centres of mass off
/// the links' axes and out of the plane, full inertia tensors, a tool off the last link's axis,
/// gravity along -z (which the plane does not feel).
pub fn random_planar_offsets(rng: &mut Rng, n: usize) -> Robot {
    let mut joints = Vec::new();
    let mut links = Vec::new();
    for i in 0..n {
        let origin = if i == 0 {
            Vector3::new(rng.uniform(-0.05, 0.05), rng.uniform(-0.05, 0.05), 0.0)
        } else {
            Vector3::new(rng.uniform(0.08, 0.25), rng.uniform(-0.05, 0.05), 0.0)
        };
        joints.push(Joint {
            origin,
            rotation: Matrix3::identity(),
            axis: Vector3::z_axis(),
        });
        let m = rng.uniform(0.2, 1.5);
        links.push(Link {
            mass: m,
            com: Vector3::new(
                rng.uniform(0.02, 0.15),
                rng.uniform(-0.04, 0.04),
                rng.uniform(-0.03, 0.03),
            ),
            inertia: rng.inertia(m, 0.2),
        });
    }
    let tool = Vector3::new(rng.uniform(0.08, 0.2), rng.uniform(-0.03, 0.03), 0.01);
    Robot::new(
        format!("planar{n}-offsets"),
        joints,
        links,
        tool,
        Vector3::new(0.0, 0.0, -9.81),
    )
    .unwrap()
}

/// A random turntable carrying a planar chain of `m` joints: column height and offsets along
/// z, both axis signs, diagonal inertias with distinct moments, a column with an off-axis
/// centre of mass and a full inertia tensor, a tool in the arm's plane, gravity along -z.
pub fn random_turntable(rng: &mut Rng, m: usize) -> Robot {
    let y = |s: f64| Unit::new_normalize(Vector3::new(0.0, s, 0.0));
    let mut joints = vec![Joint {
        origin: Vector3::new(0.0, 0.0, rng.uniform(0.0, 0.05)),
        rotation: Matrix3::identity(),
        axis: Vector3::z_axis(),
    }];
    let column = rng.uniform(0.3, 1.0);
    let mut links = vec![Link {
        mass: column,
        com: Vector3::new(
            rng.uniform(-0.02, 0.02),
            rng.uniform(-0.02, 0.02),
            rng.uniform(0.02, 0.08),
        ),
        inertia: rng.inertia(column, 0.1),
    }];
    for a in 0..m {
        let origin = if a == 0 {
            Vector3::new(0.0, 0.0, rng.uniform(0.05, 0.15))
        } else {
            Vector3::new(rng.uniform(0.08, 0.2), 0.0, rng.uniform(-0.02, 0.02))
        };
        joints.push(Joint {
            origin,
            rotation: Matrix3::identity(),
            axis: y(rng.sign()),
        });
        let mass = rng.uniform(0.1, 0.6);
        links.push(Link {
            mass,
            com: Vector3::new(rng.uniform(0.03, 0.1), 0.0, rng.uniform(-0.01, 0.01)),
            inertia: rng.diagonal_inertia(mass, 0.15),
        });
    }
    let tool = Vector3::new(rng.uniform(0.05, 0.15), 0.0, rng.uniform(-0.01, 0.01));
    Robot::new(
        format!("turntable{}", m + 1),
        joints,
        links,
        tool,
        Vector3::new(0.0, 0.0, -rng.uniform(5.0, 10.0)),
    )
    .unwrap()
}

/// A random spatial chain of `n` joints: random axes, fixed rotations and origins, full inertia
/// tensors, gravity in a random direction.
pub fn random_spatial(rng: &mut Rng, n: usize) -> Robot {
    let mut joints = Vec::new();
    let mut links = Vec::new();
    for i in 0..n {
        let origin = if i == 0 {
            rng.vector(-0.05, 0.05)
        } else {
            rng.vector(-0.15, 0.15) + Vector3::new(0.1, 0.0, 0.0)
        };
        joints.push(Joint {
            origin,
            rotation: rng.rotation(),
            axis: rng.unit(),
        });
        let m = rng.uniform(0.2, 1.2);
        links.push(Link {
            mass: m,
            com: rng.vector(-0.08, 0.08) + Vector3::new(0.05, 0.0, 0.0),
            inertia: rng.inertia(m, 0.2),
        });
    }
    Robot::new(
        format!("spatial{n}"),
        joints,
        links,
        rng.vector(-0.1, 0.1) + Vector3::new(0.1, 0.0, 0.0),
        rng.unit().into_inner() * 9.81,
    )
    .unwrap()
}

pub fn random_q0(rng: &mut Rng, n: usize, lo: f64, hi: f64) -> JointVector {
    let q: Vec<f64> = (0..n).map(|_| rng.uniform(lo, hi)).collect();
    JointVector::from_slice(&q)
}
