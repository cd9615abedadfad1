//! Every fused kernel the simulator can choose agrees with the modular path (kinematics +
//! dynamics + constraint modules) on random robots over whole trials, size by size; the kernel
//! choice reports what it chose and refuses what a kernel cannot serve.
//!
//! Tolerance: the kernels compute the same dynamics by differently ordered arithmetic, so they
//! differ by round-off (~1e-16 relative per evaluation), which the closed loop carries along the
//! trial. Over two trials of 300 steps the observed differences stay below about 1e-12
//! relative; the bound of 1e-9 relative (to each signal's largest magnitude over the trial)
//! leaves three orders of margin for other platforms while still catching any modelling error,
//! which shows at 1e-4 or more.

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
struct Rng(u64);
impl Rng {
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        lo + (hi - lo) * ((self.0 >> 11) as f64 / (1u64 << 53) as f64)
    }
    fn vector(&mut self, lo: f64, hi: f64) -> Vector3<f64> {
        Vector3::new(
            self.uniform(lo, hi),
            self.uniform(lo, hi),
            self.uniform(lo, hi),
        )
    }
    fn sign(&mut self) -> f64 {
        if self.uniform(0.0, 1.0) < 0.5 {
            -1.0
        } else {
            1.0
        }
    }
    fn unit(&mut self) -> Unit<Vector3<f64>> {
        Unit::new_normalize(self.vector(-1.0, 1.0) + Vector3::new(1e-3, 0.0, 0.0))
    }
    fn rotation(&mut self) -> Matrix3<f64> {
        Rotation3::from_scaled_axis(self.vector(-2.0, 2.0)).into_inner()
    }
    /// A full inertia tensor of a body of mass m and size ~ l: a box of random sides, turned.
    fn inertia(&mut self, m: f64, l: f64) -> Matrix3<f64> {
        let r = self.rotation();
        let d = self.diagonal_inertia(m, l);
        let i = r * d * r.transpose();
        (i + i.transpose()) * 0.5
    }
    /// A diagonal inertia tensor with distinct positive moments: a solid box of random half
    /// sides (a, b, c) ~ l / 2, I = m/3 (b² + c², a² + c², a² + b²), so a real body's.
    fn diagonal_inertia(&mut self, m: f64, l: f64) -> Matrix3<f64> {
        let h = self.vector(0.15, 0.55) * l;
        let (a, b, c) = (h.x * h.x, h.y * h.y, h.z * h.z);
        Matrix3::from_diagonal(&(Vector3::new(b + c, a + c, a + b) * (m / 3.0)))
    }
}

/// One simulated experiment: the robot, where it starts, the pen on a plane or not.
struct Case {
    name: String,
    robot: Robot,
    q0: JointVector,
    contact: Option<Contact>,
    gravity_compensation: bool,
}

const DT: f64 = 1e-3;
/// 0.3 s: 300 RK4 steps per trial.
const SAMPLES: usize = 301;
const TRIALS: usize = 2;
const LAMBDA_D: f64 = 0.5;

fn tool_at(robot: &Robot, q: &[f64]) -> Vector3<f64> {
    let mut ws = RobotData::new(robot);
    kinematics::forward_kinematics(robot, &mut ws, q);
    ws.tool
}

