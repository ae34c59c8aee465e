"""The particle pass's lane path gives the bits of its per-particle path.

Reference: the per-particle code of Scene::particle_pass itself (``Scene._core.lane_kicks =
False`` forces it for every step). In the middle of a run the pass sums each block's pair
records three lanes at a time and damps and kicks the block lane by lane
(cpp/wetdem/pair_sums.hpp, cpp/wetdem/kick.hpp), with the same operations in the same order per
component; every output array must match bit for bit. The scenes cover each branch of those
kernels: damping on and off, rotations on and off, walls with gravity, a wet drying path, a
general velocity gradient, spheres starting at rest (zero velocities: the damping's +-0 case),
and 1 and 2 threads (the records summed by one thread were written by the other).
"""

from __future__ import annotations

import functools

import numpy as np
import pytest
from conftest import random_gas

import wetdem as wd

N = 2500  # spheres; 6000 for the two-thread cases (the pair loop splits its blocks there)


@functools.cache
def gas(n):
    return random_gas(n, 0.5e-3, 1.5e-3, solid_fraction=0.35, seed=7)


def run(lanes, *, threads=1, n=N, law="linear", damping=0.2, rotations=True, walls=False,
        gravity=None, water=None, shear=False, at_rest=False, steps=600):  # fmt: skip
    pos, r, edge = gas(n)
    mat = (
        wd.Material.linear(young=50e6, friction_angle=0.5, restitution=0.6)
        if law == "linear"
        else wd.Material.hertz_mindlin(young=70e9, friction_angle=0.5, restitution=0.6)
    )
    vel = None if at_rest else np.random.default_rng(3).normal(0, 0.05, (n, 3))
    dom = wd.WallBox([0, 0, 0], [edge] * 3) if walls else wd.PeriodicCell(edge)
    with wd.num_threads(threads):
        s = wd.Scene(pos, r, mat, dom, velocities=vel, local_damping=damping,
                     rotations=rotations, gravity=gravity)  # fmt: skip
        s._core.lane_kicks = lanes
        if water is not None:
            s.wet(water)
        if shear:
            rate = 1e-4 / s.timestep
            g = rate * np.array([[-0.4, 1.0, 0.3], [0.2, -0.3, 0.7], [0.5, 0.1, -0.6]])
            s.set_velocity_gradient(g)
        elif not walls:
            for k in range(3):
                s.set_stress_target(k, 5e3, gain=1.0, max_rate=20.0)
        # (three runs: each starts and ends with the per-particle halves)
        s.run(steps // 2)
        s.run(1)
        s.run(steps - steps // 2 - 1)
    if s._core.error:
        raise RuntimeError(s._core.error)
    out = [s.positions, s.velocities, s.angular_velocities, s.forces, s.torques, s.stress()]
    return [np.array(a) for a in out], s._core.lane_steps, s.interactions()


CASES = {
    "linear": dict(),
    "hertz": dict(law="hertz"),
    "no damping": dict(damping=0.0),
    "no rotations": dict(rotations=False),
    "no rotations, no damping": dict(rotations=False, damping=0.0),
    "walls and gravity, at rest": dict(walls=True, gravity=[0, 0, -9.81], at_rest=True),
    "sheared": dict(shear=True),
    "wet, drying": dict(water=wd.Water("young_laplace_table", suction=2e3, path="drying")),
    "2 threads": dict(threads=2, n=6000, steps=200),
    "2 threads, wet": dict(
        threads=2, n=6000, steps=150, water=wd.Water("young_laplace_table", suction=2e3)
    ),
}


@pytest.mark.parametrize("case", CASES.values(), ids=CASES.keys())
def test_lane_path_gives_the_per_particle_bits(case):
    lanes, taken, inter = run(True, **case)
    plain, none, _ = run(False, **case)
    steps = case.get("steps", 600)
    # the lane path ran in every middle step (all but the first and last of each run), the
    # reference in none
    assert taken == steps - 3
    assert none == 0
    assert np.count_nonzero(inter["in_contact"]) > 0  # (a scene whose forces are summed)
    for name, a, b in zip(["x", "v", "w", "f", "t", "stress"], lanes, plain):
        np.testing.assert_array_equal(a, b, err_msg=name)


def test_lane_path_reports_a_blowup_as_the_reference_does():
    # reference: the per-particle path's error for the same unstable scene (a time step 20x
    # past the stability limit, checks off): the same step, the same message
    pos, r, edge = gas(N)
    mat = wd.Material.linear(young=50e6, friction_angle=0.5)
    errors = []
    for lanes in (True, False):
        s = wd.Scene(pos, r, mat, wd.PeriodicCell(edge), check_stability=False,
                     velocities=np.random.default_rng(3).normal(0, 0.05, (N, 3)))  # fmt: skip
        s._core.lane_kicks = lanes
        s._core.dt = 20 * s.timestep
        s._core.run(2000)
        errors.append((s._core.error, s._core.error_step))
    assert errors[0][0] != ""
    assert errors[0] == errors[1]
