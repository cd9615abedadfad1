//! Small dense kernels: the square-root-free Cholesky factorisation `H = L D L^T` of a symmetric
//! positive-definite matrix, its solve, and the Schur complement of a KKT system with one
//! constraint row on that factor (eq. 24).
//!
//! One algorithm serves every storage: the fused kernels' stack arrays `[[f64; N]; N]`, whose
//! size is known at compile time, and the robot data's row-major buffers of runtime size
//! ([`RowMajor`]). Both go through the same generic functions below, so the operations and
//! their order, and hence the results, are the same to the bit.

use crate::math::lanes::Real;

/// Square storage the LDL^T routines read, entry (i, j) at row i, column j. Only the lower
/// triangle and the diagonal are touched.
pub(crate) trait Square {
    /// The entries' type: `f64`, or a [`Pack`](crate::math::lanes::Pack) of one matrix per lane.
    type Elem: Real;
    /// Number of rows (= columns).
    fn dim(&self) -> usize;
    /// Entry (i, j).
    fn get(&self, i: usize, j: usize) -> Self::Elem;
}

/// [`Square`] storage that can be factored in place.
pub(crate) trait SquareMut: Square {
    /// Sets entry (i, j).
    fn set(&mut self, i: usize, j: usize, value: Self::Elem);
}

impl<T: Real, const N: usize> Square for [[T; N]; N] {
    type Elem = T;
    #[inline(always)]
    fn dim(&self) -> usize {
        N
    }
    #[inline(always)]
    fn get(&self, i: usize, j: usize) -> T {
        self[i][j]
    }
}

impl<T: Real, const N: usize> SquareMut for [[T; N]; N] {
    #[inline(always)]
    fn set(&mut self, i: usize, j: usize, value: T) {
        self[i][j] = value;
    }
}

/// An n×n row-major view of a buffer (`data[i * n + j]`), read-only (`&[f64]`) or writable
/// (`&mut [f64]`).
pub(crate) struct RowMajor<T> {
    data: T,
    n: usize,
}

impl<T: AsRef<[f64]>> RowMajor<T> {
    /// Views the first n² entries of `data`.
    #[inline(always)]
    pub(crate) fn new(data: T, n: usize) -> Self {
        assert!(data.as_ref().len() >= n * n, "buffer too small for {n}×{n}");
        Self { data, n }
    }
}

impl<T: AsRef<[f64]>> Square for RowMajor<T> {
    type Elem = f64;
    #[inline(always)]
    fn dim(&self) -> usize {
        self.n
    }
    #[inline(always)]
    fn get(&self, i: usize, j: usize) -> f64 {
        self.data.as_ref()[i * self.n + j]
    }
}

impl<T: AsRef<[f64]> + AsMut<[f64]>> SquareMut for RowMajor<T> {
    #[inline(always)]
    fn set(&mut self, i: usize, j: usize, value: f64) {
        self.data.as_mut()[i * self.n + j] = value;
    }
}

/// In-place square-root-free Cholesky factorisation `A = L D L^T` of the symmetric
/// positive-definite matrix whose lower triangle is in `m`: afterwards the unit-lower `L` is
/// below the diagonal and `1 / D_jj` on it, so that solving needs no division. Returns `false`
/// if a pivot is not positive (the matrix is not positive definite); `m` is then garbage.
/// See [`ldlt_lanes`] for the same on matrices in lanes.
#[inline(always)]
pub(crate) fn ldlt<S: SquareMut<Elem = f64>>(m: &mut S) -> bool {
    ldlt_lanes(m) == 0
}

/// [`ldlt`] of one matrix per lane: returns a bit per lane whose matrix has a pivot that is not
/// positive (that lane's factor is then garbage, the others' are not disturbed), 0 when every
/// factor is good. Stops early only when every lane has failed (for `f64`, at the first bad
/// pivot). The operations and their order are the same in every lane as for one `f64`.
///
/// Column by column: `d_j = a_jj - Σ_k L_jk² d_k`, with `L_jk d_k` kept in row j while it is
/// built and scaled to `L_jk` when column j is reached; the rows below get
/// `L_ij d_j = a_ij - Σ_k L_ik d_k L_jk`.
#[inline(always)]
pub(crate) fn ldlt_lanes<S: SquareMut>(m: &mut S) -> u32 {
    let n = m.dim();
    let mut failed = 0;
    for j in 0..n {
        let mut d = m.get(j, j);
        for k in 0..j {
            // (j, k) holds L_jk d_k until it is scaled here
            let ljk_dk = m.get(j, k);
            let ljk = ljk_dk * m.get(k, k);
            d -= ljk * ljk_dk;
            m.set(j, k, ljk);
        }
        failed |= d.not_positive();
        if failed == S::Elem::ALL_LANES {
            return failed;
        }
        m.set(j, j, S::Elem::splat(1.0) / d);
        for i in j + 1..n {
            let mut s = m.get(i, j);
            for k in 0..j {
                s -= m.get(i, k) * m.get(j, k);
            }
            m.set(i, j, s);
        }
    }
    failed
}

