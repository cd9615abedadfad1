//! The pen that lifts between strokes: a unilateral contact φ(q) ≥ 0, λ ≥ 0 on a phase schedule
//! known in advance from the path's `pen_down` (issue 17).
//!
//! Each grid step is integrated in the phase the pen is in:
//!
//! - **on the paper** the constraint of eq. 25 is active (eq. 24, Baumgarte-stabilised) and,
//!   where the schedule writes, the law presses with eq. 26's force λ_d - σ_n;
//! - **in flight** the robot is free and the law is eq. 2, the pen commanded through the task
//!   coordinate normal to the paper ([`PenLift`](crate::motion::pen::PenLift) lifts x_d there); where
//!   the schedule writes the law presses all the same (a controller does not see the contact),
//!   which pushes a late pen down to the paper.
//!
//! Switches: at the end of a scheduled stroke the pen is put onto the paper exactly and
//! released (a planned lift-off). Where the contact force at a sample has turned negative, the
//! pen lifts at that sample and the step is flown (inside a stroke an unplanned lift-off,
//! reported with its stroke). In flight, a substep after which φ < 0 is cut at the touch-down:
//! the instant φ = 0 is found by bisection on the substep's length (to 1e-13 m), the impact is
//! plastic ([`plastic_impact`]: q̇ projected onto the constraint in the H metric, its energy
//! loss reported) if the pen approaches the paper, and the rest of the substep is integrated on
//! the paper. A pen that arrives before its stroke starts stays on the paper, unpressed until
//! the stroke begins; a stroke whose pen is in the air waits for it, pressing, and the delay of
//! its first arrival is reported.
//!
//! The modular kernel evaluates every stage (the fused kernels are not used here).

use crate::dynamics::constraint::{PointOnPlane, plastic_impact};
use crate::kinematics;
use crate::model::{JointVector, State};
use crate::record::TrialRecord;
use crate::sim::kernels::modular::Modular;
use crate::sim::stage::{Contact, SimError, SolveError, TaskSample};
use crate::sim::trial::{Core, project, record_sample};
use nalgebra::Vector3;

/// How high the pen must rise after a lift-off before a touch-down counts (m).
const ARMED_M: f64 = 1e-6;
/// How far below the paper a pen that has not yet risen may go before it touches down (m).
const PENETRATION_M: f64 = 1e-9;

/// What happened to the pen in a trial.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum PenEvent {
    /// The pen reached the paper at `time` (s), losing `energy_loss_j` (J) in the plastic
    /// impact; `delay_s` after its stroke began (negative: before it, on a travel move).
    TouchDown {
        /// When (s).
        time: f64,
        /// Kinetic energy taken by the impact (J).
        energy_loss_j: f64,
        /// How late the pen was for its stroke (s); negative if early.
        delay_s: f64,
        /// The pen's first arrival in its stroke (on a travel move: before the next stroke);
        /// false for a pen that comes back down after lifting inside a stroke.
        first: bool,
    },
    /// The pen left the paper at `time` (s): `planned` at the end of a stroke or on a travel
    /// move (a pen that touched the paper early leaving it again), else because the contact
    /// force turned negative (`lambda_n`) inside a stroke.
    LiftOff {
        /// When (s).
        time: f64,
        /// At the end of a scheduled stroke.
        planned: bool,
        /// The contact force then (N).
        lambda_n: f64,
        /// For a lift-off inside a stroke, the stroke's number (from 1, in the schedule's
        /// order).
        stroke: Option<usize>,
    },
}

/// A trial's pen events summed up.
pub fn pen_metrics(events: &[PenEvent]) -> crate::record::PenMetrics {
    let mut m = crate::record::PenMetrics::default();
    for e in events {
        match *e {
            PenEvent::TouchDown {
                energy_loss_j,
                delay_s,
                first,
                ..
            } => {
                m.touch_downs += 1;
                m.impact_loss_j += energy_loss_j;
                if first {
                    m.max_delay_s = m.max_delay_s.max(delay_s);
                }
            }
            PenEvent::LiftOff {
                time,
                planned: false,
                stroke,
                ..
            } => {
                m.unplanned_lift_offs += 1;
                if m.first_unplanned_lift_off_t_s.is_none() {
                    m.first_unplanned_lift_off_t_s = Some(time);
                    m.first_unplanned_lift_off_stroke = stroke;
                }
            }
            PenEvent::LiftOff { .. } => {}
        }
    }
    m
}

