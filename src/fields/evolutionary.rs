//! Non-stationary turbulence of a hurricane passage: an evolutionary process (Priestley 1965)
//! with the fully time-varying spectrum S_c(n, t) = S_c(n; Ū(t)) and coherence
//! coh_c(n, Δ; Ū(t)) (METHOD.md §5), or the uniformly modulated special case.
//!
//! **Fully time-varying form.** The target is f(t) = Σ_k √(2Δn) H(n_k; Ū(t)) cos(2π n_k t + φ_k)
//! (Deodatis 1996 with a time-dependent factor; Liang, Chaudhuri & Shinozuka 2007 for the
//! evolutionary form), whose evolutionary cross-spectral matrix at time t is H(n; Ū(t)) Hᵀ. The
//! time dependence enters only through the mean speed, so H is interpolated in **speed**:
//! with nodes U_1 < … < U_K (geometric, ratio r) and hat functions N_κ(U),
//!
//! ```text
//! H(n; Ū(t)) ≈ Σ_κ N_κ(Ū(t)) H(n; U_κ)   ⇒   f(t) = Σ_κ N_κ(Ū(t)) f_κ(t),
//! ```
//!
//! where f_κ is the stationary sample of wind state U_κ drawn with the **same phases** for every
//! κ, i.e. one FFT synthesis per node ([`super::csd::Synthesizer::accumulate`]). The result is
//! exactly an evolutionary process whose modulating matrix is the interpolated H, so its
//! time-varying variance and spectrum are Σ_m H̃_jm(n, t)² at every t; the only approximation is
//! the interpolation in U. Its error: H ∝ U^p with p between ½ (low n, S ∝ U) and 4/3 (inertial
//! range, S ∝ U^{8/3}), so the relative error of linear interpolation midway between nodes is
//! ≈ |p(p − 1)|/8 (r − 1)² in H, twice that in S: 0.7 % in S at the default r = 1.25 (checked
//! by test `speed_interpolation_error_bound`). Below the lowest node U_1 = max(min Ū, 0.1 max Ū)
//! the hat runs to zero at U = 0: the variance there scales as U² like the target, the spectral
//! shape is that of U_1 (documented error, confined to speeds below 10 % of the peak).
//! Cost: K FFT syntheses instead of one per time step.
//!
//! **Aerodynamic admittance** (the wind the deck's buffeting forces see,
//! [`EvolutionaryWind::admitted`]): every speed node's factor is scaled by |χ(n; U_κ)|, the
//! admittance at reduced frequency k = πnB/U_κ (Sears 1941; Liepmann 1952;
//! [`crate::aero::Admittance::squared`]), i.e. the node is the stationary admitted field of
//! fields/stationary.rs `AdmittedSpectra`. The blend Σ_κ N_κ(Ū) |χ(n; U_κ)| H(n; U_κ) is the
//! interpolant of |χ(n; U)| H(n; U), so the evolutionary spectrum is |χ(n; Ū(t))|² S(n; Ū(t))
//! up to the speed interpolation error, larger than without it where |χ| falls: |χ| adds a
//! log-slope in U between 0 and ½ (|S(k)|² falls from 1 to 1/(2πk) with log-slope in [−1, 0]),
//! so p ∈ [½, 11/6] and the bound |p(p − 1)|/8 (r − 1)² becomes 1.2 % in H, 2.4 % in S at
//! r = 1.25 in the inertial range at large k (where the spectrum carries little variance);
//! checked by test `admitted_speed_interpolation_error_bound`, and the variance and short-time
//! spectrum by `admitted_evolutionary_variance_and_short_time_spectrum_match_target`. The same
//! phases are drawn as without it.
//!
//! **Uniformly modulated form** (the fast special case): f(t) = a(t) f_ref(t), a(t) = Ū(t)/U_ref,
//! f_ref stationary at U_ref; evolutionary spectrum a(t)² S(n; U_ref) in closed form.
//!
//! The caller gives Ū(t) at every output step (m/s at deck height, ≥ 0).

use super::csd::{SpectralFactor, SynthesisGrid, SynthesisWorkspace, Synthesizer};
use super::spectra::{Component, Turbulence};
use super::stationary::{PointSpectra, StationaryWind, StationaryWorkspace, check_points};
use super::{FieldError, check_len, positive};
use crate::aero::Admittance;
use rand::Rng;

