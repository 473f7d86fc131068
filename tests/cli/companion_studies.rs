//! Companion studies (issue #6): `extends` / `remove` composition, every study in `studies/`
//! valid, and the traffic-only and road-class companions run through the physics pipeline.
//!
//! * Composition: a companion takes its base's sections, `remove` deletes tables and keys by
//!   dotted name (a name that is not there is an error naming it, exit 2), its own tables merge
//!   key by key; `remove` without `extends` and an `extends` cycle are errors.
//! * Traffic only (still air, no hurricanes, no corrosion): every realisation's damage is
//!   traffic damage, the wind and hurricane parts are exactly 0 and there are no events.
//! * Road classes on common random numbers: the library's road profiles are the same random
//!   field scaled by √φ(n0) (fields/road.rs), so a rougher class loads every crossing more
//!   and the mean damage at the horizon must rise from class "good" to "average" to "poor".

use crate::common;

use std::path::Path;

fn write(dir: &Path, name: &str, text: &str) -> String {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p.to_str().unwrap().to_string()
}

#[test]
fn every_study_in_studies_is_valid() {
    let mut n = 0;
    for entry in std::fs::read_dir(common::repo("studies")).unwrap() {
        let p = entry.unwrap().path();
        // Life-cycle studies (they judge details); girder.toml is a bridge model for `modes`.
        let is_study = p.extension().is_some_and(|e| e == "toml") && {
            let text = std::fs::read_to_string(&p).unwrap();
            text.contains("\n[detail]")
                || text.contains("\n[[detail]]")
                || text.contains("\nextends")
        };
        if is_study {
            let o = common::stormlife(&["check", p.to_str().unwrap()]);
            assert!(
                o.status.success(),
                "{}: {}",
                p.display(),
                common::stderr(&o)
            );
            // The resolved plan states the admittance: the default study assumes Sears.
            if p.ends_with("luling.toml") {
                let out = String::from_utf8_lossy(&o.stdout);
                assert!(
                    out.contains(
                        "admittance of the deck's buffeting forces Sears (thin aerofoil, Sears 1941)"
                    ),
                    "{out}"
                );
            }
            n += 1;
        }
    }
    assert!(
        n >= 9,
        "the default, quick, measured, girder and companion studies"
    );
}

#[test]
fn extends_and_remove_compose_a_study() {
    let dir = common::scratch("companion_compose");
    let base = common::repo("studies/luling.toml");
    let base = base.to_str().unwrap();
    // A key of the base replaced, a table removed.
    let ok = write(
        &dir,
        "ok.toml",
        &format!(
            "schema_version = 1\nextends = \"{base}\"\nremove = [\"hurricanes\"]\n[study]\nname = \"x\"\nservice_life_y = 30\n"
        ),
    );
    let o = common::stormlife(&["check", &ok]);
    assert!(o.status.success(), "{}", common::stderr(&o));
    let text = common::stdout(&o);
    assert!(text.contains("service life 30 years"), "{text}");
    // A name that is not in the base.
    let typo = write(
        &dir,
        "typo.toml",
        &format!("schema_version = 1\nextends = \"{base}\"\nremove = [\"hurricane\"]\n"),
    );
    let o = common::stormlife(&["check", &typo]);
    assert_eq!(o.status.code(), Some(2));
    let err = common::stderr(&o);
    assert!(
        err.contains("remove") && err.contains("\"hurricane\""),
        "{err}"
    );
    // `remove` alone.
    let alone = write(&dir, "alone.toml", "schema_version = 1\nremove = [\"x\"]\n");
    let o = common::stormlife(&["check", &alone]);
    assert_eq!(o.status.code(), Some(2));
    assert!(common::stderr(&o).contains("needs `extends`"));
    // A cycle.
    write(&dir, "a.toml", "extends = \"b.toml\"\n");
    let b = write(&dir, "b.toml", "extends = \"a.toml\"\n");
    let o = common::stormlife(&["check", &b]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        common::stderr(&o).contains("cycle"),
        "{}",
        common::stderr(&o)
    );
}

