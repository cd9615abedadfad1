//! The one RK4 driver of the trial loops: a classical fourth-order Runge-Kutta step of the
//! second-order system q-ddot = f(t, q, q-dot), with the evaluation of f a hook of the caller's.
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
//! where q̇₂ = q̇ + h/2 k1, q̇₃ = q̇ + h/2 k2 and q̇₄ = q̇ + h k3 are the velocities of the stage
//! states. (Section II's ideal motion integrates eqs. 30-31 with an RK4 of its own,
//! `analysis::ideal`.)
//!
//! Every trial loop steps through it: the ideal world's (one copy per kernel and size), the
//! imperfect world's, the lifting pen's and lockstep's, whose numbers are packs of four cases
//! ([`Real`]): the same operations in the same order in every lane, so a lane computes what
//! its case computes alone, bit for bit. The weighted slopes are summed in the order written
//! above. Allocation-free.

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

/// The stage hook: evaluates the closed loop at one of the three later stages. The trial loops'
/// hooks are small types whose [`stage`](Self::stage) is `#[inline(always)]`, so that the
/// kernel is inlined into the step (a closure would be a call of its own); any closure of the
/// same signature is a hook too.
pub(in crate::sim) trait Stages<V> {
    /// Why a stage failed.
    type Error;
    /// Evaluates stage `st` (0, 1, 2: at t + h/2, t + h/2, t + h) at `(q, q̇)` into `q̈`.
    fn stage(&mut self, st: usize, q: &V, qdot: &V, qddot: &mut V) -> Result<(), Self::Error>;
}

impl<V, E, F: FnMut(usize, &V, &V, &mut V) -> Result<(), E>> Stages<V> for F {
    type Error = E;
    #[inline(always)]
    fn stage(&mut self, st: usize, q: &V, qdot: &V, qddot: &mut V) -> Result<(), E> {
        self(st, q, qdot, qddot)
    }
}

/// The step's storage: the three later stages' states and the four stages' accelerations.
#[derive(Clone, Copy, Debug)]
pub(in crate::sim) struct Rk4<V> {
    q: [V; 3],
    qdot: [V; 3],
    qddot: [V; 4],
}

impl<V: Slots> Rk4<V> {
    /// Storage shaped like `zero`.
    #[inline(always)]
    pub(in crate::sim) fn new(zero: V) -> Self {
        Self {
            q: [zero; 3],
            qdot: [zero; 3],
            qddot: [zero; 4],
        }
    }

    /// Where the caller evaluates k1, the accelerations at the start state, before
    /// [`step`](Self::step).
    #[inline(always)]
    pub(in crate::sim) fn first(&mut self) -> &mut V {
        &mut self.qddot[0]
    }

    /// Advances `(q, q̇)` of `n` joints by one step of length `h` from t, k1 being in
    /// [`first`](Self::first): the hook evaluates the three later stages. A stage's error
    /// stops the step with the state untouched.
    #[inline(always)]
    pub(in crate::sim) fn step<S: Stages<V>>(
        &mut self,
        n: usize,
        h: f64,
        (q, qdot): (&mut V, &mut V),
        hook: &mut S,
    ) -> Result<(), S::Error> {
        let hs = [0.5 * h, 0.5 * h, h].map(V::Elem::splat);
        for (st, &hst) in hs.iter().enumerate() {
            // state = start + h_st * (derivative of the stage before)
            let (qs, qdots, qddots) = (&mut self.q, &mut self.qdot, &mut self.qddot);
            for i in 0..n {
                let (qd_prev, qdd_prev) = if st == 0 {
                    (qdot.get(i), qddots[0].get(i))
                } else {
                    (qdots[st - 1].get(i), qddots[st].get(i))
                };
                qs[st].set(i, q.get(i) + hst * qd_prev);
                qdots[st].set(i, qdot.get(i) + hst * qdd_prev);
            }
            let (_, after) = qddots.split_at_mut(st + 1);
            hook.stage(st, &qs[st], &qdots[st], &mut after[0])?;
        }
        let (two, w) = (V::Elem::splat(2.0), V::Elem::splat(h / 6.0));
        let (qd, qdd) = (&self.qdot, &self.qddot);
        for i in 0..n {
            let slope_q = qdot.get(i) + two * qd[0].get(i) + two * qd[1].get(i) + qd[2].get(i);
            let slope_qdot =
                qdd[0].get(i) + two * qdd[1].get(i) + two * qdd[2].get(i) + qdd[3].get(i);
            q.set(i, q.get(i) + w * slope_q);
            qdot.set(i, qdot.get(i) + w * slope_qdot);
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
                rk4.step(
                    1,
                    h,
                    (&mut q, &mut qdot),
                    &mut |_,
                          q: &JointVector,
                          _: &JointVector,
                          qddot: &mut JointVector|
                     -> Result<(), ()> {
                        qddot[0] = -q[0];
                        Ok(())
                    },
                )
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
                rk4.step(
                    1,
                    0.01,
                    (&mut q, &mut qdot),
                    &mut |_,
                          q: &JointVector,
                          qd: &JointVector,
                          qdd: &mut JointVector|
                     -> Result<(), ()> {
                        qdd[0] = f(q[0], qd[0]);
                        Ok(())
                    },
                )
                .unwrap();
            }
            one.push((q[0], qdot[0]));
        }
        let pf = |q: Pack, qdot: Pack| Pack(std::array::from_fn(|l| f(q.lane(l), qdot.lane(l))));
        let mut rk4 = Rk4::new([Pack::splat(0.0); 1]);
        let (mut q, mut qdot) = ([Pack(lanes)], [Pack::splat(0.0)]);
        for _ in 0..50 {
            rk4.first()[0] = pf(q[0], qdot[0]);
            rk4.step(
                1,
                0.01,
                (&mut q, &mut qdot),
                &mut |_, q: &[Pack; 1], qd: &[Pack; 1], qdd: &mut [Pack; 1]| -> Result<(), ()> {
                    qdd[0] = pf(q[0], qd[0]);
                    Ok(())
                },
            )
            .unwrap();
        }
        for (l, &(q1, qd1)) in one.iter().enumerate() {
            assert_eq!(q[0].lane(l).to_bits(), q1.to_bits());
            assert_eq!(qdot[0].lane(l).to_bits(), qd1.to_bits());
        }
    }
}
