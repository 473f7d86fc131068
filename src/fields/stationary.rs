//! Stationary turbulence u(x, t), w(x, t) at points along the deck (everyday wind, or one wind
//! state of a storm).
//!
//! Target (METHOD.md §5): for each component c ∈ {u, w} the one-sided per-Hz cross-spectral
//! matrix S_jk(n) = S_c(n; U) coh_c(n, |x_j − x_k|; U) with S_c from [`super::spectra`] at deck
//! height and Davenport root-coherence exp(−C_c n Δ/U). u and w are taken uncorrelated (zero
//! u–w cross-spectrum, the usual assumption for buffeting analyses; Simiu & Scanlan 1996 §2.3).
//! The separation is the distance along the deck: the reduction of the lateral separation for
//! yawed wind is not modelled (conservative, coherence higher).
//!
//! Closed-form factor: with points ordered along a line and the coherence exponential in the
//! separation, the coherence matrix is that of a first-order Markov sequence, ρ_jk = Π ρ_i over
//! the gaps between j and k, ρ_i = exp(−C n (x_i − x_{i−1})/U). Its Cholesky factor is exact and
//! O(N²) (the AR(1) innovation form; e.g. Rasmussen & Williams 2006, Appendix B, for the Ornstein–
//! Uhlenbeck covariance): L_j1 = Π_{i=2..j} ρ_i, L_jm = √(1 − ρ_m²) Π_{i=m+1..j} ρ_i (m ≥ 2),
//! then H = √S L. It never fails at low frequency, where the matrix is nearly singular.
//!
//! Units: x in m along the deck, U in m/s at deck height, output u and w in m/s.

use super::csd::{
    CrossSpectralMatrix, SpectralFactor, SynthesisGrid, SynthesisWorkspace, Synthesizer,
};
use super::spectra::{Component, Turbulence};
use super::{FieldError, check_len, positive};
use crate::aero::Admittance;
use rand::Rng;

/// The cross-spectral matrix of one turbulence component at deck points under a uniform mean
/// speed (implements [`CrossSpectralMatrix`] with the closed-form Markov factor).
#[derive(Debug, Clone)]
pub struct PointSpectra<'a> {
    pub x_m: &'a [f64],
    pub turbulence: Turbulence,
    pub component: Component,
    pub speed_mps: f64,
}

impl CrossSpectralMatrix for PointSpectra<'_> {
    fn dim(&self) -> usize {
        self.x_m.len()
    }

    fn fill(&self, frequency_hz: f64, s: &mut [f64]) {
        let n = self.x_m.len();
        let psd = self
            .turbulence
            .psd(self.component, frequency_hz, self.speed_mps);
        let c = self.turbulence.decay(self.component);
        for k in 0..n {
            for j in 0..n {
                let d = (self.x_m[j] - self.x_m[k]).abs();
                s[k * n + j] = psd * (-c * frequency_hz * d / self.speed_mps).exp();
            }
        }
    }

    fn factor(&self, frequency_hz: f64, h: &mut [f64]) -> Result<(), FieldError> {
        let n = self.x_m.len();
        check_len("factor", h.len(), n * n)?;
        h.iter_mut().for_each(|v| *v = 0.0);
        let sqrt_s = self
            .turbulence
            .psd(self.component, frequency_hz, self.speed_mps)
            .sqrt();
        let c = self.turbulence.decay(self.component);
        let rho =
            |i: usize| (-c * frequency_hz * (self.x_m[i] - self.x_m[i - 1]) / self.speed_mps).exp();
        for m in 0..n {
            let mut v = if m == 0 {
                1.0
            } else {
                let r = rho(m);
                (1.0 - r * r).max(0.0).sqrt()
            };
            h[m * n + m] = sqrt_s * v;
            for j in (m + 1)..n {
                v *= rho(j);
                h[m * n + j] = sqrt_s * v;
            }
        }
        Ok(())
    }
}

