"""The Scene: spheres, a domain, a contact law; advanced by the compiled core."""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from . import _core
from . import _validate as v
from .domain import PeriodicCell, WallBox
from .errors import CellTooSmallError, SimulationError
from .materials import Material
from .water import Water

__all__ = ["Scene", "estimate_timestep", "MAX_STEP_STRAIN"]

#: Largest boundary strain per time step (strain rate x time step) accepted by
#: :meth:`Scene.set_strain_rate`, :meth:`Scene.set_velocity_gradient`, the :attr:`timestep`
#: setter and the paths. (During a run the core stops a boundary, a servo's included, past
#: ``scene._core.max_step_strain`` = 100 x this: a servo running away. An unstable servo
#: oscillating around its target reached 0.017 per step.) Above it the affine motion between
#: touching neighbours, 2 eps R per step, outruns the contacts: overlaps of 0.1-1 % of R, as in
#: quasi-static packings, would build up within a step or two, the Verlet skin (0.25 R) would
#: last a few dozen steps and a box or cell would halve in under 700 steps. The packings'
#: servos stay at 5e-4 per step.
MAX_STEP_STRAIN = float(getattr(_core, "MAX_STEP_STRAIN", 1e-3))
#: Centres closer than this fraction of the smaller radius are refused as coincident: the
#: contact normal is undefined and the overlap is the pair's whole size.
COINCIDENT_FRACTION = 1e-3
_INDEX_MAX = 2**63 - 1  # the core counts steps in int64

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
    if not isinstance(material, Material):
        raise TypeError(f"material must be a wetdem.Material, got {type(material).__name__}")
    r = v.array("radii", radii, (-1,))
    if r.size == 0:
        raise ValueError("radii: empty (no particles)")
    if np.any(r <= 0):
        k = int(np.argmax(r <= 0))
        raise ValueError(f"radii must be > 0, got radii[{k}] = {r[k]}")
    coordination = v.positive("coordination", v.real("coordination", coordination))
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


def _stability_mode(value) -> str:
    """check_stability as one of "gershgorin", "spectral", "off" (True and False accepted)."""
    if isinstance(value, str):
        return v.choice("check_stability", value, ("gershgorin", "spectral", "off"))
    if isinstance(value, (bool, np.bool_)):
        return "gershgorin" if value else "off"
    raise TypeError(
        f"check_stability must be True or False, or one of 'gershgorin', 'spectral', 'off'; "
        f"got {value!r}"
    )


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


def _real(name: str, value, shape: tuple) -> np.ndarray:
    """:func:`_validate.array`, refusing booleans and complex numbers, which numpy would cast
    silently (``radii=[True, True]`` is not 1 m, ``1e-3 + 1j`` not 1e-3)."""
    try:
        kind = np.asarray(value).dtype.kind
    except (TypeError, ValueError):  # ragged or odd input: let the validator explain
        kind = "O"
    if kind == "b":
        raise TypeError(f"{name} must be numbers, got booleans")
    if kind == "c":
        raise TypeError(f"{name} must be real numbers, got complex values")
    return v.array(name, value, shape)


def _widths(h: np.ndarray) -> np.ndarray:
    """Distances between opposite faces of the cell whose columns are ``h`` [m]."""
    a, b, c = h[:, 0], h[:, 1], h[:, 2]
    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):  # (inf/NaN: too small)
        vol = abs(float(np.linalg.det(h)))
        return np.array(
            [vol / np.linalg.norm(np.cross(b, c)), vol / np.linalg.norm(np.cross(c, a))]
            + [vol / np.linalg.norm(np.cross(a, b))]
        )


def _cell_size_error(h, rmax, skin, reach, cause=None):
    """The message of a cell narrower than twice the interaction distance, or None.

    ``reach``: the interaction range beyond contact [m]; ``cause``: the parameter behind it
    (default: the largest of the three terms)."""
    d = 2.0 * rmax
    cut = d + reach + skin
    w = _widths(np.asarray(h, dtype=float))
    bad = np.flatnonzero(~(w >= 2.0 * cut))
    if len(bad) == 0:
        return None
    k = int(bad[0])
    if cause is None:
        terms = {"radii": d, "interaction_range": reach, "skin": skin}
        cause = max(terms, key=terms.get)
    advice = {
        "radii": "the cell holds too few particles for their size: use more particles or a "
        "larger cell",
        "skin": "lower skin (default 0.25 x the median radius)",
        "interaction_range": "lower interaction_range",
    }.get(cause, f"lower {cause}: the liquid bridges would reach {reach:.4g} m")
    return (
        f"{cause}: periodic cell too small: width {w[k]:.4g} m along cell vector {k} is below "
        f"twice the largest interaction distance, 2 x {cut:.4g} m (largest diameter {d:.4g} m "
        f"+ interaction range {reach:.4g} m + skin {skin:.4g} m), which the minimum-image "
        f"neighbour search needs; {advice}"
    )


