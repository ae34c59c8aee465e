r"""Capillary bridge laws between two spheres (pendular regime).

Every law is a C++ evaluator (``cpp/wetdem/capillary/``) called here through vectorised,
GIL-free loops. Conventions: SI units, angles in radians, ``distance`` is the gap
:math:`D = |x_2 - x_1| - R_1 - R_2` (negative = overlap, evaluated as :math:`D = 0`), suction
:math:`s = u_a - u_w \ge 0`, forces attractive and :math:`\ge 0`. Past the rupture distance a
bridge does not exist: ``force`` and ``volume`` are 0 and ``exists`` is False.

Laws (see :func:`laws` for validity ranges and control modes):

``young_laplace``
    Exact axisymmetric Young-Laplace bridge at imposed suction,

    .. math:: \frac{s}{\gamma} = \frac{y''}{(1+y'^2)^{3/2}} - \frac{1}{y\,(1+y'^2)^{1/2}},
              \qquad F = 2\pi\gamma y_0 + \pi s y_0^2 ,

    contact lines at filling angles :math:`\delta_1, \delta_2` with contact angle
    :math:`\theta`; of the two solutions at a given gap the one of least grand potential
    :math:`\Omega = \gamma A_{lg} - \gamma\cos\theta (A_{sl,1} + A_{sl,2}) + s V`
    (the large-volume one) is returned; rupture = largest gap with a solution. Slow
    (~0.1-2 ms per bridge).
``young_laplace_table``
    The same, interpolated in per-contact-angle tables of the exact solution built on first
    use (``resolution="coarse" | "default" | "fine"``); falls back to the exact solver
    outside the table domain.
``toroidal``
    Circular meridian of radius :math:`r_1` and neck radius :math:`r_2` (Fisher 1926,
    Lian et al. 1993, seed 004): :math:`s = \gamma (1/r_1 - 1/r_2)`,
    :math:`F = 2\pi\gamma r_2 + \pi s r_2^2`, volume of the torus section minus the caps.
``willett``
    Willett et al. 2000 appendix fit,
    :math:`\ln F^* = f_1 - f_2 \exp(f_3 \ln S^+ + f_4 \ln^2 S^+)`,
    :math:`F = 2\pi R\gamma F^*`, :math:`S^+ = (D/2)/\sqrt{V/R}`,
    :math:`R = 2R_1R_2/(R_1+R_2)`, :math:`f_i` polynomials in :math:`\ln(V/R^3)` and
    :math:`\theta`. Rupture: Willett eq. 15,
    :math:`D_{rup} = R (1+\theta/2)(V^{*1/3} + 0.1 V^{*2/3})`.
``willett_simple``
    :math:`F = 2\pi R\gamma\cos\theta / (1 + 2.1 S^+ + 10 S^{+2})`; rupture Willett eq. 15.
``rabinovich``
    Rabinovich et al. 2005,
    :math:`F = 2\pi R\gamma\cos\theta / (1 + D/(2 d_{sp}))
    + 2\pi R\gamma\sin\alpha\sin(\theta+\alpha)`,
    :math:`d_{sp} = (D/2)(-1 + \sqrt{1 + 2V/(\pi R D^2)})`, :math:`\alpha^2 = 2 d_{sp}/R`
    (continuous :math:`D \to 0^+` limit at contact). Rupture: Lian 1993,
    :math:`D_{rup} = (1+\theta/2) V^{1/3}`.
``soulie``
    Soulié et al. 2006, :math:`F = \pi\gamma\sqrt{R_1R_2}\,[c + \exp(a D/R_2 + b)]`,
    :math:`a = -1.1 V^{*-0.53}`, :math:`b = (-0.148\ln V^* - 0.96)\theta^2 - 0.0082\ln V^* + 0.48`,
    :math:`c = 0.0018\ln V^* + 0.078`, :math:`V^* = V/R_2^3`, :math:`R_2` the larger radius.
    Rupture: Lian 1993.
``richefeu``
    Richefeu et al. 2008 (seed 002), :math:`F = 2\pi\gamma\cos\theta\sqrt{R_1R_2}\exp(-D/\lambda)`,
    :math:`\lambda = c\, r^{-1/2} \sqrt{V/R'}`, :math:`r = R_{max}/R_{min}`,
    :math:`R' = 2R_1R_2/(R_1+R_2)`, ``decay_constant`` :math:`c` = 0.9 by default.
    Rupture: Lian 1993.
``constant``
    Seed 002's constant force: :math:`F = f_0` for :math:`D \le \delta_{max}`; needs
    ``force=`` (:math:`f_0` [N]) and ``max_distance=`` (:math:`\delta_{max}` [m]); ``volume``
    is optional and only passed through.

For volume laws the filling angles come from the Derjaguin volume balance
:math:`V = \pi x^2 D + \pi x^4/(2R)`, :math:`\delta_i = \arcsin(x/R_i)`; their
``neck_radius``, ``liquid_gas_area``, ``lg_nn11``, ``lg_nn33`` are NaN.
"""

from __future__ import annotations

import hashlib
import os
import threading
import time
import warnings
from pathlib import Path

import numpy as np

from . import _core
from . import _validate as _v

_cc = _core.capillary

__all__ = [
    "evaluate",
    "laws",
    "get_table",
    "set_cache_dir",
    "choose_law",
    "LawChoice",
    "NoLawWithinTolerance",
    "BENCHMARK_NS",
    "RESOLUTIONS",
    "TABLE_DOMAIN",
]

