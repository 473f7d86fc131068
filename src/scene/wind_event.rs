//! One wind event at the deck points of a study, without the bridge's modes (for `stormlife
//! wind`): a hurricane passage, drawn from the hazard or replayed from the HURDAT2 record, or a
//! stationary everyday record.
//!
//! * **Hurricane** ([`hurricane_event`]): a storm given that a storm occurs (stream `(seed, 0,
//!   HurricaneHazard, 0)`) or a recorded one (resolved by [`crate::study::wind_plan`]: its parameters at its closest
//!   approach to the site, `hazard`'s kernel centre, [`crate::sampler::hurdat2_site`], along
//!   its recorded track, [`crate::sampler::recorded_tracks`]); its passage Ū(t), θ(t) at deck height over
//!   the study's window (`[hurricanes] window`: `passage_duration_h` centred on closest
//!   approach, or set by the wind as a run sets it, from the first to the last time Ū reaches
//!   `window_threshold_mps`; a storm that never reaches it is refused), and the non-stationary u, w at every deck point from the
//!   one builder of a storm's turbulence ([`WindSettings::passage_turbulence`], stream `(seed,
//!   0, HurricaneField, 0)`).
//! * **Everyday** ([`everyday_event`]): a stationary record of `wind.everyday_duration_s` at a
//!   given mean speed (deck height, 10-min mean) and direction, or at a speed and direction
//!   drawn from the everyday climate (stream `(seed, 0, EverydayWind, 0)`), synthesised at the
//!   deck points ([`StationaryWind`], Deodatis 1996, METHOD.md §5).
//!
//! A record larger than [`MAX_VALUES`] points × steps is refused, naming the keys that set its
//! size.

use crate::error::{Error, Result};
use crate::fields::csd::SynthesisGrid;
use crate::fields::stationary::StationaryWind;
use crate::random::{Purpose, stream};
use crate::sampler::hazard::StormEvent;
use crate::study::fields::{HurricaneSettings, Site, StormWindow, WindSettings};
use crate::vehicles::storm_traffic::StormTimeline;

/// Largest record an event holds in memory (points × steps; u and w take 16 bytes each).
pub const MAX_VALUES: f64 = 2.5e8;

/// One wind event at the deck points: per step the mean wind, per point and step u and w.
#[derive(Debug, Clone, PartialEq)]
pub struct WindEvent {
    pub dt_s: f64,
    /// Time of the first step (s): 0 for an everyday record, from the closest approach for a
    /// hurricane.
    pub start_s: f64,
    pub steps: usize,
    /// Per step: 10-min mean speed at deck height (m/s), the direction it blows from (degrees
    /// from north) and its component normal to the bridge axis (m/s).
    pub mean_speed_mps: Vec<f64>,
    pub direction_deg: Vec<f64>,
    pub normal_speed_mps: Vec<f64>,
    /// Point-major `[point * steps + step]` (m/s): along-wind u and vertical w.
    pub u_mps: Vec<f64>,
    pub w_mps: Vec<f64>,
}

/// What a hurricane event was: the storm, its label when replayed, and its passage's figures.
#[derive(Debug, Clone)]
pub struct HurricaneInfo {
    pub event: StormEvent,
    /// "IDA 2021 (AL092021), 12.3 km from the site at closest approach" for a recorded storm.
    pub label: Option<String>,
    /// Largest deck-height 10-min mean speed of the passage (m/s).
    pub max_mean_speed_mps: f64,
    /// Hours with the mean above the closure threshold.
    pub above_closure_h: f64,
    /// Hours open, restricted and closed under the traffic rules.
    pub hours: [f64; 3],
}

/// What an everyday event was.
#[derive(Debug, Clone, Copy)]
pub struct EverydayInfo {
    pub speed_mps: f64,
    pub direction_deg: f64,
    pub normal_speed_mps: f64,
}

/// Refuse a record too large to hold, naming the keys that set its size.
fn check_size(points: usize, duration_s: f64, dt_s: f64, keys: &str) -> Result<()> {
    let values = points as f64 * (duration_s / dt_s).round();
    if values > MAX_VALUES {
        return Err(Error::Usage(format!(
            "{points} points × {:.0} steps = {values:.3e} values is more than this command holds ({MAX_VALUES:.1e}); \
             reduce {keys}",
            duration_s / dt_s
        )));
    }
    Ok(())
}

