//! The lifted map against dense computations: a mass-spring-damper under P- and D-type
//! learning, whose lifted matrices are small enough to form by hand from its Markov
//! parameters; the passes against each other (⟨G x, y⟩ = ⟨x, Gᵀ y⟩) and the law's transpose
//! against its forward map.

use super::LiftedPlant;
use super::law::{LawMap, LawMapError};
use super::map::{Criterion, RadiusMethod, TrialMap, largest_gain};
use crate::learning::{
    DType, ForceLearning, LearnUntil, LearningLaw, LearningOptions, PiType, QFilter, Updater,
};
use nalgebra::{DMatrix, Matrix2, Vector2, Vector3};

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

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// The mass-spring-damper m ÿ + c ẏ + k y = u, sampled every h with the input held (zero-order
/// hold, exact: A = e^{A_c h}, B = ∫ e^{A_c τ} dτ b), outputs (y, ẏ) measured as errors from
/// a desired motion (which shifts y, not G).
struct Msd {
    a: Matrix2<f64>,
    b: Vector2<f64>,
}

impl Msd {
    fn new(m: f64, c: f64, k: f64, h: f64) -> Self {
        let ac = Matrix2::new(0.0, 1.0, -k / m, -c / m);
        // e^{A h} and ∫ e^{A τ} dτ by a long Taylor series (|A h| is small)
        let (mut term, mut exp, mut int) = (
            Matrix2::identity(),
            Matrix2::identity(),
            Matrix2::identity() * h,
        );
        let mut term_int = Matrix2::identity() * h;
        for n in 1..40 {
            term = term * ac * (h / n as f64);
            exp += term;
            term_int = term_int * ac * (h / (n + 1) as f64);
            int += term_int;
        }
        Self {
            a: exp,
            b: int * Vector2::new(0.0, 1.0 / m),
        }
    }

    fn plant(&self, points: usize) -> LiftedPlant {
        let mut p = LiftedPlant::new(2, 1, 2, points);
        let a = [
            self.a[(0, 0)],
            self.a[(0, 1)],
            self.a[(1, 0)],
            self.a[(1, 1)],
        ];
        for j in 0..points - 1 {
            p.set_step(j, &a, &[self.b[0], self.b[1]], &[0.0, 0.0]);
        }
        for j in 0..points {
            p.set_output(j, &[1.0, 0.0, 0.0, 1.0], &[0.0, 0.0]);
        }
        p
    }

    /// G densely from the Markov parameters: block (r, i) = C A^{r-i-1} B for r > i.
    fn dense(&self, points: usize) -> DMatrix<f64> {
        let mut g = DMatrix::zeros(2 * points, points);
        for i in 0..points {
            let mut x = self.b;
            for r in i + 1..points {
                g[(2 * r, i)] = x[0];
                g[(2 * r + 1, i)] = x[1];
                x = self.a * x;
            }
        }
        g
    }
}

fn updater(options: LearningOptions, points: usize, digital: bool, dim: usize) -> Updater {
    Updater::new(&options, points, 1e-2, 1, digital, dim, 1.0).unwrap()
}