#: Table grid sizes (n_ln_u, n_ln_r, n_eta) per resolution.
RESOLUTIONS = {"coarse": (25, 8, 12), "default": (49, 14, 20), "fine": (73, 20, 28)}
#: Table domain: u = s (R1+R2)/(2 gamma) in [u_min, u_max], radius ratio <= r_max.
TABLE_DOMAIN = {"u_min": 1e-2, "u_max": 1e4, "r_max": 20.0}
_TABLE_FORMAT = 1  # bump when the table layout or the solver changes

_SUCTION_VALIDITY = {
    "dimensionless_suction": (1e-2, 1e4),  # s (R1 + R2) / (2 gamma)
    "radius_ratio": (1.0, 20.0),
    "contact_angle": (0.0, np.radians(60.0)),
}
_VOLUME_VALIDITY = {
    # V / R^3, R = 2 R1 R2 / (R1 + R2); Willett et al. 2000 (recalled, physics-reference 3.2)
    "dimensionless_volume": (1e-5, 0.1),
    "radius_ratio": (1.0, 4.0),
    "contact_angle": (0.0, np.radians(50.0)),
}

_LAWS = {
    "young_laplace": {
        "control": "suction",
        "rupture": "exact (fold of the constant-suction family)",
        "validity": _SUCTION_VALIDITY,
        "description": "exact Young-Laplace solution, least grand potential branch",
    },
    "young_laplace_table": {
        "control": "suction",
        "rupture": "tabulated exact rupture distance",
        "validity": _SUCTION_VALIDITY,
        "description": "interpolated tables of the exact solution (falls back to the exact "
        "solver outside the table domain)",
    },
    "toroidal": {
        "control": "suction",
        "rupture": "fold of the toroidal family",
        "validity": _SUCTION_VALIDITY,
        "description": "circular meridian (Fisher 1926, Lian 1993, seed 004), gorge force",
    },
    "willett": {
        "control": "volume",
        "rupture": "Willett et al. 2000 eq. 15",
        "validity": _VOLUME_VALIDITY,
        "description": "Willett et al. 2000 full (appendix) fit",
    },
    "willett_simple": {
        "control": "volume",
        "rupture": "Willett et al. 2000 eq. 15",
        "validity": {**_VOLUME_VALIDITY, "dimensionless_volume": (1e-5, 1e-2)},
        "description": "Willett et al. 2000 simple form 1/(1 + 2.1 S+ + 10 S+^2)",
    },
    "rabinovich": {
        "control": "volume",
        "rupture": "Lian et al. 1993 (1 + theta/2) V^(1/3)",
        "validity": {**_VOLUME_VALIDITY, "dimensionless_volume": (1e-5, 1e-2)},
        "description": "Rabinovich et al. 2005 with the contact-line term",
    },
    "soulie": {
        "control": "volume",
        "rupture": "Lian et al. 1993 (1 + theta/2) V^(1/3)",
        "validity": _VOLUME_VALIDITY,
        "description": "Soulie et al. 2006 exponential fit (natural log)",
    },
    "richefeu": {
        "control": "volume",
        "rupture": "Lian et al. 1993 (1 + theta/2) V^(1/3)",
        "validity": {**_VOLUME_VALIDITY, "radius_ratio": (1.0, 10.0)},
        "description": "Richefeu et al. 2008 exponential law, decay_constant c = 0.9",
    },
    "constant": {
        "control": "none",
        "rupture": "max_distance",
        "validity": {},
        "description": "constant force f0 for D <= max_distance (seed 002); volume optional",
    },
}

_WARNED: set[str] = set()
_TABLES: dict = {}
_TABLE_BUILD_SECONDS: dict = {}
_LOCK = threading.Lock()
_CACHE_DIR: Path | None = (
    Path(os.environ["WETDEM_CACHE_DIR"]) if os.environ.get("WETDEM_CACHE_DIR") else None
)


def laws() -> dict:
    """The available laws.

    Returns
    -------
    dict
        ``{name: {"control": "suction" | "volume" | "none", "rupture": str,
        "validity": {quantity: (low, high)}, "description": str}}``. Validity quantities:
        ``dimensionless_suction`` = s (R1+R2)/(2 gamma), ``dimensionless_volume`` = V/R^3 with
        R = 2 R1 R2/(R1+R2), ``radius_ratio`` = R_max/R_min, ``contact_angle`` [rad].
        Outside its range a law warns once (``UserWarning``) and still evaluates.
    """
    return {k: {**v, "validity": dict(v["validity"])} for k, v in _LAWS.items()}


def set_cache_dir(path: str | os.PathLike | None) -> None:
    """Enable (path) or disable (None) the on-disk cache of the interpolation tables.

    Files are named by a hash of the wetdem version, table format, grid and contact angle.
    The environment variable ``WETDEM_CACHE_DIR`` sets it at import. ``path``: a str, an
    ``os.PathLike`` or None.
    """
    global _CACHE_DIR
    _CACHE_DIR = None if path is None else _v.path("path", path)


def _table_key(theta: float, resolution: str) -> str:
    spec = (
        _core.__version__,
        _TABLE_FORMAT,
        RESOLUTIONS[resolution],
        tuple(sorted(TABLE_DOMAIN.items())),
        float(theta).hex(),
    )
    return hashlib.sha256(repr(spec).encode()).hexdigest()[:20]


