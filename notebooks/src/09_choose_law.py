# %% [markdown]
# # 09 — Model no more than a scene needs
#
# `wetdem.capillary.choose_law(tolerance, ...)` takes a tolerance and the ranges a scene
# will see (suction or bridge volume, grain radius, radius ratio, contact angle, gap range,
# control mode) and returns the cheapest law whose **measured** maximum relative force error
# against the exact Young-Laplace solution stays within the tolerance, with the evidence: for
# every candidate its maximum, p95 and median errors, the fraction of bridges it loses
# before the exact rupture, its cost per bridge, and the sample points. Errors are measured
# at call time on a seeded sample (corners of the range box plus random points); costs are
# the C++ `eval()` figures recorded in benchmarks/CAPILLARY_RESULTS.md (`speed="benchmark"`,
# the default: what a scene's interaction loop pays) or timed now (`speed="measure"`).
#
# Then the macroscopic question: does the cheaper law give the same capillary stress (and so,
# by seed 002 eq. 1, the same cohesion c = −p_cap tan φ for an isotropic capillary stress)
# within the tolerance — and what do over- and under-modelling cost?
#
# **Check (last cell):** on the same DEM state, the law chosen at tolerance τ gives p_cap
# within τ of the exact law's, under suction control (τ = 1e-2) and under volume control
# (τ = 0.1); the toroid (seed 004's law, never chosen here) is further off than the chosen
# table.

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

import wetdem as wd
from wetdem import capillary as cap

FAST = os.environ.get("WETDEM_FAST", "0") == "1"
N = 100 if FAST else 500  # spheres of the DEM scene
R_MIN, R_MAX = 40e-6, 60e-6  # radii [m] (notebook 01's silt)
GAMMA = 0.0728
SUCTION = 20 * GAMMA / (0.5 * (R_MIN + R_MAX))  # s R / gamma = 20 (29 kPa)
WATER_CONTENT = 0.002  # volume control [-]
CONFINING = 5e3  # [Pa]
TOL_SUCTION, TOL_VOLUME = 1e-2, 0.1
N_SAMPLES = 40 if FAST else 300  # choose_law sample size
SHEAR = not FAST  # triaxial comparison (full mode only)
SHEAR_STRAIN = 0.06
FIG = (
    Path(tempfile.gettempdir()) / "09_choose_law.png"
    if FAST
    else Path("figures") / "09_choose_law.png"
)
warnings.simplefilter("ignore", UserWarning)
t_start = time.perf_counter()

# %% [markdown]
# ## 1. What each scene needs
#
# A sweep of tolerances for three scenes: (a) notebook 01's silt at one suction (radius ratio
# 1–1.5, θ = 0, gaps up to 0.99 of rupture); (b) seed 003's hydraulic paths (suction 1–1000
# kPa, radii 10–30 µm, ratio 1–3, θ 0–30°; fast mode θ = 0: one table per angle); (c) volume
# control, V/R³ = 1e-4–1e-2. Sample size N_SAMPLES per call: 300 (full) puts each
# candidate's p95 error to a few per cent; its maximum is a sample statistic — a check on
# fresh points in tests/test_choose_law.py finds it within 2x.

# %%
scenes = {
    "silt, s = 29 kPa": dict(
        suction=(SUCTION, SUCTION), radius=(R_MIN, R_MAX), radius_ratio=(1, 1.5)
    ),
    "seed 003 paths": dict(
        suction=(1e3, 1e6),
        radius=(10e-6, 30e-6),
        radius_ratio=(1, 3),
        contact_angle=(0, 0) if FAST else (0, np.radians(30)),
    ),
    "volume control": dict(
        volume=(1e-4 * R_MIN**3, 1e-2 * R_MIN**3),
        radius=(R_MIN, R_MAX),
        radius_ratio=(1, 1.5),
        control="volume",
        gap=(0, 0.9),
    ),
}
tolerances = [0.3, 0.1, 3e-2, 1e-2, 1e-3, 1e-4, 1e-5] if not FAST else [0.3, 1e-2, 1e-4]
choices = {}
for name, kw in scenes.items():
    row = []
    for tol in tolerances:
        try:
            c = cap.choose_law(tol, n_samples=N_SAMPLES, **kw)
            label = f"{c.law}[{c.options['resolution']}]" if c.options else c.law
            row.append((tol, label, c.max_error, c.cost_ns))
        except cap.NoLawWithinTolerance as e:
            row.append((tol, "none", np.nan, np.nan))
            c = e.evidence
        choices[(name, tol)] = c
    print(name)
    for tol, law, err, ns in row:
        print(f"  tolerance {tol:7.0e}: {law:28s} max error {err:.2e}, {ns:.4g} ns/bridge")
