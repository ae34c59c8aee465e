"""Save, load and continue gives the same bits as an uninterrupted run."""

import numpy as np
import pytest
from conftest import random_gas

import wetdem as wd

MAT = wd.Material.linear(young=50e6, stiffness_ratio=0.5, friction_angle=0.5, restitution=0.7)


def make(kind):
    periodic = kind != "walls"
    pos, r, edge = random_gas(300, 0.8e-3, 1.2e-3, solid_fraction=0.3, seed=9, periodic=periodic)
    dom = wd.PeriodicCell(edge) if periodic else wd.WallBox([0, 0, 0], [edge] * 3)
    rng = np.random.default_rng(9)
    s = wd.Scene(
        pos,
        r,
        MAT,
        dom,
        velocities=rng.normal(0, 0.05, (300, 3)),
        local_damping=0.1,
        track_energy=True,
    )
    for k in range(3):
        s.set_stress_target(k, 5e3, gain=1.0, max_rate=5.0)
    s.run(3000)
    if kind == "suction":
        s.wet(wd.Water("young_laplace_table", suction=2000.0, path="drying"))
    elif kind == "volume":
        s.wet(wd.Water("willett", water_content=0.005))
    return s


@pytest.mark.parametrize("kind", ["dry", "walls", "suction", "volume"])
def test_save_load_continue_is_bit_identical(kind, tmp_path):
    # reference: the uninterrupted run from the same state
    a = make(kind)
    a.run(500)
    a.save(tmp_path / "state.npz")
    a.run(1500)
    b = wd.Scene.load(tmp_path / "state.npz")
    b.run(1500)
    np.testing.assert_array_equal(a.positions, b.positions)
    np.testing.assert_array_equal(a.velocities, b.velocities)
    np.testing.assert_array_equal(a.angular_velocities, b.angular_velocities)
    np.testing.assert_array_equal(a.stress(), b.stress())
    assert a.step == b.step and a.time == b.time
    ia, ib = a.interactions(), b.interactions()
    for key in ("i", "j", "tangential_force", "capillary_force", "bridge_volume"):
        np.testing.assert_array_equal(ia[key], ib[key])
    assert a.energy() == b.energy()
    if kind == "volume":
        assert a.hydraulic_state() == b.hydraulic_state()


def test_load_rejects_garbage(tmp_path):
    p = tmp_path / "bad.npz"
    np.savez(p, meta=np.array('{"format": 99}'))
    with pytest.raises(ValueError, match="unsupported checkpoint format"):
        wd.Scene.load(p)
