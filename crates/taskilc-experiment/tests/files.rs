//! Experiment files: every refusal names the file, the field as the file reads it, the value and
//! the reason; the refusals of the core's rules are exactly the core's; presets and overrides.

use taskilc_experiment::{InputError, Override, parse, parse_with, presets};

const LISSAJOUS: &str = include_str!("../../../experiments/lissajous.toml");
const TRIANGLE: &str = include_str!("../../../experiments/triangle.toml");
const HANDWRITING: &str = include_str!("../../../experiments/handwriting-circle.toml");

fn edit(text: &str, from: &str, to: &str) -> String {
    assert!(text.contains(from), "fixture text {from:?} not found");
    text.replacen(from, to, 1)
}

fn refusal(text: &str) -> InputError {
    parse(text, "my.toml").expect_err("must be refused")
}

/// (base file, from, to, expected path, expected value, a fragment of the reason)
type Case = (
    &'static str,
    &'static str,
    &'static str,
    &'static str,
    &'static str,
    &'static str,
);

const CASES: [Case; 31] = [
    (
        LISSAJOUS,
        "zeta0 = 0.5",
        "zeta0 = 0.5\nstiffnes = 3.0",
        "control.stiffnes",
        "",
        "unknown field `stiffnes`",
    ),
    (
        LISSAJOUS,
        "zeta1 = 2.0",
        "",
        "control",
        "",
        "missing field `zeta1`",
    ),
    (
        LISSAJOUS,
        "k_npm = 10.0",
        "k_npm = \"ten\"",
        "control.k_npm",
        "\"ten\"",
        "expected f64",
    ),
    (
        LISSAJOUS,
        "masses_kg = [1.407, 1.078,",
        "masses_kg = [1.407, -1.078,",
        "robot.masses_kg[2]",
        "-1.078",
        "must be positive",
    ),
    (
        LISSAJOUS,
        "lengths_m = [0.28, 0.28,",
        "lengths_m = [0.28, 0.0,",
        "robot.lengths_m[2]",
        "0",
        "must be positive",
    ),
    (
        LISSAJOUS,
        "inertias_kgm2 = [9.758e-3,",
        "inertias_kgm2 = [-9.758e-3,",
        "robot.inertias_kgm2[1]",
        "-0.009758",
        "must be positive",
    ),
    (
        LISSAJOUS,
        "com_m = [0.14, 0.14, 0.0475, 0.045]",
        "com_m = [0.14, 0.14, 0.0475]",
        "robot.com_m",
        "[0.14, 0.14, 0.0475]",
        "has 3 entries, robot.lengths_m has 4",
    ),
    (
        LISSAJOUS,
        "kind = \"planar\"",
        "kind = \"planr\"",
        "robot.kind",
        "\"planr\"",
        "must be \"planar\", \"serial\", \"urdf\" or \"mjcf\"",
    ),
    (
        LISSAJOUS,
        "kind = \"planar\"",
        "kind = \"serial\"",
        "robot.com_m",
        "",
        "expected one of `kind`, `gravity_mps2`",
    ),
    (
        LISSAJOUS,
        "dt_s = 0.001",
        "dt_s = 0.0",
        "simulation.dt_s",
        "0",
        "must be positive",
    ),
    (
        LISSAJOUS,
        "dt_s = 0.001",
        "dt_s = 0.0007",
        "simulation.dt_s",
        "0.0007",
        "whole steps",
    ),
    (
        LISSAJOUS,
        "dt_s = 0.001",
        "dt_s = 1e-9",
        "simulation.dt_s",
        "0.000000001",
        "limit of 5000000 samples",
    ),
    (
        LISSAJOUS,
        "trials = 10",
        "trials = 1000000000000",
        "learning.trials",
        "1000000000000",
        "limit of 1000000 trials",
    ),
    (
        LISSAJOUS,
        "trials = 10",
        "trials = 0",
        "learning.trials",
        "0",
        "at least 1",
    ),
    (
        LISSAJOUS,
        "trials = 10",
        "trials = -1",
        "learning.trials",
        "-1",
        "expected usize",
    ),
    (
        LISSAJOUS,
        "law = \"D\"",
        "law = \"Q\"",
        "learning.law",
        "\"Q\"",
        "unknown variant `Q`",
    ),
    (
        LISSAJOUS,
        "law = \"D\"",
        "law = \"PI\"",
        "learning",
        "",
        "missing field `psi`",
    ),
    (
        LISSAJOUS,
        "law = \"D\"",
        "law = \"inverse\"\nbeta = 1.5",
        "learning.beta",
        "1.5",
        "must be in (0, 1]",
    ),
    (
        LISSAJOUS,
        "phi = 8.0",
        "phi = nan",
        "learning.phi",
        "NaN",
        "must be finite",
    ),
    (
        LISSAJOUS,
        "timing = \"min-jerk\"",
        "timing = \"linear\"",
        "motion.timing",
        "\"linear\"",
        "unknown variant `linear`",
    ),
    (
        LISSAJOUS,
        "hold_s = 1.0",
        "hold_s = -1.0",
        "motion.hold_s",
        "-1",
        "zero or positive",
    ),
    (
        LISSAJOUS,
        "duration_s = 2.0",
        "",
        "motion",
        "",
        "missing field `duration_s`",
    ),
    (
        LISSAJOUS,
        "q0_deg = [21.02, 75.4754, 44.1896, 64.8724]",
        "q0_deg = [21.02, 75.4754, 44.1896]",
        "initial.q0_deg",
        "[21.02, 75.4754, 44.1896]",
        "has 3 entries, the robot has 4 joints",
    ),
    (
        LISSAJOUS,
        "q0_deg = [21.02, 75.4754,",
        "q0_deg = [21.02, nan,",
        "initial.q0_deg[2]",
        "NaN",
        "must be finite",
    ),
    (
        LISSAJOUS,
        "center_m = [0.0, 0.40]",
        "center_m = [0.0, 0.90]",
        "motion.lissajous",
        "",
        "outside the arm's reach",
    ),
    (
        LISSAJOUS,
        "reconstructed = [\"control.zeta1\"",
        "reconstructed = [\"control.zeta9\"",
        "provenance.reconstructed[1]",
        "\"control.zeta9\"",
        "names no parameter",
    ),
    (
        TRIANGLE,
        "[0.00, 0.573]",
        "[0.00, 0.80]",
        "motion.polyline.vertices_m[2]",
        "(0.0000, 0.8000) m",
        "outside the arm's reach",
    ),
    (
        TRIANGLE,
        "dwell_s = 0.5",
        "dwell_s = -0.5",
        "motion.polyline.dwell_s",
        "-0.5",
        "zero or positive",
    ),
    (
        HANDWRITING,
        "axis = [0.0, 0.0, 1.0]",
        "axis = [0.0, 0.0, 0.0]",
        "robot.joints[1].axis",
        "[0, 0, 0]",
        "must not be zero",
    ),
    (
        HANDWRITING,
        "mass_kg = 0.15",
        "mass_kg = -0.15",
        "robot.joints[2].mass_kg",
        "-0.15",
        "must be positive",
    ),
    (
        HANDWRITING,
        "inertia_kgm2 = [0.0, 0.00032, 0.00032,",
        "inertia_kgm2 = [0.0, 0.00032, 0.00099,",
        "robot.joints[2].inertia_kgm2",
        "[0, 0.00032, 0.00099, 0, 0, 0]",
        "triangle inequality",
    ),
];

