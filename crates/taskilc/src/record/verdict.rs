//! What the trials of a run say about learning as a whole ([`Verdict`]): each learned quantity
//! judged by its course over the trials ([`Trend`]), the path's RMS error (learned by eq. 3)
//! and, with force learning (eq. 27), the RMS force error λ - λ_d; a quantity that fell to its
//! numerical floor and held it ([`Floor`]); a run stopped by a trial that failed ([`Stop`]).
//! [`Watch`] notices, as a run goes, a quantity that starts to grow.

use crate::record::metrics::TrialMetrics;

/// A floor needs the quantity to have fallen at least this many times, first trial over least.
pub const FLOOR_FALL: f64 = 10.0;
/// A floor's band: every trial from the one that reached the floor on is at most this many
/// times the least.
pub const FLOOR_BAND: f64 = 1.2;
/// A floor is held by at least this many trials at the end of the run, all inside the band.
pub const FLOOR_TRIALS: usize = 5;
/// The most a floor's last [`FLOOR_TRIALS`] trials may grow, last over first of them: more is
/// a sustained growth that would soon leave the band, not a floor.
pub const FLOOR_DRIFT: f64 = 1.05;
/// [`Watch`] speaks when a quantity has grown this many trials running ...
pub const WATCH_TRIALS: usize = 3;
/// ... and by at least this factor over them, to at least this many times its least so far:
/// a noisy run's error wanders up and down by less.
pub const WATCH_GROWTH: f64 = 2.0;

/// Where a quantity's fall ended: the least value, which it held to within [`FLOOR_BAND`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Floor {
    /// The floor: the least value over the run (m for the path, N for the force).
    pub value: f64,
    /// The trial that reached it: the first from which every trial is inside the band.
    pub trial: usize,
    /// The fall, the first trial's value over the floor.
    pub fall: f64,
}

/// The course of one learned quantity over a run's trials (the path's RMS error, or the RMS
/// force error), and whether learning settled it.
///
/// It *converged* when it fell, first trial to last, is not growing at the end (fewer than two
/// trials each above the one before) and ends below twice its least. Failing that it reached a
/// [`Floor`] when all of these hold:
/// 1. it fell at least [`FLOOR_FALL`] times, first trial over least;
/// 2. the last [`FLOOR_TRIALS`] trials (and every trial from the one that reached the floor
///    on) are inside the band, at most [`FLOOR_BAND`] times the least;
/// 3. no sustained growth: the last of those trials is at most [`FLOOR_DRIFT`] times the first
///    of them.
///
/// A run at its numerical floor (the grid's, the integrator's, the feedforward's resolution)
/// drifts up and down by parts in a million there; one that truly grows leaves the band.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Trend {
    /// The first trial's value.
    pub first: f64,
    /// The least value.
    pub least: f64,
    /// The trial of the least value (the first such).
    pub best_trial: usize,
    /// The last trial's value.
    pub last: f64,
    /// The last trial.
    pub last_trial: usize,
    /// Last over least: 1 when the last trial is the best.
    pub growth: f64,
    /// How many trials at the end each had a larger value than the one before.
    pub growing_trials: usize,
    /// The growth a trial over those trials (geometric mean); 1 when none grew.
    pub growth_per_trial: f64,
    /// It fell and is not growing at the end (see above).
    pub converged: bool,
    /// When it did not converge so: the floor it fell to and held, if it did.
    pub floor: Option<Floor>,
}

impl Trend {
    /// The course of `values`, one per trial, numbered from 1; `None` for no trials.
    pub fn of(values: &[f64]) -> Option<Self> {
        let (&first, &last) = (values.first()?, values.last()?);
        let (best, least) =
            values.iter().enumerate().fold(
                (0, first),
                |(b, l), (i, &v)| if v < l { (i, v) } else { (b, l) },
            );
        let growing_trials = values.windows(2).rev().take_while(|w| w[1] > w[0]).count();
        let growth = last / least;
        let growth_per_trial = if growing_trials == 0 {
            1.0
        } else {
            let before = values[values.len() - 1 - growing_trials];
            (last / before).powf(1.0 / growing_trials as f64)
        };
        let converged = last < first && growing_trials < 2 && growth < 2.0;
        Some(Self {
            first,
            least,
            best_trial: best + 1,
            last,
            last_trial: values.len(),
            growth,
            growing_trials,
            growth_per_trial,
            converged,
            floor: if converged {
                None
            } else {
                floor(values, least)
            },
        })
    }

    /// Learning settled it: it converged, or reached its floor and held it.
    pub fn settled(&self) -> bool {
        self.converged || self.floor.is_some()
    }

