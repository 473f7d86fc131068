//! Spectral-representation synthesis of a real vector process from its cross-spectral matrix
//! (Shinozuka & Deodatis 1991; Deodatis 1996, "Simulation of ergodic multivariate stochastic
//! processes", J. Eng. Mech. 122(8) 778–787).
//!
//! The target is any **one-sided, per Hz, real symmetric** cross-spectral matrix S(n) of dimension
//! N (point wind components along a deck, or later generalised modal forces S_QQ = ΦᵀS_FFΦ). Real
//! means the quadrature spectra are zero, which holds for Davenport's coherence and for any
//! modal projection of it. With H(n) lower triangular, H Hᵀ = S (Cholesky), Deodatis's sample is
//!
//! ```text
//! f_j(t) = Σ_{m=1}^{j} Σ_{l=1}^{Nf} √(2 Δn) H_jm(n_ml) cos(2π n_ml t + φ_ml),
//! n_ml = (l − 1) Δn + m Δn / N            (double-indexed frequencies, eq. 21)
//! ```
//!
//! with φ_ml independent U(0, 2π). (Deodatis writes the two-sided S⁰(ω) and √(2Δω)|H|; with the
//! one-sided per-Hz S = 4π S⁰ the amplitude is √(2Δn) H.) Put k = (l − 1)N + m: the
//! double-indexed frequencies are the single fine grid n_k = k Δn/N = k/(L Δt), and line k
//! carries column m(k) = ((k − 1) mod N) + 1 of H. So each component is one inverse FFT of
//! length L = period/Δt (two real components share one complex FFT). The sample has period
//! T0 = L Δt = N/Δn (Deodatis's T0 = 2πN/Δω): the record must not be longer. Lines run up to
//! the cut-off n_u < 1/(2Δt) (sampling theorem). Over one period every sample reproduces
//! Σ_m H_jm H_km over each base band of N lines (ergodicity, Deodatis 1996 §4).
//!
//! Low frequencies, single-indexed: in the lowest base bands a band [(l−1)Δn, lΔn] spans a
//! wide ratio of frequencies, so a column sampled at one line per band is a poor Riemann sum
//! of a spectrum that changes within the band (a 10-min, 64-point record has Δn = 0.06 Hz,
//! above the Kaimal peak). The lowest [`SINGLE_INDEX_BANDS`]·N lines therefore carry every
//! column with its own phase, A_j(k) = √(2δn) Σ_{m≤j} H_jm(n_k) e^{iφ_mk}, δn = 1/(LΔt) (the
//! single-indexed form of Shinozuka & Jan 1972, as reviewed by Deodatis 1996): exact ensemble spectra
//! on the fine grid at O(N²) per line, which is cheap for these few lines; the FFT is shared.
//! Above, the band ratio is ≤ 9/8 and the double-indexed lines are used, with every column of
//! a base band evaluated at the band's centre (l − ½)Δn (+δn/2): the band then carries
//! S(n_c)Δn exactly, a midpoint rule with second-order error, where H at each line's own
//! frequency (Deodatis's literal choice) gives a first-order, one-sided error (column 1 always
//! at the band's left end). Lines keep their double-indexed frequencies, so the period is still
//! T0 = N/Δn and each sample's band periodogram still equals S(n_c)Δn (ergodicity).
//!
//! Precision: the line amplitudes are computed in f64 and rounded once to f32 for the inverse
//! FFT (rustfft, single precision: 2.2× faster than f64 at L = 2^17 here, half the memory
//! traffic); the samples are accumulated in f64. The FFT's rounding error is O(ε₃₂ log₂ L)
//! of the record's RMS (Higham 2002, "Accuracy and stability of numerical algorithms", §24.1),
//! ~1e-6 here: far below the sampling error of any synthesised statistic (a band periodogram
//! is reproduced within 2e-3 of S Δn, test `one_period_reproduces_cross_spectra_deodatis`).
//!
//! Factorisation: H is computed once per wind state on a log-spaced table of frequencies
//! ([`DEFAULT_NODES_PER_DECADE`] per decade) and interpolated linearly in ln n at each line: the
//! spectra are smooth in ln n, and at 40 nodes per decade the relative error of the
//! reconstructed S(n) is below 1e-3 (test `factor_table_reconstructs_davenport_matrix`). This
//! replaces the N·Nf factorisations of the literal method by ~200.

use super::{FieldError, check_len, positive};
use rand::{Rng, RngExt};
use rustfft::num_complex::{Complex32, Complex64};
use rustfft::{Fft, FftPlanner};
use std::sync::Arc;

/// Factor-table density (nodes per decade of frequency) used unless the caller asks otherwise.
pub const DEFAULT_NODES_PER_DECADE: usize = 40;

/// The lowest `SINGLE_INDEX_BANDS · N` lines are single-indexed (module doc).
pub const SINGLE_INDEX_BANDS: usize = 8;

/// A one-sided (per Hz), real symmetric cross-spectral matrix as a function of frequency.
pub trait CrossSpectralMatrix {
    /// Dimension N (number of components).
    fn dim(&self) -> usize;

    /// S(n) at `frequency_hz` into `s` (column-major N×N, both triangles).
    fn fill(&self, frequency_hz: f64, s: &mut [f64]);

    /// A lower-triangular H with H Hᵀ = S(n), column-major into `h` (upper triangle zero).
    /// The default fills S and factors it with [`cholesky_semidefinite`]; implementations with
    /// a closed-form factor override it.
    fn factor(&self, frequency_hz: f64, h: &mut [f64]) -> Result<(), FieldError> {
        self.fill(frequency_hz, h);
        cholesky_semidefinite(self.dim(), h, frequency_hz)
    }
}

