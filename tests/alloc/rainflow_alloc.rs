//! "Hot loops allocate nothing": once warmed up, `Counter::feed` makes no heap allocation.
//! A counting global allocator (this test binary only, one test so no other thread allocates
//! while counting) wraps the system allocator. Signal: seeded N(0, 1) white noise, where about
//! 2/3 of the samples are reversals (the most stack work per sample); its residue stays a few
//! dozen reversals long, within the stack's working size after a 1e5-sample warm-up.

use crate::allocations;
use rand_distr::{Distribution, StandardNormal};
use stormlife::fatigue::rainflow::{Counter, Cycle, Options, Residue};
use stormlife::random::{Purpose, stream};

#[test]
fn feed_allocates_nothing_after_warm_up() {
    let mut rng = stream(7, 0, Purpose::Command, 3);
    let x: Vec<f64> = (0..200_000)
        .map(|_| StandardNormal.sample(&mut rng))
        .collect();
    let (warm, hot) = x.split_at(100_000);
    for options in [
        Options::default(),
        Options {
            gate: 0.5,
            residue: Residue::Repeat,
        },
    ] {
        let mut counter = Counter::new(options).unwrap();
        let mut damage = 0.0;
        let mut sink = |c: Cycle| damage += c.count * c.range.powi(3);
        counter.feed(warm, &mut sink);
        let before = allocations();
        for chunk in hot.chunks(1000) {
            counter.feed(chunk, &mut sink);
        }
        let during = allocations() - before;
        let tally = counter.finish(&mut sink);
        assert_eq!(during, 0, "{options:?}");
        assert!(tally.full_cycles > 10_000 && damage > 0.0, "{tally:?}");
    }
}