print()
print("evidence, seed 003 paths at tolerance 1e-2:")
print(choices[("seed 003 paths", 1e-2)].table())

# %% [markdown]
# ## 2. The macroscopic cost: one DEM state, every law
#
# A packing of N spheres is compacted to σ3 and wetted (wetting path: bridges at contacts
# only). Its geometry is saved once; each law then evaluates the bridges **of the same
# geometry** (one pass, no time step), so the capillary stresses differ only by the laws.
# Suction control: exact solver (the reference), the tables, the toroid. Volume control
# (the same liquid shared equally among the contacts, w = 0.2 %): every closed form, and the
# exact force at each bridge's volume (bisection in the suction, exact solver at the end).

# %%
grains = wd.Material.linear(young=50e6, stiffness_ratio=0.5, friction_angle=np.radians(30))
psd = wd.psd.uniform_by_mass(2 * R_MIN, 2 * R_MAX)
scene, report = wd.packing.periodic(N, psd, grains, stress=CONFINING, seed=9)
tmp = Path(tempfile.mkdtemp())
scene.save(tmp / "dry.npz")


def p_cap(law, **water):
    sc = wd.Scene.load(tmp / "dry.npz")
    t0 = time.perf_counter()
    sc.wet(wd.Water(law, **water))  # evaluates every bridge once
    dt = time.perf_counter() - t0
    inter = sc.interactions()
    return np.trace(sc.stress("capillary")) / 3, dt, sc, inter


suction_laws = {
    "young_laplace": {},
    "young_laplace_table[fine]": {"resolution": "fine"},
    "young_laplace_table[default]": {"resolution": "default"},
    "young_laplace_table[coarse]": {"resolution": "coarse"},
    "toroidal": {},
}
res_s = {}
for name, kw in suction_laws.items():
    p, dt, sc, inter = p_cap(name.split("[")[0], suction=SUCTION, **kw)
    res_s[name] = p
    n_br = int(np.count_nonzero(inter["bridge"]))
    print(f"{name:30s} p_cap = {p:10.3f} Pa  ({n_br} bridges, first evaluation {dt:.2f} s)")
ref_s = res_s["young_laplace"]
dev_s = {k: abs(v / ref_s - 1) for k, v in res_s.items()}

# the scene's own ranges, for choose_law: its bridges' radii, radius ratios and gaps
br = inter["bridge"]
r = sc.radii
r1 = np.minimum(r[inter["i"][br]], r[inter["j"][br]])
r2 = np.maximum(r[inter["i"][br]], r[inter["j"][br]])
scene_ranges = dict(radius=(r1.min(), r1.max()), radius_ratio=(1.0, float((r2 / r1).max())))
pick_s = cap.choose_law(
    TOL_SUCTION, suction=(SUCTION, SUCTION), gap=(0, 0.05), n_samples=N_SAMPLES, **scene_ranges
)
name_s = f"{pick_s.law}[{pick_s.options['resolution']}]" if pick_s.options else pick_s.law
print(
    f"choose_law at {TOL_SUCTION:g} for this scene: {name_s}; its p_cap deviates by "
    f"{dev_s[name_s]:.2e} from the exact law's; the toroid's by {dev_s['toroidal']:.2e}"
)

