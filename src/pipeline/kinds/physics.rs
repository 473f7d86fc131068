//! The physics-driven life-cycle study (issue #6; METHOD.md §0, §6, §7, §10): everyday traffic
//! and wind from the damage library, hurricanes solved in time one by one, corrosion ageing every
//! detail, several details judged together.
//!
//! Year y of a realisation, detail d, in a scenario with stress factor k = e·a_d(y)/γ_d(y)
//! (stress-model error × corrosion amplification over the fatigue-strength factor, METHOD.md §9)
//! and S-N stage s_d(y):
//!
//! ```text
//! D_y = N_y [D(U⁺_{r(y)}) − D(U⁻_{r(y)})](k) + H_y D(W)(k) + Σ_{storms in y} D_storm(k)
//! ```
//!
//! N_y crossings of the year (ADT × days × growth), U± the exposure-weighted crossing spectra of
//! road level r(y) (with the vehicle, and the same wind alone), H_y the hours of everyday wind
//! (the year minus its storm windows) and W the climate-weighted wind-only spectrum per hour. A
//! storm contributes its wind-only passage (solved in time) plus the crossing increments of the
//! vehicles let through in its open and restricted hours (evacuation factor applied), at the wind
//! bin of each step. Every term is a rainflow spectrum judged with that year's curve and stress
//! factor, so the damage is exact for any S-N curve (`fatigue::spectrum`).
//!
//! Scenarios share every draw (common random numbers): `all`; `no_hurricanes` (storms dropped);
//! `no_corrosion` (no section loss, no fatigue-strength loss); `no_hurricanes_no_corrosion`.
//! Details are judged separately and as a series system (the first detail to fail): given the
//! load path their resistances are independent, so the system's conditional failure probability
//! is 1 − Πᵢ(1 − pᵢ), evaluated in log space (`lifecycle::system::series_pf`).

use super::library::Library;
use super::runner::{RealisationModel, StopRule, Table, TailSums};
use crate::fatigue::corrosion::{
    CategoryMigration, Exposure, Orientation, Penetration, Plate, Response, Section,
};
use crate::fatigue::sn::{SnCurve, TailRule};
use crate::fatigue::spectrum::{ScaledDamage, Spectrum};
use crate::fields::hurricane::{Passage, TrafficThresholds};
use crate::lifecycle::loads::AnnualLoad;
use crate::lifecycle::path::{Life, cumulative_damage, life_to_horizon};
use crate::lifecycle::system::series_pf;
use crate::lifecycle::{Ageing, ConditionalModel, EstimatorSums, YearState};
use crate::random::{Purpose, Seeds, StreamRng};
use crate::sampler::hazard::{HazardModel, StormEvent};
use crate::sampler::resistance::Resistance;
use crate::sampler::traffic::TrafficDraw;
use crate::study::Plan;
use crate::study::lifecycle::Detail;
use crate::study::vehicles::StormTraffic;
use crate::vehicles::storm_traffic::StormTimeline;
use crate::{Error, Result};
use arrow_array::RecordBatch;
use arrow_schema::ArrowError;

/// Hours in a year.
pub const HOURS_PER_YEAR: f64 = 8760.0;

/// The scenarios every physics study reports (names as written to `reliability.parquet`).
pub const SCENARIOS: [Scenario; 4] = [
    Scenario {
        name: "all",
        hurricanes: true,
        corrosion: true,
    },
    Scenario {
        name: "no_hurricanes",
        hurricanes: false,
        corrosion: true,
    },
    Scenario {
        name: "no_corrosion",
        hurricanes: true,
        corrosion: false,
    },
    Scenario {
        name: "no_hurricanes_no_corrosion",
        hurricanes: false,
        corrosion: false,
    },
];

/// Which effects a scenario includes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Scenario {
    pub name: &'static str,
    pub hurricanes: bool,
    pub corrosion: bool,
}

/// One storm solved in time: the passage (for the traffic rules and wind bins) and, per detail,
/// the rainflow spectrum of the wind-only response over the whole passage window.
#[derive(Debug, Clone)]
pub struct StormResponse {
    pub passage: Passage,
    pub wind_only: Vec<Spectrum>,
    pub steps: u64,
    /// The storm's peak deck-height mean Ū at the site (m/s), also when it has no window.
    pub peak_deck_mps: f64,
}

/// What solves storms: the wind-only passage on the study's bridge.
pub trait StormSolver: Sync {
    fn solve(&self, event: &StormEvent, rng: &mut StreamRng) -> Result<StormResponse>;
}

/// The ageing of one detail and its S-N stages.
struct DetailModel {
    ageing: Ageing,
    stages: Vec<SnCurve>,
    labels: Vec<String>,
}

impl DetailModel {
    fn new(detail: &Detail, plan: &Plan) -> Self {
        let migration = match &plan.corrosion {
            Some(c) => c.migration(&detail.curve),
            None => CategoryMigration::none(detail.curve.clone()),
        };
        // Uniform thinning of a plate of thickness t on f faces: σ ∝ 1/(t − f·C) for axial
        // stress and, for a thin-walled section whose plates all thin alike, for bending too.
        let section = match (&plan.corrosion, detail.thinning) {
            (Some(_), Some((t, faces))) => Some(Section {
                plates: vec![Plate {
                    width_m: 1.0,
                    thickness_m: t,
                    centroid_z_m: 0.0,
                    orientation: Orientation::Horizontal,
                    exposure: if faces == 2 {
                        Exposure::Both
                    } else {
                        Exposure::Top
                    },
                }],
                response: Response::Axial,
            }),
            _ => None,
        };
        let stages: Vec<SnCurve> = (0..migration.stages())
            .map(|s| migration.curve(s).clone())
            .collect();
        let labels = stages.iter().map(SnCurve::label).collect();
        let strength = plan
            .corrosion
            .as_ref()
            .and_then(|c| c.strength_curve(detail));
        Self {
            ageing: Ageing {
                section,
                migration,
                strength,
                reference_y: 0.0,
            },
            stages,
            labels,
        }
    }
}

