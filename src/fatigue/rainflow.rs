//! Rainflow cycle counting: ASTM E1049-85 (reapproved 2017), §5.4.4, three-point method.
//!
//! # Algorithm
//! A history x₀, x₁, … is reduced to its *reversals* (peaks and valleys) and the reversals are
//! counted with a stack, in one pass (reversal extraction is fused into the counting loop; no
//! peak–valley array is built). With the three most recent reversals on the stack, X is the range
//! between the newest two and Y the range between the two before it (ASTM E1049 §5.4.4):
//!
//! 1. read the next reversal; with fewer than three on the stack go back to 1;
//! 2. if X < Y go to 1;
//! 3. if Y contains the starting point S (the bottom of the stack), count Y as **one half cycle**,
//!    discard S and make the second point of Y the new starting point; go to 2 (§5.4.4 step 5);
//! 4. otherwise count Y as **one cycle**, discard its two points and go to 2 (step 4);
//! 5. at the end of the data count every range left on the stack as a half cycle (step 6).
//!
//! A cycle's `range` is |a − b| and its `mean` ½(a + b), for the two reversals a (earlier) and b
//! that bound it; `start`/`end` are their 0-based global sample indices across every chunk fed,
//! `start < end`. Cycles come out in the order the standard counts them, which is also the order
//! of the PyPI `rainflow` 3.x `extract_cycles` (range, mean, count, i_start, i_end).
//!
//! # Reversals (the standard way, and the conventions for the ends and plateaus)
//! * The first sample is always a reversal (the starting point S, index 0) and the end of the
//!   history is always a reversal: the last sample without a gate, the pending extreme with one.
//! * Equal consecutive samples (a plateau) are one level: a plateau that is a peak or a valley
//!   is one reversal placed at the **last** sample of the plateau (where the signal leaves it);
//!   a plateau inside a rise or a fall is no reversal. A history whose samples are all equal has
//!   one reversal and no cycles.
//! * Hysteresis gate g ≥ 0 (in the units of the signal): a candidate extreme becomes a reversal
//!   only when the signal has moved back from it by **more than** g; the direction is first set
//!   when the signal leaves the band |x − x₀| ≤ g around the first sample. Every range between
//!   consecutive reversals, and so every counted range, then exceeds g. Near the ends the gate
//!   shifts reversals by at most g: the start stays x₀ even if the signal wanders within g of it
//!   first, and a final retreat of at most g from the pending extreme is not a reversal.
//!   g = 0 is the plain peak–valley extraction.
//!
//! # Residue
//! [`Residue::HalfCycles`] (default) is §5.4.4 literally: the ranges that never close are half
//! cycles (steps 5 and 6). [`Residue::Repeat`] counts the history as one block of a history that
//! repeats (ASTM E1049 §5.4.5, "simplified rainflow counting for repeating histories"; the
//! residue closure of Amzallag et al. 1994, Int. J. Fatigue 16(4), 287–293): the full cycles
//! closed in the pass are kept, and the *residue* — the unclosed reversals, i.e. the start points
//! that step 5 would discard followed by what is left on the stack (the four-point residue of
//! the same history, cf. McInnes & Meehan 2008, Int. J. Fatigue 30(3), 547–559) — is closed on
//! itself: rotated to start at its largest value, run on to that value again, and counted with
//! steps 1, 2 and 4 only. Every cycle is then a full cycle, and the result is the steady count of
//! one block of the block repeated for ever: as a (range, mean) spectrum it equals
//! count(B B B) − count(B B) under §5.4.4 (a property test pins this).
//!
//! # Identities (pinned by tests)
//! With R reversals, F full and H half cycles, r the residue length and F_pass the full cycles
//! closed in the pass (F_pass = F under `HalfCycles`):
//! * both: 2F_pass + r = R;
//! * `HalfCycles`: 2F + H = R − 1 (R ≥ 1) and H = r − 1.
//! * `Repeat`: H = 0 and 2F = R_p, the number of reversals per block of the repeated history
//!   (R − R_p ∈ {0, 1, 2}: the end of the block may join its start monotonically or on a level).
//!
//! # Preconditions and cost
//! Samples must be finite; the caller validates (`stormlife::input` rejects NaN and text).
//! A NaN cannot cause undefined behaviour or an infinite loop — every loop advances a sample or
//! pops the stack — but the cycles it yields are unspecified; debug builds assert finiteness.
//! One pass, O(1) amortised work per sample; the stack holds the residue (a few dozen reversals
//! for stationary random loading) and only grows (amortised, reused) after warm-up, so
//! [`Counter::feed`] allocates nothing once the stack has reached its working size.

