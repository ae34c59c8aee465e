"""Exact Young-Laplace law against the printed tables of physics-reference.md.

References: physics-reference.md Table 1.1 (imposed suction: stable, unstable and rupture
columns), Table 1.2 (imposed volume: exact columns F*, u*, delta), section 1.6 (zero-suction
maximum gap per radius ratio) and Table 7.2 (per-bridge stress identity).

Tolerance convention ("printed digits"): a table entry is given as a string; the test accepts
|wetdem - entry| <= half a unit in the entry's last printed digit (rounding) plus a small
relative allowance for the reference's own numerical error (1e-6 by default: section 1 Tables
1.1-1.2 "suggested tolerances: 1e-6 relative for a solver of the same equations"). A value that
does not round to the printed entry (beyond that allowance) fails.
"""

import math

import numpy as np
import pytest
from bridge_identity import mu_unsat_components
from scipy.optimize import brentq

import wetdem.capillary as cap
from wetdem import _core

CC = _core.capillary
DEG = math.pi / 180
SOLVER_REL = 1e-6  # physics-reference section 1 ("1e-6 relative for a solver of the same eqs")


def printed(entry):
    """(value, half a unit in the last printed digit) of a table entry such as '3.306e-06'."""
    mant, _, exp = entry.lower().partition("e")
    decimals = len(mant.partition(".")[2])
    return float(entry), 0.5 * 10.0 ** (int(exp or 0) - decimals)


def assert_printed(value, entry, rel=SOLVER_REL, what=""):
    ref, half = printed(entry)
    tol = half + rel * abs(ref)
    assert abs(value - ref) <= tol, f"{what}: wetdem {value!r} vs printed {entry} (tol {tol:.3g})"


def test_printed_helper():
    # The tolerance helper itself: half a unit in the last printed digit.
    assert printed("0.39936")[1] == pytest.approx(5e-6)
    assert printed("3.306e-06")[1] == pytest.approx(5e-10)
    assert printed("40")[1] == pytest.approx(0.5)
    with pytest.raises(AssertionError):
        assert_printed(0.1283 + 6e-5, "0.1283", rel=0.0)


def equal_spheres(u, theta_deg, gap):
    """Public law, equal spheres R = gamma = 1: returns (F*, V*, delta_deg, exists)."""
    out = cap.evaluate(
        "young_laplace",
        1.0,
        1.0,
        gap,
        suction=float(u),
        surface_tension=1.0,
        contact_angle=theta_deg * DEG,
    )
    return (
        float(out["force"]) / (2 * math.pi),
        float(out["volume"]),
        math.degrees(float(out["filling_angle1"])),
        bool(out["exists"]),
    )