/// In-place lower Cholesky factor of a symmetric positive **semi**-definite matrix
/// (column-major n×n; the upper triangle is overwritten with zeros). A pivot below
/// 1e-12·max(diag) is taken as an exact zero and its column set to zero, the standard
/// treatment of rank-deficient covariance (Higham 2002, §10.3). Hand-written because
/// nalgebra's and faer's Cholesky reject the singular matrices that fully coherent
/// low-frequency wind produces.
pub fn cholesky_semidefinite(n: usize, a: &mut [f64], frequency_hz: f64) -> Result<(), FieldError> {
    check_len("cross-spectral matrix", a.len(), n * n)?;
    let scale = (0..n).map(|j| a[j * n + j]).fold(0.0_f64, f64::max);
    let tol = 1e-12 * scale;
    for m in 0..n {
        let mut d = a[m * n + m];
        for k in 0..m {
            d -= a[k * n + m] * a[k * n + m];
        }
        if d < -1e-9 * scale.max(f64::MIN_POSITIVE) || !d.is_finite() {
            return Err(FieldError::NotSemiDefinite {
                frequency_hz,
                row: m,
                pivot: d,
            });
        }
        if d <= tol {
            for j in m..n {
                a[m * n + j] = 0.0;
            }
        } else {
            let l_mm = d.sqrt();
            a[m * n + m] = l_mm;
            for j in (m + 1)..n {
                let mut s = a[m * n + j];
                for k in 0..m {
                    s -= a[k * n + j] * a[k * n + m];
                }
                a[m * n + j] = s / l_mm;
            }
        }
        for j in 0..m {
            a[m * n + j] = 0.0;
        }
    }
    Ok(())
}

/// The time grid of a synthesis: step, record length, period and cut-off.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SynthesisGrid {
    /// Time step Δt (s).
    pub dt_s: f64,
    /// Samples in the record.
    pub steps: usize,
    /// Samples in one period, L (the FFT length); L ≥ steps.
    pub period_len: usize,
    /// Highest frequency synthesised (Hz), < 1/(2Δt).
    pub cutoff_hz: f64,
}

impl SynthesisGrid {
    /// A grid for `steps` samples at `dt_s` up to `cutoff_hz`. The period defaults to the next
    /// power of two ≥ `steps` samples (fast FFT); a given `period_len` shorter than the record
    /// is an error, never a silently repeating field.
    pub fn new(
        dt_s: f64,
        steps: usize,
        cutoff_hz: f64,
        period_len: Option<usize>,
    ) -> Result<Self, FieldError> {
        positive("dt_s", dt_s)?;
        positive("cutoff_hz", cutoff_hz)?;
        if steps < 2 {
            return Err(FieldError::Count {
                name: "time steps",
                count: steps,
                allowed: "at least 2 are needed",
            });
        }
        let limit_s = 0.5 / cutoff_hz;
        if dt_s >= limit_s {
            return Err(FieldError::Aliasing {
                dt_s,
                cutoff_hz,
                limit_s,
            });
        }
        let period_len = period_len.unwrap_or_else(|| steps.next_power_of_two());
        if period_len < steps {
            return Err(FieldError::RecordLongerThanPeriod {
                record: steps,
                period: period_len,
            });
        }
        Ok(Self {
            dt_s,
            steps,
            period_len,
            cutoff_hz,
        })
    }

    /// Fine frequency spacing 1/(L Δt) (Hz).
    pub fn df_hz(&self) -> f64 {
        1.0 / (self.period_len as f64 * self.dt_s)
    }

    /// Number of frequency lines k = 1..=K with n_k ≤ cut-off (and k < L/2).
    pub fn lines(&self) -> usize {
        let k = (self.cutoff_hz / self.df_hz()).floor() as usize;
        k.min(self.period_len / 2 - 1)
    }

    /// Duration of the record (s).
    pub fn duration_s(&self) -> f64 {
        self.steps as f64 * self.dt_s
    }
}

/// H(n) tabulated at the synthesiser's log-spaced nodes.
#[derive(Debug, Clone)]
pub struct SpectralFactor {
    dim: usize,
    /// Node-major, then row-major N×N lower triangle: `h[(node·N + j)·N + m]`.
    h: Vec<f64>,
}

impl SpectralFactor {
    pub fn dim(&self) -> usize {
        self.dim
    }
}

/// Caller-owned scratch for [`Synthesizer`]: the FFT buffer, FFT scratch and one sample's phases.
pub struct SynthesisWorkspace {
    buf: Vec<Complex32>,
    scratch: Vec<Complex32>,
    /// e^{iφ_k}, k = 1..=K (index k − 1), the double-indexed lines.
    phases: Vec<Complex64>,
    /// e^{iφ_mk} of the single-indexed low lines: index (k − 1)·N + m.
    phases_low: Vec<Complex64>,
}

/// FFT plan, frequency lines and factor-table nodes for one [`SynthesisGrid`] and dimension;
/// built once and shared by `&` (it is `Send + Sync`).
pub struct Synthesizer {
    grid: SynthesisGrid,
    dim: usize,
    fft: Arc<dyn Fft<f32>>,
    /// Table node frequencies (Hz), log-spaced from the first line to the cut-off.
    nodes_hz: Vec<f64>,
    /// For line k (index k − 1): the table interval and the weight of its upper node.
    line_node: Vec<u32>,
    line_weight: Vec<f64>,
    /// Lines 1..=low_lines are single-indexed.
    low_lines: usize,
}

