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


def _run_yade(script, cfg):
    """Runs ``yade -j 1 -n -x script CONFIG.json`` on ``cfg`` (its "output" key is set here) in
    a scratch directory and returns the JSON the script wrote there."""
    with tempfile.TemporaryDirectory() as tmp:
        cfg = {**cfg, "output": str(Path(tmp) / "out.json")}
        (Path(tmp) / "cfg.json").write_text(json.dumps(cfg))
        subprocess.run(
            [YADE, "-j", "1", "-n", "-x", str(HERE / script), str(Path(tmp) / "cfg.json")],
            check=True,
            capture_output=True,
            timeout=300,
            cwd=tmp,
        )
        return json.loads((Path(tmp) / "out.json").read_text())


def yade_pair(r1, r2, volume, gaps, *, young, stiffness_ratio, gamma, theta, overlap=1e-6):
    return _run_yade(
        "yade_pair.py",
        {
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
        },
    )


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


# ------------------------------------------------------------- sheared periodic cell, 4 spheres
# Two pairs with the same branch vector d = x_b + h s - x_a = (1.8, 0, 0.86) mm (radius 1 mm,
# overlap 5.1 um) in a 20 mm periodic cell under L = diag(0, 0, -rate): "face" across the z
# face (b is the image s = (0, 0, 1) of sphere 1), "inside" in the middle of the cell. The affine
# field loads a tangential spring at the relative velocity (L d)_t; the spheres are heavy
# (density 1e6, wetdem's largest) and the run short, so that their own motion changes the force
# by < 1e-3 (the same in every code: each integrates it).
SHEAR_EDGE = 20e-3
SHEAR_RADIUS = 1e-3
SHEAR_POSITIONS = (
    (5e-3, 5e-3, 19.57e-3),
    (6.8e-3, 5e-3, 0.43e-3),
    (5e-3, 15e-3, 9.57e-3),
    (6.8e-3, 15e-3, 10.43e-3),
)
SHEAR_PAIRS = {"face": (0, 1), "inside": (2, 3)}  # (a, b): forces are those on b from a


def _wetdem_pair(inter, a, b):
    """(tangential force on b from a, normal force, overlap, branch a -> b) of wetdem's pair."""
    for k in range(len(inter["i"])):
        i, j = int(inter["i"][k]), int(inter["j"][k])
        if {i, j} == {a, b}:
            sign = 1.0 if (i, j) == (a, b) else -1.0  # interactions() gives the force on j from i
            return (
                sign * np.asarray(inter["tangential_force"][k], float),
                float(inter["normal_force"][k]),
                float(-inter["gap"][k]),
                sign * np.asarray(inter["branch"][k], float),
            )
    raise RuntimeError(f"wetdem: no interaction between spheres {a} and {b}")


def sheared_wetdem(material, *, rate, timestep, steps):
    """wetdem on the sheared 4-sphere scene: per pair the tangential force on b from a after
    ``steps`` steps (the springs load in every step: run(0) creates the contacts unloaded), the
    normal force, the overlap, the branch, and per step (tangential force, overlap)."""
    pos = np.array(SHEAR_POSITIONS)
    radii = np.full(len(pos), SHEAR_RADIUS)
    scene = wd.Scene(
        pos, radii, material, wd.PeriodicCell(np.eye(3) * SHEAR_EDGE), timestep=timestep
    )
    scene.set_velocity_gradient(np.diag([0.0, 0.0, -rate]))
    scene.run(0)
    history = {name: [] for name in SHEAR_PAIRS}
    for _ in range(steps):
        scene.run(1)
        inter = scene.interactions()
        for name, (a, b) in SHEAR_PAIRS.items():
            ft, _, overlap, _ = _wetdem_pair(inter, a, b)
            history[name].append((ft.tolist(), overlap))
    inter = scene.interactions()
    out = {}
    for name, (a, b) in SHEAR_PAIRS.items():
        ft, fn, overlap, branch = _wetdem_pair(inter, a, b)
        out[name] = {
            "tangential_force": ft.tolist(),
            "normal_force": fn,
            "overlap": overlap,
            "branch": branch.tolist(),
            "history": history[name],
        }
    return out


def _affine_estimate(kt, rate, timestep, steps):
    """-kt steps dt (L d)_t at the initial geometry: the spring of spheres that do not move."""
    d = np.array(SHEAR_POSITIONS[1]) - np.array(SHEAR_POSITIONS[0]) + [0.0, 0.0, SHEAR_EDGE]
    n = d / np.linalg.norm(d)
    ld = np.array([0.0, 0.0, -rate * d[2]])
    return (-kt * steps * timestep * (ld - ld.dot(n) * n)).tolist()


