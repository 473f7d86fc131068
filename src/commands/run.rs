//! `stormlife run STUDY.toml`: the life-cycle Monte Carlo study, whole, resumed or one shard.
//!
//! Shards: `--shard K/N` names the shard; `--shards N` takes K from the scheduler's task index,
//! `SLURM_ARRAY_TASK_ID` (Slurm job arrays, `--array=0-(N-1)`) or `JOB_COMPLETION_INDEX`
//! (Kubernetes Indexed Jobs, `completions: N`), both 0-based. Without `--out`, shard K writes
//! to `results/<study name>/shards/K`.

use super::Global;
use crate::progress;
use std::path::PathBuf;
use stormlife::lifecycle::target::first_below;
use stormlife::pipeline::library_cache::LibraryUse;
use stormlife::pipeline::{
    self, Orchestration, Progress, RunOptions, RunOutcome, RunSummary, Shard,
};
use stormlife::study::{Overrides, Plan};
use stormlife::{Error, Result};

/// Environment variables that carry a scheduler's 0-based task index, in the order read.
pub const SHARD_INDEX_VARS: [&str; 2] = ["SLURM_ARRAY_TASK_ID", "JOB_COMPLETION_INDEX"];

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Study file (TOML).
    pub study: PathBuf,
    /// Output folder (default: results/<study name>). A folder of an earlier finished run (of
    /// any study) is replaced whole: every file that run wrote is removed first. A folder of an
    /// unfinished run is refused (add --resume to continue it). A folder holding files
    /// stormlife did not write (no manifest.json) is refused unless --force.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Write into an output folder that holds files stormlife did not write: files with
    /// stormlife's names (annual.parquet, plots/pf.svg, …) are replaced, the others kept.
    #[arg(long)]
    pub force: bool,
    /// Number of realisations overriding the study's.
    #[arg(long)]
    pub realisations: Option<u64>,
    /// Seed overriding the study's.
    #[arg(long)]
    pub seed: Option<u64>,
    /// Worker threads (default: one per core). Results do not depend on it.
    #[arg(long)]
    pub threads: Option<usize>,
    /// Continue the run in the output folder: keep its finished blocks, compute the rest, then
    /// assemble. The study, seed and realisations must be the same (checked). Starts the run if
    /// the folder holds none. The results are identical to an uninterrupted run. A run stopped
    /// by Ctrl-C (exit status 130) prints the command that continues it.
    #[arg(long)]
    pub resume: bool,
    /// Compute only shard K of N (0 ≤ K < N), a contiguous slice of the run's blocks, and leave
    /// its blocks in the output folder for `stormlife merge`.
    #[arg(long, value_name = "K/N", conflicts_with = "shards")]
    pub shard: Option<Shard>,
    /// Compute one of N shards, K taken from SLURM_ARRAY_TASK_ID (Slurm job arrays) or
    /// JOB_COMPLETION_INDEX (Kubernetes Indexed Jobs).
    #[arg(long, value_name = "N")]
    pub shards: Option<u32>,
    /// Folder of the everyday damage library's cache (studies with a [bridge]; default:
    /// `.stormlife-cache` next to the output folder). The results do not depend on it.
    #[arg(long, value_name = "DIR", conflicts_with = "no_library_cache")]
    pub library_cache: Option<PathBuf>,
    /// Simulate the everyday damage library even if a cached one exists, and do not cache it.
    #[arg(long)]
    pub no_library_cache: bool,
    /// Put the everyday damage library in the cache (simulate it unless it is there) and stop:
    /// no realisations, no output folder. The first job of a cluster run (physics studies).
    #[arg(long, conflicts_with_all = ["no_library_cache", "library_read_only", "resume", "shard", "shards", "dry_run"])]
    pub library_only: bool,
    /// Size cap of the library cache folder (MB): after storing a library, the least recently
    /// used others are removed until the folder's libraries fit. 0: no cap.
    #[arg(long, value_name = "MB", default_value_t = stormlife::pipeline::library_cache::DEFAULT_MAX_MB)]
    pub library_cache_max_mb: u64,
    /// Use the cached everyday damage library and never simulate or write one: a missing or
    /// unusable cache file is an error (the job-array tasks after a `--library-only` job).
    #[arg(long, conflicts_with = "no_library_cache")]
    pub library_read_only: bool,
    /// Print how the run splits into blocks (and shards) and exit without running.
    #[arg(long)]
    pub dry_run: bool,
    /// What the results hold of the annual table: full (annual.parquet, a row per realisation
    /// and year), summary (annual_summary.parquet: per year the mean and the 5, 50 and 95 %
    /// quantiles over the realisations) or none. The blocks hold the full table either way, so
    /// shards may be merged with any choice. Not part of the run's identity.
    #[arg(long, value_enum, default_value_t = super::AnnualArg::Full)]
    pub annual: super::AnnualArg,
    /// Realisations per block (for tests; part of the run's identity; default by study kind).
    #[arg(long, hide = true)]
    pub block_size: Option<u64>,
}