/// A hurricane passage at the deck points: the `replay`ed storm with its label, or one drawn
/// from the hazard (module doc).
pub fn hurricane_event(
    wind: &WindSettings,
    h: &HurricaneSettings,
    seed: u64,
    replay: Option<(StormEvent, String)>,
) -> Result<(WindEvent, HurricaneInfo)> {
    check_size(
        wind.deck_x_m.len(),
        h.passage_duration_s,
        wind.dt_s,
        "hurricanes.passage_duration_h, wind.deck_points.count or raise wind.dt_s",
    )?;
    let (event, label) = match replay {
        Some((event, label)) => (event, Some(label)),
        None => (
            h.hazard
                .sample_storm(&mut stream(seed, 0, Purpose::HurricaneHazard, 0))?,
            None,
        ),
    };
    // The study's window (`[hurricanes] window`): fixed, or set by the wind as a run sets it.
    let passage = match h.window {
        StormWindow::Fixed => {
            h.hazard
                .passage
                .passage(&event.storm, h.passage_duration_s, wind.dt_s)?
        }
        StormWindow::Wind { threshold_mps } => h
            .hazard
            .passage
            .wind_window(&event.storm, threshold_mps, wind.dt_s)?
            .ok_or_else(|| {
                Error::Usage(format!(
                    "the storm's deck-height mean never reaches hurricanes.window_threshold_mps \
                     = {threshold_mps} m/s: it has no storm window (a run counts all its hours \
                     as everyday hours)"
                ))
            })?,
    };
    check_size(
        wind.deck_x_m.len(),
        passage.len() as f64 * wind.dt_s,
        wind.dt_s,
        "hurricanes.window_threshold_mps, wind.deck_points.count or raise wind.dt_s",
    )?;
    let (mut u, mut w) = (Vec::new(), Vec::new());
    let max = passage.mean_speed_mps.iter().copied().fold(0.0, f64::max);
    let mut rng = stream(seed, 0, Purpose::HurricaneField, 0);
    wind.passage_turbulence(h.fluctuations).sample(
        &wind.deck_x_m,
        &passage.mean_speed_mps,
        wind.dt_s,
        &mut rng,
        &mut u,
        &mut w,
    )?;
    h.hazard
        .passage
        .scale_turbulence(&passage, wind.turbulence.z0_m, &mut u);
    h.hazard
        .passage
        .scale_turbulence(&passage, wind.turbulence.z0_m, &mut w);
    let hours = StormTimeline::new(&passage, h.thresholds).hours();
    let info = HurricaneInfo {
        event,
        label,
        max_mean_speed_mps: max,
        above_closure_h: passage.duration_above_s(h.thresholds.close_mps) / 3600.0,
        hours,
    };
    Ok((
        WindEvent {
            dt_s: passage.dt_s,
            start_s: passage.start_s,
            steps: passage.len(),
            mean_speed_mps: passage.mean_speed_mps,
            direction_deg: passage.direction_deg,
            normal_speed_mps: passage.normal_speed_mps,
            u_mps: u,
            w_mps: w,
        },
        info,
    ))
}

/// A stationary everyday record at the deck points at `mean_speed_mps` from `direction_deg`
/// (default normal to the bridge axis, axis + 90°), or at a speed and direction drawn from
/// the everyday climate (module doc).
pub fn everyday_event(
    site: &Site,
    wind: &WindSettings,
    seed: u64,
    mean_speed_mps: Option<f64>,
    direction_deg: Option<f64>,
) -> Result<(WindEvent, EverydayInfo)> {
    let mut rng = stream(seed, 0, Purpose::EverydayWind, 0);
    let (speed, dir) = match mean_speed_mps {
        Some(s) => {
            if !(s.is_finite() && s > 0.0 && s <= 100.0) {
                return Err(Error::Usage(format!(
                    "--mean-wind-mps {s}: must be a mean speed > 0 and ≤ 100 m/s"
                )));
            }
            (
                s,
                direction_deg.unwrap_or((site.bridge_axis_deg + 90.0) % 360.0),
            )
        }
        None => {
            let climate = wind.climate.as_ref().ok_or_else(|| {
                Error::Usage(
                    "--everyday needs --mean-wind-mps or a [wind.everyday] climate in the study"
                        .into(),
                )
            })?;
            let (sector, s) = climate.sample(&mut rng);
            (
                s.max(0.1),
                direction_deg.unwrap_or(climate.sectors()[sector].centre_deg),
            )
        }
    };
    if !(dir.is_finite() && (0.0..=360.0).contains(&dir)) {
        return Err(Error::Usage(format!(
            "--direction-deg {dir}: allowed range is 0 to 360"
        )));
    }
    check_size(
        wind.deck_x_m.len(),
        wind.everyday_duration_s,
        wind.dt_s,
        "wind.everyday_duration_s, wind.deck_points.count or raise wind.dt_s",
    )?;
    let steps = (wind.everyday_duration_s / wind.dt_s).round() as usize;
    let grid = SynthesisGrid::new(wind.dt_s, steps, wind.cutoff_hz, None)?;
    let field = StationaryWind::new(
        &wind.deck_x_m,
        wind.turbulence,
        speed,
        grid,
        wind.nodes_per_decade,
    )?;
    let n = wind.deck_x_m.len();
    let (mut u, mut w) = (vec![0.0; n * steps], vec![0.0; n * steps]);
    let mut ws = field.workspace();
    field.sample(&mut rng, &mut ws, &mut u, &mut w)?;
    let normal = speed * (dir - site.bridge_axis_deg).to_radians().sin().abs();
    Ok((
        WindEvent {
            dt_s: wind.dt_s,
            start_s: 0.0,
            steps,
            mean_speed_mps: vec![speed; steps],
            direction_deg: vec![dir; steps],
            normal_speed_mps: vec![normal; steps],
            u_mps: u,
            w_mps: w,
        },
        EverydayInfo {
            speed_mps: speed,
            direction_deg: dir,
            normal_speed_mps: normal,
        },
    ))
}
