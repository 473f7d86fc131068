//! Generalised buffeting forces of a hurricane passage synthesised directly in modal
//! coordinates (issues #3, #5, #6): the n_modes-dimensional process Q(t) = Φᵀ F(t) instead of
//! the 2 × n_nodes point turbulence it comes from.
//!
//! **Forces** (METHOD.md §4; Simiu & Scanlan 1996 eq. 6.3.14, quasi-steady, χ = 1; the
//! admittance, when the study has one, scales the spectra below), exactly
//! those of the nodal reference path ([`super::NodalWind`] → [`super::ModalWind::from_nodal`]) with
//! the mean normal to the deck Ū_n(t) uniform along it:
//!
//! ```text
//! Q_i(t) = ½ρ Ū_n(t) [Ū_n(t) s_i + X_i(t)],    X_i(t) = Σ_j (a_ij u_j(t) + b_ij w_j(t))
//! s_i  = Σ_j L_j (C_D D p_ij + C_L B w_ij + C_M B² α_ij)                       (static, m/√kg)
//! a_ij = 2 L_j (C_D D p_ij + C_L B w_ij + C_M B² α_ij)                         (u → X_i)
//! b_ij = L_j (C_D′ D p_ij + (C_L′ + C_D D/B) B w_ij + C_M′ B² α_ij)            (w → X_i)
//! ```
//!
//! with the trapezoidal tributary lengths L_j and the mode shapes p, w, α in wind axes of
//! [`crate::aero::Projection`]. Conventions (as in `stormlife wind`): the turbulence spectra
//! follow the deck-height mean Ū(t) (`Passage::mean_speed_mps`); the force amplitude follows
//! the component normal to the axis, Ū_n(t) = Ū|sin(θ − A)| (`normal_speed_mps`), and u is
//! applied as the normal-plane along-wind fluctuation without a cos β reduction (*assumed*;
//! the lateral component v that a skew wind also projects onto the normal is not modelled).
//!
//! **Cross-spectral matrix** of X, one-sided per Hz, u and w independent (fields/stationary.rs):
//!
//! ```text
//! S_X(n; U) = S_u(n; U) A R_u(n/U) Aᵀ + S_w(n; U) B R_w(n/U) Bᵀ,   R_jk = exp(−C n |x_j − x_k|/U)
//! ```
//!
//! evaluated in O(n_modes² n_nodes) per frequency with the closed-form Markov factor of the
//! Davenport matrix, R = L Lᵀ (fields/stationary.rs): (A L)_{:,m} = c_m Σ_{j≥m} a_j Π ρ is a
//! backward recursion, then S = (A L)(A L)ᵀ.
//!
//! **Scaling** (the cheap factor tables). Kaimal/Panofsky with u* ∝ U and von Kármán with fixed
//! length scales both have S_c(n; U) = U Ψ_c(n/U) (Taylor's frozen turbulence), and the
//! coherence depends on n/U only, so S_X(n; U) = U Ψ_X(n/U) with Ψ_X(x) = S_X(x; 1 m/s). One
//! table of the Cholesky factor Ĥ(x), Ĥ Ĥᵀ = Ψ_X(x), over the reduced frequency x = n/U (cycles
//! per metre, log-spaced, linear in ln x) gives the factor at any speed, H(n; U) = √U Ĥ(n/U),
//! by lookup: no factorisation per speed node.
//!
//! **Evolutionary synthesis** (fields/evolutionary.rs, Deodatis 1996 with a time-varying factor):
//! the factor tables at speed nodes U_κ (geometric, ratio r, anchored at u_max) are synthesised
//! with **shared phases** ([`Synthesizer::accumulate`]) and blended with weights w_κ(Ū(t)):
//!
//! ```text
//! X(t) = Σ_κ w_κ(Ū(t)) X_κ(t)  ⇔  an evolutionary process with factor H̃(n; U) = Σ_κ w_κ(U) H(n; U_κ)
//! w_κ(U) = (U/U_κ)^q N_κ(U)
//! ```
//!
//! i.e. the interpolant N_κ of the normalised factor U^{−q}H(n; U) times U^q. At fixed n,
//! H ∝ U^p with p from −½ (antisymmetric modes at low n/U) through ½ (full coherence) to
//! 11/6 (inertial range, S ∝ U^{11/3} after spatial averaging, S_X ∝ U·(n/U)^{−8/3}); q =
//! [`NORMALISATION_EXPONENT`] centres that range, which is what makes few nodes enough.
//! [`SpeedModel::PassageNodes`] (default): the nodes are placed per passage, the fewest
//! Chebyshev nodes in ln U over the passage's own [U_lo, U_hi] whose a-priori Lagrange
//! remainder bound meets a tolerance ([`passage_node_count`]; 1e-3 in H by default, so 2–3
//! syntheses for the common distant storms whose 8 hours span a speed ratio below 1.5,
//! against 4 on the fixed grid); the factor at each node comes from the reduced-frequency
//! table (test `passage_nodes_interpolation_error_bound`: S̃_X within 0.3 % of the target from
//! a constant speed to the full factor 10). On the fixed grid of
//! [`SpeedModel::Evolutionary`], [`SpeedInterpolation::Lagrange`]: the Lagrange polynomial in ln U through the
//! nodes bracketing the passage's speed range (at least [`LAGRANGE_MIN_NODES`]). Measured
//! (test `lagrange_interpolation_error_bound`, 12 modes, 5–50 m/s, 1 mHz–1.9 Hz): with the
//! default r = 1.5 (≤ 8 syntheses over the full factor 10) the realised S̃_X is within 0.5 % of
//! the target on the diagonal and per √(S_jj S_kk) off it (a 0.2 % floor is the table and
//! synthesiser lookup); r = 2 (≤ 5 syntheses) errs by up to 4.3 %, at the ends of the range;
//! hats (EvolutionaryWind's r = 1.25, up to 15 syntheses) by 1.7 %. [`SpeedInterpolation::Linear`]: hat
//! functions in ln U (the EvolutionaryWind construction; error ≈ (p − q)²(ln r)²/8 in H).
//! Below the lowest node used, U_lo = max(min Ū, [`FLOOR_FRACTION`]·max Ū, lowest grid node),
//! H̃(n; U) = (U/U_lo) H̃(n; U_lo): the variance keeps the U² scaling of the target and the
//! spectral shape is that of U_lo (as in fields/evolutionary.rs). [`SpeedModel::UniformlyModulated`]:
//! one stationary synthesis at U_ref scaled by a(t) = Ū(t)/U_ref (METHOD.md §5, the fast special
//! case; evolutionary CSM a(t)² S_X(n; U_ref) in closed form).
//!
//! **Aerodynamic admittance** ([`ForcingSettings::admittance`]; `[aero] admittance`): each
//! component's spectrum in S_X is scaled by |χ(n; U)|², k = πnB/U with B the deck width
//! ([`Admittance::squared`]: Sears 1941, the thin-aerofoil Sears function; Liepmann 1952,
//! |χ|² = 1/(1 + 2πk); quasi-steady: 1), one χ, of the lift, for all three forces (*assumed*;
//! Davenport 1962 practice), exactly as the stationary path's admitted spectra
//! (fields/stationary.rs `AdmittedSpectra`) do at the nodes. As k depends on n/U only, the
//! admitted Ψ_X(x) = |χ(πBx)|² Ψ_X(x) keeps the scaling S_X(n; U) = U Ψ_X(n/U), so the
//! admittance goes into the reduced-frequency table once and every speed node's factor is
//! |χ(n; U_κ)| H(n; U_κ): the synthesised process is the evolutionary process with factor
//! Σ_κ w_κ(Ū(t)) |χ(n; U_κ)| H(n; U_κ), i.e. the target |χ(n; Ū(t))|² S_X(n; Ū(t)) up to the
//! speed interpolation (METHOD.md §5), whose error is bounded as below with the wider slope
//! range: |χ|'s log-slope in U at fixed n, −∂ln|χ|/∂ln k, lies in [0, ½] (|S(k)|² falls
//! monotonically from 1 to 1/(2πk), log-slope in [−1, 0]; Liepmann's likewise), so p ∈
//! [−½, 7/3] and the admitted forcing uses q = 11/12 and a = 17/12 ([`SlopeRange`]).
//!
//! Units: SI; Q in N/√kg (mass-normalised modes, the right-hand side of q̈ + … = Q); X in
//! m³/(s·√kg); all PSDs one-sided per Hz.

