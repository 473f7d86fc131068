//! Benchmarks of the scene builder on the default (Luling) study: what one cell sample of the
//! everyday damage library and one hurricane cost.
//!
//! * `scene/load_luling`: parse, resolve, modal analysis (30 modes, shift-invert Lanczos) and
//!   the vehicle models — once per study.
//! * `scene/stationary_field_20mps`: factorise one wind-speed bin at the 101 deck nodes (once
//!   per bin) and `scene/stationary_sample_600s`: one 10-min record from it.
//! * `scene/road_sample_4_lanes`: one road surface (4 lanes × 2 tracks, 778 m at 0.05 m).
//! * `scene/hs20_crossing_wind_20mps`: one HS20 at 25 m/s on a good road in 20 m/s wind —
//!   road and wind samples and the coupled solve (9 259 steps): one cell sample.
//! * `scene_40_modes/hs20_crossing_40_modes` and `…/hs20_crossing_40_modes_wind_20mps`: the issue
//!   #5 target — one HS20 at 25 m/s on a good road over the default (Luling) cable-stayed
//!   bridge with 40 modes (the study's `modes = 30` raised to 40) and its 3 fatigue details,
//!   Δt from the axle-hop modes (T_min/20); the coupled solve only (road and wind sampled
//!   once, outside the loop), reported as steps/s (criterion throughput, one element a step).
//!   Target ≥ 200 000 steps/s.
//! * `scene/traffic_60s_1500vph`: a 60-s traffic window at 1500 vehicles/h per direction on
//!   the four lanes (≈ 42 vehicles, 25 579 steps), no wind.
//! * `scene/hurricane_wind_30min`: a 30-min passage's evolutionary field at the deck nodes
//!   projected on the modes (the nodal path the fast modal synthesis will replace).
//!
//! Run: `cargo bench --bench scene -- --warm-up-time 1 --measurement-time 5`.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use std::path::Path;
use stormlife::aero::WindSide;
use stormlife::dynamics::{NoSink, SolverOptions};
use stormlife::fields::road::RoadClass;
use stormlife::random::{Purpose, stream};
use stormlife::scene::Scene;
use stormlife::study::parse_raw;

fn study() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("studies/luling.toml")
}

