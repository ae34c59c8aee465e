"""The Scene: spheres, a domain, a contact law; advanced by the compiled core."""

from __future__ import annotations

import math

import numpy as np

from . import _core
from . import _validate as v
from .domain import PeriodicCell, WallBox
from .errors import SimulationError
from .materials import Material

__all__ = ["Scene", "estimate_timestep"]

_STRESS_PARTS = {"total": 0, "contact": 1, "capillary": 2}


def estimate_timestep(radii, material: Material, coordination: int = 12) -> float:
    r"""A-priori stable time step [s] for spheres of these radii, before any contact exists.

    Linear law: the Gershgorin bound of the linearised system for a particle with
    ``coordination`` equal-sized neighbours,

    .. math:: \Delta t_c = \min_i \sqrt{\frac{2 m_i}{Z\,k_i}}, \quad
              k_i = Y R_i \max(1, 3.5 P)

    (3.5 kt: tangential stiffness raised by the rotational coupling of a solid sphere). With
    ``coordination=1`` this is the exact two-body limit ``2 / omega``.
    Hertz-Mindlin: the Rayleigh time ``pi R sqrt(rho/G) / (0.1631 nu + 0.8766)``, independent
    of the overlap.
    """
    r = np.asarray(radii, dtype=float)
    rmin = float(r.min())
    m = material.density * 4.0 / 3.0 * math.pi * rmin**3
    if material.law == "linear":
        k = material.young * rmin * max(1.0, 3.5 * (material.stiffness_ratio or 0.0))
        return math.sqrt(2.0 * m / (coordination * k))
    nu = material.poisson
    g = material.young / (2.0 * (1.0 + nu))
    return math.pi * rmin * math.sqrt(material.density / g) / (0.1631 * nu + 0.8766)


