"""Conservation laws: energy without dissipation, momentum in the periodic cell, and the energy
balance (stored + dissipated = initial + boundary work) with friction and damping."""

import numpy as np
import pytest
from conftest import random_gas

import wetdem as wd


def agitated(material, *, damping=0.0, periodic=True, n=300, seed=2, dt_factor=1.0):
    pos, r, edge = random_gas(n, 0.8e-3, 1.2e-3, solid_fraction=0.3, seed=seed, periodic=periodic)
    rng = np.random.default_rng(seed)
    dom = wd.PeriodicCell(edge) if periodic else wd.WallBox([0, 0, 0], [edge] * 3)
    s = wd.Scene(
        pos,
        r,
        material,
        dom,
        velocities=rng.normal(0, 0.05, (n, 3)),
        angular_velocities=rng.normal(0, 50, (n, 3)),
        local_damping=damping,
        track_energy=True,
    )
    if dt_factor != 1.0:
        s._core.dt = s.timestep * dt_factor
    return s


def max_balance_error(s, steps, every=500):
    e0 = s.energy()["balance"]
    worst = 0.0
    for _ in range(steps // every):
        s.run(every)
        worst = max(worst, abs(s.energy()["balance"] - e0) / e0)
    return worst


FRICTIONLESS = [
    # (material, bound on max |E - E0| / E0 over 20 000 steps, measured 6e-4 / 8e-4 / 1.5e-6):
    # the linear law's stiffness jumps at first touch, an O(dt) energy error per collision;
    # Hertz's force rises smoothly from zero and conserves far better.
    (wd.Material.linear(young=50e6, friction_angle=0.0), True, 2e-3),
    (wd.Material.linear(young=50e6, friction_angle=0.0), False, 2e-3),
    (wd.Material.hertz_mindlin(young=70e9, friction_angle=0.0), True, 1e-5),
]


@pytest.mark.parametrize("material,periodic,bound", FRICTIONLESS)
def test_energy_conserved_without_dissipation(material, periodic, bound):
    # reference: energy conservation of a conservative system under velocity Verlet
    s = agitated(material, periodic=periodic)
    err = max_balance_error(s, 20000)
    e = s.energy()
    assert e["friction"] == 0 and e["viscous"] == 0 and e["local_damping"] == 0
    assert err < bound


@pytest.mark.parametrize("law", ["linear", "hertz_mindlin"])
def test_momentum_conserved_in_periodic_cell(law):
    # reference: Newton's third law; pair forces cancel exactly, no walls, no damping
    mat = (
        wd.Material.linear(young=50e6, friction_angle=0.5, restitution=0.5)
        if law == "linear"
        else wd.Material.hertz_mindlin(young=70e9, friction_angle=0.5, restitution=0.5)
    )
    s = agitated(mat)
    p0 = (s.masses[:, None] * s.velocities).sum(axis=0)
    scale = float((s.masses[:, None] * np.abs(s.velocities)).sum())
    s.run(5000)
    p1 = (s.masses[:, None] * s.velocities).sum(axis=0)
    assert np.abs(p1 - p0).max() < 1e-13 * scale


def test_energy_balance_with_friction():
    # reference: energy balance E_stored + W_friction = E_0; closure measured at 0.3-1.2 %
    s = agitated(wd.Material.linear(young=50e6, friction_angle=0.5))
    err = max_balance_error(s, 20000)
    assert s.energy()["friction"] > 0.1 * s.energy()["balance"]  # friction really worked
    assert err < 0.03


def test_energy_balance_with_damping_converges():
    # reference: energy balance with viscous and local damping; the dissipative work is booked
    # with half-step velocities, an O(dt) error: halving dt must (about) halve it.
    mat = wd.Material.linear(young=50e6, friction_angle=0.0, restitution=0.5)
    errs = [max_balance_error(agitated(mat, dt_factor=f), int(20000 / f)) for f in (1.0, 0.5)]
    assert errs[0] < 0.08  # measured 5.0 %
    assert errs[1] < 0.7 * errs[0]  # measured 2.3 %


def test_local_damping_books_close():
    # reference: energy balance; Cundall damping work is booked per half kick (exact to O(dt^2))
    mat = wd.Material.linear(young=50e6, friction_angle=0.0)
    s = agitated(mat, damping=0.2)
    err = max_balance_error(s, 20000)
    assert s.energy()["local_damping"] > 0.5 * s.energy()["balance"]
    assert err < 0.01  # measured 0.25 %
