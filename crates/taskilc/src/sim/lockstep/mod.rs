//! Trials of several simulators integrated in lockstep, [`LANES`] cases per SIMD vector.
//!
//! Cases of a study share a chain shape and a time grid and differ only in their numbers (gains,
//! link parameters, postures, paths, feedforwards): the same arithmetic on different values. A
//! [`Pack`] carries one value per case, and the planar kernel written over [`Real`]
//! (`sim/kernels/planar.rs`) evaluates the closed loop of every case in one pass, the RK4 step
//! around it likewise. Each lane computes exactly what [`Simulator::run_trial`] computes for its
//! case alone, bit for bit (`tests/lockstep.rs`), so a case's result does not depend on its lane or
//! its neighbours. A lane whose case stops (a runaway, a non-finite state, a singular inertia) gets
//! its error, is reset to its start and computed on without being recorded: the other lanes go on
//! undisturbed.
//!
//! Served: the planar kernel ([`Kernel::Planar`]) in the ideal world, with no pen schedule
//! ([`Simulator::lockstep_key`]); cases that share a [`LockstepKey`] can share a pack. The
//! trial loop is compiled twice, for the portable target (each pack operation two SSE2
//! instructions) and with AVX2 enabled (one), chosen once per pack by run-time feature
//! detection; the two give the same bits (no fused multiply-add in either).

use crate::dynamics::DynamicsError;
mod step;

use crate::math::lanes::{LANES, Pack, Real};
use crate::model::{JointVector, State};
use crate::motion::trajectory::DesiredMotion;
use crate::record::TrialRecord;
use crate::sim::grid::{half_step_index, learned_at};
use crate::sim::kernels::Kernel;
use crate::sim::kernels::planar::{self, MAX_PACKED, PackedArms};
use crate::sim::simulator::Simulator;
use crate::sim::stage::{SimError, SolveError, TaskSample};
use crate::sim::trial::record_sample;
use nalgebra::Vector3;
use std::sync::Arc;
use step::substep;

/// What simulators must share to run in one pack: the kernel's number of joints, the grid and
/// the substeps per grid interval.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct LockstepKey {
    joints: usize,
    samples: usize,
    dt_bits: u64,
    substeps: usize,
}

impl Simulator {
    /// The key under which this simulator's trials can run in lockstep with others', or `None`
    /// when they cannot (not the planar kernel, an imperfect world, a pen that lifts).
    pub fn lockstep_key(&self) -> Option<LockstepKey> {
        let Kernel::Planar { joints } = self.kernel() else {
            return None;
        };
        if self.imperfect.is_some() || self.hybrid.is_some() || joints > MAX_PACKED {
            return None;
        }
        Some(LockstepKey {
            joints,
            samples: self.core.samples,
            dt_bits: self.core.dt.to_bits(),
            substeps: self.core.substeps,
        })
    }
}

/// x_d and x_d-dot at one half step, as a simulator tabulates them.
type Desired = (Vector3<f64>, Vector3<f64>);

/// One lane's trial: its simulator (one of those the pack was built from, in its place), the
/// trial number, the learned signals on the grid and the record to fill.
pub(crate) struct LaneTrial<'s, 'r> {
    pub(crate) sim: &'s Simulator,
    pub(crate) trial: usize,
    pub(crate) v: &'s [Vector3<f64>],
    pub(crate) sigma: &'s [f64],
    pub(crate) rec: &'r mut TrialRecord,
}

/// What a pack's trial gives each lane: `None` for a lane not run.
pub(crate) type LaneResults = [Option<Result<(), SimError>>; LANES];

type TrialFn = fn(&LockstepPack, &mut [Option<LaneTrial<'_, '_>>; LANES]) -> LaneResults;

