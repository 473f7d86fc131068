//! Road-surface roughness r(x) for the two wheel tracks (METHOD.md §1).
//!
//! * PSD (Dodds & Robson 1973 with both exponents 2, as in Zhang, Cai, Pan & Zhang 2014):
//!   φ(n) = φ(n0) (n/n0)^−2 for n1 ≤ n ≤ n2 (n in cycle/m, φ in m³/cycle, one-sided per
//!   cycle/m), zero outside. Variance ∫φ dn = φ(n0) n0² (1/n1 − 1/n2).
//! * Classes, two conventions: the Cai group (n0 = 1/(2π) cycle/m): very good 2e-6, good 8e-6,
//!   average 32e-6, poor 128e-6, very poor 512e-6 m³/cycle; ISO 8608:2016 (n0 = 0.1 cycle/m)
//!   geometric means A–E: 16, 64, 256, 1024, 4096 e-6 m³.
//! * Synthesis (paper eq. 5; Wang & Huang 1992): r(x) = Σ_k √(2φ(n_k)Δn) cos(2πn_k x + θ_k),
//!   n_k = kΔn, Δn = 1/(L dx), θ_k ~ U(0, 2π), as one inverse FFT of length L (the period,
//!   ≥ the profile); the slope r′(x) comes from the same FFT (packed as the imaginary part).
//!   The spacing must satisfy the sampling theorem dx < 1/(2 n2).
//! * Two tracks: fully correlated (the default, METHOD.md §1), or with a coherence γ(n) between
//!   them: right = Σ a_k [γ_k cos(·+θ_k) + √(1 − γ_k²) cos(·+ψ_k)], ψ_k independent — the
//!   2×2 Cholesky factor of the track cross-spectral matrix. Model offered:
//!   γ(n) = exp(−c n s) with s the track spacing (m) and decay c (*assumed* form; an
//!   exponential coherence like Davenport's; a study input, off by default).
//! * Approach-slab fault (Green 1990; Shi, Cai & Chen 2008): a step of height h at x_f, or a
//!   linear ramp of length ℓ, added to both tracks.
//! * Deterioration, Paterson (1987): IRI_t = 1.04 e^{ηt} [IRI_0 + 263 (1 + SNC)^−5 NE4_t] (m/km),
//!   NE4_t cumulative ESALs in millions; φ(n0) = 6.1972e-9 exp(IRI/0.42808) + 2e-6 m³/cycle
//!   in the Cai convention (Zhang, Cai & Pan 2013, *recalled*, METHOD.md §1).

use super::{FieldError, check_len, non_negative, positive};
use rand::{Rng, RngExt};
use rustfft::num_complex::Complex64;
use rustfft::{Fft, FftPlanner};
use std::sync::Arc;

/// n0 of the Cai-group convention, 1/(2π) cycle/m.
pub const CAI_N0: f64 = 1.0 / std::f64::consts::TAU;
/// n0 of ISO 8608, 0.1 cycle/m.
pub const ISO_N0: f64 = 0.1;

/// Which table of classes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RoadConvention {
    /// Cai group, n0 = 1/(2π): very good … very poor.
    Cai,
    /// ISO 8608, n0 = 0.1: A … E.
    Iso8608,
}

/// Road class, ordered from the smoothest: very good / A … very poor / E.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RoadClass {
    VeryGood,
    Good,
    Average,
    Poor,
    VeryPoor,
}

impl RoadClass {
    /// The class's name in a study file (Cai convention; ISO 8608 calls them A–E).
    pub fn name(self) -> &'static str {
        ["very_good", "good", "average", "poor", "very_poor"][self.index()]
    }

    fn index(self) -> usize {
        match self {
            Self::VeryGood => 0,
            Self::Good => 1,
            Self::Average => 2,
            Self::Poor => 3,
            Self::VeryPoor => 4,
        }
    }
}

/// φ(n) = φ0 (n/n0)^−2 on [n1, n2].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RoadRoughness {
    /// φ(n0), m³/cycle.
    pub phi_n0_m3: f64,
    /// Reference wavenumber n0, cycle/m.
    pub n0_cycle_per_m: f64,
    /// Lower and upper cut-offs, cycle/m.
    pub n1_cycle_per_m: f64,
    pub n2_cycle_per_m: f64,
}

