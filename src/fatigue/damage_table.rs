//! The Miner damage of a spectrum under several S-N curves as piecewise polynomials of the
//! stress factor k (issue #20: the measured-spectrum study evaluates D(k) about 10⁹ times at
//! 10⁶ realisations).
//!
//! With the ranges S_b sorted and the curves piecewise power laws N = C_s S^−m_s on
//! lower_s ≤ S < upper_s, the bins a segment holds change only where k·S_b crosses a segment
//! bound, i.e. at the **breaks** k = bound/S_b. Between two breaks every curve's damage is
//!
//! ```text
//! D_c(k) = Σ_m a_{c,m} k^m,   a_{c,m} = Σ_{s of c with slope m} (P_m[hi_s] − P_m[lo_s]) / C_s
//! ```
//!
//! (the formula of [`super::spectrum::ScaledDamages`] with its sums taken once per interval
//! instead of once per evaluation; P_m the prefix sums Σ_{b<i} n_b S_b^m). An evaluation is one
//! search of the interval (started where the previous evaluation found it: a year's corrosion
//! amplification moves k by a fraction of a per cent, so it is found in one or two comparisons)
//! and one polynomial per curve. The only difference from the direct Miner sum is rounding
//! (relative ~1e-15), and at a break itself: the interval is located by comparing k with the
//! rounded quotient bound/S_b rather than k·S_b with the bound, which can put a bin on the
//! other side of a bound for k within one unit in the last place of the break.

use super::sn::SnCurve;
use super::spectrum::{Spectrum, power, prefix_sums};

/// Distinct slopes whose powers an evaluation forms once (every [`SnCurve`] has slopes 3 and
/// 5); a further slope's power is formed per curve.
const KEPT_POWERS: usize = 4;

/// [`Spectrum`] under several curves, as piecewise polynomials of the stress factor.
#[derive(Debug, Clone)]
pub struct DamageTable {
    /// Ascending, distinct: interval i is [breaks[i − 1], breaks[i]) (unbounded at the ends).
    breaks: Vec<f64>,
    /// The distinct slopes.
    slopes: Vec<f64>,
    curves: usize,
    /// `coefficients[(i·curves + c)·slopes.len() + s]`: a_{c, slopes[s]} on interval i.
    coefficients: Vec<f64>,
}

/// Where the last evaluation found its interval (any value is correct, a near one fast).
pub type IntervalHint = usize;

impl DamageTable {
    pub fn new(spectrum: &Spectrum, curves: &[SnCurve]) -> Self {
        let mut slopes: Vec<f64> = Vec::new();
        let mut bounds: Vec<f64> = Vec::new();
        for s in curves.iter().flat_map(SnCurve::segments) {
            if !slopes.contains(&s.slope) {
                slopes.push(s.slope);
            }
            for b in [s.lower_mpa, s.upper_mpa] {
                if b > 0.0 && b.is_finite() && !bounds.contains(&b) {
                    bounds.push(b);
                }
            }
        }
        let ranges: Vec<f64> = spectrum.pairs().map(|(s, _)| s).collect();
        let mut breaks: Vec<f64> = bounds
            .iter()
            .flat_map(|&b| ranges.iter().map(move |&s| b / s))
            .collect();
        breaks.sort_by(f64::total_cmp);
        breaks.dedup();
        let prefixes: Vec<Vec<f64>> = slopes.iter().map(|&m| prefix_sums(spectrum, m)).collect();
        let n = ranges.len();
        // Bins below bound b on an interval whose left end is `left` (None: the first): those
        // with b/S_j > left, the same quotients the breaks are made of (S ascending, so the
        // quotients descend and the count is a partition point).
        let below = |b: f64, left: Option<f64>| match left {
            None => n,
            Some(k) => ranges.partition_point(|&s| b / s > k),
        };
        let index = |b: f64, left: Option<f64>| {
            if b <= 0.0 {
                0
            } else if b == f64::INFINITY {
                n
            } else {
                below(b, left)
            }
        };
        let stride = slopes.len();
        let mut coefficients = vec![0.0; (breaks.len() + 1) * curves.len() * stride];
        for i in 0..=breaks.len() {
            let left = i.checked_sub(1).map(|p| breaks[p]);
            for (c, curve) in curves.iter().enumerate() {
                for seg in curve.segments() {
                    let (lo, hi) = (index(seg.lower_mpa, left), index(seg.upper_mpa, left));
                    if hi > lo {
                        let m = slopes.iter().position(|&m| m == seg.slope).unwrap_or(0);
                        let p = &prefixes[m];
                        coefficients[(i * curves.len() + c) * stride + m] +=
                            (p[hi] - p[lo]) / seg.constant;
                    }
                }
            }
        }
        Self {
            breaks,
            slopes,
            curves: curves.len(),
            coefficients,
        }
    }

    /// The number of curves.
    pub fn curves(&self) -> usize {
        self.curves
    }

    /// The Miner damage under every curve when every range is multiplied by `k > 0`, into
    /// `out` (one value per curve, in the order given to [`Self::new`]); `hint` is updated.
    #[inline]
    pub fn damage(&self, k: f64, hint: &mut IntervalHint, out: &mut [f64]) {
        let i = self.interval(k, *hint);
        *hint = i;
        let stride = self.slopes.len();
        let row = &self.coefficients[i * self.curves * stride..(i + 1) * self.curves * stride];
        if let [m0, m1] = self.slopes[..] {
            // Every SnCurve family (slopes 3 and 5): the general sum below, unrolled (the same
            // operations in the same order, so the same value to the bit).
            let (p0, p1) = (power(k, m0), power(k, m1));
            for (d, a) in out.iter_mut().zip(row.chunks_exact(2)) {
                *d = a[0] * p0 + a[1] * p1;
            }
        } else {
            let powers = self.powers(k);
            for (d, a) in out.iter_mut().zip(row.chunks_exact(stride)) {
                *d = self.polynomial(k, a, &powers);
            }
        }
    }

