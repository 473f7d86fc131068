//! The `wind` and `road` commands end to end (debug binary): Parquet columns with units, file
//! metadata, seeded reproducibility, and bad input → exit status 2 with the key or flag named.

use arrow_array::{Array, Float64Array, RecordBatch};
use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
use std::path::{Path, PathBuf};
use std::process::Command;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_stormlife"))
}

/// The default study's text without its bridge (every `[bridge…]` / `[[bridge…]]` table cut
/// out) and with `[wind] deck_points` (64 points along the 678 m deck): the wind points of a
/// study of the wind alone (with a bridge they are its deck nodes).
fn wind_only_text() -> String {
    let luling = Path::new(env!("CARGO_MANIFEST_DIR")).join("studies/luling.toml");
    let text = std::fs::read_to_string(luling).unwrap();
    let mut out = String::new();
    let mut in_bridge = false;
    for line in text.lines() {
        let t = line.trim_start();
        if t.starts_with('[') {
            in_bridge = t.starts_with("[bridge") || t.starts_with("[[bridge");
        }
        if !in_bridge {
            out.push_str(line);
            out.push('\n');
            if t.starts_with("[wind]") {
                out.push_str("deck_points = { from_m = 0.0, to_m = 678.0, count = 64 }\n");
            }
        }
    }
    out
}

/// [`wind_only_text`] as a file, written once for the tests of this process.
fn study() -> PathBuf {
    static STUDY: std::sync::OnceLock<PathBuf> = std::sync::OnceLock::new();
    STUDY
        .get_or_init(|| {
            let p = tmp("wind-only.toml");
            std::fs::write(&p, wind_only_text()).unwrap();
            p
        })
        .clone()
}