impl RoadRoughness {
    /// The class value of `convention` (table in the module doc) with cut-offs n1, n2.
    pub fn class(convention: RoadConvention, class: RoadClass, n1: f64, n2: f64) -> Self {
        let (table, n0) = match convention {
            RoadConvention::Cai => ([2e-6, 8e-6, 32e-6, 128e-6, 512e-6], CAI_N0),
            RoadConvention::Iso8608 => ([16e-6, 64e-6, 256e-6, 1024e-6, 4096e-6], ISO_N0),
        };
        Self {
            phi_n0_m3: table[class.index()],
            n0_cycle_per_m: n0,
            n1_cycle_per_m: n1,
            n2_cycle_per_m: n2,
        }
    }

    /// One-sided PSD φ(n) (m³/cycle) at wavenumber n (cycle/m).
    pub fn psd(&self, n: f64) -> f64 {
        if n < self.n1_cycle_per_m || n > self.n2_cycle_per_m {
            0.0
        } else {
            self.phi_n0_m3 * (self.n0_cycle_per_m / n).powi(2)
        }
    }

    /// ∫φ dn = φ0 n0² (1/n1 − 1/n2) (m²).
    pub fn variance_m2(&self) -> f64 {
        self.phi_n0_m3
            * self.n0_cycle_per_m.powi(2)
            * (1.0 / self.n1_cycle_per_m - 1.0 / self.n2_cycle_per_m)
    }

    pub fn validate(&self) -> Result<(), FieldError> {
        positive("φ(n0) (m³/cycle)", self.phi_n0_m3)?;
        positive("n0 (cycle/m)", self.n0_cycle_per_m)?;
        positive("n1 (cycle/m)", self.n1_cycle_per_m)?;
        if !(self.n2_cycle_per_m.is_finite() && self.n2_cycle_per_m > self.n1_cycle_per_m) {
            return Err(FieldError::OutOfRange {
                name: "n2 (cycle/m)",
                value: self.n2_cycle_per_m,
                allowed: "must be finite and > n1",
            });
        }
        Ok(())
    }
}

/// How the right track relates to the left.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum TrackCoherence {
    /// Identical profiles.
    Full,
    /// γ(n) = exp(−decay · n · spacing).
    Exponential { decay: f64, spacing_m: f64 },
}

/// An approach-slab fault added to both tracks. A step (ramp 0) adds no slope: the solver
/// sees it as the jump in r(x) between two grid points.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Fault {
    pub x_m: f64,
    /// Step height (m), positive up.
    pub height_m: f64,
    /// Ramp length (m); 0 is a step.
    pub ramp_m: f64,
}

impl Fault {
    /// Elevation (m) and slope (1) of the fault at x.
    pub fn at(&self, x: f64) -> (f64, f64) {
        if x < self.x_m {
            (0.0, 0.0)
        } else if self.ramp_m > 0.0 && x < self.x_m + self.ramp_m {
            (
                self.height_m * (x - self.x_m) / self.ramp_m,
                self.height_m / self.ramp_m,
            )
        } else {
            (self.height_m, 0.0)
        }
    }
}

/// Both tracks on a regular grid x_p = p·dx: elevation (m) and slope (1).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RoadProfile {
    pub dx_m: f64,
    pub left_m: Vec<f64>,
    pub left_slope: Vec<f64>,
    pub right_m: Vec<f64>,
    pub right_slope: Vec<f64>,
}

impl RoadProfile {
    pub fn new(dx_m: f64, samples: usize) -> Self {
        Self {
            dx_m,
            left_m: vec![0.0; samples],
            left_slope: vec![0.0; samples],
            right_m: vec![0.0; samples],
            right_slope: vec![0.0; samples],
        }
    }
}

/// Scratch for [`RoadSynthesizer::sample`].
pub struct RoadWorkspace {
    buf: Vec<Complex64>,
    scratch: Vec<Complex64>,
    /// e^{iθ_k} of the left track.
    phases: Vec<Complex64>,
    /// γ_k e^{iθ_k} + √(1 − γ_k²) e^{iψ_k} of the right track.
    right: Vec<Complex64>,
}

