//! The one RK4 driver: a classical fourth-order Runge-Kutta step of the second-order system
//! q-ddot = f(t, q, q-dot), with the evaluation of f a hook of the caller's.
//!
//! The step is split where the controller acts, as MuJoCo's `mj_step1` / `mj_step2` split
//! theirs: the caller evaluates the closed loop at the start state itself (the sample, whose
//! torque and task signals it records; or, in an imperfect world, the controller's reading and
//! the plant under its held torque) into [`Rk4::first`], then [`Rk4::step`] evaluates the
//! three later stages through the hook and combines them:
//!
//! ```text
//! k1 = f(t, q, q̇)                          (the caller's)
//! k2 = f(t + h/2, q + h/2 q̇,    q̇ + h/2 k1)
//! k3 = f(t + h/2, q + h/2 q̇₂,   q̇ + h/2 k2)
//! k4 = f(t + h,   q + h q̇₃,     q̇ + h k3)
//! q  += h/6 (q̇ + 2 q̇₂ + 2 q̇₃ + q̇₄),   q̇ += h/6 (k1 + 2 k2 + 2 k3 + k4)
//! ```
//!
//! Every trial loop steps through it: the ideal world's (one copy per kernel and size), the
//! imperfect world's, the lifting pen's and lockstep's, whose numbers are packs of four cases
//! ([`Real`]): the same operations in the same order in every lane, so a lane computes what
//! its case computes alone, bit for bit. The weighted slopes are summed as each stage is
//! evaluated, in the order written above. Allocation-free.

use crate::math::lanes::{Pack, Real};
use crate::model::JointVector;

/// A joint-space quantity the step reads and writes one joint at a time: a [`JointVector`]
/// (one case) or an array of [`Pack`]s (one case per lane).
pub(in crate::sim) trait Slots: Copy {
    /// The number type: `f64` or [`Pack`].
    type Elem: Real;
    /// Joint i.
    fn get(&self, i: usize) -> Self::Elem;
    /// Sets joint i.
    fn set(&mut self, i: usize, x: Self::Elem);
}

impl Slots for JointVector {
    type Elem = f64;
    #[inline(always)]
    fn get(&self, i: usize) -> f64 {
        self.slots()[i]
    }
    #[inline(always)]
    fn set(&mut self, i: usize, x: f64) {
        self.slots_mut()[i] = x;
    }
}

impl<const N: usize> Slots for [Pack; N] {
    type Elem = Pack;
    #[inline(always)]
    fn get(&self, i: usize) -> Pack {
        self[i]
    }
    #[inline(always)]
    fn set(&mut self, i: usize, x: Pack) {
        self[i] = x;
    }
}

/// The step's storage: the stage state and its accelerations, and the running sums of the
/// weighted slopes.
#[derive(Clone, Copy, Debug)]
pub(in crate::sim) struct Rk4<V> {
    q: V,
    qdot: V,
    qddot: V,
    slope_q: V,
    slope_qdot: V,
}

impl<V: Slots> Rk4<V> {
    /// Storage shaped like `zero`.
    pub(in crate::sim) fn new(zero: V) -> Self {
        Self {
            q: zero,
            qdot: zero,
            qddot: zero,
            slope_q: zero,
            slope_qdot: zero,
        }
    }

    /// Where the caller evaluates k1, the accelerations at the start state, before
    /// [`step`](Self::step).
    #[inline(always)]
    pub(in crate::sim) fn first(&mut self) -> &mut V {
        &mut self.qddot
    }

