//! Flutter derivatives H_i*, A_i*, P_i* (i = 1..6) of a deck section against the reduced
//! frequency K = Bω/U (METHOD.md §4; Scanlan & Tomko 1971; Simiu & Scanlan 1996, §5.3).
//!
//! Scanlan's self-excited forces per unit length, h and L **downwards**, α and M nose-up,
//! p and D along-wind:
//!
//! ```text
//! L_se = ½ρU²B [K H1* ḣ/U + K H2* Bα̇/U + K² H3* α + K² H4* h/B + K H5* ṗ/U + K² H6* p/B]
//! M_se = ½ρU²B²[K A1* ḣ/U + K A2* Bα̇/U + K² A3* α + K² A4* h/B + K A5* ṗ/U + K² A6* p/B]
//! D_se = ½ρU²B [K P1* ṗ/U + K P2* Bα̇/U + K² P3* α + K² P4* p/B + K P5* ḣ/U + K² P6* h/B]
//! ```
//!
//! Sources:
//! * [`FlutterDerivatives::FlatPlate`]: Theodorsen's (1935) thin aerofoil about mid-chord,
//!   circulatory and apparent-mass terms, written in Scanlan's form with k = K/2 and the
//!   Theodorsen function C(k) = F + iG (derivation: harmonic motion, C·x = F x + (G/ω) ẋ):
//!   H1* = −2πF/K, H2* = −(π/2K)(1 + F + 4G/K), H3* = −(2π/K²)(F − KG/4),
//!   H4* = (π/2)(1 + 4G/K), A1* = πF/(2K), A2* = −(π/8K)(1 − F − 4G/K),
//!   A3* = (π/2K²)(F − KG/4 + K²/32), A4* = −πG/(2K); lateral and drag terms zero.
//! * [`FlutterDerivatives::QuasiSteady`]: H1* = −(C_L′ + C_D D/B)/K, H3* = −C_L′/K²,
//!   A1* = C_M′/K, A3* = C_M′/K², P1* = −2C_D(D/B)/K, all others zero (METHOD.md §4;
//!   Scanlan 1993 quasi-steady limit).
//! * [`FlutterDerivatives::Tabulated`]: measured values at increasing K, linear interpolation;
//!   outside the table the end values are held (documented clamping: wind-tunnel tables rarely
//!   reach the still-air or very-high-speed ends, where the forces are small or unused).
//!
//! Valid range: K > 0. The Theodorsen function is evaluated from Bessel-function series
//! (Abramowitz & Stegun 1964, eqs. 9.1.10, 9.1.11), tabulated once and interpolated
//! ([`theodorsen`]), for k ≤ 20 and from the Hankel asymptotics
//! (A&S 9.2.7–9.2.10) above, F = ½ + 1/(16k²), G = −1/(8k) (checked against the series at
//! k = 20 to 1e-5).

use super::r#static::SectionCoefficients;
use super::{AeroError, invalid};
use std::f64::consts::PI;

/// The 18 flutter derivatives at one reduced frequency.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Derivatives {
    /// H1*..H6* (index 0..5).
    pub h: [f64; 6],
    /// A1*..A6*.
    pub a: [f64; 6],
    /// P1*..P6*.
    pub p: [f64; 6],
}

/// A table of flutter derivatives measured at increasing K = Bω/U.
#[derive(Debug, Clone, PartialEq)]
pub struct DerivativeTable {
    pub reduced_frequency: Vec<f64>,
    pub values: Vec<Derivatives>,
}

/// Where the flutter derivatives come from.
#[derive(Debug, Clone, PartialEq)]
pub enum FlutterDerivatives {
    FlatPlate,
    QuasiSteady(SectionCoefficients),
    Tabulated(DerivativeTable),
}

impl FlutterDerivatives {
    pub fn validate(&self) -> Result<(), AeroError> {
        match self {
            FlutterDerivatives::FlatPlate => Ok(()),
            FlutterDerivatives::QuasiSteady(c) => c.validate(),
            FlutterDerivatives::Tabulated(t) => {
                let k = &t.reduced_frequency;
                if k.is_empty() || k.len() != t.values.len() {
                    return Err(invalid(
                        "flutter derivative table",
                        format!("{} K values, {} rows", k.len(), t.values.len()),
                        "at least one row, one K per row",
                    ));
                }
                if !k.iter().all(|x| x.is_finite()) {
                    return Err(invalid(
                        "flutter derivative table K",
                        "non-finite",
                        "finite K",
                    ));
                }
                if let Some(w) = k.windows(2).position(|w| w[1] <= w[0]) {
                    return Err(invalid(
                        &format!("flutter derivative table K[{}]", w + 1),
                        k[w + 1],
                        "K strictly increasing",
                    ));
                }
                if k[0] <= 0.0 || !k.iter().all(|x| x.is_finite()) {
                    return Err(invalid(
                        "flutter derivative table K[0]",
                        k[0],
                        "finite K > 0",
                    ));
                }
                let finite = t
                    .values
                    .iter()
                    .all(|d| d.h.iter().chain(&d.a).chain(&d.p).all(|x| x.is_finite()));
                if !finite {
                    return Err(invalid(
                        "flutter derivative table",
                        "non-finite value",
                        "finite values",
                    ));
                }
                Ok(())
            }
        }
    }