/// Default ratio between consecutive speed nodes.
pub const DEFAULT_SPEED_RATIO: f64 = 1.25;
/// The lowest speed node is at least this fraction of the highest.
pub const FLOOR_FRACTION: f64 = 0.1;

/// The non-stationary u, w field: factor tables at each speed node, built once per passage
/// geometry and speed range.
pub struct EvolutionaryWind {
    synth: Synthesizer,
    speed_nodes_mps: Vec<f64>,
    factors_u: Vec<SpectralFactor>,
    factors_w: Vec<SpectralFactor>,
}

/// Caller-owned scratch for [`EvolutionaryWind::sample`].
pub struct EvolutionaryWorkspace {
    inner: SynthesisWorkspace,
    weight: Vec<f64>,
}

impl EvolutionaryWind {
    /// Factor the field at `x_m` for mean speeds in `[min_speed_mps, max_speed_mps]` with speed
    /// nodes in geometric ratio `speed_ratio` (> 1).
    pub fn new(
        x_m: &[f64],
        turbulence: Turbulence,
        grid: SynthesisGrid,
        min_speed_mps: f64,
        max_speed_mps: f64,
        speed_ratio: f64,
        nodes_per_decade: usize,
    ) -> Result<Self, FieldError> {
        Self::admitted(
            x_m,
            turbulence,
            grid,
            (min_speed_mps, max_speed_mps),
            speed_ratio,
            nodes_per_decade,
            (Admittance::QuasiSteady, 1.0),
        )
    }

    /// [`Self::new`] for the speeds `(min, max)` with every node's factor scaled by the
    /// admittance `(χ, B)` of a deck of width B (module doc): the wind the deck's forces see.
    pub fn admitted(
        x_m: &[f64],
        turbulence: Turbulence,
        grid: SynthesisGrid,
        (min_speed_mps, max_speed_mps): (f64, f64),
        speed_ratio: f64,
        nodes_per_decade: usize,
        (admittance, width_m): (Admittance, f64),
    ) -> Result<Self, FieldError> {
        check_points(x_m)?;
        positive("deck width of the admittance (m)", width_m)?;
        positive("max mean speed (m/s)", max_speed_mps)?;
        super::non_negative("min mean speed (m/s)", min_speed_mps)?;
        if !(speed_ratio.is_finite() && speed_ratio > 1.0 && speed_ratio <= 4.0) {
            return Err(FieldError::OutOfRange {
                name: "speed node ratio",
                value: speed_ratio,
                allowed: "allowed range is (1, 4]",
            });
        }
        let lo = min_speed_mps
            .max(FLOOR_FRACTION * max_speed_mps)
            .min(max_speed_mps);
        let count = ((max_speed_mps / lo).ln() / speed_ratio.ln())
            .ceil()
            .max(0.0) as usize
            + 1;
        let speed_nodes_mps: Vec<f64> = if count == 1 {
            vec![max_speed_mps]
        } else {
            let step = (max_speed_mps / lo).ln() / (count - 1) as f64;
            (0..count).map(|i| lo * (step * i as f64).exp()).collect()
        };
        let synth = Synthesizer::new(grid, x_m.len(), nodes_per_decade)?;
        let mut factors_u = Vec::with_capacity(count);
        let mut factors_w = Vec::with_capacity(count);
        for &speed_mps in &speed_nodes_mps {
            for (component, out) in [
                (Component::U, &mut factors_u),
                (Component::W, &mut factors_w),
            ] {
                let spectra = PointSpectra {
                    x_m,
                    turbulence,
                    component,
                    speed_mps,
                };
                out.push(synth.factor(&spectra.admitted(admittance, width_m))?);
            }
        }
        Ok(Self {
            synth,
            speed_nodes_mps,
            factors_u,
            factors_w,
        })
    }

    pub fn synthesizer(&self) -> &Synthesizer {
        &self.synth
    }

    /// The speed nodes U_κ (m/s), ascending.
    pub fn speed_nodes_mps(&self) -> &[f64] {
        &self.speed_nodes_mps
    }

    pub fn workspace(&self) -> EvolutionaryWorkspace {
        EvolutionaryWorkspace {
            inner: self.synth.workspace(),
            weight: vec![0.0; self.synth.grid().steps],
        }
    }

