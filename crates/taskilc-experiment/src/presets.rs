//! The built-in experiments: the project's `experiments/*.toml` files, embedded once, with the
//! robot files they name. The paper's ([`NAMES`]) are the one source of its values (printed,
//! derived or reconstructed, as each file's comments and `[provenance]` table say); the others
//! ([`BEYOND`]) go beyond it.

/// The built-in experiments by name, with their text.
pub const PRESETS: [(&str, &str); 21] = [
    (
        "lissajous",
        include_str!("../../../experiments/lissajous.toml"),
    ),
    (
        "lissajous-posture2",
        include_str!("../../../experiments/lissajous-posture2.toml"),
    ),
    (
        "triangle",
        include_str!("../../../experiments/triangle.toml"),
    ),
    (
        "triangle-pi",
        include_str!("../../../experiments/triangle-pi.toml"),
    ),
    (
        "handwriting-circle",
        include_str!("../../../experiments/handwriting-circle.toml"),
    ),
    (
        "lissajous-urdf",
        include_str!("../../../experiments/lissajous-urdf.toml"),
    ),
    (
        "handwriting-circle-urdf",
        include_str!("../../../experiments/handwriting-circle-urdf.toml"),
    ),
    (
        "arm7-circle",
        include_str!("../../../experiments/arm7-circle.toml"),
    ),
    (
        "waypoints",
        include_str!("../../../experiments/waypoints.toml"),
    ),
    (
        "write-ilc",
        include_str!("../../../experiments/write-ilc.toml"),
    ),
    (
        "handwriting-text",
        include_str!("../../../experiments/handwriting-text.toml"),
    ),
    (
        "svg-drawing",
        include_str!("../../../experiments/svg-drawing.toml"),
    ),
    (
        "handwriting-word",
        include_str!("../../../experiments/handwriting-word.toml"),
    ),
    ("noise", include_str!("../../../experiments/noise.toml")),
    (
        "noise-qfilter",
        include_str!("../../../experiments/noise-qfilter.toml"),
    ),
    (
        "mismatch-friction",
        include_str!("../../../experiments/mismatch-friction.toml"),
    ),
    (
        "rate-1000",
        include_str!("../../../experiments/rate-1000.toml"),
    ),
    (
        "rate-slow-gains",
        include_str!("../../../experiments/rate-slow-gains.toml"),
    ),
    (
        "reset-errors",
        include_str!("../../../experiments/reset-errors.toml"),
    ),
    (
        "saturation",
        include_str!("../../../experiments/saturation.toml"),
    ),
    (
        "arm7-mjcf-circle",
        include_str!("../../../experiments/arm7-mjcf-circle.toml"),
    ),
];

/// The files the built-in experiments name (`robot.file`, `motion.svg.file`), by that name.
pub const ROBOTS: [(&str, &str); 5] = [
    (
        "robots/planar4.urdf",
        include_str!("../../../experiments/robots/planar4.urdf"),
    ),
    (
        "robots/handwriting4.urdf",
        include_str!("../../../experiments/robots/handwriting4.urdf"),
    ),
    (
        "robots/arm7.urdf",
        include_str!("../../../experiments/robots/arm7.urdf"),
    ),
    (
        "robots/arm7.xml",
        include_str!("../../../experiments/robots/arm7.xml"),
    ),
    (
        "drawings/leaf.svg",
        include_str!("../../../experiments/drawings/leaf.svg"),
    ),
];

/// The text of a built-in robot file.
pub fn robot_file(name: &str) -> Option<&'static str> {
    let name = name.trim_start_matches("./");
    ROBOTS.iter().find(|(n, _)| *n == name).map(|(_, t)| *t)
}

/// The built-in experiments beyond the paper: the planar arm and the hand-writing robot from
/// their URDF files, a seven-joint arm drawing in space (from its URDF and its MJCF file),
/// waypoints, and written text.
pub const BEYOND: [&str; 8] = [
    PRESETS[5].0,
    PRESETS[6].0,
    PRESETS[7].0,
    PRESETS[8].0,
    PRESETS[9].0,
    PRESETS[10].0,
    PRESETS[11].0,
    PRESETS[20].0,
];

/// The built-in experiments of the imperfect-world studies (`taskilc studies`): noisy sensors
/// with and without a Q-filter, a heavier robot with friction, digital controllers, reset
/// errors, saturating actuators.
pub const STUDIES: [&str; 7] = [
    PRESETS[13].0,
    PRESETS[14].0,
    PRESETS[15].0,
    PRESETS[16].0,
    PRESETS[17].0,
    PRESETS[18].0,
    PRESETS[19].0,
];

/// Every built-in experiment's name, the paper's first.
pub fn all_names() -> Vec<&'static str> {
    PRESETS.iter().map(|(n, _)| *n).collect()
}

/// The paper's experiments' names, in the paper's order.
pub const NAMES: [&str; 5] = [
    PRESETS[0].0,
    PRESETS[1].0,
    PRESETS[2].0,
    PRESETS[3].0,
    PRESETS[4].0,
];

/// The experiment commands use when given none: Section III's Lissajous figure.
pub const DEFAULT: &str = "lissajous";

/// The text of a built-in experiment.
pub fn text(name: &str) -> Option<&'static str> {
    PRESETS.iter().find(|(n, _)| *n == name).map(|(_, t)| *t)
}

/// How a built-in experiment is named in messages: `<built-in lissajous>`.
pub fn source_name(name: &str) -> String {
    format!("<built-in {name}>")
}
