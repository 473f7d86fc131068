#!/usr/bin/env python3
"""Independent count of the HURDAT2 storms passing within given radii of a site.

Cross-check of `stormlife::sampler::site_hazard` (test `luling_counts_1900_2025_match_the_script`),
written without its code: its own reading of the raw text (split on commas, -999/-99 missing),
the same linear-in-time interpolation of latitude, longitude and maximum wind between fixes,
but sampled densely (every 0.01 h = 36 s) instead of refined by golden section, and the spherical
law of cosines instead of the haversine (same sphere, R = 6371 km). A storm is a hurricane at
closest approach when its interpolated maximum wind is >= 64 kt.

    python3 scripts/hurdat2_site_counts.py [FILE] [--lat 29.93] [--lon -90.37] \
        [--first 1900] [--last 2025] [--radii 100 200 250]

FILE is the uncompressed NHC text or the shipped `.zst` (decompressed with the `zstd` CLI);
default data/hurdat2/hurdat2-1851-2025-02272026.txt.zst. Standard library only.
"""
import argparse
import calendar
import math
import pathlib
import subprocess

R_KM = 6371.0
DEFAULT = pathlib.Path(__file__).resolve().parent.parent / "data/hurdat2/hurdat2-1851-2025-02272026.txt.zst"


def read_text(path):
    if str(path).endswith(".zst"):
        return subprocess.run(["zstd", "-dc", str(path)], check=True, capture_output=True).stdout.decode()
    return pathlib.Path(path).read_text()


def storms(text):
    lines = text.split("\n")
    i = 0
    while i < len(lines):
        if not lines[i].strip():
            i += 1
            continue
        head = [f.strip() for f in lines[i].split(",")]
        sid, name, count = head[0], head[1], int(head[2])
        fixes = []
        for line in lines[i + 1 : i + 1 + count]:
            f = [x.strip() for x in line.split(",")]
            t = calendar.timegm((int(f[0][:4]), int(f[0][4:6]), int(f[0][6:]), int(f[1][:2]), int(f[1][2:]), 0))
            lat = float(f[4][:-1]) * (1 if f[4][-1] == "N" else -1)
            lon = float(f[5][:-1]) * (1 if f[5][-1] == "E" else -1)
            wind = int(f[6])
            fixes.append((t, lat, lon, None if wind < 0 else float(wind)))
        yield sid, name, int(sid[4:]), fixes
        i += 1 + count


def distance_km(lat1, lon1, lat2, lon2):
    p1, p2, dl = math.radians(lat1), math.radians(lat2), math.radians(lon2 - lon1)
    c = math.sin(p1) * math.sin(p2) + math.cos(p1) * math.cos(p2) * math.cos(dl)
    return R_KM * math.acos(max(-1.0, min(1.0, c)))


def closest(fixes, lat0, lon0):
    best = (distance_km(lat0, lon0, fixes[0][1], fixes[0][2]), fixes[0][3])
    for (t1, la1, lo1, w1), (t2, la2, lo2, w2) in zip(fixes, fixes[1:]):
        n = max(1, round((t2 - t1) / 36.0))
        for k in range(n + 1):
            s = k / n
            d = distance_km(lat0, lon0, la1 + s * (la2 - la1), lo1 + s * (lo2 - lo1))
            if d < best[0]:
                w = None if w1 is None or w2 is None else w1 + s * (w2 - w1)
                best = (d, w)
    return best


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("file", nargs="?", default=DEFAULT)
    ap.add_argument("--lat", type=float, default=29.93)
    ap.add_argument("--lon", type=float, default=-90.37)
    ap.add_argument("--first", type=int, default=1900)
    ap.add_argument("--last", type=int, default=2025)
    ap.add_argument("--radii", type=float, nargs="+", default=[100.0, 200.0, 250.0])
    a = ap.parse_args()
    radii = sorted(a.radii)
    near = []
    for sid, name, year, fixes in storms(read_text(a.file)):
        if a.first <= year <= a.last:
            d, w = closest(fixes, a.lat, a.lon)
            if d <= radii[-1]:
                near.append((d, w, sid, name))
    years = a.last - a.first + 1
    for r in radii:
        inside = [p for p in near if p[0] <= r]
        hurricanes = [p for p in inside if p[1] is not None and p[1] >= 64.0]
        print(f"within {r:g} km, {a.first}-{a.last}: {len(inside)} storms, {len(hurricanes)} hurricanes "
              f"({len(hurricanes) / years:.4f}/y)")
    edge = sorted(near, key=lambda p: min(abs(p[0] - r) for r in radii))[:5]
    print("nearest to a radius:", ", ".join(f"{s} {n} {d:.2f} km" for d, _, s, n in edge))


if __name__ == "__main__":
    main()
