//! Defects found trying the tool as a new user would (issue 36): a fixed-length list with an
//! entry too many refused on every path, saying the length expected; a non-finite contact
//! field named as itself; the hand-writing arm's start posture solved into a branch the
//! experiment's own rules accept.

use taskilc_experiment::{Override, parse_with, preset};

const LISSAJOUS: &str = include_str!("../../../experiments/lissajous.toml");
const CIRCLE: &str = include_str!("../../../experiments/handwriting-circle.toml");
const WORD: &str = include_str!("../../../experiments/handwriting-word.toml");

/// The refusal of `text` as `source`, with and without an override that has nothing to do with
/// the fault: the same path and reason on both (the file's text and the table an override
/// changed are read alike).
fn refusal_both_ways(text: &str) -> (String, String) {
    let plain = parse_with(text, "t.toml", &[]).unwrap_err();
    let set = Override::parse("learning.trials=3").unwrap();
    let with = parse_with(text, "t.toml", &[set]).unwrap_err();
    assert_eq!(plain.path, with.path, "{plain} / {with}");
    assert_eq!(plain.reason, with.reason, "{plain} / {with}");
    (plain.path.clone(), plain.reason.clone())
}

#[test]
fn a_list_with_an_entry_too_many_is_refused_saying_how_many() {
    let text = LISSAJOUS.replace("harmonics = [1.0, 2.0]", "harmonics = [1.0, 2.0, 3.0]");
    assert_ne!(text, LISSAJOUS);
    let (path, reason) = refusal_both_ways(&text);
    assert_eq!(path, "motion.lissajous.harmonics");
    assert_eq!(reason, "must be 2 numbers (n_x, n_y), got 3");
    // one too few, too
    let text = LISSAJOUS.replace("harmonics = [1.0, 2.0]", "harmonics = [1.0]");
    assert_eq!(
        refusal_both_ways(&text).1,
        "must be 2 numbers (n_x, n_y), got 1"
    );
}

#[test]
fn a_tool_point_of_four_numbers_is_refused() {
    let at = CIRCLE.find("tool_m = [").expect("the circle's tool point");
    let end = at + CIRCLE[at..].find(']').unwrap();
    let text = format!("{}, 0.5{}", &CIRCLE[..end], &CIRCLE[end..]);
    let (path, reason) = refusal_both_ways(&text);
    assert_eq!(path, "robot.tool_m");
    assert_eq!(reason, "must be 3 numbers (x, y, z), got 4");
}

#[test]
fn a_joint_axis_or_inertia_of_the_wrong_length_is_refused() {
    let at = CIRCLE.find("axis = [").expect("a serial joint's axis");
    let end = at + CIRCLE[at..].find(']').unwrap();
    let text = format!("{}, 1.0{}", &CIRCLE[..end], &CIRCLE[end..]);
    let (path, reason) = refusal_both_ways(&text);
    assert_eq!(path, "robot.joints[1].axis"); // joints counted from 1
    assert_eq!(reason, "must be 3 numbers (x, y, z), got 4");
    let at = CIRCLE
        .find("inertia_kgm2 = [")
        .expect("a serial joint's inertia");
    let end = at + CIRCLE[at..].find(']').unwrap();
    let text = format!("{}, 0.0{}", &CIRCLE[..end], &CIRCLE[end..]);
    let (_, reason) = refusal_both_ways(&text);
    assert_eq!(
        reason,
        "must be 6 numbers (Ixx, Iyy, Izz, Ixy, Ixz, Iyz), got 7"
    );
}

#[test]
fn a_non_finite_contact_field_is_named_as_itself() {
    for (field, from) in [
        ("contact.plane_height_m", "plane_height_m = 0.0"),
        ("contact.lambda_d_n", "lambda_d_n = 0.5"),
        (
            "contact.stabilization_omega_radps",
            "stabilization_omega_radps = ",
        ),
    ] {
        let at = CIRCLE
            .find(from)
            .unwrap_or_else(|| panic!("{from} in the circle"));
        let line_end = at + CIRCLE[at..].find('\n').unwrap();
        let key = &from[..from.find('=').unwrap()];
        for bad in ["inf", "-inf", "nan"] {
            let text = format!("{}{key}= {bad}{}", &CIRCLE[..at], &CIRCLE[line_end..]);
            let err = parse_with(&text, "t.toml", &[]).unwrap_err();
            assert_eq!(err.path, field, "{key}= {bad}: {err}");
        }
    }
}

#[test]
fn the_hand_writing_arm_without_q0_finds_a_start_above_the_paper() {
    // the word's file without its guess: the default guess's nearest branch has joint 3 under
    // the paper; another branch is taken, one the experiment's own rules accept
    let text: String = WORD
        .lines()
        .filter(|l| !l.trim_start().starts_with("q0_deg"))
        .collect::<Vec<_>>()
        .join("\n");
    let loaded = parse_with(&text, "t.toml", &[]).expect("a start posture is found");
    let e = &loaded.experiment;
    e.validate()
        .expect("the start posture passes the experiment's rules");
    assert!(e.check_start().is_ok());
    // its pen is on x_d(0), on the paper
    assert!(e.start_constraint_value().unwrap().abs() < 1e-9);
    // the files that give a guess that works keep the posture they had
    let given = preset("handwriting-word").unwrap();
    let again = parse_with(WORD, "t.toml", &[]).unwrap();
    assert_eq!(given.experiment.q0, again.experiment.q0);
}

#[test]
fn a_start_no_branch_reaches_says_what_was_tried() {
    // x_d(0) out of the arm's reach: no branch puts the tool there
    let text = LISSAJOUS
        .replace("center_m = [0.0, 0.40]", "center_m = [0.0, 4.0]")
        .replace("derived = [\"initial.q0_deg\", ", "derived = [")
        .lines()
        .filter(|l| !l.trim_start().starts_with("q0_deg"))
        .collect::<Vec<_>>()
        .join("\n");
    let err = parse_with(&text, "t.toml", &[]).unwrap_err();
    assert_eq!(err.path, "initial.q0_deg", "{err}");
    assert!(err.reason.contains("start postures"), "{err}");
    assert!(!err.to_string().contains('\n'));
}
