//! The coupled vehicle–bridge–wind integrator in modal coordinates (paper eqs. 1–4,
//! METHOD.md §2, §4).
//!
//! Bridge, in mass-normalised modal coordinates q (n modes of a [`ModalDeck`]):
//!
//! ```text
//! q̈ + (2ζω − C_ae(Ū)) q̇ + (ω² − K_ae(Ū)) q = Q_w(t) − Σ_c φ_c(x_c, y_c) P_c + Σ_c v_c F_y,c
//! ```
//!
//! vehicles in their physical DOFs z ([`crate::vehicles::Vehicle`], eq. 2), coupled through
//! the unilateral tyre contacts of eq. 3 (P_c ≥ 0, compression) with the road elevation r and
//! its slope, ṙ = r′(x)V; the deck velocity at a moving contact is the total derivative
//! ẇ_c = φ_cᵀq̇ + V φ_c′ᵀq. Stress at the fatigue details is σ = S q (eq. 4).
//!
//! * [`coupled`]: Newmark's average-acceleration method (γ = ½, β = ¼; Newmark 1959) on the
//!   coupled system. The contact forces are the unknowns of a small dense system (one row per
//!   wheel) obtained by condensing the bridge and the vehicles, so a step costs O(n·n_c) for
//!   diagonal bridge matrices; lift-off and landing are solved as a complementarity problem
//!   (active-set iteration) at every step. Time-varying terms (wheel positions, mode shapes
//!   under the wheels, road, wind forces, aeroelastic matrices following Ū(t)) are updated
//!   every step.
//! * [`passage`]: wind only (bridge closed): the modal equations decouple when the
//!   aeroelastic terms are kept mode by mode, and each is advanced by the exact recurrence for
//!   piecewise-linear forcing (Nigam & Jennings 1969; Chopra 2012, §5.2), refreshed when Ū
//!   moves.
//! * [`influence`]: the static influence of wheel loads on the detail stresses (the dynamic
//!   amplification's reference).
//! * [`step`]: time step from the highest retained frequency, and its check.
//! * [`oracle`]: closed-form solutions used as test oracles (and by the benches).
//!
//! Units SI; stresses in MPa (the deck's stress modes are MPa per unit modal coordinate).
//! Aeroelastic instability is detected from the model's critical speed (precomputed once by
//! [`crate::aero::AeroelasticModel::critical_speed`]) and returned as
//! [`DynamicsError::AeroelasticInstability`], never integrated into NaN.

pub mod coupled;
pub mod influence;
pub mod local;
pub mod modal_wind;
pub mod oracle;
pub mod passage;
pub mod road;
mod shapes;
pub mod sink;
pub mod step;
pub mod wind;

pub use self::coupled::{
    CoupledSolver, SolverOptions, StepView, VehicleRun, window_runs, window_vehicles,
};
pub use self::influence::StaticInfluence;
pub use self::local::{EdgeRatios, LocalStress, LocalSurface};
pub use self::modal_wind::{
    ForcingSettings, HurricaneForcing, ModalPassage, PassageWorkspace, solve_modal_passage,
    solve_modal_span, synthesise_modal_passage,
};
pub use self::passage::{PassageOptions, solve_passage};
pub use self::road::RoadTrack;
pub use self::sink::{NoSink, StressRecorder, StressSink};
pub use self::wind::{DeckAero, ModalWind, NodalWind, WindInput};

use crate::structure::ModalDeck;
use std::time::Duration;

/// What a solve did, as data (the caller decides what to print).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SolveReport {
    /// Time steps taken and the step (s).
    pub steps: u64,
    pub dt_s: f64,
    /// Active-set iterations summed over all steps (≥ steps when vehicles are present).
    pub contact_iterations: u64,
    /// Steps in which at least one wheel was off the road.
    pub lift_off_steps: u64,
    /// Times the aeroelastic terms were re-evaluated for a new Ū.
    pub aero_refreshes: u64,
    /// Wall time of the set-up (factorisations, tables) and of the time loop.
    pub setup_time: Duration,
    pub loop_time: Duration,
    /// Extreme stress per detail (MPa) over the solve.
    pub stress_max_mpa: Vec<f64>,
    pub stress_min_mpa: Vec<f64>,
}

