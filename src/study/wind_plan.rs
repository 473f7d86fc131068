//! What `stormlife wind` runs, resolved once from a study: the seed (with `--seed`), `[site]`,
//! `[wind]` at the deck points (the `[bridge]` deck nodes when the study has a bridge, else
//! `[wind] deck_points`), and for a hurricane `[hurricanes]` and the recorded storm replayed
//! (`--storm`, read from the HURDAT2 record during the resolve). A study may hold only these
//! sections, with or without a `[bridge]`. Every failure on what the user wrote happens here
//! (exit status 2); the scene's `wind_event` then simulates the plan.

use super::check::DataFile;
use super::fields::{self, HurricaneSettings, Site, WindSettings};
use super::{Ctx, RawStudy, StudyError};
use crate::sampler::hazard::StormEvent;
use std::path::Path;

/// The event `stormlife wind` asks for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum WindRequest<'a> {
    /// A hurricane passage: drawn from the hazard, or the recorded storm of this HURDAT2 id.
    Hurricane { storm: Option<&'a str> },
    /// A stationary everyday record.
    Everyday,
}

/// A recorded storm at its closest approach to the site, as the engine's event.
#[derive(Debug, Clone)]
pub struct ReplayedStorm {
    pub event: StormEvent,
    /// "IDA 2021 (AL092021), … km from the site at closest approach".
    pub label: String,
}

/// The resolved plan of one wind event ([module doc](self)).
#[derive(Debug, Clone)]
pub struct WindPlan {
    /// The study's seed, `--seed` applied.
    pub seed: u64,
    pub site: Site,
    pub wind: WindSettings,
    /// `[hurricanes]`: resolved for a hurricane (which needs it), `None` for an everyday record.
    pub hurricanes: Option<HurricaneSettings>,
    /// The recorded storm of `--storm`.
    pub replay: Option<ReplayedStorm>,
    /// The field sections the event used, as the composed study gives them, in TOML
    /// (`[site]`, `[wind]`, and `[hurricanes]` for a hurricane): the output's metadata.
    pub sections_toml: String,
    /// The data files the resolve read, with the digests of their bytes.
    pub data_files: Vec<DataFile>,
}

impl WindPlan {
    /// Load a study (with `--set` overrides) and resolve what `request` needs.
    pub fn load(
        path: &Path,
        sets: &[super::set::Assignment],
        seed: Option<u64>,
        request: WindRequest<'_>,
    ) -> Result<Self, StudyError> {
        let (raw, _) = super::load_raw_with(path, sets)?;
        Self::resolve(&raw, &Ctx::root(path), seed, request)
    }

    /// Resolve `raw` for `request`; `seed` overrides the study's.
    pub fn resolve(
        raw: &RawStudy,
        ctx: &Ctx,
        seed: Option<u64>,
        request: WindRequest<'_>,
    ) -> Result<Self, StudyError> {
        let raw_site = raw
            .site
            .as_ref()
            .ok_or_else(|| fields::missing(ctx, "site"))?;
        let raw_wind = raw
            .wind
            .as_ref()
            .ok_or_else(|| fields::missing(ctx, "wind"))?;
        let site = fields::resolve_site(raw_site, ctx)?;
        // With a [bridge] the wind points are its deck nodes (the model only, not its modes).
        let bridge_deck_x_m = match &raw.bridge {
            Some(b) => super::bridge::resolve_bridge(b, &ctx.at("bridge"))?.deck_x_m(),
            None => None,
        };
        let wind = fields::resolve_wind(raw_wind, &site, bridge_deck_x_m.as_deref(), ctx)?;
        let mut sections_toml = section_toml("site", raw_site) + &section_toml("wind", raw_wind);
        let (hurricanes, replay) = match request {
            WindRequest::Everyday => (None, None),
            WindRequest::Hurricane { storm } => {
                let raw_h = raw
                    .hurricanes
                    .as_ref()
                    .ok_or_else(|| fields::missing(ctx, "hurricanes"))?;
                let h = fields::resolve_hurricanes(raw_h, &site, ctx)?;
                sections_toml += &section_toml("hurricanes", raw_h);
                let replay = storm
                    .map(|id| recorded_storm(id, raw_h, &site, &h, ctx))
                    .transpose()?;
                (Some(h), replay)
            }
        };
        Ok(Self {
            seed: raw.seed(seed),
            site,
            wind,
            hurricanes,
            replay,
            sections_toml,
            data_files: ctx.data_files()?,
        })
    }
}

