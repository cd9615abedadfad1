//! The reference replayed and each differentiated sample's blocks, central or forward
//! differences of a [`SampleMap`], the samples between interpolated.

use super::engine::SampleMap;
use crate::learning::lifted::LiftedPlant;
use crate::model::State;
use crate::sim::stage::SolveError;

/// Relative step of the central differences.
const STEP: f64 = 1e-5;
/// Relative step of the forward differences: their truncation error (the step times the map's
/// curvature, which the integration's dt makes small) against rounding (1e-16 over the step).
const FORWARD_STEP: f64 = 1e-7;

/// The lifted plant's dimensions: state, inputs and outputs per sample, samples, and whether
/// the input is held over a sample (F = 0, not differentiated).
#[derive(Clone, Copy, Debug)]
pub(super) struct Shape {
    pub(super) nx: usize,
    pub(super) nz: usize,
    pub(super) ny: usize,
    pub(super) points: usize,
    pub(super) held: bool,
}

/// How the blocks are differentiated: every `stride`-th sample (at least 1), by forward or
/// central differences, the samples between by cubic or linear interpolation.
#[derive(Clone, Copy, Debug)]
pub(super) struct Differencing {
    pub(super) stride: usize,
    pub(super) one_sided: bool,
    pub(super) cubic: bool,
}

/// A failure at a controller sample.
pub(super) type Failure = (usize, SolveError);

/// The reference: the trial replayed from `start` with `inputs`, its outputs per sample and
/// its states at the samples (into `outputs` and `states`, whatever they held).
pub(super) fn replay<M: SampleMap>(
    map: &mut M,
    shape: &Shape,
    start: &State,
    inputs: &[f64],
    (outputs, states): (&mut Vec<f64>, &mut Vec<State>),
) -> Result<(), Failure> {
    let Shape { nz, ny, points, .. } = *shape;
    outputs.resize(points * ny, 0.0);
    states.clear();
    states.reserve(points);
    let mut s = *start;
    for j in 0..points {
        states.push(s);
        let last = j + 1 == points;
        let now = &inputs[j * nz..(j + 1) * nz];
        let next = if last {
            now
        } else {
            &inputs[(j + 1) * nz..(j + 2) * nz]
        };
        map.step(
            j,
            &mut s,
            now,
            next,
            last,
            &mut outputs[j * ny..(j + 1) * ny],
        )
        .map_err(|e| (j, e))?;
    }
    Ok(())
}

/// The samples differentiated: every `stride`-th, and the last two (the last step's and the
/// last output's).
fn knots(points: usize, stride: usize) -> Vec<usize> {
    let mut knots: Vec<usize> = (0..points.saturating_sub(1)).step_by(stride).collect();
    if points >= 2 && knots.last() != Some(&(points - 2)) {
        knots.push(points - 2);
    }
    knots.push(points - 1);
    knots
}

/// Coordinate i of a state of `dof` joints (q, then q-dot).
fn get(s: &State, dof: usize, i: usize) -> f64 {
    if i < dof { s.q[i] } else { s.qdot[i - dof] }
}

fn set(s: &mut State, dof: usize, i: usize, x: f64) {
    if i < dof {
        s.q[i] = x;
    } else {
        s.qdot[i - dof] = x;
    }
}

/// A coordinate a column of the blocks differentiates along: of the state (A, C), of this
/// sample's input (B, D) or of the next's (F).
#[derive(Clone, Copy)]
enum Along {
    State(usize),
    Now(usize),
    Next(usize),
}

