//! `stormlife hazard` through the binary: the Luling site on the shipped HURDAT2 copy (counts
//! from the unit test `luling_counts_1900_2025_match_the_script`, cross-checked by
//! scripts/hurdat2_site_counts.py), the Parquet schema with its units, and exit status 2 for a
//! radius ≤ 0, a site no storm comes near, and a record file with a bad line.
//! Self-contained (no `mod common;`).

use arrow_array::{Array, RecordBatch, StringArray, TimestampSecondArray};
use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("stormlife-hazard-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// A study with only what `hazard` reads: [study], [site], and `extra` as [hurricanes].
fn study(dir: &Path, lat: f64, lon: f64, hurricanes: &str) -> PathBuf {
    let text = format!(
        "schema_version = 1\n[study]\nname = \"hazard\"\nseed = 7\nrealisations = 1\nservice_life_y = 10\n\
         [site]\nlatitude_deg = {lat}\nlongitude_deg = {lon}\ndeck_height_m = 50.0\nbridge_axis_deg = 15.0\n\
         [hurricanes]\n{hurricanes}"
    );
    let path = dir.join("study.toml");
    std::fs::write(&path, text).unwrap();
    path
}

fn hazard(study: &Path, out: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_stormlife"))
        .arg("hazard")
        .arg(study)
        .arg("--out")
        .arg(out)
        .output()
        .unwrap()
}

// Luling (studies/luling.toml [site]: 29.93 N, 90.37 W), seasons 1900–2025, radius 250 km:
// 136 storms, 35 hurricanes; 56/12 within 100 km and 112/28 within 200 km (unit test and the
// independent script agree). Katrina 2005 passed east of the site moving north: site on its left.
#[test]
fn luling_storms_parquet_and_summary() {
    let dir = temp_dir("luling");
    let out = dir.join("out");
    let o = hazard(&study(&dir, 29.93, -90.37, ""), &out);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(
        stdout.contains("within 250 km: 136 storms, 35 hurricanes"),
        "{stdout}"
    );
    assert!(
        stdout.contains("within 100 km: 56 storms, 12 hurricanes"),
        "{stdout}"
    );
    assert!(
        stdout.contains("within 200 km: 112 storms, 28 hurricanes"),
        "{stdout}"
    );
    assert!(stdout.contains("not built yet"), "{stdout}");

    let file = std::fs::File::open(out.join("storms.parquet")).unwrap();
    let builder = ParquetRecordBatchReaderBuilder::try_new(file).unwrap();
    let schema = builder.schema().clone();
    let unit = |name: &str| {
        schema
            .field_with_name(name)
            .unwrap()
            .metadata()
            .get("unit")
            .cloned()
            .unwrap()
    };
    assert_eq!(unit("closest_approach_km"), "km");
    assert_eq!(unit("translation_mps"), "m/s");
    assert_eq!(unit("pressure_deficit_hpa"), "hPa");
    assert_eq!(unit("rmax_km"), "km");
    let batches: Vec<RecordBatch> = builder.build().unwrap().collect::<Result<_, _>>().unwrap();
    assert_eq!(batches.len(), 1, "the writer writes one batch");
    let batch = &batches[0];
    assert_eq!(batch.num_rows(), 136);
    let ids = batch
        .column_by_name("storm_id")
        .unwrap()
        .as_any()
        .downcast_ref::<StringArray>()
        .unwrap();
    let side = batch
        .column_by_name("side")
        .unwrap()
        .as_any()
        .downcast_ref::<StringArray>()
        .unwrap();
    let katrina = (0..ids.len())
        .find(|&i| ids.value(i) == "AL122005")
        .unwrap();
    assert_eq!(side.value(katrina), "left");
    // R_max is recorded for few storms before 2021: the column has nulls.
    assert!(batch.column_by_name("rmax_km").unwrap().null_count() > 0);
    // Times are UTC timestamps in seconds; Katrina's closest approach is 2005-08-29T13:41:xx
    // (2005-08-29T13:00Z = 1,125,320,400 s, Python calendar.timegm).
    let times = batch
        .column_by_name("closest_approach_time")
        .unwrap()
        .as_any()
        .downcast_ref::<TimestampSecondArray>()
        .unwrap();
    assert_eq!(times.timezone(), Some("UTC"));
    let katrina_s = times.value(katrina);
    assert_eq!(katrina_s.div_euclid(60), (1_125_320_400 + 41 * 60) / 60);
    // --quiet prints nothing and writes the same rows.
    let quiet = Command::new(env!("CARGO_BIN_EXE_stormlife"))
        .args(["hazard", "--quiet", "--out"])
        .arg(dir.join("quiet"))
        .arg(dir.join("study.toml"))
        .output()
        .unwrap();
    assert!(quiet.status.success() && quiet.stdout.is_empty());
    std::fs::remove_dir_all(&dir).unwrap();
}

// Bad input exits with status 2 and names the key, the reason or the file and line.
#[test]
fn bad_input_exits_2() {
    let dir = temp_dir("bad");
    let out = dir.join("out");
    let cases = [
        (
            study(&dir, 29.93, -90.37, "record_radius_km = 0.0\n"),
            "hurricanes.record_radius_km",
        ),
        // The southern Indian Ocean: no Atlantic storm within 10 km.
        (
            study(&dir, -40.0, 100.0, "record_radius_km = 10.0\n"),
            "no storm of the record",
        ),
    ];
    for (path, needle) in cases {
        let o = hazard(&path, &out);
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{stderr}");
        assert!(stderr.contains(needle), "{stderr}");
    }
    std::fs::write(
        dir.join("bad.txt"),
        "AL092021, IDA, 1,\n20210826, 1200,  , TD, 16.5,  78.9W,  30, 1006,    0,    0,    0,    0,    0,    0,    0,    0,    0,    0,    0,    0,   60\n",
    )
    .unwrap();
    let o = hazard(&study(&dir, 29.93, -90.37, "record = \"bad.txt\"\n"), &out);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("hurricanes.record") && stderr.contains("bad.txt: line 2: latitude"),
        "{stderr}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}
