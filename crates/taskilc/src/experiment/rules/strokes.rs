//! Strokes on the paper: where a drawn or written path puts the pen down, it must be on the
//! paper.

use crate::error::ExperimentError;
use crate::experiment::Experiment;

/// With a pen that lifts, every scheduled stroke lies on the paper: x_d's height above it is
/// zero wherever the schedule has the pen down (to 1e-9 m), so that the pen can write there.
pub fn strokes_on_the_paper(
    e: &Experiment,
    paper: &crate::dynamics::constraint::PointOnPlane,
) -> Result<(), ExperimentError> {
    let task = e.robot.task();
    for k in 0..e.samples() {
        let t = k as f64 * e.dt;
        if e.motion.pen_down(t) != Some(true) {
            continue;
        }
        let world = task.to_world(&e.motion.desired(t).0);
        let height = paper.normal.dot(&world) - paper.offset;
        if height.abs() > 1e-9 {
            return Err(ExperimentError::new(
                "motion",
                format!("a stroke at t = {t} s"),
                format!(
                    "lies {:.3e} m {} the paper (its plane n . p = {} m): with contact.lift_m every stroke must be on the paper",
                    height.abs(),
                    if height > 0.0 { "above" } else { "below" },
                    paper.offset
                ),
            ));
        }
    }
    Ok(())
}
