# ruff: noqa: E402  (a notebook: imports follow the parameter cell)
# %% [markdown]
# # 8 Stability map: time step, damping, inertial number and sample size
#
# How far can the numerical parameters of a wet triaxial test be pushed before the results
# stop being trustworthy, and where does the integration blow up? Four axes, one at a time,
# around the defaults (time step 0.8 x the 12-neighbour estimate, Cundall damping 0.2,
# inertial number I = 1e-3, seed 002's quasi-static value):
#
# 1. **time step** over the critical one, `dt / dt_c` with `dt_c` the Gershgorin bound of the
#    packed contact network (`Scene.critical_timestep`); where wetdem refuses it (at
#    construction past the two-body limit, or past the network's bound; `SimulationError`
#    during a run when the network stiffens past it) and what happens with
#    `check_stability=False`;
# 2. **local damping** alpha;
# 3. **inertial number** I (strain rate);
# 4. **sample size** N (spread between packings of different seeds).
#
# Measured on each setting: the peak friction angle of the dry sample and the capillary
# cohesion of the wet one (exact bridges at `s R / gamma = 20`), and the cost (wall seconds).
# The cohesion here is the one-confinement estimate `c = (t - s sin(phi_dry)) / cos(phi_dry)`
# on the K_f line (s, t the half sum and half difference of the wet peak principal stresses,
# phi_dry from the dry test of the same packing: the K_f intercept with the dry slope,
# seed 004 eqs. 6, 10 with c' = 0), so that each setting costs two tests, not six.

# %%
import os

FAST = os.environ.get("WETDEM_FAST", "0") == "1"
N = 80 if FAST else 300  # spheres of the sample of axes 1-3
CONFINING = 10e3  # [Pa]
S_STAR = 20.0  # s R / gamma
AXIAL_STRAIN = 0.015 if FAST else 0.03  # dense samples peak below 1 % at I <= 1e-2
DT_FACTORS = [0.5, 0.9] if FAST else [0.2, 0.4, 0.64, 0.9, 1.3]  # dt / dt_c (1.3: check off)
DAMPINGS = [0.0] if FAST else [0.0, 0.05, 0.2, 0.5, 0.8]
INERTIAL = [1e-3, 1e-1] if FAST else [1e-4, 3e-4, 1e-3, 3e-3, 1e-2, 3e-2, 1e-1]
I_REF = INERTIAL[0]  # the reference run: smallest I, default dt and damping
SIZES = [40] if FAST else [100, 200, 400, 800]
SEEDS = [1, 2] if FAST else [1, 2, 3]
BLOWUP_FACTORS = [1.2, 4.0] if FAST else [1.0, 1.2, 1.5, 2.0, 2.5, 4.0]
BLOWUP_STEPS = 3000 if FAST else 10000
FIGURE = None if FAST else "figures/08_stability_map.png"

# %% [markdown]
# Sample size: axes 1-3 use one 300-sphere packing (80 in fast mode) so that the only thing
# that changes is the numerical parameter: the errors are then deterministic differences, not
# sampling noise, and 300 spheres are enough to show them. Axis 4 measures the sampling noise
# itself (3 seeds per size up to 800 spheres): it is what the other errors must be compared
# with.

# %%
import math
import time

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

import wetdem as wd

T_START = time.perf_counter()
GAMMA = 0.0728
GRAINS = wd.Material.linear(young=50e6, stiffness_ratio=0.5, friction_angle=math.radians(30))
PSD = wd.psd.uniform_by_mass(40e-6, 60e-6)
_packings = {}


def packing(n, seed):
    if (n, seed) not in _packings:
        scene, _ = wd.packing.periodic(
            n, PSD, GRAINS, stress=CONFINING, compaction_friction=0.0, seed=seed
        )
        _packings[n, seed] = scene
    return _packings[n, seed]


def rebuilt(base, dt=None, damping=0.2, check=True):
    """A fresh scene on the packed positions with this time step and damping (public
    constructor; the tangential springs restart from zero, hence a short re-equilibration)."""
    scene = wd.Scene(
        base.positions,
        base.radii,
        GRAINS,
        wd.PeriodicCell(base.cell_matrix),
        timestep=dt,
        local_damping=damping,
        check_stability=check,
    )
    return scene


def strength(base, dt=None, damping=0.2, inertial=1e-3, check=True):
    """Dry peak friction angle [deg], wet one-confinement cohesion [Pa], cost [s]."""
    t0 = time.perf_counter()
    out = {}
    for wet in (False, True):
        scene = rebuilt(base, dt, damping, check)
        if wet:
            suction = S_STAR * GAMMA / float(np.mean(scene.radii))
            scene.wet(wd.Water("young_laplace_table", suction=suction))
        try:
            wd.paths.isotropic(scene, CONFINING, inertial_number=1e-4, max_steps=40_000)
        except wd.paths.ConvergenceError:
            pass  # a damping-free sample may not settle below the tolerance: go on anyway
        r = wd.paths.triaxial(
            scene, CONFINING, axial_strain=AXIAL_STRAIN, inertial_number=inertial, progress=False
        )
        h = r.history
        k = int(np.argmax(h["deviator"]))
        sig = h["stress"][k]
        s1, s3 = sig[2, 2], 0.5 * (sig[0, 0] + sig[1, 1])
        if not wet:
            phi = math.asin((s1 - s3) / (s1 + s3))
            out["phi"] = math.degrees(phi)
        else:
            s, t = 0.5 * (s1 + s3), 0.5 * (s1 - s3)
            out["c"] = (t - s * math.sin(phi)) / math.cos(phi)
        out["steps"] = out.get("steps", 0) + r.summary["steps"]
    out["seconds"] = time.perf_counter() - t0
    return out


