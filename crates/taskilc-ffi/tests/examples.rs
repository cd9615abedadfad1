//! The C and C++ examples, compiled against `include/taskilc.h` and the static library and
//! run: the torques they print for a simulated trial's readings are the simulator's digital
//! controller's, bit for bit; the C++ one's log, learned from through the C ABI, gives the
//! learner's next feedforward; a NaN reading gets an error code, a message and zero torques.
//! Skipped, with a message, where no C or C++ compiler is installed.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

/// The static library this test was built with: beside the test binary in `deps/` (where
/// `cargo test` leaves it), else in the profile's folder (where `cargo build` puts it).
fn library() -> PathBuf {
    let exe = std::env::current_exe().unwrap();
    let deps = exe.parent().unwrap();
    let built = deps.join("libtaskilc_ffi.a");
    if built.exists() {
        built
    } else {
        deps.parent().unwrap().join("libtaskilc_ffi.a")
    }
}

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// Compiles `source` with `compiler` into `out`; false (with a message) if there is no such
/// compiler.
fn compile(compiler: &str, flags: &[&str], source: &Path, out: &Path) -> bool {
    let lib = library();
    assert!(lib.exists(), "{} not built", lib.display());
    let include = repo().join("crates/taskilc-ffi/include");
    let status = Command::new(compiler)
        .args(flags)
        .arg("-O2")
        .arg(format!("-I{}", include.display()))
        .arg(source)
        .arg(&lib)
        .args(["-lm", "-lpthread", "-ldl", "-o"])
        .arg(out)
        .status();
    match status {
        Ok(s) => {
            assert!(s.success(), "{compiler} failed on {}", source.display());
            true
        }
        Err(_) => {
            eprintln!(
                "skipped: no {compiler} on this machine to build {}",
                source.display()
            );
            false
        }
    }
}

/// A simulated trial 2 of rate-1000 (1 kHz digital controller) and the feedforward it used.
fn trial() -> (taskilc::Experiment, taskilc::TrialRecord, String, String) {
    let exp = taskilc_experiment::preset("rate-1000").unwrap().experiment;
    let mut learner = exp.learner().unwrap();
    let mut rec = learner.new_record();
    learner.run_trial(&mut rec).unwrap();
    let used = taskilc_output::logs::feedforward_csv(
        &exp,
        learner.feedforward(),
        learner.force_correction(),
    );
    learner.run_trial(&mut rec).unwrap();
    let next = taskilc_output::logs::feedforward_csv(
        &exp,
        learner.feedforward(),
        learner.force_correction(),
    );
    (exp, rec, used, next)
}

/// The readings of `rec`, one tick per line, and a NaN reading at the end.
fn readings(rec: &taskilc::TrialRecord) -> String {
    let mut s = String::new();
    for k in 0..rec.len() {
        s.push_str(&format!("{:?}", rec.t[k]));
        for x in rec.q_at(k).iter().chain(rec.qdot_at(k)) {
            s.push_str(&format!(" {x:?}"));
        }
        s.push('\n');
    }
    s.push_str("0.5 nan 0 0 0 0 0 0 0\n");
    s
}

fn run(program: &Path, args: &[&str], input: &str) -> String {
    let mut child = Command::new(program)
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // fed from another thread: the child's output fills its pipe while it reads
    let mut stdin = child.stdin.take().unwrap();
    let input = input.to_string();
    let feeder = std::thread::spawn(move || stdin.write_all(input.as_bytes()).unwrap());
    let out = child.wait_with_output().unwrap();
    feeder.join().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

/// The printed torques equal the record's, and the NaN line is refused.
fn check_torques(printed: &str, rec: &taskilc::TrialRecord, error_line: &str) {
    let lines: Vec<&str> = printed.lines().collect();
    assert_eq!(lines.len(), rec.len() + 1);
    for (k, line) in lines[..rec.len()].iter().enumerate() {
        let tau: Vec<f64> = line.split(' ').map(|x| x.parse().unwrap()).collect();
        assert_eq!(tau, rec.u_at(k), "tick {k}");
    }
    assert_eq!(lines[rec.len()], error_line);
}

#[test]
fn the_c_example_is_the_simulated_controller() {
    let dir = tempfile::tempdir().unwrap();
    let exe = dir.path().join("replay");
    if !compile("cc", &[], &repo().join("examples/c/replay.c"), &exe) {
        return;
    }
    let (_, rec, used, _) = trial();
    let ff = dir.path().join("ff-02.csv");
    std::fs::write(&ff, used).unwrap();
    let printed = run(&exe, &["rate-1000", ff.to_str().unwrap()], &readings(&rec));
    check_torques(&printed, &rec, "error 2 q[1] = NaN is not finite");
    // a bad experiment: one line, exit code 2
    let out = Command::new(&exe)
        .arg("no-such-experiment")
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.starts_with("error: no-such-experiment: cannot read the experiment file: no such file"),
        "{err}"
    );
}

#[test]
fn the_cpp_example_controls_logs_and_learns() {
    let dir = tempfile::tempdir().unwrap();
    let exe = dir.path().join("controller");
    if !compile(
        "c++",
        &["-std=c++17"],
        &repo().join("examples/cpp/controller.cpp"),
        &exe,
    ) {
        return;
    }
    let (exp, rec, used, next) = trial();
    let (ff, log, out) = (
        dir.path().join("ff-02.csv"),
        dir.path().join("log.csv"),
        dir.path().join("ff-03.csv"),
    );
    std::fs::write(&ff, used).unwrap();
    let args = [
        "rate-1000",
        log.to_str().unwrap(),
        ff.to_str().unwrap(),
        out.to_str().unwrap(),
    ];
    let printed = run(&exe, &args, &readings(&rec));
    check_torques(&printed, &rec, "error q[1] = NaN is not finite");
    // its log is the readings; the feedforward learned from it is the learner's next, read
    // back to the same doubles
    let mine = taskilc_output::logs::read_feedforward(&out, &exp).unwrap();
    let theirs = {
        let p = dir.path().join("next.csv");
        std::fs::write(&p, next).unwrap();
        taskilc_output::logs::read_feedforward(&p, &exp).unwrap()
    };
    assert_eq!(mine, theirs);
}
