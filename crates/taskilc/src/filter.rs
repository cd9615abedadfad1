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
//! [`ZeroPhase::apply`] follows `sosfiltfilt`'s default (`padtype='odd'`): the signal is
//! extended at each end by an odd reflection of `pad = min(3 (N + 1), len - 1)` samples
//! (scipy's default pad length for this filter, capped so that short signals still work), and
//! each pass starts from the filter's steady state for a constant input equal to the first
//! sample of that pass. A constant signal thus passes unchanged, and so, away from the edges,
//! does a linear ramp (the odd reflection of a ramp is its continuation).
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

    /// The number of samples of odd reflection [`apply`](Self::apply) adds at each end of a
    /// signal of `len` samples: `min(3 (N + 1), len - 1)` (0 for an empty signal).
    fn padding(&self, len: usize) -> usize {
        (3 * (self.order + 1)).min(len.saturating_sub(1))
    }

    /// The number of scratch samples [`apply`](Self::apply) needs for a signal of `len`
    /// samples: `len + 2 pad` with the padding `pad = min(3 (N + 1), len - 1)`.
    pub fn scratch_len(&self, len: usize) -> usize {
        len + 2 * self.padding(len)
    }

    /// Filters `x` in place, forward then backward, without allocating.
    ///
    /// The signal is extended at each end by an odd reflection of
    /// `pad = min(3 (N + 1), len - 1)` samples (`2 x[0] - x[i]` before the start,
    /// `2 x[last] - x[last - i]` after the end, i = 1..=pad), as `scipy.signal.sosfiltfilt` does
    /// by default, and each pass starts in the steady state of a constant input equal to its
    /// first sample c, as with scipy's `sosfilt_zi` scaled by c. Since every section has unit DC
    /// gain, this is done by subtracting c, filtering from rest and adding c back: identical in
    /// exact arithmetic to starting each section's transposed direct form II state at
    /// `z1 = (1 - b0) c`, `z2 = (b2 - a2) c`, but free of the round-off a large constant part
    /// would otherwise pick up at low cutoffs (a constant passes exactly).
    ///
    /// For signals longer than `3 (N + 1)` samples the result equals
    /// `sosfiltfilt(butter(N, f_1, output='sos', fs=f_s), x)` up to round-off (f_1 as in
    /// [`butterworth`](Self::butterworth)); shorter ones equal it with `padlen=len - 1`, which
    /// scipy's default refuses. Signals of 0 or 1 sample are left unchanged.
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
        // The padded signal, less its first sample x0 = 2 x[0] - x[pad]: a unit-DC-gain filter
        // started in the steady state of the constant x0 is x0 plus the filter, started at rest,
        // of the signal less x0. Working with deviations keeps a large constant part out of the
        // sections' round-off (a constant passes exactly).
        let (first, last) = (x[0], x[len - 1]);
        let x0 = 2.0 * first - x[pad];
        for i in 1..=pad {
            buf[pad - i] = (2.0 * first - x[i]) - x0;
            buf[pad + len - 1 + i] = (2.0 * last - x[len - 1 - i]) - x0;
        }
        for (b, v) in buf[pad..pad + len].iter_mut().zip(x.iter()) {
            *b = v - x0;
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
    // 0.5 cos(1.7 k) + 0.01 k for k = 0..40, f1 = fs/pi * arctan(Omega_1 / (2 fs)) with
    // Omega_1 = 2 fs tan(pi fc / fs) / (sqrt(2) - 1)**(1 / (2 N)):
    //   sos = scipy.signal.butter(N, f1, output='sos', fs=fs)
    //   y = scipy.signal.sosfiltfilt(sos, x[:n], padtype='odd', padlen=min(3 * (N + 1), n - 1))
    //   h = scipy.signal.sosfreqz(sos, worN=[0, 10, fc, 2 fc, 333, 499], fs=fs)[1]
    // (for n = 40 the explicit padlen equals scipy's default; the outputs were identical).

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
    const Y_2: [f64; 40] = [
        0.5147959422230244,
        0.6008246927969166,
        0.6842324117650448,
        0.7557916100595953,
        0.8011702011504088,
        0.8077808532060501,
        0.7686565092832087,
        0.6807478826304858,
        0.5453457022897346,
        0.37132911427444,
        0.1735997384185198,
        -0.03167984721170231,
        -0.22740147527830298,
        -0.39451707486986387,
        -0.5161131449715496,
        -0.5813423719373609,
        -0.583793753509251,
        -0.5205965970157178,
        -0.3958310436650819,
        -0.22090725151973722,
        -0.01021787192621438,
        0.2200679135821843,
        0.45020935262894063,
        0.6596568605796558,
        0.8319522450075935,
        0.9544685530339111,
        1.0169274705047642,
        1.0146455687980789,
        0.9507670529262037,
        0.8328280674893745,
        0.6705201433824581,
        0.47758866983050896,
        0.27042730265054826,
        0.06267160755079247,
        -0.13613435901290294,
        -0.318606665128402,
        -0.48151667273405335,
        -0.6283143957585701,
        -0.7651182265758111,
        -0.8947133607193981,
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
    const Y_5: [f64; 40] = [
        0.49967380383199467,
        0.5282295094732412,
        0.5992587175709168,
        0.7247367736704255,
        0.8758024984193298,
        0.9978782131497222,
        1.0381783058586593,
        0.9681385000039611,
        0.7909325711315417,
        0.5346074942600023,
        0.2380036373044317,
        -0.06193782796320592,
        -0.33630782214678023,
        -0.5642141614214551,
        -0.7302179212763461,
        -0.8222516805117523,
        -0.8313975777439804,
        -0.753705904186533,
        -0.5928122251877694,
        -0.36124836943445376,
        -0.0794500836778195,
        0.22689018364806549,
        0.5302529384137459,
        0.8048261391454924,
        1.0289798174492895,
        1.185827220372678,
        1.2626697637216022,
        1.2509713574156494,
        1.1477598089296075,
        0.9585181237587319,
        0.7007295088477257,
        0.40536729936670557,
        0.11271111018648391,
        -0.13850016942781268,
        -0.324852087493357,
        -0.4480274601171563,
        -0.5337232302091534,
        -0.6173320199768302,
        -0.7228116402165065,
        -0.8487615293702259,
    ];
    /// The same N = 5 design on the first 10 samples only: padlen = 9 (capped at n - 1).
    const Y_5_SHORT: [f64; 10] = [
        0.48767047450668044,
        0.49325484612001025,
        0.5651298752056735,
        0.7261687040545939,
        0.9347181402927194,
        1.0982393674840816,
        1.11548335675219,
        0.9262832979815931,
        0.5450438001204058,
        0.05978184517943021,
    ];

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
        let q5 = ZeroPhase::butterworth(5, 120.0, fs).unwrap();
        let x = test_signal(40);
        let d2 = max_abs_diff(&filtered(&q2, &x), &Y_2);
        let d5 = max_abs_diff(&filtered(&q5, &x), &Y_5);
        let d5s = max_abs_diff(&filtered(&q5, &x[..10]), &Y_5_SHORT);
        eprintln!(
            "vs scipy: response {worst_h:.2e}, sosfiltfilt N=2 {d2:.2e}, N=5 {d5:.2e}, N=5 short {d5s:.2e}"
        );
        assert!(d2 < 1e-12, "N=2: {d2}");
        assert!(d5 < 1e-12, "N=5: {d5}");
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
    fn constant_passes_unchanged_and_ramp_nearly_so() {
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
            let worst = (200..n - 200)
                .map(|k| (y[k] - x[k]).abs())
                .fold(0.0, f64::max);
            assert!(
                worst < 1e-9,
                "N={order}: ramp moved by {worst} away from the edges"
            );
        }
    }

    #[test]
    fn short_signals_and_scratch() {
        let q = ZeroPhase::butterworth(4, 50.0, 1000.0).unwrap();
        assert_eq!(q.scratch_len(0), 0);
        assert_eq!(q.scratch_len(1), 1);
        assert_eq!(q.scratch_len(2), 4);
        assert_eq!(q.scratch_len(15), 15 + 2 * 14);
        assert_eq!(q.scratch_len(16), 16 + 2 * 15);
        assert_eq!(q.scratch_len(1000), 1000 + 2 * 15);
        let mut empty: [f64; 0] = [];
        q.apply(&mut empty, &mut []);
        let mut one = [2.5];
        q.apply(&mut one, &mut [0.0]);
        assert_eq!(one, [2.5]);
        // A larger scratch than needed is fine, every short length works.
        let mut scratch = vec![f64::NAN; 100];
        for n in 2..40 {
            let x = test_signal(n);
            let mut y = x.clone();
            q.apply(&mut y, &mut scratch);
            assert!(y.iter().all(|v| v.is_finite()), "n={n}");
            assert_eq!(y, filtered(&q, &x));
        }
    }

    #[test]
    #[should_panic(expected = "scratch has 45 entries")]
    fn short_scratch_panics() {
        let q = ZeroPhase::butterworth(4, 50.0, 1000.0).unwrap();
        let mut x = vec![0.0; 16];
        q.apply(&mut x, &mut [0.0; 45]);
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
