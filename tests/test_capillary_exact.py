"""Exact Young-Laplace law (wetdem.capillary 'young_laplace') against independent references.

References: physics-reference.md (Tables 1.1, 5.1, 5.2, sections 1.9, 4.1, 4.3, 4.4, 7.2) and an
independent solution written here (scipy solve_ivp DOP853 on the arc-length ODE, eq. 2).
"""

import math
import warnings

import numpy as np
import pytest
from bridge_identity import mu_unsat_components
from scipy.integrate import solve_ivp
from scipy.optimize import brentq, minimize_scalar

import wetdem.capillary as cap
from wetdem import _core

CC = _core.capillary
DEG = math.pi / 180


# ---------------------------------------------------------------- independent solver ---------
def ivp_profile(u, a, b, theta, d1):
    """Arc-length form (physics-reference eq. 2) integrated with solve_ivp at rtol 1e-12.

    Lengths in the unit of a, b; u = s L / gamma. Returns gap, volume, f = F/(2 pi gamma L), d2.
    """
    s1 = math.sin(d1)
    f = a * s1 * math.sin(d1 + theta) + 0.5 * u * a * a * s1 * s1

    def g(d):
        return b * math.sin(d) * math.sin(d + theta) + 0.5 * u * b * b * math.sin(d) ** 2 - f

    d2 = brentq(g, 0.0, 0.5 * (math.pi - theta), xtol=1e-300, rtol=1e-15)
    phi_end = 0.5 * math.pi - theta - d2

    def rhs(t, y):
        z, rho, phi, vol = y
        return [
            math.cos(phi),
            math.sin(phi),
            math.cos(phi) / rho + u,
            math.pi * rho**2 * math.cos(phi),
        ]

    def ev(t, y):
        return y[2] - phi_end

    ev.terminal, ev.direction = True, 1
    y0 = [a * math.cos(d1), a * s1, d1 + theta - 0.5 * math.pi, 0.0]
    sol = solve_ivp(rhs, [0.0, 100.0], y0, method="DOP853", rtol=1e-12, atol=1e-15, events=ev)
    z, rho, _, vint = sol.y_events[0][0]
    assert abs(rho - b * math.sin(d2)) < 1e-9 * b  # meets sphere 2 consistently with eq. 4

    def cap_v(r, d):
        return math.pi / 3 * r**3 * (1 - math.cos(d)) ** 2 * (2 + math.cos(d))

    gap = z + b * math.cos(d2) - a - b
    return gap, vint - cap_v(a, d1) - cap_v(b, d2), f, d2


def ivp_bridge(u, a, b, theta, gap):
    """Rupture (max of gap(d1)) and the stable bridge at `gap`, from the independent solver."""
    grid = np.geomspace(1e-4, math.pi / 2 - theta, 40)
    gaps = []
    for d in grid:
        try:
            gaps.append(ivp_profile(u, a, b, theta, d)[0])
        except (ValueError, IndexError):
            gaps.append(-np.inf)
    i = int(np.argmax(gaps))
    res = minimize_scalar(
        lambda d: -ivp_profile(u, a, b, theta, d)[0],
        bracket=(grid[i - 1], grid[i], grid[i + 1]),
        method="brent",
        options={"xtol": 1e-12},
    )
    d_fold, d_rup = res.x, -res.fun
    j = next(k for k in range(i + 1, len(grid)) if gaps[k] < gap)
    d1 = brentq(lambda d: ivp_profile(u, a, b, theta, d)[0] - gap, d_fold, grid[j], xtol=1e-15)
    g, v, f, d2 = ivp_profile(u, a, b, theta, d1)
    return {"rupture": d_rup, "volume": v, "force": f, "delta1": d1, "delta2": d2}


@pytest.mark.parametrize(
    "u,a,b,theta_deg,d1",
    [
        (1.0, 1, 1, 0, 30 * DEG),
        (10.0, 0.5, 1.5, 20, 15 * DEG),
        (300.0, 0.2, 1.8, 45, 3 * DEG),
        (0.05, 1.5, 0.5, 10, 12 * DEG),
    ],
)
def test_profile_matches_ivp(u, a, b, theta_deg, d1):
    # Reference: independent solve_ivp integration of eq. 2 (this file); 1e-9 relative.
    p = CC.yl_profile(u, a, b, theta_deg * DEG, d1)
    gap, vol, f, d2 = ivp_profile(u, a, b, theta_deg * DEG, d1)
    assert p["valid"]
    assert p["gap"] == pytest.approx(gap, rel=1e-9, abs=1e-12)
    assert p["volume"] == pytest.approx(vol, rel=1e-9)
    assert p["force"] == pytest.approx(f, rel=1e-13)
    assert p["delta2"] == pytest.approx(d2, rel=1e-12)


