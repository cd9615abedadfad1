//! Parameter overrides by dotted path, `learning.phi=6` or `initial.q0_deg[2]=70`, applied to
//! the parsed file before anything is built, so that an overridden value is checked exactly as
//! if it had been written in the file.

use crate::error::{InputError, OVERRIDE_SOURCE};

/// One override: a field path (list positions from 1) and a TOML value.
#[derive(Clone, Debug, PartialEq)]
pub struct Override {
    /// As given, for messages and reports: `learning.phi=6`.
    pub text: String,
    /// The field path, e.g. `initial.q0_deg[2]`.
    pub path: String,
    /// The value in TOML syntax, e.g. `6` or `"PI"`.
    pub value_text: String,
    segments: Vec<Segment>,
    value: toml::Value,
}

#[derive(Clone, Debug, PartialEq)]
enum Segment {
    Key(String),
    Index(usize),
}

/// Where overrides come from in messages: the file of an [`InputError`] refusing an override
/// that cannot be read. A front end names it as it takes overrides
/// ([`InputError::line_naming_overrides`]).
pub const SOURCE: &str = OVERRIDE_SOURCE;

impl Override {
    /// Parses `path=value`. The value is TOML (`6`, `1.5`, `[1.0, 2.0]`, `"PI"`, `true`); a bare
    /// word that is not TOML is taken as a string (`learning.law=PI`).
    pub fn parse(text: &str) -> Result<Self, InputError> {
        let bad = |reason: &str| InputError::new(SOURCE, text, "", reason.to_string());
        let Some((path, value)) = text.split_once('=') else {
            return Err(bad("expected PATH=VALUE, e.g. learning.phi=6"));
        };
        let (path, value) = (path.trim(), value.trim());
        let segments = segments(path).ok_or_else(|| {
            bad("the path must be keys joined by '.', with list positions from 1 in brackets, e.g. initial.q0_deg[2]")
        })?;
        if value.is_empty() {
            return Err(bad("no value after '='"));
        }
        let value = match toml::from_str::<toml::Table>(&format!("v = {value}")) {
            Ok(mut t) => t.remove("v").expect("parsed the key v"),
            Err(_) => toml::Value::String(value.to_string()),
        };
        let value_text = value.to_string();
        Ok(Self {
            text: text.to_string(),
            path: path.to_string(),
            value_text,
            segments,
            value,
        })
    }

    /// `learning.trials = n`: a number of trials.
    pub fn trials(n: usize) -> Self {
        Self::parse(&format!("learning.trials={n}")).expect("a dotted path and a count")
    }

    /// Sets the value in `table`, creating tables on the way; a list position must exist.
    pub fn apply(&self, table: &mut toml::Table) -> Result<(), InputError> {
        let mut root = toml::Value::Table(std::mem::take(table));
        let result = self.set(&mut root);
        if let toml::Value::Table(t) = root {
            *table = t;
        }
        result
    }

    fn set(&self, root: &mut toml::Value) -> Result<(), InputError> {
        let fail = |reason: String| InputError {
            set_by: Some(Box::new(self.text.clone())),
            ..InputError::new(SOURCE, &self.path, &self.value_text, reason)
        };
        let mut here = root;
        let mut walked = String::new();
        for seg in &self.segments {
            here = match (here, seg) {
                (toml::Value::Table(t), Segment::Key(key)) => t
                    .entry(key.clone())
                    .or_insert_with(|| toml::Value::Table(toml::Table::new())),
                (toml::Value::Array(a), Segment::Index(i)) => {
                    let len = a.len();
                    match (*i >= 1).then(|| a.get_mut(i - 1)).flatten() {
                        Some(item) => item,
                        None => {
                            return Err(fail(format!(
                                "{walked} has {len} entries; positions count from 1"
                            )));
                        }
                    }
                }
                (_, Segment::Key(k)) => return Err(fail(format!("{walked} has no field `{k}`"))),
                (_, Segment::Index(_)) => return Err(fail(format!("{walked} is not a list"))),
            };
            match seg {
                Segment::Key(key) if walked.is_empty() => walked.push_str(key),
                Segment::Key(key) => {
                    walked.push('.');
                    walked.push_str(key);
                }
                Segment::Index(i) => walked.push_str(&format!("[{i}]")),
            }
        }
        *here = self.value.clone();
        Ok(())
    }
}

/// `a.b[2].c` as keys and positions; `None` if malformed.
fn segments(path: &str) -> Option<Vec<Segment>> {
    let mut out = Vec::new();
    for part in path.split('.') {
        let (key, mut rest) = match part.find('[') {
            Some(i) => (&part[..i], &part[i..]),
            None => (part, ""),
        };
        let key_ok = !key.is_empty()
            && key
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-');
        if !key_ok {
            return None;
        }
        out.push(Segment::Key(key.to_string()));
        while !rest.is_empty() {
            let close = rest.find(']')?;
            let index: usize = rest.get(1..close)?.trim().parse().ok()?;
            out.push(Segment::Index(index));
            rest = &rest[close + 1..];
            if !rest.is_empty() && !rest.starts_with('[') {
                return None;
            }
        }
    }
    Some(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table() -> toml::Table {
        toml::from_str(
            "[learning]\nphi = 8.0\n[initial]\nq0_deg = [1.0, 2.0, 3.0]\n[[robot.joints]]\nmass_kg = 1.0\n[[robot.joints]]\nmass_kg = 2.0\n",
        )
        .unwrap()
    }

    #[test]
    fn sets_scalars_list_entries_and_entries_of_tables_in_lists() {
        let mut t = table();
        for o in [
            "learning.phi=6",
            "initial.q0_deg[2]=70.5",
            "robot.joints[2].mass_kg=3",
            "learning.law=PI",
        ] {
            Override::parse(o).unwrap().apply(&mut t).unwrap();
        }
        assert_eq!(t["learning"]["phi"].as_integer(), Some(6));
        assert_eq!(t["learning"]["law"].as_str(), Some("PI"));
        assert_eq!(t["initial"]["q0_deg"][1].as_float(), Some(70.5));
        assert_eq!(t["robot"]["joints"][1]["mass_kg"].as_integer(), Some(3));
    }

    #[test]
    fn refuses_malformed_paths_and_positions_out_of_range() {
        for bad in ["phi", "learning..phi=1", "a[0x]=1", "learning.phi="] {
            assert!(Override::parse(bad).is_err(), "{bad}");
        }
        let mut t = table();
        let e = Override::parse("initial.q0_deg[4]=1")
            .unwrap()
            .apply(&mut t)
            .unwrap_err();
        assert!(e.reason.contains("has 3 entries"), "{e}");
        let e = Override::parse("initial.q0_deg[0]=1")
            .unwrap()
            .apply(&mut t)
            .unwrap_err();
        assert!(e.reason.contains("count from 1"), "{e}");
        let e = Override::parse("learning.phi.x=1")
            .unwrap()
            .apply(&mut t)
            .unwrap_err();
        assert!(e.reason.contains("has no field `x`"), "{e}");
    }
}