/// Per detail and stage, the damage functions of one everyday crossing (plus, minus) on a road
/// level, and of one everyday wind hour.
/// `[detail][stage]`: the damage functions of a (plus, minus) pair of per-detail spectra
/// under each detail's S-N stages.
fn stage_pairs(
    details: &[DetailModel],
    plus: &[Spectrum],
    minus: &[Spectrum],
) -> Vec<Vec<(ScaledDamage, ScaledDamage)>> {
    details
        .iter()
        .zip(plus.iter().zip(minus))
        .map(|(m, (p, n))| {
            m.stages
                .iter()
                .map(|c| (ScaledDamage::new(p, c), ScaledDamage::new(n, c)))
                .collect()
        })
        .collect()
}

struct Everyday {
    /// `[road][detail][stage]`.
    crossing: Vec<Vec<Vec<(ScaledDamage, ScaledDamage)>>>,
    /// `[detail][stage]`.
    wind_hour: Vec<Vec<ScaledDamage>>,
    /// `[presence cell][detail][stage]`: one hour of traffic at the cell's flow, all vehicles
    /// together (plus) and each alone (minus); empty without multiple presence.
    presence: Vec<Vec<Vec<(ScaledDamage, ScaledDamage)>>>,
}

/// The headline detail (the first) under another S-N tail rule, for the sensitivity table:
/// its stages' damage functions of the everyday loads and its conditional estimator. The cycles
/// are those of the run; only the curve judging them differs.
struct TailAlt {
    stages: Vec<SnCurve>,
    /// `[road][stage]`.
    crossing: Vec<Vec<(ScaledDamage, ScaledDamage)>>,
    /// `[stage]`.
    wind_hour: Vec<ScaledDamage>,
    /// `[presence cell][stage]`: the multiple-presence increment's (together, alone) hour
    /// (empty without multiple presence).
    presence: Vec<Vec<(ScaledDamage, ScaledDamage)>>,
    conditional: ConditionalModel,
    factors: Vec<f64>,
}

/// The annual load of the headline detail in scenario `all` under tail rule `rule` (index into
/// [`TailRule::ALL`]): the same exposure as [`Load`] with the detail's [`TailAlt`] curves.
struct TailLoad<'m> {
    alt: &'m TailAlt,
    rule: usize,
    road_by_year: &'m [usize],
    crossings: &'m [f64],
    hours: &'m [f64],
    presence_hours: &'m [Vec<f64>],
    storms: &'m [StormDamage],
}

impl AnnualLoad for TailLoad<'_> {
    fn damage(&self, year: u32, k: f64, stage: usize) -> f64 {
        let y = year as usize - 1;
        let (plus, minus) = &self.alt.crossing[self.road_by_year[y]][stage];
        // The multiple-presence increment as in [`Load`], under this rule's curves.
        let presence = presence_increment(
            self.presence_hours.get(y),
            self.alt.presence.iter().map(|cell| &cell[stage]),
            k,
        );
        let mut total =
            (self.crossings[y] * (plus.damage(k) - minus.damage(k)).max(0.0) + presence).max(0.0);
        total += self.hours[y] * self.alt.wind_hour[stage].damage(k);
        total += self
            .storms
            .iter()
            .filter(|s| s.year + 1 == year)
            .map(|s| {
                let (plus, minus) = &s.tails[self.rule][stage];
                (plus.damage(k) - minus.damage(k)).max(0.0)
            })
            .sum::<f64>();
        total
    }
}

/// The multiple-presence increment of a year (presence module, METHOD.md §10.6): Σ over the
/// cells of the year's hours at the cell times its (together − alone) damage per hour at
/// stress factor `k`; signed. `hours`: the year's hours per cell (None: no multiple presence).
fn presence_increment<'a>(
    hours: Option<&Vec<f64>>,
    cells: impl Iterator<Item = &'a (ScaledDamage, ScaledDamage)>,
    k: f64,
) -> f64 {
    hours.map_or(0.0, |hours| {
        hours
            .iter()
            .zip(cells)
            .filter(|(h, _)| **h > 0.0)
            .map(|(h, (plus, minus))| h * (plus.damage(k) - minus.damage(k)))
            .sum()
    })
}

/// A storm as the damage paths see it: per detail and stage, plus and minus damage functions
/// (plus: the wind-only passage and the storm's crossings with the vehicle; minus: the same
/// crossings' wind alone).
struct StormDamage {
    year: u32,
    hours: f64,
    by_detail: Vec<Vec<(ScaledDamage, ScaledDamage)>>,
    /// `[rule][stage]`: the headline detail under each other tail rule (empty at the run's).
    tails: Vec<Vec<(ScaledDamage, ScaledDamage)>>,
}

impl StormDamage {
    fn damage(&self, d: usize, stage: usize, k: f64) -> f64 {
        let (plus, minus) = &self.by_detail[d][stage];
        (plus.damage(k) - minus.damage(k)).max(0.0)
    }
}

/// A storm's row of `events.parquet`.
#[derive(Debug, Clone)]
pub struct EventRow {
    pub year: u32,
    pub category: u8,
    pub peak_wind_10m_mps: f64,
    pub peak_deck_mps: f64,
    pub open_h: f64,
    pub restricted_h: f64,
    pub closed_h: f64,
    /// Per detail: damage increment (the realisation's e, ε_A and that year's state), largest
    /// stress range (MPa), cycles.
    pub per_detail: Vec<(f64, f64, f64)>,
}

