//! The model-based laws against their closed-form lifted formulas on a linear time-varying
//! plant small enough to form densely (two task coordinates plus a force input and output, an
//! interpolating input share F_j, a learning window), through the [`Updater`] as a learner
//! calls it.

use super::{GRADIENT_MARGIN, Gradient, Inverse, NormOptimal, TrialModel};
use crate::learning::lifted::LiftedPlant;
use crate::learning::{LearnUntil, LearningLaw, LearningOptions, Updater};
use nalgebra::{DMatrix, DVector, Vector3};

const DIM: usize = 2;
const POINTS: usize = 24;

/// A pseudo-random stream in [-0.5, 0.5).
fn noise(seed: u64) -> impl FnMut() -> f64 {
    let mut s = seed | 1;
    move || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    }
}

/// A stable LTV plant: 4 states, inputs (v_x, v_y, σ), outputs (Δx_x, Δx_y, Δẋ_x, Δẋ_y, λ).
fn plant() -> LiftedPlant {
    random_plant(4, 7, 0.15, 0.05)
}

/// A random stable LTV plant of `nx` states, 3 inputs and 5 outputs from the seed: A_j with 0.9
/// on its diagonal and off-diagonal entries up to `off`/2, B_j's entries offset by `bias`.
fn random_plant(nx: usize, seed: u64, off: f64, bias: f64) -> LiftedPlant {
    let (nz, ny) = (3, 5);
    let mut r = noise(seed);
    let mut p = LiftedPlant::new(nx, nz, ny, POINTS);
    for j in 0..POINTS - 1 {
        let a: Vec<f64> = (0..nx * nx)
            .map(|i| if i % (nx + 1) == 0 { 0.9 } else { off * r() })
            .collect();
        let b: Vec<f64> = (0..nx * nz).map(|_| 0.3 * r() + bias).collect();
        let f: Vec<f64> = (0..nx * nz).map(|_| 0.1 * r()).collect();
        p.set_step(j, &a, &b, &f);
    }
    for j in 0..POINTS {
        let c: Vec<f64> = (0..ny * nx).map(|_| r()).collect();
        let d: Vec<f64> = (0..ny * nz).map(|_| 0.2 * r()).collect();
        p.set_output(j, &c, &d);
    }
    p
}

/// G_x densely: the Δx rows and the v columns of the learned samples.
fn dense_gx(p: &LiftedPlant, learned: usize) -> DMatrix<f64> {
    let g = p.dense();
    let (nz, ny) = (p.inputs(), p.outputs());
    DMatrix::from_fn(POINTS * DIM, learned * DIM, |row, col| {
        let (j, c) = (row / DIM, row % DIM);
        let (i, d) = (col / DIM, col % DIM);
        g[(j * ny + c, i * nz + d)]
    })
}

fn signals(seed: u64) -> (Vec<Vector3<f64>>, Vec<Vector3<f64>>) {
    let mut r = noise(seed);
    let v = (0..POINTS).map(|_| Vector3::new(r(), r(), 0.0)).collect();
    let e = (0..POINTS)
        .map(|_| Vector3::new(0.01 * r(), 0.01 * r(), 0.0))
        .collect();
    (v, e)
}

fn flat(x: &[Vector3<f64>], n: usize) -> DVector<f64> {
    DVector::from_fn(n * DIM, |i, _| x[i / DIM][i % DIM])
}

/// The update of `law` through the Updater (a continuous controller's grid, with `learn_until`
/// = T at sample 15 when `window`), and the samples it learned.
fn updated(
    law: &dyn LearningLaw,
    window: bool,
) -> (DVector<f64>, usize, DVector<f64>, DVector<f64>) {
    let p = plant();
    let dt = 0.01;
    let options = LearningOptions {
        learn_until: if window {
            LearnUntil::Motion
        } else {
            LearnUntil::End
        },
        ..Default::default()
    };
    let end = 15.0 * dt;
    let mut up = Updater::new(&options, POINTS, dt, 1, false, DIM, end).unwrap();
    let learned = if window { 16 } else { POINTS };
    let (v0, e) = signals(3);
    let mut v = v0.clone();
    let mut sigma = vec![0.0; POINTS];
    let zeros = vec![Vector3::zeros(); POINTS];
    let step = up.update_with_model(
        law,
        None,
        &p,
        &mut v,
        &mut sigma,
        (&e, &zeros),
        &[0.0; POINTS],
    );
    assert!(step.is_some());
    // the samples after the window keep their value
    for k in learned..POINTS {
        assert_eq!(v[k], v0[k], "sample {k}");
    }
    (
        flat(&v, learned) - flat(&v0, learned),
        learned,
        flat(&v0, learned),
        flat(&e, POINTS),
    )
}

