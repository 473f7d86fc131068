//! The time loops allocate nothing: the number of heap allocations of a solve does not grow
//! with the number of steps (set-up allocations are a constant).
//!
//! Setup: a counting global allocator; an HS20 crossing of the synthetic 40-mode deck with
//! wind (modal input, self-excited terms mode by mode, Baker wind on the truck) run for two
//! durations, and the wind-only passage run for two durations. The counts must be equal.

use crate::allocations;
use stormlife::aero::{Coupling, FlutterDerivatives, VehicleAeroCurves, WindSide};
use stormlife::dynamics::oracle::{synthetic_cable_stayed_deck, synthetic_deck_section};
use stormlife::dynamics::{
    CoupledSolver, DeckAero, ModalWind, NoSink, PassageOptions, RoadTrack, SolverOptions,
    VehicleRun, WindInput, solve_passage,
};
use stormlife::vehicles::{Builtin, Direction};

#[test]
fn solver_loops_allocate_nothing() {
    let deck = synthetic_cable_stayed_deck(40);
    let s = synthetic_deck_section();
    let aero = DeckAero::new(
        &deck,
        s,
        WindSide::TowardPositiveY,
        Some((FlutterDerivatives::QuasiSteady(s), Coupling::ModeByMode)),
        120.0,
    )
    .unwrap();
    let modal = ModalWind {
        t0_s: 0.0,
        dt_s: 0.5,
        modes: 40,
        mean_mps: vec![20.0, 22.0, 24.0, 26.0],
        force: vec![1.0; 160],
    };
    let truck = Builtin::Hs20.build().unwrap();
    let curves = VehicleAeroCurves::builtin().unwrap();
    let lorry = VehicleAeroCurves::find(&curves, "lorry").unwrap();
    let roads = [RoadTrack::flat()];
    let run = VehicleRun {
        vehicle: &truck,
        curves: Some(&lorry),
        entry_time_s: 0.0,
        speed_mps: 25.0,
        direction: Direction::Forward,
        lane_y_m: 3.6,
        approach_m: 0.0,
        left_track: 0,
        right_track: 0,
    };
    let count = |duration: f64| {
        let mut solver = CoupledSolver::new(
            &deck,
            &[run],
            &roads,
            Some((&aero, WindInput::Modal(&modal))),
            0.0,
            duration,
            SolverOptions::default(),
        )
        .unwrap();
        let before = allocations();
        let report = solver.run(&mut NoSink, |_| {}).unwrap();
        (allocations() - before, report.steps)
    };
    let (a, sa) = count(0.2);
    let (b, sb) = count(1.4);
    assert!(sb > 5 * sa, "{sa} vs {sb} steps");
    assert_eq!(
        a, b,
        "coupled: {a} allocations for {sa} steps, {b} for {sb}"
    );
    let passage = |duration: f64| {
        let before = allocations();
        let report = solve_passage(
            &deck,
            &aero,
            &modal,
            0.0,
            duration,
            PassageOptions::default(),
            &mut NoSink,
        )
        .unwrap();
        (allocations() - before, report.steps)
    };
    let (a, sa) = passage(0.2);
    let (b, sb) = passage(1.4);
    assert!(sb > 5 * sa);
    assert_eq!(
        a, b,
        "passage: {a} allocations for {sa} steps, {b} for {sb}"
    );
}
