//! Slice arithmetic for small dense blocks, in plain loops ([`Plain`]) or in AVX2 registers
//! ([`Avx2`], four lanes at a time): the same multiplies and adds in the same order, with no
//! fused multiply-add, so both give the same bits. The model-based learning laws' passes and
//! Riccati sweep are written over [`Lanes`], and the lifted plant's interpolation runs in AVX2
//! where the CPU has it.

/// How slice arithmetic is done: [`Plain`] loops, or [`Avx2`]'s four
/// lanes at a time, which do the same multiplies and adds in the same order (no fused
/// multiply-add), so both give the same bits.
pub(crate) trait Lanes: Copy {
    /// `y += alpha x`.
    fn axpy(self, alpha: f64, x: &[f64], y: &mut [f64]);
    /// `a · b`, summed in four lanes `(l0 + l1) + (l2 + l3)` and then the tail.
    fn dot(self, a: &[f64], b: &[f64]) -> f64;
}

/// Plain loops.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Plain;

/// AVX2 registers: a value is the proof that the CPU has AVX2 ([`detect`](Self::detect) is the
/// only way to make one).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Avx2(());

impl Avx2 {
    /// The proof, where the CPU has AVX2.
    pub(crate) fn detect() -> Option<Self> {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            return Some(Self(()));
        }
        None
    }
}

impl Lanes for Plain {
    #[inline(always)]
    fn axpy(self, alpha: f64, x: &[f64], y: &mut [f64]) {
        for (yi, xi) in y.iter_mut().zip(x) {
            *yi += alpha * xi;
        }
    }

    #[inline(always)]
    fn dot(self, a: &[f64], b: &[f64]) -> f64 {
        let n = a.len().min(b.len());
        let body = n - n % 4;
        let mut acc = [0.0; 4];
        for (x, y) in a[..body].chunks_exact(4).zip(b[..body].chunks_exact(4)) {
            for i in 0..4 {
                acc[i] += x[i] * y[i];
            }
        }
        let tail: f64 = a[body..n].iter().zip(&b[body..n]).map(|(x, y)| x * y).sum();
        (acc[0] + acc[1]) + (acc[2] + acc[3]) + tail
    }
}

#[cfg(not(target_arch = "x86_64"))]
impl Lanes for Avx2 {
    fn axpy(self, alpha: f64, x: &[f64], y: &mut [f64]) {
        Plain.axpy(alpha, x, y)
    }
    fn dot(self, a: &[f64], b: &[f64]) -> f64 {
        Plain.dot(a, b)
    }
}

#[cfg(target_arch = "x86_64")]
impl Lanes for Avx2 {
    #[inline(always)]
    fn axpy(self, alpha: f64, x: &[f64], y: &mut [f64]) {
        use std::arch::x86_64::{
            _mm256_add_pd, _mm256_loadu_pd, _mm256_mul_pd, _mm256_set1_pd, _mm256_storeu_pd,
        };
        let n = y.len().min(x.len());
        let mut done = 0;
        // SAFETY: `self` proves the CPU has AVX2; every load and store is of four entries
        // below n.
        unsafe {
            let a = _mm256_set1_pd(alpha);
            while done + 4 <= n {
                let xv = _mm256_loadu_pd(x.as_ptr().add(done));
                let yv = _mm256_loadu_pd(y.as_ptr().add(done));
                _mm256_storeu_pd(
                    y.as_mut_ptr().add(done),
                    _mm256_add_pd(yv, _mm256_mul_pd(a, xv)),
                );
                done += 4;
            }
        }
        Plain.axpy(alpha, &x[done..n], &mut y[done..n]);
    }

    #[inline(always)]
    fn dot(self, a: &[f64], b: &[f64]) -> f64 {
        use std::arch::x86_64::{
            _mm_add_sd, _mm_cvtsd_f64, _mm_hadd_pd, _mm_unpackhi_pd, _mm256_add_pd,
            _mm256_castpd256_pd128, _mm256_extractf128_pd, _mm256_loadu_pd, _mm256_mul_pd,
            _mm256_setzero_pd,
        };
        let n = a.len().min(b.len());
        let body = n - n % 4;
        let tail: f64 = a[body..n].iter().zip(&b[body..n]).map(|(x, y)| x * y).sum();
        // SAFETY: `self` proves the CPU has AVX2; every load is of four entries below `body`.
        let lanes = unsafe {
            let mut s = _mm256_setzero_pd();
            for i in (0..body).step_by(4) {
                let x = _mm256_loadu_pd(a.as_ptr().add(i));
                let y = _mm256_loadu_pd(b.as_ptr().add(i));
                s = _mm256_add_pd(s, _mm256_mul_pd(x, y));
            }
            // (l0 + l1), (l2 + l3), then their sum
            let pairs = _mm_hadd_pd(_mm256_castpd256_pd128(s), _mm256_extractf128_pd(s, 1));
            _mm_cvtsd_f64(_mm_add_sd(pairs, _mm_unpackhi_pd(pairs, pairs)))
        };
        lanes + tail
    }
}

/// `y = M x` for a row-major M of `cols` columns and `y.len()` rows.
#[inline(always)]
pub(crate) fn gemv<L: Lanes>(lanes: L, m: &[f64], cols: usize, x: &[f64], y: &mut [f64]) {
    for (yr, row) in y.iter_mut().zip(m.chunks_exact(cols)) {
        *yr = lanes.dot(row, x);
    }
}

/// `y += M x` for a row-major M of `cols` columns and `y.len()` rows.
#[inline(always)]
pub(crate) fn gemv_add<L: Lanes>(lanes: L, m: &[f64], cols: usize, x: &[f64], y: &mut [f64]) {
    for (yr, row) in y.iter_mut().zip(m.chunks_exact(cols)) {
        *yr += lanes.dot(row, x);
    }
}

/// `x += Mᵀ y` for a row-major M of `cols` columns and `y.len()` rows.
#[inline(always)]
pub(crate) fn gemv_t_add<L: Lanes>(lanes: L, m: &[f64], cols: usize, y: &[f64], x: &mut [f64]) {
    for (&yr, row) in y.iter().zip(m.chunks_exact(cols)) {
        lanes.axpy(yr, row, x);
    }
}
