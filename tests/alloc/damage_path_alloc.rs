//! "Hot loops allocate nothing": a realisation's damage paths of the measured-spectrum study
//! (`TruckSpectra::paths` over truck passages at several stress factors under every tail rule,
//! the damage table's intervals found from the previous year's, issue #20) and a detail's state of a year
//! (`Aged::state`) make no heap allocation.

use crate::allocations;
use stormlife::fatigue::corrosion::{CategoryMigration, Penetration};
use stormlife::fatigue::damage_table::DamageTable;
use stormlife::fatigue::sn::SnCurve;
use stormlife::fatigue::sn::TailRule;
use stormlife::fatigue::spectrum::Spectrum;
use stormlife::lifecycle::{Ageing, TruckSpectra, YearState};

#[test]
fn a_damage_path_allocates_nothing() {
    let spectrum =
        Spectrum::from_pairs((1..120).map(|i| (0.8 * f64::from(i), 50.0 / f64::from(i))));
    let curve = SnCurve::parse("aashto:C'/slope5").unwrap();
    let curves: Vec<SnCurve> = TailRule::ALL.iter().map(|&t| curve.with_tail(t)).collect();
    let spectra = TruckSpectra {
        per_stage: vec![DamageTable::new(&spectrum, &curves)],
    };
    let ageing = Ageing {
        section: None,
        migration: CategoryMigration::none(curve),
        strength: None,
        reference_y: 30.0,
    };
    let penetration = Penetration {
        a_um: 40.0,
        b: 0.56,
        coating_life_y: 0.0,
    };
    let states: Vec<YearState> = (1..=100)
        .map(|y| ageing.of(&penetration).state(y))
        .collect();
    // A stress factor growing year by year, as corrosion's does.
    let states: Vec<YearState> = states
        .iter()
        .zip(1..)
        .map(|(s, y)| YearState {
            amplification: 1.0 + 0.004 * f64::from(y),
            ..*s
        })
        .collect();
    let passages = vec![2.5e5; 100];
    let factors = [0.8, 1.0, 1.3];
    let mut hints = [0; 3];
    let mut out = vec![0.0; 100 * 3 * 3];
    let before = allocations();
    spectra.paths(&states, &passages, &factors, &mut hints, &mut out);
    let aged = ageing.of(&penetration);
    let late: f64 = (101..=500).map(|y| aged.state(y).amplification).sum();
    let during = allocations() - before;
    assert_eq!(during, 0);
    // Factor 1.3 under `continue` (the last year's row, its third factor's first curve).
    let last = &out[99 * 9..];
    assert!(last[6] > out[6] && out[6] > 0.0 && late > 0.0, "{out:?}");
}
