//! The core's architecture, checked: its modules follow the pipeline written once in the crate
//! documentation (`src/lib.rs`, the line `math -> error -> ... `), every import pointing down
//! the order, and no two source files import each other, directly or round a circle.
//!
//! The check reads the source: every `crate::` and `super::` path in code that is not a test
//! (comments, `#[cfg(test)]` items and test-only files are skipped), resolved to the file that
//! defines it (through a module's `pub use` re-exports).

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// One source file: its module path (`["sim", "kernels", "planar"]`) and the module paths its
/// code names, each with the line it is on.
struct Source {
    file: String,
    module: Vec<String>,
    paths: Vec<(Vec<String>, usize)>,
    /// Names a module re-exports from its children: `pub use child::{A, B}` (A -> child).
    reexports: BTreeMap<String, String>,
}

fn src_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("src")
}

/// The layer order from the crate documentation.
fn layer_order() -> Vec<String> {
    let lib = std::fs::read_to_string(src_dir().join("lib.rs")).expect("src/lib.rs");
    let line = lib
        .lines()
        .filter_map(|l| l.strip_prefix("//!"))
        .map(str::trim)
        .find(|l| l.starts_with("math -> "))
        .expect("src/lib.rs's documentation has the layer order, a line `math -> error -> ...`");
    let order: Vec<String> = line.split("->").map(|s| s.trim().to_string()).collect();
    assert!(
        order.iter().all(|l| !l.is_empty()),
        "the layer order in src/lib.rs must stay on one line: `{line}`"
    );
    order
}

/// `text` with comments and string literals blanked (lines kept).
fn strip_comments(text: &str) -> String {
    let b = text.as_bytes();
    let mut out = String::with_capacity(text.len());
    let mut i = 0;
    while i < b.len() {
        if b[i..].starts_with(b"//") {
            while i < b.len() && b[i] != b'\n' {
                i += 1;
            }
        } else if b[i..].starts_with(b"/*") {
            while i < b.len() && !b[i..].starts_with(b"*/") {
                if b[i] == b'\n' {
                    out.push('\n');
                }
                i += 1;
            }
            i += 2;
        } else if b[i] == b'"' || (b[i] == b'r' && b.get(i + 1) == Some(&b'"')) {
            // a string literal: blanked, its newlines kept
            if b[i] == b'r' {
                i += 1;
            }
            i += 1;
            while i < b.len() && b[i] != b'"' {
                if b[i] == b'\\' {
                    i += 1;
                }
                if b.get(i) == Some(&b'\n') {
                    out.push('\n');
                }
                i += 1;
            }
            i += 1;
            out.push_str("\"\"");
        } else if b[i] == b'\'' && b.get(i + 2) == Some(&b'\'') {
            // a char literal such as '{'
            out.push_str("' '");
            i += 3;
        } else {
            out.push(b[i] as char);
            i += 1;
        }
    }
    out
}

/// `code` with every `#[cfg(test)]` item blanked (lines kept), and the names of the test-only
/// child modules it declares (`#[cfg(test)] mod tests;`).
fn strip_tests(code: &str) -> (String, Vec<String>) {
    let mut out = code.to_string();
    let mut test_children = Vec::new();
    let mut from = 0;
    while let Some(at) = out[from..].find("#[cfg(test)]") {
        let start = from + at;
        let rest = &out[start + "#[cfg(test)]".len()..];
        let item = start + "#[cfg(test)]".len() + (rest.len() - rest.trim_start().len());
        let bytes = out.as_bytes();
        // the item ends at its first `;` before any `{`, or at the `}` that closes its body
        let mut j = item;
        let mut depth = 0usize;
        while j < bytes.len() {
            match bytes[j] {
                b';' if depth == 0 => break,
                b'{' => depth += 1,
                b'}' => {
                    depth -= 1;
                    if depth == 0 {
                        break;
                    }
                }
                _ => {}
            }
            j += 1;
        }
        let text = &out[item..=j.min(bytes.len() - 1)];
        if let Some(name) = text.strip_prefix("mod ").and_then(|t| t.strip_suffix(';')) {
            test_children.push(name.trim().to_string());
        }
        let blank: String = out[start..=j.min(bytes.len() - 1)]
            .chars()
            .map(|c| if c == '\n' { '\n' } else { ' ' })
            .collect();
        out.replace_range(start..=j.min(bytes.len() - 1), &blank);
        from = start + blank.len();
    }
    (out, test_children)
}

fn is_ident(c: u8) -> bool {
    c.is_ascii_alphanumeric() || c == b'_'
}

