"""Stop 25: time and peak memory of the exact stability limit on a benchmark scene.

python stop25_spectral.py wet100k [--assembled]

Prints VmHWM before and after three calls of Scene.critical_timestep("spectral"), and with
--assembled also the limit from K assembled by wetdem.stability.stiffness_matrix (the form
that spectral_timestep used before 2acdd75) and its time. Run from a directory other than the
repository's root, with the wetdem to measure on the path.
"""

import sys
import time
from pathlib import Path

import numpy as np
from scipy.sparse import diags
from scipy.sparse.linalg import eigsh

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))
import bench_kernel as bk  # noqa: E402

from wetdem import stability  # noqa: E402


def hwm_kb():
    for line in open("/proc/self/status"):
        if line.startswith("VmHWM"):
            return int(line.split()[1])
    return 0


def main():
    s = bk.prepare(sys.argv[1], log=lambda *a: None)
    s.run(50)
    h0 = hwm_kb()
    print("VmHWM before [kB]", h0, flush=True)
    for _ in range(3):
        t = time.perf_counter()
        limit = s.critical_timestep("spectral")
        print("spectral", repr(limit), time.perf_counter() - t, flush=True)
    h1 = hwm_kb()
    print("VmHWM after [kB]", h1, "extra per particle [B]", (h1 - h0) * 1024 / s.n, flush=True)
    if "--assembled" in sys.argv:
        t = time.perf_counter()
        k, mass = stability.stiffness_matrix(s)
        sc = diags(1 / np.sqrt(mass))
        a = (sc @ k @ sc).tocsr()
        v0 = np.random.default_rng(0).standard_normal(a.shape[0])
        w2 = eigsh(a, k=1, which="LA", tol=1e-8, v0=v0, return_eigenvectors=False)[0]
        print("assembled", repr(2 / np.sqrt(w2)), time.perf_counter() - t, flush=True)
        print("VmHWM after the assembled K [kB]", hwm_kb(), flush=True)


if __name__ == "__main__":
    main()
