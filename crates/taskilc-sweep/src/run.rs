//! Running cases: each is the base experiment with its overrides, run for its trials with only
//! the metrics kept, on a pool of threads. A case whose experiment is refused (a random draw
//! outside a field's range) or whose trial fails numerically is recorded with its message; the
//! sweep goes on.

use crate::spec::Sweep;
use serde_json::json;
use taskilc::math::lanes::LANES;
use taskilc::{Learner, Lockstep, TrialMetrics, TrialRecord};

/// What one case did.
#[derive(Clone, Debug, PartialEq)]
pub struct CaseResult {
    /// Case number, from 0.
    pub id: usize,
    /// Its swept values, as the sweep's columns.
    pub values: Vec<toml::Value>,
    /// `"ok"`, `"failed"` (a trial stopped numerically) or `"invalid"` (the experiment refused).
    pub status: String,
    /// The failure's message.
    pub message: Option<String>,
    /// Each trial run: the metrics of [`METRICS`], NaN where a metric does not apply.
    pub trials: Vec<[f64; METRICS.len()]>,
    /// The verdict: converged or not (`None` when no trial finished).
    pub converged: Option<bool>,
    /// The parameters the sweep sets, as the case resolved them (path and value as in the
    /// file; for a list element, the whole list).
    pub parameters: Vec<(String, String)>,
    /// The case's convergence certificate about its first trial, when the sweep asks for it.
    pub certificate: Option<CaseCertificate>,
}

/// A number as JSON: null where it is not finite (JSON has no NaN).
fn finite_or_null(x: f64) -> serde_json::Value {
    if x.is_finite() {
        json!(x)
    } else {
        serde_json::Value::Null
    }
}

/// What a sweep keeps of a case's convergence certificate (linearised about trial 1).
#[derive(Clone, Debug, PartialEq)]
pub struct CaseCertificate {
    /// `monotone`, `asymptotic`, `undecided` or `diverges`; or `refused: ...` when the
    /// certificate cannot cover the case.
    pub convergence: String,
    /// ρ(E).
    pub spectral_radius: f64,
    /// ‖E‖₂.
    pub norm: f64,
    /// The RMS error of each trial as the linear model predicts it: trial 1's own, then the
    /// predicted trials 2..N.
    pub predicted_rms_m: Vec<f64>,
}

/// The results table's columns a certifying sweep adds after `converged`: the case's
/// certificate verdict, ρ(E), ‖E‖₂, whether its predicted errors converge, and each trial's
/// predicted RMS error.
pub const CERTIFICATE_COLUMNS: [&str; 5] = [
    "certificate",
    "spectral_radius",
    "lifted_norm",
    "predicts_convergence",
    "predicted_rms_error_m",
];

impl CaseCertificate {
    /// The predicted RMS error of trial `trial` (from 1), if predicted.
    pub fn predicted_at(&self, trial: usize) -> Option<f64> {
        trial
            .checked_sub(1)
            .and_then(|i| self.predicted_rms_m.get(i))
            .copied()
    }

    /// Whether the predicted errors (from the reference trial on) converge by the rule the
    /// simulated ones are judged by ([`taskilc::Trend::settles`]).
    pub fn predicts_convergence(&self) -> Option<bool> {
        taskilc::Trend::settles(&self.predicted_rms_m)
    }

    /// The certificate of `exp` about its first trial, predicting its other trials.
    fn of(exp: &taskilc::Experiment) -> Self {
        use taskilc::analysis::certificate::{About, CertifyOptions, Convergence};
        let options = CertifyOptions {
            about: About::Trial(1),
            predict: exp.trials.saturating_sub(1),
            boundary: false,
            robustness: false,
        };
        match exp.certify(&options) {
            Ok(c) => Self {
                convergence: match c.convergence {
                    Convergence::Monotone => "monotone",
                    Convergence::Asymptotic => "asymptotic",
                    Convergence::Undecided => "undecided",
                    Convergence::Diverges => "diverges",
                }
                .into(),
                spectral_radius: c.spectral_radius,
                norm: c.norm,
                predicted_rms_m: std::iter::once(c.reference_rms_m)
                    .chain(c.predicted.iter().map(|p| p.predicted_rms_m))
                    .collect(),
            },
            Err(e) => Self {
                convergence: format!("refused: {e}"),
                spectral_radius: f64::NAN,
                norm: f64::NAN,
                predicted_rms_m: Vec::new(),
            },
        }
    }

