//! Running a study's experiments: each variant's trials to the end or to the first that fails
//! numerically, every variant of every study on as many threads as the machine has.

use super::plan::{Quantity, STUDIES, Variant};
use taskilc::{TrialMetrics, TrialRecord};
use taskilc_experiment::{Loaded, Override, Source};

/// What one experiment of a study did.
#[derive(Clone, Debug)]
pub struct VariantOutcome {
    /// The variant.
    pub variant: Variant,
    /// Its experiment's warnings.
    pub warnings: Vec<String>,
    /// Each trial's metrics, up to a failure.
    pub metrics: Vec<TrialMetrics>,
    /// Each trial's roughness of v (N).
    pub roughness: Vec<f64>,
    /// The trial that stopped it, if one did.
    pub failure: Option<String>,
    /// Compute time (s).
    pub simulate_s: f64,
}

impl VariantOutcome {
    /// The mean RMS error over the last tenth of the trials run (at least one).
    pub fn floor(&self) -> f64 {
        let n = self.metrics.len();
        let tail = (n / 10).max(1).min(n);
        self.metrics[n - tail..]
            .iter()
            .map(|m| m.rms_error_m)
            .sum::<f64>()
            / tail.max(1) as f64
    }

    /// Its name in a figure's key: the label, and where it stopped if it did.
    pub fn key(&self) -> String {
        match &self.failure {
            Some(_) => format!(
                "{} (ran away in trial {})",
                self.variant.label,
                self.metrics.len() + 1
            ),
            None => self.variant.label.to_string(),
        }
    }

    /// The quantity `q` per trial.
    pub fn series(&self, q: Quantity) -> Vec<f64> {
        match q {
            Quantity::Roughness => self.roughness.clone(),
            Quantity::Saturation => self
                .metrics
                .iter()
                .map(|m| m.saturation_s.unwrap_or(0.0))
                .collect(),
        }
    }
}

/// The RMS change of v from one sample to the next (N).
pub fn roughness(rec: &TrialRecord) -> f64 {
    let n = rec.len();
    if n < 2 {
        return 0.0;
    }
    let ss: f64 = (1..n)
        .map(|k| (rec.v[k] - rec.v[k - 1]).norm_squared())
        .sum();
    (ss / (n - 1) as f64).sqrt()
}

/// Loads a variant's experiment.
pub fn load(v: &Variant) -> Result<Loaded, String> {
    let overrides = v
        .set
        .iter()
        .map(|s| Override::parse(s))
        .collect::<Result<Vec<_>, _>>()
        .map_err(|e| e.to_string())?;
    Source::preset(v.preset)
        .and_then(|s| s.load(&overrides))
        .map_err(|e| e.to_string())
}

/// Runs a variant's trials to the end or to the first that fails numerically.
pub fn run(v: &Variant) -> Result<VariantOutcome, String> {
    let loaded = load(v)?;
    let exp = &loaded.experiment;
    let started = std::time::Instant::now();
    let mut learner = exp
        .learner_with(loaded.integration)
        .map_err(|e| e.to_string())?;
    let mut rec = learner.new_record();
    let (mut metrics, mut rough) = (Vec::new(), Vec::new());
    let mut failure = None;
    for _ in 0..exp.trials {
        match learner.run_trial(&mut rec) {
            Ok(m) => {
                metrics.push(m);
                rough.push(roughness(&rec));
            }
            Err(e) => {
                failure = Some(e.to_string());
                break;
            }
        }
    }
    Ok(VariantOutcome {
        variant: *v,
        warnings: loaded.warnings.clone(),
        metrics,
        roughness: rough,
        failure,
        simulate_s: started.elapsed().as_secs_f64(),
    })
}

/// Runs every study's experiments, on as many threads as the machine has, in a fixed order.
pub fn run_all() -> Result<Vec<Vec<VariantOutcome>>, String> {
    let jobs: Vec<(usize, Variant)> = STUDIES
        .iter()
        .enumerate()
        .flat_map(|(i, s)| s.variants.iter().map(move |v| (i, *v)))
        .collect();
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
    let next = std::sync::atomic::AtomicUsize::new(0);
    let results: Vec<std::sync::Mutex<Option<Result<VariantOutcome, String>>>> =
        jobs.iter().map(|_| std::sync::Mutex::new(None)).collect();
    std::thread::scope(|scope| {
        for _ in 0..threads.min(jobs.len()) {
            scope.spawn(|| {
                loop {
                    let j = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                    let Some((_, v)) = jobs.get(j) else { break };
                    *results[j].lock().expect("no panics") = Some(run(v));
                }
            });
        }
    });
    let mut out: Vec<Vec<VariantOutcome>> = STUDIES.iter().map(|_| Vec::new()).collect();
    for ((study, _), r) in jobs.iter().zip(results) {
        let r = r.into_inner().expect("no panics").expect("every job ran");
        out[*study].push(r?);
    }
    Ok(out)
}
