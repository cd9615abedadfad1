//! How a valid experiment is integrated ([`Integration`]): the closed loop of the experiment
//! as its linear analyses read it ([`LinearLoop`]), over postures along the desired path, gives
//! the stable RK4 step and so the substeps, the sampled learning update's limit on Φ and the
//! digital loop's stability. With the pen on the paper the stable step is that of the
//! constrained loop (eq. 24 under eq. 26), at postures along the path held on the paper.

use crate::control::digital::{DigitalLoop, digital_loop};
use crate::control::linear::{LinearContact, LinearLoop};
use crate::error::ExperimentError;
use crate::experiment::problem::Experiment;
use crate::kinematics::{self, RobotData};
use crate::learning::convergence::{LearningLimit, learning_limit};
use crate::model::JointVector;
use crate::sim::step_size::{Integration, StableStep, stable_step, stable_step_over, substeps_for};

impl Experiment {
    /// Calls `f` with this experiment's closed loop as its linear analyses read it: the true
    /// robot of [`Mismatch::apply`](crate::world::plant::Mismatch::apply) (the model where that
    /// fails: the rules refuse it), the damping actually used, the friction and the sampling.
    pub fn with_linear_loop<R>(&self, f: impl FnOnce(&LinearLoop) -> R) -> R {
        let plant = self.realities.mismatch.apply(&self.robot).ok();
        let damping = self.damping_values();
        let r = &self.realities;
        let lp = LinearLoop {
            model: &self.robot,
            plant: plant.as_ref().unwrap_or(&self.robot),
            gains: self.gains,
            damping: &damping,
            friction: r.friction.as_ref(),
            sensing: r.sensing.as_ref(),
            digital: r.is_digital(),
            period_s: r
                .controller_period(self.dt)
                .map(|steps| steps as f64 * self.dt),
            dt: self.dt,
            contact: self.contact.map(|c| LinearContact {
                constraint: c.constraint,
                stabilization: c.stabilization,
                project: c.project,
                lifts: c.lift.is_some(),
            }),
        };
        f(&lp)
    }

    /// Postures that follow x_d(t) from q(0) by minimum-norm Newton steps (no self-motion), at 64
    /// instants of [0, T], after q(0) itself.
    pub fn path_postures(&self) -> Vec<JointVector> {
        let robot = &self.robot;
        let mut ws = RobotData::new(robot);
        let mut q = self.q0;
        let duration = self.motion.duration();
        let points = 64;
        let mut postures = vec![q];
        for i in 1..=points {
            let t = duration * i as f64 / points as f64;
            let (target, _) = self.motion.desired(t);
            kinematics::reach_point(robot, &mut ws, &mut q, target, 8, 1e-10);
            postures.push(q);
        }
        postures
    }

    /// The postures the stable step is scanned at: [`path_postures`](Self::path_postures), and
    /// with contact those where the pen writes moved onto the paper as well (on x_d(t) and
    /// φ = 0, [`start_on_path`](Self::start_on_path)'s Newton steps from the path's posture; the
    /// path's posture itself where they fail): a task of x and y alone leaves the pen's height
    /// free, and the constrained loop is linearised on the paper. Free endpoints: `postures`.
    fn step_postures(&self, postures: &[JointVector]) -> Vec<JointVector> {
        let Some(c) = &self.contact else {
            return postures.to_vec();
        };
        let duration = self.motion.duration();
        let last = postures.len().saturating_sub(1).max(1);
        postures
            .iter()
            .enumerate()
            .map(|(i, q)| {
                let t = duration * i as f64 / last as f64;
                let writes = c.lift.is_none() || self.motion.pen_down(t).unwrap_or(true);
                if !writes {
                    return *q;
                }
                let (target, _) = self.motion.desired(t);
                self.reach_on_paper(*q, target, Some(&c.constraint))
                    .unwrap_or(*q)
            })
            .collect()
    }

    /// The stable RK4 step of the closed loop linearised at rest at posture `q` (rad): in an
    /// imperfect world the plant is the true robot and its friction adds its slope at rest to
    /// the damping; a digital controller holds its torque between samples, so between them the
    /// integrated equations have no feedback; with the pen on the paper the loop is the
    /// constrained one of eq. 24 under eq. 26
    /// ([`stable_step`]).
    pub fn stable_step(&self, q: &[f64]) -> StableStep {
        self.with_linear_loop(|lp| stable_step(lp, q))
    }

    /// The least stable step along the desired path, over [`path_postures`](Self::path_postures)
    /// (with contact, those where the pen writes moved onto the paper). The closed loop's
    /// postures differ by their self-motion, so this is an estimate, not a bound.
    pub fn stable_step_along_path(&self) -> StableStep {
        let postures = self.step_postures(&self.path_postures());
        self.with_linear_loop(|lp| stable_step_over(lp, &postures))
    }

    /// The limit the sampled learning update sets on Φ, over the path's postures
    /// ([`LearningLimit`]).
    pub fn learning_limit(&self) -> LearningLimit {
        let postures = self.path_postures();
        self.with_linear_loop(|lp| learning_limit(lp, &postures))
    }

    /// A digital controller's loop stability ([`DigitalLoop`]): `None` for a continuous one,
    /// and with contact, whose constraint the free-arm model does not include (there it would
    /// warn of instabilities the constrained arm does not have).
    pub fn digital_loop(&self) -> Option<DigitalLoop> {
        let postures = self.path_postures();
        self.with_linear_loop(|lp| self.digital_loop_over(lp, &postures))
    }

    /// [`digital_loop`](Self::digital_loop) of `lp` over `postures`: none with contact.
    fn digital_loop_over(&self, lp: &LinearLoop, postures: &[JointVector]) -> Option<DigitalLoop> {
        if self.contact.is_some() {
            return None;
        }
        digital_loop(lp, &self.q0, postures)
    }

    /// The substeps this experiment integrates with, the stable step along its path that chose
    /// them, the sampled learning limit and the digital loop's stability; the refusal (of
    /// `simulation.substeps` or `simulation.dt_s`) when a fixed count is unstable or more than
    /// [`MAX_SUBSTEPS`](crate::sim::step_size::MAX_SUBSTEPS) are needed. Part of
    /// [`Experiment::check`], which callers should prefer: this alone assumes the rest of the
    /// experiment is valid.
    pub fn integration(&self) -> Result<Integration, ExperimentError> {
        // the postures once, for the three estimates
        let postures = self.path_postures();
        let on_paper = self
            .contact
            .is_some()
            .then(|| self.step_postures(&postures));
        self.with_linear_loop(|lp| {
            let stable = stable_step_over(lp, on_paper.as_deref().unwrap_or(&postures));
            let substeps = substeps_for(self.dt, self.substeps, &stable)?;
            Ok(Integration {
                substeps,
                stable,
                learning: learning_limit(lp, &postures),
                digital: self.digital_loop_over(lp, &postures),
            })
        })
    }
}
