//! `taskilc inspect`: the kinematics and dynamics at the start posture or a state given.

mod common;

use common::{stderr, taskilc};

#[test]
fn inspect_reports_the_start_posture() {
    let dir = tempfile::tempdir().unwrap();
    let o = taskilc(&["inspect"], dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(j["dof"], 4);
    let q0: Vec<f64> = serde_json::from_value(j["q0_rad"].clone()).unwrap();
    assert!((q0[0] - 21.02f64.to_radians()).abs() < 1e-12);
    let x0: Vec<f64> = serde_json::from_value(j["x0_m"].clone()).unwrap();
    assert!((x0[0] - 0.075).abs() < 1e-5 && (x0[1] - 0.40).abs() < 1e-5);
    let h: Vec<Vec<f64>> = serde_json::from_value(j["mass_matrix"].clone()).unwrap();
    assert!((h[0][0] - 0.2260).abs() < 1e-3 && (h[0][1] - h[1][0]).abs() < 1e-15);
    let jac: Vec<Vec<f64>> = serde_json::from_value(j["jacobian"].clone()).unwrap();
    assert_eq!((jac.len(), jac[0].len()), (2, 4));
    let bias: Vec<f64> = serde_json::from_value(j["bias_torque"].clone()).unwrap();
    assert!(
        bias.iter().all(|b| *b == 0.0),
        "at rest, no gravity: {bias:?}"
    );
    let c: Vec<f64> = serde_json::from_value(j["damping"].clone()).unwrap();
    assert!((c[0] - 0.862).abs() < 1e-3);
    assert_eq!(j["k"], 10.0);
    assert_eq!(j["zeta0"], 0.5);
    assert_eq!(j["zeta1"], 2.0);
    assert_eq!(j["phi"], 8.0);
    assert!((j["phi_bound"].as_f64().unwrap() - 4.0 * 10f64.sqrt()).abs() < 1e-12);
    assert_eq!(j["condition_holds"], true);
}

#[test]
fn inspect_at_a_given_state() {
    let dir = tempfile::tempdir().unwrap();
    let o = taskilc(
        &["inspect", "--q", "0,90,0,0", "--qdot", "1,0,0,0"],
        dir.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let x0: Vec<f64> = serde_json::from_value(j["x0_m"].clone()).unwrap();
    // links 2-4 straight up from the tip of link 1
    assert!((x0[0] - 0.28).abs() < 1e-12 && (x0[1] - (0.28 + 0.095 + 0.09)).abs() < 1e-12);
    let bias: Vec<f64> = serde_json::from_value(j["bias_torque"].clone()).unwrap();
    assert!(
        bias[1].abs() > 1e-3,
        "centrifugal torque on joint 2 expected: {bias:?}"
    );
    let o = taskilc(&["inspect", "--q", "1,2,3"], dir.path());
    assert_eq!(o.status.code(), Some(2));
    assert_eq!(
        stderr(&o).trim_end(),
        "error: <built-in lissajous>: --q = [1, 2, 3]: has 3 entries, the robot has 4 joints"
    );
    let o = taskilc(&["inspect", "--qdot", "0,nan,0,0"], dir.path());
    assert_eq!(o.status.code(), Some(2));
    assert_eq!(
        stderr(&o).trim_end(),
        "error: <built-in lissajous>: --qdot[2] = NaN: must be finite"
    );
    // --qd is --qdot, and a usage error is one line
    let o = taskilc(&["inspect", "--qd", "0,1,0,0"], dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let o = taskilc(&["run", "--trials", "-1"], dir.path());
    assert_eq!(o.status.code(), Some(2));
    assert_eq!(stderr(&o).trim_end().lines().count(), 1, "{}", stderr(&o));
    assert!(
        stderr(&o).contains("invalid value '-1' for '--trials"),
        "{}",
        stderr(&o)
    );
}