/// Solves `L D L^T x = b` in place (`b` becomes `x`) with the factor of [`ldlt`] (or, lane by
/// lane, of [`ldlt_lanes`]).
#[allow(clippy::needless_range_loop)]
#[inline(always)]
pub(crate) fn ldlt_solve<S: Square>(l: &S, b: &mut [S::Elem]) {
    let n = l.dim();
    let b = &mut b[..n];
    // L y = b (unit diagonal)
    for i in 0..n {
        let mut s = b[i];
        for k in 0..i {
            s -= l.get(i, k) * b[k];
        }
        b[i] = s;
    }
    // D z = y
    for i in 0..n {
        b[i] *= l.get(i, i);
    }
    // L^T x = z
    for i in (0..n).rev() {
        let mut s = b[i];
        for k in i + 1..n {
            s -= l.get(k, i) * b[k];
        }
        b[i] = s;
    }
}

/// Solves `H x = b` in place (`b` becomes `x`) for a 4×4 symmetric positive-definite H whose
/// lower triangle is in `m`, by 2×2 blocks, `H = [A Bᵀ; B C]`: with `W = B A⁻¹` and the Schur
/// complement `S = C - W Bᵀ`, `x₂ = S⁻¹ (b₂ - W b₁)` and `x₁ = A⁻¹ (b₁ - Bᵀ x₂)`, each 2×2
/// inverse by its adjugate over its determinant. Two divisions in the chain of dependent
/// operations where [`ldlt_lanes`] has four, one after the other: what an RK4 stage waits for
/// in the planar four-joint kernel. Returns a bit per lane where H is not positive definite
/// (`a₀₀`, `det A`, `s₀₀` or `det S` not positive; that lane's x is then garbage), as
/// [`ldlt_lanes`] does.
#[inline(always)]
pub(crate) fn spd4_solve<S: Square>(m: &S, b: &mut [S::Elem]) -> u32 {
    debug_assert_eq!(m.dim(), 4);
    let at = |i, j| m.get(i, j);
    let (a00, a10, a11) = (at(0, 0), at(1, 0), at(1, 1));
    let (b00, b01, b10, b11) = (at(2, 0), at(2, 1), at(3, 0), at(3, 1));
    let (c00, c10, c11) = (at(2, 2), at(3, 2), at(3, 3));
    let det_a = a00 * a11 - a10 * a10;
    let ia = S::Elem::splat(1.0) / det_a;
    // W = B A⁻¹, A⁻¹ = [a11 -a10; -a10 a00] / det A
    let w00 = (b00 * a11 - b01 * a10) * ia;
    let w01 = (b01 * a00 - b00 * a10) * ia;
    let w10 = (b10 * a11 - b11 * a10) * ia;
    let w11 = (b11 * a00 - b10 * a10) * ia;
    // S = C - W Bᵀ (symmetric), b₂ - W b₁
    let s00 = c00 - (w00 * b00 + w01 * b01);
    let s10 = c10 - (w10 * b00 + w11 * b01);
    let s11 = c11 - (w10 * b10 + w11 * b11);
    let (r0, r1) = (b[0], b[1]);
    let r2 = b[2] - (w00 * r0 + w01 * r1);
    let r3 = b[3] - (w10 * r0 + w11 * r1);
    let det_s = s00 * s11 - s10 * s10;
    let is = S::Elem::splat(1.0) / det_s;
    let x2 = (s11 * r2 - s10 * r3) * is;
    let x3 = (s00 * r3 - s10 * r2) * is;
    // x₁ = A⁻¹ (b₁ - Bᵀ x₂)
    let t0 = r0 - (b00 * x2 + b10 * x3);
    let t1 = r1 - (b01 * x2 + b11 * x3);
    b[0] = (a11 * t0 - a10 * t1) * ia;
    b[1] = (a00 * t1 - a10 * t0) * ia;
    b[2] = x2;
    b[3] = x3;
    a00.not_positive() | det_a.not_positive() | s00.not_positive() | det_s.not_positive()
}

