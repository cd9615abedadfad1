//! Tests of the parent module.

use super::*;
use crate::control::{FeedbackLaw, TaskGains};
use crate::model::Robot;
use crate::motion::trajectory::{Circle, TimedPath, Timing};
use crate::sim::SimulatorSetup;

/// Four simulators of the paper's arm with different gains, postures and circles.
fn sims() -> Vec<Simulator> {
    (0..4)
        .map(|l| {
            let l = l as f64;
            let robot = Robot::planar4();
            let q0 = JointVector::from_degrees(&[20.0 + 5.0 * l, 70.0, 40.0 - 3.0 * l, 60.0]);
            let mut ws = crate::RobotData::new(&robot);
            crate::kinematics::forward_kinematics(&robot, &mut ws, &q0);
            let radius = 0.03 + 0.01 * l;
            let motion = Arc::new(TimedPath {
                path: Circle {
                    center: ws.task_position() - Vector3::new(radius, 0.0, 0.0),
                    radius,
                },
                timing: Timing::MinJerk,
                duration: 0.4,
            });
            let law = FeedbackLaw {
                gains: TaskGains {
                    k: 10.0 + 4.0 * l,
                    zeta0: 0.5,
                    zeta1: 1.0 + 0.5 * l,
                },
                damping: JointVector::from_slice(&[0.3 + 0.02 * l, 0.2, 0.1, 0.03]),
                gravity_compensation: false,
            };
            Simulator::new(SimulatorSetup {
                max_joint_speed: 1e3,
                ..SimulatorSetup::new(robot, law, motion, q0, (1e-3, 500))
            })
            .unwrap()
        })
        .collect()
}

fn run(pack: &LockstepPack, sims: &[Simulator]) -> Vec<TrialRecord> {
    let n = pack.samples;
    let v: Vec<Vector3<f64>> = (0..n)
        .map(|k| Vector3::new(0.01 * k as f64, -0.2, 0.0))
        .collect();
    let sigma = vec![0.0; n];
    let mut recs: Vec<TrialRecord> = (0..4).map(|_| TrialRecord::new(n, 4)).collect();
    let mut lanes: [Option<LaneTrial<'_, '_>>; LANES] = Default::default();
    for ((lane, sim), rec) in lanes.iter_mut().zip(sims).zip(recs.iter_mut()) {
        *lane = Some(LaneTrial {
            sim,
            trial: 1,
            v: &v,
            sigma: &sigma,
            rec,
        });
    }
    let results = pack.run_trial(&mut lanes);
    assert!(
        results.iter().all(|r| matches!(r, Some(Ok(())))),
        "{results:?}"
    );
    recs
}

#[test]
fn the_portable_and_the_avx_trial_give_the_same_bits() {
    let sims = sims();
    let refs: Vec<&Simulator> = sims.iter().collect();
    let fast = LockstepPack::new(&refs);
    let portable = LockstepPack::new(&refs).portable();
    let (a, b) = (run(&fast, &sims), run(&portable, &sims));
    assert!(a == b, "the two builds differ");
    // and each lane is its simulator alone
    for (mut sim, rec) in sims.into_iter().zip(&a) {
        let n = sim.samples();
        let v: Vec<Vector3<f64>> = (0..n)
            .map(|k| Vector3::new(0.01 * k as f64, -0.2, 0.0))
            .collect();
        let mut alone = TrialRecord::new(n, 4);
        sim.run_trial(1, &v, &vec![0.0; n], &mut alone).unwrap();
        assert!(&alone == rec, "a lane differs from its simulator alone");
    }
}
