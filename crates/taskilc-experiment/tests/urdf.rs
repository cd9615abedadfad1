//! The robots of `experiments/robots/*.urdf` are the paper's robots: the same chain as the
//! `planar` and `serial` kinds, the same trials to round-off.

mod common;

use taskilc_experiment::{Files, InputError, Loaded, parse_in, presets};

/// A built-in experiment with its `[robot]` table replaced by `robot` (and the provenance of
/// the old table's fields dropped).
fn with_robot(preset: &str, robot: &str) -> String {
    let text = presets::text(preset).unwrap();
    let start = text.find("[robot]").unwrap();
    let end = text.find("[initial]").unwrap();
    let rest = text[end..]
        .replace("\"robot.tool_m\", ", "")
        .replace("\"robot.joints\", ", "");
    format!("{}{robot}\n\n{rest}", &text[..start])
}

fn built_in(text: &str) -> Result<Loaded, InputError> {
    parse_in(text, "urdf-test.toml", &[], &Files::BuiltIn)
}

/// Runs `trials` trials of both and compares every sample of every trial.
fn same_trials(a: &Loaded, b: &Loaded, trials: usize, tol: f64) -> f64 {
    let (mut la, mut lb) = (
        a.experiment.learner().unwrap(),
        b.experiment.learner().unwrap(),
    );
    let (mut ra, mut rb) = (la.new_record(), lb.new_record());
    let mut worst: f64 = 0.0;
    for _ in 0..trials {
        la.run_trial(&mut ra).unwrap();
        lb.run_trial(&mut rb).unwrap();
        for k in 0..ra.len() {
            worst = worst.max((ra.x[k] - rb.x[k]).amax());
            for (p, q) in ra.q_at(k).iter().zip(rb.q_at(k)) {
                worst = worst.max((p - q).abs());
            }
            for (p, q) in ra.lambda.iter().zip(&rb.lambda) {
                worst = worst.max((p - q).abs());
            }
        }
    }
    assert!(worst <= tol, "largest difference {worst:e}");
    worst
}

#[test]
fn the_planar_arm_from_urdf_learns_exactly_as_the_planar_kind() {
    let text = with_robot(
        "lissajous",
        "[robot]\nkind = \"urdf\"\nfile = \"robots/planar4.urdf\"\ntip_link = \"tool\"\ngravity_mps2 = [0.0, 0.0, 0.0]",
    );
    let urdf = built_in(&text).unwrap();
    let planar = taskilc_experiment::preset("lissajous").unwrap();
    let (a, b) = (&urdf.experiment.robot, &planar.experiment.robot);
    assert_eq!(a.dof(), 4);
    assert_eq!(a.joints(), b.joints());
    for (la, lb) in a.links().iter().zip(b.links()) {
        assert_eq!(la.mass, lb.mass);
        assert!((la.com - lb.com).amax() < 1e-15 && (la.inertia - lb.inertia).amax() < 1e-18);
    }
    assert!((a.tool() - b.tool()).amax() < 1e-15);
    assert_eq!(a.is_planar_z(), b.is_planar_z());
    let kernel = |l: &Loaded| l.experiment.learner().unwrap().simulator().kernel();
    assert_eq!(kernel(&urdf), taskilc::Kernel::Planar { joints: 4 });
    same_trials(&urdf, &planar, 10, 1e-12);
    // and the built-in twin is this experiment
    let twin = taskilc_experiment::preset("lissajous-urdf").unwrap();
    assert_eq!(
        twin.experiment.robot.joints(),
        urdf.experiment.robot.joints()
    );
    same_trials(&twin, &planar, 2, 1e-12);
}