use super::passage::{FORCE_BLOCK_ROWS, ForceSource, PassageOptions, solve_from};
use super::sink::StressSink;
use super::wind::{DeckAero, ModalWind};
use super::{DynamicsError, SolveReport, invalid, validate_deck};
use crate::aero::Admittance;
use crate::fields::FieldError;
use crate::fields::csd::{
    CrossSpectralMatrix, SpectralFactor, SynthesisGrid, SynthesisWorkspace, Synthesizer,
    cholesky_semidefinite,
};
pub use crate::fields::evolutionary::FLOOR_FRACTION;
use crate::fields::hurricane::Passage;
use crate::fields::spectra::{Component, Turbulence};
use crate::structure::ModalDeck;
use rand::Rng;

/// q in w_κ(U) = (U/U_κ)^q N_κ(U): the centre of the range of log-slopes p = ∂ln H/∂ln U,
/// [−½, 11/6] (module doc), so that the interpolated function U^{p−q} has |p − q| ≤ 7/6.
pub const NORMALISATION_EXPONENT: f64 = 2.0 / 3.0;

/// The log-slopes p = ∂ln H/∂ln U at fixed n the speed interpolation must follow: their
/// centre q ([`NORMALISATION_EXPONENT`] for quasi-steady forces) and half-width a (the `a` of
/// [`passage_node_count_with`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SlopeRange {
    pub exponent: f64,
    pub half_width: f64,
}

impl SlopeRange {
    /// Quasi-steady forces: p ∈ [−½, 11/6] (module doc), q = 2/3, a = 7/6.
    pub const QUASI_STEADY: Self = Self {
        exponent: NORMALISATION_EXPONENT,
        half_width: 7.0 / 6.0,
    };
    /// With an admittance: |χ(πnB/U)| adds a log-slope in [0, ½] (module doc; Sears 1941,
    /// Liepmann 1952), p ∈ [−½, 7/3], q = 11/12, a = 17/12.
    pub const ADMITTED: Self = Self {
        exponent: 11.0 / 12.0,
        half_width: 17.0 / 12.0,
    };

    pub fn of(admittance: Admittance) -> Self {
        match admittance {
            Admittance::QuasiSteady => Self::QUASI_STEADY,
            Admittance::Sears | Admittance::Liepmann => Self::ADMITTED,
        }
    }
}

/// Lagrange interpolation uses at least this many speed nodes (a cubic in ln U).
pub const LAGRANGE_MIN_NODES: usize = 4;

/// ... and at most this many: the node ratio must be ≥ [`LAGRANGE_MIN_RATIO`] so that a
/// passage spanning the full factor 1/[`FLOOR_FRACTION`] = 10 needs ≤ 9 nodes (no high-degree
/// polynomial, no Runge oscillation).
pub const LAGRANGE_MAX_NODES: usize = 10;

/// Default speed-node ratio r of [`ForcingSettings::new`]: S̃_X within 0.5 % of the target
/// with Lagrange blending (module doc).
pub const DEFAULT_NODE_RATIO: f64 = 1.5;

/// The smallest node ratio allowed with [`SpeedInterpolation::Lagrange`].
pub const LAGRANGE_MIN_RATIO: f64 = 1.4;

/// Default reduced-frequency table density (nodes per decade of n/U). Twice the synthesiser's
/// default: the synthesiser interpolates the table's values once more.
pub const DEFAULT_TABLE_NODES_PER_DECADE: usize = 80;

/// How the factor follows the mean speed between speed nodes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SpeedInterpolation {
    /// Lagrange polynomial in ln U through the nodes that bracket the passage (≥ 4).
    Lagrange,
    /// Hat functions in ln U between neighbouring nodes (piecewise linear).
    Linear,
}

/// The non-stationary model of the fluctuations.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SpeedModel {
    /// S(n, t) = S(n; Ū(t)): speed nodes U_κ = u_max / r^κ down to `lowest_node_mps`.
    Evolutionary {
        interpolation: SpeedInterpolation,
        node_ratio: f64,
        lowest_node_mps: f64,
    },
    /// S(n, t) = S(n; Ū(t)) through speed nodes placed per passage (the default of
    /// [`ForcingSettings::new`]): Lagrange in ln U through the fewest Chebyshev nodes over the
    /// passage's own [U_lo, U_hi] whose a-priori bound ([`passage_node_count`]) on the relative
    /// interpolation error of the factor is within `tolerance`, U_lo ≥ `lowest_node_mps`.
    PassageNodes {
        tolerance: f64,
        lowest_node_mps: f64,
    },
    /// a(t) X_ref(t), a = Ū(t)/U_ref, X_ref stationary at `reference_mps`.
    UniformlyModulated { reference_mps: f64 },
}

/// Default `tolerance` of [`SpeedModel::PassageNodes`]: 0.1 % in H (0.2 % in S), below the
/// 0.2 % floor of the factor tables themselves (module doc).
pub const DEFAULT_PASSAGE_NODE_TOLERANCE: f64 = 1e-3;

/// The number of Chebyshev nodes in y = ln U that [`SpeedModel::PassageNodes`] uses over a
/// span L = ln(U_hi/U_lo): the smallest K ≤ [`LAGRANGE_MAX_NODES`] with
///
/// ```text
/// 2 (L/4)^K / K! · a^K e^{aL} ≤ tolerance,   a = 7/6
/// ```
///
/// the Lagrange remainder |g^{(K)}| max|ω_K| / K! with the Chebyshev node polynomial's
/// max|ω_K| = 2 (L/4)^K (Rivlin 1990, "Chebyshev polynomials", §1.2) and g = U^{−q}H, whose
/// log-slope p − q is at most a = 7/6 in magnitude (module doc), so |g^{(K)}| ≤ a^K e^{aL} g
/// over the span. At the default 1e-3: 1 node for a constant speed, 2 up to U_hi/U_lo = 1.107,
/// 3 up to 1.52, 4 up to 2.41, 5 up to 4.0, 6 up to 7.2, 7 over the full factor 10.
pub fn passage_node_count(span_ln: f64, tolerance: f64) -> usize {
    passage_node_count_with(span_ln, tolerance, SlopeRange::QUASI_STEADY.half_width)
}

/// [`passage_node_count`] for log-slopes p − q within ±`a` ([`SlopeRange::half_width`]; 7/6
/// for quasi-steady forces, 17/12 with an admittance).
pub fn passage_node_count_with(span_ln: f64, tolerance: f64, a: f64) -> usize {
    let growth = (a * span_ln).exp();
    let mut term = 2.0 * growth; // K = 0: 2 (L/4)^0 / 0! a^0 e^{aL}
    for k in 1..=LAGRANGE_MAX_NODES {
        term *= span_ln / 4.0 * a / k as f64;
        if term <= tolerance {
            return k;
        }
    }
    LAGRANGE_MAX_NODES
}

