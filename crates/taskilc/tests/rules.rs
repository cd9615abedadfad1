//! The core's one rule set: an experiment built in code gets the same typed refusal as a file
//! would, before any large allocation.

mod common;

use nalgebra::{Vector2, Vector3};
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::Arc;
use taskilc::experiment::ContactSetup;
use taskilc::experiment::rules::{MAX_SAMPLES, MAX_TRIALS};
use taskilc::{
    Circle, DType, Damping, Experiment, ExperimentError, JointVector, Lissajous, Robot, TimedPath,
    Timing,
};

/// Counts the bytes each thread allocates (tests run on several threads at once).
struct Counting;
thread_local! {
    static BYTES: Cell<usize> = const { Cell::new(0) };
}

/// Bytes this thread has allocated so far.
fn allocated() -> usize {
    BYTES.with(|b| b.get())
}

/// The most a refusal may allocate: the rules' own small matrices (the stability estimate's
/// eigenvalue problems at 65 postures), nothing that grows with trials or samples.
const REFUSAL_BYTES: usize = 1 << 20;

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let _ = BYTES.try_with(|b| b.set(b.get() + layout.size()));
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// A valid experiment to break one rule at a time.
fn valid() -> Experiment {
    common::planar_experiment()
}

/// The refusal of `e`, and that checking it allocated less than [`REFUSAL_BYTES`].
fn refusal(e: &Experiment) -> ExperimentError {
    let before = allocated();
    let err = e.validate().expect_err("must be refused");
    let used = allocated() - before;
    assert!(used < REFUSAL_BYTES, "validate allocated {used} bytes");
    // the learner refuses the same, before building anything
    assert_eq!(
        e.learner().expect_err("refused").to_string(),
        err.to_string()
    );
    err
}

#[test]
fn the_fixture_is_valid() {
    let e = valid();
    e.validate().unwrap();
    assert!(e.warnings().is_empty(), "{:?}", e.warnings());
}

#[test]
fn absurd_counts_are_refused_before_allocating() {
    let mut e = valid();
    e.trials = 1_000_000_000_000;
    let err = refusal(&e);
    assert_eq!(err.path, "learning.trials");
    assert_eq!(err.value, "1000000000000");
    assert!(err.reason.contains(&MAX_TRIALS.to_string()), "{err}");

    let mut e = valid();
    e.dt = 1e-9;
    let err = refusal(&e);
    assert_eq!(err.path, "simulation.dt_s");
    assert!(err.reason.contains(&MAX_SAMPLES.to_string()), "{err}");

    let mut e = valid();
    e.hold = 1e300;
    assert_eq!(refusal(&e).path, "simulation.dt_s");

    let mut e = valid();
    e.trials = 0;
    assert_eq!(
        refusal(&e).line(),
        "learning.trials = 0: must be at least 1"
    );
}

#[test]
fn non_finite_and_non_positive_values_are_refused_by_path() {
    type Edit = fn(&mut Experiment);
    let cases: [(Edit, &str); 12] = [
        (
            |e| e.q0[2] = f64::NAN,
            "initial.q0_deg[3] = NaN: must be finite",
        ),
        (|e| e.dt = 0.0, "simulation.dt_s = 0: must be positive"),
        (
            |e| e.dt = f64::INFINITY,
            "simulation.dt_s = inf: must be positive",
        ),
        (|e| e.gains.k = -1.0, "control.k_npm = -1: must be positive"),
        (
            |e| e.gains.zeta1 = 0.0,
            "control.zeta1 = 0: must be positive",
        ),
        (
            |e| e.gains.zeta0 = f64::NAN,
            "control.zeta0 = NaN: must be positive",
        ),
        (
            |e| e.hold = -1.0,
            "motion.hold_s = -1: must be zero or positive",
        ),
        (
            |e| e.max_joint_speed = 0.0,
            "simulation.max_joint_speed_radps = 0: must be positive",
        ),
        (
            |e| e.learning = Arc::new(DType { phi: f64::NAN }),
            "learning.phi = NaN: must be finite",
        ),
        (
            |e| e.damping = Damping::Given(vec![1.0, 1.0, -1.0, 1.0]),
            "control.damping_nms[3] = -1: must be zero or positive",
        ),
        (
            |e| e.damping = Damping::Given(vec![1.0]),
            "control.damping_nms = [1]: has 1 entries, the robot has 4 joints",
        ),
        (
            |e| e.name = "a/b".into(),
            "name = \"a/b\": must be a non-empty name of letters, digits, '-' and '_' (it names the output folder)",
        ),
    ];
    for (edit, expected) in cases {
        let mut e = valid();
        edit(&mut e);
        assert_eq!(refusal(&e).line(), expected);
    }
    let mut e = valid();
    e.q0 = JointVector::from_degrees(&[1.0, 2.0]);
    assert_eq!(
        refusal(&e).line(),
        "initial.q0_deg = [1, 2]: has 2 entries, the robot has 4 joints"
    );
}

