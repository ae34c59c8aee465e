"""The contact stage of the interaction loop against a NumPy re-implementation.

The kernel evaluates the contacts of each chunk of pairs as one batch, branch-free and
vectorised across contacts (cpp/wetdem/contact/batch.hpp). Reference: the linear law and the
Cundall-Strack spring update written out pair by pair in NumPy (seed 001's contact model: kn =
2 Y R1 R2 / (R1 + R2), the spring carried into the new tangent plane with its length kept, then
capped at Fn tan(phi)). The state is moved by a small random displacement and re-evaluated
(`run(0)`: no time step, so the springs are only carried and capped, not advanced), which mixes
in one batch contacts that stay, slide, open and close."""

from __future__ import annotations

import numpy as np
import pytest

import wetdem as wd

YOUNG, RATIO, PHI = 50e6, 0.5, np.radians(30)


@pytest.fixture(scope="module", params=["dry", "wet"])
def sheared(request):
    mat = wd.Material.linear(young=YOUNG, stiffness_ratio=RATIO, friction_angle=PHI)
    scene, _ = wd.packing.periodic(
        300, wd.psd.uniform_by_mass(80e-6, 120e-6), mat, stress=10e3, seed=4
    )
    if request.param == "wet":  # bridges at s (R1 + R2) / (2 gamma) = 20, drying path
        scene.wet(wd.Water("young_laplace_table", suction=20 * 0.0728 / 50e-6, path="drying"))
    scene.set_strain_rate([None, None, 20.0])
    scene.run(400)  # springs loaded by a shear, some at the Coulomb limit
    return scene


@pytest.mark.parametrize("jiggle", [0.0, 2e-4, 2e-3])  # displacement / mean radius
def test_contacts_match_numpy_reference(sheared, jiggle, request):
    """Wet: the bridge's attraction is taken from the kernel (its law is checked against the
    exact solver elsewhere); the contact part around it is what this checks."""
    s = sheared
    it0 = s.interactions()
    spring0 = {
        key: f.copy()
        for key, f, c in zip(
            zip(it0["i"].tolist(), it0["j"].tolist()), it0["tangential_force"], it0["in_contact"]
        )
        if c
    }
    rng = np.random.default_rng(7)
    x = np.array(s.positions)
    rbar = float(np.mean(s.radii))
    s.set_positions(x + jiggle * rbar * rng.uniform(-1, 1, x.shape))
    s.run(0)  # re-evaluate the moved state
    it = s.interactions()
    r = np.array(s.radii)
    i, j = it["i"], it["j"]
    n, gap = it["normal"], it["gap"]
    touch = gap < 0
    assert touch.sum() > 300, "the scene should hold many contacts"
    np.testing.assert_array_equal(it["in_contact"], touch)
    # normal force: kn times the overlap, no dashpot
    kn = 2 * YOUNG * r[i] * r[j] / (r[i] + r[j])
    fn_ref = np.where(touch, kn * np.maximum(-gap, 0), 0.0)
    scale = float(np.max(fn_ref))
    np.testing.assert_allclose(it["normal_force"], fn_ref, rtol=1e-12, atol=1e-12 * scale)
    # tangential spring: the old one (none for a new contact) in the new tangent plane, its
    # length kept, then capped at Fn tan(phi)
    ft_ref = np.zeros_like(n)
    slid = 0
    for k in np.flatnonzero(touch):
        fs = spring0.get((int(i[k]), int(j[k])), np.zeros(3)).copy()
        length = np.linalg.norm(fs)
        if length > 0:
            fs -= fs.dot(n[k]) * n[k]
            l2 = np.linalg.norm(fs)
            if l2 > 0:
                fs *= length / l2
        fmax = np.tan(PHI) * fn_ref[k]
        if np.linalg.norm(fs) > fmax:
            fs *= fmax / np.linalg.norm(fs)
            slid += 1
        ft_ref[k] = fs
    np.testing.assert_allclose(it["tangential_force"], ft_ref, rtol=0, atol=1e-11 * scale)
    # total force on j: normal along n less the bridge's attraction, plus the spring (for a
    # pair apart only the bridge's attraction; zero without a bridge)
    fcap = it.get("capillary_force", np.zeros(len(gap)))
    f_ref = (fn_ref - fcap)[:, None] * n + ft_ref
    if request.node.callspec.params["sheared"] == "wet":  # bridges in contact and apart
        assert np.count_nonzero(fcap[touch]) > 300 and np.count_nonzero(fcap[~touch]) > 50
    np.testing.assert_allclose(it["force"], f_ref, rtol=0, atol=1e-11 * scale)
    now = {(int(i[k]), int(j[k])) for k in np.flatnonzero(touch)}
    opened, formed = len(set(spring0) - now), len(now - set(spring0))
    carried = sum(np.linalg.norm(spring0[key]) > 0 for key in now & set(spring0))
    print(
        f"jiggle {jiggle}: {len(now)} contacts, {carried} springs carried, {slid} capped, "
        f"{opened} opened, {formed} formed"
    )
    assert carried > 200
    if jiggle >= 2e-3:  # the largest displacement mixes every case in the batches
        assert min(slid, opened, formed) > 0
