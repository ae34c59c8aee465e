# %% [markdown]
# # 01 — Quickstart: build, wet, shear, read the stress split, plot
#
# A dense periodic packing of silt-sized spheres (seed 003's contact parameters: linear
# contacts with Y = 50 MPa, P = kt/kn = 0.5, local friction 30°) is compacted to an isotropic
# stress, wetted with exact (tabulated Young-Laplace) bridges at one suction, and sheared in
# triaxial compression at constant lateral stress. The same packing is sheared dry for
# comparison. The Love stress splits exactly into a contact part and a capillary part
# (seeds 001, 002, 004): `scene.stress("contact")` + `scene.stress("capillary")`.
#
# **What it checks (last cell).** The split is exact; the capillary part is tensile; and the
# wet sample is stronger than the dry one by about what an effective-stress reading predicts
# for a narrow size distribution: the capillary bridges act like an extra isotropic
# confinement |p_cap| (seed 002 eq. 1 with q_cap ~ 0), so
# q_wet / q_dry - 1 ≈ |p_cap| / σ3.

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
N = 150 if FAST else 1000  # spheres
AXIAL_STRAIN = 0.05 if FAST else 0.15  # end of the triaxial path
CONFINING = 5e3  # sigma3 [Pa]
R_MIN, R_MAX = 40e-6, 60e-6  # radii [m]: a silt (diameters 80-120 um, uniform by mass)
GAMMA = 0.0728  # water [N/m]
SUCTION = 20 * GAMMA / (0.5 * (R_MIN + R_MAX))  # s R / gamma = 20 (seed 003's range): 29 kPa
SEED = 1
# Bounds on (strength gain) / (effective-stress prediction). Fast mode (150 spheres, large
# sample noise) only asks that water strengthens the sample by at least half the prediction.
RATIO_BOUNDS = (0.5, np.inf) if FAST else (0.5, 2.0)
FIG = (
    Path(tempfile.gettempdir()) / "01_quickstart.png"
    if FAST
    else Path("figures") / "01_quickstart.png"
)
t_start = time.perf_counter()

# %% [markdown]
# ## 1. Build: a compacted packing
#
# `wetdem.packing.periodic` places the spheres as a gas, then compacts it by stress servos to
# the target stress (here σ3) until the unbalanced force ratio is below 1e-3. Compaction
# with the grains' own friction gives a medium-loose sample (porosity ~0.44): denser,
# frictionless-compacted samples did not re-consolidate after wetting (the isotropic servo
# stalled with an unbalanced force ratio of 0.05-0.9, reported), so they are not used here.
#
# Sample size: 1000 spheres (full mode) give the peak deviator stress to a few per cent
# (examples/triaxial.py uses the same); 150 (fast mode) only show the trends.

# %%
grains = wd.Material.linear(young=50e6, stiffness_ratio=0.5, friction_angle=np.radians(30))
psd = wd.psd.uniform_by_mass(2 * R_MIN, 2 * R_MAX)
scene, report = wd.packing.periodic(N, psd, grains, stress=CONFINING, seed=SEED)
print(f"{N} spheres, porosity {report.porosity:.3f}, coordination {report.coordination:.2f}")
state = Path(tempfile.mkdtemp()) / "dense.npz"
scene.save(state)  # exact checkpoint: the dry test restarts from it

# %% [markdown]
# ## 2. Wet: exact bridges at one suction
#
# `Water("young_laplace_table", ...)` interpolates tables of the exact Young-Laplace
# solution (errors ~1e-4, benchmarks/CAPILLARY_RESULTS.md). On the wetting path bridges form
# only where grains touch (seed 003). The sample is then re-consolidated to σ3 because the
# bridges pull the grains together.

# %%
scene.wet(wd.Water("young_laplace_table", suction=SUCTION, path="wetting"))
wd.paths.isotropic(scene, CONFINING)
hyd = scene.hydraulic_state()
p_cap0 = np.trace(scene.stress("capillary")) / 3
print(
    f"suction {SUCTION:.0f} Pa: {hyd['n_bridges']} bridges, Sr = "
    f"{hyd['degree_of_saturation']:.4f}, p_cap = {p_cap0:.0f} Pa (compression positive)"
)

