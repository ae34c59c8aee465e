"""Liquid bridges in the DEM: creation and rupture, wetting vs drying, control modes, hydraulic
state, stress split and the homogenised capillary stress."""

import warnings

import numpy as np
import pytest
from conftest import compact, random_gas

import wetdem as wd

MAT = wd.Material.linear(young=50e6, stiffness_ratio=0.5, friction_angle=np.radians(30))
BOX = wd.WallBox([0, 0, 0], [0.02, 0.01, 0.01])
R1, R2 = 1e-3, 0.5e-3


def pair_at(gap):
    return np.array([[0.005, 0.005, 0.005], [0.005 + R1 + R2 + gap, 0.005, 0.005]])


WATERS = {
    "young_laplace_table": dict(suction=1000.0),
    "toroidal": dict(suction=1000.0),
    "willett": dict(water_content=2e-4),
    "rabinovich": dict(water_content=2e-4),
    "richefeu": dict(water_content=2e-4),
    "constant": dict(force=1e-4, max_distance=5e-5),
}


def law_force(scene, water, gap):
    """The law evaluated directly for this pair (the reference for the DEM force)."""
    kw = dict(surface_tension=water.surface_tension, contact_angle=water.contact_angle)
    if water.control == "suction":
        kw["suction"] = water.suction
    elif water.control == "volume":
        kw["volume"] = scene.interactions()["bridge_volume"][0]
    else:
        kw.update(force=water.force, max_distance=water.max_distance)
    return wd.capillary.evaluate(water.law, R1, R2, gap, **kw)


@pytest.mark.parametrize("law", sorted(WATERS))
def test_pull_apart_follows_law_and_breaks_at_rupture(law):
    # reference: the capillary law itself (wetdem.capillary.evaluate) at each gap
    water = wd.Water(law, **WATERS[law])
    s = wd.Scene(pair_at(-1e-7), [R1, R2], MAT, BOX)
    s.wet(water)
    assert s.interactions()["bridge"][0]
    d_rup = float(law_force(s, water, 0.0)["rupture_distance"])
    for g in np.linspace(0, 0.98 * d_rup, 12):
        s.set_positions(pair_at(g))
        s.run(0)
        inter = s.interactions()
        assert inter["bridge"][0]
        np.testing.assert_allclose(
            inter["capillary_force"][0], law_force(s, water, g)["force"], rtol=1e-12
        )
        # the total force on j is the capillary attraction alone (no contact at g > 0)
        np.testing.assert_allclose(inter["force"][0, 0], -inter["capillary_force"][0], rtol=1e-12)
    s.set_positions(pair_at(1.02 * d_rup))
    s.run(0)
    assert not s.interactions()["bridge"][0]
    assert s.interactions()["capillary_force"][0] == 0


@pytest.mark.parametrize("path,bridged_on_return", [("wetting", False), ("drying", True)])
def test_wetting_and_drying_paths_on_return(path, bridged_on_return):
    # reference: seed 003's creation rules; after rupture, pushed back inside the rupture
    # distance, a wetting-path pair gets no bridge until contact, a drying-path pair does
    water = wd.Water("young_laplace_table", suction=1000.0, path=path)
    s = wd.Scene(pair_at(-1e-7), [R1, R2], MAT, BOX)
    s.wet(water)
    d_rup = float(law_force(s, water, 0.0)["rupture_distance"])
    for g in (0.5 * d_rup, 1.1 * d_rup, 0.5 * d_rup):
        s.set_positions(pair_at(g))
        s.run(0)
    assert s.interactions()["bridge"][0] == bridged_on_return
    s.set_positions(pair_at(-1e-8))  # touching again: both paths have a bridge
    s.run(0)
    assert s.interactions()["bridge"][0]


def test_drying_path_bridges_distant_pairs_at_once():
    # reference: the drying rule (a bridge wherever the law has one)
    water = wd.Water("young_laplace_table", suction=1000.0, path="drying")
    s = wd.Scene(pair_at(3e-5), [R1, R2], MAT, BOX)
    s.wet(water)
    assert s.interactions()["bridge"][0]
    s2 = wd.Scene(pair_at(3e-5), [R1, R2], MAT, BOX)
    s2.wet(wd.Water("young_laplace_table", suction=1000.0, path="wetting"))
    assert not s2.interactions()["bridge"][0]


def test_suction_change_updates_bridges_and_range():
    # reference: the law at the new suction; larger suction -> smaller rupture distance
    water = wd.Water("young_laplace_table", suction=500.0)
    s = wd.Scene(pair_at(2e-5), [R1, R2], MAT, BOX)
    s.wet(wd.Water("young_laplace_table", suction=500.0, path="drying"))
    r500 = s._core.range
    s.set_suction(5000.0)
    s.run(0)
    ref = wd.capillary.evaluate(water.law, R1, R2, 2e-5, suction=5000.0)
    inter = s.interactions()
    assert inter["bridge"][0] == bool(ref["exists"])
    np.testing.assert_allclose(inter["capillary_force"][0], ref["force"], rtol=1e-12)
    assert s._core.range < r500
    with pytest.raises(ValueError, match="suction must be >= 0"):
        s.set_suction(-1.0)


