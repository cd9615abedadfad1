//! The crate's layers hold: every import of every file points down the order written once, in
//! the crate doc's "## Layers" list (`src/lib.rs`), and every module has its place in it.
//!
//! The test reads the sources themselves: each file's `crate::...` and `super::...` paths in
//! code that is not a test (comments, strings and `#[cfg(test)]` items are left out) are
//! resolved to the module they name and checked against the order.

use std::collections::{BTreeMap, BTreeSet};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// A module's path from the crate root: `["canvas", "chart"]`; the root is empty.
type ModPath = Vec<String>;

fn src() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("src")
}

/// The order of `lib.rs`'s "## Layers" list: each listed module (`canvas`, `canvas::font`) and
/// its number among the modules listed under the same parent; modules on one line share it.
fn order(lib: &str) -> BTreeMap<String, usize> {
    let doc = lib
        .lines()
        .map_while(|l| l.strip_prefix("//!"))
        .skip_while(|l| l.trim() != "## Layers")
        .skip(1)
        .take_while(|l| !l.trim_start().starts_with('#'));
    let mut ranks = BTreeMap::new();
    for line in doc {
        let line = line.trim_start();
        let Some((number, rest)) = line.split_once(". ") else {
            continue;
        };
        let Ok(rank) = number.parse::<usize>() else {
            continue;
        };
        let names = rest.split(": ").next().unwrap_or(rest);
        for name in names.split('`').skip(1).step_by(2) {
            ranks.insert(name.to_string(), rank);
        }
    }
    ranks
}

/// The module of a source file: `src/canvas/chart.rs` and `src/canvas/chart/mod.rs` are
/// `canvas::chart`, `src/lib.rs` the root.
fn module_of(file: &Path) -> ModPath {
    let rel = file.strip_prefix(src()).expect("a file of src/");
    let mut parts: ModPath = rel
        .iter()
        .map(|p| p.to_string_lossy().trim_end_matches(".rs").to_string())
        .collect();
    if matches!(parts.last().map(String::as_str), Some("mod" | "lib")) {
        parts.pop();
    }
    parts
}