    /// The damage under curve `curve` alone ([`Self::damage`]'s value for it, to the bit).
    pub fn damage_one(&self, k: f64, hint: &mut IntervalHint, curve: usize) -> f64 {
        let i = self.interval(k, *hint);
        *hint = i;
        let powers = self.powers(k);
        let stride = self.slopes.len();
        self.polynomial(
            k,
            &self.coefficients[(i * self.curves + curve) * stride..][..stride],
            &powers,
        )
    }

    /// k^m of the first [`KEPT_POWERS`] slopes.
    #[inline(always)]
    fn powers(&self, k: f64) -> [f64; KEPT_POWERS] {
        let mut powers = [0.0; KEPT_POWERS];
        for (p, &m) in powers.iter_mut().zip(&self.slopes) {
            *p = power(k, m);
        }
        powers
    }

    /// Σ_s a_s k^{m_s}, in slope order.
    #[inline(always)]
    fn polynomial(&self, k: f64, a: &[f64], powers: &[f64; KEPT_POWERS]) -> f64 {
        let mut d = 0.0;
        for (s, &a_s) in a.iter().enumerate() {
            let k_m = powers
                .get(s)
                .copied()
                .unwrap_or_else(|| power(k, self.slopes[s]));
            d += a_s * k_m;
        }
        d
    }

    /// The number of breaks ≤ k: `breaks.partition_point(|b| b <= k)` exactly, looked for
    /// next to `hint` first.
    #[inline(always)]
    fn interval(&self, k: f64, hint: usize) -> usize {
        let b = &self.breaks;
        let n = b.len();
        let h = hint.min(n);
        let left_ok = h == 0 || b[h - 1] <= k;
        let right_ok = h == n || k < b[h];
        if left_ok && right_ok {
            h
        } else if left_ok {
            // k ≥ b[h]: the answer lies in (h, n].
            if h + 1 == n || k < b[h + 1] {
                h + 1
            } else {
                h + 2 + b[h + 2..].partition_point(|&x| x <= k)
            }
        } else if h >= 2 && b[h - 2] <= k {
            h - 1
        } else {
            b[..h.saturating_sub(2)].partition_point(|&x| x <= k)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fatigue::miner;
    use proptest::prelude::*;

    proptest! {
        /// The table equals the direct Miner sum of the scaled ranges under every curve of a
        /// family at once, with any hint (relative 1e-12: the same terms, summed in another
        /// order; k is kept off the breaks, where the two may put a bin on either side).
        #[test]
        fn table_equals_direct_sum(
            pairs in proptest::collection::vec((1.0f64..200.0, 0.1f64..1e4), 1..40),
            k in 0.3f64..3.0,
            hint in 0usize..200,
            family in prop::sample::select(vec!["aashto:C'", "aashto:E'", "en:71", "en:36"]),
        ) {
            let base = SnCurve::parse(family).unwrap();
            let curves: Vec<SnCurve> = crate::fatigue::sn::TailRule::ALL
                .iter()
                .map(|&t| base.with_tail(t))
                .collect();
            let spectrum = Spectrum::from_pairs(pairs.iter().copied());
            let table = DamageTable::new(&spectrum, &curves);
            let near_break = table.breaks.iter().any(|&b| (k / b - 1.0).abs() < 1e-9);
            prop_assume!(!near_break);
            let mut out = vec![0.0; curves.len()];
            let mut h = hint;
            table.damage(k, &mut h, &mut out);
            for (c, curve) in curves.iter().enumerate() {
                let direct = miner::damage(spectrum.pairs().map(|(s, n)| (k * s, n)), curve);
                prop_assert!((out[c] - direct).abs() <= 1e-12 * direct.max(1e-300),
                    "{}: {} vs {direct}", curve.label(), out[c]);
                let mut h1 = hint;
                prop_assert_eq!(table.damage_one(k, &mut h1, c).to_bits(), out[c].to_bits());
            }
        }

        /// The hinted interval search is the plain partition point from any hint.
        #[test]
        fn hinted_interval_is_the_plain_search(
            mut breaks in proptest::collection::vec(0.1f64..10.0, 0..30),
            k in 0.0f64..11.0,
            hint in 0usize..40,
        ) {
            breaks.sort_by(f64::total_cmp);
            breaks.dedup();
            let table = DamageTable { breaks: breaks.clone(), slopes: vec![3.0], curves: 0, coefficients: vec![] };
            prop_assert_eq!(table.interval(k, hint), breaks.partition_point(|&b| b <= k));
        }
    }

    /// Under `continue` (one slope, no bound) the table is a single cubic: D(k) = k³ Σ n S³/A
    /// (AASHTO LRFD Eq. 6.6.1.2.5-2, category C', A = 14.4e11 MPa³).
    #[test]
    fn continue_is_one_cubic() {
        let spectrum = Spectrum::from_pairs([(10.0, 2.0), (20.0, 1.0)]);
        let table = DamageTable::new(&spectrum, &[SnCurve::parse("aashto:C'/continue").unwrap()]);
        assert!(table.breaks.is_empty());
        let mut h = 0;
        let got = table.damage_one(1.5, &mut h, 0);
        let expected = 1.5f64.powi(3) * (2.0 * 1e3 + 8e3) / 14.4e11;
        assert!(
            (got - expected).abs() < 1e-15 * expected,
            "{got} vs {expected}"
        );
    }
}
