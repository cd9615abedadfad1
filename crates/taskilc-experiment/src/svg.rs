//! Drawings as strokes: the paths of an SVG file (lines, arcs, quadratic and cubic Béziers, with
//! their transforms, as usvg resolves them), flattened to polylines and scaled into a box of the
//! task plane keeping their aspect ratio, the SVG's y (down) turned up.
//!
//! Elements nesting deeper than [`MAX_DEPTH`] (256) are refused with their line ("nests
//! deeper than 256 elements at line N"), and so is an entity declared to hold elements: both
//! checked in one pass over the text, without recursion, before the SVG's parser and usvg,
//! which recurse once per element, read it.

use nalgebra::Vector3;

/// Points per Bézier segment when flattening.
const PER_CURVE: usize = 24;

/// The deepest nesting of elements an SVG file may have: 256 (the root `<svg>` is 1).
pub const MAX_DEPTH: usize = 256;

/// The subpaths of the SVG `text` (of the element `element_id` and what it holds, if given), as
/// polylines in SVG user units, transforms applied.
pub fn subpaths(text: &str, element_id: Option<&str>) -> Result<Vec<Vec<(f64, f64)>>, String> {
    let unreadable = |e: &dyn std::fmt::Display| format!("not a readable SVG file: {e}");
    // as usvg::Tree::from_str parses it
    let options = usvg::roxmltree::ParsingOptions {
        allow_dtd: true,
        ..Default::default()
    };
    check_depth(text)?;
    let doc =
        usvg::roxmltree::Document::parse_with_options(text, options).map_err(|e| unreadable(&e))?;
    let tree =
        usvg::Tree::from_xmltree(&doc, &usvg::Options::default()).map_err(|e| unreadable(&e))?;
    let mut out = Vec::new();
    let root = tree.root();
    let start: Vec<&usvg::Node> = match element_id {
        None => root.children().iter().collect(),
        Some(id) => {
            let found = find(root, id).ok_or_else(|| format!("has no element with id {id:?}"))?;
            vec![found]
        }
    };
    for node in start {
        collect(node, &mut out);
    }
    if out.is_empty() {
        return Err(match element_id {
            Some(id) => format!("element {id:?} holds no path to draw"),
            None => "has no path to draw".into(),
        });
    }
    Ok(out)
}

/// Refuses elements nesting deeper than [`MAX_DEPTH`], naming the line of the first one, and
/// an entity declared to hold markup (which would nest elements where it is used); one pass
/// over the text, lines counted as it goes, without recursion. What the scan cannot read is
/// refused too: the parser after it (roxmltree) recurses once per element.
fn check_depth(text: &str) -> Result<(), String> {
    use quick_xml::events::Event;
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let mut reader = quick_xml::Reader::from_str(text);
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
    let mut depth = 0_usize;
    loop {
        let before = reader.buffer_position() as usize;
        let event = match reader.read_event() {
            Ok(event) => event,
            Err(e) => {
                let at = line_at(reader.error_position() as usize);
                return Err(format!("not a readable SVG file: at line {at}: {e}"));
            }
        };
        match event {
            Event::Start(_) | Event::Empty(_) if depth >= MAX_DEPTH => {
                let at = line_at(before);
                return Err(format!(
                    "nests deeper than {MAX_DEPTH} elements at line {at}: not read"
                ));
            }
            Event::Start(_) => depth += 1,
            Event::End(_) => depth = depth.saturating_sub(1),
            Event::DocType(d) if entity_holds_markup(&d) => {
                let at = line_at(before);
                return Err(format!(
                    "not a readable SVG file: at line {at}: an entity holding elements is refused"
                ));
            }
            Event::Eof => return Ok(()),
            _ => {}
        }
    }
}

/// Whether a `<!DOCTYPE>`'s internal subset declares an entity whose value holds a `<`.
fn entity_holds_markup(doctype: &[u8]) -> bool {
    let text = String::from_utf8_lossy(doctype);
    text.split("<!ENTITY").skip(1).any(|decl| {
        let Some(open) = decl.find(['"', '\'']) else {
            return false;
        };
        let quote = decl.as_bytes()[open] as char;
        let value = &decl[open + 1..];
        let value = value.find(quote).map_or(value, |end| &value[..end]);
        value.contains('<')
    })
}

fn find<'a>(group: &'a usvg::Group, id: &str) -> Option<&'a usvg::Node> {
    for node in group.children() {
        if node.id() == id {
            return Some(node);
        }
        if let usvg::Node::Group(g) = node
            && let Some(found) = find(g, id)
        {
            return Some(found);
        }
    }
    None
}

fn collect(node: &usvg::Node, out: &mut Vec<Vec<(f64, f64)>>) {
    match node {
        usvg::Node::Group(g) => g.children().iter().for_each(|n| collect(n, out)),
        usvg::Node::Path(p) => flatten(p, out),
        _ => {}
    }
}

