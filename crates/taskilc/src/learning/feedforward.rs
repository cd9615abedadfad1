//! The learned signals as given from outside (a warm start, a file, a real robot's learning):
//! a feedforward v_n of one finite value per grid sample, zero beyond the task's coordinates,
//! and a force correction σ_n (eq. 27) with contact; refused with a [`FeedforwardError`].

use crate::error::ExperimentError;
use nalgebra::Vector3;
use std::fmt;

/// A feedforward given as rows of `m` task components (row-major, as arrays and files hold it)
/// as one vector per sample, zero beyond the task's coordinates.
pub fn task_vectors(flat: &[f64], m: usize) -> Vec<Vector3<f64>> {
    flat.chunks(m.max(1))
        .map(|r| {
            let mut x = Vector3::zeros();
            let k = r.len().min(3);
            x.as_mut_slice()[..k].copy_from_slice(&r[..k]);
            x
        })
        .collect()
}

/// Which learned signal a [`FeedforwardError`] is about.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Signal {
    /// The task-space feedforward v_n (N).
    Feedforward,
    /// The force correction σ_n of eq. 27 (N).
    ForceCorrection,
}

impl Signal {
    /// Its name in refusals: `feedforward`, `force_correction_n` (the trial CSV's name).
    pub fn name(self) -> &'static str {
        match self {
            Self::Feedforward => "feedforward",
            Self::ForceCorrection => "force_correction_n",
        }
    }
}

impl fmt::Display for Signal {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// Why a learned signal given from outside was refused. Its text names the signal and the sample
/// (from 1) as [`ExperimentError`] words a parameter, which it converts to.
#[derive(Clone, Debug, PartialEq)]
pub enum FeedforwardError {
    /// Not one value per grid sample.
    Length {
        /// The signal.
        signal: Signal,
        /// The values given.
        given: usize,
        /// The grid's samples.
        samples: usize,
    },
    /// A value that is not finite.
    NotFinite {
        /// The signal.
        signal: Signal,
        /// The sample, from 1.
        sample: usize,
        /// The value as given: `(v_x, v_y)` over the task's coordinates, or σ.
        value: String,
    },
    /// A feedforward with a component beyond the task's coordinates that is not zero.
    BeyondTask {
        /// The sample, from 1.
        sample: usize,
        /// The value given, all three components.
        value: String,
        /// The task's number of coordinates.
        task_dim: usize,
    },
    /// A force correction that is not zero in an experiment without contact.
    WithoutContact {
        /// The sample, from 1.
        sample: usize,
        /// The value given (N).
        value: f64,
    },
}

impl From<FeedforwardError> for ExperimentError {
    fn from(e: FeedforwardError) -> Self {
        match e {
            FeedforwardError::Length {
                signal,
                given,
                samples,
            } => ExperimentError::new(
                signal.name(),
                format!("{given} samples"),
                format!("must have one value per grid sample, {samples}"),
            ),
            FeedforwardError::NotFinite {
                signal,
                sample,
                value,
            } => ExperimentError::new(format!("{signal}[{sample}]"), value, "must be finite"),
            FeedforwardError::BeyondTask {
                sample,
                value,
                task_dim,
            } => ExperimentError::new(
                format!("feedforward[{sample}]"),
                value,
                format!(
                    "has a component beyond the task's {task_dim} coordinates: it must be zero"
                ),
            ),
            FeedforwardError::WithoutContact { sample, value } => ExperimentError::new(
                format!("force_correction_n[{sample}]"),
                value,
                "must be zero: the experiment has no contact",
            ),
        }
    }
}

impl fmt::Display for FeedforwardError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&ExperimentError::from(self.clone()).line())
    }
}

impl std::error::Error for FeedforwardError {}

/// Checks a feedforward v_n for a grid of `samples` samples and a task of `m` coordinates: one
/// finite value per sample, zero beyond the task's coordinates.
pub fn check_feedforward(
    v: &[Vector3<f64>],
    samples: usize,
    m: usize,
) -> Result<(), FeedforwardError> {
    if v.len() != samples {
        return Err(FeedforwardError::Length {
            signal: Signal::Feedforward,
            given: v.len(),
            samples,
        });
    }
    let shown = |x: &Vector3<f64>, upto: usize| {
        let parts: Vec<String> = x.iter().take(upto).map(|c| c.to_string()).collect();
        format!("({})", parts.join(", "))
    };
    if let Some(k) = v
        .iter()
        .position(|x| !x.iter().take(m).all(|c| c.is_finite()))
    {
        return Err(FeedforwardError::NotFinite {
            signal: Signal::Feedforward,
            sample: k + 1,
            value: shown(&v[k], m),
        });
    }
    if let Some(k) = v.iter().position(|x| x.iter().skip(m).any(|c| *c != 0.0)) {
        return Err(FeedforwardError::BeyondTask {
            sample: k + 1,
            value: shown(&v[k], 3),
            task_dim: m,
        });
    }
    Ok(())
}

/// Checks a force correction σ_n (eq. 27): empty (zeros), or with contact one finite value per
/// grid sample; without contact only empty or zeros.
pub fn check_force_correction(
    sigma: &[f64],
    samples: usize,
    contact: bool,
) -> Result<(), FeedforwardError> {
    if sigma.is_empty() {
        return Ok(());
    }
    if sigma.len() != samples {
        return Err(FeedforwardError::Length {
            signal: Signal::ForceCorrection,
            given: sigma.len(),
            samples,
        });
    }
    if let Some(k) = sigma.iter().position(|x| !x.is_finite()) {
        return Err(FeedforwardError::NotFinite {
            signal: Signal::ForceCorrection,
            sample: k + 1,
            value: sigma[k].to_string(),
        });
    }
    if !contact && let Some(k) = sigma.iter().position(|x| *x != 0.0) {
        return Err(FeedforwardError::WithoutContact {
            sample: k + 1,
            value: sigma[k],
        });
    }
    Ok(())
}

/// The former name of [`check_force_correction`].
#[deprecated(note = "renamed `check_force_correction`, after the force correction sigma_n")]
pub fn check_force_feedforward(
    sigma: &[f64],
    samples: usize,
    contact: bool,
) -> Result<(), FeedforwardError> {
    check_force_correction(sigma, samples, contact)
}
