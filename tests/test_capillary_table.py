"""Interpolated exact-solution tables ('young_laplace_table') vs the exact solver.

Reference: wetdem's exact Young-Laplace solver (itself validated in test_capillary_exact.py).
"""

import math
import time
import warnings

import numpy as np
import pytest

import wetdem.capillary as cap

DEG = math.pi / 180


def random_points(n, theta, seed):
    """Seeded random points over the documented domain: u* = s (R1+R2)/(2 gamma) log-uniform in
    [1e-2, 1e4], ratio log-uniform in [1, 20], gap uniform in [0, D_rup]."""
    rng = np.random.default_rng(seed)
    u = np.exp(rng.uniform(np.log(1e-2), np.log(1e4), n))
    ratio = np.exp(rng.uniform(0, np.log(20), n))
    r1 = 1e-4 * np.exp(rng.uniform(0, np.log(100), n))
    r2 = r1 * ratio
    swap = rng.random(n) < 0.5
    r1, r2 = np.where(swap, r2, r1), np.where(swap, r1, r2)
    gamma = 0.0728
    s = u * gamma / (0.5 * (r1 + r2))
    kw = dict(surface_tension=gamma, contact_angle=theta)
    rup = cap.evaluate("young_laplace", r1, r2, 0.0, suction=s, **kw)["rupture_distance"]
    gap = rng.uniform(0, 1, n) * rup
    return r1, r2, gap, s, kw


@pytest.mark.parametrize("theta_deg", [0, 25, 60])
def test_default_table_max_error(theta_deg):
    # Reference: exact solver at 400 seeded random points; max relative error on force and
    # volume <= 1e-3 (observed ~4e-4, worst next to rupture), rupture distance <= 1e-4.
    r1, r2, gap, s, kw = random_points(400, theta_deg * DEG, seed=theta_deg)
    ex = cap.evaluate("young_laplace", r1, r2, gap, suction=s, **kw)
    tb = cap.evaluate("young_laplace_table", r1, r2, gap, suction=s, **kw)
    assert np.array_equal(ex["exists"], tb["exists"])
    ef = np.max(np.abs(tb["force"] / ex["force"] - 1))
    ev = np.max(np.abs(tb["volume"] / ex["volume"] - 1))
    er = np.max(np.abs(tb["rupture_distance"] / ex["rupture_distance"] - 1))
    print(f"theta={theta_deg}: max rel err force {ef:.2e} volume {ev:.2e} rupture {er:.2e}")
    assert ef <= 1e-3 and ev <= 1e-3 and er <= 1e-4
    for k in ("filling_angle1", "filling_angle2", "neck_radius", "liquid_gas_area"):
        assert np.max(np.abs(tb[k] / ex[k] - 1)) < 3e-3, k


@pytest.mark.slow
@pytest.mark.parametrize("theta_deg", [0, 10, 20, 30, 40, 50, 60])
def test_default_table_max_error_dense(theta_deg):
    # Same as above with 3000 points per angle (slow).
    r1, r2, gap, s, kw = random_points(3000, theta_deg * DEG, seed=100 + theta_deg)
    ex = cap.evaluate("young_laplace", r1, r2, gap, suction=s, **kw)
    tb = cap.evaluate("young_laplace_table", r1, r2, gap, suction=s, **kw)
    assert np.max(np.abs(tb["force"] / ex["force"] - 1)) <= 1e-3
    assert np.max(np.abs(tb["volume"] / ex["volume"] - 1)) <= 1e-3


def test_resolutions_are_ordered():
    # Coarser tables are less accurate; 'fine' <= 1e-4 (observed ~3e-5).
    r1, r2, gap, s, kw = random_points(300, 15 * DEG, seed=7)
    ex = cap.evaluate("young_laplace", r1, r2, gap, suction=s, **kw)
    errs = {}
    for res in ("coarse", "default", "fine"):
        tb = cap.evaluate("young_laplace_table", r1, r2, gap, suction=s, resolution=res, **kw)
        errs[res] = np.max(np.abs(tb["force"] / ex["force"] - 1))
    assert errs["fine"] < errs["default"] < errs["coarse"] < 1e-2
    assert errs["fine"] < 1e-4


def test_table_rupture_is_exact_boundary():
    # Past the table's own rupture distance: no bridge, zeros, no NaN.
    kw = dict(suction=200.0, surface_tension=0.07)
    rup = float(cap.evaluate("young_laplace_table", 1e-3, 2e-3, 0.0, **kw)["rupture_distance"])
    out = cap.evaluate("young_laplace_table", 1e-3, 2e-3, [rup * (1 - 1e-12), rup * 1.000001], **kw)
    assert out["exists"].tolist() == [True, False]
    assert out["force"][1] == 0 and out["volume"][1] == 0 and out["force"][0] > 0


def test_outside_domain_falls_back_to_exact_with_warning():
    cap._WARNED.discard("young_laplace_table")
    with pytest.warns(UserWarning, match="exact solver used"):
        tb = cap.evaluate("young_laplace_table", 1e-3, 1e-3, 1e-6, suction=1e-3)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ex = cap.evaluate("young_laplace", 1e-3, 1e-3, 1e-6, suction=1e-3)
    assert float(tb["force"]) == float(ex["force"])


def test_build_time_and_disk_cache(tmp_path):
    # A default table for a new contact angle builds in seconds; the disk cache round-trips
    # bit for bit.
    theta = 0.123456
    t0 = time.perf_counter()
    tab = cap.get_table(theta, "default")
    dt = time.perf_counter() - t0
    print(f"default table build: {dt:.2f} s")
    assert dt < 20 and tab.failures == 0
    cap.set_cache_dir(tmp_path)
    try:
        cap._TABLES.clear()
        t1 = cap.get_table(theta, "coarse")
        files = list(tmp_path.glob("yl_table_*.npz"))
        assert len(files) == 1
        cap._TABLES.clear()
        t2 = cap.get_table(theta, "coarse")  # loaded from disk
        assert np.array_equal(t1.values, t2.values)
        args = (
            np.array([1e-3]),
            np.array([3e-3]),
            np.array([1e-5]),
            np.array([300.0]),
            np.array([0.07]),
        )
        assert t1.evaluate(*args)["force"][0] == t2.evaluate(*args)["force"][0]
    finally:
        cap.set_cache_dir(None)


def test_many_angles_in_one_call():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        th = np.array([0.0, 0.3, 0.0, 0.3])
        out = cap.evaluate(
            "young_laplace_table",
            1e-3,
            1e-3,
            1e-5,
            suction=500.0,
            contact_angle=th,
            resolution="coarse",
        )
    assert out["force"][0] == out["force"][2] and out["force"][1] == out["force"][3]
    assert out["force"][0] > out["force"][1]
