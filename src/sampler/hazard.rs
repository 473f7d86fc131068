//! The hurricane hazard of one realisation: which storms reach the site in each year of the
//! service life, and their parameters (METHOD.md §6).
//!
//! * Occurrences: Poisson with the site rate λ per year, independently each year. The default
//!   rate derives from the NOAA landfall record (Blake et al. 2005: 49 Louisiana hurricanes in
//!   1851–2004, 0.318/y statewide) thinned to the share of the coast within the radius of
//!   influence of the site: λ = (49/154 y) · 2R_infl/L_coast ([`site_rate_from_landfalls`]).
//!   With R_infl = 130 km and L_coast = 639 km (the 397-mile general coastline of Louisiana,
//!   NOAA "The Coastline of the United States", 1975) λ = 0.129/y ≈ the 0.13/y of METHOD.md
//!   (*assumed*: the site sees a storm when the track passes within R_infl).
//! * Category: Saffir–Simpson shares (Blake et al. 2005: 0.399, 0.264, 0.260, 0.066, 0.011);
//!   the peak 1-min 10 m wind uniform within the category band (bands contiguous:
//!   [33, 43), [43, 50), [50, 58), [58, 70), [70, V5,max) m/s, V5,max = 85 m/s *assumed*).
//! * R_max: Willoughby, Darling & Rahn (2006) eq. 7a median with the gradient peak
//!   V_max,G = (V_peak − ½V_t)/K_s, times lognormal scatter exp(σ ε) (σ a study input).
//! * Holland B: 1.881 − 0.00557 R_max − 0.01295 φ (see [`holland_b_powell`]) plus normal
//!   scatter, clamped to a study range.
//! * V_t lognormal (median, σ_ln), heading normal (mean, s.d.), closest approach uniform in
//!   [−R_infl, R_infl] (*assumed*). Δp from the Holland peak ([`PassageModel::pressure_deficit_for`]).
//!
//! * Storm model ([`StormModel`]): the above is `noaa_rates` (the seed paper's model); with
//!   `hurdat2_site` the rate is the record's and each storm is resampled from the record's
//!   passages ([`super::hurdat2_site`]); the yearly Poisson counts are drawn the same way.
//!
//! Draws come from the realisation's `Purpose::HurricaneHazard` stream in a fixed order (year
//! counts, then per storm 7 uniforms/normals), so the storm list is fixed by the realisation.
//!
//! * Climate scenario ([`super::climate`], `[hurricanes.climate]`): the count of year y is
//!   Poisson(λ Λ_y/λ₀), each storm's occurrence time is drawn from a second stream (the
//!   `HurricaneHazard` stream of sub-index 1, one uniform per storm) and its intensity factor
//!   s(t) enters the storm's 7 draws: `noaa_rates` multiplies the landfall peak by s (the decay
//!   over land and the R_max, B regressions then act on the scaled peak, the category is the
//!   band of the scaled peak); `hurdat2_site` multiplies the peak at closest approach by s,
//!   keeps R_max and B and re-derives Δp ([`super::hurdat2_site`]). The main stream's draws are
//!   those of the stationary model, so a flat trend (a = b = 0) gives its storms exactly and a
//!   trend keeps common random numbers with it in every year whose count it leaves unchanged.

use super::climate::ClimateTrend;
use super::hurdat2_site::SiteStormModel;
use crate::fields::FieldError;
use crate::fields::hurricane::{PassageModel, Storm, holland_b_powell, willoughby_rmax_km};
use crate::fields::recorded_track::RecordedTrack;
use rand::{Rng, RngExt};
use rand_distr::{Distribution, StandardNormal};
use std::sync::Arc;

/// Saffir–Simpson conditional category shares of U.S. landfalls 1851–2004 (Blake et al. 2005).
pub const NOAA_CATEGORY_SHARES: [f64; 5] = [0.399, 0.264, 0.260, 0.066, 0.011];

/// Contiguous Saffir–Simpson 1-min 10 m bands (m/s); the top of category 5 is *assumed*.
pub const SAFFIR_SIMPSON_BANDS_MPS: [(f64, f64); 5] = [
    (33.0, 43.0),
    (43.0, 50.0),
    (50.0, 58.0),
    (58.0, 70.0),
    (70.0, 85.0),
];

/// λ = (landfalls/years) · 2 R_infl / L_coast (module doc).
pub fn site_rate_from_landfalls(
    landfalls: f64,
    years: f64,
    influence_radius_km: f64,
    coast_km: f64,
) -> f64 {
    landfalls / years * (2.0 * influence_radius_km / coast_km).min(1.0)
}

