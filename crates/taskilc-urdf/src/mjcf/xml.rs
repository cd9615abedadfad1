//! MJCF text as a tree of elements, `<include>`s spliced in, within fixed limits: no entity is
//! ever expanded, no input makes the reader allocate more than a bounded multiple of its size,
//! and elements nesting deeper than [`MAX_DEPTH`] (200) are refused as they open ("nests deeper
//! than 200 elements at line N"), so that nothing after it recurses deeper; lines are counted
//! incrementally, the reading linear in the text.

use crate::error::UrdfError;
use crate::files::{Unread, read_regular};
use std::path::{Path, PathBuf};

pub use crate::files::MAX_FILE_BYTES;
/// The longest attribute value (bytes): 1 MiB.
pub const MAX_ATTRIBUTE_BYTES: usize = 1 << 20;
/// The deepest nesting of elements, includes counted where they are spliced: 200.
pub const MAX_DEPTH: usize = 200;
/// The most elements in a file and its includes together: 200 000.
pub const MAX_ELEMENTS: usize = 200_000;
/// The most files a file may include, directly or not: 256.
pub const MAX_INCLUDES: usize = 256;
/// The deepest chain of includes (a file including a file including ...): 16.
pub const MAX_INCLUDE_DEPTH: usize = 16;

/// One XML element: its tag, its attributes as XML reads them (normalised, references
/// resolved), its child elements, and where it was written (an index into
/// [`Document::files`] and a line).
#[derive(Debug)]
pub(crate) struct Element {
    pub tag: String,
    pub attrs: Vec<(String, String)>,
    pub children: Vec<Element>,
    pub file: usize,
    pub line: usize,
}

impl Element {
    /// The attribute's value as written, if given.
    pub fn attr(&self, key: &str) -> Option<&str> {
        self.attrs
            .iter()
            .find(|(k, _)| k == key)
            .map(|(_, v)| v.as_str())
    }
}

/// A file's root element and the files read for it (the file itself first, then each include,
/// as they are shown in messages).
#[derive(Debug)]
pub(crate) struct Document {
    pub root: Element,
    pub files: Vec<String>,
}

struct Reading<'a> {
    /// The folder of the file read, where includes are looked for; `None`: includes refused.
    top_dir: Option<&'a Path>,
    files: Vec<String>,
    /// Canonical paths of the files included so far (a file is included at most once).
    included: Vec<PathBuf>,
    bytes: usize,
    elements: usize,
}

/// Reads MJCF text into its element tree, each `<include file>` replaced by the children of
/// the included file's root element (looked for first beside the top file, then beside the
/// including file, as MuJoCo does); `shown` names the text in messages.
pub(crate) fn read_document(
    text: &str,
    shown: &str,
    dir: Option<&Path>,
) -> Result<Document, UrdfError> {
    let mut reading = Reading {
        top_dir: dir,
        files: vec![shown.to_string()],
        included: Vec::new(),
        bytes: 0,
        elements: 0,
    };
    let root = parse(text, 0, dir, 0, 0, &mut reading)?;
    Ok(Document {
        root,
        files: reading.files,
    })
}

fn too_big(file: &str, what: String) -> UrdfError {
    UrdfError::new(file, "", "", what)
}

