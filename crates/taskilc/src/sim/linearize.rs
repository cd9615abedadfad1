//! The closed loop linearised about a trial: the lifted plant G of
//! [`learning::lifted`](crate::learning::lifted) for this simulator's robot, world and grid.
//!
//! The trial is replayed on the controller's samples through the imperfect world's
//! per-sample step (the ideal world is the imperfect world with nothing imperfect): the
//! controller of eq. 2 (eq. 26 with the pen on the paper) on the nominal model, the plant
//! (mismatched, with friction, saturated) integrated by the simulator's RK4 substeps, the pen's
//! constraint with its stabilisation and projection. Each sample's map
//! `(s_j, z_j, z_{j+1}) -> (s_{j+1}, y_j)` is then differentiated by central differences, one
//! column per state and input coordinate: A_j, B_j, F_j, C_j, D_j are the derivatives of the
//! very arithmetic a trial runs, to the differences' accuracy (about 1e-9 relative with steps
//! of 1e-5), not of a second model of it.
//!
//! The linearisation sees the world without its randomness: sensor readings exact (no noise,
//! quantisation), the disturbance of the trial given held as it was. Sensor delay and a
//! differenced velocity estimate add state the lifted plant does not carry, and a pen that
//! lifts switches its dynamics: those are refused.

use crate::learning::lifted::LiftedPlant;
use crate::model::State;
use crate::sim::imperfect_world::ImperfectWorld;
use crate::sim::simulator::Simulator;
use crate::sim::stage::SolveError;
use crate::world::Realities;
use crate::world::sensing::VelocityEstimate;
use nalgebra::Vector3;

/// Why a simulator's trial cannot be linearised.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LinearizeError {
    /// A pen that lifts between strokes: the contact switches.
    #[error(
        "contact.lift: a pen that lifts switches its dynamics at every landing; the certificate covers a pen held on the paper or none"
    )]
    PenLifts,
    /// The sensors delay their readings.
    #[error(
        "sensing.delay_samples = {0}: a delayed reading adds state the certificate does not model"
    )]
    SensorDelay(usize),
    /// The speed is estimated by differences.
    #[error(
        "sensing.velocity = \"difference\": the estimate's memory adds state the certificate does not model"
    )]
    VelocityEstimate,
    /// The learned signals do not fit the grid.
    #[error("the learned signals have {got} samples, the grid {expected}")]
    Signals {
        /// Samples given.
        got: usize,
        /// Grid samples.
        expected: usize,
    },
    /// The closed loop could not be evaluated along the trial.
    #[error("t = {time:.4} s: {source}")]
    Dynamics {
        /// Time within the trial (s).
        time: f64,
        /// The failure.
        source: SolveError,
    },
}

/// A trial linearised: its lifted plant and the reference it was linearised about.
#[derive(Clone, Debug)]
pub struct Linearization {
    /// G: δy = G δz on the controller's samples.
    pub plant: LiftedPlant,
    /// The reference input z_j = (v, σ) per controller sample, sample-major.
    pub inputs: Vec<f64>,
    /// The reference output y_j = (Δx, Δx-dot, λ) per controller sample, as the learning
    /// reads it.
    pub outputs: Vec<f64>,
    /// The reference states (q, q-dot) at the controller samples.
    pub states: Vec<State>,
    /// Grid steps per controller sample.
    pub period: usize,
}

/// Relative step of the central differences.
const STEP: f64 = 1e-5;

impl Simulator {
    /// Linearises trial number `trial` (its disturbance is that trial's), run from `start` with
    /// the learned signals `v`, `sigma` on the grid, about its own motion: see the
    /// [module documentation](self). `learns_force`: σ is an input (eq. 27 learns it).
    pub fn linearize(
        &mut self,
        trial: usize,
        start: &State,
        (v, sigma): (&[Vector3<f64>], &[f64]),
        learns_force: bool,
    ) -> Result<Linearization, LinearizeError> {
        self.linearizable()?;
        let n = self.core.samples;
        if v.len() != n || sigma.len() != n {
            return Err(LinearizeError::Signals {
                got: v.len().min(sigma.len()),
                expected: n,
            });
        }
        // the simulator's own imperfect world, given back after; or the ideal one
        let own = self.imperfect.take();
        let kept = own.is_some();
        let mut world = match own {
            Some(world) => world,
            None => ImperfectWorld::new(&self.core.arm, &Realities::default(), self.core.dt, n)
                .expect("the ideal world's plant is the nominal robot"),
        };
        let result = self.linearize_in(&mut world, trial, start, (v, sigma), learns_force);
        if kept {
            self.imperfect = Some(world);
        }
        result
    }

    /// Whether [`linearize`](Self::linearize) can linearise this simulator's trials: refused
    /// for a pen that lifts, a sensor that delays its readings or differences the angles.
    pub fn linearizable(&self) -> Result<(), LinearizeError> {
        if self.hybrid.is_some() {
            return Err(LinearizeError::PenLifts);
        }
        if let Some((sensing, _)) = self.imperfect.as_ref().and_then(|w| w.digital()) {
            if sensing.delay_samples > 0 {
                return Err(LinearizeError::SensorDelay(sensing.delay_samples));
            }
            if !matches!(sensing.velocity, VelocityEstimate::Exact) {
                return Err(LinearizeError::VelocityEstimate);
            }
        }
        Ok(())
    }