#[test]
fn grids_of_partial_steps_are_refused() {
    let mut e = valid();
    e.dt = 7e-4;
    let err = refusal(&e);
    assert_eq!(err.path, "simulation.dt_s");
    assert!(err.reason.contains("whole steps"), "{err}");
}

#[test]
fn unreachable_and_non_finite_paths_are_refused() {
    let mut e = valid();
    e.motion = Arc::new(TimedPath {
        path: Lissajous {
            center: Vector3::new(0.0, 0.9, 0.0),
            amplitude: Vector2::new(0.05, 0.05),
            harmonics: Vector2::new(1.0, 2.0),
        },
        timing: Timing::MinJerk,
        duration: 1.0,
    });
    let err = refusal(&e);
    assert_eq!(err.path, "motion.lissajous");
    assert!(
        err.reason
            .contains("outside the arm's reach of 0.0000 to 0.7450 m"),
        "{err}"
    );

    // inside the inner hole of a chain whose first link is longer than the rest
    let mut e = valid();
    e.robot = Robot::planar(
        "long-first",
        &[0.5, 0.1],
        &[0.25, 0.05],
        &[1.0, 0.1],
        &[0.02, 1e-4],
    )
    .unwrap();
    e.q0 = JointVector::from_degrees(&[0.0, 0.0]);
    e.motion = Arc::new(TimedPath {
        path: taskilc::Circle {
            center: Vector3::new(0.0, 0.0, 0.0),
            radius: 0.1,
        },
        timing: Timing::Cubic,
        duration: 1.0,
    });
    let err = refusal(&e);
    assert!(err.reason.contains("reach of 0.4000 to 0.6000 m"), "{err}");

    let mut e = valid();
    e.motion = Arc::new(TimedPath {
        path: Lissajous {
            center: Vector3::new(f64::NAN, 0.4, 0.0),
            amplitude: Vector2::new(0.05, 0.05),
            harmonics: Vector2::new(1.0, 2.0),
        },
        timing: Timing::MinJerk,
        duration: 1.0,
    });
    assert_eq!(
        refusal(&e).line(),
        "motion.lissajous: the desired motion at t = 0.000 s is not finite"
    );

    let mut e = valid();
    let vertices = vec![Vector3::new(0.3, 0.3, 0.0), Vector3::new(0.0, 0.8, 0.0)];
    e.motion = Arc::new(taskilc::Polyline::new(vertices, 1.0, 0.0, Timing::MinJerk).unwrap());
    let err = refusal(&e);
    assert_eq!(err.path, "motion.polyline.vertices_m[2]");
    assert_eq!(err.value, "(0.0000, 0.8000) m");
}

#[test]
fn a_start_off_the_contact_plane_is_refused() {
    let mut e = valid();
    e.robot = Robot::handwriting4();
    e.q0 = JointVector::from_degrees(&[90.0, 30.0, -100.0, 0.0]);
    e.gravity_compensation = true;
    e.contact = Some(ContactSetup {
        constraint: taskilc::dynamics::constraint::PointOnPlane::horizontal(0.0),
        stabilization: Default::default(),
        lambda_d: 0.5,
        force_gain: 0.5,
        project: false,
        lift: None,
    });
    let err = refusal(&e);
    assert_eq!(err.path, "initial.q0_deg");
    assert!(err.reason.contains("the paper"), "{err}");
    e.contact.as_mut().unwrap().lambda_d = -1.0;
    assert_eq!(
        refusal(&e).line(),
        "contact.lambda_d_n = -1: must be positive"
    );
}

