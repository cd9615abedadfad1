//! The file's text checked element by element before it is parsed: appearance (visual,
//! collision, meshes) left out, numbers checked where they are read.

use crate::error::UrdfError;

pub(crate) fn fmt3(v: &[f64; 3]) -> String {
    format!("{} {} {}", v[0], v[1], v[2])
}

/// The text without its `<visual>`, `<collision>` and `<material>` elements, which the dynamics
/// never read (and which the parser would refuse for details urdfdom allows, such as a
/// `<texture/>` without a file); refused with its line if it is not well-formed XML.
pub(crate) fn without_appearance(text: &str, file: &str) -> Result<String, UrdfError> {
    use quick_xml::events::{BytesStart, Event};
    let appearance = |name: &[u8]| matches!(name, b"visual" | b"collision" | b"material");
    let line_at = |at: usize| text[..at.min(text.len())].matches('\n').count() + 1;
    let bad = |why: String| UrdfError::new(file, "", "", format!("not well-formed XML{why}"));
    let mut reader = quick_xml::Reader::from_str(text);
    let mut cuts: Vec<(usize, usize)> = Vec::new();
    // the elements open, innermost last: name and where each opened; and the appearance
    // element being cut, with the depth it opened at
    let mut open: Vec<(String, usize)> = Vec::new();
    let mut skip = None::<(usize, usize)>;
    // the link or joint being read (for messages), and the children it must have seen
    let mut owner = String::new();
    let mut seen: Vec<&'static str> = Vec::new();
    loop {
        let before = reader.buffer_position() as usize;
        let event = reader.read_event().map_err(|e| {
            bad(format!(
                " at line {}: {e}",
                line_at(reader.error_position() as usize)
            ))
        })?;
        // only the robot's own links and joints (not a <transmission>'s <joint>, say)
        let dynamics = |open: &[(String, usize)]| {
            open.len() >= 2 && matches!(open[1].0.as_str(), "link" | "joint")
        };
        let element = |e: &BytesStart, owner: &mut String, seen: &mut Vec<&'static str>| {
            check_element(e, owner, seen, file, line_at(before))
        };
        match event {
            Event::Start(e) => {
                open.push((
                    String::from_utf8_lossy(e.name().as_ref()).into_owned(),
                    before,
                ));
                if skip.is_none() && appearance(e.name().as_ref()) {
                    skip = Some((before, open.len()));
                }
                if skip.is_none() && dynamics(&open) {
                    element(&e, &mut owner, &mut seen)?;
                }
            }
            Event::End(e) => {
                if let Some((start, depth)) = skip
                    && depth == open.len()
                {
                    cuts.push((start, reader.buffer_position() as usize));
                    skip = None;
                }
                let inside = dynamics(&open);
                if let Some((_, at)) = open.pop()
                    && skip.is_none()
                    && inside
                {
                    finish_element(e.name().as_ref(), &owner, &seen, file, line_at(at))?;
                }
            }
            Event::Empty(e) if skip.is_none() && appearance(e.name().as_ref()) => {
                cuts.push((before, reader.buffer_position() as usize));
            }
            Event::Empty(e) if skip.is_none() => {
                open.push((
                    String::from_utf8_lossy(e.name().as_ref()).into_owned(),
                    before,
                ));
                if dynamics(&open) {
                    element(&e, &mut owner, &mut seen)?;
                    finish_element(e.name().as_ref(), &owner, &seen, file, line_at(before))?;
                }
                open.pop();
            }
            Event::Eof => {
                if let Some((name, at)) = open.last() {
                    return Err(bad(format!(
                        ": <{name}> at line {} is never closed",
                        line_at(*at)
                    )));
                }
                break;
            }
            _ => {}
        }
    }
    let mut out = String::with_capacity(text.len());
    let mut at = 0;
    for (start, end) in cuts {
        out.push_str(&text[at..start]);
        at = end;
    }
    out.push_str(&text[at..]);
    Ok(out)
}

/// The numbers an element's attributes must hold: (attribute, how many numbers).
pub(crate) fn numeric_attributes(element: &[u8]) -> &'static [(&'static str, usize)] {
    match element {
        b"origin" => &[("xyz", 3), ("rpy", 3)],
        b"axis" => &[("xyz", 3)],
        b"mass" => &[("value", 1)],
        b"inertia" => &[
            ("ixx", 1),
            ("ixy", 1),
            ("ixz", 1),
            ("iyy", 1),
            ("iyz", 1),
            ("izz", 1),
        ],
        b"limit" => &[("lower", 1), ("upper", 1), ("effort", 1), ("velocity", 1)],
        _ => &[],
    }
}

/// Checks an opening element of the dynamics: a link's or joint's name, and numbers where
/// numbers belong, naming the link or joint it is in and the line.
pub(crate) fn check_element(
    e: &quick_xml::events::BytesStart,
    owner: &mut String,
    seen: &mut Vec<&'static str>,
    file: &str,
    line: usize,
) -> Result<(), UrdfError> {
    let tag = e.name().as_ref().to_vec();
    let attr = |key: &str| -> Option<String> {
        e.attributes()
            .flatten()
            .find(|a| a.key.as_ref() == key.as_bytes())
            .map(|a| String::from_utf8_lossy(&a.value).into_owned())
    };
    let tag_name = String::from_utf8_lossy(&tag).into_owned();
    if tag == b"link" || tag == b"joint" {
        let Some(name) = attr("name") else {
            return Err(UrdfError::new(
                file,
                format!("<{tag_name}>"),
                "",
                format!("has no name attribute (line {line})"),
            ));
        };
        *owner = format!("{tag_name} {name:?}");
        seen.clear();
        if tag == b"joint" && attr("type").is_none() {
            return Err(UrdfError::new(
                file,
                owner.clone(),
                "",
                format!("has no type attribute (line {line})"),
            ));
        }
    }
    for (known, _) in [("mass", 0), ("inertia", 0), ("parent", 0), ("child", 0)] {
        if tag == known.as_bytes() {
            seen.push(known);
        }
    }
    if (tag == b"parent" || tag == b"child") && attr("link").is_none() {
        return Err(UrdfError::new(
            file,
            owner.clone(),
            "",
            format!("<{tag_name}> has no link attribute (line {line})"),
        ));
    }
    for &(key, count) in numeric_attributes(&tag) {
        let Some(text) = attr(key) else { continue };
        let numbers: Vec<&str> = text.split_whitespace().collect();
        let parsed = numbers.iter().all(|n| n.parse::<f64>().is_ok());
        if numbers.len() != count || !parsed {
            let want = if count == 1 {
                "a number".to_string()
            } else {
                format!("{count} numbers")
            };
            return Err(UrdfError::new(
                file,
                owner.clone(),
                format!("<{tag_name} {key}=\"{text}\">"),
                format!("{key} must be {want} (line {line})"),
            ));
        }
    }
    Ok(())
}

/// Checks a closing element of the dynamics: an inertial with its mass and inertia, a joint
/// with its parent and child.
pub(crate) fn finish_element(
    tag: &[u8],
    owner: &str,
    seen: &[&'static str],
    file: &str,
    line: usize,
) -> Result<(), UrdfError> {
    let needs: &[&str] = match tag {
        b"inertial" => &["mass", "inertia"],
        b"joint" => &["parent", "child"],
        _ => &[],
    };
    for need in needs {
        if !seen.contains(need) {
            return Err(UrdfError::new(
                file,
                owner.to_string(),
                "",
                format!(
                    "<{}> at line {line} has no <{need}>",
                    String::from_utf8_lossy(tag)
                ),
            ));
        }
    }
    Ok(())
}
