//! A storm's recorded track (issue #17, historical replay): the centre and the Holland
//! parameters at the record's fixes, interpolated in time.
//!
//! * Nodes: times relative to the storm's closest approach to the site, the centre's position
//!   relative to the site on the azimuthal-equidistant plane about it (east, north: the
//!   great-circle distance along the initial bearing from the site, exact in distance and
//!   bearing from the site, Snyder 1987, *Map Projections — A Working Manual*, USGS PP 1395,
//!   §25), the centre's velocity, and Δp, R_max and Holland B. The sampler builds them from the
//!   HURDAT2 6-hourly fixes (`crate::sampler::recorded_tracks`).
//! * Between two nodes every quantity is linear in time (the usual reading of the 6-hourly
//!   best track, e.g. Vickery, Skerlj & Twisdale 2000 step their simulated tracks the same way);
//!   the velocity is interpolated from the nodes' own (centred differences of the fixes), so the
//!   translation term of the wind is continuous. Before the first node and after the last the
//!   end node's parameters hold and its centre moves on with its velocity: a single node is the
//!   straight track of [`super::hurricane::Storm`] exactly.

use super::FieldError;

/// The storm at one time of its track.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackNode {
    /// Time relative to closest approach (s).
    pub t_s: f64,
    /// Centre relative to the site, east and north (m).
    pub east_m: f64,
    pub north_m: f64,
    /// Velocity of the centre, east and north (m/s).
    pub velocity_mps: (f64, f64),
    /// Central pressure deficit Δp (Pa).
    pub pressure_deficit_pa: f64,
    /// Radius of maximum wind (m).
    pub rmax_m: f64,
    /// Holland B (1).
    pub holland_b: f64,
}

impl TrackNode {
    /// Translation speed |v| (m/s).
    pub fn speed_mps(&self) -> f64 {
        self.velocity_mps.0.hypot(self.velocity_mps.1)
    }
}

/// A recorded track: nodes at strictly increasing times.
#[derive(Debug, Clone, PartialEq)]
pub struct RecordedTrack {
    nodes: Vec<TrackNode>,
}

impl RecordedTrack {
    /// A track from its nodes: at least one, at strictly increasing finite times, every
    /// quantity finite, Δp and R_max positive, B within 0.5–3 (the passage's own bounds) and a
    /// moving centre at the ends (else the storm would never leave).
    pub fn new(nodes: Vec<TrackNode>) -> Result<Self, FieldError> {
        let (Some(first), Some(last)) = (nodes.first(), nodes.last()) else {
            return Err(FieldError::Count {
                name: "recorded track nodes",
                count: 0,
                allowed: "at least 1 is needed",
            });
        };
        for n in &nodes {
            let finite = [
                n.t_s,
                n.east_m,
                n.north_m,
                n.velocity_mps.0,
                n.velocity_mps.1,
            ]
            .iter()
            .all(|x| x.is_finite());
            if !finite {
                return Err(FieldError::OutOfRange {
                    name: "recorded track node",
                    value: f64::NAN,
                    allowed: "time, position and velocity must be finite",
                });
            }
            super::positive(
                "recorded track pressure deficit (Pa)",
                n.pressure_deficit_pa,
            )?;
            super::positive("recorded track R_max (m)", n.rmax_m)?;
            if !(0.5..=3.0).contains(&n.holland_b) {
                return Err(FieldError::OutOfRange {
                    name: "recorded track Holland B",
                    value: n.holland_b,
                    allowed: "allowed range is 0.5 to 3.0",
                });
            }
        }
        if nodes.windows(2).any(|w| w[1].t_s <= w[0].t_s) {
            return Err(FieldError::OutOfRange {
                name: "recorded track node times",
                value: f64::NAN,
                allowed: "must increase strictly",
            });
        }
        for end in [first, last] {
            super::positive("recorded track end speed (m/s)", end.speed_mps())?;
        }
        Ok(Self { nodes })
    }

    pub fn nodes(&self) -> &[TrackNode] {
        &self.nodes
    }

