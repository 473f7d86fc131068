//! Rainflow counting against published and independent references: the ASTM E1049-85 worked
//! example, a peer implementation's output (PyPI `rainflow` 3.2.0), the §5.4.5 repeating-history
//! construction, and a hysteresis-gate case whose answer follows from its construction.

use stormlife::fatigue::histogram::RangeHistogram;
use stormlife::fatigue::rainflow::{Counter, Cycle, Options, Residue, Tally, count, count_into};

const ASTM_FIG6: [f64; 9] = [-2.0, 1.0, -3.0, 5.0, -1.0, 3.0, -4.0, 4.0, -2.0];

fn count_with(x: &[f64], options: Options) -> (Vec<Cycle>, Tally) {
    let mut cycles = Vec::new();
    let tally = count_into(x, options, &mut cycles).unwrap();
    (cycles, tally)
}

/// Sum of counts per distinct range, in increasing range (exact f64 keys).
fn counts_by_range(cycles: &[Cycle]) -> Vec<(f64, f64)> {
    let mut out: Vec<(f64, f64)> = Vec::new();
    let mut sorted = cycles.to_vec();
    sorted.sort_by(|a, b| a.range.total_cmp(&b.range));
    for c in sorted {
        match out.last_mut() {
            Some((r, n)) if *r == c.range => *n += c.count,
            _ => out.push((c.range, c.count)),
        }
    }
    out
}

/// ASTM E1049-85 (2017) §5.4.4, Fig. 6 and its table of counts: reversals −2, 1, −3, 5, −1, 3,
/// −4, 4, −2 give ranges 3: 0.5, 4: 1.5, 6: 0.5, 8: 1.0, 9: 0.5 cycles. Integer data: exact.
/// Also pins the counters: R = 9 reversals, one full and six half cycles (2·1 + 6 = R − 1),
/// residue r = 7 (H = r − 1).
#[test]
fn rainflow_astm_e1049_example() {
    let (cycles, tally) = count_with(&ASTM_FIG6, Options::default());
    assert_eq!(
        counts_by_range(&cycles),
        [(3.0, 0.5), (4.0, 1.5), (6.0, 0.5), (8.0, 1.0), (9.0, 0.5)]
    );
    assert_eq!(
        tally,
        Tally {
            samples: 9,
            reversals: 9,
            full_cycles: 1,
            half_cycles: 6,
            residue: 7
        }
    );
    // Every range the standard lists comes from actual reversal pairs of the history.
    for c in &cycles {
        assert_eq!(
            c.range,
            (ASTM_FIG6[c.start as usize] - ASTM_FIG6[c.end as usize]).abs()
        );
        assert!(c.start < c.end);
    }
}

/// The same example fed sample by sample (every chunk boundary is at a reversal): the streaming
/// counter gives the batch cycles in the same order.
#[test]
fn rainflow_astm_e1049_example_streamed() {
    let batch = count(&ASTM_FIG6, Options::default()).unwrap();
    let mut counter = Counter::new(Options::default()).unwrap();
    let mut streamed = Vec::new();
    for x in ASTM_FIG6 {
        counter.feed(&[x], &mut streamed);
    }
    assert_eq!(counter.samples(), 9);
    counter.finish(&mut streamed);
    assert_eq!(streamed, batch);
}

