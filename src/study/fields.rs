//! Study sections of the excitation: `[site]`, `[wind]` (with `[wind.everyday]`),
//! `[hurricanes]` and `[road]`. Raw structs mirror the file (unit-suffixed keys, unknown keys
//! rejected, defaults documented with their source); `resolve_*` validate them and return the
//! kernels' typed parameters, naming the key path and the allowed range on failure.

use super::{Ctx, StudyError};
use crate::fields::boundary_layer::BoundaryLayer;
use crate::fields::csd::DEFAULT_NODES_PER_DECADE;
use crate::fields::everyday::{EverydayClimate, Sector};
use crate::fields::evolutionary::DEFAULT_SPEED_RATIO;
use crate::fields::hurricane::{Asymmetry, Inflow, PassageModel, TrafficThresholds};
use crate::fields::road::{
    Fault, Paterson, RoadClass, RoadConvention, RoadRoughness, TrackCoherence,
};
use crate::fields::spectra::{SpectrumModel, Turbulence, en1991_length_scale_m};
use crate::sampler::hazard::{
    HazardModel, NOAA_CATEGORY_SHARES, SAFFIR_SIMPSON_BANDS_MPS, StormModel,
    site_rate_from_landfalls,
};
use serde::{Deserialize, Serialize};

// ------------------------------------------------------------------------------- raw ------

/// `[site]`: where the bridge is.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RawSite {
    #[serde(default)]
    pub name: Option<String>,
    pub latitude_deg: f64,
    #[serde(default)]
    pub longitude_deg: Option<f64>,
    /// Deck height above the water (m).
    pub deck_height_m: f64,
    /// Bridge axis azimuth (degrees clockwise from north).
    pub bridge_axis_deg: f64,
    /// Roughness length z0 (m); default 0.003 (open water in storm conditions, *assumed* within
    /// METHOD.md §5's 0.001–0.005).
    #[serde(default = "default_z0")]
    pub z0_m: f64,
}

fn default_z0() -> f64 {
    0.003
}

/// `deck_points = { from_m, to_m, count }`: evenly spaced wind points along the deck.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RawPoints {
    pub from_m: f64,
    pub to_m: f64,
    pub count: usize,
}

/// `[wind]`: turbulence and synthesis settings.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RawWind {
    /// `kaimal` (Kaimal u, Panofsky w) or `von_karman`.
    #[serde(default = "default_spectrum")]
    pub spectrum: String,
    /// von Kármán length scales (m); defaults EN 1991-1-4 eq. B.1 and L_w = L_u/12.
    #[serde(default)]
    pub length_u_m: Option<f64>,
    #[serde(default)]
    pub length_w_m: Option<f64>,
    /// Davenport decay coefficients (METHOD.md §5).
    #[serde(default = "default_decay_u")]
    pub decay_u: f64,
    #[serde(default = "default_decay_w")]
    pub decay_w: f64,
    /// Output time step (s).
    #[serde(default = "default_dt")]
    pub dt_s: f64,
    /// Highest synthesised frequency (Hz), < 1/(2 dt).
    #[serde(default = "default_cutoff")]
    pub cutoff_hz: f64,
    #[serde(default = "default_nodes_per_decade")]
    pub nodes_per_decade: usize,
    /// Ratio of consecutive speed nodes of the evolutionary synthesis.
    #[serde(default = "default_speed_ratio")]
    pub speed_node_ratio: f64,
    /// Length of an everyday (stationary) record (s).
    #[serde(default = "default_everyday_duration")]
    pub everyday_duration_s: f64,
    /// The wind points of a study without a bridge; with a `[bridge]` they are its deck nodes.
    #[serde(default)]
    pub deck_points: Option<RawPoints>,
    #[serde(default)]
    pub everyday: Option<RawEveryday>,
}

fn default_spectrum() -> String {
    "kaimal".into()
}
fn default_decay_u() -> f64 {
    10.0
}
fn default_decay_w() -> f64 {
    8.0
}
fn default_dt() -> f64 {
    0.25
}
fn default_cutoff() -> f64 {
    1.9
}
fn default_nodes_per_decade() -> usize {
    DEFAULT_NODES_PER_DECADE
}
fn default_speed_ratio() -> f64 {
    DEFAULT_SPEED_RATIO
}
fn default_everyday_duration() -> f64 {
    600.0
}

/// `[wind.everyday]`: Weibull climate by sector, 10-min mean at 10 m.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RawEveryday {
    pub sectors: Vec<RawSector>,
}

#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RawSector {
    pub centre_deg: f64,
    pub probability: f64,
    pub weibull_k: f64,
    pub weibull_c_mps: f64,
}

/// `[hurricanes]`: hazard and passage (METHOD.md §6).
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RawHurricanes {
    /// Storm model: `noaa_rates` (default: the seed paper's NOAA rate, category shares and
    /// regressions) or `hurdat2_site` (rate and storms resampled from the record's passages
    /// within `record_radius_km`, `crate::sampler::hurdat2_site`).
    #[serde(default = "default_model")]
    pub model: String,
    /// Site rate (1/y). Without it the rate derives from the landfall record below.
    #[serde(default)]
    pub rate_per_year: Option<f64>,
    #[serde(default = "default_landfalls")]
    pub landfalls: f64,
    #[serde(default = "default_record_years")]
    pub record_years: f64,
    #[serde(default = "default_coast_km")]
    pub coast_km: f64,
    #[serde(default = "default_influence_km")]
    pub influence_radius_km: f64,
    #[serde(default = "default_shares")]
    pub category_shares: [f64; 5],
    #[serde(default = "default_cat5_max")]
    pub category5_max_mps: f64,
    #[serde(default = "default_rmax_sigma")]
    pub rmax_sigma_ln: f64,
    #[serde(default = "default_b_sigma")]
    pub holland_b_sigma: f64,
    #[serde(default = "default_b_min")]
    pub holland_b_min: f64,
    #[serde(default = "default_b_max")]
    pub holland_b_max: f64,
    #[serde(default = "default_vt_median")]
    pub translation_median_mps: f64,
    #[serde(default = "default_vt_sigma")]
    pub translation_sigma_ln: f64,
    #[serde(default)]
    pub heading_mean_deg: f64,
    #[serde(default = "default_heading_sd")]
    pub heading_sd_deg: f64,
    #[serde(default = "default_air_density")]
    pub air_density_kg_m3: f64,
    #[serde(default = "default_surface_ratio")]
    pub surface_ratio: f64,
    #[serde(default = "default_ten_minute")]
    pub ten_minute_factor: f64,
    /// `phadke2003` or `constant` (then `inflow_angle_deg`).
    #[serde(default = "default_phadke")]
    pub inflow: String,
    #[serde(default = "default_inflow_angle")]
    pub inflow_angle_deg: f64,
    /// `phadke2003` or `none`.
    #[serde(default = "default_phadke")]
    pub asymmetry: String,
    /// `evolutionary` (fully time-varying) or `uniformly_modulated`.
    #[serde(default = "default_evolution")]
    pub fluctuations: String,
    #[serde(default = "default_passage_h")]
    pub passage_duration_h: f64,
    /// `fixed` (`passage_duration_h` centred on closest approach, one wind side per storm:
    /// the paper's set-up) or `wind` (from the first to the last time the deck-height mean
    /// reaches `window_threshold_mps`, the side following the wind; METHOD.md §6).
    #[serde(default = "default_window")]
    pub window: String,
    #[serde(default = "default_window_threshold")]
    pub window_threshold_mps: f64,
    #[serde(default = "default_restrict")]
    pub restrict_mps: f64,
    #[serde(default = "default_close")]
    pub close_mps: f64,
    /// Site hazard from the historical record (`stormlife hazard`): a HURDAT2-format file,
    /// relative to the study's folder; default the NHC copy the crate ships.
    #[serde(default)]
    pub record: Option<std::path::PathBuf>,
    /// Radius of the circular subregion around the site (km); default 250.
    #[serde(default)]
    pub record_radius_km: Option<f64>,
    /// Seasons `[first, last]` of the record statistics; default `[1900, 2025]`.
    #[serde(default)]
    pub record_period: Option<[i32; 2]>,
    /// `noaa_rates` only: distance (km) from the coast to the site along the track; the storm's
    /// peak decays over it (Kaplan & DeMaria 1995). Absent: no decay (the landfall intensity).
    #[serde(default)]
    pub landfall_distance_km: Option<f64>,
    /// Non-stationary climate over the service life (`crate::sampler::climate`); absent: the
    /// stationary reference climate.
    #[serde(default)]
    pub climate: Option<RawClimate>,
    /// Roughness by upwind sector and the turbulence-intensity relation of the passages
    /// (`crate::fields::boundary_layer`); absent: z0 of `[site]` all round, log-law turbulence.
    #[serde(default)]
    pub boundary_layer: Option<RawBoundaryLayer>,
}

