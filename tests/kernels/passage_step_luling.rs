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
//! * `wind_windows_follow_the_side_and_match_the_fixed_side` (issue #17): with `[hurricanes]
//!   window = "wind"` the wind sides of a window tile it and change where the normal component
//!   passes through zero; on a storm whose wind never crosses the bridge axis the side-following
//!   solve is bit-identical to the fixed-side one on the same window.

use stormlife::aero::WindSide;
use stormlife::dynamics::{
    ForcingSettings, HurricaneForcing, ModalPassage, PassageOptions, StressSink,
    solve_modal_passage, solve_modal_span, synthesise_modal_passage,
};
use stormlife::fatigue::rainflow::{Counter, Cycle};
use stormlife::fields::csd::SynthesisGrid;
use stormlife::fields::hurricane::Passage;
use stormlife::pipeline::scene_sim::STORM_FORCING_MAX_MPS;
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

fn luling() -> Scene {
    Scene::load(std::path::Path::new("studies/luling.toml"), None).unwrap()
}

/// The storm forcing as the life cycle builds it (`SceneSimulator`).
fn forcing(scene: &Scene, passage: &Passage, side: WindSide) -> HurricaneForcing {
    let wind = scene.plan.wind.as_ref().unwrap();
    let grid = SynthesisGrid::new(passage.dt_s, passage.len(), wind.cutoff_hz, None).unwrap();
    let mut settings = ForcingSettings::new(grid);
    settings.nodes_per_decade = wind.nodes_per_decade;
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
    let scene = luling();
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
