//! A sweep's figures: for a grid of two parameters a map of the final error (log colour scale,
//! cases that did not converge crossed, Appendix A's bound Φ = 2 ζ₁ √k drawn over a (Φ, ζ₁)
//! map); for one parameter the final error against it; for a Monte Carlo the convergence band
//! (median and 5-95 % of the RMS error against trial) and a histogram of the final error.

use crate::canvas::convergence::ConvergenceFigure;
use crate::canvas::figure::{DrawResult, Figure, write_figure};
use crate::canvas::font::FONT_NAME;
use crate::canvas::frame::Heading;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;
use taskilc_sweep::{CaseResult, Sweep};

/// The final trial's RMS error of a case, NaN when it did not finish.
fn final_error(c: &CaseResult) -> f64 {
    if c.status != "ok" {
        return f64::NAN;
    }
    c.trials.last().map_or(f64::NAN, |r| r[0])
}

fn number(v: &toml::Value) -> Option<f64> {
    v.as_float().or_else(|| v.as_integer().map(|i| i as f64))
}

/// A colour on a perceptual ramp (viridis' anchors), t in [0, 1].
fn ramp(t: f64) -> RGBColor {
    const A: [(f64, f64, f64); 5] = [
        (68.0, 1.0, 84.0),
        (59.0, 82.0, 139.0),
        (33.0, 145.0, 140.0),
        (94.0, 201.0, 98.0),
        (253.0, 231.0, 37.0),
    ];
    let t = t.clamp(0.0, 1.0) * (A.len() - 1) as f64;
    let i = (t.floor() as usize).min(A.len() - 2);
    let f = t - i as f64;
    let mix = |a: f64, b: f64| (a + (b - a) * f).round() as u8;
    RGBColor(
        mix(A[i].0, A[i + 1].0),
        mix(A[i].1, A[i + 1].1),
        mix(A[i].2, A[i + 1].2),
    )
}

