//! The scene builder's inputs and the traffic rules of a hurricane crossing.
//!
//! * Road (Luling scene, 778 m profiles at 0.05 m, period 16 384 samples, Δn = 1.22e-3
//!   cycle/m): the synthesiser's discrete variance Σφ(n_k)Δn lies below the class's
//!   ∫φ dn = φ0 n0² (1/n1 − 1/n2) by at most the share of the band below the first line,
//!   φ(n1)·Δn (the lines start at ⌈n1/Δn⌉Δn; the rest of the sum is a midpoint rule of a
//!   smooth n⁻² integrand, error < 0.1 %); 60 sampled profile pairs have a mean square within
//!   5 standard errors (computed from the 120 tracks) of it; "average" is 4 × "good" exactly.
//! * Wind (Luling scene, 20 m/s): the field's points are the modal deck's nodes, the mean is
//!   the requested speed everywhere, and the sample variance of u and w over 12 records × 101
//!   nodes × 2402 steps is within 5 standard errors (computed from the 12 per-record mean
//!   squares) of the synthesis's exact ensemble variance, which itself equals ∫ |χ|²S dn of the
//!   Kaimal/Panofsky spectra over the bands of the lines, [Δn/2, (K + ½)Δn], within 2 %
//!   (factor table < 0.1 %; the midpoint rule on the steep low end); |χ|² the study's
//!   admittance at k = πnB/U (Sears 1941 in the default study: the wind the deck's forces
//!   see), and the vehicles' u of the record the unadmitted one, its variance within 5 s.e.
//!   of ∫ S dn.
//! * Lanes and classes are those of the study; a two-hour window on them has per-lane counts
//!   within 4.5 Poisson standard errors of rate × share × T.
//! * Storm traffic (Luling hazard): for the first seed whose 8-hour passage has open,
//!   restricted and closed hours, no sampled vehicle is on the deck while closed and no
//!   high-profile one while restricted or closed, and vehicles do use the open and restricted
//!   hours.
//! * Storm solve (a small girder scene, a 160 s synthetic passage open → restricted → closed →
//!   restricted → open, 3000 vehicles/h per direction): at every step of the solve no vehicle
//!   has a wheel on the deck while closed and no high-profile vehicle while restricted; vehicles
//!   are on the deck in the open and restricted stretches; the closed stretch is solved wind
//!   only; the stress stream is continuous in time.

use crate::common;

use crate::common::repo;
use stormlife::aero::WindSide;
use stormlife::dynamics::{RoadTrack, StressSink};
use stormlife::fields::hurricane::Passage;
use stormlife::fields::road::RoadClass;
use stormlife::fields::spectra::Component;
use stormlife::random::{Purpose, stream};
use stormlife::scene::Scene;
use stormlife::vehicles::Direction;
use stormlife::vehicles::storm_traffic::TrafficState;

fn luling() -> Scene {
    Scene::load(&repo("studies/luling.toml"), None).unwrap()
}

#[test]
fn road_variance_matches_class_integral() {
    let scene = luling();
    let synth = scene.road_synthesizer(RoadClass::Average).unwrap();
    let model = scene.road_model(RoadClass::Average).roughness;
    let target = model.variance_m2();
    let discrete = synth.discrete_variance_m2();
    let first_band = model.psd(model.n1_cycle_per_m) * synth.dn();
    assert!(
        discrete <= target * 1.001 && discrete >= target - first_band,
        "{discrete} vs ∫φ = {target} (first band {first_band})"
    );
    let good = scene.road_synthesizer(RoadClass::Good).unwrap();
    assert!((discrete / good.discrete_variance_m2() - 4.0).abs() < 1e-12);
    // Sampled profiles: the grid covers the approaches and the deck.
    let mut ws = synth.workspace();
    let mut rng = stream(5, 0, Purpose::Road, 0);
    let mut ms = Vec::new();
    for _ in 0..60 {
        let tracks = scene
            .sample_roads(Some((&synth, &mut ws)), &mut rng)
            .unwrap();
        assert_eq!(tracks.len(), 2 * scene.lanes());
        for t in tracks.iter().step_by(2) {
            assert_eq!(t.x0_m, -scene.plan.approach_m);
            let end = t.x0_m + t.dx_m * (t.elevation_m.len() - 1) as f64;
            assert!(end >= scene.deck.length_m() + scene.plan.approach_m);
            let m = t.elevation_m.iter().map(|r| r * r).sum::<f64>() / t.elevation_m.len() as f64;
            ms.push(m);
        }
    }
    let n = ms.len() as f64;
    let mean = ms.iter().sum::<f64>() / n;
    let se = (ms.iter().map(|m| (m - mean).powi(2)).sum::<f64>() / (n - 1.0) / n).sqrt();
    assert!(
        (mean - discrete).abs() < 5.0 * se,
        "sample {mean} vs {discrete} (s.e. {se})"
    );
}

