//! `taskilc sweep` and `taskilc sweep merge`.

use super::common::{Failure, shard_message, shard_run_message};
use crate::print::say;
use std::path::Path;
use taskilc_output::{self as output};

/// `taskilc sweep FILE`: every case of a sweep, or one shard of it.
pub fn sweep(
    file: Option<&Path>,
    jobs: Option<usize>,
    out: Option<&Path>,
    (shard, shard_count): (Option<&str>, Option<usize>),
    keep_records: Option<&str>,
    quiet: bool,
) -> Result<(), Failure> {
    use taskilc_sweep::{Shard, Sweep};
    let Some(file) = file else {
        return Err(
            "taskilc sweep: give a sweep file (or `taskilc sweep merge DIR`); see --help"
                .to_string()
                .into(),
        );
    };
    if jobs == Some(0) {
        return Err("--jobs = 0: must be at least 1".to_string().into());
    }
    if shard_count == Some(0) {
        return Err("--shard-count = 0: must be at least 1".to_string().into());
    }
    let sweep = Sweep::load(file).map_err(|e| e.to_string())?;
    let given = shard.map(Shard::parse).transpose().map_err(shard_message)?;
    if let (Some(s), Some(n)) = (given, shard_count)
        && s.n != n
    {
        return Err(format!(
            "--shard = {}/{} and --shard-count = {n} disagree: give one",
            s.k, s.n
        )
        .into());
    }
    let stem = file.file_stem().and_then(|s| s.to_str()).unwrap_or("sweep");
    let dir = out
        .map(Path::to_path_buf)
        .unwrap_or_else(|| Path::new("out").join(stem));
    // the number of shards from what the user states or the folder records, never only from
    // the size of the array that runs (a task resubmitted alone is an array of one)
    let (shard, _) = Shard::resolve(given, shard_count, &|v| std::env::var(v).ok(), &dir)
        .map_err(resolve_message)?;
    let whole = shard.n == 1;
    let keep: Vec<usize> = match keep_records {
        None => Vec::new(),
        Some(list) => list
            .split(',')
            .map(|t| {
                t.trim()
                    .parse::<usize>()
                    .ok()
                    .filter(|&id| id < sweep.cases())
                    .ok_or_else(|| {
                        format!(
                            "--keep-records = {list}: {t:?} is not a case of this sweep (0 to {})",
                            sweep.cases() - 1
                        )
                    })
            })
            .collect::<Result<_, _>>()?,
    };
    let total = shard.cases(sweep.cases()).len();
    let bar = if quiet {
        indicatif::ProgressBar::hidden()
    } else {
        indicatif::ProgressBar::new(total as u64)
    };
    bar.set_style(
        indicatif::ProgressStyle::with_template("{prefix} [{bar:30}] case {pos}/{len} (eta {eta})")
            .expect("valid template"),
    );
    bar.set_prefix(format!("{stem} shard {}/{}", shard.k, shard.n));
    let started = std::time::Instant::now();
    let ran = taskilc_sweep::run_shard(&sweep, shard, &dir, jobs, &|done, _| {
        bar.set_position(done as u64)
    })
    .map_err(shard_run_message)?;
    bar.finish_and_clear();
    // the kept cases again (a case is deterministic), every trial written
    for &id in keep.iter().filter(|id| *id % shard.n == shard.k) {
        keep_case(&sweep, id, &dir)?;
    }
    let elapsed = started.elapsed().as_secs_f64();
    if whole {
        let cases = taskilc_sweep::merge(&dir, &sweep)?;
        taskilc_report::sweep::write_figures(&dir, &sweep, &cases)?;
        let failed = cases.iter().filter(|c| c.status != "ok").count();
        let converged = cases.iter().filter(|c| c.converged == Some(true)).count();
        say!(
            "{}: {} cases ({ran} run now) in {elapsed:.2} s: {converged} converged, {failed} failed or refused",
            sweep.name,
            cases.len()
        );
        say!("wrote {}", dir.join("results.csv").display());
    } else {
        say!(
            "{}: shard {}/{}: {total} cases ({ran} run now) in {elapsed:.2} s; merge with `taskilc sweep merge {}` once every shard is done",
            sweep.name,
            shard.k,
            shard.n,
            dir.display()
        );
    }
    Ok(())
}

