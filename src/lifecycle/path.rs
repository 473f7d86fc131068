//! The ageing of a detail year by year and its cumulative damage path.
//!
//! Year y (1-based) spans [y − 1, y) years since opening. Corrosion is evaluated at mid-year
//! (t = y − ½) for the year's stress amplification and S-N stage: the midpoint rule for the
//! year's damage, whose rate changes slowly with t; the penetration reported for year y is C(y),
//! at its end.
//!
//! A corroded S-N curve that is the new one lowered by γ(C) in stress at every N
//! ([`StrengthCurve`], METHOD.md §9) has N_corr(S) = N_new(S/γ), so its damage is the new
//! curve's with every stress divided by γ: the year's stress factor is a(C)/γ(C), and the S-N
//! stage stays 0. Exact for any curve shape, thresholds included.

use super::loads::AnnualLoad;
use crate::fatigue::corrosion::{CategoryMigration, Penetration, Section, StrengthCurve};
use crate::fatigue::spectrum::Hint;

/// How the detail ages: the corroding section (None: stresses are not amplified), the S-N
/// category migration (the step model) and the continuous fatigue-strength loss (None: none),
/// with the time at which the loads were measured (the section then is the reference of the
/// amplification; the strength loss is counted from the new detail).
#[derive(Debug, Clone)]
pub struct Ageing {
    pub section: Option<Section>,
    pub migration: CategoryMigration,
    pub strength: Option<StrengthCurve>,
    pub reference_y: f64,
}

/// The state of the detail in one year.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct YearState {
    /// Penetration per exposed face at the end of the year (µm).
    pub penetration_um: f64,
    /// Stress factor of the year from corrosion: the mid-year section's stress amplification
    /// over the reference section, a(C), divided by the fatigue-strength factor γ(C) when the
    /// detail has a [`StrengthCurve`] (a(C) alone otherwise).
    pub amplification: f64,
    /// S-N stage in force (index into the migration, 0 = the detail's own curve).
    pub stage: usize,
}

impl Ageing {
    /// The states of years 1..=`years` for a penetration law, into `out` (cleared first).
    pub fn states(&self, penetration: &Penetration, years: u32, out: &mut Vec<YearState>) {
        out.clear();
        let aged = self.of(penetration);
        out.extend((1..=years).map(|y| aged.state(y)));
    }

    /// The detail ageing under one penetration law, for its states year by year
    /// ([`Aged::state`]; the same values as [`Self::states`]).
    pub fn of<'a>(&'a self, penetration: &'a Penetration) -> Aged<'a> {
        let reference_um = penetration.depth_um(self.reference_y);
        Aged {
            ageing: self,
            penetration,
            reference_stress: self
                .section
                .as_ref()
                .map(|s| s.stress_per_unit_action(reference_um)),
        }
    }
}

/// A detail ageing under one penetration law: the state of any year, computed when asked (a
/// life carried past the service life asks only for the years it survives).
#[derive(Debug, Clone, Copy)]
pub struct Aged<'a> {
    ageing: &'a Ageing,
    penetration: &'a Penetration,
    /// The section's stress per unit action when the loads were measured (None: no section).
    reference_stress: Option<f64>,
}

impl Aged<'_> {
    /// The state of year `y` (1-based): the section's amplification a(C) at mid-year over the
    /// reference ([`Section::amplification`], its reference stress computed once), over γ(C).
    pub fn state(&self, y: u32) -> YearState {
        let mid_um = self.penetration.depth_um(f64::from(y) - 0.5);
        let section = match (&self.ageing.section, self.reference_stress) {
            (Some(section), Some(reference)) => section.stress_per_unit_action(mid_um) / reference,
            _ => 1.0,
        };
        let amplification = match &self.ageing.strength {
            Some(curve) => section / curve.factor(mid_um),
            None => section,
        };
        YearState {
            penetration_um: self.penetration.depth_um(f64::from(y)),
            amplification,
            stage: self.ageing.migration.stage(mid_um),
        }
    }
}

/// Cumulative nominal damage D_nom(y; e) for y = 1..=states.len(), stress factor `e`, into `out`.
/// The spectrum searches of each year start where the previous year's ended
/// ([`AnnualLoad::damage_hinted`]: the same sums, found faster).
pub fn cumulative_damage(states: &[YearState], load: &impl AnnualLoad, e: f64, out: &mut [f64]) {
    let mut total = 0.0;
    let mut hint = Hint::default();
    for (y, (state, slot)) in states.iter().zip(out.iter_mut()).enumerate() {
        total += load.damage_hinted(
            y as u32 + 1,
            e * state.amplification,
            state.stage,
            &mut hint,
        );
        *slot = total;
    }
}