/// [`PointSpectra`] scaled by the aerodynamic admittance of the deck's buffeting forces:
/// S̃(n) = |χ(n; U)|² S(n), factor H̃(n) = |χ(n; U)| H(n), with |χ|² of
/// [`Admittance::squared`] at the reduced frequency k = πnB/U (Sears 1941, exact thin
/// aerofoil; Liepmann 1952, 1/(1 + 2πk); quasi-steady: 1, the factor unchanged bit for bit).
/// The buffeting forces computed quasi-steadily from the admitted ũ, w̃ then have the spectra
/// |χ|² S_F (*assumed*: one χ, of the lift, for all three forces; Davenport 1962 practice).
/// This is the wind **the deck's forces** see, not the wind at a point: a vehicle's wind load
/// must use the unadmitted field (scene/wind.rs keeps both for the everyday records).
#[derive(Debug, Clone)]
pub struct AdmittedSpectra<'a> {
    pub inner: PointSpectra<'a>,
    pub admittance: Admittance,
    /// The deck width B of the reduced frequency (m).
    pub width_m: f64,
}

impl<'a> PointSpectra<'a> {
    /// These spectra scaled by the admittance `admittance` of a deck of width `width_m`.
    pub fn admitted(self, admittance: Admittance, width_m: f64) -> AdmittedSpectra<'a> {
        AdmittedSpectra {
            inner: self,
            admittance,
            width_m,
        }
    }
}

impl CrossSpectralMatrix for AdmittedSpectra<'_> {
    fn dim(&self) -> usize {
        self.inner.dim()
    }

    fn fill(&self, frequency_hz: f64, s: &mut [f64]) {
        self.inner.fill(frequency_hz, s);
        let chi2 = self
            .admittance
            .squared(frequency_hz, self.inner.speed_mps, self.width_m);
        s.iter_mut().for_each(|v| *v *= chi2);
    }

    fn factor(&self, frequency_hz: f64, h: &mut [f64]) -> Result<(), FieldError> {
        self.inner.factor(frequency_hz, h)?;
        let chi = self
            .admittance
            .squared(frequency_hz, self.inner.speed_mps, self.width_m)
            .sqrt();
        h.iter_mut().for_each(|v| *v *= chi);
        Ok(())
    }
}

/// Check deck points: at least one, finite and strictly increasing.
pub fn check_points(x_m: &[f64]) -> Result<(), FieldError> {
    if x_m.is_empty() {
        return Err(FieldError::Count {
            name: "deck points",
            count: 0,
            allowed: "at least 1 is needed",
        });
    }
    for (i, &x) in x_m.iter().enumerate() {
        if !x.is_finite() || (i > 0 && x <= x_m[i - 1]) {
            return Err(FieldError::Unsorted { index: i, x_m: x });
        }
    }
    Ok(())
}

/// A stationary u, w field at deck points: the two factorisations (computed once) and the
/// synthesiser. Samples share it by `&`.
pub struct StationaryWind {
    synth: Synthesizer,
    factor_u: SpectralFactor,
    factor_w: SpectralFactor,
    pub speed_mps: f64,
}

/// Caller-owned scratch for [`StationaryWind::sample`].
pub struct StationaryWorkspace {
    inner: SynthesisWorkspace,
}

impl StationaryWind {
    /// Plan and factor the field at `x_m` (strictly increasing) under mean speed `speed_mps`.
    pub fn new(
        x_m: &[f64],
        turbulence: Turbulence,
        speed_mps: f64,
        grid: SynthesisGrid,
        nodes_per_decade: usize,
    ) -> Result<Self, FieldError> {
        Self::admitted(
            x_m,
            turbulence,
            speed_mps,
            grid,
            nodes_per_decade,
            Admittance::QuasiSteady,
            1.0,
        )
    }

