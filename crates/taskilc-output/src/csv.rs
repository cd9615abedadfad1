//! One trial as CSV: one row per grid sample, SI units, the shortest text that reads back to
//! the same number.

use std::path::Path;
use taskilc::TrialRecord;

/// A float as the shortest text that reads back to the same value.
fn num(buf: &mut ryu::Buffer, x: f64) -> &[u8] {
    // shortest text that reads back to the same value (Ryu), e.g. 0.075, 1.2e-7
    if x.is_finite() {
        buf.format_finite(x).as_bytes()
    } else if x.is_nan() {
        b"NaN"
    } else if x > 0.0 {
        b"inf"
    } else {
        b"-inf"
    }
}

/// The columns of a trial's CSV for `dof` joints and the task coordinates `task` (e.g.
/// `["x", "y"]`), with or without contact: the one public contract of the trial files, in SI
/// units. Shown for the task x, y; a task with z has `z`, `z_d`, `zdot`, `v_z` too, in order.
///
/// | column | quantity |
/// |---|---|
/// | `t` | time (s) |
/// | `x`, `y` | endpoint position (m) |
/// | `x_d`, `y_d` | desired position x_d (m) |
/// | `xdot`, `ydot` | endpoint velocity (m/s) |
/// | `q1`..`qn` | joint angles (rad) |
/// | `qdot1`..`qdotn` | joint velocities (rad/s) |
/// | `v_x`, `v_y` | learned feedforward v_n of eqs. 2-3 (N) |
/// | `u1`..`un` | joint torques (N m) |
/// | `lambda_n` | contact force λ (N), with contact |
/// | `force_correction_n` | learned force correction σ_n of eq. 27 (N), with contact |
/// | `pen_height_m` | the constraint φ(q): the pen's height above the paper (m), with contact |
/// | `x_meas`, `y_meas` | the position the controller measured: its nominal kinematics at its sensors' reading (m), in an imperfect world (`[plant]`, `[sensing]`, `control.rate_hz`, `[trials]`) |
/// | `xdot_meas`, `ydot_meas` | the velocity it measured (m/s), likewise |
/// | `pen_down` | 1 on a stroke, 0 on a travel move between strokes, for text and drawings |
/// | `contact_phase` | 1 where the pen is on the paper, 0 in flight, for a pen that lifts between strokes (`contact.lift_m`) |
pub fn trial_columns(dof: usize, task: &[&str], contact: bool) -> Vec<String> {
    let mut header = vec!["t".to_string()];
    for pattern in ["{}", "{}_d", "{}dot"] {
        header.extend(task.iter().map(|c| pattern.replace("{}", c)));
    }
    header.extend((1..=dof).map(|i| format!("q{i}")));
    header.extend((1..=dof).map(|i| format!("qdot{i}")));
    header.extend(task.iter().map(|c| format!("v_{c}")));
    header.extend((1..=dof).map(|i| format!("u{i}")));
    if contact {
        header.extend(["lambda_n", "force_correction_n", "pen_height_m"].map(String::from));
    }
    header
}

/// The columns of the controller's measurements in an imperfect world (after the contact
/// columns, before `pen_down`).
pub fn measured_columns(task: &[&str]) -> Vec<String> {
    let mut header: Vec<String> = task.iter().map(|c| format!("{c}_meas")).collect();
    header.extend(task.iter().map(|c| format!("{c}dot_meas")));
    header
}

/// The header of `rec`'s CSV: [`trial_columns`], then the measured columns in an imperfect
/// world and `pen_down` for text and drawings.
pub fn trial_header(rec: &TrialRecord) -> Vec<String> {
    let mut header = trial_columns(rec.dof, &rec.task.names(), rec.lambda_d.is_some());
    if !rec.dx_meas.is_empty() {
        header.extend(measured_columns(&rec.task.names()));
    }
    if !rec.pen_down.is_empty() {
        header.push("pen_down".into());
    }
    if !rec.contact_phase.is_empty() {
        header.push("contact_phase".into());
    }
    header
}

/// Row `k` of `rec`'s CSV, in the columns of [`trial_header`], into `row` (cleared first; no
/// allocation once it has the capacity).
pub fn trial_row(rec: &TrialRecord, k: usize, row: &mut Vec<f64>) {
    row.clear();
    let m = rec.task.dim();
    let (x, x_d, xdot, v) = (rec.x[k], rec.x_d[k], rec.xdot[k], rec.v[k]);
    row.push(rec.t[k]);
    for signal in [&x, &x_d, &xdot] {
        row.extend_from_slice(&signal.as_slice()[..m]);
    }
    row.extend_from_slice(rec.q_at(k));
    row.extend_from_slice(rec.qdot_at(k));
    row.extend_from_slice(&v.as_slice()[..m]);
    row.extend_from_slice(rec.u_at(k));
    if rec.lambda_d.is_some() {
        row.extend([rec.lambda[k], rec.sigma[k], rec.phi[k]]);
    }
    if !rec.dx_meas.is_empty() {
        let (p, v) = (rec.dx_meas[k] + x_d, rec.dx_dot_meas[k] + rec.xdot_d[k]);
        row.extend_from_slice(&p.as_slice()[..m]);
        row.extend_from_slice(&v.as_slice()[..m]);
    }
    if !rec.pen_down.is_empty() {
        row.push(if rec.pen_down[k] { 1.0 } else { 0.0 });
    }
    if !rec.contact_phase.is_empty() {
        row.push(if rec.contact_phase[k] { 1.0 } else { 0.0 });
    }
}

/// Writes one trial as CSV with the columns of [`trial_header`].
pub fn write_trial_csv(path: &Path, rec: &TrialRecord) -> Result<(), String> {
    let fail = |e: &dyn std::fmt::Display| format!("{}: {e}", path.display());
    let file = std::fs::File::create(path).map_err(|e| fail(&e))?;
    let mut w = csv::Writer::from_writer(std::io::BufWriter::new(file));
    let header = trial_header(rec);
    w.write_record(&header).map_err(|e| fail(&e))?;
    // one reusable buffer per number, fields written straight through: no allocation per row
    let mut buf = ryu::Buffer::new();
    let mut row: Vec<f64> = Vec::with_capacity(header.len());
    for k in 0..rec.len() {
        trial_row(rec, k, &mut row);
        for &value in &row {
            w.write_field(num(&mut buf, value)).map_err(|e| fail(&e))?;
        }
        w.write_record(None::<&[u8]>).map_err(|e| fail(&e))?;
    }
    w.flush().map_err(|e| fail(&e))?;
    Ok(())
}
