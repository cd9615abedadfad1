//! What an MJCF file may not hold: every refusal one line, naming the file, the element (by
//! name, or by its place when unnamed) and the attribute; hostile input refused without a
//! panic, a hang or a huge allocation.

mod mjcf_common;

use mjcf_common::{arm, data, refused, spec};
use taskilc_urdf::mjcf::{MjcfSpec, MjcfTip, from_text};

#[test]
fn the_arm_loads() {
    let c = from_text(&arm("", "", "", ""), "t.xml", None, &spec()).unwrap();
    assert_eq!(c.joint_names, ["shoulder", "elbow"]);
}

#[test]
fn malformed_xml_and_hostile_input_are_refused() {
    refused("this is not xml", "t.xml: has no root element");
    refused("<mujoco><worldbody>", "<worldbody> is never closed");
    refused(
        "<mujoco></worldbody></mujoco>",
        "not well-formed XML at line 1",
    );
    refused("<mujoco/><mujoco/>", "content after the root element");
    // billion laughs: the DOCTYPE is refused before any entity could be expanded
    let lol = r#"<?xml version="1.0"?><!DOCTYPE lolz [<!ENTITY lol "lol">
      <!ENTITY lol2 "&lol;&lol;&lol;&lol;&lol;&lol;&lol;&lol;&lol;&lol;">
      <!ENTITY lol3 "&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;">
      <!ENTITY lol9 "&lol3;&lol3;&lol3;&lol3;&lol3;&lol3;&lol3;&lol3;&lol3;&lol3;">]>
      <mujoco model="&lol9;"/>"#;
    refused(
        lol,
        "a <!DOCTYPE> (with its entity declarations) is refused",
    );
    // an external entity: likewise
    refused(
        r#"<!DOCTYPE m [<!ENTITY x SYSTEM "file:///etc/passwd">]><mujoco model="&x;"/>"#,
        "<!DOCTYPE>",
    );
    // an entity never declared
    refused(
        r#"<mujoco model="&x;"/>"#,
        "no entity but XML's five is read",
    );
    // nesting deeper than 200
    let deep = format!("<mujoco><worldbody>{}", "<body>".repeat(300));
    refused(&deep, "nests deeper than 200 elements at line 1: not read");
    // an attribute over 1 MiB
    let huge = format!("<mujoco model=\"{}\"/>", "x".repeat((1 << 20) + 1));
    refused(&huge, "attribute model is longer than 1 MiB");
    // a file over 64 MiB
    let big = format!("<mujoco>{}</mujoco>", " ".repeat(64 << 20));
    refused(&big, "is larger than 64 MiB");
    // too many elements or bodies
    let many = format!(
        "<mujoco><worldbody>{}</worldbody></mujoco>",
        "<site/>".repeat(200_001)
    );
    refused(&many, "has more than 200000 elements");
    let bodies = format!(
        "<mujoco><worldbody>{}</worldbody></mujoco>",
        "<body/>".repeat(10_001)
    );
    refused(&bodies, "the file has more than 10000 bodies");
    // numbers: huge, NaN, infinite, of the wrong count, not numbers
    refused(
        &arm("", "", "", "").replace("pos=\"0 0 0.1\"", "pos=\"0 0 1e400\""),
        "body \"upper\" = pos=\"0 0 1e400\": pos \"1e400\" is not a finite number (line 4)",
    );
    refused(
        &arm("", "", "", "").replace("pos=\"0 0 0.1\"", "pos=\"0 NaN 0\""),
        "pos \"NaN\" is not a finite number",
    );
    refused(
        &arm("", "<geom size=\"inf\"/>", "", ""),
        "body \"fore\"/geom[1] = size=\"inf\": size \"inf\" is not a finite number",
    );
    refused(
        &arm("", "", "", "").replace("pos=\"0 0 0.1\"", "pos=\"0 0\""),
        "body \"upper\" = pos=\"0 0\": pos must be 3 numbers",
    );
    refused(
        &arm("<site quat=\"1 0 0 0 0\"/>", "", "", ""),
        "quat has more than 4 numbers",
    );
    refused(
        &arm("", "", "", "").replace("pos=\"0 0 0.1\"", "pos=\"1,0,0\""),
        "pos \"1,0,0\" is not a number",
    );
    refused(
        &arm("<geom size=\"0.1\" group=\"1.5\"/>", "", "", ""),
        "group must be an integer",
    );
    refused(
        &arm("", "", "", "").replace("name=\"elbow\"", "name=\"elbow\" limited=\"yes\""),
        "joint \"elbow\" = limited=\"yes\": limited must be one of false, true, auto",
    );
    refused(
        &arm("", "", "", "").replace("pos=\"0 0 0.1\"", "quat=\"0 0 0 0\""),
        "body \"upper\" = quat=\"0 0 0 0\": quat quaternion too small",
    );
    refused(
        &arm("<site name=\"s\" xyaxes=\"1 0 0 2 0 0\"/>", "", "", ""),
        "site \"s\" = xyaxes=\"1 0 0 2 0 0\": xyaxes y axis (orthogonalised) too small",
    );
}

