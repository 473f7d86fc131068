//! `stormlife crossing STUDY.toml`: vehicles crossing the bridge in wind, solved in time with
//! the coupled vehicle–bridge–wind solver (paper eqs. 1–4; METHOD.md §2, §4).
//!
//! One of:
//! * `--vehicle NAME --speed-mps V [--lane K] [--gross-weight-kn W]`: one vehicle (a
//!   `[[vehicles.class]]` name or a built-in model) in lane K (index into `[[vehicles.lane]]`,
//!   default 0; the deck axis without `[vehicles]`), from `approach_m` before the deck to
//!   `approach_m` after it;
//! * `--traffic --duration-s T [--vehicles-per-hour R]`: Poisson arrivals on every lane over
//!   [0, T] at R vehicles/h per direction (default from `[traffic] adtt_per_day`), solved until
//!   the last vehicle has left;
//! * `--hurricane [--duration-h H] [--vehicles-per-hour R]`: a storm drawn from the hazard, its
//!   passage with the traffic rules of METHOD.md §6 (see `stormlife::scene`: evacuation
//!   volume before the closure, high-profile classes barred while restricted, no traffic
//!   while closed, wind only then).
//!
//! `--road-class CLASS|smooth` (default: the study's `[road]` class, smooth without one),
//! `--mean-wind-mps U` (10-min mean at deck height, normal to the deck, towards `--wind-side`; 0 = no wind),
//! `--curve` (one curve for every detail; default: each bridge detail's own, the curve of the
//! study's `[detail]` of its name, else the first `[detail]`'s, else `aashto:C`), `--seed`.
//!
//! Streams (realisation 0): road `(seed, 0, Road, 0)`, everyday wind `(seed, 0, EverydayWind,
//! 0)`, traffic `(seed, 0, TrafficStream, 0)`, storm `(seed, 0, HurricaneHazard, 0)` and its
//! fluctuations `(seed, 0, HurricaneField, 0)` — the storm of `stormlife wind --seed S`.
//!
//! The summary: per detail the stress extremes, the stress range and its ratio to the range of
//! the static influence-line history of the same vehicles (the dynamic amplification), the
//! rainflow cycles and the Miner damage; the deck displacement and contact-force peaks; the
//! solver's step counts and timings. The simulation and what it watches are
//! `stormlife::scene::crossing`'s.
//!
//! `--out NAME.parquet` writes NAME.parquet (stress) and NAME.<table>.parquet; `--out DIR`
//! writes DIR/<table>.parquet (the tables of `stormlife::output::crossing`): `stress`,
//! `cycles`, and for `--vehicle`/`--traffic` `deck` (at `--points-m`, default L/4, L/2,
//! 3L/4), `vehicles`, `contacts`; for `--traffic`/`--hurricane` `arrivals`; for `--hurricane`
//! `storm` (the passage and its traffic state).

use super::Global;
use std::path::PathBuf;
use std::time::Instant;
use stormlife::aero::WindSide;
use stormlife::dynamics::SolveReport;
use stormlife::fatigue::sn::SnCurve;
use stormlife::fields::road::{CAI_N0, RoadClass, RoadConvention};
use stormlife::output::FileMeta;
use stormlife::output::crossing::{
    ContactTable, DeckTable, StressTable, TableFiles, VehicleTable, write_arrivals, write_cycles,
    write_storm,
};
use stormlife::scene::Scene;
use stormlife::scene::crossing::{
    DetailSummary, STREAMS, SingleVehicle, StressStreams, Watch, WatchTables, WindowTraffic,
    summarise, summary_json,
};
use stormlife::study::fields::parse_class;
use stormlife::vehicles::Builtin;
use stormlife::{Error, Result};

#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Side {
    /// Wind blowing towards +y (from the right of the +x direction).
    PositiveY,
    /// Wind blowing towards −y.
    NegativeY,
}

