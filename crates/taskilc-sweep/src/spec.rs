//! The sweep file: a base experiment, fixed overrides, a full-factorial grid and an optional
//! seeded Monte Carlo, each parameter named by its dotted path in the experiment file.
//!
//! ```toml
//! base = "lissajous.toml"            # an experiment file (relative to this file) or a built-in name
//! trials = 10                        # optional: learning.trials for every case
//! [set]                              # optional: fixed overrides
//! "initial.solve" = "nearest"
//! [grid]                             # full factorial, the last axis varying fastest
//! "learning.phi" = { from = 0.5, to = 16.0, steps = 32 }
//! "control.zeta1" = [0.5, 1.0, 1.5]
//! [random]                           # optional Monte Carlo, every grid point times `samples`
//! samples = 1000
//! seed = 7
//! "plant.mass_scale" = { normal = [1.0, 0.1] }
//! "initial.q0_deg[2]" = { uniform = [70.0, 80.0] }
//! ```

use std::path::Path;
use taskilc_experiment::{InputError, Override, Source};

/// A grid axis: a parameter and its values, in order.
#[derive(Clone, Debug, PartialEq)]
pub struct Axis {
    /// The parameter's path in the experiment file.
    pub path: String,
    /// Its values.
    pub values: Vec<toml::Value>,
}

/// A Monte Carlo distribution.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Distribution {
    /// Normal with mean and standard deviation.
    Normal {
        /// Mean.
        mean: f64,
        /// Standard deviation, positive.
        sd: f64,
    },
    /// Uniform on [lo, hi).
    Uniform {
        /// Lower bound.
        lo: f64,
        /// Upper bound, above `lo`.
        hi: f64,
    },
}

/// A parameter drawn at random in each Monte Carlo sample.
#[derive(Clone, Debug, PartialEq)]
pub struct Draw {
    /// The parameter's path in the experiment file.
    pub path: String,
    /// Its distribution.
    pub dist: Distribution,
}

/// `[random]`: how many samples, the seed, the draws (in the file's order).
#[derive(Clone, Debug, PartialEq)]
pub struct Random {
    /// Samples per grid point.
    pub samples: usize,
    /// Seed of the draws.
    pub seed: u64,
    /// The parameters drawn.
    pub draws: Vec<Draw>,
}

/// A parsed sweep file with its base experiment.
#[derive(Clone, Debug)]
pub struct Sweep {
    /// The sweep file's name, in messages.
    pub name: String,
    /// The sweep file's text (part of the fingerprint of its shards).
    pub text: String,
    /// The base experiment.
    pub base: Source,
    /// Fixed overrides.
    pub set: Vec<Override>,
    /// The grid, the last axis varying fastest.
    pub grid: Vec<Axis>,
    /// The Monte Carlo, if any.
    pub random: Option<Random>,
    /// Each case's convergence certificate too, linearised about its first trial
    /// ([`taskilc::analysis::certificate`]): `certify = true`.
    pub certify: bool,
    /// Cases listed one by one instead of a grid (a benchmark's cells): built in code, not
    /// read from a sweep file.
    pub listed: Option<Listed>,
}

/// Cases listed one by one: their columns' names, and for each case its values in those
/// columns and its overrides (after the sweep's fixed ones).
#[derive(Clone, Debug, PartialEq)]
pub struct Listed {
    /// The columns' names.
    pub columns: Vec<String>,
    /// Each case's values (one per column) and overrides.
    pub cases: Vec<(Vec<toml::Value>, Vec<Override>)>,
}

/// Most cases a sweep may have.
pub const MAX_CASES: usize = 10_000_000;

fn err(file: &str, path: &str, value: impl std::fmt::Display, reason: &str) -> InputError {
    InputError::new(file, path, value, reason)
}

fn number(v: &toml::Value) -> Option<f64> {
    v.as_float().or_else(|| v.as_integer().map(|i| i as f64))
}

/// The pair `[a, b]` of numbers, or `None`.
fn pair(v: &toml::Value) -> Option<(f64, f64)> {
    let a = v.as_array()?;
    match a.as_slice() {
        [x, y] => Some((number(x)?, number(y)?)),
        _ => None,
    }
}