impl Synthesizer {
    /// Plan the synthesis of a `dim`-component process on `grid`, with the factor tabulated at
    /// `nodes_per_decade` log-spaced frequencies per decade.
    pub fn new(
        grid: SynthesisGrid,
        dim: usize,
        nodes_per_decade: usize,
    ) -> Result<Self, FieldError> {
        if dim == 0 {
            return Err(FieldError::Count {
                name: "components (points)",
                count: 0,
                allowed: "at least 1 is needed",
            });
        }
        if nodes_per_decade < 2 {
            return Err(FieldError::Count {
                name: "nodes per decade",
                count: nodes_per_decade,
                allowed: "at least 2 are needed",
            });
        }
        let lines = grid.lines();
        if lines < 1 {
            return Err(FieldError::OutOfRange {
                name: "cutoff_hz",
                value: grid.cutoff_hz,
                allowed: "must exceed the frequency spacing 1/(period) so that one line is synthesised",
            });
        }
        let df = grid.df_hz();
        let (f_lo, f_hi) = (df, lines as f64 * df);
        let decades = (f_hi / f_lo).log10();
        let count = ((decades * nodes_per_decade as f64).ceil() as usize).max(1) + 1;
        let step = (f_hi / f_lo).ln() / (count - 1) as f64;
        let nodes_hz: Vec<f64> = (0..count)
            .map(|i| {
                if i + 1 == count {
                    f_hi
                } else {
                    f_lo * (step * i as f64).exp()
                }
            })
            .collect();
        let mut line_node = Vec::with_capacity(lines);
        let mut line_weight = Vec::with_capacity(lines);
        let low_lines = (SINGLE_INDEX_BANDS * dim).min(lines);
        for k in 1..=lines {
            // Single-indexed lines use their own frequency; a double-indexed line uses the
            // centre of its base band, ((l−1)N + (N+1)/2) δn (midpoint rule, module doc).
            let f = if k <= low_lines {
                k as f64 * df
            } else {
                let l = (k - 1) / dim;
                ((l * dim) as f64 + 0.5 * (dim + 1) as f64) * df
            }
            .min(f_hi);
            let s = if step > 0.0 {
                (f / f_lo).ln() / step
            } else {
                0.0
            };
            let i = (s.floor().max(0.0) as usize).min(count.saturating_sub(2));
            let w = if count >= 2 {
                ((f.ln() - nodes_hz[i].ln()) / (nodes_hz[i + 1].ln() - nodes_hz[i].ln()))
                    .clamp(0.0, 1.0)
            } else {
                0.0
            };
            line_node.push(i as u32);
            line_weight.push(w);
        }
        // The band loop of `pair_into_buffer` relies on one interval and weight per base band.
        debug_assert!((low_lines + 1..=lines).all(|k| {
            let first = low_lines.max(((k - 1) / dim) * dim) + 1;
            line_node[k - 1] == line_node[first - 1] && line_weight[k - 1] == line_weight[first - 1]
        }));
        let fft = FftPlanner::<f32>::new().plan_fft_inverse(grid.period_len);
        Ok(Self {
            grid,
            dim,
            fft,
            nodes_hz,
            line_node,
            line_weight,
            low_lines,
        })
    }

    pub fn grid(&self) -> &SynthesisGrid {
        &self.grid
    }

    pub fn dim(&self) -> usize {
        self.dim
    }

    /// Frequencies (Hz) of the factor table.
    pub fn nodes_hz(&self) -> &[f64] {
        &self.nodes_hz
    }

    /// Base frequency band Δn = N/(L Δt) that each line's amplitude √(2 Δn) H carries.
    pub fn band_hz(&self) -> f64 {
        self.dim as f64 * self.grid.df_hz()
    }

    /// A workspace sized for this synthesiser.
    pub fn workspace(&self) -> SynthesisWorkspace {
        SynthesisWorkspace {
            buf: vec![Complex32::new(0.0, 0.0); self.grid.period_len],
            scratch: vec![Complex32::new(0.0, 0.0); self.fft.get_inplace_scratch_len()],
            phases: vec![Complex64::new(1.0, 0.0); self.grid.lines()],
            phases_low: vec![Complex64::new(1.0, 0.0); self.low_lines * self.dim],
        }
    }

    /// Lines k ≤ this are single-indexed (all columns, own phases).
    pub fn low_lines(&self) -> usize {
        self.low_lines
    }

    /// Tabulate the factor of `csm` at the nodes (once per wind state).
    pub fn factor(&self, csm: &impl CrossSpectralMatrix) -> Result<SpectralFactor, FieldError> {
        let mut out = SpectralFactor {
            dim: self.dim,
            h: Vec::new(),
        };
        self.factor_into(csm, &mut out)?;
        Ok(out)
    }

