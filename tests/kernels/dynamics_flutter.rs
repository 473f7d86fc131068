//! Flutter: with Theodorsen flat-plate derivatives the speed at which the engine reports zero
//! modal damping matches the classical two-degree-of-freedom flutter speed.
//!
//! Reference case: Theodorsen's (1935) typical section — a thin flat plate in heave and pitch
//! with the elastic axis and the centre of mass at mid-chord (a = 0, x_α = 0), the bridge-deck
//! idealisation of Bleich (1948) and Selberg (1961) — solved classically by the k-method on
//! the flutter determinant (Theodorsen & Garrick; Bisplinghoff, Ashley & Halfman 1955,
//! ch. 9; oracle `theodorsen_flutter`). Section: B = 2b = 30 m, m = 20 t/m,
//! I_α = 2.5e6 kg·m²/m (r_α² = I/(mb²) = 0.556), μ = m/(πρb²) = 23.1, f_h = 0.2 Hz,
//! f_α = 0.5 Hz, no structural damping, ρ = 1.225 kg/m³.
//! Engine: the section as a 300 m deck with a heave mode w = a_h sin(πx/L) and a pitch mode
//! θ = a_α sin(πx/L) (mass-normalised; the trapezoidal overlaps of sin² are exact), Scanlan's
//! flat-plate derivatives H1*–H4*, A1*–A4* in `AeroelasticModel`, full coupling, p-k
//! evaluation: a different formulation (Scanlan's derivatives, modal projection, state-space
//! eigenvalues with iterated frequencies) of the same physics.
//! Tolerance 1e-4: at zero damping the p-k and k-method conditions are identical, so only the
//! iteration (1e-10) and bisection (1e-7) tolerances separate them.

use std::f64::consts::PI;
use stormlife::aero::{AeroelasticModel, Coupling, Evaluation, FlutterDerivatives, WindSide};
use stormlife::dynamics::oracle::{TypicalSection, theodorsen_flutter};
use stormlife::structure::ModalDeck;

pub fn section_deck(b: f64, m: f64, i: f64, fh: f64, fa: f64) -> ModalDeck {
    let (l, nodes) = (300.0, 61);
    let x_m: Vec<f64> = (0..nodes)
        .map(|k| l * k as f64 / (nodes - 1) as f64)
        .collect();
    let (ah, aa) = ((2.0 / (m * l)).sqrt(), (2.0 / (i * l)).sqrt());
    let mut w = vec![0.0; nodes * 2];
    let mut dw = vec![0.0; nodes * 2];
    let mut th = vec![0.0; nodes * 2];
    for (k, x) in x_m.iter().enumerate() {
        let kx = PI / l;
        w[k * 2] = ah * (kx * x).sin();
        dw[k * 2] = ah * kx * (kx * x).cos();
        th[k * 2 + 1] = aa * (kx * x).sin();
    }
    ModalDeck {
        omega_rad_s: vec![2.0 * PI * fh, 2.0 * PI * fa],
        damping_ratio: vec![0.0, 0.0],
        x_m,
        width_m: 2.0 * b,
        w,
        dw_dx: dw,
        v: vec![0.0; nodes * 2],
        dv_dx: vec![0.0; nodes * 2],
        theta: th,
        detail_names: vec![],
        stress_mpa: vec![],
    }
}

