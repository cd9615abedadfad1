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
mod tests {
    use super::*;
    use std::f64::consts::FRAC_1_SQRT_2;

    /// (f_c, f_s) pairs, including cutoffs close to Nyquist.
    const DESIGNS: [(f64, f64); 6] = [
        (50.0, 1000.0),
        (5.0, 1000.0),
        (120.0, 1000.0),
        (450.0, 1000.0),
        (490.0, 1000.0),
        (3.0, 200.0),
    ];

    /// A single pass's digital cutoff f_1 (Hz).
    fn single_pass_cutoff_hz(order: usize, cutoff_hz: f64, sample_hz: f64) -> f64 {
        sample_hz / PI * single_pass_tan(order, cutoff_hz, sample_hz).atan()
    }

    /// The response of a scipy-style sos array (rows b0 b1 b2 a0 a1 a2) at f (Hz).
    fn sos_response(sos: &[[f64; 6]], f: f64, fs: f64) -> Complex<f64> {
        let theta = 2.0 * PI * f / fs;
        sos.iter()
            .map(|r| quadratic([r[0], r[1], r[2]], theta) / quadratic([r[3], r[4], r[5]], theta))
            .product()
    }

    fn max_abs_diff(a: &[f64], b: &[f64]) -> f64 {
        assert_eq!(a.len(), b.len());
        a.iter()
            .zip(b)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max)
    }

    fn filtered(q: &ZeroPhase, x: &[f64]) -> Vec<f64> {
        let mut y = x.to_vec();
        let mut scratch = vec![0.0; q.scratch_len(x.len())];
        q.apply(&mut y, &mut scratch);
        y
    }

    #[test]
    fn combined_gain_is_minus_3_db_at_the_cutoff_and_butterworth_shaped() {
        for order in 1..=MAX_ORDER {
            for (fc, fs) in DESIGNS {
                let q = ZeroPhase::butterworth(order, fc, fs).unwrap();
                assert_eq!((q.order(), q.cutoff_hz(), q.sample_hz()), (order, fc, fs));
                let at_fc = q.gain(fc);
                assert!(
                    (at_fc - FRAC_1_SQRT_2).abs() < 1e-12,
                    "N={order} fc={fc} fs={fs}: gain(fc) = {at_fc}"
                );
                assert!((q.gain(0.0) - 1.0).abs() < 1e-12);
                assert!(q.gain(0.5 * fs) < 1e-20);
                // Monotonically decreasing from DC to Nyquist (up to round-off: near DC a cutoff
                // close to Nyquist changes the gain by less than its round-off between grid points).
                let grid: Vec<f64> = (0..=2000)
                    .map(|i| q.gain(0.5 * fs * i as f64 / 2000.0))
                    .collect();
                for (i, w) in grid.windows(2).enumerate() {
                    assert!(
                        w[1] <= w[0] + 1e-14,
                        "N={order} fc={fc} fs={fs}: gain rises at grid point {i}: {:e} -> {:e}",
                        w[0],
                        w[1]
                    );
                }
                // The single pass is Butterworth in the pre-warped frequency.
                let omega_1 = 2.0 * fs * single_pass_tan(order, fc, fs);
                for f in [0.3 * fc, fc, 2.0 * fc] {
                    if f >= 0.45 * fs {
                        continue;
                    }
                    let omega = 2.0 * fs * (PI * f / fs).tan();
                    let expected = 1.0 / (1.0 + (omega / omega_1).powi(2 * order as i32));
                    let got = q.single_pass_response(f).norm_sqr();
                    assert!(
                        (got - expected).abs() < 1e-9,
                        "N={order} fc={fc} fs={fs} f={f}: |H|² = {got}, Butterworth {expected}"
                    );
                }
                // The single pass's own -3 dB point is f_1.
                let f1 = single_pass_cutoff_hz(order, fc, fs);
                assert!(f1 > fc && f1 < 0.5 * fs);
                assert!((q.single_pass_response(f1).norm() - FRAC_1_SQRT_2).abs() < 1e-12);
            }
            // 1 Hz below Nyquist the poles crowd z = -1 and the direct-form coefficients hold
            // the gain there only to ~1e-11 (scipy's sos of the same design alike), but the
            // design does not break down.
            let q = ZeroPhase::butterworth(order, 499.0, 1000.0).unwrap();
            assert!((q.gain(499.0) - FRAC_1_SQRT_2).abs() < 1e-10);
            assert!((q.gain(0.0) - 1.0).abs() < 1e-12);
            assert!(q.gain(500.0) < 1e-20);
        }
    }

    // Reference values computed with scipy 1.17.1 (numpy 2.4.6), x[k] = sin(0.3 k) +
    // 0.5 cos(1.7 k) + 0.01 k for k = 0..n, f1 = fs/pi * arctan(Omega_1 / (2 fs)) with
    // Omega_1 = 2 fs tan(pi fc / fs) / (sqrt(2) - 1)**(1 / (2 N)):
    //   sos = scipy.signal.butter(N, f1, output='sos', fs=fs)
    //   h = scipy.signal.sosfreqz(sos, worN=[0, 10, fc, 2 fc, 333, 499], fs=fs)[1]
    //   settle = ceil(37 * -1 / log(max(abs(numpy.roots(row[3:])) for row in sos)))
    // and, when n - 1 >= settle,
    //   y = scipy.signal.sosfiltfilt(sos, x, padtype='even', padlen=n - 1)
    // else, with the periodic symmetric extension built independently (L = n - 1),
    //   j = numpy.mod(numpy.arange(-settle, n + settle), 2 * L)
    //   xext = x[numpy.where(j <= L, j, 2 * L - j)]
    //   y = scipy.signal.sosfiltfilt(sos, xext, padlen=0)[settle:settle + n]
    // (Both agree to 2e-15 with the longer extension padded by max(settle, L) + 500 samples,
    // and to 7e-15 with the circular filtering computed by FFT from sosfreqz.)

    /// N = 2, fc = 50 Hz, fs = 1000 Hz: f1 = 62.045043630484436 Hz.
    const SOS_2: [[f64; 6]; 1] = [[
        0.029569074716212746,
        0.05913814943242549,
        0.029569074716212746,
        1.0,
        -1.4581038604613408,
        0.5763801593261918,
    ]];
    const F1_2: f64 = 62.045043630484436;
    const H_2: [(f64, f64); 6] = [
        (0.9999999999999996, 0.0),
        (0.9740366324165757, -0.2249689652243532),
        (0.2520169206243204, -0.8022432629231491),
        (-0.20495424184054795, -0.27919658101243794),
        (-0.012882783025490955, -0.0021092467910105704),
        (-3.846939064334401e-07, -3.374335096990327e-10),
    ];
    /// N = 5, fc = 120 Hz, fs = 1000 Hz: f1 = 129.91136257804246 Hz.
    const SOS_5: [[f64; 6]; 3] = [
        [
            0.003846679488666792,
            0.007693358977333584,
            0.003846679488666792,
            1.0,
            -0.39625015852404755,
            0.0,
        ],
        [1.0, 2.0, 1.0, 1.0, -0.8618799105992874, 0.2583052190342025],
        [1.0, 1.0, 0.0, 1.0, -1.1181574525481102, 0.632458699803043],
    ];
    const F1_5: f64 = 129.91136257804246;
    const H_5: [(f64, f64); 6] = [
        (0.9999999999999996, 0.0),
        (0.9724334002630188, -0.2331807926240717),
        (-0.7885954957630441, 0.2919313707856447),
        (0.02068393406514813, -0.0007299672532995606),
        (0.0007153162032154837, -0.000672138274608995),
        (2.033700117602023e-17, -4.626166745142975e-15),
    ];
    /// Samples 0..5, MID..MID + 5 and n - 5..n of the filtered test signal of n samples.
    type Picked = ([f64; 5], [f64; 5], [f64; 5]);

    /// N = 2, fc = 50 Hz, n = 400 (settle = 135 ≤ n - 1): sosfiltfilt, padtype='even',
    /// padlen=399. MID = 198.
    const Y_2: Picked = (
        [
            0.6574182567326224,
            0.6697555053980422,
            0.7025313538316541,
            0.7427350196938689,
            0.7715730634963435,
        ],
        [
            2.1926311754289842,
            1.9829975639363306,
            1.7734533489540778,
            1.5834013421102346,
            1.4321840901562672,
        ],
        [
            3.333484287851266,
            3.41854874817341,
            3.500244710106456,
            3.5598470734940673,
            3.5819055141426017,
        ],
    );
    /// N = 5, fc = 120 Hz, n = 300 (settle = 162 ≤ n - 1): sosfiltfilt, padtype='even',
    /// padlen=299. MID = 148.
    const Y_5: Picked = (
        [
            0.24552953961844248,
            0.31502339320201267,
            0.49878740557730966,
            0.7332631870384049,
            0.9421428733706976,
        ],
        [
            1.8856809586864094,
            2.1476257986864193,
            2.3508534045922307,
            2.478135286317076,
            2.5188949376143195,
        ],
        [
            3.4647336385174015,
            3.678777504660588,
            3.8241052316531476,
            3.9047980718956294,
            3.9301681980911374,
        ],
    );
    /// N = 4, fc = 20 Hz, n = 60 (settle = 691 > n - 1): the explicit extension by 691 samples,
    /// sosfiltfilt with padlen=0. MID = 28.
    const Y_4_LONG_PAD: Picked = (
        [
            0.3788188966287563,
            0.3776885727437277,
            0.37432844129138976,
            0.3688301714111741,
            0.3613437038446186,
        ],
        [
            0.24973856990139162,
            0.2601165552242679,
            0.27105455030522063,
            0.28241807831695726,
            0.29407903184333206,
        ],
        [
            0.4204987575765916,
            0.41909747044544093,
            0.41799990711908097,
            0.41730163768525763,
            0.4170621501418425,
        ],
    );
    /// N = 5, fc = 120 Hz on the first 10 samples only (settle = 162 > 9): the explicit
    /// extension by 162 samples, sosfiltfilt with padlen=0; all 10 samples.
    const Y_5_SHORT: [f64; 10] = [
        0.2340302225770568,
        0.31154473178157527,
        0.5126212621598258,
        0.7574934400287727,
        0.9547866258252407,
        1.0421480040848399,
        1.0112394238401965,
        0.9064563741781774,
        0.8000204395770517,
        0.7560806252349559,
    ];

    /// The largest deviation of the picked samples of `y` from `expected`.
    fn picked_diff(y: &[f64], mid: usize, expected: &Picked) -> f64 {
        let n = y.len();
        [
            max_abs_diff(&y[..5], &expected.0),
            max_abs_diff(&y[mid..mid + 5], &expected.1),
            max_abs_diff(&y[n - 5..], &expected.2),
        ]
        .into_iter()
        .fold(0.0, f64::max)
    }

    fn test_signal(n: usize) -> Vec<f64> {
        (0..n)
            .map(|k| {
                let k = k as f64;
                (0.3 * k).sin() + 0.5 * (1.7 * k).cos() + 0.01 * k
            })
            .collect()
    }

    #[test]
    fn matches_scipy() {
        let fs = 1000.0;
        /// Order, f_c, f_1, scipy's sos and its sosfreqz values.
        type Case<'a> = (usize, f64, f64, &'a [[f64; 6]], &'a [(f64, f64); 6]);
        let cases: [Case; 2] = [
            (2, 50.0, F1_2, &SOS_2, &H_2),
            (5, 120.0, F1_5, &SOS_5, &H_5),
        ];
        let mut worst_h = 0.0_f64;
        for (order, fc, f1, sos, h) in cases {
            let q = ZeroPhase::butterworth(order, fc, fs).unwrap();
            assert!((single_pass_cutoff_hz(order, fc, fs) - f1).abs() < 1e-10);
            // Our evaluation of scipy's sos agrees with scipy's sosfreqz...
            for (f, &(re, im)) in [0.0, 10.0, fc, 2.0 * fc, 333.0, 499.0].into_iter().zip(h) {
                let d = (sos_response(sos, f, fs) - Complex::new(re, im)).norm();
                assert!(d < 1e-13, "N={order} f={f}: sos evaluation off by {d}");
                worst_h = worst_h.max((q.single_pass_response(f) - Complex::new(re, im)).norm());
            }
            // ...and our design's response agrees with scipy's on a fine grid.
            for i in 0..=500 {
                let f = 0.5 * fs * i as f64 / 500.0;
                let d = (q.single_pass_response(f) - sos_response(sos, f, fs)).norm();
                worst_h = worst_h.max(d);
                assert!(
                    d < 1e-12,
                    "N={order} f={f}: response differs from scipy by {d}"
                );
            }
        }
        let q2 = ZeroPhase::butterworth(2, 50.0, fs).unwrap();
        let q4 = ZeroPhase::butterworth(4, 20.0, fs).unwrap();
        let q5 = ZeroPhase::butterworth(5, 120.0, fs).unwrap();
        // The settling lengths agree with numpy's roots of scipy's sections.
        assert_eq!((q2.settle, q4.settle, q5.settle), (135, 691, 162));
        let d2 = picked_diff(&filtered(&q2, &test_signal(400)), 198, &Y_2);
        let d5 = picked_diff(&filtered(&q5, &test_signal(300)), 148, &Y_5);
        let d4 = picked_diff(&filtered(&q4, &test_signal(60)), 28, &Y_4_LONG_PAD);
        let d5s = max_abs_diff(&filtered(&q5, &test_signal(10)), &Y_5_SHORT);
        eprintln!(
            "vs scipy: response {worst_h:.2e}, sosfiltfilt even N=2 {d2:.2e}, N=5 {d5:.2e}; \
             extension by settle N=4 {d4:.2e}, N=5 short {d5s:.2e}"
        );
        assert!(d2 < 1e-12, "N=2: {d2}");
        assert!(d5 < 1e-12, "N=5: {d5}");
        assert!(d4 < 1e-12, "N=4 long pad: {d4}");
        assert!(d5s < 1e-12, "N=5 short: {d5s}");
    }

    #[test]
    fn sections_have_unit_dc_gain_and_the_steady_state_is_a_fixed_point() {
        for order in 1..=MAX_ORDER {
            for (fc, fs) in DESIGNS {
                let q = ZeroPhase::butterworth(order, fc, fs).unwrap();
                assert_eq!(q.n_sections, order.div_ceil(2));
                for s in &q.sections[..q.n_sections] {
                    let [b0, b1, b2] = s.b;
                    let [a1, a2] = s.a;
                    let dc = (b0 + b1 + b2) / (1.0 + a1 + a2);
                    assert!((dc - 1.0).abs() < 1e-15, "N={order} fc={fc}: DC gain {dc}");
                    // Constant input c, output c: z1 = (1 - b0) c, z2 = (b2 - a2) c is kept.
                    let c = 2.5;
                    let z = [(1.0 - b0) * c, (b2 - a2) * c];
                    let y = b0 * c + z[0];
                    let next = [b1 * c - a1 * y + z[1], b2 * c - a2 * y];
                    assert!((y - c).abs() < 1e-14);
                    assert!((next[0] - z[0]).abs() < 1e-14 && (next[1] - z[1]).abs() < 1e-14);
                }
                for s in &q.sections[q.n_sections..] {
                    assert_eq!(*s, Section::IDENTITY);
                }
            }
        }
    }

    #[test]
    fn zero_phase_on_a_long_sine() {
        let (fs, fc) = (1000.0, 50.0);
        let f = 0.3 * fc;
        let n = 10_000;
        let x: Vec<f64> = (0..n)
            .map(|k| (2.0 * PI * f * k as f64 / fs + 0.4).sin())
            .collect();
        for order in 1..=MAX_ORDER {
            let q = ZeroPhase::butterworth(order, fc, fs).unwrap();
            let g = q.gain(f);
            let y = filtered(&q, &x);
            let worst = (n / 3..2 * n / 3)
                .map(|k| (y[k] - g * x[k]).abs())
                .fold(0.0, f64::max);
            assert!(
                worst < 1e-6,
                "N={order}: deviates from gain × input by {worst}"
            );
        }
    }

    #[test]
    fn constant_passes_unchanged_and_ramp_away_from_the_edges() {
        for order in 1..=MAX_ORDER {
            for (fc, fs) in [(50.0, 1000.0), (5.0, 1000.0), (450.0, 1000.0)] {
                let q = ZeroPhase::butterworth(order, fc, fs).unwrap();
                for n in [2, 3, 7, 100, 2000] {
                    let y = filtered(&q, &vec![3.7; n]);
                    let worst = y.iter().map(|v| (v - 3.7).abs()).fold(0.0, f64::max);
                    assert!(
                        worst < 1e-12,
                        "N={order} fc={fc} n={n}: constant moved by {worst}"
                    );
                }
            }
            let q = ZeroPhase::butterworth(order, 50.0, 1000.0).unwrap();
            let n = 2000;
            let x: Vec<f64> = (0..n).map(|k| 0.25 - 1e-3 * k as f64).collect();
            let y = filtered(&q, &x);
            let worst = (n / 4..3 * n / 4)
                .map(|k| (y[k] - x[k]).abs())
                .fold(0.0, f64::max);
            assert!(
                worst < 1e-9,
                "N={order}: ramp moved by {worst} away from the edges"
            );
            // At the edges the even extension folds the ramp into a triangle wave, whose corner
            // the low-pass filter rounds: the end samples move towards the inside.
            assert!(
                y[0] < x[0] - 1e-3 && y[n - 1] > x[n - 1] + 1e-3,
                "N={order}"
            );
        }
    }

    #[test]
    fn short_signals_and_scratch() {
        let q = ZeroPhase::butterworth(4, 50.0, 1000.0).unwrap();
        let settle = 281; // numpy's roots of scipy's sections, as in matches_scipy
        assert_eq!(q.settle, settle);
        assert_eq!(q.scratch_len(0), 0);
        assert_eq!(q.scratch_len(1), 1);
        assert_eq!(q.scratch_len(2), 2 + 2 * settle);
        assert_eq!(q.scratch_len(282), 282 + 2 * settle);
        assert_eq!(q.scratch_len(283), 283 + 2 * 282);
        assert_eq!(q.scratch_len(1000), 1000 + 2 * 999);
        let mut empty: [f64; 0] = [];
        q.apply(&mut empty, &mut []);
        let mut one = [2.5];
        q.apply(&mut one, &mut [0.0]);
        assert_eq!(one, [2.5]);
        // Two samples: the DCT-I eigenvalues are |H(0)|² = 1 and |H(π)|² = 0, the mean.
        let y = filtered(&q, &[1.0, 4.0]);
        assert!(y.iter().all(|v| (v - 2.5).abs() < 1e-14), "{y:?}");
        // A larger scratch than needed is fine, every short length works.
        let mut scratch = vec![f64::NAN; 2000];
        for n in 2..40 {
            let x = test_signal(n);
            let mut y = x.clone();
            q.apply(&mut y, &mut scratch);
            assert!(y.iter().all(|v| v.is_finite()), "n={n}");
            assert_eq!(y, filtered(&q, &x));
        }
    }

    #[test]
    #[should_panic(expected = "scratch has 577 entries, a signal of 16 samples needs 578")]
    fn short_scratch_panics() {
        let q = ZeroPhase::butterworth(4, 50.0, 1000.0).unwrap();
        let mut x = vec![0.0; 16];
        q.apply(&mut x, &mut [0.0; 577]);
    }

    /// `Σ w_i x_i²` with `w = 1/2` at both ends and 1 inside: the squared norm of the DCT-I
    /// inner product, in which the filter is self-adjoint.
    fn dct_norm_sqr(x: &[f64]) -> f64 {
        let n = x.len();
        let inner: f64 = x.iter().map(|v| v * v).sum();
        if n < 2 {
            inner
        } else {
            inner - 0.5 * (x[0] * x[0] + x[n - 1] * x[n - 1])
        }
    }

    #[test]
    fn is_the_circular_filter_of_the_periodic_symmetric_extension() {
        // Q e_j against Q = C⁻¹ diag(|H(ω_k)|²) C in the DCT-I basis, ω_k = π k / L, from the
        // frequency response alone: y_i = (1/P) Σ_{k<P} |H(ω_k)|² c_j cos(ω_k j) cos(ω_k i),
        // P = 2L, c_j = 1 at the ends and 2 inside (the copies of x_j in one period).
        let fs = 1000.0;
        let mut worst = 0.0_f64;
        for (order, fc) in [
            (1, 5.0),
            (2, 50.0),
            (4, 20.0),
            (5, 120.0),
            (8, 400.0),
            (8, 450.0),
        ] {
            let q = ZeroPhase::butterworth(order, fc, fs).unwrap();
            for n in [2, 3, 4, 17, 60] {
                let l = n - 1;
                let p = 2 * l;
                let lambda: Vec<f64> = (0..p).map(|k| q.gain(fs * k as f64 / p as f64)).collect();
                // cos(π m / L) for m = k j mod 2L.
                let cos: Vec<f64> = (0..p).map(|m| (PI * m as f64 / l as f64).cos()).collect();
                for j in 0..n {
                    let mut e = vec![0.0; n];
                    e[j] = 1.0;
                    let y = filtered(&q, &e);
                    let c = if j == 0 || j == l { 1.0 } else { 2.0 };
                    for (i, yi) in y.iter().enumerate() {
                        let expected = (0..p)
                            .map(|k| lambda[k] * cos[k * j % p] * cos[k * i % p])
                            .sum::<f64>()
                            * c
                            / p as f64;
                        let d = (yi - expected).abs();
                        worst = worst.max(d);
                        assert!(d < 1e-13, "N={order} fc={fc} n={n}: Q[{i}][{j}] off by {d}");
                    }
                }
            }
        }
        eprintln!("Q against its DCT-I form: {worst:.2e}");
    }

    #[test]
    fn repeated_filtering_never_grows() {
        // Power iteration: x ← Q x, in the DCT-I norm, in which Q is self-adjoint with
        // eigenvalues in [0, 1], so no single application may increase that norm. (The plain
        // 2-norm may rise, by at most √2 over any number of applications: ‖Q‖₂ is 1.06 for
        // n = 3.) The ratios rise towards ρ(Q) = 1, the constant's eigenvalue.
        let fs = 1000.0;
        let mut worst_ratio = 0.0_f64;
        let mut worst_growth = 0.0_f64;
        let mut run = |order: usize, fc: f64, n: usize, steps: usize| {
            let q = ZeroPhase::butterworth(order, fc, fs).unwrap();
            let mut scratch = vec![0.0; q.scratch_len(n)];
            // Pseudo-random in [-1, 1), plus a spike at the start edge, where scipy's default
            // edge handling grew.
            let mut state = 0x9E37_79B9_7F4A_7C15_u64 ^ (n as u64);
            let mut x: Vec<f64> = (0..n)
                .map(|_| {
                    state = state
                        .wrapping_mul(6_364_136_223_846_793_005)
                        .wrapping_add(1_442_695_040_888_963_407);
                    (state >> 11) as f64 / (1u64 << 52) as f64 - 1.0
                })
                .collect();
            x[0] += 3.0;
            let (norm0, norm2_0) = (
                dct_norm_sqr(&x).sqrt(),
                x.iter().map(|v| v * v).sum::<f64>(),
            );
            let mut norm = norm0;
            for step in 0..steps {
                q.apply(&mut x, &mut scratch);
                let next = dct_norm_sqr(&x).sqrt();
                let ratio = next / norm;
                worst_ratio = worst_ratio.max(ratio);
                assert!(
                    ratio <= 1.0 + 1e-12,
                    "N={order} fc={fc} n={n}: application {step} grows the norm by {ratio}"
                );
                norm = next;
                let growth = (x.iter().map(|v| v * v).sum::<f64>() / norm2_0).sqrt();
                worst_growth = worst_growth.max(growth);
                assert!(
                    growth <= SQRT_2 * (1.0 + 1e-9),
                    "N={order} fc={fc} n={n}: 2-norm grew by {growth} after {step} applications"
                );
            }
        };
        // The designs for which scipy's default edges give ‖Q‖₂ = 2.78, ρ = 1.023, ρ = 1.015.
        run(2, 10.0, 3001, 2000);
        run(4, 20.0, 500, 2000);
        run(2, 50.0, 30, 2000);
        // The grid, with fewer applications where the padding makes them costly (low
        // cutoffs, long signals), to keep the test fast.
        for order in [1, 2, 4, 8] {
            for ratio in [0.005, 0.02, 0.1, 0.4] {
                let fc = ratio * fs;
                let q = ZeroPhase::butterworth(order, fc, fs).unwrap();
                for n in [2, 3, 30, 500, 3001] {
                    let work = q.scratch_len(n) * q.n_sections;
                    run(order, fc, n, (400_000 / work).clamp(10, 200));
                }
            }
        }
        eprintln!(
            "repeated filtering: largest norm ratio {worst_ratio}, 2-norm growth {worst_growth}"
        );
    }

    #[test]
    fn refusals() {
        let cutoff = |c: f64| FilterError::Cutoff {
            cutoff_hz: c,
            nyquist_hz: 500.0,
        };
        let design = |n, c, fs| ZeroPhase::butterworth(n, c, fs).unwrap_err();
        assert_eq!(design(0, 50.0, 1000.0), FilterError::Order { order: 0 });
        assert_eq!(design(9, 50.0, 1000.0), FilterError::Order { order: 9 });
        assert_eq!(design(2, 0.0, 1000.0), cutoff(0.0));
        assert_eq!(design(2, -5.0, 1000.0), cutoff(-5.0));
        assert_eq!(design(2, 500.0, 1000.0), cutoff(500.0));
        assert_eq!(design(2, 600.0, 1000.0), cutoff(600.0));
        assert_eq!(design(2, f64::INFINITY, 1000.0), cutoff(f64::INFINITY));
        assert!(matches!(
            design(2, f64::NAN, 1000.0),
            FilterError::Cutoff { cutoff_hz, nyquist_hz: 500.0 } if cutoff_hz.is_nan()
        ));
        assert_eq!(
            design(2, 50.0, 0.0),
            FilterError::SampleRate { sample_hz: 0.0 }
        );
        assert_eq!(
            design(2, 50.0, -1.0),
            FilterError::SampleRate { sample_hz: -1.0 }
        );
        assert!(matches!(
            design(2, 50.0, f64::NAN),
            FilterError::SampleRate { sample_hz } if sample_hz.is_nan()
        ));
        assert!(ZeroPhase::butterworth(1, 499.9, 1000.0).is_ok());
        assert!(ZeroPhase::butterworth(MAX_ORDER, 1e-3, 1000.0).is_ok());

        assert_eq!(
            design(0, 50.0, 1000.0).to_string(),
            "Butterworth order 0 must be between 1 and 8"
        );
        assert_eq!(
            design(2, 600.0, 1000.0).to_string(),
            "cutoff 600 Hz must be positive, finite and below the Nyquist frequency 500 Hz of the 1000 Hz sample rate"
        );
        assert_eq!(
            design(2, f64::NAN, 1000.0).to_string(),
            "cutoff NaN Hz must be positive, finite and below the Nyquist frequency 500 Hz of the 1000 Hz sample rate"
        );
        assert_eq!(
            design(2, 50.0, 0.0).to_string(),
            "sample rate 0 Hz must be positive and finite"
        );
    }
}
