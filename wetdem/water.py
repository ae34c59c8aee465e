"""The liquid of a wet scene: capillary law, control mode and creation rule."""

from __future__ import annotations

import math
from dataclasses import dataclass

from . import _validate as v
from . import capillary

__all__ = ["Water"]

_PATHS = ("wetting", "drying")


@dataclass(frozen=True)
class Water:
    """Pendular liquid bridges between the spheres of a scene.

    Parameters
    ----------
    law : str
        A capillary law of :func:`wetdem.capillary.laws`.
    suction : float, optional
        Uniform suction ``s = u_a - u_w >= 0`` [Pa], for the suction-controlled laws
        (``young_laplace``, ``young_laplace_table``, ``toroidal``): each bridge's volume follows
        the suction and its geometry. Change it during a run with :meth:`Scene.set_suction`.
    water_content : float, optional
        Gravimetric water content ``w = m_w / m_s`` [-], for the volume-controlled laws
        (``willett``, ``willett_simple``, ``rabinovich``, ``soulie``, ``richefeu``): the liquid
        is shared equally among the bridges of the contacts present when the scene is wetted
        (seed 002: 3 %, uniform); with no contact it goes to the particles' free liquid in
        proportion to their surface. Each bridge then keeps its volume. A broken bridge gives
        half its liquid to each of its two particles; a new contact takes half of each
        particle's free liquid into its bridge (none forms below ``min_bridge_volume``).
    path : {"wetting", "drying"}
        Creation rule (seed 003). ``wetting``: a bridge forms only where particles touch;
        ``drying`` (suction-controlled laws only): a bridge exists wherever one can at the
        current suction, distant pairs within the rupture distance included. Either way a
        bridge survives the loss of contact and breaks past its rupture distance.
    surface_tension : float
        ``gamma`` [N/m] (water at 20 C: 0.0728).
    contact_angle : float
        ``theta`` [rad], in [0, pi/2).
    force, max_distance : float
        ``f0`` [N] and ``delta_max`` [m] of the ``constant`` law (seed 002).
    decay_constant : float
        ``c`` of the ``richefeu`` law (default 0.9).
    resolution : str
        Table resolution of ``young_laplace_table`` (``coarse``, ``default``, ``fine``).
    liquid_density : float
        [kg/m^3], to convert water content to volume.
    min_bridge_volume : float
        [m^3], volume control: no bridge forms from less free liquid.
    """

    law: str
    suction: float | None = None
    water_content: float | None = None
    path: str = "wetting"
    surface_tension: float = 0.0728
    contact_angle: float = 0.0
    force: float | None = None
    max_distance: float | None = None
    decay_constant: float = 0.9
    resolution: str = "default"
    liquid_density: float = 1000.0
    min_bridge_volume: float = 0.0

    def __post_init__(self):
        known = capillary.laws()
        if self.law not in known:
            raise ValueError(f"law: unknown capillary law {self.law!r}; one of {sorted(known)}")
        if self.path not in _PATHS:
            raise ValueError(f"path must be 'wetting' or 'drying', got {self.path!r}")
        v.positive("surface_tension", self.surface_tension)
        v.in_range("contact_angle", self.contact_angle, 0.0, math.pi / 2, hi_open=True)
        v.positive("liquid_density", self.liquid_density)
        v.positive("min_bridge_volume", self.min_bridge_volume, allow_zero=True)
        control = self.control
        if control == "suction":
            if self.water_content is not None:
                raise ValueError(
                    f"water_content: {self.law} is suction-controlled; give suction, not "
                    "water_content"
                )
            if self.suction is None:
                raise ValueError(f"suction: {self.law} needs a suction [Pa]")
            s = v.finite("suction", self.suction)
            if s < 0:
                raise ValueError(f"suction must be >= 0, got {s}")
        elif control == "volume":
            if self.suction is not None:
                raise ValueError(
                    f"suction: {self.law} is volume-controlled; give water_content, not suction"
                )
            if self.water_content is None:
                raise ValueError(f"water_content: {self.law} needs a water content")
            v.positive("water_content", self.water_content)
            if self.path == "drying":
                raise ValueError(
                    "path: the drying path needs a suction-controlled law (under volume control "
                    "a bridge only forms where particles touch)"
                )
        else:  # constant
            if self.suction is not None or self.water_content is not None:
                raise ValueError("constant: give force and max_distance, not suction/volume")
            v.positive("force", self.force if self.force is not None else float("nan"))
            v.positive(
                "max_distance",
                self.max_distance if self.max_distance is not None else -1.0,
                allow_zero=True,
            )
            if self.path == "drying":
                raise ValueError("path: the constant law forms bridges at contacts only")
        if self.law == "young_laplace_table" and self.resolution not in capillary.RESOLUTIONS:
            raise ValueError(f"resolution must be one of {sorted(capillary.RESOLUTIONS)}")
        v.positive("decay_constant", self.decay_constant)

    @property
    def control(self) -> str:
        """``"suction"``, ``"volume"`` or ``"none"`` (constant force)."""
        return capillary.laws()[self.law]["control"]