/// Kaplan & DeMaria (1995, J. Appl. Meteor. 34, 2499–2512) decay of the maximum wind after
/// landfall: V(t) = V_b + (R V₀ − V_b) e^{−αt}, V_b = 26.7 kt, R = 0.9 (the sudden reduction at
/// the coast), α = 0.095 h⁻¹, t the hours since landfall (their eq. 2 and fitted constants; the
/// correction for storms that run along the coast is not applied).
pub fn kaplan_demaria_wind_kt(landfall_wind_kt: f64, hours_since_landfall: f64) -> f64 {
    const V_B_KT: f64 = 26.7;
    const R: f64 = 0.9;
    const ALPHA_PER_H: f64 = 0.095;
    V_B_KT + (R * landfall_wind_kt - V_B_KT) * (-ALPHA_PER_H * hours_since_landfall.max(0.0)).exp()
}

/// Decay over land of the `noaa_rates` storms (whose intensities are landfall intensities,
/// Blake et al. 2005): the site lies `landfall_distance_m` inland along the track, reached
/// t = distance / V_t after landfall, where the peak wind is [`kaplan_demaria_wind_kt`] of the
/// landfall peak. Not used by `hurdat2_site`, whose recorded winds at closest approach already
/// carry the record's decay.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LandDecay {
    pub landfall_distance_m: f64,
}

impl LandDecay {
    /// The peak 1-min 10 m wind (m/s) at the site of a storm that made landfall with
    /// `landfall_peak_mps` and moves at `translation_mps`.
    pub fn site_peak_mps(&self, landfall_peak_mps: f64, translation_mps: f64) -> f64 {
        let kt = super::site_hazard::KT_MPS;
        let hours = self.landfall_distance_m / translation_mps.max(0.1) / 3600.0;
        kt * kaplan_demaria_wind_kt(landfall_peak_mps / kt, hours)
    }
}

/// How the storms that reach the site are drawn.
#[derive(Debug, Clone, PartialEq)]
pub enum StormModel {
    /// NOAA category shares and parameter regressions (module doc; the fields of
    /// [`HazardModel`] from `category_shares` to `heading_sd_deg`).
    NoaaRates,
    /// Kernel-smoothed resampling of the record's passages ([`super::hurdat2_site`]).
    Hurdat2Site(Arc<SiteStormModel>),
    /// Historical replay (issue #17): every recorded hurricane passage of the seasons
    /// `seasons` = (first, last) once, in the service year of its season's place (season
    /// first + y is service year y; the study resolver makes the seasons as many as the service
    /// life's years), along its recorded track (`tracks[i]` for `site.storms[i]`,
    /// [`super::recorded_tracks`]), with its recorded parameters at closest approach
    /// ([`SiteStormModel::historical`]) as the event's. The same history in every realisation:
    /// the storms draw nothing.
    Hurdat2Replay {
        site: Arc<SiteStormModel>,
        tracks: Vec<Arc<RecordedTrack>>,
        seasons: (i32, i32),
    },
}

impl StormModel {
    /// The name a study writes (`[hurricanes] model`).
    pub fn name(&self) -> &'static str {
        match self {
            Self::NoaaRates => "noaa_rates",
            Self::Hurdat2Site(_) => "hurdat2_site",
            Self::Hurdat2Replay { .. } => "hurdat2_replay",
        }
    }
}

/// Historical storm `i` of a replay as the event of service year `year`: its parameters at
/// closest approach, on its recorded track.
fn replayed(
    site: &SiteStormModel,
    tracks: &[Arc<RecordedTrack>],
    i: usize,
    year: u32,
    passage: &PassageModel,
) -> StormEvent {
    let mut e = site.historical(i, year, passage);
    e.storm.track = tracks.get(i).cloned();
    e
}

/// The hazard model of a site.
#[derive(Debug, Clone, PartialEq)]
pub struct HazardModel {
    pub storms: StormModel,
    pub rate_per_year: f64,
    pub category_shares: [f64; 5],
    pub category_bands_mps: [(f64, f64); 5],
    /// Lognormal scatter σ of R_max about the Willoughby median.
    pub rmax_sigma_ln: f64,
    /// Normal scatter of Holland B and its allowed range.
    pub holland_b_sigma: f64,
    pub holland_b_range: (f64, f64),
    /// Translation speed: median (m/s) and lognormal σ.
    pub translation_median_mps: f64,
    pub translation_sigma_ln: f64,
    /// Heading: mean and s.d. (degrees clockwise from north).
    pub heading_mean_deg: f64,
    pub heading_sd_deg: f64,
    /// Radius of influence R_infl (m): closest approach uniform in ±R_infl.
    pub influence_radius_m: f64,
    /// Decay over land of the `noaa_rates` storms (`None`: the landfall intensity at the site).
    pub decay: Option<LandDecay>,
    /// Site and conversions (latitude, K_s, asymmetry) used to turn the peak into Δp.
    pub passage: PassageModel,
    /// Non-stationary climate over the service life (`None`: the stationary reference climate).
    pub climate: Option<ClimateTrend>,
}