/// `[hurricanes.boundary_layer]`.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RawBoundaryLayer {
    /// Roughness sectors of the wind FROM direction; absent: `[site] z0_m` all round.
    #[serde(default)]
    pub sectors: Option<Vec<RawRoughnessSector>>,
    /// `log_law` (σ_u = √6 u*) or `esdu85020`.
    #[serde(default = "default_turbulence")]
    pub turbulence: String,
}

fn default_turbulence() -> String {
    "log_law".into()
}

/// One roughness sector: from `from_deg` clockwise to the next sector's `from_deg`.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RawRoughnessSector {
    pub from_deg: f64,
    pub z0_m: f64,
}

/// `[hurricanes.climate]`: linear trends per century from the start of the service life.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RawClimate {
    /// Fractional change of the annual rate per century (−0.14: −14 % per century).
    pub rate_change_per_century: f64,
    /// Fractional change of the storms' intensity (peak 1-min 10 m wind) per century.
    pub intensity_change_per_century: f64,
}

fn default_window() -> String {
    "fixed".into()
}
fn default_window_threshold() -> f64 {
    DEFAULT_WINDOW_THRESHOLD_MPS
}
fn default_model() -> String {
    "noaa_rates".into()
}
fn default_landfalls() -> f64 {
    49.0
}
fn default_record_years() -> f64 {
    154.0
}
fn default_coast_km() -> f64 {
    639.0
}
fn default_influence_km() -> f64 {
    130.0
}
fn default_shares() -> [f64; 5] {
    NOAA_CATEGORY_SHARES
}
fn default_cat5_max() -> f64 {
    SAFFIR_SIMPSON_BANDS_MPS[4].1
}
fn default_rmax_sigma() -> f64 {
    0.3
}
fn default_b_sigma() -> f64 {
    0.2
}
fn default_b_min() -> f64 {
    0.8
}
fn default_b_max() -> f64 {
    2.2
}
fn default_vt_median() -> f64 {
    6.0
}
fn default_vt_sigma() -> f64 {
    0.3
}
fn default_heading_sd() -> f64 {
    30.0
}
fn default_air_density() -> f64 {
    1.15
}
fn default_surface_ratio() -> f64 {
    0.9
}
fn default_ten_minute() -> f64 {
    0.93
}
fn default_phadke() -> String {
    "phadke2003".into()
}
fn default_inflow_angle() -> f64 {
    20.0
}
fn default_evolution() -> String {
    "evolutionary".into()
}
fn default_passage_h() -> f64 {
    8.0
}
fn default_restrict() -> f64 {
    crate::fields::hurricane::TrafficThresholds::default().restrict_mps
}
fn default_close() -> f64 {
    crate::fields::hurricane::TrafficThresholds::default().close_mps
}

/// `[road]`: roughness, tracks, fault, deterioration.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RawRoad {
    /// `cai` (n0 = 1/2π) or `iso8608` (n0 = 0.1).
    #[serde(default = "default_convention")]
    pub convention: String,
    /// cai: very_good, good, average, poor, very_poor; iso8608: a, b, c, d, e.
    pub class: String,
    #[serde(default = "default_n1")]
    pub n1_cycle_per_m: f64,
    #[serde(default = "default_n2")]
    pub n2_cycle_per_m: f64,
    #[serde(default = "default_dx")]
    pub dx_m: f64,
    /// Track spacing (m), used by a coherence model.
    #[serde(default = "default_track_spacing")]
    pub track_spacing_m: f64,
    /// Decay c of γ(n) = exp(−c n s); absent = fully correlated tracks.
    #[serde(default)]
    pub track_coherence_decay: Option<f64>,
    #[serde(default)]
    pub fault: Option<RawFault>,
    #[serde(default)]
    pub deterioration: Option<RawPaterson>,
}

fn default_convention() -> String {
    "cai".into()
}
fn default_n1() -> f64 {
    0.01
}
fn default_n2() -> f64 {
    3.0
}
fn default_dx() -> f64 {
    0.05
}
fn default_track_spacing() -> f64 {
    1.8
}

#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RawFault {
    pub x_m: f64,
    pub height_m: f64,
    #[serde(default)]
    pub ramp_m: f64,
}

#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RawPaterson {
    pub iri0_m_per_km: f64,
    pub structural_number: f64,
    #[serde(default = "default_eta")]
    pub eta_per_y: f64,
    pub esal_millions_per_y: f64,
    #[serde(default)]
    pub esal_growth_per_y: f64,
    /// Resurfacing: the road is renewed to IRI₀ when its IRI exceeds this (m/km). Without it
    /// the road is never renewed.
    #[serde(default)]
    pub resurface_iri_m_per_km: Option<f64>,
}

fn default_eta() -> f64 {
    0.023
}

// -------------------------------------------------------------------------- resolved ------

/// The resolved site.
#[derive(Debug, Clone, PartialEq)]
pub struct Site {
    pub name: String,
    pub latitude_deg: f64,
    /// Longitude (degrees, west negative), where the study gives it.
    pub longitude_deg: Option<f64>,
    pub deck_height_m: f64,
    pub bridge_axis_deg: f64,
    pub z0_m: f64,
}

/// The resolved wind settings.
#[derive(Debug, Clone, PartialEq)]
pub struct WindSettings {
    pub turbulence: Turbulence,
    pub dt_s: f64,
    pub cutoff_hz: f64,
    pub nodes_per_decade: usize,
    pub speed_node_ratio: f64,
    pub everyday_duration_s: f64,
    pub deck_x_m: Vec<f64>,
    pub climate: Option<EverydayClimate>,
}

impl WindSettings {
    /// The synthesis of a hurricane passage's turbulence on these settings: the wind itself
    /// (quasi-steady; set `admittance` for the wind the deck's forces see).
    pub fn passage_turbulence(&self, fluctuations: Fluctuations) -> PassageTurbulence {
        PassageTurbulence {
            turbulence: self.turbulence,
            fluctuations,
            cutoff_hz: self.cutoff_hz,
            speed_node_ratio: self.speed_node_ratio,
            nodes_per_decade: self.nodes_per_decade,
            admittance: (crate::aero::Admittance::QuasiSteady, 1.0),
        }
    }
}

pub use crate::fields::evolutionary::{Fluctuations, PassageTurbulence};

/// Default `[hurricanes] window_threshold_mps` (deck-height 10-min mean): *assumed* from the
/// damage per hour against the mean speed measured on the Luling bridge (METHOD.md §6).
pub const DEFAULT_WINDOW_THRESHOLD_MPS: f64 = 17.9;

/// Which part of a storm is simulated (`[hurricanes] window`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum StormWindow {
    /// `passage_duration_s` centred on closest approach, the wind side of the peak normal
    /// component for the whole passage (the seed paper's set-up).
    Fixed,
    /// From the first to the last time Ū ≥ `threshold_mps` (padded to whole
    /// [`crate::fields::hurricane::WINDOW_QUANTUM_S`]), the side following the wind.
    Wind { threshold_mps: f64 },
}

/// The resolved hurricane settings.
#[derive(Debug, Clone, PartialEq)]
pub struct HurricaneSettings {
    pub hazard: HazardModel,
    pub fluctuations: Fluctuations,
    pub passage_duration_s: f64,
    pub window: StormWindow,
    pub thresholds: TrafficThresholds,
}

