//! The physics study's simulators on the study's bridge (issue #6): the everyday damage library's
//! cells and the hurricanes, solved on the [`Scene`] with the coupled solver (METHOD.md §2, §4)
//! and the wind-only passage solver, their detail stresses rainflow-counted on the fly.
//!
//! * **Crossing cell** ([`Simulator::crossing`]): a road surface of the cell's roughness
//!   (paper eq. 5), one vehicle of the cell's class at the cell's speed in the cell's lane with a
//!   gross weight drawn from its class (within the sample's gross-weight stratum), in a
//!   stationary wind of the bin's centre speed normal to the deck (towards +y, *assumed*: the side changes the sign of the static wind stress, not
//!   the ranges to first order); the same wind record over the same interval is solved again
//!   without the vehicle, so the cell's increment is that of the vehicle alone (library.rs).
//! * **Wind cell** ([`Simulator::wind_record`]): the coupled solver without vehicles on a record
//!   of the bin's speed (bridge in static equilibrium under the mean wind at the start).
//! * **Storm** ([`StormSolver::solve`]): the storm's passage at the site (Holland 1980, METHOD.md
//!   §5–§6), its non-stationary buffeting forces synthesised directly in modal coordinates
//!   ([`solve_modal_passage`], with the deck's aerodynamic admittance in the factor of every
//!   speed node, `dynamics::modal_wind` module doc; the nodal path of
//!   [`Scene::hurricane_wind`] when the deck has full aeroelastic coupling) and the wind-only passage
//!   solver over the whole window (the vehicles let through in its open and restricted hours are added
//!   by the physics model from the library, at the wind bin of each step). The window is the
//!   study's (`[hurricanes] window`, [`Scene::storm_passage`]): fixed, one wind side; or set by
//!   the wind, solved stretch by stretch of one wind side ([`Scene::storm_sides`]), a forcing
//!   per side drawn over the whole window, into one sink in time order (METHOD.md §6).
//!
//! Stress cycles go to a [`SpectrumSink`] (`fatigue::sinks`): rainflow per detail into
//! geometric range bins; its doc states the binning error. Nothing is dropped.

use super::library::{CrossingCell, CrossingSample, Layout, RoadLevel, Simulator, WeightStratum};
use super::physics::{StormResponse, StormSolver};
use super::presence::{Gate, PresenceCell, PresenceSample};

use crate::aero::{Admittance, Coupling, WindSide};
use crate::dynamics::modal_wind::SpeedModel;
use crate::dynamics::{
    ForcingSettings, HurricaneForcing, ModalPassage, PassageOptions, PassageWorkspace,
    SolverOptions, solve_modal_span, solve_passage, synthesise_modal_passage,
};
use crate::fatigue::sinks::SpectrumSink;
use crate::fatigue::spectrum::Spectrum;
use crate::fields::csd::SynthesisGrid;
use crate::fields::hurricane::{Passage, WINDOW_SEARCH_S};
use crate::fields::road::{RoadSynthesizer, RoadWorkspace};
use crate::random::StreamRng;
use crate::sampler::hazard::StormEvent;
use crate::scene::{Scene, StationaryField};
use crate::study::fields::{Fluctuations, StormWindow};
use crate::{Error, Result};
use std::sync::{Arc, Mutex};

/// The library's and the storms' simulations on one scene.
pub struct SceneSimulator<'s> {
    scene: &'s Scene,
    /// One stationary wind state per wind bin (its centre speed), factorised once; None for
    /// a bin at 0 m/s (still air).
    fields: Vec<Option<StationaryField>>,
    /// One road generator per road level.
    roads: Vec<RoadSynthesizer>,
    /// Deck detail index of each study detail (the spectra are returned in study order).
    order: Vec<usize>,
    /// The modal storm forcings by window samples and wind side, built on first use (one
    /// length with the fixed window; one per window length in use with windows set by the
    /// wind).
    forcing: Mutex<Vec<(usize, WindSide, Arc<HurricaneForcing>)>>,
    /// Passage buffers per wind side (some 50 MB per 8 h each), reused from storm to storm: at
    /// most one per thread and side is kept; one of another length is replaced. Every buffer
    /// is overwritten before it is read, so which one a storm gets does not change its result.
    workspaces: [Mutex<Vec<PassageWorkspace>>; 2],
}

