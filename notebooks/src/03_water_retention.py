# %% [markdown]
# # 03 — Water retention: SWCC on drying and wetting, bridge counts, the pendular limit
#
# Seed 003 (Wan, Duriez, Darve 2015, §3.2, figs. 3 and 5) builds the soil-water
# characteristic curve (SWCC) of a DEM sample at p = 10 kPa along two paths that differ only
# in where bridges may form: on **wetting** (suction falling) a new bridge forms only where
# two grains touch; on **drying** (suction rising from a wet state) a bridge exists between
# any two grains close enough for a Young-Laplace solution at that suction, distant pairs
# included. Seed 003 reports that at Sr = 10 % drying holds about **50 % more bridges** than
# wetting, their mean volume one third smaller, mean filling angle 30.5° (drying) vs 34.8°
# (wetting). Seed 004 (Wang, Li, Yu 2017, §3.1, fig. 6) bounds the pendular regime: two
# bridges on one grain, at angle α_ab with filling angles β_a, β_b, coalesce when
# α_ab < β_a + β_b; the Sr where this starts is the pendular limit (fig. 6b: it falls as the
# void ratio rises; the text gives no number).
#
# Here `wetdem.paths.suction_path` runs each stage at constant isotropic stress until the
# servo and the unbalanced force ratio have converged (or a step budget is spent; then the
# stage is recorded as not converged). Bridges: exact Young-Laplace tables, contact angle 0.
#
# **Check (last cell):** drying holds more bridges than wetting at equal Sr (interpolated at
# Sr = 10 %, or at the largest Sr both paths reach if lower).

# %%
import os
import tempfile
import time
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

import wetdem as wd

FAST = os.environ.get("WETDEM_FAST", "0") == "1"
N = 150 if FAST else 800  # spheres
D_MIN, D_MAX = 20e-6, 60e-6  # diameters [m]: seed 003's Dmax/Dmin = 3, D50 ~ 40 um
STRESS = 10e3  # isotropic stress held during the suction paths [Pa] (seed 003)
GAMMA = 0.0728
R_MEAN = 0.25 * (D_MIN + D_MAX)
# dimensionless suctions u* = s R_mean / gamma; seed 003 spans 1-1000 kPa for R ~ 20 um,
# i.e. u* ~ 0.3-300
U_STAR = np.geomspace(0.3, 300, 6 if FAST else 12)
SUCTIONS = U_STAR * GAMMA / R_MEAN  # [Pa]
STAGE = (
    {"min_steps": 300, "max_steps_per_stage": 3000}
    if FAST
    else {
        "min_steps": 2000,
        "max_steps_per_stage": 30_000,
    }
)
SR_COMPARE = 0.10  # seed 003's comparison point
SEED = 3
FIG = (
    Path(tempfile.gettempdir()) / "03_water_retention.png"
    if FAST
    else Path("figures") / "03_water_retention.png"
)
t_start = time.perf_counter()

# %% [markdown]
# ## Sample
#
# 800 spheres (full mode; 150 in fast mode), diameters uniform by mass in 20-60 µm, linear
# contacts Y = 50 MPa, P = 0.5, 30° (seed 003 table 1), compacted to 10 kPa with the grains'
# friction (porosity ~0.44; seed 003's sample is denser, n = 0.37: its SWCC holds more water
# at equal suction). 800 spheres hold ~1500-3000 bridges, so bridge counts are known to
# ~2-3 % (counting noise), well below the 50 % effect; fast mode keeps the trend only.

# %%
grains = wd.Material.linear(young=50e6, stiffness_ratio=0.5, friction_angle=np.radians(30))
psd = wd.psd.uniform_by_mass(D_MIN, D_MAX)
dry, report = wd.packing.periodic(N, psd, grains, stress=STRESS, seed=SEED)
state = Path(tempfile.mkdtemp()) / "dry.npz"
dry.save(state)
print(f"{N} spheres, porosity {report.porosity:.3f}, coordination {report.coordination:.2f}")


# %%
def run_path(suctions, creation):
    """Wet the dry sample at suctions[0] with the given creation rule, then step through the
    suctions (the path switches the rule with the direction: wetting or drying)."""
    scene = wd.Scene.load(state)
    scene.wet(wd.Water("young_laplace_table", suction=suctions[0], path=creation))
    rows = []
    for s in suctions:
        res = wd.paths.suction_path(scene, [s], stress=STRESS, progress=False, **STAGE)
        inter = scene.interactions()
        br = inter["bridge"]
        hyd = scene.hydraulic_state()
        pend = scene.pendular_state(warn=False)
        rows.append(
            {
                "suction": s,
                "Sr": hyd["degree_of_saturation"],
                "bridges": hyd["n_bridges"],
                "distant": hyd["n_distant_bridges"],
                "mean_volume": float(np.mean(inter["bridge_volume"][br])) if br.any() else 0.0,
                "mean_filling_deg": float(np.degrees(np.mean(inter["filling_angle"][br])))
                if br.any()
                else 0.0,
                "coalescing": pend["fraction"],
                "converged": bool(res.history["converged"][-1]),
                "porosity": scene.porosity(),
            }
        )
    return {k: np.array([r[k] for r in rows]) for k in rows[0]}