    /// The derivatives at reduced frequency K = Bω/U (> 0).
    pub fn at(&self, k_reduced: f64) -> Derivatives {
        let kk = k_reduced.max(1e-9);
        match self {
            FlutterDerivatives::FlatPlate => {
                let (f, g) = theodorsen(0.5 * kk);
                let mut d = Derivatives::default();
                d.h[0] = -2.0 * PI * f / kk;
                d.h[1] = -(PI / (2.0 * kk)) * (1.0 + f + 4.0 * g / kk);
                d.h[2] = -(2.0 * PI / (kk * kk)) * (f - kk * g / 4.0);
                d.h[3] = 0.5 * PI * (1.0 + 4.0 * g / kk);
                d.a[0] = PI * f / (2.0 * kk);
                d.a[1] = -(PI / (8.0 * kk)) * (1.0 - f - 4.0 * g / kk);
                d.a[2] = (PI / (2.0 * kk * kk)) * (f - kk * g / 4.0 + kk * kk / 32.0);
                d.a[3] = -PI * g / (2.0 * kk);
                d
            }
            FlutterDerivatives::QuasiSteady(c) => {
                let r = c.depth_m / c.width_m;
                let mut d = Derivatives::default();
                d.h[0] = -(c.lift_slope + c.drag * r) / kk;
                d.h[2] = -c.lift_slope / (kk * kk);
                d.a[0] = c.moment_slope / kk;
                d.a[2] = c.moment_slope / (kk * kk);
                d.p[0] = -2.0 * c.drag * r / kk;
                d
            }
            FlutterDerivatives::Tabulated(t) => {
                let k = &t.reduced_frequency;
                let n = k.len();
                if n == 1 || kk <= k[0] {
                    return t.values[0];
                }
                if kk >= k[n - 1] {
                    return t.values[n - 1];
                }
                let j = k.partition_point(|x| *x <= kk).clamp(1, n - 1);
                let s = (kk - k[j - 1]) / (k[j] - k[j - 1]);
                let (a, b) = (&t.values[j - 1], &t.values[j]);
                let lerp =
                    |x: &[f64; 6], y: &[f64; 6]| std::array::from_fn(|i| x[i] + s * (y[i] - x[i]));
                Derivatives {
                    h: lerp(&a.h, &b.h),
                    a: lerp(&a.a, &b.a),
                    p: lerp(&a.p, &b.p),
                }
            }
        }
    }
}

/// Bessel functions J0, J1, Y0, Y1 of a real argument 0 < x ≤ 20 by their power series
/// (A&S 9.1.10 for J_n; 9.1.11 for Y_n with ψ(m+1) = H_m − γ). Double precision holds to
/// ~1e-10 at x = 20 (largest term ≈ e^x/(2πx)).
fn bessel_series(x: f64) -> (f64, f64, f64, f64) {
    const EULER_GAMMA: f64 = 0.577_215_664_901_532_9;
    let q = -0.25 * x * x;
    let half = 0.5 * x;
    let (mut j0, mut j1) = (0.0, 0.0);
    let (mut s0, mut s1) = (0.0, 0.0);
    // term0_m = q^m/(m!)², term1_m = (x/2) q^m/(m!(m+1)!)
    let mut t0 = 1.0;
    let mut t1 = half;
    let mut harmonic = 0.0; // H_m
    for m in 0..200 {
        let mf = m as f64;
        if m > 0 {
            t0 *= q / (mf * mf);
            t1 *= q / (mf * (mf + 1.0));
            harmonic += 1.0 / mf;
        }
        let psi1 = harmonic - EULER_GAMMA; // ψ(m+1)
        let psi2 = harmonic + 1.0 / (mf + 1.0) - EULER_GAMMA; // ψ(m+2)
        j0 += t0;
        j1 += t1;
        s0 += psi1 * t0;
        s1 += (psi1 + psi2) * t1;
        if t0.abs() < 1e-18 * j0.abs().max(1e-300) && m > 2 * x as usize + 5 {
            break;
        }
    }
    let ln = half.ln();
    let y0 = (2.0 / PI) * (ln * j0 - s0);
    let y1 = -2.0 / (PI * x) + (2.0 / PI) * ln * j1 - s1 / PI;
    (j0, j1, y0, y1)
}

