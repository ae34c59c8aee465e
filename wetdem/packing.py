r"""Packing generation: sphere gases and servo-compacted packings (periodic cell or walls).

* :func:`gas` places non-overlapping spheres at random (random sequential addition, largest
  first) in a cube sized for a requested solid fraction; it is O(N log N): placed spheres
  are kept in size classes (a factor 2 in radius each), each with a k-d tree, so a candidate
  is checked only against the few spheres that can reach it.
* :func:`periodic` and :func:`box` compact such a gas isotropically to a target stress with
  the boundary servo (all three axes), optionally with a lower "compaction friction" (seed
  004: friction 0 during preparation gives a dense sample, 0.1 and 0.9 looser ones; seed
  001: suction during compaction gives a loose one), then restore the material's friction
  and re-equilibrate. They return the :class:`~wetdem.Scene` and a :class:`PackingReport`.

Convergence criterion (both stages): every controlled normal stress within ``stress_tol``
(1 %) of the target and the unbalanced force ratio below ``tolerance``.
"""

from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree

from . import _validate as v
from .domain import PeriodicCell, WallBox
from .materials import Material
from .scene import Scene
from .water import Water

__all__ = ["gas", "periodic", "box", "PackingReport", "ConvergenceError"]


class ConvergenceError(RuntimeError):
    """The compaction did not reach the target within ``max_steps``; ``.scene`` and
    ``.report`` hold the state reached."""

    def __init__(self, message, scene=None, report=None):
        super().__init__(message)
        self.scene, self.report = scene, report


# ====================================================================== gas
def _clear_of(x, r, y, ry, edge):
    """(m,) True where sphere (x_k, r_k) overlaps none of the spheres (y, ry); edge: period."""
    if len(x) * len(y) <= 2_000_000:
        d = y[None, :, :] - x[:, None, :]
        if edge is not None:
            d -= edge * np.round(d / edge)
        return ~np.any(np.einsum("kij,kij->ki", d, d) < (r[:, None] + ry[None, :]) ** 2, axis=1)
    ok = np.ones(len(x), bool)
    t, u = cKDTree(x, boxsize=edge), cKDTree(y, boxsize=edge)
    m = u.sparse_distance_matrix(t, ry.max() + r.max(), output_type="ndarray")
    ok[m["j"][m["v"] < ry[m["i"]] + r[m["j"]]]] = False
    return ok


def _diameters(n, psd, rng):
    if not hasattr(psd, "sample"):
        raise TypeError(f"psd must be a wetdem.psd distribution, got {type(psd).__name__}")
    d = np.asarray(psd.sample(n, rng), dtype=float)
    if d.shape != (n,) or not np.all(np.isfinite(d)) or np.any(d <= 0):
        raise ValueError("psd: sample() must return (n,) finite diameters > 0")
    return d