use std::fmt;

/// One counted cycle (count 1.0) or half cycle (count 0.5).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cycle {
    /// |a − b|, in the units of the signal.
    pub range: f64,
    /// ½(a + b), in the units of the signal.
    pub mean: f64,
    /// 1.0 for a full cycle, 0.5 for a half cycle.
    pub count: f64,
    /// Global 0-based sample index of the first of the two bounding reversals.
    pub start: u64,
    /// Global 0-based sample index of the second bounding reversal; `start < end`.
    pub end: u64,
}

/// Receives counted cycles. Implemented for any `FnMut(Cycle)`, for `Vec<Cycle>` and for the
/// histograms of [`super::histogram`]. Generic (monomorphised) so the counting loop inlines it.
pub trait CycleSink {
    fn cycle(&mut self, cycle: Cycle);
}

impl<F: FnMut(Cycle)> CycleSink for F {
    #[inline]
    fn cycle(&mut self, cycle: Cycle) {
        self(cycle)
    }
}

impl CycleSink for Vec<Cycle> {
    #[inline]
    fn cycle(&mut self, cycle: Cycle) {
        self.push(cycle)
    }
}

/// What becomes of the residue, the reversals that no cycle closes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Residue {
    /// ASTM E1049 §5.4.4 steps 5–6: every unclosed range is a half cycle.
    #[default]
    HalfCycles,
    /// The history is one block of a repeating history (ASTM E1049 §5.4.5; Amzallag et al.
    /// 1994): the residue is closed on itself and every cycle is a full cycle. A cycle closed
    /// across the end of the block has `start`/`end` = its two reversals in increasing order.
    Repeat,
}

/// Counting options.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Options {
    pub residue: Residue,
    /// Hysteresis gate g ≥ 0 in the units of the signal: a reversal counts only when the signal
    /// has moved back from it by more than g. 0 = no gate.
    pub gate: f64,
}

impl Options {
    /// Checks the gate: finite and ≥ 0.
    pub fn validate(&self) -> Result<(), RainflowError> {
        if self.gate.is_finite() && self.gate >= 0.0 {
            Ok(())
        } else {
            Err(RainflowError::Gate { gate: self.gate })
        }
    }
}

/// Errors of rainflow counting and of its histograms.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RainflowError {
    #[error(
        "rainflow hysteresis gate {gate} is not allowed: it must be finite and ≥ 0 \
         (in the units of the signal; 0 = no gate)"
    )]
    Gate { gate: f64 },
    #[error(
        "{what} bin width {width} is not allowed: it must be finite and > 0 \
         (in the units of the signal)"
    )]
    BinWidth { what: &'static str, width: f64 },
    #[error(
        "cannot merge histograms with different bin widths ({what}: {left} and {right}); \
         both must use the same width"
    )]
    BinWidthMismatch {
        what: &'static str,
        left: f64,
        right: f64,
    },
}

/// Totals of one counted history.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Tally {
    /// Samples fed.
    pub samples: u64,
    /// Reversals extracted (R), the first sample and the end of the history included.
    pub reversals: u64,
    /// Full cycles emitted (F), those closing the residue under [`Residue::Repeat`] included.
    pub full_cycles: u64,
    /// Half cycles emitted (H).
    pub half_cycles: u64,
    /// Reversals left unclosed by the pass (r): the step-5 start points plus the final stack.
    /// The same for both residue policies; 2·F_pass + r = R.
    pub residue: u64,
}

