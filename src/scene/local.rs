//! The local deck details (issue #18): the orthotropic deck panel meshed and factorised once,
//! and one influence surface per local detail placed at its deck station and transverse
//! position. Built on first use ([`Scene::local`]): a run that reads its everyday library from
//! the cache never needs them (storms are wind-only passages), and skips the panel's seconds and
//! memory.
//!
//! **Cache** (issue #18): a run with a cache folder (`run --library-cache`, the libraries'
//! folder) reads the surfaces from `deckpanel-<key>.postcard.zst` there instead of solving the
//! panel, and stores them after solving ([`PanelCache`]). The key is xxHash64 of [`FORMAT`],
//! the crate version and the `Debug` text of the panel's resolved inputs (its spec, the detail
//! requests, the tyre-position grid and the dispersed patch: everything the solve reads); the
//! file holds the key, a label (the study's name; seed 0, as the solve draws nothing), the
//! grid, the stress per newton of every detail, the panel point of every detail and the
//! solve's [`RunReport`], in postcard's binary form (f64 as its 8 bytes: surfaces read back are
//! the bits solved) compressed with zstd, written atomically
//! ([`crate::pipeline::library_cache::write_entry`]). A file that does not read, or whose key
//! or shape does not match, is ignored, solved anew and replaced (the report says why).

use super::Scene;
use crate::dynamics::{EdgeRatios, LocalStress, LocalSurface};
use crate::error::{Error, Result};
use crate::pipeline::library_cache::{self, Kind, Label};
use crate::structure::shell::surfaces::RunReport;
use crate::study::physics::LocalDeckPlan;
use std::path::{Path, PathBuf};

/// Bumped whenever the stored surfaces' meaning or format changes, or the solve that produces
/// them does within one crate version.
const FORMAT: u32 = 1;

/// How the deck panel uses the cache folder ([`Scene::use_panel_cache`]).
#[derive(Debug, Clone)]
pub struct PanelCache {
    pub dir: PathBuf,
    /// Read the surfaces and never solve the panel: missing surfaces are an error (`run
    /// --library-read-only`).
    pub read_only: bool,
    /// The study's name (the file's label for `stormlife cache list`).
    pub study: String,
}

/// Where the surfaces of [`LocalReport`] came from.
#[derive(Debug, Clone)]
pub enum PanelSource {
    /// Solved now, without a cache.
    Solved,
    /// Read from this cache file.
    Read(PathBuf),
    /// Solved now (after `why`, when a file was there but unusable) and stored in the cache:
    /// the file, or why it could not be written.
    Stored {
        why: Option<String>,
        stored: std::result::Result<PathBuf, String>,
    },
}

/// A deck panel's surfaces as the cache stores them.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PanelSurfaces {
    pub grid_x_m: Vec<f64>,
    pub grid_y_m: Vec<f64>,
    /// `stress_pa_per_n[request][ix + iy · grid_x_m.len()]` (Pa per N).
    pub stress_pa_per_n: Vec<Vec<f64>>,
    /// Per request, the panel point wheels see it at
    /// ([`crate::structure::shell::surfaces::Surfaces::panel_point`]).
    pub panel_points: Vec<(f64, f64)>,
    pub report: RunReport,
}

#[derive(serde::Serialize)]
struct StoredRef<'a> {
    key: &'a str,
    label: &'a Label,
    surfaces: &'a PanelSurfaces,
}

#[derive(serde::Deserialize)]
struct Stored {
    key: String,
    _label: Label,
    surfaces: PanelSurfaces,
}

/// The cache key of a deck panel's surfaces (module doc).
pub fn panel_key(plan: &LocalDeckPlan) -> String {
    let p = &plan.panel;
    library_cache::digest_of(&serde_json::json!({
        "format": FORMAT,
        "crate": env!("CARGO_PKG_VERSION"),
        "panel": format!("{:?}", (&p.spec, &p.requests(), &p.grid_x_m, &p.grid_y_m, p.patch_m)),
    }))
}