/// [`ldlt`] of the n×n row-major matrix `a` (lower triangle read) into `l` (row-major, lower
/// triangle and diagonal written). The small sizes are dispatched with the size as a constant,
/// so that the loops unroll.
pub(crate) fn ldlt_rows(a: &[f64], l: &mut [f64], n: usize) -> bool {
    for i in 0..n {
        l[i * n..=i * n + i].copy_from_slice(&a[i * n..=i * n + i]);
    }
    let l = &mut l[..n * n];
    match n {
        2 => ldlt(&mut RowMajor::new(l, 2)),
        3 => ldlt(&mut RowMajor::new(l, 3)),
        4 => ldlt(&mut RowMajor::new(l, 4)),
        5 => ldlt(&mut RowMajor::new(l, 5)),
        6 => ldlt(&mut RowMajor::new(l, 6)),
        7 => ldlt(&mut RowMajor::new(l, 7)),
        _ => ldlt(&mut RowMajor::new(l, n)),
    }
}

/// [`ldlt_solve`] with the row-major factor of [`ldlt_rows`].
pub(crate) fn ldlt_solve_rows(l: &[f64], b: &mut [f64], n: usize) {
    match n {
        2 => ldlt_solve(&RowMajor::new(l, 2), b),
        3 => ldlt_solve(&RowMajor::new(l, 3), b),
        4 => ldlt_solve(&RowMajor::new(l, 4), b),
        5 => ldlt_solve(&RowMajor::new(l, 5), b),
        6 => ldlt_solve(&RowMajor::new(l, 6), b),
        7 => ldlt_solve(&RowMajor::new(l, 7), b),
        _ => ldlt_solve(&RowMajor::new(l, n), b),
    }
}

