//! The continuous fatigue-strength loss of corroded base metal (METHOD.md §9, issue #15):
//! a corroded curve lowered by γ in stress at every N, S_corr(N) = γ·S_new(N), has
//! N_corr(S) = N_new(S/γ), so its Miner damage is the new curve's with every stress divided by
//! γ. The engine uses that identity (the year's stress factor e·a/γ); these tests build the
//! corroded curve independently — each segment's bounds times γ and its constant times γ^m —
//! and judge the same cycles with it.
//!
//! Setup: EN 1993-1-9 category 71 under its own slope-5 rule (two slopes: m = 3 above
//! Δσ_D = 52.3 MPa, m = 5 down to Δσ_L = 28.7 MPa, nothing below) and AASHTO C' continued;
//! a spectrum with ranges on every branch and below the cut-off, before and after scaling.
//! Tolerance: relative 1e-12, the round-off of a power and a division per cycle (the two
//! computations differ only in operation order).

use stormlife::fatigue::corrosion::{CategoryMigration, Penetration, StrengthCurve};
use stormlife::fatigue::damage_table::DamageTable;
use stormlife::fatigue::sn::SnCurve;
use stormlife::fatigue::spectrum::{ScaledDamage, Spectrum};
use stormlife::lifecycle::loads::TruckSpectra;
use stormlife::lifecycle::{Ageing, YearState};

/// Damage per cycle under the curve lowered by γ, built segment by segment: bounds γ·lower,
/// γ·upper, constant C·γ^m (N = C γ^m S^−m on [γ lower, γ upper)).
fn corroded_damage(curve: &SnCurve, gamma: f64, pairs: &[(f64, f64)]) -> f64 {
    pairs
        .iter()
        .map(|&(s, n)| {
            curve
                .segments()
                .iter()
                .find(|g| s >= gamma * g.lower_mpa && s < gamma * g.upper_mpa && s > 0.0)
                .map_or(0.0, |g| {
                    n * s.powf(g.slope) / (g.constant * gamma.powf(g.slope))
                })
        })
        .sum()
}

fn rel(x: f64, y: f64) -> f64 {
    (x - y).abs() / y.abs()
}

/// Ranges (MPa) on both slopes, below the cut-off, and near the knees once divided by γ.
const PAIRS: [(f64, f64); 8] = [
    (20.0, 4000.0),
    (24.0, 2500.0),
    (30.0, 1500.0),
    (38.0, 900.0),
    (45.0, 500.0),
    (55.0, 200.0),
    (80.0, 40.0),
    (140.0, 3.0),
];

#[test]
fn damage_at_stress_over_gamma_equals_the_lowered_curve_two_slopes() {
    let spectrum = Spectrum::from_pairs(PAIRS);
    for spec in ["en:71", "aashto:C'", "aashto:C/cutoff"] {
        let curve = SnCurve::parse(spec).unwrap();
        let scaled = ScaledDamage::new(&spectrum, &curve);
        for gamma in [1.0, 0.9, 0.782_575, 0.6, 0.353_1] {
            let lowered = corroded_damage(&curve, gamma, &PAIRS);
            let identity = scaled.damage(1.0 / gamma);
            assert!(
                rel(identity, lowered) < 1e-12,
                "{spec} γ {gamma}: {identity} vs {lowered}"
            );
        }
        // The loss matters: on the two-slope curve more than γ⁻³ (cycles cross to the
        // upper branch or above the cut-off), and never less than γ⁻³ for any curve here.
        let g = 0.782_575;
        let ratio = scaled.damage(1.0 / g) / scaled.damage(1.0);
        assert!(ratio >= g.powi(-3) * (1.0 - 1e-12), "{spec}: {ratio}");
    }
}

/// Year by year through the ageing of a detail: with no section (a = 1) and the strength curve
/// γ(C) (γ∞ = 0.7826, C_sat = 100 µm) under the mean marine weathering-steel penetration
/// C(t) = 40.2 t^0.557 µm, year y's damage at stress factor e = 1.1 equals the lowered curve's
/// damage at e with γ = γ(C(y − ½)), the mid-year penetration, times the year's passages; the
/// S-N stage stays 0.
#[test]
fn ageing_year_damage_is_the_lowered_curves_damage() {
    let curve = SnCurve::parse("en:71").unwrap();
    let strength = StrengthCurve {
        floor: 0.782_575_473_499_060_4,
        saturation_um: 100.0,
    };
    let ageing = Ageing {
        section: None,
        migration: CategoryMigration::none(curve.clone()),
        strength: Some(strength),
        reference_y: 0.0,
    };
    let penetration = Penetration {
        a_um: 40.2,
        b: 0.557,
        coating_life_y: 0.0,
    };
    let years = 12u32;
    let mut states: Vec<YearState> = Vec::new();
    ageing.states(&penetration, years, &mut states);
    let spectrum = Spectrum::from_pairs(PAIRS);
    let spectra = TruckSpectra {
        per_stage: vec![DamageTable::new(&spectrum, std::slice::from_ref(&curve))],
    };
    let passages: Vec<f64> = (0..years).map(|y| 1000.0 + 10.0 * f64::from(y)).collect();
    let e = 1.1;
    let mut path = vec![0.0; years as usize];
    spectra.paths(&states, &passages, &[e], &mut [0], &mut path);
    let mut before = 0.0;
    for (i, (state, d)) in states.iter().zip(&path).enumerate() {
        let gamma = strength.factor(penetration.depth_um(i as f64 + 0.5));
        assert_eq!(state.stage, 0);
        assert!(rel(state.amplification, 1.0 / gamma) < 1e-15);
        let scaled: Vec<(f64, f64)> = PAIRS.iter().map(|&(s, n)| (s * e, n)).collect();
        let expected = passages[i] * corroded_damage(&curve, gamma, &scaled);
        assert!(
            rel(d - before, expected) < 1e-12,
            "year {}: {} vs {expected}",
            i + 1,
            d - before
        );
        before = *d;
    }
    // Year 1 (C = 40.2·0.5^0.557 = 27.3 µm at mid-year) has had 56 % of its loss already
    // (γ = 0.8785); year 12 (C = 156.7 µm) all but 0.9 % of it (γ − γ∞ = 1.99e-3).
    let g1 = strength.factor(penetration.depth_um(0.5));
    let g12 = strength.factor(penetration.depth_um(11.5));
    assert!((g1 - 0.878_47).abs() < 1e-5, "{g1}");
    assert!((g12 - strength.floor - 1.990e-3).abs() < 1e-5, "{g12}");
}
