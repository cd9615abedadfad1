//! Iterative solvers for a linear map known only by how it acts on a vector (and how its
//! transpose does): conjugate gradients for a symmetric positive definite system
//! ([`conjugate_gradient`]), and LSQR for a damped least-squares problem ([`lsqr`], Paige and
//! Saunders 1982). The model-based learning laws solve with them on the lifted trial, whose
//! matrix is never formed.

/// How an iterative solve ended.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Solved {
    /// Iterations taken (each one application of the map; LSQR's one of it and one of its
    /// transpose).
    pub iterations: usize,
    /// The final residual relative to the first: ‖b - A x‖ / ‖b - A x₀‖ for CG, ‖Aᵀ r‖ / ‖Aᵀ b‖
    /// (the normal equations' residual, damping included) for LSQR.
    pub relative_residual: f64,
    /// Whether it reached the tolerance within the iterations allowed.
    pub converged: bool,
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

fn norm(a: &[f64]) -> f64 {
    dot(a, a).sqrt()
}

/// Solves `A x = b` for a symmetric positive definite `A` given by `apply: p ↦ A p`, by
/// conjugate gradients from the `x` given (a warm start; zeros for none). Stops when the
/// residual has fallen to `tol` times its first value, or after `max_iter` iterations.
pub fn conjugate_gradient(
    mut apply: impl FnMut(&[f64], &mut [f64]),
    b: &[f64],
    x: &mut [f64],
    tol: f64,
    max_iter: usize,
) -> Solved {
    let n = b.len();
    let mut r = vec![0.0; n];
    apply(x, &mut r);
    for (ri, bi) in r.iter_mut().zip(b) {
        *ri = bi - *ri;
    }
    let first = norm(&r);
    if first == 0.0 {
        return Solved {
            iterations: 0,
            relative_residual: 0.0,
            converged: true,
        };
    }
    let mut p = r.clone();
    let mut ap = vec![0.0; n];
    let mut rr = dot(&r, &r);
    for it in 1..=max_iter {
        apply(&p, &mut ap);
        let pap = dot(&p, &ap);
        if pap <= 0.0 || !pap.is_finite() {
            // not positive definite, or broken down: the iterate so far
            return Solved {
                iterations: it,
                relative_residual: rr.sqrt() / first,
                converged: false,
            };
        }
        let alpha = rr / pap;
        for i in 0..n {
            x[i] += alpha * p[i];
            r[i] -= alpha * ap[i];
        }
        let next = dot(&r, &r);
        if next.sqrt() <= tol * first {
            return Solved {
                iterations: it,
                relative_residual: next.sqrt() / first,
                converged: true,
            };
        }
        let beta = next / rr;
        rr = next;
        for i in 0..n {
            p[i] = r[i] + beta * p[i];
        }
    }
    Solved {
        iterations: max_iter,
        relative_residual: rr.sqrt() / first,
        converged: false,
    }
}

/// `(c, s, r)` with `c a + s b = r`, `-s a + c b = 0`: a plane rotation (as LSQR's `sym_ortho`).
fn rotation(a: f64, b: f64) -> (f64, f64, f64) {
    let r = a.hypot(b);
    if r == 0.0 {
        (1.0, 0.0, 0.0)
    } else {
        (a / r, b / r, r)
    }
}

