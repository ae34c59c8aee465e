# %% [markdown]
# # 05 — Capillary stress is a tensor
#
# Three views of the capillary stress of a wet sample, and one open question settled.
#
# 1. **DEM vs homogenised p_cap over Sr** (seed 003 fig. 4). The DEM capillary stress is the
#    Love-Weber sum over bridges, σ_cap = (1/V) Σ f ⊗ l (seed 003 eq. 16). The homogenised
#    one is σ_cap = −(s χ + B) (seed 003 eqs. 12–13, 17), χ from the wetted surfaces and the
#    liquid volume, B from surface tension on the contact lines and liquid-gas interfaces.
#    Seed 003 reports the DEM value up to **40–50 % larger** than the homogenised one at
#    Sr = 15 %, and says B = 0 for its isotropic samples. physics-reference §7.2 derives
#    instead an exact per-bridge identity: for a bridge in equilibrium
#    s(V_b I + A_1 + A_2) + γ(B'_1 + B'_2 + LG) = F (R1 + R2 + D) e3 ⊗ e3, so the two
#    stresses are the same tensor, bridge by bridge. Which holds for wetdem's bridges?
# 2. **σ_cap during triaxial shear** at constant suction (seed 001 fig. 3: the capillary
#    stress changes and becomes anisotropic although the suction is constant), measured by
#    seed 000's Ψ = 2 (σ1_cap − σ2_cap) / (σ1_cap + σ2_cap).
# 3. **Deviatoric capillary stress on wetting of anisotropic states** (seed 003 fig. 10: a
#    sheared fabric gives q_cap ≠ 0 under wetting; |q_cap| up to ~0.7 kPa, growing with
#    the anisotropy).
#
# **Check (last cell):** p_hom = p_DEM within 2e-3 at every state (the identity), while
# −sχ alone falls below 0.8 p_DEM at the wettest state (Sr > 0.1): the seed's drift is the
# omitted B; Ψ grows under shear; the sheared fabric's q_cap is more tensile than the
# unsheared one's.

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
from wetdem import analysis

FAST = os.environ.get("WETDEM_FAST", "0") == "1"
N = 120 if FAST else 600  # spheres
D_MIN, D_MAX = 20e-6, 60e-6  # seed 003: Dmax/Dmin = 3, D50 ~ 40 um
STRESS = 10e3  # isotropic stress of the hydraulic paths [Pa] (seed 003)
GAMMA = 0.0728
R_MEAN = 0.25 * (D_MIN + D_MAX)
U_STAR = np.geomspace(0.3, 300, 4 if FAST else 8)  # s R_mean / gamma
SUCTIONS = U_STAR * GAMMA / R_MEAN
STAGE = (
    {"min_steps": 200, "max_steps_per_stage": 1500}
    if FAST
    else {
        "min_steps": 2000,
        "max_steps_per_stage": 20_000,
    }
)
SHEAR_SUCTION = 20 * GAMMA / R_MEAN  # u* = 20 during the triaxial test
SHEAR_STRAIN = 0.015 if FAST else 0.08
ANISO_STRAIN = 0.01 if FAST else 0.03  # dry pre-shear defining the anisotropic state
WET_STEPS = 300 if FAST else 1500  # relaxation per suction, fixed cell (part 3)
SEED = 5
FIG = (
    Path(tempfile.gettempdir()) / "05_capillary_stress_tensor.png"
    if FAST
    else Path("figures") / "05_capillary_stress_tensor.png"
)
t_start = time.perf_counter()

# %% [markdown]
# ## Sample
#
# 600 spheres (full mode; 120 fast), d = 20–60 µm uniform by mass, linear contacts
# (Y = 50 MPa, P = 0.5, 30°), 10 kPa. The identity of part 1 holds bridge by bridge, so its
# check does not depend on the sample size; 600 spheres hold 1000–3000 bridges, enough for
# smooth p_cap(Sr) curves and a measurable Ψ (part 2) and q_cap (part 3) at a few per cent
# noise.

