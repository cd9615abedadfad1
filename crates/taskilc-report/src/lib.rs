//! # taskilc-report
//!
//! Pictures of runs: the figures of one run ([`figures`]) and the paper's report ([`paper`]),
//! Section II's analysis of the learned input against the ideal one ([`analysis`], Figs.
//! 13-14), the preview of a desired path ([`preview`]), a sweep's figures ([`sweep`]), the
//! imperfect-world studies ([`studies`]), the open benchmark's page ([`benchmark`]) and the animated player of a run with its GIF
//! ([`animate`]). Every figure is drawn as PNG and SVG with an embedded font ([`canvas`]), so
//! that the same input gives byte-identical files.
//!
//! ## Layers
//!
//! The modules, from the foundation up. A module uses only modules of layers above it in this
//! list and its own parts; never a module of a later layer, nor one that shares its layer.
//! Inside a module with parts, its parts are layered the same way, and a part never imports
//! from its parent (which only declares its parts and re-exports them). `tests/architecture.rs`
//! reads this list and checks every import of every file against it.
//!
//! 1. `canvas`: drawing figures, knowing nothing of runs' files
//!    1. `canvas::font`: the embedded font, registered once
//!    2. `canvas::text`: text laid out at the font's own advances, shared by the backends
//!    3. `canvas::png`, `canvas::svg`: the PNG and SVG backends that draw text as outlines
//!    4. `canvas::figure`: the `Figure` trait, and writing a figure as PNG and SVG
//!    5. `canvas::frame`: heading, key, windows of equal scales
//!    6. `canvas::chart`: colours, ticks, the arm, trial and desired paths, charts of the plane
//!    7. `canvas::paths`, `canvas::time`, `canvas::convergence`, `canvas::signals`: the figures
//!       of runs
//! 2. `movie`: a run folder made into frames, and the GIF
//!    1. `movie::chain`: the kinematic chain read back from `summary.json`
//!    2. `movie::frames`: the `Movie`, its trials decimated to the player's frames
//!    3. `movie::data`, `movie::gif`: the data the player's script reads; the animated GIF
//! 3. `html`: the pages
//!    1. `html::page`: escaping, and the reports' head
//!    2. `html::player`, `html::tables`: the player's page; the tables about one experiment
//!    3. `html::run`, `html::paper`: the report of one run; the paper's report
//! 4. `figures`, `analysis`, `certificate`, `preview`, `sweep`, `studies`, `benchmark`: the
//!    figures of one experiment's run as the paper draws them; Section II's analysis; the
//!    convergence certificate; a path before it runs; a sweep's figures; the imperfect-world
//!    studies; the open benchmark's page
//!    1. `studies::plan`: what each study asks and its experiments
//!    2. `studies::run`: running them
//!    3. `studies::report`: their figures, `studies.json` and `report.html`
//! 5. `animate`: a run folder's player and its GIF, written
//! 6. `paper`: the paper's report folder, written
//!
//! What they draw and write is the core's types: a [`taskilc_output::Run`] (the experiment,
//! its integration, a small [`taskilc_output::Metadata`] and the trials' outcome), so that an
//! experiment built in code gets the same figures and reports as one loaded from a file.
#![warn(missing_docs)]

pub mod analysis;
pub mod animate;
pub mod benchmark;
pub mod canvas;
pub mod certificate;
pub mod figures;
pub mod html;
pub mod movie;
pub mod paper;
pub mod preview;
pub mod studies;
pub mod sweep;