/// The map of two grid parameters.
struct Map<'a> {
    heading: Heading,
    x: (&'a str, Vec<f64>),
    y: (&'a str, Vec<f64>),
    /// (x index, y index, final error, converged)
    cells: Vec<(usize, usize, f64, bool)>,
    /// Appendix A's bound as a curve x(y) or y(x), in data coordinates.
    bound: Option<Vec<(f64, f64)>>,
    /// The cells the certificate's linear model predicts to converge (with `certify = true`):
    /// (x index, y index, predicted to converge).
    predicted: Vec<(usize, usize, bool)>,
}

fn edges(v: &[f64]) -> Vec<f64> {
    let n = v.len();
    if n == 1 {
        return vec![v[0] - 0.5, v[0] + 0.5];
    }
    let mut e = vec![v[0] - 0.5 * (v[1] - v[0])];
    for i in 0..n - 1 {
        e.push(0.5 * (v[i] + v[i + 1]));
    }
    e.push(v[n - 1] + 0.5 * (v[n - 1] - v[n - 2]));
    e
}

impl Figure for Map<'_> {
    fn size(&self) -> (u32, u32) {
        (1000, 820)
    }
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult
    where
        DB::ErrorType: 'static,
    {
        root.fill(&WHITE)?;
        let area = self.heading.draw(root)?;
        let (main, bar) = area.split_horizontally(880);
        let (ex, ey) = (edges(&self.x.1), edges(&self.y.1));
        let finite: Vec<f64> = self
            .cells
            .iter()
            .map(|c| c.2)
            .filter(|e| e.is_finite() && *e > 0.0)
            .collect();
        let lo = finite.iter().copied().fold(f64::INFINITY, f64::min).log10();
        let hi = finite
            .iter()
            .copied()
            .fold(f64::NEG_INFINITY, f64::max)
            .log10();
        let (lo, hi) = if lo.is_finite() && hi > lo {
            (lo, hi)
        } else {
            (-6.0, 0.0)
        };
        let mut chart = ChartBuilder::on(&main)
            .margin(20)
            .x_label_area_size(50)
            .y_label_area_size(70)
            .build_cartesian_2d(ex[0]..ex[ex.len() - 1], ey[0]..ey[ey.len() - 1])?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc(self.x.0)
            .y_desc(self.y.0)
            .label_style((FONT_NAME, 16))
            .axis_desc_style((FONT_NAME, 18))
            .draw()?;
        for &(i, j, e, converged) in &self.cells {
            let color = if e.is_finite() && e > 0.0 {
                ramp((e.log10() - lo) / (hi - lo))
            } else {
                RGBColor(200, 200, 200)
            };
            chart.draw_series(std::iter::once(Rectangle::new(
                [(ex[i], ey[j]), (ex[i + 1], ey[j + 1])],
                color.filled(),
            )))?;
            if !converged {
                let (cx, cy) = (0.5 * (ex[i] + ex[i + 1]), 0.5 * (ey[j] + ey[j + 1]));
                chart.draw_series(std::iter::once(Cross::new(
                    (cx, cy),
                    4,
                    WHITE.stroke_width(2),
                )))?;
            }
        }
        if let Some(b) = &self.bound {
            chart.draw_series(LineSeries::new(b.clone(), WHITE.stroke_width(3)))?;
            chart.draw_series(LineSeries::new(b.clone(), RED.stroke_width(1)))?;
        }
        // the certificate's boundary: the edges between cells predicted to converge and not
        let predicted: std::collections::BTreeMap<(usize, usize), bool> = self
            .predicted
            .iter()
            .map(|&(i, j, p)| ((i, j), p))
            .collect();
        let edge =
            |a: Option<&bool>, b: Option<&bool>| matches!((a, b), (Some(x), Some(y)) if x != y);
        let mut segments = Vec::new();
        for (&(i, j), p) in &predicted {
            if edge(Some(p), predicted.get(&(i + 1, j))) {
                segments.push([(ex[i + 1], ey[j]), (ex[i + 1], ey[j + 1])]);
            }
            if edge(Some(p), predicted.get(&(i, j + 1))) {
                segments.push([(ex[i], ey[j + 1]), (ex[i + 1], ey[j + 1])]);
            }
        }
        for s in segments {
            chart.draw_series(LineSeries::new(s.to_vec(), BLACK.stroke_width(4)))?;
            chart.draw_series(LineSeries::new(s.to_vec(), CYAN.stroke_width(2)))?;
        }
        // the colour bar: log10 of the final RMS error
        let mut cb = ChartBuilder::on(&bar)
            .margin_top(20)
            .margin_bottom(70)
            .margin_right(10)
            .y_label_area_size(60)
            .build_cartesian_2d(0.0..1.0, lo..hi)?;
        cb.configure_mesh()
            .disable_mesh()
            .disable_x_axis()
            .y_desc("log10 final RMS error (m)")
            .label_style((FONT_NAME, 14))
            .axis_desc_style((FONT_NAME, 14))
            .draw()?;
        let steps = 100;
        for k in 0..steps {
            let (a, b) = (
                lo + (hi - lo) * k as f64 / steps as f64,
                lo + (hi - lo) * (k + 1) as f64 / steps as f64,
            );
            cb.draw_series(std::iter::once(Rectangle::new(
                [(0.0, a), (1.0, b)],
                ramp(k as f64 / steps as f64).filled(),
            )))?;
        }
        Ok(())
    }
}