#[test]
fn the_mass_spring_damper_under_p_and_d_learning_equals_its_dense_map() {
    let points = 40;
    let msd = Msd::new(1.5, 2.0, 30.0, 1e-2);
    let plant = msd.plant(points);
    let g = msd.dense(points);
    assert!(
        (plant.dense() - &g).abs().max() < 1e-15,
        "the forward pass is G"
    );
    // P-type: v' = v - Ψ Δx; D-type: v' = v - Φ Δẋ; both read the next sample (held input)
    let up = updater(LearningOptions::default(), points, true, 1);
    let laws: [(&dyn LearningLaw, [f64; 2]); 2] = [
        (
            &PiType {
                phi: 0.0,
                psi: 400.0,
            },
            [400.0, 0.0],
        ),
        (&DType { phi: 60.0 }, [0.0, 60.0]),
    ];
    for (law, [psi, phi]) in laws {
        let map = LawMap::new(&up, law, None, false).unwrap();
        // dense E = I - L S G on the samples that learn (all but the last): L reads (Δx, Δẋ) of
        // the next sample
        let n = points - 1;
        let mut e = DMatrix::<f64>::identity(n, n);
        for j in 0..n {
            for i in 0..n {
                e[(j, i)] -= psi * g[(2 * (j + 1), i)] + phi * g[(2 * (j + 1) + 1, i)];
            }
        }
        let tm = TrialMap::new(&plant, &map);
        assert!((tm.dense() - &e).abs().max() < 1e-12, "{}: E", law.name());
        // E is triangular: its eigenvalues are its diagonal (a dense eigensolver is no judge
        // here: E is far from normal, and its repeated eigenvalues move by ε^(1/n) under
        // round-off ε, 0.987 coming out as 0.997 for this one)
        let rho_dense = (0..n).fold(0.0_f64, |m, i| m.max(e[(i, i)].abs()));
        let (rho, method) = tm.spectral_radius();
        assert!(matches!(method, RadiusMethod::DiagonalBlocks { .. }));
        assert!(
            (rho - rho_dense).abs() < 1e-10,
            "{}: ρ {rho} against {rho_dense}",
            law.name()
        );
        let norm_dense = e.clone().svd(false, false).singular_values.max();
        let t = tm.norm();
        assert!(t.converged, "{}", law.name());
        assert!(
            (t.sigma - norm_dense).abs() < 1e-10,
            "{}: ‖E‖ {} against {norm_dense}",
            law.name(),
            t.sigma
        );
    }
    // the D-type boundary: E's diagonal is 1 - Φ g with g = (C B)_ẏ = B[1], so ρ < 1 for
    // 0 < Φ < 2 / B[1]
    let d = LawMap::new(&up, &DType { phi: 1.0 }, None, false).unwrap();
    let at = |phi: f64| d.with_velocity_gain_scaled(phi);
    let asym = largest_gain(&plant, at, Criterion::Asymptotic, 1.0, 1e9, 1e-13).unwrap();
    let exact = 2.0 / msd.b[1];
    assert!(
        (asym - exact).abs() < 1e-10 * exact,
        "{asym} against {exact}"
    );
    // and the monotone one against the dense norm's bisection
    let mono = largest_gain(&plant, at, Criterion::Monotone, 1.0, 1e9, 1e-12).unwrap();
    let dense_norm = |phi: f64| {
        let n = points - 1;
        let mut e = DMatrix::<f64>::identity(n, n);
        for j in 0..n {
            for i in 0..n {
                e[(j, i)] -= phi * g[(2 * (j + 1) + 1, i)];
            }
        }
        e.svd(false, false).singular_values.max()
    };
    assert!(dense_norm(mono * (1.0 - 1e-9)) < 1.0 && dense_norm(mono * (1.0 + 1e-9)) >= 1.0);
}

/// A plant with random blocks (F ≠ 0: an interpolated input) of `nx`, `nz`, `ny`.
fn random_plant(nx: usize, nz: usize, ny: usize, points: usize, seed: u64) -> LiftedPlant {
    let mut r = noise(seed);
    let mut p = LiftedPlant::new(nx, nz, ny, points);
    for j in 0..points - 1 {
        let a: Vec<f64> = (0..nx * nx)
            .map(|i| if i % (nx + 1) == 0 { 0.9 } else { 0.1 * r() })
            .collect();
        let b: Vec<f64> = (0..nx * nz).map(|_| r()).collect();
        let f: Vec<f64> = (0..nx * nz).map(|_| r()).collect();
        p.set_step(j, &a, &b, &f);
    }
    for j in 0..points {
        let c: Vec<f64> = (0..ny * nx).map(|_| r()).collect();
        let d: Vec<f64> = (0..ny * nz).map(|_| r()).collect();
        p.set_output(j, &c, &d);
    }
    p
}

#[test]
fn the_forward_and_adjoint_passes_are_transposes() {
    let p = random_plant(8, 3, 7, 200, 7);
    let mut r = noise(11);
    let x: Vec<f64> = (0..200 * 3).map(|_| r()).collect();
    let w: Vec<f64> = (0..200 * 7).map(|_| r()).collect();
    let (mut gx, mut gtw) = (vec![0.0; w.len()], vec![0.0; x.len()]);
    p.forward(&x, &mut gx);
    p.adjoint(&w, &mut gtw);
    let (lhs, rhs) = (dot(&gx, &w), dot(&x, &gtw));
    let scale = (dot(&gx, &gx) * dot(&w, &w)).sqrt();
    assert!((lhs - rhs).abs() < 1e-13 * scale, "{lhs} against {rhs}");
    // and the dense G of a short one is lower block-triangular with the blocks of blocks_at
    let p = random_plant(4, 2, 5, 12, 3);
    let g = p.dense();
    for j in 0..12 {
        for i in j + 1..12 {
            assert!(g.view((5 * j, 2 * i), (5, 2)).abs().max() == 0.0, "causal");
        }
        let (gjj, gnext) = p.blocks_at(j);
        assert!((g.view((5 * j, 2 * j), (5, 2)) - gjj).abs().max() < 1e-14);
        if let Some(gn) = gnext {
            assert!((g.view((5 * (j + 1), 2 * j), (5, 2)) - gn).abs().max() < 1e-14);
        }
    }
}

