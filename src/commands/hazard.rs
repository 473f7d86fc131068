//! `stormlife hazard STUDY --out DIR`: the site's hurricane statistics from the historical
//! record (HURDAT2; circular subregion of Vickery, Skerlj & Twisdale 2000; see
//! `stormlife::sampler::site_hazard`) and the return-period winds of the study's own storm model.
//!
//! Writes `DIR/storms.parquet`, one row per storm of the study's seasons whose track passes
//! within `hurricanes.record_radius_km` of the site, at its closest approach: `storm_id, name,
//! year, closest_approach_time, closest_approach_km, side, latitude_deg, longitude_deg, status,
//! central_pressure_mb, pressure_deficit_hpa, max_wind_kt, category, translation_mps,
//! heading_deg, rmax_km`. Prints the counts, the annual hurricane rate with its exact 95 %
//! Poisson interval, the counts within 100 and 200 km and the category shares.
//!
//! With a `[hurricanes]` section it also simulates `--years` years (default 10⁵) of the study's
//! storm model (`noaa_rates` or `hurdat2_site`; year y draws from the stream (seed, y,
//! `Purpose::ReturnPeriod`), years in parallel, so the table is the same for any thread count)
//! and writes `DIR/return_periods.parquet`: the standard return periods 10, 25, 50, 100, 300,
//! 700, 1700 and 3000 y (`return_period_y`) with the annual-maximum site winds of that return
//! period, `wind_10m_10min_mps` and `wind_10m_3s_gust_mps` in open terrain and
//! `wind_deck_10min_mps` (conversions: `stormlife::sampler::return_period`); and
//! `DIR/plots/return_period.svg` with the full simulated curves and the record's empirical
//! points (each historical hurricane's site wind from the same wind model along its recorded
//! 6-hourly track, as a replay plays it, the seasons' maxima at the Weibull plotting position). Prints the table and the
//! comparison with ASCE 7-22's basic wind speeds ([`ASCE7_22_RC2_MPH`], [`ASCE7_22_RC3_MPH`]).

use super::Global;
use arrow_array::{
    ArrayRef, Float64Array, Int32Array, RecordBatch, StringArray, TimestampSecondArray, UInt8Array,
};
use arrow_schema::{DataType, Schema, TimeUnit};
use rayon::prelude::*;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use stormlife::output::{FileMeta, OutputError, column, dimensionless, write_batch};
use stormlife::random::{Purpose, stream};
use stormlife::sampler::hazard::{HazardModel, StormModel};
use stormlife::sampler::hurdat2::Storm;
use stormlife::sampler::hurdat2_site::{SiteStormModel, VW2008_RMAX_SIGMA_LN};
use stormlife::sampler::recorded_tracks::recorded_track;
use stormlife::sampler::return_period::{
    STANDARD_RETURN_PERIODS_Y, SiteWinds, empirical_points, return_level, return_level_band,
};
use stormlife::sampler::site_hazard::{
    AMBIENT_PRESSURE_HPA, Passage, passages_within, poisson_rate,
};
use stormlife::study::Ctx;
use stormlife::study::fields::{
    HurricaneSettings, load_site_record, missing, resolve_hurricanes, resolve_site,
    resolve_site_record,
};
use stormlife::study::wind_plan::section_toml;
use stormlife::{Error, Result};

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Study file (TOML): [site] latitude_deg and longitude_deg; optional [hurricanes] model,
    /// record, record_radius_km, record_period (with [hurricanes], the return-period table).
    pub study: PathBuf,
    /// Output folder (created if absent): storms.parquet, return_periods.parquet,
    /// plots/return_period.svg.
    #[arg(long)]
    pub out: PathBuf,
    /// Seed overriding the study's (the return-period table's storms; recorded in the files).
    #[arg(long)]
    pub seed: Option<u64>,
    /// Simulated years of the return-period table (at least 10,000; default 100,000).
    #[arg(long, default_value_t = DEFAULT_YEARS)]
    pub years: u64,
}

/// Confidence of the rate interval.
const CONFIDENCE: f64 = 0.95;

/// Simulated years of the return-period table by default (issue #17: at least 10⁵).
const DEFAULT_YEARS: u64 = 100_000;

