"""The nbA notebooks (issue 8) run end to end in their fast mode.

Each notebook ends with an assertion on a physical property (its own reference is named in
the notebook); this test executes the committed .ipynb with WETDEM_FAST=1 through nbclient
and fails on any error, the final assertions included.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

import pytest

nbformat = pytest.importorskip("nbformat")
nbclient = pytest.importorskip("nbclient")

NOTEBOOKS = Path(__file__).resolve().parent.parent / "notebooks"
NAMES = [
    "01_quickstart",
    "02_capillary_laws_atlas",
    "03_water_retention",
    "05_capillary_stress_tensor",
    "09_choose_law",
]


@pytest.fixture(scope="module")
def table_cache(tmp_path_factory):
    """One on-disk cache of the Young-Laplace tables for all the notebooks' kernels, so each
    table is built once per test session rather than once per notebook."""
    return tmp_path_factory.mktemp("yl_tables")


@pytest.mark.parametrize("name", NAMES)
def test_notebook_fast_mode(name, monkeypatch, table_cache):
    # reference: the physical assertion in each notebook's last cell (seeds 000-004 as cited)
    path = NOTEBOOKS / f"{name}.ipynb"
    if not path.exists():
        pytest.fail(f"{path} missing: run python notebooks/src/build.py")
    monkeypatch.setenv("WETDEM_FAST", "1")
    # the kernel ("python3", argv "python") must be this interpreter, with this wetdem
    monkeypatch.setenv("PATH", os.path.dirname(sys.executable) + os.pathsep + os.environ["PATH"])
    monkeypatch.setenv("WETDEM_CACHE_DIR", str(table_cache))
    monkeypatch.setenv("OMP_WAIT_POLICY", os.environ.get("OMP_WAIT_POLICY", "passive"))
    nb = nbformat.read(path, as_version=4)
    client = nbclient.NotebookClient(
        nb, timeout=300, kernel_name="python3", resources={"metadata": {"path": str(NOTEBOOKS)}}
    )
    client.execute()
