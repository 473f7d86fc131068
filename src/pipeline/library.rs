//! The everyday damage library (METHOD.md §10; issue #6).
//!
//! Everyday conditions are stationary, so their damage is computed once per study from condition
//! cells and weighted by exposure year by year:
//!
//! * a **crossing cell** (vehicle class × speed bin × lane × road class × wind-speed bin) is a
//!   single vehicle crossing the bridge on a sampled road profile in a sampled stationary wind
//!   field; the same wind (and duration) is also solved without the vehicle. Its contribution per
//!   crossing is the damage *increment* D(with vehicle) − D(wind alone), so the buffeting cycles
//!   of those seconds are not counted twice (the wind-only cells count them for every hour);
//! * a **wind cell** (wind-speed bin) is a wind-only record, whose cycles are scaled to one hour.
//!
//! Cells keep their rainflow spectra, not damages: damage is linear in cycle counts, so the
//! exposure-weighted union of spectra judged with the year's curve and stress factor gives the
//! year's damage exactly (`fatigue::spectrum`), whatever the S-N curve. Averages over the samples
//! of a cell are unbiased; the damage rate's standard error is reported per cell.
//!
//! Exposure (METHOD.md §5–§7): wind bins are bins of the 10-min mean speed normal to the deck at
//! deck height; the everyday climate gives, per bin, the probability of each traffic state
//! (open; restricted: no high-profile vehicles; closed) from the total speed of each direction
//! sector. Classes take their shares of the traffic, speeds are equal-probability bins of each
//! class's speed distribution, and a lane takes its share of its direction's traffic over the number
//! of directions (`exposure::lane_shares`; the study's `[[vehicles.lane]] share`, issue #16).

use crate::fatigue::spectrum::Spectrum;
use crate::random::{Purpose, Seeds, StreamRng};
use crate::{Error, Result};
use rayon::prelude::*;

pub use crate::vehicles::storm_traffic::TrafficState;

/// A vehicle class as the library sees it.
#[derive(Debug, Clone, PartialEq)]
pub struct ClassInfo {
    pub name: String,
    /// Share of the traffic (sums to 1 over classes).
    pub share: f64,
    /// Restricted in high winds.
    pub high_profile: bool,
    /// Speed of each equal-probability speed bin (m/s).
    pub speeds_mps: Vec<f64>,
}

/// A road class as the library sees it.
#[derive(Debug, Clone, PartialEq)]
pub struct RoadLevel {
    pub label: String,
    /// φ(n0) of the class (m³/cycle).
    pub phi_n0_m3: f64,
}

/// The everyday wind bins and the probability of each traffic state in each.
#[derive(Debug, Clone, PartialEq)]
pub struct WindBins {
    pub edges_mps: Vec<f64>,
    /// Speed at which a bin's cells are simulated (its centre).
    pub centres_mps: Vec<f64>,
    /// P(bin, state) for the everyday climate: `[bin][state as open, restricted, closed]`.
    pub probability: Vec<[f64; 3]>,
}

impl WindBins {
    pub fn bins(&self) -> usize {
        self.centres_mps.len()
    }

    /// Index of the bin holding a normal speed (the last bin takes everything above it).
    pub fn bin_of(&self, speed_mps: f64) -> usize {
        let n = self.bins();
        self.edges_mps[1..n].partition_point(|&e| e <= speed_mps)
    }
}

/// Everything the cells range over.
#[derive(Debug, Clone, PartialEq)]
pub struct Layout {
    pub classes: Vec<ClassInfo>,
    /// Probability that a vehicle of the mix crosses in lane k (sums to 1): the lane's share of
    /// its direction's traffic over the number of directions (METHOD.md §7; issue #16).
    pub lane_shares: Vec<f64>,
    pub roads: Vec<RoadLevel>,
    pub wind: WindBins,
    pub details: usize,
}

impl Layout {
    /// Number of lanes.
    pub fn lanes(&self) -> usize {
        self.lane_shares.len()
    }
}

/// One crossing cell.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct CrossingCell {
    pub class: usize,
    pub speed_bin: usize,
    pub lane: usize,
    pub road: usize,
    pub wind_bin: usize,
}

/// One simulated crossing: per detail, the rainflow spectrum with the vehicle and of the same
/// wind alone, and the simulated duration.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct CrossingSample {
    pub with_vehicle: Vec<Spectrum>,
    pub wind_alone: Vec<Spectrum>,
    pub duration_s: f64,
    /// Solver steps (for the run's statistics).
    pub steps: u64,
}