def get_table(contact_angle: float = 0.0, resolution: str = "default"):
    """The exact-solution table for one contact angle [rad], built on first use and cached.

    ``contact_angle`` is a real number in [0, pi/2) (the range of the exact solver, as in
    :func:`evaluate`); ``resolution`` one of :data:`RESOLUTIONS`. A table in which any node
    of the exact solution failed is refused (ValueError) rather than returned with NaN
    nodes; a cached file holding such nodes is rebuilt.

    Building takes ~0.1-2 s (2 cores; see benchmarks/CAPILLARY_RESULTS.md). Returns the
    compiled ``YLTable`` (read-only).
    """
    if not isinstance(resolution, str) or resolution not in RESOLUTIONS:
        raise ValueError(f"resolution must be one of {sorted(RESOLUTIONS)}, got {resolution!r}")
    theta = _v.in_range(
        "contact_angle", _v.real("contact_angle", contact_angle), 0.0, np.pi / 2, hi_open=True
    )
    key = (resolution, theta)
    with _LOCK:
        tab = _TABLES.get(key)
        if tab is not None:
            return tab
        nu, nr, ne = RESOLUTIONS[resolution]
        dom = (TABLE_DOMAIN["u_min"], TABLE_DOMAIN["u_max"], TABLE_DOMAIN["r_max"])
        path = None
        if _CACHE_DIR is not None:
            path = _CACHE_DIR / f"yl_table_{_table_key(theta, resolution)}.npz"
            if path.exists():
                try:
                    with np.load(path) as z:
                        tab = _cc.YLTable(theta, nu, nr, ne, *dom, z["values"], z["log_rupture"])
                    if tab.failures:  # NaN nodes in the file: as corrupt, rebuild
                        tab = None
                except Exception:  # corrupt or stale file: rebuild
                    tab = None
        if tab is None:
            t0 = time.perf_counter()
            tab = _cc.YLTable(theta, nu, nr, ne, *dom)
            _TABLE_BUILD_SECONDS[key] = time.perf_counter() - t0
            if tab.failures:
                raise ValueError(
                    f"contact_angle: the young_laplace_table for contact_angle = {theta} rad "
                    f"({resolution}) has {tab.failures} failed nodes of the exact solution; "
                    "it is not used (use the exact law 'young_laplace')"
                )
            if path is not None:
                path.parent.mkdir(parents=True, exist_ok=True)
                tmp = path.with_suffix(f".{os.getpid()}.tmp.npz")
                np.savez(tmp, values=tab.values, log_rupture=tab.log_rupture)
                os.replace(tmp, path)
        _TABLES[key] = tab
        return tab


def _scalar(name: str, x) -> float:
    """A real scalar parameter (a ValueError naming it for anything else, as _as_float)."""
    try:
        return _v.real(name, x)
    except TypeError as exc:
        raise ValueError(f"{name} must be a real number, got {x!r}") from exc


def _as_float(name: str, x) -> np.ndarray:
    if isinstance(x, (str, bytes)):
        raise ValueError(f"{name} must be a real number or array, got {x!r}")
    try:
        a = np.asarray(x, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name} must be a real number or array") from exc
    if np.asarray(x).dtype.kind in "bcSUO" and a.size:
        raise ValueError(f"{name} must be a real number or array, got {x!r}")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{name} must be finite (got NaN or inf)")
    return a


def _warn_once(law: str, msg: str) -> None:
    if law not in _WARNED:
        _WARNED.add(law)
        warnings.warn(f"capillary law {law!r}: {msg}", UserWarning, stacklevel=4)


def _check_validity(law, r1, r2, control, gamma, theta) -> None:
    val = _LAWS[law]["validity"]
    if not val:
        return
    # extreme (finite) inputs may overflow or underflow here: inf then lands "outside"
    with np.errstate(all="ignore"):
        ratio = np.maximum(r1, r2) / np.minimum(r1, r2)
        checks = {"radius_ratio": ratio, "contact_angle": theta}
        if "dimensionless_suction" in val:
            checks["dimensionless_suction"] = control * 0.5 * (r1 + r2) / gamma
        if "dimensionless_volume" in val:
            reff = 2 * r1 * r2 / (r1 + r2)
            checks["dimensionless_volume"] = control / reff**3
    bad = []
    for q, x in checks.items():
        lo, hi = val[q]
        if np.any(x < lo * (1 - 1e-12)) or np.any(x > hi * (1 + 1e-12)):
            bad.append(f"{q} outside [{lo:.3g}, {hi:.3g}]")
    if bad:
        extra = (
            " (exact solver used there)"
            if law == "young_laplace_table"
            else " (results may be inaccurate)"
        )
        _warn_once(law, "evaluated outside its validity range: " + "; ".join(bad) + extra)


