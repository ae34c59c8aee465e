"""Notebooks 4, 6, 7, 8 (issue 8) execute in their fast mode without error.

Each notebook ends with an assertion on a physical property, checked against its seed paper
(04: seed 004 table 3 and fig. 13; 06: seed 001 figs. 4, 5, 7; 07: seed 002 figs. 1, 3;
08: the time-step limits of wetdem.Scene and the quasi-static rate of seed 002), so a
notebook that runs but loses the physics fails here too.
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
    "04_capillary_strength",
    "06_wetting_drying_cycles",
    "07_polydispersity_effective_stress",
    "08_stability_map",
]


@pytest.mark.parametrize("name", NAMES)
def test_notebook_fast_mode(name, monkeypatch, tmp_path):
    # reference: the notebook's own last cell (a physical assertion on the seed's finding)
    monkeypatch.setenv("WETDEM_FAST", "1")
    # the kernel ("python3", argv "python") must be this interpreter, with this wetdem
    monkeypatch.setenv("PATH", os.path.dirname(sys.executable) + os.pathsep + os.environ["PATH"])
    monkeypatch.setenv("OMP_WAIT_POLICY", "passive")
    monkeypatch.setenv("MPLBACKEND", "Agg")
    nb = nbformat.read(NOTEBOOKS / f"{name}.ipynb", as_version=4)
    client = nbclient.NotebookClient(
        nb,
        timeout=300,
        kernel_name="python3",
        resources={"metadata": {"path": str(tmp_path)}},  # fast mode writes no figure
    )
    client.execute()  # raises CellExecutionError on any failing cell
    outputs = [
        o.get("text", "")
        for c in nb.cells
        if c.cell_type == "code"
        for o in c.get("outputs", [])
        if o.get("output_type") == "stream"
    ]
    assert "all checks passed" in "".join(outputs)