/// The shard to run: `--shard`, or `--shards N` with the index from the scheduler.
fn shard(args: &Args) -> Result<Option<Shard>> {
    if let Some(s) = args.shard {
        return Ok(Some(s));
    }
    let Some(count) = args.shards else {
        return Ok(None);
    };
    let found: Vec<(&str, String)> = SHARD_INDEX_VARS
        .iter()
        .filter_map(|&v| std::env::var(v).ok().map(|value| (v, value)))
        .collect();
    let Some((var, value)) = found.first() else {
        if args.dry_run {
            return Ok(None);
        }
        return Err(Error::Usage(format!(
            "--shards {count}: the shard index comes from {} or {}, and neither is set; outside a scheduler give --shard K/{count}",
            SHARD_INDEX_VARS[0], SHARD_INDEX_VARS[1]
        )));
    };
    if let Some((other, v)) = found.iter().find(|(_, v)| v != value) {
        return Err(Error::Usage(format!(
            "--shards {count}: {var}={value} and {other}={v} disagree; unset one of them"
        )));
    }
    let index: u32 = value.trim().parse().map_err(|_| {
        Error::Usage(format!(
            "--shards {count}: {var}={value} is not a task index (0, 1, 2, …)"
        ))
    })?;
    Shard::new(index, count)
        .map(Some)
        .map_err(|e| Error::Usage(format!("--shards {count}: {var}={value}: {e}")))
}

/// The progress of a run: the preparatory stage (the everyday damage library) and the
/// realisations, each bar made when its stage begins, so that its clock and ETA are its own.
struct Bar {
    realisations: u64,
    quiet: bool,
    run: std::sync::OnceLock<progress::Bar>,
    stage: progress::StageBar,
}
impl Bar {
    fn run_bar(&self) -> &progress::Bar {
        self.run
            .get_or_init(|| progress::Bar::new(self.realisations, "realisations", self.quiet))
    }
    fn finish(&self) {
        if let Some(b) = self.run.get() {
            b.finish();
        }
    }
}
impl Progress for Bar {
    fn begin(&self) {
        self.run_bar();
    }
    fn advance(&self, n: u64) {
        self.run_bar().inc(n);
    }
    fn stage_begin(&self, what: &str, total: u64) {
        self.stage.begin(what, total, self.quiet);
    }
    fn stage_step(&self) {
        self.stage.step();
    }
    fn stage_done(&self) {
        self.stage.done();
    }
    fn note(&self, message: &str) {
        if !self.quiet {
            eprintln!("{message}");
        }
    }
}

/// `in 8.31 s (read study 0.02 s, resolve and modes 0.41 s, library 5.02 s, realisations 2.31 s,
/// tables and plots 0.20 s)`:
/// the wall time of the whole command and of each stage it ran.
pub fn wall_times(total_s: f64, stages: &[(&str, f64)]) -> String {
    let parts: Vec<String> = stages
        .iter()
        .map(|(name, s)| format!("{name} {s:.2} s"))
        .collect();
    if parts.is_empty() {
        format!("in {total_s:.2} s")
    } else {
        format!("in {total_s:.2} s ({})", parts.join(", "))
    }
}