/// Writes the figures a sweep's shape allows into `dir`; returns their stems.
pub fn write_figures(
    dir: &Path,
    sweep: &Sweep,
    cases: &[CaseResult],
) -> Result<Vec<String>, String> {
    let mut stems = Vec::new();
    let columns = sweep.columns();
    let samples = sweep.random.as_ref().map_or(1, |r| r.samples);
    let numeric =
        |a: &taskilc_sweep::Axis| a.values.iter().map(number).collect::<Option<Vec<f64>>>();
    let title = format!("sweep {}", sweep.name);
    if sweep.grid.len() == 2
        && samples == 1
        && let (Some(xs), Some(ys)) = (numeric(&sweep.grid[0]), numeric(&sweep.grid[1]))
    {
        // grid[0] varies slowest: case = i0 * n1 + i1; put the learning gain on x if it is one
        let n1 = ys.len();
        let mut cells: Vec<(usize, usize, f64, bool)> = cases
            .iter()
            .map(|c| {
                (
                    c.id / n1,
                    c.id % n1,
                    final_error(c),
                    c.converged == Some(true),
                )
            })
            .collect();
        let mut predicted: Vec<(usize, usize, bool)> = cases
            .iter()
            .filter_map(|c| {
                let p = c.certificate.as_ref()?.predicts_convergence()?;
                Some((c.id / n1, c.id % n1, p))
            })
            .collect();
        let (mut x, mut y) = ((columns[0].as_str(), xs), (columns[1].as_str(), ys));
        if y.0 == "learning.phi" {
            std::mem::swap(&mut x, &mut y);
            for c in &mut cells {
                std::mem::swap(&mut c.0, &mut c.1);
            }
            for c in &mut predicted {
                std::mem::swap(&mut c.0, &mut c.1);
            }
        }
        // k as a case set it, else the base experiment's with the sweep's fixed overrides
        let k = cases
            .iter()
            .find_map(|c| {
                c.parameters
                    .iter()
                    .find(|(p, _)| p == "control.k_npm")
                    .and_then(|(_, v)| v.parse::<f64>().ok())
            })
            .or_else(|| {
                sweep
                    .base
                    .load(&sweep.set)
                    .ok()
                    .map(|l| l.experiment.gains.k)
            });
        let bound = match (x.0, y.0, k) {
            ("learning.phi", "control.zeta1", Some(k)) => {
                let (lo, hi) = (
                    y.1[0].min(y.1[y.1.len() - 1]),
                    y.1[0].max(y.1[y.1.len() - 1]),
                );
                Some(
                    (0..=100)
                        .map(|i| {
                            let z = lo + (hi - lo) * i as f64 / 100.0;
                            (taskilc::learning::convergence::phi_bound(k, z), z)
                        })
                        .collect(),
                )
            }
            _ => None,
        };
        let map = Map {
            heading: Heading::new(
                "Final RMS error over the grid",
                format!(
                    "{title}; crossed: not converged{}{}",
                    if bound.is_some() {
                        "; red: Appendix A's bound Phi = 2 zeta1 sqrt(k)"
                    } else {
                        ""
                    },
                    if predicted.is_empty() {
                        ""
                    } else {
                        "; cyan: the certificate's edge"
                    }
                ),
            ),
            x,
            y,
            cells,
            bound,
            predicted,
        };
        write_figure(&map, dir, "map")?;
        stems.push("map".into());
    }
    if sweep.grid.len() == 1
        && samples == 1
        && let Some(xs) = numeric(&sweep.grid[0])
    {
        let axis = AxisFigure {
            heading: Heading::new(
                format!("Final RMS error against {}", columns[0]),
                format!("{title}; crossed: not converged"),
            ),
            name: columns[0].clone(),
            points: cases
                .iter()
                .map(|c| (xs[c.id], final_error(c), c.converged == Some(true)))
                .collect(),
        };
        write_figure(&axis, dir, "axis")?;
        stems.push("axis".into());
    }
    if sweep.random.is_some() {
        // the band over every case: median, 5 % and 95 % of the RMS error at each trial
        let trials = cases.iter().map(|c| c.trials.len()).max().unwrap_or(0);
        let quantile = |v: &mut Vec<f64>, q: f64| {
            v.sort_by(|a, b| a.total_cmp(b));
            if v.is_empty() {
                f64::NAN
            } else {
                v[((v.len() - 1) as f64 * q).round() as usize]
            }
        };
        let mut bands = [Vec::new(), Vec::new(), Vec::new()];
        for t in 0..trials {
            let mut v: Vec<f64> = cases
                .iter()
                .filter_map(|c| c.trials.get(t).map(|r| r[0]))
                .filter(|x| x.is_finite())
                .collect();
            for (b, q) in bands.iter_mut().zip([0.05, 0.5, 0.95]) {
                b.push(quantile(&mut v, q));
            }
        }
        let [p5, p50, p95] = bands;
        write_figure(
            &ConvergenceFigure {
                heading: Heading::new(
                    "Convergence band",
                    format!("{title}: {} cases", cases.len()),
                ),
                series: vec![
                    ("95 %".into(), p95),
                    ("median".into(), p50),
                    ("5 %".into(), p5),
                ],
                quantity: "RMS endpoint error (m)",
                log: true,
                first_trial: 1,
            },
            dir,
            "band",
        )?;
        stems.push("band".into());
        let finals: Vec<f64> = cases
            .iter()
            .map(final_error)
            .filter(|e| e.is_finite() && *e > 0.0)
            .collect();
        write_figure(
            &Histogram {
                heading: Heading::new(
                    "Final RMS error",
                    format!(
                        "{title}: {} of {} cases finished",
                        finals.len(),
                        cases.len()
                    ),
                ),
                values: finals,
            },
            dir,
            "histogram",
        )?;
        stems.push("histogram".into());
    }
    Ok(stems)
}

