//! The solver's wind input and the deck's aerodynamic model.
//!
//! Two equivalent inputs on a regular time grid (t₀, dt), linearly interpolated to the solver
//! step:
//! * [`NodalWind`]: at every deck node, the mean speed Ū(t) normal to the deck and the
//!   turbulence u(t), w(t); each solver step computes the static + quasi-steady buffeting
//!   section forces ([`crate::aero::buffeting`]) and projects them on the modes. This is the
//!   reference path.
//! * [`ModalWind`]: the same forces projected once on the modes, Q_i(t) (generalised static +
//!   buffeting forces), with the deck-averaged Ū(t): the fast path for long storms.
//!   [`ModalWind::from_nodal`] builds it from a nodal input with exactly the projection the
//!   nodal path uses.
//!
//! The self-excited terms follow the deck-averaged mean speed (trapezoidal weights): exact for
//! a mean uniform along the deck, *assumed* otherwise.

use super::{DynamicsError, invalid};
use crate::aero::{
    AeroelasticModel, Coupling, CriticalSpeed, Evaluation, FlutterDerivatives, Projection,
    RHO_AIR_KG_M3, SectionCoefficients, WindSide, buffeting::buffeting_forces,
};
use crate::structure::ModalDeck;

/// The deck's aerodynamics: section coefficients, wind side, optional self-excited model and
/// its critical speed, computed once and shared by every solve on this deck.
#[derive(Debug, Clone)]
pub struct DeckAero {
    pub section: SectionCoefficients,
    pub side: WindSide,
    pub rho_kg_m3: f64,
    pub projection: Projection,
    pub self_excited: Option<AeroelasticModel>,
    /// Critical speed of the self-excited model as integrated (structural-frequency
    /// evaluation, METHOD.md §4), `None` if stable up to `checked_up_to_mps`.
    pub critical: Option<CriticalSpeed>,
    pub checked_up_to_mps: f64,
    /// Deck-averaging weights L_e / L.
    pub(crate) mean_weights: Vec<f64>,
}

impl DeckAero {
    /// `u_max_mps`: the highest mean speed the stability check covers (a solve that meets a
    /// higher Ū stops with [`DynamicsError::BeyondStabilityCheck`]). Cost: ~430 stability
    /// evaluations — closed form per mode for [`Coupling::ModeByMode`], a 2n×2n eigenvalue
    /// problem each for [`Coupling::Full`] (seconds at n = 40): build once per deck and share.
    pub fn new(
        deck: &ModalDeck,
        section: SectionCoefficients,
        side: WindSide,
        self_excited: Option<(FlutterDerivatives, Coupling)>,
        u_max_mps: f64,
    ) -> Result<Self, DynamicsError> {
        section.validate()?;
        super::validate_deck(deck)?;
        if !(u_max_mps > 0.0 && u_max_mps.is_finite()) {
            return Err(invalid("u_max_mps", u_max_mps, "a finite speed > 0"));
        }
        let model = match self_excited {
            Some((d, c)) => Some(AeroelasticModel::new(deck, side, d, c)?),
            None => None,
        };
        let critical = model
            .as_ref()
            .and_then(|m| m.critical_speed(u_max_mps, Evaluation::Structural));
        let trib = deck.tributary_m();
        let l = deck.length_m();
        Ok(Self {
            section,
            side,
            rho_kg_m3: RHO_AIR_KG_M3,
            projection: Projection::new(deck, side),
            self_excited: model,
            critical,
            checked_up_to_mps: u_max_mps,
            mean_weights: trib.iter().map(|t| t / l).collect(),
        })
    }

    /// Stop if Ū is at or past the critical speed or beyond the checked range.
    pub(crate) fn check(&self, time_s: f64, mean_mps: f64) -> Result<(), DynamicsError> {
        if self.self_excited.is_none() {
            return Ok(());
        }
        if let Some(c) = self.critical
            && mean_mps >= c.speed_mps
        {
            return Err(DynamicsError::AeroelasticInstability {
                time_s,
                mean_speed_mps: mean_mps,
                critical_speed_mps: c.speed_mps,
                branch: c.branch,
                frequency_hz: c.frequency_hz,
            });
        }
        if mean_mps > self.checked_up_to_mps {
            return Err(DynamicsError::BeyondStabilityCheck {
                time_s,
                mean_speed_mps: mean_mps,
                checked_mps: self.checked_up_to_mps,
            });
        }
        Ok(())
    }

    pub fn coupling(&self) -> Option<Coupling> {
        self.self_excited.as_ref().map(|m| m.coupling)
    }
}