/// A reversal: its value and global sample index.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Point {
    value: f64,
    index: u64,
}

#[inline(always)]
fn make_cycle(a: Point, b: Point, count: f64) -> Cycle {
    Cycle {
        range: (a.value - b.value).abs(),
        mean: 0.5 * (a.value + b.value),
        count,
        start: a.index,
        end: b.index,
    }
}

/// Where the reversal extraction stands between samples.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Phase {
    /// Nothing fed yet.
    Empty,
    /// The first sample is on the stack; the signal has not yet left its gate band.
    Start,
    /// Rising: the candidate is the running maximum since the last reversal.
    Rising,
    /// Falling: the candidate is the running minimum since the last reversal.
    Falling,
}

/// Streaming rainflow counter: feed chunks in order, then [`finish`](Counter::finish).
/// The result is bit-for-bit that of [`count`] on the concatenated samples, for any chunking.
#[derive(Clone)]
pub struct Counter {
    options: Options,
    phase: Phase,
    /// Candidate extreme (Rising/Falling): becomes a reversal when the signal turns back;
    /// in the Start phase, the first sample.
    candidate: Point,
    /// The three-point stack; `stack[0]` is the current starting point S.
    stack: Vec<Point>,
    /// `Repeat` only: the start points discarded by step 5 (the diverging part of the residue).
    prefix: Vec<Point>,
    /// `Repeat` only: scratch for closing the residue.
    closure: Vec<Point>,
    samples: u64,
    reversals: u64,
    full_cycles: u64,
    half_cycles: u64,
    discarded: u64,
}

impl fmt::Debug for Counter {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Counter")
            .field("options", &self.options)
            .field("samples", &self.samples)
            .field("reversals", &self.reversals)
            .field("stack", &self.stack.len())
            .finish_non_exhaustive()
    }
}

impl Default for Counter {
    /// §5.4.4 as written: half-cycle residue, no gate.
    fn default() -> Self {
        Self::with_valid(Options::default())
    }
}

impl Counter {
    /// A counter with validated options.
    pub fn new(options: Options) -> Result<Self, RainflowError> {
        options.validate()?;
        Ok(Self::with_valid(options))
    }

    fn with_valid(options: Options) -> Self {
        Self {
            options,
            phase: Phase::Empty,
            candidate: Point {
                value: 0.0,
                index: 0,
            },
            stack: Vec::with_capacity(64),
            prefix: Vec::new(),
            closure: Vec::new(),
            samples: 0,
            reversals: 0,
            full_cycles: 0,
            half_cycles: 0,
            discarded: 0,
        }
    }

    pub fn options(&self) -> Options {
        self.options
    }

    /// Samples fed so far.
    pub fn samples(&self) -> u64 {
        self.samples
    }

    /// Reversals confirmed so far (the pending extreme not included).
    pub fn reversals(&self) -> u64 {
        self.reversals
    }

    /// Feeds the next chunk of the history; emits every cycle the chunk closes. Allocation-free
    /// once the stack has reached its working size. Samples must be finite (see module docs).
    pub fn feed(&mut self, chunk: &[f64], sink: &mut impl CycleSink) {
        debug_assert!(
            chunk.iter().all(|x| x.is_finite()),
            "rainflow samples must be finite"
        );
        let base = self.samples;
        self.samples += chunk.len() as u64;
        let mut i = 0usize;
        if self.phase == Phase::Empty {
            let Some(&first) = chunk.first() else {
                return;
            };
            let start = Point {
                value: first,
                index: base,
            };
            self.push_reversal(start, sink);
            self.candidate = start;
            self.phase = Phase::Start;
            i = 1;
        }
        if self.phase == Phase::Start {
            // The direction is set when the signal first leaves the band |x − x₀| ≤ g.
            let first = self.candidate.value;
            let gate = self.options.gate;
            while i < chunk.len() {
                let x = chunk[i];
                let index = base + i as u64;
                i += 1;
                if x > first + gate {
                    self.phase = Phase::Rising;
                } else if x < first - gate {
                    self.phase = Phase::Falling;
                } else {
                    continue;
                }
                self.candidate = Point { value: x, index };
                break;
            }
            if self.phase == Phase::Start {
                return;
            }
        }
        if self.options.gate == 0.0 {
            self.scan::<false>(chunk, i, base, sink);
        } else {
            self.scan::<true>(chunk, i, base, sink);
        }
    }