def test_hydraulic_state_by_hand():
    # reference: hand computation for three spheres in a row, two bridges of known volume
    r = np.array([1e-3, 1e-3, 1e-3])
    x = np.array(
        [[0.004, 0.005, 0.005], [0.006 - 1e-7, 0.005, 0.005], [0.008 - 2e-7, 0.005, 0.005]]
    )
    s = wd.Scene(x, r, MAT, BOX)
    w = 2e-3
    st = s.wet(wd.Water("willett", water_content=w))
    m_s = float(np.sum(s.masses))
    v_b = w * m_s / 1000.0 / 2  # two contacts share the liquid equally
    v_voids = 0.02 * 0.01 * 0.01 - 3 * 4 / 3 * np.pi * 1e-9
    assert st["n_bridges"] == 2
    np.testing.assert_allclose(st["liquid_volume"], 2 * v_b, rtol=1e-12)
    np.testing.assert_allclose(st["degree_of_saturation"], 2 * v_b / v_voids, rtol=1e-12)
    np.testing.assert_allclose(st["water_content"], w, rtol=1e-12)
    assert st["bridges_per_particle"] == pytest.approx(4 / 3)
    # wetted area: both caps of each bridge, 2 pi R^2 (1 - cos delta)
    ev = wd.capillary.evaluate("willett", 1e-3, 1e-3, 0.0, volume=v_b)
    np.testing.assert_allclose(
        st["wetted_area"], 2 * (ev["wetted_area1"] + ev["wetted_area2"]), rtol=1e-6
    )


def test_pendular_limit_detects_coalescence():
    # reference: seed 004's criterion alpha_ab < beta_a + beta_b; two bridges 60 degrees apart
    # on one sphere at low suction (filling angles ~ 40 degrees) must coalesce
    r = np.full(3, 1e-3)
    c = np.array([0.005, 0.005, 0.005])
    d = 2e-3 - 1e-7
    x = np.array([c, c + d * np.array([1, 0, 0]), c + d * np.array([0.5, np.sqrt(3) / 2, 0])])
    s = wd.Scene(x, r, MAT, wd.WallBox([0, 0, 0], [0.01, 0.01, 0.01]))
    s.wet(wd.Water("young_laplace_table", suction=50.0))
    fill = s.interactions()["filling_angle"][s.interactions()["bridge"]]
    assert np.all(fill > np.radians(31))
    with pytest.warns(UserWarning, match="past the pendular regime"):
        st = s.pendular_state()
    assert st["n_coalescing"] >= 3 and st["fraction"] > 0.9
    s.set_suction(1e5)  # tiny bridges: far from coalescing
    s.run(0)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert s.pendular_state(warn=False)["n_coalescing"] == 0


@pytest.mark.parametrize("gap_frac,theta", [(0.0, 0.0), (0.3, 0.0), (0.7, 0.35)])
def test_homogenised_equals_love_per_bridge_exact(gap_frac, theta):
    # reference: the per-bridge identity of physics-reference 7.2 (mu-UNSAT = Love-Weber) with
    # the exact Young-Laplace law
    water = wd.Water("young_laplace", suction=2000.0, contact_angle=theta, path="drying")
    d_rup = wd.capillary.evaluate(
        "young_laplace", R1, R2, 0.0, suction=2000.0, contact_angle=theta
    )["rupture_distance"]
    g = gap_frac * float(d_rup)
    s = wd.Scene(pair_at(g), [R1, R2], MAT, BOX)
    s.wet(water)
    hom = s.capillary_stress_homogenised()["stress"]
    love = s.stress("capillary")
    scale = np.abs(love).max()
    assert scale > 0
    np.testing.assert_allclose(hom, love, atol=1e-8 * scale)


@pytest.fixture(scope="module")
def wet_packing():
    pos, r, edge = random_gas(600, 0.8e-3, 1.2e-3, solid_fraction=0.35, seed=1)
    s = wd.Scene(pos, r, MAT, wd.PeriodicCell(edge), local_damping=0.2)
    compact(s, 10e3, tol=1e-3)
    s.wet(wd.Water("young_laplace_table", suction=2000.0, path="drying"))
    compact(s, 10e3, tol=1e-3)
    return s


