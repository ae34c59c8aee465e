"""Dry-kernel throughput: particle-steps per second, ns per interaction, time split, 1 vs 2 threads.

Usage: python benchmarks/bench_kernel.py [--n 4000] [--steps 2000] [--repeats 3]

Builds a dense periodic packing (linear law, Y = 50 MPa, P = 0.5, 30 degrees, local damping 0.2,
diameters uniform by mass in [1.6, 2.4] mm) compacted to 10 kPa, then times runs under triaxial
strain, interleaving thread counts and reporting medians and ratios (machines here are noisy).
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

import wetdem as wd


def packing(n, seed=1):
    mat = wd.Material.linear(young=50e6, stiffness_ratio=0.5, friction_angle=np.radians(30))
    psd = wd.psd.uniform_by_mass(1.6e-3, 2.4e-3)
    scene, _ = wd.packing.periodic(n, psd, mat, stress=10e3, seed=seed, tolerance=1e-2)
    return scene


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
    rate = 1e-3 / (2e-3 * np.sqrt(2650 / 10e3))  # inertial number 1e-3
    s.set_strain_rate([0, 0, rate])
    for k in (0, 1):
        s.set_stress_target(k, 10e3, gain=100 * rate, max_rate=10 * rate)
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