/// Fewest simulated years accepted (the 3000-year level needs a few exceedances).
const MIN_YEARS: u64 = 10_000;

/// Most simulated years accepted (memory: 8 bytes a year).
const MAX_YEARS: u64 = 100_000_000;

/// 1 mph in m/s (0.44704, exact).
const MPH_MPS: f64 = 0.447_04;

/// ASCE 7-22 Risk Category II basic wind speed (3-s gust, 10 m, Exposure C; MRI 700 y) for the
/// New Orleans area, mph, as a range: NOT read from the standard's map. The only source found
/// (windload.solutions, "New Orleans wind load requirements", a calculator vendor's city page)
/// states 150–160 mph for Risk Category II under ASCE 7-22; check the ASCE Hazard Tool for the
/// site's exact value before relying on the comparison.
pub const ASCE7_22_RC2_MPH: (f64, f64) = (150.0, 160.0);

/// ASCE 7-22 Risk Category III (MRI 1,700 y), same secondary source: "~165–175 mph".
pub const ASCE7_22_RC3_MPH: (f64, f64) = (165.0, 175.0);

pub fn execute(args: Args, global: Global) -> Result<()> {
    super::check_out(&args.out, super::OutKind::Folder)?;
    let (raw, _) = stormlife::study::load_raw_with(&args.study, &global.sets)?;
    let ctx = Ctx::root(&args.study);
    let raw_site = raw.site.as_ref().ok_or_else(|| missing(&ctx, "site"))?;
    let settings = resolve_site_record(raw.hurricanes.as_ref(), raw_site, &ctx)?;
    let (storms, source) = load_site_record(&settings, &ctx)?;
    let (first, last) = settings.period;
    let seasons = record_seasons(&storms);
    let (lat, lon) = (settings.latitude_deg, settings.longitude_deg);
    let radius_km = settings.radius_m / 1e3;
    if !(MIN_YEARS..=MAX_YEARS).contains(&args.years) {
        return Err(stormlife::study::StudyError::Invalid {
            path: args.study.clone(),
            key: "--years".into(),
            value: args.years.to_string(),
            allowed: format!("allowed range is {MIN_YEARS} to {MAX_YEARS} simulated years"),
        }
        .into());
    }
    // Every storm of the seasons at its closest approach; the radius filters them below.
    let all = passages_within(
        &storms,
        lat,
        lon,
        settings.period,
        f64::INFINITY,
        AMBIENT_PRESSURE_HPA,
    );
    let within = |m: f64| -> Vec<&Passage> { all.iter().filter(|p| p.distance_m <= m).collect() };
    let passages = within(settings.radius_m);
    if passages.is_empty() {
        return Err(ctx
            .at("hurricanes")
            .at("record_radius_km")
            .inconsistent(format!(
                "no storm of the record ({source}) passes within {radius_km} km of the site \
                 ({lat}°, {lon}°) in the seasons {first}–{last}; nothing to estimate"
            ))
            .into());
    }
    let years = f64::from(last - first + 1);
    let hurricanes: Vec<&Passage> = passages
        .iter()
        .copied()
        .filter(|p| p.is_hurricane())
        .collect();
    let rate = poisson_rate(hurricanes.len() as u64, years, CONFIDENCE);
    // The study's storm model (resolved before anything is written, so bad input writes nothing).
    let hurricane_settings = match &raw.hurricanes {
        Some(h) => Some(resolve_hurricanes(h, &resolve_site(raw_site, &ctx)?, &ctx)?),
        None => None,
    };

    std::fs::create_dir_all(&args.out).map_err(|source| OutputError::Io {
        path: args.out.clone(),
        source,
    })?;
    let out = args.out.join("storms.parquet");
    let seed = raw.seed(args.seed);
    let mut sections = section_toml("site", raw_site);
    if let Some(h) = &raw.hurricanes {
        sections.push_str(&section_toml("hurricanes", h));
    }
    let summary = serde_json::json!({
        "source": source,
        "site_latitude_deg": lat,
        "site_longitude_deg": lon,
        "radius_km": radius_km,
        "seasons": [first, last],
        "ambient_pressure_hpa": AMBIENT_PRESSURE_HPA,
        "storms": passages.len(),
        "hurricanes": hurricanes.len(),
        "hurricane_rate_per_year": rate.rate_per_year,
        "hurricane_rate_95_lower_per_year": rate.lower_per_year,
        "hurricane_rate_95_upper_per_year": rate.upper_per_year,
        "hurricane_definition": "interpolated maximum wind >= 64 kt at closest approach",
    });
    let meta = FileMeta::default()
        .with("seed", seed.to_string())
        .with("study", sections.clone())
        .with("study_path", args.study.display().to_string())
        .with("record", source.clone())
        .with("summary", summary.to_string());
    write_batch(&out, &storms_batch(&passages, &out)?, &meta)?;

    if !global.quiet {
        println!(
            "site {lat}°, {lon}°; record {source} ({} storms, seasons {}–{}); seasons {first}–{last} ({years} y)",
            storms.len(),
            seasons.0,
            seasons.1
        );
        println!(
            "within {radius_km} km: {} storms, {} hurricanes (maximum wind ≥ 64 kt at closest approach)",
            passages.len(),
            hurricanes.len()
        );
        println!(
            "hurricane rate: {:.4}/y (exact {:.0} % Poisson interval {:.4}–{:.4}/y)",
            rate.rate_per_year,
            100.0 * CONFIDENCE,
            rate.lower_per_year,
            rate.upper_per_year
        );
        for km in [100.0, 200.0] {
            let near = within(km * 1e3);
            let h = near.iter().filter(|p| p.is_hurricane()).count();
            println!("within {km} km: {} storms, {h} hurricanes", near.len());
        }
        let mut counts = [0usize; 5];
        for p in &hurricanes {
            if let Some(c @ 1..=5) = p.category {
                counts[usize::from(c) - 1] += 1;
            }
        }
        let shares: Vec<String> = counts
            .iter()
            .enumerate()
            .map(|(i, &n)| {
                format!(
                    "cat{} {n} ({:.0} %)",
                    i + 1,
                    100.0 * n as f64 / hurricanes.len().max(1) as f64
                )
            })
            .collect();
        println!(
            "hurricane categories at closest approach: {}",
            shares.join(", ")
        );
        println!("wrote {} ({} rows)", out.display(), passages.len());
    }
    let Some(h) = hurricane_settings else {
        if !global.quiet {
            println!("no [hurricanes] section: no storm model, no return-period table");
        }
        return Ok(());
    };
    // A replay is one recorded history, not a hazard: its return periods are those of the
    // same passages resampled (hurdat2_site), said so.
    let resampled;
    let hazard = match &h.hazard.storms {
        StormModel::Hurdat2Replay { site, .. } => {
            if !global.quiet {
                println!(
                    "model hurdat2_replay replays one recorded history; the return-period table is that of the same {} passages resampled (hurdat2_site)",
                    site.storms.len()
                );
            }
            resampled = stormlife::sampler::hazard::HazardModel {
                storms: StormModel::Hurdat2Site(std::sync::Arc::clone(site)),
                ..h.hazard.clone()
            };
            &resampled
        }
        _ => &h.hazard,
    };
    let table = ReturnPeriodRun {
        hazard,
        settings: &h,
        seed,
        years: args.years,
    };
    let started = std::time::Instant::now();
    let bar = crate::progress::Bar::new(args.years, "simulated years", global.quiet);
    let maxima = table.annual_maxima(&bar);
    bar.finish();
    let elapsed = started.elapsed().as_secs_f64();
    // The record's points: each historical hurricane along its recorded track.
    let record_model = match &h.hazard.storms {
        StormModel::Hurdat2Site(m) | StormModel::Hurdat2Replay { site: m, .. } => {
            Some(m.as_ref().clone())
        }
        StormModel::NoaaRates => SiteStormModel::from_passages(
            &hurricanes,
            &h.hazard.passage,
            settings.radius_m,
            h.hazard.holland_b_range,
            VW2008_RMAX_SIGMA_LN,
        ),
    };
    // Each historical storm's peak site wind along its recorded track.
    let record_peaks: Vec<f64> = match &record_model {
        Some(m) => (0..m.storms.len())
            .into_par_iter()
            .map(|i| record_peak(m, i, &storms, (lat, lon), &h))
            .collect::<Result<_>>()?,
        None => Vec::new(),
    };
    let record_points = record_model
        .as_ref()
        .map(|m| record_season_maxima(m, &record_peaks, settings.period))
        .map(|maxima| empirical_points(&maxima, years))
        .unwrap_or_default();
    write_return_periods(
        &args.out,
        &maxima,
        &h,
        &record_points,
        &meta.with("years", args.years.to_string()),
    )?;
    if !global.quiet {
        print_table(&maxima, &h, args.years, elapsed);
        if let Some(m) = &record_model {
            // The record's strongest site winds, each storm along its recorded track.
            let mut winds: Vec<(f64, &str, &str, i32)> = m
                .storms
                .iter()
                .zip(&record_peaks)
                .map(|(s, &v)| (v, s.storm_id.as_str(), s.name.as_str(), s.year))
                .collect();
            winds.sort_by(|a, b| b.0.total_cmp(&a.0));
            let top: Vec<String> = winds
                .iter()
                .take(3)
                .map(|&(v, id, name, year)| {
                    let w = SiteWinds::from_surface(v, &h.hazard.passage);
                    format!(
                        "{name} {year} ({id}) 3-s gust {:.1} m/s, deck {:.1} m/s",
                        w.wind_10m_3s_gust_mps, w.wind_deck_10min_mps
                    )
                })
                .collect();
            println!(
                "record's strongest site winds (same wind model, along the recorded tracks; {} hurricanes over {years} seasons): {}",
                m.storms.len(),
                top.join("; ")
            );
        }
        println!(
            "wrote {} and {}",
            args.out.join("return_periods.parquet").display(),
            args.out.join("plots").join("return_period.svg").display()
        );
    }
    Ok(())
}

