//! The trial as a lifted linear map, and the trial-to-trial map of a learning law on it: what
//! the convergence certificate computes with (`docs/certificate.md` derives it).
//!
//! Linearised about one trial, the closed loop (eq. 2, or eq. 26 with the pen on the paper)
//! is a linear time-varying system on the controller's samples j = 0..P-1:
//!
//! ```text
//! δs_{j+1} = A_j δs_j + B_j δz_j + F_j δz_{j+1}        δs_0 = 0
//! δy_j     = C_j δs_j + D_j δz_j
//! ```
//!
//! with the state s = (q, q-dot), the learned input z = (v, σ) (v the task-space feedforward of
//! eq. 2; σ the force correction of eq. 26, with force learning) and the output the learning
//! reads, y = (Δx, Δx-dot, λ) (λ the pen's force, with contact). F_j is the input's share at the
//! end of the interval: a continuous controller interpolates v between samples, a digital one
//! holds it (F = 0). Stacked over the trial, δy = G δz with G lower block-triangular (causal):
//! [`LiftedPlant`] applies G by a forward pass and Gᵀ by a backward (adjoint) pass, each O(P),
//! without ever forming it. [`law::LawMap`] is the learning update's linear part, and
//! [`map::TrialMap`] the two together, `E = U_z + U_y G`: the map from one trial's learned
//! input to the next's (`Q(I - L G)` for a Q-filtered law).

pub mod law;
pub mod map;

use crate::math::simd::Avx2;
use nalgebra::DMatrix;

/// The lifted plant G of one trial: the blocks of the linear time-varying system above, in
/// row-major order. Built by [`Simulator::linearize`](crate::sim::Simulator::linearize) for a
/// robot, or block by block ([`set_step`](Self::set_step), [`set_output`](Self::set_output)).
#[derive(Clone, Debug, PartialEq)]
pub struct LiftedPlant {
    nx: usize,
    nz: usize,
    ny: usize,
    points: usize,
    /// A_j, B_j, F_j for j = 0..P-2.
    a: Vec<f64>,
    b: Vec<f64>,
    f: Vec<f64>,
    /// C_j, D_j for j = 0..P-1.
    c: Vec<f64>,
    d: Vec<f64>,
}

/// `y (+)= M x` for a row-major `rows × cols` block M.
fn mul_add(m: &[f64], rows: usize, cols: usize, x: &[f64], y: &mut [f64]) {
    for (r, yr) in y.iter_mut().enumerate().take(rows) {
        let row = &m[r * cols..(r + 1) * cols];
        *yr += row.iter().zip(x).map(|(a, b)| a * b).sum::<f64>();
    }
}

/// Fills the blocks (each `size` entries, block j at `j size`) of the samples between
/// consecutive `knots` from the knots' own: each entry interpolated linearly between the two
/// knots around it, or with `cubic` by the cubic through the four nearest (two on each side
/// where there are, the span's two and the next two at the ends).
fn fill_between(v: &mut [f64], size: usize, knots: &[usize], cubic: bool) {
    #[cfg(target_arch = "x86_64")]
    {
        #[target_feature(enable = "avx2")]
        fn with_avx2(_: Avx2, v: &mut [f64], size: usize, knots: &[usize], cubic: bool) {
            fill_between_in(v, size, knots, cubic)
        }
        if let Some(lanes) = Avx2::detect() {
            // SAFETY: `lanes` proves the CPU has AVX2; the sums are entry by entry, so the
            // vector code gives the plain code's bits.
            return unsafe { with_avx2(lanes, v, size, knots, cubic) };
        }
    }
    fill_between_in(v, size, knots, cubic)
}

