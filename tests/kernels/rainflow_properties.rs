//! Rainflow invariants (proptest), checked against a literal, independent implementation of
//! ASTM E1049-85 §5.4.4 (`oracle`): separate reversal list, deque, the standard's steps verbatim.
//! Data are small-integer levels (plateaus, ties, equal ranges: the hard cases, with exact
//! arithmetic) or continuous values. Unless stated, comparisons are exact (bit-for-bit).

use proptest::prelude::*;
use stormlife::fatigue::rainflow::{Counter, Cycle, Options, Residue, Tally, count_into};

/// Closed-form / literal references used by several properties.
mod oracle {
    use std::collections::VecDeque;
    use stormlife::fatigue::rainflow::Cycle;

    pub type Point = (f64, u64);

    /// Reversals by the documented conventions, the long way: collapse plateaus into runs
    /// (a run is placed at its last sample, except the first run, placed at sample 0), keep the
    /// first and last runs and every interior run that is a strict local extreme.
    pub fn reversals(x: &[f64]) -> Vec<Point> {
        let mut runs: Vec<(f64, u64)> = Vec::new();
        for (i, &v) in x.iter().enumerate() {
            match runs.last_mut() {
                Some((level, last)) if *level == v => *last = i as u64,
                _ => runs.push((v, i as u64)),
            }
        }
        let Some(&(first, _)) = runs.first() else {
            return Vec::new();
        };
        let mut out = vec![(first, 0)];
        if runs.len() == 1 {
            return out;
        }
        for w in runs.windows(3) {
            let (p, c, n) = (w[0].0, w[1].0, w[2].0);
            if (c > p && c > n) || (c < p && c < n) {
                out.push(w[1]);
            }
        }
        out.push(*runs.last().unwrap());
        out
    }

    /// Hysteresis filter of a reversal list with gate g: the first point stays; the direction is
    /// set by the first point outside |v − v₀| ≤ g; a running extreme is kept (ties: the later)
    /// and confirmed when a point is more than g back from it; the last extreme ends the list.
    pub fn gate(points: &[Point], g: f64) -> Vec<Point> {
        let Some(&start) = points.first() else {
            return Vec::new();
        };
        let mut out = vec![start];
        let mut rest = points[1..]
            .iter()
            .skip_while(|p| p.0 <= start.0 + g && p.0 >= start.0 - g);
        let Some(&first) = rest.next() else {
            return out;
        };
        let mut rising = first.0 > start.0;
        let mut cand = first;
        for &p in rest {
            if (rising && p.0 >= cand.0) || (!rising && p.0 <= cand.0) {
                cand = p;
            } else if (rising && p.0 < cand.0 - g) || (!rising && p.0 > cand.0 + g) {
                out.push(cand);
                cand = p;
                rising = !rising;
            }
        }
        out.push(cand);
        out
    }

    fn cycle(a: Point, b: Point, count: f64) -> Cycle {
        Cycle {
            range: (a.0 - b.0).abs(),
            mean: 0.5 * (a.0 + b.0),
            count,
            start: a.1,
            end: b.1,
        }
    }

    /// ASTM E1049-85 §5.4.4, steps 1–6 as written.
    pub fn astm(points: &[Point]) -> Vec<Cycle> {
        let mut out = Vec::new();
        let mut s: VecDeque<Point> = VecDeque::new();
        for &p in points {
            s.push_back(p); // step 1
            while s.len() >= 3 {
                // step 2
                let n = s.len();
                let x = (s[n - 1].0 - s[n - 2].0).abs();
                let y = (s[n - 2].0 - s[n - 3].0).abs();
                if x < y {
                    break; // step 3a
                }
                if n == 3 {
                    // step 5: Y contains the starting point
                    out.push(cycle(s[0], s[1], 0.5));
                    s.pop_front();
                } else {
                    // step 4
                    out.push(cycle(s[n - 3], s[n - 2], 1.0));
                    let last = s.pop_back().unwrap();
                    s.pop_back();
                    s.pop_back();
                    s.push_back(last);
                }
            }
        }
        for k in 1..s.len() {
            out.push(cycle(s[k - 1], s[k], 0.5)); // step 6
        }
        out
    }

    /// Reversals per block of the history repeated for ever: strict extremes of the cyclic
    /// sequence of plateau-collapsed levels.
    pub fn periodic_reversals(x: &[f64]) -> u64 {
        let mut levels: Vec<f64> = Vec::new();
        for &v in x {
            if levels.last() != Some(&v) {
                levels.push(v);
            }
        }
        while levels.len() > 1 && levels.first() == levels.last() {
            levels.pop();
        }
        let m = levels.len();
        if m < 2 {
            return 0;
        }
        (0..m)
            .filter(|&k| {
                let (p, c, n) = (levels[(k + m - 1) % m], levels[k], levels[(k + 1) % m]);
                (c > p && c > n) || (c < p && c < n)
            })
            .count() as u64
    }
}

