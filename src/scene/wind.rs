//! The stationary wind at the deck ([`Scene::stationary_field`], [`StationaryField::sample_into`]):
//! u, w at the deck nodes of the modal deck (Deodatis 1996 with the Davenport coherence,
//! METHOD.md §5), mean speed normal to the deck, on the `[wind]` time grid. The record is at
//! least `wind.everyday_duration_s` long (one 10-min everyday state), so its lowest frequency
//! line is that of the everyday record whatever the simulation's length. An admittance other
//! than quasi-steady scales the factor, H̃(n) = |χ(n)| H(n) ([`crate::fields::stationary::AdmittedSpectra`]), so the
//! buffeting forces computed quasi-steadily from ũ, w̃ have the spectra |χ|²S (*assumed*: one
//! χ, of the lift, for all three forces; Davenport 1962 practice). The admittance belongs to the
//! deck's forces, not to the wind a vehicle feels: the record then also carries the unadmitted
//! u, drawn with the **same phases** ([`WindRecord::vehicle_u_mps`]), which the vehicles' wind
//! loads use (aero/vehicle_wind.rs, dynamics/coupled.rs). Quasi-steady: one u, draws and
//! results as before.

use super::Scene;
use crate::aero::{Admittance, WindSide};
use crate::dynamics::{NodalWind, WindInput};
use crate::error::Result;
use crate::fields::FieldError;
use crate::fields::csd::{SpectralFactor, SynthesisGrid, SynthesisWorkspace, Synthesizer};
use crate::fields::spectra::Component;
use crate::fields::stationary::PointSpectra;
use crate::study::fields::{Site, WindSettings};
use rand::Rng;

/// A stationary wind record at the deck nodes, time-major `[step * nodes + node]` (m/s): the
/// mean speed normal to the deck and the turbulence u (its normal component) and w.
#[derive(Debug, Clone, PartialEq)]
pub struct WindRecord {
    pub t0_s: f64,
    pub dt_s: f64,
    pub nodes: usize,
    pub side: WindSide,
    pub speed_mps: f64,
    pub mean_mps: Vec<f64>,
    pub u_mps: Vec<f64>,
    pub w_mps: Vec<f64>,
    /// The unadmitted u the vehicles feel, same layout, drawn with the phases of `u_mps`;
    /// empty when the admittance is quasi-steady (then `u_mps` is that u).
    pub vehicle_u_mps: Vec<f64>,
}

impl WindRecord {
    pub fn steps(&self) -> usize {
        self.mean_mps.len() / self.nodes.max(1)
    }

    /// The solver's view of the record.
    pub fn input(&self) -> WindInput<'_> {
        WindInput::Nodal(NodalWind {
            t0_s: self.t0_s,
            dt_s: self.dt_s,
            nodes: self.nodes,
            mean_mps: &self.mean_mps,
            u_mps: &self.u_mps,
            w_mps: &self.w_mps,
            vehicle_u_mps: (!self.vehicle_u_mps.is_empty()).then_some(&self.vehicle_u_mps[..]),
        })
    }

    /// u at node j over the record (m/s).
    pub fn u_at_node(&self, j: usize) -> Vec<f64> {
        self.u_mps
            .iter()
            .skip(j)
            .step_by(self.nodes)
            .copied()
            .collect()
    }
}

/// A stationary wind state at the deck nodes: synthesiser and the two factorisations, built
/// once per mean speed (a wind-speed bin of the damage library) and shared by `&`.
pub struct StationaryField {
    synth: Synthesizer,
    factor_u: SpectralFactor,
    factor_w: SpectralFactor,
    /// The unadmitted factor of u for the vehicles (`None` when quasi-steady).
    factor_vehicle_u: Option<SpectralFactor>,
    pub speed_mps: f64,
    pub side: WindSide,
    pub admittance: Admittance,
    nodes: usize,
}

/// Scratch of [`StationaryField::sample_into`]: the synthesiser's and the point-major buffers.
pub struct StationaryWorkspace {
    inner: SynthesisWorkspace,
    u: Vec<f64>,
    w: Vec<f64>,
    vehicle_u: Vec<f64>,
}

impl StationaryField {
    pub fn grid(&self) -> &SynthesisGrid {
        self.synth.grid()
    }

    pub fn workspace(&self) -> StationaryWorkspace {
        let n = self.nodes * self.synth.grid().steps;
        StationaryWorkspace {
            inner: self.synth.workspace(),
            u: vec![0.0; n],
            w: vec![0.0; n],
            vehicle_u: if self.factor_vehicle_u.is_some() {
                vec![0.0; n]
            } else {
                Vec::new()
            },
        }
    }

    /// The exact ensemble variance of u (`Component::U`) or w at deck node j (m²/s²) of this
    /// synthesis (its discretisation of ∫|χ|²S dn; [`Synthesizer::ensemble_covariance`]).
    pub fn ensemble_variance(&self, component: Component, node: usize) -> f64 {
        let f = match component {
            Component::U => &self.factor_u,
            Component::W => &self.factor_w,
        };
        self.synth.ensemble_covariance(f, node, node)
    }

