//! The pen's unilateral contact (sim/hybrid.rs) with no control at all: the hand-writing robot
//! falls under gravity until its pen hits the paper. Energy is conserved in flight, the impact
//! takes exactly the plastic loss, and on the paper the constraint does no work.

use nalgebra::Vector3;
use std::sync::Arc;
use taskilc::control::{FeedbackLaw, TaskGains};
use taskilc::dynamics::constraint::{PointOnPlane, Stabilization};
use taskilc::dynamics::{kinetic_energy, mass_matrix, potential_energy};
use taskilc::kinematics::{RobotData, forward_kinematics};
use taskilc::motion::strokes::Strokes;
use taskilc::motion::trajectory::DesiredMotion;
use taskilc::sim::{Contact, PenEvent, Simulator, SimulatorSetup};
use taskilc::{JointVector, Robot, TrialRecord};

#[test]
fn a_falling_pen_loses_only_the_impact() {
    let robot = Robot::handwriting4();
    let n = robot.dof();
    // no feedback, no damping, no pressing: only gravity and the paper act
    let law = FeedbackLaw {
        gains: TaskGains {
            k: 0.0,
            zeta0: 0.0,
            zeta1: 0.0,
        },
        damping: JointVector::zeros(n),
        gravity_compensation: false,
    };
    let paper = PointOnPlane::horizontal(0.0);
    let contact = Contact {
        constraint: paper,
        stabilization: Stabilization {
            omega: 50.0,
            zeta: 1.0,
        },
        lambda_d: 0.0,
        project: false,
    };
    let v = |x: f64, y: f64| Vector3::new(x, y, 0.0);
    let motion: Arc<dyn DesiredMotion> = Arc::new(
        Strokes::with_corners(
            "text",
            &[vec![v(0.0, 0.2), v(0.0, 0.21)]],
            0.02,
            true,
            30.0,
            1e-3,
        )
        .unwrap(),
    );
    // the pen 2 cm above the paper, at rest
    let q0 = JointVector::from_degrees(&[90.0, 35.0, -100.0, 0.0]);
    let mut ws = RobotData::new(&robot);
    forward_kinematics(&robot, &mut ws, &q0);
    let height = paper.phi(&ws);
    assert!(height > 0.01, "{height}");
    let (dt, samples) = (1e-4, 4000);
    // the schedule never writes: the pen may touch down, and rests where it lands
    let mut sim = Simulator::new(SimulatorSetup {
        contact: Some(contact),
        max_joint_speed: 1e3,
        substeps: 2,
        pen_schedule: Some(vec![false; samples]),
        ..SimulatorSetup::new(robot.clone(), law, motion, q0, (dt, samples))
    })
    .unwrap();
    let mut rec = TrialRecord::new(samples, n);
    let zero_v = vec![Vector3::zeros(); samples];
    sim.run_trial(1, &zero_v, &vec![0.0; samples], &mut rec)
        .unwrap();
    let touch = sim
        .pen_events()
        .iter()
        .find_map(|e| match e {
            PenEvent::TouchDown {
                time,
                energy_loss_j,
                ..
            } => Some((*time, *energy_loss_j)),
            _ => None,
        })
        .expect("the pen reaches the paper");
    let mut energy = |k: usize| {
        let (q, qdot) = (rec.q_at(k), rec.qdot_at(k));
        forward_kinematics(&robot, &mut ws, q);
        mass_matrix(&robot, &mut ws);
        kinetic_energy(&ws, qdot) + potential_energy(&robot, &ws)
    };
    let k_touch = (touch.0 / dt) as usize;
    let e0 = energy(0);
    // in flight: conserved to the integrator's error
    let flight = (0..k_touch)
        .map(|k| (energy(k) - e0).abs())
        .fold(0.0, f64::max);
    assert!(flight < 1e-9, "energy drifts {flight:e} J in flight");
    // across the impact: the plastic loss, and nothing else, within the integration error of
    // the two samples around it
    let after = energy(k_touch + 1);
    let lost = e0 - after;
    assert!(touch.1 > 1e-4, "a real impact: {} J", touch.1);
    assert!(
        (lost - touch.1).abs() < 1e-6 * touch.1 + 1e-9,
        "lost {lost:e} J, the impact {:e} J",
        touch.1
    );
    // afterwards the robot slides and the pen may bounce: every later loss is an impact's, and
    // on the paper the constraint does no work (the stabilisation's round-off aside)
    let losses: f64 = sim
        .pen_events()
        .iter()
        .filter_map(|e| match e {
            PenEvent::TouchDown { energy_loss_j, .. } => Some(*energy_loss_j),
            _ => None,
        })
        .sum();
    let end = energy(samples - 1);
    assert!(
        ((e0 - end) - losses).abs() < 1e-6 * losses + 1e-8,
        "lost {:e} J in all, the impacts {losses:e} J",
        e0 - end
    );
    assert!(!rec.contact_phase[0]);
}