/// Road profile generator: FFT plan and amplitudes built once.
pub struct RoadSynthesizer {
    pub roughness: RoadRoughness,
    pub coherence: TrackCoherence,
    pub fault: Option<Fault>,
    pub dx_m: f64,
    pub samples: usize,
    pub period_len: usize,
    fft: Arc<dyn Fft<f64>>,
    /// √(2φ(n_k)Δn) for k = 1..L/2−1 (index k − 1).
    amplitude: Vec<f64>,
    /// γ(n_k).
    gamma: Vec<f64>,
}

impl RoadSynthesizer {
    /// A generator of `samples` points at spacing `dx_m`. The period defaults to the next power
    /// of two ≥ `samples`; a shorter given period is an error.
    pub fn new(
        roughness: RoadRoughness,
        coherence: TrackCoherence,
        fault: Option<Fault>,
        dx_m: f64,
        samples: usize,
        period_len: Option<usize>,
    ) -> Result<Self, FieldError> {
        roughness.validate()?;
        positive("dx (m)", dx_m)?;
        if samples < 2 {
            return Err(FieldError::Count {
                name: "road samples",
                count: samples,
                allowed: "at least 2 are needed",
            });
        }
        let limit_m = 0.5 / roughness.n2_cycle_per_m;
        if dx_m >= limit_m {
            return Err(FieldError::SpatialAliasing {
                dx_m,
                n2_cycle_per_m: roughness.n2_cycle_per_m,
                limit_m,
            });
        }
        let period_len = period_len.unwrap_or_else(|| samples.next_power_of_two());
        if period_len < samples {
            return Err(FieldError::RecordLongerThanPeriod {
                record: samples,
                period: period_len,
            });
        }
        if let TrackCoherence::Exponential { decay, spacing_m } = coherence {
            non_negative("track coherence decay", decay)?;
            non_negative("track spacing (m)", spacing_m)?;
        }
        if let Some(f) = fault {
            if !(f.x_m.is_finite() && f.height_m.is_finite()) {
                return Err(FieldError::OutOfRange {
                    name: "fault position or height",
                    value: f64::NAN,
                    allowed: "must be finite",
                });
            }
            non_negative("fault ramp length (m)", f.ramp_m)?;
        }
        let dn = 1.0 / (period_len as f64 * dx_m);
        let lines = period_len / 2 - 1;
        let amplitude = (1..=lines)
            .map(|k| (2.0 * roughness.psd(k as f64 * dn) * dn).sqrt())
            .collect();
        let gamma = (1..=lines)
            .map(|k| match coherence {
                TrackCoherence::Full => 1.0,
                TrackCoherence::Exponential { decay, spacing_m } => {
                    (-decay * k as f64 * dn * spacing_m).exp()
                }
            })
            .collect();
        let fft = FftPlanner::new().plan_fft_inverse(period_len);
        Ok(Self {
            roughness,
            coherence,
            fault,
            dx_m,
            samples,
            period_len,
            fft,
            amplitude,
            gamma,
        })
    }

    /// Wavenumber spacing Δn = 1/(L dx) (cycle/m).
    pub fn dn(&self) -> f64 {
        1.0 / (self.period_len as f64 * self.dx_m)
    }

    /// Σ_k φ(n_k) Δn: the variance the synthesis realises (the discrete ∫φ dn).
    pub fn discrete_variance_m2(&self) -> f64 {
        self.amplitude.iter().map(|a| 0.5 * a * a).sum()
    }

    pub fn workspace(&self) -> RoadWorkspace {
        RoadWorkspace {
            buf: vec![Complex64::new(0.0, 0.0); self.period_len],
            scratch: vec![Complex64::new(0.0, 0.0); self.fft.get_inplace_scratch_len()],
            phases: vec![Complex64::new(1.0, 0.0); self.amplitude.len()],
            right: vec![Complex64::new(1.0, 0.0); self.amplitude.len()],
        }
    }

