//! The reduced chain against the file itself: the kinetic and potential energy of every URDF
//! link, each placed by its own walk down the tree (4 × 4 transforms, joints off the chain at
//! zero) and differentiated numerically, must equal ½ q̇ᵀ H(q) q̇ and the potential whose
//! gradient is taskilc's gravity torque. Nothing of the loader's merging or frame bookkeeping is
//! used by the reference side.

use nalgebra::{Matrix3, Matrix4, Rotation3, Unit, Vector3};
use std::collections::HashMap;
use taskilc::{RobotData, dynamics, kinematics};
use taskilc_urdf::{ChainSpec, from_text};

const TWISTED: &str = include_str!("data/twisted.urdf");

fn transform(xyz: &[f64; 3], rpy: &[f64; 3]) -> Matrix4<f64> {
    let r = Rotation3::from_euler_angles(rpy[0], rpy[1], rpy[2]);
    let mut t = Matrix4::identity();
    t.fixed_view_mut::<3, 3>(0, 0).copy_from(r.matrix());
    t.fixed_view_mut::<3, 1>(0, 3)
        .copy_from(&Vector3::from(*xyz));
    t
}

/// Every link's transform in the base link's frame, the chain's movable joints at `q` (by name),
/// every other joint at zero.
fn link_frames(
    urdf: &urdf_rs::Robot,
    base: &str,
    q: &HashMap<String, f64>,
) -> HashMap<String, Matrix4<f64>> {
    let mut frames = HashMap::new();
    frames.insert(base.to_string(), Matrix4::identity());
    let mut grew = true;
    while grew {
        grew = false;
        for j in &urdf.joints {
            if frames.contains_key(&j.child.link) {
                continue;
            }
            let Some(parent) = frames.get(&j.parent.link).copied() else {
                continue;
            };
            let mut t = parent * transform(&j.origin.xyz.0, &j.origin.rpy.0);
            if let Some(&angle) = q.get(&j.name) {
                let axis = Unit::new_normalize(Vector3::from(j.axis.xyz.0));
                let r = Rotation3::from_axis_angle(&axis, angle);
                let mut rot = Matrix4::identity();
                rot.fixed_view_mut::<3, 3>(0, 0).copy_from(r.matrix());
                t *= rot;
            }
            frames.insert(j.child.link.clone(), t);
            grew = true;
        }
    }
    frames
}

/// The links below `base` (those that move with some joint or ride on one).
fn below(urdf: &urdf_rs::Robot, base: &str) -> Vec<String> {
    let mut out = vec![base.to_string()];
    let mut grew = true;
    while grew {
        grew = false;
        for j in &urdf.joints {
            if out.contains(&j.parent.link) && !out.contains(&j.child.link) {
                out.push(j.child.link.clone());
                grew = true;
            }
        }
    }
    out.remove(0);
    out
}

struct Reference {
    urdf: urdf_rs::Robot,
    base: String,
    names: Vec<String>,
    gravity: Vector3<f64>,
}

impl Reference {
    fn frames(&self, q: &[f64]) -> HashMap<String, Matrix4<f64>> {
        let q: HashMap<String, f64> = self.names.iter().cloned().zip(q.iter().copied()).collect();
        link_frames(&self.urdf, &self.base, &q)
    }

    /// Σ ½ m |v_c|² + ½ ωᵀ I ω over the links, by central differences along q + t q̇.
    fn kinetic(&self, q: &[f64], qdot: &[f64]) -> f64 {
        let h = 1e-6;
        let at = |s: f64| -> Vec<f64> { q.iter().zip(qdot).map(|(a, b)| a + s * b).collect() };
        let (fp, fm, f0) = (self.frames(&at(h)), self.frames(&at(-h)), self.frames(q));
        let mut energy = 0.0;
        for link in below(&self.urdf, &self.base) {
            let l = self.urdf.links.iter().find(|l| l.name == link).unwrap();
            let i = &l.inertial;
            let com = Vector3::from(i.origin.xyz.0).push(1.0);
            let p = |f: &HashMap<String, Matrix4<f64>>| (f[&link] * com).xyz();
            let v = (p(&fp) - p(&fm)) / (2.0 * h);
            let r = |f: &HashMap<String, Matrix4<f64>>| -> Matrix3<f64> {
                f[&link].fixed_view::<3, 3>(0, 0).into()
            };
            let w = (r(&fp) - r(&fm)) / (2.0 * h) * r(&f0).transpose();
            let omega = Vector3::new(
                w[(2, 1)] - w[(1, 2)],
                w[(0, 2)] - w[(2, 0)],
                w[(1, 0)] - w[(0, 1)],
            ) / 2.0;
            let t = &i.inertia;
            let local = Matrix3::new(
                t.ixx, t.ixy, t.ixz, t.ixy, t.iyy, t.iyz, t.ixz, t.iyz, t.izz,
            );
            let ri = r(&f0)
                * Rotation3::from_euler_angles(i.origin.rpy[0], i.origin.rpy[1], i.origin.rpy[2])
                    .matrix();
            let inertia = ri * local * ri.transpose();
            energy += 0.5 * i.mass.value * v.norm_squared() + 0.5 * omega.dot(&(inertia * omega));
        }
        energy
    }

