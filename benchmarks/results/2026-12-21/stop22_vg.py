"""callgrind driver of stop 22: 10 (or argv[2]) instrumented steps after a 100-step warm-up.

valgrind --tool=callgrind --cache-sim=yes --instr-atstart=no python3.11 stop22_vg.py dry10k 10
(run from a directory where the installed wetdem, not the source tree, is imported; the path
below assumes the repository at /work/main)
"""

import os
import subprocess
import sys

sys.path.insert(0, "/work/main/benchmarks")
import bench_kernel as bk  # noqa: E402

import wetdem as wd  # noqa: E402


def callgrind(switch):
    cmd = ["callgrind_control", "-i", switch, str(os.getpid())]
    subprocess.run(cmd, check=True, capture_output=True)


name, steps = sys.argv[1], int(sys.argv[2])
s = bk.prepare(name)
with wd.num_threads(1):
    s._core.run(100)  # warm-up, not instrumented: rebuild, bridges and slots formed
    callgrind("on")
    s._core.run(steps)
    callgrind("off")
print("done", s._core.rebuilds)
