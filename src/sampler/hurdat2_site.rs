//! The `hurdat2_site` storm model (issue #17): the storms that reach the site are drawn by
//! kernel-smoothed resampling of the record's hurricane passages at their closest approach
//! (circular subregion of Vickery, Skerlj & Twisdale 2000, [`super::site_hazard`]).
//!
//! * Occurrence: Poisson with λ = n / N_years, n the record's hurricanes (interpolated maximum
//!   wind ≥ 64 kt at closest approach) within the study radius over the study seasons
//!   ([`super::hazard::HazardModel`] draws the yearly counts).
//! * The historical storm of each passage (the kernel centres): peak 1-min 10 m wind V_p from
//!   the recorded maximum wind; Δp = 1013 hPa − p_c from the recorded pressure; V_t and heading
//!   from the fixes bracketing the closest approach; signed closest approach d (> 0 with the
//!   site on the right); R_max as recorded (HURDAT2 gives it from 2021 on, and for a few storms
//!   before), else the median of Vickery & Wadhera (2008, J. Appl. Meteor. Climatol. 47,
//!   2497–2517) eq. 11, ln R_max[km] = 3.015 − 6.291·10⁻⁵ Δp[hPa]² + 0.0337 ψ
//!   ([`vickery_wadhera_rmax_km`]).
//! * Missing pressure: Δp follows from the recorded wind by the chain of the `noaa_rates` model
//!   (R_max of Willoughby, Darling & Rahn 2006 eq. 7a from the gradient peak, B of
//!   [`holland_b_powell`], then Δp from the Holland peak, [`PassageModel::pressure_deficit_for`]);
//!   the count is reported ([`SiteStormModel::pressure_from_wind`]).
//! * A draw: pick a historical storm uniformly, then perturb each coordinate with an
//!   independent Gaussian kernel (a product kernel, Silverman 1986, *Density Estimation for
//!   Statistics and Data Analysis*, §4.2) of bandwidth h = 0.9 min(σ̂, IQR/1.34) n^(−1/5)
//!   (Silverman's rule of thumb, ibid. eq. 3.31) computed over the n centres: ln Δp, ln V_p,
//!   ln V_t (positive quantities smoothed in logs), the heading (deviations from the circular
//!   mean, wrapped to [0, 360)), d (reflected at ±R, Silverman §2.10's reflection), and ln R_max
//!   for recorded radii; a regression R_max draws instead the regression's own scatter, σ_ln =
//!   0.448 ([`VW2008_RMAX_SIGMA_LN`]; the residual standard deviation of Vickery & Wadhera's
//!   eq. 11, *recalled*: check before relying on it). V_p is reflected at 64 kt so every draw
//!   is a hurricane, as every kernel centre is.
//! * Holland B: the value that makes the Holland (1980) gradient wind at R_max carry the peak,
//!   B = ρe[(V_g + R_max f/2)² − (R_max f/2)²]/Δp with V_g = (V_p − ½V_t)/K_s (Holland 1980's
//!   B = ρeV_m²/Δp, with Coriolis and the Phadke asymmetry of the passage model), so a storm
//!   carries both its recorded pressure and its recorded wind. Where that B falls outside the
//!   study's range it is clamped and Δp re-derived from the peak (the wind is kept: it sets the
//!   category; [`SiteStormModel::b_clamped`] counts the centres this applies to).
//! * Draws per storm: one uniform and six normals, always in this order (7 draws, as the
//!   `noaa_rates` storm).
//! * Climate scenario ([`super::climate`]): the drawn peak is multiplied by the intensity factor
//!   s; R_max and the storm's B (from the unscaled draw) are kept and Δp follows from the scaled
//!   peak, so the Holland field carries s·V_p exactly; the category is that of s·V_p (0 when it
//!   falls below 64 kt).

use super::hazard::StormEvent;
use super::site_hazard::{KT_MPS, Passage, Side, saffir_simpson_category};
use crate::fields::hurricane::{
    PassageModel, Storm, coriolis, holland_b_powell, pressure_deficit_for_peak, willoughby_rmax_km,
};
use rand::{Rng, RngExt};
use rand_distr::{Distribution, StandardNormal};

