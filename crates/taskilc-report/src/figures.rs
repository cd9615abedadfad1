//! The figures of one experiment's run, as the paper draws them: paths with the arm, x-y
//! panels, position, velocity and joint angles against time, the side view and the contact
//! force, the convergence plot.

use crate::canvas::chart::{paper_trials, travel_intervals};
use crate::canvas::convergence::ConvergenceFigure;
use crate::canvas::figure::{Files, Sink, SvgOnly};
use crate::canvas::frame::Heading;
use crate::canvas::paths::{PathFigure, PathPanels, SideFigure};
use crate::canvas::time::{
    TimeFigure, contact_channels, joint_channels, pen_channels, position_channels,
    velocity_channels,
};
use std::path::Path;
use taskilc_output::{Outcome, Run};

/// What a figure of the report shows.
#[derive(Clone, Copy)]
pub enum Kind {
    /// Endpoint paths with the arm at its initial and final posture (Figs. 3, 8-11).
    Paths,
    /// Endpoint paths, one panel per trial (Fig. 4).
    PathPanels,
    /// x and y against time (Fig. 5).
    Position,
    /// x-dot and y-dot against time (Fig. 6).
    Velocity,
    /// Joint angles against time (Fig. 7).
    Joints,
    /// The arm seen from the side, in its plane (Fig. 11).
    Side,
    /// x, y and the contact force against time, every trial (Fig. 12).
    Contact,
    /// The RMS endpoint error of every trial (log scale).
    Convergence,
}

/// The figures of a run as `taskilc run` writes them, by file stem, in the report's order;
/// with contact also the side view and the force.
pub fn kinds(contact: bool) -> Vec<(Kind, &'static str)> {
    let mut kinds = vec![
        (Kind::Paths, "paths"),
        (Kind::PathPanels, "path-panels"),
        (Kind::Position, "position"),
        (Kind::Velocity, "velocity"),
        (Kind::Joints, "joints"),
    ];
    if contact {
        kinds.extend([(Kind::Side, "side"), (Kind::Contact, "force")]);
    }
    kinds.push((Kind::Convergence, "convergence"));
    kinds
}

/// The figure of `run` whose stem is `stem`, among [`kinds`]; refused, naming the ones there
/// are, for another stem, and (but for the convergence) for a run that kept no records: the
/// reason alone, for the caller to name the stem as its front end names it.
fn kind_of(stem: &str, run: &Run) -> Result<Kind, String> {
    let all = kinds(run.experiment.contact.is_some());
    let Some(&(kind, _)) = all.iter().find(|(_, s)| *s == stem) else {
        let names: Vec<&str> = all.iter().map(|(_, s)| *s).collect();
        return Err(format!(
            "not one of this run's figures ({})",
            names.join(", ")
        ));
    };
    if run.outcome.records.is_empty() && !matches!(kind, Kind::Convergence) {
        return Err("the run kept no trial records to draw (run it keeping some)".into());
    }
    Ok(kind)
}

/// One figure of a run as SVG text (what `<stem>.svg` of [`write_figures`] holds), by its
/// stem among [`kinds`].
pub fn svg(stem: &str, run: &Run) -> Result<String, String> {
    let mut out = SvgOnly::default();
    draw_to(kind_of(stem, run)?, run, &mut out)?;
    Ok(out.0)
}

/// One figure of a run written as `<stem>.png` and `<stem>.svg` in `dir`, by its stem among
/// [`kinds`].
pub fn write_one(stem: &str, run: &Run, dir: &Path) -> Result<(), String> {
    draw(kind_of(stem, run)?, run, dir, stem)
}

/// The trials the figures draw, of `trials` in all: 1, 3 and the last (as the paper's figures),
/// and with contact every trial of a run of ten or fewer (Fig. 12). A run that streams its
/// trials keeps these records and no others.
pub fn figure_trials(trials: usize, contact: bool) -> Vec<usize> {
    if contact && trials <= 10 {
        (1..=trials).collect()
    } else {
        paper_trials(trials)
    }
}

/// Positions (from 1) in `out.records` of the trials of [`paper_trials`]: the records may
/// be all of the run's or only the ones the figures need.
fn shown(out: &Outcome) -> Vec<usize> {
    let want = paper_trials(out.metrics.len().max(out.records.len()));
    (1..=out.records.len())
        .filter(|&i| want.contains(&out.records[i - 1].trial))
        .collect()
}