const SERIES: [f64; 40] = [
    17.16, 74.73, 44.82, -19.96, 0.8, 0.8, -28.66, -30.01, 37.11, 59.82, 59.82, -28.18, -46.48,
    -46.48, 47.77, 73.8, 42.31, -28.06, -44.51, 5.83, -42.81, 42.96, 42.96, 28.63, -46.67, -49.68,
    -49.68, -10.56, -44.61, 21.61, 12.42, 14.51, -18.0, -18.0, -26.65, 75.78, 51.59, 20.6, 58.46,
    22.37,
];
const PYPI_CYCLES: [(f64, f64, f64, u64, u64); 14] = [
    (57.57000000000001, 45.945, 0.5, 0, 1),
    (20.76, -9.58, 1.0, 3, 5),
    (89.83, 14.905, 1.0, 7, 10),
    (48.64, -18.490000000000002, 1.0, 19, 20),
    (87.47, -0.7749999999999986, 1.0, 18, 22),
    (120.28, 13.66, 1.0, 13, 15),
    (34.05, -27.585, 1.0, 27, 28),
    (2.09, 13.465, 1.0, 30, 31),
    (48.26, -2.5199999999999996, 1.0, 29, 34),
    (124.41, 12.525000000000002, 0.5, 1, 26),
    (125.46000000000001, 13.05, 0.5, 26, 35),
    (55.18, 48.19, 0.5, 35, 37),
    (37.86, 39.53, 0.5, 37, 38),
    (36.09, 40.415, 0.5, 38, 39),
];

/// Peer tool: PyPI `rainflow` 3.2.0 (`extract_cycles`, ASTM E1049 §5.4.4) on a 40-sample series
/// with plateaus (seeded `random.uniform(-50, 80)` rounded to 0.01, 15 % repeated samples); its
/// output is pasted above as printed by Python (`repr`, round-trip exact). Same arithmetic
/// (|a − b|, 0.5·(a + b)) on the same doubles, same plateau convention: bit-exact, same order.
#[test]
fn rainflow_matches_pypi_rainflow_3_2_0() {
    let cycles = count(&SERIES, Options::default()).unwrap();
    let got: Vec<_> = cycles
        .iter()
        .map(|c| (c.range, c.mean, c.count, c.start, c.end))
        .collect();
    assert_eq!(got, PYPI_CYCLES);
}

/// ASTM E1049 §5.4.5 (simplified counting for repeating histories) on the Fig. 6 history taken as
/// a repeating block. Worked by hand: the block repeated is … −2, 1, −3, 5, −1, 3, −4, 4, −2, −2,
/// 1, …; rearranged to start at the highest peak: 5, −1, 3, −4, 4, −2, 1, −3, 5. Counting: −1/3
/// (range 4) closes at −4; −2/1 (3) closes at −3; 4/−3 (7) and 5/−4 (9) close at the final 5.
/// So one full cycle each of ranges 3, 4, 7 and 9: 2F = 8 = the 8 reversals per block. Exact.
#[test]
fn rainflow_repeating_history_astm_e1049_5_4_5() {
    let options = Options {
        residue: Residue::Repeat,
        gate: 0.0,
    };
    let (cycles, tally) = count_with(&ASTM_FIG6, options);
    assert_eq!(
        counts_by_range(&cycles),
        [(3.0, 1.0), (4.0, 1.0), (7.0, 1.0), (9.0, 1.0)]
    );
    let means: Vec<_> = cycles.iter().map(|c| (c.range, c.mean)).collect();
    assert_eq!(means, [(4.0, 1.0), (3.0, -0.5), (7.0, 0.5), (9.0, 0.5)]);
    assert_eq!((tally.full_cycles, tally.half_cycles), (4, 0));
    assert_eq!((tally.reversals, tally.residue), (9, 7));
    for c in &cycles {
        assert!(c.start < c.end);
        assert_eq!(
            c.range,
            (ASTM_FIG6[c.start as usize] - ASTM_FIG6[c.end as usize]).abs()
        );
    }
    // The same counts as the §5.4.4 count of the rearranged, closed history, where the
    // largest range comes out as two half cycles.
    let rearranged = [5.0, -1.0, 3.0, -4.0, 4.0, -2.0, -2.0, 1.0, -3.0, 5.0];
    let plain = count(&rearranged, Options::default()).unwrap();
    assert_eq!(counts_by_range(&plain), counts_by_range(&cycles));
}

