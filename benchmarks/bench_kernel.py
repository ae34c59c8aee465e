"""Kernel throughput and scaling of wetdem on fixed, seeded scenes (the benchmark issue, 7).

Usage::

    python benchmarks/bench_kernel.py [--scenes dry10k,wet10k] [--steps 1000] [--repeats 3]
    python benchmarks/bench_kernel.py --scenes dry100k,wet100k,poly10k --steps 300
    python benchmarks/bench_kernel.py --solution   # 10k wet triaxial to 20 %, 2 threads
    python benchmarks/bench_kernel.py --fingerprint  # state hash after a fixed run (1, 2 threads)

Scenes (linear law Y = 50 MPa, P = 0.5, 30 degrees; local damping 0.2; periodic cell compacted
without friction to 10 kPa, friction then restored and re-equilibrated; triaxial strain on z at
inertial number 1e-3 with the lateral stresses servoed to 10 kPa):

- ``dry10k``: 10 000 spheres, diameters uniform by mass in [1, 3] mm (dmax/dmin = 3).
- ``wet10k``: the same packing with bridges of the tabulated exact law
  (``young_laplace_table``), drying path, suction s = 20 gamma / R_mean, i.e.
  s (R1 + R2) / (2 gamma) = 20 for two spheres of the number-mean radius.
- ``dry100k``, ``wet100k``: 100 000 spheres, the compacted 10 000-sphere cell tiled 5 x 2 x 1
  (a tiling of a periodic cell is itself a periodic packing), put in Z-order, then 500 steps
  under the stress servo.
- ``poly10k``: 10 000 spheres, size span S = 0.9 (dmax/dmin = 19, uniform by mass, same number
  mean diameter as dry10k), dry.

Every packing is in Z-order (``wetdem.packing.spatial_order``; the packings of
``wetdem.packing`` come so). Compacted packings are cached in ``benchmarks/.cache`` (or
``$WETDEM_BENCH_CACHE``; Scene.save/load are exact) so repeated runs do not recompact. Other
sizes (``dry500``) are compacted the same way: tests/test_benchmarks.py runs the drivers on
them to check that they work, not to time anything. Timings on the shared machines
here are noisy: thread counts are interleaved and medians and ratios are reported, and the
speed-up from 1 to 2 threads is measured once more as many short 1-thread/2-thread pairs run
back to back in alternating order (``--pairs``; its distribution is printed). Each
scene's peak memory is measured in a fresh subprocess (VmHWM before and after building the
scene and running 100 steps).
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import re
import statistics
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

import wetdem as wd

sys.path.insert(0, str(Path(__file__).resolve().parent / "probe"))
import vcpu  # noqa: E402

CACHE = Path(__file__).resolve().parent / ".cache"
D_MIN, D_MAX = 1e-3, 3e-3
STRESS = 10e3
GAMMA = 0.0728
INERTIAL = 1e-3
DENSITY = 2650.0


def material():
    return wd.Material.linear(young=50e6, stiffness_ratio=0.5, friction_angle=np.radians(30))


def psd_of(kind):
    if kind == "poly":
        base = wd.psd.uniform_by_mass(D_MIN, D_MAX)
        return wd.psd.from_size_span(0.9, d_mean=base.d_mean)
    return wd.psd.uniform_by_mass(D_MIN, D_MAX)


def mean_diameter():
    return wd.psd.uniform_by_mass(D_MIN, D_MAX).d_mean


def suction(d_mean=None):
    return 20.0 * GAMMA / (0.5 * (d_mean or mean_diameter()))


def water(d_mean=None):
    return wd.Water("young_laplace_table", suction=suction(d_mean), path="drying")


def strain_rate(d_mean=None):
    return INERTIAL / ((d_mean or mean_diameter()) * np.sqrt(DENSITY / STRESS))


def _compact(n, kind, seed=1, solid_fraction=0.2):
    scene, rep = wd.packing.periodic(
        n, psd_of(kind), material(), stress=STRESS, compaction_friction=0.0, seed=seed,
        tolerance=1e-2, solid_fraction=solid_fraction,
    )  # fmt: skip
    return scene, rep


def _tile(scene, reps=(5, 2, 1)):
    """Periodic images of a periodic packing: reps[0] x reps[1] x reps[2] copies of the cell in
    a cell that many times as long along each cell vector (itself a periodic packing)."""
    h = np.array(scene._core.cell_matrix)
    x, r = np.array(scene.positions), np.array(scene.radii)
    vel = np.array(scene.velocities)
    xs, rs, vs = [], [], []
    for i in range(reps[0]):
        for j in range(reps[1]):
            for k in range(reps[2]):
                xs.append(x + h @ np.array([i, j, k], float))
                rs.append(r)
                vs.append(vel)
    hh = h * np.array(reps, float)  # column q of h scaled by reps[q]
    dom = wd.PeriodicCell(hh)
    pos = np.concatenate(xs)
    s = dom.fractional(pos)
    pos = (s - np.floor(s)) @ hh.T
    o = wd.packing.spatial_order(pos, dom)  # as the packings of wetdem.packing are
    out = wd.Scene(pos[o], np.concatenate(rs)[o], scene.material, dom, local_damping=0.2)
    out.set_velocities(np.concatenate(vs)[o])
    return out


def in_spatial_order(scene):
    """The packing with its spheres in Z-order (a packing cached before wetdem.packing
    returned them so); velocities kept, contact springs restart from zero."""
    return _tile(scene, (1, 1, 1))


def scene_size(name):
    """Spheres of a scene named kind + size: ``dry10k``, ``wet100k``, ``poly10k``; any other
    size (``dry500``) is compacted the same way (the tests' small scenes, not benchmarks)."""
    m = re.fullmatch(r"(dry|wet|poly)(\d+)(k?)", name)
    if m is None:
        raise ValueError(f"unknown scene {name!r}: dry, wet or poly, then the size (dry10k)")
    return int(m[2]) * (1000 if m[3] else 1)


def cache_dir():
    """Where compacted packings are kept (WETDEM_BENCH_CACHE, else benchmarks/.cache)."""
    return Path(os.environ.get("WETDEM_BENCH_CACHE", CACHE))


def cache_path(name):
    kind = "poly" if name.startswith("poly") else "mono"
    return cache_dir() / f"{kind}_{scene_size(name)}.npz"


def packing(name, log=print):
    """The compacted, dry packing of a scene (cached)."""
    path = cache_path(name)
    path.parent.mkdir(parents=True, exist_ok=True)
    if path.exists():
        return wd.Scene.load(path)
    t0 = time.time()
    n = scene_size(name)
    if n == 100_000:
        scene = _tile(packing(re.match("[a-z]+", name)[0] + "10k", log))
        rate = strain_rate()
        for k in range(3):
            scene.set_stress_target(k, STRESS, gain=100 * rate, max_rate=10 * rate)
        scene.run(500)
    else:
        scene, _ = _compact(n, "poly" if name.startswith("poly") else "mono")
    scene.save(path)
    log(f"# built and cached {path.name}: n = {scene.n}, {time.time() - t0:.0f} s")
    return scene


def prepare(name, log=print):
    """The scene under triaxial strain, ready to time."""
    s = packing(name, log)
    s.set_material(material())  # 30 degrees (a compaction cut short may still be frictionless)
    d_mean = 2.0 * float(np.mean(s.radii))  # number mean of this scene's diameters
    if name.startswith("wet"):
        s.wet(water(d_mean))
    rate = strain_rate(d_mean)
    s.set_strain_rate([0, 0, rate])
    for k in (0, 1):
        s.set_stress_target(k, STRESS, gain=100 * rate, max_rate=10 * rate)
    return s


def steal_jiffies():
    """Time the hypervisor gave this VM's CPUs to others since boot [1/100 s] (0 where the
    kernel does not account it): a repeat that coincides with steal is a disturbed one."""
    try:
        with open("/proc/stat") as f:
            return int(f.readline().split()[8])
    except (OSError, IndexError, ValueError):
        return 0


def counts(s):
    inter = s.interactions()
    contacts = int(np.count_nonzero(inter["in_contact"]))
    bridges = int(np.count_nonzero(inter.get("bridge", np.zeros(0, bool))))
    return len(inter["i"]), contacts, bridges


def peak_memory(name):
    """Peak resident memory per particle [B] of building and running a scene, in a fresh
    interpreter: VmHWM after minus VmHWM before building (the packing arrays are read first)."""
    code = f"""
import sys, numpy as np
sys.path.insert(0, {str(Path(__file__).resolve().parent)!r})
import bench_kernel as bk, wetdem as wd
def hwm():
    for line in open('/proc/self/status'):
        if line.startswith('VmHWM'):
            return int(line.split()[1]) * 1024
name = {name!r}
n = bk.scene_size(name)
with np.load(bk.cache_path(name), allow_pickle=False) as z:
    x, r = np.array(z['p_pos']).reshape(-1, 3), np.array(z['p_radius'])
    h = np.array(z['cell_h']).reshape(3, 3)
f = x @ np.linalg.inv(h).T
x = (f - np.floor(f)) @ h.T
before = hwm()
s = wd.Scene(x, r, bk.material(), wd.PeriodicCell(h), local_damping=0.2)
if name.startswith('wet'):
    s.wet(bk.water(2 * r.mean()))
s.set_strain_rate([0, 0, bk.strain_rate(2 * r.mean())])
s._core.run(100)
print((hwm() - before) / n)
"""
    # (not from the repository root, where the source tree would shadow the installed package)
    here = str(Path(__file__).resolve().parent)
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=here)
    if out.returncode != 0:
        return float("nan")
    return float(out.stdout.split()[-1])


