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
//! Variance reduction and filling (METHOD.md §10; issue #16): a crossing cell's samples draw
//! their gross weights in strata of the class's distribution ([`WeightStratum`]) and are
//! reduced with the stratified estimator; with a target, the cells are filled in rounds of
//! Neyman counts ([`Samples::simulate`], [`Fill`]) until every judged detail's everyday damage
//! has the target's relative SE, or the cap.
//!
//! Exposure (METHOD.md §5–§7): wind bins are bins of the 10-min mean speed normal to the deck at
//! deck height; the everyday climate gives, per bin, the probability of each traffic state
//! (open; restricted: no high-profile vehicles; closed) from the total speed of each direction
//! sector. Classes take their shares of the traffic, speeds are equal-probability bins of each
//! class's speed distribution, and a lane takes its share of its direction's traffic over the number
//! of directions (`exposure::lane_shares`; the study's `[[vehicles.lane]] share`, issue #16).

use super::presence::{PresenceCell, PresenceLayout, PresenceResult, PresenceSample};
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
    /// The multiple-presence cells (`[library] multiple_presence`; None: off).
    pub presence: Option<PresenceLayout>,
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

/// A probability range [lo, hi) of a vehicle class's gross-weight distribution: the stratum a
/// crossing sample draws its gross weight from (METHOD.md §10, stratified sampling).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WeightStratum {
    pub lo: f64,
    pub hi: f64,
}

impl WeightStratum {
    /// The whole distribution (an unstratified library).
    pub const WHOLE: Self = Self { lo: 0.0, hi: 1.0 };

    /// Stratum `h` of `strata`: the edges 0, 1 − 4⁻¹, 1 − 4⁻², …, 1 − 4^{−(H−1)}, 1, each
    /// stratum above the first a quarter of the probability of the one below it, so that the
    /// upper tail, where a damage ∝ W^m (m = 3…5) lives, gets most of the samples (*assumed*
    /// scheme; for a lognormal W of COV 0.3 and m = 5, 4 strata cut the per-crossing COV of
    /// W⁵ from 2.8 to about 0.7 with an EN 1991-2 wander's scatter on top, METHOD.md §10).
    pub fn of(h: u32, strata: u32) -> Self {
        let edge = |k: u32| {
            if k == 0 {
                0.0
            } else if k >= strata {
                1.0
            } else {
                1.0 - 0.25f64.powi(k as i32)
            }
        };
        Self {
            lo: edge(h),
            hi: edge(h + 1),
        }
    }

    /// The stratum's probability.
    pub fn probability(&self) -> f64 {
        self.hi - self.lo
    }

    /// A draw of `dist` within the stratum by inversion, F⁻¹(lo + (hi − lo) U) with U uniform
    /// on (0, 1) (Rubinstein & Kroese 2017, *Simulation and the Monte Carlo Method*, §2.3.1,
    /// inverse-transform method): conditional on the stratum, the draw has the distribution's
    /// law. The whole range draws as [`Distribution::sample`] (an unstratified library keeps
    /// its draws).
    pub fn draw(&self, dist: &crate::vehicles::traffic::Distribution, rng: &mut StreamRng) -> f64 {
        use rand::RngExt;
        if *self == Self::WHOLE {
            return dist.sample(rng);
        }
        let u: f64 = rng.sample(rand::distr::Open01);
        dist.quantile(self.lo + self.probability() * u)
    }
}

/// What simulates cells: the coupled solver on the study's bridge (the scene).
pub trait Simulator: Sync {
    /// One crossing of `cell` (class, speed, lane, road class, wind speed from `layout`), its
    /// gross weight drawn within `weight` of the class's distribution.
    fn crossing(
        &self,
        layout: &Layout,
        cell: &CrossingCell,
        weight: WeightStratum,
        rng: &mut StreamRng,
    ) -> Result<CrossingSample>;
    /// One wind-only record of `duration_s` at normal speed `wind_mps`: per-detail spectra.
    fn wind_record(
        &self,
        wind_mps: f64,
        duration_s: f64,
        rng: &mut StreamRng,
    ) -> Result<(Vec<Spectrum>, u64)>;
    /// One multiple-presence window of `cell` (`presence` module): per detail, the spectra of
    /// all its vehicles together and of each alone over the counted interval.
    fn presence_window(
        &self,
        _layout: &Layout,
        _cell: &PresenceCell,
        _rng: &mut StreamRng,
    ) -> Result<PresenceSample> {
        Err(Error::Usage(
            "this simulator has no multiple-presence traffic windows".into(),
        ))
    }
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
    /// Per detail, per gross-weight stratum: the moments of the damage increments.
    pub moments: Vec<Vec<Moments>>,
}

/// A wind cell's result: cycles per hour per detail.
#[derive(Debug, Clone, PartialEq)]
pub struct WindResult {
    pub bin: usize,
    pub samples: u32,
    pub per_hour: Vec<Spectrum>,
    /// Per detail: mean and standard error of the damage per hour (reference curves).
    pub damage_per_hour: Vec<(f64, f64)>,
    /// Per detail: the moments of the damage per hour of its records (one stratum).
    pub moments: Vec<Moments>,
}

/// The library: every cell's spectra.
#[derive(Debug, Clone, PartialEq)]
pub struct Library {
    pub layout: Layout,
    pub crossings: Vec<CrossingResult>,
    pub winds: Vec<WindResult>,
    pub steps: u64,
    /// Gross-weight strata of the crossing cells (1: unstratified).
    pub weight_strata: u32,
    /// The multiple-presence cells, in [`super::presence::presence_cells`] order (empty: off).
    pub presence: Vec<PresenceResult>,
}

/// Settings of [`Library::build`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BuildSettings {
    /// Crossings per cell to begin with (a multiple of `weight_strata`).
    pub samples_per_cell: u32,
    /// Strata of each class's gross weight ([`WeightStratum::of`]; 1: unstratified).
    pub weight_strata: u32,
    /// Wind-only records per wind bin to begin with.
    pub wind_samples: u32,
    pub wind_record_s: f64,
}

impl BuildSettings {
    /// Unstratified settings (one gross-weight stratum).
    pub fn plain(samples_per_cell: u32, wind_samples: u32, wind_record_s: f64) -> Self {
        Self {
            samples_per_cell,
            weight_strata: 1,
            wind_samples,
            wind_record_s,
        }
    }
}