/// One realisation of the physics study.
pub struct Outcome {
    pub index: u64,
    pub resistance: Vec<Resistance>,
    pub traffic: TrafficDraw,
    pub penetration: Option<Penetration>,
    pub events: Vec<EventRow>,
    /// `[detail]` states of the corroding scenarios.
    pub states: Vec<Vec<YearState>>,
    /// `[scenario][detail]` true cumulative damage per year.
    pub damage: Vec<Vec<Vec<f64>>>,
    /// `[detail][source]` cumulative damage per year of scenario `all` by each [`Source`]
    /// alone (Miner's sum is additive: the three add up to `damage[all][detail]`).
    pub damage_by_source: Vec<[Vec<f64>; 3]>,
    /// `[scenario][detail, then system]` conditional failure probability per year.
    pub conditional: Vec<Vec<Vec<f64>>>,
    /// `[scenario][detail, then system]` per year the central difference (p⁺ − p⁻)/2 of the
    /// conditional pᵢ with the everyday damage at 1 ± its library COV (None: not estimated).
    pub library_shift: Option<Vec<Vec<Vec<f64>>>>,
    /// `[detail, then system]` fatigue life of scenario `all`, to the life horizon (None:
    /// survives it).
    pub life_y: Vec<Option<Life>>,
    /// (damage, pᵢ) at the horizon of the headline detail, scenario `all`, under each rule of
    /// [`TailRule::ALL`].
    pub tails: Vec<(f64, f64)>,
}

/// The physics study's shared model.
pub struct PhysicsModel<'a> {
    plan: &'a Plan,
    seeds: Seeds,
    details: Vec<DetailModel>,
    detail_names: Vec<String>,
    library: &'a Library,
    everyday: Everyday,
    /// Road level of each year (index into the library's road levels).
    road_by_year: Vec<usize>,
    /// Fraction of the service life's years at each road level.
    road_mix: Vec<f64>,
    /// None: a study without hurricanes.
    hazard: Option<HazardModel>,
    thresholds: TrafficThresholds,
    storm_traffic: StormTraffic,
    storms: &'a dyn StormSolver,
    conditional: ConditionalModel,
    factors: Vec<f64>,
    /// Per rule of [`TailRule::ALL`], the headline detail under it (None: the run's own rule).
    tail_alts: Vec<Option<TailAlt>>,
    /// Per detail, the library's relative SE of the service life's everyday damage (None: not
    /// estimated); the everyday damage is shifted by ± it for the library's part of P_f's SE.
    library_cov: Option<Vec<f64>>,
}

/// The annual load of one detail in one scenario of one realisation.
///
/// Past the service life (the fatigue-life extrapolation, issue #15) the realisation's own load
/// is carried forward: its crossings (growth and cap as the study says), the service life's mix
/// of road levels, its mean everyday-wind hours and its mean hurricane damage per year, each
/// judged with that year's corroded state.
struct Load<'m> {
    everyday: &'m Everyday,
    road_by_year: &'m [usize],
    detail: usize,
    /// Crossings of every year to the life horizon.
    crossings: &'m [f64],
    /// Everyday-wind hours of each year of the service life, and their mean (the hours of a
    /// year past it).
    hours: &'m [f64],
    later_hours: f64,
    storms: &'m [StormDamage],
    /// Which sources count: `[traffic, everyday wind, hurricanes]`.
    sources: [bool; 3],
    /// Fraction of the service life's years at each road level.
    road_mix: &'m [f64],
    /// Factor on the everyday (library) damage, traffic and wind: 1, or 1 ± the library's
    /// relative SE for its delta method (METHOD.md §10).
    everyday_scale: f64,
    /// Per year (to the life horizon), the hours of traffic at each multiple-presence cell's
    /// increment ([`PhysicsModel::presence_hours`]); empty without multiple presence.
    presence_hours: &'m [Vec<f64>],
}

/// The sources of damage, in the order of [`Outcome::damage_by_source`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Source {
    /// Everyday vehicle crossings (their damage beyond that of the wind they cross in).
    Traffic = 0,
    /// Everyday wind on the bridge (the wind-only library cells, per hour).
    EverydayWind = 1,
    /// Hurricanes, each solved in time.
    Hurricanes = 2,
}

impl Source {
    pub const ALL: [Source; 3] = [Source::Traffic, Source::EverydayWind, Source::Hurricanes];

    /// The mask of this source alone.
    fn only(self) -> [bool; 3] {
        let mut m = [false; 3];
        m[self as usize] = true;
        m
    }
}

impl AnnualLoad for Load<'_> {
    fn damage(&self, year: u32, k: f64, stage: usize) -> f64 {
        let y = year as usize - 1;
        let service = self.hours.len();
        let later = y >= service;
        let [with_traffic, with_wind, with_storms] = self.sources;
        let mut total = 0.0;
        if with_traffic {
            let per_crossing = |road: usize| {
                let (plus, minus) = &self.everyday.crossing[road][self.detail][stage];
                (plus.damage(k) - minus.damage(k)).max(0.0)
            };
            let per = if later {
                self.road_mix
                    .iter()
                    .enumerate()
                    .filter(|(_, w)| **w > 0.0)
                    .map(|(road, w)| w * per_crossing(road))
                    .sum()
            } else {
                per_crossing(self.road_by_year[y])
            };
            // The multiple-presence increment of the year's hours (presence module): signed,
            // the year's traffic damage kept non-negative.
            let presence = presence_increment(
                self.presence_hours.get(y),
                self.everyday
                    .presence
                    .iter()
                    .map(|cell| &cell[self.detail][stage]),
                k,
            );
            total += self.everyday_scale * (self.crossings[y] * per + presence).max(0.0);
        }
        if with_wind {
            let hours = if later {
                self.later_hours
            } else {
                self.hours[y]
            };
            total += self.everyday_scale
                * (hours * self.everyday.wind_hour[self.detail][stage].damage(k));
        }
        if with_storms {
            let storms = self
                .storms
                .iter()
                .filter(|s| later || s.year + 1 == year)
                .map(|s| s.damage(self.detail, stage, k))
                .sum::<f64>();
            total += if later {
                storms / service as f64
            } else {
                storms
            };
        }
        total
    }
}

/// The traffic rules of a storm (METHOD.md §6): wind thresholds of restriction and closure,
/// and the evacuation and after-storm volumes (`[hurricanes]` and `[vehicles.storm]`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StormRules {
    pub thresholds: TrafficThresholds,
    pub traffic: StormTraffic,
}

impl<'a> PhysicsModel<'a> {
    /// Whether the storms follow a `[hurricanes.climate]` scenario.
    fn climate(&self) -> bool {
        self.hazard.as_ref().is_some_and(|h| h.climate.is_some())
    }

