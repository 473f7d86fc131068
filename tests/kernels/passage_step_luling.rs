//! The wind-only passage solver's default step on the default study's bridge (issue #5):
//! `studies/luling.toml` (30 modes 0.24–3.79 Hz, 5 details), storms drawn from its hazard.
//!
//! * `luling_passage_damage_converged_at_default_step`: the default step is 3 steps per period
//!   of the 3.79 Hz mode on the 0.25 s forcing grid, Δt = 0.25/3 s; rainflow Miner sums Σ n S^m
//!   (m = 3, 5) of every detail at the default step against 32 sub-steps, for three sampled
//!   passages with peak deck wind above 30 m/s: within 0.3 % (measured worst 0.19 %, mean
//!   −0.16 % over ten passages; the table in `PassageOptions`' doc). The same sums with the
//!   sampled peaks counted as they are (no vertex refinement) err by about 2 %: the test also
//!   checks that the refinement is what makes the coarse step converged.
//! * `admitted_storm_takes_modal_path_and_matches_nodal_path` (issue #17): with the Sears
//!   admittance a storm takes the modal path, and the detail stress variances of the modal and
//!   nodal (reference) paths are lowered by the same factor (0.33–0.43; 16 paired records of
//!   1,024 s at 40 m/s); the two paths' absolute variances differ by up to 11 % on this deck
//!   with and without the admittance (printed, open).
//! * `everyday_vehicles_feel_the_unadmitted_wind` (issue #17): an everyday record's vehicle u
//!   is bit-identical to the unadmitted record's u, the deck's u and w are admitted.
//! * `wind_windows_follow_the_side_and_match_the_fixed_side` (issue #17): with `[hurricanes]
//!   window = "wind"` the wind sides of a window tile it and change where the normal component
//!   passes through zero; on a storm whose wind never crosses the bridge axis the side-following
//!   solve is bit-identical to the fixed-side one on the same window.

use stormlife::aero::WindSide;
use stormlife::dynamics::{
    ForcingSettings, HurricaneForcing, ModalPassage, PassageOptions, StressRecorder, StressSink,
    solve_modal_passage, solve_modal_span, solve_passage, synthesise_modal_passage,
};
use stormlife::fatigue::rainflow::{Counter, Cycle};
use stormlife::fields::csd::SynthesisGrid;
use stormlife::fields::hurricane::Passage;
use stormlife::pipeline::scene_sim::{STORM_FORCING_MAX_MPS, modal_storm_path};
use stormlife::random::{Purpose, stream};
use stormlife::scene::{Scene, storm_side};

/// Σ n S^m for m = 3, 5 per detail, from the refined counter (`MinerSums`) or the plain one.
struct Sums {
    refined: stormlife::fatigue::sinks::MinerSums,
    plain: Vec<Counter>,
    plain_sums: Vec<f64>,
}

/// Σ n S³ and Σ n S⁵ of one detail.
fn add(sums: &mut [f64], c: Cycle) {
    sums[0] += c.count * c.range.powi(3);
    sums[1] += c.count * c.range.powi(5);
}

impl StressSink for Sums {
    fn push(&mut self, t: f64, s: &[f64]) {
        self.refined.push(t, s);
        for (d, (c, &x)) in self.plain.iter_mut().zip(s).enumerate() {
            let sums = &mut self.plain_sums[2 * d..2 * d + 2];
            c.feed(&[x], &mut |c: Cycle| add(sums, c));
        }
    }
}

impl Sums {
    fn new(details: usize) -> Self {
        Self {
            refined: stormlife::fatigue::sinks::MinerSums::new(details, &[3.0, 5.0]),
            plain: (0..details).map(|_| Counter::default()).collect(),
            plain_sums: vec![0.0; 2 * details],
        }
    }

    fn finish(mut self) -> (Vec<f64>, Vec<f64>) {
        for (d, c) in self.plain.iter_mut().enumerate() {
            let sums = &mut self.plain_sums[2 * d..2 * d + 2];
            c.finish_and_reset(&mut |c: Cycle| add(sums, c));
        }
        (self.refined.finish(), self.plain_sums)
    }
}