def test_wet_packing_stress_split(wet_packing):
    # reference: boundary traction (equilibrium: Love total = boundary within 1 %); the split
    # sigma = sigma_cont + sigma_cap; an isotropic packing has a near-spherical sigma_cap
    s = wet_packing
    tot, cont, cap = s.stress(), s.stress("contact"), s.stress("capillary")
    np.testing.assert_allclose(cont + cap, tot, rtol=1e-12, atol=1e-9)
    assert np.abs(tot - s.boundary_stress()).max() < 0.01 * np.trace(tot) / 3
    p_cap = np.trace(cap) / 3
    assert p_cap < 0  # capillary forces pull: tension
    dev = cap - p_cap * np.eye(3)
    assert np.abs(dev).max() < 0.05 * abs(p_cap)  # measured: ~1 %
    # seed 000's Psi is near zero for an isotropic state, and p, q of each part are consistent
    assert abs(wd.analysis.capillary_anisotropy(cap)) < 0.05
    p_tot, _ = wd.analysis.invariants(tot)
    p_con, _ = wd.analysis.invariants(cont)
    assert p_tot == pytest.approx(p_con + p_cap, rel=1e-12)
    # Love-Weber mean capillary stress = sum F L / (3 V) (physics-reference 6.1)
    inter = s.interactions()
    b = inter["bridge"]
    L = np.linalg.norm(inter["branch"][b], axis=1)
    np.testing.assert_allclose(
        -p_cap, np.sum(inter["capillary_force"][b] * L) / (3 * s.volume), rtol=1e-10
    )


@pytest.mark.parametrize("suction", [500.0, 2000.0, 20000.0])
def test_wet_packing_homogenised_vs_dem(wet_packing, suction):
    # reference: physics-reference 7.2 says the homogenised capillary stress equals the DEM
    # (Love) one for exact bridges; with the table law they agree to interpolation accuracy
    # plus the overlap of touching pairs (bridges evaluated at D = 0): measured 4e-4 at
    # s = 2 kPa. Seed 003 reports a drift growing with Sr (40-50 % at Sr = 15 %); wetdem's
    # complete expression shows none across Sr (the identity holds bridge by bridge, in or
    # out of equilibrium).
    s = wet_packing
    s.set_suction(suction)
    try:
        s.run(0)
        hom = s.capillary_stress_homogenised()["stress"]
        love = s.stress("capillary")
        assert s.hydraulic_state()["n_bridges"] > 0
    finally:
        s.set_suction(2000.0)
        s.run(0)
    assert np.abs(hom - love).max() < 3e-3 * np.abs(np.trace(love) / 3)


def test_drying_gives_more_bridges_than_wetting():
    # reference: seed 003 (drying-path states hold distant bridges, wetting-path ones do not)
    pos, r, edge = random_gas(400, 0.8e-3, 1.2e-3, solid_fraction=0.35, seed=2)
    counts = {}
    for path in ("wetting", "drying"):
        s = wd.Scene(pos, r, MAT, wd.PeriodicCell(edge), local_damping=0.2)
        compact(s, 10e3, tol=1e-2)
        st = s.wet(wd.Water("young_laplace_table", suction=2000.0, path=path))
        counts[path] = st
    assert counts["wetting"]["n_distant_bridges"] == 0
    assert counts["drying"]["n_distant_bridges"] > 0
    assert counts["drying"]["n_bridges"] > counts["wetting"]["n_bridges"]


def test_volume_control_conserves_liquid_through_rupture():
    # reference: conservation of the total liquid (bridges + free liquid on particles) while
    # the cell expands (bridges break) and recompresses (new contacts take liquid)
    pos, r, edge = random_gas(300, 0.8e-3, 1.2e-3, solid_fraction=0.35, seed=3)
    s = wd.Scene(pos, r, MAT, wd.PeriodicCell(edge), local_damping=0.2)
    compact(s, 10e3, tol=1e-2)
    s.wet(wd.Water("willett", water_content=0.01))
    total0 = s.hydraulic_state()
    total0 = total0["liquid_volume"] + total0["free_liquid_volume"]
    n0 = s.hydraulic_state()["n_bridges"]
    free = {}
    for rate in (-20.0, 20.0):  # expand (bridges break), then recompress (bridges form)
        s.set_strain_rate([rate] * 3)
        for _ in range(6):
            s.run(400)
            st = s.hydraulic_state()
            np.testing.assert_allclose(
                st["liquid_volume"] + st["free_liquid_volume"], total0, rtol=1e-12
            )
        free[rate] = st["free_liquid_volume"]
    broke = free[-20.0] > 0
    formed = free[20.0] < free[-20.0]
    assert broke, "the expansion should have broken bridges"
    assert st["n_bridges"] > 0 and n0 > 0
    assert formed, "recompression should have formed bridges from free liquid"


def test_water_validation():
    with pytest.raises(ValueError, match="unknown capillary law"):
        wd.Water("kelvin", suction=1.0)
    with pytest.raises(ValueError, match="suction must be >= 0"):
        wd.Water("young_laplace_table", suction=-5.0)
    with pytest.raises(ValueError, match="water_content: young_laplace_table is suction"):
        wd.Water("young_laplace_table", water_content=0.01)
    with pytest.raises(ValueError, match="suction: willett is volume"):
        wd.Water("willett", suction=100.0)
    with pytest.raises(ValueError, match="contact_angle"):
        wd.Water("toroidal", suction=100.0, contact_angle=2.0)
    with pytest.raises(ValueError, match="drying path needs"):
        wd.Water("willett", water_content=0.01, path="drying")
    with pytest.raises(ValueError, match="path must be"):
        wd.Water("toroidal", suction=100.0, path="sideways")
    with pytest.raises(ValueError, match="suction: young_laplace needs"):
        wd.Water("young_laplace")
