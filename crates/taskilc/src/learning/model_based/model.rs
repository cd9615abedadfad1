//! The lifted model a model-based law learns with ([`TrialModel`]: G_x and its transpose on the
//! learned samples), what an update did ([`ModelStep`]), and the trait of such laws
//! ([`ModelLaw`]).

use crate::learning::lifted::LiftedPlant;
use crate::math::krylov::top_singular;
pub(super) use crate::math::simd::{Avx2, Lanes, Plain, gemv, gemv_add, gemv_t_add};
use crate::math::solve::Solved;

/// Power iterations at most when ‖Q^½ G‖ is estimated from the last trial's top direction.
const WARM_ITERATIONS: usize = 30;
/// Relative change of the warm estimate of ‖Q^½ G‖² between two iterations it stops at: β
/// needs no more (its margin leaves room for an estimate 29 % low).
const WARM_TOLERANCE: f64 = 1e-4;
/// A warm estimate of ‖Q^½ G‖ below this fraction of the last trial's is checked by Lanczos: a
/// power iteration from a direction that turned away may settle near a lower singular value.
const WARM_FLOOR: f64 = 0.9;

/// `model.method::<NX, M, L>(args)` compiled for each of 4 to 14 states (2 to 7 joints) and 2
/// or 3 task coordinates, where the blocks' sizes are constants the compiler unrolls, and for
/// any other sizes (`NX = M = 0`).
macro_rules! by_size {
    ($model:expr, $method:ident, $lanes:ty, ($($arg:expr),*)) => {
        match ($model.states(), $model.dim()) {
            (4, 2) => $model.$method::<4, 2, $lanes>($($arg),*),
            (6, 2) => $model.$method::<6, 2, $lanes>($($arg),*),
            (8, 2) => $model.$method::<8, 2, $lanes>($($arg),*),
            (10, 2) => $model.$method::<10, 2, $lanes>($($arg),*),
            (12, 2) => $model.$method::<12, 2, $lanes>($($arg),*),
            (14, 2) => $model.$method::<14, 2, $lanes>($($arg),*),
            (4, 3) => $model.$method::<4, 3, $lanes>($($arg),*),
            (6, 3) => $model.$method::<6, 3, $lanes>($($arg),*),
            (8, 3) => $model.$method::<8, 3, $lanes>($($arg),*),
            (10, 3) => $model.$method::<10, 3, $lanes>($($arg),*),
            (12, 3) => $model.$method::<12, 3, $lanes>($($arg),*),
            (14, 3) => $model.$method::<14, 3, $lanes>($($arg),*),
            _ => $model.$method::<0, 0, $lanes>($($arg),*),
        }
    };
}
pub(super) use by_size;

/// The lifted model a model-based law learns with: δΔx = G δv on the controller's samples,
/// from a lifted plant whose first `dim` inputs of each sample are v and first `dim` outputs
/// are Δx; v of the samples from `learned` on is held (not an input). Vectors are
/// sample-major: `inputs()` = learned·dim entries, `outputs()` = P·dim.
///
/// It holds the plant's blocks restricted to v and Δx and in the standard form of a linear
/// time-varying system: with ξ_j = δs_j - F_{j-1} δz_j (the state less the share of the
/// sample's own input, F_{-1} = 0) the plant's `δs_{j+1} = A_j δs_j + B_j δz_j + F_j δz_{j+1}`,
/// `δy_j = C_j δs_j + D_j δz_j` becomes
///
/// ```text
/// ξ_{j+1} = A_j ξ_j + B̃_j δv_j,   B̃_j = A_j F_{j-1} + B_j
/// δΔx_j   = C_j ξ_j + D̃_j δv_j,   D̃_j = C_j F_{j-1} + D_j
/// ```
///
/// the form the forward and adjoint passes run on, and the norm-optimal law's Riccati sweep
/// ([`riccati`](super::riccati)) needs.
#[derive(Clone, Debug, Default)]
pub struct TrialModel {
    nx: usize,
    dim: usize,
    points: usize,
    learned: usize,
    /// A_j (nx × nx) for j = 0..P-2, row-major.
    pub(super) a: Vec<f64>,
    /// B̃_j (nx × dim) for j = 0..P-2.
    pub(super) b: Vec<f64>,
    /// C_j (dim × nx) for j = 0..P-1.
    pub(super) c: Vec<f64>,
    /// D̃_j (dim × dim) for j = 0..P-1.
    pub(super) d: Vec<f64>,
    /// The top right singular vector of Q^½ G found last (a warm start for the next trial's),
    /// and ‖Q^½ G‖ then.
    top: Vec<f64>,
    top_sigma: f64,
}

