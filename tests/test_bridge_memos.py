"""The DEM loop's per-pair memos give the bits of the memo-free evaluator.

The loop keeps, per pair slot, what a bridge law needs again: the table law (suction control)
its rupture gap, the interpolation column of the pair's eta cell and its last bridge; every
other suction law its last bridge, keyed by (R1, R2, control, max(D, 0)) (a contact keeps
D = 0); a volume-controlled bridge its rupture distance, keyed by (R1, R2, V), and its last
force, keyed by max(D, 0) too (it keeps its volume). Reference: ``wetdem.capillary.evaluate``, which
evaluates every bridge from scratch. The two must agree exactly, bridge by bridge, after the
pairs have moved under strain, after neighbour rebuilds (which hand slots to other pairs) and
after a change of suction or liquid (which invalidates the memos).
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


def check_bridges(s, law, suction=None):
    inter = s.interactions()
    br = inter["bridge"]
    r = s.radii
    control = (
        {"suction": suction} if suction is not None else {"volume": inter["bridge_volume"][br]}
    )
    ev = wd.capillary.evaluate(
        law, r[inter["i"][br]], r[inter["j"][br]], inter["gap"][br], **control
    )
    assert np.all(ev["exists"])
    np.testing.assert_array_equal(inter["capillary_force"][br], ev["force"])
    if suction is not None:
        np.testing.assert_array_equal(inter["bridge_volume"][br], ev["volume"])
    np.testing.assert_array_equal(inter["filling_angle"][br][:, 0], ev["filling_angle1"])
    np.testing.assert_array_equal(inter["filling_angle"][br][:, 1], ev["filling_angle2"])
    return int(br.sum()), int(np.count_nonzero(br & (inter["gap"] > 0)))


def strained(packed, tmp_path, water):
    packed.save(tmp_path / "s.npz")
    s = wd.Scene.load(tmp_path / "s.npz")
    s.wet(water)
    s.set_strain_rate([0.0, 0.0, 20.0])  # compression on z: gaps change, bridges stretch
    for k in (0, 1):
        s.set_stress_target(k, 5e3, gain=1.0, max_rate=5.0)
    rebuilds = s._core.rebuilds
    s.run(3000)
    assert s._core.rebuilds > rebuilds  # memos were carried through rebuilds
    return s


@pytest.mark.parametrize(
    ("law", "path"),
    [
        ("young_laplace_table", "drying"),
        ("young_laplace_table", "wetting"),
        ("toroidal", "wetting"),
    ],
)
def test_suction_memos_match_the_memo_free_evaluator(packed, tmp_path, law, path):
    s = strained(packed, tmp_path, wd.Water(law, suction=300.0, path=path))
    n, distant = check_bridges(s, law, 300.0)
    assert n > 100 and distant > (50 if path == "drying" else 0)
    s.set_suction(900.0)  # every memo is stale now
    s.run(500)
    n2, _ = check_bridges(s, law, 900.0)
    assert n2 > 50


@pytest.mark.parametrize("law", ["willett", "soulie", "richefeu"])
def test_volume_memos_match_the_memo_free_evaluator(packed, tmp_path, law):
    s = strained(packed, tmp_path, wd.Water(law, water_content=0.001))
    n, distant = check_bridges(s, law)
    assert n > 100 and distant > 0


@pytest.mark.parametrize(
    ("law", "path"), [("young_laplace_table", "drying"), ("toroidal", "wetting")]
)
def test_suction_bridge_shapes_are_evaluated_when_read(packed, tmp_path, law, path):
    # reference: wetdem.capillary.evaluate at the suction of the last force evaluation. Under
    # suction control a bridge's volume and filling angles are outputs, not state: the step
    # computes the forces and which pairs hold a bridge, and the shapes are evaluated when
    # interactions(), hydraulic_state() or a checkpoint reads them (Scene::settle_bridge_shapes)
    s = strained(packed, tmp_path, wd.Water(law, suction=300.0, path=path))
    first, again = s.interactions(), s.interactions()
    for key in ("bridge_volume", "filling_angle"):  # a second read evaluates nothing new
        np.testing.assert_array_equal(first[key], again[key])
    apart = ~first["bridge"]
    assert np.all(first["bridge_volume"][apart] == 0) and np.all(first["filling_angle"][apart] == 0)
    br = first["bridge"]
    r = s.radii
    ev = wd.capillary.evaluate(
        law, r[first["i"][br]], r[first["j"][br]], first["gap"][br], suction=300.0
    )
    # hydraulic_state sums the same volumes (one order of summation: to rounding)
    assert s.hydraulic_state()["liquid_volume"] == pytest.approx(ev["volume"].sum(), rel=1e-12)
    # a checkpoint holds the shapes: the loaded scene reports them before any step
    s.save(tmp_path / "wet.npz")
    loaded = wd.Scene.load(tmp_path / "wet.npz").interactions()
    np.testing.assert_array_equal(loaded["bridge_volume"], first["bridge_volume"])
    np.testing.assert_array_equal(loaded["filling_angle"], first["filling_angle"])
    # a new suction, not yet run: the forces and bridges are still those of 300 Pa, and so are
    # the shapes read now (they follow the forces, not the pending suction)
    s.run(10)  # (shapes not yet evaluated for these steps)
    s.set_suction(900.0)
    check_bridges(s, law, 300.0)
    s.run(1)  # now the forces, flags and shapes are 900 Pa's
    check_bridges(s, law, 900.0)


@pytest.mark.parametrize("law", ["willett", "soulie"])
def test_volume_bridge_shapes_are_evaluated_when_read(packed, tmp_path, law):
    # reference: wetdem.capillary.evaluate at each bridge's volume. Under volume control the
    # volume is state and the filling angles are outputs: the step computes whether a bridge
    # holds and its force (capillary::VolumeMemo), and the filling angles are evaluated when
    # read (Scene::settle_bridge_shapes), for the bridges as they stand after the step's
    # events. A bridge formed at a new contact in the last step reports its filling angles
    # (the step used to leave them at 0 until the next step) and no force yet (it pulls from
    # the next step on); a broken one reports zeros.
    s = strained(packed, tmp_path, wd.Water(law, water_content=0.001))
    r = s.radii
    before = s.interactions()
    formed = broken = 0
    for step in range(1200):  # one step at a time, until enough steps have had both events
        if step == 100:
            s.set_strain_rate([0.0, 0.0, -40.0])  # extension on z: bridges stretch and break
        s.run(1)
        now = s.interactions()
        pair = now["i"].astype(np.int64) * s.n + now["j"]
        old = np.isin(pair, (before["i"].astype(np.int64) * s.n + before["j"])[before["bridge"]])
        new = now["bridge"] & ~old
        formed += bool(new.any())
        broken += int(before["bridge"].sum()) + int(new.sum()) > int(now["bridge"].sum())
        br = now["bridge"]
        ev = wd.capillary.evaluate(
            law, r[now["i"][br]], r[now["j"][br]], now["gap"][br], volume=now["bridge_volume"][br]
        )
        assert np.all(ev["exists"])
        np.testing.assert_array_equal(now["filling_angle"][br][:, 0], ev["filling_angle1"])
        np.testing.assert_array_equal(now["filling_angle"][br][:, 1], ev["filling_angle2"])
        held = (br & old)[br]
        np.testing.assert_array_equal(now["capillary_force"][br][held], ev["force"][held])
        assert np.all(now["capillary_force"][new] == 0)
        before = now
        if step > 100 and formed >= 3 and broken >= 3:
            break
    assert formed >= 3 and broken >= 3
    first, again = s.interactions(), s.interactions()
    np.testing.assert_array_equal(first["filling_angle"], again["filling_angle"])
    apart = ~first["bridge"]
    assert np.all(first["filling_angle"][apart] == 0) and np.all(first["bridge_volume"][apart] == 0)
    assert np.all(first["filling_angle"][first["bridge"]] > 0)
    s.save(tmp_path / "wet.npz")  # a checkpoint holds them: the loaded scene reports them
    loaded = wd.Scene.load(tmp_path / "wet.npz").interactions()
    for key in ("bridge_volume", "filling_angle", "capillary_force"):
        np.testing.assert_array_equal(loaded[key], first[key])
