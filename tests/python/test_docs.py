"""The README quick start and the notebooks run top to bottom (executed, not just parsed)."""

from __future__ import annotations

import re
from pathlib import Path

import nbformat
import pytest
from nbclient import NotebookClient

ROOT = Path(__file__).resolve().parents[2]


def test_readme_quick_start_runs(capsys):
    text = (ROOT / "README.md").read_text()
    blocks = re.findall(r"```python\n(.*?)```", text, flags=re.S)
    assert blocks, "README has no python quick start"
    quick = blocks[0]
    assert len(quick.strip().splitlines()) <= 10
    exec(compile(quick, "README.md", "exec"), {})
    out = capsys.readouterr().out
    assert "SimulationStatus.ok" in out
    seat = float(re.search(r"SEAT \(Wk\): ([0-9.]+)", out).group(1))
    assert 0.3 < seat < 1.5  # a passive seat on EM3: between strong isolation and amplification


@pytest.mark.parametrize("path", sorted((ROOT / "notebooks").glob("*.ipynb")), ids=lambda p: p.name)
def test_notebook_executes(path, tmp_path):
    nb = nbformat.read(path, as_version=4)
    client = NotebookClient(
        nb, timeout=600, kernel_name="python3", resources={"metadata": {"path": str(tmp_path)}}
    )
    client.execute()
    errors = [
        o
        for c in nb.cells
        if c.cell_type == "code"
        for o in c.get("outputs", [])
        if o.get("output_type") == "error"
    ]
    assert not errors


@pytest.mark.parametrize("path", sorted((ROOT / "notebooks").glob("*.ipynb")), ids=lambda p: p.name)
def test_stored_notebook_shows_its_outputs(path):
    """The repository shows each notebook as run (tools/execute_notebooks.py): every code cell
    executed in order, no errors, figures stored where the notebook plots, no progress bars or
    raw wall-clock durations."""
    import importlib.util

    spec = importlib.util.spec_from_file_location("nbtool", ROOT / "tools" / "execute_notebooks.py")
    nbtool = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(nbtool)
    WALL_TIME = nbtool.WALL_TIME

    nb = nbformat.read(path, as_version=4)
    code = [c for c in nb.cells if c.cell_type == "code"]
    assert [c.execution_count for c in code] == list(range(1, len(code) + 1))
    outputs = [o for c in code for o in c.outputs]
    assert outputs, "stored without outputs: run tools/execute_notebooks.py"
    assert not [o for o in outputs if o.get("output_type") == "error"]
    assert not [o for o in outputs if o.get("name") == "stderr"]
    plots = any("plt." in c.source or ".plot(" in c.source for c in code)
    images = [o for o in outputs if "image/png" in o.get("data", {})]
    assert bool(images) == plots
    for o in outputs:
        text = o.get("text", "") + "".join(o.get("data", {}).get("text/plain", ""))
        assert not WALL_TIME.search(text.replace("… s", "")), text
