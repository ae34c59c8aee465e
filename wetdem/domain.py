"""Simulation domains: a periodic cell or a box of six rigid frictionless walls."""

from __future__ import annotations

import numpy as np

from . import _validate as v

__all__ = ["PeriodicCell", "WallBox"]


class PeriodicCell:
    """Periodic parallelepiped cell with its origin at (0, 0, 0).

    Parameters
    ----------
    size : float, (3,) or (3, 3) array [m]
        Edge length of a cube, the three edge lengths of a box, or the matrix whose *columns*
        are the cell vectors.
    """

    def __init__(self, size):
        a = np.asarray(size, dtype=float)
        if a.ndim == 0:
            h = np.eye(3) * v.positive("size", a)
        elif a.shape == (3,):
            for k in range(3):
                v.positive(f"size[{k}]", a[k])
            h = np.diag(a)
        elif a.shape == (3, 3):
            h = v.array("size", a, (3, 3))
            with np.errstate(over="ignore", invalid="ignore"):
                degenerate = abs(float(np.linalg.det(h))) <= 1e-300
            if degenerate:
                raise ValueError("size: the cell vectors are degenerate (zero cell volume)")
        else:
            raise ValueError(f"size must be a scalar, (3,) or (3, 3), got shape {a.shape}")
        with np.errstate(over="ignore", invalid="ignore"):
            det = float(np.linalg.det(h))
        if not np.isfinite(det):
            raise ValueError(f"size: the cell volume overflows a double (det h = {det})")
        if det <= 0:
            raise ValueError("size: the cell vectors must form a right-handed set (det > 0)")
        self.matrix = np.array(h)

    @property
    def volume(self) -> float:
        """Cell volume [m^3]."""
        return float(np.linalg.det(self.matrix))

    def fractional(self, positions: np.ndarray) -> np.ndarray:
        """Fractional coordinates ``h^-1 x`` of positions ``(N, 3)``."""
        return np.linalg.solve(self.matrix, np.asarray(positions, dtype=float).T).T

    def __repr__(self) -> str:
        return f"PeriodicCell({np.array2string(self.matrix, precision=4)})"


class WallBox:
    """Box of six rigid, frictionless, axis-aligned walls.

    Parameters
    ----------
    lower, upper : (3,) array [m]
        Positions of the lower and upper wall along x, y, z; ``lower < upper``.
    """

    def __init__(self, lower, upper):
        lo = v.array("lower", lower, (3,))
        hi = v.array("upper", upper, (3,))
        for k in range(3):
            if not lo[k] < hi[k]:
                raise ValueError(
                    f"walls overlap along axis {k}: lower[{k}] = {lo[k]} must be below "
                    f"upper[{k}] = {hi[k]}"
                )
        self.lower, self.upper = lo, hi

    @property
    def volume(self) -> float:
        return float(np.prod(self.upper - self.lower))

    def __repr__(self) -> str:
        return f"WallBox(lower={self.lower.tolist()}, upper={self.upper.tolist()})"