/// The resolved site-hazard settings of `stormlife hazard` (`[site]` position, `[hurricanes]`
/// `record`, `record_radius_km`, `record_period`).
#[derive(Debug, Clone, PartialEq)]
pub struct SiteRecordSettings {
    /// HURDAT2-format file (resolved against the study's folder); `None` = the shipped copy.
    pub record: Option<std::path::PathBuf>,
    pub latitude_deg: f64,
    /// Longitude (degrees, west negative).
    pub longitude_deg: f64,
    /// Radius of the circular subregion (m).
    pub radius_m: f64,
    /// Seasons (first, last), inclusive.
    pub period: (i32, i32),
}

/// Largest circular-subregion radius (km): *assumed*, well past the 250 km of Vickery et al. (2000).
pub const MAX_RECORD_RADIUS_KM: f64 = 2000.0;

/// The site hazard's settings. `[hurricanes]` may be absent (all defaults); `[site]` must give
/// `longitude_deg`.
pub fn resolve_site_record(
    raw: Option<&RawHurricanes>,
    raw_site: &RawSite,
    ctx: &Ctx,
) -> Result<SiteRecordSettings, StudyError> {
    let site = resolve_site(raw_site, ctx)?;
    record_settings(raw, &site, ctx)
}

/// `[hurricanes] record_radius_km` and `record_period`, checked (or their defaults): also for
/// `model = "noaa_rates"`, which does not use them, so that a value written is never ignored
/// unchecked (`stormlife hazard` reads them whatever the model).
fn record_keys(raw: Option<&RawHurricanes>, c: &Ctx) -> Result<(f64, [i32; 2]), StudyError> {
    use crate::sampler::site_hazard::{DEFAULT_PERIOD, DEFAULT_RADIUS_KM};
    let radius_km = raw
        .and_then(|h| h.record_radius_km)
        .unwrap_or(DEFAULT_RADIUS_KM);
    let radius_km = c
        .at("record_radius_km")
        .within(radius_km, 1.0, MAX_RECORD_RADIUS_KM)?;
    let [first, last] = raw
        .and_then(|h| h.record_period)
        .unwrap_or([DEFAULT_PERIOD.0, DEFAULT_PERIOD.1]);
    if !(1851..=2100).contains(&first) || !(first..=2100).contains(&last) {
        return Err(c.at("record_period").invalid(
            format!("[{first}, {last}]"),
            "[first, last] seasons with 1851 ≤ first ≤ last ≤ 2100 (and within the record)",
        ));
    }
    Ok((radius_km, [first, last]))
}

/// The record settings of `[hurricanes]` for a resolved site (which must give its longitude).
pub fn record_settings(
    raw: Option<&RawHurricanes>,
    site: &Site,
    ctx: &Ctx,
) -> Result<SiteRecordSettings, StudyError> {
    let longitude_deg = site.longitude_deg.ok_or_else(|| {
        ctx.at("site")
            .at("longitude_deg")
            .inconsistent("the site hazard needs the site's longitude (degrees, west negative)")
    })?;
    let (radius_km, [first, last]) = record_keys(raw, &ctx.at("hurricanes"))?;
    Ok(SiteRecordSettings {
        record: raw
            .and_then(|h| h.record.as_deref())
            .map(|p| ctx.data_path(p)),
        latitude_deg: site.latitude_deg,
        longitude_deg,
        radius_m: radius_km * 1e3,
        period: (first, last),
    })
}

/// The record the site settings name (the shipped copy or `hurricanes.record`), with a label
/// of its source; the seasons `record_period` must lie within the record's.
pub fn load_site_record(
    settings: &SiteRecordSettings,
    ctx: &Ctx,
) -> Result<(Vec<crate::sampler::hurdat2::Storm>, String), StudyError> {
    use crate::sampler::hurdat2;
    let c = ctx.at("hurricanes");
    let (storms, source) = match &settings.record {
        None => (
            hurdat2::shipped().map_err(|e| {
                c.at("record")
                    .inconsistent(format!("the shipped HURDAT2 copy cannot be read: {e}"))
            })?,
            format!("shipped {}", hurdat2::SHIPPED_FILE_NAME),
        ),
        Some(path) => (
            crate::input::read_hurdat2(path).map_err(|e| c.at("record").data_error(e))?,
            path.display().to_string(),
        ),
    };
    let seasons = storms.iter().fold((i32::MAX, i32::MIN), |(lo, hi), s| {
        (lo.min(s.year), hi.max(s.year))
    });
    let (first, last) = settings.period;
    if first < seasons.0 || last > seasons.1 {
        return Err(c.at("record_period").invalid(
            format!("[{first}, {last}]"),
            format!(
                "seasons within the record's {}–{} ({source})",
                seasons.0, seasons.1
            ),
        ));
    }
    Ok((storms, source))
}

/// The `hurdat2_site` storm model of the record the settings name: its hurricane passages
/// within the radius (exit 2 when there is none), the rate n / N_years.
pub fn resolve_site_storms(
    settings: &SiteRecordSettings,
    passage: &PassageModel,
    holland_b_range: (f64, f64),
    ctx: &Ctx,
) -> Result<
    (
        f64,
        crate::sampler::hurdat2_site::SiteStormModel,
        Vec<crate::sampler::hurdat2::Storm>,
    ),
    StudyError,
> {
    use crate::sampler::hurdat2_site::{SiteStormModel, VW2008_RMAX_SIGMA_LN};
    use crate::sampler::site_hazard::{AMBIENT_PRESSURE_HPA, passages_within};
    let (storms, source) = load_site_record(settings, ctx)?;
    let passages = passages_within(
        &storms,
        settings.latitude_deg,
        settings.longitude_deg,
        settings.period,
        settings.radius_m,
        AMBIENT_PRESSURE_HPA,
    );
    let hurricanes: Vec<_> = passages.iter().filter(|p| p.is_hurricane()).collect();
    let (first, last) = settings.period;
    let none =
        || {
            ctx.at("hurricanes").at("record_radius_km").inconsistent(format!(
            "no hurricane of the record ({source}) passes within {} km of the site ({}°, {}°) \
             in the seasons {first}–{last} with a known motion; the hurdat2_site model has no \
             storm to resample (raise record_radius_km or use model = \"noaa_rates\")",
            settings.radius_m / 1e3,
            settings.latitude_deg,
            settings.longitude_deg
        ))
        };
    let model = SiteStormModel::from_passages(
        &hurricanes,
        passage,
        settings.radius_m,
        holland_b_range,
        VW2008_RMAX_SIGMA_LN,
    )
    .ok_or_else(none)?;
    let rate = model.storms.len() as f64 / f64::from(last - first + 1);
    Ok((rate, model, storms))
}

/// The recorded track of every storm of a replay's site model, in its order
/// ([`crate::sampler::recorded_tracks`]).
fn replay_tracks(
    model: &crate::sampler::hurdat2_site::SiteStormModel,
    record: &[crate::sampler::hurdat2::Storm],
    settings: &SiteRecordSettings,
    passage: &PassageModel,
    ctx: &Ctx,
) -> Result<Vec<std::sync::Arc<crate::fields::recorded_track::RecordedTrack>>, StudyError> {
    model
        .storms
        .iter()
        .enumerate()
        .map(|(i, s)| {
            let storm = record.iter().find(|r| r.id == s.storm_id).ok_or_else(|| {
                ctx.at("hurricanes").at("model").inconsistent(format!(
                    "the replayed storm {} is not in the record",
                    s.storm_id
                ))
            })?;
            crate::sampler::recorded_tracks::recorded_track(
                model,
                i,
                storm,
                settings.latitude_deg,
                settings.longitude_deg,
                passage,
            )
            .map(std::sync::Arc::new)
            .map_err(|e| {
                ctx.at("hurricanes").at("model").inconsistent(format!(
                    "the recorded track of {} could not be built: {e}",
                    s.storm_id
                ))
            })
        })
        .collect()
}

/// The resolved road settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RoadSettings {
    pub roughness: RoadRoughness,
    pub dx_m: f64,
    pub coherence: TrackCoherence,
    pub fault: Option<Fault>,
    pub deterioration: Option<Paterson>,
}