    /// Its JSON (`cases.json`, the shards).
    pub fn to_json(&self) -> serde_json::Value {
        let num = finite_or_null;
        json!({
            "convergence": self.convergence,
            "spectral_radius": num(self.spectral_radius),
            "norm": num(self.norm),
            "predicted_rms_m": self.predicted_rms_m.iter().map(|&x| num(x)).collect::<Vec<_>>(),
            "predicts_convergence": self.predicts_convergence(),
        })
    }

    fn from_json(v: &serde_json::Value) -> Option<Self> {
        let f = |x: &serde_json::Value| x.as_f64().unwrap_or(f64::NAN);
        Some(Self {
            convergence: v["convergence"].as_str()?.to_string(),
            spectral_radius: f(&v["spectral_radius"]),
            norm: f(&v["norm"]),
            predicted_rms_m: v["predicted_rms_m"].as_array()?.iter().map(f).collect(),
        })
    }
}

/// The per-trial metrics of the results table, by column name.
pub const METRICS: [&str; 10] = [
    "rms_error_m",
    "max_error_m",
    "final_error_m",
    "rms_velocity_error_mps",
    "max_joint_speed_after_T_radps",
    "max_torque_nm",
    "measured_rms_error_m",
    "rms_force_error_n",
    "saturation_s",
    "lift_offs",
];

/// A trial's row of [`METRICS`]: NaN where a metric does not apply (the measured error without
/// sensors' imperfections, the force and the lift-offs without contact). `lift_offs` counts a
/// lifting pen's unplanned lift-offs, or 1 for a pen held on the paper that left it.
pub fn row(m: &TrialMetrics) -> [f64; METRICS.len()] {
    [
        m.rms_error_m,
        m.max_error_m,
        m.final_error_m,
        m.rms_velocity_error_mps,
        m.max_joint_speed_after_t_radps,
        m.max_torque_nm,
        m.measured.map_or(f64::NAN, |e| e.rms_error_m),
        m.contact.map_or(f64::NAN, |c| c.rms_force_error_n),
        m.saturation_s.unwrap_or(f64::NAN),
        match (&m.pen, &m.contact) {
            (Some(p), _) => p.unplanned_lift_offs as f64,
            (None, Some(c)) => f64::from(u8::from(c.first_lift_off_t_s.is_some())),
            (None, None) => f64::NAN,
        },
    ]
}

/// Runs case `id` of `sweep`.
pub fn run_case(sweep: &Sweep, id: usize) -> CaseResult {
    run_together(sweep, &[id], false).pop().expect("one case")
}

/// What the cases checked so far share. Cases that differ in their learning alone (the bound
/// study's Φ axis) share the stable-step estimate and the path's reach, which the learning has
/// no part in, so that only the first of them makes them
/// ([`taskilc_experiment::Source::load_reusing`]); cases that differ in their `[control]` and
/// `[learning]` alone (the bound study's ζ_1 axis too) share the desired motion on the grid,
/// which neither has a part in ([`taskilc::Experiment::learner_sharing`]). Shared by the threads
/// of a run. The integrations stop growing at [`Integrations::CAPACITY`] entries (a Monte Carlo
/// over robots, say, where no two cases share one); the tables kept take at most
/// [`Integrations::TABLE_BYTES`], the oldest let go first (a sweep whose every case has its own
/// motion holds only the latest).
#[derive(Debug, Default)]
pub struct Integrations {
    known:
        std::sync::Mutex<std::collections::HashMap<String, taskilc::sim::step_size::Integration>>,
    tables: std::sync::Mutex<Tables>,
}

/// The desired tables kept, by key, with the order they came in and the bytes they take.
#[derive(Debug, Default)]
struct Tables {
    by_key: std::collections::HashMap<String, taskilc::sim::DesiredTable>,
    order: std::collections::VecDeque<String>,
    bytes: usize,
}

impl Integrations {
    /// The most integrations kept.
    pub const CAPACITY: usize = 4096;
    /// The most memory the desired tables kept take (bytes): some two hundred of the Lissajous
    /// experiment's.
    pub const TABLE_BYTES: usize = 64 << 20;

    /// The key of a case with `overrides`: those outside the sections `skip`, in order.
    fn key(overrides: &[taskilc_experiment::Override], skip: &[&str]) -> String {
        let outside = |o: &&taskilc_experiment::Override| {
            !skip
                .iter()
                .any(|s| o.path == *s || o.path.strip_prefix(s).is_some_and(|r| r.starts_with('.')))
        };
        overrides
            .iter()
            .filter(outside)
            .map(|o| o.text.as_str())
            .collect::<Vec<_>>()
            .join("\n")
    }