    /// An empty record of the right size.
    pub fn record(&self) -> WindRecord {
        let n = self.nodes * self.synth.grid().steps;
        WindRecord {
            t0_s: 0.0,
            dt_s: self.synth.grid().dt_s,
            nodes: self.nodes,
            side: self.side,
            speed_mps: self.speed_mps,
            mean_mps: vec![self.speed_mps; n],
            u_mps: vec![0.0; n],
            w_mps: vec![0.0; n],
            vehicle_u_mps: if self.factor_vehicle_u.is_some() {
                vec![0.0; n]
            } else {
                Vec::new()
            },
        }
    }

    /// One sample starting at `t0_s` into `out` (allocation-free; u and w from independent
    /// phases, u first). With an admittance, the vehicles' unadmitted u is synthesised with
    /// the phases of the admitted u (no further draws: the stream is that of quasi-steady).
    pub fn sample_into(
        &self,
        t0_s: f64,
        rng: &mut impl Rng,
        ws: &mut StationaryWorkspace,
        out: &mut WindRecord,
    ) -> Result<()> {
        let (n, steps) = (self.nodes, self.synth.grid().steps);
        self.synth
            .sample(&self.factor_u, rng, &mut ws.inner, &mut ws.u)?;
        if let Some(f) = &self.factor_vehicle_u {
            if out.vehicle_u_mps.len() != n * steps {
                return Err(FieldError::Buffer {
                    name: "vehicle wind record",
                    len: out.vehicle_u_mps.len(),
                    expected: n * steps,
                }
                .into());
            }
            ws.vehicle_u.resize(n * steps, 0.0);
            self.synth
                .resynthesise(f, &mut ws.inner, &mut ws.vehicle_u)?;
        }
        self.synth
            .sample(&self.factor_w, rng, &mut ws.inner, &mut ws.w)?;
        if out.mean_mps.len() != n * steps || out.u_mps.len() != n * steps {
            return Err(FieldError::Buffer {
                name: "wind record",
                len: out.u_mps.len(),
                expected: n * steps,
            }
            .into());
        }
        out.t0_s = t0_s;
        out.side = self.side;
        out.speed_mps = self.speed_mps;
        out.mean_mps.fill(self.speed_mps);
        for j in 0..n {
            for p in 0..steps {
                out.u_mps[p * n + j] = ws.u[j * steps + p];
                out.w_mps[p * n + j] = ws.w[j * steps + p];
            }
        }
        if self.factor_vehicle_u.is_some() {
            for j in 0..n {
                for p in 0..steps {
                    out.vehicle_u_mps[p * n + j] = ws.vehicle_u[j * steps + p];
                }
            }
        } else {
            out.vehicle_u_mps.clear();
        }
        Ok(())
    }
}

impl Scene {
    pub(super) fn wind_settings(&self) -> Result<(&Site, &WindSettings)> {
        match (&self.plan.site, &self.plan.wind) {
            (Some(s), Some(w)) => Ok((s, w)),
            (None, _) => Err(self.missing("site")),
            (_, None) => Err(self.missing("wind")),
        }
    }

    /// A stationary wind state of mean speed `speed_mps` (deck height, normal to the deck,
    /// blowing towards `side`) for records of at least `duration_s` (and at least the
    /// everyday record length), at the deck nodes.
    pub fn stationary_field(
        &self,
        speed_mps: f64,
        duration_s: f64,
        side: WindSide,
    ) -> Result<StationaryField> {
        let (_, w) = self.wind_settings()?;
        let admittance = self
            .plan
            .aero
            .as_ref()
            .map_or(Admittance::QuasiSteady, |a| a.admittance);
        let steps = ((duration_s.max(w.everyday_duration_s) / w.dt_s).ceil() as usize + 2).max(2);
        let grid = SynthesisGrid::new(w.dt_s, steps, w.cutoff_hz, None)?;
        let x_m = &self.deck.x_m;
        let synth = Synthesizer::new(grid, x_m.len(), w.nodes_per_decade)?;
        crate::fields::positive("mean wind speed (m/s)", speed_mps)?;
        let spectra = |component| {
            PointSpectra {
                x_m,
                turbulence: w.turbulence,
                component,
                speed_mps,
            }
            .admitted(admittance, self.deck.width_m)
        };
        let factor_u = synth.factor(&spectra(Component::U))?;
        let factor_w = synth.factor(&spectra(Component::W))?;
        let factor_vehicle_u = (admittance != Admittance::QuasiSteady)
            .then(|| {
                synth.factor(&PointSpectra {
                    x_m,
                    turbulence: w.turbulence,
                    component: Component::U,
                    speed_mps,
                })
            })
            .transpose()?;
        Ok(StationaryField {
            synth,
            factor_u,
            factor_w,
            factor_vehicle_u,
            speed_mps,
            side,
            admittance,
            nodes: x_m.len(),
        })
    }
}