# ---------------------------------------------------------------- Table 1.1 ------------------
# Every non-rupture row of physics-reference Table 1.1 (theta = 0 and 20 deg):
# theta_deg, u*, D*, F* stable, V* stable, delta stable (deg), F* unstable, V* unstable
# (None where the table has '-': at D* = 0 there is no unstable root, section 1.6).
TABLE_1_1 = [
    (0, 0, "0.000", "0.681479", "0.439791", "55.641", None, None),
    (0, 0, "0.010", "0.677029", "0.444766", "55.368", "0.001444", "3.306e-06"),
    (0, 0, "0.050", "0.658476", "0.461312", "54.239", "0.01004", "0.0001657"),
    (0, 0, "0.100", "0.633359", "0.474011", "52.735", "0.02454", "0.001033"),
    (0, 0, "0.200", "0.574514", "0.469032", "49.285", "0.06524", "0.007871"),
    (0, 0, "0.300", "0.495813", "0.410999", "44.760", "0.1283", "0.03244"),
    (0, 1, "0.000", "0.738707", "0.214931", "44.569", None, None),
    (0, 1, "0.010", "0.728975", "0.217337", "44.197", "0.001553", "2.556e-06"),
    (0, 1, "0.050", "0.688423", "0.223541", "42.645", "0.0113", "0.0001415"),
    (0, 1, "0.100", "0.633335", "0.223091", "40.526", "0.02906", "0.0009775"),
    (0, 1, "0.200", "0.498995", "0.188994", "35.224", "0.0894", "0.009691"),
    (0, 10, "0.000", "0.860401", "0.0205865", "22.252", None, None),
    (0, 10, "0.010", "0.803173", "0.0207509", "21.461", "0.002134", "1.238e-06"),
    (0, 10, "0.050", "0.559706", "0.017945", "17.784", "0.02304", "0.0001473"),
    (0, 100, "0.000", "0.948027", "0.000446476", "7.836", None, None),
    (0, 100, "0.010", "0.417728", "0.000297579", "5.193", "0.009146", "2.178e-06"),
    (0, 1000, "0.000", "0.982788", "5.64967e-06", "2.538", None, None),
    (20, 0, "0.000", "0.637086", "0.315464", "44.770", None, None),
    (20, 0, "0.010", "0.632231", "0.319741", "44.476", "0.002943", "7.417e-07"),
    (20, 0, "0.050", "0.611867", "0.333441", "43.251", "0.01598", "9.753e-05"),
    (20, 0, "0.100", "0.583928", "0.342364", "41.594", "0.03539", "0.0008478"),
    (20, 0, "0.200", "0.515963", "0.327908", "37.646", "0.08792", "0.008651"),
    (20, 0, "0.300", "0.411290", "0.24744", "31.637", "0.1788", "0.04632"),
    (20, 1, "0.000", "0.687636", "0.161069", "37.071", None, None),
    (20, 1, "0.010", "0.677446", "0.163219", "36.676", "0.002978", "7.464e-07"),
    (20, 1, "0.050", "0.634719", "0.168359", "35.015", "0.01696", "0.0001017"),
    (20, 1, "0.100", "0.575755", "0.166371", "32.703", "0.04005", "0.0009461"),
    (20, 1, "0.200", "0.421306", "0.125524", "26.420", "0.1222", "0.01293"),
    (20, 10, "0.000", "0.801332", "0.0168031", "19.952", None, None),
    (20, 10, "0.010", "0.743385", "0.0169552", "19.124", "0.003315", "7.964e-07"),
    (20, 10, "0.050", "0.493633", "0.014042", "15.179", "0.03045", "0.0001781"),
    (20, 100, "0.000", "0.887400", "0.000384006", "7.394", None, None),
    (20, 100, "0.010", "0.351995", "0.000233519", "4.580", "0.01249", "3.07e-06"),
    (20, 1000, "0.000", "0.922289", "4.94751e-06", "2.440", None, None),
]
TABLE_1_1_UNSTABLE = [r for r in TABLE_1_1 if r[6] is not None]

# Table 1.1 'rupt' rows, both contact angles: theta_deg, u*, D*_rup, F*, V*, delta (deg).
RUPTURE_1_1 = [
    (0, 0, "0.39936", "0.30518", "0.186616", "33.534"),
    (0, 1, "0.28109", "0.26392", "0.0756165", "24.801"),
    (0, 10, "0.09157", "0.17162", "0.00470937", "9.737"),
    (0, 100, "0.01459", "0.08853", "5.8712e-05", "2.388"),
    (0, 1000, "0.00175", "0.04222", "3.99038e-07", "0.526"),
    (20, 0, "0.33950", "0.29253", "0.133243", "24.614"),
    (20, 1, "0.24385", "0.25565", "0.0570997", "18.889"),
    (20, 10, "0.08247", "0.16856", "0.00394215", "8.184"),
    (20, 100, "0.01347", "0.08737", "5.23629e-05", "2.189"),
    (20, 1000, "0.00163", "0.04171", "3.64534e-07", "0.504"),
]
# At the fold dD/d(delta) = 0, so the bridge there (F*, V*, delta) is fixed only to ~sqrt of the
# solver tolerance: the reference solver's rtol 1e-11 (physics-reference provenance, [COMPUTED])
# gives ~3e-6 relative. (Row theta = 20, u* = 1000: V* = 3.64534e-07 printed, wetdem 3.6453310e-07,
# an independent solve_ivp fold 3.6453312e-07: the printed last digit is 2 units off.)
FOLD_REL = 3e-6


@pytest.mark.filterwarnings("ignore:capillary law")  # u* = 0 is outside [1e-2, 1e4]
@pytest.mark.parametrize("theta_deg,u,D,F,V,delta,Fu,Vu", TABLE_1_1)
def test_table_1_1_stable_columns(theta_deg, u, D, F, V, delta, Fu, Vu):
    # Reference: physics-reference Table 1.1, every row, stable columns (F*, V*: 6 significant
    # digits, delta: 3 decimals) -> printed digits + 1e-6 relative.
    f, v, d, exists = equal_spheres(u, theta_deg, float(D))
    assert exists
    assert_printed(f, F, what="F* stable")
    assert_printed(v, V, what="V* stable")
    assert_printed(d, delta, what="delta stable")


