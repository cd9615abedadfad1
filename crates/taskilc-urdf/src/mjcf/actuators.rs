//! The actuators as MuJoCo 4.2 compiles them for the chain: each one's transmission target
//! resolved and checked as MuJoCo checks it, its armature and damping added to its joint's
//! (times its gear squared), and the torque it can apply on its joint, which bounds the
//! joint's effort.

use super::coupling::{Coupled, label};
use super::elements::{empty_range, limited};
use super::model::Kind;
use super::schema;
use super::tree::JointDef;
use super::values::{Attrs, refuse};
use crate::error::UrdfError;
use crate::reduce::names;
use std::collections::{HashMap, HashSet};

/// The attributes naming an actuator's transmission target, in the order MuJoCo 4.2 reads
/// them: of several given, the last in this order is the target and the others are ignored.
const TARGETS: [&str; 6] = [
    "joint",
    "jointinparent",
    "tendon",
    "cranksite",
    "site",
    "body",
];

/// The target attributes an actuator of `tag` may have (MuJoCo 4.2's schema).
fn targets_of(tag: &str) -> &'static [&'static str] {
    match tag {
        "general" => &TARGETS,
        "adhesion" => &TARGETS[5..],
        "muscle" => &TARGETS[..4],
        "orientation" => &["joint", "site"],
        _ => &TARGETS[..5],
    }
}

/// `(lo, hi)` with both bounds clamped into `within`.
fn clamped((lo, hi): (f64, f64), (a, b): (f64, f64)) -> (f64, f64) {
    (lo.clamp(a, b), hi.clamp(a, b))
}

/// The names an actuator's target may be: the file's joints, tendons, and (in `places`)
/// sites and bodies.
struct Targets<'c> {
    joints: HashSet<&'c str>,
    tendons: HashSet<&'c str>,
    places: HashMap<(&'static str, &'c str), usize>,
}

/// Reads every actuator: its target checked, its armature and damping added to `armature` and
/// `damping` of the chain joint it drives through a joint transmission; gives, per chain joint,
/// the torque those actuators can apply (lowest, highest; `None` when none drives it; infinite
/// when one of them is not bounded), as MuJoCo clamps them: each one's force to its
/// `forcerange` (a motor's, whose force is its control, to its `ctrlrange` first), times its
/// gear, summed.
pub(crate) fn actuate(
    c: &Coupled,
    armature: &mut [f64],
    damping: &mut [f64],
    warnings: &mut Vec<String>,
) -> Result<Vec<Option<(f64, f64)>>, UrdfError> {
    let files = c.files();
    let joint_index = c.joint_index();
    let targets = Targets {
        joints: c
            .bodies
            .iter()
            .flat_map(|b| b.joints.iter().filter_map(|j| j.name.as_deref()))
            .collect(),
        tendons: c
            .model
            .tendons
            .iter()
            .flat_map(|s| s.children.iter().filter_map(|t| t.attr("name")))
            .collect(),
        places: c.places(),
    };
    let autolimits = c.model.compiler.autolimits;
    let mut torque: Vec<Option<(f64, f64)>> = vec![None; c.chain.len()];
    let (mut ctrl_unread, mut elsewhere) = (Vec::new(), Vec::new());
    for section in &c.model.actuators {
        for (i, el) in section.children.iter().enumerate() {
            let src = label(el, "actuator", i);
            if !schema::ACTUATORS.contains(&el.tag.as_str()) {
                return Err(refuse(
                    files,
                    &src,
                    "",
                    "unknown element in <actuator> (MuJoCo refuses it)",
                ));
            }
            let class = el.attr("class").unwrap_or("main");
            let Some(mut layers) = c.model.classes.layers(class, Kind::Actuator) else {
                return Err(refuse(
                    files,
                    &src,
                    format!("class=\"{class}\""),
                    "unknown default class",
                ));
            };
            layers.push(src.clone());
            let a = Attrs { layers, files };
            let (key, target) = target(&a, &targets, warnings)?;
            let force = range(&a, "forcelimited", "forcerange", autolimits)?;
            let ctrl = range(&a, "ctrllimited", "ctrlrange", autolimits)?;
            let arm = a.number("armature")?.unwrap_or(0.0);
            let damp = a.overlay("damping", [0.0; 3])?;
            let gear = a.overlay("gear", [1.0, 0.0, 0.0, 0.0, 0.0, 0.0])?[0];
            let on_chain = match key {
                "joint" | "jointinparent" => joint_index.get(target).copied(),
                _ => None,
            };
            if let Some(k) = on_chain {
                if c.damping_read && (damp[1] != 0.0 || damp[2] != 0.0) {
                    return Err(a.refuse(
                        a.written("damping"),
                        "nonlinear damping (more than one coefficient) is not supported: taskilc's joint damping is viscous",
                    ));
                }
                armature[k] += gear * gear * arm;
                damping[k] += gear * gear * damp[0];
                // the force: a motor's is its control (clamped to ctrlrange unless the
                // clampctrl flag is off), then any actuator's clamped to forcerange
                let mut f = (f64::NEG_INFINITY, f64::INFINITY);
                let motor = el.tag == "motor";
                match ctrl {
                    Some(r) if motor && c.model.options.clampctrl => f = r,
                    Some(_) if !motor => ctrl_unread.push(src.label.to_string()),
                    _ => {}
                }
                if let Some(r) = force {
                    f = clamped(f, r);
                }
                let t = if gear == 0.0 {
                    (0.0, 0.0)
                } else {
                    let (x, y) = (gear * f.0, gear * f.1);
                    (x.min(y), x.max(y))
                };
                let sum = torque[k].get_or_insert((0.0, 0.0));
                *sum = (sum.0 + t.0, sum.1 + t.1);
                continue;
            }
            let p = &targets.places;
            let moves = match key {
                "site" => c.moves(p, "site", Some(target)),
                "cranksite" => {
                    c.moves(p, "site", Some(target)) || c.moves(p, "site", el.attr("slidersite"))
                }
                "body" => c.moves(p, "body", Some(target)),
                _ => false,
            };
            if moves {
                if arm != 0.0 || damp != [0.0; 3] {
                    return Err(a.refuse(
                        "",
                        "an actuator with armature or damping that moves the chain through a site or body is not supported (only through a joint)",
                    ));
                }
                elsewhere.push(src.label.to_string());
            }
        }
    }
    let file = &files[0];
    if !ctrl_unread.is_empty() {
        warnings.push(format!(
            "{file}: the ctrlrange of the actuators {} is not read into the chain's effort limits: their force is their gain and bias (which depend on the state) times the control, not the control itself as a motor's",
            names(ctrl_unread.iter())
        ));
    }
    if !elsewhere.is_empty() {
        warnings.push(format!(
            "{file}: the actuators {} move the chain through a site, a body or a slider-crank: their force is not in the chain's effort limits",
            names(elsewhere.iter())
        ));
    }
    Ok(torque)
}