    /// The storm at time `t_s` (module doc). `cursor` is the index of the node the previous
    /// call started from (any value is valid; successive calls at nearby times find their
    /// segment in a step or two): allocation-free.
    pub fn at(&self, t_s: f64, cursor: &mut usize) -> TrackNode {
        let n = &self.nodes;
        let last = n.len() - 1;
        let mut i = (*cursor).min(last);
        while i > 0 && t_s < n[i].t_s {
            i -= 1;
        }
        while i < last && t_s >= n[i + 1].t_s {
            i += 1;
        }
        *cursor = i;
        let a = &n[i];
        if t_s <= a.t_s || i == last {
            // Before the first node (i = 0) or from the last one on: straight on.
            let dt = t_s - a.t_s;
            return TrackNode {
                t_s,
                east_m: a.east_m + a.velocity_mps.0 * dt,
                north_m: a.north_m + a.velocity_mps.1 * dt,
                ..*a
            };
        }
        let b = &n[i + 1];
        let s = (t_s - a.t_s) / (b.t_s - a.t_s);
        let lerp = |x: f64, y: f64| x + s * (y - x);
        TrackNode {
            t_s,
            east_m: lerp(a.east_m, b.east_m),
            north_m: lerp(a.north_m, b.north_m),
            velocity_mps: (
                lerp(a.velocity_mps.0, b.velocity_mps.0),
                lerp(a.velocity_mps.1, b.velocity_mps.1),
            ),
            pressure_deficit_pa: lerp(a.pressure_deficit_pa, b.pressure_deficit_pa),
            rmax_m: lerp(a.rmax_m, b.rmax_m),
            holland_b: lerp(a.holland_b, b.holland_b),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn node(t_s: f64, east_m: f64, dp: f64) -> TrackNode {
        TrackNode {
            t_s,
            east_m,
            north_m: -50e3,
            velocity_mps: (5.0, 0.0),
            pressure_deficit_pa: dp,
            rmax_m: 30e3,
            holland_b: 1.2,
        }
    }

    // Linear interpolation between the nodes, straight on beyond them with the end node's
    // velocity (exact arithmetic on these values: 1e-9 relative covers the rounding of s).
    #[test]
    fn interpolates_between_nodes_and_runs_straight_beyond() {
        let track = RecordedTrack::new(vec![
            node(-3600.0, -18e3, 4000.0),
            node(3600.0, 18e3, 6000.0),
        ])
        .unwrap();
        let mut c = 7;
        let mid = track.at(0.0, &mut c);
        assert_eq!(c, 0);
        assert!((mid.pressure_deficit_pa - 5000.0).abs() < 1e-9);
        assert!(mid.east_m.abs() < 1e-9);
        let quarter = track.at(-1800.0, &mut c);
        assert!((quarter.pressure_deficit_pa - 4500.0).abs() < 1e-9);
        assert!((quarter.east_m + 9e3).abs() < 1e-9);
        let after = track.at(7200.0, &mut c);
        assert_eq!(c, 1);
        assert_eq!(after.pressure_deficit_pa, 6000.0);
        assert!((after.east_m - 36e3).abs() < 1e-9);
        let before = track.at(-7200.0, &mut c);
        assert_eq!(c, 0);
        assert_eq!(before.pressure_deficit_pa, 4000.0);
        assert!((before.east_m + 36e3).abs() < 1e-9);
    }

    #[test]
    fn bad_tracks_are_refused() {
        assert!(RecordedTrack::new(vec![]).is_err());
        let same = vec![node(0.0, 0.0, 4000.0), node(0.0, 1.0, 4000.0)];
        assert!(RecordedTrack::new(same).is_err());
        let mut still = node(0.0, 0.0, 4000.0);
        still.velocity_mps = (0.0, 0.0);
        assert!(RecordedTrack::new(vec![still]).is_err());
        assert!(RecordedTrack::new(vec![node(0.0, 0.0, -1.0)]).is_err());
    }
}
