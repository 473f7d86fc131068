//! Modal synthesis of the hurricane buffeting forces (src/dynamics/modal_wind.rs) against the
//! nodal reference path and closed forms. Deck: the synthetic 678 m deck of the benches
//! (oracle `synthetic_cable_stayed_deck`, 121 nodes); Kaimal/Panofsky turbulence at z = 50 m,
//! z₀ = 3 mm, Davenport C_u = 10, C_w = 8; grid 0.25 s, cut-off 1.9 Hz.
//!
//! * `modal_forces_match_nodal_path`: at a stationary 30 m/s, 6 modes, 16 records of 2^14
//!   samples per path: the mean record variance of every Q_i and the covariance of Q_0, Q_3
//!   from the modal path equal those of the nodal reference path (StationaryWind at every deck
//!   node → NodalWind → ModalWind::from_nodal) within 4 standard errors of the difference
//!   (s.e. from the spread of the records; about 1.5 % of the variance, dominated by the nodal
//!   path: the modal path's first component is ergodic in variance over one period, Deodatis
//!   1996). Measured: all within 0.9 s.e.
//! * `admitted_modal_forces_match_nodal_path` (issue #17): the same with the Sears admittance
//!   (Sears 1941) in both paths, built independently (the modal reduced-frequency table, the
//!   nodal admitted point field); admitted variances 0.61–0.90 of the quasi-steady ones, the
//!   paths within 0.9 s.e.
//! * `admitted_passage_nodes_interpolation_error_bound` (issue #17): the admitted S̃_X of the
//!   default speed model (q = 11/12, a = 17/12) within 1 % of the admitted target over spans
//!   from a constant speed to 5–50 m/s, Sears and Liepmann (measured ≤ 0.35 %, 1–8 nodes).
//! * `lagrange_interpolation_error_bound`: the realised S̃_X(n; U) against the target
//!   S_X(n; U) over 5–50 m/s × 1 mHz–1.9 Hz, 12 modes: default Lagrange r = 1.5 within 1 %
//!   (measured 0.44 %), Lagrange r = 2 within 5 % (4.3 %), hats r = 1.25 within 2 % (1.7 %).
//! * `single_mode_response_rms_vs_frequency_domain`: one 0.3 Hz mode (ζ = 2 %) under the modal
//!   forces at 30 m/s through `solve_modal_passage`, its stress variance against
//!   s²∫|H|²S_Q sinc⁴(nΔt) dn (Davenport 1962; Simiu & Scanlan 1996 §6.3; sinc⁴ the spectrum
//!   of the piecewise-linear forcing), 24 records of 4096 s less 10 decay times; within 4 s.e.
//!   of the mean (s.e. 0.34 %; measured −0.6 s.e.).
//! * `same_seed_same_output`: determinism (same stream → identical forces, another → not).
//! * `passage_damage_converged_at_default_step`: the 8-hour Holland passage of the benchmark
//!   (issue #5; 40 modes, quasi-steady self-excited terms), rainflow Miner sums Σ n S^m
//!   (m = 3, 5) of the three details at the default step against 40 steps per period, two
//!   seeds: within 0.25 % (measured ≤ 0.06 % over four seeds at the default 4 per period, 3
//!   sub-steps, with the sinks' vertex refinement of sampled peaks; without it this step erred
//!   by 0.34 %). The default study's bridge, whose highest mode carries more of the stress, is
//!   checked in tests/passage_step_luling.rs.

use std::f64::consts::PI;
use stormlife::aero::{Admittance, SectionCoefficients, WindSide};
use stormlife::dynamics::modal_wind::{
    DEFAULT_NODE_RATIO, DEFAULT_PASSAGE_NODE_TOLERANCE, SpeedInterpolation, SpeedModel,
};
use stormlife::dynamics::oracle::{
    sdof_variance, synthetic_cable_stayed_deck, synthetic_deck_section,
};
use stormlife::dynamics::{
    DeckAero, ForcingSettings, HurricaneForcing, ModalPassage, ModalWind, NodalWind,
    PassageOptions, StressRecorder, solve_modal_passage,
};
use stormlife::fatigue::sinks::MinerSums;
use stormlife::fields::csd::{DEFAULT_NODES_PER_DECADE, SynthesisGrid};
use stormlife::fields::hurricane::Passage;
use stormlife::fields::spectra::{SpectrumModel, Turbulence};
use stormlife::fields::stationary::StationaryWind;
use stormlife::random::{Purpose, stream};
use stormlife::structure::ModalDeck;

