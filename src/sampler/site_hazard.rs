//! Site statistics of the historical hurricane record by the circular-subregion method (Vickery,
//! Skerlj & Twisdale 2000, J. Struct. Eng. 126(10), 1222–1237: the site-specific statistics of
//! central pressure deficit, translation speed, heading and approach distance of the storms that
//! pass within a circle around the site).
//!
//! * Track: the HURDAT2 fixes ([`super::hurdat2`]) linearly interpolated in time, latitude and
//!   longitude between consecutive fixes (*assumed*, the usual reading of a best track). Each
//!   segment is sampled at steps of at most 1 h and the nearest sample refined by golden-section
//!   search on the bracketing steps, so the closest approach is found to well under 1 m.
//! * Distance: great-circle distance by the haversine formula (Sinnott 1984, "Virtues of the
//!   Haversine", Sky & Telescope 68(2), 159) on a sphere of radius R = 6371 km (the IUGG mean
//!   Earth radius R₁ = 6371.0 km, Moritz 2000, "Geodetic Reference System 1980", J. Geodesy 74).
//! * Heading: initial great-circle bearing, clockwise from north, from the earlier to the later
//!   of the fixes bracketing the closest approach, widened to span at least 6 h (landfall and
//!   intensity fixes between synoptic times are minutes apart and positions are rounded to 0.1°,
//!   11 km). Translation speed: their great-circle distance over the time between them.
//! * Side: the site is on the right of the track when its bearing from the storm centre at closest
//!   approach lies clockwise of the heading (0 < β − θ < 180°), on the left otherwise.
//! * Central pressure, maximum wind and R_max: linear in time between the bracketing fixes where
//!   both give a value, else missing; the status is the nearer fix's. Pressure deficit
//!   Δp = p_ambient − p_c with p_ambient = 1013 hPa ([`AMBIENT_PRESSURE_HPA`], Vickery et al. 2000).
//! * Hurricane at closest approach: interpolated maximum wind ≥ 64 kt (Saffir–Simpson category ≥ 1,
//!   [`saffir_simpson_category`]), whatever the status, so the category and the hurricane count
//!   agree.
//! * Annual rate λ = n / N_years over whole seasons, with the exact (Garwood 1936, Biometrika 28,
//!   437–442) Poisson interval [`poisson_rate`].

use super::hurdat2::{NMI_M, Status, Storm};
use statrs::distribution::{ChiSquared, ContinuousCDF};

/// Mean Earth radius (m), IUGG R₁ (Moritz 2000).
pub const EARTH_RADIUS_M: f64 = 6_371_000.0;

/// Ambient (far-field) pressure (hPa) of the pressure deficit, Vickery et al. (2000).
pub const AMBIENT_PRESSURE_HPA: f64 = 1013.0;

/// Default radius of the circular subregion (km), issue #17 after Vickery et al. (2000).
pub const DEFAULT_RADIUS_KM: f64 = 250.0;

/// Default seasons of the rate: 1900–2025. Before about 1900 the record misses storms that never
/// reached a populated coast or a ship track (Landsea 2004, "The Atlantic hurricane database
/// re-analysis project", in *Hurricanes and Typhoons: Past, Present and Future*, Columbia Univ.
/// Press, 177–221; Landsea & Franklin 2013).
pub const DEFAULT_PERIOD: (i32, i32) = (1900, 2025);

/// Smallest time span (h) of the fixes that give the heading and translation speed.
pub const MOTION_SPAN_H: f64 = 6.0;

/// 1 kt in m/s (1852 m per 3600 s, exact).
pub const KT_MPS: f64 = NMI_M / 3600.0;

/// Great-circle distance (m) between two points (degrees) by the haversine formula (Sinnott 1984)
/// on the sphere of radius [`EARTH_RADIUS_M`].
pub fn haversine_m(lat1_deg: f64, lon1_deg: f64, lat2_deg: f64, lon2_deg: f64) -> f64 {
    let (p1, p2) = (lat1_deg.to_radians(), lat2_deg.to_radians());
    let dp = p2 - p1;
    let dl = (lon2_deg - lon1_deg).to_radians();
    let h = (dp / 2.0).sin().powi(2) + p1.cos() * p2.cos() * (dl / 2.0).sin().powi(2);
    2.0 * EARTH_RADIUS_M * h.sqrt().min(1.0).asin()
}

