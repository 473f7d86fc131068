//! Study sections of the physics-driven life-cycle study (a study with a `[bridge]`): the
//! everyday damage library `[library]` (METHOD.md §10).

use super::aero::AeroSettings;
use super::bridge::{BridgePlan, LocalPlacement, RawBridge};
use super::check::DataFile;
use super::deck::DeckPlan;
use super::fields::{HurricaneSettings, RoadSettings, Site, WindSettings};
use super::lifecycle::OneOrMany;
use super::vehicles::VehicleSettings;
use super::{Ctx, RawStudy, StudyError};
use crate::fatigue::sn::SnCurve;
use crate::sampler::traffic::TrafficVolume;
use crate::vehicles::Wander;
use serde::Deserialize;

/// `[library]`: how the everyday damage library is built.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawLibrary {
    /// Crossings simulated per condition cell to begin with, a multiple of `weight_strata`
    /// (default 2 per stratum).
    #[serde(default)]
    pub samples_per_cell: Option<u32>,
    /// Strata of each vehicle class's gross weight (default 4; 1: unstratified): sample j of a
    /// cell draws its weight from stratum j mod H, of probability 3/4, 3/16, … (METHOD.md §10).
    #[serde(default)]
    pub weight_strata: Option<u32>,
    /// Relative SE of every judged detail's everyday damage the library is filled to
    /// (default 0.02, issue #16; 0: no filling, the initial samples only).
    #[serde(default)]
    pub target_cov: Option<f64>,
    /// Most samples (crossings and wind records) the filling may reach (default 20,000).
    #[serde(default)]
    pub max_samples: Option<u64>,
    /// Everyday damage of a service life (reference curve, stress factor 1) below which a
    /// detail is not judged by the filling (default 0.01, assumed: 1 % of the mean Miner sum at
    /// failure, a damage whose error cannot move P_f).
    #[serde(default)]
    pub min_damage: Option<f64>,
    /// Speed bins per vehicle class: equal-probability bins of its speed distribution (default 2).
    #[serde(default)]
    pub speed_bins: Option<u32>,
    /// Edges of the everyday wind-speed bins: mean speed normal to the deck at deck height
    /// (m/s), ascending from 0; the last edge must reach the closure speed. Needed with an
    /// everyday climate `[wind.everyday]`; without one the bridge stands in still air.
    #[serde(default)]
    pub wind_bin_edges_mps: Option<Vec<f64>>,
    /// Length of one wind-only record (s, default 600).
    #[serde(default)]
    pub wind_record_s: Option<f64>,
    /// Wind-only records per wind bin (default 4).
    #[serde(default)]
    pub wind_samples: Option<u32>,
    /// Seed of the library's simulations (default: the study's seed, `--seed` included). Give
    /// one so that runs with varying seeds (a nightly job) share one cached library (issue #19).
    #[serde(default)]
    pub seed: Option<u64>,
    /// Add the multiple-presence increment cells (default false; METHOD.md §10.6, issue #16).
    #[serde(default)]
    pub multiple_presence: Option<bool>,
    /// Flow levels of the multiple-presence cells (vehicles per hour per direction), increasing.
    #[serde(default)]
    pub flow_levels_vph: Option<Vec<f64>>,
    /// Counted length of one multiple-presence traffic window (s, default 300).
    #[serde(default)]
    pub presence_window_s: Option<f64>,
    /// Traffic windows per multiple-presence cell (default 4).
    #[serde(default)]
    pub presence_windows: Option<u32>,
}

/// Default `[library] flow_levels_vph`: roughly geometric from a night flow to the peak hour of
/// a four-lane interstate at its capacity (~1,750 vehicles per lane per hour, two lanes per
/// direction; *assumed*).
pub const DEFAULT_FLOW_LEVELS_VPH: [f64; 5] = [250.0, 500.0, 1000.0, 2000.0, 3500.0];

/// The multiple-presence settings of `[library]` (METHOD.md §10.6).
#[derive(Debug, Clone, PartialEq)]
pub struct PresenceSettings {
    pub flow_levels_vph: Vec<f64>,
    pub window_s: f64,
    pub windows: u32,
}

/// The resolved library settings.
#[derive(Debug, Clone, PartialEq)]
pub struct LibrarySettings {
    pub samples_per_cell: u32,
    pub weight_strata: u32,
    /// 0: no adaptive filling.
    pub target_cov: f64,
    pub max_samples: u64,
    pub min_damage: f64,
    pub speed_bins: u32,
    /// Empty when the study has no everyday wind (one calm bin; exposure.rs).
    pub wind_bin_edges_mps: Vec<f64>,
    pub wind_record_s: f64,
    pub wind_samples: u32,
    /// `[library] seed`; None: the run's seed.
    pub seed: Option<u64>,
    /// None: `multiple_presence = false`.
    pub presence: Option<PresenceSettings>,
}

