//! Exact order statistics of many groups of values read in passes, in bounded memory (issue
//! #20: the annual summary of 10⁶ realisations × 100 years is 10⁸ values a column, 0.8 GB to
//! hold).
//!
//! **Radix selection** (Knuth, TAOCP Vol. 3, §5.2.2 and ex. 5.2.5; the selection analogue of
//! MSD radix sort): every f64 maps to the u64 key whose unsigned order is the IEEE 754
//! totalOrder (`f64::total_cmp`). The first pass counts each group's values by the key's top
//! [`DIGIT_BITS`] bits; the bucket holding the wanted rank fixes those bits, and the next pass
//! counts the next bits of only the values in that bucket, and so on. Once a bucket holds at
//! most [`COLLECT_LIMIT`] values they are collected and the rank selected among them; a bucket
//! fixed to all 64 bits is a single value. The result is the value of that rank, exactly —
//! the value a sort would put there — in 2–6 passes over the data and
//! O(groups × ranks × 2^DIGIT_BITS) memory, whatever the number of values.
//!
//! Small inputs are held and selected in memory in one pass ([`Budget`]); both routes give the
//! same values to the bit.

/// Bits of the key fixed per counting pass (4,096 buckets a wanted rank).
pub const DIGIT_BITS: u32 = 12;
/// A bucket with at most this many values is collected and selected in memory.
pub const COLLECT_LIMIT: u32 = 4096;

/// The u64 key of `x` whose unsigned order is `f64::total_cmp`'s (the standard library's own
/// mapping: negative values have every bit but the sign flipped), offset to unsigned.
pub fn key(x: f64) -> u64 {
    let bits = x.to_bits() as i64;
    let ordered = bits ^ ((((bits >> 63) as u64) >> 1) as i64);
    (ordered as u64) ^ (1 << 63)
}

/// The f64 of a key ([`key`]'s inverse).
pub fn value_of(key: u64) -> f64 {
    let ordered = (key ^ (1 << 63)) as i64;
    let bits = ordered ^ ((((ordered >> 63) as u64) >> 1) as i64);
    f64::from_bits(bits as u64)
}

/// How many values may be held at once before selection switches to counting passes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Budget {
    pub values: usize,
}

impl Budget {
    /// 2^25 values (256 MB of f64): a summary of 335,000 realisations × 100 years in memory.
    pub const DEFAULT: Budget = Budget { values: 1 << 25 };
}

/// What the passes over the data find for each group: the count, the sum in the order the
/// values come, and the values at the wanted ranks.
#[derive(Debug, Clone, PartialEq)]
pub struct GroupStatistics {
    pub count: u64,
    pub sum: f64,
    /// (rank, value), in the order [`select`]'s `ranks_of` gave the ranks.
    pub at_rank: Vec<(u64, f64)>,
}

/// A range of keys still searched: those whose top `bits` bits are `prefix`. Its values are
/// counted by their next digit, or collected once few enough.
#[derive(Debug, Clone)]
struct Bucket {
    group: usize,
    prefix: u64,
    bits: u32,
    /// The lowest key of the range and the range's width − 1 (one comparison per value).
    lowest: u64,
    span: u64,
    collect: bool,
    counts: Vec<u32>,
    values: Vec<f64>,
}

impl Bucket {
    fn new(group: usize, prefix: u64, bits: u32, collect: bool) -> Self {
        let (lowest, span) = match bits {
            0 => (0, u64::MAX),
            64.. => (prefix, 0),
            _ => (prefix << (64 - bits), u64::MAX >> bits),
        };
        Self {
            group,
            prefix,
            bits,
            lowest,
            span,
            collect,
            counts: if collect {
                Vec::new()
            } else {
                vec![0; 1 << DIGIT_BITS.min(64 - bits)]
            },
            values: Vec::new(),
        }
    }

    fn holds(&self, k: u64) -> bool {
        k.wrapping_sub(self.lowest) <= self.span
    }

    /// The digit of `k` after the fixed bits.
    fn digit(&self, k: u64) -> usize {
        let step = DIGIT_BITS.min(64 - self.bits);
        ((k << self.bits) >> (64 - step)) as usize
    }
}

/// One wanted rank of one group: the bucket it lies in and its rank there.
#[derive(Debug, Clone)]
struct Target {
    rank: u64,
    bucket: usize,
    rank_within: u64,
    found: Option<f64>,
}

/// Where rank `rank_within` of a bucket's counted values lies: (digit, rank in it, its count).
fn locate(counts: &[u32], rank_within: u64) -> (u64, u64, u64) {
    let mut below = 0u64;
    for (d, &c) in counts.iter().enumerate() {
        let c = u64::from(c);
        if rank_within < below + c {
            return (d as u64, rank_within - below, c);
        }
        below += c;
    }
    (counts.len().saturating_sub(1) as u64, 0, 0)
}

