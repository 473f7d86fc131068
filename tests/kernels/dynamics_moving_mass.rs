//! The rigid contact (moving mass) against the frequency of a beam carrying a mass.
//!
//! Reference: one mass-normalised mode q̈ + ω²q = −φ(x_m)·P with a rigid mass m riding the
//! deck at x_m: its constraint z = φ(x_m) q adds m φ(x_m)² to the modal mass, so the loaded
//! frequency is ω′ = ω/√(1 + mφ(x_m)²) (Rayleigh's quotient is exact for one mode; Clough &
//! Penzien 1993, §8-2). A mass parked at midspan (V = 1 µm/s: it moves 1e-5 m in the test)
//! with the bridge released from the unloaded position oscillates at ω′ about the static
//! deflection w = −mgφ²/ω² (the mass adds inertia, not stiffness).
//! Setup: simply supported beam, one mode (f₁ = 2.47 Hz), m = 14.5 t against a beam of 150 t
//! (mφ² = 2·14.5/150 = 0.193 at midspan, a 8.5 % frequency drop), Newmark at Δt = T/2000.
//! Tolerances: period from 20 zero crossings of q − q_static, linear interpolation between
//! steps (error ≪ Δt/20 per crossing): 1e-5 relative, above Newmark's (ω′Δt)²/12 = 8e-7.
//! The mean over 21 periods is the static deflection within 2 % (an incomplete last cycle).

use crate::common;

use std::f64::consts::PI;
use stormlife::dynamics::oracle::simply_supported_deck;
use stormlife::dynamics::{RoadTrack, SolverOptions, VehicleRun};
use stormlife::vehicles::{Builtin, G_MPS2};

#[test]
fn moving_mass_loaded_frequency_rayleigh() {
    let (l, ei, mb) = (30.0, 1e10, 5000.0);
    let deck = simply_supported_deck(l, ei, mb, 1, 61, 10.0);
    let mass = Builtin::MovingMass.build().unwrap();
    let m = mass.mass[0];
    let phi_mid = (2.0 / (mb * l)).sqrt();
    let w = deck.omega_rad_s[0];
    let w_loaded = w / (1.0 + m * phi_mid * phi_mid).sqrt();
    let v = 1e-6;
    let run = VehicleRun {
        entry_time_s: -(l / 2.0) / v,
        ..common::run(&mass, v, 0.0)
    };
    let t_period = 2.0 * PI / w_loaded;
    let dt = t_period / 2000.0;
    let options = SolverOptions {
        dt_s: Some(dt),
        static_start: false,
        ..SolverOptions::default()
    };
    let tr = common::trace(
        &deck,
        &[run],
        &[RoadTrack::flat()],
        21.0 * t_period,
        options,
        l / 2.0,
    );
    // Static deflection at midspan under the weight: −mg φ²/ω² (the mass adds no stiffness).
    let w_static = -m * G_MPS2 * phi_mid * phi_mid / (w * w);
    let mean = tr.w.iter().sum::<f64>() / tr.w.len() as f64;
    assert!(
        (mean - w_static).abs() < 0.02 * w_static.abs(),
        "{mean} vs {w_static}"
    );
    let crossings: Vec<f64> =
        tr.w.windows(2)
            .zip(tr.t.windows(2))
            .filter(|(y, _)| (y[0] - w_static) * (y[1] - w_static) < 0.0)
            .map(|(y, t)| t[0] + (t[1] - t[0]) * (w_static - y[0]) / (y[1] - y[0]))
            .collect();
    assert!(crossings.len() >= 40, "{}", crossings.len());
    let n = crossings.len() - 1;
    let period = 2.0 * (crossings[n] - crossings[0]) / n as f64;
    eprintln!(
        "loaded period {period:.8} s vs Rayleigh {t_period:.8} s (unloaded {:.8})",
        2.0 * PI / w
    );
    assert!(
        (period - t_period).abs() < 1e-5 * t_period,
        "{period} vs {t_period}"
    );
    // The mass stays on the beam (never in tension) and carries its weight on average.
    let p_mean = tr.p.iter().map(|p| p[0]).sum::<f64>() / tr.p.len() as f64;
    assert!(tr.p.iter().all(|p| p[0] > 0.0));
    assert!((p_mean - m * G_MPS2).abs() < 0.01 * m * G_MPS2, "{p_mean}");
}