#[test]
fn a_message_is_one_line_whatever_the_values_hold() {
    // a line break or a tab written in a value is a space, as XML normalises it
    refused(
        &arm("", "", "", "").replace("pos=\"0 0 0.1\"", "pos=\"0\r\n0\t1e400\n\""),
        "body \"upper\" = pos=\"0 0 1e400 \": pos \"1e400\" is not a finite number (line 4)",
    );
    // and numbers split at it as MuJoCo splits them
    let c = from_text(
        &arm("", "", "", "").replace("pos=\"0 0 0.1\"", "pos=\"0\n0\n0.1\""),
        "t.xml",
        None,
        &spec(),
    )
    .unwrap();
    assert_eq!(c.joint_names, ["shoulder", "elbow"]);
    // a line break written as a reference stays one, shown escaped; so is any control
    // character, in the value, the element and the file's name
    refused(
        &arm(
            "",
            "<body name=\"a&#10;b\"/><body name=\"a&#10;b\"/>",
            "",
            "",
        ),
        "body \"a\\nb\" = name=\"a\\nb\": repeated body name",
    );
    refused(
        &arm("", "", "", "").replace("pos=\"0 0 0.1\"", "pos=\"0 0 \u{1b}[31m&#13;\""),
        "body \"upper\" = pos=\"0 0 \\u{1b}[31m\\r\": pos \"\\u{1b}[31m\" is not a number (line 4)",
    );
    let e = from_text("<mujoco/>", "a\nb.xml", None, &spec()).unwrap_err();
    assert_eq!(
        e.to_string(),
        "a\\nb.xml: has no <worldbody>: there is no chain to read"
    );
}