/// Run `study` (a path) with `n` realisations into `out`.
fn run(study: &str, n: &str, out: &Path) {
    let o = common::stormlife(&[
        "run",
        study,
        "--realisations",
        n,
        "--quiet",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{study}: {}", common::stderr(&o));
}

fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len() as f64
}

#[test]
fn traffic_only_and_road_classes() {
    let dir = common::scratch("companion_run");
    let traffic = dir.join("traffic");
    run("studies/luling-traffic.toml", "8", &traffic);
    let col = |d: &Path, c: &str| common::f64_column(&d.join("realisations.parquet"), c);
    let total = col(&traffic, "damage_at_horizon");
    let from_traffic = col(&traffic, "damage_traffic_at_horizon");
    // Every detail takes damage, the deck-plate splice least: its ranges (≤ 15 MPa under a
    // 325 kN truck, `check`'s hand check) reach EN 1993-1-9's cut-off Δσ_L = 28.7 MPa only
    // for trucks of about 620 kN and more, 1 in 1,700 of the study's lognormal gross weights
    // (median 239 kN, ζ = 0.294: z = 3.25), which the top gross-weight stratum of the library
    // samples (METHOD.md §10). Measured (8 realisations): splice 7.4e-4, deck edge 1.9e-3,
    // mid-span flange 1.1e-2, rib-to-deck weld 1.3.
    let details = common::all_strings(
        &common::read_parquet(&traffic.join("realisations.parquet")),
        "detail",
    );
    let mean_of = |want: &str| {
        let d: Vec<f64> = total
            .iter()
            .zip(&details)
            .filter(|(_, n)| *n == want)
            .map(|(d, _)| *d)
            .collect();
        assert!(!d.is_empty(), "{want}");
        mean(&d)
    };
    for (d, name) in total.iter().zip(&details) {
        assert!(*d > 0.0, "{name}");
    }
    let splice = mean_of("deck_plate_splice_wheel_path");
    for other in [
        "deck_top_edge_at_stay_anchorage",
        "deck_bottom_flange_midspan",
        "rib_to_deck_wheel_path",
    ] {
        assert!(splice < mean_of(other), "splice {splice} vs {other}");
    }
    assert!(
        splice < 0.1 * mean_of("deck_bottom_flange_midspan"),
        "{splice}"
    );
    assert_eq!(total, from_traffic);
    for c in ["damage_wind_at_horizon", "damage_hurricanes_at_horizon"] {
        assert!(col(&traffic, c).iter().all(|&d| d == 0.0), "{c}");
    }
    let events: usize = common::read_parquet(&traffic.join("events.parquet"))
        .iter()
        .map(|b| b.num_rows())
        .sum();
    assert_eq!(events, 0);

    // Road classes held for the whole life, on the traffic-only companion (fast: no wind).
    let base = common::repo("studies/luling-traffic.toml");
    let mut damage = Vec::new();
    for class in ["good", "average", "poor"] {
        let study = write(
            &dir,
            &format!("road-{class}.toml"),
            &format!(
                "schema_version = 1\nextends = \"{}\"\nremove = [\"road.deterioration\"]\n[road]\nclass = \"{class}\"\n",
                base.display()
            ),
        );
        let out = dir.join(class);
        run(&study, "8", &out);
        damage.push(mean(&col(&out, "damage_at_horizon")));
    }
    assert!(
        damage[0] < damage[1] && damage[1] < damage[2],
        "mean damage at 100 y, good / average / poor: {damage:?}"
    );
}

/// The frozen benchmark copy of the default study (issue #20, studies/bench/luling-v0.1.toml)
/// stays valid, and it models what c866a39 modelled: without its removed
/// `[[corrosion.migration]]` step, c866a39 applied no fatigue-strength loss, so today's
/// default `fatigue_strength = "curve"` must leave both of its (welded) details unchanged.
#[test]
fn frozen_benchmark_study_is_valid_and_keeps_the_curves() {
    // Today's engine reads the frozen study through its `-today` variant (no deck_points,
    // c866a39's plain library): the frozen file itself is refused for one of them.
    let frozen = common::repo("studies/bench/luling-v0.1.toml");
    let o = common::stormlife(&["check", frozen.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    let err = common::stderr(&o);
    assert!(
        err.contains("wind.deck_points") || err.contains("library.target_cov"),
        "{err}"
    );
    let p = common::repo("studies/bench/luling-v0.1-today.toml");
    let o = common::stormlife(&["check", p.to_str().unwrap()]);
    assert!(o.status.success(), "{}", common::stderr(&o));
    let text = common::stdout(&o);
    for d in [
        "deck_bottom_flange_midspan",
        "deck_top_edge_at_stay_anchorage",
    ] {
        assert!(
            text.contains(&format!("{d}: unchanged (welded")),
            "{d}: {text}"
        );
    }
    assert!(text.contains("passages 8.0 h"), "{text}");
}
