//! A crawling HS20 reproduces the static influence line of the detail stress.
//!
//! Reference: statics. At crawl speed the stress at a detail is Σ_wheels P_c·IL(x_c), with
//! P_c the static wheel loads of the AASHTO HS20-44 (35.6 / 142.3 / 142.3 kN per axle, split
//! over two wheels) and IL the influence line of the model, Σ_j S_j φ_j(x)/ω_j² (oracle
//! `midspan_stress_influence`); for a simply supported beam that series is the sine series of
//! the exact line x(L − x_d)/L of the midspan moment.
//! Setup: L = 30 m, EI = 1e10 N·m², m̄ = 5000 kg/m (f₁ = 2.47 Hz), 5 modes, ζ = 2 %; the
//! 11-DOF HS20 at 0.25 m/s on a smooth road, starting 5 m before the deck at rest.
//! Tolerance, computed below: an axle entering the deck ramps its load in at the rate
//! r = P·IL′(0)·V and leaves a free vibration of amplitude ≤ r/ω₁; viscous damping lags the
//! quasi-static response by ≤ 2ζ·σ̇/ω₁ with σ̇ ≤ r. So |σ − σ_static| ≤ (1 + 2ζ)·W·IL′(0)·V/ω₁
//! with W the gross weight (0.13 % of the peak here); inertia adds (V/(f₁L))² ≈ 1e-5.
//! The 5-term series itself differs from the exact line by at most
//! W·(2L/π²)·Σ_{odd j > 5} j⁻²·1e-6 (its apex error); that bound is asserted too.

use crate::common;

use std::f64::consts::PI;
use stormlife::dynamics::oracle::{midspan_stress_influence, simply_supported_deck};
use stormlife::dynamics::{RoadTrack, SolverOptions};
use stormlife::vehicles::Builtin;

#[test]
fn crawling_hs20_influence_line() {
    let (l, modes, zeta, v) = (30.0, 5, 0.02, 0.25);
    let mut deck = simply_supported_deck(l, 1e10, 5000.0, modes, 61, 12.0);
    deck.damping_ratio = vec![zeta; modes];
    let truck = Builtin::Hs20.build().unwrap();
    let approach = 5.0;
    let runs = [common::run(&truck, v, approach)];
    let duration = (approach + l + truck.wheelbase_m()) / v;
    let tr = common::trace(
        &deck,
        &runs,
        &[RoadTrack::flat()],
        duration,
        SolverOptions::default(),
        l / 2.0,
    );
    let weight = truck.gross_weight_n;
    let slope = 0.5e-6; // IL′(0) of the midspan moment line, MPa/N per m
    let bound = (1.0 + 2.0 * zeta) * weight * slope * v / deck.omega_rad_s[0];
    let odd_tail = PI * PI / 8.0
        - (1..=modes)
            .step_by(2)
            .map(|j| 1.0 / (j * j) as f64)
            .sum::<f64>();
    let series_bound = weight * 2.0 * l / (PI * PI) * odd_tail * 1e-6;
    let (mut peak, mut worst, mut worst_exact) = (0.0f64, 0.0f64, 0.0f64);
    for (k, t) in tr.t.iter().enumerate() {
        let front = v * t - approach;
        let (mut want, mut exact) = (0.0, 0.0);
        for c in &truck.contacts {
            let (s, e) = midspan_stress_influence(l, modes, front - c.x_offset_m);
            want += c.static_load_n * s;
            exact += c.static_load_n * e;
        }
        peak = peak.max(want.abs());
        worst = worst.max((tr.stress[k][0] - want).abs());
        worst_exact = worst_exact.max((want - exact).abs());
    }
    eprintln!(
        "peak {peak:.4} MPa; engine vs modal IL {worst:.3e} (bound {bound:.3e}); series vs exact {worst_exact:.3e} (bound {series_bound:.3e})"
    );
    // The peak: drive and trailer axles astride midspan, ≈ 2 MPa on the exact line.
    assert!(peak > 1.8 && peak < 2.2, "{peak}");
    assert!(
        worst < bound,
        "engine vs modal influence line: {worst} MPa, bound {bound} of {peak}"
    );
    assert!(
        worst_exact < series_bound,
        "series vs exact line: {worst_exact} vs {series_bound}"
    );
    // A crawl never lifts a wheel and needs one active-set pass per step.
    assert_eq!(tr.report.lift_off_steps, 0);
    assert_eq!(tr.report.contact_iterations, tr.report.steps);
}