/// [`fill_between`], inlined into its AVX2 copy.
#[inline(always)]
fn fill_between_in(v: &mut [f64], size: usize, knots: &[usize], cubic: bool) {
    let k = knots.len();
    let mut nodes_at = vec![0.0; 4 * size];
    for w in 0..k.saturating_sub(1) {
        let (j0, j1) = (knots[w], knots[w + 1]);
        if j1 <= j0 + 1 {
            continue;
        }
        let nodes = if cubic && k >= 4 {
            let i0 = w.saturating_sub(1).min(k - 4);
            &knots[i0..i0 + 4]
        } else {
            &knots[w..w + 2]
        };
        for (i, &n) in nodes.iter().enumerate() {
            nodes_at[i * size..(i + 1) * size].copy_from_slice(&v[n * size..(n + 1) * size]);
        }
        for j in j0 + 1..j1 {
            // Lagrange's weights of the nodes at j
            let x = j as f64;
            let mut weight = [0.0; 4];
            for (i, &ni) in nodes.iter().enumerate() {
                weight[i] = nodes
                    .iter()
                    .filter(|&&nm| nm != ni)
                    .map(|&nm| (x - nm as f64) / (ni as f64 - nm as f64))
                    .product();
            }
            let out = &mut v[j * size..(j + 1) * size];
            if let [w0, w1] = weight[..nodes.len()] {
                let (a, b) = nodes_at[..2 * size].split_at(size);
                for ((o, a), b) in out.iter_mut().zip(a).zip(b) {
                    *o = w0 * a + w1 * b;
                }
            } else {
                let [w0, w1, w2, w3] = weight;
                let (a, rest) = nodes_at.split_at(size);
                let (b, rest) = rest.split_at(size);
                let (c, d) = rest.split_at(size);
                for ((((o, a), b), c), d) in out.iter_mut().zip(a).zip(b).zip(c).zip(d) {
                    *o = w0 * a + w1 * b + w2 * c + w3 * d;
                }
            }
        }
    }
}

/// `x (+)= Mᵀ y` for a row-major `rows × cols` block M.
fn mul_add_t(m: &[f64], rows: usize, cols: usize, y: &[f64], x: &mut [f64]) {
    for (r, &yr) in y.iter().enumerate().take(rows) {
        let row = &m[r * cols..(r + 1) * cols];
        for (xc, a) in x.iter_mut().zip(row) {
            *xc += a * yr;
        }
    }
}

impl LiftedPlant {
    /// A plant of `points` samples, state dimension `nx`, `nz` inputs and `ny` outputs per
    /// sample, every block zero.
    pub fn new(nx: usize, nz: usize, ny: usize, points: usize) -> Self {
        let steps = points.saturating_sub(1);
        Self {
            nx,
            nz,
            ny,
            points,
            a: vec![0.0; steps * nx * nx],
            b: vec![0.0; steps * nx * nz],
            f: vec![0.0; steps * nx * nz],
            c: vec![0.0; points * ny * nx],
            d: vec![0.0; points * ny * nz],
        }
    }

    /// The same plant reshaped to `points` samples of `nx`, `nz`, `ny`, keeping its storage
    /// (a linearisation after every trial reuses the last one's): the blocks are left as they
    /// were, to be set.
    pub(crate) fn reshape(&mut self, nx: usize, nz: usize, ny: usize, points: usize) {
        let steps = points.saturating_sub(1);
        (self.nx, self.nz, self.ny, self.points) = (nx, nz, ny, points);
        self.a.resize(steps * nx * nx, 0.0);
        self.b.resize(steps * nx * nz, 0.0);
        self.f.resize(steps * nx * nz, 0.0);
        self.c.resize(points * ny * nx, 0.0);
        self.d.resize(points * ny * nz, 0.0);
    }

    /// The blocks of sample j to write: A_j, B_j, F_j (none at the last sample), C_j, D_j.
    #[allow(clippy::type_complexity)]
    pub(crate) fn blocks_mut(
        &mut self,
        j: usize,
    ) -> (
        Option<(&mut [f64], &mut [f64], &mut [f64])>,
        &mut [f64],
        &mut [f64],
    ) {
        let (nx, nz, ny) = (self.nx, self.nz, self.ny);
        let step = (j + 1 < self.points).then(|| {
            (
                &mut self.a[j * nx * nx..(j + 1) * nx * nx],
                &mut self.b[j * nx * nz..(j + 1) * nx * nz],
                &mut self.f[j * nx * nz..(j + 1) * nx * nz],
            )
        });
        (
            step,
            &mut self.c[j * ny * nx..(j + 1) * ny * nx],
            &mut self.d[j * ny * nz..(j + 1) * ny * nz],
        )
    }

