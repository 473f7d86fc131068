//! Benchmarks of the coupled solver (issue #5 performance targets).
//!
//! * `hs20_crossing_40_modes`: one HS20 (11 DOF, 6 wheels) crossing a synthetic 678 m deck
//!   with 40 modes (0.2–3 Hz) and 3 details at 25 m/s on a sampled road, Δt from the axle-hop
//!   modes (T_min/20); without wind, and with a 20 m/s mean wind (modal buffeting forces,
//!   quasi-steady self-excited terms mode by mode, Baker wind on the truck). Target ≥ 200 000
//!   steps/s.
//! * `hurricane_8h_wind_only_40_modes`: an 8-hour passage with Ū(t) rising to 40 m/s and back,
//!   modal wind forces given on a 0.25 s grid, 40 modes, exact-recurrence solver at 20, 8 and
//!   4 steps per period of the highest mode (4 is the default, with the sinks refining sampled
//!   peaks; 15, 6 and 3 sub-steps per 0.25 s, 1.73 M, 0.69 M and 0.35 M steps);
//!   `default_spectrum_sink`: the solver's default step (3 per period) streaming into the life
//!   cycle's rainflow sink (`SpectrumSink`, 3 details), the storms' time loop as run.
//!
//! * `hurricane_8h_modal_synthesis_40_modes`: issue #5's case, an 8-hour hurricane passage with
//!   the bridge closed (wind only), 40 modes, synthesis included. The deck is the synthetic
//!   678 m Luling-like deck above (spans 151 + 372 + 155 m of studies/luling.toml, 121 nodes);
//!   the passage is a Holland storm at the Luling site (latitude 29.93°, axis 15°, deck 50 m,
//!   eye 5 km off: Ū spans the full factor 10) on the 0.25 s, 1.9 Hz grid of the wind
//!   section; the forces Q = Φᵀ F are synthesised in modal coordinates
//!   (`HurricaneForcing`, built once per study and excluded), then solved by
//!   `solve_modal_passage`. `synthesis` is the forcing alone. Target: full < 0.25 s.
//!   `damage_convergence` prints the rainflow Miner sums against the solver step (the table
//!   in `PassageOptions`' doc).
//! * `fryba_moving_force_20_modes`: the moving force of tests/dynamics_fryba.rs (α = 0.5), for
//!   the comparison with OpenSees (scripts/opensees_moving_load.py).
//!
//! Each group also prints the on-CPU time per call (the machine is shared; wall-clock figures
//! include waiting for a core).
//!
//! Run: `cargo bench --bench dynamics -- --warm-up-time 1 --measurement-time 5`.

use criterion::{Criterion, criterion_group, criterion_main};
use std::f64::consts::PI;
use stormlife::aero::{
    Coupling, FlutterDerivatives, SectionCoefficients, VehicleAeroCurves, WindSide,
};
use stormlife::dynamics::oracle::{
    gaussian_process, synthetic_cable_stayed_deck, synthetic_deck_section,
};
use stormlife::dynamics::{
    CoupledSolver, DeckAero, ForcingSettings, HurricaneForcing, LocalStress, LocalSurface,
    ModalPassage, ModalWind, PassageOptions, RoadTrack, SolverOptions, StressSink, VehicleRun,
    WindInput, solve_modal_passage, solve_passage,
};
use stormlife::fatigue::sinks::{MinerSums, SpectrumSink};
use stormlife::fields::csd::SynthesisGrid;
use stormlife::fields::hurricane::{Asymmetry, Inflow, PassageModel, Storm};
use stormlife::fields::spectra::{SpectrumModel, Turbulence};
use stormlife::random::{Purpose, stream};
use stormlife::vehicles::{Builtin, Direction};

/// A sink doing the work a streaming rainflow front end does per step: track extremes.
struct Extremes(Vec<f64>);

impl StressSink for Extremes {
    #[inline]
    fn push(&mut self, _t: f64, s: &[f64]) {
        for (m, v) in self.0.iter_mut().zip(s) {
            *m = m.max(v.abs());
        }
    }
}

/// On-CPU time of the calling thread (ns), from Linux's /proc/thread-self/schedstat (first
/// field): the machine is shared, so wall-clock figures include time spent waiting for a
/// core; this one does not. `None` where the file is missing.
fn thread_cpu_ns() -> Option<u64> {
    std::fs::read_to_string("/proc/thread-self/schedstat")
        .ok()?
        .split_whitespace()
        .next()?
        .parse()
        .ok()
}