/// Grid and model of a [`HurricaneForcing`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ForcingSettings {
    /// The passage grid: step (= `Passage::dt_s`), samples (= `Passage::len()`), cut-off.
    pub grid: SynthesisGrid,
    /// Factor-table density of the synthesiser (nodes per decade of frequency).
    pub nodes_per_decade: usize,
    /// Density of the reduced-frequency table (nodes per decade of n/U).
    pub table_nodes_per_decade: usize,
    pub speed: SpeedModel,
    /// The aerodynamic admittance of the buffeting forces (module doc; default quasi-steady).
    pub admittance: Admittance,
}

impl ForcingSettings {
    /// Defaults on `grid`: speed nodes placed per passage ([`SpeedModel::PassageNodes`],
    /// tolerance [`DEFAULT_PASSAGE_NODE_TOLERANCE`], down to 2 m/s), the synthesiser's 40
    /// nodes per decade (fields/csd.rs), 80 per decade in n/U.
    pub fn new(grid: SynthesisGrid) -> Self {
        Self {
            grid,
            nodes_per_decade: crate::fields::csd::DEFAULT_NODES_PER_DECADE,
            table_nodes_per_decade: DEFAULT_TABLE_NODES_PER_DECADE,
            speed: SpeedModel::PassageNodes {
                tolerance: DEFAULT_PASSAGE_NODE_TOLERANCE,
                lowest_node_mps: 2.0,
            },
            admittance: Admittance::QuasiSteady,
        }
    }
}

/// The deck's buffeting model reduced to modal influence vectors: what S_X(n; U) needs.
#[derive(Debug, Clone)]
pub struct ModalBuffeting {
    modes: usize,
    nodes: usize,
    x_m: Vec<f64>,
    turbulence: Turbulence,
    /// Mode-major `[mode * nodes + node]`: a_ij (u) and b_ij (w), m²/√kg.
    a_u: Vec<f64>,
    b_w: Vec<f64>,
    /// s_i (m/√kg): the static modal force is ½ρŪ_n² s_i.
    static_m: Vec<f64>,
    rho_kg_m3: f64,
    /// |χ(n; U)|² scales each component's spectrum (module doc), at deck width B (m).
    admittance: Admittance,
    width_m: f64,
}

/// Scratch of [`ModalBuffeting::csd_into`].
#[derive(Debug, Clone, Default)]
pub struct CsdScratch {
    rho: Vec<f64>,
    c: Vec<f64>,
    g: Vec<f64>,
}

impl ModalBuffeting {
    /// Influence vectors from the deck's projection and section coefficients (the same
    /// quantities [`crate::aero::buffeting::buffeting_forces`] and
    /// [`crate::aero::Projection::add_node`] combine at every node).
    pub fn new(
        deck: &ModalDeck,
        aero: &DeckAero,
        turbulence: Turbulence,
    ) -> Result<Self, DynamicsError> {
        validate_deck(deck)?;
        validate_turbulence(&turbulence)?;
        let (m, n) = (deck.modes(), deck.nodes());
        let p = &aero.projection;
        if p.modes != m || p.nodes != n {
            return Err(invalid(
                "aero projection",
                format!("{} modes × {} nodes", p.modes, p.nodes),
                "the deck's modes and nodes (build DeckAero on this deck)",
            ));
        }
        let c = &aero.section;
        let (b, d) = (c.width_m, c.depth_m);
        let mut a_u = vec![0.0; m * n];
        let mut b_w = vec![0.0; m * n];
        let mut static_m = vec![0.0; m];
        for j in 0..n {
            for i in 0..m {
                let k = j * m + i;
                let (pa, ph, pt) = (p.along[k], p.heave[k], p.pitch[k]);
                let st = c.drag * d * pa + c.lift * b * ph + c.moment * b * b * pt;
                static_m[i] += st;
                a_u[i * n + j] = 2.0 * st;
                b_w[i * n + j] = c.drag_slope * d * pa
                    + (c.lift_slope + c.drag * d / b) * b * ph
                    + c.moment_slope * b * b * pt;
            }
        }
        Ok(Self {
            modes: m,
            nodes: n,
            x_m: deck.x_m.clone(),
            turbulence,
            a_u,
            b_w,
            static_m,
            rho_kg_m3: aero.rho_kg_m3,
            admittance: Admittance::QuasiSteady,
            width_m: deck.width_m,
        })
    }

    /// The same model with the aerodynamic admittance `admittance` at the deck width B
    /// (module doc): S_X(n; U) with each spectrum scaled by |χ(πnB/U)|².
    pub fn with_admittance(mut self, admittance: Admittance) -> Result<Self, DynamicsError> {
        if admittance != Admittance::QuasiSteady
            && !(self.width_m.is_finite() && self.width_m > 0.0)
        {
            return Err(invalid(
                "deck width of the admittance (m)",
                self.width_m,
                "a finite width > 0",
            ));
        }
        self.admittance = admittance;
        Ok(self)
    }

    pub fn admittance(&self) -> Admittance {
        self.admittance
    }

    pub fn modes(&self) -> usize {
        self.modes
    }

    pub fn turbulence(&self) -> &Turbulence {
        &self.turbulence
    }

    /// s_i (m/√kg), the static modal force per unit ½ρŪ_n².
    pub fn static_shape(&self) -> &[f64] {
        &self.static_m
    }

    /// Air density ρ (kg/m³) of the forces.
    pub fn rho_kg_m3(&self) -> f64 {
        self.rho_kg_m3
    }

    pub fn scratch(&self) -> CsdScratch {
        CsdScratch {
            rho: vec![0.0; self.nodes],
            c: vec![0.0; self.nodes],
            g: vec![0.0; self.modes * self.nodes],
        }
    }

    /// S_X(n; U), one-sided per Hz, column-major n_modes² into `s` (both triangles), at
    /// `frequency_hz` ≥ 0 and mean speed `speed_mps` > 0 (module doc).
    pub fn csd_into(
        &self,
        frequency_hz: f64,
        speed_mps: f64,
        scratch: &mut CsdScratch,
        s: &mut [f64],
    ) {
        let (m, n) = (self.modes, self.nodes);
        s[..m * m].iter_mut().for_each(|v| *v = 0.0);
        if speed_mps <= 0.0 {
            return;
        }
        let CsdScratch { rho, c, g } = scratch;
        for (component, infl) in [(Component::U, &self.a_u), (Component::W, &self.b_w)] {
            let mut psd = self.turbulence.psd(component, frequency_hz, speed_mps);
            if self.admittance != Admittance::QuasiSteady {
                psd *= self
                    .admittance
                    .squared(frequency_hz, speed_mps, self.width_m);
            }
            if psd <= 0.0 {
                continue;
            }
            // Markov factor of the Davenport matrix (fields/stationary.rs): ρ_j between nodes
            // j − 1 and j, L_jm = c_m Π_{i=m+1..j} ρ_i with c_0 = 1, c_m = √(1 − ρ_m²).
            let decay = self.turbulence.decay(component) * frequency_hz / speed_mps;
            rho[0] = 0.0;
            c[0] = 1.0;
            for j in 1..n {
                let r = (-decay * (self.x_m[j] - self.x_m[j - 1])).exp();
                rho[j] = r;
                c[j] = (1.0 - r * r).max(0.0).sqrt();
            }
            // G = A L by the backward recursion σ_j = a_j + ρ_{j+1} σ_{j+1}, G_j = c_j σ_j.
            for i in 0..m {
                let (a, gi) = (&infl[i * n..(i + 1) * n], &mut g[i * n..(i + 1) * n]);
                let mut acc = 0.0;
                for j in (0..n).rev() {
                    acc = if j + 1 < n {
                        a[j] + rho[j + 1] * acc
                    } else {
                        a[j]
                    };
                    gi[j] = c[j] * acc;
                }
            }
            // S += psd · G Gᵀ (lower triangle, mirrored below).
            for i in 0..m {
                for k in 0..=i {
                    let v = psd * super::dot(&g[i * n..(i + 1) * n], &g[k * n..(k + 1) * n]);
                    s[k * m + i] += v;
                }
            }
        }
        for i in 0..m {
            for k in 0..i {
                s[i * m + k] = s[k * m + i];
            }
        }
    }
}

