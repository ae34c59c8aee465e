"""A few spheres in a periodic YADE cell under a constant velocity gradient: the tangential
force that the affine field loads into each contact, for several contact laws.

Run as ``yade -j 1 -n -x yade_sheared.py CONFIG.json``. CONFIG: ``cell`` (edge lengths [m],
orthogonal cell), ``positions`` (N x 3, inside the cell), ``radii``, ``runs`` (a list of
{"name", "law", "avoid_granular_ratcheting"}; law "frict" = FrictMat +
Law2_ScGeom_FrictPhys_CundallStrack, "viscel" = ViscElMat + Law2_ScGeom_ViscElPhys_Basic,
"viscelcap" = ViscElCapMat with Capillar off + Law2_ScGeom_ViscElCapPhys_Basic, the last two
with cn = cs = 0; avoid_granular_ratcheting is Ig2_Sphere_Sphere_ScGeom's flag, YADE's default
True, which multiplies the translational relative velocity of ScGeom's shear increment, used by
Cundall-Strack but not by the ViscEl laws, by (R1 + R2) / (R1 + R2 - overlap)), ``young``,
``stiffness_ratio`` (YADE's "poisson", ks / kn), ``friction_deg``, ``density``, ``timestep``,
``vel_grad`` (3 x 3, set before the first step), ``steps`` and ``output``. Each law runs the
same scene from the same start (zero velocities, no contact history), with no damping.

Out (JSON), per run name: every real interaction (id1, id2, cellDist, shearForce and normalForce:
the force on id2 from id1, penetrationDepth and normal of the last step's geometry, ks, kn),
the bodies' positions, velocities (YADE's: the affine field included) and spins, and the cell.

Step count: YADE applies a velGrad set from Python at the end of the first step (NewtonIntegrator
takes it from Cell.nextVelGrad after the interaction loop) and the interactions are created in
that step, so O.run(steps) loads the springs in steps - 1 steps.
"""

import json
import math
import sys

from yade import (
    Bo1_Sphere_Aabb,
    ForceResetter,
    FrictMat,
    Ig2_Sphere_Sphere_ScGeom,
    InsertionSortCollider,
    InteractionLoop,
    Ip2_FrictMat_FrictMat_FrictPhys,
    Ip2_ViscElCapMat_ViscElCapMat_ViscElCapPhys,
    Ip2_ViscElMat_ViscElMat_ViscElPhys,
    Law2_ScGeom_FrictPhys_CundallStrack,
    Law2_ScGeom_ViscElCapPhys_Basic,
    Law2_ScGeom_ViscElPhys_Basic,
    Matrix3,
    NewtonIntegrator,
    O,
    Vector3,
    ViscElCapMat,
    ViscElMat,
    utils,
)


def material(law, cfg):
    common = dict(
        young=cfg["young"],
        poisson=cfg["stiffness_ratio"],
        frictionAngle=math.radians(cfg["friction_deg"]),
        density=cfg["density"],
    )
    if law == "frict":
        return (
            FrictMat(**common),
            Ip2_FrictMat_FrictMat_FrictPhys(),
            (Law2_ScGeom_FrictPhys_CundallStrack()),
        )
    if law == "viscel":
        return (
            ViscElMat(cn=0.0, cs=0.0, **common),
            Ip2_ViscElMat_ViscElMat_ViscElPhys(),
            (Law2_ScGeom_ViscElPhys_Basic()),
        )
    if law == "viscelcap":
        mat = ViscElCapMat(cn=0.0, cs=0.0, Capillar=False, **common)
        return mat, Ip2_ViscElCapMat_ViscElCapMat_ViscElCapPhys(), Law2_ScGeom_ViscElCapPhys_Basic()
    raise ValueError(f"unknown law {law!r}")


def vec(v):
    return [float(v[k]) for k in range(3)]


def run(law, ratcheting, cfg):
    O.reset()
    O.periodic = True
    a, b, c = cfg["cell"]
    O.cell.hSize = Matrix3(a, 0, 0, 0, b, 0, 0, 0, c)
    mat, ip2, law2 = material(law, cfg)
    O.materials.append(mat)
    for x, r in zip(cfg["positions"], cfg["radii"]):
        O.bodies.append(utils.sphere(Vector3(*x), r, material=mat))
    O.engines = [
        ForceResetter(),
        InsertionSortCollider([Bo1_Sphere_Aabb()]),
        InteractionLoop(
            [Ig2_Sphere_Sphere_ScGeom(avoidGranularRatcheting=ratcheting)], [ip2], [law2]
        ),
        NewtonIntegrator(damping=0.0),
    ]
    O.dt = cfg["timestep"]
    O.cell.velGrad = Matrix3(*[float(x) for row in cfg["vel_grad"] for x in row])
    O.run(cfg["steps"], True)
    inter = []
    for i in O.interactions:
        if not i.isReal:
            continue
        inter.append(
            {
                "id1": int(i.id1),
                "id2": int(i.id2),
                "cell_dist": [int(i.cellDist[k]) for k in range(3)],
                "shear_force": vec(i.phys.shearForce),
                "normal_force": vec(i.phys.normalForce),
                "penetration_depth": float(i.geom.penetrationDepth),
                "normal": vec(i.geom.normal),
                "kn": float(i.phys.kn),
                "ks": float(i.phys.ks),
            }
        )
    return {
        "interactions": inter,
        "positions": [vec(b.state.pos) for b in O.bodies],
        "velocities": [vec(b.state.vel) for b in O.bodies],
        "spins": [vec(b.state.angVel) for b in O.bodies],
        "cell": [vec(O.cell.hSize.col(k)) for k in range(3)],
        "iterations": int(O.iter),
    }


cfg = json.load(open(sys.argv[1]))
out = {r["name"]: run(r["law"], bool(r["avoid_granular_ratcheting"]), cfg) for r in cfg["runs"]}
json.dump(out, open(cfg["output"], "w"))
sys.exit(0)
