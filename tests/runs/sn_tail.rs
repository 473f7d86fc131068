//! The S-N tail rule is a named, visible choice (issue #15), end to end on the measured-spectrum
//! study (self-contained: no shared helpers).
//!
//! * `sn_tail_sensitivity.parquet` holds continue, slope5 and cutoff for the first detail; the
//!   row of the rule the run used equals the run's own P_f and standard error at the horizon
//!   (reliability.parquet, conditional, scenario `all`) and the mean of realisations.parquet's
//!   `damage_at_horizon` bit for bit (one block: the same additions in the same order); damage
//!   and P_f are ordered continue ≥ slope5 ≥ cutoff.
//! * `tail = "cutoff"` in the study makes cutoff the used rule, with the same three rows.
//! * `stormlife check` prints the rule; a suffix contradicting `tail` exits 2.

use arrow_array::cast::AsArray;
use arrow_array::types::UInt16Type;
use std::path::{Path, PathBuf};

const N: u64 = 300;

use crate::common::{floats, read_parquet as read, stormlife, strings};

/// The measured-spectrum study with its detail's curve line replaced by `curve_lines`, written
/// to the test's temporary folder (data files by absolute path).
fn study_with(name: &str, curve_lines: &str) -> PathBuf {
    let root = env!("CARGO_MANIFEST_DIR");
    let text = std::fs::read_to_string(Path::new(root).join("studies/measured-spectrum.toml"))
        .unwrap()
        .replace("curve = \"aashto:C'\"", curve_lines)
        .replace("file = \"data/", &format!("file = \"{root}/studies/data/"));
    let path = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("{name}.toml"));
    std::fs::write(&path, text).unwrap();
    path
}

/// (rule, mean damage, pf, pf_se, used) rows, and the run's own horizon values.
struct Run {
    rows: Vec<(String, f64, f64, f64, bool)>,
    own_pf: (f64, f64),
    own_mean_damage: f64,
    stdout: String,
}

/// (rule, mean damage, pf, pf_se, used) per row of a run's `sn_tail_sensitivity.parquet`.
fn sensitivity_rows(out: &Path) -> Vec<(String, f64, f64, f64, bool)> {
    let mut rows = Vec::new();
    for b in read(&out.join("sn_tail_sensitivity.parquet")) {
        let used = b.column_by_name("used").unwrap().as_boolean().clone();
        let (rule, d, p, se) = (
            strings(&b, "tail_rule"),
            floats(&b, "mean_damage_at_horizon"),
            floats(&b, "pf_at_horizon"),
            floats(&b, "pf_se_at_horizon"),
        );
        for i in 0..b.num_rows() {
            rows.push((rule[i].clone(), d[i], p[i], se[i], used.value(i)));
        }
    }
    rows
}