#[test]
fn the_law_map_is_the_updater_and_its_transpose_is_exact() {
    let points = 300;
    let cases = [
        ("plain", LearningOptions::default(), false),
        (
            "filtered, forgetting, window",
            LearningOptions {
                q_filter: Some(QFilter {
                    order: 3,
                    cutoff_hz: 8.0,
                }),
                forgetting: 0.05,
                learn_until: LearnUntil::Motion,
            },
            false,
        ),
        (
            "digital",
            LearningOptions {
                forgetting: 0.1,
                ..Default::default()
            },
            true,
        ),
    ];
    let force = ForceLearning {
        lambda_d: 1.5,
        gain: 0.7,
    };
    for (name, options, digital) in cases {
        let up = Updater::new(&options, points, 1e-2, 1, digital, 3, 1.5).unwrap();
        let law = PiType { phi: 6.0, psi: 2.5 };
        let map = LawMap::new(&up, &law, Some(&force), true).unwrap();
        let (nz, ny) = (map.inputs(), map.outputs());
        assert_eq!((nz, ny), (4, 7));
        let mut r = noise(5);
        let z: Vec<f64> = (0..points * nz).map(|_| r()).collect();
        let y: Vec<f64> = (0..points * ny).map(|_| r()).collect();
        let w: Vec<f64> = (0..points * nz).map(|_| r()).collect();
        let mut uz = vec![0.0; z.len()];
        map.apply(&z, &y, &mut uz);
        let (mut zbar, mut ybar) = (vec![0.0; z.len()], vec![0.0; y.len()]);
        map.transpose(&w, &mut zbar, &mut ybar);
        let (lhs, rhs) = (dot(&uz, &w), dot(&z, &zbar) + dot(&y, &ybar));
        assert!(
            (lhs - rhs).abs() < 1e-12 * lhs.abs().max(1.0),
            "{name}: {lhs} against {rhs}"
        );
        // the forward map is the updater's own action (λ_d is the offset it leaves out)
        let mut theirs = map.through_updater(
            &up,
            &law,
            Some(&ForceLearning {
                lambda_d: 0.0,
                ..force
            }),
            &z,
            &y,
        );
        for (a, b) in theirs.iter_mut().zip(&uz) {
            *a -= b;
        }
        assert!(theirs.iter().all(|d| d.abs() < 1e-12), "{name}");
    }
}

/// v' = v - Φ (Δẋ)³: not linear.
#[derive(Debug)]
struct Cubic;

impl LearningLaw for Cubic {
    fn name(&self) -> &'static str {
        "cubic"
    }
    fn phi(&self) -> f64 {
        1.0
    }
    fn update(&self, v: &mut [Vector3<f64>], _dx: &[Vector3<f64>], dx_dot: &[Vector3<f64>]) {
        for (v, e) in v.iter_mut().zip(dx_dot) {
            *v -= e.map(|x| x * x * x);
        }
    }
}

/// v'_j = v_j - Δẋ_{j+1}: linear, but reads a later sample.
#[derive(Debug)]
struct Ahead;

impl LearningLaw for Ahead {
    fn name(&self) -> &'static str {
        "ahead"
    }
    fn phi(&self) -> f64 {
        1.0
    }
    fn update(&self, v: &mut [Vector3<f64>], _dx: &[Vector3<f64>], dx_dot: &[Vector3<f64>]) {
        for j in 0..v.len() {
            v[j] -= dx_dot[(j + 1).min(v.len() - 1)];
        }
    }
}

#[test]
fn a_law_that_is_not_linear_and_local_is_refused() {
    let up = updater(LearningOptions::default(), 50, false, 2);
    for law in [&Cubic as &dyn LearningLaw, &Ahead] {
        let err = LawMap::new(&up, law, None, false).unwrap_err();
        assert!(
            matches!(err, LawMapError::NotLinear { .. }),
            "{}: {err}",
            law.name()
        );
    }
    let short = updater(LearningOptions::default(), 1, false, 2);
    assert!(matches!(
        LawMap::new(&short, &DType { phi: 1.0 }, None, false),
        Err(LawMapError::TooShort { points: 1 })
    ));
}

#[test]
fn a_filtered_map_takes_arnoldi_and_agrees_with_its_dense_eigenvalues() {
    let points = 60;
    let msd = Msd::new(1.0, 3.0, 20.0, 1e-2);
    let plant = msd.plant(points);
    let options = LearningOptions {
        q_filter: Some(QFilter {
            order: 2,
            cutoff_hz: 10.0,
        }),
        ..Default::default()
    };
    let up = updater(options, points, true, 1);
    let map = LawMap::new(&up, &DType { phi: 50.0 }, None, false).unwrap();
    let tm = TrialMap::new(&plant, &map);
    let (rho, method) = tm.spectral_radius();
    assert!(matches!(method, RadiusMethod::Arnoldi { .. }));
    let dense = tm.dense();
    let rho_dense = dense
        .complex_eigenvalues()
        .iter()
        .fold(0.0_f64, |m, z| m.max(z.norm()));
    assert!(
        (rho - rho_dense).abs() < 1e-8 * rho_dense,
        "{rho} against {rho_dense}"
    );
    let norm_dense = dense.svd(false, false).singular_values.max();
    assert!((tm.norm().sigma - norm_dense).abs() < 1e-10);
}