/// Most points of one road profile: its four vectors (height and slope of each track) and
/// each thread's FFT buffer (the next power of two) are this long.
pub const MAX_ROAD_POINTS: usize = 1 << 22;
/// Most time steps of one wind record (an everyday or library record, a hurricane passage).
pub const MAX_RECORD_STEPS: usize = 1 << 24;
/// Most values of one wind record over its points (steps × points): each of its buffers
/// (mean, u, w) holds this many.
pub const MAX_RECORD_VALUES: usize = 1 << 27;

/// The size of the bridge the field buffers are sized against.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DeckSize {
    pub length_m: f64,
    /// Deck nodes: the points of the wind records.
    pub nodes: usize,
}

/// A record of `value × to_s` seconds at `dt_s` over `points` points (named by `points_key`)
/// within [`MAX_RECORD_STEPS`] and [`MAX_RECORD_VALUES`]; `ctx` is the duration's key, in
/// `unit`s of `to_s` seconds. The stationary synthesis takes ⌈T/Δt⌉ + 2 steps (scene/wind.rs).
pub fn check_record(
    ctx: &Ctx,
    value: f64,
    (to_s, unit): (f64, &str),
    dt_s: f64,
    points: usize,
    points_key: &str,
) -> Result<(), StudyError> {
    let steps = (value * to_s / dt_s).ceil() + 2.0;
    let points = points.max(1);
    let max_steps = (MAX_RECORD_STEPS as f64).min((MAX_RECORD_VALUES / points) as f64);
    if steps <= max_steps {
        return Ok(());
    }
    let max_value = (max_steps - 3.0).max(0.0) * dt_s / to_s;
    Err(ctx.invalid(
        value,
        format!(
            "with wind.dt_s = {dt_s} s the record has {steps:.0} steps at {points} points ({points_key}); at most {MAX_RECORD_STEPS} steps and {MAX_RECORD_VALUES} values (steps × points) are allowed, so at most {} {unit} here (or a larger wind.dt_s)",
            if max_value >= 1.0 {
                format!("{max_value:.3}")
            } else {
                format!("{max_value:.6e}")
            }
        ),
    ))
}

/// The road profile over the deck and its approaches (from −approach to L + approach, the
/// grid of `Scene::road_grid`) within [`MAX_ROAD_POINTS`]; `ctx` is the `road` key.
pub fn check_road_grid(
    road: &RoadSettings,
    deck: DeckSize,
    approach_m: f64,
    ctx: &Ctx,
) -> Result<(), StudyError> {
    let length = deck.length_m + 2.0 * approach_m;
    let points = (length / road.dx_m).ceil() + 1.0;
    if points <= MAX_ROAD_POINTS as f64 {
        return Ok(());
    }
    let min_dx = length / (MAX_ROAD_POINTS - 2) as f64;
    Err(ctx.at("dx_m").invalid(
        road.dx_m,
        format!(
            "the road profile over the deck and its approaches ({length} m: deck {} m + 2 × vehicles.approach_m {approach_m} m) would have {points:.0} points, more than {MAX_ROAD_POINTS}; allowed range is {min_dx:.6e} m ≤ dx_m < {} m",
            deck.length_m,
            0.5 / road.roughness.n2_cycle_per_m
        ),
    ))
}

/// The wind records the field sections size against the bridge: the everyday record, the
/// library's wind-only record (`library_record_s`) and the hurricane passage, at the deck
/// nodes on the `[wind]` time step; and the road profile. `ctx` is the study's root.
pub fn check_buffers(
    deck: DeckSize,
    approach_m: f64,
    wind: Option<&WindSettings>,
    hurricanes: Option<&HurricaneSettings>,
    road: Option<&RoadSettings>,
    library_record_s: Option<f64>,
    ctx: &Ctx,
) -> Result<(), StudyError> {
    if let Some(road) = road {
        check_road_grid(road, deck, approach_m, &ctx.at("road"))?;
    }
    let Some(w) = wind else {
        return Ok(());
    };
    let nodes = "deck nodes of [bridge]";
    check_record(
        &ctx.at("wind").at("everyday_duration_s"),
        w.everyday_duration_s,
        (1.0, "s"),
        w.dt_s,
        deck.nodes,
        nodes,
    )?;
    if let Some(r) = library_record_s {
        check_record(
            &ctx.at("library").at("wind_record_s"),
            r,
            (1.0, "s"),
            w.dt_s,
            deck.nodes,
            nodes,
        )?;
    }
    if let Some(h) = hurricanes {
        check_record(
            &ctx.at("hurricanes").at("passage_duration_h"),
            h.passage_duration_s / 3600.0,
            (3600.0, "h"),
            w.dt_s,
            deck.nodes,
            nodes,
        )?;
        if let StormWindow::Wind { .. } = h.window {
            // The longest wind-set window is the span searched.
            check_record(
                &ctx.at("hurricanes").at("window"),
                crate::fields::hurricane::WINDOW_SEARCH_S / 3600.0,
                (3600.0, "h"),
                w.dt_s,
                deck.nodes,
                nodes,
            )?;
        }
    }
    Ok(())
}

/// A section the command needs is absent.
pub fn missing(ctx: &Ctx, section: &str) -> StudyError {
    ctx.at(section)
        .inconsistent(format!("the [{section}] section is needed here"))
}

pub fn resolve_site(raw: &RawSite, ctx: &Ctx) -> Result<Site, StudyError> {
    let c = ctx.at("site");
    let latitude_deg = c.at("latitude_deg").within(raw.latitude_deg, -60.0, 60.0)?;
    if latitude_deg.abs() < 1.0 {
        return Err(c.at("latitude_deg").invalid(
            latitude_deg,
            "|latitude| ≥ 1° (no Coriolis force at the equator for a Holland vortex)",
        ));
    }
    let longitude_deg = raw
        .longitude_deg
        .map(|lon| c.at("longitude_deg").within(lon, -180.0, 180.0))
        .transpose()?;
    let z0_m = c.at("z0_m").within(raw.z0_m, 1e-5, 0.1)?;
    let deck_height_m =
        c.at("deck_height_m")
            .within(raw.deck_height_m, 10.0 * z0_m.max(0.1), 500.0)?;
    let bridge_axis_deg = c
        .at("bridge_axis_deg")
        .within(raw.bridge_axis_deg, 0.0, 360.0)?;
    Ok(Site {
        name: raw.name.clone().unwrap_or_default(),
        latitude_deg,
        longitude_deg,
        deck_height_m,
        bridge_axis_deg,
        z0_m,
    })
}