#[test]
fn every_bad_field_is_named_with_its_value() {
    for (base, from, to, path, value, reason) in CASES {
        let e = refusal(&edit(base, from, to));
        assert_eq!(e.file, "my.toml", "{e}");
        assert_eq!((e.path.as_str(), e.value.as_str()), (path, value), "{e}");
        assert!(e.reason.contains(reason), "{reason:?} not in {e}");
        let line = e.to_string();
        assert_eq!(line.lines().count(), 1, "{line}");
        assert!(line.starts_with("my.toml: "), "{line}");
    }
}

#[test]
fn errors_found_by_the_schema_carry_their_line() {
    let e = refusal(&edit(LISSAJOUS, "k_npm = 10.0", "k_npm = \"ten\""));
    let line = LISSAJOUS
        .lines()
        .position(|l| l.starts_with("k_npm"))
        .unwrap()
        + 1;
    assert_eq!(e.line, Some(line), "{e}");
    assert!(e.to_string().ends_with(&format!("(line {line})")));
    // a syntax error, and one at the very end of the file
    assert!(
        refusal(&edit(LISSAJOUS, "[control]", "[control"))
            .line
            .is_some()
    );
    let e = refusal(&format!("{LISSAJOUS}unfinished = "));
    assert_eq!(e.line, Some(LISSAJOUS.lines().count() + 1), "{e}");
}