/// Up to [`LANES`] simulators of one [`LockstepKey`], their numbers packed lane by lane.
pub(crate) struct LockstepPack {
    arms: PackedArms,
    /// `[x_d, y_d, x_d-dot, y_d-dot]` at every half step, a lane per simulator; empty when
    /// every lane reads `one`.
    desired: Vec<[Pack; 4]>,
    /// The desired table every lane shares, when they share one.
    one: Option<Arc<[Desired]>>,
    /// Half steps in the table.
    half_steps: usize,
    /// Whether every lane's desired motion lies in the plane z = 0 (its z and z-dot +0.0 at
    /// every half step), so that a lane's (x_d, x_d-dot) is read back from the pack's table
    /// ([`Self::desired`]) rather than from its simulator's.
    flat: bool,
    /// Each lane's desired motion, for times off the half-step table (substeps).
    motions: [Arc<dyn DesiredMotion>; LANES],
    start: [Pack; MAX_PACKED],
    /// The simulators packed, by address (lanes beyond them are padding).
    sims: Vec<usize>,
    /// Each lane's runaway limit (rad/s).
    max_joint_speed: Pack,
    joints: usize,
    dt: f64,
    samples: usize,
    substeps: usize,
    trial: TrialFn,
}

impl LockstepPack {
    /// Packs `sims` (1 to [`LANES`], all of one key; lanes beyond them repeat the first).
    pub(crate) fn new(sims: &[&Simulator]) -> Self {
        let key = sims[0]
            .lockstep_key()
            .expect("a simulator that runs in lockstep");
        assert!(
            sims.len() <= LANES && sims.iter().all(|s| s.lockstep_key() == Some(key)),
            "one pack holds up to {LANES} simulators of one key"
        );
        let lane = |l: usize| sims.get(l).copied().unwrap_or(sims[0]);
        let arms = PackedArms::new(std::array::from_fn(|l| {
            let s = lane(l);
            (&s.core.arm.robot, &s.core.arm.law)
        }));
        // one table for every lane (a sweep's cases of one motion share theirs): read and
        // splatted as the trial goes; else packed lane by lane here
        let one = sims
            .iter()
            .all(|s| Arc::ptr_eq(&s.core.desired, &sims[0].core.desired))
            .then(|| sims[0].core.desired.clone());
        let desired = match one {
            Some(_) => Vec::new(),
            None => (0..sims[0].core.desired.len())
                .map(|i| {
                    let mut d = [Pack::splat(0.0); 4];
                    for l in 0..LANES {
                        let (x, xdot) = lane(l).core.desired[i];
                        for (p, value) in d.iter_mut().zip([x.x, x.y, xdot.x, xdot.y]) {
                            p.set_lane(l, value);
                        }
                    }
                    d
                })
                .collect(),
        };
        let tables = if one.is_some() { 1 } else { sims.len() };
        let flat = sims[..tables].iter().all(|s| {
            s.core
                .desired
                .iter()
                .all(|(x, xdot)| x.z.to_bits() == 0 && xdot.z.to_bits() == 0)
        });
        // every trial starts at rest at q(0) (`Simulator::new`)
        debug_assert!(
            sims.iter()
                .all(|s| s.core.start.qdot.iter().all(|&w| w == 0.0))
        );
        let mut start = [Pack::splat(0.0); MAX_PACKED];
        for l in 0..LANES {
            for (i, p) in start.iter_mut().enumerate().take(key.joints) {
                p.set_lane(l, lane(l).core.start.q[i]);
            }
        }
        Self {
            arms,
            desired,
            one,
            half_steps: sims[0].core.desired.len(),
            flat,
            motions: std::array::from_fn(|l| lane(l).core.motion.clone()),
            start,
            sims: sims
                .iter()
                .map(|s| std::ptr::from_ref(*s) as usize)
                .collect(),
            max_joint_speed: Pack(std::array::from_fn(|l| lane(l).core.max_joint_speed)),
            joints: key.joints,
            dt: sims[0].core.dt,
            samples: sims[0].core.samples,
            substeps: sims[0].core.substeps,
            trial: match key.joints {
                2 => choose::<2>(),
                3 => choose::<3>(),
                4 => choose::<4>(),
                5 => choose::<5>(),
                6 => choose::<6>(),
                7 => choose::<7>(),
                _ => choose::<8>(),
            },
        }
    }

