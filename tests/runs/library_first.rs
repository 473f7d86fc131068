//! Reference: issue #20 ("library first, then the array"). `run --library-only` puts the
//! everyday damage library in the cache and touches no output folder; `run --library-read-only`
//! uses it and never simulates or writes one, failing with exit status 2 and a message naming
//! the cache file when it is missing, before any output folder exists. The results of a
//! read-only run are byte-identical to those of a run that simulated its own library (the
//! cache stores the samples exactly), so there is no tolerance.

use crate::common::{self, path_str as s, refused, stderr, stdout, succeeds as ok};

const QUICK: &str = "studies/quick.toml";

fn quick<'a>(extra: &[&'a str]) -> Vec<&'a str> {
    let mut a = vec!["run", QUICK, "--realisations", "8", "--block-size", "4"];
    a.extend_from_slice(extra);
    a
}

#[test]
fn the_library_job_fills_the_cache_and_the_tasks_only_read_it() {
    let dir = common::scratch("library_first");
    let (cache, out, reference) = (dir.join("cache"), dir.join("out"), dir.join("reference"));

    // The library job: the library in the cache, nothing else anywhere.
    let built = ok(&quick(&["--library-only", "--library-cache", s(&cache)]));
    let text = stdout(&built);
    assert!(text.contains("simulated and cached"), "{text}");
    let files: Vec<_> = std::fs::read_dir(&cache).unwrap().collect();
    assert_eq!(files.len(), 1, "one library file in the cache");
    assert!(!dir.join("results").exists() && !out.exists());
    let again = ok(&quick(&["--library-only", "--library-cache", s(&cache)]));
    assert!(
        stdout(&again).contains("already cached"),
        "{}",
        stdout(&again)
    );

    // A task: reads the library, simulates none.
    let task = ok(&quick(&[
        "--library-read-only",
        "--library-cache",
        s(&cache),
        "--out",
        s(&out),
    ]));
    let log = stderr(&task);
    assert!(log.contains("simulations read from"), "{log}");
    assert!(!log.contains("library simulations"), "{log}");
    assert_eq!(std::fs::read_dir(&cache).unwrap().count(), 1);

    // The same results as a run that simulated its library itself.
    ok(&quick(&[
        "--no-library-cache",
        "--quiet",
        "--out",
        s(&reference),
    ]));
    for f in [
        "reliability.parquet",
        "realisations.parquet",
        "annual.parquet",
        "conditions.parquet",
    ] {
        assert_eq!(
            std::fs::read(out.join(f)).unwrap(),
            std::fs::read(reference.join(f)).unwrap(),
            "{f} differs between the read-only run and the self-contained one"
        );
    }
}

#[test]
fn a_task_without_its_library_fails_at_once_and_leaves_no_folder() {
    let dir = common::scratch("library_missing");
    let (cache, out) = (dir.join("empty-cache"), dir.join("out"));
    refused(
        &quick(&[
            "--library-read-only",
            "--library-cache",
            s(&cache),
            "--out",
            s(&out),
        ]),
        &[
            "--library-read-only",
            "not in the cache",
            "library-",
            "--library-only",
        ],
    );
    assert!(!out.exists(), "a refused task made its output folder");
    assert!(!cache.exists(), "a read-only task made the cache folder");
}

#[test]
fn library_flags_that_make_no_sense_are_usage_errors() {
    let dir = common::scratch("library_flags");
    let cache = dir.join("cache");
    refused(
        &[
            "run",
            "studies/measured-spectrum.toml",
            "--library-only",
            "--library-cache",
            s(&cache),
        ],
        &["measured-spectrum study", "no everyday damage library"],
    );
    refused(
        &quick(&["--library-only", "--no-library-cache"]),
        &["--no-library-cache"],
    );
    refused(&quick(&["--library-only", "--shard", "0/2"]), &["--shard"]);
}

/// `[library] seed` (issue #19): a nightly job varying `--seed` keeps one cached library; the
/// second night reads it. Without it the library follows the run's seed and the second night
/// simulates a new one (two files in the cache).
#[test]
fn a_library_seed_lets_runs_of_other_seeds_share_the_cache() {
    let dir = common::scratch("library_seed");
    let base = common::repo(QUICK);
    let study = dir.join("nightly.toml");
    std::fs::write(
        &study,
        format!(
            "schema_version = 1\nextends = \"{}\"\n[library]\nseed = 77\n",
            base.display()
        ),
    )
    .unwrap();
    let cache = dir.join("cache");
    let night = |seed: &str, study: &std::path::Path, cache: &std::path::Path| {
        let out = dir.join(format!(
            "night-{seed}-{}",
            cache.display().to_string().len()
        ));
        let o = ok(&[
            "run",
            s(study),
            "--realisations",
            "4",
            "--seed",
            seed,
            "--library-cache",
            s(cache),
            "--out",
            s(&out),
        ]);
        stderr(&o)
    };
    assert!(night("1", &study, &cache).contains("library cached"));
    assert!(night("2", &study, &cache).contains("simulations read from"));
    assert_eq!(std::fs::read_dir(&cache).unwrap().count(), 1);

    let other = dir.join("cache-by-run-seed");
    night("1", &base, &other);
    assert!(night("2", &base, &other).contains("library cached"));
    assert_eq!(std::fs::read_dir(&other).unwrap().count(), 2);

    // `cache list` shows both with their seeds; `cache clean` removes them and nothing else.
    std::fs::write(other.join("notes.txt"), "mine").unwrap();
    let listed = stdout(&ok(&["cache", "list", s(&other)]));
    assert!(listed.contains("2 libraries"), "{listed}");
    let mut seeds: Vec<&str> = listed
        .lines()
        .filter_map(|l| {
            let w: Vec<&str> = l.split_whitespace().collect();
            (w.get(2) == Some(&"quick")).then(|| w[3])
        })
        .collect();
    seeds.sort();
    assert_eq!(seeds, ["1", "2"], "{listed}");
    let kept = stdout(&ok(&["cache", "clean", s(&other), "--older-than", "1"]));
    assert!(kept.contains("removed 0 libraries"), "{kept}");
    let cleaned = stdout(&ok(&["cache", "clean", s(&other)]));
    assert!(cleaned.contains("removed 2 libraries"), "{cleaned}");
    assert!(other.join("notes.txt").exists());
    refused(
        &["cache", "clean", s(&other), "--older-than", "nan"],
        &["--older-than"],
    );
}