/// One storm that reaches the site.
#[derive(Debug, Clone, PartialEq)]
pub struct StormEvent {
    /// Year of the service life (0-based).
    pub year: u32,
    /// Saffir–Simpson category 1–5 (`noaa_rates`: at landfall, before any decay).
    pub category: u8,
    /// Peak 1-min sustained wind at 10 m of the storm as it passes the site (m/s).
    pub peak_wind_mps: f64,
    /// The climate scenario's intensity factor s(t) applied to the storm (1: the reference
    /// climate).
    pub intensity_factor: f64,
    pub storm: Storm,
}

impl HazardModel {
    pub fn validate(&self) -> Result<(), FieldError> {
        crate::fields::non_negative("hurricane rate (1/y)", self.rate_per_year)?;
        let total: f64 = self.category_shares.iter().sum();
        if self
            .category_shares
            .iter()
            .any(|s| !(s.is_finite() && *s >= 0.0))
            || (total - 1.0).abs() > 1e-6
        {
            return Err(FieldError::OutOfRange {
                name: "sum of category shares",
                value: total,
                allowed: "shares must be ≥ 0 and sum to 1 (within 1e-6)",
            });
        }
        for &(lo, hi) in &self.category_bands_mps {
            if !(lo.is_finite() && hi > lo && lo > 0.0) {
                return Err(FieldError::OutOfRange {
                    name: "category band",
                    value: lo,
                    allowed: "each band needs 0 < low < high",
                });
            }
        }
        crate::fields::non_negative("R_max scatter", self.rmax_sigma_ln)?;
        crate::fields::non_negative("Holland B scatter", self.holland_b_sigma)?;
        let (b0, b1) = self.holland_b_range;
        if !(b0 >= 0.5 && b1 <= 3.0 && b1 >= b0) {
            return Err(FieldError::OutOfRange {
                name: "Holland B range low",
                value: b0,
                allowed: "allowed range is 0.5 ≤ low ≤ high ≤ 3.0",
            });
        }
        crate::fields::positive(
            "translation speed median (m/s)",
            self.translation_median_mps,
        )?;
        crate::fields::non_negative("translation speed scatter", self.translation_sigma_ln)?;
        crate::fields::non_negative("heading s.d. (deg)", self.heading_sd_deg)?;
        crate::fields::positive("radius of influence (m)", self.influence_radius_m)?;
        self.passage.validate()
    }

    /// Draw the storms of one realisation over `service_life_y` years: counts and storms from
    /// `rng`, the occurrence times of a climate scenario from `times` (untouched without one).
    pub fn sample(
        &self,
        service_life_y: u32,
        rng: &mut impl Rng,
        times: &mut impl Rng,
    ) -> Result<Vec<StormEvent>, FieldError> {
        self.validate()?;
        if let Some(c) = &self.climate {
            let end = f64::from(service_life_y);
            crate::fields::non_negative(
                "climate rate factor at the end of the life",
                c.rate_factor(end),
            )?;
            crate::fields::positive(
                "climate intensity factor at the end of the life",
                c.intensity_factor(end),
            )?;
        }
        let mut storms = Vec::new();
        if let StormModel::Hurdat2Replay { .. } = &self.storms {
            for year in 0..service_life_y {
                self.replay_year(year, |e| storms.push(e));
            }
            return Ok(storms);
        }
        for year in 0..service_life_y {
            match &self.climate {
                None => {
                    let count = poisson(self.rate_per_year, rng);
                    for _ in 0..count {
                        storms.push(self.draw_storm(year, 1.0, rng));
                    }
                }
                Some(c) => {
                    let count = poisson(self.rate_per_year * c.year_rate_factor(year), rng);
                    for _ in 0..count {
                        let t = c.occurrence_time_y(year, times.random());
                        storms.push(self.draw_storm(year, c.intensity_factor(t), rng));
                    }
                }
            }
        }
        Ok(storms)
    }

    /// One storm given that a storm occurs (the `wind --event hurricane` command's draw): the
    /// same 7 draws as each storm of [`HazardModel::sample`], with year 0.
    pub fn sample_storm(&self, rng: &mut impl Rng) -> Result<StormEvent, FieldError> {
        self.validate()?;
        Ok(self.draw_storm(0, 1.0, rng))
    }