/// Theodorsen's function C(k) = F(k) + iG(k) = H₁⁽²⁾(k)/(H₁⁽²⁾(k) + iH₀⁽²⁾(k)), k = bω/U
/// (Theodorsen 1935, NACA Report 496), with H_n⁽²⁾ = J_n − iY_n:
/// F = [J1(J1 + Y0) + Y1(Y1 − J0)]/D, G = −(Y1Y0 + J1J0)/D, D = (J1 + Y0)² + (Y1 − J0)².
///
/// Evaluated from a table of [`theodorsen_series`] on [`THEODORSEN_TABLE_K`], uniform in ln k
/// ([`THEODORSEN_TABLE_NODES`] nodes), by the four-point Lagrange cubic in ln k (error
/// h⁴/24·max|f⁗| with h = 0.0048; within 1e-8 of the series, test
/// `theodorsen_table_matches_series`, against the 1e-4 of published tables); the
/// series itself below the table (a few terms there) and the asymptote above k = 20. The
/// aeroelastic solvers evaluate C(k) for every mode at every refresh of Ū, where the series
/// (up to ~50 terms with logarithms) dominated their cost.
pub fn theodorsen(k: f64) -> (f64, f64) {
    let (lo, hi) = THEODORSEN_TABLE_K;
    if !(k > lo && k < hi) {
        return theodorsen_series(k);
    }
    let table = theodorsen_table();
    let s = (k / lo).ln() / theodorsen_table_step();
    // Nodes i−1, i, i+1, i+2 around s ∈ [i, i+1], kept inside the table.
    let i = (s.floor() as usize).clamp(1, THEODORSEN_TABLE_NODES - 3);
    let t = s - i as f64;
    let w = [
        -t * (t - 1.0) * (t - 2.0) / 6.0,
        (t + 1.0) * (t - 1.0) * (t - 2.0) / 2.0,
        -(t + 1.0) * t * (t - 2.0) / 2.0,
        (t + 1.0) * t * (t - 1.0) / 6.0,
    ];
    let (mut f, mut g) = (0.0, 0.0);
    for (wj, &(fj, gj)) in w.iter().zip(&table[i - 1..i + 3]) {
        f += wj * fj;
        g += wj * gj;
    }
    (f, g)
}

/// The k range of the table behind [`theodorsen`] (the series is used outside it).
pub const THEODORSEN_TABLE_K: (f64, f64) = (1e-3, 20.0);
/// Nodes of that table, uniform in ln k.
pub const THEODORSEN_TABLE_NODES: usize = 2048;

/// Node spacing of that table in ln k.
fn theodorsen_table_step() -> f64 {
    let (lo, hi) = THEODORSEN_TABLE_K;
    (hi / lo).ln() / (THEODORSEN_TABLE_NODES - 1) as f64
}

fn theodorsen_table() -> &'static [(f64, f64)] {
    static TABLE: std::sync::OnceLock<Vec<(f64, f64)>> = std::sync::OnceLock::new();
    TABLE.get_or_init(|| {
        let (lo, h) = (THEODORSEN_TABLE_K.0, theodorsen_table_step());
        (0..THEODORSEN_TABLE_NODES)
            .map(|i| theodorsen_series((lo.ln() + h * i as f64).exp()))
            .collect()
    })
}

/// [`theodorsen`] from the Bessel series directly (k ≤ 20) or the asymptote (k > 20).
pub fn theodorsen_series(k: f64) -> (f64, f64) {
    if k <= 0.0 {
        return (1.0, 0.0);
    }
    if k > 20.0 {
        // F = ½ + 1/(16k²) + O(k⁻⁴), G = −1/(8k) + O(k⁻³).
        return (0.5 + 1.0 / (16.0 * k * k), -1.0 / (8.0 * k));
    }
    let (j0, j1, y0, y1) = bessel_series(k);
    let d = (j1 + y0).powi(2) + (y1 - j0).powi(2);
    (
        (j1 * (j1 + y0) + y1 * (y1 - j0)) / d,
        -(y1 * y0 + j1 * j0) / d,
    )
}

