//! Actuators as MuJoCo 4.2 compiles them: the transmission target it takes (of several, the
//! last of joint, jointinparent, tendon, cranksite, site, body), a target that is missing or
//! names nothing refused, and the torque the actuators can apply bounding the joints' effort
//! (each one's force clamped to forcerange, a motor's control to ctrlrange, times the gear,
//! summed, then clamped to the joint's actuatorfrcrange), each checked against MuJoCo's
//! qfrc_actuator at saturated controls.

mod mjcf_common;

use mjcf_common::{arm, refused, spec};
use taskilc_urdf::mjcf::{MjcfChain, from_text};

/// The arm with `actuators` in its `<actuator>`, `elbow` added to the elbow joint and `x`
/// after the worldbody.
fn driven(elbow: &str, actuators: &str, x: &str) -> String {
    arm("", "", &format!("<actuator>{actuators}</actuator>{x}"), "")
        .replace("name=\"elbow\"", &format!("name=\"elbow\" {elbow}"))
}

fn read(elbow: &str, actuators: &str) -> MjcfChain {
    from_text(&driven(elbow, actuators, ""), "t.xml", None, &spec())
        .unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn the_target_is_the_last_of_the_target_attributes_as_mujoco_takes_it() {
    // jointinparent after joint: MuJoCo drives the elbow (trnid 1), not the shoulder
    let c = read(
        "",
        "<motor joint=\"shoulder\" jointinparent=\"elbow\" armature=\"1\"/>",
    );
    assert_eq!(c.armature, [0.0, 1.0]);
    assert!(
        c.warnings.iter().any(|w| w.contains(
            "actuator/motor[0]: joint, jointinparent are given (line 16): MuJoCo 4.2 takes the last of joint, jointinparent, tendon, cranksite, site, body, here jointinparent=\"elbow\", and ignores the others"
        )),
        "{:?}",
        c.warnings
    );
    // site after joint: a site transmission (MuJoCo: trntype site), so the armature is not
    // the joint's, and moving the chain through a site with it is refused
    refused(
        &driven(
            "",
            "<motor joint=\"elbow\" site=\"tcp\" armature=\"1\"/>",
            "",
        ),
        "actuator/motor[0]: an actuator with armature or damping that moves the chain through a site",
    );
    // the ignored attribute may name nothing (MuJoCo: a tendon transmission, no error)
    let tendon = "<tendon><fixed name=\"t\"><joint joint=\"other\" coef=\"1\"/></fixed></tendon>";
    let text = driven(
        "",
        "<motor joint=\"nope\" tendon=\"t\" gear=\"2\" armature=\"1\"/>",
        tendon,
    )
    .replace(
        "<worldbody>",
        "<worldbody><body><joint name=\"other\"/><geom size=\"0.1\"/></body>",
    );
    let c = from_text(&text, "t.xml", None, &spec()).unwrap();
    assert_eq!(c.armature, [0.0, 0.0]);
}

#[test]
fn a_target_missing_or_naming_nothing_is_refused_as_mujoco_refuses_it() {
    let cases = [
        (
            "<motor name=\"m\" joint=\"nope\"/>",
            "motor \"m\" = joint=\"nope\": the file has no joint \"nope\": an actuator's transmission target must exist (MuJoCo refuses it) (line 16)",
        ),
        (
            "<motor jointinparent=\"nope\"/>",
            "actuator/motor[0] = jointinparent=\"nope\": the file has no joint \"nope\"",
        ),
        (
            "<position site=\"nope\"/>",
            "actuator/position[0] = site=\"nope\": the file has no site \"nope\"",
        ),
        (
            "<motor tendon=\"nope\"/>",
            "actuator/motor[0] = tendon=\"nope\": the file has no tendon \"nope\"",
        ),
        (
            "<general body=\"nope\"/>",
            "actuator/general[0] = body=\"nope\": the file has no body \"nope\"",
        ),
        // the last given wins: an empty one is a missing target
        (
            "<motor joint=\"elbow\" site=\"\"/>",
            "actuator/motor[0] = site=\"\": the transmission target is empty (MuJoCo refuses it as missing)",
        ),
        (
            "<motor/>",
            "actuator/motor[0]: an actuator needs a transmission target, one of joint, jointinparent, tendon, cranksite, site (MuJoCo refuses it)",
        ),
        (
            "<motor slidersite=\"tcp\"/>",
            "an actuator needs a transmission target",
        ),
        // what MuJoCo's schema has not for the actuator
        (
            "<motor body=\"upper\"/>",
            "actuator/motor[0] = body=\"upper\": unknown attribute body of <motor> (MuJoCo refuses it)",
        ),
        (
            "<adhesion joint=\"elbow\" ctrlrange=\"0 1\"/>",
            "unknown attribute joint of <adhesion>",
        ),
        (
            "<muscle site=\"tcp\"/>",
            "unknown attribute site of <muscle>",
        ),
        // slider-cranks and reference sites
        (
            "<motor cranksite=\"tcp\"/>",
            "actuator/motor[0] = cranksite=\"tcp\": a slider-crank (cranksite) needs a slidersite",
        ),
        (
            "<motor cranksite=\"tcp\" slidersite=\"nope\" cranklength=\"1\"/>",
            "slidersite=\"nope\": the file has no site \"nope\"",
        ),
        (
            "<motor cranksite=\"tcp\" slidersite=\"tcp\"/>",
            "a slider-crank's cranklength must be positive",
        ),
        (
            "<motor joint=\"elbow\" cranklength=\"1\"/>",
            "actuator/motor[0] = cranklength=\"1\": cranklength and slidersite can only be used in a slider-crank",
        ),
        (
            "<motor tendon=\"t\" refsite=\"tcp\"/>",
            "refsite=\"tcp\": refsite can only be used with a site transmission",
        ),
        (
            "<motor site=\"tcp\" refsite=\"nope\"/>",
            "refsite=\"nope\": the file has no site \"nope\"",
        ),
    ];
    let tendon = "<tendon><fixed name=\"t\"><joint joint=\"other\" coef=\"1\"/></fixed></tendon>";
    for (actuator, want) in cases {
        let text = driven("", actuator, tendon).replace(
            "<worldbody>",
            "<worldbody><body><joint name=\"other\"/><geom size=\"0.1\"/></body>",
        );
        refused(&text, want);
    }
    // a target off the chain is fine
    let ok = driven("", "<motor joint=\"other\"/><general body=\"world\"/>", "").replace(
        "<worldbody>",
        "<worldbody><body><joint name=\"other\"/><geom size=\"0.1\"/></body>",
    );
    assert!(from_text(&ok, "t.xml", None, &spec()).is_ok());
}

#[test]
fn the_effort_is_the_torque_the_actuators_can_apply_as_mujoco_clamps_it() {
    // each case: the elbow's attributes, the actuators, MuJoCo's qfrc_actuator range of the
    // elbow at saturated controls (MuJoCo 4.2, probed), the effort limit read
    type Case<'s> = (&'s str, &'s str, (f64, f64), Option<f64>);
    let cases: [Case; 9] = [
        (
            "actuatorfrcrange=\"-10 10\"",
            "<motor joint=\"elbow\" forcerange=\"-2 2\" gear=\"3\"/>",
            (-6.0, 6.0),
            Some(6.0),
        ),
        (
            "",
            "<motor joint=\"elbow\" forcerange=\"-2 2\" gear=\"-3\"/>",
            (-6.0, 6.0),
            Some(6.0),
        ),
        // two actuators: their torques add, then actuatorfrcrange clamps the sum
        (
            "actuatorfrcrange=\"-5 6\"",
            "<motor joint=\"elbow\" forcerange=\"-1 2\" gear=\"3\"/><motor joint=\"elbow\" forcerange=\"-1 2\" gear=\"-1\"/>",
            (-5.0, 6.0),
            Some(5.0),
        ),
        // one of them unbounded: actuatorfrcrange alone
        (
            "actuatorfrcrange=\"-4 4\"",
            "<motor joint=\"elbow\" forcerange=\"-1 1\"/><motor joint=\"elbow\"/>",
            (-4.0, 4.0),
            Some(4.0),
        ),
        // a motor's force is its control: its ctrlrange bounds it, then forcerange
        (
            "",
            "<motor joint=\"elbow\" ctrlrange=\"-1 1\" gear=\"50\"/>",
            (-50.0, 50.0),
            Some(50.0),
        ),
        (
            "",
            "<motor joint=\"elbow\" ctrlrange=\"-1 1\" forcerange=\"-0.5 2\" gear=\"50\"/>",
            (-25.0, 50.0),
            Some(25.0),
        ),
        // not limited: no bound
        (
            "",
            "<motor joint=\"elbow\" forcerange=\"-2 2\" forcelimited=\"false\"/>",
            (f64::NEG_INFINITY, f64::INFINITY),
            None,
        ),
        // jointinparent last: the elbow's
        (
            "",
            "<motor joint=\"shoulder\" jointinparent=\"elbow\" forcerange=\"-2 2\"/>",
            (-2.0, 2.0),
            Some(2.0),
        ),
        // site last: a site transmission, not in the joint's effort
        (
            "actuatorfrcrange=\"-7 7\"",
            "<motor joint=\"elbow\" site=\"tcp\" forcerange=\"-2 2\"/>",
            (0.0, 0.0),
            Some(7.0),
        ),
    ];
    for (elbow, actuators, mujoco, want) in cases {
        let c = read(elbow, actuators);
        assert_eq!(c.limits[1].effort, want, "{actuators}: MuJoCo {mujoco:?}");
        assert_eq!(c.limits[0].effort, None, "{actuators}");
    }
    // the asymmetric sum: the smaller bound, said
    let c = read(
        "actuatorfrcrange=\"-5 6\"",
        "<motor joint=\"elbow\" forcerange=\"-1 2\" gear=\"3\"/><motor joint=\"elbow\" forcerange=\"-1 2\" gear=\"-1\"/>",
    );
    assert!(
        c.warnings.contains(&"t.xml: joint \"elbow\": the torque its actuators can apply, -5 to 6 (their forcerange times gear, -5 to 7, within actuatorfrcrange -5 6), is not symmetric: the effort limit is the smaller bound, 5".to_string()),
        "{:?}",
        c.warnings
    );
    // a force range not holding zero: no limit, said
    let c = read("", "<motor joint=\"elbow\" forcerange=\"1 2\"/>");
    assert_eq!(c.limits[1].effort, None);
    assert!(
        c.warnings.iter().any(|w| w.contains("joint \"elbow\": the torque its actuators can apply, 1 to 2 (their forcerange times gear), does not hold zero")),
        "{:?}",
        c.warnings
    );
    // forcerange from a default class, as MuJoCo takes it
    let c = from_text(
        &driven(
            "",
            "<motor joint=\"elbow\" class=\"m\" gear=\"2\"/>",
            "<default><default class=\"m\"><motor forcerange=\"-3 3\"/></default></default>",
        ),
        "t.xml",
        None,
        &spec(),
    )
    .unwrap();
    assert_eq!(c.limits[1].effort, Some(6.0));
    // the clampctrl flag off: the control is not clamped (MuJoCo: 5e7 at a control of 1e6)
    let off = driven(
        "",
        "<motor joint=\"elbow\" ctrlrange=\"-1 1\" gear=\"50\"/>",
        "<option><flag clampctrl=\"disable\"/></option>",
    );
    assert_eq!(
        from_text(&off, "t.xml", None, &spec()).unwrap().limits[1].effort,
        None
    );
    // another actuator's ctrlrange is not read (its force is gain and bias), said
    let c = read(
        "",
        "<position joint=\"elbow\" kp=\"10\" ctrlrange=\"-1 1\"/>",
    );
    assert_eq!(c.limits[1].effort, None);
    assert!(
        c.warnings.iter().any(|w| w.contains("the ctrlrange of the actuators \"actuator/position[0]\" is not read into the chain's effort limits")),
        "{:?}",
        c.warnings
    );
}

#[test]
fn a_force_or_control_range_is_refused_as_mujoco_refuses_it() {
    refused(
        &driven("", "<motor joint=\"elbow\" forcelimited=\"true\"/>", ""),
        "actuator/motor[0] = forcelimited=\"true\": forcerange[0] must be below forcerange[1] (no forcerange is given)",
    );
    refused(
        &driven(
            "",
            "<motor joint=\"elbow\" ctrllimited=\"true\" ctrlrange=\"1 1\"/>",
            "",
        ),
        "actuator/motor[0] = ctrlrange=\"1 1\": ctrlrange[0] must be below ctrlrange[1]",
    );
    refused(
        &arm(
            "",
            "",
            "<actuator><motor joint=\"elbow\" forcerange=\"-1 1\"/></actuator>",
            "autolimits=\"false\"",
        ),
        "actuator/motor[0] = forcerange=\"-1 1\": the actuator has forcerange but not forcelimited, and compiler autolimits is false",
    );
    refused(
        &driven("", "<motor joint=\"elbow\" forcerange=\"-1\"/>", ""),
        "forcerange must be 2 numbers",
    );
}
