"""The main job: a small wet triaxial compression test in a periodic cell.

Builds a 1000-sphere packing (seed 003's grains: Y = 50 MPa, P = 0.5, phi = 30 degrees, radii
40-60 um, a silt), compacts it isotropically to 10 kPa, wets it with exact (tabulated
Young-Laplace) bridges at a suction s = 20 gamma / R (30.4 kPa at these radii, R their mean) on
the wetting path, then shears it at constant lateral stress and inertial number 1e-3 to 15 %
axial strain. Prints the peak
deviator stress, the friction-angle estimates (apparent, from total stresses with c = 0; and from
the contact stresses, the "effective" ones) and the capillary share; saves the curves to
triaxial.png and the history to triaxial.csv. ``--dry`` runs the same test without water.

    python examples/triaxial.py [out.png] [--dry] [--n 1000]
"""

from __future__ import annotations

import argparse
import time

import matplotlib

matplotlib.use("Agg")
import numpy as np

import wetdem as wd


def main(n=1000, confining=10e3, suction=None, axial_strain=0.15, out="triaxial.png", dry=False):
    t0 = time.time()
    grains = wd.Material.linear(young=50e6, stiffness_ratio=0.5, friction_angle=np.radians(30))
    psd = wd.psd.uniform_by_mass(80e-6, 120e-6)  # diameters 80-120 um, uniform by mass
    scene, report = wd.packing.periodic(n, psd, grains, stress=confining, seed=1)
    print(
        f"compacted: {n} spheres, porosity {report.porosity:.3f}, coordination "
        f"{report.coordination:.2f}, {report.steps} steps, {report.seconds:.1f} s"
    )
    if suction is None:  # dimensionless suction s R / gamma = 20
        suction = 20 * 0.0728 / float(np.mean(scene.radii))
    if not dry:
        scene.wet(wd.Water("young_laplace_table", suction=suction, path="wetting"))
        wd.paths.isotropic(scene, confining)  # re-equilibrate under the bridges' pull
        st = scene.hydraulic_state()
        p_cap = np.trace(scene.stress("capillary")) / 3
        print(
            f"wetted at suction {suction:.0f} Pa: {st['n_bridges']} bridges, "
            f"Sr = {st['degree_of_saturation']:.4f}, p_cap = {p_cap:.1f} Pa"
        )
    res = wd.paths.triaxial(scene, confining, axial_strain=axial_strain, inertial_number=1e-3)
    s, h = res.summary, res.history
    print(
        f"peak deviator stress q = {s['peak_deviator'] / 1e3:.2f} kPa at axial strain "
        f"{s['axial_strain_at_peak']:.3f}"
    )
    print(f"lateral stress held within {100 * s['lateral_error_max']:.2f} % of {confining:.0f} Pa")
    phi = s["friction_angle_peak"]
    print(f"friction angle estimate (peak, total stresses, c = 0): {phi:.1f} degrees")
    if not dry:
        k = int(np.argmax(h["deviator"]))
        phi_c = s["friction_angle_contact_peak"]
        print(f"friction angle from the contact stresses at peak: {phi_c:.1f} degrees")
        print(f"capillary stress at peak: p_cap = {h['p_capillary'][k]:.1f} Pa")
    ax = res.plot()
    what = "dry" if dry else f"s = {suction / 1e3:.1f} kPa"
    ax.set_title(f"{n} spheres, $\\sigma_3$ = {confining / 1e3:.0f} kPa, {what}", fontsize=10)
    ax.figure.tight_layout()
    ax.figure.savefig(out, dpi=100)
    csv = out.rsplit(".", 1)[0] + ".csv"
    h.save(csv)
    print(f"saved {out} and {csv}; {time.time() - t0:.1f} s on {wd.get_num_threads()} threads")
    return res


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("out", nargs="?", default="triaxial.png")
    ap.add_argument("--dry", action="store_true", help="no water")
    ap.add_argument("--n", type=int, default=1000, help="number of spheres")
    a = ap.parse_args()
    main(n=a.n, out=a.out, dry=a.dry)