fn validate_turbulence(t: &Turbulence) -> Result<(), DynamicsError> {
    let ok = |v: f64| v.is_finite() && v > 0.0;
    if !(ok(t.z_m) && ok(t.z0_m) && t.z_m > 10.0 * t.z0_m) {
        return Err(invalid(
            "turbulence height z_m / roughness z0_m",
            format!("{} / {}", t.z_m, t.z0_m),
            "finite, > 0, z > 10 z0 (log law)",
        ));
    }
    if !(ok(t.decay_u) && ok(t.decay_w)) {
        return Err(invalid(
            "Davenport decays C_u / C_w",
            format!("{} / {}", t.decay_u, t.decay_w),
            "finite numbers > 0",
        ));
    }
    if let crate::fields::spectra::SpectrumModel::VonKarman {
        length_u_m,
        length_w_m,
    } = t.model
        && !(ok(length_u_m) && ok(length_w_m))
    {
        return Err(invalid(
            "von Kármán length scales (m)",
            format!("{length_u_m} / {length_w_m}"),
            "finite lengths > 0",
        ));
    }
    Ok(())
}

/// Q_i = ½ρ Ū_n (Ū_n s_i + X_i), the generalised quasi-steady force of mode i (module doc;
/// Simiu & Scanlan 1996 eq. 6.3.14), from `half_rho` = ½ρ, Ū_n, s_i and X_i.
#[inline(always)]
pub(crate) fn buffeting_force(half_rho: f64, normal_mps: f64, static_i: f64, x_i: f64) -> f64 {
    half_rho * normal_mps * (normal_mps * static_i + x_i)
}

/// The lowest speed node of an evolutionary speed model: a finite speed in (0, u_max].
fn check_lowest_node(lowest_node_mps: f64, u_max_mps: f64) -> Result<(), DynamicsError> {
    if lowest_node_mps.is_finite() && lowest_node_mps > 0.0 && lowest_node_mps <= u_max_mps {
        Ok(())
    } else {
        Err(invalid(
            "lowest speed node (m/s)",
            lowest_node_mps,
            "a finite speed in (0, u_max]",
        ))
    }
}

/// The Cholesky factor Ĥ(x) of Ψ_X(x) = S_X(x; 1 m/s) on a log grid of the reduced frequency
/// x = n/U (cycles/m), packed lower triangle per node: `h[node * tri + j(j+1)/2 + m]`.
#[derive(Debug, Clone)]
struct ReducedTable {
    dim: usize,
    ln_x0: f64,
    step: f64,
    count: usize,
    h: Vec<f64>,
}

impl ReducedTable {
    fn build(
        model: &ModalBuffeting,
        x_min: f64,
        x_max: f64,
        nodes_per_decade: usize,
    ) -> Result<Self, FieldError> {
        let m = model.modes;
        let tri = m * (m + 1) / 2;
        let decades = (x_max / x_min).log10().max(0.0);
        let count = ((decades * nodes_per_decade as f64).ceil() as usize).max(1) + 1;
        let (ln_x0, ln_x1) = (x_min.ln(), x_max.ln());
        let step = (ln_x1 - ln_x0) / (count - 1) as f64;
        let mut h = vec![0.0; count * tri];
        let mut s = vec![0.0; m * m];
        let mut scratch = model.scratch();
        for node in 0..count {
            let x = (ln_x0 + step * node as f64).exp();
            model.csd_into(x, 1.0, &mut scratch, &mut s);
            cholesky_semidefinite(m, &mut s, x)?;
            let out = &mut h[node * tri..(node + 1) * tri];
            for j in 0..m {
                for k in 0..=j {
                    out[j * (j + 1) / 2 + k] = s[k * m + j];
                }
            }
        }
        Ok(Self {
            dim: m,
            ln_x0,
            step,
            count,
            h,
        })
    }

    /// Table interval and weight of the upper node at x; `None` outside the table.
    fn locate(&self, x: f64) -> Option<(usize, f64)> {
        let s = (x.ln() - self.ln_x0) / self.step;
        let top = (self.count - 1) as f64;
        if !(s >= -1e-9 && s <= top + 1e-9) {
            return None;
        }
        let s = s.clamp(0.0, top);
        let i = (s.floor() as usize).min(self.count.saturating_sub(2));
        Some((i, if self.count < 2 { 0.0 } else { s - i as f64 }))
    }

    /// H(n; U) = √U Ĥ(n/U), column-major lower triangle into `h` (upper triangle zero).
    fn factor_into(
        &self,
        frequency_hz: f64,
        speed_mps: f64,
        h: &mut [f64],
    ) -> Result<(), FieldError> {
        let m = self.dim;
        let tri = m * (m + 1) / 2;
        let x = frequency_hz / speed_mps;
        let Some((i, w)) = self.locate(x) else {
            return Err(FieldError::OutOfRange {
                name: "reduced frequency n/U of the modal force table (cycles/m)",
                value: x,
                allowed: "within the table built for the grid and the speed nodes",
            });
        };
        let a = &self.h[i * tri..(i + 1) * tri];
        let b = &self.h[(i + 1).min(self.count - 1) * tri..][..tri];
        let r = speed_mps.sqrt();
        h[..m * m].iter_mut().for_each(|v| *v = 0.0);
        for j in 0..m {
            for k in 0..=j {
                let p = j * (j + 1) / 2 + k;
                h[k * m + j] = r * (a[p] + w * (b[p] - a[p]));
            }
        }
        Ok(())
    }
}

/// The table at one speed as a [`CrossSpectralMatrix`] (closed-form factor, no Cholesky).
struct ScaledTable<'a> {
    table: &'a ReducedTable,
    speed_mps: f64,
}

impl CrossSpectralMatrix for ScaledTable<'_> {
    fn dim(&self) -> usize {
        self.table.dim
    }

    fn fill(&self, frequency_hz: f64, s: &mut [f64]) {
        let m = self.table.dim;
        let mut h = vec![0.0; m * m];
        if self
            .table
            .factor_into(frequency_hz, self.speed_mps, &mut h)
            .is_err()
        {
            s[..m * m].iter_mut().for_each(|v| *v = f64::NAN);
            return;
        }
        for j in 0..m {
            for k in 0..m {
                s[k * m + j] = (0..=j.min(k)).map(|c| h[c * m + j] * h[c * m + k]).sum();
            }
        }
    }

    fn factor(&self, frequency_hz: f64, h: &mut [f64]) -> Result<(), FieldError> {
        self.table.factor_into(frequency_hz, self.speed_mps, h)
    }
}