/// The range of `range_key` when in force (`key`: limited, `auto` as MuJoCo's autolimits);
/// an empty range in force refused as MuJoCo refuses it.
fn range(
    a: &Attrs,
    key: &str,
    range_key: &str,
    autolimits: bool,
) -> Result<Option<(f64, f64)>, UrdfError> {
    let r = a.fixed::<2>(range_key)?.unwrap_or_default();
    if !limited(a, key, range_key, r, autolimits, "the actuator")? {
        return Ok(None);
    }
    if r[0] >= r[1] {
        return Err(empty_range(a, key, range_key));
    }
    Ok(Some((r[0], r[1])))
}

/// An actuator's transmission target as MuJoCo 4.2 resolves it: the attribute and the name;
/// refused, naming the attribute, when it is missing, empty or names nothing in the file, or
/// when the attributes around it do not fit it (as MuJoCo refuses them).
fn target<'e>(
    a: &Attrs<'e, '_>,
    targets: &Targets,
    warnings: &mut Vec<String>,
) -> Result<(&'static str, &'e str), UrdfError> {
    let el = a.own().el;
    let tag = el.tag.as_str();
    let allowed = targets_of(tag);
    if let Some((k, v)) = TARGETS
        .iter()
        .filter(|k| !allowed.contains(k))
        .find_map(|&k| el.attr(k).map(|v| (k, v)))
    {
        return Err(a.refuse(
            format!("{k}=\"{v}\""),
            format!("unknown attribute {k} of <{tag}> (MuJoCo refuses it)"),
        ));
    }
    let given: Vec<&'static str> = allowed
        .iter()
        .copied()
        .filter(|k| el.attr(k).is_some())
        .collect();
    let Some(&key) = given.last() else {
        return Err(a.refuse(
            "",
            format!(
                "an actuator needs a transmission target, one of {} (MuJoCo refuses it)",
                allowed.join(", ")
            ),
        ));
    };
    let name = el.attr(key).unwrap_or_default();
    let value = format!("{key}=\"{name}\"");
    if name.is_empty() {
        return Err(a.refuse(
            value,
            "the transmission target is empty (MuJoCo refuses it as missing)",
        ));
    }
    if given.len() > 1 {
        let file = &a.files[el.file];
        warnings.push(format!(
            "{file}: {}: {} are given (line {}): MuJoCo 4.2 takes the last of {}, here {value}, and ignores the others",
            a.own().label,
            given.join(", "),
            el.line,
            TARGETS.join(", "),
        ));
    }
    let site = |s: &str| targets.places.contains_key(&("site", s));
    let (kind, found) = match key {
        "joint" | "jointinparent" => ("joint", targets.joints.contains(name)),
        "tendon" => ("tendon", targets.tendons.contains(name)),
        "body" => ("body", targets.places.contains_key(&("body", name))),
        _ => ("site", site(name)),
    };
    if !found {
        return Err(a.refuse(
            value,
            format!(
                "the file has no {kind} {name:?}: an actuator's transmission target must exist (MuJoCo refuses it)"
            ),
        ));
    }
    let slider = el.attr("slidersite");
    if key == "cranksite" {
        let Some(s) = slider.filter(|s| !s.is_empty()) else {
            return Err(a.refuse(
                value,
                "a slider-crank (cranksite) needs a slidersite (MuJoCo refuses it)",
            ));
        };
        if !site(s) {
            return Err(a.refuse(
                format!("slidersite=\"{s}\""),
                format!("the file has no site {s:?} (MuJoCo refuses it)"),
            ));
        }
        if a.number("cranklength")?.is_none_or(|l| l <= 0.0) {
            return Err(a.refuse(
                a.written("cranklength"),
                "a slider-crank's cranklength must be positive (MuJoCo refuses it)",
            ));
        }
    } else if let Some((k, v)) = ["slidersite", "cranklength"]
        .iter()
        .find_map(|&k| el.attr(k).map(|v| (k, v)))
    {
        return Err(a.refuse(
            format!("{k}=\"{v}\""),
            "cranklength and slidersite can only be used in a slider-crank (cranksite) transmission (MuJoCo refuses it)",
        ));
    }
    if let Some(r) = el.attr("refsite") {
        if key != "site" {
            return Err(a.refuse(
                format!("refsite=\"{r}\""),
                "refsite can only be used with a site transmission (MuJoCo refuses it)",
            ));
        }
        if !site(r) {
            return Err(a.refuse(
                format!("refsite=\"{r}\""),
                format!("the file has no site {r:?} (MuJoCo refuses it)"),
            ));
        }
    }
    Ok((key, name))
}