/// Parses a use tree at `b[i..]` (after `crate::` or `super::`): `a::b::{c, d::e}`, returning
/// every full path and the index after it.
fn use_tree(b: &[u8], mut i: usize, prefix: &[String], out: &mut Vec<Vec<String>>) -> usize {
    let mut path = prefix.to_vec();
    loop {
        while i < b.len() && b[i].is_ascii_whitespace() {
            i += 1;
        }
        if i < b.len() && b[i] == b'{' {
            i += 1;
            loop {
                i = use_tree(b, i, &path, out);
                while i < b.len() && (b[i].is_ascii_whitespace() || b[i] == b',') {
                    i += 1;
                }
                if i >= b.len() || b[i] == b'}' {
                    return i + 1;
                }
            }
        }
        let start = i;
        while i < b.len() && is_ident(b[i]) {
            i += 1;
        }
        if start == i {
            out.push(path);
            return i;
        }
        path.push(String::from_utf8_lossy(&b[start..i]).into_owned());
        if b[i..].starts_with(b"::") {
            i += 2;
        } else {
            out.push(path);
            return i;
        }
    }
}

fn read_sources() -> Vec<Source> {
    read_sources_in(&src_dir())
}

/// The sources of the crate whose source folder is `root`.
fn read_sources_in(root: &Path) -> Vec<Source> {
    let root = root.to_path_buf();
    let mut files = Vec::new();
    let mut stack = vec![root.clone()];
    while let Some(dir) = stack.pop() {
        for entry in std::fs::read_dir(&dir).expect("readable src") {
            let p = entry.expect("entry").path();
            if p.is_dir() {
                stack.push(p);
            } else if p.extension().is_some_and(|e| e == "rs") {
                files.push(p);
            }
        }
    }
    files.sort();
    let mut sources = Vec::new();
    let mut test_only: BTreeSet<PathBuf> = BTreeSet::new();
    let module_of = |p: &PathBuf| -> Vec<String> {
        let rel = p.strip_prefix(&root).expect("under src");
        let mut module: Vec<String> = rel
            .with_extension("")
            .iter()
            .map(|s| s.to_string_lossy().into_owned())
            .collect();
        if matches!(
            module.last().map(String::as_str),
            Some("mod" | "lib" | "main")
        ) {
            module.pop();
        }
        module
    };
    let modules: BTreeSet<Vec<String>> = files.iter().map(module_of).collect();
    for p in &files {
        let rel = p.strip_prefix(&root).expect("under src");
        let module = module_of(p);
        let text = std::fs::read_to_string(p).expect("readable source");
        let (code, tests) = strip_tests(&strip_comments(&text));
        let dir = if rel
            .file_name()
            .is_some_and(|f| f == "mod.rs" || f == "lib.rs" || f == "main.rs")
        {
            p.parent().expect("dir").to_path_buf()
        } else {
            p.with_extension("")
        };
        for t in tests {
            test_only.insert(dir.join(format!("{t}.rs")));
            test_only.insert(dir.join(&t).join("mod.rs"));
        }
        let b = code.as_bytes();
        let mut paths = Vec::new();
        let mut reexports = BTreeMap::new();
        // inline modules (`mod planar { .. }`) shift what `super` means inside them
        let mut inline: Vec<(String, usize)> = Vec::new();
        let mut depth = 0usize;
        let mut i = 0;
        let line_of = |i: usize| code[..i].matches('\n').count() + 1;
        while i < b.len() {
            let boundary = i == 0 || !is_ident(b[i - 1]) && b[i - 1] != b':';
            if b[i] == b'{' {
                depth += 1;
            } else if b[i] == b'}' {
                depth = depth.saturating_sub(1);
                if inline.last().is_some_and(|(_, d)| *d == depth) {
                    inline.pop();
                }
            }
            if boundary && b[i..].starts_with(b"mod ") {
                let mut j = i + 4;
                while j < b.len() && is_ident(b[j]) {
                    j += 1;
                }
                let name = String::from_utf8_lossy(&b[i + 4..j]).into_owned();
                let mut k = j;
                while k < b.len() && b[k].is_ascii_whitespace() {
                    k += 1;
                }
                if b.get(k) == Some(&b'{') {
                    inline.push((name, depth));
                }
            }
            let here: Vec<String> = module
                .iter()
                .cloned()
                .chain(inline.iter().map(|(n, _)| n.clone()))
                .collect();
            if boundary && b[i..].starts_with(b"pub use ") && inline.is_empty() {
                // a re-export of a child's items: `pub use child::{A, B};`
                let mut found = Vec::new();
                let end = use_tree(b, i + 8, &[], &mut found);
                for f in found {
                    if f.len() >= 2 && !matches!(f[0].as_str(), "crate" | "super" | "self") {
                        reexports.insert(f.last().expect("name").clone(), f[0].clone());
                    }
                }
                i = end;
                continue;
            }
            // a path relative to this module: `self::x`, or `child::x` naming a child module
            if boundary && is_ident(b[i]) && !b[i].is_ascii_digit() {
                let mut j = i;
                while j < b.len() && is_ident(b[j]) {
                    j += 1;
                }
                let word = String::from_utf8_lossy(&b[i..j]).into_owned();
                let child = here
                    .iter()
                    .cloned()
                    .chain([word.clone()])
                    .collect::<Vec<_>>();
                if b[j..].starts_with(b"::") && (word == "self" || modules.contains(&child)) {
                    let line = line_of(i);
                    let start = if word == "self" { j + 2 } else { i };
                    let mut found = Vec::new();
                    i = use_tree(b, start, &here, &mut found);
                    paths.extend(found.into_iter().map(|p| (p, line)));
                    continue;
                }
            }
            if boundary && (b[i..].starts_with(b"crate::") || b[i..].starts_with(b"super::")) {
                let line = line_of(i);
                let mut base: Vec<String> = Vec::new();
                let mut j = i;
                if b[i..].starts_with(b"crate::") {
                    j += 7;
                } else {
                    base = here.clone();
                    while b[j..].starts_with(b"super::") {
                        base.pop();
                        j += 7;
                    }
                }
                let mut found = Vec::new();
                i = use_tree(b, j, &base, &mut found);
                paths.extend(found.into_iter().map(|p| (p, line)));
                continue;
            }
            i += 1;
        }
        sources.push(Source {
            file: rel.to_string_lossy().into_owned(),
            module,
            paths,
            reexports,
        });
    }
    sources.retain(|s| !test_only.contains(&root.join(&s.file)));
    sources
}

