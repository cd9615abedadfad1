//! # taskilc-report
//!
//! Pictures of runs: the paper's figures ([`figures`], drawn by [`plot`] as PNG and SVG with an
//! embedded font so that the same input gives byte-identical files), Section II's analysis of
//! the learned input against the ideal one ([`analysis`], Figs. 13-14) and the paper's HTML
//! report ([`paper`]), and the animated player of a run with its GIF ([`animation`], [`gif`]).
#![warn(missing_docs)]

pub mod analysis;
pub mod animation;
pub mod figures;
pub mod frame;
pub mod gif;
pub mod paper;
pub mod plot;
mod pngtext;
pub mod preview;
pub mod studies;
mod svgtext;
pub mod sweep;
