//! Learning laws: how the feedforward v_n(t) is updated between trials from the errors of the
//! trial just run (eqs. 3 and 23). Signals live on the trial's time grid, one value per sample.

pub mod convergence;
pub mod feedforward;
pub mod filter;
pub mod laws;
pub mod lifted;
pub mod model_based;

use crate::learning::filter::{FilterError, ZeroPhase};
use crate::learning::lifted::LiftedPlant;
use crate::learning::model_based::{ModelStep, TrialModel};
pub use laws::{DType, ForceLearning, LearningLaw, PType, PdType, PiType};
use nalgebra::Vector3;

/// Which part of the trial the learning update changes.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum LearnUntil {
    /// The motion, t <= T: the hold is not updated (a Q-filter still smooths it).
    Motion,
    /// The whole trial, the hold after T included (the paper's simulations).
    #[default]
    End,
}

/// A zero-phase Butterworth low-pass applied to the learned signals after each update
/// (the ILC "Q-filter"): see [`ZeroPhase`] for the meaning of the cutoff.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct QFilter {
    /// Order of one pass.
    pub order: usize,
    /// Cutoff: the -3 dB point of the forward-backward filter (Hz).
    pub cutoff_hz: f64,
}

/// Variants of the learning update, the same for v (eq. 3 or 23) and for σ (eq. 27):
///
/// ```text
/// v_n = Q( (1 - γ) v_{n-1} - Φ Δẋ_{n-1} )        σ_n = Q( (1 - γ) σ_{n-1} + Λ (λ_{n-1} - λ_d) )
/// ```
///
/// on the samples the window [`LearnUntil`] admits (the others keep their value, then pass
/// through Q as well). Q is [`QFilter`] or the identity, γ is the forgetting factor.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LearningOptions {
    /// The Q-filter.
    pub q_filter: Option<QFilter>,
    /// The forgetting factor γ in [0, 1).
    pub forgetting: f64,
    /// Where the update applies.
    pub learn_until: LearnUntil,
}

impl LearningOptions {
    /// True for the plain laws of the paper.
    pub fn is_plain(&self) -> bool {
        self.q_filter.is_none() && self.forgetting == 0.0 && self.learn_until == LearnUntil::End
    }
}

/// The learning update of a learner, on the controller's samples, with its options: the
/// signals of a trial are read at every `period`-th grid sample (every sample for a continuous
/// controller), updated there and held over each controller period. A digital controller's
/// held force of sample j first acts on the velocity at sample j + 1, so its velocity and
/// position errors are read one sample later (`lead = 1`: `v_n(j) = v_{n-1}(j) - Φ Δẋ_{n-1}(j +
/// 1)`, the sampled-data form of eq. 3, whose last sample keeps its value); the contact force
/// answers at once, and σ is learned from the same sample. Preallocated: updating does not
/// allocate.
#[derive(Clone, Debug)]
pub struct Updater {
    samples: usize,
    period: usize,
    lead: usize,
    dim: usize,
    /// Controller samples in the trial, and the first ones that learn.
    points: usize,
    learned: usize,
    forgetting: f64,
    filter: Option<ZeroPhase>,
    plain: bool,
    v: Vec<Vector3<f64>>,
    e: Vec<Vector3<f64>>,
    e_dot: Vec<Vector3<f64>>,
    sigma: Vec<f64>,
    lambda: Vec<f64>,
    signal: Vec<f64>,
    scratch: Vec<f64>,
    /// The model-based laws' model of the last trial (its storage and its top direction kept
    /// for the next).
    model: TrialModel,
}

impl Updater {
    /// The update for a grid of `samples` steps of `dt` (s), a controller of `period` grid steps
    /// (`digital`: with the one-sample lead), a task of `dim` coordinates, a motion ending at
    /// `motion_end` (s). The Q-filter is designed for the controller's rate; a cutoff at or
    /// above its Nyquist frequency is refused.
    pub fn new(
        options: &LearningOptions,
        samples: usize,
        dt: f64,
        period: usize,
        digital: bool,
        dim: usize,
        motion_end: f64,
    ) -> Result<Self, FilterError> {
        let period = period.max(1);
        let points = (samples.max(1) - 1) / period + 1;
        let learned = match options.learn_until {
            LearnUntil::End => points,
            LearnUntil::Motion => {
                ((motion_end / (period as f64 * dt) + 1e-9).floor() as usize + 1).min(points)
            }
        };
        let filter = options
            .q_filter
            .map(|q| ZeroPhase::butterworth(q.order, q.cutoff_hz, 1.0 / (period as f64 * dt)))
            .transpose()?;
        let lead = usize::from(digital);
        let plain = options.is_plain() && period == 1 && lead == 0;
        let scratch = filter.as_ref().map_or(0, |f| f.scratch_len(points));
        let (z3, z) = (vec![Vector3::zeros(); points], vec![0.0; points]);
        Ok(Self {
            samples,
            period,
            lead,
            dim,
            points,
            learned,
            forgetting: options.forgetting,
            filter,
            plain,
            v: z3.clone(),
            e: z3.clone(),
            e_dot: z3,
            sigma: z.clone(),
            lambda: z.clone(),
            signal: z,
            scratch: vec![0.0; scratch],
            model: TrialModel::default(),
        })
    }

