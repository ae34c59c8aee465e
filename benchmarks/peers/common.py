"""Shared pieces of the peer-code benchmark: the fixed scenes, their packings, their export.

Every code starts from the same state: the positions, radii and periodic cell of a wetdem
packing (compacted to 10 kPa, then exported), zero velocities and no contact history.
"""

from __future__ import annotations

import dataclasses
import json
import math
import os
from pathlib import Path

import numpy as np

import wetdem as wd

HERE = Path(__file__).resolve().parent

# ----------------------------------------------------------------- fixed scene parameters
D_MIN, D_MAX = 1.0e-3, 3.0e-3  # diameters uniform by mass, dmax/dmin = 3 [m]
DENSITY = 2650.0  # [kg/m^3]
STRESS = 10e3  # packing stress [Pa]
YOUNG = 50e6  # Y of the linear law and E of Hertz-Mindlin [Pa]
STIFFNESS_RATIO = 0.5  # P = kt / kn (linear)
POISSON = 0.25  # nu (Hertz-Mindlin)
FRICTION_DEG = 30.0
LOCAL_DAMPING = 0.2  # Cundall / NewtonIntegrator damping (linear scenes)
RESTITUTION = 0.5  # Hertz scenes: viscous dashpot in both codes, no local damping
SURFACE_TENSION = 0.0728  # [N/m]
CONTACT_ANGLE = 0.0  # [rad]; LIGGGHTS uses 0.5 theta_i theta_j, the same only at 0
BRIDGE_VOLUME_STAR = 1e-3  # V / R_mean^3 of every bridge (wet scenes)
INERTIAL_NUMBER = 1e-3  # axial strain rate of the timed runs
SEED = 1


def cache_dir() -> Path:
    d = Path(os.environ.get("WETDEM_PEERS_CACHE", HERE.parent.parent / "build" / "peers-cache"))
    d.mkdir(parents=True, exist_ok=True)
    return d


def linear_material():
    return wd.Material.linear(
        young=YOUNG,
        stiffness_ratio=STIFFNESS_RATIO,
        friction_angle=math.radians(FRICTION_DEG),
        density=DENSITY,
    )


def hertz_material(restitution=RESTITUTION):
    return wd.Material.hertz_mindlin(
        young=YOUNG,
        poisson=POISSON,
        friction_angle=math.radians(FRICTION_DEG),
        density=DENSITY,
        restitution=restitution,
    )


def strain_rate() -> float:
    """Axial strain rate [1/s] at the inertial number of the timed runs, d = mean diameter."""
    d = 0.5 * (D_MIN + D_MAX)
    return INERTIAL_NUMBER / (d * math.sqrt(DENSITY / STRESS))


@dataclasses.dataclass
class Packing:
    """An exported packing: the one input shared by the three codes."""

    law: str  # contact law it was compacted with ("linear" or "hertz_mindlin")
    positions: np.ndarray  # (N, 3) [m], inside [0, L)
    radii: np.ndarray  # (N,) [m]
    cell: np.ndarray  # (3, 3) cell vectors as columns [m] (diagonal here)
    timestep: float  # [s], used by every code
    report: dict

    @property
    def n(self) -> int:
        return len(self.radii)

    def save(self, path) -> None:
        np.savez(
            path,
            positions=self.positions,
            radii=self.radii,
            cell=self.cell,
            timestep=self.timestep,
            law=self.law,
            report=json.dumps(self.report),
        )

    @classmethod
    def load(cls, path) -> Packing:
        with np.load(path, allow_pickle=False) as z:
            return cls(
                str(z["law"]),
                z["positions"],
                z["radii"],
                z["cell"],
                float(z["timestep"]),
                json.loads(str(z["report"])),
            )


BASE = 500  # spheres of the compacted packing that larger scenes tile


def packing(n: int, law: str, seed: int = SEED, verbose=True) -> Packing:
    """The scene's packing of ``n`` spheres.

    ``n = BASE k^3`` with k > 1: the compacted BASE-sphere packing tiled k x k x k (an exact
    periodic copy: the same contacts, forces and stress, k^3 times the work per step; on the
    shared 2-core machine compacting thousands of spheres took longer than the time we had).
    Otherwise a packing of n spheres compacted by :func:`compacted`.
    """
    k = round((n / BASE) ** (1 / 3))
    if n != BASE and k > 1 and k**3 * BASE == n:
        return tiled(packing(BASE, law, seed, verbose), k)
    return compacted(n, law, seed, verbose)


def tiled(p: Packing, k: int) -> Packing:
    """``p`` repeated k x k x k times in a cell k times larger (orthogonal cells)."""
    edge = np.diag(p.cell)
    shifts = np.array([(a, b, c) for a in range(k) for b in range(k) for c in range(k)]) * edge
    pos = (p.positions[None, :, :] + shifts[:, None, :]).reshape(-1, 3)
    radii = np.tile(p.radii, k**3)
    report = dict(p.report, tiled_from=p.n, tiles=k**3)
    return Packing(p.law, pos, radii, p.cell * k, p.timestep, report)


def compacted(n: int, law: str, seed: int = SEED, verbose=True) -> Packing:
    """The dense packing of the scene (compaction friction 0, then the material's friction,
    10 kPa), built once and cached on disk (same seed, same bits)."""
    path = cache_dir() / f"packing-{law}-{n}-{seed}.npz"
    if path.exists():
        return Packing.load(path)
    mat = linear_material() if law == "linear" else hertz_material(restitution=None)
    psd = wd.psd.uniform_by_mass(D_MIN, D_MAX)
    scene, rep = wd.packing.periodic(
        n, psd, mat, stress=STRESS, compaction_friction=0.0, seed=seed, tolerance=1e-2
    )
    cell = scene.cell_matrix
    # wrap into [0, L) with the cell's fractional coordinates
    frac = np.linalg.solve(cell, scene.positions.T).T
    frac -= np.floor(frac)
    pos = frac @ cell.T
    if law == "linear":
        dt = scene.timestep
    else:  # the scene's Hertz step (0.2 x Rayleigh), the same for the dashpot variant
        dt = wd.Scene(pos, scene.radii, hertz_material(), wd.PeriodicCell(cell)).timestep
    report = dataclasses.asdict(rep)
    report["stress"] = [float(x) for x in np.atleast_1d(rep.stress)]
    p = Packing(law, pos, np.array(scene.radii), cell, dt, report)
    p.save(path)
    if verbose:
        print(
            f"packing {law} n={n}: porosity {rep.porosity:.3f}, Z {rep.coordination:.2f}, "
            f"{rep.steps} steps, {rep.seconds:.0f} s"
        )
    return p


def mean_radius(p: Packing) -> float:
    return float(np.mean(p.radii))


def bridge_volume(p: Packing) -> float:
    """Volume of every bridge of the wet scenes [m^3]: V* = V / R_mean^3."""
    return BRIDGE_VOLUME_STAR * mean_radius(p) ** 3
