//! The desired task-space motion x_d(t): timing laws and the paper's paths ([`trajectory`],
//! eqs. 19, 20, 22, 29), cubic splines ([`spline`]), paths drawn as strokes from waypoints,
//! drawings and text ([`strokes`]), and the pen's lift between strokes ([`pen`]).

pub mod pen;
pub mod spline;
pub mod strokes;
pub mod trajectory;