# %%
vol_laws = ["willett", "willett_simple", "rabinovich", "soulie", "richefeu"]
res_v = {}
for law in vol_laws:
    p, dt, sc_v, inter_v = p_cap(law, water_content=WATER_CONTENT)
    res_v[law] = p
bv = inter_v["bridge"]
rv = sc_v.radii
vi, vj = rv[inter_v["i"][bv]], rv[inter_v["j"][bv]]
gv = np.maximum(inter_v["gap"][bv], 0.0)
vol = inter_v["bridge_volume"][bv]
length = np.linalg.norm(inter_v["branch"][bv], axis=1)


def exact_force_at_volume(r1, r2, gap, v):
    half = 0.5 * (r1 + r2) / GAMMA
    lo, hi = np.log(1e-2 / half), np.log(1e4 / half)
    for _ in range(48):  # bisection on the default table, then the exact solver there
        mid = 0.5 * (lo + hi)
        e = cap.evaluate("young_laplace_table", r1, r2, gap, suction=np.exp(mid))
        wet = e["exists"] & (e["volume"] >= v)
        lo, hi = np.where(wet, mid, lo), np.where(wet, hi, mid)
    return cap.evaluate("young_laplace", r1, r2, gap, suction=np.exp(lo))


ex_v = exact_force_at_volume(vi, vj, gv, vol)
# p_cap of the exact forces on the same bridges: the DEM's sum F |l| / (3V), with the sign of
# the scene's stress (tension negative)
p_exact_v = -np.sum(ex_v["force"] * length) / (3 * sc_v.volume)
vol_err = abs(ex_v["volume"] / vol - 1).max()
dev_v = {k: abs(v / p_exact_v - 1) for k, v in res_v.items()}
v_rng = (vol.min(), vol.max())
pick_v = cap.choose_law(
    TOL_VOLUME,
    volume=v_rng,
    control="volume",
    gap=(0, 0.05),
    n_samples=N_SAMPLES,
    **{**scene_ranges, "radius": (min(vi.min(), vj.min()), max(vi.max(), vj.max()))},
)
print(
    f"volume control: {int(bv.sum())} bridges of V/R^3 = {v_rng[0] / R_MIN**3:.2e}"
    f"-{v_rng[1] / R_MIN**3:.2e}; exact reference p_cap = {p_exact_v:.2f} Pa (volumes "
    f"matched to {vol_err:.1e})"
)
for law in vol_laws:
    print(f"  {law:15s} p_cap = {res_v[law]:9.3f} Pa, deviation from exact {dev_v[law]:.2e}")
print(
    f"choose_law at {TOL_VOLUME:g}: {pick_v.law} (measured max error {pick_v.max_error:.2e});"
    f" its p_cap deviates by {dev_v[pick_v.law]:.2e}"
)

# %% [markdown]
# ## 3. Over-modelling and under-modelling in a run
#
# Cost per time step of the bridges of this scene: number of bridges × the law's cost per
# bridge (recorded C++ figures). Then (full mode) triaxial tests on the same sample with the
# finest table and with the law chosen at 1e-2, and dry: the apparent cohesion at one
# confinement, c from C = q_peak,wet − M_dry p_peak,wet with the dry sample's M = q/p at peak
# (seed 002's Mohr-Coulomb form, c = C (3 − sin φ) / (6 cos φ)).

# %%
n_bridges = int(np.count_nonzero(br))
for name in suction_laws:
    law = name.split("[")[0]
    key = (law, suction_laws[name].get("resolution"))
    print(
        f"{name:30s} {n_bridges * cap.BENCHMARK_NS[key] * 1e-6:10.3f} ms of bridge "
        f"evaluation per step ({n_bridges} bridges)"
    )

