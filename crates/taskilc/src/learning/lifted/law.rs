//! The learning update's linear part on the lifted signals: `z' = U_z z + U_y y`, with the
//! experiment's law, forgetting, window, one-sample lead and Q-filter, and its transpose.
//!
//! The update itself has one home, [`Updater`]; [`LawMap`] reads the law's per-sample gains off
//! it by probing (`v' = M_v v + M_p Δx + M_d Δx-dot`, `σ' = σ + Λ λ`) and checks, on a
//! pseudo-random signal, that applying them equals the updater's own action to round-off: a
//! law that is not linear and local in time (one sample's update reading only that sample) is
//! refused rather than certified wrongly. The transpose is checked against it by
//! `⟨U x, y⟩ = ⟨x, Uᵀ y⟩` in the tests.

use crate::learning::filter::ZeroPhase;
use crate::learning::{ForceLearning, LearningLaw, Updater};
use nalgebra::{DMatrix, Matrix3, Vector3};

/// Why a learning update has no linear lifted map.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LawMapError {
    /// The law's update of one sample is not linear in that sample's v and errors alone.
    #[error(
        "the learning law {law} is not linear and local in time (its update differs from the per-sample linear map by {mismatch:.1e}): the certificate covers laws that are"
    )]
    NotLinear {
        /// The law's name.
        law: &'static str,
        /// The relative difference found.
        mismatch: f64,
    },
    /// A model-based law: its update depends on the model of each trial.
    #[error(
        "learning.law = \"{0}\": a model-based law relinearises its model every trial, and its trial-to-trial map is not yet certified (the D, PI, P and PD laws are)"
    )]
    ModelBased(&'static str),
    /// Fewer than two controller samples.
    #[error("a trial of {points} controller samples is too short to certify")]
    TooShort {
        /// Controller samples.
        points: usize,
    },
}

/// The linear part of a learning update on the lifted signals: z = (v, σ) per controller
/// sample (σ with force learning), y = (Δx, Δx-dot, λ) (λ with contact), both sample-major.
#[derive(Clone, Debug)]
pub struct LawMap {
    name: &'static str,
    points: usize,
    dim: usize,
    force: bool,
    contact: bool,
    lead: usize,
    learned_v: usize,
    learned_sigma: usize,
    keep: f64,
    mv: Matrix3<f64>,
    mp: Matrix3<f64>,
    md: Matrix3<f64>,
    lambda_gain: f64,
    filter: Option<ZeroPhase>,
}

/// One sample's update by `law`, from v, Δx, Δx-dot.
fn probe(
    law: &dyn LearningLaw,
    v: Vector3<f64>,
    e: Vector3<f64>,
    ed: Vector3<f64>,
) -> Vector3<f64> {
    let mut out = [v];
    law.update(&mut out, &[e], &[ed]);
    out[0]
}

impl LawMap {
    /// The linear part of `updater` running `law` (and the force learning `force`, whose λ_d
    /// is an offset, not part of it), with `contact` saying whether the outputs include λ.
    pub fn new(
        updater: &Updater,
        law: &dyn LearningLaw,
        force: Option<&ForceLearning>,
        contact: bool,
    ) -> Result<Self, LawMapError> {
        if law.model_based().is_some() {
            return Err(LawMapError::ModelBased(law.name()));
        }
        let points = updater.points;
        if points < 2 {
            return Err(LawMapError::TooShort { points });
        }
        let dim = updater.dim;
        let unit = |c: usize| {
            let mut u = Vector3::zeros();
            u[c] = 1.0;
            u
        };
        let (mut mv, mut mp, mut md) = (Matrix3::zeros(), Matrix3::zeros(), Matrix3::zeros());
        let z = Vector3::zeros();
        for c in 0..dim {
            mv.set_column(c, &probe(law, unit(c), z, z));
            mp.set_column(c, &probe(law, z, unit(c), z));
            md.set_column(c, &probe(law, z, z, unit(c)));
        }
        let map = Self {
            name: law.name(),
            points,
            dim,
            force: force.is_some(),
            contact: contact || force.is_some(),
            lead: updater.lead,
            learned_v: updater.learned_velocity(updater.samples),
            learned_sigma: updater.learned,
            keep: 1.0 - updater.forgetting,
            mv,
            mp,
            md,
            lambda_gain: force.map_or(0.0, |f| f.gain),
            filter: updater.filter.clone(),
        };
        let mismatch = map.mismatch_with(updater, law, force);
        let offset = probe(law, z, z, z).norm();
        if mismatch.is_nan() || mismatch > 1e-10 || offset != 0.0 {
            return Err(LawMapError::NotLinear {
                law: law.name(),
                mismatch: mismatch.max(offset),
            });
        }
        Ok(map)
    }