    /// [`Self::factor`] into `out`, reusing its buffer (allocation-free once it has held a
    /// factor of this synthesiser).
    pub fn factor_into(
        &self,
        csm: &impl CrossSpectralMatrix,
        out: &mut SpectralFactor,
    ) -> Result<(), FieldError> {
        let n = self.dim;
        if csm.dim() != n {
            return Err(FieldError::Count {
                name: "cross-spectral matrix dimension",
                count: csm.dim(),
                allowed: "must equal the synthesiser's dimension",
            });
        }
        out.dim = n;
        out.h.resize(self.nodes_hz.len() * n * n, 0.0);
        for (i, &f) in self.nodes_hz.iter().enumerate() {
            // Column-major from `csm`, then transposed in place.
            let node = &mut out.h[i * n * n..(i + 1) * n * n];
            csm.factor(f, node)?;
            // The synthesis relies on H being lower triangular (zero above the diagonal).
            for m in 1..n {
                for j in 0..m {
                    let v = node[m * n + j];
                    if v != 0.0 {
                        return Err(FieldError::OutOfRange {
                            name: "factor H above the diagonal",
                            value: v,
                            allowed: "H must be lower triangular (CrossSpectralMatrix::factor)",
                        });
                    }
                }
            }
            // Store row-major (row j contiguous over m): a synthesis pass over all lines for
            // one pair of rows then reads two short rows per node instead of striding the table.
            for j in 0..n {
                for m in j + 1..n {
                    node.swap(j * n + m, m * n + j);
                }
            }
        }
        Ok(())
    }

    /// H_jm at line k (1-based) by linear interpolation in ln n between table nodes.
    #[inline]
    fn h_at_line(&self, factor: &SpectralFactor, k: usize, j: usize, m: usize) -> f64 {
        let n = self.dim;
        let i = self.line_node[k - 1] as usize;
        let w = self.line_weight[k - 1];
        let a = factor.h[(i * n + j) * n + m];
        let b = factor.h[((i + 1) * n + j) * n + m];
        a + w * (b - a)
    }

    /// H_jm(n) from the table, linear in ln n between nodes (clamped to the table's range).
    pub fn factor_at(&self, factor: &SpectralFactor, j: usize, m: usize, frequency_hz: f64) -> f64 {
        let n = self.dim;
        let count = self.nodes_hz.len();
        let f = frequency_hz.clamp(self.nodes_hz[0], self.nodes_hz[count - 1]);
        let i = match self.nodes_hz.binary_search_by(|x| x.total_cmp(&f)) {
            Ok(i) => i,
            Err(i) => i.saturating_sub(1),
        }
        .min(count.saturating_sub(2));
        let i1 = (i + 1).min(count - 1);
        let w = if i1 > i {
            ((f.ln() - self.nodes_hz[i].ln()) / (self.nodes_hz[i1].ln() - self.nodes_hz[i].ln()))
                .clamp(0.0, 1.0)
        } else {
            0.0
        };
        let a = factor.h[(i * n + j) * n + m];
        a + w * (factor.h[(i1 * n + j) * n + m] - a)
    }

    /// The reconstructed S_jk(n) = Σ_m H_jm H_km from the interpolated table at any
    /// `frequency_hz` within it (for checks against the target).
    pub fn reconstructed_csd(
        &self,
        factor: &SpectralFactor,
        j: usize,
        k: usize,
        frequency_hz: f64,
    ) -> f64 {
        (0..self.dim)
            .map(|m| {
                self.factor_at(factor, j, m, frequency_hz)
                    * self.factor_at(factor, k, m, frequency_hz)
            })
            .sum()
    }

    /// The exact ensemble covariance E[f_j(t) f_k(t)] of this synthesis with `factor`:
    /// δn Σ_{k ≤ low} Σ_m H_jm H_km + Δn Σ_{k > low} H_j,m(k) H_k,m(k) over the lines (for checks
    /// of the discretisation against ∫S_jk dn).
    pub fn ensemble_covariance(&self, factor: &SpectralFactor, j: usize, k: usize) -> f64 {
        let n = self.dim;
        let mut low = 0.0;
        for line in 1..=self.low_lines {
            for m in 0..=j.min(k) {
                low += self.h_at_line(factor, line, j, m) * self.h_at_line(factor, line, k, m);
            }
        }
        let mut high = 0.0;
        for line in self.low_lines + 1..=self.grid.lines() {
            let m = (line - 1) % n;
            if m <= j.min(k) {
                high += self.h_at_line(factor, line, j, m) * self.h_at_line(factor, line, k, m);
            }
        }
        low * self.grid.df_hz() + high * self.band_hz()
    }

    /// Draw one sample's phases φ_k ~ U(0, 2π) into the workspace.
    pub fn draw_phases(&self, rng: &mut impl Rng, ws: &mut SynthesisWorkspace) {
        for p in ws.phases.iter_mut().chain(ws.phases_low.iter_mut()) {
            let phi = std::f64::consts::TAU * rng.random::<f64>();
            let (s, c) = phi.sin_cos();
            *p = Complex64::new(c, s);
        }
    }

    /// One sample of the stationary process: `out[j·steps + p]` = f_j(p Δt).
    pub fn sample(
        &self,
        factor: &SpectralFactor,
        rng: &mut impl Rng,
        ws: &mut SynthesisWorkspace,
        out: &mut [f64],
    ) -> Result<(), FieldError> {
        check_len("out", out.len(), self.dim * self.grid.steps)?;
        self.draw_phases(rng, ws);
        self.emit(factor, ws, None, out, true)
    }

    /// `out[j·steps + p]` = f_j(p Δt) of `factor` with the workspace's current phases (those
    /// of the last [`Self::sample`] or [`Self::draw_phases`]), drawing nothing: a second
    /// process with the same phases, e.g. the unadmitted wind beside the admitted one.
    pub fn resynthesise(
        &self,
        factor: &SpectralFactor,
        ws: &mut SynthesisWorkspace,
        out: &mut [f64],
    ) -> Result<(), FieldError> {
        check_len("out", out.len(), self.dim * self.grid.steps)?;
        self.emit(factor, ws, None, out, true)
    }