def scaling_pairs(s, pairs, steps):
    """Speed-up from 1 to 2 threads as ``pairs`` ratios of two short runs of ``steps`` steps,
    one on each thread count, back to back, in alternating order (1, 2; 2, 1; ...).

    On these shared VMs a vCPU's speed changes within seconds, and not the same for both (a
    dependent chain of additions ran at 2.25 and 1.11 G per second on the two at one moment):
    a ratio of two runs far apart in time, or always taken in the same order, reads that as
    scaling. Short runs side by side, many of them, give the distribution of the ratio.
    Returns the sorted ratios and the times per step [s] of each thread count."""
    ratios, t = [], {1: [], 2: []}
    for i in range(pairs):
        one = {}
        for th in (1, 2) if i % 2 == 0 else (2, 1):
            with wd.num_threads(th):
                t0 = time.perf_counter()
                s._core.run(steps)
                one[th] = (time.perf_counter() - t0) / steps
            if s._core.error:
                raise RuntimeError(s._core.error)
        ratios.append(one[1] / one[2])
        for th in (1, 2):
            t[th].append(one[th])
    return sorted(ratios), t


def search_line(search):
    """The report's line on the neighbour search's cost per rebuild (1 thread), or nothing
    where the timed runs did not rebuild."""
    if not search or search["rebuilds"] == 0:
        return ""
    ms = 1e3 * search["seconds"] / search["rebuilds"]
    return (
        f"  neighbour search (1 thread): {search['rebuilds']} rebuilds, {ms:.2f} ms each (the "
        "steps' displacement checks included)\n"
    )