def test_quadrature_oracle_equal_spheres():
    # Reference: physics-reference 1.5 quadrature (eq. 7): u*=1, delta=30 deg, theta=0 ->
    # D* = 0.260676692685, V* = 0.132077184831.
    p = CC.yl_profile(1.0, 1.0, 1.0, 0.0, 30 * DEG)
    assert p["gap"] == pytest.approx(0.260676692685, rel=1e-10)
    assert p["volume"] == pytest.approx(0.132077184831, rel=1e-10)


@pytest.mark.parametrize(
    "r1,r2,theta_deg,ustar,gapfrac",
    [
        (1.0, 1.0, 0, 1.0, 0.5),
        (1.0, 3.0, 30, 20.0, 0.3),
        (2.0, 1.0, 10, 0.2, 0.9),
        (1.0, 10.0, 45, 500.0, 0.6),
    ],
)
def test_bridge_matches_independent_solver(r1, r2, theta_deg, ustar, gapfrac):
    # Reference: independent solve_ivp solution + scipy root/extremum finders; 1e-6 relative
    # on force, volume, filling angles and rupture distance.
    gamma, th = 0.07, theta_deg * DEG
    L = 0.5 * (r1 + r2)
    s = ustar * gamma / L
    a, b = min(r1, r2) / L, max(r1, r2) / L
    rup = cap.evaluate(
        "young_laplace", r1, r2, 0.0, suction=s, surface_tension=gamma, contact_angle=th
    )["rupture_distance"]
    gap = gapfrac * float(rup)
    ref = ivp_bridge(ustar, a, b, th, gap / L)
    out = cap.evaluate(
        "young_laplace", r1, r2, gap, suction=s, surface_tension=gamma, contact_angle=th
    )
    assert float(rup) / L == pytest.approx(ref["rupture"], rel=1e-6)
    assert float(out["force"]) == pytest.approx(2 * math.pi * gamma * L * ref["force"], rel=1e-6)
    assert float(out["volume"]) == pytest.approx(ref["volume"] * L**3, rel=1e-6)
    small, big = (
        ("filling_angle1", "filling_angle2") if r1 <= r2 else ("filling_angle2", "filling_angle1")
    )
    assert float(out[small]) == pytest.approx(ref["delta1"], rel=1e-6)
    assert float(out[big]) == pytest.approx(ref["delta2"], rel=1e-6)


# ---------------------------------------------------------------- Table 1.1 ------------------
TABLE_1_1 = [  # theta_deg, u*, D*, F*, V*, delta(deg)   (physics-reference Table 1.1, stable)
    (0, 0, 0.0, 0.681479, 0.439791, 55.641),
    (0, 0, 0.2, 0.574514, 0.469032, 49.285),
    (0, 1, 0.1, 0.633335, 0.223091, 40.526),
    (0, 10, 0.05, 0.559706, 0.017945, 17.784),
    (0, 100, 0.01, 0.417728, 0.000297579, 5.193),
    (0, 1000, 0.0, 0.982788, 5.64967e-06, 2.538),
    (20, 0, 0.3, 0.411290, 0.24744, 31.637),
    (20, 1, 0.2, 0.421306, 0.125524, 26.420),
    (20, 10, 0.01, 0.743385, 0.0169552, 19.124),
    (20, 100, 0.0, 0.887400, 0.000384006, 7.394),
]
RUPTURE_1_1 = [
    (0, 0, 0.39936),
    (0, 1, 0.28109),
    (0, 10, 0.09157),
    (0, 100, 0.01459),
    (0, 1000, 0.00175),
    (20, 1, 0.24385),
    (20, 100, 0.01347),
]