#[test]
fn flutter_theodorsen_flat_plate_typical_section() {
    let (b, m, i, fh, fa) = (15.0, 20_000.0, 2.5e6, 0.2, 0.5);
    let section = TypicalSection {
        semichord_m: b,
        mass_kg_per_m: m,
        inertia_kg_m: i,
        x_alpha: 0.0,
        a: 0.0,
        omega_h_rad_s: 2.0 * PI * fh,
        omega_alpha_rad_s: 2.0 * PI * fa,
        rho_kg_m3: 1.225,
    };
    let (u_f, w_f) = theodorsen_flutter(&section).expect("the reference section flutters");
    let deck = section_deck(b, m, i, fh, fa);
    for side in [WindSide::TowardPositiveY, WindSide::TowardNegativeY] {
        let model =
            AeroelasticModel::new(&deck, side, FlutterDerivatives::FlatPlate, Coupling::Full)
                .unwrap();
        let crit = model
            .critical_speed(3.0 * u_f, Evaluation::PK)
            .expect("engine finds flutter");
        eprintln!("k-method U_F = {u_f:.4} m/s, ω_F = {w_f:.5} rad/s; engine {crit:?}");
        assert!(
            (crit.speed_mps - u_f).abs() < 1e-4 * u_f,
            "{} vs {u_f}",
            crit.speed_mps
        );
        assert!((2.0 * PI * crit.frequency_hz - w_f).abs() < 1e-4 * w_f);
        // Below the flutter speed every branch is damped, above it one is not.
        let below = model.modal_damping(0.98 * u_f, Evaluation::PK);
        assert!(below.iter().all(|b| b.damping_ratio > 0.0), "{below:?}");
        let above = model.modal_damping(1.02 * u_f, Evaluation::PK);
        assert!(above.iter().any(|b| b.damping_ratio < 0.0), "{above:?}");
    }
    // The flutter frequency lies between the heave and pitch frequencies (coupled flutter).
    assert!(w_f > 2.0 * PI * fh && w_f < 2.0 * PI * fa);
}

/// The integrator never integrates into NaN: on the same section, a mean wind ramping through
/// the critical speed of the integrated model (structural-frequency evaluation, METHOD.md §4)
/// stops with `AeroelasticInstability` naming that speed, at the time Ū reaches it (the ramp
/// is linear, so that time is known to within one step); below it the response stays finite.
#[test]
fn instability_reported_not_integrated() {
    use stormlife::aero::SectionCoefficients;
    use stormlife::dynamics::{
        CoupledSolver, DeckAero, DynamicsError, ModalWind, NoSink, SolverOptions, WindInput,
    };
    let deck = section_deck(15.0, 20_000.0, 2.5e6, 0.2, 0.5);
    let aero = DeckAero::new(
        &deck,
        SectionCoefficients::flat_plate(30.0),
        WindSide::TowardPositiveY,
        Some((FlutterDerivatives::FlatPlate, Coupling::Full)),
        400.0,
    )
    .unwrap();
    let crit = aero
        .critical
        .expect("the integrated model has a critical speed")
        .speed_mps;
    let ramp = |u0: f64, u1: f64| ModalWind {
        t0_s: 0.0,
        dt_s: 100.0,
        modes: 2,
        mean_mps: vec![u0, u1],
        force: vec![0.0, 1.0, 0.0, 1.0],
    };
    let up = ramp(0.9 * crit, 1.1 * crit);
    let mut solver = CoupledSolver::new(
        &deck,
        &[],
        &[],
        Some((&aero, WindInput::Modal(&up))),
        0.0,
        100.0,
        SolverOptions::default(),
    )
    .unwrap();
    match solver.run(&mut NoSink, |_| {}) {
        Err(DynamicsError::AeroelasticInstability {
            time_s,
            critical_speed_mps,
            ..
        }) => {
            assert_eq!(critical_speed_mps, crit);
            assert!((time_s - 50.0).abs() <= solver.dt_s() + 1e-9, "{time_s}");
        }
        other => panic!("expected an instability report, got {other:?}"),
    }
    let safe = ramp(0.5 * crit, 0.95 * crit);
    let mut solver = CoupledSolver::new(
        &deck,
        &[],
        &[],
        Some((&aero, WindInput::Modal(&safe))),
        0.0,
        100.0,
        SolverOptions::default(),
    )
    .unwrap();
    let report = solver
        .run(&mut NoSink, |v| assert!(v.q.iter().all(|x| x.is_finite())))
        .unwrap();
    assert!(
        report.aero_refreshes > 100,
        "Ū moves 0.45 U_crit over the run: {report:?}"
    );
}