/// What simulates cells: the coupled solver on the study's bridge (the scene).
pub trait Simulator: Sync {
    /// One crossing of `cell` (class, speed, lane, road class, wind speed from `layout`).
    fn crossing(
        &self,
        layout: &Layout,
        cell: &CrossingCell,
        rng: &mut StreamRng,
    ) -> Result<CrossingSample>;
    /// One wind-only record of `duration_s` at normal speed `wind_mps`: per-detail spectra.
    fn wind_record(
        &self,
        wind_mps: f64,
        duration_s: f64,
        rng: &mut StreamRng,
    ) -> Result<(Vec<Spectrum>, u64)>;
}

/// A crossing cell's result, averaged over its samples (cycles per crossing).
#[derive(Debug, Clone, PartialEq)]
pub struct CrossingResult {
    pub cell: CrossingCell,
    pub samples: u32,
    pub with_vehicle: Vec<Spectrum>,
    pub wind_alone: Vec<Spectrum>,
    pub duration_s: f64,
    /// Per detail: mean and standard error of the damage increment per crossing under the
    /// reference curves given to [`Library::build`] (stress factor 1).
    pub increment: Vec<(f64, f64)>,
}

/// A wind cell's result: cycles per hour per detail.
#[derive(Debug, Clone, PartialEq)]
pub struct WindResult {
    pub bin: usize,
    pub samples: u32,
    pub per_hour: Vec<Spectrum>,
    /// Per detail: mean and standard error of the damage per hour (reference curves).
    pub damage_per_hour: Vec<(f64, f64)>,
}

/// The library: every cell's spectra.
#[derive(Debug, Clone, PartialEq)]
pub struct Library {
    pub layout: Layout,
    pub crossings: Vec<CrossingResult>,
    pub winds: Vec<WindResult>,
    pub steps: u64,
}

/// Settings of [`Library::build`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BuildSettings {
    pub samples_per_cell: u32,
    pub wind_samples: u32,
    pub wind_record_s: f64,
}

/// Mean and standard error of the mean of a sample.
fn mean_se(values: &[f64]) -> (f64, f64) {
    let n = values.len() as f64;
    let mean = values.iter().sum::<f64>() / n;
    if values.len() < 2 {
        return (mean, f64::NAN);
    }
    let var = values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0);
    (mean, (var / n).sqrt())
}

/// Which cells exist: every class, speed bin, lane, road level and wind bin, except crossings
/// that the traffic rules forbid in every state of that bin (closed bins).
pub fn crossing_cells(layout: &Layout) -> Vec<CrossingCell> {
    let mut cells = Vec::new();
    for road in 0..layout.roads.len() {
        for wind_bin in 0..layout.wind.bins() {
            let [open, restricted, _] = layout.wind.probability[wind_bin];
            for (class, info) in layout.classes.iter().enumerate() {
                let allowed = open > 0.0 || (!info.high_profile && restricted > 0.0);
                if !allowed {
                    continue;
                }
                for speed_bin in 0..info.speeds_mps.len() {
                    for lane in 0..layout.lanes() {
                        cells.push(CrossingCell {
                            class,
                            speed_bin,
                            lane,
                            road,
                            wind_bin,
                        });
                    }
                }
            }
        }
    }
    cells
}

/// Average per-sample spectra: the union of the samples with weight 1/n.
fn average(samples: &[&Spectrum]) -> Spectrum {
    let w = 1.0 / samples.len() as f64;
    Spectrum::weighted_union(samples.iter().map(|s| (w, *s)))
}

/// The simulated samples of every cell, in cell order: what the library is reduced from, and
/// what its cache on disk stores (`library_cache`).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Samples {
    /// Cell c's sample j at `c * samples_per_cell + j`.
    pub crossings: Vec<CrossingSample>,
    /// Wind bin b's record j at `b * wind_samples + j`: per-detail spectra and solver steps.
    pub winds: Vec<(Vec<Spectrum>, u64)>,
}