fn run(x: &[f64], options: Options) -> (Vec<Cycle>, Tally) {
    let mut cycles = Vec::new();
    let tally = count_into(x, options, &mut cycles).unwrap();
    (cycles, tally)
}

/// Integer levels in −6..=6: many plateaus, equal ranges and ties.
fn levels() -> impl Strategy<Value = Vec<f64>> {
    prop::collection::vec((-6i32..=6).prop_map(f64::from), 0..160)
}

fn continuous() -> impl Strategy<Value = Vec<f64>> {
    prop::collection::vec(-100.0..100.0f64, 0..240)
}

fn any_history() -> impl Strategy<Value = Vec<f64>> {
    prop_oneof![levels(), continuous()]
}

fn any_options() -> impl Strategy<Value = Options> {
    (
        prop_oneof![Just(0.0), Just(0.5), Just(1.0), Just(2.0), 0.0..30.0f64],
        prop_oneof![Just(Residue::HalfCycles), Just(Residue::Repeat)],
    )
        .prop_map(|(gate, residue)| Options { gate, residue })
}

/// (range, mean) → summed count, exact keys, sorted: a multiset of cycles.
fn spectrum(cycles: impl IntoIterator<Item = Cycle>) -> Vec<((u64, u64), f64)> {
    let mut m = std::collections::BTreeMap::new();
    for c in cycles {
        *m.entry((c.range.to_bits(), c.mean.to_bits()))
            .or_insert(0.0) += c.count;
    }
    m.into_iter().collect()
}

/// Multiset difference `big` − `small` of two cycle spectra (zero entries dropped).
fn spectrum_difference(big: &[Cycle], small: &[Cycle]) -> Vec<((u64, u64), f64)> {
    let mut m: std::collections::BTreeMap<_, f64> =
        spectrum(big.iter().copied()).into_iter().collect();
    for (k, n) in spectrum(small.iter().copied()) {
        *m.entry(k).or_insert(0.0) -= n;
    }
    m.into_iter().filter(|(_, n)| *n != 0.0).collect()
}

