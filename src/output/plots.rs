//! The run's plots (`plots/*.svg`, issue #6), drawn from the result files themselves so that a
//! single run, a resumed run and merged shards draw identical plots:
//!
//! * `pf.svg`: P_f(t), conditional estimator, log scale, with its ±2 s.e. band, one line per
//!   scenario (the series system of a physics study, or its single detail);
//! * `beta.svg`: β(t) = −Φ⁻¹(P_f(t)) for the same lines;
//! * `fatigue_life.svg`: histogram of the fatigue lives within the service life of the headline
//!   detail (the realisations that survive it are counted in the title, never dropped);
//! * `damage_share.svg` (studies with a bridge): the mean damage at the horizon of each detail
//!   split into everyday traffic, everyday wind and hurricanes (Miner's sum is additive).
//!
//! SVG text is left to the viewer's sans-serif font (no font files are read).

use super::OutputError;
use arrow_array::cast::AsArray;
use arrow_array::types::{Float64Type, UInt16Type};
use arrow_array::{Array, RecordBatch};
use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
use plotters::prelude::*;
use std::path::{Path, PathBuf};

/// The plots folder inside a results folder.
pub const PLOTS_DIR: &str = "plots";

const SIZE: (u32, u32) = (900, 560);
const PALETTE: [RGBColor; 6] = [
    RGBColor(0, 90, 181),
    RGBColor(220, 50, 32),
    RGBColor(0, 140, 70),
    RGBColor(120, 80, 160),
    RGBColor(230, 140, 0),
    RGBColor(90, 90, 90),
];

/// One line of P_f(t): conditional estimates per year.
struct Curve {
    name: String,
    years: Vec<f64>,
    pf: Vec<f64>,
    se: Vec<f64>,
    beta: Vec<Option<f64>>,
}

/// Draw every plot of the results in `dir` (which holds `reliability.parquet` and
/// `realisations.parquet`) into `dir/plots`; returns the files written.
pub fn write_all(dir: &Path) -> Result<Vec<PathBuf>, OutputError> {
    let plots = dir.join(PLOTS_DIR);
    std::fs::create_dir_all(&plots).map_err(|source| OutputError::Io {
        path: plots.clone(),
        source,
    })?;
    let reliability = read(&dir.join("reliability.parquet"))?;
    let curves =
        curves(&reliability).map_err(|m| plot_error(&dir.join("reliability.parquet"), m))?;
    let realisations = read(&dir.join("realisations.parquet"))?;
    let mut files = vec![
        save(&plots.join("pf.svg"), |svg| draw_pf(svg, &curves))?,
        save(&plots.join("beta.svg"), |svg| draw_beta(svg, &curves))?,
        save(&plots.join("fatigue_life.svg"), |svg| {
            draw_lives(svg, &realisations)
        })?,
    ];
    if column(&realisations, "damage_traffic_at_horizon").is_some() {
        files.push(save(&plots.join("damage_share.svg"), |svg| {
            draw_share(svg, &realisations)
        })?);
    }
    Ok(files)
}

fn plot_error(path: &Path, message: impl Into<String>) -> OutputError {
    OutputError::Plot {
        path: path.to_path_buf(),
        message: message.into(),
    }
}

