//! Buffeting of a single mode: time-domain variance against the frequency-domain integral.
//!
//! Reference: random-vibration theory of a linear SDOF (Davenport 1962; Simiu & Scanlan 1996,
//! §6.3): σ_q² = ∫₀^∞ |H(ω)|² S_Q(ω) dω, H = 1/(ω_n² − ω² + iωc), with the quasi-steady
//! buffeting force of METHOD.md §4 under fully coherent turbulence,
//! Q(t) = ½ρUB[2C_L u + (C_L′ + C_D D/B) w]·∫φ dx, so
//! S_Q = (½ρUB ∫φ)²[4C_L² S_u + (C_L′ + C_D D/B)² S_w] (u, w independent), and c the structural
//! plus quasi-steady aerodynamic damping 2ζω_n + ½ρUB(C_L′ + C_D D/B)∫φ² (H1* of METHOD.md §4).
//! Spectra: Kaimal u and Panofsky w at z = 50 m, U = 25 m/s, z₀ = 3 mm (METHOD.md §5).
//! Setup: one vertical sine mode of a 300 m deck (0.3 Hz, ζ = 0.5 %, m̄ = 20 t/m) on 31
//! nodes; 24 independent records of 3600 s at Δt = 0.1 s (spectral representation, oracle
//! `gaussian_process`), each through the nodal wind path → modal forces → the exact-recurrence
//! passage solver; the first 300 s (12 decay times) are dropped.
//! Tolerance: 4.5 standard errors of the mean of the 24 record variances (s.e. from their
//! spread); the discretisation bias (piecewise-linear forcing at 0.1 s, Δf = 1.4e-4 Hz
//! against a half-power bandwidth of 0.013 Hz) is below 1e-3 and ignored.

use std::f64::consts::PI;
use stormlife::aero::{Coupling, FlutterDerivatives, SectionCoefficients, WindSide};
use stormlife::dynamics::oracle::{gaussian_process, sdof_variance, simply_supported_deck};
use stormlife::dynamics::{
    DeckAero, ModalWind, NodalWind, PassageOptions, StressRecorder, solve_passage,
};
use stormlife::random::{Purpose, stream};

#[test]
fn buffeting_single_mode_variance_vs_frequency_domain() {
    let (l, mass) = (300.0, 20_000.0);
    let wn = 2.0 * PI * 0.3;
    // EI from ω₁ = (π/L)²√(EI/m̄).
    let ei = (wn / (PI / l).powi(2)).powi(2) * mass;
    let mut deck = simply_supported_deck(l, ei, mass, 1, 31, 20.0);
    deck.damping_ratio = vec![0.005];
    let section = SectionCoefficients {
        width_m: 20.0,
        depth_m: 3.0,
        drag: 0.1,
        lift: 0.1,
        moment: 0.02,
        drag_slope: 0.0,
        lift_slope: 4.0,
        moment_slope: 1.0,
    };
    let aero = DeckAero::new(
        &deck,
        section,
        WindSide::TowardPositiveY,
        Some((
            FlutterDerivatives::QuasiSteady(section),
            Coupling::ModeByMode,
        )),
        80.0,
    )
    .unwrap();
    let (u_mean, z, z0): (f64, f64, f64) = (25.0, 50.0, 0.003);
    let ustar = 0.4 * u_mean / (z / z0).ln();
    let kaimal = |n: f64| {
        let f = n * z / u_mean;
        200.0 * f / (1.0 + 50.0 * f).powf(5.0 / 3.0) * ustar * ustar / n
    };
    let panofsky = |n: f64| {
        let f = n * z / u_mean;
        6.0 * f / (1.0 + 4.0 * f).powi(2) * ustar * ustar / n
    };
    // Frequency domain.
    let rho = 1.225;
    let a = (2.0 / (mass * l)).sqrt();
    let int_phi = a * 2.0 * l / PI;
    let int_phi2 = 1.0 / mass;
    let cw = section.lift_slope + section.drag * section.depth_m / section.width_m;
    let half = 0.5 * rho * u_mean * section.width_m;
    let c_total = 2.0 * 0.005 * wn + half * cw * int_phi2;
    let zeta_total = c_total / (2.0 * wn);
    let s_q = |w: f64| {
        let n = w / (2.0 * PI);
        (half * int_phi).powi(2) * (4.0 * section.lift.powi(2) * kaimal(n) + cw * cw * panofsky(n))
            / (2.0 * PI)
    };
    let var_q = sdof_variance(wn, zeta_total, s_q, 1e-4, 60.0, 200_000);
    // Midspan stress per unit q → σ variance.
    let s_mid = deck.stress_mpa[0];
    let theory = s_mid * s_mid * var_q;
    // Time domain.
    let (dt, n_steps, nodes) = (0.1, 36_000, deck.nodes());
    let records = 24;
    let mut variances = Vec::with_capacity(records);
    for r in 0..records {
        let mut rng = stream(7, r as u64, Purpose::EverydayWind, 0);
        let u = gaussian_process(kaimal, dt, n_steps, &mut rng);
        let w = gaussian_process(panofsky, dt, n_steps, &mut rng);
        let spread = |x: &[f64]| {
            x.iter()
                .flat_map(|v| std::iter::repeat_n(*v, nodes))
                .collect::<Vec<_>>()
        };
        let (um, wm) = (spread(&u), spread(&w));
        let mean = vec![u_mean; n_steps * nodes];
        let nodal = NodalWind {
            t0_s: 0.0,
            dt_s: dt,
            nodes,
            mean_mps: &mean,
            u_mps: &um,
            w_mps: &wm,
            vehicle_u_mps: None,
        };
        let modal = ModalWind::from_nodal(&nodal, &aero, &deck).unwrap();
        let mut rec = StressRecorder::default();
        let options = PassageOptions {
            dt_s: Some(dt),
            ..PassageOptions::default()
        };
        let report = solve_passage(
            &deck,
            &aero,
            &modal,
            0.0,
            dt * (n_steps - 1) as f64,
            options,
            &mut rec,
        )
        .unwrap();
        assert_eq!(report.steps as usize, n_steps - 1);
        let x: Vec<f64> = rec.detail(0).into_iter().skip(3000).collect();
        let m = x.iter().sum::<f64>() / x.len() as f64;
        variances.push(x.iter().map(|v| (v - m).powi(2)).sum::<f64>() / (x.len() - 1) as f64);
    }
    let mean_var = variances.iter().sum::<f64>() / records as f64;
    let sd = (variances
        .iter()
        .map(|v| (v - mean_var).powi(2))
        .sum::<f64>()
        / (records - 1) as f64)
        .sqrt();
    let se = sd / (records as f64).sqrt();
    eprintln!(
        "σ² time domain {mean_var:.5e} ± {se:.2e} (s.e.), frequency domain {theory:.5e} MPa²"
    );
    assert!(
        se < 0.06 * theory,
        "the test must be sharp: s.e. {se} vs {theory}"
    );
    assert!(
        (mean_var - theory).abs() < 4.5 * se,
        "time domain {mean_var} ± {se} vs frequency domain {theory} MPa²"
    );
}