/// The hybrid contact's setup: the contact (held aside while the pen flies), the phase
/// schedule on the grid, and the events of the last trial.
#[derive(Clone, Debug)]
pub(in crate::sim) struct Hybrid {
    pub(in crate::sim) contact: Contact,
    /// Whether the schedule has the pen down at each grid sample.
    schedule: Vec<bool>,
    events: Vec<PenEvent>,
    a: JointVector,
    y: JointVector,
}

impl Hybrid {
    pub(in crate::sim) fn new(contact: Contact, schedule: Vec<bool>, dof: usize) -> Self {
        Self {
            contact,
            schedule,
            events: Vec::new(),
            a: JointVector::zeros(dof),
            y: JointVector::zeros(dof),
        }
    }

    pub(in crate::sim) fn events(&self) -> &[PenEvent] {
        &self.events
    }
}

/// When the stroke scheduled at sample `k` began (s): the last switch to pen down at or
/// before `k`, or `k` itself.
fn stroke_start(schedule: &[bool], k: usize, dt: f64) -> f64 {
    let mut j = k;
    while j > 0 && schedule[j - 1] {
        j -= 1;
    }
    j as f64 * dt
}

impl Core {
    /// One trial with the pen's unilateral contact: see the module's documentation.
    pub(in crate::sim) fn run_trial_hybrid(
        &mut self,
        hybrid: &mut Hybrid,
        trial: usize,
        v: &[Vector3<f64>],
        sigma: &[f64],
        rec: &mut TrialRecord,
    ) -> Result<(), SimError> {
        let n = self.samples;
        let dof = self.arm.robot.dof();
        let (dt, m) = (self.dt, self.substeps);
        let h = dt / m as f64;
        self.check_learned(v, sigma);
        self.begin_record(rec, trial, dof, Some(hybrid.contact.lambda_d));
        if rec.contact_phase.len() != n {
            rec.contact_phase = vec![false; n];
        }
        hybrid.events.clear();
        let mut s = self.start;
        // the trial starts on the paper where its schedule starts with a stroke
        let mut on_paper = hybrid.schedule[0];
        let mut last_lambda = 0.0;
        // after a lift-off a touch-down counts once the pen has risen off the paper (by
        // ARMED_M), or has gone through it (by more than PENETRATION_M): a pen released with no
        // normal speed does not chatter back onto the paper at round-off
        let mut armed = false;
        // the schedule's stroke (from 1) and whether the pen has reached the paper in it
        let (mut stroke, mut arrived) = (0usize, false);
        for k in 0..n {
            let t = k as f64 * dt;
            let writing = hybrid.schedule[k];
            if writing && (k == 0 || !hybrid.schedule[k - 1]) {
                stroke += 1;
                arrived = on_paper;
            }
            // the end of a stroke: the pen, put onto the paper exactly, is released
            if on_paper && k > 0 && hybrid.schedule[k - 1] && !writing {
                self.release(hybrid, &mut s);
                hybrid.events.push(PenEvent::LiftOff {
                    time: t,
                    planned: true,
                    lambda_n: last_lambda,
                    stroke: None,
                });
                on_paper = false;
                armed = false;
            }
            rec.q[k * dof..(k + 1) * dof].copy_from_slice(&s.q);
            rec.qdot[k * dof..(k + 1) * dof].copy_from_slice(&s.qdot);
            self.set_phase(hybrid, on_paper, writing);
            // the learned signals at substep j, interpolated here rather than by
            // `grid::learned_at` (at j = m this is v_k + (v_k+1 - v_k) 1, not v_k+1: the pen's
            // numbers were made so)
            let learned = |j: f64| -> (Vector3<f64>, f64) {
                let a = j / m as f64;
                if k + 1 >= n || j == 0.0 {
                    (v[k], sigma[k])
                } else {
                    (
                        v[k] + (v[k + 1] - v[k]) * a,
                        sigma[k] + (sigma[k + 1] - sigma[k]) * a,
                    )
                }
            };
            // the sample at t_k is the first stage of the step's first substep (the last sample,
            // with nothing to integrate, is evaluated alone); its torque is kept before a
            // touch-down's bisection evaluates again
            let mut sample = None;
            let mut u_sample = self.scratch.u_first;
            if k + 1 < n {
                let mut j = 0;
                while j < m {
                    let tj = t + j as f64 * h;
                    let start = s;
                    let (from, to) = (learned(j as f64), learned((j + 1) as f64));
                    let first = self
                        .substep_with::<Modular>(self.desired_step(tj, h), h, &mut s, from, to)
                        .map_err(|source| SimError::Dynamics {
                            trial,
                            time: tj,
                            source,
                        })?;
                    if j == 0 {
                        // where the contact force at t_k has turned negative the pen lifts
                        // there, and the step is flown (a lift-off on a travel move, where
                        // the pen arrived early, is planned; inside a stroke it is not)
                        if on_paper && first.contact.is_some_and(|c| c.lambda < 0.0) {
                            s = start;
                            self.release(hybrid, &mut s);
                            rec.q[k * dof..(k + 1) * dof].copy_from_slice(&s.q);
                            rec.qdot[k * dof..(k + 1) * dof].copy_from_slice(&s.qdot);
                            hybrid.events.push(PenEvent::LiftOff {
                                time: t,
                                planned: !writing,
                                lambda_n: first.contact.map_or(0.0, |c| c.lambda),
                                stroke: writing.then_some(stroke),
                            });
                            on_paper = false;
                            armed = false;
                            self.set_phase(hybrid, on_paper, writing);
                            continue;
                        }
                        sample = Some(first);
                        u_sample = self.scratch.u_first;
                    }
                    let z = if on_paper {
                        0.0
                    } else {
                        self.height(&hybrid.contact.constraint, &s.q)
                    };
                    armed |= z > ARMED_M;
                    if !on_paper && z < 0.0 && (armed || z < -PENETRATION_M) {
                        let first_arrival = !writing || !arrived;
                        let landed = self
                            .touch_down(hybrid, (tj, h), start, (from, to), k, first_arrival)
                            .map_err(|source| SimError::Dynamics {
                                trial,
                                time: tj,
                                source,
                            })?;
                        // a pen under the paper by round-off that is rising does not land
                        if let Some(end) = landed {
                            s = end;
                            on_paper = true;
                            arrived |= writing;
                        }
                    }
                    self.check(trial, tj + h, &s)?;
                    j += 1;
                }
            }
            let sample = match sample {
                Some(sample) => sample,
                None => {
                    let last = self
                        .evaluate_with::<Modular>(t, &s, v[k], sigma[k])
                        .map_err(|source| SimError::Dynamics {
                            trial,
                            time: t,
                            source,
                        })?;
                    u_sample = self.scratch.u_first;
                    last
                }
            };
            self.scratch.u_first = u_sample;
            let paper = hybrid.contact.constraint;
            self.record_hybrid(
                rec,
                trial,
                k,
                t,
                &sample,
                (v[k], sigma[k]),
                (on_paper, &paper),
            )?;
            last_lambda = sample.contact.map_or(0.0, |c| c.lambda);
            rec.u[k * dof..(k + 1) * dof].copy_from_slice(&u_sample);
        }
        // the next trial starts as the schedule does
        self.arm.contact = Some(hybrid.contact);
        self.arm.pressing = None;
        Ok(())
    }

