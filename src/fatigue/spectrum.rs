//! A stress-range spectrum (ranges with cycle counts) and its Miner damage when every stress is
//! scaled by a factor k: `D(k) = Σ_b n_b / N(k S_b)`.
//!
//! The life-cycle engine evaluates D(k) millions of times (k = stress-model error × corrosion
//! amplification, different every year), so it is computed exactly and fast for piecewise power-law
//! curves: with the ranges sorted and prefix sums `P_s[i] = Σ_{b<i} n_b S_b^{m_s}` per curve
//! segment s, `D(k) = Σ_s k^{m_s} (P_s[hi_s] − P_s[lo_s]) / C_s` where `[lo_s, hi_s)` are the
//! bins with `lower_s ≤ k S_b < upper_s` (two binary searches per segment).

use super::miner;
use super::sn::SnCurve;

/// Stress ranges (MPa, ascending, positive) with their cycle counts (may be fractional).
#[derive(Debug, Clone, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct Spectrum {
    ranges_mpa: Vec<f64>,
    counts: Vec<f64>,
}

impl Spectrum {
    /// From `(range_mpa, count)` pairs; zero ranges and zero counts are dropped (they do no
    /// damage), equal ranges are merged. Pairs must be finite with range ≥ 0 and count ≥ 0 (the
    /// study resolver checks user data before this point).
    pub fn from_pairs(pairs: impl IntoIterator<Item = (f64, f64)>) -> Self {
        let mut v: Vec<(f64, f64)> = pairs
            .into_iter()
            .filter(|&(s, n)| s > 0.0 && n > 0.0)
            .collect();
        v.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut out = Self::default();
        for (s, n) in v {
            if out.ranges_mpa.last() == Some(&s) {
                *out.counts.last_mut().expect("non-empty") += n;
            } else {
                out.ranges_mpa.push(s);
                out.counts.push(n);
            }
        }
        out
    }

    /// The union of spectra with weights: Σ wᵢ nᵢ(S) at every range (weights ≥ 0; e.g. the
    /// exposure of each condition cell per crossing). Damage is linear in the counts, so the
    /// damage of the union is the weighted sum of the parts' damages for any curve and stress
    /// factor.
    pub fn weighted_union<'a>(parts: impl IntoIterator<Item = (f64, &'a Spectrum)>) -> Self {
        Self::from_pairs(
            parts
                .into_iter()
                .flat_map(|(w, s)| s.pairs().map(move |(r, n)| (r, w * n))),
        )
    }

    /// The spectrum multiplied by `factor` cycles (e.g. passages per year).
    pub fn scaled_counts(&self, factor: f64) -> Self {
        Self {
            ranges_mpa: self.ranges_mpa.clone(),
            counts: self.counts.iter().map(|n| n * factor).collect(),
        }
    }

    pub fn pairs(&self) -> impl Iterator<Item = (f64, f64)> + '_ {
        self.ranges_mpa
            .iter()
            .copied()
            .zip(self.counts.iter().copied())
    }

    pub fn bins(&self) -> usize {
        self.ranges_mpa.len()
    }

    pub fn is_empty(&self) -> bool {
        self.ranges_mpa.is_empty()
    }

    pub fn total_cycles(&self) -> f64 {
        self.counts.iter().sum()
    }

    pub fn max_range_mpa(&self) -> Option<f64> {
        self.ranges_mpa.last().copied()
    }

    pub fn equivalent_range(&self, m: f64) -> Option<f64> {
        miner::equivalent_range(self.pairs(), m)
    }

    pub fn damage(&self, curve: &SnCurve) -> f64 {
        miner::damage(self.pairs(), curve)
    }
}

/// [`Spectrum`] prepared for fast exact evaluation of D(k) under one curve.
#[derive(Debug, Clone)]
pub struct ScaledDamage(ScaledDamages);

impl ScaledDamage {
    pub fn new(spectrum: &Spectrum, curve: &SnCurve) -> Self {
        Self(ScaledDamages::new(spectrum, std::slice::from_ref(curve)))
    }

    /// Miner damage when every range is multiplied by `k > 0`.
    pub fn damage(&self, k: f64) -> f64 {
        self.damage_hinted(k, &mut Hint::default())
    }

    /// [`Self::damage`], each segment boundary searched from where `hint` says the previous
    /// evaluation found it (and `hint` updated): a path of slowly changing stress factors
    /// (a year's corrosion amplification grows by a fraction of a per cent) finds its bounds in
    /// one or two comparisons instead of a binary search (issue #20). The indices, and so the
    /// damage, are those of the plain search for any hint, to the bit.
    pub fn damage_hinted(&self, k: f64, hint: &mut Hint) -> f64 {
        let mut d = [0.0];
        self.0.damage_hinted(k, hint, &mut d);
        d[0]
    }
}