@pytest.mark.filterwarnings("ignore:capillary law")  # u* = 0 rows are outside [1e-2, 1e4]
@pytest.mark.parametrize("theta_deg,u,D,F,V,delta", TABLE_1_1)
def test_table_1_1(theta_deg, u, D, F, V, delta):
    # Reference: physics-reference Table 1.1 (6 significant digits) -> 1e-5 relative.
    R, gamma = 1e-3, 0.0728
    out = cap.evaluate(
        "young_laplace",
        R,
        R,
        D * R,
        suction=u * gamma / R,
        surface_tension=gamma,
        contact_angle=theta_deg * DEG,
    )
    assert float(out["force"]) / (2 * math.pi * gamma * R) == pytest.approx(F, rel=1e-5)
    assert float(out["volume"]) / R**3 == pytest.approx(V, rel=1e-5)
    assert math.degrees(float(out["filling_angle1"])) == pytest.approx(delta, abs=1e-3)


@pytest.mark.filterwarnings("ignore:capillary law")
@pytest.mark.parametrize("theta_deg,u,Drup", RUPTURE_1_1)
def test_table_1_1_rupture(theta_deg, u, Drup):
    # Reference: Table 1.1 'rupt' rows (5 significant digits, last digit rounded).
    out = cap.evaluate(
        "young_laplace",
        1.0,
        1.0,
        0.0,
        suction=u,
        surface_tension=1.0,
        contact_angle=theta_deg * DEG,
    )
    assert float(out["rupture_distance"]) == pytest.approx(Drup, rel=6e-5 if Drup > 0.01 else 3e-3)


def test_yade_regression_point():
    # Reference: physics-reference 1.9 (YADE checkCapillaryEngineStandalone): u*=1, D*=0.1 ->
    # V* = 0.223091, F/(gamma R) = 3.97936 (exact, 6 digits).
    out = cap.evaluate("young_laplace", 1.0, 1.0, 0.1, suction=1.0, surface_tension=1.0)
    assert float(out["volume"]) == pytest.approx(0.223091, rel=3e-6)
    assert float(out["force"]) == pytest.approx(3.97936, rel=3e-6)


def test_branch_least_grand_potential():
    # Reference: physics-reference 1.6: at u*=1, D*=0.1 the stable bridge has E* = -0.455, the
    # unstable +0.0078; wetdem returns the least-Omega root; both roots exist below rupture.
    fam = CC.yl_family(1.0, 1.0, 1.0, 0.0, 0.1)
    st = CC.yl_profile(1.0, 1.0, 1.0, 0.0, fam["stable_delta"])
    un = CC.yl_profile(1.0, 1.0, 1.0, 0.0, fam["unstable_delta"])
    assert st["omega"] == pytest.approx(-0.455, abs=5e-4)
    assert un["omega"] == pytest.approx(0.0078, abs=1e-4)  # 2 digits given
    assert un["volume"] == pytest.approx(0.0009775, rel=1e-3)
    for u, th, r in [(0.1, 0.0, 1.0), (30.0, 0.5, 4.0), (1000.0, 0.2, 15.0)]:
        a, b = 2 / (1 + r), 2 * r / (1 + r)
        rup = CC.yl_family(u, a, b, th, 0.0)["rupture"]
        for frac in (0.1, 0.5, 0.95):
            fam = CC.yl_family(u, a, b, th, frac * rup)
            o_s = CC.yl_profile(u, a, b, th, fam["stable_delta"])["omega"]
            o_u = CC.yl_profile(u, a, b, th, fam["unstable_delta"])["omega"]
            assert o_s < o_u
        # past rupture: no root at all
        assert math.isnan(CC.yl_family(u, a, b, th, rup * (1 + 1e-9))["stable_delta"])


# ---------------------------------------------------------------- limits ---------------------
@pytest.mark.parametrize(
    "ratio,u2,ref",
    [(0.5, 100, 0.93669), (0.5, 1000, 0.97894), (0.25, 100, 0.91786), (0.25, 1000, 0.97270)],
)
def test_derjaguin_contact_limit(ratio, u2, ref):
    # Reference: physics-reference 4.1 (F/(2 pi gamma R_eff) at contact, u*(R2) = s R2/gamma,
    # 5 digits) and the limit F -> 2 pi gamma R_eff cos(theta) as u* -> infinity.
    out = cap.evaluate("young_laplace", ratio, 1.0, 0.0, suction=u2, surface_tension=1.0)
    reff = 2 * ratio / (1 + ratio)
    assert float(out["force"]) / (2 * math.pi * reff) == pytest.approx(ref, abs=2e-5)


