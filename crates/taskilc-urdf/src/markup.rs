//! The file's text checked element by element before it is parsed: appearance (visual,
//! collision, meshes) left out, numbers checked where they are read, and elements nesting
//! deeper than [`MAX_DEPTH`](crate::mjcf::MAX_DEPTH) (200, as in MJCF) refused with their line ("nests deeper than
//! 200 elements at line N"), in one pass linear in the text, before the parser (which
//! recurses) sees it.

use crate::error::UrdfError;
use crate::mjcf::MAX_DEPTH;

/// Lines counted incrementally: the line of each position asked, in increasing order, costs
/// the newlines since the last one asked (an earlier position is counted from the start).
struct Lines<'a> {
    text: &'a [u8],
    counted: usize,
    line: usize,
}

impl Lines<'_> {
    fn at(&mut self, at: usize) -> usize {
        let at = at.min(self.text.len());
        if at < self.counted {
            return self.text[..at].iter().filter(|&&b| b == b'\n').count() + 1;
        }
        self.line += self.text[self.counted..at]
            .iter()
            .filter(|&&b| b == b'\n')
            .count();
        self.counted = at;
        self.line
    }
}

/// The refusal of an element nesting deeper than [`MAX_DEPTH`], at `line` of `file`.
pub(crate) fn too_deep(file: &str, line: usize) -> UrdfError {
    UrdfError::new(
        file,
        "",
        "",
        format!("nests deeper than {MAX_DEPTH} elements at line {line}: not read"),
    )
}

pub(crate) fn fmt3(v: &[f64; 3]) -> String {
    format!("{} {} {}", v[0], v[1], v[2])
}

/// The text without its `<visual>`, `<collision>` and `<material>` elements, which the dynamics
/// never read (and which the parser would refuse for details urdfdom allows, such as a
/// `<texture/>` without a file); refused with its line if it is not well-formed XML.
pub(crate) fn without_appearance(text: &str, file: &str) -> Result<String, UrdfError> {
    use quick_xml::events::{BytesStart, Event};
    let appearance = |name: &[u8]| matches!(name, b"visual" | b"collision" | b"material");
    let mut lines = Lines {
        text: text.as_bytes(),
        counted: 0,
        line: 1,
    };
    let bad = |why: String| UrdfError::new(file, "", "", format!("not well-formed XML{why}"));
    let mut reader = quick_xml::Reader::from_str(text);
    let mut cuts: Vec<(usize, usize)> = Vec::new();
    // the elements open, innermost last: name and the line each opened at; and the appearance
    // element being cut, with where and at which depth it opened
    let mut open: Vec<(String, usize)> = Vec::new();
    let mut skip = None::<(usize, usize)>;
    // the link or joint being read (for messages), and the children it must have seen
    let mut owner = String::new();
    let mut seen: Vec<&'static str> = Vec::new();
    loop {
        let before = reader.buffer_position() as usize;
        let event = match reader.read_event() {
            Ok(event) => event,
            Err(e) => {
                let line = lines.at(reader.error_position() as usize);
                return Err(bad(format!(" at line {line}: {e}")));
            }
        };
        let here = lines.at(before);
        // only the robot's own links and joints (not a <transmission>'s <joint>, say)
        let dynamics = |open: &[(String, usize)]| {
            open.len() >= 2 && matches!(open[1].0.as_str(), "link" | "joint")
        };
        let element = |e: &BytesStart, owner: &mut String, seen: &mut Vec<&'static str>| {
            check_element(e, owner, seen, file, here)
        };
        if matches!(event, Event::Start(_) | Event::Empty(_)) && open.len() >= MAX_DEPTH {
            return Err(too_deep(file, here));
        }
        match event {
            Event::Start(e) => {
                open.push((
                    String::from_utf8_lossy(e.name().as_ref()).into_owned(),
                    here,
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
                    finish_element(e.name().as_ref(), &owner, &seen, file, at)?;
                }
            }
            Event::Empty(e) if skip.is_none() && appearance(e.name().as_ref()) => {
                cuts.push((before, reader.buffer_position() as usize));
            }
            Event::Empty(e) if skip.is_none() => {
                open.push((
                    String::from_utf8_lossy(e.name().as_ref()).into_owned(),
                    here,
                ));
                if dynamics(&open) {
                    element(&e, &mut owner, &mut seen)?;
                    finish_element(e.name().as_ref(), &owner, &seen, file, here)?;
                }
                open.pop();
            }
            Event::Eof => {
                if let Some((name, at)) = open.last() {
                    return Err(bad(format!(": <{name}> at line {at} is never closed")));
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