def time_scene(name, steps, repeats, log=print, pair_runs=0, pair_steps=50):
    """Throughput of scene ``name``: ``repeats`` runs of ``steps`` steps on 1 and on 2 threads;
    then, if ``pair_runs``, that many interleaved pairs of runs (scaling_pairs)."""
    s = prepare(name, log)
    n = s.n
    s._core.run(min(200, steps))  # warm-up (first rebuild, bridges formed)
    s._core.timing = True
    rebuilds0 = int(s._core.rebuilds)
    times = {1: [], 2: []}
    steal = {1: 0, 2: 0}  # over the timed runs [1/100 s]
    cpu = {1: [], 2: []}  # process CPU time: less sensitive than wall time to a loaded machine
    split = []
    # the neighbour search's seconds and rebuilds in the 1-thread runs (its timer also holds
    # each step's displacement check, a few microseconds)
    search = {"seconds": 0.0, "rebuilds": 0}
    for _ in range(repeats):
        for th in (1, 2):
            with wd.num_threads(th):
                t0 = np.array(s._core.timers)
                rb0 = int(s._core.rebuilds)
                st = steal_jiffies()
                t, c = time.perf_counter(), time.process_time()
                s._core.run(steps)
                times[th].append(time.perf_counter() - t)
                cpu[th].append(time.process_time() - c)
                steal[th] += steal_jiffies() - st
                if th == 1:
                    split.append(np.array(s._core.timers) - t0)
                    search["seconds"] += float(split[-1][0])
                    search["rebuilds"] += int(s._core.rebuilds) - rb0
            if s._core.error:
                raise RuntimeError(s._core.error)
    med = {th: statistics.median(v) for th, v in times.items()}
    interleaved = None
    if pair_runs > 0:
        ratios, pt = scaling_pairs(s, pair_runs, pair_steps)
        q = [ratios[0]] * 3
        if len(ratios) > 1:
            q = statistics.quantiles(ratios, n=4, method="inclusive")
        interleaved = {
            "pairs": pair_runs,
            "steps": pair_steps,
            "ratios": ratios,
            "median": statistics.median(ratios),
            "quartiles": [q[0], q[2]],
            # the least disturbed run of each thread count
            "fastest": min(pt[1]) / min(pt[2]),
            "t1_per_step": pt[1],
            "t2_per_step": pt[2],
        }
    pairs, contacts, bridges = counts(s)
    sp = np.median(np.array(split), axis=0)
    sp = sp / sp.sum()
    r = {
        "scene": name,
        "n": n,
        "steps": steps,
        "repeats": repeats,
        "pairs": pairs,
        "contacts": contacts,
        "bridges": bridges,
        # neighbour-list builds during the timed runs (the scene's own counter also holds
        # those of the compaction, restored from the cached packing)
        "rebuilds": int(s._core.rebuilds) - rebuilds0,
        "steal_s": {th: v / 100 for th, v in steal.items()},
        "t1": med[1],
        "t2": med[2],
        "psps1": n * steps / med[1],
        "psps2_per_core": n * steps / med[2] / 2,
        "speedup": med[1] / med[2],
        # paired: each repeat's 1-thread time over the 2-thread time that follows it (the
        # scene drifts under strain and the VM's neighbours come and go)
        "speedups": [a / b for a, b in zip(times[1], times[2])],
        "ns_pair": med[1] / steps / pairs * 1e9,
        "ns_interaction": med[1] / steps / max(1, contacts + bridges) * 1e9,
        "ns_particle": med[1] / steps / n * 1e9,
        "split": sp.tolist(),
        "search_1thread": search,
        "all_t1": times[1],
        "all_t2": times[2],
        "cpu1": statistics.median(cpu[1]),
        "cpu2": statistics.median(cpu[2]),
        "psps1_cpu": n * steps / statistics.median(cpu[1]),
        # the least disturbed repeat of each thread count (a shared VM only ever slows a run)
        "psps1_min": n * steps / min(times[1]),
        "psps2_per_core_min": n * steps / min(times[2]) / 2,
        "speedup_min": min(times[1]) / min(times[2]),
        "ns_particle_min": min(times[1]) / steps / n * 1e9,
        "interleaved": interleaved,
        # the arrays a step reads or writes, and whether the pair records went past the
        # cache at the last step (above 3/4 of the last-level cache: cpp/wetdem/cache.hpp)
        "step_bytes": int(s._core.step_bytes),
        "streamed": bool(s._core.streamed_records),
        "last_level_cache": int(wd._core.last_level_cache_bytes()),
        "stream_threshold": int(wd._core.get_stream_threshold()),
    }
    return r