pub fn resolve_wind(
    raw: &RawWind,
    site: &Site,
    bridge_deck_x_m: Option<&[f64]>,
    ctx: &Ctx,
) -> Result<WindSettings, StudyError> {
    let c = ctx.at("wind");
    // Checked whether or not the spectrum uses them: a value the user wrote is never ignored
    // unchecked.
    let length_u_m = raw
        .length_u_m
        .map(|v| c.at("length_u_m").within(v, 1.0, 2000.0))
        .transpose()?;
    let length_w_m = raw
        .length_w_m
        .map(|v| c.at("length_w_m").within(v, 0.1, 2000.0))
        .transpose()?;
    let model = match raw.spectrum.as_str() {
        "kaimal" => SpectrumModel::KaimalPanofsky,
        "von_karman" => {
            let lu =
                length_u_m.unwrap_or_else(|| en1991_length_scale_m(site.deck_height_m, site.z0_m));
            let lw = length_w_m.unwrap_or(lu / 12.0);
            SpectrumModel::VonKarman {
                length_u_m: lu,
                length_w_m: lw,
            }
        }
        other => {
            return Err(c
                .at("spectrum")
                .invalid(other, "one of: kaimal, von_karman"));
        }
    };
    let decay_u = c.at("decay_u").within(raw.decay_u, 0.5, 50.0)?;
    let decay_w = c.at("decay_w").within(raw.decay_w, 0.5, 50.0)?;
    let dt_s = c.at("dt_s").within(raw.dt_s, 1e-3, 10.0)?;
    let cutoff_hz = c.at("cutoff_hz").positive(raw.cutoff_hz)?;
    if dt_s >= 0.5 / cutoff_hz {
        return Err(c.at("dt_s").invalid(
            dt_s,
            format!(
                "the sampling theorem needs dt_s < 1/(2 cutoff_hz) = {} s",
                0.5 / cutoff_hz
            ),
        ));
    }
    let nodes_per_decade = c
        .at("nodes_per_decade")
        .within_int(raw.nodes_per_decade, 4, 400)?;
    let speed_node_ratio = c
        .at("speed_node_ratio")
        .within(raw.speed_node_ratio, 1.01, 4.0)?;
    let everyday_duration_s =
        c.at("everyday_duration_s")
            .within(raw.everyday_duration_s, 10.0 * dt_s, 86_400.0)?;
    let (deck_x_m, count_key) = match (bridge_deck_x_m, &raw.deck_points) {
        (Some(_), Some(_)) => {
            return Err(c.at("deck_points").inconsistent(
                "with a [bridge] the wind points are its deck nodes: remove [wind] deck_points",
            ));
        }
        (Some(x), None) => (x.to_vec(), "the bridge model's deck nodes"),
        (None, None) => {
            return Err(c.at("deck_points").inconsistent(
                "a study without a [bridge] gives its wind points: deck_points = { from_m, to_m, count }",
            ));
        }
        (None, Some(p)) => {
            let pc = c.at("deck_points");
            let count = pc.at("count").within_int(p.count, 1, 4096)?;
            let from = pc.at("from_m").finite(p.from_m)?;
            let to = pc.at("to_m").finite(p.to_m)?;
            if count > 1 && to <= from {
                return Err(pc
                    .at("to_m")
                    .invalid(to, format!("must exceed from_m = {from} when count > 1")));
            }
            let x = if count == 1 {
                vec![from]
            } else {
                (0..count)
                    .map(|i| from + (to - from) * i as f64 / (count - 1) as f64)
                    .collect()
            };
            (x, "wind.deck_points.count")
        }
    };
    check_record(
        &c.at("everyday_duration_s"),
        everyday_duration_s,
        (1.0, "s"),
        dt_s,
        deck_x_m.len(),
        count_key,
    )?;
    let climate = match &raw.everyday {
        None => None,
        Some(e) => {
            let ec = c.at("everyday");
            if e.sectors.is_empty() {
                return Err(ec
                    .at("sectors")
                    .invalid("[]", "at least one sector is needed"));
            }
            let mut sectors = Vec::with_capacity(e.sectors.len());
            for (i, s) in e.sectors.iter().enumerate() {
                let sc = ec.at("sectors").index(i);
                sectors.push(Sector {
                    centre_deg: sc.at("centre_deg").within(s.centre_deg, 0.0, 360.0)?,
                    probability: sc.at("probability").within(s.probability, 0.0, 1.0)?,
                    weibull_k: sc.at("weibull_k").within(s.weibull_k, 0.5, 10.0)?,
                    weibull_c_10m_mps: sc.at("weibull_c_mps").within(s.weibull_c_mps, 0.1, 50.0)?,
                });
            }
            let total: f64 = sectors.iter().map(|s| s.probability).sum();
            if (total - 1.0).abs() > 1e-6 {
                return Err(ec.at("sectors").inconsistent(format!(
                    "sector probabilities sum to {total}; they must sum to 1"
                )));
            }
            Some(
                EverydayClimate::new(sectors, site.deck_height_m, site.z0_m)
                    .map_err(|e| ec.inconsistent(e.to_string()))?,
            )
        }
    };
    Ok(WindSettings {
        turbulence: Turbulence {
            model,
            z_m: site.deck_height_m,
            z0_m: site.z0_m,
            decay_u,
            decay_w,
        },
        dt_s,
        cutoff_hz,
        nodes_per_decade,
        speed_node_ratio,
        everyday_duration_s,
        deck_x_m,
        climate,
    })
}

/// Highest site rate of storms (per year), given or derived from the landfall record.
pub const MAX_STORM_RATE_PER_YEAR: f64 = 20.0;