/// One [`Spectrum`] judged under several S-N curves at once (e.g. one detail under every tail
/// rule, issue #20): D_c(k) = Σ_s k^{m_s} (P_{m_s}[hi_s] − P_{m_s}[lo_s]) / C_s for each curve
/// c, with the ranges sorted and prefix sums P_m[i] = Σ_{b<i} n_b S_b^m per distinct slope m,
/// and [lo_s, hi_s) the bins with lower_s ≤ k S_b < upper_s. Each distinct segment bound is
/// searched once and each distinct slope's k^m formed once per evaluation, whatever the number
/// of curves; every curve's damage is the same terms summed in the same order as it alone
/// would give, to the bit.
#[derive(Debug, Clone)]
pub struct ScaledDamages {
    ranges_mpa: Vec<f64>,
    /// The distinct finite positive segment bounds of all curves (MPa), searched per evaluation.
    bounds: Vec<f64>,
    /// The distinct slopes and their prefix sums.
    slopes: Vec<(f64, Vec<f64>)>,
    /// Per curve, its segments from the highest stress down.
    curves: Vec<Vec<Term>>,
}

/// A segment of one curve: its bounds, its slope (an index into `slopes`) and 1/C of its
/// N = C·S^−m (a product in the hot loop, not a quotient).
#[derive(Debug, Clone, Copy)]
struct Term {
    lower: Bound,
    upper: Bound,
    slope: usize,
    inverse_constant: f64,
}

/// A segment bound: 0 holds no positive range below it and infinity every range, so neither is
/// searched (the same indices as a search, found without it); the others index `bounds`.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Bound {
    Zero,
    Infinity,
    At(usize),
}

impl ScaledDamages {
    pub fn new(spectrum: &Spectrum, curves: &[SnCurve]) -> Self {
        let mut bounds: Vec<f64> = Vec::new();
        let mut slopes: Vec<(f64, Vec<f64>)> = Vec::new();
        let mut bound = |b: f64| {
            if b <= 0.0 {
                Bound::Zero
            } else if b == f64::INFINITY {
                Bound::Infinity
            } else {
                let at = bounds.iter().position(|&x| x == b).unwrap_or_else(|| {
                    bounds.push(b);
                    bounds.len() - 1
                });
                Bound::At(at)
            }
        };
        let curves = curves
            .iter()
            .map(|curve| {
                curve
                    .segments()
                    .iter()
                    .map(|s| {
                        let slope = slopes
                            .iter()
                            .position(|(m, _)| *m == s.slope)
                            .unwrap_or_else(|| {
                                slopes.push((s.slope, prefix_sums(spectrum, s.slope)));
                                slopes.len() - 1
                            });
                        Term {
                            lower: bound(s.lower_mpa),
                            upper: bound(s.upper_mpa),
                            slope,
                            inverse_constant: 1.0 / s.constant,
                        }
                    })
                    .collect()
            })
            .collect();
        Self {
            ranges_mpa: spectrum.ranges_mpa.clone(),
            bounds,
            slopes,
            curves,
        }
    }

    /// The Miner damage of every curve when every range is multiplied by `k > 0`, into `out`
    /// (one value per curve, in the order given to [`Self::new`]). Each bound is searched from
    /// where `hint` says the previous evaluation found it (the plain search's index for any
    /// hint; bounds past the hint's slots are searched without one), and each slope's power is
    /// formed once ([`power`]).
    pub fn damage_hinted(&self, k: f64, hint: &mut Hint, out: &mut [f64]) {
        let r = &self.ranges_mpa;
        let mut found = [0usize; Hint::SLOTS];
        for (slot, &b) in self.bounds.iter().enumerate().take(Hint::SLOTS) {
            found[slot] = below_from(r, k, b, hint.get(slot));
            hint.set(slot, found[slot]);
        }
        let index = |b: Bound| match b {
            Bound::Zero => 0,
            Bound::Infinity => r.len(),
            Bound::At(i) if i < Hint::SLOTS => found[i],
            Bound::At(i) => r.partition_point(|&s| k * s < self.bounds[i]),
        };
        let mut powers = [0.0; Hint::SLOTS];
        for ((m, _), slot) in self.slopes.iter().zip(powers.iter_mut()) {
            *slot = power(k, *m);
        }
        for (terms, slot) in self.curves.iter().zip(out.iter_mut()) {
            let mut d = 0.0;
            for t in terms {
                let (lo, hi) = (index(t.lower), index(t.upper));
                if hi > lo {
                    let k_m = powers
                        .get(t.slope)
                        .copied()
                        .unwrap_or_else(|| power(k, self.slopes[t.slope].0));
                    let prefix = &self.slopes[t.slope].1;
                    d += k_m * (prefix[hi] - prefix[lo]) * t.inverse_constant;
                }
            }
            *slot = d;
        }
    }
}

