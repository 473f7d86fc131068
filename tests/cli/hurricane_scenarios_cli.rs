//! Bad input of the hurricane climate scenario (`[hurricanes.climate]`) and boundary layer
//! (`[hurricanes.boundary_layer]`), issue #17: each refused with exit 2 naming the key, the
//! value and the allowed range; both companion studies check, and `check` of the boundary-layer
//! companion prints the same Luling site.

use crate::common::{refused, succeeds};

/// `check studies/quick.toml --set …` must exit 2 with every needle in its message.
fn refused_with(set: &[&str], needles: &[&str]) {
    let mut args = vec!["check", "studies/quick.toml", "--quiet"];
    for s in set {
        args.extend(["--set", s]);
    }
    refused(&args, needles);
}

const RATE: &str = "hurricanes.climate.rate_change_per_century";
const INTENSITY: &str = "hurricanes.climate.intensity_change_per_century";

#[test]
fn climate_scenario_bad_input_names_key_and_range() {
    // Outside the fixed bounds.
    refused_with(
        &[&format!("{RATE}=-1.5"), &format!("{INTENSITY}=0.0")],
        &[RATE, "-1.5", "allowed range is -1 to 2"],
    );
    refused_with(
        &[&format!("{RATE}=0.0"), &format!("{INTENSITY}=0.6")],
        &[INTENSITY, "0.6", "allowed range is -0.5 to 0.5"],
    );
    // A rate that turns negative within the service life (150 years at −1 per century).
    refused_with(
        &[
            "study.service_life_y=150",
            "study.life_horizon_y=150",
            &format!("{RATE}=-1.0"),
            &format!("{INTENSITY}=0.0"),
        ],
        &[
            RATE,
            "150-year service life",
            "allowed range is -0.6667 to 2",
        ],
    );
    // One trend alone is not a scenario: both keys are required.
    refused_with(
        &[&format!("{RATE}=-0.1")],
        &["intensity_change_per_century"],
    );
    // An unknown key of the table.
    refused_with(
        &[
            &format!("{RATE}=0.0"),
            &format!("{INTENSITY}=0.0"),
            "hurricanes.climate.duration_change_per_century=0.1",
        ],
        &["duration_change_per_century"],
    );
}

#[test]
fn boundary_layer_bad_input_names_key_and_range() {
    refused_with(
        &["hurricanes.boundary_layer.turbulence=\"esdu\""],
        &[
            "hurricanes.boundary_layer.turbulence",
            "esdu",
            "log_law, esdu85020",
        ],
    );
    refused_with(
        &["hurricanes.boundary_layer.sectors=[{ from_deg = 0.0, z0_m = 3.0 }]"],
        &[
            "hurricanes.boundary_layer.sectors[0].z0_m",
            "3",
            "allowed range is",
        ],
    );
    refused_with(
        &[
            "hurricanes.boundary_layer.sectors=[{ from_deg = 90.0, z0_m = 0.3 }, { from_deg = 45.0, z0_m = 0.003 }]",
        ],
        &[
            "hurricanes.boundary_layer.sectors[1].from_deg",
            "45",
            "strictly increasing",
        ],
    );
    refused_with(
        &["hurricanes.boundary_layer.sectors=[]"],
        &["hurricanes.boundary_layer.sectors", "1 to 16 sectors"],
    );
}

#[test]
fn companion_studies_of_the_scenarios_check() {
    succeeds(&["check", "studies/luling-climate.toml", "--quiet"]);
    succeeds(&["check", "studies/luling-boundary-layer.toml", "--quiet"]);
}

/// Reference: the per-step turbulence scaling reaches the `wind` command's field. With the
/// ESDU 85020 relation and no sectors the mean wind and the synthesis are today's (same seed,
/// same Ū(t)), so every sample of u and of w is today's times g = (σ_u/u*)_ESDU/√6, evaluated
/// with u* = κŪ/ln(z/z0) at the quick study's deck (15 m, z0 = 0.003 m, 29.93° N); 1e-9
/// relative (one product, the ratio of two stored doubles). With a land sector the
/// deck-height mean of the samples from it falls by the terrain ratio.
#[test]
fn wind_command_scales_the_passage_turbulence_step_by_step() {
    use stormlife::fields::boundary_layer::{IntensityModel, terrain_speed_ratio};
    use stormlife::fields::hurricane::coriolis;
    use stormlife::fields::spectra::friction_velocity;
    let dir = crate::common::scratch("wind_boundary_layer");
    let run = |name: &str, set: &[&str]| {
        let out = dir.join(name);
        let mut args = vec![
            "wind",
            "studies/quick.toml",
            "--quiet",
            "--out",
            out.to_str().unwrap(),
        ];
        for s in set {
            args.extend(["--set", s]);
        }
        succeeds(&args);
        crate::common::read_parquet(&out)
    };
    let col = |b: &[arrow_array::RecordBatch], c: &str| -> Vec<f64> {
        b.iter().flat_map(|x| crate::common::floats(x, c)).collect()
    };
    let plain = run("plain.parquet", &[]);
    let esdu = run(
        "esdu.parquet",
        &["hurricanes.boundary_layer.turbulence=\"esdu85020\""],
    );
    let (z, z0, f) = (15.0, 0.003, coriolis(29.93));
    let speed = col(&plain, "mean_speed_mps");
    assert_eq!(speed, col(&esdu, "mean_speed_mps"));
    let (u0, u1) = (col(&plain, "u_mps"), col(&esdu, "u_mps"));
    let (w0, w1) = (col(&plain, "w_mps"), col(&esdu, "w_mps"));
    let mut checked = 0;
    for i in 0..speed.len() {
        let u_star = friction_velocity(speed[i], z, z0);
        let gu = IntensityModel::Esdu85020.sigma_u_over_ustar(z, z0, u_star, f) / 6f64.sqrt();
        if u0[i].abs() > 1e-6 {
            assert!((u1[i] / u0[i] / gu - 1.0).abs() < 1e-9, "row {i}");
            checked += 1;
        }
        if w0[i].abs() > 1e-6 {
            assert!((w1[i] / w0[i] / gu - 1.0).abs() < 1e-9, "row {i}");
        }
    }
    assert!(checked > speed.len() / 2, "{checked} of {}", speed.len());
    let land = run(
        "land.parquet",
        &[
            "hurricanes.boundary_layer.sectors=[{ from_deg = 0.0, z0_m = 0.3 }, { from_deg = 180.0, z0_m = 0.003 }]",
        ],
    );
    let (s1, dir0) = (col(&land, "mean_speed_mps"), col(&plain, "direction_deg"));
    let r = terrain_speed_ratio(z0, 0.3, z);
    for i in 0..speed.len() {
        let want = if dir0[i] < 180.0 {
            r * speed[i]
        } else {
            speed[i]
        };
        assert!((s1[i] - want).abs() <= 1e-12 * speed[i], "row {i}");
    }
}

