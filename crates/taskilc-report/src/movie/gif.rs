//! An animated GIF of chosen trials of a run (`taskilc animate RUN_DIR --gif FILE`), for
//! READMEs and slides: each frame drawn with plotters into a bitmap (the arm, the desired path,
//! the endpoint's trace so far), mapped to one fixed palette and written with the `gif` crate.

use super::chain::chain_points;
use super::frames::{FPS, Movie};
use crate::canvas::chart::{TRAVEL, draw_desired, plane_chart_on, runs, trial_color};
use crate::canvas::font::{FONT_DATA, FONT_NAME, ensure_font};
use crate::canvas::frame::{self, Heading};
use crate::canvas::png::OutlinedBitmap;
use nalgebra::Vector3;
use plotters::prelude::*;
use std::path::Path;

/// Frames per second of the GIF (every third of the player's 60).
pub const GIF_FPS: f64 = 20.0;
/// Pixel size of the GIF.
const SIZE: (u32, u32) = (720, 600);

/// How the GIF sees the world: the chain's plane from above, or a fixed oblique view.
#[derive(Clone, Copy)]
enum View {
    Plane,
    Oblique { yaw: f64, pitch: f64 },
}

impl View {
    /// The player's first view (`player/ui.js`): writing on paper from above and in front,
    /// another spatial arm with its base on the left and the path to the right.
    fn of(movie: &Movie) -> Self {
        if movie.planar {
            View::Plane
        } else if movie.paper_height_m.is_some() {
            View::Oblique {
                yaw: 0.0,
                pitch: 0.9,
            }
        } else {
            let n = movie.desired.len().max(1) as f64;
            let (cx, cy) = (movie.desired.iter()).fold((0.0, 0.0), |(x, y), p| (x + p.x, y + p.y));
            let (cx, cy) = (cx / n, cy / n);
            let toward = if cx * cx + cy * cy > 1e-12 {
                cy.atan2(cx)
            } else {
                0.0
            };
            View::Oblique {
                yaw: 0.6 - toward,
                pitch: 0.5,
            }
        }
    }
    /// A world point on the picture's plane (m).
    fn project(&self, p: &Vector3<f64>) -> (f64, f64) {
        match *self {
            View::Plane => (p.x, p.y),
            View::Oblique { yaw, pitch } => {
                let (sy, cy) = yaw.sin_cos();
                let (sp, cp) = pitch.sin_cos();
                let u = cy * p.x - sy * p.y;
                let depth = sy * p.x + cy * p.y;
                (u, p.z * cp + depth * sp)
            }
        }
    }
}

/// The palette index of a pixel that is as in the frame before (transparent, left in place):
/// only what moved is stored, which keeps the file small.
const UNCHANGED: u8 = 255;

/// The fixed palette: a 6 × 6 × 6 colour cube, 16 greys and the trial colours; each pixel
/// takes its nearest entry through a 32 × 32 × 32 table.
struct Palette {
    colours: Vec<[u8; 3]>,
    table: Vec<u8>,
}

impl Palette {
    fn new() -> Self {
        let mut colours = Vec::new();
        for r in 0..6u8 {
            for g in 0..6u8 {
                for b in 0..6u8 {
                    colours.push([r * 51, g * 51, b * 51]);
                }
            }
        }
        for k in 0..16u8 {
            colours.push([k * 17; 3]);
        }
        for i in 0..10 {
            let c = trial_color(i);
            colours.push([c.0, c.1, c.2]);
        }
        let t = TRAVEL;
        colours.push([t.0, t.1, t.2]);
        let mut table = vec![0u8; 32 * 32 * 32];
        for (cell, slot) in table.iter_mut().enumerate() {
            let centre = |shift: usize| (((cell >> shift) & 31) * 8 + 4) as i32;
            let (r, g, b) = (centre(10), centre(5), centre(0));
            let nearest = (colours.iter().enumerate())
                .min_by_key(|(_, c)| {
                    let d = |a: u8, b: i32| (a as i32 - b).pow(2);
                    d(c[0], r) + d(c[1], g) + d(c[2], b)
                })
                .map_or(0, |(i, _)| i);
            *slot = nearest as u8;
        }
        Palette { colours, table }
    }

    fn index(&self, rgb: &[u8]) -> u8 {
        let cell =
            ((rgb[0] as usize >> 3) << 10) | ((rgb[1] as usize >> 3) << 5) | (rgb[2] as usize >> 3);
        self.table[cell]
    }

    /// The palette padded to 256 entries; the last, [`UNCHANGED`], is the transparent one.
    fn flat(&self) -> Vec<u8> {
        let mut out: Vec<u8> = self.colours.iter().flatten().copied().collect();
        out.resize(256 * 3, 255);
        out
    }
}

