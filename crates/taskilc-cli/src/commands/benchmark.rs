//! `taskilc benchmark`: the open benchmark's grid, run and ranked.

use super::common::{Failure, shard_message};
use crate::print::say;
use std::path::Path;
use taskilc_sweep::Shard;
use taskilc_sweep::benchmark::{self, Selection};

/// `taskilc benchmark`: the selection's cells (or one shard of them), then, when every cell
/// is run, the leaderboard.
pub fn benchmark(
    (tasks, worlds, laws, trials): (Option<&str>, Option<&str>, Option<&str>, Option<usize>),
    jobs: Option<usize>,
    out: Option<&Path>,
    shard: Option<&str>,
    (merge_only, quiet): (bool, bool),
) -> Result<(), Failure> {
    if jobs == Some(0) {
        return Err("--jobs = 0: must be at least 1".to_string().into());
    }
    let selection = Selection::parse(tasks, worlds, laws, trials)
        .map_err(|e| format!("--{} = {}: {}", e.path, e.value, e.reason))?;
    let shard = match shard {
        Some(s) => Some(Shard::parse(s).map_err(shard_message)?),
        None => Shard::from_env(&|v| std::env::var(v).ok(), None).map_err(shard_message)?,
    };
    let shard = shard.unwrap_or(Shard::ALL);
    let dir = out.map_or_else(|| Path::new("out").join("benchmark"), Path::to_path_buf);
    let started = std::time::Instant::now();
    let planned = benchmark::plan(&selection);
    for p in &planned {
        if let Err(why) = &p.ready {
            say!("{}: {why}", p.task.name);
        }
    }
    if benchmark::cases(&planned) == 0 {
        return Err("benchmark: no task of the selection can run (see above)"
            .to_string()
            .into());
    }
    let mut ran = 0;
    if !merge_only {
        let bar = if quiet {
            indicatif::ProgressBar::hidden()
        } else {
            indicatif::ProgressBar::new(0)
        };
        bar.set_style(
            indicatif::ProgressStyle::with_template(
                "benchmark {prefix} [{bar:30}] cell {pos}/{len} (eta {eta})",
            )
            .expect("valid template"),
        );
        bar.set_prefix(format!("shard {}/{}", shard.k, shard.n));
        ran = benchmark::run(&planned, shard, &dir, jobs, &|done, total| {
            bar.set_length(total as u64);
            bar.set_position(done as u64)
        })?;
        bar.finish_and_clear();
    }
    if shard.n > 1 && !merge_only {
        say!(
            "benchmark: shard {}/{}: {ran} cells run in {:.1} s; once every shard is done, `taskilc benchmark --merge --out {}` with the same selection writes the leaderboard",
            shard.k,
            shard.n,
            started.elapsed().as_secs_f64(),
            dir.display()
        );
        return Ok(());
    }
    let cells = benchmark::merge_all(&planned, &selection, &dir)?;
    taskilc_report::benchmark::write_report(
        &dir,
        &benchmark::title_line(&selection),
        &cells,
        &selection.laws,
    )?;
    let failed = cells.iter().filter(|c| c.status == "failed").count();
    let na = cells
        .iter()
        .filter(|c| c.status == "not-applicable")
        .count();
    say!(
        "benchmark {}: {} cells ({ran} run now) in {:.1} s: {} ok, {failed} failed, {na} not applicable",
        benchmark::VERSION,
        cells.len(),
        started.elapsed().as_secs_f64(),
        cells.len() - failed - na
    );
    for s in benchmark::board::summary(&cells, &selection.laws) {
        say!(
            "  {:<13} first places {:>3}   mean place {}   tenfold in {:>3} of {} cells",
            s.law,
            s.wins,
            s.mean_place.map_or("-".into(), |m| format!("{m:.2}")),
            s.tenfold,
            s.placed
        );
    }
    say!("wrote {}", dir.join("leaderboard.md").display());
    Ok(())
}
