//! Plan → blocks of realisations → rayon over realisations → ordered reduction → output.
//!
//! The one module that knows the whole chain (STYLE.md). A study kind implements
//! [`runner::RealisationModel`]: its realisations are pure functions of (plan, index), drawn from
//! their own streams. The runner owns the loop: blocks of realisations in parallel (rayon),
//! estimator sums added in realisation order, rows streamed to Parquet block by block, so memory
//! does not grow with the number of realisations and results are bit-identical for any thread
//! count. Finished blocks are kept on disk (`blocks`), so an interrupted run resumes, shards of
//! a run are computed apart, and `merge` assembles them (`assemble`) into the same bytes.

pub mod damage_library;
pub mod executor;
pub mod kinds;

// The modules under their short names, for callers (`stormlife::pipeline::library_cache`) and
// for the modules of one group that use another's (`super::blocks` in the damage library).
pub use self::damage_library::{conditions, exposure, library, library_cache, presence};
pub use self::executor::{annual_summary, blocks, runner};
use self::executor::{assemble, tables};
pub use self::kinds::{hand_check, physics, scene_sim};
use self::kinds::{measured, physics_tables};

pub use self::annual_summary::{ANNUAL_SUMMARY_FILE, AnnualOutput};
pub use self::assemble::merge;
pub use self::blocks::{Layout, RunFolderError, Shard};
pub use self::runner::{
    Orchestration, Progress, RunOptions, RunOutcome, RunSummary, ShardSummary, Silent,
};
pub use self::tables::{ANNUAL_FILE, REALISATIONS_FILE, RELIABILITY_FILE};

use crate::Result;
use crate::output::FileMeta;
use crate::study::Plan;
use crate::study::plan::StudyKind;
use std::path::{Path, PathBuf};

/// Realisations per block: the unit of parallel work, of output batches and of progress.
pub const BLOCK_SIZE: u64 = 2048;

/// File metadata shared by every output of a run. Each data file the plan read is an entry
/// `data_file:<name>` holding the digest of its bytes, so a run's identity (and with it
/// `--resume` and `merge`) sees an edited data file and names it.
pub fn file_meta(plan: &Plan) -> FileMeta {
    with_data_files(file_meta_of_plan(plan), &plan.data_files)
}

/// `meta` with an entry per data file.
fn with_data_files(meta: FileMeta, files: &[crate::study::check::DataFile]) -> FileMeta {
    files
        .iter()
        .fold(meta, |m, f| m.with(&f.meta_key(), f.digest.clone()))
}

fn file_meta_of_plan(plan: &Plan) -> FileMeta {
    let meta = match &plan.kind {
        StudyKind::Physics(p) => match p
            .scene
            .hurricanes
            .as_ref()
            .and_then(|h| h.hazard.climate.as_ref())
        {
            // Only with a climate scenario, so files of studies without one are unchanged.
            Some(c) => FileMeta::default().with("hurricane_climate", c.describe()),
            None => FileMeta::default(),
        },
        StudyKind::Measured(_) => FileMeta::default(),
    };
    meta.with("seed", plan.seed.to_string())
        .with("realisations", plan.realisations.to_string())
        .with("service_life_y", plan.service_life_y.to_string())
        .with("life_horizon_y", plan.life_horizon_y.to_string())
        .with("target_beta", plan.target_beta.to_string())
        .with("reliability_years", plan.reliability_years.to_string())
        .with("study", plan.text.clone())
        .with("study_resolved", plan.describe())
        .with("study_path", plan.path.display().to_string())
        // Every resolved value (data files included), exactly: names the inputs of a run.
        .with(
            "study_digest",
            blocks::digest(format!("{plan:?}").as_bytes()),
        )
}

/// Run a plan: every realisation, the estimators, and the Parquet files in `options.out_dir`.
pub fn run(plan: &Plan, options: &RunOptions, progress: &dyn Progress) -> Result<RunSummary> {
    match &plan.kind {
        StudyKind::Measured(spectra) => {
            let model = measured::MeasuredModel::new(plan, spectra);
            runner::run_model(
                &model,
                plan.realisations,
                &file_meta(plan),
                options,
                progress,
            )
            // The measured plan is checked whole by its resolve.
            .map_err(crate::Error::after_resolve)
        }
        StudyKind::Physics(p) => match physics_run(plan, p, options, None, progress)? {
            RunOutcome::Complete(summary) => Ok(summary),
            RunOutcome::AlreadyComplete { .. } => Err(crate::Error::Usage(
                "the output folder already holds complete results".into(),
            )),
            other => Err(crate::Error::Realisation(format!(
                "unexpected run outcome {other:?}"
            ))),
        },
    }
}