#[test]
fn the_handwriting_robot_from_urdf_learns_exactly_as_the_serial_kind() {
    // the file puts a world link above the base: the chain starts at base_link
    let text = with_robot(
        "handwriting-circle",
        "[robot]\nkind = \"urdf\"\nfile = \"robots/handwriting4.urdf\"\nbase_link = \"base\"\ntip_link = \"pen_tip\"\ntool_m = [0.0, 0.0, 0.0]",
    );
    let urdf = built_in(&text).unwrap();
    let serial = taskilc_experiment::preset("handwriting-circle").unwrap();
    let (a, b) = (&urdf.experiment.robot, &serial.experiment.robot);
    assert_eq!(a.joints(), b.joints());
    assert_eq!(a.links(), b.links());
    assert_eq!(a.tool(), b.tool());
    let kernel = |l: &Loaded| l.experiment.learner().unwrap().simulator().kernel();
    assert_eq!(kernel(&urdf), taskilc::Kernel::Turntable { joints: 4 });
    same_trials(&urdf, &serial, 10, 1e-12);
}

#[test]
fn urdf_refusals_name_the_file_the_element_and_the_value() {
    let robot = |extra: &str| {
        with_robot(
            "lissajous",
            &format!("[robot]\nkind = \"urdf\"\nfile = \"robots/planar4.urdf\"\n{extra}"),
        )
    };
    let cases = [
        (
            robot("tip_link = \"hand\""),
            "urdf-test.toml: robot.tip_link = \"hand\": no such link in the file",
        ),
        (
            robot("base_link = \"link3\"\ntip_link = \"link1\""),
            "urdf-test.toml: robot.base_link = \"link3\": is not an ancestor of the tip link \"link1\"",
        ),
        (
            robot("base_link = \"link4\"\ntip_link = \"tool\""),
            "has no revolute or continuous joint",
        ),
        (
            with_robot(
                "lissajous",
                "[robot]\nkind = \"urdf\"\nfile = \"robots/arm99.urdf\"",
            ),
            "urdf-test.toml: robot.file = \"robots/arm99.urdf\": cannot read the URDF file: no such built-in file",
        ),
    ];
    for (text, want) in cases {
        let e = built_in(&text).unwrap_err().to_string();
        assert!(e.contains(want), "{e}\n  wanted: {want}");
        assert!(!e.contains('\n'), "{e}");
    }
}

#[test]
fn the_seven_joint_arm_learns_a_circle_in_space() {
    let l = taskilc_experiment::preset("arm7-circle").unwrap();
    let exp = &l.experiment;
    assert_eq!(exp.robot.dof(), 7);
    assert_eq!(exp.robot.task(), taskilc::Task::XYZ);
    let mut learner = exp.learner().unwrap();
    assert_eq!(
        learner.simulator().kernel(),
        taskilc::Kernel::Spatial { joints: 7 }
    );
    let mut rec = learner.new_record();
    let mut rms = Vec::new();
    for _ in 0..10 {
        rms.push(learner.run_trial(&mut rec).unwrap().rms_error_m);
    }
    // the solved start posture puts the tool on x_d(0), and the circle lies at z = 0.30 m
    assert!((rec.x[0] - rec.x_d[0]).norm() < 1e-9, "{:?}", rec.x[0]);
    assert!(rec.x_d.iter().all(|p| p.z == 0.30));
    // the arm leaves the plane and learning brings it back: z is a task coordinate
    assert!(rec.x.iter().any(|p| (p.z - 0.30).abs() > 1e-5));
    eprintln!("arm7-circle RMS error per trial (m): {rms:?}");
    assert!(rms[9] < rms[0] / 10.0, "{rms:?}");
}

#[test]
fn in_space_the_learned_input_tends_to_section_2s_ideal_input() {
    // v_d by the null-space integration of eqs. 30-31 (m = 3, four redundant joints), against
    // the v_n that eq. 3 learns trial by trial: two computations that share only the model
    let exp = taskilc_experiment::preset("arm7-circle")
        .unwrap()
        .experiment;
    let ideal = taskilc::analysis::ideal::ideal_motion(&exp).unwrap();
    assert!(ideal.max_path_error() < 1e-6, "{}", ideal.max_path_error());
    let mut learner = exp.learner().unwrap();
    let mut rec = learner.new_record();
    let mut errors = Vec::new();
    for _ in 0..10 {
        learner.run_trial(&mut rec).unwrap();
        let a = taskilc::analysis::ideal::analyze_trial(&exp, &ideal, &rec);
        assert_eq!(a.eigenvalues[0].len(), 3);
        errors.push(a.rms_input_error);
    }
    eprintln!("arm7-circle RMS |v_n - v_d| per trial (N): {errors:?}");
    assert!((errors[0] - ideal.rms_input()).abs() < 1e-12); // v_1 = 0
    assert!(errors[9] < errors[0] / 5.0, "{errors:?}");
}

