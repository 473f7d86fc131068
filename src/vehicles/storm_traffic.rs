//! Traffic in a storm (METHOD.md §6): whether the bridge is open, restricted or closed over a
//! hurricane passage, as a pure function of the deck-height mean wind Ū(t).
//!
//! [`StormTimeline`]: the bridge is **closed** from the first to the last passage sample with
//! Ū ≥ `close_mps` and **restricted** (no high-profile class) from the first to the last
//! sample with Ū ≥ `restrict_mps`, outside the closure; open otherwise. Once closed or
//! restricted it stays so until the wind has dropped for good (authorities do not reopen a
//! bridge in the eye of the storm; *assumed*). The `wind`, `crossing` and `run` commands
//! all apply these rules. The volume is `evacuation_factor` × the everyday volume before the closure (before the
//! peak wind if the bridge never closes) and `after_factor` × it afterwards. A vehicle is let
//! on only if its whole time on the deck, front axle on to rear axle off, falls outside every
//! interval its class is barred from (arrivals are sampled for the whole passage, then
//! thinned: a thinned Poisson stream is Poisson).

use crate::fields::hurricane::{Passage, TrafficThresholds};

/// Whether traffic may use the bridge.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TrafficState {
    Open,
    /// High-profile classes barred.
    Restricted,
    Closed,
}

impl TrafficState {
    /// The three states in [`Self::index`] order.
    pub const ALL: [TrafficState; 3] = [
        TrafficState::Open,
        TrafficState::Restricted,
        TrafficState::Closed,
    ];

    /// Open 0, restricted 1, closed 2: the order of [`StormTimeline::hours`].
    pub fn index(self) -> usize {
        match self {
            TrafficState::Open => 0,
            TrafficState::Restricted => 1,
            TrafficState::Closed => 2,
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            TrafficState::Open => "open",
            TrafficState::Restricted => "restricted",
            TrafficState::Closed => "closed",
        }
    }
}

/// A stretch of a passage with one traffic state, [start_s, end_s).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Segment {
    pub state: TrafficState,
    pub start_s: f64,
    pub end_s: f64,
}

/// The traffic rules over one passage (the module doc).
#[derive(Debug, Clone, PartialEq)]
pub struct StormTimeline {
    pub start_s: f64,
    pub end_s: f64,
    /// Consecutive segments covering [start_s, end_s).
    pub segments: Vec<Segment>,
    /// [a, b) in which the bridge is closed, if ever.
    pub closed: Option<(f64, f64)>,
    /// [a, b) in which high-profile classes are barred (restricted or closed), if ever.
    pub barred_high_profile: Option<(f64, f64)>,
    /// Evacuation volume before this time, after-storm volume from it.
    pub split_s: f64,
}

impl StormTimeline {
    /// The rules of METHOD.md §6 applied to a passage (module doc): a pure function of Ū(t).
    pub fn new(passage: &Passage, thresholds: TrafficThresholds) -> Self {
        let n = passage.len();
        let dt = passage.dt_s;
        let start_s = passage.start_s;
        let end_s = passage.start_s + n as f64 * dt;
        let span = |threshold: f64| {
            let first = passage
                .mean_speed_mps
                .iter()
                .position(|&u| u >= threshold)?;
            let last = passage
                .mean_speed_mps
                .iter()
                .rposition(|&u| u >= threshold)?;
            Some((passage.time_s(first), passage.time_s(last) + dt))
        };
        let closed = span(thresholds.close_mps);
        let barred = span(thresholds.restrict_mps);
        let peak = passage
            .mean_speed_mps
            .iter()
            .enumerate()
            .fold(
                (0, f64::NEG_INFINITY),
                |m, (i, &u)| if u > m.1 { (i, u) } else { m },
            )
            .0;
        let split_s = closed.map_or(passage.time_s(peak), |c| c.0);
        let mut cuts = vec![start_s, end_s];
        for (a, b) in closed.into_iter().chain(barred) {
            cuts.push(a);
            cuts.push(b);
        }
        cuts.sort_by(f64::total_cmp);
        cuts.dedup();
        let inside = |iv: Option<(f64, f64)>, t: f64| iv.is_some_and(|(a, b)| t >= a && t < b);
        let mut segments: Vec<Segment> = Vec::new();
        for w in cuts.windows(2) {
            let (a, b) = (w[0], w[1].min(end_s));
            if b <= a {
                continue;
            }
            let mid = 0.5 * (a + b);
            let state = if inside(closed, mid) {
                TrafficState::Closed
            } else if inside(barred, mid) {
                TrafficState::Restricted
            } else {
                TrafficState::Open
            };
            match segments.last_mut() {
                Some(last) if last.state == state => last.end_s = b,
                _ => segments.push(Segment {
                    state,
                    start_s: a,
                    end_s: b,
                }),
            }
        }
        Self {
            start_s,
            end_s,
            segments,
            closed,
            barred_high_profile: barred,
            split_s,
        }
    }

