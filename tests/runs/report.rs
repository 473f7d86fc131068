//! Reference: issue #19 ("a run report"). Every run writes `report.html`: self-contained (no
//! script, stylesheet, image or font fetched: every plot inline), with the summary table's
//! numbers read from `reliability.parquet` (the conditional P_f at the service life appears
//! exactly as the page formats it, three significant digits) and links to the Parquet files.
//! The browser check (plots drawn, no console error) is `scripts/check_report.py` in CI.

use crate::common::{self, f64_column, path_str as s, succeeds as ok};

#[test]
fn every_run_writes_a_self_contained_report() {
    let dir = common::scratch("report");
    let out = dir.join("measured");
    ok(&[
        "run",
        "studies/measured-spectrum.toml",
        "--realisations",
        "300",
        "--quiet",
        "--out",
        s(&out),
    ]);
    let page = std::fs::read_to_string(out.join("report.html")).unwrap();
    assert_eq!(page.matches("<svg").count(), 3, "pf, beta, fatigue_life");
    for fetch in ["<script", "<link", "<img", "src=", "@import", "url("] {
        assert!(!page.contains(fetch), "the page fetches something: {fetch}");
    }
    // Year 100 (the service life), conditional estimator: the first row of its kind.
    let batches = common::read_parquet(&out.join("reliability.parquet"));
    let pfs = f64_column(&out.join("reliability.parquet"), "pf");
    let estimator = common::all_strings(&batches, "estimator");
    let year: Vec<u16> = common::opt_u16s(&batches, "year")
        .into_iter()
        .map(Option::unwrap)
        .collect();
    let i = (0..pfs.len())
        .find(|&i| year[i] == 100 && estimator[i] == "conditional")
        .unwrap();
    let pf = format!("{:.3e}", pfs[i]);
    assert!(page.contains(&pf), "the page lacks P_f = {pf}");
    for f in [
        "reliability.parquet",
        "realisations.parquet",
        "annual.parquet",
    ] {
        assert!(page.contains(&format!("href=\"{f}\"")), "no link to {f}");
    }
}

/// The total and the stages of a summary line `…in 8.31 s (setup 0.41 s, library 5.02 s, …)`.
pub fn stage_times(stdout: &str) -> (f64, Vec<(String, f64)>) {
    let line = stdout
        .lines()
        .find(|l| l.contains(" realisations × ") && l.contains(" in "))
        .unwrap_or_else(|| panic!("no summary line in:\n{stdout}"));
    let after = &line[line.rfind(" in ").unwrap() + 4..];
    let (total, rest) = after.split_once(" s").unwrap();
    let stages = rest
        .trim()
        .trim_start_matches('(')
        .trim_end_matches(')')
        .split(", ")
        .map(|part| {
            let (name, secs) = part.rsplit_once(' ').unwrap().0.rsplit_once(' ').unwrap();
            (name.to_string(), secs.parse::<f64>().unwrap())
        })
        .collect();
    (total.parse().unwrap(), stages)
}

/// Reference: issue #19 ("the summary gives wall time per stage and in total"). The stages of
/// a run are disjoint parts of its wall time, so their sum is at most the total (each printed
/// to 0.01 s: the sum may exceed it by the rounding, at most 0.005 s a stage). The report's
/// run facts list the stages up to the realisations.
#[test]
fn the_summary_and_the_report_give_the_wall_time_of_each_stage() {
    let dir = common::scratch("report_wall_times");
    let out = dir.join("measured");
    let o = ok(&[
        "run",
        "studies/measured-spectrum.toml",
        "--realisations",
        "300",
        "--out",
        s(&out),
    ]);
    let (total, stages) = stage_times(&common::stdout(&o));
    let names: Vec<&str> = stages.iter().map(|(n, _)| n.as_str()).collect();
    assert_eq!(
        names,
        ["read study", "setup", "realisations", "tables and plots"]
    );
    let sum: f64 = stages.iter().map(|(_, t)| t).sum();
    assert!(
        sum <= total + 0.005 * stages.len() as f64,
        "{stages:?} sum to {sum} > {total}"
    );
    let page = std::fs::read_to_string(out.join("report.html")).unwrap();
    let row = page
        .lines()
        .find(|l| l.starts_with("<tr><th>wall time</th>"))
        .expect("the report's wall-time row");
    for stage in ["setup", "realisations"] {
        assert!(row.contains(stage), "{row}");
    }
}
