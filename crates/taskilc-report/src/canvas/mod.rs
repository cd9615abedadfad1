//! Drawing figures: the embedded font, the two backends that draw its glyphs' outlines (PNG
//! and SVG, so that the same input gives byte-identical files), what every figure has around
//! its data (a heading, a key, windows of equal scales), the pieces the figures of runs draw
//! with, and those figures: paths, responses against time, convergence, signals.

pub(crate) mod font;
pub(crate) mod png;
mod svg;
mod text;

pub mod chart;
pub mod convergence;
pub mod figure;
pub mod frame;
pub mod paths;
pub mod signals;
pub mod time;
