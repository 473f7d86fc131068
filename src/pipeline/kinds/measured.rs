//! The measured-spectrum study: truck passages with a measured stress-range spectrum per class,
//! traffic growth, corrosion of the detail and the resistance scatter (foundation issue).

use super::runner::{RealisationModel, StopRule, Table, TailSums};
use super::tables::{self, ANNUAL_FILE, REALISATIONS_FILE};
use crate::fatigue::corrosion::{CategoryMigration, Penetration};
use crate::fatigue::damage_table::DamageTable;
use crate::fatigue::sn::{SnCurve, TailRule};
use crate::fatigue::spectrum::Spectrum;
use crate::lifecycle::path::{Life, life_to_horizon};
use crate::lifecycle::{Ageing, ConditionalModel, EstimatorSums, TruckSpectra, YearState};
use crate::random::{Purpose, Seeds};
use crate::sampler::resistance::Resistance;
use crate::sampler::traffic::TrafficDraw;
use crate::study::Plan;
use crate::study::lifecycle::MeasuredSpectra;
use arrow_array::RecordBatch;
use arrow_schema::ArrowError;

/// The detail under every S-N tail rule at once ([`TailRule::ALL`]): the damage functions of
/// each stage under the three curves, each rule's conditional estimator, and the stress factors
/// at which nominal paths are needed — the realisation's own e first, then the union of the
/// rules' conditional factors (issue #20: one pass over the years judges all three rules, each
/// bound searched and each power formed once).
struct Judged {
    spectra: TruckSpectra,
    /// Per rule, its conditional estimator and the indices of its factors in `factors` (≥ 1).
    rules: Vec<(ConditionalModel, Vec<usize>)>,
    /// The conditional factors (`factors[0]`, the realisation's own e, is set per realisation).
    factors: Vec<f64>,
}

/// A realisation's nominal paths under every rule ([`TruckSpectra::paths`]' layout).
struct Paths {
    values: Vec<f64>,
    factors: usize,
    rules: usize,
}

impl Paths {
    /// D_nom at the end of year `y` (0-based) at factor `j` under rule `rule`.
    fn at(&self, y: usize, j: usize, rule: usize) -> f64 {
        self.values[(y * self.factors + j) * self.rules + rule]
    }
}

impl Judged {
    /// Every stage of each rule's migration judged under its own curve, with each rule's
    /// conditional estimator in closed form when every stage is the same single slope
    /// (METHOD.md §8). `migration_of(rule)`: the migration under that tail rule.
    fn new(
        plan: &Plan,
        measured: &MeasuredSpectra,
        migration_of: impl Fn(TailRule) -> CategoryMigration,
    ) -> Self {
        let migrations: Vec<CategoryMigration> =
            TailRule::ALL.iter().map(|&t| migration_of(t)).collect();
        // One passage of the mix: the share-weighted union of the class spectra. Damage is
        // linear in the counts, so Σ_c share_c D_c(k) = D_mix(k) for any curve and stress
        // factor (the same terms summed in another order: equal to round-off), judged once per
        // year instead of once per class (issue #20: 1.6× faster on the measured study).
        let mix = Spectrum::weighted_union(measured.classes.iter().map(|c| (c.share, &c.spectrum)));
        let stages = migrations[0].stages();
        let per_stage = (0..stages)
            .map(|s| {
                let curves: Vec<SnCurve> = migrations.iter().map(|m| m.curve(s).clone()).collect();
                DamageTable::new(&mix, &curves)
            })
            .collect();
        let mut factors = vec![1.0];
        let rules = migrations
            .iter()
            .map(|migration| {
                let slopes: Vec<Option<f64>> = (0..migration.stages())
                    .map(|s| migration.curve(s).single_slope())
                    .collect();
                let single_slope = match slopes.first() {
                    Some(Some(m)) if slopes.iter().all(|s| *s == Some(*m)) => Some(*m),
                    _ => None,
                };
                let conditional = ConditionalModel::new(plan.resistance, single_slope);
                let at = conditional
                    .stress_factors()
                    .into_iter()
                    .map(|e| {
                        let found = factors[1..].iter().position(|&f| f == e);
                        found.map_or_else(
                            || {
                                factors.push(e);
                                factors.len() - 1
                            },
                            |i| i + 1,
                        )
                    })
                    .collect();
                (conditional, at)
            })
            .collect();
        Self {
            spectra: TruckSpectra { per_stage },
            rules,
            factors,
        }
    }

