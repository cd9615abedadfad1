//! `[robot] kind = "mjcf"`: the seven-joint arm of `experiments/robots/arm7.xml` is the arm of
//! `arm7.urdf` (its inertias derived from geoms by the MJCF reader, the URDF's written out by
//! hand: two computations of the same numbers) plus the armature and damping only MJCF can
//! say; the built-in MJCF experiment learns; what the `[robot]` table gets wrong is refused
//! naming the experiment file and the field.

use taskilc::dynamics;
use taskilc::kinematics::{self, RobotData};
use taskilc_experiment::{Files, InputError, Loaded, parse_in, presets};

fn built_in(text: &str) -> Result<Loaded, InputError> {
    parse_in(text, "mjcf-test.toml", &[], &Files::BuiltIn)
}

/// The built-in MJCF experiment with its `[robot]` table replaced by `robot`.
fn with_robot(robot: &str) -> String {
    let text = presets::text("arm7-mjcf-circle").unwrap();
    let start = text.find("[robot]").unwrap();
    let end = text.find("[task]").unwrap();
    format!("{}{robot}\n\n{}", &text[..start], &text[end..])
}

/// The largest relative difference of H(q) and h(q, q-dot) between two robots over seeded
/// states.
fn dynamics_gap(a: &taskilc::Robot, b: &taskilc::Robot) -> f64 {
    let n = a.dof();
    let (mut wa, mut wb) = (RobotData::new(a), RobotData::new(b));
    // xorshift: reproducible states
    let mut seed = 0x9e37_79b9_7f4a_7c15_u64;
    let mut uniform = |lo: f64, hi: f64| {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        lo + (hi - lo) * ((seed >> 11) as f64 / (1u64 << 53) as f64)
    };
    let mut worst: f64 = 0.0;
    for _ in 0..50 {
        let q: Vec<f64> = (0..n).map(|_| uniform(-2.0, 2.0)).collect();
        let qd: Vec<f64> = (0..n).map(|_| uniform(-1.5, 1.5)).collect();
        for (r, w) in [(a, &mut wa), (b, &mut wb)] {
            kinematics::forward_kinematics(r, w, &q);
            dynamics::mass_matrix(r, w);
        }
        let scale = (0..n * n).map(|k| wa.mass[k].abs()).fold(0.0, f64::max);
        for k in 0..n * n {
            worst = worst.max((wa.mass[k] - wb.mass[k]).abs() / scale);
        }
        let (ha, hb) = (
            dynamics::bias_torques(a, &mut wa, &qd),
            dynamics::bias_torques(b, &mut wb, &qd),
        );
        let scale = ha.max_abs().max(1e-300);
        for i in 0..n {
            worst = worst.max((ha[i] - hb[i]).abs() / scale);
        }
        worst = worst.max((wa.task_position() - wb.task_position()).amax());
    }
    worst
}

#[test]
fn the_mjcf_arm_is_the_urdf_arm_plus_its_armature_and_damping() {
    let urdf = taskilc_experiment::preset("arm7-circle").unwrap();
    let bare = built_in(&with_robot(
        "[robot]\nkind = \"mjcf\"\nfile = \"robots/arm7.xml\"\ntip_site = \"tool\"\narmature = \"ignore\"\ndamping = \"ignore\"",
    ))
    .unwrap();
    let (u, m) = (&urdf.experiment.robot, &bare.experiment.robot);
    assert_eq!(m.dof(), 7);
    assert!(m.armature().iter().all(|&a| a == 0.0));
    assert!(m.joint_damping().iter().all(|&d| d == 0.0));
    // the geoms' cylinders give the inertias arm7.urdf states (rounded there to 6 digits)
    let gap = dynamics_gap(u, m);
    eprintln!("arm7.xml (armature, damping ignored) against arm7.urdf: H, h, tool {gap:.2e}");
    assert!(gap < 1e-5, "{gap:e}");
    // with the file's armature and damping: H gains the armature on its diagonal
    let full = taskilc_experiment::preset("arm7-mjcf-circle").unwrap();
    let r = &full.experiment.robot;
    assert_eq!(r.armature(), &[0.05, 0.05, 0.05, 0.05, 0.01, 0.01, 0.01]);
    assert_eq!(r.joint_damping(), &[0.5, 0.5, 0.5, 0.5, 0.1, 0.1, 0.1]);
    let q = [0.3, -0.4, 0.2, -1.2, 0.5, 0.9, -0.3];
    let (mut wr, mut wm) = (RobotData::new(r), RobotData::new(m));
    for (robot, w) in [(r, &mut wr), (m, &mut wm)] {
        kinematics::forward_kinematics(robot, w, &q);
        dynamics::mass_matrix(robot, w);
    }
    for i in 0..7 {
        for j in 0..7 {
            let extra = if i == j { r.armature()[i] } else { 0.0 };
            assert!((wr.mass_matrix(i, j) - wm.mass_matrix(i, j) - extra).abs() < 1e-15);
        }
    }
    // the file's joint ranges (degrees in the file) and actuator force ranges are the limits
    let limits = full.experiment.limits.as_ref().expect("limits");
    let (lo, hi) = limits.position[0].unwrap();
    assert!((lo + 170f64.to_radians()).abs() < 1e-12 && (hi - 170f64.to_radians()).abs() < 1e-12);
    assert_eq!(limits.effort[6], Some(40.0));
}