/// The modal buffeting forces of hurricane passages: the CSM model, its reduced-frequency
/// table, the synthesiser and the factor tables at every speed node, built once per study
/// (deck, aerodynamics, turbulence, grid) and shared by `&` (`Send + Sync`).
pub struct HurricaneForcing {
    model: ModalBuffeting,
    synth: Synthesizer,
    speed: SpeedModel,
    /// Fixed speed nodes (m/s), ascending, and their factor tables (empty
    /// with [`SpeedModel::PassageNodes`], whose nodes are placed per passage).
    nodes_mps: Vec<f64>,
    factors: Vec<SpectralFactor>,
    /// The reduced-frequency table the factors at any speed in [lowest node, u_max] come from.
    table: ReducedTable,
    u_max_mps: f64,
    /// q and a of the speed interpolation (quasi-steady or admitted forces).
    slopes: SlopeRange,
}

/// Caller-owned scratch of [`HurricaneForcing::sample_into`] (one per worker thread).
pub struct ForcingWorkspace {
    synth: SynthesisWorkspace,
    /// X_i(t_p), component-major `[mode * steps + p]`.
    x: Vec<f64>,
    weight: Vec<f64>,
    /// Per step: ln of the speed the basis is evaluated at, U^q there, and the scale below U_lo.
    ln_u: Vec<f64>,
    pow_q: Vec<f64>,
    below: Vec<f64>,
    /// The current passage's nodes: indices into the fixed nodes (none with
    /// [`SpeedModel::PassageNodes`]), speeds, their logarithms and (passage nodes) factors.
    active: Vec<usize>,
    speeds: Vec<f64>,
    ln_speeds: Vec<f64>,
    factors: Vec<SpectralFactor>,
}

/// The speed nodes one passage uses, where the basis starts, and the nodes' factor tables.
#[derive(Debug, Clone)]
pub struct NodeSelection {
    /// The node speeds U_κ (m/s), ascending.
    pub speeds_mps: Vec<f64>,
    /// U_lo (m/s): below it the factor is that of U_lo scaled by U/U_lo.
    pub lowest_mps: f64,
    factors: Vec<SpectralFactor>,
}

impl HurricaneForcing {
    /// Build the model, the reduced-frequency table, the synthesiser on `settings.grid` and
    /// the factor tables at the speed nodes covering mean speeds up to `u_max_mps`.
    /// Cost: one modal CSM evaluation and a 40 × 40 Cholesky per table node (~500 for 8 h
    /// at 4 Hz), then a table lookup per synthesiser node and speed node.
    pub fn new(
        deck: &ModalDeck,
        aero: &DeckAero,
        turbulence: Turbulence,
        settings: ForcingSettings,
        u_max_mps: f64,
    ) -> Result<Self, DynamicsError> {
        if !(u_max_mps.is_finite() && u_max_mps > 0.0) {
            return Err(invalid("u_max_mps", u_max_mps, "a finite speed > 0"));
        }
        let model =
            ModalBuffeting::new(deck, aero, turbulence)?.with_admittance(settings.admittance)?;
        if settings.table_nodes_per_decade < 2 {
            return Err(invalid(
                "table_nodes_per_decade",
                settings.table_nodes_per_decade,
                "at least 2",
            ));
        }
        let nodes_mps = match settings.speed {
            SpeedModel::Evolutionary {
                node_ratio,
                lowest_node_mps,
                ..
            } => {
                if !(node_ratio.is_finite() && node_ratio > 1.0 && node_ratio <= 4.0) {
                    return Err(invalid("speed node ratio", node_ratio, "within (1, 4]"));
                }
                if let SpeedModel::Evolutionary {
                    interpolation: SpeedInterpolation::Lagrange,
                    ..
                } = settings.speed
                    && node_ratio < LAGRANGE_MIN_RATIO
                {
                    return Err(invalid(
                        "speed node ratio with Lagrange interpolation",
                        node_ratio,
                        "≥ 1.4 (at most 9 nodes over a factor 10 in speed); use Linear for finer nodes",
                    ));
                }
                check_lowest_node(lowest_node_mps, u_max_mps)?;
                let mut v = vec![u_max_mps];
                while v[v.len() - 1] / node_ratio >= lowest_node_mps * (1.0 - 1e-12) {
                    let next = v[v.len() - 1] / node_ratio;
                    v.push(next);
                }
                v.reverse();
                v
            }
            SpeedModel::PassageNodes {
                tolerance,
                lowest_node_mps,
            } => {
                if !(tolerance.is_finite() && (1e-6..=0.1).contains(&tolerance)) {
                    return Err(invalid(
                        "passage speed-node tolerance",
                        tolerance,
                        "within [1e-6, 0.1]",
                    ));
                }
                check_lowest_node(lowest_node_mps, u_max_mps)?;
                Vec::new()
            }
            SpeedModel::UniformlyModulated { reference_mps } => {
                if !(reference_mps.is_finite() && reference_mps > 0.0) {
                    return Err(invalid(
                        "uniform modulation reference speed (m/s)",
                        reference_mps,
                        "a finite speed > 0",
                    ));
                }
                vec![reference_mps]
            }
        };
        let synth = Synthesizer::new(settings.grid, model.modes, settings.nodes_per_decade)?;
        let f = synth.nodes_hz();
        let (f_lo, f_hi) = (f[0], f[f.len() - 1]);
        let (u_lo, u_hi) = match settings.speed {
            SpeedModel::PassageNodes {
                lowest_node_mps, ..
            } => (lowest_node_mps, u_max_mps),
            _ => (nodes_mps[0], nodes_mps[nodes_mps.len() - 1]),
        };
        let table = ReducedTable::build(
            &model,
            f_lo / u_hi,
            f_hi / u_lo,
            settings.table_nodes_per_decade,
        )?;
        let factors = nodes_mps
            .iter()
            .map(|&speed_mps| {
                synth.factor(&ScaledTable {
                    table: &table,
                    speed_mps,
                })
            })
            .collect::<Result<Vec<_>, _>>()?;
        Ok(Self {
            model,
            synth,
            speed: settings.speed,
            nodes_mps,
            factors,
            table,
            u_max_mps,
            slopes: SlopeRange::of(settings.admittance),
        })
    }

    /// The synthesis grid (the passage grid it was built for).
    pub fn grid(&self) -> &SynthesisGrid {
        self.synth.grid()
    }

    pub fn model(&self) -> &ModalBuffeting {
        &self.model
    }

    pub fn synthesizer(&self) -> &Synthesizer {
        &self.synth
    }

    pub fn speed_model(&self) -> SpeedModel {
        self.speed
    }

    /// The fixed speed nodes U_κ (m/s), ascending (none with [`SpeedModel::PassageNodes`]).
    pub fn speed_nodes_mps(&self) -> &[f64] {
        &self.nodes_mps
    }

    pub fn u_max_mps(&self) -> f64 {
        self.u_max_mps
    }

    pub fn workspace(&self) -> ForcingWorkspace {
        let steps = self.synth.grid().steps;
        ForcingWorkspace {
            synth: self.synth.workspace(),
            x: vec![0.0; self.model.modes * steps],
            weight: vec![0.0; steps],
            ln_u: vec![0.0; steps],
            pow_q: vec![0.0; steps],
            below: vec![0.0; steps],
            active: Vec::with_capacity(LAGRANGE_MAX_NODES.max(self.nodes_mps.len())),
            speeds: Vec::with_capacity(LAGRANGE_MAX_NODES.max(self.nodes_mps.len())),
            ln_speeds: Vec::with_capacity(LAGRANGE_MAX_NODES.max(self.nodes_mps.len())),
            factors: Vec::new(),
        }
    }

