//! Reference: issue #14 ("never corrupt: Ctrl-C leaves the folder resumable and says so; a
//! fault test kills a physics run during the library stage, the realisations and the assembly,
//! resumes, and compares bytes with an uninterrupted run").
//!
//! * Ctrl-C (SIGINT, sent with `kill -INT`) once a block is finished: the run exits with status
//!   130, prints the exact `stormlife run … --resume` command, leaves no temporary file and no
//!   result; that command then completes the run with the bytes of an uninterrupted one. The same
//!   in the physics study's library stage: exit 130, no library table, `--resume` completes it.
//! * `kill -9` of the quick physics study (16 realisations in blocks of 4) at each stage, the
//!   moment chosen by what the folder shows, not by timing: during the library stage (the
//!   manifest is there, the library table not yet), during the realisations (the first block
//!   finished, the run not assembled) and during the assembly (the first result file or its
//!   temporary appeared, the manifest not marked assembled). Each is resumed and every file
//!   of the folder compared byte for byte with an uninterrupted run. A process that ends before
//!   the kill proves nothing for its stage, and the attempt is repeated.
//!
//! There is no tolerance: results are assembled from blocks whose sums are stored bit for bit.

use crate::common;
use crate::common::path_str as s;

fn ok(args: &[&str]) {
    common::succeeds(args);
}

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::Duration;

/// Every file under `dir` but its (empty) lock file.
fn snapshot(dir: &Path) -> BTreeMap<PathBuf, Vec<u8>> {
    let mut files = common::snapshot(dir);
    files.remove(Path::new(".stormlife.lock"));
    files
}

fn assert_same_folder(reference: &Path, dir: &Path, stage: &str) {
    // The report's wall-time row is the run's own (an interrupted run's stages differ).
    common::assert_same_files(
        &common::without_wall_time(snapshot(dir)),
        &common::without_wall_time(snapshot(reference)),
        stage,
    );
}

/// Any temporary file (`.NAME.tmp-PID`) under `dir`.
fn temporaries(dir: &Path) -> Vec<String> {
    snapshot(dir)
        .keys()
        .map(|p| p.display().to_string())
        .filter(|n| n.contains(".tmp-"))
        .collect()
}

fn manifest_state(dir: &Path) -> String {
    let m: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join("manifest.json")).unwrap()).unwrap();
    m["state"].as_str().unwrap_or_default().to_string()
}

fn finished_blocks(dir: &Path) -> usize {
    std::fs::read_dir(dir.join("blocks"))
        .map(|it| {
            it.filter_map(|e| e.ok())
                .filter(|e| {
                    let n = e.file_name().to_string_lossy().into_owned();
                    n.ends_with(".json") && !n.starts_with('.')
                })
                .count()
        })
        .unwrap_or(0)
}