/// The simulated years of a storm model.
struct ReturnPeriodRun<'a> {
    hazard: &'a HazardModel,
    settings: &'a HurricaneSettings,
    seed: u64,
    years: u64,
}

impl ReturnPeriodRun<'_> {
    /// Each year's largest peak 1-min 10 m site wind over water (0 without a storm), sorted
    /// ascending. Year y draws from (seed, y, ReturnPeriod); rayon over blocks of years, each
    /// year's value independent of the others, so the result is the same for any thread count.
    /// `bar` advances by each chunk of years simulated.
    fn annual_maxima(&self, bar: &crate::progress::Bar) -> Vec<f64> {
        let mut maxima = vec![0.0; self.years as usize];
        let duration = self.settings.passage_duration_s;
        maxima
            .par_chunks_mut(4096)
            .enumerate()
            .for_each(|(block, chunk)| {
                for (j, slot) in chunk.iter_mut().enumerate() {
                    let year = (block * 4096 + j) as u64;
                    let mut rng = stream(self.seed, year, Purpose::ReturnPeriod, 0);
                    let mut max = 0.0f64;
                    self.hazard.sample_year(0, &mut rng, |event| {
                        let v = self
                            .hazard
                            .passage
                            .peak_surface_speed(&event.storm, duration);
                        max = max.max(v);
                    });
                    *slot = max;
                }
                bar.inc(chunk.len() as u64);
            });
        maxima.sort_by(f64::total_cmp);
        maxima
    }
}

