//! Small dense kernels on preallocated row-major buffers (Cholesky factor and solve).

/// Square-root-free Cholesky factorisation `A = L D L^T` of the symmetric positive-definite
/// n×n matrix `a` (row-major, lower triangle read). Writes the unit-lower `L` below the
/// diagonal of `l` (row-major) and `1 / D_jj` on its diagonal, so that solving needs no division.
/// Returns `false` if a pivot is not positive (the matrix is not positive definite).
pub fn cholesky(a: &[f64], l: &mut [f64], n: usize) -> bool {
    // small sizes with the size known at compile time: the loops unroll and bounds checks go
    match n {
        2 => return ldlt_fixed::<2>(a, l),
        3 => return ldlt_fixed::<3>(a, l),
        4 => return ldlt_fixed::<4>(a, l),
        5 => return ldlt_fixed::<5>(a, l),
        6 => return ldlt_fixed::<6>(a, l),
        7 => return ldlt_fixed::<7>(a, l),
        _ => {}
    }
    debug_assert!(a.len() >= n * n && l.len() >= n * n);
    for j in 0..n {
        // d_j = a_jj - Σ_k L_jk² d_k, with L_jk d_k kept in the row while it is built
        let (above, rest) = l.split_at_mut(j * n);
        let (row_j, below) = rest.split_at_mut(n);
        let mut d = a[j * n + j];
        for k in 0..j {
            // row_j[k] holds L_jk d_k until it is scaled below
            let ljk_dk = row_j[k];
            let ljk = ljk_dk * above[k * n + k];
            d -= ljk * ljk_dk;
            row_j[k] = ljk;
        }
        if d <= 0.0 || d.is_nan() {
            return false;
        }
        row_j[j] = 1.0 / d;
        // the rows below get L_ij d_j = a_ij - Σ_k L_ik d_k L_jk, to be scaled when they are reached
        let row_j: &[f64] = row_j;
        for i in j + 1..n {
            let row_i = &mut below[(i - j - 1) * n..(i - j) * n];
            let mut s = a[i * n + j];
            for k in 0..j {
                s -= row_i[k] * row_j[k];
            }
            row_i[j] = s;
        }
    }
    true
}

/// [`cholesky`] for a size fixed at compile time (same storage, same results).
#[inline]
fn ldlt_fixed<const N: usize>(a: &[f64], l: &mut [f64]) -> bool {
    let a = &a[..N * N];
    let l = &mut l[..N * N];
    for j in 0..N {
        let mut d = a[j * N + j];
        for k in 0..j {
            let ljk_dk = l[j * N + k];
            let ljk = ljk_dk * l[k * N + k];
            d -= ljk * ljk_dk;
            l[j * N + k] = ljk;
        }
        if d <= 0.0 || d.is_nan() {
            return false;
        }
        l[j * N + j] = 1.0 / d;
        for i in j + 1..N {
            let mut s = a[i * N + j];
            for k in 0..j {
                s -= l[i * N + k] * l[j * N + k];
            }
            l[i * N + j] = s;
        }
    }
    true
}

/// [`cholesky_solve`] for a size fixed at compile time.
#[inline]
fn ldlt_solve_fixed<const N: usize>(l: &[f64], b: &mut [f64]) {
    let l = &l[..N * N];
    let b = &mut b[..N];
    for i in 0..N {
        let mut s = b[i];
        for k in 0..i {
            s -= l[i * N + k] * b[k];
        }
        b[i] = s;
    }
    for i in 0..N {
        b[i] *= l[i * N + i];
    }
    for i in (0..N).rev() {
        let mut s = b[i];
        for k in i + 1..N {
            s -= l[k * N + i] * b[k];
        }
        b[i] = s;
    }
}

/// Solves `L D L^T x = b` in place (`b` becomes `x`) with the factor from [`cholesky`].
pub fn cholesky_solve(l: &[f64], b: &mut [f64], n: usize) {
    match n {
        2 => return ldlt_solve_fixed::<2>(l, b),
        3 => return ldlt_solve_fixed::<3>(l, b),
        4 => return ldlt_solve_fixed::<4>(l, b),
        5 => return ldlt_solve_fixed::<5>(l, b),
        6 => return ldlt_solve_fixed::<6>(l, b),
        7 => return ldlt_solve_fixed::<7>(l, b),
        _ => {}
    }
    // L y = b (unit diagonal)
    for i in 0..n {
        let row = &l[i * n..i * n + i];
        let s: f64 = row.iter().zip(&b[..i]).map(|(a, x)| a * x).sum();
        b[i] -= s;
    }
    // D z = y
    for i in 0..n {
        b[i] *= l[i * n + i];
    }
    // L^T x = z
    for i in (0..n).rev() {
        let mut s = b[i];
        for k in i + 1..n {
            s -= l[k * n + i] * b[k];
        }
        b[i] = s;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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
        assert!(cholesky(&a, &mut l, 3));
        cholesky_solve(&l, &mut b, 3);
        for i in 0..3 {
            assert!((b[i] - x[i]).abs() < 1e-14, "{b:?}");
        }
    }

    #[test]
    fn fixed_and_general_sizes_agree() {
        // the same SPD matrices through the unrolled (n <= 7) and the general (n = 9) paths
        for n in [2usize, 3, 4, 5, 6, 7, 9] {
            let mut a = vec![0.0; n * n];
            for i in 0..n {
                for j in 0..n {
                    let m = |r: usize, c: usize| {
                        ((r * 7 + c * 3) % 5) as f64 * 0.1 + if r == c { 1.0 } else { 0.0 }
                    };
                    a[i * n + j] = (0..n).map(|k| m(i, k) * m(j, k)).sum();
                }
            }
            let x: Vec<f64> = (0..n).map(|i| 1.0 - 0.3 * i as f64).collect();
            let mut b: Vec<f64> = (0..n)
                .map(|i| (0..n).map(|j| a[i * n + j] * x[j]).sum())
                .collect();
            let mut l = vec![0.0; n * n];
            assert!(cholesky(&a, &mut l, n));
            cholesky_solve(&l, &mut b, n);
            for i in 0..n {
                assert!((b[i] - x[i]).abs() < 1e-12, "n = {n}: {b:?}");
            }
        }
    }

    #[test]
    fn refuses_an_indefinite_matrix() {
        let a = [1.0, 2.0, 2.0, 1.0];
        let mut l = [0.0; 4];
        assert!(!cholesky(&a, &mut l, 2));
    }
}
