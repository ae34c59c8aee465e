"""LIGGGHTS side of the peer benchmark: writes a data file and an input script from an
exported packing, runs Debian's ``liggghts`` (MPI ranks, no threads) and parses the result.

Scenes: "dry" = ``pair_style gran model hertz tangential history``; "wet" = the same plus
``cohesion easo/capillary/viscous`` (LIGGGHTS 3.8.0). The timed figure is LIGGGHTS' own
"Loop time" of the second ``run`` (set-up, neighbour build of the run start and I/O excluded).
"""

from __future__ import annotations

import math
import re
import shutil
import subprocess
from pathlib import Path

import numpy as np

LIGGGHTS = shutil.which("liggghts")
MPIRUN = shutil.which("mpirun")


def _g(x) -> str:
    """A number as LIGGGHTS reads it, all digits kept."""
    return f"{float(x):.17g}"


def available() -> bool:
    return LIGGGHTS is not None


def version() -> str:
    import tempfile

    with tempfile.TemporaryDirectory() as tmp:  # liggghts -h still writes log.liggghts
        cmd = [LIGGGHTS, "-h", "-log", "none"]
        out = subprocess.run(cmd, capture_output=True, text=True, timeout=60, cwd=tmp).stdout
    m = re.search(r"Version (.*?),", out)
    return m.group(1) if m else "unknown"


def textbook_restitution(beta: float) -> float:
    """LIGGGHTS' hertz dashpot uses beta = ln e / sqrt(ln^2 e + pi^2): the e giving ``beta``."""
    if beta <= 0:
        return 1.0
    return math.exp(-math.pi * beta / math.sqrt(1.0 - beta * beta))


def liquid_content_for(radii, i, j, volume) -> float:
    """surfaceLiquidContent (liquid volume / particle volume, the same on every particle)
    for which the mean LIGGGHTS bridge volume over the pairs (i, j) equals ``volume``.

    LIGGGHTS 3.8.0 (cohesion_model_easo_capillary_viscous.h) takes for a pair
    V = 1/2 V_i (1 - sqrt(1 - R_j^2/(R_i+R_j)^2)) + 1/2 V_j (1 - sqrt(1 - R_i^2/(R_i+R_j)^2)),
    V_k = 4/3 pi R_k^3 c (its doc's "0.05 (V_i + V_j)" is not what the code does).
    """
    return float(volume / np.mean(bridge_volume(radii[i], radii[j], 1.0)))


def bridge_volume(ri, rj, content):
    """LIGGGHTS 3.8.0's bridge volume of a pair for a surface liquid content ``content``."""
    ri, rj = np.asarray(ri, float), np.asarray(rj, float)
    s = ri + rj
    vi = 4.0 / 3.0 * np.pi * ri**3 * content
    vj = 4.0 / 3.0 * np.pi * rj**3 * content
    return 0.5 * vi * (1 - np.sqrt(1 - rj**2 / s**2)) + 0.5 * vj * (1 - np.sqrt(1 - ri**2 / s**2))


def write_data(path, positions, radii, cell, density, types=None):
    lx, ly, lz = (float(cell[k, k]) for k in range(3))
    if np.count_nonzero(cell - np.diag(np.diag(cell))):
        raise ValueError("LIGGGHTS export: only an orthogonal cell is supported")
    types = np.ones(len(radii), int) if types is None else types
    with open(path, "w") as f:
        f.write("wetdem packing\n\n")
        f.write(f"{len(radii)} atoms\n1 atom types\n\n")
        f.write(f"0 {_g(lx)} xlo xhi\n0 {_g(ly)} ylo yhi\n0 {_g(lz)} zlo zhi\n\nAtoms\n\n")
        for k, (x, r) in enumerate(zip(positions, radii)):
            # atom_style granular: id type diameter density x y z
            xs = " ".join(_g(c) for c in x)
            f.write(f"{k + 1} {types[k]} {_g(2 * r)} {_g(density)} {xs}\n")