fn turbulence() -> Turbulence {
    Turbulence {
        model: SpectrumModel::KaimalPanofsky,
        z_m: 50.0,
        z0_m: 0.003,
        decay_u: 10.0,
        decay_w: 8.0,
    }
}

fn section() -> SectionCoefficients {
    synthetic_deck_section()
}

/// Forces only (no self-excited terms): the comparisons are of the forcing itself.
fn aero(deck: &ModalDeck) -> DeckAero {
    DeckAero::new(deck, section(), WindSide::TowardPositiveY, None, 120.0).unwrap()
}

/// A passage at constant mean speed U normal to the deck.
fn steady_passage(u: f64, dt: f64, steps: usize) -> Passage {
    Passage {
        dt_s: dt,
        start_s: 0.0,
        speed_10m_1min_mps: vec![u; steps],
        mean_speed_mps: vec![u; steps],
        direction_deg: vec![105.0; steps],
        normal_speed_mps: vec![u; steps],
    }
}

fn mean_var(x: &[f64]) -> (f64, f64) {
    let n = x.len() as f64;
    let m = x.iter().sum::<f64>() / n;
    (
        m,
        x.iter().map(|v| (v - m).powi(2)).sum::<f64>() / (n - 1.0),
    )
}

/// Mean and standard error of the mean of per-record statistics.
fn mean_se(v: &[f64]) -> (f64, f64) {
    let (m, var) = mean_var(v);
    (m, (var / v.len() as f64).sqrt())
}

/// Per record: the variance of each Q_i and the covariance of Q_a, Q_b (time-major forces).
fn force_stats(f: &[f64], modes: usize, pair: (usize, usize)) -> (Vec<f64>, f64) {
    let steps = f.len() / modes;
    let col = |i: usize| (0..steps).map(|p| f[p * modes + i]).collect::<Vec<_>>();
    let vars = (0..modes).map(|i| mean_var(&col(i)).1).collect();
    let (a, b) = (col(pair.0), col(pair.1));
    let (ma, mb) = (mean_var(&a).0, mean_var(&b).0);
    let cov = a
        .iter()
        .zip(&b)
        .map(|(x, y)| (x - ma) * (y - mb))
        .sum::<f64>()
        / (steps - 1) as f64;
    (vars, cov)
}

#[test]
fn modal_forces_match_nodal_path() {
    modal_against_nodal(Admittance::QuasiSteady);
}

/// `modal_forces_match_nodal_path` with the Sears admittance (Sears 1941) of the deck's width
/// B: the modal path's admitted reduced-frequency table (|χ(πBx)|² Ψ_X(x), `modal_wind`
/// module doc) against the nodal path's admitted point field (`StationaryWind::admitted`,
/// H̃ = |χ| H at every node, then the quasi-steady projection), an independent construction.
/// Same tolerance (4 s.e. of the difference). The admittance is material at these modes
/// (0.2–3 Hz, k = πnB/U of 0.4–6 at 30 m/s): the admitted force variance of every mode is
/// checked to be below 0.95 of the quasi-steady one (integrated S_X,ii; measured 0.61–0.90),
/// beyond the comparison's resolution (s.e. of the difference 0.7–2.4 % of the variance), so
/// it would fail if either path ignored χ. Measured: all within 0.9 s.e.
#[test]
fn admitted_modal_forces_match_nodal_path() {
    modal_against_nodal(Admittance::Sears);
}