#[test]
fn the_seven_joint_mjcf_arm_learns_a_circle_in_space() {
    let l = taskilc_experiment::preset("arm7-mjcf-circle").unwrap();
    let exp = &l.experiment;
    assert_eq!(exp.robot.task(), taskilc::Task::XYZ);
    let mut learner = exp.learner().unwrap();
    // armature and damping: the spatial kernel models both
    assert_eq!(
        learner.simulator().kernel(),
        taskilc::Kernel::Spatial { joints: 7 }
    );
    let mut rec = learner.new_record();
    let mut rms = Vec::new();
    for _ in 0..10 {
        rms.push(learner.run_trial(&mut rec).unwrap().rms_error_m);
    }
    assert!((rec.x[0] - rec.x_d[0]).norm() < 1e-9, "{:?}", rec.x[0]);
    eprintln!("arm7-mjcf-circle RMS error per trial (m): {rms:?}");
    assert!(rms[9] < rms[0] / 10.0, "{rms:?}");
}

#[test]
fn robot_table_refusals_name_the_experiment_file_and_the_field() {
    for (robot, expected) in [
        (
            "file = \"robots/arm7.xml\"\ntip_site = \"tool\"\ntip_body = \"flange\"",
            "mjcf-test.toml: robot.tip_site = \"tool\": give robot.tip_body or robot.tip_site, not both",
        ),
        (
            "file = \"robots/arm7.xml\"\ntip_site = \"pen\"",
            "mjcf-test.toml: robot.tip_site = \"pen\":",
        ),
        (
            "file = \"robots/arm7.xml\"\ntip_body = \"hand\"",
            "mjcf-test.toml: robot.tip_body = \"hand\":",
        ),
        (
            "file = \"robots/arm7.xml\"\nbase_body = \"nowhere\"\ntip_site = \"tool\"",
            "mjcf-test.toml: robot.base_body = \"nowhere\":",
        ),
        (
            "file = \"robots/arm7.xml\"\ntip_site = \"tool\"\narmature = \"yes\"",
            "robot.armature",
        ),
        (
            "file = \"robots/arm7.xml\"\ntip_site = \"tool\"\ngravity_mps2 = [0.0, 0.0, nan]",
            "mjcf-test.toml: robot.gravity_mps2",
        ),
        (
            "file = \"robots/missing.xml\"",
            "mjcf-test.toml: robot.file = \"robots/missing.xml\": cannot read the MJCF file",
        ),
    ] {
        let text = with_robot(&format!("[robot]\nkind = \"mjcf\"\n{robot}"));
        let e = built_in(&text).unwrap_err().to_string();
        assert!(
            e.contains(expected),
            "{robot:?}: expected {expected:?}, got {e:?}"
        );
        assert!(!e.contains('\n'), "one line: {e:?}");
    }
}

