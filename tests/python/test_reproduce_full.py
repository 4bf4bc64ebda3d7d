"""The full `activeseat reproduce` (what `make demo` runs, about 2 min), its README headline figures
asserted within stated bands (issue 19, item 2): a regression of the shipped design or of the
plant fails here. Marked slow (deselect with ``-m "not slow"``); CI runs it.

The bands are the README's figures (full run, this machine) widened by what may move between
machines and library versions without a change in the design: DSDP's γ varies by about 5e-4
between runs, which moves R by hundredths of a percent; the bands are a few percent wide, and a
design or plant regression (a scale error in K, a lost feed-forward, another plant) moves the
figures by more.
"""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from activeseat import reproduce

pytestmark = pytest.mark.slow

#: The README's stroke-safety table for the scheduled law K(σ): headline row → (index of the
#: number in its measured value, band). Values measured on the full run: R 46.8 / 45.5 %, T at
#: 6.9 Hz 0.581 (seat 0.519), random max contact 0.03 % and 45.2 mm, EM3 42.9 mm, VDV 0.680, SEAT
#: 0.627, EM5 27.4 mm, VDV 0.666, SEAT 0.644, 1 impact to 1.5 g, harm 2.56×, 383 N.
SCHEDULED_HEADLINE = {
    "R(2.5–3 Hz) vs conventional seat, fundamental": (0, 43.0, 51.0),
    "R(2.5–3 Hz) vs conventional seat, total r.m.s.": (0, 42.0, 50.0),
    "T(f) total r.m.s. ≤ conventional seat at 4–10 Hz": (1, 0.55, 0.61),
    "random 0.5–10 Hz up to 2 m/s²: no end-stop contact, peak |x| ≤ 40 mm": (1, 43.0, 47.5),
    "EM3: no end-stop contact, peak |x| ≤ 40 mm": (1, 41.0, 45.0),
    "EM3: VDV ≤ 0.6× conventional seat": (0, 0.63, 0.73),
    "EM3: SEAT ≤ 0.5× conventional seat": (0, 0.58, 0.68),
    "EM5: no end-stop contact, peak |x| ≤ 40 mm": (1, 25.0, 30.0),
    "EM5: VDV ≤ 0.6× conventional seat": (0, 0.62, 0.72),
    "EM5: SEAT ≤ 0.5× conventional seat": (0, 0.60, 0.69),
    "half-sine shocks up to 1.5 g: no end-stop contact": (0, 0, 2),
    "no harm: SEAT and VDV within 10 % of the constant-K law where it never touches": (
        0,
        2.2,
        2.9,
    ),
    "peak |F_a| ≤ 400 N everywhere": (0, 360.0, 400.0),
}


def _numbers(text: str) -> list[float]:
    """The numbers in a headline value, in order ("worst 6.9 Hz: 0.581 vs 0.519" → 6.9, …)."""
    import re

    return [float(m) for m in re.findall(r"-?\d+(?:\.\d+)?", text.replace("–", " "))]


@pytest.fixture(scope="module")
def full_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("reproduce_full")
    proc = subprocess.run(
        [sys.executable, "-m", "activeseat.cli", "reproduce", "--no-progress", "--out", str(out)],
        cwd=out,
        capture_output=True,
        text=True,
        timeout=1800,
    )
    assert proc.returncode == 0, proc.stderr
    return out, json.loads((out / "results.json").read_text())


def test_comfort_headline_of_the_shipped_default(full_run):
    _, res = full_run
    s1 = res["scenario1_stepped_sine"]
    # R(2.5–3 Hz) vs the conventional seat: 80.0–82.2 % (the paper: 80–82 %).
    assert 78.5 <= s1["band_vs_seat"]["min_percent"] <= 81.5
    assert 80.5 <= s1["band_vs_seat"]["max_percent"] <= 83.5
    # vs the 600 N·s/m damper: 74.8–76.9 %.
    assert 73.0 <= s1["band_vs_damper"]["min_percent"] <= 76.5
    assert 75.0 <= s1["band_vs_damper"]["max_percent"] <= 78.5
    # Peak T over 0.5–10 Hz: 0.877 at 0.5 Hz, below the conventional seat's 1.164.
    active, seat = s1["curves"][reproduce.ACTIVE], s1["curves"][reproduce.SEAT]
    assert 0.85 <= active["peak"] <= 0.90
    assert 1.13 <= seat["peak"] <= 1.20
    # Worst vertex of the (m_d, k_s, c_s) box: R 73.7 % at m_d = 52 kg, peak 0.915.
    worst = s1["worst_vertex"]
    assert "m_d=52 kg" in worst["by_band_transmissibility"]
    assert 72.0 <= worst["band_vs_seat"]["min_percent"] <= 75.5
    assert 0.89 <= worst["peak"] <= 0.94


def test_certificate_and_random_input_figures(full_run):
    _, res = full_run
    c = res["controller"]
    assert c["highest_certified_level"] == 1 and c["level3_passed"]
    assert c["level1"]["gamma"] == pytest.approx(1.2873, rel=5e-3)
    run = res["scenario2_random"]["runs"][reproduce.ACTIVE]
    # Random 1.5 m/s²: peak |F_a| 220 N (≤ 400 N), peak |x| 46.5 mm (beyond x_max: NOT MET).
    assert 205.0 <= run["max_abs_actuator_force_N"] <= 235.0
    assert 0.0445 <= run["max_abs_deformation_m"] <= 0.0485
    rob = res["robustness_perturbed"]
    assert rob["random"][reproduce.ACTIVE]["settles"]
    assert 72.0 <= rob["band_vs_seat"]["min_percent"] <= 75.5


def test_stroke_section_headline_of_the_scheduled_law(full_run):
    out, res = full_run
    rows = {r["name"]: r for r in res["stroke_safety"]["headline"]}
    for name, (index, lo, hi) in SCHEDULED_HEADLINE.items():
        value = _numbers(rows[name]["value"])[index]
        assert lo <= value <= hi, (name, rows[name]["value"])
    # The targets the README lists as met: peak force (383 N), EM5 without contact (27.4 mm).
    assert rows["peak |F_a| ≤ 400 N everywhere"]["met"]
    assert rows["EM5: no end-stop contact, peak |x| ≤ 40 mm"]["met"]
    text = (out / "report.md").read_text()
    assert "## Stroke safety" in text