def report(r):
    nb, fo, it = r["split"]
    inter = "contact" if r["bridges"] == 0 else "contact or bridge"
    return (
        f"{r['scene']}: n = {r['n']}, {r['steps']} steps x {r['repeats']}\n"
        f"  1 thread: {r['psps1'] / 1e6:.2f} M particle-steps/s ({r['ns_particle']:.0f} ns per "
        f"particle-step); per CPU second: {r['psps1_cpu'] / 1e6:.2f} M\n"
        f"  2 threads: {r['psps2_per_core'] / 1e6:.2f} M particle-steps/s per core; speed-up "
        f"1 -> 2: {r['speedup']:.2f} (paired: median {statistics.median(r['speedups']):.2f}, "
        f"range {min(r['speedups']):.2f}-{max(r['speedups']):.2f})\n"
        f"  fastest repeats: {r['psps1_min'] / 1e6:.2f} M (1 thread), "
        f"{r['psps2_per_core_min'] / 1e6:.2f} M per core (2 threads), speed-up "
        f"{r['speedup_min']:.2f}\n"
        + interleaved_line(r.get("interleaved"))
        + f"  per {inter}: {r['ns_interaction']:.1f} ns; per candidate pair: {r['ns_pair']:.1f} ns"
        f" (1 thread)\n"
        f"  pairs {r['pairs'] / r['n']:.2f}/particle, contacts {2 * r['contacts'] / r['n']:.2f}"
        f"/particle (Z), bridges {2 * r['bridges'] / r['n']:.2f}/particle; rebuilds "
        f"{r['rebuilds']} in {2 * r['repeats'] * r['steps']} steps\n"
        f"  split (1 thread): neighbours {nb:.1%}, forces {fo:.1%}, integration {it:.1%}\n"
        + search_line(r.get("search_1thread"))
        + f"  step arrays: {r['step_bytes'] / 2**20:.1f} MiB ({r['step_bytes'] / r['n']:.0f} B per "
        f"particle); pair records {'streamed' if r['streamed'] else 'cached'} (threshold "
        f"{r['stream_threshold'] / 2**20:.1f} MiB, last-level cache "
        f"{r['last_level_cache'] / 2**20:.1f} MiB)\n"
        f"  steal (CPU time the hypervisor took, over the timed runs): "
        f"{r['steal_s'][1]:.2f} s (1 thread), {r['steal_s'][2]:.2f} s (2 threads), of "
        f"{sum(r['all_t1']):.1f} and {sum(r['all_t2']):.1f} s"
    )


