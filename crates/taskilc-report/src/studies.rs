//! The imperfect-world studies (`taskilc studies`): what breaks when the robot is not the model,
//! and what repairs it. Each study runs a few built-in experiments (`taskilc run NAME` runs any
//! one of them alone), draws their convergence side by side and reports the numbers a
//! conclusion can be drawn from: the first and last trial, the floor (the mean over the last
//! tenth of the trials), a trial that ran away.

use crate::frame::Heading;
use crate::paper::{esc, head};
use crate::plot::{self, ConvergenceFigure};
use serde_json::json;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use taskilc::{TrialMetrics, TrialRecord};
use taskilc_experiment::{Loaded, Override, Source};
use taskilc_output::StagedDir;

/// One experiment of a study: a built-in experiment, with overrides.
#[derive(Clone, Copy, Debug)]
pub struct Variant {
    /// How the figure's key names it.
    pub label: &'static str,
    /// The built-in experiment.
    pub preset: &'static str,
    /// Overrides, `path=value`.
    pub set: &'static [&'static str],
}

/// A study: a question and the experiments that answer it.
#[derive(Clone, Copy, Debug)]
pub struct Study {
    /// Names its figure and its section.
    pub slug: &'static str,
    /// Heading.
    pub title: &'static str,
    /// What it asks.
    pub question: &'static str,
    /// Its experiments.
    pub variants: &'static [Variant],
    /// A second figure of another per-trial quantity, when the study is about it.
    pub second: Option<Quantity>,
}

/// A per-trial quantity a study draws besides the RMS error.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Quantity {
    /// The RMS change of the learned v from one sample to the next (N): its roughness.
    Roughness,
    /// The time an actuator spent saturated (s).
    Saturation,
}

const fn v(label: &'static str, preset: &'static str, set: &'static [&'static str]) -> Variant {
    Variant { label, preset, set }
}

/// The five studies of issue 13.
pub const STUDIES: [Study; 5] = [
    Study {
        slug: "noise",
        title: "1. Measurement noise over 200 trials, with and without a Q-filter",
        question: "Does the error drift back up when the learning update integrates sensor noise trial after trial, and what does a zero-phase Q-filter change?",
        variants: &[
            v(
                "noiseless sensors",
                "noise",
                &["sensing.q_noise_deg=0", "sensing.qdot_noise_radps=0"],
            ),
            v("noisy sensors, plain D-type", "noise", &[]),
            v("noisy sensors, 10 Hz Q-filter", "noise-qfilter", &[]),
        ],
        second: Some(Quantity::Roughness),
    },
    Study {
        slug: "mismatch",
        title: "2. A 20 % heavier robot with joint friction",
        question: "How far does learning get when the plant is 20 % heavier than the model the damping is tuned on, and its joints have viscous and Coulomb friction?",
        variants: &[
            v("the model's robot", "lissajous", &["learning.trials=30"]),
            v("20 % heavier, friction", "mismatch-friction", &[]),
        ],
        second: None,
    },
    Study {
        slug: "rate",
        title: "3. A digital controller at 1000, 250 and 100 Hz",
        question: "What does sampling the controller cost: which gains stay stable, and how fast does learning converge at each rate?",
        variants: &[
            v("1 kHz, paper gains", "rate-1000", &[]),
            v("250 Hz, paper gains", "rate-1000", &["control.rate_hz=250"]),
            v(
                "1 kHz, slow gains",
                "rate-slow-gains",
                &["control.rate_hz=1000"],
            ),
            v(
                "250 Hz, slow gains",
                "rate-slow-gains",
                &["control.rate_hz=250"],
            ),
            v("100 Hz, slow gains", "rate-slow-gains", &[]),
        ],
        second: None,
    },
    Study {
        slug: "reset",
        title: "4. Reset errors",
        question: "What floor does a start posture that differs from trial to trial set on the error learning can reach?",
        variants: &[
            v("exact reset", "lissajous", &["learning.trials=40"]),
            v(
                "0.05 deg per joint",
                "reset-errors",
                &["trials.reset_error_deg=0.05"],
            ),
            v("0.2 deg per joint", "reset-errors", &[]),
        ],
        second: None,
    },
    Study {
        slug: "saturation",
        title: "5. Torque saturation",
        question: "What happens when the learned motion asks for more torque than the actuators have?",
        variants: &[
            v("unlimited torque", "lissajous", &["learning.trials=30"]),
            v("saturating at 1.0, 0.5, 0.1, 0.02 N m", "saturation", &[]),
        ],
        second: Some(Quantity::Saturation),
    },
];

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

/// The per-study figures, `studies.json` and `report.html`, in the staged folder, then moved
/// into place. Returns the folder.
pub fn write_studies(
    staged: StagedDir,
    outcomes: &[Vec<VariantOutcome>],
) -> Result<PathBuf, String> {
    let dir = staged.path();
    for (study, outs) in STUDIES.iter().zip(outcomes) {
        let series = |f: &dyn Fn(&VariantOutcome) -> Vec<f64>| {
            outs.iter().map(|o| (o.key(), f(o))).collect::<Vec<_>>()
        };
        plot::write_figure(
            &ConvergenceFigure {
                heading: Heading::new(study.title, "true RMS endpoint error per trial"),
                series: series(&|o| o.metrics.iter().map(|m| m.rms_error_m).collect()),
                quantity: "RMS endpoint error (m)",
                log: true,
            },
            dir,
            study.slug,
        )?;
        if let Some(q) = study.second {
            let (stem, what, log) = match q {
                Quantity::Roughness => ("roughness", "RMS change of v between samples (N)", true),
                Quantity::Saturation => ("saturated", "time an actuator is saturated (s)", false),
            };
            plot::write_figure(
                &ConvergenceFigure {
                    heading: Heading::new(study.title, what),
                    series: series(&|o| o.series(q)),
                    quantity: what,
                    log,
                },
                dir,
                &format!("{}-{stem}", study.slug),
            )?;
        }
    }
    taskilc_output::write_json(&dir.join("studies.json"), &studies_json(outcomes))?;
    std::fs::write(dir.join("report.html"), report_html(outcomes))
        .map_err(|e| format!("{}: {e}", dir.display()))?;
    staged.commit()
}