#[test]
fn the_core_refuses_what_the_file_refuses_with_the_same_words() {
    // a file that parses but breaks a core rule: the InputError is the core's ExperimentError
    for (from, to) in [
        ("trials = 10", "trials = 1000000000000"),
        ("dt_s = 0.001", "dt_s = 1e-9"),
        ("center_m = [0.0, 0.40]", "center_m = [0.0, 0.90]"),
        ("zeta1 = 2.0", "zeta1 = -2.0"),
    ] {
        let text = edit(LISSAJOUS, from, to);
        let file = refusal(&text);
        // the same experiment built in code, from the valid file with the field changed
        let mut exp = parse(LISSAJOUS, "x").unwrap().experiment;
        match from {
            "trials = 10" => exp.trials = 1_000_000_000_000,
            "dt_s = 0.001" => exp.dt = 1e-9,
            "zeta1 = 2.0" => exp.gains.zeta1 = -2.0,
            _ => {
                exp.motion = std::sync::Arc::new(taskilc::TimedPath {
                    path: taskilc::Lissajous {
                        center: nalgebra::Vector3::new(0.0, 0.90, 0.0),
                        amplitude: nalgebra::Vector2::new(0.075, 0.10),
                        harmonics: nalgebra::Vector2::new(1.0, 2.0),
                    },
                    timing: taskilc::Timing::MinJerk,
                    duration: 2.0,
                })
            }
        }
        let core = exp.validate().expect_err("the core refuses it too");
        assert_eq!(
            (
                file.path.as_str(),
                file.value.as_str(),
                file.reason.as_str()
            ),
            (
                core.path.as_str(),
                core.value.as_str(),
                core.reason.as_str()
            )
        );
    }
}

#[test]
fn a_start_off_the_paper_is_refused_with_the_nearest_posture_on_it() {
    let text = edit(
        HANDWRITING,
        "q0_deg = [90.0, 31.823, -110.724, 8.902]\nproject_q0 = true",
        "q0_deg = [90.0, 33.0, -110.724, 8.902]",
    );
    let e = refusal(&text);
    assert_eq!(e.path, "initial.q0_deg");
    assert!(
        e.reason.contains("above the paper") && e.reason.contains("q0_deg = ["),
        "{e}"
    );
    // and with project_q0 the nearest posture is taken
    let text = text.replace("8.902]", "8.902]\nproject_q0 = true");
    let l = parse(&text, "my.toml").unwrap();
    assert!(l.experiment.start_constraint_value().unwrap().abs() < 1e-9);
}

#[test]
fn presets_are_the_experiment_files() {
    assert_eq!(presets::NAMES.len(), 5);
    for name in presets::NAMES {
        let file = format!(
            "{}/../../experiments/{name}.toml",
            env!("CARGO_MANIFEST_DIR")
        );
        let text = std::fs::read_to_string(file).unwrap();
        assert_eq!(presets::text(name), Some(text.as_str()));
        let l = taskilc_experiment::preset(name).unwrap();
        assert_eq!(l.experiment.name, name);
        assert_eq!(l.source, format!("<built-in {name}>"));
        assert!(l.warnings.is_empty(), "{name}: {:?}", l.warnings);
    }
    let e = taskilc_experiment::preset("lisajous").unwrap_err();
    assert!(e.reason.contains("lissajous, lissajous-posture2"), "{e}");
}

#[test]
fn overrides_are_checked_like_the_file() {
    let set = |list: &[&str]| -> Vec<Override> {
        list.iter().map(|s| Override::parse(s).unwrap()).collect()
    };
    let l = parse_with(
        LISSAJOUS,
        "f.toml",
        &set(&[
            "learning.phi=6",
            "initial.q0_deg[1]=21.5",
            "learning.law=PI",
            "learning.psi=2",
        ]),
    )
    .unwrap();
    assert_eq!(l.experiment.learning.phi(), 6.0);
    assert_eq!(l.experiment.learning.name(), "PI");
    assert!((l.experiment.q0[0] - 21.5f64.to_radians()).abs() < 1e-15);
    let origin = |p: &str| l.parameters.iter().find(|x| x.path == p).unwrap().origin;
    assert_eq!(origin("learning.phi"), "override");
    assert_eq!(origin("control.zeta1"), "reconstructed");
    assert_eq!(origin("initial.q0_deg"), "override");

    let e = parse_with(LISSAJOUS, "f.toml", &set(&["learning.phi=\"fast\""])).unwrap_err();
    assert_eq!(
        (e.path.as_str(), e.value.as_str()),
        ("learning.phi", "\"fast\"")
    );
    let by = e.set_by.as_deref().map(String::as_str);
    assert_eq!(by, Some("learning.phi=\"fast\""), "{e}");
    assert!(
        e.to_string()
            .ends_with("(set by the override learning.phi=\"fast\")"),
        "{e}"
    );
    assert!(
        (e.line_naming_overrides("--set")).ends_with("(set by --set learning.phi=\"fast\")"),
        "{e}"
    );
    let e = parse_with(LISSAJOUS, "f.toml", &set(&["simulation.dt_s=0.0007"])).unwrap_err();
    assert_eq!(e.path, "simulation.dt_s");
    let e = parse_with(LISSAJOUS, "f.toml", &set(&["motion.circle.radius_m=0.1"])).unwrap_err();
    assert!(e.reason.contains("more than one path table"), "{e}");
}

