"""Thread-count control for the compiled kernels (OpenMP)."""

from __future__ import annotations

import contextlib

from . import _core
from . import _validate as _v

__all__ = ["get_num_threads", "set_num_threads", "num_threads"]

#: Most threads :func:`set_num_threads` takes (OpenMP counts threads in a C int).
MAX_THREADS = 2**31 - 1


def get_num_threads() -> int:
    """Number of threads the kernels use."""
    return int(_core.get_num_threads())


def set_num_threads(n: int) -> None:
    """Set the number of threads the kernels use (process-wide): ``n`` a whole number in
    [1, 2**31 - 1] (OpenMP's C int); a bool, a string or a fraction is refused.

    Results are bit-identical run to run for a given input, seed and thread count; the force
    accumulation is also independent of the thread count (fixed summation order).

    On cores shared with other busy processes, give wetdem fewer threads than cores, or set
    ``OMP_WAIT_POLICY=passive`` before Python starts: by default OpenMP's waiting threads
    spin, on the core that the working one needs. On a 2-core machine with one other busy
    process, a 10 000-sphere dry step took 2.9-3.5 ms on two threads and 1.5-1.6 ms on one;
    with the passive policy, 1.5-1.7 ms on two (benchmarks/RESULTS.md, stop 18).
    """
    n = _v.whole("n", n, minimum=1, maximum=MAX_THREADS)
    _core.set_num_threads(n)


@contextlib.contextmanager
def num_threads(n: int):
    """Context manager: ``with wetdem.num_threads(2): scene.run(1000)``."""
    old = get_num_threads()
    set_num_threads(n)
    try:
        yield
    finally:
        set_num_threads(old)