/// Print the mean on-CPU time of `f` over `n` calls, with the steps it takes per call.
fn on_cpu(name: &str, n: u32, steps: u64, mut f: impl FnMut()) {
    f();
    let (Some(a), w) = (thread_cpu_ns(), std::time::Instant::now()) else {
        return;
    };
    for _ in 0..n {
        f();
    }
    let Some(b) = thread_cpu_ns() else { return };
    let per = (b - a) as f64 / n as f64 * 1e-9;
    let wall = w.elapsed().as_secs_f64() / n as f64;
    eprintln!(
        "{name}: on-CPU {:.2} ms per call ({:.0} steps/s on-CPU); wall {:.2} ms; {steps} steps",
        per * 1e3,
        steps as f64 / per,
        wall * 1e3
    );
}

fn section() -> SectionCoefficients {
    synthetic_deck_section()
}

/// A "good" road (Cai group class, φ(n₀) = 8e-6 m³/cycle at n₀ = 1/2π, n⁻², 0.01–3 cycle/m)
/// sampled every 0.05 m from −60 m to 740 m.
fn road() -> RoadTrack {
    let dx = 0.05;
    let n = 16_000;
    let n0 = 1.0 / (2.0 * PI);
    // gaussian_process works in "time": a wavenumber PSD per cycle/m is the same thing.
    let psd = |k: f64| {
        if (0.01..=3.0).contains(&k) {
            8e-6 * (k / n0).powi(-2)
        } else {
            0.0
        }
    };
    let mut rng = stream(1, 0, Purpose::Road, 0);
    RoadTrack {
        x0_m: -60.0,
        dx_m: dx,
        elevation_m: gaussian_process(psd, dx, n, &mut rng),
        slope: None,
    }
}

/// Two local surfaces on details 0 and 1 at mid-deck, centred on the wheel line `y_m`: a
/// smooth bump 0.4 MPa/kN deep on a 257 × 41 grid over 11.6 × 3.0 m (the default study's
/// rib-to-deck surface has that size and depth).
fn local_surfaces(deck: &stormlife::structure::ModalDeck, y_m: f64) -> LocalStress {
    let grid_x_m: Vec<f64> = (0..257).map(|i| 0.2 + 11.6 * i as f64 / 256.0).collect();
    let grid_y_m: Vec<f64> = (0..41).map(|j| 0.3 + 3.0 * j as f64 / 40.0).collect();
    let mut mpa_per_n = Vec::with_capacity(257 * 41);
    for &v in &grid_y_m {
        for &u in &grid_x_m {
            mpa_per_n.push(
                -4e-4 * (-((u - 6.0) / 0.2_f64).powi(2) - ((v - 1.8) / 0.3_f64).powi(2)).exp(),
            );
        }
    }
    let surface = |detail| LocalSurface {
        detail,
        station_m: 0.5 * deck.length_m(),
        y_m,
        panel_x_m: 6.0,
        panel_y_m: 1.8,
        grid_x_m: grid_x_m.clone(),
        grid_y_m: grid_y_m.clone(),
        mpa_per_n: mpa_per_n.clone(),
    };
    LocalStress {
        surfaces: vec![surface(0), surface(1)],
        max_travel_per_step_m: 0.046,
    }
}