pub fn execute(args: Args, global: Global) -> Result<()> {
    let started = std::time::Instant::now();
    if args.threads == Some(0) {
        return Err(Error::Usage(
            "--threads 0: give at least 1 thread (or leave it out for one per core)".into(),
        ));
    }
    let plan = Plan::load(
        &args.study,
        Overrides {
            seed: args.seed,
            realisations: args.realisations,
            sets: global.sets.clone(),
        },
    )?;
    let read_s = started.elapsed().as_secs_f64();
    let shard = shard(&args)?;
    let block_size = args
        .block_size
        .unwrap_or_else(|| pipeline::default_block_size(&plan));
    let layout = pipeline::layout(&plan, block_size)?;
    if let Some(count) = args.shards {
        // N against the blocks even when no task index is set (`--dry-run`, the preflight of
        // scripts/slurm/submit.sh), so that a job array is never submitted with empty tasks.
        Shard::new(0, count).map_err(|e| Error::Usage(format!("--shards {count}: {e}")))?;
        if u64::from(count) > layout.blocks() {
            return Err(Error::Usage(format!(
                "--shards {count}: the run has {} blocks of {} realisations ({} realisations), so at most {} shards",
                layout.blocks(),
                layout.block_size,
                layout.realisations,
                layout.blocks()
            )));
        }
    }
    let slice = match shard {
        Some(s) => layout.shard(s)?,
        None => 0..layout.blocks(),
    };
    if args.dry_run {
        // The preflight builds what a run builds before its first simulation (`check`'s path),
        // so a study that passes it cannot fail in the tasks on bad input.
        pipeline::validate(&plan)?;
        dry_run(&plan, &layout, shard, args.shards);
        return Ok(());
    }
    let out_dir = args.out.clone().unwrap_or_else(|| {
        let d = pipeline::default_out_dir(&plan);
        match shard {
            Some(s) => d.join("shards").join(s.index.to_string()),
            None => d,
        }
    });
    super::check_out(&out_dir, super::OutKind::Folder)?;
    let todo = layout.realisations_of(slice);
    let bar = Bar {
        realisations: todo.end - todo.start,
        quiet: global.quiet,
        run: Default::default(),
        stage: Default::default(),
    };
    let interrupt = on_ctrl_c(resume_command(&args, &out_dir, shard));
    let outcome = pipeline::run_with(
        &plan,
        &RunOptions {
            out_dir: out_dir.clone(),
            threads: args.threads,
            force: args.force,
            interrupt,
            annual: args.annual.output(),
            library_use: if args.library_only {
                LibraryUse::BuildOnly
            } else if args.library_read_only {
                LibraryUse::ReadOnly
            } else {
                LibraryUse::ReadWrite
            },
            library_cache_max_bytes: (args.library_cache_max_mb > 0)
                .then(|| args.library_cache_max_mb.saturating_mul(1_000_000)),
            library_cache: (!args.no_library_cache).then(|| {
                args.library_cache.clone().unwrap_or_else(|| {
                    out_dir
                        .parent()
                        .unwrap_or(std::path::Path::new("."))
                        .join(".stormlife-cache")
                })
            }),
        },
        &Orchestration {
            resume: args.resume,
            shard,
            block_size,
        },
        &bar,
    );
    if let Err(Error::Interrupted) = &outcome {
        eprintln!(
            "stormlife: interrupted: the finished blocks are kept in {}; continue the run with\n  {}",
            out_dir.display(),
            resume_command(&args, &out_dir, shard)
        );
    }
    let outcome = outcome?;
    bar.finish();
    if global.quiet {
        return Ok(());
    }
    let summary = match outcome {
        RunOutcome::Complete(summary) => summary,
        RunOutcome::AlreadyComplete { files } => {
            println!(
                "{}: the results in {} are complete; nothing to do",
                plan.name,
                out_dir.display()
            );
            for f in &files {
                println!("  {}", f.display());
            }
            return Ok(());
        }
        RunOutcome::Library(l) => {
            let how = if l.simulated {
                "simulated and cached"
            } else {
                "already cached"
            };
            println!(
                "{}: everyday damage library ({} simulations) {how} in {:.2} s",
                plan.name, l.simulations, l.seconds
            );
            println!("  {}", l.path.display());
            return Ok(());
        }
        RunOutcome::Shard(s) => {
            let resumed = match s.blocks_resumed {
                0 => String::new(),
                n if n == s.blocks.end - s.blocks.start => "; all finished earlier".into(),
                n => format!("; {n} finished earlier"),
            };
            println!(
                "{}: shard {}: {}, in {:.2} s{resumed}",
                plan.name,
                s.shard,
                layout.describe(s.blocks.clone()),
                started.elapsed().as_secs_f64()
            );
            println!("  blocks in {}", s.out_dir.display());
            let parent = s.out_dir.parent().filter(|p| p.ends_with("shards"));
            match parent.and_then(|p| p.parent()) {
                Some(results) => println!(
                    "  when all {} shards are done: stormlife merge {}/*/ --out {}",
                    s.shard.count,
                    parent.unwrap_or(results).display(),
                    results.display()
                ),
                None => println!(
                    "  when all {} shards are done: stormlife merge SHARD_FOLDERS... --out RESULTS_FOLDER",
                    s.shard.count
                ),
            }
            return Ok(());
        }
    };
    let mut stages = vec![("read study", read_s)];
    stages.extend_from_slice(&summary.stages);
    println!(
        "{}: {} realisations × {} years {}",
        plan.name,
        summary.realisations,
        summary.years,
        wall_times(started.elapsed().as_secs_f64(), &stages)
    );
    if summary.blocks_resumed > 0 {
        println!(
            "  resumed: {} of {} blocks were finished earlier",
            summary.blocks_resumed, summary.blocks
        );
    }
    match (summary.stopped, plan.target_pf_cov) {
        (Some(s), _) => println!(
            "  stop rule met after {} blocks: COV(P_f at {} y) {:.4} ≤ {}",
            s.blocks, summary.years, s.cov, s.target_cov
        ),
        (None, Some(target)) => println!(
            "  stop rule not met: all {} realisations used and COV(P_f at {} y) is still above {target}",
            summary.realisations, summary.years
        ),
        (None, None) => {}
    }
    for d in &plan.details {
        println!("  detail {} ({})", d.name, d.curve);
    }
    print_results(&summary);
    Ok(())
}