/// What the physics-driven study adds to a plan: the library settings and the scene's inputs,
/// every section resolved and every data file read.
#[derive(Debug, Clone)]
pub struct PhysicsPlan {
    pub library: LibrarySettings,
    pub scene: ScenePlan,
}

/// Run-up and run-out of every vehicle without `[vehicles] approach_m` (m).
pub const DEFAULT_APPROACH_M: f64 = 50.0;

/// The inputs of a scene (`crate::scene::Scene`), resolved from a study with a `[bridge]`:
/// the bridge model (not yet its modes), the local deck details, aerodynamics, site, fields,
/// road, vehicles, traffic and the S-N curve of `[detail]`. Every check that needs no modal
/// analysis is made here, data files included ([`resolve_scene`]); building the scene from it
/// solves the modes and cannot fail on what the user wrote.
#[derive(Debug, Clone)]
pub struct ScenePlan {
    pub name: String,
    /// The seed, with `--seed` applied.
    pub seed: u64,
    pub bridge: BridgePlan,
    /// The local deck details (issue #18); `None` without them.
    pub local: Option<LocalDeckPlan>,
    pub aero: Option<AeroSettings>,
    pub site: Option<Site>,
    pub wind: Option<WindSettings>,
    pub hurricanes: Option<HurricaneSettings>,
    pub road: Option<RoadSettings>,
    pub vehicles: Option<VehicleSettings>,
    pub traffic: Option<TrafficVolume>,
    /// Every `[detail]`'s name and S-N curve, in the study's order (`crossing` judges each
    /// bridge detail by the curve of the `[detail]` of its name).
    pub detail_curves: Vec<(String, SnCurve)>,
    /// Run-up and run-out of every vehicle (m).
    pub approach_m: f64,
    /// Transverse wander of every vehicle: `[vehicles] wander`, or by default EN 1991-2's
    /// when the study has local deck details and none otherwise (METHOD.md §7).
    pub wander: Wander,
    /// The data files the sections read, with the digests of their bytes.
    pub data_files: Vec<DataFile>,
}

/// The study's local deck details (`[[bridge.detail]] local`, issue #18), resolved: the panel of
/// `[bridge.orthotropic_deck]` and, per local detail, its panel detail. A detail whose
/// governing component is not longitudinal (transverse plate bending, shear) does not add the
/// global beam stress, which is longitudinal (METHOD.md §3a).
#[derive(Debug, Clone)]
pub struct LocalDeckPlan {
    pub panel: DeckPlan,
    pub details: Vec<LocalDeckDetail>,
    /// The largest wheel travel per time step: an eighth of the dispersed patch length, the
    /// surfaces' longitudinal spacing (METHOD.md §3a).
    pub max_travel_per_step_m: f64,
}

#[derive(Debug, Clone)]
pub struct LocalDeckDetail {
    pub placement: LocalPlacement,
    /// Index of its `[[bridge.orthotropic_deck.detail]]` in the panel.
    pub panel_detail: usize,
    /// Whether the global (longitudinal) beam stress is added.
    pub with_global: bool,
    /// The `[[bridge.detail]]` name.
    pub name: String,
}

