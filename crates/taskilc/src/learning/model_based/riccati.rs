//! The norm-optimal update by one backward Riccati sweep and one forward pass on the trial's
//! model in its standard form ([`TrialModel`]): the exact minimiser of the quadratic cost, in
//! O(P·nx³) operations and no iterations, however ill-conditioned a small R makes the cost.
//!
//! The cost of a change d of v, with e = Δx of the trial just run and the predicted change of
//! the error δΔx_j = C_j ξ_j + D̃_j d_j, ξ_{j+1} = A_j ξ_j + B̃_j d_j, ξ_0 = 0,
//!
//! ```text
//! J(d) = Σ_{j<P} ‖e_j + δΔx_j‖²_Q + Σ_{j<L} ‖d_j‖²_R + ‖v_j + d_j‖²_S
//! ```
//!
//! is minimised by dynamic programming backwards from V_P = 0, with the value of the rest of
//! the trial `V_j(ξ) = ξᵀ P_j ξ + 2 p_jᵀ ξ + const` (P' = P_{j+1}, p' = p_{j+1}):
//!
//! ```text
//! H_j = R + S + D̃ᵀQD̃ + B̃ᵀP'B̃      K_j = D̃ᵀQC + B̃ᵀP'A      g_j = D̃ᵀQe_j + S v_j + B̃ᵀp'
//! d_j = -H_j⁻¹ (K_j ξ_j + g_j)
//! P_j = CᵀQC + AᵀP'A - K_jᵀ H_j⁻¹ K_j       p_j = CᵀQe_j + Aᵀp' - K_jᵀ H_j⁻¹ g_j
//! ```
//!
//! (for the samples after the learning window, where v is held, H, K and g drop out), and then
//! the forward pass from ξ_0 = 0 gives d. It is the same d as `(GᵀQG + R + S)⁻¹(-GᵀQe - S v)`.

use super::model::{Avx2, Lanes, Plain, TrialModel, by_size, gemv, gemv_t_add};

/// The factors of a small symmetric positive semi-definite matrix, `H = L diag(d) Lᵀ`; a pivot
/// below `1e-13` of the largest diagonal entry is a direction H does not weigh, solved as 0
/// (the cost is flat along it: any value is a minimiser, 0 the least).
struct Ldl {
    n: usize,
    l: [f64; 9],
    inv_d: [f64; 3],
}

impl Ldl {
    #[inline(always)]
    fn new(h: &[f64], n: usize) -> Self {
        assert!(n <= 3, "at most three task coordinates");
        let floor = 1e-13 * (0..n).map(|i| h[i * n + i].abs()).fold(0.0, f64::max);
        let (mut l, mut d, mut inv_d) = ([0.0_f64; 9], [0.0_f64; 3], [0.0_f64; 3]);
        for i in 0..n {
            let di = h[i * n + i] - (0..i).map(|k| l[i * 3 + k].powi(2) * d[k]).sum::<f64>();
            l[i * 3 + i] = 1.0;
            if di > floor {
                d[i] = di;
                inv_d[i] = 1.0 / di;
                for r in i + 1..n {
                    let s = h[r * n + i]
                        - (0..i)
                            .map(|k| l[r * 3 + k] * l[i * 3 + k] * d[k])
                            .sum::<f64>();
                    l[r * 3 + i] = s / di;
                }
            }
        }
        Self { n, l, inv_d }
    }

    /// `x = H⁻¹ b` in place.
    #[inline(always)]
    fn solve(&self, x: &mut [f64]) {
        let n = self.n;
        for i in 0..n {
            for k in 0..i {
                x[i] -= self.l[i * 3 + k] * x[k];
            }
        }
        for (xi, inv) in x.iter_mut().zip(&self.inv_d[..n]) {
            *xi *= inv;
        }
        for i in (0..n).rev() {
            for k in i + 1..n {
                x[i] -= self.l[k * 3 + i] * x[k];
            }
        }
    }
}

