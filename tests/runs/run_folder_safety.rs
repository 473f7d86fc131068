//! Reference: issue #14 ("never corrupt: the output folder"). Nothing is written to an output
//! folder before its lock is held and its identity checked; a run into a folder of another
//! study's finished run replaces it whole (no file of the earlier run survives); a folder that
//! holds files stormlife did not write (no manifest) is refused with exit status 2 unless
//! `--force` is given.
//!
//! Every check compares the bytes of every file in the folder (hidden files included, so even
//! a lock file made by a refused run is seen): there is no tolerance, a refused run must leave
//! the folder exactly as it was.

use crate::common;
use crate::common::{assert_same_files as assert_same, snapshot, without_wall_time};
use crate::common::{path_str as s, refused, succeeds as ok};

use std::path::Path;

const QUICK: &str = "studies/quick.toml";
const MEASURED: &str = "studies/measured-spectrum.toml";

/// `run studies/quick.toml` with 8 realisations in blocks of 4, the library cached in `cache`
/// (None: simulated, not cached).
fn quick<'a>(out: &'a Path, cache: Option<&'a Path>, extra: &[&'a str]) -> Vec<&'a str> {
    let mut a = vec![
        "run",
        QUICK,
        "--realisations",
        "8",
        "--block-size",
        "4",
        "--quiet",
        "--out",
        s(out),
    ];
    match cache {
        Some(c) => a.extend(["--library-cache", s(c)]),
        None => a.push("--no-library-cache"),
    }
    a.extend_from_slice(extra);
    a
}

fn measured<'a>(out: &'a Path, extra: &[&'a str]) -> Vec<&'a str> {
    let mut a = vec![
        "run",
        MEASURED,
        "--realisations",
        "300",
        "--quiet",
        "--out",
        s(out),
    ];
    a.extend_from_slice(extra);
    a
}

/// Setup: shard 0/2 of the quick study (seed 11) leaves finished blocks and its library table
/// in a folder. A whole run of seed 12 into it is refused (its blocks are another run's
/// unfinished work), and so is a run of seed 12 while a process holds the folder's lock (as a
/// running process does): both leave every byte of the folder as it was, `conditions.parquet`
/// (the library table, which differs between the seeds) included.
#[test]
fn a_refused_run_leaves_the_folder_byte_identical() {
    let base = common::scratch("refused_run_untouched");
    let cache = base.join("cache");
    let dir = base.join("run");
    ok(&quick(&dir, Some(&cache), &["--shard", "0/2"]));
    assert!(dir.join("conditions.parquet").is_file());
    let before = snapshot(&dir);
    refused(
        &quick(&dir, Some(&cache), &["--seed", "12"]),
        &["finished blocks of a different run", "seed 12 for this run"],
    );
    assert_same(&snapshot(&dir), &before, "after the refused run");

    let lock = std::fs::File::open(dir.join(".stormlife.lock")).unwrap();
    lock.lock().unwrap();
    refused(
        &quick(&dir, Some(&cache), &["--seed", "12", "--resume"]),
        &["in use by another stormlife process"],
    );
    drop(lock);
    assert_same(&snapshot(&dir), &before, "after the refused run");
}

/// Setup: a run of the quick study (seed 11, library simulated: seconds) is started; once its
/// manifest appears it holds the folder's lock, and a second process (seed 12) on the same
/// folder is refused (exit status 2). The first run then finishes and its folder equals, byte
/// for byte, an uninterrupted run of seed 11 alone (but for the report's wall-time row). Should the first run finish before the
/// second process asks, the attempt proves nothing and is repeated.
#[test]
fn a_second_process_is_refused_and_the_first_run_is_intact() {
    let base = common::scratch("second_process");
    let cache = base.join("cache");
    let reference = base.join("reference");
    ok(&quick(&reference, None, &[]));
    let dir = base.join("shared");
    let mut conclusive = false;
    for _attempt in 0..5 {
        let _ = std::fs::remove_dir_all(&dir);
        let mut first = common::spawn_stormlife(&quick(&dir, None, &[]));
        while !dir.join("manifest.json").exists() && first.try_wait().unwrap().is_none() {
            std::thread::sleep(std::time::Duration::from_millis(1));
        }
        let second = common::stormlife(&quick(&dir, Some(&cache), &["--seed", "12"]));
        let still_running = first.try_wait().unwrap().is_none();
        let status = first.wait().unwrap();
        assert!(status.success(), "the first run failed: {status:?}");
        if !still_running {
            continue; // the first run was over before the second asked: try again
        }
        let err = common::stderr(&second);
        assert_eq!(second.status.code(), Some(2), "{err}");
        assert!(err.contains("in use by another stormlife process"), "{err}");
        conclusive = true;
        break;
    }
    assert!(
        conclusive,
        "the first run always finished before the second"
    );
    assert_same(
        &without_wall_time(snapshot(&dir)),
        &without_wall_time(snapshot(&reference)),
        "the first run",
    );
}

/// Setup: the quick (physics) study's finished run, then a measured-spectrum run into the same
/// folder. The rule (README, `run --help`): a finished folder of another run is replaced whole.
/// Afterwards the folder holds exactly the files of a measured run made in a fresh folder, with
/// the same bytes: no `conditions.parquet`, `events.parquet` or `plots/damage_share.svg` of the
/// physics run survives.
#[test]
fn a_finished_folder_of_another_study_is_replaced_whole() {
    let base = common::scratch("replaced_whole");
    let cache = base.join("cache");
    let dir = base.join("run");
    ok(&quick(&dir, Some(&cache), &[]));
    for f in [
        "conditions.parquet",
        "events.parquet",
        "plots/damage_share.svg",
    ] {
        assert!(dir.join(f).is_file(), "{f}");
    }
    ok(&measured(&dir, &[]));
    let fresh = base.join("fresh");
    ok(&measured(&fresh, &[]));
    assert_same(
        &without_wall_time(snapshot(&dir)),
        &without_wall_time(snapshot(&fresh)),
        "the replaced folder",
    );
}

/// Setup: a folder with the user's own `annual.parquet` and `notes.txt` and no manifest. `run`
/// and `merge` into it exit with status 2, name a file and `--force`, and leave it byte for byte
/// as it was (not even a lock file is made). With `--force` the run writes its results: the
/// `annual.parquet` is then stormlife's, `notes.txt` is kept.
#[test]
fn a_folder_of_someone_elses_files_is_refused_unless_forced() {
    let base = common::scratch("someone_elses_files");
    let dir = base.join("mine");
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("annual.parquet"), b"my own table").unwrap();
    std::fs::write(dir.join("notes.txt"), b"my notes").unwrap();
    let before = snapshot(&dir);
    refused(&measured(&dir, &[]), &["annual.parquet", "--force"]);
    assert_same(&snapshot(&dir), &before, "after the refusal");
    refused(
        &measured(&dir, &["--resume"]),
        &["annual.parquet", "--force"],
    );
    assert_same(&snapshot(&dir), &before, "after the refusal");

    let shard = base.join("shard");
    ok(&measured(&shard, &["--shard", "0/1"]));
    refused(
        &["merge", s(&shard), "--quiet", "--out", s(&dir)],
        &["annual.parquet", "--force"],
    );
    assert_same(&snapshot(&dir), &before, "after the refusal");

    ok(&measured(&dir, &["--force"]));
    assert_eq!(std::fs::read(dir.join("notes.txt")).unwrap(), b"my notes");
    let fresh = base.join("fresh");
    ok(&measured(&fresh, &[]));
    assert_eq!(
        std::fs::read(dir.join("annual.parquet")).unwrap(),
        std::fs::read(fresh.join("annual.parquet")).unwrap()
    );
}