/// Initial bearing (degrees clockwise from north, in [0, 360)) of the great circle from point 1
/// to point 2: θ = atan2(sin Δλ cos φ₂, cos φ₁ sin φ₂ − sin φ₁ cos φ₂ cos Δλ) (the forward
/// azimuth of spherical trigonometry, e.g. Williams, "Aviation Formulary", course between points).
pub fn initial_bearing_deg(lat1_deg: f64, lon1_deg: f64, lat2_deg: f64, lon2_deg: f64) -> f64 {
    let (p1, p2) = (lat1_deg.to_radians(), lat2_deg.to_radians());
    let dl = (lon2_deg - lon1_deg).to_radians();
    let y = dl.sin() * p2.cos();
    let x = p1.cos() * p2.sin() - p1.sin() * p2.cos() * dl.cos();
    y.atan2(x).to_degrees().rem_euclid(360.0)
}

/// Saffir–Simpson category of a 1-min 10 m maximum wind (kt): 0 below 64 kt, then 64–82 → 1,
/// 83–95 → 2, 96–112 → 3, 113–136 → 4, ≥ 137 → 5 (NHC, "The Saffir–Simpson Hurricane Wind
/// Scale", Schott et al. 2012). Interpolated winds fall in the band whose lower edge they reach.
pub fn saffir_simpson_category(max_wind_kt: f64) -> u8 {
    match max_wind_kt {
        v if v >= 137.0 => 5,
        v if v >= 113.0 => 4,
        v if v >= 96.0 => 3,
        v if v >= 83.0 => 2,
        v if v >= 64.0 => 1,
        _ => 0,
    }
}

/// Which side of the track the site is on, looking along the storm's heading.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Side {
    /// The site is left of the track (the weaker side of a northern-hemisphere storm).
    Left,
    /// The site is right of the track.
    Right,
}

impl Side {
    pub fn name(self) -> &'static str {
        match self {
            Self::Left => "left",
            Self::Right => "right",
        }
    }
}

/// A storm's closest approach to the site.
#[derive(Debug, Clone, PartialEq)]
pub struct Passage {
    pub storm_id: String,
    pub name: String,
    pub year: i32,
    /// Great-circle distance from the site to the storm centre (m).
    pub distance_m: f64,
    /// Time of closest approach (s since 1970-01-01T00:00Z, rounded to the second).
    pub time_s: i64,
    /// Storm centre at closest approach (degrees; west negative).
    pub lat_deg: f64,
    pub lon_deg: f64,
    /// Status of the fix nearer in time.
    pub status: Status,
    pub side: Option<Side>,
    pub central_pressure_mb: Option<f64>,
    pub pressure_deficit_hpa: Option<f64>,
    pub max_wind_kt: Option<f64>,
    pub translation_mps: Option<f64>,
    /// Heading (degrees clockwise from north, direction of motion).
    pub heading_deg: Option<f64>,
    /// Radius of maximum wind (m) where the record gives it.
    pub rmax_m: Option<f64>,
    /// Saffir–Simpson category (0 below hurricane strength) where the wind is known.
    pub category: Option<u8>,
}

impl Passage {
    /// Interpolated maximum wind ≥ 64 kt at closest approach (module doc).
    pub fn is_hurricane(&self) -> bool {
        self.category.is_some_and(|c| c >= 1)
    }
}

/// Linear interpolation where both ends are known.
fn lerp(a: Option<f64>, b: Option<f64>, s: f64) -> Option<f64> {
    Some(a? + s * (b? - a?))
}

/// Longitude difference wrapped to (−180°, 180°].
fn wrap_deg(d: f64) -> f64 {
    let w = d.rem_euclid(360.0);
    if w > 180.0 { w - 360.0 } else { w }
}