    fn get(&self, key: &str) -> Option<taskilc::sim::step_size::Integration> {
        self.known.lock().expect("not poisoned").get(key).copied()
    }

    fn put(&self, key: String, integration: taskilc::sim::step_size::Integration) {
        let mut known = self.known.lock().expect("not poisoned");
        if known.len() < Self::CAPACITY {
            known.insert(key, integration);
        }
    }

    fn table(&self, key: &str) -> Option<taskilc::sim::DesiredTable> {
        self.tables
            .lock()
            .expect("not poisoned")
            .by_key
            .get(key)
            .cloned()
    }

    fn put_table(&self, key: String, table: taskilc::sim::DesiredTable) {
        self.put_table_within(key, table, Self::TABLE_BYTES);
    }

    fn put_table_within(&self, key: String, table: taskilc::sim::DesiredTable, budget: usize) {
        let mut tables = self.tables.lock().expect("not poisoned");
        if tables.by_key.contains_key(&key) || table.bytes() > budget {
            return;
        }
        tables.bytes += table.bytes();
        tables.order.push_back(key.clone());
        tables.by_key.insert(key, table);
        while tables.bytes > budget {
            let Some(oldest) = tables.order.pop_front() else {
                break;
            };
            if let Some(t) = tables.by_key.remove(&oldest) {
                tables.bytes -= t.bytes();
            }
        }
    }
}

/// A case built: its learner, and its trials and whether it learns the force (which its
/// verdict then judges).
type Built = (Learner, (usize, bool));

/// Case `id` loaded and built: its result so far, and unless it was refused, the [`Built`].
fn prepare(sweep: &Sweep, id: usize, integrations: &Integrations) -> (CaseResult, Option<Built>) {
    let values = sweep.values(id);
    let mut result = CaseResult {
        id,
        values,
        status: "ok".into(),
        message: None,
        trials: Vec::new(),
        converged: None,
        parameters: Vec::new(),
        certificate: None,
    };
    let overrides = sweep.overrides(id);
    let key = Integrations::key(&overrides, &["learning"]);
    let known = integrations.get(&key);
    let loaded = match known.map_or_else(
        || sweep.base.load(&overrides),
        |i| sweep.base.load_reusing(&overrides, i),
    ) {
        Ok(l) => {
            if known.is_none() {
                integrations.put(key, l.integration);
            }
            l
        }
        Err(e) => {
            result.status = "invalid".into();
            result.message = Some(e.to_string());
            return (result, None);
        }
    };
    // the parameters the sweep sets, as resolved (a list element's whole list)
    let touched: Vec<String> = sweep
        .set
        .iter()
        .map(|o| o.path.clone())
        .chain(sweep.columns())
        .map(|p| p.split('[').next().unwrap_or(&p).to_string())
        .collect();
    result.parameters = loaded
        .parameters
        .iter()
        .filter(|p| touched.contains(&p.path))
        .map(|p| (p.path.clone(), p.value.clone()))
        .collect();
    let exp = &loaded.experiment;
    if sweep.certify {
        result.certificate = Some(CaseCertificate::of(exp));
    }
    let motion = Integrations::key(&overrides, &["learning", "control"]);
    let table = integrations.table(&motion);
    match exp.learner_sharing(loaded.integration, table.as_ref()) {
        Ok(learner) => {
            if table.is_none() {
                integrations.put_table(motion, learner.desired_table());
            }
            (result, Some((learner, (exp.trials, exp.learns_force()))))
        }
        Err(e) => {
            result.status = "invalid".into();
            result.message = Some(e.to_string());
            (result, None)
        }
    }
}

/// Runs the cases `ids` of `sweep` on this thread, trial by trial: with `lockstep`, cases that
/// can share a pack (the same [`taskilc::sim::LockstepKey`]: planar kernel, ideal world, one
/// joint count, grid and substeps) in packs integrated in lockstep ([`taskilc::Lockstep`]),
/// else one by one. The results are the same either way, bit for bit.
pub fn run_together(sweep: &Sweep, ids: &[usize], lockstep: bool) -> Vec<CaseResult> {
    run_sharing(sweep, ids, lockstep, &Integrations::default())
}