/// A solve that cannot run, or that stopped (exit status 2 for bad input, 1 otherwise).
#[derive(Debug, thiserror::Error)]
pub enum DynamicsError {
    #[error("{what} = {value}: {allowed}")]
    Invalid {
        what: String,
        value: String,
        allowed: String,
    },
    #[error(
        "time step {dt_s} s is too coarse: the highest retained frequency {frequency_hz:.3} Hz \
         ({source_name}) needs dt ≤ {max_dt_s:.3e} s ({min_steps_per_period} steps per period)"
    )]
    StepTooLarge {
        dt_s: f64,
        max_dt_s: f64,
        frequency_hz: f64,
        source_name: String,
        min_steps_per_period: f64,
    },
    #[error(
        "aeroelastic instability at t = {time_s:.2} s: mean wind {mean_speed_mps:.2} m/s reaches the \
         critical speed {critical_speed_mps:.2} m/s (branch {branch}, {frequency_hz:.3} Hz); the \
         response would grow without bound"
    )]
    AeroelasticInstability {
        time_s: f64,
        mean_speed_mps: f64,
        critical_speed_mps: f64,
        branch: usize,
        frequency_hz: f64,
    },
    #[error(
        "mean wind {mean_speed_mps:.2} m/s at t = {time_s:.2} s exceeds {checked_mps:.2} m/s, the \
         highest speed the aeroelastic stability check covered; rebuild DeckAero with a larger u_max"
    )]
    BeyondStabilityCheck {
        time_s: f64,
        mean_speed_mps: f64,
        checked_mps: f64,
    },
    #[error("the response became non-finite at t = {time_s:.3} s (step {step})")]
    NonFinite { time_s: f64, step: u64 },
    #[error(
        "the contact active set did not settle in {iterations} iterations at t = {time_s:.4} s"
    )]
    ContactNotConverged { time_s: f64, iterations: usize },
    #[error(transparent)]
    Vehicle(#[from] crate::vehicles::VehicleError),
    #[error(transparent)]
    Aero(#[from] crate::aero::AeroError),
    /// A bad synthesis grid or spectral parameter of the modal wind forcing.
    #[error(transparent)]
    Field(#[from] crate::fields::FieldError),
}

impl DynamicsError {
    /// Bad input (exit 2) versus a failure or physical outcome while running (exit 1).
    pub fn is_bad_input(&self) -> bool {
        matches!(
            self,
            Self::Invalid { .. }
                | Self::StepTooLarge { .. }
                | Self::Vehicle(_)
                | Self::Aero(_)
                | Self::Field(_)
        )
    }
}

/// Dot product with four independent partial sums: breaks the add latency chain so short
/// modal dot products (n ≈ 40) run at throughput, not latency (the summation order, and so
/// the last bits, differ from a sequential sum; it is still deterministic).
#[inline(always)]
pub(crate) fn dot(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len().min(b.len());
    let (a, b) = (&a[..n], &b[..n]);
    let mut acc = [0.0f64; 4];
    let (ca, cb) = (a.chunks_exact(4), b.chunks_exact(4));
    let (ra, rb) = (ca.remainder(), cb.remainder());
    for (x, y) in ca.zip(cb) {
        acc[0] += x[0] * y[0];
        acc[1] += x[1] * y[1];
        acc[2] += x[2] * y[2];
        acc[3] += x[3] * y[3];
    }
    let mut tail = 0.0;
    for (x, y) in ra.iter().zip(rb) {
        tail += x * y;
    }
    (acc[0] + acc[1]) + (acc[2] + acc[3]) + tail
}

pub(crate) fn invalid(what: &str, value: impl std::fmt::Display, allowed: &str) -> DynamicsError {
    DynamicsError::Invalid {
        what: what.to_string(),
        value: value.to_string(),
        allowed: allowed.to_string(),
    }
}

/// Check a deck's arrays before a solve.
pub(crate) fn validate_deck(deck: &ModalDeck) -> Result<(), DynamicsError> {
    let (m, n) = (deck.modes(), deck.nodes());
    if m == 0 {
        return Err(invalid("deck modes", 0, "at least one mode"));
    }
    if n < 2 {
        return Err(invalid("deck nodes", n, "at least two deck nodes"));
    }
    for (what, v) in [
        ("deck.w", &deck.w),
        ("deck.dw_dx", &deck.dw_dx),
        ("deck.v", &deck.v),
        ("deck.dv_dx", &deck.dv_dx),
        ("deck.theta", &deck.theta),
    ] {
        if v.len() != n * m {
            return Err(invalid(
                what,
                v.len(),
                &format!("nodes × modes = {} values", n * m),
            ));
        }
    }
    if deck.damping_ratio.len() != m {
        return Err(invalid(
            "deck.damping_ratio",
            deck.damping_ratio.len(),
            "one per mode",
        ));
    }
    if deck.stress_mpa.len() != deck.details() * m {
        return Err(invalid(
            "deck.stress_mpa",
            deck.stress_mpa.len(),
            "details × modes values",
        ));
    }
    if !deck.x_m.windows(2).all(|w| w[1] > w[0]) {
        return Err(invalid(
            "deck.x_m",
            "not increasing",
            "strictly increasing stations",
        ));
    }
    if let Some(w) = deck
        .omega_rad_s
        .iter()
        .find(|w| !(**w > 0.0 && w.is_finite()))
    {
        return Err(invalid("deck.omega_rad_s", w, "finite frequencies > 0"));
    }
    if let Some(z) = deck
        .damping_ratio
        .iter()
        .find(|z| !(**z >= 0.0 && **z < 1.0))
    {
        return Err(invalid("deck.damping_ratio", z, "0 ≤ ζ < 1"));
    }
    Ok(())
}