fn modal_against_nodal(admittance: Admittance) {
    let modes = 6;
    let deck = synthetic_cable_stayed_deck(modes);
    let aero = aero(&deck);
    let (u, dt, steps, records) = (30.0, 0.25, 1 << 14, 16);
    let grid = SynthesisGrid::new(dt, steps, 1.9, None).unwrap();
    let mut settings = ForcingSettings::new(grid);
    settings.admittance = admittance;
    let forcing = HurricaneForcing::new(&deck, &aero, turbulence(), settings, 50.0).unwrap();
    if admittance != Admittance::QuasiSteady {
        // Σ_k S_X,ii(n_k; U) Δn, admitted against quasi-steady, per mode.
        let plain =
            HurricaneForcing::new(&deck, &aero, turbulence(), ForcingSettings::new(grid), 50.0)
                .unwrap();
        let variance = |f: &HurricaneForcing, i: usize| {
            let (mut scratch, mut s) = (f.model().scratch(), vec![0.0; modes * modes]);
            (1..=grid.lines())
                .map(|k| {
                    let n = k as f64 * grid.df_hz();
                    f.model().csd_into(n, u, &mut scratch, &mut s);
                    s[i * modes + i] * grid.df_hz()
                })
                .sum::<f64>()
        };
        for i in 0..modes {
            let ratio = variance(&forcing, i) / variance(&plain, i);
            eprintln!("mode {i}: admitted / quasi-steady S_X variance {ratio:.3}");
            assert!(
                ratio < 0.95,
                "mode {i}: the admittance must matter, {ratio}"
            );
        }
    }
    let passage = steady_passage(u, dt, steps);
    let mut ws = forcing.workspace();
    let nodes = deck.nodes();
    let field = StationaryWind::admitted(
        &deck.x_m,
        turbulence(),
        u,
        grid,
        DEFAULT_NODES_PER_DECADE,
        admittance,
        deck.width_m,
    )
    .unwrap();
    let mut fws = field.workspace();
    let (mut un, mut wn) = (vec![0.0; nodes * steps], vec![0.0; nodes * steps]);
    let (mut ut, mut wt) = (vec![0.0; nodes * steps], vec![0.0; nodes * steps]);
    let mean = vec![u; nodes * steps];
    // Modes 0 and 3: the first two vertical modes (symmetric and antisymmetric sines would be
    // uncorrelated under uniform turbulence; 0 and 3 are orders 1 and 2).
    let pair = (0, 3);
    let (mut modal, mut nodal) = (Vec::new(), Vec::new());
    for r in 0..records {
        let mut rng = stream(11, r, Purpose::HurricaneField, 0);
        let q = forcing.sample(&passage, &mut rng, &mut ws).unwrap();
        modal.push(force_stats(&q.force, modes, pair));
        let mut rng = stream(12, r, Purpose::HurricaneField, 0);
        field.sample(&mut rng, &mut fws, &mut un, &mut wn).unwrap();
        for j in 0..nodes {
            for p in 0..steps {
                ut[p * nodes + j] = un[j * steps + p];
                wt[p * nodes + j] = wn[j * steps + p];
            }
        }
        let input = NodalWind {
            t0_s: 0.0,
            dt_s: dt,
            nodes,
            mean_mps: &mean,
            u_mps: &ut,
            w_mps: &wt,
            vehicle_u_mps: None,
        };
        let q = ModalWind::from_nodal(&input, &aero, &deck).unwrap();
        nodal.push(force_stats(&q.force, modes, pair));
    }
    let mut checks: Vec<(String, Vec<f64>, Vec<f64>)> = (0..modes)
        .map(|i| {
            (
                format!("var Q_{i}"),
                modal.iter().map(|s| s.0[i]).collect(),
                nodal.iter().map(|s| s.0[i]).collect(),
            )
        })
        .collect();
    checks.push((
        format!("cov Q_{} Q_{}", pair.0, pair.1),
        modal.iter().map(|s| s.1).collect(),
        nodal.iter().map(|s| s.1).collect(),
    ));
    for (name, a, b) in checks {
        let ((ma, sa), (mb, sb)) = (mean_se(&a), mean_se(&b));
        let se = (sa * sa + sb * sb).sqrt();
        eprintln!(
            "{name}: modal {ma:.4e} ± {sa:.2e}, nodal {mb:.4e} ± {sb:.2e}; diff {:.2} s.e.",
            (ma - mb) / se
        );
        assert!(
            (ma - mb).abs() < 4.0 * se,
            "{name}: modal {ma} ± {sa} vs nodal {mb} ± {sb}"
        );
        if name.starts_with("var") {
            assert!(
                se < 0.08 * mb,
                "{name}: the test must be sharp, s.e. {se} vs {mb}"
            );
        }
    }
}