# %%
grains = wd.Material.linear(young=50e6, stiffness_ratio=0.5, friction_angle=np.radians(30))
psd = wd.psd.uniform_by_mass(D_MIN, D_MAX)
dry, report = wd.packing.periodic(N, psd, grains, stress=STRESS, seed=SEED)
tmp = Path(tempfile.mkdtemp())
dry.save(tmp / "dry.npz")
print(f"{N} spheres, porosity {report.porosity:.3f}, coordination {report.coordination:.2f}")


# %%
def capillary_record(scene):
    """DEM and homogenised capillary stresses of the current state (compression positive)."""
    dem = scene.stress("capillary")
    hom = scene.capillary_stress_homogenised()
    s = scene.suction
    inter = scene.interactions()
    br = inter["bridge"]
    r = scene.radii
    # the identity's branch length is R1 + R2 + D with the gap the bridge law saw (D >= 0);
    # touching pairs overlap, so their real branch |l| is shorter by the overlap. p_DEM is
    # proportional to sum F |l| (F the attractive force magnitude): rescale it to the law's l.
    f = inter["capillary_force"][br]
    l_real = np.linalg.norm(inter["branch"][br], axis=1)
    l_law = r[inter["i"][br]] + r[inter["j"][br]] + np.maximum(inter["gap"][br], 0.0)
    law_branch = float(np.sum(f * l_law) / np.sum(f * l_real)) if br.any() else 1.0
    return {
        "suction": s,
        "Sr": scene.hydraulic_state()["degree_of_saturation"],
        "bridges": int(np.count_nonzero(br)),
        "p_dem": np.trace(dem) / 3,
        "p_dem_law": np.trace(dem) / 3 * law_branch,
        "p_hom": np.trace(hom["stress"]) / 3,
        "p_schi": -s * np.trace(hom["chi"]) / 3,
        "p_B": -np.trace(hom["B"]) / 3,
        "tensor_diff": float(np.linalg.norm(hom["stress"] - dem) / np.linalg.norm(dem)),
    }


def hydraulic_path(suctions, creation):
    scene = wd.Scene.load(tmp / "dry.npz")
    scene.wet(wd.Water("young_laplace_table", suction=suctions[0], path=creation))
    rows = []
    for s in suctions:
        wd.paths.suction_path(scene, [s], stress=STRESS, progress=False, **STAGE)
        rows.append(capillary_record(scene))
    scene.save(tmp / f"{creation}_last.npz")
    return {k: np.array([r[k] for r in rows]) for k in rows[0]}


t0 = time.perf_counter()
wetting = hydraulic_path(SUCTIONS[::-1], "wetting")
drying = hydraulic_path(SUCTIONS, "drying")
print(f"hydraulic paths: {time.perf_counter() - t0:.0f} s")
for name, p in (("wetting", wetting), ("drying", drying)):
    print(name)
    for k in range(len(p["Sr"])):
        print(
            f"  Sr = {p['Sr'][k]:.4f}  p_DEM = {p['p_dem'][k]:8.1f} Pa  p_hom/p_DEM - 1 = "
            f"{p['p_hom'][k] / p['p_dem'][k] - 1:+.2e}  tensor diff {p['tensor_diff'][k]:.1e}"
            f"  -s chi / p_DEM = {p['p_schi'][k] / p['p_dem'][k]:.3f}"
        )

# %% [markdown]
# ### Where the residual comes from, and the same states with exact bridges
#
# Two things separate p_hom from p_DEM with tabulated bridges: (i) the table interpolates
# force, filling angles and the liquid-gas moments independently (errors ~1e-4 each), so the
# identity holds only to that accuracy; (ii) a touching pair overlaps by δ ≪ R, the bridge law
# sees D = 0, and its DEM branch is R1 + R2 − δ while the identity's is R1 + R2. `p_dem_law`
# above uses the identity's branch: its difference from p_DEM is (ii) alone. Re-evaluating
# the wettest state of each path with the **exact** solver (`young_laplace`, the same
# suction; one pass, no time step) removes (i).


# %%
def exact_check(name):
    scene = wd.Scene.load(tmp / f"{name}_last.npz")
    s = scene.suction
    scene.wet(wd.Water("young_laplace", suction=s, path=name))
    return capillary_record(scene)


