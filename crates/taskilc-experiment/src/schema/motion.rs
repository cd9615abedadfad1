//! `[motion]`: the timing law and the path (the paper's, waypoints, a CSV, an SVG, text).

use serde::Deserialize;

/// `[motion]`: the path, its timing and the hold after it.
#[derive(Clone, Debug, PartialEq)]
pub struct MotionSpec {
    /// Hold of the end point after the motion (s).
    pub hold_s: f64,
    /// Timing law of the path parameter.
    pub timing: TimingSpec,
    /// The path, by its table.
    pub path: PathSpec,
}

/// `motion.timing`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum TimingSpec {
    /// Minimum jerk (eq. 20).
    MinJerk,
    /// Cubic (eq. 29).
    Cubic,
}

/// The path table under `[motion]`.
#[derive(Clone, Debug, PartialEq)]
pub enum PathSpec {
    /// `[motion.lissajous]` (eq. 19) traversed in `duration_s`.
    Lissajous {
        /// `motion.duration_s`: the time T of the figure (s).
        duration_s: f64,
        /// The figure.
        figure: LissajousSpec,
    },
    /// `[motion.polyline]` (eq. 22), whose duration follows from its edges.
    Polyline(PolylineSpec),
    /// `[motion.circle]` (eq. 28) traversed in `duration_s`.
    Circle {
        /// `motion.duration_s`: the time T of the circle (s).
        duration_s: f64,
        /// The circle.
        circle: CircleSpec,
    },
    /// `[motion.waypoints]`: through points, smoothly or stopping at each.
    Waypoints(WaypointsSpec),
    /// `[motion.csv]`: a sampled path from a file.
    Csv(CsvPathSpec),
    /// `[motion.text]`: written text.
    Text(TextSpec),
    /// `[motion.svg]`: a drawing.
    Svg(SvgSpec),
}

/// `[motion.svg]`: the paths of an SVG file, scaled into a box of the task plane.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SvgSpec {
    /// The file, relative to the experiment file.
    pub file: String,
    /// Draw only this element (and what it holds); default the whole drawing.
    pub element_id: Option<String>,
    /// The box `[x0, y0, x1, y1]` in the first two task coordinates (m); the drawing keeps its
    /// aspect ratio, centred.
    #[serde(deserialize_with = "crate::schema::fixed::box2")]
    pub box_m: [f64; 4],
    /// With a third task coordinate, where the drawing lies along it (m).
    #[serde(default)]
    pub third_m: f64,
    /// The average speed along each piece (m/s).
    pub speed_mps: f64,
}

/// `[motion.text]`: text written in a single-stroke Hershey font, strokes joined by travel moves.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TextSpec {
    /// What to write (printable ASCII and spaces).
    pub text: String,
    /// The height of a capital letter (m).
    pub height_m: f64,
    /// Where the first letter's baseline starts, one entry per task coordinate (m).
    pub origin_m: Vec<f64>,
    /// The average speed along each stroke and travel move (m/s).
    pub speed_mps: f64,
    /// Slant to the right (deg), default 0.
    #[serde(default)]
    pub slant_deg: f64,
    /// `"sans"` (default) or `"script"`.
    #[serde(default = "sans")]
    pub font: crate::text::Font,
}

fn sans() -> crate::text::Font {
    crate::text::Font::Sans
}

/// `[motion.waypoints]`: points passed smoothly (a C² path, at rest only at both ends) or
/// stopped at one by one (eq. 22), at given times or at a speed.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WaypointsSpec {
    /// The points, one entry per task coordinate each (m).
    pub points_m: Vec<Vec<f64>>,
    /// When each point is reached (s), from 0; or give `speed_mps`.
    pub times_s: Option<Vec<f64>>,
    /// The average speed along the path (m/s); or give `times_s`.
    pub speed_mps: Option<f64>,
    /// Pass through the points without stopping (default), or stop at each.
    #[serde(default = "yes")]
    pub smooth: bool,
}

fn yes() -> bool {
    true
}

/// `[motion.csv]`: a path sampled in time, read from a CSV file with a header, resampled by a C²
/// spline (zero velocity at both ends).
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CsvPathSpec {
    /// The file, relative to the experiment file.
    pub file: String,
    /// The columns of time and of each task coordinate; default `t` and the coordinates' names
    /// (`["t", "x", "y"]`). A run's own CSV read back: `["t", "x_d", "y_d"]`.
    pub columns: Option<Vec<String>>,
}

impl PathSpec {
    /// The table's name under `[motion]`: `lissajous`, `polyline` or `circle`.
    pub fn table(&self) -> &'static str {
        match self {
            Self::Lissajous { .. } => "lissajous",
            Self::Polyline(_) => "polyline",
            Self::Circle { .. } => "circle",
            Self::Waypoints(_) => "waypoints",
            Self::Csv(_) => "csv",
            Self::Text(_) => "text",
            Self::Svg(_) => "svg",
        }
    }
}

/// `[motion.lissajous]`: x = c_x + a_x cos(n_x w), y = c_y + a_y sin(n_y w).
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LissajousSpec {
    /// Centre (m): one entry per task coordinate; the figure lies in the plane of the first
    /// two.
    pub center_m: Vec<f64>,
    /// Amplitudes (m).
    #[serde(deserialize_with = "crate::schema::fixed::xy")]
    pub amplitude_m: [f64; 2],
    /// Harmonic numbers n_x, n_y.
    #[serde(deserialize_with = "crate::schema::fixed::harmonics")]
    pub harmonics: [f64; 2],
}

/// `[motion.polyline]`: straight edges with the timing law, a dwell at each vertex reached.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PolylineSpec {
    /// Vertices, in order (m), one entry per task coordinate each.
    pub vertices_m: Vec<Vec<f64>>,
    /// Time per edge T (s).
    pub edge_time_s: f64,
    /// Rest at each vertex reached (s).
    pub dwell_s: f64,
}

/// `[motion.circle]`: x = c_x + r sin w, y = c_y - r cos w.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CircleSpec {
    /// Centre (m): one entry per task coordinate; the circle lies in the plane of the first two.
    pub center_m: Vec<f64>,
    /// Radius (m).
    pub radius_m: f64,
}