/// Parses one file's text (`file` its index) whose elements start at nesting `depth`, with its
/// includes (`includes` deep already), looked for in `dir`.
fn parse(
    text: &str,
    file: usize,
    dir: Option<&Path>,
    depth: usize,
    includes: usize,
    reading: &mut Reading,
) -> Result<Element, UrdfError> {
    use quick_xml::events::Event;
    let shown = reading.files[file].clone();
    reading.bytes += text.len();
    if text.len() > MAX_FILE_BYTES || reading.bytes > MAX_FILE_BYTES {
        return Err(too_big(
            &shown,
            format!(
                "is larger than {} MiB (with what it includes): not read",
                MAX_FILE_BYTES >> 20
            ),
        ));
    }
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let mut reader = quick_xml::Reader::from_str(text);
    // lines counted incrementally: the newlines before each event's start
    let (mut counted, mut line) = (0_usize, 1_usize);
    let mut line_at = |at: usize| {
        let at = at.min(text.len());
        if at > counted {
            line += text.as_bytes()[counted..at]
                .iter()
                .filter(|&&b| b == b'\n')
                .count();
            counted = at;
        }
        line
    };
    let bad = |line: usize, why: String| {
        UrdfError::new(
            &shown,
            "",
            "",
            format!("not well-formed XML at line {line}: {why}"),
        )
    };
    let mut stack: Vec<Element> = Vec::new();
    let mut root: Option<Element> = None;
    loop {
        let before = reader.buffer_position() as usize;
        let event = match reader.read_event() {
            Ok(e) => e,
            Err(e) => {
                let at = line_at(reader.error_position() as usize);
                return Err(bad(at, e.to_string().replace('\n', " ")));
            }
        };
        let here = line_at(before);
        match event {
            Event::Start(e) => {
                let element = element_of(&e, file, here, depth + stack.len(), &root, reading)?;
                stack.push(element);
            }
            Event::Empty(e) => {
                let element = element_of(&e, file, here, depth + stack.len(), &root, reading)?;
                stack.push(element);
                close(&mut stack, &mut root, dir, depth, includes, reading)?;
            }
            Event::End(_) => close(&mut stack, &mut root, dir, depth, includes, reading)?,
            Event::DocType(_) => {
                return Err(bad(
                    here,
                    "a <!DOCTYPE> (with its entity declarations) is refused: MJCF has none, and no entity is ever expanded".into(),
                ));
            }
            Event::Text(t) if root.is_some() && !t.iter().all(u8::is_ascii_whitespace) => {
                return Err(bad(here, "text after the root element".into()));
            }
            Event::Eof => break,
            _ => {}
        }
    }
    if let Some(open) = stack.last() {
        return Err(bad(open.line, format!("<{}> is never closed", open.tag)));
    }
    root.ok_or_else(|| UrdfError::new(&shown, "", "", "has no root element"))
}

/// The element an opening tag starts (`depth` elements already open around it), its
/// attributes read within the limits.
fn element_of(
    e: &quick_xml::events::BytesStart,
    file: usize,
    here: usize,
    depth: usize,
    root: &Option<Element>,
    reading: &mut Reading,
) -> Result<Element, UrdfError> {
    let shown = &reading.files[file];
    let bad = |why: String| {
        UrdfError::new(
            shown,
            "",
            "",
            format!("not well-formed XML at line {here}: {why}"),
        )
    };
    if root.is_some() {
        return Err(bad("content after the root element".into()));
    }
    if depth + 1 > MAX_DEPTH {
        return Err(too_big(
            shown,
            format!("nests deeper than {MAX_DEPTH} elements at line {here}: not read"),
        ));
    }
    reading.elements += 1;
    if reading.elements > MAX_ELEMENTS {
        return Err(too_big(
            shown,
            format!("has more than {MAX_ELEMENTS} elements (with what it includes): not read"),
        ));
    }
    let tag = String::from_utf8_lossy(e.name().as_ref()).into_owned();
    let mut attrs = Vec::new();
    for a in e.attributes() {
        let a = a.map_err(|err| bad(format!("<{tag}>: {err}")))?;
        let key = String::from_utf8_lossy(a.key.as_ref()).into_owned();
        if a.value.len() > MAX_ATTRIBUTE_BYTES {
            return Err(UrdfError::new(
                shown,
                format!("<{tag}>"),
                format!("{key}=\"{}...\"", String::from_utf8_lossy(&a.value[..40])),
                format!(
                    "attribute {key} is longer than {} MiB (line {here}): not read",
                    MAX_ATTRIBUTE_BYTES >> 20
                ),
            ));
        }
        let raw = String::from_utf8_lossy(&a.value);
        let value = quick_xml::escape::unescape(&normalised(&raw))
            .map_err(|err| {
                bad(format!(
                    "<{tag} {key}>: {err} (no entity but XML's five is read)"
                ))
            })?
            .into_owned();
        attrs.push((key, value));
    }
    Ok(Element {
        tag,
        attrs,
        children: Vec::new(),
        file,
        line: here,
    })
}

/// An attribute's value as XML normalises it before resolving references: each line break
/// (CR LF, CR or LF) and each tab one space (a `&#10;` written stays a line break).
fn normalised(raw: &str) -> std::borrow::Cow<'_, str> {
    if !raw.contains(['\t', '\r', '\n']) {
        return raw.into();
    }
    raw.replace("\r\n", " ")
        .replace(['\t', '\r', '\n'], " ")
        .into()
}