    /// Controller samples per trial.
    pub fn points(&self) -> usize {
        self.points
    }

    /// The controller samples whose v learns, on a grid of `n` samples: the window's, less the
    /// last when the errors are read one sample later and it has no later one.
    fn learned_velocity(&self, n: usize) -> usize {
        if self.lead > 0 && (self.points - 1) * self.period + self.period >= n {
            self.learned.min(self.points - 1)
        } else {
            self.learned
        }
    }

    /// Updates the grid signals `v` (by `law` from the errors `dx`, `dx_dot`) and `sigma` (by
    /// `force` from the contact force `lambda`) in place. Does not allocate. A model-based law
    /// needs [`update_with_model`](Self::update_with_model): here it leaves v as it is.
    #[allow(clippy::too_many_arguments)]
    pub fn update(
        &mut self,
        law: &dyn LearningLaw,
        force: Option<&ForceLearning>,
        v: &mut [Vector3<f64>],
        sigma: &mut [f64],
        dx: &[Vector3<f64>],
        dx_dot: &[Vector3<f64>],
        lambda: &[f64],
    ) {
        if self.plain {
            law.update(v, dx, dx_dot);
            if let Some(f) = force {
                f.update(sigma, lambda);
            }
            return;
        }
        self.gather(v, sigma, dx, dx_dot, lambda, self.lead);
        let learned = self.learned_velocity(v.len());
        let keep = 1.0 - self.forgetting;
        for x in &mut self.v[..learned] {
            *x *= keep;
        }
        law.update(
            &mut self.v[..learned],
            &self.e[..learned],
            &self.e_dot[..learned],
        );
        self.finish(force, v, sigma);
    }

    /// The update of a model-based law ([`LearningLaw::model_based`]) on `plant`, the lifted
    /// model of the trial just run (its first `dim` inputs of each sample v, its first `dim`
    /// outputs Δx): the law's step on the learned samples from the position errors at every
    /// controller sample (the model carries a digital controller's delay, so they are read
    /// where they are), after forgetting; σ by eq. 27 and the Q-filter as for any law.
    /// Allocates (the solver's vectors). `None` for a law that is not model-based, which is
    /// updated as [`update`](Self::update) does.
    #[allow(clippy::too_many_arguments)]
    pub fn update_with_model(
        &mut self,
        law: &dyn LearningLaw,
        force: Option<&ForceLearning>,
        plant: &LiftedPlant,
        v: &mut [Vector3<f64>],
        sigma: &mut [f64],
        (dx, dx_dot): (&[Vector3<f64>], &[Vector3<f64>]),
        lambda: &[f64],
    ) -> Option<ModelStep> {
        let Some(model_law) = law.model_based() else {
            self.update(law, force, v, sigma, dx, dx_dot, lambda);
            return None;
        };
        self.gather(v, sigma, dx, dx_dot, lambda, 0);
        let (dim, learned) = (self.dim, self.learned);
        let keep = 1.0 - self.forgetting;
        let mut flat = vec![0.0; learned * dim];
        for j in 0..learned {
            for c in 0..dim {
                flat[j * dim + c] = keep * self.v[j][c];
            }
        }
        let mut e = vec![0.0; self.points * dim];
        for j in 0..self.points {
            for c in 0..dim {
                e[j * dim + c] = self.e[j][c];
            }
        }
        self.model.rebuild(plant, dim, learned);
        let step = model_law.step(&mut self.model, &e, &mut flat);
        for j in 0..learned {
            for c in 0..dim {
                self.v[j][c] = flat[j * dim + c];
            }
        }
        self.finish(force, v, sigma);
        Some(step)
    }

    /// The grid's signals at the controller's samples, the errors `lead` samples later.
    fn gather(
        &mut self,
        v: &[Vector3<f64>],
        sigma: &[f64],
        dx: &[Vector3<f64>],
        dx_dot: &[Vector3<f64>],
        lambda: &[f64],
        lead: usize,
    ) {
        let (r, n) = (self.period, v.len());
        for j in 0..self.points {
            let k = j * r;
            let ke = k + lead * r;
            self.v[j] = v[k];
            self.sigma[j] = sigma[k];
            (self.e[j], self.e_dot[j]) = if ke < n {
                (dx[ke], dx_dot[ke])
            } else {
                (Vector3::zeros(), Vector3::zeros())
            };
            self.lambda[j] = lambda[k];
        }
    }