/// The file that defines `path` (a module path from the crate root), following re-exports.
fn resolve<'a>(sources: &'a [Source], path: &[String]) -> Option<&'a Source> {
    let module_of = |m: &[String]| sources.iter().find(|s| s.module == m);
    let mut at = module_of(&[])?;
    for (k, seg) in path.iter().enumerate() {
        let deeper: Vec<String> = path[..=k].to_vec();
        if let Some(s) = module_of(&deeper) {
            at = s;
            continue;
        }
        if let Some(child) = at.reexports.get(seg) {
            let mut m = at.module.clone();
            m.push(child.clone());
            if let Some(s) = module_of(&m) {
                return Some(s);
            }
        }
        return Some(at);
    }
    Some(at)
}

#[test]
fn every_import_points_down_the_layer_order() {
    let order = layer_order();
    let sources = read_sources();
    let rank = |m: &str| order.iter().position(|l| l == m);
    let mut wrong = Vec::new();
    for s in &sources {
        let Some(own) = s.module.first() else {
            continue; // lib.rs
        };
        let Some(own_rank) = rank(own) else {
            wrong.push(format!(
                "src/{}: the module `{own}` is not in the layer order of src/lib.rs ({}); add it where it belongs",
                s.file,
                order.join(" -> ")
            ));
            continue;
        };
        for (p, line) in &s.paths {
            // a name the crate root re-exports (`crate::Experiment`) counts as its module's
            let top = match p.first() {
                Some(top) if rank(top).is_some() => top.clone(),
                Some(_) => match resolve(&sources, p).and_then(|t| t.module.first()) {
                    Some(m) => m.clone(),
                    None => continue,
                },
                None => continue,
            };
            let top = &top;
            match rank(top) {
                Some(r) if r > own_rank => wrong.push(format!(
                    "src/{}:{line}: `{}` imports `crate::{}`, a layer above it: `{top}` comes after `{own}` in {}. Move what `{own}` needs from `{top}` down into `{own}` or a layer below, or pass it in as a parameter",
                    s.file,
                    s.module.join("::"),
                    p.join("::"),
                    order.join(" -> ")
                )),
                _ => {}
            }
        }
    }
    assert!(wrong.is_empty(), "\n{}\n", wrong.join("\n"));
}