#[test]
fn the_models_passes_are_dual() {
    let p = plant();
    let m = TrialModel::new(&p, DIM, 16);
    let mut r = noise(11);
    let x: Vec<f64> = (0..m.inputs()).map(|_| r()).collect();
    let y: Vec<f64> = (0..m.outputs()).map(|_| r()).collect();
    let (mut gx, mut gty) = (vec![0.0; m.outputs()], vec![0.0; m.inputs()]);
    m.forward(&x, &mut gx);
    m.adjoint(&y, &mut gty);
    let lhs: f64 = gx.iter().zip(&y).map(|(a, b)| a * b).sum();
    let rhs: f64 = x.iter().zip(&gty).map(|(a, b)| a * b).sum();
    assert!(
        (lhs - rhs).abs() < 1e-12 * lhs.abs().max(1.0),
        "{lhs} against {rhs}"
    );
    let dense = dense_gx(&p, 16) * DVector::from_column_slice(&x);
    let err = (dense - DVector::from_column_slice(&gx)).norm();
    assert!(err < 1e-12, "{err}");
}

#[test]
fn norm_optimal_is_its_closed_form() {
    let (q, r, s) = ([4.0, 1.0, 0.0], [1e-2, 3e-2, 0.0], [1e-3, 0.0, 0.0]);
    for window in [false, true] {
        let law = NormOptimal { q, r, s };
        let (d, learned, v0, e) = updated(&law, window);
        let g = dense_gx(&plant(), learned);
        let n = learned * DIM;
        let w = |x: &[f64; 3], len: usize| {
            DMatrix::from_fn(len, len, |i, j| if i == j { x[i % DIM] } else { 0.0 })
        };
        let (qm, rm, sm) = (w(&q, POINTS * DIM), w(&r, n), w(&s, n));
        let lhs = g.transpose() * &qm * &g + &rm + &sm;
        let rhs = -(g.transpose() * &qm * &e + &sm * &v0);
        let exact = lhs.lu().solve(&rhs).unwrap();
        let err = (&d - &exact).norm() / exact.norm();
        assert!(err < 1e-10, "window {window}: relative error {err}");
    }
}

#[test]
fn gradient_is_its_closed_form_and_auto_is_half_the_monotone_limit() {
    let q = [2.0, 0.5, 0.0];
    for beta in [Some(3.0), None] {
        let law = Gradient { beta, q };
        let (d, learned, _, e) = updated(&law, false);
        let g = dense_gx(&plant(), learned);
        let qm = DMatrix::from_fn(POINTS * DIM, POINTS * DIM, |i, j| {
            if i == j { q[i % DIM] } else { 0.0 }
        });
        let b = beta.unwrap_or_else(|| {
            let sq = qm.map(f64::sqrt) * &g;
            let top = sq.singular_values().max();
            GRADIENT_MARGIN * 2.0 / (top * top)
        });
        let exact = -(g.transpose() * &qm * &e) * b;
        let err = (&d - &exact).norm() / exact.norm();
        // auto: the Lanczos estimate of the norm, to its tolerance
        let tol = if beta.is_some() { 1e-12 } else { 1e-6 };
        assert!(err < tol, "beta {beta:?}: relative error {err}");
    }
}

#[test]
fn inverse_is_the_tikhonov_inverse() {
    for (beta, alpha) in [(1.0, 0.0), (0.5, 1e-3), (0.8, 0.1)] {
        let law = Inverse {
            beta,
            regularization: alpha,
            iterations: 200,
        };
        let (d, learned, _, e) = updated(&law, true);
        let g = dense_gx(&plant(), learned);
        let n = learned * DIM;
        let lhs = g.transpose() * &g + DMatrix::identity(n, n) * alpha;
        let exact = -lhs.lu().solve(&(g.transpose() * &e)).unwrap() * beta;
        let err = (&d - &exact).norm() / exact.norm();
        assert!(
            err < 1e-9,
            "beta {beta}, alpha {alpha}: relative error {err}"
        );
    }
}

#[test]
fn tikhonovs_inverse_is_the_norm_optimal_step_with_unit_q_and_r_alpha() {
    // (GᵀG + αI)⁻¹Gᵀe minimises ‖e + G d‖² + α‖d‖²: the inverse law at β = 1 solved to
    // convergence by LSQR is the norm-optimal law's Riccati step with q = 1, r = α, s = 0
    for alpha in [1e-3, 0.1] {
        let inverse = Inverse {
            beta: 1.0,
            regularization: alpha,
            iterations: 200,
        };
        let norm_optimal = NormOptimal {
            q: [1.0; 3],
            r: [alpha; 3],
            s: [0.0; 3],
        };
        for window in [false, true] {
            let (by_lsqr, ..) = updated(&inverse, window);
            let (by_sweep, ..) = updated(&norm_optimal, window);
            let err = (&by_lsqr - &by_sweep).norm() / by_sweep.norm();
            assert!(err < 1e-9, "alpha {alpha}, window {window}: {err}");
        }
    }
}