impl Samples {
    /// Simulate every cell of `layout` (in parallel over cells × samples, collected in order).
    /// Cell `i`'s sample `j` draws from the stream (seed, i, ConditionCell, j); wind cells
    /// follow the crossing cells in the numbering.
    pub fn simulate(
        simulator: &dyn Simulator,
        layout: &Layout,
        settings: BuildSettings,
        seeds: Seeds,
        progress: &(dyn Fn(u64) + Sync),
        interrupt: &super::runner::Interrupt,
    ) -> Result<Self> {
        let cells = crossing_cells(layout);
        let k = settings.samples_per_cell as u64;
        let crossing_jobs: Vec<(usize, u64)> = (0..cells.len())
            .flat_map(|c| (0..k).map(move |s| (c, s)))
            .collect();
        let crossings: Vec<CrossingSample> = crossing_jobs
            .par_iter()
            .map(|&(c, s)| {
                interrupt.check()?;
                let mut rng = seeds.sub_stream(c as u64, Purpose::ConditionCell, s);
                let out = simulator.crossing(layout, &cells[c], &mut rng);
                progress(1);
                out
            })
            .collect::<Result<Vec<_>>>()?;
        let wk = settings.wind_samples as u64;
        let base = cells.len() as u64;
        let wind_jobs: Vec<(usize, u64)> = (0..layout.wind.bins())
            .flat_map(|b| (0..wk).map(move |s| (b, s)))
            .collect();
        let winds: Vec<(Vec<Spectrum>, u64)> = wind_jobs
            .par_iter()
            .map(|&(b, s)| {
                interrupt.check()?;
                let mut rng = seeds.sub_stream(base + b as u64, Purpose::ConditionCell, s);
                let out = simulator.wind_record(
                    layout.wind.centres_mps[b],
                    settings.wind_record_s,
                    &mut rng,
                );
                progress(1);
                out
            })
            .collect::<Result<Vec<_>>>()?;
        Ok(Self { crossings, winds })
    }

    /// The samples have the shape of a layout's cells and the settings' sample counts.
    pub fn fits(&self, cells: usize, wind_bins: usize, settings: BuildSettings) -> bool {
        self.crossings.len() == cells * settings.samples_per_cell as usize
            && self.winds.len() == wind_bins * settings.wind_samples as usize
    }
}

impl Library {
    /// Simulate every cell (in parallel over cells × samples; results reduced in cell order, so
    /// the library does not depend on the thread count). `reference` gives a curve per detail
    /// for the standard errors reported per cell. Cell `i`'s sample `j` draws from the stream
    /// (seed, i, ConditionCell, j); wind cells follow the crossing cells in the numbering.
    pub fn build(
        simulator: &dyn Simulator,
        layout: Layout,
        settings: BuildSettings,
        seeds: Seeds,
        reference: &[crate::fatigue::sn::SnCurve],
        progress: &(dyn Fn(u64) + Sync),
    ) -> Result<Self> {
        let samples = Samples::simulate(
            simulator,
            &layout,
            settings,
            seeds,
            progress,
            &Default::default(),
        )?;
        Self::from_samples(layout, settings, samples, reference)
    }

