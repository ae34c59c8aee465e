"""Size distributions: sampling against the analytic distributions (seeds 002, 004)."""

import numpy as np
import pytest
from scipy import stats

from wetdem import psd


def mass_fraction_and_error(d, x):
    """Sample mass fraction finer than x and its standard error (delta method)."""
    w = d**3
    f = np.sum(w[d <= x]) / np.sum(w)
    se = np.sqrt(np.sum((w * ((d <= x) - f)) ** 2)) / np.sum(w)
    return f, se


def test_uniform_by_mass_ks_against_analytic_cdf():
    # reference: number CDF of n(d) ~ d^-3 on [a, b], F = (a^-2 - d^-2) / (a^-2 - b^-2),
    # written out here independently of the module
    a, b = 0.2e-3, 1.8e-3
    dist = psd.uniform_by_mass(a, b)
    d = dist.sample(20000, 7)
    assert d.min() >= a and d.max() <= b
    res = stats.kstest(d, lambda x: (a**-2 - np.clip(x, a, b) ** -2) / (a**-2 - b**-2))
    assert res.pvalue > 1e-3
    # a number-uniform sample of the same range is rejected by the same test
    bad = np.random.default_rng(7).uniform(a, b, 20000)
    assert stats.kstest(bad, dist.cdf_by_number).pvalue < 1e-6
    # mass passing is linear in d (uniform by mass)
    for x in (0.5e-3, 1.0e-3, 1.5e-3):
        assert dist.cdf_by_mass(x) == pytest.approx((x - a) / (b - a))
        f, se = mass_fraction_and_error(d, x)
        assert abs(f - (x - a) / (b - a)) < 4 * se
    # number mean 2ab / (a + b)
    assert dist.d_mean == pytest.approx(2 * a * b / (a + b))
    assert np.mean(d) == pytest.approx(dist.d_mean, rel=0.02)


@pytest.mark.parametrize("span", [0.0, 0.1, 0.5, 0.9])
def test_size_span_relation(span):
    # reference: seed 002, S = (dmax - dmin) / (dmax + dmin) -> dmax / dmin = (1 + S) / (1 - S)
    for kw in ({"d_max": 2e-3}, {"d_min": 0.1e-3}, {"d_mean": 1e-3}):
        dist = psd.from_size_span(span, **kw)
        assert dist.d_max / dist.d_min == pytest.approx((1 + span) / (1 - span))
        assert psd.size_span(dist.d_min, dist.d_max) == pytest.approx(span, abs=1e-12)
        name, value = next(iter(kw.items()))
        assert getattr(dist, name) == pytest.approx(value)
    d = psd.from_size_span(span, d_max=2e-3).sample(5000, 1)
    assert (d.max() - d.min()) / (d.max() + d.min()) <= span + 1e-12
    if span > 0:
        assert (d.max() - d.min()) / (d.max() + d.min()) > 0.95 * span


@pytest.mark.parametrize("interpolation", ["log", "linear"])
def test_from_curve_reproduces_mass_passing(interpolation):
    # reference: the grading curve's own points (mass passing), within 4 sampling errors
    sizes = [0.1e-3, 0.2e-3, 0.5e-3, 1.0e-3, 2.0e-3]
    passing = [0.0, 0.1, 0.45, 0.8, 1.0]
    dist = psd.from_curve(sizes, passing, interpolation=interpolation)
    d = dist.sample(400_000, 3)
    assert d.min() >= sizes[0] and d.max() <= sizes[-1]
    for x, p in zip(sizes[1:-1], passing[1:-1]):
        assert dist.cdf_by_mass(x) == pytest.approx(p)
        f, se = mass_fraction_and_error(d, x)
        assert abs(f - p) < 4 * se, (x, f, p, se)
    # between points: linear in ln d (log) or in d (linear)
    x = np.sqrt(0.5e-3 * 1.0e-3) if interpolation == "log" else 0.75e-3
    f, se = mass_fraction_and_error(d, x)
    assert abs(f - 0.625) < 4 * se
    assert dist.cdf_by_mass(x) == pytest.approx(0.625)
    # the number CDF used for sampling is the one the samples follow
    assert stats.kstest(d, dist.cdf_by_number).pvalue > 1e-3
    # and the mass-mean diameter agrees (within 4 sampling errors, delta method)
    w = d**3
    mean = np.sum(w * d) / np.sum(w)
    se = np.sqrt(np.sum((w * (d - mean)) ** 2)) / np.sum(w)
    assert abs(mean - dist.d_mean_mass) < 4 * se


def test_from_curve_linear_equals_uniform_by_mass():
    # reference: a two-point linear curve is uniform by mass
    a = psd.from_curve([1e-3, 2e-3], [0, 1], interpolation="linear")
    b = psd.uniform_by_mass(1e-3, 2e-3)
    np.testing.assert_array_equal(a.sample(100, 5), b.sample(100, 5))