/// All rows of a Parquet file as one batch list.
fn read(path: &Path) -> Result<Vec<RecordBatch>, OutputError> {
    let pq = |source| OutputError::Parquet {
        path: path.to_path_buf(),
        source,
    };
    let file = std::fs::File::open(path).map_err(|source| OutputError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let reader = ParquetRecordBatchReaderBuilder::try_new(file)
        .map_err(pq)?
        .build()
        .map_err(pq)?;
    reader
        .collect::<Result<Vec<_>, _>>()
        .map_err(|source| OutputError::Arrow {
            path: path.to_path_buf(),
            source,
        })
}

/// The values of a column over all batches, as text or numbers (None if it is absent).
fn column(batches: &[RecordBatch], name: &str) -> Option<Vec<Option<f64>>> {
    let mut out = Vec::new();
    for b in batches {
        let a = b.column_by_name(name)?;
        if let Some(f) = a.as_primitive_opt::<Float64Type>() {
            out.extend((0..f.len()).map(|i| f.is_valid(i).then(|| f.value(i))));
        } else if let Some(u) = a.as_primitive_opt::<UInt16Type>() {
            out.extend((0..u.len()).map(|i| u.is_valid(i).then(|| f64::from(u.value(i)))));
        } else {
            return None;
        }
    }
    Some(out)
}

/// A text column (plain or dictionary-encoded) over all batches.
fn text(batches: &[RecordBatch], name: &str) -> Option<Vec<String>> {
    let mut out = Vec::new();
    for b in batches {
        let a = b.column_by_name(name)?;
        if let Some(s) = a.as_string_opt::<i32>() {
            out.extend((0..s.len()).map(|i| s.value(i).to_string()));
        } else if let Some(d) = a.as_dictionary_opt::<UInt16Type>() {
            let values = d.values().as_string_opt::<i32>()?;
            out.extend(
                d.keys()
                    .iter()
                    .map(|k| k.map_or(String::new(), |k| values.value(k as usize).to_string())),
            );
        } else {
            return None;
        }
    }
    Some(out)
}

/// The conditional-estimator curves to draw: the series-system scenarios when there are
/// any, else every scenario.
fn curves(batches: &[RecordBatch]) -> Result<Vec<Curve>, String> {
    let need = |c: &str| format!("reliability.parquet has no usable column `{c}`");
    let scenario = text(batches, "scenario").ok_or_else(|| need("scenario"))?;
    let detail = text(batches, "detail").ok_or_else(|| need("detail"))?;
    let estimator = text(batches, "estimator").ok_or_else(|| need("estimator"))?;
    let year = column(batches, "year").ok_or_else(|| need("year"))?;
    let pf = column(batches, "pf").ok_or_else(|| need("pf"))?;
    let se = column(batches, "pf_se").ok_or_else(|| need("pf_se"))?;
    let beta = column(batches, "beta").ok_or_else(|| need("beta"))?;
    let system = detail.iter().any(|d| d == "system");
    let mut out: Vec<Curve> = Vec::new();
    for i in 0..scenario.len() {
        if estimator[i] != "conditional" || (system && detail[i] != "system") {
            continue;
        }
        let name = if system {
            scenario[i].clone()
        } else {
            format!("{} / {}", scenario[i], detail[i])
        };
        let at = match out.iter().position(|c| c.name == name) {
            Some(k) => k,
            None => {
                out.push(Curve {
                    name,
                    years: Vec::new(),
                    pf: Vec::new(),
                    se: Vec::new(),
                    beta: Vec::new(),
                });
                out.len() - 1
            }
        };
        let c = &mut out[at];
        c.years.push(year[i].unwrap_or(f64::NAN));
        c.pf.push(pf[i].unwrap_or(f64::NAN));
        c.se.push(se[i].unwrap_or(0.0));
        c.beta.push(beta[i]);
    }
    if out.is_empty() {
        return Err("reliability.parquet holds no conditional estimates".into());
    }
    Ok(out)
}

/// Render into an SVG string with `draw`, then write it atomically.
fn save(
    path: &Path,
    draw: impl FnOnce(&mut String) -> Result<(), String>,
) -> Result<PathBuf, OutputError> {
    let mut svg = String::new();
    draw(&mut svg).map_err(|m| plot_error(path, m))?;
    let mut file = super::AtomicFile::create(path)?;
    use std::io::Write;
    file.write_all(svg.as_bytes())
        .map_err(|source| OutputError::Io {
            path: path.to_path_buf(),
            source,
        })?;
    file.commit()
}

fn err(e: impl std::fmt::Display) -> String {
    e.to_string()
}

type Root<'a> = DrawingArea<SVGBackend<'a>, plotters::coord::Shift>;
type Chart<'a, 'b, X, Y> = ChartContext<'a, SVGBackend<'b>, Cartesian2d<X, Y>>;

/// A plot that has nothing to draw: its lines of text, in place of the axes.
fn message(root: &Root<'_>, lines: &[&str]) -> Result<(), String> {
    for (i, line) in lines.iter().enumerate() {
        root.draw(&Text::new(
            line.to_string(),
            (40, 240 + 40 * i as i32),
            ("sans-serif", 18),
        ))
        .map_err(err)?;
    }
    root.present().map_err(err)
}

/// One labelled line of a chart.
fn line<X, Y>(
    chart: &mut Chart<'_, '_, X, Y>,
    points: impl IntoIterator<Item = (f64, f64)>,
    colour: RGBColor,
    name: &str,
) -> Result<(), String>
where
    X: plotters::coord::ranged1d::Ranged<ValueType = f64>,
    Y: plotters::coord::ranged1d::Ranged<ValueType = f64>,
{
    chart
        .draw_series(LineSeries::new(points, colour.stroke_width(2)))
        .map_err(err)?
        .label(name)
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], colour));
    Ok(())
}

