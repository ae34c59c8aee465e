# %% [markdown]
# # 02 — Capillary laws atlas: every law against the exact solution, and what it costs
#
# wetdem offers one exact law and eight approximations (`wetdem.capillary.laws()`):
#
# * suction-controlled: `young_laplace` (exact axisymmetric Young-Laplace bridge, least
#   grand potential branch), `young_laplace_table` (its interpolated tables, three
#   resolutions), `toroidal` (circular meridian; seed 004's choice);
# * volume-controlled closed forms: `willett` (full fit) and `willett_simple` (Willett et al.
#   2000), `rabinovich` (2005), `soulie` (2006), `richefeu` (2008, seed 002's exponential law).
#
# The atlas draws force-distance curves at constant suction and at constant volume, the
# volume-distance curve at constant suction, and the speed-vs-accuracy chart: each law's
# error against the exact solver over a spread of bridges against its cost per bridge. The
# errors come from `wetdem.capillary.choose_law`'s evidence (sampled now, against
# `evaluate("young_laplace", ...)`); the costs are measured now through `evaluate` and also
# given as the C++ figures recorded in benchmarks/CAPILLARY_RESULTS.md.
#
# **Seeds.** Seed 004 (§2) finds the toroidal approximation "one of the best choices with high
# practicability and decent accuracy". physics-reference Table 1.2 records the closed forms'
# maximum force errors against exact constant-volume bridges (equal spheres, θ = 0 and 20°,
# V* 1e-4–5e-2): willett 4.2 %, willett_simple 28 %, rabinovich 62 %, soulie 13 %,
# richefeu 43 %.
#
# **Check (last cell):** the default table stays within 1e-3 of the exact force over the
# whole sample; the exact solver costs over 1000 times a table evaluation; Willett's full fit
# has the smallest median error of the volume laws; the toroid's median error is below 10 %
# (seed 004's "decent accuracy") although it loses bridges near rupture.

# %%
import os
import tempfile
import time
import warnings
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from wetdem import capillary as cap

FAST = os.environ.get("WETDEM_FAST", "0") == "1"
GAMMA = 0.0728
R = 50e-6  # radius of the curves' equal spheres [m]
U_CURVE = 10.0  # s R / gamma of the constant-suction curves
N_CURVE = 10 if FAST else 40  # points per curve
N_SAMPLE = 40 if FAST else 2000  # bridges in the speed-accuracy sample
THETAS = (0.0, np.radians(40)) if not FAST else (0.0, 0.0)
RATIO = (1.0, 5.0)
FIG = (
    Path(tempfile.gettempdir()) / "02_capillary_laws_atlas.png"
    if FAST
    else Path("figures") / "02_capillary_laws_atlas.png"
)
warnings.simplefilter("ignore", UserWarning)  # laws used outside their fits' ranges: measured
t_start = time.perf_counter()
SUCTION_LAWS = [
    ("young_laplace_table", {"resolution": "coarse"}),
    ("young_laplace_table", {"resolution": "fine"}),
    ("toroidal", {}),
]
VOLUME_LAWS = ["willett", "willett_simple", "rabinovich", "soulie", "richefeu"]

# %% [markdown]
# ## 1. Constant suction: force and volume against the gap
#
# Equal spheres R = 50 µm, s R/γ = 10 (s = 14.6 kPa), θ = 0; gap from 0 to the exact rupture
# distance.

# %%
s = U_CURVE * GAMMA / R
exact0 = cap.evaluate("young_laplace", R, R, 0.0, suction=s)
d_rup = float(exact0["rupture_distance"])
gaps = np.linspace(0, 1.0, N_CURVE) * d_rup * (1 - 1e-6)
ex = cap.evaluate("young_laplace", R, R, gaps, suction=s)
curves_s = {
    f"{law}[{kw['resolution']}]" if kw else law: cap.evaluate(law, R, R, gaps, suction=s, **kw)
    for law, kw in SUCTION_LAWS
}
print(f"exact rupture distance {d_rup / R:.4f} R; contact force {exact0['force'][()]:.4e} N")
for name, c in curves_s.items():
    ok = c["exists"]
    err = np.abs(c["force"][ok] / ex["force"][ok] - 1)
    print(
        f"  {name:28s} max force error on the curve {err.max():.2e}, rupture "
        f"{c['rupture_distance'][0] / d_rup:.4f} x exact"
    )

