//! # taskilc-ffi
//!
//! The C ABI of taskilc, for robot stacks in C and C++ (ros2_control, vendor SDKs): a
//! controller for one trial that a real-time loop ticks, and the learning update between
//! trials from the trial's log. The header is `include/taskilc.h`, generated from this file by
//! cbindgen (a test keeps it current); the examples are `examples/c/` and `examples/cpp/`.
//!
//! Conventions: every function that can fail returns a [`TaskilcStatus`] (0 is success) and
//! leaves a one-line message, the command line's, in [`taskilc_controller_message`] (failures
//! of a controller) or [`taskilc_last_error`] (failures with no controller: creating one,
//! learning). Pointers may be null where the documentation says so and must otherwise point at
//! as many values as the arguments say. No function unwinds into C: a panic (a bug) becomes
//! [`TaskilcStatus::TaskilcErrPanic`]. [`taskilc_controller_torque`] does not allocate, lock
//! or block; on any failure it writes a zero torque.
#![allow(clippy::missing_safety_doc)]

use std::cell::RefCell;
use std::ffi::{CStr, CString, c_char};
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::Path;
use taskilc::JointVector;
use taskilc::online::controller::{ControlError, Controller, SafetyLimits};

/// What a call did: 0 success, else why it failed (the message says more).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TaskilcStatus {
    /// Success.
    TaskilcOk = 0,
    /// `q`, `qdot` or `u` does not have one entry per joint.
    TaskilcErrJointCount = 1,
    /// A reading or the time is NaN or infinite.
    TaskilcErrNotFinite = 2,
    /// The time is before the trial's start.
    TaskilcErrNegativeTime = 3,
    /// The tracking-error limit tripped: the controller has stopped until reset.
    TaskilcErrStopped = 4,
    /// An experiment, file, feedforward or limit refused.
    TaskilcErrInvalid = 5,
    /// A null pointer where a value was needed.
    TaskilcErrNull = 6,
    /// A bug in taskilc: a panic caught at the boundary.
    TaskilcErrPanic = 7,
}

/// The longest message kept, in bytes (longer ones are cut at a character boundary).
const MESSAGE_BYTES: usize = 512;

/// A message in a fixed buffer: written by a tick without allocating.
struct Message {
    bytes: [u8; MESSAGE_BYTES],
    len: usize,
}

impl Message {
    const fn new() -> Self {
        Self {
            bytes: [0; MESSAGE_BYTES],
            len: 0,
        }
    }

    fn clear(&mut self) {
        self.len = 0;
        self.bytes[0] = 0;
    }

    fn set(&mut self, args: std::fmt::Arguments<'_>) {
        self.clear();
        let _ = std::fmt::write(self, args);
        self.bytes[self.len] = 0;
    }

    fn as_ptr(&self) -> *const c_char {
        self.bytes.as_ptr().cast()
    }
}

impl std::fmt::Write for Message {
    fn write_str(&mut self, s: &str) -> std::fmt::Result {
        // keep room for the terminating zero; cut at a character boundary
        let room = MESSAGE_BYTES - 1 - self.len;
        let mut take = s.len().min(room);
        while !s.is_char_boundary(take) {
            take -= 1;
        }
        self.bytes[self.len..self.len + take].copy_from_slice(&s.as_bytes()[..take]);
        self.len += take;
        Ok(())
    }
}

thread_local! {
    static LAST_ERROR: RefCell<CString> = RefCell::new(CString::default());
}

fn set_last_error(message: &str) {
    let clean = message.replace('\0', " ");
    LAST_ERROR.with(|e| *e.borrow_mut() = CString::new(clean).unwrap_or_default());
}

/// The controller of one trial (opaque to C).
pub struct TaskilcController {
    inner: Controller,
    source: String,
    experiment: taskilc::Experiment,
    message: Message,
}

/// The last failure on this thread of a call with no controller (creating one, learning), or
/// "" if none. Valid until the next such call on the thread.
#[unsafe(no_mangle)]
pub extern "C" fn taskilc_last_error() -> *const c_char {
    LAST_ERROR.with(|e| e.borrow().as_ptr())
}

unsafe fn text<'a>(p: *const c_char, what: &str) -> Result<&'a str, String> {
    if p.is_null() {
        return Err(format!("{what} is a null pointer"));
    }
    unsafe { CStr::from_ptr(p) }
        .to_str()
        .map_err(|_| format!("{what} is not UTF-8"))
}