/// Solve the panel of `plan`: its surfaces as the cache stores them.
pub fn solve_panel(plan: &LocalDeckPlan, step: &dyn Fn()) -> Result<PanelSurfaces> {
    let panel = &plan.panel;
    let s = crate::structure::shell::surfaces::deck_surfaces_with(
        &panel.spec,
        &panel.requests(),
        &panel.grid_x_m,
        &panel.grid_y_m,
        panel.patch_m,
        step,
    )
    .map_err(|e| Error::Usage(format!("the deck panel could not be solved: {e}")))?;
    let panel_points = panel.details.iter().map(|d| s.panel_point(&d.at)).collect();
    Ok(PanelSurfaces {
        grid_x_m: s.grid_x_m,
        grid_y_m: s.grid_y_m,
        stress_pa_per_n: s.stress_pa_per_n,
        panel_points,
        report: s.report,
    })
}

/// The cached surfaces of `key` in `dir` for `plan`: None if there is no file, an error (why)
/// if the file is unusable (unreadable, another key, or a shape other than the plan's).
pub fn load_panel(
    dir: &Path,
    key: &str,
    plan: &LocalDeckPlan,
) -> std::result::Result<Option<PanelSurfaces>, String> {
    let p = library_cache::path_of(dir, Kind::DeckPanel, key);
    let Some(bytes) = library_cache::read_entry(&p)? else {
        return Ok(None);
    };
    let s = postcard::from_bytes::<Stored>(&bytes).map_err(|e| format!("{}: {e}", p.display()))?;
    let panel = &plan.panel;
    let n = panel.grid_x_m.len() * panel.grid_y_m.len();
    let same = |a: &[f64], b: &[f64]| {
        a.len() == b.len() && a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits())
    };
    let f = &s.surfaces;
    if s.key != key {
        return Err(format!(
            "{}: it holds deck panel {}, not {key}",
            p.display(),
            s.key
        ));
    }
    if !same(&f.grid_x_m, &panel.grid_x_m)
        || !same(&f.grid_y_m, &panel.grid_y_m)
        || f.stress_pa_per_n.len() != panel.details.len()
        || f.panel_points.len() != panel.details.len()
        || f.stress_pa_per_n.iter().any(|v| v.len() != n)
    {
        return Err(format!(
            "{}: its surfaces do not fit the panel's grid and details",
            p.display()
        ));
    }
    library_cache::touch(&p);
    Ok(Some(s.surfaces))
}

/// Store `surfaces` under `key` in `dir` (created if needed), atomically.
pub fn store_panel(
    dir: &Path,
    key: &str,
    surfaces: &PanelSurfaces,
    study: &str,
) -> std::result::Result<PathBuf, crate::output::OutputError> {
    library_cache::write_entry(
        &library_cache::path_of(dir, Kind::DeckPanel, key),
        &StoredRef {
            key,
            label: &Label {
                study: study.to_string(),
                seed: 0,
            },
            surfaces,
        },
    )
}

static EMPTY_LOCAL: LocalStress = LocalStress {
    surfaces: Vec::new(),
    max_travel_per_step_m: 0.0,
};

/// The deck-panel run behind [`Scene::local`].
#[derive(Debug, Clone)]
pub struct LocalReport {
    /// The solve's sizes and timings (those of the solve that stored them, for surfaces read
    /// from the cache).
    pub panel: RunReport,
    /// Where the surfaces came from.
    pub source: PanelSource,
    /// Wall time of building them: the solve, or reading the cache file (s).
    pub seconds: f64,
    /// Per local detail: name, panel detail it reads, whether the global stress is added,
    /// peak |I| (MPa/kN) and the edge ratios of its surface ([`LocalSurface::edge_ratios`]).
    pub details: Vec<LocalDetailReport>,
}

#[derive(Debug, Clone)]
pub struct LocalDetailReport {
    pub name: String,
    pub local: String,
    pub with_global: bool,
    pub peak_mpa_per_kn: f64,
    pub edge: EdgeRatios,
}