#[test]
fn an_mjcf_file_beside_the_experiment_finds_its_includes_beside_it() {
    let dir = std::env::temp_dir().join(format!("taskilc-mjcf-include-{}", std::process::id()));
    std::fs::create_dir_all(dir.join("parts")).unwrap();
    // the arm's defaults in an included file, in a folder beside the robot file
    let arm = presets::robot_file("robots/arm7.xml").unwrap();
    let start = arm.find("\n  <default>").unwrap() + 1;
    let end = arm.find("\n  </default>").unwrap() + "\n  </default>".len();
    std::fs::write(
        dir.join("parts/defaults.xml"),
        format!("<mujoco>\n{}\n</mujoco>\n", &arm[start..end]),
    )
    .unwrap();
    let main = format!(
        "{}  <include file=\"parts/defaults.xml\"/>{}",
        &arm[..start],
        &arm[end..]
    );
    std::fs::write(dir.join("arm.xml"), main).unwrap();
    let text = with_robot("[robot]\nkind = \"mjcf\"\nfile = \"arm.xml\"\ntip_site = \"tool\"");
    let loaded = parse_in(&text, "mjcf-test.toml", &[], &Files::Dir(dir.clone())).unwrap();
    let built = taskilc_experiment::preset("arm7-mjcf-circle").unwrap();
    assert_eq!(
        loaded.experiment.robot.armature(),
        built.experiment.robot.armature()
    );
    assert_eq!(
        dynamics_gap(&loaded.experiment.robot, &built.experiment.robot),
        0.0
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn the_robots_own_damping_is_the_plants_viscous_friction_of_the_same_size() {
    // -D q̇ of the robot (MuJoCo's joint damping) and the world's viscous friction -b q̇ with
    // b = D are one torque: the step-size check, the learning limit and the trials agree,
    // though one runs the ideal world's simulator and the other the imperfect world's
    let own = taskilc_experiment::preset("arm7-mjcf-circle").unwrap();
    let text = format!(
        "{}\n[plant]\nviscous_nms = [0.5, 0.5, 0.5, 0.5, 0.1, 0.1, 0.1]\n",
        with_robot(
            "[robot]\nkind = \"mjcf\"\nfile = \"robots/arm7.xml\"\ntip_site = \"tool\"\ndamping = \"ignore\""
        )
    );
    let world = built_in(&text).unwrap();
    assert!(
        world
            .experiment
            .robot
            .joint_damping()
            .iter()
            .all(|&d| d == 0.0)
    );
    let (a, b) = (&own.integration, &world.integration);
    assert_eq!(a.substeps, b.substeps);
    let rel = |x: f64, y: f64| (x - y).abs() / x.abs().max(y.abs());
    assert!(
        rel(a.stable.limit_s, b.stable.limit_s) < 1e-12,
        "{a:?} {b:?}"
    );
    assert!(
        rel(a.learning.phi_max, b.learning.phi_max) < 1e-12,
        "{a:?} {b:?}"
    );
    let (mut la, mut lb) = (
        own.experiment.learner().unwrap(),
        world.experiment.learner().unwrap(),
    );
    let (mut ra, mut rb) = (la.new_record(), lb.new_record());
    let mut worst: f64 = 0.0;
    for _ in 0..3 {
        let (ma, mb) = (
            la.run_trial(&mut ra).unwrap(),
            lb.run_trial(&mut rb).unwrap(),
        );
        assert!(rel(ma.rms_error_m, mb.rms_error_m) < 1e-9, "{ma:?} {mb:?}");
        for k in 0..ra.len() {
            for (p, q) in ra.q_at(k).iter().zip(rb.q_at(k)) {
                worst = worst.max((p - q).abs());
            }
        }
    }
    eprintln!("robot damping against world viscous friction: q apart by {worst:.1e} rad");
    assert!(worst < 1e-10, "{worst:e}");
    // a heavier true robot keeps the drives' armature and damping
    let heavy = built_in(&format!(
        "{}\n[plant]\nmass_scale = 1.2\n",
        with_robot("[robot]\nkind = \"mjcf\"\nfile = \"robots/arm7.xml\"\ntip_site = \"tool\"")
    ))
    .unwrap();
    let mut learner = heavy.experiment.learner().unwrap();
    let true_robot = learner.simulator().true_robot();
    assert_eq!(true_robot.armature(), own.experiment.robot.armature());
    assert_eq!(
        true_robot.joint_damping(),
        own.experiment.robot.joint_damping()
    );
    assert!((true_robot.total_mass() - 1.2 * own.experiment.robot.total_mass()).abs() < 1e-12);
}
