# ruff: noqa: E402  (a notebook: imports follow the parameter cell)
# %% [markdown]
# # 4 Capillary strength: cohesion, friction and Bishop's chi
#
# Dry and wet triaxial compression tests at constant suction over several suctions and
# confinements (seed 004 sections 2.5 and 4; seed 000's dry vs wet triaxial). From the peak
# states at each suction we fit a Mohr-Coulomb envelope on the K_f line
# (`wetdem.analysis.mohr_coulomb_kf`, seed 004 eqs. 6, 10) and read:
#
# * the capillary cohesion against the degree of saturation Sr: it jumps with a minuscule
#   amount of water, then reaches a plateau (seed 004 fig. 13);
# * the friction angle, unchanged by water (seed 004 table 3: dry and wet within 1 degree;
#   seed 000);
# * the cohesion at equal Sr for grains twice as large: inversely proportional to the grain
#   size (seed 004 section 4.3);
# * Bishop's chi back-calculated from the cohesion, `chi = c / (s tan phi)` (seed 004 eq. 9),
#   against seed 004's fit eq. 12 and the DEM estimate `-p_cap / s`.
#
# Equal Sr for the two grain sizes is obtained by equal dimensionless suction `s R / gamma`
# on geometrically similar packings (seed 004 section 2.2: same dimensionless suction, same
# geometry, same Sr).

# %%
import os

FAST = os.environ.get("WETDEM_FAST", "0") == "1"
N = 100 if FAST else 600  # spheres per sample
CONFINEMENTS = [10e3, 40e3] if FAST else [10e3, 20e3, 40e3]  # sigma3 [Pa]
S_STAR = [20.0, 1000.0] if FAST else [5.0, 20.0, 100.0, 1000.0]  # s R / gamma
S_STAR_SIZE = 20.0  # dimensionless suction of the grain-size comparison
AXIAL_STRAIN = 0.015 if FAST else 0.04  # dense samples peak below 1 % (measured)
D_MIN, D_MAX = 40e-6, 60e-6  # diameters [m], uniform by mass (a silt, seeds 001/004)
SIZE_FACTOR = 2.0  # the second material: every grain twice as large
SEED = 1
FIGURE = None if FAST else "figures/04_capillary_strength.png"

# %% [markdown]
# Sample size: 600 spheres in a periodic cell (seed 004 used an RVE of a few thousand,
# seed 001 10 000). The cell is periodic, so there are no wall effects; what 600 spheres
# cannot give is a smooth post-peak curve or the 1-degree resolution of seed 004 table 3 on
# one sample. To compare like with like, every test at one confinement starts from the *same*
# dense packing (compacted frictionless, then friction 30 degrees, as seed 004's radius
# expansion), so the wet-dry difference is the water's, not a different sample's. The friction
# angle therefore compares within about a degree; the absolute value carries the sampling
# error of a 600-sphere sample (a few degrees between seeds, not measured here).

# %%
import math
import tempfile
import time
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

import wetdem as wd
from wetdem import analysis

T_START = time.perf_counter()
GAMMA = 0.0728  # surface tension of water [N/m]
GRAINS = wd.Material.linear(young=50e6, stiffness_ratio=0.5, friction_angle=math.radians(30))
WORK = Path(tempfile.mkdtemp(prefix="nb04_"))


def dense_sample(stress, scale):
    """Dense periodic packing at the isotropic ``stress``; ``scale`` multiplies every size
    (same seed: a geometrically similar packing)."""
    f = WORK / f"dense_{stress:.0f}_{scale:g}.npz"
    if not f.exists():
        psd = wd.psd.uniform_by_mass(scale * D_MIN, scale * D_MAX)
        scene, _ = wd.packing.periodic(
            N, psd, GRAINS, stress=stress, compaction_friction=0.0, seed=SEED
        )
        scene.save(f)
    return wd.Scene.load(f)


def test(stress, s_star=None, scale=1.0):
    """One triaxial test; returns its peak state (total and capillary stresses)."""
    scene = dense_sample(stress, scale)
    out = {"sigma3_target": stress, "s_star": s_star, "scale": scale, "suction": 0.0}
    if s_star is not None:
        suction = s_star * GAMMA / float(np.mean(scene.radii))
        scene.wet(wd.Water("young_laplace_table", suction=suction, path="wetting"))
        # re-consolidate at the confinement (the bridges' tension unloads the sample); slow
        # servo: at the triaxial's default inertial number 1e-3 it oscillated on 500 spheres
        try:
            wd.paths.isotropic(scene, stress, inertial_number=1e-4, max_steps=40_000)
            out["consolidated"] = True
        except wd.paths.ConvergenceError:
            out["consolidated"] = False
        out["suction"] = suction
        out["Sr"] = scene.hydraulic_state()["degree_of_saturation"]
        out["pendular_overlap"] = scene.pendular_state(warn=False)["fraction"]
    r = wd.paths.triaxial(scene, stress, axial_strain=AXIAL_STRAIN, progress=False)
    h = r.history
    k = int(np.argmax(h["deviator"]))
    sig = h["stress"][k]
    out["sigma1"] = float(sig[2, 2])
    out["sigma3"] = float(0.5 * (sig[0, 0] + sig[1, 1]))
    out["p_cap"] = float(h["p_capillary"][k])
    out["eps_peak"] = float(h["axial_strain"][k])
    out["steps"] = r.summary["steps"]
    out["curve"] = (h["axial_strain"].copy(), h["deviator"].copy())
    return out