/// Run a plan as `orchestration` says: resume a run, compute one shard, or the whole run.
pub fn run_with(
    plan: &Plan,
    options: &RunOptions,
    orchestration: &Orchestration,
    progress: &dyn Progress,
) -> Result<RunOutcome> {
    match &plan.kind {
        StudyKind::Measured(_) if options.library_use == library_cache::LibraryUse::BuildOnly => {
            Err(crate::Error::Usage(format!(
                "--library-only: {} is a measured-spectrum study, which has no everyday damage library; run it directly",
                plan.name
            )))
        }
        StudyKind::Measured(spectra) => {
            let model = measured::MeasuredModel::new(plan, spectra);
            runner::run_model_with(
                &model,
                plan.realisations,
                &file_meta(plan),
                options,
                orchestration,
                progress,
            )
            // The measured plan is checked whole by its resolve.
            .map_err(crate::Error::after_resolve)
        }
        StudyKind::Physics(p) => physics_run(plan, p, options, Some(orchestration), progress),
    }
}

/// Realisations per block of a physics-driven study: a block is about a minute of work on a
/// small machine (2.6 s per realisation of the default study on 2 cores), so an interrupted
/// run loses little and a stop rule is judged often; large enough that the uneven cost of
/// realisations (storms) balances over the threads within a block.
pub const PHYSICS_BLOCK_SIZE: u64 = 64;

/// The default block size of a plan's study kind.
pub fn default_block_size(plan: &Plan) -> u64 {
    match plan.kind {
        StudyKind::Measured(_) => BLOCK_SIZE,
        StudyKind::Physics(_) => PHYSICS_BLOCK_SIZE,
    }
}

/// The blocks of a plan's run.
pub fn layout(plan: &Plan, block_size: u64) -> Result<Layout> {
    Ok(Layout::new(plan.realisations, block_size)?)
}

/// What a physics run builds from its plan before it simulates anything: the scene (bridge
/// model and modes, aerodynamics, fields, road, vehicles), the storm traffic thresholds, the
/// plan's details on the modal deck and the everyday library's layout. Every input the user
/// wrote is read and checked on the way here, so `check` and `run --dry-run` build it too
/// ([`validate`]) and a run that passes them cannot fail later on bad input.
pub struct PhysicsSetup {
    pub scene: crate::scene::Scene,
    /// The open / restricted / closed wind thresholds ([hurricanes], or METHOD.md §6's).
    pub thresholds: crate::fields::hurricane::TrafficThresholds,
    /// Index on the modal deck of each of the plan's details.
    pub order: Vec<usize>,
    pub layout: library::Layout,
    /// Road level of each year of the service life.
    pub road_by_year: Vec<usize>,
}

impl PhysicsSetup {
    /// Build the scene and the library layout of a physics plan.
    pub fn new(plan: &Plan, physics: &crate::study::physics::PhysicsPlan) -> Result<Self> {
        let scene = crate::scene::Scene::from_plan(&physics.scene, &plan.path, plan.text.clone())?;
        // Without [hurricanes] there are no storms, and the everyday traffic rules take the
        // METHOD.md §6 thresholds.
        let thresholds = scene
            .plan
            .hurricanes
            .as_ref()
            .map_or_else(Default::default, |h| h.thresholds);
        let order = plan
            .details
            .iter()
            .map(|d| {
                scene
                    .deck
                    .detail_names
                    .iter()
                    .position(|n| *n == d.name)
                    .ok_or_else(|| {
                        crate::Error::Usage(format!(
                            "detail `{}` is not a [[bridge.detail]] of the scene",
                            d.name
                        ))
                    })
            })
            .collect::<Result<Vec<_>>>()?;
        let (layout, road_by_year) = exposure::layout(
            &scene,
            &physics.library,
            thresholds,
            plan.service_life_y,
            plan.details.len(),
        )?;
        stability(plan, &scene, &layout)?;
        Ok(Self {
            scene,
            thresholds,
            order,
            layout,
            road_by_year,
        })
    }