    /// The state at time t (the last segment's beyond the end).
    pub fn state_at(&self, t: f64) -> TrafficState {
        self.segments
            .iter()
            .find(|s| t >= s.start_s && t < s.end_s)
            .or(self.segments.last())
            .map_or(TrafficState::Open, |s| s.state)
    }

    /// Hours open, restricted and closed ([`TrafficState::index`]).
    pub fn hours(&self) -> [f64; 3] {
        let mut h = [0.0; 3];
        for s in &self.segments {
            h[s.state.index()] += (s.end_s - s.start_s) / 3600.0;
        }
        h
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A passage of Ū(t) sampled every 600 s from −3 h.
    fn passage(mean_mps: &[f64]) -> Passage {
        Passage {
            dt_s: 600.0,
            start_s: -10_800.0,
            speed_10m_1min_mps: mean_mps.to_vec(),
            mean_speed_mps: mean_mps.to_vec(),
            direction_deg: vec![90.0; mean_mps.len()],
            normal_speed_mps: mean_mps.to_vec(),
        }
    }

    const TH: TrafficThresholds = TrafficThresholds {
        restrict_mps: 15.6,
        close_mps: 17.9,
    };

    /// Rising wind, the eye (a calm sample between two closed ones) and the falling wind: the
    /// bridge stays closed through the eye, and the three states partition the passage.
    #[test]
    fn the_eye_stays_closed_and_the_hours_partition_the_passage() {
        //        open open restr closed closed eye closed restr open open
        let u = [5.0, 10.0, 16.0, 20.0, 25.0, 8.0, 22.0, 16.0, 12.0, 4.0];
        let p = passage(&u);
        let tl = StormTimeline::new(&p, TH);
        let h = 600.0 / 3600.0;
        let [open, restricted, closed] = tl.hours();
        assert!((open - 4.0 * h).abs() < 1e-12, "{open}");
        assert!((restricted - 2.0 * h).abs() < 1e-12, "{restricted}");
        // Samples 3–6: the eye (sample 5) counts as closed.
        assert!((closed - 4.0 * h).abs() < 1e-12, "{closed}");
        assert!((open + restricted + closed - u.len() as f64 * h).abs() < 1e-12);
        assert_eq!(tl.closed, Some((p.time_s(3), p.time_s(7))));
        assert_eq!(tl.barred_high_profile, Some((p.time_s(2), p.time_s(8))));
        assert_eq!(tl.split_s, p.time_s(3));
        assert_eq!(tl.state_at(p.time_s(5)), TrafficState::Closed);
        assert_eq!(tl.state_at(p.time_s(7)), TrafficState::Restricted);
        assert_eq!(tl.state_at(p.time_s(9)), TrafficState::Open);
        for (i, s) in TrafficState::ALL.iter().enumerate() {
            assert_eq!(s.index(), i);
        }
    }

    /// Without a closure the evacuation volume holds until the peak wind.
    #[test]
    fn without_closure_the_split_is_the_peak() {
        let p = passage(&[5.0, 12.0, 16.5, 14.0, 6.0]);
        let tl = StormTimeline::new(&p, TH);
        assert_eq!(tl.closed, None);
        assert_eq!(tl.split_s, p.time_s(2));
        let [open, restricted, closed] = tl.hours();
        assert_eq!(closed, 0.0);
        assert!((restricted - 600.0 / 3600.0).abs() < 1e-12);
        assert!((open - 4.0 * 600.0 / 3600.0).abs() < 1e-12);
    }
}
