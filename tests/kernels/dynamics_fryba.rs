//! Moving constant force on a simply supported beam against Frýba's series solution.
//!
//! Reference: Frýba (1999), "Vibration of solids and structures under moving loads", §1.3:
//! the undamped modal series of a constant force P crossing at speed V; the
//! dynamic amplification δ = max_t |w(L/2, t)| / (PL³/48EI) depends only on the speed
//! parameter α = πV/(ω₁L).
//! Setup: L = 30 m, EI = 1e10 N·m², m̄ = 5000 kg/m, P = 100 kN; the engine uses 20 exact sine
//! modes on 121 Hermite nodes, Newmark at its default step (T₂₀/20 = T₁/8000); the oracle
//! sums 200 terms and maximises in continuous time.
//! Tolerance 1e-3 (the issue's): modal truncation at 20 modes is 4e-5 of the static
//! deflection (Σ_{j>20} j⁻⁴ over Σ j⁻⁴), Newmark's phase error on mode 1 over the crossing is
//! 2π·(L/V)/T₁·(ω₁Δt)²/12 < 1e-6, and sampling the maximum at T₁/8000 loses < 1e-6.

use crate::common;

use std::f64::consts::PI;
use stormlife::dynamics::oracle::{fryba_amplification, simply_supported_deck};
use stormlife::dynamics::{RoadTrack, SolverOptions};
use stormlife::vehicles::VehicleSpec;

fn engine_amplification(alpha: f64) -> (f64, u64) {
    let (l, ei, m, p) = (30.0, 1e10, 5000.0, 1e5);
    let deck = simply_supported_deck(l, ei, m, 20, 121, 10.0);
    let force = VehicleSpec::MovingForce {
        name: "p".into(),
        source: "test".into(),
        load_n: p,
    }
    .build()
    .unwrap();
    let w1 = deck.omega_rad_s[0];
    let v = alpha * w1 * l / PI;
    let t1 = 2.0 * PI / w1;
    let runs = [common::run(&force, v, 0.0)];
    let tr = common::trace(
        &deck,
        &runs,
        &[RoadTrack::flat()],
        l / v + t1,
        SolverOptions::default(),
        l / 2.0,
    );
    let wmax = tr.w.iter().fold(0.0f64, |a, w| a.max(w.abs()));
    (wmax / (p * l.powi(3) / (48.0 * ei)), tr.report.steps)
}

#[test]
fn moving_force_fryba_alpha_0_2() {
    let (engine, steps) = engine_amplification(0.2);
    let oracle = fryba_amplification(0.2, 200, 1.0);
    assert!(
        (engine - oracle).abs() < 1e-3,
        "engine {engine} vs Frýba {oracle}"
    );
    // Crossing 2.5 T₁ + 1 T₁ of free vibration at T₁/8000: 28 000 steps.
    assert_eq!(steps, 28_000);
}

#[test]
fn moving_force_fryba_alpha_0_5() {
    let (engine, steps) = engine_amplification(0.5);
    let oracle = fryba_amplification(0.5, 200, 1.0);
    eprintln!("alpha 0.5: engine {engine:.7} ({steps} steps) vs Frýba {oracle:.7}");
    assert!(
        (engine - oracle).abs() < 1e-3,
        "engine {engine} vs Frýba {oracle}"
    );
    // A real dynamic effect (the series gives δ = 1.7054 here), not the quasi-static 1.
    assert!(oracle > 1.5, "{oracle}");
}