t0 = time.perf_counter()
drying = run_path(SUCTIONS, "drying")  # from wet (low suction) to dry
t_dry = time.perf_counter() - t0
wetting = run_path(SUCTIONS[::-1], "wetting")  # from dry (high suction) to wet
t_wet = time.perf_counter() - t0 - t_dry
print(f"drying path {t_dry:.0f} s, wetting path {t_wet:.0f} s")
for name, p in (("drying", drying), ("wetting", wetting)):
    print(name)
    for k in range(len(p["suction"])):
        print(
            f"  s = {p['suction'][k] / 1e3:8.2f} kPa  Sr = {p['Sr'][k]:.4f}  bridges "
            f"{p['bridges'][k]:5d} (distant {p['distant'][k]:4d})  mean fill "
            f"{p['mean_filling_deg'][k]:5.1f} deg  coalescing pairs {p['coalescing'][k]:.3f}"
            f"  converged {p['converged'][k]}"
        )


# %% [markdown]
# ## Bridges at equal Sr, and the pendular limit
#
# Counts, mean volume and mean filling angle are interpolated linearly in ln Sr between
# stages. The pendular limit is the Sr where the first pair of bridges on a grain overlaps
# (fraction of coalescing pairs > 0), interpolated between the last stage without and the
# first with coalescence, on each path.


# %%
def at_sr(p, key, sr):
    order = np.argsort(p["Sr"])
    return float(np.interp(np.log(sr), np.log(p["Sr"][order]), p[key][order]))


sr_common = min(SR_COMPARE, drying["Sr"].max(), wetting["Sr"].max())
cmp = {
    k: (at_sr(drying, k, sr_common), at_sr(wetting, k, sr_common))
    for k in ("bridges", "mean_volume", "mean_filling_deg")
}
more = cmp["bridges"][0] / cmp["bridges"][1] - 1
print(
    f"at Sr = {sr_common:.3f}: bridges drying {cmp['bridges'][0]:.0f}, wetting "
    f"{cmp['bridges'][1]:.0f} -> {100 * more:+.0f} % on drying (seed 003: about +50 %)"
)
print(
    f"mean volume ratio drying/wetting {cmp['mean_volume'][0] / cmp['mean_volume'][1]:.2f}"
    " (seed 003: ~0.67)"
)
print(
    f"mean filling angle drying {cmp['mean_filling_deg'][0]:.1f} deg, wetting "
    f"{cmp['mean_filling_deg'][1]:.1f} deg (seed 003: 30.5 and 34.8)"
)


def pendular_limit(p):
    order = np.argsort(p["Sr"])
    sr, frac = p["Sr"][order], p["coalescing"][order]
    hit = np.flatnonzero(frac > 0)
    if hit.size == 0:
        return None
    k = hit[0]
    return float(sr[k]) if k == 0 else float(np.sqrt(sr[k - 1] * sr[k]))


limits = {name: pendular_limit(p) for name, p in (("drying", drying), ("wetting", wetting))}
print("pendular limit (first coalescing bridges), Sr:", limits)

# %%
fig, (a1, a2) = plt.subplots(1, 2, figsize=(9, 3.4))
for name, p, st in (("drying", drying, "C3o-"), ("wetting", wetting, "C0s-")):
    a1.semilogy(100 * p["Sr"], p["suction"] / 1e3, st, ms=4, label=name)
    a2.plot(100 * p["Sr"], 2 * p["bridges"] / N, st, ms=4, label=name)
for name, c in (("drying", "C3"), ("wetting", "C0")):
    if limits[name] is not None:
        a1.axvline(100 * limits[name], color=c, ls=":", lw=1)
a1.set_xlabel("Sr [%]")
a1.set_ylabel("suction [kPa]")
a1.set_title("SWCC (dotted: pendular limit)", fontsize=9)
a1.legend(fontsize=8)
a2.axvline(100 * sr_common, color="k", lw=0.5)
a2.set_xlabel("Sr [%]")
a2.set_ylabel("bridges per particle")
a2.set_title(f"at Sr = {100 * sr_common:.0f} %: {100 * more:+.0f} % bridges on drying", fontsize=9)
fig.suptitle(f"{N} spheres, d = 20-60 µm, p = 10 kPa", fontsize=10)
fig.tight_layout()
FIG.parent.mkdir(parents=True, exist_ok=True)
fig.savefig(FIG, dpi=90)
print(f"saved {FIG}; total run time {time.perf_counter() - t_start:.0f} s")

# %% [markdown]
# ## Check
#
# Drying holds more bridges than wetting at equal Sr: full mode asks for at least 20 % more
# (seed 003: ~50 %), fast mode (150 spheres, few stages) for more at all.

# %%
need = 0.0 if FAST else 0.20
assert more > need, (more, cmp)
