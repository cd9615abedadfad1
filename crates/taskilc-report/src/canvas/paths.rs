//! Figures of the plane: the endpoint paths with the arm at its first and last posture
//! ([`PathFigure`], Figs. 3, 8-11), one panel per trial ([`PathPanels`], Fig. 4), and the arm
//! seen from the side in its own plane ([`SideFigure`], Fig. 11).

use super::chart::{
    arm_points, bounds, desired_entries, desired_path, plane_chart, project, task_planes,
    trial_color, trial_entries, trial_entry, trial_path,
};
use super::figure::{DrawResult, Figure};
use super::font::FONT_NAME;
use super::frame::{Entry, Heading, Key};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use taskilc::{Robot, RobotData, TrialRecord, kinematics};

/// Figs. 3, 8, 9, 10: the desired path, endpoint paths of some trials, the arm at its initial
/// and final posture, on equal axes.
pub struct PathFigure<'a> {
    /// Heading.
    pub heading: Heading,
    /// The robot, to draw the arm.
    pub robot: &'a Robot,
    /// All trials of the run.
    pub records: &'a [TrialRecord],
    /// Trial numbers (from 1) whose endpoint paths are drawn.
    pub shown: Vec<usize>,
    /// Draw the arm.
    pub arm: bool,
}

impl Figure for PathFigure<'_> {
    fn size(&self) -> (u32, u32) {
        let panels = task_planes(self.robot.task()).len() as u32;
        (900 * panels - 100 * (panels - 1), 960 - 60 * (panels - 1))
    }
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult
    where
        DB::ErrorType: 'static,
    {
        root.fill(&WHITE)?;
        let first = &self.records[0];
        let last = self.records.last().expect("at least one trial");
        let postures = [
            (
                first.q_at(0),
                RGBColor(150, 150, 150),
                "arm at q(0)".to_string(),
            ),
            (
                last.q_at(last.len() - 1),
                RGBColor(40, 40, 40),
                format!("arm at the end of trial {}", last.trial),
            ),
        ];
        let mut entries: Vec<Entry> = Vec::new();
        if self.arm {
            for (_, color, label) in &postures {
                entries.push(Entry::dotted(label.clone(), *color, 4));
            }
        }
        for (i, &t) in self.shown.iter().enumerate() {
            entries.push(trial_entry(i, &self.records[t - 1]));
        }
        entries.extend(desired_entries(first, 2));
        let area = self.heading.draw(root)?;
        let area = Key::new(entries, 16).draw_above(&area)?;
        let planes = task_planes(self.robot.task());
        let names = self.robot.task().names();
        let panels = area.split_evenly((1, planes.len()));
        for (panel, &plane) in panels.iter().zip(&planes) {
            let arms: Vec<(Vec<(f64, f64)>, RGBColor)> = if self.arm {
                (postures.iter())
                    .map(|(q, color, _)| (arm_points(self.robot, q, plane), *color))
                    .collect()
            } else {
                Vec::new()
            };
            let mut pts: Vec<(f64, f64)> = arms.iter().flat_map(|a| a.0.iter().copied()).collect();
            pts.extend(first.x_d.iter().map(|p| project(p, plane)));
            for &t in &self.shown {
                pts.extend(self.records[t - 1].x.iter().map(|p| project(p, plane)));
            }
            let labels = (
                format!("{} (m)", names[plane.0]),
                format!("{} (m)", names[plane.1]),
            );
            let mut chart = plane_chart(
                panel,
                pts.into_iter(),
                0.1,
                (16, 18),
                (&labels.0, &labels.1),
            )?;
            for (pts, color) in &arms {
                chart.draw_series(LineSeries::new(pts.clone(), color.stroke_width(4)))?;
                chart.draw_series(pts.iter().map(|&p| Circle::new(p, 5, color.filled())))?;
            }
            for (i, &t) in self.shown.iter().enumerate() {
                trial_path(&mut chart, &self.records[t - 1], trial_color(i), plane)?;
            }
            desired_path(&mut chart, first, 2, plane)?;
        }
        Ok(())
    }
}

/// Fig. 4: the endpoint path of each shown trial in its own panel, against the desired path,
/// all panels on the same equal axes.
pub struct PathPanels<'a> {
    /// Heading.
    pub heading: Heading,
    /// All trials.
    pub records: &'a [TrialRecord],
    /// Trials shown, one panel each.
    pub shown: Vec<usize>,
}

