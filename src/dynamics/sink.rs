//! Where stress histories go: the solver streams σ(t) at every detail into a [`StressSink`]
//! step by step, so a rainflow counter can consume it without the history being stored.
//! ([`MinerSums`] counts the cycles as they stream and keeps only the damage sums.)

use crate::fatigue::rainflow::{Cycle, ResponseCounter};

/// Receives the stress at every fatigue detail (MPa) after each time step.
pub trait StressSink {
    fn push(&mut self, time_s: f64, stress_mpa: &[f64]);
}

/// Discards the history (the report still carries the extremes).
#[derive(Debug, Default, Clone, Copy)]
pub struct NoSink;

impl StressSink for NoSink {
    #[inline]
    fn push(&mut self, _time_s: f64, _stress_mpa: &[f64]) {}
}

/// Keeps the whole history (tests, `--out`): `stress_mpa[step * details + detail]`.
#[derive(Debug, Default, Clone)]
pub struct StressRecorder {
    pub time_s: Vec<f64>,
    pub stress_mpa: Vec<f64>,
    pub details: usize,
}

impl StressRecorder {
    /// The history of one detail.
    pub fn detail(&self, d: usize) -> Vec<f64> {
        self.stress_mpa
            .iter()
            .skip(d)
            .step_by(self.details.max(1))
            .copied()
            .collect()
    }
}

impl StressSink for StressRecorder {
    fn push(&mut self, time_s: f64, stress_mpa: &[f64]) {
        self.details = stress_mpa.len();
        self.time_s.push(time_s);
        self.stress_mpa.extend_from_slice(stress_mpa);
    }
}

impl<F: FnMut(f64, &[f64])> StressSink for F {
    #[inline]
    fn push(&mut self, time_s: f64, stress_mpa: &[f64]) {
        self(time_s, stress_mpa)
    }
}

/// Rainflow-counts every detail's history as it streams (ASTM E1049-85 three-point method,
/// [`ResponseCounter`]: peaks between samples refined, the residue as half cycles) and keeps the Palmgren–Miner sums Σ nᵢ Sᵢ^m for
/// single-slope S-N curves N = A S^−m (Miner 1945; the damage is the sum divided by A, which
/// cancels in comparisons of one detail's damage between solves).
#[derive(Debug)]
pub struct MinerSums {
    counters: Vec<ResponseCounter>,
    exponents: Vec<f64>,
    /// `sums[detail * exponents + e]`.
    sums: Vec<f64>,
}

impl MinerSums {
    /// Sums for `details` details and the S-N slopes `exponents` (e.g. 3 and 5).
    pub fn new(details: usize, exponents: &[f64]) -> Self {
        Self {
            counters: (0..details).map(|_| ResponseCounter::default()).collect(),
            exponents: exponents.to_vec(),
            sums: vec![0.0; details * exponents.len()],
        }
    }

    /// Close every residue (half cycles) and return Σ nᵢ Sᵢ^m, `[detail * exponents + e]`
    /// (MPa^m); the sink is reset for a new history.
    pub fn finish(&mut self) -> Vec<f64> {
        let ne = self.exponents.len();
        for (d, counter) in self.counters.iter_mut().enumerate() {
            let (exps, sums) = (&self.exponents, &mut self.sums[d * ne..(d + 1) * ne]);
            counter.finish_and_reset(&mut |c: Cycle| add_cycle(exps, sums, c));
        }
        let out = self.sums.clone();
        self.sums.iter_mut().for_each(|v| *v = 0.0);
        out
    }
}

#[inline]
fn add_cycle(exponents: &[f64], sums: &mut [f64], c: Cycle) {
    for (s, &m) in sums.iter_mut().zip(exponents) {
        *s += c.count * c.range.powf(m);
    }
}

impl StressSink for MinerSums {
    #[inline]
    fn push(&mut self, _time_s: f64, stress_mpa: &[f64]) {
        let ne = self.exponents.len();
        for (d, (counter, s)) in self.counters.iter_mut().zip(stress_mpa).enumerate() {
            let (exps, sums) = (&self.exponents, &mut self.sums[d * ne..(d + 1) * ne]);
            counter.push(*s, &mut |c: Cycle| add_cycle(exps, sums, c));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A triangle wave between −1 and 2 MPa, 10 periods streamed one sample at a time: 21
    /// reversals, 20 ranges of 3 MPa, each a half cycle under ASTM E1049 §5.4.4 (every Y holds
    /// the start point), so Σ n S^m = 20 · ½ · 3^m exactly (and 6^m for twice the signal).
    #[test]
    fn miner_sums_of_a_triangle_wave() {
        let mut sink = MinerSums::new(2, &[3.0, 5.0]);
        for k in 0..=40 {
            let x = match k % 4 {
                0 => -1.0,
                1 => 0.5,
                2 => 2.0,
                _ => 0.5,
            };
            sink.push(0.0, &[x, 2.0 * x]);
        }
        let s = sink.finish();
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * b;
        assert!(close(s[0], 10.0 * 27.0), "{s:?}");
        assert!(close(s[1], 10.0 * 243.0));
        assert!(close(s[2], 10.0 * 216.0));
        assert!(close(s[3], 10.0 * 7776.0));
        // Reset: an empty history has no cycles.
        assert_eq!(sink.finish(), vec![0.0; 4]);
    }
}