/// `wind --storm` on the window set by the wind (issue #17): with `[hurricanes] window =
/// "wind"` the record of Ida (AL092021) at the quick study's site starts and ends below the
/// threshold (17.9 m/s, the window widened by one 60-s clock step on each side, so the
/// crossings lie inside), reaches it inside, and spans a whole number of 30-min quanta longer
/// than the fixed 1-h window; a threshold the storm never reaches is refused (exit 2) naming
/// the key. Coarse steps (dt 4 s, cut-off 0.1 Hz) keep the file small.
#[test]
fn wind_command_replays_a_storm_on_its_wind_window() {
    let dir = crate::common::scratch("wind_window_storm");
    let out = dir.join("ida.parquet");
    let base = [
        "wind",
        "studies/quick.toml",
        "--quiet",
        "--storm",
        "AL092021",
        "--set",
        "hurricanes.window=\"wind\"",
        "--set",
        "wind.dt_s=4.0",
        "--set",
        "wind.cutoff_hz=0.1",
    ];
    let mut args = base.to_vec();
    args.extend(["--out", out.to_str().unwrap()]);
    succeeds(&args);
    let batches = crate::common::read_parquet(&out);
    let time: Vec<f64> = batches
        .iter()
        .flat_map(|b| crate::common::floats(b, "time_s"))
        .collect();
    let speed: Vec<f64> = batches
        .iter()
        .flat_map(|b| crate::common::floats(b, "mean_speed_mps"))
        .collect();
    let (t0, t1) = time
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &t| {
            (a.min(t), b.max(t))
        });
    let span_h = (t1 - t0 + 4.0) / 3600.0;
    assert!(span_h > 1.0, "{span_h}");
    assert!(
        ((span_h * 2.0) - (span_h * 2.0).round()).abs() < 1e-9,
        "{span_h}"
    );
    let at = |t: f64| {
        (0..time.len())
            .filter(|&i| time[i] == t)
            .map(|i| speed[i])
            .fold(0.0, f64::max)
    };
    assert!(at(t0) < 17.9 && at(t1) < 17.9, "{} {}", at(t0), at(t1));
    assert!(speed.iter().any(|&u| u >= 17.9));
    let mut refused_args = base.to_vec();
    refused_args.extend(["--set", "hurricanes.window_threshold_mps=99"]);
    crate::common::refused(&refused_args, &["hurricanes.window_threshold_mps", "99"]);
}

/// The historical replay (`model = "hurdat2_replay"`, issue #17) plays one recorded season per
/// service year, so a record period of another length is refused naming the key, the seasons it
/// has and the ones the life needs; it is the recorded climate, so a climate trend or the
/// NOAA-rate landfall decay is refused too; the shipped companion checks.
#[test]
fn historical_replay_bad_input_names_key_and_range() {
    let replay = |set: &[&str], needles: &[&str]| {
        let mut args = vec!["check", "studies/luling-replay.toml", "--quiet"];
        for s in set {
            args.extend(["--set", s]);
        }
        refused(&args, needles);
    };
    replay(
        &["hurricanes.record_period=[1926, 2024]"],
        &[
            "hurricanes.record_period",
            "99 seasons",
            "100-year service life",
            "[1926, 2025]",
        ],
    );
    replay(
        &[
            "study.service_life_y=75",
            "hurricanes.record_period=[1926, 2025]",
        ],
        &[
            "hurricanes.record_period",
            "75-year service life",
            "[1951, 2025]",
        ],
    );
    replay(
        &[
            "hurricanes.climate.rate_change_per_century=0.1",
            "hurricanes.climate.intensity_change_per_century=0.0",
        ],
        &["hurricanes.climate", "hurdat2_replay"],
    );
    replay(
        &["hurricanes.landfall_distance_km=40.0"],
        &["landfall_distance_km", "noaa_rates"],
    );
    succeeds(&["check", "studies/luling-replay.toml", "--quiet"]);
}