/// What the adaptive filling aims at (METHOD.md §10; issue #16): samples are added to the
/// cells in rounds until the relative SE of every judged detail's everyday damage of a service
/// life at the study's mean traffic ([`Library::everyday_damage_se`]) is at most `cov`, or
/// until the library has `max_samples` samples.
#[derive(Debug, Clone, Copy)]
pub struct Fill<'a> {
    pub cov: f64,
    pub max_samples: u64,
    /// Details whose everyday damage (reference curve, stress factor 1) is below this are not
    /// judged (their error does not matter to P_f).
    pub min_damage: f64,
    /// The service life's crossings per road level and its everyday hours.
    pub crossings_by_road: &'a [f64],
    pub wind_hours: f64,
}

/// Most rounds of the adaptive filling (each round at most quadruples a cell's samples).
pub const MAX_ROUNDS: u32 = 12;

/// Growth of a cell's samples in one round at most: the Neyman counts come from the current
/// samples' spread, which a few samples of a heavy-tailed damage tend to understate or
/// overstate, so a cell approaches its count in steps.
const MAX_GROWTH_PER_ROUND: u32 = 4;

/// Where the adaptive filling stands after a round (for the run's log).
#[derive(Debug, Clone, Copy)]
pub struct FillRound<'a> {
    /// 0: the initial samples.
    pub round: u32,
    pub samples: u64,
    /// Per detail, the COV of its everyday damage; None: not judged.
    pub covs: &'a [Option<f64>],
    /// Samples the next round adds (0: the filling ends here).
    pub adding: u64,
}

/// How the adaptive filling ended.
#[derive(Debug, Clone, PartialEq)]
pub enum FillOutcome {
    /// No filling asked for (`target_cov = 0`).
    Off,
    /// Every judged detail at or below the target.
    Reached { rounds: u32 },
    /// The cap was hit first (the run says what was reached; not an error).
    Capped { rounds: u32 },
    /// The rounds ran out first.
    OutOfRounds { rounds: u32 },
    /// The SEs are not estimated (one sample per stratum): nothing to fill to.
    NotEstimated,
}

/// Per gross-weight stratum h of a cell's samples (sample j in stratum j mod H), the sample
/// mean ȳ_h, the sample variance s_h² (NaN with one sample) and the count n_h.
fn stratum_moments(values: &[f64], strata: u32) -> Vec<Moments> {
    let h_count = strata as usize;
    (0..h_count)
        .map(|h| {
            let mine = values.iter().skip(h).step_by(h_count);
            let n = mine.clone().count() as f64;
            let mean = mine.clone().sum::<f64>() / n;
            let var = if n < 2.0 {
                f64::NAN
            } else {
                mine.map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0)
            };
            Moments { mean, var, n }
        })
        .collect()
}

/// A stratum's sample mean, sample variance and count.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Moments {
    pub mean: f64,
    pub var: f64,
    pub n: f64,
}

/// Mean and standard error of a cell from its strata's moments ([`stratum_moments`], stratum h
/// of probability p_h, [`WeightStratum::of`]): the stratified estimator ȳ = Σ_h p_h ȳ_h and its
/// variance estimate v(ȳ) = Σ_h p_h² s_h² / n_h (Cochran 1977, *Sampling Techniques*, 3rd ed.,
/// §5.2–5.3: unbiased for any n_h ≥ 1, the variance for n_h ≥ 2). With one stratum, the
/// sample mean and s/√n. SE NaN with one sample per stratum.
fn stratified_mean_se(moments: &[Moments]) -> (f64, f64) {
    let strata = moments.len() as u32;
    let (mut mean, mut var) = (0.0, 0.0);
    for (h, m) in moments.iter().enumerate() {
        let p = WeightStratum::of(h as u32, strata).probability();
        mean += p * m.mean;
        var += p * p * m.var / m.n;
    }
    (mean, var.sqrt())
}

/// Per cell and detail, the per-sample standard deviation the adaptive filling allocates with
/// ([`Library::allocation_sd`]): crossing cells in cell order, then wind bins.
#[derive(Debug, Clone, PartialEq)]
pub struct AllocationSd {
    pub crossings: Vec<Vec<f64>>,
    pub winds: Vec<Vec<f64>>,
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

/// The stratified average of per-sample spectra: the union of sample j with weight p_h / n_h,
/// h = j mod H (with one stratum, 1/n): the cycles whose damage is the stratified mean.
fn average(samples: &[&Spectrum], strata: u32) -> Spectrum {
    let per_stratum = (samples.len() / strata as usize).max(1) as f64;
    Spectrum::weighted_union(samples.iter().enumerate().map(|(j, s)| {
        let p = WeightStratum::of(j as u32 % strata, strata).probability();
        (p / per_stratum, *s)
    }))
}

/// One wind-only record: per-detail spectra and solver steps.
pub type WindSample = (Vec<Spectrum>, u64);

/// The simulated samples of every cell, in cell order: what the library is reduced from, and
/// what its cache on disk stores (`library_cache`).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Samples {
    /// Per crossing cell, its samples; sample j draws its gross weight from stratum j mod H.
    pub crossings: Vec<Vec<CrossingSample>>,
    /// Per wind bin, its records.
    pub winds: Vec<Vec<WindSample>>,
    /// Per multiple-presence cell ([`super::presence::presence_cells`]), its windows (empty
    /// without `[library] multiple_presence`).
    pub presence: Vec<Vec<PresenceSample>>,
}