/// Trapezoid in ln n of a PSD between a and b (20 000 points: quadrature error < 1e-6).
fn integral(psd: impl Fn(f64) -> f64, a: f64, b: f64) -> f64 {
    let (la, lb, m) = (a.ln(), b.ln(), 20_000);
    let h = (lb - la) / m as f64;
    (0..=m)
        .map(|i| {
            let n = (la + i as f64 * h).exp();
            (if i == 0 || i == m { 0.5 } else { 1.0 }) * psd(n) * n * h
        })
        .sum()
}

#[test]
fn wind_at_deck_nodes_has_target_variance() {
    let scene = luling();
    let u = 20.0;
    let field = scene
        .stationary_field(u, 60.0, WindSide::TowardPositiveY)
        .unwrap();
    let w = scene.plan.wind.as_ref().unwrap();
    let grid = *field.grid();
    assert!(grid.duration_s() >= w.everyday_duration_s);
    let nodes = scene.deck.nodes();
    let mut rec = field.record();
    assert_eq!(rec.nodes, nodes);
    let mut ws = field.workspace();
    let mut rng = stream(9, 0, Purpose::EverydayWind, 0);
    for (component, what) in [(Component::U, "u"), (Component::W, "w")] {
        let exact: f64 = (0..nodes)
            .map(|j| field.ensemble_variance(component, j))
            .sum::<f64>()
            / nodes as f64;
        // Line k stands for the band [(k − ½)Δn, (k + ½)Δn] (a midpoint rule): the lines
        // k = 1..=K cover [Δn/2, (K + ½)Δn]. (From Δn instead, the Kaimal u spectrum's flat
        // low end, S(0)·Δn/2, would be missed: ≈ 4 % of the variance for a 1024-s period.)
        let df = grid.df_hz();
        let width = scene.deck.width_m;
        let target = integral(
            |n| field.admittance.squared(n, u, width) * w.turbulence.psd(component, n, u),
            0.5 * df,
            (grid.lines() as f64 + 0.5) * df,
        );
        let unadmitted = integral(
            |n| w.turbulence.psd(component, n, u),
            0.5 * df,
            (grid.lines() as f64 + 0.5) * df,
        );
        assert!(
            (exact / target - 1.0).abs() < 0.02,
            "{what}: ensemble {exact} vs ∫S {target}"
        );
        let (mut ms, mut vehicle) = (Vec::new(), Vec::new());
        for _ in 0..12 {
            field.sample_into(0.0, &mut rng, &mut ws, &mut rec).unwrap();
            assert!(rec.mean_mps.iter().all(|m| *m == u));
            let v = match component {
                Component::U => &rec.u_mps,
                Component::W => &rec.w_mps,
            };
            ms.push(v.iter().map(|x| x * x).sum::<f64>() / v.len() as f64);
            if matches!(component, Component::U) && !rec.vehicle_u_mps.is_empty() {
                let v = &rec.vehicle_u_mps;
                vehicle.push(v.iter().map(|x| x * x).sum::<f64>() / v.len() as f64);
            }
        }
        if !vehicle.is_empty() {
            // The vehicles' u: unadmitted (its target the plain ∫S; 2 % for the midpoint rule).
            let n = vehicle.len() as f64;
            let mean = vehicle.iter().sum::<f64>() / n;
            let se =
                (vehicle.iter().map(|m| (m - mean).powi(2)).sum::<f64>() / (n - 1.0) / n).sqrt();
            assert!(
                (mean - unadmitted).abs() < 5.0 * se + 0.02 * unadmitted,
                "vehicles' u: sample {mean} vs ∫S {unadmitted} (s.e. {se})"
            );
        }
        let n = ms.len() as f64;
        let mean = ms.iter().sum::<f64>() / n;
        let se = (ms.iter().map(|m| (m - mean).powi(2)).sum::<f64>() / (n - 1.0) / n).sqrt();
        assert!(
            (mean - exact).abs() < 5.0 * se,
            "{what}: sample {mean} vs exact {exact} (s.e. {se})"
        );
    }
}