    /// `road_by_year`: the library road level of each year of the service life.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        plan: &'a Plan,
        library: &'a Library,
        road_by_year: Vec<usize>,
        hazard: Option<HazardModel>,
        rules: StormRules,
        storms: &'a dyn StormSolver,
    ) -> Result<Self> {
        let StormRules {
            thresholds,
            traffic: storm_traffic,
        } = rules;
        if road_by_year.len() != plan.service_life_y as usize {
            return Err(Error::Usage(format!(
                "road levels given for {} years, the service life is {}",
                road_by_year.len(),
                plan.service_life_y
            )));
        }
        let details: Vec<DetailModel> = plan
            .details
            .iter()
            .map(|d| DetailModel::new(d, plan))
            .collect();
        let everyday = Everyday {
            crossing: (0..library.layout.roads.len())
                .map(|r| {
                    let (plus, minus) =
                        library.crossing_spectra(r, &library.layout.wind.probability);
                    stage_pairs(&details, &plus, &minus)
                })
                .collect(),
            wind_hour: {
                let hour = library.wind_hour();
                details
                    .iter()
                    .enumerate()
                    .map(|(d, m)| {
                        m.stages
                            .iter()
                            .map(|c| ScaledDamage::new(&hour[d], c))
                            .collect()
                    })
                    .collect()
            },
            presence: library
                .presence
                .iter()
                .map(|cell| stage_pairs(&details, &cell.together, &cell.alone))
                .collect(),
        };
        // Closed form when every stage of every detail is the same single slope (METHOD.md §8).
        let slopes: Vec<Option<f64>> = details
            .iter()
            .flat_map(|d| d.stages.iter().map(SnCurve::single_slope))
            .collect();
        let single_slope = match slopes.first() {
            Some(Some(m)) if slopes.iter().all(|s| *s == Some(*m)) => Some(*m),
            _ => None,
        };
        let conditional = ConditionalModel::new(plan.resistance, single_slope);
        let factors = conditional.stress_factors();
        let tail_alts = match plan.details.first() {
            None => Vec::new(),
            Some(first) => {
                let hour = library.wind_hour();
                let road_spectra: Vec<_> = (0..library.layout.roads.len())
                    .map(|r| library.crossing_spectra(r, &library.layout.wind.probability))
                    .collect();
                TailRule::ALL
                    .iter()
                    .map(|&t| {
                        (t != first.curve.tail()).then(|| {
                            let detail = Detail {
                                curve: first.curve.with_tail(t),
                                ..first.clone()
                            };
                            let stages = DetailModel::new(&detail, plan).stages;
                            let slopes: Vec<Option<f64>> =
                                stages.iter().map(SnCurve::single_slope).collect();
                            let single = match slopes.first() {
                                Some(Some(m)) if slopes.iter().all(|s| *s == Some(*m)) => Some(*m),
                                _ => None,
                            };
                            let conditional = ConditionalModel::new(plan.resistance, single);
                            TailAlt {
                                crossing: road_spectra
                                    .iter()
                                    .map(|(plus, minus)| {
                                        stages
                                            .iter()
                                            .map(|c| {
                                                (
                                                    ScaledDamage::new(&plus[0], c),
                                                    ScaledDamage::new(&minus[0], c),
                                                )
                                            })
                                            .collect()
                                    })
                                    .collect(),
                                wind_hour: stages
                                    .iter()
                                    .map(|c| ScaledDamage::new(&hour[0], c))
                                    .collect(),
                                presence: library
                                    .presence
                                    .iter()
                                    .map(|cell| {
                                        stages
                                            .iter()
                                            .map(|c| {
                                                (
                                                    ScaledDamage::new(&cell.together[0], c),
                                                    ScaledDamage::new(&cell.alone[0], c),
                                                )
                                            })
                                            .collect()
                                    })
                                    .collect(),
                                factors: conditional.stress_factors(),
                                conditional,
                                stages,
                            }
                        })
                    })
                    .collect()
            }
        };
        let mut road_mix = vec![0.0; library.layout.roads.len()];
        for &r in &road_by_year {
            if let Some(w) = road_mix.get_mut(r) {
                *w += 1.0 / road_by_year.len() as f64;
            }
        }
        let library_cov = library_cov(plan, library, &road_by_year);
        Ok(Self {
            library_cov,
            road_mix,
            tail_alts,
            plan,
            seeds: Seeds::new(plan.seed),
            detail_names: plan.details.iter().map(|d| d.name.clone()).collect(),
            details,
            library,
            everyday,
            road_by_year,
            hazard,
            thresholds,
            storm_traffic,
            storms,
            conditional,
            factors,
        })
    }

    pub fn detail_names(&self) -> &[String] {
        &self.detail_names
    }

    /// Per detail, the library's relative SE of the service life's everyday damage (None: not
    /// estimated, one sample per cell).
    pub fn library_cov(&self) -> Option<&[f64]> {
        self.library_cov.as_deref()
    }

    /// The library's samples in all that would bring every detail's everyday damage COV down
    /// to `target_cov` (`Library::samples_for_cov`; None: not estimated).
    pub fn library_samples_for_cov(&self, target_cov: f64) -> Option<u64> {
        let (by_road, hours) = mean_exposure(
            self.plan,
            self.library.layout.roads.len(),
            &self.road_by_year,
        );
        let counts = self
            .library
            .samples_for_cov(target_cov, &by_road, hours, 0.0)?;
        Some(counts.iter().map(|&n| u64::from(n)).sum())
    }

    /// Storm `k` of a realisation: solve it and turn it into damage functions.
    /// `vehicles_per_day`: the realisation's traffic in the storm's year.
    fn storm(
        &self,
        index: u64,
        k: u64,
        event: &StormEvent,
        vehicles_per_day: f64,
    ) -> Result<(StormDamage, StormResponse, [f64; 3], f64)> {
        let mut rng = self.seeds.sub_stream(index, Purpose::HurricaneField, k);
        let response = self.storms.solve(event, &mut rng)?;
        let p = &response.passage;
        // Crossings per wind bin and traffic state over the passage window.
        let bins = self.library.layout.wind.bins();
        let mut crossings = vec![[0.0; 3]; bins];
        let mut hours = [0.0; 3];
        // The storm traffic rules (vehicles::storm_traffic, METHOD.md §6): closed and
        // restricted until the wind has dropped for good; evacuation volume before the closure
        // (or the peak), after-storm volume from it.
        let timeline = StormTimeline::new(p, self.thresholds);
        let rate = vehicles_per_day / 86_400.0;
        for (i, un) in p.normal_speed_mps.iter().enumerate() {
            let t = p.time_s(i);
            let state = timeline.state_at(t).index();
            hours[state] += p.dt_s / 3600.0;
            let factor = if t < timeline.split_s {
                self.storm_traffic.evacuation_factor
            } else {
                self.storm_traffic.after_factor
            };
            if state < 2 {
                crossings[self.library.layout.wind.bin_of(*un)][state] += rate * factor * p.dt_s;
            }
        }
        let road = self.road_by_year[(event.year as usize).min(self.road_by_year.len() - 1)];
        let (plus, minus) = self.library.crossing_spectra(road, &crossings);
        let by_detail = self
            .details
            .iter()
            .enumerate()
            .map(|(d, m)| {
                let with =
                    Spectrum::weighted_union([(1.0, &response.wind_only[d]), (1.0, &plus[d])]);
                m.stages
                    .iter()
                    .map(|c| (ScaledDamage::new(&with, c), ScaledDamage::new(&minus[d], c)))
                    .collect()
            })
            .collect();
        let tails = self
            .tail_alts
            .iter()
            .map(
                |alt| match (alt, response.wind_only.first(), plus.first()) {
                    (Some(alt), Some(wind), Some(plus)) => {
                        let with = Spectrum::weighted_union([(1.0, wind), (1.0, plus)]);
                        alt.stages
                            .iter()
                            .map(|c| (ScaledDamage::new(&with, c), ScaledDamage::new(&minus[0], c)))
                            .collect()
                    }
                    _ => Vec::new(),
                },
            )
            .collect();
        let window_h = p.mean_speed_mps.len() as f64 * p.dt_s / 3600.0;
        let peak = response.peak_deck_mps;
        Ok((
            StormDamage {
                year: event.year,
                hours: window_h,
                by_detail,
                tails,
            },
            response,
            hours,
            peak,
        ))
    }

    fn realise_checked(&self, index: u64) -> Result<Outcome> {
        let plan = self.plan;
        // Storms, wind hours and road levels over the service life; damage paths and
        // probabilities over the reliability years (past the service life: loads carried
        // forward, see `Load`).
        let service = plan.service_life_y as usize;
        let years = plan.reliability_years as usize;
        let nd = self.details.len();
        let resistance: Vec<Resistance> = (0..nd)
            .map(|d| {
                plan.resistance.sample(&mut self.seeds.sub_stream(
                    index,
                    Purpose::Resistance,
                    d as u64,
                ))
            })
            .collect();
        let traffic = plan
            .traffic
            .sample(&mut self.seeds.stream(index, Purpose::TrafficVolume));
        let penetration = plan.corrosion.as_ref().map(|c| {
            c.model
                .sample(&mut self.seeds.stream(index, Purpose::Corrosion))
        });
        let events = match &self.hazard {
            Some(h) => h.sample(
                plan.service_life_y,
                &mut self.seeds.stream(index, Purpose::HurricaneHazard),
                &mut self
                    .seeds
                    .sub_stream(index, Purpose::HurricaneHazard, OCCURRENCE_TIMES),
            )?,
            None => Vec::new(),
        };
        let mut storms = Vec::with_capacity(events.len());
        let mut rows = Vec::with_capacity(events.len());
        for (k, event) in events.iter().enumerate() {
            let adt = plan.traffic.adtt_at(&traffic, f64::from(event.year) + 0.5);
            let (damage, response, hours, peak) = self.storm(index, k as u64, event, adt)?;
            rows.push((event.clone(), response, hours, peak));
            storms.push(damage);
        }

        // Exposure per year: crossings (all vehicles, to the life horizon) and everyday wind
        // hours (service life).
        let horizon = plan.life_horizon_y;
        let mut crossings = vec![0.0; horizon as usize];
        plan.traffic
            .passages_to_horizon(&traffic, plan.service_life_y, &mut crossings);
        let mut hours = vec![HOURS_PER_YEAR; service];
        for s in &storms {
            if let Some(h) = hours.get_mut(s.year as usize) {
                *h = (*h - s.hours).max(0.0);
            }
        }
        let later_hours = hours.iter().sum::<f64>() / service as f64;
        let presence_hours = self.presence_hours(&crossings);

        let pen = penetration.unwrap_or(Penetration::NONE);
        // States to the life horizon; the reliability years' are the first `years`.
        let mut states: Vec<Vec<YearState>> = self
            .details
            .iter()
            .map(|m| {
                let mut out = Vec::with_capacity(horizon as usize);
                m.ageing.states(&pen, horizon, &mut out);
                out
            })
            .collect();
        let intact: Vec<YearState> = (0..horizon)
            .map(|_| YearState {
                penetration_um: 0.0,
                amplification: 1.0,
                stage: 0,
            })
            .collect();

        // The annual load of detail d from the given sources, and the true damage path under
        // it (the resistance's stress-model error and S-N factor applied).
        let load_of = |detail: usize, sources: [bool; 3]| Load {
            everyday: &self.everyday,
            road_by_year: &self.road_by_year,
            detail,
            crossings: &crossings,
            hours: &hours,
            later_hours,
            storms: &storms,
            sources,
            road_mix: &self.road_mix,
            everyday_scale: 1.0,
            presence_hours: &presence_hours,
        };
        let true_path = |states: &[YearState], load: &Load<'_>, r: &Resistance| {
            let mut path = vec![0.0; years];
            cumulative_damage(&states[..years], load, r.stress_error, &mut path);
            path.iter_mut().for_each(|x| *x /= r.sn_factor);
            path
        };
        let mut damage = Vec::with_capacity(SCENARIOS.len());
        let mut conditional = Vec::with_capacity(SCENARIOS.len());
        let mut life_y = Vec::with_capacity(nd + 1);
        let mut nominal = vec![0.0; years * self.factors.len()];
        let mut at_year = vec![0.0; self.factors.len()];
        // Per year, the conditional pᵢ of a detail under a load (the resistance integrated).
        let conditional_path =
            |st: &[YearState], load: &Load<'_>, nominal: &mut [f64], at_year: &mut [f64]| {
                for (j, &e) in self.factors.iter().enumerate() {
                    cumulative_damage(
                        &st[..years],
                        load,
                        e,
                        &mut nominal[j * years..(j + 1) * years],
                    );
                }
                (0..years)
                    .map(|y| {
                        for (j, slot) in at_year.iter_mut().enumerate() {
                            *slot = nominal[j * years + y];
                        }
                        self.conditional.probability(at_year)
                    })
                    .collect::<Vec<f64>>()
            };
        let mut library_shift = self
            .library_cov
            .as_ref()
            .map(|_| Vec::with_capacity(SCENARIOS.len()));
        for scenario in &SCENARIOS {
            // Per detail, the conditional pᵢ with the everyday damage at 1 ± its library COV.
            let mut shifted = library_shift
                .as_ref()
                .map(|_| [Vec::with_capacity(nd), Vec::with_capacity(nd)]);
            let mut sd = Vec::with_capacity(nd);
            let mut sp: Vec<Vec<f64>> = Vec::with_capacity(nd + 1);
            for d in 0..nd {
                let st = if scenario.corrosion {
                    &states[d]
                } else {
                    &intact
                };
                let load = load_of(d, [true, true, scenario.hurricanes]);
                if let (Some(cov), Some(shifted)) = (&self.library_cov, shifted.as_mut()) {
                    for (side, sign) in shifted.iter_mut().zip([1.0, -1.0]) {
                        let load = Load {
                            everyday_scale: 1.0 + sign * cov[d],
                            ..load_of(d, [true, true, scenario.hurricanes])
                        };
                        side.push(conditional_path(st, &load, &mut nominal, &mut at_year));
                    }
                }
                let r = &resistance[d];
                let mut path = vec![0.0; years];
                cumulative_damage(&st[..years], &load, r.stress_error, &mut path);
                if scenario.name == "all" {
                    let (service, e) = (service as u32, r.stress_error);
                    let life =
                        life_to_horizon(&path, r.sn_factor, r.miner_sum, service, horizon, |y| {
                            let s = st[y as usize - 1];
                            load.damage(y, e * s.amplification, s.stage)
                        });
                    life_y.push(life);
                }
                path.iter_mut().for_each(|x| *x /= r.sn_factor);
                sp.push(conditional_path(st, &load, &mut nominal, &mut at_year));
                sd.push(path);
            }
            if let (Some(shift), Some([plus, minus])) = (library_shift.as_mut(), shifted) {
                shift.push(half_differences(&plus, &minus));
            }
            // The series system: failure of any detail (in log space, so that details of
            // P_f below 1e-16 still count).
            let system: Vec<f64> = (0..years)
                .map(|y| series_pf(sp.iter().map(|p| p[y])))
                .collect();
            sp.push(system);
            damage.push(sd);
            conditional.push(sp);
        }
        // The system's life: the first detail's to fail.
        let first = life_y
            .iter()
            .flatten()
            .copied()
            .min_by(|a: &Life, b: &Life| a.years.total_cmp(&b.years));
        life_y.push(first);
        states.iter_mut().for_each(|s| s.truncate(years));
        debug_assert!(service >= 1 && years >= service);

        // The headline detail, scenario `all`, under every tail rule: the run's own values for
        // its rule, the same loads judged by the other curves for the others; at the end of
        // the service life.
        let tails = self
            .tail_alts
            .iter()
            .enumerate()
            .map(|(rule, alt)| match alt {
                None => (damage[0][0][service - 1], conditional[0][0][service - 1]),
                Some(alt) => {
                    let load = TailLoad {
                        alt,
                        rule,
                        road_by_year: &self.road_by_year,
                        crossings: &crossings,
                        hours: &hours,
                        presence_hours: &presence_hours,
                        storms: &storms,
                    };
                    let r = &resistance[0];
                    let mut path = vec![0.0; service];
                    let states = &states[0][..service];
                    cumulative_damage(states, &load, r.stress_error, &mut path);
                    let d = path.last().copied().unwrap_or(0.0) / r.sn_factor;
                    let at: Vec<f64> = alt
                        .factors
                        .iter()
                        .map(|&e| {
                            cumulative_damage(states, &load, e, &mut path);
                            path.last().copied().unwrap_or(0.0)
                        })
                        .collect();
                    (d, alt.conditional.probability(&at))
                }
            })
            .collect();

        // Damage by source (scenario `all`), and the event rows.
        let damage_by_source: Vec<[Vec<f64>; 3]> = (0..nd)
            .map(|d| {
                let r = &resistance[d];
                Source::ALL.map(|source| true_path(&states[d], &load_of(d, source.only()), r))
            })
            .collect();
        let mut events_out = Vec::with_capacity(rows.len());
        for ((event, response, hours, peak), storm) in rows.iter().zip(&storms) {
            let y = event.year as usize;
            let per_detail = (0..nd)
                .map(|d| {
                    let state = states[d].get(y).copied().unwrap_or(intact[0]);
                    let r = &resistance[d];
                    let inc = storm.damage(d, state.stage, r.stress_error * state.amplification)
                        / r.sn_factor;
                    let spectrum = &response.wind_only[d];
                    (
                        inc,
                        spectrum.max_range_mpa().unwrap_or(0.0),
                        spectrum.total_cycles(),
                    )
                })
                .collect();
            events_out.push(EventRow {
                year: event.year + 1,
                category: event.category,
                peak_wind_10m_mps: event.peak_wind_mps,
                peak_deck_mps: *peak,
                open_h: hours[0],
                restricted_h: hours[1],
                closed_h: hours[2],
                per_detail,
            });
        }
        Ok(Outcome {
            index,
            resistance,
            traffic,
            penetration,
            events: events_out,
            states,
            damage,
            damage_by_source,
            conditional,
            library_shift,
            life_y,
            tails,
        })
    }
}

