# ruff: noqa: E402  (a notebook: imports follow the parameter cell)
# %% [markdown]
# # 6 Wetting-drying cycles and type A / type B probes
#
# Seed 001 (figs. 4, 5, 7): a loose sample, made by compacting with suction on (the bridges
# hold an open structure), is wetted under a constant isotropic external stress (imbibition
# A-B, suction 30 -> 10 kPa), dried (drainage B-C, 10 -> 30 kPa) and wetted again (C-D). The
# seed reports a volumetric collapse on the first wetting and a reversible response on the
# next cycles. From state D, two small isotropic increments of the same *contact* stress are
# applied: type A by the boundary stress at constant suction, type B by the suction at
# constant boundary stress (`wetdem.paths.probe`). The seed finds different volumetric
# responses (fig. 5) and different distributions of the normalised normal contact
# displacement dUn* (fig. 7: type A spread around one value, type B with two peaks near 0
# and 5), `wetdem.analysis.interactions_normal_displacement`.

# %%
import os

FAST = os.environ.get("WETDEM_FAST", "0") == "1"
N = 150 if FAST else 1000  # spheres
STRESS = 2.5e3  # isotropic external (total) stress [Pa], held throughout
SUCTION_A = 30e3  # suction during compaction and at state A [Pa] (seed 001)
IMBIBITION = [20e3, 10e3]  # A-B
DRAINAGE = [20e3, 30e3]  # B-C
REIMBIBITION = [20e3, 10e3]  # C-D
PROBE_SUCTION = 5e3  # type B: suction increment from D [Pa] (drying: contact stress rises)
D_MIN, D_MAX = 80e-6, 120e-6  # diameters [m], uniform by mass (s R / gamma = 7-21)
SEED = 1  # the sample whose state D is probed and plotted
# the cycle is run on these samples too: whether one small sample re-collapses on the second
# imbibition is a matter of its realisation (see the checks), so the checks count samples
SEEDS = [1, 2, 3, 4, 5, 6, 7]
# seed 001's bridges form at contacts only, whatever the direction of the suction change:
# "keep" the wetting creation rule. ("auto" would switch to seed 003's drying rule on
# drainage, bridges wherever one can: on a 150-sphere loose sample that made the drainage
# B-C compact it by 3 %, ten times the first collapse, measured once.)
CREATION = "keep"
FIGURE = None if FAST else "figures/06_wetting_drying_cycles.png"

# %% [markdown]
# Sample size: 1000 spheres (seed 001: 10 000). The volumetric strains of a cycle are of the
# order of 1e-4 and the probes' of 1e-5; a 1000-sphere periodic sample resolves them because
# every stage is run to equilibrium (unbalanced force ratio below 1e-4 and boundary stress
# within 0.05 % for the probes), so the strain is not servo noise. 1000 spheres give about
# 2500 contacts for the dUn* histograms; a finer histogram shape (seed 001's two peaks)
# would need the seed's size. The cycle is run on seven samples (`SEEDS`, each compacted
# with suction), the probes on the first.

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
GRAINS = wd.Material.linear(young=50e6, stiffness_ratio=0.5, friction_angle=math.radians(30))
PSD = wd.psd.uniform_by_mass(D_MIN, D_MAX)
WORK = Path(tempfile.mkdtemp(prefix="nb06_"))

water = wd.Water("young_laplace_table", suction=SUCTION_A, path="wetting")
loose, rep = wd.packing.periodic(N, PSD, GRAINS, stress=STRESS, water=water, seed=SEED)
_, rep_dry = wd.packing.periodic(N, PSD, GRAINS, stress=STRESS, seed=SEED)
print(f"compacted with suction {SUCTION_A / 1e3:.0f} kPa: porosity {rep.porosity:.4f}")
print(f"the same gas compacted dry:          porosity {rep_dry.porosity:.4f}")
print(f"state A: {loose.hydraulic_state()}")

# %% [markdown]
# ## The cycles (suction path at constant external stress)


# %%
def run_cycle(scene):
    """Imbibition A-B, drainage B-C, imbibition C-D at constant external stress."""
    return wd.paths.suction_path(
        scene,
        IMBIBITION + DRAINAGE + REIMBIBITION,
        stress=STRESS,
        creation=CREATION,
        tolerance=1e-4,
        progress=False,
    )


n_a, n_b = 0, len(IMBIBITION)
n_c, n_d = n_b + len(DRAINAGE), n_b + len(DRAINAGE) + len(REIMBIBITION)


def increments(history):
    """Volumetric strain increments (A-B, B-C, C-D) of one cycle."""
    e = history["volumetric_strain"]
    return e[n_b] - e[n_a], e[n_c] - e[n_b], e[n_d] - e[n_c]


cycle = run_cycle(loose)
h = cycle.history
print(f"unconverged stages: {cycle.summary['unconverged_stages']}")
print("stage  suction [kPa]  Sr       eps_v        p_contact [Pa]  p_cap [Pa]")
for k in range(len(h)):
    print(
        f"{h['stage'][k]:>5d}  {h['suction'][k] / 1e3:>12.0f}  {h['degree_of_saturation'][k]:.4f}"
        f"  {h['volumetric_strain'][k]:+.3e}  {h['p_contact'][k]:>14.1f}  "
        f"{h['p_capillary'][k]:>10.1f}"
    )
eps = h["volumetric_strain"]
d_ab, d_bc, d_cd = increments(h)
print(f"eps_v increments: A-B {d_ab:+.3e}, B-C {d_bc:+.3e}, C-D {d_cd:+.3e}")

# the same cycle on the other samples (each compacted with suction as above)
by_seed = {SEED: (d_ab, d_bc, d_cd)}
for seed in SEEDS:
    if seed not in by_seed:
        sample, _ = wd.packing.periodic(N, PSD, GRAINS, stress=STRESS, water=water, seed=seed)
        by_seed[seed] = increments(run_cycle(sample).history)