/// The storm forcing as the life cycle builds it (`SceneSimulator`), with the study's
/// admittance.
fn forcing(scene: &Scene, passage: &Passage, side: WindSide) -> HurricaneForcing {
    let wind = scene.plan.wind.as_ref().unwrap();
    let grid = SynthesisGrid::new(passage.dt_s, passage.len(), wind.cutoff_hz, None).unwrap();
    let mut settings = ForcingSettings::new(grid);
    settings.nodes_per_decade = wind.nodes_per_decade;
    settings.admittance = scene.plan.aero.as_ref().unwrap().admittance;
    HurricaneForcing::new(
        &scene.deck,
        scene.deck_aero(side).unwrap(),
        wind.turbulence,
        settings,
        STORM_FORCING_MAX_MPS,
    )
    .unwrap()
}

#[test]
fn luling_passage_damage_converged_at_default_step() {
    // Quasi-steady forces: the forcing richest in high frequencies, so the harder case for the
    // step (the default study's Sears admittance lowers the force spectra above the first
    // modes by ×0.07–0.4: there the unrefined step errs by 0.9 % instead of 2 %, the refined
    // one by ≤ 0.08 %, measured 2026-12-25).
    let sets: Vec<stormlife::study::set::Assignment> =
        vec!["aero.admittance=\"quasi_steady\"".parse().unwrap()];
    let scene = Scene::load_with(std::path::Path::new("studies/luling.toml"), None, &sets).unwrap();
    let axis = scene.plan.site.as_ref().unwrap().bridge_axis_deg;
    let details = scene.deck.details();
    let rib_to_deck = scene
        .deck
        .detail_names
        .iter()
        .position(|n| n == "rib_to_deck_wheel_path")
        .unwrap();
    let mut checked = 0;
    for s in 0..200u64 {
        let mut rng = stream(7, s, Purpose::HurricaneField, 1);
        let event = scene.sample_storm(&mut rng).unwrap();
        let passage = scene.passage(&event.storm, None).unwrap();
        let peak = passage.mean_speed_mps.iter().copied().fold(0.0, f64::max);
        if peak < 30.0 {
            continue;
        }
        let side = storm_side(&passage, axis);
        let forcing = forcing(&scene, &passage, side);
        let mut ws = forcing.passage_workspace();
        let mut solve = |options: PassageOptions| {
            let setup = ModalPassage {
                deck: &scene.deck,
                aero: scene.deck_aero(side).unwrap(),
                forcing: &forcing,
                options,
            };
            let mut rng = stream(9, s, Purpose::HurricaneField, 0);
            let mut sink = Sums::new(details);
            let report =
                solve_modal_passage(&setup, &passage, &mut rng, &mut ws, &mut sink).unwrap();
            (report.dt_s, sink.finish())
        };
        let (dt_fine, (reference, _)) = solve(PassageOptions {
            dt_s: Some(0.25 / 32.0),
            ..PassageOptions::default()
        });
        let (dt, (refined, plain)) = solve(PassageOptions::default());
        assert_eq!(dt_fine, 0.25 / 32.0);
        assert_eq!(dt, 0.25 / 3.0, "3 steps per period of the 3.79 Hz mode");
        let mut plain_worst = 0.0_f64;
        for (k, ((a, p), r)) in refined.iter().zip(&plain).zip(&reference).enumerate() {
            if k / 2 == rib_to_deck {
                // A transverse plate-bending detail carries no global stress, so no wind.
                assert_eq!((*a, *r), (0.0, 0.0));
                continue;
            }
            assert!(*r > 0.0);
            let rel = a / r - 1.0;
            eprintln!(
                "storm {s} (peak {peak:.1} m/s) detail {} m = {}: refined {:+.4} %, plain {:+.4} %",
                k / 2,
                3 + 2 * (k % 2),
                100.0 * rel,
                100.0 * (p / r - 1.0)
            );
            assert!(rel.abs() < 3e-3, "storm {s}, sum {k}: {a} vs {r}");
            plain_worst = plain_worst.max((p / r - 1.0).abs());
        }
        assert!(
            plain_worst > 1e-2,
            "without refinement the step errs: {plain_worst}"
        );
        checked += 1;
        if checked == 3 {
            return;
        }
    }
    panic!("fewer than three storms above 30 m/s in 200 draws");
}

