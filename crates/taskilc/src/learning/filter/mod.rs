//! The zero-phase low-pass Q-filter of the filtered learning update
//! `v_n = Q(v_{n-1} - Φ e_{n-1})`: a digital Butterworth low-pass filter run forward and then
//! backward over a whole trial's samples (like `scipy.signal.sosfiltfilt`), so the learned signal
//! is smoothed with no phase lag.
//!
//! # Design
//!
//! [`ZeroPhase::butterworth`] designs one pass of order N by the bilinear transform with
//! frequency pre-warping, as a cascade of second-order sections (plus one first-order section
//! for odd N), each normalised to unit DC gain and run in transposed direct form II.
//!
//! # The cutoff is the -3 dB point of both passes together
//!
//! Forward-backward filtering multiplies the spectrum by `|H(f)|²`, the single pass's squared
//! magnitude. The cutoff f_c given to the design is where this *combined* gain is `1/√2`
//! (-3 dB), so the single pass's own cutoff lies higher: with the pre-warped
//! `Ω_c = 2 f_s tan(π f_c / f_s)`, the single-pass analog Butterworth cutoff is
//! `Ω_1 = Ω_c / (√2 - 1)^(1/(2N))`, so that `|H|² = 1 / (1 + (Ω_c/Ω_1)^(2N)) = 1/√2` at f_c.
//! (`scipy.signal.filtfilt` with `butter(N, f_c)` instead puts the single pass's -3 dB point
//! at f_c, hence -6 dB of the combined response there.)
//!
//! # Edges
//!
//! [`ZeroPhase::apply`] filters the **whole-sample symmetric, periodic extension** of the
//! signal: with `L = len - 1`, sample `i` of the extension (any integer i) is `x[j]`, where
//! `j = i mod 2L` folded into `0..=L` by `j → 2L - j` (an even mirror about both end samples,
//! repeated with period `2L`: `… x2 x1 | x0 x1 … x_L | x_{L-1} x_{L-2} … x0 x1 …`). It is
//! padded by `pad = max(len - 1, settle)` samples at each end, where
//! `settle = ⌈37 τ⌉` and `τ = -1 / ln r_max` is the time constant (samples) of the slowest pole
//! of one pass, `r_max` the largest pole magnitude of the sections (`√a2` for a complex pair of
//! `1 + a1 z⁻¹ + a2 z⁻²`, the larger root's magnitude for real roots, `|a1|` for the first-order
//! section). Each pass starts in the steady state of its first sample; since `e^-37 ≈ 8.5e-17`,
//! the start-up transient has decayed to round-off before the pass reaches the original
//! samples, in both passes.
//!
//! To round-off, the filter is thus the *circular* forward-backward filtering of the periodic
//! symmetric extension, which is diagonal in the DCT-I basis `cos(π k i / L)`, k = 0..=L, with
//! the eigenvalues `|H(e^{jω_k})|² ∈ [0, 1]`, `ω_k = π k / L`. As a linear operator Q on the
//! trial's samples it is therefore zero phase, self-adjoint in the DCT-I inner product
//! `⟨x, y⟩ = Σ w_i x_i y_i` (`w = 1/2` at both ends, 1 inside) with eigenvalues in `[0, 1]`
//! (so its spectral radius is at most 1 and it never increases that weighted norm: repeated
//! application, as in the learning update, cannot make a signal grow; the plain 2-norm can grow
//! by at most `√2` in all), and the constant vector is an eigenvector of eigenvalue 1 (a
//! constant passes exactly). A linear ramp does not pass unchanged near the ends: the even
//! extension turns it into a triangle wave, whose corners are rounded.
//!
//! When `len - 1 ≥ settle` the result equals
//! `scipy.signal.sosfiltfilt(sos, x, padtype='even', padlen=len - 1)` up to round-off. (scipy's
//! default, an odd reflection of `3 (N + 1)` samples with the passes started in the steady state
//! of their first sample, is *not* a contraction of finite signals: its spectral radius can
//! exceed 1, e.g. 1.023 for N = 4, f_c = 20 Hz at 1000 Hz on 500 samples, so that a signal
//! filtered once per trial grows without bound at the start edge.)
//!
//! # Accuracy
//!
//! The sections' direct-form coefficients pin the poles only as well as the rounding of
//! a1 ≈ ∓2 and a2 ≈ 1 allows when the poles crowd z = 1 (low cutoffs) or z = -1 (cutoffs near
//! Nyquist). The gain at the cutoff is right to ~1e-14 for cutoffs from 5 % to 49 % of f_s;
//! below, the error grows about as (f_s / f_c)², to ~1e-12 at 0.5 % and ~1e-10 at 0.05 %, and
//! it is ~2e-12 at 49.9 % (scipy's sos of the same design behave alike). Each section's DC gain
//! is exactly 1 for the stored coefficients (b is derived from the rounded a).