#[test]
fn what_mujoco_refuses_is_refused() {
    refused(
        "<robot name=\"r\"/>",
        "<robot>: the root element must be <mujoco>: is it a URDF file?",
    );
    refused(
        &arm("", "", "<bogus/>", ""),
        "<bogus>: unknown section of <mujoco>",
    );
    refused(
        &arm("", "", "", "").replace("name=\"upper\"", "name=\"upper\" foo=\"1\""),
        "body \"upper\" = foo=\"1\": unknown attribute foo of <body>",
    );
    refused(
        &arm("<bogus/>", "", "", ""),
        "body \"upper\"/bogus[0]: unknown element in a body",
    );
    refused(
        &arm("", "", "", "coordinate=\"global\""),
        "<compiler> = coordinate=\"global\": global coordinates are no longer supported",
    );
    refused(
        &arm("", "", "", "eulerseq=\"xy\""),
        "eulerseq must be 3 of x, y, z, X, Y, Z",
    );
    refused(
        &arm("", "", "", "settotalmass=\"3\""),
        "settotalmass (every body's mass rescaled) is not supported",
    );
    refused(
        &arm("", "", "", "").replace(
            "pos=\"0 0 0.1\"",
            "pos=\"0 0 0.1\" quat=\"1 0 0 0\" euler=\"0 0 0\"",
        ),
        "body \"upper\" = quat euler: multiple orientation specifiers are not allowed",
    );
    refused(
        &arm(
            "<geom size=\"0.1\" axisangle=\"1 0 0 0\" zaxis=\"0 0 1\"/>",
            "",
            "",
            "",
        ),
        "body \"upper\"/geom[1] = axisangle zaxis: multiple orientation specifiers",
    );
    refused(
        &arm("", "", "", "").replace(
            "axis=\"0 0 1\"/>\n      <geom type=\"capsule\" fromto=\"0 0 0 0.3",
            "axis=\"0 0 0\"/>\n      <geom type=\"capsule\" fromto=\"0 0 0 0.3",
        ),
        "joint \"shoulder\" = axis=\"0 0 0\": a joint's axis must not be zero",
    );
    refused(
        &arm("", "", "", "").replace(
            "name=\"elbow\"",
            "name=\"elbow\" limited=\"true\" range=\"1 -1\"",
        ),
        "joint \"elbow\" = range=\"1 -1\": range[0] must be below range[1]",
    );
    refused(
        &arm("", "", "", "autolimits=\"false\"")
            .replace("name=\"elbow\"", "name=\"elbow\" range=\"-1 1\""),
        "the joint has range but not limited, and compiler autolimits is false",
    );
    refused(
        &arm("<geom/>", "", "", ""),
        "body \"upper\"/geom[1]: size 0 must be positive for this geom type (no size is given) (line 7)",
    );
    refused(
        &arm(
            "<geom type=\"sphere\" size=\"0.1\" fromto=\"0 0 0 1 0 0\"/>",
            "",
            "",
            "",
        ),
        "fromto needs a capsule, cylinder, ellipsoid or box",
    );
    refused(
        &arm(
            "<geom type=\"box\" size=\"0.1\" pos=\"1 0 0\" fromto=\"0 0 0 1 0 0\"/>",
            "",
            "",
            "",
        ),
        "both pos and fromto are given",
    );
    refused(
        &arm(
            "<geom type=\"box\" size=\"0.1\" fromto=\"0 0 0 0 0 0\"/>",
            "",
            "",
            "",
        ),
        "fromto's points are too close",
    );
    refused(
        &arm("<inertial mass=\"1\" diaginertia=\"1 1 1\"/>", "", "", ""),
        "body \"upper\"/inertial[0]: an <inertial> needs pos and mass",
    );
    refused(
        &arm(
            "<inertial pos=\"0 0 0\" mass=\"1\" diaginertia=\"1 1 1\" fullinertia=\"1 1 1 0 0 0\"/>",
            "",
            "",
            "",
        ),
        "fullinertia and diaginertia cannot both be given",
    );
    refused(
        &arm(
            "<inertial pos=\"0 0 0\" mass=\"1\" fullinertia=\"1 1 -1 0 0 0\"/>",
            "",
            "",
            "",
        ),
        "fullinertia must have positive eigenvalues",
    );
    refused(
        &arm("<geom size=\"0.1\" mass=\"-1\"/>", "", "", ""),
        "body \"upper\"/geom[1] = mass=\"-1\": a geom's mass and density must not be negative",
    );
    // the density as written, not the mass it gives
    refused(
        &arm("<geom size=\"0.1\" density=\"-1\"/>", "", "", ""),
        "body \"upper\"/geom[1] = density=\"-1\": a geom's mass and density must not be negative",
    );
    refused(
        &arm("", "<body name=\"upper\"/>", "", ""),
        "body \"upper\" = name=\"upper\": repeated body name",
    );
    refused(
        &arm("", "<geom class=\"nope\" size=\"0.1\"/>", "", ""),
        "body \"fore\"/geom[1] = class=\"nope\": unknown default class",
    );
    refused(
        &arm("", "<body childclass=\"nope\"/>", "", ""),
        "childclass=\"nope\": unknown default childclass",
    );
    refused(
        &arm("", "", "<default><default><joint/></default></default>", ""),
        "a nested default needs a class name",
    );
    refused(
        &arm("", "", "<default class=\"top\"/>", ""),
        "the top-level default class is \"main\" and cannot be renamed",
    );
    refused(
        &arm(
            "",
            "",
            "<default><default class=\"a\"/><default class=\"a\"/></default>",
            "",
        ),
        "default class \"a\" = class=\"a\": repeated default class name",
    );
    refused(
        "<mujoco><worldbody pos=\"1 0 0\"/></mujoco>",
        "worldbody = pos=\"1 0 0\": the world body cannot have attributes",
    );
    refused(
        "<mujoco><worldbody><joint/></worldbody></mujoco>",
        "worldbody/joint[0]: cannot be in the world body",
    );
    // MuJoCo refuses a moving body without mass and inertia (its own or a fixed child's)
    refused(
        &arm("", "", "", "").replace(
            "<geom type=\"capsule\" fromto=\"0 0 0 0.25 0 0\" size=\"0.025\"/>",
            "",
        ),
        "body \"fore\": a moving body's mass and inertia must be above 1e-15",
    );
    // beyond the 1 % of an inertia's rounding
    refused(
        &arm(
            "",
            "<inertial pos=\"0 0 0\" mass=\"1\" diaginertia=\"1 1 3\"/>",
            "",
            "",
        ),
        "body \"fore\": as MuJoCo compiles it (line 8; MuJoCo refuses it without <compiler balanceinertia=\"true\">): its inertia breaks the triangle inequality by 33.333 %",
    );
}

/// Whether `text` is one line: no control character (line breaks, tabs, escapes, C1 codes)
/// nor a Unicode line or paragraph separator.
fn one_line(text: &str) -> bool {
    !text
        .chars()
        .any(|c| c.is_control() || c == '\u{2028}' || c == '\u{2029}')
}