shear = {}
if SHEAR:
    for label, law, kw in (
        ("fine table", "young_laplace_table", {"resolution": "fine"}),
        (f"chosen ({name_s})", pick_s.law, pick_s.options),
        ("dry", None, None),
    ):
        sc = wd.Scene.load(tmp / "dry.npz")
        if law is not None:
            sc.wet(wd.Water(law, suction=SUCTION, **kw))
            wd.paths.isotropic(sc, CONFINING)
        t0 = time.perf_counter()
        tri = wd.paths.triaxial(sc, CONFINING, axial_strain=SHEAR_STRAIN, progress=False)
        h = tri.history
        k = int(np.argmax(h["deviator"]))
        shear[label] = {
            "q": h["deviator"][k],
            "p": h["p"][k],
            "eps": h["axial_strain"],
            "curve": h["deviator"],
            "s": time.perf_counter() - t0,
        }
    m_dry = shear["dry"]["q"] / shear["dry"]["p"]
    phi = np.arcsin(3 * m_dry / (6 + m_dry))
    for label, v in shear.items():
        big_c = v["q"] - m_dry * v["p"]
        v["c"] = big_c * (3 - np.sin(phi)) / (6 * np.cos(phi))
        print(f"{label:32s} peak q {v['q']:8.1f} Pa, c = {v['c']:7.1f} Pa, {v['s']:.0f} s")
    a, b = shear["fine table"]["c"], shear[f"chosen ({name_s})"]["c"]
    print(
        f"cohesion, chosen vs fine table: {b / a - 1:+.3f} (p_cap differs by "
        f"{res_s[name_s] / res_s['young_laplace_table[fine]'] - 1:+.1e}: the rest is the "
        "divergence of two trajectories, not the law)"
    )

# %%
fig, ax = plt.subplots(1, 2 if not SHEAR else 3, figsize=(12 if SHEAR else 8, 3.4))
for name in suction_laws:
    if name == "young_laplace":
        continue
    key = (name.split("[")[0], suction_laws[name].get("resolution"))
    ax[0].loglog(cap.BENCHMARK_NS[key], max(dev_s[name], 1e-9), "s", label=name)
for law in vol_laws:
    ax[0].loglog(cap.BENCHMARK_NS[(law, None)], dev_v[law], "o", label=law)
ax[0].axhline(TOL_SUCTION, color="C0", lw=0.7, ls=":")
ax[0].axhline(TOL_VOLUME, color="C1", lw=0.7, ls=":")
ax[0].set_xlabel("ns per bridge (C++ eval, recorded)")
ax[0].set_ylabel("|p_cap / p_cap,exact - 1|")
ax[0].set_title("macroscopic error vs cost (dotted: tolerances)", fontsize=8)
ax[0].legend(fontsize=6)
sc_rows = choices[("seed 003 paths", 1e-2)].candidates
for c in sc_rows:
    ax[1].loglog(c["ns"], max(c["max_error"], 1e-9), "s")
    ax[1].annotate(
        c["name"].replace("young_laplace_table", "table"),
        (c["ns"], max(c["max_error"], 1e-9)),
        fontsize=6,
        xytext=(3, 3),
        textcoords="offset points",
    )
ax[1].set_xlabel("ns per bridge")
ax[1].set_ylabel("max relative force error (sample)")
ax[1].set_title("choose_law evidence, seed 003 paths", fontsize=8)
if SHEAR:
    for label, v in shear.items():
        ax[2].plot(100 * v["eps"], v["curve"] / 1e3, label=f"{label}: c = {v['c']:.0f} Pa")
    ax[2].set_xlabel("axial strain [%]")
    ax[2].set_ylabel("q [kPa]")
    ax[2].legend(fontsize=6)
    ax[2].set_title(f"triaxial, σ3 = {CONFINING / 1e3:.0f} kPa, {N} spheres", fontsize=8)
fig.tight_layout()
FIG.parent.mkdir(parents=True, exist_ok=True)
fig.savefig(FIG, dpi=80)
print(f"saved {FIG}; total run time {time.perf_counter() - t_start:.0f} s")

# %% [markdown]
# ## Check
#
# Same bounds in fast mode (they compare laws on one geometry, not statistics).

# %%
assert dev_s[name_s] <= TOL_SUCTION, (name_s, dev_s)
assert dev_s["toroidal"] > dev_s[name_s], dev_s
assert dev_v[pick_v.law] <= TOL_VOLUME, (pick_v.law, dev_v)