/// The second figure's stem of a study, if it has one.
pub fn second_stem(study: &Study) -> Option<String> {
    study.second.map(|q| match q {
        Quantity::Roughness => format!("{}-roughness", study.slug),
        Quantity::Saturation => format!("{}-saturated", study.slug),
    })
}

/// Every number of the studies, as JSON.
pub fn studies_json(outcomes: &[Vec<VariantOutcome>]) -> serde_json::Value {
    let studies: Vec<serde_json::Value> = STUDIES
        .iter()
        .zip(outcomes)
        .map(|(s, outs)| {
            json!({
                "study": s.slug,
                "title": s.title,
                "question": s.question,
                "variants": outs.iter().map(variant_json).collect::<Vec<_>>(),
            })
        })
        .collect();
    json!({ "studies": studies })
}

fn variant_json(o: &VariantOutcome) -> serde_json::Value {
    let m = &o.metrics;
    json!({
        "label": o.variant.label,
        "experiment": o.variant.preset,
        "overrides": o.variant.set,
        "trials_run": m.len(),
        "failure": o.failure,
        "warnings": o.warnings,
        "first_rms_error_m": m.first().map(|m| m.rms_error_m),
        "last_rms_error_m": m.last().map(|m| m.rms_error_m),
        "best_rms_error_m": m.iter().map(|m| m.rms_error_m).reduce(f64::min),
        "floor_rms_error_m": (!m.is_empty()).then(|| o.floor()),
        "rms_error_m": m.iter().map(|m| m.rms_error_m).collect::<Vec<_>>(),
        "measured_rms_error_m": m.iter().map(|m| m.measured.map(|e| e.rms_error_m)).collect::<Vec<_>>(),
        "max_torque_nm": m.iter().map(|m| m.max_torque_nm).collect::<Vec<_>>(),
        "saturation_s": m.iter().map(|m| m.saturation_s).collect::<Vec<_>>(),
        "v_roughness_n": o.roughness,
        "simulate_s": o.simulate_s,
    })
}

fn report_html(outcomes: &[Vec<VariantOutcome>]) -> String {
    let mut h = head("taskilc: a real robot is not the model");
    h.push_str(
        r#"<h1>A real robot is not the model</h1>
<p>Five studies of the Lissajous experiment of Section III in an imperfect world: sensor noise,
a mismatched plant with friction, a digital controller, reset errors, saturating actuators.
Every experiment is built in (<code>taskilc run NAME</code>); every number is in
<a href="studies.json">studies.json</a>. The floor is the mean RMS error over the last tenth of
the trials.</p>
"#,
    );
    for (s, outs) in STUDIES.iter().zip(outcomes) {
        let _ = writeln!(
            h,
            r#"<h2 id="{0}">{1}</h2><p>{2}</p><figure><a href="{0}.svg"><img src="{0}.png" alt="{0}"></a></figure>"#,
            s.slug,
            esc(s.title),
            esc(s.question)
        );
        if let Some(stem) = second_stem(s) {
            let _ = writeln!(
                h,
                r#"<figure><a href="{stem}.svg"><img src="{stem}.png" alt="{stem}"></a></figure>"#
            );
        }
        h.push_str("<table><tr><th>experiment</th><th>built-in</th><th>trials</th><th>trial 1 (m)</th><th>last (m)</th><th>floor (m)</th><th>best (m)</th><th>largest torque (N m)</th><th>stopped</th></tr>\n");
        for o in outs {
            let m = &o.metrics;
            let cell = |x: Option<f64>| x.map_or("-".to_string(), |x| format!("{x:.3e}"));
            let _ = writeln!(
                h,
                "<tr><td>{}</td><td><code>{}{}</code></td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
                esc(o.variant.label),
                o.variant.preset,
                o.variant
                    .set
                    .iter()
                    .map(|s| format!(" --set {s}"))
                    .collect::<String>(),
                m.len(),
                cell(m.first().map(|m| m.rms_error_m)),
                cell(m.last().map(|m| m.rms_error_m)),
                cell((!m.is_empty()).then(|| o.floor())),
                cell(m.iter().map(|m| m.rms_error_m).reduce(f64::min)),
                cell(m.iter().map(|m| m.max_torque_nm).reduce(f64::max)),
                o.failure.as_deref().map_or("-".into(), esc)
            );
        }
        h.push_str("</table>\n");
        let warnings: Vec<String> = outs
            .iter()
            .flat_map(|o| {
                o.warnings
                    .iter()
                    .map(|w| format!("{}: {w}", o.variant.label))
            })
            .collect();
        if !warnings.is_empty() {
            h.push_str("<ul>");
            for w in warnings {
                let _ = write!(h, "<li class=\"warn\">{}</li>", esc(&w));
            }
            h.push_str("</ul>\n");
        }
    }
    h.push_str("</body></html>\n");
    h
}

/// The folder a study run writes by default.
pub fn default_out() -> &'static Path {
    Path::new("out/studies")
}
