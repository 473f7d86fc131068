//! Helpers shared by the integration tests: run the binary, make scratch folders, read Parquet;
//! set up one vehicle crossing a deck (dynamics tests).
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// A fresh scratch folder under the target directory, unique to the test name.
pub fn scratch(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Run `stormlife ARGS` from the repository root.
pub fn stormlife(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_stormlife"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("the stormlife binary runs")
}

pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

pub fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// Every file under `dir` (relative path → bytes), hidden ones included: a folder's whole
/// state, for byte-for-byte comparisons.
pub fn snapshot(dir: &Path) -> std::collections::BTreeMap<PathBuf, Vec<u8>> {
    fn walk(root: &Path, dir: &Path, out: &mut std::collections::BTreeMap<PathBuf, Vec<u8>>) {
        for e in std::fs::read_dir(dir).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                walk(root, &p, out);
            } else {
                let rel = p.strip_prefix(root).unwrap().to_path_buf();
                out.insert(rel, std::fs::read(&p).unwrap());
            }
        }
    }
    let mut out = std::collections::BTreeMap::new();
    walk(dir, dir, &mut out);
    out
}

/// A run folder's snapshot without the one line that differs between two runs of the same
/// study: the wall-time row of `report.html` (the run's own facts).
pub fn without_wall_time(
    mut snap: std::collections::BTreeMap<PathBuf, Vec<u8>>,
) -> std::collections::BTreeMap<PathBuf, Vec<u8>> {
    if let Some(page) = snap.get_mut(Path::new("report.html")) {
        let text = String::from_utf8_lossy(page).into_owned();
        let kept: Vec<&str> = text
            .split_inclusive('\n')
            .filter(|l| !l.starts_with("<tr><th>wall time</th>"))
            .collect();
        *page = kept.concat().into_bytes();
    }
    snap
}

/// Two snapshots hold the same files with the same bytes (a failure names the files, not
/// their bytes).
pub fn assert_same_files(
    found: &std::collections::BTreeMap<PathBuf, Vec<u8>>,
    expected: &std::collections::BTreeMap<PathBuf, Vec<u8>>,
    what: &str,
) {
    let names = |m: &std::collections::BTreeMap<PathBuf, Vec<u8>>| {
        m.keys()
            .map(|p| p.display().to_string())
            .collect::<Vec<_>>()
    };
    assert_eq!(names(found), names(expected), "{what}: other files");
    for (name, bytes) in expected {
        assert!(found[name] == *bytes, "{what}: {} differs", name.display());
    }
}

/// Path of a file in the repository.
pub fn repo(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(rel)
}

/// All record batches of a Parquet file.
pub fn read_parquet(path: &Path) -> Vec<arrow_array::RecordBatch> {
    let file = std::fs::File::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder::try_new(file)
        .unwrap()
        .build()
        .unwrap()
        .collect::<Result<_, _>>()
        .unwrap()
}

/// A Float64 column of a file, concatenated over batches.
/// The strings of a Utf8 column of one batch.
pub fn strings(batch: &arrow_array::RecordBatch, name: &str) -> Vec<String> {
    use arrow_array::Array;
    use arrow_array::cast::AsArray;
    let c = batch.column_by_name(name).unwrap().as_string::<i32>();
    (0..c.len()).map(|i| c.value(i).to_string()).collect()
}

/// The values of a Float64 column of one batch.
pub fn floats(batch: &arrow_array::RecordBatch, name: &str) -> Vec<f64> {
    use arrow_array::cast::AsArray;
    let c = batch
        .column_by_name(name)
        .unwrap()
        .as_primitive::<arrow_array::types::Float64Type>();
    (0..c.len()).map(|i| c.value(i)).collect()
}

pub fn f64_column(path: &Path, name: &str) -> Vec<f64> {
    use arrow_array::cast::AsArray;
    read_parquet(path)
        .iter()
        .flat_map(|b| {
            let c = b
                .column_by_name(name)
                .unwrap_or_else(|| panic!("no column {name}"));
            c.as_primitive::<arrow_array::types::Float64Type>()
                .values()
                .to_vec()
        })
        .collect()
}

// ---- dynamics tests: one vehicle crossing a deck on a given road ----

use stormlife::dynamics::{
    CoupledSolver, NoSink, RoadTrack, SolveReport, SolverOptions, VehicleRun,
};
use stormlife::structure::{DeckShape, ModalDeck};
use stormlife::vehicles::{Direction, Vehicle};

/// A vehicle run with its front axle at the deck entry at t = `approach_m / speed`, starting
/// `approach_m` before it at t = 0.
pub fn run<'a>(vehicle: &'a Vehicle, speed_mps: f64, approach_m: f64) -> VehicleRun<'a> {
    VehicleRun {
        vehicle,
        curves: None,
        entry_time_s: approach_m / speed_mps,
        speed_mps,
        direction: Direction::Forward,
        lane_y_m: 0.0,
        approach_m,
        left_track: 0,
        right_track: 0,
    }
}