@pytest.mark.parametrize("theta_deg", [0, 20, 40])
def test_vanishing_bridge_limit(theta_deg):
    # Reference: physics-reference 4.1: 1 - F*/cos(theta) ~ 0.017 at u* = 1000, shrinking as
    # u* grows; at u* = 1e4 within 1 %; monotone approach.
    th = theta_deg * DEG
    prev = 1.0
    for u in (10.0, 100.0, 1000.0, 1e4):
        out = cap.evaluate(
            "young_laplace", 1.0, 1.0, 0.0, suction=u, surface_tension=1.0, contact_angle=th
        )
        defect = 1 - float(out["force"]) / (2 * math.pi * math.cos(th))
        assert 0 < defect < prev
        prev = defect
    assert prev < 0.01


def test_symmetry_r1_r2():
    # Reference: physics-reference 4.3 (R1 <-> R2 gives identical bridges).
    kw = dict(suction=3000.0, surface_tension=0.07, contact_angle=0.3)
    a = cap.evaluate("young_laplace", 0.4e-3, 1.1e-3, 2e-5, **kw)
    b = cap.evaluate("young_laplace", 1.1e-3, 0.4e-3, 2e-5, **kw)
    for k in ("force", "volume", "neck_radius", "liquid_gas_area", "rupture_distance"):
        assert float(a[k]) == pytest.approx(float(b[k]), rel=1e-12)
    assert float(a["filling_angle1"]) == pytest.approx(float(b["filling_angle2"]), rel=1e-12)
    assert float(a["wetted_area1"]) == pytest.approx(float(b["wetted_area2"]), rel=1e-12)


def test_unequal_spheres_symmetry_oracle():
    # Reference: physics-reference 4.3: R1 = 0.5, R2 = 1, u*(R2) = 10, theta = 0, delta_small =
    # 20 deg -> delta_big = 10.644341 deg, D* = 0.074226642615, V* = 0.005177307553,
    # F* = F/(2 pi gamma R2) = 0.204711112271.
    p = CC.yl_profile(10.0, 0.5, 1.0, 0.0, 20 * DEG)
    assert math.degrees(p["delta2"]) == pytest.approx(10.644341, abs=1e-6)
    assert p["gap"] == pytest.approx(0.074226642615, rel=1e-9)
    assert p["volume"] == pytest.approx(0.005177307553, rel=1e-9)
    assert p["force"] == pytest.approx(0.204711112271, rel=1e-11)


@pytest.mark.parametrize("lam", [1e-3, 7.5, 1e2])
def test_scaling(lam):
    # Reference: physics-reference 4.4: lengths x lam, suction / lam -> F x lam, V x lam^3.
    kw = dict(surface_tension=0.05, contact_angle=0.2)
    a = cap.evaluate("young_laplace", 1.0, 2.0, 0.05, suction=4.0, **kw)
    b = cap.evaluate("young_laplace", lam, 2 * lam, 0.05 * lam, suction=4.0 / lam, **kw)
    assert float(b["force"]) == pytest.approx(lam * float(a["force"]), rel=1e-9)
    assert float(b["volume"]) == pytest.approx(lam**3 * float(a["volume"]), rel=1e-9)
    assert float(b["rupture_distance"]) == pytest.approx(
        lam * float(a["rupture_distance"]), rel=1e-9
    )


# ---------------------------------------------------------------- section 7.2 identity -------
def stress_identity(out, r1, r2, gap, s, gamma, theta):
    """Per-bridge mu-UNSAT terms (physics-reference 7.1) of a law's output: (11, 33)."""
    return mu_unsat_components(
        float(out["filling_angle1"]),
        float(out["filling_angle2"]),
        float(out["volume"]),
        float(out["lg_nn11"]),
        float(out["lg_nn33"]),
        r1,
        r2,
        s,
        gamma,
        theta,
    )