impl TrialModel {
    /// The model of `plant` for `dim` task coordinates, v learned on the first `learned` samples.
    pub fn new(plant: &LiftedPlant, dim: usize, learned: usize) -> Self {
        let mut m = Self::default();
        m.rebuild(plant, dim, learned);
        m
    }

    /// The model of another trial's `plant` into this one's storage, keeping the top direction
    /// of the last ‖Q^½ G‖ as the start of the next where the sizes agree.
    pub fn rebuild(&mut self, plant: &LiftedPlant, dim: usize, learned: usize) {
        assert!(
            dim <= plant.inputs() && dim <= plant.outputs(),
            "task coordinates"
        );
        let (nx, p) = (plant.states(), plant.points());
        let learned = learned.min(p);
        if (nx, dim, p, learned) != (self.nx, self.dim, self.points, self.learned) {
            self.top.clear();
        }
        (self.nx, self.dim, self.points, self.learned) = (nx, dim, p, learned);
        let steps = p.saturating_sub(1);
        self.a.resize(steps * nx * nx, 0.0);
        self.b.resize(steps * nx * dim, 0.0);
        self.c.resize(p * dim * nx, 0.0);
        self.d.resize(p * dim * dim, 0.0);
        by_size!(self, fill, Plain, (plant))
    }

    /// [`rebuild`](Self::rebuild)'s blocks for `NX` states and `M` task coordinates (0: any).
    #[inline(always)]
    fn fill<const NX: usize, const M: usize, L: Lanes>(&mut self, plant: &LiftedPlant) {
        let (nx, dim) = self.sizes::<NX, M>();
        let (nz, p) = (plant.inputs(), self.points);
        // F_{j-1}'s first dim columns, each contiguous: dim × nx
        let mut f = vec![0.0; dim * nx];
        for j in 0..p {
            let c_full = plant.c_block(j);
            let d_full = plant.d_block(j);
            self.c[j * dim * nx..(j + 1) * dim * nx].copy_from_slice(&c_full[..dim * nx]);
            let folds = j >= 1 && {
                let f_full = plant.f_block(j - 1);
                for (k, full) in f_full.chunks_exact(nz).enumerate() {
                    for c in 0..dim {
                        f[c * nx + k] = full[c];
                    }
                }
                f.iter().any(|&x| x != 0.0)
            };
            let d = &mut self.d[j * dim * dim..(j + 1) * dim * dim];
            fold(
                d,
                dim,
                &d_full[..dim * nz],
                nz,
                &c_full[..dim * nx],
                nx,
                folds.then_some(&f[..]),
            );
            if j + 1 < p {
                let a_full = plant.a_block(j);
                self.a[j * nx * nx..(j + 1) * nx * nx].copy_from_slice(a_full);
                let b = &mut self.b[j * nx * dim..(j + 1) * nx * dim];
                fold(
                    b,
                    dim,
                    plant.b_block(j),
                    nz,
                    a_full,
                    nx,
                    folds.then_some(&f[..]),
                );
            }
        }
    }

    /// Entries of an input vector: learned samples × task coordinates.
    pub fn inputs(&self) -> usize {
        self.learned * self.dim
    }

    /// Entries of an output vector: samples × task coordinates.
    pub fn outputs(&self) -> usize {
        self.points * self.dim
    }

    /// Task coordinates.
    pub fn dim(&self) -> usize {
        self.dim
    }

    /// Controller samples P.
    pub fn points(&self) -> usize {
        self.points
    }

    /// Samples whose v is learned.
    pub fn learned(&self) -> usize {
        self.learned
    }

    /// State dimension.
    pub fn states(&self) -> usize {
        self.nx
    }

    /// `de = G dv` by the forward pass.
    pub fn forward(&self, dv: &[f64], de: &mut [f64]) {
        #[cfg(target_arch = "x86_64")]
        {
            #[target_feature(enable = "avx2")]
            fn with_avx2(model: &TrialModel, lanes: Avx2, dv: &[f64], de: &mut [f64]) {
                model.forward_with(lanes, dv, de)
            }
            if let Some(lanes) = Avx2::detect() {
                // SAFETY: `lanes` proves the CPU has AVX2.
                return unsafe { with_avx2(self, lanes, dv, de) };
            }
        }
        self.forward_with(Plain, dv, de)
    }

    /// [`forward`](Self::forward), in `lanes`, compiled for this model's sizes.
    #[inline(always)]
    pub(super) fn forward_with<L: Lanes>(&self, lanes: L, dv: &[f64], de: &mut [f64]) {
        by_size!(self, forward_sized, L, (lanes, dv, de))
    }