#[test]
fn the_papers_experiments_run_on_their_fused_kernels() {
    use taskilc::Kernel;
    let kernel_of = |name: &str| {
        let exp = taskilc_experiment::preset(name).unwrap().experiment;
        exp.learner().unwrap().simulator().kernel()
    };
    for name in ["lissajous", "lissajous-posture2", "triangle", "triangle-pi"] {
        assert_eq!(kernel_of(name), Kernel::Planar { joints: 4 }, "{name}");
    }
    assert_eq!(
        kernel_of("handwriting-circle"),
        Kernel::Turntable { joints: 4 }
    );
}

#[test]
fn the_start_posture_can_be_solved_from_the_path() {
    let end_gap = |l: &taskilc_experiment::Loaded| {
        let e = &l.experiment;
        let mut ws = taskilc::RobotData::new(&e.robot);
        taskilc::kinematics::forward_kinematics(&e.robot, &mut ws, &e.q0);
        (ws.task_position() - e.motion.desired(0.0).0).norm()
    };
    let no_provenance = |t: &str| {
        t.replace("\"initial.q0_deg\", ", "")
            .replace(", \"initial.q0_deg\"", "")
    };
    // no q0_deg: solved from 30 deg at every joint, and learning converges from it
    let text = no_provenance(&edit(
        LISSAJOUS,
        "q0_deg = [21.02, 75.4754, 44.1896, 64.8724]",
        "",
    ));
    let l = parse(&text, "my.toml").unwrap();
    assert!(end_gap(&l) < 1e-12, "{}", end_gap(&l));
    assert!(l.warnings.is_empty(), "{:?}", l.warnings);
    let records = l.experiment.run(|_, _| {}).unwrap();
    let rms = |i: usize| records[i].metrics(2.0).rms_error_m;
    assert!(rms(9) < rms(0) / 10.0, "{} -> {}", rms(0), rms(9));
    // a guess: the posture nearest it, which the file's own q0 is to 1e-4 deg
    let text = edit(
        LISSAJOUS,
        "q0_deg = [21.02, 75.4754, 44.1896, 64.8724]",
        "q0_deg = [21.02, 75.0, 44.0, 65.0]\nsolve = \"nearest\"",
    );
    let l = parse(&text, "my.toml").unwrap();
    assert!(end_gap(&l) < 1e-12);
    // the hand-writing robot from an elbow-up guess: on x_d(0) and on the paper
    let text = edit(
        HANDWRITING,
        "q0_deg = [90.0, 31.823, -110.724, 8.902]\nproject_q0 = true",
        "q0_deg = [80.0, 40.0, -100.0, 0.0]\nsolve = \"nearest\"",
    );
    let l = parse(&text, "my.toml").unwrap();
    assert!(end_gap(&l) < 1e-12);
    assert!(l.experiment.start_constraint_value().unwrap().abs() < 1e-12);
    // an unreachable start is refused, saying what was tried
    let text = no_provenance(&edit(
        LISSAJOUS,
        "center_m = [0.0, 0.40]",
        "center_m = [0.0, 0.80]",
    ))
    .replace("q0_deg = [21.02, 75.4754, 44.1896, 64.8724]", "");
    let e = refusal(&text);
    assert_eq!(
        (e.path.as_str(), e.value.as_str()),
        ("initial.q0_deg", "[30, 30, 30, 30]")
    );
    assert!(
        e.reason
            .contains("no posture near this guess puts the tool on x_d(0) = (0.0750, 0.8000) m"),
        "{e}"
    );
    // the hand-writing robot without a guess: the default guess's nearest posture has a joint
    // under the paper, so another branch is taken, one above it (issue 36)
    let text = no_provenance(&edit(
        HANDWRITING,
        "q0_deg = [90.0, 31.823, -110.724, 8.902]\nproject_q0 = true",
        "",
    ));
    let l = parse(&text, "my.toml").unwrap();
    assert!(end_gap(&l) < 1e-12);
    assert!(l.experiment.start_constraint_value().unwrap().abs() < 1e-12);
    assert!(l.experiment.check_start().is_ok());
}
