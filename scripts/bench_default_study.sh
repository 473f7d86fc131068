#!/usr/bin/env bash
# Whole-run benchmark of issue #6's targets on the default study (studies/luling.toml):
# 1,000 realisations in under 15 min on 2 cores with a cold library cache, memory independent
# of the number of realisations, and a 1 → 2 thread speed-up of at least 1.8.
#   scripts/bench_default_study.sh [REALISATIONS] [SPEEDUP_REALISATIONS]
# Prints wall time and peak RSS of the cold run (library included) and of two runs that read
# the library from the cache (1 and 2 threads), whose files must be byte-identical.
set -euo pipefail
cd "$(dirname "$0")/.."
n=${1:-1000}
m=${2:-32}
cargo build --release --quiet
out=$(mktemp -d)
/usr/bin/time -f "cold: realisations=$n threads=2 wall_s=%e max_rss_kb=%M" \
  target/release/stormlife run studies/luling.toml --realisations "$n" --quiet \
  --library-cache "$out/cache" --out "$out/cold"
for t in 1 2; do
  /usr/bin/time -f "cached: realisations=$m threads=$t wall_s=%e max_rss_kb=%M" \
    target/release/stormlife run studies/luling.toml --realisations "$m" --threads "$t" \
    --quiet --library-cache "$out/cache" --out "$out/t$t"
done
for f in realisations annual events reliability conditions; do
  cmp "$out/t1/$f.parquet" "$out/t2/$f.parquet"
done
echo "1 and 2 threads: byte-identical files"
rm -rf "$out"
