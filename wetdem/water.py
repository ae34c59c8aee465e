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

    Every field is checked on construction (ValueError / TypeError naming it; numbers must
    be real numbers, not strings) and the numbers are stored as floats.

    Parameters
    ----------
    law : str
        A capillary law of :func:`wetdem.capillary.laws`.
    suction : float, optional
        Uniform suction ``s = u_a - u_w >= 0`` [Pa], finite, for the suction-controlled laws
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
        ``gamma`` [N/m], > 0 (water at 20 C: 0.0728).
    contact_angle : float
        ``theta`` [rad], in [0, pi/2).
    force, max_distance : float
        ``f0`` [N] (> 0) and ``delta_max`` [m] (>= 0) of the ``constant`` law (seed 002).
    decay_constant : float
        ``c`` of the ``richefeu`` law (> 0, default 0.9).
    resolution : str
        Table resolution of ``young_laplace_table`` (``coarse``, ``default``, ``fine``).
    liquid_density : float
        [kg/m^3], > 0, to convert water content to volume.
    min_bridge_volume : float
        [m^3], >= 0, volume control: no bridge forms from less free liquid.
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
        # the checked values are stored (as floats): Water(suction=1000) holds 1000.0, and a
        # string such as "1e3" is refused rather than kept
        known = capillary.laws()
        if not isinstance(self.law, str) or self.law not in known:
            raise ValueError(f"law: unknown capillary law {self.law!r}; one of {sorted(known)}")
        if not isinstance(self.path, str) or self.path not in _PATHS:
            raise ValueError(f"path must be 'wetting' or 'drying', got {self.path!r}")
        checked = {
            "surface_tension": v.positive(
                "surface_tension", v.real("surface_tension", self.surface_tension)
            ),
            "contact_angle": v.in_range(
                "contact_angle",
                v.real("contact_angle", self.contact_angle),
                0.0,
                math.pi / 2,
                hi_open=True,
            ),
            "liquid_density": v.positive(
                "liquid_density", v.real("liquid_density", self.liquid_density)
            ),
            "min_bridge_volume": v.positive(
                "min_bridge_volume",
                v.real("min_bridge_volume", self.min_bridge_volume),
                allow_zero=True,
            ),
        }
        control = self.control
        if control == "suction":
            if self.water_content is not None:
                raise ValueError(
                    f"water_content: {self.law} is suction-controlled; give suction, not "
                    "water_content"
                )
            if self.suction is None:
                raise ValueError(f"suction: {self.law} needs a suction [Pa]")
            s = v.finite("suction", v.real("suction", self.suction))
            if s < 0:
                raise ValueError(f"suction must be >= 0, got {s}")
            checked["suction"] = s
        elif control == "volume":
            if self.suction is not None:
                raise ValueError(
                    f"suction: {self.law} is volume-controlled; give water_content, not suction"
                )
            if self.water_content is None:
                raise ValueError(f"water_content: {self.law} needs a water content")
            checked["water_content"] = v.positive(
                "water_content", v.real("water_content", self.water_content)
            )
            if self.path == "drying":
                raise ValueError(
                    "path: the drying path needs a suction-controlled law (under volume control "
                    "a bridge only forms where particles touch)"
                )
        else:  # constant
            if self.suction is not None or self.water_content is not None:
                raise ValueError("constant: give force and max_distance, not suction/volume")
            checked["force"] = v.positive(
                "force", float("nan") if self.force is None else v.real("force", self.force)
            )
            checked["max_distance"] = v.positive(
                "max_distance",
                -1.0 if self.max_distance is None else v.real("max_distance", self.max_distance),
                allow_zero=True,
            )
            if self.path == "drying":
                raise ValueError("path: the constant law forms bridges at contacts only")
        v.choice("resolution", self.resolution, tuple(capillary.RESOLUTIONS))
        checked["decay_constant"] = v.positive(
            "decay_constant", v.real("decay_constant", self.decay_constant)
        )
        for k, x in checked.items():
            object.__setattr__(self, k, x)

    @property
    def control(self) -> str:
        """``"suction"``, ``"volume"`` or ``"none"`` (constant force)."""
        return capillary.laws()[self.law]["control"]