/// A section of the composed study as TOML under its header, for an output's metadata.
pub fn section_toml<T: serde::Serialize>(name: &str, section: &T) -> String {
    match toml::to_string(section) {
        Ok(s) => format!("[{name}]\n{s}\n"),
        Err(e) => format!("# [{name}] could not be serialised: {e}\n"),
    }
}

/// The recorded storm `id` at its closest approach to the site (`hazard`'s kernel centre,
/// [`crate::sampler::hurdat2_site`]), along its recorded track
/// ([`crate::sampler::recorded_tracks`]). An id
/// not in the record, or a storm whose record does not give its wind and motion there, is bad
/// input naming `--storm`.
fn recorded_storm(
    id: &str,
    raw_h: &fields::RawHurricanes,
    site: &Site,
    h: &HurricaneSettings,
    ctx: &Ctx,
) -> Result<ReplayedStorm, StudyError> {
    use crate::sampler::hurdat2_site::{SiteStormModel, VW2008_RMAX_SIGMA_LN};
    use crate::sampler::site_hazard::{AMBIENT_PRESSURE_HPA, closest_approach};
    let settings = fields::record_settings(Some(raw_h), site, ctx)?;
    let (storms, source) = fields::load_site_record(&settings, ctx)?;
    let invalid = |allowed: String| StudyError::Invalid {
        path: ctx.file.to_path_buf(),
        key: "--storm".into(),
        value: id.to_string(),
        allowed,
    };
    let storm = storms
        .iter()
        .find(|s| s.id.eq_ignore_ascii_case(id.trim()))
        .ok_or_else(|| {
            invalid(format!(
                "a storm identifier of the record ({source}), e.g. AL092021"
            ))
        })?;
    let p = closest_approach(
        storm,
        settings.latitude_deg,
        settings.longitude_deg,
        AMBIENT_PRESSURE_HPA,
    )
    .ok_or_else(|| invalid("a storm with fixes".into()))?;
    let model = SiteStormModel::from_passages(
        &[&p],
        &h.hazard.passage,
        p.distance_m.max(1.0),
        h.hazard.holland_b_range,
        VW2008_RMAX_SIGMA_LN,
    )
    .ok_or_else(|| {
        invalid("a storm whose record gives its wind and motion at closest approach".into())
    })?;
    let mut event = model.historical(0, 0, &h.hazard.passage);
    event.category = p.category.unwrap_or(0);
    let track = crate::sampler::recorded_tracks::recorded_track(
        &model,
        0,
        storm,
        settings.latitude_deg,
        settings.longitude_deg,
        &h.hazard.passage,
    )
    .map_err(|e| {
        invalid(format!(
            "a storm whose recorded track can be followed ({e})"
        ))
    })?;
    let fixes = track.nodes().len();
    event.storm.track = Some(std::sync::Arc::new(track));
    let label = format!(
        "{} {} ({}), {:.1} km from the site at closest approach, along its recorded track \
         ({fixes} fixes){}",
        storm.name,
        storm.year,
        storm.id,
        p.distance_m / 1e3,
        if model.pressure_from_wind > 0 {
            "; no recorded pressure there: Δp from the recorded wind"
        } else {
            ""
        }
    );
    Ok(ReplayedStorm { event, label })
}
