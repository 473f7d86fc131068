//! The life-cycle output tables: schemas (with units) and batches.

use super::measured::Outcome;
use super::runner::TailSums;
use crate::lifecycle::EstimatorSums;
use crate::lifecycle::target::first_below;
use crate::output::{column, dimensionless, f64_col};
use arrow_array::builder::{
    BooleanBuilder, Float64Builder, StringBuilder, UInt16Builder, UInt64Builder,
};
use arrow_array::{ArrayRef, RecordBatch};
use arrow_schema::{ArrowError, DataType, Schema, SchemaRef};
use std::sync::Arc;

pub const REALISATIONS_FILE: &str = "realisations.parquet";
pub const ANNUAL_FILE: &str = "annual.parquet";
pub const RELIABILITY_FILE: &str = "reliability.parquet";
pub const SN_TAIL_FILE: &str = "sn_tail_sensitivity.parquet";

pub fn realisations_schema() -> SchemaRef {
    Arc::new(Schema::new(vec![
        dimensionless(
            "realisation",
            DataType::UInt64,
            false,
            "realisation index (its random streams derive from it)",
        ),
        f64_col(
            "adtt_per_day",
            "1/d",
            false,
            "average daily truck traffic at opening, one direction",
        ),
        f64_col("growth_rate_per_y", "1/y", false, "traffic growth rate"),
        f64_col(
            "corrosion_a_um",
            "um",
            true,
            "penetration coefficient A of C(t) = A (t - t_i)^B; null without corrosion",
        ),
        f64_col(
            "corrosion_b",
            "1",
            true,
            "penetration exponent B; null without corrosion",
        ),
        f64_col(
            "coating_life_y",
            "y",
            true,
            "coating life t_i; null without corrosion",
        ),
        f64_col(
            "miner_sum_at_failure",
            "1",
            false,
            "Miner sum at failure (resistance) Delta",
        ),
        f64_col(
            "stress_model_error",
            "1",
            false,
            "stress-model error e (multiplies every stress range)",
        ),
        f64_col(
            "sn_factor",
            "1",
            false,
            "factor on the cycles to failure of the design S-N curve",
        ),
        f64_col(
            "damage_at_horizon",
            "1",
            false,
            "Miner damage D at the horizon: the end of the service life, or of the life \
             horizon with [study] reliability_horizon = \"life_horizon\"",
        ),
        f64_col(
            "fatigue_life_y",
            "y",
            true,
            "first time D reaches Delta (linear within the year), to the life horizon (past \
             the service life by extrapolation); null if it survives the horizon",
        ),
        dimensionless(
            "life_extrapolated",
            DataType::Boolean,
            true,
            "whether fatigue_life_y lies past the service life, found by carrying the \
             realisation's traffic and corrosion forward; null without a life",
        ),
        f64_col(
            "pf_conditional_at_horizon",
            "1",
            false,
            "failure probability given the load path, at the horizon",
        ),
    ]))
}

pub fn annual_schema() -> SchemaRef {
    Arc::new(Schema::new(vec![
        dimensionless("realisation", DataType::UInt64, false, "realisation index"),
        column(
            "year",
            DataType::UInt16,
            false,
            "y",
            "year since opening (1 = first year); values at its end",
        ),
        f64_col(
            "damage",
            "1",
            false,
            "cumulative Miner damage D at the end of the year",
        ),
        f64_col(
            "penetration_um",
            "um",
            false,
            "corrosion penetration per exposed face at the end of the year",
        ),
        f64_col(
            "stress_amplification",
            "1",
            false,
            "corrosion stress factor of the year (mid-year): section-loss amplification a(C) over the fatigue-strength factor gamma(C) of [corrosion] fatigue_strength = \"curve\" (a(C) alone for other models and welded details)",
        ),
        dimensionless(
            "sn_curve",
            DataType::Utf8,
            false,
            "S-N curve in force in the year",
        ),
    ]))
}