/// P_m[i] = Σ_{b<i} n_b S_b^m, i = 0..=bins.
pub(super) fn prefix_sums(spectrum: &Spectrum, m: f64) -> Vec<f64> {
    let mut prefix = Vec::with_capacity(spectrum.bins() + 1);
    let mut acc = 0.0;
    prefix.push(0.0);
    for (r, n) in spectrum.pairs() {
        acc += n * r.powf(m);
        prefix.push(acc);
    }
    prefix
}

/// Segment bounds kept by [`ScaledDamages::damage_hinted`]: the start of the next search (any
/// value is correct, a near one fast), one slot per distinct bound; bounds past the slots are
/// searched without a hint.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Hint([usize; Hint::SLOTS]);

impl Hint {
    /// Distinct bounds (and slopes) kept without a fresh search: a curve family under every
    /// tail rule has two (knee and cut-off) and two slopes.
    pub const SLOTS: usize = 4;

    fn get(&self, slot: usize) -> usize {
        self.0.get(slot).copied().unwrap_or(0)
    }

    fn set(&mut self, slot: usize, at: usize) {
        if let Some(s) = self.0.get_mut(slot) {
            *s = at;
        }
    }
}

/// k^m, by multiplication for the S-N slopes 3 and 5 (every curve of [`SnCurve`] has them:
/// two or three roundings, a relative error below 4e-16, against `powf`'s cost of a
/// logarithm and an exponential; issue #20), by `powf` for any other slope.
pub(super) fn power(k: f64, m: f64) -> f64 {
    if m == 3.0 {
        k * k * k
    } else if m == 5.0 {
        let k2 = k * k;
        k2 * k2 * k
    } else {
        k.powf(m)
    }
}

