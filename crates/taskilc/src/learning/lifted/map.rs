//! The trial-to-trial map `E = U_z + U_y G` of a learning law on a lifted plant, on the inputs
//! that learn, with the numbers that decide convergence: its spectral radius (asymptotic
//! convergence) and its 2-norm (monotone convergence of the learned input's distance to its
//! fixed point, in ℓ2 over the trial).

use crate::learning::lifted::LiftedPlant;
use crate::learning::lifted::law::LawMap;
use crate::math::krylov::{self, SingularTriplet};
use nalgebra::DMatrix;

/// How a spectral radius was found.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum RadiusMethod {
    /// Exactly, from E's diagonal blocks: E is causal (lower block-triangular), so its
    /// eigenvalues are theirs. The sample whose block has the largest one.
    DiagonalBlocks {
        /// The controller sample of the largest eigenvalue.
        sample: usize,
    },
    /// An estimate from below by Arnoldi's method (E mixes samples: a Q-filter).
    Arnoldi {
        /// Arnoldi steps.
        steps: usize,
    },
}

/// E on the lifted signals of a trial: a plant and a law of the same shape.
#[derive(Clone, Copy, Debug)]
pub struct TrialMap<'a> {
    plant: &'a LiftedPlant,
    law: &'a LawMap,
}

/// Iteration cap of the norm's Lanczos iteration, and its tolerance.
const NORM_STEPS: usize = 300;
const NORM_TOL: f64 = 1e-10;
/// The same in a boundary's bisection, which needs only the side of 1.
const SEARCH_NORM_STEPS: usize = 120;
/// Halvings below the given gain a boundary search tries before it gives up.
const SEARCH_HALVINGS: usize = 12;

impl<'a> TrialMap<'a> {
    /// The map of `law` on `plant`.
    ///
    /// # Panics
    ///
    /// When their samples, inputs or outputs differ.
    pub fn new(plant: &'a LiftedPlant, law: &'a LawMap) -> Self {
        assert!(
            plant.points() == law.points()
                && plant.inputs() == law.inputs()
                && plant.outputs() == law.outputs(),
            "the law's lifted signals are not the plant's"
        );
        Self { plant, law }
    }

    /// The input coordinates that learn (sample-major indices): the law's
    /// ([`LawMap::is_active`]), less v at the first sample when its update reads the error
    /// there and no input changes that error (a trial starts from the same state: a
    /// continuous controller's Δx(0) and Δx-dot(0)). Such a coordinate's deviation from the
    /// fixed point neither grows nor decays (E is the identity on it) and only shifts the
    /// fixed point of the rest: it is left out, as the samples a learning window freezes are.
    pub fn active(&self) -> Vec<usize> {
        let start_fixed = !self.law.is_filtered()
            && self.law.lead() == 0
            && self.plant.output_ignores_input(0, 2 * self.law.dim());
        let dim = self.law.dim();
        (0..self.plant.points() * self.plant.inputs())
            .filter(|&i| self.law.is_active(i) && !(start_fixed && i < dim))
            .collect()
    }

    /// `out = E z` on the full input (every coordinate).
    pub fn apply_full(&self, z: &[f64], out: &mut [f64]) {
        let mut y = vec![0.0; self.plant.points() * self.plant.outputs()];
        self.plant.forward(z, &mut y);
        self.law.apply(z, &y, out);
    }

    /// `out = Eᵀ r` on the full input.
    pub fn apply_t_full(&self, r: &[f64], out: &mut [f64]) {
        let mut ybar = vec![0.0; self.plant.points() * self.plant.outputs()];
        self.law.transpose(r, out, &mut ybar);
        let mut g = vec![0.0; out.len()];
        self.plant.adjoint(&ybar, &mut g);
        out.iter_mut().zip(&g).for_each(|(o, x)| *o += x);
    }

    /// Whether E is lower block-triangular: no filter, and with the one-sample lead an input
    /// that first acts after its sample.
    pub fn is_causal(&self) -> bool {
        !self.law.is_filtered() && (self.law.lead() == 0 || self.plant.holds_input())
    }

    /// E's spectral radius on the inputs that learn: from the diagonal blocks when E is
    /// causal, else by Arnoldi's method.
    pub fn spectral_radius(&self) -> (f64, RadiusMethod) {
        if self.is_causal() {
            let nz = self.plant.inputs();
            let mut active = vec![false; self.plant.points() * nz];
            for i in self.active() {
                active[i] = true;
            }
            let mut worst = (0.0, 0);
            for j in 0..self.plant.points() {
                let keep: Vec<usize> = (0..nz).filter(|&c| active[j * nz + c]).collect();
                if keep.is_empty() {
                    continue;
                }
                let (g_jj, g_next) = self.plant.blocks_at(j);
                let e = self.law.diagonal_block(j, &g_jj, g_next.as_ref());
                let sub = DMatrix::from_fn(keep.len(), keep.len(), |r, c| e[(keep[r], keep[c])]);
                let rho = sub
                    .complex_eigenvalues()
                    .iter()
                    .fold(0.0_f64, |m, z| m.max(z.norm()));
                // NaN ranks above everything: a broken block is not hidden
                if rho.is_nan() || rho > worst.0 {
                    worst = (rho, j);
                }
            }
            (worst.0, RadiusMethod::DiagonalBlocks { sample: worst.1 })
        } else {
            let active = self.active();
            let (rho, steps) =
                krylov::arnoldi_radius(active.len(), |x, y| self.apply_active(&active, x, y), 120);
            (rho, RadiusMethod::Arnoldi { steps })
        }
    }