    /// The scan after the start. The candidate is the running extreme since the last reversal
    /// (a level is placed at its last sample): a sample at or beyond it extends it, a sample
    /// more than g back from it (`GATED`; without a gate, any sample back from it) turns, and
    /// with a gate a sample in between is passed over. A run of extending samples is scanned
    /// with no data-dependent select (the candidate is then the previous sample), so the inner
    /// loops are a compare and a well-predicted branch per sample, or per four samples.
    #[inline]
    fn scan<const GATED: bool>(
        &mut self,
        chunk: &[f64],
        mut i: usize,
        base: u64,
        sink: &mut impl CycleSink,
    ) {
        let n = chunk.len();
        let gate = self.options.gate;
        let mut candidate = self.candidate;
        let mut rising = self.phase == Phase::Rising;
        while i < n {
            let run_start = i;
            let mut prev = candidate.value;
            // Runs of white noise end within a sample or two: take two samples one by one, then
            // four per well-predicted branch (`&` does not short-circuit) while the run clearly
            // goes on, then one by one to its end. Same samples consumed as a plain loop.
            if rising {
                if i < n && chunk[i] >= prev {
                    prev = chunk[i];
                    i += 1;
                    if i < n && chunk[i] >= prev {
                        prev = chunk[i];
                        i += 1;
                        while let Some(w) = chunk.get(i..i + 4) {
                            if !((w[0] >= prev) & (w[1] >= w[0]) & (w[2] >= w[1]) & (w[3] >= w[2]))
                            {
                                break;
                            }
                            prev = w[3];
                            i += 4;
                        }
                        while i < n && chunk[i] >= prev {
                            prev = chunk[i];
                            i += 1;
                        }
                    }
                }
            } else if i < n && chunk[i] <= prev {
                prev = chunk[i];
                i += 1;
                if i < n && chunk[i] <= prev {
                    prev = chunk[i];
                    i += 1;
                    while let Some(w) = chunk.get(i..i + 4) {
                        if !((w[0] <= prev) & (w[1] <= w[0]) & (w[2] <= w[1]) & (w[3] <= w[2])) {
                            break;
                        }
                        prev = w[3];
                        i += 4;
                    }
                    while i < n && chunk[i] <= prev {
                        prev = chunk[i];
                        i += 1;
                    }
                }
            }
            if i > run_start {
                candidate = Point {
                    value: prev,
                    index: base + (i - 1) as u64,
                };
            }
            if i == n {
                break;
            }
            // chunk[i] is back from the candidate: by more than the gate, it turns.
            let x = chunk[i];
            if GATED {
                let turns = if rising {
                    x < candidate.value - gate
                } else {
                    x > candidate.value + gate
                };
                if !turns {
                    i += 1;
                    continue;
                }
            }
            // The candidate is a reversal and chunk[i] the new candidate.
            self.push_reversal(candidate, sink);
            candidate = Point {
                value: x,
                index: base + i as u64,
            };
            rising = !rising;
            i += 1;
        }
        self.candidate = candidate;
        self.phase = if rising {
            Phase::Rising
        } else {
            Phase::Falling
        };
    }

    /// ASTM E1049 §5.4.4 steps 2–5 for a new reversal. The newest reversal c stays in a
    /// register while Y = (a, b), the top two of the stack, is compared with X = (b, c); it is
    /// pushed once no more cycles close.
    #[inline(always)]
    fn push_reversal(&mut self, c: Point, sink: &mut impl CycleSink) {
        self.reversals += 1;
        while let [.., a, b] = self.stack[..] {
            // `x < y` is false for a NaN range: a NaN pops (unspecified output), never spins.
            if (c.value - b.value).abs() < (b.value - a.value).abs() {
                break;
            }
            let n = self.stack.len();
            if n == 2 {
                // Y contains the starting point: half cycle, S moves to the second point of Y.
                self.discard_start(a, b, sink);
                self.stack[0] = b;
                self.stack.truncate(1);
            } else {
                sink.cycle(make_cycle(a, b, 1.0));
                self.full_cycles += 1;
                self.stack.truncate(n - 2);
            }
        }
        self.stack.push(c);
    }