/// The number of ranges with `k·S < b` (`ranges` ascending): `ranges.partition_point(|S| k·S
/// < b)` exactly, looked for first next to `hint` (two comparisons when the answer is within
/// one of it), then by bisection of the side it lies on.
#[inline(always)]
fn below_from(ranges: &[f64], k: f64, b: f64, hint: usize) -> usize {
    let n = ranges.len();
    let h = hint.min(n);
    let inside = |i: usize| k * ranges[i] < b;
    if h < n && inside(h) {
        // The answer lies in (h, n].
        if h + 1 == n || !inside(h + 1) {
            h + 1
        } else {
            h + 2 + ranges[h + 2..].partition_point(|&s| k * s < b)
        }
    } else if h == 0 || inside(h - 1) {
        h
    } else if h == 1 || inside(h - 2) {
        h - 1
    } else {
        ranges[..h - 2].partition_point(|&s| k * s < b)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        /// The fast evaluation equals the direct Miner sum of the scaled ranges for every curve
        /// family (relative 1e-12: the two sum the same terms in a different order).
        #[test]
        fn scaled_damage_equals_direct_sum(
            pairs in proptest::collection::vec((1.0f64..200.0, 0.1f64..1e4), 1..40),
            k in 0.3f64..3.0,
            curve in prop::sample::select(vec!["aashto:C", "aashto:E'/cutoff", "aashto:B/second_slope", "aashto:C/slope5", "en:71", "en:71/continue", "en:36/cutoff"]),
        ) {
            let curve = SnCurve::parse(curve).unwrap();
            let spectrum = Spectrum::from_pairs(pairs.iter().copied());
            let fast = ScaledDamage::new(&spectrum, &curve).damage(k);
            let direct = miner::damage(spectrum.pairs().map(|(s, n)| (k * s, n)), &curve);
            prop_assert!((fast - direct).abs() <= 1e-12 * direct.max(1e-300), "{fast} vs {direct}");
        }

        /// A hinted search finds the plain search's index from any hint (ties included: the
        /// ranges repeat values), so hinted damage equals the plain damage to the bit.
        #[test]
        fn hinted_search_is_the_plain_search(
            mut ranges in proptest::collection::vec(prop::sample::select(vec![1.0f64, 2.5, 7.0, 9.5, 30.0, 44.9, 45.0, 90.0]), 0..30),
            k in 0.3f64..3.0,
            b in prop::sample::select(vec![0.5f64, 7.0, 45.0, 82.7, 400.0]),
            hint in 0usize..40,
        ) {
            ranges.sort_by(f64::total_cmp);
            let plain = ranges.partition_point(|&s| k * s < b);
            prop_assert_eq!(below_from(&ranges, k, b, hint), plain);
        }
    }

    /// Along a path of growing and falling stress factors the hinted damage equals the plain
    /// damage bit for bit, under every tail rule.
    #[test]
    fn hinted_damage_equals_plain_damage_along_a_path() {
        let spectrum =
            Spectrum::from_pairs((1..200).map(|i| (0.7 * f64::from(i), 1.0 / f64::from(i))));
        for curve in ["aashto:C'", "aashto:C'/slope5", "aashto:C'/cutoff", "en:71"] {
            let d = ScaledDamage::new(&spectrum, &SnCurve::parse(curve).unwrap());
            let mut hint = Hint::default();
            for i in 0..400 {
                let k = 0.5 + 0.004 * f64::from(i % 250) + if i > 300 { 1.0 } else { 0.0 };
                assert_eq!(
                    d.damage_hinted(k, &mut hint).to_bits(),
                    d.damage(k).to_bits()
                );
            }
        }
    }

    /// One spectrum judged under several curves at once gives each curve's damage alone to
    /// the bit (the same terms in the same order), along a path of stress factors with hints,
    /// for a curve family under every tail rule and for curves of different categories (more
    /// bounds than the hint has slots: those are searched without one).
    #[test]
    fn several_curves_at_once_equal_each_alone() {
        let spectrum =
            Spectrum::from_pairs((1..150).map(|i| (0.9 * f64::from(i), 3.0 / f64::from(i))));
        let families = [
            vec!["aashto:C'/continue", "aashto:C'/slope5", "aashto:C'/cutoff"],
            vec!["en:71/continue", "en:71/slope5", "en:71/cutoff"],
            vec!["en:71", "en:36/cutoff", "aashto:E", "aashto:B/slope5"],
        ];
        for names in families {
            let curves: Vec<SnCurve> = names.iter().map(|c| SnCurve::parse(c).unwrap()).collect();
            let together = ScaledDamages::new(&spectrum, &curves);
            let alone: Vec<ScaledDamage> = curves
                .iter()
                .map(|c| ScaledDamage::new(&spectrum, c))
                .collect();
            let mut hint = Hint::default();
            let mut out = vec![0.0; curves.len()];
            for i in 0..300 {
                let k = 0.4 + 0.01 * f64::from(i % 200) + if i > 250 { 0.8 } else { 0.0 };
                together.damage_hinted(k, &mut hint, &mut out);
                for (c, (d, a)) in out.iter().zip(&alone).enumerate() {
                    assert_eq!(
                        d.to_bits(),
                        a.damage(k).to_bits(),
                        "{} at k = {k}",
                        names[c]
                    );
                }
            }
        }
    }

    /// k³ and k⁵ by multiplication agree with `powf` to 4e-16 relative.
    #[test]
    fn integer_slope_powers_agree_with_powf() {
        for i in 0..2000 {
            let k = 0.05 + 0.0017 * f64::from(i);
            for m in [3.0, 5.0, 4.2] {
                let p = power(k, m);
                assert!((p - k.powf(m)).abs() <= 4e-16 * k.powf(m), "{k}^{m}");
            }
        }
    }

    /// D(union) = Σ wᵢ D(partᵢ) under a two-slope curve with cut-off at several stress factors.
    #[test]
    fn weighted_union_damage_is_the_weighted_sum() {
        let a = Spectrum::from_pairs([(20.0, 3.0), (45.0, 0.5)]);
        let b = Spectrum::from_pairs([(20.0, 1.0), (30.0, 2.0), (80.0, 0.1)]);
        let u = Spectrum::weighted_union([(0.25, &a), (4.0, &b)]);
        let curve = SnCurve::parse("en:56").unwrap();
        for k in [0.5, 1.0, 1.7] {
            let d = |s: &Spectrum| ScaledDamage::new(s, &curve).damage(k);
            assert!((d(&u) - (0.25 * d(&a) + 4.0 * d(&b))).abs() < 1e-15 * d(&u).max(1e-300));
        }
    }

    #[test]
    fn pairs_are_sorted_and_merged() {
        let s = Spectrum::from_pairs([
            (20.0, 1.0),
            (10.0, 2.0),
            (20.0, 0.5),
            (0.0, 9.0),
            (5.0, 0.0),
        ]);
        assert_eq!(
            s.pairs().collect::<Vec<_>>(),
            vec![(10.0, 2.0), (20.0, 1.5)]
        );
        assert_eq!(s.total_cycles(), 3.5);
    }
}