    /// One sample of both tracks into `out` (its vectors must hold `samples` values).
    pub fn sample(
        &self,
        rng: &mut impl Rng,
        ws: &mut RoadWorkspace,
        out: &mut RoadProfile,
    ) -> Result<(), FieldError> {
        for (name, v) in [
            ("left_m", &out.left_m),
            ("left_slope", &out.left_slope),
            ("right_m", &out.right_m),
            ("right_slope", &out.right_slope),
        ] {
            check_len(name, v.len(), self.samples)?;
        }
        out.dx_m = self.dx_m;
        for p in ws.phases.iter_mut() {
            let (s, c) = (std::f64::consts::TAU * rng.random::<f64>()).sin_cos();
            *p = Complex64::new(c, s);
        }
        Self::track_into(self, &ws.phases, &mut ws.buf, &mut ws.scratch);
        for p in 0..self.samples {
            out.left_m[p] = ws.buf[p].re;
            out.left_slope[p] = ws.buf[p].im;
        }
        match self.coherence {
            TrackCoherence::Full => {
                out.right_m.copy_from_slice(&out.left_m);
                out.right_slope.copy_from_slice(&out.left_slope);
            }
            TrackCoherence::Exponential { .. } => {
                // Independent phases ψ_k for the incoherent part, drawn after θ_k.
                for ((r, t), g) in ws.right.iter_mut().zip(&ws.phases).zip(&self.gamma) {
                    let (s, c) = (std::f64::consts::TAU * rng.random::<f64>()).sin_cos();
                    *r = t * *g + Complex64::new(c, s) * (1.0 - g * g).max(0.0).sqrt();
                }
                Self::track_into(self, &ws.right, &mut ws.buf, &mut ws.scratch);
                for p in 0..self.samples {
                    out.right_m[p] = ws.buf[p].re;
                    out.right_slope[p] = ws.buf[p].im;
                }
            }
        }
        if let Some(f) = self.fault {
            for p in 0..self.samples {
                let (h, s) = f.at(p as f64 * self.dx_m);
                out.left_m[p] += h;
                out.right_m[p] += h;
                out.left_slope[p] += s;
                out.right_slope[p] += s;
            }
        }
        Ok(())
    }

    /// Inverse FFT of a track with complex line factors `factors` (e^{iθ}, or the coherent
    /// mix): afterwards buf[p] = r(x_p) + i r′(x_p).
    fn track_into(&self, factors: &[Complex64], buf: &mut [Complex64], scratch: &mut [Complex64]) {
        let len = self.period_len;
        let dn = self.dn();
        buf.iter_mut().for_each(|z| *z = Complex64::new(0.0, 0.0));
        for (i, (&a, &c)) in self.amplitude.iter().zip(factors).enumerate() {
            if a == 0.0 {
                continue;
            }
            let k = i + 1;
            let w = std::f64::consts::TAU * k as f64 * dn;
            // X_r[k] = a/2·c, X_r'[k] = i w a/2·c; Z = X_r + i X_r' at k, conj-symmetric pair at L−k.
            let half = 0.5 * a;
            buf[k] = c * (half * (1.0 - w));
            buf[len - k] = c.conj() * (half * (1.0 + w));
        }
        self.fft.process_with_scratch(buf, scratch);
    }
}

/// Paterson (1987) roughness progression.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Paterson {
    /// IRI at the start (m/km).
    pub iri0_m_per_km: f64,
    /// Modified structural number SNC.
    pub structural_number: f64,
    /// Environmental coefficient η (1/y), ≈ 0.023.
    pub eta_per_y: f64,
    /// Equivalent single axle loads in the first year (millions).
    pub esal_millions_per_y: f64,
    /// Annual growth of the ESAL rate (fraction per year).
    pub esal_growth_per_y: f64,
    /// IRI (m/km) at which the road is resurfaced back to IRI₀ (`None`: never).
    pub resurface_iri_m_per_km: Option<f64>,
}

impl Paterson {
    /// Cumulative ESALs (millions) after t years: ∫₀ᵗ E₀(1+g)^s ds.
    pub fn cumulative_esal_millions(&self, t_y: f64) -> f64 {
        let g = self.esal_growth_per_y;
        if g.abs() < 1e-12 {
            self.esal_millions_per_y * t_y
        } else {
            self.esal_millions_per_y * ((1.0 + g).powf(t_y) - 1.0) / (1.0 + g).ln()
        }
    }

