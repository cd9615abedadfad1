//! Input made to hurt (issue 36), end to end: robot files and drawings nesting elements
//! 20 000 and 200 000 deep, a trial log whose header holds control bytes, a sweep axis of 10^9
//! steps. Each refused on one line naming the file, exit code 2, quickly, nothing written, no
//! control byte on the terminal, no allocation of the sizes they claim.

mod common;

use common::{stderr, taskilc};
use std::path::Path;
use std::process::{Command, Output};
use std::time::{Duration, Instant};

/// `taskilc run FILE --out res` in `dir`; the refusal checked: exit 2, one line naming
/// `names` and holding `expect`, no panic, nothing written, and how long it took.
fn refused_run(dir: &Path, file: &str, names: &str, expect: &str) -> Duration {
    let started = Instant::now();
    let o = taskilc(&["run", file, "--out", "res"], dir);
    let took = started.elapsed();
    refusal(&o, names, expect);
    assert!(!dir.join("res").exists(), "output left behind");
    took
}

/// Exit code 2, one line on stderr naming `names` and holding `expect`, no byte below 0x20
/// but its final newline.
fn refusal(o: &Output, names: &str, expect: &str) {
    let err = stderr(o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        !err.contains("panicked") && !err.contains("overflow"),
        "{err}"
    );
    let body = o.stderr.strip_suffix(b"\n").expect("a final newline");
    assert!(
        body.iter().all(|&b| b >= 0x20 && b != 0x7f),
        "a control byte on stderr: {err:?}"
    );
    assert!(err.contains(names), "{names:?} not named: {err}");
    assert!(err.contains(expect), "{expect:?} not in: {err}");
}

/// `depth` elements `<tag>` nested in `head` (one a line), closed, then `tail`.
fn nested(head: &str, tag: &str, depth: usize, tail: &str) -> String {
    let mut s = String::from(head);
    s.push_str(&format!("<{tag}>\n").repeat(depth));
    s.push_str(&format!("</{tag}>\n").repeat(depth));
    s.push_str(tail);
    s
}

#[test]
fn robot_files_and_drawings_nesting_deep_are_refused_quickly() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let experiments = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../experiments");
    let experiment = |name: &str, from: &str, to: &str| {
        let text = std::fs::read_to_string(experiments.join(name)).unwrap();
        assert!(text.contains(from), "{name}: {from}");
        std::fs::write(d.join(name), text.replace(from, to)).unwrap();
    };
    experiment("lissajous-urdf.toml", "robots/planar4.urdf", "deep.urdf");
    experiment("arm7-mjcf-circle.toml", "robots/arm7.xml", "deep.xml");
    experiment("svg-drawing.toml", "drawings/leaf.svg", "deep.svg");
    for depth in [20_000, 200_000] {
        let urdf = nested(
            "<robot name=\"deep\">\n<link name=\"base\">\n",
            "extra",
            depth,
            "</link>\n</robot>\n",
        );
        std::fs::write(d.join("deep.urdf"), &urdf).unwrap();
        let took = refused_run(
            d,
            "lissajous-urdf.toml",
            "deep.urdf",
            "nests deeper than 200 elements at line 201: not read",
        );
        eprintln!("taskilc run, URDF {depth} deep: refused in {took:?}");
        assert!(took < Duration::from_secs(2), "{took:?}");
        let mjcf = nested(
            "<mujoco>\n<worldbody>\n",
            "body",
            depth,
            "</worldbody>\n</mujoco>\n",
        );
        std::fs::write(d.join("deep.xml"), &mjcf).unwrap();
        let took = refused_run(
            d,
            "arm7-mjcf-circle.toml",
            "deep.xml",
            "nests deeper than 200 elements at line 201: not read",
        );
        eprintln!("taskilc run, MJCF {depth} deep: refused in {took:?}");
        assert!(took < Duration::from_secs(2), "{took:?}");
        let svg = nested(
            "<svg xmlns=\"http://www.w3.org/2000/svg\" viewBox=\"0 0 10 10\">\n",
            "g",
            depth,
            "</svg>\n",
        );
        std::fs::write(d.join("deep.svg"), &svg).unwrap();
        let took = refused_run(
            d,
            "svg-drawing.toml",
            "deep.svg",
            "nests deeper than 256 elements at line 257: not read",
        );
        eprintln!("taskilc run, SVG {depth} deep: refused in {took:?}");
        assert!(took < Duration::from_secs(2), "{took:?}");
        // `paths` reads the drawing too
        let o = taskilc(&["paths", "svg-drawing.toml", "--out", "p"], d);
        refusal(&o, "deep.svg", "nests deeper than 256 elements");
    }
}

