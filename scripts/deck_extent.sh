#!/bin/bash
# Panel-extent convergence of studies/luling.toml's deck panel (issue #18; the table of
# docs/METHOD.md section 3a): for each BAYS,WIDTH_M given, `stormlife influence` under
# /usr/bin/time -v (wall time, peak RSS) and `stormlife check` (each local detail's peak |I| and
# edge ratios, the HS20 hand check's range_max) of the panel BAYS floor-beam bays long and
# WIDTH_M wide (a whole number of 0.6 m rib spacings). The default grid's spacing (45.45 mm
# along, 74.35 mm across) is kept and aligned on the details, which stand mid-panel and 0.3 m
# left of its centre line (rib n/2 - 1 of n) in every panel, so that only the extent changes.
#
#   scripts/deck_extent.sh OUT_DIR 3,3.6 5,3.6 7,3.6 3,4.8 5,4.8 3,6.0 3,7.2 3,8.4
#
# Run from the repository root; BIN overrides the binary (default target/release/stormlife).
set -euo pipefail
bin=${BIN:-target/release/stormlife}
out=${1:?give an output folder}
shift
mkdir -p "$out"
for cfg in "$@"; do
  IFS=, read -r bays width <<< "$cfg"
  read -r xc xlo xhi yc ylo yhi rib xm ym <<< "$(python3 - "$bays" "$width" <<'PY'
import math, sys
bays, W = int(sys.argv[1]), float(sys.argv[2])
L = 4.0 * bays
hx, hy = (12.0 - 0.366) / 256, (3.6 - 0.626) / 40   # the default 257 x 41 grid's spacing
K = math.floor((L / 2 - 0.183) / hx + 1e-9)          # centred on the mid-panel details
d = (W - 3.6) / 2                                    # the details' shift across
m = math.floor(d / hy + 1e-9)
start = 0.313 + d - m * hy
n = math.floor((W - 0.313 - start) / hy + 1e-9) + 1
print(2 * K + 1, L / 2 - K * hx, L / 2 + K * hx, n, start, start + (n - 1) * hy,
      round(W / 0.6) // 2 - 1, L / 2, W / 2)
PY
)"
  d=bridge.orthotropic_deck
  sets=(--set "$d.floor_beam.bays=$bays" --set "$d.width_m=$width"
        --set "$d.grid.x_count=$xc" --set "$d.grid.x_m=[$xlo,$xhi]"
        --set "$d.grid.y_count=$yc" --set "$d.grid.y_m=[$ylo,$yhi]"
        --set "$d.detail.0.rib=$rib" --set "$d.detail.0.x_m=$xm"
        --set "$d.detail.1.x_m=$xm" --set "$d.detail.1.y_m=$ym")
  tag="b${bays}_w${width}"
  /usr/bin/time -v "$bin" "${sets[@]}" influence studies/luling.toml > "$out/$tag.influence" 2> "$out/$tag.time"
  "$bin" "${sets[@]}" check studies/luling.toml > "$out/$tag.check" 2>&1
  echo "$tag: $(grep -h '^deck panel' "$out/$tag.influence")"
  grep -h 'Elapsed\|Maximum resident' "$out/$tag.time" | sed 's/^\s*/  /'
  grep -h 'local      \|^  rib_to_deck_wheel_path ' "$out/$tag.check" | sed 's/, \(local only\|plus the\).*//'
done
