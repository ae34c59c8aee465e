"""Exact Young-Laplace law against the limits, symmetries, identities and monotonicity
properties of physics-reference.md (sections 1.6, 1.7, 4.1, 4.3, 4.5, 8.3); the 7.2 identity at
section 8.6's 1e-9 is in test_capillary_exact.py."""

import math

import numpy as np
import pytest

import wetdem.capillary as cap
from wetdem import _core

CC = _core.capillary
DEG = math.pi / 180


def evaluate(r1, r2, gap, u_over_l, theta_deg=0.0):
    """Public exact law with gamma = 1 and suction s (u* = s L / gamma with L the length unit)."""
    return cap.evaluate(
        "young_laplace",
        r1,
        r2,
        gap,
        suction=u_over_l,
        surface_tension=1.0,
        contact_angle=theta_deg * DEG,
    )


# ---------------------------------------------------------------- section 4.1 ----------------
# R1/R2, u*(R2), F/(2 pi gamma R_eff) of the unequal pair, u*(R_eff) as printed, F* of equal
# spheres of radius R_eff at the same suction, and the printed difference Delta (%).
DERJAGUIN_EQUAL = [
    (0.5, 100.0, 0.93669, "66.67", "0.93735", "0.07"),
    (0.5, 1000.0, 0.97894, "666.7", "0.97902", "0.01"),
    (0.25, 100.0, 0.91786, "40", "0.92118", "0.4"),
    (0.25, 1000.0, 0.97270, "400", "0.97311", "0.04"),
]


def half_unit(entry):
    return 0.5 * 10.0 ** (-len(entry.partition(".")[2]))


@pytest.mark.parametrize("ratio,u2,f_unequal,u_eff,f_equal,delta_pct", DERJAGUIN_EQUAL)
def test_derjaguin_equal_spheres_at_u_eff(ratio, u2, f_unequal, u_eff, f_equal, delta_pct):
    # Reference: physics-reference 4.1 ("at contact the unequal pair behaves like equal spheres
    # of radius R_eff at the same suction"): equal spheres with u*(R_eff) = 66.67, 666.7, 40,
    # 400 give F/(2 pi gamma R_eff) = 0.93735, 0.97902, 0.92118, 0.97311 (5 decimals ->
    # printed digits + 1e-6 relative) and differ from the unequal pair by Delta = 0.07 %,
    # 0.01 %, 0.4 %, 0.04 % (printed digits), all < 0.5 % (section 8.3).
    reff = 2 * ratio / (1 + ratio)  # R2 = 1, gamma = 1, s = u*(R2)
    assert abs(u2 * reff - float(u_eff)) <= half_unit(u_eff)
    eq = float(evaluate(reff, reff, 0.0, u2)["force"]) / (2 * math.pi * reff)
    uneq = float(evaluate(ratio, 1.0, 0.0, u2)["force"]) / (2 * math.pi * reff)
    assert abs(eq - float(f_equal)) <= half_unit(f_equal) + 1e-6 * eq
    assert abs(uneq - f_unequal) <= 5e-6 + 1e-6 * uneq  # section 4.1 unequal value, 5 decimals
    delta = 100 * (eq / uneq - 1)  # both computed by wetdem
    assert abs(delta - float(delta_pct)) <= half_unit(delta_pct)
    assert 0 < delta < 0.5


# ---------------------------------------------------------------- section 4.3 ----------------
def test_unequal_spheres_symmetry_second_case():
    # Reference: physics-reference 4.3, second case: u*(R2) = 3, theta = 20 deg, R1 = 0.5,
    # R2 = 1, delta_small = 25 deg -> delta_big = 13.734060 deg, D* = 0.124235204403,
    # V* = 0.016610478474, F* = F/(2 pi gamma R2) = 0.216395442549 (lengths in R2; 12 digits,
    # reference solver rtol 1e-11 -> 1e-11 relative, delta_big to its 6 decimals), and the
    # swapped solve (start on the big sphere at delta_big) identical to 1e-12.
    th = 20 * DEG
    p = CC.yl_profile(3.0, 0.5, 1.0, th, 25 * DEG)
    assert p["valid"]
    assert math.degrees(p["delta2"]) == pytest.approx(13.734060, abs=5e-7)
    assert p["gap"] == pytest.approx(0.124235204403, rel=1e-11)
    assert p["volume"] == pytest.approx(0.016610478474, rel=1e-11)
    assert p["force"] == pytest.approx(0.216395442549, rel=1e-11)
    q = CC.yl_profile(3.0, 1.0, 0.5, th, p["delta2"])
    assert q["valid"] and q["delta2"] == pytest.approx(25 * DEG, rel=1e-12)
    for k in ("gap", "volume", "force", "omega", "area_lg"):
        assert q[k] == pytest.approx(p[k], rel=1e-12), k
    # the public law at that gap and suction returns this bridge, in either sphere order
    for r1, r2, small in ((0.5, 1.0, "filling_angle1"), (1.0, 0.5, "filling_angle2")):
        out = evaluate(r1, r2, p["gap"], 3.0, 20.0)
        assert float(out[small]) == pytest.approx(25 * DEG, rel=1e-9)
        assert float(out["force"]) == pytest.approx(2 * math.pi * 0.216395442549, rel=1e-9)
        assert float(out["volume"]) == pytest.approx(0.016610478474, rel=1e-9)


