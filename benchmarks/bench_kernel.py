"""Dry-kernel throughput: particle-steps per second, ns per interaction, time split, 1 vs 2 threads.

Usage: python benchmarks/bench_kernel.py [--n 4000] [--steps 2000] [--repeats 3]

Builds a dense periodic packing (linear law, Y = 50 MPa, P = 0.5, 30 degrees, local damping 0.2,
radii uniform in [0.8, 1.2] mm) compacted to 10 kPa, then times runs under triaxial strain,
interleaving thread counts and reporting medians and ratios (machines here are noisy).
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

import wetdem as wd


def packing(n, seed=1):
    rng = np.random.default_rng(seed)
    radii = rng.uniform(0.8e-3, 1.2e-3, n)
    edge = (np.sum(4 / 3 * np.pi * radii**3) / 0.3) ** (1 / 3)
    # a jittered lattice gas (fast to build at any n), then servo compaction
    m = int(np.ceil(n ** (1 / 3)))
    g = np.stack(np.meshgrid(*[np.arange(m)] * 3, indexing="ij"), -1).reshape(-1, 3)[:n] + 0.5
    pos = (g / m + rng.uniform(-0.05, 0.05, (n, 3)) / m) % 1.0 * edge
    mat = wd.Material.linear(young=50e6, stiffness_ratio=0.5, friction_angle=np.radians(30))
    s = wd.Scene(pos, radii, mat, wd.PeriodicCell(edge), local_damping=0.2)
    for k in range(3):
        s.set_stress_target(k, 10e3, gain=1.0, max_rate=0.5 / (1000 * s.timestep))
    while True:
        s.run(2000)
        if (
            np.all(np.abs(np.diag(s.stress()) / 10e3 - 1) < 0.02)
            and s.unbalanced_force_ratio() < 1e-2
        ):
            return s


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--n", type=int, default=4000)
    ap.add_argument("--steps", type=int, default=2000)
    ap.add_argument("--repeats", type=int, default=3)
    a = ap.parse_args()
    t0 = time.time()
    s = packing(a.n)
    print(
        f"packing: n = {a.n}, porosity {s.porosity():.3f}, Z = {s.coordination_number():.2f}, "
        f"{s.step} steps, {time.time() - t0:.1f} s"
    )
    s.set_strain_rate([0, 0, 1.0])
    for k in (0, 1):
        s.set_stress_target(k, 10e3, gain=2.0, max_rate=10.0)
    s._core.timing = True
    times = {1: [], 2: []}
    for _ in range(a.repeats):
        for th in (1, 2):
            with wd.num_threads(th):
                t = time.perf_counter()
                s.run(a.steps)
                times[th].append(time.perf_counter() - t)
    med = {th: statistics.median(v) for th, v in times.items()}
    inter = s.interactions()
    contacts = int(np.count_nonzero(inter["in_contact"]))
    pairs = len(inter["i"])
    nb, fo, it = s._core.timers
    tot = nb + fo + it
    for th in (1, 2):
        ps = a.n * a.steps / med[th]
        print(
            f"{th} thread(s): {ps / 1e6:.2f} M particle-steps/s total, "
            f"{ps / th / 1e6:.2f} M per core, {med[th] / a.steps / pairs * 1e9:.1f} ns per "
            "candidate pair-step"
        )
    print(f"speed-up 1 -> 2 threads: {med[1] / med[2]:.2f}")
    print(
        f"pairs in the table {pairs} ({pairs / a.n:.1f}/particle), contacts {contacts}; "
        f"rebuilds {s._core.rebuilds}"
    )
    print(
        f"time split: neighbours {nb / tot:.1%}, forces {fo / tot:.1%}, integration {it / tot:.1%}"
    )


if __name__ == "__main__":
    main()