class Scene:
    """Spheres in a periodic cell or a wall box, with one contact law.

    Parameters
    ----------
    positions : (N, 3) array [m]
        Sphere centres, inside the domain.
    radii : (N,) array [m]
        Sphere radii, > 0.
    material : Material
        Contact law and grain properties.
    domain : PeriodicCell or WallBox
    velocities, angular_velocities : (N, 3) arrays, optional
        Initial velocities [m/s] and angular velocities [rad/s] (default zero).
    timestep : float, optional
        Time step [s]. Default: 0.8 x :func:`estimate_timestep` with 12 neighbours (linear)
        or 0.2 x the Rayleigh time (Hertz-Mindlin). A value past the stability limit is
        refused; the limit is re-checked against the real contacts at each neighbour rebuild
        (``check_stability``).
    local_damping : float
        Cundall's non-viscous damping coefficient alpha in [0, 1) (YADE default 0.2) for
        quasi-static work; 0 for dynamics.
    gravity : (3,) array [m/s^2], optional
    rotations : bool
        Integrate rotations (default True).
    skin : float, optional
        Verlet skin [m] (default: 0.25 x the median radius).
    interaction_range : float
        Extra range beyond contact at which pairs are kept as candidates [m] (liquid bridges).
    track_energy : bool
        Account boundary work and dissipation for :meth:`energy` (tiny cost).
    check_stability : bool
        Stop a run whose time step exceeds the stability bound of the current contacts.
    """

    def __init__(
        self,
        positions,
        radii,
        material: Material,
        domain,
        *,
        velocities=None,
        angular_velocities=None,
        timestep: float | None = None,
        local_damping: float = 0.0,
        gravity=None,
        rotations: bool = True,
        skin: float | None = None,
        interaction_range: float = 0.0,
        track_energy: bool = False,
        check_stability: bool = True,
    ):
        radii = v.array("radii", radii, (-1,))
        n = radii.shape[0]
        if n == 0:
            raise ValueError("radii: the scene is empty (no particles)")
        if np.any(radii <= 0):
            i = int(np.argmax(radii <= 0))
            raise ValueError(f"radii must be > 0, got radii[{i}] = {radii[i]}")
        positions = v.array("positions", positions, (n, 3))
        if not isinstance(material, Material):
            raise TypeError(f"material must be a wetdem.Material, got {type(material).__name__}")
        self.material = material
        self.domain = domain
        core = _core.Scene()
        core.set_particles(positions, radii, material.density)
        if isinstance(domain, PeriodicCell):
            s = domain.fractional(positions)
            out = np.any((s < 0) | (s >= 1), axis=1)
            if np.any(out):
                i = int(np.argmax(out))
                raise ValueError(
                    f"positions: particle {i} at {positions[i].tolist()} is outside the "
                    "periodic cell (fractional coordinates must be in [0, 1))"
                )
            core.set_periodic(domain.matrix)
        elif isinstance(domain, WallBox):
            out = np.any((positions < domain.lower) | (positions > domain.upper), axis=1)
            if np.any(out):
                i = int(np.argmax(out))
                raise ValueError(
                    f"positions: particle {i} at {positions[i].tolist()} is outside the wall box"
                )
            core.set_walls(domain.lower, domain.upper)
        else:
            raise TypeError("domain must be a wetdem.PeriodicCell or a wetdem.WallBox")
        tan_phi = math.tan(material.friction_angle)
        if material.law == "linear":
            beta = material.damping_ratio
            core.set_linear(material.young, material.stiffness_ratio, tan_phi, beta)
        elif material.law == "hertz_mindlin":
            core.set_hertz_mindlin(
                material.effective_modulus,
                material.effective_shear_modulus,
                tan_phi,
                material.damping_ratio,
            )
        else:
            raise ValueError(f"material.law: unknown contact law {material.law!r}")
        if velocities is not None:
            core.set_state("velocities", v.array("velocities", velocities, (n, 3)))
        if angular_velocities is not None:
            w = v.array("angular_velocities", angular_velocities, (n, 3))
            core.set_state("angular_velocities", w)
        core.local_damping = v.in_range("local_damping", local_damping, 0.0, 1.0, hi_open=True)
        if gravity is not None:
            core.gravity = v.array("gravity", gravity, (3,))
        core.rotations = bool(rotations)
        core.track_energy = bool(track_energy)
        core.check_stability = bool(check_stability)
        core.skin = 0.25 * float(np.median(radii)) if skin is None else v.positive("skin", skin)
        core.range = v.positive("interaction_range", interaction_range, allow_zero=True)
        self._core = core

        limit = estimate_timestep(radii, material, coordination=1)
        if timestep is None:
            if material.law == "linear":
                timestep = 0.8 * estimate_timestep(radii, material, coordination=12)
            else:
                timestep = 0.2 * limit
        timestep = v.positive("timestep", timestep)
        if timestep > limit:
            raise ValueError(
                f"timestep {timestep:.4g} s is past the stability limit {limit:.4g} s "
                "(two-body limit of the stiffest, lightest particle)"
            )
        core.rebuild()
        current = core.critical_timestep()
        if check_stability and timestep > current:
            raise ValueError(
                f"timestep {timestep:.4g} s is past the stability limit {current:.4g} s of the "
                "initial contact network (Gershgorin bound)"
            )
        core.dt = timestep

    # ---------------------------------------------------------------- running
    def run(self, steps: int, *, progress: bool = False, chunk: int = 1000) -> Scene:
        """Advance ``steps`` time steps (GIL released). Raises SimulationError on blow-up."""
        if int(steps) != steps or steps < 0:
            raise ValueError(f"steps must be a whole number >= 0, got {steps!r}")
        steps = int(steps)
        bar = None
        if progress:
            from tqdm.auto import tqdm

            bar = tqdm(total=steps, unit="step")
        done = 0
        try:
            while done < steps:
                k = min(chunk, steps - done) if bar is not None else steps - done
                did = self._core.run(k)
                done += did
                if bar is not None:
                    bar.update(did)
                if self._core.error:
                    raise SimulationError(self._core.error, self._core.error_step)
        finally:
            if bar is not None:
                bar.close()
        return self

    # ---------------------------------------------------------------- state views
    def _view(self, name):
        return self._core.view(name)

    @property
    def n(self) -> int:
        """Number of particles."""
        return int(self._core.n)

    @property
    def positions(self) -> np.ndarray:
        """(N, 3) sphere centres [m], read-only view (periodic: wrapped at rebuilds)."""
        return self._view("positions")

    @property
    def velocities(self) -> np.ndarray:
        """(N, 3) velocities [m/s], read-only view (periodic: fluctuation about ``L x``)."""
        return self._view("velocities")

    @property
    def angular_velocities(self) -> np.ndarray:
        """(N, 3) angular velocities [rad/s], read-only view."""
        return self._view("angular_velocities")

    @property
    def forces(self) -> np.ndarray:
        """(N, 3) resultant forces [N] including local damping, read-only view."""
        return self._view("forces")

    @property
    def torques(self) -> np.ndarray:
        """(N, 3) resultant torques [N m], read-only view."""
        return self._view("torques")

    @property
    def radii(self) -> np.ndarray:
        """(N,) radii [m], read-only view."""
        return self._view("radii")

    @property
    def masses(self) -> np.ndarray:
        """(N,) masses [kg], read-only view."""
        return self._view("masses")

    def set_velocities(self, velocities=None, angular_velocities=None) -> None:
        """Replace velocities (N, 3) [m/s] and/or angular velocities (N, 3) [rad/s]."""
        if velocities is not None:
            self._core.set_state("velocities", v.array("velocities", velocities, (self.n, 3)))
        if angular_velocities is not None:
            w = v.array("angular_velocities", angular_velocities, (self.n, 3))
            self._core.set_state("angular_velocities", w)

    @property
    def time(self) -> float:
        """Simulated time [s]."""
        return float(self._core.time)

    @property
    def step(self) -> int:
        """Steps done."""
        return int(self._core.step_count)

    @property
    def timestep(self) -> float:
        """Time step [s]."""
        return float(self._core.dt)

    @property
    def periodic(self) -> bool:
        return bool(self._core.periodic)

    @property
    def volume(self) -> float:
        """Volume of the cell or wall box [m^3]."""
        return float(self._core.volume())

    @property
    def cell_matrix(self) -> np.ndarray:
        """(3, 3) current cell vectors as columns [m] (periodic scenes)."""
        return np.array(self._core.cell_matrix)

    @property
    def walls(self) -> tuple[np.ndarray, np.ndarray]:
        """Current (lower, upper) wall positions, each (3,) [m] (wall scenes)."""
        return np.array(self._core.walls_lo), np.array(self._core.walls_hi)

    @property
    def wall_forces(self) -> np.ndarray:
        """(6,) normal force on each wall [N], > 0 pushing it outwards: x-, x+, y-, y+, z-, z+."""
        return np.array(self._core.wall_forces)

    # ---------------------------------------------------------------- boundary control
    def set_strain_rate(self, rates) -> None:
        """Impose strain rates (3,) [1/s] along x, y, z, compression positive.

        Periodic: sets the diagonal of the velocity gradient ``L = -diag(rates)``;
        walls: both walls of an axis move symmetrically.
        """
        r = v.array("rates", rates, (3,))
        for k in range(3):
            self._core.set_strain_rate(k, float(r[k]))

    def set_stress_target(
        self, axis: int, stress: float, *, gain: float = 1.0, max_rate: float = 1.0
    ) -> None:
        """Servo-control ``axis`` (0, 1, 2) to a normal stress [Pa], compression positive.

        Strain rate = clip(gain * (stress - measured) / |stress|, -max_rate, max_rate), with
        ``gain`` and ``max_rate`` in [1/s]. Periodic: on the Love stress; walls: on wall forces.
        """
        if axis not in (0, 1, 2):
            raise ValueError(f"axis must be 0, 1 or 2, got {axis!r}")
        s = v.finite("stress", stress)
        scale = abs(s) if s != 0 else 1.0
        self._core.set_stress_target(
            axis, s, v.positive("gain", gain), v.positive("max_rate", max_rate), scale
        )

    def set_velocity_gradient(self, gradient) -> None:
        """Impose the full (3, 3) velocity gradient L [1/s] of a periodic cell (v = L x)."""
        if not self.periodic:
            raise ValueError("set_velocity_gradient: only a periodic cell has a velocity gradient")
        g = v.array("gradient", gradient, (3, 3))
        self._core.set_velocity_gradient(g)
        for k in range(3):
            self._core.set_strain_rate(k, -float(g[k, k]))

    # ---------------------------------------------------------------- measures
    def stress(self, part: str = "total") -> np.ndarray:
        r"""Love-Weber stress (3, 3) [Pa], compression positive.

        .. math:: \sigma = \frac1V \sum_c \mathbf f^c \otimes \mathbf l^c

        with f the force on the second particle of each interaction and l the branch vector
        towards it. ``part``: "total", "contact" or "capillary".
        """
        if part not in _STRESS_PARTS:
            raise ValueError(f"part must be one of {sorted(_STRESS_PARTS)}, got {part!r}")
        return np.array(self._core.love_stress(_STRESS_PARTS[part]))

    def boundary_stress(self) -> np.ndarray:
        """Stress (3, 3) [Pa] from the boundary, compression positive.

        Walls: the mean-stress theorem over the sphere-wall contacts,
        ``-(1/V) sum F_c (x) x_c`` (F_c wall force on the sphere, x_c the contact point);
        periodic cell: tractions of the interactions crossing the cell faces,
        ``(1/V) sum f (x) (h c)``, c the faces crossed. Equal to :meth:`stress` at equilibrium.
        """
        return np.array(self._core.boundary_stress())

    def wall_stress(self) -> np.ndarray:
        """(3,) mean normal wall force over the current face area per axis [Pa] (wall scenes);
        what the wall servo controls."""
        if self.periodic:
            raise ValueError("wall_stress: this scene has no walls")
        return np.array(self._core.wall_stress())

    def interactions(self) -> dict:
        """Sphere-sphere interaction candidates as arrays (copies), one row per pair.

        Keys: ``i``, ``j`` (P,) indices; ``image`` (P, 3) periodic image of j; ``force`` (P, 3)
        total force on j from i [N]; ``normal_force`` (P,) [N]; ``tangential_force`` (P, 3)
        [N]; ``branch`` (P, 3) centre i to centre j [m]; ``normal`` (P, 3); ``gap`` (P,) surface
        gap [m] (overlap = -gap); ``in_contact`` (P,) bool.
        """
        return self._core.interactions()

    def energy(self) -> dict:
        """Energies [J]: kinetic (translational, rotational), elastic (normal, tangential),
        cumulated dissipation (friction, viscous, local_damping) and boundary work; ``balance``
        = stored + dissipated - boundary work (constant when the books close)."""
        e = dict(self._core.energies())
        stored = (
            e["kinetic_translational"]
            + e["kinetic_rotational"]
            + e["elastic_normal"]
            + e["elastic_tangential"]
        )
        e["total_stored"] = stored
        e["balance"] = (
            stored + e["friction"] + e["viscous"] + e["local_damping"] - e["boundary_work"]
        )
        return e

    def critical_timestep(self) -> float:
        """Stability bound [s] of the current contact network (Gershgorin; inf if no contact)."""
        return float(self._core.critical_timestep())

    def unbalanced_force_ratio(self) -> float:
        """Mean resultant force on particles over mean interaction force (YADE's measure)."""
        return float(self._core.unbalanced_force_ratio())

    def coordination_number(self) -> float:
        """Mean number of contacts per particle, 2 C / N."""
        inter = self._core.interactions()
        return 2.0 * float(np.count_nonzero(inter["in_contact"])) / self.n

    def porosity(self) -> float:
        """1 - solid volume / domain volume (spheres' overlaps neglected)."""
        r = self.radii
        return 1.0 - float(np.sum(4.0 / 3.0 * np.pi * r**3)) / self.volume

    def __repr__(self) -> str:
        dom = "periodic" if self.periodic else "walls"
        return (
            f"<wetdem.Scene n={self.n} {dom} law={self.material.law} dt={self.timestep:.3g} s "
            f"step={self.step}>"
        )