/// Highest deck-height mean speed a storm forcing covers (m/s): above a category-5 storm's
/// (85 m/s at 10 m, ~1.15 × that at 50 m over water).
pub const STORM_FORCING_MAX_MPS: f64 = 110.0;

impl<'s> SceneSimulator<'s> {
    /// The scene the simulations run on.
    pub fn scene(&self) -> &'s Scene {
        self.scene
    }

    /// Factorise the wind states of `layout`'s bins (records long enough for the slowest
    /// crossing and for `wind_record_s`) and build the road generators of its levels.
    pub fn new(
        scene: &'s Scene,
        layout: &Layout,
        wind_record_s: f64,
        order: Vec<usize>,
    ) -> Result<Self> {
        let slowest = layout
            .classes
            .iter()
            .flat_map(|c| c.speeds_mps.iter().copied())
            .fold(f64::INFINITY, f64::min);
        let longest_wheelbase = scene.longest_wheelbase_m();
        let trip_s =
            (scene.deck.length_m() + longest_wheelbase + 2.0 * scene.plan.approach_m) / slowest;
        let record_s = trip_s.max(wind_record_s);
        let fields = layout
            .wind
            .centres_mps
            .iter()
            .map(|&u| {
                (u > 0.0)
                    .then(|| scene.stationary_field(u, record_s, WindSide::TowardPositiveY))
                    .transpose()
            })
            .collect::<Result<Vec<_>>>()?;
        let roads = layout
            .roads
            .iter()
            .map(|r| road_synthesizer(scene, r))
            .collect::<Result<Vec<_>>>()?;
        Ok(Self {
            scene,
            fields,
            roads,
            order,
            forcing: Mutex::new(Vec::new()),
            workspaces: [Mutex::new(Vec::new()), Mutex::new(Vec::new())],
        })
    }

    /// Steps of the bridge solve for `duration_s` from `t0_s` with the given runs (none: wind only).
    fn solve_record(
        &self,
        runs: &[crate::dynamics::VehicleRun<'_>],
        roads: &[crate::dynamics::RoadTrack],
        record: Option<&crate::scene::WindRecord>,
        t0_s: f64,
        duration_s: f64,
    ) -> Result<(Vec<Spectrum>, u64)> {
        let mut sink = SpectrumSink::new(self.scene.deck.details());
        let report = self.scene.solve(
            runs,
            roads,
            record,
            t0_s,
            duration_s,
            SolverOptions::default(),
            &mut sink,
            |_| {},
        )?;
        Ok((self.in_study_order(sink.finish()), report.steps))
    }

    /// Passage buffers of `side` for `forcing`'s grid: a kept one (of that length if there is
    /// one, else refitted to it with its allocations reused), or new.
    fn take_workspace(&self, side: WindSide, forcing: &HurricaneForcing) -> PassageWorkspace {
        let steps = forcing.grid().steps;
        let pool = &self.workspaces[usize::from(side == WindSide::TowardNegativeY)];
        let kept =
            pool.lock()
                .ok()
                .and_then(|mut p| match p.iter().position(|w| w.steps() == steps) {
                    Some(k) => Some(p.swap_remove(k)),
                    None => p.pop(),
                });
        match kept {
            Some(mut ws) => {
                forcing.refit_workspace(&mut ws);
                ws
            }
            None => forcing.passage_workspace(),
        }
    }

    fn return_workspace(&self, side: WindSide, ws: PassageWorkspace) {
        let pool = &self.workspaces[usize::from(side == WindSide::TowardNegativeY)];
        if let Ok(mut p) = pool.lock() {
            p.push(ws);
        }
    }

    /// The modal storm forcing of `side` on the grid of `passage` (built once per passage
    /// length and side), or `None` when the deck needs the nodal path.
    fn storm_forcing(
        &self,
        passage: &Passage,
        side: WindSide,
    ) -> Result<Option<Arc<HurricaneForcing>>> {
        let scene = self.scene;
        let aero = scene.deck_aero(side)?;
        let admittance = scene
            .plan
            .aero
            .as_ref()
            .map_or(Admittance::QuasiSteady, |a| a.admittance);
        if !modal_storm_path(scene, side)? {
            return Ok(None);
        }
        let steps = passage.len();
        let find = |v: &[(usize, WindSide, Arc<HurricaneForcing>)]| {
            v.iter()
                .find(|(n, s, _)| *n == steps && *s == side)
                .map(|(_, _, f)| Arc::clone(f))
        };
        if let Some(f) = self.forcing.lock().ok().and_then(|v| find(&v)) {
            return Ok(Some(f));
        }
        let (wind, h) = (
            scene
                .plan
                .wind
                .as_ref()
                .ok_or_else(|| scene.missing("wind"))?,
            scene
                .plan
                .hurricanes
                .as_ref()
                .ok_or_else(|| scene.missing("hurricanes"))?,
        );
        // The fixed window keeps the power-of-two period; a window set by the wind, of any
        // length, is synthesised with its own length as the period when that is 5-smooth
        // (else the next 5-smooth length): an FFT of radices 2, 3, 5 with no padding, where
        // the next power of two would double the work for a window just past one.
        let period = match h.window {
            StormWindow::Fixed => None,
            StormWindow::Wind { .. } => Some(next_five_smooth(passage.len())),
        };
        let grid = SynthesisGrid::new(passage.dt_s, passage.len(), wind.cutoff_hz, period)?;
        let mut settings = ForcingSettings::new(grid);
        settings.nodes_per_decade = wind.nodes_per_decade;
        // The deck's admittance in every speed node's factor (|χ(n; U_κ)| H(n; U_κ)): the
        // storm's forces only; no vehicle sees this wind (the storm's vehicles come from the
        // library, whose records keep the unadmitted u for them, scene/wind.rs).
        settings.admittance = admittance;
        if h.fluctuations == Fluctuations::UniformlyModulated {
            settings.speed = SpeedModel::UniformlyModulated {
                reference_mps: STORM_FORCING_MAX_MPS,
            };
        }
        let forcing = HurricaneForcing::new(
            &scene.deck,
            aero,
            wind.turbulence,
            settings,
            STORM_FORCING_MAX_MPS,
        )?;
        // Built outside the lock; another thread may have built the same one meanwhile
        // (either copy is the same).
        let mut v = self
            .forcing
            .lock()
            .map_err(|_| Error::Usage("storm forcings could not be stored".into()))?;
        if let Some(f) = find(&v) {
            return Ok(Some(f));
        }
        let forcing = Arc::new(forcing);
        v.push((steps, side, Arc::clone(&forcing)));
        Ok(Some(forcing))
    }

    /// The (empty) spectra of a bridge at rest.
    fn still(&self) -> Vec<Spectrum> {
        self.in_study_order(SpectrumSink::new(self.scene.deck.details()).finish())
    }

    fn in_study_order(&self, mut spectra: Vec<Spectrum>) -> Vec<Spectrum> {
        self.order
            .iter()
            .map(|&d| std::mem::take(&mut spectra[d]))
            .collect()
    }
}

