//! What the MJCF reader reads, on made-up files with known answers: orientations of every kind,
//! degrees and radians, Euler sequences, default classes, frames, includes, joint anchors,
//! limits, armature and damping, gravity, the base and the tip.

mod mjcf_common;

use approx::assert_relative_eq;
use mjcf_common::{data, read, read_with, rot, x, y, z};
use nalgebra::{Matrix3, Vector3};
use std::f64::consts::{FRAC_PI_2, PI};
use taskilc_urdf::mjcf::{MjcfChain, MjcfSpec, MjcfTip, load};

/// One body under the world with a hinge and a unit sphere of mass 1: its placement `body`
/// (attributes), the compiler's attributes `compiler`.
fn one(body: &str, compiler: &str) -> MjcfChain {
    read(&format!(
        r#"<mujoco><compiler {compiler}/><worldbody><body name="b" {body}>
        <joint name="j"/><geom size="0.1" mass="1"/></body></worldbody></mujoco>"#
    ))
}

fn placed(c: &MjcfChain) -> Matrix3<f64> {
    c.robot.joints()[0].rotation
}

#[test]
fn every_way_to_write_an_orientation_gives_the_rotation_mujoco_gives() {
    let cases: &[(&str, &str, Matrix3<f64>)] = &[
        // quat is w x y z, normalised
        (r#"quat="2 0 0 2""#, "", rot(z(), 90.0)),
        (r#"quat="0 1 0 0""#, "", rot(x(), 180.0)),
        // axisangle: the axis (any length), then the angle in degrees, or radians
        (r#"axisangle="0 0 3 90""#, "", rot(z(), 90.0)),
        (
            r#"axisangle="1 1 0 -30""#,
            "",
            rot(Vector3::new(1.0, 1.0, 0.0), -30.0),
        ),
        (
            r#"axisangle="0 2 0 1.5707963267948966""#,
            r#"angle="radian""#,
            rot(y(), 90.0),
        ),
        // xyaxes: x, then y made orthogonal to x; z = x × y
        (r#"xyaxes="0 1 0 -1 0 0""#, "", rot(z(), 90.0)),
        (r#"xyaxes="0 2 0 -1 5 0""#, "", rot(z(), 90.0)),
        // zaxis: the smallest rotation taking z there; -z is a half turn about x
        (r#"zaxis="1 0 0""#, "", rot(y(), 90.0)),
        (r#"zaxis="0 0 -3""#, "", rot(x(), 180.0)),
        (r#"zaxis="0 1 1""#, "", rot(x(), -45.0)),
        // euler: default sequence xyz, about the moving axes, degrees
        (r#"euler="90 0 0""#, "", rot(x(), 90.0)),
        (
            r#"euler="10 20 30""#,
            "",
            rot(x(), 10.0) * rot(y(), 20.0) * rot(z(), 30.0),
        ),
        (
            r#"euler="0.1 0.2 0.3""#,
            r#"angle="radian""#,
            rot(x(), 0.1f64.to_degrees())
                * rot(y(), 0.2f64.to_degrees())
                * rot(z(), 0.3f64.to_degrees()),
        ),
    ];
    for (attr, compiler, want) in cases {
        let got = placed(&one(attr, compiler));
        assert!(
            (got - want).amax() < 1e-14,
            "{attr} {compiler}: {got} vs {want}"
        );
    }
}

#[test]
fn euler_sequences_turn_about_moving_axes_in_lower_case_and_fixed_axes_in_upper_case() {
    let (a, b, c) = (10.0, 20.0, 30.0);
    let cases: &[(&str, Matrix3<f64>)] = &[
        ("xyz", rot(x(), a) * rot(y(), b) * rot(z(), c)),
        ("XYZ", rot(z(), c) * rot(y(), b) * rot(x(), a)),
        ("zyx", rot(z(), a) * rot(y(), b) * rot(x(), c)),
        ("ZYX", rot(x(), c) * rot(y(), b) * rot(z(), a)),
        ("zxz", rot(z(), a) * rot(x(), b) * rot(z(), c)),
        // mixed: x moving, then Y fixed (premultiplied), then z moving
        ("xYz", rot(y(), b) * rot(x(), a) * rot(z(), c)),
        ("XyZ", rot(z(), c) * rot(x(), a) * rot(y(), b)),
    ];
    for (seq, want) in cases {
        let got = placed(&one(r#"euler="10 20 30""#, &format!("eulerseq=\"{seq}\"")));
        assert!((got - want).amax() < 1e-14, "{seq}: {got} vs {want}");
    }
}

#[test]
fn a_joint_turns_its_body_about_the_line_through_its_anchor() {
    // body at (1, 2, 3) turned 90° about z; the joint's anchor (0.1, 0, 0) and axis (1, 1, 0)
    // in the body's frame; the body's geom at its origin
    let c = read(
        r#"<mujoco><worldbody><body pos="1 2 3" euler="0 0 90">
        <joint name="k" axis="1 1 0" pos="0.1 0 0" range="-90 45"/><geom size="0.1" mass="1"/>
        </body></worldbody></mujoco>"#,
    );
    let j = &c.robot.joints()[0];
    assert!((j.origin - Vector3::new(1.0, 2.1, 3.0)).amax() < 1e-15);
    assert!((j.rotation - rot(z(), 90.0)).amax() < 1e-15);
    let s = 0.5f64.sqrt();
    assert!((j.axis.into_inner() - Vector3::new(s, s, 0.0)).amax() < 1e-15);
    // the link frame is at the anchor: the geom's centre is -anchor in it
    assert!((c.robot.links()[0].com - Vector3::new(-0.1, 0.0, 0.0)).amax() < 1e-15);
    // a range in degrees, in radians
    let (lo, hi) = c.limits[0].position.unwrap();
    assert_relative_eq!(lo, -FRAC_PI_2, epsilon = 1e-15);
    assert_relative_eq!(hi, PI / 4.0, epsilon = 1e-15);
    assert_eq!(c.joint_names, ["k"]);
    // unnamed, the body is named by its place
    assert_eq!(c.body_names, ["worldbody/body[0]"]);
}

#[test]
fn an_element_takes_its_class_else_the_nearest_childclass_else_main() {
    // main: damping 1, armature 7; A (under main): armature 2; B (under main): damping 5
    let c = read(
        r#"<mujoco>
  <default>
    <joint damping="1" armature="7"/>
    <default class="A"><joint armature="2"/></default>
    <default class="B"><joint damping="5"/></default>
  </default>
  <worldbody>
    <body name="b1" childclass="B"><joint name="a_in_b" class="A"/><geom size="0.1"/>
      <body name="b2"><joint name="b"/><geom size="0.1"/>
        <frame childclass="A"><body name="b3"><joint name="a"/><geom size="0.1"/>
          <body name="b4" childclass="main"><joint name="main"/><geom size="0.1"/></body>
        </body></frame>
      </body>
    </body>
  </worldbody>
</mujoco>"#,
    );
    assert_eq!(c.joint_names, ["a_in_b", "b", "a", "main"]);
    // a class replaces the childclass entirely: A has main's damping, not B's
    assert_eq!(c.damping, [1.0, 5.0, 1.0, 1.0]);
    assert_eq!(c.armature, [2.0, 7.0, 2.0, 7.0]);
    // a frame's class, as MuJoCo reads it, is the class of what it holds (its childclass
    // first)
    let framed = read(
        r#"<mujoco><default><default class="A"><joint damping="3"/></default>
        <default class="B"><joint damping="4"/></default></default>
  <worldbody><body><frame class="A"><joint/></frame><geom size="0.1"/>
    <body><frame class="A" childclass="B"><joint/></frame><geom size="0.1"/></body>
  </body></worldbody></mujoco>"#,
    );
    assert_eq!(framed.damping, [3.0, 4.0]);
}

#[test]
fn a_class_is_a_copy_of_its_parent_and_a_list_given_in_part_keeps_the_rest() {
    let c = read(
        r#"<mujoco>
  <default>
    <geom type="box" size="0.1 0.2 0.3" density="100"/>
    <default class="thin"><geom size="0.05"/></default>
  </default>
  <worldbody><body><joint/><geom class="thin"/></body></worldbody>
</mujoco>"#,
    );
    // a box 0.05 × 0.2 × 0.3 (half sizes) of density 100
    let (a, b, h) = (0.05, 0.2, 0.3);
    let m = 100.0 * 8.0 * a * b * h;
    let l = &c.robot.links()[0];
    assert_relative_eq!(l.mass, m, max_relative = 1e-15);
    let want = Matrix3::from_diagonal(&Vector3::new(b * b + h * h, a * a + h * h, a * a + b * b))
        * (m / 3.0);
    assert!((l.inertia - want).amax() < 1e-15, "{}", l.inertia);
}

#[test]
fn a_frame_places_the_bodies_joints_geoms_and_sites_it_holds() {
    // framed.xml: under a hinged root body at the world's origin (its frame the world's at
    // q = 0), a frame at (1, 0, 0) turned Rz(90) holds a body at (0, 1, 0) in it; in the body,
    // a frame at (0, 0, 0.5) turned Rx(90) holds its joint, geom and site
    let tip = MjcfSpec {
        tip: MjcfTip::Site("s".into()),
        ..MjcfSpec::default()
    };
    let c = load(&data("framed.xml"), "framed.xml", &tip).unwrap();
    assert_eq!(c.joint_names, ["r", "j"]);
    // the body sits at (1, 0, 0) + Rz(90)(0, 1, 0) = (0, 0, 0), turned Rz(90): the joint frame's
    // rotation (the inner frame turns only what it holds)
    let j = &c.robot.joints()[1];
    assert!((j.rotation - rot(z(), 90.0)).amax() < 1e-15);
    // the anchor in the body: the inner frame's origin (0, 0, 0.5) plus Rx(90)(0.1, 0, 0)
    assert!((j.origin - rot(z(), 90.0) * Vector3::new(0.1, 0.0, 0.5)).amax() < 1e-15);
    // the axis: the inner frame's z, Rx(90) z = -y
    assert!((j.axis.into_inner() + y()).amax() < 1e-15);
    // the geom at (0, 0, 0.5) + Rx(90)(0, 0.2, 0) = (0, 0, 0.7) in the body, less the anchor
    let com = c.robot.links()[1].com;
    assert!((com - Vector3::new(-0.1, 0.0, 0.2)).amax() < 1e-15, "{com}");
    // the site at (0.3, 0, 0.5) in the body
    let t = *c.robot.tool();
    assert!((t - Vector3::new(0.2, 0.0, 0.0)).amax() < 1e-15, "{t}");
    assert_eq!(c.tip, "s");
}

#[test]
fn the_features_file_reads_its_includes_classes_actuators_and_warnings() {
    let spec = MjcfSpec {
        tip: MjcfTip::Site("tcp".into()),
        ..MjcfSpec::default()
    };
    let c = load(&data("features.xml"), "features.xml", &spec).unwrap();
    assert_eq!(c.robot.name, "features");
    assert_eq!(c.joint_names, ["shoulder", "elbow", "wrist"]);
    assert_eq!(c.body_names, ["upper", "fore", "wrist"]);
    // joints' armature (class big 0.2, small 0.05, big 0.2) plus their actuators' times gear²:
    // the motor none (main), the position class small's 0.003 × 5², the general 0.001 × 3²
    let want = [0.2, 0.05 + 0.003 * 25.0, 0.2 + 0.001 * 9.0];
    for (a, w) in c.armature.iter().zip(want) {
        assert_relative_eq!(*a, w, max_relative = 1e-15);
    }
    assert_eq!(c.robot.armature(), c.armature.as_slice());
    assert_eq!(c.damping, [0.3, 0.1, 0.02]);
    assert_eq!(c.robot.joint_damping(), c.damping.as_slice());
    // gravity as the file gives it
    assert_eq!(c.gravity, Vector3::new(0.3, -0.4, -9.6));
    // the class big's friction loss is not modelled: one warning per joint that has it; and
    // one naming the joints off the chain the robot carries, held where the file draws them
    assert_eq!(c.warnings.len(), 3, "{:?}", c.warnings);
    assert!(
        c.warnings[0].starts_with("features.xml: joint \"shoulder\": frictionloss 0.1 is ignored")
    );
    assert!(
        c.warnings[2].starts_with("features.xml: joints \"side_slide\", body \"side_ball\"/joint[0], \"finger\" off the chain are held at their reference pose (qpos0"),
        "{}",
        c.warnings[2]
    );
    // the range in degrees
    let (lo, hi) = c.limits[0].position.unwrap();
    assert_relative_eq!(lo, -100f64.to_radians(), max_relative = 1e-15);
    assert_relative_eq!(hi, 120f64.to_radians(), max_relative = 1e-15);
    assert_eq!(c.limits[2].position, None);
    // ignored: no armature and no damping
    let bare = MjcfSpec {
        armature: false,
        damping: false,
        ..spec.clone()
    };
    let b = load(&data("features.xml"), "features.xml", &bare).unwrap();
    assert_eq!(b.armature, [0.0; 3]);
    assert_eq!(b.robot.joint_damping(), [0.0; 3]);
    assert_eq!(b.robot.links(), c.robot.links());
    // the hand's finger joint is off the chain (the tip is the palm's site): held at zero
    assert!(!c.joint_names.contains(&"finger".to_string()));
}

#[test]
fn limits_follow_mujocos_autolimits_and_the_actuator_force_range_gives_the_effort() {
    let c = read(
        r#"<mujoco><compiler angle="radian"/><worldbody>
  <body><joint name="a" range="-1 2" actuatorfrcrange="-5 5"/><geom size="0.1"/>
  <body><joint name="b" range="-1 2" limited="false" actuatorfrcrange="-3 4"/><geom size="0.1"/>
  <body><joint name="c" range="1 0"/><geom size="0.1"/>
  <body><joint name="d" limited="true" range="-0.5 0.5" actuatorfrcrange="1 2"/><geom size="0.1"/>
  </body></body></body></body></worldbody></mujoco>"#,
    );
    assert_eq!(c.limits[0].position, Some((-1.0, 2.0)));
    assert_eq!(c.limits[0].effort, Some(5.0));
    assert_eq!(c.limits[0].velocity, None);
    assert_eq!(c.limits[1].position, None);
    assert_eq!(c.limits[1].effort, Some(3.0)); // the smaller bound, with a warning
    // "auto" with range[0] >= range[1]: not limited (as MuJoCo)
    assert_eq!(c.limits[2].position, None);
    assert_eq!(c.limits[3].position, Some((-0.5, 0.5)));
    assert_eq!(c.limits[3].effort, None); // a range not holding zero: a warning
    assert_eq!(c.warnings.len(), 2, "{:?}", c.warnings);
}

#[test]
fn gravity_is_the_files_in_the_base_bodys_frame_unless_given() {
    let xml = r#"<mujoco><option gravity="1 0 -9"/><worldbody>
  <body name="base" euler="0 0 90"><body name="arm"><joint/><geom size="0.1"/></body></body>
</worldbody></mujoco>"#;
    assert_eq!(read(xml).gravity, Vector3::new(1.0, 0.0, -9.0));
    assert_eq!(read(xml).robot.gravity(), &Vector3::new(1.0, 0.0, -9.0));
    let based = MjcfSpec {
        base_body: Some("base".into()),
        ..MjcfSpec::default()
    };
    let g = read_with(xml, &based).gravity;
    assert!((g - Vector3::new(0.0, -1.0, -9.0)).amax() < 1e-15, "{g}");
    assert_eq!(read_with(xml, &based).base_body, "base");
    let given = MjcfSpec {
        gravity: Some(Vector3::new(0.0, 0.0, -1.0)),
        ..based
    };
    assert_eq!(read_with(xml, &given).gravity, Vector3::new(0.0, 0.0, -1.0));
    // MuJoCo's flags: gravity disabled is none; the damper disabled, no damping
    let off = read(
        r#"<mujoco><option gravity="0 0 -5"><flag gravity="disable" damper="disable"/></option>
        <worldbody><body><joint damping="2"/><geom size="0.1"/></body></worldbody></mujoco>"#,
    );
    assert_eq!(off.gravity, Vector3::zeros());
    assert_eq!(off.damping, [0.0]);
    // no option: MuJoCo's default
    let plain =
        read("<mujoco><worldbody><body><joint/><geom size=\"0.1\"/></body></worldbody></mujoco>");
    assert_eq!(plain.gravity, Vector3::new(0.0, 0.0, -9.81));
    assert_eq!(plain.robot.name, "mjcf");
}

#[test]
fn the_tool_point_is_in_the_tip_bodys_or_sites_frame() {
    let xml = r#"<mujoco><worldbody><body><joint pos="0.5 0 0"/><geom size="0.1"/>
      <site name="s" pos="0 0 1" euler="0 90 0"/><site name="f" type="capsule" fromto="0 0 0 1 0 0" size="0.01"/>
    </body></worldbody></mujoco>"#;
    let tool = Vector3::new(0.1, 0.2, 0.3);
    let at = |tip: MjcfTip| {
        *read_with(
            xml,
            &MjcfSpec {
                tip,
                tool,
                ..MjcfSpec::default()
            },
        )
        .robot
        .tool()
    };
    let anchor = Vector3::new(0.5, 0.0, 0.0);
    assert!((at(MjcfTip::Default) - (tool - anchor)).amax() < 1e-15);
    let s = Vector3::new(0.0, 0.0, 1.0) + rot(y(), 90.0) * tool - anchor;
    assert!((at(MjcfTip::Site("s".into())) - s).amax() < 1e-15);
    // a site by fromto: at the middle, its z along from - to
    let f = Vector3::new(0.5, 0.0, 0.0) + rot(y(), -90.0) * tool - anchor;
    assert!((at(MjcfTip::Site("f".into())) - f).amax() < 1e-15);
}

#[test]
fn a_mocap_base_carries_the_chain() {
    let xml = r#"<mujoco><worldbody><body name="m" mocap="true" pos="0 0 1" euler="0 0 90">
      <body><joint axis="1 0 0"/><geom size="0.1" pos="0 0 -0.2"/></body>
    </body></worldbody></mujoco>"#;
    let spec = MjcfSpec {
        base_body: Some("m".into()),
        ..MjcfSpec::default()
    };
    let c = read_with(xml, &spec);
    assert_eq!(c.base_body, "m");
    // gravity in the mocap body's frame (turned 90° about z: the same)
    assert!((c.gravity - Vector3::new(0.0, 0.0, -9.81)).amax() < 1e-15);
    assert!(c.robot.joints()[0].origin.amax() < 1e-15);
    // with the world as the base, the mocap body is fixed to it
    let w = read(xml);
    assert!((w.robot.joints()[0].origin - Vector3::new(0.0, 0.0, 1.0)).amax() < 1e-15);
    assert!((w.robot.joints()[0].rotation - rot(z(), 90.0)).amax() < 1e-15);
}

#[test]
fn deep_but_allowed_nesting_reads() {
    // 150 fixed bodies deep, a hinge at the bottom
    let mut xml = String::from("<mujoco><worldbody>");
    for _ in 0..150 {
        xml.push_str("<body pos=\"0 0 0.01\"><geom size=\"0.01\"/>");
    }
    xml.push_str("<body><joint/><geom size=\"0.1\"/></body>");
    for _ in 0..150 {
        xml.push_str("</body>");
    }
    xml.push_str("</worldbody></mujoco>");
    let c = read(&xml);
    assert!((c.robot.joints()[0].origin - Vector3::new(0.0, 0.0, 1.5)).amax() < 1e-12);
}

#[test]
fn a_deep_side_subtree_reads() {
    // a moving body carrying a subtree 190 bodies deep (near the nesting limit)
    let mut xml = String::from("<mujoco><worldbody><body><joint/><site name=\"s\"/>");
    for _ in 0..190 {
        xml.push_str("<body pos=\"0 0 0.01\"><geom size=\"0.01\" mass=\"0.01\"/>");
    }
    for _ in 0..191 {
        xml.push_str("</body>");
    }
    xml.push_str("</worldbody></mujoco>");
    let spec = MjcfSpec {
        tip: MjcfTip::Site("s".into()),
        ..MjcfSpec::default()
    };
    let c = read_with(&xml, &spec);
    assert_relative_eq!(c.robot.links()[0].mass, 1.9, max_relative = 1e-12);
}

#[test]
fn a_later_top_level_default_is_not_in_the_classes_made_before_it() {
    // MuJoCo 4.2 (probed): class "a" is a copy of "main" when made, so the damping a second
    // top-level <default> gives "main" reaches the second joint but not the first
    let c = read(
        r#"<mujoco><default><default class="a"><geom size="0.1"/></default></default>
  <default><joint damping="1"/></default>
  <worldbody><body><joint class="a"/><geom class="a"/>
    <body><joint/><geom size="0.1"/></body></body></worldbody></mujoco>"#,
    );
    assert_eq!(c.damping, [0.0, 1.0]);
}

#[test]
fn joints_off_the_chain_are_named_in_a_warning() {
    let xml = r#"<mujoco><worldbody>
  <body name="upper"><joint name="j1"/><geom size="0.1"/>
    <body name="side"><joint name="j3"/><geom size="0.1"/></body>
    <body name="fore"><joint name="j2"/><geom size="0.1"/>
      <body name="hand"><joint name="j5"/><geom size="0.1"/>
        <body><joint/><geom size="0.1"/></body></body></body></body>
  <body name="other"><joint name="j9"/><geom size="0.1"/></body>
</worldbody></mujoco>"#;
    let tip = |t: &str| MjcfSpec {
        tip: MjcfTip::Body(t.into()),
        ..MjcfSpec::default()
    };
    // the tip above the leaves, and a side subtree with a joint: the robot carries them rigid
    // (j9 is beside the chain, on the fixed world: not carried, not named)
    let c = read_with(xml, &tip("fore"));
    assert_eq!(c.joint_names, ["j1", "j2"]);
    assert_eq!(
        c.warnings,
        [
            "t.xml: joints \"j3\", \"j5\", body \"hand\"/body[0]/joint[0] off the chain are held at their reference pose (qpos0, as the file draws them): the bodies they move ride rigidly on the moving body above"
        ]
    );
    let c = read_with(xml, &tip("side"));
    assert_eq!(c.joint_names, ["j1", "j3"]);
    assert!(
        c.warnings[0].starts_with("t.xml: joints \"j2\", \"j5\", body"),
        "{:?}",
        c.warnings
    );
    // one joint
    let one = read_with(
        r#"<mujoco><worldbody><body><joint/><geom size="0.1"/>
  <body name="tip"><geom size="0.1"/><body><joint name="last"/><geom size="0.1"/></body></body>
  </body></worldbody></mujoco>"#,
        &tip("tip"),
    );
    assert_eq!(
        one.warnings,
        [
            "t.xml: joint \"last\" off the chain is held at its reference pose (qpos0, as the file draws them): the bodies they move ride rigidly on the moving body above"
        ]
    );
    // the whole tree on the chain: no warning
    assert!(
        read_with(
            xml,
            &MjcfSpec {
                base_body: Some("hand".into()),
                ..MjcfSpec::default()
            }
        )
        .warnings
        .is_empty()
    );
}