/// arm7-circle in a folder of its own, its URDF edited by `edit`, with `robot.limits = mode`.
fn arm7_with(edit: impl Fn(String) -> String, mode: &str) -> Loaded {
    arm7_parsed(edit, &format!("limits = \"{mode}\"")).unwrap()
}

/// arm7-circle in a folder of its own, its URDF edited by `edit`, `robot_line` added to its
/// `[robot]`, parsed.
fn arm7_parsed(edit: impl Fn(String) -> String, robot_line: &str) -> Result<Loaded, InputError> {
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir(dir.path().join("robots")).unwrap();
    let urdf = presets::robot_file("robots/arm7.urdf").unwrap().to_string();
    std::fs::write(dir.path().join("robots/arm7.urdf"), edit(urdf)).unwrap();
    let text = presets::text("arm7-circle").unwrap().replace(
        "gravity_mps2 = [0.0, 0.0, -9.81]",
        &format!("gravity_mps2 = [0.0, 0.0, -9.81]\n{robot_line}"),
    );
    parse_in(&text, "arm7.toml", &[], &Files::Dir(dir.path().into()))
}

fn trials(l: &Loaded, n: usize) -> Vec<(taskilc::TrialMetrics, taskilc::TrialRecord)> {
    let mut learner = l.experiment.learner().unwrap();
    let mut rec = learner.new_record();
    (0..n)
        .map(|_| (learner.run_trial(&mut rec).unwrap(), rec.clone()))
        .collect()
}

#[test]
fn effort_limits_are_reported_or_saturate_the_actuators() {
    // joint 2 (the shoulder) may give 25 N m, less than holding the arm against gravity needs
    let weak = |u: String| {
        u.replacen(
            "effort=\"320\" velocity=\"1.7\"/>\n  </joint>\n  <link name=\"link2\">",
            "effort=\"25\" velocity=\"1.7\"/>\n  </joint>\n  <link name=\"link2\">",
            1,
        )
    };
    let free = trials(&arm7_with(|u| u, "ignore"), 2);
    let reported = trials(&arm7_with(weak, "report"), 2);
    let enforced = arm7_with(weak, "enforce");
    assert_eq!(
        enforced.experiment.learner().unwrap().simulator().kernel(),
        taskilc::Kernel::Modular { joints: 7 }
    );
    let enforced = trials(&enforced, 2);
    // reporting changes nothing in the motion, and says how long joint 2 was beyond 25 N m
    assert_eq!(free[1].1.q, reported[1].1.q);
    assert!(free[0].0.limits.is_none());
    let over = reported[0].0.limits.unwrap().torque_limit_s;
    assert!(
        over[1] > 0.1 && over.iter().enumerate().all(|(i, s)| i == 1 || *s == 0.0),
        "{over:?}"
    );
    // saturation holds the applied torque (gravity compensation included) to the limit
    let (m, rec) = &enforced[0];
    let u2 = (0..rec.len())
        .map(|k| rec.u_at(k)[1].abs())
        .fold(0.0, f64::max);
    assert!((u2 - 25.0).abs() < 1e-9, "{u2}");
    assert!(m.limits.unwrap().torque_limit_s[1] > 0.1);
    assert!(
        m.rms_error_m > 2.0 * free[0].0.rms_error_m,
        "{} {}",
        m.rms_error_m,
        free[0].0.rms_error_m
    );
    // a limit met at every sample counts the whole trial, 3 s, not a sample more
    let always = |u: String| {
        u.replacen(
            "effort=\"320\" velocity=\"1.7\"/>\n  </joint>\n  <link name=\"link2\">",
            "effort=\"0.001\" velocity=\"1.7\"/>\n  </joint>\n  <link name=\"link2\">",
            1,
        )
    };
    let all = trials(&arm7_with(always, "report"), 1);
    let t = all[0].0.limits.unwrap().torque_limit_s[1];
    assert!((t - 3.0).abs() < 1e-12, "{t}");
    let warning = taskilc::TrialMetrics::limit_summary(&[*m], true).unwrap();
    assert!(
        warning.contains("the torque saturates at its effort limit: joint 2 for"),
        "{warning}"
    );
}