    /// Advances `(q, q̇)` of `n` joints by one step of length `h` from t, k1 being in
    /// [`first`](Self::first): `stage(i, q, q̇, q̈)` evaluates stage i = 0, 1, 2 of the three
    /// later ones (at t + h/2, t + h/2, t + h) into `q̈`. A stage's error stops the step with
    /// the state untouched.
    #[inline(always)]
    pub(in crate::sim) fn step<E>(
        &mut self,
        n: usize,
        h: f64,
        (q, qdot): (&mut V, &mut V),
        mut stage: impl FnMut(usize, &V, &V, &mut V) -> Result<(), E>,
    ) -> Result<(), E> {
        let two = V::Elem::splat(2.0);
        for i in 0..n {
            self.slope_q.set(i, qdot.get(i));
            self.slope_qdot.set(i, self.qddot.get(i));
            self.qdot.set(i, qdot.get(i));
        }
        let hs = [0.5 * h, 0.5 * h, h].map(V::Elem::splat);
        for (st, &hst) in hs.iter().enumerate() {
            // state = start + h_st * (derivative of the stage before)
            for i in 0..n {
                self.q.set(i, q.get(i) + hst * self.qdot.get(i));
                self.qdot.set(i, qdot.get(i) + hst * self.qddot.get(i));
            }
            stage(st, &self.q, &self.qdot, &mut self.qddot)?;
            for i in 0..n {
                if st < 2 {
                    self.slope_q
                        .set(i, self.slope_q.get(i) + two * self.qdot.get(i));
                    self.slope_qdot
                        .set(i, self.slope_qdot.get(i) + two * self.qddot.get(i));
                } else {
                    self.slope_q.set(i, self.slope_q.get(i) + self.qdot.get(i));
                    self.slope_qdot
                        .set(i, self.slope_qdot.get(i) + self.qddot.get(i));
                }
            }
        }
        let w = V::Elem::splat(h / 6.0);
        for i in 0..n {
            q.set(i, q.get(i) + w * self.slope_q.get(i));
            qdot.set(i, qdot.get(i) + w * self.slope_qdot.get(i));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The step of q-ddot = -q from q = 1 at rest against the exact cos t: fourth order.
    #[test]
    fn the_step_is_fourth_order_on_the_harmonic_oscillator() {
        let error = |h: f64| {
            let mut rk4 = Rk4::new(JointVector::zeros(1));
            let (mut q, mut qdot) = (JointVector::from_slice(&[1.0]), JointVector::zeros(1));
            let steps = (1.0 / h).round() as usize;
            for _ in 0..steps {
                rk4.first()[0] = -q[0];
                rk4.step::<()>(1, h, (&mut q, &mut qdot), |_, q, _, qddot| {
                    qddot[0] = -q[0];
                    Ok(())
                })
                .unwrap();
            }
            (q[0] - 1f64.cos()).abs()
        };
        let ratio = error(0.02) / error(0.01);
        assert!((ratio - 16.0).abs() < 0.5, "{ratio}");
    }

    /// A lane of packs steps exactly as its case alone.
    #[test]
    fn a_lane_steps_as_its_case_alone() {
        let lanes = [0.3, -1.2, 2.5, 0.0];
        let f = |q: f64, qdot: f64| -4.0 * q.sin() - 0.3 * qdot;
        let mut one: Vec<(f64, f64)> = Vec::new();
        for &q0 in &lanes {
            let mut rk4 = Rk4::new(JointVector::zeros(1));
            let (mut q, mut qdot) = (JointVector::from_slice(&[q0]), JointVector::zeros(1));
            for _ in 0..50 {
                rk4.first()[0] = f(q[0], qdot[0]);
                rk4.step::<()>(1, 0.01, (&mut q, &mut qdot), |_, q, qd, qdd| {
                    qdd[0] = f(q[0], qd[0]);
                    Ok(())
                })
                .unwrap();
            }
            one.push((q[0], qdot[0]));
        }
        let pf = |q: Pack, qdot: Pack| Pack(std::array::from_fn(|l| f(q.lane(l), qdot.lane(l))));
        let mut rk4 = Rk4::new([Pack::splat(0.0); 1]);
        let (mut q, mut qdot) = ([Pack(lanes)], [Pack::splat(0.0)]);
        for _ in 0..50 {
            rk4.first()[0] = pf(q[0], qdot[0]);
            rk4.step::<()>(1, 0.01, (&mut q, &mut qdot), |_, q, qd, qdd| {
                qdd[0] = pf(q[0], qd[0]);
                Ok(())
            })
            .unwrap();
        }
        for (l, &(q1, qd1)) in one.iter().enumerate() {
            assert_eq!(q[0].lane(l).to_bits(), q1.to_bits());
            assert_eq!(qdot[0].lane(l).to_bits(), qd1.to_bits());
        }
    }
}
