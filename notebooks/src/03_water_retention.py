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
        "max_steps_per_stage": 8000,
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
# ## Samples
#
# 800 spheres (full mode; 150 in fast mode), diameters uniform by mass in 20-60 µm, linear
# contacts Y = 50 MPa, P = 0.5, 30° (seed 003 table 1), compacted to 10 kPa. Two densities
# (full mode): **loose**, compacted with the grains' own friction (porosity ~0.40, few
# contacts), and **seed-003-like**, compacted with a friction angle of 0.1 rad (porosity
# ~0.36, coordination ~4.4 against seed 003's n = 0.369, Z = 4.8). The denser sample's stages
# do not converge to the 1e-3 unbalanced-force criterion (the stress servo of a wet dense
# sample cycles within ~±6 % of 10 kPa, unbalanced force ratio ~0.04): each stage then stops
# at its step budget and is recorded as not converged; its bridge counts and Sr are still
# those of a state within ~6 % of the target stress. 800 spheres hold ~1300-3000 bridges, so
# counts are known to ~2-3 % (counting noise), well below the 50 % effect; fast mode (loose
# only) keeps the trend.

# %%
grains = wd.Material.linear(young=50e6, stiffness_ratio=0.5, friction_angle=np.radians(30))
psd = wd.psd.uniform_by_mass(D_MIN, D_MAX)
SAMPLES = {"loose": None} if FAST else {"loose": None, "seed-003-like": 0.1}
tmp = Path(tempfile.mkdtemp())
porosity = {}
for name, cf in SAMPLES.items():
    dry, report = wd.packing.periodic(
        N, psd, grains, stress=STRESS, compaction_friction=cf, seed=SEED
    )
    dry.save(tmp / f"{name}.npz")
    porosity[name] = report.porosity
    print(
        f"{name}: {N} spheres, porosity {report.porosity:.3f}, "
        f"coordination {report.coordination:.2f}"
    )


# %%
def run_path(sample, suctions, creation):
    """Wet the dry sample at suctions[0] with the given creation rule, then step through the
    suctions (the path switches the rule with the direction: wetting or drying)."""
    scene = wd.Scene.load(tmp / f"{sample}.npz")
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
                "p": res.history["p"][-1],
            }
        )
    return {k: np.array([r[k] for r in rows]) for k in rows[0]}


paths = {}
for name in SAMPLES:
    t0 = time.perf_counter()
    drying = run_path(name, SUCTIONS, "drying")  # from wet (low suction) to dry
    wetting = run_path(name, SUCTIONS[::-1], "wetting")  # from dry (high suction) to wet
    paths[name] = {"drying": drying, "wetting": wetting}
    print(f"{name}: both paths {time.perf_counter() - t0:.0f} s")
    for pname, p in paths[name].items():
        print(
            f" {pname}: {np.count_nonzero(~p['converged'])} stages not converged, p within "
            f"{100 * np.max(np.abs(p['p'] / STRESS - 1)):.1f} % of 10 kPa"
        )
        for k in range(len(p["suction"])):
            print(
                f"  s = {p['suction'][k] / 1e3:8.2f} kPa  Sr = {p['Sr'][k]:.4f}  bridges "
                f"{p['bridges'][k]:5d} (distant {p['distant'][k]:4d})  mean fill "
                f"{p['mean_filling_deg'][k]:5.1f} deg  coalescing pairs {p['coalescing'][k]:.3f}"
            )


# %% [markdown]
# ## Bridges at equal Sr, and the pendular limit
#
# Counts, mean volume and mean filling angle are interpolated linearly in ln Sr between
# stages. The pendular limit is the Sr where the first pair of bridges on a grain overlaps
# (fraction of coalescing pairs > 0), taken as the geometric mean of the last stage without
# and the first with coalescence, on each path.


# %%
def at_sr(p, key, sr):
    order = np.argsort(p["Sr"])
    return float(np.interp(np.log(sr), np.log(p["Sr"][order]), p[key][order]))