/// Worst relative error of the realised S̃_X against the target S_X for a passage spanning
/// speeds lo–hi m/s, over 25 log-spaced speeds in it and frequencies 1 mHz – 1.9 Hz (41,
/// log-spaced): on the diagonal, and off it per √(S_jj S_kk). Returns (worst diagonal, worst
/// off-diagonal, worst diagonal per speed).
fn interpolation_errors(
    forcing: &HurricaneForcing,
    modes: usize,
    (lo, hi): (f64, f64),
) -> (f64, f64, Vec<(f64, f64)>) {
    let selection = forcing.select_nodes(lo, hi).unwrap();
    let model = forcing.model();
    let mut scratch = model.scratch();
    let mut target = vec![0.0; modes * modes];
    let (mut worst_diag, mut worst_off) = (0.0_f64, 0.0_f64);
    let mut per_speed = Vec::new();
    for iu in 0..=24 {
        let u = lo * (hi / lo).powf(iu as f64 / 24.0);
        let mut here = 0.0_f64;
        for jf in 0..=40 {
            let n = 1e-3 * 1900f64.powf(jf as f64 / 40.0);
            model.csd_into(n, u, &mut scratch, &mut target);
            for j in 0..modes {
                for k in 0..=j {
                    let t = target[k * modes + j];
                    let e = forcing.effective_csd(&selection, j, k, n, u);
                    let scale = (target[j * modes + j] * target[k * modes + k]).sqrt();
                    if scale <= 0.0 {
                        continue;
                    }
                    let err = (e - t).abs() / scale;
                    if j == k {
                        here = here.max(err);
                    } else {
                        worst_off = worst_off.max(err);
                    }
                }
            }
        }
        worst_diag = worst_diag.max(here);
        per_speed.push((u, here));
    }
    (worst_diag, worst_off, per_speed)
}

/// Reference: the target S_X(n; U) (module doc of `modal_wind`) for passages whose mean speed
/// spans narrow to wide ranges, with the default speed model (nodes placed per passage,
/// tolerance 1e-3 in H). The node counts are the a-priori bound's (`passage_node_count`: 2
/// nodes up to a speed ratio of 1.107, 3 to 1.52, 4 to 2.41, 5 to 4.0, 7 over the factor 10),
/// and the realised S̃_X is within 1 % of the target over each range, as the fixed r = 1.5
/// nodes are over 5–50 m/s (the bound is 0.2 % in S; the factor tables add their 0.2 % floor;
/// measured 0.15–0.30 %, against 0.44 % for the fixed nodes).
#[test]
fn passage_nodes_interpolation_error_bound() {
    let modes = 12;
    let deck = synthetic_cable_stayed_deck(modes);
    let aero = aero(&deck);
    let grid = SynthesisGrid::new(0.25, 115_201, 1.9, None).unwrap();
    let settings = ForcingSettings::new(grid);
    assert_eq!(
        settings.speed,
        SpeedModel::PassageNodes {
            tolerance: DEFAULT_PASSAGE_NODE_TOLERANCE,
            lowest_node_mps: 2.0
        }
    );
    let forcing = HurricaneForcing::new(&deck, &aero, turbulence(), settings, 110.0).unwrap();
    for ((lo, hi), nodes) in [
        ((30.0, 30.0), 1),
        ((30.0, 33.0), 2),
        ((30.0, 45.0), 3),
        ((20.0, 48.0), 4),
        ((12.0, 47.0), 5),
        ((5.0, 50.0), 7),
    ] {
        let selection = forcing.select_nodes(lo, hi).unwrap();
        assert_eq!(selection.speeds_mps.len(), nodes, "{lo}–{hi} m/s");
        let (first, last) = (selection.speeds_mps[0], selection.speeds_mps[nodes - 1]);
        assert!(first >= lo * (1.0 - 1e-12) && last <= hi * (1.0 + 1e-12));
        let (d, o, _) = interpolation_errors(&forcing, modes, (lo, hi));
        eprintln!("{lo}–{hi} m/s: {nodes} nodes, worst diag {d:.2e}, off {o:.2e}");
        assert!(d < 0.01, "{lo}–{hi} m/s: diagonal error {d}");
        assert!(o < 0.01, "{lo}–{hi} m/s: off-diagonal error {o}");
    }
}

