//! Wind-only passage (bridge closed): decoupled modal equations advanced exactly.
//!
//! With the aeroelastic terms kept mode by mode ([`crate::aero::Coupling::ModeByMode`]) each
//! mode obeys q̈ + c(Ū) q̇ + k(Ū) q = Q(t), c = 2ζω − C_ae,ii(Ū), k = ω² − K_ae,ii(Ū). For
//! Q(t) linear over a step (the linear interpolation of the modal wind input), the state
//! x = (q, q̇) advances exactly by (Nigam & Jennings 1969; Chopra 2012, §5.2):
//!
//! ```text
//! x_{n+1} = Φ x_n + Γ₀ Q_n + Γ₁ Q_{n+1},   Φ = e^{AΔt},  A = [[0, 1], [−k, −c]]
//! J₀ = A⁻¹(Φ − I),  J₁ = A⁻¹(ΔtΦ − J₀),  Γ₀ = J₁b/Δt,  Γ₁ = (J₀ − J₁/Δt)b,  b = (0, 1)
//! ```
//!
//! with Φ in closed form, e^{AΔt} = e^{−cΔt/2}[cos μΔt I + (sin μΔt/μ)(A + c/2 I)],
//! μ² = k − c²/4 (cosh/sinh for μ² < 0; Cayley–Hamilton for 2×2 matrices). There is no period
//! error, so the step only has to sample the stress peaks, and the rainflow counters of the
//! sinks refine each sampled peak to the vertex of the parabola through it and its neighbours
//! ([`crate::fatigue::rainflow::ResponseCounter`]): default 3 steps per period of the highest
//! mode, [`PassageOptions`], where the measured rainflow damage is converged to 0.2 % on the
//! default study's bridge. The coefficients are recomputed
//! when Ū has left the band |Ū − U_ref| ≤ `aero_refresh_rel`·U_ref around the speed U_ref
//! they were evaluated at; between refreshes the aeroelastic terms are those of U_ref (an
//! O(refresh_rel) relative error in the aerodynamic part of c and k). The mean speed of a
//! passage is known in advance, so each refresh evaluates them ahead of Ū in the direction it
//! is moving (`look_ahead`): the same bound holds over about twice Ū's travel, which halves
//! the refreshes of a storm's slow rise and fall.
//!
//! **Step on the forcing grid.** Unless `dt_s` is given, the step divides the forcing grid
//! step: Δt = Δt_Q / n, n = ⌈Δt_Q / Δt_target⌉ with Δt_target = T_min / `steps_per_period`
//! (so at least the requested steps per period). The solver's Q(t) is then exactly the
//! piecewise-linear interpolant of the forcing samples (an incommensurate step re-linearises
//! it between its own points and loses variance), and when the solve starts on a grid node the loop walks the grid incrementally (row and
//! sub-step counters, the fractions j/n tabulated once) instead of locating every t.

use super::modal_wind::buffeting_force;
use super::sink::StressSink;
use super::step::{HighestFrequency, choose_dt};
use super::wind::{DeckAero, ModalWind};
use super::{DynamicsError, SolveReport, invalid, validate_deck};
use crate::aero::Coupling;
use crate::structure::ModalDeck;
use std::time::Instant;

/// Settings of [`solve_passage`].
///
/// **Step.** The recurrence is exact for the piecewise-linear Q, so on the forcing grid the
/// modal response at the grid times does not depend on the sub-step; the sub-steps only sample
/// the stress between them, and the step is judged by the fatigue damage it yields. The sinks
/// count the sampled stress with each strict peak refined to its parabolic vertex
/// ([`crate::fatigue::rainflow::vertex`]): a clipped peak errs by O(Δt²), its vertex by
/// O(Δt⁴), and the damage below converges about as Δt^3.5 (refined) against Δt² (sampled). Measured, rainflow (ASTM E1049) Miner sums Σ n S^m against 32 sub-steps per
/// 0.25 s, worst of details × passages / mean:
///
/// * `studies/luling.toml` (30 modes 0.24–3.79 Hz, 3 details), 10 sampled passages with peak
///   deck wind 26–58 m/s, m = 3 and 5 pooled (the measurement that set the default):
///
/// | sub-steps of 0.25 s (per period of 3.79 Hz) | refined peaks | sampled peaks |
/// |---|---|---|
/// | 2 (2.1)  | 0.92 % / −0.70 % | 4.4 % / −4.1 % |
/// | 3 (3.2)  | 0.19 % / −0.16 % | 2.0 % / −1.9 % |
/// | 4 (4.2)  | 0.069 % / −0.054 % | 1.1 % / −1.05 % |
/// | 6 (6.3)  | 0.023 % / −0.014 % | 0.48 % / −0.47 % |
/// | 8 (8.4)  | 0.013 % / −0.005 % | 0.28 % / −0.26 % |
///
/// * The 8-hour Holland passage of issue #5 (40 modes 0.2–3 Hz, Ū 1.3–50.5 m/s): bench
///   `dynamics`, `hurricane_8h_modal/damage_convergence`.
///
/// The default, 3 per period of the highest mode (also `min_steps_per_period`, the coarsest a
/// given `dt_s` may be), is converged to 0.2 % with 3/8 of the steps of 8 per period without
/// the refinement, which erred by 0.28 % (tests `passage_damage_converged_at_default_step`,
/// `luling_passage_damage_converged_at_default_step`). The error is a small under-estimate (a
/// storm's share of a life's damage is a few per cent, so ~0.005 % of it); a detail dominated
/// by the highest mode itself errs more (a sinusoid sampled 4 times per period has its vertex
/// within 12 %, its sampled peak 29 %).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PassageOptions {
    pub dt_s: Option<f64>,
    pub steps_per_period: f64,
    pub min_steps_per_period: f64,
    pub aero_refresh_rel: f64,
    /// Start in static equilibrium under Q(t₀) (true) or at rest.
    pub static_start: bool,
}