/// First time (years, interpolated linearly within the year of crossing) at which the cumulative
/// damage reaches `capacity`; `None` if it never does. `damage[y − 1]` is D at the end of year y.
pub fn fatigue_life_y(damage: &[f64], capacity: f64) -> Option<f64> {
    let years = damage.len() as u32;
    life_to_horizon(damage, 1.0, capacity, years, years, |_| 0.0).map(|l| l.years)
}

/// A fatigue life and whether it was found by extrapolating past the service life.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Life {
    pub years: f64,
    pub extrapolated: bool,
}

/// Fatigue life to the life horizon (issue #15). `nominal[y − 1]` is the cumulative nominal
/// damage at the end of year y (from [`cumulative_damage`]) and the true damage is
/// nominal/`divisor` (the S-N factor ε_A); past the path's end the nominal damage goes on with
/// `annual(y)`, the nominal damage of year y = len + 1, …, `horizon_y`. The life is the first
/// time the true damage reaches `capacity` (linear within the year of crossing, as
/// [`fatigue_life_y`]); the running sum is the one [`cumulative_damage`] would form, so a life
/// does not depend on how long the given path is. `annual` is the realisation's own load
/// carried forward (the caller says how); it is called only while the detail survives. A life
/// past `service_y` is marked extrapolated. `None`: the detail survives the horizon.
pub fn life_to_horizon(
    nominal: &[f64],
    divisor: f64,
    capacity: f64,
    service_y: u32,
    horizon_y: u32,
    mut annual: impl FnMut(u32) -> f64,
) -> Option<Life> {
    let life = |years: f64| Life {
        years,
        extrapolated: years > f64::from(service_y),
    };
    let mut total = 0.0;
    let mut before = 0.0;
    for y in 1..=horizon_y {
        total = match nominal.get(y as usize - 1) {
            Some(&n) => n,
            None => total + annual(y),
        };
        let d = total / divisor;
        if d >= capacity {
            let frac = if d.is_finite() && d > before {
                (capacity - before) / (d - before)
            } else {
                0.0
            };
            return Some(life(f64::from(y - 1) + frac.clamp(0.0, 1.0)));
        }
        before = d;
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Constant annual damage d from a path of L = 10 years continued to the horizon: the life
    /// is capacity/d exactly (a closed form); beyond the horizon there is none.
    #[test]
    fn life_beyond_the_service_life_for_constant_damage() {
        let d = 0.004;
        let path: Vec<f64> = (1..=10).map(|y| d * f64::from(y)).collect();
        let life = life_to_horizon(&path, 1.0, 0.9, 10, 500, |_| d).unwrap();
        assert!(life.extrapolated);
        assert!((life.years - 225.0).abs() < 1e-9, "{life:?}");
        assert_eq!(life_to_horizon(&path, 1.0, 2.5, 10, 500, |_| d), None);
        // The S-N factor divides the nominal damage: ε_A = 2 doubles the life.
        let twice = life_to_horizon(&path, 2.0, 0.9, 10, 500, |_| d).unwrap();
        assert!((twice.years - 450.0).abs() < 1e-9, "{twice:?}");
        // A path past the service life (reliability to the horizon) gives the same life,
        // to the bit, and marks it extrapolated.
        let mut long = vec![0.0; 300];
        let constant: Vec<YearState> = vec![
            YearState {
                penetration_um: 0.0,
                amplification: 1.0,
                stage: 0,
            };
            300
        ];
        struct Constant(f64);
        impl AnnualLoad for Constant {
            fn damage(&self, _: u32, _: f64, _: usize) -> f64 {
                self.0
            }
        }
        cumulative_damage(&constant, &Constant(d), 1.0, &mut long);
        let found = life_to_horizon(&long, 1.0, 0.9, 10, 500, |_| panic!("not needed"));
        let carried = life_to_horizon(&long[..10], 1.0, 0.9, 10, 500, |_| d);
        assert_eq!(found, carried);
        assert_eq!(found.map(|l| l.extrapolated), Some(true));
        // Within the service life the path decides and `annual` is never asked.
        let within = life_to_horizon(&path, 1.0, 0.01, 10, 500, |_| panic!("not needed"));
        assert_eq!(
            within,
            Some(Life {
                years: 2.5,
                extrapolated: false
            })
        );
    }

    #[test]
    fn life_interpolates_within_the_year() {
        // D grows 0.1 per year: reaches 0.35 a half-year into year 4.
        let d: Vec<f64> = (1..=10).map(|y| 0.1 * f64::from(y)).collect();
        assert!((fatigue_life_y(&d, 0.35).unwrap() - 3.5).abs() < 1e-12);
        assert_eq!(fatigue_life_y(&d, 1.5), None);
        assert_eq!(fatigue_life_y(&d, 0.05), Some(0.5));
    }
}