    /// Hat weight of speed node κ at speed U (node 0's hat runs down to zero at U = 0).
    pub fn node_weight(&self, kappa: usize, speed_mps: f64) -> f64 {
        let u = &self.speed_nodes_mps;
        let left = if kappa == 0 { 0.0 } else { u[kappa - 1] };
        let centre = u[kappa];
        if speed_mps <= centre {
            if speed_mps <= left {
                0.0
            } else {
                (speed_mps - left) / (centre - left)
            }
        } else if kappa + 1 < u.len() {
            let right = u[kappa + 1];
            if speed_mps >= right {
                0.0
            } else {
                (right - speed_mps) / (right - centre)
            }
        } else {
            // Above the top node (guarded against in `sample`): hold the top node.
            1.0
        }
    }

    /// The evolutionary cross-spectrum this synthesis realises at mean speed U, per Hz:
    /// Σ_m H̃_jm H̃_km with H̃ = Σ_κ N_κ(U) H(n; U_κ).
    pub fn effective_csd(
        &self,
        component: Component,
        j: usize,
        k: usize,
        frequency_hz: f64,
        speed_mps: f64,
    ) -> f64 {
        let factors = match component {
            Component::U => &self.factors_u,
            Component::W => &self.factors_w,
        };
        let h = |row: usize, m: usize| -> f64 {
            (0..factors.len())
                .map(|kappa| {
                    let wk = self.node_weight(kappa, speed_mps);
                    if wk == 0.0 {
                        0.0
                    } else {
                        wk * self.synth.factor_at(&factors[kappa], row, m, frequency_hz)
                    }
                })
                .sum()
        };
        (0..self.synth.dim()).map(|m| h(j, m) * h(k, m)).sum()
    }

    /// One passage: `u[j·steps + p]`, `w[j·steps + p]` (m/s) given Ū(pΔt) = `mean_speed_mps[p]`.
    pub fn sample(
        &self,
        mean_speed_mps: &[f64],
        rng: &mut impl Rng,
        ws: &mut EvolutionaryWorkspace,
        u: &mut [f64],
        w: &mut [f64],
    ) -> Result<(), FieldError> {
        let steps = self.synth.grid().steps;
        check_len("mean speed", mean_speed_mps.len(), steps)?;
        let top = self.speed_nodes_mps[self.speed_nodes_mps.len() - 1];
        for &s in mean_speed_mps {
            if !(s.is_finite() && s >= 0.0 && s <= top * (1.0 + 1e-9)) {
                return Err(FieldError::OutOfRange {
                    name: "mean speed (m/s)",
                    value: s,
                    allowed: "must be ≥ 0 and within the speed range the field was built for",
                });
            }
        }
        for (factors, out) in [(&self.factors_u, &mut *u), (&self.factors_w, &mut *w)] {
            check_len("out", out.len(), self.synth.dim() * steps)?;
            out.iter_mut().for_each(|v| *v = 0.0);
            self.synth.draw_phases(rng, &mut ws.inner);
            for (kappa, factor) in factors.iter().enumerate() {
                let mut any = false;
                for (wp, &s) in ws.weight.iter_mut().zip(mean_speed_mps) {
                    *wp = self.node_weight(kappa, s);
                    any |= *wp != 0.0;
                }
                if any {
                    self.synth
                        .accumulate(factor, &mut ws.inner, Some(&ws.weight), out)?;
                }
            }
        }
        Ok(())
    }
}

/// The uniformly modulated special case: a(t) f_ref(t) with a = Ū(t)/U_ref.
pub struct UniformlyModulatedWind {
    reference: StationaryWind,
}

impl UniformlyModulatedWind {
    pub fn new(
        x_m: &[f64],
        turbulence: Turbulence,
        grid: SynthesisGrid,
        reference_speed_mps: f64,
        nodes_per_decade: usize,
    ) -> Result<Self, FieldError> {
        Self::admitted(
            x_m,
            turbulence,
            grid,
            reference_speed_mps,
            nodes_per_decade,
            (Admittance::QuasiSteady, 1.0),
        )
    }

