//! The modal wind path against the nodal one (its reference), and the wind-only passage
//! solver against the coupled Newmark solver.
//!
//! Setup: a synthetic 6-mode deck (vertical, torsional and lateral modes, 0.2–3 Hz), quasi-
//! steady section and self-excited terms kept mode by mode, independent random u and w at
//! each of the 121 nodes, and a mean speed ramping from 15 to 25 m/s.
//! 1. Coupled solver, nodal input vs the same input projected once on the modes: at the field
//!    step the two evaluate identical forces (the projection is the same code), so the stress
//!    histories agree to round-off (1e-9 of their range).
//! 2. The exact-recurrence passage vs the coupled Newmark solver on the modal input at the
//!    same step Δt = T_min/80: Newmark's period error (ωΔt)²/12 = 1.3e-4 accumulates over the
//!    60 s record to a phase error ≤ 2π·180 cycles·1.3e-4 = 0.15 rad for the 3 Hz mode and
//!    0.01 rad for the dominant low modes; the difference is bounded by 5 % of the response's
//!    range.

use stormlife::aero::{Coupling, FlutterDerivatives, SectionCoefficients, WindSide};
use stormlife::dynamics::oracle::{
    gaussian_process, synthetic_cable_stayed_deck, synthetic_deck_section,
};
use stormlife::dynamics::{
    CoupledSolver, DeckAero, ModalWind, NodalWind, PassageOptions, SolverOptions, StressRecorder,
    WindInput, solve_passage,
};
use stormlife::random::{Purpose, stream};

fn section() -> SectionCoefficients {
    synthetic_deck_section()
}

#[test]
fn modal_path_matches_nodal_path_and_passage_matches_newmark() {
    let deck = synthetic_cable_stayed_deck(6);
    let s = section();
    let aero = DeckAero::new(
        &deck,
        s,
        WindSide::TowardPositiveY,
        Some((FlutterDerivatives::QuasiSteady(s), Coupling::ModeByMode)),
        100.0,
    )
    .unwrap();
    let f_max = deck.omega_rad_s[5] / (2.0 * std::f64::consts::PI);
    let dt = 1.0 / (80.0 * f_max);
    let steps = (60.0 / dt) as usize + 1;
    let nodes = deck.nodes();
    let mut rng = stream(3, 0, Purpose::EverydayWind, 0);
    let psd = |n: f64| 2.0 / (1.0 + 10.0 * n).powf(5.0 / 3.0);
    let (mut u, mut w, mut mean) = (
        vec![0.0; steps * nodes],
        vec![0.0; steps * nodes],
        vec![0.0; steps * nodes],
    );
    for j in 0..nodes {
        let a = gaussian_process(psd, dt, steps, &mut rng);
        let b = gaussian_process(psd, dt, steps, &mut rng);
        for k in 0..steps {
            u[k * nodes + j] = a[k];
            w[k * nodes + j] = 0.5 * b[k];
            mean[k * nodes + j] = 15.0 + 10.0 * k as f64 / (steps - 1) as f64;
        }
    }
    let nodal = NodalWind {
        t0_s: 0.0,
        dt_s: dt,
        nodes,
        mean_mps: &mean,
        u_mps: &u,
        w_mps: &w,
        vehicle_u_mps: None,
    };
    let modal = ModalWind::from_nodal(&nodal, &aero, &deck).unwrap();
    let duration = dt * (steps - 1) as f64;
    let options = SolverOptions {
        dt_s: Some(dt),
        aero_refresh_rel: 0.0,
        ..SolverOptions::default()
    };
    let run = |input: WindInput<'_>| {
        let mut rec = StressRecorder::default();
        let mut s = CoupledSolver::new(
            &deck,
            &[],
            &[],
            Some((&aero, input)),
            0.0,
            duration,
            options,
        )
        .unwrap();
        s.run(&mut rec, |_| {}).unwrap();
        rec
    };
    let a = run(WindInput::Nodal(nodal));
    let b = run(WindInput::Modal(&modal));
    for d in 0..3 {
        let (x, y) = (a.detail(d), b.detail(d));
        let range = x.iter().fold(f64::NEG_INFINITY, |m, v| m.max(*v))
            - x.iter().fold(f64::INFINITY, |m, v| m.min(*v));
        assert!(range > 0.0);
        let worst = x
            .iter()
            .zip(&y)
            .fold(0.0f64, |m, (p, q)| m.max((p - q).abs()));
        assert!(worst < 1e-9 * range, "detail {d}: {worst} of {range}");
    }
    // Passage (exact recurrence) vs Newmark, same input and step, Ū refreshed every step.
    let mut rec = StressRecorder::default();
    let popt = PassageOptions {
        dt_s: Some(dt),
        aero_refresh_rel: 0.0,
        ..PassageOptions::default()
    };
    let report = solve_passage(&deck, &aero, &modal, 0.0, duration, popt, &mut rec).unwrap();
    assert_eq!(report.steps, b.time_s.len() as u64);
    assert!(report.aero_refreshes as usize >= steps - 2);
    for d in 0..3 {
        let (x, y) = (b.detail(d), rec.detail(d));
        let range = x.iter().fold(f64::NEG_INFINITY, |m, v| m.max(*v))
            - x.iter().fold(f64::INFINITY, |m, v| m.min(*v));
        let worst = x
            .iter()
            .zip(&y)
            .fold(0.0f64, |m, (p, q)| m.max((p - q).abs()));
        assert!(
            worst < 0.05 * range,
            "detail {d}: Newmark vs exact {worst} of {range}"
        );
    }
}