/// The command that continues this run: the study, the output folder, every flag that is part
/// of the run's identity or its library cache as given, and `--resume`.
fn resume_command(args: &Args, out_dir: &std::path::Path, shard: Option<Shard>) -> String {
    let mut words = vec![
        "stormlife".to_string(),
        "run".into(),
        shell_word(&args.study.to_string_lossy()),
        "--out".into(),
        shell_word(&out_dir.to_string_lossy()),
    ];
    let mut flag = |name: &str, value: Option<String>| {
        if let Some(v) = value {
            words.push(name.into());
            words.push(shell_word(&v));
        }
    };
    flag("--realisations", args.realisations.map(|n| n.to_string()));
    flag("--seed", args.seed.map(|n| n.to_string()));
    flag("--shard", shard.map(|s| s.to_string()));
    flag("--block-size", args.block_size.map(|n| n.to_string()));
    flag(
        "--library-cache",
        args.library_cache
            .as_ref()
            .map(|p| p.to_string_lossy().into_owned()),
    );
    if args.no_library_cache {
        words.push("--no-library-cache".into());
    }
    if args.library_read_only {
        words.push("--library-read-only".into());
    }
    if args.annual != super::AnnualArg::Full {
        words.push("--annual".into());
        words.push(args.annual.output().name().into());
    }
    words.push("--resume".into());
    words.join(" ")
}

/// `s` as one word for a POSIX shell: as it is when it needs no quoting, else single-quoted.
fn shell_word(s: &str) -> String {
    let plain = !s.is_empty()
        && s.chars()
            .all(|c| c.is_ascii_alphanumeric() || "/._-+=:,@%".contains(c));
    if plain {
        s.to_string()
    } else {
        format!("'{}'", s.replace('\'', r"'\''"))
    }
}

/// Install the Ctrl-C (SIGINT) handler of a run: the first Ctrl-C asks the run to stop (the
/// realisations in progress finish, their block is abandoned, the finished blocks stay for
/// `--resume`); a second one ends the process at once, which the run folder survives like any
/// kill (exit status 130 either way). Without a handler (one could not be installed) Ctrl-C
/// keeps its default, which the run folder survives too.
fn on_ctrl_c(resume: String) -> pipeline::runner::Interrupt {
    use std::sync::Arc;
    use std::sync::atomic::{AtomicBool, Ordering};
    let flag = Arc::new(AtomicBool::new(false));
    let seen = Arc::clone(&flag);
    let installed = ctrlc::set_handler(move || {
        if seen.swap(true, Ordering::SeqCst) {
            eprintln!(
                "\nstormlife: interrupted again: stopping now; continue the run with\n  {resume}"
            );
            std::process::exit(130);
        }
        eprintln!(
            "\nstormlife: interrupt: finishing the realisations in progress (Ctrl-C again to stop at once)"
        );
    });
    match installed {
        Ok(()) => pipeline::runner::Interrupt::new(flag),
        Err(_) => Default::default(),
    }
}