    /// Runs one trial of every lane given (`None`: a lane not run), as
    /// [`Simulator::run_trial`] runs it alone.
    pub(crate) fn run_trial(&self, lanes: &mut [Option<LaneTrial<'_, '_>>; LANES]) -> LaneResults {
        for (l, lane) in lanes.iter().enumerate() {
            let Some(lane) = lane else {
                continue;
            };
            assert!(
                self.sims.get(l) == Some(&(std::ptr::from_ref(lane.sim) as usize)),
                "lane {l} runs the simulator packed there"
            );
            let n = self.samples;
            assert!(
                lane.v.len() == n && lane.sigma.len() == n,
                "learned signals do not fit the grid"
            );
            assert!(
                lane.rec.len() == n && lane.rec.dof == self.joints,
                "record does not fit the grid"
            );
        }
        (self.trial)(self, lanes)
    }

    /// The trial compiled for the portable target, whatever the machine has (for tests).
    #[cfg(test)]
    fn portable(mut self) -> Self {
        self.trial = match self.joints {
            2 => portable::<2>,
            3 => portable::<3>,
            4 => portable::<4>,
            _ => panic!("tests pack 2 to 4 joints"),
        };
        self
    }

    /// Entry i of the half-step table, `[x_d, y_d, x_d-dot, y_d-dot]` in every lane.
    #[inline(always)]
    fn desired(&self, i: usize) -> [Pack; 4] {
        match &self.one {
            Some(table) => {
                let (x, xdot) = table[i];
                [x.x, x.y, xdot.x, xdot.y].map(Pack::splat)
            }
            None => self.desired[i],
        }
    }

    /// `[x_d, y_d, x_d-dot, y_d-dot]` at t in every lane: from the half-step table where t is on
    /// it, else from each lane's motion (as
    /// [`Core::desired_at`](crate::sim::trial::Core::desired_at) decides).
    #[inline(always)]
    fn desired_at(&self, t: f64) -> [Pack; 4] {
        if let Some(i) = half_step_index(self.half_steps, self.dt, t) {
            return self.desired(i);
        }
        let mut d = [Pack::splat(0.0); 4];
        for (l, motion) in self.motions.iter().enumerate() {
            let (x, xdot) = motion.desired(t);
            for (p, value) in d.iter_mut().zip([x.x, x.y, xdot.x, xdot.y]) {
                p.set_lane(l, value);
            }
        }
        d
    }
}

/// The trial loop for N joints, with AVX2 where the machine has it.
fn choose<const N: usize>() -> TrialFn {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        return avx2::<N>;
    }
    portable::<N>
}

fn portable<const N: usize>(
    pack: &LockstepPack,
    lanes: &mut [Option<LaneTrial<'_, '_>>; LANES],
) -> LaneResults {
    trial::<N>(pack, lanes)
}

#[cfg(target_arch = "x86_64")]
fn avx2<const N: usize>(
    pack: &LockstepPack,
    lanes: &mut [Option<LaneTrial<'_, '_>>; LANES],
) -> LaneResults {
    #[target_feature(enable = "avx2")]
    fn with_avx2<const N: usize>(
        pack: &LockstepPack,
        lanes: &mut [Option<LaneTrial<'_, '_>>; LANES],
    ) -> LaneResults {
        trial::<N>(pack, lanes)
    }
    if !std::arch::is_x86_feature_detected!("avx2") {
        return portable::<N>(pack, lanes);
    }
    // SAFETY: the CPU has AVX2 (checked just above; the detection is cached).
    unsafe { with_avx2::<N>(pack, lanes) }
}

/// A feedforward (v_x, v_y) in lanes, and each lane's (v, σ) as given.
type Gathered = ((Pack, Pack), [(Vector3<f64>, f64); LANES]);

/// Packs lane l's learned signals; zero for lanes not running.
#[inline(always)]
fn gather(
    lanes: &[Option<LaneTrial<'_, '_>>; LANES],
    live: &[bool; LANES],
    f: impl Fn(&LaneTrial<'_, '_>) -> (Vector3<f64>, f64),
) -> Gathered {
    let mut v = (Pack::splat(0.0), Pack::splat(0.0));
    let mut each = [(Vector3::zeros(), 0.0); LANES];
    for l in 0..LANES {
        if let (Some(lane), true) = (&lanes[l], live[l]) {
            let (x, sigma) = f(lane);
            v.0.set_lane(l, x.x);
            v.1.set_lane(l, x.y);
            each[l] = (x, sigma);
        }
    }
    (v, each)
}