    /// The key of the plan's everyday library in the cache (module `library_cache`): the
    /// resolved inputs the library depends on, its seed, the service life, the details and the
    /// sha256 of every data file the resolve read; with the adaptive filling, what its counts depend on
    /// ([`Self::fill_exposure`] and the details' reference curves).
    pub fn library_key(&self, plan: &Plan, physics: &crate::study::physics::PhysicsPlan) -> String {
        let names: Vec<String> = plan.details.iter().map(|d| d.name.clone()).collect();
        let fill = if physics.library.target_cov > 0.0 {
            let (by_road, hours) = self.fill_exposure(plan);
            let curves: Vec<String> = plan
                .details
                .iter()
                .map(|d| format!("{:?}", d.curve))
                .collect();
            serde_json::json!({ "crossings_by_road": by_road, "wind_hours": hours, "curves": curves })
        } else {
            serde_json::Value::Null
        };
        library_cache::key(&library_cache::KeyInputs {
            scene: &physics.scene,
            library: &physics.library,
            thresholds: self.thresholds,
            seed: physics.library.seed.unwrap_or(plan.seed),
            service_life_y: plan.service_life_y,
            details: &names,
            fill: &fill,
            data_files: &plan.data_files,
        })
    }

    /// The service life's crossings per road level and everyday hours at the study's mean
    /// traffic: the exposure the library's adaptive filling judges the everyday damage with.
    pub fn fill_exposure(&self, plan: &Plan) -> (Vec<f64>, f64) {
        physics::mean_exposure(plan, self.layout.roads.len(), &self.road_by_year)
    }

    /// The simulator of the library cells and storms on this scene.
    pub fn simulator(&self, wind_record_s: f64) -> Result<scene_sim::SceneSimulator<'_>> {
        scene_sim::SceneSimulator::new(&self.scene, &self.layout, wind_record_s, self.order.clone())
    }
}

/// The deck must be aeroelastically stable, for wind toward either side, at every mean wind the
/// everyday library simulates (the centres of its wind bins; the climate's sectors blow toward
/// both sides) and, with `[hurricanes]`, up to the closure speed the study's storms reach. A
/// critical speed of the `[aero]` stability check (METHOD.md §4) at or below that, or a check
/// that stops short of it, is the study's error, found here (exit status 2) rather than as the
/// failure of a wind solve.
fn stability(plan: &Plan, scene: &crate::scene::Scene, layout: &library::Layout) -> Result<()> {
    use crate::aero::WindSide;
    let everyday_mps = layout.wind.centres_mps.iter().copied().fold(0.0, f64::max);
    let storm_mps = scene
        .plan
        .hurricanes
        .as_ref()
        .map_or(0.0, |h| h.thresholds.close_mps);
    let needed_mps = everyday_mps.max(storm_mps);
    if scene.plan.aero.is_none() || needed_mps <= 0.0 {
        return Ok(());
    }
    let why = if storm_mps >= everyday_mps {
        "the [hurricanes] close_mps its storms reach"
    } else {
        "the centre of the top [library] wind_bin_edges_mps bin"
    };
    for (side, name) in [
        (WindSide::TowardPositiveY, "+y"),
        (WindSide::TowardNegativeY, "-y"),
    ] {
        let aero = scene.deck_aero(side)?;
        if aero.self_excited.is_some() && aero.checked_up_to_mps < needed_mps {
            return Err(crate::study::Ctx::root(&plan.path)
                .at("aero")
                .at("stability_check_mps")
                .invalid(
                    aero.checked_up_to_mps,
                    format!(
                        "the stability check must cover the study's wind of {needed_mps} m/s ({why}); allowed: {needed_mps} m/s or more"
                    ),
                )
                .into());
        }
        if let Some(c) = aero.critical
            && c.speed_mps <= needed_mps
        {
            return Err(crate::study::Ctx::root(&plan.path)
                .at("aero")
                .at("derivatives")
                .inconsistent(format!(
                    "with wind toward {name} the deck is aeroelastically unstable from {:.2} m/s (branch {}, {:.3} Hz: the [aero] derivatives with the [bridge] damping_ratio), at or below the study's wind of {needed_mps} m/s ({why}); a critical speed above it is needed",
                    c.speed_mps, c.branch, c.frequency_hz
                ))
                .into());
        }
    }
    Ok(())
}

/// The library a physics run asks for: its simulator, layout, shape and cache key.
struct LibraryWanted<'a> {
    simulator: &'a scene_sim::SceneSimulator<'a>,
    layout: &'a library::Layout,
    cells: usize,
    settings: library::BuildSettings,
    /// The adaptive filling's aim (None: the initial samples only).
    fill: Option<library::Fill<'a>>,
    /// The details' reference curves (the filling judges damage with them).
    curves: &'a [crate::fatigue::sn::SnCurve],
    /// The details' names (for the filling's log).
    names: &'a [String],
    seed: u64,
    key: &'a str,
    /// The study's name (recorded in the cache file for `stormlife cache list`).
    study: &'a str,
}

