//! `stormlife cache list|clean [DIR]`: the everyday damage libraries and deck-panel influence
//! surfaces a physics run cached (`stormlife::pipeline::library_cache`; issues #19, #18).
//!
//! DIR defaults to `results/.stormlife-cache`, the cache of runs with the default output
//! folder (`results/<study name>`). Only the cache's own files (`library-<key>.postcard.zst`,
//! `.json.zst` of earlier versions, and `deckpanel-<key>.postcard.zst`) are
//! listed or removed; anything else in the folder is left alone.

use super::Global;
use std::path::PathBuf;
use std::time::{Duration, SystemTime};
use stormlife::pipeline::library_cache::{self, Entry};
use stormlife::{Error, Result};

#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(subcommand)]
    pub action: Action,
}

#[derive(Debug, clap::Subcommand)]
pub enum Action {
    /// List the cached libraries and deck panels, least recently used first: kind, key, study,
    /// seed, size, last use.
    List {
        /// Cache folder (default: results/.stormlife-cache).
        dir: Option<PathBuf>,
    },
    /// Remove cached libraries and deck panels: all of them, or those last used more than
    /// --older-than days ago.
    Clean {
        /// Cache folder (default: results/.stormlife-cache).
        dir: Option<PathBuf>,
        /// Remove only the files last used more than DAYS days ago (fractions allowed).
        #[arg(long, value_name = "DAYS")]
        older_than: Option<f64>,
    },
}

/// Seconds in a day.
const DAY_S: f64 = 86_400.0;

fn folder(dir: Option<PathBuf>) -> PathBuf {
    dir.unwrap_or_else(|| PathBuf::from("results").join(".stormlife-cache"))
}

fn io(dir: &std::path::Path) -> impl Fn(std::io::Error) -> Error + '_ {
    move |e| Error::Usage(format!("library cache {}: {e}", dir.display()))
}

fn age_days(e: &Entry, now: SystemTime) -> f64 {
    now.duration_since(e.last_used)
        .map_or(0.0, |d| d.as_secs_f64() / DAY_S)
}

fn megabytes(bytes: u64) -> f64 {
    bytes as f64 / 1e6
}

pub fn execute(args: Args, global: Global) -> Result<()> {
    let now = SystemTime::now();
    match args.action {
        Action::List { dir } => {
            let dir = folder(dir);
            let entries = library_cache::entries(&dir, true).map_err(io(&dir))?;
            if global.quiet {
                return Ok(());
            }
            let total: u64 = entries.iter().map(|e| e.bytes).sum();
            let panels = entries
                .iter()
                .filter(|e| e.kind == library_cache::Kind::DeckPanel)
                .count();
            println!(
                "{}: {} libraries, {} deck panels, {:.1} MB",
                dir.display(),
                entries.len() - panels,
                panels,
                megabytes(total)
            );
            if entries.is_empty() {
                return Ok(());
            }
            println!(
                "  {:<10}  {:<16}  {:<24}  {:>20}  {:>9}  {:>14}",
                "kind", "key", "study", "seed", "size_mb", "last_used_days"
            );
            for e in &entries {
                let (study, seed) = match (&e.label, e.kind) {
                    // The panel's solve draws nothing: no seed.
                    (Some(l), library_cache::Kind::DeckPanel) => (l.study.clone(), "-".into()),
                    (Some(l), _) => (l.study.clone(), l.seed.to_string()),
                    (None, _) => ("(unreadable)".to_string(), "-".to_string()),
                };
                println!(
                    "  {:<10}  {:<16}  {:<24}  {:>20}  {:>9.2}  {:>14.2}",
                    e.kind.label(),
                    e.key,
                    study,
                    seed,
                    megabytes(e.bytes),
                    age_days(e, now)
                );
            }
            Ok(())
        }
        Action::Clean { dir, older_than } => {
            let dir = folder(dir);
            let cutoff = match older_than {
                None => None,
                Some(d) if d.is_finite() && d >= 0.0 => {
                    Some(now - Duration::from_secs_f64(d * DAY_S))
                }
                Some(d) => {
                    return Err(Error::Usage(format!(
                        "--older-than {d}: give a number of days ≥ 0"
                    )));
                }
            };
            let removed = library_cache::remove_older_than(&dir, cutoff).map_err(io(&dir))?;
            if !global.quiet {
                let freed: u64 = removed.iter().map(|e| e.bytes).sum();
                let panels = removed
                    .iter()
                    .filter(|e| e.kind == library_cache::Kind::DeckPanel)
                    .count();
                println!(
                    "{}: removed {} libraries and {} deck panels, {:.1} MB",
                    dir.display(),
                    removed.len() - panels,
                    panels,
                    megabytes(freed)
                );
            }
            Ok(())
        }
    }
}
