//! The kinematic chain of a run as the player and the GIF use it: read back from a run's
//! `summary.json` (`robot.chain`), its points at a posture by the core's kinematics, and the
//! form the page's script takes (`player/core.js`, checked against [`chain_points`]).

use nalgebra::{Matrix3, Unit, Vector3};
use serde_json::{Value, json};
use taskilc::{Joint, Link, Robot, RobotData, kinematics};

/// The chain of a run's `summary.json` (`robot.chain`) as a robot with unit links.
pub(crate) fn chain_robot(summary: &Value, shown: &str) -> Result<Robot, String> {
    let missing = || {
        format!(
            "{shown}: robot.chain missing or malformed (written by an older taskilc? run the experiment again)"
        )
    };
    let chain = summary.pointer("/robot/chain").ok_or_else(missing)?;
    let vec3 = |v: &Value| -> Option<Vector3<f64>> {
        let a = v.as_array()?;
        (a.len() == 3).then_some(())?;
        Some(Vector3::new(a[0].as_f64()?, a[1].as_f64()?, a[2].as_f64()?))
    };
    let mut joints = Vec::new();
    for j in chain["joints"].as_array().ok_or_else(missing)? {
        let rows = j["rotation"].as_array().filter(|r| r.len() == 3);
        let rows: Vec<Vector3<f64>> = rows
            .ok_or_else(missing)?
            .iter()
            .map(vec3)
            .collect::<Option<_>>()
            .ok_or_else(missing)?;
        joints.push(Joint {
            origin: vec3(&j["origin_m"]).ok_or_else(missing)?,
            rotation: Matrix3::from_rows(&[
                rows[0].transpose(),
                rows[1].transpose(),
                rows[2].transpose(),
            ]),
            axis: Unit::new_normalize(vec3(&j["axis"]).ok_or_else(missing)?),
        });
    }
    let tool = vec3(&chain["tool_m"]).ok_or_else(missing)?;
    let links = vec![
        Link {
            mass: 1.0,
            com: Vector3::zeros(),
            inertia: Matrix3::identity(),
        };
        joints.len()
    ];
    Robot::new("chain", joints, links, tool, Vector3::zeros())
        .map_err(|e| format!("{shown}: robot.chain: {e}"))
}

/// The base, every joint and the tool of `robot` at `q`, in the world (m): the points the
/// player draws, computed by the core's kinematics.
pub fn chain_points(robot: &Robot, q: &[f64]) -> Vec<[f64; 3]> {
    let mut ws = RobotData::new(robot);
    kinematics::forward_kinematics(robot, &mut ws, q);
    let mut out = vec![[0.0; 3]];
    out.extend(ws.p.iter().map(|p| [p.x, p.y, p.z]));
    out.push([ws.tool.x, ws.tool.y, ws.tool.z]);
    out
}

/// The chain as the page's script takes it: `{joints: [{origin, rotation (9, row-major),
/// axis}], tool}`.
pub fn chain_data(robot: &Robot) -> Value {
    let joints: Vec<Value> = (robot.joints().iter())
        .map(|j| {
            let r = &j.rotation;
            json!({
                "origin": [j.origin.x, j.origin.y, j.origin.z],
                "rotation": (0..9).map(|k| r[(k / 3, k % 3)]).collect::<Vec<_>>(),
                "axis": [j.axis.x, j.axis.y, j.axis.z],
            })
        })
        .collect();
    let tool = robot.tool();
    json!({ "joints": joints, "tool": [tool.x, tool.y, tool.z] })
}