/// The legend box of a chart's labelled series.
fn legend<'a, 'b: 'a, X, Y>(
    chart: &mut Chart<'a, 'b, X, Y>,
    at: SeriesLabelPosition,
) -> Result<(), String>
where
    X: plotters::coord::ranged1d::Ranged<ValueType = f64>,
    Y: plotters::coord::ranged1d::Ranged<ValueType = f64>,
{
    chart
        .configure_series_labels()
        .position(at)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .draw()
        .map_err(err)
}

fn horizon(curves: &[Curve]) -> f64 {
    curves
        .iter()
        .flat_map(|c| c.years.iter().copied())
        .fold(1.0, f64::max)
}

fn draw_pf(svg: &mut String, curves: &[Curve]) -> Result<(), String> {
    let positive = curves
        .iter()
        .flat_map(|c| c.pf.iter().copied())
        .filter(|p| *p > 0.0 && p.is_finite());
    let (lo, hi) = positive.fold((f64::INFINITY, 0.0f64), |(a, b), p| (a.min(p), b.max(p)));
    let root = SVGBackend::with_string(svg, SIZE).into_drawing_area();
    root.fill(&WHITE).map_err(err)?;
    if hi <= 0.0 {
        return message(
            &root,
            &["P_f(t) = 0 in every year of every scenario: nothing to draw on a log scale"],
        );
    }
    // At most ten decades below the largest P_f: earlier years' vanishing P_f would otherwise
    // squeeze the informative range (lines below the floor are clipped at the axis).
    let lo = lo.max(hi * 1e-10);
    let (lo, hi) = (lo / 2.0, (hi * 2.0).min(1.0).max(lo));
    let mut chart = ChartBuilder::on(&root)
        .caption(
            "Failure probability P_f(t), conditional estimator (band: ±2 s.e.)",
            ("sans-serif", 20),
        )
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(80)
        .build_cartesian_2d(0.0..horizon(curves), (lo..hi).log_scale())
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc("year of service")
        .x_label_formatter(&|v| format!("{v:.0}"))
        .y_desc("P_f (failure by the end of the year)")
        .y_label_formatter(&|v| format!("{v:.0e}"))
        .draw()
        .map_err(err)?;
    for (k, c) in curves.iter().enumerate() {
        let colour = PALETTE[k % PALETTE.len()];
        let band: Vec<(f64, f64)> = c
            .years
            .iter()
            .zip(&c.pf)
            .zip(&c.se)
            .map(|((&y, &p), &s)| (y, (p + 2.0 * s).clamp(lo, hi)))
            .chain(
                c.years
                    .iter()
                    .zip(&c.pf)
                    .zip(&c.se)
                    .rev()
                    .map(|((&y, &p), &s)| (y, (p - 2.0 * s).clamp(lo, hi))),
            )
            .collect();
        chart
            .draw_series(std::iter::once(Polygon::new(band, colour.mix(0.15))))
            .map_err(err)?;
        let points = c
            .years
            .iter()
            .zip(&c.pf)
            .filter(|(_, p)| **p >= lo)
            .map(|(&y, &p)| (y, p));
        line(&mut chart, points, colour, &c.name)?;
    }
    legend(&mut chart, SeriesLabelPosition::LowerRight)?;
    root.present().map_err(err)
}