fn crossing(c: &mut Criterion) {
    let deck = synthetic_cable_stayed_deck(40);
    let truck = Builtin::Hs20.build().unwrap();
    let curves = VehicleAeroCurves::builtin().unwrap();
    let lorry = VehicleAeroCurves::find(&curves, "lorry").unwrap();
    let roads = [road()];
    let speed = 25.0;
    let run = VehicleRun {
        vehicle: &truck,
        curves: Some(&lorry),
        entry_time_s: 2.0,
        speed_mps: speed,
        direction: Direction::Forward,
        lane_y_m: 3.6,
        approach_m: 50.0,
        left_track: 0,
        right_track: 0,
    };
    let duration = (50.0 + 678.0 + truck.wheelbase_m() + 50.0) / speed;
    let mut group = c.benchmark_group("hs20_crossing_40_modes");
    group.sample_size(20);
    let mut solver = CoupledSolver::new(
        &deck,
        &[run],
        &roads,
        None,
        0.0,
        duration,
        SolverOptions::default(),
    )
    .unwrap();
    let steps = solver.steps();
    eprintln!("crossing: {steps} steps of {:.3e} s", solver.dt_s());
    group.throughput(criterion::Throughput::Elements(steps));
    on_cpu("hs20_crossing_40_modes/no_wind", 20, steps, || {
        let mut sink = Extremes(vec![0.0; 3]);
        solver.run(&mut sink, |_| {}).unwrap();
    });
    group.bench_function("no_wind", |b| {
        b.iter(|| {
            let mut sink = Extremes(vec![0.0; 3]);
            solver.run(&mut sink, |_| {}).unwrap()
        })
    });
    // The same crossing with two local deck details (issue #18): surfaces of the default
    // study's size (257 × 41 tyre positions) under the right wheel line, at the same step, so
    // the difference is the local term's cost per step (target: at most 25 % more).
    let local = local_surfaces(&deck, 3.6 - 1.1);
    let mut with_local = CoupledSolver::new(
        &deck,
        &[run],
        &roads,
        None,
        0.0,
        duration,
        SolverOptions {
            dt_s: Some(solver.dt_s()),
            ..SolverOptions::default()
        },
    )
    .unwrap();
    with_local.set_local(&local).unwrap();
    group.bench_function("no_wind_two_local_details", |b| {
        b.iter(|| {
            let mut sink = Extremes(vec![0.0; 3]);
            with_local.run(&mut sink, |_| {}).unwrap()
        })
    });
    // With wind: 20 m/s mean, modal buffeting forces on a 0.1 s grid.
    let s = section();
    let aero = DeckAero::new(
        &deck,
        s,
        WindSide::TowardPositiveY,
        Some((FlutterDerivatives::QuasiSteady(s), Coupling::ModeByMode)),
        120.0,
    )
    .unwrap();
    let grid = (duration / 0.1) as usize + 2;
    let mut rng = stream(2, 0, Purpose::EverydayWind, 0);
    let mut force = vec![0.0; grid * 40];
    for i in 0..40 {
        let q = gaussian_process(|n| 50.0 / (1.0 + 10.0 * n).powi(2), 0.1, grid, &mut rng);
        for k in 0..grid {
            force[k * 40 + i] = q[k];
        }
    }
    let modal = ModalWind {
        t0_s: 0.0,
        dt_s: 0.1,
        modes: 40,
        mean_mps: vec![20.0; grid],
        force,
    };
    let mut solver = CoupledSolver::new(
        &deck,
        &[run],
        &roads,
        Some((&aero, WindInput::Modal(&modal))),
        0.0,
        duration,
        SolverOptions::default(),
    )
    .unwrap();
    on_cpu("hs20_crossing_40_modes/wind_20mps", 20, steps, || {
        let mut sink = Extremes(vec![0.0; 3]);
        solver.run(&mut sink, |_| {}).unwrap();
    });
    group.bench_function("wind_20mps", |b| {
        b.iter(|| {
            let mut sink = Extremes(vec![0.0; 3]);
            solver.run(&mut sink, |_| {}).unwrap()
        })
    });
    group.finish();
}