/// Lane l of `q` and `qdot` as a state.
fn lane_state<const N: usize>(q: &[Pack; N], qdot: &[Pack; N], l: usize) -> State {
    let mut s = State::at_rest(JointVector::zeros(N));
    for i in 0..N {
        s.q[i] = q[i].lane(l);
        s.qdot[i] = qdot[i].lane(l);
    }
    s
}

/// The trial loop of [`Core::run_trial_with`](crate::sim::trial::Core::run_trial_with) on packs.
#[inline(always)]
fn trial<const N: usize>(
    pack: &LockstepPack,
    lanes: &mut [Option<LaneTrial<'_, '_>>; LANES],
) -> LaneResults {
    let zero = Pack::splat(0.0);
    let mut results: LaneResults = Default::default();
    let mut live = [false; LANES];
    for (l, lane) in lanes.iter_mut().enumerate() {
        if let Some(lane) = lane {
            live[l] = true;
            results[l] = Some(Ok(()));
            lane.sim.core.begin_record(lane.rec, lane.trial, N, None);
            lane.sim.core.check_learned(lane.v, lane.sigma);
        }
    }
    let start: [Pack; N] = std::array::from_fn(|i| pack.start[i]);
    let (mut q, mut qdot) = (start, [zero; N]);
    let mut u_first = [zero; N];
    let (n, dt, m) = (pack.samples, pack.dt, pack.substeps);
    // the learned signals at sample k, gathered at the end of the step before (lanes that
    // left the trial since then compute on unrecorded with their values)
    let mut next: Option<Gathered> = None;
    // each lane's failure at the sample, and the time it is reported at (taken by the end of
    // the sample, so empty at the start of each)
    let mut failures: [Option<SimError>; LANES] = Default::default();
    for k in 0..n {
        if !live.iter().any(|&l| l) {
            break;
        }
        let t = k as f64 * dt;
        for (l, lane) in lanes.iter_mut().enumerate() {
            if let (Some(lane), true) = (lane, live[l]) {
                if !lane.rec.q.is_empty() {
                    for (r, p) in lane.rec.q[k * N..(k + 1) * N].iter_mut().zip(&q) {
                        *r = p.lane(l);
                    }
                }
                for (r, p) in lane.rec.qdot[k * N..(k + 1) * N].iter_mut().zip(&qdot) {
                    *r = p.lane(l);
                }
            }
        }
        let (v0, now) = next
            .take()
            .unwrap_or_else(|| gather(lanes, &live, |lane| (lane.v[k], lane.sigma[k])));
        let (x, failed) = if k + 1 < n {
            // m substeps of dt / m (m = 1: one step of dt), v and σ linearly interpolated
            // between the samples; one call site, so that the step is inlined once
            let h = dt / m as f64;
            let mut first = ([zero; 4], 0);
            let mut u_sample = u_first;
            let mut failed = 0;
            let mut va = v0;
            for j in 0..m {
                let tj = t + j as f64 * h;
                let d = if m == 1 {
                    // the half-step table's entries at t, t + dt/2, t + dt (as desired_at
                    // finds them)
                    debug_assert_eq!(
                        half_step_index(pack.half_steps, dt, t + 0.5 * dt),
                        Some(2 * k + 1)
                    );
                    [2 * k, 2 * k + 1, 2 * k + 2].map(|i| pack.desired(i))
                } else {
                    [tj, tj + 0.5 * h, tj + h].map(|s| pack.desired_at(s))
                };
                // the signals at the substep's end: at the last, the next sample's
                let vb = if j + 1 == m {
                    let g = gather(lanes, &live, |lane| (lane.v[k + 1], lane.sigma[k + 1]));
                    next = Some(g);
                    g.0
                } else {
                    gather(lanes, &live, |lane| {
                        learned_at(lane.v, lane.sigma, k, j + 1, m)
                    })
                    .0
                };
                let step = substep::<N>(
                    &pack.arms,
                    d,
                    h,
                    (&mut q, &mut qdot),
                    (va, vb),
                    &mut u_first,
                );
                va = vb;
                if j == 0 {
                    first = step;
                    u_sample = u_first;
                } else {
                    // a singular inertia is reported at the substep's time, after earlier ones
                    dynamics_failures(lanes, &live, &mut failures, step.1 & !failed, tj);
                }
                failed |= step.1;
                // checked after every substep but the first of several
                if m == 1 || j > 0 {
                    check(pack, lanes, &live, &mut failures, tj + h, &q, &qdot, failed);
                }
            }
            u_first = u_sample;
            first
        } else {
            // last sample: evaluate only, nothing to integrate
            let mut qddot = [zero; N];
            planar::closed_loop::<Pack, _, N>(
                &pack.arms,
                pack.desired(2 * k),
                (&q[..], &qdot[..]),
                v0,
                None,
                (&mut u_first[..], &mut qddot[..]),
            )
        };
        dynamics_failures(lanes, &live, &mut failures, failed, t);
        for l in 0..LANES {
            let Some(lane) = lanes[l].as_mut().filter(|_| live[l]) else {
                continue;
            };
            if let Some(e) = failures[l].take() {
                // the lane leaves the trial: its error, and its numbers back to rest at the start
                results[l] = Some(Err(e));
                live[l] = false;
                for i in 0..N {
                    q[i].set_lane(l, start[i].lane(l));
                    qdot[i].set_lane(l, 0.0);
                }
                continue;
            }
            let (x_d, xdot_d) = if pack.flat {
                // the same numbers, from the pack's table (one memory stream fewer a lane when
                // the lanes' tables are packed)
                let d = pack.desired(2 * k);
                (
                    Vector3::new(d[0].lane(l), d[1].lane(l), 0.0),
                    Vector3::new(d[2].lane(l), d[3].lane(l), 0.0),
                )
            } else {
                lane.sim.core.desired[2 * k]
            };
            let sample = TaskSample {
                x: Vector3::new(x[0].lane(l), x[1].lane(l), 0.0),
                xdot: Vector3::new(x[2].lane(l), x[3].lane(l), 0.0),
                x_d,
                xdot_d,
                contact: None,
                min_joint_height: f64::INFINITY,
            };
            let rec = &mut *lane.rec;
            // without contact there is no force to refuse
            let _ = record_sample(rec, lane.trial, k, t, &sample, now[l]);
            for (u, p) in rec.u[k * N..(k + 1) * N].iter_mut().zip(&u_first) {
                *u = p.lane(l);
            }
        }
    }
    results
}