impl TrialModel {
    /// The norm-optimal change `d` of the learned samples' `v` for the trial's errors `e`, with
    /// the per-coordinate weights `q` of the error, `r` of the change and `s` of v itself (see
    /// the [module documentation](self)).
    pub fn norm_optimal_change(
        &self,
        weights: (&[f64; 3], &[f64; 3], &[f64; 3]),
        e: &[f64],
        v: &[f64],
        d: &mut [f64],
    ) {
        #[cfg(target_arch = "x86_64")]
        {
            #[target_feature(enable = "avx2")]
            fn with_avx2(
                model: &TrialModel,
                lanes: Avx2,
                weights: (&[f64; 3], &[f64; 3], &[f64; 3]),
                (e, v): (&[f64], &[f64]),
                d: &mut [f64],
            ) {
                model.sweep_any(lanes, weights, e, v, d)
            }
            if let Some(lanes) = Avx2::detect() {
                // SAFETY: `lanes` proves the CPU has AVX2. Without FMA the operations and their
                // order are the plain code's: the same bits.
                return unsafe { with_avx2(self, lanes, weights, (e, v), d) };
            }
        }
        self.sweep_any(Plain, weights, e, v, d)
    }

    /// The sweep compiled for this model's sizes.
    #[inline(always)]
    pub(super) fn sweep_any<L: Lanes>(
        &self,
        lanes: L,
        weights: (&[f64; 3], &[f64; 3], &[f64; 3]),
        e: &[f64],
        v: &[f64],
        d: &mut [f64],
    ) {
        by_size!(self, sweep, L, (lanes, weights, e, v, d))
    }