def script(cfg) -> str:
    """The input script. cfg keys: data, young, poisson, friction, restitution, timestep,
    strain_rate, warmup, steps, skin, wet (dict or None), dump (path or None), fix_move
    (velocity of atom 2 along x, two-sphere checks), thermo_every; affine_velocity and box_z
    (the cell's length along z, from 0): start the atoms on the affine velocity field of the
    strain rate and deform with ``remap v`` (ghosts across the periodic faces get the box's
    velocity), so that contacts see the mean strain rate; without it, ``remap x`` moves the
    positions affinely and the velocities stay peculiar: no contact sees the mean strain rate."""
    mu = math.tan(math.radians(cfg["friction_deg"]))
    lines = [
        "atom_style granular",
        "atom_modify map array" + ("" if cfg.get("sort", True) else " sort 0 0.0"),
        "boundary p p p",
        "newton off",
        "communicate single vel yes",
        "units si",
        f"read_data {cfg['data']}",
        f"neighbor {_g(cfg['skin'])} bin",
        "neigh_modify delay 0",
        f"fix m1 all property/global youngsModulus peratomtype {_g(cfg['young'])}",
        f"fix m2 all property/global poissonsRatio peratomtype {_g(cfg['poisson'])}",
        f"fix m3 all property/global coefficientRestitution peratomtypepair 1 "
        f"{_g(cfg['restitution'])}",
        f"fix m4 all property/global coefficientFriction peratomtypepair 1 {_g(mu)}",
    ]
    pair = "pair_style gran model hertz tangential history"
    wet = cfg.get("wet")
    if wet:
        pair += " cohesion easo/capillary/viscous"
        lines += [
            f"fix m5 all property/global surfaceTension scalar {_g(wet['surface_tension'])}",
            f"fix m6 all property/global contactAngle peratomtype {_g(wet['contact_angle'])}",
            "fix m7 all property/global fluidViscosity scalar 0.0",
            "fix m8 all property/global minSeparationDistanceRatio scalar 0.01",
            f"fix m9 all property/global maxSeparationDistanceRatio scalar {_g(wet['max_ratio'])}",
            f"fix m10 all property/global surfaceLiquidContentInitial scalar "
            f"{_g(wet['liquid_content'])}",
        ]
    # wetdem's Hertz-Mindlin law damps the normal part only; LIGGGHTS' hertz model also damps
    # the tangential one unless told not to (normal_model_hertz.h, tangential_damping)
    if not cfg.get("tangential_damping", False):
        pair += " tangential_damping off"
    lines += [
        pair,
        "pair_coeff * *",
        f"timestep {_g(cfg['timestep'])}",
    ]
    if cfg.get("fix_move") is None:
        lines.append("fix integr all nve/sphere")
    if cfg.get("strain_rate"):
        remap = "x"
        if cfg.get("affine_velocity"):
            lz = cfg["box_z"]
            lines.append(
                f"velocity all ramp vz 0.0 {_g(-cfg['strain_rate'] * lz)} z 0.0 {_g(lz)} "
                "sum yes units box"
            )
            remap = "v"
        lines.append(f"fix strain all deform 1 z erate {_g(-cfg['strain_rate'])} remap {remap}")
    if cfg.get("fix_move") is not None:
        lines += [
            "group mover id 2",
            "group still id 1",
            "fix mv0 still move linear 0.0 0.0 0.0",
            f"fix mv mover move linear {_g(cfg['fix_move'])} 0.0 0.0",
        ]
    lines += [
        "compute str all pressure thermo_temp virial",
        "thermo_style custom step atoms c_str[1] c_str[2] c_str[3] c_str[4] c_str[5] c_str[6]",
        "thermo_modify format float %.12g norm no lost ignore",
        f"thermo {cfg.get('thermo_every', 1000000)}",
    ]
    if cfg.get("dump"):
        lines.append(
            f"dump d1 all custom {cfg.get('dump_every', 1)} {cfg['dump']} id x y z fx fy fz"
        )
        lines.append('dump_modify d1 sort id format "%d %.16g %.16g %.16g %.16g %.16g %.16g"')
    lines += [f"run {cfg['warmup']}", f"run {cfg['steps']}"]
    return "\n".join(lines) + "\n"


_LOOP = re.compile(r"Loop time of ([0-9.eE+-]+) on (\d+) procs for (\d+) steps with (\d+) atoms")


def parse_log(text: str) -> dict:
    loops = _LOOP.findall(text)
    if not loops:
        raise RuntimeError("LIGGGHTS: no 'Loop time' in the log:\n" + text[-3000:])
    sec, procs, steps, atoms = loops[-1]
    # thermo rows: step atoms pxx pyy pzz pxy pxz pyz
    rows = re.findall(
        r"^\s*(\d+)\s+(\d+)\s+([-0-9.eE+]+)\s+([-0-9.eE+]+)\s+([-0-9.eE+]+)\s+([-0-9.eE+]+)"
        r"\s+([-0-9.eE+]+)\s+([-0-9.eE+]+)\s*$",
        text,
        re.M,
    )
    stress = {}
    for r in rows:
        xx, yy, zz, xy, xz, yz = (float(x) for x in r[2:])
        stress[int(r[0])] = [[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]]
    nb = re.search(r"Neighbor list builds = (\d+)", text.split("Loop time")[-1])
    return {
        "seconds": float(sec),
        "procs": int(procs),
        "steps": int(steps),
        "n": int(atoms),
        "stress": stress,  # step -> (3, 3) [Pa], compression positive (LAMMPS pressure)
        "neighbor_builds": int(nb.group(1)) if nb else None,
    }


def run(cfg, workdir, procs=1, timeout=3600) -> dict:
    workdir = Path(workdir)
    workdir.mkdir(parents=True, exist_ok=True)
    inp = workdir / "in.liggghts"
    inp.write_text(script(cfg))
    cmd = [LIGGGHTS, "-in", str(inp), "-log", "none", "-nocite", "-echo", "none"]
    if procs > 1:
        if MPIRUN is None:
            raise RuntimeError("mpirun not found: LIGGGHTS runs on more cores through MPI only")
        cmd = [
            MPIRUN,
            "--allow-run-as-root",
            "--oversubscribe",
            "--mca",
            "mpi_yield_when_idle",
            "1",
            "-np",
            str(procs),
            *cmd,
        ]
    res = subprocess.run(cmd, capture_output=True, text=True, cwd=workdir, timeout=timeout)
    if res.returncode != 0:
        raise RuntimeError(f"LIGGGHTS failed ({res.returncode}):\n{res.stdout[-3000:]}{res.stderr}")
    out = parse_log(res.stdout)
    # LIGGGHTS compiles a fast path only for the model combinations of its whitelist
    out["whitelisted"] = "not located in any whitelist" not in res.stdout
    return out