fn draw_beta(svg: &mut String, curves: &[Curve]) -> Result<(), String> {
    let values = curves.iter().flat_map(|c| c.beta.iter().flatten().copied());
    let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
        (a.min(v), b.max(v))
    });
    let root = SVGBackend::with_string(svg, SIZE).into_drawing_area();
    root.fill(&WHITE).map_err(err)?;
    if hi < lo {
        return message(&root, &["β(t) is undefined in every year (P_f is 0 or 1)"]);
    }
    let pad = ((hi - lo) * 0.08).max(0.1);
    let mut chart = ChartBuilder::on(&root)
        .caption(
            "Reliability index β(t) = −Φ⁻¹(P_f(t)), conditional estimator",
            ("sans-serif", 20),
        )
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(60)
        .build_cartesian_2d(0.0..horizon(curves), (lo - pad)..(hi + pad))
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc("year of service")
        .x_label_formatter(&|v| format!("{v:.0}"))
        .y_desc("β")
        .draw()
        .map_err(err)?;
    for (k, c) in curves.iter().enumerate() {
        let colour = PALETTE[k % PALETTE.len()];
        let points = c
            .years
            .iter()
            .zip(&c.beta)
            .filter_map(|(&y, b)| b.map(|b| (y, b)));
        line(&mut chart, points, colour, &c.name)?;
    }
    legend(&mut chart, SeriesLabelPosition::UpperRight)?;
    root.present().map_err(err)
}

/// Histogram of the fatigue lives (years) of the headline (first) detail.
fn draw_lives(svg: &mut String, realisations: &[RecordBatch]) -> Result<(), String> {
    let lives = column(realisations, "fatigue_life_y")
        .ok_or("realisations.parquet has no column `fatigue_life_y`")?;
    let details = text(realisations, "detail");
    let headline = details.as_ref().and_then(|d| d.first().cloned());
    let rows: Vec<Option<f64>> = match (&details, &headline) {
        (Some(d), Some(h)) => lives
            .iter()
            .zip(d)
            .filter(|(_, name)| *name == h)
            .map(|(l, _)| *l)
            .collect(),
        _ => lives,
    };
    let total = rows.len();
    let failed: Vec<f64> = rows.iter().flatten().copied().collect();
    let title = format!(
        "Fatigue life{}: {} of {} realisations fail within the service life",
        headline.map(|h| format!(" of {h}")).unwrap_or_default(),
        failed.len(),
        total
    );
    let root = SVGBackend::with_string(svg, SIZE).into_drawing_area();
    root.fill(&WHITE).map_err(err)?;
    if failed.is_empty() {
        return message(
            &root,
            &[
                &title,
                "no fatigue life to draw: see P_f(t) (pf.svg) for the probability of failure",
            ],
        );
    }
    let max = failed.iter().copied().fold(0.0, f64::max).max(1.0);
    let bins = ((failed.len() as f64).sqrt().ceil() as usize).clamp(5, 50);
    let width = max / bins as f64;
    let mut counts = vec![0u64; bins];
    for &l in &failed {
        counts[((l / width) as usize).min(bins - 1)] += 1;
    }
    let top = counts.iter().copied().max().unwrap_or(1) as f64 * 1.1;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 18))
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(60)
        .build_cartesian_2d(0.0..max, 0.0..top)
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc("fatigue life (years)")
        .y_desc("realisations")
        .draw()
        .map_err(err)?;
    chart
        .draw_series(counts.iter().enumerate().map(|(i, &n)| {
            let x0 = i as f64 * width;
            Rectangle::new([(x0, 0.0), (x0 + width, n as f64)], PALETTE[0].filled())
        }))
        .map_err(err)?;
    root.present().map_err(err)
}

