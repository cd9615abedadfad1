//! The learning loop ([`Learner`]): a trial with the current feedforward v_n (and σ_n), then the
//! learning update of eq. 3 / eq. 23 (and eq. 27) for the next.

use crate::error::ExperimentError;
use crate::experiment::problem::Experiment;
use crate::learning::lifted::LiftedPlant;
use crate::learning::model_based::ModelStep;
use crate::learning::{FeedforwardError, ForceLearning, LearningLaw, Updater};
use crate::model::{JointLimits, JointVector};
use crate::record::{TrialMetrics, TrialRecord};
use crate::sim::step_size::Integration;
use crate::sim::{
    Contact, Linearization, LinearizeError, LinearizeOptions, SimError, Simulator, SimulatorSetup,
};
use nalgebra::Vector3;
use std::sync::Arc;

impl Experiment {
    /// The learning loop for this experiment, with v_1 = 0.
    pub fn learner(&self) -> Result<Learner, ExperimentError> {
        let integration = self.check()?;
        self.learner_with(integration)
    }

    /// [`learner`](Self::learner) with the [`Integration`] that [`check`](Self::check) returned
    /// for this experiment (a valid one: nothing is checked again), for callers that build many
    /// learners or have checked already.
    pub fn learner_with(&self, integration: Integration) -> Result<Learner, ExperimentError> {
        self.learner_sharing(integration, None)
    }

    /// [`learner_with`](Self::learner_with), its simulator reading the desired motion from
    /// `table` (from [`Learner::desired_table`] of a learner of an experiment with the same
    /// motion and grid: one that differs from this only in `[control]` and `[learning]`)
    /// rather than computing it ([`SimulatorSetup::table`]).
    pub fn learner_sharing(
        &self,
        integration: Integration,
        table: Option<&crate::sim::DesiredTable>,
    ) -> Result<Learner, ExperimentError> {
        let law = self.feedback_law();
        let contact = self.contact.map(|c| Contact {
            constraint: c.constraint,
            stabilization: c.stabilization,
            lambda_d: c.lambda_d,
            project: c.project,
        });
        let force = self.force_learning();
        let samples = self.samples();
        let saturation = self.saturation();
        // a pen that lifts between strokes: its schedule, on the grid
        let schedule: Option<Vec<bool>> = self.contact.and_then(|c| c.lift).map(|_| {
            (0..samples)
                .map(|k| self.motion.pen_down(k as f64 * self.dt).unwrap_or(true))
                .collect()
        });
        let setup = SimulatorSetup {
            contact,
            max_joint_speed: self.max_joint_speed,
            substeps: integration.substeps,
            torque_limits: saturation,
            realities: self.realities.clone(),
            pen_schedule: schedule.clone(),
            table: table.cloned(),
            ..SimulatorSetup::new(
                self.robot.clone(),
                law,
                self.motion.clone(),
                self.q0,
                (self.dt, samples),
            )
        };
        let sim =
            Simulator::new(setup).map_err(|e| ExperimentError::about("plant", e.to_string()))?;
        // a model-based law linearises the nominal model, not the world it runs in
        let model = match self.learning.model_based() {
            Some(_) if self.realities.model() != self.realities => {
                let nominal = Experiment {
                    realities: self.realities.model(),
                    ..self.clone()
                };
                Some(Box::new(nominal.learner_sharing(integration, None)?.sim))
            }
            _ => None,
        };
        Ok(Learner {
            model,
            linearization: None,
            last_step: None,
            integration,
            sim,
            law: self.learning.clone(),
            force,
            updater: self.updater()?,
            v: vec![Vector3::zeros(); samples],
            sigma: vec![0.0; samples],
            trials_done: 0,
            motion_end: self.motion.duration(),
            limits: self.limits.clone(),
            saturation,
            // with a lifting pen, σ learns only where the schedule has it write: elsewhere the
            // update sees λ = λ_d. Where a late pen is still in the air on a stroke it learns
            // from λ = 0: σ grows the pressing there until the pen lands on time (holding σ
            // instead leaves it late for good), and unwinds once it does
            masked_lambda: if schedule.is_some() {
                vec![0.0; samples]
            } else {
                Vec::new()
            },
            force_mask: schedule,
        })
    }

