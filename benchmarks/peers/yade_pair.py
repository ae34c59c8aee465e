"""Two spheres in YADE: ViscElCapMat contact stiffness and Willett bridge force vs gap.

Run as ``yade -j 1 -n -x yade_pair.py CONFIG.json``. Sphere 0 at the origin, sphere 1 on +x;
both held (blockedDOFs, zero velocity). They are first put in contact (the bridge forms at
contact, as in YADE's ViscElCap law), then moved to each gap in turn; one step at each.
"""

import json
import sys

from yade import (
    Bo1_Sphere_Aabb,
    ForceResetter,
    Ig2_Sphere_Sphere_ScGeom,
    InsertionSortCollider,
    InteractionLoop,
    Ip2_ViscElCapMat_ViscElCapMat_ViscElCapPhys,
    Law2_ScGeom_ViscElCapPhys_Basic,
    NewtonIntegrator,
    O,
    Vector3,
    ViscElCapMat,
    utils,
)

cfg = json.load(open(sys.argv[1]))
r1, r2 = cfg["r1"], cfg["r2"]
mat = ViscElCapMat(
    young=cfg["young"],
    poisson=cfg["stiffness_ratio"],
    frictionAngle=0.5,
    density=2650.0,
    cn=0.0,
    cs=0.0,
    Capillar=True,
    CapillarType=cfg.get("capillar_type", "Willett_numeric"),
    Vb=cfg["volume"],
    gamma=cfg["surface_tension"],
    theta=cfg["contact_angle"],
)
O.materials.append(mat)
b0 = O.bodies.append(utils.sphere((0, 0, 0), r1, material=mat))
b1 = O.bodies.append(utils.sphere((r1 + r2 - cfg["overlap"], 0, 0), r2, material=mat))
for b in O.bodies:
    b.state.blockedDOFs = "xyzXYZ"
O.engines = [
    ForceResetter(),
    InsertionSortCollider([Bo1_Sphere_Aabb(aabbEnlargeFactor=cfg["enlarge"])]),
    InteractionLoop(
        [Ig2_Sphere_Sphere_ScGeom(interactionDetectionFactor=cfg["enlarge"])],
        [Ip2_ViscElCapMat_ViscElCapMat_ViscElCapPhys()],
        [Law2_ScGeom_ViscElCapPhys_Basic()],
    ),
    NewtonIntegrator(damping=0.0),
]
O.dt = 1e-8
O.run(1, True)
i = O.interactions[b0, b1]
out = {
    "kn": float(i.phys.kn),
    "ks": float(i.phys.ks),
    "cn": float(i.phys.cn),
    "cs": float(i.phys.cs),
    "contact_force": float(O.forces.f(b1)[0]),
    "gaps": [],
    "forces": [],
}
for gap in cfg["gaps"]:
    O.bodies[b1].state.pos = Vector3(r1 + r2 + gap, 0, 0)
    O.run(1, True)
    out["gaps"].append(gap)
    # force on sphere 1 along -x = attraction; 0 when the interaction is gone
    out["forces"].append(-float(O.forces.f(b1)[0]))
json.dump(out, open(cfg["output"], "w"))
sys.exit(0)