def _coincident(positions: np.ndarray, radii: np.ndarray, h=None):
    """The first pair (i, j, distance) whose centres are closer than COINCIDENT_FRACTION x the
    smaller radius, or None. KD-tree (O(N log N)); periodic (``h`` the cell vectors): in
    fractional coordinates, periodic, with the metric distance of the nearest image."""
    from scipy.spatial import cKDTree

    n = len(radii)
    if n < 2:
        return None
    reach = COINCIDENT_FRACTION * float(np.max(radii))  # covers every pair's own threshold
    if h is None:
        pts = positions
        pairs = cKDTree(pts).query_pairs(reach, output_type="ndarray")
    else:
        h = np.asarray(h, dtype=float)
        frac = np.linalg.solve(h, positions.T).T
        frac -= np.floor(frac)
        frac[frac >= 1.0] = 0.0  # (-tiny wraps to 1.0 after the subtraction)
        smin = float(np.linalg.svd(h, compute_uv=False).min())
        pairs = cKDTree(frac, boxsize=1.0).query_pairs(
            min(reach / smin, 0.49), output_type="ndarray"
        )
        pts = frac
    if len(pairs) == 0:
        return None
    i, j = pairs[:, 0], pairs[:, 1]
    dx = pts[j] - pts[i]
    if h is not None:
        dx = (dx - np.round(dx)) @ h.T
    dist = np.linalg.norm(dx, axis=1)
    close = dist < COINCIDENT_FRACTION * np.minimum(radii[i], radii[j])
    if not np.any(close):
        return None
    lo, hi = np.minimum(i, j)[close], np.maximum(i, j)[close]
    k = int(np.lexsort((hi, lo))[0])
    return int(lo[k]), int(hi[k]), float(dist[close][k])


def _check_coincident(positions, radii, h=None) -> None:
    hit = _coincident(positions, radii, h)
    if hit is not None:
        _refuse_coincident(*hit)


def _refuse_coincident(i: int, j: int, d: float) -> None:
    raise ValueError(
        f"positions: particles {i} and {j} have coincident centres (distance {d:.3g} m, "
        f"below {COINCIDENT_FRACTION:g} x the smaller radius): their contact has no "
        "normal and their overlap is their whole size"
    )


def _check_motion(velocities, angular_velocities, radii, dt) -> None:
    """Initial velocities that the first step resolves: a sphere moves less than half its
    radius per step (the core's own check, which would stop the run at step 0) and turns by
    less than 0.5 rad per step (its surface moves less than half its radius)."""

    def norm(x):  # (rows of 1e300 do not overflow)
        m = np.max(np.abs(x), axis=1)
        with np.errstate(invalid="ignore", divide="ignore"):
            return m * np.linalg.norm(np.nan_to_num(x / np.where(m > 0, m, 1.0)[:, None]), axis=1)

    if velocities is not None:
        step = dt * norm(velocities)
        bad = np.flatnonzero(~(step <= 0.5 * radii))
        if len(bad):
            i = int(bad[0])
            raise ValueError(
                f"velocities[{i}]: speed {step[i] / dt:.4g} m/s moves particle {i} by "
                f"{step[i]:.4g} m per time step ({dt:.4g} s), more than half its radius "
                f"{radii[i]:.4g} m: the run would stop at once (lower the speed or the timestep)"
            )
    if angular_velocities is not None:
        turn = dt * norm(angular_velocities)
        bad = np.flatnonzero(~(turn <= 0.5))
        if len(bad):
            i = int(bad[0])
            raise ValueError(
                f"angular_velocities[{i}]: spin {turn[i] / dt:.4g} rad/s turns particle {i} by "
                f"{turn[i]:.4g} rad per time step ({dt:.4g} s), more than 0.5 rad: the rotation "
                "is not resolved (lower the spin or the timestep)"
            )


def _check_stress_scale(name: str, stress: float, material: Material) -> None:
    """A stress past the grains' Young modulus needs contact overlaps beyond the radii (linear:
    sigma ~ Y delta / R; Hertz: sigma ~ E (delta / R)^1.5): no packing carries it."""
    if isinstance(material, Material) and abs(stress) > material.young:
        raise ValueError(
            f"{name} = {stress:.4g} Pa exceeds the material's young modulus "
            f"{material.young:.4g} Pa: the contacts would need overlaps beyond the sphere radii"
        )