/// Lower edge of Saffir–Simpson category 1 (kt, NHC).
pub const HURRICANE_FLOOR_KT: f64 = 64.0;

/// Residual standard deviation of ln R_max about Vickery & Wadhera (2008) eq. 11 (*recalled*).
pub const VW2008_RMAX_SIGMA_LN: f64 = 0.448;

/// Δp (Pa) of a storm whose record gives its wind but not its pressure (module doc): the
/// `noaa_rates` chain, R_max of Willoughby, Darling & Rahn (2006) eq. 7a from the gradient peak,
/// B of [`holland_b_powell`] clamped to `holland_b_range`, then Δp from the Holland peak.
pub fn pressure_deficit_from_wind(
    passage: &PassageModel,
    peak_mps: f64,
    vt_mps: f64,
    latitude_deg: f64,
    holland_b_range: (f64, f64),
) -> f64 {
    let vg = passage.gradient_peak(peak_mps, 1.0, vt_mps);
    let rmax_m = 1e3 * willoughby_rmax_km(vg, latitude_deg);
    let b =
        holland_b_powell(rmax_m / 1e3, latitude_deg).clamp(holland_b_range.0, holland_b_range.1);
    passage.pressure_deficit_for(peak_mps, rmax_m, b, vt_mps)
}

/// Median R_max (km) of Vickery & Wadhera (2008) eq. 11: exp(3.015 − 6.291·10⁻⁵ Δp² + 0.0337 ψ),
/// Δp in hPa, ψ the storm's latitude (degrees).
pub fn vickery_wadhera_rmax_km(pressure_deficit_hpa: f64, latitude_deg: f64) -> f64 {
    (3.015 - 6.291e-5 * pressure_deficit_hpa.powi(2) + 0.0337 * latitude_deg.abs()).exp()
}

/// Silverman's (1986, eq. 3.31) rule-of-thumb bandwidth of a Gaussian kernel:
/// h = 0.9 min(σ̂, IQR/1.34) n^(−1/5); σ̂ alone when the IQR is 0; 0 for fewer than 2 values.
/// The quartiles are the sample's type-7 quantiles (Hyndman & Fan 1996, linear between order
/// statistics).
pub fn silverman_bandwidth(values: &[f64]) -> f64 {
    let n = values.len();
    if n < 2 {
        return 0.0;
    }
    let mean = values.iter().sum::<f64>() / n as f64;
    let sd = (values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1) as f64).sqrt();
    let mut sorted = values.to_vec();
    sorted.sort_by(f64::total_cmp);
    let q = |p: f64| {
        let h = p * (n - 1) as f64;
        let (i, f) = (h.floor() as usize, h - h.floor());
        sorted[i] + f * (sorted[(i + 1).min(n - 1)] - sorted[i])
    };
    let iqr = (q(0.75) - q(0.25)) / 1.34;
    let spread = if iqr > 0.0 { sd.min(iqr) } else { sd };
    0.9 * spread * (n as f64).powf(-0.2)
}

/// One historical passage as a kernel centre.
#[derive(Debug, Clone, PartialEq)]
pub struct HistoricalStorm {
    pub storm_id: String,
    pub name: String,
    pub year: i32,
    /// ln Δp (Pa).
    pub ln_dp: f64,
    /// Whether Δp came from the recorded pressure (else from the wind, module doc).
    pub pressure_recorded: bool,
    /// ln V_p (m/s), the recorded peak 1-min 10 m wind.
    pub ln_peak: f64,
    /// ln V_t (m/s).
    pub ln_vt: f64,
    pub heading_deg: f64,
    /// Signed closest approach (m), > 0 with the site on the right.
    pub closest_approach_m: f64,
    /// ln R_max (m).
    pub ln_rmax: f64,
    pub rmax_recorded: bool,
}

/// The kernel bandwidths of [`SiteStormModel`] (module doc), in the units of each coordinate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bandwidths {
    pub ln_dp: f64,
    pub ln_peak: f64,
    pub ln_vt: f64,
    pub heading_deg: f64,
    pub closest_approach_m: f64,
    /// For recorded radii only; regression radii draw [`SiteStormModel::rmax_sigma_ln`].
    pub ln_rmax: f64,
}