/// The library's samples, from the cache or simulated (and stored), as `options.library_use`
/// says; true when they were simulated now. Read-only use refuses a missing or unusable cache
/// file, naming it and the command that builds it.
fn library_samples(
    wanted: &LibraryWanted<'_>,
    options: &RunOptions,
    progress: &dyn Progress,
) -> Result<(library::Samples, bool)> {
    use library_cache::{LibraryUse, Lookup};
    let settings = wanted.settings;
    let jobs = wanted.cells as u64 * u64::from(settings.samples_per_cell)
        + wanted.layout.wind.bins() as u64 * u64::from(settings.wind_samples);
    let dir = options.library_cache.as_deref();
    let lookup = dir.map(|dir| {
        library_cache::load(
            dir,
            wanted.key,
            wanted.cells,
            wanted.layout.wind.bins(),
            settings,
        )
    });
    if let Some(Lookup::Hit(samples)) = lookup {
        let dir = dir.unwrap_or(std::path::Path::new("."));
        let jobs: u64 = samples.counts().iter().map(|&n| u64::from(n)).sum();
        progress.note(&format!(
            "library: {jobs} simulations read from {}",
            library_cache::path(dir, wanted.key).display()
        ));
        return Ok((samples, false));
    }
    if options.library_use == LibraryUse::ReadOnly {
        let why = match (&lookup, dir) {
            (_, None) => "no library cache folder is given".to_string(),
            (Some(Lookup::Unusable(why)), _) => why.clone(),
            (_, Some(dir)) => format!(
                "{} does not exist",
                library_cache::path(dir, wanted.key).display()
            ),
        };
        return Err(crate::Error::Usage(format!(
            "--library-read-only: the everyday damage library of this study is not in the cache ({why}); build it first with `stormlife run STUDY --library-only --library-cache DIR` (same study, seed and service life)"
        )));
    }
    if let Some(Lookup::Unusable(why)) = &lookup {
        progress.note(&format!("library cache ignored ({why}); simulating anew"));
    }
    // The deck panel of local details, which the library's first crossings would solve
    // inside the library's bar: solved (or read from the cache) here under a bar of its own.
    deck_panel(wanted.simulator.scene(), options, progress)?;
    // The initial samples' bar; each round of the filling gets its own, of its additions.
    progress.stage_begin("library simulations", jobs);
    let round_started = |r: library::FillRound<'_>| {
        progress.stage_done();
        progress.note(&round_note(&r, wanted.names));
        if r.adding > 0 {
            progress.stage_begin(&format!("library round {}", r.round + 1), r.adding);
        }
    };
    let (samples, outcome) = library::Samples::simulate(
        wanted.simulator,
        wanted.layout,
        settings,
        crate::random::Seeds::new(wanted.seed),
        wanted.fill,
        wanted.curves,
        &|_| progress.stage_step(),
        &round_started,
        // The multiple-presence windows follow the cells under a bar of their own.
        &|windows| {
            progress.stage_done();
            progress.stage_begin("library presence windows", windows);
        },
        &options.interrupt,
    )?;
    progress.stage_done();
    if let Some(line) = fill_note(&outcome, wanted.fill) {
        progress.note(&line);
    }
    if let Some(dir) = dir {
        let stored = library_cache::store(
            dir,
            wanted.key,
            &samples,
            &library_cache::Label {
                study: wanted.study.to_string(),
                seed: wanted.seed,
            },
        );
        if let Err(e) = library_cache::evict(dir, options.library_cache_max_bytes, wanted.key) {
            progress.note(&format!("library cache not trimmed: {e}"));
        }
        match stored {
            Ok(p) => progress.note(&format!("library cached in {}", p.display())),
            // A library job exists to fill the cache: failing to is its failure.
            Err(e) if options.library_use == LibraryUse::BuildOnly => return Err(e.into()),
            // The results do not depend on the cache: say so and go on.
            Err(e) => progress.note(&format!("library not cached: {e}")),
        }
    }
    Ok((samples, true))
}

