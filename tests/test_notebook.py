"""The notebook in docs/ runs as it stands (issue 25): every cell, in a fresh kernel, without error.

Needs the ``notebook`` extra (nbclient, nbformat, ipykernel): skipped without it. ``.ci/run``
installs it and runs this test after the README's two quickstart commands.
"""

from __future__ import annotations

import time
from pathlib import Path

import pytest

nbclient = pytest.importorskip("nbclient")
nbformat = pytest.importorskip("nbformat")
pytest.importorskip("ipykernel")

NOTEBOOK = Path(__file__).resolve().parent.parent / "docs" / "notebooks" / "quickstart.ipynb"

#: The notebook's budget [s] (issue 25: under a minute; 45 s here with the kernel's start-up, on
#: 2 cores at a load of 8). Not asserted (speed is the benchmark's to measure, not a timed
#: test's): the time is printed; each cell may take twice the whole budget.
BUDGET_S = 60.0


def test_quickstart_notebook_runs(tmp_path):
    nb = nbformat.read(NOTEBOOK, as_version=4)
    t0 = time.perf_counter()
    nbclient.NotebookClient(nb, timeout=int(2 * BUDGET_S), kernel_name="python3",
                            resources={"metadata": {"path": str(tmp_path)}}).execute()
    wall = time.perf_counter() - t0
    errors = [o for c in nb.cells if c.cell_type == "code" for o in c.get("outputs", ())
              if o.get("output_type") == "error"]
    assert not errors
    outputs = [o for c in nb.cells if c.cell_type == "code" for o in c.get("outputs", ())]
    assert any("application/vnd.plotly.v1+json" in o.get("data", {}) for o in outputs)   # the interactive figure
    assert any("image/png" in o.get("data", {}) or "image/svg+xml" in o.get("data", {}) for o in outputs)
    assert any("PASS" in "".join(o.get("text", "")) for o in outputs)
    print(f"\n{NOTEBOOK.name}: {wall:.1f} s (budget {BUDGET_S:.0f} s)")