# %%
runs = []
for s3 in CONFINEMENTS:
    runs.append(test(s3))
    for s_star in S_STAR:
        runs.append(test(s3, s_star))
    if not FAST:  # the dry test of the scaled packing: identical by similarity (checked)
        runs.append(test(s3, None, SIZE_FACTOR))
    runs.append(test(s3, S_STAR_SIZE, SIZE_FACTOR))
    print(f"sigma3 = {s3 / 1e3:.0f} kPa done, {time.perf_counter() - T_START:.0f} s")
print(f"{len(runs)} triaxial tests, {sum(r['steps'] for r in runs)} steps")
print("consolidated after wetting:", all(r.get("consolidated", True) for r in runs))

# %% [markdown]
# ## Mohr-Coulomb envelopes (K_f line through the peak states)


# %%
def envelope(select):
    sel = [r for r in runs if select(r)]
    s1 = np.array([r["sigma1"] for r in sel])
    s3 = np.array([r["sigma3"] for r in sel])
    fit = analysis.mohr_coulomb_kf(s1, s3)
    return fit, sel


rows = []
for scale in (1.0, SIZE_FACTOR):
    stars = [None] + S_STAR if scale == 1.0 else [S_STAR_SIZE] if FAST else [None, S_STAR_SIZE]
    for s_star in stars:
        fit, sel = envelope(lambda r, a=s_star, b=scale: r["s_star"] == a and r["scale"] == b)
        sr = float(np.mean([r.get("Sr", 0.0) for r in sel]))
        suction = sel[0]["suction"]
        p_cap = float(np.mean([r["p_cap"] for r in sel]))
        row = {
            "scale": scale,
            "s_star": s_star,
            "suction": suction,
            "Sr": sr,
            "phi": fit.phi_deg,
            "c_fit": fit.c,
            "r2": fit.r2,
            "p_cap": p_cap,
            "overlap": max(r.get("pendular_overlap", 0.0) for r in sel),
        }
        if s_star is not None:
            row["chi_dem"] = float(analysis.chi_dem(p_cap, suction))
            row["chi_seed004"] = float(analysis.chi_wang_li_yu(min(sr, 1.0)))
        rows.append(row)
# the dry envelope's intercept is the sampling noise of the peak states (c' ~ 0, seed 004):
# the capillary cohesion is the wet intercept minus the dry one of the same packings
c_dry = next(r["c_fit"] for r in rows if r["s_star"] is None)
for row in rows:
    row["c"] = row["c_fit"] - c_dry
    if row["s_star"] is not None:
        row["chi"] = float(analysis.bishop_chi(row["c"], row["suction"], math.radians(row["phi"])))

print(" d/d0  s*      s [kPa]  Sr        phi [deg]  c_fit [Pa] c [Pa]  R2      chi", end="")
print("    -p_cap/s  eq.12")
for r in rows:
    star = "dry" if r["s_star"] is None else f"{r['s_star']:g}"
    chi = f"{r['chi']:.3f}  {r['chi_dem']:.3f}    {r['chi_seed004']:.3f}" if "chi" in r else "-"
    print(
        f" {r['scale']:<4g} {star:<7} {r['suction'] / 1e3:<8.2f} {r['Sr']:<9.2e} "
        f"{r['phi']:<10.2f} {r['c_fit']:<10.0f} {r['c']:<7.0f} {r['r2']:.4f}  {chi}"
    )
dry = next(r for r in rows if r["s_star"] is None and r["scale"] == 1.0)
wet = [r for r in rows if r["s_star"] is not None and r["scale"] == 1.0]
small = next(r for r in wet if r["s_star"] == S_STAR_SIZE)
big = next(r for r in rows if r["s_star"] == S_STAR_SIZE and r["scale"] == SIZE_FACTOR)
print(f"dry friction angle {dry['phi']:.2f} deg, dry intercept {c_dry:.0f} Pa")
if not FAST:
    dry_big = next(r for r in rows if r["s_star"] is None and r["scale"] == SIZE_FACTOR)
    print(f"grains x{SIZE_FACTOR:g}, dry: {dry_big['phi']:.3f} deg, ", end="")
    print(f"intercept {dry_big['c_fit']:.0f} Pa")