#[test]
fn wind_windows_follow_the_side_and_match_the_fixed_side() {
    let sets: Vec<stormlife::study::set::Assignment> =
        vec!["hurricanes.window=\"wind\"".parse().unwrap()];
    let scene = Scene::load_with(std::path::Path::new("studies/luling.toml"), None, &sets).unwrap();
    let axis = scene.plan.site.as_ref().unwrap().bridge_axis_deg;
    let details = scene.deck.details();
    let (mut compared, mut reversing, mut none) = (0, 0, 0);
    for s in 0..300u64 {
        let mut rng = stream(7, s, Purpose::HurricaneField, 1);
        let event = scene.sample_storm(&mut rng).unwrap();
        let Some(passage) = scene.storm_passage(&event.storm).unwrap() else {
            none += 1;
            continue;
        };
        let spans = scene.storm_sides(&passage).unwrap();
        assert_eq!(spans[0].first, 0);
        assert_eq!(spans[spans.len() - 1].last, passage.len() - 1);
        let peak_normal = passage.normal_speed_mps.iter().copied().fold(0.0, f64::max);
        for w in spans.windows(2) {
            assert_eq!(
                w[0].last, w[1].first,
                "storm {s}: the spans tile the window"
            );
            assert_ne!(w[0].side, w[1].side, "storm {s}");
            // The side changes where Ū sin(θ − A) changes sign: Ū_n is near zero there.
            let un = passage.normal_speed_mps[w[1].first];
            assert!(
                un <= 0.02 * peak_normal,
                "storm {s}: Ū_n = {un} at a side change"
            );
        }
        if spans.len() > 1 {
            reversing += 1;
            continue;
        }
        assert_eq!(spans[0].side, storm_side(&passage, axis));
        if compared == 2 || passage.len() > 16 * 14_400 {
            continue;
        }
        // The fixed-side solve and the side-following one on the same window and forcing.
        let side = spans[0].side;
        let forcing = forcing(&scene, &passage, side);
        let setup = ModalPassage {
            deck: &scene.deck,
            aero: scene.deck_aero(side).unwrap(),
            forcing: &forcing,
            options: PassageOptions::default(),
        };
        let mut ws = forcing.passage_workspace();
        let mut sink = Sums::new(details);
        let mut rng = stream(9, s, Purpose::HurricaneField, 0);
        solve_modal_passage(&setup, &passage, &mut rng, &mut ws, &mut sink).unwrap();
        let fixed = sink.finish();
        let mut sink = Sums::new(details);
        let mut rng = stream(9, s, Purpose::HurricaneField, 0);
        synthesise_modal_passage(&setup, &passage, &mut rng, &mut ws).unwrap();
        let span = spans[0];
        solve_modal_span(
            &setup,
            &ws,
            passage.time_s(span.first),
            (span.last - span.first) as f64 * passage.dt_s,
            &mut sink,
        )
        .unwrap();
        assert_eq!(fixed, sink.finish(), "storm {s}: bit-identical");
        compared += 1;
    }
    eprintln!("{compared} compared, {reversing} reversing, {none} without a window of 300");
    assert_eq!(compared, 2);
    assert!(reversing > 0, "some storms turn the wind across the axis");
}

/// Mean of per-record statistics and the standard error of that mean.
fn mean_se(v: &[f64]) -> (f64, f64) {
    let n = v.len() as f64;
    let m = v.iter().sum::<f64>() / n;
    let var = v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1.0);
    (m, (var / n).sqrt())
}

/// Variance of each detail's stress over a record after the first `settle_s` (MPa²).
fn stress_variances(rec: &StressRecorder, settle_s: f64) -> Vec<f64> {
    (0..rec.details)
        .map(|d| {
            let x: Vec<f64> = rec
                .time_s
                .iter()
                .zip(rec.detail(d))
                .filter(|(t, _)| **t >= settle_s)
                .map(|(_, v)| v)
                .collect();
            let n = x.len() as f64;
            let m = x.iter().sum::<f64>() / n;
            x.iter().map(|v| (v - m).powi(2)).sum::<f64>() / (n - 1.0)
        })
        .collect()
}

/// The default study with `[aero] admittance` set to `admittance`.
fn luling_with(admittance: &str) -> Scene {
    let set: stormlife::study::set::Assignment =
        format!("aero.admittance=\"{admittance}\"").parse().unwrap();
    Scene::load_with(std::path::Path::new("studies/luling.toml"), None, &[set]).unwrap()
}