impl PhysicsModel<'_> {
    /// Per year of `crossings` (vehicles of the mix per year, to the life horizon), the hours
    /// of traffic at each multiple-presence cell's increment: the year's mean hourly flow per
    /// direction q̄ = N_y / (days · 24 · directions), each hour's flow q̄ f_h
    /// (`[traffic] hourly_factors`) interpolated on the flow levels
    /// ([`super::presence::level_weights`]), times the days of the year and the everyday
    /// climate's P(open); a cell's road level takes the year's (past the service life, the
    /// service life's mix of levels). Empty without multiple presence.
    fn presence_hours(&self, crossings: &[f64]) -> Vec<Vec<f64>> {
        presence_hours(
            self.plan,
            self.library,
            &self.road_by_year,
            &self.road_mix,
            crossings,
        )
    }
}

/// See [`PhysicsModel::presence_hours`].
fn presence_hours(
    plan: &Plan,
    library: &Library,
    road_by_year: &[usize],
    road_mix: &[f64],
    crossings: &[f64],
) -> Vec<Vec<f64>> {
    let Some(p) = &library.layout.presence else {
        return Vec::new();
    };
    let traffic = &plan.traffic;
    let directions = p.directions;
    let p_open: f64 = library.layout.wind.probability.iter().map(|r| r[0]).sum();
    crossings
        .iter()
        .enumerate()
        .map(|(y, &n)| {
            let mean_vph = n / (traffic.days_per_year * 24.0 * directions);
            let (w, _) = super::presence::level_weights(
                &p.flow_levels_vph,
                mean_vph,
                &traffic.hourly_factors,
            );
            library
                .presence
                .iter()
                .map(|c| {
                    let road = match road_by_year.get(y) {
                        Some(&r) => f64::from(u8::from(r == c.cell.road)),
                        None => road_mix.get(c.cell.road).copied().unwrap_or(0.0),
                    };
                    traffic.days_per_year * p_open * w[c.cell.level] * road
                })
                .collect()
        })
        .collect()
}