/// A histogram of positive values on log-spaced bins.
struct Histogram {
    heading: Heading,
    values: Vec<f64>,
}

impl Figure for Histogram {
    fn size(&self) -> (u32, u32) {
        (1000, 600)
    }
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult
    where
        DB::ErrorType: 'static,
    {
        root.fill(&WHITE)?;
        let area = self.heading.draw(root)?;
        let logs: Vec<f64> = self.values.iter().map(|v| v.log10()).collect();
        let lo = logs.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = logs.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let (lo, hi) = if lo.is_finite() && hi > lo {
            (lo, hi)
        } else if lo.is_finite() {
            (lo - 0.5, lo + 0.5)
        } else {
            (-6.0, 0.0)
        };
        let bins = 30;
        let mut counts = vec![0usize; bins];
        for l in &logs {
            let b = (((l - lo) / (hi - lo)) * bins as f64).floor() as usize;
            counts[b.min(bins - 1)] += 1;
        }
        let top = counts.iter().copied().max().unwrap_or(1).max(1) as f64;
        let mut chart = ChartBuilder::on(&area)
            .margin(20)
            .x_label_area_size(50)
            .y_label_area_size(70)
            .build_cartesian_2d(lo..hi, 0.0..top * 1.1)?;
        chart
            .configure_mesh()
            .x_desc("log10 final RMS error (m)")
            .y_desc("cases")
            .label_style((FONT_NAME, 16))
            .axis_desc_style((FONT_NAME, 18))
            .light_line_style(RGBColor(235, 235, 235))
            .draw()?;
        let w = (hi - lo) / bins as f64;
        chart.draw_series(counts.iter().enumerate().map(|(i, &c)| {
            let x = lo + w * i as f64;
            Rectangle::new(
                [(x, 0.0), (x + w, c as f64)],
                RGBColor(31, 119, 180).filled(),
            )
        }))?;
        Ok(())
    }
}

/// The final error against the one swept parameter, log scale.
struct AxisFigure {
    heading: Heading,
    name: String,
    /// (value, final error, converged)
    points: Vec<(f64, f64, bool)>,
}

impl Figure for AxisFigure {
    fn size(&self) -> (u32, u32) {
        (1000, 650)
    }
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult
    where
        DB::ErrorType: 'static,
    {
        root.fill(&WHITE)?;
        let area = self.heading.draw(root)?;
        let finite: Vec<&(f64, f64, bool)> = self
            .points
            .iter()
            .filter(|p| p.1.is_finite() && p.1 > 0.0)
            .collect();
        let (x0, x1) = self
            .points
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
                (a.min(p.0), b.max(p.0))
            });
        let (x0, x1) = if x1 > x0 {
            (x0, x1)
        } else {
            (x0 - 1.0, x0 + 1.0)
        };
        let lo = finite.iter().map(|p| p.1).fold(f64::INFINITY, f64::min);
        let hi = finite.iter().map(|p| p.1).fold(f64::NEG_INFINITY, f64::max);
        let (lo, hi) = if lo.is_finite() {
            (lo / 2.0, (hi * 2.0).max(lo * 10.0))
        } else {
            (1e-6, 1.0)
        };
        let pad = 0.03 * (x1 - x0);
        let mut chart = ChartBuilder::on(&area)
            .margin(20)
            .x_label_area_size(50)
            .y_label_area_size(90)
            .build_cartesian_2d(x0 - pad..x1 + pad, (lo..hi).log_scale())?;
        chart
            .configure_mesh()
            .x_desc(self.name.as_str())
            .y_desc("final RMS error (m)")
            .y_label_formatter(&|y| format!("{y:.0e}"))
            .label_style((FONT_NAME, 16))
            .axis_desc_style((FONT_NAME, 18))
            .light_line_style(RGBColor(235, 235, 235))
            .draw()?;
        let blue = RGBColor(31, 119, 180);
        chart.draw_series(LineSeries::new(
            finite.iter().map(|p| (p.0, p.1)),
            blue.stroke_width(2),
        ))?;
        for p in &finite {
            if p.2 {
                chart.draw_series(std::iter::once(Circle::new((p.0, p.1), 4, blue.filled())))?;
            } else {
                chart.draw_series(std::iter::once(Cross::new(
                    (p.0, p.1),
                    5,
                    RED.stroke_width(2),
                )))?;
            }
        }
        Ok(())
    }
}