def sheared_vs_yade(
    *,
    rate=1.0,
    timestep=1e-6,
    steps=10,
    density=1e6,
    young=50e6,
    stiffness_ratio=0.5,
    friction_deg=30.0,
):
    """YADE (yade_sheared.py) and wetdem's linear law on the sheared 4-sphere scene.

    YADE runs: "frict" (FrictMat, Cundall-Strack, Ig2 avoidGranularRatcheting off: the same
    relative velocity as wetdem), "frict_default" (ratcheting correction on, YADE's default),
    "viscel" (ViscElMat, cn = cs = 0), "viscelcap" (ViscElCapMat, Capillar off, cn = cs = 0).
    YADE's kn = 2 Y R1 R2/(R1+R2) and ks = poisson kn for both material families, as wetdem's
    linear law with P = poisson. YADE does O.run(steps + 1): it creates the contacts in its
    first step and applies a velGrad set from Python only at the end of it (NewtonIntegrator
    reads Cell.nextVelGrad after the interaction loop), so its springs load in ``steps`` steps.
    Per run and pair: the shear force on b from a (YADE's shearForce is the force on id2),
    the normal force, cellDist (of b seen from a), the normal, the overlap and the ratcheting
    factor (R1+R2)/(R1+R2-overlap) of YADE's last step; plus wetdem's values, the spring of
    still spheres, and ``viscel_face_factor`` = (d_z - 2 Lz s_z) / d_z at the start: what
    ViscEl's sign of shiftVel makes of the shear velocity across the face (the ratio of
    (L (d - 2 h s))_t to (L d)_t for L = diag(0, 0, -rate); constant under the affine field,
    which scales d_z and Lz alike).
    """
    mat = wd.Material.linear(
        young=young,
        stiffness_ratio=stiffness_ratio,
        friction_angle=math.radians(friction_deg),
        density=density,
    )
    w = sheared_wetdem(mat, rate=rate, timestep=timestep, steps=steps)
    kn = 2 * young * SHEAR_RADIUS * SHEAR_RADIUS / (2 * SHEAR_RADIUS)
    runs = [
        ("frict", "frict", False),
        ("frict_default", "frict", True),
        ("viscel", "viscel", False),
        ("viscelcap", "viscelcap", False),
    ]
    y = _run_yade(
        "yade_sheared.py",
        {
            "cell": [SHEAR_EDGE] * 3,
            "positions": [list(x) for x in SHEAR_POSITIONS],
            "radii": [SHEAR_RADIUS] * len(SHEAR_POSITIONS),
            "runs": [{"name": n, "law": law, "avoid_granular_ratcheting": r} for n, law, r in runs],
            "young": young,
            "stiffness_ratio": stiffness_ratio,
            "friction_deg": friction_deg,
            "density": density,
            "timestep": timestep,
            "vel_grad": [[0.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, -rate]],
            "steps": steps + 1,
        },
    )
    ks = stiffness_ratio * kn
    dz = SHEAR_POSITIONS[1][2] + SHEAR_EDGE - SHEAR_POSITIONS[0][2]
    out = {
        "wetdem": w,
        "affine_estimate": _affine_estimate(ks, rate, timestep, steps),
        "viscel_face_factor": (dz - 2 * SHEAR_EDGE) / dz,
    }
    for name, _, _ in runs:
        res = y[name]
        pairs = {}
        for pname, (a, b) in SHEAR_PAIRS.items():
            rec = None
            for i in res["interactions"]:
                if {i["id1"], i["id2"]} == {a, b}:
                    rec = i
            if rec is None:
                raise RuntimeError(f"YADE {name}: no interaction between {a} and {b}")
            sign = 1.0 if (rec["id1"], rec["id2"]) == (a, b) else -1.0
            pen = rec["penetration_depth"]
            pairs[pname] = {
                "shear_force": (sign * np.array(rec["shear_force"])).tolist(),
                "normal_force": float(np.linalg.norm(rec["normal_force"])),
                "cell_dist": (sign * np.array(rec["cell_dist"], float)).tolist(),
                "normal": (sign * np.array(rec["normal"])).tolist(),
                "penetration_depth": pen,
                # ScGeom's avoidGranularRatcheting factor (R1 + R2) / (R1 + R2 - overlap)
                "ratcheting_factor": 2 * SHEAR_RADIUS / (2 * SHEAR_RADIUS - pen),
                "ks": rec["ks"],
                "kn": rec["kn"],
            }
        out[name] = pairs
    out["kn_wetdem"] = kn
    out["ks_wetdem"] = ks
    return out


def _read_last_snapshot(path):
    """(timestep, {id: (x, y, z, fx, fy, fz)}) of the last snapshot of a LIGGGHTS dump."""
    lines = Path(path).read_text().splitlines()
    k = max(i for i, line in enumerate(lines) if line.startswith("ITEM: ATOMS"))
    t = max(i for i, line in enumerate(lines[:k]) if line.startswith("ITEM: TIMESTEP"))
    n = int(lines[t + 3])
    rows = {}
    for line in lines[k + 1 : k + 1 + n]:
        p = line.split()
        rows[int(p[0])] = np.array([float(v) for v in p[1:7]])
    return int(lines[t + 1]), rows


