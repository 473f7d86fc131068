//! The default study's local deck details through the public CLI (issue #18): `check`'s AASHTO
//! hand check of the rib-to-deck detail against the same check made here by hand from the
//! influence surface `stormlife influence` writes, and bad local-detail input.
//!
//! Reference: the static stress history of the built-in HS20 (axle loads 35.6 / 142.3 /
//! 142.3 kN at 4.27 m spacings, wheels at ±1.1 m) crawling along the northbound slow lane
//! (y = −5.4 m, forward): its right wheels run at y = −6.5 m, 0.06 m beside the detail's
//! `y_m = −6.56`, so in the panel they run at ŷ + 0.06 with ŷ the weld toe: rib 2's right wall
//! top at 0.3 + 2 · 0.6 + 0.15 = 1.65 m plus the default toe of one plate thickness (16 mm),
//! 1.666 m. The left wheels (2.2 m away) are off the 3.6 m panel's grid, and a transverse
//! plate-bending detail has no global part. The history is Σ wheels P · I(6.0 + x − 337, v),
//! I bilinear on the surface's grid (implemented here, not the engine's); its largest rainflow
//! range is max − min. Tolerance: `check` prints 0.1 MPa (±0.05) and crawls in 5 mm steps, a
//! peak missed by ≤ 2.5 mm at a slope ≤ 0.45 MPa/kN/m under 71.15 kN (0.08 MPa): 0.15 MPa.

use crate::common;

/// I(u, v) bilinear on a grid given as (xs, ys, values[ix + iy·nx]); 0 outside.
fn bilinear(xs: &[f64], ys: &[f64], v: &[f64], x: f64, y: f64) -> f64 {
    if x < xs[0] || x > xs[xs.len() - 1] || y < ys[0] || y > ys[ys.len() - 1] {
        return 0.0;
    }
    let i = xs.partition_point(|&a| a <= x).clamp(1, xs.len() - 1) - 1;
    let j = ys.partition_point(|&a| a <= y).clamp(1, ys.len() - 1) - 1;
    let fx = (x - xs[i]) / (xs[i + 1] - xs[i]);
    let fy = (y - ys[j]) / (ys[j + 1] - ys[j]);
    let at = |a: usize, b: usize| v[a + b * xs.len()];
    (1.0 - fy) * ((1.0 - fx) * at(i, j) + fx * at(i + 1, j))
        + fy * ((1.0 - fx) * at(i, j + 1) + fx * at(i + 1, j + 1))
}

fn number_after(line: &str, key: &str) -> f64 {
    let rest = &line[line.find(key).unwrap_or_else(|| panic!("{key} in {line}")) + key.len()..];
    rest.split_whitespace().next().unwrap().parse().unwrap()
}