fn make(source: Result<taskilc_experiment::Source, String>) -> *mut TaskilcController {
    let built = source.and_then(|s| {
        let loaded = s.load(&[]).map_err(|e| e.to_string())?;
        let inner = (loaded.experiment.controller()).map_err(|e| {
            taskilc_experiment::InputError::from_core(&loaded.source, e).to_string()
        })?;
        Ok(TaskilcController {
            inner,
            source: loaded.source,
            experiment: loaded.experiment,
            message: Message::new(),
        })
    });
    match built {
        Ok(c) => {
            set_last_error("");
            Box::into_raw(Box::new(c))
        }
        Err(message) => {
            set_last_error(&message);
            std::ptr::null_mut()
        }
    }
}

fn guarded<T>(fail: T, f: impl FnOnce() -> T) -> T {
    catch_unwind(AssertUnwindSafe(f)).unwrap_or_else(|_| {
        set_last_error("taskilc: internal error (a panic), please report it");
        fail
    })
}

/// A controller for the experiment file at `path` (TOML; files it names are found beside it),
/// with a zero feedforward; null on failure (see [`taskilc_last_error`]). Free it with
/// [`taskilc_controller_free`].
#[unsafe(no_mangle)]
pub unsafe extern "C" fn taskilc_controller_from_file(
    path: *const c_char,
) -> *mut TaskilcController {
    guarded(std::ptr::null_mut(), || {
        let source = unsafe { text(path, "path") }.and_then(|p| {
            taskilc_experiment::Source::file(Path::new(p)).map_err(|e| e.to_string())
        });
        make(source)
    })
}

/// A controller for experiment text (TOML) named `name` in messages (null: `"<string>"`).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn taskilc_controller_from_toml(
    toml: *const c_char,
    name: *const c_char,
) -> *mut TaskilcController {
    guarded(std::ptr::null_mut(), || {
        let name = if name.is_null() {
            Ok("<string>")
        } else {
            unsafe { text(name, "name") }
        };
        let source = unsafe { text(toml, "toml") }.and_then(|t| {
            Ok(taskilc_experiment::Source {
                text: t.to_string(),
                name: name?.to_string(),
                files: taskilc_experiment::Files::Dir(".".into()),
            })
        });
        make(source)
    })
}

/// A controller for a built-in experiment (`lissajous`, `rate-1000`, ...).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn taskilc_controller_from_preset(
    name: *const c_char,
) -> *mut TaskilcController {
    guarded(std::ptr::null_mut(), || {
        let source = unsafe { text(name, "name") }
            .and_then(|n| taskilc_experiment::Source::preset(n).map_err(|e| e.to_string()));
        make(source)
    })
}

/// Frees a controller (null: nothing).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn taskilc_controller_free(c: *mut TaskilcController) {
    if !c.is_null() {
        drop(unsafe { Box::from_raw(c) });
    }
}

/// Number of joints (0 for null).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn taskilc_controller_dof(c: *const TaskilcController) -> usize {
    unsafe { c.as_ref() }.map_or(0, |c| c.inner.dof())
}

/// Task coordinates m, the columns of a feedforward (0 for null).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn taskilc_controller_task_dim(c: *const TaskilcController) -> usize {
    unsafe { c.as_ref() }.map_or(0, |c| c.inner.task_dim())
}

/// Samples of the experiment's grid, the rows of a feedforward (0 for null).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn taskilc_controller_samples(c: *const TaskilcController) -> usize {
    unsafe { c.as_ref() }.map_or(0, |c| c.inner.samples())
}

/// The grid's step (s; 0 for null).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn taskilc_controller_dt(c: *const TaskilcController) -> f64 {
    unsafe { c.as_ref() }.map_or(0.0, |c| c.inner.dt())
}

/// The controller's period (s): the experiment's control.rate_hz, else the grid's step (0 for
/// null).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn taskilc_controller_period_s(c: *const TaskilcController) -> f64 {
    unsafe { c.as_ref() }.map_or(0.0, |c| c.inner.period_s())
}

/// The message of the controller's last failure, or "" (valid until its next call).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn taskilc_controller_message(c: *const TaskilcController) -> *const c_char {
    match unsafe { c.as_ref() } {
        Some(c) => c.message.as_ptr(),
        None => c"null controller".as_ptr(),
    }
}

fn fail(c: &mut TaskilcController, status: TaskilcStatus, message: &str) -> TaskilcStatus {
    c.message.set(format_args!("{message}"));
    status
}

/// A setter's outcome: success clears the message, a refusal (named in `source`) sets it.
fn settle<E: Into<taskilc::ExperimentError>>(
    c: &mut TaskilcController,
    source: &str,
    result: Result<(), E>,
) -> TaskilcStatus {
    match result {
        Ok(()) => {
            c.message.clear();
            TaskilcStatus::TaskilcOk
        }
        Err(e) => {
            let message = taskilc_experiment::InputError::from_core(source, e).to_string();
            fail(c, TaskilcStatus::TaskilcErrInvalid, &message)
        }
    }
}

