//! `stormlife wind`: one wind field at the deck points of a study.
//!
//! * `--hurricane` (default): one storm drawn from the study's hazard given that a storm
//!   occurs (stream `(seed, 0, HurricaneHazard, 0)`), its passage Ū(t), θ(t) at deck height, and
//!   the non-stationary u, w at every deck point (stream `(seed, 0, HurricaneField, 0)`).
//! * `--storm ID` (hurricane): replay one recorded storm (HURDAT2 id, e.g. AL092021) instead of
//!   a drawn one: its parameters at its closest approach to the site (`hazard`'s kernel centre,
//!   `stormlife::sampler::hurdat2_site`), along its recorded 6-hourly track interpolated in
//!   time (`stormlife::sampler::recorded_tracks`).
//! * `--everyday`: a stationary record of `wind.everyday_duration_s` at the mean speed
//!   `--mean-wind-mps` (deck height, 10-min mean), or at a speed and direction drawn from the
//!   everyday climate (stream `(seed, 0, EverydayWind, 0)`).
//!
//! The study is resolved once by `stormlife::study::wind_plan` (the seed override, the sections,
//! a replayed storm read from the record); the event is simulated by
//! `stormlife::scene::wind_event`. Parquet (`stormlife::output::wind`),
//! long format, one row per (time, point): `time_s, point, x_m, mean_speed_mps, direction_deg,
//! normal_speed_mps, u_mps, w_mps`. File metadata: seed, event, streams, the study's field
//! sections as resolved TOML, and for a hurricane the storm summary (JSON).

use super::Global;
use std::path::{Path, PathBuf};
use stormlife::output::FileMeta;
use stormlife::output::wind::{wind_row_groups, write_wind};
use stormlife::scene::wind_event::{
    EverydayInfo, HurricaneInfo, WindEvent, everyday_event, hurricane_event,
};
use stormlife::study::fields::{HurricaneSettings, Site};
use stormlife::study::wind_plan::{WindPlan, WindRequest};
use stormlife::{Error, Result};

#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Event {
    /// A hurricane passage (non-stationary).
    Hurricane,
    /// A stationary everyday record.
    Everyday,
}

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Study file (TOML).
    pub study: PathBuf,
    /// Output Parquet file.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Seed overriding the study's.
    #[arg(long)]
    pub seed: Option<u64>,
    /// A hurricane passage, non-stationary (the default).
    #[arg(long, conflicts_with_all = ["everyday", "event"])]
    pub hurricane: bool,
    /// A stationary everyday record.
    #[arg(long, conflicts_with_all = ["event", "storm"])]
    pub everyday: bool,
    /// The earlier spelling of --hurricane / --everyday (kept, hidden, for one release).
    #[arg(long, value_enum, hide = true)]
    pub event: Option<Event>,
    /// Hurricane only: replay this recorded storm (HURDAT2 id, e.g. AL092021) with its
    /// parameters at closest approach to the site, along its recorded track, instead of a drawn
    /// storm.
    #[arg(long)]
    pub storm: Option<String>,
    /// Everyday only: 10-min mean wind speed at deck height (m/s); drawn from the climate if
    /// absent (the earlier `--mean-speed-mps` still works).
    #[arg(
        long = "mean-wind-mps",
        alias = "mean-speed-mps",
        value_name = "SPEED_MPS",
        allow_negative_numbers = true
    )]
    pub mean_speed_mps: Option<f64>,
    /// Everyday only: direction the wind blows from (degrees from north); default normal to
    /// the bridge axis (axis + 90°) when --mean-wind-mps is given.
    #[arg(long, allow_negative_numbers = true)]
    pub direction_deg: Option<f64>,
}