/// The lifted plant about the reference `(states, outputs)` of `inputs`, differentiated as
/// `how` says, into `plant` (reshaped, whatever it held).
pub(super) fn differentiate<M: SampleMap>(
    map: &mut M,
    shape: &Shape,
    inputs: &[f64],
    (states, outputs): (&[State], &[f64]),
    how: Differencing,
    plant: &mut LiftedPlant,
) -> Result<(), Failure> {
    let Shape {
        nx,
        nz,
        ny,
        points,
        held,
    } = *shape;
    let dof = nx / 2;
    let knots = knots(points, how.stride.max(1));
    plant.reshape(nx, nz, ny, points);
    // the last sample's step blocks (it has outputs only): scratch
    let (mut a_last, mut b_last, mut f_last) =
        (vec![0.0; nx * nx], vec![0.0; nx * nz], vec![0.0; nx * nz]);
    let (mut y_plus, mut y_minus) = (vec![0.0; ny], vec![0.0; ny]);
    let (mut ds, mut dy) = (vec![0.0; nx], vec![0.0; ny]);
    let (mut zn, mut zx) = (vec![0.0; nz], vec![0.0; nz]);
    let (mut s_plus, mut s_minus) = (states[0], states[0]);
    for &j in &knots {
        let last = j + 1 == points;
        let z_now = &inputs[j * nz..(j + 1) * nz];
        let z_next = if last {
            z_now
        } else {
            &inputs[(j + 1) * nz..(j + 2) * nz]
        };
        // the nominal step (forward differences): the replay's
        let s_next = if last { &states[j] } else { &states[j + 1] };
        let y_ref = &outputs[j * ny..(j + 1) * ny];
        let (step, c, d) = plant.blocks_mut(j);
        let (a, b, f) = step.unwrap_or((&mut a_last, &mut b_last, &mut f_last));
        f.fill(0.0);
        // the sample's map with one coordinate set to x
        let mut perturbed = |along: Along, x: f64, s: &mut State, y: &mut [f64]| {
            *s = states[j];
            zn.copy_from_slice(z_now);
            zx.copy_from_slice(z_next);
            match along {
                Along::State(i) => set(s, dof, i, x),
                Along::Now(col) => zn[col] = x,
                Along::Next(col) => zx[col] = x,
            }
            map.step(j, s, &zn, &zx, last, y).map_err(|e| (j, e))
        };
        // the state's columns (A, C), this input's (B, D) and, unless the input is held or
        // the sample is the last, the next input's (F; else zero, not differentiated)
        let next = !(last || held);
        let columns = (0..nx)
            .map(Along::State)
            .chain((0..nz).map(Along::Now))
            .chain((0..nz).filter(|_| next).map(Along::Next));
        for along in columns {
            let base = match along {
                Along::State(i) => get(&states[j], dof, i),
                Along::Now(col) => z_now[col],
                Along::Next(col) => z_next[col],
            };
            if how.one_sided {
                let h = FORWARD_STEP * base.abs().max(1.0);
                perturbed(along, base + h, &mut s_plus, &mut y_plus)?;
                let h = (base + h) - base;
                for (row, ds) in ds.iter_mut().enumerate() {
                    *ds = (get(&s_plus, dof, row) - get(s_next, dof, row)) / h;
                }
                for ((dy, yp), yr) in dy.iter_mut().zip(&y_plus).zip(y_ref) {
                    *dy = (yp - yr) / h;
                }
            } else {
                let h = STEP * base.abs().max(1.0);
                perturbed(along, base + h, &mut s_plus, &mut y_plus)?;
                perturbed(along, base - h, &mut s_minus, &mut y_minus)?;
                for (row, ds) in ds.iter_mut().enumerate() {
                    *ds = (get(&s_plus, dof, row) - get(&s_minus, dof, row)) / (2.0 * h);
                }
                for ((dy, yp), ym) in dy.iter_mut().zip(&y_plus).zip(&y_minus) {
                    *dy = (yp - ym) / (2.0 * h);
                }
            }
            // the columns into the blocks (row-major, `cols` wide)
            let (state_block, output_block, cols, col) = match along {
                Along::State(i) => (&mut *a, Some(&mut *c), nx, i),
                Along::Now(col) => (&mut *b, Some(&mut *d), nz, col),
                Along::Next(col) => (&mut *f, None, nz, col),
            };
            for (row, x) in ds.iter().enumerate() {
                state_block[row * cols + col] = *x;
            }
            if let Some(block) = output_block {
                for (row, x) in dy.iter().enumerate() {
                    block[row * cols + col] = *x;
                }
            }
        }
    }
    let steps = &knots[..knots.len() - 1];
    plant.interpolate(steps, &knots, how.cubic);
    Ok(())
}
