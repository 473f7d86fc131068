//! A sprung mass crossing a simply supported beam against an independent high-order solution
//! of the same equations.
//!
//! Reference case: the sprung-mass example of Yang & Yau (1997, "Vehicle–bridge interaction
//! element for dynamic analysis", J. Struct. Eng. 123(11)) as recalled: L = 25 m,
//! E = 2.943e10 Pa, I = 3.81 m⁴, m̄ = 2303 kg/m, M_v = 5750 kg, k_v = 1595 kN/m, no damping,
//! V = 100 km/h. The reference solution is `oracle::sprung_mass_rk4`: analytic sine modes,
//! first-order form, classical RK4 at Δt = 2e-6 s (its error, O((ω₅Δt)⁴) ≈ 1e-9, is far below
//! the engine's). The engine: the same 5 modes sampled on 101 Hermite nodes, Newmark with the
//! contact forces condensed.
//! Tolerance: Newmark is second order, so the engine is run at its default step (T₅/20) and
//! at half of it; the half-step error of the midspan deflection must be ≈ ¼ of the full-step
//! one (ratio in 0.15–0.35, an observed order of 1.5–2.7) and both deflection and mass
//! displacement errors below 5e-4 of their peaks, the size of the period error (ω₁Δt)²/12
//! accumulated over the crossing.

use crate::common;

use stormlife::dynamics::oracle::{SprungMassCase, simply_supported_deck, sprung_mass_rk4};
use stormlife::dynamics::{RoadTrack, SolverOptions};
use stormlife::vehicles::Builtin;

#[test]
fn sprung_mass_yang_yau_vs_rk4() {
    let case = SprungMassCase {
        span_m: 25.0,
        ei_nm2: 2.943e10 * 3.81,
        mass_kg_per_m: 2303.0,
        damping_ratio: 0.0,
        vehicle_mass_kg: 5750.0,
        stiffness_n_per_m: 1595e3,
        damping_ns_per_m: 0.0,
        speed_mps: 100.0 / 3.6,
        modes: 5,
    };
    let every = 50;
    let reference = sprung_mass_rk4(&case, 2e-6, every);
    let deck = simply_supported_deck(
        case.span_m,
        case.ei_nm2,
        case.mass_kg_per_m,
        case.modes,
        101,
        10.0,
    );
    let vehicle = Builtin::SprungMass.build().unwrap();
    let crossing = case.span_m / case.speed_mps;
    let base = SolverOptions::default();
    let mut errors = vec![];
    let (mut peak, mut peak_z) = (0.0f64, 0.0f64);
    for halve in [1.0, 0.5] {
        let dt = 1.0 / (deck.omega_rad_s[4] / (2.0 * std::f64::consts::PI) * 20.0) * halve;
        let options = SolverOptions {
            dt_s: Some(dt),
            ..base
        };
        let runs = [common::run(&vehicle, case.speed_mps, 0.0)];
        let tr = common::trace(
            &deck,
            &runs,
            &[RoadTrack::flat()],
            crossing,
            options,
            case.span_m / 2.0,
        );
        // Compare at the reference samples by linear interpolation of the engine's history.
        let (mut err_w, mut err_z) = (0.0f64, 0.0f64);
        // Up to two steps before the end: at L/V the mass leaves the beam and its trip ends.
        for r in reference[1..].iter().filter(|r| r[0] < crossing - 2.0 * dt) {
            let t = r[0];
            let k = ((t / dt).floor() as usize).clamp(1, tr.t.len() - 1);
            let (t0, t1) = (tr.t[k - 1], tr.t[k]);
            let s = (t - t0) / (t1 - t0);
            let w = tr.w[k - 1] + s * (tr.w[k] - tr.w[k - 1]);
            let z = tr.z[k - 1][0] + s * (tr.z[k][0] - tr.z[k - 1][0]);
            if (0.0..=1.0).contains(&s) {
                err_w = err_w.max((w - r[1]).abs());
                err_z = err_z.max((z - r[2]).abs());
                peak = peak.max(r[1].abs());
                peak_z = peak_z.max(r[2].abs());
            }
        }
        errors.push((err_w, err_z));
    }
    let ratio = errors[1].0 / errors[0].0;
    eprintln!("max |Δw| (dt, dt/2), |Δz|: {errors:?}; peak midspan {peak:.4e} m; ratio {ratio:.3}");
    assert!(
        (0.15..0.35).contains(&ratio),
        "convergence ratio {ratio}: {errors:?}"
    );
    assert!(errors[1].0 < 5e-4 * peak, "{errors:?} of peak {peak}");
    assert!(
        errors[1].1 < 5e-4 * peak_z,
        "{errors:?} of the mass's peak {peak_z}"
    );
    // The peak deflection is of the static size of the vehicle weight, PL³/48EI ≈ 0.16 mm.
    let static_mid = 5750.0 * 9.80665 * 25f64.powi(3) / (48.0 * case.ei_nm2);
    assert!(
        peak > 0.8 * static_mid && peak < 2.0 * static_mid,
        "{peak} vs {static_mid}"
    );
}