/// Per detail, the library's relative SE of the everyday damage of a service life at the
/// study's mean traffic (its mean ADT and growth; `Library::everyday_damage_se`) and 8760 h a
/// year of everyday wind; None when not estimated, or when a detail has no everyday damage but
/// a positive SE. *Assumed*: the realisations' spread of traffic and storm hours changes the
/// relative SE little (it weighs road levels and wind against traffic alike in every year).
fn library_cov(plan: &Plan, library: &Library, road_by_year: &[usize]) -> Option<Vec<f64>> {
    let (by_road, hours) = mean_exposure(plan, library.layout.roads.len(), road_by_year);
    let presence = mean_presence_hours(plan, library, road_by_year);
    library
        .everyday_damage_se_with(&by_road, hours, &presence)?
        .into_iter()
        // A detail with no everyday damage (every range below its curve's cut-off) has no
        // library error either: its COV is 0, and the others keep theirs.
        .map(|(d, se)| match (d > 0.0, se == 0.0) {
            (true, _) => Some(se / d),
            (false, true) => Some(0.0),
            (false, false) => None,
        })
        .collect()
}

/// The service life's crossings on each road level at the study's mean traffic, and its
/// everyday-wind hours (8760 a year), for [`library_cov`] and the library's adaptive filling.
pub(crate) fn mean_exposure(plan: &Plan, roads: usize, road_by_year: &[usize]) -> (Vec<f64>, f64) {
    let mean = TrafficDraw {
        vehicles_per_day: plan.traffic.vehicles_per_day.mean(),
        growth_rate_per_y: plan.traffic.growth_rate_per_y.mean(),
    };
    let mut per_year = vec![0.0; road_by_year.len()];
    plan.traffic.passages(&mean, &mut per_year);
    let mut by_road = vec![0.0; roads];
    for (&r, n) in road_by_year.iter().zip(&per_year) {
        by_road[r] += n;
    }
    (by_road, HOURS_PER_YEAR * road_by_year.len() as f64)
}