/// Samples of one crossing: time, deflection at `x_probe_m`, vehicle DOFs, contact forces.
pub struct Trace {
    pub t: Vec<f64>,
    pub w: Vec<f64>,
    pub z: Vec<Vec<f64>>,
    pub p: Vec<Vec<f64>>,
    pub stress: Vec<Vec<f64>>,
    pub report: SolveReport,
}

pub fn trace(
    deck: &ModalDeck,
    runs: &[VehicleRun<'_>],
    roads: &[RoadTrack],
    duration_s: f64,
    options: SolverOptions,
    x_probe_m: f64,
) -> Trace {
    let mut solver = CoupledSolver::new(deck, runs, roads, None, 0.0, duration_s, options).unwrap();
    let mut shape = DeckShape::new(deck.modes());
    deck.shape_at(x_probe_m, 0.0, &mut shape);
    let mut tr = Trace {
        t: vec![],
        w: vec![],
        z: vec![],
        p: vec![],
        stress: vec![],
        report: SolveReport::default(),
    };
    let report = solver
        .run(&mut NoSink, |v| {
            tr.t.push(v.time_s);
            tr.w.push(shape.vertical.iter().zip(v.q).map(|(a, b)| a * b).sum());
            tr.z.push(v.z.to_vec());
            tr.p.push(v.contact_force_n.to_vec());
            tr.stress.push(v.stress_mpa.to_vec());
        })
        .unwrap();
    tr.report = report;
    tr
}

/// Run `stormlife ARGS` from the repository root with environment variables `set` and without
/// the variables `remove`.
pub fn stormlife_env(args: &[&str], set: &[(&str, &str)], remove: &[&str]) -> Output {
    let mut c = Command::new(env!("CARGO_BIN_EXE_stormlife"));
    c.args(args).current_dir(env!("CARGO_MANIFEST_DIR"));
    for v in remove {
        c.env_remove(v);
    }
    for (k, v) in set {
        c.env(k, v);
    }
    c.output().expect("the stormlife binary runs")
}

/// Start `stormlife ARGS` from the repository root as a child process (output discarded).
pub fn spawn_stormlife(args: &[&str]) -> std::process::Child {
    Command::new(env!("CARGO_BIN_EXE_stormlife"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .expect("the stormlife binary starts")
}

/// A nullable column over all batches, each valid value read by `value(column, row)`.
fn nullable<T>(
    batches: &[arrow_array::RecordBatch],
    name: &str,
    value: impl Fn(&dyn arrow_array::Array, usize) -> T,
) -> Vec<Option<T>> {
    batches
        .iter()
        .flat_map(|b| {
            let c = b
                .column_by_name(name)
                .unwrap_or_else(|| panic!("no column {name}"));
            (0..c.len())
                .map(|i| c.is_valid(i).then(|| value(c.as_ref(), i)))
                .collect::<Vec<_>>()
        })
        .collect()
}

/// A nullable Float64 column over all batches.
pub fn opt_floats(batches: &[arrow_array::RecordBatch], name: &str) -> Vec<Option<f64>> {
    use arrow_array::cast::AsArray;
    nullable(batches, name, |c, i| {
        c.as_primitive::<arrow_array::types::Float64Type>().value(i)
    })
}

/// A nullable Boolean column over all batches.
pub fn opt_bools(batches: &[arrow_array::RecordBatch], name: &str) -> Vec<Option<bool>> {
    use arrow_array::cast::AsArray;
    nullable(batches, name, |c, i| c.as_boolean().value(i))
}

/// A nullable UInt16 column over all batches.
pub fn opt_u16s(batches: &[arrow_array::RecordBatch], name: &str) -> Vec<Option<u16>> {
    use arrow_array::cast::AsArray;
    nullable(batches, name, |c, i| {
        c.as_primitive::<arrow_array::types::UInt16Type>().value(i)
    })
}

/// A Utf8 column over all batches.
pub fn all_strings(batches: &[arrow_array::RecordBatch], name: &str) -> Vec<String> {
    batches.iter().flat_map(|b| strings(b, name)).collect()
}

/// A path as the `&str` a command line takes.
pub fn path_str(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// Run `stormlife ARGS`, which must succeed; its output.
pub fn succeeds(args: &[&str]) -> Output {
    let o = stormlife(args);
    assert!(o.status.success(), "{args:?}: {}{}", stdout(&o), stderr(&o));
    o
}

/// Run `stormlife ARGS`, which must exit with status 2 (bad input) without a panic, with a
/// message containing every one of `needles`.
pub fn refused(args: &[&str], needles: &[&str]) {
    let o = stormlife(args);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
    for n in needles {
        assert!(err.contains(n), "{args:?}: lacks `{n}`:\n{err}");
    }
    assert!(!err.contains("panicked"), "{err}");
}

/// Each column's name and `unit` field metadata (empty if none).
pub fn units(batch: &arrow_array::RecordBatch) -> Vec<(String, String)> {
    batch
        .schema()
        .fields()
        .iter()
        .map(|f| {
            (
                f.name().clone(),
                f.metadata().get("unit").cloned().unwrap_or_default(),
            )
        })
        .collect()
}