    /// Whether a series of one value per trial (simulated or predicted) settles by the rule a
    /// run's verdict judges its learned quantities by ([`settled`](Self::settled)): `None` for
    /// fewer than two values, `false` for one that is not finite.
    pub fn settles(values: &[f64]) -> Option<bool> {
        if values.len() < 2 {
            return None;
        }
        if !values.iter().all(|x| x.is_finite()) {
            return Some(false);
        }
        Self::of(values).map(|t| t.settled())
    }

    /// `RMS error 2.3e-2 m at trial 1, least ..., ... at trial 12 (10.54 times the least)`, with
    /// how it grows at the end: `, growing over the last 3 trials`, or with `rate`
    /// `, growing 1.10-fold a trial over the last 3 trials`.
    fn course(&self, name: &str, unit: &str, rate: bool) -> String {
        if self.last_trial == 1 {
            return format!("{name} {:.3e} {unit} in trial 1", self.first);
        }
        let growing = match (self.growing_trials, rate) {
            (0, _) => String::new(),
            (n, false) => format!(", growing over the last {n} trials"),
            (n, true) => format!(
                ", growing {:.2}-fold a trial over the last {n} trials",
                self.growth_per_trial
            ),
        };
        format!(
            "{name} {:.3e} {unit} at trial 1, least {:.3e} {unit} at trial {}, {:.3e} {unit} at trial {} ({:.2} times the least{growing})",
            self.first, self.least, self.best_trial, self.last, self.last_trial, self.growth,
        )
    }

    /// How it settled: `RMS error ... at trial 1, ... at trial 10 (25.2 times lower)`, or its
    /// floor.
    fn settled_course(&self, name: &str, unit: &str) -> String {
        match self.floor {
            Some(f) => format!(
                "{name} {:.3e} {unit} at trial 1, floor {:.3e} {unit} from trial {} on ({:.1} times lower), {:.3e} {unit} at trial {} ({:.2} times the floor)",
                self.first, f.value, f.trial, f.fall, self.last, self.last_trial, self.growth
            ),
            None => format!(
                "{name} {:.3e} {unit} at trial 1, {:.3e} {unit} at trial {} ({:.1} times lower)",
                self.first,
                self.last,
                self.last_trial,
                self.first / self.last
            ),
        }
    }
}

/// The floor of `values` whose least is `least`, if they reached one (see [`Trend`]).
fn floor(values: &[f64], least: f64) -> Option<Floor> {
    let n = values.len();
    let band = FLOOR_BAND * least;
    let fall = values[0] / least;
    let fell = fall >= FLOOR_FALL && least > 0.0;
    if n < FLOOR_TRIALS || !fell {
        return None;
    }
    // the first trial from which every later one is inside the band
    let inside = values.iter().rev().take_while(|&&v| v <= band).count();
    let tail = &values[n - FLOOR_TRIALS..];
    let drift = tail[FLOOR_TRIALS - 1] / tail[0];
    (inside >= FLOOR_TRIALS && drift <= FLOOR_DRIFT).then_some(Floor {
        value: least,
        trial: n - inside + 1,
        fall,
    })
}

/// Why a run stopped before its last trial: the trial that failed numerically, when, and why.
#[derive(Clone, Debug, PartialEq)]
pub struct Stop {
    /// The trial that did not finish, from 1.
    pub trial: usize,
    /// When in it (s).
    pub time_s: f64,
    /// What happened, e.g. `q-dot of joint 4 = 1.2157e3 rad/s exceeds the runaway limit ...`.
    pub reason: String,
}

/// What the trials of a run say about learning as a whole: every learned quantity's
/// [`Trend`], and whether the run stopped early.
#[derive(Clone, Debug, PartialEq)]
pub struct Verdict {
    /// The run finished and learning settled every learned quantity: the path's error, and
    /// with force learning the force error, each converged or held its floor.
    pub converged: bool,
    /// The path's RMS error (m), learned by eq. 3.
    pub path: Trend,
    /// With force learning (eq. 27, Λ > 0): the RMS force error λ - λ_d (N).
    pub force: Option<Trend>,
    /// The trial that stopped the run, if one did.
    pub stopped: Option<Stop>,
}

impl Verdict {
    /// The verdict on a run's trials' metrics, in order: the force error judged too when
    /// `force_learning`; `stopped` when a trial after them failed. `None` for fewer than two
    /// trials of a run that finished, or none of one that stopped.
    pub fn of(
        metrics: &[TrialMetrics],
        force_learning: bool,
        stopped: Option<Stop>,
    ) -> Option<Self> {
        if metrics.len() < if stopped.is_some() { 1 } else { 2 } {
            return None;
        }
        let errors: Vec<f64> = metrics.iter().map(|m| m.rms_error_m).collect();
        let path = Trend::of(&errors)?;
        let force: Vec<f64> = (metrics.iter())
            .filter_map(|m| m.contact.map(|c| c.rms_force_error_n))
            .collect();
        let force = if force_learning && force.len() == metrics.len() {
            Trend::of(&force)
        } else {
            None
        };
        Some(Self {
            converged: stopped.is_none() && path.settled() && force.is_none_or(|f| f.settled()),
            path,
            force,
            stopped,
        })
    }