/// Sets the feedforward: `v` has `samples` rows of `task_dim` values (row-major, N; the trial
/// CSV's `v_x`, `v_y`..), `force_correction_n` the force correction σ_n of eq. 27, `samples`
/// values (N; the trial CSV's `force_correction_n`), or is null (zeros). Refused (and the one
/// in use kept) unless the sizes are the controller's and the values finite.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn taskilc_controller_set_feedforward(
    c: *mut TaskilcController,
    v: *const f64,
    samples: usize,
    task_dim: usize,
    force_correction_n: *const f64,
) -> TaskilcStatus {
    let Some(c) = (unsafe { c.as_mut() }) else {
        return TaskilcStatus::TaskilcErrNull;
    };
    guarded(TaskilcStatus::TaskilcErrPanic, || {
        if v.is_null() {
            return fail(
                c,
                TaskilcStatus::TaskilcErrNull,
                "feedforward: v is a null pointer",
            );
        }
        let (n, m) = (c.inner.samples(), c.inner.task_dim());
        if samples != n || task_dim != m {
            let message = format!(
                "{}: feedforward = {samples} x {task_dim}: must be {n} samples x {m} task coordinates",
                c.source
            );
            return fail(c, TaskilcStatus::TaskilcErrInvalid, &message);
        }
        let flat = unsafe { std::slice::from_raw_parts(v, samples * task_dim) };
        let rows = taskilc::learning::task_vectors(flat, m);
        let sigma: &[f64] = if force_correction_n.is_null() {
            &[]
        } else {
            unsafe { std::slice::from_raw_parts(force_correction_n, samples) }
        };
        let result = c.inner.set_feedforward(&rows, sigma);
        let source = c.source.clone();
        settle(c, &source, result)
    })
}

/// Sets the feedforward from a file that `taskilc learn` wrote (CSV `t, v_x..,
/// force_correction_n`; an older file's `sigma` column is read as `force_correction_n`).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn taskilc_controller_load_feedforward(
    c: *mut TaskilcController,
    path: *const c_char,
) -> TaskilcStatus {
    let Some(c) = (unsafe { c.as_mut() }) else {
        return TaskilcStatus::TaskilcErrNull;
    };
    guarded(TaskilcStatus::TaskilcErrPanic, || {
        let path = match unsafe { text(path, "path") } {
            Ok(p) => p,
            Err(e) => return fail(c, TaskilcStatus::TaskilcErrNull, &e),
        };
        let read = taskilc_output::logs::read_feedforward(Path::new(path), &c.experiment);
        match read.map(|(v, sigma)| c.inner.set_feedforward(&v, &sigma)) {
            Ok(result) => settle(c, path, result),
            Err(e) => fail(c, TaskilcStatus::TaskilcErrInvalid, &e.to_string()),
        }
    })
}

/// Sets the safety limits: `torque_nm` one clamp per joint (N m) or null (none),
/// `feedforward_n` a clamp on each component of v (N) and `tracking_error_m` the error that
/// stops the controller (m), each 0 for none.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn taskilc_controller_set_limits(
    c: *mut TaskilcController,
    torque_nm: *const f64,
    feedforward_n: f64,
    tracking_error_m: f64,
) -> TaskilcStatus {
    let Some(c) = (unsafe { c.as_mut() }) else {
        return TaskilcStatus::TaskilcErrNull;
    };
    guarded(TaskilcStatus::TaskilcErrPanic, || {
        let dof = c.inner.dof();
        let limits = SafetyLimits {
            torque_nm: (!torque_nm.is_null()).then(|| {
                JointVector::from_slice(unsafe { std::slice::from_raw_parts(torque_nm, dof) })
            }),
            feedforward_n: (feedforward_n != 0.0).then_some(feedforward_n),
            tracking_error_m: (tracking_error_m != 0.0).then_some(tracking_error_m),
        };
        let result = c.inner.set_limits(limits);
        let source = c.source.clone();
        settle(c, &source, result)
    })
}

/// Starts a new trial: clears a latched stop.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn taskilc_controller_reset(c: *mut TaskilcController) {
    if let Some(c) = unsafe { c.as_mut() } {
        c.inner.reset();
        c.message.clear();
    }
}