    /// Fills the blocks of the samples between the differentiated ones from theirs
    /// (`fill_between`): the steps' A, B, F between the samples `steps`, the outputs' C, D
    /// between the samples `outputs` (each sorted, from 0 to the last step's or output's).
    pub(crate) fn interpolate(&mut self, steps: &[usize], outputs: &[usize], cubic: bool) {
        let (nx, nz, ny) = (self.nx, self.nz, self.ny);
        fill_between(&mut self.a, nx * nx, steps, cubic);
        fill_between(&mut self.b, nx * nz, steps, cubic);
        fill_between(&mut self.f, nx * nz, steps, cubic);
        fill_between(&mut self.c, ny * nx, outputs, cubic);
        fill_between(&mut self.d, ny * nz, outputs, cubic);
    }

    /// Samples P.
    pub fn points(&self) -> usize {
        self.points
    }
    /// State dimension.
    pub fn states(&self) -> usize {
        self.nx
    }
    /// Inputs per sample.
    pub fn inputs(&self) -> usize {
        self.nz
    }
    /// Outputs per sample.
    pub fn outputs(&self) -> usize {
        self.ny
    }

    /// Sets A_j (nx × nx), B_j and F_j (nx × nz), row-major, for the step from sample j to j + 1.
    pub fn set_step(&mut self, j: usize, a: &[f64], b: &[f64], f: &[f64]) {
        let (nx, nz) = (self.nx, self.nz);
        self.a[j * nx * nx..(j + 1) * nx * nx].copy_from_slice(a);
        self.b[j * nx * nz..(j + 1) * nx * nz].copy_from_slice(b);
        self.f[j * nx * nz..(j + 1) * nx * nz].copy_from_slice(f);
    }

    /// Sets C_j (ny × nx) and D_j (ny × nz), row-major, for sample j.
    pub fn set_output(&mut self, j: usize, c: &[f64], d: &[f64]) {
        let (nx, nz, ny) = (self.nx, self.nz, self.ny);
        self.c[j * ny * nx..(j + 1) * ny * nx].copy_from_slice(c);
        self.d[j * ny * nz..(j + 1) * ny * nz].copy_from_slice(d);
    }

    /// A_j, row-major.
    pub(crate) fn a_block(&self, j: usize) -> &[f64] {
        self.a(j)
    }
    /// B_j, row-major.
    pub(crate) fn b_block(&self, j: usize) -> &[f64] {
        self.b(j)
    }
    /// F_j, row-major.
    pub(crate) fn f_block(&self, j: usize) -> &[f64] {
        self.f(j)
    }
    /// C_j, row-major.
    pub(crate) fn c_block(&self, j: usize) -> &[f64] {
        self.c(j)
    }
    /// D_j, row-major.
    pub(crate) fn d_block(&self, j: usize) -> &[f64] {
        self.d(j)
    }

    fn a(&self, j: usize) -> &[f64] {
        &self.a[j * self.nx * self.nx..(j + 1) * self.nx * self.nx]
    }
    fn b(&self, j: usize) -> &[f64] {
        &self.b[j * self.nx * self.nz..(j + 1) * self.nx * self.nz]
    }
    fn f(&self, j: usize) -> &[f64] {
        &self.f[j * self.nx * self.nz..(j + 1) * self.nx * self.nz]
    }
    fn c(&self, j: usize) -> &[f64] {
        &self.c[j * self.ny * self.nx..(j + 1) * self.ny * self.nx]
    }
    fn d(&self, j: usize) -> &[f64] {
        &self.d[j * self.ny * self.nz..(j + 1) * self.ny * self.nz]
    }

    /// Whether the first `rows` outputs of sample j do not depend on its own input (those rows
    /// of D_j are zero) nor, at j = 0, on any input (the state at sample 0 is the start).
    pub fn output_ignores_input(&self, j: usize, rows: usize) -> bool {
        let nz = self.nz;
        let d = self.d(j);
        let feedthrough =
            (0..rows.min(self.ny)).all(|r| d[r * nz..(r + 1) * nz].iter().all(|&x| x == 0.0));
        let earlier = j == 0
            || (0..rows.min(self.ny)).all(|r| {
                (0..nz).all(|c| {
                    let c_row = &self.c(j)[r * self.nx..(r + 1) * self.nx];
                    let f = self.f(j - 1);
                    (0..self.nx).map(|k| c_row[k] * f[k * nz + c]).sum::<f64>() == 0.0
                })
            });
        feedthrough && earlier
    }

