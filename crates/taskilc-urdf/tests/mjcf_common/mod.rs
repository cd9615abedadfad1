//! What the MJCF tests share: reading made-up text, rotations, the test data folder, and
//! an arm to break for the refusals.
#![allow(dead_code)]

use nalgebra::{Matrix3, Rotation3, Vector3};
use taskilc_urdf::mjcf::{MjcfChain, MjcfSpec, MjcfTip, from_text};

/// Reads made-up text as the default spec says (the world body to the only leaf).
pub fn read(xml: &str) -> MjcfChain {
    read_with(xml, &MjcfSpec::default())
}

/// Reads made-up text as `spec` says.
pub fn read_with(xml: &str, spec: &MjcfSpec) -> MjcfChain {
    from_text(xml, "t.xml", None, spec).unwrap_or_else(|e| panic!("{e}"))
}

/// The rotation by `deg` degrees about `axis`.
pub fn rot(axis: Vector3<f64>, deg: f64) -> Matrix3<f64> {
    *Rotation3::from_axis_angle(&nalgebra::Unit::new_normalize(axis), deg.to_radians()).matrix()
}

/// The unit x vector.
pub fn x() -> Vector3<f64> {
    Vector3::x()
}

/// The unit y vector.
pub fn y() -> Vector3<f64> {
    Vector3::y()
}

/// The unit z vector.
pub fn z() -> Vector3<f64> {
    Vector3::z()
}

/// A file of the MJCF test data.
pub fn data(name: &str) -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/mjcf")
        .join(name)
}

/// A two-joint arm: `$A` goes into the upper arm's body, `$F` into the forearm's, `$X` after
/// the worldbody, `$C` into the compiler.
pub fn arm(a: &str, f: &str, x: &str, c: &str) -> String {
    format!(
        r#"<mujoco model="arm">
  <compiler {c}/>
  <worldbody>
    <body name="upper" pos="0 0 0.1">
      <joint name="shoulder" axis="0 0 1"/>
      <geom type="capsule" fromto="0 0 0 0.3 0 0" size="0.03"/>
      {a}
      <body name="fore" pos="0.3 0 0">
        <joint name="elbow" axis="0 0 1"/>
        <geom type="capsule" fromto="0 0 0 0.25 0 0" size="0.025"/>
        <site name="tcp" pos="0.25 0 0"/>
        {f}
      </body>
    </body>
  </worldbody>
  {x}
</mujoco>"#
    )
}

pub fn spec() -> MjcfSpec {
    MjcfSpec {
        tip: MjcfTip::Site("tcp".into()),
        ..MjcfSpec::default()
    }
}

/// Asserts `text` is refused, on one line naming t.xml, with `want` in the message.
pub fn refused_with(text: &str, spec: &MjcfSpec, want: &str) {
    let e = match from_text(text, "t.xml", None, spec) {
        Ok(_) => panic!("loaded, but should be refused with: {want}"),
        Err(e) => e.to_string(),
    };
    assert!(e.starts_with("t.xml: "), "{e}");
    assert!(e.contains(want), "{e}\n  wanted: {want}");
    assert!(!e.contains('\n'), "{e}");
    assert!(e.len() < 600, "{e}");
}

/// [`refused_with`] the arm's spec.
pub fn refused(text: &str, want: &str) {
    refused_with(text, &spec(), want);
}