/// The torques (N m) into `u` at time `t` (s since the trial's start) for the reading `q`
/// (rad) and `qdot` (rad/s), each of `n` values, `n` the number of joints: eq. 2 (eq. 26 with
/// contact), the saturation and the safety limits. On failure `u` is zeroed (its `n`
/// values) and the status and message say why; a torque that would not be finite (a reading
/// so large that it overflows) is a failure too. `u` must not overlap `q` or `qdot`. Does not
/// allocate, lock or block. A controller is used by one thread at a time (its message is
/// rewritten by each call).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn taskilc_controller_torque(
    c: *mut TaskilcController,
    t: f64,
    q: *const f64,
    qdot: *const f64,
    n: usize,
    u: *mut f64,
) -> TaskilcStatus {
    let Some(c) = (unsafe { c.as_mut() }) else {
        return TaskilcStatus::TaskilcErrNull;
    };
    if u.is_null() {
        c.message.set(format_args!("u is a null pointer"));
        return TaskilcStatus::TaskilcErrNull;
    }
    // the caller's n is the length of its buffers; one that cannot be a robot's is not trusted
    // with a slice (no robot has more than MAX_DOF joints)
    if n > taskilc::MAX_DOF {
        c.message.set(format_args!(
            "n = {n}: the robot has {} joints (and no robot more than {})",
            c.inner.dof(),
            taskilc::MAX_DOF
        ));
        return TaskilcStatus::TaskilcErrJointCount;
    }
    let u = unsafe { std::slice::from_raw_parts_mut(u, n) };
    if q.is_null() || qdot.is_null() {
        u.fill(0.0);
        c.message.set(format_args!("q or qdot is a null pointer"));
        return TaskilcStatus::TaskilcErrNull;
    }
    let (q, qdot) = unsafe {
        (
            std::slice::from_raw_parts(q, n),
            std::slice::from_raw_parts(qdot, n),
        )
    };
    let result = catch_unwind(AssertUnwindSafe(|| c.inner.torque(t, q, qdot, u)));
    match result {
        Ok(Ok(_)) => {
            c.message.clear();
            TaskilcStatus::TaskilcOk
        }
        Ok(Err(e)) => {
            c.message.set(format_args!("{e}"));
            match e {
                ControlError::JointCount { .. } => TaskilcStatus::TaskilcErrJointCount,
                ControlError::NonFinite { .. } => TaskilcStatus::TaskilcErrNotFinite,
                ControlError::NegativeTime { .. } => TaskilcStatus::TaskilcErrNegativeTime,
                ControlError::Stopped { .. } => TaskilcStatus::TaskilcErrStopped,
            }
        }
        Err(_) => {
            u.fill(0.0);
            c.message.set(format_args!(
                "taskilc: internal error (a panic), please report it"
            ));
            TaskilcStatus::TaskilcErrPanic
        }
    }
}

/// The learning update between trials, as `taskilc learn` does it: the experiment file at
/// `experiment`, the log of the trial at `log` (CSV `t, q1.., qdot1..`, ...), the feedforward
/// that trial used at `feedforward_in` (null: zeros, the first trial); writes the next
/// feedforward to `feedforward_out` (whole or not at all).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn taskilc_learn(
    experiment: *const c_char,
    log: *const c_char,
    feedforward_in: *const c_char,
    feedforward_out: *const c_char,
) -> TaskilcStatus {
    guarded(TaskilcStatus::TaskilcErrPanic, || {
        let run = || -> Result<(), (TaskilcStatus, String)> {
            let null = |e| (TaskilcStatus::TaskilcErrNull, e);
            let invalid = |e: String| (TaskilcStatus::TaskilcErrInvalid, e);
            let exp = unsafe { text(experiment, "experiment") }.map_err(null)?;
            let log = unsafe { text(log, "log") }.map_err(null)?;
            let out = unsafe { text(feedforward_out, "feedforward_out") }.map_err(null)?;
            let ff = if feedforward_in.is_null() {
                None
            } else {
                Some(unsafe { text(feedforward_in, "feedforward_in") }.map_err(null)?)
            };
            let loaded = taskilc_experiment::Source::resolve(Some(Path::new(exp)))
                .and_then(|s| s.load(&[]))
                .map_err(|e| invalid(e.to_string()))?;
            let learned = taskilc_output::logs::learn(
                &loaded.experiment,
                Path::new(log),
                ff.map(Path::new),
                1,
            )
            .map_err(|e| invalid(e.to_string()))?;
            let csv = taskilc_output::logs::feedforward_csv(
                &loaded.experiment,
                &learned.v,
                &learned.sigma,
            );
            taskilc_output::logs::write_file_atomically(Path::new(out), &csv).map_err(invalid)
        };
        match run() {
            Ok(()) => {
                set_last_error("");
                TaskilcStatus::TaskilcOk
            }
            Err((status, message)) => {
                set_last_error(&message);
                status
            }
        }
    })
}
