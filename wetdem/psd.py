r"""Particle size distributions (PSD): sampling sphere diameters from a grading.

All sizes are *diameters* in metres. A grading is described by its cumulative mass (volume)
fraction passing, :math:`P(d)`; the spheres are drawn from the *number* distribution that
gives that mass distribution. For spheres of one density the number density is

.. math:: n(d) \propto \frac{1}{d^3}\,\frac{dP}{dd},

so a distribution uniform by mass (:math:`dP/dd` constant, seeds 002 and 004) has
:math:`n(d) \propto d^{-3}` on :math:`[d_{min}, d_{max}]`.

Distributions are small frozen objects with

* ``sample(n, rng)`` -> (n,) diameters [m] (``rng``: a ``numpy.random.Generator`` or a seed),
* ``d_min``, ``d_max`` [m], ``d_mean`` (number mean) [m],
* ``cdf_by_mass(d)`` (mass fraction finer than d) and ``cdf_by_number(d)``.

Builders: :func:`monodisperse`, :func:`uniform_by_mass`, :func:`from_size_span` (seed 002's
span :math:`S = (d_{max} - d_{min}) / (d_{max} + d_{min})`) and :func:`from_curve` (any
grading curve). Sampling is exact (inverse transform of the analytic number CDF).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from . import _validate as v

__all__ = [
    "Monodisperse",
    "GradingCurve",
    "monodisperse",
    "uniform_by_mass",
    "from_size_span",
    "from_curve",
    "size_span",
]


def _rng(rng) -> np.random.Generator:
    if isinstance(rng, np.random.Generator):
        return rng
    if rng is None or (isinstance(rng, (int, np.integer)) and not isinstance(rng, bool)):
        return v.rng("rng", rng)  # refuses negative seeds, naming rng
    raise TypeError(f"rng must be a numpy.random.Generator, an int seed or None, got {rng!r}")


def _count(n) -> int:
    return v.whole("n", n, minimum=0)


def _diameter(name, d) -> float:
    return v.positive(name, v.real(name, d))


def _bounds(d_min, d_max) -> tuple[float, float]:
    lo, hi = _diameter("d_min", d_min), _diameter("d_max", d_max)
    if hi < lo:
        raise ValueError(f"d_max must be >= d_min, got d_min = {lo}, d_max = {hi}")
    return lo, hi


def size_span(d_min: float, d_max: float) -> float:
    """Seed 002's size span ``S = (d_max - d_min) / (d_max + d_min)`` [-] of diameters
    ``0 < d_min <= d_max`` [m] (finite)."""
    lo, hi = _bounds(d_min, d_max)
    return (hi - lo) / (hi + lo)


@dataclass(frozen=True)
class Monodisperse:
    """All spheres of diameter ``d`` [m], finite and > 0 (checked on construction)."""

    d: float

    def __post_init__(self):
        object.__setattr__(self, "d", _diameter("d", self.d))

    @property
    def d_min(self) -> float:
        return self.d

    @property
    def d_max(self) -> float:
        return self.d

    @property
    def d_mean(self) -> float:
        return self.d

    def sample(self, n: int, rng=None) -> np.ndarray:
        """(n,) diameters [m] (all equal; ``rng`` is accepted for a uniform interface)."""
        _rng(rng)
        return np.full(_count(n), self.d)

    def cdf_by_mass(self, d) -> np.ndarray:
        """Mass fraction finer than or equal to ``d`` (a step at ``self.d``)."""
        return np.where(np.asarray(d, dtype=float) >= self.d, 1.0, 0.0)

    cdf_by_number = cdf_by_mass


def _libm(f, x):
    """f (math.pow or math.log, one argument bound) elementwise through the C library.

    NumPy dispatches float64 power and log to SIMD kernels picked by the CPU at run time
    (AVX-512 ones where the CPU has them), whose last bits need not match the C library's;
    the sampled diameters, and every packing built from them, would then depend on the
    machine type. The C library's pow and log are the same code on every x86-64 glibc.
    """
    x = np.asarray(x, dtype=float)
    return np.fromiter((f(float(t)) for t in x.ravel()), float, x.size).reshape(x.shape)


def _as_power(k: int, d):
    return _libm(lambda t: math.pow(t, -k), d)


@dataclass(frozen=True)
class GradingCurve:
    r"""Piecewise grading curve: mass passing ``passing[i]`` at diameter ``sizes[i]`` [m].

    Between two points the mass passing is interpolated linearly in ``d``
    (``interpolation="linear"``) or in ``ln d`` (``"log"``, the usual semi-log grading chart).
    On segment k, :math:`[a, b] = [d_k, d_{k+1}]` with mass fraction
    :math:`\Delta P_k`, the number density is

    * linear: :math:`n(d) = c_k d^{-3}`, :math:`c_k = \Delta P_k / (b - a)` (uniform by mass),
    * log: :math:`n(d) = c_k d^{-4}`, :math:`c_k = \Delta P_k / \ln(b/a)`,

    in units of "number per unit solid volume" up to the constant :math:`\pi/6`. With
    :math:`m = 3` (linear) or 4 (log) the segment's number weight is
    :math:`w_k = c_k (a^{1-m} - b^{1-m}) / (m - 1)` and within it
    :math:`d = (a^{1-m} - u\,(a^{1-m} - b^{1-m}))^{1/(1-m)}`, u uniform in [0, 1).
    Build with :func:`from_curve`, :func:`uniform_by_mass` or :func:`from_size_span`.
    """

    sizes: tuple
    passing: tuple
    interpolation: str = "log"

    def __post_init__(self):
        # checked whichever way it is built (from_curve or the constructor), stored as tuples
        d, p = _checked_curve(self.sizes, self.passing, self.interpolation)
        object.__setattr__(self, "sizes", tuple(d.tolist()))
        object.__setattr__(self, "passing", tuple(p.tolist()))

    # ---------------------------------------------------------------- internals
    @property
    def _m(self) -> int:
        return 3 if self.interpolation == "linear" else 4

    def _segments(self):
        d = np.asarray(self.sizes, dtype=float)
        p = np.asarray(self.passing, dtype=float)
        a, b, dp = d[:-1], d[1:], np.diff(p)
        if self.interpolation == "linear":
            c = dp / (b - a)
        else:
            c = dp / _libm(math.log, b / a)
        m = self._m
        w = c * (_as_power(m - 1, a) - _as_power(m - 1, b)) / (m - 1)
        return a, b, c, w

    # ---------------------------------------------------------------- public
    @property
    def d_min(self) -> float:
        """Smallest diameter with mass [m]."""
        p = np.asarray(self.passing)
        return float(self.sizes[int(np.flatnonzero(p > 0)[0]) - 1])

    @property
    def d_max(self) -> float:
        """Largest diameter [m] (where the curve first reaches 1)."""
        p = np.asarray(self.passing)
        return float(self.sizes[int(np.flatnonzero(p >= 1.0)[0])])

    @property
    def d_mean(self) -> float:
        r"""Number-mean diameter :math:`\int d\,n\,dd / \int n\,dd` [m]."""
        a, b, c, w = self._segments()
        m = self._m
        first = c * (_as_power(m - 2, a) - _as_power(m - 2, b)) / (m - 2)
        return float(np.sum(first) / np.sum(w))

    @property
    def d_mean_mass(self) -> float:
        r"""Mass-mean diameter :math:`\int d\,dP` [m]."""
        a, b, c, _ = self._segments()
        if self.interpolation == "linear":
            return float(np.sum(c * (b * b - a * a) / 2))
        return float(np.sum(c * (b - a)))

    def cdf_by_mass(self, d) -> np.ndarray:
        """Mass fraction finer than ``d`` [-], the grading curve itself (same shape as d)."""
        d = np.asarray(d, dtype=float)
        xs = np.asarray(self.sizes, dtype=float)
        x, xd = (d, xs) if self.interpolation == "linear" else (np.log(d), np.log(xs))
        return np.interp(x, xd, np.asarray(self.passing, dtype=float), left=0.0, right=1.0)

    def cdf_by_number(self, d) -> np.ndarray:
        """Number fraction of spheres finer than ``d`` [-] (same shape as d)."""
        d = np.asarray(d, dtype=float)
        a, b, c, w = self._segments()
        m = self._m
        cum = np.concatenate([[0.0], np.cumsum(w)])
        k = np.clip(np.searchsorted(b, d, side="left"), 0, len(a) - 1)
        dc = np.clip(d, a[k], b[k])
        part = c[k] * (_as_power(m - 1, a[k]) - _as_power(m - 1, dc)) / (m - 1)
        out = (cum[k] + part) / cum[-1]
        out = np.where(d <= a[0], 0.0, np.where(d >= b[-1], 1.0, out))
        return np.clip(out, 0.0, 1.0)

    def sample(self, n: int, rng=None) -> np.ndarray:
        """(n,) diameters [m] drawn independently from the number distribution (seeded:
        the same ``rng`` seed gives the same bits)."""
        n = _count(n)
        g = _rng(rng)
        a, b, c, w = self._segments()
        m = self._m
        cum = np.cumsum(w)
        u_seg, u = g.random(n), g.random(n)
        k = np.minimum(np.searchsorted(cum / cum[-1], u_seg, side="right"), len(a) - 1)
        lo, hi = _as_power(m - 1, a[k]), _as_power(m - 1, b[k])
        e = -1.0 / (m - 1)
        return _libm(lambda t: math.pow(t, e), lo - u * (lo - hi))


# ---------------------------------------------------------------------- builders
def monodisperse(d: float) -> Monodisperse:
    """One size: diameter ``d`` > 0 [m]."""
    return Monodisperse(d)


def uniform_by_mass(d_min: float, d_max: float) -> GradingCurve | Monodisperse:
    r"""Uniform distribution of mass (volume) between ``d_min`` and ``d_max`` [m] (seeds 002,
    004): :math:`P(d) = (d - d_{min}) / (d_{max} - d_{min})`, number density
    :math:`\propto d^{-3}`, number CDF
    :math:`F(d) = (d_{min}^{-2} - d^{-2}) / (d_{min}^{-2} - d_{max}^{-2})`, number mean
    :math:`2 d_{min} d_{max} / (d_{min} + d_{max})`. ``d_min == d_max`` gives a monodisperse
    distribution. Both finite and > 0 [m], ``d_min <= d_max``."""
    lo, hi = _bounds(d_min, d_max)
    if hi == lo:
        return Monodisperse(lo)
    return GradingCurve((lo, hi), (0.0, 1.0), "linear")


def from_size_span(
    span: float,
    *,
    d_mean: float | None = None,
    d_max: float | None = None,
    d_min: float | None = None,
) -> GradingCurve | Monodisperse:
    r"""Uniform-by-mass distribution of size span ``span`` = S (seed 002), 0 <= S <= 0.9.

    :math:`S = (d_{max} - d_{min}) / (d_{max} + d_{min})`, hence
    :math:`d_{max} / d_{min} = (1 + S) / (1 - S)`. Give exactly one scale: ``d_mean`` (number
    mean, :math:`2 d_{min} d_{max} / (d_{min} + d_{max})`), ``d_max`` or ``d_min`` [m].
    """
    s = v.in_range("span", v.real("span", span), 0.0, 0.9)
    given = {k: x for k, x in (("d_mean", d_mean), ("d_max", d_max), ("d_min", d_min))}
    given = {k: x for k, x in given.items() if x is not None}
    if len(given) != 1:
        raise ValueError(
            f"from_size_span: give exactly one of d_mean, d_max, d_min (got {sorted(given)})"
        )
    ((name, value),) = given.items()
    value = _diameter(name, value)
    ratio = (1.0 + s) / (1.0 - s)
    if name == "d_min":
        lo = value
    elif name == "d_max":
        lo = value / ratio
    else:  # d_mean = 2 lo hi / (lo + hi) = 2 ratio lo / (1 + ratio)
        lo = value * (1.0 + ratio) / (2.0 * ratio)
    return uniform_by_mass(lo, lo * ratio) if s > 0 else Monodisperse(lo)


def from_curve(sizes, passing, *, interpolation: str = "log") -> GradingCurve:
    """Any grading curve by mass (see :class:`GradingCurve`).

    Parameters
    ----------
    sizes : (K,) array [m]
        Sieve diameters, strictly increasing, > 0, K >= 2.
    passing : (K,) array [-]
        Cumulative mass fraction finer than each size, non-decreasing, from 0 at
        ``sizes[0]`` to 1 at ``sizes[-1]`` (fractions, not percent).
    interpolation : {"log", "linear"}
        Mass passing piecewise linear in ``ln d`` (default, the semi-log grading chart) or in
        ``d``.
    """
    return GradingCurve(sizes, passing, interpolation)


def _checked_curve(sizes, passing, interpolation):
    """(sizes, passing) as float arrays, checked (see :func:`from_curve`); the last passing
    value is set to exactly 1."""
    if not isinstance(interpolation, str) or interpolation not in ("log", "linear"):
        raise ValueError(f"interpolation must be 'log' or 'linear', got {interpolation!r}")
    try:
        d = np.array(sizes, dtype=float)
    except (TypeError, ValueError):
        raise TypeError(f"sizes must be an array of diameters [m], got {sizes!r}") from None
    try:
        p = np.array(passing, dtype=float)
    except (TypeError, ValueError):
        raise TypeError(f"passing must be an array of fractions, got {passing!r}") from None
    if d.ndim != 1 or d.size < 2:
        raise ValueError(f"sizes must be a 1-D array of >= 2 diameters, got shape {d.shape}")
    if p.shape != d.shape:
        raise ValueError(f"passing must have the shape of sizes {d.shape}, got {p.shape}")
    if not np.all(np.isfinite(d)) or np.any(d <= 0):
        raise ValueError("sizes must be finite and > 0")
    if np.any(np.diff(d) <= 0):
        raise ValueError("sizes must be strictly increasing")
    if not np.all(np.isfinite(p)) or np.any(np.diff(p) < 0):
        raise ValueError("passing must be finite and non-decreasing")
    if p[0] != 0.0 or not math.isclose(p[-1], 1.0, rel_tol=0, abs_tol=1e-12):
        raise ValueError(
            f"passing must go from 0 to 1 (fractions), got passing[0] = {p[0]}, "
            f"passing[-1] = {p[-1]}"
        )
    p[-1] = 1.0
    return d, p
