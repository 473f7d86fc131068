#!/usr/bin/env python3
"""stormlife against OpenTURNS crude Monte Carlo on the measured-spectrum limit state (issue #20).

    scripts/compare_openturns.py [--realisations 100000] [--study studies/measured-spectrum.toml]
                                 [--bin PATH] [--threads 2]

The limit state of METHOD.md §10, g(t) = Δ − D(t), written out again here from the study file
for OpenTURNS (not taken from the engine):

* D(t) = Σ_{y ≤ t} n_y · d(e · a_y) / ε_A, the Miner damage of the passages n_y of year y;
* d(k) = k³ Σ_c share_c Σ_b n_cb S_cb³ / A: one passage of the class mix on the detail's AASHTO
  curve with slope 3 continued below the CAFT (LRFD Art. 6.6.1.2.5, METHOD.md §8; the script
  refuses another curve). The histograms are read from their CSV files; the stress-history class
  is rainflow-counted by `stormlife rainflow` with the study's gate (the counting is checked
  against the `rainflow` package in scripts/crosscheck_rainflow.py);
* n_y = days · p · min(ADTT₀ (1 + α)^(y − ½), cap) (METHOD.md §7, midpoint of the year);
* a_y = s(C(y − ½))/s(C(t_m)): the bending stress per unit moment |z_d − z̄|/I of the corroding
  plates (every exposed face losing C) at mid-year over that at the gauging year t_m (METHOD.md
  §9), C(t) = A tᴮ (Kayser & Nowak 1989, weathering steel, marine: A 40.2 µm COV 0.22, B 0.557
  COV 0.10, ρ = −0.45, lognormal, the Nataf correlation of Liu & Der Kiureghian 1986);
* Δ, e lognormal (Wirsching 1984); ln ε_A ~ N(k s ln 10, (s ln 10)²) (design curve k = 2
  standard deviations s of log₁₀ N below the median); ADTT₀ lognormal.

OpenTURNS draws the six inputs (a JointDistribution with a Normal copula on (A, B)) and
evaluates g(1..100) as one vectorised PythonFunction; P_f(t) is the fraction with g(t) ≤ 0, its
standard error √(P(1 − P)/N). stormlife runs the study with the same N (`--annual none`). The
script prints both engines' CPU time (user + system; OpenTURNS: this process, stormlife: the
child) and P_f(100 y) with its s.e., and fails (exit 1) unless OpenTURNS' P_f at 50 and 100
years lies within 3 combined standard errors of each stormlife estimator (the two samples are
independent: a 3-s.e. band is passed by chance with probability 0.997 per comparison), and the
mean damage at 100 years too.

Needs `openturns`, `numpy` and `pyarrow` (not in scripts/requirements.txt, so not in CI:
`python3 -m venv /tmp/venv-ot && /tmp/venv-ot/bin/pip install openturns numpy pyarrow`).
"""
import argparse
import csv
import math
import os
import resource
import subprocess
import sys
import tempfile
import time
import tomllib

import numpy as np
import openturns as ot
import pyarrow.parquet as pq

here = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
ap.add_argument("--realisations", type=int, default=100_000)
ap.add_argument("--study", default=os.path.join(here, "studies", "measured-spectrum.toml"))
target = os.environ.get("CARGO_TARGET_DIR", os.path.join(here, "target"))
ap.add_argument("--bin", default=os.path.join(target, "release", "stormlife"))
ap.add_argument("--threads", type=int, default=2)
ap.add_argument("--seed", type=int, default=2026)
args = ap.parse_args()

study_dir = os.path.dirname(os.path.abspath(args.study))
with open(args.study, "rb") as f:
    study = tomllib.load(f)

# AASHTO LRFD Table 6.6.1.2.5-1 (METHOD.md §8): A in MPa³ for the categories used here.
AASHTO_A = {"C": 14.4e11, "C'": 14.4e11, "D": 7.21e11, "E": 3.61e11}
curve = study["detail"]["curve"]
if not curve.startswith("aashto:") or "/" in curve or study["detail"].get("tail", "continue") != "continue":
    sys.exit(f"{curve}: this script writes the limit state for an AASHTO curve with slope 3 continued")