/// A time as a person reads it: at most four decimals, no trailing zeros ("7.174", "8").
pub fn seconds(t: f64) -> String {
    let text = format!("{t:.4}");
    let text = text.trim_end_matches('0').trim_end_matches('.');
    if text.is_empty() || text == "-" {
        "0".into()
    } else {
        text.into()
    }
}

/// Draws one figure of an experiment's run as `<stem>.png` and `<stem>.svg` in `dir`; the
/// second line of its heading is the experiment's title ([`taskilc_output::Metadata::title`]).
pub fn draw(kind: Kind, run: &Run, dir: &Path, stem: &str) -> Result<(), String> {
    draw_to(kind, run, &mut Files { dir, stem })
}

/// [`draw`] into any [`Sink`].
fn draw_to(kind: Kind, run: &Run, sink: &mut impl Sink) -> Result<(), String> {
    let (exp, out) = (run.experiment, run.outcome);
    if let Kind::Convergence = kind {
        // before the records are looked at: a run that kept none has its convergence
        return sink.take(&convergence(run));
    }
    let subtitle = run.metadata.title(&exp.name);
    let recs = &out.records;
    let shown = shown(out);
    let t_end = exp.motion.duration();
    let names = exp.robot.task().names();
    let heading = |what: &str| Heading::new(what, subtitle.clone());
    let shade = travel_intervals(&recs[0]);
    let time = |what: &str, reference, channels| TimeFigure {
        heading: heading(&format!(
            "{what} against time (the motion ends at T = {} s, grey)",
            seconds(t_end)
        )),
        records: recs,
        shown: shown.clone(),
        channels,
        motion_end: t_end,
        reference,
        shade: shade.clone(),
    };
    let every_trial = recs.len() == out.metrics.len();
    match kind {
        Kind::Convergence => sink.take(&convergence(run)),
        Kind::Paths => sink.take(&PathFigure {
            heading: heading("Endpoint paths and postures"),
            robot: &exp.robot,
            records: recs,
            shown: shown.clone(),
            arm: true,
        }),
        Kind::PathPanels => sink.take(&PathPanels {
            heading: heading(if shade.is_empty() {
                "Endpoint paths, one trial per panel"
            } else {
                "Endpoint paths, one trial per panel: on the paper solid, in the air dashed"
            }),
            records: recs,
            shown: shown.clone(),
        }),
        Kind::Position => sink.take(&time(
            "Endpoint position",
            "desired x_d",
            position_channels(&names),
        )),
        Kind::Velocity => sink.take(&time(
            "Endpoint velocity",
            "desired velocity",
            velocity_channels(&names),
        )),
        Kind::Joints => sink.take(&time("Joint angles", "", joint_channels(exp.robot.dof()))),
        Kind::Side => sink.take(&SideFigure {
            heading: heading("The arm seen from the side, in its plane"),
            robot: &exp.robot,
            records: recs,
        }),
        Kind::Contact => {
            // a pen that lifts: its height and the force; else x, y and the force (Fig. 12)
            let (what, reference, channels) = if shade.is_empty() {
                ("Endpoint", "desired x_d", contact_channels(&names))
            } else {
                ("Pen height", "", pen_channels())
            };
            let trials = if every_trial {
                "every trial"
            } else {
                "trials 1, 3 and the last"
            };
            sink.take(&TimeFigure {
                shown: (1..=recs.len()).collect(),
                ..time(
                    &format!("{what} and contact force, {trials},"),
                    reference,
                    channels,
                )
            })
        }
    }
}

/// The convergence figure: every trial's RMS endpoint error, log scale.
fn convergence(run: &Run) -> ConvergenceFigure {
    let name = &run.experiment.name;
    ConvergenceFigure {
        heading: Heading::new("RMS endpoint error per trial", run.metadata.title(name)),
        quantity: "RMS endpoint error (m)",
        log: true,
        first_trial: 1,
        series: vec![(
            name.clone(),
            run.outcome.metrics.iter().map(|m| m.rms_error_m).collect(),
        )],
    }
}

/// Writes the standard figures of one experiment into `dir`: paths with the arm, x-y panels,
/// position, velocity and joint angles against time, (with contact) the side view and the
/// contact force, and the convergence plot. Returns their stems, in that order.
pub fn write_figures(dir: &Path, run: &Run) -> Result<Vec<&'static str>, String> {
    let kinds = kinds(run.experiment.contact.is_some());
    for &(kind, stem) in &kinds {
        draw(kind, run, dir, stem)?;
    }
    Ok(kinds.iter().map(|(_, stem)| *stem).collect())
}