/// Without `--out`, `run --shard K/N` writes results/<name>/shards/K and prints
/// `merge results/<name>/shards/*/ --out results/<name>`; the same layout here under a scratch
/// folder. A folder of stormlife's own run folders is not someone else's files, so that merge
/// needs no `--force`; a user's file among the shards still is.
#[test]
fn shards_inside_the_results_folder_merge_into_it() {
    let dir = common::scratch("shards_inside_results");
    let out = dir.join("results");
    let shard = |k: u32| out.join("shards").join(k.to_string());
    for k in 0..2 {
        let o = ok(&[
            "run",
            MEASURED,
            "--realisations",
            "4096",
            "--shard",
            &format!("{k}/2"),
            "--out",
            s(&shard(k)),
        ]);
        assert!(
            common::stdout(&o).contains(&format!(
                "merge {}/*/ --out {}",
                s(&out.join("shards")),
                s(&out)
            )),
            "{}",
            common::stdout(&o)
        );
    }
    ok(&[
        "merge",
        s(&shard(0)),
        s(&shard(1)),
        "--quiet",
        "--out",
        s(&out),
    ]);
    assert!(out.join("reliability.parquet").is_file());

    let other = dir.join("other");
    std::fs::create_dir_all(other.join("shards")).unwrap();
    std::fs::write(other.join("shards").join("notes.txt"), "mine").unwrap();
    refused(
        &[
            "merge",
            s(&shard(0)),
            s(&shard(1)),
            "--quiet",
            "--out",
            s(&other),
        ],
        &["did not write", "shards", "--force"],
    );
}