# %% [markdown]
# ## 2. Constant volume: force against the gap
#
# The volume of the exact bridge at contact above (V* = V/R³ printed below) held fixed as the
# gap opens. The exact constant-volume bridge at each gap is found by bisection in the
# suction on the exact solver. It ends where that bridge leaves the branch the suction
# solver returns (the least grand potential one at constant suction; at constant volume the
# other branch is the physical one further out) or would need s < 0: a limit of this
# reference, not of the laws.

# %%
V = float(exact0["volume"])


def exact_at_volume(gap, v, n_iter=45):
    lo = np.full(gap.shape, np.log(1e-3 * GAMMA / R))
    hi = np.full(gap.shape, np.log(1e5 * GAMMA / R))
    ok = np.zeros(gap.shape, bool)
    for _ in range(n_iter):
        mid = 0.5 * (lo + hi)
        e = cap.evaluate("young_laplace", R, R, gap, suction=np.exp(mid))
        wet = e["exists"] & (e["volume"] >= v)
        ok |= wet
        lo, hi = np.where(wet, mid, lo), np.where(wet, hi, mid)
    e = cap.evaluate("young_laplace", R, R, gap, suction=np.exp(lo))
    # at larger gaps the constant-volume bridge lies on the branch the suction solver does
    # not return (it returns the least grand potential one): there the volume found misses
    # the target, and the point is left out
    match = np.abs(e["volume"] / v - 1) < 1e-3
    return np.where(ok & e["exists"] & match, e["force"], np.nan)


d_lian = (V ** (1 / 3)) * 1.0  # Lian's rupture distance at theta = 0
gaps_v = np.linspace(0, 1.0, N_CURVE) * d_lian
f_exact_v = exact_at_volume(gaps_v, V)
curves_v = {law: cap.evaluate(law, R, R, gaps_v, volume=V) for law in VOLUME_LAWS}
print(f"V* = {V / R**3:.3e}; Lian's rupture distance {d_lian / R:.3f} R")
d_end = gaps_v[np.isfinite(f_exact_v)].max()
print(f"exact constant-volume reference up to D = {d_end / R:.3f} R")
for law, c in curves_v.items():
    ok = np.isfinite(f_exact_v) & c["exists"]
    err = np.abs(c["force"][ok] / f_exact_v[ok] - 1)
    half = ok & (gaps_v <= 0.5 * d_end)
    err_half = np.abs(c["force"][half] / f_exact_v[half] - 1)
    print(
        f"  {law:15s} max force error {err.max():.2e} (D <= {d_end / R:.3f} R), "
        f"{err_half.max():.2e} (first half)"
    )

# %% [markdown]
# ## 3. Speed against accuracy
#
# The sample is the benchmark's: radius ratio 1–5, s (R1+R2)/(2γ) spread log-uniformly over
# 1–1000 (suction laws), θ = 0 and 40° (fast mode: 0), gap uniform in 0–0.99 of the exact
# rupture distance; volume laws over V/R³ = 1e-4–1e-2 with gaps up to 0.9 of Lian's rupture
# distance, at the exact bridge of that volume. 2000 draws (full mode, the benchmark's
# sample size) put the median and p95 errors to a few per cent of their values; the maximum
# is a sample statistic (it grows slowly with the sample). Cost: `evaluate` timed now (best
# of 3, includes ~60 ns of Python and allocation per bridge) and the recorded C++ `eval()`
# figure (benchmarks/CAPILLARY_RESULTS.md), one thread.

