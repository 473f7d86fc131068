//! The scene: what every simulation on one bridge shares, built once from a study's resolved
//! [`ScenePlan`], and the inputs of one simulation made from a seeded generator.
//!
//! A [`Scene`] holds the plan (site, fields, hurricane hazard, road, vehicle classes and lanes,
//! traffic volume, the S-N curve of `[detail]`), the modal deck (modes and stress modes of the
//! `[bridge]` details) and what is built from them on first use: the deck aerodynamics
//! (`[aero]`; one [`DeckAero`] per wind side, because its stability check is the costly part)
//! and the local deck details' influence surfaces. It is immutable after [`Scene::from_plan`]
//! and `Sync`: rayon workers share it by `&`; each worker owns its workspaces
//! ([`StationaryField::workspace`], [`crate::fields::road::RoadSynthesizer::workspace`]).
//!
//! One idea per file, in the order of a simulation's data flow; each adds its methods to
//! [`Scene`] and draws from the caller's generator (`stormlife::random` streams):
//!
//! * `road.rs`: the road model of a class, the profile grid, one road surface per lane.
//! * `wind.rs`: the stationary wind at the deck nodes with the aerodynamic admittance
//!   ([`StationaryField`], [`WindRecord`]).
//! * `storm.rs`: a hurricane drawn from the hazard, its passage, its wind sides and its
//!   turbulence projected on the modes ([`HurricaneWind`]).
//! * `traffic.rs`: lanes, classes and volume; the arrivals of a traffic window or of a storm
//!   under its traffic rules, and the vehicle runs they drive.
//! * `solve.rs`: the coupled solve of a window, and of a storm with its traffic
//!   ([`HurricaneReport`]).
//! * `local.rs`: the local deck details' influence surfaces, the deck panel solved on first use
//!   ([`LocalReport`]).
//! * `describe.rs`: the resolved scene as text for `check`.
//! * [`crossing`]: what only the `crossing` command needs: one vehicle, a traffic window or a
//!   storm made ready to solve, and the stress, deck and vehicle histories watched step by
//!   step and summarised.
//!
//! Units SI; stresses in MPa; speeds at deck height.

pub mod crossing;
mod describe;
mod local;
mod road;
mod solve;
mod storm;
mod traffic;
mod wind;
pub mod wind_event;

pub use self::local::{
    EDGE_RATIO_WARN, LocalDetailReport, LocalReport, PanelCache, PanelSource, PanelSurfaces,
    load_panel, panel_key, solve_panel, store_panel,
};
pub use self::solve::HurricaneReport;
pub use self::storm::{HurricaneWind, SideSpan, side_spans, storm_side};
pub use self::wind::{StationaryField, StationaryWorkspace, WindRecord};

use crate::aero::WindSide;
use crate::dynamics::{DeckAero, LocalStress};
use crate::error::{Error, Result};
use crate::structure::{ModalDeck, analyse};
use crate::study::Ctx;
use crate::study::fields::missing;
use crate::study::physics::{ScenePlan, resolve_scene};
use crate::vehicles::Vehicle;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;
use std::time::{Duration, Instant};

/// Run-up and run-out (m) when the study has no `[vehicles]` (the section's default).
pub use crate::study::physics::DEFAULT_APPROACH_M;

/// Everything the simulations on one bridge share.
pub struct Scene {
    /// The study file and its text (for output metadata).
    pub path: PathBuf,
    pub text: String,
    /// The resolved sections the scene was built from: site, fields, road, vehicles, traffic,
    /// the S-N curve of `[detail]`, the wander and the data files read.
    pub plan: ScenePlan,
    /// Modes at the deck nodes and stress modes of the `[bridge]` details.
    pub deck: ModalDeck,
    /// Wall time of the modal analysis.
    pub modal_time: Duration,
    /// The class models (index = class), for [`crate::dynamics::window_vehicles`].
    models: Vec<Vehicle>,
    /// DeckAero per wind side (towards +y, towards −y), built on first use.
    deck_aero: [OnceLock<DeckAero>; 2],
    /// Their influence surfaces of the plan's local deck details (issue #18) and what building
    /// them took, from the deck panel solved on first use ([`Scene::local`]): a run that reads
    /// its everyday library from the cache never needs them (storms are wind-only passages),
    /// and skips the panel's seconds and memory.
    local: OnceLock<(LocalStress, Option<LocalReport>)>,
    /// Serialises the first build (rayon workers of the library would otherwise each solve
    /// the panel at once).
    local_build: std::sync::Mutex<()>,
    /// The cache folder of the deck panel's surfaces, if any ([`Scene::use_panel_cache`]).
    panel_cache: OnceLock<local::PanelCache>,
}