@pytest.mark.filterwarnings("ignore:capillary law")
@pytest.mark.parametrize("theta_deg,u,D,F,V,delta,Fu,Vu", TABLE_1_1_UNSTABLE)
def test_table_1_1_unstable_columns(theta_deg, u, D, F, V, delta, Fu, Vu):
    # Reference: physics-reference Table 1.1 'F* unstable', 'V* unstable' (the other root at the
    # same D*, section 1.6), every row that has them. They are printed to 4 significant digits
    # (3 for V* = 3.07e-06), i.e. half a unit = 5e-5 .. 5e-4 relative: a flat 2e-4 would reject
    # correctly rounded values (V* 0.001033 is 4.0e-4 off, F* 0.1222 3.8e-4), so printed digits.
    fam = CC.yl_family(float(u), 1.0, 1.0, theta_deg * DEG, float(D))
    assert np.isfinite(fam["unstable_delta"]) and fam["unstable_delta"] < fam["stable_delta"]
    p = CC.yl_profile(float(u), 1.0, 1.0, theta_deg * DEG, fam["unstable_delta"])
    assert p["valid"] and p["gap"] == pytest.approx(float(D), abs=1e-12)
    assert_printed(p["force"], Fu, what="F* unstable")
    assert_printed(p["volume"], Vu, what="V* unstable")


@pytest.mark.filterwarnings("ignore:capillary law")
@pytest.mark.parametrize("theta_deg,u,Drup,F,V,delta", RUPTURE_1_1)
def test_table_1_1_rupture_rows(theta_deg, u, Drup, F, V, delta):
    # Reference: physics-reference Table 1.1 'rupt' rows (both theta): the fold gap D*_rup
    # (5 decimals), and the bridge there: F* (5 decimals), V* (6 significant digits), delta
    # (3 decimals). Printed digits + 3e-6 relative (FOLD_REL, fold conditioning).
    rup = float(
        cap.evaluate(
            "young_laplace",
            1.0,
            1.0,
            0.0,
            suction=float(u),
            surface_tension=1.0,
            contact_angle=theta_deg * DEG,
        )["rupture_distance"]
    )
    assert_printed(rup, Drup, what="D*_rup")
    f, v, d, exists = equal_spheres(u, theta_deg, rup)  # the bridge at gap = rupture gap
    assert exists
    assert_printed(f, F, rel=FOLD_REL, what="F* at rupture")
    assert_printed(v, V, rel=FOLD_REL, what="V* at rupture")
    assert_printed(d, delta, rel=FOLD_REL, what="delta at rupture")
    # and the finite force jump of section 4.5: just past the fold there is no bridge at all
    f_past, v_past, _, exists_past = equal_spheres(u, theta_deg, rup * (1 + 1e-9))
    assert not exists_past and f_past == 0 and v_past == 0 and f > 0