# ---------------------------------------------------------------- sections 4.5, 1.7, 1.6 -----
def pair(ratio):
    """Radii with R2/R1 = ratio and L = (R1 + R2)/2 = 1, so that suction = u* (gamma = 1)."""
    return 2 / (1 + ratio), 2 * ratio / (1 + ratio)


@pytest.mark.filterwarnings("ignore:capillary law")  # u* = 0
@pytest.mark.parametrize("ratio", [1.0, 3.0])
@pytest.mark.parametrize("theta_deg", [0, 20])
def test_force_decreases_with_gap_at_fixed_suction(theta_deg, ratio):
    # Reference: physics-reference 4.5 ("constant suction: F decreases with D on the stable
    # branch; bridge disappears at D_rup(u*) with a finite force jump"): strictly decreasing
    # F on 25 gaps from 0 to (1 - 1e-9) D_rup, for u* in {0, 0.01, 1, 10, 100, 1000}, with
    # F(D_rup-) > 0 and no bridge past D_rup.
    r1, r2 = pair(ratio)
    for u in (0.0, 0.01, 1.0, 10.0, 100.0, 1000.0):
        rup = float(evaluate(r1, r2, 0.0, u, theta_deg)["rupture_distance"])
        gaps = np.append(np.linspace(0.0, rup * (1 - 1e-9), 25), rup * (1 + 1e-9))
        out = evaluate(r1, r2, gaps, u, theta_deg)
        f = out["force"]
        assert np.all(out["exists"][:-1]) and not out["exists"][-1], u
        assert np.all(np.diff(f[:-1]) < 0), u
        assert f[-2] > 0.01 * f[0] and f[-1] == 0, u


@pytest.mark.filterwarnings("ignore:capillary law")
@pytest.mark.parametrize("ratio", [1.0, 3.0])
@pytest.mark.parametrize("theta_deg", [0, 20])
def test_volume_decreases_with_suction_at_fixed_gap(theta_deg, ratio):
    # Reference: physics-reference 1.7 item 3 ("at fixed D, V_stable decreases monotonically
    # as u* increases"): strictly decreasing V over a geometric u* grid 1e-2 .. 1e4 (31 points)
    # wherever the bridge exists (D < D_rup(u*)), for D* in {0, 0.02, 0.05, 0.1, 0.2}.
    r1, r2 = pair(ratio)
    us = np.geomspace(1e-2, 1e4, 31)
    for D in (0.0, 0.02, 0.05, 0.1, 0.2):
        out = evaluate(r1, r2, D, us, theta_deg)
        ok = out["exists"]
        n = int(ok.sum())
        # existence is an initial segment of the grid (D_rup decreases with u*) ...
        assert n >= 8 and np.all(ok[:n]) and not np.any(ok[n:]), D
        v = out["volume"][:n]
        assert np.all(np.diff(v) < 0), D  # ... on which V decreases strictly


@pytest.mark.filterwarnings("ignore:capillary law")
@pytest.mark.parametrize("ratio", [1.0, 3.0])
@pytest.mark.parametrize("theta_deg", [0, 20])
def test_no_unstable_root_at_contact(theta_deg, ratio):
    # Reference: physics-reference 1.6 ("at D = 0 only the large one remains, the small branch
    # shrinks to V -> 0"): at D = 0 the family has a stable root and no unstable one; for
    # 0 < D the unstable root exists and its volume decreases towards 0 as D -> 0. Checked
    # down to D = 0.03 D_rup (0.1 D_rup at u* = 1e4): the kernel's filling-angle grid starts
    # at 1e-5 rad, where at u* = 1e4 the gap is already 0.017 D_rup (theta = 0) to 0.067 D_rup
    # (theta = 20 deg), so smaller unstable roots are not resolved.
    a, b = pair(ratio)
    th = theta_deg * DEG
    for u in (0.0, 0.01, 1.0, 100.0, 1e4):
        fam = CC.yl_family(u, a, b, th, 0.0)
        assert fam["ok"] and np.isfinite(fam["stable_delta"]), u
        assert math.isnan(fam["unstable_delta"]), u
        vols = []
        for frac in (0.3, 0.1, 0.03) if u <= 1000 else (0.5, 0.3, 0.1):
            f = CC.yl_family(u, a, b, th, frac * fam["rupture"])
            assert np.isfinite(f["unstable_delta"]), (u, frac)
            vols.append(CC.yl_profile(u, a, b, th, f["unstable_delta"])["volume"])
        assert vols[0] > vols[1] > vols[2] > 0, u
        assert vols[2] < 1e-3 * CC.yl_profile(u, a, b, th, fam["stable_delta"])["volume"], u