/// The circles of files that import each other, each as its sorted files.
fn file_circles(sources: &[Source]) -> Vec<Vec<String>> {
    let index: BTreeMap<&str, usize> = sources
        .iter()
        .enumerate()
        .map(|(i, s)| (s.file.as_str(), i))
        .collect();
    let edges: Vec<BTreeSet<usize>> = sources
        .iter()
        .map(|s| {
            s.paths
                .iter()
                .filter_map(|(p, _)| resolve(sources, p))
                .map(|t| index[t.file.as_str()])
                .filter(|&t| sources[t].file != s.file)
                .collect()
        })
        .collect();
    // Tarjan's strongly connected components
    struct State {
        index: Vec<Option<usize>>,
        low: Vec<usize>,
        on: Vec<bool>,
        stack: Vec<usize>,
        next: usize,
        out: Vec<Vec<usize>>,
    }
    fn visit(v: usize, e: &[BTreeSet<usize>], st: &mut State) {
        st.index[v] = Some(st.next);
        st.low[v] = st.next;
        st.next += 1;
        st.stack.push(v);
        st.on[v] = true;
        for &w in &e[v] {
            match st.index[w] {
                None => {
                    visit(w, e, st);
                    st.low[v] = st.low[v].min(st.low[w]);
                }
                Some(iw) if st.on[w] => st.low[v] = st.low[v].min(iw),
                _ => {}
            }
        }
        if Some(st.low[v]) == st.index[v] {
            let mut c = Vec::new();
            loop {
                let w = st.stack.pop().expect("on the stack");
                st.on[w] = false;
                c.push(w);
                if w == v {
                    break;
                }
            }
            if c.len() > 1 {
                st.out.push(c);
            }
        }
    }
    let n = sources.len();
    let mut st = State {
        index: vec![None; n],
        low: vec![0; n],
        on: vec![false; n],
        stack: Vec::new(),
        next: 0,
        out: Vec::new(),
    };
    for v in 0..n {
        if st.index[v].is_none() {
            visit(v, &edges, &mut st);
        }
    }
    let mut circles: Vec<Vec<String>> = st
        .out
        .into_iter()
        .map(|c| {
            let mut files: Vec<String> = c.into_iter().map(|i| sources[i].file.clone()).collect();
            files.sort();
            files
        })
        .collect();
    circles.sort();
    circles
}

#[test]
fn no_two_files_import_each_other() {
    let sources = read_sources();
    let circles = file_circles(&sources);
    let shown: Vec<String> = circles.iter().map(|c| c.join(" <-> ")).collect();
    assert!(
        circles.is_empty(),
        "files that import each other, round a circle (each file should only import files that do not import it back; move what both need into a file of its own below them):\n{}\n",
        shown.join("\n")
    );
}

/// The rule holds in every crate of the workspace, not only in the core: the crates beside this
/// one are read from their source folders.
#[test]
fn no_crate_of_the_workspace_has_files_that_import_each_other() {
    let crates = Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("crates/");
    let mut found = Vec::new();
    let mut dirs: Vec<PathBuf> = std::fs::read_dir(crates)
        .expect("crates/ readable")
        .map(|e| e.expect("entry").path().join("src"))
        .filter(|p| p.is_dir())
        .collect();
    dirs.sort();
    assert!(dirs.len() >= 9, "the workspace's crates: {dirs:?}");
    for dir in dirs {
        let name = dir
            .parent()
            .and_then(|p| p.file_name())
            .expect("a crate's folder");
        for circle in file_circles(&read_sources_in(&dir)) {
            found.push(format!(
                "{}: {}",
                name.to_string_lossy(),
                circle.join(" <-> ")
            ));
        }
    }
    assert!(
        found.is_empty(),
        "files that import each other, round a circle (move what both need into a file of its own below them):\n{}\n",
        found.join("\n")
    );
}

#[test]
fn the_checker_sees_imports_through_braces_super_and_reexports() {
    let sources = read_sources();
    let find = |f: &str| sources.iter().find(|s| s.file == f).expect(f);
    // lib.rs re-exports from its children; a child's path resolves through them
    let model = resolve(&sources, &["model".into(), "JointVector".into()]).expect("resolves");
    assert_eq!(model.file, "model/jvec.rs");
    // nothing in a `#[cfg(test)]` block or a comment is an import
    let text = "use crate::a::b; // crate::c::d\n#[cfg(test)]\nmod tests { use crate::e::f; }\n";
    let (code, _) = strip_tests(&strip_comments(text));
    assert!(
        code.contains("crate::a::b") && !code.contains("crate::c") && !code.contains("crate::e")
    );
    // a use tree with braces names each path
    let mut found = Vec::new();
    use_tree(b"a::{b, c::{d, e}}", 0, &[], &mut found);
    let joined: Vec<String> = found.iter().map(|p| p.join("::")).collect();
    assert_eq!(joined, ["a::b", "a::c::d", "a::c::e"]);
    assert!(!find("lib.rs").reexports.is_empty());
}