    /// [`Self::new`] with the reference field admitted (`(χ, B)`, module doc): evolutionary
    /// spectrum a(t)² |χ(n; U_ref)|² S(n; U_ref).
    pub fn admitted(
        x_m: &[f64],
        turbulence: Turbulence,
        grid: SynthesisGrid,
        reference_speed_mps: f64,
        nodes_per_decade: usize,
        (admittance, width_m): (Admittance, f64),
    ) -> Result<Self, FieldError> {
        Ok(Self {
            reference: StationaryWind::admitted(
                x_m,
                turbulence,
                reference_speed_mps,
                grid,
                nodes_per_decade,
                admittance,
                width_m,
            )?,
        })
    }

    pub fn reference(&self) -> &StationaryWind {
        &self.reference
    }

    pub fn workspace(&self) -> StationaryWorkspace {
        self.reference.workspace()
    }

    /// One passage given Ū(pΔt): the stationary reference sample scaled by Ū(t)/U_ref.
    pub fn sample(
        &self,
        mean_speed_mps: &[f64],
        rng: &mut impl Rng,
        ws: &mut StationaryWorkspace,
        u: &mut [f64],
        w: &mut [f64],
    ) -> Result<(), FieldError> {
        let steps = self.reference.synthesizer().grid().steps;
        check_len("mean speed", mean_speed_mps.len(), steps)?;
        if let Some(&bad) = mean_speed_mps
            .iter()
            .find(|s| !(s.is_finite() && **s >= 0.0))
        {
            return Err(FieldError::OutOfRange {
                name: "mean speed (m/s)",
                value: bad,
                allowed: "must be a finite number ≥ 0",
            });
        }
        self.reference.sample(rng, ws, u, w)?;
        let u_ref = self.reference.speed_mps;
        for out in [u, w] {
            for (chunk_start, v) in out.iter_mut().enumerate() {
                *v *= mean_speed_mps[chunk_start % steps] / u_ref;
            }
        }
        Ok(())
    }
}

/// How a passage's fluctuations are synthesised (`[hurricanes] fluctuations`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Fluctuations {
    /// Fully time-varying evolutionary spectrum S(n; Ū(t)) ([`EvolutionaryWind`]).
    Evolutionary,
    /// Uniformly modulated a(t) f_ref(t) ([`UniformlyModulatedWind`]).
    UniformlyModulated,
}

/// The synthesis of a hurricane passage's turbulence: the one builder of `run`, `crossing`
/// and `wind` (module doc for both forms).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PassageTurbulence {
    pub turbulence: Turbulence,
    pub fluctuations: Fluctuations,
    /// Highest frequency line (Hz).
    pub cutoff_hz: f64,
    /// Ratio between consecutive speed nodes of the evolutionary form.
    pub speed_node_ratio: f64,
    /// Frequency lines per decade of the synthesis.
    pub nodes_per_decade: usize,
    /// The admittance and deck width B (m) of the deck's forces (module doc): quasi-steady
    /// for the wind itself (`stormlife wind`), the study's for the deck's buffeting forces.
    pub admittance: (Admittance, f64),
}