A_SN = AASHTO_A[curve.split(":")[1]]


def lognormal(mean, cov):
    """(λ, ζ) of a lognormal with this mean and COV."""
    zeta = math.sqrt(math.log1p(cov * cov))
    return math.log(mean) - 0.5 * zeta * zeta, zeta


def ln_dist(spec):
    assert spec["distribution"] == "lognormal", spec
    lam, zeta = lognormal(spec["mean"], spec["cov"])
    return ot.LogNormal(lam, zeta, 0.0)


def read_csv(path):
    """Columns of a CSV file with a header line (lines starting with # skipped)."""
    with open(path) as f:
        rows = list(csv.reader(line for line in f if not line.startswith("#")))
    return {name: np.array([float(r[i]) for r in rows[1:]]) for i, name in enumerate(rows[0])}


# One passage of the mix: Σ_c share_c Σ_b n_b S_b³.
def sum_s3(cls):
    if "histogram" in cls:
        data = read_csv(os.path.join(study_dir, cls["histogram"]["file"]))
        return float(np.sum(data["cycles_per_passage"] * data["range_mpa"] ** 3))
    h = cls["history"]
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "cycles.csv")
        cmd = [args.bin, "rainflow", os.path.join(study_dir, h["file"]), "--column", h["column"], "--out", out, "--quiet"]
        if "gate_mpa" in h:
            cmd += ["--gate-mpa", str(h["gate_mpa"])]
        subprocess.run(cmd, check=True)
        c = read_csv(out)
    return float(np.sum(c["count"] * c["range_mpa"] ** 3))


d1 = sum(c["share"] * sum_s3(c) for c in study["spectrum"]["class"]) / A_SN
measured_y = study["spectrum"]["measured_in_year"]

# Traffic (METHOD.md §7).
tr = study["traffic"]
lane_p = {1: 1.0, 2: 0.85}.get(tr.get("lanes", 1), 0.80)
days = tr.get("days_per_year", 365.0)
growth = tr["growth_rate_per_y"]
assert tr.get("growth", "compound") == "compound"
cap = tr.get("adtt_cap_per_day", math.inf)
years = study["study"]["service_life_y"]
mid = np.arange(1, years + 1) - 0.5

# Corrosion: C(t) = A t^B (coating life 0), section of plates (METHOD.md §9).
co = study["corrosion"]
assert (co["steel"], co["environment"], co.get("coating_life_y", 0.0)) == ("weathering", "marine", 0.0)
assert co.get("fatigue_strength", "curve") == "curve" and co["section"]["response"] == "bending"
A_MEAN, A_COV, B_MEAN, B_COV, RHO = 40.2, 0.22, 0.557, 0.10, -0.45  # Kayser & Nowak 1989, Table 1
plates = co["section"]["plate"]
z_d = co["section"]["detail_z_mm"] * 1e-3


def stress_per_moment(loss_m):
    """|z_d − z̄|/I after a loss `loss_m` (array) per exposed face (parallel-axis theorem)."""
    area, first, parts = 0.0, 0.0, []
    for p in plates:
        faces = {"both": 2.0, "none": 0.0}.get(p["exposure"], 1.0)
        t0 = p["thickness_mm"] * 1e-3
        w = p["width_mm"] * 1e-3
        t = np.maximum(t0 - faces * loss_m, 0.0)
        lost = t0 - t
        z = p["centroid_z_mm"] * 1e-3 + {"top": -0.5, "bottom": 0.5}.get(p["exposure"], 0.0) * lost
        if p["orientation"] == "horizontal":
            a, own = w * t, w * t**3 / 12.0
        else:
            a, own = w * t, t * w**3 / 12.0
        area, first = area + a, first + a * z
        parts.append((a, z, own))
    zbar = first / area
    inertia = sum(own + a * (z - zbar) ** 2 for a, z, own in parts)
    return np.abs(z_d - zbar) / inertia