/// Build the deck panel's surfaces of a scene with local details if they are still to be
/// built: read from the cache, or solved under a bar of its own (and stored); say which. A
/// library job (`--library-only`) fails if it cannot store them.
fn deck_panel(
    scene: &crate::scene::Scene,
    options: &RunOptions,
    progress: &dyn Progress,
) -> Result<()> {
    use crate::scene::PanelSource;
    if !scene.local_pending() {
        return Ok(());
    }
    progress.stage_begin(
        "deck panel phases",
        crate::structure::shell::surfaces::DECK_SURFACE_STEPS,
    );
    scene
        .local_with(&|| progress.stage_step())
        .map_err(crate::Error::after_resolve)?;
    progress.stage_done();
    match scene.local_report().map(|r| &r.source) {
        None | Some(PanelSource::Solved) => {}
        Some(PanelSource::Read(p)) => {
            progress.note(&format!(
                "deck panel: influence surfaces read from {}",
                p.display()
            ));
        }
        Some(PanelSource::Stored { why, stored }) => {
            if let Some(why) = why {
                progress.note(&format!("deck panel cache ignored ({why}); solved anew"));
            }
            match stored {
                Ok(p) => {
                    progress.note(&format!(
                        "deck panel: influence surfaces cached in {}",
                        p.display()
                    ));
                    // The surfaces count in the folder's size cap like a library.
                    let key = scene.plan.local.as_ref().map(crate::scene::panel_key);
                    if let (Some(dir), Some(key)) = (&options.library_cache, key)
                        && let Err(e) =
                            library_cache::evict(dir, options.library_cache_max_bytes, &key)
                    {
                        progress.note(&format!("library cache not trimmed: {e}"));
                    }
                }
                Err(e) if options.library_use == library_cache::LibraryUse::BuildOnly => {
                    return Err(crate::Error::Usage(format!(
                        "--library-only: the deck panel's surfaces could not be cached: {e}"
                    )));
                }
                Err(e) => progress.note(&format!("deck panel not cached: {e}")),
            }
        }
    }
    for w in scene
        .local_report()
        .iter()
        .flat_map(|r| &r.details)
        .filter_map(|d| d.edge_warning())
    {
        progress.note(&w);
    }
    Ok(())
}

/// Check a plan as far as a run would before its first simulation: for a physics study the
/// scene, the library layout and the simulator are built ([`PhysicsSetup`]); a measured-spectrum
/// plan is checked whole by its resolve. `Some` holds the physics set-up for describing it.
pub fn validate(plan: &Plan) -> Result<Option<PhysicsSetup>> {
    match &plan.kind {
        StudyKind::Measured(_) => Ok(None),
        StudyKind::Physics(p) => {
            let setup = PhysicsSetup::new(plan, p)?;
            setup.simulator(p.library.wind_record_s)?;
            Ok(Some(setup))
        }
    }
}

/// Every name stormlife writes in a run folder besides its manifest and blocks: the tables of
/// either study kind, the reliability and S-N tail tables, the library table and the plots. A
/// run that starts clean removes them all (module `blocks`), so none of an earlier run of
/// another study survives.
pub const OUTPUT_NAMES: [&str; 12] = [
    tables::REALISATIONS_FILE,
    tables::ANNUAL_FILE,
    annual_summary::ANNUAL_SUMMARY_FILE,
    physics_tables::EVENTS_FILE,
    tables::RELIABILITY_FILE,
    tables::SN_TAIL_FILE,
    conditions::CONDITIONS_FILE,
    "plots/pf.svg",
    "plots/beta.svg",
    "plots/fatigue_life.svg",
    "plots/damage_share.svg",
    crate::output::report::REPORT_FILE,
];