print("seed  eps_v A-B   B-C         C-D         |C-D| / A-B")
for seed, (ab, bc, cd) in by_seed.items():
    print(f"{seed:>4d}  {ab:+.3e}  {bc:+.3e}  {cd:+.3e}  {abs(cd) / ab:.3f}")
print(f"pendular check at D: {loose.pendular_state(warn=False)}")
state_d = WORK / "D.npz"
loose.save(state_d)

# %% [markdown]
# ## Probes from state D: type B (suction) then type A (boundary stress) with the same
# contact-stress increment

# %%
probe_b = wd.paths.probe(
    wd.Scene.load(state_d), STRESS, suction_increment=PROBE_SUCTION, stress_tol=5e-4
)
hb = probe_b.history
dp_contact = float(hb["p_contact"][-1] - hb["p_contact"][0])
probe_a = wd.paths.probe(
    wd.Scene.load(state_d), STRESS, stress_increment=dp_contact, stress_tol=5e-4
)
ha = probe_a.history
dp_contact_a = float(ha["p_contact"][-1] - ha["p_contact"][0])
dun = {}
for name, pr in (("A", probe_a), ("B", probe_b)):
    x = pr.extra
    d, _ = analysis.interactions_normal_displacement(
        x["interactions_before"], x["interactions_after"], x["strain_increment"]
    )
    dun[name] = d
    q = np.percentile(d, [10, 25, 50, 75, 90])
    print(
        f"type {name}: d p_contact = {np.ptp(pr.history['p_contact'][[0, -1]]):.1f} Pa, "
        f"d eps_v = {pr.summary['volumetric_strain_increment']:+.3e}, {len(d)} contacts, "
        f"dUn* deciles 10/25/50/75/90 % = {np.round(q, 2).tolist()}"
    )
stiff_a = dp_contact_a / probe_a.summary["volumetric_strain_increment"]
stiff_b = dp_contact / probe_b.summary["volumetric_strain_increment"]
print(
    f"bulk modulus on the contact stress: type A {stiff_a / 1e6:.1f} MPa, B {stiff_b / 1e6:.1f} MPa"
)


def ks_distance(a, b):
    """Two-sample Kolmogorov-Smirnov statistic (largest gap between the empirical CDFs)."""
    grid = np.sort(np.concatenate([a, b]))
    fa = np.searchsorted(np.sort(a), grid, side="right") / len(a)
    fb = np.searchsorted(np.sort(b), grid, side="right") / len(b)
    return float(np.max(np.abs(fa - fb)))


ks = ks_distance(dun["A"], dun["B"])
print(f"KS distance between the dUn* distributions of A and B: {ks:.3f}")

# %%
fig, axes = plt.subplots(1, 2, figsize=(9, 3.4))
ax = axes[0]
pc = h["p_contact"] / 1e3
ax.plot(pc[: n_b + 1], 1e3 * eps[: n_b + 1], "o-", label="A-B imbibition")
ax.plot(pc[n_b : n_c + 1], 1e3 * eps[n_b : n_c + 1], "s--", label="B-C drainage")
ax.plot(pc[n_c : n_d + 1], 1e3 * eps[n_c : n_d + 1], "^:", label="C-D imbibition")
ax.set_xlabel("contact stress p_cont [kPa]")
ax.set_ylabel("volumetric strain [1e-3] (compression > 0)")
ax.set_title(f"cycles at {STRESS / 1e3:.1f} kPa external stress")
ax.legend(fontsize=7)
ax = axes[1]
bins = np.linspace(-3, 6, 46)
for name in ("A", "B"):
    ax.hist(dun[name], bins=bins, histtype="step", density=True, label=f"type {name}")
ax.set_xlabel("dUn*")
ax.set_ylabel("density")
ax.set_title("normal contact displacement, probes from D")
ax.legend(fontsize=7)
fig.tight_layout()
if FIGURE:
    fig.savefig(FIGURE, dpi=90)
print(f"run time {time.perf_counter() - T_START:.0f} s")

# %% [markdown]
# ## The checks
#
# * compaction with suction gives a looser sample than dry compaction (seed 001);
# * the first imbibition compacts every sample (collapse, eps_v > 0), and in most samples the
#   second one (C-D) changes the volume by less than 30 % of the first: the first cycle is
#   irreversible, the next ones nearly reversible (seed 001 fig. 4). The check counts the
#   samples of `SEEDS`: more than half must be nearly reversible. One sample alone is not a
#   test of this. Of 48 cycles run while writing it (samples 1-6 at 150, 300, 500 and 1000
#   spheres, each with two builds whose bits differ at round-off), 6 re-collapsed on the
#   second imbibition by 30 % or more of the first, at every size, and which samples did so
#   changed with the build's rounding. At that rate (1 in 8), four or more of 7 samples fail
#   together with a probability of about 0.6 %;
# * for the same contact-stress increment, types A and B give different volumetric strains
#   (bulk moduli differ by more than 20 %, seed 001 fig. 5) and different dUn*
#   distributions (KS distance above 0.1; 0.05 in fast mode, 150 spheres).

# %%
assert rep.porosity > rep_dry.porosity + 0.01, (rep.porosity, rep_dry.porosity)
assert all(ab > 0 for ab, _, _ in by_seed.values()), by_seed
reversible = [abs(cd) < 0.3 * ab for ab, _, cd in by_seed.values()]
assert sum(reversible) > len(reversible) / 2, by_seed
assert abs(stiff_a / stiff_b - 1) > 0.2, (stiff_a, stiff_b)
assert ks > (0.05 if FAST else 0.1), ks
print("all checks passed")