proptest! {
    // 256 cases each (proptest's default; PROPTEST_CASES raises it).

    /// The fused one-pass counter equals the literal §5.4.4 oracle, cycle for cycle and in
    /// order, and extracts the same number of reversals.
    #[test]
    fn rainflow_equals_literal_astm_e1049(x in any_history()) {
        let (cycles, tally) = run(&x, Options::default());
        let points = oracle::reversals(&x);
        prop_assert_eq!(tally.reversals, points.len() as u64);
        prop_assert_eq!(cycles, oracle::astm(&points));
    }

    /// With a gate, the counter equals the oracle's hysteresis filter followed by §5.4.4; every
    /// counted range exceeds the gate.
    #[test]
    fn rainflow_gated_equals_filter_then_astm(x in any_history(), gate in prop_oneof![Just(1.0), Just(2.0), 0.0..40.0f64]) {
        let options = Options { gate, residue: Residue::HalfCycles };
        let (cycles, tally) = run(&x, options);
        let points = oracle::gate(&oracle::reversals(&x), gate);
        prop_assert_eq!(tally.reversals, points.len() as u64);
        prop_assert!(cycles.iter().all(|c| c.range > gate));
        prop_assert_eq!(cycles, oracle::astm(&points));
    }

    /// Streaming == batch, bit for bit, for random chunkings (empty chunks, one-sample chunks,
    /// boundaries on plateaus and at reversals), for every option; the tallies agree too.
    #[test]
    fn rainflow_streaming_equals_batch(
        x in any_history(),
        options in any_options(),
        cuts in prop::collection::vec(any::<prop::sample::Index>(), 0..12),
    ) {
        let (batch, batch_tally) = run(&x, options);
        let mut cuts: Vec<usize> = cuts.iter().map(|c| c.index(x.len() + 1)).collect();
        cuts.push(0);
        cuts.push(x.len());
        cuts.sort_unstable();
        let mut counter = Counter::new(options).unwrap();
        let mut streamed = Vec::new();
        for w in cuts.windows(2) {
            counter.feed(&x[w[0]..w[1]], &mut streamed);
            prop_assert_eq!(counter.samples(), w[1] as u64);
        }
        let tally = counter.finish(&mut streamed);
        prop_assert_eq!(streamed, batch);
        prop_assert_eq!(tally, batch_tally);
    }

    /// Offset invariance: adding c moves every mean by c and changes nothing else (integer data
    /// and offsets: exact arithmetic).
    #[test]
    fn rainflow_offset_invariance(x in levels(), c in -1000i32..1000, options in any_options()) {
        let c = f64::from(c);
        let options = Options { gate: options.gate.round(), ..options };
        let shifted: Vec<f64> = x.iter().map(|v| v + c).collect();
        let (a, ta) = run(&x, options);
        let (b, tb) = run(&shifted, options);
        prop_assert_eq!(ta, tb);
        prop_assert_eq!(a.len(), b.len());
        for (p, q) in a.iter().zip(&b) {
            prop_assert_eq!((p.range, p.mean + c, p.count, p.start, p.end), (q.range, q.mean, q.count, q.start, q.end));
        }
    }

    /// Scaling by k ≠ 0 (either sign) scales ranges by |k| and means by k. Under `HalfCycles`
    /// the cycles (counts, indices, order) are the same; under `Repeat` with k < 0 the closure
    /// starts at the other extreme, so tied cycles may pair different reversals: compare the
    /// sorted ranges and means. Tolerance: four roundings of values of size ≤ |k|·max|x|, i.e.
    /// 4·ε·|k|·max|x| (the scaled samples, their difference or sum, and the reference product).
    #[test]
    fn rainflow_scaling(x in levels(), k in prop_oneof![1e-3..1e3f64, -1e3..-1e-3f64], residue in prop_oneof![Just(Residue::HalfCycles), Just(Residue::Repeat)]) {
        let options = Options { gate: 0.0, residue };
        let scaled: Vec<f64> = x.iter().map(|v| k * v).collect();
        let (a, ta) = run(&x, options);
        let (b, tb) = run(&scaled, options);
        prop_assert_eq!(ta, tb);
        let big = x.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let tol = 4.0 * f64::EPSILON * k.abs() * big;
        prop_assert_eq!(a.len(), b.len());
        let close = |p: f64, q: f64| (p - q).abs() <= tol;
        if residue == Residue::HalfCycles {
            for (p, q) in a.iter().zip(&b) {
                prop_assert_eq!((p.count, p.start, p.end), (q.count, q.start, q.end));
                prop_assert!(close(q.range, k.abs() * p.range), "{:?} {:?}", p, q);
                prop_assert!(close(q.mean, k * p.mean), "{:?} {:?}", p, q);
            }
        } else {
            let sorted = |mut v: Vec<f64>| { v.sort_by(f64::total_cmp); v };
            let ranges = sorted(a.iter().map(|c| k.abs() * c.range).collect());
            let means = sorted(a.iter().map(|c| k * c.mean).collect());
            let (qr, qm) = (sorted(b.iter().map(|c| c.range).collect()), sorted(b.iter().map(|c| c.mean).collect()));
            prop_assert!(ranges.iter().zip(&qr).all(|(p, q)| close(*p, *q)), "{:?} {:?}", ranges, qr);
            prop_assert!(means.iter().zip(&qm).all(|(p, q)| close(*p, *q)), "{:?} {:?}", means, qm);
        }
    }

    /// The largest counted range is max − min (both residue policies), exactly.
    #[test]
    fn rainflow_largest_range_is_max_minus_min(x in any_history(), residue in prop_oneof![Just(Residue::HalfCycles), Just(Residue::Repeat)]) {
        let (cycles, _) = run(&x, Options { gate: 0.0, residue });
        let largest = cycles.iter().map(|c| c.range).fold(None, |m: Option<f64>, r| Some(m.map_or(r, |m| m.max(r))));
        let hi = x.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let lo = x.iter().copied().fold(f64::INFINITY, f64::min);
        if x.is_empty() || hi == lo {
            prop_assert_eq!(largest, None);
        } else {
            prop_assert_eq!(largest, Some(hi - lo));
        }
    }

    /// Accounting. HalfCycles: 2F + H = R − 1 (R ≥ 1), H = r − 1, and the emitted counts match
    /// the tally. Repeat: no half cycles, the same R and r, and 2F = the reversals per block of
    /// the history repeated for ever (independent cyclic count), R − 2F ∈ {0, 1, 2}.
    #[test]
    fn rainflow_cycles_account_for_every_reversal(x in any_history()) {
        let (half, t) = run(&x, Options::default());
        let full = half.iter().filter(|c| c.count == 1.0).count() as u64;
        let halves = half.iter().filter(|c| c.count == 0.5).count() as u64;
        prop_assert_eq!((full, halves), (t.full_cycles, t.half_cycles));
        prop_assert_eq!(full + halves, half.len() as u64);
        if x.is_empty() {
            prop_assert_eq!((t.reversals, t.residue), (0, 0));
        } else {
            prop_assert_eq!(2 * t.full_cycles + t.half_cycles, t.reversals - 1);
            prop_assert_eq!(t.half_cycles, t.residue - 1);
        }
        let (closed, tr) = run(&x, Options { gate: 0.0, residue: Residue::Repeat });
        prop_assert!(closed.iter().all(|c| c.count == 1.0 && c.start < c.end));
        prop_assert_eq!((tr.reversals, tr.residue, tr.half_cycles), (t.reversals, t.residue, 0));
        prop_assert_eq!(tr.full_cycles, closed.len() as u64);
        prop_assert_eq!(2 * tr.full_cycles, oracle::periodic_reversals(&x));
        // Closing the residue loses at most the two junction points: R − 2F ∈ {0, 1, 2}.
        prop_assert!(tr.reversals - 2 * tr.full_cycles <= 2);
    }

    /// `Repeat` is the steady per-block count of the repeated history: what one more block adds
    /// to the §5.4.4 count, count(B B B) − count(B B) as a (range, mean) spectrum with halves
    /// summed, equals the cycles of Repeat(B). (Cycle by cycle the two differ: on equal ranges
    /// the three-point start rule splits a closed loop into two half cycles.) Exact: halves.
    #[test]
    fn rainflow_repeat_is_one_block_of_the_repeated_history(x in levels()) {
        let twice: Vec<f64> = x.iter().chain(&x).copied().collect();
        let thrice: Vec<f64> = twice.iter().chain(&x).copied().collect();
        let (c2, _) = run(&twice, Options::default());
        let (c3, _) = run(&thrice, Options::default());
        let (closed, _) = run(&x, Options { gate: 0.0, residue: Residue::Repeat });
        prop_assert_eq!(spectrum_difference(&c3, &c2), spectrum(closed));
    }
}

