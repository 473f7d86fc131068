//! Loads of a realisation as annual Miner damage functions of the stress factor.

use crate::fatigue::spectrum::{Hint, ScaledDamage};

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

/// Truck traffic with a measured stress-range spectrum per passage for each vehicle class:
/// D_y(k) = passages_y · Σ_c share_c · D_c(k) (METHOD.md §7, §8).
#[derive(Debug, Clone)]
pub struct TruckSpectra {
    /// `per_stage[stage][class]`: damage of one passage of the class under the stage's curve.
    pub per_stage: Vec<Vec<ScaledDamage>>,
    /// Share of each class in the truck traffic (sums to 1).
    pub shares: Vec<f64>,
}

/// One realisation's truck traffic: the shared spectra and its passages per year.
#[derive(Debug, Clone, Copy)]
pub struct TruckTraffic<'a> {
    pub spectra: &'a TruckSpectra,
    /// `passages[y − 1]`: truck passages over the detail in year y.
    pub passages: &'a [f64],
}

impl AnnualLoad for TruckTraffic<'_> {
    fn damage(&self, year: u32, k: f64, stage: usize) -> f64 {
        self.damage_hinted(year, k, stage, &mut Hint::default())
    }

    fn damage_hinted(&self, year: u32, k: f64, stage: usize, hint: &mut Hint) -> f64 {
        self.passages[year as usize - 1] * self.spectra.per_passage(k, stage, hint)
    }
}

impl TruckSpectra {
    /// Σ_c share_c · D_c(k): the damage of one passage of the mix under the stage's curve.
    pub fn per_passage(&self, k: f64, stage: usize, hint: &mut Hint) -> f64 {
        self.per_stage[stage]
            .iter()
            .zip(&self.shares)
            .map(|(d, share)| share * d.damage_hinted(k, hint))
            .sum()
    }
}