/// The `hurdat2_site` model's historical storms and kernels.
#[derive(Debug, Clone, PartialEq)]
pub struct SiteStormModel {
    pub storms: Vec<HistoricalStorm>,
    pub bandwidths: Bandwidths,
    /// Radius of the circular subregion (m): |d| ≤ radius.
    pub radius_m: f64,
    /// Scatter of ln R_max about the regression (storms without a recorded R_max).
    pub rmax_sigma_ln: f64,
    pub holland_b_range: (f64, f64),
    /// Hurricane passages left out because the record gives no motion at closest approach.
    pub skipped_no_motion: usize,
    /// Centres whose Δp came from the recorded wind (no recorded pressure).
    pub pressure_from_wind: usize,
    /// Centres whose Holland B fell outside the range (clamped, Δp re-derived).
    pub b_clamped: usize,
}

/// Reflect `x` into [lo, hi] (Silverman 1986 §2.10), folding as often as needed.
fn reflect(mut x: f64, lo: f64, hi: f64) -> f64 {
    for _ in 0..8 {
        if x < lo {
            x = 2.0 * lo - x;
        } else if x > hi {
            x = 2.0 * hi - x;
        } else {
            return x;
        }
    }
    x.clamp(lo, hi)
}

/// Angle wrapped to (−180°, 180°].
fn wrap180(d: f64) -> f64 {
    let w = d.rem_euclid(360.0);
    if w > 180.0 { w - 360.0 } else { w }
}

impl SiteStormModel {
    /// The model of the hurricane passages `hurricanes` (each within `radius_m` with a known
    /// maximum wind ≥ 64 kt); `None` when none has a known motion.
    pub fn from_passages(
        hurricanes: &[&Passage],
        passage: &PassageModel,
        radius_m: f64,
        holland_b_range: (f64, f64),
        rmax_sigma_ln: f64,
    ) -> Option<Self> {
        let (b0, b1) = holland_b_range;
        let mut storms = Vec::with_capacity(hurricanes.len());
        let mut skipped_no_motion = 0;
        let mut pressure_from_wind = 0;
        for p in hurricanes {
            let (Some(vt), Some(heading), Some(wind_kt)) =
                (p.translation_mps, p.heading_deg, p.max_wind_kt)
            else {
                skipped_no_motion += 1;
                continue;
            };
            if vt <= 0.0 {
                skipped_no_motion += 1;
                continue;
            }
            let peak = wind_kt * KT_MPS;
            let d = match p.side {
                Some(Side::Right) => p.distance_m,
                Some(Side::Left) => -p.distance_m,
                None => 0.0,
            };
            let dp_pa = match p.pressure_deficit_hpa.filter(|&dp| dp > 0.0) {
                Some(dp) => 100.0 * dp,
                None => {
                    pressure_from_wind += 1;
                    pressure_deficit_from_wind(passage, peak, vt, p.lat_deg, (b0, b1))
                }
            };
            let (rmax_m, rmax_recorded) = match p.rmax_m.filter(|&r| r > 0.0) {
                Some(r) => (r, true),
                None => (
                    1e3 * vickery_wadhera_rmax_km(dp_pa / 100.0, p.lat_deg),
                    false,
                ),
            };
            storms.push(HistoricalStorm {
                storm_id: p.storm_id.clone(),
                name: p.name.clone(),
                year: p.year,
                ln_dp: dp_pa.ln(),
                pressure_recorded: p.pressure_deficit_hpa.is_some_and(|dp| dp > 0.0),
                ln_peak: peak.ln(),
                ln_vt: vt.ln(),
                heading_deg: heading,
                closest_approach_m: d,
                ln_rmax: rmax_m.ln(),
                rmax_recorded,
            });
        }
        if storms.is_empty() {
            return None;
        }
        let col =
            |f: &dyn Fn(&HistoricalStorm) -> f64| -> Vec<f64> { storms.iter().map(f).collect() };
        // Headings: deviations from the circular mean (the mean of the unit vectors).
        let (sx, sy) = storms.iter().fold((0.0, 0.0), |(x, y), s| {
            let (sin, cos) = s.heading_deg.to_radians().sin_cos();
            (x + sin, y + cos)
        });
        let mean_heading = sx.atan2(sy).to_degrees();
        let bandwidths = Bandwidths {
            ln_dp: silverman_bandwidth(&col(&|s| s.ln_dp)),
            ln_peak: silverman_bandwidth(&col(&|s| s.ln_peak)),
            ln_vt: silverman_bandwidth(&col(&|s| s.ln_vt)),
            heading_deg: silverman_bandwidth(&col(&|s| wrap180(s.heading_deg - mean_heading))),
            closest_approach_m: silverman_bandwidth(&col(&|s| s.closest_approach_m)),
            ln_rmax: silverman_bandwidth(&col(&|s| s.ln_rmax)),
        };
        let mut model = Self {
            storms,
            bandwidths,
            radius_m,
            rmax_sigma_ln,
            holland_b_range,
            skipped_no_motion,
            pressure_from_wind,
            b_clamped: 0,
        };
        model.b_clamped = (0..model.storms.len())
            .filter(|&i| {
                let s = &model.storms[i];
                let (_, clamped) = model.holland(
                    s.ln_dp.exp(),
                    s.ln_peak.exp(),
                    s.ln_vt.exp(),
                    s.ln_rmax.exp(),
                    passage,
                );
                clamped
            })
            .count();
        Some(model)
    }