    fn apply_active(&self, active: &[usize], x: &[f64], y: &mut [f64]) {
        let n = self.plant.points() * self.plant.inputs();
        let mut z = vec![0.0; n];
        for (&i, &v) in active.iter().zip(x) {
            z[i] = v;
        }
        let mut out = vec![0.0; n];
        self.apply_full(&z, &mut out);
        for (yi, &i) in y.iter_mut().zip(active) {
            *yi = out[i];
        }
    }

    fn apply_t_active(&self, active: &[usize], x: &[f64], y: &mut [f64]) {
        let n = self.plant.points() * self.plant.inputs();
        let mut r = vec![0.0; n];
        for (&i, &v) in active.iter().zip(x) {
            r[i] = v;
        }
        let mut out = vec![0.0; n];
        self.apply_t_full(&r, &mut out);
        for (yi, &i) in y.iter_mut().zip(active) {
            *yi = out[i];
        }
    }

    /// ‖E‖₂ on the inputs that learn, with its singular vectors spread back onto every input
    /// coordinate (zero where nothing learns): the right one is the input deviation E stretches
    /// most, the left one where it lands.
    pub fn norm(&self) -> SingularTriplet {
        self.norm_with(NORM_STEPS)
    }

    /// [`norm`](Self::norm) with at most `steps` Lanczos steps.
    pub fn norm_with(&self, steps: usize) -> SingularTriplet {
        let active = self.active();
        let n = active.len();
        let mut t = krylov::top_singular(
            n,
            n,
            |x, y| self.apply_active(&active, x, y),
            |x, y| self.apply_t_active(&active, x, y),
            steps,
            NORM_TOL,
        );
        let full = self.plant.points() * self.plant.inputs();
        let spread = |v: &[f64]| {
            let mut out = vec![0.0; full];
            for (&i, &x) in active.iter().zip(v) {
                out[i] = x;
            }
            out
        };
        t.right = spread(&t.right);
        t.left = spread(&t.left);
        t
    }

    /// E on the inputs that learn as a dense matrix: for short trials and tests only.
    pub fn dense(&self) -> DMatrix<f64> {
        let active = self.active();
        let n = active.len();
        let mut e = DMatrix::zeros(n, n);
        let mut x = vec![0.0; n];
        let mut y = vec![0.0; n];
        for c in 0..n {
            x.fill(0.0);
            x[c] = 1.0;
            self.apply_active(&active, &x, &mut y);
            e.column_mut(c).copy_from_slice(&y);
        }
        e
    }
}

/// Which convergence a gain boundary keeps.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Criterion {
    /// Spectral radius below 1.
    Asymptotic,
    /// 2-norm below 1.
    Monotone,
}

/// Whether `criterion` holds for `law` on `plant`: ρ(E) < 1, or ‖E‖₂ < 1 with the Lanczos
/// estimate settled (an estimate from below that has not settled proves nothing below 1).
pub fn criterion_holds(plant: &LiftedPlant, law: &LawMap, criterion: Criterion) -> bool {
    let map = TrialMap::new(plant, law);
    match criterion {
        Criterion::Asymptotic => map.spectral_radius().0 < 1.0,
        Criterion::Monotone => {
            let t = map.norm_with(SEARCH_NORM_STEPS);
            t.converged && t.sigma < 1.0
        }
    }
}

/// The largest gain g (from `law_at(g)`) at which `criterion` holds: from `from`, or the first
/// gain halving it finds where it holds (`None` after 12 halvings), by doubling to a failing
/// gain, then bisection to a relative width of `rel_tol`. A boundary beyond `cap` returns
/// `cap`: the criterion holds there. (For E affine in g the set where ‖E‖ < 1 is an interval,
/// ‖·‖ being convex; the radius's need not be, and the search finds the end of the interval
/// that holds the first gain found.)
pub fn largest_gain(
    plant: &LiftedPlant,
    law_at: impl Fn(f64) -> LawMap,
    criterion: Criterion,
    from: f64,
    cap: f64,
    rel_tol: f64,
) -> Option<f64> {
    let holds = |g: f64| criterion_holds(plant, &law_at(g), criterion);
    if !(from > 0.0 && from.is_finite()) {
        return None;
    }
    // a gain where it holds: `from`, or by halving below it
    let mut lo = from;
    let mut tries = 0;
    while !holds(lo) {
        lo *= 0.5;
        tries += 1;
        if tries > SEARCH_HALVINGS {
            return None;
        }
    }
    let mut hi = 2.0 * lo;
    while holds(hi) {
        lo = hi;
        hi *= 2.0;
        if hi > cap {
            return Some(cap);
        }
    }
    while hi - lo > rel_tol * lo {
        let mid = 0.5 * (lo + hi);
        if holds(mid) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Some(lo)
}