/// `passage_nodes_interpolation_error_bound` for the admitted forcing (Sears 1941; Liepmann
/// 1952; deck width B of the synthetic deck): the target is the admitted S_X (every spectrum
/// times |χ(πnB/U)|², `modal_wind` module doc), the nodes are placed with the admitted slope
/// range (q = 11/12, a = 17/12: one node more than quasi-steady on the wider spans), and the
/// realised S̃_X is within the same 1 % of its target over each span.
#[test]
fn admitted_passage_nodes_interpolation_error_bound() {
    let modes = 12;
    let deck = synthetic_cable_stayed_deck(modes);
    let aero = aero(&deck);
    let grid = SynthesisGrid::new(0.25, 115_201, 1.9, None).unwrap();
    for admittance in [Admittance::Sears, Admittance::Liepmann] {
        let mut settings = ForcingSettings::new(grid);
        settings.admittance = admittance;
        let forcing = HurricaneForcing::new(&deck, &aero, turbulence(), settings, 110.0).unwrap();
        for (lo, hi) in [
            (30.0, 30.0),
            (30.0, 33.0),
            (30.0, 45.0),
            (20.0, 48.0),
            (12.0, 47.0),
            (5.0, 50.0),
        ] {
            let nodes = forcing.select_nodes(lo, hi).unwrap().speeds_mps.len();
            let (d, o, _) = interpolation_errors(&forcing, modes, (lo, hi));
            eprintln!(
                "{admittance:?} {lo}–{hi} m/s: {nodes} nodes, worst diag {d:.2e}, off {o:.2e}"
            );
            assert!(d < 0.01, "{admittance:?} {lo}–{hi} m/s: diagonal error {d}");
            assert!(
                o < 0.01,
                "{admittance:?} {lo}–{hi} m/s: off-diagonal error {o}"
            );
        }
    }
}

#[test]
fn lagrange_interpolation_error_bound() {
    let modes = 12;
    let deck = synthetic_cable_stayed_deck(modes);
    let aero = aero(&deck);
    let (dt, steps) = (0.25, 115_201);
    let grid = SynthesisGrid::new(dt, steps, 1.9, None).unwrap();
    let settings = ForcingSettings::new(grid);
    // The default (r = 1.5) within 1 % (measured 0.44 %); r = 2 within 5 % (measured 4.3 %,
    // at the ends of the speed range); the hats of EvolutionaryWind (r = 1.25) within 2 %.
    for (interpolation, node_ratio, bound) in [
        (SpeedInterpolation::Lagrange, DEFAULT_NODE_RATIO, 0.01),
        (SpeedInterpolation::Lagrange, 2.0, 0.05),
        (SpeedInterpolation::Linear, 1.25, 0.02),
    ] {
        let settings = ForcingSettings {
            speed: SpeedModel::Evolutionary {
                interpolation,
                node_ratio,
                lowest_node_mps: 2.0,
            },
            ..settings
        };
        let forcing = HurricaneForcing::new(&deck, &aero, turbulence(), settings, 50.0).unwrap();
        let (d, o, per) = interpolation_errors(&forcing, modes, (5.0, 50.0));
        eprintln!(
            "{interpolation:?} r {node_ratio}: nodes {:?}; worst diag {d:.2e}, off {o:.2e}; per speed {:?}",
            forcing.speed_nodes_mps(),
            per.iter()
                .map(|(u, e)| format!("{u:.1}: {e:.1e}"))
                .collect::<Vec<_>>()
        );
        assert!(
            d < bound,
            "{interpolation:?} r {node_ratio}: diagonal error {d}"
        );
        assert!(
            o < bound,
            "{interpolation:?} r {node_ratio}: off-diagonal error {o}"
        );
    }
}