    /// Step 5: under `HalfCycles` the range S–b is a half cycle; under `Repeat` S joins the
    /// residue prefix and is closed at the end.
    #[inline(never)]
    fn discard_start(&mut self, start: Point, b: Point, sink: &mut impl CycleSink) {
        self.discarded += 1;
        match self.options.residue {
            Residue::HalfCycles => {
                sink.cycle(make_cycle(start, b, 0.5));
                self.half_cycles += 1;
            }
            Residue::Repeat => self.prefix.push(start),
        }
    }

    /// Ends the history: the pending extreme is the last reversal, then the residue is emitted
    /// per the policy (step 6, or closed on itself under `Repeat`). Returns the totals.
    pub fn finish(mut self, sink: &mut impl CycleSink) -> Tally {
        self.finish_and_reset(sink)
    }

    /// [`finish`](Counter::finish), then make the counter ready for a new history with the same
    /// options, keeping its buffers (for many short histories without reallocating).
    pub fn finish_and_reset(&mut self, sink: &mut impl CycleSink) -> Tally {
        if matches!(self.phase, Phase::Rising | Phase::Falling) {
            self.push_reversal(self.candidate, sink);
        }
        let residue = self.discarded + self.stack.len() as u64;
        match self.options.residue {
            Residue::HalfCycles => {
                for pair in self.stack.windows(2) {
                    sink.cycle(make_cycle(pair[0], pair[1], 0.5));
                }
                self.half_cycles += self.stack.len().saturating_sub(1) as u64;
            }
            Residue::Repeat => {
                self.prefix.extend_from_slice(&self.stack);
                self.full_cycles += close_residue(&self.prefix, &mut self.closure, sink);
            }
        }
        let tally = Tally {
            samples: self.samples,
            reversals: self.reversals,
            full_cycles: self.full_cycles,
            half_cycles: self.half_cycles,
            residue,
        };
        self.phase = Phase::Empty;
        self.stack.clear();
        self.prefix.clear();
        self.closure.clear();
        self.samples = 0;
        self.reversals = 0;
        self.full_cycles = 0;
        self.half_cycles = 0;
        self.discarded = 0;
        tally
    }
}

/// Closes a residue on itself (ASTM E1049 §5.4.5): rotate it to start at its largest value,
/// run on to that value again, drop the points that are no reversal of the closed sequence
/// (where the end joins the start monotonically or on a level: the later point is kept, as for
/// a plateau), and count with steps 1, 2 and 4 only. Starting at the maximum, a range Y that
/// contains the start can satisfy X ≥ Y only when the maximum comes round again, so every cycle
/// is full and the sequence reduces to one point. Returns the cycles emitted; their
/// `start < end` are the two residue indices in increasing order.
fn close_residue(points: &[Point], work: &mut Vec<Point>, sink: &mut impl CycleSink) -> u64 {
    work.clear();
    if points.len() < 2 {
        return 0;
    }
    let mut top = 0;
    for (k, p) in points.iter().enumerate() {
        if p.value > points[top].value {
            top = k;
        }
    }
    let closed = points[top..]
        .iter()
        .chain(&points[..top])
        .chain(std::iter::once(&points[top]));
    let mut full = 0;
    for &p in closed {
        match work[..] {
            [.., last] if p.value == last.value => {
                let k = work.len() - 1;
                work[k] = p;
            }
            [.., before, last] if (last.value - before.value) * (p.value - last.value) > 0.0 => {
                let k = work.len() - 1;
                work[k] = p;
            }
            _ => work.push(p),
        }
        while let [.., a, b, c] = work[..] {
            if (c.value - b.value).abs() < (b.value - a.value).abs() {
                break;
            }
            let (first, second) = if a.index < b.index { (a, b) } else { (b, a) };
            sink.cycle(make_cycle(first, second, 1.0));
            full += 1;
            let n = work.len();
            work[n - 3] = c;
            work.truncate(n - 2);
        }
    }
    full
}

