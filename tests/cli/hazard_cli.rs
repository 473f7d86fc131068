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
    hazard_with(study, out, &[])
}

fn hazard_with(study: &Path, out: &Path, extra: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_stormlife"))
        .arg("hazard")
        .arg(study)
        .arg("--out")
        .arg(out)
        .args(extra)
        .output()
        .unwrap()
}

/// The columns of return_periods.parquet, by name.
fn return_periods(out: &Path) -> Vec<(String, Vec<f64>)> {
    let file = std::fs::File::open(out.join("return_periods.parquet")).unwrap();
    let builder = ParquetRecordBatchReaderBuilder::try_new(file).unwrap();
    let schema = builder.schema().clone();
    for f in schema.fields() {
        let unit = f.metadata().get("unit").cloned().unwrap();
        assert_eq!(
            unit,
            if f.name() == "return_period_y" {
                "y"
            } else {
                "m/s"
            }
        );
    }
    let batches: Vec<RecordBatch> = builder.build().unwrap().collect::<Result<_, _>>().unwrap();
    schema
        .fields()
        .iter()
        .map(|f| {
            let v = batches
                .iter()
                .flat_map(|b| {
                    b.column_by_name(f.name())
                        .unwrap()
                        .as_any()
                        .downcast_ref::<arrow_array::Float64Array>()
                        .unwrap()
                        .values()
                        .to_vec()
                })
                .collect();
            (f.name().clone(), v)
        })
        .collect()
}