#[derive(Debug, clap::Args)]
#[command(group(clap::ArgGroup::new("what").args(["vehicle", "traffic", "hurricane"]).required(true)))]
pub struct Args {
    /// Study file (TOML).
    pub study: PathBuf,
    /// Output: NAME.parquet (stress; other tables as NAME.<table>.parquet) or a folder.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Seed overriding the study's.
    #[arg(long)]
    pub seed: Option<u64>,
    /// One vehicle: a [[vehicles.class]] name or a built-in model (hs20, two_axle_truck, car,
    /// quarter_car, sprung_mass, moving_mass, moving_force).
    #[arg(long)]
    pub vehicle: Option<String>,
    /// Vehicle speed (m/s); default the class's mean speed.
    #[arg(long, allow_negative_numbers = true)]
    pub speed_mps: Option<f64>,
    /// Gross weight (kN) the vehicle is scaled to; default its model's.
    #[arg(long, allow_negative_numbers = true)]
    pub gross_weight_kn: Option<f64>,
    /// Lane index (0-based, into [[vehicles.lane]]).
    #[arg(long, default_value_t = 0)]
    pub lane: usize,
    /// A traffic window on every lane.
    #[arg(long)]
    pub traffic: bool,
    /// Length of the traffic window (s): arrivals in [0, T].
    #[arg(long, allow_negative_numbers = true)]
    pub duration_s: Option<f64>,
    /// A sampled hurricane passage with the storm traffic rules.
    #[arg(long)]
    pub hurricane: bool,
    /// Passage length (h) centred on the closest approach; default [hurricanes].
    #[arg(long, allow_negative_numbers = true)]
    pub duration_h: Option<f64>,
    /// Everyday volume per direction (vehicles/h); default from [traffic] adtt_per_day.
    #[arg(long, allow_negative_numbers = true)]
    pub vehicles_per_hour: Option<f64>,
    /// Road class (the study's convention: cai very_good … very_poor, iso8608 a … e) or smooth
    /// (the earlier `--road` still works).
    #[arg(long = "road-class", alias = "road", value_name = "CLASS")]
    pub road: Option<String>,
    /// 10-min mean wind speed at deck height, normal to the deck (m/s); 0 = no wind (the
    /// earlier `--wind-mps` still works).
    #[arg(
        long = "mean-wind-mps",
        alias = "wind-mps",
        value_name = "SPEED_MPS",
        default_value_t = 0.0,
        allow_negative_numbers = true
    )]
    pub wind_mps: f64,
    /// Which way the wind blows across the deck.
    #[arg(long, value_enum, default_value_t = Side::PositiveY)]
    pub wind_side: Side,
    /// Deck stations (m) of the displacement output, comma-separated; default L/4, L/2, 3L/4.
    #[arg(long, value_delimiter = ',', allow_negative_numbers = true)]
    pub points_m: Option<Vec<f64>>,
    /// S-N curve of every detail's damage: aashto:<A|B|B'|C|C'|D|E|E'> or en:<36..160>, optionally /continue, /slope5 or /cutoff (below-threshold rule; default the code's own: AASHTO continue, EN slope5). Default: each detail's own, from the study's [detail] of its name.
    #[arg(long)]
    pub curve: Option<String>,
}

// -------------------------------------------------------------------------- helpers ----

fn usage(msg: String) -> Error {
    Error::Usage(msg)
}

fn road_class(scene: &Scene, flag: Option<&str>) -> Result<Option<RoadClass>> {
    let Some(name) = flag else {
        return Ok(scene.road_class());
    };
    if name == "smooth" {
        return Ok(None);
    }
    let convention = match scene.plan.road {
        Some(r) if (r.roughness.n0_cycle_per_m - CAI_N0).abs() > 1e-12 => RoadConvention::Iso8608,
        _ => RoadConvention::Cai,
    };
    parse_class(convention, name).map(Some).ok_or_else(|| {
        usage(format!(
            "--road-class {name}: {}, or smooth",
            match convention {
                RoadConvention::Cai =>
                    "very_good, good, average, poor, very_poor (the study's cai convention)",
                RoadConvention::Iso8608 => "a, b, c, d, e (the study's iso8608 convention)",
            }
        ))
    })
}