/// The road generator of a library road level: the study's `[road]` model (METHOD.md §1's
/// defaults without one) with φ(n0) of the level.
fn road_synthesizer(scene: &Scene, level: &RoadLevel) -> Result<RoadSynthesizer> {
    let mut model = match scene.plan.road {
        Some(r) => r,
        None => scene.road_model(crate::fields::road::RoadClass::Good),
    };
    model.roughness.phi_n0_m3 = level.phi_n0_m3;
    scene.road_synthesizer_for(model)
}

impl Simulator for SceneSimulator<'_> {
    fn crossing(
        &self,
        layout: &Layout,
        cell: &CrossingCell,
        weight: WeightStratum,
        rng: &mut StreamRng,
    ) -> Result<CrossingSample> {
        let scene = self.scene;
        let info = &layout.classes[cell.class];
        let class = scene
            .classes()
            .iter()
            .find(|c| c.name == info.name)
            .ok_or_else(|| {
                Error::Usage(format!(
                    "vehicle class `{}` is not in [vehicles]",
                    info.name
                ))
            })?;
        let speed = info.speeds_mps[cell.speed_bin];
        // Draws in a fixed order: gross weight (within the sample's stratum), road, wind.
        let weight_n = weight.draw(&class.gross_weight_n, rng);
        let vehicle = class.vehicle.scaled_to_gross_weight(weight_n)?;
        let synth = &self.roads[cell.road];
        let mut road_ws: RoadWorkspace = synth.workspace();
        let roads = scene.sample_roads(Some((synth, &mut road_ws)), rng)?;
        let mut run = scene.single_run(
            &vehicle,
            class.curves.as_ref(),
            cell.lane,
            speed,
            scene.plan.approach_m / speed,
        )?;
        let (t0, t1) = scene.trip_span(&run);
        let Some(field) = &self.fields[cell.wind_bin] else {
            // Still air: the bridge without the vehicle does not move.
            run.lane_y_m += scene.plan.wander.sample(rng);
            let (with_vehicle, steps) = self.solve_record(&[run], &roads, None, t0, t1 - t0)?;
            return Ok(CrossingSample {
                with_vehicle,
                wind_alone: self.still(),
                duration_s: t1 - t0,
                steps,
            });
        };
        let mut record = field.record();
        let mut ws = field.workspace();
        field.sample_into(t0, rng, &mut ws, &mut record)?;
        // Wander last, so a study without it keeps its draws.
        run.lane_y_m += scene.plan.wander.sample(rng);
        let (with_vehicle, steps_a) =
            self.solve_record(&[run], &roads, Some(&record), t0, t1 - t0)?;
        let (wind_alone, steps_b) = self.solve_record(&[], &roads, Some(&record), t0, t1 - t0)?;
        Ok(CrossingSample {
            with_vehicle,
            wind_alone,
            duration_s: t1 - t0,
            steps: steps_a + steps_b,
        })
    }

    fn wind_record(
        &self,
        wind_mps: f64,
        duration_s: f64,
        rng: &mut StreamRng,
    ) -> Result<(Vec<Spectrum>, u64)> {
        if wind_mps == 0.0 {
            return Ok((self.still(), 0));
        }
        let field = self
            .fields
            .iter()
            .flatten()
            .find(|f| f.speed_mps == wind_mps)
            .ok_or_else(|| {
                Error::Usage(format!("no wind state at {wind_mps} m/s in the library"))
            })?;
        let mut record = field.record();
        let mut ws = field.workspace();
        field.sample_into(0.0, rng, &mut ws, &mut record)?;
        self.solve_record(&[], &[], Some(&record), 0.0, duration_s)
    }

    /// A multiple-presence window (`presence` module): arrivals over [0, W + T] at the cell's
    /// flow on every lane, then a road surface of the cell's level (draws in that order); the
    /// window solved in still air with every vehicle, and each vehicle whose trip reaches the
    /// counted interval [W, W + T] solved alone on the same road; both counted over [W, W + T].
    fn presence_window(
        &self,
        layout: &Layout,
        cell: &PresenceCell,
        rng: &mut StreamRng,
    ) -> Result<PresenceSample> {
        let scene = self.scene;
        let p = layout.presence.as_ref().ok_or_else(|| {
            Error::Usage("the library layout has no multiple-presence cells".into())
        })?;
        let (from_s, to_s) = (p.warm_up_s, p.warm_up_s + p.counted_s);
        let arrivals = scene.traffic_window(p.flow_levels_vph[cell.level], to_s, rng)?;
        let synth = &self.roads[cell.road];
        let mut road_ws: RoadWorkspace = synth.workspace();
        let roads = scene.sample_roads(Some((synth, &mut road_ws)), rng)?;
        let vehicles = scene.arrival_vehicles(&arrivals)?;
        let runs = scene.arrival_runs(&arrivals, &vehicles, false)?;
        let gated = |runs: &[crate::dynamics::VehicleRun<'_>], t0: f64, t1: f64| {
            let mut gate = Gate {
                from_s,
                to_s,
                sink: SpectrumSink::new(scene.deck.details()),
            };
            let report = scene.solve(
                runs,
                &roads,
                None,
                t0,
                t1 - t0,
                SolverOptions::default(),
                &mut gate,
                |_| {},
            )?;
            Ok::<_, Error>((self.in_study_order(gate.sink.finish()), report.steps))
        };
        let details = self.order.len();
        if runs.is_empty() {
            return Ok(PresenceSample {
                together: self.still(),
                alone: self.still(),
                counted_s: p.counted_s,
                vehicles: 0,
                steps: 0,
            });
        }
        let start = runs
            .iter()
            .map(|r| scene.trip_span(r).0)
            .fold(f64::INFINITY, f64::min);
        let (together, mut steps) = gated(&runs, start, to_s)?;
        let mut alone_parts: Vec<Vec<Spectrum>> = vec![Vec::new(); details];
        for run in &runs {
            let (t0, t1) = scene.trip_span(run);
            if t1 < from_s || t0 > to_s {
                continue;
            }
            let (spectra, n) = gated(std::slice::from_ref(run), t0, t1.min(to_s))?;
            steps += n;
            for (part, s) in alone_parts.iter_mut().zip(spectra) {
                part.push(s);
            }
        }
        let alone = alone_parts
            .iter()
            .map(|parts| Spectrum::weighted_union(parts.iter().map(|s| (1.0, s))))
            .collect();
        Ok(PresenceSample {
            together,
            alone,
            counted_s: p.counted_s,
            vehicles: runs.len() as u32,
            steps,
        })
    }
}