/// Issue #17: with the Sears admittance (Sears 1941; `[aero] admittance = "sears"`) a storm
/// on the default study's bridge takes the modal path (`modal_storm_path`; it fell back to
/// the nodal one before), and the admittance lowers its response as it lowers the nodal
/// path's (`Scene::hurricane_wind_on`: the admitted evolutionary field at every deck node,
/// then the quasi-steady projection; an independent construction of the same forces).
///
/// Setup: a steady 40 m/s normal to the bridge for 1,024 s on the 0.25 s grid (k = πnB/U =
/// 0.43 at the 0.24 Hz first mode, |χ|² = 0.31), 16 records per path; per global detail the
/// stress variance after the first 100 s (the static start decays well within it). Each
/// path is solved with and without the admittance from the same streams (the same phases),
/// so the reduction R = mean var(Sears) / mean var(quasi-steady) of each path is sharp
/// (paired records; s.e. from the per-record ratios). Checked: R_modal = R_nodal within 4
/// s.e. of the difference plus 1 % (the two paths' speed interpolation and tables), and
/// R < 0.5 at every global detail (the admittance matters). Measured: R 0.33–0.43, the paths
/// within 0.4–3.0 s.e. (≤ 3 % of R).
///
/// Not asserted, printed: the two paths' absolute variances differ on this bridge by up to
/// 11 %, with and without the admittance alike (modal against nodal, quasi-steady: mid-span
/// flange −5.4 %, deck top edge at the stay anchorage −11 %, stay outer anchorage +5.3 %,
/// plate splice −7.1 %; Sears −5.0, −9.9, +2.2, −5.5 %; 2026-12-25), beyond their sampling error: a
/// discrepancy between the modal and nodal storm paths on the Luling deck that predates the
/// admittance (on the synthetic deck the force-level comparison agrees within 0.9 s.e.,
/// tests/kernels/dynamics_modal_wind.rs) and is open.
#[test]
fn admitted_storm_takes_modal_path_and_matches_nodal_path() {
    let (sears, plain) = (luling_with("sears"), luling_with("quasi_steady"));
    assert_eq!(
        sears.plan.aero.as_ref().unwrap().admittance,
        stormlife::aero::Admittance::Sears
    );
    let axis = sears.plan.site.as_ref().unwrap().bridge_axis_deg;
    let (u, dt, steps, records) = (40.0, 0.25, 4097usize, 16u64);
    let passage = Passage {
        dt_s: dt,
        start_s: 0.0,
        speed_10m_1min_mps: vec![u; steps],
        mean_speed_mps: vec![u; steps],
        direction_deg: vec![(axis + 90.0) % 360.0; steps],
        normal_speed_mps: vec![u; steps],
    };
    let side = storm_side(&passage, axis);
    assert!(
        modal_storm_path(&sears, side).unwrap(),
        "Sears: the modal path"
    );
    let settle_s = 100.0;
    let duration_s = (steps - 1) as f64 * dt;
    // The modal path as `SceneSimulator` runs it (synthesis, boundary-layer scaling, solve).
    let modal = |scene: &Scene, r: u64| {
        let (h, w) = (
            scene.plan.hurricanes.as_ref().unwrap(),
            scene.plan.wind.as_ref().unwrap(),
        );
        let forcing = forcing(scene, &passage, side);
        let setup = ModalPassage {
            deck: &scene.deck,
            aero: scene.deck_aero(side).unwrap(),
            forcing: &forcing,
            options: PassageOptions::default(),
        };
        let mut ws = forcing.passage_workspace();
        let mut rng = stream(31, r, Purpose::HurricaneField, 0);
        synthesise_modal_passage(&setup, &passage, &mut rng, &mut ws).unwrap();
        h.hazard
            .passage
            .scale_turbulence(&passage, w.turbulence.z0_m, ws.fluctuations_mut());
        let mut rec = StressRecorder::default();
        solve_modal_span(&setup, &ws, 0.0, duration_s, &mut rec).unwrap();
        stress_variances(&rec, settle_s)
    };
    let nodal = |scene: &Scene, r: u64| {
        let mut rng = stream(32, r, Purpose::HurricaneField, 0);
        let wind = scene.hurricane_wind_on(&passage, side, &mut rng).unwrap();
        let mut rec = StressRecorder::default();
        solve_passage(
            &scene.deck,
            scene.deck_aero(side).unwrap(),
            &wind.modal,
            0.0,
            duration_s,
            PassageOptions::default(),
            &mut rec,
        )
        .unwrap();
        stress_variances(&rec, settle_s)
    };
    // [modal Sears, modal quasi-steady, nodal Sears, nodal quasi-steady][record][detail]
    let mut v: [Vec<Vec<f64>>; 4] = Default::default();
    for r in 0..records {
        v[0].push(modal(&sears, r));
        v[1].push(modal(&plain, r));
        v[2].push(nodal(&sears, r));
        v[3].push(nodal(&plain, r));
    }
    let mut checked = 0;
    for d in 0..sears.deck.details() {
        let col = |k: usize| v[k].iter().map(|x| x[d]).collect::<Vec<_>>();
        let means: Vec<f64> = (0..4).map(|k| mean_se(&col(k)).0).collect();
        if means[3] == 0.0 {
            // A plate-bending detail carries no global stress: no wind.
            assert!(means.iter().all(|m| *m == 0.0));
            continue;
        }
        // Reduction of each path, its s.e. from the paired per-record ratios.
        let reduction = |a: usize, b: usize| {
            let ratios: Vec<f64> = v[a].iter().zip(&v[b]).map(|(x, y)| x[d] / y[d]).collect();
            (means[a] / means[b], mean_se(&ratios).1)
        };
        let ((rm, sm), (rn, sn)) = (reduction(0, 1), reduction(2, 3));
        let se = (sm * sm + sn * sn).sqrt();
        let name = &sears.deck.detail_names[d];
        eprintln!(
            "{name}: reduction modal {rm:.4} ± {sm:.4}, nodal {rn:.4} ± {sn:.4} ({:+.2} s.e.); \
             modal/nodal variance Sears {:+.2} %, quasi-steady {:+.2} %",
            (rm - rn) / se,
            100.0 * (means[0] / means[2] - 1.0),
            100.0 * (means[1] / means[3] - 1.0)
        );
        assert!(
            (rm - rn).abs() < 4.0 * se + 0.01 * rn,
            "{name}: reduction modal {rm} ± {sm} vs nodal {rn} ± {sn}"
        );
        assert!(se < 0.05 * rn, "the test must be sharp: s.e. {se} vs {rn}");
        assert!(rm < 0.5, "{name}: the admittance must matter, {rm}");
        checked += 1;
    }
    assert!(checked >= 3, "{checked} global details checked");
}