/// A chain joint's effort limit: the largest torque both ways that its actuators can apply as
/// MuJoCo clamps them (`torque`, see [`actuate`], clamped to the joint's `actuatorfrcrange`,
/// which MuJoCo applies to the sum of its actuators' torques), or its `actuatorfrcrange`
/// alone when no actuator bounds it; the smaller magnitude of the two bounds (with a warning
/// when they differ), none (with a warning) when they do not hold zero.
pub(crate) fn effort(
    j: &JointDef,
    torque: Option<(f64, f64)>,
    warnings: &mut Vec<String>,
    file: &str,
) -> Option<f64> {
    let bounded = torque.filter(|(lo, hi)| lo.is_finite() && hi.is_finite());
    let (lo, hi, what) = match (bounded, j.actuator_range) {
        (None, None) => return None,
        (None, Some((lo, hi))) => (lo, hi, format!("actuatorfrcrange {lo} {hi}")),
        (Some((lo, hi)), None) => (
            lo,
            hi,
            format!(
                "the torque its actuators can apply, {lo} to {hi} (their forcerange times gear),"
            ),
        ),
        (Some(t), Some(r)) => {
            let (lo, hi) = clamped(t, r);
            (
                lo,
                hi,
                format!(
                    "the torque its actuators can apply, {lo} to {hi} (their forcerange times gear, {} to {}, within actuatorfrcrange {} {}),",
                    t.0, t.1, r.0, r.1
                ),
            )
        }
    };
    let name = j.name.clone().unwrap_or_else(|| j.src.label.to_string());
    if !(lo < 0.0 && hi > 0.0) {
        warnings.push(format!(
            "{file}: joint {name:?}: {what} does not hold zero: no effort limit is read from it"
        ));
        return None;
    }
    let e = hi.min(-lo);
    if -lo != hi {
        warnings.push(format!(
            "{file}: joint {name:?}: {what} is not symmetric: the effort limit is the smaller bound, {e}"
        ));
    }
    Some(e)
}
