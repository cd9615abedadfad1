//! The plastic touch-down of the pen (issue 17's impact map), against its defining identities
//! computed independently of it: the pen's normal velocity vanishes, the velocity jump is
//! H^-1 A^T Λ, the kinetic energy lost is ½ (A q̇⁻)² / (A H^-1 A^T), and q̇⁺ is the velocity on
//! the constraint nearest to q̇⁻ in kinetic energy.

use taskilc::Robot;
use taskilc::dynamics::constraint::{PointOnPlane, plastic_impact};
use taskilc::dynamics::{kinetic_energy, mass_matrix};
use taskilc::kinematics::{RobotData, forward_kinematics};
use taskilc::math::random::{Rng, Stream};

fn energy(robot: &Robot, ws: &mut RobotData, q: &[f64], qdot: &[f64]) -> f64 {
    forward_kinematics(robot, ws, q);
    mass_matrix(robot, ws);
    kinetic_energy(ws, qdot)
}

#[test]
fn touch_down_removes_the_normal_velocity_and_its_energy() {
    let robot = Robot::handwriting4();
    let n = robot.dof();
    let paper = PointOnPlane::horizontal(0.0);
    let mut ws = RobotData::new(&robot);
    let mut rng = Rng::new(17, Stream::Sweep, 0);
    for case in 0..50 {
        let q: Vec<f64> = (0..n).map(|_| 0.8 * rng.normal()).collect();
        let before: Vec<f64> = (0..n).map(|_| rng.normal()).collect();
        let mut after = before.clone();
        let (mut a, mut y) = (vec![0.0; n], vec![0.0; n]);
        let impact =
            plastic_impact(&paper, &robot, &mut ws, &q, &mut after, &mut a, &mut y).unwrap();
        // A q̇⁺ = 0, relative to the approach speed
        let normal_after: f64 = a.iter().zip(&after).map(|(a, w)| a * w).sum();
        assert!(
            normal_after.abs() <= 1e-13 * (1.0 + impact.approach_mps.abs()),
            "case {case}"
        );
        // H (q̇⁺ - q̇⁻) = A^T Λ
        let h = ws.mass.clone();
        for i in 0..n {
            let jump: f64 = (0..n).map(|j| h[i * n + j] * (after[j] - before[j])).sum();
            assert!(
                (jump - a[i] * impact.impulse_ns).abs() <= 1e-12 * (1.0 + jump.abs()),
                "case {case}"
            );
        }
        // the energy balance, each side computed on its own
        let lost = energy(&robot, &mut ws, &q, &before) - energy(&robot, &mut ws, &q, &after);
        assert!(
            (lost - impact.energy_loss_j).abs() <= 1e-12 * (1.0 + lost.abs()),
            "case {case}: lost {lost:e} J, formula {:e} J",
            impact.energy_loss_j
        );
        assert!(lost >= -1e-15);
        // the nearest velocity on the constraint in the H metric: any other tangent velocity
        // is farther from q̇⁻ in kinetic energy
        let distance = |w: &[f64], ws: &mut RobotData| {
            let d: Vec<f64> = w.iter().zip(&before).map(|(w, b)| w - b).collect();
            energy(&robot, ws, &q, &d)
        };
        let best = distance(&after, &mut ws);
        for _ in 0..5 {
            // a random tangent direction: r minus its A-component in the Euclidean sense
            let r: Vec<f64> = (0..n).map(|_| rng.normal()).collect();
            let ar: f64 = a.iter().zip(&r).map(|(a, r)| a * r).sum();
            let aa: f64 = a.iter().map(|a| a * a).sum();
            let other: Vec<f64> = (0..n)
                .map(|i| after[i] + 0.1 * (r[i] - a[i] * ar / aa))
                .collect();
            assert!(distance(&other, &mut ws) >= best * (1.0 - 1e-12));
        }
    }
}

#[test]
fn a_pen_already_tangent_loses_nothing() {
    let robot = Robot::handwriting4();
    let n = robot.dof();
    let paper = PointOnPlane::horizontal(0.0);
    let mut ws = RobotData::new(&robot);
    let q = vec![0.3, 0.9, 0.8, 0.6][..n].to_vec();
    let (mut a, mut y) = (vec![0.0; n], vec![0.0; n]);
    // a velocity with no normal part: project once, then again
    let mut qdot = vec![0.2, -0.1, 0.4, 0.3][..n].to_vec();
    plastic_impact(&paper, &robot, &mut ws, &q, &mut qdot, &mut a, &mut y).unwrap();
    let before = qdot.clone();
    let again = plastic_impact(&paper, &robot, &mut ws, &q, &mut qdot, &mut a, &mut y).unwrap();
    assert!(again.energy_loss_j < 1e-30 && again.impulse_ns.abs() < 1e-14);
    for (a, b) in qdot.iter().zip(&before) {
        assert!((a - b).abs() < 1e-15);
    }
}