#[test]
fn huge_values_are_cut_in_messages() {
    let mut e = valid();
    e.damping = Damping::Given(vec![1.0; 40]);
    let err = refusal(&e);
    assert!(err.value.chars().count() <= 80, "{}", err.value);
    assert!(err.value.ends_with('…'));
}

#[test]
fn a_circle_of_no_radius_is_refused_in_code_as_in_a_file() {
    let mut e = valid();
    e.motion = Arc::new(TimedPath {
        path: taskilc::Circle {
            center: Vector3::new(0.0, 0.4, 0.0),
            radius: -0.05,
        },
        timing: Timing::Cubic,
        duration: 1.0,
    });
    assert_eq!(
        refusal(&e).line(),
        "motion.circle.radius_m = -0.05: must be positive"
    );
}

#[test]
fn run_refuses_to_keep_more_records_than_fit_in_memory() {
    // 10^6 trials pass the trial cap, but Experiment::run keeps every record: about 290 GB here
    let mut e = valid();
    e.trials = 1_000_000;
    e.validate().unwrap();
    let before = allocated();
    let err = e.run(|_, _| {}).expect_err("refused");
    let used = allocated() - before;
    eprintln!("validate and the record budget allocated {used} bytes");
    assert!(used < REFUSAL_BYTES, "{used} bytes");
    let text = err.to_string();
    assert!(
        text.starts_with("learning.trials = 1000000: would keep") && text.contains("GB"),
        "{text}"
    );
}

#[test]
fn a_feedforward_of_the_wrong_length_or_not_finite_is_refused() {
    let e = valid();
    let mut learner = e.learner().unwrap();
    let n = learner.feedforward().len();
    let err = learner
        .set_feedforward(&vec![Vector3::zeros(); n - 1])
        .unwrap_err();
    assert_eq!(
        err,
        taskilc::learning::FeedforwardError::Length {
            signal: taskilc::learning::Signal::Feedforward,
            given: n - 1,
            samples: n
        }
    );
    assert_eq!(taskilc::ExperimentError::from(err).path, "feedforward");
    let mut v = vec![Vector3::new(0.1, 0.2, 0.0); n];
    v[7].y = f64::NAN;
    let err = learner.set_feedforward(&v).unwrap_err();
    assert_eq!(
        err.to_string(),
        "feedforward[8] = (0.1, NaN): must be finite"
    );
    assert!(learner.feedforward().iter().all(|x| *x == Vector3::zeros()));
    v[7].y = 0.2;
    v[3].z = 1.0;
    let err = learner.set_feedforward(&v).unwrap_err();
    assert_eq!(
        err.to_string(),
        "feedforward[4] = (0.1, 0.2, 1): has a component beyond the task's 2 coordinates: it must be zero"
    );
    v[3].z = 0.0;
    learner.set_feedforward(&v).unwrap();
    assert_eq!(learner.feedforward()[7], Vector3::new(0.1, 0.2, 0.0));
}

#[test]
fn a_desired_path_with_components_beyond_the_task_is_refused() {
    let mut e = valid();
    let (x0, _) = e.motion.desired(0.0);
    e.motion = Arc::new(TimedPath {
        path: Circle {
            center: Vector3::new(x0.x, x0.y + 0.02, 0.3),
            radius: 0.02,
        },
        timing: Timing::MinJerk,
        duration: 1.0,
    });
    let err = e.validate().unwrap_err();
    assert!(
        err.line()
            .contains("has a component beyond the task's 2 coordinates"),
        "{}",
        err.line()
    );
}

#[test]
fn a_check_reusing_an_integration_is_the_check_for_a_change_of_learning() {
    let base = valid();
    let integration = base.check().unwrap();
    for (phi, trials) in [(0.5, 1), (8.0, 10), (30.0, 3)] {
        let mut e = valid();
        e.learning = Arc::new(DType { phi });
        e.trials = trials;
        assert_eq!(e.check_reusing(integration), e.check());
    }
    // the learning's own rules are still checked, with the same refusals
    let mut e = valid();
    e.learning = Arc::new(DType { phi: f64::NAN });
    assert_eq!(e.check_reusing(integration), e.check());
    assert!(e.check_reusing(integration).is_err());
    e.learning = Arc::new(DType { phi: 1.0 });
    e.trials = 0;
    assert_eq!(
        e.check_reusing(integration).unwrap_err().to_string(),
        "learning.trials = 0: must be at least 1"
    );
}