res = study["resistance"]
s = study["resistance"]["sn_log10_sd"] * math.log(10.0)
sn_factor = ot.LogNormal(res["sn_design_offset_sd"] * s, s, 0.0)
lam_a, zeta_a = lognormal(A_MEAN, A_COV)
lam_b, zeta_b = lognormal(B_MEAN, B_COV)
r_ln = math.log1p(RHO * A_COV * B_COV) / (zeta_a * zeta_b)  # Liu & Der Kiureghian 1986
marginals = [
    ln_dist(res["miner_sum"]),
    ln_dist(res["stress_model_error"]),
    sn_factor,
    ln_dist(tr["adtt_per_day"]),
    ot.LogNormal(lam_a, zeta_a, 0.0),
    ot.LogNormal(lam_b, zeta_b, 0.0),
]
R = ot.CorrelationMatrix(6)
R[4, 5] = r_ln
inputs = ot.JointDistribution(marginals, ot.NormalCopula(R))


def g_sample(x):
    x = np.asarray(x)
    delta, e, eps, adtt, a_um, b = (x[:, i : i + 1] for i in range(6))
    passages = days * lane_p * np.minimum(adtt * (1.0 + growth) ** mid, cap)
    depth = a_um * mid**b * 1e-6
    amp = stress_per_moment(depth) / stress_per_moment(a_um * measured_y**b * 1e-6)
    damage = e**3 * d1 * np.cumsum(passages * amp**3, axis=1) / eps
    return delta - damage


g = ot.PythonFunction(6, years, func_sample=g_sample)
n = args.realisations

# OpenTURNS: crude Monte Carlo for every year from one sample.
ot.RandomGenerator.SetSeed(args.seed)
cpu0 = time.process_time()
x = inputs.getSample(n)
gv = np.asarray(g(x))
fail = gv <= 0.0
pf_ot = fail.mean(axis=0)
se_ot = np.sqrt(pf_ot * (1.0 - pf_ot) / n)
d100 = np.asarray(x)[:, 0] - gv[:, -1]
cpu_ot = time.process_time() - cpu0

# stormlife: the study with the same number of realisations.
with tempfile.TemporaryDirectory() as tmp:
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    subprocess.run(
        [args.bin, "run", args.study, "--realisations", str(n), "--threads", str(args.threads),
         "--annual", "none", "--quiet", "--out", tmp],
        check=True,
    )
    wall_sl = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu_sl = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    rel = pq.read_table(os.path.join(tmp, "reliability.parquet")).to_pydict()
    real = pq.read_table(os.path.join(tmp, "realisations.parquet"), columns=["damage_at_horizon"])
    dam = np.asarray(real["damage_at_horizon"])

sl = {}
for est, year, pf, se in zip(rel["estimator"], rel["year"], rel["pf"], rel["pf_se"]):
    sl[(est, year)] = (pf, se)

print(f"limit state g(t) = Δ − D(t), {years} years, {n} realisations each "
      f"(one passage of the mix at year {measured_y}: d(1) = {d1:.4e})")
print(f"  OpenTURNS {ot.__version__} crude MC, all years: {cpu_ot:.2f} s CPU")
print(f"  stormlife run (--annual none, {args.threads} threads): {cpu_sl:.2f} s CPU, {wall_sl:.2f} s wall "
      f"(both estimators, the tail-rule table, fatigue lives to {study['study'].get('life_horizon_y', years)} y, the files)")
ok = True
for year in (50, years):
    p, se = pf_ot[year - 1], se_ot[year - 1]
    print(f"  P_f({year} y) OpenTURNS            {p:.4e} ± {se:.1e}")
    for est in ("indicator", "conditional"):
        q, qse = sl[(est, year)]
        z = (p - q) / math.hypot(se, qse)
        ok &= abs(z) <= 3.0
        print(f"  P_f({year} y) stormlife {est:<11} {q:.4e} ± {qse:.1e}   (difference {z:+.2f} combined s.e.)")
m_ot, m_sl = d100.mean(), dam.mean()
se_m = math.hypot(d100.std(ddof=1) / math.sqrt(n), dam.std(ddof=1) / math.sqrt(n))
z = (m_ot - m_sl) / se_m
ok &= abs(z) <= 3.0
print(f"  mean D({years} y): OpenTURNS {m_ot:.4e}, stormlife {m_sl:.4e} (difference {z:+.2f} combined s.e.)")
print("agree within 3 combined standard errors" if ok else "DISAGREE beyond 3 combined standard errors")
sys.exit(0 if ok else 1)
