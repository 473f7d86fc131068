//! The climate scenario (`[hurricanes.climate]`, issue #17) through a whole run of the quick
//! study, against the same run without it.
//!
//! * Labels: with a climate scenario the reliability scenarios with hurricanes are
//!   `all_climate` and `no_corrosion_climate`; those without keep their names; every file
//!   carries the `hurricane_climate` metadata, the run without it does not.
//! * Common random numbers: the hurricane draws have their own streams, so the scenarios
//!   without hurricanes (`no_hurricanes`, `no_hurricanes_no_corrosion`) see the same
//!   resistance, traffic, corrosion and everyday wind in both runs. Their only link to the
//!   storms is the everyday hours: every scenario's year has 8,766 h minus its storms' window
//!   hours (1 h per storm in the quick study), so a year with one storm more or fewer moves
//!   that year's everyday wind hours by 1/8766 = 1.1e-4 of them; the wind part is a share of
//!   the damage, and P_f moves by at most the fatigue exponent (≤ 5) times that: agreement to
//!   1e-3 relative (5.7e-4 bound) in every year (measured: up to 2.3e-11). The scenario with
//!   hurricanes must differ.
//! * Direction: a trend of +100 % in rate and +50 % in intensity per century raises the mean
//!   rate over the quick study's 75 years by 37.5 % and the mean peak wind by 19 %, and a
//!   storm's damage rises steeply with its wind (the fatigue exponent of the stress ranges, which
//!   grow with U² and faster), so the summed storm damage of the 8 realisations must rise: a
//!   sampler that ignored the trend gives the same sum, one that inverted it a smaller one.

use crate::common;
use std::collections::HashMap;
use std::path::Path;

fn run(out: &Path, set: &[&str]) {
    let mut args = vec![
        "run",
        "studies/quick.toml",
        "--realisations",
        "8",
        "--threads",
        "2",
        "--quiet",
        "--no-library-cache",
        "--out",
        out.to_str().unwrap(),
    ];
    for s in set {
        args.extend(["--set", s]);
    }
    let o = common::stormlife(&args);
    assert!(o.status.success(), "{}", common::stderr(&o));
}

/// (scenario, detail, estimator) → P_f per year.
fn reliability(dir: &Path) -> HashMap<(String, String, String), Vec<f64>> {
    let mut out: HashMap<_, Vec<f64>> = HashMap::new();
    for b in common::read_parquet(&dir.join("reliability.parquet")) {
        let (s, d, e) = (
            common::strings(&b, "scenario"),
            common::strings(&b, "detail"),
            common::strings(&b, "estimator"),
        );
        let pf = common::floats(&b, "pf");
        for i in 0..pf.len() {
            out.entry((s[i].clone(), d[i].clone(), e[i].clone()))
                .or_default()
                .push(pf[i]);
        }
    }
    out
}

fn has_climate_meta(path: &Path) -> bool {
    let file = std::fs::File::open(path).unwrap();
    let reader =
        parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder::try_new(file).unwrap();
    reader
        .metadata()
        .file_metadata()
        .key_value_metadata()
        .is_some_and(|kv| {
            kv.iter()
                .any(|k| k.key.ends_with("hurricane_climate") && k.value.is_some())
        })
}

