#!/usr/bin/env bash
# Issue #20: the default study at least 2.5x faster than the engine at commit c866a39, on the
# same machine in the same session. Builds today's engine and c866a39's (in a git worktree with
# its own target dir), runs both cold (each with its own, empty library cache) on the frozen
# study studies/bench/luling-v0.1.toml, and prints wall time, peak RSS, the ratio and both
# engines' P_f at the horizon with their standard errors.
#   scripts/bench_vs_c866a39.sh [REALISATIONS] [THREADS]
# REALISATIONS defaults to 1000 (about 10 min per engine on 2 cores), THREADS to all cores.
# BENCH_JOBS (default 1) sets cargo's -j; BENCH_DIR (default $CARGO_TARGET_DIR/bench-c866a39 or
# target/bench-c866a39) holds the old engine's worktree and target dir, kept for the next run;
# BENCH_BUILD=0 runs the binaries already built there without calling cargo.
# The two runs are taken one after the other (old first), so a machine whose load changes
# between them biases the ratio: run it on a quiet machine and look at both times.
set -euo pipefail
cd "$(dirname "$0")/.."
repo=$PWD
n=${1:-1000}
threads=${2:-$(nproc)}
jobs=${BENCH_JOBS:-1}
old=c866a39
study=studies/bench/luling-v0.1.toml
# Today's engine reads it through luling-v0.1-today.toml (no [wind] deck_points, issue #13).
study_today=studies/bench/luling-v0.1-today.toml
target=${CARGO_TARGET_DIR:-$repo/target}
base=${BENCH_DIR:-$target/bench-$old}
mkdir -p "$base"

new_bin=$target/release/stormlife
old_bin=$base/target/release/stormlife
if [ "${BENCH_BUILD:-1}" != 0 ]; then
  cargo build --release --quiet -j "$jobs"
  if [ ! -d "$base/src" ]; then
    git worktree add --detach "$base/src" "$old" >/dev/null
  fi
  (cd "$base/src" && CARGO_TARGET_DIR="$base/target" cargo build --release --quiet -j "$jobs")
fi

out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
run() { # label binary description study
  local label=$1 bin=$2 study=$4
  /usr/bin/time -f "%e %M" -o "$out/$label.time" \
    "$bin" run "$repo/$study" --realisations "$n" --threads "$threads" \
    --library-cache "$out/$label-cache" --out "$out/$label" >"$out/$label.txt" 2>"$out/$label.err" || {
    cat "$out/$label.err" >&2
    exit 1
  }
  read -r wall rss <"$out/$label.time"
  echo "$label ($3): realisations=$n threads=$threads wall_s=$wall max_rss_mb=$((rss / 1024))"
  grep -E "mean damage at|P_f\(.*\) (conditional|indicator)" "$out/$label.txt" | sed 's/^/    /'
}
echo "study $study, cold library cache, $(nproc) cores, load $(cut -d' ' -f1-3 /proc/loadavg)"
run old "$old_bin" "commit $old" "$study"
run new "$new_bin" "commit $(git rev-parse --short HEAD)$(git diff --quiet HEAD -- src || echo '+changes')" "$study_today"
read -r t_old _ <"$out/old.time"
read -r t_new _ <"$out/new.time"
awk -v a="$t_old" -v b="$t_new" 'BEGIN { printf "ratio (c866a39 / today): %.2f\n", a / b }'
