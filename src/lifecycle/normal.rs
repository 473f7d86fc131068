//! The standard normal distribution and Gauss–Hermite quadrature against it.

use statrs::function::erf::{erfc, erfc_inv};

/// Φ(x) = ½ erfc(−x/√2) (Abramowitz & Stegun 1964, 26.2.29), accurate in both tails.
pub fn cdf(x: f64) -> f64 {
    0.5 * erfc(-x / std::f64::consts::SQRT_2)
}

/// φ(x) = exp(−x²/2)/√(2π).
pub fn pdf(x: f64) -> f64 {
    (-0.5 * x * x).exp() / (2.0 * std::f64::consts::PI).sqrt()
}

/// Φ⁻¹(p) = −√2 erfc⁻¹(2p), for 0 < p < 1, polished by one Newton step on Φ(x) = p.
///
/// Measured against mpmath (tests below) for p = 1e-10…1e-300: statrs' erfc⁻¹ alone is at
/// rounding level (≤ 2.3e-16 relative), while statrs' erfc, and so [`cdf`], is off by up to
/// ~7e-11 relative in the tail, so the step moves x to ≤ 6.1e-13 relative error (δx ≈
/// (δΦ/Φ)/|x|). Neither φ nor Φ underflows for p ≥ 1e-300 (φ(37.05) ≈ 4e-299), so a step in log
/// space is not needed. The step is kept: β is within 1e-12 either way, and dropping it would
/// change every β written so far in its 13th digit.
pub fn inverse_cdf(p: f64) -> f64 {
    let x = -std::f64::consts::SQRT_2 * erfc_inv(2.0 * p);
    let density = pdf(x);
    if density > 0.0 {
        x - (cdf(x) - p) / density
    } else {
        x
    }
}

/// Reliability index β = −Φ⁻¹(P_f) and its standard error by the delta method,
/// se(β) = se(P_f)/φ(β) (e.g. Melchers & Beck 2018, §3.3). `None` when P_f is 0 or 1.
///
/// In the tail (β ≥ 1) φ(β) > β P_f by Mills' ratio (Φ(−β) < φ(β)/β), so φ(β) never underflows
/// to 0 before P_f does and the ratio stays finite even for a subnormal P_f (tested at 1e-300
/// and 1e-310).
pub fn beta_with_se(pf: f64, pf_se: f64) -> Option<(f64, f64)> {
    (pf > 0.0 && pf < 1.0).then(|| {
        let beta = -inverse_cdf(pf);
        (beta, pf_se / pdf(beta))
    })
}

/// Gauss–Hermite rule for E[f(Z)], Z ~ N(0, 1): nodes and weights summing to 1, from the
/// eigen-decomposition of the Jacobi matrix of the probabilists' Hermite polynomials
/// (Golub & Welsch 1969: diagonal 0, off-diagonal √k).
#[derive(Debug, Clone, PartialEq)]
pub struct GaussHermite {
    pub nodes: Vec<f64>,
    pub weights: Vec<f64>,
}

impl GaussHermite {
    pub fn new(n: usize) -> Self {
        let jacobi = nalgebra::DMatrix::from_fn(n, n, |i, j| {
            if i + 1 == j || j + 1 == i {
                (i.max(j) as f64).sqrt()
            } else {
                0.0
            }
        });
        let eig = nalgebra::SymmetricEigen::new(jacobi);
        let mut pairs: Vec<(f64, f64)> = (0..n)
            .map(|k| (eig.eigenvalues[k], eig.eigenvectors[(0, k)].powi(2)))
            .collect();
        pairs.sort_by(|a, b| a.0.total_cmp(&b.0));
        let total: f64 = pairs.iter().map(|p| p.1).sum();
        Self {
            nodes: pairs.iter().map(|p| p.0).collect(),
            weights: pairs.iter().map(|p| p.1 / total).collect(),
        }
    }