    /// The plant in the pen's phase: on the paper the constraint, pressed with λ_d where the
    /// schedule writes (a pen that arrived early, on a travel move, is not pressed); in flight
    /// no constraint, but where the schedule writes the law presses all the same, pushing the
    /// pen down to the paper (a controller does not see the contact).
    fn set_phase(&mut self, hybrid: &Hybrid, on_paper: bool, writing: bool) {
        let pressed = Contact {
            lambda_d: if writing {
                hybrid.contact.lambda_d
            } else {
                0.0
            },
            ..hybrid.contact
        };
        self.arm.contact = on_paper.then_some(pressed);
        self.arm.pressing = (!on_paper && writing).then_some(pressed);
    }

    /// A lift-off: the pen put onto the paper exactly (the constraint's drift removed), so
    /// that it leaves from φ = 0.
    fn release(&mut self, hybrid: &mut Hybrid, s: &mut State) {
        let arm = &mut self.arm;
        project(
            &arm.robot,
            &mut arm.ws,
            &hybrid.contact.constraint,
            s,
            &mut hybrid.a,
        );
    }

    /// The pen's height above `paper` at the joint angles `q` (m).
    fn height(&mut self, paper: &PointOnPlane, q: &[f64]) -> f64 {
        let arm = &mut self.arm;
        kinematics::forward_kinematics(&arm.robot, &mut arm.ws, q);
        paper.phi(&arm.ws)
    }