/// The closest approach of `storm` to the site (`None` for a storm without fixes).
pub fn closest_approach(
    storm: &Storm,
    site_lat_deg: f64,
    site_lon_deg: f64,
    ambient_hpa: f64,
) -> Option<Passage> {
    let r = &storm.records;
    let first = r.first()?;
    let dist = |lat: f64, lon: f64| haversine_m(site_lat_deg, site_lon_deg, lat, lon);
    // Best (distance, segment index, s in [0, 1]); a single fix is segment 0 at s = 0.
    let mut best = (dist(first.lat_deg, first.lon_deg), 0usize, 0.0);
    for (i, w) in r.windows(2).enumerate() {
        let (a, b) = (&w[0], &w[1]);
        let dlon = wrap_deg(b.lon_deg - a.lon_deg);
        let at = |s: f64| {
            dist(
                a.lat_deg + s * (b.lat_deg - a.lat_deg),
                a.lon_deg + s * dlon,
            )
        };
        let hours = (b.time.epoch_s() - a.time.epoch_s()) as f64 / 3600.0;
        let steps = hours.ceil().max(1.0) as usize;
        let (mut j_min, mut d_min) = (0, at(0.0));
        for j in 1..=steps {
            let d = at(j as f64 / steps as f64);
            if d < d_min {
                (j_min, d_min) = (j, d);
            }
        }
        let lo = j_min.saturating_sub(1) as f64 / steps as f64;
        let hi = (j_min + 1).min(steps) as f64 / steps as f64;
        let (s, d) = golden_min(&at, lo, hi);
        let (s, d) = if d < d_min {
            (s, d)
        } else {
            (j_min as f64 / steps as f64, d_min)
        };
        if d < best.0 {
            best = (d, i, s);
        }
    }
    let (distance_m, i, s) = best;
    let a = &r[i];
    let b = r.get(i + 1).unwrap_or(a);
    let lat_deg = a.lat_deg + s * (b.lat_deg - a.lat_deg);
    let lon_deg = wrap_deg(a.lon_deg + s * wrap_deg(b.lon_deg - a.lon_deg));
    let (ta, tb) = (a.time.epoch_s(), b.time.epoch_s());
    let time_s = ta + (s * (tb - ta) as f64).round() as i64;
    let central_pressure_mb = lerp(a.min_pressure_mb, b.min_pressure_mb, s);
    let max_wind_kt = lerp(a.max_wind_kt, b.max_wind_kt, s);
    let rmax_m = lerp(a.rmax_nmi, b.rmax_nmi, s).map(|n| n * NMI_M);
    let status = if s < 0.5 { a.status } else { b.status };
    // Motion from the bracketing fixes widened to span MOTION_SPAN_H (module doc).
    let (mut ia, mut ib) = (i, (i + 1).min(r.len() - 1));
    let t = time_s as f64;
    while ((r[ib].time.epoch_s() - r[ia].time.epoch_s()) as f64) < MOTION_SPAN_H * 3600.0 {
        let can_a = ia > 0;
        let can_b = ib + 1 < r.len();
        let before = t - r[ia].time.epoch_s() as f64;
        let after = r[ib].time.epoch_s() as f64 - t;
        match (can_a, can_b) {
            (false, false) => break,
            (true, false) => ia -= 1,
            (false, true) => ib += 1,
            (true, true) if before <= after => ia -= 1,
            (true, true) => ib += 1,
        }
    }
    let (fa, fb) = (&r[ia], &r[ib]);
    let span_s = (fb.time.epoch_s() - fa.time.epoch_s()) as f64;
    let (translation_mps, heading_deg) = if ia == ib || span_s <= 0.0 {
        (None, None)
    } else {
        (
            Some(haversine_m(fa.lat_deg, fa.lon_deg, fb.lat_deg, fb.lon_deg) / span_s),
            Some(initial_bearing_deg(
                fa.lat_deg, fa.lon_deg, fb.lat_deg, fb.lon_deg,
            )),
        )
    };
    let side = heading_deg.filter(|_| distance_m > 1.0).map(|h| {
        let to_site = initial_bearing_deg(lat_deg, lon_deg, site_lat_deg, site_lon_deg);
        if wrap_deg(to_site - h) > 0.0 {
            Side::Right
        } else {
            Side::Left
        }
    });
    Some(Passage {
        storm_id: storm.id.clone(),
        name: storm.name.clone(),
        year: storm.year,
        distance_m,
        time_s,
        lat_deg,
        lon_deg,
        status,
        side,
        central_pressure_mb,
        pressure_deficit_hpa: central_pressure_mb.map(|p| ambient_hpa - p),
        max_wind_kt,
        translation_mps,
        heading_deg,
        rmax_m,
        category: max_wind_kt.map(saffir_simpson_category),
    })
}

