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


def count(name: str, value, *, minimum: int = 0, maximum: int | None = None) -> int:
    """A whole number >= ``minimum`` (and <= ``maximum``): an int, or a float with no fraction;
    not a bool (``run(True)`` is a mistake, not one step), nor a string (refused, not
    converted)."""
    if isinstance(value, (bool, np.bool_, str, bytes, bytearray)):
        raise TypeError(f"{name} must be a whole number, got {value!r}")
    if isinstance(value, (int, np.integer)):
        v = int(value)
    else:
        try:
            f = float(value)
        except (TypeError, ValueError):
            raise TypeError(f"{name} must be a whole number, got {value!r}") from None
        if not math.isfinite(f) or f != math.floor(f):
            raise ValueError(f"{name} must be a whole number, got {value!r}")
        v = int(f)
    if v < minimum:
        raise ValueError(f"{name} must be >= {minimum}, got {v}")
    if maximum is not None and v > maximum:
        raise ValueError(f"{name} must be <= {maximum}, got {v}")
    return v


def flag(name: str, value) -> bool:
    """A boolean: True/False (or numpy bools); not a string such as 'no'."""
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    raise TypeError(f"{name} must be True or False, got {value!r}")


# ---------------------------------------------------------------- strict variants
# The validators above convert with float(), so they take strings such as "1e3" (and bools);
# those below refuse any value that is not already a number (or an index, or a path...).
_NOT_NUMBERS = (str, bytes, bytearray, bool, np.bool_)


def real(name: str, value) -> float:
    """A real scalar (NaN and inf included: check them with the validators above): an int, a
    float or a numpy scalar (or 0-d array) of one; not a string, a bool, None, a complex
    number or an array of several values (TypeError naming ``name``)."""
    if (
        value is None
        or isinstance(value, _NOT_NUMBERS)
        or isinstance(value, (complex, np.complexfloating))
    ):
        raise TypeError(f"{name} must be a number, got {value!r}")
    if isinstance(value, np.ndarray):
        if value.ndim != 0 or value.dtype.kind not in "iuf":
            raise TypeError(
                f"{name} must be a number (a scalar), got an array of shape {value.shape}"
            )
        value = value[()]
    try:
        return float(value)
    except (TypeError, ValueError):
        raise TypeError(f"{name} must be a number, got {value!r}") from None


def number(name: str, value) -> float:
    """A finite :func:`real`."""
    v = real(name, value)
    if not math.isfinite(v):
        raise ValueError(f"{name} must be finite, got {v}")
    return v


def whole(name: str, value, *, minimum: int = 0, maximum: int | None = None) -> int:
    """:func:`count`, and not a string (``"10"`` is refused, not converted); every message
    reads ``"{name} must be a whole number >= {minimum}[ and <= {maximum}], got ..."``."""
    bound = f">= {minimum}" + ("" if maximum is None else f" and <= {maximum}")
    if value is None or isinstance(value, (str, bytes, bytearray, bool, np.bool_)):
        raise TypeError(f"{name} must be a whole number {bound}, got {value!r}")
    try:
        return count(name, value, minimum=minimum, maximum=maximum)
    except ValueError:
        raise ValueError(f"{name} must be a whole number {bound}, got {value!r}") from None
    except TypeError:
        raise TypeError(f"{name} must be a whole number {bound}, got {value!r}") from None


def axis(name: str, value) -> int:
    """An axis index 0, 1 or 2 (an int; not a bool, a float or a string)."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)):
        raise TypeError(f"{name} must be 0, 1 or 2 (an int), got {value!r}")
    if value not in (0, 1, 2):
        raise ValueError(f"{name} must be 0, 1 or 2, got {value!r}")
    return int(value)


def choice(name: str, value, choices):
    """``value`` if it is one of ``choices`` (compared with ==; an unhashable or foreign value
    is refused with a ValueError naming ``name``, never a TypeError of the comparison)."""
    ok = False
    for c in choices:
        if type(value) is type(c) or (isinstance(value, str) and isinstance(c, str)):
            try:
                ok = bool(value == c)
            except Exception:  # noqa: BLE001 - arrays and odd objects: not a match
                ok = False
        elif value is None and c is None:
            ok = True
        if ok:
            return c
    raise ValueError(f"{name} must be one of {list(choices)}, got {value!r}")


def seed(name: str, value):
    """A random seed: None, an int >= 0 (not a bool) or a ``numpy.random.Generator``;
    returned unchanged (ints as int)."""
    if value is None or isinstance(value, np.random.Generator):
        return value
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)):
        raise TypeError(
            f"{name} must be None, an int >= 0 or a numpy.random.Generator, got {value!r}"
        )
    if value < 0:
        raise ValueError(f"{name} must be >= 0, got {value!r}")
    return int(value)


def rng(name: str, value) -> np.random.Generator:
    """A ``numpy.random.Generator`` from :func:`seed`'s inputs."""
    value = seed(name, value)
    return value if isinstance(value, np.random.Generator) else np.random.default_rng(value)


def path(name: str, value):
    """A file path: a str or an ``os.PathLike`` (returned as ``pathlib.Path``)."""
    import os
    from pathlib import Path

    if not isinstance(value, (str, os.PathLike)):
        raise TypeError(f"{name} must be a str or os.PathLike, got {type(value).__name__}")
    return Path(value)