/// The extreme of a smooth signal between its samples, from the sample y₁ and its neighbours:
/// the vertex of the parabola through (−Δt, y₀), (0, y₁), (Δt, y₂),
/// y₁ − (y₂ − y₀)² / (8 (y₂ − 2y₁ + y₀)), when y₁ is a strict extreme of the three, else y₁.
///
/// Three-point quadratic interpolation of a sampled peak (Smith & Serra 1987, "PARSHL",
/// Proc. ICMC, §"Peak detection"; the parabola's vertex lies within ±Δt/2 of the sample, so the
/// correction is bounded and never moves the extreme past a neighbour). For a sinusoid sampled
/// n times per period the sampled peak is low by up to 1 − cos(π/n) (7.6 % at n = 8, 29 % at
/// n = 4); the vertex is off by O((2π/n)⁴): at most 0.85 % at n = 8 and 12 % at n = 4 (test
/// `vertex_of_a_sampled_cosine`), so a response whose damage sits in modes sampled ≥ 16 times
/// per period is counted within 0.06 % per peak.
#[inline]
pub fn vertex(y0: f64, y1: f64, y2: f64) -> f64 {
    let curvature = y2 - 2.0 * y1 + y0;
    let shift = (y2 - y0) * (y2 - y0) / (8.0 * curvature);
    if (y1 - y0) * (y2 - y1) < 0.0 {
        y1 - shift
    } else {
        y1
    }
}

/// A [`Counter`] for a *simulated* response sampled by a time integrator: every strict extreme
/// is replaced by its [`vertex`] before counting (the first and last samples are kept), so
/// the peaks clipped by the sampling are recovered: a clipped peak errs by O(Δt²), a vertex by
/// O(Δt⁴) (the damage of the default study's storm passages then converges about as Δt^3.5,
/// `PassageOptions`' table). The reversal structure is unchanged: a vertex lies beyond its sample
/// on the same side, so each strict peak stays a peak and each strict valley a valley. Samples
/// reach the counter one step late (the next sample decides), and samples strictly inside a
/// rise or a fall, which are never reversals, are not fed at all: the cycles' ranges, means
/// and counts equal those of `Counter::feed` on the whole refined sequence (their `start` and
/// `end` indices count the samples fed). Measured data are counted with [`Counter`] as they are
/// (the `rainflow` command).
#[derive(Debug, Clone, Default)]
pub struct ResponseCounter {
    counter: Counter,
    /// The last two samples (y₀, y₁) and how many of them are held (0, 1 or 2).
    y0: f64,
    y1: f64,
    held: u8,
}

impl ResponseCounter {
    /// Feed the next sample of the response.
    #[inline]
    pub fn push(&mut self, y2: f64, sink: &mut impl CycleSink) {
        let (y0, y1) = (self.y0, self.y1);
        self.y0 = y1;
        self.y1 = y2;
        let out = match self.held {
            0 => {
                self.held = 1;
                return;
            }
            // The first sample is the start, fed as it is.
            1 => {
                self.held = 2;
                y1
            }
            // Strictly inside a rise or a fall: never a reversal.
            _ if (y1 - y0) * (y2 - y1) > 0.0 => return,
            _ => vertex(y0, y1, y2),
        };
        self.counter.feed(std::slice::from_ref(&out), sink);
    }

    /// Feed the held sample, close the residue (half cycles, ASTM E1049 §5.4.4) and reset.
    pub fn finish_and_reset(&mut self, sink: &mut impl CycleSink) -> Tally {
        if self.held > 0 {
            self.counter.feed(std::slice::from_ref(&self.y1), sink);
        }
        self.held = 0;
        self.counter.finish_and_reset(sink)
    }
}