    /// [`forward`](Self::forward) for `NX` states and `M` task coordinates (0: any).
    #[inline(always)]
    pub(super) fn forward_sized<const NX: usize, const M: usize, L: Lanes>(
        &self,
        lanes: L,
        dv: &[f64],
        de: &mut [f64],
    ) {
        let (nx, m) = self.sizes::<NX, M>();
        let p = self.points;
        assert!(dv.len() == self.inputs() && de.len() == self.outputs());
        let mut xi = vec![0.0; nx];
        let mut next = vec![0.0; nx];
        for j in 0..p {
            let dej = &mut de[j * m..(j + 1) * m];
            gemv(lanes, &self.c[j * m * nx..(j + 1) * m * nx], nx, &xi, dej);
            let input = (j < self.learned).then(|| &dv[j * m..(j + 1) * m]);
            if let Some(u) = input {
                gemv_add(lanes, &self.d[j * m * m..(j + 1) * m * m], m, u, dej);
            }
            if j + 1 < p {
                self.advance::<NX, M, L>(lanes, j, &mut xi, input, &mut next);
            }
        }
    }

    /// The state and task dimensions, `NX` and `M` where they are given (not 0).
    #[inline(always)]
    pub(super) fn sizes<const NX: usize, const M: usize>(&self) -> (usize, usize) {
        let nx = if NX == 0 { self.nx } else { NX };
        let m = if M == 0 { self.dim } else { M };
        assert!(nx == self.nx && m == self.dim, "compiled sizes");
        (nx, m)
    }

    /// `xi = A_j xi + B̃_j u` (u = none: v held), by way of `next`: the standard form's step from
    /// sample j, which the forward pass and the norm-optimal sweep's forward pass both take.
    #[inline(always)]
    pub(super) fn advance<const NX: usize, const M: usize, L: Lanes>(
        &self,
        lanes: L,
        j: usize,
        xi: &mut Vec<f64>,
        u: Option<&[f64]>,
        next: &mut Vec<f64>,
    ) {
        let (nx, m) = self.sizes::<NX, M>();
        gemv(lanes, &self.a[j * nx * nx..(j + 1) * nx * nx], nx, xi, next);
        if let Some(u) = u {
            gemv_add(lanes, &self.b[j * nx * m..(j + 1) * nx * m], m, u, next);
        }
        std::mem::swap(xi, next);
    }

    /// `dv = Gᵀ w` by the adjoint pass: the costate `p_j = C_jᵀ w_j + A_jᵀ p_{j+1}` and
    /// `dv_j = D̃_jᵀ w_j + B̃_jᵀ p_{j+1}`.
    pub fn adjoint(&self, w: &[f64], dv: &mut [f64]) {
        #[cfg(target_arch = "x86_64")]
        {
            #[target_feature(enable = "avx2")]
            fn with_avx2(model: &TrialModel, lanes: Avx2, w: &[f64], dv: &mut [f64]) {
                model.adjoint_with(lanes, w, dv)
            }
            if let Some(lanes) = Avx2::detect() {
                // SAFETY: `lanes` proves the CPU has AVX2.
                return unsafe { with_avx2(self, lanes, w, dv) };
            }
        }
        self.adjoint_with(Plain, w, dv)
    }

    /// [`adjoint`](Self::adjoint), in `lanes`, compiled for this model's sizes.
    #[inline(always)]
    pub(super) fn adjoint_with<L: Lanes>(&self, lanes: L, w: &[f64], dv: &mut [f64]) {
        by_size!(self, adjoint_sized, L, (lanes, w, dv))
    }

    /// [`adjoint`](Self::adjoint) for `NX` states and `M` task coordinates (0: any).
    #[inline(always)]
    pub(super) fn adjoint_sized<const NX: usize, const M: usize, L: Lanes>(
        &self,
        lanes: L,
        w: &[f64],
        dv: &mut [f64],
    ) {
        let (nx, m) = self.sizes::<NX, M>();
        let p = self.points;
        assert!(w.len() == self.outputs() && dv.len() == self.inputs());
        // p_{j+1}, then p_j
        let mut later = vec![0.0; nx];
        let mut here = vec![0.0; nx];
        for j in (0..p).rev() {
            let wj = &w[j * m..(j + 1) * m];
            if j < self.learned {
                let dvj = &mut dv[j * m..(j + 1) * m];
                dvj.fill(0.0);
                gemv_t_add(lanes, &self.d[j * m * m..(j + 1) * m * m], m, wj, dvj);
                if j + 1 < p {
                    gemv_t_add(lanes, &self.b[j * nx * m..(j + 1) * nx * m], m, &later, dvj);
                }
            }
            here.fill(0.0);
            gemv_t_add(
                lanes,
                &self.c[j * m * nx..(j + 1) * m * nx],
                nx,
                wj,
                &mut here,
            );
            if j + 1 < p {
                gemv_t_add(
                    lanes,
                    &self.a[j * nx * nx..(j + 1) * nx * nx],
                    nx,
                    &later,
                    &mut here,
                );
            }
            std::mem::swap(&mut later, &mut here);
        }
    }

