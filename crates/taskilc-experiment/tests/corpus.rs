//! A corpus of bad experiment files, made by breaking every field of the paper's files in every
//! way a person or a program might: each is refused with one line naming the file and a field,
//! never a panic, and a refusal's value is cut to a readable length.

use taskilc_experiment::parse;

const FILES: [(&str, &str); 3] = [
    (
        "lissajous",
        include_str!("../../../experiments/lissajous.toml"),
    ),
    (
        "triangle",
        include_str!("../../../experiments/triangle.toml"),
    ),
    (
        "handwriting-circle",
        include_str!("../../../experiments/handwriting-circle.toml"),
    ),
];

/// Values that no numeric field of an experiment accepts everywhere, in TOML.
const BAD_NUMBERS: [&str; 7] = ["nan", "inf", "-inf", "-1.0", "1e308", "\"x\"", "[1.0]"];

/// Each `key = value` line of `text` whose value is a number or a list of numbers, as (line
/// index, key, value).
fn numeric_lines(text: &str) -> Vec<(usize, String, String)> {
    text.lines()
        .enumerate()
        .filter_map(|(i, line)| {
            let code = line.split('#').next()?.trim();
            let (key, value) = code.split_once('=')?;
            let (key, value) = (key.trim(), value.trim());
            let numeric = value
                .trim_start_matches('[')
                .chars()
                .next()
                .is_some_and(|c| c.is_ascii_digit() || c == '-' || c == '[');
            numeric.then(|| (i, key.to_string(), value.to_string()))
        })
        .collect()
}

fn replace_line(text: &str, index: usize, new: &str) -> String {
    let mut lines: Vec<&str> = text.lines().collect();
    lines[index] = new;
    lines.join("\n") + "\n"
}

#[test]
fn every_broken_field_is_refused_on_one_line_without_a_panic() {
    let mut cases = 0;
    let mut refused = 0;
    for (name, text) in FILES {
        for (index, key, value) in numeric_lines(text) {
            let lists = value.starts_with('[');
            let mut variants: Vec<String> = BAD_NUMBERS.iter().map(|v| v.to_string()).collect();
            if lists {
                // a list with an entry broken, one too many and one too few, and empty
                let inner = value.trim_start_matches('[').trim_end_matches(']');
                let items: Vec<&str> = inner.split(',').map(str::trim).collect();
                if !items[0].starts_with('[') {
                    for bad in ["nan", "-1e9", "\"a\""] {
                        let mut broken = items.clone();
                        let last = broken.len() - 1;
                        broken[last] = bad;
                        variants.push(format!("[{}]", broken.join(", ")));
                    }
                    variants.push(format!("[{}, {}]", inner, items[0]));
                    variants.push(format!("[{}]", items[1..].join(", ")));
                    variants.push("[]".into());
                }
            }
            for v in variants {
                let broken = replace_line(text, index, &format!("{key} = {v}"));
                cases += 1;
                let result = std::panic::catch_unwind(|| parse(&broken, "bad.toml"));
                let outcome = result.unwrap_or_else(|_| panic!("{name}: {key} = {v}: panicked"));
                match outcome {
                    Err(e) => {
                        refused += 1;
                        let line = e.to_string();
                        assert_eq!(line.lines().count(), 1, "{name}: {key} = {v}: {line}");
                        assert!(line.starts_with("bad.toml: "), "{line}");
                        assert!(!e.path.is_empty() || e.line.is_some(), "{line}");
                        assert!(e.value.chars().count() <= 80, "{line}");
                    }
                    Ok(l) => {
                        // some breaks are legal values (e.g. a larger gain): the experiment
                        // then must be valid by the core's rules
                        l.experiment.validate().unwrap();
                    }
                }
            }
        }
    }
    eprintln!("{cases} broken files, {refused} refused, the rest valid experiments");
    assert!(cases >= 300, "{cases} cases");
    assert!(refused * 10 >= cases * 9, "{refused} of {cases} refused");
}

#[test]
fn broken_syntax_and_structure_are_refused_with_a_line() {
    let text = FILES[0].1;
    let cases = [
        text.replacen("[control]", "[control", 1),
        text.replacen("k_npm = 10.0", "k_npm = ", 1),
        text.replacen("k_npm = 10.0", "k_npm = 10.0\nk_npm = 11.0", 1),
        text.replacen("[learning]", "[learning]\n[learning]", 1),
        format!("{text}\n[robot]\nkind = \"planar\"\n"),
        format!("{text}\"unterminated"),
        text.replacen("name = \"lissajous\"", "name = 5", 1),
        text.replacen("name = \"lissajous\"", "name = \"../escape\"", 1),
        text.replacen("name = \"lissajous\"", "", 1),
        text.replacen("[motion.lissajous]", "[motion.spiral]", 1),
        text.replacen("law = \"D\"", "law = 3", 1),
        text.replacen("timing = \"min-jerk\"", "timing = [\"min-jerk\"]", 1),
        text.replacen("trials = 10", "trials = 10.5", 1),
        text.replacen("trials = 10", "trials = 99999999999999999999", 1),
        String::new(),
        "\u{feff}garbage".to_string(),
        "[robot]\nkind = \"planar\"\n".to_string(),
    ];
    for (i, broken) in cases.iter().enumerate() {
        let e = parse(broken, "bad.toml").expect_err("refused");
        let line = e.to_string();
        assert_eq!(line.lines().count(), 1, "case {i}: {line}");
        assert!(line.starts_with("bad.toml: "), "case {i}: {line}");
    }
}