    /// The force error, when it is learned and learning did not settle it.
    pub fn unsettled_force(&self) -> Option<&Trend> {
        self.force.as_ref().filter(|f| !f.settled())
    }

    /// One line for people: `learning converged: ...`, `learning converged to a floor: ...`,
    /// `learning did not converge: ...` (naming the quantity that did not) or
    /// `learning stopped in trial 13 at t = ...: <reason>; before it, ...`.
    pub fn describe(&self) -> String {
        let (path, force) = (&self.path, self.force.as_ref());
        let force_course = |f: &Trend| f.course("RMS force error", "N", true);
        if let Some(s) = &self.stopped {
            let mut text = format!(
                "learning stopped in trial {} at t = {:.4} s: {}; before it, {}",
                s.trial,
                s.time_s,
                s.reason,
                path.course("RMS error", "m", true)
            );
            if let Some(f) = force {
                text.push_str(&format!("; {}", force_course(f)));
            }
            return text;
        }
        match (path.settled(), self.unsettled_force()) {
            (true, None) if path.floor.is_some() => format!(
                "learning converged to a floor: {}",
                path.settled_course("RMS error", "m")
            ),
            (true, None) => format!(
                "learning converged: {}",
                path.settled_course("RMS error", "m")
            ),
            (true, Some(f)) => format!(
                "learning did not converge: the force error {}: {}; the path's {}",
                if f.growing_trials > 0 {
                    "grows"
                } else {
                    "did not settle"
                },
                force_course(f),
                path.settled_course("RMS error", "m")
            ),
            (false, f) => {
                let mut text = format!(
                    "learning did not converge: {}",
                    path.course("RMS error", "m", false)
                );
                if let Some(f) = f {
                    text.push_str(&format!("; the force error too: {}", force_course(f)));
                }
                text
            }
        }
    }
}

/// Watches a run as it goes, trial by trial, for a learned quantity that has started to grow:
/// one that fell, then grew [`WATCH_TRIALS`] trials running or more, by at least
/// [`WATCH_GROWTH`] over them, to at least [`WATCH_GROWTH`] times its least so far. Says so
/// once for each quantity; the verdict at the end judges the run.
#[derive(Clone, Debug, Default)]
pub struct Watch {
    path: Watched,
    force: Option<Watched>,
}

#[derive(Clone, Copy, Debug, Default)]
struct Watched {
    first: Option<f64>,
    least: (usize, f64),
    previous: f64,
    growing: usize,
    /// The value before the trials that have been growing.
    base: f64,
    said: bool,
}

impl Watched {
    /// Takes the value of trial `trial`; true the first time it has grown as [`Watch`] says.
    fn push(&mut self, trial: usize, value: f64) -> bool {
        let Some(first) = self.first else {
            (self.first, self.least, self.previous) = (Some(value), (trial, value), value);
            return false;
        };
        if value > self.previous {
            if self.growing == 0 {
                self.base = self.previous;
            }
            self.growing += 1;
        } else {
            self.growing = 0;
        }
        self.previous = value;
        if value < self.least.1 {
            self.least = (trial, value);
        }
        let speak = !self.said
            && self.least.1 < first
            && self.growing >= WATCH_TRIALS
            && value >= WATCH_GROWTH * self.base
            && value >= WATCH_GROWTH * self.least.1;
        self.said |= speak;
        speak
    }

    fn say(&self, trial: usize, name: &str, unit: &str) -> String {
        format!(
            "the {name} has grown {} trials running, {:.2}-fold, to {:.3e} {unit} in trial {trial}, {:.2} times its least so far ({:.3e} {unit} in trial {}): learning may be diverging",
            self.growing,
            self.previous / self.base,
            self.previous,
            self.previous / self.least.1,
            self.least.1,
            self.least.0
        )
    }
}

impl Watch {
    /// A watch on the path's error, and on the force error when `force_learning`.
    pub fn new(force_learning: bool) -> Self {
        Self {
            path: Watched::default(),
            force: force_learning.then(Watched::default),
        }
    }

    /// Takes the next trial's metrics; returns what to say the first time a quantity has
    /// started to grow.
    pub fn push(&mut self, m: &TrialMetrics) -> Vec<String> {
        let mut said = Vec::new();
        if self.path.push(m.trial, m.rms_error_m) {
            said.push(self.path.say(m.trial, "RMS error", "m"));
        }
        if let (Some(w), Some(c)) = (&mut self.force, m.contact)
            && w.push(m.trial, c.rms_force_error_n)
        {
            said.push(w.say(m.trial, "RMS force error", "N"));
        }
        said
    }
}