#[test]
fn generous_limits_enforced_change_nothing_but_the_kernel() {
    let free = trials(&arm7_with(|u| u, "ignore"), 3);
    let enforced = trials(&arm7_with(|u| u, "enforce"), 3);
    for ((a, ra), (b, rb)) in free.iter().zip(&enforced) {
        assert!((a.rms_error_m - b.rms_error_m).abs() < 1e-12 * a.rms_error_m);
        let dq =
            ra.q.iter()
                .zip(&rb.q)
                .map(|(x, y)| (x - y).abs())
                .fold(0.0, f64::max);
        assert!(dq < 1e-10, "{dq:e}");
        assert!(b.limits.unwrap().torque_limit_s.iter().all(|s| *s == 0.0));
    }
}

#[test]
fn a_joint_that_leaves_its_range_is_reported_with_time_and_excess() {
    // joint 4 (the elbow) limited to +-1.6 rad: the solved start is about -1.63 rad
    let tight = |u: String| {
        u.replacen(
            "lower=\"-2.0944\" upper=\"2.0944\" effort=\"176\"",
            "lower=\"-1.6\" upper=\"1.6\" effort=\"176\"",
            1,
        )
    };
    let l = arm7_with(tight, "report");
    let q4 = l.experiment.q0[3];
    let (m, _) = &trials(&l, 1)[0];
    let lim = m.limits.unwrap();
    let (joint, t, by) = lim.first_position_violation.unwrap();
    assert_eq!((joint, t), (4, 0.0));
    assert!((by - (-1.6 - q4)).abs() < 1e-12, "{by} {q4}");
    assert!(lim.max_position_excess_rad >= by);
    let w = m.limit_warning(false).unwrap();
    assert!(
        w.starts_with("trial 1: joint 4 leaves its range at t = 0.000 s (by "),
        "{w}"
    );
}

#[test]
fn review_cases_are_refused_or_warned_as_they_should_be() {
    use taskilc_experiment::Override;
    let set =
        |s: &[&str]| -> Vec<Override> { s.iter().map(|o| Override::parse(o).unwrap()).collect() };
    let load = |name: &str, o: &[&str]| {
        presets::text(name)
            .map(|t| parse_in(t, name, &set(o), &Files::BuiltIn))
            .unwrap()
    };
    // a task coordinate the planar arm cannot move
    let e = load("lissajous-urdf", &["task.coordinates=[\"x\",\"z\"]"]).unwrap_err();
    assert!(
        e.to_string().contains(
            "task.coordinates = [\"x\", \"z\"]: the arm cannot move its tool along \"z\""
        ),
        "{e}"
    );
    // the planar kind takes its task in another order
    assert!(
        load(
            "lissajous",
            &[
                "task.coordinates=[\"y\",\"x\"]",
                "motion.lissajous.center_m=[0.4,0.0]"
            ]
        )
        .is_ok()
    );
    // a misspelt kind is named as such
    let e = load("lissajous", &["robot.kind=\"urdf2\""]).unwrap_err();
    assert!(
        e.to_string().contains(
            "robot.kind = \"urdf2\": must be \"planar\", \"serial\", \"urdf\" or \"mjcf\""
        ),
        "{e}"
    );
    // a built-in experiment may name a URDF file on disk by its absolute path
    let abs = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../experiments/robots/arm7.urdf")
        .canonicalize()
        .unwrap();
    let l = load(
        "arm7-circle",
        &[&format!("robot.file={:?}", abs.display().to_string())],
    )
    .unwrap();
    assert_eq!(l.experiment.robot.dof(), 7);
}