pub fn reliability_schema() -> SchemaRef {
    Arc::new(Schema::new(vec![
        dimensionless(
            "scenario",
            DataType::Utf8,
            false,
            "which loads and effects the estimate includes",
        ),
        dimensionless(
            "detail",
            DataType::Utf8,
            false,
            "the fatigue detail, or `system` (the first detail to fail)",
        ),
        dimensionless(
            "estimator",
            DataType::Utf8,
            false,
            "conditional (resistance integrated given the load path) or indicator",
        ),
        column(
            "year",
            DataType::UInt16,
            false,
            "y",
            "year since opening; P_f of failure by its end",
        ),
        f64_col("pf", "1", false, "failure probability P_f(t)"),
        f64_col(
            "pf_se",
            "1",
            false,
            "total standard error of P_f(t): the realisations' sampling and the everyday damage \
             library's, sqrt(sampling^2 + library^2)",
        ),
        f64_col(
            "pf_se_library",
            "1",
            true,
            "the part of pf_se from the everyday damage library's sampling error (delta \
             method, METHOD.md §10); null when not estimated (no library, one sample per cell)",
        ),
        f64_col(
            "pf_upper_95",
            "1",
            true,
            "exact one-sided 95 % upper bound of P_f(t) from the failure count \
             (Clopper-Pearson), indicator estimator; null for the conditional estimator",
        ),
        f64_col(
            "beta",
            "1",
            true,
            "reliability index -Phi^-1(P_f); null when P_f is 0 or 1",
        ),
        f64_col(
            "beta_se",
            "1",
            true,
            "standard error of beta (delta method)",
        ),
        dimensionless(
            "realisations",
            DataType::UInt64,
            false,
            "number of realisations",
        ),
        dimensionless(
            "target_beta",
            DataType::Float64,
            false,
            "target reliability index of the study ([study] target_beta)",
        ),
        column(
            "target_year",
            DataType::UInt16,
            true,
            "y",
            "first year whose beta is below target_beta (same on every row of the scenario, \
             detail and estimator); null if none within the service life",
        ),
        column(
            "target_year_early",
            DataType::UInt16,
            true,
            "y",
            "first year whose beta - 2 beta_se is below target_beta; null if none",
        ),
        column(
            "target_year_late",
            DataType::UInt16,
            true,
            "y",
            "first year whose beta + 2 beta_se is below target_beta; null if none",
        ),
    ]))
}

/// `sn_tail_sensitivity.parquet`: the headline detail under each S-N tail rule.
pub fn sn_tail_schema() -> SchemaRef {
    Arc::new(Schema::new(vec![
        dimensionless(
            "detail",
            DataType::Utf8,
            false,
            "the headline fatigue detail (the first [[detail]])",
        ),
        dimensionless(
            "tail_rule",
            DataType::Utf8,
            false,
            "below-threshold rule of the S-N curve: continue, slope5 or cutoff",
        ),
        f64_col(
            "mean_damage_at_horizon",
            "1",
            false,
            "mean Miner damage at the end of the service life under this rule, same realisations",
        ),
        f64_col(
            "pf_at_horizon",
            "1",
            false,
            "P_f at the end of the service life, conditional estimator, scenario all",
        ),
        f64_col(
            "pf_se_at_horizon",
            "1",
            false,
            "standard error of pf_at_horizon from the realisations' sampling (the library's \
             part is in reliability.parquet's pf_se_library, for the used rule; the library is \
             filled to its target COV under the used rule, and its error under the other rules \
             is not estimated)",
        ),
        dimensionless(
            "used",
            DataType::Boolean,
            false,
            "true for the rule the run's own results use",
        ),
    ]))
}

pub(in crate::pipeline) fn sn_tail_batch(tails: &[TailSums]) -> Result<RecordBatch, ArrowError> {
    let mut detail = StringBuilder::new();
    let mut rule = StringBuilder::new();
    let (mut damage, mut pf, mut pf_se) = (
        Float64Builder::new(),
        Float64Builder::new(),
        Float64Builder::new(),
    );
    let mut used = BooleanBuilder::new();
    for t in tails {
        let e = t.sums.conditional(0);
        detail.append_value(&t.detail);
        rule.append_value(t.rule.name());
        damage.append_value(t.mean_damage());
        pf.append_value(e.pf);
        pf_se.append_value(e.pf_se);
        used.append_value(t.used);
    }
    RecordBatch::try_new(
        sn_tail_schema(),
        vec![
            Arc::new(detail.finish()),
            Arc::new(rule.finish()),
            Arc::new(damage.finish()),
            Arc::new(pf.finish()),
            Arc::new(pf_se.finish()),
            Arc::new(used.finish()),
        ],
    )
}

pub(in crate::pipeline) fn realisations_batch(
    outcomes: &[Outcome],
) -> Result<RecordBatch, ArrowError> {
    let n = outcomes.len();
    let mut index = UInt64Builder::with_capacity(n);
    let mut cols: Vec<Float64Builder> = (0..11).map(|_| Float64Builder::with_capacity(n)).collect();
    let mut extrapolated = BooleanBuilder::with_capacity(n);
    for o in outcomes {
        index.append_value(o.index);
        cols[0].append_value(o.traffic.vehicles_per_day);
        cols[1].append_value(o.traffic.growth_rate_per_y);
        cols[2].append_option(o.penetration.map(|p| p.a_um));
        cols[3].append_option(o.penetration.map(|p| p.b));
        cols[4].append_option(o.penetration.map(|p| p.coating_life_y));
        cols[5].append_value(o.resistance.miner_sum);
        cols[6].append_value(o.resistance.stress_error);
        cols[7].append_value(o.resistance.sn_factor);
        cols[8].append_value(o.damage.last().copied().unwrap_or(0.0));
        cols[9].append_option(o.life_y.map(|l| l.years));
        extrapolated.append_option(o.life_y.map(|l| l.extrapolated));
        cols[10].append_value(o.conditional.last().copied().unwrap_or(0.0));
    }
    let mut arrays: Vec<ArrayRef> = vec![Arc::new(index.finish())];
    arrays.extend(cols.iter_mut().map(|b| Arc::new(b.finish()) as ArrayRef));
    // After fatigue_life_y (the schema's order).
    arrays.insert(11, Arc::new(extrapolated.finish()));
    RecordBatch::try_new(realisations_schema(), arrays)
}