/// The peak site wind (1-min 10 m over water) of the site model's historical storm `i` over
/// the passage window, along its recorded 6-hourly track as a replay plays it
/// ([`recorded_track`]: the straight track's parameters at closest approach, the record's
/// fixes on either side).
fn record_peak(
    model: &SiteStormModel,
    i: usize,
    record: &[Storm],
    (lat, lon): (f64, f64),
    h: &HurricaneSettings,
) -> Result<f64> {
    let id = &model.storms[i].storm_id;
    let storm = record
        .iter()
        .find(|r| &r.id == id)
        .ok_or_else(|| Error::Realisation(format!("the record has no storm {id}")))?;
    let mut event = model.historical(i, 0, &h.hazard.passage);
    let track = recorded_track(model, i, storm, lat, lon, &h.hazard.passage)?;
    event.storm.track = Some(Arc::new(track));
    Ok(h.hazard
        .passage
        .peak_surface_speed(&event.storm, h.passage_duration_s))
}

/// Each season's largest site wind (peak 1-min 10 m over water) of the record's hurricanes,
/// along their recorded tracks ([`record_peak`]), from the storms' `peaks`.
fn record_season_maxima(
    model: &SiteStormModel,
    peaks: &[f64],
    (first, last): (i32, i32),
) -> Vec<f64> {
    let mut maxima = vec![0.0f64; (last - first + 1) as usize];
    for (s, &v) in model.storms.iter().zip(peaks) {
        if let Some(m) = maxima.get_mut((s.year - first) as usize) {
            *m = m.max(v);
        }
    }
    maxima
}