    /// Add the process built from `factor` with the workspace's current phases to `out`
    /// (`out[j·steps + p] += weight[p] · f_j(p Δt)`; weight 1 when `None`). Keeping the phases
    /// and changing the factor gives processes with common phases, which the evolutionary
    /// synthesis combines.
    pub fn accumulate(
        &self,
        factor: &SpectralFactor,
        ws: &mut SynthesisWorkspace,
        weight: Option<&[f64]>,
        out: &mut [f64],
    ) -> Result<(), FieldError> {
        self.emit(factor, ws, weight, out, false)
    }

    /// `out[j·steps + p] = weight[p] · f_j(p Δt)` with the workspace's current phases: the first
    /// term of a sum of [`Self::accumulate`] calls, without clearing `out` first.
    pub fn assign(
        &self,
        factor: &SpectralFactor,
        ws: &mut SynthesisWorkspace,
        weight: &[f64],
        out: &mut [f64],
    ) -> Result<(), FieldError> {
        self.emit(factor, ws, Some(weight), out, true)
    }

    /// `out = f` or `out = weight · f` (overwrite, one pass over `out`) or `out += weight · f`:
    /// [`Self::emit_impl`] compiled for AVX2 where the CPU has it (every operation is
    /// element-wise, without FMA, so the result is bit-identical to the baseline build; the FFT
    /// picks its own kernels).
    fn emit(
        &self,
        factor: &SpectralFactor,
        ws: &mut SynthesisWorkspace,
        weight: Option<&[f64]>,
        out: &mut [f64],
        overwrite: bool,
    ) -> Result<(), FieldError> {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU supports AVX2 (checked just above).
            return unsafe { self.emit_avx2(factor, ws, weight, out, overwrite) };
        }
        self.emit_impl(factor, ws, weight, out, overwrite)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn emit_avx2(
        &self,
        factor: &SpectralFactor,
        ws: &mut SynthesisWorkspace,
        weight: Option<&[f64]>,
        out: &mut [f64],
        overwrite: bool,
    ) -> Result<(), FieldError> {
        self.emit_impl(factor, ws, weight, out, overwrite)
    }

    #[inline(always)]
    fn emit_impl(
        &self,
        factor: &SpectralFactor,
        ws: &mut SynthesisWorkspace,
        weight: Option<&[f64]>,
        out: &mut [f64],
        overwrite: bool,
    ) -> Result<(), FieldError> {
        let n = self.dim;
        let steps = self.grid.steps;
        check_len("out", out.len(), n * steps)?;
        check_len("workspace", ws.buf.len(), self.grid.period_len)?;
        if factor.dim != n {
            return Err(FieldError::Count {
                name: "factor dimension",
                count: factor.dim,
                allowed: "must equal the synthesiser's dimension",
            });
        }
        if let Some(w) = weight {
            check_len("weight", w.len(), steps)?;
        }
        let mut j = 0;
        while j < n {
            let second = (j + 1 < n).then_some(j + 1);
            self.pair_into_buffer(factor, ws, j, second);
            let (head, tail) = out.split_at_mut((j + 1) * steps);
            let out_a = &mut head[j * steps..];
            let (re_part, im_part) = (&ws.buf[..steps], second.is_some());
            match weight {
                // Both components of the pair are added in one pass over the buffer.
                Some(w) if im_part && overwrite => {
                    weighted_pair::<true>(out_a, &mut tail[..steps], re_part, w)
                }
                Some(w) if im_part => weighted_pair::<false>(out_a, &mut tail[..steps], re_part, w),
                Some(w) if overwrite => weighted_one::<true>(out_a, re_part, w),
                Some(w) => weighted_one::<false>(out_a, re_part, w),
                None if overwrite => {
                    for (o, z) in out_a.iter_mut().zip(re_part) {
                        *o = f64::from(z.re);
                    }
                    if im_part {
                        for (o, z) in tail[..steps].iter_mut().zip(re_part) {
                            *o = f64::from(z.im);
                        }
                    }
                }
                None => {
                    for (o, z) in out_a.iter_mut().zip(re_part) {
                        *o += f64::from(z.re);
                    }
                    if im_part {
                        for (o, z) in tail[..steps].iter_mut().zip(re_part) {
                            *o += f64::from(z.im);
                        }
                    }
                }
            }
            j += 2;
        }
        Ok(())
    }