/// Mean damage at the horizon per detail, stacked by source.
fn draw_share(svg: &mut String, realisations: &[RecordBatch]) -> Result<(), String> {
    const SOURCES: [(&str, &str); 3] = [
        ("damage_traffic_at_horizon", "everyday traffic"),
        ("damage_wind_at_horizon", "everyday wind"),
        ("damage_hurricanes_at_horizon", "hurricanes"),
    ];
    let details = text(realisations, "detail").ok_or("realisations.parquet has no `detail`")?;
    let mut names: Vec<String> = Vec::new();
    for d in &details {
        if !names.contains(d) {
            names.push(d.clone());
        }
    }
    let mut mean = vec![[0.0f64; 3]; names.len()];
    let mut count = vec![0u64; names.len()];
    for (s, (col, _)) in SOURCES.iter().enumerate() {
        let v = column(realisations, col).ok_or_else(|| format!("no column `{col}`"))?;
        for (value, d) in v.iter().zip(&details) {
            let k = names.iter().position(|n| n == d).unwrap_or(0);
            mean[k][s] += value.unwrap_or(0.0);
            if s == 0 {
                count[k] += 1;
            }
        }
    }
    for (m, &n) in mean.iter_mut().zip(&count) {
        m.iter_mut().for_each(|x| *x /= n.max(1) as f64);
    }
    let root = SVGBackend::with_string(svg, SIZE).into_drawing_area();
    root.fill(&WHITE).map_err(err)?;
    let rows = names.len().max(1) as f64;
    let mut chart = ChartBuilder::on(&root)
        .caption(
            "Share of the mean damage at the horizon by source (scenario all)",
            ("sans-serif", 20),
        )
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(20)
        .build_cartesian_2d(0.0..100.0, 0.0..rows)
        .map_err(err)?;
    chart
        .configure_mesh()
        .disable_y_mesh()
        .disable_y_axis()
        .x_desc("share of the mean Miner damage (%)")
        .draw()
        .map_err(err)?;
    for (s, (_, label)) in SOURCES.iter().enumerate() {
        let colour = PALETTE[s];
        chart
            .draw_series(mean.iter().enumerate().map(|(k, m)| {
                let total: f64 = m.iter().sum();
                let before: f64 = m[..s].iter().sum();
                let (a, b) = if total > 0.0 {
                    (100.0 * before / total, 100.0 * (before + m[s]) / total)
                } else {
                    (0.0, 0.0)
                };
                let y = rows - k as f64;
                Rectangle::new([(a, y - 0.8), (b, y - 0.45)], colour.filled())
            }))
            .map_err(err)?
            .label(*label)
            .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 15, y + 5)], colour.filled()));
    }
    for (k, (name, m)) in names.iter().zip(&mean).enumerate() {
        let total: f64 = m.iter().sum();
        let shares: Vec<String> = m
            .iter()
            .map(|x| format!("{:.1} %", if total > 0.0 { 100.0 * x / total } else { 0.0 }))
            .collect();
        let y = rows - k as f64 - 0.2;
        chart
            .draw_series(std::iter::once(Text::new(
                format!(
                    "{name}: mean damage {total:.3e} (traffic {}, wind {}, hurricanes {})",
                    shares[0], shares[1], shares[2]
                ),
                (1.0, y),
                ("sans-serif", 15),
            )))
            .map_err(err)?;
    }
    legend(&mut chart, SeriesLabelPosition::LowerRight)?;
    root.present().map_err(err)
}
