"""The main job: a small triaxial compression test in a periodic cell.

Builds a 1000-sphere packing (seed 003's grains: Y = 50 MPa, P = 0.5, phi = 30 degrees), compacts
it isotropically to 50 kPa, then shears it at constant lateral stress and inertial number 1e-3
to 15 % axial strain. Prints the peak deviator stress and the friction-angle estimate, and
saves the stress-strain curve to triaxial.png.

(Dry for now: liquid bridges join this demo when the wet coupling lands.)
"""

from __future__ import annotations

import sys
import time

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

import wetdem as wd


def gas(n, r_min, r_max, solid_fraction, seed):
    rng = np.random.default_rng(seed)
    radii = np.sort(rng.uniform(r_min, r_max, n))[::-1]
    edge = (np.sum(4 / 3 * np.pi * radii**3) / solid_fraction) ** (1 / 3)
    pos = np.empty((n, 3))
    for i, r in enumerate(radii):
        while True:
            x = rng.uniform(0, edge, 3)
            d = pos[:i] - x
            d -= edge * np.round(d / edge)
            if np.all(np.einsum("ij,ij->i", d, d) >= (radii[:i] + r) ** 2):
                pos[i] = x
                break
    return pos, radii, edge


def main(n=1000, confining=50e3, axial_strain=0.15, inertial_number=1e-3, out="triaxial.png"):
    t0 = time.time()
    grains = wd.Material.linear(young=50e6, stiffness_ratio=0.5, friction_angle=np.radians(30))
    pos, radii, edge = gas(n, 0.8e-3, 1.2e-3, 0.3, seed=1)
    s = wd.Scene(pos, radii, grains, wd.PeriodicCell(edge), local_damping=0.2)
    for k in range(3):
        s.set_stress_target(k, confining, gain=1.0, max_rate=0.5 / (1000 * s.timestep))
    while True:
        s.run(2000)
        ok = np.all(np.abs(np.diag(s.stress()) / confining - 1) < 0.01)
        if ok and s.unbalanced_force_ratio() < 1e-3:
            break
    print(
        f"compacted: {n} spheres, porosity {s.porosity():.3f}, "
        f"coordination {s.coordination_number():.2f}, {s.step} steps"
    )

    d = 2 * float(np.mean(radii))
    rate = inertial_number / (d * np.sqrt(grains.density / confining))
    s.set_strain_rate([0.0, 0.0, rate])  # axis 2 compressed
    for k in (0, 1):
        s.set_stress_target(k, confining, gain=2.0, max_rate=10 * rate)
    h0 = s.cell_matrix[2, 2]
    strain, q, p = [], [], []
    while True:
        s.run(200)
        sig = s.stress()
        eps = 1 - s.cell_matrix[2, 2] / h0
        strain.append(eps)
        q.append(sig[2, 2] - 0.5 * (sig[0, 0] + sig[1, 1]))
        p.append(np.trace(sig) / 3)
        if eps >= axial_strain:
            break
    strain, q, p = map(np.asarray, (strain, q, p))
    k = int(np.argmax(q))
    s1, s3 = q[k] + confining, confining
    phi = np.degrees(np.arcsin((s1 - s3) / (s1 + s3)))
    print(f"peak deviator stress q = {q[k] / 1e3:.2f} kPa at axial strain {strain[k]:.3f}")
    print(f"friction angle estimate (peak, c = 0): {phi:.1f} degrees")
    fig, ax = plt.subplots(figsize=(5, 3.5))
    ax.plot(strain * 100, q / 1e3)
    ax.set_xlabel("axial strain [%]")
    ax.set_ylabel("deviator stress q [kPa]")
    ax.set_title(f"triaxial, {n} spheres, sigma3 = {confining / 1e3:.0f} kPa")
    fig.tight_layout()
    fig.savefig(out, dpi=100)
    print(f"saved {out}; {time.time() - t0:.1f} s on {wd.get_num_threads()} threads")
    return q[k], phi


if __name__ == "__main__":
    main(out=sys.argv[1] if len(sys.argv) > 1 else "triaxial.png")
