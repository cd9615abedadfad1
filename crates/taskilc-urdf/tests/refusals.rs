//! What a URDF file may hold and what it may not: every refusal one line, naming the file, the
//! element and the value; what real files carry loads.

use nalgebra::Vector3;
use taskilc_urdf::{ChainSpec, from_text};

/// A two-joint arm; `$J2` is the second joint's element body, `$L2` the second link's.
fn arm(j2: &str, l2: &str, extra: &str) -> String {
    format!(
        r#"<?xml version="1.0"?>
<robot name="arm">
  <link name="base"/>
  <joint name="shoulder" type="revolute">
    <parent link="base"/><child link="upper"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="10" velocity="2"/>
  </joint>
  <link name="upper">
    <inertial><origin xyz="0.1 0 0"/><mass value="1"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.004" iyz="0" izz="0.004"/></inertial>
  </link>
  <joint name="elbow" {j2}
  </joint>
  <link name="fore">{l2}</link>
  {extra}
</robot>"#
    )
}

const J2: &str = r#"type="revolute">
    <parent link="upper"/><child link="fore"/>
    <origin xyz="0.2 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2" upper="2" effort="5" velocity="2"/>"#;
const L2: &str = r#"<inertial><origin xyz="0.1 0 0"/><mass value="0.5"/>
      <inertia ixx="0.0005" ixy="0" ixz="0" iyy="0.002" iyz="0" izz="0.002"/></inertial>"#;

fn spec() -> ChainSpec {
    ChainSpec {
        base_link: None,
        tip_link: None,
        tool: Vector3::zeros(),
        gravity: Vector3::new(0.0, 0.0, -9.81),
        inertia: taskilc_urdf::InertiaCheck::Warn,
    }
}

/// A one-joint arm whose moving link has principal moments (1, 1, 2 + excess) × 1e-3 kg m²,
/// turned off its axes so the tensor is full.
fn lopsided(excess: f64) -> String {
    let (a, c) = (1e-3, (2.0 + excess) * 1e-3);
    // Rx(90°) swaps y and z: ixx = a, iyy = c, izz = a
    format!(
        r#"<robot name="r"><link name="base"/>
      <joint name="j" type="revolute"><parent link="base"/><child link="arm"/><axis xyz="0 0 1"/>
        <limit lower="-1" upper="1" effort="5" velocity="2"/></joint>
      <link name="arm"><inertial><origin xyz="0.1 0 0" rpy="1.5707963267948966 0 0"/><mass value="1"/>
        <inertia ixx="{a}" ixy="0" ixz="0" iyy="{a}" iyz="0" izz="{c}"/></inertial></link></robot>"#
    )
}

#[test]
fn an_inertia_a_little_outside_the_triangle_inequality_is_mended_with_a_warning() {
    // 0.2 % over, as example-robot-data's romeo: loaded, the largest moment lowered to the sum
    // of the other two, a warning naming the joint, the link and the margin
    let chain = from_text(&lopsided(0.004), "arm.urdf", &spec()).unwrap();
    assert_eq!(chain.warnings.len(), 1, "{:?}", chain.warnings);
    let w = &chain.warnings[0];
    for part in ["arm.urdf", "\"j\"", "\"arm\"", "0.200 %", "strict"] {
        assert!(w.contains(part), "{part} not in {w}");
    }
    let eig = nalgebra::SymmetricEigen::new(chain.robot.links()[0].inertia).eigenvalues;
    let (mut v, n) = (eig.as_slice().to_vec(), 3);
    v.sort_by(f64::total_cmp);
    assert_eq!(v.len(), n);
    assert!((v[2] - (v[0] + v[1])).abs() < 1e-15, "{v:?}");
    assert!(
        (v[0] - 1e-3).abs() < 1e-15 && (v[1] - 1e-3).abs() < 1e-15,
        "{v:?}"
    );
    // a physical tensor: no warning
    assert!(
        from_text(&lopsided(0.0), "arm.urdf", &spec())
            .unwrap()
            .warnings
            .is_empty()
    );
    // strict: refused, naming the margin and the way to allow it
    let strict = ChainSpec {
        inertia: taskilc_urdf::InertiaCheck::Strict,
        ..spec()
    };
    let e = from_text(&lopsided(0.004), "arm.urdf", &strict)
        .unwrap_err()
        .to_string();
    assert!(e.contains("0.200 %") && e.contains("\"warn\""), "{e}");
    // 4.8 % over: refused either way
    let e = from_text(&lopsided(0.1), "arm.urdf", &spec())
        .unwrap_err()
        .to_string();
    assert!(e.contains("4.762 %") && e.contains("beyond the 1 %"), "{e}");
}

fn refused(text: &str, want: &str) {
    let e = from_text(text, "arm.urdf", &spec())
        .unwrap_err()
        .to_string();
    assert!(e.starts_with("arm.urdf: "), "{e}");
    assert!(e.contains(want), "{e}\n  wanted: {want}");
    assert!(!e.contains('\n'), "{e}");
}