    /// σ by eq. 27 (after forgetting), the Q-filter on both, and the samples held over the grid.
    fn finish(&mut self, force: Option<&ForceLearning>, v: &mut [Vector3<f64>], sigma: &mut [f64]) {
        let (r, n) = (self.period, v.len());
        let keep = 1.0 - self.forgetting;
        if let Some(f) = force {
            for s in &mut self.sigma[..self.learned] {
                *s *= keep;
            }
            f.update(
                &mut self.sigma[..self.learned],
                &self.lambda[..self.learned],
            );
        }
        if let Some(filter) = &self.filter {
            for c in 0..self.dim {
                for j in 0..self.points {
                    self.signal[j] = self.v[j][c];
                }
                filter.apply(&mut self.signal, &mut self.scratch);
                for j in 0..self.points {
                    self.v[j][c] = self.signal[j];
                }
            }
            if force.is_some() {
                filter.apply(&mut self.sigma, &mut self.scratch);
            }
        }
        for k in 0..n {
            v[k] = self.v[k / r];
            sigma[k] = self.sigma[k / r];
        }
    }
}

#[allow(deprecated)]
pub use feedforward::check_force_feedforward;
pub use feedforward::{
    FeedforwardError, Signal, check_feedforward, check_force_correction, task_vectors,
};

#[cfg(test)]
#[allow(clippy::needless_range_loop)]
mod tests {
    use super::*;

    #[test]
    fn updates_follow_eqs_3_and_23() {
        let dx = [Vector3::new(0.01, -0.02, 0.0), Vector3::new(0.0, 0.5, 0.0)];
        let dxd = [Vector3::new(1.0, 2.0, 0.0), Vector3::new(-3.0, 0.25, 0.0)];
        let mut v = [Vector3::new(0.1, 0.2, 0.0), Vector3::new(0.0, 0.0, 0.0)];
        DType { phi: 8.0 }.update(&mut v, &dx, &dxd);
        assert_eq!(v[0], Vector3::new(0.1 - 8.0, 0.2 - 16.0, 0.0));
        assert_eq!(v[1], Vector3::new(24.0, -2.0, 0.0));
        let mut w = [Vector3::zeros(); 2];
        PiType { phi: 8.0, psi: 4.0 }.update(&mut w, &dx, &dxd);
        assert_eq!(w[0], Vector3::new(-8.0 - 0.04, -16.0 + 0.08, 0.0));
        assert_eq!(w[1], Vector3::new(24.0, -2.0 - 2.0, 0.0));
        // P reads the position error alone; PD both, as PI does with Ψ = Φ_p
        let mut p = [Vector3::zeros(); 2];
        PType { phi_p: 4.0 }.update(&mut p, &dx, &dxd);
        assert_eq!(p[0], Vector3::new(-0.04, 0.08, 0.0));
        assert_eq!(p[1], Vector3::new(0.0, -2.0, 0.0));
        let mut pd = [Vector3::zeros(); 2];
        PdType {
            phi_p: 4.0,
            phi: 8.0,
        }
        .update(&mut pd, &dx, &dxd);
        assert_eq!(pd, w);
        assert!(!PType { phi_p: 1.0 }.appendix_a() && DType { phi: 1.0 }.appendix_a());
    }

    fn updater(options: LearningOptions, samples: usize, period: usize, digital: bool) -> Updater {
        Updater::new(&options, samples, 1e-3, period, digital, 2, 1.0).unwrap()
    }

    #[test]
    fn forgetting_converges_to_its_fixed_point() {
        // a constant velocity error e: v_n = (1 - γ) v_{n-1} - Φ e has the fixed point
        // v* = -Φ e / γ, approached as (1 - γ)^n
        let (phi, gamma) = (8.0, 0.05);
        let options = LearningOptions {
            forgetting: gamma,
            ..Default::default()
        };
        let mut up = updater(options, 11, 1, false);
        let e = vec![Vector3::new(0.01, -0.02, 0.0); 11];
        let mut v = vec![Vector3::zeros(); 11];
        let mut sigma = vec![0.0; 11];
        for _ in 0..400 {
            up.update(&DType { phi }, None, &mut v, &mut sigma, &e, &e, &[0.0; 11]);
        }
        let fixed = -phi * e[0] / gamma;
        let left = (1.0 - gamma).powi(400) * fixed.norm();
        assert!(
            (v[3] - fixed).norm() <= 1.01 * left + 1e-12,
            "{:?} against {fixed:?}",
            v[3]
        );
        // and the plain law with the same constant error grows without bound instead
        let mut plain = updater(LearningOptions::default(), 11, 1, false);
        let mut w = vec![Vector3::zeros(); 11];
        for _ in 0..400 {
            plain.update(&DType { phi }, None, &mut w, &mut sigma, &e, &e, &[0.0; 11]);
        }
        assert!((w[3] - (-400.0 * phi * e[0])).norm() < 1e-9);
    }