/// Minimum of a unimodal `f` on [lo, hi] by golden-section search (Kiefer 1953), to 1e-9 of
/// the interval; returns (argument, value).
fn golden_min(f: &impl Fn(f64) -> f64, mut lo: f64, mut hi: f64) -> (f64, f64) {
    let g = (5f64.sqrt() - 1.0) / 2.0;
    let mut x1 = hi - g * (hi - lo);
    let mut x2 = lo + g * (hi - lo);
    let (mut f1, mut f2) = (f(x1), f(x2));
    for _ in 0..45 {
        if f1 <= f2 {
            hi = x2;
            (x2, f2) = (x1, f1);
            x1 = hi - g * (hi - lo);
            f1 = f(x1);
        } else {
            lo = x1;
            (x1, f1) = (x2, f2);
            x2 = lo + g * (hi - lo);
            f2 = f(x2);
        }
    }
    if f1 <= f2 { (x1, f1) } else { (x2, f2) }
}

/// Closest approaches of the storms of seasons `first..=last` that pass within `radius_m` of the
/// site, in time order.
pub fn passages_within(
    storms: &[Storm],
    site_lat_deg: f64,
    site_lon_deg: f64,
    (first, last): (i32, i32),
    radius_m: f64,
    ambient_hpa: f64,
) -> Vec<Passage> {
    let mut out: Vec<Passage> = storms
        .iter()
        .filter(|s| (first..=last).contains(&s.year))
        .filter_map(|s| closest_approach(s, site_lat_deg, site_lon_deg, ambient_hpa))
        .filter(|p| p.distance_m <= radius_m)
        .collect();
    out.sort_by_key(|p| p.time_s);
    out
}

/// An annual rate with its exact two-sided Poisson confidence interval.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PoissonRate {
    pub count: u64,
    pub years: f64,
    /// λ = count / years (1/y).
    pub rate_per_year: f64,
    pub lower_per_year: f64,
    pub upper_per_year: f64,
    pub confidence: f64,
}

/// λ = n/T with the exact interval of Garwood (1936): lower = χ²_{α/2}(2n)/(2T) (0 for n = 0),
/// upper = χ²_{1−α/2}(2n + 2)/(2T), α = 1 − confidence. `years` > 0 and confidence in (0, 1)
/// are the caller's to check (the study resolves them).
pub fn poisson_rate(count: u64, years: f64, confidence: f64) -> PoissonRate {
    let alpha = 1.0 - confidence;
    let n = count as f64;
    let quantile = |dof: f64, p: f64| ChiSquared::new(dof).map_or(f64::NAN, |c| c.inverse_cdf(p));
    let lower = if count == 0 {
        0.0
    } else {
        quantile(2.0 * n, alpha / 2.0) / 2.0
    };
    let upper = quantile(2.0 * n + 2.0, 1.0 - alpha / 2.0) / 2.0;
    PoissonRate {
        count,
        years,
        rate_per_year: n / years,
        lower_per_year: lower / years,
        upper_per_year: upper / years,
        confidence,
    }
}

