# ruff: noqa: E402  (a notebook: imports follow the parameter cell)
# %% [markdown]
# # 7 Polydispersity and the effective stress
#
# Seed 002 (Cantor, Azema, Ovalle 2024; figs. 1-3): triaxial tests on samples of size span
# `S = (dmax - dmin) / (dmax + dmin)` from 0 to 0.9, dry, with a constant attractive force
# (`constant` law: f0 within delta_max) and with an exponential wet law (`richefeu`, water
# content 3 %, seed 002's "wet" law), Mohr-Coulomb fits `q = mu p + C` of the steady state
# (epsilon in [0.35, 0.5]) over six confinements. The seed reports:
#
# * fig. 1: the friction of the wet law stays that of the dry material at every S; the
#   constant-force law gains friction past S ~ 0.4; cohesion grows with S for both;
# * fig. 2: `p_cap` and `q_cap` grow in magnitude with S;
# * fig. 3: eq. (1), `c / tan(phi_dry) = q_cap / mu_dry - p_cap` (effective stress = contact
#   stress), matches the measured cohesion up to S = 0.4 and drifts away beyond.
#
# Here: S in {0, 0.3, 0.6}, three confinements, the steady state averaged over epsilon in
# [0.2, 0.3]. Seed 002 uses contact dynamics (rigid grains), friction 0.4, I = 1e-3, 6
# confinements; see the sample-size note for what is scaled down and why.

# %%
import os

FAST = os.environ.get("WETDEM_FAST", "0") == "1"
N = 150 if FAST else 1000  # spheres per sample
SPANS = [0.0, 0.4] if FAST else [0.0, 0.3, 0.6]
CONFINEMENTS = [5e3, 20e3] if FAST else [5e3, 10e3, 20e3]  # sigma3 [Pa]
AXIAL_STRAIN = 0.1 if FAST else 0.3
WINDOW = (0.06, 0.1) if FAST else (0.2, 0.3)  # steady-state window of axial strain
INERTIAL = 1e-2  # see the note below
D_MEAN = 50e-6  # number-mean diameter [m] at every S
WATER_CONTENT = 0.03  # richefeu law (seed 002)
SEED = 1
FIGURE = None if FAST else "figures/07_polydispersity_effective_stress.png"

# %% [markdown]
# Sample size and rate: 1000 spheres (seed 002: several thousand) at S up to 0.6
# (dmax/dmin = 4; S = 0.9 means dmax/dmin = 19, whose smallest grains set a time step 19
# times smaller, and 1000 spheres would hold only a handful of large ones). 500 spheres were
# too few at S = 0.6: the periodic cell, compressed by 30 %, became narrower than twice the
# largest interaction distance and wetdem stopped the test. The inertial
# number is 1e-2, ten times seed 002's, to fit the machine: notebook 8 measures what this
# costs at the peak (+1.3 degrees of friction angle on 300 spheres; the steady state's
# sensitivity was not measured). The steady state is averaged over epsilon 0.2-0.3 instead
# of seed 002's 0.35-0.5, also for cost; the largest standard deviation of q over the
# window is printed (about 10 % of q). Three confinements
# give a fit with one degree of freedom; the cohesion's uncertainty is the fit's residual
# (printed). This resolves trends of several tens of percent, not seed 002's few percent.

# %%
import math
import time

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

import wetdem as wd
from wetdem import analysis

T_START = time.perf_counter()
GAMMA = 0.0728
GRAINS = wd.Material.linear(young=50e6, stiffness_ratio=0.5, friction_angle=math.atan(0.4))
F0 = math.pi * GAMMA * D_MEAN  # constant law: 2 pi gamma R of the mean sphere [N]
DELTA_MAX = 0.05 * D_MEAN  # its reach [m]
LAMBDA = F0 / D_MEAN**2  # seed 002's capillary stress scale [Pa]
print(f"f0 = {F0:.3e} N, lambda = {LAMBDA:.0f} Pa, eta = lambda / p in ", end="")
print([round(LAMBDA / p, 2) for p in CONFINEMENTS], "(seed 002: <= 1.6)")


def law(name):
    if name == "cst":
        return wd.Water("constant", force=F0, max_distance=DELTA_MAX)
    if name == "wet":
        return wd.Water("richefeu", water_content=WATER_CONTENT)
    return None


def steady(span, name, sigma3, base):
    scene = wd.Scene.load(base)
    water = law(name)
    if water is not None:
        scene.wet(water)
    r = wd.paths.triaxial(
        scene, sigma3, axial_strain=AXIAL_STRAIN, inertial_number=INERTIAL, progress=False
    )
    h = r.history
    e = h["axial_strain"]
    out = {"S": span, "law": name, "sigma3": sigma3, "steps": r.summary["steps"]}
    for key in ("p", "q", "p_contact", "q_contact", "p_capillary", "deviator_capillary"):
        mean, std, _ = analysis.steady_state(e, h[key], WINDOW)
        out[key], out[key + "_std"] = float(mean), float(std)
    out["curve"] = (e.copy(), h["q"].copy() / h["p"].copy())
    return out


