//! Wheel lift-off over a step fault against the analytic free-flight phase.
//!
//! Reference: an undamped quarter car (IRI Golden Car ratios, sprung 250 kg, unsprung
//! 37.5 kg, k_s = 15 825 N/m, k_t = 163 250 N/m) driving off a 5 cm step down at 20 m/s. The
//! step exceeds the static tyre deflection P_s/k_t = 1.73 cm, so the tyre force reaches zero
//! as the wheel passes it and the car flies: its centre of mass falls freely, z_G = −g t²/2,
//! while the suspension extends towards its unloaded length, δ = δ*(1 − cos ω_r t),
//! δ* = m_b g/k_s, ω_r² = k_s(1/m_b + 1/m_a) (oracle `quarter_car_free_flight`). The wheel
//! lands when the tyre reaches the lower road again, z_a = −h + P_s/k_t.
//! Setup: the step is a 1 mm ramp on the approach road (x = −20 m), far from the deck;
//! Newmark with Δt = 1e-4 s (constant accelerations are integrated exactly by the average-
//! acceleration rule; the oscillation at ω_r = 22 rad/s has period error (ω_rΔt)²/12 ≈ 4e-7).
//! Tolerances: take-off happens inside the ramp, within 0.5 ms of the analytic instant
//! (t_ramp = 1 mm / 20 m/s = 0.05 ms plus one step); the displacement error over the flight
//! is then ≤ g·t_f·(0.2 ms) ≈ 2e-4 m; landing within 3 steps of the analytic time.

use crate::common;

use stormlife::dynamics::oracle::{quarter_car_free_flight, simply_supported_deck};
use stormlife::dynamics::{RoadTrack, SolverOptions};
use stormlife::vehicles::{G_MPS2, VehicleSpec};

#[test]
fn lift_off_step_fault_free_flight() {
    let (mb, ma, ks, kt) = (250.0, 37.5, 15825.0, 163250.0);
    let car = VehicleSpec::QuarterCar {
        name: "qc".into(),
        source: "test".into(),
        body_mass_kg: mb,
        axle_mass_kg: ma,
        suspension_stiffness_n_per_m: ks,
        suspension_damping_ns_per_m: 0.0,
        tyre_stiffness_n_per_m: kt,
        tyre_damping_ns_per_m: 0.0,
    }
    .build()
    .unwrap();
    let (h, v, x_step, dx) = (0.05, 20.0, -20.0, 1e-3);
    let x0 = -45.0;
    let elevation: Vec<f64> = (0..50_000)
        .map(|k| {
            if x0 + k as f64 * dx <= x_step {
                0.0
            } else {
                -h
            }
        })
        .collect();
    let road = RoadTrack {
        x0_m: x0,
        dx_m: dx,
        elevation_m: elevation,
        slope: None,
    };
    let deck = simply_supported_deck(30.0, 1e10, 5000.0, 1, 11, 10.0);
    let approach = 40.0; // starts at x = −40 m
    let runs = [common::run(&car, v, approach)];
    let dt = 1e-4;
    let options = SolverOptions {
        dt_s: Some(dt),
        ..SolverOptions::default()
    };
    let tr = common::trace(&deck, &runs, &[road], 1.5, options, 15.0);
    let ps = (mb + ma) * G_MPS2;
    assert!((car.contacts[0].static_load_n - ps).abs() < 1e-9 * ps);
    // Analytic take-off: where the ramp has lowered the road by the static tyre deflection.
    let t_off = (x_step + dx * (ps / kt) / h + approach) / v;
    let landing_gap = -h + ps / kt;
    let flight = |t: f64| quarter_car_free_flight(mb, ma, ks, t);
    let (mut lo, mut hi) = (1e-3, 0.5);
    while hi - lo > 1e-12 {
        let mid = 0.5 * (lo + hi);
        if flight(mid).1 > landing_gap {
            lo = mid
        } else {
            hi = mid
        }
    }
    let t_land = t_off + lo;
    // Engine: first step with zero force after the step, first step with force after that.
    let k_off =
        tr.p.iter()
            .position(|p| p[0] == 0.0)
            .expect("the wheel must leave the road");
    let k_land = k_off
        + tr.p[k_off..]
            .iter()
            .position(|p| p[0] > 0.0)
            .expect("and land again");
    assert!(
        (tr.t[k_off] - t_off).abs() < 5e-4,
        "take-off {} vs {t_off}",
        tr.t[k_off]
    );
    assert!(
        (tr.t[k_land] - t_land).abs() < 3.0 * dt,
        "landing {} vs {t_land}",
        tr.t[k_land]
    );
    let mut worst = 0.0f64;
    for k in k_off..k_land {
        assert_eq!(tr.p[k][0], 0.0, "no tension, no force while airborne");
        let (zb, za) = flight(tr.t[k] - t_off);
        worst = worst
            .max((tr.z[k][0] - zb).abs())
            .max((tr.z[k][1] - za).abs());
    }
    eprintln!(
        "take-off {:.5} vs {t_off:.5}; landing {:.5} vs {t_land:.5}; flight error {worst:.2e} m",
        tr.t[k_off], tr.t[k_land]
    );
    assert!(worst < 2e-4, "flight displacement error {worst} m");
    // The wheel is airborne for ~0.08 s: hundreds of steps counted as lift-off.
    assert!(tr.report.lift_off_steps as f64 >= 0.9 * (t_land - t_off) / dt);
}