    /// -Σ m g · p_c over the links.
    fn potential(&self, q: &[f64]) -> f64 {
        let f = self.frames(q);
        below(&self.urdf, &self.base)
            .iter()
            .map(|link| {
                let l = self.urdf.links.iter().find(|l| &l.name == link).unwrap();
                let com = Vector3::from(l.inertial.origin.xyz.0).push(1.0);
                -l.inertial.mass.value * self.gravity.dot(&(f[link] * com).xyz())
            })
            .sum()
    }
}

#[test]
fn energies_of_the_reduced_chain_are_those_of_the_files_links() {
    let gravity = Vector3::new(0.5, -1.0, -9.81);
    let spec = ChainSpec {
        base_link: Some("base".into()),
        tip_link: Some("tcp".into()),
        tool: Vector3::new(0.01, -0.02, 0.03),
        gravity,
        inertia: taskilc_urdf::InertiaCheck::Warn,
    };
    let chain = from_text(TWISTED, "twisted.urdf", &spec).unwrap();
    assert_eq!(chain.joint_names, ["j1", "j2", "j3"]);
    assert_eq!(chain.limits[0].position, Some((-2.0, 2.0)));
    assert_eq!(chain.limits[1].effort, Some(20.0));
    assert_eq!(chain.limits[2].position, None); // continuous
    let reference = Reference {
        urdf: urdf_rs::read_from_string(TWISTED).unwrap(),
        base: "base".into(),
        names: chain.joint_names.clone(),
        gravity,
    };
    let robot = &chain.robot;
    let mut ws = RobotData::new(robot);
    let mut worst: [f64; 3] = [0.0; 3];
    let mut seed = 7_u64;
    let mut rand = || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((seed >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    };
    for _ in 0..20 {
        let q: Vec<f64> = (0..3).map(|_| 2.0 * rand()).collect();
        let qdot: Vec<f64> = (0..3).map(|_| 1.5 * rand()).collect();
        kinematics::forward_kinematics(robot, &mut ws, &q);
        dynamics::mass_matrix(robot, &mut ws);
        let mut ke = 0.0;
        for i in 0..3 {
            for j in 0..3 {
                ke += 0.5 * qdot[i] * ws.mass_matrix(i, j) * qdot[j];
            }
        }
        let want = reference.kinetic(&q, &qdot);
        worst[0] = worst[0].max((ke - want).abs() / want.max(1e-3));
        // gravity torque = dV/dq
        let g = dynamics::gravity_torques(robot, &mut ws);
        for i in 0..3 {
            let h = 1e-6;
            let mut qp = q.clone();
            let mut qm = q.clone();
            qp[i] += h;
            qm[i] -= h;
            let dv = (reference.potential(&qp) - reference.potential(&qm)) / (2.0 * h);
            worst[1] = worst[1].max((g[i] - dv).abs());
        }
        // the tool point: tcp's frame origin moved by the tool offset
        kinematics::forward_kinematics(robot, &mut ws, &q);
        let f = reference.frames(&q);
        let tool = (f["tcp"] * spec.tool.push(1.0)).xyz();
        worst[2] = worst[2].max((ws.tool - tool).amax());
    }
    assert!(worst[0] < 1e-7, "kinetic energy, relative: {:e}", worst[0]);
    assert!(worst[1] < 1e-6, "gravity torque (N m): {:e}", worst[1]);
    assert!(worst[2] < 1e-14, "tool point (m): {:e}", worst[2]);
}