impl Sweep {
    /// Reads and checks a sweep file; its `base` is found next to it, or is a built-in name.
    pub fn load(path: &Path) -> Result<Self, InputError> {
        let name = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| {
            InputError::about(&name, "", format!("cannot read the sweep file: {e}"))
        })?;
        let dir = path.parent().unwrap_or(Path::new("."));
        Self::parse(&text, &name, dir)
    }

    /// Parses and checks sweep text named `name`, whose `base` file is relative to `dir`.
    pub fn parse(text: &str, name: &str, dir: &Path) -> Result<Self, InputError> {
        let table: toml::Table = toml::from_str(text).map_err(|e| {
            InputError::about(name, "", format!("not a TOML file: {}", e.message()))
        })?;
        for key in table.keys() {
            if !["base", "trials", "certify", "set", "grid", "random"].contains(&key.as_str()) {
                return Err(err(
                    name,
                    key,
                    "",
                    "unknown field: a sweep file has base, trials, certify, [set], [grid] and [random]",
                ));
            }
        }
        let base = match table.get("base") {
            Some(toml::Value::String(b)) => {
                let file = dir.join(b);
                if file.exists() || b.ends_with(".toml") {
                    Source::file(&file).map_err(|e| err(name, "base", b, &e.to_string()))?
                } else {
                    Source::preset(b).map_err(|e| err(name, "base", b, &e.reason))?
                }
            }
            Some(v) => {
                return Err(err(
                    name,
                    "base",
                    v,
                    "must be a file name or a built-in name",
                ));
            }
            None => {
                return Err(InputError::about(
                    name,
                    "base",
                    "missing: the experiment the cases vary (a file next to the sweep file, or a built-in name)",
                ));
            }
        };
        let mut set = Vec::new();
        if let Some(t) = table.get("trials") {
            match t.as_integer() {
                Some(n) if n >= 1 => set.push(Override::trials(n as usize)),
                _ => {
                    return Err(err(
                        name,
                        "trials",
                        t,
                        "must be a whole number of at least 1",
                    ));
                }
            }
        }
        let as_table = |key: &str| -> Result<Option<&toml::Table>, InputError> {
            match table.get(key) {
                None => Ok(None),
                Some(toml::Value::Table(t)) => Ok(Some(t)),
                Some(v) => Err(err(name, key, v, "must be a table")),
            }
        };
        let parse_override = |field: &str, path: &str, v: &toml::Value| {
            Override::parse(&format!("{path}={v}")).map_err(|e| err(name, field, v, &e.reason))
        };
        if let Some(t) = as_table("set")? {
            for (path, v) in t {
                set.push(parse_override(&format!("set.\"{path}\""), path, v)?);
            }
        }
        // the Monte Carlo first: its samples, and each axis' length, are checked against
        // MAX_CASES before any axis is built (a range of 10^9 steps is refused, not allocated)
        let random = match as_table("random")? {
            None => None,
            Some(t) => Some(random(name, t)?),
        };
        let mut cases = random.as_ref().map_or(1, |r| r.samples);
        let mut grid = Vec::new();
        if let Some(t) = as_table("grid")? {
            for (path, v) in t {
                let field = format!("grid.\"{path}\"");
                let values = axis_values(name, &field, v, MAX_CASES / cases)?;
                cases *= values.len();
                grid.push(Axis {
                    path: path.clone(),
                    values,
                });
            }
        }
        let certify = match table.get("certify") {
            None => false,
            Some(toml::Value::Boolean(b)) => *b,
            Some(v) => return Err(err(name, "certify", v, "must be true or false")),
        };
        let sweep = Self {
            listed: None,
            certify,
            name: name.to_string(),
            text: text.to_string(),
            base,
            set,
            grid,
            random,
        };
        let cases = sweep.cases_checked()?;
        if cases == 0 {
            return Err(InputError::about(name, "grid", "has no cases"));
        }
        sweep.check_values()?;
        Ok(sweep)
    }

    /// Number of cases: the grid's points times the Monte Carlo samples.
    pub fn cases(&self) -> usize {
        self.cases_checked().unwrap_or(0)
    }

    fn cases_checked(&self) -> Result<usize, InputError> {
        if let Some(l) = &self.listed {
            return Ok(l.cases.len());
        }
        let mut n: usize = self.random.as_ref().map_or(1, |r| r.samples);
        for a in &self.grid {
            n = n
                .checked_mul(a.values.len())
                .filter(|&n| n <= MAX_CASES)
                .ok_or_else(|| {
                    InputError::about(
                        &self.name,
                        "grid",
                        format!("has more than {MAX_CASES} cases: shard it into several sweeps"),
                    )
                })?;
        }
        Ok(n)
    }

    /// The columns of the swept values: the grid's paths, then the random draws'.
    pub fn columns(&self) -> Vec<String> {
        if let Some(l) = &self.listed {
            return l.columns.clone();
        }
        let mut c: Vec<String> = self.grid.iter().map(|a| a.path.clone()).collect();
        if let Some(r) = &self.random {
            c.extend(r.draws.iter().map(|d| d.path.clone()));
        }
        c
    }

    /// The swept values of case `id` (0-based), in the order of [`columns`](Self::columns).
    pub fn values(&self, id: usize) -> Vec<toml::Value> {
        if let Some(l) = &self.listed {
            return l.cases[id].0.clone();
        }
        let samples = self.random.as_ref().map_or(1, |r| r.samples);
        let (mut g, sample) = (id / samples, id % samples);
        let mut values = vec![toml::Value::Integer(0); self.grid.len()];
        for (i, a) in self.grid.iter().enumerate().rev() {
            values[i] = a.values[g % a.values.len()].clone();
            g /= a.values.len();
        }
        if let Some(r) = &self.random {
            // the same draws for a sample at every grid point (common random numbers)
            let mut rng = taskilc::math::random::Rng::new(
                r.seed,
                taskilc::math::random::Stream::Sweep,
                sample as u64,
            );
            for d in &r.draws {
                let x = match d.dist {
                    Distribution::Normal { mean, sd } => mean + sd * rng.normal(),
                    Distribution::Uniform { lo, hi } => lo + (hi - lo) * rng.uniform(),
                };
                values.push(toml::Value::Float(x));
            }
        }
        values
    }

    /// The overrides of case `id`: the fixed ones, then the swept values.
    pub fn overrides(&self, id: usize) -> Vec<Override> {
        let mut o = self.set.clone();
        if let Some(l) = &self.listed {
            o.extend(l.cases[id].1.iter().cloned());
            return o;
        }
        for (path, v) in self.columns().iter().zip(self.values(id)) {
            o.push(
                Override::parse(&format!("{path}={v}")).expect("checked when the sweep was read"),
            );
        }
        o
    }

    /// Every grid value is a valid experiment with the others at their first values, and the
    /// first case is: an unknown path or a value of the wrong type is refused before any run.
    fn check_values(&self) -> Result<(), InputError> {
        let refuse = |field: String, v: &toml::Value, e: InputError| {
            err(&self.name, &field, v, &format!("{} ({})", e.reason, e.path))
        };
        let first: Vec<Override> = self.overrides(0);
        self.base.load(&first).map_err(|e| {
            InputError::about(
                &self.name,
                "base",
                format!("its first case is refused: {e}"),
            )
        })?;
        for (i, a) in self.grid.iter().enumerate() {
            for v in a.values.iter().skip(1) {
                let mut o = first.clone();
                let at = self.set.len() + i;
                o[at] = Override::parse(&format!("{}={v}", a.path)).expect("parsed before");
                self.base
                    .load(&o)
                    .map_err(|e| refuse(format!("grid.\"{}\"", a.path), v, e))?;
            }
        }
        Ok(())
    }

    /// A fingerprint of the sweep (its text and its base's): shards of different sweeps differ.
    pub fn fingerprint(&self) -> String {
        let h = fnv1a(self.text.bytes().chain([0]).chain(self.base.text.bytes()));
        format!("{h:016x}")
    }
}

