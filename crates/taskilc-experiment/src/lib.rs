//! # taskilc-experiment
//!
//! Experiment files of [taskilc]: TOML in SI units (angles in degrees where a person types them),
//! read strictly into the typed [`ExperimentSpec`], overridden by dotted path ([`Override`]), built
//! into the core's [`Experiment`](taskilc::Experiment) and checked by the core's one rule set
//! ([`Experiment::validate`](taskilc::Experiment::validate)). Every refusal is one [`InputError`]
//! line naming the file, the field path as the file reads (`robot.joints[2].inertia_kgm2`, list
//! positions from 1, as joints are numbered), the value and the reason, with the line when known.
//!
//! The paper's experiments are the `experiments/*.toml` files, embedded once ([`presets`]): the
//! one source of the paper's values.
//!
//! ```
//! let loaded = taskilc_experiment::preset("lissajous").unwrap();
//! assert_eq!(loaded.experiment.trials, 10);
//! let faster = taskilc_experiment::Source::preset("lissajous")
//!     .unwrap()
//!     .load(&[taskilc_experiment::Override::parse("learning.phi=6").unwrap()])
//!     .unwrap();
//! assert_eq!(faster.experiment.learning.phi(), 6.0);
//! ```
#![warn(missing_docs)]

pub mod build;
mod error;
mod files;
mod load;
mod overrides;
pub mod presets;
pub mod schema;
pub mod svg;
pub mod text;

pub use error::InputError;
pub use files::Files;
pub use load::{
    Loaded, Metadata, Parameter, Source, all_presets, load, parse, parse_in, parse_with, preset,
};
pub use overrides::Override;
pub use schema::ExperimentSpec;
