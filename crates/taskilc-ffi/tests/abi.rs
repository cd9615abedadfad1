//! The C ABI's refusals, called as C calls it: null pointers, wrong sizes, non-finite readings,
//! a tripped stop, bad files; each a status code, a one-line message and zero torques.

use TaskilcStatus::*;
use std::ffi::{CStr, CString};
use taskilc_ffi::*;

fn message(c: *const TaskilcController) -> String {
    unsafe { CStr::from_ptr(taskilc_controller_message(c)) }
        .to_str()
        .unwrap()
        .to_string()
}

fn last_error() -> String {
    unsafe { CStr::from_ptr(taskilc_last_error()) }
        .to_str()
        .unwrap()
        .to_string()
}

#[test]
fn refusals_are_codes_and_messages() {
    unsafe {
        let bad = CString::new("no-such").unwrap();
        assert!(taskilc_controller_from_preset(bad.as_ptr()).is_null());
        assert!(
            last_error().starts_with("preset: name = \"no-such\": no such built-in experiment"),
            "{}",
            last_error()
        );
        assert!(taskilc_controller_from_file(std::ptr::null()).is_null());
        assert_eq!(last_error(), "path is a null pointer");
        let toml = CString::new("name = 3").unwrap();
        assert!(taskilc_controller_from_toml(toml.as_ptr(), std::ptr::null()).is_null());
        assert!(last_error().starts_with("<string>: "), "{}", last_error());

        let name = CString::new("lissajous").unwrap();
        let c = taskilc_controller_from_preset(name.as_ptr());
        assert!(!c.is_null() && last_error().is_empty());
        assert_eq!(
            (taskilc_controller_dof(c), taskilc_controller_task_dim(c)),
            (4, 2)
        );
        assert_eq!(taskilc_controller_samples(c), 3001);
        assert_eq!(
            (taskilc_controller_dt(c), taskilc_controller_period_s(c)),
            (1e-3, 1e-3)
        );

        let q = [
            0.366_868_208_769_208_06,
            1.317_294_234_259_728,
            0.771_254_015_139_286_3,
            1.132_236_973_670_769_4,
        ];
        let z = [0.0; 4];
        let mut u = [1.0; 4];
        assert_eq!(
            taskilc_controller_torque(c, 0.0, q.as_ptr(), z.as_ptr(), 4, u.as_mut_ptr()),
            TaskilcOk
        );
        assert!(message(c).is_empty());
        // the wrong number of joints: the n given is the caller's length, and is zeroed
        let mut three = [1.0; 3];
        assert_eq!(
            taskilc_controller_torque(c, 0.0, q.as_ptr(), z.as_ptr(), 3, three.as_mut_ptr()),
            TaskilcErrJointCount
        );
        assert_eq!(
            (message(c).as_str(), three),
            ("q has 3 entries, the robot has 4 joints", [0.0; 3])
        );
        let nan = [f64::NAN, 0.0, 0.0, 0.0];
        u = [1.0; 4];
        assert_eq!(
            taskilc_controller_torque(c, 0.0, nan.as_ptr(), z.as_ptr(), 4, u.as_mut_ptr()),
            TaskilcErrNotFinite
        );
        assert_eq!(
            (message(c).as_str(), u),
            ("q[1] = NaN is not finite", [0.0; 4])
        );
        assert_eq!(
            taskilc_controller_torque(c, -1.0, q.as_ptr(), z.as_ptr(), 4, u.as_mut_ptr()),
            TaskilcErrNegativeTime
        );
        assert_eq!(
            taskilc_controller_torque(c, 0.0, std::ptr::null(), z.as_ptr(), 4, u.as_mut_ptr()),
            TaskilcErrNull
        );
        assert_eq!(
            taskilc_controller_torque(
                std::ptr::null_mut(),
                0.0,
                q.as_ptr(),
                z.as_ptr(),
                4,
                u.as_mut_ptr()
            ),
            TaskilcErrNull
        );
        assert_eq!(u, [0.0; 4]);

        // a feedforward of the wrong size, then a non-finite one
        let v = [0.0; 10];
        assert_eq!(
            taskilc_controller_set_feedforward(c, v.as_ptr(), 5, 2, std::ptr::null()),
            TaskilcErrInvalid
        );
        assert_eq!(
            message(c),
            "<built-in lissajous>: feedforward = 5 x 2: must be 3001 samples x 2 task coordinates"
        );
        let mut v = vec![0.0; 3001 * 2];
        v[41] = f64::INFINITY;
        assert_eq!(
            taskilc_controller_set_feedforward(c, v.as_ptr(), 3001, 2, std::ptr::null()),
            TaskilcErrInvalid
        );
        assert!(
            message(c)
                .starts_with("<built-in lissajous>: feedforward[21] = (0, inf): must be finite"),
            "{}",
            message(c)
        );
        let sigma = vec![1.0; 3001];
        v[41] = 0.0;
        assert_eq!(
            taskilc_controller_set_feedforward(c, v.as_ptr(), 3001, 2, sigma.as_ptr()),
            TaskilcErrInvalid
        );
        assert!(
            message(c).contains("must be zero: the experiment has no contact"),
            "{}",
            message(c)
        );
        assert_eq!(
            taskilc_controller_set_feedforward(c, v.as_ptr(), 3001, 2, std::ptr::null()),
            TaskilcOk
        );

        // limits: a refused one, then a stop that latches until reset
        assert_eq!(
            taskilc_controller_set_limits(c, std::ptr::null(), -1.0, 0.0),
            TaskilcErrInvalid
        );
        assert!(
            message(c).contains("limits.feedforward_n = -1: must be positive"),
            "{}",
            message(c)
        );
        assert_eq!(
            taskilc_controller_set_limits(c, std::ptr::null(), 0.0, 1e-3),
            TaskilcOk
        );
        let off = [q[0] + 0.1, q[1], q[2], q[3]];
        assert_eq!(
            taskilc_controller_torque(c, 0.1, off.as_ptr(), z.as_ptr(), 4, u.as_mut_ptr()),
            TaskilcErrStopped
        );
        assert!(
            message(c).starts_with("stopped at t = 0.1000 s: the task error"),
            "{}",
            message(c)
        );
        assert_eq!(
            taskilc_controller_torque(c, 0.0, q.as_ptr(), z.as_ptr(), 4, u.as_mut_ptr()),
            TaskilcErrStopped
        );
        taskilc_controller_reset(c);
        assert_eq!(
            taskilc_controller_torque(c, 0.0, q.as_ptr(), z.as_ptr(), 4, u.as_mut_ptr()),
            TaskilcOk
        );

        let missing = CString::new("/nonexistent/ff.csv").unwrap();
        assert_eq!(
            taskilc_controller_load_feedforward(c, missing.as_ptr()),
            TaskilcErrInvalid
        );
        assert!(
            message(c)
                .starts_with("/nonexistent/ff.csv: cannot read the feedforward: no such file"),
            "{}",
            message(c)
        );
        taskilc_controller_free(c);
        taskilc_controller_free(std::ptr::null_mut());

        // learning: a missing log
        let (exp, log, out) = (
            CString::new("lissajous").unwrap(),
            CString::new("/nonexistent/log.csv").unwrap(),
            CString::new("/tmp/never.csv").unwrap(),
        );
        assert_eq!(
            taskilc_learn(exp.as_ptr(), log.as_ptr(), std::ptr::null(), out.as_ptr()),
            TaskilcErrInvalid
        );
        assert!(
            last_error()
                .starts_with("/nonexistent/log.csv: cannot read the trial log: no such file"),
            "{}",
            last_error()
        );
        assert_eq!(
            taskilc_learn(
                exp.as_ptr(),
                std::ptr::null(),
                std::ptr::null(),
                out.as_ptr()
            ),
            TaskilcErrNull
        );
    }
}

