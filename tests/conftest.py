"""Shared helpers for the tests: seeded random sphere gases and packings."""

from __future__ import annotations

import numpy as np
import pytest

import wetdem as wd


def random_gas(n, r_min, r_max, *, solid_fraction=0.1, periodic=True, seed=0, margin=0.0):
    """n non-overlapping spheres, radii uniform in [r_min, r_max], in a cube sized for the
    given solid fraction. Returns (positions (n, 3), radii (n,), edge length)."""
    rng = np.random.default_rng(seed)
    radii = rng.uniform(r_min, r_max, n)
    radii = radii[np.argsort(-radii)]  # place large ones first
    edge = (np.sum(4 / 3 * np.pi * radii**3) / solid_fraction) ** (1 / 3)
    pos = np.empty((n, 3))
    for i, r in enumerate(radii):
        for _ in range(10000):
            if periodic:
                x = rng.uniform(0, edge, 3)
            else:
                x = rng.uniform(r + margin, edge - r - margin, 3)
            d = pos[:i] - x
            if periodic:
                d -= edge * np.round(d / edge)
            if i == 0 or np.all(np.einsum("ij,ij->i", d, d) >= (radii[:i] + r) ** 2):
                pos[i] = x
                break
        else:
            raise RuntimeError("could not place sphere; lower the solid fraction")
    perm = rng.permutation(n)
    return pos[perm], radii[perm], edge


def compact(scene, stress, *, tol=1e-3, max_steps=200000, chunk=2000, gain=None, max_rate=None):
    """Servo all three axes to an isotropic stress [Pa] until the stress is within 1 % and the
    unbalanced force ratio below ``tol``. Returns the steps used. Servo rates default to the
    time scale of the scene (at most 5e-4 strain per step)."""
    fast = 0.5 / (1000 * scene.timestep)
    max_rate = fast if max_rate is None else max_rate
    gain = fast if gain is None else gain
    for k in range(3):
        scene.set_stress_target(k, stress, gain=gain, max_rate=max_rate)
    done = 0
    while done < max_steps:
        scene.run(chunk)
        done += chunk
        s = np.diag(scene.stress())
        if np.all(np.abs(s / stress - 1) < 0.01) and scene.unbalanced_force_ratio() < tol:
            return done
    raise RuntimeError(f"compaction did not converge in {max_steps} steps: stress {s}")


@pytest.fixture
def linear_material():
    # seed 003's grains: Y = 50 MPa, P = 0.5, phi = 30 degrees
    return wd.Material.linear(young=50e6, stiffness_ratio=0.5, friction_angle=np.radians(30))