/// ‖Q^½ G‖ of the next trial's model, by power iterations from the last one's top direction:
/// a lower bound within the warm tolerance of the dense norm, after a model that differs.
#[test]
fn the_warm_norm_of_the_next_model_is_its_norm() {
    let q: [f64; 3] = [2.0, 0.5, 0.0];
    let dense_norm = |p: &LiftedPlant| {
        let g = dense_gx(p, POINTS);
        let sq = DMatrix::from_fn(POINTS * DIM, POINTS * DIM, |i, j| {
            if i == j { q[i % DIM].sqrt() } else { 0.0 }
        });
        (sq * g).singular_values().max()
    };
    let first = plant();
    let mut m = TrialModel::new(&first, DIM, POINTS);
    let cold = m.weighted_norm(&q);
    assert!((cold - dense_norm(&first)).abs() < 1e-9 * cold, "{cold}");
    // the next trial's model: every block 3 % off
    let mut next = first.clone();
    let mut r = noise(5);
    for j in 0..POINTS - 1 {
        let scaled = |b: &[f64], r: &mut dyn FnMut() -> f64| -> Vec<f64> {
            b.iter().map(|x| x * (1.0 + 0.06 * r())).collect()
        };
        let (a, b, f) = (
            scaled(first.a_block(j), &mut r),
            scaled(first.b_block(j), &mut r),
            scaled(first.f_block(j), &mut r),
        );
        next.set_step(j, &a, &b, &f);
    }
    m.rebuild(&next, DIM, POINTS);
    let warm = m.weighted_norm(&q);
    let exact = dense_norm(&next);
    assert!(warm <= exact * (1.0 + 1e-12), "{warm} above {exact}");
    assert!((exact - warm) < 1e-4 * exact, "{warm} against {exact}");
    // a model whose norm halves: the warm estimate falls below 0.9 of the last, Lanczos decides
    let mut half = next.clone();
    for j in 0..POINTS {
        let c: Vec<f64> = half.c_block(j).iter().map(|x| 0.5 * x).collect();
        let d: Vec<f64> = half.d_block(j).iter().map(|x| 0.5 * x).collect();
        half.set_output(j, &c, &d);
    }
    m.rebuild(&half, DIM, POINTS);
    let lanczos = m.weighted_norm(&q);
    let exact = dense_norm(&half);
    assert!(
        (exact - lanczos).abs() < 1e-9 * exact,
        "{lanczos} against {exact}"
    );
}

/// The AVX2 passes and sweep are the scalar ones bit for bit (a multiply then an add, the same
/// order), so results do not depend on the machine.
#[cfg(target_arch = "x86_64")]
#[test]
fn the_wide_passes_and_sweep_are_the_scalar_ones_bit_for_bit() {
    use super::model::{Avx2, Plain};
    // 6 states: four lanes and a remainder of two
    let p = random_plant(6, 17, 0.1, 0.0);
    let m = TrialModel::new(&p, DIM, 16);
    let mut r = noise(13);
    let x: Vec<f64> = (0..m.inputs()).map(|_| r()).collect();
    let y: Vec<f64> = (0..m.outputs()).map(|_| r()).collect();
    let (mut a, mut b) = (vec![0.0; m.outputs()], vec![0.0; m.outputs()]);
    m.forward_with(Plain, &x, &mut a);
    let (mut c, mut d) = (vec![0.0; m.inputs()], vec![0.0; m.inputs()]);
    m.adjoint_with(Plain, &y, &mut c);
    let w = ([4.0, 1.0, 0.0], [1e-2, 3e-2, 0.0], [1e-3, 0.0, 0.0]);
    let (mut s1, mut s2) = (vec![0.0; m.inputs()], vec![0.0; m.inputs()]);
    m.sweep_any(Plain, (&w.0, &w.1, &w.2), &y, &x, &mut s1);
    // the code compiled for 6 states and 2 coordinates is the code for any sizes, bit for bit
    let (mut a0, mut c0, mut s0) = (
        vec![0.0; m.outputs()],
        vec![0.0; m.inputs()],
        vec![0.0; m.inputs()],
    );
    m.forward_sized::<0, 0, Plain>(Plain, &x, &mut a0);
    m.adjoint_sized::<0, 0, Plain>(Plain, &y, &mut c0);
    m.sweep::<0, 0, Plain>(Plain, (&w.0, &w.1, &w.2), &y, &x, &mut s0);
    assert_eq!((&a0, &c0, &s0), (&a, &c, &s1));
    let Some(lanes) = Avx2::detect() else {
        return;
    };
    type Weights = ([f64; 3], [f64; 3], [f64; 3]);
    #[target_feature(enable = "avx2")]
    fn wide(
        m: &TrialModel,
        lanes: Avx2,
        (x, y, w): (&[f64], &[f64], &Weights),
        (b, d, s2): (&mut [f64], &mut [f64], &mut [f64]),
    ) {
        m.forward_with(lanes, x, b);
        m.adjoint_with(lanes, y, d);
        m.sweep_any(lanes, (&w.0, &w.1, &w.2), y, x, s2);
    }
    // SAFETY: `lanes` proves the CPU has AVX2.
    unsafe { wide(&m, lanes, (&x, &y, &w), (&mut b, &mut d, &mut s2)) };
    // and called outside code compiled for AVX2, the same
    let mut b2 = vec![0.0; m.outputs()];
    m.forward_with(lanes, &x, &mut b2);
    assert_eq!(b, b2);
    assert_eq!(a, b);
    assert_eq!(c, d);
    assert_eq!(s1, s2);
}