/// Notes a singular inertia for the live lanes of `failed` that have no failure yet, at `time`.
fn dynamics_failures(
    lanes: &[Option<LaneTrial<'_, '_>>; LANES],
    live: &[bool; LANES],
    failures: &mut [Option<SimError>; LANES],
    failed: u32,
    time: f64,
) {
    for l in 0..LANES {
        if let (Some(lane), true, None, true) =
            (&lanes[l], live[l], &failures[l], failed >> l & 1 == 1)
        {
            failures[l] = Some(SimError::Dynamics {
                trial: lane.trial,
                time,
                source: SolveError::Dynamics(DynamicsError::SingularInertia),
            });
        }
    }
}

/// [`Core::check`](crate::sim::trial::Core::check) of every live lane without a failure yet (and
/// not singular: its state is then garbage and already reported) at `time`. The test runs on the
/// packs; a lane that fails it gets the scalar check's own error.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn check<const N: usize>(
    pack: &LockstepPack,
    lanes: &[Option<LaneTrial<'_, '_>>; LANES],
    live: &[bool; LANES],
    failures: &mut [Option<SimError>; LANES],
    time: f64,
    q: &[Pack; N],
    qdot: &[Pack; N],
    singular: u32,
) {
    // a lane is fine where q and q-dot are finite and |q-dot| is within its limit
    let mut fine = [true; LANES];
    for i in 0..N {
        for (l, ok) in fine.iter_mut().enumerate() {
            let (a, w) = (q[i].lane(l), qdot[i].lane(l));
            *ok &= a.is_finite() && w.is_finite() && w.abs() <= pack.max_joint_speed.lane(l);
        }
    }
    if fine.iter().all(|&ok| ok) {
        return;
    }
    for l in 0..LANES {
        let Some(lane) = lanes[l].as_ref() else {
            continue;
        };
        if fine[l] || !live[l] || failures[l].is_some() || singular >> l & 1 == 1 {
            continue;
        }
        let s = lane_state(q, qdot, l);
        failures[l] = lane.sim.core.check(lane.trial, time, &s).err();
    }
}

#[cfg(test)]
mod tests;