    /// The library from its simulated samples (a pure reduction: a library rebuilt from stored
    /// samples is identical to the one they were simulated for).
    pub fn from_samples(
        layout: Layout,
        settings: BuildSettings,
        samples: Samples,
        reference: &[crate::fatigue::sn::SnCurve],
    ) -> Result<Self> {
        let cells = crossing_cells(&layout);
        let k = settings.samples_per_cell as u64;
        let wk = settings.wind_samples as u64;
        if !samples.fits(cells.len(), layout.wind.bins(), settings) {
            return Err(Error::Usage(format!(
                "the library samples ({} crossings, {} wind records) do not fit the layout ({} cells × {k}, {} wind bins × {wk})",
                samples.crossings.len(),
                samples.winds.len(),
                cells.len(),
                layout.wind.bins()
            )));
        }
        let Samples {
            crossings: samples,
            winds: records,
        } = samples;
        let details = layout.details;
        let damage = |s: &Spectrum, d: usize| s.damage(&reference[d]);
        let mut steps = 0;
        let crossings = cells
            .iter()
            .enumerate()
            .map(|(c, cell)| {
                let mine = &samples[c * k as usize..(c + 1) * k as usize];
                steps += mine.iter().map(|m| m.steps).sum::<u64>();
                let with_vehicle = (0..details)
                    .map(|d| average(&mine.iter().map(|m| &m.with_vehicle[d]).collect::<Vec<_>>()))
                    .collect();
                let wind_alone = (0..details)
                    .map(|d| average(&mine.iter().map(|m| &m.wind_alone[d]).collect::<Vec<_>>()))
                    .collect();
                let increment = (0..details)
                    .map(|d| {
                        mean_se(
                            &mine
                                .iter()
                                .map(|m| {
                                    damage(&m.with_vehicle[d], d) - damage(&m.wind_alone[d], d)
                                })
                                .collect::<Vec<_>>(),
                        )
                    })
                    .collect();
                let duration_s = mine.iter().map(|m| m.duration_s).sum::<f64>() / mine.len() as f64;
                CrossingResult {
                    cell: *cell,
                    samples: settings.samples_per_cell,
                    with_vehicle,
                    wind_alone,
                    duration_s,
                    increment,
                }
            })
            .collect();
        let per_hour = 3600.0 / settings.wind_record_s;
        let winds = (0..layout.wind.bins())
            .map(|b| {
                let mine = &records[b * wk as usize..(b + 1) * wk as usize];
                steps += mine.iter().map(|m| m.1).sum::<u64>();
                let per_hour_spectra: Vec<Spectrum> = (0..details)
                    .map(|d| {
                        average(&mine.iter().map(|m| &m.0[d]).collect::<Vec<_>>())
                            .scaled_counts(per_hour)
                    })
                    .collect();
                let damage_per_hour = (0..details)
                    .map(|d| {
                        mean_se(
                            &mine
                                .iter()
                                .map(|m| per_hour * damage(&m.0[d], d))
                                .collect::<Vec<_>>(),
                        )
                    })
                    .collect();
                WindResult {
                    bin: b,
                    samples: settings.wind_samples,
                    per_hour: per_hour_spectra,
                    damage_per_hour,
                }
            })
            .collect();
        if layout.classes.is_empty() {
            return Err(Error::Usage(
                "the library needs at least one vehicle class".into(),
            ));
        }
        Ok(Self {
            layout,
            crossings,
            winds,
            steps,
        })
    }

    /// Exposure weight of a crossing cell per crossing of a vehicle of the mix, given the wind
    /// bin and the traffic state: share × P(speed bin) × P(lane), zero for a forbidden class;
    /// P(lane) is the layout's lane share (issue #16: the study's 0.6/0.4 split, not 1/n).
    fn weight(&self, cell: &CrossingCell, state: TrafficState) -> f64 {
        let info = &self.layout.classes[cell.class];
        let allowed = match state {
            TrafficState::Open => true,
            TrafficState::Restricted => !info.high_profile,
            TrafficState::Closed => false,
        };
        if !allowed {
            return 0.0;
        }
        info.share / info.speeds_mps.len() as f64 * self.layout.lane_shares[cell.lane]
    }

    /// Per detail, the spectra (with vehicle, wind alone) of one crossing of a vehicle of the mix
    /// on road level `road`, with the wind-bin / traffic-state probabilities `p[bin][state]`
    /// (each row's entries weight that bin's cells; the everyday climate, or one storm's
    /// crossings per bin and state). The damage increment is D(first) − D(second).
    pub fn crossing_spectra(&self, road: usize, p: &[[f64; 3]]) -> (Vec<Spectrum>, Vec<Spectrum>) {
        let details = self.layout.details;
        let weights = self.cell_weights(road, p);
        let plus = (0..details)
            .map(|d| {
                Spectrum::weighted_union(weights.iter().map(|(w, c)| (*w, &c.with_vehicle[d])))
            })
            .collect();
        let minus = (0..details)
            .map(|d| Spectrum::weighted_union(weights.iter().map(|(w, c)| (*w, &c.wind_alone[d]))))
            .collect();
        (plus, minus)
    }

    /// The crossing cells of road level `road` with their exposure weight per crossing of a
    /// vehicle of the mix under the bin / state probabilities `p` (see [`Self::crossing_spectra`]).
    fn cell_weights(&self, road: usize, p: &[[f64; 3]]) -> Vec<(f64, &CrossingResult)> {
        self.crossings
            .iter()
            .filter(|c| c.cell.road == road)
            .map(|c| {
                let w: f64 = TrafficState::ALL
                    .iter()
                    .map(|st| p[c.cell.wind_bin][st.index()] * self.weight(&c.cell, *st))
                    .sum();
                (w, c)
            })
            .filter(|(w, _)| *w > 0.0)
            .collect()
    }

