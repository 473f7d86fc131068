//! Field synthesis benchmarks (issue #3 performance targets).
//!
//! * `stationary_64pt_2^16`: a stationary u, w field at 64 deck points, 2^16 steps, after
//!   factorisation: `synthesis` (both components) against `ffts_only` (the 2 × 32 inverse FFTs
//!   of length 2^16 that it needs), in the same group. Target: synthesis within 3× the FFTs.
//! * `hurricane_8h_4hz_64pt`: one 8-hour passage at 4 Hz for 64 points × (u, w): the Holland
//!   passage, the speed-node factor tables and the evolutionary synthesis (`full`), and the
//!   synthesis alone with the tables built once (`synthesis`). Target: full < 5 s.
//!
//! Run: `cargo bench --bench fields -- --warm-up-time 1 --measurement-time 5`.

use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use stormlife::fields::csd::{DEFAULT_NODES_PER_DECADE, SynthesisGrid};
use stormlife::fields::evolutionary::{DEFAULT_SPEED_RATIO, EvolutionaryWind};
use stormlife::fields::hurricane::{Asymmetry, Inflow, PassageModel, Storm};
use stormlife::fields::spectra::{SpectrumModel, Turbulence};
use stormlife::fields::stationary::StationaryWind;
use stormlife::random::{Purpose, stream};

fn turbulence() -> Turbulence {
    Turbulence {
        model: SpectrumModel::KaimalPanofsky,
        z_m: 50.0,
        z0_m: 0.003,
        decay_u: 10.0,
        decay_w: 8.0,
    }
}

fn deck() -> Vec<f64> {
    (0..64).map(|i| 678.0 * i as f64 / 63.0).collect()
}

fn stationary(c: &mut Criterion) {
    let x = deck();
    let steps = 1 << 16;
    let grid = SynthesisGrid::new(0.25, steps, 1.9, None).expect("grid");
    let field =
        StationaryWind::new(&x, turbulence(), 30.0, grid, DEFAULT_NODES_PER_DECADE).expect("field");
    let mut ws = field.workspace();
    let mut fft_ws = field.synthesizer().workspace();
    let (mut u, mut w) = (vec![0.0; 64 * steps], vec![0.0; 64 * steps]);
    let mut rng = stream(1, 0, Purpose::EverydayWind, 0);
    let mut g = c.benchmark_group("stationary_64pt_2^16");
    g.sample_size(10);
    g.bench_function("synthesis", |b| {
        b.iter(|| {
            field
                .sample(&mut rng, &mut ws, &mut u, &mut w)
                .expect("sample");
            black_box(u[12345] + w[54321])
        })
    });
    g.bench_function("ffts_only", |b| {
        b.iter(|| {
            // u and w: ⌈64/2⌉ complex FFTs each.
            field.synthesizer().fft_only(&mut fft_ws);
            field.synthesizer().fft_only(&mut fft_ws);
            black_box(&fft_ws);
        })
    });
    g.finish();
}

fn hurricane(c: &mut Criterion) {
    let x = deck();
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
        // The eye passes 5 km from the site: Ū(t) spans a factor > 10 (calm eye to eyewall),
        // the widest speed range and so the most speed nodes (the floor at 0.1 max Ū).
        closest_approach_m: 5e3,
        track: None,
    };
    let dt = 0.25;
    let run_setup = || {
        let passage = model.passage(&storm, 8.0 * 3600.0, dt).expect("passage");
        let steps = passage.len();
        let grid = SynthesisGrid::new(dt, steps, 1.9, None).expect("grid");
        let max = passage.mean_speed_mps.iter().copied().fold(0.0, f64::max);
        let min = passage
            .mean_speed_mps
            .iter()
            .copied()
            .fold(f64::INFINITY, f64::min);
        let field = EvolutionaryWind::new(
            &x,
            turbulence(),
            grid,
            min,
            max,
            DEFAULT_SPEED_RATIO,
            DEFAULT_NODES_PER_DECADE,
        )
        .expect("field");
        (passage, field)
    };
    let (passage, field) = run_setup();
    let steps = passage.len();
    let (mut u, mut w) = (vec![0.0; 64 * steps], vec![0.0; 64 * steps]);
    let mut ws = field.workspace();
    let mut g = c.benchmark_group("hurricane_8h_4hz_64pt");
    g.sample_size(10);
    g.bench_function("full", |b| {
        b.iter(|| {
            let (passage, field) = run_setup();
            let mut ws = field.workspace();
            let mut rng = stream(1, 0, Purpose::HurricaneField, 0);
            field
                .sample(&passage.mean_speed_mps, &mut rng, &mut ws, &mut u, &mut w)
                .expect("sample");
            black_box(u[1000] + w[2000])
        })
    });
    g.bench_function("synthesis", |b| {
        b.iter(|| {
            let mut rng = stream(1, 0, Purpose::HurricaneField, 0);
            field
                .sample(&passage.mean_speed_mps, &mut rng, &mut ws, &mut u, &mut w)
                .expect("sample");
            black_box(u[1000] + w[2000])
        })
    });
    g.finish();
    eprintln!(
        "hurricane: {} steps, {} speed nodes ({:.1}–{:.1} m/s), FFT length {}",
        steps,
        field.speed_nodes_mps().len(),
        field.speed_nodes_mps()[0],
        field.speed_nodes_mps()[field.speed_nodes_mps().len() - 1],
        field.synthesizer().grid().period_len
    );
}

criterion_group!(benches, stationary, hurricane);
criterion_main!(benches);