#[test]
fn the_arm_loads_with_its_limits() {
    let chain = from_text(&arm(J2, L2, ""), "arm.urdf", &spec()).unwrap();
    assert_eq!(chain.robot.dof(), 2);
    assert_eq!(
        (chain.base_link.as_str(), chain.tip_link.as_str()),
        ("base", "fore")
    );
    assert_eq!(chain.limits[1].position, Some((-2.0, 2.0)));
    assert_eq!(chain.limits[1].effort, Some(5.0));
    assert_eq!(chain.limits[1].velocity, Some(2.0));
}

#[test]
fn what_real_files_carry_loads() {
    // a slender rod (no moment about its own axis), a massless frame on a fixed joint, a mesh
    // by package:// path, a limit on a continuous joint, an axis of any length, a zero axis on a
    // fixed joint, a mimic joint off the chain
    let rod = r#"<inertial><origin xyz="0.1 0 0"/><mass value="0.5"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0.002" iyz="0" izz="0.002"/></inertial>
      <visual><geometry><mesh filename="package://arm_description/meshes/fore.stl"/></geometry></visual>"#;
    let j2 = r#"type="continuous">
    <parent link="upper"/><child link="fore"/>
    <origin xyz="0.2 0 0" rpy="0 0 0.3"/><axis xyz="0 0 7"/>
    <limit lower="-2" upper="2" effort="5" velocity="2"/>"#;
    let extra = r#"<joint name="flange" type="fixed"><parent link="fore"/><child link="tcp"/>
    <origin xyz="0.2 0 0"/><axis xyz="0 0 0"/></joint>
  <link name="tcp"/>
  <joint name="finger" type="revolute"><parent link="upper"/><child link="finger"/>
    <axis xyz="1 0 0"/><limit lower="0" upper="1" effort="1" velocity="1"/>
    <mimic joint="shoulder" multiplier="2"/></joint>
  <link name="finger"><inertial><mass value="0.01"/>
    <inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/></inertial></link>"#;
    let spec = ChainSpec {
        tip_link: Some("tcp".into()),
        ..spec()
    };
    let chain = from_text(&arm(j2, rod, extra), "arm.urdf", &spec).unwrap();
    assert_eq!(chain.joint_names, ["shoulder", "elbow"]);
    assert_eq!(chain.limits[1].position, None);
    assert!((chain.robot.joints()[1].axis.into_inner() - Vector3::z()).amax() < 1e-15);
    // the finger (held at zero) rides on the upper arm
    assert!((chain.robot.links()[0].mass - 1.01).abs() < 1e-15);
}