/// Resolve the scene's sections of a study with a `[bridge]`. `library_record_s` is the
/// everyday library's wind record, whose buffer is checked with the fields' (`None` for a
/// scene built without a library, as `crossing` builds it).
pub fn resolve_scene(
    raw: &RawStudy,
    seed: u64,
    library_record_s: Option<f64>,
    ctx: &Ctx,
) -> Result<ScenePlan, StudyError> {
    use super::fields::{self, DeckSize};
    let raw_bridge = raw.bridge.as_ref().ok_or_else(|| {
        ctx.at("bridge")
            .inconsistent("the [bridge] section is needed: the bridge model to simulate")
    })?;
    let bridge = super::bridge::resolve_bridge(raw_bridge, &ctx.at("bridge"))?;
    if bridge.model.details.is_empty() {
        return Err(ctx
            .at("bridge.detail")
            .inconsistent("at least one [[bridge.detail]] is needed: the stresses to compute"));
    }
    let (Some(deck), Some(deck_x_m)) = (bridge.model.deck.as_ref(), bridge.deck_x_m()) else {
        return Err(ctx
            .at("bridge")
            .inconsistent("the bridge model defines no deck line: the road the vehicles cross"));
    };
    let size = DeckSize {
        length_m: deck_x_m.last().copied().unwrap_or(0.0),
        nodes: deck_x_m.len(),
    };
    let width_m = deck.width_m;
    let local = resolve_local(raw_bridge, &bridge, &ctx.at("bridge"))?;
    let aero = raw
        .aero
        .as_ref()
        .map(|a| super::aero::resolve_aero(a, width_m, ctx))
        .transpose()?;
    let site = raw
        .site
        .as_ref()
        .map(|s| fields::resolve_site(s, ctx))
        .transpose()?;
    let need_site = |section: &str| -> Result<&Site, StudyError> {
        site.as_ref().ok_or_else(|| {
            ctx.at("site").inconsistent(format!(
                "the [site] section is needed by [{section}] (deck height, roughness, bridge axis)"
            ))
        })
    };
    let wind = match &raw.wind {
        Some(w) => Some(fields::resolve_wind(
            w,
            need_site("wind")?,
            Some(&deck_x_m),
            ctx,
        )?),
        None => None,
    };
    let hurricanes = match &raw.hurricanes {
        Some(h) => Some(fields::resolve_hurricanes(
            h,
            need_site("hurricanes")?,
            ctx,
        )?),
        None => None,
    };
    if let Some(h) = &hurricanes {
        fields::check_climate_over_life(h, raw.study.service_life_y, ctx)?;
        fields::check_replay_over_life(h, raw.study.service_life_y, ctx)?;
    }
    let road = raw
        .road
        .as_ref()
        .map(|r| fields::resolve_road(r, ctx))
        .transpose()?;
    let vehicles = raw
        .vehicles
        .as_ref()
        .map(|v| super::vehicles::resolve_vehicles(v, Some(width_m), ctx))
        .transpose()?;
    let traffic = raw
        .traffic
        .as_ref()
        .map(|t| super::lifecycle::resolve_traffic(t, &ctx.at("traffic")))
        .transpose()?;
    let detail_curves = match raw.detail.as_ref() {
        None => Vec::new(),
        Some(OneOrMany::One(d)) => vec![(d, ctx.at("detail"))],
        Some(OneOrMany::Many(v)) => v
            .iter()
            .enumerate()
            .map(|(i, d)| (d, ctx.at("detail").index(i)))
            .collect(),
    }
    .into_iter()
    .map(|(d, c)| super::lifecycle::resolve_detail(d, &c).map(|d| (d.name, d.curve)))
    .collect::<Result<Vec<_>, _>>()?;
    let approach_m = vehicles
        .as_ref()
        .map_or(DEFAULT_APPROACH_M, |v| v.approach_m);
    fields::check_buffers(
        size,
        approach_m,
        wind.as_ref(),
        hurricanes.as_ref(),
        road.as_ref(),
        wind.as_ref().and(library_record_s),
        ctx,
    )?;
    let wander = match vehicles.as_ref().and_then(|v| v.wander.clone()) {
        Some(w) => w,
        None if local.is_some() => Wander::en1991_2(),
        None => Wander::default(),
    };
    Ok(ScenePlan {
        name: raw.study.name.clone(),
        seed,
        bridge,
        local,
        aero,
        site,
        wind,
        hurricanes,
        road,
        vehicles,
        traffic,
        detail_curves,
        approach_m,
        wander,
        data_files: ctx.data_files()?,
    })
}

/// The local deck details of `[bridge]` ([`LocalDeckPlan`]), with the checks that need no
/// solve; `ctx` is the context of the `bridge` key.
fn resolve_local(
    raw: &RawBridge,
    bridge: &BridgePlan,
    ctx: &Ctx,
) -> Result<Option<LocalDeckPlan>, StudyError> {
    let Some(raw_deck) = raw
        .orthotropic_deck
        .as_ref()
        .filter(|_| !bridge.locals.is_empty())
    else {
        return Ok(None);
    };
    let panel = super::deck::resolve_deck(raw_deck, &ctx.at("orthotropic_deck"))?;
    // The surfaces must resolve their peaks along the deck, whose width the patch length sets.
    let travel = panel.patch_m.1 / 8.0;
    if let [a, b, ..] = panel.grid_x_m[..]
        && b - a > travel * (1.0 + 1e-9)
    {
        return Err(ctx.at("orthotropic_deck.grid.x_count").invalid(
            panel.grid_x_m.len(),
            format!(
                "local details coupled into crossings need tyre positions at most {:.0} mm apart along the deck (an eighth of the {:.0} mm dispersed patch); these are {:.0} mm apart",
                travel * 1e3,
                panel.patch_m.1 * 1e3,
                (b - a) * 1e3
            ),
        ));
    }
    let mut details = Vec::new();
    for p in &bridge.locals {
        let k = panel
            .details
            .iter()
            .position(|d| d.name == p.local)
            .ok_or_else(|| {
                ctx.at("detail")
                    .index(p.detail)
                    .at("local")
                    .invalid(&p.local, "a [[bridge.orthotropic_deck.detail]] name")
            })?;
        details.push(LocalDeckDetail {
            placement: p.clone(),
            panel_detail: k,
            with_global: panel.details[k].component == crate::structure::shell::Component::Xx,
            name: bridge.model.details[p.detail].name.clone(),
        });
    }
    Ok(Some(LocalDeckPlan {
        panel,
        details,
        max_travel_per_step_m: travel,
    }))
}