// The return-period table of both storm models at Luling over 20,000 simulated years: the
// standard return periods 10–3000 y (3000 y needs h = (1 − 1/3000)·20,001 ≤ 20,000), every
// wind column strictly increasing with T, the 3-s gust exactly 1.52/1.065 times the 10-min
// mean (Durst), the table bit-identical for the same seed and different for another seed, and
// the plot written with the record's points.
#[test]
fn return_periods_monotone_and_reproducible_for_both_models() {
    let dir = temp_dir("return-periods");
    for (model, name) in [
        ("", "noaa_rates"),
        ("model = \"hurdat2_site\"\n", "hurdat2_site"),
    ] {
        let path = study(&dir, 29.93, -90.37, model);
        let run = |tag: &str, seed: &str| {
            let out = dir.join(format!("{name}-{tag}"));
            let o = hazard_with(&path, &out, &["--years", "20000", "--seed", seed]);
            let stdout = String::from_utf8_lossy(&o.stdout).to_string();
            assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
            assert!(
                stdout.contains(&format!("return periods: model {name}")),
                "{stdout}"
            );
            assert!(
                stdout.contains("ASCE 7-22 Risk Category II (700 y)"),
                "{stdout}"
            );
            let svg = std::fs::read_to_string(out.join("plots").join("return_period.svg")).unwrap();
            assert!(svg.contains("record: 3-s gust"), "{name}");
            return_periods(&out)
        };
        let a = run("a", "5");
        let names: Vec<&str> = a.iter().map(|(n, _)| n.as_str()).collect();
        assert_eq!(
            names,
            [
                "return_period_y",
                "wind_10m_10min_mps",
                "wind_10m_3s_gust_mps",
                "wind_deck_10min_mps"
            ]
        );
        assert_eq!(
            a[0].1,
            [10.0, 25.0, 50.0, 100.0, 300.0, 700.0, 1700.0, 3000.0]
        );
        for (col, v) in &a[1..] {
            assert!(v.windows(2).all(|w| w[1] > w[0]), "{name} {col}: {v:?}");
            assert!(
                v.iter().all(|x| (15.0..150.0).contains(x)),
                "{name} {col}: {v:?}"
            );
        }
        for (ten, gust) in a[1].1.iter().zip(&a[2].1) {
            assert!((gust / ten - 1.52 / 1.065).abs() < 1e-12);
        }
        let b = run("b", "5");
        let bits = |t: &[(String, Vec<f64>)]| -> Vec<u64> {
            t.iter()
                .flat_map(|(_, v)| v.iter().map(|x| x.to_bits()))
                .collect()
        };
        assert_eq!(bits(&a), bits(&b), "{name}: same seed, same table");
        let c = run("c", "6");
        assert_ne!(bits(&a), bits(&c), "{name}: another seed, another sample");
        // One worker thread: the same bits (each year's draws are fixed by its index).
        let out = dir.join(format!("{name}-one-thread"));
        let o = Command::new(env!("CARGO_BIN_EXE_stormlife"))
            .env("RAYON_NUM_THREADS", "1")
            .args([
                "hazard", "--quiet", "--years", "20000", "--seed", "5", "--out",
            ])
            .arg(&out)
            .arg(&path)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        assert_eq!(
            bits(&return_periods(&out)),
            bits(&a),
            "{name}: thread count"
        );
    }
    std::fs::remove_dir_all(&dir).unwrap();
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
    assert!(
        stdout
            .contains("return periods: model noaa_rates, 0.1295 storms/y, 100000 simulated years"),
        "{stdout}"
    );
    // The record's points follow the recorded tracks, as a replay plays them: Betsy 1965's
    // deck-height peak 54.7 m/s is what `wind studies/luling.toml --storm AL031965` prints
    // for the same storm ("deck-height 10-min mean: max 54.7 m/s", the field sampled along
    // the track every step); on its straight track it was 53.1 m/s.
    assert!(
        stdout.contains(
            "(same wind model, along the recorded tracks; 35 hurricanes over 126 seasons)"
        ),
        "{stdout}"
    );
    assert!(
        stdout.contains("BETSY 1965 (AL031965) 3-s gust 54.9 m/s, deck 54.7 m/s"),
        "{stdout}"
    );
    assert!(out.join("return_periods.parquet").is_file());
    assert!(out.join("plots").join("return_period.svg").is_file());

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
            (29.93, -90.37, "record_radius_km = 0.0\n"),
            "hurricanes.record_radius_km",
        ),
        // The southern Indian Ocean: no Atlantic storm within 10 km.
        (
            (-40.0, 100.0, "record_radius_km = 10.0\n"),
            "no storm of the record",
        ),
        (
            (29.93, -90.37, "model = \"bogus\"\n"),
            "hurricanes.model = bogus: one of: noaa_rates, hurdat2_site",
        ),
        (
            (
                29.93,
                -90.37,
                "model = \"hurdat2_site\"\nrecord_radius_km = -1.0\n",
            ),
            "hurricanes.record_radius_km = -1",
        ),
        (
            (
                29.93,
                -90.37,
                "model = \"hurdat2_site\"\nlandfall_distance_km = 40.0\n",
            ),
            "hurricanes.landfall_distance_km: decay over land applies to model = \"noaa_rates\" only",
        ),
    ];
    // (each study written just before its run: they share the file name)
    for ((lat, lon, text), needle) in cases {
        let path = study(&dir, lat, lon, text);
        let o = hazard(&path, &out);
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{stderr}");
        assert!(stderr.contains(needle), "{stderr}");
    }
    // A record whose only storm near the site is a 50-kt tropical storm: storms.parquet has a
    // row, but the hurdat2_site model has no hurricane to resample.
    let zeros = "    0,".repeat(12);
    std::fs::write(
        dir.join("ts.txt"),
        format!(
            "AL012000,             TEST,      2,\n\
             20000901, 0000,  , TS, 29.0N,  90.4W,  50, 1000,{zeros} -999\n\
             20000901, 0600,  , TS, 30.0N,  90.4W,  50, 1000,{zeros} -999\n"
        ),
    )
    .unwrap();
    let ts = study(
        &dir,
        29.93,
        -90.37,
        "model = \"hurdat2_site\"\nrecord = \"ts.txt\"\nrecord_period = [2000, 2000]\n",
    );
    let o = hazard(&ts, &out);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("hurricanes.record_radius_km")
            && stderr.contains("no hurricane of the record"),
        "{stderr}"
    );
    // Too few simulated years for the table.
    let o = hazard_with(&study(&dir, 29.93, -90.37, ""), &out, &["--years", "5"]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("--years = 5"), "{stderr}");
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

// `wind --storm ID` replays a recorded storm at its closest approach to the site: Ida 2021
// passed 22.3 km west of Luling (site on its right, unit test
// `luling_closest_approaches_of_katrina_ida_betsy`) with its recorded R_max of 10 nmi =
// 18.5 km and 105.5 kt = 54.3 m/s; an id the record does not hold exits 2 naming --storm.
#[test]
fn wind_replays_a_recorded_storm() {
    let study = Path::new(env!("CARGO_MANIFEST_DIR")).join("studies/luling.toml");
    let wind = |id: &str| {
        Command::new(env!("CARGO_BIN_EXE_stormlife"))
            .arg("wind")
            .arg(&study)
            .args(["--storm", id])
            .output()
            .unwrap()
    };
    let o = wind("AL092021");
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(
        stdout.contains("recorded storm IDA 2021 (AL092021), 22.3 km from the site"),
        "{stdout}"
    );
    assert!(
        stdout.contains("category 3 (peak 1-min 10 m wind 54.3 m/s), R_max 18.5 km"),
        "{stdout}"
    );
    assert!(stdout.contains("closest approach +22.3 km"), "{stdout}");
    let o = wind("AL991999");
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("--storm = AL991999"), "{stderr}");
}