impl Default for PassageOptions {
    fn default() -> Self {
        Self {
            dt_s: None,
            steps_per_period: 3.0,
            min_steps_per_period: 3.0,
            aero_refresh_rel: 1e-3,
            static_start: true,
        }
    }
}

/// Exact one-step coefficients of q̈ + c q̇ + k q = Q for step Δt (k > 0).
/// Returns [Φ00, Φ01, Φ10, Φ11, Γ0q, Γ0v, Γ1q, Γ1v].
pub(crate) fn recurrence(c: f64, k: f64, dt: f64) -> [f64; 8] {
    let sigma = -0.5 * c;
    let mu2 = k - 0.25 * c * c;
    let (cs, sn) = if mu2 > 1e-14 * k {
        let mu = mu2.sqrt();
        ((mu * dt).cos(), (mu * dt).sin() / mu)
    } else if mu2 < -1e-14 * k {
        let nu = (-mu2).sqrt();
        ((nu * dt).cosh(), (nu * dt).sinh() / nu)
    } else {
        (1.0, dt)
    };
    let e = (sigma * dt).exp();
    // N = A − σI = [[c/2, 1], [−k, −c/2]]
    let phi = [
        e * (cs + sn * 0.5 * c),
        e * sn,
        e * (-k * sn),
        e * (cs - sn * 0.5 * c),
    ];
    // A⁻¹ = (1/k)[[−c, −1], [k, 0]]
    let ainv =
        |m: [f64; 4]| -> [f64; 4] { [(-c * m[0] - m[2]) / k, (-c * m[1] - m[3]) / k, m[0], m[1]] };
    let j0 = ainv([phi[0] - 1.0, phi[1], phi[2], phi[3] - 1.0]);
    let j1 = ainv([
        dt * phi[0] - j0[0],
        dt * phi[1] - j0[1],
        dt * phi[2] - j0[2],
        dt * phi[3] - j0[3],
    ]);
    // b = (0, 1): second columns.
    [
        phi[0],
        phi[1],
        phi[2],
        phi[3],
        j1[1] / dt,
        j1[3] / dt,
        j0[1] - j1[1] / dt,
        j0[3] - j1[3] / dt,
    ]
}

/// Per-mode recurrence coefficients (structure of arrays, so the step loop vectorises).
struct Coefficients {
    f00: Vec<f64>,
    f01: Vec<f64>,
    f10: Vec<f64>,
    f11: Vec<f64>,
    g0q: Vec<f64>,
    g0v: Vec<f64>,
    g1q: Vec<f64>,
    g1v: Vec<f64>,
    k_eff: Vec<f64>,
    c_ae: Vec<f64>,
    k_ae: Vec<f64>,
}

impl Coefficients {
    fn new(m: usize) -> Self {
        let z = || vec![0.0; m];
        Self {
            f00: z(),
            f01: z(),
            f10: z(),
            f11: z(),
            g0q: z(),
            g0v: z(),
            g1q: z(),
            g1v: z(),
            k_eff: z(),
            c_ae: z(),
            k_ae: z(),
        }
    }

    /// Coefficients for mean speed Ū (allocation-free).
    fn refresh(&mut self, deck: &ModalDeck, aero: &DeckAero, mean: f64, dt: f64) {
        match aero.self_excited.as_ref() {
            Some(model) if mean > 0.0 => model.diagonal_at(mean, &mut self.c_ae, &mut self.k_ae),
            _ => {
                self.c_ae.fill(0.0);
                self.k_ae.fill(0.0);
            }
        }
        for i in 0..deck.modes() {
            let c = 2.0 * deck.damping_ratio[i] * deck.omega_rad_s[i] - self.c_ae[i];
            let k = deck.omega_rad_s[i].powi(2) - self.k_ae[i];
            self.k_eff[i] = k;
            let r = recurrence(c, k, dt);
            self.f00[i] = r[0];
            self.f01[i] = r[1];
            self.f10[i] = r[2];
            self.f11[i] = r[3];
            self.g0q[i] = r[4];
            self.g0v[i] = r[5];
            self.g1q[i] = r[6];
            self.g1v[i] = r[7];
        }
    }
}

