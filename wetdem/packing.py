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
        Number of spheres (>= 1).
    psd : a :mod:`wetdem.psd` distribution
        Diameters [m] are ``psd.sample(n, rng)``.
    domain : {"periodic", "box"}
    solid_fraction : float
        Solid volume over cube volume, in [0.01, 0.3] (random sequential addition jams near
        0.38 for equal spheres).
    seed : int, Generator or None
        Same seed, same bits.

    Returns
    -------
    positions : (n, 3) array [m]
    radii : (n,) array [m]
    domain : PeriodicCell(L) or WallBox((0, 0, 0), (L, L, L))
    """
    if isinstance(n, bool) or int(n) != n or n < 1:
        raise ValueError(f"n must be a whole number >= 1, got {n!r}")
    n = int(n)
    if domain not in ("periodic", "box"):
        raise ValueError(f"domain must be 'periodic' or 'box', got {domain!r}")
    phi = v.in_range("solid_fraction", solid_fraction, 0.01, 0.3)
    rng = np.random.default_rng(seed) if not isinstance(seed, np.random.Generator) else seed
    radii = 0.5 * _diameters(n, psd, rng)
    order = np.argsort(-radii, kind="stable")
    r_sorted = radii[order]
    edge = float((np.sum(4.0 / 3.0 * np.pi * r_sorted**3) / phi) ** (1.0 / 3.0))
    periodic = domain == "periodic"
    if periodic and 2 * r_sorted[0] >= edge:
        raise ValueError("psd: the largest sphere does not fit in the cell; increase n")
    if not periodic and 2 * r_sorted[0] >= edge:
        raise ValueError("psd: the largest sphere does not fit in the box; increase n")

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

    perm = rng.permutation(n)
    dom = PeriodicCell(edge) if periodic else WallBox([0.0, 0.0, 0.0], [edge] * 3)
    return pos[perm], r_sorted[perm], dom