    /// Per detail, the everyday damage D = Σ_r X_r Σ_c w_c μ_c + H Σ_b p_b μ_b of a service
    /// life with `crossings_by_road[r]` crossings on road level r and `wind_hours` everyday
    /// hours (reference curves, stress factor 1), and its standard error from the cells'
    /// (cells are simulated on streams of their own, so independent:
    /// Var D = Σ_r X_r² Σ_c w_c² se_c² + H² Σ_b p_b² se_b²). None when a cell's SE is not
    /// estimated (one sample).
    pub fn everyday_damage_se(
        &self,
        crossings_by_road: &[f64],
        wind_hours: f64,
    ) -> Option<Vec<(f64, f64)>> {
        let p = &self.layout.wind.probability;
        let mut out = vec![(0.0, 0.0); self.layout.details];
        for (road, &x) in crossings_by_road.iter().enumerate() {
            for (w, c) in self.cell_weights(road, p) {
                for (slot, &(mean, se)) in out.iter_mut().zip(&c.increment) {
                    slot.0 += x * w * mean;
                    slot.1 += (x * w * se).powi(2);
                }
            }
        }
        for wind in &self.winds {
            let pb: f64 = p[wind.bin].iter().sum();
            for (slot, &(mean, se)) in out.iter_mut().zip(&wind.damage_per_hour) {
                slot.0 += wind_hours * pb * mean;
                slot.1 += (wind_hours * pb * se).powi(2);
            }
        }
        out.iter()
            .map(|&(d, var)| var.is_finite().then(|| (d, var.sqrt())))
            .collect()
    }

    /// The samples per cell that would bring the relative SE of every detail's everyday damage
    /// ([`Self::everyday_damage_se`]) down to `target_cov` at least cost: Neyman (1934)
    /// allocation (e.g. Cochran 1977, *Sampling Techniques*, ch. 5, optimum allocation),
    /// n_c ∝ a_c s_c for a cell of weight a_c (X_r w_c or H p_b) and per-sample standard
    /// deviation s_c (its SE × √n), scaled so that Σ a_c² s_c²/n_c = (target · D)²; the
    /// largest over the details, and never fewer than the cell has. Crossing cells in cell
    /// order, then wind bins. None when a SE is not estimated. The s_c are those of this
    /// library's samples, so the counts are an estimate: what an adaptive filling (not built
    /// yet) would aim at first.
    pub fn samples_for_cov(
        &self,
        target_cov: f64,
        crossings_by_road: &[f64],
        wind_hours: f64,
    ) -> Option<Vec<u32>> {
        let p = &self.layout.wind.probability;
        let details = self.layout.details;
        // Per cell: (its index, its samples, per detail a_c s_c).
        let mut cells: Vec<(usize, u32, Vec<f64>)> = Vec::new();
        let root = |n: u32| f64::from(n).sqrt();
        for (road, &x) in crossings_by_road.iter().enumerate() {
            for (w, c) in self.cell_weights(road, p) {
                let index = self
                    .crossings
                    .iter()
                    .position(|o| std::ptr::eq(o, c))
                    .unwrap_or(0);
                let a = c
                    .increment
                    .iter()
                    .map(|&(_, se)| x * w * se * root(c.samples));
                cells.push((index, c.samples, a.collect()));
            }
        }
        for (b, wind) in self.winds.iter().enumerate() {
            let pb: f64 = p[wind.bin].iter().sum();
            let a = wind
                .damage_per_hour
                .iter()
                .map(|&(_, se)| wind_hours * pb * se * root(wind.samples));
            cells.push((self.crossings.len() + b, wind.samples, a.collect()));
        }
        let damage = self.everyday_damage_se(crossings_by_road, wind_hours)?;
        let mut out: Vec<u32> = self
            .crossings
            .iter()
            .map(|c| c.samples)
            .chain(self.winds.iter().map(|w| w.samples))
            .collect();
        for d in 0..details {
            let total: f64 = cells.iter().map(|c| c.2[d]).sum();
            let budget = (target_cov * damage[d].0).powi(2);
            if total == 0.0 {
                // No everyday damage and no error (every range below the curve's cut-off).
                continue;
            }
            if !(total.is_finite() && budget > 0.0) {
                return None;
            }
            for (index, samples, a) in &cells {
                let n = (a[d] * total / budget).ceil();
                let n = if n < f64::from(u32::MAX) {
                    n as u32
                } else {
                    u32::MAX
                };
                out[*index] = out[*index].max(n).max(*samples);
            }
        }
        Some(out)
    }

