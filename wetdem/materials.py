"""Grain materials: the contact law and its parameters."""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

from . import _validate as v

__all__ = ["Material"]


@dataclass(frozen=True)
class Material:
    """Elastic-frictional sphere material. Build it with :meth:`linear` or :meth:`hertz_mindlin`.

    Every field is checked on construction, by the factories and by the plain constructor
    alike (ValueError / TypeError naming the field; numbers must be real numbers, not
    strings), and stored as a float.

    Attributes
    ----------
    law : {"linear", "hertz_mindlin"}
    young : float
        Young's modulus ``Y`` or ``E`` [Pa], in [1, 1e14].
    friction_angle : float
        Inter-particle friction angle ``phi`` [rad], in [0, pi/2); Coulomb limit
        ``|Ft| <= Fn tan(phi)``.
    density : float
        Grain density [kg/m^3], in [1e-3, 1e6].
    stiffness_ratio : float or None
        ``P = kt / kn`` of the linear law [-], >= 0; required by the linear law, None for
        Hertz-Mindlin.
    poisson : float or None
        Poisson's ratio of the Hertz-Mindlin law [-], in [-0.999, 0.5); required by it, None
        for the linear law.
    restitution : float or None
        Normal coefficient of restitution in (0, 1] for a viscous dashpot; None: no dashpot.
    """

    law: str
    young: float
    friction_angle: float
    density: float
    stiffness_ratio: float | None = None
    poisson: float | None = None
    restitution: float | None = None

    @classmethod
    def linear(
        cls,
        young: float,
        stiffness_ratio: float = 0.5,
        friction_angle: float = math.radians(30.0),
        density: float = 2650.0,
        restitution: float | None = None,
    ) -> Material:
        r"""Linear elastic-plastic law of the seeds (YADE FrictMat / Cundall-Strack).

        .. math::
            k_n = \frac{2 Y R_1 R_2}{R_1 + R_2}, \quad k_t = P k_n, \quad
            |F_t| \le F_n \tan\varphi, \quad F_n \ge 0

        Parameters: ``young`` Y [Pa] (seed 003: 50e6), ``stiffness_ratio`` P [-] (0.5),
        ``friction_angle`` [rad] (30 degrees), ``density`` [kg/m^3], ``restitution`` e in
        (0, 1] for a dashpot ``c = 2 beta sqrt(m* kn)``, ``beta = -ln e / sqrt(ln^2 e + pi^2)``.
        """
        return cls(
            "linear",
            young,
            friction_angle,
            density,
            stiffness_ratio=stiffness_ratio,
            restitution=restitution,
        )

    @classmethod
    def hertz_mindlin(
        cls,
        young: float,
        poisson: float = 0.25,
        friction_angle: float = math.radians(26.6),
        density: float = 2650.0,
        restitution: float | None = None,
    ) -> Material:
        r"""Hertz-Mindlin law with no-slip Mindlin tangential stiffness (seed 004).

        .. math::
            F_n = \tfrac43 E^* \sqrt{R^*}\,\delta^{3/2}, \quad
            k_t = 8 G^* \sqrt{R^* \delta}, \quad |F_t| \le F_n \tan\varphi

        with ``1/E* = 2 (1 - nu^2)/E``, ``1/G* = 2 (2 - nu)/G``, ``G = E / (2 (1 + nu))``,
        ``R* = R1 R2/(R1 + R2)``. ``restitution``: Tsuji-type dashpot
        ``2 sqrt(5/6) beta sqrt(Sn m*)``, ``Sn = 2 E* sqrt(R* delta)``.
        Seed 004 uses E = 70e9 Pa, nu = 0.2-0.25, mu = 0.5, e = 0.2.
        """
        return cls(
            "hertz_mindlin",
            young,
            friction_angle,
            density,
            poisson=poisson,
            restitution=restitution,
        )

    def __post_init__(self):
        # every construction (the factories, the direct constructor, dataclasses.replace,
        # a checkpoint's metadata) goes through here; the fields are stored as floats
        law = v.choice("law", self.law, _LAWS)
        values = {
            "law": law,
            "young": _modulus(self.young),
            "friction_angle": v.in_range(
                "friction_angle",
                v.real("friction_angle", self.friction_angle),
                0.0,
                math.pi / 2,
                hi_open=True,
            ),
            "density": _density(self.density),
            "stiffness_ratio": None,
            "poisson": None,
            "restitution": None if self.restitution is None else _restitution(self.restitution),
        }
        if law == "linear":
            if self.poisson is not None:
                raise ValueError(
                    "poisson: the linear law has no Poisson's ratio (use hertz_mindlin)"
                )
            if self.stiffness_ratio is None:
                raise ValueError("stiffness_ratio: the linear law needs P = kt / kn >= 0")
            values["stiffness_ratio"] = v.positive(
                "stiffness_ratio",
                v.real("stiffness_ratio", self.stiffness_ratio),
                allow_zero=True,
            )
        else:
            if self.stiffness_ratio is not None:
                raise ValueError(
                    "stiffness_ratio: the hertz_mindlin law has no stiffness ratio (its kt "
                    "follows from poisson)"
                )
            if self.poisson is None:
                raise ValueError("poisson: the hertz_mindlin law needs a Poisson's ratio")
            values["poisson"] = v.in_range(
                "poisson", v.real("poisson", self.poisson), -0.999, 0.5, hi_open=True
            )
        for k, x in values.items():
            object.__setattr__(self, k, x)

    @property
    def damping_ratio(self) -> float:
        """Viscous damping ratio beta giving exactly the requested restitution.

        The dashpot force is clamped so the contact never pulls; the contact then ends when
        the normal force vanishes, before the overlap does, and the textbook
        ``beta = -ln e / sqrt(ln^2 e + pi^2)`` would give a larger restitution (0.40 instead of
        0.30). beta is therefore found by inverting the clamped model: in closed form for the
        linear law, by a dimensionless ODE for Hertz (both scale-free: e depends on beta only).
        """
        e = self.restitution
        if e is None or e >= 1.0:
            return 0.0
        return _beta_for_restitution(self.law, e)

    @property
    def effective_modulus(self) -> float:
        """``E*`` [Pa] for two grains of this material (Hertz-Mindlin)."""
        nu = self.poisson or 0.0
        return self.young / (2.0 * (1.0 - nu * nu))

    @property
    def effective_shear_modulus(self) -> float:
        """``G*`` [Pa] for two grains of this material (Hertz-Mindlin)."""
        nu = self.poisson or 0.0
        g = self.young / (2.0 * (1.0 + nu))
        return g / (2.0 * (2.0 - nu))