    /// The relative difference between this map and the updater's own action on a
    /// pseudo-random signal (the force learning's λ_d set to 0).
    fn mismatch_with(
        &self,
        updater: &Updater,
        law: &dyn LearningLaw,
        force: Option<&ForceLearning>,
    ) -> f64 {
        let (nz, ny) = (self.inputs(), self.outputs());
        let mut s = 0x2545_f491_4f6c_dd1d_u64;
        let mut next = || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        let z: Vec<f64> = (0..self.points * nz).map(|_| next()).collect();
        let y: Vec<f64> = (0..self.points * ny).map(|_| next()).collect();
        let mut mine = vec![0.0; z.len()];
        self.apply(&z, &y, &mut mine);
        let linear = force.map(|f| ForceLearning {
            lambda_d: 0.0,
            gain: f.gain,
        });
        let theirs = self.through_updater(updater, law, linear.as_ref(), &z, &y);
        let scale = theirs
            .iter()
            .fold(0.0_f64, |m, x| m.max(x.abs()))
            .max(1e-300);
        mine.iter()
            .zip(&theirs)
            .fold(0.0_f64, |m, (a, b)| m.max((a - b).abs()))
            / scale
    }

    /// The update of `updater` on the lifted signals: z and y spread onto its grid (v held over
    /// each controller period, the errors at the controller's samples), updated, read back.
    pub fn through_updater(
        &self,
        updater: &Updater,
        law: &dyn LearningLaw,
        force: Option<&ForceLearning>,
        z: &[f64],
        y: &[f64],
    ) -> Vec<f64> {
        let (n, r) = (updater.samples, updater.period);
        let (m, nz, ny) = (self.dim, self.inputs(), self.outputs());
        let mut v = vec![Vector3::zeros(); n];
        let mut sigma = vec![0.0; n];
        let mut dx = vec![Vector3::zeros(); n];
        let mut dx_dot = vec![Vector3::zeros(); n];
        let mut lambda = vec![0.0; n];
        for k in 0..n {
            let j = k / r;
            for c in 0..m {
                v[k][c] = z[j * nz + c];
            }
            if self.force {
                sigma[k] = z[j * nz + m];
            }
            if k % r == 0 {
                for c in 0..m {
                    dx[k][c] = y[j * ny + c];
                    dx_dot[k][c] = y[j * ny + m + c];
                }
                if self.contact {
                    lambda[k] = y[j * ny + 2 * m];
                }
            }
        }
        let mut up = updater.clone();
        up.update(law, force, &mut v, &mut sigma, &dx, &dx_dot, &lambda);
        let mut out = vec![0.0; self.points * nz];
        for j in 0..self.points {
            for c in 0..m {
                out[j * nz + c] = v[j * r][c];
            }
            if self.force {
                out[j * nz + m] = sigma[j * r];
            }
        }
        out
    }

