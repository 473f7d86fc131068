//! The recorded tracks of a historical replay (issue #17, `model = "hurdat2_replay"`, and
//! `stormlife wind --storm ID`): a storm of the HURDAT2 record along its 6-hourly fixes,
//! interpolated in time ([`RecordedTrack`]), instead of a straight track through its closest
//! approach.
//!
//! * Times: each fix's time less the closest approach's ([`closest_approach`]), so t = 0 is
//!   closest approach as on the straight track.
//! * Positions: the fix's great-circle distance and initial bearing from the site
//!   ([`haversine_m`], [`initial_bearing_deg`]) on the azimuthal-equidistant plane about it.
//! * Velocities: centred differences of the neighbouring nodes' positions over their times
//!   (one-sided at the ends), so the interpolated velocity is the track's own motion.
//! * Parameters at each fix, by the same rules as the closest approach of
//!   [`super::hurdat2_site`] (module doc): the peak 1-min 10 m wind from the recorded maximum
//!   wind; Δp = 1013 hPa − p_c where the pressure is recorded, else from the wind
//!   ([`pressure_deficit_from_wind`]); R_max from one source along the whole track, that of
//!   the closest approach: where the storm's R_max is recorded there, the recorded value of the
//!   fix, or of the fix nearest in time that has one; else the median of Vickery & Wadhera
//!   (2008) eq. 11 at every fix (its Δp and latitude). Mixing the two within a track makes
//!   spurious storms: Georges (AL071998) records 80 nmi (148 km) at its Mississippi landfall
//!   only, the regression gives 49 km at the fixes either side, and a track through both put
//!   Luling, 150 km away, on the radius of maximum wind for an hour (deck-height mean 24.6 →
//!   47.7 → 24.4 m/s). Holland B (and Δp where B is clamped) so that the
//!   Holland field carries the recorded wind ([`SiteStormModel::holland`]). A fix without a
//!   recorded wind, or whose wind is too weak for a vortex after the translation term (Δp ≤ 0),
//!   is left out; the track runs straight on beyond its first and last nodes.
//! * Closest approach: a node at t = 0 with the position interpolated there and the
//!   historical storm's own parameters ([`SiteStormModel::historical`]: the same Δp, R_max, B,
//!   translation speed and heading as the straight track), so both tracks agree at closest
//!   approach and differ only away from it. A fix within a second of closest approach gives way
//!   to it.

use super::hurdat2::Storm as RecordStorm;
use super::hurdat2::{NMI_M, Record};
use super::hurdat2_site::{SiteStormModel, pressure_deficit_from_wind, vickery_wadhera_rmax_km};
use super::site_hazard::{
    AMBIENT_PRESSURE_HPA, KT_MPS, closest_approach, haversine_m, initial_bearing_deg,
};
use crate::fields::FieldError;
use crate::fields::hurricane::PassageModel;
use crate::fields::recorded_track::{RecordedTrack, TrackNode};

/// The recorded R_max (m) of the fix nearest in time to point `k` that has one (module doc).
fn nearest_rmax_m(points: &[(f64, f64, f64, Option<&Record>)], k: usize) -> Option<f64> {
    let t = points[k].0;
    points
        .iter()
        .filter_map(|p| {
            let r = p.3?.rmax_nmi.filter(|&r| r > 0.0)?;
            Some(((p.0 - t).abs(), r * NMI_M))
        })
        .min_by(|a, b| a.0.total_cmp(&b.0))
        .map(|(_, r)| r)
}