fn scene(c: &mut Criterion) {
    let mut g = c.benchmark_group("scene");
    g.sample_size(10);
    g.bench_function("load_luling", |b| {
        b.iter(|| Scene::load(&study(), None).unwrap())
    });
    let scene = Scene::load(&study(), None).unwrap();
    scene.deck_aero(WindSide::TowardPositiveY).unwrap();
    g.bench_function("stationary_field_20mps", |b| {
        b.iter(|| {
            scene
                .stationary_field(20.0, 60.0, WindSide::TowardPositiveY)
                .unwrap()
        })
    });
    let field = scene
        .stationary_field(20.0, 60.0, WindSide::TowardPositiveY)
        .unwrap();
    let mut ws = field.workspace();
    let mut rec = field.record();
    let mut rng = stream(1, 0, Purpose::EverydayWind, 0);
    g.bench_function("stationary_sample_600s", |b| {
        b.iter(|| field.sample_into(0.0, &mut rng, &mut ws, &mut rec).unwrap())
    });
    let synth = scene.road_synthesizer(RoadClass::Good).unwrap();
    let mut rws = synth.workspace();
    let mut rrng = stream(1, 0, Purpose::Road, 0);
    g.bench_function("road_sample_4_lanes", |b| {
        b.iter(|| {
            scene
                .sample_roads(Some((&synth, &mut rws)), &mut rrng)
                .unwrap()
        })
    });
    let class = scene.plan.vehicles.as_ref().unwrap().class("hs20").unwrap();
    let speed = 25.0;
    g.bench_function("hs20_crossing_wind_20mps", |b| {
        b.iter(|| {
            let roads = scene
                .sample_roads(Some((&synth, &mut rws)), &mut rrng)
                .unwrap();
            field.sample_into(0.0, &mut rng, &mut ws, &mut rec).unwrap();
            let run = scene
                .single_run(
                    &class.vehicle,
                    class.curves.as_ref(),
                    0,
                    speed,
                    scene.plan.approach_m / speed,
                )
                .unwrap();
            let (t0, t1) = scene.trip_span(&run);
            scene
                .solve(
                    &[run],
                    &roads,
                    Some(&rec),
                    t0,
                    t1 - t0,
                    SolverOptions::default(),
                    &mut NoSink,
                    |_| {},
                )
                .unwrap()
        })
    });
    let arrivals = scene
        .traffic_window(1500.0, 60.0, &mut stream(1, 0, Purpose::TrafficStream, 0))
        .unwrap();
    let vehicles = scene.arrival_vehicles(&arrivals).unwrap();
    let runs = scene.arrival_runs(&arrivals, &vehicles, false).unwrap();
    let roads = scene
        .sample_roads(Some((&synth, &mut rws)), &mut rrng)
        .unwrap();
    let (mut t0, mut t1) = (0.0f64, 60.0f64);
    for r in &runs {
        let (a, b) = scene.trip_span(r);
        t0 = t0.min(a);
        t1 = t1.max(b);
    }
    eprintln!(
        "traffic window: {} vehicles over [{t0:.1}, {t1:.1}] s",
        runs.len()
    );
    g.bench_function("traffic_60s_1500vph", |b| {
        b.iter(|| {
            scene
                .solve(
                    &runs,
                    &roads,
                    None,
                    t0,
                    t1 - t0,
                    SolverOptions::default(),
                    &mut NoSink,
                    |_| {},
                )
                .unwrap()
        })
    });
    let storm = scene
        .sample_storm(&mut stream(3, 0, Purpose::HurricaneHazard, 0))
        .unwrap();
    let passage = scene.passage(&storm.storm, Some(1800.0)).unwrap();
    g.bench_function("hurricane_wind_30min", |b| {
        b.iter(|| {
            scene
                .hurricane_wind(&passage, &mut stream(3, 0, Purpose::HurricaneField, 0))
                .unwrap()
        })
    });
    g.finish();
    // The target: the default bridge with 40 modes, the solve alone.
    {
        let mut g = c.benchmark_group("scene_40_modes");
        g.sample_size(10);
        let path = study();
        let text =
            std::fs::read_to_string(&path)
                .unwrap()
                .replacen("\nmodes = 30", "\nmodes = 40", 1);
        assert!(text.contains("\nmodes = 40"));
        let raw = parse_raw(&path, &text).unwrap();
        let plan = stormlife::study::physics::resolve_scene(
            &raw,
            raw.seed(None),
            None,
            &stormlife::study::Ctx::root(&path),
        )
        .unwrap();
        let scene40 = Scene::from_plan(&plan, &path, text).unwrap();
        assert_eq!(scene40.deck.modes(), 40);
        assert_eq!(scene40.deck.details(), 3);
        let synth40 = scene40.road_synthesizer(RoadClass::Good).unwrap();
        let roads = scene40
            .sample_roads(Some((&synth40, &mut synth40.workspace())), &mut rrng)
            .unwrap();
        let class = scene40
            .plan
            .vehicles
            .as_ref()
            .unwrap()
            .class("hs20")
            .unwrap();
        for wind_mps in [0.0, 20.0] {
            let run = scene40
                .single_run(
                    &class.vehicle,
                    (wind_mps > 0.0).then_some(class.curves.as_ref()).flatten(),
                    0,
                    speed,
                    scene40.plan.approach_m / speed,
                )
                .unwrap();
            let (t0, t1) = scene40.trip_span(&run);
            let record = (wind_mps > 0.0).then(|| {
                let f = scene40
                    .stationary_field(wind_mps, t1 - t0, WindSide::TowardPositiveY)
                    .unwrap();
                let mut rec = f.record();
                f.sample_into(t0, &mut rng, &mut f.workspace(), &mut rec)
                    .unwrap();
                scene40.deck_aero(WindSide::TowardPositiveY).unwrap();
                rec
            });
            let solve = || {
                scene40
                    .solve(
                        std::slice::from_ref(&run),
                        &roads,
                        record.as_ref(),
                        t0,
                        t1 - t0,
                        SolverOptions::default(),
                        &mut NoSink,
                        |_| {},
                    )
                    .unwrap()
            };
            let r = solve();
            eprintln!(
                "40 modes, wind {wind_mps} m/s: {} steps of {:.4e} s, loop {:.1} ms ({:.0} steps/s)",
                r.steps,
                r.dt_s,
                r.loop_time.as_secs_f64() * 1e3,
                r.steps as f64 / r.loop_time.as_secs_f64()
            );
            g.throughput(Throughput::Elements(r.steps));
            let name = if wind_mps > 0.0 {
                "hs20_crossing_40_modes_wind_20mps"
            } else {
                "hs20_crossing_40_modes"
            };
            g.bench_function(name, |b| b.iter(solve));
        }
        g.finish();
    }
}

criterion_group!(benches, scene);
criterion_main!(benches);