impl LocalDetailReport {
    /// The larger of the two edge ratios ([`LocalSurface::edge_ratio`]).
    pub fn edge_ratio(&self) -> f64 {
        self.edge.ends.max(self.edge.sides)
    }

    /// A warning when the surface is truncated at more than [`EDGE_RATIO_WARN`] of its peak,
    /// naming the detail, the ratio, the edge and the keys that widen the panel there.
    pub fn edge_warning(&self) -> Option<String> {
        let mut edges = Vec::new();
        if self.edge.ends > EDGE_RATIO_WARN {
            edges.push(format!(
                "{:.1} % of its peak at its ends along the deck (more bays: bridge.orthotropic_deck.floor_beam.bays, with grid.x_count to keep the spacing)",
                100.0 * self.edge.ends
            ));
        }
        if self.edge.sides > EDGE_RATIO_WARN {
            edges.push(format!(
                "{:.1} % of its peak at its sides across the deck (a wider panel: bridge.orthotropic_deck.width_m, with grid.y_count)",
                100.0 * self.edge.sides
            ));
        }
        (!edges.is_empty()).then(|| {
            format!(
                "warning: the influence surface of local detail {} (panel detail {}) is cut off by the zero beyond its grid: {}; wheels beyond the panel are not felt (METHOD.md section 3a)",
                self.name,
                self.local,
                edges.join(" and ")
            )
        })
    }
}

/// Edge ratio ([`LocalSurface::edge_ratios`]) above which a local detail's surface is
/// reported as truncated: 1 % of its peak (*assumed*: the level below which the zero beyond the
/// grid is taken as negligible; METHOD.md §3a gives the default study's panel-extent table, in
/// which the HS20 wheel-line range moves by at most 1 % while the edge ratio goes from 5.7 % to
/// 1.3 %).
pub const EDGE_RATIO_WARN: f64 = 0.01;

/// The panel's surfaces: read from the cache, or solved (and stored when a cache is in use).
fn panel_surfaces(
    plan: &LocalDeckPlan,
    cache: Option<&PanelCache>,
    step: &dyn Fn(),
) -> Result<(PanelSurfaces, PanelSource)> {
    let Some(c) = cache else {
        return Ok((solve_panel(plan, step)?, PanelSource::Solved));
    };
    let key = panel_key(plan);
    let path = library_cache::path_of(&c.dir, Kind::DeckPanel, &key);
    let why = match load_panel(&c.dir, &key, plan) {
        Ok(Some(s)) => return Ok((s, PanelSource::Read(path))),
        Ok(None) => None,
        Err(why) => Some(why),
    };
    if c.read_only {
        return Err(Error::Usage(format!(
            "--library-read-only: the deck panel's influence surfaces of this study are not in the cache ({}); build them first with `stormlife run STUDY --library-only --library-cache DIR`",
            why.unwrap_or_else(|| format!("{} does not exist", path.display()))
        )));
    }
    let surfaces = solve_panel(plan, step)?;
    let stored = store_panel(&c.dir, &key, &surfaces, &c.study).map_err(|e| e.to_string());
    Ok((surfaces, PanelSource::Stored { why, stored }))
}