#[test]
fn lanes_and_classes_as_in_the_study() {
    let scene = luling();
    let v = scene.plan.vehicles.as_ref().unwrap();
    let y: Vec<f64> = v.lanes.iter().map(|l| l.y_m).collect();
    assert_eq!(y, vec![-5.4, -1.8, 1.8, 5.4]);
    assert_eq!(v.lanes[0].direction, Direction::Forward);
    assert_eq!(v.lanes[3].direction, Direction::Backward);
    let names: Vec<&str> = v.classes.iter().map(|c| c.name.as_str()).collect();
    assert_eq!(names, vec!["car", "single_unit_truck", "hs20"]);
    assert!(v.classes[2].high_profile && !v.classes[0].high_profile);
    assert_eq!(v.classes[2].vehicle.dofs(), 11);
    assert!((v.truck_share() - 0.12).abs() < 1e-12);
    // Two hours at 1200 vehicles/h per direction: lane k expects 1200 · share_k · 2 arrivals.
    let vph = 1200.0;
    let t = 7200.0;
    let arrivals = scene
        .traffic_window(vph, t, &mut stream(3, 0, Purpose::TrafficStream, 0))
        .unwrap();
    for (k, lane) in v.lanes.iter().enumerate() {
        let n = arrivals.iter().filter(|a| a.lane == k).count() as f64;
        let expect = vph * lane.share * t / 3600.0;
        // The 1.5 s minimum headway delays arrivals slightly (it never removes one): counts
        // are Poisson within 4.5 s.e.
        assert!(
            (n - expect).abs() < 4.5 * expect.sqrt(),
            "lane {k}: {n} vs {expect}"
        );
    }
    assert!(arrivals.windows(2).all(|w| w[0].time_s <= w[1].time_s));
}

#[test]
fn storm_traffic_rules_on_a_sampled_storm() {
    let scene = luling();
    let (mut found, mut seed) = (None, 0);
    while found.is_none() && seed < 200 {
        let storm = scene
            .sample_storm(&mut stream(seed, 0, Purpose::HurricaneHazard, 0))
            .unwrap();
        let passage = scene.passage(&storm.storm, None).unwrap();
        let tl = scene.storm_timeline(&passage).unwrap();
        let h = tl.hours();
        if h.iter().all(|x| *x > 0.2) {
            found = Some(tl);
        }
        seed += 1;
    }
    let tl = found.expect("a storm with open, restricted and closed hours");
    let (c0, c1) = tl.closed.unwrap();
    let (b0, b1) = tl.barred_high_profile.unwrap();
    assert!(b0 <= c0 && c1 <= b1);
    let arrivals = scene
        .storm_arrivals(&tl, 2000.0, &mut stream(seed, 0, Purpose::TrafficStream, 0))
        .unwrap();
    let classes = scene.classes();
    let (mut in_open, mut in_restricted) = (0, 0);
    for a in &arrivals {
        let t1 = a.time_s + scene.deck_time_s(a.vehicle, a.speed_mps);
        assert!(t1 < c0 || a.time_s >= c1, "on the deck while closed: {a:?}");
        if classes[a.vehicle].high_profile {
            assert!(
                t1 < b0 || a.time_s >= b1,
                "high-profile while restricted: {a:?}"
            );
        }
        match tl.state_at(a.time_s) {
            TrafficState::Open => in_open += 1,
            TrafficState::Restricted => in_restricted += 1,
            TrafficState::Closed => panic!("entered while closed"),
        }
    }
    assert!(
        in_open > 100 && in_restricted > 10,
        "{in_open} / {in_restricted}"
    );
}

/// A small girder bridge with every section the scene reads (the shipped girder study has no
/// site or wind): 100 m in 50 elements, 8 modes.
const SMALL: &str = r#"
schema_version = 1
[study]
name = "small"
seed = 1
realisations = 1
service_life_y = 1
[bridge]
modes = 8
damping_ratio = 0.01
[bridge.multi_span_girder]
spans_m = [30.0, 40.0, 30.0]
element_m = 2.0
deck_width_m = 12.0
[bridge.multi_span_girder.material]
modulus_gpa = 200.0
poisson_ratio = 0.3
density_kg_m3 = 7850.0
[bridge.multi_span_girder.section]
area_m2 = 0.639
inertia_y_m4 = 0.321
inertia_z_m4 = 7.8
torsion_m4 = 0.07
added_mass_kg_m = 6483.0
added_polar_inertia_kg_m2_per_m = 95800.0
[[bridge.detail]]
name = "mid"
deck_x_m = 50.0
z_m = -1.356
[site]
latitude_deg = 29.9
deck_height_m = 20.0
bridge_axis_deg = 0.0
[wind]
dt_s = 0.25
cutoff_hz = 1.9
everyday_duration_s = 60.0
[hurricanes]
[aero]
depth_m = 2.9
drag = 1.3
lift = 0.0
moment = 0.0
lift_slope_per_rad = 3.0
moment_slope_per_rad = 0.5
[vehicles]
approach_m = 10.0
[[vehicles.lane]]
y_m = -1.8
direction = "forward"
[[vehicles.lane]]
y_m = 1.8
direction = "backward"
[[vehicles.class]]
name = "car"
model = "car"
share = 0.7
speed_mps = 25.0
[[vehicles.class]]
name = "hs20"
model = "hs20"
share = 0.3
speed_mps = 22.0
high_profile = true
truck = true
"#;