    /// The speed nodes a passage whose mean speed spans [min, max] uses, with their factors.
    pub fn select_nodes(
        &self,
        min_speed_mps: f64,
        max_speed_mps: f64,
    ) -> Result<NodeSelection, DynamicsError> {
        let (mut active, mut speeds) = (Vec::new(), Vec::new());
        let lowest = self.select_into(min_speed_mps, max_speed_mps, &mut active, &mut speeds);
        let mut factors = Vec::new();
        self.node_factors(&active, &speeds, &mut factors)?;
        Ok(NodeSelection {
            speeds_mps: speeds,
            lowest_mps: lowest,
            factors,
        })
    }

    /// Fill `speeds` (ascending) and, for fixed nodes, their indices `active`; return U_lo.
    fn select_into(
        &self,
        min_u: f64,
        max_u: f64,
        active: &mut Vec<usize>,
        speeds: &mut Vec<f64>,
    ) -> f64 {
        active.clear();
        speeds.clear();
        let max_u = max_u.max(0.0);
        let (interpolation, floor_mps) = match self.speed {
            SpeedModel::UniformlyModulated { reference_mps } => {
                active.push(0);
                speeds.push(reference_mps);
                return 0.0;
            }
            SpeedModel::PassageNodes {
                tolerance,
                lowest_node_mps,
            } => {
                let lo = min_u
                    .max(FLOOR_FRACTION * max_u)
                    .max(lowest_node_mps)
                    .min(self.u_max_mps);
                let hi = max_u.max(lo).min(self.u_max_mps);
                let (y_lo, y_hi) = (lo.ln(), hi.ln());
                let count = passage_node_count_with(y_hi - y_lo, tolerance, self.slopes.half_width);
                // Chebyshev nodes of the first kind on [y_lo, y_hi], ascending.
                let (mid, half) = (0.5 * (y_lo + y_hi), 0.5 * (y_hi - y_lo));
                speeds.extend((0..count).map(|k| {
                    let theta = std::f64::consts::PI * (2 * (count - 1 - k) + 1) as f64
                        / (2 * count) as f64;
                    (mid + half * theta.cos()).exp()
                }));
                return lo;
            }
            SpeedModel::Evolutionary { interpolation, .. } => (interpolation, self.nodes_mps[0]),
        };
        let u = &self.nodes_mps;
        let count = u.len();
        let lo = min_u
            .max(FLOOR_FRACTION * max_u)
            .max(floor_mps)
            .min(u[count - 1]);
        let hi = max_u.max(lo).min(u[count - 1]);
        // Bracket [lo, hi]: the last node ≤ lo to the first node ≥ hi.
        let first = u
            .partition_point(|&v| v <= lo * (1.0 + 1e-12))
            .saturating_sub(1);
        let last = u
            .partition_point(|&v| v < hi * (1.0 - 1e-12))
            .min(count - 1)
            .max(first);
        let (mut a, mut b) = (first, last);
        if interpolation == SpeedInterpolation::Lagrange {
            // At least a cubic: extend upwards first (speeds there matter most), then down.
            while b + 1 - a < LAGRANGE_MIN_NODES.min(count) {
                if b + 1 < count {
                    b += 1;
                } else {
                    a -= 1;
                }
            }
        }
        active.extend(a..=b);
        speeds.extend(active.iter().map(|&i| u[i]));
        lo
    }

    /// The factor tables of passage nodes at `speeds` into `factors` (buffers reused), from
    /// the reduced-frequency table; nothing for fixed nodes (`active` indexes their tables).
    fn node_factors(
        &self,
        active: &[usize],
        speeds: &[f64],
        factors: &mut Vec<SpectralFactor>,
    ) -> Result<(), DynamicsError> {
        if !matches!(self.speed, SpeedModel::PassageNodes { .. }) {
            factors.clear();
            factors.extend(active.iter().map(|&i| self.factors[i].clone()));
            return Ok(());
        }
        for (slot, &speed_mps) in speeds.iter().enumerate() {
            let csm = ScaledTable {
                table: &self.table,
                speed_mps,
            };
            match factors.get_mut(slot) {
                Some(f) => self.synth.factor_into(&csm, f)?,
                None => factors.push(self.synth.factor(&csm)?),
            }
        }
        Ok(())
    }

    /// Weight of active node `slot` at speed U (module doc), for a selection and its U_lo.
    pub fn node_weight(&self, selection: &NodeSelection, slot: usize, speed_mps: f64) -> f64 {
        match self.speed {
            SpeedModel::UniformlyModulated { reference_mps } => speed_mps / reference_mps,
            SpeedModel::Evolutionary { .. } | SpeedModel::PassageNodes { .. } => {
                let lo = selection.lowest_mps;
                let (u, scale) = if speed_mps >= lo {
                    (speed_mps, 1.0)
                } else {
                    (lo, speed_mps / lo)
                };
                let ys: Vec<f64> = selection.speeds_mps.iter().map(|v| v.ln()).collect();
                let uk = selection.speeds_mps[slot];
                let basis = Self::basis(self.interpolation(), &ys, slot, u.ln());
                scale * (u / uk).powf(self.slopes.exponent) * basis
            }
        }
    }

    /// How the factor follows U between the nodes (passage nodes: Lagrange).
    fn interpolation(&self) -> SpeedInterpolation {
        match self.speed {
            SpeedModel::Evolutionary { interpolation, .. } => interpolation,
            _ => SpeedInterpolation::Lagrange,
        }
    }

    /// N_κ(y), y = ln U, of node `slot` among the nodes at ln speeds `ys`.
    #[inline]
    fn basis(interpolation: SpeedInterpolation, ys: &[f64], slot: usize, y: f64) -> f64 {
        let yk = ys[slot];
        match interpolation {
            SpeedInterpolation::Lagrange => {
                let mut v = 1.0;
                for (l, &yl) in ys.iter().enumerate() {
                    if l != slot {
                        v *= (y - yl) / (yk - yl);
                    }
                }
                v
            }
            SpeedInterpolation::Linear => {
                let left = (slot > 0).then(|| ys[slot - 1]);
                let right = (slot + 1 < ys.len()).then(|| ys[slot + 1]);
                if y <= yk {
                    match left {
                        Some(l) if y > l => (y - l) / (yk - l),
                        Some(_) => 0.0,
                        None => 1.0,
                    }
                } else {
                    match right {
                        Some(r) if y < r => (r - y) / (r - yk),
                        Some(_) => 0.0,
                        None => 1.0,
                    }
                }
            }
        }
    }

    /// The evolutionary CSM S̃_X,jk(n; U) this synthesis realises at mean speed U for a node
    /// selection: Σ_m H̃_jm H̃_km with H̃ = Σ_κ w_κ(U) H(n; U_κ) (for checks against the target
    /// [`ModalBuffeting::csd_into`]).
    pub fn effective_csd(
        &self,
        selection: &NodeSelection,
        j: usize,
        k: usize,
        frequency_hz: f64,
        speed_mps: f64,
    ) -> f64 {
        let m = self.model.modes;
        let weights: Vec<f64> = (0..selection.speeds_mps.len())
            .map(|s| self.node_weight(selection, s, speed_mps))
            .collect();
        let h = |row: usize, col: usize| -> f64 {
            selection
                .factors
                .iter()
                .zip(&weights)
                .map(|(factor, &w)| w * self.synth.factor_at(factor, row, col, frequency_hz))
                .sum()
        };
        (0..m).map(|c| h(j, c) * h(k, c)).sum()
    }