def interleaved_line(iv):
    """The report's line for scaling_pairs' figures (none if it did not run)."""
    if not iv:
        return ""
    return (
        f"  speed-up 1 -> 2, interleaved ({iv['pairs']} pairs of {iv['steps']} steps, "
        f"alternating order): median {iv['median']:.2f}, quartiles "
        f"{iv['quartiles'][0]:.2f}-{iv['quartiles'][1]:.2f}, range {iv['ratios'][0]:.2f}-"
        f"{iv['ratios'][-1]:.2f}; fastest runs {iv['fastest']:.2f}\n"
    )


def fingerprint(steps=300, names=("dry10k", "wet10k")):
    """Hash of the state after a fixed dry and wet run: a bit-identity check between builds."""
    out = {}
    for name in names:
        for th in (1, 2):
            with wd.num_threads(th):
                s = prepare(name, log=lambda *a: None)
                s._core.run(steps)
            h = hashlib.sha256()
            for a in (s.positions, s.velocities, s.angular_velocities, s.forces, s.torques):
                h.update(np.ascontiguousarray(a).tobytes())
            h.update(np.ascontiguousarray(s.stress()).tobytes())
            out[f"{name}/{th}"] = h.hexdigest()[:16]
    return out


def deviator(sig):
    """q = sigma_zz - (sigma_xx + sigma_yy) / 2 [Pa] of a stress tensor (compression > 0)."""
    return float(sig[2, 2] - 0.5 * (sig[0, 0] + sig[1, 1]))


