//! Input made to hurt (issue 36): an SVG drawing nesting 50 000 groups deep is refused on one
//! line naming the file and the line, quickly, never overflowing the stack; a value of a
//! megabyte is echoed cut, saying how long it was; control bytes in any echoed piece are
//! escaped.

use std::path::Path;
use std::time::{Duration, Instant};
use taskilc_experiment::{InputError, Override, svg};

/// The experiment of `experiments/svg-drawing.toml`, its drawing `drawing.svg`.
fn drawing_experiment(dir: &Path, svg_text: &str) -> std::path::PathBuf {
    let text = include_str!("../../../experiments/svg-drawing.toml")
        .replace("drawings/leaf.svg", "drawing.svg");
    std::fs::write(dir.join("drawing.svg"), svg_text).unwrap();
    let file = dir.join("drawing.toml");
    std::fs::write(&file, text).unwrap();
    file
}

/// An SVG of `depth` nested groups, one a line (`<svg>` at line 1, the first `<g>` at 2), a
/// path in the innermost.
fn deep_svg(depth: usize) -> String {
    let mut s = String::from("<svg xmlns=\"http://www.w3.org/2000/svg\" viewBox=\"0 0 10 10\">\n");
    s.push_str(&"<g>\n".repeat(depth));
    s.push_str("<path d=\"M0,0 L5,5\"/>\n");
    s.push_str(&"</g>\n".repeat(depth));
    s.push_str("</svg>\n");
    s
}

#[test]
fn an_svg_nesting_50000_or_200000_groups_deep_is_refused_quickly() {
    assert_eq!(svg::MAX_DEPTH, 256);
    for depth in [20_000, 50_000, 200_000] {
        let text = deep_svg(depth);
        let started = Instant::now();
        let err = svg::subpaths(&text, None).unwrap_err();
        let took = started.elapsed();
        // the 257th element is the 256th <g>, at line 257
        assert_eq!(err, "nests deeper than 256 elements at line 257: not read");
        assert!(took < Duration::from_secs(1), "{depth}: {took:?}");
        eprintln!(
            "SVG {depth} deep ({} bytes): refused in {took:?}",
            text.len()
        );
    }
    // as deep as allowed (the <svg>, 254 groups, the path): read on a test's thread, its one
    // path drawn
    let strokes = svg::subpaths(&deep_svg(254), None).unwrap();
    assert_eq!(strokes.len(), 1);
    let err = svg::subpaths(&deep_svg(255), None).unwrap_err();
    assert_eq!(err, "nests deeper than 256 elements at line 257: not read");
}

#[test]
fn an_entity_holding_elements_is_refused() {
    // each use of &g; would open 100 groups where it stands
    let svg_text = format!(
        "<?xml version=\"1.0\"?>\n<!DOCTYPE svg [\n<!ENTITY ns \"http://www.w3.org/2000/svg\">\n\
         <!ENTITY g '{}{}'>\n]>\n<svg xmlns=\"&ns;\">&g;&g;</svg>\n",
        "<g>".repeat(100),
        "</g>".repeat(100)
    );
    let err = svg::subpaths(&svg_text, None).unwrap_err();
    assert_eq!(
        err,
        "not a readable SVG file: at line 2: an entity holding elements is refused"
    );
    // an entity of text, as drawing programs declare their namespaces: read
    let svg_text = "<?xml version=\"1.0\"?>\n<!DOCTYPE svg [\n<!ENTITY ns \"http://www.w3.org/2000/svg\">\n]>\n\
                    <svg xmlns=\"&ns;\" viewBox=\"0 0 10 10\"><path d=\"M0,0 L5,5\"/></svg>\n";
    assert_eq!(svg::subpaths(svg_text, None).unwrap().len(), 1);
}

#[test]
fn an_experiment_drawing_a_deep_svg_names_the_drawing() {
    let dir = tempfile::tempdir().unwrap();
    let file = drawing_experiment(dir.path(), &deep_svg(50_000));
    let started = Instant::now();
    let err = taskilc_experiment::load(Some(&file), &[]).unwrap_err();
    assert!(started.elapsed() < Duration::from_secs(2));
    let line = err.to_string();
    assert!(!line.contains('\n'), "{line}");
    assert!(
        line.ends_with("drawing.svg: nests deeper than 256 elements at line 257: not read"),
        "{line}"
    );
}

#[test]
fn a_megabyte_value_is_echoed_cut_with_its_length() {
    let huge = "x".repeat(1 << 20);
    // a learning law of a megabyte: the TOML message quotes it, cut
    let text = include_str!("../../../experiments/lissajous.toml").replacen(
        "law = \"D\"",
        &format!("law = \"{huge}\""),
        1,
    );
    assert!(text.contains(&huge));
    let line = taskilc_experiment::parse(&text, "big.toml")
        .unwrap_err()
        .to_string();
    assert!(line.len() < 1000, "{} bytes", line.len());
    assert!(line.contains("… (1048576 characters)"), "{line}");
    assert!(line.starts_with("big.toml: learning.law"), "{line}");
    // as an override: the value, and the override that set it, cut
    let o = Override::parse(&format!("learning.law=\"{huge}\"")).unwrap();
    let source = taskilc_experiment::Source::preset("lissajous").unwrap();
    let line = source.load(&[o]).unwrap_err().to_string();
    assert!(line.len() < 1000, "{} bytes: {}", line.len(), &line[..300]);
    assert!(line.contains("characters)"), "{line}");
    // a built-in experiment of a megabyte's name
    let line = taskilc_experiment::Source::preset(&huge)
        .unwrap_err()
        .to_string();
    assert!(line.len() < 1000, "{} bytes", line.len());
    assert!(line.contains("… (1048578 characters)"), "{line}");
    // cut on a character boundary, the length within 80 characters
    let wide = "é".repeat(300);
    let e = InputError::new("f.toml", "name", &wide, "is refused");
    assert_eq!(
        e.to_string(),
        format!(
            "f.toml: name = {}… (300 characters): is refused",
            "é".repeat(62)
        )
    );
    assert_eq!(e.value.chars().count(), 80);
    // a value of up to 200 characters is cut as before, without its length
    let e = InputError::new("f.toml", "name", "y".repeat(120), "is refused");
    assert_eq!(
        e.to_string(),
        format!("f.toml: name = {}…: is refused", "y".repeat(79))
    );
}

#[test]
fn control_characters_in_every_echoed_piece_are_escaped() {
    let e = InputError::new(
        "log\u{1b}[2J.csv",
        "trial log.\u{1b}]0;owned\u{7}[1]",
        "\"\u{1b}\"",
        "is not a number\r",
    );
    let line = e.to_string();
    assert!(!line.chars().any(char::is_control), "{line:?}");
    assert_eq!(
        line,
        "log\\u{1b}[2J.csv: trial log.\\u{1b}]0;owned\\u{7}[1] = \"\\u{1b}\": is not a number\\r"
    );
}