fn class_label(c: Option<RoadClass>) -> String {
    c.map_or("smooth".into(), |c| format!("{c:?}").to_lowercase())
}

fn volume(scene: &Scene, flag: Option<f64>) -> Result<f64> {
    if let Some(v) = flag {
        if !(v.is_finite() && (0.0..=20_000.0).contains(&v)) {
            return Err(usage(format!(
                "--vehicles-per-hour {v}: allowed range is 0 to 20000 vehicles/h per direction"
            )));
        }
        return Ok(v);
    }
    scene.volume_from_study()?.ok_or_else(|| {
        usage(
            "the traffic volume is needed: give --vehicles-per-hour (per direction) or a [traffic] \
             section with adtt_per_day in the study"
                .into(),
        )
    })
}

/// The one vehicle of `--vehicle`: a class's model or a built-in, scaled to
/// `--gross-weight-kn`; checks `--speed-mps` (defaulting to the class's mean).
fn single_vehicle(scene: &Scene, name: &str, args: &Args) -> Result<SingleVehicle> {
    let index = scene.classes().iter().position(|c| c.name == name);
    let class = index.map(|i| &scene.classes()[i]);
    let vehicle = match class {
        Some(c) => c.vehicle.clone(),
        None => Builtin::from_name(name)
            .map_err(|e| {
                let classes: Vec<&str> = scene.classes().iter().map(|c| c.name.as_str()).collect();
                usage(format!(
                    "--vehicle {name}: not a class of the study ({}) nor a built-in model: {e}",
                    if classes.is_empty() {
                        "none".into()
                    } else {
                        classes.join(", ")
                    }
                ))
            })?
            .build()?,
    };
    let speed = match (args.speed_mps, class) {
        (Some(v), _) => v,
        (None, Some(c)) => c.speed_mps.mean(),
        (None, None) => {
            return Err(usage(format!(
                "--vehicle {name} is a built-in model without a class: give --speed-mps"
            )));
        }
    };
    if !(speed.is_finite() && speed > 0.0 && speed <= 60.0) {
        return Err(usage(format!(
            "--speed-mps {speed}: allowed range is (0, 60] m/s"
        )));
    }
    if args.lane >= scene.lanes() {
        return Err(usage(format!(
            "--lane {}: the study has {} lane(s), 0 to {}",
            args.lane,
            scene.lanes(),
            scene.lanes() - 1
        )));
    }
    let vehicle = match args.gross_weight_kn {
        None => vehicle,
        Some(w) if w.is_finite() && w > 0.0 && w <= 5000.0 => {
            vehicle.scaled_to_gross_weight(w * 1e3)?
        }
        Some(w) => {
            return Err(usage(format!(
                "--gross-weight-kn {w}: allowed range is (0, 5000] kN"
            )));
        }
    };
    Ok(SingleVehicle {
        vehicle,
        class: index,
        lane: args.lane,
        speed_mps: speed,
    })
}

fn print_details(names: &[String], rows: &[DetailSummary], curves: &[SnCurve]) {
    println!(
        "{:<34} {:>12} {:>12} {:>12} {:>12} {:>9} {:>9} {:>10} {:>13} {:>14}",
        "detail",
        "max_mpa",
        "min_mpa",
        "range_mpa",
        "static_mpa",
        "dyn_ampl",
        "cycles",
        "s_re_mpa",
        "damage",
        "curve"
    );
    for ((name, r), curve) in names.iter().zip(rows).zip(curves) {
        let range = r.max_mpa - r.min_mpa;
        let (st, amp) = match r.static_range_mpa {
            Some(s) if s > 0.0 => (format!("{s:.6}"), format!("{:.4}", range / s)),
            Some(s) => (format!("{s:.6}"), "-".into()),
            None => ("-".into(), "-".into()),
        };
        println!(
            "{:<34} {:>12.6} {:>12.6} {:>12.6} {:>12} {:>9} {:>9.1} {:>10} {:>13.6e} {:>14}",
            name,
            r.max_mpa,
            r.min_mpa,
            range,
            st,
            amp,
            r.cycles,
            r.equivalent_range_mpa
                .map_or("-".into(), |s| format!("{s:.4}")),
            r.damage,
            curve.label()
        );
    }
}