/// The physics-driven study (issue #6): the scene, the everyday damage library (written to
/// `conditions.parquet`), then the realisations with storms solved in time. The output folder
/// is opened (locked, its identity checked) before anything is simulated or written, so a
/// refused run leaves it as it was.
fn physics_run(
    plan: &Plan,
    physics: &crate::study::physics::PhysicsPlan,
    options: &RunOptions,
    orchestration: Option<&Orchestration>,
    progress: &dyn Progress,
) -> Result<RunOutcome> {
    let start = std::time::Instant::now();
    let setup = PhysicsSetup::new(plan, physics)?;
    let scene = &setup.scene;
    if let Some(dir) = &options.library_cache {
        scene.use_panel_cache(crate::scene::PanelCache {
            dir: dir.clone(),
            read_only: options.library_use == library_cache::LibraryUse::ReadOnly,
            study: plan.name.clone(),
        });
    }
    let hurricanes = scene.plan.hurricanes.as_ref();
    let thresholds = setup.thresholds;
    let lib = &physics.library;
    let layout = &setup.layout;
    let simulator = setup.simulator(lib.wind_record_s)?;
    let names: Vec<String> = plan.details.iter().map(|d| d.name.clone()).collect();
    let meta = file_meta(plan);
    let curves: Vec<_> = plan.details.iter().map(|d| d.curve.clone()).collect();
    let cells = library::crossing_cells(layout).len();
    let settings = library::BuildSettings {
        samples_per_cell: lib.samples_per_cell,
        weight_strata: lib.weight_strata,
        wind_samples: lib.wind_samples,
        wind_record_s: lib.wind_record_s,
    };
    let (crossings_by_road, wind_hours) = setup.fill_exposure(plan);
    let fill = (lib.target_cov > 0.0).then_some(library::Fill {
        cov: lib.target_cov,
        max_samples: lib.max_samples,
        min_damage: lib.min_damage,
        crossings_by_road: &crossings_by_road,
        wind_hours,
    });
    // `[library] seed`, else the run's: a nightly job varying --seed keeps one library.
    let library_seed = lib.seed.unwrap_or(plan.seed);
    let key = setup.library_key(plan, physics);
    let wanted = LibraryWanted {
        simulator: &simulator,
        layout,
        cells,
        settings,
        fill,
        curves: &curves,
        names: &names,
        seed: library_seed,
        key: &key,
        study: &plan.name,
    };
    // Read-only and build-only use read (or build) the library before the output folder is
    // opened, so a task without its library fails leaving no folder behind; read-write use
    // simulates only after the folder is opened (a refused folder costs no simulation).
    let setup_s = start.elapsed().as_secs_f64();
    let panel_before = scene.local_report().is_some();
    let library_start = std::time::Instant::now();
    let early = match options.library_use {
        library_cache::LibraryUse::ReadWrite => None,
        _ => {
            Some(library_samples(&wanted, options, progress).map_err(crate::Error::after_resolve)?)
        }
    };
    let library_early_s = library_start.elapsed().as_secs_f64();
    if let (library_cache::LibraryUse::BuildOnly, Some((samples, simulated))) =
        (options.library_use, &early)
    {
        // The library job of a cluster workflow: no output folder is opened or written. It
        // fills the deck panel's cache too (a library read from the cache never solved it).
        deck_panel(scene, options, progress)?;
        let simulated = *simulated;
        let dir = options.library_cache.as_deref().ok_or_else(|| {
            crate::Error::Usage("--library-only needs a library cache folder".into())
        })?;
        return Ok(RunOutcome::Library(runner::LibrarySummary {
            path: library_cache::path(dir, &key),
            simulations: samples.counts().iter().map(|&n| u64::from(n)).sum(),
            simulated,
            seconds: start.elapsed().as_secs_f64(),
        }));
    }
    let default = Orchestration {
        resume: false,
        shard: None,
        block_size: PHYSICS_BLOCK_SIZE,
    };
    let orchestration = orchestration.unwrap_or(&default);
    let identity = runner::identity_of(
        &physics_tables::tables(),
        physics::scenario_names(
            &names,
            hurricanes.is_some_and(|h| h.hazard.climate.is_some()),
        ),
        plan.service_life_y as usize,
        plan.realisations,
        &meta,
        orchestration.block_size,
    )?;
    let mut results = assemble::result_files(&identity);
    results.push(conditions::CONDITIONS_FILE.to_string());
    let opening = runner::open(
        &identity,
        options,
        orchestration,
        &results,
        plan.target_pf_cov.is_some(),
    )?;
    if let runner::Opening::Complete { files } = opening {
        return Ok(RunOutcome::AlreadyComplete { files });
    }
    let library_late = std::time::Instant::now();
    let samples = match early {
        Some((samples, _)) => samples,
        None => {
            library_samples(&wanted, options, progress)
                .map_err(crate::Error::after_resolve)?
                .0
        }
    };
    let library = library::Library::from_samples(layout.clone(), settings, &samples, &curves)
        .map_err(crate::Error::after_resolve)?;
    // Written through the opened folder: its lock is held and its identity checked.
    let table = conditions::write(&library, &names, &options.out_dir, &meta)?;
    let model = physics::PhysicsModel::new(
        plan,
        &library,
        setup.road_by_year.clone(),
        hurricanes.map(|h| h.hazard.clone()),
        physics::StormRules {
            thresholds,
            traffic: scene
                .plan
                .vehicles
                .as_ref()
                .map(|v| v.storm)
                .unwrap_or_default(),
        },
        &simulator,
    )
    .map_err(crate::Error::after_resolve)?;
    progress.note(&library_note(&library, &model, &names, fill.as_ref()));
    if let Some(note) = presence_note(plan, &library, &curves, &names, &setup.road_by_year) {
        progress.note(&note);
    }
    let mut library_s = library_early_s + library_late.elapsed().as_secs_f64();
    // The deck panel of local details is solved on first use: by the library's crossings when
    // it is simulated (timed on its own, out of the library's time). A run whose library comes
    // from the cache never solves it: its storms are wind-only passages (their crossings come
    // from the library), which load the deck panel through the global modes alone.
    let mut before = vec![("resolve and modes", setup_s)];
    if !panel_before && let Some(r) = scene.local_report() {
        library_s = (library_s - r.seconds).max(0.0);
        before.push((
            match r.source {
                crate::scene::PanelSource::Read(_) => "deck panel (from the cache)",
                _ => "deck panel",
            },
            r.seconds,
        ));
    }
    before.push(("library", library_s));
    let outcome = runner::run_in(
        &model,
        opening,
        options,
        orchestration,
        &[table],
        progress,
        start,
        &before,
    )
    .map_err(crate::Error::after_resolve)?;
    Ok(outcome)
}

