//! Tests of the parent module.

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
    eprintln!("repeated filtering: largest norm ratio {worst_ratio}, 2-norm growth {worst_growth}");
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
