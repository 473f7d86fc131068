//! A hurricane on the deck ([`Scene::sample_storm`], [`Scene::passage`],
//! [`Scene::hurricane_wind`]): a storm from the hazard, its passage Ū(t), θ(t) at deck height,
//! the non-stationary u, w at the deck nodes (evolutionary or uniformly modulated,
//! `[hurricanes] fluctuations`) and their projection on the modes ([`ModalWind`], built chunk
//! by chunk from the nodal record with exactly the projection of the nodal path). Skewed wind
//! by the cosine rule: the deck sees the normal components Ū|sin(θ − A)| and u|sin(θ − A)|,
//! and w (*assumed*; Scanlan 1993). With the fixed window the wind side is that of the
//! passage's peak normal component ([`storm_side`]); with windows set by the wind it follows
//! the wind ([`side_spans`]: it changes where the normal component passes through zero).

use super::Scene;
use crate::aero::WindSide;
use crate::dynamics::{ModalWind, NodalWind};
use crate::error::Result;
use crate::fields::hurricane::{Passage, Storm};
use crate::sampler::hazard::StormEvent;
use crate::study::fields::{HurricaneSettings, StormWindow};
use crate::vehicles::storm_traffic::StormTimeline;
use rand::Rng;

/// A hurricane's wind on the deck, projected on the modes.
#[derive(Debug, Clone)]
pub struct HurricaneWind {
    pub modal: ModalWind,
    pub side: WindSide,
    /// Peak mean speed normal to the deck (m/s).
    pub peak_normal_mps: f64,
}

/// Side of a passage's peak normal component: sin(θ − A) > 0 → wind from the right of +x,
/// blowing towards +y.
pub fn storm_side(passage: &Passage, bridge_axis_deg: f64) -> WindSide {
    let peak =
        passage
            .normal_speed_mps
            .iter()
            .enumerate()
            .fold(
                (0, f64::NEG_INFINITY),
                |m, (i, &v)| if v > m.1 { (i, v) } else { m },
            );
    side_at(passage, peak.0, bridge_axis_deg)
}

/// The side sample p's wind blows towards: sin(θ − A) ≥ 0 → towards +y ([`storm_side`]'s rule).
fn side_at(passage: &Passage, p: usize, bridge_axis_deg: f64) -> WindSide {
    if (passage.direction_deg[p] - bridge_axis_deg)
        .to_radians()
        .sin()
        >= 0.0
    {
        WindSide::TowardPositiveY
    } else {
        WindSide::TowardNegativeY
    }
}

/// A stretch of a passage with one wind side: solved from sample `first` to sample `last`
/// (the next stretch starts at `last`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SideSpan {
    pub side: WindSide,
    pub first: usize,
    pub last: usize,
}

/// The wind sides along a passage (METHOD.md §6, windows set by the wind): consecutive
/// stretches in which the normal component Ū sin(θ − A) keeps its sign, so the reversal at
/// the eye passage is counted, not folded onto one side. The side changes where the normal
/// component passes through zero, so the force ½ρŪ_n(Ū_n s + X) is continuous there. A
/// last stretch of a single sample (no duration) joins the one before. One stretch, the
/// whole passage, when the wind never crosses the axis.
pub fn side_spans(passage: &Passage, bridge_axis_deg: f64) -> Vec<SideSpan> {
    let n = passage.len();
    let mut out: Vec<SideSpan> = Vec::new();
    for p in 0..n {
        let side = side_at(passage, p, bridge_axis_deg);
        match out.last_mut() {
            Some(s) if s.side == side => s.last = p,
            Some(s) => {
                s.last = p;
                out.push(SideSpan {
                    side,
                    first: p,
                    last: p,
                });
            }
            None => out.push(SideSpan {
                side,
                first: p,
                last: p,
            }),
        }
    }
    if out.len() > 1 && out.last().is_some_and(|s| s.first == s.last) {
        out.pop();
        if let Some(s) = out.last_mut() {
            s.last = n - 1;
        }
    }
    out
}

impl Scene {
    fn hurricane_settings(&self) -> Result<&HurricaneSettings> {
        self.plan
            .hurricanes
            .as_ref()
            .ok_or_else(|| self.missing("hurricanes"))
    }

    /// One storm given that a storm occurs (7 draws; [`crate::sampler::hazard::HazardModel`]).
    pub fn sample_storm(&self, rng: &mut impl Rng) -> Result<StormEvent> {
        Ok(self.hurricane_settings()?.hazard.sample_storm(rng)?)
    }

    /// The passage of `storm` on the `[wind]` time grid over `duration_s` (default
    /// `[hurricanes] passage_duration_h`), centred on the closest approach.
    pub fn passage(&self, storm: &Storm, duration_s: Option<f64>) -> Result<Passage> {
        let h = self.hurricane_settings()?;
        let (_, w) = self.wind_settings()?;
        Ok(h.hazard
            .passage
            .passage(storm, duration_s.unwrap_or(h.passage_duration_s), w.dt_s)?)
    }

