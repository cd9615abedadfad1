//! Learners run in lockstep packs (`taskilc::Lockstep`) do exactly what each does alone
//! (`Learner::run_trial`), bit for bit: every record field of every finished trial, every
//! metric, the learned feedforward, every error. Random planar arms of 2 to 8 joints with random gains, postures,
//! paths and learning gains; packs with a case that runs away in a trial while its neighbours
//! go on, a case that cannot be packed (not on the planar kernel), a pack not full, substeps, and cases
//! inactive for a trial.

use nalgebra::{Vector2, Vector3};
use std::sync::Arc;
use taskilc::sim::step_size::Substeps;
use taskilc::{
    DType, Damping, Experiment, JointVector, Learner, Lissajous, Lockstep, Robot, RobotData,
    TaskGains, TimedPath, Timing, TrialRecord, kinematics,
};

/// xorshift, so that the cases are reproducible.
struct Rng(u64);
impl Rng {
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        lo + (hi - lo) * ((self.0 >> 11) as f64 / (1u64 << 53) as f64)
    }
}

fn random_planar(rng: &mut Rng, n: usize) -> Robot {
    let lengths: Vec<f64> = (0..n).map(|_| rng.uniform(0.5, 1.2) / n as f64).collect();
    let coms: Vec<f64> = lengths.iter().map(|l| l * rng.uniform(0.2, 0.8)).collect();
    let masses: Vec<f64> = (0..n).map(|_| rng.uniform(0.2, 1.5)).collect();
    let inertias: Vec<f64> = masses
        .iter()
        .zip(&lengths)
        .map(|(m, l)| m * l * l * rng.uniform(0.03, 0.12))
        .collect();
    Robot::planar(format!("planar{n}"), &lengths, &coms, &masses, &inertias).unwrap()
}

/// A random experiment on `robot`: posture, gains, a small Lissajous figure from the start
/// point, Φ below its bound; `samples` grid points of 1 ms.
fn experiment(rng: &mut Rng, robot: Robot, samples: usize) -> Experiment {
    let n = robot.dof();
    let q0 =
        JointVector::from_degrees(&(0..n).map(|_| rng.uniform(50.0, 90.0)).collect::<Vec<_>>());
    let mut ws = RobotData::new(&robot);
    kinematics::forward_kinematics(&robot, &mut ws, &q0);
    let start = ws.task_position();
    let amplitude = Vector2::new(rng.uniform(0.02, 0.06), rng.uniform(0.02, 0.06));
    let gains = TaskGains {
        k: rng.uniform(5.0, 40.0),
        zeta0: rng.uniform(0.3, 1.0),
        zeta1: rng.uniform(1.0, 3.0),
    };
    let phi =
        taskilc::learning::convergence::phi_bound(gains.k, gains.zeta1) * rng.uniform(0.2, 0.9);
    let dt = 1e-3;
    let duration = (samples - 1) as f64 * dt * 0.8;
    Experiment {
        name: format!("case-{n}"),
        robot,
        q0,
        motion: Arc::new(TimedPath {
            path: Lissajous {
                center: start - Vector3::new(amplitude.x, 0.0, 0.0),
                amplitude,
                harmonics: Vector2::new(1.0, 2.0),
            },
            timing: Timing::MinJerk,
            duration,
        }),
        hold: (samples - 1) as f64 * dt - duration,
        gains,
        damping: Damping::FromInertia,
        learning: Arc::new(DType { phi }),
        trials: 3,
        dt,
        max_joint_speed: 1e3,
        gravity_compensation: false,
        contact: None,
        substeps: Substeps::Auto,
        limits: None,
        realities: Default::default(),
        learning_options: Default::default(),
    }
}

/// Runs `experiments` alone and in lockstep, trial by trial (`active[t][i]`: case i runs its
/// trial t), and asserts the same records, metrics, errors and feedforwards. In lockstep every
/// other case writes a metrics-only record (as sweeps do): its signals are the full record's.
/// Returns how many cases ran in packs.
fn same_alone_and_together(experiments: &[Experiment], active: &[Vec<bool>]) -> usize {
    same_alone_and_together_sharing(experiments, active, false)
}

/// [`same_alone_and_together`], the learners in lockstep sharing the first's desired table
/// when `share` (for experiments of one motion and grid).
fn same_alone_and_together_sharing(
    experiments: &[Experiment],
    active: &[Vec<bool>],
    share: bool,
) -> usize {
    let learners =
        || -> Vec<Learner> { experiments.iter().map(|e| e.learner().unwrap()).collect() };
    let mut alone = learners();
    let shared: Vec<Learner> = if share {
        let table = alone[0].desired_table();
        experiments
            .iter()
            .map(|e| e.learner_sharing(e.check().unwrap(), Some(&table)).unwrap())
            .collect()
    } else {
        learners()
    };
    let mut together = Lockstep::new(shared);
    let mut recs_alone: Vec<TrialRecord> = alone.iter().map(Learner::new_record).collect();
    let mut recs: Vec<TrialRecord> = (together.learners().iter().enumerate())
        .map(|(i, l)| {
            if i % 2 == 0 {
                l.new_record()
            } else {
                l.new_metrics_record()
            }
        })
        .collect();
    assert!(
        recs.len() < 2 || !recs[1].is_full(),
        "a metrics-only record"
    );
    let mut stopped = vec![false; experiments.len()];
    for (t, flags) in active.iter().enumerate() {
        let flags: Vec<bool> = flags.iter().zip(&stopped).map(|(&a, &s)| a && !s).collect();
        let results = together.run_trial(&flags, &mut recs);
        for (i, result) in results.into_iter().enumerate() {
            if !flags[i] {
                assert!(result.is_none(), "case {i} trial {t} was not to run");
                continue;
            }
            let expected = alone[i].run_trial(&mut recs_alone[i]);
            let result = result.expect("an active case runs");
            assert_eq!(result, expected, "case {i}, trial {t}");
            if expected.is_err() {
                stopped[i] = true;
                continue;
            }
            let (r, full) = (&recs[i], &recs_alone[i]);
            if r.is_full() {
                assert!(r == full, "case {i}, trial {t}: records differ");
            } else {
                let same = r.t == full.t && r.dx == full.dx && r.dx_dot == full.dx_dot;
                let joints = r.qdot == full.qdot && r.u == full.u && r.q.is_empty();
                assert!(
                    same && joints,
                    "case {i}, trial {t}: metrics records differ"
                );
                assert!(
                    r.x.is_empty() && r.v.is_empty(),
                    "case {i}: nothing else kept"
                );
            }
            assert!(
                together.learners()[i].feedforward() == alone[i].feedforward(),
                "case {i}, trial {t}: feedforwards differ"
            );
        }
    }
    together.packed()
}