/// Issue #17, the vehicles' wind: the admittance is of the deck's buffeting forces, not of the
/// wind a vehicle feels. An everyday record of the default study (Sears) carries the admitted
/// u, w for the deck and the unadmitted u for the vehicles' wind loads, drawn with the same
/// phases: that u is bit-identical to the u of the same record without the admittance (and the
/// stream is left where the quasi-steady record leaves it), while the deck's u and w are the
/// admitted ones (variance below 0.9 × the unadmitted at 30 m/s; at the deck's 23 m width
/// |χ|² < 0.9 above 0.01 Hz).
#[test]
fn everyday_vehicles_feel_the_unadmitted_wind() {
    use rand::RngExt;
    let (admitted, plain) = (luling_with("sears"), luling_with("quasi_steady"));
    let side = WindSide::TowardPositiveY;
    let record = |scene: &Scene| {
        let field = scene.stationary_field(30.0, 60.0, side).unwrap();
        let (mut rec, mut ws) = (field.record(), field.workspace());
        let mut rng = stream(41, 0, Purpose::EverydayWind, 0);
        field.sample_into(0.0, &mut rng, &mut ws, &mut rec).unwrap();
        (rec, rng.random::<u64>())
    };
    let ((a, next_a), (q, next_q)) = (record(&admitted), record(&plain));
    assert!(q.vehicle_u_mps.is_empty(), "quasi-steady: one u");
    assert_eq!(
        a.vehicle_u_mps, q.u_mps,
        "the vehicles' u: the unadmitted one, same phases"
    );
    assert_eq!(next_a, next_q, "the same draws");
    let var = |v: &[f64]| {
        let m = v.iter().sum::<f64>() / v.len() as f64;
        v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / v.len() as f64
    };
    for (name, x, y) in [("u", &a.u_mps, &q.u_mps), ("w", &a.w_mps, &q.w_mps)] {
        let ratio = var(x) / var(y);
        eprintln!("deck {name}: admitted / unadmitted variance {ratio:.3}");
        assert!(ratio < 0.9, "{name}: {ratio}");
    }
}