    /// The part of `storm` a run simulates (`[hurricanes] window`): the fixed passage, or the
    /// window set by the wind ([`crate::fields::hurricane::PassageModel::wind_window`]).
    /// `None`: the storm's wind never reaches the window threshold (everyday hours only).
    pub fn storm_passage(&self, storm: &Storm) -> Result<Option<Passage>> {
        let h = self.hurricane_settings()?;
        match h.window {
            StormWindow::Fixed => Ok(Some(self.passage(storm, None)?)),
            StormWindow::Wind { threshold_mps } => {
                let (_, w) = self.wind_settings()?;
                Ok(h.hazard.passage.wind_window(storm, threshold_mps, w.dt_s)?)
            }
        }
    }

    /// The wind sides along `passage`: one, of the peak normal component ([`storm_side`]),
    /// with the fixed window (the paper's set-up); following the wind ([`side_spans`]) with
    /// the window set by the wind.
    pub fn storm_sides(&self, passage: &Passage) -> Result<Vec<SideSpan>> {
        let h = self.hurricane_settings()?;
        let (site, _) = self.wind_settings()?;
        let axis = site.bridge_axis_deg;
        Ok(match h.window {
            StormWindow::Fixed => vec![SideSpan {
                side: storm_side(passage, axis),
                first: 0,
                last: passage.len().saturating_sub(1),
            }],
            StormWindow::Wind { .. } => side_spans(passage, axis),
        })
    }

    /// The traffic rules over a passage.
    pub fn storm_timeline(&self, passage: &Passage) -> Result<StormTimeline> {
        Ok(StormTimeline::new(
            passage,
            self.hurricane_settings()?.thresholds,
        ))
    }

    /// The passage's turbulence at the deck nodes, projected on the modes (module doc). Draws
    /// the fluctuations' phases from `rng` (u then w).
    pub fn hurricane_wind(&self, passage: &Passage, rng: &mut impl Rng) -> Result<HurricaneWind> {
        let (site, _) = self.wind_settings()?;
        self.hurricane_wind_on(passage, storm_side(passage, site.bridge_axis_deg), rng)
    }

    /// [`Self::hurricane_wind`] projected with the aerodynamics of wind side `side`.
    pub fn hurricane_wind_on(
        &self,
        passage: &Passage,
        side: WindSide,
        rng: &mut impl Rng,
    ) -> Result<HurricaneWind> {
        let h = self.hurricane_settings()?;
        let (site, w) = self.wind_settings()?;
        let steps = passage.len();
        let x_m = &self.deck.x_m;
        let n = x_m.len();
        let (mut u, mut wv) = (Vec::new(), Vec::new());
        // The wind the deck's buffeting forces see: admitted by the study's admittance
        // (fields/evolutionary.rs; the modal path's forcing has the same in its table). No
        // vehicle feels this field (the modal input gives vehicles the mean only).
        let admittance = self
            .plan
            .aero
            .as_ref()
            .map_or(crate::aero::Admittance::QuasiSteady, |a| a.admittance);
        let mut turbulence = w.passage_turbulence(h.fluctuations);
        turbulence.admittance = (admittance, self.deck.width_m);
        turbulence.sample(
            x_m,
            &passage.mean_speed_mps,
            passage.dt_s,
            rng,
            &mut u,
            &mut wv,
        )?;
        h.hazard
            .passage
            .scale_turbulence(passage, w.turbulence.z0_m, &mut u);
        h.hazard
            .passage
            .scale_turbulence(passage, w.turbulence.z0_m, &mut wv);
        let aero = self.deck_aero(side)?;
        // Project chunk by chunk: time-major nodal buffers of `chunk` steps.
        let m = self.deck.modes();
        let chunk = 2048.min(steps);
        let mut force = Vec::with_capacity(steps * m);
        let mut mean = Vec::with_capacity(steps);
        let (mut cm, mut cu, mut cw) = (
            vec![0.0; chunk * n],
            vec![0.0; chunk * n],
            vec![0.0; chunk * n],
        );
        let mut p0 = 0;
        while p0 < steps {
            let mut p1 = (p0 + chunk).min(steps);
            if steps - p1 == 1 {
                p1 = steps; // no one-step chunk at the end
            }
            let len = p1 - p0;
            for buf in [&mut cm, &mut cu, &mut cw] {
                buf.resize(len * n, 0.0);
            }
            for p in p0..p1 {
                let normal = passage.normal_speed_mps[p];
                let along = (passage.direction_deg[p] - site.bridge_axis_deg)
                    .to_radians()
                    .sin()
                    .abs();
                for j in 0..n {
                    let k = (p - p0) * n + j;
                    cm[k] = normal;
                    cu[k] = u[j * steps + p] * along;
                    cw[k] = wv[j * steps + p];
                }
            }
            let nodal = NodalWind {
                t0_s: passage.time_s(p0),
                dt_s: passage.dt_s,
                nodes: n,
                mean_mps: &cm,
                u_mps: &cu,
                w_mps: &cw,
                vehicle_u_mps: None,
            };
            let part = ModalWind::from_nodal(&nodal, aero, &self.deck)?;
            force.extend_from_slice(&part.force);
            mean.extend_from_slice(&part.mean_mps);
            p0 = p1;
        }
        Ok(HurricaneWind {
            modal: ModalWind {
                t0_s: passage.start_s,
                dt_s: passage.dt_s,
                modes: m,
                mean_mps: mean,
                force,
            },
            side,
            peak_normal_mps: passage
                .normal_speed_mps
                .iter()
                .copied()
                .fold(f64::NEG_INFINITY, f64::max),
        })
    }
}