/// Draws frame `f` of the movie's trial at position `i` into `buf` (RGB, [`SIZE`]).
fn draw_frame(
    movie: &Movie,
    view: View,
    window: &[(f64, f64)],
    i: usize,
    f: usize,
    buf: &mut [u8],
) -> Result<(), String> {
    let trial = &movie.trials[i];
    let dof = movie.robot.dof();
    let backend = OutlinedBitmap::new(BitMapBackend::with_buffer(buf, SIZE), FONT_DATA);
    let root = backend.into_drawing_area();
    let fail = |e: &dyn std::fmt::Display| format!("cannot draw the GIF: {e}");
    root.fill(&WHITE).map_err(|e| fail(&e))?;
    let status = format!(
        "trial {} · t = {:.2} s of {:.2} s",
        trial.trial,
        movie.times[f],
        movie.times.last().copied().unwrap_or(0.0)
    );
    let area = Heading::new(movie.title.clone(), status)
        .draw(&root)
        .map_err(|e| fail(&e))?;
    let mut chart = if movie.planar {
        plane_chart_on(&area, window.iter().copied(), 0.08, ("x (m)", "y (m)"))
            .map_err(|e| fail(&e))?
    } else {
        // an oblique view has no metric axes: equal scales, no ticks
        let pixels = frame::plot_pixels(area.dim_in_pixel(), 20, 0, 0);
        let (xs, ys) = frame::equal_window(window.iter().copied(), 0.08, pixels);
        ChartBuilder::on(&area)
            .margin(20)
            .build_cartesian_2d(xs, ys)
            .map_err(|e| fail(&e))?
    };
    let desired: Vec<(f64, f64)> = movie.desired.iter().map(|p| view.project(p)).collect();
    let pen_down: Vec<bool> = (movie.pen_down.iter().flatten()).map(|&d| d != 0).collect();
    draw_desired(&mut chart, &desired, &pen_down, 2).map_err(|e| fail(&e))?;
    let colour = trial_color(i);
    // the trace so far: solid on the paper, dashed where the pen is in the air
    let trace: Vec<(f64, f64)> = trial.x[..=f].iter().map(|p| view.project(p)).collect();
    let phase: Vec<bool> = match &trial.contact {
        Some(c) => c[..=f].iter().map(|&c| c != 0).collect(),
        None => vec![true; f + 1],
    };
    for (a, b, on_paper) in runs(&phase) {
        let run = trace[a..(b + 1).min(trace.len())].iter().copied();
        if on_paper {
            chart.draw_series(LineSeries::new(run, colour.stroke_width(3)))
        } else {
            chart.draw_series(DashedLineSeries::new(run, 6, 4, colour.stroke_width(3)))
        }
        .map_err(|e| fail(&e))?;
    }
    let arm: Vec<(f64, f64)> = chain_points(&movie.robot, &trial.q[f * dof..(f + 1) * dof])
        .iter()
        .map(|p| view.project(&Vector3::from(*p)))
        .collect();
    let grey = RGBColor(60, 60, 60);
    chart
        .draw_series(LineSeries::new(arm.clone(), grey.stroke_width(5)))
        .map_err(|e| fail(&e))?;
    chart
        .draw_series(arm.iter().map(|&p| Circle::new(p, 5, grey.filled())))
        .map_err(|e| fail(&e))?;
    if let Some(&tip) = arm.last() {
        chart
            .draw_series([Circle::new(tip, 6, colour.filled())])
            .map_err(|e| fail(&e))?;
    }
    if let Some(lambda) = &trial.lambda {
        let text = format!("λ = {:.2} N", lambda[f]);
        root.draw_text(&text, &(FONT_NAME, 18).into_font().color(&BLACK), (20, 70))
            .map_err(|e| fail(&e))?;
    }
    root.present().map_err(|e| fail(&e))?;
    Ok(())
}

/// Writes an animated GIF of the movie's trials (all that it holds, one after the other, each
/// held for a second at its end) to `path`, atomically. Returns the number of frames.
pub fn write_gif(movie: &Movie, path: &Path) -> Result<usize, String> {
    ensure_font();
    let view = View::of(movie);
    let dof = movie.robot.dof();
    // one window for every frame: the desired path, the traces and the arm at a few postures
    let mut window: Vec<(f64, f64)> = movie.desired.iter().map(|p| view.project(p)).collect();
    for t in &movie.trials {
        window.extend(t.x.iter().map(|p| view.project(p)));
        let frames = movie.times.len();
        for f in (0..frames).step_by((frames / 8).max(1)) {
            let pts = chain_points(&movie.robot, &t.q[f * dof..(f + 1) * dof]);
            window.extend(pts.iter().map(|p| view.project(&Vector3::from(*p))));
        }
    }
    let palette = Palette::new();
    let fail = |e: &dyn std::fmt::Display| format!("{}: cannot write: {e}", path.display());
    // encoded in memory (a few MB at most), then written atomically
    let mut bytes = Vec::new();
    let count = {
        let mut encoder =
            ::gif::Encoder::new(&mut bytes, SIZE.0 as u16, SIZE.1 as u16, &palette.flat())
                .map_err(|e| fail(&e))?;
        encoder
            .set_repeat(::gif::Repeat::Infinite)
            .map_err(|e| fail(&e))?;
        let step = (FPS / GIF_FPS).round() as usize;
        let mut rgb = vec![0u8; (SIZE.0 * SIZE.1 * 3) as usize];
        let mut shown: Vec<u8> = Vec::new();
        let mut count = 0;
        for i in 0..movie.trials.len() {
            let last = movie.times.len() - 1;
            let mut frames: Vec<usize> = (0..=last).step_by(step).collect();
            if frames.last() != Some(&last) {
                frames.push(last);
            }
            for &f in &frames {
                draw_frame(movie, view, &window, i, f, &mut rgb)?;
                let indices: Vec<u8> = rgb.chunks(3).map(|p| palette.index(p)).collect();
                let stored: Vec<u8> = if shown.is_empty() {
                    indices.clone()
                } else {
                    (indices.iter().zip(&shown))
                        .map(|(&new, &old)| if new == old { UNCHANGED } else { new })
                        .collect()
                };
                shown = indices;
                let mut frame = ::gif::Frame::from_indexed_pixels(
                    SIZE.0 as u16,
                    SIZE.1 as u16,
                    stored,
                    Some(UNCHANGED),
                );
                frame.dispose = ::gif::DisposalMethod::Keep;
                frame.delay = if f == last {
                    100
                } else {
                    (100.0 / GIF_FPS).round() as u16
                };
                encoder.write_frame(&frame).map_err(|e| fail(&e))?;
                count += 1;
            }
        }
        count
    };
    taskilc_output::logs::write_file_atomically(path, &bytes)?;
    Ok(count)
}
