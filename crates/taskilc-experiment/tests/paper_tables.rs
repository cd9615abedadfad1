//! The paper's printed numbers: H(q(0)) of Table III, the damping c_i of Table II, x_d(0).

mod common;

use taskilc::kinematics;

/// Table III: H(q(0)) of the Lissajous posture (kg m²), as printed.
const TABLE_III: [[f64; 4]; 4] = [
    [2.260e-1, 6.962e-2, 1.580e-3, -3.097e-4],
    [6.962e-2, 5.601e-2, 3.831e-3, 1.080e-5],
    [1.580e-3, 3.831e-3, 1.139e-3, 1.158e-4],
    [-3.097e-4, 1.080e-5, 1.158e-4, 6.947e-5],
];

/// Table II: c_i (N m s).
const TABLE_II_C: [f64; 4] = [0.862, 0.569, 0.129, 0.0356];

#[test]
fn mass_matrix_at_the_start_posture_reproduces_table_iii() {
    let exp = common::paper("lissajous");
    let ws = exp.start_robot_data();
    for (i, row) in TABLE_III.iter().enumerate() {
        let scale = row.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
        for (j, &printed) in row.iter().enumerate() {
            let h = ws.mass_matrix(i, j);
            assert!(
                (h - printed).abs() <= 5e-3 * scale,
                "H[{i}][{j}] = {h:.5e}, Table III {printed:.5e} (row scale {scale:.3e})"
            );
        }
    }
}

#[test]
fn damping_from_eq_21_reproduces_table_ii() {
    let c = common::paper("lissajous").damping_values();
    for (i, (&got, &printed)) in c.iter().zip(&TABLE_II_C).enumerate() {
        // printed to three significant figures, and c_1 = 0.86258 is printed 0.862 (truncated,
        // not rounded): allow one unit in the last printed digit
        let unit = 10f64.powf(printed.log10().floor() - 2.0);
        assert!(
            (got - printed).abs() <= unit,
            "c_{} = {got:.5}, Table II {printed}",
            i + 1
        );
    }
}

#[test]
fn the_start_posture_puts_the_endpoint_on_the_path() {
    let exp = common::paper("lissajous");
    let mut ws = taskilc::RobotData::new(&exp.robot);
    kinematics::forward_kinematics(&exp.robot, &mut ws, &exp.q0);
    let (xd0, _) = exp.motion.desired(0.0);
    let err = (ws.task_position() - xd0).norm();
    assert!(err < 1e-5, "|x(0) - x_d(0)| = {err:.3e} m");
}