@pytest.mark.parametrize(
    "r1,r2,theta_deg,ustar,gapfrac",
    [
        (1.0, 1.0, 0, 10.0, 0.3),
        (1.0, 1.0, 20, 3.0, 0.0),
        (0.5, 1.0, 30, 2.0, 0.7),
        (0.3, 1.0, 10, 50.0, 0.99),
        (1.0, 0.05, 50, 500.0, 0.5),
        (1.0, 1.0, 0, 0.01, 0.5),
        (1.0, 4.0, 40, 2000.0, 0.9),
        (2.0, 1.0, 15, 0.5, 0.999),
    ],
)
@pytest.mark.filterwarnings("ignore:capillary law")  # ratio 20 and theta 50 are at the edge
def test_per_bridge_stress_identity(r1, r2, theta_deg, ustar, gapfrac):
    # Reference: physics-reference 7.2: lateral (11) component vanishes and the axial one equals
    # F (R1 + R2 + D); section 8.6's 1e-9 relative to F (R1 + R2 + D), up to 0.999 D_rup.
    gamma, th = 1.0, theta_deg * DEG
    s = ustar * gamma * 2 / (r1 + r2)
    rup = float(
        cap.evaluate(
            "young_laplace", r1, r2, 0.0, suction=s, surface_tension=gamma, contact_angle=th
        )["rupture_distance"]
    )
    gap = gapfrac * rup
    out = cap.evaluate(
        "young_laplace", r1, r2, gap, suction=s, surface_tension=gamma, contact_angle=th
    )
    c11, c33 = stress_identity(out, r1, r2, gap, s, gamma, th)
    fl = float(out["force"]) * (r1 + r2 + gap)
    assert bool(out["exists"])
    assert abs(c11) <= 1e-9 * fl
    assert c33 == pytest.approx(fl, rel=1e-9)
    # area identity A_lg = 2 nn11 + nn33 (physics-reference 1.4)
    assert float(out["liquid_gas_area"]) == pytest.approx(
        2 * float(out["lg_nn11"]) + float(out["lg_nn33"]), rel=1e-11
    )


def test_identity_fails_without_contact_angle():
    # Reference: physics-reference 7.2 (iii): omitting theta in B' breaks the identity.
    th, s = 30 * DEG, 2.0
    out = cap.evaluate(
        "young_laplace", 0.5, 1.0, 0.05, suction=s, surface_tension=1.0, contact_angle=th
    )
    c11, _ = stress_identity(out, 0.5, 1.0, 0.05, s, 1.0, th)
    c11_wrong, _ = stress_identity(out, 0.5, 1.0, 0.05, s, 1.0, 0.0)
    fl = float(out["force"]) * 1.55
    assert abs(c11) < 1e-8 * fl < 1e-3 * abs(c11_wrong)


# ---------------------------------------------------------------- surrogates of experiments --
TABLE_5_2 = [  # s (Pa), D (mm), F (mN), V (mm^3), delta (deg)
    (40, 0.00, 1.2046, 6.7113, 27.351),
    (40, 0.25, 0.9890, 6.7093, 24.247),
    (70, 0.10, 1.1186, 3.5112, 21.401),
    (70, 0.50, 0.4332, 1.5244, 12.322),
    (140, 0.00, 1.3087, 1.3319, 17.659),
    (140, 0.25, 0.6373, 0.9141, 11.850),
]


@pytest.mark.parametrize("s,D,F,V,delta", TABLE_5_2)
def test_gras_like_table_5_2(s, D, F, V, delta):
    # Reference: physics-reference Table 5.2 (Gras et al. 2013 configuration as in seed 004:
    # R = 5 mm, gamma = 0.051 N/m, theta = 20 deg; 5 digits) -> 1e-4 relative. (Against the
    # real experiment the reference expects ~10 %, not tested: no data.)
    out = cap.evaluate(
        "young_laplace",
        5e-3,
        5e-3,
        D * 1e-3,
        suction=s,
        surface_tension=0.051,
        contact_angle=20 * DEG,
    )
    assert float(out["force"]) * 1e3 == pytest.approx(F, rel=1e-4)
    assert float(out["volume"]) * 1e9 == pytest.approx(V, rel=1e-4)
    assert math.degrees(float(out["filling_angle1"])) == pytest.approx(delta, abs=2e-3)


@pytest.mark.parametrize("s,Drup", [(40, 0.7183), (70, 0.5243), (140, 0.3317)])
def test_gras_like_rupture(s, Drup):
    # Reference: Table 5.2 rupture rows (4 digits).
    out = cap.evaluate(
        "young_laplace", 5e-3, 5e-3, 0.0, suction=s, surface_tension=0.051, contact_angle=20 * DEG
    )
    assert float(out["rupture_distance"]) * 1e3 == pytest.approx(Drup, rel=2e-4)