base = packing(N, 1)
dt_c = base.critical_timestep()
dt_2body = wd.estimate_timestep(base.radii, GRAINS, coordination=1)
dt_default = rebuilt(base).timestep
print(f"{N} spheres: dt_c (Gershgorin, packed network) = {dt_c:.3e} s")
print(f"two-body limit {dt_2body:.3e} s = {dt_2body / dt_c:.2f} dt_c")
print(f"default time step {dt_default:.3e} s = {dt_default / dt_c:.2f} dt_c")

# %% [markdown]
# ## Where wetdem refuses a time step, and where the integration blows up

# %%
refusals = {}
try:  # past the two-body limit: refused at construction
    rebuilt(base, 1.05 * dt_2body)
    refusals["two_body"] = None
except ValueError as e:
    refusals["two_body"] = str(e)
try:  # between dt_c and the two-body limit, on a packed network: refused at construction
    rebuilt(base, 0.5 * (dt_c + dt_2body))
    refusals["network"] = None
except ValueError as e:
    refusals["network"] = str(e)
try:  # the same time step on a gas (no contact yet): accepted, then stopped when the network
    # stiffens past it during compaction
    wd.packing.periodic(N, PSD, GRAINS, stress=CONFINING, seed=5, timestep=0.9 * dt_2body)
    refusals["run"] = None
except wd.SimulationError as e:
    refusals["run"] = str(e)
for k, v in refusals.items():
    print(f"{k}: {v}")

blowup = []
for damping in (0.0, 0.2):
    for f in BLOWUP_FACTORS:
        dt = min(f * dt_c, 0.999 * dt_2body)
        scene = rebuilt(base, dt, damping, check=False)
        for k in range(3):
            scene.set_stress_target(k, CONFINING, gain=1e-3, max_rate=1e-3)  # walls held
        row = {"damping": damping, "factor": dt / dt_c}
        try:
            scene.run(BLOWUP_STEPS, chunk=500)
            err = float(np.max(np.abs(np.diag(scene.stress()) / CONFINING - 1)))
            row.update(status="ran", stress_error=err, ufr=scene.unbalanced_force_ratio())
        except wd.SimulationError as e:
            row.update(status=f"SimulationError at step {e.step}: {e.reason[:40]}")
        blowup.append(row)
        print(row)

# %% [markdown]
# ## Accuracy and cost along the four axes

# %%
ref = strength(base, inertial=I_REF)
print(
    f"reference (I = {I_REF:g}): phi = {ref['phi']:.2f} deg, c = {ref['c']:.0f} Pa, "
    f"{ref['seconds']:.1f} s"
)
axis_dt = []
for f in DT_FACTORS:
    axis_dt.append({"x": f, **strength(base, dt=f * dt_c, check=f <= 1.0)})
axis_damping = [{"x": a, **strength(base, damping=a)} for a in DAMPINGS]
axis_i = [{"x": i, **(strength(base, inertial=i) if i != I_REF else ref)} for i in INERTIAL]
axis_n = []
for n in SIZES:
    for seed in SEEDS:
        axis_n.append({"x": n, "seed": seed, **strength(packing(n, seed))})
    _packings.clear()
print(f"all runs done, {time.perf_counter() - T_START:.0f} s")


def table(name, rows, against):
    print(f"\n{name}: x, phi [deg], d phi [deg], c [Pa], d c / c [%], steps, seconds")
    for r in rows:
        dphi = r["phi"] - against["phi"]
        dc = 100 * (r["c"] - against["c"]) / against["c"]
        print(
            f"  {r['x']:<8g} {r['phi']:6.2f} {dphi:+6.2f} {r['c']:7.0f} {dc:+7.1f} "
            f"{r['steps']:8d} {r['seconds']:7.1f}"
        )


table("time step dt/dt_c (I = 1e-3; against the smallest dt)", axis_dt, axis_dt[0])
table(f"damping alpha (I = 1e-3; against the reference I = {I_REF:g})", axis_damping, ref)
table("inertial number (against the reference)", axis_i, ref)
print("\nsample size: N, mean phi, std phi [deg], mean c, std c [Pa], mean seconds")
size_stats = []
for n in SIZES:
    rs = [r for r in axis_n if r["x"] == n]
    ph, cc = np.array([r["phi"] for r in rs]), np.array([r["c"] for r in rs])
    st = {
        "n": n,
        "phi": ph.mean(),
        "phi_std": ph.std(ddof=1),
        "c": cc.mean(),
        "c_std": cc.std(ddof=1),
        "seconds": np.mean([r["seconds"] for r in rs]),
    }
    size_stats.append(st)
    print(
        f"  {n:<6d} {st['phi']:6.2f} {st['phi_std']:5.2f} {st['c']:7.0f} {st['c_std']:6.0f} "
        f"{st['seconds']:6.1f}"
    )