struct Times(Vec<f64>);

impl StressSink for Times {
    fn push(&mut self, t: f64, s: &[f64]) {
        assert!(s.iter().all(|v| v.is_finite()));
        self.0.push(t);
    }
}

#[test]
fn storm_solve_keeps_the_rules() {
    let dir = common::scratch("crossing-storm-solve");
    let path = dir.join("small.toml");
    std::fs::write(&path, SMALL).unwrap();
    let scene = Scene::load(&path, None).unwrap();
    // 160 s at 0.25 s: 10 m/s, up to 19 m/s in the middle and back (wind from the east,
    // normal to the north-south axis: normal component = mean speed).
    let n = 640;
    let mean: Vec<f64> = (0..n)
        .map(|p| {
            let t = p as f64 / (n - 1) as f64;
            10.0 + 9.0 * (std::f64::consts::PI * t).sin().powi(2)
        })
        .collect();
    let passage = Passage {
        dt_s: 0.25,
        start_s: 0.0,
        speed_10m_1min_mps: mean.clone(),
        normal_speed_mps: mean.clone(),
        direction_deg: vec![90.0; n],
        mean_speed_mps: mean,
    };
    let tl = scene.storm_timeline(&passage).unwrap();
    let states: Vec<TrafficState> = tl.segments.iter().map(|s| s.state).collect();
    use TrafficState::*;
    assert_eq!(states, vec![Open, Restricted, Closed, Restricted, Open]);
    let wind = scene
        .hurricane_wind(&passage, &mut stream(1, 0, Purpose::HurricaneField, 0))
        .unwrap();
    // Wind from the east across a north-pointing axis blows towards −x's left, +y (west).
    assert_eq!(wind.side, WindSide::TowardPositiveY);
    let mut rng = stream(1, 0, Purpose::TrafficStream, 0);
    let arrivals = scene.storm_arrivals(&tl, 3000.0, &mut rng).unwrap();
    let roads = vec![RoadTrack::flat(); 2 * scene.lanes()];
    let length = scene.deck.length_m();
    let classes = scene.classes();
    let mut seen = [0usize; 3];
    let mut times = Times(Vec::new());
    let report = scene
        .solve_hurricane(
            &wind,
            &tl,
            &arrivals,
            &roads,
            &mut times,
            |ids, runs, v| {
                let state = tl.state_at(v.time_s);
                let mut offset = 0;
                for (k, run) in runs.iter().enumerate() {
                    let nc = run.vehicle.contacts.len();
                    let on_deck = v.active[k]
                        && v.contact_x_m[offset..offset + nc]
                            .iter()
                            .any(|x| (0.0..=length).contains(x));
                    offset += nc;
                    if !on_deck {
                        continue;
                    }
                    let high = classes[arrivals[ids[k]].vehicle].high_profile;
                    assert_ne!(state, Closed, "vehicle on the deck at {} s", v.time_s);
                    assert!(
                        !(high && state == Restricted),
                        "high-profile vehicle on the deck at {} s",
                        v.time_s
                    );
                    seen[match state {
                        Open => 0,
                        Restricted => 1,
                        Closed => 2,
                    }] += 1;
                }
            },
            |_| {},
        )
        .unwrap();
    assert!(seen[0] > 0 && seen[1] > 0, "{seen:?}");
    assert!(report.wind_only_steps > 0 && report.traffic_steps > 0);
    assert!(report.windows >= 2);
    // One stream: strictly increasing times from the start to the end of the passage.
    assert!(times.0.windows(2).all(|w| w[1] > w[0]));
    assert!((times.0.last().unwrap() - tl.end_s).abs() < 0.1);
}