/// Closes the innermost open element: appends it to its parent (an `<include>` spliced in
/// place), or makes it the root.
fn close(
    stack: &mut Vec<Element>,
    root: &mut Option<Element>,
    dir: Option<&Path>,
    depth: usize,
    includes: usize,
    reading: &mut Reading,
) -> Result<(), UrdfError> {
    let Some(element) = stack.pop() else {
        return Ok(());
    };
    let nested = depth + stack.len();
    let Some(parent) = stack.last_mut() else {
        *root = Some(element);
        return Ok(());
    };
    if element.tag == "include" {
        let spliced = include(&element, dir, nested, includes, reading)?;
        parent.children.extend(spliced);
    } else {
        parent.children.push(element);
    }
    Ok(())
}

/// The children of the root element of the file an `<include>` names: as MuJoCo finds it,
/// the path (relative, `..` allowed, or absolute) taken from the top file's folder first, then
/// from the including file's; only a regular file is read.
fn include(
    element: &Element,
    dir: Option<&Path>,
    depth: usize,
    includes: usize,
    reading: &mut Reading,
) -> Result<Vec<Element>, UrdfError> {
    let shown = reading.files[element.file].clone();
    let fail = |value: String, reason: String| {
        Err(UrdfError::new(
            &shown,
            "<include>",
            value,
            format!("{reason} (line {})", element.line),
        ))
    };
    if !element.children.is_empty() {
        return fail(String::new(), "an include cannot have children".into());
    }
    if let Some((k, _)) = element.attrs.iter().find(|(k, _)| k != "file") {
        return fail(k.clone(), format!("unknown attribute {k} of an include"));
    }
    let Some(name) = element.attr("file").filter(|n| !n.is_empty()) else {
        return fail(String::new(), "an include needs a file attribute".into());
    };
    let value = format!("file=\"{name}\"");
    let (Some(top), Some(here)) = (reading.top_dir, dir) else {
        return fail(
            value,
            "includes are read only from a file on disk (this text has no folder)".into(),
        );
    };
    if includes + 1 > MAX_INCLUDE_DEPTH {
        return fail(
            value,
            format!("includes nest deeper than {MAX_INCLUDE_DEPTH} files"),
        );
    }
    if reading.included.len() + 1 > MAX_INCLUDES {
        return fail(
            value,
            format!("more than {MAX_INCLUDES} files are included"),
        );
    }
    let relative = Path::new(name);
    // MuJoCo's order: from the top file's folder first, then from the including file's; each
    // named as the user would find it (the shown folder joined)
    let shown_dir = |file: &str| {
        Path::new(file)
            .parent()
            .map(|p| p.join(relative))
            .unwrap_or_else(|| relative.to_path_buf())
    };
    let candidates = [
        (top.join(relative), shown_dir(&reading.files[0])),
        (here.join(relative), shown_dir(&shown)),
    ];
    // a path that exists, whatever it is (a device is refused as one, not as missing)
    let found = candidates
        .into_iter()
        .find(|(p, _)| std::fs::metadata(p).is_ok());
    let Some((path, shown_here)) = found else {
        return fail(
            value,
            "no such file (looked for from the top file's folder, then from the including file's)"
                .into(),
        );
    };
    let canonical = path.canonicalize().unwrap_or_else(|_| path.clone());
    if reading.included.contains(&canonical) {
        return fail(
            value,
            "is already included (MuJoCo includes a file once)".into(),
        );
    }
    reading.included.push(canonical);
    let bytes = match read_regular(&path, MAX_FILE_BYTES.saturating_sub(reading.bytes)) {
        Ok(b) => b,
        Err(Unread::TooLarge) => {
            return fail(
                value,
                format!(
                    "the file is larger than {} MiB (with what includes it): not read",
                    MAX_FILE_BYTES >> 20
                ),
            );
        }
        Err(Unread::NotRegular) => {
            return fail(value, format!("the file {}", Unread::NotRegular.why(0)));
        }
        Err(e) => return fail(value, format!("cannot read the file: {}", e.why(0))),
    };
    let Ok(text) = String::from_utf8(bytes) else {
        return fail(value, "the file is not UTF-8 text".into());
    };
    reading
        .files
        .push(shown_here.to_string_lossy().into_owned());
    let index = reading.files.len() - 1;
    let next_dir = path.parent().map(Path::to_path_buf);
    let root = parse(
        &text,
        index,
        next_dir.as_deref(),
        depth,
        includes + 1,
        reading,
    )?;
    if root.children.is_empty() {
        return fail(
            value,
            "the included file's root element is empty (MuJoCo refuses it)".into(),
        );
    }
    Ok(root.children)
}
