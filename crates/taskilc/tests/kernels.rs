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

mod kernel_cases;

use kernel_cases::*;
use nalgebra::Vector3;
use taskilc::{
    FeedbackLaw, JointVector, Kernel, KernelChoice, KernelError, Robot, RobotData, TaskGains,
    kinematics,
};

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
fn the_joints_armature_and_damping_in_the_spatial_kernel_agree_with_modular() {
    let mut rng = Rng(0x5851f42d4c957f2d);
    let mut report = Vec::new();
    for n in [2, 4, 7] {
        let a: Vec<f64> = (0..n).map(|_| rng.uniform(0.0, 0.05)).collect();
        let d: Vec<f64> = (0..n).map(|_| rng.uniform(0.0, 0.5)).collect();
        let robot = random_spatial(&mut rng, n)
            .with_armature(&a)
            .unwrap()
            .with_joint_damping(&d)
            .unwrap();
        let q0 = random_q0(&mut rng, n, -1.0, 1.0);
        for (contact, gravity_compensation) in [(false, false), (false, true), (true, true)] {
            let contact = contact.then(|| contact_through_tool(&robot, &q0, Vector3::z()));
            let case = Case {
                name: format!(
                    "{} with armature and damping{}",
                    robot.name,
                    if contact.is_some() { " on a plane" } else { "" }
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
            let dev = agrees_with_modular(&case, KernelChoice::Spatial, spatial);
            report.push(format!("{} {dev:.1e}", case.name));
        }
    }
    // a planar chain with armature: the planar kernel refuses it, auto takes the spatial one
    let planar = taskilc::Robot::planar4().with_armature([0.01; 4]).unwrap();
    let case = Case {
        name: "planar4 with armature".into(),
        robot: planar,
        q0: taskilc::JointVector::from_degrees(&[-20.0, 100.0, 30.0, 20.0]),
        contact: None,
        gravity_compensation: false,
    };
    assert!(simulator(&case, KernelChoice::Planar).is_err());
    let spatial = Kernel::Spatial { joints: 4 };
    assert_eq!(
        simulator(&case, KernelChoice::Auto).unwrap().kernel(),
        spatial
    );
    let dev = agrees_with_modular(&case, KernelChoice::Spatial, spatial);
    report.push(format!("{} {dev:.1e}", case.name));
    // and the turntable kernel refuses the hand-writing robot with damping
    let case = Case {
        name: "handwriting4 with damping".into(),
        robot: taskilc::Robot::handwriting4()
            .with_joint_damping([0.01, 0.01, 1e-3, 1e-4])
            .unwrap(),
        q0: taskilc::JointVector::from_degrees(&[10.0, 40.0, 60.0, 30.0]),
        contact: None,
        gravity_compensation: true,
    };
    assert!(simulator(&case, KernelChoice::Turntable).is_err());
    let spatial = Kernel::Spatial { joints: 4 };
    assert_eq!(
        simulator(&case, KernelChoice::Auto).unwrap().kernel(),
        spatial
    );
    let dev = agrees_with_modular(&case, KernelChoice::Spatial, spatial);
    report.push(format!("{} {dev:.1e}", case.name));
    eprintln!(
        "armature and damping, spatial kernel vs modular: {}",
        report.join(", ")
    );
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