    pub fn len(&self) -> usize {
        self.nodes.len()
    }

    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Φ at tabulated points (Abramowitz & Stegun 1964, Table 26.1): Φ(1) = 0.841344746,
    /// Φ(−3) = 0.001349898; Φ⁻¹ inverts Φ to 1e-12.
    #[test]
    fn normal_cdf_table_values() {
        assert!((cdf(1.0) - 0.841_344_746).abs() < 1e-9);
        assert!((cdf(-3.0) - 0.001_349_898).abs() < 1e-9);
        for &p in &[1e-9, 0.001, 0.3, 0.5, 0.977] {
            let back = cdf(inverse_cdf(p));
            assert!((back - p).abs() < 1e-12 * p.max(1e-3), "{p}: {back}");
        }
    }

    /// Φ⁻¹ in the far tail, against mpmath 1.4.1 at 50 digits (the root of
    /// ln ncdf(x) = ln p; scipy 1.17.1 `norm.ppf` agrees to ≤ 2e-16 relative): relative error of
    /// β ≤ 1e-12 down to P_f = 1e-300, as required of the reliability index (measured ≤ 6.1e-13,
    /// all of it from the Newton step on statrs' erfc, see [`inverse_cdf`]). The delta-method
    /// se(β) = se(P_f)/φ(β), with se(P_f) = P_f/10, against the same mpmath φ to 1e-10: the
    /// relative error of Φ passes one-to-one into φ(β) (δφ/φ = β δβ = δΦ/Φ), measured
    /// ≤ 7.1e-11.
    #[test]
    fn inverse_cdf_far_tail() {
        let table = [
            (1e-10, 6.361_340_902_404_057, 0.015_357_236_981_963_859),
            (1e-20, 9.262_340_089_798_407, 0.010_674_725_333_013_998),
            (1e-50, 14.933_337_534_788_489, 0.006_666_793_658_315_975),
            (1e-100, 21.273_453_560_965_326, 0.004_690_375_414_837_741_5),
            (1e-150, 26.122_961_190_593_983, 0.003_822_464_809_862_114_7),
            (1e-200, 30.205_594_179_579_64, 0.003_307_028_298_489_722),
            (1e-250, 33.799_586_172_694_84, 0.002_956_033_078_733_794_5),
            (1e-300, 37.047_096_299_361_2, 0.002_697_304_465_042_612),
        ];
        for (pf, beta, beta_se) in table {
            let (b, se) = beta_with_se(pf, pf / 10.0).unwrap();
            assert!((b / beta - 1.0).abs() < 1e-12, "{pf}: β = {b} vs {beta}");
            assert!(
                (se / beta_se - 1.0).abs() < 1e-10,
                "{pf}: se = {se} vs {beta_se}"
            );
        }
        // A subnormal P_f (1e-310; mpmath β = 37.663060331949524, se 0.0026532536387058643):
        // finite, and still close (the input itself carries only ~14 significant digits).
        let (b, se) = beta_with_se(1e-310, 1e-311).unwrap();
        assert!((b / 37.663_060_331_949_524 - 1.0).abs() < 1e-10, "{b}");
        assert!((se / 0.002_653_253_638_705_864 - 1.0).abs() < 1e-6, "{se}");
    }

    /// An n-point Gauss–Hermite rule integrates E[Z^k] exactly for k ≤ 2n − 1: E[Z²] = 1,
    /// E[Z⁴] = 3, E[Z⁶] = 15, E[Z⁸] = 105 (moments of N(0,1)).
    #[test]
    fn gauss_hermite_moments() {
        let gh = GaussHermite::new(6);
        let moment = |k: i32| {
            gh.nodes
                .iter()
                .zip(&gh.weights)
                .map(|(x, w)| w * x.powi(k))
                .sum::<f64>()
        };
        assert!((moment(0) - 1.0).abs() < 1e-13);
        assert!(moment(1).abs() < 1e-13);
        assert!((moment(2) - 1.0).abs() < 1e-12);
        assert!((moment(4) - 3.0).abs() < 1e-11);
        assert!((moment(6) - 15.0).abs() < 1e-10);
        assert!((moment(8) - 105.0).abs() < 1e-9);
    }
}