/// FNV-1a, 64 bits, of `bytes`: the fingerprints of sweeps and of the benchmark's robot files.
pub(crate) fn fnv1a(bytes: impl IntoIterator<Item = u8>) -> u64 {
    bytes.into_iter().fold(0xcbf2_9ce4_8422_2325, |h, b| {
        (h ^ b as u64).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

/// The refusal of a sweep of more than [`MAX_CASES`] cases, at `field` (its value `value`).
fn too_many(file: &str, field: &str, value: impl std::fmt::Display) -> InputError {
    err(
        file,
        field,
        value,
        &format!("makes more than {MAX_CASES} cases: shard it into several sweeps"),
    )
}

/// A grid axis' values: a non-empty list, or `{ from, to, steps }` (linear, `steps` >= 1); at
/// most `most` of them (the cases the axes before it and the samples leave), checked before
/// they are made.
fn axis_values(
    file: &str,
    field: &str,
    v: &toml::Value,
    most: usize,
) -> Result<Vec<toml::Value>, InputError> {
    match v {
        toml::Value::Array(a) if a.len() > most => Err(too_many(
            file,
            field,
            format!("a list of {} values", a.len()),
        )),
        toml::Value::Array(a) if !a.is_empty() => Ok(a.clone()),
        toml::Value::Array(_) => Err(err(file, field, v, "must list at least one value")),
        toml::Value::Table(t) => {
            for k in t.keys() {
                if !["from", "to", "steps"].contains(&k.as_str()) {
                    return Err(err(
                        file,
                        &format!("{field}.{k}"),
                        "",
                        "unknown field: a range has from, to and steps",
                    ));
                }
            }
            let get = |k: &str| {
                t.get(k)
                    .and_then(number)
                    .filter(|x| x.is_finite())
                    .ok_or_else(|| {
                        err(
                            file,
                            &format!("{field}.{k}"),
                            t.get(k).map_or(String::new(), |v| v.to_string()),
                            "must be a finite number",
                        )
                    })
            };
            let (from, to) = (get("from")?, get("to")?);
            let steps = match t.get("steps").and_then(|s| s.as_integer()) {
                Some(s) if s >= 1 => s as usize,
                _ => {
                    return Err(err(
                        file,
                        &format!("{field}.steps"),
                        t.get("steps").map_or(String::new(), |v| v.to_string()),
                        "must be a whole number of at least 1",
                    ));
                }
            };
            if steps > most {
                return Err(too_many(file, &format!("{field}.steps"), steps));
            }
            Ok((0..steps)
                .map(|k| {
                    let x = if steps == 1 {
                        from
                    } else {
                        from + (to - from) * k as f64 / (steps - 1) as f64
                    };
                    toml::Value::Float(x)
                })
                .collect())
        }
        _ => Err(err(
            file,
            field,
            v,
            "must be a list of values or { from, to, steps }",
        )),
    }
}

/// `[random]`.
fn random(file: &str, t: &toml::Table) -> Result<Random, InputError> {
    let samples = match t.get("samples").and_then(|s| s.as_integer()) {
        Some(n) if n > MAX_CASES as i64 => {
            return Err(too_many(file, "random.samples", n));
        }
        Some(n) if n >= 1 => n as usize,
        _ => {
            return Err(err(
                file,
                "random.samples",
                t.get("samples").map_or(String::new(), |v| v.to_string()),
                "must be a whole number of at least 1",
            ));
        }
    };
    let seed = match t.get("seed") {
        None => 0,
        Some(v) => match v.as_integer() {
            Some(s) if s >= 0 => s as u64,
            _ => {
                return Err(err(
                    file,
                    "random.seed",
                    v,
                    "must be a whole number of at least 0",
                ));
            }
        },
    };
    let mut draws = Vec::new();
    for (path, v) in t
        .iter()
        .filter(|(k, _)| !["samples", "seed"].contains(&k.as_str()))
    {
        let field = format!("random.\"{path}\"");
        let spec = v.as_table().filter(|d| d.len() == 1).ok_or_else(|| {
            err(
                file,
                &field,
                v,
                "must be { normal = [mean, sd] } or { uniform = [lo, hi] }",
            )
        })?;
        let (kind, params) = spec.iter().next().expect("one entry");
        let (a, b) = pair(params)
            .filter(|(a, b)| a.is_finite() && b.is_finite())
            .ok_or_else(|| {
                err(
                    file,
                    &format!("{field}.{kind}"),
                    params,
                    "must be two finite numbers",
                )
            })?;
        let dist = match kind.as_str() {
            "normal" if b > 0.0 => Distribution::Normal { mean: a, sd: b },
            "normal" => {
                return Err(err(
                    file,
                    &format!("{field}.normal"),
                    params,
                    "the standard deviation must be positive",
                ));
            }
            "uniform" if b > a => Distribution::Uniform { lo: a, hi: b },
            "uniform" => {
                return Err(err(
                    file,
                    &format!("{field}.uniform"),
                    params,
                    "the upper bound must be above the lower",
                ));
            }
            _ => {
                return Err(err(
                    file,
                    &field,
                    v,
                    "must be { normal = [mean, sd] } or { uniform = [lo, hi] }",
                ));
            }
        };
        Override::parse(&format!("{path}=0.0")).map_err(|e| err(file, &field, v, &e.reason))?;
        draws.push(Draw {
            path: path.clone(),
            dist,
        });
    }
    if draws.is_empty() {
        return Err(InputError::about(
            file,
            "random",
            "draws no parameter: add e.g. \"plant.mass_scale\" = { normal = [1.0, 0.1] }",
        ));
    }
    Ok(Random {
        samples,
        seed,
        draws,
    })
}