class Scene:
    """Spheres in a periodic cell or a wall box, with one contact law.

    Parameters
    ----------
    positions : (N, 3) array [m]
        Sphere centres, inside the domain; no two closer than ``COINCIDENT_FRACTION`` (1e-3)
        x the smaller radius (coincident centres have no contact normal).
    radii : (N,) array [m]
        Sphere radii, > 0 (real numbers: booleans and complex values are refused). In a wall
        box each diameter is at most the wall spacing; in a periodic cell each cell width is
        at least twice the largest interaction distance (largest diameter + interaction_range +
        skin), else :class:`~wetdem.errors.CellTooSmallError` names the term that is too large.
    material : Material
        Contact law and grain properties.
    domain : PeriodicCell or WallBox
    velocities, angular_velocities : (N, 3) arrays, optional
        Initial velocities [m/s] and angular velocities [rad/s] (default zero); a sphere may
        move at most half its radius, and turn by at most 0.5 rad, per time step.
    timestep : float, optional
        Time step [s]. Default: 0.8 x :func:`estimate_timestep` with 12 neighbours (linear)
        or 0.2 x the Rayleigh time (Hertz-Mindlin). A value past the stability limit is
        refused; the limit is re-checked against the real contacts at each neighbour rebuild
        (``check_stability``). It can be changed later through the :attr:`timestep` property
        (validated the same way).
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
    check_stability : bool or str
        How the time step is kept stable as the contacts change (see
        :meth:`critical_timestep`). ``True`` or ``"gershgorin"`` (default): refuse a step past
        Gershgorin's bound of the current contacts, checked at each neighbour rebuild; safe,
        and on dense packings 1.5-1.6x below the leapfrog's exact limit. ``"spectral"``: refuse
        a step past the exact limit, checked every :attr:`spectral_check_every` steps (10 000
        by default) over any sequence of :meth:`run` calls (one Lanczos solve: 0.5 s at 10 000
        wet spheres, 22-29 s and 0.2 GiB at 100 000); between checks the network may stiffen,
        so keep a margin (0.8 of the limit: the time to solution in benchmarks/RESULTS.md,
        stop 24). ``False`` or ``"off"``: nothing checks the step. Past the exact limit a
        damped packing does not blow up but heats, and its stresses are wrong without any
        error (stop 24: q 2.6 % low at 1.12x the limit, 28 % at 1.27x).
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
        check_stability: bool | str = True,
    ):
        radii = _real("radii", radii, (-1,))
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
        positions = _real("positions", positions, (n, 3))
        if not isinstance(material, Material):
            raise TypeError(f"material must be a wetdem.Material, got {type(material).__name__}")
        rotations = v.flag("rotations", rotations)
        track_energy = v.flag("track_energy", track_energy)
        check_stability = _stability_mode(check_stability)
        skin = 0.25 * float(np.median(radii)) if skin is None else v.positive("skin", skin)
        interaction_range = v.positive("interaction_range", interaction_range, allow_zero=True)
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
            msg = _cell_size_error(domain.matrix, float(radii.max()), skin, interaction_range)
            if msg is not None:
                raise CellTooSmallError(msg)
            core.set_periodic(domain.matrix)
        elif isinstance(domain, WallBox):
            out = np.any((positions < domain.lower) | (positions > domain.upper), axis=1)
            if np.any(out):
                i = int(np.argmax(out))
                raise ValueError(
                    f"positions: particle {i} at {positions[i].tolist()} is outside the wall box"
                )
            self._check_fits_box(radii, domain.lower, domain.upper)
            core.set_walls(domain.lower, domain.upper)
        else:
            raise TypeError("domain must be a wetdem.PeriodicCell or a wetdem.WallBox")
        _apply_material(core, material)
        vel = w = None
        if velocities is not None:
            vel = _real("velocities", velocities, (n, 3))
            core.set_state("velocities", vel)
        if angular_velocities is not None:
            w = _real("angular_velocities", angular_velocities, (n, 3))
            core.set_state("angular_velocities", w)
        core.local_damping = v.in_range("local_damping", local_damping, 0.0, 1.0, hi_open=True)
        if gravity is not None:
            core.gravity = _real("gravity", gravity, (3,))
        core.rotations = rotations
        core.track_energy = track_energy
        core.check_stability = check_stability == "gershgorin"
        self._spectral = check_stability == "spectral"
        self._exact_every = self._exact_left = 10_000
        core.skin = skin
        core.range = interaction_range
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
        _check_motion(vel, w, radii, timestep)
        core.rebuild()
        # Coincident centres, from the neighbour list just built (it holds every pair within
        # contact): no memory beyond it. A KD-tree here (_coincident, which set_positions keeps)
        # raised the peak memory of building a 10 000-sphere scene by 120 B per sphere.
        i, j, d = core.first_coincident(COINCIDENT_FRACTION)
        if i >= 0:
            _refuse_coincident(i, j, d)
        current = core.critical_timestep()
        if check_stability == "gershgorin" and timestep > current:
            raise ValueError(
                f"timestep {timestep:.4g} s is past the stability limit {current:.4g} s of the "
                "initial contact network (Gershgorin bound)"
            )
        if check_stability == "spectral":
            self._check_exact_limit(timestep, "initial")
        core.dt = timestep

    @staticmethod
    def _check_fits_box(radii, lower, upper) -> None:
        """Every sphere narrower than the box: its diameter at most each wall spacing (a centre
        inside the box then overlaps a wall by at most its radius)."""
        width = np.asarray(upper, float) - np.asarray(lower, float)
        i = int(np.argmax(radii))
        k = int(np.argmin(width))
        if 2.0 * radii[i] > width[k]:
            raise ValueError(
                f"radii[{i}] = {radii[i]:.4g} m: the sphere's diameter {2 * radii[i]:.4g} m "
                f"exceeds the wall box along axis {k} (walls {width[k]:.4g} m apart)"
            )

    def set_material(self, material: Material) -> None:
        """Switch the contact parameters (e.g. the friction used during compaction, seed 004).

        The law family and density must stay those of the scene (masses are kept); the time
        step is re-checked against the new stiffness first: a refused material leaves the
        scene as it was (lower :attr:`timestep` first to switch to a stiffer one).
        """
        if not isinstance(material, Material):
            raise TypeError(f"material must be a wetdem.Material, got {type(material).__name__}")
        if material.law != self.material.law or material.density != self.material.density:
            raise ValueError("material: the law and density cannot change in a scene")
        limit = _checked_timestep(self.radii, material, coordination=1)
        if self.timestep > limit:
            raise ValueError(
                f"material: the time step {self.timestep:.4g} s is past the new stability "
                f"limit {limit:.4g} s (set a smaller Scene.timestep first)"
            )
        _apply_material(self._core, material)
        self.material = material

    # ---------------------------------------------------------------- checkpoints
    _CHECKPOINT_FORMAT = 1
    # capillary laws in the order of the core's CapillaryModel (wet_scalars[0])
    _CAPILLARY_MODELS = (
        "none",
        "young_laplace",
        "young_laplace_table",
        "toroidal",
        "willett",
        "willett_simple",
        "rabinovich",
        "soulie",
        "richefeu",
        "constant",
    )

    def save(self, path):
        """Write an exact checkpoint (``.npz``): every field of the state, interaction history
        and bridge state included. :meth:`load` continues it bit-identically (same thread
        count, same wetdem version).

        ``path`` is a file name (str or path-like; an open binary file is written as is).
        ``.npz`` is appended to a name that does not end with it, as NumPy does, and the name
        written is returned as a :class:`pathlib.Path`; :meth:`load` accepts the name given
        here as well as the one returned. The file is written under a temporary name in the
        same directory and renamed over the target, so an interrupted save leaves the
        previous checkpoint intact. An existing directory is refused (IsADirectoryError), as
        is a directory that does not exist (FileNotFoundError).
        """
        import json
        import os

        state = dict(_core.checkpoint_save(self._core))
        meta = {
            "format": self._CHECKPOINT_FORMAT,
            "version": _core.__version__,
            "material": dataclasses.asdict(self.material),
            "water": dataclasses.asdict(self.water) if getattr(self, "water", None) else None,
            "check_stability": self.check_stability,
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
        if hasattr(path, "write"):  # an open file: no name to fix
            np.savez(path, meta=np.array(json.dumps(meta)), **state)
            return path
        target = self._checkpoint_file(path, writing=True)
        tmp = target.with_name(f".{target.name}.{os.getpid()}.tmp")
        try:
            with open(tmp, "wb") as f:
                np.savez(f, meta=np.array(json.dumps(meta)), **state)
            os.replace(tmp, target)
        finally:
            if tmp.exists():
                tmp.unlink()
        return target

    @classmethod
    def load(cls, path) -> Scene:
        """Read a checkpoint written by :meth:`save`.

        ``path``: the name given to :meth:`save` or the one it returned (``name`` not ending
        in ``.npz`` is read as ``name.npz`` when that exists, as save wrote it), or an open
        binary file.

        Raises FileNotFoundError when there is no such file, IsADirectoryError for a
        directory, PermissionError when it cannot be opened; ValueError, whose message names
        the file and what is wrong with it, for anything that is not a complete and valid
        checkpoint: not an ``.npz`` archive (empty, text, a ``.npy``), a damaged or truncated
        archive, missing entries, metadata that is not JSON or fails the checks of the public
        constructors (:meth:`Material.linear` / :meth:`Material.hertz_mindlin`,
        :class:`Water`, :class:`PeriodicCell`, :class:`WallBox`), or a state array of the
        wrong dtype or size, an index out of range, an enum or a physical quantity out of its
        range (the field is named: ``checkpoint field p_omega has 0 values, expected 180 (3
        per particle)``). Nothing is half-loaded: the error comes before any scene exists.
        """
        name, meta, state = cls._read_checkpoint(path)

        def bad(what):
            return ValueError(f"{name}: not a valid wetdem checkpoint: {what}")

        if meta.get("format") != cls._CHECKPOINT_FORMAT:
            raise ValueError(f"{name}: unsupported checkpoint format {meta.get('format')!r}")
        if meta.get("version") != _core.__version__:
            import warnings

            warnings.warn(
                f"checkpoint written by wetdem {meta.get('version')}, loading with "
                f"{_core.__version__}: continuation may not be bit-identical",
                stacklevel=2,
            )
        for key in ("material", "domain", "water"):
            if key not in meta:
                raise bad(f"its metadata has no {key!r} entry")
        self = cls.__new__(cls)
        part = "material"
        try:
            self.material = cls._checkpoint_material(meta["material"])
            part = "domain"
            self.domain = cls._checkpoint_domain(meta["domain"])
            part = "water"
            water = meta["water"]
            if water is not None and not isinstance(water, dict):
                raise ValueError(f"expected a mapping or null, got {type(water).__name__}")
            table = None
            if water is not None:
                try:
                    self.water = Water(**water)
                except TypeError as e:  # an unknown or missing field
                    raise ValueError(str(e)) from None
                if self.water.law == "young_laplace_table":
                    from . import capillary

                    table = capillary.get_table(self.water.contact_angle, self.water.resolution)
        except (TypeError, ValueError) as e:
            raise bad(f"metadata {part!r}: {e}") from e
        self._table = table
        core = _core.Scene()
        try:
            _core.checkpoint_load(core, state, table)  # checks every field first
        except ValueError as e:
            raise bad(str(e)) from e
        cls._check_checkpoint_meta(self, state, bad)
        self._core = core
        mode = meta.get("check_stability")
        if mode is not None:  # (checkpoints before stop 24 have none: the core's flag stands)
            try:
                mode = _stability_mode(mode)
            except ValueError as e:
                raise bad(f"metadata 'check_stability': {e}") from e
            if (mode == "gershgorin") != bool(core.check_stability):
                raise bad(
                    f"metadata check_stability is {mode!r} but the checkpoint's flag is "
                    f"{bool(core.check_stability)}"
                )
        self._spectral = mode == "spectral"
        self._exact_every, self._exact_left = 10_000, 0  # (checked at the first run)
        return self

    @staticmethod
    def _checkpoint_file(path, *, writing: bool):
        """The file :meth:`Scene.save` writes for ``path`` (``.npz`` appended as NumPy does), or
        the one :meth:`Scene.load` reads (``path`` itself, else ``path.npz``)."""
        import os
        from pathlib import Path

        given = Path(os.fsdecode(os.fspath(path)))
        named = given if given.name.endswith(".npz") else given.with_name(given.name + ".npz")
        if writing:
            for p in (given, named):
                if p.is_dir():
                    raise IsADirectoryError(
                        f"save: {p} is a directory; give a file name, e.g. {p / 'scene.npz'}"
                    )
            if not named.parent.is_dir():
                raise FileNotFoundError(
                    f"save: the directory {named.parent} of {named} does not exist"
                )
            return named
        if named is not given and named.is_file():
            return named  # what save(path) wrote
        if given.is_dir():
            raise IsADirectoryError(f"load: {given} is a directory, not a checkpoint file")
        if given.exists():
            return given
        raise FileNotFoundError(f"load: no checkpoint file {given}")

    @staticmethod
    def _read_checkpoint(path):
        """(name, meta, arrays) of a checkpoint file; ValueError naming it when it is none."""
        import json

        if hasattr(path, "read"):  # an open file
            name, src = getattr(path, "name", repr(path)), path
        else:
            name = src = Scene._checkpoint_file(path, writing=False)

        def bad(what):
            return ValueError(f"{name}: not a valid wetdem checkpoint: {what}")

        if src is not path:
            with open(src, "rb") as f:  # (OSError: unreadable, named by Python)
                head = f.read(6)
            if not head:
                raise bad("the file is empty")
            if head.startswith(b"\x93NUMPY"):
                raise bad("it is a single .npy array, not the .npz archive Scene.save writes")
            if not head.startswith(b"PK"):
                raise bad("it is not an .npz archive (no zip signature)")
        try:
            z = np.load(src, allow_pickle=False)
        except (FileNotFoundError, IsADirectoryError, PermissionError):
            raise
        except Exception as e:
            raise bad(f"a damaged or truncated .npz archive ({type(e).__name__}: {e})") from e
        if not isinstance(z, np.lib.npyio.NpzFile):
            raise bad(f"not an .npz archive (read as {type(z).__name__})")
        arrays = {}
        with z:
            if "meta" not in z.files:
                raise bad("it has no 'meta' entry (not written by Scene.save)")
            for k in z.files:
                try:
                    arrays[k] = z[k]
                except Exception as e:
                    raise bad(f"entry {k!r} cannot be read ({type(e).__name__}: {e})") from e
        m = arrays.pop("meta")
        if m.shape != () or m.dtype.kind != "U":
            raise bad(f"'meta' is a {m.dtype} array of shape {m.shape}, expected a JSON string")
        try:
            meta = json.loads(str(m))
        except ValueError as e:
            raise bad(f"'meta' is not valid JSON ({e})") from e
        if not isinstance(meta, dict):
            raise bad(f"'meta' is a JSON {type(meta).__name__}, expected an object")
        return name, meta, arrays

    @staticmethod
    def _checkpoint_material(d) -> Material:
        """The Material of a checkpoint's metadata, through the validated factories."""
        if not isinstance(d, dict):
            raise ValueError(f"expected a mapping, got {type(d).__name__}")
        fields = [f.name for f in dataclasses.fields(Material)]
        unknown = sorted(set(d) - set(fields))
        if unknown:
            raise ValueError(f"unknown field(s) {unknown}")
        missing = [k for k in fields if k not in d]
        if missing:
            raise ValueError(f"missing field(s) {missing}")
        common = {k: d[k] for k in ("young", "friction_angle", "density", "restitution")}
        if d["law"] == "linear":
            if d["poisson"] is not None:
                raise ValueError(f"poisson must be null for the linear law, got {d['poisson']!r}")
            return Material.linear(stiffness_ratio=d["stiffness_ratio"], **common)
        if d["law"] == "hertz_mindlin":
            if d["stiffness_ratio"] is not None:
                raise ValueError(
                    f"stiffness_ratio must be null for hertz_mindlin, got {d['stiffness_ratio']!r}"
                )
            return Material.hertz_mindlin(poisson=d["poisson"], **common)
        raise ValueError(f"law: unknown contact law {d['law']!r} ('linear' or 'hertz_mindlin')")

    @staticmethod
    def _checkpoint_domain(d):
        if not isinstance(d, dict):
            raise ValueError(f"expected a mapping, got {type(d).__name__}")
        kind = d.get("kind")
        keys = {"periodic": ("matrix",), "walls": ("lower", "upper")}.get(kind)
        if keys is None:
            raise ValueError(f"kind must be 'periodic' or 'walls', got {kind!r}")
        for k in keys:
            if k not in d:
                raise ValueError(f"a {kind} domain needs {k!r}")
        if kind == "periodic":
            return PeriodicCell(np.array(d["matrix"], dtype=float))
        return WallBox(d["lower"], d["upper"])

    @staticmethod
    def _check_checkpoint_meta(scene, state, bad) -> None:
        """The metadata against the (already checked) state arrays."""
        sc = state["scalars"]
        periodic = isinstance(scene.domain, PeriodicCell)
        if bool(sc[0]) != periodic:
            raise bad(
                f"metadata domain is {'periodic' if periodic else 'walls'} but checkpoint field "
                f"scalars[0] (periodic) = {sc[0]:g}"
            )
        contact = ("linear", "hertz_mindlin")[int(sc[1])]
        if contact != scene.material.law:
            raise bad(
                f"metadata material law is {scene.material.law!r} but checkpoint field scalars[1] "
                f"(model) = {sc[1]:g} ({contact})"
            )
        model = Scene._CAPILLARY_MODELS[int(state["wet_scalars"][0])]
        water = getattr(scene, "water", None)
        law = water.law if water is not None else "none"
        if law != model:
            raise bad(
                f"metadata water law is {law!r} but checkpoint field wet_scalars[0] (model) = "
                f"{state['wet_scalars'][0]:g} ({model})"
            )
        r, m = state["p_radius"], state["p_mass"]
        with np.errstate(over="ignore"):
            want = scene.material.density * 4.0 / 3.0 * np.pi * r * r * r
        off = ~(np.abs(m - want) <= 1e-12 * want)
        if np.any(off):
            i = int(np.argmax(off))
            raise bad(
                f"checkpoint field p_mass[{i}] = {m[i]:.7g} is not the mass {want[i]:.7g} of a "
                f"sphere of radius p_radius[{i}] = {r[i]:.7g} and the metadata material's density "
                f"{scene.material.density:g}"
            )

    # ---------------------------------------------------------------- running
    def run(
        self, steps: int, *, progress: bool = False, chunk: int = 10000, keep_last_good=True
    ) -> Scene:
        """Advance ``steps`` time steps (GIL released), in chunks of ``chunk`` steps.

        Raises SimulationError when the run blows up (non-finite state, runaway displacement,
        time step past the stability bound of the contacts, particle leaving the box, walls
        closer than the largest diameter, a periodic cell inverted or narrower than twice the
        interaction distance, a servo running away: boundary strain per step past 100 x
        :data:`MAX_STEP_STRAIN`). With
        ``keep_last_good`` the state at the start of the failing chunk is kept:
        :meth:`restore_last_good` puts it back (then save it, or go on with a smaller
        :attr:`timestep`, a lower strain rate or load). ``run(0)`` evaluates the forces and
        bridges of the current state without moving.
        """
        steps = v.count("steps", steps, maximum=_INDEX_MAX)
        chunk = v.count("chunk", chunk, minimum=1, maximum=_INDEX_MAX)
        progress = v.flag("progress", progress)
        keep_last_good = v.flag("keep_last_good", keep_last_good)
        bar = None
        if progress:
            from tqdm.auto import tqdm

            bar = tqdm(total=steps, unit="step")
        done = 0
        if steps == 0:  # evaluate forces (and bridges) of the current state, no motion
            snap = _core.checkpoint_save(self._core) if keep_last_good else None
            self._core.run(0)
            if self._core.error:
                self._last_good = snap
                raise SimulationError(self._core.error, self._core.error_step)
        try:
            spectral = getattr(self, "_spectral", False)
            while done < steps:
                k = min(int(chunk), steps - done)
                snap = _core.checkpoint_save(self._core) if keep_last_good else None
                if spectral:
                    if self._exact_left <= 0:
                        self._stop_past_exact_limit(snap)
                        self._exact_left = self._exact_every
                    k = min(k, self._exact_left)
                did = self._core.run(k)
                if spectral:
                    self._exact_left -= did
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

    def _stop_past_exact_limit(self, snap) -> None:
        """check_stability='spectral': before the next steps, SimulationError when the step is
        past the exact limit of the current contacts (nothing run; the state is kept)."""
        limit = self._exact_limit_if_past(self.timestep)
        if limit is not None:
            self._last_good = snap
            raise SimulationError(
                f"time step {self.timestep:.4g} s exceeds the exact stability limit {limit:.4g} s "
                f"of the current contact network (check_stability='spectral', checked every "
                f"{self._exact_every} steps); set a smaller Scene.timestep (after "
                "restore_last_good) or lower the load",
                int(self._core.step_count),
            )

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
        springs, bridges) is kept for the pairs that remain neighbours.

        Checked as the constructor does, against the current domain: centres inside the wall
        box, or inside the periodic cell (fractional coordinates in [0, 1), within a margin of
        the skin plus the largest diameter: positions read back drift out of the cell between
        neighbour rebuilds), and no coincident centres."""
        x = _real("positions", positions, (self.n, 3))
        r = np.array(self.radii)
        if self.periodic:
            h = self.cell_matrix
            frac = np.linalg.solve(h, x.T).T
            margin = (float(self._core.skin) + 2.0 * float(r.max())) / _widths(h)
            out = np.any((frac < -margin) | (frac >= 1.0 + margin), axis=1)
            if np.any(out):
                i = int(np.argmax(out))
                raise ValueError(
                    f"positions: particle {i} at {x[i].tolist()} is outside the periodic cell "
                    "(fractional coordinates must be in [0, 1), up to a margin of the skin plus "
                    "the largest diameter)"
                )
            _check_coincident(x, r, h)
        else:
            lo, hi = self.walls
            out = np.any((x < lo) | (x > hi), axis=1)
            if np.any(out):
                i = int(np.argmax(out))
                raise ValueError(
                    f"positions: particle {i} at {x[i].tolist()} is outside the wall box "
                    f"(walls now at {lo.tolist()}, {hi.tolist()})"
                )
            _check_coincident(x, r)
        self._core.set_state("positions", x)

    def set_velocities(self, velocities=None, angular_velocities=None) -> None:
        """Replace velocities (N, 3) [m/s] and/or angular velocities (N, 3) [rad/s]. Refused
        (the scene unchanged) when a sphere would move more than half its radius, or turn by
        more than 0.5 rad, in one time step."""
        vel = w = None
        if velocities is not None:
            vel = _real("velocities", velocities, (self.n, 3))
        if angular_velocities is not None:
            w = _real("angular_velocities", angular_velocities, (self.n, 3))
        _check_motion(vel, w, np.array(self.radii), self.timestep)
        if vel is not None:
            self._core.set_state("velocities", vel)
        if w is not None:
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
        """Time step [s]. Settable (e.g. smaller after a SimulationError and
        :meth:`restore_last_good`): a finite value > 0, at most the two-body stability limit of
        the stiffest, lightest particle, at most the limit of the current contact network
        (with ``check_stability``), and within :data:`MAX_STEP_STRAIN` of the boundary rates
        and the velocity checks of :meth:`set_velocities`; else ValueError, unchanged."""
        return float(self._core.dt)

    @timestep.setter
    def timestep(self, value) -> None:
        dt = v.positive("timestep", value)
        limit = _checked_timestep(self.radii, self.material, coordination=1)
        if dt > limit:
            raise ValueError(
                f"timestep {dt:.4g} s is past the stability limit {limit:.4g} s "
                "(two-body limit of the stiffest, lightest particle)"
            )
        if self._core.check_stability:
            current = float(self._core.critical_timestep())
            if dt > current:
                raise ValueError(
                    f"timestep {dt:.4g} s is past the stability limit {current:.4g} s of the "
                    "current contact network (Gershgorin bound)"
                )
        if getattr(self, "_spectral", False):
            self._check_exact_limit(dt, "current")
        rate = self._boundary_rate()
        if rate * dt > MAX_STEP_STRAIN:
            raise ValueError(
                f"timestep {dt:.4g} s: the boundary strain rate {rate:.4g} 1/s would strain "
                f"{rate * dt:.3g} per step, above the limit {MAX_STEP_STRAIN:g} (lower the rate "
                "first)"
            )
        _check_motion(
            np.array(self.velocities), np.array(self.angular_velocities), np.array(self.radii), dt
        )
        self._core.dt = dt

    @property
    def check_stability(self) -> str:
        """How the time step is checked: ``"gershgorin"``, ``"spectral"`` or ``"off"`` (the
        constructor's ``check_stability``). Settable (also to ``True`` or ``False``); switching
        to a check checks the current step first (ValueError, unchanged)."""
        if getattr(self, "_spectral", False):
            return "spectral"
        return "gershgorin" if self._core.check_stability else "off"

    @check_stability.setter
    def check_stability(self, value) -> None:
        mode = _stability_mode(value)
        dt = self.timestep
        if mode == "gershgorin" and dt > float(self._core.critical_timestep()):
            raise ValueError(
                f"check_stability: the time step {dt:.4g} s is past the stability limit "
                f"{self._core.critical_timestep():.4g} s of the current contact network "
                "(Gershgorin bound); set a smaller Scene.timestep first"
            )
        if mode == "spectral":
            self._check_exact_limit(dt, "current")
        self._core.check_stability = mode == "gershgorin"
        self._spectral = mode == "spectral"

    @property
    def spectral_check_every(self) -> int:
        """Steps between checks of the exact limit under ``check_stability="spectral"``
        (default 10 000), counted over successive :meth:`run` calls. Settable (an integer
        >= 1); the next check is then due that many steps on."""
        return int(self._exact_every)

    @spectral_check_every.setter
    def spectral_check_every(self, value) -> None:
        self._exact_every = self._exact_left = v.count(
            "spectral_check_every", value, minimum=1, maximum=_INDEX_MAX
        )

    def _exact_limit_if_past(self, dt):
        """The exact stability limit [s] of the current contacts when dt is past it, else None."""
        from .stability import spectral_timestep

        limit = spectral_timestep(self)
        return limit if dt > limit else None

    def _check_exact_limit(self, dt, which) -> None:
        """ValueError when dt is past the exact limit (a check just made: the next is due
        spectral_check_every steps on)."""
        limit = self._exact_limit_if_past(dt)
        if limit is not None:
            raise ValueError(
                f"timestep {dt:.4g} s is past the stability limit {limit:.4g} s of the {which} "
                "contact network (exact, check_stability='spectral')"
            )
        self._exact_left = self._exact_every

    def _boundary_rate(self) -> float:
        """Largest |strain rate| [1/s] the boundary now moves at (any axis or shear entry)."""
        if self.periodic:
            return float(np.max(np.abs(np.array(self._core.velocity_gradient))))
        lo, hi = self.walls
        vlo, vhi = (np.array(x) for x in self._core.wall_velocities)
        return float(np.max(np.abs(vlo - vhi) / (hi - lo)))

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
        walls: both walls of an axis move symmetrically. A rate whose strain per time step
        ``|rate| x timestep`` exceeds :data:`MAX_STEP_STRAIN` is refused (ValueError, nothing
        changed); a run whose walls close in to less than the largest diameter, or whose cell
        shrinks below twice the interaction distance, stops with SimulationError.
        """
        if len(rates) != 3:
            raise ValueError(f"rates must have 3 entries (x, y, z), got {len(rates)}")
        keep = [r is None for r in rates]
        r = _real("rates", [0.0 if k else x for k, x in zip(keep, rates)], (3,))
        dt = self.timestep
        for k in range(3):
            if abs(r[k]) * dt > MAX_STEP_STRAIN:
                raise ValueError(
                    f"rates[{k}] = {r[k]:.4g} 1/s is {abs(r[k]) * dt:.3g} strain per time step "
                    f"({dt:.4g} s), above the limit {MAX_STEP_STRAIN:g} per step "
                    "(wetdem.scene.MAX_STEP_STRAIN): lower the rate"
                )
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
        axis = v.count("axis", axis, maximum=2)
        s = v.finite("stress", stress)
        _check_stress_scale("stress", s, self.material)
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
        g = _real("gradient", gradient, (3, 3))
        dt = self.timestep
        if np.max(np.abs(g)) * dt > MAX_STEP_STRAIN:
            raise ValueError(
                f"gradient: the largest entry {np.max(np.abs(g)):.4g} 1/s is "
                f"{np.max(np.abs(g)) * dt:.3g} strain per time step ({dt:.4g} s), above the "
                f"limit {MAX_STEP_STRAIN:g} per step (wetdem.scene.MAX_STEP_STRAIN)"
            )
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
        gap [m] (overlap = -gap); ``in_contact`` (P,) bool; ``bridge`` (P,) bool,
        ``capillary_force`` (P,) [N] (attractive), ``bridge_volume`` (P,) [m^3] and
        ``filling_angle`` (P, 2) [rad] on i and j (0 without a bridge). The step does not keep
        the filling angles, nor, under suction control, the volumes (outputs, not state): they
        are evaluated here, from the positions and the suction of the last force evaluation, or
        under volume control from each bridge's volume as it stands (a bridge formed at a new
        contact in the last step has its filling angles here, and its force from the next step).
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

    def critical_timestep(self, method: str = "gershgorin") -> float:
        """Stability limit [s] of the leapfrog on the current contact network (inf if no
        contact).

        ``method="gershgorin"`` (default): the bound that ``check_stability`` applies at every
        neighbour rebuild, from Gershgorin's circles of the mass-scaled contact stiffness; one
        pass over the pairs. ``method="spectral"``: the limit itself, ``2 / w`` with ``w`` the
        network's highest angular frequency (:func:`wetdem.stability.spectral_timestep`;
        0.5 s at 10 000 spheres), which ``check_stability="spectral"`` applies. It is never
        below the bound; on the benchmark's dense 10 000-sphere packing it is 1.57 times it
        (benchmarks/RESULTS.md, stop 24)."""
        method = v.choice("method", method, ("gershgorin", "spectral"))
        if method == "spectral":
            from .stability import spectral_timestep

            return spectral_timestep(self)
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

        if water.control == "suction":
            self._check_table_domain(water, float(water.suction))
        table = None
        if water.law == "young_laplace_table":
            table = capillary.get_table(water.contact_angle, water.resolution)
        # a refused liquid leaves the scene as it was: the whole core state is put back
        snap = _core.checkpoint_save(self._core)
        before = {k: self.__dict__[k] for k in ("_table", "water") if k in self.__dict__}
        try:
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
            cause = {"suction": "suction", "volume": "water_content"}.get(
                water.control, "max_distance"
            )
            self._check_reach(cause)
            self._core.run(0)  # evaluate the bridges now
            if self._core.error:
                raise SimulationError(self._core.error, self._core.error_step)
        except BaseException:
            _core.checkpoint_load(self._core, snap, before.get("_table"))
            for k in ("_table", "water"):
                self.__dict__.pop(k, None)
            self.__dict__.update(before)
            raise
        return self.hydraulic_state()

    def _check_table_domain(self, water: Water, suction: float) -> None:
        """young_laplace_table: outside its domain u = s (R1 + R2) / (2 gamma) in [u_min,
        u_max], radius ratio <= r_max (capillary.TABLE_DOMAIN), each bridge falls back to the
        exact solver in every step (~0.1-2 ms per bridge: 20 steps of 60 spheres took 10 s,
        against < 1 ms in the table). Warns when some of the scene's pairs are outside; refuses
        (ValueError) when all are: a DEM run at that cost would seem to hang, and whoever wants
        the exact solver can ask for it (law "young_laplace")."""
        if water.law != "young_laplace_table":
            return
        from . import capillary

        dom = capillary.TABLE_DOMAIN
        r = self.radii
        rmin, rmax = float(np.min(r)), float(np.max(r))
        gamma = water.surface_tension
        u_lo, u_hi = suction * rmin / gamma, suction * rmax / gamma
        s_lo, s_hi = dom["u_min"] * gamma / rmin, dom["u_max"] * gamma / rmax
        if u_lo >= dom["u_min"] and u_hi <= dom["u_max"] and rmax / rmin <= dom["r_max"]:
            return
        msg = (
            f"suction {suction:.4g} Pa is outside the young_laplace_table domain for this "
            f"scene: u = s (R1 + R2) / (2 gamma) must be in [{dom['u_min']:g}, "
            f"{dom['u_max']:g}] (radius ratio <= {dom['r_max']:g}), i.e. for radii "
            f"{rmin:.4g}-{rmax:.4g} m and gamma = {gamma:.4g} N/m a suction in "
            f"[{s_lo:.4g}, {s_hi:.4g}] Pa; outside it a bridge falls back to the exact "
            "solver in every step (~0.1-2 ms per bridge, thousands of times slower)"
        )
        if u_hi < dom["u_min"] or u_lo > dom["u_max"]:
            raise ValueError(
                msg + ": every pair of this scene would; use a suction in that range, or law "
                "'young_laplace' if the exact solver is what you want"
            )
        import warnings

        warnings.warn(msg + ": some pairs of this scene will", UserWarning, stacklevel=3)

    def _check_reach(self, cause: str) -> None:
        """The liquid's reach (the widest bridge rupture distance, which widens the neighbour
        range) against the cell (twice the interaction distance, CellTooSmallError) and the
        pendular regime (at most twice the largest diameter, ValueError); ``cause`` names the
        parameter behind it."""
        rmax = float(np.max(self.radii))
        if self.periodic:
            msg = _cell_size_error(
                self.cell_matrix, rmax, float(self._core.skin), float(self._core.range), cause
            )
            if msg is not None:
                raise CellTooSmallError(msg)
        reach = float(self._core.bridge_reach())
        if reach > 4.0 * rmax:
            raise ValueError(
                f"{cause}: the liquid bridges would reach {reach:.4g} m, more than twice the "
                f"largest diameter {2 * rmax:.4g} m: far past the pendular regime the bridge "
                "laws describe"
            )

    def set_suction(self, suction: float) -> None:
        """Change the uniform suction [Pa] of a suction-controlled scene (between runs). The
        same checks as :meth:`wet` (table domain, reach of the bridges); a refused suction
        leaves the scene unchanged."""
        water = getattr(self, "water", None)
        if water is None or water.control != "suction":
            raise ValueError("set_suction: the scene has no suction-controlled liquid")
        s = v.finite("suction", suction)
        if s < 0:
            raise ValueError(f"suction must be >= 0, got {s}")
        self._check_table_domain(water, s)
        old = float(self._core.suction)
        self._core.suction = s
        try:
            self._check_reach("suction")
        except ValueError:
            self._core.suction = old
            raise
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