pub fn resolve_library(raw: &RawLibrary, ctx: &Ctx) -> Result<LibrarySettings, StudyError> {
    let edges = raw.wind_bin_edges_mps.as_deref().unwrap_or_default();
    if raw.wind_bin_edges_mps.is_some() && edges.len() < 2 {
        return Err(ctx
            .at("wind_bin_edges_mps")
            .inconsistent("at least two edges (one bin) are needed"));
    }
    if edges.first().is_some_and(|&e| e != 0.0) {
        return Err(ctx
            .at("wind_bin_edges_mps")
            .invalid(edges[0], "the first edge must be 0"));
    }
    for (i, w) in edges.windows(2).enumerate() {
        if !(w[1].is_finite() && w[1] > w[0]) {
            return Err(ctx.at("wind_bin_edges_mps").index(i + 1).invalid(
                w[1],
                format!("edges must increase; the previous one is {}", w[0]),
            ));
        }
    }
    let weight_strata = ctx
        .at("weight_strata")
        .within_int(raw.weight_strata.unwrap_or(4), 1, 8)?;
    let samples_per_cell = ctx.at("samples_per_cell").within_int(
        raw.samples_per_cell.unwrap_or(2 * weight_strata),
        1,
        1000,
    )?;
    if samples_per_cell % weight_strata != 0 {
        return Err(ctx.at("samples_per_cell").invalid(
            samples_per_cell,
            format!("a multiple of weight_strata ({weight_strata}): each round draws one crossing per gross-weight stratum"),
        ));
    }
    let wind_samples = ctx
        .at("wind_samples")
        .within_int(raw.wind_samples.unwrap_or(4), 1, 1000)?;
    let target_cov = ctx
        .at("target_cov")
        .within(raw.target_cov.unwrap_or(0.02), 0.0, 1.0)?;
    if target_cov > 0.0 && (samples_per_cell < 2 * weight_strata || wind_samples < 2) {
        return Err(ctx.at("target_cov").inconsistent(format!(
            "filling to target_cov = {target_cov} needs the cells' standard errors: at least 2 crossings per gross-weight stratum (samples_per_cell ≥ {}, is {samples_per_cell}) and wind_samples ≥ 2 (is {wind_samples}); or target_cov = 0 (no filling)",
            2 * weight_strata
        )));
    }
    let max_samples =
        ctx.at("max_samples")
            .within_int(raw.max_samples.unwrap_or(20_000), 1, 10_000_000)?;
    Ok(LibrarySettings {
        samples_per_cell,
        weight_strata,
        target_cov,
        max_samples,
        min_damage: ctx
            .at("min_damage")
            .within(raw.min_damage.unwrap_or(0.01), 0.0, 1e6)?,
        speed_bins: ctx
            .at("speed_bins")
            .within_int(raw.speed_bins.unwrap_or(2), 1, 20)?,
        wind_bin_edges_mps: edges.to_vec(),
        wind_record_s: ctx.at("wind_record_s").within(
            raw.wind_record_s.unwrap_or(600.0),
            10.0,
            7200.0,
        )?,
        wind_samples,
        seed: raw.seed,
        presence: resolve_presence(raw, ctx)?,
    })
}

/// `[library] multiple_presence` and its keys: flow levels positive and increasing, at least
/// 2 windows per cell (a standard error needs 2).
fn resolve_presence(raw: &RawLibrary, ctx: &Ctx) -> Result<Option<PresenceSettings>, StudyError> {
    let levels = raw
        .flow_levels_vph
        .clone()
        .unwrap_or_else(|| DEFAULT_FLOW_LEVELS_VPH.to_vec());
    if levels.is_empty() {
        return Err(ctx
            .at("flow_levels_vph")
            .inconsistent("at least one flow level is needed"));
    }
    for (i, &q) in levels.iter().enumerate() {
        let previous = if i == 0 { 0.0 } else { levels[i - 1] };
        if !(q.is_finite() && q > previous && q <= 20_000.0) {
            return Err(ctx.at("flow_levels_vph").index(i).invalid(
                q,
                format!("levels must be positive and increase, at most 20000 vehicles/h per direction; allowed: above {previous}"),
            ));
        }
    }
    let window_s =
        ctx.at("presence_window_s")
            .within(raw.presence_window_s.unwrap_or(300.0), 30.0, 7200.0)?;
    let windows =
        ctx.at("presence_windows")
            .within_int(raw.presence_windows.unwrap_or(4), 2, 1000)?;
    Ok(raw
        .multiple_presence
        .unwrap_or(false)
        .then_some(PresenceSettings {
            flow_levels_vph: levels,
            window_s,
            windows,
        }))
}