fn hurricane(c: &mut Criterion) {
    let deck = synthetic_cable_stayed_deck(40);
    let s = section();
    let aero = DeckAero::new(
        &deck,
        s,
        WindSide::TowardPositiveY,
        Some((FlutterDerivatives::QuasiSteady(s), Coupling::ModeByMode)),
        120.0,
    )
    .unwrap();
    let (hours, grid_dt) = (8.0, 0.25);
    let duration = hours * 3600.0;
    let grid = (duration / grid_dt) as usize + 2;
    // Ū(t): a bell rising from 10 m/s to 40 m/s at mid-passage and back.
    let mean: Vec<f64> = (0..grid)
        .map(|k| {
            let t = k as f64 * grid_dt / duration - 0.5;
            10.0 + 30.0 * (-(t / 0.18).powi(2)).exp()
        })
        .collect();
    let mut rng = stream(4, 0, Purpose::HurricaneField, 0);
    let mut force = vec![0.0; grid * 40];
    for i in 0..40 {
        let q = gaussian_process(|n| 50.0 / (1.0 + 10.0 * n).powi(2), grid_dt, grid, &mut rng);
        for k in 0..grid {
            force[k * 40 + i] = q[k] * mean[k] / 40.0;
        }
    }
    let modal = ModalWind {
        t0_s: 0.0,
        dt_s: grid_dt,
        modes: 40,
        mean_mps: mean,
        force,
    };
    let mut group = c.benchmark_group("hurricane_8h_wind_only_40_modes");
    group.sample_size(10);
    for (name, spp) in [
        ("20_steps_per_period", 20.0),
        ("8_steps_per_period", 8.0),
        ("default_4_steps_per_period", 4.0),
    ] {
        let options = PassageOptions {
            steps_per_period: spp,
            ..PassageOptions::default()
        };
        let steps = (duration * 4.0 * (0.75 * spp).ceil()) as u64;
        on_cpu(&format!("hurricane_8h/{name}"), 3, steps, || {
            let mut sink = Extremes(vec![0.0; 3]);
            solve_passage(&deck, &aero, &modal, 0.0, duration, options, &mut sink).unwrap();
        });
        group.bench_function(name, |b| {
            b.iter(|| {
                let mut sink = Extremes(vec![0.0; 3]);
                solve_passage(&deck, &aero, &modal, 0.0, duration, options, &mut sink).unwrap()
            })
        });
    }
    // The life cycle's sink: rainflow per detail into range bins (issue #20, the kernels the
    // storms spend their time in: the time loop and the streaming rainflow count).
    let options = PassageOptions::default();
    let steps = (duration * 4.0 * 3.0) as u64;
    on_cpu("hurricane_8h/default_spectrum_sink", 3, steps, || {
        let mut sink = SpectrumSink::new(3);
        solve_passage(&deck, &aero, &modal, 0.0, duration, options, &mut sink).unwrap();
        sink.finish();
    });
    group.bench_function("default_spectrum_sink", |b| {
        b.iter(|| {
            let mut sink = SpectrumSink::new(3);
            solve_passage(&deck, &aero, &modal, 0.0, duration, options, &mut sink).unwrap();
            sink.finish()
        })
    });
    group.finish();
}