def sheared_vs_liggghts(
    *,
    rate=1.0,
    timestep=1e-6,
    steps=10,
    density=1e6,
    young=50e6,
    poisson=0.25,
    friction_deg=30.0,
):
    """LIGGGHTS Hertz (``fix deform ... remap x`` and, cfg affine_velocity, ``velocity ramp`` +
    ``remap v``) and wetdem's Hertz-Mindlin on the sheared 4-sphere scene.

    Restitution 1 in LIGGGHTS (beta = 0: neither its normal nor its tangential dashpot, which
    wetdem does not have) and None in wetdem. LIGGGHTS' per-atom force on b is split along the
    normal of the geometry its pair style saw: fix deform changes the box at the end of a step,
    so the forces of step N see the box of step N - 1 (Lz0 (1 - rate (N - 1) dt), engineering
    rate about the box centre); with remap x the dumped positions were remapped after the
    forces, which is undone here. Returned per mode and pair: tangential and normal force on b,
    the overlap, the Hertz force at that overlap; wetdem's values; and ``predicted``, the force
    of LIGGGHTS' total-displacement spring Ft = -kt(now) sum(v_t dt) on wetdem's trajectory:
    kt(LIGGGHTS' overlap now) x sum over wetdem's steps of (its increment / its kt then).
    """
    from liggghts_run import run, write_data

    mat = wd.Material.hertz_mindlin(
        young=young,
        poisson=poisson,
        friction_angle=math.radians(friction_deg),
        density=density,
    )
    w = sheared_wetdem(mat, rate=rate, timestep=timestep, steps=steps)
    es, gs = mat.effective_modulus, mat.effective_shear_modulus
    rs = 0.5 * SHEAR_RADIUS

    def hertz(overlap):
        return 4.0 / 3.0 * es * math.sqrt(rs) * overlap**1.5

    def kt(overlap):
        return 8.0 * gs * math.sqrt(rs * overlap)

    # -sum of v_t dt over wetdem's steps: its increments of the force over its kt of the step
    slip = {}
    for name, rec in w.items():
        u, prev = np.zeros(3), np.zeros(3)
        for ft, overlap in rec["history"]:
            ft = np.array(ft)
            u += (ft - prev) / kt(overlap)
            prev = ft
        slip[name] = u
    lz0 = SHEAR_EDGE
    lz_seen = lz0 * (1.0 - rate * (steps - 1) * timestep)  # box of step N - 1
    lz_end = lz0 * (1.0 - rate * steps * timestep)
    out = {"wetdem": w, "box_z_seen": lz_seen}
    for mode in ("remap_x", "remap_v"):
        with tempfile.TemporaryDirectory() as tmp:
            t = Path(tmp)
            radii = np.full(len(SHEAR_POSITIONS), SHEAR_RADIUS)
            write_data(t / "data", np.array(SHEAR_POSITIONS), radii, np.eye(3) * lz0, density)
            cfg = {
                "data": str(t / "data"),
                "young": young,
                "poisson": poisson,
                "friction_deg": friction_deg,
                "restitution": 1.0,
                "timestep": timestep,
                "strain_rate": rate,
                "affine_velocity": mode == "remap_v",
                "box_z": lz0,
                "skin": 0.25 * SHEAR_RADIUS,
                "sort": False,
                "warmup": 0,
                "steps": steps,
                "dump": str(t / "dump"),
                "dump_every": steps,
            }
            run(cfg, t)
            step, rows = _read_last_snapshot(t / "dump")
        if step != steps:
            raise RuntimeError(f"LIGGGHTS {mode}: last dump at step {step}, not {steps}")
        pairs = {}
        for name, (a, b) in SHEAR_PAIRS.items():
            xa, xb = rows[a + 1][:3].copy(), rows[b + 1][:3].copy()
            if mode == "remap_x":  # undo the end-of-step remap (fractional z kept)
                c = 0.5 * lz0
                xa[2] = c + (xa[2] - c) * lz_seen / lz_end
                xb[2] = c + (xb[2] - c) * lz_seen / lz_end
            d = xb - xa
            d[2] -= lz_seen * round(d[2] / lz_seen)
            dist = float(np.linalg.norm(d))
            n = d / dist
            f = rows[b + 1][3:]
            fn = float(f.dot(n))
            ft = f - fn * n
            overlap = 2 * SHEAR_RADIUS - dist
            pairs[name] = {
                "tangential_force": ft.tolist(),
                "normal_force": fn,
                "overlap": overlap,
                "hertz_force": hertz(overlap),
                "normal_z": float(n[2]),
                "predicted": (kt(overlap) * slip[name]).tolist() if mode == "remap_v" else None,
            }
        out[mode] = pairs
    return out
