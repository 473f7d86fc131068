//! `--annual full|summary|none` (issue #19): how much of the per-realisation, per-year table a
//! run writes. `annual.parquet` has one row per realisation, (detail) and year — 188 MB at
//! 100,000 realisations of the default study — where most readers want its statistics.
//!
//! * `full` (default): `annual.parquet` as it is;
//! * `summary`: `annual_summary.parquet` instead, one row per (detail and) year over the
//!   realisations: `realisations`, and for every floating-point column of `annual.parquet` its
//!   mean and its 5 %, 50 % and 95 % quantiles (`damage_mean`, `damage_q05`, …;
//!   `penetration_mean_um`, … with the unit kept last). Quantiles are Hyndman & Fan (1996)
//!   definition 8 (median-unbiased), as `statrs` computes them; the mean adds the values in
//!   realisation order;
//! * `none`: neither file.
//!
//! The blocks always hold the full table, so the choice is made when the results are assembled:
//! a resumed run or a `merge` of shards computes the summary from every realisation exactly as
//! a single run does (the statistics of a merge are those of the single run, bit for bit).
//! Memory: up to [`Budget::DEFAULT`] values of one column are held and selected in one pass;
//! a larger table is summarised by exact radix selection in a few passes over its blocks
//! ([`super::order_statistics`]; issue #20), in memory that does not grow with the
//! realisations. The rows' groups are kept as runs of consecutive groups (one run per
//! realisation and detail), not one entry per row.

use super::blocks::RunFolderError;
use super::order_statistics::{self, Budget};
use crate::Result;
use crate::output::{FileMeta, OutputError, column, dimensionless};
use arrow_array::builder::{Float64Builder, StringBuilder, UInt16Builder, UInt64Builder};
use arrow_array::cast::AsArray;
use arrow_array::types::{Float64Type, UInt16Type};
use arrow_array::{Array, ArrayRef, RecordBatch};
use arrow_schema::{DataType, Field, Schema, SchemaRef};
use parquet::arrow::ProjectionMask;
use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
use rayon::prelude::*;
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// The summary file of `--annual summary`.
pub const ANNUAL_SUMMARY_FILE: &str = "annual_summary.parquet";

/// Quantile levels of the summary, and their column-name tags.
const QUANTILES: [(f64, &str); 3] = [(0.05, "q05"), (0.50, "q50"), (0.95, "q95")];

/// What a run writes of its annual table.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub enum AnnualOutput {
    /// `annual.parquet`, one row per realisation, (detail) and year.
    #[default]
    Full,
    /// `annual_summary.parquet`, one row per (detail and) year.
    Summary,
    /// No annual table.
    None,
}

impl AnnualOutput {
    /// The name as the command line writes it.
    pub fn name(self) -> &'static str {
        match self {
            Self::Full => "full",
            Self::Summary => "summary",
            Self::None => "none",
        }
    }
}

/// `penetration_um` (unit `um`) with `mean` → `penetration_mean_um`; `damage` → `damage_mean`.
fn stat_name(name: &str, unit: &str, stat: &str) -> String {
    let suffix = format!("_{unit}");
    match name.strip_suffix(&suffix) {
        Some(stem) if unit != "1" && !unit.is_empty() => format!("{stem}_{stat}{suffix}"),
        _ => format!("{name}_{stat}"),
    }
}

/// Read `columns` of every part, in order, handing each batch to `f`.
fn scan(
    parts: &[PathBuf],
    columns: &[&str],
    mut f: impl FnMut(&RecordBatch) -> Result<()>,
) -> Result<()> {
    for path in parts {
        let pq = |source| RunFolderError::Parquet {
            path: path.clone(),
            source,
        };
        let file = std::fs::File::open(path).map_err(|source| RunFolderError::Io {
            path: path.clone(),
            source,
        })?;
        let builder = ParquetRecordBatchReaderBuilder::try_new(file).map_err(pq)?;
        let arrow = builder.schema().clone();
        let roots: Vec<usize> = columns
            .iter()
            .filter_map(|c| arrow.index_of(c).ok())
            .collect();
        let mask = ProjectionMask::roots(builder.parquet_schema(), roots);
        for batch in builder.with_projection(mask).build().map_err(pq)? {
            let batch = batch.map_err(|e| RunFolderError::Corrupt {
                path: path.clone(),
                reason: e.to_string(),
            })?;
            f(&batch)?;
        }
    }
    Ok(())
}