fn run(study: &Path, name: &str) -> Run {
    let out = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&out);
    let o = stormlife(&[
        "run",
        study.to_str().unwrap(),
        "--realisations",
        &N.to_string(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let rows = sensitivity_rows(&out);
    let mut own_pf = None;
    let mut last_year = 0;
    for b in read(&out.join("reliability.parquet")) {
        let (sc, est, pf, se) = (
            strings(&b, "scenario"),
            strings(&b, "estimator"),
            floats(&b, "pf"),
            floats(&b, "pf_se"),
        );
        let year = b
            .column_by_name("year")
            .unwrap()
            .as_primitive::<UInt16Type>();
        for i in 0..b.num_rows() {
            if sc[i] == "all" && est[i] == "conditional" && year.value(i) >= last_year {
                last_year = year.value(i);
                own_pf = Some((pf[i], se[i]));
            }
        }
    }
    let mut sum = 0.0;
    for b in read(&out.join("realisations.parquet")) {
        for d in floats(&b, "damage_at_horizon") {
            sum += d;
        }
    }
    Run {
        rows,
        own_pf: own_pf.unwrap(),
        own_mean_damage: sum / N as f64,
        stdout: String::from_utf8_lossy(&o.stdout).into_owned(),
    }
}

fn check_run(r: &Run, used_rule: &str) {
    let rules: Vec<&str> = r.rows.iter().map(|x| x.0.as_str()).collect();
    assert_eq!(rules, ["continue", "slope5", "cutoff"]);
    let used: Vec<&(String, f64, f64, f64, bool)> = r.rows.iter().filter(|x| x.4).collect();
    assert_eq!(used.len(), 1);
    assert_eq!(used[0].0, used_rule);
    assert_eq!(
        used[0].2.to_bits(),
        r.own_pf.0.to_bits(),
        "P_f of the used rule"
    );
    assert_eq!(
        used[0].3.to_bits(),
        r.own_pf.1.to_bits(),
        "se of the used rule"
    );
    assert_eq!(
        used[0].1.to_bits(),
        r.own_mean_damage.to_bits(),
        "mean damage of the used rule"
    );
    for w in r.rows.windows(2) {
        assert!(w[0].1 >= w[1].1, "damage ordered: {:?}", r.rows);
        assert!(w[0].2 >= w[1].2, "P_f ordered: {:?}", r.rows);
    }
    assert!(
        r.rows[0].1 > r.rows[2].1,
        "the rule matters here: {:?}",
        r.rows
    );
    assert!(r.stdout.contains("S-N tail rule of"), "{}", r.stdout);
}

#[test]
fn sensitivity_rows_of_the_measured_study() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let default = run(
        &root.join("studies/measured-spectrum.toml"),
        "new_sn_tail_default",
    );
    check_run(&default, "continue");

    let cutoff = study_with(
        "new_sn_tail_cutoff",
        "curve = \"aashto:C'\"\ntail = \"cutoff\"",
    );
    let c = run(&cutoff, "new_sn_tail_cutoff");
    check_run(&c, "cutoff");
    // The same realisations and cycles: the three rows agree with the default run's whatever
    // rule the run used (to rounding: the closed form vs quadrature of the conditional
    // estimator differs for continue).
    for (a, b) in default.rows.iter().zip(&c.rows) {
        assert!((a.1 - b.1).abs() <= 1e-12 * a.1, "{a:?} {b:?}");
        assert!((a.2 - b.2).abs() <= 1e-6 * a.2.max(1e-300), "{a:?} {b:?}");
    }
}

#[test]
fn check_prints_the_rule_and_a_conflict_exits_2() {
    let o = stormlife(&["check", "studies/measured-spectrum.toml"]);
    assert!(o.status.success());
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        stdout.contains("S-N curve aashto:C', below threshold: continue"),
        "{stdout}"
    );

    let slope5 = study_with("new_sn_tail_slope5", "curve = \"en:71\"");
    let o = stormlife(&["check", slope5.to_str().unwrap()]);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(
        stdout.contains("S-N curve en:71, below threshold: slope5"),
        "{stdout}"
    );

    let conflict = study_with(
        "new_sn_tail_conflict",
        "curve = \"aashto:C'/cutoff\"\ntail = \"slope5\"",
    );
    let o = stormlife(&["check", conflict.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(stderr.contains("tail"), "{stderr}");

    let same = study_with(
        "new_sn_tail_same",
        "curve = \"aashto:C'/cutoff\"\ntail = \"cutoff\"",
    );
    assert!(
        stormlife(&["check", same.to_str().unwrap()])
            .status
            .success()
    );

    let bad = study_with(
        "new_sn_tail_bad",
        "curve = \"aashto:C'\"\ntail = \"sometimes\"",
    );
    assert_eq!(
        stormlife(&["check", bad.to_str().unwrap()]).status.code(),
        Some(2)
    );
}

/// The sensitivity table judges the same exposure under each tail rule, the multiple-presence
/// increment included (issue #16). Reference: the same run without it. The presence windows
/// draw from streams of their own and the library's filling is judged on the crossing and wind
/// cells only, so on the quick study (16 realisations, same seed) switching `[library]
/// multiple_presence` on changes the everyday exposure by the increment alone (+4 % of the
/// mean damage, README): every row of the table must move with it, the used rule's and the
/// others'. Before 2026-12-25 the rows of the other rules left the increment out and stayed
/// equal bit for bit.
#[test]
fn sensitivity_rows_carry_the_multiple_presence_increment() {
    let run_quick = |name: &str, presence: bool| {
        let out = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(name);
        let _ = std::fs::remove_dir_all(&out);
        let flag = format!("library.multiple_presence={presence}");
        let o = stormlife(&[
            "run",
            "studies/quick.toml",
            "--realisations",
            "16",
            "--quiet",
            "--no-library-cache",
            "--set",
            &flag,
            "--out",
            out.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        sensitivity_rows(&out)
    };
    let off = run_quick("presence_tail_off", false);
    let on = run_quick("presence_tail_on", true);
    assert_eq!(off.len(), 3);
    for (a, b) in off.iter().zip(&on) {
        assert_eq!((&a.0, a.4), (&b.0, b.4));
        assert!(
            b.1 > a.1,
            "{}: {} with presence vs {} without",
            a.0,
            b.1,
            a.1
        );
    }
}