/// The S-N curve of each bridge detail (in the deck's order): `--curve` for all; else the
/// curve of the study's `[detail]` of the same name; else the first `[detail]`'s; else
/// AASHTO category C.
fn detail_curves(scene: &Scene, flag: Option<&str>) -> Result<Vec<SnCurve>> {
    let fallback = match (flag, scene.plan.detail_curves.first()) {
        (Some(spec), _) => SnCurve::parse(spec).map_err(|e| usage(format!("--curve: {e}")))?,
        (None, Some((_, c))) => c.clone(),
        (None, None) => SnCurve::parse("aashto:C").map_err(|e| usage(e.to_string()))?,
    };
    let own = |n: &String| {
        let by_name = scene.plan.detail_curves.iter().find(|(name, _)| name == n);
        match (flag, by_name) {
            (None, Some((_, c))) => c.clone(),
            _ => fallback.clone(),
        }
    };
    Ok(scene.deck.detail_names.iter().map(own).collect())
}

fn print_report(what: &str, r: &SolveReport) {
    let loop_s = r.loop_time.as_secs_f64();
    println!(
        "solver ({what}): {} steps of {:.4e} s; {} contact iterations, {} lift-off steps, {} aero refreshes; \
         set-up {:.1} ms, loop {:.1} ms ({:.0} steps/s)",
        r.steps,
        r.dt_s,
        r.contact_iterations,
        r.lift_off_steps,
        r.aero_refreshes,
        r.setup_time.as_secs_f64() * 1e3,
        loop_s * 1e3,
        if loop_s > 0.0 {
            r.steps as f64 / loop_s
        } else {
            0.0
        }
    );
}

// -------------------------------------------------------------------------- execute ----

