"""YADE side of the peer benchmark; run as ``yade -j THREADS -n -x yade_run.py CONFIG.json``.

CONFIG (written by bench_peers.py) names the exported packing (.npz: positions, radii, cell),
the scene ("dry": FrictMat + Law2_ScGeom_FrictPhys_CundallStrack; "wet": ViscElCapMat with
Willett's capillary law + Law2_ScGeom_ViscElCapPhys_Basic), the time step, the strain rate, the
warm-up and timed step counts, and the output .json. Only the timed O.run() is measured.
"""

import json
import math
import sys
import time

import numpy as np
from yade import (
    Bo1_Sphere_Aabb,
    ForceResetter,
    FrictMat,
    Ig2_Sphere_Sphere_ScGeom,
    InsertionSortCollider,
    InteractionLoop,
    Ip2_FrictMat_FrictMat_FrictPhys,
    Ip2_ViscElCapMat_ViscElCapMat_ViscElCapPhys,
    Law2_ScGeom_FrictPhys_CundallStrack,
    Law2_ScGeom_ViscElCapPhys_Basic,
    Matrix3,
    NewtonIntegrator,
    O,
    Vector3,
    ViscElCapMat,
    utils,
)


def build(cfg):
    z = np.load(cfg["packing"])
    O.periodic = True
    O.cell.hSize = Matrix3(*[float(x) for x in z["cell"].ravel()])
    phi = math.radians(cfg["friction_deg"])
    if cfg["scene"] == "dry":
        mat = FrictMat(
            young=cfg["young"],
            poisson=cfg["stiffness_ratio"],
            frictionAngle=phi,
            density=cfg["density"],
        )
        ip2, law = Ip2_FrictMat_FrictMat_FrictPhys(), Law2_ScGeom_FrictPhys_CundallStrack()
    else:
        # ViscElMat without kn/ks/tc/en given: kn = 2 Y R1 R2 / (R1 + R2), ks = poisson kn,
        # no viscous damping (checked on two spheres by bench_peers --check)
        mat = ViscElCapMat(
            young=cfg["young"],
            poisson=cfg["stiffness_ratio"],
            frictionAngle=phi,
            density=cfg["density"],
            cn=0.0,
            cs=0.0,
            Capillar=True,
            CapillarType="Willett_numeric",
            Vb=cfg["bridge_volume"],
            gamma=cfg["surface_tension"],
            theta=cfg["contact_angle"],
        )
        ip2, law = Ip2_ViscElCapMat_ViscElCapMat_ViscElCapPhys(), Law2_ScGeom_ViscElCapPhys_Basic()
    O.materials.append(mat)
    for x, r in zip(z["positions"], z["radii"]):
        O.bodies.append(utils.sphere(Vector3(*[float(c) for c in x]), float(r), material=mat))
    O.engines = [
        ForceResetter(),
        InsertionSortCollider([Bo1_Sphere_Aabb()]),
        # avoidGranularRatcheting (YADE's default True) scales the translational relative
        # velocity of Cundall-Strack's shear increment by (R1 + R2) / (R1 + R2 - overlap)
        # (McNamara et al.); wetdem's linear law, like YADE's ViscEl laws, takes it unscaled
        # (tests/test_peers.py, sheared pairs): off unless the config asks for it
        InteractionLoop(
            [Ig2_Sphere_Sphere_ScGeom(avoidGranularRatcheting=cfg.get("avoid_ratcheting", False))],
            [ip2],
            [law],
        ),
        NewtonIntegrator(damping=cfg["local_damping"]),
    ]
    O.dt = cfg["timestep"]
    rate = cfg["strain_rate"]
    O.cell.velGrad = Matrix3(0, 0, 0, 0, 0, 0, 0, 0, -rate)  # compression along z


def stress():
    """Love stress (3, 3) [Pa], compression positive (YADE's getStress is tension positive)."""
    s = utils.getStress()
    return [[-float(s[i, j]) for j in range(3)] for i in range(3)]


def main():
    cfg = json.load(open(sys.argv[1]))
    build(cfg)
    out = {"threads": O.numThreads}
    if cfg.get("stress_at_zero", False):
        O.run(1, True)  # first step: forces of the exported state, then one move
        out["stress_step1"] = stress()
        done = 1
    else:
        done = 0
    if cfg["warmup"] > done:
        O.run(cfg["warmup"] - done, True)
    t = time.perf_counter()
    O.run(cfg["steps"], True)
    out["seconds"] = time.perf_counter() - t
    out["steps"] = cfg["steps"]
    out["n"] = len(O.bodies)
    out["stress"] = stress()
    real = [i for i in O.interactions if i.isReal]
    out["interactions"] = len(real)
    out["contacts"] = sum(1 for i in real if i.geom.penetrationDepth > 0)
    json.dump(out, open(cfg["output"], "w"))


main()
sys.exit(0)