/// Counts a whole history at once (batch form of [`Counter`]).
pub fn count(samples: &[f64], options: Options) -> Result<Vec<Cycle>, RainflowError> {
    let mut cycles = Vec::new();
    count_into(samples, options, &mut cycles)?;
    Ok(cycles)
}

/// Counts a whole history into a sink; returns the totals.
pub fn count_into(
    samples: &[f64],
    options: Options,
    sink: &mut impl CycleSink,
) -> Result<Tally, RainflowError> {
    let mut counter = Counter::new(options)?;
    counter.feed(samples, sink);
    Ok(counter.finish(sink))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The vertex of a cosine sampled n times per period, true peak anywhere between samples:
    /// worst error against the closed form, computed on a fine grid of offsets (the bounds in
    /// the doc of `vertex`, plus 1 % of themselves for the grid).
    #[test]
    fn vertex_of_a_sampled_cosine() {
        for (n, raw_bound, vertex_bound) in [(4.0, 0.2929, 0.1162), (8.0, 0.07612, 0.008471)] {
            let h = std::f64::consts::TAU / n;
            let (mut raw, mut refined) = (0.0_f64, 0.0_f64);
            // Offsets strictly inside (−h/2, h/2): at ±h/2 exactly two samples tie, which is a
            // plateau (one reversal at the sample; a tie has probability zero in a response).
            for k in 0..1000 {
                let d = ((k as f64 + 0.5) / 1000.0 - 0.5) * h;
                let (y0, y1, y2) = ((-h - d).cos(), (-d).cos(), (h - d).cos());
                raw = raw.max(1.0 - y1);
                refined = refined.max((1.0 - vertex(y0, y1, y2)).abs());
                // A valley is refined the same way.
                assert_eq!(vertex(-y0, -y1, -y2), -vertex(y0, y1, y2));
            }
            // The offsets nearest ±h/2 are 0.0005 h inside, where 1 − cos is smaller by
            // sin(h/2)·0.0005 h: 1.9e-3 of the bound at n = 4, 1.4e-3 at n = 8.
            assert!((raw - raw_bound).abs() < 3e-3 * raw_bound, "{n}: raw {raw}");
            assert!(refined <= vertex_bound * 1.01, "{n}: vertex {refined}");
            assert!(refined > 0.9 * vertex_bound, "{n}: vertex {refined}");
        }
        // Not a strict extreme: the sample itself.
        assert_eq!(vertex(1.0, 2.0, 3.0), 2.0);
        assert_eq!(vertex(1.0, 2.0, 2.0), 2.0);
    }

    /// A sine of amplitude 10 sampled 8 times per period with its peaks between samples: the
    /// response counter sees ranges within the vertex bound of 2a = 20, the plain counter up to
    /// 7.6 % low; both count the same number of cycles.
    #[test]
    fn response_counter_recovers_clipped_peaks() {
        let n = 8.0;
        let samples: Vec<f64> = (0..400)
            .map(|i| 10.0 * (std::f64::consts::TAU * (i as f64 + 0.37) / n).sin())
            .collect();
        let plain = count(&samples, Options::default()).unwrap();
        let mut refined = Vec::new();
        let mut rc = ResponseCounter::default();
        for &y in &samples {
            rc.push(y, &mut refined);
        }
        let tally = rc.finish_and_reset(&mut refined);
        assert!(
            tally.samples < samples.len() as u64 / 2,
            "monotone samples are skipped"
        );
        // Equal ranges close as full cycles or stay as two half cycles depending on the last
        // bits, so compare the total count and the ranges of the peak-to-valley cycles (the
        // first and last half cycles start or end at a non-peak sample).
        let total = |c: &[Cycle]| c.iter().map(|c| c.count).sum::<f64>();
        assert!((total(&plain) - total(&refined)).abs() <= 0.5);
        assert!(total(&plain) > 40.0);
        for c in plain.iter().filter(|c| c.range > 15.0) {
            let a = c.range;
            assert!(
                a < 20.0 * (1.0 - 0.01) && a > 20.0 * (1.0 - 0.0762),
                "plain {a}"
            );
        }
        for c in refined.iter().filter(|c| c.range > 15.0) {
            assert!(
                (c.range - 20.0).abs() < 20.0 * 0.0085,
                "refined {}",
                c.range
            );
        }
        // Counting the refined sequence with the plain counter gives the same cycles.
        let mut seq = vec![samples[0]];
        seq.extend(samples.windows(3).map(|w| vertex(w[0], w[1], w[2])));
        seq.push(samples[samples.len() - 1]);
        let key = |c: &[Cycle]| {
            c.iter()
                .map(|c| (c.range, c.mean, c.count))
                .collect::<Vec<_>>()
        };
        assert_eq!(
            key(&count(&seq, Options::default()).unwrap()),
            key(&refined)
        );
    }

    /// ASTM E1049-85 §5.4.4, Fig. 6: the cycle list in counting order, with the indices the
    /// PyPI `rainflow` 3.2.0 `extract_cycles` gives for the same series (checked by hand
    /// against the standard's steps). Exact: integer data, no rounding anywhere.
    #[test]
    fn rainflow_astm_e1049_fig6_cycle_list() {
        let x = [-2.0, 1.0, -3.0, 5.0, -1.0, 3.0, -4.0, 4.0, -2.0];
        let cycles = count(&x, Options::default()).unwrap();
        let expected = [
            (3.0, -0.5, 0.5, 0, 1),
            (4.0, -1.0, 0.5, 1, 2),
            (4.0, 1.0, 1.0, 4, 5),
            (8.0, 1.0, 0.5, 2, 3),
            (9.0, 0.5, 0.5, 3, 6),
            (8.0, 0.0, 0.5, 6, 7),
            (6.0, 1.0, 0.5, 7, 8),
        ];
        let got: Vec<_> = cycles
            .iter()
            .map(|c| (c.range, c.mean, c.count, c.start, c.end))
            .collect();
        assert_eq!(got, expected);
    }

    /// Gate validation: the error names the value.
    #[test]
    fn gate_must_be_finite_and_non_negative() {
        for gate in [-1.0, -1e-300, f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let err = Counter::new(Options {
                gate,
                ..Options::default()
            })
            .unwrap_err();
            assert!(matches!(err, RainflowError::Gate { .. }), "{gate}");
            assert!(err.to_string().contains(&gate.to_string()), "{err}");
        }
        assert!(
            Counter::new(Options {
                gate: 0.0,
                ..Options::default()
            })
            .is_ok()
        );
    }

    /// Degenerate histories: nothing, one sample, a level, two samples.
    #[test]
    fn short_and_flat_histories() {
        let tally = |x: &[f64]| count_into(x, Options::default(), &mut Vec::new()).unwrap();
        assert_eq!(tally(&[]).reversals, 0);
        assert_eq!(tally(&[1.0]).reversals, 1);
        let flat = tally(&[2.0, 2.0, 2.0]);
        assert_eq!((flat.reversals, flat.half_cycles), (1, 0));
        let two = count(&[0.0, 1.5], Options::default()).unwrap();
        assert_eq!(
            two,
            [Cycle {
                range: 1.5,
                mean: 0.75,
                count: 0.5,
                start: 0,
                end: 1
            }]
        );
    }

    /// Plateau conventions: a level peak sits at its last sample; a level inside a rise is none.
    #[test]
    fn plateau_reversal_at_last_sample() {
        let x = [0.0, 2.0, 2.0, 2.0, 1.0, 1.0, 3.0, 3.0];
        let cycles = count(&x, Options::default()).unwrap();
        // Reversals 0@0, 2@3, 1@5, 3@7: the last closes 2–1 (full), then 0–3 is a half cycle.
        let ends: Vec<_> = cycles.iter().map(|c| (c.start, c.end, c.count)).collect();
        assert_eq!(ends, [(3, 5, 1.0), (0, 7, 0.5)]);
    }
}