# ---------------------------------------------------------------- Table 1.2 ------------------
# Exact columns of physics-reference Table 1.2 (imposed volume, equal spheres R = gamma = 1):
# theta_deg, V*, D*, F* exact, u* adopted, delta (deg); the rows whose bridge is the stable
# (least grand potential) root of the constant-suction family at the adopted u*, i.e. what the
# public law returns.
TABLE_1_2_STABLE = [
    (0, 1e-4, 0.000, "0.96446", "223.807", "5.303"),
    (0, 1e-4, 0.005, "0.47049", "189.058", "4.024"),
    (0, 1e-4, 0.010, "0.22960", "134.513", "3.325"),
    (0, 1e-3, 0.000, "0.93615", "63.947", "9.700"),
    (0, 1e-3, 0.005, "0.77043", "63.043", "8.854"),
    (0, 1e-3, 0.010, "0.61772", "59.663", "8.137"),
    (0, 1e-3, 0.020, "0.38879", "49.165", "7.081"),
    (0, 1e-2, 0.000, "0.88440", "16.225", "18.152"),
    (0, 1e-2, 0.005, "0.83975", "16.276", "17.646"),
    (0, 1e-2, 0.010, "0.79457", "16.243", "17.166"),
    (0, 1e-2, 0.020, "0.70496", "15.928", "16.286"),
    (0, 1e-2, 0.050, "0.47322", "13.536", "14.289"),
    (0, 1e-2, 0.100, "0.25143", "8.376", "12.717"),
    (0, 0.05, 0.000, "0.82357", "5.116", "28.758"),
    (0, 0.05, 0.005, "0.80808", "5.142", "28.404"),
    (0, 0.05, 0.010, "0.79228", "5.161", "28.060"),
    (0, 0.05, 0.020, "0.75995", "5.177", "27.399"),
    (0, 0.05, 0.050, "0.66062", "5.055", "25.642"),
    (0, 0.05, 0.100, "0.50701", "4.393", "23.470"),
    (0, 0.05, 0.200, "0.29824", "2.412", "21.574"),
    (20, 1e-4, 0.000, "0.90253", "207.471", "5.235"),
    (20, 1e-4, 0.005, "0.44234", "175.192", "3.944"),
    (20, 1e-4, 0.010, "0.21713", "124.105", "3.214"),
    (20, 1e-3, 0.000, "0.87294", "58.475", "9.473"),
    (20, 1e-3, 0.005, "0.72027", "57.691", "8.623"),
    (20, 1e-3, 0.010, "0.57909", "54.588", "7.894"),
    (20, 1e-3, 0.020, "0.36670", "44.841", "6.790"),
    (20, 1e-2, 0.000, "0.81885", "14.324", "17.362"),
    (20, 1e-2, 0.005, "0.77878", "14.383", "16.858"),
    (20, 1e-2, 0.010, "0.73808", "14.363", "16.376"),
    (20, 1e-2, 0.020, "0.65704", "14.094", "15.482"),
    (20, 1e-2, 0.050, "0.44572", "11.922", "13.367"),
    (20, 1e-2, 0.100, "0.24170", "7.134", "11.382"),
    (20, 0.05, 0.000, "0.75534", "4.187", "26.823"),
    (20, 0.05, 0.005, "0.74208", "4.215", "26.475"),
    (20, 0.05, 0.010, "0.72850", "4.236", "26.135"),
    (20, 0.05, 0.020, "0.70054", "4.258", "25.475"),
    (20, 0.05, 0.050, "0.61360", "4.168", "23.682"),
    (20, 0.05, 0.100, "0.47689", "3.585", "21.316"),
    (20, 0.05, 0.200, "0.28849", "1.774", "18.570"),
]
# Rows of Table 1.2 the public law cannot reproduce (not tested above):
# * on the UNSTABLE branch of the constant-suction family at the adopted u* (a constant-volume
#   bridge can pass the suction fold before its own rupture; the table's delta is the small
#   root): theta = 0: (V*, D*) = (1e-4, 0.02), (1e-3, 0.05), (1e-3, 0.1), (1e-2, 0.2),
#   (0.05, 0.3); theta = 20: (1e-4, 0.02), (1e-4, 0.05), (1e-3, 0.05), (1e-3, 0.1),
#   (1e-2, 0.2), (0.05, 0.3). They are checked below on the family's unstable root
#   (TABLE_1_2_UNSTABLE), which only the kernel's yl_family exposes.
# * the 'rupt' rows (maximum gap of the constant-volume family): those with u* < 0 need a
#   negative suction, which the solver rejects (theta = 0: V* = 1e-2 u* = -0.599, V* = 0.05
#   u* = -1.171; theta = 20: V* = 1e-4, 1e-3, 1e-2, 0.05 at u* = -5.646, -3.665, -2.706,
#   -2.316); the two with u* > 0 (theta = 0: V* = 1e-4 u* = 4.775, V* = 1e-3 u* = 1.085) lie on
#   the unstable branch and are a maximum over the family, not a root at a given gap. Their
#   D*_rup is used as a reference by test_capillary_laws (RUPT_1_2).
TABLE_1_2_UNSTABLE = [
    (0, 1e-4, 0.020, "0.08322", "69.393", "2.767"),
    (0, 1e-3, 0.050, "0.12834", "22.843", "5.834"),
    (0, 1e-3, 0.100, "0.03383", "1.992", "7.481"),
    (0, 1e-2, 0.200, "0.09255", "1.102", "14.140"),
    (0, 0.05, 0.300, "0.18565", "0.559", "22.388"),
    (20, 1e-4, 0.020, "0.07993", "62.763", "2.563"),
    (20, 1e-4, 0.050, "0.01657", "0.610", "2.410"),
    (20, 1e-3, 0.050, "0.12401", "20.144", "5.266"),
    (20, 1e-3, 0.100, "0.04241", "1.450", "5.007"),
    (20, 1e-2, 0.200, "0.09959", "0.418", "10.513"),
    (20, 0.05, 0.300, "0.18821", "0.067", "17.644"),
]