pub fn resolve_hurricanes(
    raw: &RawHurricanes,
    site: &Site,
    ctx: &Ctx,
) -> Result<HurricaneSettings, StudyError> {
    let c = ctx.at("hurricanes");
    let rate_per_year = match raw.rate_per_year {
        Some(r) => c
            .at("rate_per_year")
            .within(r, 0.0, MAX_STORM_RATE_PER_YEAR)?,
        None => {
            let rate = site_rate_from_landfalls(
                c.at("landfalls").non_negative(raw.landfalls)?,
                c.at("record_years").positive(raw.record_years)?,
                c.at("influence_radius_km")
                    .within(raw.influence_radius_km, 1.0, 1000.0)?,
                c.at("coast_km").positive(raw.coast_km)?,
            );
            // The bound of rate_per_year holds for the rate derived from the record too: a
            // mistyped count otherwise makes a run that never ends (issue #13).
            if rate > MAX_STORM_RATE_PER_YEAR {
                return Err(c.at("landfalls").inconsistent(format!(
                    "landfalls = {} in record_years = {} give a site rate of {rate:.4e} storms a year; at most {MAX_STORM_RATE_PER_YEAR} are allowed (as for rate_per_year)",
                    raw.landfalls, raw.record_years
                )));
            }
            rate
        }
    };
    let mut total = 0.0;
    for (i, &s) in raw.category_shares.iter().enumerate() {
        c.at("category_shares").index(i).within(s, 0.0, 1.0)?;
        total += s;
    }
    if (total - 1.0).abs() > 1e-6 {
        return Err(c
            .at("category_shares")
            .inconsistent(format!("shares sum to {total}; they must sum to 1")));
    }
    let mut bands = SAFFIR_SIMPSON_BANDS_MPS;
    bands[4].1 = c
        .at("category5_max_mps")
        .within(raw.category5_max_mps, 71.0, 120.0)?;
    let b_min = c.at("holland_b_min").within(raw.holland_b_min, 0.5, 3.0)?;
    let b_max = c
        .at("holland_b_max")
        .within(raw.holland_b_max, b_min, 3.0)?;
    // Checked whether or not `inflow = "constant"` uses it.
    let inflow_angle_deg = c
        .at("inflow_angle_deg")
        .within(raw.inflow_angle_deg, 0.0, 60.0)?;
    let inflow = match raw.inflow.as_str() {
        "phadke2003" => Inflow::Phadke2003,
        "constant" => Inflow::Constant {
            angle_deg: inflow_angle_deg,
        },
        other => {
            return Err(c
                .at("inflow")
                .invalid(other, "one of: phadke2003, constant"));
        }
    };
    let asymmetry = match raw.asymmetry.as_str() {
        "phadke2003" => Asymmetry::Phadke2003,
        "none" => Asymmetry::None,
        other => return Err(c.at("asymmetry").invalid(other, "one of: phadke2003, none")),
    };
    let fluctuations = match raw.fluctuations.as_str() {
        "evolutionary" => Fluctuations::Evolutionary,
        "uniformly_modulated" => Fluctuations::UniformlyModulated,
        other => {
            return Err(c
                .at("fluctuations")
                .invalid(other, "one of: evolutionary, uniformly_modulated"));
        }
    };
    let restrict_mps = c.at("restrict_mps").within(raw.restrict_mps, 1.0, 100.0)?;
    let close_mps = c
        .at("close_mps")
        .within(raw.close_mps, restrict_mps, 100.0)?;
    let passage = PassageModel {
        latitude_deg: site.latitude_deg,
        air_density: c
            .at("air_density_kg_m3")
            .within(raw.air_density_kg_m3, 0.9, 1.4)?,
        surface_ratio: c.at("surface_ratio").within(raw.surface_ratio, 0.5, 1.0)?,
        ten_minute_factor: c
            .at("ten_minute_factor")
            .within(raw.ten_minute_factor, 0.7, 1.0)?,
        z0_m: site.z0_m,
        deck_height_m: site.deck_height_m,
        bridge_axis_deg: site.bridge_axis_deg,
        inflow,
        asymmetry,
        boundary_layer: raw
            .boundary_layer
            .as_ref()
            .map(|b| resolve_boundary_layer(b, site, &c.at("boundary_layer")))
            .transpose()?
            .unwrap_or(BoundaryLayer::NONE),
    };
    let influence_radius_m = 1e3
        * c.at("influence_radius_km")
            .within(raw.influence_radius_km, 1.0, 1000.0)?;
    let decay = raw
        .landfall_distance_km
        .map(|km| c.at("landfall_distance_km").within(km, 0.0, 1000.0))
        .transpose()?
        .map(|km| crate::sampler::hazard::LandDecay {
            landfall_distance_m: 1e3 * km,
        });
    if decay.is_some() && raw.model != "noaa_rates" {
        return Err(c.at("landfall_distance_km").inconsistent(
            "decay over land applies to model = \"noaa_rates\" only: the record's winds at \
             closest approach (hurdat2_site, hurdat2_replay) already carry the storm's decay",
        ));
    }
    if raw.climate.is_some() && raw.model == "hurdat2_replay" {
        return Err(c.at("climate").inconsistent(
            "a historical replay (model = \"hurdat2_replay\") is the recorded climate: a climate \
             trend applies to the sampled models (noaa_rates, hurdat2_site)",
        ));
    }
    let (storms, rate_per_year, influence_radius_m) = match raw.model.as_str() {
        "noaa_rates" => {
            record_keys(Some(raw), &c)?;
            (StormModel::NoaaRates, rate_per_year, influence_radius_m)
        }
        "hurdat2_site" => {
            let settings = record_settings(Some(raw), site, ctx)?;
            let (rate, model, _) = resolve_site_storms(&settings, &passage, (b_min, b_max), ctx)?;
            (
                StormModel::Hurdat2Site(std::sync::Arc::new(model)),
                rate,
                settings.radius_m,
            )
        }
        "hurdat2_replay" => {
            let settings = record_settings(Some(raw), site, ctx)?;
            let (rate, model, record) =
                resolve_site_storms(&settings, &passage, (b_min, b_max), ctx)?;
            let tracks = replay_tracks(&model, &record, &settings, &passage, ctx)?;
            (
                StormModel::Hurdat2Replay {
                    site: std::sync::Arc::new(model),
                    tracks,
                    seasons: settings.period,
                },
                rate,
                settings.radius_m,
            )
        }
        other => {
            return Err(c
                .at("model")
                .invalid(other, "one of: noaa_rates, hurdat2_site, hurdat2_replay"));
        }
    };
    let hazard = HazardModel {
        storms,
        rate_per_year,
        category_shares: raw.category_shares,
        category_bands_mps: bands,
        rmax_sigma_ln: c.at("rmax_sigma_ln").within(raw.rmax_sigma_ln, 0.0, 2.0)?,
        holland_b_sigma: c
            .at("holland_b_sigma")
            .within(raw.holland_b_sigma, 0.0, 1.0)?,
        holland_b_range: (b_min, b_max),
        translation_median_mps: c.at("translation_median_mps").within(
            raw.translation_median_mps,
            0.5,
            30.0,
        )?,
        translation_sigma_ln: c.at("translation_sigma_ln").within(
            raw.translation_sigma_ln,
            0.0,
            2.0,
        )?,
        heading_mean_deg: c
            .at("heading_mean_deg")
            .within(raw.heading_mean_deg, -360.0, 360.0)?,
        heading_sd_deg: c
            .at("heading_sd_deg")
            .within(raw.heading_sd_deg, 0.0, 180.0)?,
        influence_radius_m,
        decay,
        passage,
        climate: raw
            .climate
            .as_ref()
            .map(|r| resolve_climate(r, &c.at("climate")))
            .transpose()?,
    };
    Ok(HurricaneSettings {
        hazard,
        fluctuations,
        passage_duration_s: 3600.0
            * c.at("passage_duration_h")
                .within(raw.passage_duration_h, 0.1, 96.0)?,
        window: match (
            raw.window.as_str(),
            // Checked whether or not `window = "wind"` uses it.
            c.at("window_threshold_mps")
                .within(raw.window_threshold_mps, 1.0, 100.0)?,
        ) {
            ("fixed", _) => StormWindow::Fixed,
            ("wind", threshold_mps) => StormWindow::Wind { threshold_mps },
            (other, _) => return Err(c.at("window").invalid(other, "one of: fixed, wind")),
        },
        thresholds: TrafficThresholds {
            restrict_mps,
            close_mps,
        },
    })
}

/// Smallest and largest sector roughness (m): *assumed* bounds, from calm open sea to the
/// centres of large cities (EN 1991-1-4 Table 4.1: 0.003 m sea to 1.0 m, category IV).
pub const SECTOR_Z0_RANGE_M: (f64, f64) = (1e-5, 2.0);

fn resolve_boundary_layer(
    raw: &RawBoundaryLayer,
    site: &Site,
    c: &Ctx,
) -> Result<BoundaryLayer, StudyError> {
    use crate::fields::boundary_layer::{IntensityModel, MAX_SECTORS, RoughnessSectors};
    let intensity = match raw.turbulence.as_str() {
        "log_law" => IntensityModel::LogLaw,
        "esdu85020" => IntensityModel::Esdu85020,
        other => {
            return Err(c
                .at("turbulence")
                .invalid(other, "one of: log_law, esdu85020"));
        }
    };
    let sectors = match &raw.sectors {
        None => None,
        Some(list) => {
            if list.is_empty() || list.len() > MAX_SECTORS {
                return Err(c
                    .at("sectors")
                    .invalid(list.len(), format!("1 to {MAX_SECTORS} sectors")));
            }
            let (lo, hi) = SECTOR_Z0_RANGE_M;
            let hi = hi.min(site.deck_height_m / 10.0);
            let mut pairs = Vec::with_capacity(list.len());
            let mut previous = -1.0;
            for (i, s) in list.iter().enumerate() {
                let e = c.at("sectors").index(i);
                let from = e.at("from_deg").within(s.from_deg, 0.0, 360.0)?;
                if from <= previous || from >= 360.0 {
                    return Err(e.at("from_deg").invalid(
                        from,
                        "sectors in strictly increasing from_deg within [0, 360)",
                    ));
                }
                previous = from;
                pairs.push((from, e.at("z0_m").within(s.z0_m, lo, hi)?));
            }
            Some(RoughnessSectors::new(&pairs).map_err(|err| {
                c.at("sectors")
                    .inconsistent(format!("the sectors are refused: {err}"))
            })?)
        }
    };
    Ok(BoundaryLayer { sectors, intensity })
}

/// Bounds of `[hurricanes.climate]` (fraction per century): *assumed* sanity bounds, well past
/// the projected changes of a few tens of per cent in frequency and about 5 % in intensity for
/// 2 °C of warming (Knutson et al. 2020, BAMS 101(3), E303–E322; values *recalled*).
pub const CLIMATE_RATE_CHANGE_RANGE: (f64, f64) = (-1.0, 2.0);
pub const CLIMATE_INTENSITY_CHANGE_RANGE: (f64, f64) = (-0.5, 0.5);

fn resolve_climate(
    raw: &RawClimate,
    c: &Ctx,
) -> Result<crate::sampler::climate::ClimateTrend, StudyError> {
    let (r0, r1) = CLIMATE_RATE_CHANGE_RANGE;
    let (i0, i1) = CLIMATE_INTENSITY_CHANGE_RANGE;
    Ok(crate::sampler::climate::ClimateTrend {
        rate_change_per_century: c.at("rate_change_per_century").within(
            raw.rate_change_per_century,
            r0,
            r1,
        )?,
        intensity_change_per_century: c.at("intensity_change_per_century").within(
            raw.intensity_change_per_century,
            i0,
            i1,
        )?,
    })
}

