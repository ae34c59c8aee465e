"""The DEM loop's per-pair slots of the table law give the bits of the slot-free evaluator.

Under suction control the loop keeps, per pair slot, what depends only on the two radii (the
rupture gap and the interpolation column of the pair's eta cell) and the last bridge found.
Reference: ``wetdem.capillary.evaluate("young_laplace_table", ...)``, which evaluates every
bridge from scratch. The two must agree exactly, bridge by bridge, after the pairs have moved
through eta cells under strain, after a change of suction (which invalidates every slot) and
after neighbour rebuilds (which hand slots to other pairs).
"""

import numpy as np
import pytest
from conftest import random_gas

import wetdem as wd

MAT = wd.Material.linear(young=50e6, stiffness_ratio=0.5, friction_angle=0.5)


@pytest.fixture(scope="module")
def packed():
    pos, r, edge = random_gas(400, 0.6e-3, 1.4e-3, solid_fraction=0.3, seed=3, periodic=True)
    s = wd.Scene(pos, r, MAT, wd.PeriodicCell(edge), local_damping=0.2)
    for k in range(3):
        s.set_stress_target(k, 5e3, gain=1.0, max_rate=5.0)
    s.run(3000)
    return s


def check_bridges(s, suction):
    inter = s.interactions()
    br = inter["bridge"]
    r = s.radii
    ev = wd.capillary.evaluate(
        "young_laplace_table", r[inter["i"][br]], r[inter["j"][br]], inter["gap"][br],
        suction=suction,
    )  # fmt: skip
    assert np.all(ev["exists"])
    np.testing.assert_array_equal(inter["capillary_force"][br], ev["force"])
    np.testing.assert_array_equal(inter["bridge_volume"][br], ev["volume"])
    np.testing.assert_array_equal(inter["filling_angle"][br][:, 0], ev["filling_angle1"])
    np.testing.assert_array_equal(inter["filling_angle"][br][:, 1], ev["filling_angle2"])
    return int(br.sum()), int(np.count_nonzero(br & (inter["gap"] > 0)))


@pytest.mark.parametrize("path", ["drying", "wetting"])
def test_slots_match_the_slot_free_evaluator(packed, tmp_path, path):
    packed.save(tmp_path / "s.npz")
    s = wd.Scene.load(tmp_path / "s.npz")
    s.wet(wd.Water("young_laplace_table", suction=300.0, path=path))
    s.set_strain_rate([0.0, 0.0, 20.0])  # compression on z: gaps change, bridges stretch
    for k in (0, 1):
        s.set_stress_target(k, 5e3, gain=1.0, max_rate=5.0)
    rebuilds = s._core.rebuilds
    s.run(3000)
    n, distant = check_bridges(s, 300.0)
    assert n > 100 and distant > (50 if path == "drying" else 0)
    assert s._core.rebuilds > rebuilds  # slots were carried through rebuilds
    s.set_suction(900.0)  # every slot is stale now
    s.run(500)
    n2, _ = check_bridges(s, 900.0)
    assert n2 > 50
