//! One RK4 step of every lane of a pack, by the one RK4 driver with the planar kernel on packs
//! as its stage hook.

use crate::math::lanes::{Pack, Real};
use crate::sim::kernels::planar::{self, PackedArms};
use crate::sim::rk4::{Rk4, Stages};

/// One RK4 step of length h from t for every lane (the body of the scalar step on packs, by
/// the same driver): `d` is the desired motion at t, t + h/2 and t + h, `v0` and `v1` the
/// feedforward at t and t + h. Writes the torque at t into `u_first`; returns the task signals
/// at t and the lanes whose inertia was singular at some stage.
#[inline(always)]
pub(super) fn substep<const N: usize>(
    arms: &PackedArms,
    d: [[Pack; 4]; 3],
    h: f64,
    (q, qdot): (&mut [Pack; N], &mut [Pack; N]),
    (v0, v1): ((Pack, Pack), (Pack, Pack)),
    u_first: &mut [Pack; N],
) -> ([Pack; 4], u32) {
    // the step's storage and the stages' torques: locals, kept in registers where they fit
    let zero = Pack::splat(0.0);
    let mut rk4 = Rk4::new([zero; N]);
    let mut u = [zero; N];
    let half = Pack::splat(0.5);
    let vm = (half * (v0.0 + v1.0), half * (v0.1 + v1.1));
    let (x, mut failed) = planar::closed_loop::<Pack, _, N>(
        arms,
        d[0],
        (&q[..], &qdot[..]),
        v0,
        None,
        (&mut u_first[..], rk4.first()),
    );
    let mut stages = PackStages {
        arms,
        desired: [d[1], d[1], d[2]],
        v: [vm, vm, v1],
        u: &mut u,
        failed: 0,
    };
    let Ok(()) = rk4.step(N, h, (q, qdot), &mut stages);
    failed |= stages.failed;
    (x, failed)
}

/// RK4's later stages of every lane by the planar kernel: the desired motion and the
/// feedforward at each; the lanes whose inertia was singular are gathered in `failed`.
struct PackStages<'a, const N: usize> {
    arms: &'a PackedArms,
    desired: [[Pack; 4]; 3],
    v: [(Pack, Pack); 3],
    u: &'a mut [Pack; N],
    failed: u32,
}

impl<const N: usize> Stages<[Pack; N]> for PackStages<'_, N> {
    type Error = std::convert::Infallible;
    #[inline(always)]
    fn stage(
        &mut self,
        st: usize,
        q: &[Pack; N],
        qdot: &[Pack; N],
        qddot: &mut [Pack; N],
    ) -> Result<(), Self::Error> {
        let (_, f) = planar::closed_loop::<Pack, _, N>(
            self.arms,
            self.desired[st],
            (q, qdot),
            self.v[st],
            None,
            (&mut self.u[..], qddot),
        );
        self.failed |= f;
        Ok(())
    }
}