    /// (B, Δp) for a peak V_p, deficit Δp, V_t and R_max (module doc), and whether B was
    /// clamped to the range.
    pub(crate) fn holland(
        &self,
        dp_pa: f64,
        peak_mps: f64,
        vt_mps: f64,
        rmax_m: f64,
        passage: &PassageModel,
    ) -> ((f64, f64), bool) {
        let vg = passage.gradient_peak(peak_mps, rmax_m, vt_mps);
        let x = pressure_deficit_for_peak(
            vg,
            rmax_m,
            1.0,
            passage.air_density,
            coriolis(passage.latitude_deg),
        );
        let (b0, b1) = self.holland_b_range;
        let b = x / dp_pa;
        if (b0..=b1).contains(&b) {
            ((b, dp_pa), false)
        } else {
            let b = b.clamp(b0, b1);
            ((b, x / b), true)
        }
    }

    /// The storm with these parameters (B and possibly Δp from [`Self::holland`]), its peak
    /// times the climate scenario's intensity factor `s` with R_max and B kept and Δp
    /// re-derived from the scaled peak ([`PassageModel::pressure_deficit_for`]; module doc).
    fn storm(
        &self,
        year: u32,
        s: f64,
        (dp_pa, peak_mps, vt_mps, heading_deg, d_m, rmax_m): (f64, f64, f64, f64, f64, f64),
        passage: &PassageModel,
    ) -> StormEvent {
        let ((b, dp), _) = self.holland(dp_pa, peak_mps, vt_mps, rmax_m, passage);
        let (peak_mps, dp, floor) = if s == 1.0 {
            (peak_mps, dp, 1)
        } else {
            let peak = s * peak_mps;
            (
                peak,
                passage.pressure_deficit_for(peak, rmax_m, b, vt_mps),
                0,
            )
        };
        StormEvent {
            year,
            category: saffir_simpson_category(peak_mps / KT_MPS).max(floor),
            peak_wind_mps: peak_mps,
            intensity_factor: s,
            storm: Storm {
                pressure_deficit_pa: dp,
                rmax_m,
                holland_b: b,
                translation_speed_mps: vt_mps,
                heading_deg,
                closest_approach_m: d_m,
                track: None,
            },
        }
    }

    /// Historical storm `i` with its recorded parameters (the kernel centre; R_max the
    /// recorded value or the regression median), as the engine's event of year `year`.
    pub fn historical(&self, i: usize, year: u32, passage: &PassageModel) -> StormEvent {
        let s = &self.storms[i];
        self.storm(
            year,
            1.0,
            (
                s.ln_dp.exp(),
                s.ln_peak.exp(),
                s.ln_vt.exp(),
                s.heading_deg,
                s.closest_approach_m,
                s.ln_rmax.exp(),
            ),
            passage,
        )
    }

