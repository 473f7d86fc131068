//! Reference: issue #18 (the deck panel's influence surfaces "cached like the library"). A run
//! of a study with local deck details stores the panel's surfaces in the library's cache
//! folder; a run that simulates its library with the surfaces in the cache reads them instead
//! of solving the panel, and its result tables are byte-identical to the cold run's (the cache
//! stores every f64's bits, so there is no tolerance). `run --library-only` fills the surfaces
//! too, even when the library is already cached; `cache list` shows them as a deck panel and
//! `cache clean` removes them.

use crate::common::{self, path_str as s, stderr, stdout, succeeds as ok};

/// The quick study with a small orthotropic deck panel (1.8 m, 3 ribs, one 2 m bay, coarse
/// mesh; its grid at the 45 mm along-deck spacing the coupling needs) and a rib-to-deck
/// detail under the right wheels of the eastbound lane (y = −1.8 m, HS20 half gauge 1.1 m).
/// `target_cov = 0`: a fixed library, so a run stays a few seconds.
fn study(dir: &std::path::Path) -> std::path::PathBuf {
    let path = dir.join("quick-deck.toml");
    let text = format!(
        r#"schema_version = 1
extends = "{}"

[bridge.orthotropic_deck]
width_m = 1.8
deck_plate_thickness_mm = 16.0
element_m = 0.1
element_length_m = 0.15
surfacing_thickness_mm = 50.0

[bridge.orthotropic_deck.rib]
top_width_mm = 300.0
bottom_width_mm = 180.0
depth_mm = 280.0
thickness_mm = 8.0
spacing_mm = 600.0

[bridge.orthotropic_deck.floor_beam]
spacing_m = 2.0
bays = 1
web_depth_mm = 900.0
web_thickness_mm = 12.0
flange_width_mm = 300.0
flange_thickness_mm = 20.0

[bridge.orthotropic_deck.grid]
x_count = 37
y_count = 9

[[bridge.orthotropic_deck.detail]]
name = "rib_to_deck"
kind = "rib_to_deck"
rib = 1
wall = "right"
side = "outside"
x_m = 1.0
curve = "en:71"
reference = "EN 1993-1-9 Table 8.8 detail 7"

[[bridge.detail]]
name = "girder_bottom_flange_midspan_2"
deck_x_m = 50.0
y_m = 0.0
z_m = -1.356

[[bridge.detail]]
name = "rib_to_deck_wheel_path"
local = "rib_to_deck"
deck_x_m = 50.0
y_m = -2.9
z_m = 0.3

[[detail]]
name = "girder_bottom_flange_midspan_2"
curve = "aashto:E'"

[[detail]]
name = "rib_to_deck_wheel_path"
curve = "en:71"

[library]
target_cov = 0.0
"#,
        common::repo("studies/quick.toml").display()
    );
    std::fs::write(&path, text).unwrap();
    path
}

const TABLES: [&str; 4] = [
    "reliability.parquet",
    "realisations.parquet",
    "annual.parquet",
    "conditions.parquet",
];

#[test]
fn the_deck_panel_is_cached_and_read_back_exactly() {
    let dir = common::scratch("panel_cache");
    let study = study(&dir);
    let cache = dir.join("cache");
    let files = |kind: &str| -> Vec<std::path::PathBuf> {
        std::fs::read_dir(&cache)
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| p.file_name().unwrap().to_string_lossy().starts_with(kind))
            .collect()
    };
    let run = |out: &str| {
        let o = ok(&[
            "run",
            s(&study),
            "--realisations",
            "4",
            "--library-cache",
            s(&cache),
            "--out",
            s(&dir.join(out)),
        ]);
        format!("{}{}", stdout(&o), stderr(&o))
    };
    // Cold: the panel solved and stored beside the library.
    let cold = run("cold");
    assert!(cold.contains("influence surfaces cached in"), "{cold}");
    assert_eq!(files("deckpanel-").len(), 1);
    assert_eq!(files("library-").len(), 1);
    // The library removed, the surfaces kept: the library is simulated anew on surfaces read
    // from the cache, and the results are the cold run's, byte for byte.
    std::fs::remove_file(&files("library-")[0]).unwrap();
    let warm = run("warm");
    assert!(warm.contains("influence surfaces read from"), "{warm}");
    assert!(warm.contains("deck panel (from the cache)"), "{warm}");
    assert!(!warm.contains("influence surfaces cached in"), "{warm}");
    for f in TABLES {
        assert_eq!(
            std::fs::read(dir.join("cold").join(f)).unwrap(),
            std::fs::read(dir.join("warm").join(f)).unwrap(),
            "{f} differs between the cold and the warm deck-panel cache"
        );
    }
    // The library job fills the surfaces even when its library is cached.
    std::fs::remove_file(&files("deckpanel-")[0]).unwrap();
    let job = ok(&[
        "run",
        s(&study),
        "--realisations",
        "4",
        "--library-only",
        "--library-cache",
        s(&cache),
    ]);
    assert!(stdout(&job).contains("already cached"), "{}", stdout(&job));
    assert!(
        stderr(&job).contains("influence surfaces cached in"),
        "{}",
        stderr(&job)
    );
    assert_eq!(files("deckpanel-").len(), 1);
    // Listed as a deck panel of the study, without a seed; cleaned with the library.
    let listed = stdout(&ok(&["cache", "list", s(&cache)]));
    assert!(listed.contains("1 libraries, 1 deck panels"), "{listed}");
    assert!(
        listed
            .lines()
            .any(
                |l| l.split_whitespace().collect::<Vec<_>>()[..].starts_with(&["deck_panel"])
                    && l.contains("quick")
            ),
        "{listed}"
    );
    let cleaned = stdout(&ok(&["cache", "clean", s(&cache)]));
    assert!(
        cleaned.contains("removed 1 libraries and 1 deck panels"),
        "{cleaned}"
    );
    assert!(files("deckpanel-").is_empty());
}
