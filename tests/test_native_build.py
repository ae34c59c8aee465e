"""A WETDEM_NATIVE build (-march=native) gives the default build's bits.

Reference: the installed (default, portable) build itself. CMakeLists.txt promises that every
build rounds each product and sum alone (-ffp-contract=off), so that a build tuned for the
machine runs the same simulation bit for bit. Intrinsics escape that flag: where the target has
FMA, Eigen's packet products fuse multiply-adds themselves, and a sheared cell's state hash
differed (benchmarks/RESULTS.md, stop 22). The scene here is a frictional packing under a
general velocity gradient (every off-diagonal term), so the cell's products with positions,
shifts and branches carry non-zero off-diagonals in every step.

Slow: it configures and builds the core with CMake (several minutes); it needs the dev extras
(cmake, pybind11, cmeel-eigen: ``pip install ".[dev]"``) and skips without them.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import wetdem as wd

pytestmark = pytest.mark.slow

ROOT = Path(__file__).resolve().parent.parent

# Prints the state hashes after a run on 1 thread and a further run on 2, and the contacts.
SCENE = r"""
import hashlib, sys
import numpy as np
import wetdem as wd

s = wd.Scene.load(sys.argv[1])
rate = 1e-4 / s.timestep  # 1e-4 strain per step
g = rate * np.array([[-0.4, 1.0, 0.3], [0.2, -0.3, 0.7], [0.5, 0.1, -0.6]])
s.set_velocity_gradient(g)
out = []
for th in (1, 2):
    with wd.num_threads(th):
        s.run(200)
    m = hashlib.sha256()
    for a in (s.positions, s.velocities, s.angular_velocities, s.forces, s.torques, s.stress()):
        m.update(np.ascontiguousarray(a).tobytes())
    out.append(m.hexdigest()[:16])
contacts = int(np.count_nonzero(s.interactions()["in_contact"]))
print(" ".join(out), contacts)
"""


def _run_scene(pythonpath, cwd, packing):
    env = dict(os.environ)
    if pythonpath:
        env["PYTHONPATH"] = str(pythonpath)
    else:
        env.pop("PYTHONPATH", None)
    cmd = [sys.executable, "-c", SCENE, str(packing)]
    out = subprocess.run(cmd, env=env, cwd=cwd, capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    *hashes, contacts = out.stdout.split()
    return hashes, int(contacts)


def test_native_build_gives_the_default_bits(tmp_path):
    cmake = shutil.which("cmake")
    try:
        import cmeel
        import pybind11
    except ImportError:
        cmeel = pybind11 = None
    if cmake is None or pybind11 is None:
        pytest.skip("needs cmake, pybind11 and cmeel-eigen (pip install '.[dev]')")
    build = tmp_path / "build"
    cfg = [
        cmake,
        "-S",
        str(ROOT),
        "-B",
        str(build),
        "-DCMAKE_BUILD_TYPE=Release",
        "-DWETDEM_NATIVE=ON",
        f"-DPython_EXECUTABLE={sys.executable}",
        f"-Dpybind11_DIR={pybind11.get_cmake_dir()}",
        f"-DCMAKE_PREFIX_PATH={cmeel.__path__[0]}.prefix",
    ]
    for cmd in (cfg, [cmake, "--build", str(build), "-j2"]):
        res = subprocess.run(cmd, capture_output=True, text=True)
        assert res.returncode == 0, res.stdout[-3000:] + res.stderr[-3000:]
    flags = (build / "CMakeFiles" / "_core.dir" / "flags.make").read_text()
    assert "-march=native" in flags  # (the option took effect)
    pkg = tmp_path / "pkg"
    shutil.copytree(ROOT / "wetdem", pkg / "wetdem", ignore=shutil.ignore_patterns("_core*"))
    (so,) = build.glob("_core*.so")
    shutil.copy(so, pkg / "wetdem" / so.name)

    # a packing at 10 kPa (friction 30 degrees) of the installed package, read by both
    mat = wd.Material.linear(young=50e6, stiffness_ratio=0.5, friction_angle=np.radians(30))
    scene, _ = wd.packing.periodic(
        300, wd.psd.uniform_by_mass(0.8e-3, 1.2e-3), mat, stress=10e3, seed=2
    )
    packing = tmp_path / "packing.npz"
    scene.save(packing)
    native, contacts = _run_scene(pkg, tmp_path, packing)
    default, contacts_default = _run_scene(None, tmp_path, packing)  # the installed package
    assert contacts > 100 and contacts == contacts_default  # the scene is dense: contacts act
    assert native == default