def evaluate(
    law: str,
    r1,
    r2,
    distance,
    *,
    suction=None,
    volume=None,
    surface_tension=0.0728,
    contact_angle=0.0,
    force=None,
    max_distance=None,
    resolution=None,
    decay_constant=None,
) -> dict:
    r"""Evaluate a capillary bridge law, vectorised.

    Parameters
    ----------
    law : str
        One of :func:`laws` (``"young_laplace"``, ``"young_laplace_table"``, ``"toroidal"``,
        ``"willett"``, ``"willett_simple"``, ``"rabinovich"``, ``"soulie"``, ``"richefeu"``,
        ``"constant"``).
    r1, r2 : array_like [m]
        Sphere radii (> 0).
    distance : array_like [m]
        Gap :math:`D` between the sphere surfaces (negative = overlap, treated as 0).
    suction : array_like [Pa], keyword
        Suction :math:`s \ge 0`, required by suction laws, forbidden for volume laws.
    volume : array_like [m^3], keyword
        Liquid volume (> 0), required by volume laws, forbidden for suction laws, optional
        (>= 0, passed through) for ``"constant"``.
    surface_tension : array_like [N/m], default 0.0728 (water, 20 °C)
    contact_angle : array_like [rad], default 0, in [0, pi/2)
    force : float [N], keyword
        :math:`f_0` of the ``"constant"`` law (required there only).
    max_distance : float [m], keyword
        :math:`\delta_{max}` of the ``"constant"`` law (required there only).
    resolution : {"coarse", "default", "fine"}
        Table resolution of ``"young_laplace_table"`` (only there).
    decay_constant : float
        :math:`c` of the ``"richefeu"`` law (default 0.9; only there).

    All arrays broadcast together; every output has the broadcast shape.

    Returns
    -------
    dict of numpy.ndarray
        ``force`` [N] (attractive, >= 0), ``volume`` [m^3], ``filling_angle1``,
        ``filling_angle2`` [rad], ``neck_radius`` [m], ``wetted_area1``, ``wetted_area2``
        [m^2], ``liquid_gas_area`` [m^2], ``lg_nn11``, ``lg_nn33`` [m^2] (liquid-gas
        :math:`\int n_1 n_1 dS`, :math:`\int n_3 n_3 dS`, axis 3 along the centre line),
        ``rupture_distance`` [m], ``exists`` (bool). Past rupture force = volume = 0.

    Raises
    ------
    ValueError
        Unknown law, non-positive radii, NaN/inf inputs, negative suction, contact angle
        outside [0, pi/2), wrong or missing control, missing/extra law parameters.
    """
    if not isinstance(law, str) or law not in _LAWS:
        raise ValueError(f"law must be one of {sorted(_LAWS)}, got {law!r}")
    info = _LAWS[law]
    r1a, r2a = _as_float("r1", r1), _as_float("r2", r2)
    if np.any(r1a <= 0):
        raise ValueError("r1 must be > 0")
    if np.any(r2a <= 0):
        raise ValueError("r2 must be > 0")
    dist = _as_float("distance", distance)
    gamma = _as_float("surface_tension", surface_tension)
    if np.any(gamma <= 0):
        raise ValueError("surface_tension must be > 0")
    theta = _as_float("contact_angle", contact_angle)
    if np.any(theta < 0) or np.any(theta >= np.pi / 2):
        raise ValueError("contact_angle must be in [0, pi/2) radians")
    if law != "constant" and (force is not None or max_distance is not None):
        raise ValueError("force / max_distance are parameters of the 'constant' law only")
    if law != "young_laplace_table" and resolution is not None:
        raise ValueError("resolution is a parameter of 'young_laplace_table' only")
    if law != "richefeu" and decay_constant is not None:
        raise ValueError("decay_constant is a parameter of 'richefeu' only")

    mode = info["control"]
    if mode == "suction":
        if volume is not None:
            raise ValueError(f"volume cannot be given to the suction-controlled law {law!r}")
        if suction is None:
            raise ValueError(f"suction is required by the suction-controlled law {law!r}")
        control = _as_float("suction", suction)
        if np.any(control < 0):
            raise ValueError("suction must be >= 0 (s = u_a - u_w)")
    else:
        if suction is not None:
            raise ValueError(f"suction cannot be given to the volume-controlled law {law!r}")
        if volume is None and mode == "volume":
            raise ValueError(f"volume is required by the volume-controlled law {law!r}")
        control = _as_float("volume", 0.0 if volume is None else volume)
        if mode == "volume" and np.any(control <= 0):
            raise ValueError("volume must be > 0")
        if np.any(control < 0):
            raise ValueError("volume must be >= 0")

    shape = np.broadcast_shapes(
        r1a.shape, r2a.shape, dist.shape, control.shape, gamma.shape, theta.shape
    )
    flat = [
        np.ascontiguousarray(np.broadcast_to(x, shape), dtype=np.float64).ravel()
        for x in (r1a, r2a, dist, control, gamma, theta)
    ]
    a, b, d, c, g, t = flat
    _check_validity(law, a, b, c, g, t)

    if law == "young_laplace":
        out = _cc.young_laplace(a, b, d, c, g, t)
    elif law == "young_laplace_table":
        res = "default" if resolution is None else resolution
        if not isinstance(res, str) or res not in RESOLUTIONS:
            raise ValueError(f"resolution must be one of {sorted(RESOLUTIONS)}, got {res!r}")
        uniq = np.unique(t)
        if uniq.size == 1:
            out = get_table(float(uniq[0]), res).evaluate(a, b, d, c, g)
        else:
            out = None
            for th in uniq:
                m = t == th
                part = get_table(float(th), res).evaluate(a[m], b[m], d[m], c[m], g[m])
                if out is None:
                    out = {k: np.empty(a.size, dtype=v.dtype) for k, v in part.items()}
                for k, v in part.items():
                    out[k][m] = v
    elif law == "richefeu":
        cst = 0.9 if decay_constant is None else _scalar("decay_constant", decay_constant)
        if not np.isfinite(cst) or cst <= 0:
            raise ValueError("decay_constant must be a finite number > 0")
        out = _cc.richefeu(a, b, d, c, g, t, cst)
    elif law == "constant":
        if force is None or max_distance is None:
            raise ValueError("the 'constant' law needs force= [N] and max_distance= [m]")
        f0, dmax = _scalar("force", force), _scalar("max_distance", max_distance)
        if not np.isfinite(f0) or f0 < 0:
            raise ValueError("force must be finite and >= 0")
        if not np.isfinite(dmax) or dmax < 0:
            raise ValueError("max_distance must be finite and >= 0")
        out = _cc.constant(a, b, d, c, f0, dmax)
    else:
        out = getattr(_cc, law)(a, b, d, c, g, t)
    # safety net: extreme inputs (e.g. a radius of 1e300 m, whose V/R^3 underflows) must not
    # come back as NaN force or volume
    bad = ~(np.isfinite(out["force"]) & np.isfinite(out["volume"]))
    if np.any(bad):
        i = int(np.flatnonzero(bad)[0])
        raise ValueError(
            f"{law}: inputs beyond what the law can evaluate (non-finite result) at index {i}: "
            f"r1={a[i]!r}, r2={b[i]!r}, distance={d[i]!r}, control={c[i]!r}, "
            f"contact_angle={t[i]!r}"
        )
    return {k: np.asarray(v).reshape(shape) for k, v in out.items()}