pub fn execute(args: Args, global: Global) -> Result<()> {
    if let Some(out) = &args.out {
        super::check_out(out, super::OutKind::ParquetOrFolder)?;
    }
    let path = args.study.clone();
    if !(args.wind_mps.is_finite() && (0.0..=100.0).contains(&args.wind_mps)) {
        return Err(usage(format!(
            "--mean-wind-mps {}: allowed range is 0 to 100 m/s",
            args.wind_mps
        )));
    }
    if args.hurricane && args.wind_mps > 0.0 {
        return Err(usage(
            "--mean-wind-mps applies to --vehicle and --traffic; a hurricane brings its own wind"
                .into(),
        ));
    }
    let started = Instant::now();
    let scene = Scene::load_with(&path, args.seed, &global.sets)?;
    let curves = detail_curves(&scene, args.curve.as_deref())?;
    let length = scene.deck.length_m();
    let points = args
        .points_m
        .clone()
        .unwrap_or_else(|| vec![0.25 * length, 0.5 * length, 0.75 * length]);
    if let Some(x) = points
        .iter()
        .find(|x| !(x.is_finite() && (0.0..=length).contains(*x)))
    {
        return Err(usage(format!(
            "--points-m {x}: deck stations lie in 0 to {length} m"
        )));
    }
    let road = road_class(&scene, args.road.as_deref())?;
    let side = match args.wind_side {
        Side::PositiveY => WindSide::TowardPositiveY,
        Side::NegativeY => WindSide::TowardNegativeY,
    };
    // The deck panel of local details (a few seconds), solved before the crossings that read
    // it, under a bar of its own.
    super::solve_deck_panel(&scene, global.quiet)?;
    if !global.quiet {
        for w in scene
            .local_report()
            .iter()
            .flat_map(|r| &r.details)
            .filter_map(|d| d.edge_warning())
        {
            eprintln!("stormlife: {w}");
        }
        println!(
            "bridge: {} ({} modes, {:.3}–{:.3} Hz, {} deck nodes over {:.1} m, {} details); modal analysis {:.2} s",
            scene.plan.name,
            scene.deck.modes(),
            scene.deck.omega_rad_s[0] / std::f64::consts::TAU,
            scene.deck.omega_rad_s.iter().copied().fold(0.0, f64::max) / std::f64::consts::TAU,
            scene.deck.nodes(),
            length,
            scene.deck.details(),
            scene.modal_time.as_secs_f64()
        );
    }
    let mut meta = FileMeta::default()
        .with("seed", scene.plan.seed.to_string())
        .with("study", scene.text.clone())
        .with("study_path", path.display().to_string())
        .with(
            "curves",
            serde_json::json!(curves.iter().map(SnCurve::label).collect::<Vec<_>>()).to_string(),
        )
        .with(
            "details",
            serde_json::json!(scene.deck.detail_names).to_string(),
        )
        .with("streams", STREAMS);
    let files = args.out.as_deref().map(TableFiles::new).transpose()?;
    if args.hurricane {
        return hurricane(&args, &scene, &curves, road, files, meta, global, started);
    }
    // ---- one vehicle or a traffic window ----
    let traffic = if let Some(name) = &args.vehicle {
        if args.traffic || args.duration_s.is_some() || args.vehicles_per_hour.is_some() {
            return Err(usage(
                "--duration-s and --vehicles-per-hour go with --traffic, not --vehicle".into(),
            ));
        }
        WindowTraffic::One(Box::new(single_vehicle(&scene, name, &args)?))
    } else {
        let duration = args
            .duration_s
            .ok_or_else(|| usage("--traffic needs --duration-s (the window length, s)".into()))?;
        if !(duration.is_finite() && duration > 0.0 && duration <= 86_400.0) {
            return Err(usage(format!(
                "--duration-s {duration}: allowed range is (0, 86400] s"
            )));
        }
        let vph = volume(&scene, args.vehicles_per_hour)?;
        meta = meta.with("vehicles_per_hour", vph.to_string());
        WindowTraffic::Arrivals {
            vehicles_per_h: vph,
            duration_s: duration,
        }
    };
    let case = scene.crossing_window(traffic, road, Some((args.wind_mps, side)))?;
    let names = scene.deck.detail_names.clone();
    let stress_table = files
        .as_ref()
        .map(|f| StressTable::create(f, &meta))
        .transpose()?;
    let tables = match &files {
        Some(f) => Some(WatchTables {
            deck: DeckTable::create(f, &meta)?,
            vehicles: VehicleTable::create(f, &meta)?,
            contacts: ContactTable::create(f, &meta)?,
        }),
        None => None,
    };
    let mut streams = StressStreams::new(&names, stress_table);
    let mut watch = Watch::new(&scene, &points, tables)?;
    let report = case.solve(&scene, &mut streams, &mut watch)?;
    let rows = summarise(&report, &streams, Some(&watch), &curves);
    if !global.quiet {
        match &case.single {
            Some(s) => {
                let v = &s.vehicle;
                let (lane_name, lane_y) = scene
                    .lane(s.lane)
                    .map_or(("?".to_string(), 0.0), |l| (l.name, l.y_m));
                println!(
                    "crossing: {} ({} DOF, {} wheels, {:.1} kN) at {:.2} m/s in lane {} \"{}\" (y = {} m, {}); road {}; wind {}",
                    v.name,
                    v.dofs(),
                    v.contacts.len(),
                    v.gross_weight_n / 1e3,
                    s.speed_mps,
                    s.lane,
                    lane_name,
                    lane_y,
                    case.runs(&scene)?[0].direction.name(),
                    class_label(road),
                    wind_label(args.wind_mps, side)
                );
            }
            None => {
                println!(
                    "traffic: {} vehicles arriving in {:.1} s on {} lanes; solved over [{:.2}, {:.2}] s; road {}; wind {}",
                    case.arrivals.len(),
                    args.duration_s.unwrap_or(0.0),
                    scene.lanes(),
                    case.t0_s,
                    case.t1_s,
                    class_label(road),
                    wind_label(args.wind_mps, side)
                );
                let mut per_class = vec![0usize; scene.classes().len()];
                for a in &case.arrivals {
                    per_class[a.vehicle] += 1;
                }
                let list: Vec<String> = scene
                    .classes()
                    .iter()
                    .zip(&per_class)
                    .map(|(c, n)| format!("{} {n}", c.name))
                    .collect();
                println!("  classes: {}", list.join(", "));
            }
        }
        print_details(&names, &rows, &curves);
        let disp: Vec<String> = watch
            .points_m()
            .zip(&watch.max_vertical_m)
            .map(|(x, w)| format!("x = {x:.1} m: {w:.6e} m"))
            .collect();
        println!("peak |vertical deck displacement|: {}", disp.join("; "));
        if watch.min_contact_n.is_finite() {
            println!(
                "contact forces: max {:.1} N, min {:.1} N; {} steps with a wheel off the road",
                watch.max_contact_n, watch.min_contact_n, report.lift_off_steps
            );
        }
        if case.record.is_some() {
            println!(
                "wind: synthesis {:.1} ms at {} deck nodes",
                case.wind_time.as_secs_f64() * 1e3,
                scene.deck.nodes()
            );
        }
        print_report("coupled Newmark", &report);
    }
    if let Some(f) = &files {
        let meta = meta.with("summary", summary_json(&names, &rows, &report));
        let mut written: Vec<PathBuf> = streams.finish_table()?.into_iter().collect();
        written.extend(watch.finish_tables()?);
        written.push(write_cycles(f, &names, streams.cycles(), &meta)?);
        if case.single.is_none() {
            written.push(write_arrivals(
                f,
                &class_names(&scene),
                &case.arrivals,
                &meta,
            )?);
        }
        print_written(&written, global.quiet);
    }
    if !global.quiet {
        println!("total {:.2} s", started.elapsed().as_secs_f64());
    }
    Ok(())
}

