"""Input validation at the Python edge: the compiled core trusts what passes here."""

from __future__ import annotations

import math

import numpy as np


def positive(name: str, value, *, allow_zero: bool = False) -> float:
    """A finite scalar > 0 (or >= 0 with ``allow_zero``)."""
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise TypeError(f"{name} must be a number, got {value!r}") from None
    if not math.isfinite(v):
        raise ValueError(f"{name} must be finite, got {v}")
    if v < 0 or (v == 0 and not allow_zero):
        bound = ">= 0" if allow_zero else "> 0"
        raise ValueError(f"{name} must be {bound}, got {v}")
    return v


def in_range(name: str, value, lo: float, hi: float, *, hi_open: bool = False) -> float:
    """A finite scalar in [lo, hi] (or [lo, hi) with ``hi_open``)."""
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise TypeError(f"{name} must be a number, got {value!r}") from None
    if not math.isfinite(v) or v < lo or v > hi or (hi_open and v == hi):
        br = ")" if hi_open else "]"
        raise ValueError(f"{name} must be in [{lo}, {hi}{br}, got {v}")
    return v


def finite(name: str, value) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise TypeError(f"{name} must be a number, got {value!r}") from None
    if not math.isfinite(v):
        raise ValueError(f"{name} must be finite, got {v}")
    return v


def array(name: str, value, shape: tuple) -> np.ndarray:
    """A finite float64 C-contiguous array of the given shape (-1 = any length)."""
    try:
        a = np.ascontiguousarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise TypeError(f"{name} must be an array of numbers") from None
    ok = a.ndim == len(shape) and all(s in (-1, d) for s, d in zip(shape, a.shape))
    if not ok:
        want = "(" + ", ".join("N" if s == -1 else str(s) for s in shape) + ")"
        raise ValueError(f"{name} must have shape {want}, got {a.shape}")
    if not np.all(np.isfinite(a)):
        bad = np.argwhere(~np.isfinite(a))[0]
        raise ValueError(f"{name} contains a non-finite value (NaN or inf) at index {tuple(bad)}")
    return a
