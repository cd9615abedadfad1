//! Files nesting elements 20 000 and 200 000 deep (issue 36): refused on one line naming the
//! file and the line of the first element too deep, quickly, with the stack untouched (the
//! readers count the depth in one pass linear in the text; nothing after them recurses that
//! deep). Also through `load` from a file on disk.

use nalgebra::Vector3;
use std::time::{Duration, Instant};
use taskilc_urdf::{ChainSpec, MjcfSpec, mjcf};

/// The time a refusal may take at most (it takes milliseconds in a release build).
const QUICK: Duration = Duration::from_secs(1);

fn spec() -> ChainSpec {
    ChainSpec {
        base_link: None,
        tip_link: None,
        tool: Vector3::zeros(),
        gravity: Vector3::new(0.0, 0.0, -9.81),
        inertia: taskilc_urdf::InertiaCheck::Warn,
    }
}

/// A URDF whose link `base` holds `depth` nested `<extra>` elements, one a line: `<robot>` at
/// line 2 (depth 1), `<link>` at 3, the first `<extra>` at 4.
fn deep_urdf(depth: usize) -> String {
    let mut s =
        String::from("<?xml version=\"1.0\"?>\n<robot name=\"deep\">\n<link name=\"base\">\n");
    s.push_str(&"<extra>\n".repeat(depth));
    s.push_str(&"</extra>\n".repeat(depth));
    s.push_str("</link>\n</robot>\n");
    s
}

/// An MJCF file whose world body holds `depth` nested bodies, one a line: `<mujoco>` at line 1,
/// `<worldbody>` at 2, the first `<body>` at 3.
fn deep_mjcf(depth: usize) -> String {
    let mut s = String::from("<mujoco>\n<worldbody>\n");
    s.push_str(&"<body>\n".repeat(depth));
    s.push_str(&"</body>\n".repeat(depth));
    s.push_str("</worldbody>\n</mujoco>\n");
    s
}

/// A fresh folder of this test's own (no temporary-file crate among this crate's dependencies).
fn folder(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("taskilc-deep-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn one_line_naming(err: &str, file: &str, line: usize) {
    assert!(!err.contains('\n'), "{err}");
    assert_eq!(
        err,
        format!("{file}: nests deeper than 200 elements at line {line}: not read")
    );
}

#[test]
fn a_urdf_nesting_20000_or_200000_deep_is_refused_quickly() {
    let dir = folder("urdf");
    for depth in [20_000, 200_000] {
        let text = deep_urdf(depth);
        // the 201st element is the 199th <extra>, at line 4 + 198
        let started = Instant::now();
        let err = taskilc_urdf::from_text(&text, "deep.urdf", &spec()).unwrap_err();
        let took = started.elapsed();
        one_line_naming(&err.to_string(), "deep.urdf", 202);
        assert!(took < QUICK, "{depth}: {took:?}");
        eprintln!(
            "URDF {depth} deep ({} bytes): refused in {took:?}",
            text.len()
        );
        let path = dir.join("deep.urdf");
        std::fs::write(&path, &text).unwrap();
        let started = Instant::now();
        let err = taskilc_urdf::load(&path, "robots/deep.urdf", &spec()).unwrap_err();
        assert!(started.elapsed() < QUICK);
        one_line_naming(&err.to_string(), "robots/deep.urdf", 202);
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_urdf_at_the_depth_limit_is_read_as_before() {
    // 200 deep (robot, link, 198 extras): past the check, to the parser, which finds no joint
    let err = taskilc_urdf::from_text(&deep_urdf(198), "ok.urdf", &spec())
        .unwrap_err()
        .to_string();
    assert!(!err.contains("nests deeper"), "{err}");
    let err = taskilc_urdf::from_text(&deep_urdf(199), "no.urdf", &spec())
        .unwrap_err()
        .to_string();
    one_line_naming(&err, "no.urdf", 202);
}

#[test]
fn an_mjcf_file_nesting_20000_or_200000_deep_is_refused_quickly() {
    let dir = folder("mjcf");
    for depth in [20_000, 200_000] {
        let text = deep_mjcf(depth);
        // the 201st element is the 199th <body>, at line 3 + 198
        let started = Instant::now();
        let err = mjcf::from_text(&text, "deep.xml", None, &MjcfSpec::default()).unwrap_err();
        let took = started.elapsed();
        one_line_naming(&err.to_string(), "deep.xml", 201);
        assert!(took < QUICK, "{depth}: {took:?}");
        eprintln!(
            "MJCF {depth} deep ({} bytes): refused in {took:?}",
            text.len()
        );
        let path = dir.join("deep.xml");
        std::fs::write(&path, &text).unwrap();
        let started = Instant::now();
        let err = mjcf::load(&path, "robots/deep.xml", &MjcfSpec::default()).unwrap_err();
        assert!(started.elapsed() < QUICK);
        one_line_naming(&err.to_string(), "robots/deep.xml", 201);
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn many_lines_cost_no_more_than_their_text() {
    // 200 000 sibling elements on their own lines: every element's line is counted from the
    // last one, not from the start (the line of each once cost a pass over the text before it)
    let mut text = String::from("<robot name=\"wide\">\n<link name=\"base\">\n");
    text.push_str(&"<extra/>\n".repeat(200_000));
    text.push_str("</link>\n<link name=\"base\"/>\n</robot>\n");
    let started = Instant::now();
    let err = taskilc_urdf::from_text(&text, "wide.urdf", &spec())
        .unwrap_err()
        .to_string();
    let took = started.elapsed();
    assert!(err.contains("defined twice"), "{err}");
    assert!(took < 4 * QUICK, "{took:?}");
    eprintln!("URDF of 200 000 lines: read in {took:?}");
}