/// The recorded track of the site model's historical storm `i`, whose record is `record`,
/// at the site (`site_lat_deg`, `site_lon_deg`).
pub fn recorded_track(
    model: &SiteStormModel,
    i: usize,
    record: &RecordStorm,
    site_lat_deg: f64,
    site_lon_deg: f64,
    passage: &PassageModel,
) -> Result<RecordedTrack, FieldError> {
    let place = |lat: f64, lon: f64| {
        let r = haversine_m(site_lat_deg, site_lon_deg, lat, lon);
        let (sin, cos) = initial_bearing_deg(site_lat_deg, site_lon_deg, lat, lon)
            .to_radians()
            .sin_cos();
        (r * sin, r * cos)
    };
    let ca = closest_approach(record, site_lat_deg, site_lon_deg, AMBIENT_PRESSURE_HPA).ok_or(
        FieldError::Count {
            name: "recorded track fixes",
            count: 0,
            allowed: "the storm needs at least one fix",
        },
    )?;
    let t0 = ca.time_s as f64;
    // (t, east, north, fix) of every fix, the closest approach among them (fix None).
    let mut points: Vec<(f64, f64, f64, Option<&Record>)> = record
        .records
        .iter()
        .map(|f| {
            let (x, y) = place(f.lat_deg, f.lon_deg);
            (f.time.epoch_s() as f64 - t0, x, y, Some(f))
        })
        .filter(|p| p.0.abs() >= 1.0)
        .collect();
    let (cx, cy) = place(ca.lat_deg, ca.lon_deg);
    let at = points.partition_point(|p| p.0 < 0.0);
    points.insert(at, (0.0, cx, cy, None));
    points.dedup_by(|b, a| b.0 <= a.0);
    let velocity = |k: usize| {
        let (a, b) = (k.saturating_sub(1), (k + 1).min(points.len() - 1));
        let dt = points[b].0 - points[a].0;
        if dt > 0.0 {
            (
                (points[b].1 - points[a].1) / dt,
                (points[b].2 - points[a].2) / dt,
            )
        } else {
            (0.0, 0.0)
        }
    };
    let centre = model.historical(i, 0, passage).storm;
    let recorded_rmax = model.storms[i].rmax_recorded;
    let (b0, b1) = model.holland_b_range;
    let mut nodes = Vec::with_capacity(points.len());
    for (k, &(t_s, east_m, north_m, fix)) in points.iter().enumerate() {
        let v = velocity(k);
        let vt = v.0.hypot(v.1);
        let node = match fix {
            None => {
                let (sin, cos) = centre.heading_deg.to_radians().sin_cos();
                let vt = centre.translation_speed_mps;
                TrackNode {
                    t_s,
                    east_m,
                    north_m,
                    velocity_mps: (vt * sin, vt * cos),
                    pressure_deficit_pa: centre.pressure_deficit_pa,
                    rmax_m: centre.rmax_m,
                    holland_b: centre.holland_b,
                }
            }
            Some(f) => {
                let Some(peak) = f.max_wind_kt.map(|kt| kt * KT_MPS) else {
                    continue;
                };
                let dp = match f.min_pressure_mb.map(|p| AMBIENT_PRESSURE_HPA - p) {
                    Some(dp) if dp > 0.0 => 100.0 * dp,
                    _ => pressure_deficit_from_wind(passage, peak, vt, f.lat_deg, (b0, b1)),
                };
                let rmax_m = if recorded_rmax {
                    nearest_rmax_m(&points, k)
                        .unwrap_or_else(|| 1e3 * vickery_wadhera_rmax_km(dp / 100.0, f.lat_deg))
                } else {
                    1e3 * vickery_wadhera_rmax_km(dp / 100.0, f.lat_deg)
                };
                let ((b, dp), _) = model.holland(dp, peak, vt, rmax_m, passage);
                if !(dp > 0.0 && b.is_finite()) {
                    continue;
                }
                TrackNode {
                    t_s,
                    east_m,
                    north_m,
                    velocity_mps: v,
                    pressure_deficit_pa: dp,
                    rmax_m,
                    holland_b: b,
                }
            }
        };
        nodes.push(node);
    }
    // The ends must move (a storm that stops never leaves): a still end takes the storm's
    // motion at closest approach.
    for end in [0, nodes.len() - 1] {
        if nodes[end].speed_mps() == 0.0 {
            let (sin, cos) = centre.heading_deg.to_radians().sin_cos();
            let vt = centre.translation_speed_mps;
            nodes[end].velocity_mps = (vt * sin, vt * cos);
        }
    }
    RecordedTrack::new(nodes)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampler::hurdat2_site::VW2008_RMAX_SIGMA_LN;
    use crate::sampler::hurdat2_site::tests::luling_passage;

    const SITE: (f64, f64) = (29.93, -90.37);

    /// The site model of one recorded storm and its track at Luling.
    fn one(id: &str) -> (SiteStormModel, RecordStorm, RecordedTrack) {
        let storms = crate::sampler::hurdat2::shipped().unwrap();
        let storm = storms.into_iter().find(|s| s.id == id).unwrap();
        let p = closest_approach(&storm, SITE.0, SITE.1, AMBIENT_PRESSURE_HPA).unwrap();
        let passage = luling_passage();
        let model =
            SiteStormModel::from_passages(&[&p], &passage, 250e3, (0.8, 2.2), VW2008_RMAX_SIGMA_LN)
                .unwrap();
        let track = recorded_track(&model, 0, &storm, SITE.0, SITE.1, &passage).unwrap();
        (model, storm, track)
    }

    // Reference: the record itself. Katrina (AL122005) at Luling: every node but closest
    // approach is a fix of the record, at its time less the closest approach's and at its
    // great-circle distance from the site (the azimuthal-equidistant plane keeps distances
    // from the site exactly: 1e-9 relative is rounding); the node at t = 0 lies at the closest
    // approach's 74.2 km (the `site_hazard` test) with the straight track's parameters; every
    // fix with a recorded wind is kept (the record gives Katrina's wind at every fix).
    #[test]
    fn katrinas_track_passes_through_every_fix_of_the_record() {
        let (model, storm, track) = one("AL122005");
        let p = closest_approach(&storm, SITE.0, SITE.1, AMBIENT_PRESSURE_HPA).unwrap();
        let nodes = track.nodes();
        assert_eq!(nodes.len(), storm.records.len() + 1);
        let mut fixes = storm.records.iter();
        for n in nodes {
            let r = n.east_m.hypot(n.north_m);
            if n.t_s == 0.0 {
                assert!(
                    (r - p.distance_m).abs() < 1e-9 * r,
                    "{r} vs {}",
                    p.distance_m
                );
                assert!((r / 1e3 - 74.2).abs() < 0.05);
                let s = model.historical(0, 0, &luling_passage()).storm;
                assert_eq!(n.pressure_deficit_pa, s.pressure_deficit_pa);
                assert_eq!(n.rmax_m, s.rmax_m);
                assert_eq!(n.holland_b, s.holland_b);
                assert!((n.speed_mps() - s.translation_speed_mps).abs() < 1e-12);
                continue;
            }
            let f = fixes.next().unwrap();
            assert_eq!(n.t_s, (f.time.epoch_s() - p.time_s) as f64);
            let d = haversine_m(SITE.0, SITE.1, f.lat_deg, f.lon_deg);
            assert!((r - d).abs() < 1e-9 * d, "{r} vs {d}");
            assert!(n.pressure_deficit_pa > 0.0 && n.rmax_m > 0.0);
        }
    }

    // Reference: the straight track of the same storm (`hurricane::Storm` without a track).
    // Near closest approach the recorded track and the straight one are the same storm at the
    // same place: at t = 0 the centre is 74.2 km away in both, with the same Δp, R_max, B and
    // translation speed, so the wind speed agrees up to the direction of the motion there (the
    // straight track's heading is the chord of the fixes 6 h apart, the recorded one the
    // centred difference of the nodes either side: within 1 %, measured 0.025 %). Twelve hours
    // on, Katrina (then over Mississippi) is where the record puts her, and the straight
    // track's centre is not: the speeds differ by more than 10 % (measured 11.9 vs 7.7 m/s).
    #[test]
    fn recorded_and_straight_tracks_agree_at_closest_approach_and_part_later() {
        let (model, _, track) = one("AL122005");
        let passage = luling_passage();
        let straight = model.historical(0, 0, &passage).storm;
        let mut curved = straight.clone();
        curved.track = Some(std::sync::Arc::new(track));
        let speed = |s: &crate::fields::hurricane::Storm, t: f64| {
            let (x, y) = passage.surface_wind(s, t);
            x.hypot(y)
        };
        let (a, b) = (speed(&straight, 0.0), speed(&curved, 0.0));
        assert!((a - b).abs() < 0.01 * a, "{a} vs {b}");
        let (a, b) = (
            speed(&straight, 12.0 * 3600.0),
            speed(&curved, 12.0 * 3600.0),
        );
        assert!((a - b).abs() > 0.1 * a, "{a} vs {b}");
    }

    // Reference: `hurricane::Storm`'s straight track. A track of its one closest-approach node
    // runs straight on with that node's velocity: it is the straight track, so the passages
    // of both agree to rounding (1e-9 relative) over 8 hours.
    #[test]
    fn a_single_node_track_is_the_straight_track() {
        let passage = luling_passage();
        let (model, _, _) = one("AL092021");
        let straight = model.historical(0, 0, &passage).storm;
        let (sin, cos) = straight.heading_deg.to_radians().sin_cos();
        let (d, vt) = (straight.closest_approach_m, straight.translation_speed_mps);
        let node = TrackNode {
            t_s: 0.0,
            // c(0) = −d n̂, n̂ = (cos H, −sin H).
            east_m: -d * cos,
            north_m: d * sin,
            velocity_mps: (vt * sin, vt * cos),
            pressure_deficit_pa: straight.pressure_deficit_pa,
            rmax_m: straight.rmax_m,
            holland_b: straight.holland_b,
        };
        let mut curved = straight.clone();
        curved.track = Some(std::sync::Arc::new(RecordedTrack::new(vec![node]).unwrap()));
        let a = passage.passage(&straight, 8.0 * 3600.0, 60.0).unwrap();
        let b = passage.passage(&curved, 8.0 * 3600.0, 60.0).unwrap();
        for (x, y) in a.mean_speed_mps.iter().zip(&b.mean_speed_mps) {
            assert!((x - y).abs() <= 1e-9 * x.abs().max(1.0), "{x} vs {y}");
        }
    }

    // Reference: the record of Georges (AL071998) over the 8-hour passage centred on its
    // closest approach to Luling (150.3 km): Δp 49 → 48 hPa, R_max 47.9 → 49.1 km (the
    // regression at every fix: the record's one R_max, 80 nmi at landfall, is not mixed in),
    // the centre 150.3–161.7 km away, the motion slowing from 3.2 to 1 m/s. Nothing in it
    // doubles the wind: the largest 1-min surface speed over the passage stays within 15 % of
    // the speed at closest approach (measured 0.45 %; with the landfall R_max mixed in it
    // was 94 %).
    #[test]
    fn georges_track_keeps_one_rmax_source_and_a_steady_wind() {
        let (model, _, track) = one("AL071998");
        let passage = luling_passage();
        let mut storm = model.historical(0, 0, &passage).storm;
        for n in track.nodes().iter().filter(|n| n.t_s.abs() <= 6.0 * 3600.0) {
            assert!((n.rmax_m / 1e3 - 48.5).abs() < 1.0, "{n:?}");
        }
        storm.track = Some(std::sync::Arc::new(track));
        let at = |t: f64| {
            let (x, y) = passage.surface_wind(&storm, t);
            x.hypot(y)
        };
        let v0 = at(0.0);
        let vmax = passage.peak_surface_speed(&storm, 8.0 * 3600.0);
        assert!(vmax < 1.15 * v0, "{vmax} vs {v0}");
    }
}
