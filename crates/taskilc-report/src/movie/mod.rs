//! A run made into frames, and the animated GIF of chosen trials (issue 18): the chain read
//! back from a run's `summary.json`, its recorded trials from the CSVs decimated to the frames
//! the eye needs, the data the player's script reads, and the GIF drawn frame by frame.
//!
//! A movie is rebuilt from a run's files alone, so that `taskilc run` and `taskilc animate
//! RUN_DIR` make the same player; the player's page is [`crate::html::player`].

pub mod chain;
pub mod data;
pub mod frames;
pub mod gif;