impl PassageTurbulence {
    /// u and w at the points `x_m` (point-major `[point * steps + step]`, resized here) along
    /// a passage's deck-height mean speed Ū(pΔt), from the generator's draws: evolutionary
    /// between the passage's lowest and highest Ū, or modulated from its peak.
    pub fn sample(
        &self,
        x_m: &[f64],
        mean_speed_mps: &[f64],
        dt_s: f64,
        rng: &mut impl Rng,
        u: &mut Vec<f64>,
        w: &mut Vec<f64>,
    ) -> Result<(), FieldError> {
        let steps = mean_speed_mps.len();
        let grid = SynthesisGrid::new(dt_s, steps, self.cutoff_hz, None)?;
        let max = mean_speed_mps.iter().copied().fold(0.0, f64::max);
        let min = mean_speed_mps.iter().copied().fold(f64::INFINITY, f64::min);
        positive("peak mean speed of the passage (m/s)", max)?;
        let n = x_m.len() * steps;
        u.clear();
        u.resize(n, 0.0);
        w.clear();
        w.resize(n, 0.0);
        match self.fluctuations {
            Fluctuations::Evolutionary => {
                let field = EvolutionaryWind::admitted(
                    x_m,
                    self.turbulence,
                    grid,
                    (min, max),
                    self.speed_node_ratio,
                    self.nodes_per_decade,
                    self.admittance,
                )?;
                let mut ws = field.workspace();
                field.sample(mean_speed_mps, rng, &mut ws, u, w)
            }
            Fluctuations::UniformlyModulated => {
                let field = UniformlyModulatedWind::admitted(
                    x_m,
                    self.turbulence,
                    grid,
                    max,
                    self.nodes_per_decade,
                    self.admittance,
                )?;
                let mut ws = field.workspace();
                field.sample(mean_speed_mps, rng, &mut ws, u, w)
            }
        }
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

    /// A storm-like mean speed: rises from 12 to 45 m/s and falls back (raised cosine) over
    /// the record.
    fn storm_speed(p: usize, steps: usize) -> f64 {
        let s = p as f64 / steps as f64;
        12.0 + 33.0 * 0.5 * (1.0 - (std::f64::consts::TAU * s).cos())
    }

    /// Reference: the module doc's interpolation error bound, |p(p−1)|/8 (r−1)² in H and twice
    /// that in S with p ≤ 4/3: 2·(4/9)/8·0.0625 = 0.69 % at r = 1.25. Checked over the whole
    /// band and speed range, midway and elsewhere between nodes, u and w, auto and cross
    /// (relative to √(S_jj S_kk)); bound 1 % (the asymptotic formula plus factor-table error).
    #[test]
    fn speed_interpolation_error_bound() {
        let x = [0.0, 20.0, 90.0];
        let grid = SynthesisGrid::new(0.25, 4096, 1.9, None).unwrap();
        let field = EvolutionaryWind::new(
            &x,
            turbulence(),
            grid,
            10.0,
            50.0,
            DEFAULT_SPEED_RATIO,
            DEFAULT_NODES_PER_DECADE,
        )
        .unwrap();
        let t = turbulence();
        let mut worst: f64 = 0.0;
        for component in [Component::U, Component::W] {
            for &speed in &[10.0, 13.7, 17.3, 22.2, 29.9, 36.0, 44.4, 50.0] {
                for &f in &[0.002, 0.01, 0.05, 0.2, 0.8, 1.8] {
                    for (j, k) in [(0, 0), (2, 2), (0, 1), (0, 2)] {
                        let e = field.effective_csd(component, j, k, f, speed);
                        let s = t.psd(component, f, speed);
                        let d = x[j] - x[k];
                        let target = s * crate::fields::spectra::davenport_coherence(
                            f,
                            d,
                            speed,
                            t.decay(component),
                        );
                        worst = worst.max((e - target).abs() / s);
                    }
                }
            }
        }
        assert!(worst < 0.01, "worst relative error {worst}");
        assert_eq!(
            field.speed_nodes_mps().len(),
            9,
            "ln(50/10)/ln(1.25) = 7.2 → 8 intervals"
        );
    }

    /// Reference: the admitted target |χ(n; U)|² S(n; U) coh (module doc; Sears 1941, B = 23 m
    /// and Liepmann 1952) against the realised Σ_m H̃_jm H̃_km of the admitted nodes, as
    /// `speed_interpolation_error_bound` over the same speeds, frequencies and pairs
    /// (relative to the admitted √(S̃_jj S̃_kk)). Bound: 3 %, the module doc's 2.4 % worst case
    /// (p = 11/6 midway between nodes) plus the factor table's error. The error is the
    /// quasi-steady field's (< 1 %) where |χ| ≈ 1, and reaches its bound only at large k.
    #[test]
    fn admitted_speed_interpolation_error_bound() {
        let x = [0.0, 20.0, 90.0];
        let grid = SynthesisGrid::new(0.25, 4096, 1.9, None).unwrap();
        let t = turbulence();
        for admittance in [Admittance::Sears, Admittance::Liepmann] {
            let field = EvolutionaryWind::admitted(
                &x,
                turbulence(),
                grid,
                (10.0, 50.0),
                DEFAULT_SPEED_RATIO,
                DEFAULT_NODES_PER_DECADE,
                (admittance, 23.0),
            )
            .unwrap();
            let mut worst: f64 = 0.0;
            for component in [Component::U, Component::W] {
                for &speed in &[10.0, 13.7, 17.3, 22.2, 29.9, 36.0, 44.4, 50.0] {
                    for &f in &[0.002, 0.01, 0.05, 0.2, 0.8, 1.8] {
                        for (j, k) in [(0, 0), (2, 2), (0, 1), (0, 2)] {
                            let e = field.effective_csd(component, j, k, f, speed);
                            let s = admittance.squared(f, speed, 23.0) * t.psd(component, f, speed);
                            let target = s * crate::fields::spectra::davenport_coherence(
                                f,
                                x[j] - x[k],
                                speed,
                                t.decay(component),
                            );
                            worst = worst.max((e - target).abs() / s);
                        }
                    }
                }
            }
            eprintln!("{admittance:?}: worst relative error {worst:.4}");
            assert!(worst < 0.03, "{admittance:?}: worst relative error {worst}");
        }
    }

    /// Reference: the evolutionary target S(n; Ū(t)) (Priestley 1965; METHOD.md §5): ensemble
    /// variance and short-time spectrum at several times along a storm.
    ///
    /// Setup: 2 points 20 m apart, Δt = 0.5 s, record 8192 steps (68 min) with Ū(t) from
    /// `storm_speed`, 48 samples. At 4 times, the ensemble variance of u and w over a ±16 s
    /// window (65 steps, about two integral scales of u², so counted as 2 independent values per
    /// sample: conservative) is compared with the target ∫S(n; Ū(t)) dn up to the cut-off;
    /// the short-time spectrum is the Hann periodogram of a 512-step (256 s) window centred on
    /// the time (Ū changes by up to ~20 % across it at the steepest point, t = 2600 steps).
    ///
    /// Oracle for the short-time spectrum: the window-weighted mean of the analytic target,
    /// Σ_p w_p² S(n; Ū(t_p))/Σ w_p² (the expected periodogram of a slowly varying evolutionary
    /// process, Priestley 1965 §7), smoothed by the Hann kernel. Tolerance: 5 standard errors
    /// of the ensemble mean plus 2 % for the speed interpolation (< 0.7 %, see above) and for
    /// the slow-variation approximation.
    #[test]
    fn evolutionary_variance_and_short_time_spectrum_match_target() {
        check_against_evolutionary_target((Admittance::QuasiSteady, 1.0));
    }

    /// Reference: as `evolutionary_variance_and_short_time_spectrum_match_target`, for the
    /// field the deck's forces see with the Sears admittance of a 23 m deck (the default
    /// study's; Sears 1941): target |χ(n; Ū(t))|² S(n; Ū(t)) (module doc), variance
    /// Σ_k |χ(n_k; Ū)|² S(n_k; Ū) Δn. Same tolerances: 5 s.e. plus 2 % (the admitted speed
    /// interpolation error is ≤ 2.4 % in S only where k is large and the spectrum small,
    /// measured ≤ 1.9 % anywhere, test `admitted_speed_interpolation_error_bound`). The
    /// admittance is material here: the target w variance is 0.45–0.49 of the quasi-steady
    /// one, u 0.73–0.75 (checked < 0.95). The sampled variance's s.e. is 14 % of the target
    /// (two values per sample, conservative), too coarse alone to tell them apart, so the
    /// synthesis' exact ensemble variance Σ_k Σ_m H̃_0m(n_k, t)² Δn (the blended admitted
    /// factor, `effective_csd`) is also checked against the target within 1 % at each time
    /// (the speed interpolation's ≤ 0.7 % in S where the variance is, plus the factor table's
    /// 0.1 %): sharp against χ left out (−27 % and −53 %). Measured: sampled within 1.5 s.e.,
    /// exact within 0.15 %.
    #[test]
    fn admitted_evolutionary_variance_and_short_time_spectrum_match_target() {
        check_against_evolutionary_target((Admittance::Sears, 23.0));
    }

    fn check_against_evolutionary_target((admittance, width_m): (Admittance, f64)) {
        let x = [0.0, 20.0];
        let (dt, steps) = (0.5, 8192usize);
        let grid = SynthesisGrid::new(dt, steps, 0.95, None).unwrap();
        let speeds: Vec<f64> = (0..steps).map(|p| storm_speed(p, steps)).collect();
        let field = EvolutionaryWind::admitted(
            &x,
            turbulence(),
            grid,
            (12.0, 45.0),
            DEFAULT_SPEED_RATIO,
            DEFAULT_NODES_PER_DECADE,
            (admittance, width_m),
        )
        .unwrap();
        // The target spectrum the deck's forces see: |χ(n; U)|² S(n; U).
        let target_psd = |component, f: f64, u: f64| {
            admittance.squared(f, u, width_m) * turbulence().psd(component, f, u)
        };
        let mut ws = field.workspace();
        let (mut u, mut w) = (vec![0.0; 2 * steps], vec![0.0; 2 * steps]);
        let samples = 48u64;
        let centres = [1200usize, 2600, 4096, 6000];
        let win = 512usize;
        let bands = [(0.01, 0.02), (0.05, 0.08), (0.2, 0.3), (0.6, 0.8)];
        let t = turbulence();
        let mut var_sum = vec![0.0; centres.len() * 2];
        let mut spec = vec![Vec::new(); centres.len() * bands.len() * 2];
        for s in 0..samples {
            let mut rng = stream(5, s, Purpose::HurricaneField, 0);
            field
                .sample(&speeds, &mut rng, &mut ws, &mut u, &mut w)
                .unwrap();
            for (c, &centre) in centres.iter().enumerate() {
                for (ci, data) in [&u, &w].into_iter().enumerate() {
                    var_sum[c * 2 + ci] += (centre - 32..=centre + 32)
                        .map(|p| data[p].powi(2))
                        .sum::<f64>()
                        / 65.0;
                    let seg: Vec<f64> = data[centre - win / 2..centre + win / 2].to_vec();
                    let pg = oracle::hann_cross_periodograms(&seg, 1, win);
                    for (b, &(lo, hi)) in bands.iter().enumerate() {
                        spec[(c * bands.len() + b) * 2 + ci]
                            .push(oracle::band_mean(&pg, 0, 0, win, dt, lo, hi));
                    }
                }
            }
        }
        let df = grid.df_hz();
        for (c, &centre) in centres.iter().enumerate() {
            for (ci, component) in [Component::U, Component::W].into_iter().enumerate() {
                let target: f64 = (centre - 32..=centre + 32)
                    .map(|p| {
                        (1..=grid.lines())
                            .map(|k| target_psd(component, k as f64 * df, speeds[p]) * df)
                            .sum::<f64>()
                    })
                    .sum::<f64>()
                    / 65.0;
                if admittance != Admittance::QuasiSteady {
                    let quasi_steady: f64 = (centre - 32..=centre + 32)
                        .map(|p| {
                            (1..=grid.lines())
                                .map(|k| t.psd(component, k as f64 * df, speeds[p]) * df)
                                .sum::<f64>()
                        })
                        .sum::<f64>()
                        / 65.0;
                    let ratio = target / quasi_steady;
                    eprintln!(
                        "t = {centre}, {component:?}: admitted/quasi-steady variance {ratio:.3}"
                    );
                    assert!(
                        ratio < 0.95,
                        "{component:?}: the admittance must matter, {ratio}"
                    );
                }
                // The synthesis' exact ensemble variance at this time (deterministic).
                let exact: f64 = (centre - 32..=centre + 32)
                    .map(|p| {
                        (1..=grid.lines())
                            .map(|k| {
                                field.effective_csd(component, 0, 0, k as f64 * df, speeds[p]) * df
                            })
                            .sum::<f64>()
                    })
                    .sum::<f64>()
                    / 65.0;
                eprintln!(
                    "t = {centre}, {component:?}: exact ensemble variance {exact:.4} vs target {target:.4} ({:+.3} %)",
                    100.0 * (exact / target - 1.0)
                );
                assert!(
                    (exact / target - 1.0).abs() < 0.01,
                    "t = {centre}, {component:?}: exact ensemble variance {exact} vs {target}"
                );
                let var = var_sum[c * 2 + ci] / samples as f64;
                let se = target * (2.0 / (2.0 * samples as f64)).sqrt();
                eprintln!(
                    "t = {centre}, {component:?}: variance {var:.4} vs target {target:.4} ({:+.2} s.e.)",
                    (var - target) / se
                );
                assert!(
                    (var - target).abs() < 5.0 * se + 0.02 * target,
                    "t = {centre}, {component:?}: variance {var} vs {target} (s.e. {se})"
                );
                for (b, &(lo, hi)) in bands.iter().enumerate() {
                    let (mean, se) = oracle::mean_se(&spec[(c * bands.len() + b) * 2 + ci]);
                    let wsum: f64 = (0..win)
                        .map(|p| {
                            (0.5 * (1.0 - (std::f64::consts::TAU * p as f64 / win as f64).cos()))
                                .powi(2)
                        })
                        .sum();
                    let expected = oracle::hann_expected_band(
                        |f| {
                            (0..win)
                                .map(|p| {
                                    let wp = 0.5
                                        * (1.0
                                            - (std::f64::consts::TAU * p as f64 / win as f64)
                                                .cos());
                                    wp * wp * target_psd(component, f, speeds[centre - win / 2 + p])
                                })
                                .sum::<f64>()
                                / wsum
                        },
                        win,
                        dt,
                        lo,
                        hi,
                        0.95,
                    );
                    assert!(
                        (mean - expected).abs() < 5.0 * se + 0.02 * expected,
                        "t = {centre}, {component:?}, band {lo}-{hi} Hz: {mean} ± {se} vs {expected}"
                    );
                }
            }
        }
    }

    /// Reference: uniformly modulated process (Priestley 1965), closed form: variance
    /// a(t)² σ²_ref with a = Ū(t)/U_ref, σ²_ref = Σ_k S(n_k; U_ref) Δn. Setup: 1 point, 400
    /// samples, 4 times along the storm; tolerance 5 s.e., s.e. = a²σ²_ref √(2/400).
    #[test]
    fn uniformly_modulated_variance_closed_form() {
        let (dt, steps) = (0.5, 4096usize);
        let grid = SynthesisGrid::new(dt, steps, 0.95, None).unwrap();
        let speeds: Vec<f64> = (0..steps).map(|p| storm_speed(p, steps)).collect();
        let u_ref = 45.0;
        let field = UniformlyModulatedWind::new(
            &[0.0],
            turbulence(),
            grid,
            u_ref,
            DEFAULT_NODES_PER_DECADE,
        )
        .unwrap();
        let mut ws = field.workspace();
        let (mut u, mut w) = (vec![0.0; steps], vec![0.0; steps]);
        let times = [300usize, 1000, 2048, 3500];
        let mut sums = [[0.0; 2]; 4];
        let samples = 400u64;
        for s in 0..samples {
            let mut rng = stream(9, s, Purpose::HurricaneField, 0);
            field
                .sample(&speeds, &mut rng, &mut ws, &mut u, &mut w)
                .unwrap();
            for (i, &p) in times.iter().enumerate() {
                sums[i][0] += u[p] * u[p];
                sums[i][1] += w[p] * w[p];
            }
        }
        let t = turbulence();
        let df = grid.df_hz();
        for (i, &p) in times.iter().enumerate() {
            let a = speeds[p] / u_ref;
            for (ci, component) in [Component::U, Component::W].into_iter().enumerate() {
                let s_ref: f64 = (1..=grid.lines())
                    .map(|k| t.psd(component, k as f64 * df, u_ref) * df)
                    .sum();
                let target = a * a * s_ref;
                let var = sums[i][ci] / samples as f64;
                let se = target * (2.0 / samples as f64).sqrt();
                assert!(
                    (var - target).abs() < 5.0 * se,
                    "t = {p}, {component:?}: {var} vs {target}"
                );
            }
        }
    }

    /// Bad input: a mean speed outside the range the field was factored for, a negative speed.
    #[test]
    fn speeds_outside_the_factored_range_are_rejected() {
        let grid = SynthesisGrid::new(0.5, 512, 0.95, None).unwrap();
        let field =
            EvolutionaryWind::new(&[0.0, 10.0], turbulence(), grid, 10.0, 30.0, 1.25, 20).unwrap();
        let mut ws = field.workspace();
        let (mut u, mut w) = (vec![0.0; 1024], vec![0.0; 1024]);
        let mut rng = stream(1, 0, Purpose::HurricaneField, 0);
        let mut speeds = vec![20.0; 512];
        speeds[100] = 31.0;
        assert!(
            field
                .sample(&speeds, &mut rng, &mut ws, &mut u, &mut w)
                .is_err()
        );
        speeds[100] = -1.0;
        assert!(
            field
                .sample(&speeds, &mut rng, &mut ws, &mut u, &mut w)
                .is_err()
        );
        speeds[100] = 20.0;
        assert!(
            field
                .sample(&speeds, &mut rng, &mut ws, &mut u, &mut w)
                .is_ok()
        );
    }
}
