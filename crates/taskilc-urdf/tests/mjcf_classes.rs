//! Default classes stored once each (a parent and its own defaults), so that memory is linear
//! in the file however deep the nesting: 190 nested classes with 150 000 sibling classes under
//! the deepest (a 4 MB file, which once took gigabytes) read at once. Alone in its test binary,
//! so that the process's peak memory is its own.

use std::time::{Duration, Instant};
use taskilc_urdf::mjcf::{MjcfSpec, from_text};

/// The process's peak resident memory (bytes), where the system says it.
fn peak_memory() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}

#[test]
fn nested_and_sibling_classes_take_memory_linear_in_the_file() {
    let (depth, siblings) = (190, 150_000);
    let mut xml = String::from("<mujoco><default>");
    for i in 0..depth {
        xml.push_str(&format!(
            "<default class=\"c{i}\"><joint damping=\"{i}\"/><geom size=\"0.1\" density=\"{}\"/><site size=\"0.01\"/><motor gear=\"2\"/>",
            1000 + i
        ));
    }
    for i in 0..siblings {
        xml.push_str(&format!("<default class=\"s{i}\"/>"));
    }
    xml.push_str(&"</default>".repeat(depth));
    let last = depth - 1;
    xml.push_str(&format!(
        "</default><worldbody><body><joint name=\"j\" class=\"s{}\"/><geom class=\"c{last}\"/></body></worldbody><actuator><motor joint=\"j\" class=\"s7\"/></actuator></mujoco>",
        siblings - 1
    ));
    assert!(xml.len() < 5 << 20, "{}", xml.len());
    let start = Instant::now();
    let c = from_text(&xml, "t.xml", None, &MjcfSpec::default()).unwrap_or_else(|e| panic!("{e}"));
    let took = start.elapsed();
    // the innermost class's defaults win: damping 189, a sphere of density 1189
    assert_eq!(c.damping, [last as f64]);
    let r: f64 = 0.1;
    let m = (1000 + last) as f64 * 4.0 / 3.0 * std::f64::consts::PI * r.powi(3);
    assert!((c.robot.links()[0].mass - m).abs() < 1e-12 * m);
    assert!(took < Duration::from_secs(30), "{took:?}");
    if let Some(peak) = peak_memory() {
        assert!(peak < 400 << 20, "peak memory {} MiB", peak >> 20);
    }
}