fn hurricane_modal(c: &mut Criterion) {
    let deck = synthetic_cable_stayed_deck(40);
    let s = section();
    let aero = DeckAero::new(
        &deck,
        s,
        WindSide::TowardPositiveY,
        Some((FlutterDerivatives::QuasiSteady(s), Coupling::ModeByMode)),
        120.0,
    )
    .unwrap();
    let model = PassageModel {
        latitude_deg: 29.93,
        air_density: 1.15,
        surface_ratio: 0.9,
        ten_minute_factor: 0.93,
        z0_m: 0.003,
        deck_height_m: 50.0,
        bridge_axis_deg: 15.0,
        inflow: Inflow::Phadke2003,
        asymmetry: Asymmetry::Phadke2003,
        boundary_layer: stormlife::fields::boundary_layer::BoundaryLayer::NONE,
    };
    let storm = Storm {
        pressure_deficit_pa: 6000.0,
        rmax_m: 35e3,
        holland_b: 1.3,
        translation_speed_mps: 6.0,
        heading_deg: 0.0,
        closest_approach_m: 5e3,
        track: None,
    };
    let turbulence = Turbulence {
        model: SpectrumModel::KaimalPanofsky,
        z_m: 50.0,
        z0_m: 0.003,
        decay_u: 10.0,
        decay_w: 8.0,
    };
    let dt = 0.25;
    let passage = model.passage(&storm, 8.0 * 3600.0, dt).unwrap();
    let steps = passage.len();
    let max = passage.mean_speed_mps.iter().copied().fold(0.0, f64::max);
    let grid = SynthesisGrid::new(dt, steps, 1.9, None).unwrap();
    let started = std::time::Instant::now();
    let forcing =
        HurricaneForcing::new(&deck, &aero, turbulence, ForcingSettings::new(grid), max).unwrap();
    let min = passage
        .mean_speed_mps
        .iter()
        .copied()
        .fold(f64::INFINITY, f64::min);
    eprintln!(
        "hurricane_modal: set-up {:.2} s (once per study); {steps} samples, Ū {min:.1}–{max:.1} m/s, speed nodes {:?}, used {:?}",
        started.elapsed().as_secs_f64(),
        forcing.speed_nodes_mps(),
        forcing.select_nodes(min, max).unwrap().speeds_mps,
    );
    let setup = ModalPassage {
        deck: &deck,
        aero: &aero,
        forcing: &forcing,
        options: PassageOptions::default(),
    };
    let mut ws = forcing.passage_workspace();
    let solver_steps = {
        let mut rng = stream(4, 0, Purpose::HurricaneField, 0);
        let mut sink = Extremes(vec![0.0; 3]);
        let r = solve_modal_passage(&setup, &passage, &mut rng, &mut ws, &mut sink).unwrap();
        eprintln!(
            "hurricane_8h_modal: solver Δt = {:.5} s (0.25 s / {:.0}), {} aero refreshes",
            r.dt_s,
            dt / r.dt_s,
            r.aero_refreshes
        );
        r.steps
    };
    let mut group = c.benchmark_group("hurricane_8h_modal_synthesis_40_modes");
    group.sample_size(10);
    on_cpu("hurricane_8h_modal/full", 3, solver_steps, || {
        let mut rng = stream(4, 0, Purpose::HurricaneField, 0);
        let mut sink = Extremes(vec![0.0; 3]);
        solve_modal_passage(&setup, &passage, &mut rng, &mut ws, &mut sink).unwrap();
    });
    group.bench_function("full", |b| {
        b.iter(|| {
            let mut rng = stream(4, 0, Purpose::HurricaneField, 0);
            let mut sink = Extremes(vec![0.0; 3]);
            solve_modal_passage(&setup, &passage, &mut rng, &mut ws, &mut sink).unwrap()
        })
    });
    let mut fws = forcing.workspace();
    let mut wind = forcing
        .sample(
            &passage,
            &mut stream(4, 0, Purpose::HurricaneField, 0),
            &mut fws,
        )
        .unwrap();
    on_cpu("hurricane_8h_modal/synthesis", 3, steps as u64, || {
        let mut rng = stream(4, 0, Purpose::HurricaneField, 0);
        forcing
            .sample_into(&passage, &mut rng, &mut fws, &mut wind)
            .unwrap();
    });
    group.bench_function("synthesis", |b| {
        b.iter(|| {
            let mut rng = stream(4, 0, Purpose::HurricaneField, 0);
            forcing
                .sample_into(&passage, &mut rng, &mut fws, &mut wind)
                .unwrap();
            wind.force[1000]
        })
    });
    group.finish();
    // The trade-offs (on-CPU only): coarser speed nodes (Lagrange r = 2, S̃_X within 4.3 %),
    // one uniformly modulated synthesis (METHOD.md §5), and the solver at the former default
    // of 20 steps per period.
    use stormlife::dynamics::modal_wind::{SpeedInterpolation, SpeedModel};
    for (name, speed, spp) in [
        (
            "default_nodes_20spp",
            ForcingSettings::new(grid).speed,
            20.0,
        ),
        (
            "lagrange_r2_20spp",
            SpeedModel::Evolutionary {
                interpolation: SpeedInterpolation::Lagrange,
                node_ratio: 2.0,
                lowest_node_mps: 2.0,
            },
            20.0,
        ),
        (
            "lagrange_r2_8spp",
            SpeedModel::Evolutionary {
                interpolation: SpeedInterpolation::Lagrange,
                node_ratio: 2.0,
                lowest_node_mps: 2.0,
            },
            8.0,
        ),
        (
            "uniformly_modulated_8spp",
            SpeedModel::UniformlyModulated { reference_mps: max },
            8.0,
        ),
    ] {
        let settings = ForcingSettings {
            speed,
            ..ForcingSettings::new(grid)
        };
        let forcing = HurricaneForcing::new(&deck, &aero, turbulence, settings, max).unwrap();
        let setup = ModalPassage {
            deck: &deck,
            aero: &aero,
            forcing: &forcing,
            options: PassageOptions {
                steps_per_period: spp,
                ..PassageOptions::default()
            },
        };
        let mut ws = forcing.passage_workspace();
        eprintln!(
            "hurricane_8h_modal/{name}: speed nodes used {:?}",
            forcing.select_nodes(min, max).unwrap().speeds_mps.len()
        );
        on_cpu(
            &format!("hurricane_8h_modal/{name}"),
            3,
            (8.0 * 3600.0 * 4.0 * (0.75 * spp).ceil()) as u64,
            || {
                let mut rng = stream(4, 0, Purpose::HurricaneField, 0);
                let mut sink = Extremes(vec![0.0; 3]);
                solve_modal_passage(&setup, &passage, &mut rng, &mut ws, &mut sink).unwrap();
            },
        );
    }
    damage_convergence(&deck, &aero, &forcing, &passage);
}

