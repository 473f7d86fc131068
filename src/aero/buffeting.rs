//! Buffeting forces on a deck section from the turbulence u (along-wind) and w (vertical, up)
//! (METHOD.md §4; Scanlan 1978 / Simiu & Scanlan 1996, eq. 6.3.14, quasi-steady):
//!
//! ```text
//! L_b = ½ρU²B [2C_L u/U + (C_L′ + C_D D_ref/B) w/U]
//! D_b = ½ρU²D_ref [2C_D u/U + C_D′ w/U]
//! M_b = ½ρU²B² [2C_M u/U + C_M′ w/U]
//! ```
//!
//! In the time domain the forces are quasi-steady (admittance χ = 1). The aerodynamic
//! admittance for frequency-domain use ([`Admittance::squared`]) is either 1, the exact Sears
//! function of a thin aerofoil |S(k)|² (Sears 1941) with k = ωb/U = πnB/U, or Liepmann's
//! approximation |χ|² = 1/(1 + 2πk) (Liepmann 1952).

use super::SectionForces;
use super::r#static::SectionCoefficients;

/// Aerodynamic admittance of the buffeting lift (frequency domain).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Admittance {
    QuasiSteady,
    Sears,
    Liepmann,
}

impl Admittance {
    /// In words, with its source: for the resolved plan (`check`, the run's metadata).
    pub fn describe(self) -> &'static str {
        match self {
            Admittance::QuasiSteady => "quasi-steady (χ = 1)",
            Admittance::Sears => "Sears (thin aerofoil, Sears 1941)",
            Admittance::Liepmann => "Liepmann (1/(1 + 2πk), Liepmann 1952)",
        }
    }

    /// |χ|² at frequency n (Hz), mean speed U and width B.
    pub fn squared(self, frequency_hz: f64, speed_mps: f64, width_m: f64) -> f64 {
        let k = std::f64::consts::PI * frequency_hz * width_m / speed_mps;
        match self {
            Admittance::QuasiSteady => 1.0,
            Admittance::Liepmann => 1.0 / (1.0 + 2.0 * std::f64::consts::PI * k),
            Admittance::Sears => {
                let (re, im) = super::flutter_derivatives::sears(k);
                re * re + im * im
            }
        }
    }
}

/// Quasi-steady buffeting forces per unit length at mean speed U and turbulence u, w (m/s).
#[inline]
pub fn buffeting_forces(
    c: &SectionCoefficients,
    rho_kg_m3: f64,
    speed_mps: f64,
    u_mps: f64,
    w_mps: f64,
) -> SectionForces {
    // ½ρU²·(x/U) = ½ρU·x: no division, finite at U = 0.
    let h = 0.5 * rho_kg_m3 * speed_mps;
    let b = c.width_m;
    SectionForces {
        drag_n_per_m: h * c.depth_m * (2.0 * c.drag * u_mps + c.drag_slope * w_mps),
        lift_n_per_m: h
            * b
            * (2.0 * c.lift * u_mps + (c.lift_slope + c.drag * c.depth_m / b) * w_mps),
        moment_nm_per_m: h * b * b * (2.0 * c.moment * u_mps + c.moment_slope * w_mps),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Sears function limits: |S(0)|² = 1; |S(k)|² → 1/(2πk) for k → ∞ (Sears 1941), within
    /// 5 % at k = 15 (the next term is O(k⁻²)). Liepmann's approximation shares both limits and
    /// lies below the exact function in between (Liepmann 1952 fits it as a conservative-low
    /// engineering form); at k = 15 the two agree within 2 %.
    #[test]
    fn sears_limits_and_liepmann_fit() {
        let b = 10.0;
        let u = 10.0;
        // k = πnB/U → n = kU/(πB)
        let n = |k: f64| k * u / (std::f64::consts::PI * b);
        assert!((Admittance::Sears.squared(n(1e-6), u, b) - 1.0).abs() < 1e-4);
        let k = 15.0;
        let s = Admittance::Sears.squared(n(k), u, b);
        assert!(
            (s * 2.0 * std::f64::consts::PI * k - 1.0).abs() < 0.05,
            "{s}"
        );
        for k in [0.05, 0.1, 0.3, 1.0, 2.0] {
            let (s, l) = (
                Admittance::Sears.squared(n(k), u, b),
                Admittance::Liepmann.squared(n(k), u, b),
            );
            assert!(l < s && l > 0.8 * s, "k = {k}: {s} vs {l}");
        }
        let (s, l) = (
            Admittance::Sears.squared(n(15.0), u, b),
            Admittance::Liepmann.squared(n(15.0), u, b),
        );
        assert!((s - l).abs() < 0.02 * s);
    }

    /// Buffeting lift of a flat plate to a vertical gust: ½ρU·B·2π·w (hand value).
    #[test]
    fn flat_plate_gust_lift() {
        let c = SectionCoefficients::flat_plate(20.0);
        let f = buffeting_forces(&c, 1.225, 30.0, 0.0, 1.0);
        let want = 0.5 * 1.225 * 30.0 * 20.0 * 2.0 * std::f64::consts::PI;
        assert!((f.lift_n_per_m - want).abs() < 1e-9 * want);
        assert_eq!(f.drag_n_per_m, 0.0);
    }
}