    /// Per detail, the wind-only cycles of one everyday hour (climate-weighted over the bins).
    pub fn wind_hour(&self) -> Vec<Spectrum> {
        (0..self.layout.details)
            .map(|d| {
                Spectrum::weighted_union(self.winds.iter().map(|w| {
                    let p: f64 = self.layout.wind.probability[w.bin].iter().sum();
                    (p, &w.per_hour[d])
                }))
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A simulator with closed-form answers: each crossing adds one cycle of (class + 1) ×
    /// (lane + 1) × 10 MPa on top of the wind's cycles, and the wind gives one cycle of (speed / 2) MPa per second.
    struct Toy;
    impl Simulator for Toy {
        fn crossing(
            &self,
            layout: &Layout,
            cell: &CrossingCell,
            _: &mut StreamRng,
        ) -> Result<CrossingSample> {
            let wind = layout.wind.centres_mps[cell.wind_bin] / 2.0;
            let truck = 10.0 * ((cell.class + 1) * (cell.lane + 1)) as f64;
            let alone = Spectrum::from_pairs([(wind, 30.0)]);
            let with = Spectrum::weighted_union([
                (1.0, &alone),
                (1.0, &Spectrum::from_pairs([(truck, 1.0)])),
            ]);
            Ok(CrossingSample {
                with_vehicle: vec![with],
                wind_alone: vec![alone],
                duration_s: 30.0,
                steps: 1,
            })
        }
        fn wind_record(
            &self,
            wind_mps: f64,
            duration_s: f64,
            _: &mut StreamRng,
        ) -> Result<(Vec<Spectrum>, u64)> {
            Ok((
                vec![Spectrum::from_pairs([(wind_mps / 2.0, duration_s)])],
                1,
            ))
        }
    }

    fn layout() -> Layout {
        Layout {
            classes: vec![
                ClassInfo {
                    name: "car".into(),
                    share: 0.9,
                    high_profile: false,
                    speeds_mps: vec![25.0, 30.0],
                },
                ClassInfo {
                    name: "truck".into(),
                    share: 0.1,
                    high_profile: true,
                    speeds_mps: vec![22.0],
                },
            ],
            lane_shares: vec![0.7, 0.3],
            roads: vec![RoadLevel {
                label: "good".into(),
                phi_n0_m3: 8e-6,
            }],
            wind: WindBins {
                edges_mps: vec![0.0, 10.0, 17.9, 30.0],
                centres_mps: vec![5.0, 14.0, 24.0],
                probability: vec![[0.7, 0.0, 0.0], [0.1, 0.15, 0.0], [0.0, 0.0, 0.05]],
            },
            details: 1,
        }
    }

    /// Exposure: per crossing of the mix, the truck cycle (20 MPa in lane 0, 40 MPa in lane 1)
    /// counts with the probability of open traffic (0.8) times its share 0.1 times the lane's
    /// share (0.7, 0.3: the study's split, not 1/2); the car cycle (10, 20 MPa) with
    /// 0.9 × (0.8 + 0.15) and the same lane shares.
    /// Wind cycles per hour: 3600 × (0.7 × 2.5³ + 0.25 × 7³ + 0.05 × 12³) in cubed MPa, exactly.
    #[test]
    fn exposure_weights_follow_the_traffic_rules() {
        let lib = Library::build(
            &Toy,
            layout(),
            BuildSettings {
                samples_per_cell: 2,
                wind_samples: 2,
                wind_record_s: 600.0,
            },
            Seeds::new(1),
            &[crate::fatigue::sn::SnCurve::parse("aashto:C").unwrap()],
            &|_| {},
        )
        .unwrap();
        // Closed bin: no crossing cells; bins 0 and 1: 2 car speeds × 2 lanes; trucks only bin 0, 1.
        assert_eq!(lib.crossings.len(), 2 * (2 * 2 + 2));
        let (plus, minus) = lib.crossing_spectra(0, &lib.layout.wind.probability);
        let cube = |s: &Spectrum| s.pairs().map(|(r, n)| n * r.powi(3)).sum::<f64>();
        let increment = cube(&plus[0]) - cube(&minus[0]);
        let lanes = |c: f64| 0.7 * c.powi(3) + 0.3 * (2.0 * c).powi(3);
        let expected = 0.1 * 0.8 * lanes(20.0) + 0.9 * 0.95 * lanes(10.0);
        assert!(
            (increment - expected).abs() < 1e-9 * expected,
            "{increment} vs {expected}"
        );
        let hour = cube(&lib.wind_hour()[0]);
        let expected = 3600.0 * (0.7 * 2.5f64.powi(3) + 0.25 * 7f64.powi(3) + 0.05 * 12f64.powi(3));
        assert!((hour - expected).abs() < 1e-9 * expected);
        assert_eq!(lib.layout.wind.bin_of(12.0), 1);
        assert_eq!(lib.layout.wind.bin_of(99.0), 2);
    }

    /// Crossings whose truck cycle count is uniform on [0.5, 1.5] (per-sample SD 1/√12).
    struct Noisy;
    impl Simulator for Noisy {
        fn crossing(
            &self,
            layout: &Layout,
            cell: &CrossingCell,
            rng: &mut StreamRng,
        ) -> Result<CrossingSample> {
            use rand::RngExt;
            let mut out = Toy.crossing(layout, cell, rng)?;
            let truck = 10.0 * ((cell.class + 1) * (cell.lane + 1)) as f64;
            let n = 0.5 + rng.random::<f64>();
            out.with_vehicle = vec![Spectrum::weighted_union([
                (1.0, &out.wind_alone[0]),
                (n, &Spectrum::from_pairs([(truck, 1.0)])),
            ])];
            Ok(out)
        }
        fn wind_record(
            &self,
            wind_mps: f64,
            duration_s: f64,
            rng: &mut StreamRng,
        ) -> Result<(Vec<Spectrum>, u64)> {
            Toy.wind_record(wind_mps, duration_s, rng)
        }
    }

    /// The everyday damage's SE is the root of the weighted cell variances, and the Neyman
    /// counts bring it to the target: Σ a_c² s_c²/n_c ≤ (τ D)², within the rounding up of the
    /// counts (≥ 0.8 of the budget here), and below the uniform allocation of the same total.
    #[test]
    fn everyday_damage_se_and_neyman_counts() {
        let curve = crate::fatigue::sn::SnCurve::parse("aashto:C").unwrap();
        let k = 4;
        let lib = Library::build(
            &Noisy,
            layout(),
            BuildSettings {
                samples_per_cell: k,
                wind_samples: 2,
                wind_record_s: 600.0,
            },
            Seeds::new(7),
            std::slice::from_ref(&curve),
            &|_| {},
        )
        .unwrap();
        let (x, h) = ([1e6], 8760.0);
        let (d, se) = lib.everyday_damage_se(&x, h).unwrap()[0];
        let p = &lib.layout.wind.probability;
        let (mut mean, mut var) = (0.0, 0.0);
        for (w, c) in lib.cell_weights(0, p) {
            mean += x[0] * w * c.increment[0].0;
            var += (x[0] * w * c.increment[0].1).powi(2);
        }
        for wind in &lib.winds {
            let pb: f64 = p[wind.bin].iter().sum();
            mean += h * pb * wind.damage_per_hour[0].0;
            assert_eq!(wind.damage_per_hour[0].1, 0.0);
        }
        assert!((d - mean).abs() <= 1e-12 * d && (se - var.sqrt()).abs() <= 1e-12 * se);
        let cov = se / d;
        assert!(cov > 0.02, "{cov}");
        let counts = lib.samples_for_cov(0.02, &x, h).unwrap();
        let weights = lib.cell_weights(0, p);
        let var_with = |n: &dyn Fn(usize) -> f64| {
            weights
                .iter()
                .map(|(w, c)| {
                    let i = lib
                        .crossings
                        .iter()
                        .position(|o| std::ptr::eq(o, *c))
                        .unwrap();
                    let s = c.increment[0].1 * f64::from(k).sqrt();
                    (x[0] * w * s).powi(2) / n(i)
                })
                .sum::<f64>()
        };
        let neyman = var_with(&|i| f64::from(counts[i]));
        let budget = (0.02 * d).powi(2);
        assert!(
            neyman <= budget * (1.0 + 1e-12) && neyman >= 0.8 * budget,
            "{neyman} vs {budget}"
        );
        let crossing_total: u32 = counts[..lib.crossings.len()].iter().sum();
        let uniform = f64::from(crossing_total) / lib.crossings.len() as f64;
        assert!(var_with(&|_| uniform) > neyman);
        assert!(counts[lib.crossings.len()..].iter().all(|&n| n == 2));
    }
}