runs = []
for span in SPANS:
    psd = wd.psd.from_size_span(span, d_mean=D_MEAN)
    scene, rep = wd.packing.periodic(
        N, psd, GRAINS, stress=CONFINEMENTS[len(CONFINEMENTS) // 2], seed=SEED
    )
    base = f"/tmp/nb07_S{span}_{os.getpid()}.npz"
    scene.save(base)
    print(f"S = {span}: porosity {rep.porosity:.3f}, {time.perf_counter() - T_START:.0f} s")
    for name in ("dry", "cst", "wet"):
        for s3 in CONFINEMENTS:
            runs.append(steady(span, name, s3, base))
    os.remove(base)
print(
    f"{len(runs)} tests, {sum(r['steps'] for r in runs)} steps, "
    f"{time.perf_counter() - T_START:.0f} s"
)

# %% [markdown]
# ## Mohr-Coulomb fits and eq. (1)

# %%
rows = []
for span in SPANS:
    row = {"S": span}
    for name in ("dry", "cst", "wet"):
        sel = [r for r in runs if r["S"] == span and r["law"] == name]
        fit = analysis.mohr_coulomb_pq([r["p"] for r in sel], [r["q"] for r in sel])
        row[name] = fit
        if name == "wet":
            fc = analysis.mohr_coulomb_pq(
                [r["p_contact"] for r in sel], [r["q_contact"] for r in sel]
            )
            row["cont"] = fc
            row["p_cap"] = float(np.mean([r["p_capillary"] for r in sel]))
            row["q_cap"] = float(np.mean([r["deviator_capillary"] for r in sel]))
    dry_sel = [r for r in runs if r["S"] == span and r["law"] == "dry"]
    row["mu_dry"] = float(np.mean([r["q"] / r["p"] for r in dry_sel]))
    row["c_eq1"] = float(
        analysis.effective_stress_cohesion(row["q_cap"], row["p_cap"], row["mu_dry"])
    )
    rows.append(row)

print(
    "S     sin(phi): dry   cst    wet    cont   | c [Pa]: dry   cst    wet   eq.(1) | "
    "p_cap  q_cap [Pa]"
)
for r in rows:
    print(
        f"{r['S']:<5g}          {math.sin(r['dry'].phi):.3f}  {math.sin(r['cst'].phi):.3f}  "
        f"{math.sin(r['wet'].phi):.3f}  {math.sin(r['cont'].phi):.3f}  |  "
        f"{r['dry'].c:6.0f} {r['cst'].c:6.0f} {r['wet'].c:6.0f} {r['c_eq1']:6.0f} | "
        f"{r['p_cap']:6.0f} {r['q_cap']:6.0f}"
    )
print("fit residuals rms [Pa] (dry, cst, wet):")
for r in rows:
    print(f"  S = {r['S']}: {r['dry'].rms:.0f}, {r['cst'].rms:.0f}, {r['wet'].rms:.0f}")
print("largest steady-state std of q / q:", f"{max(r['q_std'] / r['q'] for r in runs):.3f}")

# %%
fig, axes = plt.subplots(1, 3, figsize=(11.5, 3.4))
s = [r["S"] for r in rows]
ax = axes[0]
for name, m in (("dry", "ko-"), ("cst", "g^-"), ("wet", "rs-"), ("cont", "x--")):
    ax.plot(s, [math.sin(r[name].phi) for r in rows], m, label=name)
ax.set_xlabel("size span S")
ax.set_ylabel("sin(phi)")
ax.set_title("friction (seed 002 fig. 1)")
ax.legend(fontsize=7)
ax = axes[1]
ax.plot(s, [-r["p_cap"] / LAMBDA for r in rows], "o-", label="-p_cap / lambda")
ax.plot(s, [r["q_cap"] / LAMBDA for r in rows], "s-", label="q_cap / lambda")
ax.set_xlabel("size span S")
ax.set_title("capillary stress, wet law (fig. 2)")
ax.legend(fontsize=7)
ax = axes[2]
ax.plot(s, [r["wet"].c / LAMBDA for r in rows], "rs-", label="c measured (wet)")
ax.plot(s, [r["c_eq1"] / LAMBDA for r in rows], "bo--", label="c from eq. (1)")
ax.plot(s, [r["cst"].c / LAMBDA for r in rows], "g^:", label="c measured (cst)")
ax.set_xlabel("size span S")
ax.set_ylabel("c / lambda")
ax.set_title("cohesion and its prediction (fig. 3)")
ax.legend(fontsize=7)
fig.tight_layout()
if FIGURE:
    fig.savefig(FIGURE, dpi=85)
print(f"run time {time.perf_counter() - T_START:.0f} s")

# %% [markdown]
# ## The checks
#
# * the wet (exponential) law keeps the dry friction: |sin(phi_wet) - sin(phi_dry)| < 0.05
#   at every S (seed 002 fig. 1; 0.08 in fast mode, 150 spheres);
# * both attractive laws give a clear cohesion (above 5 % of lambda) at every S;
# * at S = 0, eq. (1) predicts the measured wet cohesion within 35 % (seed 002 fig. 3: the
#   match holds for S <= 0.4; 60 % in fast mode).

# %%
tol_sin = 0.08 if FAST else 0.05
for r in rows:
    assert abs(math.sin(r["wet"].phi) - math.sin(r["dry"].phi)) < tol_sin, r["S"]
    assert r["wet"].c > 0.05 * LAMBDA and r["cst"].c > 0.05 * LAMBDA, r["S"]
mono = rows[0]
assert abs(mono["c_eq1"] / mono["wet"].c - 1) < (0.6 if FAST else 0.35), (
    mono["c_eq1"],
    mono["wet"].c,
)
print("all checks passed")