# ====================================================================== choosing a law
#: Cost [ns per bridge] of each candidate law: the evaluator's C++ ``eval()`` alone in a loop,
#: one thread (what a scene's interaction loop pays per bridge and step), measured by
#: benchmarks/bench_capillary.py at commit 7d96569 and recorded in
#: benchmarks/CAPILLARY_RESULTS.md ("C++ eval ns" column). Keys: (law, table resolution).
BENCHMARK_NS = {
    ("young_laplace", None): 407_097.0,
    ("young_laplace_table", "coarse"): 165.0,
    ("young_laplace_table", "default"): 167.0,
    ("young_laplace_table", "fine"): 177.0,
    ("toroidal", None): 19_438.0,
    ("willett", None): 123.0,
    ("willett_simple", None): 33.0,
    ("rabinovich", None): 63.0,
    ("soulie", None): 52.0,
    ("richefeu", None): 36.0,
}

_SUCTION_CANDIDATES = (
    ("young_laplace_table", "coarse"),
    ("young_laplace_table", "default"),
    ("young_laplace_table", "fine"),
    ("toroidal", None),
    ("young_laplace", None),
)
_VOLUME_CANDIDATES = (
    ("willett_simple", None),
    ("richefeu", None),
    ("soulie", None),
    ("rabinovich", None),
    ("willett", None),
)
_CHOICE_CACHE: dict = {}


class NoLawWithinTolerance(ValueError):
    """No candidate law meets the tolerance; ``evidence`` is the :class:`LawChoice` (with
    ``law`` None) holding every candidate's measured errors."""

    def __init__(self, message, evidence):
        super().__init__(message)
        self.evidence = evidence


def _label(law, resolution):
    return law if resolution is None else f"{law}[{resolution}]"


class LawChoice:
    """What :func:`choose_law` returns: the chosen law and the evidence.

    Attributes
    ----------
    law : str or None
        The cheapest law meeting the tolerance (None inside :class:`NoLawWithinTolerance`).
    options : dict
        Extra :class:`wetdem.Water` / :func:`evaluate` keywords (``{"resolution": ...}`` for
        the tables), empty otherwise.
    max_error, cost_ns : float
        The chosen law's measured maximum relative error and its cost per bridge [ns].
    candidates : list of dict
        Every candidate, cheapest first: ``name``, ``law``, ``options``, ``max_error``,
        ``median_error``, ``p95_error``, ``lost`` (fraction of samples where the exact bridge
        exists and the law has none: error 1 there), ``ns``, ``passes``, ``note``.
    samples : dict of numpy.ndarray
        The sample points (``r1``, ``r2``, ``gap``, ``suction``, ``contact_angle``,
        ``volume``) and the exact ``force`` at them.
    tolerance, control, quantity, speed_source, n_dropped
        The request; where the costs come from; volume control only: the drawn points with no
        exact bridge of non-negative suction at that volume and gap (not used).
    """

    def __init__(self, **kw):
        self.__dict__.update(kw)

    def water(self, **kwargs):
        """A :class:`wetdem.Water` with the chosen law (``kwargs``: suction or
        water_content, path, contact_angle...)."""
        from .water import Water

        return Water(self.law, **{**self.options, **kwargs})

    def table(self) -> str:
        """The evidence as a Markdown table."""
        rows = [
            "| law | ns/bridge | max error | p95 | median | lost | within tolerance |",
            "|---|---|---|---|---|---|---|",
        ]
        for c in self.candidates:
            rows.append(
                f"| {c['name']} | {c['ns']:.4g} | {c['max_error']:.2e} | {c['p95_error']:.2e} "
                f"| {c['median_error']:.2e} | {c['lost']:.3f} | {'yes' if c['passes'] else 'no'} "
                f"{c['note']} |"
            )
        return "\n".join(rows)

    def __repr__(self) -> str:
        return (
            f"<LawChoice {_label(self.law, self.options.get('resolution'))}: max error "
            f"{self.max_error:.2e} <= {self.tolerance:.2e}, {self.cost_ns:.4g} ns/bridge, "
            f"{len(self.samples['gap'])} samples>"
        )