    /// The lifted model a model-based law learns with after trial `trial` was run with the
    /// learned signals `(v, σ)`: the nominal model ([`Realities::model`](crate::Realities::model))
    /// linearised about its own trial with them from q(0). For learning from a logged trial.
    pub fn model_plant(
        &self,
        trial: usize,
        (v, sigma): (&[Vector3<f64>], &[f64]),
    ) -> Result<LiftedPlant, RunError> {
        let nominal = Experiment {
            realities: self.realities.model(),
            ..self.clone()
        };
        let mut learner = nominal.learner()?;
        let zeros;
        let sigma = if sigma.is_empty() {
            zeros = vec![0.0; v.len()];
            &zeros
        } else {
            sigma
        };
        let mut lin = empty_linearization();
        linearize_model(
            &mut learner.sim,
            &mut lin,
            trial,
            (v, sigma),
            self.force_learning().is_some(),
        )?;
        Ok(lin.plant)
    }

    /// Runs every trial, calling `on_trial` after each, and returns all records.
    pub fn run(
        &self,
        on_trial: impl FnMut(&TrialRecord, &TrialMetrics),
    ) -> Result<Vec<TrialRecord>, RunError> {
        let integration = self.check()?;
        self.run_with(integration, on_trial)
    }

    /// [`run`](Self::run) with the [`Integration`] that [`check`](Self::check) returned for this
    /// experiment, as [`learner_with`](Self::learner_with) takes it: the rules are not checked
    /// again (the memory the records take still is).
    pub fn run_with(
        &self,
        integration: Integration,
        mut on_trial: impl FnMut(&TrialRecord, &TrialMetrics),
    ) -> Result<Vec<TrialRecord>, RunError> {
        crate::experiment::rules::recorded_bytes(self)?;
        let mut learner = self.learner_with(integration)?;
        let mut records = Vec::with_capacity(self.trials);
        for _ in 0..self.trials {
            let mut rec = learner.new_record();
            let m = learner.run_trial(&mut rec)?;
            on_trial(&rec, &m);
            records.push(rec);
        }
        Ok(records)
    }
}