/// Solve (or read) the deck panel once and place a surface per local detail at its station
/// and transverse position.
/// `step` is called after each of the panel's phases when it is solved
/// ([`crate::structure::shell::surfaces::DECK_SURFACE_STEPS`]).
fn build_local(
    plan: &LocalDeckPlan,
    cache: Option<&PanelCache>,
    step: &dyn Fn(),
) -> Result<(LocalStress, Option<LocalReport>)> {
    let started = std::time::Instant::now();
    let (surfaces, source) = panel_surfaces(plan, cache, step)?;
    let mut out = LocalStress {
        surfaces: Vec::new(),
        max_travel_per_step_m: plan.max_travel_per_step_m,
    };
    let mut details = Vec::new();
    for d in &plan.details {
        let (p, k, with_global, name) = (&d.placement, &d.panel_detail, &d.with_global, &d.name);
        let (panel_x_m, panel_y_m) = surfaces.panel_points[*k];
        let surface = LocalSurface {
            detail: p.detail,
            station_m: p.station_m,
            y_m: p.y_m,
            panel_x_m,
            panel_y_m,
            grid_x_m: surfaces.grid_x_m.clone(),
            grid_y_m: surfaces.grid_y_m.clone(),
            mpa_per_n: surfaces.stress_pa_per_n[*k]
                .iter()
                .map(|v| v * 1e-6)
                .collect(),
        };
        details.push(LocalDetailReport {
            name: name.clone(),
            local: p.local.clone(),
            with_global: *with_global,
            peak_mpa_per_kn: surface
                .mpa_per_n
                .iter()
                .fold(0.0_f64, |a, v| a.max(v.abs()))
                * 1e3,
            edge: surface.edge_ratios(),
        });
        out.surfaces.push(surface);
    }
    Ok((
        out,
        Some(LocalReport {
            panel: surfaces.report,
            source,
            seconds: started.elapsed().as_secs_f64(),
            details,
        }),
    ))
}

impl Scene {
    /// Whether the study has local deck details.
    pub fn has_local(&self) -> bool {
        self.plan.local.is_some()
    }

    /// The local deck details' influence surfaces (empty without local details), the deck
    /// panel solved on the first call.
    pub fn local(&self) -> Result<&LocalStress> {
        self.local_with(&|| {})
    }

    /// Whether the deck panel is still to be solved (the study has local details and no call
    /// of [`Self::local`] has solved it yet).
    pub fn local_pending(&self) -> bool {
        self.local.get().is_none()
    }