/// The `x` (of `n` entries) that minimises `‖A x - b‖² + damp² ‖x‖²`, with `apply: x ↦ A x`
/// and `apply_t: y ↦ Aᵀ y`, by LSQR (Golub-Kahan bidiagonalisation from `b`, Paige and Saunders
/// 1982), from x = 0. Stops when the normal equations' residual ‖Aᵀ(b - A x) - damp² x‖ has
/// fallen to `tol` times ‖Aᵀ b‖, or after `max_iter` iterations: stopped early, LSQR is itself a
/// regularisation (its iterates grow in norm monotonically from 0 towards the solution).
pub fn lsqr(
    n: usize,
    mut apply: impl FnMut(&[f64], &mut [f64]),
    mut apply_t: impl FnMut(&[f64], &mut [f64]),
    b: &[f64],
    damp: f64,
    tol: f64,
    max_iter: usize,
) -> (Vec<f64>, Solved) {
    let m = b.len();
    let mut x = vec![0.0; n];
    let mut u = b.to_vec();
    let mut beta = norm(&u);
    let mut v = vec![0.0; n];
    let mut alpha = 0.0;
    if beta > 0.0 {
        u.iter_mut().for_each(|e| *e /= beta);
        apply_t(&u, &mut v);
        alpha = norm(&v);
    }
    let stopped = |iterations, relative_residual, converged| Solved {
        iterations,
        relative_residual,
        converged,
    };
    let first = alpha * beta;
    if first == 0.0 {
        return (x, stopped(0, 0.0, true));
    }
    v.iter_mut().for_each(|e| *e /= alpha);
    let mut w = v.clone();
    let (mut phibar, mut rhobar) = (beta, alpha);
    let mut av = vec![0.0; m];
    let mut atu = vec![0.0; n];
    let mut residual = 1.0;
    for it in 1..=max_iter {
        // the next bidiagonalisation step: beta u = A v - alpha u, alpha v = Aᵀ u - beta v
        apply(&v, &mut av);
        for (ui, a) in u.iter_mut().zip(&av) {
            *ui = a - alpha * *ui;
        }
        beta = norm(&u);
        if beta > 0.0 {
            u.iter_mut().for_each(|e| *e /= beta);
            apply_t(&u, &mut atu);
            for (vi, a) in v.iter_mut().zip(&atu) {
                *vi = a - beta * *vi;
            }
            alpha = norm(&v);
            if alpha > 0.0 {
                v.iter_mut().for_each(|e| *e /= alpha);
            }
        }
        // the damping eliminated by one rotation, the subdiagonal by another
        let (cs1, _, rhobar1) = rotation(rhobar, damp);
        phibar *= cs1;
        let (cs, sn, rho) = rotation(rhobar1, beta);
        let theta = sn * alpha;
        rhobar = -cs * alpha;
        let phi = cs * phibar;
        phibar *= sn;
        let tau = sn * phi;
        for i in 0..n {
            x[i] += (phi / rho) * w[i];
            w[i] = v[i] - (theta / rho) * w[i];
        }
        residual = alpha * tau.abs() / first;
        if residual <= tol || beta == 0.0 || alpha == 0.0 {
            return (x, stopped(it, residual, true));
        }
    }
    (x, stopped(max_iter, residual, false))
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{DMatrix, DVector};

    /// A fixed, well-mixed m × n matrix.
    fn matrix(m: usize, n: usize) -> DMatrix<f64> {
        DMatrix::from_fn(m, n, |i, j| {
            ((i * 7 + j * 13) as f64 * 0.37).sin() + if i == j { 2.0 } else { 0.0 }
        })
    }

    #[test]
    fn cg_solves_a_positive_definite_system() {
        let a = matrix(30, 20);
        let s = a.transpose() * &a + DMatrix::identity(20, 20) * 0.1;
        let b = DVector::from_fn(20, |i, _| (i as f64).cos());
        let mut x = vec![0.0; 20];
        let out = conjugate_gradient(
            |p, y| y.copy_from_slice((&s * DVector::from_column_slice(p)).as_slice()),
            b.as_slice(),
            &mut x,
            1e-13,
            200,
        );
        assert!(out.converged, "{out:?}");
        let exact = s.clone().lu().solve(&b).unwrap();
        let err = (DVector::from_column_slice(&x) - &exact).norm() / exact.norm();
        assert!(err < 1e-11, "relative error {err}");
    }

    #[test]
    fn lsqr_is_the_damped_least_squares_solution() {
        let a = matrix(40, 25);
        let b = DVector::from_fn(40, |i, _| (0.3 * i as f64).sin());
        for damp in [0.0, 0.05, 1.0] {
            let (x, out) = lsqr(
                25,
                |x, y| y.copy_from_slice((&a * DVector::from_column_slice(x)).as_slice()),
                |y, x| {
                    x.copy_from_slice((a.transpose() * DVector::from_column_slice(y)).as_slice())
                },
                b.as_slice(),
                damp,
                1e-14,
                200,
            );
            assert!(out.converged, "{out:?}");
            let normal = a.transpose() * &a + DMatrix::identity(25, 25) * damp * damp;
            let exact = normal.lu().solve(&(a.transpose() * &b)).unwrap();
            let err = (DVector::from_column_slice(&x) - &exact).norm() / exact.norm();
            assert!(err < 1e-10, "damp {damp}: relative error {err}");
        }
    }
}