def gas(
    n: int,
    psd,
    *,
    domain: str = "periodic",
    solid_fraction: float = 0.2,
    seed=None,
    max_attempts: int = 20000,
):
    r"""``n`` non-overlapping spheres drawn from ``psd``, at random in a cube.

    The cube edge is :math:`L = (\sum_i \tfrac{4}{3}\pi r_i^3 / \phi)^{1/3}` for the requested
    ``solid_fraction`` :math:`\phi`. Spheres are placed largest first, in batches: each
    candidate centre is drawn uniformly (``"periodic"``: in [0, L)^3, minimum-image distances;
    ``"box"``: in [r, L - r]^3 so that it lies wholly inside the walls), rejected if it
    overlaps a placed sphere (:math:`|x_i - x_j| < r_i + r_j`) or an earlier candidate of its
    batch, and redrawn (at most ``max_attempts`` rounds).

    Parameters
    ----------
    n : int
        Number of spheres, a whole number >= 1.
    psd : a :mod:`wetdem.psd` distribution
        Diameters [m] are ``psd.sample(n, rng)``.
    domain : {"periodic", "box"}
    solid_fraction : float
        Solid volume over cube volume, in [0.01, 0.3] (random sequential addition jams near
        0.38 for equal spheres).
    seed : int >= 0, Generator or None
        Same seed, same bits.
    max_attempts : int
        Rounds of candidate draws per batch before giving up (RuntimeError), a whole
        number >= 1.

    Returns
    -------
    positions : (n, 3) array [m]
        In Z-order of the centres (:func:`spatial_order`): neighbours in space are near in
        memory, which the force loop reads faster.
    radii : (n,) array [m]
    domain : PeriodicCell(L) or WallBox((0, 0, 0), (L, L, L))
    """
    n = v.whole("n", n, minimum=1)
    if not isinstance(domain, str) or domain not in ("periodic", "box"):
        raise ValueError(f"domain must be 'periodic' or 'box', got {domain!r}")
    phi = v.in_range("solid_fraction", v.real("solid_fraction", solid_fraction), 0.01, 0.3)
    max_attempts = v.whole("max_attempts", max_attempts, minimum=1)
    rng = v.rng("seed", seed)
    radii = 0.5 * _diameters(n, psd, rng)
    order = np.argsort(-radii, kind="stable")
    r_sorted = radii[order]
    edge = float((np.sum(4.0 / 3.0 * np.pi * r_sorted**3) / phi) ** (1.0 / 3.0))
    periodic = domain == "periodic"
    # (4 pi / (3 phi))^(1/3) r_max > 2 r_max for phi <= 0.3: the largest sphere always fits

    pos = np.empty((n, 3))
    # size classes: [r_max / 2^(c+1), r_max / 2^c)
    cls = np.floor(np.log2(r_sorted[0] / r_sorted)).astype(int)
    classes: dict[int, list] = {}  # class -> [indices placed, tree, r_max of class]
    box = edge if periodic else None

    def free(x, r):
        """Candidates (m, 3) of radii (m,) that overlap no placed sphere."""
        ok = np.ones(len(x), bool)
        if not classes:
            return ok
        t = cKDTree(x, boxsize=box)
        for idx, tree, rmax in classes.values():
            m = tree.sparse_distance_matrix(t, rmax + r.max(), output_type="ndarray")
            if len(m):
                hit = m["v"] < r_sorted[idx[m["i"]]] + r[m["j"]]
                ok[m["j"][hit]] = False
        return ok

    top = np.nextafter(edge, 0.0)  # keep periodic centres in [0, L)
    placed = 0
    while placed < n:
        # batch: at most a quarter more than what is placed, and within one size class
        c = cls[placed]
        end = min(n, placed + max(64, placed // 4))
        end = placed + int(np.searchsorted(cls[placed:end], c, side="right"))
        todo = np.arange(placed, end)
        for _ in range(max_attempts):
            # several candidate centres per sphere when few are left (the last ones of a
            # dense batch find a hole after many draws): k per sphere, first free one wins
            k = max(1, min(64, 4096 // len(todo)))
            who = np.repeat(todo, k)
            r = r_sorted[who]
            if periodic:
                x = np.minimum(rng.random((len(who), 3)) * edge, top)
            else:
                x = r[:, None] + rng.random((len(who), 3)) * (edge - 2 * r[:, None])
            ok = free(x, r)
            # spheres of this batch placed in earlier rounds (not yet in the class trees)
            done = np.setdiff1d(np.arange(placed, end), todo, assume_unique=True)
            if len(done) and ok.any():
                sel = np.flatnonzero(ok)
                ok[sel] = _clear_of(x[sel], r[sel], pos[done], r_sorted[done], box)
            # first free candidate of each sphere
            okm = ok.reshape(len(todo), k)
            has = okm.any(axis=1)
            first = np.argmax(okm, axis=1)
            cand = np.flatnonzero(has) * k + first[has]
            chosen = np.zeros(len(todo), bool)
            chosen[has] = True
            # conflicts between spheres of this round: drop the later of each overlapping pair
            if len(cand) > 1:
                t = cKDTree(x[cand], boxsize=box)
                m = t.sparse_distance_matrix(t, 2 * r[cand].max(), output_type="ndarray")
                ia, ib = m["i"], m["j"]
                hit = (ia < ib) & (m["v"] < r[cand[ia]] + r[cand[ib]])
                keep = np.ones(len(cand), bool)
                keep[ib[hit]] = False
                chosen[np.flatnonzero(has)[~keep]] = False
                cand = cand[keep]
            pos[todo[chosen]] = x[cand]
            todo = todo[~chosen]
            if len(todo) == 0:
                break
        else:
            raise RuntimeError(
                f"gas: could not place {len(todo)} spheres in {max_attempts} attempts; "
                "lower solid_fraction"
            )
        entry = classes.get(c)
        idx = np.arange(placed, end) if entry is None else np.r_[entry[0], np.arange(placed, end)]
        classes[c] = [idx, cKDTree(pos[idx], boxsize=box), float(r_sorted[idx].max())]
        placed = end

    dom = PeriodicCell(edge) if periodic else WallBox([0.0, 0.0, 0.0], [edge] * 3)
    perm = spatial_order(pos, dom)
    return pos[perm], r_sorted[perm], dom


def spatial_order(positions, domain) -> np.ndarray:
    r"""Permutation that puts particles in Z-order (Morton order) of their centres.

    Neighbours in space then sit near each other in memory, and the force loop, which reads
    the two particles of each pair, misses the cache less: on a dense 10 000-sphere periodic
    packing (linear law, one thread) the dry step is about 10 % faster than in random order,
    and the gain grows with the number of particles. The physics does not depend on the
    order; the bits do (forces are summed in particle order), so reorder before a run, not
    in the middle of one. :func:`gas`, hence every packing of this module, returns its
    spheres in this order.

    Parameters
    ----------
    positions : (n, 3) array [m]
    domain : PeriodicCell or WallBox
        Cell (fractional coordinates, wrapped into [0, 1)) or box (its bounds) that the order
        is taken in.

    Returns
    -------
    (n,) int array: ``positions[perm]`` is in Z-order (10 bits per axis; ties keep their
    order).
    """
    x = v.array("positions", positions, (-1, 3))
    if isinstance(domain, PeriodicCell):
        f = x @ np.linalg.inv(np.asarray(domain.matrix, float)).T
        f -= np.floor(f)
    elif isinstance(domain, WallBox):
        lo, hi = domain.lower, domain.upper
        f = (x - lo) / np.where(hi > lo, hi - lo, 1.0)
    else:
        raise TypeError(f"domain must be a PeriodicCell or WallBox, got {type(domain).__name__}")
    bits = 10
    q = np.clip((f * (1 << bits)).astype(np.int64), 0, (1 << bits) - 1)
    code = np.zeros(len(q), np.int64)
    for b in range(bits):
        for k in range(3):
            code |= ((q[:, k] >> b) & 1) << (3 * b + k)
    return np.argsort(code, kind="stable")


# ====================================================================== compaction
@dataclass(frozen=True)
class PackingReport:
    r"""State of a compacted packing.

    Attributes
    ----------
    porosity : float
        :math:`n = 1 - V_s / V` (overlaps neglected) [-].
    void_ratio : float
        :math:`e = n / (1 - n)` [-].
    solid_fraction : float
        :math:`1 - n` [-].
    coordination : float
        :math:`Z = 2 C / N`, all contacts [-].
    mechanical_coordination : float
        :math:`Z_m = 2 C_r / (N - N_r)` without rattlers (< 2 contacts, iterated;
        :func:`wetdem.analysis.mechanical_coordination`) [-].
    rattler_fraction : float
        :math:`N_r / N` [-].
    stress : (3,) array
        Controlled normal stresses at the end [Pa] (Love stress diagonal in a periodic cell,
        wall stresses in a box), compression positive.
    unbalanced_force_ratio : float
    steps : int
        Time steps, both stages.
    steps_compaction : int
        Time steps of the first stage (with the compaction friction).
    seconds : float
        Wall-clock time of the compaction [s] (the gas included).
    compaction_friction : float or None
        Friction angle used in the first stage [rad].
    """

    porosity: float
    void_ratio: float
    solid_fraction: float
    coordination: float
    mechanical_coordination: float
    rattler_fraction: float
    stress: np.ndarray
    unbalanced_force_ratio: float
    steps: int
    steps_compaction: int
    seconds: float
    compaction_friction: float | None

    def as_dict(self) -> dict:
        return dataclasses.asdict(self)


def _measured(scene):
    return np.diag(scene.stress()) if scene.periodic else scene.wall_stress()


def _equilibrate(scene, stress, tolerance, stress_tol, max_steps, chunk, bar):
    """Run until every controlled stress is within stress_tol of the target and the unbalanced
    force ratio is below tolerance. Returns (converged, steps)."""
    done = 0
    chunk = max(1, int(chunk))  # chunk >= 1 (checked by _compacted): done grows every pass
    while done < max_steps:
        k = max(1, min(chunk, max_steps - done))
        scene.run(k)
        done += k
        s = _measured(scene)
        err = float(np.max(np.abs(s / stress - 1.0)))
        ufr = scene.unbalanced_force_ratio()
        if bar is not None:
            bar.update(k)
            bar.set_postfix(stress_error=f"{err:.2e}", unbalanced=f"{ufr:.2e}")
        if err < stress_tol and ufr < tolerance:
            return True, done
    return False, done


_KAPPA_REF = 2500.0  # stiffness number where the servo rates were measured (tests/conftest.py)


def _stiffness_number(scene, stress):
    r"""Contact stiffness number :math:`\kappa = k_c / (\sigma^* \bar d)` [-].

    :math:`k_c` is the normal stiffness of two spheres of the mean diameter :math:`\bar d`
    (linear: :math:`Y \bar d / 2`; Hertz: :math:`2 E^* \sqrt{R^* \delta}` at the force
    :math:`\sigma^* \bar d^2`). The servo's loop gain is proportional to kappa.
    """
    d = 2.0 * float(np.mean(scene.radii))
    mat = scene.material
    if mat.law == "linear":
        k = mat.young * d / 2.0
    else:
        r_eff, e_eff = d / 4.0, mat.effective_modulus
        delta = (3.0 * stress * d * d / (4.0 * e_eff * math.sqrt(r_eff))) ** (2.0 / 3.0)
        k = 2.0 * e_eff * math.sqrt(r_eff * delta)
    return k / (stress * d)


_SIZE_REF = 2.0  # d_mass / d_min up to which the servo rates were measured (dmax/dmin = 3)


def _size_factor(scene):
    r""":math:`\min(1, 2\,d_{min} / d_m)`, :math:`d_m = \sum d^4 / \sum d^3` the mass-weighted
    mean diameter: the time step follows the smallest spheres, the packing's response the ones
    that carry the mass (linear contacts: :math:`t_c \propto d`). Wide size spans need the rates
    per step lowered by that ratio: at S = 0.9 (dmax/dmin = 19, d_m / d_min = 9.7) the
    uncorrected servo left 2000 spheres at 13 kPa for a 10 kPa target after 200 000 steps."""
    d = 2.0 * np.asarray(scene.radii, float)
    return min(1.0, _SIZE_REF * float(d.min()) / float(np.sum(d**4) / np.sum(d**3)))


def _rates(scene, stress):
    """Servo (gain, max_rate) [1/s] for this scene and target; see periodic() and box()."""
    dt = scene.timestep
    scale = min(1.0, _KAPPA_REF / _stiffness_number(scene, stress)) * _size_factor(scene)
    if scene.periodic:  # the cell follows the Love stress: fast and stable (tests/conftest.py)
        rate = 0.5 / (1000 * dt)
    else:  # walls answer to the wall forces through the grains: a gentler servo is stable
        rate = 0.05 / (2000 * dt)
    return scale * rate, scale * rate


def _servo(scene, stress):
    gain, max_rate = _rates(scene, stress)
    for k in range(3):
        scene.set_stress_target(k, stress, gain=gain, max_rate=max_rate)


def _approach(scene, stress, max_steps, chunk, bar):
    """Walls only: close the box at a constant strain rate (0.5 / (1000 dt)) while the wall
    stress is below 10 % of the target, then hand over to the servo. Returns the steps."""
    rate = 0.5 / (1000 * scene.timestep) * min(1.0, _KAPPA_REF / _stiffness_number(scene, stress))
    scene.set_strain_rate([rate] * 3)
    done = 0
    small = max(1, int(chunk) // 10)
    while done < max_steps and np.min(scene.wall_stress()) < 0.1 * stress:
        k = max(1, min(small, max_steps - done))
        scene.run(k)
        done += k
        if bar is not None:
            bar.update(k)
    scene.set_strain_rate([0.0] * 3)
    return done


def _compacted(
    walls,
    n,
    psd,
    material,
    *,
    stress,
    compaction_friction,
    seed,
    water,
    damping,
    tolerance,
    stress_tol,
    max_steps,
    progress,
    solid_fraction,
    chunk,
    scene_kwargs,
):
    t0 = time.perf_counter()
    if not isinstance(material, Material):
        raise TypeError(f"material must be a wetdem.Material, got {type(material).__name__}")
    stress = v.positive("stress", v.real("stress", stress))
    tolerance = v.positive("tolerance", v.real("tolerance", tolerance))
    stress_tol = v.positive("stress_tol", v.real("stress_tol", stress_tol))
    max_steps = v.whole("max_steps", max_steps, minimum=1)
    chunk = v.whole("chunk", chunk, minimum=1)
    progress = v.flag("progress", progress)
    if water is not None and not isinstance(water, Water):
        raise TypeError(f"water must be a wetdem.Water or None, got {type(water).__name__}")
    prep = material
    if compaction_friction is not None:
        cf = v.in_range(
            "compaction_friction",
            v.real("compaction_friction", compaction_friction),
            0.0,
            math.pi / 2,
            hi_open=True,
        )
        prep = dataclasses.replace(material, friction_angle=cf)
    seed = v.seed("seed", seed)
    pos, r, dom = gas(
        n, psd, domain="box" if walls else "periodic", solid_fraction=solid_fraction, seed=seed
    )
    scene = Scene(pos, r, prep, dom, local_damping=damping, **scene_kwargs)
    if water is not None:
        scene.wet(water)

    bar = None
    if progress:
        from tqdm.auto import tqdm

        bar = tqdm(total=max_steps, unit="step", desc="compaction")
    try:
        used = _approach(scene, stress, max_steps, chunk, bar) if walls else 0
        _servo(scene, stress)
        ok, k = _equilibrate(scene, stress, tolerance, stress_tol, max_steps - used, chunk, bar)
        used += k
        first = used
        if ok and compaction_friction is not None:
            scene.set_material(material)
            ok, k = _equilibrate(scene, stress, tolerance, stress_tol, max_steps - used, chunk, bar)
            used += k
    finally:
        if bar is not None:
            bar.close()

    from . import analysis

    coord = analysis.scene_coordination(scene)
    por = scene.porosity()
    report = PackingReport(
        porosity=por,
        void_ratio=por / (1.0 - por),
        solid_fraction=1.0 - por,
        coordination=scene.coordination_number(),
        mechanical_coordination=float(coord["z_mechanical"]),
        rattler_fraction=float(coord["rattler_fraction"]),
        stress=_measured(scene),
        unbalanced_force_ratio=scene.unbalanced_force_ratio(),
        steps=used,
        steps_compaction=first,
        seconds=time.perf_counter() - t0,
        compaction_friction=None if compaction_friction is None else float(compaction_friction),
    )
    if not ok:
        raise ConvergenceError(
            f"compaction did not converge in {max_steps} steps: stresses {report.stress} Pa "
            f"(target {stress} Pa), unbalanced force ratio {report.unbalanced_force_ratio:.3g}",
            scene,
            report,
        )
    return scene, report


_DOC_PARAMS = r"""
    Parameters
    ----------
    n : int
        Number of spheres, a whole number >= 1.
    psd : a :mod:`wetdem.psd` distribution
        Sphere diameters [m].
    material : Material
        The grains; its friction is the one of the returned scene.
    stress : float
        Isotropic target stress [Pa], > 0, compression positive (keyword).
    compaction_friction : float, optional
        Friction angle [rad] in [0, pi/2) during compaction (seed 004: 0 for a dense sample,
        larger values for looser ones); then the material's friction is restored and the sample
        re-equilibrated at the target stress. None: compact with the material's friction.
    seed : int >= 0, Generator or None
        Gas seed; same seed, same bits (the core's force sums are thread-count independent).
    water : Water, optional
        Liquid added to the gas before compaction (seed 001: suction during compaction gives
        loose samples); it stays in the returned scene.
    damping : float
        Cundall's local damping [-] during compaction (kept in the scene).
    tolerance : float
        Unbalanced force ratio to reach [-], > 0.
    stress_tol : float
        Relative stress error to reach on each axis [-] (1 %), > 0.
    max_steps : int
        Step budget of the whole compaction, a whole number >= 1; :class:`ConvergenceError`
        past it (it bounds the steps whatever ``chunk`` is).
    progress : bool
        tqdm progress bar (True or False).
    solid_fraction : float
        Solid fraction of the initial gas [-] (:func:`gas`).
    chunk : int
        Steps between convergence checks, a whole number >= 1.
    **scene_kwargs
        Passed to :class:`~wetdem.Scene` (``timestep``, ``skin``, ``interaction_range``...).

    Returns
    -------
    scene : Scene
    report : PackingReport
"""


def periodic(
    n: int,
    psd,
    material: Material,
    *,
    stress: float,
    compaction_friction: float | None = None,
    seed=None,
    water: Water | None = None,
    damping: float = 0.2,
    tolerance: float = 1e-3,
    stress_tol: float = 0.01,
    max_steps: int = 500_000,
    progress: bool = False,
    solid_fraction: float = 0.2,
    chunk: int = 1000,
    **scene_kwargs,
):
    return _compacted(
        False,
        n,
        psd,
        material,
        stress=stress,
        compaction_friction=compaction_friction,
        seed=seed,
        water=water,
        damping=damping,
        tolerance=tolerance,
        stress_tol=stress_tol,
        max_steps=max_steps,
        progress=progress,
        solid_fraction=solid_fraction,
        chunk=chunk,
        scene_kwargs=scene_kwargs,
    )


def box(
    n: int,
    psd,
    material: Material,
    *,
    stress: float,
    compaction_friction: float | None = None,
    seed=None,
    water: Water | None = None,
    damping: float = 0.2,
    tolerance: float = 1e-3,
    stress_tol: float = 0.01,
    max_steps: int = 1_000_000,
    progress: bool = False,
    solid_fraction: float = 0.2,
    chunk: int = 1000,
    **scene_kwargs,
):
    return _compacted(
        True,
        n,
        psd,
        material,
        stress=stress,
        compaction_friction=compaction_friction,
        seed=seed,
        water=water,
        damping=damping,
        tolerance=tolerance,
        stress_tol=stress_tol,
        max_steps=max_steps,
        progress=progress,
        solid_fraction=solid_fraction,
        chunk=chunk,
        scene_kwargs=scene_kwargs,
    )


periodic.__doc__ = (
    r"""Compacted periodic packing at an isotropic ``stress``.

    A gas (:func:`gas`, periodic) is compacted by the cell servo on all three axes, strain
    rate :math:`\dot\varepsilon = \mathrm{clip}(g\,(\sigma^* - \sigma)/\sigma^*, \pm\dot
    \varepsilon_{max})` with :math:`g = \dot\varepsilon_{max} = 0.5\,c / (1000\,\Delta t)`
    (at most 5e-4 strain per step). :math:`c = \min(1, 2500/\kappa)` with the stiffness number
    :math:`\kappa = k_c / (\sigma^* \bar d)` (:math:`k_c` the normal stiffness of two spheres
    of the mean diameter at the force :math:`\sigma^* \bar d^2`): the loop gain grows with
    kappa, and 2500 is where these rates were measured (Y = 50 MPa, 2 mm, 10 kPa); at
    kappa = 25 000 (1 kPa) the uncorrected rates left the stress at 2.5-3 kPa after 200 000
    steps. Wide size distributions also scale c by :math:`\min(1, 2\,d_{min}/d_m)`
    (:math:`d_m = \sum d^4/\sum d^3`; 1 up to dmax/dmin = 3 uniform by mass): the step
    follows the smallest spheres, the response the heavy ones. Runs until every diagonal Love
    stress is within ``stress_tol`` of the target and the unbalanced force ratio is below
    ``tolerance``; with a ``compaction_friction`` this is done twice (compaction friction,
    then the material's).
    """
    + _DOC_PARAMS
)
box.__doc__ = (
    r"""Compacted packing in a box of six frictionless walls at an isotropic ``stress``.

    A gas (:func:`gas`, box) is first closed at a constant strain rate
    :math:`0.5\,c / (1000\,\Delta t)` until the smallest wall stress reaches 10 % of the
    target, then each axis is servo-controlled on its wall stress with
    :math:`g = \dot\varepsilon_{max} = 0.05\,c / (2000\,\Delta t)` (c as in :func:`periodic`;
    the cell's faster settings make the walls oscillate; g = 1 1/s is stable but needed ~5
    times more steps on 300 spheres) until every wall stress is within ``stress_tol`` of the
    target and the unbalanced force ratio is below ``tolerance``; with a
    ``compaction_friction`` this is done twice (compaction friction, then the material's).
    """
    + _DOC_PARAMS
)