/// The pen held on the plane of normal `normal` through the tool at q0 (so q0 is on it).
fn contact_through_tool(robot: &Robot, q0: &[f64], normal: Vector3<f64>) -> Contact {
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
fn simulator(case: &Case, choice: KernelChoice) -> Result<Simulator, KernelError> {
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
fn trials(sim: &mut Simulator) -> Vec<TrialRecord> {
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
fn relative(a: impl IntoIterator<Item = f64>, b: impl IntoIterator<Item = f64>) -> f64 {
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
fn agrees_with_modular(case: &Case, choice: KernelChoice, expect: Kernel) -> f64 {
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
fn random_planar(rng: &mut Rng, n: usize) -> Robot {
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
fn random_planar_offsets(rng: &mut Rng, n: usize) -> Robot {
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
fn random_turntable(rng: &mut Rng, m: usize) -> Robot {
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
fn random_spatial(rng: &mut Rng, n: usize) -> Robot {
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

fn random_q0(rng: &mut Rng, n: usize, lo: f64, hi: f64) -> JointVector {
    let q: Vec<f64> = (0..n).map(|_| rng.uniform(lo, hi)).collect();
    JointVector::from_slice(&q)
}

#[test]
fn planar_kernel_agrees_with_modular_for_every_size() {
    let mut rng = Rng(0x2545f4914f6cdd1d);
    let mut report = Vec::new();
    for n in 2..=8 {
        let mut robots = vec![random_planar(&mut rng, n)];
        if n == 3 || n == 6 {
            robots.push(random_planar_offsets(&mut rng, n));
        }
        for robot in robots {
            assert!(robot.is_planar_z());
            let case = Case {
                name: robot.name.clone(),
                q0: random_q0(&mut rng, n, -1.2, 1.2),
                robot,
                contact: None,
                gravity_compensation: false,
            };
            let planar = Kernel::Planar { joints: n };
            assert_eq!(
                simulator(&case, KernelChoice::Auto).unwrap().kernel(),
                planar
            );
            let d = agrees_with_modular(&case, KernelChoice::Planar, planar);
            // the spatial kernel serves planar chains too, up to 7 joints
            let s = if n <= 7 {
                let spatial = Kernel::Spatial { joints: n };
                format!(
                    "{:.1e}",
                    agrees_with_modular(&case, KernelChoice::Spatial, spatial)
                )
            } else {
                "-".into()
            };
            report.push(format!("{} {d:.1e}/{s}", case.name));
        }
    }
    eprintln!(
        "planar (planar/spatial kernel vs modular): {}",
        report.join(", ")
    );
}

#[test]
fn turntable_kernel_agrees_with_modular_for_every_size() {
    let mut rng = Rng(0x9e3779b97f4a7c15);
    let mut report = Vec::new();
    for m in 1..=6 {
        let n = m + 1;
        let robot = random_turntable(&mut rng, m);
        assert!(robot.is_turntable(), "{}", robot.name);
        // the arm raised a little above the horizontal, elbows bent
        let mut q0 = random_q0(&mut rng, n, -0.6, 0.6);
        q0[0] = rng.uniform(-3.0, 3.0);
        for (contact, gravity_compensation) in
            [(false, true), (false, false), (true, true), (true, false)]
        {
            let contact = contact.then(|| contact_through_tool(&robot, &q0, Vector3::z()));
            let case = Case {
                name: format!(
                    "{}{}{}",
                    robot.name,
                    if contact.is_some() { " on a plane" } else { "" },
                    if gravity_compensation {
                        " with g(q)"
                    } else {
                        ""
                    }
                ),
                robot: robot.clone(),
                q0,
                contact,
                gravity_compensation,
            };
            let turntable = Kernel::Turntable { joints: n };
            assert_eq!(
                simulator(&case, KernelChoice::Auto).unwrap().kernel(),
                turntable
            );
            let d = agrees_with_modular(&case, KernelChoice::Turntable, turntable);
            let s =
                agrees_with_modular(&case, KernelChoice::Spatial, Kernel::Spatial { joints: n });
            report.push(format!("{} {d:.1e}/{s:.1e}", case.name));
        }
    }
    eprintln!(
        "turntable (turntable/spatial kernel vs modular): {}",
        report.join(", ")
    );
}

#[test]
fn spatial_kernel_agrees_with_modular_for_every_size() {
    let mut rng = Rng(0xd1b54a32d192ed03);
    let mut report = Vec::new();
    for n in 1..=7 {
        let robot = random_spatial(&mut rng, n);
        assert!(!robot.is_planar_z() && !robot.is_turntable());
        let q0 = random_q0(&mut rng, n, -1.0, 1.0);
        let tilted = rng.vector(-0.5, 0.5) + Vector3::z();
        for (contact, gravity_compensation) in [
            (None, false),
            (None, true),
            (Some(Vector3::z()), true),
            (Some(tilted), false),
        ] {
            let contact = contact.map(|normal| contact_through_tool(&robot, &q0, normal));
            let case = Case {
                name: format!(
                    "{}{}{}",
                    robot.name,
                    match contact {
                        Some(c) if c.constraint.normal == Vector3::z() => " on a horizontal plane",
                        Some(_) => " on a tilted plane",
                        None => "",
                    },
                    if gravity_compensation {
                        " with g(q)"
                    } else {
                        ""
                    }
                ),
                robot: robot.clone(),
                q0,
                contact,
                gravity_compensation,
            };
            let spatial = Kernel::Spatial { joints: n };
            assert_eq!(
                simulator(&case, KernelChoice::Auto).unwrap().kernel(),
                spatial
            );
            let d = agrees_with_modular(&case, KernelChoice::Spatial, spatial);
            report.push(format!("{} {d:.1e}", case.name));
        }
    }
    eprintln!("spatial kernel vs modular: {}", report.join(", "));
}

#[test]
fn the_spatial_kernel_serves_tasks_of_any_coordinates() {
    let mut rng = Rng(0x9e3779b97f4a7c15);
    let mut report = Vec::new();
    for (n, coords) in [
        (3, vec![0, 1, 2]),
        (4, vec![0, 1, 2]),
        (5, vec![1, 2]),
        (6, vec![2, 0, 1]),
        (7, vec![0, 1, 2]),
    ] {
        let task = taskilc::Task::new(&coords).unwrap();
        let robot = random_spatial(&mut rng, n).with_task(task);
        let q0 = random_q0(&mut rng, n, -1.0, 1.0);
        for gravity_compensation in [false, true] {
            let case = Case {
                name: format!("{} task {:?}", robot.name, task.names()),
                robot: robot.clone(),
                q0,
                contact: None,
                gravity_compensation,
            };
            let spatial = Kernel::Spatial { joints: n };
            let d = agrees_with_modular(&case, KernelChoice::Spatial, spatial);
            // and the trials follow the task: the tool's task coordinates are what x records
            let mut sim = simulator(&case, KernelChoice::Auto).unwrap();
            assert_eq!(sim.kernel(), spatial);
            let rec = &trials(&mut sim)[1];
            let k = SAMPLES - 1;
            let tool = tool_at(&robot, rec.q_at(k));
            assert!(
                (task.select(&tool) - rec.x[k]).amax() < 1e-12,
                "{}",
                case.name
            );
            assert!(rec.x[k].iter().skip(task.dim()).all(|c| *c == 0.0));
            report.push(format!("{} {d:.1e}", case.name));
        }
    }
    // the planar and turntable kernels are for the task x, y only
    let planar = Robot::planar4().with_task(taskilc::Task::XYZ);
    let case = Case {
        name: "planar4 with z".into(),
        robot: planar,
        q0: JointVector::from_slice(&[0.3, 1.2, 0.8, 1.1]),
        contact: None,
        gravity_compensation: false,
    };
    assert!(matches!(
        simulator(&case, KernelChoice::Planar),
        Err(KernelError::Unsupported { .. })
    ));
    eprintln!(
        "spatial kernel, 3-D and other tasks, vs modular: {}",
        report.join(", ")
    );
}

#[test]
fn the_task_jacobian_and_eq_2_follow_the_task_coordinates() {
    // J by central differences of the task position, independent of the Jacobian columns,
    // and u = -C q-dot - J^T F with that J
    let mut rng = Rng(0x2545f4914f6cdd1d);
    for coords in [vec![0, 1], vec![2, 0], vec![0, 1, 2], vec![1, 2, 0]] {
        let task = taskilc::Task::new(&coords).unwrap();
        let robot = random_spatial(&mut rng, 5).with_task(task);
        let n = robot.dof();
        let q = random_q0(&mut rng, n, -1.0, 1.0);
        let qdot = random_q0(&mut rng, n, -1.0, 1.0);
        let mut ws = RobotData::new(&robot);
        let position = |ws: &mut RobotData, q: &[f64]| {
            kinematics::forward_kinematics(&robot, ws, q);
            ws.task_position()
        };
        let h = 1e-6;
        let mut jac = vec![Vector3::zeros(); n];
        for (j, col) in jac.iter_mut().enumerate() {
            let (mut qp, mut qm) = (q, q);
            qp[j] += h;
            qm[j] -= h;
            *col = (position(&mut ws, &qp) - position(&mut ws, &qm)) / (2.0 * h);
        }
        kinematics::forward_kinematics(&robot, &mut ws, &q);
        for (j, col) in jac.iter().enumerate() {
            for r in 0..3 {
                assert!((ws.task_jacobian(r, j) - col[r]).abs() < 1e-8, "{coords:?}");
            }
        }
        let law = FeedbackLaw {
            gains: TaskGains {
                k: 30.0,
                zeta0: 0.0,
                zeta1: 1.5,
            },
            damping: JointVector::from_slice(&vec![0.2; n]),
            gravity_compensation: false,
        };
        let (dx, dx_dot, v) = (
            task.select(&Vector3::new(0.01, -0.02, 0.03)),
            task.select(&Vector3::new(-0.1, 0.2, 0.05)),
            task.select(&Vector3::new(0.3, 0.1, -0.2)),
        );
        let mut u = vec![0.0; n];
        law.torque(&ws, &qdot, dx, dx_dot, v, &mut u);
        let f = law.task_force(dx, dx_dot, v);
        for j in 0..n {
            let want = -0.2 * qdot[j] - jac[j].dot(&f);
            assert!((u[j] - want).abs() < 1e-7, "{coords:?}: {} vs {want}", u[j]);
        }
    }
}

#[test]
fn auto_falls_back_to_modular_and_explicit_choices_are_checked() {
    let mut rng = Rng(77);
    let free = |robot: Robot, gravity_compensation| Case {
        name: robot.name.clone(),
        q0: JointVector::zeros(robot.dof()),
        robot,
        contact: None,
        gravity_compensation,
    };
    let auto = |case: &Case| simulator(case, KernelChoice::Auto).unwrap().kernel();
    // sizes without a fused instance, planar chains with contact or gravity compensation
    let planar9 = free(random_planar(&mut rng, 9), false);
    assert_eq!(auto(&planar9), Kernel::Modular { joints: 9 });
    let planar1 = free(random_planar(&mut rng, 1), false);
    assert_eq!(auto(&planar1), Kernel::Modular { joints: 1 });
    let spatial8 = free(random_spatial(&mut rng, 8), false);
    assert_eq!(auto(&spatial8), Kernel::Modular { joints: 8 });
    let turntable8 = free(random_turntable(&mut rng, 7), false);
    assert_eq!(auto(&turntable8), Kernel::Modular { joints: 8 });
    let planar4_gc = free(random_planar(&mut rng, 4), true);
    assert_eq!(auto(&planar4_gc), Kernel::Modular { joints: 4 });
    let mut planar4_contact = free(random_planar(&mut rng, 4), false);
    planar4_contact.contact = Some(contact_through_tool(
        &planar4_contact.robot,
        &planar4_contact.q0,
        Vector3::new(0.0, 1.0, 1.0),
    ));
    assert_eq!(auto(&planar4_contact), Kernel::Modular { joints: 4 });
    // a turntable pressing on a tilted plane goes to the spatial kernel
    let mut turntable4 = free(random_turntable(&mut rng, 3), false);
    turntable4.q0 = JointVector::from_slice(&[0.3, 0.4, -0.5, 0.2]);
    turntable4.contact = Some(contact_through_tool(
        &turntable4.robot,
        &turntable4.q0,
        Vector3::new(0.1, 0.0, 1.0),
    ));
    assert_eq!(auto(&turntable4), Kernel::Spatial { joints: 4 });
    // what a kernel cannot serve is refused with the reason, and the kernel stays
    let refused = |case: &Case, choice| simulator(case, choice).unwrap_err();
    let spatial3 = free(random_spatial(&mut rng, 3), false);
    assert!(matches!(
        refused(&spatial3, KernelChoice::Planar),
        KernelError::Unsupported {
            kernel: KernelChoice::Planar,
            ..
        }
    ));
    assert!(matches!(
        refused(&spatial3, KernelChoice::Turntable),
        KernelError::Unsupported {
            kernel: KernelChoice::Turntable,
            ..
        }
    ));
    assert!(matches!(
        refused(&planar4_gc, KernelChoice::Planar),
        KernelError::Unsupported {
            kernel: KernelChoice::Planar,
            ..
        }
    ));
    assert!(matches!(
        refused(&planar4_contact, KernelChoice::Planar),
        KernelError::Unsupported {
            kernel: KernelChoice::Planar,
            ..
        }
    ));
    assert!(matches!(
        refused(&turntable4, KernelChoice::Turntable),
        KernelError::Unsupported {
            kernel: KernelChoice::Turntable,
            ..
        }
    ));
    assert_eq!(
        refused(&planar9, KernelChoice::Planar),
        KernelError::Size {
            kernel: KernelChoice::Planar,
            joints: 9,
            min: 2,
            max: 8
        }
    );
    assert_eq!(
        refused(&planar1, KernelChoice::Planar),
        KernelError::Size {
            kernel: KernelChoice::Planar,
            joints: 1,
            min: 2,
            max: 8
        }
    );
    assert_eq!(
        refused(&spatial8, KernelChoice::Spatial),
        KernelError::Size {
            kernel: KernelChoice::Spatial,
            joints: 8,
            min: 1,
            max: 7
        }
    );
    assert_eq!(
        refused(&turntable8, KernelChoice::Turntable),
        KernelError::Size {
            kernel: KernelChoice::Turntable,
            joints: 8,
            min: 2,
            max: 7
        }
    );
    let message = refused(&spatial3, KernelChoice::Planar).to_string();
    assert!(
        message.contains("planar") && message.contains("x-y plane"),
        "{message}"
    );
    let mut sim = simulator(&spatial3, KernelChoice::Auto).unwrap();
    assert!(sim.set_kernel(KernelChoice::Planar).is_err());
    assert_eq!(sim.kernel(), Kernel::Spatial { joints: 3 });
    assert_eq!(
        sim.set_kernel(KernelChoice::Modular),
        Ok(Kernel::Modular { joints: 3 })
    );
    assert_eq!(sim.kernel(), Kernel::Modular { joints: 3 });
    // the modular kernel serves everything, any size
    for case in [&planar9, &spatial8, &planar4_contact, &turntable4] {
        assert_eq!(
            simulator(case, KernelChoice::Modular).unwrap().kernel(),
            Kernel::Modular {
                joints: case.robot.dof()
            }
        );
    }
}