/// The table's rows: (T, winds) for each standard return period the sample reaches.
fn table_rows(sorted: &[f64], h: &HurricaneSettings) -> Vec<(f64, SiteWinds)> {
    STANDARD_RETURN_PERIODS_Y
        .iter()
        .filter_map(|&t| {
            return_level(sorted, t).map(|v| (t, SiteWinds::from_surface(v, &h.hazard.passage)))
        })
        .collect()
}

fn write_return_periods(
    dir: &Path,
    sorted: &[f64],
    h: &HurricaneSettings,
    record_points: &[(f64, f64)],
    meta: &FileMeta,
) -> Result<()> {
    let out = dir.join("return_periods.parquet");
    let rows = table_rows(sorted, h);
    let f64s = |f: &dyn Fn(&(f64, SiteWinds)) -> f64| -> ArrayRef {
        Arc::new(rows.iter().map(f).collect::<Float64Array>())
    };
    let schema = Arc::new(Schema::new(vec![
        column(
            "return_period_y",
            DataType::Float64,
            false,
            "y",
            "return period: the annual-maximum wind is exceeded with probability 1/T per year",
        ),
        column(
            "wind_10m_10min_mps",
            DataType::Float64,
            false,
            "m/s",
            "10-min mean wind at 10 m in open terrain (z0 = 0.03 m), annual maximum of return period T",
        ),
        column(
            "wind_10m_3s_gust_mps",
            DataType::Float64,
            false,
            "m/s",
            "3-s gust at 10 m in open terrain (Durst gust factor 1.427 on the 10-min mean)",
        ),
        column(
            "wind_deck_10min_mps",
            DataType::Float64,
            false,
            "m/s",
            "10-min mean wind at deck height, the engine's conversion (over water)",
        ),
    ]));
    let cols: Vec<ArrayRef> = vec![
        f64s(&|r| r.0),
        f64s(&|r| r.1.wind_10m_10min_mps),
        f64s(&|r| r.1.wind_10m_3s_gust_mps),
        f64s(&|r| r.1.wind_deck_10min_mps),
    ];
    let batch = RecordBatch::try_new(schema, cols).map_err(|source| {
        Error::from(OutputError::Arrow {
            path: out.clone(),
            source,
        })
    })?;
    let model = h.hazard.storms.name();
    write_batch(
        &out,
        &batch,
        &meta
            .clone()
            .with("model", model.to_string())
            .with("rate_per_year", h.hazard.rate_per_year.to_string()),
    )?;
    // The plot: the full simulated curves (every point at T ≥ 1 y, thinned to ≤ 400 per
    // line) and the record's points, for the 3-s gust and the deck-height mean.
    let n = sorted.len();
    let step = (n / 400).max(1);
    let curve = |f: &dyn Fn(SiteWinds) -> f64| -> Vec<(f64, f64)> {
        (0..n)
            .rev()
            .filter(|k| (n - 1 - k).is_multiple_of(step) || *k == n - 1)
            .filter(|&k| sorted[k] > 0.0)
            .map(|k| {
                let t = (n + 1) as f64 / (n - k) as f64;
                (t, f(SiteWinds::from_surface(sorted[k], &h.hazard.passage)))
            })
            .collect()
    };
    let winds = |v: f64| SiteWinds::from_surface(v, &h.hazard.passage);
    let asce = vec![
        (
            700.0,
            0.5 * (ASCE7_22_RC2_MPH.0 + ASCE7_22_RC2_MPH.1) * MPH_MPS,
        ),
        (
            1700.0,
            0.5 * (ASCE7_22_RC3_MPH.0 + ASCE7_22_RC3_MPH.1) * MPH_MPS,
        ),
    ];
    stormlife::output::plots::return_period_svg(
        &dir.join("plots").join("return_period.svg"),
        &format!(
            "Annual-maximum hurricane wind at the site ({model}, {n} simulated years, {:.3} storms/y)",
            h.hazard.rate_per_year
        ),
        "wind speed (m/s)",
        &[
            (
                "3-s gust, 10 m, open terrain".into(),
                curve(&|w| w.wind_10m_3s_gust_mps),
            ),
            (
                "10-min mean, deck height".into(),
                curve(&|w| w.wind_deck_10min_mps),
            ),
        ],
        &[
            (
                "record: 3-s gust".into(),
                record_points
                    .iter()
                    .map(|&(t, v)| (t, winds(v).wind_10m_3s_gust_mps))
                    .collect(),
            ),
            (
                "record: deck 10-min".into(),
                record_points
                    .iter()
                    .map(|&(t, v)| (t, winds(v).wind_deck_10min_mps))
                    .collect(),
            ),
            ("ASCE 7-22 RC II / III (mid-range)".into(), asce),
        ],
    )?;
    Ok(())
}