#[cfg(test)]
mod tests {
    //! Closed forms on the sphere (meridian arcs, distance to a meridian, its foot), Garwood's
    //! interval against its closed form for n = 0, 1 and a published table value, and the
    //! Luling counts of the shipped record against an independent script.
    use super::*;
    use crate::sampler::hurdat2::{DateTime, Record, shipped};

    const R_KM: f64 = EARTH_RADIUS_M / 1e3;

    fn fix(hours: i64, lat: f64, lon: f64, wind: f64, p: f64) -> Record {
        let t0 = DateTime {
            year: 2000,
            month: 9,
            day: 1,
            hour: 0,
            minute: 0,
        };
        Record {
            time: DateTime::from_epoch_s(t0.epoch_s() + hours * 3600),
            identifier: None,
            status: Status::Hurricane,
            lat_deg: lat,
            lon_deg: lon,
            max_wind_kt: Some(wind),
            min_pressure_mb: Some(p),
            radii_34_nmi: [None; 4],
            radii_50_nmi: [None; 4],
            radii_64_nmi: [None; 4],
            rmax_nmi: None,
        }
    }

    /// A storm moving due north along `lon` at 1° of latitude per 6 h from 20° N.
    fn northbound(lon: f64) -> Storm {
        Storm {
            id: "AL012000".into(),
            name: "TEST".into(),
            year: 2000,
            records: (0..16)
                .map(|k| {
                    fix(
                        6 * k,
                        20.0 + k as f64,
                        lon,
                        80.0 + 2.0 * k as f64,
                        990.0 - k as f64,
                    )
                })
                .collect(),
        }
    }

    // Haversine against closed forms: a meridian degree is R·π/180 = 111.195 km, a quarter of
    // the equator R·π/2; New Orleans (29.9511 N, 90.0715 W) – Miami (25.7617 N, 80.1918 W)
    // against the spherical law of cosines (independent formula; same sphere), 1,076.6 km.
    #[test]
    fn haversine_closed_forms_and_new_orleans_miami() {
        let deg = haversine_m(29.0, -90.0, 30.0, -90.0) / 1e3;
        assert!((deg - R_KM * std::f64::consts::PI / 180.0).abs() < 1e-9);
        let quarter = haversine_m(0.0, 0.0, 0.0, 90.0) / 1e3;
        assert!((quarter - R_KM * std::f64::consts::FRAC_PI_2).abs() < 1e-9);
        let (a, b) = ((29.9511f64, -90.0715f64), (25.7617f64, -80.1918f64));
        let cosines = R_KM
            * (a.0.to_radians().sin() * b.0.to_radians().sin()
                + a.0.to_radians().cos() * b.0.to_radians().cos() * (b.1 - a.1).to_radians().cos())
            .acos();
        let d = haversine_m(a.0, a.1, b.0, b.1) / 1e3;
        assert!((d - cosines).abs() < 1e-6, "{d} vs {cosines}");
        assert!((d - 1076.6).abs() < 0.1, "{d}");
        // Bearings: due north, due east on the equator, and New Orleans → Miami ESE.
        assert!(initial_bearing_deg(29.0, -90.0, 30.0, -90.0).abs() < 1e-9);
        assert!((initial_bearing_deg(0.0, 0.0, 0.0, 10.0) - 90.0).abs() < 1e-9);
        let nm = initial_bearing_deg(a.0, a.1, b.0, b.1);
        assert!((100.0..120.0).contains(&nm), "{nm}");
    }

