"""`activeseat demo --quick` end to end: files, report table, and the passive seats' behaviour
against the issue's specification (not against the code's own output)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np


def test_demo_quick_writes_report_figures_and_json(tmp_path: Path):
    out = tmp_path / "out"
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "activeseat.cli",
            "demo",
            "--quick",
            "--no-progress",
            "--out",
            str(out),
        ],
        capture_output=True,
        text=True,
        timeout=900,
        check=False,
    )
    assert proc.returncode == 0, proc.stderr
    assert "conventional passive seat" in proc.stdout  # summary table
    for name in (
        "report.md",
        "results.json",
        "transmissibility.png",
        "weighting.png",
        "random_time.png",
        "h1_transmissibility.png",
    ):
        assert (out / name).stat().st_size > 0, name
    report = (out / "report.md").read_text()
    assert report.count("| conventional passive seat |") == 2
    res = json.loads((out / "results.json").read_text())
    curves = res["stepped_sine"]["curves"]
    freqs = np.array(res["stepped_sine"]["frequency_hz"])
    # Isolation well above resonance for both baselines (T(10 Hz) < 0.5).
    for c in curves.values():
        assert c["magnitude"][-1] < 0.5
        assert np.all(np.isfinite(c["magnitude"]))
    assert len(freqs) == len(next(iter(curves.values()))["magnitude"])


def test_cli_bad_params_name_is_a_clear_error():
    proc = subprocess.run(
        [sys.executable, "-m", "activeseat.cli", "params", "no_such_set"],
        capture_output=True,
        text=True,
        check=False,
    )
    assert proc.returncode == 2
    assert "no_such_set" in proc.stderr and "shipped set" in proc.stderr