@pytest.mark.parametrize("theta_deg,V,D,F,u,delta", TABLE_1_2_STABLE)
def test_table_1_2_exact_columns(theta_deg, V, D, F, u, delta):
    # Reference: physics-reference Table 1.2 exact columns (F* exact: 5 decimals, u*: 3
    # decimals, delta: 3 decimals), stable rows. The constant-volume bridge is reproduced by
    # root-finding on the suction at constant volume (as test_willett_like_table_5_1), in a
    # +-3 % bracket around the printed u* (V_stable decreases with u* at fixed D, section 1.7.3);
    # the root is found on the kernel's stable root (what the law evaluates, 4x cheaper than a
    # full evaluate call), then the public law is evaluated there. Printed digits + 1e-6
    # relative (~5e-6 relative on F*, ~1e-5 on u* and delta).
    th, u_ref = theta_deg * DEG, float(u)

    def vol(uu):
        d = CC.yl_family(uu, 1.0, 1.0, th, D)["stable_delta"]
        return CC.yl_profile(uu, 1.0, 1.0, th, d)["volume"] - V if np.isfinite(d) else -V

    s = brentq(vol, 0.97 * u_ref, 1.03 * u_ref, xtol=1e-13, rtol=1e-14)
    f, v, d, exists = equal_spheres(s, theta_deg, D)  # public law at (D, s), R = gamma = 1
    assert exists and v == pytest.approx(V, rel=1e-10)
    assert_printed(f, F, what="F* exact")
    assert_printed(s, u, what="u*")
    assert_printed(d, delta, what="delta")


@pytest.mark.parametrize("theta_deg,V,D,F,u,delta", TABLE_1_2_UNSTABLE)
def test_table_1_2_unstable_branch_rows(theta_deg, V, D, F, u, delta):
    # Reference: physics-reference Table 1.2 exact columns, the rows on the unstable root of the
    # constant-suction family (listed above). Root-finding on u* of the unstable-root volume
    # (V_unstable grows with u* up to the fold): bracket from 0.97 u* up to 1.03 u*, pulled
    # back towards u* while the gap is past the family's fold. Printed digits + 1e-6 relative.
    th, u_ref = theta_deg * DEG, float(u)

    def unstable(uu):
        fam = CC.yl_family(uu, 1.0, 1.0, th, D)
        if not np.isfinite(fam["unstable_delta"]):
            return None
        return CC.yl_profile(uu, 1.0, 1.0, th, fam["unstable_delta"])

    hi = 1.03 * u_ref
    while unstable(hi) is None:
        hi = u_ref + 0.5 * (hi - u_ref)
    uu = brentq(lambda x: unstable(x)["volume"] - V, 0.97 * u_ref, hi, xtol=1e-14, rtol=1e-14)
    p = unstable(uu)
    assert p["gap"] == pytest.approx(D, abs=1e-12) and p["volume"] == pytest.approx(V, rel=1e-10)
    # the public law at the same state returns the other (stable, larger) root
    _, v_law, _, _ = equal_spheres(uu, theta_deg, D)
    assert v_law > 1.01 * V
    assert_printed(p["force"], F, what="F* exact")
    assert_printed(uu, u, what="u*")
    assert_printed(math.degrees(p["delta1"]), delta, what="delta")


