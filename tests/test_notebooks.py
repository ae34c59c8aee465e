"""The notebooks (issue 8) run end to end in their fast mode.

Each notebook ends with an assertion on a physical property, checked against its seed paper
(named in the notebook; e.g. 03: seed 003 bridge counts, 04: seed 004 table 3 and fig. 13,
06: seed 001 figs. 4, 5, 7, 07: seed 002 figs. 1, 3, 08: the time-step limits of
wetdem.Scene), so a notebook that runs but loses the physics fails here too. The committed
.ipynb is executed with WETDEM_FAST=1 through nbclient; any failing cell fails the test.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

import pytest

nbformat = pytest.importorskip("nbformat")
nbclient = pytest.importorskip("nbclient")

NOTEBOOKS = Path(__file__).resolve().parent.parent / "notebooks"
NAMES = sorted(p.stem for p in NOTEBOOKS.glob("[0-9][0-9]_*.ipynb"))
# notebooks whose last cell prints this line after its assertions
MARKED = {
    "04_capillary_strength",
    "06_wetting_drying_cycles",
    "07_polydispersity_effective_stress",
    "08_stability_map",
}


def test_all_nine_studies_present():
    assert len(NAMES) == 9, NAMES


@pytest.fixture(scope="module")
def table_cache(tmp_path_factory):
    """One on-disk cache of the Young-Laplace tables for all the notebooks' kernels, so each
    table is built once per test session rather than once per notebook."""
    return tmp_path_factory.mktemp("yl_tables")


@pytest.mark.parametrize("name", NAMES)
def test_notebook_fast_mode(name, monkeypatch, table_cache):
    # reference: the physical assertion in each notebook's last cell (seeds 000-004 as cited)
    monkeypatch.setenv("WETDEM_FAST", "1")
    # the kernel ("python3", argv "python") must be this interpreter, with this wetdem
    monkeypatch.setenv("PATH", os.path.dirname(sys.executable) + os.pathsep + os.environ["PATH"])
    monkeypatch.setenv("WETDEM_CACHE_DIR", str(table_cache))
    monkeypatch.setenv("OMP_WAIT_POLICY", os.environ.get("OMP_WAIT_POLICY", "passive"))
    monkeypatch.setenv("MPLBACKEND", "Agg")
    nb = nbformat.read(NOTEBOOKS / f"{name}.ipynb", as_version=4)
    client = nbclient.NotebookClient(
        nb, timeout=300, kernel_name="python3", resources={"metadata": {"path": str(NOTEBOOKS)}}
    )
    client.execute()  # raises CellExecutionError on any failing cell (fast mode writes no figure)
    if name in MARKED:
        outputs = [
            o.get("text", "")
            for c in nb.cells
            if c.cell_type == "code"
            for o in c.get("outputs", [])
            if o.get("output_type") == "stream"
        ]
        assert "all checks passed" in "".join(outputs)