/// The COV of the everyday damage the run reports the Neyman cost of when the library is not
/// filled (`[library] target_cov = 0`; issue #16's default target).
const LIBRARY_TARGET_COV: f64 = 0.02;

/// One round of the adaptive filling, in words: the samples so far and each detail's COV.
fn round_note(r: &library::FillRound<'_>, names: &[String]) -> String {
    let covs: Vec<String> = names
        .iter()
        .zip(r.covs)
        .map(|(n, c)| match c {
            Some(c) => format!("{n} {:.2} %", 100.0 * c),
            None => format!("{n} not judged"),
        })
        .collect();
    let next = match r.adding {
        0 => String::new(),
        n => format!("; round {} adds {n}", r.round + 1),
    };
    format!(
        "library round {}: {} samples; COV of the everyday damage: {}{next}",
        r.round,
        r.samples,
        covs.join(", ")
    )
}

/// How the adaptive filling ended, in words (None: no filling).
fn fill_note(outcome: &library::FillOutcome, fill: Option<library::Fill<'_>>) -> Option<String> {
    use library::FillOutcome;
    let fill = fill?;
    let target = format!("{:.2} %", 100.0 * fill.cov);
    Some(match outcome {
        FillOutcome::Off => return None,
        FillOutcome::Reached { rounds } => {
            format!("library filled to target_cov {target} in {rounds} rounds")
        }
        FillOutcome::Capped { rounds } => format!(
            "library: target_cov {target} not reached: [library] max_samples = {} hit after {rounds} rounds (the COV reached is reported below; raise max_samples to go on)",
            fill.max_samples
        ),
        FillOutcome::OutOfRounds { rounds } => format!(
            "library: target_cov {target} not reached in {rounds} rounds (the COV reached is reported below)"
        ),
        FillOutcome::NotEstimated => format!(
            "library: not filled to target_cov {target}: a cell's standard error is not estimated"
        ),
    })
}

/// What the multiple-presence cells found (METHOD.md §10.6): per flow level and detail, the
/// increment per hour of traffic ± its SE (reference curve), and its ratio to the single-crossing
/// damage of that hour (the mix's damage per crossing on road level 0 in the everyday climate,
/// times 2q vehicles for q per direction on two directions); and the mean traffic's hours of
/// the service life above the top level (their increment held at the top level's).
fn presence_note(
    plan: &Plan,
    library: &library::Library,
    curves: &[crate::fatigue::sn::SnCurve],
    names: &[String],
    road_by_year: &[usize],
) -> Option<String> {
    let p = library.layout.presence.as_ref()?;
    let (plus, minus) = library.crossing_spectra(0, &library.layout.wind.probability);
    let per_crossing: Vec<f64> = curves
        .iter()
        .enumerate()
        .map(|(d, c)| plus[d].damage(c) - minus[d].damage(c))
        .collect();
    let mut lines = vec![format!(
        "multiple presence: {} windows of {:.0} s after a {:.0} s warm-up per flow level, still air; increment per hour ± SE (ratio to the single crossings of that hour):",
        p.windows, p.counted_s, p.warm_up_s
    )];
    for cell in library.presence.iter().filter(|c| c.cell.road == 0) {
        let vehicles = cell.flow_vph * p.directions;
        let parts: Vec<String> = names
            .iter()
            .enumerate()
            .map(|(d, n)| {
                let (mean, se) = cell.increment[d];
                let single = vehicles * per_crossing[d];
                let ratio = if single > 0.0 {
                    format!("{:+.3} ± {:.3}", mean / single, se / single)
                } else {
                    "n/a".into()
                };
                format!("{n} {mean:.3e} ± {se:.1e} ({ratio})")
            })
            .collect();
        lines.push(format!(
            "  {:.0} veh/h per direction: {}",
            cell.flow_vph,
            parts.join(", ")
        ));
    }
    // The mean traffic's hours above the top level over the service life.
    let mean = crate::sampler::traffic::TrafficDraw {
        vehicles_per_day: plan.traffic.vehicles_per_day.mean(),
        growth_rate_per_y: plan.traffic.growth_rate_per_y.mean(),
    };
    let mut per_year = vec![0.0; road_by_year.len()];
    plan.traffic.passages(&mean, &mut per_year);
    let above: f64 = per_year
        .iter()
        .map(|&n| {
            let q = n / (plan.traffic.days_per_year * 24.0 * p.directions);
            presence::level_weights(&p.flow_levels_vph, q, &plan.traffic.hourly_factors).1
        })
        .sum();
    lines.push(format!(
        "  hours above the top level {:.0} veh/h at the mean traffic: {:.2} % of the service life's (held at the top level's increment)",
        p.flow_levels_vph.last().copied().unwrap_or(0.0),
        100.0 * above / (24.0 * per_year.len().max(1) as f64)
    ));
    Some(lines.join("\n"))
}