use nalgebra::Complex;
use std::f64::consts::{PI, SQRT_2};

/// The highest Butterworth order (of one pass) that [`ZeroPhase::butterworth`] designs.
pub const MAX_ORDER: usize = 8;

/// Sections of the largest design: ⌈MAX_ORDER / 2⌉.
const MAX_SECTIONS: usize = MAX_ORDER.div_ceil(2);

/// Why a filter design was refused.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum FilterError {
    /// The order is outside `1..=MAX_ORDER`.
    #[error("Butterworth order {order} must be between 1 and {MAX_ORDER}")]
    Order {
        /// The order asked for.
        order: usize,
    },
    /// The cutoff is not finite and positive, or not below the Nyquist frequency f_s / 2.
    #[error(
        "cutoff {cutoff_hz} Hz must be positive, finite and below the Nyquist frequency {nyquist_hz} Hz of the {} Hz sample rate",
        2.0 * nyquist_hz
    )]
    Cutoff {
        /// The cutoff asked for (Hz).
        cutoff_hz: f64,
        /// The Nyquist frequency f_s / 2 of the sample rate (Hz).
        nyquist_hz: f64,
    },
    /// The sample rate is not finite and positive.
    #[error("sample rate {sample_hz} Hz must be positive and finite")]
    SampleRate {
        /// The sample rate asked for (Hz).
        sample_hz: f64,
    },
}

/// One section `(b0 + b1 z⁻¹ + b2 z⁻²) / (1 + a1 z⁻¹ + a2 z⁻²)` of unit DC gain, run in
/// transposed direct form II.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Section {
    b: [f64; 3],
    /// a1, a2 (a0 = 1).
    a: [f64; 2],
}

impl Section {
    /// The pass-through section (unused slots).
    const IDENTITY: Self = Self {
        b: [1.0, 0.0, 0.0],
        a: [0.0, 0.0],
    };

    /// `(b0 + b1 z⁻¹ + b2 z⁻²) / (1 + a1 z⁻¹ + a2 z⁻²)` at `z = e^{jθ}`.
    fn response(&self, theta: f64) -> Complex<f64> {
        quadratic(self.b, theta) / quadratic([1.0, self.a[0], self.a[1]], theta)
    }

    /// Filters `x` in place, starting at rest.
    #[inline]
    fn run<'a>(&self, x: impl Iterator<Item = &'a mut f64>) {
        let mut z = [0.0; 2];
        let [b0, b1, b2] = self.b;
        let [a1, a2] = self.a;
        for v in x {
            let u = *v;
            let y = b0 * u + z[0];
            z[0] = b1 * u - a1 * y + z[1];
            z[1] = b2 * u - a2 * y;
            *v = y;
        }
    }
}

/// A zero-phase Butterworth low-pass filter (forward-backward), the Q-filter of filtered ILC.
///
/// Built by [`butterworth`](ZeroPhase::butterworth); applied to a trial's samples by
/// [`apply`](ZeroPhase::apply). See the [module documentation](self) for the meaning of the
/// cutoff and the edge handling.
#[derive(Clone, Debug, PartialEq)]
pub struct ZeroPhase {
    order: usize,
    cutoff_hz: f64,
    sample_hz: f64,
    /// `sections[..n_sections]` in cascade order; the rest are identities.
    sections: [Section; MAX_SECTIONS],
    n_sections: usize,
    /// `⌈37 τ⌉`, τ the slowest pole's time constant (samples): see [`settle_samples`].
    settle: usize,
}