fn print_table(sorted: &[f64], h: &HurricaneSettings, years: u64, elapsed_s: f64) {
    let model = h.hazard.storms.name();
    let stormy = sorted.iter().filter(|v| **v > 0.0).count();
    println!(
        "return periods: model {model}, {:.4} storms/y, {years} simulated years ({stormy} with a storm) in {elapsed_s:.2} s",
        h.hazard.rate_per_year
    );
    println!(
        "  T (y)   10 m 10-min   10 m 3-s gust        deck 10-min   (m/s; open terrain at 10 m; gust band: 95 % sampling error)"
    );
    let rows = table_rows(sorted, h);
    for (t, w) in &rows {
        let band = return_level_band(sorted, *t, 1.96)
            .map(|(lo, hi)| {
                let g = |v: f64| SiteWinds::from_surface(v, &h.hazard.passage).wind_10m_3s_gust_mps;
                format!("   [{:.1}, {:.1}]", g(lo), g(hi))
            })
            .unwrap_or_default();
        println!(
            "  {t:>5.0}   {:>11.1}   {:>6.1} ({:>3.0} mph)   {:>11.1}{band}",
            w.wind_10m_10min_mps,
            w.wind_10m_3s_gust_mps,
            w.wind_10m_3s_gust_mps / MPH_MPS,
            w.wind_deck_10min_mps
        );
    }
    for (t, (lo, hi), rc) in [
        (700.0, ASCE7_22_RC2_MPH, "II"),
        (1700.0, ASCE7_22_RC3_MPH, "III"),
    ] {
        if let Some((_, w)) = rows.iter().find(|(x, _)| *x == t) {
            let mph = w.wind_10m_3s_gust_mps / MPH_MPS;
            let mid = 0.5 * (lo + hi);
            println!(
                "  ASCE 7-22 Risk Category {rc} ({t:.0} y): {lo:.0}–{hi:.0} mph (secondary source, not the map itself); \
                 engine {mph:.0} mph, {:+.0} % of the mid-range",
                100.0 * (mph / mid - 1.0)
            );
        }
    }
}

/// First and last season of the record.
fn record_seasons(storms: &[Storm]) -> (i32, i32) {
    storms.iter().fold((i32::MAX, i32::MIN), |(lo, hi), s| {
        (lo.min(s.year), hi.max(s.year))
    })
}

