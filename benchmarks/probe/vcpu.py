"""How fast this VM's two vCPUs run right now (probe/vcpu_clock.cpp), for the benchmark logs.

The benchmarks' ratios are taken side by side because the machines here are shared; this
says what state the machine was in while they ran. ``probe()`` compiles the probe once with
the system's C++ compiler (``$CXX``, else ``c++`` or ``g++``) into the benchmarks cache, runs it
and returns ``{"alone": [before, after], "together": [thread 0, thread 1]}`` in billions of
dependent integer additions per second (about the clock in GHz on the x86 cores here), or None
when it cannot be built or run. On the AMD EPYC VM of 2026-12-22 a quiet phase read 2.2-2.4
on both vCPUs, alone and together; loaded ones 1.1 on both, or 1.1 on one and 2.3 on the
other for minutes. Until stop 28 the two threads were timed together without warming up
together, so the second vCPU woke from idle inside the timed run: on the Zen 3 VM of that stop
such readings gave 1.5 on each where a warmed run read 2.3-3.2. The logs' "together" figures
before then understate the two vCPUs' joint speed by up to 2x.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
from pathlib import Path

HERE = Path(__file__).resolve().parent


def _binary(cache):
    src = HERE / "vcpu_clock.cpp"
    exe = Path(cache) / "vcpu_clock"
    if exe.exists() and exe.stat().st_mtime >= src.stat().st_mtime:
        return exe
    cxx = shutil.which(os.environ.get("CXX", "c++")) or shutil.which("g++")
    if cxx is None:
        return None
    Path(cache).mkdir(parents=True, exist_ok=True)
    r = subprocess.run(
        [cxx, "-O2", "-fopenmp", str(src), "-o", str(exe)], capture_output=True, text=True
    )
    return exe if r.returncode == 0 else None


def probe(cache, adds=50_000_000):
    """One reading (about 0.15 s at 2 G adds/s): a dict, or None if it cannot be had."""
    exe = _binary(cache)
    if exe is None:
        return None
    try:
        out = subprocess.run([str(exe), str(adds)], capture_output=True, text=True, check=True)
        return json.loads(out.stdout)
    except (OSError, subprocess.CalledProcessError, ValueError):
        return None


def describe(r):
    """One line for a log."""
    if r is None:
        return "vCPU probe: unavailable (not built or not run)"
    (a0, a1), (t0, t1) = r["alone"], r["together"]
    return (
        f"vCPU probe [G dependent adds/s]: alone {a0:.2f}, then both together {t0:.2f} and "
        f"{t1:.2f}, then alone {a1:.2f}"
    )