#[test]
fn long_messages_are_cut_not_overflowed() {
    // a controller's message lives in a fixed buffer (the tick must not allocate): a longer one
    // is cut at a character boundary and stays zero-terminated
    let text = include_str!("../../../experiments/lissajous.toml");
    let toml = CString::new(text).unwrap();
    let name = CString::new("é".repeat(400)).unwrap();
    unsafe {
        let c = taskilc_controller_from_toml(toml.as_ptr(), name.as_ptr());
        assert!(!c.is_null(), "{}", last_error());
        let v = [0.0; 4];
        assert_eq!(
            taskilc_controller_set_feedforward(c, v.as_ptr(), 2, 2, std::ptr::null()),
            TaskilcStatus::TaskilcErrInvalid
        );
        let m = message(c);
        assert!(m.len() <= 511 && m.len() > 500, "{}", m.len());
        assert!(
            m.starts_with("éé") && m.chars().all(|ch| ch == 'é'),
            "cut inside the name"
        );
        taskilc_controller_free(c);
    }
}

#[test]
fn a_feedforward_file_names_the_force_correction_as_the_trial_csv_does_or_as_it_did() {
    // the hand-writing robot: σ_n set as an array, loaded from a file with the column
    // `force_correction_n` (what `taskilc learn` writes), and from one with its old name `sigma`,
    // gives the same torque, and another than without it
    let exp = taskilc_experiment::preset("handwriting-circle")
        .unwrap()
        .experiment;
    let (n, m, samples) = (exp.robot.dof(), exp.robot.task().dim(), exp.samples());
    let q0: Vec<f64> = exp.q0.to_vec();
    let qdot = vec![0.0; n];
    let flat = vec![0.0; samples * m];
    let v = taskilc::learning::task_vectors(&flat, m);
    let sigma: Vec<f64> = (0..samples).map(|k| 0.5 + k as f64 * 1e-4).collect();
    let dir = tempfile::tempdir().unwrap();
    let text = taskilc_output::logs::feedforward_csv(&exp, &v, &sigma);
    assert!(
        text.starts_with("t,v_x,v_y,force_correction_n\n"),
        "{text:.40}"
    );
    let (new, old) = (dir.path().join("ff.csv"), dir.path().join("ff-old.csv"));
    std::fs::write(&new, &text).unwrap();
    std::fs::write(&old, text.replacen("force_correction_n\n", "sigma\n", 1)).unwrap();
    unsafe {
        let name = CString::new("handwriting-circle").unwrap();
        let c = taskilc_controller_from_preset(name.as_ptr());
        assert!(!c.is_null(), "{}", last_error());
        let torque = |c| {
            let mut u = vec![0.0; n];
            let status =
                taskilc_controller_torque(c, 0.5, q0.as_ptr(), qdot.as_ptr(), n, u.as_mut_ptr());
            assert_eq!(status, TaskilcOk, "{}", message(c));
            u
        };
        let without = torque(c);
        let set = taskilc_controller_set_feedforward(c, flat.as_ptr(), samples, m, sigma.as_ptr());
        assert_eq!(set, TaskilcOk, "{}", message(c));
        let with = torque(c);
        assert_ne!(with, without);
        for path in [&new, &old] {
            taskilc_controller_set_feedforward(c, flat.as_ptr(), samples, m, std::ptr::null());
            assert_eq!(torque(c), without);
            let p = CString::new(path.to_str().unwrap()).unwrap();
            let loaded = taskilc_controller_load_feedforward(c, p.as_ptr());
            assert_eq!(loaded, TaskilcOk, "{}", message(c));
            assert_eq!(torque(c), with, "{}", path.display());
        }
        taskilc_controller_free(c);
    }
}