fn storms_batch(passages: &[&Passage], out: &Path) -> Result<RecordBatch> {
    let f64s = |f: &dyn Fn(&Passage) -> Option<f64>| -> ArrayRef {
        Arc::new(passages.iter().map(|p| f(p)).collect::<Float64Array>())
    };
    let utc = Some("UTC".into());
    let schema = Arc::new(Schema::new(vec![
        dimensionless(
            "storm_id",
            DataType::Utf8,
            false,
            "HURDAT2 identifier (basin, number, season), e.g. AL092021",
        ),
        dimensionless(
            "name",
            DataType::Utf8,
            false,
            "storm name as the NHC writes it",
        ),
        dimensionless(
            "year",
            DataType::Int32,
            false,
            "season (calendar year of the storm identifier)",
        ),
        column(
            "closest_approach_time",
            DataType::Timestamp(TimeUnit::Second, utc.clone()),
            false,
            "s",
            "time of closest approach (UTC), track linearly interpolated in time",
        ),
        column(
            "closest_approach_km",
            DataType::Float64,
            false,
            "km",
            "great-circle distance from the site to the storm centre at closest approach (haversine, R = 6371 km)",
        ),
        dimensionless(
            "side",
            DataType::Utf8,
            true,
            "side of the track the site is on, looking along the heading: left or right",
        ),
        column(
            "latitude_deg",
            DataType::Float64,
            false,
            "deg",
            "storm centre latitude at closest approach (north positive)",
        ),
        column(
            "longitude_deg",
            DataType::Float64,
            false,
            "deg",
            "storm centre longitude at closest approach (west negative)",
        ),
        dimensionless(
            "status",
            DataType::Utf8,
            false,
            "HURDAT2 status of the fix nearer in time (HU, TS, TD, EX, SS, SD, LO, WV, DB)",
        ),
        column(
            "central_pressure_mb",
            DataType::Float64,
            true,
            "hPa",
            "minimum central pressure, linear in time between the bracketing fixes",
        ),
        column(
            "pressure_deficit_hpa",
            DataType::Float64,
            true,
            "hPa",
            "1013 hPa minus the central pressure (Vickery et al. 2000)",
        ),
        column(
            "max_wind_kt",
            DataType::Float64,
            true,
            "kn",
            "maximum sustained wind (1-min, 10 m), linear in time between the bracketing fixes",
        ),
        dimensionless(
            "category",
            DataType::UInt8,
            true,
            "Saffir-Simpson category of max_wind_kt (NHC scale; 0 below 64 kt)",
        ),
        column(
            "translation_mps",
            DataType::Float64,
            true,
            "m/s",
            "translation speed from the bracketing fixes (spanning at least 6 h)",
        ),
        column(
            "heading_deg",
            DataType::Float64,
            true,
            "deg",
            "direction of motion, clockwise from north, from the bracketing fixes",
        ),
        column(
            "rmax_km",
            DataType::Float64,
            true,
            "km",
            "radius of maximum wind from the record (null where not recorded)",
        ),
    ]));
    let cols: Vec<ArrayRef> = vec![
        Arc::new(StringArray::from_iter_values(
            passages.iter().map(|p| p.storm_id.as_str()),
        )),
        Arc::new(StringArray::from_iter_values(
            passages.iter().map(|p| p.name.as_str()),
        )),
        Arc::new(passages.iter().map(|p| p.year).collect::<Int32Array>()),
        Arc::new(
            TimestampSecondArray::from(passages.iter().map(|p| p.time_s).collect::<Vec<_>>())
                .with_timezone_opt(utc),
        ),
        f64s(&|p| Some(p.distance_m / 1e3)),
        Arc::new(
            passages
                .iter()
                .map(|p| p.side.map(|s| s.name()))
                .collect::<StringArray>(),
        ),
        f64s(&|p| Some(p.lat_deg)),
        f64s(&|p| Some(p.lon_deg)),
        Arc::new(StringArray::from_iter_values(
            passages.iter().map(|p| p.status.code()),
        )),
        f64s(&|p| p.central_pressure_mb),
        f64s(&|p| p.pressure_deficit_hpa),
        f64s(&|p| p.max_wind_kt),
        Arc::new(passages.iter().map(|p| p.category).collect::<UInt8Array>()),
        f64s(&|p| p.translation_mps),
        f64s(&|p| p.heading_deg),
        f64s(&|p| p.rmax_m.map(|m| m / 1e3)),
    ];
    RecordBatch::try_new(schema, cols).map_err(|source| {
        Error::from(OutputError::Arrow {
            path: out.to_path_buf(),
            source,
        })
    })
}