/// A shard that could not be resolved, in the command line's terms.
fn resolve_message(e: taskilc_sweep::ShardError) -> String {
    use taskilc_sweep::ShardError;
    use taskilc_sweep::shard::Count;
    let from = |count: Count| match count {
        Count::Shard => "--shard",
        Count::Given => "--shard-count",
        Count::Folder => "as --out's shard files record",
        Count::ArraySize => "SLURM_ARRAY_TASK_COUNT, the size of the job array running",
        Count::Whole => "no --shard and no job array: the whole sweep",
    };
    match e {
        ShardError::NotAShard {
            index,
            array,
            n,
            count,
        } => {
            let hint = if count == Count::ArraySize {
                "; state the number of shards with --shard-count N (deploy/slurm.sh's third argument)"
            } else {
                ""
            };
            format!(
                "{} = {index}: not a shard of {n} ({}): must be 0 to {}{hint}",
                array.index_variable(),
                from(count),
                n.saturating_sub(1)
            )
        }
        ShardError::Contradicts {
            n,
            count,
            recorded,
            file,
        } => format!(
            "{}: the output folder's shards are of {recorded}, this run's of {n} ({}): run it as one of {recorded} (--shard-count {recorded}), or use another --out",
            file.display(),
            from(count)
        ),
        other => shard_message(other),
    }
}

/// Runs case `id` of `sweep` again and writes each trial's CSV into `records/case-ID/` under
/// `dir`.
fn keep_case(sweep: &taskilc_sweep::Sweep, id: usize, dir: &Path) -> Result<(), Failure> {
    let loaded = sweep
        .base
        .load(&sweep.overrides(id))
        .map_err(|e| e.to_string())?;
    let exp = &loaded.experiment;
    let sub = dir.join("records").join(format!("case-{id}"));
    std::fs::create_dir_all(&sub).map_err(|e| format!("{}: {e}", sub.display()))?;
    let mut learner = exp
        .learner_with(loaded.integration)
        .map_err(|e| e.to_string())?;
    let mut rec = learner.new_record();
    for n in 1..=exp.trials {
        if learner.run_trial(&mut rec).is_err() {
            break;
        }
        output::write_trial_csv(&sub.join(format!("trial-{n:02}.csv")), &rec)?;
    }
    Ok(())
}

/// `taskilc sweep merge DIR`.
pub fn sweep_merge(dir: &Path) -> Result<(), Failure> {
    let manifest = std::fs::read_dir(dir)
        .map_err(|e| format!("{}: {e}", dir.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .find(|p| {
            p.file_name()
                .and_then(|n| n.to_str())
                .is_some_and(|n| n.starts_with("shard-") && n.ends_with(".json"))
        })
        .ok_or_else(|| {
            format!(
                "{}: no shard manifests (shard-K-of-N.json): nothing to merge",
                dir.display()
            )
        })?;
    let text =
        std::fs::read_to_string(&manifest).map_err(|e| format!("{}: {e}", manifest.display()))?;
    let m: serde_json::Value = serde_json::from_str(&text)
        .map_err(|e| format!("{}: not a shard manifest: {e}", manifest.display()))?;
    let file = m["file"].as_str().ok_or_else(|| {
        format!(
            "{}: not a shard manifest: no sweep file named",
            manifest.display()
        )
    })?;
    let sweep = taskilc_sweep::Sweep::load(Path::new(file)).map_err(|e| e.to_string())?;
    let cases = taskilc_sweep::merge(dir, &sweep)?;
    say!(
        "{}: merged {} cases into {}",
        sweep.name,
        cases.len(),
        dir.join("results.csv").display()
    );
    Ok(())
}