exact = {}
for name in ("wetting", "drying"):
    rec = exact_check(name)
    exact[name] = rec
    print(
        f"{name}, exact bridges at Sr = {rec['Sr']:.4f} ({rec['bridges']} bridges): "
        f"p_hom/p_DEM - 1 = {rec['p_hom'] / rec['p_dem'] - 1:+.2e}, overlap effect "
        f"p_DEM(identity branch)/p_DEM - 1 = {rec['p_dem_law'] / rec['p_dem'] - 1:+.2e}, "
        f"p_hom/p_DEM(identity branch) - 1 = {rec['p_hom'] / rec['p_dem_law'] - 1:+.1e}"
    )

# %% [markdown]
# ## 2. σ_cap during triaxial shear at constant suction (seeds 001, 000)

# %%
wet = wd.Scene.load(tmp / "dry.npz")
wet.wet(wd.Water("young_laplace_table", suction=SHEAR_SUCTION, path="wetting"))
wd.paths.isotropic(wet, STRESS)
tri = wd.paths.triaxial(wet, STRESS, axial_strain=SHEAR_STRAIN, progress=False)
h = tri.history
psi = np.array([analysis.capillary_anisotropy(s) for s in h["stress_capillary"]])
sig_ax = h["stress_capillary"][:, 2, 2]
sig_lat = 0.5 * (h["stress_capillary"][:, 0, 0] + h["stress_capillary"][:, 1, 1])
end = capillary_record(wet)
print(
    f"triaxial at u* = 20: Psi from {psi[0]:+.3f} to {psi[-1]:+.3f}; sigma_cap axial "
    f"{sig_ax[0]:.0f} -> {sig_ax[-1]:.0f} Pa, lateral {sig_lat[0]:.0f} -> {sig_lat[-1]:.0f} Pa"
)
print(f"after shear, homogenised vs DEM tensor: relative difference {end['tensor_diff']:.1e}")

# %% [markdown]
# ## 3. Wetting an anisotropic state (seed 003 fig. 10)
#
# The dry sample is sheared (triaxial, σ3 = 10 kPa) to ANISO_STRAIN axial strain: an
# induced-anisotropy state (seed 003's states A–C are 0.1–0.3 %; 3 % is past our medium-loose
# sample's elastic range, where its fabric anisotropy is clear). That state and the isotropic
# one are then wetted at falling suction with the cell held fixed (seed 003 holds the total
# stress instead; a fixed cell keeps the fabric exactly and isolates its effect), relaxing
# WET_STEPS steps per suction. q_cap = σ_zz,cap − (σ_xx,cap + σ_yy,cap)/2.


# %%
def wet_fixed_cell(scene, suctions):
    scene.set_strain_rate([0.0, 0.0, 0.0])
    scene.wet(wd.Water("young_laplace_table", suction=suctions[0], path="wetting"))
    out = []
    for s in suctions:
        scene.set_suction(s)
        scene.run(WET_STEPS)
        c = scene.stress("capillary")
        out.append(
            (
                scene.hydraulic_state()["degree_of_saturation"],
                np.trace(c) / 3,
                c[2, 2] - 0.5 * (c[0, 0] + c[1, 1]),
            )
        )
    return np.array(out)


sheared = wd.Scene.load(tmp / "dry.npz")
wd.paths.triaxial(sheared, STRESS, axial_strain=ANISO_STRAIN, progress=False)
fab = analysis.fabric_deviator(
    sheared.interactions()["normal"][sheared.interactions()["in_contact"]]
)
iso = wd.Scene.load(tmp / "dry.npz")
wet_suctions = SUCTIONS[::-1][: max(2, len(SUCTIONS) - 1)]
aniso_path = wet_fixed_cell(sheared, wet_suctions)
iso_path = wet_fixed_cell(iso, wet_suctions)
fab0 = analysis.fabric_deviator(iso.interactions()["normal"][iso.interactions()["in_contact"]])
print(f"contact fabric deviator zz: unsheared {fab0[2, 2]:+.3f}, sheared {fab[2, 2]:+.3f}")
for name, p in (("isotropic", iso_path), ("sheared", aniso_path)):
    print(name, " ".join(f"(Sr {a:.3f}: p_cap {b:.0f}, q_cap {c:+.0f} Pa)" for a, b, c in p))