    /// ‖Q^½ G‖₂ for the per-coordinate weights `q`: by Lanczos the first time, and from then on
    /// (the next trial's model, through [`rebuild`](Self::rebuild)) by power iterations on
    /// GᵀQG from the last top direction, which the model hardly turns between trials (unless
    /// the estimate falls below 0.9 of the last norm, when Lanczos checks it). Both estimates
    /// are lower bounds that rise to the norm.
    pub fn weighted_norm(&mut self, q: &[f64; 3]) -> f64 {
        let (n, m, dim) = (self.inputs(), self.outputs(), self.dim);
        if n == 0 {
            return 0.0;
        }
        let mut w = vec![0.0; m];
        if self.top.len() == n {
            let mut x = std::mem::take(&mut self.top);
            let mut y = vec![0.0; n];
            let mut previous = 0.0;
            let mut estimate = 0.0;
            for _ in 0..WARM_ITERATIONS {
                // y = Gᵀ Q G x for a unit x: ‖y‖ ≤ ‖Q^½ G‖², rising to it
                self.forward(&x, &mut w);
                scale(&mut w, q, dim, 1.0);
                self.adjoint(&w, &mut y);
                estimate = norm(&y);
                if estimate == 0.0 {
                    break;
                }
                x.iter_mut()
                    .zip(&y)
                    .for_each(|(xi, yi)| *xi = yi / estimate);
                if (estimate - previous).abs() <= WARM_TOLERANCE * estimate {
                    break;
                }
                previous = estimate;
            }
            // a warm estimate well below the last norm may have stalled on a lower singular
            // value (the top direction turned): Lanczos decides then
            if estimate.sqrt() >= WARM_FLOOR * self.top_sigma {
                self.top = x;
                self.top_sigma = estimate.sqrt();
                return self.top_sigma;
            }
        }
        let top = top_singular(
            n,
            m,
            |x, y| {
                self.forward(x, y);
                scale(y, q, dim, 0.5);
            },
            |y, x| {
                w.copy_from_slice(y);
                scale(&mut w, q, dim, 0.5);
                self.adjoint(&w, x);
            },
            60,
            1e-6,
        );
        self.top = top.right;
        self.top_sigma = top.sigma;
        top.sigma
    }
}

/// `out = base[:, ..dim] + M F` (row-major; `base` of `base_cols` columns, M of `nx`, F given
/// by its `dim` columns, each contiguous): B̃ = B + A F or D̃ = D + C F, or the base alone
/// without F.
#[inline(always)]
fn fold(
    out: &mut [f64],
    dim: usize,
    base: &[f64],
    base_cols: usize,
    m: &[f64],
    nx: usize,
    f: Option<&[f64]>,
) {
    for (r, row) in out.chunks_exact_mut(dim).enumerate() {
        row.copy_from_slice(&base[r * base_cols..r * base_cols + dim]);
        if let Some(f) = f {
            let m_row = &m[r * nx..(r + 1) * nx];
            for (o, f_col) in row.iter_mut().zip(f.chunks_exact(nx)) {
                *o += Plain.dot(m_row, f_col);
            }
        }
    }
}

fn norm(x: &[f64]) -> f64 {
    x.iter().map(|v| v * v).sum::<f64>().sqrt()
}

/// `x[j·dim + c] *= weights[c]^power`.
pub(super) fn scale(x: &mut [f64], weights: &[f64; 3], dim: usize, power: f64) {
    let w: Vec<f64> = (0..dim).map(|c| weights[c].powf(power)).collect();
    for chunk in x.chunks_exact_mut(dim) {
        for (xi, wi) in chunk.iter_mut().zip(&w) {
            *xi *= wi;
        }
    }
}

/// What one model-based update did.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ModelStep {
    /// The iterative solve (LSQR for the inverse law; none for the others).
    pub solve: Option<Solved>,
    /// The step β used (gradient, inverse).
    pub beta: Option<f64>,
    /// ‖Q^½ G‖ when β = "auto" computed it.
    pub model_norm: Option<f64>,
}

/// A learning law that needs the lifted model of the trial just run.
pub trait ModelLaw: Send + Sync + std::fmt::Debug {
    /// Updates `v` (the learned samples' v, `model.inputs()` entries) in place from the trial's
    /// position errors `e` (`model.outputs()` entries), on `model`.
    fn step(&self, model: &mut TrialModel, e: &[f64], v: &mut [f64]) -> ModelStep;
}