def pendular_limit(p):
    order = np.argsort(p["Sr"])
    sr, frac = p["Sr"][order], p["coalescing"][order]
    hit = np.flatnonzero(frac > 0)
    if hit.size == 0:
        return None
    k = hit[0]
    return float(sr[k]) if k == 0 else float(np.sqrt(sr[k - 1] * sr[k]))


summary = {}
for name, pp in paths.items():
    dr, we = pp["drying"], pp["wetting"]
    sr_common = min(SR_COMPARE, dr["Sr"].max(), we["Sr"].max())
    cmp = {
        k: (at_sr(dr, k, sr_common), at_sr(we, k, sr_common))
        for k in ("bridges", "mean_volume", "mean_filling_deg")
    }
    more = cmp["bridges"][0] / cmp["bridges"][1] - 1
    limits = {pn: pendular_limit(p) for pn, p in pp.items()}
    summary[name] = {"sr": sr_common, "more": more, "cmp": cmp, "limits": limits}
    print(
        f"{name} (porosity {porosity[name]:.3f}), at Sr = {sr_common:.3f}: bridges drying "
        f"{cmp['bridges'][0]:.0f}, wetting {cmp['bridges'][1]:.0f} -> {100 * more:+.0f} % on "
        "drying (seed 003: about +50 %)"
    )
    print(
        f"  mean volume ratio drying/wetting {cmp['mean_volume'][0] / cmp['mean_volume'][1]:.2f}"
        " (seed 003: ~0.67); mean filling angle drying "
        f"{cmp['mean_filling_deg'][0]:.1f} deg, wetting {cmp['mean_filling_deg'][1]:.1f} deg "
        "(seed 003: 30.5 and 34.8)"
    )
    print("  pendular limit (first coalescing bridges), Sr:", limits)

# %%
fig, (a1, a2) = plt.subplots(1, 2, figsize=(9, 3.4))
for (name, pp), mk in zip(paths.items(), ("o", "^")):
    for pname, c in (("drying", "C3"), ("wetting", "C0")):
        p = pp[pname]
        ls = "-" if name == "loose" else "--"
        lab = f"{pname}, {name}"
        a1.semilogy(100 * p["Sr"], p["suction"] / 1e3, c + mk + ls, ms=3, label=lab)
        a2.plot(100 * p["Sr"], 2 * p["bridges"] / N, c + mk + ls, ms=3, label=lab)
        lim = summary[name]["limits"][pname]
        if lim is not None and name == "loose":
            a1.axvline(100 * lim, color=c, ls=":", lw=1)
a1.set_xlabel("Sr [%]")
a1.set_ylabel("suction [kPa]")
a1.set_title("SWCC (dotted: pendular limit, loose)", fontsize=9)
a1.legend(fontsize=7)
a2.axvline(100 * SR_COMPARE, color="k", lw=0.5)
a2.set_xlabel("Sr [%]")
a2.set_ylabel("bridges per particle")
a2.set_title(
    ", ".join(f"{n}: {100 * v['more']:+.0f} %" for n, v in summary.items())
    + " bridges on drying at Sr = 10 %",
    fontsize=8,
)
fig.suptitle(f"{N} spheres, d = 20-60 µm, p = 10 kPa", fontsize=10)
fig.tight_layout()
FIG.parent.mkdir(parents=True, exist_ok=True)
fig.savefig(FIG, dpi=90)
print(f"saved {FIG}; total run time {time.perf_counter() - t_start:.0f} s")

# %% [markdown]
# ## Check
#
# Drying holds more bridges than wetting at equal Sr in every sample: full mode asks for at
# least 20 % more (seed 003: ~50 %), fast mode (150 spheres, few stages) for more at all.

# %%
need = 0.0 if FAST else 0.20
for name, v in summary.items():
    assert v["more"] > need, (name, v)