/// Rainflow Miner sums Σ n S^m (m = 3, 5) of the three details against the solver's steps per
/// period of the highest mode, on the benchmark's passage for four seeds: the table in
/// `PassageOptions`' doc. Relative to 40 steps per period (30 sub-steps per 0.25 s).
fn damage_convergence(
    deck: &stormlife::structure::ModalDeck,
    aero: &DeckAero,
    forcing: &HurricaneForcing,
    passage: &stormlife::fields::hurricane::Passage,
) {
    let mut ws = forcing.passage_workspace();
    let seeds = 4u64;
    let mut run = |spp: f64, seed: u64| {
        let setup = ModalPassage {
            deck,
            aero,
            forcing,
            options: PassageOptions {
                steps_per_period: spp,
                min_steps_per_period: 2.0,
                ..PassageOptions::default()
            },
        };
        let mut rng = stream(4, seed, Purpose::HurricaneField, 0);
        let mut sink = MinerSums::new(3, &[3.0, 5.0]);
        let r = solve_modal_passage(&setup, passage, &mut rng, &mut ws, &mut sink).unwrap();
        (r.dt_s, sink.finish())
    };
    let reference: Vec<Vec<f64>> = (0..seeds).map(|seed| run(40.0, seed).1).collect();
    eprintln!(
        "hurricane_8h_modal/damage_convergence: Σ n S^m relative to 40 steps per period, worst of 3 details × {seeds} seeds"
    );
    for spp in [20.0, 12.0, 8.0, 6.0, 4.0, 3.0, 2.0] {
        let mut worst = [0.0f64; 2];
        let mut mean = [0.0f64; 2];
        let mut dt = 0.0;
        for (seed, reference) in reference.iter().enumerate() {
            let (step, sums) = run(spp, seed as u64);
            dt = step;
            for (k, (a, b)) in sums.iter().zip(reference).enumerate() {
                let rel = a / b - 1.0;
                worst[k % 2] = worst[k % 2].max(rel.abs());
                mean[k % 2] += rel / (3 * seeds) as f64;
            }
        }
        eprintln!(
            "  {spp:>4} spp (Δt = 0.25/{:.0} s, {:.1} per period): m = 3 worst {:.3} % mean {:+.3} %; m = 5 worst {:.3} % mean {:+.3} %",
            0.25 / dt,
            1.0 / (3.0 * dt),
            100.0 * worst[0],
            100.0 * mean[0],
            100.0 * worst[1],
            100.0 * mean[1],
        );
    }
}

/// The moving force of tests/dynamics_fryba.rs (α = 0.5, 20 modes, default step T₂₀/20,
/// 11 200 steps), for the comparison with OpenSees (scripts/opensees_moving_load.py).
fn moving_force(c: &mut Criterion) {
    use stormlife::dynamics::oracle::simply_supported_deck;
    use stormlife::vehicles::VehicleSpec;
    let (l, ei, m, p) = (30.0, 1e10, 5000.0, 1e5);
    let deck = simply_supported_deck(l, ei, m, 20, 121, 10.0);
    let force = VehicleSpec::MovingForce {
        name: "p".into(),
        source: "bench".into(),
        load_n: p,
    }
    .build()
    .unwrap();
    let w1 = deck.omega_rad_s[0];
    let v = 0.5 * w1 * l / PI;
    let run = VehicleRun {
        vehicle: &force,
        curves: None,
        entry_time_s: 0.0,
        speed_mps: v,
        direction: Direction::Forward,
        lane_y_m: 0.0,
        approach_m: 0.0,
        left_track: 0,
        right_track: 0,
    };
    let roads = [RoadTrack::flat()];
    let duration = l / v + 2.0 * PI / w1;
    let mut solver = CoupledSolver::new(
        &deck,
        &[run],
        &roads,
        None,
        0.0,
        duration,
        SolverOptions::default(),
    )
    .unwrap();
    let steps = solver.steps();
    on_cpu("fryba_moving_force_20_modes", 20, steps, || {
        let mut sink = Extremes(vec![0.0; 1]);
        solver.run(&mut sink, |_| {}).unwrap();
    });
    let mut group = c.benchmark_group("fryba_moving_force_20_modes");
    group.throughput(criterion::Throughput::Elements(steps));
    group.bench_function("alpha_0_5", |b| {
        b.iter(|| {
            let mut sink = Extremes(vec![0.0; 1]);
            solver.run(&mut sink, |_| {}).unwrap()
        })
    });
    group.finish();
}

criterion_group!(benches, crossing, hurricane, hurricane_modal, moving_force);
criterion_main!(benches);