impl ZeroPhase {
    /// Designs the filter: one pass is an order-`order` Butterworth low-pass filter, discretised
    /// by the bilinear transform with frequency pre-warping at the sample rate `sample_hz` (Hz).
    ///
    /// `cutoff_hz` (Hz) is the -3 dB point of the **combined** forward-backward response:
    /// [`gain`](Self::gain)`(cutoff_hz) = |H|² = 1/√2`. The single pass's analog cutoff is
    /// therefore raised to `Ω_1 = Ω_c / (√2 - 1)^(1/(2N))` with `Ω_c = 2 f_s tan(π f_c / f_s)`
    /// (rad/s, pre-warped), which the bilinear transform maps back to the digital frequency
    /// `f_1 = (f_s/π) atan(Ω_1 / (2 f_s))`, below Nyquist for every f_c below Nyquist.
    /// `scipy.signal.filtfilt` with `butter(N, f_c)` would instead give -6 dB at f_c; the
    /// equivalent scipy design is `butter(N, f_1, fs=f_s)`.
    ///
    /// # Errors
    ///
    /// Checked in this order: [`FilterError::Order`] for an order of 0 or above
    /// [`MAX_ORDER`]; [`FilterError::SampleRate`] for a sample rate that is not positive and
    /// finite; [`FilterError::Cutoff`] for a cutoff that is not positive and finite or not
    /// below the Nyquist frequency `sample_hz / 2`.
    pub fn butterworth(order: usize, cutoff_hz: f64, sample_hz: f64) -> Result<Self, FilterError> {
        if !(1..=MAX_ORDER).contains(&order) {
            return Err(FilterError::Order { order });
        }
        if !(sample_hz.is_finite() && sample_hz > 0.0) {
            return Err(FilterError::SampleRate { sample_hz });
        }
        let nyquist_hz = 0.5 * sample_hz;
        if !(cutoff_hz.is_finite() && cutoff_hz > 0.0 && cutoff_hz < nyquist_hz) {
            return Err(FilterError::Cutoff {
                cutoff_hz,
                nyquist_hz,
            });
        }
        // t = Ω_1 / (2 f_s) = tan(π f_1 / f_s): the bilinear transform s = 2 f_s (z-1)/(z+1)
        // with the analog frequency scaled by 2 f_s.
        let t = single_pass_tan(order, cutoff_hz, sample_hz);
        let t2 = t * t;
        let mut sections = [Section::IDENTITY; MAX_SECTIONS];
        let mut n = 0;
        // Odd order: the real pole s = -Ω_1, H(s) = Ω_1 / (s + Ω_1), first.
        if order % 2 == 1 {
            let a1 = (t - 1.0) / (1.0 + t);
            // b = t / (1 + t), taken from the rounded a1 so that the DC gain is exactly 1.
            let b = 0.5 * (1.0 + a1);
            sections[n] = Section {
                b: [b, b, 0.0],
                a: [a1, 0.0],
            };
            n += 1;
        }
        // Conjugate pole pairs Ω_1 e^{±j(π/2 + θ_k)}, θ_k = π (2k+1) / (2N), each
        // H(s) = Ω_1² / (s² + 2 sin θ_k Ω_1 s + Ω_1²), lowest Q (largest sin θ_k) first.
        for k in (0..order / 2).rev() {
            let d = 2.0 * (PI * (2 * k + 1) as f64 / (2 * order) as f64).sin() * t; // Ω_1/Q / (2 f_s)
            let a0 = 1.0 + d + t2;
            let (a1, a2) = (2.0 * (t2 - 1.0) / a0, (1.0 - d + t2) / a0);
            // b = t² / a0, taken from the rounded a1, a2 so that the DC gain is exactly 1
            // (1 + a1 + a2 is exact in floating point for small t, where it matters).
            let b = 0.25 * (1.0 + a1 + a2);
            sections[n] = Section {
                b: [b, 2.0 * b, b],
                a: [a1, a2],
            };
            n += 1;
        }
        Ok(Self {
            order,
            cutoff_hz,
            sample_hz,
            sections,
            n_sections: n,
            settle: settle_samples(&sections[..n]),
        })
    }

    /// The Butterworth order N of one pass (the forward-backward filter has order 2N).
    pub fn order(&self) -> usize {
        self.order
    }

    /// The cutoff f_c (Hz): the -3 dB point of the combined forward-backward response.
    pub fn cutoff_hz(&self) -> f64 {
        self.cutoff_hz
    }

    /// The sample rate f_s (Hz) the filter was designed for.
    pub fn sample_hz(&self) -> f64 {
        self.sample_hz
    }

