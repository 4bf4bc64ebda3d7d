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
