//! Loads of a realisation as annual Miner damage functions of the stress factor.

use super::path::YearState;
use crate::fatigue::damage_table::{DamageTable, IntervalHint};
use crate::fatigue::spectrum::Hint;

/// Nominal Miner damage (design S-N curve of the given stage) that the loads of year `year`
/// (1-based) cause when every stress range is multiplied by `k`.
pub trait AnnualLoad {
    fn damage(&self, year: u32, k: f64, stage: usize) -> f64;

    /// [`Self::damage`] with the spectrum searches started where `hint` says (the same value
    /// to the bit, [`ScaledDamage::damage_hinted`]); a load without hinted searches ignores it.
    fn damage_hinted(&self, year: u32, k: f64, stage: usize, _hint: &mut Hint) -> f64 {
        self.damage(year, k, stage)
    }
}

/// Truck traffic with a measured stress-range spectrum per passage (the share-weighted mix of
/// the classes' spectra, METHOD.md §7, §8) judged under several S-N curves at once, per S-N
/// stage: D_y,c(k) = passages_y · D_mix,c(k) (e.g. the detail under every tail rule, issue #20).
#[derive(Debug, Clone)]
pub struct TruckSpectra {
    /// `per_stage[stage]`: one passage of the mix under the stage's curves.
    pub per_stage: Vec<DamageTable>,
}

impl TruckSpectra {
    /// The curves judged at every stage.
    pub fn curves(&self) -> usize {
        self.per_stage.first().map_or(0, DamageTable::curves)
    }

    /// Cumulative nominal damage paths at several stress factors under every curve at once:
    /// `out[(y·F + j)·C + c]` = D_nom(y + 1; `factors[j]`) under curve c, for every year of
    /// `states` (F factors, C curves, `out` at least years × F × C long), year y's stress
    /// factor `factors[j]` × its corrosion amplification, its curves those of its S-N stage.
    /// `passages[y]`: the truck passages of year y + 1. `hints` (at least F) carry each
    /// factor's spectrum searches from year to year; they are reset first. A year's value is
    /// the previous one plus [`Self::per_passage`] × passages, so a path continued with it
    /// gives the same sums to the bit.
    pub fn paths(
        &self,
        states: &[YearState],
        passages: &[f64],
        factors: &[f64],
        hints: &mut [IntervalHint],
        out: &mut [f64],
    ) {
        let (f, c) = (factors.len(), self.curves());
        let hints = &mut hints[..f];
        hints.fill(0);
        let width = f * c;
        if width == 0 {
            return;
        }
        let out = &mut out[..states.len() * width];
        for (y, (state, &n)) in states.iter().zip(passages).enumerate() {
            let judged = &self.per_stage[state.stage];
            let (done, rest) = out.split_at_mut(y * width);
            let row = &mut rest[..width];
            for ((&e, hint), cells) in factors
                .iter()
                .zip(hints.iter_mut())
                .zip(row.chunks_exact_mut(c))
            {
                judged.damage(e * state.amplification, hint, cells);
            }
            match y.checked_sub(1) {
                Some(p) => {
                    for (cell, &previous) in row.iter_mut().zip(&done[p * width..]) {
                        *cell = previous + n * *cell;
                    }
                }
                None => row.iter_mut().for_each(|cell| *cell = 0.0 + n * *cell),
            }
        }
    }

    /// The damage of one passage at stress factor `k` under curve `curve` of S-N stage `stage`
    /// (the term [`Self::paths`] adds, to the bit).
    pub fn per_passage(&self, k: f64, stage: usize, curve: usize, hint: &mut IntervalHint) -> f64 {
        self.per_stage[stage].damage_one(k, hint, curve)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fatigue::sn::{SnCurve, TailRule};
    use crate::fatigue::spectrum::Spectrum;

    /// The paths at several factors under every tail rule are the running sums of passages ×
    /// [`TruckSpectra::per_passage`], to the bit, through a change of S-N stage; under
    /// `continue` (one slope, no threshold) a year's damage is e³ a³ passages Σ n S³ / A
    /// (AASHTO LRFD Eq. 6.6.1.2.5-2 with the constant A of category C'), to round-off.
    #[test]
    fn paths_are_running_sums_of_the_years_damage() {
        let spectrum =
            Spectrum::from_pairs((1..60).map(|i| (1.3 * f64::from(i), 4.0 / f64::from(i))));
        let stages: Vec<DamageTable> = ["aashto:C'", "aashto:D"]
            .iter()
            .map(|c| {
                let base = SnCurve::parse(c).unwrap();
                let curves: Vec<SnCurve> =
                    TailRule::ALL.iter().map(|&t| base.with_tail(t)).collect();
                DamageTable::new(&spectrum, &curves)
            })
            .collect();
        let spectra = TruckSpectra { per_stage: stages };
        let states: Vec<YearState> = (0..40)
            .map(|y| YearState {
                penetration_um: 0.0,
                amplification: 1.0 + 0.01 * f64::from(y),
                stage: usize::from(y >= 25),
            })
            .collect();
        let passages: Vec<f64> = (0..40).map(|y| 1.0e5 + 500.0 * f64::from(y)).collect();
        let factors = [0.7, 1.0, 1.45];
        let mut hints = [0; 3];
        let mut out = vec![0.0; 40 * 3 * 3];
        spectra.paths(&states, &passages, &factors, &mut hints, &mut out);
        for (j, &e) in factors.iter().enumerate() {
            for rule in 0..3 {
                let mut total = 0.0;
                let mut hint = 0;
                for (y, s) in states.iter().enumerate() {
                    let k = e * s.amplification;
                    total += passages[y] * spectra.per_passage(k, s.stage, rule, &mut hint);
                    assert_eq!(out[(y * 3 + j) * 3 + rule].to_bits(), total.to_bits());
                }
            }
            // `continue` in year 1 (stage C', A = 14.4e11 MPa³).
            let sum_s3: f64 = spectrum.pairs().map(|(s, n)| n * s.powi(3)).sum();
            let expected = passages[0] * e.powi(3) * sum_s3 / 14.4e11;
            let got = out[j * 3];
            assert!(
                (got - expected).abs() < 1e-12 * expected,
                "{got} vs {expected}"
            );
        }
    }
}