/// Hysteresis gate on a constructed signal: a triangle wave between −10 and 10 (slope 0.5 per
/// sample, period 80, 25 periods) plus a ±0.4 alternating zig-zag. The zig-zag makes every ramp
/// sample a reversal (steps +1.3, −0.3), so the ungated count has hundreds of small cycles; with
/// a gate of 1.0 (> every back-move of 0.3) only the triangle's turns remain: peaks 10.4 at
/// i ≡ 40 (mod 80), valleys −9.9 (the later of i ≡ ±1), start −9.6 within the gate band of the
/// first sample. Expected by construction (ASTM three-point on alternating equal ranges): 50 half
/// cycles, the first from the start point to the first peak, the other 49 of range max − min.
/// Under `Repeat` the block closes into 25 full cycles of max − min. Exact (same doubles).
#[test]
fn rainflow_gate_removes_zigzag_below_gate() {
    let x: Vec<f64> = (0..2001)
        .map(|i| {
            let tri = 10.0 - 0.5 * ((i % 80) as f64 - 40.0).abs();
            tri + if i % 2 == 0 { 0.4 } else { -0.4 }
        })
        .collect();
    let (max, min) = x
        .iter()
        .fold((f64::MIN, f64::MAX), |(hi, lo), &v| (hi.max(v), lo.min(v)));
    let (ungated, ungated_tally) = count_with(&x, Options::default());
    assert!(ungated_tally.reversals > 1900, "{ungated_tally:?}");
    assert!(ungated.iter().any(|c| c.range < 1.0));

    let gated = Options {
        gate: 1.0,
        residue: Residue::HalfCycles,
    };
    let (cycles, tally) = count_with(&x, gated);
    assert_eq!(
        (tally.reversals, tally.full_cycles, tally.half_cycles),
        (51, 0, 50)
    );
    assert_eq!(
        (cycles[0].range, cycles[0].start, cycles[0].end),
        (max - x[0], 0, 40)
    );
    assert!(
        cycles[1..]
            .iter()
            .all(|c| c.range == max - min && c.count == 0.5)
    );
    assert_eq!(cycles.last().map(|c| c.end), Some(1999));

    let (closed, closed_tally) = count_with(
        &x,
        Options {
            residue: Residue::Repeat,
            ..gated
        },
    );
    assert_eq!(
        (closed_tally.full_cycles, closed_tally.half_cycles),
        (25, 0)
    );
    assert!(
        closed
            .iter()
            .all(|c| c.range == max - min && c.count == 1.0)
    );
}

/// Histogram sink on the peer-tool series: the total equals the sum of the cycle counts
/// (exact: halves), and each cycle lands in bin ⌊range / w⌋.
#[test]
fn range_histogram_matches_cycle_list() {
    let cycles = count(&SERIES, Options::default()).unwrap();
    let mut h = RangeHistogram::new(5.0).unwrap();
    count_into(&SERIES, Options::default(), &mut h).unwrap();
    let total: f64 = cycles.iter().map(|c| c.count).sum();
    assert_eq!(h.total(), total);
    let mut expected = vec![0.0; h.len()];
    for c in &cycles {
        expected[(c.range / 5.0).floor() as usize] += c.count;
    }
    assert_eq!(h.counts(), &expected[..]);
}

/// A NaN sample (outside the precondition) must neither loop nor be undefined behaviour: debug
/// builds stop at the finiteness assertion; release builds finish with some output.
#[test]
fn nan_sample_terminates() {
    let mut x = SERIES.to_vec();
    x[7] = f64::NAN;
    x[0] = f64::NAN;
    let run = move || {
        let mut n = 0u64;
        for gate in [0.0, 3.0] {
            for residue in [Residue::HalfCycles, Residue::Repeat] {
                let options = Options { gate, residue };
                let tally = count_into(&x, options, &mut |_: Cycle| n += 1).unwrap();
                assert_eq!(tally.samples, 40);
            }
        }
        n
    };
    if cfg!(debug_assertions) {
        assert!(std::panic::catch_unwind(run).is_err());
    } else {
        run();
    }
}