pub(in crate::pipeline) fn annual_batch(
    outcomes: &[Outcome],
    stage_labels: &[String],
) -> Result<RecordBatch, ArrowError> {
    let rows: usize = outcomes.iter().map(|o| o.states.len()).sum();
    let mut index = UInt64Builder::with_capacity(rows);
    let mut year = UInt16Builder::with_capacity(rows);
    let mut damage = Float64Builder::with_capacity(rows);
    let mut penetration = Float64Builder::with_capacity(rows);
    let mut amplification = Float64Builder::with_capacity(rows);
    let mut curve = StringBuilder::new();
    for o in outcomes {
        for (y, (state, d)) in o.states.iter().zip(&o.damage).enumerate() {
            index.append_value(o.index);
            year.append_value(y as u16 + 1);
            damage.append_value(*d);
            penetration.append_value(state.penetration_um);
            amplification.append_value(state.amplification);
            curve.append_value(&stage_labels[state.stage]);
        }
    }
    RecordBatch::try_new(
        annual_schema(),
        vec![
            Arc::new(index.finish()),
            Arc::new(year.finish()),
            Arc::new(damage.finish()),
            Arc::new(penetration.finish()),
            Arc::new(amplification.finish()),
            Arc::new(curve.finish()),
        ],
    )
}

/// `reliability.parquet`: every scenario's estimates per year, and the time to `target_beta`.
pub(in crate::pipeline) fn reliability_batch(
    scenarios: &[(String, EstimatorSums)],
    target_beta: f64,
) -> Result<RecordBatch, ArrowError> {
    let mut scenario = StringBuilder::new();
    let mut detail = StringBuilder::new();
    let mut estimator = StringBuilder::new();
    let mut year = UInt16Builder::new();
    let mut pf_se_library = Float64Builder::new();
    let (mut pf, mut pf_se, mut pf_upper, mut beta, mut beta_se) = (
        Float64Builder::new(),
        Float64Builder::new(),
        Float64Builder::new(),
        Float64Builder::new(),
        Float64Builder::new(),
    );
    let mut n = UInt64Builder::new();
    let mut target = Float64Builder::new();
    let [mut t_year, mut t_early, mut t_late] = std::array::from_fn(|_| UInt16Builder::new());
    for (key, sums) in scenarios {
        // Keys are `scenario/detail`.
        let (scenario_name, detail_name) = key.split_once('/').unwrap_or((key.as_str(), ""));
        let years = sums.failures.len();
        for (name, pick) in [("conditional", true), ("indicator", false)] {
            let estimate = |y: usize| {
                if pick {
                    sums.conditional(y)
                } else {
                    sums.indicator(y)
                }
            };
            let crossing = first_below((0..years).map(estimate), target_beta);
            let year_of = |y: Option<u32>| y.map(|y| y as u16);
            for y in 0..years {
                let e = estimate(y);
                scenario.append_value(scenario_name);
                detail.append_value(detail_name);
                estimator.append_value(name);
                year.append_value(y as u16 + 1);
                pf.append_value(e.pf);
                pf_se.append_value(e.pf_se);
                pf_se_library.append_option(e.pf_se_library);
                // From the merged counts of every block (never combined per shard).
                pf_upper.append_option(e.pf_upper_95);
                beta.append_option(e.beta.map(|b| b.0));
                beta_se.append_option(e.beta.map(|b| b.1));
                n.append_value(sums.realisations);
                target.append_value(target_beta);
                t_year.append_option(year_of(crossing.year));
                t_early.append_option(year_of(crossing.early));
                t_late.append_option(year_of(crossing.late));
            }
        }
    }
    RecordBatch::try_new(
        reliability_schema(),
        vec![
            Arc::new(scenario.finish()),
            Arc::new(detail.finish()),
            Arc::new(estimator.finish()),
            Arc::new(year.finish()),
            Arc::new(pf.finish()),
            Arc::new(pf_se.finish()),
            Arc::new(pf_se_library.finish()),
            Arc::new(pf_upper.finish()),
            Arc::new(beta.finish()),
            Arc::new(beta_se.finish()),
            Arc::new(n.finish()),
            Arc::new(target.finish()),
            Arc::new(t_year.finish()),
            Arc::new(t_early.finish()),
            Arc::new(t_late.finish()),
        ],
    )
}