impl StormSolver for SceneSimulator<'_> {
    fn solve(&self, event: &StormEvent, rng: &mut StreamRng) -> Result<StormResponse> {
        let scene = self.scene;
        let Some(passage) = scene.storm_passage(&event.storm)? else {
            // Below the window threshold throughout: every hour is an everyday hour.
            let h = scene
                .plan
                .hurricanes
                .as_ref()
                .ok_or_else(|| scene.missing("hurricanes"))?;
            let model = &h.hazard.passage;
            let peak =
                model.deck_factor() * model.peak_surface_speed(&event.storm, WINDOW_SEARCH_S);
            return Ok(StormResponse {
                passage: Passage {
                    dt_s: 1.0,
                    start_s: 0.0,
                    speed_10m_1min_mps: Vec::new(),
                    mean_speed_mps: Vec::new(),
                    direction_deg: Vec::new(),
                    normal_speed_mps: Vec::new(),
                },
                wind_only: self.still(),
                steps: 0,
                peak_deck_mps: peak,
            });
        };
        let spans = scene.storm_sides(&passage)?;
        // The sides in order of first appearance; each side's forcing is drawn once over the
        // whole window (so one side: exactly the fixed-side passage), then the stretches are
        // solved in time order into one sink.
        let mut sides: Vec<WindSide> = Vec::new();
        for s in &spans {
            if !sides.contains(&s.side) {
                sides.push(s.side);
            }
        }
        let mut sink = SpectrumSink::new(scene.deck.details());
        let mut forcings = Vec::with_capacity(sides.len());
        for &side in &sides {
            match self.storm_forcing(&passage, side)? {
                Some(f) if forcing_fits(&f, &passage) => forcings.push(f),
                _ => break,
            }
        }
        let mut steps = 0;
        if forcings.len() == sides.len() {
            let setups = sides
                .iter()
                .zip(&forcings)
                .map(|(&side, forcing)| {
                    Ok(ModalPassage {
                        deck: &scene.deck,
                        aero: scene.deck_aero(side)?,
                        forcing,
                        options: PassageOptions::default(),
                    })
                })
                .collect::<Result<Vec<_>>>()?;
            let mut wss = Vec::with_capacity(sides.len());
            for (&side, setup) in sides.iter().zip(&setups) {
                let mut ws = self.take_workspace(side, setup.forcing);
                synthesise_modal_passage(setup, &passage, rng, &mut ws)?;
                if let (Some(h), Some(w)) = (&scene.plan.hurricanes, &scene.plan.wind) {
                    h.hazard.passage.scale_turbulence(
                        &passage,
                        w.turbulence.z0_m,
                        ws.fluctuations_mut(),
                    );
                }
                wss.push(ws);
            }
            for span in &spans {
                let k = sides.iter().position(|&s| s == span.side).unwrap_or(0);
                let r = solve_modal_span(
                    &setups[k],
                    &wss[k],
                    passage.time_s(span.first),
                    (span.last - span.first) as f64 * passage.dt_s,
                    &mut sink,
                )?;
                steps += r.steps;
            }
            for (&side, ws) in sides.iter().zip(wss) {
                self.return_workspace(side, ws);
            }
        } else {
            // The nodal path: one turbulence field at the deck nodes (the same phases for
            // every side), projected with each side's aerodynamics.
            let start = rng.clone();
            let mut winds = Vec::with_capacity(sides.len());
            for &side in &sides {
                *rng = start.clone();
                winds.push(scene.hurricane_wind_on(&passage, side, rng)?);
            }
            for span in &spans {
                let k = sides.iter().position(|&s| s == span.side).unwrap_or(0);
                let wind = &winds[k];
                let r = solve_passage(
                    &scene.deck,
                    scene.deck_aero(wind.side)?,
                    &wind.modal,
                    passage.time_s(span.first),
                    (span.last - span.first) as f64 * passage.dt_s,
                    PassageOptions::default(),
                    &mut sink,
                )?;
                steps += r.steps;
            }
        }
        let peak_deck_mps = passage.mean_speed_mps.iter().copied().fold(0.0, f64::max);
        Ok(StormResponse {
            passage,
            wind_only: self.in_study_order(sink.finish()),
            steps,
            peak_deck_mps,
        })
    }
}