# %%
fig, axes = plt.subplots(1, 4, figsize=(13, 3.3))
panels = [
    (axes[0], axis_dt, axis_dt[0], "dt / dt_c", False),
    (axes[1], axis_damping, ref, "local damping alpha", False),
    (axes[2], axis_i, ref, "inertial number I", True),
]
for ax, rows, against, label, logx in panels:
    x = [r["x"] for r in rows]
    dphi = [r["phi"] - against["phi"] for r in rows]
    dc = [100 * (r["c"] - against["c"]) / against["c"] for r in rows]
    ax.plot(x, dphi, "o-", label="d phi [deg]")
    ax.plot(x, np.array(dc) / 10, "s--", label="d c / c [10 %]")
    ax.axhspan(-1, 1, color="0.9", zorder=0)
    ax.set_xlabel(label)
    if logx:
        ax.set_xscale("log")
    ax2 = ax.twinx()
    ax2.plot(x, [r["seconds"] for r in rows], "k:", lw=0.8)
    ax2.set_ylabel("cost [s]", fontsize=7)
    ax2.tick_params(labelsize=7)
axes[0].legend(fontsize=7)
axes[0].axvline(1.0, color="r", lw=0.8)
axes[0].set_ylabel("error")
ax = axes[3]
ns = [s["n"] for s in size_stats]
ax.errorbar(ns, [s["phi"] for s in size_stats], [s["phi_std"] for s in size_stats], fmt="o-")
ax.set_xscale("log")
ax.set_xlabel("spheres N")
ax.set_ylabel("peak phi [deg] (seed spread)")
ax2 = ax.twinx()
ax2.errorbar(
    ns,
    [s["c"] / 1e3 for s in size_stats],
    [s["c_std"] / 1e3 for s in size_stats],
    fmt="s--",
    color="C1",
)
ax2.set_ylabel("c [kPa]", color="C1")
fig.suptitle("grey band: |d phi| < 1 deg and |d c / c| < 10 %", fontsize=8)
fig.tight_layout()
if FIGURE:
    fig.savefig(FIGURE, dpi=80)
print(f"run time {time.perf_counter() - T_START:.0f} s")

# %% [markdown]
# ## The checks
#
# * a time step past the two-body limit is refused at construction, one past the packed
#   network's bound too, and one that the network outgrows during compaction stops the run
#   with `SimulationError`;
# * with `check_stability=False`, up to 1.2 dt_c the sample stays in equilibrium (the
#   Gershgorin bound is conservative); from 2.5 dt_c on (the time step capped just below the
#   two-body limit, 2.7 dt_c) a damped run blows up and is stopped (runaway displacement),
#   an undamped one is stopped or, worse, runs on far from equilibrium (stress error > 10 %):
#   past the bound nothing guarantees that a wrong run announces itself;
# * (full mode) at the defaults (dt = 0.8 x the 12-neighbour estimate, alpha = 0.2,
#   I = 1e-3) the dry peak friction angle is within 1 degree and the cohesion within 10 % of
#   the reference at the smallest inertial number, each allowance widened by twice the
#   seed-to-seed spread measured at about the same N (a 300-sphere sample is chaotic: any
#   change of a parameter moves the peak by about that spread);
# * at I = 0.1 the test is no longer quasi-static: the peak friction angle is more than
#   1 degree above the reference (inertia adds strength, the mu(I) rheology).

# %%
assert refusals["two_body"] and "two-body" in refusals["two_body"]
assert refusals["network"] and "Gershgorin" in refusals["network"]
assert refusals["run"] is not None
safe = [r for r in blowup if r["factor"] <= 1.2]
assert safe and all(r["status"] == "ran" and r["stress_error"] < 1e-3 for r in safe), safe
worst = [r for r in blowup if r["factor"] >= 2.5]
assert worst, blowup
for r in worst:  # damped: stopped; undamped: stopped or silently far from equilibrium
    stopped = r["status"].startswith("SimulationError")
    assert stopped or (r["damping"] == 0.0 and r["stress_error"] > 0.1), r
if not FAST:  # fast mode has no I below the default: its reference is I = 1e-3 itself
    noise = min(size_stats, key=lambda s: abs(s["n"] - N))  # seed spread at about N spheres
    default = next(r for r in axis_i if r["x"] == 1e-3)
    assert abs(default["phi"] - ref["phi"]) < 1.0 + 2 * noise["phi_std"], (default, ref)
    assert abs(default["c"] / ref["c"] - 1) < 0.1 + 2 * noise["c_std"] / noise["c"]
fastest = next(r for r in axis_i if r["x"] == 1e-1)
assert fastest["phi"] - ref["phi"] > 1.0, (fastest, ref)
print("all checks passed")