#[test]
fn packs_of_every_size_compute_what_each_case_computes_alone() {
    let mut rng = Rng(0x5eed_1a4e);
    for n in 2..=8 {
        // six cases of n joints: a full pack and a pack of two
        let experiments: Vec<Experiment> = (0..6)
            .map(|_| {
                let robot = random_planar(&mut rng, n);
                experiment(&mut rng, robot, 400)
            })
            .collect();
        let all = vec![vec![true; 6]; 3];
        let packed = same_alone_and_together(&experiments, &all);
        // the automatic substeps may set a stiff case apart from the others
        assert!(packed >= 4, "{n} joints: {packed} cases packed");
    }
}

#[test]
fn lanes_that_share_one_desired_table_compute_what_each_computes_alone() {
    // one arm and path, four gains and learning gains: the pack reads one table for all lanes
    let mut rng = Rng(0x7ab1e);
    let robot = random_planar(&mut rng, 4);
    let base = experiment(&mut rng, robot, 400);
    let experiments: Vec<Experiment> = (0..4)
        .map(|i| {
            let mut e = base.clone();
            e.gains.k *= 1.0 + 0.2 * i as f64;
            e.gains.zeta1 *= 1.0 + 0.1 * i as f64;
            e.learning = Arc::new(DType {
                phi: e.phi_bound() * (0.3 + 0.1 * i as f64),
            });
            e
        })
        .collect();
    let packed = same_alone_and_together_sharing(&experiments, &vec![vec![true; 4]; 3], true);
    assert_eq!(packed, 4);
}

#[test]
fn a_case_that_runs_away_leaves_its_lane_and_the_others_go_on() {
    let mut rng = Rng(77);
    let mut experiments: Vec<Experiment> = (0..4)
        .map(|_| {
            let robot = random_planar(&mut rng, 4);
            experiment(&mut rng, robot, 600)
        })
        .collect();
    // case 1 stops in trial 1 (its joints pass 0.05 rad/s), case 2 in trial 2 (a learning gain
    // far beyond its bound makes the second trial run away)
    experiments[1].max_joint_speed = 0.05;
    experiments[2].learning = Arc::new(DType { phi: 5e4 });
    experiments[2].max_joint_speed = 20.0;
    let all = vec![vec![true; 4]; 3];
    let learners: Vec<Learner> = experiments.iter().map(|e| e.learner().unwrap()).collect();
    let mut check = Lockstep::new(learners);
    let mut recs: Vec<TrialRecord> = check.learners().iter().map(Learner::new_record).collect();
    let first = check.run_trial(&[true; 4], &mut recs);
    assert!(
        first[1].as_ref().unwrap().is_err(),
        "case 1 runs away in trial 1"
    );
    assert!(
        first
            .iter()
            .enumerate()
            .all(|(i, r)| i == 1 || r.as_ref().unwrap().is_ok()),
        "{first:?}"
    );
    let second = check.run_trial(&[true, false, true, true], &mut recs);
    assert!(
        second[2].as_ref().unwrap().is_err(),
        "case 2 runs away in trial 2"
    );
    assert_eq!(same_alone_and_together(&experiments, &all), 4);
}

#[test]
fn unpackable_cases_inactive_lanes_and_substeps() {
    let mut rng = Rng(4242);
    let mut experiments: Vec<Experiment> = (0..3)
        .map(|_| {
            let robot = random_planar(&mut rng, 3);
            experiment(&mut rng, robot, 300)
        })
        .collect();
    // gravity compensation takes the arm off the planar kernel: it runs alone beside the pack
    let mut other = experiment(&mut rng, Robot::planar4(), 300);
    other.gravity_compensation = true;
    experiments.insert(1, other);
    // substeps: three cases of three substeps share a pack, apart from the single-step one
    for e in experiments.iter_mut().skip(2) {
        e.substeps = Substeps::Fixed(3);
    }
    experiments.push({
        let robot = random_planar(&mut rng, 3);
        let mut e = experiment(&mut rng, robot, 300);
        e.substeps = Substeps::Fixed(3);
        e
    });
    let active = vec![
        vec![true, true, true, true, true],
        vec![true, true, false, true, true],
        vec![false, true, true, true, true],
    ];
    assert_eq!(same_alone_and_together(&experiments, &active), 3);
}