/// Integrate the wind-only response of `deck` from `t0_s` for `duration_s` under the modal
/// wind input, streaming the detail stresses into `sink`.
pub fn solve_passage<S: StressSink>(
    deck: &ModalDeck,
    aero: &DeckAero,
    wind: &ModalWind,
    t0_s: f64,
    duration_s: f64,
    options: PassageOptions,
    sink: &mut S,
) -> Result<SolveReport, DynamicsError> {
    wind.validate(deck)?;
    let source = ForceSource::TimeMajor(&wind.force);
    solve_from(deck, aero, wind, source, t0_s, duration_s, options, sink)
}

/// Rows of forcing samples kept at a time by [`ForceSource::Fluctuation`].
pub(crate) const FORCE_BLOCK_ROWS: usize = 64;

/// Where the time loop reads the generalised forces Q at the forcing samples.
pub(crate) enum ForceSource<'a> {
    /// [`ModalWind::force`], time-major `[p · modes + i]`.
    TimeMajor(&'a [f64]),
    /// Q_i(t_p) = ½ρ Ū_n(t_p)[Ū_n(t_p) s_i + X_i(t_p)] (modal_wind.rs) from the fluctuation
    /// X stored component-major (`x[i · steps + p]`, as synthesised) with Ū_n = the modal
    /// wind's mean: transposed [`FORCE_BLOCK_ROWS`] rows at a time into `block` (rows `first`
    /// ..), so the passage never holds a time-major copy of its forces.
    Fluctuation {
        x: &'a [f64],
        static_m: &'a [f64],
        half_rho: f64,
        block: Vec<f64>,
        first: usize,
    },
}

impl ForceSource<'_> {
    /// Make forcing rows r and r + 1 readable by [`Self::pair`].
    #[inline(always)]
    fn ensure(&mut self, normal_mps: &[f64], r: usize) {
        let Self::Fluctuation {
            x,
            static_m,
            half_rho,
            block,
            first,
        } = self
        else {
            return;
        };
        if r >= *first && r + 1 < *first + FORCE_BLOCK_ROWS {
            return;
        }
        let (m, steps) = (static_m.len(), normal_mps.len());
        let rows = FORCE_BLOCK_ROWS.min(steps - r);
        for (i, &si) in static_m.iter().enumerate() {
            let xi = &x[i * steps + r..i * steps + r + rows];
            for (dp, (&xv, &un)) in xi.iter().zip(&normal_mps[r..r + rows]).enumerate() {
                block[dp * m + i] = buffeting_force(*half_rho, un, si, xv);
            }
        }
        *first = r;
    }

    /// Forcing rows r and r + 1 (after [`Self::ensure`]).
    #[inline(always)]
    fn pair(&self, r: usize, m: usize) -> (&[f64], &[f64]) {
        let (rows, k) = match self {
            Self::TimeMajor(force) => (*force, r),
            Self::Fluctuation { block, first, .. } => (block.as_slice(), r - first),
        };
        (&rows[k * m..(k + 1) * m], &rows[(k + 1) * m..(k + 2) * m])
    }
}