/// The Arrow schema of a Parquet file.
fn schema_of(path: &Path) -> Result<SchemaRef> {
    let file = std::fs::File::open(path).map_err(|source| RunFolderError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let builder = ParquetRecordBatchReaderBuilder::try_new(file).map_err(|source| {
        RunFolderError::Parquet {
            path: path.to_path_buf(),
            source,
        }
    })?;
    Ok(builder.schema().clone())
}

/// Rows' groups as runs of consecutive groups: (first group, rows), a row's group one more
/// than the previous row's within a run.
#[derive(Debug, Default)]
struct RowGroups {
    runs: Vec<(usize, usize)>,
}

impl RowGroups {
    fn push(&mut self, g: usize) {
        match self.runs.last_mut() {
            Some((first, rows)) if *first + *rows == g => *rows += 1,
            _ => self.runs.push((g, 1)),
        }
    }

    fn rows(&self) -> usize {
        self.runs.iter().map(|r| r.1).sum()
    }

    /// Every row's group, in row order.
    fn iter(&self) -> impl Iterator<Item = usize> + '_ {
        self.runs
            .iter()
            .flat_map(|&(first, rows)| first..first + rows)
    }
}

/// Write the summary of the annual table held in `parts` (its block files, in block order,
/// of one schema) to `out`.
pub fn write(out: &Path, parts: &[PathBuf], meta: &FileMeta) -> Result<PathBuf> {
    write_within(out, parts, meta, Budget::DEFAULT)
}

/// [`write`] holding at most `budget` values at once.
fn write_within(out: &Path, parts: &[PathBuf], meta: &FileMeta, budget: Budget) -> Result<PathBuf> {
    let corrupt = |reason: String| RunFolderError::Corrupt {
        path: out.to_path_buf(),
        reason,
    };
    let first = parts
        .first()
        .ok_or_else(|| corrupt("there are no blocks to summarise".into()))?;
    let schema = schema_of(first)?;
    let with_detail = schema.index_of("detail").is_ok();
    let keys: Vec<&str> = if with_detail {
        vec!["detail", "year"]
    } else {
        vec!["year"]
    };
    // Groups (detail, year) in order of first appearance, and each row's group.
    let mut index: HashMap<(String, u16), usize> = HashMap::new();
    let mut groups: Vec<(String, u16)> = Vec::new();
    let mut row_group = RowGroups::default();
    scan(parts, &keys, |b| {
        let year = b
            .column_by_name("year")
            .and_then(|c| c.as_primitive_opt::<UInt16Type>())
            .ok_or_else(|| corrupt("the annual table has no UInt16 `year`".into()))?;
        let detail = match b.column_by_name("detail") {
            Some(c) => Some(
                c.as_string_opt::<i32>()
                    .ok_or_else(|| corrupt("`detail` is not text".into()))?,
            ),
            None => None,
        };
        // Rows come realisation by realisation, each through the same groups in the same
        // order: the group after the previous row's is tried first, the map only when the key
        // is another (the same groups, without a hash per row: issue #20).
        let mut next = 0usize;
        for i in 0..b.num_rows() {
            let (d, y) = (detail.map_or("", |d| d.value(i)), year.value(i));
            let g = match groups.get(next) {
                // Lengths first: a table without details compares no text.
                Some((gd, gy)) if *gy == y && gd.len() == d.len() && (d.is_empty() || gd == d) => {
                    next
                }
                _ => {
                    let key = (d.to_string(), y);
                    match index.get(&key) {
                        Some(&g) => g,
                        None => {
                            index.insert(key.clone(), groups.len());
                            groups.push(key);
                            groups.len() - 1
                        }
                    }
                }
            };
            row_group.push(g);
            next = if g + 1 < groups.len() { g + 1 } else { 0 };
        }
        Ok(())
    })?;
    let counts = groups.len();
    let mut n = vec![0u64; counts];
    for g in row_group.iter() {
        n[g] += 1;
    }
    let mut fields: Vec<Field> = Vec::new();
    let mut arrays: Vec<ArrayRef> = Vec::new();
    if with_detail {
        fields.push(dimensionless(
            "detail",
            DataType::Utf8,
            false,
            "fatigue detail",
        ));
        let mut b = StringBuilder::new();
        groups.iter().for_each(|(d, _)| b.append_value(d));
        arrays.push(Arc::new(b.finish()));
    }
    fields.push(column(
        "year",
        DataType::UInt16,
        false,
        "y",
        "year since opening (1 = first year); values at its end",
    ));
    let mut b = UInt16Builder::new();
    groups.iter().for_each(|(_, y)| b.append_value(*y));
    arrays.push(Arc::new(b.finish()));
    fields.push(dimensionless(
        "realisations",
        DataType::UInt64,
        false,
        "realisations the statistics are over",
    ));
    let mut b = UInt64Builder::new();
    n.iter().for_each(|&k| b.append_value(k));
    arrays.push(Arc::new(b.finish()));
    // The floating-point columns, each summarised on its own (in parallel: the cores are
    // otherwise idle once the realisations are done), placed in schema order.
    let float_fields: Vec<&Field> = schema
        .fields()
        .iter()
        .map(AsRef::as_ref)
        .filter(|f| f.data_type() == &DataType::Float64)
        .collect();
    let summarised: Vec<(Vec<Field>, Vec<ArrayRef>)> = float_fields
        .par_iter()
        .map(|field| summarise_column(field, parts, &row_group, counts, budget, out))
        .collect::<Result<_>>()?;
    for (f, a) in summarised {
        fields.extend(f);
        arrays.extend(a);
    }
    let schema: SchemaRef = Arc::new(Schema::new(fields));
    let batch = RecordBatch::try_new(schema, arrays).map_err(|source| OutputError::Arrow {
        path: out.to_path_buf(),
        source,
    })?;
    Ok(crate::output::write_batch(
        out,
        &batch,
        &meta.clone().with("annual", "summary"),
    )?)
}