# %%
fig, ax = plt.subplots(1, 3, figsize=(12, 3.4))
for name, p, st in (("wetting", wetting, "C0s"), ("drying", drying, "C3o")):
    ax[0].plot(100 * p["Sr"], p["p_dem"] / 1e3, st + "-", ms=4, label=f"DEM, {name}")
    ax[0].plot(100 * p["Sr"], p["p_hom"] / 1e3, "k+", ms=7)
    ax[0].plot(
        100 * p["Sr"], p["p_schi"] / 1e3, st + ":", ms=3, mfc="none", label=f"-s χ only, {name}"
    )
ax[0].plot([], [], "k+", label="homogenised -(sχ + B)")
ax[0].set_xlabel("Sr [%]")
ax[0].set_ylabel("p_cap [kPa]")
ax[0].legend(fontsize=7)
ax[0].set_title("DEM = homogenised; -sχ alone drifts", fontsize=9)
e = 100 * h["axial_strain"]
ax[1].plot(e, sig_ax / 1e3, label="σ_cap axial")
ax[1].plot(e, sig_lat / 1e3, label="σ_cap lateral")
ax[1].set_xlabel("axial strain [%]")
ax[1].set_ylabel("σ_cap [kPa]")
ax1b = ax[1].twinx()
ax1b.plot(e, psi, "k--", lw=1)
ax1b.set_ylabel("Ψ (dashed)")
ax[1].legend(fontsize=7, loc="center right")
ax[1].set_title("triaxial, s R/γ = 20", fontsize=9)
for name, p, st in (("isotropic", iso_path, "C0s-"), ("sheared", aniso_path, "C3o-")):
    ax[2].plot(100 * p[:, 0], p[:, 2] / 1e3, st, ms=4, label=name)
ax[2].set_xlabel("Sr [%]")
ax[2].set_ylabel("q_cap [kPa]")
ax[2].legend(fontsize=7)
ax[2].set_title("wetting at fixed cell", fontsize=9)
fig.suptitle(f"{N} spheres, d = 20-60 µm", fontsize=10)
fig.tight_layout()
FIG.parent.mkdir(parents=True, exist_ok=True)
fig.savefig(FIG, dpi=80)
print(f"saved {FIG}; total run time {time.perf_counter() - t_start:.0f} s")

# %% [markdown]
# ## Check
#
# (1) |p_hom/p_DEM − 1| < 2e-3 and tensor difference < 2e-3 at every state of both paths
# (table bridges) and < 1e-4 with exact bridges against the identity's branch (the
# per-bridge identity, physics-reference §7.2); (2) at the wettest wetting state (Sr > 0.1)
# −sχ alone is below 0.8 p_DEM (the drift seed 003 reports is B, which it set to 0); (3) Ψ
# grows during the shear (seed 000); (4) at the wettest fixed-cell state the sheared fabric's
# q_cap is below the unsheared one's: more capillary tension along the compression axis,
# where the contacts and their bridges gather (seed 003 fig. 10: q_cap < 0, growing in
# magnitude with the induced anisotropy). (3) and (4) compare each sample with itself before
# shear, because a small sample is not exactly isotropic to start with. Same bounds in fast
# mode: (1) does not depend on the sample size, and 120 spheres still reach Sr > 0.1.

# %%
for p in (wetting, drying):
    assert np.all(np.abs(p["p_hom"] / p["p_dem"] - 1) < 2e-3), p["p_hom"] / p["p_dem"]
    assert np.all(p["tensor_diff"] < 2e-3), p["tensor_diff"]
for rec in exact.values():
    assert abs(rec["p_hom"] / rec["p_dem_law"] - 1) < 1e-4, rec
wettest = int(np.argmax(wetting["Sr"]))
assert wetting["Sr"][wettest] > 0.1, wetting["Sr"]
assert wetting["p_schi"][wettest] / wetting["p_dem"][wettest] < 0.8
assert psi[-1] > psi[0], psi
assert aniso_path[-1, 2] < iso_path[-1, 2], (aniso_path, iso_path)
