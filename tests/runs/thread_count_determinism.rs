//! Reference: the brief's determinism rule (after rapier's tests/thread_count_determinism.rs):
//! the same seed gives bit-identical Parquet for 1, 2 and 8 threads. 5000 realisations span
//! three blocks of 2048, so block boundaries are crossed too.

use crate::common;

#[test]
fn measured_spectrum_identical_for_1_2_8_threads() {
    let base = common::scratch("determinism");
    let mut files: Vec<Vec<Vec<u8>>> = Vec::new();
    for threads in ["1", "2", "8"] {
        let out = base.join(format!("t{threads}"));
        let o = common::stormlife(&[
            "run",
            "studies/measured-spectrum.toml",
            "--realisations",
            "5000",
            "--threads",
            threads,
            "--quiet",
            "--out",
            out.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", common::stderr(&o));
        files.push(
            [
                "realisations.parquet",
                "annual.parquet",
                "reliability.parquet",
            ]
            .iter()
            .map(|f| std::fs::read(out.join(f)).unwrap())
            .collect(),
        );
    }
    assert_eq!(files[0], files[1], "1 vs 2 threads");
    assert_eq!(files[0], files[2], "1 vs 8 threads");
}

#[test]
fn a_different_seed_gives_different_results() {
    let base = common::scratch("determinism_seed");
    let run = |seed: &str| {
        let out = base.join(seed);
        let o = common::stormlife(&[
            "run",
            "studies/measured-spectrum.toml",
            "--realisations",
            "300",
            "--seed",
            seed,
            "--quiet",
            "--out",
            out.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", common::stderr(&o));
        common::f64_column(&out.join("realisations.parquet"), "miner_sum_at_failure")
    };
    assert_ne!(run("1"), run("2"));
}