def _range(name, x, lo_min=None, hi_max=None, positive=False):
    try:
        if isinstance(x, (str, bytes)) or len(x) != 2:
            raise ValueError
        lo, hi = (_v.real(name, x[0]), _v.real(name, x[1]))
    except (TypeError, IndexError, ValueError) as exc:
        raise ValueError(f"{name} must be a (low, high) pair of numbers, got {x!r}") from exc
    if not (np.isfinite(lo) and np.isfinite(hi)) or lo > hi:
        raise ValueError(f"{name} must be finite with low <= high, got {(lo, hi)}")
    if lo_min is not None and lo < lo_min:
        raise ValueError(f"{name} low end must be >= {lo_min}, got {lo}")
    if hi_max is not None and hi > hi_max:
        raise ValueError(f"{name} high end must be <= {hi_max}, got {hi}")
    if positive and lo <= 0:
        raise ValueError(f"{name} must be > 0, got {(lo, hi)}")
    return lo, hi


def _unit_points(n, rng, theta):
    """Corners of the unit 4-cube at every angle, then random points: (u (m, 4), angles)."""
    corner = np.array(np.meshgrid(*[[0.0, 1.0]] * 4, indexing="ij")).reshape(4, -1).T
    u = np.vstack([np.tile(corner, (len(theta), 1)), rng.uniform(0.0, 1.0, (n, 4))])
    t = np.concatenate([np.repeat(theta, len(corner)), rng.choice(theta, n)])
    return u, t


def _scale(u, lo, hi, log):
    if log and lo > 0:
        return np.exp(np.log(lo) + u * (np.log(hi) - np.log(lo)))
    return lo + u * (hi - lo)


def _suction_samples(n, rng, radius, ratio, theta, gap, suction, gamma):
    u, t = _unit_points(n, rng, theta)
    r1 = _scale(u[:, 0], *radius, True)
    r2 = r1 * _scale(u[:, 1], *ratio, True)
    s = _scale(u[:, 2], *suction, True)
    rup = evaluate("young_laplace", r1, r2, 0.0, suction=s, surface_tension=gamma, contact_angle=t)[
        "rupture_distance"
    ]
    d = _scale(u[:, 3], *gap, False) * rup * (1.0 - 1e-9)
    return {"r1": r1, "r2": r2, "gap": d, "suction": s, "contact_angle": t}, 0


def _volume_samples(n, rng, radius, ratio, theta, gap, volume, gamma):
    # Target volume and gap (a fraction of Lian's rupture distance (1 + theta/2) V^(1/3), the
    # one the volume laws use). The suction of the exact bridge with that volume at that gap
    # is found by bisection in ln s on the default table (at a fixed gap the volume falls as
    # the suction rises), then the exact solver gives the reference there. Points needing a
    # suction below the table domain (u < 1e-2: flat or convex menisci, near constant-volume
    # rupture) or whose exact volume misses the range by > 0.1 % are dropped and counted.
    u, t = _unit_points(n, rng, theta)
    r1 = _scale(u[:, 0], *radius, True)
    r2 = r1 * _scale(u[:, 1], *ratio, True)
    vt = _scale(u[:, 2], *volume, True)
    d = _scale(u[:, 3], *gap, False) * (1.0 + t / 2.0) * np.cbrt(vt)
    half = 0.5 * (r1 + r2) / gamma
    lo = np.log(TABLE_DOMAIN["u_min"] / half)
    hi = np.log(TABLE_DOMAIN["u_max"] / half)

    def wet_enough(ln_s):
        ev = evaluate(
            "young_laplace_table",
            r1,
            r2,
            d,
            suction=np.exp(ln_s),
            surface_tension=gamma,
            contact_angle=t,
        )
        return ev["exists"] & (ev["volume"] >= vt)

    ok = wet_enough(lo)
    for _ in range(48):
        mid = 0.5 * (lo + hi)
        w = wet_enough(mid)
        lo, hi = np.where(w, mid, lo), np.where(w, hi, mid)
    s = np.exp(lo)
    ex = evaluate("young_laplace", r1, r2, d, suction=s, surface_tension=gamma, contact_angle=t)
    v = ex["volume"]
    keep = ok & ex["exists"] & (v >= volume[0] * (1 - 1e-3)) & (v <= volume[1] * (1 + 1e-3))
    out = {"r1": r1, "r2": r2, "gap": d, "suction": s, "contact_angle": t}
    return {k: x[keep] for k, x in out.items()}, int(np.count_nonzero(~keep))


def _timed(law, res, smp, gamma, ref, control):
    n = 20 if law == "young_laplace" else 20_000
    k = np.arange(n) % len(smp["gap"])
    kw = {"resolution": res} if res is not None else {}
    ctl = {"suction": smp["suction"][k]} if control == "suction" else {"volume": ref[k]}
    args = (smp["r1"][k], smp["r2"][k], smp["gap"][k])
    best = np.inf
    for _ in range(3):
        t0 = time.perf_counter()
        evaluate(
            law, *args, surface_tension=gamma, contact_angle=smp["contact_angle"][k], **ctl, **kw
        )
        best = min(best, time.perf_counter() - t0)
    return 1e9 * best / n


