//! What the chain of an MJCF file may not carry, and a chain that is not there, refused by
//! name (includes and files on disk: `mjcf_files`).

mod mjcf_common;

use mjcf_common::{arm, refused, refused_with, spec};
use taskilc_urdf::mjcf::{MjcfSpec, MjcfTip, from_text};

#[test]
fn what_the_chain_cannot_carry_is_refused_by_name() {
    let hinge = "name=\"elbow\" axis=\"0 0 1\"";
    refused(
        &arm("", "", "", "").replace(hinge, "name=\"elbow\" type=\"slide\""),
        "joint \"elbow\" = type=\"slide\": only hinge joints can be on the chain (body \"fore\")",
    );
    refused(
        &arm("", "", "", "").replace(hinge, "name=\"elbow\" type=\"ball\""),
        "joint \"elbow\" = type=\"ball\"",
    );
    refused(
        &arm("", "", "", "").replace(&format!("<joint {hinge}/>"), "<freejoint name=\"f\"/>"),
        "joint \"f\": a free joint can only be in a child of the world body",
    );
    refused(
        &arm("", "", "", "").replace("name=\"shoulder\"", "name=\"shoulder\" type=\"free\""),
        "joint \"shoulder\" = type=\"free\": only hinge joints can be on the chain (body \"upper\")",
    );
    refused(
        &arm("", "<joint name=\"twist\" axis=\"1 0 0\"/>", "", ""),
        "body \"fore\" = 2 hinge joints: several joints in one body of the chain are not supported",
    );
    refused(
        &arm("", "", "", "").replace(hinge, "name=\"elbow\" ref=\"10\""),
        "joint \"elbow\" = ref=\"10\": a chain joint's reference position must be zero",
    );
    // values as written, with their line
    refused(
        &arm("", "", "", "").replace(hinge, "name=\"elbow\" ref=\"1e-300\""),
        "joint \"elbow\" = ref=\"1e-300\": a chain joint's reference position must be zero",
    );
    refused(
        &arm("", "", "", "").replace(hinge, "name=\"elbow\" armature=\"-1\""),
        "joint \"elbow\" = armature=\"-1\": a chain joint's armature must not be negative (MuJoCo accepts it; taskilc's plant does not) (line 9)",
    );
    refused(
        &arm("", "", "", "").replace(hinge, "name=\"elbow\" damping=\"-0.5\""),
        "joint \"elbow\" = damping=\"-0.5\": a chain joint's damping must not be negative",
    );
    // an actuator making the sum negative: the joint named, with its line
    refused(
        &arm(
            "",
            "",
            "<actuator><motor joint=\"elbow\" armature=\"-1\"/></actuator>",
            "",
        ),
        "joint \"elbow\": its armature -1 must be finite and not negative (line 9)",
    );
    refused(
        &arm("", "", "", "").replace(hinge, "name=\"elbow\" limited=\"true\""),
        "joint \"elbow\" = limited=\"true\": range[0] must be below range[1] (no range is given) (line 9)",
    );
    refused(
        &arm("", "", "", "").replace(hinge, "name=\"elbow\" limited=\"true\" range=\"0 0\""),
        "joint \"elbow\" = range=\"0 0\": range[0] must be below range[1] (line 9)",
    );
    refused(
        &arm("", "<geom type=\"capsule\" size=\"0.02\"/>", "", ""),
        "body \"fore\"/geom[1] = size=\"0.02\": size 1 must be positive for this geom type",
    );
    refused(
        &arm(
            "",
            "",
            "<default><joint damping=\"0.1 0.2\"/></default>",
            "",
        ),
        "joint \"shoulder\" = damping=\"0.1 0.2\": nonlinear damping",
    );
    refused(
        &arm("", "", "", "").replace(hinge, "name=\"elbow\" stiffness=\"3\""),
        "joint \"elbow\" = stiffness=\"3\": a joint spring on the chain",
    );
    refused(
        &arm("", "", "", "").replace(hinge, "name=\"elbow\" springdamper=\"0.1 1\""),
        "joint \"elbow\" = springdamper=\"0.1 1\": a joint spring on the chain",
    );
    refused(
        &arm("", "", "", "").replace(hinge, "name=\"elbow\" damping=\"1 0.5\""),
        "joint \"elbow\" = damping=\"1 0.5\": nonlinear damping",
    );
    refused(
        &arm("", "", "", "").replace("name=\"fore\"", "name=\"fore\" gravcomp=\"1\""),
        "body \"fore\" = gravcomp=\"1\": gravity compensation of a moving body",
    );
    refused(
        &arm(
            "",
            "<geom name=\"shell\" type=\"mesh\" mesh=\"m\"/>",
            "",
            "",
        ),
        "geom \"shell\": its mass and inertia come from its mesh, which the reader never reads",
    );
    refused(
        &arm("", "<geom type=\"hfield\" hfield=\"h\"/>", "", ""),
        "body \"fore\"/geom[1]: an hfield's mass is not read",
    );
    refused(
        &arm("", "<geom type=\"sphere\" mesh=\"m\"/>", "", ""),
        "its size is fitted to a mesh",
    );
    refused(
        &arm(
            "",
            "<geom name=\"p\" type=\"plane\" size=\"1 1 1\"/>",
            "",
            "",
        ),
        "geom \"p\" = type=\"plane\": a plane is only allowed in a static body",
    );
    refused(
        &arm("", "<geom size=\"0.1\" shellinertia=\"true\"/>", "", ""),
        "shellinertia is not supported",
    );
    refused(
        &arm("", "<geom size=\"0.1\" fitscale=\"2\"/>", "", ""),
        "fitscale is not supported",
    );
    refused(
        &arm("", "<replicate count=\"2\"><body/></replicate>", "", ""),
        "body \"fore\"/replicate[0]: <replicate> on a moving body",
    );
    refused(
        &arm("", "<body mocap=\"true\"/>", "", ""),
        "mocap=\"true\": a mocap body must be a fixed child of the world",
    );
    // a mesh geom whose mass is not needed is fine: its body has an inertial
    let fine = arm(
        "",
        "<inertial pos=\"0 0 0\" mass=\"1\" diaginertia=\"1 1 1\"/><geom type=\"mesh\" mesh=\"m\"/>",
        "",
        "",
    );
    assert!(from_text(&fine, "t.xml", None, &spec()).is_ok());
    // tendons, equalities, flexes, actuators that couple the chain
    refused(
        &arm(
            "",
            "",
            "<tendon><fixed name=\"t\"><joint joint=\"elbow\" coef=\"1\"/></fixed></tendon>",
            "",
        ),
        "fixed \"t\" = <joint joint=\"elbow\">: a tendon on the chain's joints",
    );
    refused(
        &arm(
            "",
            "",
            "<tendon><spatial><site site=\"tcp\"/><site site=\"w\"/></spatial></tendon>",
            "",
        )
        .replace("<worldbody>", "<worldbody><site name=\"w\"/>"),
        "tendon/spatial[0] = <site site=\"tcp\">",
    );
    refused(
        &arm(
            "",
            "",
            "<equality><joint joint1=\"shoulder\" joint2=\"elbow\"/></equality>",
            "",
        ),
        "equality/joint[0] = joint2=\"elbow\": an equality constraint on the chain's joints",
    );
    refused(
        &arm(
            "",
            "",
            "<equality><connect name=\"c\" body1=\"fore\" anchor=\"0 0 0\"/></equality>",
            "",
        ),
        "connect \"c\" = body1=\"fore\"",
    );
    refused(
        &arm(
            "",
            "",
            "<deformable><flex name=\"f\" dim=\"1\" body=\"upper fore\" vertex=\"0 0 0 0 0 0\"/></deformable>",
            "",
        ),
        "flex \"f\" = body=\"upper fore\": a flex on the chain's moving bodies",
    );
    refused(
        &arm(
            "",
            "",
            "<actuator><motor site=\"tcp\" armature=\"1\"/></actuator>",
            "",
        ),
        "actuator/motor[0]: an actuator with armature or damping that moves the chain through a site",
    );
    refused(
        &arm(
            "",
            "",
            "<actuator><motor joint=\"elbow\" damping=\"1 2\"/></actuator>",
            "",
        ),
        "actuator/motor[0] = damping=\"1 2\": nonlinear damping",
    );
    refused(
        &arm("", "", "<actuator><bogus/></actuator>", ""),
        "unknown element in <actuator>",
    );
    // off the chain they are fine
    let off = "<tendon><fixed><joint joint=\"other\" coef=\"1\"/></fixed></tendon>";
    let ok = arm("", "", off, "").replace(
        "<worldbody>",
        "<worldbody><body><joint name=\"other\"/><geom size=\"0.1\"/></body>",
    );
    assert!(from_text(&ok, "t.xml", None, &spec()).is_ok());
}