impl Figure for PathPanels<'_> {
    fn size(&self) -> (u32, u32) {
        (420 * self.shown.len() as u32 + 40, 560)
    }
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult
    where
        DB::ErrorType: 'static,
    {
        root.fill(&WHITE)?;
        let mut entries = trial_entries(&self.shown, self.records);
        entries.extend(desired_entries(&self.records[0], 1));
        let area = self.heading.draw(root)?;
        let area = Key::new(entries, 14).draw_above(&area)?;
        let panels = area.split_evenly((1, self.shown.len()));
        let first = &self.records[0];
        let names = first.task.names();
        let (xl, yl) = (format!("{} (m)", names[0]), format!("{} (m)", names[1]));
        let labels = (xl.as_str(), yl.as_str());
        let mut pts: Vec<(f64, f64)> = first.x_d.iter().map(|p| (p.x, p.y)).collect();
        for &t in &self.shown {
            pts.extend(self.records[t - 1].x.iter().map(|p| (p.x, p.y)));
        }
        let caption = TextStyle::from((FONT_NAME, 20).into_font())
            .color(&BLACK)
            .pos(Pos::new(HPos::Center, VPos::Top));
        for (i, (panel, &t)) in panels.iter().zip(&self.shown).enumerate() {
            let (w, _) = panel.dim_in_pixel();
            let (top, panel) = panel.split_vertically(30);
            top.draw_text(
                &format!("trial {}", self.records[t - 1].trial),
                &caption,
                (w as i32 / 2, 4),
            )?;
            let mut chart = plane_chart(&panel, pts.iter().copied(), 0.1, (14, 16), labels)?;
            trial_path(&mut chart, &self.records[t - 1], trial_color(i), (0, 1))?;
            desired_path(&mut chart, first, 1, (0, 1))?;
        }
        Ok(())
    }
}

/// Fig. 11 seen from the side: the arm in its own vertical plane (horizontal distance from the
/// base axis against height) at q(0) and at the end of the first and last trials, with the paper.
pub struct SideFigure<'a> {
    /// Heading.
    pub heading: Heading,
    /// The robot.
    pub robot: &'a Robot,
    /// All trials.
    pub records: &'a [TrialRecord],
}

/// Base, joints and tool in the arm's vertical plane: (signed horizontal distance along the
/// direction of the tool, height) (m).
fn side_points(robot: &Robot, q: &[f64]) -> Vec<(f64, f64)> {
    let mut ws = RobotData::new(robot);
    kinematics::forward_kinematics(robot, &mut ws, q);
    let dir = nalgebra::Vector2::new(ws.tool.x, ws.tool.y);
    let dir = if dir.norm() > 1e-12 {
        dir / dir.norm()
    } else {
        nalgebra::Vector2::x()
    };
    let mut pts = vec![(0.0, 0.0)];
    pts.extend(ws.p.iter().map(|p| (p.x * dir.x + p.y * dir.y, p.z)));
    pts.push((ws.tool.x * dir.x + ws.tool.y * dir.y, ws.tool.z));
    pts.dedup();
    pts
}

impl Figure for SideFigure<'_> {
    fn size(&self) -> (u32, u32) {
        (1000, 600)
    }
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult
    where
        DB::ErrorType: 'static,
    {
        root.fill(&WHITE)?;
        let first = &self.records[0];
        let last = self.records.last().expect("at least one trial");
        let poses = [
            (
                side_points(self.robot, first.q_at(0)),
                RGBColor(150, 150, 150),
                "q(0)".to_string(),
            ),
            (
                side_points(self.robot, first.q_at(first.len() - 1)),
                trial_color(0),
                "end of trial 1".to_string(),
            ),
            (
                side_points(self.robot, last.q_at(last.len() - 1)),
                RGBColor(40, 40, 40),
                format!("end of trial {}", last.trial),
            ),
        ];
        let paper = RGBColor(120, 90, 40);
        let mut entries = vec![Entry::solid("paper", paper, 3)];
        entries.extend(
            (poses.iter()).map(|(_, color, label)| Entry::dotted(label.clone(), *color, 3)),
        );
        let area = self.heading.draw(root)?;
        let area = Key::new(entries, 16).draw_above(&area)?;
        let mut pts: Vec<(f64, f64)> = poses.iter().flat_map(|(p, _, _)| p.clone()).collect();
        // a strip of the paper under the arm
        let (x0, x1, _, _) = bounds(pts.iter().copied());
        pts.extend([(x0, -0.02), (x1, -0.02)]);
        let mut chart = plane_chart(
            &area,
            pts.into_iter(),
            0.15,
            (16, 18),
            (
                "horizontal distance from the base axis (m)",
                "height above the paper (m)",
            ),
        )?;
        let (xs, _) = (chart.x_range(), chart.y_range());
        chart.draw_series(LineSeries::new(
            [(xs.start, 0.0), (xs.end, 0.0)],
            paper.stroke_width(3),
        ))?;
        for (pts, color, _) in &poses {
            chart.draw_series(LineSeries::new(pts.clone(), color.stroke_width(3)))?;
            chart.draw_series(pts.iter().map(|&p| Circle::new(p, 5, color.filled())))?;
        }
        Ok(())
    }
}