/// `--dry-run`: the blocks and shards of the run.
fn dry_run(plan: &Plan, layout: &pipeline::Layout, shard: Option<Shard>, shards: Option<u32>) {
    println!(
        "{}: {} realisations in {} blocks of {}",
        plan.name,
        layout.realisations,
        layout.blocks(),
        layout.block_size
    );
    if matches!(plan.kind, stormlife::study::plan::StudyKind::Physics(_)) {
        // scripts/slurm/submit.sh reads this line: a physics study gets a library job first.
        println!(
            "  library: the everyday damage library is built once (run --library-only) and read by every shard (--library-read-only)"
        );
    }
    let list: Vec<Shard> = match (shard, shards) {
        (Some(s), _) => vec![s],
        (None, Some(n)) => (0..n).filter_map(|k| Shard::new(k, n).ok()).collect(),
        (None, None) => Vec::new(),
    };
    for s in list {
        match layout.shard(s) {
            Ok(blocks) => println!("  shard {s}: {}", layout.describe(blocks)),
            Err(e) => println!("  {e}"),
        }
    }
}

/// The estimates, fatigue-life quantiles and files of a finished run (also used by `merge`).
pub fn print_results(summary: &RunSummary) {
    let last = summary.years as usize - 1;
    let (c, i) = (
        summary.sums().conditional(last),
        summary.sums().indicator(last),
    );
    let beta = |e: &stormlife::lifecycle::Estimates| match e.beta {
        Some((b, se)) => format!("β = {b:.3} ± {se:.3}"),
        None => "β undefined (P_f is 0 or 1)".into(),
    };
    // The SE printed is the total; the library's part (issue #16) after it.
    let library = |e: &stormlife::lifecycle::Estimates| {
        e.pf_se_library
            .map_or(String::new(), |l| format!(" [library {l:.1e}]"))
    };
    println!(
        "  mean damage at {} years: {:.4e}",
        summary.years, summary.mean_damage_at_horizon
    );
    println!(
        "  P_f({} y) conditional {:.4e} ± {:.1e}{}  ({})",
        summary.years,
        c.pf,
        c.pf_se,
        library(&c),
        beta(&c)
    );
    println!(
        "  P_f({} y) indicator   {}",
        summary.years,
        indicator_text(
            &i,
            summary.sums().failures[last],
            summary.realisations,
            beta(&i)
        )
    );
    if summary.scenarios.len() > 1 {
        println!(
            "  headline: {}; every scenario and detail (conditional estimator):",
            summary.scenarios[0].0
        );
        for (name, sums) in &summary.scenarios {
            let e = sums.conditional(last);
            println!(
                "    {name:<60} P_f({} y) {:.4e} ± {:.1e}{}  ({})",
                summary.years,
                e.pf,
                e.pf_se,
                library(&e),
                beta(&e)
            );
        }
    }
    if let Some(first) = summary.tail_sensitivity.first() {
        println!(
            "  S-N tail rule of {} (same realisations, conditional estimator; sn_tail_sensitivity.parquet):",
            first.detail
        );
        for t in &summary.tail_sensitivity {
            let e = t.sums.conditional(0);
            println!(
                "    {:<9} mean damage {:.4e}  P_f({} y) {:.4e} ± {:.1e}{}",
                t.rule.name(),
                t.mean_damage(),
                summary.service_life_y,
                e.pf,
                e.pf_se,
                if t.used { "  (used)" } else { "" }
            );
        }
        if summary.stages.iter().any(|(stage, _)| *stage == "library") {
            // The library's fill targets the used rule's everyday damage; under another rule
            // (cutoff above all, whose damage comes from the rarest large ranges) its sampling
            // error is not estimated and can be far larger.
            println!(
                "    (every row uses the everyday damage library filled to its target COV under the used rule; its error under the other rules is not estimated)"
            );
        }
    } else {
        println!("  S-N tail sensitivity: not computed for this study kind yet");
    }
    print_target(summary);
    println!("  {}", lives_text(summary));
    for f in &summary.files {
        println!("  wrote {}", f.display());
    }
}