#[test]
fn single_mode_response_rms_vs_frequency_domain() {
    let mut deck = synthetic_cable_stayed_deck(1);
    let (f_n, zeta) = (0.3, 0.02);
    let wn = 2.0 * PI * f_n;
    deck.omega_rad_s = vec![wn];
    deck.damping_ratio = vec![zeta];
    let aero = aero(&deck);
    let (u, dt, steps, records) = (30.0, 0.25, 1 << 14, 24);
    let grid = SynthesisGrid::new(dt, steps, 1.9, None).unwrap();
    let forcing =
        HurricaneForcing::new(&deck, &aero, turbulence(), ForcingSettings::new(grid), 50.0)
            .unwrap();
    let model = forcing.model();
    let half_rho_u = 0.5 * model.rho_kg_m3() * u;
    // S_Q(n) = (½ρU)² S_X(n; U), one-sided per Hz; the solver sees the piecewise-linear
    // interpolant of Q sampled every Δt, whose spectrum is S_Q(n) sinc⁴(nΔt) in the band
    // (the triangle kernel's transform; images at n ± k/Δt lie beyond 2 Hz, far off resonance).
    let s_q = |w: f64| {
        let n = w / (2.0 * PI);
        if n > grid.cutoff_hz {
            return 0.0;
        }
        let (mut scratch, mut s) = (model.scratch(), [0.0]);
        model.csd_into(n, u, &mut scratch, &mut s);
        let x = PI * n * dt;
        let sinc = if x > 0.0 { x.sin() / x } else { 1.0 };
        half_rho_u * half_rho_u * s[0] * sinc.powi(4) / (2.0 * PI)
    };
    let lo = 2.0 * PI * grid.df_hz();
    let var_q = sdof_variance(wn, zeta, s_q, lo, 2.0 * PI * grid.cutoff_hz, 200_000);
    let stress = deck.stress_mpa[1];
    assert!(stress.abs() > 0.0);
    let theory = stress * stress * var_q;
    let setup = ModalPassage {
        deck: &deck,
        aero: &aero,
        forcing: &forcing,
        // The solver step equal to the forcing grid: its piecewise-linear Q is then exactly the
        // interpolant above (a finer, incommensurate step would re-linearise it, one more
        // sinc⁴(n Δt_solver) ≈ −1.6 % at 0.3 Hz). 13 steps per period, exact recurrence.
        options: PassageOptions {
            dt_s: Some(dt),
            ..PassageOptions::default()
        },
    };
    let passage = steady_passage(u, dt, steps);
    let mut ws = forcing.passage_workspace();
    let settle_s = 10.0 / (zeta * wn);
    let mut variances = Vec::with_capacity(records);
    for r in 0..records {
        let mut rng = stream(21, r as u64, Purpose::HurricaneField, 0);
        let mut rec = StressRecorder::default();
        solve_modal_passage(&setup, &passage, &mut rng, &mut ws, &mut rec).unwrap();
        let x: Vec<f64> = rec
            .time_s
            .iter()
            .zip(rec.detail(1))
            .filter(|(t, _)| **t >= settle_s)
            .map(|(_, v)| v)
            .collect();
        variances.push(mean_var(&x).1);
    }
    let (m, se) = mean_se(&variances);
    eprintln!(
        "σ² time domain {m:.5e} ± {se:.2e} (s.e.), frequency domain {theory:.5e} MPa² ({:.2} s.e.)",
        (m - theory) / se
    );
    assert!(
        se < 0.05 * theory,
        "the test must be sharp: s.e. {se} vs {theory}"
    );
    assert!(
        (m - theory).abs() < 4.0 * se,
        "time domain {m} ± {se} vs frequency domain {theory} MPa²"
    );
}