def test_seeded_sampling_and_monodisperse():
    # reference: same seed -> same bits; a monodisperse distribution has one size
    dist = psd.from_size_span(0.6, d_mean=1e-3)
    np.testing.assert_array_equal(dist.sample(50, 11), dist.sample(50, 11))
    assert not np.array_equal(dist.sample(50, 11), dist.sample(50, 12))
    g1, g2 = np.random.default_rng(4), np.random.default_rng(4)
    np.testing.assert_array_equal(dist.sample(10, g1), dist.sample(10, g2))
    m = psd.monodisperse(1e-3)
    np.testing.assert_array_equal(m.sample(5, 0), np.full(5, 1e-3))
    assert m.d_min == m.d_max == m.d_mean == 1e-3
    assert isinstance(psd.from_size_span(0.0, d_mean=1e-3), psd.Monodisperse)


@pytest.mark.parametrize(
    "build,match",
    [
        (lambda: psd.monodisperse(0.0), "d must be > 0"),
        (lambda: psd.uniform_by_mass(2e-3, 1e-3), "d_max must be >= d_min"),
        (lambda: psd.uniform_by_mass(-1e-3, 1e-3), "d_min must be > 0"),
        (lambda: psd.from_size_span(0.95, d_max=1e-3), "span must be in"),
        (lambda: psd.from_size_span(-0.1, d_max=1e-3), "span must be in"),
        (lambda: psd.from_size_span(0.5), "exactly one of d_mean, d_max, d_min"),
        (lambda: psd.from_size_span(0.5, d_max=1e-3, d_min=1e-4), "exactly one"),
        (lambda: psd.from_size_span(0.5, d_mean=-1.0), "d_mean must be > 0"),
        (lambda: psd.from_curve([1e-3], [1.0]), "sizes must be a 1-D array of >= 2"),
        (lambda: psd.from_curve([2e-3, 1e-3], [0, 1]), "sizes must be strictly increasing"),
        (lambda: psd.from_curve([0.0, 1e-3], [0, 1]), "sizes must be finite and > 0"),
        (lambda: psd.from_curve([1e-3, 2e-3, 3e-3], [0, 0.6, 0.5]), "passing must be finite"),
        (lambda: psd.from_curve([1e-3, 2e-3], [0, 100]), "passing must go from 0 to 1"),
        (lambda: psd.from_curve([1e-3, 2e-3], [0.2, 1]), "passing must go from 0 to 1"),
        (lambda: psd.from_curve([1e-3, 2e-3], [0, 1, 1]), "passing must have the shape"),
        (lambda: psd.from_curve([1e-3, 2e-3], [0, 1], interpolation="cubic"), "interpolation"),
        (lambda: psd.monodisperse(1e-3).sample(-1, 0), "n must be a whole number"),
        (lambda: psd.uniform_by_mass(1e-3, 2e-3).sample(2.5, 0), "n must be a whole number"),
    ],
)
def test_bad_inputs_raise(build, match):
    with pytest.raises(ValueError, match=match):
        build()


@pytest.mark.parametrize(
    "curve",
    [psd.uniform_by_mass(80e-6, 120e-6), psd.from_size_span(0.9, d_mean=100e-6)],
    ids=["uniform-by-mass", "span-0.9-log"],
)
def test_sampled_diameters_are_the_c_library_bits(curve):
    """Reference: the inverse-CDF formula of GradingCurve written out per sphere with Python's
    math.pow and math.log (the C library). Sampling must give exactly these bits: NumPy's own
    float64 power and log go through SIMD kernels chosen by the CPU, so diameters, and every
    packing built from them, would otherwise depend on the machine type."""
    import math

    n, seed = 2000, 11
    got = curve.sample(n, rng=seed)
    g = np.random.default_rng(seed)
    u_seg, u = g.random(n), g.random(n)
    m = 3 if curve.interpolation == "linear" else 4
    d = list(map(float, curve.sizes))
    p = list(map(float, curve.passing))
    seg = []
    for a, b, p0, p1 in zip(d[:-1], d[1:], p[:-1], p[1:]):
        c = (p1 - p0) / (b - a) if m == 3 else (p1 - p0) / math.log(b / a)
        seg.append((a, b, c * (math.pow(a, 1 - m) - math.pow(b, 1 - m)) / (m - 1)))
    cum = np.cumsum([w for _, _, w in seg])
    k = np.minimum(np.searchsorted(cum / cum[-1], u_seg, side="right"), len(seg) - 1)
    want = []
    for ki, ui in zip(k.tolist(), u.tolist()):
        lo, hi = math.pow(seg[ki][0], 1 - m), math.pow(seg[ki][1], 1 - m)
        want.append(math.pow(lo - ui * (lo - hi), -1.0 / (m - 1)))
    np.testing.assert_array_equal(got, np.array(want))