/// The Sears function S(k) = [J0(k) − iJ1(k)]C(k) + iJ1(k) (Sears 1941), as (Re, Im).
pub fn sears(k: f64) -> (f64, f64) {
    if k <= 0.0 {
        return (1.0, 0.0);
    }
    if k > 20.0 {
        // |S|² → 1/(2πk) (Sears 1941); phase is irrelevant to the admittance magnitude.
        return ((1.0 / (2.0 * PI * k)).sqrt(), 0.0);
    }
    let (j0, j1, _, _) = bessel_series(k);
    let (f, g) = theodorsen(k);
    // (j0 − i j1)(f + i g) + i j1
    (j0 * f + j1 * g, j0 * g - j1 * f + j1)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Bessel values at x = 1 and 5 (A&S Table 9.1, 8–10 digits): the series must match to
    /// 1e-9.
    #[test]
    fn bessel_abramowitz_stegun_table_9_1() {
        let (j0, j1, y0, y1) = bessel_series(1.0);
        assert!((j0 - 0.765_197_686_6).abs() < 1e-9);
        assert!((j1 - 0.440_050_585_7).abs() < 1e-9);
        assert!((y0 - 0.088_256_964_2).abs() < 1e-9);
        assert!((y1 + 0.781_212_821_3).abs() < 1e-9);
        let (j0, j1, y0, y1) = bessel_series(5.0);
        assert!((j0 + 0.177_596_771_3).abs() < 1e-9);
        assert!((j1 + 0.327_579_137_6).abs() < 1e-9);
        assert!((y0 + 0.308_517_625_2).abs() < 1e-9);
        assert!((y1 - 0.147_863_143_4).abs() < 1e-9);
    }

    /// Theodorsen's function (tabulated to 4 digits in Bisplinghoff, Ashley & Halfman 1955, ch. 5):
    /// k = 0.1 → F = 0.8319, G = −0.1723; k = 0.5 → 0.5979, −0.1507; k = 1 → 0.5394, −0.1003.
    /// The series and the k > 20 asymptote join within 2e-5 (the O(k⁻³) remainder).
    #[test]
    fn theodorsen_function_bah_table() {
        for (k, f, g) in [
            (0.1, 0.8319, -0.1723),
            (0.5, 0.5979, -0.1507),
            (1.0, 0.5394, -0.1003),
        ] {
            let (ff, gg) = theodorsen(k);
            assert!(
                (ff - f).abs() < 1e-4 && (gg - g).abs() < 1e-4,
                "k = {k}: {ff} {gg}"
            );
        }
        let (a, b) = theodorsen(19.999);
        let (c, d) = theodorsen(20.001);
        assert!(
            (a - c).abs() < 2e-5 && (b - d).abs() < 2e-5,
            "{a} {b} vs {c} {d}"
        );
    }

    /// The table behind `theodorsen` against the series at 20,000 points spread over the
    /// table's range (nodes and midpoints included), and the two ends.
    #[test]
    fn theodorsen_table_matches_series() {
        let (lo, hi) = THEODORSEN_TABLE_K;
        let mut worst = 0.0_f64;
        for i in 0..=20_000 {
            let k = lo * (hi / lo).powf(i as f64 / 20_000.0);
            let (f, g) = theodorsen(k);
            let (fs, gs) = theodorsen_series(k);
            worst = worst.max((f - fs).abs()).max((g - gs).abs());
        }
        // Measured 5.6e-9 (the series' own rounding near k = 20 included).
        assert!(worst < 1e-8, "worst {worst:e}");
        assert!(
            worst > 0.0,
            "the table is interpolated, not the series itself"
        );
        assert_eq!(theodorsen(0.5 * lo), theodorsen_series(0.5 * lo));
        assert_eq!(theodorsen(25.0), theodorsen_series(25.0));
    }

    /// The flat plate tends to the quasi-steady flat plate as K → 0 for the circulatory
    /// stiffness terms: K²H3* → −2π (C_L′ = 2π), K²A3* → π/2 (C_M′ about mid-chord).
    #[test]
    fn flat_plate_quasi_steady_limit() {
        let k = 1e-3;
        let d = FlutterDerivatives::FlatPlate.at(k);
        assert!((k * k * d.h[2] + 2.0 * PI).abs() < 0.02);
        assert!((k * k * d.a[2] - 0.5 * PI).abs() < 0.01);
        let q = FlutterDerivatives::QuasiSteady(SectionCoefficients::flat_plate(1.0)).at(k);
        assert!((k * k * q.h[2] + 2.0 * PI).abs() < 1e-12);
    }

    /// Tabulated derivatives interpolate linearly and hold the end values.
    #[test]
    fn tabulated_interpolation() {
        let mut a = Derivatives::default();
        let mut b = Derivatives::default();
        a.h[0] = -1.0;
        b.h[0] = -3.0;
        let t = FlutterDerivatives::Tabulated(DerivativeTable {
            reduced_frequency: vec![0.5, 1.5],
            values: vec![a, b],
        });
        t.validate().unwrap();
        assert!((t.at(1.0).h[0] + 2.0).abs() < 1e-12);
        assert_eq!(t.at(0.1).h[0], -1.0);
        assert_eq!(t.at(9.0).h[0], -3.0);
        let bad = FlutterDerivatives::Tabulated(DerivativeTable {
            reduced_frequency: vec![1.0, 0.5],
            values: vec![a, b],
        });
        assert!(bad.validate().is_err());
    }
}