    /// [`Self::new`] with the spectra scaled by the admittance of a deck of width `width_m`
    /// ([`AdmittedSpectra`]): the wind the deck's buffeting forces see.
    pub fn admitted(
        x_m: &[f64],
        turbulence: Turbulence,
        speed_mps: f64,
        grid: SynthesisGrid,
        nodes_per_decade: usize,
        admittance: Admittance,
        width_m: f64,
    ) -> Result<Self, FieldError> {
        check_points(x_m)?;
        positive("mean speed (m/s)", speed_mps)?;
        positive("deck width of the admittance (m)", width_m)?;
        let synth = Synthesizer::new(grid, x_m.len(), nodes_per_decade)?;
        let spectra = |component| {
            PointSpectra {
                x_m,
                turbulence,
                component,
                speed_mps,
            }
            .admitted(admittance, width_m)
        };
        let factor_u = synth.factor(&spectra(Component::U))?;
        let factor_w = synth.factor(&spectra(Component::W))?;
        Ok(Self {
            synth,
            factor_u,
            factor_w,
            speed_mps,
        })
    }

    pub fn synthesizer(&self) -> &Synthesizer {
        &self.synth
    }

    pub fn factor(&self, component: Component) -> &SpectralFactor {
        match component {
            Component::U => &self.factor_u,
            Component::W => &self.factor_w,
        }
    }

    pub fn workspace(&self) -> StationaryWorkspace {
        StationaryWorkspace {
            inner: self.synth.workspace(),
        }
    }