    /// IRI_t (m/km), Paterson (1987).
    pub fn iri_m_per_km(&self, t_y: f64) -> f64 {
        1.04 * (self.eta_per_y * t_y).exp()
            * (self.iri0_m_per_km
                + 263.0
                    * (1.0 + self.structural_number).powi(-5)
                    * self.cumulative_esal_millions(t_y))
    }

    /// φ(n0) (m³/cycle, Cai convention) after t years.
    pub fn phi_n0_m3(&self, t_y: f64) -> f64 {
        phi_n0_from_iri(self.iri_m_per_km(t_y))
    }

    /// Years from a new surface until the IRI reaches the resurfacing threshold (bisection on
    /// the increasing Paterson curve, to 1e-9 y); `None` when it is never renewed or never
    /// reaches it within 1000 years.
    pub fn resurfacing_interval_y(&self) -> Option<f64> {
        let limit = self.resurface_iri_m_per_km?;
        let (mut lo, mut hi) = (0.0, 1000.0);
        if self.iri_m_per_km(hi) < limit {
            return None;
        }
        while hi - lo > 1e-9 {
            let mid = 0.5 * (lo + hi);
            if self.iri_m_per_km(mid) < limit {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        Some(hi)
    }

    /// φ(n0) after t years of service with resurfacing: the Paterson curve restarted at every
    /// renewal (the traffic-loading history restarts with the new surface; *assumed*, the ESAL
    /// growth is taken from the renewal as from opening).
    pub fn phi_n0_m3_maintained(&self, t_y: f64) -> f64 {
        match self.resurfacing_interval_y() {
            Some(interval) => self.phi_n0_m3(t_y.rem_euclid(interval)),
            None => self.phi_n0_m3(t_y),
        }
    }
}

/// φ(n0) = 6.1972e-9 exp(IRI/0.42808) + 2e-6 m³/cycle, n0 = 1/(2π) (Zhang, Cai & Pan 2013,
/// *recalled*).
pub fn phi_n0_from_iri(iri_m_per_km: f64) -> f64 {
    6.1972e-9 * (iri_m_per_km / 0.42808).exp() + 2e-6
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fields::oracle;
    use crate::random::{Purpose, stream};

    /// Reference: Parseval over one period. When the profile spans exactly one period, each
    /// sample's spatial mean square equals Σ_k φ(n_k)Δn (every cosine contributes a²/2), and
    /// that discrete integral approaches ∫φ dn = φ0 n0²(1/n1 − 1/n2) (good class: 2.0e-5 m²).
    /// Tolerances: 1e-9 relative for Parseval (round-off); 2 % for the Riemann sum of n^−2 on
    /// lines Δn = 1/(L dx) = 6.1e-4 cycle/m, whose first line lies up to Δn above n1 = 0.01.
    #[test]
    fn road_variance_equals_integral_of_phi() {
        for convention in [RoadConvention::Cai, RoadConvention::Iso8608] {
            let rough = RoadRoughness::class(convention, RoadClass::Good, 0.01, 3.0);
            let syn =
                RoadSynthesizer::new(rough, TrackCoherence::Full, None, 0.1, 16384, None).unwrap();
            let mut ws = syn.workspace();
            let mut out = RoadProfile::new(0.1, 16384);
            let mut rng = stream(3, 0, Purpose::Road, 0);
            syn.sample(&mut rng, &mut ws, &mut out).unwrap();
            let ms = out.left_m.iter().map(|v| v * v).sum::<f64>() / 16384.0;
            let mean = out.left_m.iter().sum::<f64>() / 16384.0;
            assert!(mean.abs() < 1e-12);
            assert!((ms / syn.discrete_variance_m2() - 1.0).abs() < 1e-9, "{ms}");
            assert!((syn.discrete_variance_m2() / rough.variance_m2() - 1.0).abs() < 0.02);
        }
        let cai = RoadRoughness::class(RoadConvention::Cai, RoadClass::Good, 0.01, 3.0);
        assert!((cai.variance_m2() - 8e-6 * CAI_N0 * CAI_N0 * (100.0 - 1.0 / 3.0)).abs() < 1e-18);
    }

    /// Reference: the class PSDs (Cai group; ISO 8608). The ensemble of Hann periodograms of
    /// profiles 819 m long (8192 samples at 0.1 m) drawn from a period twice that length is
    /// compared band by band with the expected Hann periodogram of φ(n) for each Cai class and
    /// ISO class B ([`oracle::hann_expected_band`], from the analytic φ, not the generator).
    /// 40 samples per class; tolerance 5 standard errors of the ensemble mean (from the sample
    /// spread) plus 0.5 % for the quadrature of the oracle.
    #[test]
    fn road_periodogram_reproduces_class_psd() {
        let classes = [
            (RoadConvention::Cai, RoadClass::VeryGood),
            (RoadConvention::Cai, RoadClass::Good),
            (RoadConvention::Cai, RoadClass::Average),
            (RoadConvention::Cai, RoadClass::Poor),
            (RoadConvention::Cai, RoadClass::VeryPoor),
            (RoadConvention::Iso8608, RoadClass::Good),
        ];
        let (dx, n) = (0.1, 8192usize);
        let bands = [(0.02, 0.04), (0.1, 0.15), (0.4, 0.6), (1.5, 2.5)];
        for (ci, &(conv, class)) in classes.iter().enumerate() {
            let rough = RoadRoughness::class(conv, class, 0.01, 3.0);
            let syn = RoadSynthesizer::new(rough, TrackCoherence::Full, None, dx, n, Some(2 * n))
                .unwrap();
            let mut ws = syn.workspace();
            let mut out = RoadProfile::new(dx, n);
            let mut est = vec![Vec::new(); bands.len()];
            for s in 0..40 {
                let mut rng = stream(17, s, Purpose::Road, ci as u64);
                syn.sample(&mut rng, &mut ws, &mut out).unwrap();
                let pg = oracle::hann_cross_periodograms(&out.left_m, 1, n);
                for (b, &(lo, hi)) in bands.iter().enumerate() {
                    est[b].push(oracle::band_mean(&pg, 0, 0, n, dx, lo, hi));
                }
            }
            for (b, &(lo, hi)) in bands.iter().enumerate() {
                let (mean, se) = oracle::mean_se(&est[b]);
                let expected = oracle::hann_expected_band(|f| rough.psd(f), n, dx, lo, hi, 3.0);
                assert!(
                    (mean - expected).abs() < 5.0 * se + 0.005 * expected,
                    "{conv:?} {class:?} band {lo}-{hi}: {mean} ± {se} vs {expected}"
                );
            }
        }
    }

    /// Reference: slope from the same FFT is the derivative of the elevation: compared with a
    /// central difference at dx = 0.01 m with n2 = 3 cycle/m. The difference's relative error
    /// for wavenumber n is (2πn dx)²/6; the slope PSD (2πn)²φ is flat on [n1, n2], so the RMS
    /// error is (2π dx)²/6 · n2²/√5 = 0.27 %: bound 1 %.
    /// Track coherence: with γ = 0 (decay large) the tracks are uncorrelated; with γ = 1 equal.
    #[test]
    fn slope_and_track_coherence() {
        let rough = RoadRoughness::class(RoadConvention::Cai, RoadClass::Average, 0.01, 3.0);
        let syn =
            RoadSynthesizer::new(rough, TrackCoherence::Full, None, 0.01, 4096, None).unwrap();
        let mut ws = syn.workspace();
        let mut out = RoadProfile::new(0.01, 4096);
        syn.sample(&mut stream(1, 0, Purpose::Road, 0), &mut ws, &mut out)
            .unwrap();
        let mut err = 0.0;
        let mut scale = 0.0;
        for p in 1..4095 {
            let fd = (out.left_m[p + 1] - out.left_m[p - 1]) / 0.02;
            err += (fd - out.left_slope[p]).powi(2);
            scale += out.left_slope[p].powi(2);
        }
        assert!((err / scale).sqrt() < 0.01, "{}", (err / scale).sqrt());
        assert_eq!(out.left_m, out.right_m);
        let syn = RoadSynthesizer::new(
            rough,
            TrackCoherence::Exponential {
                decay: 1e6,
                spacing_m: 1.8,
            },
            None,
            0.01,
            4096,
            None,
        )
        .unwrap();
        let mut ws = syn.workspace();
        // Correlation of the two tracks over 200 samples; s.e. of a correlation ≈ 1/√(samples).
        let (mut sxy, mut sxx, mut syy) = (0.0, 0.0, 0.0);
        for s in 0..200 {
            syn.sample(&mut stream(2, s, Purpose::Road, 0), &mut ws, &mut out)
                .unwrap();
            sxy += out.left_m[100] * out.right_m[100];
            sxx += out.left_m[100].powi(2);
            syy += out.right_m[100].powi(2);
        }
        let r = sxy / (sxx * syy).sqrt();
        assert!(r.abs() < 5.0 / 200f64.sqrt(), "{r}");
    }

    /// Reference: fault geometry and Paterson (1987). At t = 0, IRI = 1.04·IRI0; after 20 years
    /// with IRI0 = 1.5, SNC = 5, η = 0.023, 0.5 M ESAL/y, no growth:
    /// 1.04 e^{0.46}(1.5 + 263·6^−5·10) = 1.04·1.58407·(1.5 + 0.33822) = 3.02835 m/km;
    /// φ(n0) at IRI = 2: 6.1972e-9 e^{4.67203} + 2e-6 = 2.66257e-6 m³/cycle.
    /// Resurfacing at the IRI the curve reaches at 20 years renews the road every 20 years: the
    /// interval is found to the bisection tolerance and φ at 25 y is φ of a 5-year-old surface.
    #[test]
    fn resurfacing_restarts_the_paterson_curve() {
        let mut p = Paterson {
            resurface_iri_m_per_km: None,
            iri0_m_per_km: 1.5,
            structural_number: 5.0,
            eta_per_y: 0.023,
            esal_millions_per_y: 0.5,
            esal_growth_per_y: 0.0,
        };
        assert_eq!(p.resurfacing_interval_y(), None);
        p.resurface_iri_m_per_km = Some(p.iri_m_per_km(20.0));
        let interval = p.resurfacing_interval_y().unwrap();
        assert!((interval - 20.0).abs() < 1e-8, "{interval}");
        let (a, b) = (p.phi_n0_m3_maintained(25.0), p.phi_n0_m3(5.0));
        assert!((a / b - 1.0).abs() < 1e-9, "{a} vs {b}");
        assert_eq!(p.phi_n0_m3_maintained(5.0), p.phi_n0_m3(5.0));
    }

    #[test]
    fn paterson_and_fault_values() {
        let p = Paterson {
            resurface_iri_m_per_km: None,
            iri0_m_per_km: 1.5,
            structural_number: 5.0,
            eta_per_y: 0.023,
            esal_millions_per_y: 0.5,
            esal_growth_per_y: 0.0,
        };
        assert!((p.iri_m_per_km(0.0) - 1.56).abs() < 1e-12);
        assert!(
            (p.iri_m_per_km(20.0) - 3.028_35).abs() < 1e-4,
            "{}",
            p.iri_m_per_km(20.0)
        );
        assert!((phi_n0_from_iri(2.0) - 2.662_57e-6).abs() < 1e-10);
        let f = Fault {
            x_m: 10.0,
            height_m: 0.02,
            ramp_m: 0.5,
        };
        assert_eq!(f.at(9.9), (0.0, 0.0));
        assert!((f.at(10.25).0 - 0.01).abs() < 1e-15);
        assert_eq!(f.at(11.0), (0.02, 0.0));
    }

    /// Bad input: a spacing that violates the sampling theorem, a profile longer than the
    /// period, n2 ≤ n1.
    #[test]
    fn bad_road_inputs_are_rejected() {
        let rough = RoadRoughness::class(RoadConvention::Cai, RoadClass::Good, 0.01, 3.0);
        assert!(matches!(
            RoadSynthesizer::new(rough, TrackCoherence::Full, None, 0.2, 1000, None),
            Err(FieldError::SpatialAliasing { .. })
        ));
        assert!(matches!(
            RoadSynthesizer::new(rough, TrackCoherence::Full, None, 0.1, 1000, Some(512)),
            Err(FieldError::RecordLongerThanPeriod { .. })
        ));
        let bad = RoadRoughness {
            n2_cycle_per_m: 0.005,
            ..rough
        };
        assert!(RoadSynthesizer::new(bad, TrackCoherence::Full, None, 0.1, 1000, None).is_err());
    }
}