impl std::fmt::Debug for Scene {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Scene")
            .field("name", &self.plan.name)
            .field("modes", &self.deck.modes())
            .field("nodes", &self.deck.nodes())
            .field("details", &self.deck.detail_names)
            .finish_non_exhaustive()
    }
}

impl Scene {
    /// Load a study file and build its scene; `seed` overrides the study's.
    pub fn load(path: &Path, seed: Option<u64>) -> Result<Self> {
        Self::load_with(path, seed, &[])
    }

    /// [`Self::load`] with `--set` overrides of the study's keys.
    pub fn load_with(
        path: &Path,
        seed: Option<u64>,
        sets: &[crate::study::set::Assignment],
    ) -> Result<Self> {
        let (raw, text) = crate::study::load_raw_with(path, sets)?;
        let plan = resolve_scene(&raw, raw.seed(seed), None, &Ctx::root(path))?;
        Self::from_plan(&plan, path, text)
    }

    /// Build the scene of a resolved study: the modal analysis of its bridge, and the local
    /// deck details placed on the modal deck (their panel is solved on first use,
    /// [`Self::local`]). `path` and `text` are the study file's, for output metadata.
    pub fn from_plan(plan: &ScenePlan, path: &Path, text: String) -> Result<Self> {
        let started = Instant::now();
        let analysis = analyse(&plan.bridge.model, &plan.bridge.options)?;
        let mut deck = analysis.modal_deck(&plan.bridge.model)?;
        let modal_time = started.elapsed();
        // A local detail whose component is not longitudinal carries the local term alone.
        let m = deck.modes();
        for d in plan.local.iter().flat_map(|l| &l.details) {
            if !d.with_global {
                let row = d.placement.detail;
                deck.stress_mpa[row * m..(row + 1) * m].fill(0.0);
            }
        }
        let models = plan
            .vehicles
            .as_ref()
            .map(|v| v.classes.iter().map(|c| c.vehicle.clone()).collect())
            .unwrap_or_default();
        Ok(Self {
            path: path.to_path_buf(),
            text,
            deck,
            modal_time,
            models,
            deck_aero: [OnceLock::new(), OnceLock::new()],
            local: match plan.local {
                Some(_) => OnceLock::new(),
                None => OnceLock::from((LocalStress::default(), None)),
            },
            local_build: std::sync::Mutex::new(()),
            panel_cache: OnceLock::new(),
            plan: plan.clone(),
        })
    }

    fn ctx(&self) -> Ctx<'_> {
        Ctx::root(&self.path)
    }

    /// A section the call needs is absent (bad input, exit status 2).
    pub fn missing(&self, section: &str) -> Error {
        missing(&self.ctx(), section).into()
    }

    /// The deck's aerodynamics for wind blowing towards `side`, built on first use (the
    /// stability check over 0 … `[aero] stability_check_mps` is the costly part) and kept.
    pub fn deck_aero(&self, side: WindSide) -> Result<&DeckAero> {
        let cell = &self.deck_aero[match side {
            WindSide::TowardPositiveY => 0,
            WindSide::TowardNegativeY => 1,
        }];
        if let Some(a) = cell.get() {
            return Ok(a);
        }
        let settings = self
            .plan
            .aero
            .as_ref()
            .ok_or_else(|| self.missing("aero"))?;
        let built = DeckAero::new(
            &self.deck,
            settings.section,
            side,
            settings.derivatives.clone().map(|d| (d, settings.coupling)),
            settings.stability_check_mps,
        )?;
        // Another thread may have built it meanwhile: either copy is the same.
        let _ = cell.set(built);
        cell.get()
            .ok_or_else(|| Error::Usage("deck aerodynamics could not be stored".into()))
    }
}