fn tmp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("stormlife-cli-fields-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

fn read(
    path: &Path,
) -> (
    Vec<RecordBatch>,
    Vec<(String, String)>,
    arrow_schema::SchemaRef,
) {
    let builder =
        ParquetRecordBatchReaderBuilder::try_new(std::fs::File::open(path).unwrap()).unwrap();
    let kv = builder
        .metadata()
        .file_metadata()
        .key_value_metadata()
        .cloned()
        .unwrap_or_default()
        .into_iter()
        .map(|k| (k.key, k.value.unwrap_or_default()))
        .collect();
    let schema = builder.schema().clone();
    let batches = builder
        .build()
        .unwrap()
        .collect::<Result<Vec<_>, _>>()
        .unwrap();
    (batches, kv, schema)
}

fn column(batches: &[RecordBatch], name: &str) -> Vec<f64> {
    batches
        .iter()
        .flat_map(|b| {
            let c = b.column_by_name(name).unwrap();
            c.as_any()
                .downcast_ref::<Float64Array>()
                .unwrap()
                .values()
                .to_vec()
        })
        .collect()
}

/// A 1000 m profile at dx = 0.05 m (20 001 stations × 2 tracks), units on every column, the
/// seed in the metadata, identical files for the same seed, and the elevation's standard
/// deviation near the class σ = √(φ0 n0² (1/n1 − 1/n2)) = 4.5 mm (good, Cai): one 1 km
/// record of a process dominated by 100 m wavelengths has a sampling spread of ~15 %, so 35 %.
#[test]
fn road_command_writes_both_tracks_reproducibly() {
    let out = tmp("road.parquet");
    let run = |seed: &str| {
        let s = bin()
            .args([
                "road",
                study().to_str().unwrap(),
                "--road-class",
                "good",
                "--length-m",
                "1000",
                "--seed",
                seed,
                "-q",
                "--out",
            ])
            .arg(&out)
            .status()
            .unwrap();
        assert!(s.success());
        read(&out)
    };
    let (b1, kv, schema) = run("7");
    for f in schema.fields() {
        assert!(
            f.metadata().contains_key("unit"),
            "{} has no unit",
            f.name()
        );
    }
    assert!(kv.iter().any(|(k, v)| k == "stormlife.seed" && v == "7"));
    let rows: usize = b1.iter().map(|b| b.num_rows()).sum();
    assert_eq!(rows, 2 * 20_001);
    let e1 = column(&b1, "elevation_m");
    let (b2, _, _) = run("7");
    assert_eq!(e1, column(&b2, "elevation_m"), "same seed, same profile");
    let (b3, _, _) = run("8");
    assert_ne!(e1, column(&b3, "elevation_m"));
    let sd = (e1.iter().map(|v| v * v).sum::<f64>() / e1.len() as f64).sqrt();
    let sigma =
        (8e-6 / (std::f64::consts::TAU * std::f64::consts::TAU) * (100.0 - 1.0 / 3.0)).sqrt();
    assert!((sd / sigma - 1.0).abs() < 0.35, "{sd} vs {sigma}");
}

/// The everyday record: 64 points × 2400 steps in long format, mean speed column as given,
/// the event in the metadata.
#[test]
fn wind_everyday_command_writes_long_format() {
    let out = tmp("every.parquet");
    let s = bin()
        .args([
            "wind",
            study().to_str().unwrap(),
            "--everyday",
            "--mean-wind-mps",
            "20",
            "-q",
            "--out",
        ])
        .arg(&out)
        .status()
        .unwrap();
    assert!(s.success());
    let (b, kv, schema) = read(&out);
    let names: Vec<&str> = schema.fields().iter().map(|f| f.name().as_str()).collect();
    assert_eq!(
        names,
        [
            "time_s",
            "point",
            "x_m",
            "mean_speed_mps",
            "direction_deg",
            "normal_speed_mps",
            "u_mps",
            "w_mps"
        ]
    );
    let rows: usize = b.iter().map(|b| b.num_rows()).sum();
    assert_eq!(rows, 64 * 2400);
    assert!(column(&b, "mean_speed_mps").iter().all(|&v| v == 20.0));
    assert!(
        kv.iter()
            .any(|(k, v)| k == "stormlife.event" && v == "everyday")
    );
    assert!(
        kv.iter()
            .any(|(k, v)| k == "stormlife.study" && v.contains("[wind]"))
    );
}

/// Bad input exits with status 2 and names the flag or key: a negative speed, a time step
/// that violates the sampling theorem, zero deck points, a negative threshold, a bad class.
#[test]
fn bad_input_exits_2_naming_the_key() {
    let text = std::fs::read_to_string(study()).unwrap();
    let variant = |name: &str, from: &str, to: &str| {
        assert!(text.contains(from), "{from}");
        let p = tmp(name);
        std::fs::write(&p, text.replace(from, to)).unwrap();
        p
    };
    let cases: Vec<(Vec<String>, &str)> = vec![
        (
            vec![
                "wind".into(),
                study().display().to_string(),
                "--event".into(),
                "everyday".into(),
                "--mean-speed-mps".into(),
                "-3".into(),
            ],
            "--mean-wind-mps",
        ),
        (
            vec![
                "wind".into(),
                variant("dt.toml", "dt_s = 0.25 ", "dt_s = 0.5 ")
                    .display()
                    .to_string(),
                "--event".into(),
                "everyday".into(),
                "--mean-speed-mps".into(),
                "10".into(),
            ],
            "wind.dt_s",
        ),
        (
            vec![
                "wind".into(),
                variant("pts.toml", "count = 64 }", "count = 0 }")
                    .display()
                    .to_string(),
                "--event".into(),
                "everyday".into(),
                "--mean-speed-mps".into(),
                "10".into(),
            ],
            "wind.deck_points.count",
        ),
        // With a bridge the wind points are its deck nodes: deck_points too is refused.
        (
            vec![
                "wind".into(),
                {
                    let luling = Path::new(env!("CARGO_MANIFEST_DIR")).join("studies/luling.toml");
                    let text = std::fs::read_to_string(luling).unwrap().replacen(
                        "\n[wind]\n",
                        "\n[wind]\ndeck_points = { from_m = 0.0, to_m = 678.0, count = 64 }\n",
                        1,
                    );
                    assert!(text.contains("deck_points"));
                    let p = tmp("bridge-points.toml");
                    std::fs::write(&p, text).unwrap();
                    p.display().to_string()
                },
                "--event".into(),
                "everyday".into(),
                "--mean-speed-mps".into(),
                "10".into(),
            ],
            "wind.deck_points",
        ),
        (
            vec![
                "wind".into(),
                variant("thr.toml", "restrict_mps = 15.6 ", "restrict_mps = -15.6 ")
                    .display()
                    .to_string(),
            ],
            "hurricanes.restrict_mps",
        ),
        (
            vec![
                "road".into(),
                study().display().to_string(),
                "--class".into(),
                "excellent".into(),
            ],
            "--road-class",
        ),
        (
            vec![
                "road".into(),
                study().display().to_string(),
                "--length-m".into(),
                "-5".into(),
            ],
            "--length-m",
        ),
    ];
    for (args, key) in cases {
        let o = bin().args(&args).output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(key), "{args:?}: {err} should name {key}");
    }
}