    /// The nominal paths D_nom(y; e) of every factor under every rule, for the realisation's
    /// own stress-model error `e` (factor 0) and the conditional factors.
    fn paths(&self, states: &[YearState], passages: &[f64], e: f64) -> Paths {
        let mut factors = self.factors.clone();
        factors[0] = e;
        let rules = self.spectra.curves();
        let mut hints = vec![0; factors.len()];
        let mut values = vec![0.0; states.len() * factors.len() * rules];
        self.spectra
            .paths(states, passages, &factors, &mut hints, &mut values);
        Paths {
            values,
            factors: factors.len(),
            rules,
        }
    }

    /// The conditional pᵢ(y) of rule `rule` at the end of year `y` (0-based).
    fn probability(&self, paths: &Paths, y: usize, rule: usize, at_year: &mut Vec<f64>) -> f64 {
        let (conditional, at) = &self.rules[rule];
        at_year.clear();
        at_year.extend(at.iter().map(|&j| paths.at(y, j, rule)));
        conditional.probability(at_year)
    }
}

/// Everything the realisations share, built once per run.
pub(in crate::pipeline) struct MeasuredModel<'a> {
    plan: &'a Plan,
    seeds: Seeds,
    /// The detail under every rule of [`TailRule::ALL`]: the run's own rule, and the others
    /// for the sensitivity table (the same cycles judged differently).
    judged: Judged,
    /// The run's own rule's index in [`TailRule::ALL`].
    own_rule: usize,
    ageing: Ageing,
    stage_labels: Vec<String>,
}

/// One realisation's draws and results.
pub(in crate::pipeline) struct Outcome {
    pub index: u64,
    pub resistance: Resistance,
    pub traffic: TrafficDraw,
    pub penetration: Option<Penetration>,
    pub states: Vec<YearState>,
    /// True cumulative damage D(y) = D_nom(y; e)/ε_A at the end of each year.
    pub damage: Vec<f64>,
    /// Conditional failure probability pᵢ(y).
    pub conditional: Vec<f64>,
    /// Fatigue life to the life horizon (None: survives it).
    pub life_y: Option<Life>,
    /// (damage, pᵢ) at the horizon under each rule of [`TailRule::ALL`].
    pub tails: Vec<(f64, f64)>,
}

impl<'a> MeasuredModel<'a> {
    pub(in crate::pipeline) fn new(plan: &'a Plan, measured: &'a MeasuredSpectra) -> Self {
        let base = plan.details[0].curve.clone();
        let migration_of = |base: &SnCurve| match &plan.corrosion {
            Some(c) => c.migration(base),
            None => CategoryMigration::none(base.clone()),
        };
        let migration = migration_of(&base);
        let judged = Judged::new(plan, measured, |t| migration_of(&base.with_tail(t)));
        let own_rule = TailRule::ALL
            .iter()
            .position(|&t| t == base.tail())
            .unwrap_or(0);
        let ageing = Ageing {
            section: plan.corrosion.as_ref().and_then(|c| c.section.clone()),
            migration,
            strength: plan
                .corrosion
                .as_ref()
                .and_then(|c| c.strength_curve(&plan.details[0])),
            reference_y: measured.measured_in_year,
        };
        let stage_labels = (0..ageing.migration.stages())
            .map(|s| ageing.migration.curve(s).label())
            .collect();
        Self {
            plan,
            stage_labels,
            seeds: Seeds::new(plan.seed),
            judged,
            own_rule,
            ageing,
        }
    }

