//! `taskilc animate`: a run folder's player (`animation.html`) rebuilt from the folder's own
//! files, and an animated GIF of chosen trials; what `taskilc run` and the paper's report call
//! to write each run's player.

use crate::html::player::{self, PLAYER_FILE};
use crate::movie::frames::{Movie, MovieError};
use crate::movie::gif::write_gif;
use std::path::Path;
use taskilc_output::run_dir::RunFolder;

/// Writes `animation.html` into the run folder `dir` from its own files (atomically: a failed
/// write leaves no half file). Returns the movie it drew.
pub fn write_player(dir: &Path) -> Result<Movie, MovieError> {
    write_player_of(&taskilc_output::run_dir::open_run(dir)?)
}

/// The player page [`write_player`] would write into the run folder `dir`, as text; nothing
/// is written.
pub fn player_page(dir: &Path) -> Result<String, MovieError> {
    let run = taskilc_output::run_dir::open_run(dir)?;
    Ok(player::page(&Movie::from_run(&run, None)?))
}

/// [`write_player`] of a run folder already open.
fn write_player_of(run: &RunFolder) -> Result<Movie, MovieError> {
    let movie = Movie::from_run(run, None)?;
    taskilc_output::logs::write_file_atomically(&run.dir.join(PLAYER_FILE), player::page(&movie))?;
    Ok(movie)
}

/// What [`animate`] wrote.
#[derive(Clone, Debug)]
pub struct Animated {
    /// The player.
    pub player: std::path::PathBuf,
    /// Said when the player leaves trials out.
    pub note: Option<String>,
    /// The GIF and its number of frames, if one was asked for.
    pub gif: Option<(std::path::PathBuf, usize)>,
}

/// `taskilc animate`: rebuilds the player of the run folder `dir` and, with `gif`, writes an
/// animated GIF of the trials `trials` names (`first,last`, numbers: as [`taskilc_output::parse_trials`] reads them). Every
/// request is checked before anything is written; refusals are one line ([`MovieError`]).
pub fn animate(
    dir: &Path,
    gif: Option<&Path>,
    trials: Option<&str>,
) -> Result<Animated, MovieError> {
    let run = taskilc_output::run_dir::open_run(dir)?;
    let gif_movie = match gif {
        Some(path) => {
            let shown = path.display();
            if path.is_dir() {
                return Err(MovieError::Other(format!(
                    "{shown}: is a folder, not a file"
                )));
            }
            let parent = path.parent().filter(|p| !p.as_os_str().is_empty());
            if parent.is_some_and(|p| !p.is_dir()) {
                return Err(MovieError::Other(format!(
                    "{shown}: its folder does not exist"
                )));
            }
            let last = run.summary["trials"].as_array().map_or(0, Vec::len);
            let chosen = match trials {
                Some(list) => {
                    let chosen = taskilc_output::parse_trials(list, last).map_err(|why| {
                        MovieError::Trials {
                            list: list.to_string(),
                            why,
                        }
                    })?;
                    if chosen.is_empty() {
                        return Err(MovieError::Trials {
                            list: list.to_string(),
                            why: "names no trial for the GIF".into(),
                        });
                    }
                    chosen
                }
                // the first and the last trial the run recorded
                None => {
                    let recorded: Vec<usize> = run.trials.iter().map(|(n, _)| *n).collect();
                    let mut ends: Vec<usize> = recorded
                        .first()
                        .into_iter()
                        .chain(recorded.last())
                        .copied()
                        .collect();
                    ends.dedup();
                    ends
                }
            };
            Some(Movie::from_run(&run, Some(&chosen))?)
        }
        None if trials.is_some() => {
            return Err(MovieError::TrialsWithoutGif);
        }
        None => None,
    };
    let movie = write_player_of(&run)?;
    let gif = match (gif, gif_movie) {
        (Some(path), Some(m)) => Some((path.to_path_buf(), write_gif(&m, path)?)),
        _ => None,
    };
    Ok(Animated {
        player: dir.join(PLAYER_FILE),
        note: movie.note,
        gif,
    })
}