/// A short hurricane passage (30 min, 8 points): the storm summary in the metadata, Ū(t) at
/// deck height positive, the same file for the same seed (seeded nightly studies expect
/// identical numbers), and the fluctuations' spread of the order of the Kaimal σ_u = √6 u*.
#[test]
fn wind_hurricane_command_is_reproducible() {
    let text = std::fs::read_to_string(study())
        .unwrap()
        .replace("passage_duration_h = 8.0 ", "passage_duration_h = 0.5 ")
        .replace("count = 64 }", "count = 8 }");
    let p = tmp("short.toml");
    std::fs::write(&p, text).unwrap();
    let out = tmp("hurricane.parquet");
    let run = || {
        let s = bin()
            .args([
                "wind",
                p.to_str().unwrap(),
                "--event",
                "hurricane",
                "--seed",
                "7",
                "-q",
                "--out",
            ])
            .arg(&out)
            .status()
            .unwrap();
        assert!(s.success());
        read(&out)
    };
    let (b1, kv, _) = run();
    let storm = &kv.iter().find(|(k, _)| k == "stormlife.storm").unwrap().1;
    let json: serde_json::Value = serde_json::from_str(storm).unwrap();
    for key in [
        "category",
        "rmax_km",
        "holland_b",
        "translation_speed_mps",
        "closest_approach_km",
        "duration_above_closure_h",
    ] {
        assert!(json.get(key).is_some(), "{key} missing in {storm}");
    }
    let rows: usize = b1.iter().map(|b| b.num_rows()).sum();
    assert_eq!(rows, 8 * 7200);
    let u1 = column(&b1, "u_mps");
    let mean = column(&b1, "mean_speed_mps");
    assert!(mean.iter().all(|&v| v > 0.0));
    let (b2, _, _) = run();
    assert_eq!(u1, column(&b2, "u_mps"));
    let rms_u = (u1.iter().map(|v| v * v).sum::<f64>() / u1.len() as f64).sqrt();
    let rms_mean = (mean.iter().map(|v| v * v).sum::<f64>() / mean.len() as f64).sqrt();
    let sigma = 6f64.sqrt() * 0.4 * rms_mean / (50.0f64 / 0.003).ln();
    // 30 min is ~100 integral scales, but frequencies below 1/T0 = 1/(8192·0.25 s) are absent and
    // neighbouring points are correlated: a factor-of-2 band checks scale, not fine accuracy
    // (the kernels' tests do that).
    assert!(
        rms_u > 0.5 * sigma && rms_u < 1.5 * sigma,
        "{rms_u} vs {sigma}"
    );
}

/// Reference: issue #13 ("the wind field takes the bridge's deck nodes when a bridge is
/// present"). `wind` on the default study samples at its bridge model's 101 deck nodes, the
/// points the runs use, from 0 to the 678 m deck length.
#[test]
fn wind_points_of_a_bridge_study_are_its_deck_nodes() {
    let out = tmp("bridge-points.parquet");
    let luling = Path::new(env!("CARGO_MANIFEST_DIR")).join("studies/luling.toml");
    let s = bin()
        .args(["wind", luling.to_str().unwrap(), "--everyday"])
        .args(["--mean-wind-mps", "12", "-q", "--out"])
        .arg(&out)
        .status()
        .unwrap();
    assert!(s.success());
    let (b, _, _) = read(&out);
    let rows: usize = b.iter().map(|b| b.num_rows()).sum();
    assert_eq!(rows, 101 * 2400);
    let x = column(&b, "x_m");
    let (lo, hi) = x
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        });
    assert_eq!(lo, 0.0);
    assert!((hi - 678.0).abs() < 1e-9, "{hi}");
}