/// A historical replay (`model = "hurdat2_replay"`) replays one recorded season per service
/// year: its `record_period` must span exactly the service life's years.
pub fn check_replay_over_life(
    hurricanes: &HurricaneSettings,
    service_life_y: u32,
    ctx: &Ctx,
) -> Result<(), StudyError> {
    let StormModel::Hurdat2Replay {
        seasons: (first, last),
        ..
    } = hurricanes.hazard.storms
    else {
        return Ok(());
    };
    let seasons = i64::from(last) - i64::from(first) + 1;
    if seasons != i64::from(service_life_y) {
        let end = crate::sampler::site_hazard::DEFAULT_PERIOD.1;
        let start = i64::from(end) - i64::from(service_life_y) + 1;
        return Err(ctx.at("hurricanes").at("record_period").invalid(
            format!("[{first}, {last}] ({seasons} seasons)"),
            format!(
                "a replay plays one recorded season per service year: {service_life_y} seasons \
                 for the {service_life_y}-year service life, e.g. [{start}, {end}]"
            ),
        ));
    }
    Ok(())
}

/// The climate trend of `[hurricanes.climate]` over a service life of `service_life_y` years:
/// the rate must stay ≥ 0 and ≤ [`MAX_STORM_RATE_PER_YEAR`], the intensity factor > 0 (both
/// are linear, so their values at the end of the life decide).
pub fn check_climate_over_life(
    hurricanes: &HurricaneSettings,
    service_life_y: u32,
    ctx: &Ctx,
) -> Result<(), StudyError> {
    let Some(trend) = &hurricanes.hazard.climate else {
        return Ok(());
    };
    let c = ctx.at("hurricanes").at("climate");
    let life = f64::from(service_life_y);
    let rate_end = hurricanes.hazard.rate_per_year * trend.rate_factor(life);
    if trend.rate_factor(life) < 0.0 {
        return Err(c.at("rate_change_per_century").invalid(
            trend.rate_change_per_century,
            format!(
                "the rate must stay ≥ 0 over the {service_life_y}-year service life: allowed \
                 range is {:.4} to {}",
                -100.0 / life,
                CLIMATE_RATE_CHANGE_RANGE.1
            ),
        ));
    }
    if rate_end > MAX_STORM_RATE_PER_YEAR {
        return Err(c.at("rate_change_per_century").inconsistent(format!(
            "the site rate reaches {rate_end:.4} storms a year at the end of the \
             {service_life_y}-year service life; at most {MAX_STORM_RATE_PER_YEAR} are allowed"
        )));
    }
    if trend.intensity_factor(life) <= 0.0 {
        return Err(c.at("intensity_change_per_century").invalid(
            trend.intensity_change_per_century,
            format!(
                "the intensity factor must stay > 0 over the {service_life_y}-year service \
                 life: allowed range is above {:.4} to {}",
                -100.0 / life,
                CLIMATE_INTENSITY_CHANGE_RANGE.1
            ),
        ));
    }
    Ok(())
}

pub fn resolve_road(raw: &RawRoad, ctx: &Ctx) -> Result<RoadSettings, StudyError> {
    let c = ctx.at("road");
    let convention = match raw.convention.as_str() {
        "cai" => RoadConvention::Cai,
        "iso8608" => RoadConvention::Iso8608,
        other => return Err(c.at("convention").invalid(other, "one of: cai, iso8608")),
    };
    let class = parse_class(convention, &raw.class).ok_or_else(|| {
        c.at("class").invalid(
            &raw.class,
            match convention {
                RoadConvention::Cai => {
                    "with convention = \"cai\": one of very_good, good, average, poor, very_poor"
                }
                RoadConvention::Iso8608 => "with convention = \"iso8608\": one of a, b, c, d, e",
            },
        )
    })?;
    let n1 = c
        .at("n1_cycle_per_m")
        .within(raw.n1_cycle_per_m, 1e-4, 10.0)?;
    let n2 = c
        .at("n2_cycle_per_m")
        .within(raw.n2_cycle_per_m, n1 * 1.0001, 100.0)?;
    let dx_m = c.at("dx_m").positive(raw.dx_m)?;
    if dx_m >= 0.5 / n2 {
        return Err(c.at("dx_m").invalid(
            dx_m,
            format!(
                "the sampling theorem needs dx_m < 1/(2 n2_cycle_per_m) = {} m",
                0.5 / n2
            ),
        ));
    }
    // Checked whether or not a coherence decay uses it.
    let spacing_m = c
        .at("track_spacing_m")
        .within(raw.track_spacing_m, 0.1, 10.0)?;
    let coherence = match raw.track_coherence_decay {
        None => TrackCoherence::Full,
        Some(d) => TrackCoherence::Exponential {
            decay: c.at("track_coherence_decay").within(d, 0.0, 1e6)?,
            spacing_m,
        },
    };
    let fault = match &raw.fault {
        None => None,
        Some(f) => Some(Fault {
            x_m: c.at("fault.x_m").finite(f.x_m)?,
            height_m: c.at("fault.height_m").within(f.height_m, -0.2, 0.2)?,
            ramp_m: c.at("fault.ramp_m").within(f.ramp_m, 0.0, 100.0)?,
        }),
    };
    let deterioration = match &raw.deterioration {
        None => None,
        Some(p) => {
            let pc = c.at("deterioration");
            Some(Paterson {
                iri0_m_per_km: pc.at("iri0_m_per_km").within(p.iri0_m_per_km, 0.1, 20.0)?,
                structural_number: pc.at("structural_number").within(
                    p.structural_number,
                    0.5,
                    15.0,
                )?,
                eta_per_y: pc.at("eta_per_y").within(p.eta_per_y, 0.0, 0.2)?,
                esal_millions_per_y: pc.at("esal_millions_per_y").within(
                    p.esal_millions_per_y,
                    0.0,
                    100.0,
                )?,
                esal_growth_per_y: pc.at("esal_growth_per_y").within(
                    p.esal_growth_per_y,
                    -0.5,
                    0.5,
                )?,
                resurface_iri_m_per_km: match p.resurface_iri_m_per_km {
                    None => None,
                    Some(v) => {
                        let at = pc.at("resurface_iri_m_per_km");
                        let v = at.within(v, 0.1, 20.0)?;
                        if v <= 1.04 * p.iri0_m_per_km {
                            return Err(at.invalid(
                                v,
                                format!(
                                    "must exceed the new surface's IRI, 1.04 × iri0_m_per_km = {:.3} m/km (Paterson 1987)",
                                    1.04 * p.iri0_m_per_km
                                ),
                            ));
                        }
                        Some(v)
                    }
                },
            })
        }
    };
    Ok(RoadSettings {
        roughness: RoadRoughness::class(convention, class, n1, n2),
        dx_m,
        coherence,
        fault,
        deterioration,
    })
}