    /// One storm of year `year` with the climate scenario's intensity factor `intensity` (1: the
    /// reference climate; module doc: 1 uniform and 6 normals, in this order).
    pub fn draw(
        &self,
        year: u32,
        intensity: f64,
        passage: &PassageModel,
        rng: &mut impl Rng,
    ) -> StormEvent {
        let u: f64 = rng.random();
        let mut e = [0.0f64; 6];
        for x in &mut e {
            *x = StandardNormal.sample(rng);
        }
        let n = self.storms.len();
        let s = &self.storms[((u * n as f64) as usize).min(n - 1)];
        let h = &self.bandwidths;
        let floor = (HURRICANE_FLOOR_KT * KT_MPS).ln();
        let ln_peak = reflect(s.ln_peak + h.ln_peak * e[1], floor, f64::INFINITY);
        let sigma_r = if s.rmax_recorded {
            h.ln_rmax
        } else {
            self.rmax_sigma_ln
        };
        self.storm(
            year,
            intensity,
            (
                (s.ln_dp + h.ln_dp * e[0]).exp(),
                ln_peak.exp(),
                (s.ln_vt + h.ln_vt * e[2]).exp(),
                (s.heading_deg + h.heading_deg * e[3]).rem_euclid(360.0),
                reflect(
                    s.closest_approach_m + h.closest_approach_m * e[4],
                    -self.radius_m,
                    self.radius_m,
                ),
                (s.ln_rmax + sigma_r * e[5]).exp(),
            ),
            passage,
        )
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    use crate::fields::hurricane::{Asymmetry, Inflow};
    use crate::random::{Purpose, stream};
    use crate::sampler::hazard::{HazardModel, StormModel};
    use crate::sampler::site_hazard::{DEFAULT_PERIOD, passages_within};
    use statrs::distribution::{Beta, ContinuousCDF};
    use std::sync::Arc;

    /// The Luling passage model of studies/luling.toml ([site], [hurricanes] conversions).
    pub(crate) fn luling_passage() -> PassageModel {
        PassageModel {
            latitude_deg: 29.93,
            air_density: 1.15,
            surface_ratio: 0.9,
            ten_minute_factor: 0.93,
            z0_m: 0.003,
            deck_height_m: 50.0,
            bridge_axis_deg: 15.0,
            inflow: Inflow::Phadke2003,
            asymmetry: Asymmetry::Phadke2003,
            boundary_layer: crate::fields::boundary_layer::BoundaryLayer::NONE,
        }
    }

    /// The `hurdat2_site` hazard of Luling from the shipped record (250 km, 1900–2025) and the
    /// record's hurricane passages within 250 km.
    fn luling_hazard() -> (HazardModel, Vec<Passage>) {
        let storms = crate::sampler::hurdat2::shipped().unwrap();
        let passages: Vec<Passage> =
            passages_within(&storms, 29.93, -90.37, DEFAULT_PERIOD, 250e3, 1013.0)
                .into_iter()
                .filter(|p| p.is_hurricane())
                .collect();
        let refs: Vec<&Passage> = passages.iter().collect();
        let passage = luling_passage();
        let site =
            SiteStormModel::from_passages(&refs, &passage, 250e3, (0.8, 2.2), VW2008_RMAX_SIGMA_LN)
                .unwrap();
        let years = f64::from(DEFAULT_PERIOD.1 - DEFAULT_PERIOD.0 + 1);
        let hazard = HazardModel {
            storms: StormModel::Hurdat2Site(Arc::new(site)),
            rate_per_year: passages.len() as f64 / years,
            category_shares: crate::sampler::hazard::NOAA_CATEGORY_SHARES,
            category_bands_mps: crate::sampler::hazard::SAFFIR_SIMPSON_BANDS_MPS,
            rmax_sigma_ln: 0.3,
            holland_b_sigma: 0.2,
            holland_b_range: (0.8, 2.2),
            translation_median_mps: 6.0,
            translation_sigma_ln: 0.3,
            heading_mean_deg: 0.0,
            heading_sd_deg: 30.0,
            influence_radius_m: 250e3,
            decay: None,
            climate: None,
            passage,
        };
        (hazard, passages)
    }

    // Reference: HURDAT2 1900–2025 at Luling (unit test `luling_counts_1900_2025_match_the_script`
    // of site_hazard): 12 hurricanes within 100 km and 28 within 200 km in 126 seasons, and the
    // 35 within 250 km by category at closest approach: 20, 6, 8, 0, 1.
    // Setup: 200,000 simulated years of the hurdat2_site model (year y on the stream (2014, y,
    // HurricaneHazard), ~55,600 storms).
    // Criteria (issue #17): the sampled rates within 100 and 200 km lie inside the exact
    // (Garwood) 95 % Poisson interval of the record's counts; each category's sampled share lies
    // inside the Clopper–Pearson 95 % binomial interval of its record count out of 35. The
    // sampling error (s.e. of a rate √(λ/Y) ≤ 0.0012/y, of a share ≤ 0.003) is < 5 % of every
    // interval's half-width, so the test checks the model, not the sample. Every draw is a
    // hurricane (category ≥ 1) with |d| ≤ 250 km and reproduces its peak wind through Holland
    // (1980) + Phadke (2003) to 1e-9.
    #[test]
    fn hurdat2_site_rates_and_categories_match_the_record() {
        let (hazard, passages) = luling_hazard();
        let record_years = 126.0;
        let years = 200_000u64;
        let (mut within_100, mut within_200, mut total) = (0u64, 0u64, 0u64);
        let mut cats = [0u64; 5];
        let f = coriolis(29.93);
        for y in 0..years {
            let mut rng = stream(2014, y, Purpose::HurricaneHazard, 0);
            hazard.sample_year(0, &mut rng, |e| {
                total += 1;
                let d = e.storm.closest_approach_m.abs();
                assert!(d <= 250e3 + 1e-6, "{d}");
                within_100 += u64::from(d <= 100e3);
                within_200 += u64::from(d <= 200e3);
                assert!((1..=5).contains(&e.category));
                cats[usize::from(e.category) - 1] += 1;
                let p = &hazard.passage;
                let vg = crate::fields::hurricane::holland_gradient_wind(
                    e.storm.rmax_m,
                    e.storm.rmax_m,
                    e.storm.holland_b,
                    e.storm.pressure_deficit_pa,
                    p.air_density,
                    f,
                );
                let peak = p.surface_ratio * vg + 0.5 * e.storm.translation_speed_mps;
                assert!((peak / e.peak_wind_mps - 1.0).abs() < 1e-9);
            });
        }
        let y = years as f64;
        for (km, sampled, record) in [(100.0, within_100, 12u64), (200.0, within_200, 28)] {
            let band = crate::sampler::site_hazard::poisson_rate(record, record_years, 0.95);
            let rate = sampled as f64 / y;
            assert!(
                (band.lower_per_year..=band.upper_per_year).contains(&rate),
                "within {km} km: sampled {rate:.4}/y, record {record}/126 y, 95 % band {:.4}–{:.4}",
                band.lower_per_year,
                band.upper_per_year
            );
        }
        let n = passages.len() as f64;
        assert_eq!(passages.len(), 35);
        let record_cats = [20.0, 6.0, 8.0, 0.0, 1.0];
        for (c, (&k, &sampled)) in record_cats.iter().zip(&cats).enumerate() {
            let lower = if k == 0.0 {
                0.0
            } else {
                Beta::new(k, n - k + 1.0).unwrap().inverse_cdf(0.025)
            };
            let upper = if k == n {
                1.0
            } else {
                Beta::new(k + 1.0, n - k).unwrap().inverse_cdf(0.975)
            };
            let share = sampled as f64 / total as f64;
            assert!(
                (lower..=upper).contains(&share),
                "category {}: sampled share {share:.4}, record {k}/35, 95 % band {lower:.4}–{upper:.4}",
                c + 1
            );
        }
        // The total rate: within 5 s.e. of λ = 35/126.
        let lambda = 35.0 / 126.0;
        let rate = total as f64 / y;
        assert!((rate - lambda).abs() < 5.0 * (lambda / y).sqrt(), "{rate}");
    }

    // Reference: the record itself. A replay of the seasons 1926–2025 gives, in every
    // realisation (any stream), the 26 hurricanes within 250 km of Luling that the independent
    // count gives (`scripts/hurdat2_site_counts.py --first 1926 --last 2025 --radii 250`: 26
    // hurricanes, 0.2600/y), each once, in the service year of its season, with the recorded
    // parameters of `historical` (Katrina, AL122005, in year 2005 − 1926 = 79 with its
    // Δp = 86.91 hPa); it draws nothing from the streams, and a season past the replay gives
    // none.
    #[test]
    fn a_replay_plays_each_recorded_hurricane_once_in_its_season() {
        let (mut hazard, passages) = luling_hazard();
        let StormModel::Hurdat2Site(site) = hazard.storms.clone() else {
            unreachable!()
        };
        // Without tracks the replayed storms are the straight-track `historical` ones.
        hazard.storms = StormModel::Hurdat2Replay {
            site: Arc::clone(&site),
            tracks: Vec::new(),
            seasons: (1926, 2025),
        };
        let expected = passages.iter().filter(|p| p.year >= 1926).count();
        assert_eq!(expected, 26);
        let rng = |seed: u64| stream(seed, 0, Purpose::HurricaneHazard, 0);
        let (mut a, mut b) = (rng(1), rng(2));
        let mut untouched = rng(3);
        let first = hazard.sample(100, &mut a, &mut untouched).unwrap();
        let second = hazard.sample(100, &mut b, &mut untouched).unwrap();
        assert_eq!(first, second);
        assert_eq!(first.len(), 26);
        let mut fresh = rng(1);
        assert_eq!(
            a.random::<u64>(),
            fresh.random::<u64>(),
            "the replay drew from its stream"
        );
        for e in &first {
            let i = site
                .storms
                .iter()
                .enumerate()
                .filter(|(_, s)| s.year == 1926 + e.year as i32)
                .map(|(i, _)| i)
                .find(|&i| site.historical(i, e.year, &hazard.passage) == *e);
            assert!(i.is_some(), "{e:?} is not a recorded storm of its season");
        }
        let i = site
            .storms
            .iter()
            .position(|s| s.storm_id == "AL122005")
            .unwrap();
        let katrina = site.historical(i, 79, &hazard.passage);
        assert!(first.contains(&katrina));
        assert!((katrina.storm.pressure_deficit_pa - 8691.0).abs() < 1.0);
        // The years past the replay's seasons have none.
        let mut none = 0;
        hazard.sample_year(100, &mut rng(4), |_| none += 1);
        assert_eq!(none, 0);
    }

    // The kernel centres are the record: Katrina (AL122005, 74.2 km, site on the left) keeps its
    // recorded 926.09 hPa (Δp = 86.91 hPa) and 106.91 kt (as the site_hazard test, to 0.05 kt), and its Holland B reproduces the wind
    // (B = ρe[(V_g + Rf/2)² − (Rf/2)²]/Δp in the allowed range, so Δp is not re-derived).
    #[test]
    fn kernel_centres_keep_the_recorded_katrina() {
        let (hazard, _) = luling_hazard();
        let StormModel::Hurdat2Site(site) = &hazard.storms else {
            unreachable!()
        };
        let i = site
            .storms
            .iter()
            .position(|s| s.storm_id == "AL122005")
            .unwrap();
        let k = &site.storms[i];
        assert!(k.pressure_recorded && !k.rmax_recorded);
        let e = site.historical(i, 0, &hazard.passage);
        assert!((e.storm.pressure_deficit_pa - 8691.0).abs() < 1.0, "{e:?}");
        assert!((e.peak_wind_mps / KT_MPS - 106.91).abs() < 0.05);
        assert!((e.storm.closest_approach_m + 74.201e3).abs() < 2.0);
        assert!((0.8..=2.2).contains(&e.storm.holland_b));
        assert_eq!(e.category, 3);
        assert_eq!(site.pressure_from_wind, 15);
    }

    // Reference: the climate scenario on the record's model (module doc). A flat trend gives
    // the stationary storms exactly. With a = 0, b = −0.2 per century over 100 years (the
    // counts and draws of the stationary model, λ = 35/126), every storm's peak is exactly s(t)
    // times its twin's (1e-12 relative), R_max and B are the twin's (the B of the unscaled
    // draw), Δp differs, the Holland field carries the scaled peak (1e-9) and the category is
    // the NHC category of the scaled peak (0 below 64 kt).
    #[test]
    fn climate_intensity_scales_each_record_storm_exactly() {
        use crate::sampler::climate::ClimateTrend;
        use crate::sampler::hazard::tests::holland_peak;
        let (mut hazard, _) = luling_hazard();
        let rng = || stream(11, 4, Purpose::HurricaneHazard, 0);
        let mut times = stream(11, 4, Purpose::HurricaneHazard, 1);
        let base = hazard.sample(100, &mut rng(), &mut times.clone()).unwrap();
        hazard.climate = Some(ClimateTrend {
            rate_change_per_century: 0.0,
            intensity_change_per_century: 0.0,
        });
        let flat = hazard.sample(100, &mut rng(), &mut times.clone()).unwrap();
        assert_eq!(base, flat);
        let c = ClimateTrend {
            rate_change_per_century: 0.0,
            intensity_change_per_century: -0.2,
        };
        hazard.climate = Some(c);
        let mut replay = times.clone();
        let scaled = hazard.sample(100, &mut rng(), &mut times).unwrap();
        assert_eq!(base.len(), scaled.len());
        assert!(base.len() > 10, "{}", base.len());
        for (b, e) in base.iter().zip(&scaled) {
            let s = c.intensity_factor(c.occurrence_time_y(e.year, replay.random()));
            assert_eq!(e.intensity_factor, s);
            assert!((e.peak_wind_mps / (s * b.peak_wind_mps) - 1.0).abs() < 1e-12);
            assert_eq!(e.storm.rmax_m, b.storm.rmax_m);
            assert_eq!(e.storm.holland_b, b.storm.holland_b);
            assert!(e.storm.pressure_deficit_pa < b.storm.pressure_deficit_pa);
            let peak = holland_peak(&hazard.passage, &e.storm);
            assert!((peak / e.peak_wind_mps - 1.0).abs() < 1e-9);
            assert_eq!(
                e.category,
                saffir_simpson_category(e.peak_wind_mps / KT_MPS)
            );
        }
    }

    // Silverman's rule on a small sample against a hand computation: 1..=5 has σ̂ = √2.5 =
    // 1.5811, quartiles 2 and 4 (type 7) → IQR/1.34 = 1.4925, h = 0.9 · 1.4925 · 5^(−0.2)
    // = 0.97358 (to 1e-5, the hand computation's rounding).
    #[test]
    fn silverman_rule_of_thumb_hand_computation() {
        let h = silverman_bandwidth(&[3.0, 1.0, 5.0, 2.0, 4.0]);
        assert!(
            (h - 0.9 * (2.0 / 1.34) * 5f64.powf(-0.2)).abs() < 1e-12,
            "{h}"
        );
        assert!((h - 0.97358).abs() < 1e-5, "{h}");
        assert_eq!(silverman_bandwidth(&[1.0]), 0.0);
        // Zero IQR falls back to σ̂: [0, 0, 0, 0, 10] has IQR 0, σ̂ = √20.
        let h0 = silverman_bandwidth(&[0.0, 0.0, 0.0, 0.0, 10.0]);
        assert!((h0 - 0.9 * 20f64.sqrt() * 5f64.powf(-0.2)).abs() < 1e-12);
    }

    // Vickery & Wadhera (2008) eq. 11 at Δp = 0 and ψ = 0 is e^3.015 = 20.39 km; at Katrina's
    // 87 hPa and 29.9° N: exp(3.015 − 0.476165 + 1.00763) = 34.690 km (hand computation).
    #[test]
    fn vickery_wadhera_eq11_values() {
        assert!((vickery_wadhera_rmax_km(0.0, 0.0) - 3.015f64.exp()).abs() < 1e-12);
        let r = vickery_wadhera_rmax_km(87.0, 29.9);
        assert!((r - 34.690).abs() < 1e-3, "{r}");
    }

    // Reflection keeps values inside and mirrors those outside.
    #[test]
    fn reflection_at_bounds() {
        assert_eq!(reflect(0.5, 0.0, 1.0), 0.5);
        assert!((reflect(-0.2, 0.0, 1.0) - 0.2).abs() < 1e-15);
        assert!((reflect(1.3, 0.0, 1.0) - 0.7).abs() < 1e-15);
        assert!((reflect(-0.2, 0.0, f64::INFINITY) - 0.2).abs() < 1e-15);
    }
}