# %%
common = dict(radius=R, radius_ratio=RATIO, contact_angle=THETAS, n_samples=N_SAMPLE, seed=2)
s_lo, s_hi = 1.0 * GAMMA / R, 1000.0 * GAMMA / R  # u* ~ 1-1000 for the smaller sphere
ev_s = cap.choose_law(10.0, suction=(s_lo, s_hi), speed="measure", **common)
ev_v = cap.choose_law(
    10.0,
    volume=(1e-4 * R**3, 1e-2 * R**3),
    control="volume",
    gap=(0, 0.9),
    speed="measure",
    **common,
)
rows = ev_s.candidates + ev_v.candidates
print(
    f"{len(ev_s.samples['gap'])} suction-controlled and {len(ev_v.samples['gap'])} "
    f"volume-controlled sample bridges ({ev_v.n_dropped} volume draws dropped: s < 0 needed)"
)
print("| law | evaluate ns (now) | C++ ns (recorded) | median err | p95 | max | lost |")
for c in rows:
    key = (c["law"], c["options"].get("resolution"))
    print(
        f"| {c['name']} | {c['ns']:.4g} | {cap.BENCHMARK_NS[key]:.4g} | "
        f"{c['median_error']:.2e} | {c['p95_error']:.2e} | {c['max_error']:.2e} | "
        f"{c['lost']:.3f} |"
    )

# %%
fig, ax = plt.subplots(1, 3, figsize=(13, 3.6))
ax[0].plot(gaps / R, ex["force"] * 1e6, "k", lw=2, label="exact")
for (name, c), st in zip(curves_s.items(), ("C0--", "C1:", "C2-.")):
    ax[0].plot(gaps / R, np.where(c["exists"], c["force"], np.nan) * 1e6, st, label=name)
ax[0].set_xlabel("gap D / R")
ax[0].set_ylabel("force [µN]")
ax[0].set_title(f"constant suction, s R/γ = {U_CURVE:g}", fontsize=9)
ax0b = ax[0].twinx()
ax0b.plot(gaps / R, ex["volume"] / R**3, "k", lw=0.8, alpha=0.5)
ax0b.plot(gaps / R, curves_s["toroidal"]["volume"] / R**3, "C2", lw=0.8, alpha=0.5)
ax0b.set_ylabel("V / R³ (thin)")
ax[0].legend(fontsize=7)
ax[1].plot(gaps_v / R, f_exact_v * 1e6, "k", lw=2, label="exact")
for law, c in curves_v.items():
    ax[1].plot(gaps_v / R, np.where(c["exists"], c["force"], np.nan) * 1e6, label=law)
ax[1].set_xlabel("gap D / R")
ax[1].set_ylabel("force [µN]")
ax[1].set_title(f"constant volume, V/R³ = {V / R**3:.2e}", fontsize=9)
ax[1].legend(fontsize=7)
for c in rows:
    if c["law"] == "young_laplace":
        continue
    mk = "s" if c in ev_s.candidates else "o"
    ax[2].loglog(c["ns"], max(c["median_error"], 1e-8), mk, color="C0")
    ax[2].loglog(c["ns"], max(c["p95_error"], 1e-8), mk, color="C3", mfc="none")
    ax[2].annotate(
        c["name"].replace("young_laplace_table", "table"),
        (c["ns"], c["median_error"]),
        fontsize=6,
        xytext=(3, 3),
        textcoords="offset points",
    )
ax[2].axvline([c["ns"] for c in rows if c["law"] == "young_laplace"][0], color="k", lw=0.8)
ax[2].text([c["ns"] for c in rows if c["law"] == "young_laplace"][0], 1e-6, " exact", fontsize=7)
ax[2].set_xlabel("ns per bridge (evaluate, measured now)")
ax[2].set_ylabel("relative force error")
ax[2].set_title("median (filled), p95 (open); squares: suction laws", fontsize=8)
fig.tight_layout()
FIG.parent.mkdir(parents=True, exist_ok=True)
fig.savefig(FIG, dpi=80)
print(f"saved {FIG}; total run time {time.perf_counter() - t_start:.0f} s")

# %% [markdown]
# ## Check
#
# Fast mode uses the same bounds on a smaller sample (40 draws, θ = 0).

# %%
by = {c["name"]: c for c in rows}
assert by["young_laplace_table[default]"]["max_error"] < 1e-3, by["young_laplace_table[default]"]
assert by["young_laplace"]["ns"] > 1000 * by["young_laplace_table[default]"]["ns"]
vol = [c for c in rows if c["law"] in VOLUME_LAWS]
assert min(vol, key=lambda c: c["median_error"])["law"] == "willett", vol
assert by["toroidal"]["median_error"] < 0.10 and by["toroidal"]["lost"] > 0, by["toroidal"]