    /// Whether every F_j is zero: the input of a sample first acts after it (a held input).
    pub fn holds_input(&self) -> bool {
        self.f.iter().all(|&x| x == 0.0)
    }

    /// `y = G z` by the forward (tangent) pass: `z` has P·nz entries, sample-major, `y` P·ny.
    pub fn forward(&self, z: &[f64], y: &mut [f64]) {
        let (nx, nz, ny, p) = (self.nx, self.nz, self.ny, self.points);
        assert!(z.len() == p * nz && y.len() == p * ny, "signal lengths");
        let mut x = vec![0.0; nx];
        let mut next = vec![0.0; nx];
        for j in 0..p {
            let yj = &mut y[j * ny..(j + 1) * ny];
            yj.fill(0.0);
            mul_add(self.c(j), ny, nx, &x, yj);
            mul_add(self.d(j), ny, nz, &z[j * nz..(j + 1) * nz], yj);
            if j + 1 < p {
                next.fill(0.0);
                mul_add(self.a(j), nx, nx, &x, &mut next);
                mul_add(self.b(j), nx, nz, &z[j * nz..(j + 1) * nz], &mut next);
                mul_add(self.f(j), nx, nz, &z[(j + 1) * nz..(j + 2) * nz], &mut next);
                std::mem::swap(&mut x, &mut next);
            }
        }
    }

    /// `z = Gᵀ w` by the backward (adjoint) pass: the costate `p_j = C_jᵀ w_j + A_jᵀ p_{j+1}`,
    /// and `z_j = D_jᵀ w_j + B_jᵀ p_{j+1} + F_{j-1}ᵀ p_j`.
    pub fn adjoint(&self, w: &[f64], z: &mut [f64]) {
        let (nx, nz, ny, p) = (self.nx, self.nz, self.ny, self.points);
        assert!(z.len() == p * nz && w.len() == p * ny, "signal lengths");
        z.fill(0.0);
        let mut later = vec![0.0; nx];
        let mut here = vec![0.0; nx];
        for j in (0..p).rev() {
            let wj = &w[j * ny..(j + 1) * ny];
            here.fill(0.0);
            mul_add_t(self.c(j), ny, nx, wj, &mut here);
            let zj = &mut z[j * nz..(j + 1) * nz];
            mul_add_t(self.d(j), ny, nz, wj, zj);
            if j + 1 < p {
                mul_add_t(self.a(j), nx, nx, &later, &mut here);
                mul_add_t(self.b(j), nx, nz, &later, zj);
            }
            if j >= 1 {
                mul_add_t(self.f(j - 1), nx, nz, &here, zj);
            }
            std::mem::swap(&mut later, &mut here);
        }
    }

    /// The blocks `G_{i,i}` and (for i < P - 1) `G_{i+1,i}`, each ny × nz: the response at
    /// sample i and the next to the input of sample i.
    pub fn blocks_at(&self, i: usize) -> (DMatrix<f64>, Option<DMatrix<f64>>) {
        let (nx, nz, ny) = (self.nx, self.nz, self.ny);
        let mat = |m: &[f64], r: usize, c: usize| DMatrix::from_row_slice(r, c, m);
        // ∂s_i/∂z_i: F_{i-1}
        let s_i = if i >= 1 {
            mat(self.f(i - 1), nx, nz)
        } else {
            DMatrix::zeros(nx, nz)
        };
        let g_ii = mat(self.c(i), ny, nx) * &s_i + mat(self.d(i), ny, nz);
        let g_next = (i + 1 < self.points).then(|| {
            let s_next = mat(self.a(i), nx, nx) * &s_i + mat(self.b(i), nx, nz);
            mat(self.c(i + 1), ny, nx) * s_next
        });
        (g_ii, g_next)
    }

    /// G as a dense (P·ny) × (P·nz) matrix, column by column from the forward pass: for short
    /// trials and tests only.
    pub fn dense(&self) -> DMatrix<f64> {
        let (n, m) = (self.points * self.nz, self.points * self.ny);
        let mut g = DMatrix::zeros(m, n);
        let mut z = vec![0.0; n];
        let mut y = vec![0.0; m];
        for col in 0..n {
            z.fill(0.0);
            z[col] = 1.0;
            self.forward(&z, &mut y);
            g.column_mut(col).copy_from_slice(&y);
        }
        g
    }
}

#[cfg(test)]
mod tests;
