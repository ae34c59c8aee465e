"""The Scene: spheres, a domain, a contact law; advanced by the compiled core."""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from . import _core
from . import _validate as v
from .domain import PeriodicCell, WallBox
from .errors import SimulationError
from .materials import Material
from .water import Water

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

    With a dashpot (``restitution``), the normal modes are damped and the leapfrog limit of a
    mode of damping ratio z is ``(2 / omega) (sqrt(1 + z^2) - z)``; the bound is the smaller
    of the undamped one above and that of the normal modes, ``omega_n^2 = 2 Z k_n / m``,
    ``z = beta omega_n / omega_pair`` (the dashpot ``2 beta sqrt(m* k_n)`` is proportional to
    the stiffness, so the highest mode is the most damped). With ``coordination=1`` this is
    the exact limit of two spheres in contact, ``(2 / omega)(sqrt(1 + beta^2) - beta)``
    (tests/test_dashpot_stability.py finds it by running either side of it).

    Hertz-Mindlin: the Rayleigh time ``pi R sqrt(rho/G) / (0.1631 nu + 0.8766)``, independent
    of the overlap (a dashpot is accounted for by the check against the contact network,
    :meth:`Scene.critical_timestep`).
    """
    r = np.asarray(radii, dtype=float)
    rmin = float(r.min())
    m = material.density * 4.0 / 3.0 * math.pi * rmin**3
    if material.law == "linear":
        kn = material.young * rmin  # two spheres of radius rmin
        k = kn * max(1.0, 3.5 * (material.stiffness_ratio or 0.0))
        dt = math.sqrt(2.0 * m / (coordination * k))
        beta = material.damping_ratio
        if beta > 0:
            wn = math.sqrt(2.0 * coordination * kn / m)  # normal modes only
            z = beta * math.sqrt(coordination)  # beta wn / sqrt(kn / (m / 2))
            dt = min(dt, 2.0 / (wn * (math.sqrt(1.0 + z * z) + z)))
        return dt
    nu = material.poisson
    g = material.young / (2.0 * (1.0 + nu))
    return math.pi * rmin * math.sqrt(material.density / g) / (0.1631 * nu + 0.8766)


def _checked_timestep(radii, material, coordination):
    try:
        dt = estimate_timestep(radii, material, coordination)
    except (OverflowError, ZeroDivisionError):
        dt = float("nan")
    if not (math.isfinite(dt) and dt > 0):
        raise ValueError("radii: no finite stable time step for these radii and this material")
    return dt


def _apply_material(core, material: Material) -> None:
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
        with np.errstate(over="ignore"):
            mass = (
                material.density * 4.0 / 3.0 * np.pi * radii**3
                if isinstance(material, Material)
                else np.zeros(n)
            )
        if not np.all(np.isfinite(mass)):
            i = int(np.argmax(~np.isfinite(mass)))
            raise ValueError(f"radii[{i}] = {radii[i]} is too large (its mass overflows)")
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
        _apply_material(core, material)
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

        limit = _checked_timestep(radii, material, coordination=1)
        if timestep is None:
            if material.law == "linear":
                timestep = 0.8 * _checked_timestep(radii, material, coordination=12)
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

    def set_material(self, material: Material) -> None:
        """Switch the contact parameters (e.g. the friction used during compaction, seed 004).

        The law family and density must stay those of the scene (masses are kept); the time
        step is re-checked against the new stiffness.
        """
        if not isinstance(material, Material):
            raise TypeError(f"material must be a wetdem.Material, got {type(material).__name__}")
        if material.law != self.material.law or material.density != self.material.density:
            raise ValueError("material: the law and density cannot change in a scene")
        _apply_material(self._core, material)
        self.material = material
        limit = estimate_timestep(self.radii, material, coordination=1)
        if self.timestep > limit:
            raise ValueError(
                f"material: the time step {self.timestep:.4g} s is past the new stability "
                f"limit {limit:.4g} s"
            )

    # ---------------------------------------------------------------- checkpoints
    _CHECKPOINT_FORMAT = 1

    def save(self, path) -> None:
        """Write an exact checkpoint (``.npz``): every field of the state, interaction history
        and bridge state included. :meth:`load` continues it bit-identically (same thread
        count, same wetdem version)."""
        import json

        state = dict(_core.checkpoint_save(self._core))
        meta = {
            "format": self._CHECKPOINT_FORMAT,
            "version": _core.__version__,
            "material": dataclasses.asdict(self.material),
            "water": dataclasses.asdict(self.water) if getattr(self, "water", None) else None,
        }
        if isinstance(self.domain, PeriodicCell):
            meta["domain"] = {"kind": "periodic", "matrix": self.domain.matrix.tolist()}
        else:
            meta["domain"] = {
                "kind": "walls",
                "lower": self.domain.lower.tolist(),
                "upper": self.domain.upper.tolist(),
            }
        state["t_wet"] = np.array(state["t_wet"])
        np.savez(path, meta=np.array(json.dumps(meta)), **state)

    @classmethod
    def load(cls, path) -> Scene:
        """Read a checkpoint written by :meth:`save`."""
        import json

        with np.load(path, allow_pickle=False) as z:
            meta = json.loads(str(z["meta"]))
            state = {k: z[k] for k in z.files if k != "meta"}
        if meta.get("format") != cls._CHECKPOINT_FORMAT:
            raise ValueError(f"path: unsupported checkpoint format {meta.get('format')!r}")
        if meta.get("version") != _core.__version__:
            import warnings

            warnings.warn(
                f"checkpoint written by wetdem {meta.get('version')}, loading with "
                f"{_core.__version__}: continuation may not be bit-identical",
                stacklevel=2,
            )
        self = cls.__new__(cls)
        self.material = Material(**meta["material"])
        dom = meta["domain"]
        if dom["kind"] == "periodic":
            self.domain = PeriodicCell(np.array(dom["matrix"]))
        else:
            self.domain = WallBox(dom["lower"], dom["upper"])
        table = None
        if meta["water"] is not None:
            self.water = Water(**meta["water"])
            if self.water.law == "young_laplace_table":
                from . import capillary

                table = capillary.get_table(self.water.contact_angle, self.water.resolution)
        self._table = table
        state["t_wet"] = int(state["t_wet"])
        core = _core.Scene()
        _core.checkpoint_load(core, state, table)
        self._core = core
        return self

    # ---------------------------------------------------------------- running
    def run(
        self, steps: int, *, progress: bool = False, chunk: int = 10000, keep_last_good=True
    ) -> Scene:
        """Advance ``steps`` time steps (GIL released), in chunks of ``chunk`` steps.

        Raises SimulationError when the run blows up (non-finite state, runaway displacement,
        time step past the stability bound of the contacts, particle leaving the box). With
        ``keep_last_good`` the state at the start of the failing chunk is kept:
        :meth:`restore_last_good` puts it back (then save it, or go on with a smaller time
        step). ``run(0)`` evaluates the forces and bridges of the current state without moving.
        """
        if int(steps) != steps or steps < 0:
            raise ValueError(f"steps must be a whole number >= 0, got {steps!r}")
        if int(chunk) != chunk or chunk < 1:
            raise ValueError(f"chunk must be a whole number >= 1, got {chunk!r}")
        steps = int(steps)
        bar = None
        if progress:
            from tqdm.auto import tqdm

            bar = tqdm(total=steps, unit="step")
        done = 0
        if steps == 0:  # evaluate forces (and bridges) of the current state, no motion
            self._core.run(0)
        try:
            while done < steps:
                k = min(int(chunk), steps - done)
                snap = _core.checkpoint_save(self._core) if keep_last_good else None
                did = self._core.run(k)
                done += did
                if bar is not None:
                    bar.update(did)
                if self._core.error:
                    self._last_good = snap
                    raise SimulationError(self._core.error, self._core.error_step)
        finally:
            if bar is not None:
                bar.close()
        return self

    def restore_last_good(self) -> int:
        """After a SimulationError: put back the state at the start of the failing chunk.
        Returns its step count."""
        snap = getattr(self, "_last_good", None)
        if snap is None:
            raise ValueError("restore_last_good: no failed run with a kept state")
        _core.checkpoint_load(self._core, snap, getattr(self, "_table", None))
        self._last_good = None
        return self.step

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

    def set_positions(self, positions) -> None:
        """Move the spheres to ``positions`` (N, 3) [m]; interaction history (tangential
        springs, bridges) is kept for the pairs that remain neighbours."""
        x = v.array("positions", positions, (self.n, 3))
        self._core.set_state("positions", x)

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
        """Impose strain rates (3,) [1/s] along x, y, z, compression positive, from the next
        step on; an entry None leaves that axis's control (rate or stress servo) as it is.

        Periodic: sets the diagonal of the velocity gradient ``L = -diag(rates)``;
        walls: both walls of an axis move symmetrically.
        """
        if len(rates) != 3:
            raise ValueError(f"rates must have 3 entries (x, y, z), got {len(rates)}")
        keep = [r is None for r in rates]
        r = v.array("rates", [0.0 if k else x for k, x in zip(keep, rates)], (3,))
        for k in range(3):
            if not keep[k]:
                self._core.set_strain_rate(k, float(r[k]))

    def set_stress_target(
        self,
        axis: int,
        stress: float,
        *,
        gain: float = 1.0,
        max_rate: float = 1.0,
        integral_time: float = 0.0,
    ) -> None:
        """Servo-control ``axis`` (0, 1, 2) to a normal stress [Pa], compression positive.

        Strain rate = clip(gain * (stress - measured) / |stress|, -max_rate, max_rate), with
        ``gain`` and ``max_rate`` in [1/s]. Periodic: on the Love stress; walls: on wall forces.
        The servo acts from the end of the next step (the first step keeps the axis's current
        rate). ``integral_time`` T_i [s] > 0 adds integral action (PI servo): rate = gain *
        (e + (1/T_i) * integral of e dt), which removes the steady error a proportional servo
        keeps while the sample deforms; the integral is not advanced while the rate is
        saturated, and is kept when the same target is set again.

        With a dashpot (``restitution``) the measured stress answers the strain rate at once,
        ``sigma = sigma_elastic + H rate``, and a proportional servo oscillates with growing
        amplitude where ``(gain / |stress|) rho(H)`` passes 1. The kernel measures H in every
        step (``scene._core.viscous_modulus``, (3, 3) [Pa s]) and uses at most ``0.5 |stress|
        / sum_j |H_kj|`` (stress-controlled axes j) as the gain; ``scene._core.
        servo_capped_steps`` counts the steps where that bound was lower than ``gain``
        (``scene._core.servo_viscous_cap = False`` turns it off). Without a dashpot H = 0.
        """
        if axis not in (0, 1, 2):
            raise ValueError(f"axis must be 0, 1 or 2, got {axis!r}")
        s = v.finite("stress", stress)
        scale = abs(s) if s != 0 else 1.0
        self._core.set_stress_target(
            axis,
            s,
            v.positive("gain", gain),
            v.positive("max_rate", max_rate),
            scale,
            v.positive("integral_time", integral_time, allow_zero=True),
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

    # ---------------------------------------------------------------- liquid
    def wet(self, water: Water) -> dict:
        """Add liquid bridges (see :class:`wetdem.Water`); returns :meth:`hydraulic_state`.

        Dry scenes pay nothing for bridges: the interaction loop is compiled with and without
        them. Sphere-wall bridges are not modelled (the seeds' walls are dry).
        """
        if not isinstance(water, Water):
            raise TypeError(f"water must be a wetdem.Water, got {type(water).__name__}")
        from . import capillary

        table = None
        if water.law == "young_laplace_table":
            table = capillary.get_table(water.contact_angle, water.resolution)
        self._table = table  # the core holds a raw pointer: keep the table alive
        self._core.set_capillary(
            water.law,
            water.surface_tension,
            water.contact_angle,
            water.path == "drying",
            table,
            water.force or 0.0,
            water.max_distance or 0.0,
            water.decay_constant,
        )
        self._core.min_bridge_volume = water.min_bridge_volume
        self.water = water
        if water.control == "suction":
            self._core.suction = float(water.suction)
        elif water.control == "volume":
            r = self.radii
            total = water.water_content * float(np.sum(self.masses)) / water.liquid_density
            inter = self._core.interactions()
            n_contacts = int(np.count_nonzero(inter["gap"] < 0))
            if n_contacts > 0:
                self._core.wet_contacts(total / n_contacts)
            else:  # no contact yet: free liquid on the particles, in proportion to surface
                self._core.set_reservoir(total * r**2 / np.sum(r**2))
        self._core.run(0)  # evaluate the bridges now
        return self.hydraulic_state()

    def set_suction(self, suction: float) -> None:
        """Change the uniform suction [Pa] of a suction-controlled scene (between runs)."""
        water = getattr(self, "water", None)
        if water is None or water.control != "suction":
            raise ValueError("set_suction: the scene has no suction-controlled liquid")
        s = v.finite("suction", suction)
        if s < 0:
            raise ValueError(f"suction must be >= 0, got {s}")
        self._core.suction = s
        self.water = dataclasses.replace(water, suction=s)

    @property
    def suction(self) -> float | None:
        """Current suction [Pa] (suction-controlled liquid), else None."""
        water = getattr(self, "water", None)
        return None if water is None or water.control != "suction" else float(self._core.suction)

    def hydraulic_state(self) -> dict:
        r"""Liquid bookkeeping of the current state.

        Keys: ``degree_of_saturation`` :math:`S_r = \sum V_b / V_{voids}` (bridges only),
        ``water_content`` :math:`w = \rho_w (\sum V_b + V_{free}) / m_s`, ``liquid_volume``
        (bridges) and ``free_liquid_volume`` [m^3], ``n_bridges``, ``bridges_per_particle``
        (2 n_b / N), ``n_distant_bridges`` (gap > 0), ``wetted_area`` [m^2] (both caps of every
        bridge, :math:`2\pi R^2 (1 - \cos\delta)`), ``suction`` [Pa] or None.
        ``V_voids = V - V_solids`` (overlaps neglected).
        """
        return self._hydraulic_state(self._core.interactions())

    def _hydraulic_state(self, inter: dict) -> dict:
        """:meth:`hydraulic_state` from interaction arrays already copied out of the core."""
        br = inter["bridge"]
        vol = inter["bridge_volume"][br]
        r = self.radii
        fill = inter["filling_angle"][br]
        ri, rj = r[inter["i"][br]], r[inter["j"][br]]
        wetted = 2 * np.pi * (ri**2 * (1 - np.cos(fill[:, 0])) + rj**2 * (1 - np.cos(fill[:, 1])))
        v_solid = float(np.sum(4 / 3 * np.pi * r**3))
        free = float(np.sum(self._core.reservoir())) if hasattr(self, "water") else 0.0
        rho_w = self.water.liquid_density if hasattr(self, "water") else 1000.0
        liquid = float(np.sum(vol))
        return {
            "degree_of_saturation": liquid / (self.volume - v_solid),
            "water_content": rho_w * (liquid + free) / float(np.sum(self.masses)),
            "liquid_volume": liquid,
            "free_liquid_volume": free,
            "n_bridges": int(np.count_nonzero(br)),
            "bridges_per_particle": 2.0 * np.count_nonzero(br) / self.n,
            "n_distant_bridges": int(np.count_nonzero(br & (inter["gap"] > 0))),
            "wetted_area": float(np.sum(wetted)),
            "suction": self.suction,
        }

    def pendular_state(self, warn: bool = True) -> dict:
        r"""Coalescence check of the pendular regime (seed 004).

        Two bridges a, b on one particle, at angle :math:`\alpha_{ab}` with filling angles
        :math:`\beta_a, \beta_b` on that particle, merge when
        :math:`\alpha_{ab} < \beta_a + \beta_b`. Returns ``n_pairs`` (bridge pairs sharing a
        particle), ``n_coalescing`` and ``fraction``; warns once when any coalesce (the state is
        past the pendular regime and the bridge laws no longer apply).
        """
        inter = self._core.interactions()
        br = inter["bridge"]
        n = inter["normal"][br]
        fill = inter["filling_angle"][br]
        part = np.concatenate([inter["i"][br], inter["j"][br]])
        dirs = np.concatenate([n, -n])
        beta = np.concatenate([fill[:, 0], fill[:, 1]])
        order = np.argsort(part, kind="stable")
        part, dirs, beta = part[order], dirs[order], beta[order]
        starts = np.flatnonzero(np.r_[True, part[1:] != part[:-1]])
        ends = np.r_[starts[1:], len(part)]
        n_pairs = n_merge = 0
        for s0, s1 in zip(starts, ends):
            m = s1 - s0
            if m < 2:
                continue
            d = dirs[s0:s1]
            ang = np.arccos(np.clip(d @ d.T, -1.0, 1.0))
            lim = beta[s0:s1, None] + beta[None, s0:s1]
            iu = np.triu_indices(m, 1)
            n_pairs += len(iu[0])
            n_merge += int(np.count_nonzero(ang[iu] < lim[iu]))
        frac = n_merge / n_pairs if n_pairs else 0.0
        if warn and n_merge and not getattr(self, "_warned_pendular", False):
            import warnings

            warnings.warn(
                f"{n_merge} of {n_pairs} bridge pairs overlap on their particle (fraction "
                f"{frac:.3f}): past the pendular regime",
                stacklevel=2,
            )
            self._warned_pendular = True
        return {"n_pairs": n_pairs, "n_coalescing": n_merge, "fraction": frac}

    def capillary_stress_homogenised(self) -> dict:
        r"""Homogenised capillary stress of seed 003 from each bridge's geometry.

        .. math:: \sigma^{cap}_{hom} = -(s\,\chi + B), \quad
                  \chi = \frac1V \sum_b \big(V_b \mathbf I + A(\delta_1, R_1)
                  + A(\delta_2, R_2)\big), \quad
                  B = \frac{\gamma}V \sum_b \big(B'(\delta_1, R_1) + B'(\delta_2, R_2)
                  + LG_b\big)

        (Duriez & Wan; physics-reference 7.1): A the wetted-surface moments
        :math:`\int n \otimes x\,dS`, B' the contact-line moments
        :math:`\int \nu \otimes x\,dl`, LG the liquid-gas term
        :math:`\int (\mathbf I - n \otimes n)\,dS`, each axisymmetric about the bridge
        axis. Compression positive, (3, 3) [Pa]. Needs a suction-controlled law with the full
        geometry (``young_laplace`` or ``young_laplace_table``). Returns ``stress``, ``chi``
        (3, 3) [-] and ``B`` (3, 3) [Pa]; :math:`\mathrm{tr}\,\chi/3` includes
        :math:`V_w / V`. For exact bridges it equals the Love-Weber capillary stress bridge by
        bridge (physics-reference 7.2; tested), up to the overlap of touching pairs, which
        bridge laws evaluate at D = 0.
        """
        water = getattr(self, "water", None)
        if water is None or water.law not in ("young_laplace", "young_laplace_table"):
            raise ValueError(
                "capillary_stress_homogenised needs young_laplace or young_laplace_table bridges"
            )
        from . import capillary

        inter = self._core.interactions()
        br = inter["bridge"]
        r = self.radii
        i, j = inter["i"][br], inter["j"][br]
        n = inter["normal"][br]
        s, gamma, theta = float(self._core.suction), water.surface_tension, water.contact_angle
        ev = capillary.evaluate(
            water.law,
            r[i],
            r[j],
            inter["gap"][br],
            suction=s,
            surface_tension=gamma,
            contact_angle=theta,
            **({"resolution": water.resolution} if self._table else {}),
        )
        d1, d2 = ev["filling_angle1"], ev["filling_angle2"]

        def a_tensor(alpha, rad):  # wetted-cap moments: (lateral, axial) eigenvalues
            c = np.cos(alpha)
            return np.pi * rad**3 / 3 * (1 - c) ** 2 * (2 + c), np.pi * rad**3 / 3 * 2 * (1 - c**3)

        def b_tensor(alpha, rad):  # contact-line moments
            sa = np.sin(alpha)
            return (
                -np.pi * rad**2 * sa**2 * np.cos(alpha + theta),
                np.pi * rad**2 * np.sin(2 * alpha) * np.sin(alpha + theta),
            )

        a1, a2 = a_tensor(d1, r[i]), a_tensor(d2, r[j])
        b1, b2 = b_tensor(d1, r[i]), b_tensor(d2, r[j])
        lg = (ev["lg_nn11"] + ev["lg_nn33"], 2 * ev["lg_nn11"])
        vol = ev["volume"]
        nn = np.einsum("ki,kj->kij", n, n)
        eye = np.eye(3)

        def tensor(lat, ax):
            return np.einsum("k,ij->ij", lat, eye) + np.einsum("k,kij->ij", ax - lat, nn)

        chi = (tensor(vol + a1[0] + a2[0], vol + a1[1] + a2[1])) / self.volume
        bb = gamma * tensor(b1[0] + b2[0] + lg[0], b1[1] + b2[1] + lg[1]) / self.volume
        return {"stress": -(s * chi + bb), "chi": chi, "B": bb}

    def __repr__(self) -> str:
        dom = "periodic" if self.periodic else "walls"
        return (
            f"<wetdem.Scene n={self.n} {dom} law={self.material.law} dt={self.timestep:.3g} s "
            f"step={self.step}>"
        )