/// Deck-node wind histories, time-major `[step * nodes + node]` (m/s).
#[derive(Debug, Clone, Copy)]
pub struct NodalWind<'a> {
    pub t0_s: f64,
    pub dt_s: f64,
    pub nodes: usize,
    pub mean_mps: &'a [f64],
    pub u_mps: &'a [f64],
    pub w_mps: &'a [f64],
    /// The along-wind turbulence the vehicles feel when it differs from `u_mps` (`None`: the
    /// same). With an aerodynamic admittance, `u_mps` and `w_mps` are the *admitted* field the
    /// deck's buffeting forces are computed from (scene/wind.rs, `AdmittedSpectra`); the
    /// admittance of a deck section of width B does not apply to a vehicle's wind load
    /// (Baker's quasi-steady coefficients), so it gets the unadmitted u here.
    pub vehicle_u_mps: Option<&'a [f64]>,
}

/// Generalised wind forces Q_i = φ_iᵀF, time-major `[step * modes + mode]` (N/√kg for
/// mass-normalised modes: the right-hand side of q̈ + … = Q), and the deck-averaged mean speed
/// per step.
#[derive(Debug, Clone, PartialEq)]
pub struct ModalWind {
    pub t0_s: f64,
    pub dt_s: f64,
    pub modes: usize,
    pub mean_mps: Vec<f64>,
    pub force: Vec<f64>,
}

/// The wind a solve sees.
#[derive(Debug, Clone, Copy)]
pub enum WindInput<'a> {
    Nodal(NodalWind<'a>),
    Modal(&'a ModalWind),
}

fn grid(t0: f64, dt: f64, steps: usize, t: f64) -> (usize, f64) {
    let u = ((t - t0) / dt).max(0.0);
    if steps < 2 || u >= (steps - 1) as f64 {
        return (steps.saturating_sub(2), if steps < 2 { 0.0 } else { 1.0 });
    }
    let j = u as usize;
    (j, u - j as f64)
}

impl NodalWind<'_> {
    pub fn steps(&self) -> usize {
        self.mean_mps.len() / self.nodes.max(1)
    }

    pub fn validate(&self, deck: &ModalDeck) -> Result<(), DynamicsError> {
        if self.nodes != deck.nodes() {
            return Err(invalid(
                "wind nodes",
                self.nodes,
                &format!("the deck's {} nodes", deck.nodes()),
            ));
        }
        if !(self.dt_s > 0.0 && self.dt_s.is_finite() && self.t0_s.is_finite()) {
            return Err(invalid("wind dt_s", self.dt_s, "a finite step > 0"));
        }
        let n = self.mean_mps.len();
        if n < 2 * self.nodes
            || !n.is_multiple_of(self.nodes)
            || self.u_mps.len() != n
            || self.w_mps.len() != n
            || self.vehicle_u_mps.is_some_and(|v| v.len() != n)
        {
            return Err(invalid(
                "wind series lengths",
                format!("{} / {} / {}", n, self.u_mps.len(), self.w_mps.len()),
                "equal lengths, a whole number (≥ 2) of steps × nodes",
            ));
        }
        if let Some(v) = self
            .mean_mps
            .iter()
            .chain(self.u_mps)
            .chain(self.w_mps)
            .chain(self.vehicle_u_mps.unwrap_or_default())
            .find(|v| !v.is_finite())
        {
            return Err(invalid("wind series", v, "finite speeds"));
        }
        Ok(())
    }

    /// Modal static + buffeting forces at time t into `q`; returns the deck-averaged Ū.
    pub(crate) fn modal_force_at(&self, aero: &DeckAero, t: f64, q: &mut [f64]) -> f64 {
        q.fill(0.0);
        let (j, s) = grid(self.t0_s, self.dt_s, self.steps(), t);
        let nn = self.nodes;
        let mut mean = 0.0;
        for node in 0..nn {
            let (a, b) = (j * nn + node, (j + 1) * nn + node);
            let um = self.mean_mps[a] + s * (self.mean_mps[b] - self.mean_mps[a]);
            let u = self.u_mps[a] + s * (self.u_mps[b] - self.u_mps[a]);
            let w = self.w_mps[a] + s * (self.w_mps[b] - self.w_mps[a]);
            mean += aero.mean_weights[node] * um;
            let st = aero.section.static_forces(aero.rho_kg_m3, um);
            let bf = buffeting_forces(&aero.section, aero.rho_kg_m3, um, u, w);
            aero.projection.add_node(
                node,
                crate::aero::SectionForces {
                    drag_n_per_m: st.drag_n_per_m + bf.drag_n_per_m,
                    lift_n_per_m: st.lift_n_per_m + bf.lift_n_per_m,
                    moment_nm_per_m: st.moment_nm_per_m + bf.moment_nm_per_m,
                },
                q,
            );
        }
        mean
    }

    /// Mean and along-wind turbulence at deck station x (for vehicles).
    pub(crate) fn point_at(&self, deck: &ModalDeck, x_m: f64, t: f64) -> (f64, f64) {
        let (j, s) = grid(self.t0_s, self.dt_s, self.steps(), t);
        let xs = &deck.x_m;
        let n = xs.len();
        let x = x_m.clamp(xs[0], xs[n - 1]);
        let k = xs.partition_point(|p| *p <= x).clamp(1, n - 1) - 1;
        let r = (x - xs[k]) / (xs[k + 1] - xs[k]);
        let nn = self.nodes;
        let val = |v: &[f64]| {
            let at = |step: usize| v[step * nn + k] + r * (v[step * nn + k + 1] - v[step * nn + k]);
            at(j) + s * (at(j + 1) - at(j))
        };
        (
            val(self.mean_mps),
            val(self.vehicle_u_mps.unwrap_or(self.u_mps)),
        )
    }
}