    /// The single pass's complex frequency response `H(e^{j 2π f / f_s})` at `f_hz` (Hz).
    pub fn single_pass_response(&self, f_hz: f64) -> Complex<f64> {
        let theta = 2.0 * PI * f_hz / self.sample_hz;
        self.sections[..self.n_sections]
            .iter()
            .map(|s| s.response(theta))
            .product()
    }

    /// The combined zero-phase gain `|H(e^{j 2π f / f_s})|²` at `f_hz` (Hz): real and
    /// non-negative, the forward-backward filter's exact frequency response for an infinitely
    /// long signal. 1 at DC, `1/√2` at the cutoff, 0 at Nyquist.
    pub fn gain(&self, f_hz: f64) -> f64 {
        self.single_pass_response(f_hz).norm_sqr()
    }

    /// The number of samples of the periodic symmetric extension [`apply`](Self::apply) adds
    /// at each end of a signal of `len` samples: `max(len - 1, settle)` (0 for 0 or 1 sample).
    fn padding(&self, len: usize) -> usize {
        if len < 2 { 0 } else { self.settle.max(len - 1) }
    }

    /// The number of scratch samples [`apply`](Self::apply) needs for a signal of `len`
    /// samples: `len + 2 pad` with the padding `pad = max(len - 1, settle)` (`len` itself for 0
    /// or 1 sample), `settle = ⌈37 τ⌉` samples for the time constant τ of the slowest pole (see
    /// the [module documentation](self)). `settle` grows as `f_s / f_c` for low cutoffs (e.g.
    /// 691 samples for N = 4, f_c / f_s = 0.02, 13 783 for f_c / f_s = 0.001) and likewise for
    /// cutoffs very close to Nyquist, whose poles crowd z = -1.
    pub fn scratch_len(&self, len: usize) -> usize {
        len.saturating_add(self.padding(len).saturating_mul(2))
    }

    /// Filters `x` in place, forward then backward, without allocating.
    ///
    /// With `L = len - 1`, the signal is extended at each end by `pad = max(L, settle)` samples
    /// of its whole-sample symmetric, periodic extension (period `2L`: `x[1], x[2], …` mirrored
    /// before `x[0]`, `x[L - 1], x[L - 2], …` after `x[L]`, and so on periodically), where
    /// `settle = ⌈37 τ⌉` and τ is the time constant (samples) of the slowest pole. Each pass
    /// starts in the steady state of a constant input equal to its first sample c, as with
    /// scipy's `sosfilt_zi` scaled by c. Since every section has unit DC gain, this is done by
    /// subtracting c, filtering from rest and adding c back: identical in exact arithmetic to
    /// starting each section's transposed direct form II state at `z1 = (1 - b0) c`,
    /// `z2 = (b2 - a2) c`, but free of the round-off a large constant part would otherwise pick
    /// up at low cutoffs (a constant passes exactly).
    ///
    /// The start-up transient decays by `e^-37 ≈ 8.5e-17` over the padding, so to round-off the
    /// result is the circular zero-phase filtering of the periodic extension: a linear operator
    /// that is diagonal in the DCT-I basis with eigenvalues `|H(e^{jπk/L})|² ∈ [0, 1]`, k = 0..=L,
    /// so that filtering a signal again and again (once per trial) never makes it grow (see the
    /// [module documentation](self)). When `L ≥ settle` the result equals
    /// `sosfiltfilt(butter(N, f_1, output='sos', fs=f_s), x, padtype='even', padlen=len - 1)`
    /// up to round-off (f_1 as in [`butterworth`](Self::butterworth)). Signals of 0 or 1 sample
    /// are left unchanged.
    ///
    /// # Panics
    ///
    /// If `scratch` has fewer than [`scratch_len`](Self::scratch_len)`(x.len())` entries.
    pub fn apply(&self, x: &mut [f64], scratch: &mut [f64]) {
        let len = x.len();
        let needed = self.scratch_len(len);
        assert!(
            scratch.len() >= needed,
            "ZeroPhase::apply: scratch has {} entries, a signal of {len} samples needs {needed} (see scratch_len)",
            scratch.len()
        );
        if len < 2 {
            return;
        }
        let pad = self.padding(len);
        let m = len + 2 * pad;
        let buf = &mut scratch[..m];
        // The extension: buf[e] is sample i = e - pad of the periodic symmetric extension, x at
        // the index j = i mod 2L folded into 0..=L.
        let last = len - 1;
        let period = 2 * last;
        let fold = |j: usize| if j <= last { j } else { period - j };
        let start = (period - pad % period) % period; // (-pad) mod 2L
        // Less its first sample x0: a unit-DC-gain filter started in the steady state of the
        // constant x0 is x0 plus the filter, started at rest, of the signal less x0. Working with
        // deviations keeps a large constant part out of the sections' round-off (a constant
        // passes exactly).
        let x0 = x[fold(start)];
        let mut j = start;
        for b in buf.iter_mut() {
            *b = x[fold(j)] - x0;
            j += 1;
            if j == period {
                j = 0;
            }
        }
        let sections = &self.sections[..self.n_sections];
        for s in sections {
            s.run(buf.iter_mut());
        }
        // The backward pass likewise, about its first sample x0 + d.
        let d = buf[m - 1];
        for b in buf.iter_mut() {
            *b -= d;
        }
        for s in sections {
            s.run(buf.iter_mut().rev());
        }
        let offset = x0 + d;
        for (v, b) in x.iter_mut().zip(&buf[pad..pad + len]) {
            *v = b + offset;
        }
    }
}