/// Either the experiment was invalid or a trial failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RunError {
    /// Invalid experiment.
    #[error(transparent)]
    Experiment(#[from] ExperimentError),
    /// A trial stopped.
    #[error(transparent)]
    Simulation(#[from] SimError),
}

/// The learning loop: runs a trial with the current v_n, then applies the learning law.
#[derive(Debug)]
pub struct Learner {
    /// A model-based law's nominal model, when the simulator's world is not it (else the
    /// simulator is linearised).
    model: Option<Box<Simulator>>,
    /// Its last linearisation, whose storage the next reuses.
    linearization: Option<Box<Linearization>>,
    last_step: Option<ModelStep>,
    integration: Integration,
    pub(super) sim: Simulator,
    law: Arc<dyn LearningLaw>,
    force: Option<ForceLearning>,
    updater: Updater,
    pub(super) v: Vec<Vector3<f64>>,
    pub(super) sigma: Vec<f64>,
    pub(super) trials_done: usize,
    motion_end: f64,
    limits: Option<JointLimits>,
    saturation: Option<JointVector>,
    force_mask: Option<Vec<bool>>,
    masked_lambda: Vec<f64>,
}

impl Learner {
    /// How the trials are integrated: the substeps and the stable step that chose them.
    pub fn integration(&self) -> Integration {
        self.integration
    }

    /// A zeroed record that fits this learner's grid.
    pub fn new_record(&self) -> TrialRecord {
        let mut rec = TrialRecord::new(self.sim.samples(), self.sim.robot().dof());
        if self.sim.is_imperfect() {
            rec.dx_meas = vec![Vector3::zeros(); rec.len()];
            rec.dx_dot_meas = vec![Vector3::zeros(); rec.len()];
        }
        self.fit(rec)
    }

    /// `rec` given this learner's task and pen schedule.
    fn fit(&self, mut rec: TrialRecord) -> TrialRecord {
        rec.task = self.sim.robot().task();
        let (motion, dt) = (self.sim.motion(), self.sim.dt());
        if motion.pen_down(0.0).is_some() {
            rec.pen_down = (0..rec.len())
                .map(|k| motion.pen_down(k as f64 * dt).unwrap_or(true))
                .collect();
        }
        rec
    }

    /// Its simulator's desired table, for learners of the same motion and grid to share
    /// ([`Experiment::learner_sharing`]).
    pub fn desired_table(&self) -> crate::sim::DesiredTable {
        self.sim.desired_table()
    }

    /// A zeroed record that holds only what the learning update and the metrics read
    /// ([`TrialRecord::for_metrics`]; q kept when joint limits are checked), for runs that keep
    /// only metrics, such as sweeps: the trials, learned signals and metrics are those a
    /// [`new_record`](Self::new_record) gives. In an imperfect world or with a pen that lifts
    /// between strokes, whose simulators read the record back, it is a full one.
    pub fn new_metrics_record(&self) -> TrialRecord {
        if self.sim.reads_record_back() {
            return self.new_record();
        }
        self.fit(TrialRecord::for_metrics(
            self.sim.samples(),
            self.sim.robot().dof(),
            self.limits.is_some(),
        ))
    }

    /// The feedforward the next trial will use (N, one value per sample).
    pub fn feedforward(&self) -> &[Vector3<f64>] {
        &self.v
    }

    /// Replaces the feedforward (for warm starts, or a v_n learned on a real robot): one finite
    /// value per grid sample, else refused and the feedforward kept.
    pub fn set_feedforward(&mut self, v: &[Vector3<f64>]) -> Result<(), FeedforwardError> {
        crate::learning::check_feedforward(v, self.v.len(), self.sim.robot().task().dim())?;
        self.v.copy_from_slice(v);
        Ok(())
    }

    /// The learned force correction σ the next trial will use (N, eq. 27); zeros without contact.
    pub fn force_correction(&self) -> &[f64] {
        &self.sigma
    }

    /// The former name of [`force_correction`](Self::force_correction).
    #[deprecated(note = "renamed `force_correction`, after the force correction sigma_n")]
    pub fn force_feedforward(&self) -> &[f64] {
        self.force_correction()
    }

    /// What the pen did in the last trial, with a pen that lifts between strokes: its
    /// touch-downs (with the impact's energy loss and the delay for the stroke) and lift-offs
    /// (planned at a stroke's end, or where the contact force turned negative).
    pub fn pen_events(&self) -> &[crate::sim::PenEvent] {
        self.sim.pen_events()
    }

    /// Trials run so far.
    pub fn trials_done(&self) -> usize {
        self.trials_done
    }

    /// The simulator (robot, feedback law, grid).
    pub fn simulator(&mut self) -> &mut Simulator {
        &mut self.sim
    }

    /// Runs the next trial into `rec` (preallocated, see [`new_record`](Self::new_record)),
    /// then updates v by the learning law (and σ by eq. 27 with contact). Does not allocate.
    pub fn run_trial(&mut self, rec: &mut TrialRecord) -> Result<TrialMetrics, SimError> {
        let trial = self.trials_done + 1;
        self.sim.run_trial(trial, &self.v, &self.sigma, rec)?;
        self.learn_from_trial(trial, rec)
    }

    /// What the model-based law's last update did (its solve, its step): `None` for other laws
    /// or before the first update.
    pub fn last_model_step(&self) -> Option<ModelStep> {
        self.last_step
    }

    /// After trial number `trial` ran into `rec`: updates v (and σ) by the learning law and
    /// returns the trial's metrics. A model-based law first linearises the nominal model
    /// about its own trial with the same v and σ from q(0); that can fail as a trial does.
    pub(super) fn learn_from_trial(
        &mut self,
        trial: usize,
        rec: &TrialRecord,
    ) -> Result<TrialMetrics, SimError> {
        let (dx, dx_dot) = rec.learning_errors();
        let lambda: &[f64] = match (&self.force_mask, &self.force) {
            (Some(mask), Some(f)) => {
                for ((m, l), &down) in self.masked_lambda.iter_mut().zip(&rec.lambda).zip(mask) {
                    *m = if down { *l } else { f.lambda_d };
                }
                &self.masked_lambda
            }
            _ => &rec.lambda,
        };
        if self.law.model_based().is_some() {
            let lin = self
                .linearization
                .get_or_insert_with(|| Box::new(empty_linearization()));
            match self.model.as_deref_mut() {
                Some(model) => linearize_model(
                    model,
                    lin,
                    trial,
                    (&self.v, &self.sigma),
                    self.force.is_some(),
                )?,
                // the plant is the model, and `rec` its trial with this v and σ
                None => linearized(
                    self.sim.linearize_about(
                        lin,
                        rec,
                        (&self.v, &self.sigma),
                        self.force.is_some(),
                        &LinearizeOptions::for_learning(),
                    ),
                    trial,
                )?,
            }
            self.last_step = self.updater.update_with_model(
                self.law.as_ref(),
                self.force.as_ref(),
                &lin.plant,
                &mut self.v,
                &mut self.sigma,
                (dx, dx_dot),
                lambda,
            );
        } else {
            self.updater.update(
                self.law.as_ref(),
                self.force.as_ref(),
                &mut self.v,
                &mut self.sigma,
                dx,
                dx_dot,
                lambda,
            );
        }
        self.trials_done = trial;
        let mut metrics = rec.metrics(self.motion_end);
        metrics.limits = (self.limits.as_ref()).map(|l| rec.limit_metrics(l, self.sim.dt()));
        metrics.saturation_s = self
            .saturation
            .as_ref()
            .map(|l| rec.saturation_time(l, self.sim.dt()));
        if self.force_mask.is_some() {
            metrics.pen = Some(crate::record::PenMetrics {
                rms_stroke_error_m: rec.rms_error_where(true),
                rms_travel_error_m: rec.rms_error_where(false),
                missed_strokes: rec.missed_strokes(),
                ..crate::sim::pen_metrics(self.sim.pen_events())
            });
        }
        Ok(metrics)
    }
}

/// A linearisation with no storage yet, for [`linearize_model`] to fill.
fn empty_linearization() -> Linearization {
    Linearization {
        plant: LiftedPlant::new(0, 0, 0, 0),
        inputs: Vec::new(),
        outputs: Vec::new(),
        states: Vec::new(),
        period: 1,
    }
}

/// The lifted model a model-based law learns with, into `lin` (its storage reused from the
/// trial before): `model` linearised about its own trial `trial` with the learned signals
/// `(v, σ)` from its start, by [`LinearizeOptions::for_learning`] (every 20th controller
/// sample differenced, cubic between: within 0.06 % of the exact G on the paper's
/// experiments). Its failure is the trial's.
pub(crate) fn linearize_model(
    model: &mut Simulator,
    lin: &mut Linearization,
    trial: usize,
    (v, sigma): (&[Vector3<f64>], &[f64]),
    learns_force: bool,
) -> Result<(), SimError> {
    let start = model.start();
    let options = LinearizeOptions::for_learning();
    linearized(
        model.linearize_into(lin, trial, &start, (v, sigma), learns_force, &options),
        trial,
    )
}

/// A linearisation's failure as the trial's.
fn linearized(result: Result<(), LinearizeError>, trial: usize) -> Result<(), SimError> {
    match result {
        Ok(()) => Ok(()),
        Err(LinearizeError::Dynamics { time, source }) => Err(SimError::Dynamics {
            trial,
            time,
            source,
        }),
        Err(e) => unreachable!("refused by the experiment's rules: {e}"),
    }
}