    /// Check a passage against the grid and the speed range.
    fn check_passage(&self, passage: &Passage) -> Result<(), DynamicsError> {
        let grid = self.synth.grid();
        if passage.len() != grid.steps
            || passage.normal_speed_mps.len() != grid.steps
            || (passage.dt_s - grid.dt_s).abs() > 1e-9 * grid.dt_s
        {
            return Err(invalid(
                "passage grid",
                format!("{} samples every {} s", passage.len(), passage.dt_s),
                &format!(
                    "the forcing's grid: {} samples every {} s",
                    grid.steps, grid.dt_s
                ),
            ));
        }
        let top = self.u_max_mps * (1.0 + 1e-9);
        for (p, (&u, &un)) in passage
            .mean_speed_mps
            .iter()
            .zip(&passage.normal_speed_mps)
            .enumerate()
        {
            if !(u.is_finite() && u >= 0.0 && u <= top) {
                return Err(invalid(
                    &format!("passage mean speed at sample {p} (m/s)"),
                    u,
                    &format!("finite, ≥ 0 and ≤ u_max = {}", self.u_max_mps),
                ));
            }
            if !(un.is_finite() && un >= 0.0 && un <= u * (1.0 + 1e-9) + 1e-12) {
                return Err(invalid(
                    &format!("passage normal speed at sample {p} (m/s)"),
                    un,
                    "finite, ≥ 0 and ≤ the mean speed",
                ));
            }
        }
        Ok(())
    }

    /// Synthesise the fluctuation X(t) of one passage into the workspace (`ws.x`), all nodes
    /// with one set of phases.
    fn synthesise_x(
        &self,
        mean_mps: &[f64],
        rng: &mut impl Rng,
        ws: &mut ForcingWorkspace,
    ) -> Result<(), DynamicsError> {
        let (min, max) = mean_mps
            .iter()
            .fold((f64::INFINITY, 0.0_f64), |(a, b), &u| (a.min(u), b.max(u)));
        let lowest = self.select_into(min, max, &mut ws.active, &mut ws.speeds);
        ws.ln_speeds.clear();
        ws.ln_speeds.extend(ws.speeds.iter().map(|u| u.ln()));
        let passage_nodes = matches!(self.speed, SpeedModel::PassageNodes { .. });
        if passage_nodes {
            self.node_factors(&ws.active, &ws.speeds, &mut ws.factors)?;
        }
        self.synth.draw_phases(rng, &mut ws.synth);
        if let SpeedModel::UniformlyModulated { reference_mps } = self.speed {
            for (w, &u) in ws.weight.iter_mut().zip(mean_mps) {
                *w = u / reference_mps;
            }
            self.synth
                .assign(&self.factors[0], &mut ws.synth, &ws.weight, &mut ws.x)?;
            return Ok(());
        }
        let interpolation = self.interpolation();
        for (p, &u) in mean_mps.iter().enumerate() {
            let (v, s) = if u >= lowest {
                (u, 1.0)
            } else {
                (lowest, u / lowest)
            };
            let ln_v = v.ln();
            ws.ln_u[p] = ln_v;
            ws.pow_q[p] = (self.slopes.exponent * ln_v).exp();
            ws.below[p] = s;
        }
        // The first node's term is assigned (no clearing pass over X), the others added.
        let mut written = false;
        for slot in 0..ws.speeds.len() {
            let c = (-self.slopes.exponent * ws.ln_speeds[slot]).exp();
            let mut any = false;
            match interpolation {
                SpeedInterpolation::Lagrange => {
                    // N_κ(y) = Π_{l≠κ} (y − y_l)/(y_κ − y_l): the denominators once.
                    let yk = ws.ln_speeds[slot];
                    let mut terms = [0.0; LAGRANGE_MAX_NODES];
                    let mut t = 0;
                    let mut scale = c;
                    for (l, &yl) in ws.ln_speeds.iter().enumerate() {
                        if l != slot && t < LAGRANGE_MAX_NODES {
                            terms[t] = yl;
                            t += 1;
                            scale /= yk - yl;
                        }
                    }
                    let terms = &terms[..t];
                    for p in 0..mean_mps.len() {
                        let y = ws.ln_u[p];
                        let mut b = scale * ws.below[p] * ws.pow_q[p];
                        for &yl in terms {
                            b *= y - yl;
                        }
                        ws.weight[p] = b;
                        any |= b != 0.0;
                    }
                }
                SpeedInterpolation::Linear => {
                    for p in 0..mean_mps.len() {
                        let b = if ws.below[p] == 0.0 {
                            0.0
                        } else {
                            Self::basis(interpolation, &ws.ln_speeds, slot, ws.ln_u[p])
                        };
                        let w = ws.below[p] * ws.pow_q[p] * c * b;
                        ws.weight[p] = w;
                        any |= w != 0.0;
                    }
                }
            }
            if any {
                let factor = if passage_nodes {
                    &ws.factors[slot]
                } else {
                    &self.factors[ws.active[slot]]
                };
                if written {
                    self.synth
                        .accumulate(factor, &mut ws.synth, Some(&ws.weight), &mut ws.x)?;
                } else {
                    self.synth
                        .assign(factor, &mut ws.synth, &ws.weight, &mut ws.x)?;
                    written = true;
                }
            }
        }
        if !written {
            ws.x.iter_mut().for_each(|v| *v = 0.0);
        }
        Ok(())
    }

    /// One passage's modal wind into `out` (buffers reused: allocation-free once `out` has
    /// held a passage of this size): `out.force[p·modes + i]` = ½ρŪ_n(Ū_n s_i + X_i) at
    /// t_p = `passage.start_s` + p·dt, `out.mean_mps` = Ū_n (what the self-excited terms follow).
    pub fn sample_into(
        &self,
        passage: &Passage,
        rng: &mut impl Rng,
        ws: &mut ForcingWorkspace,
        out: &mut ModalWind,
    ) -> Result<(), DynamicsError> {
        self.check_passage(passage)?;
        let m = self.model.modes;
        let steps = passage.len();
        self.synthesise_x(&passage.mean_speed_mps, rng, ws)?;
        out.t0_s = passage.start_s;
        out.dt_s = passage.dt_s;
        out.modes = m;
        out.mean_mps.clear();
        out.mean_mps.extend_from_slice(&passage.normal_speed_mps);
        out.force.resize(steps * m, 0.0);
        let half_rho = 0.5 * self.model.rho_kg_m3;
        let s = &self.model.static_m;
        // Blocked transpose of X (component-major) into the time-major forces.
        const BLOCK: usize = 64;
        let mut p0 = 0;
        while p0 < steps {
            let p1 = (p0 + BLOCK).min(steps);
            for (i, &si) in s.iter().enumerate() {
                let xi = &ws.x[i * steps + p0..i * steps + p1];
                for (dp, &x) in xi.iter().enumerate() {
                    let p = p0 + dp;
                    let un = passage.normal_speed_mps[p];
                    out.force[p * m + i] = buffeting_force(half_rho, un, si, x);
                }
            }
            p0 = p1;
        }
        Ok(())
    }

    /// [`Self::sample_into`] into a new [`ModalWind`].
    pub fn sample(
        &self,
        passage: &Passage,
        rng: &mut impl Rng,
        ws: &mut ForcingWorkspace,
    ) -> Result<ModalWind, DynamicsError> {
        let mut out = ModalWind {
            t0_s: 0.0,
            dt_s: 1.0,
            modes: 0,
            mean_mps: Vec::new(),
            force: Vec::new(),
        };
        self.sample_into(passage, rng, ws, &mut out)?;
        Ok(out)
    }