    /// The storms of one year (a Poisson count, then each storm's 7 draws): the same draws as
    /// that year of [`HazardModel::sample`] on the same stream position. Calls `each` per storm;
    /// allocation-free (the return-period table's loop). The reference climate always (a
    /// return period is a stationary notion): a climate scenario is not applied here.
    /// A replay gives its season's recorded storms and draws nothing.
    pub fn sample_year(&self, year: u32, rng: &mut impl Rng, mut each: impl FnMut(StormEvent)) {
        if let StormModel::Hurdat2Replay { .. } = &self.storms {
            return self.replay_year(year, each);
        }
        let count = poisson(self.rate_per_year, rng);
        for _ in 0..count {
            each(self.draw_storm(year, 1.0, rng));
        }
    }

    /// The recorded storms of service year `year` of a replay (season first + `year`),
    /// in the record's order; none for another model.
    fn replay_year(&self, year: u32, mut each: impl FnMut(StormEvent)) {
        let StormModel::Hurdat2Replay {
            site,
            tracks,
            seasons,
        } = &self.storms
        else {
            return;
        };
        let season = i64::from(seasons.0) + i64::from(year);
        if season > i64::from(seasons.1) {
            return;
        }
        for (i, s) in site.storms.iter().enumerate() {
            if i64::from(s.year) == season {
                each(replayed(site, tracks, i, year, &self.passage));
            }
        }
    }

    /// One storm with intensity factor `s` (7 draws, always in this order; module doc). A
    /// replay's storm drawn alone (`wind --event hurricane`) is one of its recorded storms,
    /// picked uniformly by the first draw, with its recorded parameters.
    fn draw_storm(&self, year: u32, s: f64, rng: &mut impl Rng) -> StormEvent {
        match &self.storms {
            StormModel::NoaaRates => self.draw_noaa(year, s, rng),
            StormModel::Hurdat2Site(site) => site.draw(year, s, &self.passage, rng),
            StormModel::Hurdat2Replay { site, tracks, .. } => {
                let u: f64 = rng.random();
                for _ in 0..6 {
                    let _: f64 = StandardNormal.sample(rng);
                }
                let n = site.storms.len();
                let i = ((u * n as f64) as usize).min(n - 1);
                replayed(site, tracks, i, year, &self.passage)
            }
        }
    }

    /// The category (1–5, 0 below band 1) of a landfall peak by the model's bands.
    fn band_category(&self, peak_mps: f64) -> usize {
        self.category_bands_mps
            .iter()
            .rposition(|&(lo, _)| peak_mps >= lo)
            .map_or(0, |i| i + 1)
    }

    /// One `noaa_rates` storm (7 draws, always in this order), its landfall peak times `s`.
    fn draw_noaa(&self, year: u32, s: f64, rng: &mut impl Rng) -> StormEvent {
        let u_cat: f64 = rng.random();
        let u_peak: f64 = rng.random();
        let e_vt: f64 = StandardNormal.sample(rng);
        let e_heading: f64 = StandardNormal.sample(rng);
        let u_d: f64 = rng.random();
        let e_rmax: f64 = StandardNormal.sample(rng);
        let e_b: f64 = StandardNormal.sample(rng);
        let mut category = 4;
        let mut acc = 0.0;
        for (i, s) in self.category_shares.iter().enumerate() {
            acc += s;
            if u_cat < acc {
                category = i;
                break;
            }
        }
        let (lo, hi) = self.category_bands_mps[category];
        let landfall_peak = s * (lo + (hi - lo) * u_peak);
        let category = if s == 1.0 {
            category + 1
        } else {
            self.band_category(landfall_peak)
        };
        let vt = self.translation_median_mps * (self.translation_sigma_ln * e_vt).exp();
        let peak = match self.decay {
            None => landfall_peak,
            Some(d) => d.site_peak_mps(landfall_peak, vt),
        };
        let heading = (self.heading_mean_deg + self.heading_sd_deg * e_heading).rem_euclid(360.0);
        let d = self.influence_radius_m * (2.0 * u_d - 1.0);
        let lat = self.passage.latitude_deg;
        // R_max depends on the gradient peak only through ½V_t (Phadke fraction at R_max = ½).
        let vg = self.passage.gradient_peak(peak, 1.0, vt);
        let rmax_m = 1e3 * willoughby_rmax_km(vg, lat) * (self.rmax_sigma_ln * e_rmax).exp();
        let (b0, b1) = self.holland_b_range;
        let b = (holland_b_powell(rmax_m / 1e3, lat) + self.holland_b_sigma * e_b).clamp(b0, b1);
        let dp = self.passage.pressure_deficit_for(peak, rmax_m, b, vt);
        StormEvent {
            year,
            category: category as u8,
            peak_wind_mps: peak,
            intensity_factor: s,
            storm: Storm {
                pressure_deficit_pa: dp,
                rmax_m,
                holland_b: b,
                translation_speed_mps: vt,
                heading_deg: heading,
                closest_approach_m: d,
                track: None,
            },
        }
    }
}