/// Per multiple-presence cell, its hours of traffic over the service life at the study's mean
/// traffic ([`mean_exposure`]'s), for [`library_cov`] and the run's note; empty without.
pub(crate) fn mean_presence_hours(
    plan: &Plan,
    library: &Library,
    road_by_year: &[usize],
) -> Vec<f64> {
    let mean = TrafficDraw {
        vehicles_per_day: plan.traffic.vehicles_per_day.mean(),
        growth_rate_per_y: plan.traffic.growth_rate_per_y.mean(),
    };
    let mut per_year = vec![0.0; road_by_year.len()];
    plan.traffic.passages(&mean, &mut per_year);
    let mut out = vec![0.0; library.presence.len()];
    for year in presence_hours(plan, library, road_by_year, &[], &per_year) {
        for (o, h) in out.iter_mut().zip(year) {
            *o += h;
        }
    }
    out
}

/// Per year, (p⁺ − p⁻)/2 of every detail and then of the series system (`series_pf`).
fn half_differences(plus: &[Vec<f64>], minus: &[Vec<f64>]) -> Vec<Vec<f64>> {
    let years = plus.first().map_or(0, Vec::len);
    let system = |side: &[Vec<f64>]| -> Vec<f64> {
        (0..years)
            .map(|y| series_pf(side.iter().map(|p| p[y])))
            .collect()
    };
    let (sp, sm) = (system(plus), system(minus));
    plus.iter()
        .zip(minus)
        .chain(std::iter::once((&sp, &sm)))
        .map(|(p, m)| p.iter().zip(m).map(|(a, b)| 0.5 * (a - b)).collect())
        .collect()
}

/// Sub-index of the `HurricaneHazard` stream that draws a climate scenario's occurrence times
/// (`sampler::hazard`).
pub const OCCURRENCE_TIMES: u64 = 1;