def _measure(ctl, rad, ratio, th, control, quantities, gp, gamma, n, seed, speed):
    """Errors and costs of every candidate over one sample (memoised: independent of the
    tolerance)."""
    key = (ctl, rad, ratio, th, control, quantities, gp, gamma, n, seed, speed)
    if key in _CHOICE_CACHE:
        return _CHOICE_CACHE[key]
    rng = np.random.default_rng(seed)
    theta = np.unique([th[0], 0.5 * (th[0] + th[1]), th[1]])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)  # measuring outside validity is the point
        if control == "suction":
            smp, dropped = _suction_samples(n, rng, rad, ratio, theta, gp, ctl, gamma)
            cands = _SUCTION_CANDIDATES
        else:
            smp, dropped = _volume_samples(n, rng, rad, ratio, theta, gp, ctl, gamma)
            cands = _VOLUME_CANDIDATES
        if len(smp["gap"]) == 0:
            raise ValueError("no exact bridge exists over these ranges")
        common = dict(surface_tension=gamma, contact_angle=smp["contact_angle"])
        geo = (smp["r1"], smp["r2"], smp["gap"])
        ex = evaluate("young_laplace", *geo, suction=smp["suction"], **common)
        use = ex["exists"]
        smp = {k: v[use] for k, v in smp.items()}
        ex = {k: v[use] for k, v in ex.items()}
        geo = (smp["r1"], smp["r2"], smp["gap"])
        common["contact_angle"] = smp["contact_angle"]
        smp["volume"], smp["force"] = ex["volume"], ex["force"]
        u = smp["suction"] * 0.5 * (smp["r1"] + smp["r2"]) / gamma
        r_hi = np.maximum(smp["r1"], smp["r2"]) / np.minimum(smp["r1"], smp["r2"])
        outside = bool(
            np.any(u < TABLE_DOMAIN["u_min"])
            or np.any(u > TABLE_DOMAIN["u_max"])
            or np.any(r_hi > TABLE_DOMAIN["r_max"])
        )
        rows = []
        for law, res in cands:
            kw = {"resolution": res} if res is not None else {}
            if control == "suction":
                ev = (
                    ex
                    if law == "young_laplace"
                    else evaluate(law, *geo, suction=smp["suction"], **common, **kw)
                )
            else:
                ev = evaluate(law, *geo, volume=ex["volume"], **common)
            lost = ex["exists"] & ~ev["exists"]
            err = np.zeros(len(smp["gap"]))
            for q in quantities:
                e = np.abs(ev[q] / ex[q] - 1.0)
                err = np.maximum(err, np.where(lost, 1.0, e))
            note = ""
            if speed == "benchmark":
                ns = BENCHMARK_NS[(law, res)]
            else:
                ns = _timed(law, res, smp, gamma, ex["volume"], control)
            if law == "young_laplace_table" and outside:
                ns = max(ns, BENCHMARK_NS[("young_laplace", None)])
                note = "(outside the table domain: exact solver fallback)"
            rows.append(
                {
                    "name": _label(law, res),
                    "law": law,
                    "options": kw,
                    "max_error": float(err.max()),
                    "median_error": float(np.median(err)),
                    "p95_error": float(np.quantile(err, 0.95)),
                    "lost": float(np.mean(lost)),
                    "ns": float(ns),
                    "note": note,
                }
            )
    rows.sort(key=lambda c: (c["ns"], c["max_error"]))
    for a in smp.values():
        a.setflags(write=False)
    _CHOICE_CACHE[key] = (rows, smp, dropped)
    return rows, smp, dropped