#[test]
fn a_start_outside_a_joint_range_is_refused_when_enforced_and_warned_when_reported() {
    let tight = |u: String| {
        u.replacen(
            "lower=\"-2.0944\" upper=\"2.0944\" effort=\"176\"",
            "lower=\"-1.6\" upper=\"1.6\" effort=\"176\"",
            1,
        )
    };
    let l = arm7_with(tight, "report");
    assert!(
        l.warnings
            .iter()
            .any(|w| w.contains("initial.q0_deg[4] = -93.39")
                && w.contains("outside joint 4's range [-91.6732, 91.6732] deg")),
        "{:?}",
        l.warnings
    );
    let mut exp = l.experiment.clone();
    exp.limits.as_mut().unwrap().enforce = true;
    let e = exp.validate().unwrap_err();
    assert_eq!(e.path, "initial.q0_deg[4]");
    assert!(
        e.reason.contains("which robot.limits = \"enforce\" keeps"),
        "{e}"
    );
}

/// A published model's rounding (example-robot-data's romeo is 0.2 % outside): within 1 % a
/// warning naming the URDF file, the joint, the link and the margin, the model mended; with
/// `robot.inertia = "strict"` a one-line refusal.
#[test]
fn an_inertia_a_little_outside_the_triangle_inequality_warns_or_is_refused_when_strict() {
    // link1 is a cylinder with I_xx = I_yy = 0.0169333: I_zz = 0.0339 is 0.099 % above their sum
    let edit = |u: String| u.replacen("izz=\"0.0072\"", "izz=\"0.0339\"", 1);
    let warned = arm7_with(edit, "report");
    let w: Vec<&String> = warned
        .warnings
        .iter()
        .filter(|w| w.contains("triangle inequality"))
        .collect();
    assert_eq!(w.len(), 1, "{:?}", warned.warnings);
    for part in ["arm7.urdf", "\"joint1\"", "\"link1\"", "0.099 %"] {
        assert!(w[0].contains(part), "{part} not in {}", w[0]);
    }
    assert!(trials(&warned, 2).len() == 2);
    let e = arm7_parsed(edit, "inertia = \"strict\"")
        .unwrap_err()
        .to_string();
    assert_eq!(e.lines().count(), 1, "{e}");
    for part in ["arm7.urdf", "joint1", "0.099 %", "\"warn\""] {
        assert!(e.contains(part), "{part} not in {e}");
    }
}

#[test]
fn a_urdf_joints_damping_is_applied_when_asked_and_never_dropped_silently() {
    // <dynamics damping> on every joint of arm7.urdf
    let damped = |urdf: String| {
        urdf.replace(
            "<axis xyz=\"0 0 1\"/>",
            "<axis xyz=\"0 0 1\"/><dynamics damping=\"0.3\" friction=\"0\"/>",
        )
    };
    let applied = arm7_parsed(damped, "damping = \"file\"").unwrap();
    let d = applied.experiment.robot.joint_damping();
    // joints 1, 3, 5 and 7 turn about z
    assert_eq!(d, &[0.3, 0.0, 0.3, 0.0, 0.3, 0.0, 0.3]);
    assert!(!applied.warnings.iter().any(|w| w.contains("damping")));
    let unset = arm7_parsed(damped, "").unwrap();
    assert!(
        unset
            .experiment
            .robot
            .joint_damping()
            .iter()
            .all(|&d| d == 0.0)
    );
    let warning = unset
        .warnings
        .iter()
        .find(|w| w.contains("<dynamics damping>"));
    assert!(
        warning.is_some_and(|w| w.contains("robot.damping = \"file\"")),
        "{:?}",
        unset.warnings
    );
    let ignored = arm7_parsed(damped, "damping = \"ignore\"").unwrap();
    assert!(!ignored.warnings.iter().any(|w| w.contains("damping")));
    // a negative damping is refused naming the joint
    let e = arm7_parsed(
        |u| {
            u.replace(
                "<axis xyz=\"0 0 1\"/>",
                "<axis xyz=\"0 0 1\"/><dynamics damping=\"-1\"/>",
            )
        },
        "damping = \"file\"",
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("joint \"joint1\" = damping -1"), "{e}");
}