/// A Poisson(λ) count by inversion of the CDF with one uniform (λ here is ≲ 1 per year, so the
/// loop runs a few steps; exact for any λ, with a guard at 1000 terms).
fn poisson(lambda: f64, rng: &mut impl Rng) -> u32 {
    if lambda <= 0.0 {
        return 0;
    }
    let u: f64 = rng.random();
    let mut p = (-lambda).exp();
    let mut cdf = p;
    let mut k = 0u32;
    while u > cdf && k < 1000 {
        k += 1;
        p *= lambda / k as f64;
        cdf += p;
    }
    k
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::fields::hurricane::{Asymmetry, Inflow};
    use crate::random::{Purpose, stream};
    use statrs::distribution::{ChiSquared, ContinuousCDF};

    /// The occurrence-time stream of a stationary model (never drawn from).
    fn no_times() -> crate::random::StreamRng {
        stream(0, 0, Purpose::HurricaneHazard, 1)
    }

    pub(crate) fn model(rate: f64) -> HazardModel {
        HazardModel {
            storms: StormModel::NoaaRates,
            rate_per_year: rate,
            category_shares: NOAA_CATEGORY_SHARES,
            category_bands_mps: SAFFIR_SIMPSON_BANDS_MPS,
            rmax_sigma_ln: 0.3,
            holland_b_sigma: 0.2,
            holland_b_range: (0.8, 2.2),
            translation_median_mps: 6.0,
            translation_sigma_ln: 0.3,
            heading_mean_deg: 0.0,
            heading_sd_deg: 30.0,
            influence_radius_m: 130e3,
            decay: None,
            climate: None,
            passage: PassageModel {
                latitude_deg: 29.93,
                air_density: 1.15,
                surface_ratio: 0.9,
                ten_minute_factor: 0.93,
                z0_m: 0.003,
                deck_height_m: 50.0,
                bridge_axis_deg: 60.0,
                inflow: Inflow::Phadke2003,
                asymmetry: Asymmetry::Phadke2003,
                boundary_layer: crate::fields::boundary_layer::BoundaryLayer::NONE,
            },
        }
    }

    /// Reference: Blake et al. (2005) / METHOD.md §6: 49 Louisiana hurricanes in 154 years,
    /// R_infl = 130 km over a 639 km coast → 0.318 · 0.4069 = 0.1295 per year.
    #[test]
    fn site_rate_from_noaa_landfalls() {
        let r = site_rate_from_landfalls(49.0, 154.0, 130.0, 639.0);
        assert!((r - 0.129_46).abs() < 1e-4, "{r}");
    }

    /// Reference: the Poisson law of annual counts and the NOAA category shares.
    /// Setup: 2000 realisations × 100 years at λ = 0.13/y (200 000 years, ~26 000 storms).
    /// Counts per year binned 0, 1, 2, ≥3: Pearson χ² with 3 degrees of freedom must stay below
    /// its 0.999 quantile (16.27); categories: χ² with 4 d.o.f. below 18.47. The mean rate is
    /// within 5 s.e. (s.e. = √(λ/years)). Every peak lies in its category's band.
    #[test]
    fn hazard_counts_poisson_and_category_shares_chi_square() {
        let m = model(0.13);
        let mut year_counts = [0f64; 4];
        let mut cats = [0f64; 5];
        let mut storms_total = 0usize;
        let realisations = 2000;
        for r in 0..realisations {
            let mut rng = stream(2014, r, Purpose::HurricaneHazard, 0);
            let storms = m.sample(100, &mut rng, &mut no_times()).unwrap();
            let mut per_year = [0usize; 100];
            for s in &storms {
                per_year[s.year as usize] += 1;
                cats[s.category as usize - 1] += 1.0;
                let (lo, hi) = SAFFIR_SIMPSON_BANDS_MPS[s.category as usize - 1];
                assert!(s.peak_wind_mps >= lo && s.peak_wind_mps < hi);
                assert!(s.storm.rmax_m > 5e3 && s.storm.rmax_m < 300e3);
                // Δp is largest for the top of category 5, the lowest B and the largest R_max
                // (Coriolis term), with no translation credit.
                let dp_max = m.passage.pressure_deficit_for(85.0, 300e3, 0.8, 0.0);
                assert!(s.storm.pressure_deficit_pa > 0.0 && s.storm.pressure_deficit_pa <= dp_max);
            }
            for c in per_year {
                year_counts[c.min(3)] += 1.0;
            }
            storms_total += storms.len();
        }
        let years = realisations as f64 * 100.0;
        let lambda: f64 = 0.13;
        let p0 = (-lambda).exp();
        let pmf = [p0, p0 * lambda, p0 * lambda * lambda / 2.0];
        let expected = [
            pmf[0] * years,
            pmf[1] * years,
            pmf[2] * years,
            (1.0 - pmf.iter().sum::<f64>()) * years,
        ];
        let chi2: f64 = year_counts
            .iter()
            .zip(&expected)
            .map(|(o, e)| (o - e).powi(2) / e)
            .sum();
        let crit3 = ChiSquared::new(3.0).unwrap().inverse_cdf(0.999);
        assert!(
            chi2 < crit3,
            "counts χ² = {chi2} (critical {crit3}); {year_counts:?} vs {expected:?}"
        );
        let rate = storms_total as f64 / years;
        assert!(
            (rate - lambda).abs() < 5.0 * (lambda / years).sqrt(),
            "rate {rate}"
        );
        let n = storms_total as f64;
        let chi2c: f64 = cats
            .iter()
            .zip(&NOAA_CATEGORY_SHARES)
            .map(|(o, p)| (o - p * n).powi(2) / (p * n))
            .sum();
        let crit4 = ChiSquared::new(4.0).unwrap().inverse_cdf(0.999);
        assert!(
            chi2c < crit4,
            "categories χ² = {chi2c} (critical {crit4}); {cats:?}"
        );
    }

    /// Reference: the storm's Holland peak reproduces the drawn category: the passage model's
    /// peak surface wind at R_max on the right side equals the sampled peak (Holland 1980 +
    /// Phadke 2003; 1e-9 relative).
    #[test]
    fn sampled_storm_reproduces_its_peak_wind() {
        let m = model(1.0);
        let mut rng = stream(1, 0, Purpose::HurricaneHazard, 0);
        let storms = m.sample(20, &mut rng, &mut no_times()).unwrap();
        assert!(!storms.is_empty());
        for s in storms {
            let p = &m.passage;
            let f = crate::fields::hurricane::coriolis(p.latitude_deg);
            let vg = crate::fields::hurricane::holland_gradient_wind(
                s.storm.rmax_m,
                s.storm.rmax_m,
                s.storm.holland_b,
                s.storm.pressure_deficit_pa,
                p.air_density,
                f,
            );
            let peak = p.surface_ratio * vg + 0.5 * s.storm.translation_speed_mps;
            assert!(
                (peak / s.peak_wind_mps - 1.0).abs() < 1e-9,
                "{peak} vs {}",
                s.peak_wind_mps
            );
        }
    }

    /// Reference: Kaplan & DeMaria (1995) eq. 2 with their constants (V_b = 26.7 kt, R = 0.9,
    /// α = 0.095/h), closed-form values (the paper's own worked example was not at hand): a
    /// 100-kt landfall is 90 kt at t = 0 (the coastal reduction R), 26.7 + 63.3 e^{−1.14} =
    /// 46.944 kt after 12 h, and its excess over V_b halves every ln 2/α = 7.296 h; a storm far
    /// inland tends to V_b. Applied to the sampler: with the site 40 km inland a storm moving at
    /// V_t reaches it after 40 km/V_t, and the sampled storm carries the decayed peak
    /// (reproduced by its Holland field to 1e-9) and its landfall category.
    #[test]
    fn kaplan_demaria_1995_decay_closed_form() {
        assert!((kaplan_demaria_wind_kt(100.0, 0.0) - 90.0).abs() < 1e-12);
        assert!((kaplan_demaria_wind_kt(100.0, 12.0) - 46.944).abs() < 1e-3);
        let half = 2f64.ln() / 0.095;
        assert!((half - 7.296).abs() < 1e-3);
        let excess = |t: f64| kaplan_demaria_wind_kt(100.0, t) - 26.7;
        assert!((excess(5.0 + half) / excess(5.0) - 0.5).abs() < 1e-12);
        assert!((kaplan_demaria_wind_kt(100.0, 500.0) - 26.7).abs() < 1e-9);
        let mut m = model(1.0);
        m.decay = Some(LandDecay {
            landfall_distance_m: 40e3,
        });
        let mut rng = stream(1, 0, Purpose::HurricaneHazard, 0);
        let kt = crate::sampler::site_hazard::KT_MPS;
        for s in m.sample(20, &mut rng, &mut no_times()).unwrap() {
            let (lo, hi) = SAFFIR_SIMPSON_BANDS_MPS[s.category as usize - 1];
            let hours = 40e3 / s.storm.translation_speed_mps / 3600.0;
            // The landfall peak lies in its band, so the site peak lies in the band's image.
            let (dlo, dhi) = (
                kt * kaplan_demaria_wind_kt(lo / kt, hours),
                kt * kaplan_demaria_wind_kt(hi / kt, hours),
            );
            assert!(s.peak_wind_mps >= dlo - 1e-9 && s.peak_wind_mps <= dhi + 1e-9);
            let f = crate::fields::hurricane::coriolis(m.passage.latitude_deg);
            let vg = crate::fields::hurricane::holland_gradient_wind(
                s.storm.rmax_m,
                s.storm.rmax_m,
                s.storm.holland_b,
                s.storm.pressure_deficit_pa,
                m.passage.air_density,
                f,
            );
            let peak = m.passage.surface_ratio * vg + 0.5 * s.storm.translation_speed_mps;
            assert!((peak / s.peak_wind_mps - 1.0).abs() < 1e-9);
        }
    }

    /// The peak of a storm's Holland (1980) + Phadke (2003) field at R_max, right side.
    pub(crate) fn holland_peak(p: &PassageModel, s: &Storm) -> f64 {
        let f = crate::fields::hurricane::coriolis(p.latitude_deg);
        let vg = crate::fields::hurricane::holland_gradient_wind(
            s.rmax_m,
            s.rmax_m,
            s.holland_b,
            s.pressure_deficit_pa,
            p.air_density,
            f,
        );
        p.surface_ratio * vg + 0.5 * s.translation_speed_mps
    }

    fn trend(a: f64, b: f64) -> ClimateTrend {
        ClimateTrend {
            rate_change_per_century: a,
            intensity_change_per_century: b,
        }
    }

    /// Reference: the non-homogeneous Poisson process of intensity λ(t) = λ₀(1 + a t/100)
    /// (Lewis & Shedler 1979): the count over [t₀, t₁] is Poisson with mean
    /// λ₀[(t₁ − t₀) + a(t₁² − t₀²)/200], and the mean occurrence time of the life's storms is
    /// ∫tλ/∫λ = (L²/2 + aL³/300)/(L + aL²/200).
    /// Setup: λ₀ = 0.13/y, a = −0.3 per century, L = 100 y, 4000 realisations (≈ 44,000 storms).
    /// Closed forms: 11.05 storms per life, 6.0125 in years 0–50 and 5.0375 in years 50–100;
    /// mean time 48.94 y (stationary: 50). Criteria: each mean count within 4 s.e. of its closed
    /// form (s.e. = √(mean/4000), the Poisson variance over the realisations: 0.053, 0.039,
    /// 0.035); the mean time within 4 s.e. (s.e. = L/√12/√n for a near-uniform time, 0.14 y).
    /// The two halves differ by 0.975 storms, 18 s.e.: a stationary sampler fails.
    #[test]
    fn climate_counts_follow_the_integrated_rate() {
        let mut m = model(0.13);
        m.climate = Some(trend(-0.3, 0.0));
        let n = 4000u64;
        let (mut total, mut first, mut time_sum) = (0f64, 0f64, 0f64);
        for r in 0..n {
            let mut rng = stream(7, r, Purpose::HurricaneHazard, 0);
            let mut times = stream(7, r, Purpose::HurricaneHazard, 1);
            let c = m.climate.unwrap();
            let mut replay = times.clone();
            for e in m.sample(100, &mut rng, &mut times).unwrap() {
                total += 1.0;
                if e.year < 50 {
                    first += 1.0;
                }
                time_sum += c.occurrence_time_y(e.year, replay.random());
            }
        }
        let lambda = 0.13;
        let count = |t0: f64, t1: f64| lambda * ((t1 - t0) - 0.3 * (t1 * t1 - t0 * t0) / 200.0);
        let nf = n as f64;
        for (got, want) in [
            (total / nf, count(0.0, 100.0)),
            (first / nf, count(0.0, 50.0)),
            ((total - first) / nf, count(50.0, 100.0)),
        ] {
            let se = (want / nf).sqrt();
            assert!((got - want).abs() < 4.0 * se, "{got} vs {want} (s.e. {se})");
        }
        assert!((count(0.0, 100.0) - 11.05).abs() < 1e-12);
        let l: f64 = 100.0;
        let mean_t = (l * l / 2.0 - 0.3 * l.powi(3) / 300.0) / (l - 0.3 * l * l / 200.0);
        let got = time_sum / total;
        let se = l / 12f64.sqrt() / total.sqrt();
        assert!((got - mean_t).abs() < 4.0 * se, "{got} vs {mean_t}");
    }

    /// Reference: common random numbers (module doc). A flat trend (a = b = 0) gives the
    /// stationary model's storms exactly, for both the NOAA and (in `hurdat2_site`'s tests)
    /// the record's model; the stationary model never draws from the time stream.
    #[test]
    fn flat_climate_gives_the_stationary_storms() {
        let mut m = model(0.5);
        let stationary = m.sample(
            100,
            &mut stream(3, 1, Purpose::HurricaneHazard, 0),
            &mut no_times(),
        );
        m.climate = Some(trend(0.0, 0.0));
        let flat = m.sample(
            100,
            &mut stream(3, 1, Purpose::HurricaneHazard, 0),
            &mut no_times(),
        );
        assert_eq!(stationary.unwrap(), flat.unwrap());
        m.climate = None;
        let mut times = no_times();
        let before = times.clone();
        m.sample(
            100,
            &mut stream(3, 1, Purpose::HurricaneHazard, 0),
            &mut times,
        )
        .unwrap();
        assert_eq!(times, before);
    }

    /// Reference: the intensity factor s(t) = 1 + b t/100 at each storm's occurrence time
    /// (replayed from the time stream). Setup: `noaa_rates` without decay, a = 0 (the counts
    /// and the 7 draws of every storm are the stationary model's), b = +0.3 per century, 100
    /// years at λ = 0.5. Each storm's peak is exactly s times its stationary twin's (1e-12
    /// relative, one product), its heading, V_t and approach are the twin's, its factor lies in
    /// [s(y), s(y + 1)], its category is the band of the scaled peak, and its Holland field
    /// carries the scaled peak (1e-9, as the stationary test).
    #[test]
    fn climate_intensity_scales_each_noaa_storm_exactly() {
        let mut m = model(0.5);
        let base = m
            .sample(
                100,
                &mut stream(5, 2, Purpose::HurricaneHazard, 0),
                &mut no_times(),
            )
            .unwrap();
        let c = trend(0.0, 0.3);
        m.climate = Some(c);
        let mut times = stream(5, 2, Purpose::HurricaneHazard, 1);
        let mut replay = times.clone();
        let scaled = m
            .sample(
                100,
                &mut stream(5, 2, Purpose::HurricaneHazard, 0),
                &mut times,
            )
            .unwrap();
        assert_eq!(base.len(), scaled.len());
        assert!(base.len() > 30, "{}", base.len());
        for (b, e) in base.iter().zip(&scaled) {
            let t = c.occurrence_time_y(e.year, replay.random());
            let s = c.intensity_factor(t);
            assert_eq!(e.intensity_factor, s);
            assert!(s >= c.intensity_factor(f64::from(e.year)));
            assert!(s <= c.intensity_factor(f64::from(e.year) + 1.0));
            assert!((e.peak_wind_mps / (s * b.peak_wind_mps) - 1.0).abs() < 1e-12);
            assert_eq!(e.storm.heading_deg, b.storm.heading_deg);
            assert_eq!(e.storm.translation_speed_mps, b.storm.translation_speed_mps);
            assert_eq!(e.storm.closest_approach_m, b.storm.closest_approach_m);
            let band = SAFFIR_SIMPSON_BANDS_MPS
                .iter()
                .rposition(|&(lo, _)| e.peak_wind_mps >= lo)
                .unwrap()
                + 1;
            assert_eq!(e.category as usize, band);
            let peak = holland_peak(&m.passage, &e.storm);
            assert!((peak / e.peak_wind_mps - 1.0).abs() < 1e-9);
        }
        assert!(scaled.last().unwrap().intensity_factor > 1.2);
    }

    /// Bad input: a negative rate, shares that do not sum to 1.
    #[test]
    fn bad_hazard_models_are_rejected() {
        let mut rng = stream(1, 0, Purpose::HurricaneHazard, 0);
        assert!(model(-0.1).sample(10, &mut rng, &mut no_times()).is_err());
        let mut m = model(0.1);
        m.category_shares[0] = 0.5;
        assert!(m.sample(10, &mut rng, &mut no_times()).is_err());
        // A trend whose rate turns negative, or whose intensity factor reaches 0, within the
        // life (the study refuses both, naming the key; the library too).
        let mut m = model(0.1);
        m.climate = Some(trend(-0.5, 0.0));
        assert!(m.sample(100, &mut rng, &mut no_times()).is_ok());
        assert!(m.sample(201, &mut rng, &mut no_times()).is_err());
        m.climate = Some(trend(0.0, -0.5));
        assert!(m.sample(200, &mut rng, &mut no_times()).is_err());
    }
}