    // A northbound track along 90° W and a site 1° of longitude east at 29° N: the distance to
    // a meridian is R·asin(cos φ sin Δλ) and its foot is at tan φ_f = tan φ / cos Δλ (right
    // spherical triangle). Interpolation along a meridian is a great circle, so the closest
    // approach must match to the golden-section precision; the site is on the right. Motion:
    // 1° of latitude in 6 h = 111.195 km / 21,600 s = 5.148 m/s, heading 0°.
    #[test]
    fn closest_approach_of_a_meridian_track_is_the_perpendicular() {
        let (phi, dlam) = (29.0f64.to_radians(), 1.0f64.to_radians());
        let exact_km = R_KM * (phi.cos() * dlam.sin()).asin();
        let foot_deg = (phi.tan() / dlam.cos()).atan().to_degrees();
        let p = closest_approach(&northbound(-90.0), 29.0, -89.0, 1013.0).unwrap();
        assert!(
            (p.distance_m / 1e3 - exact_km).abs() < 1e-6,
            "{} vs {exact_km}",
            p.distance_m
        );
        assert!((p.lat_deg - foot_deg).abs() < 1e-6);
        assert_eq!(p.side, Some(Side::Right));
        let speed = R_KM * 1e3 * std::f64::consts::PI / 180.0 / 21_600.0;
        assert!((p.translation_mps.unwrap() - speed).abs() < 1e-9);
        assert!(p.heading_deg.unwrap().abs() < 1e-9);
        // Time, pressure and wind at the foot, linear in time from 20° N at t = 0.
        let k = foot_deg - 20.0;
        let t0 = northbound(-90.0).records[0].time.epoch_s();
        assert!(((p.time_s - t0) as f64 - k * 21_600.0).abs() <= 0.5);
        assert!((p.central_pressure_mb.unwrap() - (990.0 - k)).abs() < 1e-5);
        assert!((p.pressure_deficit_hpa.unwrap() - (23.0 + k)).abs() < 1e-5);
        assert!((p.max_wind_kt.unwrap() - (80.0 + 2.0 * k)).abs() < 1e-5);
        assert_eq!(p.category, Some(3)); // 80 + 2·9.004 = 98.0 kt: 96–112 kt
    }

    // The same track with the site west of it is on the left; a southbound track flips both.
    #[test]
    fn side_follows_the_heading() {
        let west = closest_approach(&northbound(-90.0), 29.0, -91.0, 1013.0).unwrap();
        assert_eq!(west.side, Some(Side::Left));
        let mut south = northbound(-90.0);
        for (k, r) in south.records.iter_mut().enumerate() {
            r.lat_deg = 35.0 - k as f64;
        }
        let east = closest_approach(&south, 29.0, -89.0, 1013.0).unwrap();
        assert!((east.heading_deg.unwrap() - 180.0).abs() < 1e-9);
        assert_eq!(east.side, Some(Side::Left));
    }

    // NHC scale edges in kt.
    #[test]
    fn saffir_simpson_nhc_edges() {
        let cases = [
            (63.9, 0),
            (64.0, 1),
            (82.0, 1),
            (83.0, 2),
            (95.0, 2),
            (96.0, 3),
        ];
        for (v, c) in cases
            .into_iter()
            .chain([(112.0, 3), (113.0, 4), (136.0, 4), (137.0, 5)])
        {
            assert_eq!(saffir_simpson_category(v), c, "{v}");
        }
    }

    // Garwood's interval in closed form for n = 0 (upper −ln(α/2)) and n = 1 (lower −ln(1−α/2)),
    // the table value for n = 10 at 95 %: 4.7954–18.3904 (e.g. Ulm 1990, Am. J. Epidemiol.
    // 131, 373), and n = 35 against its defining Poisson sums. statrs inverts the chi-square CDF numerically: 1e-6 relative.
    #[test]
    fn poisson_interval_garwood() {
        let z = poisson_rate(0, 1.0, 0.95);
        assert_eq!(z.lower_per_year, 0.0);
        assert!((z.upper_per_year - (-(0.025f64).ln())).abs() < 1e-6);
        let one = poisson_rate(1, 1.0, 0.95);
        assert!((one.lower_per_year - (-(0.975f64).ln())).abs() < 1e-6);
        let ten = poisson_rate(10, 2.0, 0.95);
        assert!((ten.lower_per_year * 2.0 - 4.7954).abs() < 1e-3);
        assert!((ten.upper_per_year * 2.0 - 18.3904).abs() < 1e-3);
        assert_eq!(ten.rate_per_year, 5.0);
        // Luling's 35 hurricanes in 126 seasons: the bounds solve P(X ≤ 35; μ_U) = 0.025 and
        // P(X ≥ 35; μ_L) = 0.025 (Poisson sums bisected in a Python one-off): μ_L = 24.37878,
        // μ_U = 48.67653.
        let luling = poisson_rate(35, 126.0, 0.95);
        assert!((luling.lower_per_year * 126.0 - 24.37878).abs() < 1e-3);
        assert!((luling.upper_per_year * 126.0 - 48.67653).abs() < 1e-3);
    }