    fn linearize_in(
        &mut self,
        world: &mut ImperfectWorld,
        trial: usize,
        start: &State,
        (v, sigma): (&[Vector3<f64>], &[f64]),
        learns_force: bool,
    ) -> Result<Linearization, LinearizeError> {
        let core = &mut self.core;
        core.fill_disturbance(world, trial);
        let (n, dt) = (core.samples, core.dt);
        let r = world.digital().map_or(1, |(_, r)| r);
        let points = (n - 1) / r + 1;
        let dim = core.arm.robot.task().dim();
        let dof = start.dof();
        let contact = core.arm.contact.is_some();
        let (nx, nz, ny) = (
            2 * dof,
            dim + usize::from(learns_force),
            2 * dim + usize::from(contact),
        );
        let mut inputs = vec![0.0; points * nz];
        for j in 0..points {
            for c in 0..dim {
                inputs[j * nz + c] = v[j * r][c];
            }
            if learns_force {
                inputs[j * nz + dim] = sigma[j * r];
            }
        }
        let signal = |z: &[f64]| {
            let mut w = Vector3::zeros();
            w.as_mut_slice()[..dim].copy_from_slice(&z[..dim]);
            (w, if learns_force { z[dim] } else { 0.0 })
        };
        let fail = |j: usize| {
            move |source| LinearizeError::Dynamics {
                time: (j * r) as f64 * dt,
                source,
            }
        };
        // the reference: the trial replayed
        let mut outputs = vec![0.0; points * ny];
        let mut states = Vec::with_capacity(points);
        let mut s = *start;
        for j in 0..points {
            states.push(s);
            let now = signal(&inputs[j * nz..]);
            let next = if j + 1 < points {
                signal(&inputs[(j + 1) * nz..])
            } else {
                now
            };
            core.controller_step(
                world,
                j,
                &mut s,
                now,
                next,
                &mut outputs[j * ny..(j + 1) * ny],
                dim,
            )
            .map_err(fail(j))?;
        }
        // each sample's map differentiated
        let mut plant = LiftedPlant::new(nx, nz, ny, points);
        let (mut a, mut b, mut f) = (vec![0.0; nx * nx], vec![0.0; nx * nz], vec![0.0; nx * nz]);
        let (mut c, mut d) = (vec![0.0; ny * nx], vec![0.0; ny * nz]);
        let (mut y_plus, mut y_minus) = (vec![0.0; ny], vec![0.0; ny]);
        let mut z_now = vec![0.0; nz];
        let mut z_next = vec![0.0; nz];
        let get = |s: &State, i: usize| if i < dof { s.q[i] } else { s.qdot[i - dof] };
        for j in 0..points {
            let last = j + 1 == points;
            z_now.copy_from_slice(&inputs[j * nz..(j + 1) * nz]);
            if !last {
                z_next.copy_from_slice(&inputs[(j + 1) * nz..(j + 2) * nz]);
            }
            // one evaluation of the sample's map, perturbed
            let mut eval =
                |s0: State, zn: &[f64], zx: &[f64], y: &mut [f64]| -> Result<State, SolveError> {
                    let mut s = s0;
                    let (now, next) = (signal(zn), if last { signal(zn) } else { signal(zx) });
                    core.controller_step(world, j, &mut s, now, next, y, dim)?;
                    Ok(s)
                };
            for i in 0..nx {
                let x = get(&states[j], i);
                let h = STEP * x.abs().max(1.0);
                let (mut sp, mut sm) = (states[j], states[j]);
                if i < dof {
                    sp.q[i] = x + h;
                    sm.q[i] = x - h;
                } else {
                    sp.qdot[i - dof] = x + h;
                    sm.qdot[i - dof] = x - h;
                }
                let ep = eval(sp, &z_now, &z_next, &mut y_plus).map_err(fail(j))?;
                let em = eval(sm, &z_now, &z_next, &mut y_minus).map_err(fail(j))?;
                for row in 0..nx {
                    a[row * nx + i] = (get(&ep, row) - get(&em, row)) / (2.0 * h);
                }
                for row in 0..ny {
                    c[row * nx + i] = (y_plus[row] - y_minus[row]) / (2.0 * h);
                }
            }
            for which in 0..2 {
                if which == 1 && last {
                    break;
                }
                for col in 0..nz {
                    let base = if which == 0 { z_now[col] } else { z_next[col] };
                    let h = STEP * base.abs().max(1.0);
                    let (mut np, mut nm) = (z_now.clone(), z_now.clone());
                    let (mut xp, mut xm) = (z_next.clone(), z_next.clone());
                    if which == 0 {
                        np[col] = base + h;
                        nm[col] = base - h;
                    } else {
                        xp[col] = base + h;
                        xm[col] = base - h;
                    }
                    let ep = eval(states[j], &np, &xp, &mut y_plus).map_err(fail(j))?;
                    let em = eval(states[j], &nm, &xm, &mut y_minus).map_err(fail(j))?;
                    let m = if which == 0 { &mut b } else { &mut f };
                    for row in 0..nx {
                        m[row * nz + col] = (get(&ep, row) - get(&em, row)) / (2.0 * h);
                    }
                    if which == 0 {
                        for row in 0..ny {
                            d[row * nz + col] = (y_plus[row] - y_minus[row]) / (2.0 * h);
                        }
                    }
                }
            }
            if !last {
                plant.set_step(j, &a, &b, &f);
            }
            plant.set_output(j, &c, &d);
        }
        Ok(Linearization {
            plant,
            inputs,
            outputs,
            states,
            period: r,
        })
    }
}