    /// The law's name.
    pub fn name(&self) -> &'static str {
        self.name
    }
    /// Controller samples P.
    pub fn points(&self) -> usize {
        self.points
    }
    /// Task coordinates.
    pub fn dim(&self) -> usize {
        self.dim
    }
    /// Inputs per sample: v, and σ with force learning.
    pub fn inputs(&self) -> usize {
        self.dim + usize::from(self.force)
    }
    /// Outputs per sample: Δx, Δx-dot, and λ with contact.
    pub fn outputs(&self) -> usize {
        2 * self.dim + usize::from(self.contact)
    }
    /// Whether σ is learned (eq. 27).
    pub fn learns_force(&self) -> bool {
        self.force
    }
    /// Samples between a sample's input and the error it learns from (1 for a digital
    /// controller).
    pub fn lead(&self) -> usize {
        self.lead
    }
    /// Whether the update is filtered (then it mixes samples: the map is not causal).
    pub fn is_filtered(&self) -> bool {
        self.filter.is_some()
    }

    /// The same law with its velocity-error gain M_d multiplied by `factor` (Φ → factor Φ).
    pub fn with_velocity_gain_scaled(&self, factor: f64) -> Self {
        Self {
            md: self.md * factor,
            ..self.clone()
        }
    }

    /// The same law with the force gain Λ of eq. 27 replaced.
    pub fn with_force_gain(&self, gain: f64) -> Self {
        Self {
            lambda_gain: gain,
            ..self.clone()
        }
    }

    /// The force gain Λ (0 without force learning).
    pub fn force_gain(&self) -> f64 {
        self.lambda_gain
    }

    /// Whether input coordinate `i` (sample-major) changes from trial to trial: everything
    /// with a Q-filter; else the samples of the learning window.
    pub fn is_active(&self, i: usize) -> bool {
        if self.filter.is_some() {
            return true;
        }
        let (j, c) = (i / self.inputs(), i % self.inputs());
        if c < self.dim {
            j < self.learned_v
        } else {
            j < self.learned_sigma
        }
    }

    /// `out = U_z z + U_y y`: the update's linear part (λ_d = 0).
    pub fn apply(&self, z: &[f64], y: &[f64], out: &mut [f64]) {
        let (m, nz, ny, p) = (self.dim, self.inputs(), self.outputs(), self.points);
        out.copy_from_slice(z);
        for j in 0..p {
            let o = &mut out[j * nz..(j + 1) * nz];
            if j < self.learned_v {
                let v = Vector3::from_fn(|c, _| if c < m { z[j * nz + c] } else { 0.0 });
                let (mut e, mut ed) = (Vector3::zeros(), Vector3::zeros());
                let jl = j + self.lead;
                if jl < p {
                    for c in 0..m {
                        e[c] = y[jl * ny + c];
                        ed[c] = y[jl * ny + m + c];
                    }
                }
                let w = self.mv * (self.keep * v) + self.mp * e + self.md * ed;
                o[..m].copy_from_slice(&w.as_slice()[..m]);
            }
            if self.force && j < self.learned_sigma {
                o[m] = self.keep * z[j * nz + m] + self.lambda_gain * y[j * ny + 2 * m];
            }
        }
        self.filter_in_place(out, false);
    }

    /// The transpose: `zbar = U_zᵀ r`, `ybar = U_yᵀ r`.
    pub fn transpose(&self, r: &[f64], zbar: &mut [f64], ybar: &mut [f64]) {
        let (m, nz, ny, p) = (self.dim, self.inputs(), self.outputs(), self.points);
        let mut t = r.to_vec();
        self.filter_in_place(&mut t, true);
        zbar.copy_from_slice(&t);
        ybar.fill(0.0);
        for j in 0..p {
            let tj = &t[j * nz..(j + 1) * nz];
            if j < self.learned_v {
                let w = Vector3::from_fn(|c, _| if c < m { tj[c] } else { 0.0 });
                let zv = self.mv.transpose() * w * self.keep;
                zbar[j * nz..j * nz + m].copy_from_slice(&zv.as_slice()[..m]);
                let jl = j + self.lead;
                if jl < p {
                    let (yp, yd) = (self.mp.transpose() * w, self.md.transpose() * w);
                    for c in 0..m {
                        ybar[jl * ny + c] += yp[c];
                        ybar[jl * ny + m + c] += yd[c];
                    }
                }
            }
            if self.force && j < self.learned_sigma {
                zbar[j * nz + m] = self.keep * tj[m];
                ybar[j * ny + 2 * m] += self.lambda_gain * tj[m];
            }
        }
    }

    /// Q (or, with `transposed`, Qᵀ = W Q W⁻¹, Q being self-adjoint in the DCT-I weights W) on
    /// every learned coordinate over the trial's samples.
    fn filter_in_place(&self, x: &mut [f64], transposed: bool) {
        let Some(q) = &self.filter else { return };
        let (nz, p) = (self.inputs(), self.points);
        let mut signal = vec![0.0; p];
        let mut scratch = vec![0.0; q.scratch_len(p)];
        for c in 0..nz {
            for j in 0..p {
                signal[j] = x[j * nz + c];
            }
            if transposed {
                signal[0] *= 2.0;
                signal[p - 1] *= 2.0;
            }
            q.apply(&mut signal, &mut scratch);
            if transposed {
                signal[0] *= 0.5;
                signal[p - 1] *= 0.5;
            }
            for j in 0..p {
                x[j * nz + c] = signal[j];
            }
        }
    }

    /// E's diagonal block at sample j (nz × nz) from G's blocks `g_jj` = G_{j,j} and `g_next`
    /// = G_{j+1,j}: the trial-to-trial map of sample j's input alone, for a causal map
    /// (no filter; with the one-sample lead, a held input).
    pub fn diagonal_block(
        &self,
        j: usize,
        g_jj: &DMatrix<f64>,
        g_next: Option<&DMatrix<f64>>,
    ) -> DMatrix<f64> {
        let (m, nz) = (self.dim, self.inputs());
        let mut e = DMatrix::identity(nz, nz);
        if j < self.learned_v {
            let g = if self.lead == 0 { Some(g_jj) } else { g_next };
            for r in 0..m {
                for c in 0..nz {
                    let mut x = if c < m {
                        self.keep * self.mv[(r, c)]
                    } else {
                        0.0
                    };
                    if let Some(g) = g {
                        for i in 0..m {
                            x += self.mp[(r, i)] * g[(i, c)] + self.md[(r, i)] * g[(m + i, c)];
                        }
                    }
                    e[(r, c)] = x;
                }
            }
        }
        if self.force && j < self.learned_sigma {
            for c in 0..nz {
                let own = if c == m { self.keep } else { 0.0 };
                e[(m, c)] = own + self.lambda_gain * g_jj[(2 * m, c)];
            }
        }
        e
    }
}