#[test]
fn every_malformed_chain_is_refused_with_its_element() {
    refused(
        "<robot name=\"x\"><link name=\"a\">",
        "not well-formed XML: <link> at line 1 is never closed",
    );
    refused("this is not xml", "not a readable URDF file");
    refused(
        &arm(&J2.replace("xyz=\"0 0 1\"", "xyz=\"0 0 0\""), L2, ""),
        "joint \"elbow\" = 0 0 0: a movable joint needs a non-zero axis",
    );
    refused(
        &arm(&J2.replace("revolute", "prismatic"), L2, ""),
        "joint \"elbow\" = prismatic: only revolute, continuous and fixed joints can be on the chain",
    );
    refused(
        &arm(&J2.replace("revolute", "floating"), L2, ""),
        "joint \"elbow\" = floating",
    );
    refused(
        &arm(&format!("{J2}<mimic joint=\"shoulder\"/>"), L2, ""),
        "joint \"elbow\" = shoulder: mimics another joint",
    );
    refused(
        &arm(J2, &L2.replace("0.5", "-0.5"), ""),
        "link \"fore\" = -0.5: mass must be finite and not negative",
    );
    refused(
        &arm(J2, "", ""),
        "joint \"elbow\": the body it moves (link \"fore\" and what is fixed to it) has mass 0",
    );
    refused(
        &arm(
            J2,
            &L2.replace(
                "iyy=\"0.002\" iyz=\"0\" izz=\"0.002\"",
                "iyy=\"0.002\" iyz=\"0\" izz=\"0.01\"",
            ),
            "",
        ),
        "joint \"elbow\": the body it moves (link \"fore\" and what is fixed to it): its inertia breaks the triangle inequality",
    );
    refused(
        &arm(J2, &L2.replace("ixx=\"0.0005\"", "ixx=\"-0.0005\""), ""),
        "inertia tensor has a negative eigenvalue",
    );
    refused(
        &arm(J2, L2, "<link name=\"stray\"/>"),
        "has 2 root links (\"base\", \"stray\")",
    );
    refused(
        &arm(
            J2,
            L2,
            "<joint name=\"j\" type=\"fixed\"><parent link=\"upper\"/><child link=\"nowhere\"/></joint>",
        ),
        "joint \"j\" = nowhere: names a link the file does not define",
    );
    refused(
        &arm(
            J2,
            L2,
            "<joint name=\"tool\" type=\"fixed\"><parent link=\"upper\"/><child link=\"tool\"/></joint><link name=\"tool\"/>",
        ),
        "robot.tip_link: is needed: the file has 2 leaf links (\"fore\", \"tool\")",
    );
    refused(
        &arm(
            &J2.replace("lower=\"-2\" upper=\"2\"", "lower=\"2\" upper=\"-2\""),
            L2,
            "",
        ),
        "joint \"elbow\" = lower 2 upper -2: the limit's lower bound is above its upper bound",
    );
    refused(
        &arm(
            &J2.replace("<axis xyz=\"0 0 1\"/>", "<axis xyz=\"0 nan 1\"/>"),
            L2,
            "",
        ),
        "joint \"elbow\"",
    );
    refused(
        &arm(
            J2,
            L2,
            "<joint name=\"elbow\" type=\"fixed\"><parent link=\"fore\"/><child link=\"x\"/></joint><link name=\"x\"/>",
        ),
        "joint \"elbow\": is defined twice",
    );
    // a loop off the chain, below an explicit base
    let looped = r#"<robot name="loop"><link name="B"/><link name="T"><inertial><mass value="1"/>
      <inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link><link name="A"/>
      <joint name="bt" type="revolute"><parent link="B"/><child link="T"/><axis xyz="0 0 1"/></joint>
      <joint name="ba" type="fixed"><parent link="B"/><child link="A"/></joint>
      <joint name="ab" type="fixed"><parent link="A"/><child link="B"/></joint></robot>"#;
    let spec = ChainSpec {
        base_link: Some("B".into()),
        tip_link: Some("T".into()),
        ..spec()
    };
    let e = from_text(looped, "arm.urdf", &spec)
        .unwrap_err()
        .to_string();
    assert!(e.contains("lies on a loop of joints"), "{e}");
    refused(
        "<robot name=\"x\">\n<link name=\"a\">\n</robot>",
        "not well-formed XML at line 3",
    );
    refused(
        "<robot name=\"x\">\n  <link name=\"a\">",
        "not well-formed XML: <link> at line 2 is never closed",
    );
}

#[test]
fn a_malformed_number_or_a_missing_part_names_its_link_or_joint_and_line() {
    refused(
        &arm(
            J2,
            &L2.replace("<mass value=\"0.5\"/>", "<mass value=\"four\"/>"),
            "",
        ),
        "arm.urdf: link \"fore\" = <mass value=\"four\">: value must be a number (line ",
    );
    refused(
        &arm(&J2.replace("xyz=\"0.2 0 0\"", "xyz=\"0.2 abc 0\""), L2, ""),
        "joint \"elbow\" = <origin xyz=\"0.2 abc 0\">: xyz must be 3 numbers",
    );
    refused(
        &arm(&J2.replace("xyz=\"0.2 0 0\"", "xyz=\"0.2 0\""), L2, ""),
        "xyz must be 3 numbers",
    );
    refused(
        &arm(J2, &L2.replace("<mass value=\"0.5\"/>", ""), ""),
        "link \"fore\": <inertial> at line ",
    );
    refused(
        &arm(&J2.replace("<parent link=\"upper\"/>", ""), L2, ""),
        "joint \"elbow\": <joint> at line ",
    );
    refused(
        &arm(&J2.replace("type=\"revolute\"", ""), L2, ""),
        "joint \"elbow\": has no type attribute",
    );
    // a transmission's <joint> is not the robot's
    let extra = "<transmission name=\"t\"><joint name=\"elbow\"><hardwareInterface>E</hardwareInterface></joint></transmission>";
    assert!(from_text(&arm(J2, L2, extra), "arm.urdf", &spec()).is_ok());
}

#[test]
fn appearance_is_never_read() {
    // urdfdom allows a texture without a file; the dynamics never look at materials
    let l2 = format!(
        "{L2}<visual><geometry><box size=\"1 1 1\"/></geometry><material name=\"m\"><texture/></material></visual><collision><geometry><mesh filename=\"package://x/y.dae\"/></geometry></collision>"
    );
    let extra = "<material name=\"grey\"><color rgba=\"0.5 0.5 0.5 1\"/><texture/></material>";
    let with = from_text(&arm(J2, &l2, extra), "arm.urdf", &spec()).unwrap();
    let without = from_text(&arm(J2, L2, ""), "arm.urdf", &spec()).unwrap();
    assert_eq!(with.robot.links(), without.robot.links());
}

#[test]
fn a_negative_effort_is_refused() {
    refused(
        &arm(&J2.replace("effort=\"5\"", "effort=\"-5\""), L2, ""),
        "joint \"elbow\" = effort -5: the limit's effort must not be negative",
    );
}