/// The mean and quantile columns of one floating-point column of the annual table.
fn summarise_column(
    field: &Field,
    parts: &[PathBuf],
    row_group: &RowGroups,
    counts: usize,
    budget: Budget,
    out: &Path,
) -> Result<(Vec<Field>, Vec<ArrayRef>)> {
    let corrupt = |reason: String| RunFolderError::Corrupt {
        path: out.to_path_buf(),
        reason,
    };
    let mut fields: Vec<Field> = Vec::new();
    let mut arrays: Vec<ArrayRef> = Vec::new();
    let name = field.name();
    let unit = field.metadata().get("unit").map_or("1", String::as_str);
    let description = field
        .metadata()
        .get("description")
        .map_or(name.as_str(), String::as_str);
    // Each quantile's two order statistics (Hyndman & Fan 1996, definition 8).
    let ranks_of = |k: u64| -> Vec<u64> {
        QUANTILES
            .iter()
            .flat_map(|&(p, _)| {
                let (a, b) = order_statistics::hf8_ranks(k, p);
                [a, b]
            })
            .collect()
    };
    let stats = order_statistics::select(counts, budget, row_group.rows(), ranks_of, |f| {
        let mut rows = row_group.iter();
        scan(parts, &[name.as_str()], |b| {
            let c = b
                .column_by_name(name)
                .and_then(|c| c.as_primitive_opt::<Float64Type>())
                .ok_or_else(|| corrupt(format!("`{name}` is missing or not Float64")))?;
            for i in 0..b.num_rows() {
                let g = rows
                    .next()
                    .ok_or_else(|| corrupt("the blocks changed while they were read".into()))?;
                if c.is_valid(i) {
                    f(g, c.value(i));
                }
            }
            Ok(())
        })
    })?;
    let mut mean = Float64Builder::with_capacity(counts);
    let mut q: Vec<Float64Builder> = QUANTILES
        .iter()
        .map(|_| Float64Builder::with_capacity(counts))
        .collect();
    for s in stats {
        if s.count == 0 {
            mean.append_null();
            q.iter_mut().for_each(|b| b.append_null());
            continue;
        }
        mean.append_value(s.sum / s.count as f64);
        for (i, (b, (p, _))) in q.iter_mut().zip(QUANTILES).enumerate() {
            let (a, c) = (s.at_rank[2 * i].1, s.at_rank[2 * i + 1].1);
            b.append_value(order_statistics::hf8_value(s.count, p, a, c));
        }
    }
    fields.push(column(
        &stat_name(name, unit, "mean"),
        DataType::Float64,
        true,
        unit,
        &format!("mean over the realisations of: {description}"),
    ));
    arrays.push(Arc::new(mean.finish()));
    for (mut b, (p, tag)) in q.into_iter().zip(QUANTILES) {
        fields.push(column(
                &stat_name(name, unit, tag),
                DataType::Float64,
                true,
                unit,
                &format!(
                    "{:.0} % quantile over the realisations (Hyndman & Fan 1996, definition 8) of: {description}",
                    p * 100.0
                ),
            ));
        arrays.push(Arc::new(b.finish()));
    }
    Ok((fields, arrays))
}