#[test]
fn control_bytes_in_a_logs_header_never_reach_the_terminal() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    // a header holding escape sequences and other control bytes (as a binary file would),
    // the column under them not a number
    let header = "t,q1,\u{1b}]0;owned\u{7}\u{1b}[2J\u{8}\u{1}\u{7f},q2";
    std::fs::write(
        d.join("log.csv"),
        format!("{header}\n0,0,\u{1b}[31mred,0\n"),
    )
    .unwrap();
    let o = taskilc(
        &["learn", "lissajous", "--log", "log.csv", "--out", "ff.csv"],
        d,
    );
    refusal(
        &o,
        "log.csv",
        "\\u{1b}]0;owned\\u{7}\\u{1b}[2J\\u{8}\\u{1}\\u{7f}[1]",
    );
    assert!(stderr(&o).contains("is not a number"), "{}", stderr(&o));
    assert!(!d.join("ff.csv").exists());
    // a column named twice, the name escaped too
    let header = "t,\u{1b}[5m,\u{1b}[5m";
    std::fs::write(d.join("log.csv"), format!("{header}\n0,0,0\n")).unwrap();
    let o = taskilc(
        &["learn", "lissajous", "--log", "log.csv", "--out", "ff.csv"],
        d,
    );
    refusal(&o, "log.csv", "names a column twice");
    // every byte from 0x01 to 0x1f but the line ends and the comma's neighbours
    let bytes: String = (1u8..0x20)
        .filter(|b| ![b'\n', b'\r'].contains(b))
        .map(char::from)
        .collect();
    std::fs::write(d.join("log.csv"), format!("t,{bytes}\n0,x\n")).unwrap();
    let o = taskilc(
        &["learn", "lissajous", "--log", "log.csv", "--out", "ff.csv"],
        d,
    );
    refusal(&o, "log.csv", "is not a number");
}

/// `taskilc ARGS` in `dir` with at most `kib` KiB of address space (`ulimit -v`).
fn taskilc_within(kib: u64, args: &[&str], dir: &Path) -> Output {
    Command::new("sh")
        .arg("-c")
        .arg(format!("ulimit -v {kib} && exec \"$0\" \"$@\""))
        .arg(env!("CARGO_BIN_EXE_taskilc"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("run taskilc under sh")
}

#[test]
fn a_sweep_of_a_billion_steps_is_refused_before_it_is_built() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let cases = [
        (
            "steps.toml",
            "[grid]\n\"learning.phi\" = { from = 1.0, to = 2.0, steps = 1000000000 }\n",
            "grid.\"learning.phi\".steps = 1000000000: makes more than 10000000 cases",
        ),
        (
            "product.toml",
            "[grid]\n\"learning.phi\" = { from = 1.0, to = 2.0, steps = 100000 }\n\
             \"control.zeta1\" = { from = 1.0, to = 2.0, steps = 100000 }\n",
            // whichever axis comes second
            "\".steps = 100000: makes more than 10000000 cases",
        ),
        (
            "samples.toml",
            "[grid]\n\"learning.phi\" = { from = 1.0, to = 2.0, steps = 1000 }\n\
             [random]\nsamples = 1000000000000\n\"plant.mass_scale\" = { normal = [1.0, 0.1] }\n",
            "random.samples = 1000000000000: makes more than 10000000 cases",
        ),
        (
            "both.toml",
            "[grid]\n\"learning.phi\" = { from = 1.0, to = 2.0, steps = 100000 }\n\
             [random]\nsamples = 1000\n\"plant.mass_scale\" = { normal = [1.0, 0.1] }\n",
            "grid.\"learning.phi\".steps = 100000: makes more than 10000000 cases",
        ),
    ];
    for (name, grid, expect) in cases {
        std::fs::write(d.join(name), format!("base = \"lissajous\"\n{grid}")).unwrap();
        let started = Instant::now();
        // 1 GiB of address space: 10^9 values (32 GB) cannot be made in it
        let o = taskilc_within(1 << 20, &["sweep", name, "--out", "res"], d);
        let took = started.elapsed();
        refusal(&o, name, expect);
        assert!(!stderr(&o).contains("memory allocation"), "{}", stderr(&o));
        assert!(took < Duration::from_secs(2), "{name}: {took:?}");
        assert!(!d.join("res").exists());
        eprintln!("taskilc sweep {name}: refused in {took:?}");
    }
}