def choose_law(
    tolerance: float,
    *,
    suction=None,
    volume=None,
    radius=1e-4,
    radius_ratio=(1.0, 1.0),
    contact_angle=(0.0, 0.0),
    control: str = "suction",
    quantity="force",
    gap=(0.0, 0.99),
    surface_tension: float = 0.0728,
    n_samples: int = 300,
    seed: int = 0,
    speed: str = "benchmark",
) -> LawChoice:
    r"""The cheapest capillary law whose measured error stays within ``tolerance``.

    Every candidate law of the control mode is evaluated at the same sample of bridges drawn
    over the scene's ranges and compared with the exact Young-Laplace solution
    (:func:`evaluate` ``("young_laplace", ...)``) there, at call time (the measurements are
    memoised within the process per ranges and sample, so a sweep of tolerances measures
    once). The error of a sample is the relative error
    :math:`|X_{law}/X_{exact} - 1|` of the quantity (1 where the exact bridge exists and the
    law has already ruptured); a law passes when the maximum over the sample is
    :math:`\le` ``tolerance``. Of the passing laws the cheapest is returned.

    Parameters
    ----------
    tolerance : float
        Largest acceptable relative error (finite, > 0).
    suction : (low, high) [Pa]
        Suction range of the scene; suction control only (log-uniform sampling).
    volume : (low, high) [m^3]
        Bridge volume range; volume control only (log-uniform). The exact reference bridge at
        a volume and gap is found at the suction giving that volume (bisection on the
        default table, then the exact solver there); points that would need a suction below
        ``TABLE_DOMAIN["u_min"]`` (nearly flat or convex menisci, near constant-volume
        rupture) are dropped and counted (``n_dropped``).
    radius : float or (low, high) [m]
        Radius of the smaller sphere of a pair (log-uniform over the range).
    radius_ratio : (1, r_max)
        Larger over smaller radius (log-uniform).
    contact_angle : (low, high) [rad]
        Sampled at low, middle and high only (one table per angle).
    control : {"suction", "volume"}
        Suction control: candidates ``young_laplace_table`` (coarse, default, fine),
        ``toroidal`` and ``young_laplace`` (exact, always passes). Volume control: the closed
        forms ``willett_simple``, ``richefeu`` (c = 0.9), ``soulie``, ``rabinovich``,
        ``willett``, each evaluated at the exact bridge's volume.
    quantity : "force", "volume" or a tuple of them
        What is compared (the error is the largest over them); ``"volume"`` needs suction
        control (volume laws take the volume as given).
    gap : (low, high)
        Gap range as fractions of the rupture distance: the exact one at the sample's suction
        (suction control), Lian's :math:`(1+\theta/2)V^{1/3}` (volume control). The default
        stops 1 % short of rupture: there every approximation's relative error tends to 1 (a
        rupture distance off by 1e-5 already loses the bridge). Spurious bridges a law may
        predict beyond the exact rupture are not tested.
    surface_tension : float [N/m]
    n_samples : int
        Sample size, a whole number >= 1 (corners of the range box included; 300 takes ~1 s:
        two exact solves per point).
    seed : int
        Random seed of the sample, a whole number >= 0.
    speed : {"benchmark", "measure"}
        Cost per bridge: ``"benchmark"`` uses :data:`BENCHMARK_NS` (C++ ``eval()`` alone,
        one thread, benchmarks/CAPILLARY_RESULTS.md); ``"measure"`` times :func:`evaluate`
        now on 20 000 sample bridges (20 for the exact law; best of 3; includes ~60 ns of
        Python validation and output allocation per bridge). Tables outside
        :data:`TABLE_DOMAIN` fall back to the exact solver and are costed as it.

    Returns
    -------
    LawChoice

    Raises
    ------
    NoLawWithinTolerance
        No candidate passes (volume control); its ``evidence`` holds the measurements.
    ValueError
        Bad arguments.
    """
    tol = _scalar("tolerance", tolerance)
    if not np.isfinite(tol) or tol <= 0:
        raise ValueError(f"tolerance must be a finite number > 0, got {tolerance!r}")
    if not isinstance(control, str) or control not in ("suction", "volume"):
        raise ValueError(f"control must be 'suction' or 'volume', got {control!r}")
    try:
        quantities = (quantity,) if isinstance(quantity, str) else tuple(quantity)
    except TypeError:
        quantities = ()
    if not quantities or any(
        not isinstance(q, str) or q not in ("force", "volume") for q in quantities
    ):
        raise ValueError(f"quantity must be 'force', 'volume' or a tuple of them, got {quantity!r}")
    if control == "volume" and "volume" in quantities:
        raise ValueError("quantity 'volume': volume-controlled laws take the volume as given")
    if not isinstance(speed, str) or speed not in ("benchmark", "measure"):
        raise ValueError(f"speed must be 'benchmark' or 'measure', got {speed!r}")
    if control == "suction":
        if suction is None or volume is not None:
            raise ValueError("suction control needs suction=(low, high) and no volume")
        ctl = _range("suction", suction, positive=True)
    else:
        if volume is None or suction is not None:
            raise ValueError("volume control needs volume=(low, high) and no suction")
        ctl = _range("volume", volume, positive=True)
    rad = (radius, radius) if np.ndim(radius) == 0 else radius
    rad = _range("radius", rad, positive=True)
    ratio = _range("radius_ratio", radius_ratio, lo_min=1.0)
    th = _range("contact_angle", contact_angle, lo_min=0.0)
    if th[1] >= np.pi / 2:
        raise ValueError("contact_angle must be below pi/2")
    gp = _range("gap", gap, lo_min=0.0, hi_max=1.0)
    gamma = _scalar("surface_tension", surface_tension)
    if not np.isfinite(gamma) or gamma <= 0:
        raise ValueError("surface_tension must be > 0")
    n = _v.whole("n_samples", n_samples, minimum=1)
    seed = _v.whole("seed", seed, minimum=0)  # an int: the sample is memoised by it

    measured, smp, dropped = _measure(
        ctl, rad, ratio, th, control, quantities, gp, gamma, n, seed, speed
    )
    rows = [{**c, "passes": bool(c["max_error"] <= tol)} for c in measured]
    ok = [c for c in rows if c["passes"]]
    best = ok[0] if ok else None
    choice = LawChoice(
        law=best["law"] if best else None,
        options=dict(best["options"]) if best else {},
        max_error=best["max_error"] if best else float("nan"),
        cost_ns=best["ns"] if best else float("nan"),
        tolerance=tol,
        control=control,
        quantity=quantities,
        speed_source=(
            "benchmarks/CAPILLARY_RESULTS.md (C++ eval, 1 thread, commit 7d96569)"
            if speed == "benchmark"
            else "measured now: wetdem.capillary.evaluate, best of 3"
        ),
        candidates=rows,
        samples=smp,
        n_dropped=dropped,
    )
    if best is None:
        lowest = min(rows, key=lambda c: c["max_error"])
        raise NoLawWithinTolerance(
            f"no {control}-controlled law within tolerance {tol:g}: the most accurate, "
            f"{lowest['name']}, has a maximum error of {lowest['max_error']:.3g}",
            choice,
        )
    return choice