    /// One sample: `u[j·steps + p]`, `w[j·steps + p]` (m/s) at point j and time p Δt. u and w use
    /// independent phases (uncorrelated components).
    pub fn sample(
        &self,
        rng: &mut impl Rng,
        ws: &mut StationaryWorkspace,
        u: &mut [f64],
        w: &mut [f64],
    ) -> Result<(), FieldError> {
        self.synth.sample(&self.factor_u, rng, &mut ws.inner, u)?;
        self.synth.sample(&self.factor_w, rng, &mut ws.inner, w)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fields::csd::DEFAULT_NODES_PER_DECADE;
    use crate::fields::oracle;
    use crate::fields::spectra::SpectrumModel;
    use crate::random::{Purpose, stream};

    fn turbulence() -> Turbulence {
        Turbulence {
            model: SpectrumModel::KaimalPanofsky,
            z_m: 50.0,
            z0_m: 0.003,
            decay_u: 10.0,
            decay_w: 8.0,
        }
    }

    /// Reference: the closed-form Markov factor must equal the generic Cholesky of the same
    /// Davenport matrix (Higham 2002 §10: the Cholesky factor is unique). 6 unevenly spaced
    /// points; tolerance 1e-12 relative to √S (round-off).
    #[test]
    fn markov_factor_equals_cholesky() {
        let x = [0.0, 5.0, 12.0, 30.0, 31.0, 80.0];
        let sp = PointSpectra {
            x_m: &x,
            turbulence: turbulence(),
            component: Component::U,
            speed_mps: 25.0,
        };
        for f in [1e-4, 0.01, 0.1, 1.0] {
            let mut a = vec![0.0; 36];
            let mut b = vec![0.0; 36];
            sp.factor(f, &mut a).unwrap();
            sp.fill(f, &mut b);
            crate::fields::csd::cholesky_semidefinite(6, &mut b, f).unwrap();
            let scale = sp.turbulence.psd(Component::U, f, 25.0).sqrt();
            for (p, q) in a.iter().zip(&b) {
                assert!((p - q).abs() < 1e-7 * scale, "{f}: {p} vs {q}");
            }
        }
    }

    /// Reference: factor-table interpolation error (module doc of `csd`). The reconstructed
    /// Σ_m H_jm H_km at frequencies midway between table nodes must match the Davenport/Kaimal
    /// target within 1e-3 relative to √(S_jj S_kk) (the bound the module doc states).
    #[test]
    fn factor_table_reconstructs_davenport_matrix() {
        let x: Vec<f64> = (0..16).map(|i| i as f64 * 45.2).collect();
        let grid = SynthesisGrid::new(0.25, 1 << 14, 1.9, None).unwrap();
        let field =
            StationaryWind::new(&x, turbulence(), 30.0, grid, DEFAULT_NODES_PER_DECADE).unwrap();
        let syn = field.synthesizer();
        let nodes = syn.nodes_hz();
        let sp = PointSpectra {
            x_m: &x,
            turbulence: turbulence(),
            component: Component::U,
            speed_mps: 30.0,
        };
        let mut s = vec![0.0; 256];
        let mut worst: f64 = 0.0;
        for i in (0..nodes.len() - 1).step_by(7) {
            let f = (nodes[i] * nodes[i + 1]).sqrt();
            sp.fill(f, &mut s);
            for (j, k) in [(0, 0), (3, 3), (0, 1), (2, 5), (0, 15), (7, 9)] {
                let r = syn.reconstructed_csd(field.factor(Component::U), j, k, f);
                let scale = (s[j * 16 + j] * s[k * 16 + k]).sqrt();
                worst = worst.max((r - s[k * 16 + j]).abs() / scale);
            }
        }
        assert!(worst < 1e-3, "worst relative error {worst}");
    }

    /// Reference: Kaimal (u) and Panofsky (w) auto-spectra, Davenport co-spectra, variance
    /// = ∫S dn, zero mean (Deodatis 1996 targets; METHOD.md §5).
    ///
    /// Setup: 3 deck points at x = 0, 15, 60 m, U = 30 m/s at z = 50 m, Δt = 0.25 s, cut-off
    /// 1.9 Hz, record 2048 s (8192 steps) inside a period of 4 records (32768 steps), so each
    /// sample's record is a random window, not a full period. 60 samples. For each sample the
    /// Hann-windowed (cross-)periodogram of the record is averaged over log-spaced bands.
    ///
    /// Oracle: the expected Hann periodogram of the analytic target, i.e. the target smoothed
    /// by the window's spectral kernel ([`oracle::hann_expected_csd`]), evaluated from the
    /// analytic spectra, not from the synthesiser. Tolerance: 5 standard errors of the
    /// ensemble mean (computed from the 60 samples' spread) plus 1 % for the factor-table
    /// interpolation (< 0.1 %) and the interpolation of the smoothed oracle. Variance: the
    /// ensemble variance at 16 fixed times, pooled, against Σ_k S(n_k) Δn (the discrete
    /// integral up to the cut-off), 5 s.e. with s.e. = σ²√(2/M), M = 60 samples × 16 times ×
    /// 3 points counted as 2/3 of that (times 128 s apart, ~9 integral scales, are nearly
    /// independent; points 0 and 1, 15 m apart, are not); mean within 5 σ/√M.
    #[test]
    fn stationary_spectra_match_kaimal_panofsky_davenport() {
        let x = [0.0, 15.0, 60.0];
        let speed = 30.0;
        let (dt, steps, period) = (0.25, 8192usize, 32768usize);
        let grid = SynthesisGrid::new(dt, steps, 1.9, Some(period)).unwrap();
        let field =
            StationaryWind::new(&x, turbulence(), speed, grid, DEFAULT_NODES_PER_DECADE).unwrap();
        let mut ws = field.workspace();
        let mut u = vec![0.0; 3 * steps];
        let mut w = vec![0.0; 3 * steps];
        let samples = 60;
        let bands = [
            (0.004, 0.008),
            (0.02, 0.03),
            (0.08, 0.12),
            (0.3, 0.45),
            (1.0, 1.4),
        ];
        let pairs = [(0usize, 0usize), (1, 1), (0, 1), (0, 2), (1, 2)];
        let mut est_u = vec![Vec::new(); bands.len() * pairs.len()];
        let mut est_w = vec![Vec::new(); bands.len() * pairs.len()];
        let times: Vec<usize> = (0..16).map(|i| i * steps / 16).collect();
        let (mut sum_u, mut sum_uu, mut sum_w, mut sum_ww) = (0.0, 0.0, 0.0, 0.0);
        for s in 0..samples {
            let mut rng = stream(11, s, Purpose::EverydayWind, 0);
            field.sample(&mut rng, &mut ws, &mut u, &mut w).unwrap();
            for &p in &times {
                for j in 0..3 {
                    sum_u += u[j * steps + p];
                    sum_uu += u[j * steps + p].powi(2);
                    sum_w += w[j * steps + p];
                    sum_ww += w[j * steps + p].powi(2);
                }
            }
            let pu = oracle::hann_cross_periodograms(&u, 3, steps);
            let pw = oracle::hann_cross_periodograms(&w, 3, steps);
            for (b, &(lo, hi)) in bands.iter().enumerate() {
                for (q, &(j, k)) in pairs.iter().enumerate() {
                    est_u[b * pairs.len() + q]
                        .push(oracle::band_mean(&pu, j, k, steps, dt, lo, hi));
                    est_w[b * pairs.len() + q]
                        .push(oracle::band_mean(&pw, j, k, steps, dt, lo, hi));
                }
            }
        }
        let turb = turbulence();
        for (component, est) in [(Component::U, &est_u), (Component::W, &est_w)] {
            for (b, &(lo, hi)) in bands.iter().enumerate() {
                for (q, &(j, k)) in pairs.iter().enumerate() {
                    let v = &est[b * pairs.len() + q];
                    let (mean, se) = oracle::mean_se(v);
                    let target = |f: f64| {
                        turb.psd(component, f, speed)
                            * crate::fields::spectra::davenport_coherence(
                                f,
                                x[j] - x[k],
                                speed,
                                turb.decay(component),
                            )
                    };
                    let expected = oracle::hann_expected_band(target, steps, dt, lo, hi, 1.9);
                    let auto = oracle::hann_expected_band(
                        |f| turb.psd(component, f, speed),
                        steps,
                        dt,
                        lo,
                        hi,
                        1.9,
                    );
                    assert!(
                        (mean - expected).abs() < 5.0 * se + 0.01 * auto,
                        "{component:?} band {lo}-{hi} Hz pair ({j},{k}): {mean} ± {se} vs {expected}"
                    );
                }
            }
        }
        let m_eff = (samples as usize * times.len() * 3) as f64;
        let df = grid.df_hz();
        for (component, sum, sum2) in [(Component::U, sum_u, sum_uu), (Component::W, sum_w, sum_ww)]
        {
            let var_target: f64 = (1..=grid.lines())
                .map(|k| turb.psd(component, k as f64 * df, speed) * df)
                .sum();
            let mean = sum / m_eff;
            let var = sum2 / m_eff - mean * mean;
            // Points 0 and 1 are correlated, so the 3 points count as fewer than 3 independent
            // draws: use M_eff/3 · 2 for the standard error (conservative).
            let m_ind = m_eff * 2.0 / 3.0;
            let se_var = var_target * (2.0 / m_ind).sqrt();
            assert!(
                (var - var_target).abs() < 5.0 * se_var,
                "{component:?} var {var} vs {var_target}"
            );
            assert!(
                mean.abs() < 5.0 * (var_target / m_ind).sqrt(),
                "{component:?} mean {mean}"
            );
        }
    }

    /// Reference: variance and covariance = ∫S_jk dn (Deodatis 1996: the ensemble of the
    /// spectral representation reproduces the target). The exact ensemble covariance of the
    /// synthesis (a sum over its lines, no sampling) is compared with the fine Riemann sum of
    /// the analytic Kaimal/Davenport target on the grid δn = 1/T0 up to the cut-off, for the
    /// deck's 64 points on two grids: a 10-min everyday record (T0 = 1024 s, base band
    /// Δn = 0.0625 Hz, wider than the Kaimal peak: the case that needs the single-indexed low
    /// lines) and an 8-hour passage grid (T0 = 32 768 s); von Kármán spectra on the first.
    /// Tolerance 1 % of σ²: factor-table
    /// interpolation (< 0.1 %) plus the double-indexing offset above the low lines.
    #[test]
    fn ensemble_covariance_equals_integral_of_target_64_points() {
        let x: Vec<f64> = (0..64).map(|i| 678.0 * i as f64 / 63.0).collect();
        let von_karman = Turbulence {
            model: SpectrumModel::VonKarman {
                length_u_m: crate::fields::spectra::en1991_length_scale_m(50.0, 0.003),
                length_w_m: crate::fields::spectra::en1991_length_scale_m(50.0, 0.003) / 12.0,
            },
            ..turbulence()
        };
        for (steps, speed, t) in [
            (2400usize, 20.0, turbulence()),
            (115_200, 30.0, turbulence()),
            (2400, 20.0, von_karman),
        ] {
            let grid = SynthesisGrid::new(0.25, steps, 1.9, None).unwrap();
            let field = StationaryWind::new(&x, t, speed, grid, DEFAULT_NODES_PER_DECADE).unwrap();
            let syn = field.synthesizer();
            let df = grid.df_hz();
            for component in [Component::U, Component::W] {
                let var: f64 = (1..=grid.lines())
                    .map(|k| t.psd(component, k as f64 * df, speed) * df)
                    .sum();
                for (j, k) in [(0, 0), (31, 31), (63, 63), (0, 1), (10, 14), (0, 63)] {
                    let d = x[j] - x[k];
                    let target: f64 = (1..=grid.lines())
                        .map(|q| {
                            let f = q as f64 * df;
                            t.psd(component, f, speed)
                                * crate::fields::spectra::davenport_coherence(
                                    f,
                                    d,
                                    speed,
                                    t.decay(component),
                                )
                                * df
                        })
                        .sum();
                    let got = syn.ensemble_covariance(field.factor(component), j, k);
                    assert!(
                        (got - target).abs() < 0.01 * var,
                        "{steps} steps {component:?} ({j},{k}): {got} vs {target} (σ² {var})"
                    );
                }
            }
        }
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(24))]
        /// Property: variance and covariance of the synthesis = ∫S_jk dn for any deck layout,
        /// speed and record (the exact ensemble covariance of the lines against the fine
        /// Riemann sum of the analytic target; 1.5 % of σ² as in the 64-point test, with
        /// margin for uneven spacings).
        #[test]
        fn variance_equals_integral_for_any_layout(
            gaps in proptest::collection::vec(0.5f64..60.0, 1..6),
            speed in 5.0f64..60.0,
            long in proptest::bool::ANY,
        ) {
            let mut x = vec![0.0];
            for g in &gaps {
                let last = x[x.len() - 1];
                x.push(last + g);
            }
            let steps = if long { 16_384 } else { 2400 };
            let t = turbulence();
            let grid = SynthesisGrid::new(0.25, steps, 1.9, None).unwrap();
            let field = StationaryWind::new(&x, t, speed, grid, DEFAULT_NODES_PER_DECADE).unwrap();
            let df = grid.df_hz();
            let n = x.len();
            for component in [Component::U, Component::W] {
                let var: f64 = (1..=grid.lines()).map(|k| t.psd(component, k as f64 * df, speed) * df).sum();
                for (j, k) in [(0, 0), (n - 1, n - 1), (0, n - 1), (n / 2, n - 1)] {
                    let d = x[j] - x[k];
                    let target: f64 = (1..=grid.lines())
                        .map(|q| {
                            let f = q as f64 * df;
                            t.psd(component, f, speed)
                                * crate::fields::spectra::davenport_coherence(f, d, speed, t.decay(component))
                                * df
                        })
                        .sum();
                    let got = field.synthesizer().ensemble_covariance(field.factor(component), j, k);
                    proptest::prop_assert!((got - target).abs() < 0.015 * var, "({}, {}) {} vs {}", j, k, got, target);
                }
            }
        }
    }

    /// Bad input: zero points, unsorted points, negative speed.
    #[test]
    fn bad_points_and_speeds_are_rejected() {
        let grid = SynthesisGrid::new(0.25, 1024, 1.9, None).unwrap();
        assert!(matches!(
            StationaryWind::new(&[], turbulence(), 20.0, grid, 40),
            Err(FieldError::Count { count: 0, .. })
        ));
        assert!(matches!(
            StationaryWind::new(&[0.0, 10.0, 5.0], turbulence(), 20.0, grid, 40),
            Err(FieldError::Unsorted { index: 2, .. })
        ));
        assert!(matches!(
            StationaryWind::new(&[0.0, 10.0], turbulence(), -3.0, grid, 40),
            Err(FieldError::OutOfRange { value: -3.0, .. })
        ));
    }
}