/// Streaming == batch at every split of a fixed history built to put boundaries in the awkward
/// places: on a plateau that is a peak, on a plateau inside a rise, exactly at a reversal, at the
/// first and last samples; two-chunk splits at every position and one-sample chunks, for every
/// option. Exact.
#[test]
fn rainflow_streaming_equals_batch_at_every_split() {
    let x = [
        1.0, 1.0, 3.0, 3.0, 3.0, 0.0, 2.0, 2.0, 2.5, -1.0, -1.0, 4.0, 4.0, 1.0, 3.5, 3.5, 3.5,
        -2.0, 0.5, 0.5,
    ];
    for gate in [0.0, 0.5, 1.0, 2.0] {
        for residue in [Residue::HalfCycles, Residue::Repeat] {
            let options = Options { gate, residue };
            let (batch, batch_tally) = run(&x, options);
            for split in 0..=x.len() {
                let mut counter = Counter::new(options).unwrap();
                let mut streamed = Vec::new();
                counter.feed(&x[..split], &mut streamed);
                counter.feed(&x[split..], &mut streamed);
                assert_eq!(counter.finish(&mut streamed), batch_tally);
                assert_eq!(streamed, batch, "{options:?} split at {split}");
            }
            let mut counter = Counter::new(options).unwrap();
            let mut streamed = Vec::new();
            for v in x {
                counter.feed(&[v], &mut streamed);
                counter.feed(&[], &mut streamed);
            }
            assert_eq!(counter.finish(&mut streamed), batch_tally);
            assert_eq!(streamed, batch, "{options:?} one sample at a time");
        }
    }
}

/// `finish_and_reset` leaves the counter as new: a second history gives its own batch result.
#[test]
fn rainflow_counter_reuse_after_reset() {
    let a = [0.0, 5.0, 1.0, 4.0, -3.0, 2.0];
    let b = [2.0, -1.0, 6.0, 6.0, 0.0];
    for residue in [Residue::HalfCycles, Residue::Repeat] {
        let options = Options { gate: 0.0, residue };
        let mut counter = Counter::new(options).unwrap();
        let mut first = Vec::new();
        counter.feed(&a, &mut first);
        assert_eq!(counter.finish_and_reset(&mut first), run(&a, options).1);
        let mut second = Vec::new();
        counter.feed(&b, &mut second);
        let tally = counter.finish(&mut second);
        assert_eq!((second, tally), run(&b, options));
    }
}
