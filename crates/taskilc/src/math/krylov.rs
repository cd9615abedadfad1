//! Krylov methods for a linear map known only by how it acts on a vector (and how its
//! transpose does): the largest singular value and its singular vectors by Golub-Kahan-Lanczos
//! bidiagonalisation ([`top_singular`]), the spectral radius by Arnoldi's method
//! ([`arnoldi_radius`]). Both reorthogonalise fully (the vectors are kept), so they are exact
//! for a map of small dimension once the iterations reach it, and deterministic: the start
//! vector is fixed.

use nalgebra::{DMatrix, DVector};

/// Steps between two looks at the bidiagonal's singular values (each costs O(k³)).
const CHECK_EVERY: usize = 8;

/// The largest singular value of a map and its singular vectors: `A right = sigma left`.
#[derive(Clone, Debug, PartialEq)]
pub struct SingularTriplet {
    /// The largest singular value, ‖A‖₂.
    pub sigma: f64,
    /// Its right singular vector (unit, in the map's domain).
    pub right: Vec<f64>,
    /// Its left singular vector (unit, in the map's range).
    pub left: Vec<f64>,
    /// Lanczos iterations taken.
    pub iterations: usize,
    /// Whether the estimate settled to the tolerance (or the space was exhausted) before the
    /// iteration cap.
    pub converged: bool,
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

fn norm(a: &[f64]) -> f64 {
    dot(a, a).sqrt()
}

/// Subtracts from `x` its components along the (orthonormal) `basis`, twice (classical
/// Gram-Schmidt repeated: orthogonal to round-off).
fn orthogonalise(x: &mut [f64], basis: &[Vec<f64>]) {
    for _ in 0..2 {
        for b in basis {
            let c = dot(x, b);
            for (xi, bi) in x.iter_mut().zip(b) {
                *xi -= c * bi;
            }
        }
    }
}

/// A fixed start vector of dimension `n` that no structured map is likely to annihilate: every
/// entry positive, no two alike.
pub fn start_vector(n: usize) -> Vec<f64> {
    let mut x: Vec<f64> = (0..n)
        .map(|i| 1.0 + 0.5 * ((i as f64 * 0.618_033_988_749_895).fract() - 0.5))
        .collect();
    let s = norm(&x).max(f64::MIN_POSITIVE);
    x.iter_mut().for_each(|v| *v /= s);
    x
}

/// ‖A‖₂ of the map `apply: x ↦ A x` (from `n` to `m` entries) with its transpose `apply_t: y ↦ Aᵀ
/// y`, by Golub-Kahan-Lanczos bidiagonalisation with full reorthogonalisation, started from
/// [`start_vector`]: after k steps the largest singular value of the k×(k+1) bidiagonal matrix
/// `U_kᵀ A V_{k+1}` is a lower bound on ‖A‖₂ that rises to it. Stops when it changes by less than
/// `tol` (relative) between two looks (8 steps apart), when the space is exhausted
/// (exact then), or after `max_iter` steps (`converged = false`). Each step costs one `apply` and
/// one `apply_t`.
pub fn top_singular(
    n: usize,
    m: usize,
    mut apply: impl FnMut(&[f64], &mut [f64]),
    mut apply_t: impl FnMut(&[f64], &mut [f64]),
    max_iter: usize,
    tol: f64,
) -> SingularTriplet {
    let cap = max_iter.max(1).min(n.min(m).max(1));
    let mut vs: Vec<Vec<f64>> = vec![start_vector(n)];
    let mut us: Vec<Vec<f64>> = Vec::new();
    let (mut alpha, mut beta): (Vec<f64>, Vec<f64>) = (Vec::new(), Vec::new());
    let mut u = vec![0.0; m];
    let mut v = vec![0.0; n];
    let (mut previous, mut iterations, mut scale) = (None, 0, 0.0_f64);
    let mut converged = false;
    let mut best = (0.0, DVector::zeros(1), DVector::zeros(1));
    for k in 0..cap {
        // u_k = A v_k - beta_{k-1} u_{k-1}, orthogonalised against every earlier u
        apply(&vs[k], &mut u);
        orthogonalise(&mut u, &us);
        let a = norm(&u);
        alpha.push(a);
        if a > 0.0 {
            u.iter_mut().for_each(|x| *x /= a);
        }
        us.push(u.clone());
        // v_{k+1} = A^T u_k - alpha_k v_k, orthogonalised against every earlier v
        apply_t(&us[k], &mut v);
        orthogonalise(&mut v, &vs);
        let b = norm(&v);
        if b > 0.0 {
            v.iter_mut().for_each(|x| *x /= b);
        }
        vs.push(v.clone());
        beta.push(b);
        scale = scale.max(a).max(b);
        let size = k + 1;
        let exhausted = b <= 1e-14 * scale || a == 0.0;
        let last = exhausted || size == n.min(m) || size == cap;
        if size % CHECK_EVERY != 0 && !last {
            continue;
        }
        // the (k + 1) x (k + 2) upper bidiagonal U_kᵀ A V_{k+1} of the steps so far
        let mut bd = DMatrix::zeros(size, size + 1);
        for i in 0..size {
            bd[(i, i)] = alpha[i];
            bd[(i, i + 1)] = beta[i];
        }
        let svd = bd.svd(true, true);
        let (i_max, s_max) =
            svd.singular_values
                .iter()
                .enumerate()
                .fold(
                    (0, -1.0),
                    |acc, (i, &s)| if s > acc.1 { (i, s) } else { acc },
                );
        let left = svd
            .u
            .as_ref()
            .expect("asked for")
            .column(i_max)
            .into_owned();
        let right = svd.v_t.as_ref().expect("asked for").row(i_max).transpose();
        best = (s_max, left, right);
        iterations = size;
        if previous.is_some_and(|p: f64| (s_max - p).abs() <= tol * s_max) {
            converged = true;
        }
        previous = Some(s_max);
        if exhausted || size == n.min(m) {
            converged = true;
        }
        if converged || last {
            break;
        }
    }
    let (sigma, yl, yr) = best;
    let mut right = vec![0.0; n];
    for (i, c) in yr.iter().enumerate() {
        for (r, x) in right.iter_mut().zip(&vs[i]) {
            *r += c * x;
        }
    }
    let mut left = vec![0.0; m];
    for (i, c) in yl.iter().enumerate() {
        for (l, x) in left.iter_mut().zip(&us[i]) {
            *l += c * x;
        }
    }
    SingularTriplet {
        sigma,
        right,
        left,
        iterations,
        converged,
    }
}

/// The largest modulus among the Ritz values of `k` steps of Arnoldi's method on the square map
/// `apply` of dimension `n`, from [`start_vector`]: an estimate of the spectral radius from
/// below (exact once k reaches n, or the Krylov space closes earlier). Returns the estimate and
/// the steps taken.
pub fn arnoldi_radius(
    n: usize,
    mut apply: impl FnMut(&[f64], &mut [f64]),
    k: usize,
) -> (f64, usize) {
    let k = k.max(1).min(n.max(1));
    let mut qs: Vec<Vec<f64>> = vec![start_vector(n)];
    let mut h = DMatrix::<f64>::zeros(k + 1, k);
    let mut w = vec![0.0; n];
    let mut steps = 0;
    for j in 0..k {
        apply(&qs[j], &mut w);
        // modified Gram-Schmidt, twice
        for _ in 0..2 {
            for (i, q) in qs.iter().enumerate() {
                let c = dot(&w, q);
                h[(i, j)] += c;
                for (wi, qi) in w.iter_mut().zip(q) {
                    *wi -= c * qi;
                }
            }
        }
        steps = j + 1;
        let b = norm(&w);
        h[(j + 1, j)] = b;
        let scale = h.view((0, 0), (j + 1, j + 1)).norm().max(f64::MIN_POSITIVE);
        if b <= 1e-13 * scale || j + 1 == k {
            break;
        }
        qs.push(w.iter().map(|x| x / b).collect());
    }
    let hk = h.view((0, 0), (steps, steps)).into_owned();
    let radius = hk
        .complex_eigenvalues()
        .iter()
        .fold(0.0_f64, |m, z| m.max(z.norm()));
    (radius, steps)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn matrix(m: usize, n: usize, seed: u64) -> DMatrix<f64> {
        let mut s = seed;
        DMatrix::from_fn(m, n, |_, _| {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((s >> 11) as f64 / (1u64 << 53) as f64) - 0.5
        })
    }

    #[test]
    fn the_top_singular_value_is_the_dense_one() {
        for (m, n) in [(7, 7), (12, 5), (5, 12), (40, 40)] {
            let a = matrix(m, n, (m * 31 + n) as u64);
            let dense = a.clone().svd(false, false).singular_values.max();
            let t = top_singular(
                n,
                m,
                |x, y| y.copy_from_slice((&a * DVector::from_column_slice(x)).as_slice()),
                |y, x| {
                    x.copy_from_slice((a.transpose() * DVector::from_column_slice(y)).as_slice())
                },
                100,
                1e-14,
            );
            assert!(t.converged);
            assert!(
                (t.sigma - dense).abs() < 1e-12 * dense,
                "{m}x{n}: {} against {dense}",
                t.sigma
            );
            // A v = sigma u
            let av = &a * DVector::from_column_slice(&t.right);
            let r = (av - DVector::from_column_slice(&t.left) * t.sigma).norm();
            assert!(r < 1e-9 * dense, "{m}x{n}: residual {r}");
        }
    }

    #[test]
    fn arnoldi_finds_the_spectral_radius_of_a_small_map() {
        for n in [3, 10, 30] {
            let a = matrix(n, n, n as u64);
            let dense = a
                .complex_eigenvalues()
                .iter()
                .fold(0.0_f64, |m, z| m.max(z.norm()));
            let (r, steps) = arnoldi_radius(
                n,
                |x, y| y.copy_from_slice((&a * DVector::from_column_slice(x)).as_slice()),
                n,
            );
            assert!(steps <= n);
            assert!(
                (r - dense).abs() < 1e-9 * dense,
                "n {n}: {r} against {dense}"
            );
        }
    }
}