/// Suffix of the scenarios with hurricanes under a `[hurricanes.climate]` scenario
/// (`all_climate`, `no_corrosion_climate`); the scenarios without hurricanes keep their names.
pub const CLIMATE_SUFFIX: &str = "_climate";

/// A scenario's name as written: [`Scenario::name`], with [`CLIMATE_SUFFIX`] when it has
/// hurricanes and the study sets a climate scenario.
pub fn scenario_label(s: &Scenario, climate: bool) -> String {
    if climate && s.hurricanes {
        format!("{}{CLIMATE_SUFFIX}", s.name)
    } else {
        s.name.to_string()
    }
}

/// The reliability scenarios of a physics study with these details: every scenario of
/// [`SCENARIOS`] for each detail and then the series `system` (`all/<detail>`, …), labelled by
/// [`scenario_label`].
pub fn scenario_names(detail_names: &[String], climate: bool) -> Vec<String> {
    SCENARIOS
        .iter()
        .flat_map(|s| {
            let label = scenario_label(s, climate);
            detail_names
                .iter()
                .map(String::as_str)
                .chain(["system"])
                .map(move |d| format!("{label}/{d}"))
        })
        .collect()
}

/// A realisation that could not be computed (an aeroelastic instability in a storm, say) is a
/// failure of the run: it is reported, never dropped.
pub type Realised = std::result::Result<Outcome, String>;

impl RealisationModel for PhysicsModel<'_> {
    type Outcome = Realised;

    fn tables(&self) -> Vec<Table> {
        super::physics_tables::tables()
    }

    fn scenarios(&self) -> Vec<String> {
        scenario_names(&self.detail_names, self.climate())
    }

    fn years(&self) -> usize {
        self.plan.reliability_years as usize
    }

    fn realise(&self, index: u64) -> Realised {
        self.realise_checked(index)
            .map_err(|e| format!("realisation {index}: {e}"))
    }

    fn batches(&self, outcomes: &[Realised]) -> std::result::Result<Vec<RecordBatch>, ArrowError> {
        let ok: Vec<&Outcome> = outcomes.iter().filter_map(|o| o.as_ref().ok()).collect();
        let labels: Vec<&[String]> = self.details.iter().map(|d| d.labels.as_slice()).collect();
        super::physics_tables::batches(&ok, &self.detail_names, &labels)
    }

    fn accumulate(&self, outcome: &Realised, sums: &mut [EstimatorSums]) {
        let Ok(o) = outcome else { return };
        let nd = self.details.len();
        for (s, _) in SCENARIOS.iter().enumerate() {
            for d in 0..=nd {
                let failed: Vec<bool> = if d < nd {
                    o.damage[s][d]
                        .iter()
                        .map(|&x| x >= o.resistance[d].miner_sum)
                        .collect()
                } else {
                    (0..o.damage[s][0].len())
                        .map(|y| (0..nd).any(|i| o.damage[s][i][y] >= o.resistance[i].miner_sum))
                        .collect()
                };
                sums[s * (nd + 1) + d].add(&o.conditional[s][d], failed.into_iter());
                if let Some(shift) = &o.library_shift {
                    sums[s * (nd + 1) + d].add_library_shift(&shift[s][d]);
                }
            }
        }
    }

    fn tail_rules(&self) -> Vec<TailSums> {
        match self.plan.details.first() {
            Some(d) if !self.tail_alts.is_empty() => TailRule::ALL
                .iter()
                .map(|&t| TailSums::new(&d.name, t, t == d.curve.tail()))
                .collect(),
            _ => Vec::new(),
        }
    }

    fn tail_values(&self, outcome: &Realised) -> Vec<(f64, f64)> {
        outcome
            .as_ref()
            .map(|o| o.tails.clone())
            .unwrap_or_default()
    }

    /// The stop rule judges the series system of scenario `all` (every load and corrosion).
    fn stop_rule(&self) -> Option<StopRule> {
        debug_assert_eq!(SCENARIOS[0].name, "all");
        self.plan.target_pf_cov.map(|target_cov| StopRule {
            target_cov,
            scenario: self.detail_names.len(),
        })
    }

    fn failure(&self, outcome: &Realised) -> Option<String> {
        outcome.as_ref().err().cloned()
    }

    fn non_finite(&self, outcome: &Realised) -> Option<String> {
        let o = outcome.as_ref().ok()?;
        let check = super::runner::non_finite_in;
        let scenario = |s: usize| SCENARIOS.get(s).map_or("?", |x| x.name);
        let name = |d: usize| {
            self.detail_names
                .get(d)
                .map_or("the series system", String::as_str)
        };
        for (s, per_detail) in o.damage.iter().enumerate() {
            for (d, damage) in per_detail.iter().enumerate() {
                let what = format!("the damage of {} (scenario {})", name(d), scenario(s));
                if let Some(m) = check(o.index, &what, damage) {
                    return Some(m);
                }
            }
        }
        for (s, per_detail) in o.conditional.iter().enumerate() {
            for (d, p) in per_detail.iter().enumerate() {
                let what = format!("P_f of {} (scenario {})", name(d), scenario(s));
                if let Some(m) = check(o.index, &what, p) {
                    return Some(m);
                }
            }
        }
        for (d, sources) in o.damage_by_source.iter().enumerate() {
            for part in sources {
                let what = format!("the damage by source of {}", name(d));
                if let Some(m) = check(o.index, &what, part) {
                    return Some(m);
                }
            }
        }
        let tails: Vec<f64> = o.tails.iter().flat_map(|&(d, p)| [d, p]).collect();
        check(o.index, "an S-N tail rule's damage or P_f", &tails)
    }

    fn headline(&self, outcome: &Realised) -> (f64, Option<f64>) {
        let Ok(o) = outcome else {
            return (f64::NAN, None);
        };
        // The governing detail's damage ratio D/Δ at the horizon, and the system's life.
        let ratio = (0..self.details.len())
            .map(|d| o.damage[0][d].last().copied().unwrap_or(0.0) / o.resistance[d].miner_sum)
            .fold(0.0, f64::max);
        (ratio, o.life_y[self.details.len()].map(|l| l.years))
    }
}
