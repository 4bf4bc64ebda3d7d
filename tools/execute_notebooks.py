"""Execute the notebooks top to bottom and store them with their outputs (issue 15).

    .venv/bin/python tools/execute_notebooks.py            # every notebooks/*.ipynb
    .venv/bin/python tools/execute_notebooks.py notebooks/02_synthesis.ipynb

Each notebook runs in a temporary folder (what it writes does not land in the repository). The
stored copy keeps the outputs (text, tables, figures) and drops what changes from run to run:
execution timings, progress-bar streams (tqdm writes to stderr) and widget state. A notebook
that raises is not written and the tool exits 1. CI executes the notebooks again
(tests/python/test_docs.py); tests/python/test_docs.py also checks the stored outputs.
"""

from __future__ import annotations

import re
import sys
import tempfile
from pathlib import Path

import nbformat
from nbclient import NotebookClient

ROOT = Path(__file__).resolve().parents[1]


#: A wall-clock duration in printed text ("design time 3.94 s", "in 1.6 s", ", 0.192 s").
WALL_TIME = re.compile(r"(\b(?:time|in)\b[^\n]*?|, )\d+(?:\.\d+)? s\b")


def _mask_wall_times(text: str) -> str:
    return WALL_TIME.sub(lambda m: m.group(1) + "… s", text)


def strip_volatile(nb) -> None:
    """Drop what differs between two runs of the same notebook (in place): timings, progress
    bars, widget state; printed wall-clock durations become "… s"."""
    nb.metadata.pop("widgets", None)
    for cell in nb.cells:
        cell.metadata.pop("execution", None)
        if cell.cell_type != "code":
            continue
        cell.outputs = [
            o
            for o in cell.outputs
            if not (o.get("output_type") == "stream" and o.get("name") == "stderr")
            and "application/vnd.jupyter.widget-view+json" not in o.get("data", {})
        ]
        for o in cell.outputs:
            if o.get("output_type") == "stream":
                o["text"] = _mask_wall_times(o["text"])
            elif "text/plain" in o.get("data", {}):
                o["data"]["text/plain"] = _mask_wall_times(o["data"]["text/plain"])


def execute(path: Path) -> bool:
    nb = nbformat.read(path, as_version=4)
    with tempfile.TemporaryDirectory() as tmp:
        client = NotebookClient(
            nb, timeout=900, kernel_name="python3", resources={"metadata": {"path": tmp}}
        )
        try:
            client.execute()
        except Exception as exc:  # noqa: BLE001 - report and go on with the next notebook
            print(f"{path.name}: failed: {exc}", file=sys.stderr)
            return False
    strip_volatile(nb)
    nbformat.write(nb, path)
    print(f"{path.name}: written with outputs ({path.stat().st_size // 1024} KiB)")
    return True


def main(argv: list[str]) -> int:
    paths = [Path(a) for a in argv] or sorted((ROOT / "notebooks").glob("*.ipynb"))
    ok = [execute(p) for p in paths]
    return 0 if all(ok) else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