/// The outcome of reading `text`: loaded, or refused on one line; a panic fails the test.
fn survives(text: &str, spec: &MjcfSpec) -> bool {
    let dir = data("");
    match std::panic::catch_unwind(|| from_text(text, "f.xml", Some(&dir), spec)) {
        Ok(Ok(c)) => {
            assert!(c.warnings.iter().all(|w| one_line(w)), "{:?}", c.warnings);
            assert!(
                c.robot
                    .links()
                    .iter()
                    .all(|l| l.mass > 0.0 && l.mass.is_finite())
            );
            true
        }
        Ok(Err(e)) => {
            assert!(one_line(&e.to_string()), "{e:?}");
            false
        }
        Err(_) => panic!("the reader panicked on:\n{text}"),
    }
}

#[test]
fn mangled_files_are_read_or_refused_never_a_panic() {
    let mut seed = 12345_u64;
    let mut pick = |n: usize| {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((seed >> 33) as usize) % n.max(1)
    };
    let files = [
        ("features.xml", MjcfTip::Site("tcp".into())),
        ("radians.xml", MjcfTip::Body("tip".into())),
        ("based.xml", MjcfTip::Site("end".into())),
        ("riders.xml", MjcfTip::Body("tip".into())),
    ];
    let values = [
        "1e308 1e308 1e308",
        "1e200",
        "1e-320",
        "-0",
        "0",
        "-1",
        "0.5",
        "3",
        "1 2",
        "",
        "x",
        "1 2 3 4 5 6 7",
        "0 0 0 0",
        "nan",
        "inf",
        "true",
        "hinge",
        "slide",
        "ball",
        "free",
        "mesh",
        "plane",
        "main",
        "big",
        "180",
    ];
    let bits = [
        "<",
        ">",
        "&",
        "\"",
        "/",
        "<!--",
        "<![CDATA[",
        "<?x?>",
        "&#0;",
        "&lt;",
        "\u{feff}",
        "é",
    ];
    // line breaks and control characters, raw or as references, inside a value
    let breaks = [
        "\n",
        "\r\n",
        "\r",
        "\t",
        "&#10;",
        "&#13;",
        "&#9;",
        "&#x85;",
        "&#x2028;",
        "\u{1b}[31m",
        "\u{7}",
        "\u{85}",
        "\u{2029}",
        " \n 1e400",
        "\n&#10;x",
    ];
    let (mut loaded, mut refused) = (0, 0);
    for round in 0..1500 {
        let (file, tip) = &files[round % files.len()];
        let mut t = std::fs::read_to_string(data(file)).unwrap();
        for _ in 0..=pick(3) {
            if round % 4 == 3 {
                // a line break or a control character inserted inside a value (names too)
                let quotes: Vec<usize> = t.match_indices('"').map(|(i, _)| i).collect();
                if quotes.len() < 2 {
                    continue;
                }
                let k = pick(quotes.len() / 2) * 2;
                let (a, b) = (quotes[k], quotes[k + 1]);
                let mut at = a + 1 + pick(b - a);
                while !t.is_char_boundary(at) {
                    at -= 1;
                }
                t.insert_str(at.max(a + 1), breaks[pick(breaks.len())]);
            } else if round % 2 == 0 {
                // an attribute's value replaced (not a name or a file)
                let quotes: Vec<usize> = t.match_indices('"').map(|(i, _)| i).collect();
                if quotes.len() < 2 {
                    continue;
                }
                let k = pick(quotes.len() / 2) * 2;
                let (a, b) = (quotes[k], quotes[k + 1]);
                if !t[..a].ends_with("name=") && !t[..a].ends_with("file=") {
                    t = format!(
                        "{}\"{}\"{}",
                        &t[..a],
                        values[pick(values.len())],
                        &t[b + 1..]
                    );
                }
            } else if !t.is_empty() {
                // the text cut, or markup inserted
                let mut at = pick(t.len());
                while !t.is_char_boundary(at) {
                    at -= 1;
                }
                if pick(3) == 0 {
                    t.truncate(at);
                } else {
                    t.insert_str(at, bits[pick(bits.len())]);
                }
            }
        }
        let spec = MjcfSpec {
            tip: tip.clone(),
            ..MjcfSpec::default()
        };
        if survives(&t, &spec) {
            loaded += 1;
        } else {
            refused += 1;
        }
    }
    assert!(
        loaded > 50 && refused > 500,
        "{loaded} loaded, {refused} refused"
    );
}