/// [`run_together`], with the integrations of cases checked before ([`Integrations`]).
pub fn run_sharing(
    sweep: &Sweep,
    ids: &[usize],
    lockstep: bool,
    integrations: &Integrations,
) -> Vec<CaseResult> {
    let (mut results, built): (Vec<CaseResult>, Vec<_>) = ids
        .iter()
        .map(|&id| prepare(sweep, id, integrations))
        .unzip();
    type Cases = (Vec<usize>, (Vec<Learner>, (Vec<usize>, Vec<bool>)));
    let (cases, (learners, (trials, learns_force))): Cases = built
        .into_iter()
        .enumerate()
        .filter_map(|(i, b)| b.map(|b| (i, b)))
        .unzip();
    let mut recs: Vec<TrialRecord> = learners.iter().map(Learner::new_metrics_record).collect();
    let mut together = if lockstep {
        Lockstep::new(learners)
    } else {
        Lockstep::one_by_one(learners)
    };
    let mut metrics: Vec<Vec<TrialMetrics>> = vec![Vec::new(); cases.len()];
    let mut running: Vec<bool> = trials.iter().map(|&n| n > 0).collect();
    for trial in 0.. {
        if !running.iter().any(|&r| r) {
            break;
        }
        for (j, outcome) in together
            .run_trial(&running, &mut recs)
            .into_iter()
            .enumerate()
        {
            let result = &mut results[cases[j]];
            match outcome {
                None => {}
                Some(Ok(m)) => {
                    result.trials.push(row(&m));
                    metrics[j].push(m);
                    running[j] = trial + 1 < trials[j];
                }
                Some(Err(e)) => {
                    result.status = "failed".into();
                    result.message = Some(e.to_string());
                    running[j] = false;
                }
            }
        }
    }
    for (j, &i) in cases.iter().enumerate() {
        let result = &mut results[i];
        result.converged = taskilc::Verdict::of(&metrics[j], learns_force[j], None)
            .map(|v| v.converged && result.status == "ok");
    }
    results
}

/// Runs the cases `ids` on `jobs` threads (all cores for `None`), [`LANES`] at a time in
/// lockstep ([`run_together`]) when there are at least [`LANES`] per thread, calling `done`
/// from the worker threads for each case, in no particular order: as each finishes, or with
/// packs, as its group of [`LANES`] finishes.
pub fn run_cases(
    sweep: &Sweep,
    ids: &[usize],
    jobs: Option<usize>,
    done: &(dyn Fn(CaseResult) + Sync),
) -> Result<(), String> {
    run_cases_sharing(sweep, ids, jobs, &Integrations::default(), done)
}

/// [`run_cases`] with the integrations of cases run before ([`Integrations`]), for a caller
/// that runs a sweep's cases in several calls (Python's, chunk by chunk).
pub fn run_cases_sharing(
    sweep: &Sweep,
    ids: &[usize],
    jobs: Option<usize>,
    integrations: &Integrations,
    done: &(dyn Fn(CaseResult) + Sync),
) -> Result<(), String> {
    use rayon::prelude::*;
    let mut pool = rayon::ThreadPoolBuilder::new();
    if let Some(j) = jobs {
        pool = pool.num_threads(j.max(1));
    }
    let pool = pool
        .build()
        .map_err(|e| format!("cannot start the worker threads: {e}"))?;
    // packs of LANES cases where there are enough to keep every thread busy, else one by one
    let chunk = if ids.len() >= LANES * pool.current_num_threads() {
        LANES
    } else {
        1
    };
    pool.install(|| {
        ids.par_chunks(chunk).for_each(|chunk| {
            for case in run_sharing(sweep, chunk, true, integrations) {
                done(case);
            }
        })
    });
    Ok(())
}

impl CaseResult {
    /// One line of a shard file (JSON).
    pub fn to_json(&self) -> serde_json::Value {
        let num = finite_or_null;
        json!({
            "case": self.id,
            "values": self.values.iter().map(|v| v.to_string()).collect::<Vec<_>>(),
            "status": self.status,
            "message": self.message,
            "converged": self.converged,
            "trials": self.trials.iter().map(|r| r.iter().map(|&x| num(x)).collect::<Vec<_>>()).collect::<Vec<_>>(),
            "parameters": self.parameters,
            "certificate": self.certificate.as_ref().map(CaseCertificate::to_json),
        })
    }