# %% [markdown]
# ## 3. Shear: triaxial compression, wet and dry
#
# Axial compression at inertial number 1e-3 (seed 002), lateral stresses servo-controlled
# at σ3.

# %%
wet = wd.paths.triaxial(scene, CONFINING, axial_strain=AXIAL_STRAIN, progress=False)
dry_scene = wd.Scene.load(state)
dry = wd.paths.triaxial(dry_scene, CONFINING, axial_strain=AXIAL_STRAIN, progress=False)
for name, r in (("wet", wet), ("dry", dry)):
    s = r.summary
    print(
        f"{name}: peak q = {s['peak_deviator']:.0f} Pa at {s['axial_strain_at_peak']:.3f}, "
        f"phi(total) = {s['friction_angle_peak']:.1f} deg, "
        f"phi(contact) = {s['friction_angle_contact_peak']:.1f} deg"
    )

# %% [markdown]
# ## 4. Read the stress split
#
# Each record holds the total Love stress and its contact and capillary parts (compression
# positive). The history is also a pandas DataFrame.

# %%
h = wet.history
df = wet.to_dataframe()
print(
    df[["axial_strain", "deviator", "deviator_contact", "deviator_capillary", "p_capillary"]]
    .iloc[:: max(1, len(df) // 8)]
    .to_string(index=False)
)

# %% [markdown]
# ## 5. Plot

# %%
fig, (a1, a2) = plt.subplots(1, 2, figsize=(9, 3.4))
e = 100 * h["axial_strain"]
a1.plot(100 * dry.history["axial_strain"], dry.history["deviator"] / 1e3, "k", label="dry")
a1.plot(e, h["deviator"] / 1e3, "C0", label="wet, total")
a1.plot(e, h["deviator_contact"] / 1e3, "C0--", label="wet, contact")
a1.plot(e, h["deviator_capillary"] / 1e3, "C0:", label="wet, capillary")
a1.set_xlabel("axial strain [%]")
a1.set_ylabel("deviator q [kPa]")
a1.legend(fontsize=8)
a2.plot(e, h["p_capillary"] / 1e3, "C1")
a2.set_xlabel("axial strain [%]")
a2.set_ylabel("p_cap [kPa]")
a2.set_title(f"Sr = {hyd['degree_of_saturation']:.3f}", fontsize=9)
fig.suptitle(
    f"{N} spheres, σ3 = {CONFINING / 1e3:.0f} kPa, s = {SUCTION / 1e3:.0f} kPa", fontsize=10
)
fig.tight_layout()
FIG.parent.mkdir(parents=True, exist_ok=True)
fig.savefig(FIG, dpi=90)
print(f"saved {FIG}; total run time {time.perf_counter() - t_start:.0f} s")

# %% [markdown]
# ## 6. Check
#
# (1) σ = σ_contact + σ_capillary in every record (to round-off); (2) p_cap < 0 (tension)
# throughout; (3) the strength gain q_wet/q_dry - 1 divided by |p_cap|/σ3 (mean p_cap up to
# the peak) lies in RATIO_BOUNDS: (0.5, 2) in full mode; above 0.5 in fast mode.

# %%
split = np.abs(h["stress"] - h["stress_contact"] - h["stress_capillary"]).max()
assert split <= 1e-9 * np.abs(h["stress"]).max(), split
assert np.all(h["p_capillary"] < 0), h["p_capillary"]
k = int(np.argmax(h["deviator"]))
gain = wet.summary["peak_deviator"] / dry.summary["peak_deviator"] - 1
predicted = -np.mean(h["p_capillary"][: k + 1]) / CONFINING
ratio = gain / predicted
print(f"strength gain {gain:.3f}, effective-stress prediction {predicted:.3f}, ratio {ratio:.2f}")
assert RATIO_BOUNDS[0] < ratio < RATIO_BOUNDS[1], ratio
