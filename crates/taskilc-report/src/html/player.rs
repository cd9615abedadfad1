//! The player's page (`animation.html`): one self-contained HTML file that draws the arm at
//! each frame from a movie's data, the desired path, the endpoint's trace and (with contact)
//! the pen force, with play, pause, a time slider, speeds, a trial selector and the
//! convergence plot. Its style and script (`player/`) are inlined; it needs no network.

use super::page::esc;
use crate::movie::frames::Movie;

/// The player's page: the style, the pure functions and the player, inlined.
const CSS: &str = include_str!("../../player/player.css");
const CORE_JS: &str = include_str!("../../player/core.js");
const UI_JS: &str = include_str!("../../player/ui.js");

/// The player file of a run folder.
pub const PLAYER_FILE: &str = "animation.html";

/// The player of `movie`: one HTML file, its data, style and script inlined; no network.
pub fn page(movie: &Movie) -> String {
    // no "<" in the script element's text: "</script>" or "<!--" would end or hide it
    let data = movie.data_json().to_string().replace('<', "\\u003c");
    format!(
        "<!DOCTYPE html><html lang=\"en\"><head><meta charset=\"utf-8\">\
         <meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\
         <title>{title}</title><style>{CSS}</style></head>\n<body><div id=\"taskilc-player\"></div>\n\
         <script type=\"application/json\" id=\"taskilc-data\">{data}</script>\n\
         <script>{CORE_JS}</script>\n<script>{UI_JS}</script></body></html>\n",
        title = esc(&format!("{} (player)", movie.title)),
    )
}