#[cfg(test)]
mod tests {
    use super::*;
    use arrow_array::{Float64Array, UInt16Array};
    use statrs::statistics::OrderStatistics;

    /// Three block files of a 2-year annual table with a null: summarised by radix selection
    /// (no budget) they give the in-memory summary's file byte for byte, and its quantiles are
    /// definition 8 of the sorted values.
    #[test]
    fn radix_summary_is_the_in_memory_summary() {
        let dir = std::env::temp_dir().join(format!("stormlife-summary-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let schema = Arc::new(Schema::new(vec![
            column("year", DataType::UInt16, false, "y", "year"),
            column("damage", DataType::Float64, true, "1", "damage"),
        ]));
        let mut parts = Vec::new();
        let mut by_year = [Vec::new(), Vec::new()];
        for part in 0..3u32 {
            let (mut years, mut damage) = (Vec::new(), Vec::new());
            for r in 0..500u32 {
                for y in 0..2u16 {
                    let i = part * 500 + r;
                    let d = (f64::from(i * 7919 % 1013) * 1e-3).powi(3) + f64::from(y);
                    let d = (i != 17 || y != 1).then_some(d);
                    years.push(y + 1);
                    damage.push(d);
                    if let Some(d) = d {
                        by_year[usize::from(y)].push(d);
                    }
                }
            }
            let batch = RecordBatch::try_new(
                schema.clone(),
                vec![
                    Arc::new(UInt16Array::from(years)),
                    Arc::new(Float64Array::from(damage)),
                ],
            )
            .unwrap();
            let path = dir.join(format!("part{part}.parquet"));
            crate::output::write_batch(&path, &batch, &FileMeta::default()).unwrap();
            parts.push(path);
        }
        let meta = FileMeta::default();
        let held = write_within(&dir.join("a.parquet"), &parts, &meta, Budget::DEFAULT).unwrap();
        let radix =
            write_within(&dir.join("b.parquet"), &parts, &meta, Budget { values: 0 }).unwrap();
        assert_eq!(
            std::fs::read(&held).unwrap(),
            std::fs::read(&radix).unwrap()
        );
        let file = std::fs::File::open(&radix).unwrap();
        let batch = ParquetRecordBatchReaderBuilder::try_new(file)
            .unwrap()
            .build()
            .unwrap()
            .next()
            .unwrap()
            .unwrap();
        let col = |name: &str| -> Vec<f64> {
            batch
                .column_by_name(name)
                .unwrap()
                .as_primitive::<Float64Type>()
                .values()
                .to_vec()
        };
        for (y, v) in by_year.iter_mut().enumerate() {
            assert_eq!(v.len(), if y == 0 { 1500 } else { 1499 });
            let mean = v.iter().sum::<f64>() / v.len() as f64;
            assert_eq!(col("damage_mean")[y], mean);
            v.sort_by(f64::total_cmp);
            let q50 = statrs::statistics::Data::new(v.clone()).quantile(0.5);
            assert_eq!(col("damage_q50")[y], q50);
            let q95 = statrs::statistics::Data::new(v.clone()).quantile(0.95);
            assert_eq!(col("damage_q95")[y], q95);
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn statistic_names_keep_the_unit_last() {
        assert_eq!(
            stat_name("penetration_um", "um", "mean"),
            "penetration_mean_um"
        );
        assert_eq!(stat_name("damage", "1", "q95"), "damage_q95");
        assert_eq!(
            stat_name("stress_amplification", "1", "q05"),
            "stress_amplification_q05"
        );
    }
}
