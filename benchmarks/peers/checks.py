"""Same-physics checks of wetdem against the peers on two spheres.

* YADE ViscElCapMat (``Willett_numeric``) against ``wetdem.capillary.evaluate("willett")``:
  the bridge force at a few gaps, the contact stiffness kn = 2 Y R1 R2/(R1+R2), ks = P kn, and
  the force in contact (YADE applies no capillary force while the spheres overlap).
* LIGGGHTS ``cohesion easo/capillary/viscous`` (fluid viscosity 0) against
  ``evaluate("soulie")`` at the bridge volume LIGGGHTS computes from the surface liquid
  content; in contact, the capillary force = Hertz force - measured force.
"""

from __future__ import annotations

import json
import math
import shutil
import subprocess
import tempfile
from pathlib import Path

import numpy as np

import wetdem as wd

HERE = Path(__file__).resolve().parent
YADE = shutil.which("yade")


def yade_pair(r1, r2, volume, gaps, *, young, stiffness_ratio, gamma, theta, overlap=1e-6):
    with tempfile.TemporaryDirectory() as tmp:
        cfg = {
            "r1": r1,
            "r2": r2,
            "overlap": overlap,
            "young": young,
            "stiffness_ratio": stiffness_ratio,
            "volume": volume,
            "surface_tension": gamma,
            "contact_angle": theta,
            "enlarge": 1.5,
            "gaps": [float(g) for g in gaps],
            "output": str(Path(tmp) / "out.json"),
        }
        (Path(tmp) / "cfg.json").write_text(json.dumps(cfg))
        subprocess.run(
            [YADE, "-j", "1", "-n", "-x", str(HERE / "yade_pair.py"), str(Path(tmp) / "cfg.json")],
            check=True,
            capture_output=True,
            timeout=300,
            cwd=tmp,
        )
        return json.loads((Path(tmp) / "out.json").read_text())


def willett_vs_yade(r1, r2, volume, *, young, stiffness_ratio, gamma=0.0728, theta=0.0):
    """Bridge forces of YADE and wetdem at gaps from 1e-3 to 0.95 of wetdem's rupture
    distance; returns a dict of arrays and the largest relative difference."""
    w0 = wd.capillary.evaluate(
        "willett", r1, r2, 0.0, volume=volume, surface_tension=gamma, contact_angle=theta
    )
    rup = float(w0["rupture_distance"])
    gaps = rup * np.array([1e-3, 0.01, 0.1, 0.3, 0.6, 0.95])
    overlap = 1e-6 * r1
    y = yade_pair(
        r1,
        r2,
        volume,
        gaps,
        young=young,
        stiffness_ratio=stiffness_ratio,
        gamma=gamma,
        theta=theta,
        overlap=overlap,
    )
    w = wd.capillary.evaluate(
        "willett", r1, r2, gaps, volume=volume, surface_tension=gamma, contact_angle=theta
    )["force"]
    fy = np.array(y["forces"])
    kn = 2 * young * r1 * r2 / (r1 + r2)
    return {
        "r1": r1,
        "r2": r2,
        "volume": volume,
        "rupture_distance": rup,
        "gaps": gaps.tolist(),
        "wetdem": w.tolist(),
        "yade": fy.tolist(),
        "max_rel_diff": float(np.max(np.abs(fy - w) / w)),
        "kn_yade": y["kn"],
        "kn_wetdem": kn,
        "ks_over_kn_yade": y["ks"] / y["kn"],
        "contact_force_yade": y["contact_force"],
        "contact_force_elastic": kn * overlap,
        "capillary_in_contact_yade": kn * overlap - y["contact_force"],
        "capillary_in_contact_wetdem": float(w0["force"]),
    }


def soulie_vs_liggghts(r1, r2, content, *, young, poisson, gamma=0.0728):
    """LIGGGHTS easo/capillary/viscous against wetdem's Soulie law at LIGGGHTS' bridge volume.

    Sphere 2 moves away from sphere 1 at constant speed (fix move, viscosity 0); the force on
    it is dumped with its position. A second run holds an overlap still to read the force in
    contact (Hertz minus capillary).
    """
    from liggghts_run import bridge_volume, run, write_data

    vol = float(bridge_volume(r1, r2, content))
    rup = (1.0) * vol ** (1.0 / 3.0)  # Lian, theta = 0
    edge = 20 * (r1 + r2)
    base = np.array([0.25 * edge, 0.5 * edge, 0.5 * edge])
    speed, dt, steps = 1.0, 1e-8, 0
    start = -1e-3 * r1  # overlap to form the bridge
    steps = int(math.ceil((1.05 * rup - start) / (speed * dt)))
    every = max(1, steps // 40)
    out = {}
    with tempfile.TemporaryDirectory() as tmp:
        t = Path(tmp)
        for mode in ("moving", "still"):
            d = t / mode
            d.mkdir()
            x2 = base + [r1 + r2 + start, 0, 0]
            write_data(d / "data", np.array([base, x2]), np.array([r1, r2]), np.eye(3) * edge, 2650)
            cfg = {
                "data": str(d / "data"),
                "young": young,
                "poisson": poisson,
                "friction_deg": 30.0,
                "restitution": 0.5,
                "timestep": dt,
                "skin": 0.1 * r1,
                "sort": False,
                "wet": {
                    "surface_tension": gamma,
                    "contact_angle": 0.0,
                    "max_ratio": 1.0 + 2 * rup / (r1 + r2),
                    "liquid_content": content,
                },
                "fix_move": speed if mode == "moving" else 0.0,
                "warmup": 0,
                "steps": steps if mode == "moving" else 1,
                "dump": str(d / "dump"),
                "dump_every": every if mode == "moving" else 1,
            }
            run(cfg, d)
            out[mode] = _read_dump(d / "dump")
    gaps, forces = [], []
    for x, f in out["moving"]:
        gap = x - base[0] - r1 - r2
        if gap > 1e-3 * rup and gap < 0.95 * rup:
            gaps.append(gap)
            forces.append(-f)
    gaps, forces = np.array(gaps), np.array(forces)
    w = wd.capillary.evaluate("soulie", r1, r2, gaps, volume=vol, surface_tension=gamma)
    # in contact: Hertz 4/3 E* sqrt(R*) delta^1.5 (E* = E / (2 (1 - nu^2))) minus capillary
    es = young / (2 * (1 - poisson**2))
    rs = r1 * r2 / (r1 + r2)
    delta = -start
    hertz = 4.0 / 3.0 * es * math.sqrt(rs) * delta**1.5
    f_still = out["still"][-1][1]
    w0 = wd.capillary.evaluate("soulie", r1, r2, 0.0, volume=vol, surface_tension=gamma)
    return {
        "r1": r1,
        "r2": r2,
        "liquid_content": content,
        "volume": vol,
        "rupture_distance": rup,
        "wetdem_rupture_distance": float(w0["rupture_distance"]),
        "gaps": gaps.tolist(),
        "wetdem": w["force"].tolist(),
        "liggghts": forces.tolist(),
        "max_rel_diff": float(np.max(np.abs(forces - w["force"]) / w["force"])),
        "capillary_in_contact_liggghts": hertz - f_still,
        "capillary_in_contact_wetdem": float(w0["force"]),
    }


def _read_dump(path):
    """[(x of atom 2, fx on atom 2)] per dumped step."""
    rows, lines = [], Path(path).read_text().splitlines()
    for k, line in enumerate(lines):
        if line.startswith("ITEM: ATOMS"):
            for row in lines[k + 1 : k + 3]:
                p = row.split()
                if p[0] == "2":
                    rows.append((float(p[1]), float(p[4])))
    return rows