fn files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).expect("src/ is readable") {
        let path = entry.expect("a directory entry").path();
        if path.is_dir() {
            files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

/// The code of a file without comments and the text of string and character literals (each
/// replaced by spaces, newlines kept, so that byte offsets and lines stay as in the file).
fn code_only(text: &str) -> String {
    let b = text.as_bytes();
    let mut out = b.to_vec();
    let blank = |out: &mut Vec<u8>, from: usize, to: usize| {
        for c in &mut out[from..to] {
            if *c != b'\n' {
                *c = b' ';
            }
        }
    };
    let mut i = 0;
    while i < b.len() {
        let start = i;
        if b[i..].starts_with(b"//") {
            while i < b.len() && b[i] != b'\n' {
                i += 1;
            }
            blank(&mut out, start, i);
        } else if b[i..].starts_with(b"/*") {
            let mut depth = 0;
            while i < b.len() {
                if b[i..].starts_with(b"/*") {
                    depth += 1;
                    i += 2;
                } else if b[i..].starts_with(b"*/") {
                    depth -= 1;
                    i += 2;
                    if depth == 0 {
                        break;
                    }
                } else {
                    i += 1;
                }
            }
            blank(&mut out, start, i);
        } else if b[i] == b'r' && (b[i + 1..].starts_with(b"\"") || b[i + 1..].starts_with(b"#")) {
            // a raw string r"..." or r#"..."#, or an identifier starting with r
            let hashes = b[i + 1..].iter().take_while(|&&c| c == b'#').count();
            if b.get(i + 1 + hashes) != Some(&b'"') || (i > 0 && is_ident(b[i - 1])) {
                i += 1;
                continue;
            }
            let close: Vec<u8> = std::iter::once(b'"')
                .chain(std::iter::repeat_n(b'#', hashes))
                .collect();
            i += 2 + hashes;
            while i < b.len() && !b[i..].starts_with(&close) {
                i += 1;
            }
            i += close.len();
            blank(&mut out, start, i.min(b.len()));
        } else if b[i] == b'"' {
            i += 1;
            while i < b.len() && b[i] != b'"' {
                i += if b[i] == b'\\' { 2 } else { 1 };
            }
            i += 1;
            blank(&mut out, start, i.min(b.len()));
        } else if b[i] == b'\'' {
            // a character literal ('x', '\n', '\u{E000}'), or a lifetime ('a)
            let literal = b.get(i + 1) == Some(&b'\\')
                || (b.get(i + 2) == Some(&b'\'')
                    || std::str::from_utf8(&b[i + 1..(i + 6).min(b.len())])
                        .ok()
                        .and_then(|s| s.chars().next())
                        .is_some_and(|c| {
                            c.len_utf8() > 1 && b.get(i + 1 + c.len_utf8()) == Some(&b'\'')
                        }));
            i += 1;
            if literal {
                while i < b.len() && b[i] != b'\'' {
                    i += if b[i] == b'\\' { 2 } else { 1 };
                }
                i += 1;
                blank(&mut out, start, i.min(b.len()));
            }
        } else {
            i += 1;
        }
    }
    String::from_utf8(out).expect("blanking keeps UTF-8 where it replaces whole literals")
}

fn is_ident(c: u8) -> bool {
    c.is_ascii_alphanumeric() || c == b'_'
}

/// `code` with every `#[cfg(test)]` item blanked out; returns it and the names of the test
/// modules it declares in their own files (`#[cfg(test)] mod tests;`).
fn without_tests(code: &str) -> (String, Vec<String>) {
    let mut out = code.as_bytes().to_vec();
    let mut test_mods = Vec::new();
    let mut from = 0;
    while let Some(at) = code[from..].find("#[cfg(test)]") {
        let start = from + at;
        let b = code.as_bytes();
        let mut i = start + "#[cfg(test)]".len();
        let mut depth = 0i32;
        let item_start = i;
        while i < b.len() {
            match b[i] {
                b'(' | b'[' => depth += 1,
                b')' | b']' => depth -= 1,
                b';' if depth == 0 => {
                    i += 1;
                    break;
                }
                b'{' if depth == 0 => {
                    let mut braces = 0;
                    while i < b.len() {
                        match b[i] {
                            b'{' => braces += 1,
                            b'}' => {
                                braces -= 1;
                                if braces == 0 {
                                    break;
                                }
                            }
                            _ => {}
                        }
                        i += 1;
                    }
                    i += 1;
                    break;
                }
                _ => {}
            }
            i += 1;
        }
        let item = code[item_start..i.min(b.len())].trim();
        let words: Vec<&str> = item.trim_end_matches(';').split_whitespace().collect();
        if item.ends_with(';') && words.len() >= 2 && words[words.len() - 2] == "mod" {
            test_mods.push(words[words.len() - 1].to_string());
        }
        for c in &mut out[start..i.min(b.len())] {
            if *c != b'\n' {
                *c = b' ';
            }
        }
        from = i.min(b.len());
    }
    (String::from_utf8(out).expect("UTF-8"), test_mods)
}

/// One `crate::` or `super::` path of a file, as written, on its line.
struct Import {
    line: usize,
    text: String,
    segments: Vec<String>,
}

/// Every `crate::...` and `super::...` path in `code`, a `use` tree's branches each apart.
fn imports(code: &str) -> Vec<Import> {
    let b = code.as_bytes();
    let mut out = Vec::new();
    for start in 0..b.len() {
        let head = ["crate::", "super::"]
            .iter()
            .any(|h| b[start..].starts_with(h.as_bytes()));
        let boundary = start == 0 || !(is_ident(b[start - 1]) || b[start - 1] == b'$');
        let after_path = start >= 2 && &b[start - 2..start] == b"::";
        if !head || !boundary || after_path {
            continue;
        }
        let mut i = start;
        let line = code[..start].matches('\n').count() + 1;
        for segments in tree(b, &mut i) {
            let text = segments.join("::");
            out.push(Import {
                line,
                text,
                segments,
            });
        }
    }
    out
}

/// The branches of a path or `use` tree starting at `b[*i]`.
fn tree(b: &[u8], i: &mut usize) -> Vec<Vec<String>> {
    let skip = |i: &mut usize| {
        while *i < b.len() && b[*i].is_ascii_whitespace() {
            *i += 1;
        }
    };
    let mut prefix = Vec::new();
    loop {
        skip(i);
        if *i < b.len() && b[*i] == b'{' {
            *i += 1;
            let mut out = Vec::new();
            loop {
                skip(i);
                if *i >= b.len() || b[*i] == b'}' {
                    *i += 1;
                    return out;
                }
                for branch in tree(b, i) {
                    let mut p = prefix.clone();
                    p.extend(branch);
                    out.push(p);
                }
                skip(i);
                if *i < b.len() && b[*i] == b',' {
                    *i += 1;
                }
            }
        }
        let begin = *i;
        while *i < b.len() && is_ident(b[*i]) {
            *i += 1;
        }
        if begin == *i {
            return vec![prefix];
        }
        let ident = String::from_utf8_lossy(&b[begin..*i]).to_string();
        if ident != "self" {
            prefix.push(ident);
        }
        if b[*i..].starts_with(b"::") {
            *i += 2;
        } else {
            // `name as alias`: the alias is no path
            let mut j = *i;
            skip(&mut j);
            if b[j..].starts_with(b"as") && b.get(j + 2).is_some_and(|c| !is_ident(*c)) {
                j += 2;
                skip(&mut j);
                while j < b.len() && is_ident(b[j]) {
                    j += 1;
                }
                *i = j;
            }
            return vec![prefix];
        }
    }
}

/// The module a path in the file of module `from` names: the longest of `modules` the path
/// starts with, once `crate` and `super` are resolved.
fn target(from: &ModPath, segments: &[String], modules: &BTreeSet<ModPath>) -> ModPath {
    let mut base: ModPath = Vec::new();
    let mut rest = segments;
    if rest.first().is_some_and(|s| s == "crate") {
        rest = &rest[1..];
    } else {
        base = from.clone();
        while rest.first().is_some_and(|s| s == "super") {
            base.pop();
            rest = &rest[1..];
        }
    }
    base.extend(rest.iter().cloned());
    (0..=base.len())
        .rev()
        .map(|n| base[..n].to_vec())
        .find(|m| modules.contains(m))
        .unwrap_or_default()
}

fn name(m: &[String]) -> String {
    if m.is_empty() {
        "the crate root (lib.rs)".into()
    } else {
        m.join("::")
    }
}

/// The order of the modules listed under `parent`, as a line: `a < b, c < d`.
fn order_line(ranks: &BTreeMap<String, usize>, parent: &[String]) -> String {
    let mut by_rank: BTreeMap<usize, Vec<&str>> = BTreeMap::new();
    for (module, &rank) in ranks {
        let depth = module.split("::").count();
        if depth == parent.len() + 1 && (parent.is_empty() || module.starts_with(&name(parent))) {
            by_rank.entry(rank).or_default().push(module);
        }
    }
    let layers: Vec<String> = by_rank.values().map(|v| v.join(", ")).collect();
    layers.join("  <  ")
}

const WHY: &str = "Why: the report crate is built in layers, so that a newcomer can read it \
    from the bottom up and change a layer without the ones below it moving. Each module may use \
    only the modules of layers before its own (and its own parts), as the list under \
    \"## Layers\" in src/lib.rs says; that list is the one place the order is written.";

#[test]
fn every_import_points_down_the_layers_of_lib_rs() {
    let lib = std::fs::read_to_string(src().join("lib.rs")).expect("src/lib.rs");
    let ranks = order(&lib);
    assert!(
        ranks.len() >= 10,
        "src/lib.rs: the crate doc's \"## Layers\" list gives {} modules; this test reads the \
         order from it (lines `1. \\`module\\`, \\`module\\`: what it does`, parts indented under \
         their module with full paths such as \\`canvas::font\\`)",
        ranks.len()
    );
    let mut paths = Vec::new();
    files(&src(), &mut paths);
    paths.sort();
    // each file's code without tests, and the modules that are tests
    let mut sources = Vec::new();
    let mut test_modules: BTreeSet<ModPath> = BTreeSet::new();
    for path in &paths {
        let text = std::fs::read_to_string(path).expect("a readable source file");
        let module = module_of(path);
        let (code, tests) = without_tests(&code_only(&text));
        for t in tests {
            let mut m = module.clone();
            m.push(t);
            test_modules.insert(m);
        }
        sources.push((path.clone(), module, code));
    }
    let is_test = |m: &ModPath| test_modules.iter().any(|t| m.starts_with(t));
    sources.retain(|(_, m, _)| !is_test(m));
    let modules: BTreeSet<ModPath> = sources.iter().map(|(_, m, _)| m.clone()).collect();

    let mut problems = Vec::new();
    // every module has its place in the order, and the order names no module that is gone
    for m in modules.iter().filter(|m| !m.is_empty()) {
        if !ranks.contains_key(&name(m)) {
            problems.push(format!(
                "`{}` has no place in the order. Add it to the list under \"## Layers\" in src/lib.rs: in the layer after \
                 the last module it uses, on the line of the modules it sits beside (under its \
                 parent, as `{}`), with what it does.",
                name(m),
                name(m)
            ));
        }
    }
    for listed in ranks.keys() {
        let m: ModPath = listed.split("::").map(String::from).collect();
        if !modules.contains(&m) {
            problems.push(format!(
                "src/lib.rs's order lists `{listed}`, which is no module of the crate (a test \
                 module, or one renamed or removed): take it out of the list or correct its name."
            ));
        }
    }
    for (path, from, code) in &sources {
        let shown = format!(
            "src/{}",
            path.strip_prefix(src()).expect("in src/").display()
        );
        for import in imports(code) {
            let to = target(from, &import.segments, &modules);
            if to == *from || to.starts_with(from) {
                continue; // its own items, or its own parts
            }
            let at = format!("{shown}:{} imports `{}`", import.line, import.text);
            if from.starts_with(&to) {
                problems.push(format!(
                    "{at}, from its own parent `{}`. A module with parts only declares \
                     them and re-exports them; a part that takes something through its parent \
                     hides which part it uses, and the parent re-exporting that part again makes \
                     a circle. Import the part that defines it (`crate::{}::PART::Name` or \
                     `super::PART::Name`).",
                    name(&to),
                    name(&to)
                ));
                continue;
            }
            let common = from.iter().zip(&to).take_while(|(a, b)| a == b).count();
            let (mine, theirs) = (&from[..=common], &to[..=common]);
            let (Some(&r_mine), Some(&r_theirs)) =
                (ranks.get(&name(mine)), ranks.get(&name(theirs)))
            else {
                continue; // reported above as a module with no place in the order
            };
            let line = order_line(&ranks, &from[..common]);
            let order = if common == 0 {
                format!("The order of the crate's modules: {line}.")
            } else {
                format!(
                    "The order of the parts of `{}`: {line}.",
                    name(&from[..common])
                )
            };
            if r_theirs == r_mine {
                problems.push(format!(
                    "{at}: `{}` uses `{}`, and the two share layer {r_mine}. {order} Two \
                     modules of one layer must not use each other, else nothing stops the circle. \
                     Move what both need into a module of an earlier layer, or, if `{}` is built \
                     on `{}`, give it a later layer of its own in src/lib.rs.",
                    name(mine),
                    name(theirs),
                    name(mine),
                    name(theirs)
                ));
            } else if r_theirs > r_mine {
                problems.push(format!(
                    "{at}: `{}` (layer {r_mine}) uses `{}` (layer {r_theirs}), which comes after \
                     it: the import points up the order. {order} Move what `{}` needs from \
                     `{}` down into `{}` or into an earlier layer, or move the code that needs it \
                     up into `{}` or a later layer. If the order itself is wrong, change the list \
                     in src/lib.rs, not this test.",
                    name(mine),
                    name(theirs),
                    name(mine),
                    name(theirs),
                    name(mine),
                    name(theirs)
                ));
            }
        }
    }
    let mut message = String::new();
    for p in &problems {
        let _ = writeln!(message, "\n{p}");
    }
    assert!(
        problems.is_empty(),
        "{} problem(s) with the layers of taskilc-report:\n{message}\n{WHY}",
        problems.len()
    );
}

#[test]
fn the_reader_sees_imports_in_code_only() {
    let text = r##"
use crate::a::{b, c::{self, d}, e as f};
// use crate::comment::x;
let s = "crate::string::x"; let r = r#"super::raw"#; let c = '"'; let l: &'static str = "";
fn f<'a>() { super::e::g(); }
#[cfg(test)]
mod tests { use crate::tested::x; }
#[cfg(test)]
mod more;
"##;
    let (code, tests) = without_tests(&code_only(text));
    let found: Vec<String> = imports(&code).into_iter().map(|i| i.text).collect();
    assert_eq!(
        found,
        [
            "crate::a::b",
            "crate::a::c",
            "crate::a::c::d",
            "crate::a::e",
            "super::e::g"
        ]
    );
    assert_eq!(tests, ["more"]);
}