def solution(steps_measured=None, scene="wet10k", dt_factor=1.0, of_spectral=None):
    """10 000-sphere wet triaxial to 20 % axial strain at I = 1e-3, 2 threads, via Scene.run
    (``scene``: another wet scene, for the tests; ``steps_measured``: stop there).

    ``dt_factor`` multiplies the scene's default time step (0.8 x the 12-neighbour estimate); the
    strain rate stays, so the run takes 1 / dt_factor as many steps. Past the Gershgorin bound of
    the contact network the Scene refuses it (ValueError) or the run stops (SimulationError).
    The deviator q is recorded at the end of each tenth of the run, to compare time steps along
    the whole stress path and not at one point.

    ``of_spectral``: instead, this fraction of the exact limit of the start's contact network
    (``Scene.critical_timestep("spectral")``), under ``check_stability="spectral"`` (the step
    is past the Gershgorin bound): Scene.run checks the exact limit every 10 000 steps
    (``Scene.spectral_check_every``), and that is timed. The limit is computed once more at
    each tenth, outside the timed part, to record how close the step came to it."""
    s = prepare(scene)
    limits = []
    if of_spectral is None:
        s.timestep = s.timestep * dt_factor
    else:
        s.check_stability = "spectral"
        dt0 = s.timestep
        s.timestep = of_spectral * s.critical_timestep("spectral")
        dt_factor = s.timestep / dt0
    rate = strain_rate(2.0 * float(np.mean(s.radii)))
    total = int(np.ceil(0.2 / rate / s.timestep))
    steps = total if steps_measured is None else min(total, steps_measured)
    # in ten segments (Scene.run in parts gives the same bits as in one call), to see the cost
    # per step grow as the spheres' Z-order decays under strain
    bounds = np.linspace(0, steps, 11).astype(int)
    seg, q_tenth, strain_tenth = [], [], []
    # the kernel's own split (neighbour search, forces, integration) and its rebuilds: where
    # the run's time went (the timers read a clock three times a step, a few ns)
    s._core.timing = True
    timers0, rebuilds0 = np.array(s._core.timers), int(s._core.rebuilds)
    with wd.num_threads(2):
        t = time.perf_counter()
        for k in range(10):
            t0 = time.perf_counter()
            s.run(int(bounds[k + 1] - bounds[k]))
            seg.append((time.perf_counter() - t0) / max(1, bounds[k + 1] - bounds[k]))
            q_tenth.append(deviator(s.stress()))
            strain_tenth.append(int(bounds[k + 1]) * s.timestep * rate)
            if of_spectral is not None:
                t1 = time.perf_counter()
                limits.append(s.critical_timestep("spectral"))
                t += time.perf_counter() - t1  # (not timed)
        el = time.perf_counter() - t
    split = np.array(s._core.timers) - timers0
    return {
        "rebuilds": int(s._core.rebuilds) - rebuilds0,
        "split_seconds": {
            k: float(x) for k, x in zip(("neighbours", "forces", "integration"), split)
        },
        "steps_total": total,
        "steps_run": steps,
        "seconds": el,
        "us_per_step_by_tenth": [1e6 * x for x in seg],
        "seconds_extrapolated": el * total / steps,
        "axial_strain": steps * s.timestep * rate,
        "q": q_tenth[-1],
        "q_by_tenth": q_tenth,
        "axial_strain_by_tenth": strain_tenth,
        "dt": s.timestep,
        "dt_factor": dt_factor,
        "dt_critical_end": float(s.critical_timestep()),
        "of_spectral": of_spectral,
        "spectral_by_tenth": limits,
        "check_stability": s.check_stability,
    }


def probe_timestep(factors, strain=0.02, scene="wet10k"):
    """Where the leapfrog fails on the time-to-solution scene: for each multiple of the default
    time step, run the triaxial to the same axial ``strain`` with the Gershgorin check off, and
    report whether the run stopped (SimulationError: the kernel's motion checks), the largest
    sphere speed [m/s], the mean kinetic energy of the spheres' velocities over the run's ten
    samples [J], the unbalanced force ratio and q at the end. The Gershgorin bound of the
    network is an upper bound on its stiffest mode, so its limit is a lower bound on the true
    one; compare each row with the first factor's (1, the default)."""
    out = []
    for f in factors:
        s = prepare(scene, log=lambda *a: None)
        s._core.check_stability = False  # the probe: past the bound on purpose
        dt0 = s.timestep
        bound = float(s.critical_timestep())
        exact = float(s.critical_timestep("spectral"))
        s._core.dt = dt0 * f
        rate = strain_rate(2.0 * float(np.mean(s.radii)))
        steps = int(np.ceil(strain / rate / (dt0 * f)))
        bounds = np.linspace(0, steps, 11).astype(int)
        row = {"dt_factor": f, "dt": dt0 * f, "of_bound": dt0 * f / bound, "stopped": None}
        row["of_exact"] = dt0 * f / exact
        step0, vmax, ke = s.step, 0.0, []
        m = np.asarray(s.masses)
        with wd.num_threads(2):
            for k in range(10):
                try:
                    s.run(int(bounds[k + 1] - bounds[k]))
                except wd.SimulationError as e:
                    row["stopped"] = str(e)
                    break
                v2 = np.sum(np.asarray(s.velocities) ** 2, axis=1)
                vmax = max(vmax, float(np.sqrt(v2.max())))
                ke.append(0.5 * float(m @ v2))
        row.update(
            steps=steps,
            steps_run=s.step - step0,
            axial_strain=(s.step - step0) * dt0 * f * rate,
            vmax=vmax,
            kinetic=float(np.mean(ke)) if ke else float("nan"),
            unbalanced=float(s.unbalanced_force_ratio()),
            q=deviator(s.stress()),
        )
        out.append(row)
    return out