#[test]
fn same_seed_same_output() {
    let deck = synthetic_cable_stayed_deck(4);
    let aero = aero(&deck);
    let (dt, steps) = (0.25, 4000);
    let grid = SynthesisGrid::new(dt, steps, 1.9, None).unwrap();
    let forcing =
        HurricaneForcing::new(&deck, &aero, turbulence(), ForcingSettings::new(grid), 50.0)
            .unwrap();
    // A rising, then falling mean speed: several speed nodes in play.
    let mut passage = steady_passage(0.0, dt, steps);
    for p in 0..steps {
        let t = p as f64 / steps as f64 - 0.5;
        let v = 8.0 + 36.0 * (-(t / 0.2).powi(2)).exp();
        passage.mean_speed_mps[p] = v;
        passage.normal_speed_mps[p] = 0.9 * v;
    }
    let mut ws = forcing.workspace();
    let a = forcing
        .sample(
            &passage,
            &mut stream(5, 3, Purpose::HurricaneField, 0),
            &mut ws,
        )
        .unwrap();
    let b = forcing
        .sample(
            &passage,
            &mut stream(5, 3, Purpose::HurricaneField, 0),
            &mut ws,
        )
        .unwrap();
    let c = forcing
        .sample(
            &passage,
            &mut stream(5, 4, Purpose::HurricaneField, 0),
            &mut ws,
        )
        .unwrap();
    assert_eq!(a, b);
    assert_ne!(a.force, c.force);
    assert!(a.force.iter().all(|v| v.is_finite()));
}

#[test]
fn passage_damage_converged_at_default_step() {
    use stormlife::aero::{Coupling, FlutterDerivatives};
    use stormlife::fields::hurricane::{Asymmetry, Inflow, PassageModel, Storm};
    let deck = synthetic_cable_stayed_deck(40);
    let s = section();
    let aero = DeckAero::new(
        &deck,
        s,
        WindSide::TowardPositiveY,
        Some((FlutterDerivatives::QuasiSteady(s), Coupling::ModeByMode)),
        120.0,
    )
    .unwrap();
    // The passage of benches/dynamics.rs (`hurricane_8h_modal`).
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
        closest_approach_m: 5e3,
        track: None,
    };
    let dt = 0.25;
    let passage = model.passage(&storm, 8.0 * 3600.0, dt).unwrap();
    let max = passage.mean_speed_mps.iter().copied().fold(0.0, f64::max);
    let grid = SynthesisGrid::new(dt, passage.len(), 1.9, None).unwrap();
    let forcing =
        HurricaneForcing::new(&deck, &aero, turbulence(), ForcingSettings::new(grid), max).unwrap();
    let mut ws = forcing.passage_workspace();
    let mut solve = |options: PassageOptions, seed: u64| {
        let setup = ModalPassage {
            deck: &deck,
            aero: &aero,
            forcing: &forcing,
            options,
        };
        let mut rng = stream(4, seed, Purpose::HurricaneField, 0);
        let mut sink = MinerSums::new(3, &[3.0, 5.0]);
        let r = solve_modal_passage(&setup, &passage, &mut rng, &mut ws, &mut sink).unwrap();
        (r.dt_s, sink.finish())
    };
    let fine = PassageOptions {
        steps_per_period: 40.0,
        ..PassageOptions::default()
    };
    for seed in 0..2 {
        let (dt_fine, reference) = solve(fine, seed);
        let (dt_default, sums) = solve(PassageOptions::default(), seed);
        assert_eq!(dt_fine, dt / 30.0);
        assert!(
            dt_default > 2.0 * dt_fine,
            "the default is the coarser step"
        );
        for (k, (a, b)) in sums.iter().zip(&reference).enumerate() {
            assert!(*b > 0.0);
            let rel = a / b - 1.0;
            eprintln!(
                "seed {seed} detail {} m = {}: {:+.4} %",
                k / 2,
                3 + 2 * (k % 2),
                100.0 * rel
            );
            assert!(rel.abs() < 2.5e-3, "seed {seed}, sum {k}: {a} vs {b}");
        }
    }
}