    /// Fill the workspace buffer with the Fourier coefficients of components `a` and `b` (packed
    /// as real and imaginary parts) and inverse-FFT it: afterwards `buf[p] = f_a(pΔt) + i f_b(pΔt)`.
    #[inline(always)]
    fn pair_into_buffer(
        &self,
        factor: &SpectralFactor,
        ws: &mut SynthesisWorkspace,
        a: usize,
        b: Option<usize>,
    ) {
        let n = self.dim;
        let nn = n * n;
        let len = self.grid.period_len;
        let lines = self.grid.lines();
        let h = &factor.h;
        // H is lower triangular and the table holds its zeros, so rows are read without
        // branching on m ≤ j; a missing second component reads row a with weight 0.
        let (rb, sb) = match b {
            Some(b) => (b, 1.0),
            None => (a, 0.0),
        };
        // Only lines 1..=K and their mirrors are written below; clear the rest.
        ws.buf[0] = Complex32::new(0.0, 0.0);
        ws.buf[lines + 1..len - lines]
            .iter_mut()
            .for_each(|z| *z = Complex32::new(0.0, 0.0));
        // Low lines, single-indexed: A_j(k) = ½√(2 δn) Σ_{m≤j} H_jm(n_k) e^{iφ_mk}.
        let amp_low = 0.5 * (2.0 * self.grid.df_hz()).sqrt();
        let top = a.max(rb) + 1;
        for k in 1..=self.low_lines {
            let i = self.line_node[k - 1] as usize;
            let w = self.line_weight[k - 1];
            let (ra0, ra1) = (
                &h[i * nn + a * n..][..top],
                &h[(i + 1) * nn + a * n..][..top],
            );
            let (rb0, rb1) = (
                &h[i * nn + rb * n..][..top],
                &h[(i + 1) * nn + rb * n..][..top],
            );
            let ph = &ws.phases_low[(k - 1) * n..][..top];
            let mut za = Complex64::new(0.0, 0.0);
            let mut zb = Complex64::new(0.0, 0.0);
            for m in 0..top {
                za += ph[m] * (ra0[m] + w * (ra1[m] - ra0[m]));
                zb += ph[m] * (rb0[m] + w * (rb1[m] - rb0[m]));
            }
            let (za, zb) = (za * amp_low, zb * (amp_low * sb));
            // Z = X_a + i X_b at k, conj(X_a) + i conj(X_b) at L − k.
            ws.buf[k] = single(za + Complex64::i() * zb);
            ws.buf[len - k] = single(za.conj() + Complex64::i() * zb.conj());
        }
        let amp = 0.5 * (2.0 * self.band_hz()).sqrt();
        let (ra, rbo) = (a * n, rb * n);
        // Double-indexed lines, one base band at a time: line k = l·N + m + 1 carries column m,
        // and every line of band l has the band centre's table interval and weight (module
        // doc), so a band reads rows a and b of two table nodes contiguously.
        let mut k0 = self.low_lines + 1;
        while k0 <= lines {
            let l = (k0 - 1) / n;
            let k1 = ((l + 1) * n).min(lines);
            let m0 = k0 - 1 - l * n;
            let i = self.line_node[k0 - 1] as usize;
            let w = self.line_weight[k0 - 1];
            let cols = m0..m0 + (k1 + 1 - k0);
            let (ha0, ha1) = (
                &h[i * nn + ra..][cols.clone()],
                &h[(i + 1) * nn + ra..][cols.clone()],
            );
            let (hb0, hb1) = (
                &h[i * nn + rbo..][cols.clone()],
                &h[(i + 1) * nn + rbo..][cols],
            );
            let ph = &ws.phases[k0 - 1..k1];
            let (low, high) = ws.buf.split_at_mut(len - k1);
            let (fwd, back) = (&mut low[k0..=k1], &mut high[..=k1 - k0]);
            let count = fwd.len();
            for j in 0..count {
                let ha = ha0[j] + w * (ha1[j] - ha0[j]);
                let hb = sb * (hb0[j] + w * (hb1[j] - hb0[j]));
                let e = ph[j];
                let (c, d) = (amp * ha, amp * hb);
                // (c + i d) e^{+iφ} at k and (c + i d) e^{−iφ} at L − k.
                fwd[j] = Complex32::new((c * e.re - d * e.im) as f32, (c * e.im + d * e.re) as f32);
                back[count - 1 - j] =
                    Complex32::new((c * e.re + d * e.im) as f32, (d * e.re - c * e.im) as f32);
            }
            k0 = k1 + 1;
        }
        self.fft.process_with_scratch(&mut ws.buf, &mut ws.scratch);
    }

    /// Time the FFTs alone that one sample needs (⌈N/2⌉ inverse FFTs of length L) on the
    /// workspace buffer: the yardstick of the synthesis benchmark.
    pub fn fft_only(&self, ws: &mut SynthesisWorkspace) {
        for _ in 0..self.dim.div_ceil(2) {
            self.fft.process_with_scratch(&mut ws.buf, &mut ws.scratch);
        }
    }
}

/// Lanes of the weighted accumulation loops: fixed-size chunks that the compiler vectorises
/// (the f32 → f64 conversion and the re/im de-interleave of the FFT buffer included).
const ACC_LANES: usize = 8;

/// `out_a[p] += w[p]·re z[p]`, `out_b[p] += w[p]·im z[p]` (`=` when `ASSIGN`) over fixed-size
/// chunks, so the loop vectorises. A zero weight (outside a speed node's support) adds an exact
/// zero (the FFT output is finite), so `out` keeps its value there.
#[inline(always)]
fn weighted_pair<const ASSIGN: bool>(
    out_a: &mut [f64],
    out_b: &mut [f64],
    z: &[Complex32],
    w: &[f64],
) {
    let n = out_a.len().min(out_b.len()).min(z.len()).min(w.len());
    let body = n / ACC_LANES * ACC_LANES;
    let step = |oa: &mut f64, ob: &mut f64, z: Complex32, wp: f64| {
        let (a, b) = (wp * f64::from(z.re), wp * f64::from(z.im));
        if ASSIGN {
            (*oa, *ob) = (a, b);
        } else {
            *oa += a;
            *ob += b;
        }
    };
    for (((oa, ob), z), w) in out_a[..body]
        .chunks_exact_mut(ACC_LANES)
        .zip(out_b[..body].chunks_exact_mut(ACC_LANES))
        .zip(z[..body].chunks_exact(ACC_LANES))
        .zip(w[..body].chunks_exact(ACC_LANES))
    {
        // Local copies: no aliasing for the optimiser to doubt, so the chunk vectorises.
        let (mut a, mut b) = ([0.0; ACC_LANES], [0.0; ACC_LANES]);
        a.copy_from_slice(oa);
        b.copy_from_slice(ob);
        for l in 0..ACC_LANES {
            step(&mut a[l], &mut b[l], z[l], w[l]);
        }
        oa.copy_from_slice(&a);
        ob.copy_from_slice(&b);
    }
    for p in body..n {
        step(&mut out_a[p], &mut out_b[p], z[p], w[p]);
    }
}