impl Samples {
    /// Simulate every cell of `layout`: `settings`' initial samples, then, with `fill`, the
    /// adaptive rounds (Neyman counts from the samples so far, [`Library::samples_for_cov`],
    /// each cell's at most ×4 per round) until the target or the cap. Cell `i`'s sample `j`
    /// draws from the stream (seed, i, ConditionCell, j) whatever the round it is simulated
    /// in; wind cells follow the crossing cells in the numbering. The rounds are deterministic
    /// functions of the samples, and each round is simulated in parallel and collected in
    /// order, so the samples do not depend on the thread count.
    #[allow(clippy::too_many_arguments)]
    pub fn simulate(
        simulator: &dyn Simulator,
        layout: &Layout,
        settings: BuildSettings,
        seeds: Seeds,
        fill: Option<Fill<'_>>,
        reference: &[crate::fatigue::sn::SnCurve],
        progress: &(dyn Fn(u64) + Sync),
        note: &dyn Fn(FillRound<'_>),
        presence_started: &dyn Fn(u64),
        interrupt: &super::runner::Interrupt,
    ) -> Result<(Self, FillOutcome)> {
        let (mut samples, outcome) = Self::simulate_cells(
            simulator, layout, settings, seeds, fill, reference, progress, note, interrupt,
        )?;
        samples.extend_presence(
            simulator,
            layout,
            seeds,
            progress,
            presence_started,
            interrupt,
        )?;
        Ok((samples, outcome))
    }

    /// The windows of every multiple-presence cell (`layout.presence`), in parallel, collected
    /// in order: cell k's window j from the stream (seed, C + B + k, ConditionCell, j), C
    /// crossing cells and B wind bins before it. `started` is told how many windows are to be
    /// simulated before the first (for a progress bar of their own); `progress` counts each.
    fn extend_presence(
        &mut self,
        simulator: &dyn Simulator,
        layout: &Layout,
        seeds: Seeds,
        progress: &(dyn Fn(u64) + Sync),
        started: &dyn Fn(u64),
        interrupt: &super::runner::Interrupt,
    ) -> Result<()> {
        let Some(p) = &layout.presence else {
            return Ok(());
        };
        let cells = super::presence::presence_cells(p, layout.roads.len());
        let base = (crossing_cells(layout).len() + layout.wind.bins()) as u64;
        self.presence.resize(cells.len(), Vec::new());
        let jobs: Vec<(usize, u64)> = cells
            .iter()
            .enumerate()
            .flat_map(|(k, _)| {
                (self.presence[k].len() as u64..u64::from(p.windows)).map(move |j| (k, j))
            })
            .collect();
        if !jobs.is_empty() {
            started(jobs.len() as u64);
        }
        let new: Vec<PresenceSample> = jobs
            .par_iter()
            .map(|&(k, j)| {
                interrupt.check()?;
                let mut rng = seeds.sub_stream(base + k as u64, Purpose::ConditionCell, j);
                let out = simulator.presence_window(layout, &cells[k], &mut rng);
                progress(1);
                out
            })
            .collect::<Result<Vec<_>>>()?;
        for (&(k, _), sample) in jobs.iter().zip(new) {
            self.presence[k].push(sample);
        }
        Ok(())
    }

    /// The crossing and wind cells of [`Self::simulate`].
    #[allow(clippy::too_many_arguments)]
    fn simulate_cells(
        simulator: &dyn Simulator,
        layout: &Layout,
        settings: BuildSettings,
        seeds: Seeds,
        fill: Option<Fill<'_>>,
        reference: &[crate::fatigue::sn::SnCurve],
        progress: &(dyn Fn(u64) + Sync),
        note: &dyn Fn(FillRound<'_>),
        interrupt: &super::runner::Interrupt,
    ) -> Result<(Self, FillOutcome)> {
        let cells = crossing_cells(layout);
        let mut samples = Self {
            crossings: vec![Vec::new(); cells.len()],
            winds: vec![Vec::new(); layout.wind.bins()],
            presence: Vec::new(),
        };
        let initial: Vec<u32> = std::iter::repeat_n(settings.samples_per_cell, cells.len())
            .chain(std::iter::repeat_n(
                settings.wind_samples,
                layout.wind.bins(),
            ))
            .collect();
        samples.extend_to(
            simulator, layout, &cells, settings, seeds, &initial, progress, interrupt,
        )?;
        let Some(fill) = fill.filter(|f| f.cov > 0.0) else {
            return Ok((samples, FillOutcome::Off));
        };
        let mut rounds = 0;
        loop {
            // The filling judges the crossing and wind cells (the presence cells come after).
            let bare = Layout {
                presence: None,
                ..layout.clone()
            };
            let library = Library::from_samples(bare, settings, &samples, reference)?;
            let Some(wanted) = library.samples_for_cov(
                fill.cov,
                fill.crossings_by_road,
                fill.wind_hours,
                fill.min_damage,
            ) else {
                return Ok((samples, FillOutcome::NotEstimated));
            };
            let have = samples.counts();
            let total: u64 = have.iter().map(|&n| u64::from(n)).sum();
            let covs = library.judged_covs(&fill);
            let reached = covs.iter().flatten().all(|&c| c <= fill.cov);
            let strata = |i: usize| {
                if i < cells.len() {
                    settings.weight_strata
                } else {
                    1
                }
            };
            // The next round's counts, or how the filling ends here.
            let step = if reached {
                Err(FillOutcome::Reached { rounds })
            } else if rounds == MAX_ROUNDS {
                Err(FillOutcome::OutOfRounds { rounds })
            } else {
                // Each cell towards its Neyman count, at most ×4, in whole rounds of its strata.
                let mut next: Vec<u32> = wanted
                    .iter()
                    .zip(&have)
                    .enumerate()
                    .map(|(i, (&w, &h))| {
                        let k = strata(i);
                        w.min(h.saturating_mul(MAX_GROWTH_PER_ROUND)).div_ceil(k) * k
                    })
                    .collect();
                let added: u64 = next
                    .iter()
                    .zip(&have)
                    .map(|(&n, &h)| u64::from(n - h))
                    .sum();
                let room = fill.max_samples.saturating_sub(total);
                if added > room {
                    // Under the cap: every cell's addition scaled alike, in whole strata rounds.
                    let f = room as f64 / added as f64;
                    for (i, (n, &h)) in next.iter_mut().zip(&have).enumerate() {
                        let k = strata(i);
                        *n = h + ((f * f64::from(*n - h)) as u32 / k) * k;
                    }
                }
                if next == have {
                    Err(FillOutcome::Capped { rounds })
                } else {
                    Ok(next)
                }
            };
            let adding = match &step {
                Ok(next) => next
                    .iter()
                    .zip(&have)
                    .map(|(&n, &h)| u64::from(n - h))
                    .sum(),
                Err(_) => 0,
            };
            note(FillRound {
                round: rounds,
                samples: total,
                covs: &covs,
                adding,
            });
            let next = match step {
                Ok(next) => next,
                Err(outcome) => return Ok((samples, outcome)),
            };
            rounds += 1;
            samples.extend_to(
                simulator, layout, &cells, settings, seeds, &next, progress, interrupt,
            )?;
        }
    }

    /// The samples of each crossing cell, then of each wind bin.
    pub fn counts(&self) -> Vec<u32> {
        self.crossings
            .iter()
            .map(Vec::len)
            .chain(self.winds.iter().map(Vec::len))
            .map(|n| n as u32)
            .collect()
    }

    /// Simulate the samples that bring each cell (crossing cells, then wind bins) to `counts`,
    /// in parallel, appended in order.
    #[allow(clippy::too_many_arguments)]
    fn extend_to(
        &mut self,
        simulator: &dyn Simulator,
        layout: &Layout,
        cells: &[CrossingCell],
        settings: BuildSettings,
        seeds: Seeds,
        counts: &[u32],
        progress: &(dyn Fn(u64) + Sync),
        interrupt: &super::runner::Interrupt,
    ) -> Result<()> {
        let jobs = |have: &[usize], offset: usize| -> Vec<(usize, u64)> {
            have.iter()
                .enumerate()
                .flat_map(|(c, &n)| (n as u64..u64::from(counts[offset + c])).map(move |s| (c, s)))
                .collect()
        };
        let have: Vec<usize> = self.crossings.iter().map(Vec::len).collect();
        let crossing_jobs = jobs(&have, 0);
        let strata = settings.weight_strata;
        let new: Vec<CrossingSample> = crossing_jobs
            .par_iter()
            .map(|&(c, s)| {
                interrupt.check()?;
                let mut rng = seeds.sub_stream(c as u64, Purpose::ConditionCell, s);
                let weight = WeightStratum::of((s % u64::from(strata)) as u32, strata);
                let out = simulator.crossing(layout, &cells[c], weight, &mut rng);
                progress(1);
                out
            })
            .collect::<Result<Vec<_>>>()?;
        for (&(c, _), sample) in crossing_jobs.iter().zip(new) {
            self.crossings[c].push(sample);
        }
        let base = cells.len();
        let have: Vec<usize> = self.winds.iter().map(Vec::len).collect();
        let wind_jobs = jobs(&have, base);
        let new: Vec<WindSample> = wind_jobs
            .par_iter()
            .map(|&(b, s)| {
                interrupt.check()?;
                let mut rng = seeds.sub_stream((base + b) as u64, Purpose::ConditionCell, s);
                let out = simulator.wind_record(
                    layout.wind.centres_mps[b],
                    settings.wind_record_s,
                    &mut rng,
                );
                progress(1);
                out
            })
            .collect::<Result<Vec<_>>>()?;
        for (&(b, _), sample) in wind_jobs.iter().zip(new) {
            self.winds[b].push(sample);
        }
        Ok(())
    }

    /// The samples have the shape of a layout's cells: every crossing cell at least one round
    /// of the settings' strata, in whole rounds, and every wind bin at least one record.
    pub fn fits(&self, cells: usize, wind_bins: usize, settings: BuildSettings) -> bool {
        let k = settings.weight_strata.max(1) as usize;
        self.crossings.len() == cells
            && self.winds.len() == wind_bins
            && self
                .crossings
                .iter()
                .all(|c| !c.is_empty() && c.len() % k == 0)
            && self.winds.iter().all(|w| !w.is_empty())
    }
}

impl Library {
    /// Simulate every cell (in parallel over cells × samples; results reduced in cell order, so
    /// the library does not depend on the thread count), filled to `fill` if given.
    /// `reference` gives a curve per detail for the standard errors reported per cell. Cell
    /// `i`'s sample `j` draws from the stream (seed, i, ConditionCell, j); wind cells follow
    /// the crossing cells in the numbering.
    pub fn build(
        simulator: &dyn Simulator,
        layout: Layout,
        settings: BuildSettings,
        seeds: Seeds,
        fill: Option<Fill<'_>>,
        reference: &[crate::fatigue::sn::SnCurve],
        progress: &(dyn Fn(u64) + Sync),
    ) -> Result<(Self, FillOutcome)> {
        let (samples, outcome) = Samples::simulate(
            simulator,
            &layout,
            settings,
            seeds,
            fill,
            reference,
            progress,
            &|_: FillRound<'_>| {},
            &|_| {},
            &Default::default(),
        )?;
        Ok((
            Self::from_samples(layout, settings, &samples, reference)?,
            outcome,
        ))
    }

    /// The library from its simulated samples (a pure reduction: a library rebuilt from stored
    /// samples is identical to the one they were simulated for). Crossing cells are reduced
    /// with the stratified estimator of their gross-weight strata ([`stratified_mean_se`]).
    pub fn from_samples(
        layout: Layout,
        settings: BuildSettings,
        samples: &Samples,
        reference: &[crate::fatigue::sn::SnCurve],
    ) -> Result<Self> {
        let cells = crossing_cells(&layout);
        if !samples.fits(cells.len(), layout.wind.bins(), settings) {
            return Err(Error::Usage(format!(
                "the library samples ({} crossing cells, {} wind bins) do not fit the layout ({} cells in whole rounds of {} gross-weight strata, {} wind bins)",
                samples.crossings.len(),
                samples.winds.len(),
                cells.len(),
                settings.weight_strata,
                layout.wind.bins()
            )));
        }
        if layout.classes.is_empty() {
            return Err(Error::Usage(
                "the library needs at least one vehicle class".into(),
            ));
        }
        let presence_cells = layout.presence.as_ref().map_or(Vec::new(), |p| {
            super::presence::presence_cells(p, layout.roads.len())
        });
        if samples.presence.len() != presence_cells.len()
            || samples.presence.iter().any(Vec::is_empty)
        {
            return Err(Error::Usage(format!(
                "the library samples ({} multiple-presence cells) do not fit the layout ({} cells of at least one window)",
                samples.presence.len(),
                presence_cells.len()
            )));
        }
        let details = layout.details;
        let strata = settings.weight_strata;
        let damage = |s: &Spectrum, d: usize| s.damage(&reference[d]);
        let mut steps = 0;
        let crossings = cells
            .iter()
            .zip(&samples.crossings)
            .map(|(cell, mine)| {
                steps += mine.iter().map(|m| m.steps).sum::<u64>();
                let with_vehicle = (0..details)
                    .map(|d| {
                        average(
                            &mine.iter().map(|m| &m.with_vehicle[d]).collect::<Vec<_>>(),
                            strata,
                        )
                    })
                    .collect();
                let wind_alone = (0..details)
                    .map(|d| {
                        average(
                            &mine.iter().map(|m| &m.wind_alone[d]).collect::<Vec<_>>(),
                            strata,
                        )
                    })
                    .collect();
                let moments: Vec<Vec<Moments>> = (0..details)
                    .map(|d| {
                        stratum_moments(
                            &mine
                                .iter()
                                .map(|m| {
                                    damage(&m.with_vehicle[d], d) - damage(&m.wind_alone[d], d)
                                })
                                .collect::<Vec<_>>(),
                            strata,
                        )
                    })
                    .collect();
                let increment = moments.iter().map(|m| stratified_mean_se(m)).collect();
                let duration_s = mine.iter().map(|m| m.duration_s).sum::<f64>() / mine.len() as f64;
                CrossingResult {
                    cell: *cell,
                    samples: mine.len() as u32,
                    with_vehicle,
                    wind_alone,
                    duration_s,
                    increment,
                    moments,
                }
            })
            .collect();
        let per_hour = 3600.0 / settings.wind_record_s;
        let winds = samples
            .winds
            .iter()
            .enumerate()
            .map(|(b, mine)| {
                steps += mine.iter().map(|m| m.1).sum::<u64>();
                let per_hour_spectra: Vec<Spectrum> = (0..details)
                    .map(|d| {
                        average(&mine.iter().map(|m| &m.0[d]).collect::<Vec<_>>(), 1)
                            .scaled_counts(per_hour)
                    })
                    .collect();
                let moments: Vec<Moments> = (0..details)
                    .map(|d| {
                        stratum_moments(
                            &mine
                                .iter()
                                .map(|m| per_hour * damage(&m.0[d], d))
                                .collect::<Vec<_>>(),
                            1,
                        )[0]
                    })
                    .collect();
                let damage_per_hour = moments
                    .iter()
                    .map(|m| stratified_mean_se(std::slice::from_ref(m)))
                    .collect();
                WindResult {
                    bin: b,
                    samples: mine.len() as u32,
                    per_hour: per_hour_spectra,
                    damage_per_hour,
                    moments,
                }
            })
            .collect();
        let presence = presence_cells
            .iter()
            .zip(&samples.presence)
            .map(|(cell, mine)| {
                steps += mine.iter().map(|m| m.steps).sum::<u64>();
                let flow = layout
                    .presence
                    .as_ref()
                    .map_or(0.0, |p| p.flow_levels_vph[cell.level]);
                super::presence::reduce(*cell, flow, mine, details, reference)
            })
            .collect();
        Ok(Self {
            layout,
            crossings,
            winds,
            presence,
            steps,
            weight_strata: strata,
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
        self.everyday_damage_se_with(crossings_by_road, wind_hours, &[])
    }

    /// [`Self::everyday_damage_se`] with the multiple-presence cells at `presence_hours[k]`
    /// hours of traffic each (k in [`Self::presence`] order; missing: 0 h): their increments
    /// I_k per hour add H_k I_k to D and (H_k se_k)² to its variance (each cell on streams of
    /// its own, independent of the others). The reported SE is then that of D, single
    /// crossings and increments together, as the crossing cells' SE enters P_f's.
    pub fn everyday_damage_se_with(
        &self,
        crossings_by_road: &[f64],
        wind_hours: f64,
        presence_hours: &[f64],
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
        for (cell, &h) in self.presence.iter().zip(presence_hours) {
            for (slot, &(mean, se)) in out.iter_mut().zip(&cell.increment) {
                slot.0 += h * mean;
                slot.1 += (h * se).powi(2);
            }
        }
        out.iter()
            .map(|&(d, var)| var.is_finite().then(|| (d, var.sqrt())))
            .collect()
    }

    /// Per detail, the relative SE of the everyday damage ([`Self::everyday_damage_se`]) of
    /// the details `fill` judges (those whose everyday damage is at least its `min_damage`);
    /// None for a detail not judged. All None when a SE is not estimated.
    pub fn judged_covs(&self, fill: &Fill<'_>) -> Vec<Option<f64>> {
        match self.everyday_damage_se(fill.crossings_by_road, fill.wind_hours) {
            Some(d) => d
                .iter()
                .map(|&(d, se)| (d > 0.0 && d >= fill.min_damage).then(|| se / d))
                .collect(),
            None => vec![None; self.layout.details],
        }
    }

    /// Per cell and detail, the per-sample standard deviation the Neyman counts are computed
    /// with: not the cell's own s_c, but a pooled model of it. Within a vehicle class, stratum h
    /// and detail, the squared coefficient of variation of a crossing's damage increment is
    /// taken as common to the class's cells (speed bin, lane, road level, wind bin), and
    /// estimated by pooling, c² = Σ_c (n_ch − 1) s_ch² / Σ_c (n_ch − 1) ȳ_ch²; a cell's s_c² is
    /// then H Σ_h p_h² c_h² ȳ_ch² (the per-sample variance of a stratified cell of n = H n_h
    /// samples, v = s_c²/n). Wind bins pool their c² per detail alike. Why: steering a cell's
    /// count by its own 1-degree-of-freedom s_ch starves the cells whose spread happens to be
    /// understated, which keep that understated SE, so the filled library's reported SE was
    /// about half its true spread (METHOD.md §10; measured s²/σ² = 3.1 over 400 seeds). The
    /// pooled c² has the degrees of freedom of all the class's cells, and the counts no
    /// longer depend on a cell's own s_ch, so its reported SE keeps the stratified
    /// estimator's unbiased variance (*assumed* model; a poor one only costs samples, the
    /// reported SE does not rest on it).
    pub fn allocation_sd(&self) -> AllocationSd {
        let details = self.layout.details;
        let strata = self.weight_strata as usize;
        let classes = self.layout.classes.len();
        // Pooled Σ (n − 1) s² and Σ (n − 1) ȳ² per (class, stratum, detail), then per detail
        // for the wind bins.
        let mut num = vec![0.0; classes * strata * details];
        let mut den = vec![0.0; classes * strata * details];
        let slot = |class: usize, h: usize, d: usize| (class * strata + h) * details + d;
        for c in &self.crossings {
            for (d, per_stratum) in c.moments.iter().enumerate() {
                for (h, m) in per_stratum.iter().enumerate() {
                    if m.n >= 2.0 {
                        num[slot(c.cell.class, h, d)] += (m.n - 1.0) * m.var;
                        den[slot(c.cell.class, h, d)] += (m.n - 1.0) * m.mean * m.mean;
                    }
                }
            }
        }
        let ratio = |n: f64, d: f64| if d > 0.0 { n / d } else { 0.0 };
        let crossings = self
            .crossings
            .iter()
            .map(|c| {
                (0..details)
                    .map(|d| {
                        let v: f64 = c.moments[d]
                            .iter()
                            .enumerate()
                            .map(|(h, m)| {
                                let p = WeightStratum::of(h as u32, strata as u32).probability();
                                let i = slot(c.cell.class, h, d);
                                p * p * ratio(num[i], den[i]) * m.mean * m.mean
                            })
                            .sum();
                        (strata as f64 * v).sqrt()
                    })
                    .collect()
            })
            .collect();
        let mut wind_num = vec![0.0; details];
        let mut wind_den = vec![0.0; details];
        for w in &self.winds {
            for (d, m) in w.moments.iter().enumerate() {
                if m.n >= 2.0 {
                    wind_num[d] += (m.n - 1.0) * m.var;
                    wind_den[d] += (m.n - 1.0) * m.mean * m.mean;
                }
            }
        }
        let winds = self
            .winds
            .iter()
            .map(|w| {
                w.moments
                    .iter()
                    .enumerate()
                    .map(|(d, m)| ratio(wind_num[d], wind_den[d]).sqrt() * m.mean.abs())
                    .collect()
            })
            .collect();
        AllocationSd { crossings, winds }
    }

    /// The samples per cell that would bring the relative SE of every detail's everyday damage
    /// ([`Self::everyday_damage_se`]) of at least `min_damage` down to `target_cov` at least
    /// cost: Neyman (1934) allocation (e.g. Cochran 1977, *Sampling Techniques*, ch. 5,
    /// optimum allocation), n_c ∝ a_c s_c for a cell of weight a_c (X_r w_c or H p_b) and
    /// per-sample standard deviation s_c from the pooled model of [`Self::allocation_sd`]
    /// (not the cell's own spread), scaled so that Σ a_c² s_c²/n_c = (target · D)²;
    /// the largest over the details, never fewer than the cell has, and a crossing cell's in
    /// whole rounds of its strata. Crossing cells in cell order, then wind bins. None when a
    /// SE is not estimated. The s_c are estimates from this library's samples, so the counts
    /// are too: what the adaptive filling ([`Samples::simulate`]) aims at next.
    pub fn samples_for_cov(
        &self,
        target_cov: f64,
        crossings_by_road: &[f64],
        wind_hours: f64,
        min_damage: f64,
    ) -> Option<Vec<u32>> {
        let p = &self.layout.wind.probability;
        let details = self.layout.details;
        // Per cell: (its index, its samples, its strata, per detail a_c s_c).
        let mut cells: Vec<(usize, u32, u32, Vec<f64>)> = Vec::new();
        let sd = self.allocation_sd();
        for (road, &x) in crossings_by_road.iter().enumerate() {
            for (w, c) in self.cell_weights(road, p) {
                let index = self
                    .crossings
                    .iter()
                    .position(|o| std::ptr::eq(o, c))
                    .unwrap_or(0);
                let a = sd.crossings[index].iter().map(|&s| x * w * s);
                cells.push((index, c.samples, self.weight_strata, a.collect()));
            }
        }
        for (b, wind) in self.winds.iter().enumerate() {
            let pb: f64 = p[wind.bin].iter().sum();
            let a = sd.winds[b].iter().map(|&s| wind_hours * pb * s);
            cells.push((self.crossings.len() + b, wind.samples, 1, a.collect()));
        }
        let damage = self.everyday_damage_se(crossings_by_road, wind_hours)?;
        let mut out: Vec<u32> = self
            .crossings
            .iter()
            .map(|c| c.samples)
            .chain(self.winds.iter().map(|w| w.samples))
            .collect();
        for d in 0..details {
            let total: f64 = cells.iter().map(|c| c.3[d]).sum();
            let budget = (target_cov * damage[d].0).powi(2);
            if total == 0.0 || damage[d].0 < min_damage {
                // No everyday damage and no error (every range below the curve's cut-off), or
                // a detail whose damage is too small to matter.
                continue;
            }
            if !(total.is_finite() && budget > 0.0) {
                return None;
            }
            for (index, samples, strata, a) in &cells {
                let n = (a[d] * total / budget).ceil();
                let n = if n < f64::from(u32::MAX / 2) {
                    (n as u32).div_ceil(*strata) * strata
                } else {
                    u32::MAX / 2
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
            _: WeightStratum,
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
            presence: None,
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
            BuildSettings::plain(2, 2, 600.0),
            Seeds::new(1),
            None,
            &[crate::fatigue::sn::SnCurve::parse("aashto:C").unwrap()],
            &|_| {},
        )
        .unwrap()
        .0;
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
            _: WeightStratum,
            rng: &mut StreamRng,
        ) -> Result<CrossingSample> {
            use rand::RngExt;
            let mut out = Toy.crossing(layout, cell, WeightStratum::WHOLE, rng)?;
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
            BuildSettings::plain(k, 2, 600.0),
            Seeds::new(7),
            None,
            std::slice::from_ref(&curve),
            &|_| {},
        )
        .unwrap()
        .0;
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
        let counts = lib.samples_for_cov(0.02, &x, h, 0.0).unwrap();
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

    /// Crossings whose only cycle is 100 · W MPa, W lognormal of mean 1 and COV 0.5 drawn in
    /// the sample's gross-weight stratum; wind alone gives nothing, the wind records a fixed
    /// cycle. Under a pure slope-3 curve a crossing's damage is D₁₀₀ W³, of mean
    /// D₁₀₀ E[W³] = D₁₀₀ exp(3ζ²) (lognormal moments E[Wᵏ] = exp(kλ + k²ζ²/2), λ = −ζ²/2,
    /// ζ² = ln 1.25; Ang & Tang 2007, eq. 3.29) and per-crossing variance
    /// D₁₀₀² (exp(15ζ²) − exp(6ζ²)): a COV of 2.5, heavy-tailed like the rib-to-deck weld's W⁵.
    struct Heavy;
    const HEAVY: crate::vehicles::traffic::Distribution =
        crate::vehicles::traffic::Distribution::LogNormal {
            mean: 1.0,
            cov: 0.5,
        };
    impl Simulator for Heavy {
        fn crossing(
            &self,
            _: &Layout,
            _: &CrossingCell,
            weight: WeightStratum,
            rng: &mut StreamRng,
        ) -> Result<CrossingSample> {
            let w = weight.draw(&HEAVY, rng);
            Ok(CrossingSample {
                with_vehicle: vec![Spectrum::from_pairs([(100.0 * w, 1.0)])],
                wind_alone: vec![Spectrum::default()],
                duration_s: 30.0,
                steps: 1,
            })
        }
        fn wind_record(
            &self,
            _: f64,
            duration_s: f64,
            _: &mut StreamRng,
        ) -> Result<(Vec<Spectrum>, u64)> {
            Ok((vec![Spectrum::from_pairs([(5.0, duration_s)])], 1))
        }
    }

    /// One crossing cell (one class, speed, lane, road, open wind bin).
    fn one_cell() -> Layout {
        Layout {
            classes: vec![ClassInfo {
                name: "truck".into(),
                share: 1.0,
                high_profile: false,
                speeds_mps: vec![25.0],
            }],
            lane_shares: vec![1.0],
            roads: vec![RoadLevel {
                label: "good".into(),
                phi_n0_m3: 8e-6,
            }],
            wind: WindBins {
                edges_mps: vec![0.0, 17.9],
                centres_mps: vec![9.0],
                probability: vec![[1.0, 0.0, 0.0]],
            },
            details: 1,
            presence: None,
        }
    }

    fn slope3() -> crate::fatigue::sn::SnCurve {
        crate::fatigue::sn::SnCurve::parse("aashto:C/continue").unwrap()
    }

    /// A stratum's draws stay within its quantiles, and the strata's probabilities are
    /// 3/4, 3/16, 3/64, 1/64 and sum to 1.
    #[test]
    fn weight_strata_partition_the_distribution() {
        let p: Vec<f64> = (0..4)
            .map(|h| WeightStratum::of(h, 4).probability())
            .collect();
        assert_eq!(p, [0.75, 0.1875, 0.046875, 0.015625]);
        assert_eq!(WeightStratum::of(0, 1), WeightStratum::WHOLE);
        let mut rng = Seeds::new(5).sub_stream(0, Purpose::ConditionCell, 0);
        for h in 0..4 {
            let s = WeightStratum::of(h, 4);
            let (lo, hi) = (
                HEAVY.quantile(s.lo.max(1e-300)),
                HEAVY.quantile(s.hi.min(1.0 - 1e-16)),
            );
            for _ in 0..200 {
                let w = s.draw(&HEAVY, &mut rng);
                assert!(w >= lo && w <= hi && w.is_finite() && w > 0.0, "{h}: {w}");
            }
        }
    }

    /// The stratified estimator is unbiased and cuts the variance (Cochran 1977, §5.2): over
    /// R = 400 libraries of one cell with 8 crossings (4 strata × 2), the mean of the cell's
    /// damage estimate lies within 3.5 of its standard errors of the closed form D₁₀₀ exp(3ζ²)
    /// (a z-test: a false alarm has probability 5e-4), its variance over the libraries is below
    /// a quarter of plain Monte Carlo's exact D₁₀₀² (exp(15ζ²) − exp(6ζ²)) / 8 (the strata cut
    /// it about 19-fold for this W³, by quadrature), and the reported SE² averages to the
    /// variance over the libraries within [0.6, 1.6] (the spread of a variance estimate of
    /// 400 heavy-tailed replicates).
    #[test]
    fn stratified_estimator_is_unbiased_on_a_lognormal_closed_form() {
        let curve = slope3();
        let d100 = Spectrum::from_pairs([(100.0, 1.0)]).damage(&curve);
        let z2 = 1.25f64.ln();
        let exact = d100 * (3.0 * z2).exp();
        let plain_var = d100 * d100 * ((15.0 * z2).exp() - (6.0 * z2).exp()) / 8.0;
        let settings = BuildSettings {
            samples_per_cell: 8,
            weight_strata: 4,
            wind_samples: 2,
            wind_record_s: 60.0,
        };
        let r = 400;
        let (mut means, mut se2) = (Vec::new(), 0.0);
        for seed in 0..r {
            let (lib, _) = Library::build(
                &Heavy,
                one_cell(),
                settings,
                Seeds::new(seed),
                None,
                std::slice::from_ref(&curve),
                &|_| {},
            )
            .unwrap();
            let (m, se) = lib.crossings[0].increment[0];
            // The stratified spectra carry the stratified mean.
            let spectrum = lib.crossings[0].with_vehicle[0].damage(&curve);
            assert!((spectrum - m).abs() <= 1e-12 * m);
            means.push(m);
            se2 += se * se / f64::from(r as u32);
        }
        let n = f64::from(r as u32);
        let mean = means.iter().sum::<f64>() / n;
        let var = means.iter().map(|m| (m - mean).powi(2)).sum::<f64>() / (n - 1.0);
        let z = (mean - exact) / (var / n).sqrt();
        println!(
            "stratified: mean/exact {:.4}, z {z:.2}, variance vs plain 1/{:.1}, SE²/variance {:.3}",
            mean / exact,
            plain_var / var,
            se2 / var
        );
        assert!(z.abs() < 3.5, "mean {mean} vs {exact}: z = {z}");
        assert!(
            var < plain_var / 4.0,
            "stratified {var} vs plain {plain_var}"
        );
        assert!(
            (0.6..1.6).contains(&(se2 / var)),
            "SE² {se2} vs variance {var}"
        );
    }

    fn fill_exposure() -> (Vec<f64>, f64) {
        (vec![1e6], 8760.0)
    }

    /// Adaptive filling to 2 %: reached, every cell in whole rounds of its strata, the reported
    /// COV at or below the target; bit-identical samples with 1 and 2 threads; a cap below
    /// what the target needs stops there, not with an error, and says so.
    #[test]
    fn adaptive_filling_reaches_its_target_independent_of_threads() {
        let curve = slope3();
        let (x, h) = fill_exposure();
        let fill = Fill {
            cov: 0.02,
            max_samples: 100_000,
            min_damage: 0.0,
            crossings_by_road: &x,
            wind_hours: h,
        };
        let settings = BuildSettings {
            samples_per_cell: 8,
            weight_strata: 4,
            wind_samples: 2,
            wind_record_s: 60.0,
        };
        let run = |threads: usize, fill: Fill<'_>| {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            pool.install(|| {
                Samples::simulate(
                    &Heavy,
                    &layout_with_trucks(),
                    settings,
                    Seeds::new(3),
                    Some(fill),
                    std::slice::from_ref(&curve),
                    &|_| {},
                    &|_: FillRound<'_>| {},
                    &|_| {},
                    &Default::default(),
                )
                .unwrap()
            })
        };
        let (one, outcome) = run(1, fill);
        let (two, _) = run(2, fill);
        assert_eq!(one, two);
        assert!(
            matches!(outcome, FillOutcome::Reached { rounds } if rounds >= 1),
            "{outcome:?}"
        );
        let lib = Library::from_samples(
            layout_with_trucks(),
            settings,
            &one,
            std::slice::from_ref(&curve),
        )
        .unwrap();
        let cov = lib.judged_covs(&fill)[0].unwrap();
        assert!(cov <= 0.02, "{cov}");
        let counts = one.counts();
        assert!(
            counts[..lib.crossings.len()]
                .iter()
                .all(|n| n % 4 == 0 && *n >= 8)
        );
        let total: u64 = counts.iter().map(|&n| u64::from(n)).sum();
        println!("filled: {outcome:?}, {total} samples, COV {cov:.4}, counts {counts:?}");
        // A cap at half of that: stopped at or below it, COV above the target.
        let capped = Fill {
            max_samples: total / 2,
            ..fill
        };
        let (few, outcome) = run(2, capped);
        assert!(matches!(outcome, FillOutcome::Capped { .. }), "{outcome:?}");
        let used: u64 = few.counts().iter().map(|&n| u64::from(n)).sum();
        assert!(used <= total / 2, "{used} of {}", total / 2);
        let lib = Library::from_samples(layout_with_trucks(), settings, &few, &[curve]).unwrap();
        assert!(lib.judged_covs(&capped)[0].unwrap() > 0.02);
    }

    /// Two speed bins and two lanes of unequal share: cells of unequal weight, so the Neyman
    /// counts differ from cell to cell.
    fn layout_with_trucks() -> Layout {
        let mut l = one_cell();
        l.classes[0].speeds_mps = vec![22.0, 28.0];
        l.lane_shares = vec![0.8, 0.2];
        l
    }
    /// Crossings whose cycle count is 0.8 + 0.4 u, u uniform on the sample's stratum of (0, 1):
    /// light-tailed, and the same in every cell.
    struct Uniform;
    impl Simulator for Uniform {
        fn crossing(
            &self,
            _: &Layout,
            _: &CrossingCell,
            weight: WeightStratum,
            rng: &mut StreamRng,
        ) -> Result<CrossingSample> {
            use rand::RngExt;
            let u = weight.lo + weight.probability() * rng.random::<f64>();
            Ok(CrossingSample {
                with_vehicle: vec![Spectrum::from_pairs([(20.0, 0.8 + 0.4 * u)])],
                wind_alone: vec![Spectrum::default()],
                duration_s: 30.0,
                steps: 1,
            })
        }
        fn wind_record(&self, _: f64, _: f64, _: &mut StreamRng) -> Result<(Vec<Spectrum>, u64)> {
            Ok((vec![Spectrum::default()], 1))
        }
    }

    /// A library of the default study's shape: 2 classes × 4 speed bins × 2 lanes × 3 road
    /// levels × 3 wind bins = 144 crossing cells, 72 per class.
    fn layout_144() -> Layout {
        let speeds = vec![20.0, 24.0, 28.0, 32.0];
        let class = |name: &str, share| ClassInfo {
            name: name.into(),
            share,
            high_profile: false,
            speeds_mps: speeds.clone(),
        };
        let road = |l: &str| RoadLevel {
            label: l.into(),
            phi_n0_m3: 8e-6,
        };
        Layout {
            classes: vec![class("car", 0.8), class("truck", 0.2)],
            lane_shares: vec![0.3, 0.7],
            roads: vec![road("a"), road("b"), road("c")],
            wind: WindBins {
                edges_mps: vec![0.0, 5.0, 10.0, 17.9],
                centres_mps: vec![2.5, 7.5, 12.0],
                probability: vec![[0.5, 0.0, 0.0], [0.3, 0.0, 0.0], [0.2, 0.0, 0.0]],
            },
            details: 1,
            presence: None,
        }
    }

    /// The filled library's reported SE is its true spread (issue #16, test 4 at the library
    /// level). 400 libraries of [`layout_144`] with independent seeds, 2 gross-weight strata,
    /// 2 crossings per stratum to begin with, filled to a COV of 0.25 % (about 3× the initial
    /// samples): the variance of the everyday damage over the seeds against the mean of the
    /// reported SE². With 400 near-normal draws the sample variance has a relative SD of
    /// √(2/399) = 0.071, so the ratio of a correct SE lies within [0.80, 1.20] (≈ 2.8 SD).
    /// Measured: 1.007, and the spread 0.24 % (target met). Steering the counts by each cell's
    /// own 1-degree-of-freedom spread instead (the filling until 2026-12-25) gave 2.97 with a
    /// spread of 0.39 %: the cells whose spread happened to be understated were starved.
    #[test]
    fn filled_library_reports_its_true_spread() {
        let curve = crate::fatigue::sn::SnCurve::parse("aashto:C").unwrap();
        let x = [1.2e7, 1.2e7, 1.25e7];
        let fill = Fill {
            cov: 0.0025,
            max_samples: 1_000_000,
            min_damage: 0.0,
            crossings_by_road: &x,
            wind_hours: 876_000.0,
        };
        let settings = BuildSettings {
            samples_per_cell: 4,
            weight_strata: 2,
            wind_samples: 2,
            wind_record_s: 600.0,
        };
        let (mut d, mut se2) = (Vec::new(), Vec::new());
        for seed in 0..400 {
            let (lib, outcome) = Library::build(
                &Uniform,
                layout_144(),
                settings,
                Seeds::new(seed),
                Some(fill),
                std::slice::from_ref(&curve),
                &|_| {},
            )
            .unwrap();
            assert!(
                matches!(outcome, FillOutcome::Reached { .. }),
                "{outcome:?}"
            );
            let (mean, se) = lib.everyday_damage_se(&x, fill.wind_hours).unwrap()[0];
            d.push(mean);
            se2.push(se * se);
        }
        let n = d.len() as f64;
        let mean = d.iter().sum::<f64>() / n;
        let var = d.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0);
        let reported = se2.iter().sum::<f64>() / n;
        let ratio = var / reported;
        println!(
            "spread {:.4} %, ratio {ratio:.3}",
            100.0 * var.sqrt() / mean
        );
        assert!((0.80..=1.20).contains(&ratio), "s²/σ² = {ratio}");
        assert!(var.sqrt() / mean <= 1.2 * fill.cov, "{}", var.sqrt() / mean);
    }
}