impl ModalWind {
    pub fn steps(&self) -> usize {
        self.mean_mps.len()
    }

    /// Project a nodal input on the modes at its own time grid.
    pub fn from_nodal(
        nodal: &NodalWind<'_>,
        aero: &DeckAero,
        deck: &ModalDeck,
    ) -> Result<Self, DynamicsError> {
        nodal.validate(deck)?;
        let (m, steps) = (deck.modes(), nodal.steps());
        let mut force = vec![0.0; steps * m];
        let mut mean = vec![0.0; steps];
        for s in 0..steps {
            let t = nodal.t0_s + s as f64 * nodal.dt_s;
            mean[s] = nodal.modal_force_at(aero, t, &mut force[s * m..(s + 1) * m]);
        }
        Ok(Self {
            t0_s: nodal.t0_s,
            dt_s: nodal.dt_s,
            modes: m,
            mean_mps: mean,
            force,
        })
    }

    pub fn validate(&self, deck: &ModalDeck) -> Result<(), DynamicsError> {
        if self.modes != deck.modes() {
            return Err(invalid(
                "modal wind modes",
                self.modes,
                &format!("the deck's {} modes", deck.modes()),
            ));
        }
        if !(self.dt_s > 0.0 && self.dt_s.is_finite() && self.t0_s.is_finite()) {
            return Err(invalid("modal wind dt_s", self.dt_s, "a finite step > 0"));
        }
        if self.steps() < 2 || self.force.len() != self.steps() * self.modes {
            return Err(invalid(
                "modal wind lengths",
                format!("{} means, {} forces", self.steps(), self.force.len()),
                "≥ 2 steps and steps × modes forces",
            ));
        }
        // Branch-free per chunk (vectorises; the 8-hour passage has 4.6 M forces), then the
        // first offender for the message.
        let finite = |v: &[f64]| {
            v.chunks(256)
                .all(|c| c.iter().fold(true, |ok, x| ok & x.is_finite()))
        };
        if !(finite(&self.mean_mps) && finite(&self.force))
            && let Some(v) = self
                .mean_mps
                .iter()
                .chain(&self.force)
                .find(|v| !v.is_finite())
        {
            return Err(invalid("modal wind", v, "finite values"));
        }
        Ok(())
    }

    /// Interpolated forces at t into `q`; returns Ū.
    #[inline(always)]
    pub(crate) fn modal_force_at(&self, t: f64, q: &mut [f64]) -> f64 {
        let (j, s) = grid(self.t0_s, self.dt_s, self.steps(), t);
        let m = self.modes;
        let (a, b) = (
            &self.force[j * m..(j + 1) * m],
            &self.force[(j + 1) * m..(j + 2) * m],
        );
        let q = &mut q[..m];
        for i in 0..m {
            q[i] = a[i] + s * (b[i] - a[i]);
        }
        self.mean_mps[j] + s * (self.mean_mps[j + 1] - self.mean_mps[j])
    }

    /// Grid row j, fraction s and interpolated Ū at t (Q(t) = (1 − s)Q_j + sQ_{j+1}).
    #[inline(always)]
    pub(crate) fn locate(&self, t: f64) -> (usize, f64, f64) {
        let (j, s) = grid(self.t0_s, self.dt_s, self.steps(), t);
        (
            j,
            s,
            self.mean_mps[j] + s * (self.mean_mps[j + 1] - self.mean_mps[j]),
        )
    }

    pub(crate) fn mean_at(&self, t: f64) -> f64 {
        let (j, s) = grid(self.t0_s, self.dt_s, self.steps(), t);
        self.mean_mps[j] + s * (self.mean_mps[j + 1] - self.mean_mps[j])
    }
}

impl WindInput<'_> {
    pub fn validate(&self, deck: &ModalDeck) -> Result<(), DynamicsError> {
        match self {
            WindInput::Nodal(n) => n.validate(deck),
            WindInput::Modal(m) => m.validate(deck),
        }
    }

    pub(crate) fn modal_force_at(&self, aero: &DeckAero, t: f64, q: &mut [f64]) -> f64 {
        match self {
            WindInput::Nodal(n) => n.modal_force_at(aero, t, q),
            WindInput::Modal(m) => m.modal_force_at(t, q),
        }
    }

    /// (Ū, u) at a deck point for the wind on vehicles; the modal input carries the mean only.
    pub(crate) fn point_at(&self, deck: &ModalDeck, x_m: f64, t: f64) -> (f64, f64) {
        match self {
            WindInput::Nodal(n) => n.point_at(deck, x_m, t),
            WindInput::Modal(m) => (m.mean_at(t), 0.0),
        }
    }
}