/// The library's size and its achieved COV of the everyday damage per detail (issue #16), and
/// whether it meets the filling's target.
fn library_note(
    library: &library::Library,
    model: &physics::PhysicsModel<'_>,
    names: &[String],
    fill: Option<&library::Fill<'_>>,
) -> String {
    let samples: u64 = library
        .crossings
        .iter()
        .map(|c| u64::from(c.samples))
        .sum::<u64>()
        + library
            .winds
            .iter()
            .map(|w| u64::from(w.samples))
            .sum::<u64>();
    let cells = library.crossings.len() + library.winds.len();
    // The multiple-presence cells (METHOD.md §10.6) have a fixed number of windows: the filling
    // judges the crossing and wind cells only, while the COV below includes the increments.
    let (presence, unfilled) = match &library.layout.presence {
        Some(p) if !library.presence.is_empty() => (
            format!(
                " and {} multiple-presence cells of {} windows",
                library.presence.len(),
                p.windows
            ),
            " (judged on the crossing and wind cells; the multiple-presence cells are not filled, their increments' SE is in the COV above)",
        ),
        _ => (String::new(), ""),
    };
    let cov = match model.library_cov() {
        Some(cov) => names
            .iter()
            .zip(cov)
            .map(|(n, c)| format!("{n} {:.2} %", 100.0 * c))
            .collect::<Vec<_>>()
            .join(", "),
        None => "not estimated (one sample per cell)".into(),
    };
    let strata = match library.weight_strata {
        1 => String::new(),
        h => format!(", gross weights in {h} strata"),
    };
    let tail = match fill {
        Some(f) => {
            let judged = library.judged_covs(f);
            let missed: Vec<&str> = names
                .iter()
                .zip(&judged)
                .filter(|(_, c)| c.is_some_and(|c| c > f.cov))
                .map(|(n, _)| n.as_str())
                .collect();
            let skipped = judged.iter().filter(|c| c.is_none()).count();
            let skipped = match skipped {
                0 => String::new(),
                k => format!(
                    "; {k} detail(s) with everyday damage below min_damage {} not judged",
                    f.min_damage
                ),
            };
            if missed.is_empty() {
                format!("; target_cov {:.2} % met{unfilled}{skipped}", 100.0 * f.cov)
            } else {
                format!(
                    "; target_cov {:.2} % NOT met by {}{unfilled}{skipped}",
                    100.0 * f.cov,
                    missed.join(", ")
                )
            }
        }
        // What the 2 % target would cost (Neyman allocation from these samples).
        None => model
            .library_samples_for_cov(LIBRARY_TARGET_COV)
            .map_or(String::new(), |n| {
                format!(
                    "; {:.0} % would take about {n} samples (Neyman allocation from these; not filled: target_cov = 0)",
                    100.0 * LIBRARY_TARGET_COV
                )
            }),
    };
    format!(
        "library: {cells} cells, {samples} samples{strata}{presence}; COV of the everyday damage: {cov}{tail}"
    )
}

/// The default output folder of a study: `results/<study name>`.
pub fn default_out_dir(plan: &Plan) -> PathBuf {
    Path::new("results").join(&plan.name)
}
