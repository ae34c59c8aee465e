"""The main job: a small wet triaxial compression test in a periodic cell.

Builds a 1000-sphere packing (seed 003's grains: Y = 50 MPa, P = 0.5, phi = 30 degrees, radii
40-60 um, a silt), compacts it isotropically to 10 kPa, wets it with exact (tabulated
Young-Laplace) bridges at a suction s = 20 gamma / R (29 kPa) on the wetting path, then shears it at
constant lateral stress and inertial number 1e-3 to 15 % axial strain. Prints the peak deviator
stress, the friction-angle estimates (apparent, from total stresses with c = 0; and from the
contact stresses, the "effective" ones) and the capillary share; saves the curves to
triaxial.png. ``--dry`` runs the same test without water.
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


def main(
    n=1000,
    confining=10e3,
    suction=None,
    axial_strain=0.15,
    inertial_number=1e-3,
    out="triaxial.png",
    dry=False,
):
    t0 = time.time()
    grains = wd.Material.linear(young=50e6, stiffness_ratio=0.5, friction_angle=np.radians(30))
    pos, radii, edge = gas(n, 40e-6, 60e-6, 0.3, seed=1)
    if suction is None:  # dimensionless suction s R / gamma = 20
        suction = 20 * 0.0728 / float(np.mean(radii))
    s = wd.Scene(pos, radii, grains, wd.PeriodicCell(edge), local_damping=0.2)
    fast = 0.5 / (1000 * s.timestep)  # servo rates scaled to the time step: 5e-4 strain/step max
    for k in range(3):
        s.set_stress_target(k, confining, gain=fast, max_rate=fast)
    while True:
        s.run(2000)
        ok = np.all(np.abs(np.diag(s.stress()) / confining - 1) < 0.01)
        if ok and s.unbalanced_force_ratio() < 1e-3:
            break
    print(
        f"compacted: {n} spheres, porosity {s.porosity():.3f}, "
        f"coordination {s.coordination_number():.2f}, {s.step} steps"
    )
    if not dry:
        s.wet(wd.Water("young_laplace_table", suction=suction, path="wetting"))
        s.run(5000)  # settle under the confining servo
        st = s.hydraulic_state()
        p_cap = np.trace(s.stress("capillary")) / 3
        print(
            f"wetted at suction {suction:.0f} Pa: {st['n_bridges']} bridges, "
            f"Sr = {st['degree_of_saturation']:.4f}, p_cap = {p_cap:.1f} Pa"
        )

    d = 2 * float(np.mean(radii))
    rate = inertial_number / (d * np.sqrt(grains.density / confining))
    s.set_strain_rate([0.0, 0.0, rate])  # axis 2 compressed
    for k in (0, 1):  # servo gain ~100 x the axial rate holds sigma3 within 1 % (measured)
        s.set_stress_target(k, confining, gain=100 * rate, max_rate=10 * rate)
    h0 = s.cell_matrix[2, 2]
    strain, q, qc, qcap, s1c, s3c, lateral = [], [], [], [], [], [], []
    while True:
        s.run(200)
        sig, con, cap = s.stress(), s.stress("contact"), s.stress("capillary")
        eps = 1 - s.cell_matrix[2, 2] / h0
        strain.append(eps)
        q.append(sig[2, 2] - 0.5 * (sig[0, 0] + sig[1, 1]))
        qc.append(con[2, 2] - 0.5 * (con[0, 0] + con[1, 1]))
        qcap.append(cap[2, 2] - 0.5 * (cap[0, 0] + cap[1, 1]))
        s1c.append(con[2, 2])
        s3c.append(0.5 * (con[0, 0] + con[1, 1]))
        lateral.append(max(abs(sig[0, 0] / confining - 1), abs(sig[1, 1] / confining - 1)))
        if eps >= axial_strain:
            break
    strain, q, qc, qcap, s1c, s3c = map(np.asarray, (strain, q, qc, qcap, s1c, s3c))
    k = int(np.argmax(q))
    s1, s3 = q[k] + confining, confining
    phi = np.degrees(np.arcsin((s1 - s3) / (s1 + s3)))
    phi_c = np.degrees(np.arcsin((s1c[k] - s3c[k]) / (s1c[k] + s3c[k])))
    print(f"peak deviator stress q = {q[k] / 1e3:.2f} kPa at axial strain {strain[k]:.3f}")
    print(f"lateral stress held within {100 * max(lateral[5:]):.2f} % of {confining:.0f} Pa")
    print(f"friction angle estimate (peak, total stresses, c = 0): {phi:.1f} degrees")
    if not dry:
        print(f"friction angle from the contact stresses at peak: {phi_c:.1f} degrees")
        print(f"capillary stress at peak: p_cap = {np.trace(cap) / 3:.1f} Pa")
    fig, ax = plt.subplots(figsize=(5, 3.5))
    ax.plot(strain * 100, q / 1e3, label="total")
    if not dry:
        ax.plot(strain * 100, qc / 1e3, "--", label="contact")
        ax.plot(strain * 100, qcap / 1e3, ":", label="capillary")
        ax.legend()
    ax.set_xlabel("axial strain [%]")
    ax.set_ylabel("deviator stress q [kPa]")
    what = "dry" if dry else f"s = {suction:.0f} Pa"
    ax.set_title(f"triaxial, {n} spheres, sigma3 = {confining / 1e3:.0f} kPa, {what}")
    fig.tight_layout()
    fig.savefig(out, dpi=100)
    print(f"saved {out}; {time.time() - t0:.1f} s on {wd.get_num_threads()} threads")
    return q[k], phi


if __name__ == "__main__":
    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    main(out=args[0] if args else "triaxial.png", dry="--dry" in sys.argv)