    #[test]
    fn the_q_filter_smooths_the_learned_signal_without_delay() {
        // one update from v = 0 with an error that is a slow sine plus sample-to-sample noise:
        // v_1 = Q(-Φ e); the slow part keeps its phase (zero-phase), the alternation is removed
        let n = 4001;
        let cutoff = 20.0;
        let options = LearningOptions {
            q_filter: Some(QFilter {
                order: 4,
                cutoff_hz: cutoff,
            }),
            ..Default::default()
        };
        let mut up = updater(options, n, 1, false);
        let f = 2.0; // Hz, well inside the pass band
        let e: Vec<Vector3<f64>> = (0..n)
            .map(|k| {
                let t = k as f64 * 1e-3;
                let alt = if k % 2 == 0 { 1.0 } else { -1.0 };
                Vector3::new((std::f64::consts::TAU * f * t).sin() + 0.3 * alt, 0.0, 0.0)
            })
            .collect();
        let (mut v, mut sigma) = (vec![Vector3::zeros(); n], vec![0.0; n]);
        up.update(
            &DType { phi: 1.0 },
            None,
            &mut v,
            &mut sigma,
            &e,
            &e,
            &vec![0.0; n],
        );
        let q = ZeroPhase::butterworth(4, cutoff, 1000.0).unwrap();
        let g = q.gain(f);
        for k in 1000..3000 {
            let t = k as f64 * 1e-3;
            let expected = -g * (std::f64::consts::TAU * f * t).sin();
            assert!(
                (v[k].x - expected).abs() < 1e-4,
                "sample {k}: {} against {expected}",
                v[k].x
            );
        }
    }

    #[test]
    fn learn_until_t_keeps_the_hold_and_a_digital_update_reads_one_sample_later() {
        // 11 samples, T = 0.005 s with dt = 1 ms: samples 0..=5 learn, 6..=10 keep their value
        let options = LearningOptions {
            learn_until: LearnUntil::Motion,
            ..Default::default()
        };
        let mut up = Updater::new(&options, 11, 1e-3, 1, false, 2, 0.005).unwrap();
        let e: Vec<Vector3<f64>> = (0..11).map(|k| Vector3::new(k as f64, 0.0, 0.0)).collect();
        let (mut v, mut sigma) = (vec![Vector3::zeros(); 11], vec![0.0; 11]);
        up.update(
            &DType { phi: 1.0 },
            None,
            &mut v,
            &mut sigma,
            &e,
            &e,
            &[0.0; 11],
        );
        for k in 0..11 {
            let expected = if k <= 5 { -(k as f64) } else { 0.0 };
            assert_eq!(v[k].x, expected, "sample {k}");
        }
        // a digital controller of period 2: v(j) learns from the error at sample j + 1, and is
        // held over the period; the last controller sample has nothing later and keeps 0
        let mut up = updater(LearningOptions::default(), 11, 2, true);
        assert_eq!(up.points(), 6);
        let (mut v, mut sigma) = (vec![Vector3::zeros(); 11], vec![0.0; 11]);
        up.update(
            &DType { phi: 1.0 },
            None,
            &mut v,
            &mut sigma,
            &e,
            &e,
            &[0.0; 11],
        );
        for k in 0..11 {
            let j = k / 2;
            let expected = if j < 5 { -((2 * j + 2) as f64) } else { 0.0 };
            assert_eq!(v[k].x, expected, "sample {k}");
        }
    }

    #[test]
    fn force_learning_takes_the_same_variants() {
        // σ_n = (1 - γ) σ_{n-1} + Λ (λ - λ_d): a constant excess force e has the fixed point
        // σ* = Λ e / γ; with learn_until = "T" the hold keeps σ = 0
        let options = LearningOptions {
            forgetting: 0.1,
            learn_until: LearnUntil::Motion,
            ..Default::default()
        };
        let mut up = Updater::new(&options, 5, 1e-3, 1, false, 2, 0.002).unwrap();
        let force = ForceLearning {
            lambda_d: 1.0,
            gain: 0.5,
        };
        let zero = vec![Vector3::zeros(); 5];
        let (mut v, mut sigma) = (zero.clone(), vec![0.0; 5]);
        for _ in 0..300 {
            up.update(
                &DType { phi: 1.0 },
                Some(&force),
                &mut v,
                &mut sigma,
                &zero,
                &zero,
                &[1.2; 5],
            );
        }
        let fixed = 0.5 * 0.2 / 0.1;
        for k in 0..5 {
            let expected = if k <= 2 { fixed } else { 0.0 };
            assert!(
                (sigma[k] - expected).abs() < 1e-12,
                "sample {k}: {}",
                sigma[k]
            );
        }
    }
}