pub fn execute(args: Args, global: Global) -> Result<()> {
    if let Some(out) = &args.out {
        super::check_out(out, super::OutKind::File)?;
    }
    let event = if args.everyday {
        Event::Everyday
    } else {
        args.event.unwrap_or(Event::Hurricane)
    };
    let request = match event {
        Event::Hurricane if args.mean_speed_mps.is_some() || args.direction_deg.is_some() => {
            return Err(Error::Usage(
                "--mean-wind-mps and --direction-deg apply to --everyday only".into(),
            ));
        }
        Event::Everyday if args.storm.is_some() => {
            return Err(Error::Usage("--storm applies to --hurricane only".into()));
        }
        Event::Hurricane => WindRequest::Hurricane {
            storm: args.storm.as_deref(),
        },
        Event::Everyday => WindRequest::Everyday,
    };
    let plan = WindPlan::load(&args.study, &global.sets, args.seed, request)?;
    let (seed, site, wind) = (plan.seed, &plan.site, &plan.wind);
    let mut meta = FileMeta::default().with("seed", seed.to_string());
    let record = match &plan.hurricanes {
        Some(h) => {
            let replay = plan.replay.clone().map(|r| (r.event, r.label));
            let streams = match replay {
                Some(_) => "storm: recorded; fluctuations: (seed, 0, HurricaneField, 0)",
                None => {
                    "storm: (seed, 0, HurricaneHazard, 0); fluctuations: (seed, 0, HurricaneField, 0)"
                }
            };
            let (record, info) = hurricane_event(wind, h, seed, replay)?;
            meta = meta
                .with("event", "hurricane")
                .with("storm", storm_summary(&info, h))
                .with("streams", streams);
            if !global.quiet {
                println!("{}", storm_text(&info, site, h));
            }
            record
        }
        None => {
            let (record, info) =
                everyday_event(site, wind, seed, args.mean_speed_mps, args.direction_deg)?;
            meta = meta.with("event", "everyday").with(
                "streams",
                "climate draw and fluctuations: (seed, 0, EverydayWind, 0)",
            );
            if !global.quiet {
                println!("{}", everyday_text(&info, &record, site));
            }
            record
        }
    };
    meta = meta.with("study", plan.sections_toml.clone());
    if let Some(out) = &args.out {
        let rows = write(out, &wind.deck_x_m, &record, &meta, global.quiet)?;
        if !global.quiet {
            println!(
                "wrote {} ({rows} rows: {} points × {} steps)",
                out.display(),
                wind.deck_x_m.len(),
                record.steps
            );
        }
    }
    Ok(())
}

/// The storm summary of the file metadata (JSON).
fn storm_summary(info: &HurricaneInfo, h: &HurricaneSettings) -> String {
    let (event, storm) = (&info.event, &info.event.storm);
    let [open_h, restricted_h, closed_h] = info.hours;
    serde_json::json!({
        "recorded_storm": info.label,
        "category": event.category,
        "peak_wind_1min_10m_mps": event.peak_wind_mps,
        "rmax_km": storm.rmax_m / 1e3,
        "holland_b": storm.holland_b,
        "pressure_deficit_hpa": storm.pressure_deficit_pa / 100.0,
        "translation_speed_mps": storm.translation_speed_mps,
        "heading_deg": storm.heading_deg,
        "closest_approach_km": storm.closest_approach_m / 1e3,
        "max_mean_speed_deck_mps": info.max_mean_speed_mps,
        "duration_above_closure_h": info.above_closure_h,
        "open_h": open_h,
        "restricted_h": restricted_h,
        "closed_h": closed_h,
        "fluctuations": format!("{:?}", h.fluctuations),
    })
    .to_string()
}

fn storm_text(info: &HurricaneInfo, site: &Site, h: &HurricaneSettings) -> String {
    let (event, storm) = (&info.event, &info.event.storm);
    let [open_h, restricted_h, closed_h] = info.hours;
    format!(
        "{}hurricane at {}: category {} (peak 1-min 10 m wind {:.1} m/s), R_max {:.1} km, Holland B {:.2}, Δp {:.1} hPa,\n\
         translation {:.1} m/s heading {:.0}°, closest approach {:+.1} km (+ = site right of track)\n\
         deck-height 10-min mean: max {:.1} m/s; above closure ({:.1} m/s) {:.2} h; open {:.2} h, restricted {:.2} h, closed {:.2} h",
        info.label
            .as_ref()
            .map(|l| format!("recorded storm {l}\n"))
            .unwrap_or_default(),
        if site.name.is_empty() {
            "the site"
        } else {
            &site.name
        },
        event.category,
        event.peak_wind_mps,
        storm.rmax_m / 1e3,
        storm.holland_b,
        storm.pressure_deficit_pa / 100.0,
        storm.translation_speed_mps,
        storm.heading_deg,
        storm.closest_approach_m / 1e3,
        info.max_mean_speed_mps,
        h.thresholds.close_mps,
        info.above_closure_h,
        open_h,
        restricted_h,
        closed_h,
    )
}

fn everyday_text(info: &EverydayInfo, record: &WindEvent, site: &Site) -> String {
    format!(
        "everyday wind: {:.1} m/s (10-min mean at {:.0} m) from {:.0}°, normal to the deck {:.1} m/s; {} s at {} s",
        info.speed_mps,
        site.deck_height_m,
        info.direction_deg,
        info.normal_speed_mps,
        record.steps as f64 * record.dt_s,
        record.dt_s
    )
}

fn write(out: &Path, x_m: &[f64], r: &WindEvent, meta: &FileMeta, quiet: bool) -> Result<u64> {
    let bar = crate::progress::Bar::new(
        wind_row_groups(x_m.len(), r.steps) as u64,
        "row groups",
        quiet,
    );
    let rows = write_wind(out, x_m, r, meta, || bar.inc(1))?;
    bar.finish();
    Ok(rows)
}