    /// The fluctuating part X(t) alone (`x[mode * steps + p]`, no ½ρŪ_n), for checks of the
    /// synthesis against S_X(n; Ū).
    pub fn sample_fluctuation<'w>(
        &self,
        mean_speed_mps: &[f64],
        rng: &mut impl Rng,
        ws: &'w mut ForcingWorkspace,
    ) -> Result<&'w [f64], DynamicsError> {
        let steps = self.synth.grid().steps;
        if mean_speed_mps.len() != steps {
            return Err(invalid(
                "mean speed samples",
                mean_speed_mps.len(),
                &format!("the forcing's grid: {steps}"),
            ));
        }
        if let Some(&u) = mean_speed_mps
            .iter()
            .find(|u| !(u.is_finite() && **u >= 0.0 && **u <= self.u_max_mps * (1.0 + 1e-9)))
        {
            return Err(invalid(
                "mean speed (m/s)",
                u,
                &format!("finite, ≥ 0 and ≤ u_max = {}", self.u_max_mps),
            ));
        }
        self.synthesise_x(mean_speed_mps, rng, ws)?;
        Ok(&ws.x)
    }
}

/// A wind-only hurricane passage solved with the modal synthesis: the deck, its aerodynamics,
/// the [`HurricaneForcing`] built on them and the solver settings, shared by `&` across
/// passages and threads.
#[derive(Clone, Copy)]
pub struct ModalPassage<'a> {
    pub deck: &'a ModalDeck,
    pub aero: &'a DeckAero,
    pub forcing: &'a HurricaneForcing,
    pub options: PassageOptions,
}

/// Caller-owned buffers of [`solve_modal_passage`]: the synthesis scratch (with the passage's
/// fluctuation X) and the grid and Ū_n of the current passage (`wind`, whose `force` stays
/// empty: the solver forms the forces from X block by block), reused from passage to passage.
pub struct PassageWorkspace {
    pub forcing: ForcingWorkspace,
    pub wind: ModalWind,
}

impl PassageWorkspace {
    /// Samples of the passages these buffers hold.
    pub fn steps(&self) -> usize {
        self.forcing.weight.len()
    }

    /// The synthesised fluctuating part X_i(t_p) of the modal forces, `[mode * steps + p]`,
    /// for a per-step scaling of the turbulence (`fields::boundary_layer`: X is linear in u and
    /// w, so scaling both by g(t) scales X by g(t) exactly).
    pub fn fluctuations_mut(&mut self) -> &mut [f64] {
        &mut self.forcing.x
    }
}

impl HurricaneForcing {
    /// Make `ws` (from any forcing of the same deck) the buffers of this forcing's grid,
    /// keeping the allocations of its long buffers (passages of changing length reuse them).
    /// Every buffer is overwritten before it is read, as with a fresh workspace.
    pub fn refit_workspace(&self, ws: &mut PassageWorkspace) {
        let steps = self.synth.grid().steps;
        let f = &mut ws.forcing;
        if f.weight.len() == steps && f.x.len() == self.model.modes * steps {
            return;
        }
        f.synth = self.synth.workspace();
        f.x.resize(self.model.modes * steps, 0.0);
        for v in [&mut f.weight, &mut f.ln_u, &mut f.pow_q, &mut f.below] {
            v.resize(steps, 0.0);
        }
        ws.wind.dt_s = self.synth.grid().dt_s;
        ws.wind.modes = self.model.modes;
        ws.wind
            .mean_mps
            .reserve(steps.saturating_sub(ws.wind.mean_mps.len()));
    }
}

impl HurricaneForcing {
    /// Buffers for [`solve_modal_passage`].
    pub fn passage_workspace(&self) -> PassageWorkspace {
        let steps = self.synth.grid().steps;
        PassageWorkspace {
            forcing: self.workspace(),
            wind: ModalWind {
                t0_s: 0.0,
                dt_s: self.synth.grid().dt_s,
                modes: self.model.modes,
                mean_mps: Vec::with_capacity(steps),
                force: Vec::new(),
            },
        }
    }
}

/// The wind-only (bridge closed) response of one hurricane passage, synthesis included: the
/// generalised buffeting forces Q(t) = Φᵀ F(t) drawn from `rng` directly in modal coordinates
/// ([`HurricaneForcing::sample_into`]), then the exact-recurrence solver
/// ([`super::solve_passage`]) over the whole passage, streaming detail stresses into `sink`.
/// The nodal reference path (`EvolutionaryWind` → [`super::NodalWind`] →
/// [`ModalWind::from_nodal`] → `solve_passage`) realises the same Q statistically (test
/// `modal_forces_match_nodal_path`); this one never builds the 2 × n_nodes point turbulence.
pub fn solve_modal_passage<S: StressSink>(
    setup: &ModalPassage<'_>,
    passage: &Passage,
    rng: &mut impl Rng,
    ws: &mut PassageWorkspace,
    sink: &mut S,
) -> Result<SolveReport, DynamicsError> {
    synthesise_modal_passage(setup, passage, rng, ws)?;
    let duration_s = passage.dt_s * (passage.len() - 1) as f64;
    solve_modal_span(setup, ws, passage.start_s, duration_s, sink)
}

/// The first half of [`solve_modal_passage`]: the passage's fluctuation X drawn from `rng`
/// into `ws`, with its grid and Ū_n.
pub fn synthesise_modal_passage(
    setup: &ModalPassage<'_>,
    passage: &Passage,
    rng: &mut impl Rng,
    ws: &mut PassageWorkspace,
) -> Result<(), DynamicsError> {
    let model = setup.forcing.model();
    if model.modes != setup.deck.modes() || model.nodes != setup.deck.nodes() {
        return Err(invalid(
            "modal passage deck",
            format!(
                "{} modes × {} nodes",
                setup.deck.modes(),
                setup.deck.nodes()
            ),
            &format!(
                "the forcing's deck: {} modes × {} nodes",
                model.modes, model.nodes
            ),
        ));
    }
    let forcing = setup.forcing;
    forcing.check_passage(passage)?;
    forcing.synthesise_x(&passage.mean_speed_mps, rng, &mut ws.forcing)?;
    // The grid and Ū_n; the forces are formed from X block by block in the time loop (the
    // same values as `sample_into`'s, without the time-major copy).
    let wind = &mut ws.wind;
    wind.t0_s = passage.start_s;
    wind.dt_s = passage.dt_s;
    wind.modes = model.modes;
    wind.mean_mps.clear();
    wind.mean_mps.extend_from_slice(&passage.normal_speed_mps);
    wind.force.clear();
    Ok(())
}

/// The second half of [`solve_modal_passage`]: the response over [t₀, t₀ + `duration_s`] of
/// the passage synthesised in `ws` (a span of its grid, e.g. one wind side of a window; the
/// bridge starts in static equilibrium under Q(t₀) per `setup.options`).
pub fn solve_modal_span<S: StressSink>(
    setup: &ModalPassage<'_>,
    ws: &PassageWorkspace,
    t0_s: f64,
    duration_s: f64,
    sink: &mut S,
) -> Result<SolveReport, DynamicsError> {
    let model = setup.forcing.model();
    let source = ForceSource::Fluctuation {
        x: &ws.forcing.x,
        static_m: &model.static_m,
        half_rho: 0.5 * model.rho_kg_m3,
        block: vec![0.0; FORCE_BLOCK_ROWS * model.modes],
        first: usize::MAX,
    };
    solve_from(
        setup.deck,
        setup.aero,
        &ws.wind,
        source,
        t0_s,
        duration_s,
        setup.options,
        sink,
    )
}