    /// Realisation `index`, a pure function of the plan and the index.
    fn realise_one(&self, index: u64) -> Outcome {
        // Damage paths and probabilities over the reliability years (the service life unless
        // the study asks for the life horizon); the tail-rule table at the service life.
        let service = self.plan.service_life_y as usize;
        let years = self.plan.reliability_years as usize;
        let resistance = self
            .plan
            .resistance
            .sample(&mut self.seeds.stream(index, Purpose::Resistance));
        let traffic = self
            .plan
            .traffic
            .sample(&mut self.seeds.stream(index, Purpose::TrafficVolume));
        let penetration = self.plan.corrosion.as_ref().map(|c| {
            c.model
                .sample(&mut self.seeds.stream(index, Purpose::Corrosion))
        });
        // States and passages of the reliability years; later years' only while the detail
        // survives (the same values, computed when the life asks for them).
        let horizon = self.plan.life_horizon_y;
        let penetration_law = penetration.unwrap_or(Penetration::NONE);
        let aged = self.ageing.of(&penetration_law);
        let states: Vec<YearState> = (1..=years as u32).map(|y| aged.state(y)).collect();
        let mut passages = vec![0.0; years];
        self.plan
            .traffic
            .passages_to_horizon(&traffic, self.plan.service_life_y, &mut passages);
        // The nominal paths under every rule: the realisation's own (its stress-model error
        // and S-N factor, its own rule) and the conditional estimator's.
        let paths = self
            .judged
            .paths(&states, &passages, resistance.stress_error);
        let own = self.own_rule;
        let mut damage: Vec<f64> = (0..years).map(|y| paths.at(y, 0, own)).collect();
        let mut at_year = Vec::new();
        let conditional: Vec<f64> = (0..years)
            .map(|y| self.judged.probability(&paths, y, own, &mut at_year))
            .collect();
        // Past the service life the realisation's traffic carries on (growth and cap as the
        // study says) with the detail corroding on.
        let r = &resistance;
        let mut hint = 0;
        let life_y = life_to_horizon(
            &damage,
            r.sn_factor,
            r.miner_sum,
            service as u32,
            horizon,
            |y| {
                let s = aged.state(y);
                let passages =
                    self.plan
                        .traffic
                        .passages_in_year(&traffic, self.plan.service_life_y, y);
                passages
                    * self.judged.spectra.per_passage(
                        r.stress_error * s.amplification,
                        s.stage,
                        own,
                        &mut hint,
                    )
            },
        );
        // True damage D(y) = D_nom(y; e)/ε_A.
        damage.iter_mut().for_each(|d| *d /= r.sn_factor);
        let last = service - 1;
        let tails = (0..TailRule::ALL.len())
            .map(|rule| {
                if rule == own {
                    (damage[last], conditional[last])
                } else {
                    (
                        paths.at(last, 0, rule) / r.sn_factor,
                        self.judged.probability(&paths, last, rule, &mut at_year),
                    )
                }
            })
            .collect();
        Outcome {
            index,
            resistance,
            traffic,
            penetration,
            states,
            damage,
            conditional,
            life_y,
            tails,
        }
    }
}

impl RealisationModel for MeasuredModel<'_> {
    type Outcome = Outcome;

    fn tables(&self) -> Vec<Table> {
        vec![
            Table {
                file: REALISATIONS_FILE,
                schema: tables::realisations_schema(),
            },
            Table {
                file: ANNUAL_FILE,
                schema: tables::annual_schema(),
            },
        ]
    }

    fn scenarios(&self) -> Vec<String> {
        vec![format!("all/{}", self.plan.details[0].name)]
    }

    fn years(&self) -> usize {
        self.plan.reliability_years as usize
    }

    fn realise(&self, index: u64) -> Outcome {
        self.realise_one(index)
    }

    fn batches(&self, outcomes: &[Outcome]) -> Result<Vec<RecordBatch>, ArrowError> {
        Ok(vec![
            tables::realisations_batch(outcomes)?,
            tables::annual_batch(outcomes, &self.stage_labels)?,
        ])
    }

    fn accumulate(&self, o: &Outcome, sums: &mut [EstimatorSums]) {
        sums[0].add(
            &o.conditional,
            o.damage.iter().map(|&d| d >= o.resistance.miner_sum),
        );
    }

    fn headline(&self, o: &Outcome) -> (f64, Option<f64>) {
        (
            o.damage.last().copied().unwrap_or(0.0),
            o.life_y.map(|l| l.years),
        )
    }

    fn non_finite(&self, o: &Outcome) -> Option<String> {
        let tails: Vec<f64> = o.tails.iter().flat_map(|&(d, p)| [d, p]).collect();
        super::runner::non_finite_in(o.index, "the damage", &o.damage)
            .or_else(|| {
                super::runner::non_finite_in(o.index, "the failure probability", &o.conditional)
            })
            .or_else(|| {
                super::runner::non_finite_in(o.index, "an S-N tail rule's damage or P_f", &tails)
            })
    }

    fn tail_rules(&self) -> Vec<TailSums> {
        let d = &self.plan.details[0];
        TailRule::ALL
            .iter()
            .map(|&t| TailSums::new(&d.name, t, t == d.curve.tail()))
            .collect()
    }

    fn tail_values(&self, o: &Outcome) -> Vec<(f64, f64)> {
        o.tails.clone()
    }

    fn stop_rule(&self) -> Option<StopRule> {
        self.plan.target_pf_cov.map(|target_cov| StopRule {
            target_cov,
            scenario: 0,
        })
    }
}