fn class_names(scene: &Scene) -> Vec<&str> {
    scene.classes().iter().map(|c| c.name.as_str()).collect()
}

fn print_written(written: &[PathBuf], quiet: bool) {
    if !quiet {
        for p in written {
            println!("wrote {}", p.display());
        }
    }
}

// ------------------------------------------------------------------------ hurricane ----

#[allow(clippy::too_many_arguments)]
fn hurricane(
    args: &Args,
    scene: &Scene,
    curves: &[SnCurve],
    road: Option<RoadClass>,
    files: Option<TableFiles>,
    meta: FileMeta,
    global: Global,
    started: Instant,
) -> Result<()> {
    if args.vehicle.is_some() || args.traffic || args.duration_s.is_some() {
        return Err(usage(
            "--hurricane runs a storm passage: --vehicle, --traffic and --duration-s do not apply \
             (use --duration-h for the passage length)"
                .into(),
        ));
    }
    let duration_s = match args.duration_h {
        None => None,
        Some(h) if h.is_finite() && h > 0.0 && h <= 96.0 => Some(h * 3600.0),
        Some(h) => {
            return Err(usage(format!(
                "--duration-h {h}: allowed range is (0, 96] h"
            )));
        }
    };
    let vph = volume(scene, args.vehicles_per_hour)?;
    let case = scene.crossing_storm(duration_s, vph, road)?;
    let (event, passage, timeline) = (&case.event, &case.passage, &case.timeline);
    let hours = timeline.hours();
    let max_mean = passage.mean_speed_mps.iter().copied().fold(0.0, f64::max);
    if !global.quiet {
        let s = &event.storm;
        println!(
            "hurricane: category {} (peak 1-min 10 m wind {:.1} m/s), R_max {:.1} km, Holland B {:.2}, translation {:.1} m/s \
             heading {:.0}°, closest approach {:+.1} km",
            event.category,
            event.peak_wind_mps,
            s.rmax_m / 1e3,
            s.holland_b,
            s.translation_speed_mps,
            s.heading_deg,
            s.closest_approach_m / 1e3
        );
        println!(
            "passage: {:.2} h; deck-height mean up to {:.1} m/s, normal to the deck up to {:.1} m/s ({}); \
             open {:.2} h, restricted {:.2} h, closed {:.2} h; wind synthesis {:.2} s",
            passage.len() as f64 * passage.dt_s / 3600.0,
            max_mean,
            case.wind.peak_normal_mps,
            case.wind.side.name(),
            hours[0],
            hours[1],
            hours[2],
            case.synthesis.as_secs_f64()
        );
        let storm = scene.plan.vehicles.as_ref().map(|v| v.storm);
        println!(
            "traffic: {vph:.0} vehicles/h per direction (evacuation ×{}, after ×{}); {} vehicles let on; road {}",
            storm.map_or(1.0, |s| s.evacuation_factor),
            storm.map_or(1.0, |s| s.after_factor),
            case.arrivals.len(),
            class_label(road)
        );
    }
    let names = scene.deck.detail_names.clone();
    let stress_table = files
        .as_ref()
        .map(|f| StressTable::create(f, &meta))
        .transpose()?;
    let mut streams = StressStreams::new(&names, stress_table);
    let bar = crate::progress::Bar::new(
        ((timeline.end_s - timeline.start_s).ceil()) as u64,
        "s of passage",
        global.quiet,
    );
    let mut reached = timeline.start_s;
    let (report, rules) = case.solve(scene, &mut streams, |t| {
        bar.inc((t - reached).max(0.0) as u64);
        reached = t;
    })?;
    bar.finish();
    let rows = summarise(&report.total, &streams, None, curves);
    if !global.quiet {
        print_details(&names, &rows, curves);
        println!(
            "rules: at most {} vehicles on the deck at once; vehicle-steps on the deck while closed: {}, \
             high-profile vehicle-steps on the deck while restricted or closed: {}",
            rules.max_on_deck, rules.closed_steps, rules.barred_steps
        );
        println!(
            "solver: {} traffic windows ({} vehicle runs) at {:.4e} s, {} steps; wind only {} steps at {:.4e} s \
             (exact recurrence); set-up {:.1} ms, loop {:.1} ms",
            report.windows,
            report.vehicle_runs,
            report.traffic_dt_s,
            report.traffic_steps,
            report.wind_only_steps,
            report.wind_only_dt_s,
            report.total.setup_time.as_secs_f64() * 1e3,
            report.total.loop_time.as_secs_f64() * 1e3,
        );
        print_report("all solves", &report.total);
    }
    if let Some(f) = &files {
        let storm = serde_json::json!({
            "category": event.category,
            "peak_wind_1min_10m_mps": event.peak_wind_mps,
            "rmax_km": event.storm.rmax_m / 1e3,
            "holland_b": event.storm.holland_b,
            "translation_speed_mps": event.storm.translation_speed_mps,
            "heading_deg": event.storm.heading_deg,
            "closest_approach_km": event.storm.closest_approach_m / 1e3,
            "open_h": hours[0], "restricted_h": hours[1], "closed_h": hours[2],
            "vehicles": case.arrivals.len(),
            "vehicles_per_hour": vph,
        })
        .to_string();
        let meta = meta
            .with("storm", storm)
            .with("summary", summary_json(&names, &rows, &report.total));
        let mut written: Vec<PathBuf> = streams.finish_table()?.into_iter().collect();
        written.push(write_cycles(f, &names, streams.cycles(), &meta)?);
        written.push(write_arrivals(
            f,
            &class_names(scene),
            &case.arrivals,
            &meta,
        )?);
        written.push(write_storm(f, passage, timeline, &meta)?);
        print_written(&written, global.quiet);
    }
    if !global.quiet {
        println!("total {:.2} s", started.elapsed().as_secs_f64());
    }
    Ok(())
}

fn wind_label(u: f64, side: WindSide) -> String {
    if u > 0.0 {
        format!(
            "{u:.1} m/s towards {}y",
            if side == WindSide::TowardPositiveY {
                "+"
            } else {
                "−"
            }
        )
    } else {
        "none".into()
    }
}