/// Whether the storms of `scene` with wind side `side` take the modal path (the buffeting
/// forces synthesised in modal coordinates, [`HurricaneForcing`], with the deck's
/// aerodynamic admittance in its factors): every deck but one with full aeroelastic coupling,
/// which needs the nodal path ([`Scene::hurricane_wind_on`], admitted the same way).
pub fn modal_storm_path(scene: &Scene, side: WindSide) -> Result<bool> {
    Ok(scene.deck_aero(side)?.coupling() != Some(Coupling::Full))
}

/// The smallest n ≥ `len` with no prime factor above 5.
fn next_five_smooth(len: usize) -> usize {
    let smooth = |mut n: usize| {
        for p in [2, 3, 5] {
            while n.is_multiple_of(p) {
                n /= p;
            }
        }
        n == 1
    };
    (len.max(1)..).find(|&n| smooth(n)).unwrap_or(len)
}

/// The forcing was built on this passage's grid and covers its speeds.
fn forcing_fits(forcing: &HurricaneForcing, passage: &Passage) -> bool {
    let peak = passage.mean_speed_mps.iter().copied().fold(0.0, f64::max);
    forcing.grid().steps == passage.len()
        && forcing.grid().dt_s == passage.dt_s
        && peak <= STORM_FORCING_MAX_MPS
}

#[cfg(test)]
mod tests {
    use super::next_five_smooth;

    /// 7200 = 2⁵3²5² stays; 7 · 7200 = 50,400 has the factor 7, next 5-smooth 50,625 = 3⁴5⁴;
    /// 2¹⁷ + 1 goes to 131,220 = 2²3⁸5.
    #[test]
    fn five_smooth_lengths() {
        assert_eq!(next_five_smooth(7200), 7200);
        assert_eq!(next_five_smooth(50_400), 50_625);
        assert_eq!(next_five_smooth(131_073), 131_220);
        assert_eq!(next_five_smooth(1), 1);
        assert_eq!(next_five_smooth(7), 8);
    }
}