/// Start stormlife from the repository root, stderr to `stderr`.
fn spawn(args: &[&str], stderr: &Path) -> Child {
    Command::new(env!("CARGO_BIN_EXE_stormlife"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(std::fs::File::create(stderr).unwrap())
        .spawn()
        .expect("the stormlife binary starts")
}

/// Wait until `ready()` (then Some(child), still running) or the child ends (None).
fn when(child: &mut Child, ready: impl Fn() -> bool) -> Option<()> {
    loop {
        if child.try_wait().unwrap().is_some() {
            return None;
        }
        if ready() {
            return Some(());
        }
        std::thread::sleep(Duration::from_millis(1));
    }
}

fn signal(child: &Child, name: &str) {
    let ok = Command::new("kill")
        .args(["-s", name, &child.id().to_string()])
        .status()
        .unwrap()
        .success();
    assert!(ok, "kill -s {name}");
}

/// Setup: the measured-spectrum study, 20000 realisations in blocks of 128 (157 blocks). Ctrl-C
/// once the first block is finished.
#[test]
fn ctrl_c_leaves_a_resumable_folder_and_prints_the_resume_command() {
    let base = common::scratch("ctrl_c_resume");
    let reference = base.join("reference");
    let dir = base.join("interrupted");
    let args = |out: &Path| -> Vec<String> {
        [
            "run",
            "studies/measured-spectrum.toml",
            "--realisations",
            "20000",
            "--block-size",
            "128",
            "--quiet",
            "--out",
            s(out),
        ]
        .map(String::from)
        .to_vec()
    };
    fn argv(v: &[String]) -> Vec<&str> {
        v.iter().map(String::as_str).collect()
    }
    ok(&argv(&args(&reference)));
    let err_path = base.join("stderr.txt");
    let mut conclusive = false;
    for _attempt in 0..5 {
        let _ = std::fs::remove_dir_all(&dir);
        let mut child = spawn(&argv(&args(&dir)), &err_path);
        if when(&mut child, || finished_blocks(&dir) >= 1).is_none() {
            continue;
        }
        signal(&child, "INT");
        let status = child.wait().unwrap();
        if status.code() == Some(0) {
            continue; // finished before the signal arrived
        }
        assert_eq!(status.code(), Some(130), "{status:?}");
        conclusive = true;
        break;
    }
    assert!(conclusive, "the run always finished before Ctrl-C");
    let err = std::fs::read_to_string(&err_path).unwrap();
    assert!(err.contains("interrupted"), "{err}");
    assert_eq!(manifest_state(&dir), "computing");
    assert!(!dir.join("realisations.parquet").exists());
    assert_eq!(temporaries(&dir), Vec::<String>::new(), "{err}");
    assert!(finished_blocks(&dir) < 157);
    // The printed command, exactly as a user would paste it.
    let line = err
        .lines()
        .map(str::trim)
        .find(|l| l.starts_with("stormlife run "))
        .unwrap_or_else(|| panic!("no resume command in:\n{err}"));
    let expected = format!(
        "stormlife run studies/measured-spectrum.toml --out {} --realisations 20000 --block-size 128 --resume",
        s(&dir)
    );
    assert_eq!(line, expected);
    let words: Vec<&str> = line.split_whitespace().skip(1).collect();
    ok(&words);
    assert_same_folder(&reference, &dir, "after Ctrl-C and --resume");
}

/// The quick physics study, 16 realisations in blocks of 4, into `out`; the library cached in
/// `cache` (None: simulated and not cached).
fn quick<'a>(out: &'a Path, cache: Option<&'a Path>) -> Vec<&'a str> {
    let mut a = vec![
        "run",
        "studies/quick.toml",
        "--realisations",
        "16",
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
    a
}

/// Kill (SIGKILL) a run of `args` into `dir` once `ready()` and, if `conclusive()` holds then
/// (the run was in the stage meant), stop; else try again.
fn kill_when(
    args: &[&str],
    dir: &Path,
    err: &Path,
    ready: impl Fn() -> bool,
    conclusive: impl Fn() -> bool,
    stage: &str,
) {
    for _attempt in 0..5 {
        let _ = std::fs::remove_dir_all(dir);
        let mut child = spawn(args, err);
        if when(&mut child, &ready).is_none() {
            continue;
        }
        child.kill().unwrap(); // SIGKILL
        child.wait().unwrap();
        if conclusive() {
            return;
        }
    }
    panic!("{stage}: the run always got past the stage before it could be killed");
}

/// Setup: an uninterrupted run (library simulated and cached), then one run killed in each
/// stage and resumed; every file of each folder equals the uninterrupted run's.
#[test]
fn kill_9_in_every_stage_of_a_physics_run_then_resume_gives_the_same_bytes() {
    let base = common::scratch("kill_9_physics");
    let cache = base.join("cache");
    let reference = base.join("reference");
    ok(&quick(&reference, Some(&cache)));
    let err = base.join("stderr.txt");
    let resume = |dir: &Path| {
        let mut a = quick(dir, Some(&cache));
        a.push("--resume");
        ok(&a);
    };

    // The library stage: the folder is opened (manifest written), the library not yet
    // simulated (no conditions.parquet): simulated anew, so the stage lasts seconds.
    let dir = base.join("library");
    kill_when(
        &quick(&dir, None),
        &dir,
        &err,
        || dir.join("manifest.json").exists(),
        || !dir.join("conditions.parquet").exists(),
        "library",
    );
    assert_eq!(finished_blocks(&dir), 0);
    resume(&dir);
    assert_same_folder(&reference, &dir, "killed in the library stage");

    // The realisations: a block finished, not all of them.
    let dir = base.join("realisations");
    kill_when(
        &quick(&dir, Some(&cache)),
        &dir,
        &err,
        || finished_blocks(&dir) >= 1,
        || manifest_state(&dir) == "computing" && finished_blocks(&dir) < 4,
        "realisations",
    );
    resume(&dir);
    assert_same_folder(&reference, &dir, "killed during the realisations");

    // The assembly: the first result (or its temporary) is there, the manifest not assembled.
    let dir = base.join("assembly");
    let assembling = || {
        std::fs::read_dir(&dir).is_ok_and(|it| {
            it.filter_map(|e| e.ok()).any(|e| {
                let n = e.file_name().to_string_lossy().into_owned();
                n.starts_with("realisations.parquet") || n.starts_with(".realisations.parquet")
            })
        })
    };
    kill_when(
        &quick(&dir, Some(&cache)),
        &dir,
        &err,
        assembling,
        || manifest_state(&dir) != "assembled",
        "assembly",
    );
    resume(&dir);
    assert_same_folder(&reference, &dir, "killed during the assembly");
}

/// Setup: Ctrl-C during the library stage of the quick physics study (the folder opened, the
/// library being simulated): the simulations not yet started are skipped, the run exits with
/// status 130 and no library table, and `--resume` then gives the bytes of an uninterrupted run.
#[test]
fn ctrl_c_in_the_library_stage_then_resume_gives_the_same_bytes() {
    let base = common::scratch("ctrl_c_library");
    let cache = base.join("cache");
    let reference = base.join("reference");
    ok(&quick(&reference, Some(&cache)));
    let dir = base.join("interrupted");
    let err = base.join("stderr.txt");
    let mut conclusive = false;
    for _attempt in 0..5 {
        let _ = std::fs::remove_dir_all(&dir);
        let mut child = spawn(&quick(&dir, None), &err);
        if when(&mut child, || dir.join("manifest.json").exists()).is_none() {
            continue;
        }
        signal(&child, "INT");
        let status = child.wait().unwrap();
        if status.code() == Some(130) && !dir.join("conditions.parquet").exists() {
            conclusive = true;
            break;
        }
    }
    assert!(
        conclusive,
        "the library stage was always over before Ctrl-C"
    );
    let text = std::fs::read_to_string(&err).unwrap();
    assert!(text.contains("--resume"), "{text}");
    assert_eq!(finished_blocks(&dir), 0);
    assert_eq!(temporaries(&dir), Vec::<String>::new());
    let mut resume = quick(&dir, Some(&cache));
    resume.push("--resume");
    ok(&resume);
    assert_same_folder(
        &reference,
        &dir,
        "after Ctrl-C in the library stage and --resume",
    );
}