/// The Schur complement of the KKT system with one constraint row,
///
/// ```text
/// [ H  -a^T ] [ q̈ ]   [ τ - h ]
/// [ a   0   ] [ λ ] = [ γ     ]
/// ```
///
/// on the [`ldlt`] factor of H: `y = H^-1 a^T`, `s = a y`, `λ = (γ - a q̈_0) / s`,
/// `q̈ = q̈_0 + y λ`. `qddot` holds the unconstrained `q̈_0 = H^-1 (τ - h)` on entry and q̈ on
/// return; `y` receives H^-1 a^T. Returns λ, or `Err(s)` when s is not positive (a vanishing
/// constraint gradient), leaving `qddot` untouched.
#[inline(always)]
pub(crate) fn schur_complement<S: Square<Elem = f64>>(
    factor: &S,
    a: &[f64],
    y: &mut [f64],
    gamma: f64,
    qddot: &mut [f64],
) -> Result<f64, f64> {
    y.copy_from_slice(a);
    ldlt_solve(factor, y);
    let s: f64 = a.iter().zip(y.iter()).map(|(a, y)| a * y).sum();
    if s.is_nan() || s <= 1e-300 {
        return Err(s);
    }
    let a_qdd0: f64 = a.iter().zip(qddot.iter()).map(|(a, q)| a * q).sum();
    let lambda = (gamma - a_qdd0) / s;
    for (q, y) in qddot.iter_mut().zip(y.iter()) {
        *q += y * lambda;
    }
    Ok(lambda)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A symmetric positive-definite n×n matrix, row-major: M M^T + I with a fixed pattern M.
    fn spd(n: usize) -> Vec<f64> {
        let m = |r: usize, c: usize| ((r * 7 + c * 3) % 5) as f64 * 0.1;
        let mut a = vec![0.0; n * n];
        for i in 0..n {
            for j in 0..n {
                a[i * n + j] =
                    (0..n).map(|k| m(i, k) * m(j, k)).sum::<f64>() + if i == j { 1.0 } else { 0.0 };
            }
        }
        a
    }

    #[test]
    fn solves_a_known_system() {
        // A = [[4, 2, 0.4], [2, 5, 1], [0.4, 1, 3]], x = [1, -2, 0.5]
        let a = [4.0, 2.0, 0.4, 2.0, 5.0, 1.0, 0.4, 1.0, 3.0];
        let x = [1.0, -2.0, 0.5];
        let mut b = [0.0; 3];
        for i in 0..3 {
            b[i] = (0..3).map(|j| a[i * 3 + j] * x[j]).sum();
        }
        let mut l = [0.0; 9];
        assert!(ldlt_rows(&a, &mut l, 3));
        ldlt_solve_rows(&l, &mut b, 3);
        for i in 0..3 {
            assert!((b[i] - x[i]).abs() < 1e-14, "{b:?}");
        }
    }

    #[test]
    fn the_block_solve_of_four_agrees_with_ldlt_and_finds_what_is_not_positive_definite() {
        let mut rng = crate::math::random::Rng::from_state([0x2545_f491_4f6c_dd1d_u64, 1, 2, 3]);
        let mut uniform = move || rng.uniform() - 0.5;
        for case in 0..500 {
            // M Mᵀ + ε I, scaled per row and column: conditions up to ~1e6, like a mass matrix
            // of heavy proximal and light distal links
            let eps = 10f64.powf(-3.0 * (case % 4) as f64 / 2.0);
            let m: Vec<f64> = (0..16).map(|_| uniform()).collect();
            let scale: Vec<f64> = (0..4).map(|_| 10f64.powf(2.0 * uniform())).collect();
            let mut mat = [[0.0; 4]; 4];
            for i in 0..4 {
                for j in 0..=i {
                    let mm: f64 = (0..4).map(|k| m[i * 4 + k] * m[j * 4 + k]).sum();
                    mat[i][j] = scale[i] * scale[j] * (mm + if i == j { eps } else { 0.0 });
                }
            }
            let b: Vec<f64> = (0..4).map(|_| uniform()).collect();
            let mut x = b.clone();
            assert_eq!(spd4_solve(&mat, &mut x), 0, "case {case}");
            // the residual against H itself, relative to |H| |x| (backward stable to round-off)
            for i in 0..4 {
                let hij = |j: usize| if j <= i { mat[i][j] } else { mat[j][i] };
                let r: f64 = (0..4).map(|j| hij(j) * x[j]).sum::<f64>() - b[i];
                let size: f64 = (0..4).map(|j| (hij(j) * x[j]).abs()).sum::<f64>() + b[i].abs();
                assert!(
                    r.abs() <= 1e-12 * size,
                    "case {case}: residual {r:e} of {size:e}"
                );
            }
            let mut l = mat;
            let mut y = b.clone();
            assert!(ldlt(&mut l));
            ldlt_solve(&l, &mut y);
            let norm = y.iter().fold(0.0_f64, |a, v| a.max(v.abs()));
            for i in 0..4 {
                assert!(
                    (x[i] - y[i]).abs() <= 1e-9 * norm,
                    "case {case}: {x:?} vs {y:?}"
                );
            }
        }
        // not positive definite: in the first block, and only in the Schur complement
        let diag = |d: [f64; 4]| {
            let mut mat = [[0.0; 4]; 4];
            for i in 0..4 {
                mat[i][i] = d[i];
            }
            mat
        };
        for d in [
            [-1.0, 1.0, 1.0, 1.0],
            [1.0, 0.0, 1.0, 1.0],
            [1.0, 1.0, -2.0, 1.0],
            [1.0, 1.0, 1.0, f64::NAN],
        ] {
            assert_eq!(spd4_solve(&diag(d), &mut [1.0; 4]), 1, "{d:?}");
        }
        let mut mat = diag([1.0, 1.0, 1.0, 1.0]);
        mat[2][0] = 2.0; // A and C fine, S = C - B A⁻¹ Bᵀ has s₀₀ = -3
        assert_eq!(spd4_solve(&mat, &mut [1.0; 4]), 1);
    }

    #[test]
    fn solves_every_size() {
        // the unrolled (n <= 7) and the general (n = 1, 8, 9, 13) dispatch
        for n in [1usize, 2, 3, 4, 5, 6, 7, 8, 9, 13] {
            let a = spd(n);
            let x: Vec<f64> = (0..n).map(|i| 1.0 - 0.3 * i as f64).collect();
            let mut b: Vec<f64> = (0..n)
                .map(|i| (0..n).map(|j| a[i * n + j] * x[j]).sum())
                .collect();
            let mut l = vec![0.0; n * n];
            assert!(ldlt_rows(&a, &mut l, n));
            ldlt_solve_rows(&l, &mut b, n);
            for i in 0..n {
                assert!((b[i] - x[i]).abs() < 1e-12, "n = {n}: {b:?}");
            }
        }
    }

    /// The fixed-size storage of the fused kernels and the row-major storage of the robot data,
    /// through the size-dispatched and the general path, give the same factor and the same
    /// solution to the bit.
    fn storages_agree<const N: usize>() {
        let a = spd(N);
        let mut fixed = [[0.0; N]; N];
        for i in 0..N {
            for j in 0..=i {
                fixed[i][j] = a[i * N + j];
            }
        }
        let mut rows = vec![0.0; N * N];
        let mut general = a.clone();
        assert!(ldlt(&mut fixed));
        assert!(ldlt_rows(&a, &mut rows, N));
        assert!(ldlt(&mut RowMajor::new(&mut general[..], N)));
        for i in 0..N {
            for j in 0..=i {
                assert_eq!(fixed[i][j].to_bits(), rows[i * N + j].to_bits(), "N = {N}");
                assert_eq!(
                    fixed[i][j].to_bits(),
                    general[i * N + j].to_bits(),
                    "N = {N}"
                );
            }
        }
        let b0: Vec<f64> = (0..N).map(|i| (i as f64 * 0.7).sin()).collect();
        let (mut b1, mut b2, mut b3) = (b0.clone(), b0.clone(), b0.clone());
        ldlt_solve(&fixed, &mut b1);
        ldlt_solve_rows(&rows, &mut b2, N);
        ldlt_solve(&RowMajor::new(&general[..], N), &mut b3);
        for i in 0..N {
            assert_eq!(b1[i].to_bits(), b2[i].to_bits(), "N = {N}");
            assert_eq!(b1[i].to_bits(), b3[i].to_bits(), "N = {N}");
        }
        // and the Schur complement on either
        let av: Vec<f64> = (0..N).map(|i| 0.3 + 0.1 * i as f64).collect();
        let (mut y1, mut y2) = (vec![0.0; N], vec![0.0; N]);
        let (mut q1, mut q2) = (b0.clone(), b0.clone());
        let l1 = schur_complement(&fixed, &av, &mut y1, 0.25, &mut q1).unwrap();
        let l2 =
            schur_complement(&RowMajor::new(&rows[..], N), &av, &mut y2, 0.25, &mut q2).unwrap();
        assert_eq!(l1.to_bits(), l2.to_bits());
        assert!(q1.iter().zip(&q2).all(|(a, b)| a.to_bits() == b.to_bits()));
    }

    #[test]
    fn fixed_and_row_major_storage_agree_to_the_bit() {
        storages_agree::<1>();
        storages_agree::<2>();
        storages_agree::<3>();
        storages_agree::<4>();
        storages_agree::<5>();
        storages_agree::<6>();
        storages_agree::<7>();
        storages_agree::<8>();
        storages_agree::<11>();
    }

    #[test]
    fn schur_complement_meets_the_constraint() {
        // a q̈ = γ after the solve, and H q̈ - a^T λ = τ - h
        let n = 5;
        let a_mat = spd(n);
        let mut l = vec![0.0; n * n];
        assert!(ldlt_rows(&a_mat, &mut l, n));
        let rhs: Vec<f64> = (0..n).map(|i| 0.5 - 0.2 * i as f64).collect();
        let mut qddot = rhs.clone();
        ldlt_solve_rows(&l, &mut qddot, n);
        let a = [0.2, -0.4, 0.1, 0.7, -0.3];
        let mut y = [0.0; 5];
        let gamma = -0.8;
        let lambda =
            schur_complement(&RowMajor::new(&l[..], n), &a, &mut y, gamma, &mut qddot).unwrap();
        let aq: f64 = a.iter().zip(&qddot).map(|(a, q)| a * q).sum();
        assert!((aq - gamma).abs() < 1e-13);
        for i in 0..n {
            let hq: f64 = (0..n).map(|j| a_mat[i * n + j] * qddot[j]).sum();
            assert!((hq - a[i] * lambda - rhs[i]).abs() < 1e-13);
        }
        // a zero gradient is refused
        let mut q = rhs.clone();
        assert!(
            schur_complement(&RowMajor::new(&l[..], n), &[0.0; 5], &mut y, 1.0, &mut q).is_err()
        );
        assert_eq!(q, rhs);
    }

    #[test]
    fn refuses_an_indefinite_matrix() {
        let a = [1.0, 2.0, 2.0, 1.0];
        let mut l = [0.0; 4];
        assert!(!ldlt_rows(&a, &mut l, 2));
        let mut m = [[1.0, 0.0], [2.0, 1.0]];
        assert!(!ldlt(&mut m));
    }
}