/// The values at the wanted ranks (0-based, in `total_cmp` order) of every group, with each
/// group's count and sum, from `passes`: a function that calls its argument with
/// (group, value) for every value, in the same order each time it is called. `ranks_of(count)`
/// gives a group's wanted ranks (each below count). Within `budget` the values are held in
/// one pass; otherwise radix selection (module doc) makes two to six.
pub fn select<E>(
    groups: usize,
    budget: Budget,
    total: usize,
    ranks_of: impl Fn(u64) -> Vec<u64>,
    mut passes: impl FnMut(&mut dyn FnMut(usize, f64)) -> Result<(), E>,
) -> Result<Vec<GroupStatistics>, E> {
    // An empty group has no ranks to find.
    let ranks = |n: u64| if n == 0 { Vec::new() } else { ranks_of(n) };
    let mut count = vec![0u64; groups];
    let mut sum = vec![0.0f64; groups];
    if total <= budget.values {
        let mut held: Vec<Vec<f64>> = vec![Vec::new(); groups];
        passes(&mut |g, x| held[g].push(x))?;
        return Ok(held
            .into_iter()
            .map(|mut v| {
                let n = v.len() as u64;
                let s = v.iter().fold(0.0, |a, &x| a + x);
                let at_rank = ranks(n)
                    .into_iter()
                    .map(|r| (r, select_in(&mut v, r)))
                    .collect();
                GroupStatistics {
                    count: n,
                    sum: s,
                    at_rank,
                }
            })
            .collect());
    }
    // Pass 1: count, sum and the first digit of every value.
    let mut buckets: Vec<Bucket> = (0..groups).map(|g| Bucket::new(g, 0, 0, false)).collect();
    passes(&mut |g, x| {
        count[g] += 1;
        sum[g] += x;
        let b = &mut buckets[g];
        let d = b.digit(key(x));
        b.counts[d] += 1;
    })?;
    let mut targets: Vec<Target> = Vec::new();
    let mut of_group: Vec<Vec<usize>> = vec![Vec::new(); groups];
    for g in 0..groups {
        for rank in ranks(count[g]) {
            of_group[g].push(targets.len());
            targets.push(Target {
                rank,
                bucket: g,
                rank_within: rank,
                found: None,
            });
        }
    }
    loop {
        // Every unfound target into the sub-bucket of its rank (targets in the same one share
        // it); a collected bucket's targets are found.
        let mut next: Vec<Bucket> = Vec::new();
        let mut active: Vec<Vec<usize>> = vec![Vec::new(); groups];
        for t in targets.iter_mut().filter(|t| t.found.is_none()) {
            let b = &mut buckets[t.bucket];
            if b.collect {
                t.found = Some(select_in(&mut b.values, t.rank_within));
                continue;
            }
            let step = DIGIT_BITS.min(64 - b.bits);
            let (d, within, c) = locate(&b.counts, t.rank_within);
            let (prefix, bits) = ((b.prefix << (step % 64)) | d, b.bits + step);
            t.rank_within = within;
            if bits == 64 {
                t.found = Some(value_of(prefix));
                continue;
            }
            let g = b.group;
            let shared = active[g]
                .iter()
                .copied()
                .find(|&i| next[i].prefix == prefix && next[i].bits == bits);
            t.bucket = shared.unwrap_or_else(|| {
                next.push(Bucket::new(g, prefix, bits, c <= u64::from(COLLECT_LIMIT)));
                active[g].push(next.len() - 1);
                next.len() - 1
            });
        }
        if next.is_empty() {
            break;
        }
        buckets = next;
        // A value lies in at most one of its group's buckets (they are disjoint key ranges).
        passes(&mut |g, x| {
            let k = key(x);
            for &i in &active[g] {
                let b = &mut buckets[i];
                if b.holds(k) {
                    if b.collect {
                        b.values.push(x);
                    } else {
                        let d = b.digit(k);
                        b.counts[d] += 1;
                    }
                    break;
                }
            }
        })?;
    }
    Ok((0..groups)
        .map(|g| GroupStatistics {
            count: count[g],
            sum: sum[g],
            at_rank: of_group[g]
                .iter()
                .map(|&i| (targets[i].rank, targets[i].found.unwrap_or(f64::NAN)))
                .collect(),
        })
        .collect())
}

/// The value of rank `r` (0-based) of `v` in `total_cmp` order.
fn select_in(v: &mut [f64], r: u64) -> f64 {
    let r = (r as usize).min(v.len().saturating_sub(1));
    *v.select_nth_unstable_by(r, f64::total_cmp).1
}