/// [`solve_passage`] with the forces read from `source`; `wind` gives the grid and Ū.
#[allow(clippy::too_many_arguments)]
pub(crate) fn solve_from<S: StressSink>(
    deck: &ModalDeck,
    aero: &DeckAero,
    wind: &ModalWind,
    mut source: ForceSource<'_>,
    t0_s: f64,
    duration_s: f64,
    options: PassageOptions,
    sink: &mut S,
) -> Result<SolveReport, DynamicsError> {
    let started = Instant::now();
    validate_deck(deck)?;
    if aero.coupling() == Some(Coupling::Full) {
        return Err(invalid(
            "passage aeroelastic coupling",
            "full",
            "mode-by-mode (a fully coupled aeroelastic system needs the coupled solver)",
        ));
    }
    if !(duration_s > 0.0 && duration_s.is_finite() && t0_s.is_finite()) {
        return Err(invalid("duration_s", duration_s, "a finite duration > 0"));
    }
    let m = deck.modes();
    let nd = deck.details();
    let f_hi = deck.omega_rad_s.iter().copied().fold(0.0, f64::max) / (2.0 * std::f64::consts::PI);
    let target_dt = choose_dt(
        &HighestFrequency {
            frequency_hz: f_hi,
            source_name: "bridge mode".into(),
        },
        options.dt_s,
        options.steps_per_period,
        options.min_steps_per_period,
    )?;
    // An integer number of sub-steps per forcing interval (module doc).
    let dt = match options.dt_s {
        Some(dt) => dt,
        None => wind.dt_s / (wind.dt_s / target_dt * (1.0 - 1e-12)).ceil().max(1.0),
    };
    let steps = (duration_s / dt).round().max(1.0) as u64;
    let walk = GridWalk::new(wind, t0_s, dt);
    let mut co = Coefficients::new(m);
    let mut report = SolveReport {
        dt_s: dt,
        stress_max_mpa: vec![f64::NEG_INFINITY; nd],
        stress_min_mpa: vec![f64::INFINITY; nd],
        ..SolveReport::default()
    };
    let mut p_prev = vec![0.0; m];
    let (r0, s0, mean0) = wind.locate(t0_s);
    source.ensure(&wind.mean_mps, r0);
    let (a, b) = source.pair(r0, m);
    for ((p, &a), &b) in p_prev.iter_mut().zip(a).zip(b) {
        *p = a + s0 * (b - a);
    }
    aero.check(t0_s, mean0)?;
    co.refresh(deck, aero, mean0, dt);
    let u_ref = mean0;
    let mut q = vec![0.0; m];
    let v = vec![0.0; m];
    if options.static_start {
        for i in 0..m {
            q[i] = p_prev[i] / co.k_eff[i];
        }
    }
    let stress = vec![0.0; nd];
    report.setup_time = started.elapsed();
    let started = Instant::now();
    let mut state = LoopState {
        deck,
        aero,
        wind,
        options,
        t0_s,
        dt,
        steps,
        co,
        u_ref,
        mean_max_mps: wind.mean_mps.iter().copied().fold(0.0, f64::max),
        q,
        v,
        p_prev,
        stress,
        walk,
        source,
    };
    // The same loop compiled for AVX-512 or AVX where the CPU has it (wider vectors, no FMA:
    // every operation and its order are unchanged, so results are bit-identical to the
    // baseline build).
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx512f") {
            // SAFETY: the CPU supports AVX-512F (checked just above).
            unsafe { time_loop_avx512(&mut state, &mut report, sink)? };
        } else if std::arch::is_x86_feature_detected!("avx") {
            // SAFETY: the CPU supports AVX (checked just above).
            unsafe { time_loop_avx(&mut state, &mut report, sink)? };
        } else {
            time_loop(&mut state, &mut report, sink)?;
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    time_loop(&mut state, &mut report, sink)?;
    report.steps = steps;
    report.loop_time = started.elapsed();
    Ok(report)
}

/// The forcing grid walked step by step: the solve starts on grid node `row0` and every
/// forcing interval holds `fractions.len()` steps, step j of an interval at fraction j/n.
struct GridWalk {
    row0: usize,
    fractions: Vec<f64>,
}

impl GridWalk {
    /// `Some` when t₀ is a grid node and Δt divides the grid step (to 1e-9 relative).
    fn new(wind: &ModalWind, t0_s: f64, dt: f64) -> Option<Self> {
        let (k0, n) = ((t0_s - wind.t0_s) / wind.dt_s, wind.dt_s / dt);
        let on = |x: f64| x > -0.5 && (x - x.round()).abs() <= 1e-9 * x.abs().max(1.0);
        if !(on(k0) && on(n) && n.round() >= 1.0) {
            return None;
        }
        let n = n.round() as usize;
        Some(Self {
            row0: k0.round() as usize,
            fractions: (0..n).map(|j| j as f64 / n as f64).collect(),
        })
    }
}