fn flatten(path: &usvg::Path, out: &mut Vec<Vec<(f64, f64)>>) {
    use usvg::tiny_skia_path::PathSegment;
    let t = path.abs_transform();
    let map = |p: usvg::tiny_skia_path::Point| {
        let mut q = p;
        t.map_point(&mut q);
        (q.x as f64, q.y as f64)
    };
    let mut current: Vec<(f64, f64)> = Vec::new();
    let mut last = (0.0, 0.0);
    let push_curve = |current: &mut Vec<(f64, f64)>, f: &dyn Fn(f64) -> (f64, f64)| {
        for i in 1..=PER_CURVE {
            current.push(f(i as f64 / PER_CURVE as f64));
        }
    };
    for seg in path.data().segments() {
        match seg {
            PathSegment::MoveTo(p) => {
                if current.len() > 1 {
                    out.push(std::mem::take(&mut current));
                }
                current.clear();
                last = map(p);
                current.push(last);
            }
            PathSegment::LineTo(p) => {
                last = map(p);
                current.push(last);
            }
            PathSegment::QuadTo(c, p) => {
                let (a, c, b) = (last, map(c), map(p));
                push_curve(&mut current, &|s| {
                    let r = 1.0 - s;
                    (
                        r * r * a.0 + 2.0 * r * s * c.0 + s * s * b.0,
                        r * r * a.1 + 2.0 * r * s * c.1 + s * s * b.1,
                    )
                });
                last = b;
            }
            PathSegment::CubicTo(c1, c2, p) => {
                let (a, c1, c2, b) = (last, map(c1), map(c2), map(p));
                push_curve(&mut current, &|s| {
                    let r = 1.0 - s;
                    let (w0, w1, w2, w3) = (r * r * r, 3.0 * r * r * s, 3.0 * r * s * s, s * s * s);
                    (
                        w0 * a.0 + w1 * c1.0 + w2 * c2.0 + w3 * b.0,
                        w0 * a.1 + w1 * c1.1 + w2 * c2.1 + w3 * b.1,
                    )
                });
                last = b;
            }
            PathSegment::Close => {
                if let Some(&first) = current.first() {
                    current.push(first);
                    last = first;
                }
            }
        }
    }
    if current.len() > 1 {
        out.push(current);
    }
}

/// The subpaths scaled into `box_m = [x0, y0, x1, y1]` of the task plane (the first two task
/// coordinates; `third` for a third one), keeping the aspect ratio and centred, SVG y turned up.
pub fn into_box(
    subpaths: &[Vec<(f64, f64)>],
    box_m: [f64; 4],
    third: f64,
) -> Vec<Vec<Vector3<f64>>> {
    let (mut lo, mut hi) = ((f64::MAX, f64::MAX), (f64::MIN, f64::MIN));
    for &(x, y) in subpaths.iter().flatten() {
        lo = (lo.0.min(x), lo.1.min(y));
        hi = (hi.0.max(x), hi.1.max(y));
    }
    let (w, h) = ((hi.0 - lo.0).max(1e-12), (hi.1 - lo.1).max(1e-12));
    let (bw, bh) = (box_m[2] - box_m[0], box_m[3] - box_m[1]);
    let scale = (bw / w).min(bh / h);
    // centred in the box
    let (ox, oy) = (
        box_m[0] + 0.5 * (bw - scale * w),
        box_m[1] + 0.5 * (bh - scale * h),
    );
    subpaths
        .iter()
        .map(|sp| {
            sp.iter()
                .map(|&(x, y)| {
                    Vector3::new(ox + scale * (x - lo.0), oy + scale * (hi.1 - y), third)
                })
                .collect()
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_drawing_is_scaled_into_its_box_keeping_its_aspect_ratio() {
        // a 100 x 50 rectangle, translated: its corners land on the box's width, centred in height
        let svg = r#"<svg xmlns="http://www.w3.org/2000/svg" width="200" height="200">
            <g transform="translate(10, 20)"><path id="r" d="M0,0 L100,0 L100,50 L0,50 Z"/></g>
            <circle id="c" cx="150" cy="150" r="10"/></svg>"#;
        let sp = subpaths(svg, Some("r")).unwrap();
        assert_eq!(sp.len(), 1);
        assert_eq!(sp[0].first(), Some(&(10.0, 20.0)));
        let s = into_box(&sp, [0.0, 0.3, 0.1, 0.4], 0.0);
        let (xs, ys): (Vec<f64>, Vec<f64>) = s[0].iter().map(|p| (p.x, p.y)).unzip();
        let (x0, x1) = (
            xs.iter().copied().fold(f64::MAX, f64::min),
            xs.iter().copied().fold(f64::MIN, f64::max),
        );
        let (y0, y1) = (
            ys.iter().copied().fold(f64::MAX, f64::min),
            ys.iter().copied().fold(f64::MIN, f64::max),
        );
        assert!(
            (x0 - 0.0).abs() < 1e-12 && (x1 - 0.1).abs() < 1e-12,
            "{x0} {x1}"
        );
        // 50 units high at 0.001 m per unit, centred in the 0.1 m of the box
        assert!(
            (y0 - 0.325).abs() < 1e-12 && (y1 - 0.375).abs() < 1e-12,
            "{y0} {y1}"
        );
        // the SVG's top edge (y = 20) is the drawing's top
        assert!((s[0][0].y - 0.375).abs() < 1e-12);
        // the circle (an element usvg turns into Béziers) flattens to a closed polyline of radius 10
        let c = subpaths(svg, Some("c")).unwrap();
        for &(x, y) in &c[0] {
            let r = ((x - 150.0).powi(2) + (y - 150.0).powi(2)).sqrt();
            assert!((r - 10.0).abs() < 0.01, "{r}");
        }
        assert_eq!(
            subpaths(svg, Some("nope")),
            Err("has no element with id \"nope\"".into())
        );
        assert!(
            subpaths("<svg xmlns=\"http://www.w3.org/2000/svg\"/>", None)
                .unwrap_err()
                .contains("no path")
        );
        assert!(
            subpaths("not svg", None)
                .unwrap_err()
                .starts_with("not a readable SVG file")
        );
    }
}