    /// Reads a line of a shard file back; `None` for a line that is not one (cut short).
    pub fn from_json(v: &serde_json::Value) -> Option<Self> {
        let values = v["values"]
            .as_array()?
            .iter()
            .map(|t| {
                let text = t.as_str()?;
                toml::from_str::<toml::Table>(&format!("v = {text}"))
                    .ok()?
                    .remove("v")
            })
            .collect::<Option<Vec<_>>>()?;
        let trials = v["trials"]
            .as_array()?
            .iter()
            .map(|r| {
                let r = r.as_array()?;
                let mut out = [f64::NAN; METRICS.len()];
                for (o, x) in out.iter_mut().zip(r) {
                    *o = x.as_f64().unwrap_or(f64::NAN);
                }
                (r.len() == METRICS.len()).then_some(out)
            })
            .collect::<Option<Vec<_>>>()?;
        let parameters = v["parameters"]
            .as_array()?
            .iter()
            .map(|p| Some((p[0].as_str()?.to_string(), p[1].as_str()?.to_string())))
            .collect::<Option<Vec<_>>>()?;
        Some(Self {
            id: v["case"].as_u64()? as usize,
            values,
            status: v["status"].as_str()?.to_string(),
            message: v["message"].as_str().map(str::to_string),
            trials,
            converged: v["converged"].as_bool(),
            parameters,
            certificate: CaseCertificate::from_json(&v["certificate"]),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cases_sharing_integrations_give_the_results_of_cases_checked_alone() {
        // a negative forgetting factor is refused by the learning's rules: the integration
        // another case of the same ζ_1 made may not hide it
        let text = "base = \"lissajous\"\ntrials = 2\n[grid]\n\
            \"control.zeta1\" = [1.0, 2.0]\n\"learning.phi\" = [4.0, 8.0]\n\
            [random]\nsamples = 3\nseed = 7\n\
            \"learning.forgetting\" = { uniform = [-0.1, 0.1] }\n";
        let sweep = Sweep::parse(text, "test.toml", &std::env::temp_dir()).unwrap();
        let ids: Vec<usize> = (0..sweep.cases()).collect();
        let alone: Vec<CaseResult> = ids.iter().map(|&id| run_case(&sweep, id)).collect();
        assert!(alone.iter().any(|c| c.status == "invalid"));
        assert!(alone.iter().any(|c| c.status == "ok"));
        let alone: Vec<String> = alone.iter().map(|c| c.to_json().to_string()).collect();
        for lockstep in [false, true] {
            let shared = Integrations::default();
            let json: Vec<String> = run_sharing(&sweep, &ids, lockstep, &shared)
                .iter()
                .map(|c| c.to_json().to_string())
                .collect();
            assert_eq!(json, alone);
            // one integration per ζ_1, made once and reused for the other cases
            assert_eq!(shared.known.lock().unwrap().len(), 2);
        }
    }

    #[test]
    fn cases_sharing_desired_tables_give_the_results_of_cases_run_alone() {
        // the gains (and the joint damping of eq. 21) change nothing of the desired motion, the
        // amplitude does: two tables for eight cases, each case's results those it has alone
        let text = "base = \"lissajous\"\ntrials = 2\n[grid]\n\
            \"control.k_npm\" = [10.0, 14.0]\n\"control.zeta0\" = [0.5, 0.8]\n\
            \"motion.lissajous.amplitude_m\" = [[0.075, 0.10], [0.06, 0.08]]\n";
        let sweep = Sweep::parse(text, "test.toml", &std::env::temp_dir()).unwrap();
        let ids: Vec<usize> = (0..sweep.cases()).collect();
        assert_eq!(ids.len(), 8);
        let alone: Vec<String> = ids
            .iter()
            .map(|&id| run_case(&sweep, id).to_json().to_string())
            .collect();
        for lockstep in [false, true] {
            let shared = Integrations::default();
            let results = run_sharing(&sweep, &ids, lockstep, &shared);
            assert!(results.iter().all(|c| c.status == "ok"), "{results:?}");
            let json: Vec<String> = results.iter().map(|c| c.to_json().to_string()).collect();
            assert_eq!(json, alone);
            assert_eq!(shared.tables.lock().unwrap().by_key.len(), 2);
        }
    }

    #[test]
    fn the_tables_kept_stay_within_their_budget_the_oldest_let_go_first() {
        let exp = taskilc_experiment::preset("lissajous").unwrap().experiment;
        let table = exp.learner().unwrap().desired_table();
        let (one, shared) = (table.bytes(), Integrations::default());
        for key in ["a", "b", "c"] {
            shared.put_table_within(key.into(), table.clone(), 2 * one + one / 2);
        }
        let tables = shared.tables.lock().unwrap();
        assert_eq!(tables.bytes, 2 * one);
        assert!(!tables.by_key.contains_key("a"));
        assert!(tables.by_key.contains_key("b") && tables.by_key.contains_key("c"));
        assert_eq!(tables.order, ["b", "c"]);
    }
}