/// Everything the time loop reads and writes.
struct LoopState<'a> {
    deck: &'a ModalDeck,
    aero: &'a DeckAero,
    wind: &'a ModalWind,
    options: PassageOptions,
    t0_s: f64,
    dt: f64,
    steps: u64,
    co: Coefficients,
    u_ref: f64,
    /// The largest Ū of the modal wind (the cap of [`look_ahead`]).
    mean_max_mps: f64,
    q: Vec<f64>,
    v: Vec<f64>,
    p_prev: Vec<f64>,
    stress: Vec<f64>,
    /// `None`: locate every step on the forcing grid (t₀ off the grid or Δt given).
    walk: Option<GridWalk>,
    source: ForceSource<'a>,
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
fn time_loop_avx512<S: StressSink>(
    st: &mut LoopState<'_>,
    report: &mut SolveReport,
    sink: &mut S,
) -> Result<(), DynamicsError> {
    time_loop(st, report, sink)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx")]
fn time_loop_avx<S: StressSink>(
    st: &mut LoopState<'_>,
    report: &mut SolveReport,
    sink: &mut S,
) -> Result<(), DynamicsError> {
    time_loop(st, report, sink)
}

/// Every detail's stress from the modal coordinates: detail d's stress modes are row d of
/// `stress_modes` (details × m).
#[inline(always)]
fn stresses(stress_modes: &[f64], q: &[f64], out: &mut [f64]) {
    let m = q.len();
    for (d, o) in out.iter_mut().enumerate() {
        *o = super::dot(&stress_modes[d * m..(d + 1) * m], q);
    }
}

/// The step loop (allocation-free): interpolate Q, advance every mode, recover stress, stream.
/// Steps are taken in runs on one forcing row ([`run_row`]): the sub-steps of one interval
/// when walking the grid, single located steps otherwise.
#[inline(always)]
fn time_loop<S: StressSink>(
    st: &mut LoopState<'_>,
    report: &mut SolveReport,
    sink: &mut S,
) -> Result<(), DynamicsError> {
    let wind = st.wind;
    let last_row = wind.steps() - 2;
    let walk = st.walk.take();
    let mut step = 0u64;
    match &walk {
        Some(w) => {
            let n = w.fractions.len();
            // Row and sub-step of the next step.
            let (mut row, mut sub) = if n == 1 { (w.row0 + 1, 0) } else { (w.row0, 1) };
            while step < st.steps {
                let left = st.steps - step;
                let (r, fracs): (usize, &[f64]) = if row > last_row {
                    // Past the end of the grid: Q held at the last sample (as `locate`).
                    (last_row, &[1.0])
                } else {
                    let k = (n - sub).min(usize::try_from(left).unwrap_or(usize::MAX));
                    (row, &w.fractions[sub..sub + k])
                };
                step += run_row_refreshing(st, report, sink, r, fracs, step)? as u64;
                sub += fracs.len();
                if sub >= n {
                    sub = 0;
                    row += 1;
                }
            }
        }
        None => {
            while step < st.steps {
                let t = st.t0_s + (step + 1) as f64 * st.dt;
                let (r, frac, _) = wind.locate(t);
                step += run_row_refreshing(st, report, sink, r, &[frac], step)? as u64;
            }
        }
    }
    st.walk = walk;
    if !st.q.iter().all(|x| x.is_finite()) {
        return Err(DynamicsError::NonFinite {
            time_s: st.t0_s + st.steps as f64 * st.dt,
            step: st.steps,
        });
    }
    Ok(())
}

/// [`run_row`] over all of `fracs`, refreshing the coefficients where Ū asks for it.
#[inline(always)]
fn run_row_refreshing<S: StressSink>(
    st: &mut LoopState<'_>,
    report: &mut SolveReport,
    sink: &mut S,
    r: usize,
    fracs: &[f64],
    step0: u64,
) -> Result<usize, DynamicsError> {
    let mut k = 0;
    loop {
        k += run_row(st, report, sink, r, &fracs[k..], step0 + k as u64)?;
        if k == fracs.len() {
            return Ok(k);
        }
        // Step k needs coefficients for its Ū: refresh, then take it.
        let (wind, frac) = (st.wind, fracs[k]);
        let (a, b) = (wind.mean_mps[r], wind.mean_mps[r + 1]);
        let mean = a + frac * (b - a);
        let t = st.t0_s + (step0 + k as u64 + 1) as f64 * st.dt;
        st.aero.check(t, mean)?;
        let u_ref = look_ahead(mean, b - a, st.options.aero_refresh_rel, st.mean_max_mps);
        st.co.refresh(st.deck, st.aero, u_ref, st.dt);
        st.u_ref = u_ref;
        report.aero_refreshes += 1;
    }
}

/// The speed at which refreshed coefficients are evaluated when Ū = `mean` is moving with
/// slope sign `trend` (module doc): ahead of Ū by δ = 0.9 rel Ū/(1 + rel), so that
/// |Ū − U_ref| = δ < rel·U_ref either way (the step is inside the new band, which then covers
/// about 1.9 rel Ū of Ū's travel instead of rel Ū), capped at the passage's largest Ū; Ū
/// itself when it is not moving or `rel` is 0.
fn look_ahead(mean: f64, trend: f64, rel: f64, cap: f64) -> f64 {
    let delta = 0.9 * rel * mean.abs() / (1.0 + rel);
    let ahead = if trend > 0.0 {
        mean + delta
    } else if trend < 0.0 {
        mean - delta
    } else {
        mean
    };
    ahead.clamp(0.0, cap.max(mean))
}

/// Take the steps `step0 + 1 ..` at fractions `fracs` of forcing row `r` (Q between samples r
/// and r + 1): interpolate Q, advance every mode, recover the stresses, stream them. Returns
/// the steps taken, fewer than `fracs.len()` when Ū has moved by `aero_refresh_rel` since the
/// coefficients were computed (the caller refreshes them and resumes).
#[inline(always)]
fn run_row<S: StressSink>(
    st: &mut LoopState<'_>,
    report: &mut SolveReport,
    sink: &mut S,
    r: usize,
    fracs: &[f64],
    step0: u64,
) -> Result<usize, DynamicsError> {
    let (deck, wind) = (st.deck, st.wind);
    st.source.ensure(&wind.mean_mps, r);
    let m = deck.modes();
    let nd = deck.details();
    let (t0_s, dt) = (st.t0_s, st.dt);
    let refresh_band = st.options.aero_refresh_rel * st.u_ref.abs().max(1.0);
    let (u_ref, self_excited) = (st.u_ref, st.aero.self_excited.is_some());
    let (mean_a, mean_b) = (wind.mean_mps[r], wind.mean_mps[r + 1]);
    let Coefficients {
        f00,
        f01,
        f10,
        f11,
        g0q,
        g0v,
        g1q,
        g1v,
        ..
    } = &st.co;
    let (f00, f01, f10, f11) = (&f00[..m], &f01[..m], &f10[..m], &f11[..m]);
    let (g0q, g0v, g1q, g1v) = (&g0q[..m], &g0v[..m], &g1q[..m], &g1v[..m]);
    let (qa, qb) = st.source.pair(r, m);
    let (qm, vm, pp) = (&mut st.q[..m], &mut st.v[..m], &mut st.p_prev[..m]);
    let stress_modes = &deck.stress_mpa[..nd * m];
    let stress = &mut st.stress[..nd];
    let (smax, smin) = (
        &mut report.stress_max_mpa[..nd],
        &mut report.stress_min_mpa[..nd],
    );
    for (j, &frac) in fracs.iter().enumerate() {
        let step = step0 + j as u64 + 1;
        let t = t0_s + step as f64 * dt;
        if self_excited && (mean_a + frac * (mean_b - mean_a) - u_ref).abs() > refresh_band {
            return Ok(j);
        }
        for i in 0..m {
            let pn = qa[i] + frac * (qb[i] - qa[i]);
            let (qi, vi) = (qm[i], vm[i]);
            qm[i] = f00[i] * qi + f01[i] * vi + g0q[i] * pp[i] + g1q[i] * pn;
            vm[i] = f10[i] * qi + f11[i] * vi + g0v[i] * pp[i] + g1v[i] * pn;
            pp[i] = pn;
        }
        stresses(stress_modes, qm, stress);
        for d in 0..nd {
            smax[d] = smax[d].max(stress[d]);
            smin[d] = smin[d].min(stress[d]);
        }
        if step.is_multiple_of(4096) && !qm.iter().all(|x| x.is_finite()) {
            return Err(DynamicsError::NonFinite { time_s: t, step });
        }
        sink.push(t, stress);
    }
    Ok(fracs.len())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Free vibration and a step load of one damped SDOF (Chopra 2012, eqs. 2.2.4, 4.3.3):
    /// the recurrence is exact, so 1e-12 after 1000 steps of ωΔt = 0.5 is round-off.
    #[test]
    fn recurrence_exact_for_free_and_step_response() {
        let (w, z) = (3.0f64, 0.05f64);
        let (c, k) = (2.0 * z * w, w * w);
        let dt = 0.5 / w;
        let r = recurrence(c, k, dt);
        let wd = w * (1.0 - z * z).sqrt();
        let (mut q, mut v) = (1.0, 0.0);
        for n in 1..=1000 {
            let (a, b) = (q, v);
            q = r[0] * a + r[1] * b;
            v = r[2] * a + r[3] * b;
            let t = n as f64 * dt;
            let exact =
                (-z * w * t).exp() * ((wd * t).cos() + z / (1.0 - z * z).sqrt() * (wd * t).sin());
            assert!((q - exact).abs() < 1e-12, "n {n}");
        }
        // Unit step from rest: q = (1/k)[1 − e^{−ζωt}(cos ω_D t + ζ/√(1−ζ²) sin ω_D t)].
        let (mut q, mut v) = (0.0, 0.0);
        for n in 1..=400 {
            let (a, b) = (q, v);
            q = r[0] * a + r[1] * b + r[4] + r[6];
            v = r[2] * a + r[3] * b + r[5] + r[7];
            let t = n as f64 * dt;
            let exact = (1.0
                - (-z * w * t).exp()
                    * ((wd * t).cos() + z / (1.0 - z * z).sqrt() * (wd * t).sin()))
                / k;
            assert!((q - exact).abs() < 1e-12, "n {n}");
        }
        // Overdamped branch: the ramp Q = t has the particular solution (t − c/k)/k.
        let (c, k) = (5.0, 1.0);
        let r = recurrence(c, k, 0.1);
        let (mut q, mut v) = (-c / (k * k), 1.0 / k);
        for n in 1..=100 {
            let t0 = (n - 1) as f64 * 0.1;
            let (a, b) = (q, v);
            q = r[0] * a + r[1] * b + r[4] * t0 + r[6] * (t0 + 0.1);
            v = r[2] * a + r[3] * b + r[5] * t0 + r[7] * (t0 + 0.1);
            let t = n as f64 * 0.1;
            assert!((q - (t - c / k) / k).abs() < 1e-11);
        }
    }

    /// A synthetic 6-mode passage under random modal forces on a 0.05 s grid, for the loop
    /// checks below: the loop state at Δt = 0.01 s (5 sub-steps per interval), walking the
    /// grid or locating every step.
    fn synthetic_loop_case() -> (ModalDeck, DeckAero, ModalWind) {
        use crate::aero::{Coupling, FlutterDerivatives, SectionCoefficients, WindSide};
        use crate::dynamics::oracle::synthetic_cable_stayed_deck;
        let deck = synthetic_cable_stayed_deck(6);
        let s = SectionCoefficients::flat_plate(23.0);
        let aero = DeckAero::new(
            &deck,
            s,
            WindSide::TowardPositiveY,
            Some((FlutterDerivatives::QuasiSteady(s), Coupling::ModeByMode)),
            100.0,
        )
        .unwrap();
        let n = 400;
        let force: Vec<f64> = (0..n * 6)
            .map(|k| ((k * 7919) % 1000) as f64 / 1000.0 - 0.5)
            .collect();
        let wind = ModalWind {
            t0_s: 0.0,
            dt_s: 0.05,
            modes: 6,
            mean_mps: (0..n).map(|k| 10.0 + 0.05 * k as f64).collect(),
            force,
        };
        (deck, aero, wind)
    }

    fn loop_state<'a>(
        deck: &'a ModalDeck,
        aero: &'a DeckAero,
        wind: &'a ModalWind,
        walk: bool,
    ) -> (LoopState<'a>, SolveReport) {
        let mut co = Coefficients::new(6);
        co.refresh(deck, aero, 10.0, 0.01);
        let state = LoopState {
            deck,
            aero,
            wind,
            options: PassageOptions::default(),
            t0_s: 0.0,
            dt: 0.01,
            // Past the end of the grid (399 intervals = 1995 steps): the clamped end is run too.
            steps: 2000,
            co,
            u_ref: 10.0,
            mean_max_mps: 10.0,
            q: vec![0.0; 6],
            v: vec![0.0; 6],
            p_prev: vec![0.0; 6],
            stress: vec![0.0; 3],
            walk: if walk {
                GridWalk::new(wind, 0.0, 0.01)
            } else {
                None
            },
            source: ForceSource::TimeMajor(&wind.force),
        };
        let report = SolveReport {
            stress_max_mpa: vec![f64::NEG_INFINITY; 3],
            stress_min_mpa: vec![f64::INFINITY; 3],
            ..SolveReport::default()
        };
        (state, report)
    }

    /// The AVX and AVX-512 builds of the loop give bit-identical stress histories and extremes
    /// to the baseline build (no FMA, same operation order), walking the grid and locating.
    #[cfg(target_arch = "x86_64")]
    #[test]
    fn avx_loop_bit_identical() {
        use crate::dynamics::sink::StressRecorder;
        let (deck, aero, wind) = synthetic_loop_case();
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        for walk in [true, false] {
            let (mut a, mut ra) = loop_state(&deck, &aero, &wind, walk);
            assert_eq!(a.walk.is_some(), walk);
            let mut sa = StressRecorder::default();
            time_loop(&mut a, &mut ra, &mut sa).unwrap();
            assert!(ra.aero_refreshes > 10);
            assert_eq!(sa.stress_mpa.len(), 3 * 2000);
            let mut variants = 0;
            for isa in ["avx", "avx512f"] {
                let (mut b, mut rb) = loop_state(&deck, &aero, &wind, walk);
                let mut sb = StressRecorder::default();
                match isa {
                    // SAFETY: the feature is checked on each branch.
                    "avx" if std::arch::is_x86_feature_detected!("avx") => unsafe {
                        time_loop_avx(&mut b, &mut rb, &mut sb).unwrap()
                    },
                    "avx512f" if std::arch::is_x86_feature_detected!("avx512f") => unsafe {
                        time_loop_avx512(&mut b, &mut rb, &mut sb).unwrap()
                    },
                    _ => continue,
                }
                variants += 1;
                assert_eq!(bits(&sa.stress_mpa), bits(&sb.stress_mpa), "{isa}");
                assert_eq!(bits(&ra.stress_max_mpa), bits(&rb.stress_max_mpa));
                assert_eq!(bits(&ra.stress_min_mpa), bits(&rb.stress_min_mpa));
                assert_eq!(ra.aero_refreshes, rb.aero_refreshes);
            }
            // A CPU without AVX cannot compare anything: fail rather than pass vacuously.
            assert!(
                variants >= 1,
                "walk {walk}: no vector build ran on this CPU"
            );
            eprintln!("walk {walk}: {variants} vector builds compared");
        }
    }

    /// The forces formed from a component-major fluctuation block by block
    /// ([`ForceSource::Fluctuation`], the modal passage's path) are the time-major forces of
    /// the same formula: bit-identical stress histories walking the grid and locating steps
    /// (Δt = 0.007 s, incommensurate with the 0.05 s grid), across block boundaries.
    #[test]
    fn blocked_forces_match_time_major() {
        use crate::dynamics::sink::StressRecorder;
        let (deck, aero, mut wind) = synthetic_loop_case();
        let (m, steps) = (6, wind.steps());
        let x: Vec<f64> = (0..m * steps)
            .map(|k| ((k * 6151) % 997) as f64 / 997.0 - 0.5)
            .collect();
        let static_m: Vec<f64> = (0..m).map(|i| 0.01 * (i as f64 - 2.5)).collect();
        let half_rho = 0.5 * 1.225;
        for p in 0..steps {
            let un = wind.mean_mps[p];
            for i in 0..m {
                wind.force[p * m + i] =
                    buffeting_force(half_rho, un, static_m[i], x[i * steps + p]);
            }
        }
        for dt_s in [None, Some(0.007)] {
            let options = PassageOptions {
                dt_s,
                min_steps_per_period: 1.0,
                ..PassageOptions::default()
            };
            let run = |source| {
                let mut rec = StressRecorder::default();
                let r =
                    solve_from(&deck, &aero, &wind, source, 0.0, 19.0, options, &mut rec).unwrap();
                (rec, r)
            };
            let (a, ra) = run(ForceSource::TimeMajor(&wind.force));
            let (b, rb) = run(ForceSource::Fluctuation {
                x: &x,
                static_m: &static_m,
                half_rho,
                block: vec![0.0; FORCE_BLOCK_ROWS * m],
                first: usize::MAX,
            });
            assert!(ra.steps > 2 * FORCE_BLOCK_ROWS as u64, "{dt_s:?}");
            let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&a.stress_mpa), bits(&b.stress_mpa), "{dt_s:?}");
            assert_eq!(ra.aero_refreshes, rb.aero_refreshes);
        }
    }

    /// Walking the grid (fractions j/5 tabulated) is the located interpolation up to the
    /// round-off of the fraction (t/Δt_Q − ⌊t/Δt_Q⌋ against j/5, a few ulp): the histories
    /// agree to 1e-9 of their range, and the stress recovery equals the plain dot products.
    #[test]
    fn grid_walk_matches_located_steps() {
        use crate::dynamics::sink::StressRecorder;
        let (deck, aero, wind) = synthetic_loop_case();
        let run = |walk| {
            let (mut st, mut r) = loop_state(&deck, &aero, &wind, walk);
            let mut rec = StressRecorder::default();
            time_loop(&mut st, &mut r, &mut rec).unwrap();
            (rec, st.q)
        };
        let ((a, qa), (b, _)) = (run(true), run(false));
        let range = a.stress_mpa.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        assert!(range > 0.0);
        assert_eq!(a.time_s, b.time_s);
        let worst = a
            .stress_mpa
            .iter()
            .zip(&b.stress_mpa)
            .fold(0.0_f64, |m, (x, y)| m.max((x - y).abs()));
        assert!(worst < 1e-9 * range, "{worst} vs range {range}");
        // The last step's stresses are the dot products of the final modal coordinates.
        for d in 0..3 {
            let direct = crate::dynamics::dot(deck.stress_modes(d), &qa);
            let got = a.stress_mpa[3 * 1999 + d];
            assert!(
                (got - direct).abs() <= 1e-12 * direct.abs().max(range),
                "{d}"
            );
        }
        // Δt dividing the grid and t₀ on it: walked; otherwise located.
        assert!(GridWalk::new(&wind, 0.0, 0.01).is_some());
        assert!(GridWalk::new(&wind, 0.15, 0.05 / 3.0).is_some());
        assert!(GridWalk::new(&wind, 0.01, 0.01).is_none());
        assert!(GridWalk::new(&wind, 0.0, 0.03).is_none());
    }

    /// The default step divides the forcing grid step with at least the requested steps per
    /// period: 3 Hz at 20 per period on a 0.25 s grid is 15 sub-steps (Δt = 1/60 s), at 10 per
    /// period ⌈7.5⌉ = 8 (Δt = 1/32 s).
    #[test]
    fn default_step_divides_the_forcing_grid() {
        let (deck, aero, _) = synthetic_loop_case();
        let f_hi = deck.omega_rad_s.iter().copied().fold(0.0, f64::max) / std::f64::consts::TAU;
        assert!((f_hi - 3.0).abs() < 1e-9);
        let wind = ModalWind {
            t0_s: 0.0,
            dt_s: 0.25,
            modes: 6,
            mean_mps: vec![10.0; 41],
            force: vec![0.0; 41 * 6],
        };
        for (spp, sub) in [(20.0, 15.0), (10.0, 8.0), (8.0, 6.0), (12.0, 9.0)] {
            let options = PassageOptions {
                steps_per_period: spp,
                ..PassageOptions::default()
            };
            let mut sink = crate::dynamics::sink::NoSink;
            let r = solve_passage(&deck, &aero, &wind, 0.0, 10.0, options, &mut sink).unwrap();
            assert_eq!(r.dt_s, 0.25 / sub, "{spp}");
            assert_eq!(r.steps, (40.0 * sub) as u64);
        }
    }
}