/// The ranks (0-based) Hyndman & Fan's (1996) definition 8 of the p-quantile reads among n
/// values: h = (n + 1/3)p + 1/3, the ⌊h⌋-th and (⌊h⌋+1)-th smallest (1-based), the extremes
/// outside [1, n) (as `statrs` computes it); n ≥ 1.
pub fn hf8_ranks(n: u64, p: f64) -> (u64, u64) {
    let n = n.max(1);
    let h = (n as f64 + 1.0 / 3.0) * p + 1.0 / 3.0;
    let hf = h as i64;
    if hf <= 0 || p == 0.0 {
        (0, 0)
    } else if hf >= n as i64 || p == 1.0 {
        (n - 1, n - 1)
    } else {
        (hf as u64 - 1, hf as u64)
    }
}

/// The definition-8 p-quantile from the values at its [`hf8_ranks`]: a + (h − ⌊h⌋)(b − a).
pub fn hf8_value(n: u64, p: f64, a: f64, b: f64) -> f64 {
    let (lo, hi) = hf8_ranks(n, p);
    if lo == hi {
        return a;
    }
    let h = (n as f64 + 1.0 / 3.0) * p + 1.0 / 3.0;
    a + (h - (h as i64) as f64) * (b - a)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;
    use statrs::statistics::{Data, OrderStatistics};

    fn run(groups: usize, data: &[(usize, f64)], budget: usize) -> Vec<GroupStatistics> {
        let ranks = |n: u64| {
            [0.05, 0.5, 0.95]
                .iter()
                .flat_map(|&p| {
                    let (a, b) = hf8_ranks(n, p);
                    [a, b]
                })
                .collect()
        };
        select::<()>(groups, Budget { values: budget }, data.len(), ranks, |f| {
            data.iter().for_each(|&(g, x)| f(g, x));
            Ok(())
        })
        .unwrap()
    }

    proptest! {
        /// The key orders as `total_cmp` and inverts.
        #[test]
        fn key_is_the_total_order(a in any::<f64>(), b in any::<f64>()) {
            prop_assert_eq!(key(a).cmp(&key(b)), a.total_cmp(&b));
            prop_assert_eq!(value_of(key(a)).to_bits(), a.to_bits());
        }

        /// Radix selection (no budget) gives the in-memory values to the bit, and both the
        /// sorted values at the ranks, for spread, concentrated and repeated values.
        #[test]
        fn radix_selection_is_the_sort(
            data in proptest::collection::vec(
                (0usize..3, prop_oneof![
                    1e-12f64..1e3,
                    1.0f64..1.0001,
                    prop::sample::select(vec![0.0f64, 0.5, 0.5, 2.0]),
                    -5.0f64..5.0,
                ]),
                1..3000),
        ) {
            let held = run(3, &data, usize::MAX);
            let radix = run(3, &data, 0);
            prop_assert_eq!(&held, &radix);
            for (g, s) in held.iter().enumerate() {
                let mut v: Vec<f64> = data.iter().filter(|d| d.0 == g).map(|d| d.1).collect();
                v.sort_by(f64::total_cmp);
                prop_assert_eq!(s.count, v.len() as u64);
                for &(r, x) in &s.at_rank {
                    prop_assert_eq!(x.to_bits(), v[r as usize].to_bits());
                }
            }
        }
    }

    /// Many values in one narrow bucket (more than COLLECT_LIMIT in every 12-bit digit until
    /// the last) and many equal values: the ranks found are the sort's.
    #[test]
    fn crowded_and_equal_values() {
        let mut data: Vec<(usize, f64)> = (0..20_000)
            .map(|i| (0, 1.0 + f64::from(i % 5000) * f64::EPSILON))
            .collect();
        data.extend((0..10_000).map(|_| (1, 0.0)));
        data.extend((0..10).map(|i| (1, f64::from(i))));
        let radix = run(2, &data, 0);
        assert_eq!(radix, run(2, &data, usize::MAX));
        for (g, s) in radix.iter().enumerate() {
            let mut v: Vec<f64> = data.iter().filter(|d| d.0 == g).map(|d| d.1).collect();
            v.sort_by(f64::total_cmp);
            for &(r, x) in &s.at_rank {
                assert_eq!(x.to_bits(), v[r as usize].to_bits());
            }
        }
    }

    /// The definition-8 quantile from its two order statistics is statrs' `quantile` (the
    /// same arithmetic): n = 1, 2, 7, 400.
    #[test]
    fn hf8_is_statrs_quantile() {
        for n in [1u64, 2, 7, 400] {
            let v: Vec<f64> = (0..n).map(|i| ((i * 7919) % 1013) as f64 * 0.37).collect();
            let mut sorted = v.clone();
            sorted.sort_by(f64::total_cmp);
            for p in [0.05, 0.5, 0.95] {
                let (a, b) = hf8_ranks(n, p);
                let ours = hf8_value(n, p, sorted[a as usize], sorted[b as usize]);
                let theirs = Data::new(v.clone()).quantile(p);
                assert_eq!(ours.to_bits(), theirs.to_bits(), "n {n} p {p}");
            }
        }
    }
}