    /// [`norm_optimal_change`](Self::norm_optimal_change)'s sweep for `NX` states and `M` task
    /// coordinates (0: any).
    #[inline(always)]
    pub(super) fn sweep<const NX: usize, const M: usize, L: Lanes>(
        &self,
        lanes: L,
        (q, r, s): (&[f64; 3], &[f64; 3], &[f64; 3]),
        e: &[f64],
        v: &[f64],
        d: &mut [f64],
    ) {
        let (nx, m) = self.sizes::<NX, M>();
        let (p, l) = (self.points(), self.learned());
        assert!(e.len() == p * m && v.len() == l * m && d.len() == l * m);
        let (mut pm, mut pnew, mut pa) =
            (vec![0.0; nx * nx], vec![0.0; nx * nx], vec![0.0; nx * nx]);
        let (mut pv, mut pvn) = (vec![0.0; nx], vec![0.0; nx]);
        let mut pb = vec![0.0; nx * m];
        let (mut h, mut k, mut g) = (vec![0.0; m * m], vec![0.0; m * nx], vec![0.0; m]);
        // H_j⁻¹ K_j (m × nx) and H_j⁻¹ g_j of each learned sample
        let mut gains = vec![0.0; l * m * nx];
        let mut offsets = vec![0.0; l * m];
        let mut column = [0.0; 3];
        for j in (0..p).rev() {
            let cj = &self.c[j * m * nx..(j + 1) * m * nx];
            let ej = &e[j * m..(j + 1) * m];
            let aj = (j + 1 < p).then(|| &self.a[j * nx * nx..(j + 1) * nx * nx]);
            pnew.fill(0.0);
            pvn.fill(0.0);
            if let Some(a) = aj {
                // AᵀP'A, through P'A
                pa.fill(0.0);
                for i in 0..nx {
                    let pa_i = &mut pa[i * nx..(i + 1) * nx];
                    for kk in 0..nx {
                        lanes.axpy(pm[i * nx + kk], &a[kk * nx..(kk + 1) * nx], pa_i);
                    }
                }
                for kk in 0..nx {
                    let pa_k = &pa[kk * nx..(kk + 1) * nx];
                    for i in 0..nx {
                        lanes.axpy(a[kk * nx + i], pa_k, &mut pnew[i * nx..(i + 1) * nx]);
                    }
                }
                gemv_t_add(lanes, a, nx, &pv, &mut pvn);
            }
            // + CᵀQC, + CᵀQe
            for c in 0..m {
                let row = &cj[c * nx..(c + 1) * nx];
                for i in 0..nx {
                    lanes.axpy(q[c] * row[i], row, &mut pnew[i * nx..(i + 1) * nx]);
                }
                lanes.axpy(q[c] * ej[c], row, &mut pvn);
            }
            if j < l {
                let dj = &self.d[j * m * m..(j + 1) * m * m];
                for a in 0..m {
                    for b in 0..m {
                        h[a * m + b] = (0..m).map(|c| dj[c * m + a] * q[c] * dj[c * m + b]).sum();
                    }
                    h[a * m + a] += r[a] + s[a];
                    let k_a = &mut k[a * nx..(a + 1) * nx];
                    k_a.fill(0.0);
                    for c in 0..m {
                        lanes.axpy(dj[c * m + a] * q[c], &cj[c * nx..(c + 1) * nx], k_a);
                    }
                    g[a] = (0..m).map(|c| dj[c * m + a] * q[c] * ej[c]).sum::<f64>()
                        + s[a] * v[j * m + a];
                }
                if let Some(a_mat) = aj {
                    let bj = &self.b[j * nx * m..(j + 1) * nx * m];
                    pb.fill(0.0);
                    for i in 0..nx {
                        let pb_i = &mut pb[i * m..(i + 1) * m];
                        for kk in 0..nx {
                            lanes.axpy(pm[i * nx + kk], &bj[kk * m..(kk + 1) * m], pb_i);
                        }
                    }
                    for kk in 0..nx {
                        for a in 0..m {
                            for b in 0..m {
                                h[a * m + b] += bj[kk * m + a] * pb[kk * m + b];
                            }
                            lanes.axpy(
                                pb[kk * m + a],
                                &a_mat[kk * nx..(kk + 1) * nx],
                                &mut k[a * nx..(a + 1) * nx],
                            );
                            g[a] += bj[kk * m + a] * pv[kk];
                        }
                    }
                }
                let ldl = Ldl::new(&h, m);
                let gain = &mut gains[j * m * nx..(j + 1) * m * nx];
                for i in 0..nx {
                    for a in 0..m {
                        column[a] = k[a * nx + i];
                    }
                    ldl.solve(&mut column[..m]);
                    for a in 0..m {
                        gain[a * nx + i] = column[a];
                    }
                }
                let offset = &mut offsets[j * m..(j + 1) * m];
                offset.copy_from_slice(&g);
                ldl.solve(offset);
                // - Kᵀ H⁻¹ K, - Kᵀ H⁻¹ g
                for a in 0..m {
                    let (k_a, gain_a) = (&k[a * nx..(a + 1) * nx], &gain[a * nx..(a + 1) * nx]);
                    for i in 0..nx {
                        lanes.axpy(-k_a[i], gain_a, &mut pnew[i * nx..(i + 1) * nx]);
                    }
                    lanes.axpy(-offset[a], k_a, &mut pvn);
                }
            }
            for i in 0..nx {
                for c in i + 1..nx {
                    let mean = 0.5 * (pnew[i * nx + c] + pnew[c * nx + i]);
                    pnew[i * nx + c] = mean;
                    pnew[c * nx + i] = mean;
                }
            }
            std::mem::swap(&mut pm, &mut pnew);
            std::mem::swap(&mut pv, &mut pvn);
        }
        // forward: d_j = -(H⁻¹K ξ_j + H⁻¹g), ξ_{j+1} = A ξ_j + B̃ d_j
        let (mut xi, mut next) = (vec![0.0; nx], vec![0.0; nx]);
        for j in 0..l {
            let dj = &mut d[j * m..(j + 1) * m];
            gemv(lanes, &gains[j * m * nx..(j + 1) * m * nx], nx, &xi, dj);
            for (x, o) in dj.iter_mut().zip(&offsets[j * m..(j + 1) * m]) {
                *x = -(*x + o);
            }
            if j + 1 < l {
                self.advance::<NX, M, L>(lanes, j, &mut xi, Some(dj), &mut next);
            }
        }
    }
}
