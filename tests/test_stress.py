"""Love-Weber stress against the boundary stress at equilibrium (walls and periodic cell)."""

import numpy as np
import pytest
from conftest import compact, random_gas

import wetdem as wd


@pytest.fixture(scope="module")
def periodic_packing():
    mat = wd.Material.linear(young=50e6, stiffness_ratio=0.5, friction_angle=np.radians(30))
    pos, r, edge = random_gas(800, 0.8e-3, 1.2e-3, solid_fraction=0.35, seed=1)
    s = wd.Scene(pos, r, mat, wd.PeriodicCell(edge), local_damping=0.2)
    compact(s, 10e3, tol=1e-3)
    return s


def test_servo_reaches_isotropic_target(periodic_packing):
    # reference: the imposed stress (10 kPa on each axis)
    s = periodic_packing
    np.testing.assert_allclose(np.diag(s.stress()), 10e3, rtol=0.01)


def test_love_equals_periodic_boundary_traction(periodic_packing):
    # reference: traction of the forces crossing the cell faces (equilibrium => equal, 1 %)
    s = periodic_packing
    love, bnd = s.stress(), s.boundary_stress()
    p = np.trace(love) / 3
    assert np.abs(love - bnd).max() < 0.01 * p
    assert np.abs(love - love.T).max() < 0.01 * p  # near-symmetric at equilibrium


def test_love_equals_wall_stress():
    # reference: the mean-stress theorem over the wall forces, and the wall forces / face
    # areas, at equilibrium (within 1 %)
    mat = wd.Material.linear(young=50e6, stiffness_ratio=0.5, friction_angle=np.radians(30))
    pos, r, edge = random_gas(800, 0.8e-3, 1.2e-3, solid_fraction=0.3, seed=4, periodic=False)
    s = wd.Scene(pos, r, mat, wd.WallBox([0, 0, 0], [edge] * 3), local_damping=0.2)
    for k in range(3):
        # walls respond to the wall forces directly: a gentler servo than the periodic cell's
        s.set_stress_target(k, 10e3, gain=1.0, max_rate=0.05 / (2000 * s.timestep))
    for _ in range(100):
        s.run(2000)
        if np.all(np.abs(s.wall_stress() / 10e3 - 1) < 0.01) and s.unbalanced_force_ratio() < 1e-3:
            break
    love, bnd = s.stress(), s.boundary_stress()
    np.testing.assert_allclose(s.wall_stress(), 10e3, rtol=0.01)
    assert np.abs(love - bnd).max() < 0.01 * 10e3
    np.testing.assert_allclose(np.diag(love), s.wall_stress(), rtol=0.01)


def test_stress_parts_dry(periodic_packing):
    # reference: a dry scene has no capillary stress; contact part equals the total
    s = periodic_packing
    np.testing.assert_array_equal(s.stress("capillary"), np.zeros((3, 3)))
    np.testing.assert_allclose(s.stress("contact"), s.stress(), rtol=0, atol=0)
    with pytest.raises(ValueError, match="part"):
        s.stress("liquid")