/// The fatigue-life quantiles to the life horizon, marking those found by extrapolation.
fn lives_text(summary: &RunSummary) -> String {
    let lives = &summary.failed_lives_y;
    let service = f64::from(summary.service_life_y);
    let quantile = |q: f64| -> String {
        // The k-th smallest life, k = ⌈qN⌉ ≥ 1 (N ≥ 1 realisations).
        let k = ((q * summary.realisations as f64).ceil() as usize).max(1);
        match lives.get(k - 1) {
            Some(&l) if l > service => format!("{l:.1} y (extrapolated)"),
            Some(&l) => format!("{l:.1} y"),
            None => format!("> {} y", summary.life_horizon_y),
        }
    };
    let within = lives.iter().filter(|&&l| l <= service).count();
    let mut text = format!(
        "fatigue life: 1 % {}, 5 % {}, median {} ({within} of {} fail within the {}-year service life",
        quantile(0.01),
        quantile(0.05),
        quantile(0.5),
        summary.realisations,
        summary.service_life_y,
    );
    if summary.life_horizon_y > summary.service_life_y {
        text += &format!(
            ", {} more by {} y with each realisation's loads carried forward",
            lives.len() - within,
            summary.life_horizon_y
        );
    }
    text + ")"
}

/// The first year β(t) falls below the study's target, for the headline scenario's details
/// and system (conditional estimator), with the years of β ∓ 2 s.e.
fn print_target(summary: &RunSummary) {
    let Some((headline, _)) = summary.scenarios.first() else {
        return;
    };
    let scenario = headline
        .split_once('/')
        .map_or(headline.as_str(), |(s, _)| s);
    println!(
        "  first year with β below the target {} (conditional estimator; years of β ∓ 2 s.e.):",
        summary.target_beta
    );
    for (name, sums) in &summary.scenarios {
        let Some(detail) = name
            .split_once('/')
            .filter(|(s, _)| *s == scenario)
            .map(|(_, d)| d)
        else {
            continue;
        };
        let c = first_below(
            (0..summary.years as usize).map(|y| sums.conditional(y)),
            summary.target_beta,
        );
        let year = |y: Option<u32>| y.map_or_else(|| "-".to_string(), |y| y.to_string());
        let text = match c.year {
            Some(y) => format!("year {y} ({} to {})", year(c.early), year(c.late)),
            None => match c.early {
                Some(e) => format!(
                    "not within {} years (β − 2 s.e. below it from year {e})",
                    summary.years
                ),
                None => format!("not within {} years", summary.years),
            },
        };
        println!("    {detail:<24} {text}");
    }
}

/// The indicator estimate as printed: `P̂ ± s.e. (β)`, or, with no failure (where that would read
/// `0 ± 0`), the exact 95 % upper bound of P_f from the count (Clopper–Pearson).
fn indicator_text(
    e: &stormlife::lifecycle::Estimates,
    failures: u64,
    realisations: u64,
    beta: String,
) -> String {
    match e.pf_upper_95 {
        Some(upper) if failures == 0 => {
            format!("P_f < {upper:.4e} (95 % upper bound, 0 of {realisations} failed)")
        }
        _ => format!("{:.4e} ± {:.1e}  ({beta})", e.pf, e.pf_se),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use stormlife::lifecycle::EstimatorSums;

    /// No failure in 1000: the bound 1 − 0.05^(1/1000) = 2.9912e-3 instead of `0 ± 0`; one
    /// failure keeps the estimate and its standard error.
    #[test]
    fn zero_failures_print_the_upper_bound() {
        let mut sums = EstimatorSums::new(1);
        for k in 0..1000 {
            sums.add(&[0.0], std::iter::once(k == 7));
        }
        let one = sums.indicator(0);
        assert_eq!(
            indicator_text(&one, 1, 1000, "β".into()),
            "1.0000e-3 ± 1.0e-3  (β)"
        );
        sums.failures[0] = 0;
        let none = sums.indicator(0);
        assert_eq!(
            indicator_text(&none, 0, 1000, "β".into()),
            "P_f < 2.9912e-3 (95 % upper bound, 0 of 1000 failed)"
        );
    }
}
