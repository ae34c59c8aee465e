"""Re-evaluating the forces of a state leaves them unchanged (invalidation is neutral).

Setting velocities, a suction, a material or a control between runs marks the forces stale;
the next run re-evaluates them from the current state. The tangential springs advance with
the relative velocity times the step only in a time step: a re-evaluation that advanced them
too (as the kernel did before) kicked every spring by kt v_t dt (up to 2.2 times its value in
this scene)."""

from __future__ import annotations

import numpy as np
import pytest

import wetdem as wd

MAT = wd.Material.linear(young=50e6, stiffness_ratio=0.5, friction_angle=np.radians(30))


# Interactions are keyed by their two particles: the periodic image of a pair changes when a
# rebuild wraps a particle back into the cell, and the cell is wide enough (twice the largest
# interaction distance) for a pair to interact through one image only.


def bridges(scene):
    it = scene.interactions()
    out = {
        (int(it["i"][k]), int(it["j"][k])): float(it["capillary_force"][k])
        for k in np.flatnonzero(it["bridge"])
    }
    assert len(out) == np.count_nonzero(it["bridge"])
    return out


def contacts(scene):
    it = scene.interactions()
    out = {}
    for k in np.flatnonzero(it["in_contact"]):
        key = (int(it["i"][k]), int(it["j"][k]))
        out[key] = (it["tangential_force"][k].copy(), float(it["normal_force"][k]))
    assert len(out) == np.count_nonzero(it["in_contact"])
    return out


@pytest.fixture(scope="module")
def sheared():
    scene, _ = wd.packing.periodic(
        200, wd.psd.uniform_by_mass(80e-6, 120e-6), MAT, stress=10e3, seed=2
    )
    scene.set_strain_rate([None, None, 20.0])
    scene.run(500)  # moving contacts: non-zero relative tangential velocities
    return scene


@pytest.mark.parametrize(
    "poke",
    [
        lambda s: s.set_velocities(s.velocities.copy(), s.angular_velocities.copy()),
        lambda s: s.set_material(s.material),
    ],
    ids=["set_velocities", "set_material"],
)
def test_reevaluation_keeps_forces(sheared, poke):
    # reference: the forces of the state before the re-evaluation (a function of the state);
    # 1e-8 allows the rounding of the positions' re-wrapping into the cell at the rebuild
    before = contacts(sheared)
    poke(sheared)
    sheared.run(0)
    after = contacts(sheared)
    assert set(after) == set(before)
    for k, (ft, fn) in before.items():
        assert after[k][1] == pytest.approx(fn, rel=1e-8, abs=1e-20)
        scale = max(np.linalg.norm(ft), 1e-3 * fn)
        assert np.linalg.norm(after[k][0] - ft) <= 1e-8 * scale


def test_suction_reset_keeps_dry_forces_of_contacts(sheared, tmp_path):
    # reference: the same state re-evaluated at an unchanged suction (wet scene): contact
    # springs unchanged, bridge forces unchanged
    f = tmp_path / "s.npz"
    sheared.save(f)
    s = wd.Scene.load(f)
    s.wet(wd.Water("young_laplace_table", suction=20 * 0.0728 / 50e-6, path="wetting"))
    s.run(300)
    before = contacts(s)
    cap = bridges(s)
    assert len(cap) > 100
    s.set_suction(s.suction)
    s.run(0)
    after = contacts(s)
    for k, (ft, fn) in before.items():
        scale = max(np.linalg.norm(ft), 1e-3 * fn)
        assert np.linalg.norm(after[k][0] - ft) <= 1e-8 * scale
    cap2 = bridges(s)
    assert set(cap2) == set(cap)
    for k, f in cap.items():
        assert cap2[k] == pytest.approx(f, rel=1e-8)