    /// [`Self::local`], calling `step` after each phase of the panel's solve if this call
    /// solves it (a progress bar over
    /// [`crate::structure::shell::surfaces::DECK_SURFACE_STEPS`] phases).
    pub fn local_with(&self, step: &dyn Fn()) -> Result<&LocalStress> {
        if let Some((l, _)) = self.local.get() {
            return Ok(l);
        }
        let _guard = self
            .local_build
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner);
        if self.local.get().is_none()
            && let Some(plan) = &self.plan.local
        {
            let _ = self
                .local
                .set(build_local(plan, self.panel_cache.get(), step)?);
        }
        Ok(self.local.get().map_or(&EMPTY_LOCAL, |(l, _)| l))
    }

    /// Read the deck panel's surfaces from the cache folder of `cache`, and store them there
    /// after solving ([`PanelCache`]). Only a call before the panel is first used counts;
    /// later ones are ignored.
    pub fn use_panel_cache(&self, cache: PanelCache) {
        let _ = self.panel_cache.set(cache);
    }

    /// What building the surfaces took, once [`Self::local`] has built them.
    pub fn local_report(&self) -> Option<&LocalReport> {
        self.local.get().and_then(|(_, r)| r.as_ref())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A small panel of `studies/deck-panel.toml` (1.8 m, 3 ribs, one 2 m bay, coarse mesh
    /// and grid; its three details: plate, plate, rib wall) for a solve of a fraction of a
    /// second.
    fn small_plan() -> LocalDeckPlan {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("studies/deck-panel.toml");
        let sets: Vec<crate::study::set::Assignment> = [
            "bridge.orthotropic_deck.width_m=1.8",
            "bridge.orthotropic_deck.element_m=0.1",
            "bridge.orthotropic_deck.floor_beam.bays=1",
            "bridge.orthotropic_deck.floor_beam.spacing_m=2.0",
            "bridge.orthotropic_deck.grid.x_count=9",
            "bridge.orthotropic_deck.grid.y_count=9",
            "bridge.orthotropic_deck.detail.0.rib=1",
            "bridge.orthotropic_deck.detail.0.x_m=1.0",
            "bridge.orthotropic_deck.detail.1.rib=1",
            "bridge.orthotropic_deck.detail.1.floor_beam=0",
            "bridge.orthotropic_deck.detail.2.x_m=1.0",
            "bridge.orthotropic_deck.detail.2.y_m=0.9",
        ]
        .iter()
        .map(|s| s.parse().unwrap())
        .collect();
        let (panel, _) = crate::study::deck::load_deck(&path, &sets).unwrap();
        LocalDeckPlan {
            panel,
            details: Vec::new(),
            max_travel_per_step_m: 0.05,
        }
    }

    /// A read-only cache never solves the panel: without its file the surfaces are an error
    /// naming the flag, the file and the command that builds them, and the panel stays to be
    /// built (`run --library-read-only`).
    #[test]
    fn a_read_only_cache_without_the_surfaces_refuses_to_solve() {
        let dir = std::env::temp_dir().join(format!("stormlife-panel-ro-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let study = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("studies/luling.toml");
        let scene = Scene::load(&study, None).unwrap();
        assert!(scene.has_local());
        scene.use_panel_cache(PanelCache {
            dir: dir.clone(),
            read_only: true,
            study: "luling".into(),
        });
        let solved = std::cell::Cell::new(0);
        let e = scene
            .local_with(&|| solved.set(solved.get() + 1))
            .unwrap_err()
            .to_string();
        assert_eq!(solved.get(), 0, "no phase of the panel's solve ran");
        assert!(scene.local_pending());
        assert!(
            e.contains("--library-read-only")
                && e.contains("deckpanel-")
                && e.contains("--library-only"),
            "{e}"
        );
        assert!(!dir.exists(), "a read-only use made the cache folder");
    }

    /// Surfaces stored in the cache read back bit for bit (every f64 of the grid, the
    /// stresses and the panel points, the report's sizes and durations); the file is listed as
    /// a deck panel with the study's label; another key, a truncated file or a grid that is not
    /// the plan's are unusable; a missing file is a miss.
    #[test]
    fn stored_surfaces_read_back_bit_for_bit() {
        let dir = std::env::temp_dir().join(format!("stormlife-panel-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let plan = small_plan();
        let key = panel_key(&plan);
        assert_eq!(load_panel(&dir, &key, &plan), Ok(None));
        let solved = solve_panel(&plan, &|| {}).unwrap();
        assert_eq!(solved.stress_pa_per_n.len(), 3);
        assert!(solved.stress_pa_per_n.iter().all(|v| v.len() == 9 * 9));
        assert!(solved.stress_pa_per_n.iter().flatten().any(|v| *v != 0.0));
        let p = store_panel(&dir, &key, &solved, "small").unwrap();
        let back = load_panel(&dir, &key, &plan).unwrap().unwrap();
        let bits = |s: &PanelSurfaces| -> Vec<u64> {
            s.grid_x_m
                .iter()
                .chain(&s.grid_y_m)
                .chain(s.stress_pa_per_n.iter().flatten())
                .chain(s.panel_points.iter().flat_map(|(x, y)| [x, y]))
                .map(|v| v.to_bits())
                .collect()
        };
        assert_eq!(bits(&back), bits(&solved));
        assert_eq!(back.report, solved.report);
        assert_eq!(back, solved);
        let listed = library_cache::entries(&dir, true).unwrap();
        assert_eq!(listed.len(), 1);
        assert_eq!(listed[0].kind, Kind::DeckPanel);
        assert_eq!(listed[0].key, key);
        assert_eq!(
            listed[0].label.as_ref().map(|l| l.study.as_str()),
            Some("small")
        );
        // Another key's file under this name; a plan whose grid differs; a truncated file.
        std::fs::copy(&p, library_cache::path_of(&dir, Kind::DeckPanel, "other")).unwrap();
        assert!(load_panel(&dir, "other", &plan).is_err());
        let mut moved = plan.clone();
        moved.panel.grid_x_m[0] += 1e-3;
        assert!(load_panel(&dir, &key, &moved).is_err());
        assert_ne!(panel_key(&moved), key);
        let bytes = std::fs::read(&p).unwrap();
        std::fs::write(&p, &bytes[..bytes.len() / 2]).unwrap();
        assert!(load_panel(&dir, &key, &plan).is_err());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