_LAWS = ("linear", "hertz_mindlin")


def _modulus(value) -> float:
    y = v.positive("young", v.real("young", value))
    if not 1.0 <= y <= 1e14:
        raise ValueError(f"young must be between 1 Pa and 1e14 Pa (granular solids), got {y}")
    return y


def _density(value) -> float:
    rho = v.positive("density", v.real("density", value))
    if not 1e-3 <= rho <= 1e6:
        raise ValueError(f"density must be between 1e-3 and 1e6 kg/m^3, got {rho}")
    return rho


def restitution_of_damping(law: str, beta: float) -> float:
    """Restitution of the clamped spring-dashpot with damping ratio ``beta`` (scale-free)."""
    if beta <= 0:
        return 1.0
    if law == "linear" and beta < 0.99:
        # x = A exp(-z t) sin(wd t) (w0 = 1); the force x + 2 z x' vanishes at wd t = th
        z, wd = beta, math.sqrt(1.0 - beta * beta)
        th = math.pi - math.atan2(2 * z * wd, 1 - 2 * z * z)
        t = th / wd
        return math.exp(-z * t) * (z * math.sin(th) - wd * math.cos(th)) / wd
    from scipy.integrate import solve_ivp

    if law == "linear":  # overdamped: m = k = v0 = 1, unclamped force x + 2 b x'

        def raw(x, u):
            return x + 2.0 * beta * u
    else:  # Hertz + Tsuji dashpot, m = E* sqrt(R*) = v0 = 1
        c = 2.0 * math.sqrt(5.0 / 6.0) * beta * math.sqrt(2.0)

        def raw(x, u):
            x = max(x, 0.0)
            return 4.0 / 3.0 * x**1.5 + c * x**0.25 * u

    def rhs(t, y):
        return [y[1], -max(0.0, raw(y[0], y[1]))]

    # the contact ends when the force vanishes; the spheres then separate freely
    def ends(t, y):
        return raw(y[0], y[1]) if t > 0 else 1.0

    ends.terminal, ends.direction = True, -1
    sol = solve_ivp(rhs, (0, 200.0), [1e-12, 1.0], events=ends, rtol=1e-10, atol=1e-14)
    if len(sol.y_events[0]) == 0:
        return 0.0
    return float(max(0.0, -sol.y_events[0][0][1]))


@functools.lru_cache(maxsize=256)
def _beta_for_restitution(law: str, e: float) -> float:
    from scipy.optimize import brentq

    hi = 5.0
    if restitution_of_damping(law, hi) > e:
        raise ValueError(f"restitution {e} is below what the {law} dashpot can give")
    return brentq(lambda b: restitution_of_damping(law, b) - e, 0.0, hi, xtol=1e-14, rtol=1e-13)


def _restitution(e) -> float:
    e = v.finite("restitution", v.real("restitution", e))
    if not 0.0 < e <= 1.0:
        raise ValueError(f"restitution must be in (0, 1], got {e}")
    return e