    // Luling, LA (studies/luling.toml [site]: 29.93 N, 90.37 W), seasons 1900–2025: storms and
    // hurricanes (≥ 64 kt at closest approach) within 100 and 200 km, against an independent
    // Python script (scripts/hurdat2_site_counts.py: the raw text, 0.01-h sampling of the same
    // interpolation, the law-of-cosines distance).
    #[test]
    fn luling_counts_1900_2025_match_the_script() {
        let storms = shipped().unwrap();
        let count = |km: f64| {
            let p = passages_within(&storms, 29.93, -90.37, DEFAULT_PERIOD, km * 1e3, 1013.0);
            (p.len(), p.iter().filter(|p| p.is_hurricane()).count())
        };
        assert_eq!(count(100.0), LULING_100);
        assert_eq!(count(200.0), LULING_200);
        assert_eq!(count(250.0), LULING_250);
    }

    /// Script: 56 storms, 12 hurricanes within 100 km; 112, 28 within 200 km. The storm nearest
    /// a circle of 100, 200 or 250 km is 0.8 km from it (AL011943 at 199.19 km), far beyond what
    /// the two methods' differences (< 1 m) could move.
    const LULING_100: (usize, usize) = (56, 12);
    const LULING_200: (usize, usize) = (112, 28);
    /// Script: 136 storms, 35 hurricanes within the default 250 km.
    const LULING_250: (usize, usize) = (136, 35);

    // Closest approaches to Luling of three storms that hit SE Louisiana, against the script's
    // dense sampling (36-s steps: along-track offset ≤ 108 m, so distance within
    // 108²/(2·22 km) < 1 m; time within one step, 36 s): distance (km), time (UTC, h m s), wind
    // (kt, the script's time within a step moves it < 0.05 kt). Sides read off
    // the tracks: Katrina passed east moving north (site left), Ida and Betsy passed west and
    // south-west moving north-west (site right).
    #[test]
    fn luling_closest_approaches_of_katrina_ida_betsy() {
        let storms = shipped().unwrap();
        let at = |id: &str| {
            let s = storms.iter().find(|s| s.id == id).unwrap();
            closest_approach(s, 29.93, -90.37, AMBIENT_PRESSURE_HPA).unwrap()
        };
        let utc = |year, month, day, (h, m, s): (u8, u8, i64)| {
            let t = DateTime {
                year,
                month,
                day,
                hour: h,
                minute: m,
            };
            t.epoch_s() + s
        };
        let cases = [
            (
                "AL122005",
                74.201,
                utc(2005, 8, 29, (13, 42, 0)),
                106.91,
                Side::Left,
            ),
            (
                "AL092021",
                22.321,
                utc(2021, 8, 29, (23, 51, 0)),
                105.50,
                Side::Right,
            ),
            (
                "AL031965",
                40.809,
                utc(1965, 9, 10, (6, 29, 24)),
                92.55,
                Side::Right,
            ),
        ];
        for (id, km, time_s, kt, side) in cases {
            let p = at(id);
            assert!(
                (p.distance_m / 1e3 - km).abs() < 2e-3,
                "{id}: {}",
                p.distance_m
            );
            assert!(
                (p.time_s - time_s).abs() <= 36,
                "{id}: {}",
                p.time_s - time_s
            );
            assert!((p.max_wind_kt.unwrap() - kt).abs() < 0.05, "{id}");
            assert_eq!(p.side, Some(side), "{id}");
            assert!(p.is_hurricane());
        }
    }
}