/// The class name in a convention (case-insensitive); also used by the `road --class` flag.
pub fn parse_class(convention: RoadConvention, name: &str) -> Option<RoadClass> {
    let n = name.to_ascii_lowercase();
    let classes = [
        RoadClass::VeryGood,
        RoadClass::Good,
        RoadClass::Average,
        RoadClass::Poor,
        RoadClass::VeryPoor,
    ];
    let names: [&str; 5] = match convention {
        RoadConvention::Cai => ["very_good", "good", "average", "poor", "very_poor"],
        RoadConvention::Iso8608 => ["a", "b", "c", "d", "e"],
    };
    names.iter().position(|x| *x == n).map(|i| classes[i])
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    fn parse(text: &str) -> Result<super::super::RawStudy, StudyError> {
        super::super::parse_raw(Path::new("t.toml"), text)
    }

    const HEAD: &str = "schema_version = 1\n[study]\nname = \"t\"\nseed = 1\nrealisations = 1\nservice_life_y = 10\n";

    /// The shipped study resolves, and its derived hurricane rate is the NOAA-based 0.129/y.
    #[test]
    fn luling_study_resolves() {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("studies/luling.toml");
        let (raw, _) = super::super::load_raw(&path).unwrap();
        let ctx = Ctx::root(&path);
        let site = resolve_site(raw.site.as_ref().unwrap(), &ctx).unwrap();
        let wind =
            resolve_wind(raw.wind.as_ref().unwrap(), &site, Some(&[0.0, 678.0]), &ctx).unwrap();
        assert_eq!(wind.deck_x_m, [0.0, 678.0]);
        assert!(wind.climate.is_some());
        let h = resolve_hurricanes(raw.hurricanes.as_ref().unwrap(), &site, &ctx).unwrap();
        assert!((h.hazard.rate_per_year - 0.1295).abs() < 1e-3);
        resolve_road(raw.road.as_ref().unwrap(), &ctx).unwrap();
    }

    /// The site-hazard keys: defaults (shipped record, 250 km, 1900–2025) for the Luling study,
    /// a relative `record` path taken from the study's folder, and bad values naming their key.
    #[test]
    fn site_record_keys_resolve_and_name_bad_values() {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("studies/luling.toml");
        let (raw, _) = super::super::load_raw(&path).unwrap();
        let ctx = Ctx::root(&path);
        let s =
            resolve_site_record(raw.hurricanes.as_ref(), raw.site.as_ref().unwrap(), &ctx).unwrap();
        assert_eq!((s.latitude_deg, s.longitude_deg), (29.93, -90.37));
        assert_eq!(
            (s.record.as_deref(), s.radius_m, s.period),
            (None, 250e3, (1900, 2025))
        );
        let site = "[site]\nlatitude_deg = 29.9\nlongitude_deg = -90.4\ndeck_height_m = 50.0\nbridge_axis_deg = 45.0\n";
        let resolve = |extra: &str| {
            let raw = parse(&format!("{HEAD}{site}[hurricanes]\n{extra}")).unwrap();
            let ctx = Ctx::root(Path::new("dir/t.toml"));
            resolve_site_record(raw.hurricanes.as_ref(), raw.site.as_ref().unwrap(), &ctx)
        };
        let s =
            resolve("record = \"h.txt\"\nrecord_radius_km = 100.0\nrecord_period = [1950, 2000]\n")
                .unwrap();
        assert_eq!(s.record.as_deref(), Some(Path::new("dir/h.txt")));
        assert_eq!((s.radius_m, s.period), (100e3, (1950, 2000)));
        for (extra, key) in [
            ("record_radius_km = 0.0\n", "hurricanes.record_radius_km"),
            ("record_radius_km = -5.0\n", "hurricanes.record_radius_km"),
            ("record_period = [2000, 1950]\n", "hurricanes.record_period"),
            ("record_period = [1800, 1950]\n", "hurricanes.record_period"),
        ] {
            let msg = resolve(extra).unwrap_err().to_string();
            assert!(msg.contains(key), "{msg} should name {key}");
        }
        let no_lon = parse(&format!(
            "{HEAD}[site]\nlatitude_deg = 29.9\ndeck_height_m = 50.0\nbridge_axis_deg = 45.0\n"
        ))
        .unwrap();
        let ctx = Ctx::root(Path::new("t.toml"));
        let msg = resolve_site_record(None, no_lon.site.as_ref().unwrap(), &ctx)
            .unwrap_err()
            .to_string();
        assert!(msg.contains("site.longitude_deg"), "{msg}");
    }

    /// Bad input names the key and the allowed range: negative speeds/thresholds, a spacing
    /// that violates the sampling theorem, zero points, unknown keys and classes.
    #[test]
    fn bad_sections_name_their_key() {
        let site = "[site]\nlatitude_deg = 29.9\ndeck_height_m = 50.0\nbridge_axis_deg = 45.0\n";
        let wind = |extra: &str| {
            format!(
                "{HEAD}{site}[wind]\ndeck_points = {{ from_m = 0.0, to_m = 600.0, count = 8 }}\n{extra}"
            )
        };
        let check = |text: String, key: &str| {
            let raw = parse(&text);
            let err = match raw {
                Err(e) => e,
                Ok(raw) => {
                    let ctx = Ctx::root(Path::new("t.toml"));
                    let s = resolve_site(raw.site.as_ref().unwrap(), &ctx).unwrap();
                    let w = raw
                        .wind
                        .as_ref()
                        .map(|w| resolve_wind(w, &s, None, &ctx).map(|_| ()));
                    let h = raw
                        .hurricanes
                        .as_ref()
                        .map(|h| resolve_hurricanes(h, &s, &ctx).map(|_| ()));
                    let r = raw.road.as_ref().map(|r| resolve_road(r, &ctx).map(|_| ()));
                    [w, h, r]
                        .into_iter()
                        .flatten()
                        .find_map(|x| x.err())
                        .expect("an error")
                }
            };
            let msg = err.to_string();
            assert!(msg.contains(key), "{msg} should name {key}");
        };
        check(wind("dt_s = 0.5\n"), "wind.dt_s");
        check(
            wind(
                "[wind.everyday]\nsectors = [{ centre_deg = 0.0, probability = 1.0, weibull_k = 2.0, weibull_c_mps = -4.0 }]\n",
            ),
            "wind.everyday.sectors[0].weibull_c_mps",
        );
        check(
            format!(
                "{HEAD}{site}[wind]\ndeck_points = {{ from_m = 0.0, to_m = 600.0, count = 0 }}\n"
            ),
            "wind.deck_points.count",
        );
        check(wind("gusts = 3\n"), "wind");
        check(
            format!("{HEAD}{site}[hurricanes]\nrestrict_mps = -15.6\n"),
            "hurricanes.restrict_mps",
        );
        check(format!("{HEAD}{site}[road]\nclass = \"b\"\n"), "road.class");
        check(
            format!("{HEAD}{site}[road]\nclass = \"good\"\ndx_m = 0.2\n"),
            "road.dx_m",
        );
    }

    /// Buffers a study sizes are bounded at resolve time, naming the key and the range the
    /// other values allow; the shipped studies' sizes pass.
    #[test]
    fn buffers_a_study_sizes_are_bounded() {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("studies/luling.toml");
        let (raw, _) = super::super::load_raw(&path).unwrap();
        let ctx = Ctx::root(&path);
        let site = resolve_site(raw.site.as_ref().unwrap(), &ctx).unwrap();
        let wind =
            resolve_wind(raw.wind.as_ref().unwrap(), &site, Some(&[0.0, 678.0]), &ctx).unwrap();
        let h = resolve_hurricanes(raw.hurricanes.as_ref().unwrap(), &site, &ctx).unwrap();
        let mut road = resolve_road(raw.road.as_ref().unwrap(), &ctx).unwrap();
        let deck = DeckSize {
            length_m: 1000.0,
            nodes: 200,
        };
        let all = |road: &RoadSettings, wind: &WindSettings, h: &HurricaneSettings| {
            check_buffers(
                deck,
                50.0,
                Some(wind),
                Some(h),
                Some(road),
                Some(600.0),
                &ctx,
            )
        };
        all(&road, &wind, &h).unwrap();
        road.dx_m = 1e-6;
        let e = all(&road, &wind, &h).unwrap_err().to_string();
        assert!(
            e.contains("road.dx_m = 0.000001")
                && e.contains("1100 m: deck 1000 m + 2 × vehicles.approach_m 50 m")
                && e.contains("more than 4194304; allowed range is 2.622606e-4 m ≤ dx_m <"),
            "{e}"
        );
        road.dx_m = 2.623e-4;
        all(&road, &wind, &h).unwrap();
        let mut fine = wind.clone();
        fine.dt_s = 0.0005;
        let e = all(&road, &fine, &h).unwrap_err().to_string();
        assert!(e.contains("wind.everyday_duration_s = 600"), "{e}");
        assert!(e.contains("at 200 points (deck nodes of [bridge])"), "{e}");
        assert!(e.contains("so at most 335.543 s here"), "{e}");
        fine.everyday_duration_s = 60.0;
        let e = all(&road, &fine, &h).unwrap_err().to_string();
        assert!(e.contains("library.wind_record_s = 600"), "{e}");
        let e = check_buffers(deck, 50.0, Some(&fine), Some(&h), None, None, &ctx)
            .unwrap_err()
            .to_string();
        assert!(e.contains("hurricanes.passage_duration_h = 8:"), "{e}");
        // In [wind] itself: the record at its own deck points.
        let e = check_record(
            &ctx.at("wind.everyday_duration_s"),
            86_400.0,
            (1.0, "s"),
            0.001,
            1,
            "p",
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("86400002 steps at 1 points (p)"), "{e}");
    }
}