/// `⌈37 τ⌉` samples, `τ = -1 / ln r_max` the time constant of the slowest pole of the cascade
/// (`r_max` its magnitude): the start-up transient of a pass has decayed by `e^-37 ≈ 8.5e-17`,
/// to round-off, after this many samples. A section `1 + a1 z⁻¹ + a2 z⁻²` has the poles
/// `(-a1 ± √(a1² - 4 a2)) / 2`: of magnitude `√a2` when complex, the larger is
/// `(|a1| + √(a1² - 4 a2)) / 2` when real (`|a1|` for a first-order section, a2 = 0).
/// Saturates at `usize::MAX` if a pole is not strictly inside the unit circle (not for any design
/// whose coefficients resolve its poles).
fn settle_samples(sections: &[Section]) -> usize {
    let r_max = sections
        .iter()
        .map(|s| {
            let [a1, a2] = s.a;
            let disc = a1 * a1 - 4.0 * a2;
            if disc < 0.0 {
                a2.sqrt()
            } else {
                0.5 * (a1.abs() + disc.sqrt())
            }
        })
        .fold(0.0, f64::max);
    if r_max < 1.0 {
        // τ = 0 for r_max = 0 (-1 / -∞); the conversion saturates.
        (37.0 * (-1.0 / r_max.ln())).ceil() as usize
    } else {
        usize::MAX
    }
}

/// `c0 + c1 w + c2 w²` at `w = z⁻¹ = e^{-jθ}`, expanded about the nearer of w = 1 and w = -1:
/// near DC (and near Nyquist) the denominators of a low-pass section nearly vanish, and the
/// naive sum would lose the digits that the expansion, with `w ∓ 1` computed from half-angle
/// sines, keeps (a denominator's coefficient sum is exact there by Sterbenz's lemma).
fn quadratic([c0, c1, c2]: [f64; 3], theta: f64) -> Complex<f64> {
    let (sin, cos) = theta.sin_cos();
    let half = 0.5 * theta;
    let (x, p0, p1) = if cos >= 0.0 {
        // w - 1 = -2 sin²(θ/2) - j sin θ
        let s = half.sin();
        (
            Complex::new(-2.0 * s * s, -sin),
            c0 + c1 + c2,
            c1 + 2.0 * c2,
        )
    } else {
        // w + 1 = 2 cos²(θ/2) - j sin θ
        let c = half.cos();
        (Complex::new(2.0 * c * c, -sin), c0 - c1 + c2, c1 - 2.0 * c2)
    };
    p0 + x * (p1 + x * c2)
}

/// `tan(π f_1 / f_s) = Ω_1 / (2 f_s)` for the single pass of an order-`order` design whose
/// combined response is -3 dB at `cutoff_hz`.
fn single_pass_tan(order: usize, cutoff_hz: f64, sample_hz: f64) -> f64 {
    (PI * cutoff_hz / sample_hz).tan() / (SQRT_2 - 1.0).powf(1.0 / (2 * order) as f64)
}

#[cfg(test)]
mod tests;