#[test]
fn rib_to_deck_hand_check_matches_the_surface() {
    let dir = common::scratch("deck_local");
    let is = dir.join("is.parquet");
    common::succeeds(&[
        "influence",
        "studies/luling.toml",
        "--quiet",
        "--out",
        common::path_str(&is),
    ]);
    let batches = common::read_parquet(&is);
    let names = common::all_strings(&batches, "detail");
    let col = |c: &str| -> Vec<f64> { batches.iter().flat_map(|b| common::floats(b, c)).collect() };
    let (x, y, s) = (col("x_m"), col("y_m"), col("stress_mpa_per_kn"));
    let rows: Vec<usize> = (0..names.len())
        .filter(|&k| names[k] == "rib_to_deck")
        .collect();
    let mut xs: Vec<f64> = rows.iter().map(|&k| x[k]).collect();
    let mut ys: Vec<f64> = rows.iter().map(|&k| y[k]).collect();
    xs.sort_by(f64::total_cmp);
    xs.dedup();
    ys.sort_by(f64::total_cmp);
    ys.dedup();
    let mut values = vec![f64::NAN; xs.len() * ys.len()];
    for &k in &rows {
        let i = xs.iter().position(|&a| a == x[k]).unwrap();
        let j = ys.iter().position(|&a| a == y[k]).unwrap();
        values[i + j * xs.len()] = s[k];
    }
    assert!(values.iter().all(|v| v.is_finite()), "a full grid");
    let v_panel = 1.666 + (-6.5 - -6.56);
    let wheels = [(0.0, 17.8), (4.27, 71.15), (8.54, 71.15)]; // (offset behind the front, kN)
    let (mut hi, mut lo) = (f64::NEG_INFINITY, f64::INFINITY);
    let mut front = 320.0;
    while front < 360.0 {
        let sigma: f64 = wheels
            .iter()
            .map(|&(off, kn)| kn * bilinear(&xs, &ys, &values, 6.0 + front - off - 337.0, v_panel))
            .sum();
        hi = hi.max(sigma);
        lo = lo.min(sigma);
        front += 0.001;
    }
    let range = hi - lo;
    let o = common::succeeds(&["check", "studies/luling.toml"]);
    let out = common::stdout(&o);
    let line = out
        .lines()
        .find(|l| l.trim_start().starts_with("rib_to_deck_wheel_path") && l.contains("range_max"))
        .unwrap_or_else(|| panic!("no hand check line in\n{out}"));
    let printed = number_after(line, "range_max");
    assert!(
        (printed - range).abs() <= 0.15,
        "check's range_max {printed} MPa vs {range:.3} MPa by hand"
    );
    // Fatigue I: 1.75 · 1.15 · range against EN 1993-1-9's Δσ_D = (2/5)^(1/3) · 71 = 52.3 MPa.
    let fatigue_i = number_after(line, "Fatigue I");
    assert!((fatigue_i - 1.75 * 1.15 * printed).abs() <= 0.1 + 1.75 * 1.15 * 0.05);
    assert!((number_after(line, "threshold") - 52.3).abs() <= 0.05);
    assert!(line.contains("finite life"), "{line}");
    // The edge ratios by hand from the same surface: the largest |I| on the first and last
    // rows along the deck (ends) and columns across (sides) over the peak |I|; `check` prints
    // them to 3 decimals (±0.0005), and warns of a cut-off above 1 % naming the detail, the
    // edge and the key to change.
    let (nx, ny) = (xs.len(), ys.len());
    let peak = values.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    let (mut ends, mut sides) = (0.0_f64, 0.0_f64);
    for j in 0..ny {
        for i in 0..nx {
            let v = values[i + j * nx].abs();
            if i == 0 || i + 1 == nx {
                ends = ends.max(v);
            }
            if j == 0 || j + 1 == ny {
                sides = sides.max(v);
            }
        }
    }
    let local = out
        .lines()
        .find(|l| l.contains("local      rib_to_deck_wheel_path"))
        .unwrap_or_else(|| panic!("no local line in\n{out}"));
    let after = |key: &str| -> f64 {
        let rest = &local[local.find(key).unwrap() + key.len()..];
        rest.trim_start()
            .split([',', ')'])
            .next()
            .unwrap()
            .parse()
            .unwrap()
    };
    assert!(
        (after("(ends") - ends / peak).abs() <= 5e-4,
        "{local}: ends {}",
        ends / peak
    );
    assert!(
        (after("sides") - sides / peak).abs() <= 5e-4,
        "{local}: sides {}",
        sides / peak
    );
    assert!(
        sides / peak > 0.01,
        "the default panel's sides are cut off above 1 %"
    );
    let warning = out
        .lines()
        .find(|l| {
            l.contains("warning: the influence surface of local detail rib_to_deck_wheel_path")
        })
        .unwrap_or_else(|| panic!("no edge warning in\n{out}"));
    assert!(
        warning.contains("at its sides") && warning.contains("bridge.orthotropic_deck.width_m"),
        "{warning}"
    );
}

#[test]
fn bad_local_details_exit_2_naming_the_key() {
    let study = std::fs::read_to_string(common::repo("studies/luling.toml")).unwrap();
    let dir = common::scratch("deck_local_bad");
    let cases: [(&str, &str, &[&str]); 4] = [
        (
            "local = \"rib_to_deck\"",
            "local = \"rib_to_web\"",
            &["bridge.detail[3].local", "rib_to_web", "rib_to_deck"],
        ),
        ("x_count = 257", "x_count = 81", &["grid.x_count", "46 mm"]),
        (
            "wander = \"en1991_2\"",
            "wander = \"lognormal\"",
            &["vehicles.wander", "en1991_2"],
        ),
        (
            "wander = \"en1991_2\"",
            "wander = { offsets_m = [-0.1, 0.1], probabilities = [0.5, 0.4] }",
            &["vehicles.wander.probabilities", "sum to 1"],
        ),
    ];
    for (k, (from, to, needles)) in cases.iter().enumerate() {
        assert!(study.contains(from), "{from}");
        let path = dir.join(format!("bad_{k}.toml"));
        std::fs::write(&path, study.replacen(from, to, 1)).unwrap();
        let o = common::stormlife(&["check", common::path_str(&path)]);
        let err = common::stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{to}: {err}");
        for n in *needles {
            assert!(err.contains(n), "{to}: `{n}` not in {err}");
        }
    }
}
