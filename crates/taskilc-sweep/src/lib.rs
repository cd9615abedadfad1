//! # taskilc-sweep
//!
//! Studies at scale: a sweep file ([`spec`]) names a base experiment and the parameters to vary,
//! by their dotted paths in the experiment file, as a full-factorial grid and a seeded Monte
//! Carlo; every case is the base with its overrides, checked exactly as a file would be, run
//! for its trials with only the metrics kept ([`run`]). Cases run on every core, in shards for
//! a cluster's job array, resumable, merged into one results table whose bytes do not depend on
//! how the cases were split ([`shard`]).
#![warn(missing_docs)]

pub mod benchmark;
#[cfg(feature = "parquet")]
pub mod parquet_out;
pub mod run;
pub mod shard;
pub mod spec;

pub use run::{
    CERTIFICATE_COLUMNS, CaseCertificate, CaseResult, Integrations, METRICS, run_case, run_cases,
    run_cases_sharing, run_sharing, run_together,
};
pub use shard::{JobArray, Shard, ShardError, ShardRunError, merge, run_shard};
pub use spec::{Axis, Distribution, Draw, Listed, Random, Sweep};

/// Runs every case of `sweep` into `dir` as one shard and merges: the same files the shards of
/// a cluster run merge into.
pub fn run_all(
    sweep: &Sweep,
    dir: &std::path::Path,
    jobs: Option<usize>,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<Vec<CaseResult>, String> {
    run_shard(sweep, Shard::ALL, dir, jobs, progress)?;
    merge(dir, sweep)
}
