//! The convergence stop rule (`[study] target_pf_cov`, issue #6) on the measured-spectrum study
//! in hidden blocks of 1,000 realisations (at most 10 blocks).
//!
//! The expected stopping block is computed here independently: from a fixed run's
//! `pf_conditional_at_horizon` per realisation, the COV se/P_f of the first j blocks' mean is
//! evaluated for every j, and the target is put halfway between the COV of block prefix k and the
//! smallest COV of the shorter prefixes (j ≥ 2), so rounding in the two computations cannot
//! move the stop. Then the stopped run must use exactly k blocks, its realisations must be the
//! fixed run's first k·1000 (streams depend on the index only), its P_f must be their mean,
//! 1 and 2 threads must give identical files, and `--shard` must be refused (exit 2).

use crate::common;

use std::path::{Path, PathBuf};

const BLOCK: usize = 1000;
const MAX: usize = 10_000;

/// The measured-spectrum study with `extra` added to `[study]`, in `dir` (its data files too).
fn study(dir: &Path, extra: &str) -> PathBuf {
    let data = dir.join("data");
    std::fs::create_dir_all(&data).unwrap();
    for entry in std::fs::read_dir(common::repo("studies/data")).unwrap() {
        let p = entry.unwrap().path();
        std::fs::copy(&p, data.join(p.file_name().unwrap())).unwrap();
    }
    let text = std::fs::read_to_string(common::repo("studies/measured-spectrum.toml")).unwrap();
    let text = text.replacen("[study]\n", &format!("[study]\n{extra}"), 1);
    let path = dir.join("study.toml");
    std::fs::write(&path, text).unwrap();
    path
}

fn run(study: &Path, out: &Path, extra: &[&str]) -> std::process::Output {
    let mut args = vec![
        "run",
        study.to_str().unwrap(),
        "--realisations",
        "10000",
        "--block-size",
        "1000",
        "--out",
        out.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    common::stormlife(&args)
}

/// COV of the mean of `p` (sample standard deviation / √n over the mean).
fn cov(p: &[f64]) -> f64 {
    let n = p.len() as f64;
    let mean = p.iter().sum::<f64>() / n;
    let var = p.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0);
    (var / n).sqrt() / mean
}

#[test]
fn stop_rule_stops_at_the_first_block_prefix_that_meets_the_target() {
    let base = common::scratch("stop_rule");
    let fixed_study = study(&base.join("fixed"), "");
    let fixed = base.join("fixed_out");
    let o = run(&fixed_study, &fixed, &["--quiet"]);
    assert!(o.status.success(), "{}", common::stderr(&o));
    let p = common::f64_column(
        &fixed.join("realisations.parquet"),
        "pf_conditional_at_horizon",
    );
    assert_eq!(p.len(), MAX);
    let covs: Vec<f64> = (1..=MAX / BLOCK).map(|j| cov(&p[..j * BLOCK])).collect();
    // The first k ≥ 3 whose COV is below every shorter prefix's (j ≥ 2).
    let (k, target) = (3..=MAX / BLOCK)
        .find_map(|k| {
            let before = covs[1..k - 1].iter().copied().fold(f64::INFINITY, f64::min);
            (covs[k - 1] < before).then(|| (k, 0.5 * (covs[k - 1] + before)))
        })
        .unwrap_or_else(|| panic!("COV never falls below its earlier values: {covs:?}"));
    assert!(
        k < MAX / BLOCK,
        "the test needs a stop before the maximum: {covs:?}"
    );

    let stop_study = study(&base.join("stop"), &format!("target_pf_cov = {target}\n"));
    let (a, b) = (base.join("t1"), base.join("t2"));
    let o = run(&stop_study, &a, &["--threads", "1"]);
    assert!(o.status.success(), "{}", common::stderr(&o));
    let out = common::stdout(&o);
    assert!(
        out.contains(&format!("stop rule met after {k} blocks")),
        "expected a stop after {k} blocks (target {target}, COVs {covs:?}):\n{out}"
    );
    let o = run(&stop_study, &b, &["--threads", "2", "--quiet"]);
    assert!(o.status.success(), "{}", common::stderr(&o));
    for f in [
        "realisations.parquet",
        "annual.parquet",
        "reliability.parquet",
    ] {
        assert!(
            std::fs::read(a.join(f)).unwrap() == std::fs::read(b.join(f)).unwrap(),
            "{f} differs between 1 and 2 threads"
        );
    }
    // The first k blocks of the fixed run, and P_f their mean.
    let q = common::f64_column(&a.join("realisations.parquet"), "pf_conditional_at_horizon");
    assert_eq!(q.len(), k * BLOCK);
    assert!(q.iter().zip(&p).all(|(x, y)| x.to_bits() == y.to_bits()));
    let mean = p[..k * BLOCK].iter().sum::<f64>() / (k * BLOCK) as f64;
    let pf = common::f64_column(&a.join("reliability.parquet"), "pf");
    assert_eq!(pf.len(), 200, "one scenario × two estimators × 100 years");
    // Rows: conditional estimator years 1..100 first (tables::reliability_batch order).
    assert!(
        (pf[99] - mean).abs() <= 1e-12 * mean,
        "P_f at 100 y {} vs the mean of the first {} realisations {mean}",
        pf[99],
        k * BLOCK
    );

    // A stop rule decides its blocks in order: no shards.
    let o = run(&stop_study, &base.join("shard"), &["--shard", "0/2"]);
    assert_eq!(o.status.code(), Some(2), "{}", common::stderr(&o));
    assert!(common::stderr(&o).contains("target_pf_cov"));
}