def compare_solutions(runs):
    """Lines comparing time-to-solution runs at several time steps, against the first run:
    speed-up in seconds, and the deviator's differences at the tenths of the run (same strains
    only where the runs stopped at the same strains: full runs)."""
    runs = [r for r in runs if "error" not in r]
    ref = runs[0]
    lines = []
    for r in runs:
        dq = [a - b for a, b in zip(r["q_by_tenth"], ref["q_by_tenth"], strict=True)]
        rel = max(abs(x) for x in dq) / max(abs(x) for x in ref["q_by_tenth"])
        lines.append(
            f"  dt x {r['dt_factor']:g} ({r['dt']:.4g} s, {r['dt'] / r['dt_critical_end']:.2f} of "
            f"the final network's bound): {r['seconds_extrapolated']:.1f} s, speed-up "
            f"{ref['seconds_extrapolated'] / r['seconds_extrapolated']:.2f}; q at strain "
            f"{r['axial_strain']:.3f} {r['q']:.0f} Pa ({100 * (r['q'] / ref['q'] - 1):+.2f} %); "
            f"largest |dq| over the tenths {100 * rel:.2f} % of the largest q"
        )
    return lines


def main():
    ap = argparse.ArgumentParser(
        description=__doc__.split("\n")[0],
        epilog="scenes: dry10k, wet10k, dry100k, wet100k, poly10k (see the module docstring); "
        "other sizes as dryN, wetN, polyN or dryNk",
    )
    ap.add_argument("--scenes", default="dry10k,wet10k", help="comma-separated scene names")
    ap.add_argument("--steps", type=int, default=1000, help="timed steps per repeat")
    ap.add_argument("--repeats", type=int, default=3, help="repeats per thread count")
    ap.add_argument("--pairs", type=int, default=12,
                    help="then this many interleaved 1-thread/2-thread pairs of short runs "
                    "for the speed-up (0: none)")  # fmt: skip
    ap.add_argument("--pair-steps", type=int, default=50, help="steps per run of a pair")
    ap.add_argument("--memory", action="store_true", help="peak memory per particle")
    ap.add_argument("--solution", type=int, nargs="?", const=0, default=None,
                    help="time to solution (optionally only N steps, extrapolated)")  # fmt: skip
    ap.add_argument("--dt-factors", default="1",
                    help="time to solution at these multiples of the default time step "
                    "(comma-separated; the first is the reference)")  # fmt: skip
    ap.add_argument("--of-spectral", default="",
                    help="then the time to solution at these fractions of the exact limit, "
                    "check_stability='spectral' (comma-separated)")  # fmt: skip
    ap.add_argument("--probe-dt",
                    help="run the time-to-solution scene to 2 %% strain at these multiples "
                    "of the default time step, Gershgorin check off (comma-separated)")  # fmt: skip
    ap.add_argument("--fingerprint", action="store_true", help="state hashes after a fixed run")
    ap.add_argument("--json", help="append the figures to this JSON-lines file")
    a = ap.parse_args()
    print(f"# wetdem {wd.__version__}, {os.cpu_count()} cpus, load {os.getloadavg()[0]:.2f}")
    if a.fingerprint:
        for k, v in fingerprint().items():
            print(k, v)
        return
    results = []
    if a.probe_dt:
        rows = probe_timestep([float(x) for x in a.probe_dt.split(",")])
        for r in rows:
            r0 = rows[0]
            print(
                f"dt x {r['dt_factor']:g} ({r['of_bound']:.2f} of the start network's Gershgorin "
                f"bound, {r['of_exact']:.2f} of its exact limit): {r['steps_run']} of "
                f"{r['steps']} steps to strain {r['axial_strain']:.4f}; largest speed "
                f"{r['vmax']:.3g} m/s "
                f"(x {r['vmax'] / r0['vmax']:.3g}), mean kinetic energy {r['kinetic']:.3g} J "
                f"(x {r['kinetic'] / r0['kinetic']:.3g}), unbalanced force ratio "
                f"{r['unbalanced']:.3g}, q = {r['q']:.0f} Pa "
                f"({100 * (r['q'] / r0['q'] - 1):+.2f} %)"
                + (f"; stopped: {r['stopped']}" if r["stopped"] else "")
            )
        results.append({"probe_dt": rows})
    elif a.solution is not None:
        runs = []
        todo = [(float(x), None) for x in a.dt_factors.split(",")]
        todo += [(1.0, float(x)) for x in a.of_spectral.split(",") if x]
        for f, fs in todo:
            try:
                r = solution(a.solution or None, dt_factor=f, of_spectral=fs)
                f = r["dt_factor"]
            except (ValueError, wd.SimulationError) as e:  # past the stability limit
                print(f"time to solution, dt x {f:g}: stopped: {e}")
                results.append({"solution": {"dt_factor": f, "error": str(e)}})
                continue
            print(
                f"time to solution, dt x {f:g}: {r['steps_run']} of {r['steps_total']} steps "
                f"(dt {r['dt']:.3g} s) in {r['seconds']:.1f} s -> "
                f"{r['seconds_extrapolated']:.1f} s for 20 % (axial strain reached "
                f"{r['axial_strain']:.3f}, q = {r['q']:.0f} Pa)"
            )
            tenth = r["us_per_step_by_tenth"]
            print(
                "  per step by tenth of the run [us]: "
                + " ".join(f"{x:.0f}" for x in tenth)
                + f"; last / first {tenth[-1] / tenth[0]:.2f}"
            )
            print("  q by tenth [Pa]: " + " ".join(f"{x:.0f}" for x in r["q_by_tenth"]))
            sp = r["split_seconds"]
            print(
                f"  rebuilds {r['rebuilds']} (one every "
                f"{r['steps_run'] / max(1, r['rebuilds']):.0f}"
                f" steps); split: neighbours {sp['neighbours']:.1f} s, forces {sp['forces']:.1f} s,"
                f" integration {sp['integration']:.1f} s, the rest (servo, checks, Python)"
                f" {r['seconds'] - sum(sp.values()):.1f} s"
            )
            if fs is not None:
                print(
                    f"  {fs:g} of the start's exact limit; dt / exact limit by tenth: "
                    + " ".join(f"{r['dt'] / x:.2f}" for x in r["spectral_by_tenth"])
                )
            runs.append(r)
            results.append({"solution": r})
        if len(runs) > 1:
            print("against the first time step:")
            print("\n".join(compare_solutions(runs)))
    else:
        names = a.scenes.split(",")
        for name in names:
            before = vcpu.probe(cache_dir())
            r = time_scene(name, a.steps, a.repeats, pair_runs=a.pairs, pair_steps=a.pair_steps)
            r["vcpu"] = [before, vcpu.probe(cache_dir())]
            print(f"{vcpu.describe(before)} (before {name})")
            if a.memory:
                r["memory_per_particle"] = peak_memory(name)
            print(report(r))
            if a.memory:
                print(f"  peak memory: {r['memory_per_particle']:.0f} B per particle")
            print(f"  {vcpu.describe(r['vcpu'][1])} (after)")
            results.append(r)
        by = {r["scene"]: r for r in results}
        for kind in ("dry", "wet"):
            if f"{kind}10k" in by and f"{kind}100k" in by:
                c = by[f"{kind}100k"]["ns_particle"] / by[f"{kind}10k"]["ns_particle"]
                cm = by[f"{kind}100k"]["ns_particle_min"] / by[f"{kind}10k"]["ns_particle_min"]
                print(
                    f"{kind}: cost per particle-step 100k / 10k (1 thread) = {c:.2f} "
                    f"(medians), {cm:.2f} (fastest repeats)"
                )
    if a.json:
        with open(a.json, "a") as f:
            for r in results:
                f.write(json.dumps(r) + "\n")


if __name__ == "__main__":
    main()
