"""wetdem.capillary.choose_law: the cheapest law within a measured tolerance, with evidence.

Reference everywhere: the exact Young-Laplace solver (capillary.evaluate("young_laplace")),
itself checked to 1e-11 against an independent solver in tests/test_capillary_exact.py.
"""

from __future__ import annotations

import numpy as np
import pytest

from wetdem import capillary as cap

GAMMA = 0.0728
R = 5e-5
SUCTION = (2e3, 3e4)  # s R / gamma ~ 1.4-20
SMALL = {"radius": R, "radius_ratio": (1.0, 2.0), "n_samples": 120}


def _errors(law, opts, smp, quantity="force", control="suction"):
    geo = (smp["r1"], smp["r2"], smp["gap"])
    kw = {"surface_tension": GAMMA, "contact_angle": smp["contact_angle"], **opts}
    ctl = {"suction": smp["suction"]} if control == "suction" else {"volume": smp["volume"]}
    ev = cap.evaluate(law, *geo, **ctl, **kw)
    ref = smp[quantity]
    return np.where(ev["exists"], np.abs(ev[quantity] / ref - 1), 1.0)


@pytest.mark.parametrize("tol", [3e-2, 2e-4, 1e-9])
def test_suction_choice_is_cheapest_within_tolerance(tol):
    # reference: exact solver at the returned sample points; the evidence must be
    # self-consistent and the choice the cheapest passing candidate
    c = cap.choose_law(tol, suction=SUCTION, **SMALL)
    assert c.max_error <= tol
    passing = [k for k in c.candidates if k["max_error"] <= tol]
    assert all(k["passes"] == (k["max_error"] <= tol) for k in c.candidates)
    assert c.cost_ns == min(k["ns"] for k in passing)
    # the chosen law's error recomputed from the samples equals the reported one
    if c.law != "young_laplace":
        err = _errors(c.law, c.options, c.samples)
        assert err.max() == pytest.approx(c.max_error, rel=1e-12)
    # tables: coarse ~1e-3, default ~1e-4, fine ~2e-5 (benchmarks/CAPILLARY_RESULTS.md):
    # a loose tolerance takes a table, an impossible one the exact solver
    if tol == 3e-2:
        assert c.law == "young_laplace_table"
    if tol == 1e-9:
        assert c.law == "young_laplace"


def test_suction_choice_holds_on_fresh_points():
    # reference: exact solver on an independent sample (another seed) over the same ranges:
    # the chosen law stays within twice the tolerance there
    tol = 2e-3
    c = cap.choose_law(tol, suction=SUCTION, **SMALL)
    fresh = cap.choose_law(1.0, suction=SUCTION, seed=7, **SMALL)
    err = _errors(c.law, c.options, fresh.samples)
    assert err.max() <= 2 * tol
    # the sample covers the ranges asked for, corners included
    s = c.samples
    assert s["suction"].min() == pytest.approx(SUCTION[0]) and s["suction"].max() == pytest.approx(
        SUCTION[1]
    )
    ratio = s["r2"] / s["r1"]
    assert ratio.min() == pytest.approx(1.0) and ratio.max() == pytest.approx(2.0)
    rup = cap.evaluate(
        "young_laplace", s["r1"], s["r2"], 0.0, suction=s["suction"], surface_tension=GAMMA
    )["rupture_distance"]
    assert np.all(s["gap"] >= 0) and np.all(s["gap"] <= 0.99 * rup * (1 + 1e-12))


def test_toroid_loses_bridges_near_rupture():
    # reference: exact solver; benchmarks/CAPILLARY_RESULTS.md reports the toroid rupturing
    # before the exact bridge in ~10 % of a wide sample: over gaps up to 0.99 D_rup it must
    # lose some bridges and so never pass a tolerance below 1
    c = cap.choose_law(0.5, suction=SUCTION, **SMALL)
    toro = next(k for k in c.candidates if k["law"] == "toroidal")
    assert toro["lost"] > 0 and not toro["passes"]


@pytest.mark.parametrize("tol, expect", [(0.6, "willett_simple"), (0.06, "willett")])
def test_volume_choice(tol, expect):
    # reference: exact bridges at the sampled volumes; physics-reference Table 1.2 gives the
    # closed forms' accuracy (Willett's full fit within ~4 %, the simple form ~30 %): a loose
    # tolerance takes the cheapest closed form, a 6 % one only Willett's full fit
    vol = (1e-4 * R**3, 1e-2 * R**3)
    c = cap.choose_law(tol, volume=vol, control="volume", gap=(0.0, 0.8), **SMALL)
    assert c.law == expect
    s = c.samples
    assert np.all(s["volume"] >= vol[0] * (1 - 1e-3)) and np.all(s["volume"] <= vol[1] * (1 + 1e-3))
    err = _errors(c.law, c.options, s, control="volume")
    assert err.max() == pytest.approx(c.max_error, rel=1e-12)


def test_volume_no_law_raises_with_evidence():
    # reference: physics-reference Table 1.2 (no closed form within 0.1 % over V* 1e-4-1e-2)
    vol = (1e-4 * R**3, 1e-2 * R**3)
    with pytest.raises(cap.NoLawWithinTolerance) as exc:
        cap.choose_law(1e-3, volume=vol, control="volume", **SMALL)
    ev = exc.value.evidence
    assert ev.law is None and len(ev.candidates) == 5
    assert all(not k["passes"] and k["max_error"] > 1e-3 for k in ev.candidates)


def test_measured_speed_orders_exact_last():
    # reference: benchmarks/CAPILLARY_RESULTS.md (exact ~4e5 ns, tables ~200-300 ns per bridge
    # through evaluate): measured now, the exact solver costs > 100x a table
    c = cap.choose_law(3e-2, suction=SUCTION, speed="measure", **SMALL)
    ns = {k["name"]: k["ns"] for k in c.candidates}
    assert ns["young_laplace"] > 100 * ns["young_laplace_table[coarse]"]
    assert "measured" in c.speed_source


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"tolerance": 0.0, "suction": SUCTION}, "tolerance"),
        ({"tolerance": 0.1}, "suction control needs"),
        ({"tolerance": 0.1, "suction": SUCTION, "control": "volume"}, "volume control needs"),
        ({"tolerance": 0.1, "suction": (3e4, 2e3)}, "low <= high"),
        ({"tolerance": 0.1, "suction": SUCTION, "radius_ratio": (0.5, 2)}, "radius_ratio"),
        ({"tolerance": 0.1, "suction": SUCTION, "contact_angle": (0, 2.0)}, "pi/2"),
        ({"tolerance": 0.1, "suction": SUCTION, "gap": (0, 1.5)}, "gap"),
        ({"tolerance": 0.1, "suction": SUCTION, "quantity": "torque"}, "quantity"),
        ({"tolerance": 0.1, "suction": SUCTION, "speed": "guess"}, "speed"),
        (
            {"tolerance": 0.1, "volume": (1e-15, 1e-14), "control": "volume", "quantity": "volume"},
            "as given",
        ),
    ],
)
def test_bad_arguments(kwargs, match):
    # reference: the documented argument rules of choose_law
    with pytest.raises(ValueError, match=match):
        cap.choose_law(**kwargs)