print(f"cohesion ratio c(d) / c({SIZE_FACTOR:g} d) at s* = {S_STAR_SIZE:g}: ", end="")
print(f"{small['c'] / big['c']:.2f}")
print(f"Sr of the two sizes: {small['Sr']:.4g}, {big['Sr']:.4g}")

# %% [markdown]
# The pendular check (`Scene.pendular_state`, seed 004 fig. 6) says whether any two bridges on
# a particle overlap; at the wettest suction a fraction of bridge pairs may, and the bridge
# law is then outside its regime (printed as `overlap`).

# %%
for r in rows:
    if r["s_star"] is not None:
        print(f"s* = {r['s_star']:g}, d x{r['scale']:g}: overlapping pairs {r['overlap']:.4f}")

# %%
fig, axes = plt.subplots(1, 3, figsize=(11.5, 3.4))
ax = axes[0]
for s3 in CONFINEMENTS:
    for r in runs:
        if r["sigma3_target"] == s3 and r["scale"] == 1.0 and r["s_star"] in (None, S_STAR[0]):
            e, q = r["curve"]
            ls = "-" if r["s_star"] is None else "--"
            what = "dry" if ls == "-" else "wet"
            ax.plot(100 * e, q / 1e3, ls, lw=1, label=f"{s3 / 1e3:.0f} kPa {what}")
ax.set_xlabel("axial strain [%]")
ax.set_ylabel("q [kPa]")
ax.set_title(f"dry and wet (s* = {S_STAR[0]:g})")
ax.legend(fontsize=6)
ax = axes[1]
sr = np.array([r["Sr"] for r in wet])
label = f"d = {1e6 * D_MIN:.0f}-{1e6 * D_MAX:.0f} um"
ax.semilogx(sr, [r["c"] / 1e3 for r in wet], "o-", label=label)
ax.semilogx([big["Sr"]], [big["c"] / 1e3], "s", label=f"grains x{SIZE_FACTOR:g}")
ax.axhline(0.0, color="k", lw=0.8, label="dry")
ax.set_xlabel("Sr")
ax.set_ylabel("capillary cohesion c [kPa]")
ax.set_title("cohesion (K_f fit)")
ax.legend(fontsize=7)
ax = axes[2]
ax.semilogx(sr, [r["phi"] for r in wet], "o-", label="wet")
ax.axhline(dry["phi"], color="k", lw=0.8, label="dry")
ax.set_xlabel("Sr")
ax.set_ylabel("friction angle [deg]")
ax.set_ylim(dry["phi"] - 6, dry["phi"] + 6)
ax2 = ax.twinx()
ax2.semilogx(sr, [r["chi"] for r in wet], "^:", color="C2", label="chi = c / (s tan phi)")
ax2.semilogx(sr, [r["chi_dem"] for r in wet], "v:", color="C3", label="chi = -p_cap / s")
ax2.set_ylabel("Bishop chi")
ax.legend(fontsize=7, loc="upper left")
ax2.legend(fontsize=7, loc="lower right")
ax.set_title("friction angle and chi")
fig.tight_layout()
if FIGURE:
    fig.savefig(FIGURE, dpi=85)
print(f"run time {time.perf_counter() - T_START:.0f} s")

# %% [markdown]
# ## The physical checks
#
# * friction angle of every wet envelope within 2 degrees of the dry one (seed 004 table 3:
#   within 1 degree; 2 allows for a 600-sphere sample; 3 in fast mode, 150 spheres);
# * every wet envelope has a clear capillary cohesion (wet intercept minus dry intercept,
#   both envelopes from the same packings), above 5 % of the smallest confinement. The dry
#   intercept itself is not zero: the peak envelope of a dense sample is curved over
#   10-40 kPa, and a straight K_f line through it cuts the axis below zero (about -2 kPa,
#   600 spheres); the same curvature is in every wet envelope, hence the difference;
# * plateau: the cohesion at the smallest Sr is already more than half the one at the
#   largest, although Sr differs by orders of magnitude (seed 004 fig. 13);
# * cohesion inversely proportional to grain size at equal Sr: c(d) / c(2d) between 1.5 and
#   2.7 (1.3-3 in fast mode).

# %%
tol_phi = 3.0 if FAST else 2.0
for r in wet + [big]:
    assert abs(r["phi"] - dry["phi"]) < tol_phi, (r["s_star"], r["phi"], dry["phi"])
c_min = min(r["c"] for r in wet + [big])
assert c_min > 0.05 * min(CONFINEMENTS), c_min
by_sr = sorted(wet, key=lambda r: r["Sr"])
assert by_sr[0]["Sr"] < 0.05 * by_sr[-1]["Sr"]
assert by_sr[0]["c"] > 0.5 * by_sr[-1]["c"], [(r["Sr"], r["c"]) for r in by_sr]
ratio = small["c"] / big["c"]
lo, hi = (1.3, 3.0) if FAST else (1.5, 2.7)
assert lo < ratio < hi, ratio
print("all checks passed")