    /// The substep of length `h` from `start` at `t` crossed the paper: finds the touch-down
    /// instant by bisection, applies the plastic impact, and integrates the rest of the
    /// substep on the paper. Returns the state at its end, or `None` for a pen under the paper by
    /// round-off that is rising (no impact).
    #[allow(clippy::too_many_arguments)]
    fn touch_down(
        &mut self,
        hybrid: &mut Hybrid,
        (t, h): (f64, f64),
        start: State,
        (first, last): ((Vector3<f64>, f64), (Vector3<f64>, f64)),
        k: usize,
        first_arrival: bool,
    ) -> Result<Option<State>, SolveError> {
        let between = |a: f64| {
            (
                first.0 + (last.0 - first.0) * a,
                first.1 + (last.1 - first.1) * a,
            )
        };
        let (mut lo, mut hi) = (0.0, 1.0);
        let mut at = start;
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            let mut trial_state = start;
            self.substep_with::<Modular>(
                self.desired_step(t, mid * h),
                mid * h,
                &mut trial_state,
                first,
                between(mid),
            )?;
            let z = self.height(&hybrid.contact.constraint, &trial_state.q);
            if z < 0.0 {
                hi = mid;
            } else {
                lo = mid;
                at = trial_state;
                if z < 1e-13 {
                    break;
                }
            }
        }
        let alpha = lo;
        let time = t + alpha * h;
        let arm = &mut self.arm;
        let mut qdot = at.qdot;
        let impact = plastic_impact(
            &hybrid.contact.constraint,
            &arm.robot,
            &mut arm.ws,
            &at.q,
            &mut qdot,
            &mut hybrid.a,
            &mut hybrid.y,
        )
        .map_err(SolveError::from)?;
        if impact.approach_mps >= 0.0 {
            // under the paper by round-off, and rising: no impact (it would pull the pen down)
            return Ok(None);
        }
        at.qdot = qdot;
        let scheduled = hybrid.schedule[k.min(hybrid.schedule.len() - 1)];
        let delay_s = if scheduled {
            time - stroke_start(&hybrid.schedule, k, self.dt)
        } else {
            // early: before the next stroke
            let next = (k..hybrid.schedule.len())
                .find(|&j| hybrid.schedule[j])
                .unwrap_or(k);
            time - next as f64 * self.dt
        };
        hybrid.events.push(PenEvent::TouchDown {
            time,
            energy_loss_j: impact.energy_loss_j,
            delay_s,
            first: first_arrival,
        });
        self.set_phase(hybrid, true, scheduled);
        // onto the paper exactly, then the rest of the substep constrained
        {
            let arm = &mut self.arm;
            project(
                &arm.robot,
                &mut arm.ws,
                &hybrid.contact.constraint,
                &mut at,
                &mut hybrid.a,
            );
        }
        let rest = (1.0 - alpha) * h;
        if rest > 0.0 {
            self.substep_with::<Modular>(
                self.desired_step(time, rest),
                rest,
                &mut at,
                between(alpha),
                last,
            )?;
            let arm = &mut self.arm;
            project(
                &arm.robot,
                &mut arm.ws,
                &hybrid.contact.constraint,
                &mut at,
                &mut hybrid.a,
            );
        }
        Ok(Some(at))
    }

    /// [`record_sample`] with the phase, and in flight the pen's height and a zero force.
    #[allow(clippy::too_many_arguments)]
    fn record_hybrid(
        &mut self,
        rec: &mut TrialRecord,
        trial: usize,
        k: usize,
        t: f64,
        sample: &TaskSample,
        learned: (Vector3<f64>, f64),
        (on_paper, paper): (bool, &PointOnPlane),
    ) -> Result<(), SimError> {
        record_sample(rec, trial, k, t, sample, learned)?;
        rec.contact_phase[k] = on_paper && sample.contact.is_some();
        if sample.contact.is_none() {
            rec.lambda[k] = 0.0;
            let dof = rec.dof;
            let q = JointVector::from_slice(&rec.q[k * dof..(k + 1) * dof]);
            rec.phi[k] = self.height(paper, &q);
        }
        Ok(())
    }
}