TABLE_5_1 = [
    (0.00, 277.68, 204.40),
    (0.05, 196.67, 194.16),
    (0.20, 65.59, 96.20),
    (0.10, 132.84, 162.91),
]  # D (mm), F exact (uN), s adopted (Pa)
# (Rows D >= 0.3 mm lie on the constant-suction unstable branch: a volume-controlled bridge can
# pass the suction fold before its own rupture, so the suction law cannot reproduce them.)


@pytest.mark.parametrize("D,F,s_ref", TABLE_5_1)
def test_willett_like_table_5_1(D, F, s_ref):
    # Reference: physics-reference Table 5.1 (Willett et al. 2000 configuration: R = 2.381 mm,
    # gamma = 20.6 mN/m, theta = 0, V = 74.2 nL; 5 digits). The constant-volume bridge is found
    # here by root-finding the exact constant-suction law on s. Tolerance 2e-4 relative.
    R, gamma, V = 2.381e-3, 0.0206, 74.2e-12

    def vol(s):
        o = cap.evaluate("young_laplace", R, R, D * 1e-3, suction=s, surface_tension=gamma)
        return float(o["volume"]) - V if bool(o["exists"]) else -V

    # V(s) at fixed D is not monotone near the constant-volume rupture: bracket tightly.
    s = brentq(vol, 0.97 * s_ref, 1.03 * s_ref, xtol=1e-10)
    out = cap.evaluate("young_laplace", R, R, D * 1e-3, suction=s, surface_tension=gamma)
    assert s == pytest.approx(s_ref, rel=2e-4)
    assert float(out["force"]) * 1e6 == pytest.approx(F, rel=2e-4)


# ---------------------------------------------------------------- clean failure --------------
def test_past_rupture_is_clean():
    # Past rupture: no bridge, force = volume = 0, no NaN; just below it a finite bridge.
    out = cap.evaluate("young_laplace", 1e-3, 1e-3, 0.0, suction=100.0)
    rup = float(out["rupture_distance"])
    o = cap.evaluate(
        "young_laplace", 1e-3, 1e-3, [rup * (1 - 1e-9), rup * (1 + 1e-9), 1.0], suction=100.0
    )
    assert o["exists"].tolist() == [True, False, False]
    assert o["force"][0] > 0 and np.all(o["force"][1:] == 0) and np.all(o["volume"][1:] == 0)
    assert np.all(np.isfinite(np.stack([o[k] for k in o if k != "exists"])))


def test_overlap_uses_contact_bridge():
    a = cap.evaluate("young_laplace", 1e-3, 2e-3, [0.0, -1e-4], suction=500.0)
    assert a["force"][0] == a["force"][1] and a["volume"][0] == a["volume"][1]


@pytest.mark.parametrize(
    "r1,r2,s,theta",
    [
        (1.0, 1.0, 1e7, 0.0),
        (1.0, 100.0, 10.0, 0.0),
        (1.0, 1.0, 1.0, 89 * DEG),
        (1.0, 1.0, 0.0, 0.0),
        (1e-6, 1e-6, 1e-3, 0.5),
    ],
)
def test_outside_validity_fails_cleanly(r1, r2, s, theta):
    # Extreme suction, radius ratio 100, contact angle near 90 deg, zero suction: a warning
    # (once per law) when outside the documented range, and never NaN in the outputs.
    cap._WARNED.discard("young_laplace")
    with warnings.catch_warnings(record=True) as rec:
        warnings.simplefilter("always")
        out = cap.evaluate(
            "young_laplace",
            r1,
            r2,
            [0.0, 0.01 * r1],
            suction=s,
            surface_tension=1.0,
            contact_angle=theta,
        )
    for k, v in out.items():
        if k != "exists":
            assert np.all(np.isfinite(v)), k
    assert np.all(out["force"] >= 0)
    u = s * 0.5 * (r1 + r2)
    outside = not (1e-2 <= u <= 1e4) or max(r1, r2) / min(r1, r2) > 20 or theta > 60 * DEG
    assert (len(rec) == 1) == outside
    if outside:
        assert "validity" in str(rec[0].message)
