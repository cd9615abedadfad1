//! What the chain of an MJCF file may not carry, and a chain that is not there, refused by
//! name; includes read beside the file, within limits.

mod mjcf_common;

use mjcf_common::{arm, refused, refused_with, spec};
use std::path::Path;
use taskilc_urdf::mjcf::{MjcfSpec, MjcfTip, from_text, load};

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
    refused(
        &arm("", "", "", "").replace(hinge, "name=\"elbow\" stiffness=\"3\""),
        "joint \"elbow\" = stiffness=\"3 0 0\": a joint spring on the chain",
    );
    refused(
        &arm("", "", "", "").replace(hinge, "name=\"elbow\" springdamper=\"0.1 1\""),
        "joint \"elbow\" = stiffness=\"0 0 0\": a joint spring on the chain",
    );
    refused(
        &arm("", "", "", "").replace(hinge, "name=\"elbow\" damping=\"1 0.5\""),
        "joint \"elbow\" = damping=\"1 0.5 0\": nonlinear damping",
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
        "actuator/motor[0] = damping=\"1 2 0\": nonlinear damping",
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
        "the chain from \"world\" to \"a\" has no hinge joint",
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

/// A fresh folder under the system's temporary one.
fn folder(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("taskilc-mjcf-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn includes_are_read_beside_the_file_within_limits() {
    let dir = folder("includes");
    let write = |name: &str, text: &str| std::fs::write(dir.join(name), text).unwrap();
    let top = |inc: &str| arm("", "", &format!("<include file=\"{inc}\"/>"), "");
    let run = |inc: &str| {
        load(
            &{
                write("top.xml", &top(inc));
                dir.join("top.xml")
            },
            "robot/top.xml",
            &spec(),
        )
    };
    let e = |inc: &str| run(inc).unwrap_err().to_string();
    // text has no folder: refused
    refused(
        &top("x.xml"),
        "<include> = file=\"x.xml\": includes are read only from a file on disk",
    );
    // a missing file, named
    assert!(e("missing.xml").starts_with("robot/top.xml: <include> = file=\"missing.xml\": no such file beside the including file (line 16)"), "{}", e("missing.xml"));
    // an absolute path
    let abs = dir.join("a.xml").to_string_lossy().into_owned();
    assert!(e(&abs).contains("must be named relative"), "{}", e(&abs));
    // a file that includes itself
    write("loop.xml", "<mujoco><include file=\"loop.xml\"/></mujoco>");
    assert!(
        e("loop.xml")
            .contains("robot/loop.xml: <include> = file=\"loop.xml\": is already included"),
        "{}",
        e("loop.xml")
    );
    // a chain of includes too deep
    for i in 0..20 {
        write(
            &format!("d{i}.xml"),
            &format!("<mujoco><include file=\"d{}.xml\"/></mujoco>", i + 1),
        );
    }
    assert!(
        e("d0.xml").contains("includes nest deeper than 16 files"),
        "{}",
        e("d0.xml")
    );
    // an empty root, and a broken file, named as shown beside the top file
    write("empty.xml", "<mujoco/>");
    assert!(
        e("empty.xml").contains("root element is empty"),
        "{}",
        e("empty.xml")
    );
    write("bad.xml", "<mujoco><x></mujoco>");
    assert!(
        e("bad.xml").starts_with("robot/bad.xml: not well-formed XML at line 1"),
        "{}",
        e("bad.xml")
    );
    // an error inside an included file names that file and its line
    write(
        "sub.xml",
        "<mujoco>\n<default>\n<joint bogus=\"1\"/>\n</default>\n</mujoco>",
    );
    assert!(e("sub.xml").starts_with("robot/sub.xml: <default>/joint = bogus=\"1\": unknown attribute bogus of <joint> (MuJoCo refuses it) (line 3)"), "{}", e("sub.xml"));
    // a good include loads; load itself names a missing or non-UTF-8 file
    write("good.xml", "<mujoco><option gravity=\"0 0 -1\"/></mujoco>");
    assert_eq!(
        run("good.xml").unwrap().gravity,
        nalgebra::Vector3::new(0.0, 0.0, -1.0)
    );
    let missing = load(Path::new("/nonexistent/x.xml"), "x.xml", &spec())
        .unwrap_err()
        .to_string();
    assert_eq!(missing, "x.xml: cannot read the MJCF file: no such file");
    std::fs::write(dir.join("latin.xml"), [0x3c, 0xe9, 0x3e]).unwrap();
    let latin = load(&dir.join("latin.xml"), "latin.xml", &spec())
        .unwrap_err()
        .to_string();
    assert_eq!(latin, "latin.xml: is not UTF-8 text");
    let _ = std::fs::remove_dir_all(&dir);
}
