//! Series systems of fatigue details (METHOD.md §10): the system fails when its first detail
//! fails.

/// Failure probability of a series system whose components are independent (here: given the
/// load path, the details' resistances are independent), `P_sys = 1 − Πᵢ(1 − pᵢ)` (Melchers &
/// Beck 2018, §5, series systems of independent elements).
///
/// Evaluated in log space as `−expm1(Σᵢ ln_1p(−pᵢ))`: the direct product rounds `1 − pᵢ` to 1
/// for every `pᵢ` below ~1.1e-16 and returns 0 (or a multiple of 2⁻⁵³), while this form keeps
/// full relative precision down to the smallest positive `pᵢ`.
///
/// The result is floored at the largest `pᵢ`: exactly, `P_sys ≥ maxᵢ pᵢ`, and the float sum of
/// non-positive logs never falls below that component's own log, but the round trip
/// `−expm1(ln_1p(−p))` may come back an ulp or so below `p`. The floor only removes that
/// rounding. Components are probabilities in [0, 1]; an empty system has probability 0.
pub fn series_pf(components: impl IntoIterator<Item = f64>) -> f64 {
    let (log_survival, largest) = components
        .into_iter()
        .fold((0.0_f64, 0.0_f64), |(sum, max), p| {
            (sum + (-p).ln_1p(), max.max(p))
        });
    (-log_survival.exp_m1()).max(largest)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// Log-uniform probabilities in 1e-30…0.5.
    fn pf() -> impl Strategy<Value = f64> {
        (-30.0_f64..0.5_f64.log10()).prop_map(|e| 10f64.powf(e))
    }

    /// Tiny components no longer vanish: two details of 1e-20 make a system of 2e-20 (the
    /// product form gave 0), and one of 1e-300 alone is itself.
    #[test]
    fn tiny_components_are_kept() {
        let s = series_pf([1e-20, 1e-20]);
        assert!((s / 2e-20 - 1.0).abs() < 1e-15, "{s}");
        assert_eq!(series_pf([1e-300]), 1e-300);
        assert_eq!(series_pf([0.0, 0.0]), 0.0);
        assert_eq!(series_pf([0.3, 1.0]), 1.0);
        assert_eq!(series_pf(std::iter::empty()), 0.0);
    }

    proptest! {
        /// Bounds of a series system (Melchers & Beck 2018, §5): max pᵢ ≤ P_sys ≤ min(1, Σ pᵢ).
        /// The upper bound allows for rounding: the float sum and the log-space evaluation
        /// each carry a relative error of a few ulp per component (≤ 8n ε here).
        #[test]
        fn system_between_bounds(p in prop::collection::vec(pf(), 1..8)) {
            let s = series_pf(p.iter().copied());
            let max = p.iter().copied().fold(0.0, f64::max);
            let sum: f64 = p.iter().sum();
            prop_assert!(s >= max, "{s} < max {max}");
            let slack = 8.0 * p.len() as f64 * f64::EPSILON;
            prop_assert!(s <= sum.min(1.0) * (1.0 + slack), "{s} > {sum}");
        }

        /// Two independent details: P_sys = p₁ + p₂ − p₁p₂ exactly. The closed form has no
        /// cancellation (p₁ + p₂(1 − p₁), all terms positive) and is good to ~2ε; the log form
        /// to a few ε; 1e-14 relative is far above both and far below any modelling error.
        #[test]
        fn two_details_match_closed_form(p1 in pf(), p2 in pf()) {
            let exact = p1 + p2 * (1.0 - p1);
            let s = series_pf([p1, p2]);
            prop_assert!((s / exact - 1.0).abs() < 1e-14, "{s} vs {exact}");
        }
    }
}