/// `out[p] += w[p]·re z[p]` (`=` when `ASSIGN`; as [`weighted_pair`], one component).
#[inline(always)]
fn weighted_one<const ASSIGN: bool>(out: &mut [f64], z: &[Complex32], w: &[f64]) {
    let n = out.len().min(z.len()).min(w.len());
    let body = n / ACC_LANES * ACC_LANES;
    let step = |o: &mut f64, z: Complex32, wp: f64| {
        let a = wp * f64::from(z.re);
        if ASSIGN {
            *o = a;
        } else {
            *o += a;
        }
    };
    for ((o, z), w) in out[..body]
        .chunks_exact_mut(ACC_LANES)
        .zip(z[..body].chunks_exact(ACC_LANES))
        .zip(w[..body].chunks_exact(ACC_LANES))
    {
        let mut a = [0.0; ACC_LANES];
        a.copy_from_slice(o);
        for l in 0..ACC_LANES {
            step(&mut a[l], z[l], w[l]);
        }
        o.copy_from_slice(&a);
    }
    for p in body..n {
        step(&mut out[p], z[p], w[p]);
    }
}

/// A line amplitude computed in f64, rounded once for the single-precision FFT.
#[inline(always)]
fn single(z: Complex64) -> Complex32 {
    Complex32::new(z.re as f32, z.im as f32)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::random::{Purpose, stream};

    /// A 3×3 exponential-coherence matrix for the generic (Cholesky) path.
    struct Expo {
        x: [f64; 3],
    }

    impl CrossSpectralMatrix for Expo {
        fn dim(&self) -> usize {
            3
        }
        fn fill(&self, f: f64, s: &mut [f64]) {
            let psd = 1.0 / (1.0 + f * f);
            for j in 0..3 {
                for k in 0..3 {
                    s[k * 3 + j] = psd * (-2.0 * f * (self.x[j] - self.x[k]).abs()).exp();
                }
            }
        }
    }

    /// Reference: Higham (2002) §10: the factor rebuilds A, and a rank-deficient matrix (all
    /// ones, rank 1) factors with zero trailing columns. Tolerance 1e-12: round-off of a 3×3.
    #[test]
    fn cholesky_semidefinite_rebuilds_matrix() {
        let e = Expo { x: [0.0, 1.0, 3.0] };
        let mut s = vec![0.0; 9];
        e.fill(0.4, &mut s);
        let mut h = s.clone();
        cholesky_semidefinite(3, &mut h, 0.4).unwrap();
        for j in 0..3 {
            for k in 0..3 {
                let r: f64 = (0..3).map(|m| h[m * 3 + j] * h[m * 3 + k]).sum();
                assert!((r - s[k * 3 + j]).abs() < 1e-12);
            }
        }
        let mut ones = vec![1.0; 9];
        cholesky_semidefinite(3, &mut ones, 0.0).unwrap();
        assert_eq!(ones, vec![1.0, 1.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
        let mut bad = vec![1.0, 2.0, 2.0, 1.0];
        assert!(matches!(
            cholesky_semidefinite(2, &mut bad, 0.0),
            Err(FieldError::NotSemiDefinite { row: 1, .. })
        ));
    }

    /// The AVX2 build of the line fill and accumulation ([`Synthesizer::emit`]'s dispatch) is the
    /// baseline loop compiled with wider vectors and no FMA: bit-identical output in all three
    /// modes (overwrite, weighted assign, weighted accumulate), on a grid whose length is not a
    /// multiple of any vector width. x86-64 CPUs without AVX2 cannot run the variant, and the
    /// test says so by failing rather than passing without comparing anything.
    #[cfg(target_arch = "x86_64")]
    #[test]
    fn emit_avx2_bit_identical() {
        assert!(
            std::arch::is_x86_feature_detected!("avx2"),
            "this CPU has no AVX2: the vector build cannot be compared"
        );
        let e = Expo { x: [0.0, 1.0, 3.0] };
        let steps = 4093;
        let grid = SynthesisGrid::new(0.05, steps, 8.0, None).unwrap();
        let syn = Synthesizer::new(grid, 3, DEFAULT_NODES_PER_DECADE).unwrap();
        let factor = syn.factor(&e).unwrap();
        let weight: Vec<f64> = (0..steps).map(|p| 0.5 + (p as f64 * 0.01).sin()).collect();
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        let mut rng = stream(3, 0, Purpose::Command, 0);
        let mut ws = syn.workspace();
        syn.draw_phases(&mut rng, &mut ws);
        let cases: [(Option<&[f64]>, bool); 3] =
            [(None, true), (Some(&weight), true), (Some(&weight), false)];
        for (w, overwrite) in cases {
            let start: Vec<f64> = (0..3 * steps).map(|i| (i as f64).cos()).collect();
            let (mut a, mut b) = (start.clone(), start);
            syn.emit_impl(&factor, &mut ws, w, &mut a, overwrite)
                .unwrap();
            // SAFETY: AVX2 was detected above.
            unsafe { syn.emit_avx2(&factor, &mut ws, w, &mut b, overwrite) }.unwrap();
            assert_eq!(
                bits(&a),
                bits(&b),
                "weight {}, overwrite {overwrite}",
                w.is_some()
            );
            assert!(a.iter().any(|&x| x != 0.0));
        }
    }

    /// Reference: Deodatis (1996) §4, ergodicity of the double-indexed lines: over one period
    /// every sample's periodogram at line k equals Δn·H_j,m(k) H_k,m(k) (only column m(k) lives
    /// on line k), so over a base band of N lines it reproduces Σ_m H_jm H_km Δn = S_jk(n_c) Δn
    /// with every column taken at the band centre n_c. The check is deterministic (phases
    /// cancel in X_j X_k*) against the analytic matrix at n_c; the tolerance is the factor-table
    /// interpolation, 2e-3 of the band's auto-spectral power √(S_jj S_kk)·N·δn.
    #[test]
    fn one_period_reproduces_cross_spectra_deodatis() {
        let e = Expo { x: [0.0, 1.0, 3.0] };
        let grid = SynthesisGrid::new(0.05, 4096, 8.0, None).unwrap();
        let syn = Synthesizer::new(grid, 3, DEFAULT_NODES_PER_DECADE).unwrap();
        let factor = syn.factor(&e).unwrap();
        let mut ws = syn.workspace();
        let mut out = vec![0.0; 3 * 4096];
        let mut rng = stream(1, 0, Purpose::Command, 0);
        syn.sample(&factor, &mut rng, &mut ws, &mut out).unwrap();
        // Forward DFT of each component at lines k: X_j(k) = (1/L) Σ_p f_j(p) e^{-i2πkp/L}.
        let l = 4096;
        let mut planner = FftPlanner::new();
        let fwd = planner.plan_fft_forward(l);
        let spectra: Vec<Vec<Complex64>> = (0..3)
            .map(|j| {
                let mut b: Vec<Complex64> = out[j * l..(j + 1) * l]
                    .iter()
                    .map(|&v| Complex64::new(v / l as f64, 0.0))
                    .collect();
                fwd.process(&mut b);
                b
            })
            .collect();
        let df = grid.df_hz();
        let mut s = vec![0.0; 9];
        // Bands of N = 3 lines starting at k = 1 + 3q, above the single-indexed low lines.
        assert_eq!(syn.low_lines(), SINGLE_INDEX_BANDS * 3);
        for q in [8usize, 10, 40, 150, 400] {
            let ks = 1 + 3 * q..1 + 3 * q + 3;
            for (j, k) in [(0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2)] {
                // One-sided: 2 |X|² per line is the power a_k²/2 of that cosine.
                let est: f64 = ks
                    .clone()
                    .map(|kk| 2.0 * (spectra[j][kk] * spectra[k][kk].conj()).re)
                    .sum();
                // All columns of the band are evaluated at its centre: the band carries
                // S_jk(n_c)·N·δn exactly.
                let fc = ((3 * q) as f64 + 2.0) * df;
                e.fill(fc, &mut s);
                let scale = (s[j * 3 + j] * s[k * 3 + k]).sqrt() * 3.0 * df;
                let target = s[k * 3 + j] * 3.0 * df;
                assert!(
                    (est - target).abs() < 2e-3 * scale,
                    "band {q} ({j},{k}): {est} vs {target}"
                );
            }
        }
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(64))]
        /// Property (Higham 2002 §10.3): for any A = B Bᵀ, B n×r with r ≤ n (rank-deficient
        /// when r < n), the semi-definite factor rebuilds A to 1e-9 of its largest entry
        /// (round-off of pivots near the zero threshold) and is lower triangular.
        #[test]
        fn cholesky_semidefinite_rebuilds_any_gram_matrix(
            n in 1usize..7,
            r in 1usize..7,
            entries in proptest::collection::vec(-3.0f64..3.0, 49),
        ) {
            let r = r.min(n);
            let b = |i: usize, k: usize| entries[i * 7 + k];
            let mut a = vec![0.0; n * n];
            for i in 0..n {
                for j in 0..n {
                    a[j * n + i] = (0..r).map(|k| b(i, k) * b(j, k)).sum();
                }
            }
            let scale = a.iter().fold(1e-300_f64, |m, v| m.max(v.abs()));
            let mut h = a.clone();
            cholesky_semidefinite(n, &mut h, 0.0).unwrap();
            for i in 0..n {
                for j in 0..n {
                    if j > i {
                        proptest::prop_assert_eq!(h[j * n + i], 0.0);
                    }
                    let rebuilt: f64 = (0..n).map(|m| h[m * n + i] * h[m * n + j]).sum();
                    proptest::prop_assert!((rebuilt - a[j * n + i]).abs() < 1e-9 * scale);
                }
            }
        }
    }

    /// Bad input gets an error, never a wrong field: a step that cannot carry the cut-off
    /// (sampling theorem), a record longer than the period, zero components.
    #[test]
    fn bad_grids_are_rejected() {
        assert!(matches!(
            SynthesisGrid::new(0.5, 100, 1.0, None),
            Err(FieldError::Aliasing { .. })
        ));
        assert!(matches!(
            SynthesisGrid::new(0.1, 1000, 2.0, Some(512)),
            Err(FieldError::RecordLongerThanPeriod {
                record: 1000,
                period: 512
            })
        ));
        let g = SynthesisGrid::new(0.1, 1000, 2.0, None).unwrap();
        assert_eq!(g.period_len, 1024);
        assert!(matches!(
            Synthesizer::new(g, 0, 40),
            Err(FieldError::Count { count: 0, .. })
        ));
        assert!(SynthesisGrid::new(-0.1, 1000, 2.0, None).is_err());
    }
}