#[test]
fn climate_scenario_is_labelled_and_keeps_common_random_numbers() {
    let base = common::scratch("climate_scenario");
    let (off, on) = (base.join("off"), base.join("on"));
    run(&off, &[]);
    run(
        &on,
        &[
            "hurricanes.climate.rate_change_per_century=1.0",
            "hurricanes.climate.intensity_change_per_century=0.5",
        ],
    );
    let (r0, r1) = (reliability(&off), reliability(&on));
    let names = |r: &HashMap<(String, String, String), Vec<f64>>| {
        let mut v: Vec<String> = r.keys().map(|k| k.0.clone()).collect();
        v.sort();
        v.dedup();
        v
    };
    assert_eq!(
        names(&r0),
        [
            "all",
            "no_corrosion",
            "no_hurricanes",
            "no_hurricanes_no_corrosion"
        ]
    );
    assert_eq!(
        names(&r1),
        [
            "all_climate",
            "no_corrosion_climate",
            "no_hurricanes",
            "no_hurricanes_no_corrosion"
        ]
    );
    for ((s, d, e), pf) in &r0 {
        if s.starts_with("no_hurricanes") {
            let other = &r1[&(s.clone(), d.clone(), e.clone())];
            for (a, b) in pf.iter().zip(other) {
                assert!(
                    (a - b).abs() <= 1e-3 * a.abs().max(b.abs()),
                    "{s}/{d}/{e}: {a} vs {b}"
                );
            }
        }
    }
    let key = |s: &str| {
        (
            s.to_string(),
            "system".to_string(),
            "conditional".to_string(),
        )
    };
    assert_ne!(r0[&key("all")], r1[&key("all_climate")]);
    assert!(has_climate_meta(&on.join("reliability.parquet")));
    assert!(has_climate_meta(&on.join("events.parquet")));
    assert!(!has_climate_meta(&off.join("reliability.parquet")));
    let hurricane_damage = |dir: &Path| {
        let d = common::f64_column(&dir.join("events.parquet"), "damage_increment");
        d.iter().sum::<f64>()
    };
    let (d0, d1) = (hurricane_damage(&off), hurricane_damage(&on));
    assert!(d1 > d0, "hurricane damage {d0} → {d1}");
}

/// Reference: the HURDAT2 record, counted independently (`scripts/hurdat2_site_counts.py
/// --first Y --last Y --radii 250` for each season 1951–2025: 19 hurricanes within 250 km of
/// the Luling site, in the seasons listed below). A historical replay (`model =
/// "hurdat2_replay"`, issue #17) of those 75 seasons over the quick study's 75-year life puts
/// in every realisation exactly those storms, in `events.parquet`'s 1-based service years
/// (season − 1950), with the same category and peak wind in every realisation; what differs
/// between realisations is the turbulence, so the storms' damage does.
#[test]
fn historical_replay_plays_the_record_in_every_realisation() {
    let out = common::scratch("historical_replay");
    run(
        &out,
        &[
            "hurricanes.model=\"hurdat2_replay\"",
            "hurricanes.record_radius_km=250.0",
            "hurricanes.record_period=[1951, 2025]",
        ],
    );
    let seasons = [
        1956, 1960, 1965, 1969, 1974, 1979, 1985, 1985, 1992, 1997, 1998, 1998, 2002, 2005, 2008,
        2017, 2020, 2020, 2021,
    ];
    let expected: Vec<u16> = seasons.iter().map(|s| (s - 1950) as u16).collect();
    let batches = common::read_parquet(&out.join("events.parquet"));
    let detail = common::all_strings(&batches, "detail");
    let years = common::opt_u16s(&batches, "year");
    let realisation: Vec<u64> = batches
        .iter()
        .flat_map(|b| {
            use arrow_array::cast::AsArray;
            b.column_by_name("realisation")
                .unwrap()
                .as_primitive::<arrow_array::types::UInt64Type>()
                .values()
                .to_vec()
        })
        .collect();
    let wind: Vec<f64> = batches
        .iter()
        .flat_map(|b| common::floats(b, "peak_wind_10m_mps"))
        .collect();
    let damage: Vec<f64> = batches
        .iter()
        .flat_map(|b| common::floats(b, "damage_increment"))
        .collect();
    let first = &detail[0];
    let mut per: HashMap<u64, Vec<(u16, f64, f64)>> = HashMap::new();
    for i in 0..detail.len() {
        if &detail[i] == first {
            per.entry(realisation[i])
                .or_default()
                .push((years[i].unwrap(), wind[i], damage[i]));
        }
    }
    assert_eq!(per.len(), 8, "every realisation has storms");
    let reference = &per[&0];
    for (r, storms) in &per {
        let y: Vec<u16> = storms.iter().map(|s| s.0).collect();
        assert_eq!(y, expected, "realisation {r}: service years of the storms");
        for (a, b) in storms.iter().zip(reference) {
            assert_eq!(a.1, b.1, "realisation {r}: the recorded peak wind");
        }
    }
    assert_ne!(
        per[&0].iter().map(|s| s.2).collect::<Vec<_>>(),
        per[&1].iter().map(|s| s.2).collect::<Vec<_>>(),
        "the turbulence differs between realisations"
    );
}
