//! The answer an engineer can use (issue #15), end to end on the quick physics study (6
//! realisations, self-contained: no shared helpers).
//!
//! * Series system: its conditional P_f is at least each detail's and at most their sum, in
//!   every scenario and year, and positive wherever a detail's is (1 − Π(1 − pᵢ) used to round
//!   to 0 for details below 1e-16). `≥` is exact: the system is floored at the largest detail
//!   per realisation and the float sums over realisations are monotone; `≤ Σ` allows 1e-12
//!   relative for rounding.
//! * Clopper–Pearson: `pf_upper_95` is null for every conditional row; for every indicator row
//!   with no failure it is 1 − 0.05^(1/N) (closed form, 1e-14 relative), and the run summary
//!   prints the bound instead of `0 ± 0`.

use arrow_array::Array;
use arrow_array::cast::AsArray;
use arrow_array::types::{Float64Type, UInt16Type, UInt64Type};
use std::collections::HashMap;
use std::path::PathBuf;
use std::process::Command;

const N: u64 = 6;

use crate::common::{read_parquet as read, strings};

#[test]
fn system_and_upper_bound_on_the_quick_study() {
    let out = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("new_pf_system");
    let _ = std::fs::remove_dir_all(&out);
    let o = Command::new(env!("CARGO_BIN_EXE_stormlife"))
        .args([
            "run",
            "studies/quick.toml",
            "--realisations",
            &N.to_string(),
            "--no-library-cache",
            "--out",
            out.to_str().unwrap(),
        ])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));

    // (scenario, detail, estimator, year) → (pf, pf_upper_95, realisations).
    type Row = (f64, Option<f64>, u64);
    let mut rows: HashMap<(String, String, String, u16), Row> = HashMap::new();
    for b in read(&out.join("reliability.parquet")) {
        let (sc, de, es) = (
            strings(&b, "scenario"),
            strings(&b, "detail"),
            strings(&b, "estimator"),
        );
        let year = b
            .column_by_name("year")
            .unwrap()
            .as_primitive::<UInt16Type>();
        let pf = b
            .column_by_name("pf")
            .unwrap()
            .as_primitive::<Float64Type>();
        let up = b
            .column_by_name("pf_upper_95")
            .unwrap()
            .as_primitive::<Float64Type>();
        let n = b
            .column_by_name("realisations")
            .unwrap()
            .as_primitive::<UInt64Type>();
        for i in 0..b.num_rows() {
            let upper = up.is_valid(i).then(|| up.value(i));
            rows.insert(
                (sc[i].clone(), de[i].clone(), es[i].clone(), year.value(i)),
                (pf.value(i), upper, n.value(i)),
            );
        }
    }
    assert!(!rows.is_empty());

    // Series system against its details, conditional estimator.
    let mut systems = 0;
    for ((sc, de, es, y), (system, _, _)) in &rows {
        if de != "system" || es != "conditional" {
            continue;
        }
        let details: Vec<f64> = rows
            .iter()
            .filter(|((s, d, e, yy), _)| s == sc && d != "system" && e == es && yy == y)
            .map(|(_, r)| r.0)
            .collect();
        assert_eq!(details.len(), 2, "{sc} year {y}");
        let max = details.iter().copied().fold(0.0, f64::max);
        let sum: f64 = details.iter().sum();
        assert!(
            *system >= max,
            "{sc} year {y}: system {system} < detail {max}"
        );
        assert!(
            *system <= sum * (1.0 + 1e-12),
            "{sc} year {y}: {system} > {sum}"
        );
        assert_eq!(*system > 0.0, max > 0.0, "{sc} year {y}");
        systems += 1;
    }
    assert_eq!(systems, 4 * 75);

    // The upper bound: null for the conditional estimator, the closed form with no failure.
    let zero_bound = -(0.05f64.ln() / N as f64).exp_m1();
    let mut zero = 0;
    for ((_, _, es, _), (pf, upper, n)) in &rows {
        assert_eq!(*n, N);
        if es == "conditional" {
            assert_eq!(*upper, None);
        } else if *pf == 0.0 {
            let u = upper.expect("indicator bound");
            assert!((u / zero_bound - 1.0).abs() < 1e-14, "{u} vs {zero_bound}");
            zero += 1;
        } else {
            assert!(upper.unwrap() >= *pf);
        }
    }
    assert!(zero > 0, "some indicator rows without failure");
    assert!(
        stdout.contains("P_f(75 y) indicator   P_f < 3.9304e-1 (95 % upper bound, 0 of 6 failed)"),
        "{stdout}"
    );
}