#[test]
fn a_chain_that_is_not_there_is_refused() {
    let with = |s: MjcfSpec| s;
    refused_with(
        &arm("", "", "", ""),
        &with(MjcfSpec {
            tip: MjcfTip::Body("nope".into()),
            ..spec()
        }),
        "robot.tip_body = nope: no such body in the file (\"world\", \"upper\", \"fore\")",
    );
    refused_with(
        &arm("", "", "", ""),
        &with(MjcfSpec {
            tip: MjcfTip::Site("nope".into()),
            ..spec()
        }),
        "robot.tip_site = nope: no such site in the file (\"tcp\")",
    );
    refused_with(
        &arm("", "", "", ""),
        &with(MjcfSpec {
            base_body: Some("nope".into()),
            ..spec()
        }),
        "robot.base_body = nope: no such body",
    );
    refused_with(
        &arm("", "", "", ""),
        &with(MjcfSpec {
            base_body: Some("fore".into()),
            tip: MjcfTip::Body("upper".into()),
            ..spec()
        }),
        "robot.base_body = fore: is not an ancestor of the tip \"upper\"",
    );
    let two = arm("", "", "", "").replace(
        "<worldbody>",
        "<worldbody><body name=\"box\"><geom size=\"0.1\"/></body>",
    );
    refused_with(
        &two,
        &with(MjcfSpec {
            tip: MjcfTip::Default,
            ..spec()
        }),
        "robot.tip_body: is needed: the bodies below the base have 2 leaves (\"box\", \"fore\")",
    );
    let fixed =
        "<mujoco><worldbody><body name=\"a\"><geom size=\"0.1\"/></body></worldbody></mujoco>";
    refused_with(
        fixed,
        &MjcfSpec::default(),
        "t.xml: robot.tip_body = a: the chain from \"world\" to \"a\" has no hinge joint",
    );
    // the chain's field named: the tip site's, or the base's when it leaves the joints above
    refused_with(
        &arm("<site name=\"s\"/>", "", "", ""),
        &with(MjcfSpec {
            base_body: Some("upper".into()),
            tip: MjcfTip::Site("s".into()),
            ..spec()
        }),
        "robot.tip_site = s: the tip is on the base body: the chain has no joint",
    );
    let below = arm(
        "",
        "<body name=\"hand\"><geom size=\"0.1\"/></body>",
        "",
        "",
    );
    refused_with(
        &below,
        &with(MjcfSpec {
            base_body: Some("fore".into()),
            tip: MjcfTip::Body("hand".into()),
            ..spec()
        }),
        "t.xml: robot.base_body = fore: the chain from \"fore\" to \"hand\" has no hinge joint",
    );
    // the world as the tip
    refused_with(
        &arm("", "", "", ""),
        &with(MjcfSpec {
            tip: MjcfTip::Body("world".into()),
            ..spec()
        }),
        "t.xml: robot.tip_body = world: the tip cannot be the world body",
    );
    refused_with(
        &arm("", "", "", "").replace("<worldbody>", "<worldbody><site name=\"w\"/>"),
        &with(MjcfSpec {
            tip: MjcfTip::Site("w".into()),
            ..spec()
        }),
        "t.xml: robot.tip_site = w: the site is on the world body: the tip cannot be the world body",
    );
    refused("<mujoco/>", "has no <worldbody>");
    // more joints than taskilc simulates
    let mut long = String::from("<mujoco><worldbody>");
    for _ in 0..40 {
        long.push_str("<body><joint/><geom size=\"0.1\"/>");
    }
    long.push_str(&"</body>".repeat(40));
    long.push_str("</worldbody></mujoco>");
    refused_with(
        &long,
        &MjcfSpec::default(),
        "a chain needs between 1 and 32 joints, got 40",
    );
}