# ---------------------------------------------------------------- section 1.6 ----------------
# Zero-suction maximum gap D_max/R2 (theta = 0) versus the radius ratio r = R2/R1.
MAXD_COMPUTED = [  # physics-reference 1.6, "the reference solver" [COMPUTED]
    (1.0, "0.39936"),
    (1.1, "0.3806"),
    (1.25, "0.3565"),
    (1.5, "0.3239"),
    (2.0, "0.2770"),
    (3.0, "0.2198"),
    (5.0, "0.1614"),
]
MAXD_DURIEZ = [  # physics-reference 1.6, writesCapFile.m comment [SEEN], FD solver
    (1.0, 0.3995),
    (1.1, 0.3808),
    (1.25, 0.3567),
    (1.5, 0.3241),
    (1.75, 0.2983),
    (2.0, 0.2772),
    (3.0, 0.2199),
    (4.0, 0.1852),
    (5.0, 0.1615),
]


def zero_suction_maxd(r):
    out = cap.evaluate("young_laplace", 1.0 / r, 1.0, 0.0, suction=0.0, surface_tension=1.0)
    swapped = cap.evaluate("young_laplace", 1.0, 1.0 / r, 0.0, suction=0.0, surface_tension=1.0)
    assert float(swapped["rupture_distance"]) == pytest.approx(
        float(out["rupture_distance"]), rel=1e-12
    )
    return float(out["rupture_distance"])  # in units of R2 = 1


@pytest.mark.filterwarnings("ignore:capillary law")  # u* = 0 is outside [1e-2, 1e4]
@pytest.mark.parametrize("r,maxd", MAXD_COMPUTED)
def test_zero_suction_max_gap_reference_solver(r, maxd):
    # Reference: physics-reference 1.6, zero-suction maximum gaps of the reference solver
    # (theta = 0, per R2; 4-5 significant digits) -> printed digits + 1e-6 relative.
    assert_printed(zero_suction_maxd(r), maxd, what=f"maxD r={r}")


@pytest.mark.filterwarnings("ignore:capillary law")
@pytest.mark.parametrize("r,maxd", MAXD_DURIEZ)
def test_zero_suction_max_gap_duriez(r, maxd):
    # Reference: physics-reference 1.6, maxD of the YADE capillary-file generator (all nine
    # ratios, including r = 1.75 and 4 which the reference solver did not list). Duriez's FD
    # discretisation error: the document's two lists differ by up to 2e-4 (r = 1.1, 1.25,
    # 1.5, 2), plus 5e-5 rounding -> 2.5e-4 absolute.
    assert abs(zero_suction_maxd(r) - maxd) <= 2.5e-4


# ---------------------------------------------------------------- Table 7.2 ------------------
def identity_components(p, r1, r2, u, theta):
    """Per-bridge mu-UNSAT terms of physics-reference 7.1 (gamma = 1, s = u, lengths in R2) for
    a yl_profile dict: returns (11-component, 33-component)."""
    return mu_unsat_components(
        p["delta1"], p["delta2"], p["volume"], p["nn11"], p["nn33"], r1, r2, u, 1.0, theta
    )


TABLE_7_2 = [  # R1, R2, theta_deg, u*, delta1_deg, 33-component (= F (R1 + R2 + D))
    (1.0, 1.0, 0, 10.0, 20, "8.93990137"),
    (1.0, 1.0, 20, 3.0, 30, "9.47832480"),
    (0.5, 1.0, 0, 10.0, 25, "3.05691910"),
    (0.5, 1.0, 30, 2.0, 30, "2.79804083"),
    (1.0, 1.0, 0, 0.0, 30, "3.75503536"),
    (0.3, 1.0, 10, 50.0, 15, "1.51869227"),
]


@pytest.mark.parametrize("r1,r2,theta_deg,u,d1_deg,c33_ref", TABLE_7_2)
def test_table_7_2_rows(r1, r2, theta_deg, u, d1_deg, c33_ref):
    # Reference: physics-reference Table 7.2, every row: the 33-component and F (R1 + R2 + D)
    # (both printed to 9 significant digits -> printed digits + 1e-9 relative, section 8.6) and
    # the 11-component, which the table gives as solver noise (<= 5.3e-12): |c11| <= 1e-9 F L.
    th = theta_deg * DEG
    p = CC.yl_profile(u, r1, r2, th, d1_deg * DEG)
    assert p["valid"]
    fl = 2 * math.pi * p["force"] * (r1 + r2 + p["gap"])
    c11, c33 = identity_components(p, r1, r2, u, th)
    assert_printed(fl, c33_ref, rel=1e-9, what="F (R1 + R2 + D)")
    assert_printed(c33, c33_ref, rel=1e-9, what="33-component")
    assert abs(c11) <= 1e-9 * fl
